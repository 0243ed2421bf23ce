"""Time histories: NODOUT, SPHOUT and MATSUM against the VTU states and glstat of the same
run (the same cycle's arrays), their DT, and bad history ids refused."""
import csv

import meshio
import numpy as np
import pytest

from cli import read_pvd, sphdyna
from deckgen import f10


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _deck(path, extra=""):
    """A 4 x 4 x 4 water block (and a second one, 4 x 4 x 8) falling onto a symmetry plane:
    histories every 1 ms (SPHOUT every 2 ms), states every 5 ms."""
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(0.01),
             "*DATABASE_BINARY_D3PLOT", f10(0.005), "*DATABASE_GLSTAT", f10(0.001),
             "*DATABASE_NODOUT", f10(0.001), "*DATABASE_SPHOUT", f10(0.002),
             "*DATABASE_MATSUM", f10(0.001),
             "*DATABASE_HISTORY_NODE", f10(1, 5, 64),
             "*DATABASE_HISTORY_SPH_SET", f10(1),
             "*SET_NODE_LIST", f10(1), f10(3, 4, 22),
             "*PART", "water", f10(1, 1, 1, 1), "*SECTION_SPH", f10(1, 1.2),
             # water's bulk modulus: a step of 0.27 ms, below the histories' 1 ms
             "*MAT_NULL", f10(1, 1000.0), "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 2.2e9),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, 1.0, 1.0, 1.0), f10(1, 4, 4, 4),
             "*PART", "second block", f10(2, 1, 1, 1),
             "*DEFINE_SPH_MESH_BOX", f10(5.0, 0.0, 0.0, 1.0, 1.0, 2.0), f10(2, 4, 4, 8),
             "*BOUNDARY_SPH_SYMMETRY_PLANE", f10(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
             "*LOAD_BODY_Z", f10(1), "*DEFINE_CURVE", f10(1), f"{0.0:>20}{9.81:>20}",
             f"{1.0:>20}{9.81:>20}",
             extra, "*END"]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def falling(tmp_path_factory):
    d = tmp_path_factory.mktemp("hist")
    r = sphdyna("run", _deck(d / "block.k"), "--out", d / "o")
    assert r.returncode == 0, r.stderr
    return d / "o"


def _at(table, t):
    """The rows of a history written at the cycle of time t (12 significant digits)."""
    return [row for row in table if float(row["time"]) == pytest.approx(t, rel=1e-11)]


def test_history_times_follow_their_dt(falling):
    nod = rows(falling / "block_nodout.csv")
    sph = rows(falling / "block_sphout.csv")
    times = sorted({float(r["time"]) for r in nod})
    # the first cycle at or past each k x DT (never more than one a cycle), and the end
    dt = max(float(r["dt"]) for r in rows(falling / "block_glstat.csv"))
    assert times[0] == 0.0 and len(times) == 11
    assert all(k * 0.001 <= t < k * 0.001 + dt for k, t in enumerate(times[:10]))
    assert len({float(r["time"]) for r in sph}) == 6
    assert {int(r["node"]) for r in nod} == {1, 5, 64}
    assert {int(r["particle"]) for r in sph} == {3, 4, 22}
    # times without float noise: 12 significant digits at most
    assert all(len(r["time"].replace("0.", "").lstrip("0")) <= 13 for r in nod)


def test_nodout_and_sphout_are_the_states_arrays(falling):
    nod = rows(falling / "block_nodout.csv")
    sph = rows(falling / "block_sphout.csv")
    compared = 0
    for t, f in read_pvd(falling / "block.pvd"):
        m = meshio.read(f)
        pd = m.point_data
        ids = list(pd["node_id"])
        for row in _at(nod, t):
            i = ids.index(int(row["node"]))
            for k, a in enumerate("xyz"):
                assert float(row[a]) == pytest.approx(m.points[i, k], rel=1e-12, abs=1e-15)
                assert float(row["v" + a]) == pytest.approx(pd["velocity"][i, k], rel=1e-12,
                                                            abs=1e-15)
                assert float(row["a" + a]) == pytest.approx(pd["acceleration"][i, k],
                                                            rel=1e-12, abs=1e-12)
                assert float(row["d" + a]) == pytest.approx(pd["displacement"][i, k],
                                                            rel=1e-12, abs=1e-15)
            compared += 1
        for row in _at(sph, t):
            i = ids.index(int(row["particle"]))
            for col, field in (("density", "density"), ("pressure", "pressure"), ("h", "h"),
                               ("internal_energy", "internal_energy")):
                assert float(row[col]) == pytest.approx(pd[field][i], rel=1e-12, abs=1e-12)
            assert int(row["neighbours"]) == int(pd["neighbours"][i])
            compared += 1
    assert compared == 3 * 3 + 3 * 2   # three states, the second at 5 ms has no SPHOUT row


