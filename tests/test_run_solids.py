"""Solids (*MAT_ELASTIC, *MAT_PLASTIC_KINEMATIC): the kernels against closed forms, the wave
speed against elasticity, energy, and LS-DYNA's own 2D SPH unit test run unchanged."""
import csv
import os

import meshio
import numpy as np
import pytest

from deckgen import f10
from cli import sphdyna, read_pvd
from sphdyna.engine import solid
from sphdyna.measure.errors import TAYLOR_REF
from sphdyna.validation import solids as V

HERE = os.path.dirname(__file__)
DECKS = os.path.join(HERE, "decks")

_V = ((0, 3, 5), (3, 1, 4), (5, 4, 2))


def to_tensor(v):
    return np.array([[v[_V[a][b]] for b in range(3)] for a in range(3)])


# ------------------------------------------------------------------ kernels vs closed forms

def test_jaumann_rate_against_numpy():
    rng = np.random.default_rng(3)
    n = 50
    L = rng.normal(size=(n, 9))
    S = rng.normal(size=(n, 6))
    G = np.full(n, 2.5)
    sdot = np.zeros((n, 6))
    eps = np.zeros(n)
    solid.stress_rate(n, L, S, G, np.ones(n, bool), sdot, eps)
    for i in range(n):
        Lm = L[i].reshape(3, 3)
        D = 0.5 * (Lm + Lm.T)
        W = 0.5 * (Lm - Lm.T)
        Dd = D - np.trace(D) / 3 * np.eye(3)
        Sm = to_tensor(S[i])
        want = 2 * G[i] * Dd + W @ Sm - Sm @ W
        assert np.allclose(to_tensor(sdot[i]), want, atol=1e-12)
        assert eps[i] == pytest.approx(np.sqrt(2 / 3 * np.sum(Dd * Dd)), rel=1e-12)


def test_a_rigid_spin_only_rotates_the_stress():
    """v = omega z x r: D = 0, so S(t) = R(t) S0 R(t)^T exactly; integrate the rate."""
    w = 3.0
    L = np.zeros((1, 9))
    L[0, 1], L[0, 3] = -w, w          # dvx/dy = -w, dvy/dx = w
    S = np.array([[1.0, -0.5, -0.5, 0.3, 0.0, 0.0]])
    S0 = to_tensor(S[0])
    sdot, dt, t = np.zeros((1, 6)), 1e-4, 0.0
    for _ in range(2000):       # midpoint steps of the linear ODE
        solid.stress_rate(1, L, S, np.array([1.0]), np.ones(1, bool), sdot, np.zeros(1))
        half = S + 0.5 * dt * sdot
        solid.stress_rate(1, L, half, np.array([1.0]), np.ones(1, bool), sdot, np.zeros(1))
        S = S + dt * sdot
        t += dt
    c, s = np.cos(w * t), np.sin(w * t)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    assert np.allclose(to_tensor(S[0]), R @ S0 @ R.T, atol=1e-6)


def rr(S, back, eps_p, G, xs, ys, kin, src=0.0, srp=1.0, rate=0.0):
    """solid.radial_return with one hardening table shared by every row."""
    n = S.shape[0]
    dwp = np.zeros(n)
    solid.radial_return(n, S, back, eps_p, np.full(n, G), np.zeros(n, np.int64),
                        np.full(n, len(xs), np.int64), np.array(xs, float), np.array(ys, float),
                        np.full(n, kin), np.full(n, src), np.full(n, srp), np.full(n, rate),
                        np.ones(n, bool), dwp)
    return dwp


@pytest.mark.parametrize("beta", [1.0, 0.0, 0.4])
def test_radial_return_against_closed_form(beta):
    """Linear mixed hardening (*MAT_PLASTIC_KINEMATIC): d eps_p = (q - sigma_y) /
    (3 G + E_p); the returned S - alpha is the trial one scaled onto the new surface, alpha
    gains (1 - beta) 2/3 E_p d eps_p n."""
    rng = np.random.default_rng(7)
    n = 40
    S = rng.normal(scale=300.0, size=(n, 6))
    S[:, :3] -= S[:, :3].mean(axis=1, keepdims=True)   # deviatoric
    back = np.zeros((n, 6))
    eps_p = np.zeros(n)
    G, sig0, ep = 80.0e3, 250.0, 2.0e3
    S0 = S.copy()
    rr(S, back, eps_p, G, [0.0, 1.0], [sig0, sig0 + beta * ep], (1 - beta) * ep)
    q0 = solid.von_mises(S0)
    for i in range(n):
        if q0[i] <= 250.0:
            assert np.array_equal(S[i], S0[i]) and eps_p[i] == 0
            continue
        dl = (q0[i] - 250.0) / (3 * G + ep)
        assert eps_p[i] == pytest.approx(dl, rel=1e-12)
        xi = S[i] - back[i]
        q = solid.von_mises(xi[None])[0]
        assert q == pytest.approx(250.0 + beta * ep * dl, rel=1e-10)   # on the surface
        assert np.allclose(xi / q, S0[i] / q0[i], rtol=1e-10)          # radial
        nrm = 1.5 * S0[i] / q0[i]
        assert np.allclose(back[i], (1 - beta) * 2 / 3 * ep * dl * nrm, rtol=1e-10,
                           atol=1e-12)
    assert (q0 > 250.0).sum() > 10


def test_radial_return_on_a_piecewise_curve():
    """*MAT_024 / *MAT_010 tables: the return lands exactly on the curve, across segment
    boundaries and past the last point (extrapolated): q_trial - 3 G d = sigma_y(d),
    checked against a bisection on the curve."""
    xs, ys = [0.0, 0.01, 0.05, 0.2], [200.0, 260.0, 300.0, 330.0]
    G = 26.0e3

    def curve(e):
        if e >= xs[-1]:
            return ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (e - xs[-1])
        return float(np.interp(e, xs, ys))
    for q_trial in (150.0, 900.0, 2000.0, 4000.0, 13000.0):
        S = np.array([[q_trial / 1.5 * 1.0, -q_trial / 3.0, -q_trial / 3.0, 0, 0, 0]])
        S[0, :3] -= S[0, :3].mean()
        q0 = solid.von_mises(S)[0]
        eps = np.zeros(1)
        rr(S, np.zeros((1, 6)), eps, G, xs, ys, 0.0)
        if q0 <= 200.0:
            assert eps[0] == 0
            continue
        lo, hi = 0.0, q0 / (3 * G)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if q0 - 3 * G * mid > curve(mid) else (lo, mid)
        assert eps[0] == pytest.approx(lo, rel=1e-9)
        assert solid.von_mises(S)[0] == pytest.approx(curve(eps[0]), rel=1e-9)


