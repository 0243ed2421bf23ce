"""Everything a run writes on schedule, as one object (Outputs): the state series (VTU +
PVD, the rigid surfaces' series, d3plot), glstat, the time histories (rcforc, rbdout,
nodout, sphout, probes, matsum, rwforc), the state's log line, the run record's progress
and the checkpoints.

As LS-DYNA: the step is never shortened for output; a state, a glstat row or a history row
is written at the first cycle at or past its time, with that cycle's own time.
"""
from __future__ import annotations

import math
import os

import numba
import numpy as np

from ..engine.report import Report
from ..io.glstat import GlstatCsv, TableCsv
from ..io.histories import MATSUM, NODOUT, PROBES, RWFORC, matsum, probe_rows, rwforc_rows
from ..io.vtu import PvdSeries
from .restart import restart_path, write_checkpoint


def next_time(t, interval):
    """The first multiple of ``interval`` after ``t`` (an output time LS-DYNA would reach
    next: a state is written at the first cycle at or past it, never more than one a cycle)."""
    return (math.floor(t / interval + 1e-9) + 1) * interval


class Outputs:
    """``due(t)``: whether anything is to be written at a cycle ending at t; ``write(sim)``
    writes what is due (``final``: everything, the run's last cycle); ``checkpoint()``;
    ``close()``. ``resume``: a checkpoint whose files are continued."""

    def __init__(self, sim, out_dir, stem, log, record=None, requests=None, resume=None,
                 formats=("vtu",)):
        cfg, st = sim.cfg, sim.st
        self.sim, self.cfg, self.log, self.record = sim, cfg, log, record
        self.out_dir, self.stem = out_dir, stem
        self.report = resume["report"] if resume is not None else Report(sim)
        self._sizes = resume["sizes"] if resume is not None else {}
        self.vtu = "vtu" in formats
        self.series = PvdSeries(out_dir, stem, entries=resume["entries"] if resume else None,
                                titles=[(p.pid, p.title) for p in cfg.parts])
        path = os.path.join(out_dir, f"{stem}_glstat.csv")
        self.glstat = GlstatCsv(path, extra=(("plastic_work", "strain_energy")
                                             if st.solid is not None else ())
                                + (("rigid_kinetic_energy",) if st.structures is not None
                                   else ())
                                + (("stonewall_energy",) if (cfg.walls.wall_number > 0).any()
                                   else ())
                                + (("hourglass_energy",) if st.fe is not None else ()),
                                resume_at=self._sizes.get(path))
        self.surfaces = self._surfaces(resume)
        self.histories = self._histories(requests)
        self.d3 = self._d3plot(formats, resume)
        end = cfg.time.endtim if cfg.time.endtim > 0 else float("inf")
        iv = cfg.out
        self.out_dt = iv.out_dt if iv.out_dt > 0 else (end if end < float("inf") else 0.0)
        self.gl_dt = iv.glstat_dt if iv.glstat_dt > 0 else self.out_dt
        if resume is None:
            self.schedule = dict(
                next_out=self.out_dt if self.out_dt > 0 else float("inf"),
                next_gl=self.gl_dt if self.gl_dt > 0 else float("inf"),
                next_hist=[0.0] * len(self.histories), states=0, dt_first=None)
        else:
            self.schedule = dict(resume["loop"], next_hist=list(resume["loop"]["next_hist"]))

    # ---- the streams -----------------------------------------------------------------------
    def _table(self, name, columns):
        path = os.path.join(self.out_dir, f"{self.stem}_{name}.csv")
        return TableCsv(path, columns, resume_at=self._sizes.get(path))

    def _surfaces(self, resume):
        st = self.sim.st
        struct = st.structures
        if struct is None and st.fe is None:
            return None
        titles = [(b.pid, b.title) for b in struct.bodies] if struct is not None else []
        return PvdSeries(self.out_dir, f"{self.stem}_surfaces",
                         entries=resume["surface_entries"] if resume else None,
                         titles=titles + list(self.cfg.fe_titles))

    def _histories(self, requests):
        """(table, interval, rows of time) for each history the deck asks for."""
        cfg, sim, rep = self.cfg, self.sim, self.report
        iv = cfg.out
        struct, fec = sim.st.structures, sim.st.fe_contact
        out = []
        if struct is not None or fec is not None:
            # with a deformable part's contact each contact has a slave and a master row
            out.append((self._table("rcforc", ["time", "contact", "fx", "fy", "fz", "force",
                                               "impulse_x", "impulse_y", "impulse_z"]
                                    + (["side"] if fec is not None else [])),
                        iv.rcforc_dt if iv.rcforc_dt > 0 else iv.glstat_dt,
                        lambda t: contact_rows(struct, fec, t)))
        if struct is not None:
            out += [(self._table("rbdout", ["time", "part", "x", "y", "z", "dx", "dy", "dz",
                                            "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy",
                                            "fz"]),
                     iv.rbdout_dt if iv.rbdout_dt > 0 else iv.glstat_dt, struct.rbdout_rows)]
        # *DATABASE_NODOUT / _SPHOUT (for the *DATABASE_HISTORY_* ids) and _MATSUM
        if requests is not None and cfg.out.nodout_dt > 0 and (requests.node_sph.size
                                                          or requests.node_rigid.size
                                                          or requests.node_fe.size):
            out.append((self._table("nodout", NODOUT), cfg.out.nodout_dt,
                        lambda t: requests.nodout(sim)))
        if requests is not None and cfg.out.sphout_dt > 0 and requests.sph.size:
            out.append((self._table("sphout", requests.sphout_columns(sim.st)), cfg.out.sphout_dt,
                        lambda t: requests.sphout(sim)))
        if requests is not None and requests.probes.shape[0]:
            out.append((self._table("probes", PROBES),
                        cfg.out.glstat_dt if cfg.out.glstat_dt > 0 else cfg.out.out_dt,
                        lambda t: probe_rows(sim.t, rep.probes(requests.probes),
                                             requests.probes)))
        if cfg.out.matsum_dt > 0:
            out.append((self._table("matsum", MATSUM), cfg.out.matsum_dt,
                        lambda t: matsum(sim, cfg.parts)))
        if cfg.out.rwforc_dt > 0 and (cfg.walls.wall_number > 0).any():
            out.append((self._table("rwforc", RWFORC), cfg.out.rwforc_dt,
                        lambda t: rwforc_rows(sim.t, rep.wall_forces(), cfg)))
        return out

    def _d3plot(self, formats, resume):
        if "d3plot" not in formats:
            return None
        from ..io.d3plot import D3plotSeries
        cfg, st = self.cfg, self.sim.st
        struct = st.structures
        parts = [(p.pid, p.title) for p in cfg.parts] + \
            ([(b.pid, b.title) for b in struct.bodies] if struct is not None else [])
        shells = (struct.X0, struct.node_ids, struct.cells, struct.cell_part) \
            if struct is not None and struct.cells is not None else None
        walls = (cfg.walls.plane_p, cfg.walls.plane_n, cfg.walls.wall_number)
        # (a checkpoint of an older run has no material types: its rigid parts' are known)
        return D3plotSeries(self.out_dir, self.stem, st.x0, st.nid, st.part, parts,
                            shells=shells, walls=walls, title=cfg.title,
                            states=resume.get("d3plot_states", 0) if resume else None,
                            fe=st.fe, fe_parts=list(cfg.fe_titles),
                            part_types=dict(cfg.part_types))

    @property
    def states(self):
        return self.schedule["states"]

    @property
    def where(self):
        """Where the states written so far are listed."""
        return self.series.pvd_path if self.vtu else self.d3.path

    # ---- the schedule ------------------------------------------------------------------------
    def _slack(self):
        # accumulated rounding of t must not skip an output by a cycle
        return 1e-9 * max(self.sim.dt, 1e-300)

    def due(self, t):
        """Whether a state, a glstat row or a history row falls due at a cycle ending at t."""
        s, slack = self.schedule, self._slack()
        return (t >= s["next_gl"] - slack or t >= s["next_out"] - slack
                or any(t >= nt - slack for nt in s["next_hist"]))

    def start(self):
        """The rows and the state of time 0 (a run from the start)."""
        self.glstat.write(self.report.glstat())
        self._write_histories(force=True)
        self._write_state()

    def write(self, final=False):
        """What is due at the cycle just ended (``final``: everything)."""
        sim, s = self.sim, self.schedule
        slack = self._slack()
        if sim.t >= s["next_gl"] - slack or final:
            self.glstat.write(self.report.glstat())
            if self.gl_dt > 0:
                s["next_gl"] = next_time(sim.t + slack, self.gl_dt)
        if self.histories:
            self._write_histories(force=final)
        if sim.t >= s["next_out"] - slack or final:
            self._write_state()
            if self.out_dt > 0:
                s["next_out"] = next_time(sim.t + slack, self.out_dt)

    def _write_histories(self, force=False):
        sim, nxt = self.sim, self.schedule["next_hist"]
        slack = self._slack()
        for k, (tab, dt_k, rows) in enumerate(self.histories):
            if force or sim.t >= nxt[k] - slack:
                tab.write_rows(rows(sim.t))
                nxt[k] = next_time(sim.t + slack, dt_k) if dt_k > 0 else float("inf")

    def _write_state(self):
        sim, rep, cfg = self.sim, self.report, self.cfg
        st, struct = sim.st, sim.st.structures
        data = rep.point_data()
        names = []
        if self.vtu:
            if self.surfaces is not None:
                self.surfaces.add(sim.t, *structure_state(st, cfg.dim))
            names.append(self.series.add(sim.t, st.x, data))
        if self.d3 is not None:
            row = rep.glstat()
            names.append(self.d3.add(sim.t, st.x, data, matsum(sim, cfg.parts),
                                     (row["kinetic_energy"], row["internal_energy"],
                                      row["total_energy"]),
                                     shell_x=struct.x if struct is not None else None,
                                     shell_v=struct.vel if struct is not None else None,
                                     wall_forces=rep.wall_forces() if self.d3.walls else None,
                                     fe=st.fe))
        self.schedule["states"] += 1
        if self.record is not None:
            self.record.progress(sim, self.states)
        self._log_state(", ".join(names))

    def _log_state(self, name):
        sim, rep, log, parts = self.sim, self.report, self.log, self.cfg.parts
        for w in rep.starvation():
            log.warn(w)
        dmin, d0, paired, warnings = rep.pairing()
        per_part = ""
        if len(parts) > 1:
            per_part = ", by part " + ", ".join(
                f"{p.pid}: {d:.3g}" for p, d in zip(parts, rep.part_pair_distances()))
        log.info(f"state {self.states - 1}: t={sim.t:.6g} cycle {sim.cycle} "
                 f"dt={sim.dt:.6g} -> {name} (min pair distance {dmin:.3g}{per_part}, "
                 f"initially {d0:.3g}; paired {100 * paired:.1f} %)")
        for w in warnings:
            log.warn(w)
        if self.record is not None:
            self.record.pairing(dmin, d0, paired)

    # ---- checkpoints and the end ---------------------------------------------------------------
    def checkpoint(self):
        """Everything the run needs to go on (restart.py)."""
        write_checkpoint(restart_path(self.out_dir, self.stem), dict(
            sim=self.sim, report=self.report, loop=self.schedule, entries=self.series.entries,
            threads=numba.get_num_threads(),
            surface_entries=self.surfaces.entries if self.surfaces is not None else None,
            d3plot_states=self.d3.states if self.d3 is not None else 0,
            sizes={self.glstat.path: self.glstat.size(),
                   **{tab.path: tab.size() for tab, _, _ in self.histories}}))

    def close(self):
        """The CSVs closed (always, also after a failure)."""
        self.glstat.close()
        for tab, _, _ in self.histories:
            tab.close()

    def finish(self):
        """The series' index files, after a run that ended normally."""
        if self.vtu:
            self.series.finish()
            if self.surfaces is not None:
                self.surfaces.finish()


