"""SPH kernels (SPHKERN 0..3), normalised in 1D, 2D and 3D.

All kernels are radial splines W(r, h) = sigma_d / h^d * f(q), q = r / h, with
compact support ``support(kern) * h``:

=====  =====================================================  =======  ==============================
kern   f(q)                                                    support  sigma_d (1D, 2D, 3D)
=====  =====================================================  =======  ==============================
0      cubic B-spline, Monaghan (1992)                         2        2/3, 10/(7 pi), 1/pi
       1 - 1.5 q^2 + 0.75 q^3 (q<1); 0.25 (2-q)^3 (q<2)
1      quintic spline, Morris (1996)                           3        1/120, 7/(478 pi), 1/(120 pi)
       (3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5, terms dropped
       as q passes 1 and 2
2      quadratic, Johnson, Stryk & Beissel (1996)              2        1, 2/pi, 5/(4 pi)
       3/16 q^2 - 3/4 q + 3/4
3      quartic M5 B-spline (Schoenberg 1946; in SPH see        2.5      1/24, 96/(1199 pi), 1/(20 pi)
       Monaghan 2005 / Price 2012)
       (5/2-q)^4 - 5 (3/2-q)^4 + 10 (1/2-q)^4, terms
       dropped as q passes 1/2 and 3/2
=====  =====================================================  =======  ==============================

The 3D quintic constant is 1/(120 pi); some papers print 3/(359 pi), which does
not integrate to one (checked exactly with rational arithmetic and by the tests).

Every function here is an ``@njit`` scalar function so pair loops elsewhere in
the engine can call it; they are also callable from plain Python.
"""

import math

import numba as nb
import numpy as np

CUBIC = 0
QUINTIC = 1
QUADRATIC = 2
QUARTIC = 3

#: the kernels by name, indexed by SPHKERN (for the log and the run record)
NAMES = {CUBIC: "cubic spline", QUINTIC: "quintic spline", QUADRATIC: "quadratic",
         QUARTIC: "quartic (M5) spline"}

#: support radius in units of h, indexed by SPHKERN (python-side copy)
SUPPORT = {CUBIC: 2.0, QUINTIC: 3.0, QUADRATIC: 2.0, QUARTIC: 2.5}
SUPPORTS = np.array([2.0, 3.0, 2.0, 2.5])

#: q = r/h where |dW/dr| peaks, indexed by SPHKERN: nearer than that the repulsion of two
#: particles under pressure weakens as they approach (the root of the pairing instability).
#: Cubic: 2/3; quintic: the root of f'' = 20(3-q)^3 - 120(2-q)^3 + 300(1-q)^3 in (0.5, 1);
#: quadratic: 0 (its gradient is largest at r = 0); quartic M5: (1.5 sqrt5 - 2.5)/(sqrt5 - 1).
Q_PEAK = np.array([2.0 / 3.0, 0.7592984807384504, 0.0,
                   (1.5 * math.sqrt(5.0) - 2.5) / (math.sqrt(5.0) - 1.0)])

# sigma_d per kernel (row) and dimension (column 0 unused, 1..3)
_SIGMA = np.array(
    [
        [0.0, 2.0 / 3.0, 10.0 / (7.0 * math.pi), 1.0 / math.pi],
        [0.0, 1.0 / 120.0, 7.0 / (478.0 * math.pi), 1.0 / (120.0 * math.pi)],
        [0.0, 1.0, 2.0 / math.pi, 5.0 / (4.0 * math.pi)],
        [0.0, 1.0 / 24.0, 96.0 / (1199.0 * math.pi), 1.0 / (20.0 * math.pi)],
    ]
)

_C1 = 2.0 / 3.0
_C2 = 10.0 / (7.0 * math.pi)
_C3 = 1.0 / math.pi


@nb.njit(cache=True, inline="always")
def _hpow(h, dim):
    # dim is 2 or 3 in the engine; a branch beats a pow() call in the hot loop
    if dim == 3:
        return h * h * h
    if dim == 2:
        return h * h
    return h


@nb.njit(cache=True, inline="always")
def cubic_sigma(dim):
    if dim == 3:
        return _C3
    if dim == 2:
        return _C2
    return _C1


@nb.njit(cache=True)
def support(kern):
    """Support radius of kernel ``kern`` in units of h."""
    if kern == QUINTIC:
        return 3.0
    if kern == QUARTIC:
        return 2.5
    return 2.0


@nb.njit(cache=True)
def sigma(dim, kern):
    """Normalisation constant sigma_d (W = sigma_d / h^d f(q))."""
    return _SIGMA[kern, dim]


# --------------------------------------------------------------------------- f(q)


@nb.njit(cache=True, inline="always")
def _f_cubic(q):
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t
    return 0.0


@nb.njit(cache=True, inline="always")
def _df_cubic(q):
    if q < 1.0:
        return q * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * t * t
    return 0.0


@nb.njit(cache=True, inline="always")
def _dfq_cubic(q):
    """f'(q)/q, finite at q = 0 (no 0/0 for coincident particles).

    Both pieces are computed and one is selected, so the pair loops that call
    this stay branch-free and vectorise; 0 beyond q = 2.
    """
    inner = -3.0 + 2.25 * q
    t = max(2.0 - q, 0.0)
    outer = -0.75 * t * t / max(q, 1.0)
    return inner if q < 1.0 else outer


