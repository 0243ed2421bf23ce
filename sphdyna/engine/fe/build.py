"""The typed scene's deformable structure parts as an FEModel (model.py).

A deformable part is a part whose section is *SECTION_SHELL or *SECTION_SOLID and whose
material is not *MAT_RIGID (Scene.deformable_parts); its material must be *MAT_ELASTIC,
*MAT_PLASTIC_KINEMATIC or *MAT_PIECEWISE_LINEAR_PLASTICITY, its shells ELFORM 2
(Belytschko-Tsay) or 11 (co-rotational Hughes-Liu; ELFORM 0 is *CONTROL_SHELL THEORY, 2
by default) and its solids ELFORM 1 or 2. Anything else is refused by an InputError that names the part, the keyword and
the field. The nodes of the parts' elements get rows in the order of their ids."""
from __future__ import annotations

import numpy as np

from sphdyna.model.errors import InputError
from sphdyna.model.support import load_target
from sphdyna.model.keywords import (
    LoadSegment, LoadSegmentSet,
    MatElastic, MatPiecewiseLinearPlasticity, MatPlasticKinematic, SectionShell,
    field_error, keyword_name,
)

from ..curves import load_curve
from . import hexa, hughes_liu, shell
from .loads import Loads
from .model import BodyLoad, ElementBlock, FEModel

MATERIALS = (MatElastic, MatPlasticKinematic, MatPiecewiseLinearPlasticity)
SHELL_FORMS = {2: "Belytschko-Tsay", 11: "co-rotational Hughes-Liu"}
_SHELL_SETS = {2: shell.ShellSet, 11: hughes_liu.HughesLiuSet}
SOLID_FORMS = {1: "constant stress", 2: "selectively reduced"}
# *HOURGLASS IHQ the kernels build (shell.py: 1-3 viscous, 4-5 stiffness; hexa.py alike)
HOURGLASS_TYPES = (1, 2, 3, 4, 5)
# the *MAT_024 failure strain that means none (LS-DYNA manual: FAIL >= 1e20 or 0)
NEVER = 1.0e20


def build(scene) -> FEModel | None:
    """The FEModel of the scene's deformable parts, None when it has none."""
    pids = scene.deformable_parts()
    if not pids:
        return None     # a load card without a deformable part: refused by support.py
    for pid in pids:
        _check_part(scene, pid)
    node_ids = _node_ids(scene, pids)
    x0 = scene.node_positions(node_ids)
    blocks = [_shell_block(scene, pid, node_ids) for pid in pids if _is_shell(scene, pid)
              and np.any(scene.shell_elements.pid == pid)]
    solids = [p for p in pids if not _is_shell(scene, p)
              and np.any(scene.solid_elements.pid == p)]
    if solids:
        blocks.append(_solid_block(scene, solids, node_ids))
    for b in blocks:
        _check_measure(scene, b, x0)
    free = spc_free(scene, node_ids)
    v, w = initial_velocities(scene, node_ids, x0)
    loads, loaded = body_loads(scene, node_ids)
    return FEModel(node_ids, x0, v, w, free, blocks, loads, loaded,
                   structure_loads(scene, node_ids, blocks))


# ------------------------------------------------------------ parts, checks

def _check_measure(scene, block, x0):
    """Every element encloses an area (shell) or a volume (solid) at the start: a flat or
    inverted one (nodes out of order, or four nodes of a face given as a solid) has no
    stiffness and no step."""
    shell_block = block.kind == "shell"
    size = block.elements.areas(x0) if shell_block else block.elements.volumes(x0)
    # flat to round-off: against the element's own extent (its bounding box's largest side)
    pts = x0[block.elements.conn]
    extent = (pts.max(axis=1) - pts.min(axis=1)).max(axis=1)
    bad = np.flatnonzero(~(size > 1e-9 * extent ** (2 if shell_block else 3)))
    if bad.size:
        els = scene.shell_elements if shell_block else scene.solid_elements
        e = int(np.flatnonzero(els.eid == block.eid[bad[0]])[0])
        what = "area" if shell_block else "volume"
        raise InputError(f"element {int(block.eid[bad[0]])} of part {int(block.pid[bad[0]])} "
                         f"has {what} {float(size[bad[0]]):.3g} at the start: its nodes are "
                         "out of order or it is flat", file=els.where(e)[0],
                         line=els.where(e)[1], keyword=keyword_name(els))


