"""Cross-reference and value checks on a Scene; each failure is one InputError."""

from __future__ import annotations

import os

import numpy as np

from . import keywords as k
from .errors import InputError, InputErrors
from .keywords import KEYWORD_OF, field_error, keyword_name
from .scene import Scene
from .support import LOCAL_WHY, local_system, unsupported

# the least a particle costs in a run: its state, its share of the neighbour list
BYTES_PER_PARTICLE = 1024


def memory_bytes() -> int:
    """Physical memory, or the process's address-space limit where that is lower."""
    try:
        have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        have = 0
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY and soft > 0:
            have = min(have, soft) if have else soft
    except (ImportError, ValueError, OSError):
        pass
    return have


class _Checker:
    def __init__(self, scene: Scene, for_run: bool):
        self.s = scene
        self.for_run = for_run
        self.start = scene.loc if scene.loc[0] else (scene.source, 1)

    def ref(self, obj, field, value, table, what, zero_ok=True, kind=None):
        if value == 0 and zero_ok:
            return
        if kind and (kind, value) in self.s.unmodelled_ids:
            return  # defined by a keyword that is not modelled: listed with the others
        if value not in table:
            raise field_error(obj, field, f"{field.upper()} {value} does not name any {what}")

    def run(self):
        s = self.s
        self.controls()
        self.sections()
        self.materials()
        self.parts()
        self.mesh_boxes()  # before anything lists the boxes' particles
        self.tables()
        self.curves_boxes()
        self.sets()
        self.loads_boundaries()
        self.structures()
        self.histories()
        return s

    def histories(self):
        """*DATABASE_HISTORY_*: each id names a node (an SPH particle for _SPH) or a node
        set that exists."""
        s = self.s
        for xyz, file, line in s.probes:
            if s.sph.idim != 3 and xyz[2] != 0.0:
                raise InputError(f"probe {xyz[0]:g}, {xyz[1]:g}, {xyz[2]:g}: a 2D deck (IDIM "
                                 f"{s.sph.idim}) lies in the x-y plane, so z must be 0",
                                 file=file, line=line)
        if not s.history_requests:
            return
        sph_ids = np.unique(np.concatenate([np.asarray(s.sph_elements.nid, dtype=np.int64)]
                                           + [np.asarray(m, dtype=np.int64)
                                              for m in s.mesh_box_nids()]))
        every = s.all_node_ids()
        for hr in s.history_requests:
            for k, i in enumerate(hr.ids):
                loc = (hr.loc[0], int(hr.id_line[k])) if len(hr.id_line) else hr.loc
                field = f"id{k % 8 + 1}"
                if hr.sets:
                    if int(i) not in s.node_sets:
                        raise field_error(hr, field, f"{int(i)} does not name any *SET_NODE",
                                          loc=loc)
                    ids = s.node_set(int(i))
                else:
                    ids = np.array([i])
                known = sph_ids if hr.kind == "sph" else every
                missing = np.setdiff1d(ids, known)
                if missing.size:
                    what = "SPH particle" if hr.kind == "sph" else "node"
                    msg = (f"node set {int(i)} holds node {int(missing[0])}, which is not "
                           f"{'an' if hr.kind == 'sph' else 'a'} {what}") if hr.sets else \
                        f"{field.upper()} {int(i)} does not name any {what}"
                    raise field_error(hr, field, msg, loc=loc)

    def structures(self):
        """Rigid parts: their elements name existing nodes and parts of their own kind of
        section; SPH particles do not sit on structure parts; contacts name what exists."""
        s = self.s
        node_ids = np.unique(s.nodes.nid)
        for els, section in ((s.shell_elements, k.SectionShell),
                             (s.solid_elements, k.SectionSolid)):
            if not len(els):
                continue
            self._dupes(els, els.eid, "element id")
            element = KEYWORD_OF[type(els)]
            for i, pid in enumerate(els.pid):
                part = s.parts.get(int(pid))
                sec = s.structure_sections.get(part.secid) if part is not None else None
                if part is None or type(sec) is not section:
                    raise InputError(f"element {int(els.eid[i])} names part {int(pid)}, which "
                                     f"is not a part with a *{KEYWORD_OF[section]}",
                                     file=els.where(i)[0], line=els.where(i)[1],
                                     keyword=element)
            used = np.unique(els.n)
            missing = np.setdiff1d(used, node_ids)
            if missing.size:
                row = int(np.flatnonzero(np.isin(els.n, missing).any(axis=1))[0])
                raise InputError(f"element {int(els.eid[row])}: node {int(missing[0])} is not "
                                 "defined by *NODE", file=els.where(row)[0],
                                 line=els.where(row)[1], keyword=element)
        structure = set(s.structure_parts())
        if len(s.sph_elements):
            bad = np.isin(s.sph_elements.pid, list(structure))
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InputError(f"SPH particle {int(s.sph_elements.nid[i])} is in part "
                                 f"{int(s.sph_elements.pid[i])}, which has a shell or solid "
                                 "section", file=s.sph_elements.where(i)[0],
                                 line=s.sph_elements.where(i)[1],
                                 keyword=KEYWORD_OF[k.SphElements])
        for c in s.contacts:
            for fld, sid, styp in (("ssid", c.ssid, c.sstyp), ("msid", c.msid, c.mstyp)):
                if styp == 2 and sid != 0:
                    self.ref(c, fld, sid, s.part_sets, "*SET_PART")
                elif styp == 3:
                    self.ref(c, fld, sid, s.parts, "*PART", zero_ok=False, kind="parts")
                elif styp == 4 and fld == "ssid":
                    self.ref(c, fld, sid, s.node_sets, "*SET_NODE", zero_ok=False)
                elif styp == 0 and fld == "msid":
                    self.ref(c, fld, sid, s.segment_sets, "*SET_SEGMENT", zero_ok=False)
        for ss in s.segment_sets.values():
            bad = ~np.isin(ss.n[:, :2], node_ids).all(axis=1) | (
                (ss.n[:, 2:] != 0) & ~np.isin(ss.n[:, 2:], node_ids)).any(axis=1)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InputError(f"set {ss.sid}: segment {i + 1} names a node that *NODE does "
                                 "not define", file=ss.loc[0], line=int(ss.member_line[i]),
                                 keyword=keyword_name(ss))
        for rb in s.rigid_merges:
            for fld in ("pidm", "pids"):
                pid = getattr(rb, fld)
                self.ref(rb, fld, pid, s.parts, "*PART", zero_ok=False, kind="parts")
                if pid in s.parts and pid not in structure:
                    raise field_error(rb, fld, f"part {pid} is not a rigid part (shell or solid "
                                      "elements with *MAT_RIGID)")
            if rb.pidm == rb.pids:
                raise field_error(rb, "pids", f"part {rb.pids} cannot join itself")
        for xn in s.extra_nodes:
            self.ref(xn, "pid", xn.pid, s.parts, "*PART", zero_ok=False, kind="parts")
            if xn.nsid:
                self.ref(xn, "nsid", xn.nsid, s.node_sets, "*SET_NODE", zero_ok=False)
            elif xn.nid not in set(node_ids.tolist()):
                raise field_error(xn, "nid", f"NID {xn.nid} is not defined by *NODE")
        for part in s.parts.values():
            if part.inertia and part.nodeid:
                if part.nodeid not in set(node_ids.tolist()):
                    raise field_error(part, "nodeid",
                                      f"NODEID {part.nodeid} is not defined by *NODE")
        for pm in s.prescribed_motions:
            self.ref(pm, "pid", pm.pid, s.parts, "*PART", zero_ok=False, kind="parts")
            if pm.pid in s.parts and pm.pid not in structure:
                raise field_error(pm, "pid", f"part {pm.pid} is not a rigid part (shell or solid "
                                  "elements with *MAT_RIGID)")
            if pm.vad in (0, 1, 2):
                self.ref(pm, "lcid", pm.lcid, s.curves, "*DEFINE_CURVE", zero_ok=False)

    def controls(self):
        s = self.s
        sph = s.sph
        if sph.idim not in (2, -2, 3):
            raise field_error(sph, "idim", f"IDIM {sph.idim}: must be 3 (3D), 2 (plane strain) "
                              "or -2 (axisymmetric)")
        if sph.ncbs < 1:
            raise field_error(sph, "ncbs", f"NCBS {sph.ncbs} must be >= 1")
        self.ref(sph, "boxid", sph.boxid, s.boxes, "*DEFINE_BOX")
        ts = s.timestep
        if ts.tssfac < 0:
            # a negative TSSFAC is the id of a curve of the factor against time (LS-DYNA
            # manual, *CONTROL_TIMESTEP): -0.9 is no id, and its sign is not a typo to mend
            if ts.tssfac != int(ts.tssfac):
                raise field_error(ts, "tssfac", f"TSSFAC {ts.tssfac:g}: a negative TSSFAC "
                                  "names a *DEFINE_CURVE of the factor against time (its id "
                                  "is -TSSFAC), so it must be a whole number; a factor is "
                                  "positive")
            self.ref(ts, "tssfac", int(-ts.tssfac), s.curves, "*DEFINE_CURVE (negative TSSFAC)")
        self.ref(ts, "lctm", ts.lctm, s.curves, "*DEFINE_CURVE")
        bv = s.bulk_viscosity
        if bv.q1 < 0 or bv.q2 < 0:
            raise field_error(bv, "q1" if bv.q1 < 0 else "q2",
                              "viscosity coefficients must be >= 0")
        if s.termination is not None:
            t = s.termination
            if t.endtim < 0:
                raise field_error(t, "endtim", f"ENDTIM {t.endtim} is negative")
        if s.d3plot is not None:
            d = s.d3plot
            self.ref(d, "lcdt", d.lcdt, s.curves, "*DEFINE_CURVE")
            self.ref(d, "psetid", d.psetid, s.part_sets, "*SET_PART")
            if d.dt < 0:
                raise field_error(d, "dt", f"DT {d.dt} is negative")
        if s.glstat is not None and s.glstat.dt < 0:
            raise field_error(s.glstat, "dt", f"DT {s.glstat.dt} is negative")

    def sections(self):
        for sec in self.s.sections.values():
            if sec.cslh < 1.0:
                raise field_error(sec, "cslh", f"CSLH {sec.cslh} is below 1.0")
            if sec.hmin <= 0:
                raise field_error(sec, "hmin", f"HMIN {sec.hmin} must be > 0")
            if sec.hmax < sec.hmin:
                raise field_error(sec, "hmax", f"HMAX {sec.hmax} is smaller than HMIN {sec.hmin}")
            if sec.sphini < 0:
                raise field_error(sec, "sphini", f"SPHINI {sec.sphini} is negative")
            if sec.sphkern not in (0, 1, 2, 3):
                raise field_error(sec, "sphkern", f"SPHKERN {sec.sphkern}: expected 0, 1, 2 or 3")
            if sec.sphkern in (2, 3) and self.s.sph.idim != 3:
                raise field_error(sec, "sphkern", f"SPHKERN {sec.sphkern} is a 3D-only kernel "
                                  "(LS-DYNA's restriction); use 0 or 1 with IDIM 2")

    def materials(self):
        for mat in self.s.materials.values():
            if not mat.ro > 0:
                raise field_error(mat, "ro", f"density RO {mat.ro} must be > 0")
            if isinstance(mat, (k.MatElastic, k.MatPlasticKinematic,
                                k.MatPiecewiseLinearPlasticity)):
                if not mat.e > 0:
                    raise field_error(mat, "e", f"Young's modulus E {mat.e:g} must be > 0")
                if not -1.0 < mat.pr < 0.5:
                    raise field_error(mat, "pr", f"Poisson's ratio PR {mat.pr:g} must lie in "
                                      "(-1, 0.5)")
            if isinstance(mat, k.MatJohnsonCook):
                for name in ("a", "b", "n", "c", "m", "cp"):
                    if getattr(mat, name) < 0:
                        raise field_error(mat, name, f"{name.upper()} must be >= 0")
                if not mat.a > 0:
                    raise field_error(mat, "a", f"yield stress A {mat.a:g} must be > 0")
                if mat.m > 0 and not mat.tm > mat.tr:
                    raise field_error(mat, "tm", "thermal softening (M > 0) needs TM > TR")
                if mat.m > 0 and not mat.cp > 0:
                    raise field_error(mat, "cp", "thermal softening (M > 0) needs CP > 0 for the "
                                      "adiabatic temperature")
                if mat.spall not in (1.0, 2.0, 3.0):
                    raise field_error(mat, "spall", f"SPALL {mat.spall:g}: expected 1, 2 or 3")
            if isinstance(mat, (k.MatIsotropicElasticPlastic, k.MatElasticPlasticHydro,
                                k.MatJohnsonCook)):
                if not mat.g > 0:
                    raise field_error(mat, "g", f"shear modulus G {mat.g:g} must be > 0")
            if isinstance(mat, k.MatIsotropicElasticPlastic):
                if not mat.bulk > 0:
                    raise field_error(mat, "bulk", f"bulk modulus BULK {mat.bulk:g} must be > 0")
                if not mat.sigy > 0 or mat.etan < 0:
                    raise field_error(mat, "sigy" if not mat.sigy > 0 else "etan",
                                      "SIGY must be > 0 and ETAN >= 0")
            if isinstance(mat, (k.MatPiecewiseLinearPlasticity, k.MatElasticPlasticHydro)):
                self._yield_table(mat)
            if isinstance(mat, k.MatPiecewiseLinearPlasticity):
                self.ref(mat, "lcss", mat.lcss, self.s.curves, "*DEFINE_CURVE")
                if not 0 <= mat.etan < mat.e:
                    raise field_error(mat, "etan", f"tangent modulus ETAN {mat.etan:g} must lie "
                                      "in [0, E)")
            if isinstance(mat, k.MatPlasticKinematic):
                if not mat.sigy > 0:
                    raise field_error(mat, "sigy", f"yield stress SIGY {mat.sigy:g} must be > 0")
                if not 0 <= mat.etan < mat.e:
                    raise field_error(mat, "etan", f"tangent modulus ETAN {mat.etan:g} must lie "
                                      "in [0, E)")
                if not 0 <= mat.beta <= 1:
                    raise field_error(mat, "beta", f"BETA {mat.beta:g} must lie in [0, 1]")
                if mat.src < 0 or mat.srp < 0:
                    raise field_error(mat, "src" if mat.src < 0 else "srp", "SRC and SRP must be "
                                      ">= 0")
        for eos in self.s.eos.values():
            if hasattr(eos, "v0") and not eos.v0 > 0:
                raise field_error(eos, "v0", f"V0 {eos.v0} must be > 0")
            if isinstance(eos, k.EosMurnaghan) and not eos.k0 > 0:
                raise field_error(eos, "k0", f"K0 {eos.k0} must be > 0")
            if isinstance(eos, k.EosIdealGas) and not 0 < eos.cv0 < eos.cp0:
                raise field_error(eos, "cp0", f"CV0 {eos.cv0:g} and CP0 {eos.cp0:g}: an ideal gas "
                                  "needs 0 < CV0 < CP0")

    def _yield_table(self, mat):
        """The EPS/ES points of *MAT_010 and *MAT_024: plastic strain rising, stress > 0."""
        if getattr(mat, "lcss", 0):
            c = self.s.curves.get(mat.lcss)
            if c is not None:
                a, o = c.abscissa(), c.ordinate()
                if a.size < 2 or np.any(np.diff(a) <= 0) or np.any(o <= 0):
                    raise field_error(mat, "lcss", f"curve {mat.lcss} must give two or more "
                                      "plastic strains, rising, with yield stresses > 0")
            return
        used = np.flatnonzero((mat.es != 0) | (mat.eps != 0))
        if used.size == 0:
            if not mat.sigy > 0:
                raise field_error(mat, "sigy", "give SIGY > 0, LCSS or the EPS/ES yield table")
            return
        eps, es = mat.eps[: used[-1] + 1], mat.es[: used[-1] + 1]
        if eps.size < 2:
            raise field_error(mat, "eps2", "the EPS/ES yield table needs two points at least")
        if np.any(np.diff(eps) <= 0) or eps[0] < 0:
            raise field_error(mat, "eps1", "EPS values must start at >= 0 and rise")
        if np.any(es <= 0):
            raise field_error(mat, "es1", "ES (yield stress) values must be > 0")

    def parts(self):
        s = self.s
        for part in s.parts.values():
            if part.pid <= 0:
                raise field_error(part, "pid", f"PID {part.pid}: ids must be > 0")
            self.ref(part, "secid", part.secid, {**s.structure_sections, **s.sections},
                     "*SECTION_SPH, _SHELL or _SOLID", zero_ok=False, kind="sections")
            self.ref(part, "mid", part.mid, s.materials, "material (*MAT_...)", zero_ok=False,
                     kind="materials")
            self.ref(part, "eosid", part.eosid, s.eos, "*EOS_...", kind="eos")
            mat = s.materials.get(part.mid)
            if mat is None:
                continue
            if getattr(mat, "needs_eos", False) and part.eosid == 0:
                raise field_error(part, "eosid", f"part {part.pid} uses *{keyword_name(mat)} "
                                  f"(MID {part.mid}), which needs an equation of state: set EOSID")

    def _dupes(self, rows, ids, what):
        if len(ids) < 2:
            return
        order = np.argsort(ids, kind="stable")
        sorted_ids = ids[order]
        same = np.flatnonzero(sorted_ids[1:] == sorted_ids[:-1])
        if len(same):
            second = int(order[same[0] + 1])
            first = rows.where(int(order[same[0]]))
            raise field_error(rows, "nid", f"duplicate {what} {ids[second]} (first at "
                              f"{first[0]}:{first[1]})", loc=rows.where(second))

    def tables(self):
        s = self.s
        nodes, el = s.nodes, s.sph_elements
        for rows, what in ((nodes, "node"), (el, "SPH element")):
            bad = rows.nid <= 0
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise field_error(rows, "nid", f"{what} id {rows.nid[i]}: ids must be > 0",
                                  loc=rows.where(i))
        self._dupes(nodes, nodes.nid, "node id")
        self._dupes(el, el.nid, "SPH element id")
        if len(el):
            known = np.isin(el.nid, nodes.nid)
            if not known.all():
                i = int(np.flatnonzero(~known)[0])
                raise field_error(el, "nid", f"NID {el.nid[i]} is not defined by *NODE",
                                  loc=el.where(i))
            pids = np.array(sorted(s.parts), dtype=np.int64)
            known = np.isin(el.pid, pids)
            if not known.all():
                i = int(np.flatnonzero(~known)[0])
                raise field_error(el, "pid", f"PID {el.pid[i]} does not name any *PART",
                                  loc=el.where(i))
            zero = el.mass == 0
            if zero.any():
                i = int(np.flatnonzero(zero)[0])
                raise field_error(el, "mass", "MASS is 0: give a mass (> 0) or a volume (< 0)",
                                  loc=el.where(i))
            bad = ~np.isfinite(el.mass)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise field_error(el, "mass", "MASS is not finite", loc=el.where(i))
            if s.sph.idim != 3:
                order = np.argsort(nodes.nid)
                rows = order[np.searchsorted(nodes.nid, el.nid, sorter=order)]
                off = nodes.x[rows, 2] != 0
                if off.any():
                    i = int(rows[np.flatnonzero(off)[0]])
                    raise field_error(nodes, "z", f"node {nodes.nid[i]} has z = {nodes.x[i, 2]:g}: "
                                      f"a 2D deck (IDIM {s.sph.idim}) lies in the x-y plane, z = 0",
                                      loc=nodes.where(i))
        ivn = s.initial_velocity_nodes
        if len(ivn):
            known = np.isin(ivn.nid, s.all_node_ids())
            if not known.all():
                i = int(np.flatnonzero(~known)[0])
                raise field_error(ivn, "nid", f"NID {ivn.nid[i]} is not a node", loc=ivn.where(i))
            local = [int(i) for i in np.flatnonzero(ivn.icid != 0)
                     if local_system(int(ivn.icid[i]), s)]
            if local:
                raise field_error(ivn, "icid", LOCAL_WHY.format(f="ICID", v=ivn.icid[local[0]]),
                                  loc=ivn.where(local[0]))

    def mesh_boxes(self):
        s = self.s
        idim = s.sph.idim
        total = len(s.sph_elements)
        for box in s.mesh_boxes:
            if idim != 3 and box.zmin != 0:
                raise field_error(box, "zmin", f"ZMIN {box.zmin:g}: a 2D deck (IDIM {idim}) lies "
                                  "in the x-y plane, z = 0")
            self.ref(box, "ipid", box.ipid, s.parts, "*PART", zero_ok=False)
            counts = [("nx", box.nx), ("ny", box.ny)] + ([("nz", box.nz)] if idim == 3 else [])
            for name, n in counts:
                if n < 1:
                    raise field_error(box, name, f"{name.upper()} {n} must be >= 1")
            lens = [("xlen", box.xlen), ("ylen", box.ylen)] + \
                ([("zlen", box.zlen)] if idim == 3 else [])
            for name, v in lens:
                if not v > 0:
                    raise field_error(box, name, f"{name.upper()} {v} must be > 0")
                lo = getattr(box, name[0] + "min")
                with np.errstate(over="ignore"):
                    if not np.isfinite(np.float64(lo) + np.float64(v)):
                        raise field_error(box, name, f"{name.upper()} {v:g} from {lo:g} reaches "
                                          "past the largest double")
            total += box.count(idim)
            have = memory_bytes()
            if have and total * BYTES_PER_PARTICLE > have:
                raise field_error(box, "nx", f"{box.count(idim):.4g} particles ({total:.4g} "
                                  f"in all): more than this machine's {have / 2**30:.3g} GiB "
                                  f"can hold at about {BYTES_PER_PARTICLE} bytes each")

    def curves_boxes(self):
        for c in self.s.curves.values():
            a = c.abscissa()
            if np.any(np.diff(a) < 0):
                raise field_error(c, "a", "abscissa values must not decrease")
            if c.sfa < 0:
                raise field_error(c, "sfa", "SFA must be > 0")
        for b in self.s.boxes.values():
            for lo, hi in (("xmn", "xmx"), ("ymn", "ymx"), ("zmn", "zmx")):
                if getattr(b, hi) < getattr(b, lo):
                    raise field_error(b, hi, f"{hi.upper()} is smaller than {lo.upper()}")

    def sets(self):
        s = self.s
        if s.node_sets:
            all_nodes = s.all_node_ids()
            for ns in s.node_sets.values():
                self._members(ns, ns.nodes, all_nodes, "node", "a node")
        if s.shell_sets:
            eids = np.asarray(s.shell_elements.eid, dtype=np.int64)
            for ss in s.shell_sets.values():
                self._members(ss, ss.shells, eids, "shell", "a *ELEMENT_SHELL")
        if s.part_sets:
            pids = np.array(sorted(s.parts), dtype=np.int64)
            unmodelled = [i for kind, i in s.unmodelled_ids if kind == "parts"]
            pids = np.union1d(pids, np.array(unmodelled, dtype=np.int64))
            for ps in s.part_sets.values():
                self._members(ps, ps.parts, pids, "part", "a *PART")

    def _members(self, st, ids, known_ids, what, kind):
        """A listed id must exist (a _GENERATE range keeps only the ids that do)."""
        known = np.isin(ids, known_ids)
        if not known.all():
            i = int(np.flatnonzero(~known)[0])
            loc = (st.loc[0], int(st.member_line[i])) if len(st.member_line) else st.loc
            raise field_error(st, f"id{int(st.member_col[i]) + 1}" if len(st.member_col) else None,
                              f"set {st.sid} lists {what} {ids[i]}, which is not {kind}", loc=loc)

    def loads_boundaries(self):
        s = self.s
        flat = s.sph.idim != 3
        for lb in s.body_loads:
            self.ref(lb, "lcid", lb.lcid, s.curves, "*DEFINE_CURVE", zero_ok=False)
            if lb.dof == 2 and flat:
                raise field_error(lb, "lcid", "a 2D deck (IDIM 2) lies in the x-y plane: use "
                                  "*LOAD_BODY_Y for gravity")
            self.ref(lb, "lciddr", lb.lciddr, s.curves, "*DEFINE_CURVE")
        if s.body_load_parts is not None:
            if s.body_load_parts not in s.part_sets:
                raise InputError(f"PSID {s.body_load_parts} does not name any *SET_PART",
                                 file=self._loc_of_value()[0], line=self._loc_of_value()[1],
                                 keyword="LOAD_BODY_PARTS", field="psid")
        self.structure_loads()
        if s.damping is not None:
            self.ref(s.damping, "lcid", s.damping.lcid, s.curves, "*DEFINE_CURVE")
        for spc in s.spc_nodes:
            if spc.nid not in self._node_lookup():
                raise field_error(spc, "nid", f"NID {spc.nid} is not a node")
        for spc in s.spc_sets:
            self.ref(spc, "nsid", spc.nsid, s.node_sets, "*SET_NODE", zero_ok=False)
        for rw in s.rigidwalls:
            self.ref(rw, "nsid", rw.nsid, s.node_sets, "*SET_NODE")
            self.ref(rw, "nsidex", rw.nsidex, s.node_sets, "*SET_NODE")
            self.ref(rw, "boxid", rw.boxid, s.boxes, "*DEFINE_BOX")
            _plane(rw, ("xt", "yt", "zt"), ("xh", "yh", "zh"))
            if flat and rw.zh != rw.zt:
                raise field_error(rw, "zh",
                                  "in a 2D deck a wall's normal must lie in the x-y plane")
        for iv in s.initial_velocities:
            self.ref(iv, "nsid", iv.nsid, s.node_sets, "*SET_NODE")
            self.ref(iv, "nsidex", iv.nsidex, s.node_sets, "*SET_NODE")
            self.ref(iv, "boxid", iv.boxid, s.boxes, "*DEFINE_BOX")
        for g in s.velocity_generations:
            if g.styp not in (1, 2, 3):
                raise field_error(g, "styp", f"STYP {g.styp}: expected 1 (part set), 2 (part) or 3 "
                                  "(node set)")
            table, what = {1: (s.part_sets, "*SET_PART"), 2: (s.parts, "*PART"),
                           3: (s.node_sets, "*SET_NODE")}[g.styp]
            self.ref(g, "id", g.id, table, what)
        for sp in s.symmetry_planes:
            _plane(sp, ("vtx", "vty", "vtz"), ("vhx", "vhy", "vhz"))
            if flat and sp.vhz != sp.vtz:
                raise field_error(sp, "vhz", "in a 2D deck a plane's normal must lie in the x-y "
                                  "plane")

    def structure_loads(self):
        """*LOAD_NODE, *LOAD_SEGMENT(_SET), *LOAD_SHELL: their curves and sets exist (the
        nodes and shells they name are checked where the deformable parts are built)."""
        s = self.s
        for ld in s.structure_loads():
            self.ref(ld, "lcid", ld.lcid, s.curves, "*DEFINE_CURVE", zero_ok=False)
        nodes = set(s.all_node_ids().tolist()) if s.structure_loads() else set()
        for ld in s.node_loads:
            if ld.by_set:
                self.ref(ld, "nsid", ld.nsid, s.node_sets, "*SET_NODE", zero_ok=False)
            else:
                self.ref(ld, "nid", ld.nid, nodes, "node (*NODE)", zero_ok=False)
        for ld in s.segment_loads:
            for name in ("n1", "n2", "n3", "n4"):
                self.ref(ld, name, getattr(ld, name), nodes, "node (*NODE)",
                         zero_ok=name == "n4")
        for ld in s.segment_set_loads:
            self.ref(ld, "ssid", ld.ssid, s.segment_sets, "*SET_SEGMENT", zero_ok=False)
        shells = set(s.shell_elements.eid.tolist()) if s.shell_loads else set()
        for ld in s.shell_loads:
            if ld.by_set:
                self.ref(ld, "esid", ld.esid, s.shell_sets, "*SET_SHELL", zero_ok=False)
            else:
                self.ref(ld, "eid", ld.eid, shells, "*ELEMENT_SHELL", zero_ok=False)

    def _node_lookup(self):
        if not hasattr(self, "_nodeset"):
            self._nodeset = set(self.s.all_node_ids().tolist()) if self.s.spc_nodes else set()
        return self._nodeset

    def _loc_of_value(self):
        loc = self.s.body_load_parts_loc
        return loc if loc[0] else self.start

    def runnable(self):
        s = self.s
        t = s.termination
        if t is None:
            raise InputError("no *CONTROL_TERMINATION: a run needs an end time (ENDTIM)",
                             file=self.start[0], line=self.start[1],
                             keyword=KEYWORD_OF[k.ControlTermination], field="endtim")
        if t.endtim <= 0 and t.endcyc == 0:
            raise field_error(t, "endtim", "ENDTIM must be > 0 (or ENDCYC > 0) for a run")
        n = len(s.sph_elements) + sum(b.count(s.sph.idim) for b in s.mesh_boxes)
        if n == 0 and not s.deformable_parts():
            raise InputError("the deck has no SPH particles (*ELEMENT_SPH or "
                             "*DEFINE_SPH_MESH_BOX) and no deformable structure part",
                             file=self.start[0], line=self.start[1],
                             keyword=KEYWORD_OF[k.SphElements])


