"""`sphdyna warm`: every kind of scene's kernels compiled into the cache before a first run.

A first run of a kind of scene (2D or 3D; fluid, solid, rigid bodies, finite elements)
otherwise spends 30-75 s compiling before its first cycle. `make install` runs this once,
and a plain `pip install` user runs `sphdyna warm`. It compiles the lists of
sphdyna/engine/ahead.json in ``jobs`` processes, each going through all of them from its
own starting point (numba looks in the cache before it compiles, so each loads what the
others finished), and then leaves a marker in the cache folder so that a second call
returns at once. The cache folder is the package's, keyed by a digest of its sources
(sphdyna/__init__.py), so an update of the sources starts a cold folder and a stale marker
is never found.
"""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
import threading
import time as _time

from ..engine import ahead
from ..engine.errors import RunError

MARK = "warm.json"


def _mark_path():
    return os.path.join(os.environ.get("NUMBA_CACHE_DIR", ""), MARK)


def _list_digest():
    try:
        with open(ahead.LIST, "rb") as f:
            return hashlib.sha1(f.read()).hexdigest()
    except OSError:
        return ""


def is_warm() -> bool:
    """Whether `warm` finished in this cache folder for this kernel list."""
    try:
        with open(_mark_path()) as f:
            return json.load(f).get("list") == _list_digest()
    except (OSError, ValueError, AttributeError):
        return False


def default_jobs():
    return max(1, min(os.cpu_count() or 1, 4))


def warm(jobs=None, say=print, force=False):
    """Compile every list into the cache; returns (entries, seconds), (0, 0.0) when the
    cache was warm already. ``say`` gets a progress line every few seconds."""
    if not force and is_warm():
        return 0, 0.0
    if not os.environ.get("NUMBA_CACHE_DIR"):
        raise RunError("no kernel cache folder (NUMBA_CACHE_DIR): nothing to warm")
    jobs = jobs or default_jobs()
    n = len(ahead.every_entry())
    t0 = _time.perf_counter()
    done = [0] * jobs
    now = [""] * jobs
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    errs = [tempfile.TemporaryFile("w+") for _ in range(jobs)]   # a pipe could fill
    procs = [subprocess.Popen([sys.executable, "-m", "sphdyna.engine.ahead", "--share",
                               str(k), str(jobs)], env=env, stdin=subprocess.DEVNULL,
                              stdout=subprocess.PIPE, stderr=errs[k], text=True)
             for k in range(jobs)]
    readers = [threading.Thread(target=_follow, args=(p, k, done, now), daemon=True)
               for k, p in enumerate(procs)]
    for r in readers:
        r.start()
    _report(procs, done, now, n, t0, say)
    for r in readers:
        r.join()
    failed = [k for k, p in enumerate(procs) if p.returncode != 0]
    if failed:
        errs[failed[0]].seek(0)
        err = errs[failed[0]].read().strip().splitlines()
        raise RunError(f"compiling the kernels failed (exit {procs[failed[0]].returncode}): "
                       + (err[-1] if err else "no message"))
    with open(_mark_path(), "w") as f:
        json.dump({"list": _list_digest(), "entries": n, "jobs": jobs,
                   "seconds": round(_time.perf_counter() - t0, 1)}, f)
    return n, _time.perf_counter() - t0


def _follow(proc, k, done, now):
    for line in proc.stdout:
        parts = line.split()
        if len(parts) == 3:
            done[k], now[k] = int(parts[0]), parts[2]
    proc.wait()


def _report(procs, done, now, n, t0, say, every=5.0):
    """A line every ``every`` seconds while the workers run: how many entries are done
    (the workers' shares until they meet) and what each is on."""
    last = _time.perf_counter()
    while any(p.poll() is None for p in procs):
        _time.sleep(0.2)
        if _time.perf_counter() - last >= every:
            last = _time.perf_counter()
            say(f"compiling kernels: {min(n, sum(done))}/{n} "
                f"({last - t0:.0f} s; now {', '.join(x for x in now if x) or '...'})")
