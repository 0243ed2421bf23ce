"""LS-DYNA d3plot files for LS-PrePost, written through lasso-python's D3plot writer.

The family is DIR/<stem>.d3plot (the geometry: the deck's title; the SPH particles as nodes
with their part; the rigid parts' surfaces as shells; the deformable parts' nodes with their
ids, shells and solids with the deck's connectivity and element ids; the part titles) and
one file per state, DIR/<stem>.d3plot01, 02, ... (LS-DYNA's naming; a reader finds them by
the digits). Each state holds the nodes' current coordinates, velocity and acceleration,
the particles' h (as the SPH radius), density, pressure, stress, effective plastic strain,
internal energy, neighbour count, strain rate, mass and deletion flag, the deformable
elements' state (below), the global energies, each part's mass, energies, velocity and
hourglass energy, and each rigid wall's force and position. A state is written to a
temporary name and renamed, so a reader never sees half of one.

The particles are nodes in ascending node id, in the geometry and in every state: the
engine re-sorts its rows by grid cell at each neighbour-list rebuild, so each state's rows are
put back in the geometry's order by node id (and a restarted run, whose rows are in yet
another order, writes the same order). The rigid parts' nodes, then the deformable parts'
(ascending id), follow them in their own order.

The deformable parts (engine/fe), as LS-DYNA writes them with its defaults
(*DATABASE_EXTENT_BINARY MAXINT 3, CMPFLG 0, NINTSLD 1):
- a shell: a quadrilateral, or a triangle with its third node repeated; at three layers,
  the mid-surface (the middle point, or the mean of the two middle points for an even
  NIP), the inner and the outer surface (the first and the last point through the
  thickness), the stress in global axes (xx yy zz xy yz zx, the transverse shear Q / t at
  each layer) and the effective plastic strain; the thickness and the internal energy
  density (the element's internal energy per unit volume, over its area times thickness
  at the state). The force and moment resultants (IOSHL(3)) are not written;
- a solid: its 8 nodes as *ELEMENT_SOLID gives them, a pentahedron N1 N2 N3 N4 N5 N5 N6 N6
  and a tetrahedron N1 N2 N3 N4 N4 N4 N4 N4 (LS-DYNA's degenerate forms); one stress and
  effective plastic strain per element, the mean of its integration points;
- every element's deletion flag (1 in use, 0 eroded: the engine erodes a shell once all
  its points have failed, a solid at FS), as LS-DYNA writes it (MAXINT -10003; a reader
  takes any flag but 0 as in use: LS-DYNA R12 wrote 2.0 for the live null shell of its
  unit test); the rigid surfaces' shells are never deleted;
- a deformable part's mass, momentum and kinetic energy (rotary included) are its share of
  its nodes' (each node's by the lumped corner masses of the part's elements there, so the
  parts sum to the model's and glstat's), its internal and hourglass energy its elements'.
With rigid and deformable shells together the material type section (each part's LS-DYNA
material number, 20 for a rigid part) tells a reader that the rigid parts' shells have no
state data, as LS-DYNA does. The rigid surfaces' faces are numbered after the deformable
shells' largest id (a rigid solid part is drawn by its faces, which are no deck elements).
A node of both a rigid and a deformable part (the two are separate nodes here, which move
apart) cannot be one d3plot node: such a scene is refused (``refusal``) before the run.

As LS-DYNA writes an SPH particle (checked against LS-DYNA R12.2.1's own d3plot of its 2D SPH
unit test, tests/data/lsdyna_r12_sph_test):
- its internal energy is the particle's own, mass x specific energy (the particles' sum is
  glstat's internal energy), where the VTU's internal_energy is per unit mass;
- strain and strain rate share one flag (ISPHFG(9) = 12: six strain words, then six of
  strain rate; there is no strain rate without the strain). The strain rate is the VTU's
  strain_rate (the symmetric velocity gradient, xx yy zz xy yz zx). No strain tensor is
  integrated, so the six strain words are NaN: not zeros, which would read as unstrained;
- the header's version word is 960.0, as LS-DYNA R12 writes it.
Each rigid wall (*RIGIDWALL_PLANAR, not a symmetry plane) is, as LS-DYNA writes it, four global
words after the parts' (the parts' hourglass energies, 0 for particles, come first): its
normal force (rwforc's, positive pushing on the wall) and a position, the point one unit along
its normal from its tail (for LS-DYNA's wall with its tail at the origin and head (1, 0, 0)
LS-DYNA writes (1, 0, 0)). A scene with strength materials has no wall force computed, so
its walls are not written. LS-DYNA also draws each planar wall as a 4-node "null shells for
visualization" part; these files have no such part. lasso reads a version 960 file's wall
words all as forces (4 x NUMRW of them), LS-DYNA's own as well.

lasso-python 2.0's writer gets SPH wrong in five places, put right by the subclass below:
the flag block's first word must be its length (10 words, as LS-DYNA R12 writes it), not the
variable count; the node and
part table is two columns, not a concatenation of 1D arrays; the state's particle block is
(material, variables...) per particle, where lasso reads a header word it never writes and
advances its columns by the particle count; it has no strain rate (ISPHFG(9) 12, not 6).
"""
from __future__ import annotations