# the deformable parts' cell arrays in the surfaces series, and their components
_FE_CELLS = ("stress_mid", "stress_top", "stress_bottom", "von_mises", "eps_p", "thickness",
             "eroded")


def structure_state(st, dim):
    """(points, point data, cells, cell data) of the structures' surfaces series: the rigid
    parts' surface polygons and the deformable parts' shells (quads, triangles) and
    hexahedra over one list of points, rigid nodes first, with their node ids; the
    deformable parts' cell arrays are NaN on the rigid cells."""
    xs, vel, disp, ids, cells, part = [], [], [], [], [], []
    per = {k: [] for k in _FE_CELLS}
    struct, fe = st.structures, st.fe
    if struct is not None:
        xs.append(struct.x)
        vel.append(struct.vel)
        disp.append(struct.x - struct.X0)
        ids.append(struct.node_ids)
        cells.append(np.asarray(struct.cells, dtype=np.int64))
        part.append(struct.cell_part)
        if fe is not None:
            for k in per:
                per[k].append(np.full((len(struct.cell_part),)
                                      + ((6,) if k.startswith("stress") else ()), np.nan))
    if fe is not None:
        out = fe.output()
        base = sum(x.shape[0] for x in xs)
        xs.append(out["x"])
        vel.append(out["velocity"])
        disp.append(out["displacement"])
        ids.append(out["node_ids"])
        for c in out["cells"].values():
            cells.append(np.asarray(c["conn"] + base, dtype=np.int64))
            part.append(c["pid"])
            for k in per:
                per[k].append(np.asarray(c[k], dtype=np.float64))
    x = np.concatenate(xs)
    width = max(c.shape[1] for c in cells)
    cell = np.concatenate([np.pad(c, ((0, 0), (0, width - c.shape[1])), constant_values=-1)
                           for c in cells])
    cell_data = {"part_id": np.concatenate(part)}
    if fe is not None:
        cell_data.update({("effective_plastic_strain" if k == "eps_p" else k):
                          np.concatenate(v) for k, v in per.items()})
    # the deck's node ids: a node of a rigid part and of a deformable part is a point of
    # each (the rigid parts' points first)
    point_data = {"velocity": np.concatenate(vel)[:, :dim],
                  "displacement": np.concatenate(disp)[:, :dim],
                  "node_id": np.concatenate(ids).astype(np.int64)}
    return (x[:, :dim] if dim == 2 else x), point_data, cell, cell_data


def contact_rows(struct, fec, t):
    """rcforc's rows: each rigid contact's force on the particles; in a scene with a
    deformable part's contact, each contact's slave row then its master row (a rigid
    contact's master side takes the opposite of its slave side; a contact whose master
    holds rigid and deformable parts sums both)."""
    rows = struct.rcforc_rows(t) if struct is not None else []
    if fec is None:
        return rows
    sides = {}
    for r in rows:
        f, j = np.array(r[2:5], dtype=float), np.array(r[6:9], dtype=float)
        sides[r[1]] = [f, j, -f, -j]
    for r in fec.rcforc_rows(t):
        f, j = np.array(r[2:5], dtype=float), np.array(r[6:9], dtype=float)
        got = sides.setdefault(r[1], [np.zeros(3)] * 4)
        k = 0 if r[9] == "slave" else 2
        got[k], got[k + 1] = got[k] + f, got[k + 1] + j
    out = []
    for cid, (fs, js, fm, jm) in sides.items():
        out.append([t, cid, *fs, float(np.linalg.norm(fs)), *js, "slave"])
        out.append([t, cid, *fm, float(np.linalg.norm(fm)), *jm, "master"])
    return out
