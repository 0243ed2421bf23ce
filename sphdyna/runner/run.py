"""One run: set up -> cycles -> finish, with its outputs (outputs.py) on schedule."""
from __future__ import annotations

import os
import sys
import time as _time

import numba

from ..engine.errors import RunError
from ..engine.kernels import NAMES as KERNEL_NAMES
from ..engine.loop import Simulation
from ..io.vtu import clear_run_files
from .log import Log
from .outputs import Outputs
from .restart import Interrupted, StopSignals, restart_path
from .watch import EnergyWatch

#: below this many particles a run takes one thread whatever it was given: the fixed cost of
#: waking the workers for each parallel loop of a cycle (about 1 ms a cycle on 2 threads with
#: the passive OpenMP wait policy) outweighs the halved work (python -m bench.threads;
#: docs/performance.md)
SERIAL_BELOW = 4000


def run(cfg, st, out_dir, stem, log: Log, end_time=None, record=None, requests=None,
        resume=None, formats=("vtu",)):
    """The run; ``resume``: a checkpoint (restart.load_restart) to continue from instead of
    the scene's start, with its states, statistics and histories kept as they were then;
    ``formats``: the state files, "vtu" (+ PVD) and/or "d3plot"."""
    if resume is not None:
        cfg, st = resume["sim"].cfg, resume["sim"].st
    if end_time is not None:
        cfg.time.endtim = float(end_time)
    if record is not None:
        record.data["end_time"] = cfg.time.endtim
    if cfg.time.endtim <= 0 and cfg.time.endcyc <= 0:
        raise RunError("nothing to run: ENDTIM and ENDCYC of *CONTROL_TERMINATION are both 0")
    os.makedirs(out_dir, exist_ok=True)
    if resume is None:
        clear_run_files(out_dir, stem, keep=(f"{stem}.log",))
    _prepare_threads(cfg, st, log, record)
    t_wall = _time.perf_counter()
    sim = resume["sim"] if resume is not None else Simulation(cfg, st)
    _log_bodies(st, log)
    out = Outputs(sim, out_dir, stem, log, record=record, requests=requests, resume=resume,
                  formats=formats)
    _log_parts(cfg, st, log)
    if resume is not None:
        _log_resume(sim, out, resume, log)
    watch = EnergyWatch(out.report, cfg, log)
    try:
        with StopSignals() as stop:
            if resume is None:
                out.start()
            first = _cycles(sim, out, stop, log, t_wall, watch)
    except RunError as exc:
        raise RunError(f"{exc}; the {out.states} state(s) written before are "
                       f"{'listed in ' if out.vtu else 'in '}{out.where}") from None
    except KeyboardInterrupt as exc:
        raise Interrupted(getattr(exc, "signal_name", "SIGINT"), out.where,
                          out.states) from None
    finally:
        out.close()
        if record is not None:
            record.data["energy_watch"] = watch.summary()
    out.finish()
    _log_done(sim, out, log, record, t_wall, first)
    return sim, out.series


def _cycles(sim, out, stop, log, t_wall, watch):
    """The time loop; returns (wall time, cycle) after the first cycle (None: no cycle).
    As LS-DYNA: the step is never shortened for output or for the end time, and the run
    ends at the first cycle at or past ENDTIM, or at ENDENG. The energy watch reads the
    ratio before anything of the cycle is written: a state past its bound is never written."""
    cfg, s = sim.cfg, out.schedule
    end = cfg.time.endtim if cfg.time.endtim > 0 else float("inf")
    dump = cfg.out.dump_cycles
    first = None
    while sim.t < end and (cfg.time.endcyc <= 0 or sim.cycle < cfg.time.endcyc):
        dt = sim.stable_dt()
        if not (dt > 0) or dt != dt:
            raise RunError(f"time step {dt} is not positive at t={sim.t:.6g}")
        if s["dt_first"] is None:
            s["dt_first"] = dt
        elif cfg.time.dtmin > 0 and dt < cfg.time.dtmin * s["dt_first"]:
            raise RunError(f"the time step {dt:.3g} fell below DTMIN x the first step "
                           f"({cfg.time.dtmin:g} x {s['dt_first']:.3g}) at t={sim.t:.6g} "
                           "(*CONTROL_TERMINATION DTMIN)")
        sim.step(dt)
        if first is None:
            # the first cycle compiles what was not cached: the speed line leaves it
            first = (_time.perf_counter(), sim.cycle)
        slack = 1e-9 * dt
        done = sim.t >= end - slack or (cfg.time.endcyc > 0 and sim.cycle >= cfg.time.endcyc)
        while sim.deactivated:
            log.warn(sim.deactivated.pop(0))
        if done or watch.due(sim.cycle) or out.due(sim.t):
            ended = watch.check(sim)
            if ended is not None:
                log.info(ended)
                done = True
        if done or out.due(sim.t):
            out.write(final=done)
        # as LS-DYNA's dump at normal termination: a finished run (its end time, ENDCYC or
        # ENDENG) and a stopped one can always go on to a later end time with --restart
        if done and not stop.name:
            _end_checkpoint(out, log)
        elif stop.name or (dump > 0 and sim.cycle % dump == 0):
            out.checkpoint()
        if stop.name:
            raise Interrupted(stop.name)
        if done:
            break
        log.progress(sim.t, end, sim.cycle, sim.dt, _time.perf_counter() - t_wall)
    return first


