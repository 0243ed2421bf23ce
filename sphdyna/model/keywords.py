"""Keyword dataclasses, one per LS-DYNA keyword that sphdyna models.

Field names are the LS-DYNA field names in lower case. A field's default here
is the value a blank field takes (see docs/keywords.md for the zero-as-default
rules the reader applies on top). Every object carries ``loc = (file, line)``
of its keyword line. ``@keyword`` names the keyword each dataclass holds: the one
table of names that messages, docs and the deck's declarations take them from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

Loc = tuple[str, int]
NOLOC: Loc = ("", 0)

# dataclass -> the canonical name of the keyword it holds, filled by @keyword
KEYWORD_OF: dict[type, str] = {}


def keyword(name: str):
    """Class decorator: the dataclass holds *NAME (the name a message uses when it does
    not know the deck's own spelling; the deck declares NAME and any other spellings)."""
    def register(cls):
        assert cls not in KEYWORD_OF and name not in KEYWORD_OF.values(), name
        KEYWORD_OF[cls] = name
        return cls
    return register


@dataclass(kw_only=True)
class Record:
    """What every keyword object carries besides its fields.

    loc: (file, line) of the keyword line; keyword: the name as the deck spells it
    (``MAT_003``, ``SECTION_SPH_TITLE``), for messages; lines: field name -> line of the
    card that holds it, so a check can point at the field itself.
    """
    loc: Loc = NOLOC
    keyword: str = ""
    lines: dict = field(default_factory=dict, repr=False, compare=False)

    def where(self, name: str | None = None) -> Loc:
        line = self.lines.get(name.lower()) if name else None
        return (self.loc[0], line) if line else self.loc


def keyword_name(obj) -> str:
    """The keyword as the deck spells it, else its canonical name."""
    if getattr(obj, "keyword", ""):
        return obj.keyword
    name = KEYWORD_OF.get(type(obj), type(obj).__name__)
    if isinstance(obj, LoadBody):
        return f"{name}_{'XYZ'[obj.dof]}"
    if isinstance(obj, SectionSPH) and obj.user:
        return name + "_USER"
    return name


def field_error(obj, field, message, loc=None) -> InputError:
    """An InputError pointing at the card line of ``field`` (or at ``loc``)."""
    file, line = loc if loc is not None else obj.where(field)
    return InputError(message, file=file or None, line=line or None, keyword=keyword_name(obj),
                      field=field)


def _i64():
    return np.zeros(0, dtype=np.int64)


def _f64(*shape):
    return field(default_factory=lambda: np.zeros((0, *shape), dtype=np.float64))


def _ints():
    return field(default_factory=_i64)


# ----------------------------------------------------------------- controls

@keyword("CONTROL_TERMINATION")
@dataclass(kw_only=True)
class ControlTermination(Record):
    endtim: float = 0.0
    endcyc: int = 0
    dtmin: float = 0.0
    endeng: float = 0.0
    endmas: float = 1.0e8
    nosol: int = 0


@keyword("CONTROL_ENERGY")
@dataclass(kw_only=True)
class ControlEnergy(Record):
    # 1: not computed, 2: computed and included in the energy balance (LS-DYNA's defaults)
    hgen: int = 1
    rwen: int = 2
    slnten: int = 1
    rylen: int = 1
    irgen: int = 2
    maten: int = 1
    drlen: int = 1
    disen: int = 1


@keyword("CONTROL_TIMESTEP")
@dataclass(kw_only=True)
class ControlTimestep(Record):
    dtinit: float = 0.0
    tssfac: float = 0.9
    isdo: int = 0
    tslimt: float = 0.0
    dt2ms: float = 0.0
    lctm: int = 0
    erode: int = 0
    ms1st: int = 0
    dt2msf: float = 0.0
    dt2mslc: int = 0
    imscl: int = 0
    rmscl: float = 0.0
    emscl: float = 0.0
    ihdo: int = 0
    rmavg: float = 0.0
    igado: int = 0
    dtusr: float = 0.0
    dtdynv: float = 0.0


@keyword("CONTROL_SPH")
@dataclass(kw_only=True)
class ControlSPH(Record):
    ncbs: int = 1
    boxid: int = 0
    dt: float = 1.0e20
    idim: int = 3
    nmneigh: int = 150
    form: int = 0
    start: float = 0.0
    maxv: float = 1.0e15
    cont: int = 0
    deriv: int = 0
    ini: int = 0
    ishow: int = 0
    ierod: int = 0
    icont: int = 0
    iavis: int = 0
    isymp: int = 100
    ithk: int = 0
    istab: int = 0
    ql: float = 0.01
    sphsort: int = 0
    ishift: int = 0

    @property
    def dim(self) -> int:
        """Number of space dimensions (2 for plane strain and axisymmetry)."""
        return 3 if self.idim == 3 else 2


@keyword("CONTROL_BULK_VISCOSITY")
@dataclass(kw_only=True)
class ControlBulkViscosity(Record):
    q1: float = 1.5
    q2: float = 0.06
    type: int = 1
    btype: int = 0
    tstype: int = 0


# ----------------------------------------------------------------- sections, parts

@keyword("SECTION_SPH")
@dataclass(kw_only=True)
class SectionSPH(Record):
    secid: int
    cslh: float = 1.2
    hmin: float = 0.2
    hmax: float = 2.0
    sphini: float = 0.0
    death: float = 1.0e20
    start: float = 0.0
    sphkern: int = 0
    title: str = ""
    user: bool = False
    interaction: bool = False


@keyword("PART")
@dataclass(kw_only=True)
class Part(Record):
    pid: int
    secid: int
    mid: int = 0
    eosid: int = 0
    hgid: int = 0
    grav: int = 0
    adpopt: int = 0
    tmid: int = 0
    heading: str = ""
    # *PART_INERTIA: a rigid part's mass, centre, inertia tensor and initial velocity
    inertia: bool = False
    xc: float = 0.0
    yc: float = 0.0
    zc: float = 0.0
    tm: float = 0.0
    ircs: int = 0
    nodeid: int = 0
    ixx: float = 0.0
    ixy: float = 0.0
    ixz: float = 0.0
    iyy: float = 0.0
    iyz: float = 0.0
    izz: float = 0.0
    vtx: float = 0.0
    vty: float = 0.0
    vtz: float = 0.0
    vrx: float = 0.0
    vry: float = 0.0
    vrz: float = 0.0

    @property
    def title(self) -> str:
        return self.heading


# ----------------------------------------------------------------- materials

@keyword("MAT_NULL")
@dataclass(kw_only=True)
class MatNull(Record):
    """PC: a blank or zero pressure cutoff is stored as -inf (no cutoff)."""
    mid: int
    ro: float = 0.0
    pc: float = -math.inf
    mu: float = 0.0
    terod: float = 0.0
    cerod: float = 0.0
    ym: float = 0.0
    pr: float = 0.0
    title: str = ""
    needs_eos = True


@keyword("MAT_ELASTIC")
@dataclass(kw_only=True)
class MatElastic(Record):
    mid: int
    ro: float = 0.0
    e: float = 0.0
    pr: float = 0.0
    da: float = 0.0
    db: float = 0.0
    efunc: int = 0
    cnvt: float = 0.001
    iterlm: int = 3
    title: str = ""
    needs_eos = False


@keyword("MAT_PLASTIC_KINEMATIC")
@dataclass(kw_only=True)
class MatPlasticKinematic(Record):
    mid: int
    ro: float = 0.0
    e: float = 0.0
    pr: float = 0.0
    sigy: float = 0.0
    etan: float = 0.0
    beta: float = 0.0
    src: float = 0.0
    srp: float = 0.0
    fs: float = 0.0
    vp: float = 0.0
    title: str = ""
    needs_eos = False


@keyword("MAT_ISOTROPIC_ELASTIC_PLASTIC")
@dataclass(kw_only=True)
class MatIsotropicElasticPlastic(Record):
    """*MAT_012: shear modulus G, bulk modulus BULK, yield SIGY + ETAN eps_p."""
    mid: int
    ro: float = 0.0
    g: float = 0.0
    sigy: float = 0.0
    etan: float = 0.0
    bulk: float = 0.0
    title: str = ""
    needs_eos = False


@keyword("MAT_PIECEWISE_LINEAR_PLASTICITY")
@dataclass(kw_only=True)
class MatPiecewiseLinearPlasticity(Record):
    """*MAT_024: the yield curve is LCSS, else the EPS/ES table, else SIGY + E_p eps_p
    with E_p = E ETAN / (E - ETAN); Cowper-Symonds C, P."""
    mid: int
    ro: float = 0.0
    e: float = 0.0
    pr: float = 0.0
    sigy: float = 0.0
    etan: float = 0.0
    fail: float = 0.0
    tdel: float = 0.0
    c: float = 0.0
    p: float = 0.0
    lcss: int = 0
    lcsr: int = 0
    vp: float = 0.0
    lcf: int = 0
    eps: np.ndarray = field(default_factory=lambda: np.zeros(8))
    es: np.ndarray = field(default_factory=lambda: np.zeros(8))
    title: str = ""
    needs_eos = False


@keyword("MAT_JOHNSON_COOK")
@dataclass(kw_only=True)
class MatJohnsonCook(Record):
    """*MAT_015: sigma_y = (A + B eps_p^N)(1 + C ln eps_dot*)(1 - T*^M); damage
    D = sum d eps_p / eps_f, eps_f = (D1 + D2 exp(D3 sigma*))(1 + D4 ln eps_dot*)(1 + D5 T*)."""
    mid: int
    ro: float = 0.0
    g: float = 0.0
    e: float = 0.0
    pr: float = 0.0
    dtf: float = 0.0
    vp: float = 0.0
    rateop: float = 0.0
    a: float = 0.0
    b: float = 0.0
    n: float = 0.0
    c: float = 0.0
    m: float = 0.0
    tm: float = 0.0
    tr: float = 0.0
    epso: float = 1.0
    cp: float = 0.0
    pc: float = -math.inf
    spall: float = 2.0
    it: float = 0.0
    d1: float = 0.0
    d2: float = 0.0
    d3: float = 0.0
    d4: float = 0.0
    d5: float = 0.0
    c2: float = 0.0
    erod: float = 0.0
    efmin: float = 0.0
    numint: float = 0.0
    title: str = ""
    needs_eos = True


@keyword("MAT_ELASTIC_PLASTIC_HYDRO")
@dataclass(kw_only=True)
class MatElasticPlasticHydro(Record):
    """PC: zero is stored as -inf (no cutoff), as the manual documents."""
    mid: int
    ro: float = 0.0
    g: float = 0.0
    sigy: float = 0.0
    eh: float = 0.0
    pc: float = -math.inf
    fs: float = 0.0
    charl: float = 0.0
    eps: np.ndarray = field(default_factory=lambda: np.zeros(16))
    es: np.ndarray = field(default_factory=lambda: np.zeros(16))
    title: str = ""
    needs_eos = True


# ----------------------------------------------------------------- equations of state

@keyword("EOS_LINEAR_POLYNOMIAL")
@dataclass(kw_only=True)
class EosLinearPolynomial(Record):
    eosid: int
    c0: float = 0.0
    c1: float = 0.0
    c2: float = 0.0
    c3: float = 0.0
    c4: float = 0.0
    c5: float = 0.0
    c6: float = 0.0
    e0: float = 0.0
    v0: float = 1.0
    title: str = ""


@keyword("EOS_GRUNEISEN")
@dataclass(kw_only=True)
class EosGruneisen(Record):
    eosid: int
    c: float = 0.0
    s1: float = 0.0
    s2: float = 0.0
    s3: float = 0.0
    gamao: float = 0.0
    a: float = 0.0
    e0: float = 0.0
    v0: float = 1.0
    lcid: int = 0
    title: str = ""


@keyword("EOS_MURNAGHAN")
@dataclass(kw_only=True)
class EosMurnaghan(Record):
    eosid: int
    gamma: float = 0.0
    k0: float = 0.0
    v0: float = 1.0
    title: str = ""


@keyword("EOS_IDEAL_GAS")
@dataclass(kw_only=True)
class EosIdealGas(Record):
    eosid: int
    cv0: float = 0.0
    cp0: float = 0.0
    cl: float = 0.0
    cq: float = 0.0
    t0: float = 0.0
    v0: float = 1.0
    vc0: float = 0.0
    adiab: int = 0
    title: str = ""


# ----------------------------------------------------------------- tables

@dataclass(kw_only=True)
class _Rows(Record):
    """Where each table row came from, so checks can name FILE:LINE."""
    line: np.ndarray = _ints()
    file_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    files: tuple[str, ...] = ()

    def where(self, i: int) -> Loc:
        if len(self.line) == 0:
            return self.loc
        return self.files[int(self.file_index[i])], int(self.line[i])


@keyword("NODE")
@dataclass(kw_only=True)
class Nodes(_Rows):
    nid: np.ndarray = _ints()
    x: np.ndarray = _f64(3)
    tc: np.ndarray = _ints()
    rc: np.ndarray = _ints()

    def __len__(self):
        return len(self.nid)


@keyword("ELEMENT_SPH")
@dataclass(kw_only=True)
class SphElements(_Rows):
    """mass as read: a negative value is a volume (the _VOLUME option stores -|V|)."""
    nid: np.ndarray = _ints()
    pid: np.ndarray = _ints()
    mass: np.ndarray = _f64()

    def __len__(self):
        return len(self.nid)


@keyword("INITIAL_VELOCITY_NODE")
@dataclass(kw_only=True)
class InitialVelocityNodes(_Rows):
    nid: np.ndarray = _ints()
    v: np.ndarray = _f64(3)
    vr: np.ndarray = _f64(3)
    icid: np.ndarray = _ints()

    def __len__(self):
        return len(self.nid)


# ----------------------------------------------------------------- geometry helpers

@keyword("DEFINE_SPH_MESH_BOX")
@dataclass(kw_only=True)
class DefineSphMeshBox(Record):
    xmin: float = 0.0
    ymin: float = 0.0
    zmin: float = 0.0
    xlen: float = 0.0
    ylen: float = 0.0
    zlen: float = 0.0
    ipid: int = 0
    nx: int = 0
    ny: int = 0
    nz: int = 0
    idseg: int = 0
    sfsp: float = 0.0
    title: str = ""

    def count(self, idim: int) -> int:
        nz = self.nz if idim == 3 else 1
        return max(self.nx, 0) * max(self.ny, 0) * max(nz, 0)

    def cell_volume(self, idim: int) -> float:
        """Sub-cell volume; in 2D an area times unit depth."""
        v = (self.xlen / self.nx) * (self.ylen / self.ny)
        return v * (self.zlen / self.nz) if idim == 3 else v

    def centres(self, idim: int) -> np.ndarray:
        """Sub-cell centres, x varying fastest, then y, then z."""
        nz = self.nz if idim == 3 else 1
        xs = self.xmin + (np.arange(self.nx) + 0.5) * (self.xlen / self.nx)
        ys = self.ymin + (np.arange(self.ny) + 0.5) * (self.ylen / self.ny)
        if idim == 3:
            zs = self.zmin + (np.arange(nz) + 0.5) * (self.zlen / nz)
        else:
            zs = np.array([self.zmin])
        z, y, x = np.meshgrid(zs, ys, xs, indexing="ij")
        return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


@keyword("DEFINE_CURVE")
@dataclass(kw_only=True)
class DefineCurve(Record):
    """Scaled curve: abscissa SFA*(A+OFFA), ordinate SFO*(O+OFFO)."""
    lcid: int
    sidr: int = 0
    sfa: float = 1.0
    sfo: float = 1.0
    offa: float = 0.0
    offo: float = 0.0
    dattyp: int = 0
    lcint: int = 0
    title: str = ""
    a: np.ndarray = _f64()
    o: np.ndarray = _f64()

    def abscissa(self) -> np.ndarray:
        return self.sfa * (self.a + self.offa)

    def ordinate(self) -> np.ndarray:
        return self.sfo * (self.o + self.offo)

    def value(self, t):
        """Piecewise linear, held constant beyond the first and last points."""
        return np.interp(t, self.abscissa(), self.ordinate())


@keyword("DEFINE_BOX")
@dataclass(kw_only=True)
class DefineBox(Record):
    boxid: int
    xmn: float = 0.0
    xmx: float = 0.0
    ymn: float = 0.0
    ymx: float = 0.0
    zmn: float = 0.0
    zmx: float = 0.0
    title: str = ""

    def contains(self, x: np.ndarray) -> np.ndarray:
        lo = np.array([self.xmn, self.ymn, self.zmn])
        hi = np.array([self.xmx, self.ymx, self.zmx])
        return np.all((x >= lo) & (x <= hi), axis=1)


@keyword("DEFINE_COORDINATE_SYSTEM")
@dataclass(kw_only=True)
class DefineCoordinateSystem(Record):
    """A local system: origin O = (XO, YO, ZO), x axis from O towards L = (XL, YL, ZL), the
    point P = (XP, YP, ZP) in the local x-y plane on the side of +y; CIDL the system the
    points are given in (0 global)."""
    cid: int
    xo: float = 0.0
    yo: float = 0.0
    zo: float = 0.0
    xl: float = 0.0
    yl: float = 0.0
    zl: float = 0.0
    cidl: int = 0
    xp: float = 0.0
    yp: float = 0.0
    zp: float = 0.0
    title: str = ""

    def is_identity(self) -> bool:
        """The global axes: O at 0, L on +x, P in the x-y plane at y > 0, in global points."""
        return (self.cidl == 0 and self.xo == self.yo == self.zo == 0.0
                and self.xl > 0.0 and self.yl == self.zl == 0.0
                and self.yp > 0.0 and self.zp == 0.0)


# ----------------------------------------------------------------- loads, boundaries

@keyword("LOAD_BODY")
@dataclass(kw_only=True)
class LoadBody(Record):
    """dof: 0, 1, 2 for *LOAD_BODY_X, _Y, _Z."""
    dof: int
    lcid: int = 0
    sf: float = 1.0
    lciddr: int = 0
    xc: float = 0.0
    yc: float = 0.0
    zc: float = 0.0
    cid: int = 0


@keyword("LOAD_NODE_POINT")
@dataclass(kw_only=True)
class LoadNode(Record):
    """*LOAD_NODE_POINT (node NID) / _SET (node set NSID): SF x curve(LCID) on DOF 1-3 (a
    force along x, y, z) or 5-7 (a moment about x, y, z)."""
    nid: int = 0
    nsid: int = 0
    by_set: bool = False     # _SET: NSID names the nodes
    dof: int = 0
    lcid: int = 0
    sf: float = 1.0
    cid: int = 0
    m1: int = 0
    m2: int = 0
    m3: int = 0


@keyword("LOAD_SEGMENT")
@dataclass(kw_only=True)
class LoadSegment(Record):
    """*LOAD_SEGMENT: the pressure SF x curve(LCID) on the segment N1-N4 (N4 0 or N3: a
    triangle); positive pressure acts against the segment's right-hand normal."""
    lcid: int = 0
    sf: float = 1.0
    at: float = 0.0
    n1: int = 0
    n2: int = 0
    n3: int = 0
    n4: int = 0
    id: int = 0
    heading: str = ""


@keyword("LOAD_SEGMENT_SET")
@dataclass(kw_only=True)
class LoadSegmentSet(Record):
    """*LOAD_SEGMENT_SET: the pressure SF x curve(LCID) on every segment of *SET_SEGMENT
    SSID."""
    ssid: int = 0
    lcid: int = 0
    sf: float = 1.0
    at: float = 0.0
    id: int = 0
    heading: str = ""


@keyword("LOAD_SHELL_ELEMENT")
@dataclass(kw_only=True)
class LoadShell(Record):
    """*LOAD_SHELL_ELEMENT (shell EID) / _SET (*SET_SHELL ESID): the pressure SF x
    curve(LCID) on the shells' mid-surface, their nodes in the element's order."""
    eid: int = 0
    esid: int = 0
    by_set: bool = False     # _SET: ESID names the shells
    lcid: int = 0
    sf: float = 1.0
    at: float = 0.0


@keyword("DAMPING_GLOBAL")
@dataclass(kw_only=True)
class DampingGlobal(Record):
    """STX..SRZ scale the damping per direction; 0 means 1 (LS-DYNA's d3hsp prints the
    system damping scale factors as 0.1000E+01 when none is given)."""
    lcid: int = 0
    valdmp: float = 0.0
    stx: float = 1.0
    sty: float = 1.0
    stz: float = 1.0
    srx: float = 1.0
    sry: float = 1.0
    srz: float = 1.0


@keyword("BOUNDARY_SPH_SYMMETRY_PLANE")
@dataclass(kw_only=True)
class SymmetryPlane(Record):
    vtx: float = 0.0
    vty: float = 0.0
    vtz: float = 0.0
    vhx: float = 0.0
    vhy: float = 0.0
    vhz: float = 0.0


@keyword("BOUNDARY_SPC_NODE")
@dataclass(kw_only=True)
class SpcNode(Record):
    nid: int
    cid: int = 0
    dofx: int = 0
    dofy: int = 0
    dofz: int = 0
    dofrx: int = 0
    dofry: int = 0
    dofrz: int = 0
    id: int = 0
    heading: str = ""


@keyword("BOUNDARY_SPC_SET")
@dataclass(kw_only=True)
class SpcSet(Record):
    nsid: int
    cid: int = 0
    dofx: int = 0
    dofy: int = 0
    dofz: int = 0
    dofrx: int = 0
    dofry: int = 0
    dofrz: int = 0
    id: int = 0
    heading: str = ""


@dataclass(kw_only=True)
class ListSet(Record):
    """What *SET_NODE_LIST, *SET_PART_LIST and *SET_SHELL_LIST share: the set id and its
    attributes; a listed set's ids (the subclass's array) or, with _GENERATE, ``ranges`` of
    ids (the set is the ids in them that exist); the card line and column of each id."""
    sid: int
    da1: float = 0.0
    da2: float = 0.0
    da3: float = 0.0
    da4: float = 0.0
    solver: str = "MECH"
    generate: bool = False
    ranges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    member_line: np.ndarray = _ints()   # card line of each listed id
    member_col: np.ndarray = _ints()    # its column, 0 for ID1 .. 7 for ID8
    title: str = ""


@keyword("SET_NODE_LIST")
@dataclass(kw_only=True)
class NodeSet(ListSet):
    """Node ids (``nodes``; Scene.node_set)."""
    its: int = 0
    nodes: np.ndarray = _ints()


@keyword("SET_PART_LIST")
@dataclass(kw_only=True)
class PartSet(ListSet):
    parts: np.ndarray = _ints()


@keyword("SET_SHELL_LIST")
@dataclass(kw_only=True)
class ShellSet(ListSet):
    """Shell element ids (``shells``; Scene.shell_set)."""
    shells: np.ndarray = _ints()


@keyword("RIGIDWALL_PLANAR")
@dataclass(kw_only=True)
class RigidwallPlanar(Record):
    id: int = 0
    title: str = ""
    nsid: int = 0
    nsidex: int = 0
    boxid: int = 0
    offset: float = 0.0
    birth: float = 0.0
    death: float = 1.0e20
    rwksf: float = 1.0
    xt: float = 0.0
    yt: float = 0.0
    zt: float = 0.0
    xh: float = 0.0
    yh: float = 0.0
    zh: float = 0.0
    fric: float = 0.0
    wvel: float = 0.0

    def normal(self) -> np.ndarray:
        n = np.array([self.xh - self.xt, self.yh - self.yt, self.zh - self.zt], dtype=float)
        length = np.linalg.norm(n)
        return n / length if length > 0 else n


@keyword("INITIAL_VELOCITY")
@dataclass(kw_only=True)
class InitialVelocity(Record):
    nsid: int = 0
    nsidex: int = 0
    boxid: int = 0
    irigid: int = 0
    icid: int = 0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    vxr: float = 0.0
    vyr: float = 0.0
    vzr: float = 0.0
    vxe: float = 0.0
    vye: float = 0.0
    vze: float = 0.0
    vxre: float = 0.0
    vyre: float = 0.0
    vzre: float = 0.0


@keyword("INITIAL_VELOCITY_GENERATION")
@dataclass(kw_only=True)
class InitialVelocityGeneration(Record):
    """Translation plus a rigid rotation: v = (VX, VY, VZ) + OMEGA n x (x - c), n the unit
    axis (NX, NY, NZ) through c = (XC, YC, ZC). STYP 1 part set, 2 part, 3 node set; ID 0
    means every particle."""
    id: int = 0
    styp: int = 1
    omega: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    ivatn: int = 0
    icid: int = 0
    xc: float = 0.0
    yc: float = 0.0
    zc: float = 0.0
    nx: float = 0.0
    ny: float = 0.0
    nz: float = 0.0
    phase: int = 0
    irigid: int = 0

    def velocity(self, x: np.ndarray) -> np.ndarray:
        """Velocities (N, 3) at positions x (N, 3)."""
        v = np.tile(np.array([self.vx, self.vy, self.vz], dtype=np.float64), (len(x), 1))
        axis = np.array([self.nx, self.ny, self.nz], dtype=np.float64)
        length = np.linalg.norm(axis)
        if self.omega and length > 0:
            arm = x - np.array([self.xc, self.yc, self.zc])
            v += self.omega * np.cross(axis / length, arm)
        return v


# ----------------------------------------------------------------- structures

@keyword("SECTION_SHELL")
@dataclass(kw_only=True)
class SectionShell(Record):
    """T1..T4: the shell thickness at the nodes (their mean is the element's)."""
    secid: int
    elform: int = 0
    shrf: float = 1.0
    nip: float = 2.0
    propt: float = 1.0
    qr: float = 0.0
    icomp: int = 0
    setyp: int = 1
    t1: float = 0.0
    t2: float = 0.0
    t3: float = 0.0
    t4: float = 0.0
    nloc: float = 0.0
    marea: float = 0.0
    idof: float = 0.0
    edgset: int = 0
    title: str = ""

    @property
    def thickness(self) -> float:
        return 0.25 * (self.t1 + self.t2 + self.t3 + self.t4)


@keyword("SECTION_SOLID")
@dataclass(kw_only=True)
class SectionSolid(Record):
    secid: int
    elform: int = 1
    aet: int = 0
    title: str = ""

    thickness = 0.0


@keyword("HOURGLASS")
@dataclass(kw_only=True)
class Hourglass(Record):
    """The hourglass control a part names by HGID (LS-DYNA manual, *HOURGLASS): IHQ 0
    takes *CONTROL_HOURGLASS's IHQ (else 1), QM 0 its QH (else 0.1)."""
    hgid: int
    ihq: int = 0
    qm: float = 0.0
    ibq: int = 0
    q1: float = 1.5
    q2: float = 0.06
    qb: float = 0.0
    qw: float = 0.0
    title: str = ""


@keyword("CONTROL_HOURGLASS")
@dataclass(kw_only=True)
class ControlHourglass(Record):
    """The hourglass control of parts without an HGID (LS-DYNA manual,
    *CONTROL_HOURGLASS): IHQ 1, QH 0.1 by default."""
    ihq: int = 1
    qh: float = 0.1


@keyword("CONTROL_SHELL")
@dataclass(kw_only=True)
class ControlShell(Record):
    """The first card of *CONTROL_SHELL (LS-DYNA manual); ISTUPD 1 lets the thickness
    follow the membrane strain, ESORT 1 runs triangles as C0 triangles, THEORY is the
    formulation of a section whose ELFORM is 0."""
    wrpang: float = 20.0
    esort: int = 0
    irnxx: int = -1
    istupd: int = 0
    theory: int = 2
    bwc: int = 2
    miter: int = 1
    proj: int = 0


@keyword("ELEMENT_SHELL")
@dataclass(kw_only=True)
class ShellElements(_Rows):
    """n: four node ids per element (N3 = N4 for a triangle)."""
    eid: np.ndarray = _ints()
    pid: np.ndarray = _ints()
    n: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=np.int64))

    def __len__(self):
        return len(self.eid)


