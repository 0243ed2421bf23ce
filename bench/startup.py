"""A first run of each kind of scene after an install: how long until it has stepped.

    python -m bench.startup [--cold]

For one deck of each kind (bench/ahead_list.py's first deck per kind), the whole command
`sphdyna run DECK --end-time 1e-12` (set-up, one cycle, the states, the checkpoint) in a
fresh process, with the kernel cache as it is (after `make install`, which runs `sphdyna
warm`): its wall time, and whether the run said it was compiling anything. With --cold,
first `sphdyna warm` into an empty cache folder (timed), so that the figures are those of a
fresh install; the cold first run without the warm is bench/compile.py's.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

from bench.ahead_list import DECKS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def first_run(deck, env):
    """(wall seconds of the whole command, lines that say it compiled)."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "sphdyna", "run", deck, "--out", out,
                            "--end-time", "1e-12"], cwd=ROOT, env=env, capture_output=True,
                           text=True)
        wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{deck}: exit {r.returncode}: {r.stderr.strip()[-500:]}")
    return wall, [ln for ln in r.stderr.splitlines() if "compiling" in ln]


def main(cold=False):
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "sphdyna", "warm", "-q"], cwd=ROOT,
                           env=env, check=True)
            print(f"sphdyna warm into an empty cache: {time.perf_counter() - t0:.1f} s")
        print("| kind | deck | whole command, wall | compiled |")
        print("|---|---|---|---|")
        for kind, decks in DECKS.items():
            wall, said = first_run(os.path.join(ROOT, decks[0]), env)
            print(f"| {kind} | {decks[0]} | {wall:.2f} s | {len(said) and said[0] or 'nothing'} |",
                  flush=True)


if __name__ == "__main__":
    main("--cold" in sys.argv[1:])
