"""Scene -> particle arrays and run constants.

This is the one engine module that reads the typed scene; everything after it sees arrays
and numbers. It decides once which physics terms the scene needs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sphdyna.model import (EosGruneisen, EosIdealGas, EosLinearPolynomial, EosMurnaghan,
                           InputError, MatElastic, MatElasticPlasticHydro,
                           MatIsotropicElasticPlastic, MatJohnsonCook,
                           MatPiecewiseLinearPlasticity, MatPlasticKinematic)
from sphdyna.model.keywords import KEYWORD_OF
from sphdyna.model.validate import keyword_name, memory_bytes
from . import eos as eosmod
from . import structures
from .fe import build as fe_build
from .fe import contact_build
from .fe import tied as fe_tied
from .boundaries import RIGID, SYMMETRY
from .curves import Curve, load_curve
from .kernels import SUPPORT
from .smoothing import H0Error, initial_h, load_user_h
from .solid import JA, JB, JC, JCP, JD1, JD2, JD3, JD4, JD5, JEFMIN, JEPSO, JM, JN, JPC, \
    JSPALL, JTM, JTR, NJC, SolidState


@dataclass
class BodyLoad:
    dof: int
    sf: float
    curve: Curve | None

    def value(self, t):
        return self.sf * (self.curve(t) if self.curve is not None else 1.0)


@dataclass
class PartInfo:
    pid: int
    title: str
    count: int
    mass: float
    h0: float
    cslh: float
    hmin: float
    hmax: float
    sphini: float
    solid: bool = False


@dataclass
class Terms:
    """Which terms the particles' rates have, and their constants (forces, solid, cycle)."""
    kern: int                    # SPHKERN (kernels.NAMES)
    supp: float                  # the kernel's support in units of h
    deriv: int                   # *CONTROL_SPH DERIV: the dh/dt law (smoothing.py)
    alpha: float                 # bulk viscosity: Q2 (linear, Monaghan's alpha)
    beta: float                  # Q1 (quadratic, Monaghan's beta)
    with_av: bool
    with_visc: bool              # a part has a physical viscosity (MU)
    with_energy: bool            # the energy equation (an EOS needs e, or *DATABASE_GLSTAT)
    cross_parts: bool            # *CONTROL_SPH CONT 0: parts interact
    delta: float = 0.1           # delta-SPH density diffusion coefficient (docs/theory.md)
    artificial_stress: float = 0.0  # Monaghan's epsilon for solids (0 = off)
    gradient_correction: bool = False  # *CONTROL_SPH FORM 1: renormalised grad v of solids


@dataclass
class TimeControls:
    """The time step (*CONTROL_TIMESTEP) and the end (*CONTROL_TERMINATION)."""
    tssfac: float
    dtinit: float
    tssfac_curve: object         # Curve of t when TSSFAC < 0 (its id is -TSSFAC), else None
    dt_max_curve: object         # LCTM: Curve of the largest step against t, else None
    dtmin: float                 # stop when the step falls below DTMIN x the first step
    endtim: float
    endcyc: int
    # ENDENG: end (normally) when the energy ratio is more than ENDENG % from 1 (0: never)
    endeng: float = 0.0


@dataclass(frozen=True)
class EnergyBalance:
    """What the energy ratio counts (*CONTROL_ENERGY): the damping energy of
    *DAMPING_GLOBAL (RYLEN 2) and the stonewall energy of *RIGIDWALL_PLANAR (RWEN 2)."""
    damping: bool = True
    stonewall: bool = True


@dataclass
class Limits:
    """What stops particles or the run: *CONTROL_SPH MAXV, IEROD, BOXID and the blow-up
    scale."""
    maxv: float                  # faster particles are deactivated
    ierod: int                   # 1, 2: deactivate failed particles
    sph_box: object              # (lo[dim], hi[dim]), or None
    c_ref: float                 # largest reference sound speed (blow-up scale)


@dataclass
class Walls:
    """The planes: symmetry planes (mirror ghosts and the put-back clamp) and rigid walls
    (the stonewall constraint, boundaries.stonewall), one row each."""
    plane_p: np.ndarray          # a point of each plane [k, dim]
    plane_n: np.ndarray          # its unit normal, into the particles' side [k, dim]
    plane_fric: np.ndarray
    plane_kind: np.ndarray       # boundaries.SYMMETRY or RIGID
    # each plane's rigid-wall number (1, 2, ... in the deck's order; 0 a symmetry plane)
    # and its *RIGIDWALL_PLANAR_ID id
    wall_number: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    wall_id: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # each plane's (BIRTH, DEATH): a rigid wall acts from BIRTH to DEATH
    wall_window: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


@dataclass
class Loads:
    """*LOAD_BODY_* and *DAMPING_GLOBAL."""
    body_loads: list
    damping: float
    damping_curve: Curve | None
    damping_scale: np.ndarray


@dataclass
class OutputIntervals:
    """The outputs' intervals (0: not written) and the restart dumps' cycles."""
    out_dt: float                # *DATABASE_BINARY_D3PLOT: the states
    glstat_dt: float
    rcforc_dt: float = 0.0       # *DATABASE_RCFORC, _RBDOUT (0: the glstat interval)
    rbdout_dt: float = 0.0
    nodout_dt: float = 0.0       # *DATABASE_NODOUT, _SPHOUT, _MATSUM, _RWFORC
    sphout_dt: float = 0.0
    matsum_dt: float = 0.0
    rwforc_dt: float = 0.0
    dump_cycles: int = 0         # *DATABASE_BINARY_D3DUMP / _RUNRSF CYCL (0: no dumps)


