"""Time read_deck on a deck of 1e6 *NODE and 1e6 *ELEMENT_SPH lines (best of 3).

    .venv/bin/python -m bench.deck_read [N]
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np


def write_deck(path: str, n: int) -> None:
    side = int(round(n ** (1 / 3))) + 1
    i = np.arange(n)
    x = (i % side) * 0.01
    y = ((i // side) % side) * 0.01
    z = (i // (side * side)) * 0.01
    nid = i + 1
    with open(path, "w") as fh:
        fh.write("*KEYWORD\n*TITLE\nbenchmark\n*CONTROL_TERMINATION\n       1.0\n"
                 "*SECTION_SPH\n         1\n*PART\nblock\n         1         1         1         1\n"
                 "*MAT_NULL\n         1    1000.0\n*EOS_GRUNEISEN\n         1    1500.0\n")
        fh.write("*NODE\n")
        np.savetxt(fh, np.column_stack([nid, x, y, z]), fmt="%8d%16.6f%16.6f%16.6f")
        fh.write("*ELEMENT_SPH\n")
        np.savetxt(fh, np.column_stack([nid, np.ones(n), np.full(n, 1e-3)]),
                   fmt="%8d%8d%16.6e")
        fh.write("*END\n")


def main(argv=None) -> float:
    argv = sys.argv[1:] if argv is None else argv
    n = int(float(argv[0])) if argv else 1_000_000
    from sphdyna.deck import read_deck

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.k")
        write_deck(path, n)
        size = os.path.getsize(path) / 1e6
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            scene = read_deck(path)
            best = min(best, time.perf_counter() - t0)
        assert len(scene.nodes) == n and len(scene.sph_elements) == n
    print(f"read_deck: {n} *NODE + {n} *ELEMENT_SPH lines ({size:.0f} MB): "
          f"best of 3 = {best:.2f} s")
    return best


if __name__ == "__main__":
    main()
