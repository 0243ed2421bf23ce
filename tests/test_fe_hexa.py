"""The eight-node solid elements (sphdyna/engine/fe/hexa.py) against analytic references:
the patch test, a bar's axial period, a cantilever's tip deflection, degenerate volumes,
objectivity, the *MAT_003 curve in uniaxial strain and the critical step."""
import numpy as np
import pytest

from sphdyna.engine.fe import core, hexa
from sphdyna.engine.setup import _hardening
from sphdyna.model.keywords import MatPlasticKinematic

STEEL = dict(rho=7800.0, e=2.0e11)


def box(n, size=(1.0, 1.0, 1.0)):
    """A structured block of n = (nx, ny, nz) hexahedra: (nodes (nn, 3), conn (ne, 8))."""
    nx, ny, nz = n
    i, j, k = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1),
                          indexing="ij")
    x = np.stack([i.ravel() * size[0] / nx, j.ravel() * size[1] / ny,
                  k.ravel() * size[2] / nz], axis=1).astype(float)

    def node(a, b, c):
        return (a * (ny + 1) + b) * (nz + 1) + c

    a, b, c = (g.ravel() for g in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz),
                                              indexing="ij"))
    conn = np.stack([node(a, b, c), node(a + 1, b, c), node(a + 1, b + 1, c),
                     node(a, b + 1, c), node(a, b, c + 1), node(a + 1, b, c + 1),
                     node(a + 1, b + 1, c + 1), node(a, b + 1, c + 1)], axis=1)
    return x, conn


def distorted_patch(seed=1):
    """2 x 2 x 2 elements of the unit cube, every node but the cube's corners moved."""
    x, conn = box((2, 2, 2))
    rng = np.random.default_rng(seed)
    inner = (x > 1e-9) & (x < 1 - 1e-9)
    return x + np.where(inner, 0.15 * rng.uniform(-1, 1, x.shape), 0.0), conn


def one_step(hs, x, v, dt):
    f = np.zeros_like(x)
    hs.masses(x, len(x))
    hs.forces(x + 0.5 * dt * v, v, dt, f)   # x_{n+1/2} is then the patch itself
    return f


@pytest.mark.parametrize("elform,ihq", [(1, 3), (1, 5), (2, 1)])
def test_patch_gives_the_exact_strain_rate_stress_and_no_hourglass(elform, ihq):
    """A distorted patch under v = A x (A neither symmetric nor traceless): every point's
    L is A, sigma is dt (lambda tr D I + 2 mu D) and the force on the patch's inner node
    vanishes, to round-off; FB's hourglass vectors see none of it (IHQ 3, 5)."""
    x, conn = distorted_patch()
    rng = np.random.default_rng(2)
    a = rng.uniform(-1, 1, (3, 3)) * 1e-3
    a[0, 0] = abs(a[0, 0]) + 3e-3          # expanding: no bulk viscosity
    v = x @ a.T
    dt = 1e-3
    hs = hexa.HexSet.build(conn, elform, hexa.material_row(STEEL["rho"], STEEL["e"], 0.3),
                           ihq=ihq, qm=0.1)
    f = one_step(hs, x, v, dt)
    assert np.abs(hs.L.reshape(-1, 3, 3) - a).max() < 1e-15
    d = 0.5 * (a + a.T)
    lam = STEEL["e"] * 0.3 / (1.3 * 0.4)
    mu = STEEL["e"] / 2.6
    sig = dt * (lam * np.trace(d) * np.eye(3) + 2 * mu * d)
    ref = np.array([sig[0, 0], sig[1, 1], sig[2, 2], sig[0, 1], sig[1, 2], sig[2, 0]])
    assert np.abs(hs.stress() - ref).max() < 1e-10 * np.abs(ref).max()
    centre = 13
    assert np.abs(f[centre]).max() < 1e-12 * np.abs(f).max()
    assert hs.hourglass_energy() < 1e-25


def test_lsdyna_default_hourglass_is_not_blind_to_a_distorted_linear_field():
    """IHQ 1 (Gamma itself and the centre's B) on the same patch: the inner node is not in
    balance (Schwer, Key et al. 2005 on LS-DYNA's hourglass forms), which the test above
    would see."""
    x, conn = distorted_patch()
    v = x @ np.diag([3e-3, -1e-3, 5e-4]).T
    hs = hexa.HexSet.build(conn, 1, hexa.material_row(STEEL["rho"], STEEL["e"], 0.3))
    f = one_step(hs, x, v, 1e-3)
    assert np.abs(hs.L.reshape(-1, 3, 3) - np.diag([3e-3, -1e-3, 5e-4])).max() < 1e-15
    assert np.abs(f[13]).max() > 1e-3 * np.abs(f).max()
    assert hs.hourglass_energy() > 0


