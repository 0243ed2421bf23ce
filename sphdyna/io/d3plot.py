"""LS-DYNA d3plot files for LS-PrePost, written through lasso-python's D3plot writer.

The family is DIR/<stem>.d3plot (the geometry: SPH particles as nodes with their part, the
rigid parts' surfaces as shells, the part titles) and one file per state,
DIR/<stem>.d3plot01, 02, ... (LS-DYNA's naming; a reader finds them by the digits). Each
state holds the nodes' current coordinates, velocity and acceleration, the particles' h (as
the SPH radius), density, pressure, stress, effective plastic strain, internal energy,
neighbour count, mass and deletion flag, the global energies and each part's mass, energies
and velocity. A state is written to a temporary name and renamed, so a reader never sees half
of one.

lasso-python 2.0's writer gets SPH wrong in four places, put right by the subclass below:
the flag block's first word must be its length (11), not the variable count; the node and
part table is two columns, not a concatenation of 1D arrays; the state's particle block is
(material, variables...) per particle, where lasso reads a header word it never writes and
advances its columns by the particle count.
"""
from __future__ import annotations

import io
import os
import re
import shutil
import tempfile

import numpy as np

INSTALL = "pip install 'sphdyna[d3plot]' (or pip install lasso-python)"


class MissingLasso(RuntimeError):
    pass


def _lasso():
    try:
        from lasso.dyna import ArrayType, D3plot
    except ImportError:
        raise MissingLasso("d3plot output needs lasso-python, which is not installed: "
                           + INSTALL) from None
    return D3plot, ArrayType


def available():
    try:
        _lasso()
    except MissingLasso:
        return False
    return True


_SPH_STATE = ("sph_radius", "sph_pressure", "sph_stress", "sph_effective_plastic_strain",
              "sph_density", "sph_internal_energy", "sph_n_neighbors", "sph_strain",
              "sph_mass")


def _writer_class():
    D3plot, A = _lasso()

    class Writer(D3plot):
        def _write_geom_sph_element_data_flags(self, fp, settings):
            buf = io.BytesIO()
            if super()._write_geom_sph_element_data_flags(buf, settings) == 0:
                return 0
            raw = bytearray(buf.getvalue())
            raw[:settings.wordsize] = settings.pack(11)   # ISPHFG(1): the block's length
            return fp.write(bytes(raw))

        def _write_geom_sph_node_and_materials(self, fp, settings):
            if settings.header["nmsph"] <= 0:
                return 0
            table = np.column_stack([self.arrays[A.sph_node_indexes] + 1,
                                     self.arrays[A.sph_node_material_index] + 1])
            return fp.write(settings.pack(table, dtype_hint=np.integer))

        def _write_states_sph(self, fp, i, settings):
            if settings.header["nmsph"] <= 0:
                return 0
            cols = [np.asarray(self.arrays[A.sph_deletion][i], dtype=float).reshape(-1, 1)]
            for name in _SPH_STATE:
                if name in self.arrays:
                    a = np.asarray(self.arrays[name][i], dtype=float)
                    cols.append(a.reshape(a.shape[0], -1))
            return fp.write(settings.pack(np.hstack(cols), dtype_hint=np.floating))

    return Writer


def _pad3(a):
    a = np.asarray(a, dtype=float)
    if a.ndim == 2 and a.shape[1] < 3:
        a = np.column_stack([a, np.zeros((a.shape[0], 3 - a.shape[1]))])
    return a


def state_names(stem):
    return re.compile(re.escape(stem) + r"\.d3plot(\d{2,})?$")


