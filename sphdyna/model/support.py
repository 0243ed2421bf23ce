"""What the engine models, declared field by field, and the check that applies it.

Every field sphdyna reads falls in one of three classes, and each is declared here once
(``docs/keywords.md`` is generated from these tables):

* modelled: the engine does what the manual says (the default: not listed here);
* ``INERT``: the value changes nothing in a scene the engine can run (a shell-only option,
  a memory hint, the rotation of a particle that has none); read and not used;
* ``Rule``: some values are not modelled. ``REFUSE`` rules make the deck fail with every
  such field listed at once; ``WARN`` rules run the deck and say what differs.

``unsupported(scene)`` returns the refusals (InputError, pointing at the card line of the
field) and adds the warnings to ``scene.warnings``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import keywords as k
from .errors import InputError
from .keywords import KEYWORD_OF, field_error, keyword_name

REFUSE, WARN = "refuse", "warn"
MODELLED_MATERIALS = (k.MatNull, k.MatElastic, k.MatPlasticKinematic,
                      k.MatElasticPlasticHydro, k.MatIsotropicElasticPlastic,
                      k.MatPiecewiseLinearPlasticity, k.MatJohnsonCook, k.MatRigid)


@dataclass(frozen=True)
class Rule:
    cls: type
    field: str
    bad: Callable[[object], bool]   # value -> True when the engine does not model it
    why: str                        # formatted with {v}: the value
    action: str = REFUSE
    ok: str = ""                    # the values that are modelled, for the docs
    scene: bool = False             # bad(value, scene): the value names something


@dataclass(frozen=True)
class Inert:
    cls: type
    fields: tuple[str, ...]
    why: str


def _negative(v):
    return v < 0


def _nonzero(v):
    return v != 0


LOCAL_WHY = ("{f} {v} names no *DEFINE_COORDINATE_SYSTEM that is the identity (origin 0, "
             "axes x and y): local coordinate systems are not modelled")
LOCAL_OK = "0, or a *DEFINE_COORDINATE_SYSTEM that is the identity"


def local_system(v, scene):
    """A CID or ICID that is not the global axes: not 0 and not an identity system."""
    cs = scene.coordinate_systems.get(int(v)) if v else None
    return v != 0 and not (cs is not None and cs.is_identity())


RULES: tuple[Rule, ...] = (
    Rule(k.ControlSPH, "idim", lambda v: v == -2, "2D axisymmetric SPH (IDIM -2) is not "
         "modelled; use IDIM 2 (plane strain) or 3", ok="2, 3"),
    Rule(k.ControlSPH, "form", lambda v: v not in (0, 1, 5, 15),
         "FORM {v} is not modelled; sphdyna runs one fluid formulation (FORM 0, "
         "docs/theory.md) and, for solids, the renormalised velocity gradient (FORM 1)",
         ok="0, 1, 5, 15"),
    Rule(k.ControlSPH, "form", lambda v: v == 1,
         "FORM 1 (renormalisation) renormalises the velocity gradient of the stress rate "
         "in a scene with solid parts; the continuity and momentum equations keep their "
         "conservative form, and a fluid-only scene runs FORM 0 (docs/theory.md, *Solids*)",
         action=WARN),
    Rule(k.ControlSPH, "form", lambda v: v in (5, 15),
         "FORM {v} (a fluid formulation) is run with sphdyna's fluid formulation "
         "(docs/theory.md), not LS-DYNA's", action=WARN),
    Rule(k.ControlSPH, "ini", lambda v: v == 2, "INI 2 (h0 from the particle mass) is not "
         "modelled; INI 0 and 1 give the same h0 (exact nearest distances)", ok="0, 1"),
    Rule(k.ControlSPH, "ishift", _nonzero, "particle shifting (ISHIFT 1) is not modelled",
         ok="0"),
    Rule(k.ControlSPH, "iavis", lambda v: v == 1, "IAVIS 1 asks for the solid-element bulk "
         "viscosity; sphdyna applies Monaghan's artificial viscosity with the same Q1 and Q2",
         action=WARN),
    Rule(k.ControlTimestep, "dt2ms", _nonzero, "mass scaling (DT2MS) is not modelled",
         ok="0"),
    Rule(k.ControlTimestep, "dt2msf", _nonzero, "mass scaling (DT2MSF) is not modelled",
         ok="0"),
    Rule(k.ControlTimestep, "dt2mslc", _nonzero, "mass scaling (DT2MSLC) is not modelled",
         ok="0"),
    Rule(k.ControlTimestep, "imscl", _nonzero, "selective mass scaling (IMSCL) is not "
         "modelled", ok="0"),
    Rule(k.ControlTimestep, "dtusr", _nonzero, "DTUSR is not modelled", ok="0"),
    Rule(k.ControlTimestep, "dtdynv", _nonzero, "DTDYNV is not modelled", ok="0"),
    Rule(k.ControlTimestep, "erode", _nonzero, "ERODE 1: particles are not eroded when the "
         "step falls below DTMIN; the run stops there instead", action=WARN),
    Rule(k.ControlTermination, "endeng", _negative, "ENDENG {v:g}: a negative percentage "
         "means nothing; give the percent change of the energy ratio at which the run ends "
         "(0: never)", ok=">= 0"),
    Rule(k.ControlEnergy, "rwen", lambda v: v not in (1, 2), "RWEN {v}: 1 (not in the "
         "energy balance) or 2 (in it)", ok="1, 2"),
    Rule(k.ControlEnergy, "rylen", lambda v: v not in (1, 2), "RYLEN {v}: 1 (not in the "
         "energy balance) or 2 (in it)", ok="1, 2"),
    Rule(k.ControlTermination, "nosol", _nonzero, "NOSOL 1 (no solution) is not honoured by "
         "`sphdyna run`; use `sphdyna check` to read a deck without running it",
         action=WARN),
    Rule(k.MatElastic, "efunc", _nonzero, "a modulus function (EFUNC) is not modelled",
         ok="0"),
    Rule(k.MatPlasticKinematic, "fs", _negative, "a negative FS is not modelled; FS > 0 is "
         "the effective plastic strain at failure", ok=">= 0"),
    Rule(k.MatPlasticKinematic, "vp", _nonzero, "the viscoplastic rate form (VP 1) is not "
         "modelled; VP 0 scales the yield stress", ok="0"),
    Rule(k.MatElasticPlasticHydro, "fs", _negative, "a negative FS is not modelled; FS > 0 "
         "is the effective plastic strain at failure", ok=">= 0"),
    Rule(k.MatPiecewiseLinearPlasticity, "fail", _negative, "FAIL < 0 calls a user "
         "failure subroutine, which is not modelled; FAIL > 0 is the effective plastic "
         "strain at failure", ok=">= 0"),
    Rule(k.MatPiecewiseLinearPlasticity, "lcsr", _nonzero, "a strain-rate scaling curve "
         "(LCSR) is not modelled; C and P (Cowper-Symonds) are", ok="0"),
    Rule(k.MatPiecewiseLinearPlasticity, "vp", _nonzero, "the viscoplastic rate form (VP 1) "
         "is not modelled", ok="0"),
    Rule(k.MatPiecewiseLinearPlasticity, "lcf", _nonzero, "a failure curve (LCF) is not "
         "modelled", ok="0"),
    Rule(k.MatJohnsonCook, "vp", _nonzero, "the viscoplastic rate form (VP 1) is not "
         "modelled", ok="0"),
    Rule(k.MatJohnsonCook, "rateop", _nonzero, "RATEOP {v:g}: only the log-linear "
         "Johnson-Cook rate term (RATEOP 0) is modelled", ok="0"),
    Rule(k.MatNull, "terod", _nonzero, "erosion (TEROD) is not modelled", ok="0"),
    Rule(k.MatNull, "cerod", _nonzero, "erosion (CEROD) is not modelled", ok="0"),
    Rule(k.EosGruneisen, "lcid", _nonzero, "energy deposition curves (LCID) are not "
         "modelled", ok="0"),
    Rule(k.EosIdealGas, "cl", _nonzero, "temperature-dependent heats (CL) are not modelled",
         ok="0"),
    Rule(k.EosIdealGas, "cq", _nonzero, "temperature-dependent heats (CQ) are not modelled",
         ok="0"),
    Rule(k.EosIdealGas, "vc0", _nonzero, "the co-volume (VC0) is not modelled", ok="0"),
    Rule(k.EosIdealGas, "adiab", _nonzero, "ADIAB 1: the gas follows the energy equation "
         "(the same adiabat for a smooth flow, not across shocks)", action=WARN),
    *(Rule(cls, name, local_system, LOCAL_WHY.format(f=name.upper(), v="{v}"),
           ok=LOCAL_OK, scene=True)
      for cls, name in ((k.LoadBody, "cid"), (k.LoadNode, "cid"), (k.SpcNode, "cid"),
                        (k.SpcSet, "cid"), (k.InitialVelocity, "icid"),
                        (k.InitialVelocityGeneration, "icid"))),
    Rule(k.LoadNode, "dof", lambda v: v not in (1, 2, 3, 5, 6, 7),
         "DOF {v}: a force along x, y, z (1-3) or a moment about x, y, z (5-7) is built; a "
         "follower force (4) or moment (8) is not", ok="1, 2, 3, 5, 6, 7"),
    *(Rule(cls, "at", _nonzero, "AT {v:g}: an arrival time is not built; the pressure acts "
           "from the start (AT 0), its curve read at the run's time", ok="0")
      for cls in (k.LoadSegment, k.LoadSegmentSet, k.LoadShell)),
    Rule(k.InitialVelocityGeneration, "nx", lambda v: v == -999, "an axis through two nodes "
         "(NX -999) is not modelled; give XC, YC, ZC and the direction NX, NY, NZ"),
    Rule(k.RigidwallPlanar, "offset", _nonzero, "the wall OFFSET is not modelled", ok="0"),
    Rule(k.RigidwallPlanar, "wvel", _nonzero, "welding (WVEL) is not modelled", ok="0"),
    Rule(k.DefineSphMeshBox, "idseg", _nonzero, "segment-set trimming (IDSEG) is not "
         "modelled", ok="0"),
    Rule(k.DefineCurve, "sidr", lambda v: v in (1, 2), "SIDR {v} asks for dynamic "
         "relaxation, which is not modelled", ok="0"),
    Rule(k.DatabaseBinaryD3plot, "lcdt", _nonzero, "an output-interval curve (LCDT) is not "
         "honoured; states are written every DT", action=WARN),
    # structures
    Rule(k.ContactNodesToSurface, "sstyp", lambda v: v not in (2, 3, 4, 5),
         "SSTYP {v}: the slave side must be SPH particles: a part set (2), a part (3), a "
         "node set (4) or every SPH part (5)", ok="2, 3, 4, 5"),
    Rule(k.ContactNodesToSurface, "mstyp", lambda v: v not in (0, 2, 3),
         "MSTYP {v}: the master side must be segments of structure parts (rigid or "
         "deformable): a segment set (0), a part set (2) or a part (3)", ok="0, 2, 3"),
    Rule(k.ContactNodesToSurface, "sboxid", _nonzero, "a slave box (SBOXID) is not modelled",
         ok="0"),
    Rule(k.ContactNodesToSurface, "mboxid", _nonzero, "a master box (MBOXID) is not "
         "modelled", ok="0"),
    Rule(k.ContactNodesToSurface, "vc", _nonzero, "viscous friction (VC) is not modelled; "
         "FS, FD and DC are", ok="0"),
    Rule(k.ContactNodesToSurface, "soft", lambda v: v not in (0, 1),
         "SOFT {v}: against rigid parts a nodes-to-surface contact takes SOFT 0's segment "
         "stiffness (LS-DYNA's pinball SOFT 2 is for surface-to-surface contacts); against a "
         "deformable part SOFT 2 is refused", action=WARN),
    Rule(k.MatRigid, "e", lambda v: v <= 0,
         "E {v}: the contact penalty of SOFT 0 comes from the rigid material's E and PR; "
         "without E the contact takes SOFT 1's stiffness, SOFSCL x m / dt^2", action=WARN),
    Rule(k.Part, "ircs", _nonzero, "inertia in local axes (IRCS 1) is not modelled; give "
         "the tensor in global axes (IRCS 0)", ok="0"),
    Rule(k.MatRigid, "cmo", lambda v: v not in (0, 1), "CMO {v}: only global constraints "
         "(CMO 1) or none (0) are modelled", ok="0, 1"),
    Rule(k.PrescribedMotionRigid, "dof", lambda v: v not in (1, 2, 3, 5, 6, 7),
         "DOF {v}: only the global translations (1-3) and rotations (5-7) are modelled",
         ok="1, 2, 3, 5, 6, 7"),
    Rule(k.PrescribedMotionRigid, "vad", lambda v: v not in (0, 1, 2),
         "VAD {v}: only velocity (0), acceleration (1) and displacement (2) are modelled",
         ok="0, 1, 2"),
)

INERT: tuple[Inert, ...] = (
    Inert(k.ControlSPH, ("ncbs",), "sphdyna's neighbour list is exact at every cycle (rebuilt "
          "when its margin is used up), so a sort interval has nothing to set"),
    Inert(k.ControlSPH, ("nmneigh", "isymp"), "memory hints: sphdyna sizes its lists itself"),
    Inert(k.ControlSPH, ("ishow",), "display option of LS-PrePost"),
    Inert(k.ControlSPH, ("icont", "ithk"), "contact options: the scene has no contact"),
    Inert(k.ControlSPH, ("istab", "ql"), "used by FORM 12 only (refused)"),
    Inert(k.ControlSPH, ("sphsort",), "implicit solver only"),
    Inert(k.ControlTimestep, ("isdo", "tslimt", "rmavg", "ihdo", "igado"),
          "shell, hourglass and rotational-mass options: the scene has no elements"),
    Inert(k.ControlTimestep, ("ms1st", "rmscl", "emscl"), "mass-scaling options: mass "
          "scaling itself is refused"),
    Inert(k.ControlTermination, ("endmas",), "applies to mass scaling only"),
    Inert(k.ControlEnergy, ("hgen",), "SPH particles have no hourglass modes: the hourglass "
          "energy is 0 either way"),
    Inert(k.ControlEnergy, ("slnten",), "the penalty work of *CONTACT is not computed: the "
          "energy ratio leaves the sliding interface energy out either way"),
    Inert(k.ControlEnergy, ("irgen",), "no *INITIAL_FOAM_REFERENCE_GEOMETRY: no reference "
          "geometry energy"),
    Inert(k.ControlEnergy, ("maten",), "glstat carries the plastic work and strain energy of "
          "strength parts always"),
    Inert(k.ControlEnergy, ("drlen", "disen"), "implicit analysis only"),
    Inert(k.ControlBulkViscosity, ("type", "btype", "tstype"), "element options; SPH takes "
          "Q1 and Q2 only"),
    Inert(k.Part, ("hgid", "grav", "adpopt", "tmid"), "hourglass, brick gravity, adaptivity "
          "and thermal options: none applies to SPH particles in a mechanical run"),
    Inert(k.MatNull, ("ym", "pr"), "used by null shells and contact only"),
    Inert(k.MatElasticPlasticHydro, ("charl",), "the characteristic thickness for deleting "
          "2D solid elements; a particle fails by FS alone"),
    Inert(k.MatJohnsonCook, ("e", "pr", "dtf", "numint"), "shell-element options"),
    Inert(k.MatJohnsonCook, ("it",), "the return is iterated to convergence always"),
    Inert(k.MatJohnsonCook, ("c2",), "a parameter of the rate forms RATEOP 1-5 (refused)"),
    Inert(k.MatPiecewiseLinearPlasticity, ("tdel",), "a deletion step for elements"),
    Inert(k.MatElastic, ("da", "db", "cnvt", "iterlm"), "beam damping and the EFUNC "
          "iteration: no beams, no EFUNC"),
    Inert(k.LoadBody, ("lciddr",), "dynamic-relaxation curve: no relaxation phase is run"),
    Inert(k.LoadBody, ("xc", "yc", "zc"), "centre of the angular body loads, not of X/Y/Z"),
    Inert(k.LoadNode, ("m1", "m2", "m3"), "the nodes that direct a follower force or moment "
          "(DOF 4 and 8, refused)"),
    Inert(k.ShellSet, ("da1", "da2", "da3", "da4", "solver"), "set attributes no load reads"),
    Inert(k.DampingGlobal, ("srx", "sry", "srz"), "rotational damping: particles do not "
          "rotate"),
    Inert(k.SpcNode, ("dofrx", "dofry", "dofrz"), "rotations: particles do not rotate"),
    Inert(k.SpcSet, ("dofrx", "dofry", "dofrz"), "rotations: particles do not rotate"),
    Inert(k.InitialVelocity, ("vxr", "vyr", "vzr", "vxre", "vyre", "vzre"),
          "nodal rotational velocities: particles do not rotate"),
    Inert(k.InitialVelocity, ("irigid",), "a rigid part takes the velocity of a card "
          "whose node set holds all its nodes, whatever IRIGID says"),
    Inert(k.InitialVelocityGeneration, ("ivatn", "irigid"), "options of constrained and "
          "rigid parts, which take no velocity from this card (refused where it names one)"),
    Inert(k.InitialVelocityGeneration, ("phase",), "0 and 1 agree without dynamic relaxation "
          "or a start time"),
    Inert(k.RigidwallPlanar, ("rwksf",), "penalty scale: the wall is a kinematic constraint"),
    Inert(k.DefineSphMeshBox, ("sfsp",), "used with IDSEG only"),
    Inert(k.DefineCurve, ("dattyp", "lcint"), "the curve is interpolated exactly between its "
          "points"),
    Inert(k.SectionShell, ("elform", "shrf", "nip", "propt", "qr", "icomp", "setyp", "nloc",
                           "marea", "idof", "edgset"),
          "element options: a rigid shell's elements are never integrated (T1-T4 give its "
          "mass and contact offset)"),
    Inert(k.SectionSolid, ("elform", "aet"), "element options: a rigid part's solid elements "
          "are never integrated"),
    Inert(k.DatabaseDump, ("lcdt", "beam", "npltc", "psetid"), "options of LS-DYNA's own "
          "dump files; a checkpoint holds the whole run"),
    Inert(k.ControlContact, ("rwpnal",), "the penalty of rigid walls, which are kinematic "
          "constraints here"),
    Inert(k.ControlContact, ("islchk", "shlthk", "penopt", "thkchg", "orien", "enmass"),
          "initial-penetration, thickness, orientation and eroded-mass options of element "
          "contact; SPH particles meet rigid surfaces by the contact card's own offsets"),
    Inert(k.MatRigid, ("n", "couple", "m", "alias"), "coupling to external rigid-body codes"),
    Inert(k.MatRigid, ("lco", "a2", "a3", "v1", "v2", "v3"), "the local axes of CMO -1 "
          "(refused)"),
    Inert(k.ContactNodesToSurface, ("spr", "mpr"), "interface-force file flags; sphdyna "
          "writes every contact's force"),
    Inert(k.ContactNodesToSurface, ("penchk", "maxpar", "sbopt", "depth", "bsort", "frcfrq",
                                    "lcidab"),
          "search and release options of element contact; the SPH search is exact at every "
          "cycle"),
    Inert(k.ContactNodesToSurface, ("isym", "erosop", "iadj"), "erosion options: a "
          "deformable part's eroded elements leave the surface and, in an ERODING contact, the "
          "faces they lay bare join it, whatever these say; rigid segments never erode"),
    Inert(k.ContactNodesToSurface, ("vsf",), "scales viscous friction (VC), which is refused"),
    Inert(k.PrescribedMotionRigid, ("vid",), "a direction vector for DOF 4 and 8 (refused)"),
    Inert(k.SegmentSet, ("da1", "da2", "da3", "da4", "solver"), "set attributes no SPH contact "
          "reads"),
    Inert(k.RigidBodies, ("iflag",), "the switching of a merged body's slave part (R-switch "
          "options), which has no switching here"),
)


def _records(scene):
    """Every keyword object of the scene (tables and sets aside)."""
    singles = (scene.termination, scene.energy, scene.timestep, scene.sph,
               scene.bulk_viscosity, scene.damping, scene.d3plot, scene.glstat, scene.contact_control,
               scene.d3dump, scene.runrsf)
    yield from (s for s in singles if s is not None)
    for d in (scene.sections, scene.parts, scene.materials, scene.eos, scene.curves,
              scene.boxes):
        yield from d.values()
    for lst in (scene.mesh_boxes, scene.body_loads, scene.symmetry_planes, scene.spc_nodes,
                scene.spc_sets, scene.rigidwalls, scene.initial_velocities,
                scene.velocity_generations, scene.contacts, scene.prescribed_motions,
                scene.extra_nodes, scene.rigid_merges, scene.node_loads, scene.segment_loads,
                scene.segment_set_loads, scene.shell_loads):
        yield from lst
    yield from scene.structure_sections.values()


def unsupported(scene) -> list[InputError]:
    """Every field value and part the engine does not model (warnings go to the scene)."""
    problems = []
    rules = {}
    for r in RULES:
        rules.setdefault(r.cls, []).append(r)
    for rec in _records(scene):
        for r in rules.get(type(rec), ()):
            v = getattr(rec, r.field)
            if not (r.bad(v, scene) if r.scene else r.bad(v)):
                continue
            p = field_error(rec, r.field, r.why.format(v=v))
            if r.action == REFUSE:
                problems.append(p)
            else:
                scene.warnings.append(str(p))
    if scene.contact_control is not None and not scene.contacts:
        scene.warnings.append(str(field_error(
            scene.contact_control, "slsfac", "the scene has no *CONTACT card: its global "
            "contact controls change nothing")))
    for card, kind, name, what in ((scene.nodout, "node", "NODE", "node"),
                                   (scene.sphout, "sph", "SPH", "particle")):
        if card is not None and not any(h.kind == kind for h in scene.history_requests):
            scene.warnings.append(str(field_error(
                card, "dt", f"no *DATABASE_HISTORY_{name} names any {what}: this time "
                "history has nothing to write")))
    if scene.rwforc is not None and not scene.rigidwalls:
        scene.warnings.append(str(field_error(
            scene.rwforc, "dt", "the scene has no *RIGIDWALL_PLANAR: the wall forces have "
            "nothing to write")))
    _empty_sets(scene)
    problems += _scene_rules(scene)
    return problems


def _empty_sets(scene):
    """A node set that a card acts through and that holds none of the scene's nodes (a
    _GENERATE range of ids the deck never defines keeps none) acts on nothing: said, not
    silent. The sets of initial velocities and of contacts' slave nodes."""
    cards = [(iv, "nsid", iv.nsid) for iv in scene.initial_velocities if iv.nsid] + \
        [(c, "ssid", c.ssid) for c in scene.contacts if c.sstyp == 4 and c.ssid]
    for rec, fld, sid in cards:
        if sid in scene.node_sets and scene.node_set(sid).size == 0:
            scene.warnings.append(str(field_error(
                rec, fld, f"node set {sid} holds none of the scene's nodes or particles: "
                "this card acts on nothing")))


