"""The pair pass: continuity, div v, momentum, energy, in one sweep over the neighbour list.

Rows 0..n-1 are the particles that move; columns may also be ghost particles (index >= n),
whose state the boundaries module has copied from their sources. The list is a full list
(i->j and j->i), so every row is independent and the sweep runs in parallel without atomics.
The flags are loop-invariant, so a term a scene does not ask for is a branch that is never
taken; dim is the array's width, and the z terms exist only when dim == 3.
Formulas: docs/theory.md.
"""
import numpy as np
from numba import njit, prange

from .kernels import dwdr_over_r, dwdr_over_r_cubic_ih


# Columns of the packed state a pair reads from its neighbour: one row per particle, so a
# neighbour costs one or two cache lines instead of one line in each of ten arrays (the
# sweep over a cell-sorted list is bound by these gathers: 1.4x faster packed).
PX, PV, PVOL, PPR, PC, PH, PRHO, PVISC = 0, 3, 6, 7, 8, 9, 10, 11
NPACK = 12


@njit(cache=True, parallel=True)
def pack(m, x, v, mass, rho, p, c, h, visc, out):
    """out[i] = (x, v (z = 0 in 2D), m/rho, p/rho^2, c, h, rho, visc) for rows 0..m-1."""
    dim = x.shape[1]
    for i in prange(m):
        for a in range(3):
            out[i, PX + a] = x[i, a] if a < dim else 0.0
            out[i, PV + a] = v[i, a] if a < dim else 0.0
        r = rho[i]
        out[i, PVOL] = mass[i] / r
        out[i, PPR] = p[i] / (r * r)
        out[i, PC] = c[i]
        out[i, PH] = h[i]
        out[i, PRHO] = r
        out[i, PVISC] = visc[i]


@njit(cache=True, parallel=True, fastmath=True)
def pair_pass(n, start, nbr, P, dim, pid, active, all_active, supp, kern,
              alpha, beta, with_av, with_visc, with_energy, cross_parts,
              delta, diffuse, rho0, c0sq, body, qpk,
              acc, drho, de, divv, nnb):
    """P: the packed state of rows 0..n+ghosts-1 (see ``pack``)."""
    for i in prange(n):
        ax = 0.0
        ay = 0.0
        az = 0.0
        dr = 0.0
        dei = 0.0
        cnt = 0
        ddiff = 0.0
        if all_active or active[i]:
            xi = P[i, PX]
            yi = P[i, PX + 1]
            zi = P[i, PX + 2]
            vxi = P[i, PV]
            vyi = P[i, PV + 1]
            vzi = P[i, PV + 2]
            rhoi = P[i, PRHO]
            pri = P[i, PPR]
            hi = P[i, PH]
            ci = P[i, PC]
            visci = P[i, PVISC]
            # hydrostatic density step per unit length along gravity (Fourtakas et al. 2019)
            hyd = rho0[i] / c0sq[i] if diffuse[i] else 0.0
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if not all_active and not active[j]:
                    continue
                if not cross_parts and pid[j] != pid[i]:
                    continue
                rx = xi - P[j, PX]
                ry = yi - P[j, PX + 1]
                rz = zi - P[j, PX + 2]
                r2 = rx * rx + ry * ry + rz * rz
                hij = 0.5 * (hi + P[j, PH])
                rs = supp * hij
                if r2 >= rs * rs or r2 == 0.0:
                    continue
                cnt += 1
                r = np.sqrt(r2)
                # grad_i W = fr * (x_i - x_j); the default cubic spline takes the inlined path
                if j >= n and r < qpk * hij:
                    # a mirror ghost nearer than the gradient's peak pushes with the peak's
                    # strength (Thomas & Couchman 1992 for wall pairs only): the true
                    # gradient fades to zero as a particle reaches its wall, and particles
                    # driven onto the plane would stay there as a layer the fluid rides on
                    rp = qpk * hij
                    fr = dwdr_over_r(rp, hij, dim, kern) * rp / r
                elif kern == 0:
                    fr = dwdr_over_r_cubic_ih(r, 1.0 / hij, dim)
                else:
                    fr = dwdr_over_r(r, hij, dim, kern)
                gx = fr * rx
                gy = fr * ry
                gz = fr * rz
                vx = vxi - P[j, PV]
                vy = vyi - P[j, PV + 1]
                vz = vzi - P[j, PV + 2]
                vdotg = vx * gx + vy * gy + vz * gz
                vj = P[j, PVOL]
                rhoj = P[j, PRHO]
                mj = vj * rhoj
                # rho_i sum_j V_j v_ij . grad W: weighting by volume rather than mass keeps
                # the rate right across a density jump (an 8:1 shock tube)
                dr += vj * vdotg
                if diffuse[i] and j < n:
                    # delta-SPH density diffusion (Molteni & Colagrossi 2009) on the density
                    # minus its hydrostatic part, so a fluid at rest under gravity stays put;
                    # a ghost mirrors its source's density, not the hydrostatic one, so
                    # ghosts take no part
                    bx = body[0] * rx + body[1] * ry + (body[2] * rz if dim == 3 else 0.0)
                    drt = (rhoj - rhoi) + hyd * bx
                    ddiff += vj * drt * (rx * gx + ry * gy + rz * gz) \
                        / (r2 + 0.01 * hij * hij) * hij * 0.5 * (ci + P[j, PC])
                fp = pri + P[j, PPR]
                if with_av:
                    vr = vx * rx + vy * ry + vz * rz
                    if vr < 0.0:
                        muij = hij * vr / (r2 + 0.01 * hij * hij)
                        fp += (-alpha * 0.5 * (ci + P[j, PC]) * muij + beta * muij * muij) \
                            / (0.5 * (rhoi + rhoj))
                ax -= mj * fp * gx
                ay -= mj * fp * gy
                az -= mj * fp * gz
                if with_energy:
                    dei += 0.5 * mj * fp * vdotg
                if with_visc:
                    # Morris et al. (1997) laminar viscosity; visc is the dynamic viscosity MU
                    fv = mj * (visci + P[j, PVISC]) * (rx * gx + ry * gy + rz * gz) \
                        / (rhoi * rhoj * (r2 + 0.01 * hij * hij))
                    ax += fv * vx
                    ay += fv * vy
                    az += fv * vz
                    if with_energy:
                        dei -= 0.5 * fv * (vx * vx + vy * vy + vz * vz)
        acc[i, 0] = ax
        acc[i, 1] = ay
        if dim == 3:
            acc[i, 2] = az
        drho[i] = P[i, PRHO] * dr - 2.0 * delta * ddiff
        # the continuity form, so h and rho stay consistent: h ~ (m/rho)^(1/d)
        divv[i] = -dr
        de[i] = dei
        nnb[i] = cnt