def run(hs, x, v, m, free, dt, steps, fext=None, damp=0.0, probe=None):
    """LS-DYNA's central difference from x_0, v_0 (core.accelerate, core.drift): the
    forces of the start (no strain increment: dt 0), v_{1/2} = v_0 + dt/2 a_0, then
    v_{n+1/2} = v_{n-1/2} + dt a_n; probe(x, v_old, v_new) after each step."""
    minv = 1.0 / m
    f = np.zeros_like(x)
    out = []
    for n in range(steps + 1):
        f[:] = 0.0 if fext is None else fext
        hs.forces(x, v, dt if n else 0.0, f)
        if damp:
            f -= damp * v * m[:, None]
        old = v.copy()
        core.accelerate(dt if n else 0.5 * dt, v, f, minv, free)
        core.drift(dt, x, v)
        if n and probe is not None:
            out.append(probe(x, old, v))
    return np.array(out)


@pytest.mark.parametrize("elform", [1, 2])
def test_struck_bar_period(elform):
    """A bar fixed at x = 0 (nu = 0, laterally free), every other node moving at v0 at
    t = 0: the free end's displacement is the triangle wave of period 4 L / c,
    c = sqrt(E / rho); its zero crossings 2 L / c apart. Measured: crossings at 2.004,
    4.001, 6.004 L / c (ELFORM 1; 2.005, 4.003, 6.006 ELFORM 2), the period from their
    mean spacing -0.005 % (+0.035 %). 3 % band: the lumped mesh's dispersion (20
    elements) and the bulk viscosity's smearing of the front."""
    x, conn = box((20, 1, 1), (1.0, 0.1, 0.1))
    hs = hexa.HexSet.build(conn, elform, hexa.material_row(STEEL["rho"], STEEL["e"], 0.0))
    m = hs.masses(x, len(x))
    free = np.ones_like(x, dtype=bool)
    free[x[:, 0] < 1e-9] = False
    v = np.zeros_like(x)
    v[free[:, 0], 0] = 1.0
    tip = np.abs(x[:, 0] - 1.0) < 1e-9
    x0 = x[tip, 0].mean()
    dt = 0.9 * hs.critical_dt(x)[0]
    c = np.sqrt(STEEL["e"] / STEEL["rho"])
    steps = int(7.0 / c / dt)
    u = run(hs, x, v, m, free, dt, steps, probe=lambda x, vo, vn: x[tip, 0].mean() - x0)
    t = dt * np.arange(2, steps + 2)     # the probe sees x_{n+1}
    k = np.flatnonzero((u[:-1] > 0) != (u[1:] > 0))
    cross = t[k] + dt * u[k] / (u[k] - u[k + 1])
    assert len(cross) == 3
    period = 2.0 * np.diff(cross).mean()
    assert abs(period / (4.0 / c) - 1.0) < 0.03


