"""The co-rotational Hughes-Liu shell (sphdyna/engine/fe/hughes_liu.py, ELFORM 11) against
independent references: Euler-Bernoulli's first period and static tip deflection of a
cantilever, a membrane patch test, rigid rotations of a stressed and of a warped patch,
the energy of free vibration, the fully plastic moment of a section, and the deck path
(ELFORM 11, ELFORM 0 with *CONTROL_SHELL THEORY 11, the refusals), and LS-DYNA's
bird-strike example deck run to its end (slow)."""
import csv
import os
import re

import meshio
import numpy as np
import pytest

from sphdyna.engine.fe import build as fe_build
from sphdyna.engine.fe import hughes_liu as hl
from sphdyna.engine.fe import shell
from sphdyna.model import InputError

from cli import read_pvd, sphdyna
from test_fe_build import _period, _scene
from test_fe_shell import (_grid, _march, _membrane_patch, _patch, _Q, _rotation,
                           assert_membrane_patch_exact)

E, NU, RHO = 2.0e11, 0.3, 7850.0


def _cantilever(nx, ny, L, b, t, nu=0.0):
    x, conn = _grid(nx, ny, L, b)
    S = hl.HughesLiuSet.build(conn, np.full(len(conn), t), [shell.elastic(E, nu, RHO)],
                              nip=2, shrf=5.0 / 6.0, ihq=1, qm=0.1)
    return x, conn, S


def test_cantilever_first_period_against_euler_bernoulli():
    """A strip 1 x 0.125 x 0.02 (16 x 2 elements, nu = 0, NIP 2, SHRF 5/6, IHQ 1) clamped
    at x = 0, started with the velocity of its first Euler-Bernoulli mode: the tip's period
    against 2 pi / (1.8751^2 sqrt(E I / (rho A L^4))). Measured: +0.35 % (longer: the
    scaled rotary inertia, the one-point quadrature and Timoshenko's shear flexibility,
    about +0.05 % at L / t = 50; ELFORM 2 gives the same on this flat mesh, whose fibres
    are its normals); band 1.5 %, a 16-element beam's accuracy."""
    L, b, t = 1.0, 0.125, 0.02
    x, conn, S = _cantilever(16, 2, L, b, t)
    bl = 1.8751
    sg = (np.cosh(bl) + np.cos(bl)) / (np.sinh(bl) + np.sin(bl))
    s = bl * x[:, 0] / L
    phi = np.cosh(s) - np.cos(s) - sg * (np.sinh(s) - np.sin(s))
    dphi = bl / L * (np.sinh(s) + np.sin(s) - sg * (np.cosh(s) - np.cos(s)))
    v, w = np.zeros_like(x), np.zeros_like(x)
    v[:, 2] = 1e-3 * phi
    w[:, 1] = -1e-3 * dphi
    period = 2 * np.pi / (bl ** 2 * np.sqrt(E * t ** 2 / 12.0 / (RHO * L ** 4)))
    dt = 0.9 * S.critical_dt(x)[0]
    tip = np.nonzero(np.isclose(x[:, 0], L))[0]
    z = []
    _march(S, x, v, w, dt, int(1.6 * period / dt), np.nonzero(x[:, 0] == 0.0)[0],
           each=lambda n: z.append(x[tip, 2].mean()))
    z = np.array(z)
    k = np.nonzero(np.sign(z[1:]) != np.sign(z[:-1]))[0]
    tc = (k + 1 - z[k + 1] / (z[k + 1] - z[k])) * dt
    measured = 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)
    err = measured / period - 1.0
    print(f"Hughes-Liu cantilever period {measured:.6f} s, Euler-Bernoulli {period:.6f} s, "
          f"{err:+.3%}")
    assert len(tc) >= 3
    assert abs(err) < 0.015


