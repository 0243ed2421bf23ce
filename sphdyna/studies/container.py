"""Measurements on a container run: fluid height, the hydrostatic height, neighbours, pressure.

The fluid height (our choice, docs/studies.md): **H_s = the height below which 99.5 % of the
fluid's mass lies, plus half the initial lattice spacing dx/2**. A particle is the centre of
a cell dx high, so the top of a still, flat lattice is its top row + dx/2 (at t = 0 this gives
the box height exactly). The mass quantile rather than the highest particle makes H_s blind
to the few particles (up to 0.5 % of the mass) that a splash throws up; the highest particle
top (max + dx/2) is reported beside it.

The expected height of a column of initial depth H0 and reference density RO, settled under
gravity g with the Murnaghan (Tait) EOS p = K0 ((rho/RO)^GAMMA - 1): the bottom pressure is
the weight p_b = RO g H0 (mass is conserved) and dz = dp / (rho(p) g), so

    H_exp = K0 / (RO g) * GAMMA / (GAMMA - 1) * ((1 + p_b/K0)^((GAMMA-1)/GAMMA) - 1)
          = H0 (1 - g H0 / (2 c0^2)) + O((g H0/c0^2)^2),     c0^2 = GAMMA K0 / RO

(here the two differ by 1.3e-4 H0).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..io.render import read_pvd

HEIGHT_QUANTILE = 0.995


# ---------------------------------------------------------------------------- the deck
@dataclass
class Physics:
    dim: int          # 2 or 3
    up: int           # the vertical axis: 1 (y) in 2D, 2 (z) in 3D
    rho0: float
    g: float
    gamma: float
    k0: float

    @property
    def c0(self):
        return math.sqrt(self.gamma * self.k0 / self.rho0)


def deck_physics(deck, overrides=None) -> Physics:
    """RO, g, GAMMA, K0 of a one-part Murnaghan container deck."""
    from ..deck import read_deck
    scene = read_deck(deck, overrides=overrides or {}, for_run=False)
    part = scene.parts[min(scene.parts)]
    mat = scene.materials[part.mid]
    eos = scene.eos[part.eosid]
    dim = 2 if scene.sph.idim == 2 else 3
    up = dim - 1
    g = 0.0
    t_end = scene.termination.endtim if scene.termination else 0.0
    for lb in scene.body_loads:
        if lb.dof != up:
            continue
        cv = scene.curves.get(lb.lcid)
        val = 1.0 if cv is None else float(np.interp(t_end, cv.abscissa(), cv.sfo * (cv.o + cv.offo)))
        g += lb.sf * val
    return Physics(dim=dim, up=up, rho0=float(mat.ro), g=float(g),
                   gamma=float(getattr(eos, "gamma")), k0=float(getattr(eos, "k0")))


def expected_height(h0, ph: Physics):
    """(exact Tait hydrostatic height, its linearisation H0 (1 - g H0 / (2 c0^2)))."""
    pb = ph.rho0 * ph.g * h0
    gm = ph.gamma
    exact = ph.k0 / (ph.rho0 * ph.g) * gm / (gm - 1.0) * ((1.0 + pb / ph.k0) ** ((gm - 1.0) / gm) - 1.0)
    linear = h0 * (1.0 - ph.g * h0 / (2.0 * ph.c0 ** 2))
    return exact, linear


# ---------------------------------------------------------------------------- a state
def lattice_spacing(up_coords):
    """The spacing of the initial lattice along the vertical: smallest gap between rows."""
    rows = np.unique(np.round(np.asarray(up_coords, dtype=float), 12))
    if rows.size < 2:
        raise ValueError("one row of particles: no lattice spacing")
    return float(np.diff(rows).min())


def fluid_height(up_coords, mass, dx, q=HEIGHT_QUANTILE):
    """The height below which the fraction q of the mass lies, plus dx/2."""
    z = np.asarray(up_coords, dtype=float)
    m = np.asarray(mass, dtype=float)
    order = np.argsort(z, kind="stable")
    cm = np.cumsum(m[order])
    k = int(np.searchsorted(cm, q * cm[-1] * (1.0 - 1e-12)))
    return float(z[order[min(k, z.size - 1)]] + 0.5 * dx)


def top_height(up_coords, dx):
    return float(np.max(up_coords) + 0.5 * dx)


@dataclass
class State:
    t: float
    height: float
    top: float
    nb_mean: dict            # part id -> mean neighbour count
    nb_min: dict             # part id -> minimum neighbour count
    h_min: float
    h_max: float
    ke: float
    bottom: float            # the lowest particle centre


@dataclass
class Run:
    """The measurements of one container run."""
    name: str
    deck: str
    out_dir: str
    physics: Physics
    n: int = 0
    dx: float = 0.0
    h0: float = 0.0          # initial fluid height (measured at t = 0)
    h_exp: float = 0.0       # expected hydrostatic height (exact Tait)
    h_lin: float = 0.0       # its linearisation
    states: list = field(default_factory=list)
    depth: np.ndarray | None = None     # final state: H_s - y of every particle
    pressure: np.ndarray | None = None  # final state: pressure of every particle
    wall_s: float = float("nan")
    cycles: int = 0
    stderr: str = ""
    returncode: int = 0

    @property
    def final(self) -> State:
        return self.states[-1]

    @property
    def pressure_slope(self):
        """d p / d depth of the final state over the upper 80 % of the column, / (RO g)."""
        inner = self.depth < 0.8 * self.final.height
        if inner.sum() < 2:
            return float("nan")
        slope = np.polyfit(self.depth[inner], self.pressure[inner], 1)[0]
        return float(slope / (self.physics.rho0 * self.physics.g))

    @property
    def error(self):
        """Relative error of the final height against the hydrostatic height."""
        return (self.final.height - self.h_exp) / self.h_exp

    def warnings(self):
        from ..runner import log_lines
        return [ln for ln in log_lines(self.stderr) if ln.startswith("warning:")]


def measure(name, deck, out_dir, overrides=None) -> Run:
    """Read every state of DIR/<deck stem>.pvd and measure it."""
    import meshio
    ph = deck_physics(deck, overrides)
    stem = os.path.splitext(os.path.basename(deck))[0]
    series = read_pvd(os.path.join(out_dir, f"{stem}.pvd"))
    run = Run(name=name, deck=deck, out_dir=out_dir, physics=ph)
    for k, (t, path) in enumerate(series):
        m = meshio.read(path)
        pd = m.point_data
        z = np.asarray(m.points[:, ph.up], dtype=float)
        mass = np.asarray(pd["mass"], dtype=float)
        if k == 0:
            run.n = z.size
            run.dx = lattice_spacing(z)
            run.h0 = fluid_height(z, mass, run.dx)
            run.h_exp, run.h_lin = expected_height(run.h0, ph)
        pid = np.asarray(pd["part_id"]).astype(np.int64)
        nb = np.asarray(pd["neighbours"], dtype=float)
        parts = np.unique(pid)
        v = np.asarray(pd["velocity"], dtype=float)
        st = State(t=float(t), height=fluid_height(z, mass, run.dx), top=top_height(z, run.dx),
                   nb_mean={int(p): float(nb[pid == p].mean()) for p in parts},
                   nb_min={int(p): int(nb[pid == p].min()) for p in parts},
                   h_min=float(np.min(pd["h"])), h_max=float(np.max(pd["h"])),
                   ke=float(0.5 * np.sum(mass * np.sum(v * v, axis=1))),
                   bottom=float(np.min(z)))
        run.states.append(st)
        if k == len(series) - 1:
            run.depth = st.height - z
            run.pressure = np.asarray(pd["pressure"], dtype=float)
    return run
