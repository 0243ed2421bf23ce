"""Declarations of every keyword sphdyna reads. Adding a keyword = adding an entry here."""

from __future__ import annotations

import numpy as np

from sphdyna.model import keywords as m

from .cards import A, Card, F, I, Keyword, R, Store, UNUSED


class FieldProblem(Exception):
    """Raised by a build hook; the reader adds FILE:LINE and the keyword."""

    def __init__(self, field, message, row=None):
        super().__init__(message)
        self.field = field
        self.message = message
        self.row = row


def card(*fields, **kw):
    return Card(tuple(fields), **kw)


# ----------------------------------------------------------------- build hooks

def _nodes(v):
    return dict(nid=v["nid"], x=np.column_stack([v["x"], v["y"], v["z"]]),
                tc=v["tc"], rc=v["rc"], line=v["_line"])


def _sph_elements(v):
    nid, pid, mass, nend, line = v["nid"], v["pid"], v["mass"], v["nend"], v["_line"]
    if v.get("volume"):
        mass = -np.abs(mass)
    gen = nend > 0
    if gen.any():
        bad = gen & (nend < nid)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise FieldProblem("nend", f"NEND {nend[i]} is smaller than NID {nid[i]}", row=i)
        counts = np.where(gen, nend - nid + 1, 1)
        total = int(counts.sum())
        start = np.repeat(nid, counts)
        # offset of each generated id within its row's run
        first = np.cumsum(counts) - counts
        step = np.arange(total, dtype=np.int64) - np.repeat(first, counts)
        return dict(nid=start + step, pid=np.repeat(pid, counts),
                    mass=np.repeat(mass, counts), line=np.repeat(line, counts))
    return dict(nid=nid, pid=pid, mass=mass, line=line)


def _initial_velocity_nodes(v):
    return dict(nid=v["nid"], v=np.column_stack([v["vx"], v["vy"], v["vz"]]),
                vr=np.column_stack([v["vxr"], v["vyr"], v["vzr"]]),
                icid=v["icid"], line=v["_line"])


def _curve(v):
    if len(v["a"]) == 0:
        raise FieldProblem("a1", "the curve has no points")
    out = dict(v)
    out["a"], out["o"] = v["a"], v["o"]
    return out


def _id_list(v, names):
    if not names:
        return np.zeros(0, dtype=np.int64)
    ids = np.column_stack([v[n] for n in names]).ravel()
    return ids[ids != 0]


def _id_ranges(v, names):
    begins = np.column_stack([v[b] for b in names[0::2]]).ravel()
    ends = np.column_stack([v[e] for e in names[1::2]]).ravel()
    used = (begins != 0) | (ends != 0)
    begins, ends = begins[used], ends[used]
    bad = ends < begins
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FieldProblem("e1", f"range {begins[i]}..{ends[i]} ends before it begins")
    if len(begins) == 0:
        return np.zeros(0, dtype=np.int64)
    return np.concatenate([np.arange(b, e + 1, dtype=np.int64) for b, e in zip(begins, ends)])


LIST8 = tuple(f"id{i}" for i in range(1, 9))
RANGE8 = tuple(n for i in range(1, 5) for n in (f"b{i}", f"e{i}"))


def _node_set(v):
    out = dict(v)
    out["nodes"] = _id_ranges(v, RANGE8) if v.get("generate") else _id_list(v, LIST8)
    return out


def _part_set(v):
    out = dict(v)
    out["parts"] = _id_ranges(v, RANGE8) if v.get("generate") else _id_list(v, LIST8)
    return out


def _mat010(v):
    out = dict(v)
    out["eps"] = np.array([v[f"eps{i}"] for i in range(1, 17)], dtype=np.float64)
    out["es"] = np.array([v[f"es{i}"] for i in range(1, 17)], dtype=np.float64)
    return out


def _body_load_parts(v):
    return v["psid"]


# ----------------------------------------------------------------- shared card layouts

SECTION_SPH_CARD = card(
    I("secid", required=True, doc="section id"),
    R("cslh", doc="smoothing length multiplier (>= 1)"),
    R("hmin", doc="lower bound factor on h"),
    R("hmax", doc="upper bound factor on h"),
    R("sphini", doc="initial h (0 = computed)"),
    R("death", zero=True, doc="section SPH end time"),
    R("start", doc="section SPH start time"),
    I("sphkern", doc="kernel (0 cubic spline)"),
)