@pytest.mark.slow
def test_cantilever_static_tip_load_against_beam_theory():
    """The strip above under a tip force P, brought to rest by mass-proportional damping
    (1.4 times the first frequency over two periods: the first mode's error
    exp(-1.4 pi 2) of its amplitude): the tip deflection against
    P L^3 / (3 E I) + P L / (SHRF G A) (Euler-Bernoulli and Timoshenko's shear term,
    0.02 % of it). Measured: -0.06 %; band 1.5 %, the accuracy of 16 elements along."""
    L, b, t, P = 1.0, 0.125, 0.02, 10.0
    x, conn, S = _cantilever(16, 2, L, b, t)
    tip = np.nonzero(np.isclose(x[:, 0], L))[0]
    fext = np.zeros_like(x)
    fext[tip, 2] = P / tip.size
    w1 = 1.8751 ** 2 * np.sqrt(E * t ** 2 / 12.0 / (RHO * L ** 4))
    dt = 0.9 * S.critical_dt(x)[0]
    v, w = np.zeros_like(x), np.zeros_like(x)
    _march(S, x, v, w, dt, int(2 * 2 * np.pi / w1 / dt), np.nonzero(x[:, 0] == 0.0)[0],
           fext=fext, damp=1.4 * w1)
    I, G = b * t ** 3 / 12.0, 0.5 * E
    ref = P * L ** 3 / (3 * E * I) + P * L / (5.0 / 6.0 * G * b * t)
    err = x[tip, 2].mean() / ref - 1.0
    print(f"tip deflection {x[tip, 2].mean():.6e}, beam theory {ref:.6e}, {err:+.3%}")
    assert abs(err) < 0.015


def test_membrane_patch_gives_the_exact_constant_stress():
    """A linear in-plane velocity field on a distorted patch (one element a degenerate
    triangle) in a tilted plane: every element has the plane-stress sigma of
    sym(grad v) dt in global axes at every point, the interior node feels no force and
    the nodes no moment, all to round-off (1e-12; measured 7e-16)."""
    t, dt = 0.01, 1e-6
    p, x, conn = _patch()
    S = hl.HughesLiuSet.build(conn, np.full(len(conn), t), [shell.elastic(E, NU, RHO)],
                              nip=3, ihq=4, qm=0.1)
    ref, f, mom = _membrane_patch(S, p, x, E, NU, dt)
    assert_membrane_patch_exact(S, ref, f, mom)
    assert np.abs(S.tau).max() < 1e-12 * np.abs(ref).max()


def _turn(S, x0, n, angle, steps, dt):
    """Turn the nodes x0 rigidly by `angle` about n (through node 0, shifted by 0.3) in
    `steps` exact steps, v the central difference's (x(n) - x(n-1)) / dt, w its angular
    velocity 2 tan(dth / 2) / dt, after a first call of no step at the start (as
    FEModel.start makes it: the fibres are the start's normals); returns the last forces
    and moments."""
    dth = angle / steps
    w = np.tile(2.0 * np.tan(0.5 * dth) / dt * n, (len(x0), 1))
    f, mom = np.zeros_like(x0), np.zeros_like(x0)
    prev = x0 + 0.3
    S.forces(prev, np.zeros_like(x0), np.zeros_like(x0), 0.0, f, mom)     # FEModel.start
    for k in range(1, steps + 1):
        x = (x0 - x0[0]) @ _rotation(n, k * dth).T + x0[0] + 0.3
        f[:], mom[:] = 0.0, 0.0
        S.forces(x, (x - prev) / dt, w, dt, f, mom)
        prev = x
    return f, mom


