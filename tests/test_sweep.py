"""Batch runs: `sphdyna sweep` on a Dask LocalCluster (four runs on two workers, one that
blows up), --resume, --zip, the chart; the make pattern rule with a failing deck and an
include; `sphdyna examples`."""
import csv
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from cli import sphdyna

pytest.importorskip("distributed")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DAM = os.path.join(ROOT, "decks", "dam_break_2d.k")


def _dam(path, tssfac="&TS", nx=10, include=False):
    """decks/dam_break_2d.k at NX, its TSSFAC a *PARAMETER TS (6.0 blows up in ~40
    cycles); ``include``: the size parameters in an *INCLUDE size.k beside it."""
    s = open(DAM).read()
    s = s.replace("I NX              40", f"I NX      {nx:>10d}\nR TS             0.9")
    s = s.replace("$#  dtinit    tssfac\n                 0.9",
                  f"$#  dtinit    tssfac\n{tssfac:>20}")
    if include:
        a, b = s.index("*PARAMETER\n"), s.index("*PARAMETER_EXPRESSION")
        (path.parent / "size.k").write_text("*KEYWORD\n" + s[a:b] + "*END\n")
        s = s[:a] + "*INCLUDE\nsize.k\n" + s[b:]
    path.write_text(s)
    return path


def rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _glstat_last(folder, stem):
    return rows(os.path.join(folder, f"{stem}_glstat.csv"))[-1]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    deck = _dam(d / "dam.k")
    r = sphdyna("sweep", deck, "-p", "TS=0.5,0.7,0.9,6.0", "--out", d / "s", "--workers",
                "2", "--end-time", "0.05", "--measure", "dam_front", "--plot",
                "TS,front_error_ko")
    return d, deck, r


@pytest.mark.slow
def test_a_sweep_of_four_runs_one_failing(swept):
    d, deck, r = swept
    # the failed run is reported and is the sweep's exit status; the others ran
    assert r.returncode == 3, r.stderr
    assert "1 of 4 runs failed: TS=6.0 (exit 3)" in r.stderr
    assert "local cluster of 2 worker(s)" in r.stderr
    assert sum(f"[{k}/4]" in r.stderr for k in range(1, 5)) == 4
    table = rows(d / "s" / "sweep.csv")
    assert [t["run"] for t in table] == ["TS=0.5", "TS=0.7", "TS=0.9", "TS=6.0"]
    bad = table[3]
    # the blow-up is caught by the health check or, first, by the energy watch
    assert bad["exit_status"] == "3" and ("unstable" in bad["message"]
                                          or "energy ratio reached" in bad["message"])
    assert bad["front_error_ko"] == ""
    for t, ts in zip(table[:3], ("0.5", "0.7", "0.9")):
        folder = d / "s" / t["run"]
        assert t["TS"] == ts and t["exit_status"] == "0"
        rec = json.load(open(folder / "dam_run.json"))
        assert rec["overrides"] == {"TS": ts} and rec["exit_status"] == 0
        assert rec["threads"] == 1
        # the row is the run's own record and its last glstat row
        last = _glstat_last(folder, "dam")
        assert int(t["cycles"]) == int(last["cycle"]) == rec["cycles"]
        assert float(t["glstat_time"]) == float(last["time"]) >= 0.05
        assert int(t["particles"]) == 200
        assert float(t["particle_cycles_per_s"]) > 0
        # the measure is the validation case's own (errors.dam_errors) of the same states
        from sphdyna.measure import errors, read
        res = errors.dam_errors(type("R", (), {})(), read.read_pvd(folder / "dam.pvd"), 10)
        assert float(t["front_error_ko"]) == pytest.approx(res.err_ko, rel=1e-12)
    # a smaller step takes more cycles
    c = [int(t["cycles"]) for t in table[:3]]
    assert c[0] > c[1] > c[2]


def test_the_sweep_chart(swept):
    d, _, r = swept
    png = d / "s" / "sweep_TS_front_error_ko.png"
    assert f"wrote {png}" in r.stderr
    import imageio.v2 as imageio
    img = imageio.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 400
    assert np.unique(img.reshape(-1, img.shape[-1]), axis=0).shape[0] > 10   # not blank