def _set_card(its):
    fields = [I("sid", required=True), R("da1"), R("da2"), R("da3"), R("da4"),
              A("solver", default="MECH")]
    if its:
        fields.append(I("its"))
    return card(*fields)


SPC_DOFS = (I("cid"), I("dofx"), I("dofy"), I("dofz"), I("dofrx"), I("dofry"), I("dofrz"))


def _load_body(dof):
    return Keyword(
        f"LOAD_BODY_{'XYZ'[dof]}", m.LoadBody, store=Store("list", "body_loads"),
        cards=(card(I("lcid", required=True), R("sf", zero=True), I("lciddr"),
                    R("xc"), R("yc"), R("zc"), I("cid")),),
        extra={"dof": dof}, doc=f"body acceleration in {'xyz'[dof]} (base-acceleration convention)",
    )


def _set_keywords(prefix, model, attr, its, build):
    out = []
    for generate in (False, True):
        table = tuple(I(n, default=0) for n in (RANGE8 if generate else LIST8))
        out.append(Keyword(
            prefix + ("_GENERATE" if generate else ""), model,
            cards=(_set_card(its),), table=table, title_option=True,
            store=Store("dict", attr, "sid"), extra={"generate": generate}, build=build,
        ))
    return out


DECLARATIONS: list[Keyword] = [
    Keyword("CONTROL_TERMINATION", m.ControlTermination, store=Store("single", "termination"),
            cards=(card(R("endtim"), I("endcyc"), R("dtmin"), R("endeng"),
                        R("endmas", zero=True), I("nosol")),)),
    Keyword("CONTROL_TIMESTEP", m.ControlTimestep, store=Store("single", "timestep"),
            cards=(card(R("dtinit"), R("tssfac", zero=True), I("isdo"), R("tslimt"),
                        R("dt2ms"), I("lctm"), I("erode"), I("ms1st")),
                   card(R("dt2msf"), I("dt2mslc"), I("imscl"), UNUSED(), UNUSED(),
                        R("rmscl"), R("emscl"), I("ihdo"), optional=True),
                   card(R("rmavg"), I("igado"), R("dtusr"), R("dtdynv"), optional=True))),
    Keyword("CONTROL_SPH", m.ControlSPH, store=Store("single", "sph"),
            cards=(card(I("ncbs", zero=True), I("boxid"), R("dt", zero=True),
                        I("idim", zero=True), I("nmneigh", zero=True), I("form"),
                        R("start"), R("maxv")),
                   card(I("cont"), I("deriv"), I("ini"), I("ishow"), I("ierod"),
                        I("icont"), I("iavis"), I("isymp", zero=True), optional=True),
                   card(I("ithk"), I("istab"), R("ql"), UNUSED(), I("sphsort"),
                        I("ishift"), optional=True))),
    Keyword("CONTROL_BULK_VISCOSITY", m.ControlBulkViscosity,
            store=Store("single", "bulk_viscosity"),
            cards=(card(R("q1"), R("q2"), I("type", zero=True), I("btype"), I("tstype")),)),

    Keyword("SECTION_SPH", m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True),
    Keyword("SECTION_SPH_USER", m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True, extra={"user": True},
            doc="h from the user hook named by `$ sphdyna: user_h = module:function`"),
    Keyword("SECTION_SPH_INTERACTION", m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True, extra={"interaction": True},
            doc="read as *SECTION_SPH"),

    Keyword("PART", m.Part, store=Store("dict", "parts", "pid"),
            cards=(card(A("heading", 70), raw=True),
                   card(I("pid", required=True), I("secid", required=True), I("mid", required=True),
                        I("eosid"), I("hgid"), I("grav"), I("adpopt"), I("tmid")))),

    Keyword("MAT_NULL", m.MatNull, aliases=("MAT_009",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("pc", zero=True), R("mu"),
                        R("terod"), R("cerod"), R("ym"), R("pr")),)),
    Keyword("MAT_ELASTIC", m.MatElastic, aliases=("MAT_001",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("e"), R("pr"), R("da"), R("db"),
                        UNUSED(), UNUSED()),
                   card(I("efunc"), R("cnvt", zero=True), I("iterlm", zero=True), optional=True))),
    Keyword("MAT_PLASTIC_KINEMATIC", m.MatPlasticKinematic, aliases=("MAT_003",),
            title_option=True, store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("e"), R("pr"), R("sigy"),
                        R("etan"), R("beta")),
                   card(R("src"), R("srp"), R("fs"), R("vp"), optional=True))),
    Keyword("MAT_ELASTIC_PLASTIC_HYDRO", m.MatElasticPlasticHydro, aliases=("MAT_010",),
            title_option=True, store=Store("dict", "materials", "mid"), build=_mat010,
            cards=(card(I("mid", required=True), R("ro"), R("g"), R("sigy"), R("eh"),
                        R("pc", zero=True), R("fs"), R("charl")),
                   card(*(R(f"eps{i}", default=0.0) for i in range(1, 9)), optional=True),
                   card(*(R(f"eps{i}", default=0.0) for i in range(9, 17)), optional=True),
                   card(*(R(f"es{i}", default=0.0) for i in range(1, 9)), optional=True),
                   card(*(R(f"es{i}", default=0.0) for i in range(9, 17)), optional=True))),

    Keyword("EOS_LINEAR_POLYNOMIAL", m.EosLinearPolynomial, aliases=("EOS_001",),
            title_option=True, store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True), *(R(f"c{i}") for i in range(7))),
                   card(R("e0"), R("v0", zero=True), optional=True))),
    Keyword("EOS_GRUNEISEN", m.EosGruneisen, aliases=("EOS_004",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True), R("c"), R("s1"), R("s2"), R("s3"),
                        R("gamao"), R("a"), R("e0")),
                   card(R("v0", zero=True), UNUSED(), I("lcid"), optional=True))),
    Keyword("EOS_MURNAGHAN", m.EosMurnaghan, aliases=("EOS_019",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True), R("gamma"), R("k0"), R("v0", zero=True)),)),
    Keyword("EOS_IDEAL_GAS", m.EosIdealGas, aliases=("EOS_012",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True), R("cv0"), R("cp0"), R("cl"), R("cq"),
                        R("t0"), R("v0", zero=True), R("vc0")),
                   card(I("adiab"), optional=True))),

    Keyword("NODE", m.Nodes, store=Store("table", "nodes"), build=_nodes,
            table=(I("nid", 8, required=True), R("x", 16, default=0.0), R("y", 16, default=0.0),
                   R("z", 16, default=0.0), I("tc", 8, default=0), I("rc", 8, default=0))),
    Keyword("ELEMENT_SPH", m.SphElements, store=Store("table", "sph_elements"),
            build=_sph_elements,
            table=(I("nid", 8, required=True), I("pid", 8, required=True),
                   R("mass", 16, default=0.0), I("nend", 8, default=0))),
    Keyword("ELEMENT_SPH_VOLUME", m.SphElements, store=Store("table", "sph_elements"),
            build=_sph_elements, extra={"volume": True},
            doc="MASS is a volume; mass = RO x volume",
            table=(I("nid", 8, required=True), I("pid", 8, required=True),
                   R("mass", 16, default=0.0), I("nend", 8, default=0))),
    Keyword("INITIAL_VELOCITY_NODE", m.InitialVelocityNodes,
            store=Store("table", "initial_velocity_nodes"), build=_initial_velocity_nodes,
            table=(I("nid", required=True), *(R(n, default=0.0) for n in
                                              ("vx", "vy", "vz", "vxr", "vyr", "vzr")),
                   I("icid", default=0))),

    Keyword("DEFINE_SPH_MESH_BOX", m.DefineSphMeshBox, store=Store("list", "mesh_boxes"),
            title_option=True,
            cards=(card(R("xmin"), R("ymin"), R("zmin"), R("xlen"), R("ylen"), R("zlen")),
                   card(I("ipid", required=True), I("nx"), I("ny"), I("nz"), UNUSED(),
                        I("idseg"), R("sfsp")))),
    Keyword("DEFINE_CURVE", m.DefineCurve, store=Store("dict", "curves", "lcid"),
            title_option=True, build=_curve,
            cards=(card(I("lcid", required=True), I("sidr"), R("sfa", zero=True),
                        R("sfo", zero=True), R("offa"), R("offo"), I("dattyp"), I("lcint")),),
            table=(R("a", 20, default=0.0), R("o", 20, default=0.0))),
    Keyword("DEFINE_BOX", m.DefineBox, store=Store("dict", "boxes", "boxid"), title_option=True,
            cards=(card(I("boxid", required=True), R("xmn"), R("xmx"), R("ymn"), R("ymx"),
                        R("zmn"), R("zmx")),)),

    _load_body(0), _load_body(1), _load_body(2),
    Keyword("LOAD_BODY_PARTS", None, store=Store("value", "body_load_parts"),
            build=_body_load_parts, cards=(card(I("psid", required=True)),)),
    Keyword("DAMPING_GLOBAL", m.DampingGlobal, store=Store("single", "damping"),
            cards=(card(I("lcid"), R("valdmp"), R("stx"), R("sty"), R("stz"),
                        R("srx"), R("sry"), R("srz")),)),
    Keyword("BOUNDARY_SPH_SYMMETRY_PLANE", m.SymmetryPlane,
            store=Store("list", "symmetry_planes"), repeat=True,
            doc="each card is one plane",
            cards=(card(R("vtx"), R("vty"), R("vtz"), R("vhx"), R("vhy"), R("vhz")),)),
    Keyword("BOUNDARY_SPC_NODE", m.SpcNode, store=Store("list", "spc_nodes"), repeat=True,
            id_option=True, cards=(card(I("nid", required=True), *SPC_DOFS),)),
    Keyword("BOUNDARY_SPC_SET", m.SpcSet, store=Store("list", "spc_sets"), repeat=True,
            id_option=True, cards=(card(I("nsid", required=True), *SPC_DOFS),)),
    *_set_keywords("SET_NODE_LIST", m.NodeSet, "node_sets", True, _node_set),
    *_set_keywords("SET_PART_LIST", m.PartSet, "part_sets", False, _part_set),
    Keyword("RIGIDWALL_PLANAR", m.RigidwallPlanar, store=Store("list", "rigidwalls"),
            id_option=True, id_fields=("id", "title"),
            cards=(card(I("nsid"), I("nsidex"), I("boxid"), R("offset"), R("birth"),
                        R("death", zero=True), R("rwksf", zero=True)),
                   card(R("xt"), R("yt"), R("zt"), R("xh"), R("yh"), R("zh"),
                        R("fric"), R("wvel")))),
    Keyword("INITIAL_VELOCITY", m.InitialVelocity, store=Store("list", "initial_velocities"),
            cards=(card(I("nsid"), I("nsidex"), I("boxid"), I("irigid"), I("icid")),
                   card(R("vx"), R("vy"), R("vz"), R("vxr"), R("vyr"), R("vzr")),
                   card(R("vxe"), R("vye"), R("vze"), R("vxre"), R("vyre"), R("vzre"),
                        when=lambda v: v["nsidex"] > 0, when_doc="only when NSIDEX > 0"))),
    Keyword("DATABASE_BINARY_D3PLOT", m.DatabaseBinaryD3plot, store=Store("single", "d3plot"),
            cards=(card(R("dt"), I("lcdt"), I("beam"), I("npltc"), I("psetid")),
                   card(I("ioopt"), R("rate"), R("cutoff"), R("window"), I("type"), I("pset"),
                        optional=True))),
    Keyword("DATABASE_GLSTAT", m.DatabaseGlstat, store=Store("single", "glstat"),
            cards=(card(R("dt"), I("binary", zero=True), I("lcur"), I("ioopt", zero=True)),)),
]


def _registry():
    reg = {}
    for kw in DECLARATIONS:
        for name in (kw.name, *kw.aliases):
            assert name not in reg, name
            reg[name] = kw
    return reg


KEYWORDS: dict[str, Keyword] = _registry()

# Keywords that only steer LS-DYNA's own output or bookkeeping: sphdyna writes its
# own output, so they are skipped with one warning. Prefixes end with "_".
OUTPUT_ONLY = (
    "DATABASE_", "CONTROL_OUTPUT", "CONTROL_CPU", "CONTROL_ENERGY", "CONTROL_PARALLEL",
    "CONTROL_MPP_", "COMMENT",
)


def is_output_only(name: str) -> bool:
    for p in OUTPUT_ONLY:
        if name == p or (p.endswith("_") and name.startswith(p)) \
                or name.startswith(p + "_"):
            return True
    return False
