"""The energy watch (runner/watch.py), *CONTROL_TERMINATION ENDENG and *CONTROL_ENERGY: a
run that creates energy ends as an error, never as a normal termination; leaving the sane
band is warned of once per excursion; ENDENG ends a run as LS-DYNA does."""
import csv
import json
import os

import numpy as np
import pytest
from cli import log_lines, read_pvd, sphdyna
from deckgen import f10

from sphdyna.deck import read_deck
from sphdyna.engine.errors import RunError
from sphdyna.model.errors import InputErrors
from sphdyna.runner import watch as w

HERE = os.path.dirname(__file__)
LSDYNA = os.path.join(HERE, "data", "lsdyna_r12_sph_test", "sph_test.k")


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def errors(r):
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    return [ln for ln in r.stderr.splitlines() if ln.startswith("sphdyna: error:")]


def energy_warnings(r):
    return [ln for ln in log_lines(r.stderr) if ln.startswith("warning: energy ratio")]


# ------------------------------------------------------------------ the watch by itself

class _Report:
    """A report whose energy ratio is scripted."""

    def __init__(self, ratios, n=100):
        self.ratios = iter(ratios)
        self.sim = _Sim(n)

    def energy_ratio(self):
        return next(self.ratios)


class _Sim:
    def __init__(self, n):
        from types import SimpleNamespace as NS
        self.st = NS(n=n, structures=None)
        self.t, self.cycle, self.dt = 0.0, 0, 1e-3
        self.cfg = NS(time=NS(endeng=0.0), energy=NS(damping=True),
                      loads=NS(damping=0.0, damping_curve=None))

    def tssfac(self):
        return 0.9


class _Log:
    def __init__(self):
        self.warnings = []

    def warn(self, msg):
        self.warnings.append(msg)


def _watch(ratios, endeng=0.0):
    rep, log = _Report(ratios), _Log()
    rep.sim.cfg.time.endeng = endeng
    return w.EnergyWatch(rep, rep.sim.cfg, log), rep.sim, log


def test_the_band_warns_once_per_excursion():
    ratios = [1.0, 1.05, 1.2, 1.5, 1.08, 1.2, 1.0, 1.3, 0.95, 0.7, 0.75, 1.0]
    watch, sim, log = _watch(ratios)
    for k in range(len(ratios)):
        sim.cycle = k
        assert watch.check(sim) is None
    # out at 1.2 (cycle 2); 1.08 is not back within 1.05, so 1.2 again is the same
    # excursion; back at 1.0, out at 1.3 (cycle 7); back at 0.95, out low at 0.7 (cycle 9)
    assert len(log.warnings) == 3 and watch.warnings == 3
    assert "energy ratio 1.2 at t=0 (cycle 2" in log.warnings[0]
    assert "cycle 7" in log.warnings[1] and "energy is created" in log.warnings[1]
    assert "energy ratio 0.7 " in log.warnings[2] and "energy is lost" in log.warnings[2]
    assert all("reduce TSSFAC in *CONTROL_TIMESTEP (now 0.9)" in m for m in log.warnings)
    assert watch.summary()["min"] == 0.7 and watch.summary()["max"] == 1.5


@pytest.mark.parametrize("ratio", [10.5, np.inf, np.nan])
def test_past_the_hard_bound_is_an_error(ratio):
    watch, sim, log = _watch([1.0, ratio])
    watch.check(sim)
    sim.cycle = 8
    with pytest.raises(RunError) as info:
        watch.check(sim)
    msg = str(info.value)
    assert "the energy ratio reached" in msg and "(cycle 8" in msg and "TSSFAC" in msg
    assert "\n" not in msg


def test_with_rigid_parts_a_large_ratio_is_warned_of_not_an_error():
    """The ratio books neither the rigid parts' work on the particles nor the contact's
    energy: a tank on a prescribed path legitimately drives it past 10."""
    watch, sim, log = _watch([1.0, 19.0, np.inf])
    sim.st.structures = object()
    watch = w.EnergyWatch(watch.report, sim.cfg, log)
    for k in range(3):
        sim.cycle = k
        assert watch.check(sim) is None
    assert len(log.warnings) == 1 and "rigid parts and the contact" in log.warnings[0]
    assert watch.summary()["hard"] is None
    # a non-finite ratio is an error whatever the scene
    watch, sim, log = _watch([np.nan])
    sim.st.structures = object()
    watch = w.EnergyWatch(watch.report, sim.cfg, log)
    with pytest.raises(RunError):
        watch.check(sim)


