"""Command line: `sphdyna run DECK --out DIR`, `sphdyna check DECK [--json]`, `sphdyna sweep`,
`sphdyna plot`, `sphdyna examples`, `sphdyna view` and `sphdyna warm`.

Only wiring: deck -> model -> engine -> io. Every failure is one line on stderr and a
non-zero exit code (2 bad input, bad options included; 3 the run failed; 130 interrupted
by SIGINT, 143 by SIGTERM; 1 internal error); set SPHDYNA_DEBUG=1 to see a traceback
instead.
"""
from __future__ import annotations

import errno
import json
import math
import os
import signal
import sys

import click

from .model.errors import InputError

EXIT_INPUT, EXIT_RUN, EXIT_INTERRUPT, EXIT_INTERNAL = 2, 3, 130, 1
EXIT_TERM = 143
_WRITE_ERRORS = {errno.ENOSPC, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EDQUOT,
                 errno.EPERM}


def _fail(msg, code):
    click.echo(f"sphdyna: error: {msg}", err=True)
    sys.exit(code)


def _refuse(problems):
    """Every unmodelled keyword and field, one line per distinct reason (with how many
    cards ask for it and where the first are), then a count of the reasons; exit 2."""
    from .model.errors import group_line, group_problems
    groups = group_problems(problems)
    for first, every in groups:
        click.echo(f"sphdyna: error: {group_line(first, every)}", err=True)
    if len(groups) > 1:
        cards = f" ({len(problems):,} cards)" if len(problems) > len(groups) else ""
        click.echo(f"sphdyna: error: the deck asks for {len(groups)} things sphdyna does "
                   f"not model{cards}, listed above; docs/keywords.md says what is modelled",
                   err=True)
    sys.exit(EXIT_INPUT)


def _internal(exc):
    if os.environ.get("SPHDYNA_DEBUG"):
        raise exc
    _fail(f"internal error: {type(exc).__name__}: {exc} (SPHDYNA_DEBUG=1 shows where)",
          EXIT_INTERNAL)


def _guard(fn):
    def wrapper(*a, **k):
        from .engine.errors import RunError
        from .model.errors import InputErrors
        try:
            return fn(*a, **k)
        except InputErrors as exc:
            _refuse(exc.problems)
        except InputError as exc:
            _fail(str(exc), EXIT_INPUT)
        except RunError as exc:
            _fail(str(exc), EXIT_RUN)
        except KeyboardInterrupt as exc:
            term = getattr(exc, "signal_name", "SIGINT") == "SIGTERM"
            where = getattr(exc, "pvd", None)
            _fail(("terminated" if term else "interrupted") + "; the states written so far "
                  "are complete and readable" + (f", listed in {where}" if where else ""),
                  EXIT_TERM if term else EXIT_INTERRUPT)
        except MemoryError:
            _fail("out of memory: the scene needs more memory than this machine has "
                  "(fewer particles, or a smaller CSLH, make the neighbour lists smaller)",
                  EXIT_RUN)
        except OSError as exc:
            if exc.errno not in _WRITE_ERRORS:
                _internal(exc)
            # a full disk, a file-size limit, a folder gone read-only: the run cannot go on
            what = f"{exc.strerror}: {exc.filename}" if exc.filename else str(exc)
            _fail(f"cannot write the output ({what})", EXIT_RUN)
        except (SystemExit, click.exceptions.Exit):
            raise
        except Exception as exc:  # never a traceback for the user
            _internal(exc)
    wrapper.__name__ = fn.__name__
    wrapper.__doc__ = fn.__doc__
    return wrapper


def _overrides(params):
    out = {}
    for item in params:
        if "=" not in item:
            raise InputError(f"-p expects NAME=VALUE, got {item!r}")
        name, value = item.split("=", 1)
        out[name.strip()] = value.strip()
    return out


def _read(deck, params, collect=False):
    from .deck import read_deck
    return read_deck(deck, overrides=_overrides(params), for_run=True, collect=collect)


