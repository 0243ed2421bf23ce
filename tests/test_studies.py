"""The two container studies (docs/studies.md) on their 2D twins, run as a user runs them.

decks/container_small_h_2d.k (HMIN = HMAX = 0.1) and decks/container_varying_h_2d.k (HMIN 0.1,
HMAX 1.2, CSLH 1.3): 800 water particles settled under gravity with *DAMPING_GLOBAL. The
measured figures the thresholds below are set against (2026-12, 20 particles over the depth):
varying h ends at 0.49757 m against the hydrostatic 0.49756 m (+0.002 %), small h at 0.1263 m
(-74.6 %), with 0 neighbours per particle from the first output on.
"""
import json
import os
import subprocess
import sys

import meshio
import numpy as np
import pytest

from cli import log_lines
from sphdyna.studies.container import (HEIGHT_QUANTILE, Physics, expected_height,
                                       fluid_height, lattice_spacing, measure, top_height)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DECKS = os.path.join(ROOT, "decks")


def sphdyna(*args):
    env = dict(os.environ)
    env.pop("SPHDYNA_DEBUG", None)
    env.setdefault("NUMBA_CACHE_DIR", os.path.join(ROOT, ".numba_cache"))
    # 800 particles: Numba's thread start-up costs more than it gains on shared cores
    env.setdefault("NUMBA_NUM_THREADS", "1")
    return subprocess.run([sys.executable, "-m", "sphdyna", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, env=env, timeout=600)


def deck(name):
    return os.path.join(DECKS, f"container_{name}.k")


# ---------------------------------------------------------------------------- fast checks
@pytest.mark.parametrize("name, dim, cslh, hmin, hmax", [
    ("small_h", 3, 1.2, 0.1, 0.1), ("varying_h", 3, 1.3, 0.1, 1.2),
    ("small_h_2d", 2, 1.2, 0.1, 0.1), ("varying_h_2d", 2, 1.3, 0.1, 1.2)])
def test_decks_read_with_the_sections_of_the_spec(name, dim, cslh, hmin, hmax):
    r = sphdyna("check", "--json", deck(name))
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["dimension"] == dim
    (p,) = s["parts"]
    assert (p["cslh"], p["hmin"], p["hmax"]) == (cslh, hmin, hmax)
    dx = 0.5 / (20 if dim == 2 else 18)        # H / N of the decks
    assert p["h0"] == pytest.approx(cslh * dx, rel=1e-9)
    assert p["mass"] == pytest.approx(1000.0 * 0.5 * (1.0 if dim == 2 else
                                                      round(0.4 / dx) * dx), rel=1e-9)


def test_small_h_deck_leaves_cslh_blank():
    with open(deck("small_h")) as f:
        lines = f.read().splitlines()
    card = lines[lines.index("*SECTION_SPH") + 2]
    assert card[10:20].strip() == ""           # CSLH blank -> default 1.2


def test_resolution_is_a_parameter():
    r = sphdyna("check", "--json", deck("varying_h_2d"), "-p", "N=10")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["parts"][0]["particles"] == 20 * 10


def test_height_of_a_lattice_is_the_box_height():
    dx = 0.025
    y = (np.arange(20) + 0.5) * dx
    z = np.repeat(y, 40)
    m = np.ones_like(z)
    assert lattice_spacing(z) == pytest.approx(dx)
    assert fluid_height(z, m, dx) == pytest.approx(0.5)
    # a splash of a few particles moves the highest top, not the mass-quantile height
    z2 = z.copy()
    z2[:3] = 2.0
    assert top_height(z2, dx) == pytest.approx(2.0125)
    assert fluid_height(z2, m, dx) == pytest.approx(0.5)
    assert HEIGHT_QUANTILE == 0.995


def test_expected_height_is_the_tait_column():
    c0 = 10.0 * np.sqrt(9.81 * 0.5)
    ph = Physics(dim=2, up=1, rho0=1000.0, g=9.81, gamma=7.0, k0=1000.0 * c0 ** 2 / 7.0)
    exact, lin = expected_height(0.5, ph)
    assert lin == pytest.approx(0.5 * (1 - 0.005))
    assert exact == pytest.approx(lin, rel=3e-4)     # differ by (1+GAMMA)/6 (GAMMA g H/c0^2)^2
    # the column's mass is kept: integral of rho dz over the settled column = RO H0
    p = np.linspace(0.0, 1000.0 * 9.81 * 0.5, 20001)
    rho = 1000.0 * (1.0 + p / ph.k0) ** (1.0 / 7.0)
    f = 1.0 / (rho * 9.81)
    dz = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(p)))   # the trapezoid rule
    assert exact == pytest.approx(dz, rel=1e-9)


