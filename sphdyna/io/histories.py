"""Time histories as CSV, LS-DYNA's ASCII databases in spirit: NODOUT (the nodes of
*DATABASE_HISTORY_NODE), SPHOUT (the particles of *DATABASE_HISTORY_SPH) and MATSUM (per
part), each a TableCsv written at its card's DT. The rows come from the simulation's own
arrays; nothing here changes it."""
from __future__ import annotations

import numpy as np

NODOUT = ["time", "node", "x", "y", "z", "dx", "dy", "dz", "vx", "vy", "vz", "ax", "ay", "az"]
SPHOUT = ["time", "particle", "part", "density", "pressure", "h", "internal_energy",
          "neighbours", "active"]
SPHOUT_SOLID = ["sxx", "syy", "szz", "sxy", "syz", "szx", "von_mises",
                "effective_plastic_strain"]
MATSUM = ["time", "part", "kinetic_energy", "internal_energy", "momentum_x", "momentum_y",
          "momentum_z", "mass"]


def _pad3(a):
    a = np.asarray(a, dtype=float)
    if a.shape[-1] == 3:
        return a
    out = np.zeros(a.shape[:-1] + (3,))
    out[..., :a.shape[-1]] = a
    return out


def _rows_of(nid, ids):
    """The rows of the particles with these node ids (the particles are re-sorted by the
    neighbour search, so this is looked up at every write)."""
    order = np.argsort(nid, kind="stable")
    return order[np.searchsorted(nid, ids, sorter=order)]


class Histories:
    """The requested ids, resolved once: SPH particles, rigid-part nodes and the nodes of
    the deformable parts for NODOUT, SPH particles for SPHOUT."""

    def __init__(self, scene, st):
        node, sph = [], []
        for hr in scene.history_requests:
            ids = np.concatenate([scene.node_set(int(i)) for i in hr.ids]) if hr.sets \
                else np.asarray(hr.ids, dtype=np.int64)
            (sph if hr.kind == "sph" else node).append(ids.astype(np.int64))
        self.sph = np.unique(np.concatenate(sph)) if sph else np.zeros(0, np.int64)
        node = np.unique(np.concatenate(node)) if node else np.zeros(0, np.int64)
        self.node_sph = node[np.isin(node, st.nid)]
        struct, fe = st.structures, st.fe
        self.probes = np.array([xyz for xyz, _, _ in scene.probes], dtype=float).reshape(-1, 3)
        rest = node[~np.isin(node, st.nid)]
        # the other nodes are a rigid part's or a deformable part's (the deck checks that
        # every id names a node)
        self.node_rigid = rest[np.isin(rest, struct.node_ids)] if struct is not None \
            else rest[:0]
        rest = rest[~np.isin(rest, self.node_rigid)]
        self.node_fe = rest[np.isin(rest, fe.node_ids)] if fe is not None else rest[:0]
        if self.node_rigid.size:
            self._rigid_rows = _rows_of(struct.node_ids, self.node_rigid)
        if self.node_fe.size:
            self._fe_rows = np.searchsorted(fe.node_ids, self.node_fe)

    def nodout(self, sim):
        st = sim.st
        t = sim.t
        out = []
        if self.node_sph.size:
            r = _rows_of(st.nid, self.node_sph)
            acc = sim.acc[r] + np.where(st.loaded[r, None], sim.body[None, :], 0.0)
            x, d, v, a = (_pad3(q) for q in (st.x[r], st.x[r] - st.x0[r], st.v[r], acc))
            for k, nid in enumerate(self.node_sph):
                out.append([t, int(nid), *x[k], *d[k], *v[k], *a[k]])
        if self.node_rigid.size:
            s = st.structures
            r = self._rigid_rows
            x, d, v = (_pad3(q) for q in (s.x[r], s.x[r] - s.X0[r], s.vel[r]))
            # a rigid node's acceleration is not kept between steps: left blank
            for k, nid in enumerate(self.node_rigid):
                out.append([t, int(nid), *x[k], *d[k], *v[k], "", "", ""])
        if self.node_fe.size:
            fe = st.fe
            r = self._fe_rows
            x, d, v = fe.x[r], fe.x[r] - fe.x0[r], fe.v[r]
            a = np.where(fe.free[r, :3], fe.a[r], 0.0)   # a held freedom stays at rest
            for k, nid in enumerate(self.node_fe):
                out.append([t, int(nid), *x[k], *d[k], *v[k], *a[k]])
        out.sort(key=lambda row: row[1])
        return out

    def sphout_columns(self, st):
        return SPHOUT + (SPHOUT_SOLID if st.solid is not None else [])

    def sphout(self, sim):
        st = sim.st
        t = sim.t
        r = _rows_of(st.nid, self.sph)
        p = sim.p_all[r]
        cols = [st.pid[r], st.rho[r], p, st.h[r], st.e[r], sim.nnb[r],
                sim.active[r].astype(np.int64)]
        if st.solid is not None:
            S = st.solid.S[r].copy()
            vm = st.solid.von_mises(r)
            S[:, :3] -= p[:, None]
            cols += [*S.T, vm, st.solid.eps_p[r]]
        return [[t, int(nid), *(c[k] for c in cols)] for k, nid in enumerate(self.sph)]


PROBES = ["time", "probe", "x", "y", "z", "pressure", "density", "vx", "vy", "vz",
          "kernel_sum"]


def probe_rows(t, vals, pts):
    """One row per probe point (numbered from 1, in the order given); vals: the engine's
    values at the points (report.Report.probes)."""
    dim = vals.shape[1] - 3
    rows = []
    for k, xyz in enumerate(pts):
        vel = list(vals[k, 2:2 + dim]) + [0.0] * (3 - dim)
        rows.append([t, k + 1, *xyz, vals[k, 0], vals[k, 1], *vel, vals[k, 2 + dim]])
    return rows


def matsum(sim, parts):
    """Per part (the SPH parts, then the rigid parts): kinetic and internal energy, momentum
    and mass. parts: the run's PartInfo list (index k is the particles' part index)."""
    st = sim.st
    t = sim.t
    m = st.mass
    v = _pad3(st.v)
    k = st.part
    nparts = len(parts)
    ke = np.bincount(k, weights=0.5 * m * np.einsum("ij,ij->i", v, v), minlength=nparts)
    ie = np.bincount(k, weights=m * st.e, minlength=nparts)
    mass = np.bincount(k, weights=m, minlength=nparts)
    mom = np.stack([np.bincount(k, weights=m * v[:, a], minlength=nparts) for a in range(3)],
                   axis=1)
    rows = [[t, part.pid, ke[i], ie[i], *mom[i], mass[i]] for i, part in enumerate(parts)]
    if st.structures is not None:
        for b in st.structures.bodies:
            rows.append([t, b.pid, b.kinetic_energy(), 0.0, *(b.mass * b.v), b.mass])
    return rows


RWFORC = ["time", "wall", "id", "normal_force", "fx", "fy", "fz"]


def rwforc_rows(t, wall_forces, cfg):
    """*DATABASE_RWFORC: each rigid wall's force from the particles (x, y, z) and its normal
    force (along the wall's normal, positive pushing on the wall), by the wall's number;
    wall_forces: [(plane index, force)] (report.Report.wall_forces)."""
    rows = []
    for k, f in wall_forces:
        nrm = np.zeros(3)
        nrm[:cfg.dim] = cfg.walls.plane_n[k]
        rows.append([t, int(cfg.walls.wall_number[k]), int(cfg.walls.wall_id[k]),
                     float(-(f @ nrm)), *map(float, f)])
    return rows
