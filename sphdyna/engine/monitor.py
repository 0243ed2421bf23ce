"""Global statistics and diagnostics, computed only at output or GLSTAT times."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

# Below these mean neighbour counts a part is starved: its kernel sums no longer
# approximate anything (a lattice at CSLH = 1.2 with the cubic spline has about 17 in 2D
# and 57 in 3D).
STARVED = {2: 5.0, 3: 12.0}

# A real pair closer than this fraction of the initial minimum spacing means particles pair up
PAIRING = 0.2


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


def part_neighbours(st, nnb, nparts):
    """(mean, min) neighbour count per part index."""
    cnt = np.bincount(st.part, minlength=nparts)
    tot = np.bincount(st.part, weights=nnb, minlength=nparts)
    mins = np.full(nparts, np.iinfo(np.int64).max)
    np.minimum.at(mins, st.part, nnb)
    return tot / np.maximum(cnt, 1), mins


@njit(cache=True, parallel=True)
def min_pair_distance(n, x, start, nbr):
    """Smallest distance between listed real pairs (the pairing-instability diagnostic)."""
    dim = x.shape[1]
    best = np.inf
    for i in prange(n):
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if j >= n:  # a ghost can sit on its source (a particle on a wall)
                continue
            d2 = 0.0
            for a in range(dim):
                d = x[i, a] - x[j, a]
                d2 += d * d
            best = min(best, d2)
    return np.sqrt(best)