@keyword("ELEMENT_SOLID")
@dataclass(kw_only=True)
class SolidElements(_Rows):
    """n: eight node ids per element (repeated ids for tetrahedra, pentahedra)."""
    eid: np.ndarray = _ints()
    pid: np.ndarray = _ints()
    n: np.ndarray = field(default_factory=lambda: np.zeros((0, 8), dtype=np.int64))

    def __len__(self):
        return len(self.eid)


@keyword("MAT_RIGID")
@dataclass(kw_only=True)
class MatRigid(Record):
    """*MAT_020. CMO 1: CON1 / CON2 hold global translations / rotations (0 free, 1 x,
    2 y, 3 z, 4 x and y, 5 y and z, 6 z and x, 7 all)."""
    mid: int
    ro: float = 0.0
    e: float = 0.0
    pr: float = 0.0
    n: float = 0.0
    couple: float = 0.0
    m: float = 0.0
    alias: str = ""
    cmo: float = 0.0
    con1: float = 0.0
    con2: float = 0.0
    lco: float = 0.0
    a2: float = 0.0
    a3: float = 0.0
    v1: float = 0.0
    v2: float = 0.0
    v3: float = 0.0


@keyword("CONTACT_AUTOMATIC_NODES_TO_SURFACE")
@dataclass(kw_only=True)
class ContactNodesToSurface(Record):
    """*CONTACT_(AUTOMATIC_|ERODING_)NODES_TO_SURFACE: slave nodes (SPH particles) against
    master segments of rigid parts."""
    cid: int = 0
    heading: str = ""
    ssid: int = 0
    msid: int = 0
    sstyp: int = 0
    mstyp: int = 0
    sboxid: int = 0
    mboxid: int = 0
    spr: int = 0
    mpr: int = 0
    fs: float = 0.0
    fd: float = 0.0
    dc: float = 0.0
    vc: float = 0.0
    vdc: float = 0.0
    penchk: int = 0
    bt: float = 0.0
    dt: float = 1.0e20
    sfs: float = 1.0
    sfm: float = 1.0
    sst: float = 0.0
    mst: float = 0.0
    sfst: float = 1.0
    sfmt: float = 1.0
    fsf: float = 1.0
    vsf: float = 1.0
    isym: int = 0
    erosop: int = 0
    iadj: int = 0
    soft: int = 0
    sofscl: float = 0.1
    lcidab: int = 0
    maxpar: float = 1.025
    sbopt: float = 2.0
    depth: int = 2
    bsort: int = 0
    frcfrq: int = 1
    automatic: bool = False
    eroding: bool = False