class D3plotSeries:
    """DIR/<stem>.d3plot and one DIR/<stem>.d3plotNN per ``add``.

    x0 [N, dim] the particles' initial positions, node_ids [N], part_index [N] (0-based into
    ``parts``), parts: [(pid, title)] of the SPH parts then the rigid parts; shells: None or
    (X0 [M, 3], node_ids [M], cells [C, 4] (-1 padded) into X0, cell_part [C] pid)."""

    def __init__(self, out_dir, stem, x0, node_ids, part_index, parts, shells=None,
                 states=None):
        self.Writer = _writer_class()
        self.out_dir = os.fspath(out_dir)
        self.stem = stem
        self.path = os.path.join(self.out_dir, f"{stem}.d3plot")
        self.n = x0.shape[0]
        self.parts = list(parts)
        index = {pid: k for k, (pid, _) in enumerate(self.parts)}
        self.part_index = np.asarray(part_index, dtype=np.int64)
        nodes = [_pad3(x0)]
        ids = [np.asarray(node_ids, dtype=np.int64)]
        self.shells = None
        if shells is not None:
            X0, sids, cells, cell_part = shells
            quads = np.asarray(cells, dtype=np.int64)[:, :4].copy()
            keep = (quads >= 0).sum(axis=1) >= 3      # faces; a 2D run's edges have none
            quads = quads[keep]
            if quads.shape[0]:
                # a triangle is a quad with its last node repeated, as LS-DYNA stores it
                last = np.where(quads[:, 3] < 0, quads[:, 2], quads[:, 3])
                quads[:, 3] = last
                self.shells = (quads + self.n,
                               np.array([index[int(p)] for p in np.asarray(cell_part)[keep]]))
                nodes.append(_pad3(X0))
                ids.append(np.asarray(sids, dtype=np.int64))
        self.x0 = np.concatenate(nodes).astype(np.float64)
        self.node_ids = np.concatenate(ids)
        self.states = int(states or 0)
        os.makedirs(self.out_dir, exist_ok=True)
        for name in os.listdir(self.out_dir):    # the scratch of a run that was killed
            if name.startswith(f".{stem}.d3plot."):
                shutil.rmtree(os.path.join(self.out_dir, name), ignore_errors=True)
        if states is not None:   # a restart: the states past the checkpoint go
            for name in os.listdir(self.out_dir):
                m = state_names(stem).match(name)
                if m and m.group(1) and int(m.group(1)) > self.states:
                    os.remove(os.path.join(self.out_dir, name))

    def add(self, time, x, point_data, part_rows, energies, shell_x=None, shell_v=None):
        """One state. x [N, dim] positions; point_data as for the VTU; part_rows: MATSUM's
        rows per part (t, pid, ke, ie, mx, my, mz, mass); energies: (kinetic, internal,
        total); shell_x, shell_v: the rigid nodes' positions and velocities."""
        _, A = _lasso()
        n = self.n
        w = self.Writer()
        a = w.arrays
        a[A.node_coordinates] = self.x0
        a[A.node_ids] = self.node_ids
        a[A.sph_node_indexes] = np.arange(n)
        a[A.sph_node_material_index] = self.part_index
        pids = np.array([p for p, _ in self.parts], dtype=np.int64)
        a[A.part_ids] = pids
        a[A.part_ids_unordered] = pids
        a[A.part_ids_cross_references] = np.arange(1, pids.size + 1)
        a[A.part_titles_ids] = pids
        a[A.part_titles] = np.array([t.encode("utf-8", "replace")[:72] for _, t in self.parts])
        pos, vel, acc = _pad3(x), _pad3(point_data["velocity"]), _pad3(point_data["acceleration"])
        if self.shells is not None:
            a[A.element_shell_node_indexes] = self.shells[0]
            a[A.element_shell_part_indexes] = self.shells[1]
            a[A.element_shell_ids] = np.arange(1, self.shells[0].shape[0] + 1)
            pos = np.concatenate([pos, _pad3(shell_x)])
            vel = np.concatenate([vel, _pad3(shell_v)])
            acc = np.concatenate([acc, np.zeros((shell_x.shape[0], 3))])
        a[A.global_timesteps] = np.array([time])
        a[A.node_displacement] = pos[None]    # d3plot's "displacement" holds the coordinates
        a[A.node_velocity] = vel[None]
        a[A.node_acceleration] = acc[None]
        p = point_data["pressure"]
        stress = point_data.get("stress")
        if stress is None:        # a fluid's stress is -p on the diagonal
            stress = np.zeros((n, 6))
            stress[:, :3] = -p[:, None]
        # LS-DYNA's first word of a particle: its material (part) number, negative once deleted
        mat = (self.part_index + 1).astype(float)
        a[A.sph_deletion] = np.where(point_data["active"] > 0, mat, -mat)[None]
        a[A.sph_radius] = point_data["h"][None]
        a[A.sph_pressure] = p[None]
        a[A.sph_stress] = stress[None]
        a[A.sph_effective_plastic_strain] = point_data.get(
            "effective_plastic_strain", np.zeros(n))[None]
        a[A.sph_density] = point_data["density"][None]
        a[A.sph_internal_energy] = point_data["internal_energy"][None]
        a[A.sph_n_neighbors] = point_data["neighbours"][None]
        a[A.sph_mass] = point_data["mass"][None]
        ke, ie, total = energies
        a[A.global_kinetic_energy] = np.array([ke])
        a[A.global_internal_energy] = np.array([ie])
        a[A.global_total_energy] = np.array([total])
        rows = np.array([r[2:] for r in part_rows], dtype=float).reshape(-1, 6)
        mass = rows[:, 5]
        a[A.global_velocity] = (rows[:, 2:5].sum(axis=0) / max(mass.sum(), 1e-300))[None]
        a[A.part_kinetic_energy] = rows[None, :, 0]
        a[A.part_internal_energy] = rows[None, :, 1]
        a[A.part_mass] = mass[None]
        a[A.part_velocity] = (rows[:, 2:5] / np.maximum(mass, 1e-300)[:, None])[None]
        # the geometry and the one state go to a scratch folder, then each is renamed into
        # place (the geometry once)
        tmp = tempfile.mkdtemp(prefix=f".{self.stem}.d3plot.", dir=self.out_dir)
        try:
            base = os.path.join(tmp, "d3plot")
            w.write_d3plot(base, single_file=False)
            self.states += 1
            if self.states == 1 or not os.path.exists(self.path):
                os.replace(base, self.path)
            os.replace(base + "01", f"{self.path}{self.states:02d}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return f"{self.stem}.d3plot{self.states:02d}"