def _scene_rules(scene):
    """What no one field says: the parts, surfaces and bodies the engine does not model."""
    structure = set(scene.structure_parts())
    out = _structure_part_rules(scene, structure)
    out += _master_segment_rules(scene, structure)
    out += _extra_node_rules(scene, structure)
    out += _velocity_generation_rules(scene, structure)
    out += _sph_part_rules(scene, structure)
    out += _structure_load_rules(scene)
    planes = len(scene.symmetry_planes) + len(scene.rigidwalls)
    if planes > 62:
        rec = (scene.symmetry_planes + scene.rigidwalls)[62]
        out.append(field_error(rec, None, f"{planes} wall planes: at most 62 are modelled"))
    return out


def _structure_part_rules(scene, structure):
    out = _deformable_contact_rules(scene)
    for pid, part in sorted(scene.parts.items()):
        if part.inertia and pid not in structure:
            out.append(field_error(part, "pid", f"*PART_INERTIA of part {pid}, which is not a "
                                   "rigid part (shell or solid elements with *MAT_RIGID): not "
                                   "modelled"))
    return out


def _deformable_contact_rules(scene):
    """A contact with a deformable structure part: built with the part's faces as master
    segments of SPH slaves in 3D (engine/fe/contact.py); its nodes as slaves, a 2D
    scene's and SOFT 2 (segment-based) are not."""
    deformable = set(scene.deformable_parts())
    if not deformable:
        return []
    out = []
    fe_nodes = set()
    for els in (scene.shell_elements, scene.solid_elements):
        fe_nodes.update(int(v) for v in np.unique(els.n[np.isin(els.pid, list(deformable))]))
    for c in scene.contacts:
        slave = _named_parts(scene, c.ssid, c.sstyp) & deformable
        if slave:
            out.append(field_error(c, "ssid", f"contact with deformable part {min(slave)} "
                                   "as slave: FE nodes as slaves are not built (the slave "
                                   "side is SPH particles)"))
        elif c.sstyp == 4 and c.ssid in scene.node_sets and \
                fe_nodes & set(int(v) for v in scene.node_set(c.ssid)):
            out.append(field_error(c, "ssid", f"node set {c.ssid} holds nodes of deformable "
                                   "parts: FE nodes as slaves are not built (the slave side "
                                   "is SPH particles)"))
        master = _named_parts(scene, c.msid, c.mstyp) & deformable
        if not master:
            continue
        if getattr(scene.sph, "idim", 3) == 2:
            out.append(field_error(c, "msid", f"contact with deformable part {min(master)} "
                                   "in a 2D scene (IDIM 2) is not built: deformable "
                                   "surfaces meet particles in 3D"))
        elif c.soft == 2:
            out.append(field_error(c, "soft", f"SOFT 2 (segment-based) against deformable "
                                   f"part {min(master)} is not built; SOFT 0 and 1 are"))
    return out


