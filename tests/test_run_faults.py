"""Faults a careful user provokes: runaway particles, stray nodes, signals, pipes, limits,
stale output. Each must end in one clear line and the documented exit code, never a
traceback, and leave readable output."""
import hashlib
import json
import os
import re
import resource
import signal
import subprocess
import sys
import time

import meshio
import numpy as np
import pytest
from cli import log_lines, read_pvd, sphdyna

HERE = os.path.dirname(__file__)
DECKS = os.path.join(HERE, "decks")
ROOT = os.path.dirname(HERE)


def errors(r):
    lines = r.stderr.splitlines()
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    return [ln for ln in lines if ln.startswith("sphdyna: error:")]


def workbench(tmp_path, extra="", name="w.k"):
    """tests/decks/workbench_zeros.k (64 water particles, 1 ms), with ``extra`` cards."""
    text = open(os.path.join(DECKS, "workbench_zeros.k")).read()
    text = text.replace("*END", extra + "*END")
    p = tmp_path / name
    p.write_text(text)
    return p


FAST = "*INITIAL_VELOCITY_NODE\n       7  1.0E+06\n"


# ------------------------------------------------------------------ a runaway particle

def test_runaway_initial_velocity_is_not_blamed_on_tssfac(tmp_path):
    r = sphdyna("run", workbench(tmp_path, FAST), "--out", tmp_path / "o")
    assert r.returncode == 3
    (err,) = errors(r)
    # node 7 at 1e6 strikes its neighbour in the first step (either may be the fastest then)
    assert re.search(r"node [78] moves at", err) and "initial velocities already reach 1e+06" in err
    assert "MAXV" in err and "TSSFAC" not in err
    # the run record says how it ended
    rec = json.load(open(tmp_path / "o" / "w_run.json"))
    assert rec["exit_status"] == 3 and re.search(r"node [78] moves at", rec["message"])
    assert rec["states"] == 1 and rec["cycles"] == 0


