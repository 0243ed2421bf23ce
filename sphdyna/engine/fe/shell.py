"""The Belytschko-Tsay shell (LS-DYNA *SECTION_SHELL ELFORM 2, its default shell).

Belytschko & Tsay 1983 (IJNME 19, "A stabilization procedure for the quadrilateral plate
element with one-point quadrature"), Belytschko, Lin & Tsay 1984 (CMAME 42, "Explicit
algorithms for the nonlinear dynamics of shells"), and LS-DYNA's theory manual, chapter
"Belytschko-Lin-Tsay shell" and its hourglass section. Per element:

* a co-rotational frame (e3 along the diagonals' cross product r31 x r42, e1 along the side
  r21 less its e3 part, e2 = e3 x e1) and the mid-surface coordinates in it; one in-plane
  point at the centre, B_aI = dN_I/dx_a there (B1 = [y24 y31 y42 y13] / 2A,
  B2 = [x42 x13 x24 x31] / 2A); a triangle is LS-DYNA's degenerate quad (N4 = N3, its
  *CONTROL_SHELL ESORT 0 default), not the C0 triangle.
* velocity strains of the mid-surface velocities v and angular velocities w, in the frame:
  d_x = B1 vx + z B1 thy, d_y = B2 vy - z B2 thx, 2 d_xy = B2 vx + B1 vy + z (B2 thy - B1 thx),
  2 d_xz = B1 vz + thy / 4 sum, 2 d_yz = B2 vz - thx / 4 sum (Belytschko, Lin & Tsay 1984;
  the theory manual's BLT velocity strains), at NIP Gauss points through the thickness (NIP 1-10, 0 -> 2, *SECTION_SHELL);
  they are evaluated on the mid-step geometry x - dt v / 2, on which a rigid rotation's
  velocity field has no symmetric part, and the stress is stored in the frame, so no
  objective rate is needed beyond the frame's rotation.
* plane stress at each point (sigma_zz = 0, plane_stress.py); a point whose plastic strain
  reaches FS (*MAT_003) or FAIL (*MAT_024) carries no stress from then on, and the element
  erodes once every point through its thickness has failed; transverse shear elastic (not
  in the yield condition), with the factor SHRF (default 1.0, LS-DYNA's; 5/6 recommended
  for isotropic material);
  resultants N = int sigma dz, M = int z sigma dz, Q = SHRF G t gamma and the nodal forces
  and moments of their virtual power (the manual's f_xI = A (B1I N_xx + B2I N_xy) ...).
* hourglass control of the five modes gamma . (vx, vy, vz, thx, thy), gamma_I = h_I -
  (h . x_a) B_aI, h = (1, -1, 1, -1) (Belytschko & Tsay 1983): *HOURGLASS IHQ 1-3 viscous,
  4-5 stiffness, coefficient QM (default 0.1) for all three kinds (membrane, bending, the
  out-of-plane 'warping' w mode).
* thickness t the mean of the corner thicknesses T1-T4, changed by the points' mean
  plane-stress eps_zz when ISTUPD is 1 (*CONTROL_SHELL; LS-DYNA's default ISTUPD 0 keeps it).

The kernel writes each element's corner forces and moments into (elements, 4, 6) and
core.gather sums them per node."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from . import core
from .plane_stress import plane_stress_return, rate_factor

# columns of ShellSet.mp (per element)
ME, MNU, MRHO, MKIN, MSRC, MSRP, MFAIL = range(7)
NMP = 7
# hourglass modes: membrane x, y; out-of-plane w; bending about x, y
_H = np.array([1.0, -1.0, 1.0, -1.0])


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _frame(P, Rm, xl, B):
    """The element's co-rotational frame Rm (rows e1, e2, e3), its corners' in-plane
    coordinates xl about their centroid, B_aI at the centre; returns the area
    A = ((x3 - x1)(y4 - y2) + (x2 - x4)(y3 - y1)) / 2 (theory manual, BLT shell)."""
    n0, n1, n2 = _cross(P[2, 0] - P[0, 0], P[2, 1] - P[0, 1], P[2, 2] - P[0, 2],
                        P[3, 0] - P[1, 0], P[3, 1] - P[1, 1], P[3, 2] - P[1, 2])
    r = 1.0 / np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    Rm[2, 0], Rm[2, 1], Rm[2, 2] = n0 * r, n1 * r, n2 * r
    s0, s1, s2 = P[1, 0] - P[0, 0], P[1, 1] - P[0, 1], P[1, 2] - P[0, 2]
    d = s0 * Rm[2, 0] + s1 * Rm[2, 1] + s2 * Rm[2, 2]
    s0, s1, s2 = s0 - d * Rm[2, 0], s1 - d * Rm[2, 1], s2 - d * Rm[2, 2]
    r = 1.0 / np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    Rm[0, 0], Rm[0, 1], Rm[0, 2] = s0 * r, s1 * r, s2 * r
    Rm[1, 0], Rm[1, 1], Rm[1, 2] = _cross(Rm[2, 0], Rm[2, 1], Rm[2, 2],
                                          Rm[0, 0], Rm[0, 1], Rm[0, 2])
    for s in range(4):
        for a in range(2):
            acc = 0.0
            for k in range(3):
                acc += (P[s, k] - 0.25 * (P[0, k] + P[1, k] + P[2, k] + P[3, k])) * Rm[a, k]
            xl[s, a] = acc
    x, y = xl[:, 0], xl[:, 1]
    A = 0.5 * ((x[2] - x[0]) * (y[3] - y[1]) + (x[1] - x[3]) * (y[2] - y[0]))
    h = 0.5 / A
    B[0, 0], B[0, 1] = h * (y[1] - y[3]), h * (y[2] - y[0])
    B[0, 2], B[0, 3] = h * (y[3] - y[1]), h * (y[0] - y[2])
    B[1, 0], B[1, 1] = h * (x[3] - x[1]), h * (x[0] - x[2])
    B[1, 2], B[1, 3] = h * (x[1] - x[3]), h * (x[2] - x[0])
    return A


@njit(cache=True)
def _gamma(xl, B, g):
    """Belytschko-Tsay hourglass shape vector gamma_I = h_I - (h . x_a) B_aI: orthogonal to
    every linear field, so a patch in a linear field has no hourglass force."""
    hx = xl[0, 0] - xl[1, 0] + xl[2, 0] - xl[3, 0]
    hy = xl[0, 1] - xl[1, 1] + xl[2, 1] - xl[3, 1]
    for s in range(4):
        g[s] = _H[s] - hx * B[0, s] - hy * B[1, s]


@njit(cache=True)
def _local(Rm, a, out):
    """out = Rm a (global to frame)."""
    for k in range(3):
        out[k] = Rm[k, 0] * a[0] + Rm[k, 1] * a[1] + Rm[k, 2] * a[2]


@njit(cache=True)
def point_update(e, i, d0, d1, d2, dt, mp, ta, tb, tab_x, tab_y, sig, back, epsp, pfail):
    """The in-plane stress of point i of element e advanced by the velocity strain
    (d0, d1, d2) = (d_xx, d_yy, 2 d_xy) over dt: the plane-stress elastic trial and the
    return of plane_stress.py, the failure strain checked. Returns (the stress power's
    work per unit volume over the step, the plastic work per unit volume, the plane-stress
    eps_zz increment); the stress of a point that fails here is zeroed after the work."""
    E, nu = mp[e, ME], mp[e, MNU]
    c11 = E / (1.0 - nu * nu)
    c12, c33 = nu * c11, 0.5 * E / (1.0 + nu)
    s = sig[e, i]
    o0, o1, o2 = s[0], s[1], s[2]
    s[0] += c11 * d0 * dt + c12 * d1 * dt
    s[1] += c12 * d0 * dt + c11 * d1 * dt
    s[2] += c33 * d2 * dt
    dsum, dw = 0.0, 0.0
    if ta[e] >= 0:
        fac = rate_factor(d0, d1, d2, mp[e, MSRC], mp[e, MSRP])
        dep, dsum, dw = plane_stress_return(s, back[e, i], epsp[e, i], E, nu, ta[e],
                                            tb[e], tab_x, tab_y, mp[e, MKIN], fac)
        epsp[e, i] += dep
    # plane stress: eps_zz = -nu/E (s11 + s22) elastic, -(e11p + e22p) plastic
    dzz = -nu / E * (s[0] - o0 + s[1] - o1) - dsum
    work = 0.5 * dt * ((o0 + s[0]) * d0 + (o1 + s[1]) * d1 + (o2 + s[2]) * d2)
    if mp[e, MFAIL] > 0.0 and epsp[e, i] >= mp[e, MFAIL]:
        # FS / FAIL reached: the point carries no stress from here on
        pfail[e, i] = 1
        s[0], s[1], s[2] = 0.0, 0.0, 0.0
    return work, dw, dzz


@njit(cache=True)
def _points(e, dt, t, A, dm, kap, mp, ta, tb, tab_x, tab_y, zeta, wgt, sig, back, epsp,
            pfail, res):
    """Stress update at the element's NIP points; res gets N (0:3), M (3:6), the internal
    energy of the step (6), its plastic work (7), the mean eps_zz increment of the live
    points (8) and their count (9)."""
    for k in range(10):
        res[k] = 0.0
    wsum = 0.0
    for i in range(zeta.shape[0]):
        if pfail[e, i]:
            continue
        z = 0.5 * zeta[i] * t
        d0, d1, d2 = dm[0] + z * kap[0], dm[1] + z * kap[1], dm[2] + z * kap[2]
        work, dw, dzz = point_update(e, i, d0, d1, d2, dt, mp, ta, tb, tab_x, tab_y, sig,
                                     back, epsp, pfail)
        wt = 0.5 * wgt[i] * t
        res[6] += A * wt * work
        res[7] += A * wt * dw
        res[8] += wgt[i] * dzz
        wsum += wgt[i]
        res[9] += 1.0
        s = sig[e, i]
        for c in range(3):
            res[c] += wt * s[c]
            res[3 + c] += wt * z * s[c]
    if wsum > 0.0:
        res[8] /= wsum


@njit(cache=True)
def _hourglass_rates(vl, wl, g, qd):
    for k in range(5):
        qd[k] = 0.0
    for s in range(4):
        qd[0] += g[s] * vl[s, 0]
        qd[1] += g[s] * vl[s, 1]
        qd[2] += g[s] * vl[s, 2]
        qd[3] += g[s] * wl[s, 0]
        qd[4] += g[s] * wl[s, 1]


@njit(cache=True)
def _hourglass(e, dt, t, A, B, qd, mp, shrf, ihq, qm, hg):
    """Hourglass resultants of the five modes; returns their energy of the step. Stiffness
    rates (theory manual, BLT hourglass control; Belytschko, Lin & Tsay 1984), with
    r_m = r_theta = r_w = QM: membrane QM E t A BB / 8, bending QM E t^3 A BB / 192,
    out-of-plane QM SHRF G t^3 BB / 12, BB = B_aI B_aI (the last in the dimension a force
    per unit of the w mode's gamma . vz takes, bending-like in t^3 so that thin plates do
    not lock). IHQ 4-5 integrate the rates; IHQ 1-3 take the same moduli times the
    element's transit time sqrt(A) / c as a viscosity, about QM of critical damping of
    each mode (this scale is ours: the manual's viscous shell coefficients are not
    reproduced)."""
    E, nu, rho = mp[e, ME], mp[e, MNU], mp[e, MRHO]
    G = 0.5 * E / (1.0 + nu)
    BB = 0.0
    for a in range(2):
        for s in range(4):
            BB += B[a, s] * B[a, s]
    km = qm * E * t * A * BB / 8.0
    kw = qm * shrf * G * t ** 3 * BB / 12.0
    kb = qm * E * t ** 3 * A * BB / 192.0
    kk = (km, km, kw, kb, kb)
    tau = np.sqrt(A) / np.sqrt(E / (rho * (1.0 - nu * nu)))
    energy = 0.0
    for k in range(5):
        old = hg[e, k]
        if ihq >= 4:
            hg[e, k] += kk[k] * qd[k] * dt
        else:
            hg[e, k] = kk[k] * tau * qd[k]
        # the work of the resultant applied at each cycle over the half steps either side
        # of it: the trapezoid of the last two resultants on this step's rate, which keeps
        # the central difference's energy balance for the viscous form as well
        energy += 0.5 * (old + hg[e, k]) * qd[k] * dt
    return energy


@njit(cache=True)
def _corner_forces(e, A, B, g, Rm, res, qs, hg, fe):
    """Nodal forces and moments of the resultants (the virtual power of the strains above)
    and of the hourglass resultants, into global axes; fe gets minus the internal force."""
    fl = np.empty(3)
    ml = np.empty(3)
    for s in range(4):
        b1, b2 = B[0, s], B[1, s]
        fl[0] = A * (b1 * res[0] + b2 * res[2]) + g[s] * hg[e, 0]
        fl[1] = A * (b2 * res[1] + b1 * res[2]) + g[s] * hg[e, 1]
        fl[2] = A * (b1 * qs[e, 0] + b2 * qs[e, 1]) + g[s] * hg[e, 2]
        ml[0] = A * (-b2 * res[4] - b1 * res[5] - 0.25 * qs[e, 1]) + g[s] * hg[e, 3]
        ml[1] = A * (b1 * res[3] + b2 * res[5] + 0.25 * qs[e, 0]) + g[s] * hg[e, 4]
        ml[2] = 0.0
        for k in range(3):
            fe[e, s, k] = -(Rm[0, k] * fl[0] + Rm[1, k] * fl[1] + Rm[2, k] * fl[2])
            fe[e, s, 3 + k] = -(Rm[0, k] * ml[0] + Rm[1, k] * ml[1])


@njit(cache=True)
def _dot(b, a, c):
    return b[0] * a[0, c] + b[1] * a[1, c] + b[2] * a[2, c] + b[3] * a[3, c]


@njit(cache=True)
def _rates(Rm, B, conn, e, v, w, vl, wl, dm, kap, gam):
    """Local velocities and the mid-surface strain, curvature and shear rates."""
    for s in range(4):
        _local(Rm, v[conn[e, s]], vl[s])
        _local(Rm, w[conn[e, s]], wl[s])
    b1, b2 = B[0], B[1]
    dm[0] = _dot(b1, vl, 0)
    dm[1] = _dot(b2, vl, 1)
    dm[2] = _dot(b2, vl, 0) + _dot(b1, vl, 1)
    kap[0] = _dot(b1, wl, 1)
    kap[1] = -_dot(b2, wl, 0)
    kap[2] = _dot(b2, wl, 1) - _dot(b1, wl, 0)
    gam[0] = _dot(b1, vl, 2) + 0.25 * (wl[0, 1] + wl[1, 1] + wl[2, 1] + wl[3, 1])
    gam[1] = _dot(b2, vl, 2) - 0.25 * (wl[0, 0] + wl[1, 0] + wl[2, 0] + wl[3, 0])


@njit(cache=True)
def _element(e, conn, x, v, w, xs, dt, mp, ta, tb, tab_x, tab_y, zeta, wgt, shrf, ihq, qm,
             istupd, sig, back, epsp, pfail, qs, hg, tn, eroded, R, eint, ehg, ewp, fe):
    for s in range(4):
        for k in range(6):
            fe[e, s, k] = 0.0
    if eroded[e]:
        return
    P = np.empty((4, 3))
    Rm = np.empty((3, 3))
    xl = np.empty((4, 2))
    B = np.empty((2, 4))
    g = np.empty(4)
    vl = np.empty((4, 3))
    wl = np.empty((4, 3))
    dm, kap, gam, qd = np.empty(3), np.empty(3), np.empty(2), np.empty(5)
    res = np.empty(10)
    for s in range(4):
        P[s] = xs[conn[e, s]]
    A = _frame(P, Rm, xl, B)
    _rates(Rm, B, conn, e, v, w, vl, wl, dm, kap, gam)
    t = 0.25 * (tn[e, 0] + tn[e, 1] + tn[e, 2] + tn[e, 3])
    _points(e, dt, t, A, dm, kap, mp, ta, tb, tab_x, tab_y, zeta, wgt, sig, back, epsp,
            pfail, res)
    if res[9] == 0.0:
        # every point through the thickness has failed: the element erodes
        eroded[e] = 1
        for s in range(4):
            for k in range(6):
                fe[e, s, k] = 0.0
        return
    G = 0.5 * mp[e, ME] / (1.0 + mp[e, MNU])
    de = res[6]
    for k in range(2):
        old = qs[e, k]
        qs[e, k] += shrf * G * t * gam[k] * dt
        de += A * 0.5 * (old + qs[e, k]) * gam[k] * dt
    _gamma(xl, B, g)
    _hourglass_rates(vl, wl, g, qd)
    ehg[e] += _hourglass(e, dt, t, A, B, qd, mp, shrf, ihq, qm, hg)
    eint[e] += de
    ewp[e] += res[7]
    if istupd:
        for s in range(4):
            tn[e, s] *= 1.0 + res[8]
    # forces on the geometry at the end of the step
    for s in range(4):
        P[s] = x[conn[e, s]]
    A = _frame(P, Rm, xl, B)
    _gamma(xl, B, g)
    for a in range(3):
        for b in range(3):
            R[e, a, b] = Rm[a, b]
    _corner_forces(e, A, B, g, Rm, res, qs, hg, fe)


@njit(cache=True, parallel=True)
def shell_forces(conn, x, v, w, xs, dt, mp, ta, tb, tab_x, tab_y, zeta, wgt, shrf, ihq, qm,
                 istupd, sig, back, epsp, pfail, qs, hg, tn, eroded, R, eint, ehg, ewp, fe):
    """One stress update and the corner forces of every element (see the module's note);
    xs: the geometry the strain rates are taken on (x - dt v / 2)."""
    for e in prange(conn.shape[0]):
        _element(e, conn, x, v, w, xs, dt, mp, ta, tb, tab_x, tab_y, zeta, wgt, shrf, ihq,
                 qm, istupd, sig, back, epsp, pfail, qs, hg, tn, eroded, R, eint, ehg, ewp,
                 fe)


@njit(cache=True, parallel=True)
def element_dt(conn, x, mp, eroded, out):
    """LS-DYNA's shell step (theory manual, "Time step control", shells; *CONTROL_TIMESTEP
    ISDO 0): dt = L_s / c, c = sqrt(E / (rho (1 - nu^2))), L_s = (1 + beta) A / the longest
    side, beta 0 for a quadrilateral and 1 for a triangle (N3 = N4)."""
    for e in prange(conn.shape[0]):
        if eroded[e]:
            out[e] = np.inf
            continue
        a, b, c, d = conn[e, 0], conn[e, 1], conn[e, 2], conn[e, 3]
        n0, n1, n2 = _cross(x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2],
                            x[d, 0] - x[b, 0], x[d, 1] - x[b, 1], x[d, 2] - x[b, 2])
        A = 0.5 * np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        tri = c == d
        L = 0.0
        for s in range(4):
            p, q = conn[e, s], conn[e, (s + 1) % 4]
            L = max(L, np.sqrt((x[q, 0] - x[p, 0]) ** 2 + (x[q, 1] - x[p, 1]) ** 2
                               + (x[q, 2] - x[p, 2]) ** 2))
        ls = 2.0 * A / L if tri else A / L
        E, nu, rho = mp[e, ME], mp[e, MNU], mp[e, MRHO]
        out[e] = ls / np.sqrt(E / (rho * (1.0 - nu * nu)))


class ShellMaterial:
    """One material's columns: E, PR, RHO, the isotropic hardening table of effective
    plastic strain -> yield stress (None: elastic), the kinematic modulus, Cowper-Symonds
    SRC, SRP (SRC 0: rate-free) and the failure plastic strain (0: none)."""

    def __init__(self, E, nu, rho, table=None, kin=0.0, src=0.0, srp=1.0, fail=0.0):
        self.E, self.nu, self.rho = float(E), float(nu), float(rho)
        self.table = None if table is None else (np.asarray(table[0], float),
                                                 np.asarray(table[1], float))
        self.kin, self.src, self.srp, self.fail = float(kin), float(src), float(srp), float(fail)


def _hardening(E, etan):
    """E_p = E E_t / (E - E_t), the plastic modulus of a bilinear curve (*MAT_003, *MAT_024)."""
    return E * etan / (E - etan) if etan > 0.0 else 0.0


def elastic(E, pr, rho):
    """*MAT_ELASTIC (001)."""
    return ShellMaterial(E, pr, rho)


def plastic_kinematic(E, pr, rho, sigy, etan, beta=0.0, src=0.0, srp=0.0, fs=0.0):
    """*MAT_PLASTIC_KINEMATIC (003): sigma_y = (1 + (eps_dot/SRC)^(1/SRP)) (SIGY + BETA E_p
    eps_p), a back stress of modulus (1 - BETA) E_p; FS the failure plastic strain."""
    ep = _hardening(E, etan)
    return ShellMaterial(E, pr, rho, ([0.0, 1.0], [sigy, sigy + beta * ep]),
                         (1.0 - beta) * ep, src, srp if srp > 0 else 1.0, fs)


def piecewise_linear(E, pr, rho, sigy, etan=0.0, curve=None, c=0.0, p=0.0, fail=0.0):
    """*MAT_PIECEWISE_LINEAR_PLASTICITY (024): SIGY + E_p eps_p, or LCSS's curve of
    effective plastic strain -> yield stress (SIGY and ETAN then ignored), scaled by
    Cowper-Symonds C, P; FAIL the failure plastic strain."""
    table = ([0.0, 1.0], [sigy, sigy + _hardening(E, etan)]) if curve is None else curve
    return ShellMaterial(E, pr, rho, table, 0.0, c, p if p > 0 else 1.0, fail)


def _gauss(nip):
    """Gauss-Legendre points through the thickness (zeta in [-1, 1], weights sum to 2),
    NIP 1-10, 0 meaning LS-DYNA's default 2."""
    nip = 2 if nip == 0 else int(nip)
    if not 1 <= nip <= 10:
        raise ValueError(f"NIP {nip}: Gauss integration takes 1 to 10 points")
    return np.polynomial.legendre.leggauss(nip)