def _named_parts(scene, sid, styp):
    """The parts a contact side names by part (3) or part set (2; its id, not 0: every
    part)."""
    if styp == 3:
        return {int(sid)}
    if styp == 2 and sid != 0 and sid in scene.part_sets:
        return set(int(p) for p in scene.part_set(sid))
    return set()


def _master_segment_rules(scene, structure):
    masters = {c.msid for c in scene.contacts if c.mstyp == 0}
    if not masters & set(scene.segment_sets):
        return []
    out = []
    # a rigid part's segment, or a deformable part's (its faces: engine/fe/contact_build.py)
    owned = {p for p in structure
                   if isinstance(scene.materials.get(scene.parts[p].mid), k.MatRigid)}
    owned |= set(scene.deformable_parts())
    owners = {}
    for els in (scene.shell_elements, scene.solid_elements):
        for e in range(len(els)):
            if int(els.pid[e]) in owned:
                for nid in els.n[e]:
                    owners.setdefault(int(nid), set()).add(int(els.pid[e]))
    for sid in sorted(masters & set(scene.segment_sets)):
        ss = scene.segment_sets[sid]
        for i, row in enumerate(ss.n):
            ids = [int(v) for v in row if v != 0]
            common = set.intersection(*(owners.get(v, set()) for v in ids))
            if not common:
                out.append(InputError(
                    f"set {sid}: segment {i + 1} (nodes {', '.join(map(str, ids))}) is not "
                    "on one structure part: a master segment must lie on one rigid or "
                    "deformable part's elements", file=ss.loc[0],
                    line=int(ss.member_line[i]), keyword=KEYWORD_OF[k.SegmentSet]))
                break
    return out