import io
import os
import re
import shutil
import tempfile

import numpy as np

INSTALL = "pip install 'sphdyna[d3plot]' (or pip install lasso-python)"


class MissingLasso(RuntimeError):
    pass


def _lasso():
    try:
        from lasso.dyna import ArrayType, D3plot
    except ImportError:
        raise MissingLasso("d3plot output needs lasso-python, which is not installed: "
                           + INSTALL) from None
    return D3plot, ArrayType


def available():
    try:
        _lasso()
    except MissingLasso:
        return False
    return True


# a particle's words after its material, in LS-DYNA's order
_SPH_STATE = ("sph_radius", "sph_pressure", "sph_stress", "sph_effective_plastic_strain",
              "sph_density", "sph_internal_energy", "sph_n_neighbors", "sph_strain",
              "sph_strainrate", "sph_mass")
# the header's version word, as LS-DYNA R12.2.1 writes it
VERSION = 960.0
TITLE_CHARS = 40         # the header's title: 10 words


def _writer_class():
    D3plot, A = _lasso()

    class Writer(D3plot):
        def _write_geom_sph_element_data_flags(self, fp, settings):
            buf = io.BytesIO()
            if super()._write_geom_sph_element_data_flags(buf, settings) == 0:
                return 0
            raw = bytearray(buf.getvalue())
            w = settings.wordsize
            # ISPHFG(1): the block's length; 10 as LS-DYNA R12 writes it, without the 11th
            # word (history variables, none here)
            raw[:w] = settings.pack(10)
            if A.sph_strainrate in self.arrays:       # ISPHFG(9): strain, then strain rate
                raw[8 * w:9 * w] = settings.pack(12)
            return fp.write(bytes(raw[:10 * w]))

        def _write_geom_sph_node_and_materials(self, fp, settings):
            if settings.header["nmsph"] <= 0:
                return 0
            table = np.column_stack([self.arrays[A.sph_node_indexes] + 1,
                                     self.arrays[A.sph_node_material_index] + 1])
            return fp.write(settings.pack(table, dtype_hint=np.integer))

        def _write_states_sph(self, fp, i, settings):
            if settings.header["nmsph"] <= 0:
                return 0
            cols = [np.asarray(self.arrays[A.sph_deletion][i], dtype=float).reshape(-1, 1)]
            for name in _SPH_STATE:
                if name in self.arrays:
                    a = np.asarray(self.arrays[name][i], dtype=float)
                    cols.append(a.reshape(a.shape[0], -1))
            return fp.write(settings.pack(np.hstack(cols), dtype_hint=np.floating))

    return Writer


def _pad3(a):
    a = np.asarray(a, dtype=float)
    if a.ndim == 2 and a.shape[1] < 3:
        a = np.column_stack([a, np.zeros((a.shape[0], 3 - a.shape[1]))])
    return a


def state_names(stem):
    return re.compile(re.escape(stem) + r"\.d3plot(\d{2,})?$")


def _title(title):
    """The header's 10 words: one byte a character, so the deck's title in ASCII, cut."""
    return (title or "").encode("ascii", "replace").decode("ascii")[:TITLE_CHARS]


# LS-DYNA's material type of a rigid part: such a part's shells have no state data
RIGID_TYPE = 20