def test_rigid_rotation_of_a_stressed_patch_keeps_its_frame_stress():
    """The patch stretched once (a membrane stress sigma0 at every point), then turned
    90 degrees about a skew axis in 400 exact rigid steps: the co-rotational frame carries
    the stress, so the frame's components stay sigma0 and the global stress turns with the
    patch (Q sigma0 Q^T), no transverse shear or hourglass resultant appears, and the
    internal energy stays the stretch's; to round-off (1e-12 of E dth, the stress one
    step's rotation would make as a strain; measured 1e-13)."""
    t = 0.01
    p, x0, conn = _patch()
    S = hl.HughesLiuSet.build(conn, np.full(len(conn), t), [shell.elastic(E, NU, RHO)],
                              nip=2, ihq=4, qm=0.1)
    Lg = np.array([[2.0, 0.5], [0.5, -1.0]])
    v = np.c_[p @ Lg.T, np.zeros(len(p))] @ _Q.T
    f, mom = np.zeros_like(x0), np.zeros_like(x0)
    S.forces(x0, v, np.zeros_like(x0), 1e-3, f, mom, xs=x0)
    sig0, g0, e0 = S.sig.copy(), S.output()["mid"], S.internal_energy()
    n = np.array([2.0, -1.0, 3.0]) / np.sqrt(14.0)
    _turn(S, x0, n, 0.5 * np.pi, 400, 1e-4)
    scale = E * 0.5 * np.pi / 400
    print(f"stressed patch turned: sigma - sigma0 {np.abs(S.sig - sig0).max() / scale:.1e} "
          f"of E dth, {np.abs(S.sig - sig0).max() / np.abs(sig0).max():.1e} of sigma0")
    assert np.abs(S.sig - sig0).max() < 1e-12 * scale
    assert np.abs(S.tau).max() < 1e-12 * scale and np.abs(S.hg).max() < 1e-12 * scale * t
    Q = _rotation(n, 0.5 * np.pi)
    g = S.output()["mid"]
    for e in range(len(conn)):
        a = np.array([[g0[e, 0], g0[e, 3], g0[e, 5]], [g0[e, 3], g0[e, 1], g0[e, 4]],
                      [g0[e, 5], g0[e, 4], g0[e, 2]]])
        r = Q @ a @ Q.T
        ref = [r[0, 0], r[1, 1], r[2, 2], r[0, 1], r[1, 2], r[2, 0]]
        assert np.abs(g[e] - ref).max() < 1e-12 * scale
    assert abs(S.internal_energy() / e0 - 1) < 1e-12


def _saddle(n=3, c=0.4):
    """An n x n mesh of the unit square lifted to z = c (x - 1/2)(y - 1/2): every element
    warped (its corners off one plane)."""
    x, conn = _grid(n, n, 1.0, 1.0)
    x[:, 2] = c * (x[:, 0] - 0.5) * (x[:, 1] - 0.5)
    return x, conn


def test_rigid_rotation_of_warped_elements_strains_nothing():
    """A saddle of warped elements (corners up to 3 % of a side off their mean plane),
    fibres the nodal normals, turned 90 degrees about a skew axis: the strains are taken
    on the Jacobian of the warped geometry and its fibres, where a rigid motion's velocity
    gradient is skew, so no point's stress, no transverse shear and no internal energy
    appear (1e-10 of E dth; measured 2.6e-13), the membrane hourglass modes less the mean
    rotation's part see none either (1e-12; measured 2e-17, 2.8e-3 without that part),
    and the fibres, turned by Hughes & Winget's rule (a rotation by 2 atan(|w dt| / 2) =
    dth), end as the turned normals (1e-12)."""
    t = 0.01
    x0, conn = _saddle()
    S = hl.HughesLiuSet.build(conn, np.full(len(conn), t), [shell.elastic(E, NU, RHO)],
                              nip=3, ihq=4, qm=0.1)
    fib0 = hl.nodal_normals(conn, x0)
    n = np.array([2.0, -1.0, 3.0]) / np.sqrt(14.0)
    steps, dt = 400, 1e-4
    _turn(S, x0, n, 0.5 * np.pi, steps, dt)
    scale = E * 0.5 * np.pi / steps
    print(f"warped: sigma {np.abs(S.sig).max() / scale:.1e}, tau "
          f"{np.abs(S.tau).max() / scale:.1e}, hourglass {np.abs(S.hg).max() / scale:.1e}")
    assert np.abs(S.sig).max() < 1e-10 * scale
    assert np.abs(S.tau).max() < 1e-10 * scale
    assert abs(S.internal_energy()) < 1e-10 * scale * t
    assert np.abs(S.hg).max() < 1e-12 * scale
    turned = fib0 @ _rotation(n, 0.5 * np.pi).T
    print(f"fibres against the turned normals {np.abs(S.fibre - turned).max():.1e}")
    assert np.abs(S.fibre - turned).max() < 1e-12


