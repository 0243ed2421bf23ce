"""Declarations of every keyword sphdyna reads. Adding a keyword = adding an entry here."""

from __future__ import annotations

import numpy as np

from sphdyna.model import keywords as m

from .cards import A, Card, I, Keyword, R, Store, UNUSED


class FieldProblem(Exception):
    """Raised by a build hook; the reader adds FILE:LINE and the keyword."""

    def __init__(self, field, message, row=None, line=None):
        super().__init__(message)
        self.field = field
        self.message = message
        self.row = row
        self.line = line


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
    """Listed ids (zeros dropped), with the row line and column of each."""
    if not names or len(v[names[0]]) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    ids = np.column_stack([v[n] for n in names])
    rows, cols = np.nonzero(ids)
    return ids[rows, cols], np.asarray(v["_line"])[rows], cols


def _id_ranges(v, names):
    """(begin, end) pairs; LS-DYNA's set is the ids in them that exist, so they stay ranges
    (resolved by Scene.node_set / part_set) and a range may be as wide as the deck likes."""
    begins = np.column_stack([v[b] for b in names[0::2]]).ravel()
    ends = np.column_stack([v[e] for e in names[1::2]]).ravel()
    lines = np.repeat(np.asarray(v["_line"]), len(names) // 2)
    used = (begins != 0) | (ends != 0)
    begins, ends, lines = begins[used], ends[used], lines[used]
    bad = ends < begins
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FieldProblem("e1", f"range {begins[i]}..{ends[i]} ends before it begins",
                           line=int(lines[i]))
    return np.column_stack([begins, ends]).astype(np.int64).reshape(-1, 2)


LIST8 = tuple(f"id{i}" for i in range(1, 9))
RANGE8 = tuple(n for i in range(1, 5) for n in (f"b{i}", f"e{i}"))


def _set(v, attr):
    out = dict(v)
    if v.get("generate"):
        out["ranges"] = _id_ranges(v, RANGE8)
    else:
        out[attr], out["member_line"], out["member_col"] = _id_list(v, LIST8)
    return out


def _history(v):
    out = {k: val for k, val in v.items() if k not in LIST8}
    out["ids"], out["id_line"], _ = _id_list(v, LIST8)
    return out


def _node_set(v):
    return _set(v, "nodes")


def _part_set(v):
    return _set(v, "parts")


def _mat010(v):
    out = dict(v)
    out["eps"] = np.array([v[f"eps{i}"] for i in range(1, 17)], dtype=np.float64)
    out["es"] = np.array([v[f"es{i}"] for i in range(1, 17)], dtype=np.float64)
    return out


def _mat024(v):
    out = dict(v)
    out["eps"] = np.array([v[f"eps{i}"] for i in range(1, 9)], dtype=np.float64)
    out["es"] = np.array([v[f"es{i}"] for i in range(1, 9)], dtype=np.float64)
    return out


def _shell_elements(v):
    n = np.column_stack([v[f"n{i}"] for i in range(1, 5)]).astype(np.int64)
    tri = n[:, 3] == 0
    n[tri, 3] = n[tri, 2]       # a blank N4 is a triangle, as N3 = N4
    return dict(eid=v["eid"], pid=v["pid"], n=n, line=v["_line"])


def _solid_elements(v):
    n = np.column_stack([v[f"n{i}"] for i in range(1, 9)]).astype(np.int64)
    if len(n) and np.any(n[:, 3] == 0):
        i = int(np.flatnonzero(n[:, 3] == 0)[0])
        raise FieldProblem("n4", "a solid element needs at least four nodes (N1-N8 on the "
                           "element's line; the two-line ten-node format is not read)", row=i)
    for k in range(4, 8):       # blank trailing nodes repeat the last one given
        blank = n[:, k] == 0
        n[blank, k] = n[blank, k - 1]
    return dict(eid=v["eid"], pid=v["pid"], n=n, line=v["_line"])


def _segment_set(v):
    out = {k: val for k, val in v.items() if k not in ("n1", "n2", "n3", "n4", "a1", "a2",
                                                       "a3", "a4")}
    n = np.column_stack([v[f"n{i}"] for i in range(1, 5)]).astype(np.int64).reshape(-1, 4)
    out["n"] = n
    out["member_line"] = np.asarray(v["_line"], dtype=np.int64)
    return out


def _body_load_parts(v):
    return v["psid"]


# ----------------------------------------------------------------- shared card layouts

# LS-DYNA reads 0 in CSLH, HMIN and HMAX as the default: R12.2.1's d3hsp of a deck with
# HMIN = HMAX = 0.0 prints "Minimum smoothing length 0.2000E+00, Maximum 0.2000E+01"
SECTION_SPH_CARD = card(
    I("secid", required=True, doc="section id"),
    R("cslh", zero=True, doc="smoothing length multiplier (>= 1)"),
    R("hmin", zero=True, doc="lower bound factor on h"),
    R("hmax", zero=True, doc="upper bound factor on h"),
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
                        R("start"), R("maxv", zero=True)),
                   card(I("cont"), I("deriv"), I("ini"), I("ishow"), I("ierod"),
                        I("icont"), I("iavis"), I("isymp", zero=True), optional=True),
                   card(I("ithk"), I("istab"), R("ql", zero=True), UNUSED(), I("sphsort"),
                        I("ishift"), optional=True))),
    Keyword("CONTROL_BULK_VISCOSITY", m.ControlBulkViscosity,
            store=Store("single", "bulk_viscosity"),
            cards=(card(R("q1", zero=True), R("q2", zero=True), I("type", zero=True),
                        I("btype"), I("tstype")),)),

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

    Keyword("PART_INERTIA", m.Part, store=Store("dict", "parts", "pid"),
            extra={"inertia": True},
            cards=(card(A("heading", 70), raw=True),
                   card(I("pid", required=True), I("secid", required=True), I("mid", required=True),
                        I("eosid"), I("hgid"), I("grav"), I("adpopt"), I("tmid")),
                   card(R("xc"), R("yc"), R("zc"), R("tm"), I("ircs"), I("nodeid")),
                   card(R("ixx"), R("ixy"), R("ixz"), R("iyy"), R("iyz"), R("izz")),
                   card(R("vtx"), R("vty"), R("vtz"), R("vrx"), R("vry"), R("vrz")))),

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
    Keyword("MAT_ISOTROPIC_ELASTIC_PLASTIC", m.MatIsotropicElasticPlastic,
            aliases=("MAT_012",), title_option=True, store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("g"), R("sigy"), R("etan"),
                        R("bulk")),)),
    Keyword("MAT_PIECEWISE_LINEAR_PLASTICITY", m.MatPiecewiseLinearPlasticity,
            aliases=("MAT_024",), title_option=True, store=Store("dict", "materials", "mid"),
            build=_mat024,
            cards=(card(I("mid", required=True), R("ro"), R("e"), R("pr"), R("sigy"),
                        R("etan"), R("fail"), R("tdel")),
                   card(R("c"), R("p"), I("lcss"), I("lcsr"), R("vp"), I("lcf"),
                        optional=True),
                   card(*(R(f"eps{i}", default=0.0) for i in range(1, 9)), optional=True),
                   card(*(R(f"es{i}", default=0.0) for i in range(1, 9)), optional=True))),
    Keyword("MAT_JOHNSON_COOK", m.MatJohnsonCook, aliases=("MAT_015",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("g"), R("e"), R("pr"), R("dtf"),
                        R("vp"), R("rateop")),
                   card(R("a"), R("b"), R("n"), R("c"), R("m"), R("tm"), R("tr"),
                        R("epso", zero=True)),
                   card(R("cp"), R("pc", zero=True), R("spall", zero=True), R("it"), R("d1"),
                        R("d2"), R("d3"), R("d4")),
                   card(R("d5"), R("c2"), R("erod"), R("efmin"), R("numint"),
                        optional=True))),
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
            cards=(card(I("lcid"), R("valdmp"), *(R(n, zero=True) for n in
                                                  ("stx", "sty", "stz", "srx", "sry", "srz"))),)),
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
    Keyword("SET_SEGMENT", m.SegmentSet, store=Store("dict", "segment_sets", "sid"),
            title_option=True, build=_segment_set,
            cards=(card(I("sid", required=True), R("da1"), R("da2"), R("da3"), R("da4"),
                        A("solver", default="MECH")),),
            table=(I("n1", required=True), I("n2", required=True), I("n3", default=0),
                   I("n4", default=0), R("a1", default=0.0), R("a2", default=0.0),
                   R("a3", default=0.0), R("a4", default=0.0))),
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
    Keyword("INITIAL_VELOCITY_GENERATION", m.InitialVelocityGeneration,
            store=Store("list", "velocity_generations"),
            cards=(card(I("id"), I("styp", zero=True), R("omega"), R("vx"), R("vy"), R("vz"),
                        I("ivatn"), I("icid")),
                   card(R("xc"), R("yc"), R("zc"), R("nx"), R("ny"), R("nz"), I("phase"),
                        I("irigid")))),

    # structures: rigid parts and their contact with the particles
    Keyword("SECTION_SHELL", m.SectionShell, store=Store("dict", "structure_sections", "secid"),
            title_option=True,
            cards=(card(I("secid", required=True), I("elform"), R("shrf", zero=True),
                        R("nip", zero=True), R("propt", zero=True), R("qr"), I("icomp"),
                        I("setyp", zero=True)),
                   card(R("t1"), R("t2"), R("t3"), R("t4"), R("nloc"), R("marea"), R("idof"),
                        I("edgset")))),
    Keyword("SECTION_SOLID", m.SectionSolid, store=Store("dict", "structure_sections", "secid"),
            title_option=True, cards=(card(I("secid", required=True), I("elform", zero=True),
                                           I("aet")),)),
    Keyword("ELEMENT_SHELL", m.ShellElements, store=Store("table", "shell_elements"),
            build=_shell_elements,
            table=(I("eid", 8, required=True), I("pid", 8, required=True),
                   *(I(f"n{i}", 8, default=0, required=i <= 3) for i in range(1, 5)),
                   *(I(f"n{i}", 8, default=0) for i in range(5, 9)))),
    Keyword("ELEMENT_SOLID", m.SolidElements, store=Store("table", "solid_elements"),
            build=_solid_elements,
            table=(I("eid", 8, required=True), I("pid", 8, required=True),
                   *(I(f"n{i}", 8, default=0) for i in range(1, 9)))),
    Keyword("MAT_RIGID", m.MatRigid, aliases=("MAT_020",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True), R("ro"), R("e"), R("pr"), R("n"),
                        R("couple"), R("m"), A("alias")),
                   card(R("cmo"), R("con1"), R("con2")),
                   card(R("lco"), R("a2"), R("a3"), R("v1"), R("v2"), R("v3"),
                        optional=True))),
    *(Keyword(name, m.ContactNodesToSurface, store=Store("list", "contacts"),
              id_option=True, title_is_id=True, id_fields=("cid", "heading"),
              extra={"automatic": "AUTOMATIC" in name, "eroding": "ERODING" in name},
              cards=(card(I("ssid"), I("msid"), I("sstyp"), I("mstyp"), I("sboxid"),
                          I("mboxid"), I("spr"), I("mpr")),
                     card(R("fs"), R("fd"), R("dc"), R("vc"), R("vdc"), I("penchk"), R("bt"),
                          R("dt", zero=True), optional=True),
                     card(R("sfs", zero=True), R("sfm", zero=True), R("sst"), R("mst"),
                          R("sfst", zero=True), R("sfmt", zero=True), R("fsf", zero=True),
                          R("vsf", zero=True), optional=True),
                     *((card(I("isym"), I("erosop"), I("iadj"), optional=True),)
                       if "ERODING" in name else ()),
                     card(I("soft"), R("sofscl", zero=True), I("lcidab"), R("maxpar", zero=True),
                          R("sbopt", zero=True), I("depth", zero=True), I("bsort"),
                          I("frcfrq", zero=True), optional=True)),
              lenient=True)
      for name in ("CONTACT_AUTOMATIC_NODES_TO_SURFACE", "CONTACT_NODES_TO_SURFACE",
                   "CONTACT_ERODING_NODES_TO_SURFACE")),
    # its cards past the first hold options of element-to-element contact only
    Keyword("CONTROL_CONTACT", m.ControlContact, store=Store("single", "contact_control"),
            lenient=True,
            cards=(card(R("slsfac", zero=True), R("rwpnal"), I("islchk", zero=True),
                        I("shlthk"), I("penopt", zero=True), I("thkchg"),
                        I("orien", zero=True), I("enmass")),)),
    Keyword("CONSTRAINED_RIGID_BODIES", m.RigidBodies, store=Store("list", "rigid_merges"),
            repeat=True, cards=(card(I("pidm", required=True), I("pids", required=True),
                                     I("iflag")),)),
    Keyword("CONSTRAINED_EXTRA_NODES_NODE", m.ExtraNodes, store=Store("list", "extra_nodes"),
            repeat=True, cards=(card(I("pid", required=True), I("nid", required=True),
                                     I("iflag")),)),
    Keyword("CONSTRAINED_EXTRA_NODES_SET", m.ExtraNodes, store=Store("list", "extra_nodes"),
            repeat=True, cards=(card(I("pid", required=True), I("nsid", required=True),
                                     I("iflag")),)),
    Keyword("BOUNDARY_PRESCRIBED_MOTION_RIGID", m.PrescribedMotionRigid,
            store=Store("list", "prescribed_motions"), repeat=True, id_option=True,
            cards=(card(I("pid", required=True), I("dof"), I("vad"), I("lcid"),
                        R("sf", zero=True), I("vid"), R("death", zero=True), R("birth")),)),
    *(Keyword(name, m.DatabaseAscii, store=Store("single", attr),
              cards=(card(R("dt"), I("binary"), I("lcur"), I("ioopt")),))
      for name, attr in (("DATABASE_RCFORC", "rcforc"), ("DATABASE_RBDOUT", "rbdout"),
                         ("DATABASE_NODOUT", "nodout"), ("DATABASE_SPHOUT", "sphout"),
                         ("DATABASE_MATSUM", "matsum"), ("DATABASE_RWFORC", "rwforc"))),
    *(Keyword(name, m.DatabaseDump, store=Store("single", attr),
              cards=(card(R("cycl"), I("lcdt"), I("beam"), I("npltc"), I("psetid")),))
      for name, attr in (("DATABASE_BINARY_D3DUMP", "d3dump"),
                         ("DATABASE_BINARY_RUNRSF", "runrsf"))),
    *(Keyword(name, m.HistoryRequest, store=Store("list", "history_requests"),
              extra={"kind": kind, "sets": sets}, build=_history,
              table=tuple(I(n, default=0) for n in LIST8))
      for name, kind, sets in (("DATABASE_HISTORY_NODE", "node", False),
                               ("DATABASE_HISTORY_NODE_SET", "node", True),
                               ("DATABASE_HISTORY_SPH", "sph", False),
                               ("DATABASE_HISTORY_SPH_SET", "sph", True))),

    # controls read only to learn whether they ask for anything in an SPH scene
    *(Keyword(name, None, lenient=True, inert=(
        "idrflg", lambda v: v["idrflg"] != 0, "dynamic relaxation (IDRFLG {v}) is not modelled",
        "dynamic relaxation is off (IDRFLG 0)"),
        cards=(card(I("nrcyck"), R("drtol"), R("drfctr"), R("drterm"), R("tssfdr"),
                    I("irelal"), R("edttl"), I("idrflg")),))
      for name in ("CONTROL_DYNAMIC_RELAXATION", "CONTROL_DAMPING")),
    Keyword("CONTROL_SOLUTION", None, lenient=True, inert=(
        "soln", lambda v: v["soln"] != 0, "a thermal solution (SOLN {v}) is not modelled",
        "structural analysis only (SOLN 0)"), cards=(card(I("soln")),)),
    Keyword("CONTROL_IMPLICIT_GENERAL", None, lenient=True, inert=(
        "imflag", lambda v: v["imflag"] != 0, "implicit analysis (IMFLAG {v}) is not modelled",
        "explicit analysis (IMFLAG 0)"), cards=(card(I("imflag"), R("dt0")),)),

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

