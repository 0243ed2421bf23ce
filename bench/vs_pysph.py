"""Side by side with PySPH: the same dam breaks, the same spacing and h/dx, the same steps
from rest, on 1 and 2 threads, alternating runs (A B A B), medians. Skips, saying so, when
no PySPH is found.

    python -m bench.vs_pysph [--pysph-python PATH] [--cases 2d-3200 2d-1e5 3d-1e5] [--repeat 3]

PYSPH_PYTHON (or --pysph-python) names an interpreter that imports pysph, e.g. a throw-away
venv made with `pip install numpy cython mako setuptools wheel`, then `pip install
--no-build-isolation cyarray compyle`, then `pip install --no-build-isolation pysph` (its
build reads cyarray's headers). PySPH runs its stock examples
(bench/pysph_driver.py: dam_break_2d, WCSPH with the Wendland quintic at hdx 1.3, four
layers of boundary particles; dam_break_3d, one layer and an obstacle); sphdyna runs
decks/dam_break_2d.k at NX and a 3D dam break of the same column (symmetry-plane walls),
cubic spline at CSLH 1.3. The figure is time per step divided by the fluid particles
(PySPH's boundary particles and sphdyna's mirror ghosts are each code's wall cost); the
ratio is PySPH's over sphdyna's. Compilation is outside the timing on both sides.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DAM2 = os.path.join(ROOT, "decks", "dam_break_2d.k")

#: case -> (PySPH example, spacing, steps; sphdyna scene)
CASES = {
    "2d-3200": ("2d", 0.025, 400, ("2d", 40)),
    "2d-1e5": ("2d", 1.0 / 224, 40, ("2d", 224)),
    "3d-1e5": ("3d", 0.0185, 30, ("3d", 0.0185)),
}

DAM3 = """*KEYWORD
*TITLE
3D dam break: a water column 1.228 x 1.0 x 0.55 in a tank 3.22 long (symmetry planes)
*CONTROL_TERMINATION
      10.0
*CONTROL_SPH
         1                             3
*CONTROL_BULK_VISCOSITY
   1.0E-20      0.02
*PART
water
         1         1         1         1
*SECTION_SPH
         1       1.3
*MAT_NULL
         1    1000.0       0.0     0.001
*EOS_MURNAGHAN
         1       7.0{k0:>10.1f}
*DEFINE_SPH_MESH_BOX
       0.0       0.0       0.0{lx:>10.5f}{ly:>10.5f}{lz:>10.5f}
         1{nx:>10d}{ny:>10d}{nz:>10d}
*LOAD_BODY_Z
         1      9.81
*DEFINE_CURVE
         1
                 0.0                 1.0
               100.0                 1.0
*BOUNDARY_SPH_SYMMETRY_PLANE
       0.0       0.0       0.0       1.0       0.0       0.0
      3.22       0.0       0.0       2.2       0.0       0.0
       0.0       0.0       0.0       0.0       1.0       0.0
       0.0       1.0       0.0       0.0       0.0       0.0
       0.0       0.0       0.0       0.0       0.0       1.0
*END
"""


def dam3_deck(dx, path):
    nx, ny, nz = round(1.228 / dx), round(1.0 / dx), round(0.55 / dx)
    c0 = 10.0 * (2 * 9.81 * 0.55) ** 0.5
    with open(path, "w") as fh:
        fh.write(DAM3.format(k0=1000.0 * c0 * c0 / 7.0, lx=nx * dx, ly=ny * dx, lz=nz * dx,
                             nx=nx, ny=ny, nz=nz))
    return path


def ours_one(kind, size, steps, warm=3):
    """In the child: sphdyna's time per step of `steps` cycles from rest after `warm`."""
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    from sphdyna.engine.loop import Simulation
    if kind == "2d":
        scene = read_deck(DAM2, overrides={"NX": str(size)}, for_run=True)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            scene = read_deck(dam3_deck(size, os.path.join(tmp, "dam3.k")), for_run=True)
    cfg, st = setup.build(scene)
    sim = Simulation(cfg, st)
    for _ in range(warm):
        sim.step(sim.stable_dt())
    rebuilds = sim.rebuilds
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.stable_dt())
    return dict(fluid=int(st.n), other=int(sim.x_all.shape[0] - st.n), steps=steps,
                wall=time.perf_counter() - t0, rebuilds=sim.rebuilds - rebuilds)


def run_ours(case, threads):
    _, _, steps, (kind, size) = CASES[case]
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    r = subprocess.run([sys.executable, "-m", "bench.vs_pysph", "--ours-one", kind, str(size),
                        str(steps)], capture_output=True, text=True, env=env, cwd=ROOT)
    if r.returncode:
        raise RuntimeError(r.stderr)
    return json.loads(r.stdout.strip().splitlines()[-1])


def run_pysph(python, case, threads):
    kind, dx, steps, _ = CASES[case]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [python, os.path.join(HERE, "pysph_driver.py"), kind, repr(dx), str(steps)]
    if threads > 1:
        cmd.append("--openmp")
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tempfile.gettempdir())
    if r.returncode:
        raise RuntimeError(r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def find_pysph(given):
    for py in [given, os.environ.get("PYSPH_PYTHON"), shutil.which("python3")]:
        if not py:
            continue
        try:
            r = subprocess.run([py, "-c", "import pysph"], capture_output=True)
        except OSError:
            continue
        if r.returncode == 0:
            return py
    return None


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--ours-one", nargs=3, metavar=("KIND", "SIZE", "STEPS"))
    ap.add_argument("--pysph-python", default=None)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if args.ours_one:
        kind, size, steps = args.ours_one
        size = int(size) if kind == "2d" else float(size)
        print(json.dumps(ours_one(kind, size, int(steps))))
        return 0
    py = find_pysph(args.pysph_python)
    if py is None:
        print("bench.vs_pysph: no PySPH found (set PYSPH_PYTHON or --pysph-python to an "
              "interpreter that imports pysph): skipped")
        return 0
    print(f"PySPH: {py}")
    print("| scene | threads | PySPH fluid (+boundary) | sphdyna fluid (+ghosts) | steps "
          "(sphdyna's list rebuilds) | PySPH us per fluid particle-step | sphdyna | "
          "PySPH / sphdyna |")
    print("|---|---|---|---|---|---|---|---|")
    for case in args.cases:
        run_pysph(py, case, 1)      # PySPH compiles (and caches) its equations once
        for k in args.threads:
            a, b = [], []
            for _ in range(args.repeat):
                pa = run_pysph(py, case, k)
                ob = run_ours(case, k)
                a.append(1e6 * pa["wall"] / (pa["steps"] * pa["fluid"]))
                b.append(1e6 * ob["wall"] / (ob["steps"] * ob["fluid"]))
            ma, mb = statistics.median(a), statistics.median(b)
            print(f"| {case} | {k} | {pa['fluid']:,} (+{pa['other']:,}) | "
                  f"{ob['fluid']:,} (+{ob['other']:,}) | {ob['steps']} ({ob['rebuilds']}) | "
                  f"{ma:.3f} | {mb:.3f} | {ma / mb:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