class _Main(click.Group):
    """Usage errors (an unknown option, a value of the wrong type, a folder given for a
    deck) are bad input like any other: one line, exit 2."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            rc = super().main(*args, **kwargs)
        except click.exceptions.UsageError as exc:
            _fail(" ".join(exc.format_message().split()), EXIT_INPUT)
        except click.exceptions.Abort:
            _fail("interrupted", EXIT_INTERRUPT)
        sys.exit(rc if isinstance(rc, int) else 0)


def _terminate(signum, frame):
    from .runner import Interrupted
    raise Interrupted("SIGTERM")


def _probes(ctx, param, value):
    from .deck.numbers import parse_point
    out = []
    for text in value:
        try:
            out.append(parse_point(text))
        except ValueError as exc:
            raise click.BadParameter(str(exc)) from None
    return out


def _check_probes(scene):
    from .model.errors import InputError
    for xyz, file, line in scene.probes:
        if scene.sph.idim != 3 and xyz[2] != 0.0:
            where = dict(file=file, line=line) if file != "--probe" else {}
            raise InputError(f"probe {xyz[0]:g}, {xyz[1]:g}, {xyz[2]:g}: a 2D deck (IDIM 2) "
                             "lies in the x-y plane, so z must be 0"
                             + (f" (--probe {line})" if file == "--probe" else ""), **where)


def _end_time(ctx, param, value):
    if value is not None and not (math.isfinite(value) and value > 0):
        raise click.BadParameter(f"{value!r}: the end time must be a finite time > 0")
    return value


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sphdyna")
def main():
    """sphdyna: SPH simulations from LS-DYNA-style keyword decks."""


def _finite(obj):
    """The report with every non-finite number (a part mass that cannot be computed, an h0
    that is not known) as None: JSON has no NaN."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def _json_report(deck, summary, problems, warnings, complete):
    """`check --json`: the digest of what was read, every problem (one per card, with file,
    line, keyword, field and message) and the refusals grouped by reason."""
    from .model.errors import group_line, group_problems, problem_dict
    doc = dict(summary, deck=deck, complete=complete, warnings=list(warnings),
               problems=[problem_dict(p) for p in problems],
               refusals=[dict(problem_dict(first), text=group_line(first, every),
                              count=len(every), lines=[p.line for p in every])
                         for first, every in group_problems(problems)])
    click.echo(json.dumps(_finite(doc), sort_keys=True, allow_nan=False))
    sys.exit(EXIT_INPUT if problems else 0)


def _check_json_failed(deck, exc):
    """`check --json` on a deck whose reading stopped at an error: the error in the same
    document, the digest empty."""
    empty = {"title": None, "dimension": None, "end_time": None, "output_interval": None,
             "parts": []}
    _json_report(deck, empty, getattr(exc, "problems", [exc]), [], complete=False)


def _deps_rule(scene, deps):
    def esc(path):
        return path.replace("$", "$$").replace(" ", "\\ ").replace("#", "\\#")
    files = [esc(os.path.relpath(f)) for f in scene.sources]
    click.echo(f"{esc(deps)}: " + " ".join(files))
    for f in files[1:]:    # an include that is deleted later is not an error for make
        click.echo(f"{f}:")


def _check_summary(scene):
    """The digest of the scene with h0 per part, from the set-up `run` does when the deck
    has no problem (so a deck that passes here runs)."""
    from .engine import setup
    from .model.summary import scene_summary
    summary = scene_summary(scene)
    if scene.problems:
        notes = []
        h0 = setup.part_h0(scene, notes)
    else:
        cfg, _ = setup.build(scene)
        h0, notes = {p.pid: p.h0 for p in cfg.parts}, cfg.notes
    scene.warnings.extend(notes)
    for p in summary["parts"]:
        p["h0"] = h0.get(p["pid"])
    return summary


def _print_summary(summary):
    click.echo(f"title:       {summary['title']}")
    click.echo(f"dimension:   {summary['dimension']}D")
    click.echo(f"end time:    {summary['end_time']}")
    click.echo(f"output every {summary.get('output_interval')}")
    for p in summary["parts"]:
        if p["h0"] is not None:
            mass = f"{p['mass']:.6g}" if math.isfinite(p["mass"]) else \
                "unknown (the material is not modelled)"
            click.echo(f"part {p['pid']} {p['title']!r}: {p['particles']} particles, mass "
                       f"{mass}, CSLH={p['cslh']:g} HMIN={p['hmin']:g} "
                       f"HMAX={p['hmax']:g} SPHINI={p['sphini']:g} -> h0={p['h0']:.6g}")
        elif p["shells"] or p["solids"]:
            click.echo(f"part {p['pid']} {p['title']!r}: structure, {p['shells']} shell and "
                       f"{p['solids']} solid elements")
        else:
            click.echo(f"part {p['pid']} {p['title']!r}: no particles")