def test_cowper_symonds_raises_the_yield():
    S = np.array([[400.0, -200.0, -200.0, 0, 0, 0]])
    out = []
    for rate in (0.0, 40.0):
        s, e = S.copy(), np.zeros(1)
        rr(s, np.zeros((1, 6)), e, 1.0e5, [0.0, 1.0], [250.0, 250.0], 0.0, src=40.0, srp=5.0,
           rate=rate)
        out.append(solid.von_mises(s)[0])
    # eps_dot = SRC: factor 1 + 1^(1/5) = 2
    assert out[0] == pytest.approx(250.0) and out[1] == pytest.approx(500.0)


# ------------------------------------------------------------------ a bar: wave speed, energy

E, NU, RO, C_L = V.E, V.NU, V.RO, V.C_L   # 5856 m/s, uniaxial strain


def bar_deck(tmp_path):
    return V.bar_deck(tmp_path / "bar.k")


@pytest.fixture(scope="module")
def bar_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bar")
    r = sphdyna("run", bar_deck(tmp), "--out", tmp / "o")
    assert r.returncode == 0, r.stderr
    return tmp / "o"


def test_elastic_wave_speed(bar_run):
    """The front travels at c = sqrt((K + 4G/3)/rho) to within 2 %: its speed between the
    states at 4e-5 s and 1e-4 s (the start-up offset cancels)."""
    speed = V.wave_speed(read_pvd(bar_run / "bar.pvd"))
    assert speed == pytest.approx(C_L, rel=0.02), (speed, C_L)


