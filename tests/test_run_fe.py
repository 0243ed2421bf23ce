"""A deck of deformable structures alone, run by `sphdyna run` as a user runs it: the shell
cantilever of tests/decks/fe_cantilever.k (no SPH particle) steps at the elements' own
critical step, keeps its energy in glstat, swings with Euler-Bernoulli's first period in
the surfaces series, and a contact with a deformable part's nodes as slaves is refused."""
import csv
import os
import shutil
import subprocess

import meshio
import numpy as np
import pytest

from cli import read_pvd, sphdyna

DECKS = os.path.join(os.path.dirname(__file__), "decks")
L, T, E, RHO = 0.5, 0.01, 2.0e11, 7850.0


def _deck(tmp_path, extra):
    text = open(os.path.join(DECKS, "fe_cantilever.k")).read()
    p = tmp_path / "fe_cantilever.k"
    p.write_text(text.replace("*END", extra + "*END"))
    return p


def test_cantilever_deck_runs_alone_with_euler_bernoulli_period(tmp_path):
    """States every 0.5 ms over 0.04 s; the tip's z displacement crosses zero each half
    period. Euler-Bernoulli 2 pi / (1.8751^2 sqrt(E t^2 / (12 rho L^4))) = 0.030661 s;
    measured 0.030769 s, +0.35 % (as FEModel's own loop in tests/test_fe_build.py: the
    shells' scaled rotary inertia and one-point quadrature); band 3 %, the bar for a
    formulation against theory."""
    deck = _deck(tmp_path, "*DATABASE_BINARY_D3PLOT\n    0.0005\n*DATABASE_GLSTAT\n"
                           "    0.0005\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    states = read_pvd(tmp_path / "o" / "fe_cantilever_surfaces.pvd")
    assert len(states) >= 80
    ts, z = [], []
    for t, f in states:
        m = meshio.read(f)
        tip = np.isclose(m.points[:, 0] - m.point_data["displacement"][:, 0], L)
        ts.append(t)
        z.append(m.point_data["displacement"][tip, 2].mean())
    ts, z = np.array(ts), np.array(z)
    k = np.nonzero(np.sign(z[1:]) != np.sign(z[:-1]))[0]
    k = k[ts[k] > 0]                          # the start itself is a zero
    tc = ts[k] - z[k] * (ts[k + 1] - ts[k]) / (z[k + 1] - z[k])
    period = 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)
    ref = 2 * np.pi / (1.8751 ** 2 * np.sqrt(E * T ** 2 / 12.0 / (RHO * L ** 4)))
    print(f"period {period:.6f} s, Euler-Bernoulli {ref:.6f} s, {period / ref - 1:+.3%}")
    assert abs(period / ref - 1.0) < 0.03, (period, ref)
    # the cells and their arrays: 32 quads of the one part, mid-surface stress and the rest
    m = meshio.read(states[-1][1])
    assert [c.type for c in m.cells] == ["quad"] and len(m.cells[0].data) == 32
    for name in ("part_id", "stress_mid", "von_mises", "thickness", "effective_plastic_strain"):
        assert name in m.cell_data, name
    assert np.allclose(m.cell_data["thickness"][0], T)
    assert np.all(m.cell_data["von_mises"][0] > 0)
    rows = list(csv.DictReader(open(tmp_path / "o" / "fe_cantilever_glstat.csv")))
    # kinetic + internal + hourglass against the start: the element's own balance is 3e-7
    ratio = np.array([float(w["energy_ratio"]) for w in rows])
    assert np.abs(ratio - 1.0).max() < 1e-5, ratio
    ke = np.array([float(w["kinetic_energy"]) for w in rows])
    assert ke[0] > 0 and ke.min() < 0.05 * ke[0]       # it swings: kinetic to internal
    # the step is TSSFAC x the shells' critical step: L_s / c, c = sqrt(E / (rho (1 - nu^2)))
    dt = float(rows[-1]["dt"])
    ls = min(L / 16, 0.0625 / 2)
    assert abs(dt / (0.9 * ls / np.sqrt(E / RHO)) - 1.0) < 1e-9


