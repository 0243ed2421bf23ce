"""Restart: a run stopped (at its end time, by SIGTERM, or killed after a dump) and
continued with --restart gives states bit-identical to the uninterrupted run on the same
threads, and keeps its series, statistics and histories as they were."""
import os
import signal
import subprocess
import sys
import time

import meshio
import numpy as np
import pytest

from cli import read_pvd, sphdyna
from sphdyna.validation.cases import DECKS

DECK = os.path.join(DECKS, "dam_break_2d.k")
END = "0.1"


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    out = tmp_path_factory.mktemp("straight")
    r = sphdyna("run", DECK, "--out", out, "--end-time", END, "--ncpu", "1", "-q")
    assert r.returncode == 0, r.stderr
    return out


def _same_states(a, b):
    """Every state of run a is in run b at the same time, array for array, bit for bit."""
    sa, sb = read_pvd(a / "dam_break_2d.pvd"), read_pvd(b / "dam_break_2d.pvd")
    tb = {t: f for t, f in sb}
    assert {t for t, _ in sa} <= set(tb)
    for t, f in sa:
        ma, mb = meshio.read(f), meshio.read(tb[t])
        assert np.array_equal(ma.points, mb.points), t
        for k in ma.point_data:
            assert np.array_equal(ma.point_data[k], mb.point_data[k], equal_nan=True), (t, k)
    ga = open(a / "dam_break_2d_glstat.csv").read().splitlines()
    gb = open(b / "dam_break_2d_glstat.csv").read().splitlines()
    assert ga[0] == gb[0] and set(ga) <= set(gb)


def _with_dumps(tmp_path, cycl):
    deck = tmp_path / "dam_break_2d.k"
    deck.write_text(open(DECK).read().replace(
        "*END", f"*DATABASE_BINARY_D3DUMP\n{cycl:>10}\n*END"))
    return deck


@pytest.mark.slow
@pytest.mark.parametrize("cycl", [None, 0])
def test_finished_run_goes_on_to_a_later_end_time(straight, tmp_path, cycl):
    """As LS-DYNA's dump at normal termination: a finished run writes its checkpoint with no
    card (None) as with *DATABASE_BINARY_D3DUMP CYCL 0, and `run --restart` takes it to a
    later end time, bit for bit the run that went there at once (every state of that run is
    in the series, with the extra state of the first run's end)."""
    out = tmp_path / "o"
    deck = DECK if cycl is None else _with_dumps(tmp_path, cycl)
    r = sphdyna("run", deck, "--out", out, "--end-time", "0.05", "--ncpu", "1", "-q")
    assert r.returncode == 0, r.stderr
    assert (out / "dam_break_2d.restart").exists()
    before = read_pvd(out / "dam_break_2d.pvd")
    assert max(t for t, _ in before) < 0.06
    r = sphdyna("run", deck, "--restart", out, "--end-time", END, "--ncpu", "1")
    assert r.returncode == 0, r.stderr
    assert "restart from" in r.stderr
    after = read_pvd(out / "dam_break_2d.pvd")
    assert len(after) > len(before) and max(t for t, _ in after) >= float(END) - 0.01
    _same_states(straight, out)
    # the log goes on in the same file
    assert open(out / "dam_break_2d.log").read().count("restart from") == 1


@pytest.mark.slow
def test_sigterm_writes_a_checkpoint_to_go_on_from(straight, tmp_path):
    out = tmp_path / "o"
    env = dict(os.environ)
    proc = subprocess.Popen([sys.executable, "-m", "sphdyna", "run", DECK, "--out", str(out),
                             "--end-time", END, "--ncpu", "1"], stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, env=env)
    log = out / "dam_break_2d.log"
    deadline = time.time() + 300
    while time.time() < deadline and not (log.exists() and "state 2:" in log.read_text()):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 143, err
    assert not (out / "dam_break_2d.pvd").exists()
    assert (out / "dam_break_2d.restart").exists()
    r = sphdyna("run", DECK, "--restart", out, "--end-time", END, "--ncpu", "1")
    assert r.returncode == 0, r.stderr
    _same_states(straight, out)


@pytest.mark.slow
def test_killed_run_goes_on_from_its_last_dump(straight, tmp_path):
    """*DATABASE_BINARY_D3DUMP every 50 cycles; the run is killed (no chance to write a
    checkpoint then): the restart goes on from the last dump, and the states and rows
    written after it are replaced."""
    deck = _with_dumps(tmp_path, 50)
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "sphdyna", "run", str(deck), "--out",
                             str(out), "--end-time", END, "--ncpu", "1"],
                            stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    log = out / "dam_break_2d.log"
    deadline = time.time() + 300
    while time.time() < deadline and not (log.exists() and "state 3:" in log.read_text()):
        time.sleep(0.05)
    proc.kill()
    proc.wait(timeout=60)
    from sphdyna.runner import load_restart
    ckpt = load_restart(str(out), "dam_break_2d")
    assert ckpt["sim"].cycle % 50 == 0 and ckpt["sim"].cycle >= 50
    r = sphdyna("run", deck, "--restart", out, "--end-time", END, "--ncpu", "1")
    assert r.returncode == 0, r.stderr
    _same_states(straight, out)
    assert len(read_pvd(out / "dam_break_2d.pvd")) == len(read_pvd(straight /
                                                                  "dam_break_2d.pvd"))


def test_restart_without_a_checkpoint_is_refused(tmp_path):
    r = sphdyna("run", DECK, "--restart", tmp_path)
    assert r.returncode == 2
    assert "no checkpoint to restart from" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_scene_that_cannot_be_pickled_still_ends_normally():
    """The end checkpoint of a scene holding something pickle cannot write: a warning, the
    run complete; a stopped run's checkpoint is not guarded so (it is all such a run has)."""
    import importlib
    import pickle
    run_module = importlib.import_module("sphdyna.runner.run")

    class Out:
        def checkpoint(self):
            raise pickle.PicklingError("Can't pickle <function <lambda>>")

    class Log:
        warned = []

        def warn(self, message):
            self.warned.append(message)

    run_module._end_checkpoint(Out(), Log())
    (w,) = Log.warned
    assert "PicklingError" in w and "--restart cannot extend it" in w
