"""The pairing instability, provoked by a shipped deck (decks/pairing_cubic_2d.k): the
cubic spline at CSLH 1.5 collapses a still-water lattice into pairs, the run says so, and
the same scene at CSLH 1.2 or with the quintic kernel does not."""
import os
import re
import subprocess
import sys

import meshio
import numpy as np
import pytest

from cli import log_lines
from sphdyna.engine import monitor

ROOT = os.path.dirname(os.path.dirname(__file__))
DECK = os.path.join(ROOT, "decks", "pairing_cubic_2d.k")
STATE = re.compile(r"state (\d+): .*min pair distance (\S+), initially (\S+); paired (\S+) %")


def brute_nearest(x):
    d = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def test_nearest_distance_matches_brute_force():
    rng = np.random.default_rng(3)
    x = rng.random((300, 2))
    from sphdyna.engine import grid
    h = np.full(300, 0.05)
    order, nl = grid.build(x, h, 2.0, 0.0)
    xs = x[order]
    nn = monitor.nearest_distance(300, xs, nl.start, nl.nbr)
    ref = brute_nearest(xs)
    listed = ref < 0.1  # beyond the support a particle has no listed neighbour
    assert np.allclose(nn[listed], ref[listed], rtol=1e-12)
    assert np.all(np.isinf(nn[~listed]))
    # rows >= n are ghosts: with n = 150 the second half is ghosts and must not count
    half = monitor.nearest_distance(150, xs, nl.start, nl.nbr)
    ref_half = brute_nearest(xs[:150])
    listed = ref_half < 0.1
    assert np.allclose(half[listed], ref_half[listed], rtol=1e-12)
    part = np.zeros(300, dtype=np.int64)
    # own spacing (m/rho)^(1/2) = 0.025: paired below 0.4 x 0.025
    frac, close = monitor.paired_fraction(nn, np.full(300, 0.625), np.full(300, 1000.0), part, 1,
                                          2)
    assert monitor.PAIRED == 0.4
    assert frac[0] == pytest.approx(np.mean(nn < 0.01)) and close.sum() == np.sum(nn < 0.01)


def run(tmp_path, *params):
    out = tmp_path / "o"
    args = [sys.executable, "-m", "sphdyna", "run", DECK, "--out", str(out)]
    for p in params:
        args += ["-p", p]
    r = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    states = [tuple(map(float, m.groups())) for m in map(STATE.search, r.stderr.splitlines())
              if m]
    warns = [ln for ln in log_lines(r.stderr) if ln.startswith("warning:") and "pairing" in ln]
    return out, states, warns


@pytest.mark.slow
def test_cubic_spline_at_large_cslh_pairs_and_is_reported(tmp_path):
    out, states, warns = run(tmp_path)
    assert len(states) == 11
    _, dmin, d0, paired = states[-1]
    assert d0 == pytest.approx(0.025, rel=1e-3)        # the lattice spacing H/N
    assert dmin < 0.2 * d0 and paired > 10.0
    assert len(warns) == 1 and "part 1 is pairing" in warns[0] and "CSLH (now 1.5" in warns[0]
    # the output field is every particle's nearest distance (brute force on the final state)
    m = meshio.read(out / "pairing_cubic_2d_0010.vtu")
    x = m.points[:, :2]
    ref = brute_nearest(x)
    assert np.allclose(m.point_data["nearest_distance"], ref, rtol=1e-9)
    own = np.sqrt(m.point_data["mass"] / m.point_data["density"])
    assert np.mean(ref < 0.4 * own) * 100 == pytest.approx(paired, abs=0.0501)  # log: .1f


@pytest.mark.slow
@pytest.mark.parametrize("params", [("CSLH=1.2",), ("KERN=1", "CSLH=1.0")],
                         ids=["cubic-1.2", "quintic-1.0"])
def test_same_scene_keeps_its_lattice_with_a_stable_kernel(tmp_path, params):
    _, states, warns = run(tmp_path, *params)
    assert not warns
    assert all(s[1] > 0.9 * s[2] and s[3] == 0.0 for s in states)