def _extra_node_rules(scene, structure):
    if not scene.extra_nodes:
        return []
    out = []
    rigid = {p for p in structure
             if isinstance(scene.materials.get(scene.parts[p].mid), k.MatRigid)}
    sph_ids = np.union1d(scene.sph_elements.nid, np.concatenate(
        [np.zeros(0, np.int64)] + scene.mesh_box_nids()))
    owner = {}
    for els in (scene.shell_elements, scene.solid_elements):
        for e in range(len(els)):
            for nid in els.n[e]:
                owner.setdefault(int(nid), int(els.pid[e]))
    for xn in scene.extra_nodes:
        ids = scene.node_set(xn.nsid) if xn.nsid else np.array([xn.nid])
        if np.isin(ids, sph_ids).any():
            out.append(field_error(xn, "nsid" if xn.nsid else "nid", "SPH particles as extra "
                                   f"nodes of rigid part {xn.pid} are not modelled"))
            continue
        joined = {xn.pid} | {r.pids for r in scene.rigid_merges if r.pidm == xn.pid} | \
            {r.pidm for r in scene.rigid_merges if r.pids == xn.pid}
        other = sorted({owner[int(i)] for i in ids if int(i) in owner} & rigid - joined)
        if other:
            out.append(field_error(xn, "nsid" if xn.nsid else "nid", "extra nodes that belong "
                                   f"to rigid part {other[0]} would merge two rigid bodies "
                                   "(*CONSTRAINED_RIGID_BODIES), which is not modelled"))
    return out