def test_energy_of_free_vibration_of_a_warped_plate_is_kept():
    """The free saddle (3 x 3 warped elements, elastic, NIP 3, IHQ 4) started with random
    translational and angular velocities at 0.9 of the step: the kinetic energy as the
    central difference keeps it (v(n-1/2) . M v(n+1/2) / 2) plus internal plus hourglass
    energy stays its start over 1500 steps. Measured: drift 1.9e-7; band 1e-5 (the balance
    is exact for a linear system; what is left is the geometry's change)."""
    t = 0.01
    x, conn = _saddle()
    S = hl.HughesLiuSet.build(conn, np.full(len(conn), t), [shell.elastic(E, NU, RHO)],
                              nip=3, ihq=4, qm=0.1)
    rng = np.random.default_rng(7)
    v = 1e-3 * rng.standard_normal(x.shape)
    w = 1e-2 * rng.standard_normal(x.shape)
    m, I = S.masses(x, x.shape[0])
    dt = 0.9 * S.critical_dt(x)[0]
    start = 0.5 * (m @ (v * v).sum(1) + I @ (w * w).sum(1))
    hist = []
    v_old, w_old = v.copy(), w.copy()

    def each(n):
        kinetic = 0.5 * (m @ (v_old * v).sum(1) + I @ (w_old * w).sum(1))
        hist.append(kinetic + S.internal_energy() + S.hourglass_energy())
        v_old[:], w_old[:] = v, w

    _march(S, x, v, w, dt, 1500, np.zeros(0, np.int64), each=each)
    drift = np.abs(np.array(hist) / start - 1).max()
    print(f"warped plate: energy drift {drift:.2e}, internal "
          f"{S.internal_energy() / start:.3f}, hourglass {S.hourglass_energy() / start:.3f}")
    assert S.internal_energy() > 1e-2 * start
    assert drift < 1e-5


def _held(S, x, v, w, dt):
    """One stress update of the kernel on the held geometry x, fibres the normals at
    both the mid and the end of the step (a section whose curvature rate is imposed);
    returns the nodal moments."""
    fib = hl.nodal_normals(S.conn, x)
    hl.hl_forces(S.conn, x, v, w, x, fib, fib, dt, S.mp, S.ta, S.tb, S.tab_x, S.tab_y,
                 S.zeta, S.wgt, S.shrf, S.ihq, S.qm, S.istupd, S.sig, S.tau, S.back, S.epsp,
                 S.pfail, S.qs, S.hg, S.tn, S.eroded, S.R, S.eint, S.ehg, S.ewp, S.fe)
    return S.fe[0, :, 3:].copy()