class ShellSet:
    """Belytschko-Tsay shells over node arrays: x, v, w (angular velocity), f, mom are
    (nodes, 3) in global axes. Stresses are stored per element and point in the element's
    co-rotational frame, (xx, yy, xy)."""

    @classmethod
    def build(cls, conn, thick, materials, mat_of=None, nip=2, shrf=1.0, ihq=1, qm=0.1,
              istupd=0, rho=None):
        """conn (ne, 4) node rows (a triangle repeats N3 as N4); thick (ne, 4) corner
        thicknesses T1-T4 or (ne,); materials: ShellMaterial list, mat_of (ne,) its
        index per element (default 0); *SECTION_SHELL NIP, SHRF (0 -> 1.0); *HOURGLASS
        IHQ (0 -> 1), QM (0 -> 0.1); *CONTROL_SHELL ISTUPD; rho (ne,): a density per
        element in place of the materials'."""
        self = cls()
        self.conn = np.ascontiguousarray(conn, dtype=np.int64)
        ne = self.conn.shape[0]
        t = np.asarray(thick, dtype=float)
        self.tn = np.ascontiguousarray(np.repeat(t[:, None], 4, 1) if t.ndim == 1 else t)
        mat_of = np.zeros(ne, np.int64) if mat_of is None else np.asarray(mat_of, np.int64)
        self.zeta, self.wgt = _gauss(nip)
        self.shrf = 1.0 if shrf == 0 else float(shrf)
        self.ihq = 1 if ihq == 0 else int(ihq)
        self.qm = 0.1 if qm == 0 else float(qm)
        self.istupd = int(istupd)
        self._tables(materials, mat_of)
        if rho is not None:
            self.mp[:, MRHO] = np.broadcast_to(np.asarray(rho, float), (ne,))
        n = self.zeta.size
        self.sig = np.zeros((ne, n, 3))
        self.back = np.zeros((ne, n, 3))
        self.epsp = np.zeros((ne, n))
        self.pfail = np.zeros((ne, n), np.uint8)
        self.qs = np.zeros((ne, 2))
        self.hg = np.zeros((ne, 5))
        self.eroded = np.zeros(ne, np.uint8)
        self.R = np.repeat(np.eye(3)[None], ne, 0)
        self.eint, self.ehg, self.ewp = np.zeros(ne), np.zeros(ne), np.zeros(ne)
        self.fe = np.zeros((ne, 4, 6))
        self._corners = None
        return self

    def _tables(self, materials, mat_of):
        rows, ta, tb, tx, ty = [], [], [], [], []
        k = 0
        for m in materials:
            rows.append([m.E, m.nu, m.rho, m.kin, m.src, m.srp, m.fail])
            if m.table is None:
                ta.append(-1)
                tb.append(-1)
                continue
            ta.append(k)
            k += m.table[0].size
            tb.append(k)
            tx.append(m.table[0])
            ty.append(m.table[1])
        self.mp = np.ascontiguousarray(np.asarray(rows, float)[mat_of])
        self.ta = np.asarray(ta, np.int64)[mat_of]
        self.tb = np.asarray(tb, np.int64)[mat_of]
        self.tab_x = np.concatenate(tx) if tx else np.zeros(2)
        self.tab_y = np.concatenate(ty) if ty else np.zeros(2)

    @property
    def thickness(self):
        return self.tn.mean(axis=1)

    def areas(self, x):
        c = self.conn
        n = np.cross(x[c[:, 2]] - x[c[:, 0]], x[c[:, 3]] - x[c[:, 1]])
        return 0.5 * np.linalg.norm(n, axis=1)

    def corner_masses(self, x):
        """Each element's mass at each of its corners, rho t A / 4."""
        return self.mp[:, MRHO] * self.thickness * self.areas(x) / 4.0

    def masses(self, x, nn):
        """(mass, rotary inertia) per node: rho t A / 4 per corner, and that times
        max(A / 4, t^2 / 12). The rotary inertia is scaled, as Key & Beisinger (1971) and
        Belytschko, Lin & Tsay (1984) scale it, so that the rotations never set the step:
        a uniform rotation against the one-point transverse shear has
        omega^2 = SHRF G / (alpha rho), which alpha = A / 4 keeps under 1/sqrt 2 of the
        membrane's highest 2 c / sqrt A (A / 8, Kennedy, Belytschko & Lin 1986, runs
        unstable at 0.9 of the step); t^2 / 12, the section's own, where it is larger."""
        A = self.areas(x)
        t = self.thickness
        m = self.corner_masses(x)
        share = np.repeat(m[:, None], 4, 1)
        alpha = np.maximum(A / 4.0, t * t / 12.0)
        return (core.lumped_mass(self.conn, share, nn),
                core.lumped_mass(self.conn, share * alpha[:, None], nn))

    def forces(self, x, v, w, dt, f, mom, xs=None):
        """Advance the stresses by dt with the velocities v, w (the central difference's
        v(n-1/2)) and add the elements' forces and moments at x (x(n)) to f and mom (the
        force on the nodes: minus the internal force). xs: the geometry the strain rates
        are taken on, x - dt v / 2 unless given."""
        nn = x.shape[0]
        if self._corners is None or self._corners[0].size != nn + 1:
            self._corners = core.corners(self.conn, nn)
        if xs is None:
            xs = x - 0.5 * dt * v
        shell_forces(self.conn, x, v, w, xs, dt, self.mp, self.ta, self.tb, self.tab_x,
                     self.tab_y, self.zeta, self.wgt, self.shrf, self.ihq, self.qm,
                     self.istupd, self.sig, self.back, self.epsp, self.pfail, self.qs,
                     self.hg, self.tn, self.eroded, self.R, self.eint, self.ehg, self.ewp,
                     self.fe)
        out = np.empty((nn, 6))
        core.gather(self.fe, *self._corners, out)
        f += out[:, :3]
        mom += out[:, 3:]

    def critical_dt(self, x):
        """(the smallest element step, the element that sets it)."""
        out = np.empty(self.conn.shape[0])
        element_dt(self.conn, x, self.mp, self.eroded, out)
        e = int(np.argmin(out))
        return float(out[e]), e

    def global_stress(self, s):
        """Voigt (xx, yy, zz, xy, yz, zx) in global axes of frame stresses s (ne, 3), the
        transverse shear Q / t added."""
        t = self.thickness
        loc = np.zeros((s.shape[0], 3, 3))
        loc[:, 0, 0], loc[:, 1, 1] = s[:, 0], s[:, 1]
        loc[:, 0, 1] = loc[:, 1, 0] = s[:, 2]
        loc[:, 0, 2] = loc[:, 2, 0] = self.qs[:, 0] / t
        loc[:, 1, 2] = loc[:, 2, 1] = self.qs[:, 1] / t
        g = np.einsum("eai,eab,ebj->eij", self.R, loc, self.R)
        return np.stack([g[:, 0, 0], g[:, 1, 1], g[:, 2, 2], g[:, 0, 1], g[:, 1, 2],
                         g[:, 2, 0]], axis=1)

    def output(self):
        """Per element: 'mid' (the thickness mean N / t), 'top' and 'bottom' (the outermost
        points) stresses in global axes, Voigt; 'von_mises' and 'eps_p' (the largest over
        the points), 'thickness', 'eroded'."""
        s = self.sig
        q = np.sqrt(s[..., 0] ** 2 + s[..., 1] ** 2 - s[..., 0] * s[..., 1]
                    + 3.0 * s[..., 2] ** 2)
        mid = 0.5 * np.einsum("i,eic->ec", self.wgt, s)
        return {"mid": self.global_stress(mid), "top": self.global_stress(s[:, -1]),
                "bottom": self.global_stress(s[:, 0]), "von_mises": q.max(axis=1),
                "eps_p": self.epsp.max(axis=1), "thickness": self.thickness,
                "eroded": self.eroded.astype(bool)}

    def internal_energy(self):
        return float(self.eint.sum())

    def hourglass_energy(self):
        return float(self.ehg.sum())

    def plastic_work(self):
        return float(self.ewp.sum())