@pytest.mark.slow
@pytest.mark.parametrize("elform,ihq,nz", [(2, 1, 4), (1, 5, 8)])
def test_cantilever_tip_deflection(elform, ihq, nz):
    """A cantilever (L 2, h = b = 0.25, nu = 0, 32 elements long, one wide, nz deep), tip
    load P, to rest by mass-proportional damping: the tip deflection against
    P L^3 / (3 E I) + P L / (kappa G A), kappa = 5/6 (the shear term 0.9 %). Measured:
    ELFORM 2 -1.06 %, ELFORM 1 (IHQ 5, QM 0.1) +1.45 % (constant strain through nz = 8
    layers: I (1 - 1/nz^2), +1.6 %, the hourglass stiffness takes a little back). 3 %
    band: the one-point element's layers, the fully integrated one's shear locking. The
    internal energy at rest is P d / 2: +0.05 % measured, band 0.5 % (the damping's
    residual motion)."""
    lb, h, b, e, rho, p = 2.0, 0.25, 0.25, 7.0e10, 2700.0, 1.0e3
    x, conn = box((32, 1, nz), (lb, b, h))
    x0 = x.copy()
    hs = hexa.HexSet.build(conn, elform, hexa.material_row(rho, e, 0.0), ihq=ihq, qm=0.1)
    m = hs.masses(x, len(x))
    free = np.ones_like(x, dtype=bool)
    free[x[:, 0] < 1e-9] = False
    tip = np.abs(x[:, 0] - lb) < 1e-9
    fext = np.zeros_like(x)
    fext[tip, 2] = -p / tip.sum()
    inertia = b * h ** 3 / 12.0
    ref = p * lb ** 3 / (3 * e * inertia) + p * lb / (5.0 / 6.0 * e / 2.0 * b * h)
    w1 = 1.875 ** 2 * np.sqrt(e * inertia / (rho * b * h * lb ** 4))
    dt = 0.9 * hs.critical_dt(x)[0]
    run(hs, x, np.zeros_like(x), m, free, dt, int(2.5 * 2 * np.pi / w1 / dt), fext=fext,
        damp=1.6 * w1)
    d = -(x[tip, 2] - x0[tip, 2]).mean()
    assert abs(d / ref - 1.0) < 0.03
    energy = hs.internal_energy() + hs.hourglass_energy()
    assert abs(energy / (0.5 * p * d) - 1.0) < 5e-3


def test_degenerate_tetrahedron_and_wedge_volume_mass_and_strain_rate():
    """A tetrahedron written N1 N2 N3 N4 N4 N4 N4 N4 and a pentahedron N1 N2 N3 N4 N5 N5 N6
    N6: their volume (|det| / 6; the triangle a h / 2 times the depth b) and mass rho V to
    round-off, and a linear velocity field's exact L through the collapsed gradient. The
    tetrahedron's row as written, mapped literally, is half the tetrahedron: the reason
    `collapse` rewrites it."""
    rng = np.random.default_rng(5)
    p = rng.standard_normal((4, 3))
    if np.linalg.det(p[1:] - p[0]) < 0:
        p = p[[0, 2, 1, 3]]
    v_tet = np.linalg.det(p[1:] - p[0]) / 6.0
    a, bb, h, s = 1.3, 0.7, 0.9, 0.4
    w = np.array([[0, 0, 0], [a, 0, 0], [a, bb, 0], [0, bb, 0], [s, 0, h], [s, bb, h]])
    x = np.vstack([p, w])
    conn = np.array([[0, 1, 2, 3, 3, 3, 3, 3], [4, 5, 6, 7, 8, 8, 9, 9]])
    lin = x @ np.array([[2e-3, 1e-3, 0], [-4e-4, 1e-3, 2e-4], [3e-4, 0, -5e-4]]).T
    for elform, ihq in [(1, 3), (2, 1)]:
        hs = hexa.HexSet.build(conn, elform, hexa.material_row(2000.0, 1e9, 0.25), ihq=ihq)
        vol = hs.volumes(x)
        assert abs(vol[0] / v_tet - 1) < 1e-13
        assert abs(vol[1] / (0.5 * a * h * bb) - 1) < 1e-13
        m = hs.masses(x, len(x))
        assert abs(m[:4].sum() / (2000.0 * v_tet) - 1) < 1e-13
        assert abs(m[4:].sum() / (1000.0 * a * h * bb) - 1) < 1e-13
        one_step(hs, x, lin, 1e-4)
        ref = np.array([[2e-3, 1e-3, 0], [-4e-4, 1e-3, 2e-4], [3e-4, 0, -5e-4]])
        assert np.abs(hs.L.reshape(-1, 3, 3) - ref).max() < 1e-16
    literal = np.empty(1)
    hexa.volumes(conn[:1], x, literal)
    assert abs(literal[0] / v_tet - 0.5) < 1e-13


