"""The elastic gate of Antoci, Gallati & Sibilla (2007): a water column behind a rubber
gate clamped at its top, free at its bottom; the deck, its run and the gate tip's
displacement against the measured one (docs/validation.md, *Elastic gate*).

The scene is a quasi-2D slice: a slab of particles NZ layers thick in z between two
symmetry planes, the gate a strip of Belytschko-Tsay shells spanning that slab, every
gate node held in z and in its rotations about x and y (plane strain, bending about z).
"""
from __future__ import annotations

import csv
import os

import numpy as np

from . import cases
from .decks import f10, node_lines

# the rig as the FSI literature cites Antoci et al. (2007): water A wide, H high, behind a
# gate L long and S thick whose free end is at the floor; above the gate the tank wall
A, H, L, S = 0.1, 0.14, 0.079, 0.005
RHO_W, RHO_G, E_G, NU_G = 1000.0, 1100.0, 12.0e6, 0.4
G = 9.81
WALL_TOP = 0.16          # the clamped strip above the gate: the tank wall
GATE_DECK = os.path.join(cases.DECKS, "elastic_gate_3d.k")
TIP_NID = 1              # the gate node at the free end on z = 0
# the sound speed: 4 H / c0 = 8 ms, the period of the column's acoustic ringing (it starts
# at rest with no pressure), well below the gate's dry first period (68 ms), so that it
# does not shake the gate; at no cost: the shells set the step up to DX = 2.5 mm
C0 = 70.0
HEADER = [
    "$ The elastic gate of Antoci, Gallati & Sibilla (2007), Comput. Struct. 85, 879-890:",
    "$ a water column A = 0.1 m wide and H = 0.14 m high (rho 1000) is held by a rubber",
    "$ gate L = 0.079 m long and S = 0.005 m thick (rho 1100, E 12 MPa, nu 0.4, the",
    "$ values the paper gives as cited by the FSI literature; other codes' set-ups use",
    "$ E 10 MPa, nu 0.49) clamped at its top and free at its bottom, which starts at",
    "$ the floor. At t = 0 the water is released (gravity on) and pushes the gate open;",
    "$ the measured horizontal and vertical displacement of the free end over 0-0.4 s",
    "$ is in tests/data/antoci_gate/ (docs/validation.md, *Elastic gate*).",
    "$ The model is a quasi-2D slice: NZ particle layers in z between the symmetry",
    "$ planes z = 0 and z = NZ DX; the gate is a strip of Belytschko-Tsay shells on",
    "$ x = A + S/2 spanning the slab, every node held in z and in its rotations about",
    "$ x and y (plane strain, bending about z), the nodes from y = L up (the clamp and",
    "$ the tank wall above it, up to 0.16 m) held in every DOF. The water meets the",
    "$ gate through *CONTACT_AUTOMATIC_NODES_TO_SURFACE (the particles as slaves, their",
    "$ offset half a spacing plus half the shell's thickness: the lattice touches the",
    "$ gate's face); the floor y = 0 and the back wall x = 0 are symmetry planes; the",
    "$ tank beyond the gate is open. Node 1 is the gate's free end (nodout).",
    "$ The water starts at rest at its reference density (no hydrostatic start): its",
    "$ sound speed c0 = 70 m/s makes the ringing this sets off (period 4 H / c0 = 8 ms)",
    "$ short against the gate's first period (68 ms dry); the shells' step (c = 114 m/s",
    "$ in rubber) is the run's step, so c0 costs nothing here.",
    "$ Units: m, kg, s.",
]


def gate_nodes(nz_layers, dx, ny_gate=16, ny_wall=None):
    """Node ids and positions of the gate strip: rows up y (row 0 the free end at the
    floor, row ny_gate the clamp line y = L, then the wall up to WALL_TOP), two columns
    z = 0 and z = nz_layers dx. Ids count up row by row from 1 (node 1: the tip at z = 0)."""
    wz = nz_layers * dx
    dy = L / ny_gate
    ny_wall = ny_wall or max(1, int(round((WALL_TOP - L) / dy)))
    ys = np.concatenate([np.arange(ny_gate + 1) * dy,
                         L + (np.arange(1, ny_wall + 1)) * (WALL_TOP - L) / ny_wall])
    xg = A + 0.5 * S
    pts = [(xg, y, z) for y in ys for z in (0.0, wz)]
    return np.arange(1, len(pts) + 1), np.array(pts), ys


