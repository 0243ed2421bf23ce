"""The deformable structure parts of a scene as one set of nodes and their elements.

FEModel advances the nodes of the shells (shell.py: Belytschko-Tsay; hughes_liu.py:
co-rotational Hughes-Liu) and the hexahedra (hexa.py) in three calls that sit inside the
particles' kick-drift-kick cycle:

* ``drift(dt)``: v(n+1/2) = v(n) + dt/2 a(n), then x(n+1) = x(n) + dt v(n+1/2);
* ``rates(dt)``: the elements' internal forces at x(n+1) with the half-step velocity (both
  kernels take their strain rates on x(n+1) - dt/2 v(n+1/2), the mid-step geometry), the
  body load and the nodal and pressure loads (loads.py) at t(n+1): a(n+1), alpha(n+1);
* ``correct(dt)``: v(n+1) = v(n+1/2) + dt/2 a(n+1).

With a constant step the three are LS-DYNA's central difference (theory manual, "Time
integration": v(n+1/2) = v(n-1/2) + dt a(n), x(n+1) = x(n) + dt v(n+1/2)); with a changing
step v(n+1/2) = v(n-1/2) + (dt(n-1) + dt(n)) / 2 a(n), LS-DYNA's own average. The
constrained freedoms (*BOUNDARY_SPC, free = 0) keep zero velocity. Translations and
rotations (shell nodes only: a solid's node has no rotary inertia) advance alike."""
from __future__ import annotations

import numpy as np

from . import core

# the cell types of output(), VTK's names
QUAD, TRIANGLE, HEXAHEDRON = "quad", "triangle", "hexahedron"


def _inverse(m):
    """1 / m, 0 for a massless freedom (it stays where it is)."""
    return np.where(m > 0, 1.0 / np.where(m > 0, m, 1.0), 0.0)


class BodyLoad:
    """*LOAD_BODY_X/Y/Z: the base acceleration SF x curve(t) on axis dof; the nodes are
    accelerated the other way (LS-DYNA manual, *LOAD_BODY: gravity in -z is a positive
    *LOAD_BODY_Z)."""

    def __init__(self, dof, sf, curve=None):
        self.dof, self.sf, self.curve = int(dof), float(sf), curve

    def value(self, t):
        return self.sf * (self.curve(t) if self.curve is not None else 1.0)


class ElementBlock:
    """One element set and what output needs of it: the element ids and part ids of its
    rows, and its kind ('shell' or 'solid')."""

    def __init__(self, kind, elements, eid, pid):
        self.kind, self.elements = kind, elements
        self.eid = np.asarray(eid, dtype=np.int64)
        self.pid = np.asarray(pid, dtype=np.int64)