def _part_name(scene, pid):
    part = scene.parts[pid]
    return f"part {pid}" + (f" {part.title!r}" if part.title else "")


def _is_shell(scene, pid):
    return isinstance(scene.structure_sections[scene.parts[pid].secid], SectionShell)


def _check_part(scene, pid):
    part = scene.parts[pid]
    sec, mat = scene.structure_sections[part.secid], scene.materials[part.mid]
    kind = "shell" if _is_shell(scene, pid) else "solid"
    if not isinstance(mat, MATERIALS):
        raise field_error(mat, "mid", f"{_part_name(scene, pid)} (*{keyword_name(sec)}): "
                          f"*{keyword_name(mat)} is not built for deformable {kind} parts; "
                          "built: *MAT_ELASTIC, *MAT_PLASTIC_KINEMATIC, "
                          "*MAT_PIECEWISE_LINEAR_PLASTICITY")
    for name in ("ro", "e"):
        if getattr(mat, name) <= 0:
            raise field_error(mat, name, f"{_part_name(scene, pid)}: {name.upper()} "
                              f"{getattr(mat, name)} must be positive")
    if isinstance(mat, MatPiecewiseLinearPlasticity) and mat.lcsr:
        raise field_error(mat, "lcsr", f"{_part_name(scene, pid)}: a strain-rate curve "
                          "(LCSR) is not built; Cowper-Symonds C, P are")
    form = _formulation(scene, sec, kind)
    built = SHELL_FORMS if kind == "shell" else SOLID_FORMS
    if form not in built:
        names = ", ".join(f"{k} ({v})" for k, v in built.items())
        extra = " and 0 (*CONTROL_SHELL THEORY, 2 by default)" if kind == "shell" else ""
        given = f"{sec.elform}" + (f" (*CONTROL_SHELL THEORY {form})" if form != sec.elform
                                   else "")
        raise field_error(sec, "elform", f"{_part_name(scene, pid)}: ELFORM "
                          f"{given} of *{keyword_name(sec)} {sec.secid} is not built; "
                          f"{kind} formulations built: {names}{extra}")
    if kind == "shell":
        _check_shell_section(scene, pid, sec)
    _hourglass(scene, pid)


def _formulation(scene, sec, kind):
    """The element formulation: a shell's ELFORM 0 is *CONTROL_SHELL THEORY (LS-DYNA
    manual, *SECTION_SHELL: "EQ.0: default = 2"), a solid's 0 is 1."""
    if kind == "solid":
        return sec.elform or 1
    if sec.elform == 0:
        ctl = scene.shell_control
        return ctl.theory if ctl is not None and ctl.theory else 2
    return sec.elform


def _check_shell_section(scene, pid, sec):
    if _thickness(sec)[0] <= 0:
        raise field_error(sec, "t1", f"{_part_name(scene, pid)}: T1 {sec.t1}: a shell needs "
                          "a positive thickness")
    nip = int(sec.nip) if sec.nip else 2
    if not 1 <= nip <= 10:
        raise field_error(sec, "nip", f"{_part_name(scene, pid)}: NIP {sec.nip}: Gauss "
                          "integration through the thickness takes 1 to 10 points")
    ctl = scene.shell_control
    els = scene.shell_elements
    tri = els.n[els.pid == pid]
    if ctl is not None and ctl.esort and np.any(tri[:, 2] == tri[:, 3]):
        raise field_error(ctl, "esort", f"{_part_name(scene, pid)} has triangles: ESORT "
                          f"{ctl.esort} (C0 triangles) is not built; they run as degenerate "
                          "quadrilaterals (ESORT 0)")


def _thickness(sec):
    """T1-T4; a blank T2-T4 takes T1 (LS-DYNA manual, *SECTION_SHELL)."""
    t = np.array([sec.t1, sec.t2, sec.t3, sec.t4], dtype=float)
    t[1:][t[1:] == 0] = t[0]
    return t


