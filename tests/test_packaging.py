"""`pip install .` gives a complete tool: the wheel built from this checkout, installed into
a folder of its own and run from outside the project, copies its shipped decks out, runs
one, views it and writes d3plot - with no file of the checkout on its path."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


@pytest.mark.slow
def test_the_installed_wheel_works_outside_the_project(tmp_path):
    wheels = tmp_path / "wheels"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                        str(wheels), ROOT], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    # no build warning of a setting that stops working on a date (the license as a TOML
    # table: setuptools refuses it after 2027-02-18)
    assert "deprecated" not in r.stderr.lower(), r.stderr
    (whl,) = wheels.iterdir()
    target = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                        "--target", str(target), str(whl)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    work = tmp_path / "work"
    work.mkdir()
    # the installed copy comes first on the path; the dependencies are this interpreter's
    env = dict(os.environ, PYTHONPATH=str(target), PYTHONSAFEPATH="1")

    def sphdyna(*args):
        return subprocess.run([sys.executable, "-m", "sphdyna", *map(str, args)], cwd=work,
                              env=env, capture_output=True, text=True, timeout=900)
    where = subprocess.run([sys.executable, "-c", "import sphdyna; print(sphdyna.__file__)"],
                           cwd=work, env=env, capture_output=True, text=True)
    assert where.stdout.strip().startswith(str(target)), where.stdout + where.stderr
    r = sphdyna("examples", "decks")
    assert r.returncode == 0, r.stderr
    assert (work / "decks" / "dam_break_2d.k").exists()
    r = sphdyna("run", "decks/dam_break_2d.k", "--out", "o", "--end-time", "0.02",
                "--format", "vtu,d3plot", "-p", "NX=10")
    assert r.returncode == 0, r.stderr
    assert (work / "o" / "dam_break_2d.pvd").exists()
    assert (work / "o" / "dam_break_2d.d3plot01").exists()
    r = sphdyna("view", "o/dam_break_2d.pvd", "o/dam.gif", "--size", "320", "240")
    assert r.returncode == 0, r.stderr
    assert (work / "o" / "dam.gif").stat().st_size > 1000
    # the ParaView macro ships with it, and the measures' reference data
    assert (target / "sphdyna" / "paraview" / "spheres.py").exists()
    assert (target / "sphdyna" / "measure" / "data" / "dambreak_koshizuka_oka_1996.csv").exists()


def test_the_minimum_versions_file_holds_pyprojects_bounds():
    """`make mindeps` installs .ci/min-versions.txt: each dependency's lowest allowed release
    as pyproject.toml states it, so that the check runs what the bounds promise."""
    import re
    import tomllib
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        project = tomllib.load(f)["project"]
    reqs = list(project["dependencies"])
    for extra in ("sweep", "test"):   # d3plot's lasso-python needs numpy > 2.2 itself
        reqs += project["optional-dependencies"][extra]
    bounds = {}
    for r in reqs:
        m = re.fullmatch(r"([A-Za-z0-9_.\-]+(?:\[[a-z,]+\])?)>=([0-9.]+)", r)
        assert m, f"{r}: a dependency without a lower bound"
        bounds[m.group(1)] = m.group(2)
    pins = {}
    with open(os.path.join(ROOT, ".ci", "min-versions.txt")) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if line:
                name, ver = line.split("==")
                pins[name] = ver
    tools = {"pytest", "pytest-xdist", "hypothesis"}   # the test tools take their newest
    if "dask[distributed]" in bounds:   # a constraints file takes no extras: dask's own pin
        bounds["dask"] = bounds["distributed"] = bounds.pop("dask[distributed]")

    def same(a, b):
        pad = lambda v: tuple(int(x) for x in v.split(".")) + (0,) * (3 - v.count(".") - 1)
        return pad(a) == pad(b)
    want = {k: v for k, v in bounds.items() if k not in tools}
    assert set(pins) == set(want), set(pins) ^ set(want)
    for name, ver in want.items():
        assert same(pins[name], ver), f"{name}: pinned {pins[name]}, pyproject >= {ver}"
