"""Rigid parts and SPH-to-surface contact: the reader's view of structures, the container
against its symmetry-plane twin, forces against weight and momentum, no leaks."""
import csv
import json
import os
import shutil
import subprocess
import textwrap

import meshio
import numpy as np
import pytest

from deckgen import f10
from cli import sphdyna, read_pvd
from sphdyna.model.errors import InputErrors
from sphdyna.validation import structures as S
from sphdyna.validation.decks import node_lines

HERE = os.path.dirname(__file__)


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------ the container

@pytest.fixture(scope="module")
def tank2d(tmp_path_factory):
    return S.run_containers(str(tmp_path_factory.mktemp("tank2d")), dim=2)


@pytest.mark.slow
def test_shell_container_matches_its_symmetry_plane_twin_2d(tank2d):
    """The still-water tank in a fixed rigid container met by contact settles to the
    height of the same tank between symmetry planes (measured: 1.6e-6 apart; band 1e-5),
    and the container carries the water's weight (measured +0.020 %; band 0.1 %, the
    column's leftover motion under the damping)."""
    sym, shells = tank2d["symmetry"], tank2d["shells"]
    assert sym["run"].ok and shells["run"].ok, shells["run"].message
    assert shells["height"] == pytest.approx(sym["height"], rel=1e-5)
    assert shells["floor_force"] == pytest.approx(shells["weight"], rel=1e-3)
    assert "pairing" not in shells["run"].message


@pytest.mark.slow
def test_shell_container_matches_its_symmetry_plane_twin_3d(tmp_path):
    # as in 2D: measured 1.6e-6 apart and +0.025 % of the weight
    res = S.run_containers(str(tmp_path), dim=3)
    sym, shells = res["symmetry"], res["shells"]
    assert sym["run"].ok and shells["run"].ok, shells["run"].message
    assert shells["height"] == pytest.approx(sym["height"], rel=1e-5)
    assert shells["floor_force"] == pytest.approx(shells["weight"], rel=1e-3)


@pytest.mark.slow
def test_container_study_deck_with_rigid_shells(tmp_path):
    """decks/container_varying_h_2d.k as shipped beside its twin whose
    *BOUNDARY_SPH_SYMMETRY_PLANE walls are a rigid shell container: the same height
    (measured 1.6e-6 apart; band 1e-5) and the container carries the weight (measured
    +0.36 % after the study's 1 s of settling, its leftover motion; band +-0.1 %)."""
    res = S.run_study_twins(str(tmp_path), decks=("container_varying_h_2d.k",))
    row = res["container_varying_h_2d"]
    assert row["walls"]["run"].ok and row["shells"]["run"].ok, row["shells"]["run"].message
    assert row["shells"]["height"] == pytest.approx(row["walls"]["height"], rel=1e-5)
    assert row["shells"]["force"] / row["shells"]["weight"] == pytest.approx(1.0036, abs=1e-3)