@njit(cache=True, parallel=True, fastmath=True)
def strain_rate(n, start, nbr, x, v, mass, rho, h, active, supp, kern, out):
    """Symmetric velocity gradient, Voigt order xx, yy, zz, xy, yz, zx (output only)."""
    dim = x.shape[1]
    for i in prange(n):
        l00 = l01 = l02 = l10 = l11 = l12 = l20 = l21 = l22 = 0.0
        if active[i]:
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                rx = x[i, 0] - x[j, 0]
                ry = x[i, 1] - x[j, 1]
                rz = x[i, 2] - x[j, 2] if dim == 3 else 0.0
                r2 = rx * rx + ry * ry + rz * rz
                hij = 0.5 * (h[i] + h[j])
                rs = supp * hij
                if r2 >= rs * rs or r2 == 0.0 or not active[j]:
                    continue
                fr = dwdr_over_r(np.sqrt(r2), hij, dim, kern)
                wj = mass[j] / rho[j] * fr
                dvx = v[j, 0] - v[i, 0]
                dvy = v[j, 1] - v[i, 1]
                dvz = v[j, 2] - v[i, 2] if dim == 3 else 0.0
                l00 += wj * dvx * rx
                l01 += wj * dvx * ry
                l02 += wj * dvx * rz
                l10 += wj * dvy * rx
                l11 += wj * dvy * ry
                l12 += wj * dvy * rz
                l20 += wj * dvz * rx
                l21 += wj * dvz * ry
                l22 += wj * dvz * rz
        out[i, 0] = l00
        out[i, 1] = l11
        out[i, 2] = l22
        out[i, 3] = 0.5 * (l01 + l10)
        out[i, 4] = 0.5 * (l12 + l21)
        out[i, 5] = 0.5 * (l02 + l20)