@main.command()
@click.argument("deck", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("-p", "params", multiple=True, metavar="NAME=VALUE",
              help="override a *PARAMETER")
@click.option("--deps", "deps", default=None, metavar="TARGET",
              help="print a make rule instead: TARGET depends on the deck and every file "
                   "it includes")
@_guard
def check(deck, as_json, params, deps):
    """Read and validate DECK exactly as `run` does, print what it holds (h0 per part) and
    every keyword or field it asks for that is not modelled (with --json: one JSON object,
    also when reading stops at an error)."""
    try:
        scene = _read(deck, params, collect=True)
        if deps is not None:
            return _deps_rule(scene, deps)
        summary = _check_summary(scene)
    except InputError as exc:
        if not as_json:
            raise
        _check_json_failed(deck, exc)
    if as_json:
        _json_report(deck, summary, scene.problems, scene.warnings, complete=True)
    for w in scene.warnings:
        click.echo(f"warning: {w}", err=True)
    _print_summary(summary)
    if scene.problems:
        _refuse(scene.problems)


def _formats(ctx, param, value):
    names = [v.strip().lower() for v in value.split(",") if v.strip()]
    bad = [v for v in names if v not in ("vtu", "d3plot")]
    if bad or not names:
        raise click.BadParameter(f"{value!r}: give vtu, d3plot or vtu,d3plot")
    if "d3plot" in names:
        from .io import d3plot
        if not d3plot.available():
            raise click.BadParameter("d3plot output needs lasso-python, which is not "
                                     "installed: " + d3plot.INSTALL)
    return tuple(dict.fromkeys(names))


@main.command()
@click.argument("deck", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", default=None, type=click.Path(file_okay=False),
              help="output folder (default: out/<deck stem>)")
@click.option("-p", "params", multiple=True, metavar="NAME=VALUE",
              help="override a *PARAMETER")
@click.option("--end-time", type=float, default=None, callback=_end_time,
              help="override ENDTIM")
@click.option("--user-h", default=None, metavar="MODULE:FUNCTION",
              help="smoothing-length function for *SECTION_SPH_USER parts")
@click.option("-q", "--quiet", is_flag=True, help="warnings and errors only")
@click.option("--ncpu", type=int, default=None, metavar="N",
              help="threads (LS-DYNA's ncpu=; default: NUMBA_NUM_THREADS or every core)")
@click.option("--probe", "probes", multiple=True, metavar="X,Y[,Z]", callback=_probes,
              help="a pressure probe: the kernel-interpolated pressure, density and velocity "
                   "at the point, in DIR/<stem>_probes.csv at the glstat interval (repeat "
                   "for more)")
@click.option("--restart", "restart", default=None, type=click.Path(file_okay=False),
              metavar="DIR", help="continue the run in DIR from its checkpoint "
                                  "(DIR/<stem>.restart)")
@click.option("--format", "formats", default="vtu", callback=_formats, metavar="vtu,d3plot",
              help="the state files: vtu (a VTU series and its PVD, for ParaView; the "
                   "default), d3plot (LS-DYNA's, for LS-PrePost; needs lasso-python) or both")
@_guard
def run(deck, out_dir, params, end_time, user_h, quiet, ncpu, probes, restart, formats):
    """Run DECK and write a VTU time series (+ PVD), a glstat CSV, the log and a run
    record (<stem>.log, <stem>_run.json)."""
    from . import runner
    # what numba compiles is said from the start (set-up compiles too), on stderr until
    # the run's log exists
    with runner.CompileNotes(lambda line: None if quiet else click.echo(line, err=True)) \
            as notes:
        _run(notes, deck, out_dir, params, end_time, user_h, quiet, ncpu, probes, restart,
             formats)


def _run(notes, deck, out_dir, params, end_time, user_h, quiet, ncpu, probes, restart,
         formats):
    from . import runner
    from .engine import setup
    from .io.histories import Histories
    threads = _threads(ncpu)
    scene = _read(deck, params)
    for k, xyz in enumerate(probes):
        scene.probes.append((xyz, "--probe", k + 1))
    _check_probes(scene)
    stem = os.path.splitext(os.path.basename(deck))[0]
    resume = None
    if restart is not None:
        if out_dir is not None and os.path.abspath(out_dir) != os.path.abspath(restart):
            raise InputError(f"--restart {restart} continues the run in that folder: leave "
                             "--out out (or give the same folder)")
        out_dir = restart
        try:
            resume = runner.load_restart(out_dir, stem)
        except runner.RunError as exc:
            raise InputError(str(exc)) from None
        cfg, st = resume["sim"].cfg, resume["sim"].st
        if end_time is None:
            # the deck's ENDTIM (an extended run), not the stopped run's --end-time
            end_time = scene.termination.endtim if scene.termination is not None else None
    else:
        out_dir = out_dir or os.path.join("out", stem)
        cfg, st = setup.build(scene, user_h=user_h)
    if "d3plot" in formats:
        from .io.d3plot import refusal
        why = refusal(st)
        if why is not None:       # before anything is written: no file is half right
            raise InputError(f"--format d3plot: {why}")
    _output_folder(out_dir)
    record = runner.RunRecord(out_dir, stem, deck, _overrides(params), threads, scene, cfg, st)
    log = runner.Log(quiet=quiet, file=os.path.join(out_dir, f"{stem}.log"),
                     append=resume is not None)
    notes.say = log.info
    for w in list(scene.warnings) + list(cfg.notes):
        log.warn(w)
    signal.signal(signal.SIGTERM, _terminate)  # a batch system's stop: like Ctrl-C
    if hasattr(signal, "SIGXFSZ"):
        # a file-size limit (ulimit -f) is an OSError to report, not a signal that kills
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        runner.run(cfg, st, out_dir, stem, log, end_time=end_time, record=record,
                   requests=Histories(scene, st), resume=resume, formats=formats)
    except BaseException as exc:
        record.finish(exc, log)
        raise
    for f, name in (("vtu", ".pvd"), ("d3plot", ".d3plot")):
        if f in formats:
            log.info(f"wrote {os.path.join(out_dir, stem + name)}")
    record.finish(None, log)


def _threads(ncpu):
    """Apply --ncpu: at most the threads numba started with (NUMBA_NUM_THREADS)."""
    import numba
    top = numba.config.NUMBA_NUM_THREADS
    if ncpu is None:
        return numba.get_num_threads()
    if ncpu < 1:
        raise InputError(f"--ncpu {ncpu}: give 1 or more threads")
    if ncpu > top:
        raise InputError(f"--ncpu {ncpu}: at most {top} threads here (NUMBA_NUM_THREADS, "
                         "the cores by default)")
    numba.set_num_threads(ncpu)
    return ncpu


def _output_folder(path):
    """Create the output folder, or say in one line why it cannot be used."""
    if os.path.exists(path) and not os.path.isdir(path):
        raise InputError(f"--out {path!r} is a file, not a folder")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder {path!r}: {exc.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"the output folder {path!r} is not writable")


@main.command()
@click.argument("deck", type=click.Path(dir_okay=False))
@click.option("-p", "params", multiple=True, metavar="NAME=V1,V2,...",
              help="the values of a *PARAMETER (repeat for more; every combination runs)")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False),
              help="the sweep's folder: one folder per run and sweep.csv")