def _end_checkpoint(out, log):
    """The checkpoint of a finished run. A scene that cannot be pickled (a user function
    that is not importable) ends normally all the same, with a warning: its states are
    written, only --restart cannot extend it."""
    import pickle
    try:
        out.checkpoint()
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        log.warn(f"no checkpoint at the end ({type(exc).__name__}: {exc}): the run is "
                 "complete, but --restart cannot extend it")


def kernels_cached(st) -> bool:
    """Whether the pair pass this scene runs is in the kernel cache already (numba names a
    cache index <module>.<function>-<line>.py<version>.nbi)."""
    import glob
    from ..engine import forces, solid
    fn = solid.stress_pass if st.solid is not None else forces.pair_pass
    py = fn.py_func
    name = (f"{py.__module__.rsplit('.', 1)[-1]}.{py.__name__}-"
            f"{py.__code__.co_firstlineno}.py{sys.version_info[0]}{sys.version_info[1]}.nbi")
    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    return bool(cache) and bool(glob.glob(os.path.join(cache, "*", name)))


def _prepare_threads(cfg, st, log, record):
    """The compile helper on a cold cache, and one thread for a small scene."""
    if not kernels_cached(st):
        from ..engine import ahead
        if ahead.start(ahead.kind(cfg, st)) is not None:
            log.info("a second process compiles this kind of scene's kernels beside this one")
    if numba.get_num_threads() > 1 and st.n < SERIAL_BELOW:
        log.info(f"{st.n} particles: one thread (below {SERIAL_BELOW:,} particles waking a "
                 "second one for each of a cycle's parallel loops costs more than it saves; "
                 "docs/performance.md)")
        numba.set_num_threads(1)
    if record is not None:
        record.data["threads_used"] = numba.get_num_threads()


def _log_bodies(st, log):
    if st.fe_contact is not None:
        for c in st.fe_contact.contacts:
            log.info(f"contact {c.cid} {c.name!r}: {int(c.slave.sum())} particles against "
                     f"{c.segs.size} segments of deformable parts")
    struct = st.structures
    if struct is not None:
        for b in struct.bodies:
            log.info(f"rigid part {b.pid} {b.title!r}: mass {b.mass:.6g}, "
                     + ("fixed" if b.fixed and not b.motions else
                        f"{len(b.motions)} prescribed motion(s)" if b.motions else "free"))
        for c in struct.contacts:
            log.info(f"contact {c.cid} {c.name!r}: {int(c.slave.sum())} particles against "
                     f"{c.segs.size} segments")


def _log_parts(cfg, st, log):
    for part in cfg.parts:
        log.info(f"part {part.pid} {part.title!r}: {part.count} particles, h0={part.h0:.6g}")
    log.info(f"{cfg.dim}D, {st.n} particles, kernel {cfg.terms.kern} "
             f"({KERNEL_NAMES.get(cfg.terms.kern, '?')}), end time {cfg.time.endtim:g}")


def _log_resume(sim, out, resume, log):
    log.info(f"restart from {restart_path(out.out_dir, out.stem)}: t={sim.t:.6g}, cycle "
             f"{sim.cycle}, {out.states} states kept")
    if resume.get("threads") != numba.get_num_threads():
        log.warn(f"the checkpoint was written by a run on {resume.get('threads')} "
                 f"thread(s), this one has {numba.get_num_threads()}: sums are taken in "
                 "another order, so the states differ from an uninterrupted run in the "
                 "last digits (use --ncpu for the same)")


def _log_done(sim, out, log, record, t_wall, first):
    now = _time.perf_counter()
    wall = now - t_wall
    speed = ""
    if first is not None and sim.cycle > first[1]:
        rate = sim.st.n * (sim.cycle - first[1]) / max(now - first[0], 1e-9)
        speed = (f" ({rate:.3g} particle-cycles/s after the first cycle, which took "
                 f"{first[0] - t_wall:.2f} s with the set-up)")
        if record is not None:
            record.data["particle_cycles_per_s"] = rate
    if record is not None:
        record.data["engine_s"] = round(wall, 3)   # the run without the deck reading
    log.info(f"done: t={sim.t:.6g}, {sim.cycle} cycles, {out.states} states, "
             f"{wall:.2f} s{speed}")
