"""Solid validation cases: decks, runs and their measures (used by `make validate` and the
tests, one code path for both)."""
from __future__ import annotations

import csv
import os

import numpy as np

from . import cases
from .decks import f10

E, NU, RO = 200.0e9, 0.3, 7850.0
#: the longitudinal (uniaxial-strain) wave speed of the steel bar: 5856 m/s
C_L = float(np.sqrt(E * (1 - NU) / ((1 + NU) * (1 - 2 * NU)) / RO))
RINGS_DECK = os.path.join(cases.DECKS, "rubber_rings_2d.k")
UNIT_DECK = os.path.join(cases.ROOT, "tests", "decks", "unit_test_2d.k")


def bar_deck(path, nx=240, ny=4, dx=0.005, v0=1.0, end=1.2e-4, dt_out=2.0e-5):
    """A steel strip 1.2 m long, ny particles high between symmetry planes (uniaxial
    strain); its left 0.1 m moves at v0 into the rest at t = 0."""
    H = ny * dx
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(end), "*CONTROL_SPH",
             f10(1, None, None, 2), "*DATABASE_BINARY_D3PLOT", f10(dt_out),
             "*DATABASE_GLSTAT", f10(dt_out / 4), "*PART", "bar", f10(1, 1, 1),
             "*SECTION_SPH", f10(1, 1.2), "*MAT_ELASTIC", f10(1, RO, E, NU),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, nx * dx, H, 1.0), f10(1, nx, ny, 1),
             "*DEFINE_BOX", f10(1, -1.0, 0.1, -1.0, 1.0, -1.0, 1.0),
             "*INITIAL_VELOCITY", f10(0, 0, 1), f10(v0),
             "*BOUNDARY_SPH_SYMMETRY_PLANE", f10(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
             f10(0.0, H, 0.0, 0.0, H - 1.0, 0.0), "*END"]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def mode_deck(path, nx=120, ny=4, dx=0.01):
    """The same free bar in its first mode, v = cos(pi x / L), run for a quarter period."""
    L = nx * dx
    nid, lines, vel = 0, [], []
    for j in range(ny):
        for i in range(nx):
            nid += 1
            x, y = (i + 0.5) * dx, (j + 0.5) * dx
            lines.append(f"{nid:>8d}{x:>16.8e}{y:>16.8e}")
            vel.append(f10(nid, float(np.cos(np.pi * x / L))))
    quarter = 0.25 * 2 * L / C_L
    deck = ["*KEYWORD", "*CONTROL_TERMINATION", f10(quarter), "*CONTROL_SPH",
            f10(1, None, None, 2), "*DATABASE_BINARY_D3PLOT", f10(quarter / 4),
            "*DATABASE_GLSTAT", f10(quarter / 20), "*PART", "bar", f10(1, 1, 1),
            "*SECTION_SPH", f10(1, 1.2), "*MAT_ELASTIC", f10(1, RO, E, NU),
            "*BOUNDARY_SPH_SYMMETRY_PLANE", f10(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            f10(0.0, ny * dx, 0.0, 0.0, ny * dx - 1.0, 0.0), "*NODE", *lines,
            "*ELEMENT_SPH", *(f"{k:>8d}{1:>8d}{RO * dx * dx:>16.8e}" for k in range(1, nid + 1)),
            "*INITIAL_VELOCITY_NODE", *vel, "*END"]
    with open(path, "w") as fh:
        fh.write("\n".join(deck) + "\n")
    return path


def front(points, vx, v0):
    """x where the right-going front is half way up: the moving and the resting part have the
    same impedance, so the bar behind the front moves at v0/2; the front is where v0/4."""
    order = np.argsort(points[:, 0])
    x, v = points[order, 0], vx[order]
    xs = np.unique(np.round(x, 9))
    vc = np.array([v[np.isclose(x, c)].mean() for c in xs])
    k = np.flatnonzero(vc >= 0.25 * v0)[-1]
    return xs[k] + (xs[k + 1] - xs[k]) * (vc[k] - 0.25 * v0) / (vc[k] - vc[k + 1])


def wave_speed(states, t1=4e-5, t2=1e-4):
    """The front's speed between the states nearest t1 and t2 (the start-up cancels)."""
    pos = {}
    for t, f in states:
        pts, pd = cases.read_state(f)
        pos[t] = front(pts, pd["velocity"][:, 0], 1.0)
    ts = sorted(pos)
    a = min(ts, key=lambda t: abs(t - t1))
    b = min(ts, key=lambda t: abs(t - t2))
    return (pos[b] - pos[a]) / (b - a)


def glstat(out_dir, stem):
    with open(os.path.join(out_dir, f"{stem}_glstat.csv")) as fh:
        return list(csv.DictReader(fh))


def energy_drift(rows):
    te = np.array([float(r["total_energy"]) for r in rows])
    return float(np.max(np.abs(te - te[0])) / te[0])


def run_rings(out_dir, eps):
    """The rubber rings with artificial stress eps (0 = off): the run, its last state."""
    r = cases.run_deck(RINGS_DECK, out_dir, params={"AS": str(eps)})
    last = cases.read_state(r.states[-1][1]) if r.states else (None, None)
    return r, last


def run_all(out):
    """Every solid case of the validation page; each result a dict of figures."""
    res = {}
    d = os.path.join(out, "solids")
    os.makedirs(d, exist_ok=True)
    r = cases.run_deck(bar_deck(os.path.join(d, "bar.k")), os.path.join(d, "bar"))
    res["wave"] = dict(run=r, speed=wave_speed(r.states) if r.ok else float("nan"))
    r = cases.run_deck(mode_deck(os.path.join(d, "mode.k")), os.path.join(d, "mode"))
    rows = glstat(r.out_dir, "mode") if r.ok else []
    res["mode"] = dict(run=r, drift=energy_drift(rows) if rows else float("nan"),
                       ke=float(rows[-1]["kinetic_energy"]) / float(rows[0]["kinetic_energy"])
                       if rows else float("nan"))
    r = cases.run_deck(UNIT_DECK, os.path.join(d, "unit"))
    rows = glstat(r.out_dir, "unit_test_2d") if r.ok else []
    unit = dict(run=r)
    if rows:
        _, pd = cases.read_state(r.states[-1][1])
        ke0 = float(rows[0]["kinetic_energy"])
        unit.update(ke0=ke0, ke=float(rows[-1]["kinetic_energy"]),
                    wp=float(rows[-1]["plastic_work"]), drift=energy_drift(rows),
                    rebound=float(np.mean(pd["velocity"][:, 0])),
                    epsp=float(pd["effective_plastic_strain"].max()), cycles=r.cycles)
    res["unit"] = unit
    res["rings"] = {eps: run_rings(os.path.join(d, f"rings_{eps}"), eps) for eps in (0.0, 0.3)}
    return res