def _hourglass(scene, pid):
    """(IHQ, QM) of the part: its HGID's *HOURGLASS, whose IHQ 0 and QM 0 take
    *CONTROL_HOURGLASS's IHQ and QH, and those LS-DYNA's 1 and 0.1 by default (LS-DYNA
    manual, *HOURGLASS and *CONTROL_HOURGLASS)."""
    part = scene.parts[pid]
    ctl = scene.hourglass_control
    ihq, qm = (ctl.ihq or 1, ctl.qh or 0.1) if ctl is not None else (1, 0.1)
    src, name = ctl, "ihq"
    if part.hgid:
        hg = scene.hourglasses.get(part.hgid)
        if hg is None:
            raise field_error(part, "hgid", f"{_part_name(scene, pid)}: HGID {part.hgid} "
                              "names no *HOURGLASS")
        if hg.ihq:
            ihq, src = hg.ihq, hg
        qm = hg.qm or qm
    if ihq not in HOURGLASS_TYPES:
        raise field_error(src, name, f"{_part_name(scene, pid)}: hourglass IHQ {ihq} is not "
                          "built; built: 1-3 (viscous), 4-5 (stiffness)")
    return int(ihq), float(qm)


# ------------------------------------------------------------ nodes, elements

def _node_ids(scene, pids):
    used = [els.n[np.isin(els.pid, pids)].ravel()
            for els in (scene.shell_elements, scene.solid_elements)]
    ids = np.unique(np.concatenate(used)).astype(np.int64)
    missing = ids[~np.isin(ids, scene.nodes.nid)]
    if missing.size:
        raise InputError(f"node {missing[0]} of a deformable part's element is not defined "
                         "by *NODE", keyword="NODE")
    return ids


def rows_of(node_ids, wanted):
    """(rows of the ids of ``wanted`` that are among the sorted ``node_ids``, the mask of
    ``wanted`` they come from)."""
    wanted = np.asarray(wanted, dtype=np.int64).ravel()
    if node_ids.size == 0:
        return np.zeros(0, np.int64), np.zeros(wanted.size, bool)
    pos = np.minimum(np.searchsorted(node_ids, wanted), node_ids.size - 1)
    ok = node_ids[pos] == wanted
    return pos[ok], ok


def _shell_block(scene, pid, node_ids):
    part = scene.parts[pid]
    sec, mat = scene.structure_sections[part.secid], scene.materials[part.mid]
    els = scene.shell_elements
    sel = els.pid == pid
    conn = np.searchsorted(node_ids, els.n[sel])
    ihq, qm = _hourglass(scene, pid)
    ctl = scene.shell_control
    kind = _SHELL_SETS[_formulation(scene, sec, "shell")]
    s = kind.build(conn, np.tile(_thickness(sec), (conn.shape[0], 1)),
                             [shell_material(scene, mat)], nip=int(sec.nip) or 2,
                             shrf=sec.shrf, ihq=ihq, qm=qm,
                             istupd=ctl.istupd if ctl is not None else 0)
    return ElementBlock("shell", s, els.eid[sel], els.pid[sel])


def _solid_block(scene, pids, node_ids):
    els = scene.solid_elements
    sel = np.isin(els.pid, pids)
    pid_of = els.pid[sel]
    rows, forms, hg, tab_a, tab_b, tab_x, tab_y = [], [], [], [], [], [], []
    at = 0
    for pid in pids:
        part = scene.parts[pid]
        row, table = solid_material(scene, scene.materials[part.mid])
        rows.append(row)
        forms.append(_formulation(scene, scene.structure_sections[part.secid], "solid"))
        hg.append(_hourglass(scene, pid))
        if table is None:
            tab_a.append(-1)
            tab_b.append(-1)
        else:
            tab_a.append(at)
            at += len(table[0])
            tab_b.append(at)
            tab_x += list(table[0])
            tab_y += list(table[1])
    k = np.searchsorted(pids, pid_of)
    hg = np.array(hg, dtype=float).reshape(-1, 2)
    bv = scene.bulk_viscosity
    h = hexa.HexSet.build(np.searchsorted(node_ids, els.n[sel]), np.array(forms)[k],
                          np.array(rows)[k], np.array(tab_a)[k], np.array(tab_b)[k],
                          tab_x or None, tab_y or None, hg[k, 0].astype(np.int64), hg[k, 1],
                          bv.q1, bv.q2)
    return ElementBlock("solid", h, els.eid[sel], pid_of)


# ------------------------------------------------------------ materials

def yield_curve(scene, mat):
    """*MAT_024's curve of effective plastic strain -> yield stress: LCSS, else the points
    EPS1-8 / ES1-8 it gives, else None (SIGY + E_p eps_p; LS-DYNA manual, *MAT_024)."""
    if mat.lcss:
        c = scene.curves[mat.lcss]
        return np.asarray(c.abscissa(), float), np.asarray(c.ordinate(), float)
    used = np.flatnonzero((mat.es != 0) | (mat.eps != 0))
    if used.size:
        k = used[-1] + 1
        return np.asarray(mat.eps[:k], float), np.asarray(mat.es[:k], float)
    return None