def test_contact_with_a_deformable_part_as_slave_is_refused(tmp_path):
    deck = _deck(tmp_path, "*CONTACT_AUTOMATIC_NODES_TO_SURFACE\n"
                           "         1         1         3         3\n\n\n")
    r = sphdyna("check", deck)
    assert r.returncode == 2, r.stderr
    assert "contact with deformable part 1 as slave: FE nodes as slaves" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.slow
def test_a_restarted_structure_run_is_the_straight_run(tmp_path):
    """Run to 0.02 s, restart to 0.04 s: every surfaces state and glstat row is the
    uninterrupted run's, bit for bit (the checkpoint holds the elements' stresses and the
    nodes' velocities at the half step)."""
    deck = _deck(tmp_path, "*DATABASE_BINARY_D3PLOT\n    0.0025\n*DATABASE_BINARY_D3DUMP\n"
                           "      1000\n")
    a, b = tmp_path / "a", tmp_path / "b"
    assert sphdyna("run", deck, "--out", a, "--end-time", 0.04).returncode == 0
    assert sphdyna("run", deck, "--out", b, "--end-time", 0.02).returncode == 0
    r = sphdyna("run", deck, "--restart", b, "--end-time", 0.04)
    assert r.returncode == 0, r.stderr
    sa, sb = (read_pvd(d / "fe_cantilever_surfaces.pvd") for d in (a, b))
    assert [t for t, _ in sa] == [t for t, _ in sb] and len(sa) == 17
    for (_, fa), (_, fb) in zip(sa, sb):
        ma, mb = meshio.read(fa), meshio.read(fb)
        assert np.array_equal(ma.points, mb.points)
        for k in ("von_mises", "stress_mid"):
            assert np.array_equal(ma.cell_data[k][0], mb.cell_data[k][0]), k
    ga, gb = (open(d / "fe_cantilever_glstat.csv").read() for d in (a, b))
    assert ga == gb


PV_READ = """
from paraview.simple import PVDReader
from paraview import servermanager
r = PVDReader(FileName={path!r})
r.UpdatePipeline(max(r.TimestepValues))
d = servermanager.Fetch(r)
cd = d.GetCellData()
print("RESULT", d.GetNumberOfCells(), d.GetNumberOfPoints(),
      sorted(cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())))
"""


@pytest.mark.skipif(shutil.which("pvpython") is None and not os.environ.get("CI"),
                    reason="pvpython not installed (make test installs it)")
@pytest.mark.slow
def test_paraview_reads_the_structure_series(tmp_path):
    """Real ParaView's PVD reader opens the shells' series: 32 quads over 51 nodes with
    their cell arrays."""
    r = sphdyna("run", _deck(tmp_path, ""), "--out", tmp_path / "o", "--end-time", 0.002)
    assert r.returncode == 0, r.stderr
    script = tmp_path / "read.py"
    script.write_text(PV_READ.format(path=str(tmp_path / "o" / "fe_cantilever_surfaces.pvd")))
    p = subprocess.run(["pvpython", str(script)], capture_output=True, text=True, timeout=300)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT")]
    assert line, p.stdout + p.stderr
    _, cells, points, names = line[0].split(" ", 3)
    assert (int(cells), int(points)) == (32, 51)
    for name in ("stress_mid", "von_mises", "thickness", "effective_plastic_strain"):
        assert repr(name) in names, names


