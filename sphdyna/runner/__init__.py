"""A run of a deck: the engine's cycles with their outputs on schedule.

    run.py       set up -> cycles -> finish
    outputs.py   every stream a run writes (states, glstat, histories, checkpoints)
    restart.py   checkpoints and the stop signals that write one
    record.py    the run record, DIR/<stem>_run.json
    log.py       the log
    compiling.py what a run says while kernels compile
    warm.py      `sphdyna warm`: every kind's kernels compiled ahead
"""
from ..engine.errors import RunError
from .compiling import CompileNotes
from .log import Log, log_lines
from .record import RunRecord
from .restart import RESTART_VERSION, Interrupted, load_restart, restart_path
from .run import SERIAL_BELOW, kernels_cached, run

__all__ = ["CompileNotes", "Interrupted", "Log", "RESTART_VERSION", "RunError", "RunRecord", "SERIAL_BELOW",
           "kernels_cached", "load_restart", "log_lines", "restart_path", "run"]
