"""The run as a user sees it: output files, ParaView, exit codes, conservation."""
import csv
import json
import os
import shutil
import subprocess
import textwrap

import meshio
import numpy as np
import pytest

from deckgen import f10
from cli import sphdyna, read_pvd

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
NAMES = ["h", "density", "pressure", "velocity", "displacement", "acceleration", "mass",
         "part_id", "internal_energy", "neighbours", "div_v", "strain_rate", "nearest_distance"]


@pytest.fixture(scope="module")
def dam_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam")
    r = sphdyna("run", os.path.join(ROOT, "decks", "dam_break_2d.k"), "--out", out,
                "-p", "NX=12", "--end-time", "0.05")
    assert r.returncode == 0, r.stderr
    return out, r


def test_series_has_every_state_and_stable_names(dam_run):
    out, _ = dam_run
    states = read_pvd(out / "dam_break_2d.pvd")
    times = [t for t, _ in states]
    # D3PLOT DT = 0.02 over 0.05: as LS-DYNA, each state at the first cycle at or past
    # t = 0, 0.02, 0.04 and the end, with that cycle's own time (the step is never
    # shortened for output): within one step after the requested time
    dt = max(float(r["dt"]) for r in csv.DictReader(open(out / "dam_break_2d_glstat.csv")))
    assert times[0] == 0.0 and len(times) == 4
    for t, want in zip(times, [0.0, 0.02, 0.04, 0.05]):
        assert want <= t < want + dt * 1.000001, (t, want, dt)
    assert not (out / "dam_break_2d.partial.pvd").exists()
    # written raw appended binary (ParaView reads it: test_paraview_reads_the_series)
    with open(states[-1][1], "rb") as fh:
        assert b'<AppendedData encoding="raw">' in fh.read()
    for _, f in states:
        m = meshio.read(f)
        assert set(NAMES) <= set(m.point_data)
        n = m.points.shape[0]
        assert n == 12 * 24
        assert m.point_data["h"].shape == (n,) and np.all(m.point_data["h"] > 0)
        assert m.point_data["strain_rate"].shape == (n, 6)
        assert m.point_data["velocity"].shape == (n, 3)
        # a 2D run stays in the x-y plane
        assert np.all(m.points[:, 2] == 0) and np.all(m.point_data["velocity"][:, 2] == 0)
    first = meshio.read(states[0][1])
    # h0 = CSLH * spacing on a lattice (CSLH 1.3, spacing L/12)
    assert np.allclose(first.point_data["h"], 1.3 * 0.146 / 12, rtol=1e-12)
    assert np.allclose(first.point_data["mass"].sum(), 1000 * 0.146 * 0.292, rtol=1e-12)


def test_glstat_rows(dam_run):
    out, _ = dam_run
    import csv
    rows = list(csv.DictReader(open(out / "dam_break_2d_glstat.csv")))
    t = np.array([float(r["time"]) for r in rows])
    dt = np.array([float(r["dt"]) for r in rows])
    # *DATABASE_GLSTAT 0.01: a row at the first cycle at or past t = 0, 0.01, ..., 0.05
    want = np.arange(6) * 0.01
    assert len(t) == 6 and t[0] == 0.0
    assert np.all(t >= want) and np.all(t[1:] < want[1:] + dt[1:] * 1.000001), (t, dt)
    mass = np.array([float(r["total_mass"]) for r in rows])
    assert np.all(mass == mass[0])
    ke = np.array([float(r["kinetic_energy"]) for r in rows])
    assert ke[0] == 0 and np.all(ke[1:] > 0)
    # the collapsing column turns potential energy into kinetic energy
    pe = np.array([float(r["potential_energy"]) for r in rows])
    assert pe[-1] < pe[0]


@pytest.mark.skipif(shutil.which("pvpython") is None and not os.environ.get("CI"),
                    reason="pvpython not installed (make test installs it)")
def test_paraview_reads_the_series(dam_run, tmp_path):
    out, _ = dam_run
    script = tmp_path / "probe.py"
    script.write_text(textwrap.dedent(f"""
        from paraview.simple import PVDReader
        r = PVDReader(FileName={str(out / 'dam_break_2d.pvd')!r})
        r.UpdatePipelineInformation()
        times = list(r.TimestepValues)
        names = list(r.PointData.keys())
        r.UpdatePipeline(times[-1])
        n = r.GetDataInformation().GetNumberOfPoints()
        rng = r.PointData['h'].GetRange()
        import json
        print("RESULT" + json.dumps({{"times": times, "names": names, "n": n, "h": rng}}))
    """))
    r = subprocess.run(["pvpython", "--force-offscreen-rendering", str(script)],
                       capture_output=True, text=True, timeout=300)
    line = [l for l in r.stdout.splitlines() if l.startswith("RESULT")]
    assert line, r.stdout + r.stderr
    res = json.loads(line[0][6:])
    # ParaView reads the states' own times, exactly as the PVD lists them
    assert res["times"] == pytest.approx([t for t, _ in read_pvd(out / "dam_break_2d.pvd")],
                                         rel=1e-15, abs=0)
    assert len(res["times"]) == 4 and 0.05 <= res["times"][-1] < 0.051
    assert "h" in res["names"] and "pressure" in res["names"]
    assert res["n"] == 12 * 24
    assert res["h"][0] > 0


