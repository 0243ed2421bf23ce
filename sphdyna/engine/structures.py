"""Set-up of the rigid parts and their contacts: the typed scene in, rigid.Structures out
(None for a scene without rigid parts, whose step then never calls into rigid.py)."""
from __future__ import annotations

import numpy as np

from sphdyna.model.errors import InputError
from sphdyna.model.keywords import SectionShell

from . import rigid
from .curves import load_curve

# the faces of an 8-node solid (LS-DYNA's node order), outward
_HEX_FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6),
              (3, 0, 4, 7))
# a tetrahedron (N1-N4, N5-N8 = N4), outward
_TET_FACES = ((0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3))


def _distinct(nodes):
    out = []
    for k in nodes:
        if k not in out:
            out.append(k)
    return out


def _polygon_area(p):
    """Area of a planar polygon (3 or 4 points, 3D)."""
    a = np.zeros(3)
    for k in range(1, len(p) - 1):
        a += np.cross(p[k] - p[0], p[k + 1] - p[0])
    return 0.5 * float(np.linalg.norm(a))


def _max_diagonal(p):
    """The longest diagonal of a quadrilateral, or the longest edge of a triangle."""
    if len(p) == 4:
        return float(max(np.linalg.norm(p[2] - p[0]), np.linalg.norm(p[3] - p[1])))
    return float(max(np.linalg.norm(p[(k + 1) % len(p)] - p[k]) for k in range(len(p))))


def bulk_modulus(mat):
    """K = E / (3 (1 - 2 nu)) of a *MAT_RIGID, which LS-DYNA uses for contact only."""
    if mat.e <= 0:
        return 0.0
    return float(mat.e) / (3.0 * max(1.0 - 2.0 * float(mat.pr), 1e-6))


def build(scene, dim, st, loaded_parts):
    """rigid.Structures for the scene's rigid parts, or None when it has none.
    loaded_parts: the part ids the body load acts on (None: every part)."""
    pids = scene.rigid_parts()
    if not pids:
        return None
    node_ids, X0, row = _nodes(scene, pids, dim)
    segments = _Segments()
    bodies, cells, cell_part = [], [], []
    for b, pid in enumerate(pids):
        lump, faces = _part_surface(scene, pid, b, dim, X0, row, segments)
        # the surfaces output (VTU, d3plot) draws each part by its surface polygons
        cells += faces
        cell_part += [pid] * len(faces)
        bodies.append(_body(scene, pid, dim, X0, node_ids, lump, faces, loaded_parts))
    bodies, segments.body = _merge(scene, bodies, segments.body)
    set_rows = _set_segments(scene, dim, bodies, row, X0, segments)
    seg, seg_body, seg_thick, seg_k = segments.arrays(dim)
    contacts = [_contact(scene, c, dim, st, pids, seg_body, seg_thick, seg, set_rows, seg_k)
                for c in scene.contacts]
    contacts = [c for c in contacts if c is not None]
    return rigid.Structures(dim, X0, node_ids, seg, seg_body, bodies, contacts,
                            _cell_array(cells), np.array(cell_part, dtype=np.int64))


def _nodes(scene, pids, dim):
    """(the node ids of the parts' elements, sorted; their positions, z = 0 in 2D; the row
    of each id)."""
    shells, solids = scene.shell_elements, scene.solid_elements
    used = [shells.n[np.isin(shells.pid, pids)].ravel(),
            solids.n[np.isin(solids.pid, pids)].ravel()]
    node_ids = np.unique(np.concatenate(used)) if any(u.size for u in used) \
        else np.zeros(0, np.int64)
    X0 = scene.node_positions(node_ids) if node_ids.size else np.zeros((0, 3))
    if dim == 2:
        X0 = X0.copy()
        X0[:, 2] = 0.0
    return node_ids, X0, {int(k): i for i, k in enumerate(node_ids)}