def test_nodout_writes_a_deformable_part_s_nodes(tmp_path):
    """*DATABASE_HISTORY_NODE of shell nodes (the free corner 17, the clamped corner 1):
    nodout holds their position, displacement and velocity as the surfaces series has them
    at its states, and a held freedom's acceleration 0."""
    deck = _deck(tmp_path, "*DATABASE_BINARY_D3PLOT\n     0.002\n*DATABASE_NODOUT\n"
                           "     0.002\n*DATABASE_HISTORY_NODE\n        17         1\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--end-time", "0.01")
    assert r.returncode == 0, r.stderr
    nod = list(csv.DictReader(open(tmp_path / "o" / "fe_cantilever_nodout.csv")))
    assert {int(w["node"]) for w in nod} == {1, 17}
    compared = 0
    for t, f in read_pvd(tmp_path / "o" / "fe_cantilever_surfaces.pvd"):
        m = meshio.read(f)
        x0 = m.points - m.point_data["displacement"]
        for w in nod:
            if float(w["time"]) != pytest.approx(t, rel=1e-11):
                continue
            i = np.flatnonzero(np.isclose(x0[:, 0], L if w["node"] == "17" else 0.0)
                               & np.isclose(x0[:, 1], 0.0))[0]
            for k, a in enumerate("xyz"):
                assert float(w[a]) == pytest.approx(m.points[i, k], abs=1e-12)
                assert float(w["d" + a]) == pytest.approx(
                    m.point_data["displacement"][i, k], abs=1e-12)
                assert float(w["v" + a]) == pytest.approx(m.point_data["velocity"][i, k],
                                                          abs=1e-12)
            compared += 1
    assert compared >= 8
    tip = [w for w in nod if w["node"] == "17"]
    root = [w for w in nod if w["node"] == "1"]
    assert max(abs(float(w["dz"])) for w in tip) > 5e-6   # the mode: 2e-3 / omega at the tip
    assert all(float(w[c]) == 0.0 for w in root for c in ("dx", "dz", "vz", "az"))


def test_a_perfectly_plastic_strip_pulled_past_yield_stays_on_the_yield_surface(tmp_path):
    """The cantilever strip as *MAT_PLASTIC_KINEMATIC (SIGY 100 MPa, no hardening) pulled
    along its length by a step force of 1.5 x the yield load SIGY W t at its free end
    (*LOAD_NODE_SET, the end's nodes sharing it 1 : 2 : 1): the membrane stress reaches the
    yield stress, and every yielding shell holds von Mises = SIGY, the plane-stress return's
    closed form (measured: 30 of the 32 shells yield, von Mises / SIGY = 1 to 1e-12); none
    is above it."""
    sigy, w = 1.0e8, 0.0625
    p = 1.5 * sigy * w * T
    text = open(os.path.join(DECKS, "fe_cantilever.k")).read()
    elastic = "*MAT_ELASTIC\n$#     mid        ro         e        pr\n         1    7850.0    2.0E11       0.0\n"
    assert elastic in text
    text = text.replace(elastic, "*MAT_PLASTIC_KINEMATIC\n"
                        f"{1:>10d}{7850.0:>10.1f}{2.0e11:>10.3e}{0.0:>10.1f}{sigy:>10.3e}"
                        f"{0.0:>10.1f}{0.0:>10.1f}\n")
    loads = ("*DEFINE_CURVE\n         9\n                 0.0                 1.0\n"
             "                 1.0                 1.0\n"
             "*SET_NODE_LIST\n         9\n        17       217\n"
             f"*LOAD_NODE_SET\n         9         1         9{p / 4:10.2f}\n"
             f"*LOAD_NODE_POINT\n       117         1         9{p / 2:10.2f}\n")
    deck = tmp_path / "plastic_strip.k"
    deck.write_text(text.replace("*END", loads + "*END"))
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--end-time", "3e-4")
    assert r.returncode == 0, r.stderr
    m = meshio.read(read_pvd(tmp_path / "o" / "plastic_strip_surfaces.pvd")[-1][1])
    vm = np.concatenate([np.ravel(c) for c in m.cell_data["von_mises"]])
    eps = np.concatenate([np.ravel(c) for c in m.cell_data["effective_plastic_strain"]])
    print(f"yielding shells {(eps > 0).sum()} of {eps.size}, von Mises max / SIGY "
          f"{vm.max() / sigy:.12f}, eps_p max {eps.max():.3e}")
    assert (eps > 0).sum() >= 8
    assert vm.max() == pytest.approx(sigy, rel=1e-6)
    assert np.median(vm[eps > 0]) > 0.99 * sigy