def gate_cards(nz_layers, dx, ny_gate=16, E=E_G, nu=NU_G):
    """*PART, section, material, nodes, shells, SPCs of the gate strip (part 2)."""
    nid, x, ys = gate_nodes(nz_layers, dx, ny_gate)
    nrow = ys.size
    elems = []
    for r in range(nrow - 1):
        a, b = 2 * r + 1, 2 * r + 2
        elems.append(f"{r + 1:>8d}{2:>8d}{a:>8d}{a + 2:>8d}{b + 2:>8d}{b:>8d}")
    clamped = nid[np.repeat(ys >= L - 1e-12, 2)]
    return ["*PART", "rubber gate", f10(2, 2, 2),
            "*SECTION_SHELL", f10(2, 2, 5.0 / 6.0, 2), f10(S, S, S, S),
            "*MAT_ELASTIC", f10(2, RHO_G, E, nu),
            "*CONTROL_HOURGLASS", f10(1, 0.1),
            "*NODE", node_lines(nid, x).rstrip("\n"),
            "*ELEMENT_SHELL", *elems,
            "$ every gate node: z and the rotations about x and y held (plane strain)",
            "*SET_NODE_LIST_GENERATE", f10(1), f10(1, int(nid[-1])),
            "*BOUNDARY_SPC_SET", f10(1, 0, 0, 0, 1, 1, 1, 0),
            "$ the clamp and the tank wall above it: every DOF held",
            "*SET_NODE_LIST_GENERATE", f10(2), f10(int(clamped[0]), int(clamped[-1])),
            "*BOUNDARY_SPC_SET", f10(2, 0, 1, 1, 1, 1, 1, 1)]