@click.option("--zip", "zipped", is_flag=True,
              help="the i-th values together, not every combination")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="an existing Dask scheduler (tcp://host:8786); default: a local cluster")
@click.option("--workers", type=int, default=None, metavar="N",
              help="local runs at a time (default: the cores / --threads)")
@click.option("--threads", type=int, default=1, metavar="T", help="threads of each run")
@click.option("--resume", is_flag=True, help="keep the runs that finished before")
@click.option("--end-time", type=float, default=None, callback=_end_time,
              help="override ENDTIM of every run")
@click.option("--measure", default=None, metavar="NAME",
              help="an accuracy measure taken from each run (sphdyna sweep --measure list)")
@click.option("--plot", "plots", multiple=True, metavar="X,Y",
              help="a chart of column Y against column X of sweep.csv (repeatable)")
@_guard
def sweep(deck, params, out_dir, zipped, scheduler, workers, threads, resume, end_time,
          measure, plots):
    """Run DECK for every combination of -p values, on Dask distributed: DIR/<run>/ per
    run (its states, log and run record) and DIR/sweep.csv (one row per run: parameters,
    exit status, wall time, cycles, speed, the measure, the final glstat row)."""
    from . import sweep as sw
    from .measure import measures
    if measure == "list":
        for name, doc in measures.describe():
            click.echo(f"{name}: {doc}")
        return
    if measure is not None and measure not in measures.STANDALONE:
        raise InputError(f"--measure {measure}: not a measure (sphdyna sweep --measure "
                         "list names them)")
    if threads < 1:
        raise InputError(f"--threads {threads}: give 1 or more")
    if workers is not None and workers < 1:
        raise InputError(f"--workers {workers}: give 1 or more")
    axes = [tuple(p.split(",")) for p in plots]
    if any(len(a) != 2 or not all(c.strip() for c in a) for a in axes):
        raise InputError("--plot expects X,Y: two column names of sweep.csv")
    try:
        plist = sw.parse_params(params)
        for name, values in plist:   # every value must make a deck that reads
            for v in values:
                _read(deck, [f"{name}={v}"])
        if not os.path.isfile(deck):
            raise InputError(f"{deck}: no such deck")
        _output_folder(out_dir)
        rows, _ = sw.sweep(deck, plist, out_dir, zipped=zipped, scheduler=scheduler,
                           workers=workers, threads=threads, resume=resume,
                           end_time=end_time, measure=measure,
                           echo=lambda m: click.echo(m, err=True))
        table = os.path.join(out_dir, "sweep.csv")
        click.echo(f"wrote {table}", err=True)
        for x, y in axes:
            click.echo(f"wrote {sw.plot(table, x.strip(), y.strip())}", err=True)
    except sw.SweepError as exc:
        raise InputError(str(exc)) from None
    failed = [r for r in rows if r.get("exit_status") != 0]
    if failed:
        _fail(f"{len(failed)} of {len(rows)} runs failed: "
              + ", ".join(f"{r['run']} (exit {r.get('exit_status')})" for r in failed),
              EXIT_RUN)


