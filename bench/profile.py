"""Where a step's time goes: the bench.step scene, every engine call timed by name.

    python -m bench.profile [DIM] [STEPS]      # DIM 2 (default) or 3

Each engine function the loop calls is wrapped with a timer, so the figures include the
call overhead of the wrapper (microseconds). For A/B comparisons of two revisions run it
in each checkout with the same NUMBA_NUM_THREADS and `taskset -c 0`, alternating.
"""
from __future__ import annotations

import collections
import sys
import time

from sphdyna.engine import boundaries, forces, grid, integrate, loop, smoothing

from .step import swirling_sim

TIMES = collections.Counter()


def _wrap(mod, name):
    f = getattr(mod, name)

    def timed(*a, **k):
        t = time.perf_counter()
        out = f(*a, **k)
        TIMES[name] += time.perf_counter() - t
        return out
    setattr(mod, name, timed)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    dim = int(argv[0]) if argv else 2
    steps = int(argv[1]) if len(argv) > 1 else 40
    for mod, names in ((integrate, ("predict", "correct", "health")),
                       (forces, ("pack", "pair_pass")),
                       (boundaries, ("refresh_ghosts", "enforce_planes", "make_ghosts")),
                       (smoothing, ("update_h",)), (grid, ("build", "needs_rebuild")),
                       (loop, ("update_pressure", "_relabel"))):
        for name in names:
            _wrap(mod, name)
    rebuild = loop.Simulation._rebuild

    def timed_rebuild(self):
        t = time.perf_counter()
        rebuild(self)
        TIMES["rebuild (all of it)"] += time.perf_counter() - t
    loop.Simulation._rebuild = timed_rebuild
    sim = swirling_sim(dim, 100_000)
    st = sim.st
    TIMES.clear()
    r0 = sim.rebuilds
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.stable_dt())
    per = (time.perf_counter() - t0) / steps
    print(f"{dim}D: {st.n} particles, step {per * 1e3:.2f} ms, {sim.rebuilds - r0} rebuilds in "
          f"{steps} steps")
    for name, v in TIMES.most_common():
        print(f"  {name:22s} {v / steps * 1e3:8.2f} ms  {v / steps / per:6.1%}")


if __name__ == "__main__":
    main()