@keyword("SET_SEGMENT")
@dataclass(kw_only=True)
class SegmentSet(Record):
    """*SET_SEGMENT: segments as node ids N1-N4 (N3 = N4 a triangle; N3 = N4 = 0 a line of a
    2D scene), with the card line of each."""
    sid: int
    da1: float = 0.0
    da2: float = 0.0
    da3: float = 0.0
    da4: float = 0.0
    solver: str = "MECH"
    n: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=np.int64))
    member_line: np.ndarray = _ints()
    title: str = ""


@keyword("CONSTRAINED_RIGID_BODIES")
@dataclass(kw_only=True)
class RigidBodies(Record):
    """*CONSTRAINED_RIGID_BODIES: rigid part PIDS joins rigid part PIDM, one body."""
    pidm: int
    pids: int
    iflag: int = 0


@keyword("CONSTRAINED_EXTRA_NODES_NODE")
@dataclass(kw_only=True)
class ExtraNodes(Record):
    """*CONSTRAINED_EXTRA_NODES_NODE / _SET: nodes that move with rigid part PID."""
    pid: int
    nid: int = 0
    nsid: int = 0
    iflag: int = 0


@keyword("BOUNDARY_PRESCRIBED_MOTION_RIGID")
@dataclass(kw_only=True)
class PrescribedMotionRigid(Record):
    """*BOUNDARY_PRESCRIBED_MOTION_RIGID: DOF 1-3 translation x, y, z, 5-7 rotation about
    x, y, z; VAD 0 velocity, 1 acceleration, 2 displacement (curve LCID x SF)."""
    pid: int
    dof: int = 0
    vad: int = 0
    lcid: int = 0
    sf: float = 1.0
    vid: int = 0
    death: float = 1.0e28
    birth: float = 0.0
    id: int = 0
    heading: str = ""


