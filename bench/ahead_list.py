"""Record the kernel list that a first run's helper compiles (sphdyna/engine/ahead.py).

    python -m bench.ahead_list

Runs decks/dam_break_2d.k (2D) and decks/container_small_h.k (3D) briefly, each in a process
with an empty kernel cache and the helper off, notes every kernel numba compiles with its
argument types in the order of compiling, and writes sphdyna/engine/ahead.json. Run it when
tests/test_ahead.py says the list no longer matches the engine.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

from sphdyna.engine import ahead

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DECKS = {2: "dam_break_2d.k", 3: "container_small_h.k"}


def child(deck, out, dim):
    """In a process with an empty cache: run the deck briefly, print what it compiled."""
    from numba.core import event
    seen = []

    class Rec(event.Listener):
        def on_start(self, ev):
            pass

        def on_end(self, ev):
            disp = ev.data["dispatcher"]
            py = disp.py_func
            if not py.__module__.startswith("sphdyna."):
                return   # numba's own overloads, compiled again with what calls them
            args = [ahead.encode(a) for a in ev.data["args"]]
            if None in args:
                return
            try:
                named = ahead.resolve(py.__module__, py.__qualname__, dim)
            except Exception:
                return
            if named is not disp:
                return   # a second dispatcher of the same function (eos.particle_state_call)
            key = [py.__module__, py.__qualname__, args]
            if key not in seen:
                seen.append(key)

    event.register("numba:compile", Rec())
    from sphdyna import cli
    sys.argv = ["sphdyna", "run", deck, "--out", out, "--end-time", "0.003", "--quiet"]
    try:
        cli.main()
    except SystemExit:
        pass
    print(json.dumps(seen))


def main():
    lists = {}
    for dim, name in DECKS.items():
        with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache, **{ahead.ENV: "0"})
            r = subprocess.run([sys.executable, "-m", "bench.ahead_list", "--child",
                                os.path.join(ROOT, "decks", name), out, str(dim)], env=env,
                               cwd=ROOT,
                               capture_output=True, text=True, check=True)
            lists[str(dim)] = json.loads(r.stdout.strip().splitlines()[-1])
            print(f"{dim}D ({name}): {len(lists[str(dim)])} kernels", flush=True)
    with open(ahead.LIST, "w") as f:   # an entry a line, so that a change reads in a diff
        f.write("{\n")
        for k, (dim, rows) in enumerate(lists.items()):
            f.write(f'"{dim}": [\n' + ",\n".join(json.dumps(r) for r in rows) + "\n]"
                    + (",\n" if k < len(lists) - 1 else "\n"))
        f.write("}\n")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        child(sys.argv[2], sys.argv[3], int(sys.argv[4]))
    else:
        main()
