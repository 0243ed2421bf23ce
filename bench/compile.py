"""Cold start: what numba's compile costs a first run, with an empty kernel cache.

* ``grid.build`` compiled from nothing in a fresh process (2D and 3D), then its cost per
  particle warm on jittered lattices of ~3e3 and ~1e5 particles (one thread);
* the demo deck run cold and then warm: the whole command, and the log's set-up and first
  cycle.

Each measurement runs in its own process with its own temporary ``NUMBA_CACHE_DIR``, so
nothing compiled earlier is reused. Run: ``.venv/bin/python -m bench.compile`` (it takes a
few minutes: it compiles everything three times).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_BUILD = r"""
import sys, time
import numpy as np
from sphdyna.engine import grid
dim = int(sys.argv[1])

def lattice(side):
    g = np.arange(side) * 0.01
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    return pts + np.random.default_rng(0).normal(0.0, 0.001, pts.shape)

x = lattice(8)
t0 = time.perf_counter()
grid.build(x, np.full(x.shape[0], 0.013), 2.0)
out = [f"compile {time.perf_counter() - t0:.1f} s"]
for side in ((57, 317) if dim == 2 else (15, 47)):
    x = lattice(side)
    h = np.full(x.shape[0], 0.013)
    best = 1e9
    for _ in range(30 if x.shape[0] < 10000 else 4):
        t0 = time.perf_counter()
        grid.build(x, h, 2.0)
        best = min(best, time.perf_counter() - t0)
    out.append(f"N={x.shape[0]}: {1e6 * best / x.shape[0]:.2f} us/particle")
print("; ".join(out))
"""


def _env(cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, NUMBA_NUM_THREADS="1")
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    return env


def build_cold(dim):
    with tempfile.TemporaryDirectory(prefix="sphdyna_cold_") as cache:
        r = subprocess.run([sys.executable, "-c", _BUILD, str(dim)], capture_output=True,
                           text=True, env=_env(cache), cwd=ROOT)
    return r.stdout.strip() or r.stderr.strip().splitlines()[-1]


def demo(deck="decks/dam_break_2d.k", end="0.002"):
    rows = []
    with tempfile.TemporaryDirectory(prefix="sphdyna_cold_") as cache, \
            tempfile.TemporaryDirectory(prefix="sphdyna_out_") as out:
        for label in ("cold", "warm"):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "sphdyna", "run", deck, "--out", out,
                                "--end-time", end], capture_output=True, text=True,
                               env=_env(cache), cwd=ROOT)
            wall = time.perf_counter() - t0
            m = re.search(r"first cycle, which took ([0-9.]+) s", r.stderr)
            first = f"{float(m.group(1)):.1f} s" if m else "?"
            rows.append(f"{label}: {wall:.1f} s in all, set-up and first cycle {first}")
    return f"{deck} --end-time {end}: " + "; ".join(rows)


def main():
    for dim in (2, 3):
        print(f"grid.build {dim}D: {build_cold(dim)}", flush=True)
    print(demo(), flush=True)


if __name__ == "__main__":
    main()
