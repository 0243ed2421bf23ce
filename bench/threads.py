"""Threads and the OpenMP wait policy: the time per step of a scene on 1 and 2 threads
under each policy, each configuration in its own process (the policy is read when the
threading layer starts), alternating A B A B, medians.

    python -m bench.threads                      # the demo deck (3,200 particles) and 2D sizes
    python -m bench.threads --sizes 800 3200 12800 51200

A scene is decks/dam_break_2d.k at NX (3,200 particles at NX = 40) run from rest for its
first cycles, so the list is rebuilt as in a real run.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DECK = os.path.join(os.path.dirname(HERE), "decks", "dam_break_2d.k")

POLICIES = {
    "passive": {"OMP_WAIT_POLICY": "PASSIVE"},
    "active": {"OMP_WAIT_POLICY": "ACTIVE"},
    "spin 30k": {"OMP_WAIT_POLICY": "", "GOMP_SPINCOUNT": "30000"},
    "spin 300k": {"OMP_WAIT_POLICY": "", "GOMP_SPINCOUNT": "300000"},
}


def one(nx, steps, warm):
    """In the child: ms per step of `steps` cycles after `warm` cycles."""
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    from sphdyna.engine.loop import Simulation
    import numba
    scene = read_deck(DECK, overrides={"NX": str(nx)}, for_run=True)
    cfg, st = setup.build(scene)
    sim = Simulation(cfg, st)
    for _ in range(warm):
        sim.step(sim.stable_dt())
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.stable_dt())
    wall = time.perf_counter() - t0
    return dict(n=int(st.n), ms=1e3 * wall / steps, threads=numba.get_num_threads(),
                layer=numba.threading_layer())


def measure(nx, threads, policy, steps, warm):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    # an empty OMP_WAIT_POLICY is libgomp's default (spin GOMP_SPINCOUNT, then sleep); the
    # package only fills in a policy that is not set at all
    env.update(POLICIES[policy])
    r = subprocess.run([sys.executable, "-m", "bench.threads", "--one", str(nx), str(steps),
                        str(warm)], capture_output=True, text=True, env=env,
                       cwd=os.path.dirname(HERE))
    if r.returncode:
        raise RuntimeError(r.stderr)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--one", nargs=3, type=int, metavar=("NX", "STEPS", "WARM"))
    ap.add_argument("--nx", nargs="+", type=int, default=[20, 40, 80, 160])
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(*args.one)))
        return
    print("| particles | policy | 1 thread, ms/step | 2 threads, ms/step | 2 / 1 |")
    print("|---|---|---|---|---|")
    for nx in args.nx:
        n_cells = 2 * nx * nx
        steps = max(20, min(400, int(4e6 / n_cells)))
        for policy in args.policies:
            t = {1: [], 2: []}
            for _ in range(args.repeat):
                for k in (1, 2):
                    r = measure(nx, k, policy, steps, 10)
                    t[k].append(r["ms"])
            m1, m2 = statistics.median(t[1]), statistics.median(t[2])
            print(f"| {r['n']:,} | {policy} | {m1:.3f} | {m2:.3f} | {m2 / m1:.2f} |",
                  flush=True)


if __name__ == "__main__":
    main()