def test_segment_set_master_matches_the_part_master(tank2d, tmp_path):
    """The 2D container met through a *SET_SEGMENT of its three inner edges (MSTYP 0)
    instead of the whole part: the same settled water."""
    from sphdyna.validation.decks import tank_deck
    text, info = tank_deck(dim=2, walls="shells", nz_per_h=20, endtim=0.6)
    old = "*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 2, 3, 3)
    assert old in text
    text = text.replace(old, "*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 5, 3, 0))
    text = text.replace("*END", "*SET_SEGMENT\n" + f10(5) + "\n" + f10(3, 4) + "\n"
                        + f10(6, 7) + "\n" + f10(12, 9) + "\n*END")
    deck = tmp_path / "tank.k"
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "against 3 segments" in r.stderr
    from sphdyna.studies.container import fluid_height
    m = meshio.read(read_pvd(tmp_path / "o" / "tank.pvd")[-1][1])
    height = fluid_height(m.points[:, 1], m.point_data["mass"], info["dx"])
    assert height == pytest.approx(tank2d["shells"]["height"], rel=1e-3)


def test_segment_off_the_rigid_parts_is_refused(tmp_path):
    from sphdyna.validation.decks import tank_deck
    text, _ = tank_deck(dim=2, walls="shells", nz_per_h=10, endtim=0.1)
    text = text.replace("*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 2, 3, 3),
                        "*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 5, 3, 0))
    # node 99 belongs to no element
    text = text.replace("*END", "*NODE\n" + f"{99:>8d}{0.5:>16.8e}{0.0:>16.8e}{0.0:>16.8e}"
                        + "\n*SET_SEGMENT\n" + f10(5) + "\n" + f10(3, 99) + "\n*END")
    deck = tmp_path / "tank.k"
    deck.write_text(text)
    r = sphdyna("check", deck)
    assert r.returncode == 2
    assert "segment 1 (nodes 3, 99) is not on one structure part" in r.stderr


def test_surfaces_are_a_second_time_series(tank2d, tmp_path):
    d = tank2d["shells"]["run"].out_dir
    states = read_pvd(os.path.join(d, "tank_surfaces.pvd"))
    parts = read_pvd(os.path.join(d, "tank.pvd"))
    assert [t for t, _ in states] == [t for t, _ in parts]
    m = meshio.read(states[-1][1])
    assert m.cells[0].type == "quad" and m.cells[0].data.shape == (3, 4)
    assert set(m.cell_data["part_id"][0]) == {2}
    body = rows(os.path.join(d, "tank_rbdout.csv"))
    assert float(body[-1]["dx"]) == 0.0 and float(body[-1]["vy"]) == 0.0   # held: CMO 1


@pytest.mark.skipif(shutil.which("pvpython") is None and not os.environ.get("CI"),
                    reason="pvpython not installed (make test installs it)")
def test_paraview_reads_the_surfaces(tank2d, tmp_path):
    d = tank2d["shells"]["run"].out_dir
    script = tmp_path / "probe.py"
    script.write_text(textwrap.dedent(f"""
        from paraview.simple import PVDReader
        import json
        r = PVDReader(FileName={os.path.join(d, 'tank_surfaces.pvd')!r})
        r.UpdatePipelineInformation()
        times = list(r.TimestepValues)
        r.UpdatePipeline(times[-1])
        info = r.GetDataInformation()
        print("RESULT" + json.dumps({{"times": times, "cells": info.GetNumberOfCells(),
                                      "cell": list(r.CellData.keys())}}))
    """))
    r = subprocess.run(["pvpython", "--force-offscreen-rendering", str(script)],
                       capture_output=True, text=True, timeout=300)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("RESULT")]
    assert line, r.stdout + r.stderr
    res = json.loads(line[0][6:])
    assert res["times"] == pytest.approx([t for t, _ in read_pvd(os.path.join(d, "tank.pvd"))],
                                         rel=1e-15, abs=0)
    assert res["cells"] == 3 and res["cell"] == ["part_id"]


# ------------------------------------------------------------------ impact

@pytest.mark.slow
def test_projectile_on_a_fixed_plate(tmp_path):
    """A water cylinder at 100 m/s onto a fixed rigid plate (VDC 20): the impulse on the
    plate is m v (measured 0.9954 by the end, the tail still arriving: band 0.99-1.0), and
    it equals the water's loss of momentum (measured to 1e-4); the steady force is
    rho v^2 A, the jet's momentum flux (Wilbeck's steady phase; measured 0.957, +-0.03 for
    a platform's other rounding)."""
    res = S.run_bird(str(tmp_path), vdc=20.0)
    assert res["run"].ok, res["run"].message
    assert 0.99 < res["impulse_ratio"] <= 1.0
    assert res["impulse"] == pytest.approx(res["fluid_dp"], rel=1e-3)
    assert res["steady_ratio"] == pytest.approx(0.957, abs=0.03)


@pytest.mark.slow
def test_projectile_on_a_free_plate_keeps_momentum(tmp_path):
    res = S.run_bird(str(tmp_path), free=True)
    assert res["run"].ok, res["run"].message
    assert abs(res["momentum_error"]) < 0.01
    gl = rows(os.path.join(str(tmp_path), "bird_glstat.csv"))
    rbd = rows(os.path.join(str(tmp_path), "bird_rbdout.csv"))
    v = np.array([float(rbd[-1][k]) for k in ("vx", "vy", "vz")])
    assert float(gl[-1]["rigid_kinetic_energy"]) == pytest.approx(
        0.5 * res["plate_mass"] * v @ v, rel=0.02)   # a little spin besides
    assert res["plate_v"] < -0.3 * 100.0      # the plate, as heavy as the water, is thrown


@pytest.mark.slow
@pytest.mark.parametrize("v,vx,thickness", [(2000.0, 0.0, 1e-6), (100.0, 1500.0, 1e-5)])
def test_no_particle_crosses_a_thin_plate(tmp_path, v, vx, thickness):
    """Head on at 2,000 m/s against a plate 1 um thick, and a jet grazing it at 1,500 m/s:
    no particle is ever behind the plate."""
    deck = S.stream_deck(str(tmp_path / "stream.k"), v=v, vx=vx, thickness=thickness)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    seen = 0
    for _, f in read_pvd(tmp_path / "o" / "stream.pvd"):
        m = meshio.read(f)
        over = (np.abs(m.points[:, 0]) < 0.02) & (np.abs(m.points[:, 1]) < 0.02)
        if over.any():
            seen += 1
            assert m.points[over, 2].min() > 0.0
    assert seen >= 2


@pytest.mark.slow
def test_sloshing_period_against_linear_theory(tmp_path):
    """The tank in a container driven sideways by a prescribed displacement at its first
    mode, then free: the period is that of omega^2 = g k tanh(k d) (measured -2.3 %)."""
    res = S.run_slosh(str(tmp_path))
    assert res["run"].ok, res["run"].message
    assert res["period"] == pytest.approx(res["theory"], rel=0.05)


@pytest.mark.slow
def test_sloshing_against_faltinsen_experiment(tmp_path):
    """Faltinsen et al. (2000), Fig. 7: the tank (1.73 m, water 0.6 m deep, 30 particles
    deep) forced sideways from rest by a prescribed velocity, A = 32 mm at T = 1.3 s; the
    elevation 0.05 m from the left wall over 10 s against the measured one. The RMS
    difference is below linear potential theory's (measured 0.12 against 0.171 of the
    measured peak) and the crest times are within 0.1 s. (The largest crest comes out about
    30 % higher than measured, linear theory's 11 %: docs/validation.md.)"""
    res = S.run_faltinsen(str(tmp_path), nz=30)
    assert res["run"].ok, res["run"].message
    assert res["rms"] < 0.8 * res["rms_linear"]
    assert res["rms"] < 0.15
    t, eta, te, ee = res["t"], res["eta"], res["t_exp"], res["eta_exp"]
    for a, b in ((2.0, 2.8), (3.6, 4.4), (7.4, 8.0), (8.8, 9.6)):
        k, ke = (t >= a) & (t < b), (te >= a) & (te < b)
        assert t[k][eta[k].argmax()] == pytest.approx(te[ke][ee[ke].argmax()], abs=0.1)


@pytest.mark.slow
def test_wilbeck_pressures_on_a_fixed_plate(tmp_path):
    """The bird at 100 m/s, 8 particles across its radius, on the fixed plate: the centre's
    pressure (the mean within 0.3 R of the axis on the plate) rises in the shock phase to the
    order of the Hugoniot pressure rho (c + s v) v = 167 MPa, the release from the rear face
    leaves it at the cutoff (cavitated) for a time, and over the steady phase it is the
    stagnation pressure rho v^2 / 2 = 5 MPa. Measured: steady 1.109 x the stagnation
    pressure, peak 1.379 x the Hugoniot pressure (a mean over the plate's centre at 2 us
    states: the shock's own peak; +29 % steady at 5 across). Bands: +-0.03 and +-0.05, a
    platform's other rounding on a deterministic run (the peak is one state's value)."""
    res = S.run_bird_pressure(str(tmp_path), nr=8)
    assert res["run"].ok, res["run"].message
    assert res["steady"] / res["stagnation"] == pytest.approx(1.109, abs=0.03)
    assert res["peak"] / res["hugoniot"] == pytest.approx(1.379, abs=0.05)
    assert res["peak"] > 20.0 * res["steady"]
    lo, hi = res["cavitated"]
    assert lo < 60e-6 and hi > 120e-6 and hi < 0.4 * S.BIRD_L / 100.0


# ------------------------------------------------------------------ rigid bodies

def _block_deck(path, motion=None, cmo=(1.0, 7.0, 7.0), ro=2000.0):
    """A resting water block (no gravity) beside a rigid unit-cube hexahedron plus a
    tetrahedron (ELEMENT_SOLID, repeated nodes)."""
    cube = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1],
            [0, 1, 1]]
    tet = [[2, 0, 0], [3, 0, 0], [2, 1, 0], [2, 0, 1]]
    pts = np.array(cube + tet, dtype=float)
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(0.01), "*CONTROL_SPH",
             f10(1, None, None, 3), "*DATABASE_BINARY_D3PLOT", f10(0.005),
             "*DATABASE_RBDOUT", f10(0.001),
             "*PART", "water", f10(1, 1, 1, 1), "*SECTION_SPH", f10(1, 1.2),
             "*MAT_NULL", f10(1, 1000.0), "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 2.2e9),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 5.0, 1.0, 1.0, 1.0), f10(1, 4, 4, 4),
             "*PART", "block", f10(2, 2, 2), "*SECTION_SOLID", f10(2, 1),
             "*MAT_RIGID", f10(2, ro, 2.0e11, 0.3), f10(*cmo),
             "*NODE", node_lines(np.arange(1, 13), pts).rstrip("\n"),
             "*ELEMENT_SOLID", "".join(f"{v:>8d}" for v in (1, 2, *range(1, 9))),
             "".join(f"{v:>8d}" for v in (2, 2, 9, 10, 11, 12, 12, 12, 12, 12)),
             "*CONTACT_AUTOMATIC_NODES_TO_SURFACE", f10(1, 2, 3, 3)]
    if motion:
        lines += ["*BOUNDARY_PRESCRIBED_MOTION_RIGID", f10(2, *motion),
                  "*DEFINE_CURVE", f10(7), f"{0.0:>20}{1.0:>20}", f"{1.0:>20}{1.0:>20}"]
    lines.append("*END")
    path.write_text("\n".join(lines) + "\n")
    return path


