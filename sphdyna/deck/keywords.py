"""Declarations of every keyword sphdyna reads. Adding a keyword = adding an entry here.

A field's ``doc`` is what it means, as docs/keywords.md prints it (``python -m
sphdyna.deck.doc``); a keyword's canonical name is the one its model dataclass declares
(``@keyword`` in model/keywords.py), and ``declare`` takes it from there.
"""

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


# a CID or ICID: the global axes, spelled 0 or as a *DEFINE_COORDINATE_SYSTEM equal to them
LOCAL_SYSTEM = "local coordinate system (0 or an identity *DEFINE_COORDINATE_SYSTEM)"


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


def _shell_set(v):
    return _set(v, "shells")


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

def declare(model, **kw) -> Keyword:
    """The keyword ``model`` holds, under the name model/keywords.py gives it (@keyword)."""
    return Keyword(m.KEYWORD_OF[model], model, **kw)


# LS-DYNA reads 0 in CSLH, HMIN and HMAX as the default: R12.2.1's d3hsp of a deck with
# HMIN = HMAX = 0.0 prints "Minimum smoothing length 0.2000E+00, Maximum 0.2000E+01"
SECTION_SPH_CARD = card(
    I("secid", required=True, doc="section id"),
    R("cslh", zero=True, doc="h0 multiplier on the nearest-neighbour distance (>= 1)"),
    R("hmin", zero=True, doc="lower bound: h >= HMIN x h0"),
    R("hmax", zero=True, doc="upper bound: h <= HMAX x h0"),
    R("sphini", doc="initial h given directly (0 = computed)"),
    R("death", zero=True, doc="SPH end time of the section"),
    R("start", doc="SPH start time of the section"),
    I("sphkern", doc="kernel: 0 cubic, 1 quintic, 2 quadratic, 3 quartic"),
)

PART_CARDS = (
    card(A("heading", 70, doc="title"), raw=True),
    card(I("pid", required=True, doc="part id"), I("secid", required=True, doc="section id"),
         I("mid", required=True, doc="material id"), I("eosid", doc="equation of state id"),
         I("hgid", doc="hourglass id (unused by SPH)"), I("grav", doc="gravity option"),
         I("adpopt", doc="adaptivity (unused)"), I("tmid", doc="thermal material (unused)")),
)

SPH_ELEMENT_ROW = (
    I("nid", 8, required=True, doc="node id"), I("pid", 8, required=True, doc="part id"),
    R("mass", 16, default=0.0, doc="mass (> 0) or volume (< 0)"),
    I("nend", 8, default=0, doc="last id of a generated range NID..NEND"),
)

STEP_OPTION = "mass-scaling / step option"
PLASTIC_STRAIN, YIELD_STRESS = "effective plastic strain", "yield stress"
DAMPING_SCALE = "damping scale"
LOAD_DOF = "1-3 force along x, y, z; 5-7 moment about x, y, z (shell nodes)"
ARRIVAL = "arrival time: no pressure before it (0 only)"
LIST8_FIELDS = tuple(I(n, default=0, doc="member id") for n in LIST8)
RANGE8_FIELDS = tuple(I(n, default=0, doc="range begin" if n[0] == "b" else "range end")
                      for n in RANGE8)


def _set_card(its):
    fields = [I("sid", required=True, doc="set id"), R("da1", doc="attribute"),
              R("da2", doc="attribute"), R("da3", doc="attribute"), R("da4", doc="attribute"),
              A("solver", default="MECH", doc="solver name")]
    if its:
        fields.append(I("its", doc="set option"))
    return card(*fields)


SPC_DOFS = (I("cid", doc=LOCAL_SYSTEM), I("dofx", doc="1 = x fixed"),
            I("dofy", doc="1 = y fixed"), I("dofz", doc="1 = z fixed"),
            I("dofrx", doc="rotation (unused)"), I("dofry", doc="rotation (unused)"),
            I("dofrz", doc="rotation (unused)"))


def _load_body(dof):
    return Keyword(
        f"{m.KEYWORD_OF[m.LoadBody]}_{'XYZ'[dof]}", m.LoadBody, store=Store("list", "body_loads"),
        cards=(card(I("lcid", required=True, doc="acceleration curve"),
                    R("sf", zero=True, doc="scale on the curves"),
                    I("lciddr", doc="dynamic relaxation curve"), R("xc", doc="rotation centre"),
                    R("yc", doc="rotation centre"), R("zc", doc="rotation centre"),
                    I("cid", doc=LOCAL_SYSTEM)),),
        extra={"dof": dof}, doc=f"body acceleration in {'xyz'[dof]} (base-acceleration convention)",
    )


def _set_keywords(model, attr, its, build):
    out = []
    for generate in (False, True):
        out.append(Keyword(
            m.KEYWORD_OF[model] + ("_GENERATE" if generate else ""), model,
            cards=(_set_card(its),), table=RANGE8_FIELDS if generate else LIST8_FIELDS,
            title_option=True, store=Store("dict", attr, "sid"), extra={"generate": generate},
            build=build,
        ))
    return out