def test_endeng_is_a_percent_change_from_1():
    watch, sim, _ = _watch([1.0, 0.96, 1.04, 0.949], endeng=5.0)
    assert watch.every == 1      # ENDENG: every cycle, so the run ends at its first cycle
    assert [watch.check(sim) for _ in range(3)] == [None, None, None]
    line = watch.check(sim)
    assert line.startswith("termination by *CONTROL_TERMINATION ENDENG") and \
        "0.949 changed by 5.1 % from 1, more than ENDENG 5 %" in line


def test_the_cadence_keeps_the_watch_cheap():
    assert w.every(25) == 16 and w.every(999) == 16 and w.every(1000) == 4
    watch, _, _ = _watch([])
    assert watch.due(0) and not watch.due(1) and watch.due(watch.every)


# ------------------------------------------------------------------ runs

def _lsdyna_deck(tmp_path, tssfac):
    """LS-DYNA's 2D SPH test with TSSFAC replaced (its card's second field)."""
    lines = open(LSDYNA).read().splitlines()
    k = lines.index("*CONTROL_TIMESTEP") + 1
    while lines[k].startswith("$"):
        k += 1
    lines[k] = lines[k][:10] + f"{tssfac:>10}" + lines[k][20:]
    p = tmp_path / f"sph_{tssfac}.k"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_a_tssfac_far_too_large_is_an_error_not_a_normal_termination(tmp_path):
    deck = _lsdyna_deck(tmp_path, 4.5)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 3, r.stderr
    (err,) = errors(r)
    assert "TSSFAC" in err and "(now 4.5)" in err and "state(s) written before" in err
    assert "normal termination" not in r.stderr + r.stdout
    rec = json.load(open(tmp_path / "o" / "sph_4.5_run.json"))
    assert rec["exit_status"] == 3 and rec["message"] in err
    assert rec["energy_watch"]["band"] == list(w.BAND)
    # the states written before the end are kept and listed
    states = read_pvd(tmp_path / "o" / "sph_4.5.partial.pvd")
    assert len(states) == rec["states"] >= 1 and all(os.path.exists(f) for _, f in states)


def test_lsdyna_deck_as_it_is_gives_no_energy_warning(tmp_path):
    r = sphdyna("run", LSDYNA, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert energy_warnings(r) == []
    rec = json.load(open(tmp_path / "o" / "sph_test_run.json"))
    watch = rec["energy_watch"]
    assert watch["warnings"] == 0 and w.BAND[0] <= watch["min"] <= watch["max"] <= w.BAND[1]


def _falling_block(tmp_path, name="fall.k", T=0.5, endeng=0.0, energy=None):
    """test_run_outputs' block falling under gravity g with *DAMPING_GLOBAL D: no pair force
    acts, so v = (g / D)(1 - exp(-D t)) and, with the damping energy left out of the ratio
    (RYLEN 1), the ratio is KE / W = 1 - E_damping / W, falling from 1 from the start.
    ``energy``: the *CONTROL_ENERGY card line, if any."""
    g, D = 9.81, 2.0
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(T, 0, 0.0, endeng),
             "*DATABASE_BINARY_D3PLOT", f10(T),
             "*DATABASE_GLSTAT", f10(0.01), "*PART", "water", f10(1, 1, 1, 1),
             "*SECTION_SPH", f10(1, 1.2), "*MAT_NULL", f10(1, 1000.0),
             "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 2.2e7),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, 1.0, 1.0, 1.0), f10(1, 4, 4, 4),
             "*LOAD_BODY_Z", f10(1), "*DEFINE_CURVE", f10(1), f"{0.0:>20}{g:>20}",
             f"{10.0:>20}{g:>20}", "*DAMPING_GLOBAL", f10(0, D)]
    if energy is not None:
        lines += ["*CONTROL_ENERGY", energy]
    deck = tmp_path / name
    deck.write_text("\n".join(lines + ["*END"]) + "\n")
    return deck, g, D