@dataclass
class RunConfig:
    """The run's constants, grouped by what uses them."""
    dim: int
    terms: Terms
    time: TimeControls
    limits: Limits
    walls: Walls
    loads: Loads
    out: OutputIntervals
    parts: list
    eos_kind: np.ndarray
    eos_prm: np.ndarray
    windows: np.ndarray          # per part index: (start, death) of the SPH approximation
    user_h: object = None
    user_parts: np.ndarray = None  # per part index: h from the user hook
    title: str = ""
    notes: list = field(default_factory=list)
    energy: EnergyBalance = EnergyBalance()
    fe_titles: tuple = ()        # (part id, title) of each deformable structure part
    part_types: tuple = ()       # (part id, LS-DYNA material type) of each part, for d3plot


@dataclass
class State:
    """Per-particle arrays of the real particles (rows 0..n-1), structure of arrays."""
    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    mass: np.ndarray
    h: np.ndarray
    visc: np.ndarray
    pid: np.ndarray
    part: np.ndarray
    nid: np.ndarray
    x0: np.ndarray
    h0: np.ndarray
    hmin: np.ndarray
    hmax: np.ndarray
    rho0: np.ndarray
    eos_row: np.ndarray
    pcut: np.ndarray
    cfloor2: np.ndarray
    member: np.ndarray           # bit k: symmetry plane k mirrors and clamps the particle
    wall_member: np.ndarray      # bit k: the particle is a slave node of rigid wall k
    fixed: np.ndarray
    loaded: np.ndarray
    c0sq: np.ndarray
    diffuse: np.ndarray
    solid: object = None         # solid.SolidState when a part has strength, else None
    structures: object = None    # rigid.Structures when the scene has rigid parts, else None
    fe: object = None            # fe.model.FEModel of the deformable parts, else None
    fe_contact: object = None    # fe.contact.FEContacts: the particles against them, or None

    # the arrays that follow a particle when the grid re-sorts them
    PER_PARTICLE = ("x", "v", "rho", "e", "mass", "h", "visc", "pid", "part", "nid", "x0",
                    "h0", "hmin", "hmax", "rho0", "eos_row", "pcut", "cfloor2", "member",
                    "wall_member", "fixed", "loaded", "c0sq", "diffuse")

    @property
    def n(self):
        return self.x.shape[0]

    def permute(self, order):
        for name in self.PER_PARTICLE:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        if self.solid is not None:
            self.solid.permute(order)
        if self.structures is not None:
            self.structures.permute(order)
        if self.fe_contact is not None:
            self.fe_contact.permute(order)


# a part's largest nearest distance this many times its median one is reported: h0 is set
# by a few stray particles, not by the part's spacing
STRAY_FACTOR = 4.0
BYTES_PER_NEIGHBOUR = 8          # the list's int32 index and its share of the pair pass


def _part_h0(scene, x, pids, part_index, nids, notes):
    """h0 per part (index of ``pids``), as LS-DYNA: CSLH x the largest nearest distance.

    Keeps LS-DYNA's rule, but a part whose largest nearest distance is far above its typical
    one gets a note (appended to ``notes``) naming the particle that sets h0, with the
    neighbour count and list memory that h0 gives; a first list that would not fit in the
    machine's memory is refused."""
    secs = [scene.sections[scene.parts[p].secid] for p in pids]
    cslh = np.array([sec.cslh for sec in secs])
    sphini = np.array([sec.sphini for sec in secs])
    nearest = np.empty(len(part_index))
    try:
        h0 = initial_h(x, part_index, cslh, sphini, nearest=nearest)
    except H0Error as exc:
        raise _err(secs[exc.part], keyword_name(secs[exc.part]), "SPHINI",
                   f"part {pids[exc.part]}: cannot compute h0 ({exc.reason})") from None
    dim = x.shape[1]
    kern = {int(sec.sphkern) for sec in secs}
    supp = max((SUPPORT[k] for k in kern), default=SUPPORT[0])
    total = 0.0
    for k, pid in enumerate(pids):
        sel = np.flatnonzero(part_index == k)
        d = nearest[sel]
        if sel.size < 2 or not np.isfinite(d).all():
            continue
        typical = float(np.median(d))
        if not typical > 0:
            continue  # most of the part coincides: h0 comes from the rest (no estimate)
        # neighbours of a particle: those of its part within the support, at the typical
        # spacing, the whole part at most
        # in logs: a stray node can make h0 (and the ball) overflow a double
        log_ball = dim * math.log(supp * float(h0[k]) / typical) + \
            math.log(math.pi if dim == 2 else 4.0 / 3.0 * math.pi)
        per = float(sel.size) if log_ball > math.log(sel.size) else math.exp(log_ball)
        total += per * sel.size
        worst = int(np.argmax(d))
        if d[worst] > STRAY_FACTOR * typical:
            notes.append(
                f"part {pid}: h0 = CSLH x the largest nearest distance (LS-DYNA's rule) = "
                f"{h0[k]:.4g} is set by node {int(nids[sel][worst])}, {d[worst]:.4g} from its "
                f"nearest neighbour, {d[worst] / typical:.3g} x the part's typical spacing "
                f"{typical:.4g}; every particle of the part gets that h (about {per:.3g} "
                "neighbours each): move or remove that node, or give SPHINI")
    need = total * BYTES_PER_NEIGHBOUR
    have = memory_bytes()
    if have and need > 0.8 * have:
        raise InputError(f"the first neighbour list would need about {need / 2**30:.3g} GiB "
                         f"({total:.3g} neighbour entries) and this machine has "
                         f"{have / 2**30:.3g} GiB: check the parts' h0 (sphdyna check) and "
                         "SPHINI or CSLH", file=scene.source, line=1)
    return h0


