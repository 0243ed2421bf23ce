"""Kernels against closed forms and quadrature (the oracle is independent maths)."""

import os

# libgomp worker threads spin after every parallel region by default; on a shared
# 2-core machine they steal the core the Python glue between calls needs (x10
# slower tests). Must be set before the first parallel call.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import math

import numba as nb
import numpy as np
import pytest

from sphdyna.engine import kernels as K

KERNS = [K.CUBIC, K.QUINTIC, K.QUADRATIC, K.QUARTIC]
DIMS = [1, 2, 3]
# piece boundaries of each spline, in q
BREAKS = {K.CUBIC: [0, 1, 2], K.QUINTIC: [0, 1, 2, 3], K.QUADRATIC: [0, 2], K.QUARTIC: [0, 0.5, 1.5, 2.5]}
SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}  # measure of the unit sphere


@nb.njit(cache=True)
def _w_arr(r, h, dim, kern):
    out = np.empty_like(r)
    for i in range(r.size):
        out.flat[i] = K.w(r.flat[i], h, dim, kern)
    return out


@nb.njit(cache=True)
def _dwdr_arr(r, h, dim, kern):
    out = np.empty_like(r)
    for i in range(r.size):
        out.flat[i] = K.dwdr(r.flat[i], h, dim, kern)
    return out


@nb.njit(cache=True)
def _dwdr_over_r_arr(r, h, dim, kern):
    out = np.empty_like(r)
    for i in range(r.size):
        out.flat[i] = K.dwdr_over_r(r.flat[i], h, dim, kern)
    return out


def _radial_integral(fun, kern, h, power):
    """int_0^R r^power fun(r) dr, Gauss-Legendre per spline piece (exact for polynomials)."""
    xg, wg = np.polynomial.legendre.leggauss(12)
    total = 0.0
    b = BREAKS[kern]
    for a0, a1 in zip(b[:-1], b[1:]):
        lo, hi = a0 * h, a1 * h
        r = 0.5 * (hi - lo) * xg + 0.5 * (hi + lo)
        total += 0.5 * (hi - lo) * np.sum(wg * r**power * fun(r))
    return total


def test_support_values():
    for k in KERNS:
        assert K.support(k) == K.SUPPORT[k] == K.SUPPORTS[k]
    assert K.support(0) == 2.0 and K.support(1) == 3.0 and K.support(3) == 2.5


@pytest.mark.parametrize("kern", KERNS)
@pytest.mark.parametrize("dim", DIMS)
def test_normalised_and_moments(kern, dim):
    h = 0.37
    wf = lambda r: _w_arr(r, h, dim, kern)  # noqa: E731
    df = lambda r: _dwdr_arr(r, h, dim, kern)  # noqa: E731
    norm = SURFACE[dim] * _radial_integral(wf, kern, h, dim - 1)
    assert norm == pytest.approx(1.0, abs=1e-12)
    # int x_k dW/dx_k dV = -1 per component: radially int r W' dV = -d
    xdw = SURFACE[dim] * _radial_integral(df, kern, h, dim) / dim
    assert xdw == pytest.approx(-1.0, abs=1e-12)
    # second moment is positive and O(h^2) (sanity that h scales the kernel)
    m2 = SURFACE[dim] * _radial_integral(wf, kern, h, dim + 1)
    assert 0.05 * h * h < m2 < 3.0 * h * h


@pytest.mark.parametrize("kern", KERNS)
@pytest.mark.parametrize("dim", [2, 3])
def test_cartesian_quadrature(kern, dim):
    """Integral, first moments and int x dW/dx on a Cartesian grid (independent of the radial form)."""
    h = 1.0
    R = K.support(kern) * h
    n = 161 if dim == 2 else 61
    # offset grid so that the origin is not a node and the sum is not trivially symmetric
    g = np.linspace(-R, R, n, endpoint=False) + (2 * R / n) * 0.37
    dv = (2 * R / n) ** dim
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    r = np.sqrt((pts**2).sum(axis=1))
    wv = _w_arr(r, h, dim, kern)
    assert wv.sum() * dv == pytest.approx(1.0, abs=3e-3)
    for k in range(dim):
        assert (pts[:, k] * wv).sum() * dv == pytest.approx(0.0, abs=5e-3)
    gk = _dwdr_over_r_arr(r, h, dim, kern) * pts[:, 0]  # dW/dx_0
    assert (pts[:, 0] * gk).sum() * dv == pytest.approx(-1.0, abs=5e-3)


