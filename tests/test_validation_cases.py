"""Validation against independent references (docs/validation.md, sphdyna.validation).

The slow tests run the cases at the small resolutions of the h-option tables of
docs/validation.md, single-threaded (each well under a minute here). Their thresholds are the
measured figures with a margin; the margins cover round-off and platform differences only
(a run is deterministic on one thread), not a change of the physics.
"""
import os

import numpy as np
import pytest

from sphdyna.measure import errors
from sphdyna.measure.read import DATA_DIR, load_csv, read_state
from sphdyna.validation import cases, gate

GATE_DATA = os.path.join(os.path.dirname(__file__), "data", "antoci_gate")


# ------------------------------------------------------------------ fast checks of the tools


def test_reference_data_ship_with_their_sources():
    for name, first in [("dambreak_koshizuka_oka_1996.csv", "Koshizuka & Oka (1996)"),
                        ("dambreak_martin_moyce_1952.csv", "Martin & Moyce (1952)")]:
        T, Z, src = load_csv(name)
        assert src and src[0].startswith(first)
        assert T.size > 5 and np.all(np.diff(T) > 0) and np.all(np.diff(Z) > 0)
    assert os.path.exists(os.path.join(DATA_DIR, "dambreak_martin_moyce_1952_height.csv"))


def test_the_gate_measurements_ship_with_their_source():
    ref = gate.measured(GATE_DATA)
    for comp, peak in (("dx", 0.046), ("dy", 0.017)):
        t, d = ref[comp]
        assert t.size == 10 and np.all(np.diff(t) > 0) and 0 < t[0] and t[-1] < 0.4
        assert d.max() == pytest.approx(peak, abs=1e-3)
    src = open(os.path.join(GATE_DATA, "SOURCE.md")).read()
    assert "4385dc51de9a34eaf156faa8f75515133dbf8cb0" in src and "BSD" in src


def test_the_elastic_gate_alone_bends_as_a_plane_strain_cantilever(tmp_path):
    """The gate of decks/elastic_gate_3d.k (16 Belytschko-Tsay shells, held in z and in its
    rotations about x and y, clamped from y = L up) alone under a sudden sideways body load
    of 20 m/s^2: measured static tip deflection (half the first peak) 3.66 mm, +1.6 % off
    the plane-strain Euler-Bernoulli cantilever's, first period 68.27 ms, +0.7 %; bands
    +-0.5 % around them, what a platform's other rounding moves a deterministic run by
    (plane stress would put the deflection 19 % higher)."""
    from cli import sphdyna
    deck = gate.dry_gate_deck(str(tmp_path / "dry.k"))
    r = sphdyna("run", deck, "--out", tmp_path / "o", "-q")
    assert r.returncode == 0, r.stderr
    t, dx, dy = gate.tip_history(str(tmp_path / "o"), "dry")
    static, period = gate.dry_gate_response(t, dx)
    ref_static, ref_period = gate.dry_gate_theory()
    assert static / ref_static == pytest.approx(1.016, abs=0.005)
    assert period / ref_period == pytest.approx(1.007, abs=0.005)


def test_surge_front_ignores_a_lone_droplet():
    nx, L = 20, errors.DAM_L
    dx = L / nx
    xs = (np.arange(30) + 0.5) * dx
    pts = np.column_stack([xs, np.full(30, 0.5 * dx), np.zeros(30)])
    assert errors.surge_front(pts, nx) == pytest.approx(xs[-1] + 0.5 * dx)
    drop = np.array([[xs[-1] + 5 * dx, 0.5 * dx, 0.0]])
    assert errors.surge_front(np.vstack([pts, drop]), nx) == pytest.approx(xs[-1] + 0.5 * dx)


def test_front_error_interpolates_and_limits_T():
    T = np.array([0.0, 1.0, 2.0, 4.0])
    Z = np.array([1.0, 2.0, 3.0, 5.0])
    err = errors.front_error(T, Z, np.array([0.0, 0.5, 2.0, 3.5]), np.array([1.0, 1.5, 2.4, 9.0]))
    assert err == pytest.approx(np.mean([0.0, 0.6 / 2.4]))


