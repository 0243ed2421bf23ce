"""Deformable parts' nodes that are rigid-body nodes: they move with a rigid body.

Two cards make an FE node one of a rigid body's (LS-DYNA manual, *CONSTRAINED_EXTRA_NODES
and *PART / *MAT_RIGID): *CONSTRAINED_EXTRA_NODES_NODE / _SET names it ("extra nodes for
rigid bodies ... are assumed to be part of the rigid body"), and a node that a deformable
element shares with a rigid part's element is the rigid part's. Such a node:

* is placed by the body: x = c + R a, v = v_b + w_b x (R a), and a shell node's angular
  velocity is w_b (a the node's arm from the body's centre at the start);
* gives the body the force its elements and contacts put on it, f, and the moment
  (x - c) x f + m (a shell node's moment), each cycle after the rates, so that the body's
  next step carries the deformable part it holds (a prescribed body's force is then the
  reaction, as rbdout reports it); the body's work on the deformable parts, -f . v, is
  external work (glstat's energy ratio books it);
* has its nodal mass merged into the body's mass, centre and inertia, except where the
  body's properties come from *PART_INERTIA and IFLAG is 0 (the manual: "the merged nodes
  will not affect the properties defined in PART_INERTIA since it is assumed the
  properties already account for merged nodes"). Its kinetic energy is the body's, not
  counted again with the deformable nodes'.
"""
from __future__ import annotations

import numpy as np

from sphdyna.model.keywords import field_error

from ..rigid import combined_mass


class Tied:
    """``rows``: FE node rows; ``body``: the index of each one's rigid body in
    Structures.bodies; ``arm``: each one's X0 - c0 of its body (the body's frame at t = 0,
    after the merged masses moved the centre)."""

    def __init__(self, rows, body, arm):
        self.rows = np.asarray(rows, dtype=np.int64)
        self.body = np.asarray(body, dtype=np.int64)
        self.arm = np.ascontiguousarray(arm, dtype=np.float64)
        self._last = None   # (force, moment) of the last rates: the step's work

    def place(self, fe, structures):
        """x, v and w of the tied nodes from their bodies' present state (the body arrays
        Structures keeps in step with its bodies)."""
        R = np.array([b.R for b in structures.bodies])[self.body]
        wb = structures.bw[self.body]
        arm = np.einsum("nij,nj->ni", R, self.arm)
        fe.x[self.rows] = structures.bc[self.body] + arm
        fe.v[self.rows] = structures.bv[self.body] + np.cross(wb, arm)
        fe.w[self.rows] = wb

    def forces(self, fe):
        """(force, moment) the elements and contacts put on the tied nodes, the body load
        apart (the body applies its own to its merged mass)."""
        return fe.f[self.rows] - fe.body_force()[self.rows], fe.mom[self.rows]

    def start(self, fe):
        """The forces of the initial state, for the first step's work."""
        self._last = self.forces(fe)

    def load(self, fe, structures, dt):
        """The tied nodes' forces and moments onto their bodies' force and torque; the
        bodies' work on the deformable parts over the step into the FE's external work:
        a body moving a node at v against the force f the node takes does -f . v, taken
        as the trapezoid of the forces at both ends of the step on the step's velocity
        (v(n+1/2), as the body load's work in model.py; LS-DYNA theory manual, "Energy
        balance"), so that the energy ratio books what a prescribed hub gives a blade."""
        bodies = structures.bodies
        nb = len(bodies)
        f, mom = self.forces(fe)
        f0, mom0 = self._last if self._last is not None else (f, mom)
        v, w = fe.v[self.rows], fe.w[self.rows]
        fe.external_work -= 0.5 * dt * float(np.sum((f0 + f) * v) + np.sum((mom0 + mom) * w))
        self._last = (f.copy(), mom.copy())
        torque = np.cross(fe.x[self.rows] - structures.bc[self.body], f) + mom
        F, T = np.zeros((nb, 3)), np.zeros((nb, 3))
        np.add.at(F, self.body, f)
        np.add.at(T, self.body, torque)
        for k in np.unique(self.body):
            bodies[k].force += F[k]
            bodies[k].torque += T[k]