def test_elastic_energy_is_conserved(tmp_path):
    """The same free bar vibrating in its first mode, v = v0 cos(pi x / L) at t = 0: over a
    quarter period the kinetic energy goes into strain energy (internal) and the total
    stays within 1e-3 of the initial one."""
    r = sphdyna("run", V.mode_deck(tmp_path / "mode.k"), "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rows = V.glstat(tmp_path / "o", "mode")
    ke = np.array([float(r["kinetic_energy"]) for r in rows])
    assert ke[-1] < 0.2 * ke[0]   # a quarter period: the energy is in the stress field
    assert V.energy_drift(rows) < 1e-3
    assert all(float(r["plastic_work"]) == 0.0 for r in rows)


def test_stress_fields_in_the_states(bar_run):
    # at t = 4e-5 the pulse (0.2 m long: the moving 0.1 m and its release from the free end
    # at x = 0) lies between x = 0.135 and 0.334
    t, state = min(read_pvd(bar_run / "bar.pvd"), key=lambda s: abs(s[0] - 4e-5))
    m = meshio.read(state)
    for name, width in (("stress", 6), ("stress_rate", 6)):
        assert m.point_data[name].shape == (m.points.shape[0], width)
    s = m.point_data["stress"]
    # behind the front the bar moves at v0/2 in uniaxial compression: sigma_xx = -rho c v0/2
    behind = (m.points[:, 0] > 0.17) & (m.points[:, 0] < 0.3)
    assert np.median(s[behind, 0]) == pytest.approx(-RO * C_L * 0.5, rel=0.05)
    assert np.allclose(m.point_data["effective_plastic_strain"], 0.0)
    vm = m.point_data["von_mises"]
    assert np.all(vm >= 0) and np.isfinite(vm).all()


def test_a_perfectly_plastic_bar_holds_its_stress_on_the_yield_surface(tmp_path):
    """The strip of test_elastic_wave_speed as *MAT_PLASTIC_KINEMATIC with SIGY = 5 MPa and
    no hardening: the elastic pulse would carry a von Mises stress of (1 - 2 nu) / (1 - nu)
    rho c v0 / 2 = 13.1 MPa in uniaxial strain, so the bar yields, and every yielding
    particle's stress lies on the yield surface: von Mises = SIGY (the radial return's
    closed form) to round-off, none above it."""
    sigy = 5.0e6
    deck = V.bar_deck(tmp_path / "bar.k")
    text = open(deck).read().replace("*MAT_ELASTIC\n" + f10(1, RO, E, NU),
                                     "*MAT_PLASTIC_KINEMATIC\n" + f10(1, RO, E, NU, sigy, 0.0))
    assert "*MAT_PLASTIC_KINEMATIC" in text
    open(deck, "w").write(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    m = meshio.read(read_pvd(tmp_path / "o" / "bar.pvd")[-1][1])
    vm, eps = m.point_data["von_mises"], m.point_data["effective_plastic_strain"]
    assert (eps > 0).sum() > 100
    assert vm.max() == pytest.approx(sigy, rel=1e-6)
    assert np.median(vm[eps > 0]) > 0.9 * sigy


# ------------------------------------------------------------------ LS-DYNA's 2D SPH unit test

def test_lsdyna_unit_test_runs_unchanged(tmp_path):
    """tests/decks/unit_test_2d.k (LS-DYNA's 2D SPH unit test: 25 aluminium particles,
    *MAT_PLASTIC_KINEMATIC, 50 into a rigid wall) runs as written. Most of the kinetic
    energy turns into plastic work; no particle passes the wall; at the end kinetic +
    internal + stonewall energy is within LS-DYNA's own balance on this deck (its glstat
    energy ratio falls monotonically to 0.9503: |ratio - 1| < 0.0497 at the end; ours ends
    at 1.032, with a peak of 1.066 in the impact)."""
    r = sphdyna("run", os.path.join(DECKS, "unit_test_2d.k"), "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / "unit_test_2d_glstat.csv")))
    ke0 = float(rows[0]["kinetic_energy"])
    assert ke0 == pytest.approx(0.5 * 25 * 1.092740e-4 * 50.0 ** 2, rel=1e-5)
    assert abs(float(rows[-1]["energy_ratio"]) - 1.0) < 1.0 - 0.9503
    wp = float(rows[-1]["plastic_work"])
    assert 0.5 * ke0 < wp < ke0
    states = read_pvd(tmp_path / "unit_test_2d.pvd")
    for _, f in states:
        assert meshio.read(f).points[:, 0].min() > 0.0
    last = meshio.read(states[-1][1])
    assert last.point_data["effective_plastic_strain"].max() > 0.01


def _lsdyna_states(path):
    """(times, node ids, x0, pressure, plastic strain, internal energy, density, velocity)
    of a d3plot's SPH particles, in ascending node id (lasso-python's reader)."""
    from lasso.dyna import D3plot
    a = D3plot(str(path)).arrays
    idx = a["sph_node_indexes"]
    nid = a["node_ids"][idx]
    o = np.argsort(nid)
    s = a["sph_stress"]
    return dict(t=np.asarray(a["timesteps"]), nid=nid[o], x0=a["node_coordinates"][idx][o],
                p=-(s[..., 0] + s[..., 1] + s[..., 2])[:, o] / 3.0,
                eps=a["sph_effective_plastic_strain"][:, o], ie=a["sph_internal_energy"][:, o],
                rho=a["sph_density"][:, o], v=a["node_velocity"][:, idx][:, o])


@pytest.mark.slow
def test_lsdyna_unit_test_against_lsdyna(tmp_path):
    """LS-DYNA R12.2.1's own run of its 2D SPH unit test (tests/data/lsdyna_r12_sph_test:
    its d3plot; its d3hsp and glstat give the step 5.4722e-5, 640 cycles): our first step
    within 0.1 % of its, at most 1.2 x its cycles, the peak effective plastic strain within
    20 % of its 0.0416 and in its column (node 1002042, the middle row's second particle
    from the wall; columns = particles grouped by initial x), no particle with negative
    internal energy (none of LS-DYNA's), and the particles' pressures at its state times after the impact closer
    to its pressures (RMS over particles and states) than the pressure K (rho/rho0 - 1)
    of its own density is: the density-based law it does not use. With its stonewall
    (*RIGIDWALL_PLANAR) the centre of mass leaves at LS-DYNA's +4.544 and the wall takes
    its stonewall energy 1.003 (glstat), each to 5 % (measured +4.64, 1.023)."""
    pytest.importorskip("lasso.dyna")
    r = sphdyna("run", LSDYNA_TEST, "--out", tmp_path, "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / "sph_test_glstat.csv")))
    assert float(rows[1]["dt"]) == pytest.approx(5.4722e-5, rel=1e-3)
    assert int(rows[-1]["cycle"]) <= 1.2 * 640
    ref = _lsdyna_states(os.path.join(HERE, "data", "lsdyna_r12_sph_test", "d3plot"))
    ours = _lsdyna_states(tmp_path / "sph_test.d3plot")
    assert np.array_equal(ref["nid"], ours["nid"])
    k = [int(np.argmin(np.abs(ours["t"] - t))) for t in ref["t"]]
    assert np.allclose(ours["t"][k], ref["t"], atol=1e-4)
    col = np.unique(np.round(ref["x0"][:, 0], 4), return_inverse=True)[1]
    i_ref = int(np.argmax(ref["eps"][-1]))
    i_our = int(np.argmax(ours["eps"][k[-1]]))
    assert ref["nid"][i_ref] == 1002042 and col[i_ref] == 1
    assert ours["eps"][k[-1]].max() == pytest.approx(ref["eps"][-1].max(), rel=0.2)
    assert col[i_our] == col[i_ref]
    assert (ref["ie"][-1] >= 0).all() and (ours["ie"][k[-1]] >= 0).all()
    after = [j for j, t in enumerate(ref["t"]) if t > 0.0105]     # the wall acts at 0.00996
    diff = np.concatenate([ours["p"][k[j]] - ref["p"][j] for j in after])
    e, nu, rho0 = 68900.0, 0.33, 0.00271
    bulk = e / (3 * (1 - 2 * nu))
    law = np.concatenate([bulk * (ref["rho"][j] / rho0 - 1) - ref["p"][j] for j in after])
    rms, rms_law = np.sqrt(np.mean(diff ** 2)), np.sqrt(np.mean(law ** 2))
    assert rms < rms_law, (rms, rms_law)
    last = meshio.read(read_pvd(tmp_path / "sph_test.pvd")[-1][1]).point_data
    vx = float((last["mass"] * last["velocity"][:, 0]).sum() / last["mass"].sum())
    assert vx == pytest.approx(4.544, rel=0.05)
    assert float(rows[-1]["stonewall_energy"]) == pytest.approx(1.003, rel=0.05)


LSDYNA_TEST = os.path.join(HERE, "data", "lsdyna_r12_sph_test", "sph_test.k")


def test_solid_step_is_lsdyna_s():
    """LS-DYNA R12.2.1's d3hsp of its 2D SPH unit test: initial smoothing length 0.2476504
    (part 101), bulk viscosity Q1 1.5, Q2 0.06, and every particle's step 5.4722E-05 at
    t = 0; TSSFAC 0.9. Ours: TSSFAC x 1.6 h / (Q + sqrt(Q^2 + c^2)), Q = Q2 c at rest, c
    the plane-strain longitudinal speed sqrt((K + 4G/3) / rho)."""
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    from sphdyna.engine.loop import Simulation
    cfg, st = setup.build(read_deck(LSDYNA_TEST, {}, for_run=True))
    assert (cfg.terms.beta, cfg.terms.alpha, cfg.time.tssfac) == (1.5, 0.06, 0.9)
    assert np.allclose(st.h, 0.2476504, rtol=1e-5)     # d3hsp prints single precision
    sim = Simulation(cfg, st)
    e, nu, ro = 68900.0, 0.33, 0.00271
    c = np.sqrt(e * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * ro))
    assert np.allclose(sim.c_all[:st.n], c, rtol=1e-12)
    q = 0.06 * c
    dt = sim.stable_dt()
    assert dt == pytest.approx(0.9 * 1.6 * st.h[0] / (q + np.sqrt(q * q + c * c)), rel=1e-12)
    assert dt == pytest.approx(5.4722e-5, rel=1e-4)          # d3hsp's five digits


def test_solid_step_in_compression_and_expansion():
    """solid.signal_dt: the bulk viscosity Q = Q2 c + Q1 l |tr D| (l = 1.6 h) shortens the
    step of a compressed particle; an expanding one has Q = 0, l / c (LS-DYNA's glstat on
    its unit test: 5.8077e-5 = 0.9 x 1.6 h / c once every particle expands); a particle
    faster than 0.19 c is bounded by its advection, 0.3 h / |v|."""
    h, c = np.array([0.25, 0.25]), np.array([6000.0, 6000.0])
    v = np.zeros((2, 3))
    L = np.zeros((2, 9))
    L[:, 0] = -40.0                      # tr D = -40: Q = 0.06 x 6000 + 1.5 x 0.4 x 40 = 384
    got = solid.signal_dt(2, h, c, L, v, 1.5, 0.06, np.ones(2, bool))
    assert got == pytest.approx(0.4 / (384.0 + np.sqrt(384.0 ** 2 + 6000.0 ** 2)), rel=1e-12)
    L[1, 0] = 40.0                       # row 1 expands: l / c, the longer step
    L[0, 0] = 40.0
    got = solid.signal_dt(2, h, c, L, v, 1.5, 0.06, np.ones(2, bool))
    assert got == pytest.approx(0.4 / 6000.0, rel=1e-12)
    v[0, 0] = 8000.0                     # a particle outrunning its waves: 0.3 h / |v|
    got = solid.signal_dt(2, h, c, L, v, 1.5, 0.06, np.ones(2, bool))
    assert got == pytest.approx(0.3 * 0.25 / 8000.0, rel=1e-12)
    v[0, 0] = 1100.0                     # 0.3 h / |v| = 6.8e-5, above l / c: still l / c
    got = solid.signal_dt(2, h, c, L, v, 1.5, 0.06, np.ones(2, bool))
    assert got == pytest.approx(0.4 / 6000.0, rel=1e-12)


@pytest.mark.parametrize("erode", [0, 1])
def test_plastic_strain_failure(tmp_path, erode):
    """*MAT_PLASTIC_KINEMATIC FS: a particle fails when its effective plastic strain
    reaches FS (the unit test's peak is about 0.06; FS = 0.03). A failed particle carries
    no deviatoric stress and its plastic strain stops growing; every particle at or past
    FS has failed and none below it; the log counts them; with *CONTROL_SPH IEROD 1 they
    are deactivated too."""
    text = open(os.path.join(DECKS, "unit_test_2d.k")).read()
    fs_line = "       1.0\n       0.0       0.0       0.0       0.0"
    assert text.count(fs_line) == 2
    text = text.replace(fs_line, "       1.0\n       0.0       0.0      0.03       0.0")
    if erode:
        sph = "         0         0       0.0         2         0         0       0.0       0.0"
        assert sph in text
        text = text.replace(sph, sph + "\n" + "         0" * 4 + "         1")
    p = tmp_path / "fs.k"
    p.write_text(text)
    r = sphdyna("run", p, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    _, last = read_pvd(tmp_path / "o" / "fs.pvd")[-1]
    m = meshio.read(last)
    failed = m.point_data["failed"].astype(bool)
    eps = m.point_data["effective_plastic_strain"]
    assert 0 < failed.sum() < failed.size
    assert np.all(eps[failed] >= 0.03) and np.all(eps[~failed] < 0.03)
    assert np.all(eps[failed] < 0.03 + 0.01)   # it stopped growing at failure
    assert np.all(m.point_data["von_mises"][failed] == 0.0)
    assert f"{int(failed.sum())} in all" in r.stdout + r.stderr
    assert "plastic strain FS/FAIL" in r.stdout + r.stderr
    active = m.point_data["active"].astype(bool)
    assert np.array_equal(~active, failed) if erode else active.all()


# ------------------------------------------------------------------ one plastic law, six cards

E_AL, NU_AL, RO_AL, SY_AL = 68900.0, 0.33, 0.00271, 117.0
K_AL = E_AL / (3 * (1 - 2 * NU_AL))
G_AL = E_AL / (2 * (1 + NU_AL))
CARDS = {
    "mat003": f"*MAT_PLASTIC_KINEMATIC\n{f10(1, RO_AL, E_AL, NU_AL, SY_AL, 0.0, 1.0)}\n",
    "mat012": f"*MAT_ISOTROPIC_ELASTIC_PLASTIC\n{f10(1, RO_AL, G_AL, SY_AL, 0.0, K_AL)}\n",
    "mat024": f"*MAT_PIECEWISE_LINEAR_PLASTICITY\n{f10(1, RO_AL, E_AL, NU_AL, SY_AL)}\n",
    "mat024_table": f"*MAT_024\n{f10(1, RO_AL, E_AL, NU_AL)}\n{f10()}\n{f10(0.0, 1.0)}\n"
                    f"{f10(SY_AL, SY_AL)}\n",
    "mat024_lcss": f"*MAT_024\n{f10(1, RO_AL, E_AL, NU_AL)}\n{f10(None, None, 77)}\n"
                   f"*DEFINE_CURVE\n{f10(77)}\n{0.0:>20}{SY_AL:>20}\n{1.0:>20}{SY_AL:>20}\n",
    "mat010": f"*MAT_010\n{f10(1, RO_AL, G_AL, SY_AL)}\n*EOS_LINEAR_POLYNOMIAL\n"
              f"{f10(9, 0.0, K_AL)}\n",
}


@pytest.fixture(scope="module")
def plastic_runs(tmp_path_factory):
    """The unit test with its *MAT_PLASTIC_KINEMATIC (BETA 1, ETAN 0: perfectly plastic)
    written as each of the plastic materials: one law, six cards, one answer."""
    tmp = tmp_path_factory.mktemp("plastic")
    base = open(os.path.join(DECKS, "unit_test_2d.k")).read()
    head, rest = base.split("*MAT_PLASTIC_KINEMATIC", 1)
    rest = rest.split("*INITIAL_VELOCITY", 1)[1]
    out = {}
    for name, card in CARDS.items():
        text = head + card + "*INITIAL_VELOCITY" + rest
        if name == "mat010":
            text = text.replace("       101       101         1         0",
                                "       101       101         1         9")
        text = text.replace("     0.035", "     0.015")
        out[name] = _last_state(tmp, name, text)
    return out


def _last_state(tmp, name, text):
    """Run the deck text as tmp/<name>.k; its last state."""
    p = tmp / f"{name}.k"
    p.write_text(text)
    r = sphdyna("run", p, "--out", tmp / name)
    assert r.returncode == 0, (name, r.stderr[-2000:])
    _, last = read_pvd(tmp / name / f"{name}.pvd")[-1]
    return meshio.read(last)


def assert_same_answer(a, b, rtol=1e-6, scale=1e-9, v_scale=None):
    """Two runs of one law as two cards: the same plastic strain, velocity, density and
    positions, particle by particle (to rtol, and to scale x the field's largest value)."""
    order_a = np.argsort(a.point_data["node_id"])
    order_b = np.argsort(b.point_data["node_id"])
    assert a.point_data["effective_plastic_strain"].max() > 0.01
    for field in ("effective_plastic_strain", "velocity", "density"):
        fa = a.point_data[field][order_a]
        fb = b.point_data[field][order_b]
        big = v_scale if field == "velocity" and v_scale else np.abs(fa).max()
        assert np.allclose(fa, fb, rtol=rtol, atol=scale * big), field
    assert np.allclose(a.points[order_a], b.points[order_b], rtol=0, atol=scale)


def assert_same_law(runs, name):
    """The cards without an EOS are one law, to round-off. *MAT_010's pressure is its
    EOS's, p = K mu (mu = rho/rho0 - 1; LS-DYNA's *EOS_LINEAR_POLYNOMIAL with C1 = K),
    where the others integrate p hypoelastically, dp = -K tr(D) dt, which with the
    continuity density is K ln(1 + mu): the two differ by K mu^2 / 2, a fraction mu / 2 of
    the pressure. So *MAT_010 gives its own pressure law exactly and the others' answer to
    within the largest |mu| of the run: of each field's largest value, of the impact speed
    (50) for the velocities."""
    ref, run = runs["mat003"], runs[name]
    if name != "mat010":
        assert_same_answer(ref, run)
        return
    mu = run.point_data["density"] / RO_AL - 1.0
    assert np.allclose(run.point_data["pressure"], K_AL * mu, rtol=1e-9, atol=1e-9 * K_AL)
    mu_max = float(np.abs(mu).max())
    assert_same_answer(ref, run, rtol=0.0, scale=mu_max, v_scale=50.0)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in CARDS if n != "mat003"])
def test_every_plastic_card_gives_the_same_answer(plastic_runs, name):
    assert_same_law(plastic_runs, name)


@pytest.fixture(scope="module")
def plastic_runs_3d(tmp_path_factory):
    """The same law in 3D: a 4 x 4 x 4 aluminium block (mm, ms, g units as the unit test)
    at 50 into a rigid wall, written as each plastic card."""
    tmp = tmp_path_factory.mktemp("plastic3d")
    out = {}
    for name, card in CARDS.items():
        eos = "         9" if name == "mat010" else "          "
        text = "\n".join([
            "*KEYWORD", "*CONTROL_TERMINATION", f10(0.01), "*CONTROL_SPH",
            f10(1, None, None, 3), "*DATABASE_BINARY_D3PLOT", f10(0.005), "*PART", "block",
            f10(1, 1, 1) + eos, "*SECTION_SPH", f10(1, 1.2), card.rstrip("\n"),
            "*DEFINE_SPH_MESH_BOX", f10(0.2, 0.0, 0.0, 0.8, 0.8, 0.8), f10(1, 4, 4, 4),
            "*INITIAL_VELOCITY", f10(0), f10(-50.0),
            "*RIGIDWALL_PLANAR", f10(0), f10(0.0, 0.0, 0.0, 1.0, 0.0, 0.0), "*END"]) + "\n"
        out[name] = _last_state(tmp, name, text)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in CARDS if n != "mat003"])