def test_matsum_sums_to_glstat(falling):
    """Per part (the second block twice as tall: twice the mass), summing to glstat's
    totals at every row."""
    ms = rows(falling / "block_matsum.csv")
    gl = rows(falling / "block_glstat.csv")
    assert len(ms) == 2 * len(gl) == 22
    for k, b in enumerate(gl):
        a = ms[2 * k: 2 * k + 2]
        assert [int(r["part"]) for r in a] == [1, 2]
        assert all(float(r["time"]) == float(b["time"]) for r in a)
        for col in ("kinetic_energy", "internal_energy", "momentum_z"):
            assert sum(float(r[col]) for r in a) == pytest.approx(float(b[col]), rel=1e-12,
                                                                   abs=1e-12)
        assert [float(r["mass"]) for r in a] == pytest.approx([1000.0, 2000.0], rel=1e-12)


@pytest.mark.parametrize("card,line,message", [
    ("*DATABASE_HISTORY_NODE", f10(1, 999), "ID2 999 does not name any node"),
    ("*DATABASE_HISTORY_SPH_SET", f10(7), "7 does not name any *SET_NODE"),
])
def test_bad_history_ids_are_refused(tmp_path, card, line, message):
    deck = _deck(tmp_path / "bad.k", extra=f"{card}\n{line}")
    r = sphdyna("check", deck)
    assert r.returncode == 2
    assert message in r.stderr and "bad.k:" in r.stderr and card in r.stderr


@pytest.mark.slow
def test_sphout_of_a_solid_has_its_stress(tmp_path):
    """The Taylor bar's SPHOUT for three particles: the stress (deviator less p) and the
    plastic strain of the VTU state of the same cycle."""
    from sphdyna.validation.cases import DECKS
    text = open(f"{DECKS}/taylor_bar_3d.k").read().replace(
        "*END", "*DATABASE_SPHOUT\n" + f10(5e-6) + "\n*DATABASE_HISTORY_SPH\n"
        + f10(1, 2, 3) + "\n*END")
    deck = tmp_path / "taylor.k"
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--end-time", "2e-5")
    assert r.returncode == 0, r.stderr
    sph = rows(tmp_path / "o" / "taylor_sphout.csv")
    assert list(sph[0])[-8:] == ["sxx", "syy", "szz", "sxy", "syz", "szx", "von_mises",
                                 "effective_plastic_strain"]
    m = meshio.read(read_pvd(tmp_path / "o" / "taylor.pvd")[-1][1])
    t = read_pvd(tmp_path / "o" / "taylor.pvd")[-1][0]
    last = _at(sph, t)
    assert len(last) == 3
    ids = list(m.point_data["node_id"])
    assert max(float(r["effective_plastic_strain"]) for r in last) > 0.0
    for row in last:
        i = ids.index(int(row["particle"]))
        for k, c in enumerate(("sxx", "syy", "szz", "sxy", "syz", "szx")):
            assert float(row[c]) == pytest.approx(m.point_data["stress"][i, k], rel=1e-12,
                                                  abs=1e-6)
        assert float(row["von_mises"]) == pytest.approx(m.point_data["von_mises"][i],
                                                        rel=1e-12)
        assert float(row["effective_plastic_strain"]) == pytest.approx(
            m.point_data["effective_plastic_strain"][i], rel=1e-12, abs=1e-15)


