"""Equations of state: pressure and sound speed per particle.

Each EOS of the deck becomes one row of a parameter table; every particle points at its row.
One prange loop evaluates all particles whatever mix of EOS kinds a scene has.
Formulas and their sources are in docs/theory.md.
"""
import numpy as np
from numba import njit, prange

LINEAR_POLYNOMIAL = 1
GRUNEISEN = 4
IDEAL_GAS = 12
MURNAGHAN = 19

NPARAM = 10

# Which kinds (and which parameters) make p depend on internal energy: when none does, the
# energy equation cannot change the pressure and the step skips it.


def energy_dependent(kind, params):
    if kind == LINEAR_POLYNOMIAL:
        return any(abs(params[k]) > 0.0 for k in (4, 5, 6))
    if kind == GRUNEISEN:
        return abs(params[4]) > 0.0 or abs(params[5]) > 0.0
    if kind == IDEAL_GAS:
        return True
    return False


@njit(cache=True, inline="always")
def _gruneisen_cold(mu, rho0, prm):
    c = prm[0]
    s1 = prm[1]
    s2 = prm[2]
    s3 = prm[3]
    g0 = prm[4]
    a = prm[5]
    if mu <= 0.0:
        return rho0 * c * c * mu
    den = 1.0 - (s1 - 1.0) * mu - s2 * mu * mu / (mu + 1.0) - s3 * mu * mu * mu / ((mu + 1.0) * (mu + 1.0))
    num = rho0 * c * c * mu * (1.0 + (1.0 - 0.5 * g0) * mu - 0.5 * a * mu * mu)
    return num / (den * den)


@njit(cache=True, inline="always")
def pressure_sound(kind, prm, rho, rho0, e):
    """Pressure and squared sound speed for one particle (e: internal energy per unit mass)."""
    mu = rho / rho0 - 1.0
    if kind == MURNAGHAN:
        gam = prm[0]
        k0 = prm[1]
        ratio = rho / rho0
        # one power serves p and c: r^gam = r^(gam-1) r. gamma = 7 (water, Monaghan 1994)
        # takes three multiplications instead of pow, the dearest part of a fluid's EOS
        if gam == 7.0:
            r2 = ratio * ratio
            rg1 = r2 * r2 * r2
        else:
            rg1 = ratio ** (gam - 1.0)
        p = k0 * (rg1 * ratio - 1.0)
        c2 = k0 * gam * rg1 / rho0
    elif kind == LINEAR_POLYNOMIAL:
        c0 = prm[0]
        c1 = prm[1]
        c2c = prm[2]
        c3 = prm[3]
        c4 = prm[4]
        c5 = prm[5]
        c6 = prm[6]
        # LS-DYNA drops the quadratic terms in tension (our choice, docs/theory.md)
        mup = mu if mu > 0.0 else 0.0
        m2 = mup * mup
        ev = rho0 * e  # energy per unit reference volume
        p = c0 + c1 * mu + c2c * m2 + c3 * mu * mu * mu + (c4 + c5 * mu + c6 * m2) * ev
        dpdmu = c1 + 2.0 * c2c * mup + 3.0 * c3 * mu * mu + (c5 + 2.0 * c6 * mup) * ev
        dpde = (c4 + c5 * mu + c6 * m2) * rho0
        c2 = dpdmu / rho0 + dpde * p / (rho * rho)
    elif kind == GRUNEISEN:
        g0 = prm[4]
        a = prm[5]
        ev = rho0 * e
        p = _gruneisen_cold(mu, rho0, prm) + (g0 + a * mu) * ev
        dmu = 1e-6
        dcold = (_gruneisen_cold(mu + dmu, rho0, prm) - _gruneisen_cold(mu - dmu, rho0, prm)) / (2.0 * dmu)
        c2 = (dcold + a * ev) / rho0 + (g0 + a * mu) * rho0 * p / (rho * rho)
    else:  # IDEAL_GAS: p = (gamma - 1) rho e, gamma = CP0/CV0
        gam = prm[1] / prm[0]
        p = (gam - 1.0) * rho * e
        c2 = gam * p / rho
    return p, c2


@njit(cache=True, parallel=True)
def update_pressure(n, eos_row, eos_kind, eos_prm, rho, rho0, e, pcut, c_floor2, p_out, c_out):
    """Pressure and sound speed of particles 0..n-1; PC cuts tension off at pcut."""
    for i in prange(n):
        p, c = particle_state(i, eos_row, eos_kind, eos_prm, rho, rho0, e, pcut, c_floor2)
        p_out[i] = p
        c_out[i] = c


@njit(cache=True, inline="always")
def particle_state(i, eos_row, eos_kind, eos_prm, rho, rho0, e, pcut, c_floor2):
    """(p, c) of particle i: its EOS, tension cut off at pcut, c^2 floored."""
    r = eos_row[i]
    p, c2 = pressure_sound(eos_kind[r], eos_prm[r], rho[i], rho0[i], e[i])
    if p < pcut[i]:
        p = pcut[i]
    if c2 < c_floor2[i]:
        c2 = c_floor2[i]
    return p, np.sqrt(c2)


#: the same, called rather than inlined: for the few rows (ghosts) where a second inlined
#: copy of every EOS would only lengthen the compile
particle_state_call = njit(cache=True)(particle_state.py_func)


# 8-point Gauss-Legendre nodes and weights on [-1, 1]
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


@njit(cache=True, parallel=True)
def compression_energy(n, eos_row, eos_kind, eos_prm, rho, rho0, pcut, mass):
    """The energy stored by compressing the particles when no EOS depends on e and the run
    does not integrate the energy equation: sum m int_{rho0}^{rho} p(r) / r^2 dr, p cut at
    PC as in the step (8-point Gauss-Legendre)."""
    total = 0.0
    for i in prange(n):
        r = eos_row[i]
        a = rho0[i]
        b = rho[i]
        half = 0.5 * (b - a)
        mid = 0.5 * (b + a)
        s = 0.0
        for k in range(_GL_X.shape[0]):
            rr = mid + half * _GL_X[k]
            p, _ = pressure_sound(eos_kind[r], eos_prm[r], rr, a, 0.0)
            if p < pcut[i]:
                p = pcut[i]
            s += _GL_W[k] * p / (rr * rr)
        total += mass[i] * half * s
    return total


def reference_sound_speed(kind, prm, rho0, e0):
    """Sound speed at the reference state, used as the floor that keeps c real in tension."""
    _, c2 = pressure_sound(kind, prm, rho0, rho0, e0)
    return float(np.sqrt(max(c2, 0.0)))