@nb.njit(cache=True, inline="always")
def _f_quintic(q):
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    s = t3 * t3 * t3 * t3 * t3
    if q < 2.0:
        t2 = 2.0 - q
        s -= 6.0 * t2 * t2 * t2 * t2 * t2
        if q < 1.0:
            t1 = 1.0 - q
            s += 15.0 * t1 * t1 * t1 * t1 * t1
    return s


@nb.njit(cache=True, inline="always")
def _df_quintic(q):
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    s = -5.0 * t3 * t3 * t3 * t3
    if q < 2.0:
        t2 = 2.0 - q
        s += 30.0 * t2 * t2 * t2 * t2
        if q < 1.0:
            t1 = 1.0 - q
            s -= 75.0 * t1 * t1 * t1 * t1
    return s


@nb.njit(cache=True, inline="always")
def _f_quadratic(q):
    if q < 2.0:
        return 0.1875 * q * q - 0.75 * q + 0.75
    return 0.0


@nb.njit(cache=True, inline="always")
def _df_quadratic(q):
    if q < 2.0:
        return 0.375 * q - 0.75
    return 0.0


@nb.njit(cache=True, inline="always")
def _f_quartic(q):
    if q >= 2.5:
        return 0.0
    t = 2.5 - q
    s = t * t * t * t
    if q < 1.5:
        t = 1.5 - q
        s -= 5.0 * t * t * t * t
        if q < 0.5:
            t = 0.5 - q
            s += 10.0 * t * t * t * t
    return s


@nb.njit(cache=True, inline="always")
def _df_quartic(q):
    if q >= 2.5:
        return 0.0
    t = 2.5 - q
    s = -4.0 * t * t * t
    if q < 1.5:
        t = 1.5 - q
        s += 20.0 * t * t * t
        if q < 0.5:
            t = 0.5 - q
            s -= 40.0 * t * t * t
    return s


@nb.njit(cache=True, inline="always")
def f(q, kern):
    """Dimensionless kernel shape f(q)."""
    if kern == CUBIC:
        return _f_cubic(q)
    if kern == QUINTIC:
        return _f_quintic(q)
    if kern == QUADRATIC:
        return _f_quadratic(q)
    return _f_quartic(q)


@nb.njit(cache=True, inline="always")
def df(q, kern):
    """df/dq."""
    if kern == CUBIC:
        return _df_cubic(q)
    if kern == QUINTIC:
        return _df_quintic(q)
    if kern == QUADRATIC:
        return _df_quadratic(q)
    return _df_quartic(q)


# --------------------------------------------------------------------------- W, dW/dr


@nb.njit(cache=True, inline="always")
def w_cubic(r, h, dim):
    """Cubic B-spline W(r, h) without the kernel dispatch."""
    return cubic_sigma(dim) / _hpow(h, dim) * _f_cubic(r / h)


@nb.njit(cache=True, inline="always")
def dwdr_cubic(r, h, dim):
    """dW/dr of the cubic B-spline."""
    return cubic_sigma(dim) / (_hpow(h, dim) * h) * _df_cubic(r / h)


@nb.njit(cache=True, inline="always")
def dwdr_over_r_cubic(r, h, dim):
    """(dW/dr) / r of the cubic B-spline, finite at r = 0.

    grad_i W_ij = (x_i - x_j) * dwdr_over_r(r_ij, h_ij): the pair loop gets the
    gradient without a division by r.
    """
    return dwdr_over_r_cubic_ih(r, 1.0 / h, dim)


@nb.njit(cache=True, inline="always")
def dwdr_over_r_cubic_ih(r, inv_h, dim):
    """As ``dwdr_over_r_cubic`` but from 1/h, which a pair loop gets with one division."""
    ih2 = inv_h * inv_h
    if dim == 3:
        s = _C3 * ih2 * ih2 * inv_h
    elif dim == 2:
        s = _C2 * ih2 * ih2
    else:
        s = _C1 * ih2 * inv_h
    return s * _dfq_cubic(r * inv_h)


@nb.njit(cache=True)
def w(r, h, dim, kern):
    """Kernel value W(r, h) in ``dim`` dimensions (1, 2 or 3)."""
    if kern == CUBIC:
        return w_cubic(r, h, dim)
    return _SIGMA[kern, dim] / _hpow(h, dim) * f(r / h, kern)


@nb.njit(cache=True)
def dwdr(r, h, dim, kern):
    """Radial derivative dW/dr (negative inside the support)."""
    if kern == CUBIC:
        return dwdr_cubic(r, h, dim)
    return _SIGMA[kern, dim] / (_hpow(h, dim) * h) * df(r / h, kern)


@nb.njit(cache=True)
def dwdr_over_r(r, h, dim, kern):
    """(dW/dr) / r, so grad_i W_ij = (x_i - x_j) * dwdr_over_r(r, h).

    Finite at r = 0 for every kernel except the quadratic, whose slope at the
    origin is not zero (its gradient is undefined at r = 0; we return 0 there,
    which is what symmetry gives).
    """
    if kern == CUBIC:
        return dwdr_over_r_cubic(r, h, dim)
    if r <= 0.0:
        if kern == QUADRATIC:
            return 0.0
        # f'(q)/q -> f''(0) for the smooth-at-origin splines
        if kern == QUINTIC:
            return _SIGMA[kern, dim] / (_hpow(h, dim) * h * h) * (20.0 * 27.0 - 120.0 * 8.0 + 300.0)
        return _SIGMA[kern, dim] / (_hpow(h, dim) * h * h) * (12.0 * 6.25 - 60.0 * 2.25 + 120.0 * 0.25)
    return dwdr(r, h, dim, kern) / r