def _cubic_w(r, h):
    """The 2D cubic spline (Monaghan 1992), written out independently of the engine."""
    q = r / h
    f = np.where(q < 1, 1 - 1.5 * q ** 2 + 0.75 * q ** 3,
                 np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    return 10.0 / (7.0 * np.pi * h * h) * f


def test_probes_in_a_still_tank(tmp_path):
    """Probes in the settled 2D tank (deck directives and --probe): the pressure, density
    and velocity are Shepard's interpolation of the last state's particles (a brute-force
    sum here, to 1e-9), the pressure is the weight of the water above the point (within
    1.5 % of rho g H; measured 0.2-0.8 %), and a probe above the water reads NaN."""
    from sphdyna.validation.decks import tank_deck
    text, info = tank_deck(dim=2, walls="symmetry", endtim=0.6, dt_out=0.3)
    deck = tmp_path / "tank.k"
    deck.write_text(text.replace("*KEYWORD", "*KEYWORD\n$ sphdyna: probe = 0.5, 0.25\n"
                                 "$ sphdyna: probe = 0.5 0.1", 1))
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--probe", "0.5,0.8", "--probe",
                "0.2,0.4")
    assert r.returncode == 0, r.stderr
    t, f = read_pvd(tmp_path / "o" / "tank.pvd")[-1]
    last = _at(rows(tmp_path / "o" / "tank_probes.csv"), t)
    assert [int(p["probe"]) for p in last] == [1, 2, 3, 4]
    m = meshio.read(f)
    xy, pd = m.points[:, :2], m.point_data
    vol = pd["mass"] / pd["density"]
    rho_g_h = info["rho0"] * info["g"] * info["H"]
    for p in last:
        pt = np.array([float(p["x"]), float(p["y"])])
        w = vol * _cubic_w(np.linalg.norm(xy - pt, axis=1), pd["h"])
        if w.sum() == 0.0:
            assert p["pressure"] == "nan" and float(p["kernel_sum"]) == 0.0
            continue
        assert float(p["kernel_sum"]) == pytest.approx(w.sum(), rel=1e-9)
        assert float(p["pressure"]) == pytest.approx(w @ pd["pressure"] / w.sum(), rel=1e-9)
        assert float(p["density"]) == pytest.approx(w @ pd["density"] / w.sum(), rel=1e-9)
        assert float(p["vy"]) == pytest.approx(w @ pd["velocity"][:, 1] / w.sum(), rel=1e-6,
                                               abs=1e-12)
        # the weight above the point, each particle a cell (m / rho)^(1/2) tall
        dy = np.sqrt(vol)
        above = np.clip((xy[:, 1] + dy / 2 - pt[1]) / dy, 0.0, 1.0)
        weight = info["g"] * np.sum(pd["mass"] * above) / info["W"]
        assert abs(float(p["pressure"]) - weight) < 0.015 * rho_g_h
    assert sum(p["pressure"] == "nan" for p in last) == 1