def part_h0(scene, notes=None) -> dict[int, float]:
    """h0 per part id, computed exactly as a run computes it (`sphdyna check`)."""
    pts = scene.particles()
    # parts whose section is not modelled (listed among the deck's problems) have no h0
    pids = [int(p) for p in np.unique(pts.pid) if scene.parts[int(p)].secid in scene.sections]
    if not pids:
        return {}
    keep = np.isin(pts.pid, pids)
    part_index = np.searchsorted(np.array(pids), pts.pid[keep]).astype(np.int64)
    dim = 3 if scene.sph.idim == 3 else 2
    h0 = _part_h0(scene, np.ascontiguousarray(pts.x[keep][:, :dim]), pids, part_index,
                  pts.nid[keep], notes if notes is not None else [])
    return {p: float(h) for p, h in zip(pids, h0)}


def _err(rec, keyword, fieldname, msg):
    file, line = rec.where(fieldname) if hasattr(rec, "where") else (None, None)
    return InputError(msg, file=file, line=line, keyword=keyword, field=fieldname)


def _eos_row(e, rec_kw):
    """(kind, params[NPARAM], e0 per unit reference volume or per mass, v0)."""
    prm = np.zeros(eosmod.NPARAM)
    if isinstance(e, EosMurnaghan):
        prm[0], prm[1] = e.gamma, e.k0
        return eosmod.MURNAGHAN, prm, 0.0, e.v0
    if isinstance(e, EosLinearPolynomial):
        prm[:7] = [e.c0, e.c1, e.c2, e.c3, e.c4, e.c5, e.c6]
        return eosmod.LINEAR_POLYNOMIAL, prm, e.e0, e.v0
    if isinstance(e, EosGruneisen):
        prm[:6] = [e.c, e.s1, e.s2, e.s3, e.gamao, e.a]
        return eosmod.GRUNEISEN, prm, e.e0, e.v0
    if isinstance(e, EosIdealGas):
        prm[0], prm[1] = e.cv0, e.cp0
        return eosmod.IDEAL_GAS, prm, e.cv0 * e.t0, e.v0
    raise _err(e, rec_kw, None, f"EOS type {type(e).__name__} is not supported by the engine")


def _wall_numbers(kinds):
    """1, 2, ... for the rigid walls in the deck's order (LS-DYNA's numbering), 0 for the
    symmetry planes."""
    rigid = np.array([k == RIGID for k in kinds], dtype=np.int64).reshape(-1)
    return np.cumsum(rigid) * rigid


def build(scene, user_h=None) -> tuple[RunConfig, State]:
    """The run's constants and its particles' arrays, from a validated scene; user_h: the
    *SECTION_SPH_USER smoothing-length function (module:function), over the deck's."""
    dim, pts, pids, part_index, x = _particles(scene)
    table = _part_table(scene, pids)
    # MASS of a 2D deck is per unit thickness (docs/theory.md)
    mass = np.ascontiguousarray(pts.mass, dtype=np.float64)
    notes = []
    h0_part = _part_h0(scene, x, pids, part_index, pts.nid, notes)
    v = _initial_velocities(scene, pts, dim)
    member, wall_member, walls = _walls(scene, pts, dim)
    fixed = _fixed_dofs(scene, pts, v, dim)
    loaded, loads = _loads(scene, pts, dim)
    time = _time_controls(scene)
    outputs = _output_intervals(scene, time.endtim)
    parts = _part_infos(scene, pids, part_index, mass, h0_part, table)
    hook = _user_hook(scene, user_h, table.user)
    st = _state(pts, x, v, mass, part_index, h0_part, table, (member, wall_member), fixed,
                loaded)
    st.structures = _structures(scene, dim, st, walls.plane_p.shape[0], notes)
    st.fe = fe_build.build(scene)
    fe_tied.build(scene, st.structures, st.fe)
    st.fe_contact = contact_build.build(scene, dim, st, st.fe)
    cfg = RunConfig(dim=dim, terms=_terms(scene, table), time=time,
                    limits=_limits(scene, dim, table.c_ref), walls=walls, loads=loads,
                    out=outputs, parts=parts,
                    eos_kind=np.array([r[0] for r in table.eos_rows], dtype=np.int64),
                    eos_prm=np.array([r[1] for r in table.eos_rows]).reshape(
                        len(table.eos_rows), eosmod.NPARAM), windows=table.windows,
                    user_h=hook, user_parts=table.user, title=scene.title, notes=notes,
                    energy=_energy_balance(scene),
                    fe_titles=tuple((p, scene.parts[p].title) for p in scene.deformable_parts()),
                    part_types=_part_types(scene))
    return cfg, st