def test_run_record_and_log(tmp_path):
    """DIR/<stem>_run.json and DIR/<stem>.log: how a results folder was made."""
    deck = workbench(tmp_path)
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--ncpu", "1", "-q")
    assert r.returncode == 0, r.stderr
    rec = json.load(open(tmp_path / "o" / "w_run.json"))
    assert rec["exit_status"] == 0 and rec["message"] == "normal termination"
    assert rec["threads"] == 1 and rec["particles"] == 64 and rec["dimension"] == 3
    assert rec["deck_sha256"] == hashlib.sha256(deck.read_bytes()).hexdigest()
    (part,) = rec["parts"]
    assert part["pid"] == 1 and part["h0"] == pytest.approx(0.012) and not part["solid"]
    assert rec["physics"]["pass"] == "fluid" and rec["physics"]["bulk_viscosity"] == \
        {"Q1": 1.5, "Q2": 0.06}
    assert rec["states"] == 3 and rec["time"] >= 1e-3 and rec["wall_s"] > 0
    log = open(tmp_path / "o" / "w.log").read().splitlines()
    # -q keeps the terminal quiet; the log file has every line, each with its times
    assert r.stderr == "" and any("state 2:" in ln for ln in log)
    assert all(re.match(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d +\d+\.\d\ds  ", ln) for ln in log)
    for bad in ("0", "999"):
        r = sphdyna("run", deck, "--out", tmp_path / "o", "--ncpu", bad)
        assert r.returncode == 2 and "--ncpu" in errors(r)[0]


def test_maxv_deactivates_as_lsdyna_does(tmp_path):
    """*CONTROL_SPH MAXV 1000: the particle thrown at 1e6 is deactivated at the first cycle
    (the log names it), stops where it is, and the rest of the run goes on."""
    deck = workbench(tmp_path, FAST)
    text = deck.read_text().replace(
        "*CONTROL_SPH\n         0         0       0.0         0         0         0       0.0"
        "       0.0", "*CONTROL_SPH\n         0         0       0.0         0         0"
        "         0       0.0    1000.0")
    deck.write_text(text)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    warned = [ln for ln in r.stderr.splitlines() if "deactivated" in ln]
    assert len(warned) == 1 and "node 7 at 1e+06" in warned[0] and "cycle 0" in warned[0]
    assert "1 particle(s) faster than MAXV 1000" in warned[0]
    states = read_pvd(tmp_path / "o" / "w.pvd")
    last = meshio.read(states[-1][1])
    nid = last.point_data["node_id"]
    active = last.point_data["active"]
    assert active[nid == 7].tolist() == [0] and active[nid != 7].all()
    v = last.point_data["velocity"]
    assert np.all(v[nid == 7] == 0)
    # it stopped where the first cycle left it: within one step of its start
    first = meshio.read(states[0][1])
    moved = np.linalg.norm(last.points[nid == 7] - first.points[first.point_data["node_id"] == 7])
    assert moved < 1e6 * 1e-6


def test_sph_box_deactivates_what_leaves_it(tmp_path):
    """*CONTROL_SPH BOXID: a particle outside the box is deactivated (LS-DYNA): here the
    box holds the block's half x < 0.02, so the 32 particles beyond stop at once and the
    others fall under gravity."""
    deck = workbench(tmp_path, "*DEFINE_BOX\n         5      -1.0      0.02      -1.0       1.0"
                               "      -1.0       1.0\n")
    deck.write_text(deck.read_text().replace(
        "*CONTROL_SPH\n         0         0", "*CONTROL_SPH\n         0         5"))
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    warned = [ln for ln in r.stderr.splitlines() if "left the SPH box" in ln]
    assert len(warned) == 1 and "32 particle(s)" in warned[0] and "cycle 0" in warned[0]
    states = read_pvd(tmp_path / "o" / "w.pvd")
    first, last = meshio.read(states[0][1]), meshio.read(states[-1][1])
    out = first.points[:, 0] > 0.02
    assert np.array_equal(last.point_data["active"] == 0, out)
    assert np.allclose(last.points[out], first.points[out])            # stopped
    assert np.all(last.point_data["velocity"][~out, 2] < -5e-3)        # falling


# ------------------------------------------------------------------ one stray node

def test_stray_node_warns_and_names_it(tmp_path):
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", "   1.0E-04", "*CONTROL_SPH",
             "         1                             2", "*PART", "p", "         1         1"
             "         1         1", "*SECTION_SPH", "         1", "*MAT_NULL",
             "         1    1000.0", "*EOS_MURNAGHAN", "         1       7.0    2.0E+6", "*NODE"]
    nid = 0
    for j in range(20):
        for i in range(20):
            nid += 1
            lines.append(f"{nid:>8d}{0.01 * i:>16.4f}{0.01 * j:>16.4f}")
    lines.append(f"{401:>8d}{1.1:>16.4f}{0.1:>16.4f}")
    lines += ["*ELEMENT_SPH"] + [f"{k:>8d}{1:>8d}{0.1:>16.4f}" for k in range(1, 402)]
    p = tmp_path / "stray.k"
    p.write_text("\n".join(lines + ["*END"]) + "\n")
    r = sphdyna("check", p)
    assert r.returncode == 0, r.stderr
    (w,) = [ln for ln in r.stderr.splitlines() if ln.startswith("warning:")]
    # h0 = 1.2 x 0.91 (node 401 is 0.91 from the lattice's corner at (0.19, 0.1))
    assert "set by node 401, 0.91 from its nearest neighbour, 91 x" in w
    assert "h0=1.092" in r.stdout


def test_neighbour_list_too_large_for_memory_is_refused(tmp_path):
    """216,000 particles on a 1 mm lattice plus one node 1 m away: h0 = 1.2 m puts the whole
    part in every particle's support, 4.7e10 list entries (370 GB): refused at set-up by
    check and run alike, before any list is built."""
    p = tmp_path / "big.k"
    p.write_text("*KEYWORD\n*CONTROL_TERMINATION\n   1.0E-04\n*PART\np\n         1         1"
                 "         1         1\n*SECTION_SPH\n         1\n*MAT_NULL\n         1    1000.0"
                 "\n*EOS_MURNAGHAN\n         1       7.0    2.0E+6\n*DEFINE_SPH_MESH_BOX\n"
                 "       0.0       0.0       0.0      0.06      0.06      0.06\n"
                 "         1        60        60        60\n*NODE\n       1             1.0\n"
                 "*ELEMENT_SPH\n       1       1    1.0E-6\n*END\n")
    for cmd in ("check", "run"):
        r = sphdyna(cmd, p, *(["--out", tmp_path / "o"] if cmd == "run" else []))
        assert r.returncode == 2, (cmd, r.stderr)
        (err,) = errors(r)
        assert "first neighbour list would need about" in err and "GiB" in err
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ options and folders

@pytest.mark.parametrize("args, what", [
    (["--end-time", "inf"], "--end-time"), (["--end-time", "nan"], "--end-time"),
    (["--end-time", "-1"], "--end-time"), (["--end-time", "abc"], "--end-time"),
    (["-p", "NOPE"], "NAME=VALUE"), (["--frobnicate"], "--frobnicate"),
])
def test_bad_options_are_bad_input(tmp_path, args, what):
    r = sphdyna("run", os.path.join(ROOT, "decks", "dam_break_2d.k"), "--out", tmp_path, *args)
    assert r.returncode == 2
    (err,) = errors(r)
    assert what in err and len(r.stderr.strip().splitlines()) == 1


def test_output_folder_problems(tmp_path):
    deck = os.path.join(ROOT, "decks", "dam_break_2d.k")
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out, what in ((afile, "is a file"), (afile / "sub", "cannot create the output")):
        r = sphdyna("run", deck, "--out", out)
        assert r.returncode == 2, r.stderr
        (err,) = errors(r)
        assert what in err
    r = sphdyna("run", tmp_path, "--out", tmp_path / "o")
    assert r.returncode == 2 and "is a directory" in errors(r)[0]
    r = sphdyna("check", tmp_path / "missing.k")
    assert r.returncode == 2 and "does not exist" in errors(r)[0]


def test_view_bad_input(tmp_path):
    bad = tmp_path / "bad.pvd"
    bad.write_text("<not a pvd")
    for args, what in (([tmp_path / "none.pvd", tmp_path / "o.gif"], "no run series"),
                       ([bad, tmp_path / "o.gif"], "not a readable PVD"),
                       ([bad], "view: the following arguments are required"),
                       ([bad, tmp_path / "o.gif", "--every", "x"], "view: argument --every")):
        r = sphdyna("view", *args)
        assert r.returncode == 2, (r.returncode, r.stderr)
        (err,) = errors(r)
        assert what in err, err


# ------------------------------------------------------------------ stale and partial output

def test_rerun_clears_its_own_old_files_only(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    for name in ("w_0007.vtu", "w_0123.vtu", "w.pvd", "w.partial.pvd", "w_glstat.csv"):
        (out / name).write_text("stale")
    (out / "notes.txt").write_text("mine")
    (out / "other_0001.vtu").write_text("another run's")
    r = sphdyna("run", workbench(tmp_path), "--out", out)
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(out))
    assert names == ["notes.txt", "other_0001.vtu", "w.log", "w.pvd", "w.restart",
                     "w_0000.vtu", "w_0001.vtu", "w_0002.vtu", "w_glstat.csv", "w_run.json"]
    assert [os.path.basename(f) for _, f in read_pvd(out / "w.pvd")] == \
        ["w_0000.vtu", "w_0001.vtu", "w_0002.vtu"]


@pytest.mark.slow
def test_output_interval_never_sets_the_step(tmp_path):
    """D3PLOT DT 1e-12 and GLSTAT DT 1e-9 on a deck whose step is ~1e-6: one state and one
    row per cycle at most, and the same cycles as with no output request at all."""
    base = sphdyna("run", workbench(tmp_path, name="a.k"), "--out", tmp_path / "a")
    deck = workbench(tmp_path, name="b.k")
    deck.write_text(deck.read_text().replace("   5.0E-04         0", "   1.0E-12         0")
                    .replace("*DATABASE_GLSTAT\n       0.0", "*DATABASE_GLSTAT\n   1.0E-09"))
    r = sphdyna("run", deck, "--out", tmp_path / "b")
    assert base.returncode == 0 and r.returncode == 0, r.stderr
    cyc = [ln.split(", ")[1] for ln in log_lines(base.stderr + r.stderr)
           if ln.startswith("done:")]
    assert cyc[0] == cyc[1], cyc
    cycles = int(cyc[0].split()[0])
    states = read_pvd(tmp_path / "b" / "b.pvd")
    assert len(states) == cycles + 1  # t = 0 and one per cycle
    times = [t for t, _ in states]
    assert all(b > a for a, b in zip(times, times[1:]))


# ------------------------------------------------------------------ signals, pipes, limits

@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_signals_leave_a_readable_partial_series(tmp_path, sig, code, word):
    deck = os.path.join(ROOT, "decks", "dam_break_2d.k")
    out = tmp_path / "o"
    env = dict(os.environ)
    env.pop("SPHDYNA_DEBUG", None)
    proc = subprocess.Popen([sys.executable, "-m", "sphdyna", "run", deck, "--out", str(out),
                             "-p", "NX=20"], stderr=subprocess.PIPE, text=True, env=env)
    partial = out / "dam_break_2d.partial.pvd"
    deadline = time.time() + 300
    while time.time() < deadline and not (out / "dam_break_2d_0001.vtu").exists():
        time.sleep(0.2)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == code, err
    lines = [ln for ln in err.splitlines() if ln.startswith("sphdyna: error:")]
    assert len(lines) == 1 and word in lines[0] and str(partial) in lines[0]
    assert "Traceback" not in err
    assert not (out / "dam_break_2d.pvd").exists()
    assert json.load(open(out / "dam_break_2d_run.json"))["exit_status"] == code
    states = read_pvd(partial)
    assert len(states) >= 2
    for _, f in states:
        assert np.all(np.isfinite(meshio.read(f).point_data["density"]))


def test_a_closed_pipe_does_not_stop_the_run(tmp_path):
    """`sphdyna run deck 2>&1 | head -1`: the log's reader goes away, the run goes on."""
    env = dict(os.environ)
    env.pop("SPHDYNA_DEBUG", None)
    proc = subprocess.Popen([sys.executable, "-m", "sphdyna", "run", str(workbench(tmp_path)),
                             "--out", str(tmp_path / "o")], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, env=env)
    proc.stdout.readline()
    proc.stdout.close()
    assert proc.wait(timeout=600) == 0
    assert (tmp_path / "o" / "w.pvd").exists()


def test_file_size_limit_is_a_clear_failure(tmp_path):
    """ulimit -f 100 (KiB): a state of 800 particles does not fit."""
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (100 * 1024, 100 * 1024))
    r = sphdyna("run", os.path.join(ROOT, "decks", "dam_break_2d.k"), "-p", "NX=20",
                "--out", tmp_path / "o", preexec_fn=limit)
    assert r.returncode == 3, (r.returncode, r.stderr)
    (err,) = errors(r)
    assert "cannot write the output" in err and "File too large" in err