def deck_solids(conn):
    """Solid rows as *ELEMENT_SOLID writes them and LS-DYNA stores them: the tetrahedron
    that hexa.collapse runs as N1 N2 N3 N3 N4 N4 N4 N4 back to N1 N2 N3 N4 N4 N4 N4 N4; a
    pentahedron (N1 N2 N3 N4 N5 N5 N6 N6) and a hexahedron as they run."""
    conn = np.array(conn, dtype=np.int64, copy=True)
    tet = (conn[:, 2] == conn[:, 3]) & np.all(conn[:, 4:] == conn[:, 4:5], axis=1) & \
        (conn[:, 3] != conn[:, 4])
    conn[tet, 3] = conn[tet, 4]
    return conn


def _node_owners(st):
    """[(group, node ids, part names)]: the particles, the rigid parts' nodes and the
    deformable parts' nodes, each group the file's nodes once."""
    out = [("sph", np.asarray(st.nid, dtype=np.int64), None)]
    struct = st.structures
    if struct is not None and struct.cells is not None and \
            ((np.asarray(struct.cells)[:, :4] >= 0).sum(axis=1) >= 3).any():
        rows = np.asarray(struct.cells, dtype=np.int64)
        names = [f"rigid part {int(struct.cell_part[c])}" for c in range(rows.shape[0])]
        out.append(("rigid", struct.node_ids, (rows, names)))
    if st.fe is not None:
        conn = [b.elements.conn for b in st.fe.blocks]
        names = [f"deformable part {int(p)}" for b in st.fe.blocks for p in b.pid]
        out.append(("fe", st.fe.node_ids, (conn, names)))
    return out


def _owner(nid, ids, cells):
    """The part (name) of a cell of ``cells`` that holds node ``nid``."""
    if cells is None:
        return "an SPH particle"
    row = int(np.flatnonzero(ids == nid)[0])
    conn, names = cells
    flat = conn if isinstance(conn, np.ndarray) else np.concatenate(
        [np.pad(c, ((0, 0), (0, 8 - c.shape[1])), constant_values=-1) for c in conn])
    return names[int(np.flatnonzero((flat == row).any(axis=1))[0])]


def refusal(st):
    """Why the scene cannot be written as a d3plot (one line), or None. A d3plot holds each
    node id once. A node of a rigid part that is also a deformable part's node (a blade's
    root on its hub) is two copies here at one place, the body carrying the deformable
    part's (fe/tied.py): the file holds it once, as the rigid part's node. A particle that
    is also a part's node has no one place and is refused."""
    groups = _node_owners(st)
    for a in range(len(groups)):
        for b in range(a + 1, len(groups)):
            if {groups[a][0], groups[b][0]} == {"rigid", "fe"}:
                continue
            both = np.intersect1d(groups[a][1], groups[b][1])
            if both.size:
                nid = int(both[0])
                return (f"node {nid} is a node of {_owner(nid, *groups[a][1:])} and of "
                        f"{_owner(nid, *groups[b][1:])}; a d3plot of a node shared by two "
                        "kinds of part is not written yet (write --format vtu)")
    return None


def _fe_rows(fe_ids, earlier, base):
    """(the file's row of each FE node, which FE nodes are new to the file): a node whose
    id the file holds already (a rigid part's node that the body carries) is that row, the
    others follow from ``base`` in their own order."""
    fe_ids = np.asarray(fe_ids, dtype=np.int64)
    old = np.isin(fe_ids, earlier)
    order = np.argsort(earlier, kind="stable")
    rows = np.empty(fe_ids.size, dtype=np.int64)
    rows[old] = order[np.searchsorted(earlier, fe_ids[old], sorter=order)]
    rows[~old] = base + np.arange(int((~old).sum()))
    return rows, ~old