def free_cloud_deck(tmp_path, n=6, spacing=0.1, vel=(0.3, -0.2, 0.1), seed=0, extra=""):
    """A cube of water with random initial velocities and no walls or loads."""
    rng = np.random.default_rng(seed)
    g = (np.arange(n) + 0.5) * spacing
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    pts += rng.uniform(-0.1, 0.1, pts.shape) * spacing
    nid = np.arange(1, pts.shape[0] + 1)
    v = rng.normal(0, 1, pts.shape) * 0.5 + np.array(vel)
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(0.05),
             "*DATABASE_BINARY_D3PLOT", f10(0.05), "*DATABASE_GLSTAT", f10(0.005),
             "*PART", "cloud", f10(1, 1, 1, 1), "*SECTION_SPH", f10(1, 1.3),
             "*MAT_NULL", f10(1, 1000.0, -1e9, 0.01),
             "*EOS_MURNAGHAN", f10(1, 7.0, 1000.0 * 20.0 ** 2 / 7),
             "*NODE"]
    lines += [f"{i:>8d}{a:>16.8e}{b:>16.8e}{c:>16.8e}" for i, (a, b, c) in zip(nid, pts)]
    lines += ["*ELEMENT_SPH"] + [f"{i:>8d}{1:>8d}{-spacing ** 3:>16.8e}" for i in nid]
    lines += ["*INITIAL_VELOCITY_NODE"]
    lines += [f10(int(i), float(a), float(b), float(c)) for i, (a, b, c) in zip(nid, v)]
    lines += [extra, "*END"]
    p = tmp_path / "cloud.k"
    p.write_text("\n".join(lines) + "\n")
    return p, v, pts


def test_momentum_conserved_without_walls_or_loads(tmp_path):
    deck, v0, _ = free_cloud_deck(tmp_path)
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    import csv
    rows = list(csv.DictReader(open(tmp_path / "o" / "cloud_glstat.csv")))
    m = 1000 * 0.1 ** 3
    # the deck carries the velocities to 10 columns, so the reference is the state at t = 0
    p0 = np.array([float(rows[0][f"momentum_{a}"]) for a in "xyz"])
    assert np.allclose(p0, m * v0.sum(axis=0), rtol=1e-3)
    scale = m * np.abs(v0).sum()
    # a row at the first cycle at or past each 0.005 (steps of up to 0.0085 here skip some)
    times = [float(r["time"]) for r in rows]
    assert len(rows) >= 6 and times[-1] >= 0.05 and np.all(np.diff(times) > 0), times
    for row in rows:
        p = np.array([float(row[f"momentum_{a}"]) for a in "xyz"])
        assert np.all(np.abs(p - p0) <= 1e-12 * scale), (row["time"], p - p0)
        assert float(row["total_mass"]) == float(rows[0]["total_mass"])  # exactly
    assert float(rows[0]["total_mass"]) == pytest.approx(m * 216, rel=1e-14)
    last = meshio.read(sorted((tmp_path / "o").glob("cloud_*.vtu"))[-1])
    # the pressure and viscosity did act (the run is not trivially free flight)
    assert np.abs(last.point_data["acceleration"]).max() > 1.0