def _velocity_generation_rules(scene, structure):
    out = []
    for g in scene.velocity_generations:
        named = set()
        if g.styp == 2:
            named = {g.id}
        elif g.styp == 1 and (g.id == 0 or g.id in scene.part_sets):
            named = set(int(p) for p in scene.part_set(g.id))
        if named & structure:
            out.append(field_error(g, "id", "*INITIAL_VELOCITY_GENERATION of a rigid part "
                                   f"({', '.join(map(str, sorted(named & structure)))}) is not "
                                   "modelled; give it *INITIAL_VELOCITY on a node set holding "
                                   "all its nodes"))
    return out


# the field of each load card that names what it loads
LOAD_TARGET = {k.LoadSegment: "n1", k.LoadSegmentSet: "ssid"}


def load_target(ld):
    """The field of a *LOAD_NODE, *LOAD_SEGMENT(_SET) or *LOAD_SHELL card that names the
    nodes, segments or shells it loads."""
    if isinstance(ld, k.LoadNode):
        return "nsid" if ld.by_set else "nid"
    if isinstance(ld, k.LoadShell):
        return "esid" if ld.by_set else "eid"
    return LOAD_TARGET[type(ld)]


def _structure_load_rules(scene):
    """Nodal and pressure loads act on the nodes of deformable parts (engine/fe/loads.py):
    a scene with none has nothing they can load."""
    loads = scene.structure_loads()
    if not loads or scene.deformable_parts():
        return []
    ld = loads[0]
    return [field_error(ld, load_target(ld), f"*{keyword_name(ld)} loads the nodes of "
                        "deformable parts, and the scene has none (SPH particles and rigid "
                        "parts take no nodal or pressure load)")]


