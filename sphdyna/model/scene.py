"""The typed scene: everything a deck says, with defaults filled in."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .keywords import (
    KEYWORD_OF,
    ControlBulkViscosity, ControlEnergy, ControlSPH, ControlTermination, ControlTimestep,
    DampingGlobal, DatabaseBinaryD3plot, DatabaseGlstat, DefineBox, DefineCoordinateSystem, DefineCurve,
    DefineSphMeshBox, Eos, InitialVelocity, InitialVelocityGeneration,
    InitialVelocityNodes, LoadBody, LoadNode, LoadSegment, LoadSegmentSet, LoadShell,
    ShellSet,
    Material, Nodes, NodeSet, Part, PartSet, RigidwallPlanar, SectionSPH,
    SpcNode, SpcSet, SphElements, SymmetryPlane,
    ContactNodesToSurface, ControlContact, DatabaseAscii, DatabaseDump, HistoryRequest, ExtraNodes, PrescribedMotionRigid, SectionShell,
    RigidBodies, SegmentSet,
    SectionSolid,
    ShellElements, SolidElements,
    ControlHourglass, ControlShell, Hourglass, MatRigid,
)


@dataclass
class Particles:
    nid: np.ndarray   # int64[N]
    pid: np.ndarray   # int64[N]
    x: np.ndarray     # float64[N, 3]
    mass: np.ndarray  # float64[N]

    def __len__(self):
        return len(self.nid)


@dataclass(kw_only=True)
class Scene:
    title: str = ""
    source: str = ""
    deck_dir: str = "."
    termination: ControlTermination | None = None
    energy: ControlEnergy | None = None
    timestep: ControlTimestep = field(default_factory=ControlTimestep)
    sph: ControlSPH = field(default_factory=ControlSPH)
    bulk_viscosity: ControlBulkViscosity = field(default_factory=ControlBulkViscosity)
    sections: dict[int, SectionSPH] = field(default_factory=dict)
    parts: dict[int, Part] = field(default_factory=dict)
    materials: dict[int, Material] = field(default_factory=dict)
    eos: dict[int, Eos] = field(default_factory=dict)
    nodes: Nodes = field(default_factory=Nodes)
    sph_elements: SphElements = field(default_factory=SphElements)
    mesh_boxes: list[DefineSphMeshBox] = field(default_factory=list)
    curves: dict[int, DefineCurve] = field(default_factory=dict)
    boxes: dict[int, DefineBox] = field(default_factory=dict)
    coordinate_systems: dict[int, DefineCoordinateSystem] = field(default_factory=dict)
    body_loads: list[LoadBody] = field(default_factory=list)
    body_load_parts: int | None = None
    body_load_parts_loc: tuple[str, int] = ("", 0)
    damping: DampingGlobal | None = None
    symmetry_planes: list[SymmetryPlane] = field(default_factory=list)
    spc_nodes: list[SpcNode] = field(default_factory=list)
    spc_sets: list[SpcSet] = field(default_factory=list)
    node_sets: dict[int, NodeSet] = field(default_factory=dict)
    part_sets: dict[int, PartSet] = field(default_factory=dict)
    rigidwalls: list[RigidwallPlanar] = field(default_factory=list)
    initial_velocities: list[InitialVelocity] = field(default_factory=list)
    initial_velocity_nodes: InitialVelocityNodes = field(default_factory=InitialVelocityNodes)
    velocity_generations: list[InitialVelocityGeneration] = field(default_factory=list)
    # structures: the shell and solid sections, elements and contacts of rigid parts
    structure_sections: dict[int, SectionShell | SectionSolid] = field(default_factory=dict)
    shell_elements: ShellElements = field(default_factory=ShellElements)
    solid_elements: SolidElements = field(default_factory=SolidElements)
    contacts: list[ContactNodesToSurface] = field(default_factory=list)
    # element controls of deformable structure parts
    hourglasses: dict[int, Hourglass] = field(default_factory=dict)
    hourglass_control: ControlHourglass | None = None
    shell_control: ControlShell | None = None
    prescribed_motions: list[PrescribedMotionRigid] = field(default_factory=list)
    extra_nodes: list[ExtraNodes] = field(default_factory=list)
    segment_sets: dict[int, SegmentSet] = field(default_factory=dict)
    shell_sets: dict[int, ShellSet] = field(default_factory=dict)
    # loads on the nodes of deformable parts (engine/fe/loads.py)
    node_loads: list[LoadNode] = field(default_factory=list)
    segment_loads: list[LoadSegment] = field(default_factory=list)
    segment_set_loads: list[LoadSegmentSet] = field(default_factory=list)
    shell_loads: list[LoadShell] = field(default_factory=list)
    rigid_merges: list[RigidBodies] = field(default_factory=list)
    contact_control: ControlContact | None = None
    history_requests: list[HistoryRequest] = field(default_factory=list)
    nodout: DatabaseAscii | None = None
    sphout: DatabaseAscii | None = None
    matsum: DatabaseAscii | None = None
    d3dump: DatabaseDump | None = None
    runrsf: DatabaseDump | None = None
    rcforc: DatabaseAscii | None = None
    rbdout: DatabaseAscii | None = None
    rwforc: DatabaseAscii | None = None
    d3plot: DatabaseBinaryD3plot | None = None
    glstat: DatabaseGlstat | None = None
    parameters: dict[str, object] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    # keywords read and skipped: (spelled name, file, line, why)
    skipped: list[tuple] = field(default_factory=list)
    # what the deck asks for and sphdyna does not model: InputErrors, reported all at once
    unmodelled: list = field(default_factory=list)
    # ids defined by keywords that are not modelled: (kind, id) -> (spelled name, file, line),
    # kind "sections", "materials" or "eos", so a reference to them is not a dangling one
    unmodelled_ids: dict = field(default_factory=dict)
    # after validate(collect=True): every refusal found, unmodelled keywords first
    problems: list = field(default_factory=list)
    user_h: str | None = None
    # `$ sphdyna: artificial_stress = EPS`: Monaghan's cure of the tensile instability for
    # parts with strength (docs/theory.md); 0 = off
    artificial_stress: float = 0.0
    # pressure probes ('$ sphdyna: probe = x, y, z' or --probe): ((x, y, z), file, line)
    probes: list = field(default_factory=list)
    # every file the deck was read from: the deck, then its *INCLUDEs in the order read
    sources: list = field(default_factory=list)
    # where *TITLE and friends were written, for error messages about the deck as a whole
    loc: tuple[str, int] = ("", 0)

    def __post_init__(self):
        self._skip_unused_element_controls()

    def _skip_unused_element_controls(self):
        """Element controls change nothing where no part integrates elements: they join the
        reader's skipped keywords and its one warning that names them."""
        if self.deformable_parts():
            return
        recs = list(self.hourglasses.values()) + [
            r for r in (self.hourglass_control, self.shell_control) if r is not None]
        if not recs:
            return
        why = "element controls; no part here integrates elements (SPH particles have no " \
              "hourglass modes, rigid parts' elements are never integrated)"
        self.skipped = list(self.skipped) + [
            (r.keyword or KEYWORD_OF[type(r)], r.loc[0], r.loc[1], why) for r in recs]
        prefix = "skipped keywords that change nothing in this scene: "
        groups: dict[str, list[str]] = {}
        for name, file, line, reason in self.skipped:
            groups.setdefault(reason, []).append(f"*{name} ({file}:{line})")
        text = prefix + "; ".join(f"{', '.join(n)}: {w}" for w, n in groups.items())
        kept = [w for w in self.warnings if not w.startswith(prefix)]
        at = next((i for i, w in enumerate(self.warnings) if w.startswith(prefix)), len(kept))
        self.warnings = kept[:at] + [text] + kept[at:]

    # ------------------------------------------------------------ particles

    @property
    def idim(self) -> int:
        return self.sph.idim

    def part_mass_density(self, pid: int) -> float:
        """RO of the part's material (NaN where the material is not modelled)."""
        mat = self.materials.get(self.parts[pid].mid)
        return float(mat.ro) if mat is not None else float("nan")

    def _first_generated_nid(self) -> int:
        top = int(self.nodes.nid.max()) if len(self.nodes.nid) else 0
        return top + 1

    def mesh_box_nids(self) -> list[np.ndarray]:
        """Node ids of the mesh-box particles: consecutive above the largest *NODE id."""
        start = self._first_generated_nid()
        out = []
        for box in self.mesh_boxes:
            n = box.count(self.sph.idim)
            out.append(np.arange(start, start + n, dtype=np.int64))
            start += n
        return out

    def element_masses(self) -> np.ndarray:
        """*ELEMENT_SPH masses with volumes (negative MASS) turned into RO x volume."""
        el = self.sph_elements
        mass = np.array(el.mass, dtype=np.float64, copy=True)
        neg = mass < 0
        if neg.any():
            pids = np.unique(el.pid[neg])
            ro = np.array([self.part_mass_density(int(p)) if int(p) in self.parts
                           and self.parts[int(p)].mid in self.materials else np.nan
                           for p in pids])
            mass[neg] = -mass[neg] * ro[np.searchsorted(pids, el.pid[neg])]
        return mass

    def particles(self) -> Particles:
        """*ELEMENT_SPH particles in deck order, then the mesh boxes in deck order."""
        el = self.sph_elements
        nodes = self.nodes
        if len(el):
            order = np.argsort(nodes.nid, kind="stable")
            pos = np.searchsorted(nodes.nid, el.nid, sorter=order)
            pos = np.minimum(pos, max(len(order) - 1, 0))
            idx = order[pos] if len(order) else np.zeros(0, dtype=np.int64)
            if len(order) == 0 or np.any(nodes.nid[idx] != el.nid):
                raise KeyError("an *ELEMENT_SPH node is not defined by *NODE (run validate())")
            x_el = nodes.x[idx]
        else:
            x_el = np.zeros((0, 3))
        nids = [el.nid.astype(np.int64)]
        pids = [el.pid.astype(np.int64)]
        xs = [x_el]
        masses = [self.element_masses()]
        idim = self.sph.idim
        for box, ids in zip(self.mesh_boxes, self.mesh_box_nids()):
            nids.append(ids)
            pids.append(np.full(len(ids), box.ipid, dtype=np.int64))
            xs.append(box.centres(idim) if len(ids) else np.zeros((0, 3)))
            ro = self.part_mass_density(box.ipid) if box.ipid in self.parts else np.nan
            vol = box.cell_volume(idim) if len(ids) else 0.0
            masses.append(np.full(len(ids), ro * vol))
        return Particles(
            nid=np.concatenate(nids), pid=np.concatenate(pids),
            x=np.concatenate(xs).reshape(-1, 3), mass=np.concatenate(masses),
        )

    # ------------------------------------------------------------ structures

    def structure_parts(self) -> list[int]:
        """Parts whose section is a shell or solid section, sorted."""
        return sorted(p.pid for p in self.parts.values()
                      if p.secid in self.structure_sections and p.secid not in self.sections)

    def rigid_parts(self) -> list[int]:
        """Structure parts of *MAT_RIGID (or of no material card yet), sorted."""
        deformable = set(self.deformable_parts())
        return [p for p in self.structure_parts() if p not in deformable]

    def deformable_parts(self) -> list[int]:
        """Structure parts whose material is not *MAT_RIGID (a deformable part's elements
        are integrated), sorted."""
        return [p for p in self.structure_parts()
                if self.parts[p].mid in self.materials
                and not isinstance(self.materials[self.parts[p].mid], MatRigid)]

    def node_positions(self, nids: np.ndarray) -> np.ndarray:
        """*NODE coordinates of the given ids (each must exist: run validate())."""
        order = np.argsort(self.nodes.nid, kind="stable")
        pos = np.searchsorted(self.nodes.nid, nids, sorter=order)
        return self.nodes.x[order[pos]]

    # ------------------------------------------------------------ sets, constraints

    def all_node_ids(self) -> np.ndarray:
        """*NODE ids and the mesh-box particle ids, sorted."""
        parts = [self.nodes.nid] + self.mesh_box_nids()
        return np.unique(np.concatenate(parts).astype(np.int64))

    def node_set(self, sid: int) -> np.ndarray:
        """Node ids of a *SET_NODE; sid 0 means every node (mesh-box particles included)."""
        if sid == 0:
            return self.all_node_ids()
        ns = self.node_sets[sid]
        return _in_ranges(self.all_node_ids(), ns.ranges) if ns.generate else ns.nodes

    def part_set(self, sid: int) -> np.ndarray:
        """Part ids of a *SET_PART; sid 0 means every part."""
        every = np.array(sorted(self.parts), dtype=np.int64)
        if sid == 0:
            return every
        ps = self.part_sets[sid]
        return _in_ranges(every, ps.ranges) if ps.generate else ps.parts

    def shell_set(self, sid: int) -> np.ndarray:
        """Shell element ids of a *SET_SHELL (a _GENERATE range keeps the ids that exist)."""
        ss = self.shell_sets[sid]
        if ss.generate:
            return _in_ranges(np.unique(self.shell_elements.eid).astype(np.int64), ss.ranges)
        return ss.shells

    def structure_loads(self) -> list:
        """Every *LOAD_NODE, *LOAD_SEGMENT and *LOAD_SHELL card, in that order."""
        return [*self.node_loads, *self.segment_loads, *self.segment_set_loads,
                *self.shell_loads]

    def spc_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Fixed translational DOFs: (unique nid int64[K], dof bool[K, 3])."""
        nids = []
        dofs = []
        for spc in self.spc_nodes:
            nids.append(np.array([spc.nid], dtype=np.int64))
            dofs.append(np.array([[spc.dofx != 0, spc.dofy != 0, spc.dofz != 0]]))
        for spc in self.spc_sets:
            ids = self.node_set(spc.nsid)
            nids.append(ids.astype(np.int64))
            row = np.array([spc.dofx != 0, spc.dofy != 0, spc.dofz != 0])
            dofs.append(np.tile(row, (len(ids), 1)))
        if not nids:
            return np.zeros(0, dtype=np.int64), np.zeros((0, 3), dtype=bool)
        nid = np.concatenate(nids)
        dof = np.concatenate(dofs).reshape(-1, 3)
        uniq, inv = np.unique(nid, return_inverse=True)
        out = np.zeros((len(uniq), 3), dtype=bool)
        np.logical_or.at(out, inv, dof)
        return uniq, out


def _in_ranges(ids: np.ndarray, ranges: np.ndarray) -> np.ndarray:
    """The sorted ``ids`` that fall in any (begin, end) range, each once."""
    keep = np.zeros(len(ids), dtype=bool)
    for b, e in ranges:
        keep[np.searchsorted(ids, b, "left"):np.searchsorted(ids, e, "right")] = True
    return ids[keep]