DECLARATIONS: list[Keyword] = [
    declare(m.ControlTermination, store=Store("single", "termination"),
            cards=(card(R("endtim", doc="end time of the run"),
                        I("endcyc", doc="end cycle (0 = none)"),
                        R("dtmin", doc="stop when the step falls below DTMIN x initial step"),
                        R("endeng", doc="end (normally) when the energy ratio is more than "
                          "ENDENG percent from 1 (0: never)"),
                        R("endmas", zero=True, doc="mass change limit"),
                        I("nosol", doc="no solution (check only)")),)),
    declare(m.ControlEnergy, store=Store("single", "energy"),
            cards=(card(I("hgen", zero=True, doc="hourglass energy: 1 not computed, 2 in the "
                          "balance (SPH particles have none)"),
                        I("rwen", zero=True, doc="stonewall energy of *RIGIDWALL_PLANAR: 1 "
                          "left out of the energy ratio, 2 in it"),
                        I("slnten", zero=True, doc="sliding interface energy: 1 not computed, "
                          "2 in the balance"),
                        I("rylen", zero=True, doc="damping energy of *DAMPING_GLOBAL: 1 left out "
                          "of the energy ratio, 2 in it (without this card it is in)"),
                        I("irgen", zero=True, doc="initial reference geometry energy "
                          "(*INITIAL_FOAM_REFERENCE_GEOMETRY)"),
                        I("maten", zero=True, doc="detailed material energies"),
                        I("drlen", zero=True, doc="drilling energy (implicit)"),
                        I("disen", zero=True, doc="dissipation energy (implicit)")),)),
    declare(m.ControlTimestep, store=Store("single", "timestep"),
            cards=(card(R("dtinit", doc="initial step (0 = automatic)"),
                        R("tssfac", zero=True, doc="time step scale factor"),
                        I("isdo", doc="shell step option (unused)"),
                        R("tslimt", doc="shell step limit (unused)"),
                        R("dt2ms", doc="mass-scaling step (unused)"),
                        I("lctm", doc="curve limiting the maximum step"),
                        I("erode", doc="1 = erode particles that force a step below the minimum"),
                        I("ms1st", doc="mass scaling at first step only (unused)")),
                   card(R("dt2msf", doc=STEP_OPTION), I("dt2mslc", doc=STEP_OPTION),
                        I("imscl", doc=STEP_OPTION), UNUSED(), UNUSED(),
                        R("rmscl", doc=STEP_OPTION), R("emscl", doc=STEP_OPTION),
                        I("ihdo", doc=STEP_OPTION), optional=True),
                   card(R("rmavg", doc=STEP_OPTION), I("igado", doc=STEP_OPTION),
                        R("dtusr", doc=STEP_OPTION), R("dtdynv", doc=STEP_OPTION),
                        optional=True))),
    declare(m.ControlSPH, store=Store("single", "sph"),
            cards=(card(I("ncbs", zero=True, doc="cycles between re-sorts in LS-DYNA"),
                        I("boxid", doc="*DEFINE_BOX limiting the domain"),
                        R("dt", zero=True, doc="time at which SPH stops"),
                        I("idim", zero=True, doc="3 = 3D, 2 = plane strain, -2 = axisymmetric"),
                        I("nmneigh", zero=True,
                          doc="initial neighbours per particle (memory hint)"),
                        I("form", doc="particle formulation"),
                        R("start", doc="time at which SPH starts"),
                        R("maxv", zero=True, doc="particles faster are deactivated: each stops "
                          "where it is and no longer interacts")),
                   card(I("cont", doc="1 = no interaction between different SPH parts"),
                        I("deriv", doc="dh/dt law (0 or 1)"),
                        I("ini", doc="initial h algorithm"),
                        I("ishow", doc="display of deactivated particles"),
                        I("ierod", doc="erosion treatment"),
                        I("icont", doc="contact of deactivated particles"),
                        I("iavis", doc="0 = Monaghan artificial viscosity, 1 = bulk viscosity"),
                        I("isymp", zero=True, doc="ghost particle memory, % of particles"),
                        optional=True),
                   card(I("ithk", doc="contact thickness option"),
                        I("istab", doc="FORM=12 stabilisation"),
                        R("ql", zero=True, doc="FORM=12 quasi-linear coefficient"), UNUSED(),
                        I("sphsort", doc="implicit node ordering"),
                        I("ishift", doc="1 = particle shifting"), optional=True))),
    declare(m.ControlBulkViscosity, store=Store("single", "bulk_viscosity"),
            cards=(card(R("q1", zero=True, doc="quadratic viscosity coefficient"),
                        R("q2", zero=True, doc="linear viscosity coefficient"),
                        I("type", zero=True, doc="viscosity type"),
                        I("btype", doc="beam viscosity type"),
                        I("tstype", doc="thick shell viscosity")),)),

    declare(m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True),
    Keyword("SECTION_SPH_USER", m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True, extra={"user": True},
            doc="h from the user hook named by `$ sphdyna: user_h = module:function`"),
    Keyword("SECTION_SPH_INTERACTION", m.SectionSPH, store=Store("dict", "sections", "secid"),
            cards=(SECTION_SPH_CARD,), title_option=True, extra={"interaction": True},
            doc="read as *SECTION_SPH"),

    declare(m.Part, store=Store("dict", "parts", "pid"), cards=PART_CARDS),
    Keyword("PART_INERTIA", m.Part, store=Store("dict", "parts", "pid"),
            extra={"inertia": True},
            cards=(*PART_CARDS,
                   card(R("xc", doc="centre of mass"), R("yc", doc="centre of mass"),
                        R("zc", doc="centre of mass"), R("tm"), I("ircs"), I("nodeid")),
                   card(R("ixx"), R("ixy"), R("ixz"), R("iyy"), R("iyz"), R("izz")),
                   card(R("vtx", doc="initial translational velocity"),
                        R("vty", doc="initial translational velocity"),
                        R("vtz", doc="initial translational velocity"),
                        R("vrx"), R("vry"), R("vrz")))),

    declare(m.MatNull, aliases=("MAT_009",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"),
                        R("pc", zero=True, doc="pressure cutoff (<= 0)"),
                        R("mu", doc="viscosity coefficient"),
                        R("terod", doc="tensile erosion V/V0 (0 = off)"),
                        R("cerod", doc="compressive erosion V/V0 (0 = off)"),
                        R("ym", doc="Young's modulus (null beams/shells)"),
                        R("pr", doc="Poisson's ratio")),)),
    declare(m.MatElastic, aliases=("MAT_001",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("e", doc="Young's modulus"),
                        R("pr", doc="Poisson's ratio"), R("da", doc="axial damping (beams)"),
                        R("db", doc="bending damping (beams)"), UNUSED(), UNUSED()),
                   card(I("efunc", doc="modulus function (E < 0)"),
                        R("cnvt", zero=True, doc="convergence tolerance"),
                        I("iterlm", zero=True, doc="iteration limit"), optional=True))),
    declare(m.MatPlasticKinematic, aliases=("MAT_003",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("e", doc="Young's modulus"),
                        R("pr", doc="Poisson's ratio"), R("sigy", doc="yield stress"),
                        R("etan", doc="tangent modulus"),
                        R("beta", doc="hardening parameter (0 kinematic, 1 isotropic)")),
                   card(R("src", doc="Cowper-Symonds C"), R("srp", doc="Cowper-Symonds P"),
                        R("fs", doc="effective plastic strain at failure (0 = never)"),
                        R("vp", doc="viscoplastic option"), optional=True))),
    declare(m.MatIsotropicElasticPlastic, aliases=("MAT_012",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("g", doc="shear modulus"),
                        R("sigy", doc="yield stress"), R("etan", doc="tangent modulus"),
                        R("bulk")),)),
    declare(m.MatPiecewiseLinearPlasticity, aliases=("MAT_024",), title_option=True,
            store=Store("dict", "materials", "mid"), build=_mat024,
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("e", doc="Young's modulus"),
                        R("pr", doc="Poisson's ratio"), R("sigy", doc="yield stress"),
                        R("etan", doc="tangent modulus"),
                        R("fail", doc="effective plastic strain at failure (0 or >= 1e20 = "
                          "never)"),
                        R("tdel")),
                   card(R("c", doc="Cowper-Symonds C"), R("p", doc="Cowper-Symonds P"),
                        I("lcss"), I("lcsr"), R("vp", doc="viscoplastic option"), I("lcf"),
                        optional=True),
                   card(*(R(f"eps{i}", default=0.0, doc=PLASTIC_STRAIN) for i in range(1, 9)),
                        optional=True),
                   card(*(R(f"es{i}", default=0.0, doc=YIELD_STRESS) for i in range(1, 9)),
                        optional=True))),
    declare(m.MatJohnsonCook, aliases=("MAT_015",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("g", doc="shear modulus"),
                        R("e", doc="Young's modulus"), R("pr", doc="Poisson's ratio"),
                        R("dtf"), R("vp", doc="viscoplastic option"), R("rateop")),
                   card(R("a"), R("b"), R("n"), R("c", doc="strain-rate constant"), R("m"),
                        R("tm"), R("tr"), R("epso", zero=True)),
                   card(R("cp"), R("pc", zero=True, doc="pressure cutoff (<= 0)"),
                        R("spall", zero=True), R("it"), R("d1"), R("d2"), R("d3"), R("d4")),
                   card(R("d5"), R("c2", doc="optional strain-rate parameter"),
                        R("erod"), R("efmin"), R("numint"), optional=True))),
    declare(m.MatElasticPlasticHydro, aliases=("MAT_010",), title_option=True,
            store=Store("dict", "materials", "mid"), build=_mat010,
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("g", doc="shear modulus"),
                        R("sigy", doc="yield stress"), R("eh", doc="plastic hardening modulus"),
                        R("pc", zero=True, doc="pressure cutoff (<= 0)"),
                        R("fs", doc="effective plastic strain at failure (0 = never)"),
                        R("charl", doc="characteristic length")),
                   *(card(*(R(f"{name}{i}", default=0.0, doc=doc) for i in range(first, first + 8)),
                          optional=True)
                     for name, doc in (("eps", PLASTIC_STRAIN), ("es", YIELD_STRESS))
                     for first in (1, 9)))),

    declare(m.EosLinearPolynomial, aliases=("EOS_001",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True, doc="equation of state id"),
                        R("c0", doc="polynomial coefficient"),
                        R("c1", doc="polynomial coefficient (bulk modulus)"),
                        R("c2", doc="polynomial coefficient"),
                        R("c3", doc="polynomial coefficient"), R("c4", doc="energy coefficient"),
                        R("c5", doc="energy coefficient"), R("c6", doc="energy coefficient")),
                   card(R("e0", doc="initial internal energy per reference volume"),
                        R("v0", zero=True, doc="initial relative volume"), optional=True))),
    declare(m.EosGruneisen, aliases=("EOS_004",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True, doc="equation of state id"),
                        R("c", doc="us-up intercept (sound speed)"), R("s1", doc="us-up slope"),
                        R("s2", doc="us-up quadratic coefficient"),
                        R("s3", doc="us-up cubic coefficient"), R("gamao", doc="Gruneisen gamma"),
                        R("a", doc="first-order volume correction to gamma"),
                        R("e0", doc="initial internal energy per reference volume")),
                   card(R("v0", zero=True, doc="initial relative volume"), UNUSED(),
                        I("lcid", doc="curve id"), optional=True))),
    declare(m.EosMurnaghan, aliases=("EOS_019",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True, doc="equation of state id"),
                        R("gamma", doc="exponent"), R("k0", doc="reference bulk modulus"),
                        R("v0", zero=True, doc="initial relative volume")),)),
    declare(m.EosIdealGas, aliases=("EOS_012",), title_option=True,
            store=Store("dict", "eos", "eosid"),
            cards=(card(I("eosid", required=True, doc="equation of state id"),
                        R("cv0", doc="specific heat at constant volume"),
                        R("cp0", doc="specific heat at constant pressure"),
                        R("cl", doc="linear T coefficient of the heats"),
                        R("cq", doc="quadratic T coefficient of the heats"),
                        R("t0", doc="initial temperature"),
                        R("v0", zero=True, doc="initial relative volume"),
                        R("vc0", doc="co-volume")),
                   card(I("adiab", doc="1 = adiabatic law"), optional=True))),

    declare(m.Nodes, store=Store("table", "nodes"), build=_nodes,
            table=(I("nid", 8, required=True, doc="node id"),
                   R("x", 16, default=0.0, doc="coordinate"),
                   R("y", 16, default=0.0, doc="coordinate"),
                   R("z", 16, default=0.0, doc="coordinate"),
                   I("tc", 8, default=0, doc="translational constraint"),
                   I("rc", 8, default=0, doc="rotational constraint"))),
    declare(m.SphElements, store=Store("table", "sph_elements"), build=_sph_elements,
            table=SPH_ELEMENT_ROW),
    Keyword("ELEMENT_SPH_VOLUME", m.SphElements, store=Store("table", "sph_elements"),
            build=_sph_elements, extra={"volume": True},
            doc="MASS is a volume; mass = RO x volume", table=SPH_ELEMENT_ROW),
    declare(m.InitialVelocityNodes, store=Store("table", "initial_velocity_nodes"),
            build=_initial_velocity_nodes,
            table=(I("nid", required=True, doc="node id"),
                   *(R(n, default=0.0, doc="velocity") for n in ("vx", "vy", "vz")),
                   *(R(n, default=0.0, doc="angular velocity") for n in ("vxr", "vyr", "vzr")),
                   I("icid", default=0, doc=LOCAL_SYSTEM))),

    declare(m.DefineSphMeshBox, store=Store("list", "mesh_boxes"), title_option=True,
            cards=(card(R("xmin", doc="box corner"), R("ymin", doc="box corner"),
                        R("zmin", doc="box corner"), R("xlen", doc="box edge length"),
                        R("ylen", doc="box edge length"), R("zlen", doc="box edge length")),
                   card(I("ipid", required=True, doc="part of the generated particles"),
                        I("nx", doc="particles along x"), I("ny", doc="particles along y"),
                        I("nz", doc="particles along z"), UNUSED(),
                        I("idseg", doc="trimming segment set (0 only)"),
                        R("sfsp", doc="IDSEG distance scale")))),
    declare(m.DefineCurve, store=Store("dict", "curves", "lcid"), title_option=True,
            build=_curve,
            cards=(card(I("lcid", required=True, doc="curve id"),
                        I("sidr", doc="dynamic relaxation flag"),
                        R("sfa", zero=True, doc="abscissa scale"),
                        R("sfo", zero=True, doc="ordinate scale"),
                        R("offa", doc="abscissa offset"), R("offo", doc="ordinate offset"),
                        I("dattyp", doc="data type"),
                        I("lcint", doc="points for discretisation")),),
            table=(R("a", 20, default=0.0, doc="abscissa"),
                   R("o", 20, default=0.0, doc="ordinate"))),
    declare(m.DefineBox, store=Store("dict", "boxes", "boxid"), title_option=True,
            cards=(card(I("boxid", required=True, doc="box id"), R("xmn", doc="box bound"),
                        R("xmx", doc="box bound"), R("ymn", doc="box bound"),
                        R("ymx", doc="box bound"), R("zmn", doc="box bound"),
                        R("zmx", doc="box bound")),)),

    declare(m.DefineCoordinateSystem, store=Store("dict", "coordinate_systems", "cid"),
            title_option=True,
            doc="read; a system no CID or ICID names changes nothing (its points are never "
                "used), so it is ignored. A CID or ICID may name one that is the identity "
                "(origin 0, L on the +x axis, P in the x-y plane at y > 0, CIDL 0): its "
                "components are the global ones. A reference to any other system is refused "
                "at the card and field that make it: local coordinate systems are not "
                "modelled",
            cards=(card(I("cid", required=True, doc="coordinate system id"),
                        R("xo", doc="origin"), R("yo", doc="origin"), R("zo", doc="origin"),
                        R("xl", doc="a point on the local x axis"),
                        R("yl", doc="a point on the local x axis"),
                        R("zl", doc="a point on the local x axis"),
                        I("cidl", doc="the system the points are given in (0 global)")),
                   card(R("xp", doc="a point in the local x-y plane"),
                        R("yp", doc="a point in the local x-y plane"),
                        R("zp", doc="a point in the local x-y plane"), optional=True))),

    _load_body(0), _load_body(1), _load_body(2),
    Keyword("LOAD_BODY_PARTS", None, store=Store("value", "body_load_parts"),
            build=_body_load_parts,
            cards=(card(I("psid", required=True, doc="part set the body loads act on")),)),
    *(Keyword(name, m.LoadNode, store=Store("list", "node_loads"), repeat=True,
              extra={"by_set": name.endswith("_SET")},
              cards=(card(ids, I("dof", required=True, doc=LOAD_DOF),
                          I("lcid", required=True, doc="curve of the load against time"),
                          R("sf", zero=True, doc="scale on the curve (0: 1)"),
                          I("cid", doc=LOCAL_SYSTEM),
                          I("m1", doc="follower node 1"),
                          I("m2", doc="follower node 2"), I("m3", doc="follower node 3")),))
      for name, ids in (
          ("LOAD_NODE_POINT", I("nid", required=True, doc="node of a deformable part")),
          ("LOAD_NODE_SET", I("nsid", required=True, doc="node set, nodes of deformable "
                              "parts")))),
    declare(m.LoadSegment, store=Store("list", "segment_loads"), repeat=True, id_option=True,
            doc="pressure on a segment of a deformable part's nodes, following it; "
                "positive against the normal N1 N2 N3 (N4) by the right-hand rule",
            cards=(card(I("lcid", required=True, doc="curve of the pressure against time"),
                        R("sf", zero=True, doc="scale on the curve (0: 1)"),
                        R("at", doc=ARRIVAL),
                        I("n1", required=True, doc="segment node"),
                        I("n2", required=True, doc="segment node"),
                        I("n3", required=True, doc="segment node"),
                        I("n4", doc="segment node (0 or N3: a triangle)")),)),
    declare(m.LoadSegmentSet, store=Store("list", "segment_set_loads"), repeat=True,
            id_option=True, doc="pressure on every segment of a *SET_SEGMENT, as "
            "*LOAD_SEGMENT",
            cards=(card(I("ssid", required=True, doc="*SET_SEGMENT of deformable parts' nodes"),
                        I("lcid", required=True, doc="curve of the pressure against time"),
                        R("sf", zero=True, doc="scale on the curve (0: 1)"),
                        R("at", doc=ARRIVAL)),)),
    *(Keyword(name, m.LoadShell, store=Store("list", "shell_loads"), repeat=True,
              extra={"by_set": name.endswith("_SET")},
              doc="pressure on shells of deformable parts, on the mid-surface, positive "
                  "against the element's normal (nodes in the element's order)",
              cards=(card(ids, I("lcid", required=True, doc="curve of the pressure against "
                                 "time"),
                          R("sf", zero=True, doc="scale on the curve (0: 1)"),
                          R("at", doc=ARRIVAL)),))
      for name, ids in (
          ("LOAD_SHELL_ELEMENT", I("eid", required=True, doc="shell element of a deformable "
                                   "part")),
          ("LOAD_SHELL_SET", I("esid", required=True, doc="*SET_SHELL of deformable parts' "
                               "shells")))),
    declare(m.DampingGlobal, store=Store("single", "damping"),
            cards=(card(I("lcid", doc="curve id"), R("valdmp", doc="damping constant"),
                        *(R(n, zero=True, doc=DAMPING_SCALE) for n in
                          ("stx", "sty", "stz", "srx", "sry", "srz"))),)),
    declare(m.SymmetryPlane, store=Store("list", "symmetry_planes"), repeat=True,
            doc="each card is one plane",
            cards=(card(R("vtx", doc="tail: point on the plane"),
                        R("vty", doc="tail: point on the plane"),
                        R("vtz", doc="tail: point on the plane"),
                        R("vhx", doc="head (tail to head points into the body)"),
                        R("vhy", doc="head"), R("vhz", doc="head")),)),
    declare(m.SpcNode, store=Store("list", "spc_nodes"), repeat=True, id_option=True,
            cards=(card(I("nid", required=True, doc="node id"), *SPC_DOFS),)),
    declare(m.SpcSet, store=Store("list", "spc_sets"), repeat=True, id_option=True,
            cards=(card(I("nsid", required=True, doc="node set (0 = all nodes where allowed)"),
                        *SPC_DOFS),)),
    *_set_keywords(m.NodeSet, "node_sets", True, _node_set),
    *_set_keywords(m.PartSet, "part_sets", False, _part_set),
    *_set_keywords(m.ShellSet, "shell_sets", False, _shell_set),
    declare(m.SegmentSet, store=Store("dict", "segment_sets", "sid"), title_option=True,
            build=_segment_set,
            cards=(card(I("sid", required=True, doc="set id"), R("da1", doc="attribute"),
                        R("da2", doc="attribute"), R("da3", doc="attribute"),
                        R("da4", doc="attribute"),
                        A("solver", default="MECH", doc="solver name")),),
            table=(I("n1", required=True), I("n2", required=True), I("n3", default=0),
                   I("n4", default=0), R("a1", default=0.0), R("a2", default=0.0),
                   R("a3", default=0.0), R("a4", default=0.0))),
    declare(m.RigidwallPlanar, store=Store("list", "rigidwalls"), id_option=True,
            id_fields=("id", "title"),
            cards=(card(I("nsid", doc="node set (0 = all nodes where allowed)"),
                        I("nsidex", doc="node set excluded"),
                        I("boxid", doc="*DEFINE_BOX limiting the domain"),
                        R("offset", doc="wall offset"), R("birth", doc="wall birth time"),
                        R("death", zero=True, doc="wall death time"),
                        R("rwksf", zero=True, doc="penalty scale")),
                   card(R("xt", doc="tail on the wall"), R("yt", doc="tail on the wall"),
                        R("zt", doc="tail on the wall"),
                        R("xh", doc="head (normal towards the nodes)"), R("yh", doc="head"),
                        R("zh", doc="head"),
                        R("fric", doc="friction (0, Coulomb, 1 no sliding, 2/3 weld)"),
                        R("wvel", doc="weld speed")))),
    declare(m.InitialVelocity, store=Store("list", "initial_velocities"),
            cards=(card(I("nsid", doc="node set (0 = all nodes where allowed)"),
                        I("nsidex", doc="node set excluded"),
                        I("boxid", doc="*DEFINE_BOX limiting the domain"),
                        I("irigid", doc="rigid body option"),
                        I("icid", doc=LOCAL_SYSTEM)),
                   card(*(R(n, doc="velocity") for n in ("vx", "vy", "vz")),
                        *(R(n, doc="angular velocity") for n in ("vxr", "vyr", "vzr"))),
                   card(*(R(n, doc="velocity of excluded nodes") for n in ("vxe", "vye", "vze")),
                        *(R(n, doc="angular velocity of excluded nodes")
                          for n in ("vxre", "vyre", "vzre")),
                        when=lambda v: v["nsidex"] > 0, when_doc="only when NSIDEX > 0"))),
    declare(m.InitialVelocityGeneration, store=Store("list", "velocity_generations"),
            cards=(card(I("id", doc="part set, part or node set (0 = every particle)"),
                        I("styp", zero=True, doc="1 part set, 2 part, 3 node set"),
                        R("omega", doc="angular velocity about the axis"),
                        *(R(n, doc="velocity") for n in ("vx", "vy", "vz")),
                        I("ivatn", doc="velocities of constrained parts"),
                        I("icid", doc=LOCAL_SYSTEM)),
                   card(*(R(n, doc="rotation centre") for n in ("xc", "yc", "zc")),
                        *(R(n, doc="axis direction") for n in ("nx", "ny", "nz")),
                        I("phase", doc="0 = on the undeformed geometry"),
                        I("irigid", doc="rigid body option")))),

    # structures: rigid parts and their contact with the particles
    declare(m.SectionShell, store=Store("dict", "structure_sections", "secid"),
            title_option=True,
            cards=(card(I("secid", required=True, doc="section id"),
                        I("elform", doc="shell formulation of a deformable part: 2 "
                          "Belytschko-Tsay, 11 co-rotational Hughes-Liu (0: "
                          "*CONTROL_SHELL THEORY, 2)"),
                        R("shrf", zero=True, doc="transverse shear factor (5/6 for "
                          "isotropic material)"),
                        R("nip", zero=True, doc="Gauss points through the thickness, 1-10"),
                        R("propt", zero=True), R("qr"), I("icomp"), I("setyp", zero=True)),
                   card(R("t1", doc="thickness at N1"),
                        R("t2", doc="thickness at N2 (0: T1)"),
                        R("t3", doc="thickness at N3 (0: T1)"),
                        R("t4", doc="thickness at N4 (0: T1)"),
                        R("nloc"), R("marea"), R("idof"), I("edgset")))),
    declare(m.SectionSolid, store=Store("dict", "structure_sections", "secid"),
            title_option=True, cards=(card(I("secid", required=True, doc="section id"),
                                           I("elform", zero=True, doc="solid formulation of "
                                             "a deformable part: 1 constant stress, 2 "
                                             "selectively reduced"), I("aet")),)),
    declare(m.Hourglass, store=Store("dict", "hourglasses", "hgid"), title_option=True,
            cards=(card(I("hgid", required=True, doc="hourglass id (a part's HGID)"),
                        I("ihq", doc="hourglass control: 1-3 viscous, 4-5 stiffness (0: "
                          "*CONTROL_HOURGLASS's IHQ, else 1); SPH particles have none"),
                        R("qm", doc="hourglass coefficient (0: *CONTROL_HOURGLASS's QH, "
                          "else 0.1)"),
                        I("ibq", doc="bulk viscosity type (unused)"),
                        R("q1", zero=True, doc="quadratic bulk viscosity (unused: "
                          "*CONTROL_BULK_VISCOSITY's Q1 acts)"),
                        R("q2", zero=True, doc="linear bulk viscosity (unused: "
                          "*CONTROL_BULK_VISCOSITY's Q2 acts)"),
                        R("qb", doc="shell bending hourglass coefficient (unused: QM acts)"),
                        R("qw", doc="shell warping hourglass coefficient (unused: QM acts)")),
                   )),
    declare(m.ControlHourglass, store=Store("single", "hourglass_control"),
            cards=(card(I("ihq", zero=True, doc="hourglass control of parts without an "
                          "HGID: 1-3 viscous, 4-5 stiffness"),
                        R("qh", zero=True, doc="hourglass coefficient of parts without an "
                          "HGID")),)),
    declare(m.ControlShell, store=Store("single", "shell_control"), lenient=True,
            cards=(card(R("wrpang", zero=True, doc="warpage warning angle (unused)"),
                        I("esort", doc="1: triangles as C0 triangles (0: degenerate quads)"),
                        I("irnxx", zero=True, doc="normal update option (unused)"),
                        I("istupd", doc="1: the thickness follows the membrane strain"),
                        I("theory", zero=True, doc="shell formulation of ELFORM 0 "
                          "(2: Belytschko-Tsay, 11: co-rotational Hughes-Liu)"),
                        I("bwc", zero=True, doc="warping stiffness of ELFORM 2 (unused)"),
                        I("miter", zero=True, doc="plane stress iteration (the return "
                          "iterates to convergence)"),
                        I("proj", doc="warping projection (unused)")),)),
    declare(m.ShellElements, store=Store("table", "shell_elements"), build=_shell_elements,
            table=(I("eid", 8, required=True), I("pid", 8, required=True, doc="part id"),
                   *(I(f"n{i}", 8, default=0, required=i <= 3) for i in range(1, 5)),
                   *(I(f"n{i}", 8, default=0) for i in range(5, 9)))),
    declare(m.SolidElements, store=Store("table", "solid_elements"), build=_solid_elements,
            table=(I("eid", 8, required=True), I("pid", 8, required=True, doc="part id"),
                   *(I(f"n{i}", 8, default=0) for i in range(1, 9)))),
    declare(m.MatRigid, aliases=("MAT_020",), title_option=True,
            store=Store("dict", "materials", "mid"),
            cards=(card(I("mid", required=True, doc="material id"),
                        R("ro", doc="mass density"), R("e", doc="Young's modulus"),
                        R("pr", doc="Poisson's ratio"), R("n"), R("couple"), R("m"),
                        A("alias")),
                   card(R("cmo"), R("con1"), R("con2")),
                   card(R("lco"), R("a2"), R("a3"), R("v1"), R("v2"), R("v3"),
                        optional=True))),
    *(Keyword(name, m.ContactNodesToSurface, store=Store("list", "contacts"),
              id_option=True, title_is_id=True, id_fields=("cid", "heading"),
              extra={"automatic": "AUTOMATIC" in name, "eroding": "ERODING" in name},
              cards=(card(I("ssid", doc="slave side: SPH particles"),
                          I("msid", doc="master side: segments of rigid or deformable parts"),
                          I("sstyp", doc="slave type: 2 part set, 3 part, 4 node set, 5 all "
                            "SPH parts"),
                          I("mstyp", doc="master type: 0 segment set, 2 part set, 3 part"),
                          I("sboxid"), I("mboxid"), I("spr"), I("mpr")),
                     card(R("fs", doc="static friction coefficient"),
                          R("fd", doc="dynamic friction coefficient"),
                          R("dc", doc="exponential decay of friction with sliding speed"),
                          R("vc"), R("vdc", doc="penalty damping, percent of critical"),
                          I("penchk"), R("bt", doc="birth time"),
                          R("dt", zero=True, doc="death time"), optional=True),
                     card(R("sfs", zero=True, doc="scale on the slave penalty"),
                          R("sfm", zero=True, doc="scale on the master penalty"),
                          R("sst", doc="slave thickness (0: the particle spacing)"),
                          R("mst", doc="master thickness (0: the shell's, for AUTOMATIC)"),
                          R("sfst", zero=True), R("sfmt", zero=True), R("fsf", zero=True),
                          R("vsf", zero=True), optional=True),
                     *((card(I("isym"), I("erosop"), I("iadj"), optional=True),)
                       if "ERODING" in name else ()),
                     card(I("soft", doc="penalty: 0 segment stiffness, 1 soft constraint"),
                          R("sofscl", zero=True, doc="SOFT 1's scale on m / dt^2"),
                          I("lcidab"), R("maxpar", zero=True),
                          R("sbopt", zero=True), I("depth", zero=True), I("bsort"),
                          I("frcfrq", zero=True), optional=True)),
              lenient=True)
      for name in ("CONTACT_AUTOMATIC_NODES_TO_SURFACE", "CONTACT_NODES_TO_SURFACE",
                   "CONTACT_ERODING_NODES_TO_SURFACE")),
    # its cards past the first hold options of element-to-element contact only
    declare(m.ControlContact, store=Store("single", "contact_control"), lenient=True,
            cards=(card(R("slsfac", zero=True), R("rwpnal"), I("islchk", zero=True),
                        I("shlthk"), I("penopt", zero=True), I("thkchg"),
                        I("orien", zero=True), I("enmass")),)),
    declare(m.RigidBodies, store=Store("list", "rigid_merges"), repeat=True,
            cards=(card(I("pidm", required=True), I("pids", required=True), I("iflag")),)),
    *(Keyword(name, m.ExtraNodes, store=Store("list", "extra_nodes"), repeat=True,
              cards=(card(I("pid", required=True, doc="part id"), ids,
                          I("iflag", doc="1: the nodes' masses join a *PART_INERTIA body's "
                            "mass, centre and inertia (a body of elements always takes "
                            "them)")),))
      for name, ids in (
          ("CONSTRAINED_EXTRA_NODES_NODE", I("nid", required=True, doc="node id")),
          ("CONSTRAINED_EXTRA_NODES_SET",
           I("nsid", required=True, doc="node set (0 = all nodes where allowed)")))),
    declare(m.PrescribedMotionRigid, store=Store("list", "prescribed_motions"), repeat=True,
            id_option=True,
            cards=(card(I("pid", required=True, doc="part id"), I("dof"), I("vad"),
                        I("lcid", doc="curve id"), R("sf", zero=True, doc="scale on the curves"),
                        I("vid"), R("death", zero=True, doc="death time of the motion"),
                        R("birth", doc="birth time of the motion")),)),
    *(Keyword(name, m.DatabaseAscii, store=Store("single", attr),
              cards=(card(R("dt"), I("binary", doc="1 ASCII, 2 binary, 3 both"),
                          I("lcur", doc="curve of output intervals"),
                          I("ioopt", doc="output option")),))
      for name, attr in (("DATABASE_RCFORC", "rcforc"), ("DATABASE_RBDOUT", "rbdout"),
                         ("DATABASE_NODOUT", "nodout"), ("DATABASE_SPHOUT", "sphout"),
                         ("DATABASE_MATSUM", "matsum"), ("DATABASE_RWFORC", "rwforc"))),
    *(Keyword(name, m.DatabaseDump, store=Store("single", attr),
              cards=(card(R("cycl"), I("lcdt", doc="curve of output intervals"),
                          I("beam", doc="beam option"),
                          I("npltc", doc="number of states (DT = ENDTIM / NPLTC)"),
                          I("psetid", doc="part set written")),))
      for name, attr in (("DATABASE_BINARY_D3DUMP", "d3dump"),
                         ("DATABASE_BINARY_RUNRSF", "runrsf"))),
    *(Keyword(name, m.HistoryRequest, store=Store("list", "history_requests"),
              extra={"kind": kind, "sets": sets}, build=_history, table=LIST8_FIELDS)
      for name, kind, sets in (("DATABASE_HISTORY_NODE", "node", False),
                               ("DATABASE_HISTORY_NODE_SET", "node", True),
                               ("DATABASE_HISTORY_SPH", "sph", False),
                               ("DATABASE_HISTORY_SPH_SET", "sph", True))),

    # controls read only to learn whether they ask for anything in an SPH scene
    *(Keyword(name, None, lenient=True, inert=(
        "idrflg", lambda v: v["idrflg"] != 0, "dynamic relaxation (IDRFLG {v}) is not modelled",
        "dynamic relaxation is off (IDRFLG 0)"),
        cards=(card(I("nrcyck", doc="convergence check interval"),
                    R("drtol", doc="convergence tolerance"),
                    R("drfctr", doc="relaxation factor"), R("drterm", doc="relaxation end time"),
                    R("tssfdr", doc="relaxation step scale"),
                    I("irelal", doc="automatic factors"), R("edttl", doc="tolerance"),
                    I("idrflg", doc="dynamic relaxation (0 off)")),))
      for name in ("CONTROL_DYNAMIC_RELAXATION", "CONTROL_DAMPING")),
    Keyword("CONTROL_SOLUTION", None, lenient=True, inert=(
        "soln", lambda v: v["soln"] != 0, "a thermal solution (SOLN {v}) is not modelled",
        "structural analysis only (SOLN 0)"),
        cards=(card(I("soln", doc="0 structural, 1 thermal, 2 coupled")),)),
    Keyword("CONTROL_IMPLICIT_GENERAL", None, lenient=True, inert=(
        "imflag", lambda v: v["imflag"] != 0, "implicit analysis (IMFLAG {v}) is not modelled",
        "explicit analysis (IMFLAG 0)"),
        cards=(card(I("imflag", doc="0 explicit, 1 implicit"),
                    R("dt0", doc="implicit initial step")),)),

    declare(m.DatabaseBinaryD3plot, store=Store("single", "d3plot"),
            cards=(card(R("dt", doc="output interval"),
                        I("lcdt", doc="curve of output intervals"), I("beam", doc="beam option"),
                        I("npltc", doc="number of states (DT = ENDTIM / NPLTC)"),
                        I("psetid", doc="part set written")),
                   card(I("ioopt", doc="output option"), R("rate", doc="filter rate"),
                        R("cutoff", doc="filter cutoff"), R("window", doc="filter window"),
                        I("type", doc="filter type"), I("pset", doc="part set"),
                        optional=True))),
    declare(m.DatabaseGlstat, store=Store("single", "glstat"),
            cards=(card(R("dt", doc="output interval"),
                        I("binary", zero=True, doc="1 ASCII, 2 binary, 3 both"),
                        I("lcur", doc="curve of output intervals"),
                        I("ioopt", zero=True, doc="output option")),)),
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
    ("CONTROL_PARALLEL", "parallel options; threads are set by NUMBA_NUM_THREADS"),
    ("CONTROL_MPP_", "MPP decomposition options"),
    ("COMMENT", "comment"),
    ("CONTROL_SOLID", "solid element controls; solid elements here belong to rigid parts and "
     "are never integrated"),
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