def test_rigid_solid_mass_and_prescribed_velocity(tmp_path):
    """ELEMENT_SOLID mass is RO x volume (a unit cube and a tetrahedron of volume 1/6:
    2000 x 7/6); *BOUNDARY_PRESCRIBED_MOTION_RIGID DOF 1 VAD 0 at 3 m/s moves the centre by
    exactly 3 t, the held DOFs stay put."""
    deck = _block_deck(tmp_path / "block.k", motion=(1, 0, 7, 3.0))
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "mass 2333.33" in r.stderr
    body = rows(tmp_path / "o" / "block_rbdout.csv")
    for row in body[1:]:
        t = float(row["time"])
        assert float(row["dx"]) == pytest.approx(3.0 * t, rel=1e-9, abs=1e-12)
        assert float(row["dy"]) == 0.0 and float(row["dz"]) == 0.0
    surf = read_pvd(tmp_path / "o" / "block_surfaces.pvd")
    m = meshio.read(surf[-1][1])
    # the cube's six faces and the tetrahedron's four
    assert sum(len(c.data) for c in m.cells) == 10


def _first_contact_force(tmp_path, name, e=3.0e6, soft=0, control=""):
    """The water block's bottom layer (16 particles, s = 0.125) set 0.05 into the contact
    zone of the unit cube's top face: the contact force at t = 0."""
    deck = _block_deck(tmp_path / f"{name}.k")
    text = deck.read_text().replace(f10(0.0, 0.0, 5.0, 1.0, 1.0, 1.0),
                                    f10(0.0, 0.0, 0.95, 1.0, 1.0, 1.0))
    text = text.replace(f10(2, 2000.0, 2.0e11, 0.3), f10(2, 2000.0, e, 0.0))
    text = text.replace("*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 2, 3, 3),
                        "*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n" + f10(1, 2, 3, 3) + "\n"
                        + f10() + "\n" + f10() + "\n" + f10(soft))
    text = text.replace("*DATABASE_RBDOUT", control + "*DATABASE_RCFORC\n" + f10(0.001)
                        + "\n*DATABASE_RBDOUT")
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / name)
    assert r.returncode == 0, r.stderr
    first = rows(tmp_path / name / f"{name}_rcforc.csv")[0]
    assert float(first["time"]) == 0.0
    return float(first["fz"])


