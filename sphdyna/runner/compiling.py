"""What a run says while numba compiles, so that a first run never sits silent.

numba announces each kernel it compiles (not one it loads from the cache) as a
"numba:compile" event. The first of a run's is announced at once, with what to do about it
(`sphdyna warm`), and then one line every few seconds with the count so far and the kernel
being compiled. A run on a warm cache compiles nothing and says nothing.
"""
from __future__ import annotations

import time as _time

from numba.core import event

FIRST = ("compiling kernels (the first run of this kind of scene on this install; "
         "`sphdyna warm` compiles every kind ahead, `make install` runs it) ...")


class CompileNotes(event.Listener):
    """Register with ``with CompileNotes(say):``; ``say`` may be replaced while it is on
    (the run's log takes over from stderr once it exists)."""

    def __init__(self, say, every=5.0):
        self.say = say
        self.every = every
        self.count = 0
        self._t0 = self._last = None

    def on_start(self, ev):
        now = _time.perf_counter()
        if self._t0 is None:
            self._t0 = self._last = now
            self.say(FIRST)
        elif now - self._last >= self.every:
            self._last = now
            py = ev.data["dispatcher"].py_func
            self.say(f"compiling kernels: {self.count} done in {now - self._t0:.0f} s, now "
                     f"{py.__module__.rsplit('.', 1)[-1]}.{py.__name__}")

    def on_end(self, ev):
        self.count += 1

    @property
    def seconds(self):
        return 0.0 if self._t0 is None else _time.perf_counter() - self._t0

    def __enter__(self):
        event.register("numba:compile", self)
        return self

    def __exit__(self, *exc):
        event.unregister("numba:compile", self)
        return False