def gate_deck(path, dx=0.005, nz_layers=3, end=0.4, dt_out=0.002, d3_dt=0.02, c0=None,
              ny_gate=16, E=E_G, nu=NU_G, shipped=False):
    """Write the deck (the water a lattice of spacing dx, A/dx x H/dx x nz_layers) and
    return (path, info)."""
    nx, ny = int(round(A / dx)), int(round(H / dx))
    wz = nz_layers * dx
    c0 = c0 or C0
    k0 = RHO_W * c0 * c0 / 7.0
    head = ["*KEYWORD", "*TITLE", "elastic gate dam break (Antoci et al. 2007), quasi-2D"]
    if shipped:
        head += HEADER + [f"$ This deck: DX = {dx:g} m ({nx} x {ny} x {nz_layers} particles), "
                          f"c0 = {c0:.4g} m/s,", f"$ {ny_gate} shells along the gate; "
                          "sphdyna.validation.gate.gate_deck writes it at other DX."]
    lines = head + [
        "*CONTROL_TERMINATION", f10(end),
        "*CONTROL_TIMESTEP", f10(None, 0.9),
        "*CONTROL_SPH", f10(1, None, None, 3),
        "*DATABASE_BINARY_D3PLOT", f10(d3_dt),
        "*DATABASE_GLSTAT", f10(dt_out),
        "*DATABASE_NODOUT", f10(dt_out),
        "*DATABASE_HISTORY_NODE", f10(TIP_NID),
        "*PART", "water", f10(1, 1, 1, 1),
        "*SECTION_SPH", f10(1, 1.2, 0.2, 2.0),
        "*MAT_NULL", f10(1, RHO_W, -1.0e9, 0.0),
        "*EOS_MURNAGHAN", f10(1, 7.0, k0),
        "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, A, H, wz), f10(1, nx, ny, nz_layers),
        "*LOAD_BODY_Y", f10(1, G),
        "*DEFINE_CURVE", f10(1), f"{0.0:>20.6e}{1.0:>20.6e}", f"{1e3:>20.6e}{1.0:>20.6e}",
        "$ floor, back wall and the slab's two faces; tail -> head points into the water",
        "*BOUNDARY_SPH_SYMMETRY_PLANE",
        f10(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
        f10(0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
        f10(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        f10(0.0, 0.0, wz, 0.0, 0.0, wz - 1.0),
        *gate_cards(nz_layers, dx, ny_gate, E, nu),
        "*CONTACT_AUTOMATIC_NODES_TO_SURFACE_TITLE", f10(1) + "water on gate",
        f10(1, 2, 3, 3), f10(), f10(),
        "*END"]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path, dict(dx=dx, n=nx * ny * nz_layers, c0=c0, nz=nz_layers)


def dry_gate_deck(path, accel=20.0, end=0.2, nz_layers=3, dx=0.005):
    """The deck's gate alone (no water) under a sideways body load: accel along +x on every
    node from t = 0, the free end in nodout every 0.5 ms."""
    lines = ["*KEYWORD", "*TITLE", "the elastic gate alone under a sideways body load",
             "*CONTROL_TERMINATION", f10(end), "*CONTROL_TIMESTEP", f10(None, 0.9),
             "*DATABASE_NODOUT", f10(0.0005), "*DATABASE_HISTORY_NODE", f10(TIP_NID),
             *gate_cards(nz_layers, dx),
             "*LOAD_BODY_X", f10(1, -accel),
             "*DEFINE_CURVE", f10(1), f"{0.0:>20.6e}{1.0:>20.6e}", f"{1e3:>20.6e}{1.0:>20.6e}",
             "*END"]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def dry_gate_theory(accel=20.0):
    """(static tip deflection, first period) of the gate as a plane-strain Euler-Bernoulli
    cantilever under the uniform load rho S accel."""
    D = E_G * S ** 3 / (12.0 * (1.0 - NU_G ** 2))
    mu = RHO_G * S
    return mu * accel * L ** 4 / (8.0 * D), 2.0 * np.pi / (1.8751 ** 2 * np.sqrt(D / (mu * L ** 4)))


def dry_gate_response(t, d):
    """(static deflection, period) of a suddenly loaded undamped tip history: half its
    first peak, and the mean spacing of its crossings of that level."""
    static = 0.5 * d.max()
    m = d - static
    k = np.nonzero(np.sign(m[1:]) != np.sign(m[:-1]))[0]
    tc = t[k] - m[k] * (t[k + 1] - t[k]) / (m[k + 1] - m[k])
    return static, 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)


# ------------------------------------------------------------------ measurements


def measured(data_dir):
    """The measured tip displacement: {'dx': (t, d), 'dy': (t, d)} in s and m."""
    out = {}
    for comp in ("dx", "dy"):
        with open(os.path.join(data_dir, f"tip_{comp}.csv")) as fh:
            rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
        vals = np.array([[float(a) for a in r] for r in rows[1:]])
        out[comp] = (vals[:, 0], vals[:, 1])
    return out


def tip_history(out_dir, stem, nid=TIP_NID):
    """(t, dx, dy) of a node from the run's nodout."""
    with open(os.path.join(out_dir, f"{stem}_nodout.csv")) as fh:
        rows = [r for r in csv.DictReader(fh) if int(r["node"]) == nid]
    t = np.array([float(r["time"]) for r in rows])
    return t, np.array([float(r["dx"]) for r in rows]), np.array([float(r["dy"]) for r in rows])


def tip_errors(t, dx, dy, ref, t_end=0.4):
    """Per component: RMS and peak |model - measured| at the measured times up to t_end
    (the model interpolated), the measured peak and the model's peak over 0-t_end."""
    res = {}
    for comp, d in (("dx", dx), ("dy", dy)):
        tm, dm = ref[comp]
        sel = (tm <= min(t_end, t[-1]))
        e = np.interp(tm[sel], t, d) - dm[sel]
        within = t <= t_end
        res[comp] = dict(rms=float(np.sqrt(np.mean(e * e))), peak_err=float(np.abs(e).max()),
                         peak_ref=float(dm.max()), peak=float(d[within].max()),
                         t_peak=float(t[within][np.argmax(d[within])]), n=int(sel.sum()))
    return res


def leaked(out_dir, stem, states):
    """The most particles found on the dry side of the gate at any of the states (t,
    path): beyond its deformed face (x past the edge on z = 0 at their height, less the
    particles' contact offset) and 1 cm above its free end, where none gets but through it."""
    import meshio
    from ..measure.read import read_pvd
    series = read_pvd(os.path.join(out_dir, f"{stem}_surfaces.pvd"))
    worst = 0
    for t, f in states:
        p = meshio.read(f).points
        s = meshio.read(min(series, key=lambda ts: abs(ts[0] - t))[1]).points
        edge = s[s[:, 2] < 1e-9]
        edge = edge[np.argsort(edge[:, 1])]
        above = p[:, 1] > edge[0, 1] + 0.01   # the jet under the free end stays below
        beyond = p[:, 0] > np.interp(p[:, 1], edge[:, 1], edge[:, 0]) + 0.5 * S
        worst = max(worst, int(np.count_nonzero(above & beyond)))
    return worst


def run_gate(out_dir, data_dir, dx=0.005, nz_layers=3, end=0.4, **kw):
    """Write and run the deck, read the tip history and compare it with the measurements."""
    os.makedirs(out_dir, exist_ok=True)
    deck, info = gate_deck(os.path.join(out_dir, "gate.k"), dx=dx, nz_layers=nz_layers,
                           end=end, **kw)
    r = cases.run_deck(deck, out_dir)
    res = dict(run=r, **info)
    if r.ok:
        t, ddx, ddy = tip_history(out_dir, "gate")
        res.update(t=t, dx_tip=ddx, dy_tip=ddy, errors=tip_errors(t, ddx, ddy,
                                                                  measured(data_dir), end),
                   leaked=leaked(out_dir, "gate", r.states))
    return res


def plot_tip(runs, data_dir, path):
    """The tip's dx and dy against time, each run (label -> run_gate result) beside the
    measured points."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ref = measured(data_dir)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, comp, name in zip(axes, ("dx", "dy"), ("horizontal", "vertical")):
        for (label, res), ls in zip(runs.items(), ("-", "--", ":", "-.")):
            ax.plot(res["t"], 1e3 * res[f"{comp}_tip"], ls, lw=1.4, label=label)
        ax.plot(ref[comp][0], 1e3 * ref[comp][1], "o", color="k", ms=4,
                label="experiment (Antoci et al. 2007)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{name} displacement of the free end [mm]")
        ax.set_xlim(0.0, 0.4)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("elastic gate: the free end against the measurement", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def snapshot(out_dir, stem, states, path):
    """The water (coloured by speed) and the gate's edge on z = 0 at a few states, side
    by side (pyvista, off-screen), each panel the slab seen along z."""
    import meshio
    import pyvista as pv
    from ..measure.read import read_pvd
    series = read_pvd(os.path.join(out_dir, f"{stem}_surfaces.pvd"))
    plot = pv.Plotter(shape=(1, len(states)), window_size=(440 * len(states), 250),
                      off_screen=True, border=False)
    for k, (t, f) in enumerate(states):
        plot.subplot(0, k)
        m = meshio.read(f)
        cloud = pv.PolyData(m.points)
        cloud["speed [m/s]"] = np.linalg.norm(m.point_data["velocity"], axis=1)
        plot.add_mesh(cloud, scalars="speed [m/s]", clim=(0.0, 1.5), point_size=4,
                      render_points_as_spheres=True, cmap="viridis",
                      show_scalar_bar=k == len(states) - 1,
                      scalar_bar_args=dict(position_x=0.45, position_y=0.6, width=0.5,
                                           height=0.15, title_font_size=11,
                                           label_font_size=10, fmt="%.1f", n_labels=4))
        s = meshio.read(min(series, key=lambda ts: abs(ts[0] - t))[1])
        edge = s.points[s.points[:, 2] < 1e-9]
        edge = edge[np.argsort(edge[:, 1])] + [0.0, 0.0, 0.02]
        plot.add_mesh(pv.lines_from_points(edge), color="firebrick", line_width=5)
        plot.add_text(f"t = {t:.2f} s", font_size=9)
        plot.camera.focal_point = (0.18, 0.08, 0.0)
        plot.camera.position = (0.18, 0.08, 1.0)
        plot.camera.up = (0.0, 1.0, 0.0)
        plot.enable_parallel_projection()
        plot.camera.parallel_scale = 0.09
    plot.screenshot(path)
    plot.close()


def run_all(out, data_dir, img_dir=None):
    """The figures of docs/validation.md, *Elastic gate*: DX 5 and 2.5 mm, and at 5 mm the
    other codes' rubber (E 10 MPa, nu 0.49); the pictures in img_dir."""
    runs = {"DX 5 mm": run_gate(os.path.join(out, "dx5"), data_dir, dx=0.005),
            "DX 2.5 mm": run_gate(os.path.join(out, "dx2.5"), data_dir, dx=0.0025),
            "DX 5 mm, E 10 MPa, nu 0.49": run_gate(os.path.join(out, "dx5_e10"), data_dir,
                                                   dx=0.005, E=10.0e6, nu=0.49)}
    for label, res in runs.items():
        e = res.get("errors")
        if e is None:
            print(f"{label}: failed: {res['run'].message}")
            continue
        print(f"{label}: {res['n']} particles, {res['run'].cycles} cycles, "
              f"{res['run'].engine_wall:.0f} s, leaked {res['leaked']}")
        for comp in ("dx", "dy"):
            c = e[comp]
            print(f"  {comp}: RMS {1e3 * c['rms']:.2f} mm, peak error {1e3 * c['peak_err']:.2f}"
                  f" mm, peak {1e3 * c['peak']:.2f} mm at {c['t_peak']:.3f} s (measured "
                  f"{1e3 * c['peak_ref']:.2f} mm)")
    if img_dir:
        ok = {k: v for k, v in runs.items() if "t" in v}
        plot_tip(ok, data_dir, os.path.join(img_dir, "validation_elastic_gate.png"))
        fine = runs["DX 2.5 mm"]
        if "t" in fine:
            pick = [min(fine["run"].states, key=lambda s: abs(s[0] - t))
                    for t in (0.0, 0.1, 0.2, 0.4)]
            snapshot(fine["run"].out_dir, "gate", pick,
                     os.path.join(img_dir, "validation_elastic_gate_states.png"))
    return runs


if __name__ == "__main__":
    import sys
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    run_all(sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "validation", "gate"),
            os.path.join(here, "tests", "data", "antoci_gate"),
            os.path.join(here, "docs", "img"))