def test_prestressed_block_rotated_a_quarter_turn_carries_its_stress():
    """sigma_xx = s0 in a free block turned 90 degrees about z in 4000 rigid steps: at
    x_{n+1/2} the rigid step's D is 0 (round-off), the pressure stays, and the stress
    turns to sigma_yy = s0. Measured: off by 6.2e-4 s0, what the explicit Jaumann update
    predicts: it grows the turning part (s0 / 2) by (1 + 4 theta^2)^(N/2) - 1 = 1.23e-3
    (theta the step's angle); band 1e-3 s0."""
    x, conn = box((1, 1, 1))
    hs = hexa.HexSet.build(conn, 1, hexa.material_row(STEEL["rho"], STEEL["e"], 0.3))
    hs.masses(x, len(x))
    s0 = 1.0e8
    hs.S[0, :3] = [2 * s0 / 3, -s0 / 3, -s0 / 3]
    hs.p[0] = -s0 / 3
    n, dt = 4000, 1e-6
    th = 0.5 * np.pi / n
    rot = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    f = np.zeros_like(x)
    dmax = 0.0
    for _ in range(n):
        xn = (x - 0.5) @ rot.T + 0.5
        v = (xn - x) / dt
        x = xn
        hs.forces(x, v, dt, f)
        lr = hs.L[0].reshape(3, 3)
        dmax = max(dmax, np.abs(lr + lr.T).max() / np.abs(lr).max())
    assert dmax < 1e-10    # v is a difference of positions: round-off 1e-16 / theta
    # the round-off tr D (1e-12 |L|) times K dt, 4000 times: 1.4e-9 measured
    assert abs(hs.p[0] / (-s0 / 3) - 1) < 1e-8
    sig = hs.stress()[0]
    assert np.abs(sig - [0.0, s0, 0.0, 0.0, 0.0, 0.0]).max() < 1e-3 * s0


def uniaxial_strain_reference(eps, e, nu, sigy, ep, beta):
    """sigma_xx of uniaxial strain (log strain eps, loading to its largest value then back)
    on *MAT_003's bilinear curve, closed form per stretch: S_xx = 2 G (2/3 eps - e_p),
    e_p the plastic xx strain; isotropic yield when 3/2 |S_xx| = SIGY + E_p eps_p,
    kinematic when 3/2 |S_xx - alpha_xx| = SIGY, alpha_xx = 2/3 E_p e_p (BETA 1, 0)."""
    g, k = e / (2 * (1 + nu)), e / (3 * (1 - 2 * nu))
    top = int(np.argmax(eps))
    out = np.empty_like(eps)
    ep1 = 0.0
    for n, x in enumerate(eps):
        if n <= top:
            ep1 = max(0.0, (2 * g * x - sigy) / (3 * g + ep))
            epl = ep1
        else:
            hard = ep if beta == 1 else -ep
            dlt = max(0.0, (-2 * g * x + 3 * g * ep1 - sigy - hard * ep1) / (3 * g + ep))
            epl = ep1 - dlt
        out[n] = 2 * g * (2 * x / 3 - epl) + k * x
    return out


@pytest.mark.parametrize("beta", [1.0, 0.0])
def test_plastic_kinematic_in_uniaxial_strain_follows_the_bilinear_curve(beta):
    """One element (ELFORM 1 and 2), x-stretch to 1.5 % log strain then back to -1 %, the
    lateral faces held: sigma_xx against the closed form (isotropic BETA 1: reverse yield
    at the hardened surface; kinematic BETA 0: at 2 SIGY below the back stress), the
    curve from setup._hardening of the *MAT_003 card. Measured: 7.8e-12 of the largest
    stress for both BETA and both ELFORM (the other BETA's curve is 7.9 % away); 1e-9
    band: the round-off of 4000 increments (the return is exact on a bilinear curve, the
    stretch's D dt integrates ln(1 + r dt) to O(dt^3))."""
    e, nu, sigy, etan = 2.0e11, 0.3, 2.5e8, 2.0e10
    mat = MatPlasticKinematic(mid=1, ro=7800.0, e=e, pr=nu, sigy=sigy, etan=etan, beta=beta)
    xs, ys, kin = _hardening(None, mat)
    assert (xs, ys, kin) == hexa.bilinear_table(e, sigy, etan, beta)
    ep = e * etan / (e - etan)
    for elform in (1, 2):
        x, conn = box((1, 1, 1))
        hs = hexa.HexSet.build(conn, elform, hexa.material_row(7800.0, e, nu, kin=kin),
                               tab_a=[0], tab_b=[2], tab_x=xs, tab_y=ys, ihq=3)
        hs.masses(x, len(x))
        rate, dt, n1, n2 = 1.0, 1e-5, 1500, 2500
        f = np.zeros_like(x)
        eps, sig = [], []
        for n in range(n1 + n2):
            r = rate if n < n1 else -rate
            v = np.zeros_like(x)
            v[:, 0] = r * x[:, 0]
            x = x + dt * v
            hs.forces(x, v, dt, f)
            eps.append(np.log(x[:, 0].max()))
            sig.append(hs.stress()[0, 0])
        ref = uniaxial_strain_reference(np.array(eps), e, nu, sigy, ep, beta)
        assert np.abs(np.array(sig) - ref).max() < 1e-9 * np.abs(ref).max()
        assert hs.plastic_strain()[0] > 0.005