@pytest.mark.slow
def test_contact_stiffness_follows_soft(tmp_path):
    """SOFT 0: each particle is pushed by SLSFAC x K A^2 / V x depth (LS-DYNA's solid-face
    penalty; K = E / 3 (1 - 2 PR) = 1e6, the face A = 1 of a cube of V = 1): 16 x 0.1 x 1e6
    x 0.05 = 8e4 N exactly, twice that with SLSFAC 0.2. SOFT 1 takes the larger of that and
    SOFSCL m / dt^2; a steel cube's SOFT 0 stiffness (K = 1.7e11) is capped at KMAX m / dt^2,
    KMAX / SOFSCL = 5 times SOFT 1's at the same step."""
    from sphdyna.engine.rigid import KMAX
    assert _first_contact_force(tmp_path, "soft0") == pytest.approx(8.0e4, rel=1e-12)
    assert _first_contact_force(tmp_path, "slsfac", control="*CONTROL_CONTACT\n"
                                + f10(0.2) + "\n") == pytest.approx(1.6e5, rel=1e-12)
    soft1 = _first_contact_force(tmp_path, "soft1", soft=1)
    assert soft1 > 100.0 * 8.0e4
    steel = _first_contact_force(tmp_path, "steel", e=2.0e11)
    assert steel / soft1 == pytest.approx(KMAX / 0.1, rel=1e-9)
    # SOFT 2 (pinball, surface-to-surface only) runs as SOFT 0
    assert _first_contact_force(tmp_path, "soft2", soft=2) == pytest.approx(8.0e4, rel=1e-12)