class _Segments:
    """The contact segments in the order they are made (the bodies' faces, then the
    *SET_SEGMENT masters'), each with its body, shell thickness and SOFT 0 stiffness, and
    the stiffness per face key (sorted node rows), for the set segments."""

    def __init__(self):
        self.nodes, self.body, self.thick, self.k = [], [], [], []
        self.face_k = {}

    def add(self, nodes, body, thick, k):
        self.nodes.append(nodes)
        self.body.append(body)
        self.thick.append(thick)
        self.k.append(k)

    def arrays(self, dim):
        return (np.array(self.nodes, dtype=np.int64).reshape(-1, 2 if dim == 2 else 3),
                np.array(self.body, dtype=np.int64), np.array(self.thick, dtype=np.float64),
                np.array(self.k, dtype=np.float64))


def _part_surface(scene, pid, b, dim, X0, row, segments):
    """(the lumped node masses, the surface polygons) of part ``pid``, body ``b``, whose
    contact segments go to ``segments``."""
    part = scene.parts[pid]
    sec = scene.structure_sections[part.secid]
    mat = scene.materials[part.mid]
    kb = bulk_modulus(mat)
    if isinstance(sec, SectionShell):
        thick = sec.thickness
        lump, faces, stiff = _shell_faces(scene.shell_elements, pid, mat, thick, kb, dim, X0,
                                          row)
    else:
        thick = 0.0
        lump, faces, stiff = _solid_faces(scene.solid_elements, pid, mat, kb, dim, X0, row)
    if dim == 2:
        _edge_segments(faces, stiff, kb, b, X0, segments)
    else:
        for poly, k0 in zip(faces, stiff):
            segments.face_k[tuple(sorted(poly))] = k0
            for k in range(1, len(poly) - 1):
                segments.add([poly[0], poly[k], poly[k + 1]], b, thick, k0)
    return lump, faces


# SOFT 0's segment stiffness (LS-DYNA theory manual, contact penalty): K A / (max diagonal)
# for a shell face, K A^2 / V for a solid's face, K l^2 / A for the edge of a 2D plane
# element (its unit-depth analogue)

def _shell_faces(shells, pid, mat, thick, kb, dim, X0, row):
    """(lumped node masses, faces, their SOFT 0 stiffness in 3D or their area in 2D) of
    a shell part."""
    lump = np.zeros(X0.shape[0])
    faces, stiff = [], []
    for e in np.flatnonzero(shells.pid == pid):
        poly = [row[int(k)] for k in _distinct(shells.n[e])]
        if len(poly) < 3:
            raise InputError(f"shell element {int(shells.eid[e])} has fewer than three "
                             "distinct nodes", file=shells.where(e)[0],
                             line=shells.where(e)[1], keyword="ELEMENT_SHELL")
        area = _polygon_area(X0[poly])
        # a 2D scene's shells are plane elements of unit depth (as its particles)
        mass = mat.ro * area * (1.0 if dim == 2 else thick)
        lump[poly] += mass / len(poly)
        faces.append(poly)
        stiff.append(area if dim == 2 else kb * area / _max_diagonal(X0[poly]))
    return lump, faces, stiff


def _solid_faces(solids, pid, mat, kb, dim, X0, row):
    """(lumped node masses, boundary faces, their SOFT 0 stiffness in 3D or their
    element's area in 2D) of a solid part."""
    lump = np.zeros(X0.shape[0])
    face_count = {}
    for e in np.flatnonzero(solids.pid == pid):
        n8 = [row[int(k)] for k in solids.n[e]]
        vol = _hex_volume(X0, n8)
        nodes = _distinct(n8)
        lump[nodes] += mat.ro * vol / len(nodes)
        tet = len(set(n8)) == 4 and len(set(n8[3:])) == 1
        for f in (_TET_FACES if tet else _HEX_FACES):
            poly = _distinct([n8[a] for a in f])
            if len(poly) < 3:
                continue
            key = tuple(sorted(poly))
            k0 = (_polygon_area(X0[poly]) ** 2 / vol) if vol > 0 else 0.0
            if dim == 2:
                k0 = vol      # a 2D solid part: its plane faces' area
            count = face_count.get(key, (0, poly, k0))[0]
            face_count[key] = (count + 1, poly, k0 * (kb if dim == 3 else 1.0))
    faces, stiff = [], []
    for count, poly, k0 in face_count.values():
        if count == 1:
            faces.append(poly)
            stiff.append(k0)
    return lump, faces, stiff