def _fail(mat):
    """The failure plastic strain, 0 for none: FS of *MAT_003, FAIL of *MAT_024."""
    if isinstance(mat, MatPlasticKinematic):
        return max(mat.fs, 0.0)
    if isinstance(mat, MatPiecewiseLinearPlasticity) and 0 < mat.fail < NEVER:
        return mat.fail
    return 0.0


def shell_material(scene, mat):
    """The shell kernel's material of a *MAT_001, *MAT_003 or *MAT_024 record."""
    if isinstance(mat, MatElastic):
        return shell.elastic(mat.e, mat.pr, mat.ro)
    if isinstance(mat, MatPlasticKinematic):
        return shell.plastic_kinematic(mat.e, mat.pr, mat.ro, mat.sigy, mat.etan, mat.beta,
                                       mat.src, mat.srp, _fail(mat))
    return shell.piecewise_linear(mat.e, mat.pr, mat.ro, mat.sigy, mat.etan,
                                  yield_curve(scene, mat), mat.c, mat.p, _fail(mat))


def solid_material(scene, mat):
    """(the hexahedron's material row, its hardening table (eps_p, yield) or None)."""
    fs = _fail(mat) or np.inf
    if isinstance(mat, MatElastic):
        return hexa.material_row(mat.ro, mat.e, mat.pr), None
    if isinstance(mat, MatPlasticKinematic):
        xs, ys, kin = hexa.bilinear_table(mat.e, mat.sigy, mat.etan, mat.beta)
        src, srp = (mat.src, mat.srp) if mat.src > 0 and mat.srp > 0 else (0.0, 1.0)
        return hexa.material_row(mat.ro, mat.e, mat.pr, kin, src, srp, fs), (xs, ys)
    curve = yield_curve(scene, mat)
    if curve is None:
        xs, ys, _ = hexa.bilinear_table(mat.e, mat.sigy, mat.etan, 1.0)
        curve = (xs, ys)
    src, srp = (mat.c, mat.p) if mat.c > 0 and mat.p > 0 else (0.0, 1.0)
    return hexa.material_row(mat.ro, mat.e, mat.pr, 0.0, src, srp, fs), curve


# ------------------------------------------------------------ constraints, loads

def spc_free(scene, node_ids):
    """(nodes, 6) the freedoms *BOUNDARY_SPC_NODE / _SET leave free: DOFX..DOFRZ 1 fixes
    one (LS-DYNA manual, *BOUNDARY_SPC; CID 0, the global axes, only)."""
    free = np.ones((node_ids.size, 6), dtype=np.bool_)
    recs = [(s, [s.nid]) for s in scene.spc_nodes]
    recs += [(s, scene.node_set(s.nsid)) for s in scene.spc_sets]
    for spc, ids in recs:
        rows, _ = rows_of(node_ids, ids)
        if rows.size and spc.cid:
            raise field_error(spc, "cid", f"CID {spc.cid}: constraints in a local system "
                              "are not built for the nodes of deformable parts")
        dof = np.array([spc.dofx, spc.dofy, spc.dofz, spc.dofrx, spc.dofry, spc.dofrz]) != 0
        free[rows] &= ~dof
    return free


def _part_nodes(scene, pids, node_ids):
    """The rows of the nodes of the parts' elements."""
    ids = [els.n[np.isin(els.pid, pids)].ravel()
           for els in (scene.shell_elements, scene.solid_elements)]
    return np.unique(rows_of(node_ids, np.concatenate(ids))[0])


def _selected(scene, node_ids, x0, iv):
    """The rows *INITIAL_VELOCITY sets: its node set (0: every node) within its box."""
    sel = np.zeros(node_ids.size, dtype=bool)
    sel[rows_of(node_ids, scene.node_set(iv.nsid))[0] if iv.nsid else slice(None)] = True
    if iv.boxid:
        sel &= scene.boxes[iv.boxid].contains(x0)
    return sel