def test_every_plastic_card_gives_the_same_answer_in_3d(plastic_runs_3d, name):
    assert_same_law(plastic_runs_3d, name)


# ------------------------------------------------------------------ Johnson-Cook

def jc_table(a=90e6, b=292e6, n=0.31, c=0.025, m=1.09, tm=1356.0, tr=293.0, epso=1.0,
             cp=383.0, pc=-np.inf, spall=1.0, d=(0.0, 0.0, 0.0, 0.0, 0.0), efmin=0.0):
    row = np.zeros(solid.NJC)
    row[[solid.JA, solid.JB, solid.JN, solid.JC, solid.JM, solid.JTM, solid.JTR]] = \
        a, b, n, c, m, tm, tr
    row[solid.JEPSO], row[solid.JCP], row[solid.JPC], row[solid.JSPALL] = epso, cp, pc, spall
    row[[solid.JD1, solid.JD2, solid.JD3, solid.JD4, solid.JD5]] = d
    row[solid.JEFMIN] = efmin
    return row[None, :]


def jc(S, eps_p, temp, dmg, p=0.0, rate=0.0, G=46e9, rho=8960.0, **kw):
    n = S.shape[0]
    failed = np.zeros(n, bool)
    dwp = np.zeros(n)
    pcut = np.full(n, -np.inf)
    Gs = np.full(n, G)
    solid.jc_return(n, S, eps_p, Gs, np.zeros(n, np.int64), jc_table(**kw), np.full(n, rho),
                    np.full(n, p), pcut, np.full(n, rate), temp, dmg, failed, np.ones(n, bool),
                    dwp)
    return failed, dwp, pcut, Gs