class _Deformable:
    """The deformable parts' elements in the file: shells (in block order) and solids over
    the FE nodes, whose rows in the file's nodes are ``rows``; each part's share of each
    node's mass (its elements' lumped corner masses over the node's), for the part sums."""

    def __init__(self, fe, rows, index, pids):
        self.pids = [int(p) for p in pids]
        row = {p: k for k, p in enumerate(self.pids)}
        self.part = []            # per block: each element's row in pids
        self.share = np.zeros((len(self.pids), fe.node_ids.size))
        sh, so = ([b for b in fe.blocks if b.kind == kind] for kind in ("shell", "solid"))
        self.shells = self._cells(sh, rows, index, 4)
        self.solids = self._cells(so, rows, index, 8)
        for b in fe.blocks:
            el = b.elements
            corner = el.corner_masses(fe.x0) if b.kind == "shell" else el.mass0 / 8.0
            rows = np.array([row[int(p)] for p in b.pid], dtype=np.int64)
            self.part.append(rows)
            np.add.at(self.share, (np.repeat(rows, el.conn.shape[1]), el.conn.ravel()),
                      np.repeat(corner, el.conn.shape[1]))
        total = self.share.sum(axis=0)
        self.share /= np.where(total > 0, total, 1.0)

    @staticmethod
    def _cells(blocks, rows, index, width):
        if not blocks:
            return None
        conn = [b.elements.conn if width == 4 else deck_solids(b.elements.conn)
                for b in blocks]
        return (rows[np.concatenate(conn)],
                np.array([index[int(p)] for b in blocks for p in b.pid], dtype=np.int64),
                np.concatenate([b.eid for b in blocks]))

    def shell_state(self, fe):
        """Per shell: the layers' stress [ne, 3, 6] and plastic strain [ne, 3], thickness,
        internal energy density, deletion flag."""
        out = [_shell_layers(b.elements, fe.x) for b in fe.blocks if b.kind == "shell"]
        return [np.concatenate(c) for c in zip(*out)]

    def solid_state(self, fe):
        """Per solid: the stress [ne, 1, 6] (the mean over its points, LS-DYNA's one
        value per element), the plastic strain [ne, 1] and the deletion flag."""
        els = [b.elements for b in fe.blocks if b.kind == "solid"]
        return (np.concatenate([el.stress() for el in els])[:, None],
                np.concatenate([el.plastic_strain() for el in els])[:, None],
                ~np.concatenate([el.eroded for el in els]).astype(bool))

    def part_rows(self, fe):
        """Per deformable part: kinetic, internal energy, momentum (3), mass, hourglass
        energy. A node's mass, momentum and kinetic energy (its rotary inertia's included;
        none for a node a rigid body carries, as glstat's) go to the parts by their shares,
        so the parts sum to the model's."""
        ke = fe.node_kinetic_energy()
        n = len(self.pids)
        ie, hg = np.zeros(n), np.zeros(n)
        for b, rows in zip(fe.blocks, self.part):
            el = b.elements
            eint, ehg = (el.eint, el.ehg) if b.kind == "shell" else (el.e_int, el.e_hg)
            ie += np.bincount(rows, weights=eint, minlength=n)
            hg += np.bincount(rows, weights=ehg, minlength=n)
        return np.column_stack([self.share @ ke, ie, self.share @ (fe.mass[:, None] * fe.v),
                                self.share @ fe.mass, hg])


def _shell_layers(el, x):
    """One shell set's state in d3plot's terms, at the three layers LS-DYNA writes by
    default (*DATABASE_EXTENT_BINARY MAXINT 3: mid, inner, outer). The mid-surface is the
    middle point, or the mean of the two middle points for an even NIP (as LS-DYNA forms
    it), inner and outer the first and last points (bottom to top); stresses in global axes
    (LS-DYNA's default, CMPFLG 0), the transverse shear Q / t at every layer. The internal
    energy is a density, per unit volume (the element's energy over its area times
    thickness now)."""
    n = el.sig.shape[1]
    mid = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    layers = (el.sig[:, mid].mean(axis=1), el.sig[:, 0], el.sig[:, -1])
    # the frame stresses to global Voigt, as the VTU's
    stress = np.stack([el.global_stress(s) for s in layers], axis=1)
    eps = np.stack([el.epsp[:, mid].mean(axis=1), el.epsp[:, 0], el.epsp[:, -1]], axis=1)
    vol = el.areas(x) * el.thickness
    density = el.eint / np.where(vol > 0, vol, np.inf)
    return stress, eps, el.thickness, density, ~el.eroded.astype(bool)