@keyword("DATABASE_HISTORY_NODE")
@dataclass(kw_only=True)
class HistoryRequest(Record):
    """*DATABASE_HISTORY_NODE / _NODE_SET / _SPH / _SPH_SET: the nodes (or particles) whose
    time histories NODOUT / SPHOUT write; ``sets``: the ids are node sets."""
    kind: str = "node"
    sets: bool = False
    ids: np.ndarray = _ints()
    id_line: np.ndarray = _ints()


@keyword("DATABASE_BINARY_D3DUMP")
@dataclass(kw_only=True)
class DatabaseDump(Record):
    """*DATABASE_BINARY_D3DUMP, _RUNRSF: a checkpoint every CYCL cycles."""
    cycl: float = 0.0
    lcdt: int = 0
    beam: int = 0
    npltc: int = 0
    psetid: int = 0


@keyword("CONTROL_CONTACT")
@dataclass(kw_only=True)
class ControlContact(Record):
    """*CONTROL_CONTACT, its first card: SLSFAC scales SOFT 0's segment stiffness."""
    slsfac: float = 0.1
    rwpnal: float = 0.0
    islchk: int = 1
    shlthk: int = 0
    penopt: int = 1
    thkchg: int = 0
    orien: int = 1
    enmass: int = 0


@keyword("DATABASE_RCFORC")
@dataclass(kw_only=True)
class DatabaseAscii(Record):
    """*DATABASE_RCFORC, *DATABASE_RBDOUT: the output interval."""
    dt: float = 0.0
    binary: int = 1
    lcur: int = 0
    ioopt: int = 1


# ----------------------------------------------------------------- output requests

@keyword("DATABASE_BINARY_D3PLOT")
@dataclass(kw_only=True)
class DatabaseBinaryD3plot(Record):
    dt: float = 0.0
    lcdt: int = 0
    beam: int = 0
    npltc: int = 0
    psetid: int = 0
    ioopt: int = 0
    rate: float = 0.0
    cutoff: float = 0.0
    window: float = 0.0
    type: int = 0
    pset: int = 0


@keyword("DATABASE_GLSTAT")
@dataclass(kw_only=True)
class DatabaseGlstat(Record):
    dt: float = 0.0
    binary: int = 1
    lcur: int = 0
    ioopt: int = 1


Material = (MatNull | MatElastic | MatPlasticKinematic | MatElasticPlasticHydro
            | MatIsotropicElasticPlastic | MatPiecewiseLinearPlasticity | MatJohnsonCook
            | MatRigid)
Eos = EosLinearPolynomial | EosGruneisen | EosMurnaghan | EosIdealGas
