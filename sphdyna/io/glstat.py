"""Global statistics as CSV: one row per output state or *DATABASE_GLSTAT interval."""
from __future__ import annotations

import csv
import os

import numpy as np

COLUMNS = ["time", "cycle", "dt", "kinetic_energy", "internal_energy", "potential_energy",
           "total_energy", "total_mass", "momentum_x", "momentum_y", "momentum_z",
           "h_min", "h_mean", "h_max", "neighbours_min", "neighbours_mean",
           "damping_energy", "external_work", "compression_energy", "energy_ratio"]


class GlstatCsv:
    """``extra``: columns a scene adds (plastic_work when a part has strength)."""

    def __init__(self, path, extra=(), resume_at=None):
        self.path = os.fspath(path)
        self.columns = COLUMNS + list(extra)
        self._f = _open(self.path, resume_at)
        self._w = csv.writer(self._f)
        if resume_at is None:
            self._w.writerow(self.columns)
        self._f.flush()

    def size(self):
        self._f.flush()
        return self._f.tell()

    def write(self, row: dict):
        self._w.writerow([clean_time(row[c]) if c == "time" else
                          repr(row[c]) if isinstance(row[c], float) else row[c]
                          for c in self.columns])
        # flushed per row so the file is complete up to the last state, also after a crash
        self._f.flush()

    def close(self):
        self._f.close()


def _open(path, resume_at):
    """A new CSV, or (a restart) the run's own CSV cut back to resume_at bytes, the rows
    it held at the checkpoint, for appending."""
    if resume_at is None:
        return open(path, "w", newline="")
    with open(path, "r+b") as fh:
        fh.truncate(resume_at)
    return open(path, "a", newline="")


def clean_time(t):
    """A cycle's time without the last digits of accumulated rounding: 12 significant
    digits (a step is never below 1e-12 of the time)."""
    return repr(float(f"{float(t):.12g}"))


class TableCsv:
    """A time history as CSV (contact forces, rigid-body motion): a header, then rows as
    they come, flushed at once so the file is complete up to the last row after a crash."""

    def __init__(self, path, columns, resume_at=None):
        self.path = os.fspath(path)
        self._f = _open(self.path, resume_at)
        self._w = csv.writer(self._f)
        if resume_at is None:
            self._w.writerow(columns)
        self._timed = bool(columns) and columns[0] == "time"
        self._f.flush()

    def size(self):
        self._f.flush()
        return self._f.tell()

    def write_rows(self, rows):
        for row in rows:
            out = [repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row]
            if self._timed:
                out[0] = clean_time(row[0])
            self._w.writerow(out)
        self._f.flush()

    def close(self):
        self._f.close()
