"""A run: engine cycles, with states, statistics and the log written on schedule."""
from __future__ import annotations

import math
import os
import re
import sys
import time as _time

from .engine.errors import RunError
from .engine.kernels import NAMES as KERNEL_NAMES
from .engine.loop import Simulation
from .io.glstat import GlstatCsv, TableCsv
from .io.histories import MATSUM, NODOUT, PROBES, RWFORC, matsum, probe_rows, rwforc_rows
from .io.vtu import PvdSeries, clear_run_files


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during a run; ``pvd`` lists the states written so far."""

    def __init__(self, signal_name="SIGINT", pvd=None, states=0):
        super().__init__(signal_name)
        self.signal_name = signal_name
        self.pvd = pvd
        self.states = states


STAMP = re.compile(r"^\[ *\d+\.\d\d s\] ")


def log_lines(text):
    """The lines of a log read off stderr, each without its elapsed-time stamp."""
    return [STAMP.sub("", ln, count=1) for ln in text.splitlines()]


class Log:
    """A progress bar on a terminal, one line per state otherwise; warnings always.

    A closed stream (``sphdyna run ... 2>&1 | head``) silences the log; the run goes on.
    ``file``: the whole log is also written there, every line with its wall-clock time."""

    def __init__(self, stream=None, quiet=False, file=None, append=False):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.quiet = quiet
        self._bar = False
        self._t0 = _time.perf_counter()
        self.file = open(file, "a" if append else "w") if file else None
        self.warnings: list[str] = []

    def _keep(self, line):
        if self.file is not None:
            self.file.write(f"{_time.strftime('%Y-%m-%d %H:%M:%S')} "
                            f"{_time.perf_counter() - self._t0:9.2f}s  {line}\n")
            self.file.flush()

    def close(self):
        if self.file is not None:
            self.file.close()
            self.file = None

    def _write(self, text, flush=True):
        try:
            self.stream.write(text)
            if flush:
                self.stream.flush()
        except (BrokenPipeError, ValueError, OSError):
            # the reader went away (`| head`): keep running, write nowhere. The descriptor
            # itself is pointed at /dev/null, so nothing buffered fails at exit either.
            null = open(os.devnull, "w")
            try:
                os.dup2(null.fileno(), self.stream.fileno())
            except (OSError, ValueError, AttributeError):
                pass
            self.stream = null
            self.tty = False

    def _stamp(self, line):
        """Off a terminal (a batch job's log, a pipe) each line carries the seconds since
        the run began, as the log file does; a terminal has the progress bar instead."""
        if self.tty:
            return line
        return f"[{_time.perf_counter() - self._t0:8.2f} s] {line}"

    def info(self, msg):
        self._keep(msg)
        if self.quiet:
            return
        self._clear()
        self._write(self._stamp(msg) + "\n")

    def warn(self, msg):
        self._keep(f"warning: {msg}")
        self.warnings.append(msg)
        self._clear()
        self._write(self._stamp(f"warning: {msg}") + "\n")

    def progress(self, t, end, cycle, dt, elapsed):
        if self.quiet or not self.tty:
            return
        frac = min(1.0, t / end) if end > 0 and math.isfinite(end) else 0.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        width = 30
        bar = "#" * int(frac * width)
        self._write(f"\r[{bar:<{width}}] t={t:.4g} cycle {cycle} dt={dt:.3g} "
                    f"ETA {eta:6.1f}s ")
        self._bar = True

    def _clear(self):
        if self._bar:
            self._bar = False
            self._write("\r\033[K", flush=False)


class RunRecord:
    """DIR/<stem>_run.json: how a results folder was made (sphdyna's d3hsp in spirit)."""

    def __init__(self, out_dir, stem, deck, overrides, threads, scene, cfg, st):
        import hashlib
        import importlib.metadata
        self.path = os.path.join(out_dir, f"{stem}_run.json")
        with open(deck, "rb") as fh:
            digest = hashlib.sha256(fh.read()).hexdigest()
        try:
            version = importlib.metadata.version("sphdyna")
        except importlib.metadata.PackageNotFoundError:
            version = "unknown"
        self.data = {
            "sphdyna": version, "deck": os.path.abspath(deck), "deck_sha256": digest,
            "overrides": dict(overrides), "parameters": dict(scene.parameters),
            "threads": threads, "started": _time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "dimension": cfg.dim, "particles": int(st.n),
            "parts": [dict(pid=p.pid, title=p.title, particles=p.count, mass=p.mass,
                           h0=p.h0, cslh=p.cslh, hmin=p.hmin, hmax=p.hmax,
                           solid=p.solid) for p in cfg.parts],
            "physics": {"pass": "solid" if st.solid is not None else "fluid",
                        "kernel": cfg.kern, "kernel_name": KERNEL_NAMES.get(cfg.kern, "?"),
                        "deriv": cfg.deriv,
                        "bulk_viscosity": {"Q1": cfg.beta, "Q2": cfg.alpha},
                        "artificial_stress": cfg.artificial_stress,
                        "energy_equation": cfg.with_energy, "walls": int(cfg.plane_p.shape[0]),
                        "body_loads": len(cfg.body_loads)},
            "end_time": cfg.endtim,
        }
        self._t0 = _time.perf_counter()

    def progress(self, sim, states):
        self.data.update(time=sim.t, cycles=sim.cycle, states=states)

    def finish(self, exc, log):
        """Write the record with the run's outcome (exc None: success), atomically."""
        import json
        if exc is None:
            status, message = 0, "normal termination"
        elif isinstance(exc, Interrupted):
            status = 143 if exc.signal_name == "SIGTERM" else 130
            message = f"{exc.signal_name.lower()}: interrupted"
        elif isinstance(exc, RunError):
            status, message = 3, str(exc)
        else:
            status, message = (2 if type(exc).__name__ in ("InputError", "InputErrors")
                               else 1), f"{type(exc).__name__}: {exc}"
        self.data.update(exit_status=status, message=message, warnings=list(log.warnings),
                         wall_s=round(_time.perf_counter() - self._t0, 3))
        if exc is not None:
            log._keep(f"error: {message}")
        log.close()
        tmp = self.path + ".part"
        try:
            with open(tmp, "w") as fh:
                json.dump(self.data, fh, indent=1, default=float)
            os.replace(tmp, self.path)
        except OSError:
            pass  # the folder is gone or full: the exit status says what happened


def _next_time(t, interval):
    """The first multiple of ``interval`` after ``t`` (an output time LS-DYNA would reach
    next: a state is written at the first cycle at or past it, never more than one a cycle)."""
    return (math.floor(t / interval + 1e-9) + 1) * interval


def kernels_cached(st) -> bool:
    """Whether the pair pass this scene runs is in the kernel cache already (numba names a
    cache index <module>.<function>-<line>.py<version>.nbi)."""
    import glob
    from .engine import forces, solid
    fn = solid.stress_pass if st.solid is not None else forces.pair_pass
    py = fn.py_func
    name = (f"{py.__module__.rsplit('.', 1)[-1]}.{py.__name__}-"
            f"{py.__code__.co_firstlineno}.py{sys.version_info[0]}{sys.version_info[1]}.nbi")
    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    return bool(cache) and bool(glob.glob(os.path.join(cache, "*", name)))


RESTART_VERSION = 3

#: below this many particles a run takes one thread whatever it was given: the fixed cost of
#: waking the workers for each parallel loop of a cycle (about 1 ms a cycle on 2 threads with
#: the passive OpenMP wait policy) outweighs the halved work (python -m bench.threads;
#: docs/performance.md)
SERIAL_BELOW = 4000


def restart_path(out_dir, stem):
    return os.path.join(out_dir, f"{stem}.restart")


def load_restart(out_dir, stem):
    """The checkpoint a run of ``stem`` left in ``out_dir`` (RunError when there is none
    or it is not one of this version's)."""
    import pickle
    path = restart_path(out_dir, stem)
    if not os.path.exists(path):
        raise RunError(f"no checkpoint to restart from: {path} does not exist (a run writes "
                       "it at *DATABASE_BINARY_D3DUMP / _RUNRSF cycles, at its end and when "
                       "it is stopped)")
    try:
        with open(path, "rb") as fh:
            ckpt = pickle.load(fh)
    except Exception as exc:  # a truncated or foreign file
        raise RunError(f"{path} is not a readable checkpoint ({type(exc).__name__})") from None
    if not isinstance(ckpt, dict) or ckpt.get("version") != RESTART_VERSION:
        raise RunError(f"{path} was written by another version of sphdyna; run the deck "
                       "again from the start")
    return ckpt


class _Stop:
    """SIGINT / SIGTERM during the cycles: the run stops at the end of the cycle, writes a
    checkpoint and raises Interrupted; a second signal stops it at once."""

    def __init__(self):
        self.name = None
        self._old = {}

    def __enter__(self):
        import signal
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:   # not the main thread: signals stay as they are
                pass
        return self

    def _handler(self, signum, frame):
        import signal
        name = "SIGTERM" if signum == signal.SIGTERM else "SIGINT"
        if self.name is not None:
            raise Interrupted(name)
        self.name = name

    def __exit__(self, *exc):
        import signal
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False


def run(cfg, st, out_dir, stem, log: Log, end_time=None, record=None, requests=None,
        resume=None, formats=("vtu",)):
    """The run; ``resume``: a checkpoint (load_restart) to continue from instead of the
    scene's start, with its states, statistics and histories kept as they were then;
    ``formats``: the state files, "vtu" (+ PVD) and/or "d3plot"."""
    if resume is not None:
        sim = resume["sim"]
        cfg, st = sim.cfg, sim.st
    if end_time is not None:
        cfg.endtim = float(end_time)
    if record is not None:
        record.data["end_time"] = cfg.endtim
    if cfg.endtim <= 0 and cfg.endcyc <= 0:
        raise RunError("nothing to run: ENDTIM and ENDCYC of *CONTROL_TERMINATION are both 0")
    os.makedirs(out_dir, exist_ok=True)
    sizes = resume["sizes"] if resume is not None else {}

    def table(name, columns):
        path = os.path.join(out_dir, f"{stem}_{name}.csv")
        return TableCsv(path, columns, resume_at=sizes.get(path))

    if resume is None:
        clear_run_files(out_dir, stem, keep=(f"{stem}.log",))
    vtu = "vtu" in formats
    series = PvdSeries(out_dir, stem, entries=resume["entries"] if resume else None,
                       titles=[(p.pid, p.title) for p in cfg.parts])
    glstat_path = os.path.join(out_dir, f"{stem}_glstat.csv")
    glstat = GlstatCsv(glstat_path,
                       extra=(("plastic_work", "strain_energy") if st.solid is not None
                              else ())
                       + (("rigid_kinetic_energy",) if st.structures is not None else ()),
                       resume_at=sizes.get(glstat_path))
    if not kernels_cached(st):
        from .engine import ahead
        helper = ahead.start(ahead.kind(cfg, st))
        log.info("compiling kernels (the first run of this install only; later runs start "
                 "at once" + ("; a second process compiles beside this one" if helper else "")
                 + ") ...")
    import numba
    if numba.get_num_threads() > 1 and st.n < SERIAL_BELOW:
        log.info(f"{st.n} particles: one thread (below {SERIAL_BELOW:,} particles waking a "
                 "second one for each of a cycle's parallel loops costs more than it saves; "
                 "docs/performance.md)")
        numba.set_num_threads(1)
    if record is not None:
        record.data["threads_used"] = numba.get_num_threads()
    t_wall = _time.perf_counter()
    if resume is None:
        sim = Simulation(cfg, st)
    struct = st.structures
    if struct is not None:
        surfaces = PvdSeries(out_dir, f"{stem}_surfaces",
                             entries=resume["surface_entries"] if resume else None,
                             titles=[(b.pid, b.title) for b in struct.bodies])
        rc_dt = cfg.rcforc_dt if cfg.rcforc_dt > 0 else cfg.glstat_dt
        rb_dt = cfg.rbdout_dt if cfg.rbdout_dt > 0 else cfg.glstat_dt
        rcforc = table("rcforc", ["time", "contact", "fx", "fy", "fz", "force", "impulse_x",
                                  "impulse_y", "impulse_z"])
        rbdout = table("rbdout", ["time", "part", "x", "y", "z", "dx", "dy", "dz", "vx", "vy",
                                  "vz", "wx", "wy", "wz", "fx", "fy", "fz"])
        histories = [(rcforc, rc_dt, struct.rcforc_rows), (rbdout, rb_dt, struct.rbdout_rows)]
        for b in struct.bodies:
            log.info(f"rigid part {b.pid} {b.title!r}: mass {b.mass:.6g}, "
                     + ("fixed" if b.fixed and not b.motions else
                        f"{len(b.motions)} prescribed motion(s)" if b.motions else "free"))
        for c in struct.contacts:
            log.info(f"contact {c.cid} {c.name!r}: {int(c.slave.sum())} particles against "
                     f"{c.segs.size} segments")
    else:
        histories = []
    # *DATABASE_NODOUT / _SPHOUT (for the *DATABASE_HISTORY_* ids) and _MATSUM
    if requests is not None and cfg.nodout_dt > 0 and (requests.node_sph.size
                                                      or requests.node_rigid.size):
        histories.append((table("nodout", NODOUT), cfg.nodout_dt,
                          lambda t: requests.nodout(sim)))
    if requests is not None and cfg.sphout_dt > 0 and requests.sph.size:
        histories.append((table("sphout", requests.sphout_columns(st)), cfg.sphout_dt,
                          lambda t: requests.sphout(sim)))
    if requests is not None and requests.probes.shape[0]:
        histories.append((table("probes", PROBES),
                          cfg.glstat_dt if cfg.glstat_dt > 0 else cfg.out_dt,
                          lambda t: probe_rows(sim, requests.probes)))
    if cfg.matsum_dt > 0:
        histories.append((table("matsum", MATSUM), cfg.matsum_dt,
                          lambda t: matsum(sim, cfg.parts)))
    if cfg.rwforc_dt > 0 and (cfg.wall_number > 0).any():
        if st.solid is None:
            histories.append((table("rwforc", RWFORC), cfg.rwforc_dt,
                              lambda t: rwforc_rows(sim, cfg)))
        else:
            log.warn("*DATABASE_RWFORC: the wall forces of a scene with strength materials "
                     "are not computed yet; no rwforc file is written")
    d3 = None
    if "d3plot" in formats:
        from .io.d3plot import D3plotSeries
        parts = [(p.pid, p.title) for p in cfg.parts] + \
            ([(b.pid, b.title) for b in struct.bodies] if struct is not None else [])
        shells = (struct.X0, struct.node_ids, struct.cells, struct.cell_part) \
            if struct is not None and struct.cells is not None else None
        d3 = D3plotSeries(out_dir, stem, st.x0, st.nid, st.part, parts, shells=shells,
                          states=resume.get("d3plot_states", 0) if resume else None)
    for part in cfg.parts:
        log.info(f"part {part.pid} {part.title!r}: {part.count} particles, h0={part.h0:.6g}")
    log.info(f"{cfg.dim}D, {st.n} particles, kernel {cfg.kern} "
             f"({KERNEL_NAMES.get(cfg.kern, '?')}), end time {cfg.endtim:g}")
    end = cfg.endtim if cfg.endtim > 0 else float("inf")
    out_dt = cfg.out_dt if cfg.out_dt > 0 else (end if end < float("inf") else 0.0)
    gl_dt = cfg.glstat_dt if cfg.glstat_dt > 0 else out_dt
    if resume is None:
        loop = dict(next_out=out_dt if out_dt > 0 else float("inf"),
                    next_gl=gl_dt if gl_dt > 0 else float("inf"),
                    next_hist=[0.0] * len(histories), states=0, dt_first=None)
    else:
        loop = dict(resume["loop"])
        loop["next_hist"] = list(loop["next_hist"])
        log.info(f"restart from {restart_path(out_dir, stem)}: t={sim.t:.6g}, cycle "
                 f"{sim.cycle}, {loop['states']} states kept")
        import numba
        if resume.get("threads") != numba.get_num_threads():
            log.warn(f"the checkpoint was written by a run on {resume.get('threads')} "
                     f"thread(s), this one has {numba.get_num_threads()}: sums are taken in "
                     "another order, so the states differ from an uninterrupted run in the "
                     "last digits (use --ncpu for the same)")
    next_hist = loop["next_hist"]

    def write_histories(force=False):
        for k, (tab, dt_k, rows) in enumerate(histories):
            if force or sim.t >= next_hist[k] - 1e-9 * max(sim.dt, 1e-300):
                tab.write_rows(rows(sim.t))
                next_hist[k] = _next_time(sim.t + 1e-9 * max(sim.dt, 1e-300), dt_k) \
                    if dt_k > 0 else float("inf")

    def write_state():
        data = sim.point_data()
        names = []
        if vtu:
            if struct is not None:
                surfaces.add(sim.t, struct.x[:, :cfg.dim] if cfg.dim == 2 else struct.x,
                             {"velocity": struct.vel[:, :cfg.dim]}, cells=struct.cells,
                             cell_data={"part_id": struct.cell_part})
            names.append(series.add(sim.t, st.x, data))
        if d3 is not None:
            row = sim.glstat()
            names.append(d3.add(sim.t, st.x, data, matsum(sim, cfg.parts),
                                (row["kinetic_energy"], row["internal_energy"],
                                 row["total_energy"]),
                                shell_x=struct.x if struct is not None else None,
                                shell_v=struct.vel if struct is not None else None))
        name = ", ".join(names)
        loop["states"] += 1
        if record is not None:
            record.progress(sim, loop["states"])
        for w in sim.starvation():
            log.warn(w)
        dmin, d0, paired, warnings = sim.pairing()
        per_part = ""
        if len(cfg.parts) > 1:
            per_part = ", by part " + ", ".join(
                f"{p.pid}: {d:.3g}" for p, d in zip(cfg.parts, sim.part_pair_distances()))
        log.info(f"state {loop['states'] - 1}: t={sim.t:.6g} cycle {sim.cycle} "
                 f"dt={sim.dt:.6g} -> {name} (min pair distance {dmin:.3g}{per_part}, "
                 f"initially {d0:.3g}; paired {100 * paired:.1f} %)")
        for w in warnings:
            log.warn(w)
        if record is not None:
            record.data["paired_percent"] = round(100 * paired, 3)

    def checkpoint():
        """Everything the run needs to go on, written whole (a .part file renamed)."""
        import pickle
        import numba
        ckpt = dict(version=RESTART_VERSION, sim=sim, loop=loop, entries=series.entries,
                    threads=numba.get_num_threads(),
                    surface_entries=surfaces.entries if struct is not None else None,
                    d3plot_states=d3.states if d3 is not None else 0,
                    sizes={glstat.path: glstat.size(),
                           **{tab.path: tab.size() for tab, _, _ in histories}})
        path = restart_path(out_dir, stem)
        with open(path + ".part", "wb") as fh:
            pickle.dump(ckpt, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(path + ".part", path)

    dump = cfg.dump_cycles
    t_first = None
    try:
        with _Stop() as stop:
            if resume is None:
                glstat.write(sim.glstat())
                write_histories(force=True)
                write_state()
            # As LS-DYNA: the step is never shortened for output or for the end time; a
            # state (or glstat row) is written at the first cycle at or past its time, with
            # that cycle's own time, and the run ends at the first cycle at or past ENDTIM.
            while sim.t < end and (cfg.endcyc <= 0 or sim.cycle < cfg.endcyc):
                dt = sim.stable_dt()
                if not (dt > 0) or dt != dt:
                    raise RunError(f"time step {dt} is not positive at t={sim.t:.6g}")
                if loop["dt_first"] is None:
                    loop["dt_first"] = dt
                elif cfg.dtmin > 0 and dt < cfg.dtmin * loop["dt_first"]:
                    raise RunError(f"the time step {dt:.3g} fell below DTMIN x the first step "
                                   f"({cfg.dtmin:g} x {loop['dt_first']:.3g}) at "
                                   f"t={sim.t:.6g} (*CONTROL_TERMINATION DTMIN)")
                sim.step(dt)
                if t_first is None:
                    # the first cycle compiles what was not cached: the speed line leaves it
                    t_first, c_first = _time.perf_counter(), sim.cycle
                slack = 1e-9 * dt  # accumulated rounding of t must not skip a state by a cycle
                done = sim.t >= end - slack or (cfg.endcyc > 0 and sim.cycle >= cfg.endcyc)
                if sim.t >= loop["next_gl"] - slack or done:
                    glstat.write(sim.glstat())
                    if gl_dt > 0:
                        loop["next_gl"] = _next_time(sim.t + slack, gl_dt)
                if histories:
                    write_histories(force=done)
                while sim.deactivated:
                    log.warn(sim.deactivated.pop(0))
                if sim.t >= loop["next_out"] - slack or done:
                    write_state()
                    if out_dt > 0:
                        loop["next_out"] = _next_time(sim.t + slack, out_dt)
                # a stopped run can always go on; a finished one when the deck asks for
                # dumps (a checkpoint holds the whole state: not in every results folder)
                if stop.name or (dump > 0 and (done or sim.cycle % dump == 0)):
                    checkpoint()
                if stop.name:
                    raise Interrupted(stop.name)
                if done:
                    break
                log.progress(sim.t, end, sim.cycle, sim.dt, _time.perf_counter() - t_wall)
    except RunError as exc:
        raise RunError(f"{exc}; the {loop['states']} state(s) written before are "
                       f"{'listed in ' + series.pvd_path if vtu else 'in ' + d3.path}") \
            from None
    except KeyboardInterrupt as exc:
        raise Interrupted(getattr(exc, "signal_name", "SIGINT"),
                          series.pvd_path if vtu else d3.path, loop["states"]) from None
    finally:
        glstat.close()
        for tab, _, _ in histories:
            tab.close()
    if vtu:
        series.finish()
        if struct is not None:
            surfaces.finish()
    now = _time.perf_counter()
    wall = now - t_wall
    speed = ""
    if t_first is not None and sim.cycle > c_first:
        rate = st.n * (sim.cycle - c_first) / max(now - t_first, 1e-9)
        speed = (f" ({rate:.3g} particle-cycles/s after the first cycle, which took "
                 f"{t_first - t_wall:.2f} s with the set-up)")
        if record is not None:
            record.data["particle_cycles_per_s"] = rate
    if record is not None:
        record.data["engine_s"] = round(wall, 3)   # the run without the deck reading
    log.info(f"done: t={sim.t:.6g}, {sim.cycle} cycles, {loop['states']} states, "
             f"{wall:.2f} s{speed}")
    return sim, series