def test_johnson_cook_return_lands_on_the_surface():
    """Johnson & Cook's OFHC copper: after the return q = (A + B eps_p^N)(1 + C ln eps*)
    (1 - T*^M) at the new eps_p, and q_trial - 3 G d eps_p = q; the temperature rises by
    the plastic work / (rho CP)."""
    G, rho, cp = 46e9, 8960.0, 383.0
    for q_trial, e0, T0, rate in ((4e8, 0.0, 293.0, 0.0), (9e8, 0.3, 500.0, 1e3),
                                  (3e8, 0.05, 293.0, 10.0)):
        S = np.array([[q_trial / 1.5, -q_trial / 3.0, -q_trial / 3.0, 0, 0, 0]])
        S[0, :3] -= S[0, :3].mean()
        q0 = solid.von_mises(S)[0]
        eps, temp, dmg = np.array([e0]), np.array([T0]), np.zeros(1)
        _, dwp, _, _ = jc(S, eps, temp, dmg, rate=rate, G=G, rho=rho)
        ts = (T0 - 293.0) / (1356.0 - 293.0)
        fr = 1 + 0.025 * np.log(max(rate, 1.0))
        ft = 1 - ts ** 1.09 if ts > 0 else 1.0
        y = (90e6 + 292e6 * eps[0] ** 0.31) * fr * ft
        assert eps[0] > e0
        assert solid.von_mises(S)[0] == pytest.approx(y, rel=1e-9)
        assert q0 - 3 * G * (eps[0] - e0) == pytest.approx(y, rel=1e-9)
        assert temp[0] - T0 == pytest.approx(dwp[0] / (rho * cp), rel=1e-12)


def test_johnson_cook_damage_and_failure():
    """eps_f = D1 + D2 exp(D3 sigma*) at sigma* = -p/q (no rate, no temperature terms):
    D grows by d eps_p / eps_f; at D >= 1 the particle fails: no shear, no tension."""
    d = (0.54, 4.89, -3.03, 0.0, 0.0)
    S = np.array([[6e8, -3e8, -3e8, 0, 0, 0]])
    eps, temp, dmg = np.zeros(1), np.array([293.0]), np.zeros(1)
    failed, _, pcut, Gs = jc(S, eps, temp, dmg, p=-1e8, d=d, m=0.0)
    q = solid.von_mises(S)[0]
    ef = 0.54 + 4.89 * np.exp(-3.03 * (1e8 / q))
    assert dmg[0] == pytest.approx(eps[0] / ef, rel=1e-9) and not failed[0]
    dmg[:] = 0.999
    S = np.array([[6e8, -3e8, -3e8, 0, 0, 0]])
    failed, _, pcut, Gs = jc(S, eps, temp, dmg, p=-1e8, d=d, m=0.0)
    assert failed[0] and np.all(S == 0) and pcut[0] == 0.0 and Gs[0] == 0.0


