"""Loads on the nodes of deformable parts: nodal forces and moments (*LOAD_NODE_POINT /
_SET) and pressures on segments (*LOAD_SEGMENT, *LOAD_SEGMENT_SET, *LOAD_SHELL_ELEMENT /
_SET), held as arrays and evaluated each cycle at the present time and geometry.

* A nodal load is SF x curve(t) on one freedom of a node: a force along x, y, z or a
  moment about x, y, z (LS-DYNA manual, *LOAD_NODE: DOF 1-3 and 5-7).
* A pressure p = SF x curve(t) on a segment follows the segment as it moves and turns (the
  manual's *LOAD_SEGMENT: the load acts on the current geometry). Positive pressure acts
  against the segment's normal, the right-hand rule over N1, N2, N3 (N4). On a quad the
  area vector is A = 1/2 (x3 - x1) x (x4 - x2) (its diagonals' cross product: exact for a
  warped quad's projected area) and each node takes -p A / 4; on a triangle
  A = 1/2 (x2 - x1) x (x3 - x1) and each node -p A / 3 (the lumped consistent load of a
  uniform pressure on a flat element; Belytschko, Liu, Moran, Nonlinear Finite Elements,
  sec. 4.5, follower pressure).
"""
from __future__ import annotations

import numpy as np


class Loads:
    """Nodal loads: ``rows`` (k,) node rows, ``dof`` (k,) 0-2 force along x, y, z and 3-5
    moment about them, ``sf`` (k,), ``curve`` (k,) index into ``curves`` (-1: constant 1).
    Segments: ``conn`` (s, 4) node rows (a triangle repeats N3 as N4), ``tri`` (s,) bool,
    ``seg_sf`` (s,), ``seg_curve`` (s,). ``curves``: callables t -> value. ``source``:
    for each nodal row and each segment, the (record, field) that made it, for messages."""

    def __init__(self, rows, dof, sf, curve, conn, tri, seg_sf, seg_curve, curves,
                 node_source=(), seg_source=()):
        self.rows = np.asarray(rows, dtype=np.int64).ravel()
        self.dof = np.asarray(dof, dtype=np.int64).ravel()
        self.sf = np.asarray(sf, dtype=np.float64).ravel()
        self.curve = np.asarray(curve, dtype=np.int64).ravel()
        self.conn = np.asarray(conn, dtype=np.int64).reshape(-1, 4)
        self.tri = np.asarray(tri, dtype=np.bool_).ravel()
        self.seg_sf = np.asarray(seg_sf, dtype=np.float64).ravel()
        self.seg_curve = np.asarray(seg_curve, dtype=np.int64).ravel()
        self.curves = list(curves)
        self.node_source = list(node_source)
        self.seg_source = list(seg_source)
        # (segment indices, shell set, its element rows) of *LOAD_SHELL segments: an eroded
        # shell takes no more pressure (its element is gone from the mesh)
        self.shells = []
        self._share = shares(self.tri)

    def __bool__(self):
        return bool(self.rows.size or self.conn.shape[0])

    def _values(self, t, index):
        """The curve values at t of each entry's curve (1 where it has none)."""
        vals = np.array([c(t) for c in self.curves] + [1.0])
        return vals[index]          # index -1 is the appended 1

    def pressures(self, t):
        """p of each segment at t."""
        p = self.seg_sf * self._values(t, self.seg_curve)
        for idx, elements, rows in self.shells:
            p[idx] *= elements.eroded[rows] == 0
        return p

    def apply(self, t, x, f, mom):
        """Add the loads at time t on the geometry x to the forces f and moments mom (both
        (nodes, 3))."""
        n = f.shape[0]
        if self.rows.size:
            fm = np.zeros((n, 6))
            np.add.at(fm, (self.rows, self.dof), self.sf * self._values(t, self.curve))
            f += fm[:, :3]
            mom += fm[:, 3:]
        if self.conn.shape[0]:
            nodal = segment_forces(x, self.conn, self.tri, self.pressures(t), self._share)
            idx = self.conn.ravel()
            for d in range(3):
                f[:, d] += np.bincount(idx, weights=nodal[:, :, d].ravel(), minlength=n)

    def node_rows(self):
        """(every node row a load acts on, the source of each): for the checks of the nodes
        a rigid body carries."""
        seg = self.conn.ravel()
        src = self.node_source + [s for s in self.seg_source for _ in range(4)]
        return np.concatenate([self.rows, seg]), src


def shares(tri):
    """Each segment node's share of its segment's force (s, 4): 1/4 on a quad, 1/3 on a
    triangle's three nodes and none on its repeated N4."""
    return np.where(tri[:, None], np.array([1.0, 1.0, 1.0, 0.0]) / 3.0, 0.25)


def area_vectors(x, conn, tri):
    """A of each segment (s, 3) at x: 1/2 (x3 - x1) x (x4 - x2) for a quad, 1/2 (x2 - x1)
    x (x3 - x1) for a triangle (module docstring)."""
    p = x[conn]
    quad = 0.5 * np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    triangle = 0.5 * np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return np.where(tri[:, None], triangle, quad)


def segment_forces(x, conn, tri, p, share=None):
    """(s, 4, 3) the force on each node of each segment under pressure p (s,): -p A x
    share (positive pressure against the right-hand normal)."""
    if share is None:
        share = shares(tri)
    total = -p[:, None] * area_vectors(x, conn, tri)
    return share[:, :, None] * total[:, None, :]