@pytest.mark.parametrize("nip", [2, 5, 10])
def test_cylindrical_bending_moment_elastic_and_fully_plastic(nip):
    """One square element bent about its y axis by end rotations th_y = kappa_dot x (plane
    strain in y, plane stress in z), the moment read back from the nodal moments
    (M_xx = -sum my_I x_I / A). Elastic: M = E t^3 / (12 (1 - nu^2)) kappa to round-off.
    *MAT_024 elastic-perfectly plastic (ETAN 0) at 150 curvatures of first yield: every
    point at J2's plane-strain yield, sigma_xx = 2 sigma_y / sqrt 3, so the plastic moment
    M = 2 sigma_y / sqrt 3 (t/2)^2 sum w_i |zeta_i|, the rule's value of plate theory's
    sigma_y t^2 / (2 sqrt 3) (2 points +15.5 %, 5 -5.5 %, 10 +0.75 %). Bands: 1e-12
    elastic, 1e-4 plastic (the plane-strain state is approached as eps_p grows)."""
    nu, sy, t = 0.3, 2.0e8, 0.01
    x = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0.0]])
    conn = np.array([[0, 1, 2, 3]])
    mats = [shell.elastic(E, nu, RHO), shell.piecewise_linear(E, nu, RHO, sy, 0.0)]
    zeta, wgt = np.polynomial.legendre.leggauss(nip)
    for k, mat in enumerate(mats):
        S = hl.HughesLiuSet.build(conn, [t], [mat], nip=nip)
        kyield = sy / E * (1 - nu ** 2) / (0.5 * t * zeta.max()) if k else 1e-6
        steps = 600 if k else 1
        kdot, dt = 150 * kyield / steps, 1.0
        w = np.zeros_like(x)
        w[:, 1] = kdot * x[:, 0]
        v = np.zeros_like(x)
        for _ in range(steps):
            mom = _held(S, x, v, w, dt)
        M = -(mom[:, 1] * x[:, 0]).sum()
        if k == 0:
            ref = E * t ** 3 / (12 * (1 - nu ** 2)) * kdot * dt
            print(f"NIP {nip}: elastic M {M / ref - 1:+.2e}")
            assert abs(M / ref - 1) < 1e-12
        else:
            ref = 2 * sy / np.sqrt(3) * (0.5 * t) ** 2 * np.abs(zeta) @ wgt
            print(f"NIP {nip}: plastic M {M / ref - 1:+.2e}")
            assert abs(M / ref - 1) < 1e-4


# ------------------------------------------------------------------ the deck path

SECTION = "         1         2  0.833333         2\n"


def _edited(elform, theory=None):
    edit = [(SECTION, f"         1{elform:>10}  0.833333         2\n")]
    if theory is not None:
        edit.append(("*PART\n", "*CONTROL_SHELL\n$#  wrpang     esort     irnxx    istupd"
                     "    theory\n       0.0         0         0         0"
                     f"{theory:>10}\n*PART\n"))
    return edit


@pytest.mark.parametrize("elform, theory", [(11, None), (0, 11)])
def test_deck_elform_11_and_theory_11_build_hughes_liu_with_euler_bernoulli_period(
        elform, theory, tmp_path):
    """fe_cantilever.k (0.5 x 0.0625 x 0.01, 16 x 2 shells) as ELFORM 11, and as ELFORM 0
    with *CONTROL_SHELL THEORY 11: the part is built as Hughes-Liu shells and its first
    period under FEModel's own cycle is Euler-Bernoulli's 0.03068 s (measured +0.35 %,
    band 1 %, as the ELFORM 2 deck's)."""
    m = fe_build.build(_scene("fe_cantilever.k", _edited(elform, theory), tmp_path))
    assert type(m.shells[0].elements) is hl.HughesLiuSet
    tip = np.nonzero(np.isclose(m.x0[:, 0], 0.5))[0]
    ref = 2 * np.pi / (1.8751 ** 2 * np.sqrt(2.0e11 * 0.01 ** 2 / (12 * 7850 * 0.5 ** 4)))
    err = _period(m, 2, tip, 0.045) / ref - 1
    print(f"ELFORM {elform} THEORY {theory}: period {err:+.3%}")
    assert abs(err) < 0.01


@pytest.mark.parametrize("elform, theory, words", [
    (1, None, ["ELFORM 1 ", "2 (Belytschko-Tsay)", "11 (co-rotational Hughes-Liu)"]),
    (16, None, ["ELFORM 16 ", "11 (co-rotational Hughes-Liu)"]),
    (0, 16, ["ELFORM 0 (*CONTROL_SHELL THEORY 16)", "11 (co-rotational Hughes-Liu)"]),
])
def test_unbuilt_shell_formulations_are_refused_by_name(elform, theory, words, tmp_path):
    with pytest.raises(InputError) as info:
        fe_build.build(_scene("fe_cantilever.k", _edited(elform, theory), tmp_path))
    e = info.value
    assert (e.keyword, e.field) == ("SECTION_SHELL", "ELFORM")
    assert "part 1 'strip'" in e.message
    for w in words:
        assert w in e.message, (w, e.message)