@main.command()
@click.argument("table", type=click.Path(dir_okay=False, exists=True))
@click.argument("axes", metavar="X,Y")
@click.option("--out", "png", default=None, type=click.Path(dir_okay=False),
              help="the picture (default: sweep_<X>_<Y>.png beside the table)")
@_guard
def plot(table, axes, png):
    """Chart column Y against column X of a sweep table (DIR/sweep.csv)."""
    from . import sweep as sw
    parts = axes.split(",")
    if len(parts) != 2:
        raise InputError(f"{axes!r}: give X,Y, two column names of the table")
    try:
        click.echo(f"wrote {sw.plot(table, parts[0].strip(), parts[1].strip(), png)}",
                   err=True)
    except sw.SweepError as exc:
        raise InputError(str(exc)) from None


@main.command()
@click.argument("folder", type=click.Path(file_okay=False))
@_guard
def examples(folder):
    """Copy the shipped decks into FOLDER (sphdyna run FOLDER/dam_break_2d.k runs one)."""
    import shutil
    from importlib import resources
    _output_folder(folder)
    src = resources.files("sphdyna") / "decks"
    names = sorted(p.name for p in src.iterdir() if p.name.endswith((".k", ".py")))
    for name in names:
        dst = os.path.join(folder, name)
        if os.path.exists(dst):
            raise InputError(f"{dst} exists: give an empty folder (nothing was copied)")
    for name in names:
        with resources.as_file(src / name) as path:
            shutil.copyfile(path, os.path.join(folder, name))
    click.echo(f"copied {len(names)} decks to {folder}", err=True)


@main.command()
@click.option("--jobs", "-j", type=click.IntRange(1, 64), default=None,
              help="processes that compile side by side (default: the cores, at most 4)")
@click.option("--force", is_flag=True, help="compile again even if the cache is warm")
@click.option("--quiet", "-q", is_flag=True, help="no progress lines")
@_guard
def warm(jobs, force, quiet):
    """Compile the kernels of every kind of scene now (`make install` does), so that a
    first run of any kind starts stepping at once instead of compiling first."""
    from .runner import warm as w
    say = (lambda line: None) if quiet else (lambda line: click.echo(line, err=True))
    n, secs = w.warm(jobs, say=say, force=force)
    if not quiet:
        click.echo(f"kernels compiled: {n} in {secs:.0f} s ({os.environ['NUMBA_CACHE_DIR']})"
                   if n else "kernels already compiled: nothing to do", err=True)


@main.command(context_settings={"ignore_unknown_options": True, "allow_extra_args": True})
@click.argument("args", nargs=-1, type=click.UNPROCESSED)
@_guard
def view(args):
    """Render a run to an animated GIF: every particle a sphere of diameter 0.3 h.

    sphdyna view RUN.pvd OUT.gif [--glyph-scale 0.3] [--scalar pressure] [--clim MIN MAX]
    [--every N] [--fps 8] [--size W H] [--min-px 4] [--still LAST.png]
    """
    from .io import render
    sys.exit(render.main(list(args)) or 0)


if __name__ == "__main__":
    main()
