"""Smoothing length: h0 per part, SPH div v, the DERIV laws and clamps, user hook."""

import os

# libgomp worker threads spin after every parallel region by default; on a shared
# 2-core machine they steal the core the Python glue between calls needs (x10
# slower tests). Must be set before the first parallel call.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import math

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from sphdyna.engine import grid
from sphdyna.engine import kernels as K
from sphdyna.engine import smoothing as SM

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def lattice(dim, k, dx, origin=0.0):
    g = origin + np.arange(k) * dx
    return np.ascontiguousarray(np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim))


def brute_h0(x, part, cslh, sphini):
    out = np.zeros(len(cslh))
    for p in range(len(cslh)):
        if sphini[p] > 0:
            out[p] = sphini[p]
            continue
        xp = x[part == p]
        d = np.sqrt(((xp[:, None] - xp[None]) ** 2).sum(-1))
        np.fill_diagonal(d, np.inf)
        out[p] = cslh[p] * d.min(axis=1).max()
    return out


# --------------------------------------------------------------------------- initial h


def test_three_particle_example():
    # A, B, C on a line: AD = 1, BD = 1, CD = 2 -> DSML = 2, h0 = CSLH * 2
    x = np.array([[0.0, 0, 0], [1.0, 0, 0], [3.0, 0, 0]])
    h0 = SM.initial_h(x, np.zeros(3, int), np.array([1.2]), np.array([0.0]))
    assert h0[0] == pytest.approx(2.4, rel=1e-15)
    # SPHINI overrides, CSLH not applied
    assert SM.initial_h(x, np.zeros(3, int), np.array([1.2]), np.array([0.7]))[0] == 0.7


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_gives_cslh_dx(dim):
    dx = 0.013
    x = lattice(dim, 12 if dim == 3 else 30, dx, origin=5.0)
    for cslh in (1.0, 1.2, 1.3):
        h0 = SM.initial_h(x, np.zeros(len(x), int), np.array([cslh]), np.array([0.0]))
        assert h0[0] == pytest.approx(cslh * dx, rel=1e-10)


@pytest.mark.parametrize("dim", [2, 3])
def test_parts_against_brute_force(dim):
    rng = np.random.default_rng(dim)
    xa = lattice(dim, 8 if dim == 3 else 20, 0.02)
    xa = xa + 0.2 * 0.02 * (rng.random(xa.shape) - 0.5)  # jittered
    xb = lattice(dim, 6 if dim == 3 else 12, 0.05, origin=0.3)  # overlaps part 0
    xc = rng.random((400, dim)) * 2.0
    xd = rng.random((50, dim)) * 10.0  # this one uses SPHINI
    x = np.concatenate([xa, xb, xc, xd])
    part = np.repeat(np.arange(4), [len(xa), len(xb), len(xc), len(xd)])
    perm = rng.permutation(len(x))
    x, part = x[perm], part[perm]
    cslh = np.array([1.2, 1.05, 1.3, 1.2])
    sphini = np.array([0.0, 0.0, 0.0, 0.4])
    np.testing.assert_allclose(SM.initial_h(x, part, cslh, sphini), brute_h0(x, part, cslh, sphini), rtol=1e-12)


def test_initial_h_edge_cases():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0]])
    part = np.array([0, 0, 1])
    with pytest.raises(ValueError, match="part 1"):
        SM.initial_h(x, part, np.array([1.2, 1.2]), np.array([0.0, 0.0]))
    h0 = SM.initial_h(x, part, np.array([1.2, 1.2, 1.2]), np.array([0.0, 0.3, 0.0]))
    np.testing.assert_allclose(h0, [1.2, 0.3, 0.0])  # part 2 is empty
    with pytest.raises(ValueError, match="coincident"):
        SM.initial_h(np.zeros((4, 3)), np.zeros(4, int), np.array([1.2]), np.array([0.0]))


def test_h_bounds():
    lo, hi, h = SM.h_bounds(np.array([1.0, 2.0]), np.array([0.2, 0.1]), np.array([2.0, 1.2]), np.array([1, 0, 1]))
    np.testing.assert_allclose(lo, [0.2, 0.2, 0.2])
    np.testing.assert_allclose(hi, [2.4, 2.0, 2.4])
    np.testing.assert_allclose(h, [2.0, 1.0, 2.0])


# --------------------------------------------------------------------------- SPH div v


