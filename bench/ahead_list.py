"""Record the kernel list that a first run's helper compiles (sphdyna/engine/ahead.py).

    python -m bench.ahead_list [KIND ...]     (every kind, or only these)

Runs the decks of each scene kind (a 2D and a 3D fluid, solid and rigid-body scene, and 3D
scenes of deformable finite elements: DECKS) through set-up, three cycles, a neighbour-list
rebuild, a cycle and an output state, then the whole run of a few cycles as `sphdyna run`
does it (its histories, states and checkpoint), each deck in a process with an empty kernel
cache; notes every kernel numba compiles with its argument types in the order of compiling,
and writes sphdyna/engine/ahead.json (a kind's list is the union of its decks'). Run it
when tests/test_ahead.py says the list no longer matches the engine.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

from sphdyna.engine import ahead

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: scene kind (sphdyna.engine.ahead.kind) -> the decks whose first cycles are recorded
#: (shipped decks, and the test decks of the finite elements: shells of both formulations,
#: hexahedra of both, their materials and hourglass forms, particles in contact with them)
DECKS = {"2": ["decks/dam_break_2d.k"], "3": ["decks/container_small_h.k"],
         "2-solid": ["decks/rubber_rings_2d.k"], "3-solid": ["decks/taylor_bar_3d.k"],
         "2-rigid": ["decks/tank_rigid_container_2d.k"],
         "3-rigid": ["decks/bird_on_plate_3d.k"],
         "3-fe": ["tests/decks/fe_contact_plate.k", "tests/decks/fe_contact_block.k",
                  "tests/decks/fe_bar.k", "tests/decks/fe_cantilever.k"],
         "3-rigid-fe": ["tests/decks/rotor_bird.k"]}
#: cycles of the whole run after the recorded steps
RUN_CYCLES = 3


def child(deck, kind):
    """In a process with an empty cache: run the deck briefly, print what it compiled."""
    dim = int(kind[0])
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
    exercise(deck, kind)
    print(json.dumps(seen))


def exercise(deck, kind):
    """What a first run of the deck calls: set-up, cycles, a rebuild, the report, the
    whole run."""
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    from sphdyna.engine.loop import Simulation
    from sphdyna.engine.report import Report
    cfg, st = setup.build(read_deck(deck, for_run=True))
    assert ahead.kind(cfg, st) == kind, (deck, ahead.kind(cfg, st), kind)
    sim = Simulation(cfg, st)
    for _ in range(3):
        sim.step(sim.stable_dt())
    sim._rebuild()    # a rebuild after cycles: the list's relabelling and sort of a run
    sim.step(sim.stable_dt())
    rep = Report(sim)
    rep.point_data()
    rep.glstat()
    _whole_run(deck)


def calls(deck, kind):
    """After a first run of the deck in this process: "called", the entries (kernel and
    argument types) it called; "unnamed", kernels it called that no list can name (made by
    a factory, or taking a type the list cannot hold); "checked", the listable kernels that
    were called on their own (one inlined into another, or loaded from the cache inside
    another, never is). A warm cache holds every kernel of the deck's first run when
    "called" is in the kind's list and "unnamed" is empty."""
    import gc
    from numba.core import types
    from numba.core.dispatcher import Dispatcher
    exercise(deck, kind)
    dim = int(kind[0])
    out = {"called": [], "unnamed": [], "checked": []}
    for disp in [o for o in gc.get_objects() if isinstance(o, Dispatcher)]:
        py = disp.py_func
        if not py.__module__.startswith("sphdyna.") or not disp.signatures:
            continue
        try:
            named = ahead.resolve(py.__module__, py.__qualname__, dim) is disp
        except Exception:
            named = False
        for sig in disp.signatures:
            if any(isinstance(a, types.Literal) for a in sig):
                continue   # called with a constant by another kernel, and compiled in it
            args = [ahead.encode(a) for a in sig]
            if not named or None in args:
                out["unnamed"].append(f"{py.__module__}.{py.__qualname__}"
                                      f"({', '.join(map(str, sig))})")
            else:
                out["called"].append([py.__module__, py.__qualname__, args])
        if named:
            out["checked"].append([py.__module__, py.__qualname__])
    return out


def _whole_run(deck):
    """A few cycles as `sphdyna run` runs them: the outputs' kernels (histories, states,
    checkpoint) are compiled there."""
    from sphdyna import runner
    from sphdyna.deck import read_deck
    from sphdyna.engine import setup
    from sphdyna.io.histories import Histories
    scene = read_deck(deck, for_run=True)
    cfg, st = setup.build(scene)
    cfg.time.endcyc = RUN_CYCLES
    with tempfile.TemporaryDirectory() as out:
        runner.run(cfg, st, out, "run", runner.Log(quiet=True, stream=open(os.devnull, "w")),
                   requests=Histories(scene, st), formats=("vtu",))


def main(kinds=()):
    """Record every kind's list, or only ``kinds`` (the others kept as they are)."""
    lists = {k: ahead.entries(k) if kinds and k not in kinds else None for k in DECKS}
    for kind, names in DECKS.items():
        if lists[kind] is not None:
            continue
        rows = []
        for name in names:
            with tempfile.TemporaryDirectory() as cache:
                env = dict(os.environ, NUMBA_CACHE_DIR=cache, SPHDYNA_COMPILE_AHEAD="0")
                r = subprocess.run([sys.executable, "-m", "bench.ahead_list", "--child",
                                    os.path.join(ROOT, name), kind], env=env, cwd=ROOT,
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    sys.exit(f"{name}: {r.stderr.strip().splitlines()[-1]}")
                rows += [e for e in json.loads(r.stdout.strip().splitlines()[-1])
                         if e not in rows]
        lists[kind] = rows
        print(f"{kind} ({', '.join(names)}): {len(rows)} kernels", flush=True)
    with open(ahead.LIST, "w") as f:   # an entry a line, so that a change reads in a diff
        f.write("{\n")
        for k, (kind, rows) in enumerate(lists.items()):
            f.write(f'"{kind}": [\n' + ",\n".join(json.dumps(r) for r in rows) + "\n]"
                    + (",\n" if k < len(lists) - 1 else "\n"))
        f.write("}\n")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        child(sys.argv[2], sys.argv[3])
    elif sys.argv[1:2] == ["--calls"]:
        print(json.dumps(calls(sys.argv[2], sys.argv[3])))
    else:
        main(sys.argv[1:])