def _plane(rec, tail_names, head_names):
    """A plane's normal is head minus tail: it must be non-zero and computable."""
    tail = np.array([getattr(rec, n) for n in tail_names])
    head = np.array([getattr(rec, n) for n in head_names])
    with np.errstate(over="ignore", invalid="ignore"):
        length = float(np.linalg.norm(head - tail))
    if not np.isfinite(length):
        raise field_error(rec, head_names[0], "the plane's head and tail are too far apart for a "
                          "normal to be computed (coordinates near the largest double)")
    if length == 0:
        raise field_error(rec, head_names[0], "the plane normal (head minus tail) is zero")


def validate(scene: Scene, for_run: bool = False, collect: bool = False) -> Scene:
    """Raise InputError on the first problem; ``for_run`` adds what only a run needs.

    Then every keyword and field value the engine does not model (read but skipped by the
    reader, or listed in ``support.RULES``) is raised at once as one ``InputErrors``;
    the fields that run differently from LS-DYNA become warnings on the scene.
    ``collect``: keep them in ``scene.problems`` instead of raising (`sphdyna check` prints
    what it read, then the list).
    """
    checker = _Checker(scene, for_run)
    checker.run()
    scene.problems = list(scene.unmodelled) + unsupported(scene)
    if scene.problems:
        if not collect:
            raise InputErrors(scene.problems)
    elif for_run:
        checker.runnable()
    return scene