# LS-DYNA's number of each material keyword: d3plot's material type section holds them, and
# a reader takes a part of type 20 (rigid) to have no shell state data
MATERIAL_TYPES = {"MAT_ELASTIC": 1, "MAT_PLASTIC_KINEMATIC": 3, "MAT_NULL": 9,
                  "MAT_ELASTIC_PLASTIC_HYDRO": 10, "MAT_ISOTROPIC_ELASTIC_PLASTIC": 12,
                  "MAT_JOHNSON_COOK": 15, "MAT_RIGID": 20, "MAT_PIECEWISE_LINEAR_PLASTICITY": 24}


def _part_types(scene):
    """(part id, LS-DYNA material type) of each part with a material card."""
    out = []
    for pid, part in scene.parts.items():
        mat = scene.materials.get(part.mid)
        if mat is not None:
            out.append((int(pid), MATERIAL_TYPES.get(KEYWORD_OF.get(type(mat), ""), 0)))
    return tuple(out)


def _particles(scene):
    """(dim, the scene's particles, their part ids in order, each particle's index into
    them, the positions in dim columns)."""
    dim = 2 if scene.sph.idim == 2 else 3
    pts = scene.particles()
    if pts.nid.shape[0] == 0 and not scene.deformable_parts():
        raise InputError("the deck defines no SPH particles and no deformable structure "
                         "part", file=scene.source)
    pids = sorted(set(int(p) for p in np.unique(pts.pid)))
    part_index = np.searchsorted(np.array(pids), pts.pid).astype(np.int64)
    if dim == 2:
        x = np.ascontiguousarray(pts.x[:, :2])
    else:
        x = np.ascontiguousarray(pts.x)
    return dim, pts, pids, part_index, x


@dataclass
class _PartTable:
    """Per part index: the constants of its section, material and EOS; the EOS rows the
    parts share, and the solids' hardening tables [ta, tb) of tab_x/tab_y (ta = -1:
    elastic) and Johnson-Cook rows (jc = -1: none)."""
    cslh: np.ndarray
    sphini: np.ndarray
    hminf: np.ndarray
    hmaxf: np.ndarray
    windows: np.ndarray
    rho0: np.ndarray
    rhoi: np.ndarray
    e0: np.ndarray
    pc: np.ndarray
    mu: np.ndarray
    row: np.ndarray
    c0sq: np.ndarray
    diffuse: np.ndarray
    user: np.ndarray
    G: np.ndarray                # solids: shear modulus
    kin: np.ndarray              # kinematic hardening modulus
    src: np.ndarray              # Cowper-Symonds
    srp: np.ndarray
    fs: np.ndarray               # effective plastic strain at failure (FS, FAIL)
    ta: np.ndarray
    tb: np.ndarray
    jc: np.ndarray
    # solids without an EOS card: their bulk modulus, for the hypoelastic pressure (else 0)
    K: np.ndarray = None
    c_ref: float = 0.0
    kerns: set = field(default_factory=set)
    eos_rows: list = field(default_factory=list)
    tab_x: list = field(default_factory=list)
    tab_y: list = field(default_factory=list)
    jc_rows: list = field(default_factory=list)

    @classmethod
    def empty(cls, npart):
        def zeros():
            return np.zeros(npart)

        def unset():
            return np.full(npart, -1, dtype=np.int64)
        return cls(cslh=zeros(), sphini=zeros(), hminf=zeros(), hmaxf=zeros(),
                   windows=np.zeros((npart, 2)), rho0=zeros(), rhoi=zeros(), e0=zeros(),
                   pc=zeros(), mu=zeros(), row=np.zeros(npart, dtype=np.int64),
                   c0sq=np.ones(npart), diffuse=np.zeros(npart, dtype=bool),
                   user=np.zeros(npart, dtype=bool), G=zeros(), K=zeros(), kin=zeros(),
                   src=zeros(),
                   srp=np.ones(npart), fs=np.full(npart, np.inf), ta=unset(), tb=unset(),
                   jc=unset())


def _part_table(scene, pids):
    """The _PartTable of the SPH parts ``pids``, in their order."""
    t = _PartTable.empty(len(pids))
    eos_ids = {}
    for k, pid in enumerate(pids):
        part = scene.parts[pid]
        mat = scene.materials[part.mid]
        row = _eos_index(scene, part, mat, t.eos_rows, eos_ids)
        if _is_solid(mat):
            _solid_columns(scene, mat, k, t)
        _part_columns(scene.sph, scene.sections[part.secid], mat, k, row, t)
    return t


def _eos_index(scene, part, mat, eos_rows, eos_ids):
    """The part's row of the EOS table, added at its first use: a solid given a bulk
    modulus has one row per material, any other part its EOS card's."""
    own_eos = _is_solid(mat) and _moduli(mat)[0] is not None
    key = ("mat", part.mid) if own_eos else part.eosid
    if key not in eos_ids:
        if own_eos:
            kind, prm, e0, v0 = _solid_eos(mat)
        else:
            kind, prm, e0, v0 = _eos_row(scene.eos[part.eosid], "EOS")
        eos_ids[key] = len(eos_rows)
        eos_rows.append((kind, prm, e0, v0))
    return eos_ids[key]