# ------------------------------------------------------------------ LS-DYNA's bird strike

BIRD = os.path.join(os.path.dirname(__file__), "data", "lsdyna_bird_strike", "bird.k")


@pytest.mark.slow
def test_lsdyna_bird_strike_deck_runs_to_its_end_with_its_energy(tmp_path):
    """LS-DYNA's SPH bird-strike example (tests/data/lsdyna_bird_strike: a spinning ELFORM 11
    blade of *MAT_024 whose 25 root nodes the rigid hub (*PART_INERTIA, no elements, spun
    at -546.64 rad/s) carries through *CONSTRAINED_EXTRA_NODES_SET, a water bird of SPH
    particles, contact) run as a user runs it: it reaches ENDTIM 1 ms in 1245 cycles; the
    blade's root turns with the hub (node 1 by -546.64 t); the energy ratio, with the hub's
    work on the blade booked as external work, stays 1 within 1e-3 until the first particle
    leaves the SPH box (measured 1.000002 at 0.23 ms, largest miss 1.8e-4) and ends at
    0.863 (the deactivated particles, thrown at the blade's speed, take their kinetic
    energy out); the contact pushes the blade (peak 162.7 kN at 0.35 ms), the blade yields
    (eps_p 0.070 at most) and its thickness (ISTUPD 1) thins by plastic flow to 2.868 mm
    (4.4 %, about eps_p / 2 of a plastically incompressible sheet) and grows to 3.040."""
    r = sphdyna("run", BIRD, "--out", tmp_path, "-q")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / "bird_glstat.csv")))
    t = np.array([float(x["time"]) for x in rows])
    ratio = np.array([float(x["energy_ratio"]) for x in rows])
    assert t[-1] >= 1.0e-3 * (1 - 1e-9)
    out = [float(m.group(1)) for m in re.finditer(
        r"t=([0-9.e+-]+) \(cycle \d+\): \d+ particle\(s\) left the SPH box",
        (tmp_path / "bird.log").read_text())]
    first_out = min(out, default=t[-1])
    print(f"bird: first particle out of the box at {first_out:.3g} s, ratio there "
          f"{ratio[t <= first_out][-1]:.5f}, at the end {ratio[-1]:.4f}")
    assert np.abs(ratio[t <= first_out] - 1).max() < 1e-3
    # the band: the particles deactivated at the box, 3,147 of 4,160, whose count moves a
    # little with the threads' summation order
    assert 0.84 < ratio[-1] < 0.89
    forces = [float(x["force"]) for x in csv.DictReader(open(tmp_path / "bird_rcforc.csv"))
              if x["side"] == "slave"]
    assert 1.4e5 < max(forces) < 1.9e5   # 162.7 kN; contact peaks move with the sampling
    states = read_pvd(tmp_path / "bird_surfaces.pvd")
    first, last = meshio.read(states[0][1]), meshio.read(states[-1][1])
    k = int(np.flatnonzero(last.point_data["node_id"] == 1)[0])
    turned = np.arctan2(last.points[k, 1], last.points[k, 0]) - \
        np.arctan2(first.points[k, 1], first.points[k, 0])
    assert turned == pytest.approx(-546.6400146 * (states[-1][0] - states[0][0]), rel=1e-6)
    cells = last.cell_data
    ep = np.concatenate([np.ravel(c) for c in cells["effective_plastic_strain"]])
    th = np.concatenate([np.ravel(c) for c in cells["thickness"]])
    assert 0.05 < ep.max() < 0.09
    assert 0.0028 < th.min() < 0.0029 and 0.0030 < th.max() < 0.0031
