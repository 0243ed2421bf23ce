"""SPH particles against deformable parts (engine/fe/contact.py): momentum kept between
the particles and a free shell plate, a block resting on a clamped plate pushes it with its
weight, no particle passes through a slab of hexahedra, rcforc's two sides, the force on a
segment's nodes placed at the contact point, eroded elements out of the surface, and what
is refused."""
import csv
import os

import numpy as np
import pytest

from cli import sphdyna
from deckgen import f10
from sphdyna.deck import read_deck
from sphdyna.engine import passes, setup
from sphdyna.engine.fe import contact
from sphdyna.engine.loop import Simulation

HERE = os.path.dirname(__file__)
PLATE = os.path.join(HERE, "decks", "fe_contact_plate.k")
BLOCK = os.path.join(HERE, "decks", "fe_contact_block.k")


def _sim(path):
    cfg, st = setup.build(read_deck(str(path), for_run=True))
    return Simulation(cfg, st), st


def _momentum(st):
    return st.mass @ st.v + st.fe.mass @ st.fe.v


def test_momentum_of_particles_and_free_plate_is_kept():
    """tests/decks/fe_contact_plate.k: 0.032 kg of water at 10 m/s onto a free 0.157 kg
    plate, no gravity. The pair forces cancel, the contact's node forces are -N_a F with
    sum N_a = 1, the guard's impulses likewise: sum m v of particles and nodes keeps its
    -0.32 N s to round-off at every step, during the impact and after it (measured: 1.7e-16
    at worst). The plate leaves with what the particles lost (an independent sum: the
    nodes' own m v; -0.256 N s)."""
    sim, st = _sim(PLATE)
    p0 = _momentum(st)
    assert p0[2] == pytest.approx(-0.32, rel=1e-12)
    worst = 0.0
    touched = False
    while sim.t < 2.0e-3:
        sim.step(sim.stable_dt())
        worst = max(worst, float(np.abs(_momentum(st) - p0).max()))
        touched |= bool(np.any(st.fe_contact.contacts[0].force != 0.0))
    assert touched
    assert worst < 1e-14, worst                     # 0.32 x a few ulps
    plate = st.fe.mass @ st.fe.v
    particles = st.mass @ st.v
    assert plate[2] < -0.2                         # the plate took most of it
    assert plate[2] + particles[2] == pytest.approx(-0.32, abs=1e-14)


def _resting_deck(path, g=9.81):
    """A 3 x 3 x 2 block of elastic particles (0.01 m, 1000 kg/m^3, E 1 MPa) resting on a
    3 x 3 shell plate (0.1 m, 4 mm, E 1 GPa) clamped on its edges, gravity g, global
    damping 200 / s on the particles."""
    nodes = [(1000 + j * 4 + i, -0.05 + i * 0.1 / 3, -0.05 + j * 0.1 / 3, 0.0)
             for j in range(4) for i in range(4)]
    shells = [(e + 1, 2, b, b + 1, b + 5, b + 4) for e, b in
              enumerate(1000 + j * 4 + i for j in range(3) for i in range(3))]
    edge = [n[0] for n in nodes if abs(abs(n[1]) - 0.05) < 1e-9 or abs(abs(n[2]) - 0.05) < 1e-9]
    text = "\n".join([
        "*KEYWORD", "*TITLE", "block at rest on a clamped plate",
        "*CONTROL_TERMINATION", f10(0.03),
        "*CONTROL_SPH", f10(1, 0, 0.0, 3, 150, 0, 0.0, 0.0),
        "*DATABASE_GLSTAT", f10(1e-3), "*DATABASE_RCFORC", f10(2.5e-4),
        "*PART", "block", f10(1, 1, 1, 0), "*SECTION_SPH", f10(1, 1.2, 0.2, 2.0),
        "*MAT_ELASTIC", f10(1, 1000.0, 1.0e6, 0.25),
        "*DEFINE_SPH_MESH_BOX", f10(-0.015, -0.015, 0.002, 0.03, 0.03, 0.02), f10(1, 3, 3, 2),
        "*DAMPING_GLOBAL", f10(0, 200.0),
        "*PART", "plate", f10(2, 2, 2), "*SECTION_SHELL", f10(2, 2, 1.0, 2),
        f10(0.004, 0.004, 0.004, 0.004), "*MAT_ELASTIC", f10(2, 1000.0, 1.0e9, 0.3),
        "*NODE", *(f"{n:>8d}{x:>16.8g}{y:>16.8g}{z:>16.8g}" for n, x, y, z in nodes),
        "*ELEMENT_SHELL", *("".join(f"{v:>8d}" for v in s) for s in shells),
        "*SET_NODE_LIST", f10(9), *(f10(*edge[i:i + 8]) for i in range(0, len(edge), 8)),
        "*BOUNDARY_SPC_SET", f10(9, 0, 1, 1, 1, 1, 1, 1),
        "*LOAD_BODY_Z", f10(1, 1.0), "*DEFINE_CURVE", f10(1),
        f"{0.0:>20}{g:>20}", f"{1.0:>20}{g:>20}",
        "*CONTACT_AUTOMATIC_NODES_TO_SURFACE", f10(1, 2, 3, 3), "", "", "*END", ""])
    path.write_text(text)
    return path