def _solid_columns(scene, mat, k, t):
    """Part k's moduli, rate and failure constants and hardening table."""
    bulk, t.G[k] = _moduli(mat)
    # no EOS card: LS-DYNA integrates the pressure from K (solid.central_update)
    t.K[k] = bulk if bulk is not None else 0.0
    t.src[k], t.srp[k] = _rate(mat)
    t.fs[k] = _failure_strain(mat)
    if isinstance(mat, MatJohnsonCook):
        t.jc[k] = len(t.jc_rows)
        t.jc_rows.append(_jc_row(mat))
    curve = _hardening(scene, mat)
    if curve is not None:
        xs, ys, t.kin[k] = curve
        t.ta[k] = len(t.tab_x)
        t.tab_x += [float(v) for v in xs]
        t.tab_y += [float(v) for v in ys]
        t.tb[k] = len(t.tab_x)


def _part_columns(sph, sec, mat, k, row, t):
    """Part k's section and reference state, and its sound speed (solids' after
    _solid_columns: their longitudinal wave speed needs G)."""
    kind, prm, e0, v0 = t.eos_rows[row]
    t.row[k] = row
    t.kerns.add(int(sec.sphkern))
    t.cslh[k], t.sphini[k] = sec.cslh, sec.sphini
    t.hminf[k], t.hmaxf[k] = sec.hmin, sec.hmax
    t.user[k] = bool(getattr(sec, "user", False))
    t.windows[k] = (max(sec.start, sph.start), min(sec.death, sph.dt))
    t.rho0[k] = mat.ro
    t.rhoi[k] = mat.ro / v0 if v0 and v0 > 0 else mat.ro
    # LINEAR_POLYNOMIAL and GRUNEISEN give E0 per unit reference volume; the engine
    # carries internal energy per unit mass
    t.e0[k] = e0 if kind == eosmod.IDEAL_GAS else e0 / mat.ro
    pc = getattr(mat, "pc", -np.inf)
    t.pc[k] = pc if pc < 0 else -np.inf  # blank/0: no cutoff (docs/theory.md)
    t.mu[k] = getattr(mat, "mu", 0.0) or 0.0
    ck = eosmod.reference_sound_speed(kind, prm, t.rhoi[k], t.e0[k])
    if t.G[k] > 0:
        ck = math.sqrt(ck * ck + 4.0 * t.G[k] / (3.0 * t.rhoi[k]))  # longitudinal wave
    t.c_ref = max(t.c_ref, ck)
    t.c0sq[k] = max(ck * ck, 1e-300)
    # density diffusion is for liquids; a gas keeps its contact discontinuities sharp,
    # a solid its stress field
    t.diffuse[k] = kind != eosmod.IDEAL_GAS and ck > 0 and t.G[k] == 0


def _terms(scene, t):
    """Which physics terms the run has, and their constants."""
    sph = scene.sph
    kern = next(iter(t.kerns), 0)  # one kernel per run (model.support refuses a mix)
    bv = scene.bulk_viscosity
    alpha, beta = float(bv.q2), float(bv.q1)
    with_energy = any(eosmod.energy_dependent(r[0], r[1]) for r in t.eos_rows) \
        or scene.glstat is not None
    return Terms(
        kern=kern, supp=SUPPORT[kern], deriv=int(sph.deriv), alpha=alpha, beta=beta,
        with_av=(alpha > 0 or beta > 0), with_visc=bool(np.any(t.mu > 0)),
        with_energy=with_energy, cross_parts=(int(sph.cont) == 0),
        artificial_stress=float(scene.artificial_stress),
        gradient_correction=int(sph.form) == 1)


def _walls(scene, pts, dim):
    """(each particle's bit mask of the symmetry planes that mirror and clamp it, its bit
    mask of the rigid walls it is a slave node of, the symmetry planes and rigid walls, in
    that order)."""
    n = pts.nid.shape[0]
    planes = []
    member = np.zeros(n, dtype=np.int64)
    wall_member = np.zeros(n, dtype=np.int64)
    for sp in scene.symmetry_planes:
        tail = np.array([sp.vtx, sp.vty, sp.vtz])
        head = np.array([sp.vhx, sp.vhy, sp.vhz])
        planes.append((sp, tail, head, 0.0, SYMMETRY, np.ones(n, dtype=bool)))
    for rw in scene.rigidwalls:
        tail = np.array([rw.xt, rw.yt, rw.zt])
        head = np.array([rw.xh, rw.yh, rw.zh])
        # FRIC 2 and 3 are 0 and 1 with welding above WVEL, which is refused (model.support)
        fric = {2.0: 0.0, 3.0: 1.0}.get(float(rw.fric), float(rw.fric))
        planes.append((rw, tail, head, fric, RIGID, _wall_slaves(scene, pts, rw)))
    plane_p, plane_n, plane_f, plane_k = [], [], [], []
    for k, (rec, tail, head, fric, kind, tracked) in enumerate(planes):
        nrm = head - tail
        if dim == 2:
            nrm, tail = nrm[:2], tail[:2]  # validate: a 2D wall's normal lies in x-y
        ln = np.linalg.norm(nrm)
        plane_p.append(tail)
        plane_n.append(nrm / ln)
        plane_f.append(fric)
        plane_k.append(kind)
        if kind == SYMMETRY:
            member |= tracked.astype(np.int64) << k
        else:
            wall_member |= tracked.astype(np.int64) << k
    return member, wall_member, Walls(
        plane_p=np.array(plane_p).reshape(-1, dim), plane_n=np.array(plane_n).reshape(-1, dim),
        plane_fric=np.array(plane_f, dtype=np.float64), plane_kind=np.array(plane_k, np.int64),
        # LS-DYNA numbers its rigid walls in the order of the deck (RWFORC's wall number)
        wall_number=_wall_numbers([p[4] for p in planes]),
        wall_id=np.array([int(p[0].id or 0) if p[4] == RIGID else 0 for p in planes],
                         dtype=np.int64),
        wall_window=np.array([(p[0].birth, p[0].death) if p[4] == RIGID else (0.0, np.inf)
                              for p in planes], dtype=np.float64).reshape(-1, 2))