@pytest.mark.parametrize("args,message", [
    (("--probe", "0.5"), "expected x, y or x, y, z"),
    (("--probe", "0.5,abc"), "'abc' is not a number"),
    (("--probe", "0.5,0.2,0.1"), "a 2D deck (IDIM 2) lies in the x-y plane, so z must be 0"),
])
def test_bad_probes_are_refused(tmp_path, args, message):
    from sphdyna.validation.decks import tank_deck
    deck = tmp_path / "tank.k"
    deck.write_text(tank_deck(dim=2, endtim=0.01)[0])
    r = sphdyna("run", deck, "--out", tmp_path / "o", *args)
    assert r.returncode == 2
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_damping_energy_and_external_work_of_a_falling_block(tmp_path):
    """A block falling freely (its particles all move alike, so no pair force acts) under
    gravity g with *DAMPING_GLOBAL D: v = (g / D)(1 - exp(-D t)); the external work is M g
    times the fall, the damping energy int D M v^2 dt, and the energy ratio 1."""
    g, D, T = 9.81, 2.0, 0.5
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(T), "*DATABASE_BINARY_D3PLOT", f10(T),
             "*DATABASE_GLSTAT", f10(0.05), "*PART", "water", f10(1, 1, 1, 1),
             "*SECTION_SPH", f10(1, 1.2), "*MAT_NULL", f10(1, 1000.0),
             "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 2.2e7),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, 1.0, 1.0, 1.0), f10(1, 4, 4, 4),
             "*LOAD_BODY_Z", f10(1), "*DEFINE_CURVE", f10(1), f"{0.0:>20}{g:>20}",
             f"{10.0:>20}{g:>20}", "*DAMPING_GLOBAL", f10(0, D), "*END"]
    deck = tmp_path / "fall.k"
    deck.write_text("\n".join(lines) + "\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    M = 1000.0
    for row in rows(tmp_path / "o" / "fall_glstat.csv")[1:]:
        t = float(row["time"])
        v = g / D * (1.0 - np.exp(-D * t))
        fall = g / D * (t - (1.0 - np.exp(-D * t)) / D)
        e_d = M * g * g / D * (t - 2.0 * (1.0 - np.exp(-D * t)) / D
                               + (1.0 - np.exp(-2.0 * D * t)) / (2.0 * D))
        assert float(row["kinetic_energy"]) == pytest.approx(0.5 * M * v * v, rel=2e-3)
        assert float(row["external_work"]) == pytest.approx(M * g * fall, rel=2e-3)
        assert float(row["damping_energy"]) == pytest.approx(e_d, rel=2e-3)
        assert float(row["energy_ratio"]) == pytest.approx(1.0, abs=2e-3)


def test_energy_ratio_counts_the_compression_of_a_barotropic_fluid(tmp_path):
    """The still tank settling with damping and without the energy equation (no EOS needs
    e, no *DATABASE_GLSTAT): the work gravity does goes into compression and damping, the
    compression energy the EOS's integral (measured ratio 0.9998 at 0.3 s)."""
    from sphdyna.validation.decks import tank_deck
    deck = tmp_path / "tank.k"
    deck.write_text(tank_deck(dim=2, endtim=0.3, dt_out=0.3)[0])
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    last = rows(tmp_path / "o" / "tank_glstat.csv")[-1]
    assert float(last["internal_energy"]) == 0.0 and float(last["compression_energy"]) > 0.0
    assert float(last["energy_ratio"]) == pytest.approx(1.0, abs=0.005)
    # half the work is stored, half damped out (a spring let go at rest under a weight)
    assert float(last["compression_energy"]) == pytest.approx(
        0.5 * float(last["external_work"]), rel=0.02)


def test_log_names_the_kernel_and_each_parts_pair_distance(falling):
    """The kernel by name, the step with six digits, and with two parts each part's
    minimum pair distance (here the lattice spacing, 0.25, of both blocks)."""
    log = open(falling / "block.log").read()
    assert "kernel 0 (cubic spline)" in log
    line = [ln for ln in log.splitlines() if "state 1:" in ln][0]
    assert "by part 1: 0.25, 2: 0.25" in line
    step = float(line.split(" dt=")[1].split()[0])
    gl = {float(r["time"]): float(r["dt"]) for r in rows(falling / "block_glstat.csv")}
    t = float(line.split(" t=")[1].split()[0])
    assert step == pytest.approx(min(gl.items(), key=lambda kv: abs(kv[0] - t))[1], rel=1e-5)


def test_log_lines_off_a_terminal_carry_the_elapsed_time(tmp_path):
    """stderr to a pipe: every log line starts with the seconds since the run began, in
    order; the error line of a failed run stays as scripts match it."""
    import re
    r = sphdyna("run", _deck(tmp_path / "block.k"), "--out", tmp_path / "o",
                "--end-time", "0.002")
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    stamps = [re.match(r"^\[ *(\d+\.\d\d) s\] \S", ln) for ln in lines]
    assert lines and all(stamps), r.stderr
    times = [float(m.group(1)) for m in stamps]
    assert times == sorted(times) and times[-1] < 600
    assert any(ln.split("] ", 1)[1].startswith("done: t=") for ln in lines)


def test_rwforc_of_a_settled_tank_is_its_weight(tmp_path):
    """*DATABASE_RWFORC on a tank of three *RIGIDWALL_PLANAR walls (2D, per unit thickness),
    LS-DYNA's stonewalls, settled under gravity (*DAMPING_GLOBAL D = 40 by a curve until
    0.6 s, none after 0.65 s), a row every cycle. Over 0.8-1.0 s the floor's impulse is the
    column's momentum balance, W T + delta p_y (W the total mass x g of glstat, p_y
    glstat's momentum): nothing else acts vertically, so the two agree to round-off
    (measured 6e-14 relative). The column is then nearly at rest: the floor carries W to 1 %
    (measured 1.0032; its leftover motion, delta p_y = 3 kg m/s over 0.2 s, is 0.3 % of W).
    Each side wall (1, 2) is pushed out of the tank, the two alike (the tank is symmetric),
    less than the hydrostatic rho g H^2 / 2 (the side particles' kernels are cut by the
    walls)."""
    from sphdyna.validation import decks
    curve = ["*DAMPING_GLOBAL", f10(9, 0.0), "*DEFINE_CURVE", f10(9)] + [
        f"{t:>20.6e}{d:>20.6e}" for t, d in ((0.0, 40.0), (0.6, 40.0), (0.65, 0.0),
                                              (10.0, 0.0))]
    text, info = decks.tank_deck(dim=2, walls="rigid", nz_per_h=20, endtim=1.0, damping=0.0,
                                 extra="\n".join(["*DATABASE_RWFORC", f10(1e-5),
                                                  "*DATABASE_GLSTAT", f10(1e-5)] + curve))
    deck = tmp_path / "tank.k"
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rw = rows(tmp_path / "o" / "tank_rwforc.csv")
    assert list(rw[0]) == ["time", "wall", "id", "normal_force", "fx", "fy", "fz"]
    gl = rows(tmp_path / "o" / "tank_glstat.csv")
    weight = float(gl[-1]["total_mass"]) * info["g"]
    tg = np.array([float(x["time"]) for x in gl])
    py = np.array([float(x["momentum_y"]) for x in gl])
    a, b = int(np.searchsorted(tg, 0.8)), len(tg) - 1
    span = tg[b] - tg[a]
    impulse = {}
    for w in (1, 2, 3):
        got = [x for x in rw if int(x["wall"]) == w]
        t = np.array([float(x["time"]) for x in got])
        assert t[-1] >= 1.0 and np.all(np.diff(t) > 0)      # one row a cycle
        assert np.array_equal(t, tg)                         # the same cycles as glstat
        f = np.array([[float(x[c]) for c in ("normal_force", "fx", "fy")] for x in got])
        # a row's force acted over the step that ended at its time
        impulse[w] = (f[a + 1:b + 1] * np.diff(t)[a:b, None]).sum(axis=0)
    assert impulse[3][0] == pytest.approx(weight * span + py[b] - py[a], rel=1e-9)
    assert impulse[3][2] == pytest.approx(-impulse[3][0], rel=1e-12)   # down onto the floor
    assert impulse[3][0] / span == pytest.approx(weight, rel=0.01)
    assert abs(impulse[3][1]) < 1e-6 * impulse[3][0]
    assert impulse[1][1] < 0 < impulse[2][1]
    assert impulse[1][0] == pytest.approx(impulse[2][0], rel=1e-6)
    assert 0.0 < impulse[1][0] / span < info["rho0"] * info["g"] * info["H"] ** 2 / 2


def test_a_small_scene_runs_on_one_thread(tmp_path):
    """Below runner.SERIAL_BELOW particles a second thread costs more than it saves: the
    run takes one, says so, and the run record has both counts."""
    import json
    import numba
    from sphdyna.runner import SERIAL_BELOW
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one core here")
    r = sphdyna("run", _deck(tmp_path / "block.k"), "--out", tmp_path / "o", "--end-time",
                "0.002", "--ncpu", "2")
    assert r.returncode == 0, r.stderr
    assert 192 < SERIAL_BELOW
    assert f"192 particles: one thread (below {SERIAL_BELOW:,} particles" in r.stderr
    rec = json.load(open(tmp_path / "o" / "block_run.json"))
    assert rec["threads"] == 2 and rec["threads_used"] == 1