class FEModel:
    """Nodes (sorted ids ``node_ids``) and the element blocks over them; x, v, w (angular
    velocity), a, alpha are (nodes, 3), free (nodes, 6) the unconstrained freedoms
    (x y z rx ry rz)."""

    def __init__(self, node_ids, x0, v, w, free, blocks, body_loads=(), loaded=None,
                 loads=None):
        self.node_ids = np.asarray(node_ids, dtype=np.int64)
        n = self.node_ids.size
        self.x0 = np.ascontiguousarray(x0, dtype=np.float64)
        self.x = self.x0.copy()
        free = np.asarray(free, dtype=np.bool_).reshape(n, 6)
        self.free = free
        self._free_t = np.ascontiguousarray(free[:, :3])
        self._free_r = np.ascontiguousarray(free[:, 3:])
        self.v = np.where(self._free_t, np.asarray(v, dtype=np.float64), 0.0)
        self.w = np.where(self._free_r, np.asarray(w, dtype=np.float64), 0.0)
        self.blocks = list(blocks)
        self.mass, self.inertia = np.zeros(n), np.zeros(n)
        for b in self.blocks:
            if b.kind == "shell":
                m, rot = b.elements.masses(self.x, n)
                self.mass += m
                self.inertia += rot
            else:
                self.mass += b.elements.masses(self.x, n)
        self._minv, self._iinv = _inverse(self.mass), _inverse(self.inertia)
        self.f, self.mom = np.zeros((n, 3)), np.zeros((n, 3))
        self.a, self.alpha = np.zeros((n, 3)), np.zeros((n, 3))
        self.body_loads = list(body_loads)
        self.loaded = np.ones(n, dtype=np.bool_) if loaded is None else np.asarray(loaded)
        self._fbody = np.zeros((n, 3))
        # the nodal and pressure loads (loads.Loads) and their forces and moments at the
        # last rates
        self.loads = loads if loads else None
        self._fload, self._mload = np.zeros((n, 3)), np.zeros((n, 3))
        self.t = 0.0
        self.external_work = 0.0
        self._solid_plastic_work = 0.0
        # False for a node that a rigid body carries (tied.py): the body moves it and
        # holds its kinetic energy
        self.own = np.ones(n, dtype=np.bool_)
        self.tied = None

    @property
    def shells(self):
        return [b for b in self.blocks if b.kind == "shell"]

    @property
    def solids(self):
        return [b for b in self.blocks if b.kind == "solid"]

    # ------------------------------------------------------------ the cycle

    def start(self):
        """The accelerations of the initial state (no stress increment): call once before
        the first drift."""
        self._forces(0.0)

    def drift(self, dt):
        """v += dt/2 a on the free freedoms, then x += dt v; the time moves to t + dt."""
        core.accelerate(0.5 * dt, self.v, self.f, self._minv, self._free_t)
        core.accelerate(0.5 * dt, self.w, self.mom, self._iinv, self._free_r)
        core.drift(dt, self.x, self.v)
        self.t += dt

    def rates(self, dt):
        """The forces at the new x with the half-step velocity (the stresses advance by
        dt), the body load at the new time: a and alpha."""
        old = self._fbody + self._fload
        old_m = self._mload.copy()
        self._forces(dt)
        # the body load's and the loads' work over the step: the trapezoid of their forces
        # at both ends on the step's displacement dt v(n+1/2), of their moments on the
        # rotation dt w(n+1/2), the central difference's external work (LS-DYNA theory
        # manual, "Energy balance")
        self.external_work += 0.5 * dt * (
            float(np.sum((old + self._fbody + self._fload) * self.v))
            + float(np.sum((old_m + self._mload) * self.w)))

    def correct(self, dt):
        """v += dt/2 a: the velocity at the end of the step."""
        core.accelerate(0.5 * dt, self.v, self.f, self._minv, self._free_t)
        core.accelerate(0.5 * dt, self.w, self.mom, self._iinv, self._free_r)

    def add_force(self, f):
        """Forces from outside the elements (contact) on the nodes, after the rates: f and
        a take them; the correction and the next drift apply them."""
        self.f += f
        np.multiply(self.f, self._minv[:, None], out=self.a)

    def tie(self, tied):
        """Hand the nodes of ``tied`` (tied.Tied) to their rigid bodies: no freedom of
        theirs is integrated here."""
        self.tied = tied
        self.own[tied.rows] = False
        self.free[tied.rows] = False
        self._free_t = np.ascontiguousarray(self.free[:, :3])
        self._free_r = np.ascontiguousarray(self.free[:, 3:])

    def body_force(self):
        """The body load's force on each node at the last rates."""
        return self._fbody

    def add_impulse(self, j):
        """Impulses on the nodes (the contact's no-leak guard): v += j / m on the free
        translations."""
        self.v += np.where(self._free_t, j * self._minv[:, None], 0.0)

    def step(self, dt):
        """One whole cycle (drift, rates, correct), for a loop of the structure alone."""
        self.drift(dt)
        self.rates(dt)
        self.correct(dt)

    def _forces(self, dt):
        self.f[:] = 0.0
        self.mom[:] = 0.0
        for b in self.blocks:
            if b.kind == "shell":
                b.elements.forces(self.x, self.v, self.w, dt, self.f, self.mom)
            else:
                b.elements.forces(self.x, self.v, dt, self.f)
                self._solid_plastic_work += float(b.elements.dwp @ b.elements.wrow)
        self._fbody[:] = 0.0
        if self.body_loads:
            g = np.zeros(3)
            for lb in self.body_loads:
                g[lb.dof] -= lb.value(self.t)
            self._fbody[self.loaded] = self.mass[self.loaded, None] * g
            self.f += self._fbody
        if self.loads is not None:
            self._fload[:] = 0.0
            self._mload[:] = 0.0
            self.loads.apply(self.t, self.x, self._fload, self._mload)
            self.f += self._fload
            self.mom += self._mload
        np.multiply(self.f, self._minv[:, None], out=self.a)
        np.multiply(self.mom, self._iinv[:, None], out=self.alpha)

    # ------------------------------------------------------------ step, energies

    def critical_dt(self):
        """(the smallest element step at x, 'shell' or 'solid', the element id that sets
        it); LS-DYNA's element steps (shell.element_dt, hexa.element_dt), before TSSFAC."""
        best = (np.inf, "", 0)
        for b in self.blocks:
            dt, e = b.elements.critical_dt(self.x)
            if dt < best[0]:
                best = (dt, b.kind, int(b.eid[e]))
        return best

    def node_kinetic_energy(self):
        """Each node's kinetic energy, its rotary inertia's included; 0 for a node a rigid
        body carries (it counts with the body)."""
        return 0.5 * self.own * (self.mass * np.sum(self.v * self.v, axis=1)
                                 + self.inertia * np.sum(self.w * self.w, axis=1))

    def kinetic_energy(self):
        """Of the nodes the FE integrates (a rigid body's nodes count with the body)."""
        return float(np.sum(self.node_kinetic_energy()))

    def energies(self):
        """internal (the stress work, plastic work and bulk viscosity included, hourglass
        apart), hourglass, kinetic, plastic (the plastic work, part of internal) and
        external (the work of the body load, the nodal and pressure loads and the rigid
        bodies that carry nodes)."""
        sh = [b.elements for b in self.shells]
        so = [b.elements for b in self.solids]
        return {
            "internal": sum(s.internal_energy() for s in sh + so),
            "hourglass": sum(s.hourglass_energy() for s in sh + so),
            "kinetic": self.kinetic_energy(),
            "plastic": sum(s.plastic_work() for s in sh) + self._solid_plastic_work,
            "external": self.external_work,
        }

    # ------------------------------------------------------------ output

    def output(self):
        """One state: 'node_ids', 'x', 'displacement', 'velocity', 'angular_velocity' per
        node, and 'cells': for each of 'quad', 'triangle', 'hexahedron' that the model
        has, 'conn' (node rows), 'eid', 'pid', 'stress_mid', 'stress_top',
        'stress_bottom' (Voigt xx yy zz xy yz zx, global axes; a hexahedron's three are
        its one mean stress), 'von_mises', 'eps_p', 'thickness' (NaN for a solid) and
        'eroded'."""
        cells = {}
        for b in self.blocks:
            for kind, data in _block_cells(b).items():
                cells.setdefault(kind, []).append(data)
        return {
            "node_ids": self.node_ids, "x": self.x.copy(),
            "displacement": self.x - self.x0, "velocity": self.v.copy(),
            "angular_velocity": self.w.copy(),
            "cells": {k: {f: np.concatenate([d[f] for d in v]) for f in v[0]}
                      for k, v in cells.items()},
        }


def _block_cells(b):
    """The block's cells by type (see FEModel.output)."""
    el = b.elements
    if b.kind == "solid":
        s = el.stress()
        data = {"conn": el.conn, "eid": b.eid, "pid": b.pid, "stress_mid": s,
                "stress_top": s, "stress_bottom": s, "von_mises": el.von_mises(),
                "eps_p": el.plastic_strain(), "thickness": np.full(b.eid.size, np.nan),
                "eroded": el.eroded.astype(bool)}
        return {HEXAHEDRON: data}
    o = el.output()
    tri = el.conn[:, 2] == el.conn[:, 3]
    out = {}
    for kind, sel in ((QUAD, ~tri), (TRIANGLE, tri)):
        if sel.any():
            conn = el.conn[sel] if kind == QUAD else el.conn[sel, :3]
            out[kind] = {"conn": conn, "eid": b.eid[sel], "pid": b.pid[sel],
                         "stress_mid": o["mid"][sel], "stress_top": o["top"][sel],
                         "stress_bottom": o["bottom"][sel],
                         "von_mises": o["von_mises"][sel], "eps_p": o["eps_p"][sel],
                         "thickness": o["thickness"][sel], "eroded": o["eroded"][sel]}
    return out
