"""Kick-drift-kick leapfrog with one pair pass per cycle (second order, time-reversible).

    v_half = v_n + dt/2 a_n            x_{n+1} = x_n + dt v_half
    predicted at n+1 for the pair pass: v* = v_half + dt/2 a_n, rho* = rho_n + dt drho_n
    after the pass:  v_{n+1} = v_half + dt/2 a_{n+1},
                     rho_{n+1} = rho* + dt/2 (drho_{n+1} - drho_n)   (same for e)

a_n includes body loads and global damping; SPC-fixed components stay at zero. Only rows
0..n-1 (the real particles) are touched.
"""
import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _total_acc(i, a, acc, body, loaded, damp, damp_scale, v):
    ai = acc[i, a]
    if loaded[i]:
        ai += body[a]
    if damp > 0.0:
        ai -= damp * damp_scale[a] * v[i, a]
    return ai


@njit(cache=True, inline="always")
def predict_row(i, dt, x, v, v_half, acc, body, loaded, damp, damp_scale, fixed, has_fixed,
                rho, drho, e, de, with_energy, active, mass):
    """The kick and drift of row i; returns its share of the external work and of the
    damped energy (``predict``), before the factors dt and dt D."""
    dim = x.shape[1]
    hdt = 0.5 * dt
    wi = 0.0
    di = 0.0
    for a in range(dim):
        ai = _total_acc(i, a, acc, body, loaded, damp, damp_scale, v)
        vh = v[i, a] + hdt * ai
        if has_fixed and fixed[i, a]:
            vh = 0.0
            ai = 0.0
        v_half[i, a] = vh
        x[i, a] += dt * vh
        v[i, a] = vh + hdt * ai
        if loaded[i]:
            wi += body[a] * vh
        di += damp_scale[a] * vh * vh
    if active[i]:
        rho[i] += dt * drho[i]
        if with_energy:
            e[i] += dt * de[i]
        return mass[i] * wi, mass[i] * di
    return 0.0, 0.0


@njit(cache=True, parallel=True)
def predict(n, dt, x, v, v_half, acc, body, loaded, damp, damp_scale, fixed, has_fixed,
            rho, drho, e, de, with_energy, active, mass):
    """The kick and drift; returns the step's external work of the body loads and the
    energy the global damping takes out, each force times v_half, the velocity at the
    step's middle: dt sum m b . v_half and dt D sum m s_a v_half,a^2 (active particles; a
    held component has v_half = 0)."""
    work = 0.0
    damped = 0.0
    for i in prange(n):
        wi, di = predict_row(i, dt, x, v, v_half, acc, body, loaded, damp, damp_scale, fixed,
                             has_fixed, rho, drho, e, de, with_energy, active, mass)
        work += wi
        damped += di
    return dt * work, dt * damp * damped


@njit(cache=True, inline="always")
def correct_row(i, dt, v, v_half, acc, body, loaded, damp, damp_scale, fixed, has_fixed,
                rho, drho_new, drho_old, e, de_new, de_old, with_energy, active):
    dim = v.shape[1]
    hdt = 0.5 * dt
    for a in range(dim):
        # damping acts on the predicted velocity, the best estimate of v_{n+1}
        ai = _total_acc(i, a, acc, body, loaded, damp, damp_scale, v)
        vn = v_half[i, a] + hdt * ai
        if has_fixed and fixed[i, a]:
            vn = 0.0
        v[i, a] = vn
    if active[i]:
        rho[i] += hdt * (drho_new[i] - drho_old[i])
        if with_energy:
            e[i] += hdt * (de_new[i] - de_old[i])


@njit(cache=True, parallel=True)
def correct(n, dt, v, v_half, acc, body, loaded, damp, damp_scale, fixed, has_fixed,
            rho, drho_new, drho_old, e, de_new, de_old, with_energy, active):
    for i in prange(n):
        correct_row(i, dt, v, v_half, acc, body, loaded, damp, damp_scale, fixed, has_fixed,
                    rho, drho_new, drho_old, e, de_new, de_old, with_energy, active)


@njit(cache=True, inline="always")
def row_health(i, x, v, rho):
    """(non-finite count, |v_i|^2) of row i, for ``health`` and ``signal_dt``."""
    dim = x.shape[1]
    s = 0.0
    bad = 0
    for a in range(dim):
        s += v[i, a] * v[i, a]
        if not np.isfinite(x[i, a]):
            bad += 1
    if not np.isfinite(s) or not np.isfinite(rho[i]):
        bad += 1
    return bad, s


@njit(cache=True, inline="always")
def row_signal(h, c, i, v2):
    """h_i / (c_i + |v_i|), inf where the signal speed is zero."""
    sig = c[i] + np.sqrt(v2)
    return h[i] / sig if sig > 0.0 else np.inf


@njit(cache=True, parallel=True)
def signal_dt(n, h, c, v):
    """min over particles of h / (c + |v|): the CFL bound before the TSSFAC factor."""
    dim = v.shape[1]
    best = np.inf
    for i in prange(n):
        s = 0.0
        for a in range(dim):
            s += v[i, a] * v[i, a]
        best = min(best, row_signal(h, c, i, s))
    return best


@njit(cache=True, parallel=True)
def health(n, x, v, rho):
    """(all finite, max |v|^2, min rho) over the real particles, in one sweep."""
    vmax2 = 0.0
    rmin = np.inf
    bad = 0
    for i in prange(n):
        b, s = row_health(i, x, v, rho)
        bad += b
        vmax2 = max(vmax2, s)
        rmin = min(rmin, rho[i])
    return bad == 0, vmax2, rmin


@njit(cache=True, parallel=True)
def outside_box(n, x, lo, hi, dead, out):
    """out[i]: particle i is live and outside the box [lo, hi]; returns how many."""
    dim = x.shape[1]
    count = 0
    for i in prange(n):
        o = False
        if not dead[i]:
            for a in range(dim):
                if x[i, a] < lo[a] or x[i, a] > hi[a]:
                    o = True
        out[i] = o
        if o:
            count += 1
    return count