def test_part_inertia_gives_mass_centre_and_start_velocity(tmp_path):
    """*PART_INERTIA: TM, the centre XC..ZC and VTX..VRZ replace what the elements give; a
    free body with no contact force keeps its velocity and spin."""
    deck = _block_deck(tmp_path / "block.k", cmo=(0.0, 0.0, 0.0))
    text = deck.read_text().replace(
        "*PART\nblock\n         2         2         2\n",
        "*PART_INERTIA\nblock\n         2         2         2\n"
        + f10(0.5, 0.5, 0.5, 5.0) + "\n" + f10(1.0, 0.0, 0.0, 1.0, 0.0, 1.0) + "\n"
        + f10(2.0, 0.0, 0.0, 0.0, 0.0, 0.5) + "\n")
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "mass 5," in r.stderr and "free" in r.stderr
    body = rows(tmp_path / "o" / "block_rbdout.csv")
    for row in body[1:]:
        t = float(row["time"])
        assert float(row["dx"]) == pytest.approx(2.0 * t, rel=1e-9)
        assert float(row["wz"]) == pytest.approx(0.5, rel=1e-12)
        assert float(row["x"]) == pytest.approx(0.5 + 2.0 * t, rel=1e-9)


@pytest.mark.slow
def test_tp3_style_rotor_carries_its_hughes_liu_blade(tmp_path):
    """tests/decks/rotor_bird.k, modelled on the public SPH bird-strike deck "TP 3": a
    rigid hub (*PART_INERTIA, CMO 1 holding all but the spin, spun at -546.64 rad/s by
    *BOUNDARY_PRESCRIBED_MOTION_RIGID) carries a deformable blade of co-rotational
    Hughes-Liu shells (ELFORM 11) by its root nodes 1 and 2, which are the hub's nodes too
    and its *CONSTRAINED_EXTRA_NODES_SET. In every state the blade's root is where the
    hub's nodes are (they are one node), turned about the hub's axis by the prescribed
    angle; the bird starts with its 0.5 m v^2 = 562.5 J; the hub's mass stays *PART_INERTIA's
    0.13 kg (IFLAG 0)."""
    deck = os.path.join(HERE, "decks", "rotor_bird.k")
    r = sphdyna("check", deck)
    assert r.returncode == 0, r.stderr
    assert not [ln for ln in r.stderr.splitlines() if ln.startswith("sphdyna: error:")]
    assert "part 1 'blade': structure, 1 shell" in r.stdout
    r = sphdyna("run", deck, "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    assert "rigid part 2 'hub': mass 0.13," in r.stderr
    glstat = rows(tmp_path / "rotor_bird_glstat.csv")
    assert float(glstat[0]["kinetic_energy"]) == pytest.approx(562.5, rel=1e-12)
    states = read_pvd(tmp_path / "rotor_bird_surfaces.pvd")
    assert len(states) == 2 and states[-1][0] >= 1e-3   # the start and ENDTIM
    for t, path in states:
        m = meshio.read(path)
        ids, x = m.point_data["node_id"], m.points
        for nid in (1, 2):
            hub, blade = np.flatnonzero(ids == nid)   # the rigid copy first
            np.testing.assert_allclose(x[blade], x[hub], rtol=0, atol=1e-14)
            r0 = np.array([0.05, -0.1 if nid == 1 else 0.1])
            a = -546.6400146 * t
            turned = [r0[0] * np.cos(a) - r0[1] * np.sin(a),
                      r0[0] * np.sin(a) + r0[1] * np.cos(a), 0.1]
            np.testing.assert_allclose(x[blade], turned, rtol=0, atol=1e-9)


def test_extra_nodes_merge_their_mass_into_a_part_inertia_body_with_iflag_1(tmp_path):
    """IFLAG 1 on *CONSTRAINED_EXTRA_NODES_SET: the hub's *PART_INERTIA mass 0.13 kg gains
    the blade's nodal masses at its root nodes 1 and 2, a quarter each of the one shell's
    rho t A = 4000 x 0.003 x (0.45 x 0.2) = 1.08 kg: 0.67 kg."""
    deck = tmp_path / "rotor_bird.k"
    text = open(os.path.join(HERE, "decks", "rotor_bird.k")).read()
    card = "*CONSTRAINED_EXTRA_NODES_SET\n         2         1\n"
    assert card in text
    deck.write_text(text.replace(card, card.rstrip("\n") + "         1\n"))
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--end-time", "1e-12")
    assert r.returncode == 0, r.stderr
    assert "rigid part 2 'hub': mass 0.67," in r.stderr, r.stderr


def test_merged_masses_move_the_centre_and_the_inertia():
    """A body of 2 kg at the origin with I = 1 (identity) and a 1 kg node at (3, 0, 0): 3 kg
    at (1, 0, 0); I about it = the body's moved by (-1, 0, 0) (diag 1, 3, 3) plus the
    node's at (2, 0, 0) (diag 0, 4, 4); a body spinning at w = (0, 0, 2) has its centre's
    velocity w x (1, 0, 0) = (0, 2, 0) then."""
    from sphdyna.engine import rigid
    from sphdyna.engine.fe.tied import _merge_masses
    b = rigid.Body(1, "b", np.zeros(0, np.int64), 2.0, np.zeros(3), np.eye(3),
                   np.zeros(6, bool))
    b.w = np.array([0.0, 0.0, 2.0])
    _merge_masses(b, np.array([1.0]), np.array([[3.0, 0.0, 0.0]]))
    assert b.mass == 3.0
    np.testing.assert_allclose(b.c0, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(b.inertia, np.diag([1.0, 7.0, 7.0]), atol=1e-14)
    np.testing.assert_allclose(b.v, [0, 2, 0], atol=1e-15)


def test_constrained_rigid_bodies_move_as_one(tmp_path):
    """*CONSTRAINED_RIGID_BODIES: the tetrahedron as its own rigid part 3 joins the cube
    (part 2): one body of mass 2000 x 7/6 that follows the cube's prescribed motion."""
    deck = _block_deck(tmp_path / "block.k", motion=(1, 0, 7, 3.0))
    text = deck.read_text()
    tet = "".join(f"{v:>8d}" for v in (2, 2, 9, 10, 11, 12, 12, 12, 12, 12))
    assert tet in text
    text = text.replace(tet, "".join(f"{v:>8d}" for v in (2, 3, 9, 10, 11, 12, 12, 12, 12,
                                                             12)))
    text = text.replace("*END", "*PART\ntet\n" + f10(3, 3, 2) + "\n*SECTION_SOLID\n"
                        + f10(3, 1) + "\n*CONSTRAINED_RIGID_BODIES\n" + f10(2, 3)
                        + "\n*END")
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "mass 2333.33" in r.stderr and r.stderr.count("rigid part ") == 1
    body = rows(tmp_path / "o" / "block_rbdout.csv")
    assert {row["part"] for row in body} == {"2"}
    t = float(body[-1]["time"])
    assert float(body[-1]["dx"]) == pytest.approx(3.0 * t, rel=1e-9)


def test_free_body_without_mass_is_refused(tmp_path):
    deck = _block_deck(tmp_path / "block.k", cmo=(0.0, 0.0, 0.0), ro=0.0)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert "*MAT_RIGID field RO: density RO 0.0 must be > 0" in r.stderr
    assert "Traceback" not in r.stderr


# ------------------------------------------------------------------ the reader

def test_contact_on_a_deformable_part_is_read():
    """bird_plate.k's bird meets its deformable plate by contact: nothing about it is
    refused (what is left is TEROD)."""
    r = sphdyna("check", os.path.join(HERE, "decks", "bird_plate.k"))
    assert r.returncode == 2
    assert not [ln for ln in r.stderr.splitlines() if "deformable" in ln]
    assert "field TEROD" in r.stderr


def test_contact_title_spells_the_id_card(tmp_path):
    from sphdyna.deck import read_deck
    text = open(S.stream_deck(str(tmp_path / "s.k"))).read().replace(
        "*CONTACT_NODES_TO_SURFACE\n", "*CONTACT_NODES_TO_SURFACE_TITLE\n        42 the plate\n")
    (tmp_path / "t.k").write_text(text)
    scene = read_deck(str(tmp_path / "t.k"), for_run=True)
    c = scene.contacts[0]
    assert (c.cid, c.heading, c.ssid, c.msid, c.sstyp, c.mstyp) == (42, "the plate", 1, 2, 3, 3)


def test_rigid_sph_part_is_refused(tmp_path):
    from sphdyna.deck import read_deck
    text = open(S.stream_deck(str(tmp_path / "s.k"))).read().replace(
        "*PART\nstream\n         1         1         1         1",
        "*PART\nstream\n         1         1         2         1")
    (tmp_path / "t.k").write_text(text)
    with pytest.raises(InputErrors) as info:
        read_deck(str(tmp_path / "t.k"), for_run=True)
    assert any("rigid SPH particles are not modelled" in str(p) for p in info.value.problems)


def test_a_velocity_or_contact_through_a_set_of_no_node_is_said(tmp_path):
    """A *SET_NODE_LIST_GENERATE range of ids the deck never defines keeps none (as
    LS-DYNA's decks need), so an *INITIAL_VELOCITY or a contact's slave set through it acts
    on nothing: `check` says so for each, with its line and field."""
    text = open(os.path.join(HERE, "decks", "rotor_bird.k")).read()
    text = text.replace("*SET_PART_LIST\n", "*SET_NODE_LIST_GENERATE\n       101\n      1001"
                        "      1125\n*SET_PART_LIST\n", 1)
    text = text.replace("       101         1         3         2\n",
                        "       101         1         4         2\n", 1)
    text = text.replace("*END", "*INITIAL_VELOCITY\n       101\n       0.0       0.0    -100.0"
                        "\n*END")
    deck = tmp_path / "rotor.k"
    deck.write_text(text)
    r = sphdyna("check", deck)
    assert r.returncode == 0, r.stderr
    said = [ln for ln in r.stderr.splitlines() if "holds none of the scene's nodes" in ln]
    assert len(said) == 2, r.stderr
    assert any("*INITIAL_VELOCITY field NSID" in ln for ln in said), said
    assert any("field SSID" in ln for ln in said), said