def _sph_part_rules(scene, structure):
    out = []
    for pid, part in sorted(scene.parts.items()):
        mat = scene.materials.get(part.mid)
        if pid not in structure and isinstance(mat, k.MatRigid):
            out.append(field_error(part, "mid", f"part {pid} is an SPH part with *MAT_RIGID: "
                                   "rigid SPH particles are not modelled; a rigid part is made of "
                                   "shell or solid elements"))
    for pid, part in sorted(scene.parts.items()):
        mat = scene.materials.get(part.mid)
        if pid in structure:
            continue
        if mat is not None and not isinstance(mat, MODELLED_MATERIALS):
            out.append(field_error(part, "mid", f"part {pid} uses *{keyword_name(mat)} (MID "
                                   f"{part.mid}): read, but not modelled yet; the engine runs "
                                   "*MAT_NULL with an *EOS_*, *MAT_ELASTIC, "
                                   "*MAT_PLASTIC_KINEMATIC, *MAT_ELASTIC_PLASTIC_HYDRO (with an "
                                   "EOS), *MAT_ISOTROPIC_ELASTIC_PLASTIC and "
                                   "*MAT_PIECEWISE_LINEAR_PLASTICITY"))
    kerns = {}
    for part in scene.parts.values():
        sec = scene.sections.get(part.secid)
        if sec is not None:
            kerns.setdefault(sec.sphkern, sec)
    if len(kerns) > 1:
        sec = kerns[max(kerns)]
        out.append(field_error(sec, "sphkern", "parts with different SPHKERN "
                               f"({', '.join(map(str, sorted(kerns)))}) in one run are not "
                               "modelled: give every SPH section the same kernel"))
    return out