def _ratio_without_damping(t, g, D):
    v = g / D * (1.0 - np.exp(-D * t))
    fall = g / D * (t - (1.0 - np.exp(-D * t)) / D)
    return 0.5 * v * v / (g * fall)


@pytest.mark.slow
def test_control_energy_rylen_decides_whether_damping_is_in_the_ratio(tmp_path):
    for rylen, name in ((2, "in.k"), (1, "out.k")):
        deck, g, D = _falling_block(tmp_path, name=name, T=0.2, energy=f10(1, 2, 1, rylen))
        r = sphdyna("run", deck, "--out", tmp_path / name[:-2])
        assert r.returncode == 0, r.stderr
        last = rows(tmp_path / name[:-2] / f"{name[:-2]}_glstat.csv")[-1]
        t = float(last["time"])
        want = 1.0 if rylen == 2 else _ratio_without_damping(t, g, D)
        assert float(last["energy_ratio"]) == pytest.approx(want, abs=3e-3), rylen
        assert float(last["damping_energy"]) > 0.0   # computed either way
    # leaving the damping out, the ratio falls to 0.74 by t = 0.2: warned once, with why
    (msg,) = energy_warnings(r)
    assert "outside 0.8-1.1" in msg and "RYLEN 1" in msg and "RYLEN 2" in msg


def test_a_healthy_run_gives_no_energy_warning(tmp_path):
    deck, _, _ = _falling_block(tmp_path, T=0.2)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert energy_warnings(r) == []
    watch = json.load(open(tmp_path / "o" / "fall_run.json"))["energy_watch"]
    assert watch["warnings"] == 0 and watch["max"] == pytest.approx(1.0, abs=2e-3)


def test_endeng_ends_the_run_normally_at_the_first_cycle_past_it(tmp_path):
    """ENDENG 5: the ratio KE / W (RYLEN 1) passes 0.95 at t* (closed form); the run ends
    at its first cycle past t*, with exit status 0, the last state written there."""
    deck, g, D = _falling_block(tmp_path, endeng=5.0, energy=f10(1, 2, 1, 1))
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    lines = log_lines(r.stderr)
    (line,) = [ln for ln in lines if "termination by *CONTROL_TERMINATION ENDENG" in ln]
    assert "more than ENDENG 5 %" in line
    ts = np.linspace(1e-4, 0.5, 200001)
    t_star = ts[np.argmax(_ratio_without_damping(ts, g, D) < 0.95)]
    gl = rows(tmp_path / "o" / "fall_glstat.csv")
    t_end, dt = float(gl[-1]["time"]), float(gl[-1]["dt"])
    assert t_star <= t_end + 1e-3 * dt and t_end < t_star + dt * 1.001
    assert float(gl[-1]["energy_ratio"]) < 0.95 < float(gl[-2]["energy_ratio"])
    rec = json.load(open(tmp_path / "o" / "fall_run.json"))
    assert rec["exit_status"] == 0 and rec["message"] == "normal termination"
    assert rec["energy_watch"]["termination"] == line.removeprefix("info: ")
    assert read_pvd(tmp_path / "o" / "fall.pvd")[-1][0] == pytest.approx(t_end)


def test_control_energy_is_read_and_checked(tmp_path):
    s = read_deck(os.path.join(HERE, "decks", "unit_test_2d.k"), for_run=True)
    e = s.energy
    assert (e.hgen, e.rwen, e.slnten, e.rylen, e.irgen, e.maten, e.drlen, e.disen) == \
        (2, 2, 2, 1, 2, 1, 1, 1)
    assert not any("CONTROL_ENERGY" in x for x in s.warnings)
    deck, _, _ = _falling_block(tmp_path, energy=f10(0, 3))
    with pytest.raises(InputErrors) as info:
        read_deck(deck, for_run=True)
    (problem,) = info.value.problems
    assert problem.field == "RWEN" and "RWEN 3" in problem.message
    # blank fields are LS-DYNA's defaults: RWEN 2, RYLEN 1
    deck, _, _ = _falling_block(tmp_path, name="d.k", energy="")
    e = read_deck(deck, for_run=True).energy
    assert (e.rwen, e.rylen) == (2, 1)