class D3plotSeries:
    """DIR/<stem>.d3plot and one DIR/<stem>.d3plotNN per ``add``.

    x0 [N, dim] the particles' initial positions, node_ids [N], part_index [N] (0-based into
    ``parts``), all in the engine's current order (any: the file's is ascending node id);
    parts: [(pid, title)] of the SPH parts then the rigid parts; shells: None or
    (X0 [M, 3], node_ids [M], cells [C, 4] (-1 padded) into X0, cell_part [C] pid) of the
    rigid surfaces; fe: None or the deformable parts' FEModel, fe_parts [(pid, title)] its
    parts (they follow ``parts`` in the file);
    part_types: {pid: LS-DYNA material type}; walls: None or (plane_p [k, dim], plane_n
    [k, dim], wall_number [k]) of the mirror planes, those with a wall number > 0 being
    rigid walls whose force ``add`` is given; title: the deck's."""

    def __init__(self, out_dir, stem, x0, node_ids, part_index, parts, shells=None,
                 states=None, walls=None, title="", fe=None, fe_parts=(), part_types=None):
        self.Writer = _writer_class()
        self.out_dir = os.fspath(out_dir)
        self.stem = stem
        self.path = os.path.join(self.out_dir, f"{stem}.d3plot")
        self.title = _title(title)
        self.n = x0.shape[0]
        self.parts = list(parts) + (list(fe_parts) if fe is not None else [])
        index = {pid: k for k, (pid, _) in enumerate(self.parts)}
        order = np.argsort(np.asarray(node_ids, dtype=np.int64), kind="stable")
        self.sph_ids = np.asarray(node_ids, dtype=np.int64)[order]
        self.part_index = np.asarray(part_index, dtype=np.int64)[order]
        nodes = [_pad3(np.asarray(x0)[order]).reshape(-1, 3)]
        ids = [self.sph_ids]
        self.rigid = self._rigid(shells, index, nodes, ids)
        self.fe = None
        if fe is not None:
            rows, self.fe_new = _fe_rows(fe.node_ids, np.concatenate(ids),
                                         sum(x.shape[0] for x in nodes))
            self.fe = _Deformable(fe, rows, index, [p for p, _ in fe_parts])
            nodes.append(fe.x0[self.fe_new])
            ids.append(np.asarray(fe.node_ids)[self.fe_new])
        self.x0 = np.concatenate(nodes).astype(np.float64)
        self.node_ids = np.concatenate(ids)
        if np.unique(self.node_ids).size != self.node_ids.size:
            raise ValueError("d3plot: two nodes share a node id")
        types = dict(part_types or {})
        rigid_pids = set(int(p) for p in shells[3]) if shells is not None else set()
        self.types = np.array([RIGID_TYPE if int(p) in rigid_pids else types.get(int(p), 0)
                               for p, _ in self.parts], dtype=np.int32)
        self.walls = None
        if walls is not None and (np.asarray(walls[2]) > 0).any():
            p, nrm, number = (np.asarray(w) for w in walls)
            rigid = np.flatnonzero(number > 0)
            rigid = rigid[np.argsort(number[rigid], kind="stable")]   # LS-DYNA's numbering
            self.walls = (rigid, _pad3(nrm[rigid]), _pad3(p[rigid]) + _pad3(nrm[rigid]))
        self.states = int(states or 0)
        self._clean(states is not None)

    def _rigid(self, shells, index, nodes, ids):
        """(cells [C, 4] into the file's nodes, part index [C]) of the rigid surfaces, their
        nodes appended to ``nodes``/``ids``; None without faces."""
        if shells is None:
            return None
        X0, sids, cells, cell_part = shells
        quads = np.asarray(cells, dtype=np.int64)[:, :4].copy()
        keep = (quads >= 0).sum(axis=1) >= 3      # faces; a 2D run's edges have none
        quads = quads[keep]
        if not quads.shape[0]:
            return None
        # a triangle is a quad with its last node repeated, as LS-DYNA stores it
        quads[:, 3] = np.where(quads[:, 3] < 0, quads[:, 2], quads[:, 3])
        base = sum(x.shape[0] for x in nodes)
        nodes.append(_pad3(X0))
        ids.append(np.asarray(sids, dtype=np.int64))
        return (quads + base, np.array([index[int(p)] for p in np.asarray(cell_part)[keep]]))

    def _clean(self, restart):
        os.makedirs(self.out_dir, exist_ok=True)
        for name in os.listdir(self.out_dir):    # the scratch of a run that was killed
            if name.startswith(f".{self.stem}.d3plot."):
                shutil.rmtree(os.path.join(self.out_dir, name), ignore_errors=True)
        if restart:   # the states past the checkpoint go
            for name in os.listdir(self.out_dir):
                m = state_names(self.stem).match(name)
                if m and m.group(1) and int(m.group(1)) > self.states:
                    os.remove(os.path.join(self.out_dir, name))

    def _rows(self, point_data):
        """The engine's rows of the file's particles (ascending node id)."""
        nid = np.asarray(point_data["node_id"])
        rows = np.argsort(nid, kind="stable")
        if not np.array_equal(nid[rows], self.sph_ids):
            raise RuntimeError("d3plot: the particles' node ids are not the geometry's")
        return rows

    def add(self, time, x, point_data, part_rows, energies, shell_x=None, shell_v=None,
            wall_forces=None, fe=None):
        """One state. x [N, dim] positions and point_data as for the VTU (with node_id), in
        the engine's current order; part_rows: MATSUM's rows per part (t, pid, ke, ie, mx,
        my, mz, mass) of the SPH and rigid parts; energies: (kinetic, internal, total);
        shell_x, shell_v: the rigid nodes' positions and velocities; wall_forces: [(plane
        index, force [3])] of the rigid walls (Report.wall_forces), when the series has
        walls; fe: the FEModel the series was made with, at this state."""
        rows = self._rows(point_data)
        pd = {k: np.asarray(v)[rows] for k, v in point_data.items()
              if np.ndim(v) and np.shape(v)[0] == self.n}
        w = self.Writer()
        w.header.title = self.title
        w.header.version = VERSION
        self._geometry(w.arrays)
        self._nodes(w.arrays, np.asarray(x)[rows], pd, shell_x, shell_v, fe)
        if self.n:
            self._particles(w.arrays, pd)
        if self.fe is not None:
            self._elements(w.arrays, fe)
        self._globals(w.arrays, time, part_rows, energies, wall_forces, fe)
        return self._write(w)

    def _geometry(self, a):
        _, A = _lasso()
        a[A.node_coordinates] = self.x0
        a[A.node_ids] = self.node_ids
        if self.n:
            a[A.sph_node_indexes] = np.arange(self.n)
            a[A.sph_node_material_index] = self.part_index
        pids = np.array([p for p, _ in self.parts], dtype=np.int64)
        a[A.part_ids] = pids
        a[A.part_ids_unordered] = pids
        a[A.part_ids_cross_references] = np.arange(1, pids.size + 1)
        a[A.part_titles_ids] = pids
        a[A.part_titles] = np.array([t.encode("utf-8", "replace")[:72] for _, t in self.parts])
        shells = [c for c in (self.rigid, self.fe and self.fe.shells) if c]
        if shells:
            a[A.element_shell_node_indexes] = np.concatenate([c[0] for c in shells])
            a[A.element_shell_part_indexes] = np.concatenate([c[1] for c in shells])
            a[A.element_shell_ids] = self._shell_ids()
        if self.fe is not None and self.fe.solids is not None:
            a[A.element_solid_node_indexes] = self.fe.solids[0]
            a[A.element_solid_part_indexes] = self.fe.solids[1]
            a[A.element_solid_ids] = self.fe.solids[2]
        if self.rigid is not None and self.fe is not None and self.fe.shells is not None:
            # the material types tell a reader which shells (rigid) have no state data
            # (4-byte words: lasso packs the array as it is)
            a[A.part_material_type] = self.types

    def _shell_ids(self):
        """The deformable shells keep the deck's element ids; the rigid surfaces' faces
        (not always the deck's elements: a rigid solid part is drawn by its faces) are
        numbered after the largest of them."""
        fe = self.fe.shells[2] if self.fe is not None and self.fe.shells is not None \
            else np.zeros(0, np.int64)
        n = self.rigid[0].shape[0] if self.rigid is not None else 0
        return np.concatenate([int(fe.max(initial=0)) + np.arange(1, n + 1), fe])

    def _nodes(self, a, x, pd, shell_x, shell_v, fe):
        _, A = _lasso()
        pos = [_pad3(x).reshape(-1, 3)]
        vel = [_pad3(pd["velocity"]).reshape(-1, 3) if self.n else np.zeros((0, 3))]
        acc = [_pad3(pd["acceleration"]).reshape(-1, 3) if self.n else np.zeros((0, 3))]
        if self.rigid is not None:
            pos.append(_pad3(shell_x))
            vel.append(_pad3(shell_v))
            acc.append(np.zeros((shell_x.shape[0], 3)))
        if self.fe is not None:    # a node the body carries is written as the body's
            pos.append(fe.x[self.fe_new])
            vel.append(fe.v[self.fe_new])
            acc.append(fe.a[self.fe_new])
        # d3plot's "displacement" holds the coordinates
        a[A.node_displacement] = np.concatenate(pos)[None]
        a[A.node_velocity] = np.concatenate(vel)[None]
        a[A.node_acceleration] = np.concatenate(acc)[None]

    def _elements(self, a, fe):
        """The deformable shells' and solids' state, and every element's deletion flag
        (1 in use, 0 eroded; the rigid faces are never deleted)."""
        _, A = _lasso()
        alive = np.ones(self.rigid[0].shape[0] if self.rigid is not None else 0)
        if self.fe.shells is not None:
            stress, eps, thick, energy, on = self.fe.shell_state(fe)
            a[A.element_shell_stress] = stress[None]
            a[A.element_shell_effective_plastic_strain] = eps[None]
            a[A.element_shell_thickness] = thick[None]
            a[A.element_shell_internal_energy] = energy[None]
            alive = np.concatenate([alive, on])
        if alive.size:
            a[A.element_shell_is_alive] = alive[None].astype(float)
        if self.fe.solids is not None:
            stress, eps, on = self.fe.solid_state(fe)
            a[A.element_solid_stress] = stress[None]
            a[A.element_solid_effective_plastic_strain] = eps[None]
            a[A.element_solid_is_alive] = on[None].astype(float)

    def _particles(self, a, pd):
        _, A = _lasso()
        n = self.n
        p = pd["pressure"]
        stress = pd.get("stress")
        if stress is None:        # a fluid's stress is -p on the diagonal
            stress = np.zeros((n, 6))
            stress[:, :3] = -p[:, None]
        # LS-DYNA's first word of a particle: its material (part) number, negative once deleted
        mat = (self.part_index + 1).astype(float)
        a[A.sph_deletion] = np.where(pd["active"] > 0, mat, -mat)[None]
        a[A.sph_radius] = pd["h"][None]
        a[A.sph_pressure] = p[None]
        a[A.sph_stress] = stress[None]
        a[A.sph_effective_plastic_strain] = pd.get("effective_plastic_strain", np.zeros(n))[None]
        a[A.sph_density] = pd["density"][None]
        a[A.sph_internal_energy] = (pd["mass"] * pd["internal_energy"])[None]
        a[A.sph_n_neighbors] = pd["neighbours"][None]
        a[A.sph_strain] = np.full((1, n, 6), np.nan)
        a[A.sph_strainrate] = pd["strain_rate"][None]
        a[A.sph_mass] = pd["mass"][None]

    def _globals(self, a, time, part_rows, energies, wall_forces, fe):
        _, A = _lasso()
        a[A.global_timesteps] = np.array([time])
        ke, ie, total = energies
        a[A.global_kinetic_energy] = np.array([ke])
        a[A.global_internal_energy] = np.array([ie])
        a[A.global_total_energy] = np.array([total])
        rows = np.array([r[2:] for r in part_rows], dtype=float).reshape(-1, 6)
        # as LS-DYNA: the parts' hourglass energies (a particle has none) before the walls
        hg = np.zeros(rows.shape[0])
        if self.fe is not None:
            fe_rows = self.fe.part_rows(fe)
            rows = np.concatenate([rows, fe_rows[:, :6]])
            hg = np.concatenate([hg, fe_rows[:, 6]])
        mass = rows[:, 5]
        a[A.global_velocity] = (rows[:, 2:5].sum(axis=0) / max(mass.sum(), 1e-300))[None]
        a[A.part_kinetic_energy] = rows[None, :, 0]
        a[A.part_internal_energy] = rows[None, :, 1]
        a[A.part_mass] = mass[None]
        a[A.part_velocity] = (rows[:, 2:5] / np.maximum(mass, 1e-300)[:, None])[None]
        a[A.part_hourglass_energy] = hg[None]
        if self.walls is not None:
            planes, nrm, where = self.walls
            force = dict((int(k), np.asarray(f, dtype=float)) for k, f in wall_forces)
            a[A.rigid_wall_force] = np.array(
                [[-float(_pad3(force[int(k)][None])[0] @ nk) for k, nk in zip(planes, nrm)]])
            a[A.rigid_wall_position] = where[None]

    def _write(self, w):
        # the geometry and the one state go to a scratch folder, then each is renamed into
        # place (the geometry once)
        tmp = tempfile.mkdtemp(prefix=f".{self.stem}.d3plot.", dir=self.out_dir)
        try:
            base = os.path.join(tmp, "d3plot")
            w.write_d3plot(base, single_file=False)
            self.states += 1
            if self.states == 1 or not os.path.exists(self.path):
                os.replace(base, self.path)
            os.replace(base + "01", f"{self.path}{self.states:02d}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return f"{self.stem}.d3plot{self.states:02d}"