@pytest.mark.slow
def test_resume_keeps_finished_runs(swept, tmp_path):
    d, deck, _ = swept
    out = tmp_path / "s"
    shutil.copytree(d / "s", out)
    before = {n: os.path.getmtime(out / n / "dam_run.json") for n in ("TS=0.5", "TS=6.0")}
    r = sphdyna("sweep", deck, "-p", "TS=0.5,0.7,0.9,6.0", "--out", out, "--workers", "2",
                "--end-time", "0.05", "--resume")
    assert r.returncode == 3, r.stderr
    assert r.stderr.count("finished before, kept") == 3
    assert "3 of" not in r.stderr and "1 to run" in r.stderr
    assert os.path.getmtime(out / "TS=0.5" / "dam_run.json") == before["TS=0.5"]
    assert os.path.getmtime(out / "TS=6.0" / "dam_run.json") > before["TS=6.0"]
    assert [t["exit_status"] for t in rows(out / "sweep.csv")] == ["0", "0", "0", "3"]
    # another end time is another run: nothing is kept
    r = sphdyna("sweep", deck, "-p", "TS=0.5", "--out", out, "--end-time", "0.02",
                "--resume")
    assert r.returncode == 0 and "kept" not in r.stderr, r.stderr


def test_zip_and_product(tmp_path):
    deck = _dam(tmp_path / "dam.k")
    r = sphdyna("sweep", deck, "-p", "TS=0.5,0.7", "-p", "NX=8,10", "--zip", "--out",
                tmp_path / "z", "--end-time", "0.01", "--workers", "2")
    assert r.returncode == 0, r.stderr
    table = rows(tmp_path / "z" / "sweep.csv")
    assert [(t["TS"], t["NX"], t["particles"]) for t in table] == [("0.5", "8", "128"),
                                                                  ("0.7", "10", "200")]


@pytest.mark.parametrize("args, message", [
    (["-p", "TS=0.5,0.7", "-p", "NX=8", "--zip"],
     "--zip needs the same number of values for every -p, not TS: 2, NX: 1"),
    (["-p", "TS"], "-p 'TS': give NAME=V1,V2,... (a *PARAMETER name)"),
    (["-p", "TS=0.5,,0.7"], "-p 'TS=0.5,,0.7': an empty value"),
    (["-p", "XX=1"], "parameter override 'XX' is not defined by any *PARAMETER"),
    (["-p", "TS=0.5", "--measure", "nope"], "--measure nope: not a measure"),
    (["-p", "TS=0.5", "--plot", "TS"], "--plot expects X,Y"),
    (["-p", "TS=0.5", "--threads", "0"], "--threads 0: give 1 or more"),
])
def test_bad_sweeps_are_refused(tmp_path, args, message):
    r = sphdyna("sweep", _dam(tmp_path / "dam.k"), "--out", tmp_path / "s", *args)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_plot_a_missing_column(swept):
    d, _, _ = swept
    r = sphdyna("plot", d / "s" / "sweep.csv", "TS,nope")
    assert r.returncode == 2 and "has no column 'nope'" in r.stderr, r.stderr


@pytest.mark.slow
def test_make_pattern_rule(tmp_path):
    """`make -f Makefile -j2 batch RUNS="good bad"` from the decks' own folder: the good run
    gets its marker, the failed one none (and make fails); touching the include makes the
    good run again, and an up-to-date marker runs nothing."""
    _dam(tmp_path / "good.k", include=True)
    _dam(tmp_path / "bad.k", tssfac="6.0")

    def make(*args):
        return subprocess.run(["make", "-f", os.path.join(ROOT, "Makefile"), *args,
                               "RUN_FLAGS=--end-time 0.05"], cwd=tmp_path,
                              capture_output=True, text=True, timeout=600)
    r = make("-j2", "-k", "batch", "RUNS=good bad")
    assert r.returncode != 0, r.stdout + r.stderr
    assert (tmp_path / "runs" / "good.done").exists()
    assert not (tmp_path / "runs" / "bad.done").exists()
    assert (tmp_path / "runs" / "good" / "good.pvd").exists()
    assert "unstable" in r.stderr or "energy ratio reached" in r.stderr
    assert (tmp_path / "runs" / "good.d").read_text().splitlines()[0] == \
        "runs/good.done: good.k size.k"
    r = make("runs/good.done")
    assert r.returncode == 0 and "up to date" in r.stdout, r.stdout + r.stderr
    os.utime(tmp_path / "size.k", None)
    r = make("runs/good.done")
    assert r.returncode == 0 and "sphdyna run good.k" in r.stdout, r.stdout + r.stderr


def test_examples_copies_the_shipped_decks(tmp_path):
    r = sphdyna("examples", tmp_path / "ex")
    assert r.returncode == 0, r.stderr
    shipped = sorted(n for n in os.listdir(os.path.join(ROOT, "decks"))
                     if n.endswith((".k", ".py")))
    assert sorted(os.listdir(tmp_path / "ex")) == shipped
    assert "dam_break_2d.k" in shipped
    r = sphdyna("examples", tmp_path / "ex")
    assert r.returncode == 2 and "exists: give an empty folder" in r.stderr