def _edge_segments(faces, areas, kb, b, X0, segments):
    """The boundary edges of a 2D part's plane elements, body ``b``'s segments."""
    edges = {}
    for poly, area in zip(faces, areas):
        for k in range(len(poly)):
            e = (poly[k], poly[(k + 1) % len(poly)])
            key = tuple(sorted(e))
            ke = kb * float(np.sum((X0[e[1]] - X0[e[0]]) ** 2)) / area if area > 0 \
                else 0.0
            edges[key] = (edges.get(key, (0, e, ke))[0] + 1, e, ke)
    for key, (count, e, ke) in edges.items():
        segments.face_k[key] = ke
        if count == 1:
            segments.add(list(e), b, 0.0, ke)


def _body(scene, pid, dim, X0, node_ids, lump, faces, loaded_parts):
    """The rigid.Body of part ``pid``: its mass properties from its elements (or its
    *PART_INERTIA), constraints, prescribed motions and initial velocity."""
    part = scene.parts[pid]
    mat = scene.materials[part.mid]
    rows, m, c0, inertia = _mass_properties(lump, faces, X0)
    held = np.zeros(6, dtype=bool)
    if int(mat.cmo) == 1:
        held[:3] = _translations(int(mat.con1))
        held[3:] = _translations(int(mat.con2))
    if dim == 2:
        held[2] = held[3] = held[4] = True
    motions = []
    for pm in scene.prescribed_motions:
        if pm.pid != pid:
            continue
        dof = pm.dof - 1 if pm.dof <= 3 else pm.dof - 2
        motions.append(rigid.Motion(dof, int(pm.vad), load_curve(scene, pm.lcid), pm.sf,
                                    pm.birth, pm.death))
    if part.inertia:
        # *PART_INERTIA gives the body's mass, centre, tensor and start velocity
        m = float(part.tm)
        c0 = scene.node_positions(np.array([part.nodeid]))[0] if part.nodeid else \
            np.array([part.xc, part.yc, part.zc], dtype=float)
        if dim == 2:
            c0 = c0.copy()
            c0[2] = 0.0
        inertia = np.array([[part.ixx, part.ixy, part.ixz], [part.ixy, part.iyy, part.iyz],
                            [part.ixz, part.iyz, part.izz]], dtype=float)
    body = rigid.Body(pid, part.title, rows, m, c0, inertia, held, motions)
    body.v = _initial_velocity(scene, node_ids[rows], held, dim)
    if part.inertia:
        body.v = np.where(held[:3], 0.0, [part.vtx, part.vty, part.vtz])
        body.w = np.where(held[3:], 0.0, [part.vrx, part.vry, part.vrz])
    body.loaded = loaded_parts is None or pid in loaded_parts
    if not body.fixed and m <= 0:
        names = ("x", "y", "z", "rx", "ry", "rz")
        free = [a for k, a in enumerate(names) if not held[k]]
        raise InputError(f"rigid part {pid} has no mass (RO {mat.ro:g}) and is free in "
                         f"{', '.join(free)}: give its *MAT_RIGID a density, or hold it "
                         "(CMO 1, CON1 7, CON2 7)", file=mat.loc[0], line=mat.loc[1],
                         keyword="MAT_RIGID", field="ro")
    return body


def _mass_properties(lump, faces, X0):
    """(node rows, mass, centre, inertia tensor about the centre) of a body's lumped
    masses; a massless body's nodes are its faces' and its centre is theirs."""
    rows = np.flatnonzero(lump > 0) if lump.any() else np.unique(
        np.concatenate([np.array(f) for f in faces])) if faces else np.zeros(0, np.int64)
    m = float(lump.sum())
    c0 = (lump[rows, None] * X0[rows]).sum(axis=0) / m if m > 0 else \
        (X0[rows].mean(axis=0) if rows.size else np.zeros(3))
    arm = X0[rows] - c0
    inertia = np.zeros((3, 3))
    for k, r in zip(rows, arm):
        inertia += lump[k] * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return rows, m, c0, inertia