F0 = {K.CUBIC: 1.0, K.QUINTIC: 66.0, K.QUADRATIC: 0.75, K.QUARTIC: 14.375}
F1 = {K.CUBIC: 0.25, K.QUINTIC: 26.0, K.QUADRATIC: 0.1875, K.QUARTIC: 4.75}
F2 = {K.CUBIC: 0.0, K.QUINTIC: 1.0, K.QUADRATIC: 0.0, K.QUARTIC: 0.0625}
SIG = {
    K.CUBIC: (2 / 3, 10 / (7 * math.pi), 1 / math.pi),
    K.QUINTIC: (1 / 120, 7 / (478 * math.pi), 1 / (120 * math.pi)),
    K.QUADRATIC: (1.0, 2 / math.pi, 5 / (4 * math.pi)),
    K.QUARTIC: (1 / 24, 96 / (1199 * math.pi), 1 / (20 * math.pi)),
}


@pytest.mark.parametrize("kern", KERNS)
@pytest.mark.parametrize("dim", DIMS)
def test_closed_form_values(kern, dim):
    h = 0.5
    s = SIG[kern][dim - 1] / h**dim
    assert K.w(0.0, h, dim, kern) == pytest.approx(s * F0[kern], rel=1e-14)
    assert K.w(1.0 * h, h, dim, kern) == pytest.approx(s * F1[kern], rel=1e-14)
    assert K.w(2.0 * h, h, dim, kern) == pytest.approx(s * F2[kern], rel=1e-14, abs=1e-300)
    R = K.support(kern) * h
    for r in (R, R * (1 + 1e-12), 1.5 * R, 10 * R, 1e30):
        assert K.w(r, h, dim, kern) == 0.0
        assert K.dwdr(r, h, dim, kern) == 0.0
        assert K.dwdr_over_r(r, h, dim, kern) == 0.0


def test_cubic_matches_monaghan_alpha_form():
    # alpha_3 = 3/(2 pi h^3) * (2/3 - q^2 + q^3/2) is the same cubic
    h = 0.8
    for q in np.linspace(0, 2.2, 23):
        if q < 1:
            ref = 3 / (2 * math.pi * h**3) * (2 / 3 - q * q + q**3 / 2)
        elif q < 2:
            ref = 3 / (2 * math.pi * h**3) * (2 - q) ** 3 / 6
        else:
            ref = 0.0
        assert K.w(q * h, h, 3, 0) == pytest.approx(ref, rel=1e-13, abs=1e-300)


@pytest.mark.parametrize("kern", KERNS)
@pytest.mark.parametrize("dim", DIMS)
def test_dwdr_finite_difference_and_continuity(kern, dim):
    h = 0.9
    R = K.support(kern) * h
    # avoid the breakpoints themselves (derivative one-sided there for the quadratic at 0)
    r = np.linspace(0.013, R - 0.013, 157)
    eps = 1e-6
    fd = (_w_arr(r + eps, h, dim, kern) - _w_arr(r - eps, h, dim, kern)) / (2 * eps)
    an = _dwdr_arr(r, h, dim, kern)
    np.testing.assert_allclose(an, fd, rtol=1e-6, atol=1e-7 * abs(an).max())
    np.testing.assert_allclose(_dwdr_over_r_arr(r, h, dim, kern) * r, an, rtol=1e-13, atol=1e-300)
    # W and dW/dr continuous across every breakpoint (both are C1 or better)
    for b in BREAKS[kern][1:]:
        rb = b * h
        lo, hi = rb * (1 - 1e-10), rb * (1 + 1e-10)
        assert abs(K.w(lo, h, dim, kern) - K.w(hi, h, dim, kern)) < 1e-8 * K.w(0.0, h, dim, kern)
        assert abs(K.dwdr(lo, h, dim, kern) - K.dwdr(hi, h, dim, kern)) < 1e-7 * abs(an).max()
    # dW/dr <= 0 inside the support: every kernel decreases monotonically
    assert (an <= 0).all()


@pytest.mark.parametrize("kern", [K.CUBIC, K.QUINTIC, K.QUARTIC])
@pytest.mark.parametrize("dim", DIMS)
def test_dwdr_over_r_limit_at_origin(kern, dim):
    h = 1.3
    at0 = K.dwdr_over_r(0.0, h, dim, kern)
    near = K.dwdr_over_r(1e-7 * h, h, dim, kern)
    assert at0 == pytest.approx(near, rel=1e-6)
    assert at0 < 0


@pytest.mark.parametrize("kern", [0, 1, 2, 3])
def test_q_peak_is_where_the_gradient_peaks(kern):
    """Q_PEAK (the wall pairs' gradient floor) against a dense scan of |dW/dr|."""
    s = K.SUPPORT[kern]
    q = np.linspace(1e-9, s, 30001)
    g = np.array([K.dwdr_over_r(v, 1.0, 2, kern) * v for v in q])
    assert K.Q_PEAK[kern] == pytest.approx(q[np.argmin(g)], abs=s / 30000)