def test_element_erodes_at_fs():
    """*MAT_003 FS: the element is deleted once its effective plastic strain reaches FS; it
    then carries no stress and gives no force."""
    e, sigy = 2.0e11, 2.5e8
    xs, ys, kin = hexa.bilinear_table(e, sigy, 2.0e9, 1.0)
    x, conn = box((1, 1, 1))
    hs = hexa.HexSet.build(conn, 1, hexa.material_row(7800.0, e, 0.3, fs=0.01),
                           tab_a=[0], tab_b=[2], tab_x=xs, tab_y=ys, ihq=3)
    hs.masses(x, len(x))
    f = np.zeros_like(x)
    dt = 1e-5
    while not hs.eroded[0]:
        v = np.zeros_like(x)
        v[:, 0] = x[:, 0]
        x = x + dt * v
        f[:] = 0.0
        hs.forces(x, v, dt, f)
        assert hs.plastic_strain()[0] < 0.0101 or hs.eroded[0]
    assert 0.01 <= hs.plastic_strain()[0] < 0.0101
    assert not f.any() and not hs.stress().any()


def test_critical_step_of_a_unit_cube_is_the_manuals_formula():
    """dt = l_e / (Q + sqrt(Q^2 + c^2)), l_e = V / the largest face (LS-DYNA Theory
    Manual, time step of solid elements), c = sqrt((K + 4 G / 3) / rho): at rest
    (Q = Q2 c), expanding (Q = 0) and compressing (Q = Q2 c + Q1 l_e |tr D|, c at the
    compressed density); a 1 x 2 x 3 box beside it (l_e = 1) and a smaller cube that sets
    the step; the bulk viscosity q of the compressed cube. To round-off."""
    e, nu, rho = 2.0e11, 0.3, 7800.0
    k, g = e / (3 * (1 - 2 * nu)), e / (2 * (1 + nu))
    c0 = np.sqrt((k + 4 * g / 3) / rho)

    def formula(le, c, q):
        return le / (q + np.sqrt(q * q + c * c))

    x, conn = box((1, 1, 1))
    hs = hexa.HexSet.build(conn, 1, hexa.material_row(rho, e, nu))
    dt, el = hs.critical_dt(x)
    assert el == 0 and abs(dt / formula(1.0, c0, 0.06 * c0) - 1) < 1e-14
    one_step(hs, x, 1e-2 * x, 1e-3)
    assert abs(hs.critical_dt(x)[0] / formula(1.0, c0, 0.0) - 1) < 1e-14
    r = -2.0e-2
    xc = x * (1 + r * 1e-3)
    hs = hexa.HexSet.build(conn, 1, hexa.material_row(rho, e, nu))
    hs.masses(x, len(x))
    f = np.zeros_like(x)
    hs.forces(xc, r * x, 1e-3, f)
    trd = hs.trd[0]
    assert trd < 0
    side = 1 + r * 1e-3
    c = np.sqrt((k + 4 * g / 3) / (rho / side ** 3))
    ref = formula(side, c, 0.06 * c + 1.5 * side * abs(trd))
    assert abs(hs.critical_dt(xc)[0] / ref - 1) < 1e-13
    # and its bulk viscosity, rho l (Q1^2 l tr D^2 - Q2 c tr D), l = V^(1/3)
    rq = rho / side ** 3 * side * (1.5 ** 2 * side * trd ** 2 - 0.06 * c * trd)
    assert abs(hs.q[0] / rq - 1) < 1e-13
    xb, cb = box((1, 1, 1), (1.0, 2.0, 3.0))
    xs, cs = box((1, 1, 1), (0.5, 0.5, 0.5))
    both = np.vstack([xb, xs])
    hs = hexa.HexSet.build(np.vstack([cb, cs + 8]), 1, hexa.material_row(rho, e, nu))
    out = np.empty(2)
    hs.masses(both, 16)
    hexa.element_dt(hs.conn, both, hs.mass0, hs.G, hs.K, hs.trd, 1.5, 0.06, hs.eroded, out)
    assert abs(out[0] / formula(1.0, c0, 0.06 * c0) - 1) < 1e-14
    dt, el = hs.critical_dt(both)
    assert el == 1 and abs(dt / formula(0.5, c0, 0.06 * c0) - 1) < 1e-14


