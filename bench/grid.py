"""Grid + neighbour list + density-rate/div v/h pass against the bare pair loop (the floor).

3D jittered lattices of ~1e4, 1e5, 1e6 particles, h = 1.2 dx (CSLH 1.2), cubic kernel
(support 2h), default skin (0.1 * support * max h).  For every size:

* build   grid + list from particles already in the previous build's order (the
          steady state of a run; the first build from a random order is shown too)
* floor   ``grid.bare_pair_sum``: visits every listed pair once per particle
* pass    ``smoothing.density_rate_divv`` + ``smoothing.update_h`` over the same list
* user    ``smoothing.apply_user_h`` with decks/user_h_example.py vs ``update_h``

Ratios: (build + pass) / floor per step with a rebuild every step, the same with the
build amortised over K steps (NCBS = K, or the skin lasting K steps), pass / floor, and
the cost per particle from the smallest to the largest size.  All timings are the best
of several runs after a warm-up (numba compile excluded).

Run: ``make bench`` (all suites) or ``.venv/bin/python -m bench.grid [--sizes 1e4,1e5]``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # see docs/perf/grid.md

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402

from sphdyna.engine import grid, kernels, smoothing  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CSLH = 1.2


def lattice3(n, rng, dx=1.0):
    k = max(2, int(round(n ** (1.0 / 3.0))))
    g = np.arange(k) * dx
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    # a small jitter: no exact distance ties, as in a settled fluid
    x = x + 0.02 * dx * (rng.random(x.shape) - 0.5)
    return np.ascontiguousarray(x[rng.permutation(x.shape[0])])


def best(f, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def run_size(n_target, reps, user):
    rng = np.random.default_rng(1)
    x = lattice3(n_target, rng)
    n = x.shape[0]
    dim = 3
    h = np.full(n, CSLH * 1.0)
    supp = kernels.support(0)
    t0 = time.perf_counter()
    order, nl = grid.build(x, h, supp)
    t_first = time.perf_counter() - t0
    x, h = grid.permute(order, x, h)
    v = np.ascontiguousarray(0.1 * rng.normal(size=x.shape))
    rho = np.full(n, 1000.0)
    mass = np.full(n, 1000.0)
    drho = np.empty(n)
    divv = np.empty(n)
    hmin = np.full(n, 0.2 * h[0])
    hmax = np.full(n, 2.0 * h[0])
    active = np.ones(n, np.bool_)
    h0 = h.copy()
    hw = h.copy()
    work = np.empty(n)

    t_build = best(lambda: grid.build(x, h, supp), reps)
    t_floor = best(lambda: grid.bare_pair_sum(nl, x, h), reps)

    def full_pass():
        smoothing.density_rate_divv(nl.start, nl.nbr, x, v, mass, rho, hw, dim, 0, drho, divv)
        smoothing.update_h(hw, divv, 1e-6, dim, 0, hmin, hmax, active)

    t_pass = best(full_pass, reps)
    t_upd = best(lambda: smoothing.update_h(hw, divv, 1e-6, dim, 0, hmin, hmax, active), reps)
    t_user = best(lambda: smoothing.apply_user_h(user, 0.0, 1e-6, hw, divv, rho, mass, x, v, h0,
                                                 hmin, hmax, active, work), reps)
    t_check = best(lambda: grid.needs_rebuild(nl, x, hw), reps)
    m = int(nl.nbr.shape[0])
    in_range = grid.bare_pair_sum(nl, x, h)
    return dict(n=n, pairs=m, in_range=in_range, first=t_first, build=t_build, floor=t_floor,
                pass_=t_pass, upd=t_upd, user=t_user, check=t_check)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m bench.grid", description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e4,1e5,1e6", help="comma-separated particle counts")
    args = ap.parse_args(argv)
    sizes = [int(float(s)) for s in args.sizes.split(",") if s]

    user = smoothing.load_user_h("user_h_example:h_from_density", os.path.join(ROOT, "decks"))
    # warm-up: compile every kernel used below on a small scene
    run_size(2000, 1, user)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"threads {nb.get_num_threads()} (numba {nb.__version__}, layer {nb.threading_layer()}), "
          f"load average {load:.2f}; 3D lattice, h = {CSLH} dx, cubic, skin 0.1*2h")
    rows = []
    for n in sizes:
        reps = 5 if n <= 200_000 else 3
        r = run_size(n, reps, user)
        rows.append(r)
        m = r["pairs"]
        print(f"\nN = {r['n']:,}: {m / r['n']:.1f} listed neighbours/particle "
              f"({r['in_range'] / r['n']:.1f} within 2h)")
        print(f"  build (grid+list)  {r['build'] * 1e3:9.2f} ms   (first, from random order: "
              f"{r['first'] * 1e3:.1f} ms)")
        print(f"  floor (bare loop)  {r['floor'] * 1e3:9.2f} ms   {m / r['floor']:.3g} pairs/s")
        print(f"  pass (drho,divv,h) {r['pass_'] * 1e3:9.2f} ms   {m / r['pass_']:.3g} pairs/s")
        print(f"  update_h alone     {r['upd'] * 1e3:9.3f} ms   user hook (example) "
              f"{r['user'] * 1e3:.3f} ms   needs_rebuild {r['check'] * 1e3:.3f} ms")
        per_step = (r["build"] + r["pass_"]) / r["floor"]
        amort = {k: (r["build"] / k + r["pass_"]) / r["floor"] for k in (2, 5, 10)}
        print(f"  (build + pass)/floor = {per_step:.2f} per step with rebuild; amortised over "
              + ", ".join(f"K={k}: {a:.2f}" for k, a in amort.items()))
        print(f"  pass/floor = {r['pass_'] / r['floor']:.2f};  build/floor = {r['build'] / r['floor']:.2f}")
        print(f"  cost per particle: build+pass {1e9 * (r['build'] + r['pass_']) / r['n']:.0f} ns, "
              f"pass {1e9 * r['pass_'] / r['n']:.0f} ns, floor {1e9 * r['floor'] / r['n']:.0f} ns")
    if len(rows) > 1:
        a, b = rows[0], rows[-1]
        f = lambda r, k: r[k] / r["n"]  # noqa: E731
        print(f"\ncost per particle N={b['n']:,} / N={a['n']:,}: build {f(b, 'build') / f(a, 'build'):.2f}, "
              f"pass {f(b, 'pass_') / f(a, 'pass_'):.2f}, floor {f(b, 'floor') / f(a, 'floor'):.2f}")
    return rows


if __name__ == "__main__":
    main()