def _wall_slaves(scene, pts, rw):
    """The slave nodes of a *RIGIDWALL_PLANAR (Keyword Manual): those of NSID (0: every
    node), less those of NSIDEX, and with BOXID only those inside the box at the start."""
    tracked = np.isin(pts.nid, scene.node_set(rw.nsid)) if rw.nsid else \
        np.ones(pts.nid.shape[0], dtype=bool)
    if rw.nsidex:
        tracked &= ~np.isin(pts.nid, scene.node_set(rw.nsidex))
    if rw.boxid:
        tracked &= scene.boxes[rw.boxid].contains(pts.x)
    return tracked


def _fixed_dofs(scene, pts, v, dim):
    """*BOUNDARY_SPC: each particle's fixed translational degrees of freedom, whose
    velocities in ``v`` are set to 0."""
    fixed = np.zeros((pts.nid.shape[0], dim), dtype=bool)
    spc_nid, spc_dof = scene.spc_arrays()
    if spc_nid.size:
        idx, ok = _rows_of(pts.nid, spc_nid)
        fixed[idx] |= spc_dof[ok][:, :dim].astype(bool)
        v[fixed] = 0.0
    return fixed


def _loads(scene, pts, dim):
    """(which particles the body loads act on, the body loads and the global damping)."""
    loads = []
    for lb in scene.body_loads:
        loads.append(BodyLoad(lb.dof, lb.sf, load_curve(scene, lb.lcid)))
    loaded = np.ones(pts.nid.shape[0], dtype=bool)
    if scene.body_load_parts:
        loaded = np.isin(pts.pid, scene.part_set(scene.body_load_parts))
    damping, damping_curve, dscale = 0.0, None, np.ones(dim)
    if scene.damping is not None:
        d = scene.damping
        if d.lcid:
            damping_curve = load_curve(scene, d.lcid)
        damping = d.valdmp
        dscale = np.array([d.stx, d.sty, d.stz][:dim])
    return loaded, Loads(body_loads=loads, damping=damping, damping_curve=damping_curve,
                         damping_scale=dscale)


def _time_controls(scene):
    """The time step and the termination."""
    ts, term = scene.timestep, scene.termination
    return TimeControls(
        tssfac=ts.tssfac if ts.tssfac > 0 else 0.9, dtinit=ts.dtinit,
        tssfac_curve=load_curve(scene, int(-ts.tssfac)) if ts.tssfac < 0 else None,
        dt_max_curve=load_curve(scene, ts.lctm),
        dtmin=term.dtmin if term is not None else 0.0,
        endtim=term.endtim if term is not None else 0.0,
        endcyc=int(term.endcyc) if term is not None else 0,
        endeng=term.endeng if term is not None else 0.0)


def _energy_balance(scene):
    """*CONTROL_ENERGY. Without the card every energy sphdyna computes is in the ratio; with
    it, LS-DYNA's flags (2: computed and included in the energy balance; RYLEN's default
    is 1, which leaves the damping energy out)."""
    en = scene.energy
    if en is None:
        return EnergyBalance()
    return EnergyBalance(damping=en.rylen == 2, stonewall=en.rwen == 2)


def _limits(scene, dim, c_ref):
    """The particles' speed and box limits, and the blow-up scale."""
    sph = scene.sph
    return Limits(maxv=sph.maxv if sph.maxv > 0 else 1e15, ierod=int(sph.ierod),
                  sph_box=_box(scene, sph.boxid, dim), c_ref=c_ref)


def _output_intervals(scene, endtim):
    """The outputs' intervals and the restart dumps' cycles."""
    out_dt = 0.0
    if scene.d3plot is not None:
        out_dt = scene.d3plot.dt
        if out_dt <= 0 and scene.d3plot.npltc and endtim > 0:
            out_dt = endtim / scene.d3plot.npltc
    glstat_dt = scene.glstat.dt if scene.glstat is not None and scene.glstat.dt > 0 else out_dt

    def every(card):
        return card.dt if card is not None else 0.0
    return OutputIntervals(
        out_dt=out_dt, glstat_dt=glstat_dt, rcforc_dt=every(scene.rcforc),
        rbdout_dt=every(scene.rbdout), nodout_dt=every(scene.nodout),
        sphout_dt=every(scene.sphout), matsum_dt=every(scene.matsum),
        rwforc_dt=every(scene.rwforc),
        # CYCL 0: no dump between (every 10**18 cycles); every run dumps at its end
        dump_cycles=min([int(d.cycl) if d.cycl >= 1 else 10 ** 18
                         for d in (scene.d3dump, scene.runrsf) if d is not None] or [0]))


def _part_infos(scene, pids, part_index, mass, h0_part, t):
    """Each part's PartInfo: its count, mass and smoothing-length constants."""
    parts = []
    for k, pid in enumerate(pids):
        sel = part_index == k
        parts.append(PartInfo(pid, scene.parts[pid].title, int(sel.sum()), float(mass[sel].sum()),
                              float(h0_part[k]), float(t.cslh[k]), float(t.hminf[k]),
                              float(t.hmaxf[k]), float(t.sphini[k]), bool(t.G[k] > 0)))
    return parts