@pytest.mark.parametrize("elform,ihq", [(1, 5), (2, 1), (1, 1)])
def test_free_block_keeps_its_energy(elform, ihq):
    """A free 3 x 3 x 3 block set moving in a smooth field (a stretch, shear and bending
    with hourglass content), 400 steps at half the critical step: kinetic (v_{n-1/2} .
    v_{n+1/2} / 2, the central difference's own) + internal + hourglass energy stay the
    starting kinetic energy; the viscous IHQ 1 books what it takes out as hourglass
    energy (here 47 % of it). Measured: 2.4e-6 (IHQ 5), 2.9e-6 (ELFORM 2), 3.9e-6
    (IHQ 1). Band 1e-3: the leapfrog's O((omega dt)^2) energy of the step."""
    x, conn = box((3, 3, 3))
    hs = hexa.HexSet.build(conn, elform, hexa.material_row(STEEL["rho"], STEEL["e"], 0.3),
                           ihq=ihq, qm=0.1)
    m = hs.masses(x, len(x))
    v = np.stack([x[:, 0] - 0.5, 0.3 * (x[:, 2] - 0.5) ** 2,
                  (x[:, 0] - 0.5) ** 2 + 0.2 * x[:, 1] * x[:, 2]], axis=1)
    ke0 = 0.5 * np.sum(m[:, None] * v * v)
    dt = 0.5 * hs.critical_dt(x)[0]
    tot = run(hs, x, v, m, np.ones_like(x, dtype=bool), dt, 400,
              probe=lambda x, vo, vn: 0.5 * np.sum(m[:, None] * vo * vn)
              + hs.internal_energy() + hs.hourglass_energy())
    assert np.abs(tot / ke0 - 1).max() < 1e-3
    assert hs.internal_energy() > 0.1 * ke0


def test_piecewise_linear_curve_with_cowper_symonds_in_uniaxial_strain():
    """*MAT_024 through the element: a three-segment LCSS curve, SRC/SRP, uniaxial strain
    at rate r: the von Mises strain rate is 2 r / 3, the yield F sigma_y(eps_p), F = 1 +
    (2 r / (3 SRC))^(1/SRP); on loading 2 G eps - 3 G eps_p = F sigma_y(eps_p), solved
    here by bisection, sigma_xx = K eps + 2/3 F sigma_y (F = 1.96 here). Measured:
    1.3e-10 of the curve's top; 1e-9 band: round-off of the increments (the return is
    exact on each segment)."""
    e, nu, rate, src, srp = 2.0e11, 0.3, 50.0, 40.0, 5.0
    tx, ty = [0.0, 0.002, 0.01, 0.05], [2.0e8, 2.6e8, 3.0e8, 3.2e8]
    g, k = e / (2 * (1 + nu)), e / (3 * (1 - 2 * nu))
    dt = 2e-7
    # D at x_{n+1/2} of v = r x_n: r / (1 + r dt / 2)
    fac = 1 + (2 * rate / (1 + 0.5 * rate * dt) / 3 / src) ** (1 / srp)
    x, conn = box((1, 1, 1))
    hs = hexa.HexSet.build(conn, 2, hexa.material_row(7800.0, e, nu, src=src, srp=srp),
                           tab_a=[0], tab_b=[4], tab_x=tx, tab_y=ty)
    hs.masses(x, len(x))
    f = np.zeros_like(x)
    worst = 0.0
    for n in range(3000):
        v = np.zeros_like(x)
        v[:, 0] = rate * x[:, 0]
        x = x + dt * v
        hs.forces(x, v, dt, f)
        eps = np.log(x[:, 0].max())
        lo, hi = 0.0, eps
        if 2 * g * eps > fac * ty[0]:
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if 2 * g * eps - 3 * g * mid > fac * np.interp(mid, tx, ty):
                    lo = mid
                else:
                    hi = mid
            q = fac * np.interp(lo, tx, ty)
        else:
            q = 2 * g * eps
        ref = k * eps + 2 * q / 3
        worst = max(worst, abs(hs.stress()[0, 0] - ref) / 3.2e8)
    assert hs.plastic_strain()[0] > 0.012   # past the curve's second knee
    assert worst < 1e-9