def _set_segments(scene, dim, bodies, row, X0, segments):
    """The segments of *SET_SEGMENT masters, each on the body that owns all its nodes:
    their rows of ``segments`` per set id (a segment on a deformable part is left to the
    deformable contact)."""
    owner = {}
    for b, body in enumerate(bodies):
        for r in body.nodes:
            owner.setdefault(int(r), b)
    set_rows = {}
    for c in scene.contacts:
        if c.mstyp != 0 or c.msid in set_rows:
            continue
        rows_k = []
        for quad in scene.segment_sets[c.msid].n:
            nids = _distinct([int(v) for v in quad if v != 0])
            if any(v not in row or row[v] not in owner for v in nids):
                continue   # a deformable part's face (fe/contact_build.py)
            ids = [row[v] for v in nids]
            b = owner[ids[0]]
            k0 = segments.face_k.get(tuple(sorted(ids[:2] if dim == 2 else ids)))
            if k0 is None:
                # a segment that is no face of an element: the shell rule over the segment
                kb = bulk_modulus(scene.materials[scene.parts[bodies[b].pid].mid])
                k0 = kb * (_polygon_area(X0[ids]) / _max_diagonal(X0[ids]) if dim == 3 else
                           1.0)
            pieces = [ids[:2]] if dim == 2 else \
                [[ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1)]
            sec = scene.structure_sections[scene.parts[bodies[b].pid].secid]
            thick = sec.thickness if isinstance(sec, SectionShell) and dim == 3 else 0.0
            for piece in pieces:
                rows_k.append(len(segments.nodes))
                segments.add(piece, b, thick, k0)
        set_rows[c.msid] = np.array(rows_k, dtype=np.int64)
    return set_rows


def _cell_array(cells):
    """The surface polygons as rows of node rows, padded with -1."""
    width = max((len(c) for c in cells), default=4)
    cell_arr = np.full((len(cells), width), -1, dtype=np.int64)
    for k, c in enumerate(cells):
        cell_arr[k, :len(c)] = c
    return cell_arr


def _hex_volume(X0, n8):
    """The volume of an 8-node solid, repeated nodes (tetrahedra, wedges) included: the
    divergence theorem over its six faces, each a fan of triangles."""
    vol = 0.0
    for f in _HEX_FACES:
        p = X0[[n8[a] for a in f]]
        vol += np.dot(p[0], np.cross(p[1], p[2])) + np.dot(p[0], np.cross(p[2], p[3]))
    return abs(vol) / 6.0


def _initial_velocity(scene, nids, held, dim):
    """*INITIAL_VELOCITY whose node set (0: every node) holds all of a rigid part's nodes
    sets its velocity (the last such card wins; boxes and excluded sets are not applied to
    rigid parts)."""
    v = np.zeros(3)
    for iv in scene.initial_velocities:
        if iv.boxid or iv.nsidex:
            continue
        if iv.nsid == 0 or np.isin(nids, scene.node_set(iv.nsid)).all():
            v = np.array([iv.vx, iv.vy, iv.vz], dtype=float)
    v[held[:3]] = 0.0
    if dim == 2:
        v[2] = 0.0
    return v


def _merge(scene, bodies, seg_body):
    """*CONSTRAINED_RIGID_BODIES: each slave body joins its master, one body: their masses
    add, the centre is the mass-weighted one, the inertia moves there by the parallel-axis
    theorem; the master's constraints and motions hold (LS-DYNA)."""
    if not scene.rigid_merges:
        return bodies, seg_body
    index = {b.pid: k for k, b in enumerate(bodies)}
    into = {}

    def root(k):
        while k in into:
            k = into[k]
        return k
    for rb in scene.rigid_merges:
        m, s = root(index[rb.pidm]), root(index[rb.pids])
        if m != s:
            into[s] = m
    groups = {}
    for k in range(len(bodies)):
        groups.setdefault(root(k), []).append(k)
    new, renumber = [], {}
    for head, members in groups.items():
        b = bodies[head]
        # the master first: a massless whole keeps its centre
        pieces = [bodies[k] for k in [head] + [k for k in members if k != head]]
        mass, c, inertia = rigid.combined_mass([p.mass for p in pieces],
                                               [p.c0 for p in pieces],
                                               [p.inertia for p in pieces])
        rows = np.unique(np.concatenate([bodies[k].nodes for k in members]))
        merged = rigid.Body(b.pid, b.title, rows, mass, c, inertia, b.held, b.motions)
        merged.v, merged.w, merged.loaded = b.v.copy(), b.w.copy(), b.loaded
        for k in members:
            renumber[k] = len(new)
        new.append(merged)
    return new, [renumber[k] for k in seg_body]