def test_johnson_cook_spall():
    S = np.zeros((2, 6))
    eps, temp, dmg = np.zeros(2), np.full(2, 293.0), np.zeros(2)
    failed, *_ = jc(S, eps, temp, dmg, p=-2e9, pc=-1e9, spall=2.0)
    assert failed.all()       # the largest principal stress 2e9 >= -PC
    S = np.zeros((2, 6))
    failed, *_ = jc(S, eps, temp, dmg.copy() * 0, p=-0.5e9, pc=-1e9, spall=3.0)
    assert not failed.any()   # p = -0.5e9 is above PC


def test_largest_principal_stress_against_numpy():
    rng = np.random.default_rng(11)
    for _ in range(200):
        v = rng.normal(size=6) * rng.choice([1e-3, 1.0, 1e9])
        want = np.linalg.eigvalsh(to_tensor(v)).max()
        assert solid._max_principal.py_func(*v) == pytest.approx(want, rel=1e-9,
                                                                 abs=1e-9 * abs(v).max())
    assert solid._max_principal.py_func(3.0, -1.0, 2.0, 0.0, 0.0, 0.0) == 3.0


def test_johnson_cook_copper_rod_hits_a_wall(tmp_path):
    """Johnson & Cook's OFHC copper (*MAT_JOHNSON_COOK with *EOS_GRUNEISEN), a 2D rod at
    190 m/s onto a rigid wall: it runs, yields, heats by exactly its plastic work
    (sum m CP (T - TR) = glstat's plastic_work) and keeps its total energy to 1e-3 until
    the wall acts. The stonewall's energy (the work of its impulses) then has an error of
    the order of the step: total + stonewall energy ends 0.94 % above the start at
    TSSFAC 0.9, 0.16 % at 0.3; bounded here by LS-DYNA's own balance on its SPH unit test
    (energy ratio 0.9503 at the end)."""
    nx, ny, dx = 8, 40, 0.0005
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(2.0e-5), "*CONTROL_SPH",
             f10(1, None, None, 2), "*DATABASE_BINARY_D3PLOT", f10(1.0e-5),
             "*DATABASE_GLSTAT", f10(1.0e-6), "*PART", "rod", f10(1, 1, 1, 1),
             "*SECTION_SPH", f10(1, 1.2),
             "*MAT_JOHNSON_COOK", f10(1, 8960.0, 46.0e9),
             f10(90.0e6, 292.0e6, 0.31, 0.025, 1.09, 1356.0, 293.0, 1.0),
             f10(383.0, None, 1.0),
             "*EOS_GRUNEISEN", f10(1, 3940.0, 1.49, 0.0, 0.0, 1.96),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0002, 0.0, nx * dx, ny * dx, 1.0),
             f10(1, nx, ny, 1),
             "*INITIAL_VELOCITY", f10(0), f10(0.0, -190.0),
             "*RIGIDWALL_PLANAR", f10(0), f10(0.0, 0.0, 0.0, 0.0, 1.0, 0.0), "*END"]
    p = tmp_path / "rod.k"
    p.write_text("\n".join(lines) + "\n")
    r = sphdyna("run", p, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / "o" / "rod_glstat.csv")))
    te = np.array([float(r["total_energy"]) for r in rows])
    wall = np.array([float(r["stonewall_energy"]) for r in rows]) > 0.0
    free = np.arange(len(rows)) < np.flatnonzero(wall)[0]
    assert free.sum() >= 2
    assert np.max(np.abs(te[free] - te[0])) < 1e-3 * te[0], (te - te[0]) / te[0]
    assert np.max(np.abs(te - te[0])) < (1.0 - 0.9503) * te[0], (te - te[0]) / te[0]
    wp = float(rows[-1]["plastic_work"])
    ke0 = float(rows[0]["kinetic_energy"])
    assert 0.05 * ke0 < wp < ke0
    _, last = read_pvd(tmp_path / "o" / "rod.pvd")[-1]
    m = meshio.read(last)
    heat = np.sum(m.point_data["mass"] * 383.0 * (m.point_data["temperature"] - 293.0))
    assert heat == pytest.approx(wp, rel=1e-9)
    assert m.point_data["effective_plastic_strain"].max() > 0.05
    assert not m.point_data["failed"].any()


# ------------------------------------------------------------------ the tensile instability

@pytest.mark.slow
def test_rubber_rings_break_without_and_keep_with_artificial_stress(tmp_path):
    """decks/rubber_rings_2d.k (Gray, Monaghan & Swift 2001): standard SPH pairs and tears
    the rings in tension, and the run warns, naming the cure; with the artificial stress
    (eps 0.3) the lattice holds. Measured: 7.4 % paired, minimum pair 0.017 x initial
    without; 0.0 %, 0.62 x with."""
    plain, _ = V.run_rings(str(tmp_path / "plain"), 0.0)
    cured, _ = V.run_rings(str(tmp_path / "cured"), 0.3)
    assert plain.ok and cured.ok, (plain.message, cured.message)
    assert plain.paired > 2.0 and plain.pairing_warned
    assert any("artificial_stress = 0.3" in w for w in plain.warnings)
    assert cured.paired < 0.5 and not cured.pairing_warned and cured.min_pair > 0.3


# ------------------------------------------------------------------ published solid cases

@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "the central difference gives 26.04 mm / 14.0 mm (26.07 / 14.0 at TSSFAC 0.3 and 0.6: "
    "not the step); the predictor-corrector's 26.53 / 11.67 took its forces from a stress "
    "predicted past the yield surface (forces of the unreturned trial stress: 27.55 / 9.25)"))
def test_taylor_bar_against_the_published_comparison(tmp_path):
    """decks/taylor_bar_3d.k: 42CrMo4 steel at 287 m/s (Johnson-Cook, adiabatic heating),
    a quarter bar of 4,212 particles. DynELA and Abaqus give a final length of 26.52-26.56
    mm and an impact-face diameter of 11.15-11.22 mm (the face measured to the outer
    particles plus half a spacing, which puts the undeformed face at 6.72 mm for 6.40).
    Measured with LS-DYNA's central difference: 26.04 and 14.0, plastic work 0.96 of the
    impact energy, peak plastic strain 2.6, temperature 775 C: softer than the published
    bar, its thermal softening amplifying it; open (docs/theory.md)."""
    res = V.run_taylor(str(tmp_path / "o"))
    assert res["run"].ok, res["run"].message
    lengths = [v[0] for v in TAYLOR_REF.values()]
    faces = [v[1] for v in TAYLOR_REF.values()]
    assert res["length"] == pytest.approx(np.mean(lengths), rel=0.01)
    assert res["face"] == pytest.approx(np.mean(faces), rel=0.06)
    assert res["drift"] < 1e-3
    assert 0.8 < res["wp"] < 1.0          # the impact energy goes into plastic work
    assert res["epsp"] > 1.0 and res["temp"] > 300.0