def test_a_run_is_read_from_its_run_record(tmp_path):
    """run_deck takes a run's figures from its record, DIR/<stem>_run.json (as the sweep's
    rows do), not from its log: a scene of two parts here, whose state lines name each
    part. A run that stops before it writes a record is its exit status and last line, and
    the record an earlier run left in the folder does not pass for it."""
    import json
    out = tmp_path / "wall"
    r = cases.run_deck(cases.DAM_WALL_DECK, str(out), {"NX": 10}, end_time=0.01)
    record = out / "dam_break_2d_wall_particles_run.json"
    rec = json.loads(record.read_text())
    assert r.ok and r.cycles == rec["cycles"] > 0 and r.engine_wall == rec["engine_s"]
    assert r.paired == rec["paired_percent"] and len(r.states) == rec["states"]
    assert r.min_pair == pytest.approx(rec["min_pair_distance"] / rec["initial_pair_distance"])
    assert 0 < r.min_pair < 2
    assert r.warnings == [f"warning: {w}" for w in rec["warnings"]]
    assert r.message == "; ".join(r.warnings)
    bad = cases.run_deck(cases.DAM_WALL_DECK, str(out), {"NOPE": 1})
    assert not bad.ok and bad.message.startswith("sphdyna: error: ") and "NOPE" in bad.message
    assert not record.exists() and bad.cycles == 0 and bad.paired != bad.paired


def test_variant_decks_read(tmp_path):
    from sphdyna.deck import read_deck
    for hopt in (None, "const h", "DERIV=1", "CSLH=1.5", "quintic CSLH=1.0"):
        path = cases.dam_deck_variant(str(tmp_path / f"d{hopt}".replace(" ", "")), hopt, 0.005)
        scene = read_deck(path, overrides={"NX": "10"}, for_run=True)
        assert scene.d3plot.dt == pytest.approx(0.005)
        cslh, hmin, hmax, deriv, kern = cases.h_option(hopt, "dam")
        sec = next(iter(scene.sections.values()))
        assert (sec.cslh, sec.hmin, sec.hmax, scene.sph.deriv, sec.sphkern) == \
            (cslh, hmin, hmax, deriv, kern)
    path = cases.sod_smoothed_deck(str(tmp_path / "sod"), nxl=40, hopt="DERIV=1")
    scene = read_deck(path, for_run=True)
    pts = scene.particles()
    assert pts.nid.size == 40 * 8 + 20 * 4 and scene.sph.deriv == 1


# ------------------------------------------------------------------ the cases (slow)


@pytest.mark.slow
def test_sod_l1_density(tmp_path):
    """NXL = 200 (2000 particles), smoothed start, deck defaults (CSLH 1.2, DERIV 0), one
    thread: measured L1 rho 0.01368, u 0.02762, p 0.01569 against the exact solution at the
    first cycle past t = 0.2 (0.0181, 0.030, 0.020 with the predictor-corrector). Bands
    +-0.001, a platform's other rounding on a deterministic run; a real regression costs
    far more (constant h gives 0.047)."""
    r = cases.run_sod(str(tmp_path / "sod"), nxl=200, smoothed=cases.SOD_SMOOTH)
    assert r.run.ok, r.run.message
    assert 0.2 <= r.t < 0.2 * 1.01  # the first cycle at or past ENDTIM
    assert r.l1_rho == pytest.approx(0.01368, abs=0.001)
    assert r.l1_u == pytest.approx(0.02762, abs=0.001)
    assert r.l1_p == pytest.approx(0.01569, abs=0.001)


@pytest.mark.slow
def test_sod_deck_as_written_runs(tmp_path):
    """decks/sod_2d.k with its sharp 8:1 jump, NXL = 200: measured L1 rho 0.01457 (0.0143
    with the predictor-corrector in 2.2 x the cycles); band as above."""
    r = cases.run_sod(str(tmp_path / "sod"), nxl=200)
    assert r.run.ok, r.run.message
    assert r.l1_rho == pytest.approx(0.01457, abs=0.001)