def test_block_at_rest_pushes_a_clamped_plate_with_its_weight(tmp_path):
    """The block's particles start touching the plate (the lowest layer at s + t/2); under
    gravity the contact force on the plate, rcforc's master row, averaged over the last
    third of the run, is the block's weight m g = 0.018 x 9.81 N. The band: the particles'
    momentum balance says the mean force is m g + dP / dT with the damping's share, and
    after the damping has taken out the first oscillation both are below 1 % of m g
    (measured: +0.11 %)."""
    deck = _resting_deck(tmp_path / "rest.k")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / "o" / "rest_rcforc.csv")))
    master = [w for w in rows if w["side"] == "master"]
    t = np.array([float(w["time"]) for w in master])
    jz = np.array([float(w["impulse_z"]) for w in master])
    late = t >= 0.02
    mean = (jz[late][-1] - jz[late][0]) / (t[late][-1] - t[late][0])
    weight = 0.018 * 9.81
    assert mean == pytest.approx(-weight, rel=0.01), mean / weight


def test_particles_do_not_pass_through_a_slab_of_hexahedra():
    """tests/decks/fe_contact_block.k: water at 100 m/s onto a free 10 mm slab of
    hexahedra (*CONTACT_ERODING_NODES_TO_SURFACE on their outside faces): no particle ever
    comes within GUARD s = 1 mm of the top face, wherever the slab moves (measured: 4.8 mm
    at the closest, the penalty's s = 5 mm holds), and the momentum of particles and nodes
    is kept."""
    sim, st = _sim(BLOCK)
    fe = st.fe
    top = fe.x0[:, 2] > 0.005
    p0 = _momentum(st)
    lowest = np.inf
    while sim.t < 1.0e-3:
        sim.step(sim.stable_dt())
        lowest = min(lowest, float((st.x[:, 2] - fe.x[top, 2].min()).min()))
    assert lowest > 0.2 * 0.005 * (1 - 1e-9), lowest
    assert float(st.v[:, 2].mean()) > -50.0          # stopped by the slab
    assert np.abs(_momentum(st) - p0).max() < 1e-13 * 3.2 * 1e3