def test_uniform_expansion_follows_deriv0_law(tmp_path):
    """v = a x, no pressure: x(t) = x0 (1 + a t), so DERIV = 0 must give h = h0 (1 + a t)."""
    n, dx, a = 14, 0.1, 2.0
    g = (np.arange(n) - (n - 1) / 2) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    nid = np.arange(1, pts.shape[0] + 1)
    T = 0.25
    lines = ["*KEYWORD", "*CONTROL_TERMINATION", f10(T), "*CONTROL_SPH", f10(1, None, None, 2),
             "*CONTROL_BULK_VISCOSITY", f10(1e-20, 1e-20),
             "*DATABASE_BINARY_D3PLOT", f10(T / 5), "*PART", "cloud", f10(1, 1, 1, 1),
             "*SECTION_SPH", f10(1, 1.2, 0.2, 5.0),
             "*MAT_NULL", f10(1, 1.0, -1e9),
             # p = 0 everywhere: a pressureless dust, so the velocity field stays a x
             "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 0.0), f10(0.0, 0.0), "*NODE"]
    lines += [f"{i:>8d}{x:>16.8e}{y:>16.8e}{0.0:>16.8e}" for i, (x, y, _) in zip(nid, pts)]
    lines += ["*ELEMENT_SPH"] + [f"{i:>8d}{1:>8d}{dx * dx:>16.8e}" for i in nid]
    lines += ["*INITIAL_VELOCITY_NODE"]
    lines += [f10(int(i), float(a * x), float(a * y), 0.0) for i, (x, y, _) in zip(nid, pts)]
    lines += ["*END"]
    deck = tmp_path / "expand.k"
    deck.write_text("\n".join(lines) + "\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    h0 = 1.2 * dx
    # the step of each state (glstat rows are written with the states here)
    step = {float(r["time"]): float(r["dt"])
            for r in csv.DictReader(open(tmp_path / "o" / "expand_glstat.csv"))}
    for t, f in read_pvd(tmp_path / "o" / "expand.pvd"):
        m = meshio.read(f)
        x0 = m.points[:, :2] - m.point_data["displacement"][:, :2]
        # interior: the kernel support is complete (3 h0 from the edge of the cloud)
        inner = np.all(np.abs(x0) < g.max() - 2.5 * h0, axis=1)
        assert inner.sum() >= 16
        hx = h0 * (1 + a * t)
        err = np.abs(m.point_data["h"][inner] / hx - 1).max()
        # the SPH div v on this lattice is within 1 % of the exact 2a/(1+at) (checked against
        # the oracle below), so h may lag by at most (1/2) 1 % x 2 ln(1 + a t) = 0.4 %
        assert err < 0.005 * np.log(1 + a * t) / np.log(1.5) + 1e-12, (t, err)
        # the SPH estimate of div v against a brute-force numpy sum over all pairs
        # sum_j (m_j / rho_j) (v_j - v_i) . grad_i W(r, (h_i + h_j)/2), cubic spline
        xy, vel = m.points[:, :2], m.point_data["velocity"][:, :2]
        h, mass, rho = m.point_data["h"], m.point_data["mass"], m.point_data["density"]
        d = xy[:, None, :] - xy[None, :, :]
        r = np.linalg.norm(d, axis=2)
        hij = 0.5 * (h[:, None] + h[None, :])
        q = r / hij
        dwdq = np.where(q < 1, -3 * q + 2.25 * q * q, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
        with np.errstate(invalid="ignore", divide="ignore"):
            gradw = (10 / (7 * np.pi * hij ** 3) * dwdq / r)[:, :, None] * d
        gradw[r == 0] = 0.0
        dv = vel[None, :, :] - vel[:, None, :]
        oracle = np.einsum("j,ijk,ijk->i", mass / rho, dv, gradw)
        # the engine's div v is that of the step's predicted state, divided by its predicted
        # density; the output carries the corrected state: they differ by O((a dt)^2) with
        # dt the whole step that ends at the state (as LS-DYNA, states are not landed on by
        # a shortened step), measured 2.2 (a dt)^2 here
        tol = 3.0 * (a * step[t]) ** 2
        assert np.allclose(m.point_data["div_v"][inner], oracle[inner], rtol=tol), (t, tol)


def test_blow_up_stops_cleanly_and_keeps_written_states(tmp_path):
    """TSSFAC far above 1: the run must detect the blow-up, exit 3 with one line, and leave
    a PVD that lists only complete states."""
    deck = os.path.join(ROOT, "decks", "unstable_tssfac.k")
    assert "                 6.0\n" in open(deck).read()
    r = sphdyna("run", deck, "--out", tmp_path / "o", "-p", "NX=10")
    assert r.returncode == 3, (r.returncode, r.stderr[-2000:])
    err = [l for l in r.stderr.splitlines() if l.startswith("sphdyna: error")]
    assert len(err) == 1 and "unstable" in err[0] and "TSSFAC" in err[0]
    assert "Traceback" not in r.stderr
    # a failed run leaves no <stem>.pvd (a build tool sees it unfinished); its states are
    # listed in the partial PVD the message names
    assert not (tmp_path / "o" / "unstable_tssfac.pvd").exists()
    partial = tmp_path / "o" / "unstable_tssfac.partial.pvd"
    assert str(partial) in err[0]
    states = read_pvd(partial)
    assert len(states) >= 1
    for _, f in states:
        m = meshio.read(f)
        assert np.all(np.isfinite(m.point_data["velocity"]))
    assert not list((tmp_path / "o").glob("*.part"))


@pytest.mark.slow
def test_dam_break_leaves_no_layer_on_the_floor(tmp_path):
    """A surge driven onto a symmetry plane must not leave particles lying on it: without the
    wall pairs' gradient floor, 26 of 800 particles of this run ended within 0.05 dx of the
    floor (their ghosts sit on them and push nothing), the fluid riding on them."""
    r = sphdyna("run", os.path.join(ROOT, "decks", "dam_break_2d.k"), "--out", tmp_path,
                "-p", "NX=20", "--end-time", "0.3")
    assert r.returncode == 0, r.stderr
    _, last = read_pvd(tmp_path / "dam_break_2d.pvd")[-1]
    y = meshio.read(last).points[:, 1]
    dx = 0.146 / 20
    assert np.sum(y < 0.05 * dx) <= 2
    assert y.min() >= 0.0
