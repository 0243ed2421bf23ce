"""One VTU state written: the writer of sphdyna.io.vtu (raw appended binary, and its zlib
form) against the meshio path it replaced, side by side in one run.

The state holds what a 3D run's state carries (sphdyna/runner/outputs.py,
sphdyna/engine/report.py: 15 point arrays, 3- and 6-component vectors among them, the part
titles) at 3,200, 1e4 and 1e5 particles. The three writers take turns (A B C A B C ...),
each timed over the whole write (the file renamed into place, as a run does); medians of 7
turns (21 at 1e4 and below).
Printed: ms per state, ms per 1e4 particles and the file's size.

    .venv/bin/python -m bench.vtu [--sizes 3200,1e4,1e5] [--reps 7]
"""
from __future__ import annotations

import argparse
import os
import re
import tempfile
import time
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from sphdyna.io.vtu import COMPONENTS, write_vtu

TITLES = [(1, "water"), (2, "second block")]


def state(n, rng):
    """(points, point data) of a 3D run's state of n particles: a jittered lattice, the
    fields smooth functions of place with the noise of a run (full-entropy mantissas, as a
    run's are), the arrays a run holds constant (mass, active, part) constant, so that zlib
    gets what it would get from a run."""
    k = int(round(n ** (1 / 3)))
    g = np.arange(k) / k
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    x = np.concatenate([x, rng.random((n - x.shape[0], 3))]) if x.shape[0] < n else x[:n]
    x = x + 0.01 / k * rng.standard_normal(x.shape)
    wave = np.sin(3.0 * x) * np.cos(2.0 * x[:, ::-1])
    f = lambda scale, shape=(): scale * (1 + 0.01 * rng.standard_normal((n,) + shape))  # noqa
    return x, {
        "h": f(1.2 / k), "density": 1000.0 + f(1.0) * wave[:, 2], "pressure": f(1e4) * wave[:, 1],
        "velocity": f(1.0, (3,)) * wave, "displacement": f(0.1, (3,)) * wave,
        "acceleration": f(10.0, (3,)) * wave[:, ::-1], "mass": np.full(n, 1e-3 / n),
        "part_id": np.where(x[:, 0] < 0.5, 1, 2), "internal_energy": f(1.0) * wave[:, 0] ** 2,
        "neighbours": rng.integers(45, 60, n), "div_v": f(1.0) * wave[:, 1],
        "strain_rate": f(1.0, (6,)) * np.tile(wave, 2), "node_id": np.arange(1, n + 1),
        "active": np.ones(n, np.uint8), "nearest_distance": f(0.9 / k)}


def meshio_write(path, points, point_data, titles):
    """The writer before: meshio's zlib binary (base64), read back, the component names
    and titles added by regex, written again (particles only, as timed here)."""
    n = points.shape[0]
    mesh = meshio.Mesh(points, [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))],
                       point_data={k: np.ascontiguousarray(v) for k, v in point_data.items()})
    tmp = f"{path}.part"
    meshio.write(tmp, mesh, file_format="vtu", binary=True, compression="zlib")
    with open(tmp, encoding="ascii") as fh:
        text = fh.read()

    def names(m):
        comps = COMPONENTS.get(m.group(2))
        if comps is None or f'NumberOfComponents="{len(comps)}"' not in m.group(0):
            return m.group(0)
        return (m.group(1) + "".join(f' ComponentName{i}="{c}"' for i, c in enumerate(comps))
                + m.group(3))
    text = re.sub(r'(<DataArray [^>]*Name="([^"]+)"[^>]*?)(\s*format="binary">)', names, text)
    rows = [f'<DataArray type="Int64" Name={quoteattr(f"part {p}: {t}")} '
            f'NumberOfTuples="1" format="ascii">{p}</DataArray>' for p, t in titles]
    text = text.replace("<Piece ", "<FieldData>\n" + "\n".join(rows) + "\n</FieldData>\n"
                        + "<Piece ", 1)
    with open(tmp, "w", encoding="ascii") as fh:
        fh.write(text)
    os.replace(tmp, path)


WRITERS = {
    "meshio (before)": meshio_write,
    "raw": lambda p, x, d, t: write_vtu(p, x, d, titles=t),
    "zlib": lambda p, x, d, t: write_vtu(p, x, d, titles=t, compress=True),
}


def run_size(n, reps, folder):
    x, data = state(n, np.random.default_rng(1))
    reps *= 3 if n <= 10_000 else 1  # the small writes are the noisy ones
    times = {k: [] for k in WRITERS}
    sizes = {}
    for _ in range(reps + 1):  # the first round warms the caches and is dropped
        for name, write in WRITERS.items():
            path = os.path.join(folder, f"s_{n}_{len(sizes)}.vtu")
            t0 = time.perf_counter()
            write(path, x, data, TITLES)
            times[name].append(time.perf_counter() - t0)
            sizes[name] = os.path.getsize(path)
            os.remove(path)
    return {k: (float(np.median(v[1:])), sizes[k]) for k, v in times.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m bench.vtu")
    ap.add_argument("--sizes", default="3200,1e4,1e5")
    ap.add_argument("--reps", type=int, default=7)
    args = ap.parse_args(argv if argv is not None else [])
    print("particles | writer | ms per state | ms per 1e4 particles | file MB")
    with tempfile.TemporaryDirectory() as folder:
        for n in (int(float(s)) for s in args.sizes.split(",")):
            for name, (t, size) in run_size(n, args.reps, folder).items():
                print(f"{n:>9,} | {name:<15} | {1e3 * t:9.2f} | {1e3 * t * 1e4 / n:7.3f} | "
                      f"{size / 1e6:7.2f}", flush=True)


if __name__ == "__main__":
    import sys
    main(sys.argv[1:])