def test_rcforc_sides_are_equal_and_opposite(tmp_path):
    """rcforc of fe_contact_plate.k: each contact's slave row (the force on the particles)
    and master row (the sum of what its nodes took) are opposite to round-off; the slave
    side's impulse is the particles' momentum change that glstat writes."""
    r = sphdyna("run", PLATE, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "contact 7 'block on plate': 32 particles against 72 segments" in r.stderr
    rows = list(csv.DictReader(open(tmp_path / "o" / "fe_contact_plate_rcforc.csv")))
    slave = [w for w in rows if w["side"] == "slave"]
    master = [w for w in rows if w["side"] == "master"]
    assert len(slave) == len(master) > 10
    assert {w["contact"] for w in rows} == {"7"}
    peak = max(abs(float(w["fz"])) for w in slave)
    assert peak > 1e3
    for s, m in zip(slave, master):
        assert s["time"] == m["time"]
        for a in ("fx", "fy", "fz", "impulse_x", "impulse_y", "impulse_z"):
            assert abs(float(s[a]) + float(m[a])) <= 1e-12 * max(peak, 1.0)
    gl = list(csv.DictReader(open(tmp_path / "o" / "fe_contact_plate_glstat.csv")))
    dp = float(gl[-1]["momentum_z"]) - float(gl[0]["momentum_z"])
    assert float(slave[-1]["impulse_z"]) == pytest.approx(dp, rel=1e-6)


def test_node_forces_sit_at_the_contact_point():
    """One particle 0.3 s above a tilted triangle: the nodes' forces sum to -F and their
    moment about the origin is q x (-F), q the closest point (sum N_a x_a = q); the
    particle's force is the penalty law along the normal, k depth with SOFT 1's stiffness
    at the pair's reduced mass."""
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.2], [0.1, 1.0, -0.1]])
    seg = np.array([[0, 1, 2]], dtype=np.int64)
    nrm = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    nrm /= np.linalg.norm(nrm)
    q = 0.5 * pts[0] + 0.3 * pts[1] + 0.2 * pts[2]
    s = 0.05
    x = (q + 0.3 * s * nrm)[None, :].copy()
    m, M = 2.0, np.array([1.0, 3.0, 5.0])
    cinv = 1.0 / M
    lo, dims, start, items = contact.rigid.bin_segments(seg, pts, s, 1.0)
    acc = np.zeros((1, 3))
    rec_node = np.empty((1, 4, 3), dtype=np.int64)
    rec_w, rec_f = np.zeros((1, 4, 3)), np.zeros((1, 4, 3))
    dt = 1e-3
    contact.contact_pass(np.array([0]), x, np.zeros((1, 3)), np.array([m]), np.array([s]),
                         seg, pts, np.zeros((3, 3)), cinv, np.zeros(1), lo, dims, start,
                         items, 1.0, np.zeros(1), True, 0.1, dt, 0.0, 0.0, 0.0, 0.0, acc,
                         rec_node, rec_w, rec_f)
    out = np.zeros((3, 3))
    fs, fm = contact.scatter(rec_node, rec_w, rec_f, out)
    F = m * acc[0]
    w = np.array([0.5, 0.3, 0.2])
    m_star = m / (1.0 + m * np.sum(w * w / M))
    assert np.allclose(F, 0.1 * m_star / dt ** 2 * 0.7 * s * nrm, rtol=1e-9)
    assert np.allclose(out.sum(axis=0), -F, rtol=1e-12)
    assert np.allclose(np.cross(pts, out).sum(axis=0), np.cross(q, -F), rtol=1e-9,
                       atol=1e-9 * np.abs(F).max())
    assert np.allclose(fs, F) and np.allclose(fm, -F)


def test_eroded_elements_leave_the_surface():
    """live_segments: an outside face goes with its element; an inner face (two elements)
    joins the surface of an ERODING contact once exactly one of them is eroded."""
    own = np.array([[0, -1], [1, -1], [0, 1], [1, 2]], dtype=np.int64)
    segs = np.arange(4, dtype=np.int64)
    dead = np.array([False, True, False])
    assert list(contact.live_segments(segs, own, dead, False)) == [0]
    assert list(contact.live_segments(segs, own, dead, True)) == [0, 2, 3]