# ------------------------------------------------------------------ h0 that cannot be had

@pytest.mark.parametrize("nodes, why", [
    ("       1             0.0\n       2             0.0\n", "coincident particles"),
    ("       1             0.0\n", "a single particle"),
])
def test_h0_failures_name_the_part(tmp_path, nodes, why):
    p = tmp_path / "h.k"
    p.write_text("*KEYWORD\n*CONTROL_TERMINATION\n       1.0\n*PART\np\n        42         1"
                 "         1         1\n*SECTION_SPH\n         1\n*MAT_NULL\n         1    1000.0"
                 "\n*EOS_MURNAGHAN\n         1       7.0    2.0E+6\n*NODE\n" + nodes +
                 "*ELEMENT_SPH\n" + "".join(f"{i:>8d}      42       0.1\n"
                                            for i in range(1, nodes.count("\n") + 1)))
    for cmd in ("check", "run"):
        r = sphdyna(cmd, p, *(["--out", tmp_path / "o"] if cmd == "run" else []))
        assert r.returncode == 2, r.stderr
        (err,) = errors(r)
        assert "*SECTION_SPH field SPHINI: part 42: cannot compute h0" in err and why in err


def test_mesh_box_too_large_for_memory(tmp_path):
    r = sphdyna("check", os.path.join(ROOT, "decks", "dam_break_2d.k"), "-p", "NX=3000000000")
    assert r.returncode == 2
    (err,) = errors(r)
    assert "*DEFINE_SPH_MESH_BOX field NX" in err and "more than this machine's" in err


def test_view_unknown_field(tmp_path):
    r = sphdyna("run", workbench(tmp_path), "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    r = sphdyna("view", tmp_path / "o" / "w.pvd", tmp_path / "w.gif", "--scalar", "nope")
    assert r.returncode == 2, r.stderr
    (err,) = errors(r)
    assert "--scalar nope: no such point data" in err and "density" in err
    assert not (tmp_path / "w.gif").exists()


def test_first_run_says_it_compiles(tmp_path, monkeypatch):
    """A cold kernel cache is announced before the compile, not left silent: the check
    looks for the pass's own cache index in NUMBA_CACHE_DIR (the package points it at one
    folder per install, whatever the working folder)."""
    from sphdyna import runner
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    _, st = setup.build(read_deck(workbench(tmp_path), for_run=True))
    r = sphdyna("run", workbench(tmp_path), "--out", tmp_path / "o", cwd=tmp_path)
    assert r.returncode == 0 and "compiling kernels" not in r.stderr   # warm by now
    assert "particle-cycles/s after the first cycle" in r.stderr
    assert runner.kernels_cached(st)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "empty"))
    assert not runner.kernels_cached(st)
