"""Rigid parts and the SPH particles' contact with their surfaces.

Chosen once at set-up: a scene without rigid parts never calls into this module, so its step
is what it was. The equations (docs/theory.md, *Structures*):

* a rigid part is its elements' nodes moving as one body: x = c + R (X0 - c0), mass and
  inertia lumped from the elements (shell area x thickness x RO, solid volume x RO, split
  equally over each element's nodes). It is fixed where *MAT_RIGID CMO 1 holds a degree of
  freedom, follows *BOUNDARY_PRESCRIBED_MOTION_RIGID where that prescribes one, and moves
  freely otherwise under the contact forces and the body load (Euler's equations, the
  angular momentum stepped in the world frame);
* its surface is its shells' triangles (quads split in two), its solids' exterior faces, or
  in 2D the boundary edges of its elements in the xy plane; both sides of a surface are
  contact sides;
* contact (LS-DYNA's nodes-to-surface penalty): a slave particle within
  r = s + t of a segment (s = half its spacing (m/rho)^(1/d), or SST / 2; t = half the
  master's shell thickness for an AUTOMATIC contact, or MST / 2) is pushed out along
  (x - q)/|x - q|, q the segment's closest point, by F = k (r - |x - q|) - c v_n with
  c = VDC/100 x 2 sqrt(k m). k is the segment's stiffness k0 (SOFT 0: SLSFAC x SFS x SFM
  x K A / diagonal or K A^2 / V, K the rigid material's bulk modulus), for SOFT 1 the
  larger of k0 and SOFSCL x SFS x SFM x m / dt^2, and never more than KMAX x m / dt^2,
  the most an explicit step integrates stably with the particle's other forces; Coulomb friction
  mu = FD + (FS - FD) exp(-DC |v_t|) caps the tangential force at mu F. Each particle
  takes at most one segment per distinct normal (a flat wall of many triangles pushes once;
  a corner's floor and wall both push);
* no leak: after every drift a particle that crossed a segment between its old and new
  position, or came within 0.2 s of it, is put back on its side at 0.2 s and loses its
  normal speed relative to the surface; that impulse goes to the body, so momentum is kept.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

GUARD = 0.2         # the closest a particle may come to a surface, a fraction of s
# the stiffest penalty, in m / dt^2: a lone spring is stable up to 4 (omega dt < 2), but
# at LS-DYNA's SPH step the particle's own pair forces already take omega dt near 1.4, so
# the contact's share is LS-DYNA's soft-constraint scale SOFSCL = 0.1 (omega dt 0.3). Under
# any pressure the penetration is still a small fraction of s (the bird's steady force
# moved by 10 % between 0.1 and 1)
KMAX = 0.1
MAX_NORMALS = 4     # distinct contact normals one particle takes per step


# ---------------------------------------------------------------------------- geometry


@njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def _cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True, inline="always")
def _closest_on_segment(px, py, pz, ax, ay, az, bx, by, bz):
    ex, ey, ez = bx - ax, by - ay, bz - az
    ee = ex * ex + ey * ey + ez * ez
    t = 0.0
    if ee > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey + (pz - az) * ez) / ee
        t = min(1.0, max(0.0, t))
    return ax + t * ex, ay + t * ey, az + t * ez


@njit(cache=True)
def _closest_on_triangle(p, a, b, c):
    """The closest point of triangle abc to p (Ericson, Real-Time Collision Detection,
    5.1.5)."""
    ab = b - a
    ac = c - a
    ap = p - a
    d1 = _dot(ab, ap)
    d2 = _dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return a.copy()
    bp = p - b
    d3 = _dot(ab, bp)
    d4 = _dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return b.copy()
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a + v * ab
    cp = p - c
    d5 = _dot(ab, cp)
    d6 = _dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return c.copy()
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a + w * ac
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return b + w * (c - b)
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return a + ab * v + ac * w


@njit(cache=True)
def _closest(p, seg, k, pts):
    """Closest point of segment k (2 points: a line, 3: a triangle) to p."""
    a = pts[seg[k, 0]]
    b = pts[seg[k, 1]]
    if seg.shape[1] == 2:
        qx, qy, qz = _closest_on_segment(p[0], p[1], p[2], a[0], a[1], a[2], b[0], b[1], b[2])
        out = np.empty(3)
        out[0] = qx
        out[1] = qy
        out[2] = qz
        return out
    return _closest_on_triangle(p, a, b, pts[seg[k, 2]])


@njit(cache=True)
def _normal(seg, k, pts):
    """The unit normal of segment k (a line in the xy plane, or a triangle)."""
    a = pts[seg[k, 0]]
    b = pts[seg[k, 1]]
    nrm = np.zeros(3)
    if seg.shape[1] == 2:
        nrm[0] = -(b[1] - a[1])
        nrm[1] = b[0] - a[0]
    else:
        c = pts[seg[k, 2]]
        nrm[:] = _cross(b - a, c - a)
    ln = np.sqrt(_dot(nrm, nrm))
    if ln > 0.0:
        nrm /= ln
    return nrm


@njit(cache=True, inline="always")
def _point3(x, i, dim):
    """Row i of x as a 3-vector (z = 0 in 2D)."""
    p = np.zeros(3)
    for a in range(dim):
        p[a] = x[i, a]
    return p


@njit(cache=True, inline="always")
def _relative_velocity(v, i, dim, at, b, bc, bv, bw):
    """Particle i's velocity relative to body b's surface at the point ``at``."""
    vrel = -(bv[b] + _cross(bw[b], at - bc[b]))
    for a in range(dim):
        vrel[a] += v[i, a]
    return vrel


@njit(cache=True)
def bin_segments(seg, pts, reach, cell):
    """A uniform grid of cell size ``cell`` over the segments' boxes grown by ``reach``:
    (origin, dims, start, items), items[start[c]:start[c + 1]] the segments near cell c."""
    nseg = seg.shape[0]
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for k in range(nseg):
        for m in range(seg.shape[1]):
            for a in range(3):
                lo[a] = min(lo[a], pts[seg[k, m], a])
                hi[a] = max(hi[a], pts[seg[k, m], a])
    lo -= reach
    hi += reach
    dims = np.empty(3, dtype=np.int64)
    for a in range(3):
        dims[a] = max(1, min(512, int((hi[a] - lo[a]) / cell) + 1))
    count = np.zeros(dims[0] * dims[1] * dims[2] + 1, dtype=np.int64)
    box = np.empty((nseg, 6), dtype=np.int64)
    for k in range(nseg):
        for a in range(3):
            smin = np.inf
            smax = -np.inf
            for m in range(seg.shape[1]):
                smin = min(smin, pts[seg[k, m], a])
                smax = max(smax, pts[seg[k, m], a])
            box[k, a] = min(dims[a] - 1, max(0, int((smin - reach - lo[a]) / cell)))
            box[k, 3 + a] = min(dims[a] - 1, max(0, int((smax + reach - lo[a]) / cell)))
        for i in range(box[k, 0], box[k, 3] + 1):
            for j in range(box[k, 1], box[k, 4] + 1):
                for m in range(box[k, 2], box[k, 5] + 1):
                    count[(i * dims[1] + j) * dims[2] + m + 1] += 1
    for c in range(1, count.shape[0]):
        count[c] += count[c - 1]
    items = np.empty(count[-1], dtype=np.int64)
    fill = count[:-1].copy()
    for k in range(nseg):
        for i in range(box[k, 0], box[k, 3] + 1):
            for j in range(box[k, 1], box[k, 4] + 1):
                for m in range(box[k, 2], box[k, 5] + 1):
                    c = (i * dims[1] + j) * dims[2] + m
                    items[fill[c]] = k
                    fill[c] += 1
    return lo, dims, count, items


@njit(cache=True, inline="always")
def _cell_of(p, lo, dims, cell):
    c = 0
    for a in range(3):
        ia = int((p[a] - lo[a]) / cell)
        if ia < 0 or ia >= dims[a]:
            return -1
        c = c * dims[a] + ia if a > 0 else ia
    return c


# ---------------------------------------------------------------------------- contact

@njit(cache=True, inline="always")
def nearest_segments(p, r_slave, seg, pts, seg_off, cand, nrms, qs, depth, which):
    """The nearest segments of ``cand`` within reach r_slave + seg_off[k] of point p, one
    per distinct normal (at most MAX_NORMALS): their outward normals, closest points,
    depths and rows into nrms, qs, depth, which; returns how many."""
    taken = 0
    dist = np.empty(cand.shape[0])
    for m in range(cand.shape[0]):
        q = _closest(p, seg, cand[m], pts)
        d = p - q
        dist[m] = np.sqrt(_dot(d, d))
    order = np.argsort(dist)
    for mm in range(cand.shape[0]):
        m = order[mm]
        k = cand[m]
        r = r_slave + seg_off[k]
        if dist[m] >= r or taken == MAX_NORMALS:
            break
        q = _closest(p, seg, k, pts)
        if dist[m] > 1e-12 * r:
            nrm = (p - q) / dist[m]
        else:
            nrm = _normal(seg, k, pts)
        dup = False
        for t in range(taken):
            if _dot(nrm, nrms[t]) > 0.99:
                dup = True
                break
        if dup:
            continue
        nrms[taken] = nrm
        qs[taken] = q
        depth[taken] = r - dist[m]
        which[taken] = k
        taken += 1
    return taken


@njit(cache=True, inline="always")
def penalty_force(k_seg, soft1, kappa, m, dt, vdc, depth, vrel, nrm, fs, fd, dc, f):
    """The penalty force on a slave of mass m (for two free bodies their reduced mass) at
    ``depth`` inside a segment of SOFT 0 stiffness k_seg, moving at vrel relative to it:
    k = k_seg (SOFT 1: at least kappa m / dt^2; never more than KMAX m / dt^2),
    F = k depth - c v_n along nrm, c = VDC/100 x 2 sqrt(k m), Coulomb friction
    mu = FD + (FS - FD) exp(-DC |v_t|) capped at mu F. Into f; False when it pulls
    (no force)."""
    k_dt = m / (dt * dt)
    k_pen = k_seg
    if soft1 or k_pen <= 0.0:
        k_pen = max(k_pen, kappa * k_dt)
    k_pen = min(k_pen, KMAX * k_dt)
    c_pen = 0.02 * vdc * math.sqrt(k_pen * m)
    vn = _dot(vrel, nrm)
    fn = k_pen * depth - c_pen * vn
    if fn <= 0.0:
        return False
    for a in range(3):
        f[a] = fn * nrm[a]
    if fs > 0.0 or fd > 0.0:
        vt = vrel - vn * nrm
        speed = np.sqrt(_dot(vt, vt))
        if speed > 0.0:
            mu = fd + (fs - fd) * math.exp(-dc * speed)
            ft = min(mu * fn, m * speed / dt)
            for a in range(3):
                f[a] -= ft * vt[a] / speed
    return True


@njit(cache=True, parallel=True)
def contact_pass(n, dim, x, v, mass, slave, s_off, seg, pts, seg_off, seg_body, bc, bv, bw,
                 lo, dims, start, items, cell, seg_k, soft1, kappa, dt, vdc, fs, fd, dc, acc,
                 fb, tb):
    """Penalty forces of the segments on the slave particles: acc[i] += F / m, and the
    reaction -F (and its torque about the body's centre) into fb[i, body], tb[i, body]."""
    for i in prange(n):
        for b in range(fb.shape[1]):
            for a in range(3):
                fb[i, b, a] = 0.0
                tb[i, b, a] = 0.0
        if not slave[i]:
            continue
        p = _point3(x, i, dim)
        c = _cell_of(p, lo, dims, cell)
        if c < 0:
            continue
        nrms = np.zeros((MAX_NORMALS, 3))
        qs = np.zeros((MAX_NORMALS, 3))
        depth = np.zeros(MAX_NORMALS)
        which = np.zeros(MAX_NORMALS, dtype=np.int64)
        taken = nearest_segments(p, s_off[i], seg, pts, seg_off,
                                 items[start[c]:start[c + 1]], nrms, qs, depth, which)
        f = np.zeros(3)
        for t in range(taken):
            b = seg_body[which[t]]
            q = qs[t]
            vrel = _relative_velocity(v, i, dim, q, b, bc, bv, bw)
            if not penalty_force(seg_k[which[t]], soft1, kappa, mass[i], dt, vdc, depth[t],
                                 vrel, nrms[t], fs, fd, dc, f):
                continue
            for a in range(dim):
                acc[i, a] += f[a] / mass[i]
            tq = _cross(q - bc[b], f)
            for a in range(3):
                fb[i, b, a] -= f[a]
                tb[i, b, a] -= tq[a]


@njit(cache=True, inline="always")
def crossing(p, p0, seg, k, pts, gap):
    """Whether the path p0 -> p crosses segment k or ends within ``gap`` of it, on its
    plane through node 0 with normal nrm: (hit, how far the path moved normal to it, the
    side the path came from, nrm)."""
    nrm = _normal(seg, k, pts)
    a0 = pts[seg[k, 0]]
    s1 = _dot(p - a0, nrm)
    s0 = _dot(p0 - a0, nrm)
    side = 1.0 if s0 >= 0.0 else -1.0
    if side * s1 >= gap:
        return False, 0.0, side, nrm
    # where the path meets the plane (or the particle's foot on it)
    if s0 != s1 and s0 * s1 < 0.0:
        t = s0 / (s0 - s1)
        foot = p0 + t * (p - p0)
    else:
        foot = p - s1 * nrm
    q = _closest(foot, seg, k, pts)
    off = foot - q
    if _dot(off, off) > (0.01 * gap) ** 2 + 1e-30:
        return False, 0.0, side, nrm   # the path passes beside the segment
    return True, abs(s0 - s1), side, nrm


@njit(cache=True, parallel=True)
def guard_pass(n, dim, x, x_old, v, v_half, mass, slave, s_off, seg, pts, seg_body, bc, bv,
               bw, lo, dims, start, items, cell, db):
    """No particle crosses a segment, nor ends closer than GUARD x s to it: it is put back
    on the side it came from and loses its normal speed relative to the surface; db[i, body]
    gets the body's share of the momentum change."""
    for i in prange(n):
        for b in range(db.shape[1]):
            for a in range(3):
                db[i, b, a] = 0.0
        if not slave[i]:
            continue
        p = _point3(x, i, dim)
        p0 = _point3(x_old, i, dim)
        for cc in range(2):   # twice: a corner can need a second correction
            c = _cell_of(p, lo, dims, cell)
            if c < 0:
                break
            gap = GUARD * s_off[i]
            hit = -1
            best = np.inf
            hit_side = 0.0
            hit_nrm = np.zeros(3)
            for m in range(start[c], start[c + 1]):
                k = items[m]
                ok, d, side, nrm = crossing(p, p0, seg, k, pts, gap)
                if ok and d < best:
                    best = d
                    hit = k
                    hit_side = side
                    hit_nrm = nrm
            if hit < 0:
                break
            a0 = pts[seg[hit, 0]]
            s1 = _dot(p - a0, hit_nrm)
            p += (hit_side * gap - s1) * hit_nrm
            b = seg_body[hit]
            vrel = _relative_velocity(v, i, dim, p, b, bc, bv, bw)
            vn = _dot(vrel, hit_nrm)
            if vn * hit_side < 0.0:
                dv = -vn * hit_nrm
                for a in range(dim):
                    v[i, a] += dv[a]
                    v_half[i, a] += dv[a]
                for a in range(3):
                    db[i, b, a] -= mass[i] * dv[a]
        for a in range(dim):
            x[i, a] = p[a]


@njit(cache=True, parallel=True)
def plane_members(n, dim, x, slave, seg, pts, seg_plane, seg_sign, reach, lo, dims, start,
                  items, cell, shift, member):
    """Bit shift + plane of member[i] for each plane whose segments lie within reach of
    slave particle i: its mirror ghosts (boundaries.make_ghosts) stand in for the wall.
    seg_plane[k] holds the plane of each face of segment k: [0] on the side its normal
    (times seg_sign[k]) points to, [1] on the other (a shell's faces sit at +-t/2)."""
    for i in prange(n):
        if not slave[i]:
            continue
        p = _point3(x, i, dim)
        c = _cell_of(p, lo, dims, cell)
        if c < 0:
            continue
        bits = 0
        for m in range(start[c], start[c + 1]):
            k = items[m]
            if seg_plane[k, 0] < 0:
                continue
            q = _closest(p, seg, k, pts)
            d = p - q
            if _dot(d, d) < reach * reach:
                side = seg_sign[k] * _dot(p - pts[seg[k, 0]], _normal(seg, k, pts))
                bits |= np.int64(1) << (shift + seg_plane[k, 0 if side >= 0.0 else 1])
        member[i] |= bits


# ---------------------------------------------------------------------------- bodies

@dataclass
class Motion:
    """A prescribed degree of freedom: dof 0-2 translation, 3-5 rotation; vad 0 velocity,
    1 acceleration, 2 displacement; value(t) = SF x curve(t)."""
    dof: int
    vad: int
    curve: object
    sf: float
    birth: float
    death: float

    def active(self, t):
        return self.birth <= t < self.death

    def value(self, t):
        return self.sf * float(self.curve(t))


def combined_mass(masses, centres, inertias):
    """(mass, centre, inertia about that centre) of pieces of masses m_k, centres c_k and
    inertias I_k about their own centres: the masses add, the centre is the mass-weighted
    one, each I_k moves there by the parallel-axis theorem, I_k + m_k (|d|^2 1 - d d^T),
    d = c_k - c. A massless whole keeps the first piece's centre."""
    masses = np.asarray(masses, dtype=float)
    centres = np.asarray(centres, dtype=float)
    m = float(masses.sum())
    c = (masses[:, None] * centres).sum(axis=0) / m if m > 0 else centres[0].copy()
    inertia = np.zeros((3, 3))
    for mk, ck, ik in zip(masses, centres, inertias):
        d = ck - c
        inertia += ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, inertia


@dataclass
class Body:
    pid: int
    title: str
    nodes: np.ndarray            # rows of Structures.X0
    mass: float
    c0: np.ndarray               # centre of mass at t = 0
    inertia: np.ndarray          # 3 x 3 about c0, at t = 0
    held: np.ndarray             # bool[6]: CMO 1 constraints (x, y, z, rx, ry, rz)
    motions: list = field(default_factory=list)
    c: np.ndarray = None
    v: np.ndarray = None
    w: np.ndarray = None
    R: np.ndarray = None
    force: np.ndarray = None     # the contact force on the body, last rates
    torque: np.ndarray = None
    impulse: np.ndarray = None   # guard impulses since the last body step
    angular_impulse: np.ndarray = None
    loaded: bool = True          # the body load acts on it (*LOAD_BODY_PARTS)

    def __post_init__(self):
        self.c = self.c0.copy()
        self.v = np.zeros(3)
        self.w = np.zeros(3)
        self.R = np.eye(3)
        self.force = np.zeros(3)
        self.torque = np.zeros(3)
        self.impulse = np.zeros(3)
        self.angular_impulse = np.zeros(3)

    def kinetic_energy(self):
        """m v^2 / 2 + w . I w / 2, the inertia turned with the body."""
        Iw = self.R @ self.inertia @ self.R.T
        return 0.5 * self.mass * float(self.v @ self.v) + 0.5 * float(self.w @ Iw @ self.w)

    @property
    def fixed(self):
        return bool(self.held.all())

    @property
    def kinematic(self):
        """Every DOF held or prescribed: the body's path does not depend on the forces."""
        return all(self.held[a] or any(m.dof == a for m in self.motions) for a in range(6))


@dataclass
class Contact:
    cid: int
    name: str
    slave: np.ndarray            # bool[n] over the particles (rows follow the particles)
    segs: np.ndarray             # rows of Structures.seg
    s_off: np.ndarray            # float[n]: the slave offset of each particle
    seg_off: np.ndarray          # float[len(segs)]: the master offset of each of its segments
    seg_rows: np.ndarray         # its segments' node rows (Structures.seg[segs])
    seg_body: np.ndarray         # their bodies
    seg_k: np.ndarray            # SOFT 0's stiffness of each of its segments (N/m)
    soft1: bool                  # SOFT 1: at least the soft-constraint stiffness
    kappa: float                 # SOFT 1's SOFSCL x SFS x SFM
    vdc: float
    fs: float
    fd: float
    dc: float
    birth: float
    death: float
    force: np.ndarray = None     # on the particles, last rates
    impulse: np.ndarray = None   # its time integral so far

    def __post_init__(self):
        self.force = np.zeros(3)
        self.impulse = np.zeros(3)


def _rotation(theta):
    """exp([theta]x): the rotation by |theta| about theta (Rodrigues)."""
    a = float(np.linalg.norm(theta))
    if a < 1e-300:
        return np.eye(3)
    k = theta / a
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * (K @ K)


class Structures:
    """Every rigid part of a scene, its surface segments, and the contacts."""

    def __init__(self, dim, X0, node_ids, seg, seg_body, bodies, contacts, cells, cell_part):
        self.dim = dim
        self.X0 = X0
        self.x = X0.copy()
        self.vel = np.zeros_like(X0)
        self.node_ids = node_ids
        self.seg = seg
        self.seg_body = seg_body
        self.bodies = bodies
        self.contacts = contacts
        self.cells, self.cell_part = cells, cell_part
        nb = len(bodies)
        self.bc = np.zeros((nb, 3))
        self.bv = np.zeros((nb, 3))
        self.bw = np.zeros((nb, 3))
        self._sync()
        self.reach = max([float(c.s_off.max(initial=0.0) + c.seg_off.max(initial=0.0))
                          for c in contacts] + [0.0])
        self._fb = np.zeros((0, nb, 3))
        self._tb = np.zeros((0, nb, 3))
        self._bins = None
        self.mirror_planes(62)

    # ---- mirror ghosts on fixed surfaces ----------------------------------------------
    def mirror_planes(self, max_planes):
        """The distinct planes of the fixed bodies' segments: particles near one get mirror
        ghosts across it, as across a symmetry plane (free slip)."""
        self.plane_p = np.zeros((0, self.dim))
        self.plane_n = np.zeros((0, self.dim))
        self.seg_plane = np.full((self.seg.shape[0], 2), -1, dtype=np.int64)
        self.seg_sign = np.ones(self.seg.shape[0])
        # each segment's contact face offset (half a shell's thickness for AUTOMATIC)
        face = np.zeros(self.seg.shape[0])
        for c in reversed(self.contacts):
            face[c.segs] = c.seg_off
        self.ghost_body = -1
        self.moving_ghosts = False
        self.ghost_note = ""
        fixed = [k for k, b in enumerate(self.bodies) if b.fixed and not b.motions]
        if (not fixed and max_planes == 62 and len(self.bodies) == 1
                and self.bodies[0].kinematic):
            # one body on a prescribed path and no symmetry planes: its ghosts follow it
            fixed = [0]
            self.moving_ghosts = True
        if not fixed or not self.contacts:
            return
        keys, pts, nrms = {}, [], []
        scale = float(np.abs(self.X0).max(initial=1.0)) or 1.0
        for k in np.flatnonzero(np.isin(self.seg_body, fixed)):
            raw = _normal(self.seg, k, self.X0)
            lead = np.flatnonzero(np.abs(raw) > 1e-12)
            if lead.size == 0:
                continue
            sign = -1.0 if raw[lead[0]] < 0 else 1.0
            nrm = sign * raw
            self.seg_sign[k] = sign
            mid = float(nrm @ self.X0[self.seg[k, 0]])
            for j, off in enumerate((mid + face[k], mid - face[k])):
                key = (*np.round(nrm, 9), round(off / scale, 9))
                if key not in keys:
                    keys[key] = len(pts)
                    pts.append(off * nrm)
                    nrms.append(nrm)
                self.seg_plane[k, j] = keys[key]
        if len(pts) > max_planes:
            self.seg_plane[:, :] = -1
            self.ghost_note = (f"the fixed rigid surfaces have {len(pts)} distinct planes, "
                               f"more than the {max_planes} mirror planes modelled: their "
                               "particles meet them by contact alone (no mirror particles)")
            return
        self.plane_p = np.array(pts)[:, :self.dim].copy()
        self.plane_n = np.array(nrms)[:, :self.dim].copy()
        if len(fixed) == 1:
            self.ghost_body = fixed[0]

    def current_planes(self):
        """The mirror planes where the bodies are now (a moving body's planes move with it;
        at t = 0 they are plane_p, plane_n)."""
        if not self.moving_ghosts:
            return self.plane_p, self.plane_n
        b = self.bodies[self.ghost_body]
        d = self.dim
        R = b.R[:d, :d]
        p = (self.plane_p - b.c0[:d]) @ R.T + b.c[:d]
        return p, self.plane_n @ R.T

    def ghost_maps(self, R0, t0, frame):
        """The ghosts' affine maps now, from those made at the last rebuild (R0, t0) when
        the body stood at frame = (c_r, Q_r): G(t) = M G_r M^-1 with M the body's motion
        since, x -> dQ (x - c_r) + c."""
        b = self.bodies[self.ghost_body]
        d = self.dim
        c_r, Q_r = frame
        dQ = (b.R @ Q_r.T)[:d, :d]
        c, cr = b.c[:d], c_r[:d]
        R = np.einsum("ab,gbc,dc->gad", dQ, R0, dQ)
        inner = np.einsum("gab,b->ga", R0, cr - dQ.T @ c) + t0 - cr
        return R, inner @ dQ.T + c

    def ghost_velocity(self, xs, vs, xg, R):
        """Free slip on a moving wall: the mirror of the velocity relative to the wall,
        plus the wall's velocity where the ghost is."""
        b = self.bodies[self.ghost_body]
        d = self.dim

        def wall(x):
            arm = np.zeros((x.shape[0], 3))
            arm[:, :d] = x - b.c[:d]
            return (b.v + np.cross(b.w, arm))[:, :d]
        return np.einsum("gab,gb->ga", R, vs - wall(xs)) + wall(xg)

    def members(self, x, shift, reach, member):
        """Add the mirror-plane bits of the particles within reach of a fixed surface."""
        if not self.plane_p.shape[0]:
            return
        lo, dims, start, items = bin_segments(self.seg, self.x, reach, max(reach, 1e-300))
        slave = np.zeros(x.shape[0], dtype=bool)
        for c in self.contacts:
            slave |= c.slave
        plane_members(x.shape[0], self.dim, x, slave, self.seg, self.x, self.seg_plane,
                      self.seg_sign, reach, lo, dims, start, items, max(reach, 1e-300), shift,
                      member)

    # ---- body state -------------------------------------------------------------------
    def resync(self):
        """The nodes and the body arrays again after a body's centre or mass changed at
        set-up (fe/tied.py merges nodal masses)."""
        self._sync()

    def _sync(self):
        for k, b in enumerate(self.bodies):
            self.bc[k] = b.c
            self.bv[k] = b.v
            self.bw[k] = b.w
            rows = b.nodes
            arm = (self.X0[rows] - b.c0) @ b.R.T
            self.x[rows] = b.c + arm
            self.vel[rows] = b.v + np.cross(b.w, arm)

    def advance(self, t, dt, gravity):
        """One step of every body to t + dt: the contact force and the guard impulses of
        the last step, the body load, the prescribed motions and the CMO constraints."""
        moved = False
        for b in self.bodies:
            if b.fixed and not b.motions:
                continue
            moved = True
            if b.mass > 0:
                b.v = b.v + (dt * b.force + b.impulse) / b.mass \
                    + (dt * gravity if b.loaded else 0.0)
                Iw = b.R @ b.inertia @ b.R.T
                L = Iw @ b.w + dt * b.torque + b.angular_impulse
                if self.dim == 2:
                    izz = Iw[2, 2]
                    b.w = np.array([0.0, 0.0, L[2] / izz if izz > 0 else 0.0])
                else:
                    b.w = np.linalg.solve(Iw, L) if np.linalg.det(Iw) > 0 else np.zeros(3)
            b.impulse[:] = 0.0
            b.angular_impulse[:] = 0.0
            c_new = None
            for m in b.motions:
                if not m.active(t + dt):
                    continue
                vec = b.v if m.dof < 3 else b.w
                a = m.dof % 3
                if m.vad == 0:
                    vec[a] = m.value(t + dt)
                elif m.vad == 1:
                    vec[a] += dt * m.value(t + dt)
                elif m.dof < 3:   # displacement of the centre
                    c_new = b.c.copy() if c_new is None else c_new
                    c_new[a] = b.c0[a] + m.value(t + dt)
                    vec[a] = (c_new[a] - b.c[a]) / dt
                else:
                    vec[a] = (m.value(t + dt) - m.value(t)) / dt
            for a in range(3):
                if b.held[a] and not any(m.dof == a and m.active(t + dt) for m in b.motions):
                    b.v[a] = 0.0
                if b.held[3 + a] and not any(m.dof == 3 + a and m.active(t + dt)
                                             for m in b.motions):
                    b.w[a] = 0.0
            if self.dim == 2:
                b.v[2] = 0.0
                b.w[:2] = 0.0
            b.c = b.c + dt * b.v
            b.R = _rotation(dt * b.w) @ b.R
        if moved:
            self._sync()
            self._bins = None

    # ---- contact ----------------------------------------------------------------------
    def _grid(self, h_max):
        """The segment bins, and each contact's own (rebuilt when a body moved)."""
        if self._bins is None or self._bins[0] < h_max:
            cell = max(2.0 * self.reach, h_max, 1e-300)
            lo, dims, start, items = bin_segments(self.seg, self.x, self.reach, cell)
            nseg = self.seg.shape[0]
            per = []
            for c in self.contacts:
                if c.segs.shape[0] == nseg:
                    per.append((lo, dims, start, items))
                    continue
                local = np.full(nseg, -1, dtype=np.int64)
                local[c.segs] = np.arange(c.segs.shape[0])
                per.append((lo, dims, *filter_bins(start, items, local)))
            self._bins = (cell, per)
        return self._bins

    def forces(self, t, x, v, mass, acc, dt, h_max, exact_ghosts):
        """Contact penalty forces into acc; each body's force and torque, each contact's
        force. exact_ghosts: acc holds only the pair forces and every ghost is a mirror of
        the one fixed body, so that the body's share of them is -sum m acc (the real pairs
        cancel)."""
        n, dim = x.shape[0], self.dim
        nb = len(self.bodies)
        if self._fb.shape[0] != n:
            self._fb = np.zeros((n, nb, 3))
            self._tb = np.zeros((n, nb, 3))
        for b in self.bodies:
            b.force[:] = 0.0
            b.torque[:] = 0.0
        ghost = np.zeros(3)
        if exact_ghosts and self.ghost_body >= 0:
            ghost[:dim] = -(mass @ acc)
            self.bodies[self.ghost_body].force += ghost
        cell, per = self._grid(h_max)
        for c, bins in zip(self.contacts, per):
            c.force[:] = 0.0
            if not (c.birth <= t < c.death):
                continue
            contact_pass(n, dim, x, v, mass, c.slave, c.s_off, c.seg_rows, self.x,
                         c.seg_off, c.seg_body, self.bc, self.bv, self.bw, *bins,
                         cell, c.seg_k, c.soft1, c.kappa, dt, c.vdc, c.fs, c.fd, c.dc, acc,
                         self._fb, self._tb)
            fb = self._fb.sum(axis=0)
            tb = self._tb.sum(axis=0)
            for k, b in enumerate(self.bodies):
                b.force += fb[k]
                b.torque += tb[k]
            c.force = -fb.sum(axis=0)
            if self.ghost_body >= 0 and self.ghost_body in self._contact_bodies(c):
                c.force = c.force - ghost
                ghost = np.zeros(3)   # counted once, by the first contact on the body

    @staticmethod
    def _contact_bodies(c):
        return set(int(b) for b in np.unique(c.seg_body))

    def guard(self, t, x, x_old, v, v_half, mass, h_max):
        """Put back every particle that crossed a surface this step (see guard_pass)."""
        n, dim = x.shape[0], self.dim
        nb = len(self.bodies)
        if self._fb.shape[0] != n:
            self._fb = np.zeros((n, nb, 3))
            self._tb = np.zeros((n, nb, 3))
        cell, per = self._grid(h_max)
        for c, bins in zip(self.contacts, per):
            if not (c.birth <= t < c.death):
                continue
            guard_pass(n, dim, x, x_old, v, v_half, mass, c.slave, c.s_off, c.seg_rows,
                       self.x, c.seg_body, self.bc, self.bv, self.bw, *bins, cell, self._fb)
            for k, b in enumerate(self.bodies):
                db = self._fb[:, k]
                rows = np.flatnonzero(np.any(db != 0.0, axis=1))
                if rows.size:
                    b.impulse += db[rows].sum(axis=0)
                    xs = np.zeros((rows.size, 3))
                    xs[:, :dim] = x[rows]
                    b.angular_impulse += np.cross(xs - b.c, db[rows]).sum(axis=0)

    def permute(self, order):
        for c in self.contacts:
            c.slave = np.ascontiguousarray(c.slave[order])
            c.s_off = np.ascontiguousarray(c.s_off[order])

    # ---- output -----------------------------------------------------------------------
    def rbdout_rows(self, t):
        rows = []
        for b in self.bodies:
            rows.append([t, b.pid, *b.c, *(b.c - b.c0), *b.v, *b.w, *b.force])
        return rows

    def kinetic_energy(self):
        """The rigid parts' kinetic energy, m v^2 / 2 + w . I w / 2 (not in glstat's total,
        which is the particles')."""
        return sum(b.kinetic_energy() for b in self.bodies)

    def accumulate(self, dt):
        """The contacts' impulses: each step adds its force x dt (the leapfrog applies a
        force half before and half after its time, so the sum is the momentum given)."""
        for c in self.contacts:
            c.impulse += dt * c.force

    def rcforc_rows(self, t):
        return [[t, c.cid, *c.force, float(np.linalg.norm(c.force)), *c.impulse]
                for c in self.contacts]


@njit(cache=True)
def filter_bins(start, items, local):
    """The bins of a subset of the segments: local[k] its row in the subset, -1 if out."""
    ncell = start.shape[0] - 1
    new_start = np.zeros(ncell + 1, dtype=np.int64)
    for c in range(ncell):
        cnt = 0
        for m in range(start[c], start[c + 1]):
            if local[items[m]] >= 0:
                cnt += 1
        new_start[c + 1] = new_start[c] + cnt
    out = np.empty(new_start[-1], dtype=np.int64)
    for c in range(ncell):
        f = new_start[c]
        for m in range(start[c], start[c + 1]):
            if local[items[m]] >= 0:
                out[f] = local[items[m]]
                f += 1
    return new_start, out