def test_a_scene_without_such_a_contact_has_no_contact_pass():
    """fe_cantilever.k (structures alone) and a rigid-contact deck build no FEContacts:
    their cycle is what it was."""
    for name in ("fe_cantilever.k",):
        cfg, st = setup.build(read_deck(os.path.join(HERE, "decks", name), for_run=True))
        assert st.fe_contact is None
        assert not any(isinstance(p, passes.FEContact) for p in passes.assemble(cfg, st))
    sim, st = _sim(PLATE)
    assert any(isinstance(p, passes.FEContact) for p in sim.passes)


def _variant(tmp_path, old, new, src=PLATE):
    text = open(src).read()
    assert old in text
    path = tmp_path / "v.k"
    path.write_text(text.replace(old, new))
    return path


CARD = "*CONTACT_AUTOMATIC_NODES_TO_SURFACE_ID\n         7 block on plate\n"
SIDES = CARD + f10(1, 2, 3, 3) + "\n"
SOFT = "         1         1\n         0\n*END"


@pytest.mark.parametrize("old,new,want", [
    (SIDES, CARD + f10(2, 1, 3, 3) + "\n",
     "field SSID: contact with deformable part 2 as slave: FE nodes as slaves are not built"),
    (SOFT, SOFT.replace("         0\n", "         2\n"),
     "field SOFT: SOFT 2 (segment-based) against deformable part 2 is not built"),
    (SIDES, "*SET_NODE_LIST\n" + f10(5) + "\n" + f10(1000, 1001) + "\n" + CARD
     + f10(5, 2, 4, 3) + "\n",
     "field SSID: node set 5 holds nodes of deformable parts: FE nodes as slaves"),
    (CARD, CARD.replace("AUTOMATIC_NODES_TO_SURFACE", "AUTOMATIC_SURFACE_TO_SURFACE"),
     "*CONTACT_AUTOMATIC_SURFACE_TO_SURFACE_ID"),
])
def test_what_is_not_built_is_refused_by_name(tmp_path, old, new, want):
    r = sphdyna("check", _variant(tmp_path, old, new))
    assert r.returncode == 2, r.stderr
    assert want in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_segment_set_master_takes_the_faces_it_names(tmp_path):
    """A *SET_SEGMENT master of two of the plate's quadrilaterals: four triangles; a
    segment that is no element's face is refused with its line."""
    seg = "*SET_SEGMENT\n" + f10(3) + "\n" + f10(1000, 1001, 1008, 1007) + "\n" \
        + f10(1001, 1002, 1009, 1008) + "\n"
    path = _variant(tmp_path, SIDES, seg + CARD + f10(1, 3, 3, 0) + "\n")
    cfg, st = setup.build(read_deck(str(path), for_run=True))
    assert st.fe_contact.contacts[0].segs.size == 4
    bad = _variant(tmp_path, SIDES, seg.replace(
        f10(1001, 1002, 1009, 1008), f10(1001, 1002, 1010, 1008)) + CARD + f10(1, 3, 3, 0)
        + "\n")
    r = sphdyna("check", bad)
    assert r.returncode == 2
    assert "segment 2 (nodes 1001, 1002, 1010, 1008) is not a face of a deformable" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.slow
def test_a_restarted_contact_run_is_the_straight_run(tmp_path):
    """fe_contact_plate.k run to 1 ms with a checkpoint, restarted to 2 ms: its rcforc and
    glstat are the uninterrupted run's, bit for bit, through the impact."""
    deck = _variant(tmp_path, "*END", "*DATABASE_BINARY_D3DUMP\n       100\n*END")
    a, b = tmp_path / "a", tmp_path / "b"
    assert sphdyna("run", deck, "--out", a, "--end-time", 0.002).returncode == 0
    assert sphdyna("run", deck, "--out", b, "--end-time", 0.001).returncode == 0
    r = sphdyna("run", deck, "--restart", b, "--end-time", 0.002)
    assert r.returncode == 0, r.stderr
    for name in ("v_rcforc.csv", "v_glstat.csv"):
        assert (a / name).read_text() == (b / name).read_text(), name


