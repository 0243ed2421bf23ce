"""Compiling ahead: a first run's kernels compiled by two processes instead of one.

A fresh install compiles every kernel a run calls, one after another, at its first call
(numba's cache then keeps them for later runs). Compiling holds one core; the machine has
more. So when a run finds the cache cold it starts this module as a helper process, which
compiles the kernels a typical run of the scene's kind (dimension; fluid, solid or with rigid
bodies) calls, from the last the run
will need to the first, while the run compiles from the first. Both write the same cache;
numba reads a kernel's cache index when the kernel is first called, so each side takes what
the other has finished instead of compiling it again, and they meet in the middle.

The list (ahead.json beside this file) is, for each kind, the kernels and argument types the
first cycles of one deck of that kind compiled, in order (bench/ahead_list.py), recorded with
``python -m bench.ahead_list``; tests/test_ahead.py checks that the engine still
calls every entry with the types listed. An entry that does not match what a deck calls only
costs the helper's time: the run compiles what it needs itself, as without the helper.
"""
from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys

import numpy as np

LIST = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ahead.json")
#: set to 0 to compile in the run's own process only
ENV = "SPHDYNA_COMPILE_AHEAD"
_helpers = []   # the running helpers, kept so that none is collected while it works


# ---- types as JSON ---------------------------------------------------------------------
def encode(t):
    """A numba argument type as JSON, or None for a kind the list does not hold."""
    from numba.core import types
    if isinstance(t, types.Literal):
        return None   # a constant in a caller's call: compiled with (and cached in) the caller
    if isinstance(t, types.Array):
        return {"array": t.dtype.name, "ndim": t.ndim, "layout": t.layout,
                "mutable": t.mutable}
    if isinstance(t, (types.Integer, types.Float, types.Boolean)):
        return "bool" if isinstance(t, types.Boolean) else t.name
    return None


def decode(d):
    import numba
    from numba.core import types
    if isinstance(d, dict):
        return types.Array(numba.from_dtype(np.dtype(d["array"])), d["ndim"], d["layout"],
                           readonly=not d["mutable"])
    return numba.from_dtype(np.dtype(d))


def resolve(module, qualname, dim):
    """The dispatcher an entry names (the neighbour-list passes are made per dimension)."""
    mod = importlib.import_module(module)
    if qualname.startswith("_passes.<locals>."):
        count_pass, fill_pass = mod._passes(dim)
        return {"count_pass": count_pass, "fill_pass": fill_pass}[qualname.rsplit(".", 1)[1]]
    obj = mod
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


def kind(cfg, st):
    """The list a scene takes: its dimension, and whether it has solids, rigid bodies or
    deformable finite elements (each brings kernels of its own)."""
    return (f"{cfg.dim}" + ("-solid" if st.solid is not None else "")
            + ("-rigid" if st.structures is not None else "")
            + ("-fe" if getattr(st, "fe", None) is not None else ""))


def _lists():
    try:
        with open(LIST) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def entries(kind):
    """The list of ``kind``; a kind no deck recorded (a 3D solid with rigid bodies) takes
    the lists of the recorded kinds of its dimension whose parts it has, in turn."""
    lists = _lists()
    kind = str(kind)
    if kind in lists:
        return lists[kind]
    have = set(kind.split("-"))
    out = []
    for k, rows in lists.items():
        if k != kind and set(k.split("-")) <= have:
            out += [r for r in rows if r not in out]
    return out


def every_entry():
    """(dim, entry) of every kind's list, each entry once per dimension."""
    seen, out = set(), []
    for k, rows in _lists().items():
        dim = int(k[0])
        for r in rows:
            key = (dim, json.dumps(r))
            if key not in seen:
                seen.add(key)
                out.append((dim, r))
    return out


# ---- the helper ------------------------------------------------------------------------
def _compile(rows, say=None):
    """Compile (or load from the cache) each (dim, entry) of ``rows`` in turn; a failing
    entry is skipped (a stale one: a run compiles what it needs itself). ``say(i, n,
    name)`` after each; returns the count compiled or loaded."""
    done = 0
    for i, (dim, (module, qualname, args)) in enumerate(rows):
        try:
            resolve(module, qualname, dim).compile(tuple(decode(a) for a in args))
            done += 1
        except Exception:
            pass
        if say is not None:
            say(i + 1, len(rows), f"{module.rsplit('.', 1)[-1]}.{qualname.rsplit('.', 1)[-1]}")
    return done


def compile_all(kind):
    """Compile the list of ``kind`` from its end."""
    dim = int(str(kind)[0])
    return _compile([(dim, e) for e in reversed(entries(kind))])


def start(kind):
    """Start the helper for a run of this ``kind`` (a cold cache); returns it, or None where
    there is no list for it, the user switched it off, or the process cannot start."""
    if os.environ.get(ENV, "1") == "0" or not entries(kind):
        return None
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    try:
        proc = subprocess.Popen([sys.executable, "-m", "sphdyna.engine.ahead", str(kind)],
                                env=env, stdin=subprocess.DEVNULL,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return None
    _helpers.append(proc)
    return proc


def compile_share(k, jobs, say=None):
    """``sphdyna warm``'s worker ``k`` of ``jobs``: compile every entry of all the lists,
    starting a k-th of the way along and going round. numba looks in the cache before it
    compiles, so each worker loads what the others have finished and the compile is shared
    out without any further coordination."""
    rows = every_entry()
    first = k * len(rows) // max(jobs, 1)
    return _compile(rows[first:] + rows[:first], say)


def _say(k, n, name):
    print(f"{k} {n} {name}", flush=True)


if __name__ == "__main__":
    if sys.argv[1] == "--share":
        compile_share(int(sys.argv[2]), int(sys.argv[3]), _say)
    else:
        compile_all(sys.argv[1])
