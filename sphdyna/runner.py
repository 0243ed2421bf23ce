"""A run: engine cycles, with states, statistics and the log written on schedule."""
from __future__ import annotations

import os
import sys
import time as _time

from .engine.errors import RunError
from .engine.loop import Simulation
from .io.glstat import GlstatCsv
from .io.vtu import PvdSeries


class Log:
    """A progress bar on a terminal, one line per state otherwise; warnings always."""

    def __init__(self, stream=None, quiet=False):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.quiet = quiet
        self._bar = False

    def info(self, msg):
        if self.quiet:
            return
        self._clear()
        print(msg, file=self.stream, flush=True)

    def warn(self, msg):
        self._clear()
        print(f"warning: {msg}", file=self.stream, flush=True)

    def progress(self, t, end, cycle, dt, elapsed):
        if self.quiet or not self.tty:
            return
        frac = min(1.0, t / end) if end > 0 else 0.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        width = 30
        bar = "#" * int(frac * width)
        self.stream.write(f"\r[{bar:<{width}}] t={t:.4g} cycle {cycle} dt={dt:.3g} "
                          f"ETA {eta:6.1f}s ")
        self.stream.flush()
        self._bar = True

    def _clear(self):
        if self._bar:
            self.stream.write("\r\033[K")
            self._bar = False


def run(cfg, st, out_dir, stem, log: Log, end_time=None):
    if end_time is not None:
        cfg.endtim = float(end_time)
    if cfg.endtim <= 0 and cfg.endcyc <= 0:
        raise RunError("nothing to run: ENDTIM and ENDCYC of *CONTROL_TERMINATION are both 0")
    os.makedirs(out_dir, exist_ok=True)
    series = PvdSeries(out_dir, stem)
    glstat = GlstatCsv(os.path.join(out_dir, f"{stem}_glstat.csv"))
    t_wall = _time.perf_counter()
    sim = Simulation(cfg, st)
    for part in cfg.parts:
        log.info(f"part {part.pid} {part.title!r}: {part.count} particles, h0={part.h0:.6g}")
    log.info(f"{cfg.dim}D, {st.n} particles, kernel {cfg.kern}, end time {cfg.endtim:g}")
    end = cfg.endtim if cfg.endtim > 0 else float("inf")
    out_dt = cfg.out_dt if cfg.out_dt > 0 else (end if end < float("inf") else 0.0)
    gl_dt = cfg.glstat_dt if cfg.glstat_dt > 0 else out_dt
    next_out = out_dt if out_dt > 0 else float("inf")
    next_gl = gl_dt if gl_dt > 0 else float("inf")
    states = 0

    def write_state():
        nonlocal states
        name = series.add(sim.t, st.x, sim.point_data())
        states += 1
        for w in sim.starvation():
            log.warn(w)
        dmin, d0, paired, warnings = sim.pairing()
        log.info(f"state {states - 1}: t={sim.t:.6g} cycle {sim.cycle} dt={sim.dt:.3g} "
                 f"-> {name} (min pair distance {dmin:.3g}, initially {d0:.3g}; "
                 f"paired {100 * paired:.1f} %)")
        for w in warnings:
            log.warn(w)

    try:
        glstat.write(sim.glstat())
        write_state()
        eps = 1e-9 * (end if end < float("inf") else 1.0)
        while sim.t < end - eps and (cfg.endcyc <= 0 or sim.cycle < cfg.endcyc):
            dt = sim.stable_dt()
            if not (dt > 0) or dt != dt:
                raise RunError(f"time step {dt} is not positive at t={sim.t:.6g}")
            # land exactly on the next output time, so states sit where the deck asks
            nxt = min(end, next_out, next_gl)
            if sim.t + dt > nxt:
                dt = nxt - sim.t
            elif sim.t + 1.5 * dt > nxt:
                dt = 0.5 * (nxt - sim.t)  # two even steps rather than one full and a sliver
            if sim.cycle == 0:
                dt_first = dt
            elif cfg.dtmin > 0 and dt < cfg.dtmin * dt_first:
                raise RunError(f"the time step {dt:.3g} fell below DTMIN x the first step "
                               f"({cfg.dtmin:g} x {dt_first:.3g}) at t={sim.t:.6g} "
                               "(*CONTROL_TERMINATION DTMIN)")
            sim.step(dt)
            done = sim.t >= end - eps or (cfg.endcyc > 0 and sim.cycle >= cfg.endcyc)
            if sim.t >= next_gl - eps or done:
                glstat.write(sim.glstat())
                while next_gl <= sim.t + eps:
                    next_gl += gl_dt
            if sim.t >= next_out - eps or done:
                write_state()
                while next_out <= sim.t + eps:
                    next_out += out_dt
            log.progress(sim.t, end, sim.cycle, sim.dt, _time.perf_counter() - t_wall)
    finally:
        glstat.close()
    wall = _time.perf_counter() - t_wall
    log.info(f"done: t={sim.t:.6g}, {sim.cycle} cycles, {states} states, {wall:.2f} s "
             f"({st.n * sim.cycle / max(wall, 1e-9):.3g} particle-cycles/s)")
    return sim, series