def build(scene, structures, fe):
    """The Tied nodes of the scene (None when no FE node is a rigid body's): merges their
    masses into the bodies (module docstring), hands them to the bodies (FEModel.tie) and
    gives them the bodies' velocity field."""
    if fe is None or structures is None:
        return None
    body_of = _body_index(scene, structures)
    owner = {}
    rigid = set(scene.rigid_parts())
    for els in (scene.shell_elements, scene.solid_elements):
        for pid in rigid:
            for nid in np.unique(els.n[els.pid == pid]):
                owner.setdefault(int(nid), (pid, 0))
    for xn in scene.extra_nodes:
        ids = scene.node_set(xn.nsid) if xn.nsid else np.array([xn.nid])
        for nid in ids:
            owner[int(nid)] = (int(xn.pid), int(xn.iflag))
    row_of = {int(n): k for k, n in enumerate(fe.node_ids)}
    picked = sorted((row_of[n], body_of[p], flag) for n, (p, flag) in owner.items()
                    if n in row_of and p in body_of)
    if not picked:
        return None
    rows = np.array([r for r, _, _ in picked], dtype=np.int64)
    body = np.array([b for _, b, _ in picked], dtype=np.int64)
    _refuse_loads(fe, rows)
    for k in np.unique(body):
        sel = body == k
        merge = not scene.parts[structures.bodies[k].pid].inertia or \
            any(flag == 1 for (_, b, flag) in picked if b == k)
        if merge:
            _merge_masses(structures.bodies[k], fe.mass[rows[sel]], fe.x0[rows[sel]])
    structures.resync()
    arm = fe.x0[rows] - np.array([structures.bodies[k].c0 for k in body])
    tied = Tied(rows, body, arm)
    fe.tie(tied)
    tied.place(fe, structures)   # the body's velocity field from the start
    return tied


def _refuse_loads(fe, rows):
    """A nodal or pressure load (loads.py) on a node a rigid body carries is refused at its
    card: the body moves that node, so the load would have to act on the body."""
    if fe.loads is None:
        return
    loaded, source = fe.loads.node_rows()
    hit = np.flatnonzero(np.isin(loaded, rows))
    if hit.size:
        ld, field = source[hit[0]]
        raise field_error(ld, field, f"node {int(fe.node_ids[loaded[hit[0]]])} moves with a "
                          "rigid body (a rigid part's node or *CONSTRAINED_EXTRA_NODES): a "
                          "load on it is not built; load a node the rigid body does not carry")


def _body_index(scene, structures):
    """Rigid part id -> its body's index (a part joined to another by
    *CONSTRAINED_RIGID_BODIES is its master's body)."""
    index = {b.pid: k for k, b in enumerate(structures.bodies)}
    into = {int(r.pids): int(r.pidm) for r in scene.rigid_merges}
    out = {}
    for pid in scene.rigid_parts():
        p, seen = pid, set()
        while p not in index and p in into and p not in seen:
            seen.add(p)
            p = into[p]
        if p in index:
            out[pid] = index[p]
    return out


def _merge_masses(b, m, x):
    """The body with point masses m at x added (rigid.combined_mass; massless nodes
    change nothing)."""
    total, c, inertia = combined_mass(np.concatenate([[b.mass], m]),
                                      np.vstack([b.c0[None], x]),
                                      [b.inertia] + [np.zeros((3, 3))] * len(m))
    # the centre's velocity is the spinning body's velocity at its new place
    b.v = b.v + np.cross(b.w, c - b.c0)
    b.mass, b.c0, b.inertia = total, c, inertia
    b.c = c.copy()