@pytest.mark.slow
def test_oscillating_plate_against_theory_and_pysph(tmp_path):
    """decks/oscillating_plate_2d.k at PySPH's own setting (tip speed 0.05 sqrt(K/rho)),
    FORM 1: the period is 13.1 % above thin-plate theory (10.7 % with the predictor-
    corrector and its 5 x shorter step), PySPH's example as shipped 14.0 %
    (sphdyna/measure/data/pysph_oscillating_plate.csv); the amplitudes agree to 0.1 %
    (1.4 % before)."""
    res = V.run_plate(str(tmp_path / "o"), form=1, vf=0.05, periods=1.25)
    assert res["run"].ok, res["run"].message
    peer = V.pysph_plate()
    assert peer["error"] == pytest.approx(0.140, abs=0.002)
    # measured +0.1314 (period above theory, as every SPH plate here): +-0.005, a platform's
    # other rounding on a deterministic run; below the peer's error by more than the band
    assert res["error"] == pytest.approx(0.1314, abs=0.005)
    assert res["error"] < peer["error"] - 0.005
    # amplitudes measured 0.11753 against the peer's 0.11742
    assert res["amplitude"] == pytest.approx(peer["amplitude"], rel=0.005)


@pytest.mark.parametrize("form", [0, 1])
def test_renormalised_gradient_is_exact_for_a_linear_field(tmp_path, form):
    """*CONTROL_SPH FORM 1: a 6 x 6 elastic block moving with v = A x has, at t = 0, the
    Jaumann rate 2 G dev(sym A) at every particle, the corner ones included; standard SPH
    (FORM 0) gets it to 1 % in the interior (the lattice's kernel moment at CSLH 1.2 is
    not exactly one) and misses it by more than 10 % at the surface."""
    A = np.array([[0.3, 0.1], [-0.2, 0.5]])
    E, nu, ro, dx = 1.0e7, 0.3, 1000.0, 0.01
    G = E / (2 * (1 + nu))
    nodes, vel, nid = [], [], 0
    for j in range(6):
        for i in range(6):
            nid += 1
            x = np.array([(i + 0.5) * dx, (j + 0.5) * dx])
            nodes.append(f"{nid:>8d}{x[0]:>16.8e}{x[1]:>16.8e}{0.0:>16.8e}")
            v = A @ x
            vel.append(f10(nid, v[0], v[1]))
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(1e-7), "*CONTROL_SPH",
             f10(1, None, None, 2, None, form), "*DATABASE_BINARY_D3PLOT", f10(1.0),
             "*PART", "block", f10(1, 1, 1), "*SECTION_SPH", f10(1, 1.2),
             "*MAT_ELASTIC", f10(1, ro, E, nu), "*NODE", *nodes, "*ELEMENT_SPH",
             *(f"{k:>8d}{1:>8d}{ro * dx * dx:>16.8e}" for k in range(1, nid + 1)),
             "*INITIAL_VELOCITY_NODE", *vel, "*END"]
    p = tmp_path / "block.k"
    p.write_text("\n".join(lines) + "\n")
    r = sphdyna("run", p, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    m = meshio.read(read_pvd(tmp_path / "o" / "block.pvd")[0][1])
    D = 0.5 * (A + A.T)
    tr = np.trace(D) / 3.0
    want = 2 * G * np.array([D[0, 0] - tr, D[1, 1] - tr, -tr, D[0, 1], 0.0, 0.0])
    got = m.point_data["stress_rate"]
    err = np.abs(got - want).max(axis=1) / np.abs(want).max()
    x0 = m.points[:, :2]
    inner = np.all((x0 > 2.4 * dx) & (x0 < 3.6 * dx), axis=1)   # the 4 centre particles
    assert inner.sum() == 4
    if form == 1:
        assert err.max() < 1e-9
    else:
        assert err[inner].max() < 0.01 and err.max() > 0.1


def test_energy_ratio_of_a_solid_without_the_energy_equation(tmp_path):
    """The vibrating bar with no *DATABASE_GLSTAT card (so no EOS needs e and the energy
    equation is off): at a quarter period the kinetic energy is in the stress field, and
    the energy ratio still counts it - glstat's strain_energy, sum V S:S / 4G, plus the
    EOS's compression energy."""
    text = open(V.mode_deck(tmp_path / "mode.k")).read()
    lines = text.splitlines()
    i = lines.index("*DATABASE_GLSTAT")
    deck = tmp_path / "nogl.k"
    deck.write_text("\n".join(lines[:i] + lines[i + 2:]) + "\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rows = V.glstat(tmp_path / "o", "nogl")
    ke = np.array([float(x["kinetic_energy"]) for x in rows])
    se = np.array([float(x["strain_energy"]) for x in rows])
    ce = np.array([float(x["compression_energy"]) for x in rows])
    assert ke[-1] < 0.2 * ke[0] and se[-1] > 0.3 * ke[0]
    assert all(float(x["internal_energy"]) == 0.0 for x in rows)    # e is not integrated
    ratio = np.array([float(x["energy_ratio"]) for x in rows])
    assert np.max(np.abs(ratio - 1.0)) < 2e-3, ratio
    np.testing.assert_allclose((ke + se + ce) / (ke[0] + se[0] + ce[0]), ratio, rtol=1e-9)


# ------------------------------------------------------------------ the stress pass's sums

def _stress_sums_brute_force(n, P, S, R, dp, dim, pid, active, cross, supp, kern, alpha,
                             beta, delta, diffuse, rho0, c0sq, body, qpk, kgc):
    """The stress pass's outputs, each row summed over every other row in vector form
    (solid.py's docstring; the sums gathered from both ends of every pair)."""
    from sphdyna.engine.kernels import dwdr_over_r, w
    from sphdyna.engine.forces import PC, PH, PPR, PRHO, PV, PVISC, PVOL, PX
    m = P.shape[0]
    x, v = P[:, PX:PX + 3], P[:, PV:PV + 3]
    acc, drho, de, divv = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
    nnb, L = np.zeros(n, dtype=np.int64), np.zeros((n, 9))
    for i in range(n):
        if not active[i]:
            continue
        ri, si = P[i, PRHO], to_tensor(S[i]) / P[i, PRHO] ** 2
        a, e, dr, dd, cnt, Li, Mi = np.zeros(3), 0.0, 0.0, 0.0, 0, np.zeros((3, 3)), \
            np.zeros((3, 3))
        for j in range(m):
            if j == i or not active[j] or (not cross and pid[j] != pid[i]):
                continue
            r = x[i] - x[j]
            r2 = r @ r
            hij = 0.5 * (P[i, PH] + P[j, PH])
            if not 0.0 < r2 < (supp * hij) ** 2:
                continue
            rn = np.sqrt(r2)
            if j >= n and rn < qpk * hij:
                fr = dwdr_over_r(qpk * hij, hij, dim, kern) * qpk * hij / rn
            else:
                fr = dwdr_over_r(rn, hij, dim, kern)
            g, vij, rj = fr * r, v[i] - v[j], P[j, PRHO]
            mj, Vj = P[j, PVOL] * rj, P[j, PVOL]
            eta = 1.0 / (r2 + 0.01 * hij * hij)
            fp = P[i, PPR] + P[j, PPR]
            mu = hij * (vij @ r) * eta
            if vij @ r < 0.0:
                fp += (-alpha * 0.5 * (P[i, PC] + P[j, PC]) * mu + beta * mu * mu) * 2 / (ri + rj)
            T = si + to_tensor(S[j]) / rj ** 2
            if R is not None:
                f = w(rn, hij, dim, kern) / w(0.5 * (dp[i] + dp[j]), hij, dim, kern)
                T = T + f ** 4 * (to_tensor(R[i]) + to_tensor(R[j]))
            fv = (P[i, PVISC] + P[j, PVISC]) * (r @ g) * eta / (ri * rj)
            a += mj * (T @ g - fp * g + fv * vij)
            e += 0.5 * mj * (fp * (vij @ g) - vij @ (T @ g)) - 0.5 * mj * fv * (vij @ vij)
            dr += Vj * (vij @ g)
            Li -= Vj * np.outer(vij, g)
            Mi -= Vj * np.outer(r, g)
            if j < n and diffuse[i] and diffuse[j]:
                dd += Vj * ((rj - ri) + rho0[i] / c0sq[i] * (body[:dim] @ r[:dim])) \
                    * (r @ g) * eta * hij * 0.5 * (P[i, PC] + P[j, PC])
            cnt += 1
        if dim == 2:
            Mi[2, 2] = 1.0
        if kgc and cnt and abs(np.linalg.det(Mi)) > 1e-6 * abs(Mi[0, 0] * Mi[1, 1] * Mi[2, 2]):
            Li = Li @ np.linalg.inv(Mi)    # not where M is (nearly) singular, as the pass
        acc[i], de[i], nnb[i], L[i] = a, e, cnt, Li.ravel()
        drho[i], divv[i] = ri * dr - 2.0 * delta * dd, -dr
    return acc[:, :dim], drho, de, divv, nnb, L


@pytest.mark.parametrize("dim,all_on", [(2, True), (3, True), (2, False), (3, False)])
def test_one_visit_stress_pass_against_brute_force(dim, all_on):
    """solid.stress_pass evaluates each real pair once and adds it to both rows, in one
    block of sums per thread; on a random state (two parts, inactive rows, wall ghosts
    within the gradient's peak, diffusing rows, stress, artificial stress, the gradient
    correction) it gives every row's sums of the brute-force evaluation to round-off."""
    import numba
    from sphdyna.engine import forces
    from sphdyna.engine.kernels import Q_PEAK, SUPPORTS
    rng = np.random.default_rng(11 + dim)
    n, g, kern = (260, 60, 0) if dim == 2 else (200, 60, 1 if not all_on else 0)
    m = n + g
    dx = 1.0 / (n ** (1.0 / dim))
    x = rng.uniform(0.0, 1.0, (m, dim))
    v = rng.normal(0.0, 1.0, (m, dim))
    rho = 1000.0 * (1.0 + 0.05 * rng.uniform(-1, 1, m))
    mass = rho * dx ** dim
    p = 1e4 * rng.normal(size=m)
    c = 20.0 + rng.uniform(0, 5, m)
    h = 1.2 * dx * (1.0 + 0.2 * rng.uniform(-1, 1, m))
    visc = 1e-3 * rng.uniform(0, 1, m) if all_on else np.zeros(m)
    P = np.empty((m, forces.NPACK))
    forces.pack(m, x, v, mass, rho, p, c, h, visc, P)
    S = 1e5 * rng.normal(size=(m, 6))
    if dim == 2:
        S[:, 4:] = 0.0
    R = 1e-2 * rng.normal(size=(m, 6)) if all_on else np.zeros((m, 6))
    dp = P[:, forces.PVOL] ** (1.0 / dim)
    pid = rng.integers(1, 3, m).astype(np.int64)
    active = rng.uniform(size=m) > (0.1 if all_on else 0.0)
    diffuse = rng.uniform(size=n) > 0.5
    rho0, c0sq = np.full(n, 1000.0), c[:n] ** 2
    body = np.array([0.0, -9.81, 0.0]) if dim == 2 else np.array([0.0, 0.0, -9.81])
    supp, qpk = float(SUPPORTS[kern]), float(Q_PEAK[kern])
    reach = supp * h.max()
    d2 = ((x[:n, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    lists = [np.flatnonzero(d2[i] < reach * reach) for i in range(n)]   # i itself too
    start = np.zeros(n + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(li) for li in lists])
    nbr = np.concatenate(lists).astype(np.int32)
    cross, kgc = not all_on, all_on
    flags = dict(alpha=1.0, beta=2.0 if all_on else 0.0, delta=0.1)
    out = [np.zeros((n, dim)), np.zeros(n), np.zeros(n), np.zeros(n),
           np.zeros(n, dtype=np.int64), np.zeros((n, 9))]
    threads = numba.get_num_threads()
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))   # two blocks of rows
    try:
        solid.stress_pass(n, start, nbr, P, S, dim, pid, active, bool(active.all()), supp,
                          kern, flags["alpha"], flags["beta"], True, all_on, True, cross,
                          flags["delta"], diffuse, rho0, c0sq, body, qpk, *out, all_on, R,
                          dp, kgc, np.zeros(n, dtype=bool))
    finally:
        numba.set_num_threads(threads)
    want = _stress_sums_brute_force(n, P, S, R if all_on else None, dp, dim, pid, active,
                                    cross, supp, kern, flags["alpha"], flags["beta"],
                                    flags["delta"], diffuse, rho0, c0sq, body, qpk, kgc)
    assert np.array_equal(out[4], want[4]) and want[4].mean() > 4
    ghost_pairs = sum(int(((d2[i, n:] < (qpk * h.max()) ** 2)).sum()) for i in range(n))
    assert ghost_pairs > 0                  # the wall-ghost peak branch is taken
    for got, ref, name in zip(out, want, ("acc", "drho", "de", "divv", "nnb", "L")):
        err = np.abs(got - ref).max() / np.abs(ref).max()
        assert err < 1e-12, (name, err)