# Keywords that change nothing in a scene sphdyna can run: read, skipped and named in one
# warning. A prefix ends with "_". The first match wins.
SKIPPED: tuple[tuple[str, str], ...] = (
    ("DATABASE_", "output requests of LS-DYNA's own files; sphdyna writes its own output"),
    ("CONTROL_OUTPUT", "output controls"),
    ("CONTROL_CPU", "CPU-time limit"),
    ("CONTROL_ENERGY", "energy reporting; sphdyna always computes its energy balance"),
    ("CONTROL_PARALLEL", "parallel options; threads are set by NUMBA_NUM_THREADS"),
    ("CONTROL_MPP_", "MPP decomposition options"),
    ("COMMENT", "comment"),
    ("CONTROL_SHELL", "shell element controls; shells here belong to rigid parts and are never "
     "integrated"),
    ("CONTROL_SOLID", "solid element controls; solid elements here belong to rigid parts and "
     "are never integrated"),
    ("CONTROL_HOURGLASS", "hourglass control of elements; SPH particles have no hourglass "
     "modes"),
    ("HOURGLASS", "hourglass control of elements; SPH particles have no hourglass modes"),
    ("CONTROL_ACCURACY", "element stress-update and implicit accuracy options"),
    ("CONTROL_STRUCTURED", "writes LS-DYNA's structured input file"),
    ("CONTROL_RIGID", "rigid-body controls of joints and switching; rigid parts here carry "
     "neither"),
    ("CONTROL_ADAPTIVE", "shell adaptivity"),
    ("CONTROL_THERMAL_", "thermal solver controls; no thermal solution runs (SOLN 0)"),
    ("MAT_THERMAL_", "thermal materials serve a thermal solution only; none runs (SOLN 0)"),
)