def initial_velocities(scene, node_ids, x0):
    """(v, w) of the nodes: *INITIAL_VELOCITY in deck order, *INITIAL_VELOCITY_GENERATION,
    then *INITIAL_VELOCITY_NODE, the most specific last (as the particles' set-up orders
    them). A generation's rotation gives every node the rigid body's angular velocity
    OMEGA n besides OMEGA n x (x - c) (LS-DYNA manual, *INITIAL_VELOCITY_GENERATION)."""
    n = node_ids.size
    v, w = np.zeros((n, 3)), np.zeros((n, 3))
    for iv in scene.initial_velocities:
        sel = _selected(scene, node_ids, x0, iv)
        if iv.nsidex:
            ex = np.zeros(n, dtype=bool)
            ex[rows_of(node_ids, scene.node_set(iv.nsidex))[0]] = True
            ex &= sel
            v[ex], w[ex] = (iv.vxe, iv.vye, iv.vze), (iv.vxre, iv.vyre, iv.vzre)
            sel &= ~ex
        v[sel], w[sel] = (iv.vx, iv.vy, iv.vz), (iv.vxr, iv.vyr, iv.vzr)
    for g in scene.velocity_generations:
        if g.id == 0:
            rows = np.arange(n)
        elif g.styp == 3:
            rows = rows_of(node_ids, scene.node_set(g.id))[0]
        else:
            rows = _part_nodes(scene, scene.part_set(g.id) if g.styp == 1 else [g.id],
                               node_ids)
        v[rows] = g.velocity(x0[rows])
        axis = np.array([g.nx, g.ny, g.nz], dtype=float)
        if g.omega and np.linalg.norm(axis) > 0:
            w[rows] = g.omega * axis / np.linalg.norm(axis)
    ivn = scene.initial_velocity_nodes
    if ivn.nid.size:
        rows, ok = rows_of(node_ids, ivn.nid)
        v[rows], w[rows] = ivn.v[ok], ivn.vr[ok]
    return v, w


def body_loads(scene, node_ids):
    """(the *LOAD_BODY_X/Y/Z accelerations, the mask of the nodes they act on:
    *LOAD_BODY_PARTS' parts, else every node)."""
    loads = []
    for lb in scene.body_loads:
        if lb.cid:
            raise field_error(lb, "cid", f"CID {lb.cid}: body loads in a local system are "
                              "not built")
        loads.append(BodyLoad(lb.dof, lb.sf, load_curve(scene, lb.lcid)))
    loaded = np.ones(node_ids.size, dtype=bool)
    if scene.body_load_parts:
        loaded[:] = False
        loaded[_part_nodes(scene, scene.part_set(scene.body_load_parts), node_ids)] = True
    return loads, loaded


# ------------------------------------------------------------ nodal and pressure loads

# LS-DYNA's *LOAD_NODE DOF -> the freedom of loads.Loads (0-2 force, 3-5 moment)
LOAD_FREEDOM = {1: 0, 2: 1, 3: 2, 5: 3, 6: 4, 7: 5}
NOT_FE = ("is not a node of a deformable part's elements (shells or solids): nodal and "
          "pressure loads act on those only")


def structure_loads(scene, node_ids, blocks):
    """The loads.Loads of the scene's *LOAD_NODE, *LOAD_SEGMENT(_SET) and *LOAD_SHELL cards
    (None when it has none); each node they name must be a deformable part's."""
    if not scene.structure_loads():
        return None
    curves, index = [], {}

    def curve_of(lcid):
        if lcid not in index:
            index[lcid] = len(curves)
            curves.append(load_curve(scene, lcid))
        return index[lcid]

    shell_rows = np.zeros(node_ids.size, dtype=bool)
    for b in blocks:
        if b.kind == "shell":
            shell_rows[np.unique(b.elements.conn)] = True
    rows, dof, sf, cv, nsrc = [], [], [], [], []
    for ld in scene.node_loads:
        r = _node_load_rows(scene, ld, node_ids, shell_rows)
        rows.append(r)
        dof += [LOAD_FREEDOM[ld.dof]] * r.size
        sf += [ld.sf] * r.size
        cv += [curve_of(ld.lcid)] * r.size
        nsrc += [(ld, load_target(ld))] * r.size
    conn, ssf, scv, ssrc, shells = [], [], [], [], []
    for ld, ids, eids in _segment_cards(scene):
        c = _segment_rows(ld, ids, node_ids)
        if eids is not None:
            shells += _shell_rows(blocks, eids, len(ssf))
        conn.append(c)
        ssf += [ld.sf] * len(c)
        scv += [curve_of(ld.lcid)] * len(c)
        ssrc += [(ld, load_target(ld))] * len(c)
    conn = np.concatenate(conn) if conn else np.zeros((0, 4), np.int64)
    out = Loads(np.concatenate(rows) if rows else [], dof, sf, cv, conn,
                conn[:, 3] == conn[:, 2], ssf, scv, curves, nsrc, ssrc)
    out.shells = shells
    return out


