"""Run by bench/vs_pysph.py with PySPH's own interpreter: one of PySPH's stock dam-break
examples at a spacing, for a number of steps, timed around the solver only (PySPH
compiles its equations in set-up). Prints one JSON line: fluid and boundary particles,
steps, seconds.

    PYSPH_PYTHON bench/pysph_driver.py 2d|3d DX STEPS [--openmp]

The stock examples build their particles with the h and m of their default spacing
whatever --dx says (dam_break_2d.py); here they are set from the spacing used.
"""
import json
import os
import sys
import tempfile
import time


def main():
    case, dx, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    openmp = "--openmp" in sys.argv[4:]
    if case == "2d":
        from pysph.examples import dam_break_2d as ex

        class App(ex.DamBreak2D):
            def create_particles(self):
                arrays = super().create_particles()
                for pa in arrays:
                    pa.h[:] = self.hdx * self.dx
                    pa.m[:] = self.dx ** 2 * ex.ro
                return arrays
    else:
        from pysph.examples import dam_break_3d as ex

        class App(ex.DamBreak3D):
            pass
    out = tempfile.mkdtemp(prefix="pysph_bench_")
    app = App(fname="bench", output_dir=out)
    argv = ["--dx", repr(dx), "--max-steps", str(steps), "--disable-output", "-q",
            "--pfreq", "1000000000", "--no-adaptive-timestep"]
    if openmp:
        argv.append("--openmp")
    app.setup(argv)
    t0 = time.perf_counter()
    app.solver.solve(False)
    wall = time.perf_counter() - t0
    counts = {pa.name: int(pa.get_number_of_particles()) for pa in app.particles}
    print(json.dumps(dict(fluid=counts.get("fluid", 0),
                          other=sum(v for k, v in counts.items() if k != "fluid"),
                          steps=int(app.solver.count), wall=wall,
                          threads=int(os.environ.get("OMP_NUM_THREADS", "0") or 0)
                          if openmp else 1)))


if __name__ == "__main__":
    main()