def _translations(code):
    """CON1 / CON2 of CMO 1: 0 free, 1 x, 2 y, 3 z, 4 x y, 5 y z, 6 z x, 7 all."""
    table = {0: (), 1: (0,), 2: (1,), 3: (2,), 4: (0, 1), 5: (1, 2), 6: (2, 0),
             7: (0, 1, 2)}
    out = np.zeros(3, dtype=bool)
    out[list(table.get(code, (0, 1, 2)))] = True
    return out


def slave_side(scene, c, dim, st):
    """(the slave mask over the particles, each particle's offset s: SFST x SST / 2, or
    SFST x half its spacing (m/rho)^(1/d)) of a *CONTACT_..._NODES_TO_SURFACE."""
    n = st.n
    if c.sstyp == 4:
        slave = np.isin(st.nid, scene.node_set(c.ssid))
    elif c.sstyp == 5:
        slave = np.ones(n, dtype=bool)
    else:
        parts = scene.part_set(c.ssid) if c.sstyp == 2 else np.array([c.ssid])
        slave = np.isin(st.pid, parts)
    sfst = c.sfst if c.sfst > 0 else 1.0
    spacing = (st.mass / st.rho) ** (1.0 / dim)
    s_off = sfst * (np.full(n, 0.5 * c.sst) if c.sst > 0 else 0.5 * spacing)
    return slave, np.ascontiguousarray(s_off)


def penalty_constants(scene, c):
    """(SLSFAC x SFS x SFM, SOFT 1's SOFSCL x SFS x SFM) of a contact: the factors on its
    segments' SOFT 0 stiffness and on m / dt^2."""
    scale = (c.sfs or 1.0) * (c.sfm or 1.0)
    kappa = (c.sofscl if c.sofscl > 0 else 0.1) * scale
    slsfac = scene.contact_control.slsfac if scene.contact_control is not None else 0.1
    return (slsfac or 0.1) * scale, float(kappa)


def master_offsets(c, thick):
    """Each segment's offset t: SFMT x MST / 2, else for AUTOMATIC half the shell's
    thickness x SFMT, else 0."""
    sfmt = c.sfmt if c.sfmt > 0 else 1.0
    if c.mst > 0:
        return np.full(thick.size, 0.5 * c.mst * sfmt)
    if c.automatic:
        return 0.5 * thick * sfmt
    return np.zeros(thick.size)


def _contact(scene, c, dim, st, pids, seg_body, seg_thick, seg, set_rows, seg_k):
    """One *CONTACT_..._NODES_TO_SURFACE: its slave particles, master segments, offsets."""
    if c.mstyp == 0:
        segs = set_rows[c.msid]
    else:
        masters = scene.part_set(c.msid) if c.mstyp == 2 else np.array([c.msid])
        bodies = [b for b, pid in enumerate(pids) if pid in set(int(p) for p in masters)]
        segs = np.flatnonzero(np.isin(seg_body, bodies)).astype(np.int64)
        # the set segments are the set's contacts' own; a part's faces are the others
        own = np.concatenate([np.zeros(0, np.int64), *set_rows.values()])
        segs = np.setdiff1d(segs, own)
    slave, s_off = slave_side(scene, c, dim, st)
    if not slave.any() or segs.size == 0:
        return None
    seg_off = master_offsets(c, seg_thick[segs])
    factor, kappa = penalty_constants(scene, c)
    k0 = factor * seg_k[segs]
    name = c.heading or f"contact {c.cid}"
    return rigid.Contact(int(c.cid), name, slave, segs, s_off,
                         np.ascontiguousarray(seg_off), np.ascontiguousarray(seg[segs]),
                         np.ascontiguousarray(seg_body[segs]), np.ascontiguousarray(k0),
                         c.soft == 1, float(kappa), float(c.vdc),
                         float(c.fs), float(c.fd), float(c.dc), float(c.bt),
                         float(c.dt if c.dt > 0 else 1e20))