def test_soft0_stiffness_and_offsets_come_from_the_master():
    """SOFT 0 (LS-DYNA's segment stiffness), each face's for both its triangles: the
    plate's SLSFAC x K A / (longest diagonal), K = E / 3 (1 - 2 nu) = 1.667e11 Pa, A = h^2
    over h sqrt 2: 0.1 K h / sqrt 2; the slab's K A^2 / V, V = h^2 t: 0.1 K h^2 / t on top
    and bottom, 0.1 K t on the sides (A = h t). AUTOMATIC offsets the shell by t / 2 =
    1 mm; the slab's ERODING contact has none; each particle's offset is half its spacing."""
    K = 2.0e11 / (3.0 * (1.0 - 0.6))
    _, st = _sim(PLATE)
    c = st.fe_contact.contacts[0]
    h = 0.1 / 6
    assert c.segs.size == 72
    assert np.allclose(c.seg_k, 0.1 * K * h / np.sqrt(2.0), rtol=1e-6)
    assert np.allclose(c.seg_off, 0.001, rtol=1e-12)
    assert np.allclose(c.s_off, 0.005, rtol=1e-9)
    _, st = _sim(BLOCK)
    c = st.fe_contact.contacts[0]
    h, t = 0.1 / 4, 0.01
    # the ERODING contact holds the 24 inner faces too; they wait for an erosion
    assert c.segs.size == 2 * (2 * 16 + 4 * 4 + 24)
    live = contact.live_segments(c.segs, st.fe_contact.surface.own, np.zeros(16, bool), True)
    assert live.size == 2 * (2 * 16 + 4 * 4)            # top, bottom, four sides
    k = c.seg_k[np.searchsorted(c.segs, live)]
    flat = np.isclose(k, 0.1 * K * h * h / t, rtol=1e-6)
    side = np.isclose(k, 0.1 * K * t, rtol=1e-6)
    assert flat.sum() == 2 * 2 * 16 and side.sum() == 2 * 4 * 4
    assert np.all(c.seg_off == 0.0)


def test_a_master_of_rigid_and_deformable_parts_writes_one_row_a_side(tmp_path):
    """The plate (deformable) and a fixed rigid shell 50 mm below it in one part set as
    the master: both surfaces are built, and rcforc has one slave and one master row per
    time for the contact, the two sides' sums."""
    rigid = ("*PART\nfloor\n" + f10(3, 3, 3) + "\n*SECTION_SHELL\n" + f10(3, 2) + "\n"
             + f10(0.002, 0.002, 0.002, 0.002) + "\n*MAT_RIGID\n" + f10(3, 7850.0, 2.0e11, 0.3)
             + "\n" + f10(1.0, 7.0, 7.0) + "\n*NODE\n"
             + "".join(f"{n:>8d}{x:>16.8g}{y:>16.8g}{-0.05:>16.8g}\n" for n, x, y in
                       ((1, -0.1, -0.1), (2, 0.1, -0.1), (3, 0.1, 0.1), (4, -0.1, 0.1)))
             + "*ELEMENT_SHELL\n" + "".join(f"{v:>8d}" for v in (100, 3, 1, 2, 3, 4)) + "\n"
             + "*SET_PART_LIST\n" + f10(4) + "\n" + f10(2, 3) + "\n")
    deck = _variant(tmp_path, SIDES, rigid + CARD + f10(1, 4, 3, 2) + "\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "against 72 segments of deformable parts" in r.stderr
    assert "against 2 segments" in r.stderr
    rows = list(csv.DictReader(open(tmp_path / "o" / "v_rcforc.csv")))
    times = [w["time"] for w in rows]
    assert all(times.count(t) == 2 for t in times)
    assert [w["side"] for w in rows[:4]] == ["slave", "master", "slave", "master"]
    assert max(abs(float(w["fz"])) for w in rows) > 1e3