@pytest.mark.slow
def test_dam_break_front_against_koshizuka_oka(tmp_path):
    """NX = 20 (800 particles), one thread: the front runs ahead of both experiments (they
    lose time to the gate, floor friction and the 3D column; the model has none of them).
    Measured 12.22 % mean |Z - Z_ref| / Z_ref off Koshizuka & Oka, 12.62 % off Martin &
    Moyce, signed +11.5 % (ahead), and dZ/dT = 1.334 fitted over 1.4 <= T <= 2.9 (docs:
    1.34; K&O's 0.94, M&M's 1.28). Peer: PySPH is 9.5 % off K&O. The bands are +-0.005
    on each error and +-0.03 on the speed, what a platform's other rounding moves a
    deterministic run by; the signed error bounds the front from below, so a model that
    slows the front (more viscosity, less gravity) fails here instead of scoring better."""
    r = cases.run_dam(str(tmp_path / "dam"), nx=20)
    assert r.run.ok, r.run.message
    assert r.T.max() >= 3.0
    assert r.err_ko == pytest.approx(0.1222, abs=0.005)
    assert r.err_mm == pytest.approx(0.1262, abs=0.005)
    tk, zk, _ = load_csv("dambreak_koshizuka_oka_1996.csv")
    sel = (tk > 0) & (tk <= 3.0)
    signed = np.mean((np.interp(tk[sel], r.T, r.Z) - zk[sel]) / zk[sel])
    assert signed == pytest.approx(0.115, abs=0.005)
    steady = (r.T >= 1.4) & (r.T <= 2.9)
    assert np.polyfit(r.T[steady], r.Z[steady], 1)[0] == pytest.approx(1.334, abs=0.03)
    # before it reaches the far wall (Z = 4) the front only moves forward
    sel = r.Z < 3.9
    assert np.all(np.diff(r.Z[sel]) >= -1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("hopt,dim,nz,measured", [
    (None, 2, 20, 0.003777),                # cubic spline, CSLH 1.3
    ("quintic CSLH=1.0", 2, 20, 0.002190),  # PySPH's tank: 0.34 %
    (None, 3, 8, 0.007144),                 # 512 particles
])
def test_still_water_tank_hydrostatic_pressure(tmp_path, hopt, dim, nz, measured):
    """The settled tank's pressure RMS against rho0 g (H_s - y) over rho0 g H, measured as
    given, within 3 % of itself (a platform's other rounding on a deterministic run; the
    predictor-corrector's figures were 0.38 %, 0.22 % and 0.72 %); the settled height
    H_s = 0.4976 H-units, the weakly compressible column's 0.995 H, to 1e-3."""
    r = cases.run_tank(str(tmp_path / "tank"), nz=nz, hopt=hopt, dim=dim)
    assert r.run.ok, r.run.message
    assert r.rms == pytest.approx(measured, rel=0.03)
    assert r.Hs == pytest.approx(0.995 * cases.TANK_H, rel=1e-3)


@pytest.mark.slow
def test_dam_break_with_wall_particles(tmp_path):
    """decks/dam_break_2d_wall_particles.k: measured 4.2 % off K&O at NX = 10 (10.6 % with
    the symmetry planes of dam_break_2d.k: the fixed particles' artificial viscosity acts as
    a floor friction); the walls hold the water and stay where they are."""
    r = cases.run_dam(str(tmp_path / "dam"), nx=10, deck=cases.DAM_WALL_DECK)
    assert r.run.ok, r.run.message
    assert r.n == 200
    assert r.err_ko < 0.055, r.err_ko
    first, last = read_state(r.run.states[0][1]), read_state(r.run.states[-1][1])
    wall0 = first[1]["part_id"] == 2
    wall1 = last[1]["part_id"] == 2
    order0 = np.argsort(first[1]["node_id"][wall0])
    order1 = np.argsort(last[1]["node_id"][wall1])
    assert np.array_equal(first[0][wall0][order0], last[0][wall1][order1])
    # a dynamic boundary holds the water but lets a few particles sink into its first
    # layer (measured: 0.44 dx at NX = 10, 0.45 dx at NX = 20, at the left wall)
    water = last[0][last[1]["part_id"] == 1]
    dx = errors.DAM_L / 10
    assert water[:, 0].min() > -0.5 * dx and water[:, 0].max() < 4 * errors.DAM_L + 0.5 * dx
    assert water[:, 1].min() > 0.0


@pytest.mark.slow
def test_elastic_gate_tip_against_antoci(tmp_path):
    """decks/elastic_gate_3d.k as gate.gate_deck writes it (DX 5 mm, 20 x 28 x 3 particles,
    16 shells along the gate), one thread, to 0.3 s (about 7,700 cycles, the shells' step):
    the free end against the measurement of Antoci et al. (2007) at its 8 points up to
    0.3 s. Measured: dx RMS 8.31 mm, largest miss 12.74 mm; dy RMS 5.04 mm, 8.24 mm;
    the model's largest dx 41.24 mm at 0.112 s against the measured 46.0 mm at 0.16 s
    (docs/validation.md, *Elastic gate*: the same at DX 2.5 mm and with the other codes'
    rubber). Bands +-0.3 mm on each error and on the peak, +-4 ms on its time, what a
    platform's other rounding moves a deterministic run by (two against three particle
    layers moved them 0.1 mm); no particle gets through the gate."""
    r = gate.run_gate(str(tmp_path / "gate"), GATE_DATA, dx=0.005, end=0.3)
    assert r["run"].ok, r["run"].message
    e = r["errors"]
    assert e["dx"]["n"] == e["dy"]["n"] == 8
    mm = 1e-3
    assert e["dx"]["rms"] == pytest.approx(8.31 * mm, abs=0.3 * mm)
    assert e["dx"]["peak_err"] == pytest.approx(12.74 * mm, abs=0.3 * mm)
    assert e["dy"]["rms"] == pytest.approx(5.04 * mm, abs=0.3 * mm)
    assert e["dy"]["peak_err"] == pytest.approx(8.24 * mm, abs=0.3 * mm)
    assert e["dx"]["peak"] == pytest.approx(41.24 * mm, abs=0.3 * mm)
    assert e["dx"]["t_peak"] == pytest.approx(0.112, abs=0.004)
    # the gate opens and the free end rises on the arc of a bending cantilever
    assert e["dy"]["peak"] == pytest.approx(13.79 * mm, abs=0.3 * mm)
    assert r["leaked"] == 0


@pytest.mark.slow
def test_the_chart_is_a_sweep_with_the_cases_own_measures(tmp_path):
    """make chart's runs are sweep jobs (sphdyna.sweep.run_jobs, as `sphdyna sweep`): every
    case x resolution x h option, and a job's measure equals the case's own function on
    the same run (the 2D tank at NZ 10 and the Sod tube at NXL 100, run once each way)."""
    pytest.importorskip("distributed")
    from sphdyna import sweep
    from sphdyna.validation import run as V
    jobs = V.chart_jobs(str(tmp_path / "all"))
    for case, res in (("sod", V.SOD_NX_CHART), ("dam", V.DAM_NX_CHART),
                      ("damwall", V.DAM_NX_CHART), ("tank", V.TANK_NZ_CHART),
                      ("tank3d", V.TANK3_NZ_CHART), ("taylor", V.TAYLOR_NR_CHART)):
        mine = [j for j in jobs if j.tag["case"] == case]
        assert len(mine) == len(res) * len(cases.distinct_options(case))
        assert {j.tag["resolution"] for j in mine} == set(res)
        assert all(j.measure for j in mine)
    pick = [j for j in V.chart_jobs(str(tmp_path / "sw"), only=("tank", "sod"))
            if j.tag["resolution"] in (10, 100) and j.tag["option"] == "DERIV=0"]
    assert [j.tag["case"] for j in pick] == ["sod", "tank"]
    rows = sweep.run_jobs(pick, workers=2, echo=lambda m: None)
    assert all(r["exit_status"] == 0 for r in rows), rows
    tank = cases.run_tank(str(tmp_path / "tank"), nz=10, hopt="DERIV=0")
    sod = cases.run_sod(str(tmp_path / "sod"), nxl=100, hopt="DERIV=0")
    assert rows[0]["l1_density"] == pytest.approx(sod.l1_rho, rel=1e-12)
    assert rows[1]["rms_pressure"] == pytest.approx(tank.rms, rel=1e-12)
    assert rows[1]["particles"] == tank.n