def _user_hook(scene, user_h, user_parts):
    """The smoothing-length function of the *SECTION_SPH_USER parts (None without them)."""
    if not user_parts.any():
        return None
    spec = user_h or scene.user_h
    if not spec:
        raise InputError("*SECTION_SPH_USER needs a smoothing-length function: give "
                         "--user-h module:function or a deck line "
                         "'$ sphdyna: user_h = module:function'", file=scene.source,
                         keyword="SECTION_SPH_USER")
    try:
        return load_user_h(spec, scene.deck_dir)
    except Exception as exc:  # an import error in user code is bad input
        raise InputError(f"cannot load user smoothing length '{spec}': {exc}",
                         file=scene.source, keyword="SECTION_SPH_USER") from None


def _state(pts, x, v, mass, part_index, h0_part, t, member, fixed, loaded):
    """The particles' State (without its structures), each part's constants spread over
    its particles; member: (the symmetry planes' bits, the rigid walls' bits)."""
    h0 = h0_part[part_index]
    return State(
        x=x, v=v, rho=t.rhoi[part_index].copy(), e=t.e0[part_index].copy(), mass=mass,
        h=h0.copy(), visc=t.mu[part_index].copy(), pid=pts.pid.astype(np.int64),
        part=part_index, nid=pts.nid.astype(np.int64), x0=x.copy(), h0=h0.copy(),
        hmin=(t.hminf[part_index] * h0), hmax=(t.hmaxf[part_index] * h0),
        rho0=t.rho0[part_index].copy(), eos_row=t.row[part_index].copy(),
        pcut=t.pc[part_index].copy(), cfloor2=np.full(x.shape[0], (1e-2 * t.c_ref) ** 2),
        member=member[0], wall_member=member[1], fixed=fixed, loaded=loaded, c0sq=t.c0sq[part_index].copy(),
        diffuse=t.diffuse[part_index].copy(), solid=_solid_state(t, part_index))


def _solid_state(t, part_index):
    """solid.SolidState of the particles when a part has strength, else None."""
    if not np.any(t.G > 0):
        return None
    jc_rows = t.jc_rows
    return SolidState(t.G[part_index], t.ta[part_index], t.tb[part_index],
                      np.array(t.tab_x, dtype=np.float64), np.array(t.tab_y, dtype=np.float64),
                      t.kin[part_index], t.src[part_index], t.srp[part_index],
                      jc_row=t.jc[part_index], fs=t.fs[part_index],
                      jc=np.array(jc_rows).reshape(-1, NJC) if jc_rows else None,
                      temp=np.array([jc_rows[r][JTR] if r >= 0 else 0.0
                                     for r in t.jc])[part_index] if jc_rows else None,
                      hypo=t.K[part_index] > 0, K=t.K[part_index])


def _structures(scene, dim, st, n_walls, notes):
    """rigid.Structures of the scene's rigid parts (None without them), with the fixed
    bodies' mirror planes; a note on their ghosts goes to ``notes``."""
    loaded_parts = set(int(p) for p in scene.part_set(scene.body_load_parts)) \
        if scene.body_load_parts else None
    s = structures.build(scene, dim, st, loaded_parts)
    if s is not None:
        s.mirror_planes(62 - n_walls)
        if s.ghost_note:
            notes.append(s.ghost_note)
    return s


_SOLIDS = (MatElastic, MatPlasticKinematic, MatElasticPlasticHydro,
           MatIsotropicElasticPlastic, MatPiecewiseLinearPlasticity, MatJohnsonCook)


def _is_solid(mat):
    return isinstance(mat, _SOLIDS)


def _moduli(mat):
    """(K, G): from E and PR, or as the card gives them (*MAT_012; *MAT_010 has G and
    takes its pressure from the EOS, K None)."""
    if isinstance(mat, MatIsotropicElasticPlastic):
        return mat.bulk, mat.g
    if isinstance(mat, (MatElasticPlasticHydro, MatJohnsonCook)):
        return None, mat.g
    return mat.e / (3.0 * (1.0 - 2.0 * mat.pr)), mat.e / (2.0 * (1.0 + mat.pr))


def _solid_eos(mat):
    """p = K (rho/rho0 - 1): a linear polynomial EOS with C1 = K (no energy terms)."""
    prm = np.zeros(eosmod.NPARAM)
    prm[1] = _moduli(mat)[0]
    return eosmod.LINEAR_POLYNOMIAL, prm, 0.0, 1.0


def _hardening(scene, mat):
    """(eps_p points, yield points, kinematic modulus) of a solid's hardening curve, or None
    for an elastic one; LS-DYNA's definitions (docs/theory.md, *Solids*)."""
    if isinstance(mat, (MatElastic, MatJohnsonCook)):
        return None  # elastic, or Johnson-Cook's own return (solid.jc_return)
    if isinstance(mat, MatPlasticKinematic):
        ep = _plastic_modulus(mat)
        return [0.0, 1.0], [mat.sigy, mat.sigy + mat.beta * ep], (1.0 - mat.beta) * ep
    if isinstance(mat, MatIsotropicElasticPlastic):
        return [0.0, 1.0], [mat.sigy, mat.sigy + mat.etan], 0.0
    if isinstance(mat, MatPiecewiseLinearPlasticity) and mat.lcss:
        c = scene.curves[mat.lcss]
        return list(c.abscissa()), list(c.ordinate()), 0.0
    used = np.flatnonzero((mat.es != 0) | (mat.eps != 0))
    if used.size:
        k = used[-1] + 1
        return list(mat.eps[:k]), list(mat.es[:k]), 0.0
    if isinstance(mat, MatElasticPlasticHydro):
        return [0.0, 1.0], [mat.sigy, mat.sigy + mat.eh], 0.0
    return [0.0, 1.0], [mat.sigy, mat.sigy + _plastic_modulus(mat)], 0.0


