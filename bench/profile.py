"""Where a step's time goes: the bench.step scene, every engine call timed by name.

    python -m bench.profile [DIM] [STEPS]      # DIM 2 (default) or 3
    python -m bench.profile demo [STEPS]       # decks/dam_break_2d.k, 3,200 particles, from rest
    ... --unfused                              # each term its own kernel (cycle.py's before)

Each engine function the loop calls is wrapped with a timer, so the figures include the
call overhead of the wrapper (microseconds). For A/B comparisons of two revisions run it
in each checkout with the same NUMBA_NUM_THREADS and `taskset -c 0`, alternating.
"""
from __future__ import annotations

import collections
import os
import sys
import time

import numba

from sphdyna.engine import boundaries, cycle, forces, grid, integrate, loop, smoothing

from .step import swirling_sim

TIMES = collections.Counter()
CALLS = collections.Counter()
DECK = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "decks",
                    "dam_break_2d.k")


def _wrap(mod, name):
    f = getattr(mod, name)

    def timed(*a, **k):
        t = time.perf_counter()
        out = f(*a, **k)
        TIMES[name] += time.perf_counter() - t
        CALLS[name] += 1
        return out
    setattr(mod, name, timed)


def demo_sim(warmup=20, fused=True):
    """The make demo scene (NX = 40: 3,200 particles) a few cycles from rest."""
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    cfg, st = setup.build(read_deck(DECK, for_run=True))
    sim = loop.Simulation(cfg, st, fused=fused)
    for _ in range(warmup):
        sim.step(sim.stable_dt())
    return sim


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    fused = "--unfused" not in argv
    argv = [a for a in argv if a != "--unfused"]
    demo = bool(argv) and argv[0] == "demo"
    dim = 2 if demo or not argv else int(argv[0])
    steps = int(argv[1]) if len(argv) > 1 else (400 if demo else 40)
    for mod, names in ((integrate, ("predict", "correct", "health")),
                       (forces, ("pack", "pair_pass")),
                       (boundaries, ("refresh_ghosts", "enforce_planes", "make_ghosts")),
                       (smoothing, ("update_h",)), (grid, ("build", "used_margin")),
                       (cycle, ("advance", "prepare", "finish")),
                       (loop, ("update_pressure", "_relabel"))):
        for name in names:
            _wrap(mod, name)
    rebuild = loop.Simulation._rebuild

    def timed_rebuild(self):
        t = time.perf_counter()
        rebuild(self)
        TIMES["rebuild (all of it)"] += time.perf_counter() - t
        CALLS["rebuild (all of it)"] += 1
    loop.Simulation._rebuild = timed_rebuild
    if demo:
        sim = demo_sim(fused=fused)
    else:
        sim = swirling_sim(dim, 100_000, fused=fused)
    st = sim.st
    TIMES.clear()
    CALLS.clear()
    r0 = sim.rebuilds
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.stable_dt())
    per = (time.perf_counter() - t0) / steps
    print(f"{'fused' if fused else 'unfused'}, {numba.get_num_threads()} thread(s), "
          f"{dim}D: {st.n} particles, step {per * 1e3:.2f} ms, {sim.rebuilds - r0} rebuilds in "
          f"{steps} steps")
    for name, v in TIMES.most_common():
        print(f"  {name:22s} {v / steps * 1e3:8.3f} ms  {v / steps / per:6.1%}  "
              f"{CALLS[name] / steps:5.2f} calls/step")


if __name__ == "__main__":
    main()