# Why a keyword that is neither declared nor skipped is refused. First match wins.
REFUSED: tuple[tuple[str, str], ...] = (
    ("SECTION_", "only SPH sections and the shell and solid sections of rigid parts are "
     "modelled"),
    ("ELEMENT_", "only SPH, shell and solid elements are modelled"),
    ("MAT_", "this material model is not modelled"),
    ("EOS_", "this equation of state is not modelled"),
    ("CONTACT_", "only SPH-to-surface contact (*CONTACT_AUTOMATIC_NODES_TO_SURFACE, "
     "_NODES_TO_SURFACE, _ERODING_NODES_TO_SURFACE) is modelled"),
    ("BOUNDARY_PRESCRIBED_MOTION", "only the prescribed motion of rigid parts "
     "(*BOUNDARY_PRESCRIBED_MOTION_RIGID) is modelled"),
    ("CONSTRAINED_", "constraints are not modelled"),
    ("INITIAL_", "this initial condition is not modelled"),
    ("LOAD_", "this load is not modelled"),
    ("PART_", "this part option is not modelled"),
    ("DEFINE_SPH_", "this SPH particle definition is not modelled"),
    ("DEFINE_", "this definition is not modelled"),
    ("SET_", "this kind of set is not modelled"),
    ("BOUNDARY_", "this boundary condition is not modelled"),
    ("RIGIDWALL_", "only flat, fixed walls (*RIGIDWALL_PLANAR, _ID) are modelled"),
    ("DAMPING_", "this damping is not modelled"),
    ("INCLUDE_", "only a plain *INCLUDE is modelled"),
    ("ALE_", "ALE is not modelled"),
)
REFUSED_DEFAULT = "keyword not modelled by sphdyna; it would change the physics"

# Ids defined by refused keywords of these families, so a *PART that names one is not
# reported as a dangling reference on top of the keyword itself.
DEFINES = (("SECTION_", "sections"), ("MAT_", "materials"), ("EOS_", "eos"),
           ("PART_", "parts"))


def _first(table, name):
    for p, why in table:
        if name == p or (p.endswith("_") and name.startswith(p)) or name.startswith(p + "_"):
            return why
    return None


def skip_reason(name: str) -> str | None:
    return _first(SKIPPED, name)


def refusal_reason(name: str) -> str:
    return _first(REFUSED, name) or REFUSED_DEFAULT