def _shell_rows(blocks, eids, first):
    """(segment indices, the block's shell set, its element rows) of the shells ``eids``,
    their segments numbered from ``first``: a *LOAD_SHELL's pressure ends with its shell
    (loads.Loads.pressures)."""
    out = []
    seg = first + np.arange(len(eids))
    for b in blocks:
        if b.kind != "shell":
            continue
        hit = np.flatnonzero(np.isin(eids, b.eid))
        if hit.size:
            order = np.argsort(b.eid)
            rows = order[np.searchsorted(b.eid, eids[hit], sorter=order)]
            out.append((seg[hit], b.elements, rows))
    return out


def _node_load_rows(scene, ld, node_ids, shell_rows):
    """The node rows of a *LOAD_NODE card: FE nodes, shell nodes for a moment."""
    field = load_target(ld)
    ids = scene.node_set(ld.nsid) if ld.by_set else np.array([ld.nid], dtype=np.int64)
    rows, ok = rows_of(node_ids, ids)
    if not ok.all():
        raise field_error(ld, field, f"node {int(ids[~ok][0])} {NOT_FE}")
    if ld.dof in (5, 6, 7) and not shell_rows[rows].all():
        bad = int(node_ids[rows[~shell_rows[rows]][0]])
        raise field_error(ld, "dof", f"DOF {ld.dof}: a moment on node {bad}, which no shell "
                          "holds: a solid element's node has no rotation to take it")
    return rows


def _segment_cards(scene):
    """(card, node ids (k, 4), shell ids or None) of each pressure card: *LOAD_SEGMENT's
    N1-N4, a *SET_SEGMENT's segments, the shells' nodes in the element's order."""
    out = [(ld, np.array([[ld.n1, ld.n2, ld.n3, ld.n4]], dtype=np.int64), None)
           for ld in scene.segment_loads]
    out += [(ld, scene.segment_sets[ld.ssid].n, None) for ld in scene.segment_set_loads]
    els = scene.shell_elements
    deformable = scene.deformable_parts()
    for ld in scene.shell_loads:
        eids = scene.shell_set(ld.esid) if ld.by_set else np.array([ld.eid], dtype=np.int64)
        sel = np.flatnonzero(np.isin(els.eid, eids))
        missing = np.setdiff1d(eids, els.eid[sel])
        if missing.size:
            raise field_error(ld, load_target(ld), f"shell {int(missing[0])} is not "
                              "defined by *ELEMENT_SHELL")
        rigid = sel[~np.isin(els.pid[sel], deformable)]
        if rigid.size:
            raise field_error(ld, load_target(ld), f"shell {int(els.eid[rigid[0]])} is of "
                              f"rigid part {int(els.pid[rigid[0]])}: pressure loads act on "
                              "deformable parts only")
        out.append((ld, els.n[sel], els.eid[sel]))
    return out


def _segment_rows(ld, ids, node_ids):
    """The node rows (k, 4) of a card's segments: N4 0 is N3 (a triangle); three nodes at
    least, each an FE node."""
    ids = np.array(ids, dtype=np.int64).reshape(-1, 4)
    ids[ids[:, 3] == 0, 3] = ids[ids[:, 3] == 0, 2]
    if np.any(ids[:, 2] == 0):
        raise field_error(ld, load_target(ld), "a pressure segment needs three or four "
                          "nodes (N3 is 0: a line segment of a 2D scene takes no pressure "
                          "load)")
    rows, ok = rows_of(node_ids, ids)
    if not ok.all():
        bad = int(np.flatnonzero(~ok)[0])
        # *LOAD_SEGMENT's own N1-N4 field, else the set or shell field that names it
        field = f"n{bad % 4 + 1}" if isinstance(ld, LoadSegment) else load_target(ld)
        where = f"set {ld.ssid}, segment {bad // 4 + 1}: " \
            if isinstance(ld, LoadSegmentSet) else ""
        raise field_error(ld, field, f"{where}node {int(ids.ravel()[bad])} {NOT_FE}")
    return rows.reshape(-1, 4)
