"""Global statistics and diagnostics, computed only at output or GLSTAT times."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from . import kernels

# Below these mean neighbour counts a part is starved: its kernel sums no longer
# approximate anything (a lattice at CSLH = 1.2 with the cubic spline has about 17 in 2D
# and 57 in 3D).
STARVED = {2: 5.0, 3: 12.0}

# Pairing: a particle is paired when its nearest real neighbour is closer than PAIRED x its
# own spacing (m/rho)^(1/d); a part is warned about when more than PAIRED_FRACTION of it is.
# Its own spacing, not the initial one: gas compressed 2:1 by a shock halves its spacing
# along the flow without pairing (nearest / own spacing = 0.71), while pairs fall to ~0.1.
# A few particles meeting at a splash or a corner are no instability, so one close pair
# alone does not warn.
PAIRED = 0.4
PAIRED_FRACTION = 0.02


def glstat_row(t, cycle, dt, st, nnb, body):
    n = st.n
    m = st.mass
    v = st.v
    ke = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", v, v)))
    ie = float(np.sum(m * st.e))
    pe = -float(np.sum(m * (st.x @ body))) if body is not None else 0.0
    mom = (m[:, None] * v).sum(axis=0)
    mom = np.concatenate([mom, np.zeros(3 - mom.size)])
    return {
        "time": float(t), "cycle": int(cycle), "dt": float(dt), "kinetic_energy": ke,
        "internal_energy": ie, "potential_energy": pe, "total_energy": ke + ie + pe,
        "total_mass": float(m.sum()), "momentum_x": float(mom[0]), "momentum_y": float(mom[1]),
        "momentum_z": float(mom[2]), "h_min": float(st.h.min()) if n else 0.0,
        "h_mean": float(st.h.mean()) if n else 0.0, "h_max": float(st.h.max()) if n else 0.0,
        "neighbours_min": int(nnb.min()) if n else 0,
        "neighbours_mean": float(nnb.mean()) if n else 0.0,
    }


@njit(cache=True, parallel=True)
def probe_values(pts, x, h, mass, rho, p, v, dim, kern, supp, out):
    """Shepard's kernel interpolation at each probe point (Shepard 1968; Monaghan 2005,
    sec. 2): f(r) = sum_j V_j f_j W(r - x_j, h_j) / sum_j V_j W(r - x_j, h_j), V_j = m_j /
    rho_j, over the real particles. out[k] = pressure, density, velocity (dim), and the
    kernel sum itself (about 1 inside the fluid, below 0.5 outside it; NaN values where no
    particle reaches the point)."""
    n = x.shape[0]
    for k in prange(pts.shape[0]):
        acc = np.zeros(3 + dim)
        for j in range(n):
            r2 = 0.0
            for a in range(dim):
                d = pts[k, a] - x[j, a]
                r2 += d * d
            hj = h[j]
            if r2 >= (supp * hj) ** 2:
                continue
            wv = mass[j] / rho[j] * kernels.w(np.sqrt(r2), hj, dim, kern)
            acc[0] += wv * p[j]
            acc[1] += wv * rho[j]
            for a in range(dim):
                acc[2 + a] += wv * v[j, a]
            acc[2 + dim] += wv
        total = acc[2 + dim]
        for c in range(2 + dim):
            out[k, c] = acc[c] / total if total > 0.0 else np.nan
        out[k, 2 + dim] = total


def part_neighbours(st, nnb, nparts):
    """(mean, min) neighbour count per part index."""
    cnt = np.bincount(st.part, minlength=nparts)
    tot = np.bincount(st.part, weights=nnb, minlength=nparts)
    mins = np.full(nparts, np.iinfo(np.int64).max)
    np.minimum.at(mins, st.part, nnb)
    return tot / np.maximum(cnt, 1), mins


@njit(cache=True, parallel=True)
def nearest_distance(n, x, start, nbr):
    """Each real particle's distance to its nearest listed real neighbour (inf when it has
    none): the pairing-instability diagnostic."""
    dim = x.shape[1]
    out = np.empty(n)
    for i in prange(n):
        best = np.inf
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if j >= n:  # a ghost can sit on its source (a particle on a wall)
                continue
            d2 = 0.0
            for a in range(dim):
                d = x[i, a] - x[j, a]
                d2 += d * d
            best = min(best, d2)
        out[i] = np.sqrt(best)
    return out


def paired_fraction(nn, mass, rho, part, nparts, dim):
    """Per part index: the fraction of its particles whose nearest neighbour is closer than
    PAIRED x their own spacing (m/rho)^(1/d), and that per-particle mask."""
    close = nn < PAIRED * (mass / rho) ** (1.0 / dim)
    cnt = np.bincount(part, minlength=nparts)
    frac = np.bincount(part, weights=close.astype(np.float64), minlength=nparts)
    return frac / np.maximum(cnt, 1), close