def _box(scene, boxid, dim):
    if not boxid:
        return None
    b = scene.boxes[boxid]
    lo = np.array([b.xmn, b.ymn, b.zmn])[:dim]
    hi = np.array([b.xmx, b.ymx, b.zmx])[:dim]
    return np.ascontiguousarray(lo), np.ascontiguousarray(hi)


def _jc_row(mat):
    """The Johnson-Cook parameters in solid.jc_return's columns; EPSO 0 means 1 (per unit
    time), PC 0 no cutoff, SPALL 0 the default 2 (LS-DYNA's manual)."""
    row = np.zeros(NJC)
    row[[JA, JB, JN, JC, JM, JTM, JTR]] = mat.a, mat.b, mat.n, mat.c, mat.m, mat.tm, mat.tr
    row[JEPSO] = mat.epso if mat.epso > 0 else 1.0
    row[JCP] = mat.cp
    row[JPC] = mat.pc if mat.pc < 0 else -np.inf
    row[JSPALL] = mat.spall or 2.0
    row[[JD1, JD2, JD3, JD4, JD5]] = mat.d1, mat.d2, mat.d3, mat.d4, mat.d5
    row[JEFMIN] = mat.efmin
    return row


def _failure_strain(mat):
    """The effective plastic strain at which a particle fails: FS of *MAT_003 and *MAT_010,
    FAIL of *MAT_024 (0 never; FAIL >= 1e20 never, as LS-DYNA's manual writes it)."""
    if isinstance(mat, (MatPlasticKinematic, MatElasticPlasticHydro)) and mat.fs > 0:
        return float(mat.fs)
    if isinstance(mat, MatPiecewiseLinearPlasticity) and 0 < mat.fail < 1e20:
        return float(mat.fail)
    return np.inf


def _plastic_modulus(mat):
    """E_p = E ETAN / (E - ETAN), the slope of the yield stress against plastic strain for a
    tangent modulus ETAN (*MAT_003, *MAT_024)."""
    return mat.e * mat.etan / (mat.e - mat.etan) if mat.etan > 0 else 0.0


def _rate(mat):
    """Cowper-Symonds (SRC or C, SRP or P); SRC 0 switches it off."""
    if isinstance(mat, MatPlasticKinematic) and mat.src > 0 and mat.srp > 0:
        return mat.src, mat.srp
    if isinstance(mat, MatPiecewiseLinearPlasticity) and mat.c > 0 and mat.p > 0:
        return mat.c, mat.p
    return 0.0, 1.0


def _rows_of(nid, wanted):
    """Particle rows of the node ids in ``wanted`` (those that are particles) and the mask
    of ``wanted`` that they come from."""
    wanted = np.asarray(wanted)
    if nid.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(wanted.shape, dtype=bool)
    order = np.argsort(nid)
    pos = np.searchsorted(nid[order], wanted)
    ok = (pos < nid.size) & (nid[order][np.minimum(pos, nid.size - 1)] == wanted)
    return order[pos[ok]], ok


def _initial_velocities(scene, pts, dim):
    """The particles' velocities: *INITIAL_VELOCITY in deck order, then
    *INITIAL_VELOCITY_GENERATION, then *INITIAL_VELOCITY_NODE: the most specific is applied
    last and wins."""
    v = np.zeros((pts.nid.shape[0], dim))
    for iv in scene.initial_velocities:
        sel = np.ones(pts.nid.shape[0], dtype=bool) if not iv.nsid \
            else np.isin(pts.nid, scene.node_set(iv.nsid))
        if iv.boxid:
            b = scene.boxes[iv.boxid]
            lo = np.array([b.xmn, b.ymn, b.zmn])
            hi = np.array([b.xmx, b.ymx, b.zmx])
            sel &= np.all((pts.x >= lo) & (pts.x <= hi), axis=1)
        vel = np.array([iv.vx, iv.vy, iv.vz])[:dim]
        if iv.nsidex:
            ex = np.isin(pts.nid, scene.node_set(iv.nsidex)) & sel
            v[ex] = np.array([iv.vxe, iv.vye, iv.vze])[:dim]
            sel &= ~ex
        v[sel] = vel
    for g in scene.velocity_generations:
        if g.id == 0:
            sel = np.ones(pts.nid.shape[0], dtype=bool)
        elif g.styp == 3:
            sel = np.isin(pts.nid, scene.node_set(g.id))
        else:
            sel = np.isin(pts.pid, scene.part_set(g.id) if g.styp == 1 else [g.id])
        v[sel] = g.velocity(pts.x[sel])[:, :dim]
    ivn = scene.initial_velocity_nodes
    if ivn.nid.size:
        idx, ok = _rows_of(pts.nid, ivn.nid)
        v[idx] = ivn.v[ok][:, :dim]
    return v