# ---------------------------------------------------------------------------- the runs
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("studies")
    res = {}
    for name in ("varying_h_2d", "small_h_2d"):
        r = sphdyna("run", deck(name), "--out", out / name)
        assert r.returncode == 0, r.stderr[-2000:]
        res[name] = (measure(name, deck(name), str(out / name)), r.stderr, out / name)
    return res


@pytest.mark.slow
def test_varying_h_settles_at_the_hydrostatic_height(runs):
    run, err, out = runs["varying_h_2d"]
    assert run.h0 == pytest.approx(0.5)
    assert run.h_exp == pytest.approx(0.5 * (1 - 0.005), rel=3e-4)
    assert abs(run.error) < 0.01, (run.final.height, run.h_exp)
    # finer than the 0.5 % compression itself: the settled column is resolved (measured
    # +0.002 %), it is not just "still at its initial height"
    assert abs(run.final.height - run.h_exp) < 0.25 * (run.h0 - run.h_exp)
    # at rest: the kinetic energy is a tiny fraction of the potential energy released
    assert run.final.ke < 0.1
    assert "starved" not in err
    # healthy neighbourhoods all along (about 19 for CSLH = 1.3 in 2D)
    assert min(s.nb_mean[1] for s in run.states) > 15


@pytest.mark.slow
def test_varying_h_pressure_is_hydrostatic(runs):
    run, _, out = runs["varying_h_2d"]
    m = meshio.read(sorted(p for p in out.iterdir() if p.suffix == ".vtu")[-1])
    y = m.points[:, 1]
    p = m.point_data["pressure"]
    depth = run.final.height - y
    inner = depth < 0.8 * run.final.height        # away from the floor's first rows
    slope = np.polyfit(depth[inner], p[inner], 1)[0]
    assert slope == pytest.approx(1000.0 * 9.81, rel=0.03)
    bottom = p[y < y.min() + 0.03].mean()
    assert bottom == pytest.approx(1000.0 * 9.81 * run.final.height, rel=0.05)


@pytest.mark.slow
def test_small_h_ends_at_the_wrong_height_and_warns(runs):
    run, err, out = runs["small_h_2d"]
    # read the final state directly: the column collapsed (measured -74.6 %: with 2h = 0.24 dx
    # no particle has a neighbour, so all fall until they stack about 2h apart)
    m = meshio.read(sorted(p for p in out.iterdir() if p.suffix == ".vtu")[-1])
    assert np.max(m.point_data["h"]) == pytest.approx(0.1 * 1.2 * 0.025)
    assert run.error < -0.05, (run.final.height, run.h_exp)
    assert run.final.height < 0.5 * run.h_exp
    # starved from the first output after t = 0 on
    assert run.states[1].nb_mean[1] < 1.0
    warn = [ln for ln in log_lines(err) if ln.startswith("warning:") and "starved" in ln]
    assert warn, err
    assert "starved of neighbours" in warn[0] and "part 1" in warn[0] and "HMIN" in warn[0]


@pytest.mark.slow
def test_report_and_pictures_from_the_runs(runs, tmp_path):
    """The studies runner on the test's output: report, plots and one animation."""
    out = runs["varying_h_2d"][2].parent
    docs = tmp_path / "docs"
    env = dict(os.environ, NUMBA_CACHE_DIR=os.environ.get(
        "NUMBA_CACHE_DIR", os.path.join(ROOT, ".numba_cache")))
    r = subprocess.run([sys.executable, "-m", "sphdyna.studies.run", "--only", "2d", "--reuse",
                        "--no-render", "--out", str(out), "--docs", str(docs)],
                       cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    text = (docs / "studies.md").read_text()
    assert "hydrostatic" in text and "| small h" in text
    for png in ("studies_height.png", "studies_pressure_depth.png", "studies_neighbours.png"):
        assert (docs / "img" / png).stat().st_size > 10_000


@pytest.mark.slow
def test_render_frames_draws_spheres_of_0p3_h(runs, tmp_path):
    import imageio.v2 as imageio
    from sphdyna.io.render import render_frames
    out = runs["varying_h_2d"][2]
    gif = tmp_path / "v.gif"
    still = tmp_path / "v.png"
    times = render_frames(str(out / "container_varying_h_2d.pvd"), str(gif), every=20,
                          still=str(still), window_size=(400, 240))
    import csv
    with open(out / "container_varying_h_2d_glstat.csv") as fh:
        last_dt = float(list(csv.DictReader(fh))[-1]["dt"])
    # the first cycle at or past the end
    assert times[0] == 0.0 and 1.0 <= times[-1] < 1.0 + last_dt
    frames = imageio.mimread(str(gif))
    assert len(frames) == len(times)
    img = imageio.imread(str(still))[..., :3].astype(int)
    coloured = (np.abs(img - img.mean(axis=2, keepdims=True)).sum(axis=2) > 60).mean()
    assert coloured > 0.02           # the particles are drawn in colour, not a blank frame