def brute_divv(x, v, mass, rho, h, dim, kern):
    """Independent numpy oracle of the same SPH sum (all pairs, no list)."""
    dx = x[:, None, :] - x[None, :, :]
    r = np.sqrt((dx**2).sum(-1))
    hij = 0.5 * (h[:, None] + h[None, :])
    q = r / hij
    qs = np.where(q < K.support(kern), q, K.support(kern))
    if kern == K.CUBIC:
        df = np.where(qs < 1, -3 * qs + 2.25 * qs**2, -0.75 * (2 - qs) ** 2)
    elif kern == K.QUINTIC:
        df = -5 * np.clip(3 - qs, 0, None) ** 4 + 30 * np.clip(2 - qs, 0, None) ** 4 - 75 * np.clip(1 - qs, 0, None) ** 4
    elif kern == K.QUADRATIC:
        df = 0.375 * qs - 0.75
    else:
        df = (-4 * np.clip(2.5 - qs, 0, None) ** 3 + 20 * np.clip(1.5 - qs, 0, None) ** 3
              - 40 * np.clip(0.5 - qs, 0, None) ** 3)
    dwdr = K.sigma(dim, kern) / hij ** (dim + 1) * df
    dwdr = np.where(q < K.support(kern), dwdr, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = np.where(r[..., None] > 0, dwdr[..., None] * dx / r[..., None], 0.0)
    dv = v[:, None, :] - v[None, :, :]
    drho = (mass[None, :] * (dv * grad).sum(-1)).sum(1)
    return drho, -drho / rho


def _run_pass(x, v, mass, rho, h, dim, kern):
    order, nl = grid.build(x, h, K.support(kern))
    xs, vs, ms, rs, hs = grid.permute(order, x, v, mass, rho, h)
    dr = np.empty(len(x))
    dv = np.empty(len(x))
    SM.density_rate_divv(nl.start, nl.nbr, xs, vs, ms, rs, hs, dim, kern, dr, dv)
    inv = np.empty_like(order)
    inv[order] = np.arange(len(order))
    return dr[inv], dv[inv]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kern", [0, 1, 2, 3])
def test_divv_uniform_expansion_lattice(dim, kern):
    dx = 0.1
    a = 0.7
    # h = 1.2 dx (the default CSLH) and a wider 2 dx; the lattice-sum error of the
    # quadratic (non-zero slope at the origin) is the largest of the four
    tols = ((1.2, 0.05), (2.0, 0.02)) if kern == K.QUADRATIC else ((1.2, 0.025), (2.0, 0.002))
    for hfac, tol in tols:
        k = 2 * int(math.ceil(K.support(kern) * hfac)) + 5
        x = lattice(dim, k, dx)
        n = len(x)
        v = np.ascontiguousarray(a * x)
        rho = np.full(n, 1000.0)
        mass = rho * dx**dim
        h = np.full(n, hfac * dx)
        dr, dv = _run_pass(x, v, mass, rho, h, dim, kern)
        c = (k - 1) * dx / 2
        inner = np.abs(x - c).max(axis=1) < c - K.support(kern) * hfac * dx - 1e-9
        assert inner.sum() >= 8
        # exactly uniform in the interior, and d*a to lattice-sum accuracy
        assert np.ptp(dv[inner]) < 1e-9 * dim * a
        assert dv[inner].mean() == pytest.approx(dim * a, rel=tol)
        np.testing.assert_allclose(dr, -rho * dv, rtol=1e-12)
    if (dim == 2 and kern == 0) or (dim == 3 and kern == 3) or (dim == 3 and kern == 0):
        # whole field (edges too) against the brute-force oracle with variable h
        rng = np.random.default_rng(kern)
        x = lattice(dim, 20 if dim == 2 else 9, dx) + 0.2 * dx * rng.random((20**2 if dim == 2 else 9**3, dim))
        n = len(x)
        h = dx * (1.0 + 0.5 * rng.random(n))
        mass = np.full(n, 1000.0 * dx**dim)
        vv = np.ascontiguousarray(a * x + 0.1 * rng.normal(size=x.shape))
        rr = 1000.0 * (1 + 0.1 * rng.random(n))
        dr, dv = _run_pass(x, vv, mass, rr, h, dim, kern)
        br, bv = brute_divv(x, vv, mass, rr, h, dim, kern)
        np.testing.assert_allclose(dr, br, rtol=1e-9, atol=1e-9 * np.abs(br).max())
        np.testing.assert_allclose(dv, bv, rtol=1e-9, atol=1e-9 * np.abs(bv).max())


def test_divv_rigid_motion_is_zero():
    rng = np.random.default_rng(0)
    x = rng.random((500, 3))
    v = np.ascontiguousarray(np.tile([1.0, -2.0, 0.5], (500, 1)))
    h = np.full(500, 0.08)
    dr, dv = _run_pass(x, v, np.ones(500), np.ones(500), h, 3, 0)
    assert np.abs(dv).max() < 1e-10


# --------------------------------------------------------------------------- h laws


def _step_h(h, divv, dt, dim, deriv, lo, hi, active=None):
    if active is None:
        active = np.ones(h.shape[0], np.bool_)
    SM.update_h(h, divv, dt, dim, deriv, lo, hi, active)


@pytest.mark.parametrize("dim", [2, 3])
def test_deriv0_expanding_lattice_closed_form(dim):
    """Analytic div v = d a fed to update_h while the lattice expands: h = h0 exp(a t) until HMAX."""
    dx = 0.1
    x = lattice(dim, 6, dx)
    n = len(x)
    a = 2.0
    h0 = 1.2 * dx
    h = np.full(n, h0)
    lo = np.full(n, 0.2 * h0)
    hi = np.full(n, 2.0 * h0)
    dt = 1e-3
    t = 0.0
    for _ in range(600):
        x *= math.exp(a * dt)  # exact motion for v = a x
        _step_h(h, np.full(n, dim * a), dt, dim, 0, lo, hi)
        t += dt
        expect = min(h0 * math.exp(a * t), 2.0 * h0)
        np.testing.assert_allclose(h, expect, rtol=1e-12)
        # h tracks the lattice spacing until the clamp
        if expect < 2.0 * h0:
            assert h[0] / (x[1, -1] - x[0, -1]) == pytest.approx(1.2, rel=1e-9)
    assert t > math.log(2.0) / a  # the HMAX clamp was reached
    assert (h == 2.0 * h0).all()


@pytest.mark.parametrize("dim", [2, 3])
def test_deriv0_coupled_sph_loop(dim):
    """The whole chain: grid (rebuilt only when the margin is spent), SPH div v, update_h.

    The stale list must give bit-for-bit the div v of a fresh list, div v at the
    centre stays d a to lattice accuracy, and h follows h0 exp(a t) to that accuracy."""
    dx = 0.1
    k = 16 if dim == 2 else 10
    x = lattice(dim, k, dx)
    n = len(x)
    a = 1.5
    h0 = 1.2 * dx
    h = np.full(n, h0)
    rho0 = 1000.0
    mass = np.full(n, rho0 * dx**dim)
    lo = np.full(n, 0.1 * h0)
    hi = np.full(n, 10.0 * h0)
    active = np.ones(n, np.bool_)
    c = (k - 1) * dx / 2
    tag = np.zeros(n)
    tag[int(np.argmin(np.abs(x - c).sum(1)))] = 1.0
    order, nl = grid.build(x, h, 2.0)
    x, h, mass, tag = grid.permute(order, x, h, mass, tag)
    dt = 2e-3
    t = 0.0
    dr = np.empty(n)
    dv = np.empty(n)
    dr2 = np.empty(n)
    dv2 = np.empty(n)
    rebuilds = 0
    stale = 0
    for step in range(150):
        if grid.needs_rebuild(nl, x, h):
            order, nl = grid.build(x, h, 2.0)
            x, h, mass, tag = grid.permute(order, x, h, mass, tag)
            rebuilds += 1
        else:
            stale += 1
        v = np.ascontiguousarray(a * x)
        rho = np.full(n, rho0 * math.exp(-dim * a * t))
        SM.density_rate_divv(nl.start, nl.nbr, x, v, mass, rho, h, dim, 0, dr, dv)
        o2, nl2 = grid.build(x, h, 2.0, skin=0.0)
        inv = np.empty_like(o2)
        inv[o2] = np.arange(n)
        x2, v2, m2, r2, h2 = grid.permute(o2, x, v, mass, rho, h)
        SM.density_rate_divv(nl2.start, nl2.nbr, x2, v2, m2, r2, h2, dim, 0, dr2, dv2)
        np.testing.assert_allclose(dv, dv2[inv], rtol=1e-12, atol=1e-12)
        ic = int(np.argmax(tag))
        assert dv[ic] == pytest.approx(dim * a, rel=0.03)
        SM.update_h(h, dv, dt, dim, 0, lo, hi, active)
        x *= math.exp(a * dt)
        t += dt
        assert h[ic] == pytest.approx(h0 * math.exp(a * t), rel=0.03 * a * t + 1e-12)
    assert rebuilds >= 2 and stale > 50


@pytest.mark.parametrize("dim", [2, 3])
def test_deriv1_closed_form(dim):
    n = 10
    a = 0.9
    h0 = 0.05
    h = np.full(n, h0)
    lo = np.full(n, 1e-9)
    hi = np.full(n, 1e9)
    dt = 1e-3
    for step in range(1, 400):
        _step_h(h, np.full(n, dim * a), dt, dim, 1, lo, hi)
        np.testing.assert_allclose(h, h0 * math.exp(np.cbrt(dim * a) * step * dt / dim), rtol=1e-12)
    # compression: the real cube root keeps the sign
    h = np.full(n, h0)
    for step in range(1, 100):
        _step_h(h, np.full(n, -dim * a), dt, dim, 1, lo, hi)
    np.testing.assert_allclose(h, h0 * math.exp(-np.cbrt(dim * a) * 99 * dt / dim), rtol=1e-12)
    assert (h < h0).all()


def test_clamps_constant_h_and_inactive():
    n = 6
    h0 = 0.1
    lo = np.full(n, 0.2 * h0)
    hi = np.full(n, 2.0 * h0)
    # strong compression: stops at HMIN * h0 and stays positive
    h = np.full(n, h0)
    for _ in range(1000):
        _step_h(h, np.full(n, -300.0), 1e-3, 3, 0, lo, hi)
        assert (h >= 0.2 * h0).all()
    assert (h == 0.2 * h0).all()
    # expansion: stops at HMAX * h0
    h = np.full(n, h0)
    for _ in range(1000):
        _step_h(h, np.full(n, 300.0), 1e-3, 2, 1, lo, hi)
    assert (h == 2.0 * h0).all()
    # HMIN = HMAX = 1: h never moves
    h = np.full(n, h0)
    one = np.full(n, h0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        _step_h(h, rng.normal(scale=100.0, size=n), 1e-3, 3, 0, one, one)
    assert (h == h0).all()
    # HMIN = HMAX = 0.1: constant at 10 % of h0 after the first update
    h = np.full(n, h0)
    tenth = np.full(n, 0.1 * h0)
    _step_h(h, np.zeros(n), 1e-3, 3, 0, tenth, tenth)
    assert (h == 0.1 * h0).all()
    # inactive particles (outside DEATH/START) keep h, even outside the bounds
    h = np.array([h0, h0, 5 * h0, h0, h0, 0.01 * h0])
    active = np.array([True, False, False, True, True, False])
    before = h.copy()
    _step_h(h, np.full(n, 50.0), 1e-2, 3, 0, lo, hi, active)
    assert (h[~active] == before[~active]).all()
    np.testing.assert_allclose(h[active], np.minimum(h0 * math.exp(50.0 * 1e-2 / 3), 2 * h0))


# --------------------------------------------------------------------------- user hook


def test_user_hook_example():
    func = SM.load_user_h("user_h_example:h_from_density", os.path.join(ROOT, "decks"))
    assert isinstance(func, CPUDispatcher)
    assert len(func.signatures) == 1  # compiled at load
    for dim in (2, 3):
        dx = 0.02
        x = lattice(dim, 5, dx)
        n = len(x)
        rho = np.full(n, 1000.0)
        mass = rho * dx**dim
        mass[0] *= 8.0  # a heavier particle gets a larger h: 2^(3/d) x
        out = np.empty(n)
        z = np.zeros(n)
        v = np.zeros_like(x)
        func(0.0, 1e-3, np.full(n, 0.01), z, rho, mass, x, v, np.full(n, 0.024), out)
        assert out[1:] == pytest.approx(1.2 * dx, rel=1e-12)
        assert out[0] == pytest.approx(1.2 * dx * 8.0 ** (1 / dim), rel=1e-12)
        # through the engine helper: clamped and masked
        h = np.full(n, 0.01)
        mask = np.ones(n, np.bool_)
        mask[2] = False
        lo = np.full(n, 0.001)
        hi = np.full(n, 0.03)
        SM.apply_user_h(func, 0.0, 1e-3, h, z, rho, mass, x, v, np.full(n, 0.024), lo, hi, mask)
        assert h[2] == 0.01
        assert h[0] == pytest.approx(min(1.2 * dx * 8.0 ** (1 / dim), 0.03))
        assert h[1] == pytest.approx(1.2 * dx)


def test_user_hook_errors(tmp_path):
    (tmp_path / "bad.py").write_text(
        "def not_numba(t, dt, h, divv, rho, mass, x, v, h0, out_h):\n"
        "    out_h[0] = {'a': object()}\n"
        "def fine(t, dt, h, divv, rho, mass, x, v, h0, out_h):\n"
        "    out_h[:] = h0\n"
    )
    with pytest.raises(ValueError, match="expected 'module:function'"):
        SM.load_user_h("nocolon", str(tmp_path))
    with pytest.raises(ValueError, match="cannot import"):
        SM.load_user_h("no_such_module_xyz:f", str(tmp_path))
    with pytest.raises(ValueError, match="no function"):
        SM.load_user_h("bad:missing", str(tmp_path))
    with pytest.raises(ValueError, match="does not compile"):
        SM.load_user_h("bad:not_numba", str(tmp_path))
    f = SM.load_user_h("bad.py:fine", str(tmp_path))
    out = np.zeros(3)
    f(0.0, 0.0, np.ones(3), np.ones(3), np.ones(3), np.ones(3), np.zeros((3, 2)), np.zeros((3, 2)), np.full(3, 0.5), out)
    assert (out == 0.5).all()
