"""d3plot for LS-PrePost: the files written with --format vtu,d3plot read back with
lasso-python's own reader, every array against the VTU state of the same cycle, node by node
(the engine re-sorts its particles; d3plot holds single precision, so to float32 rounding),
the layout against LS-DYNA's own d3plot of a public deck, the deformable parts' shells and
solids against their deck and the surfaces VTU (connectivity, layer stresses, erosion, part
energies against glstat), and the option's refusals."""
import csv
import os
import subprocess
import sys

import meshio
import numpy as np
import pytest

from cli import read_pvd, sphdyna
from test_run_outputs import _deck

from sphdyna.validation.decks import f10

lasso = pytest.importorskip("lasso.dyna")
A = lasso.ArrayType

F32 = dict(rtol=2e-7, atol=1e-30)


def _close(got, want, scale=None):
    """Equal to the float32 rounding of ``want`` (relative to the array's own scale)."""
    want = np.asarray(want, dtype=float)
    s = scale if scale is not None else max(float(np.abs(want).max(initial=0.0)), 1e-30)
    np.testing.assert_allclose(np.asarray(got, dtype=float), want, rtol=0, atol=2e-7 * s)


def _glstat(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


HERE = os.path.dirname(os.path.abspath(__file__))
LSDYNA = os.path.join(HERE, "data", "lsdyna_r12_sph_test")


def _rows_by_id(ids, vtu_ids):
    """The VTU rows of the nodes ``ids`` (the d3plot's order)."""
    order = np.argsort(vtu_ids, kind="stable")
    rows = order[np.searchsorted(vtu_ids[order], ids)]
    np.testing.assert_array_equal(vtu_ids[rows], ids)
    return rows


def _pad3(a):
    a = np.asarray(a, dtype=float)
    return np.column_stack([a, np.zeros((a.shape[0], 3 - a.shape[1]))]) if a.shape[1] < 3 else a


SPLASH_TITLE = "Water column collapsing in a box"


def _splash_deck(path):
    """2D: a 0.3 x 0.6 water column (10 x 20 particles) collapsing under gravity in a box of
    three rigid walls (floor, x = 0, x = 1), 0.3 s, seven states: the particles run across
    the floor, so the grid re-sorts them many times."""
    lines = ["*KEYWORD", "*TITLE", SPLASH_TITLE, "*CONTROL_TERMINATION", f10(0.3),
             "*CONTROL_SPH", f10(0, 0, 0.0, 2), "*DATABASE_BINARY_D3PLOT", f10(0.05),
             "*DATABASE_GLSTAT", f10(0.005), "*DATABASE_RWFORC", f10(0.005),
             "*PART", "water", f10(1, 1, 1, 1), "*SECTION_SPH", f10(1, 1.2),
             "*MAT_NULL", f10(1, 1000.0), "*EOS_LINEAR_POLYNOMIAL", f10(1, 0.0, 2.2e5),
             "*DEFINE_SPH_MESH_BOX", f10(0.0, 0.0, 0.0, 0.3, 0.6, 1.0), f10(1, 10, 20, 1),
             "*LOAD_BODY_Y", f10(1), "*DEFINE_CURVE", f10(1), f"{0.0:>20}{9.81:>20}",
             f"{1.0:>20}{9.81:>20}",
             "*RIGIDWALL_PLANAR", f10(0), f10(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
             "*RIGIDWALL_PLANAR", f10(0), f10(0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
             "*RIGIDWALL_PLANAR", f10(0), f10(1.0, 0.0, 0.0, 0.0, 0.0, 0.0), "*END"]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def splash(tmp_path_factory):
    d = tmp_path_factory.mktemp("splash")
    r = sphdyna("run", _splash_deck(d / "splash.k"), "--out", d / "o", "--format",
                "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    return d / "o"


def test_every_state_is_its_vtu_state_node_by_node(splash):
    """Each d3plot state, matched to the VTU state of the same cycle by node id: the engine
    re-sorts the particles by grid cell, the d3plot keeps the geometry's node order."""
    plot = lasso.D3plot(str(splash / "splash.d3plot"))
    a = plot.arrays
    states = read_pvd(splash / "splash.pvd")
    assert len(a[A.global_timesteps]) == len(states) == 7
    ids = a[A.node_ids]
    meshes = [meshio.read(p) for _, p in states]
    orders = [m.point_data["node_id"] for m in meshes]
    assert ids.size == 200 and np.array_equal(np.sort(ids), np.sort(orders[0]))
    # the engine's order changed: a row-by-row comparison would pair different particles
    assert sum(not np.array_equal(o, orders[0]) for o in orders[1:]) >= 5
    rows0 = _rows_by_id(ids, orders[0])
    _close(a[A.node_coordinates], _pad3(meshes[0].points[rows0]))
    np.testing.assert_array_equal(a[A.sph_node_material_index],
                                  meshes[0].point_data["part_id"][rows0] - 1)
    for k, ((t, _), m) in enumerate(zip(states, meshes)):
        pd = m.point_data
        r = _rows_by_id(ids, pd["node_id"])
        assert a[A.global_timesteps][k] == pytest.approx(t, rel=1e-7)
        _close(a[A.node_displacement][k], _pad3(m.points[r]))
        _close(a[A.node_velocity][k], _pad3(pd["velocity"][r]))
        _close(a[A.node_acceleration][k], _pad3(pd["acceleration"][r]))
        for name, col in ((A.sph_radius, "h"), (A.sph_density, "density"),
                          (A.sph_pressure, "pressure"), (A.sph_mass, "mass")):
            _close(a[name][k], pd[col][r])
        np.testing.assert_array_equal(a[A.sph_n_neighbors][k], pd["neighbours"][r])
        # LS-DYNA's particle internal energy is the particle's own (mass x specific)
        _close(a[A.sph_internal_energy][k], (pd["mass"] * pd["internal_energy"])[r])
        _close(a[A.sph_strainrate][k], pd["strain_rate"][r])
        # no strain tensor is integrated: not a number, not zeros that would read as none
        assert np.isnan(a[A.sph_strain][k]).all()
        np.testing.assert_array_equal(a[A.sph_deletion][k], pd["active"][r] == 0)
    # the column has collapsed: particles far along the floor
    assert a[A.node_displacement][-1][:, 0].max() > 0.8
    assert plot.header.title == SPLASH_TITLE[:36]       # lasso reads 9 of the 10 words


def test_rigid_walls_are_global_variables(splash):
    """The three *RIGIDWALL_PLANAR as LS-DYNA writes rigid walls: NUMRW x (force, x, y, z)
    after the parts' globals; the force is rwforc's normal force of the same cycle. LS-DYNA
    R12 writes version 960, with which lasso reads the 4 x NUMRW words as forces."""
    plot = lasso.D3plot(str(splash / "splash.d3plot"))
    a, h = plot.arrays, plot.header
    nmmat = 1
    assert h.raw_header["nglbv"] == 6 + 7 * nmmat + 4 * 3
    words = a[A.rigid_wall_force]
    assert words.shape == (7, 12)
    force, pos = words[:, :3], words[:, 3:].reshape(7, 3, 3)
    np.testing.assert_allclose(pos, np.broadcast_to([[0, 1, 0], [1, 0, 0], [0, 0, 0]],
                                                    (7, 3, 3)))
    rw = _glstat(splash / "splash_rwforc.csv")
    for k, t in enumerate(a[A.global_timesteps]):
        got = [r for r in rw if float(r["time"]) == pytest.approx(float(t), rel=1e-6)]
        assert [int(r["wall"]) for r in got] == [1, 2, 3]
        _close(force[k], [float(r["normal_force"]) for r in got],
               scale=max(1.0, max(abs(float(r["normal_force"])) for r in got)))
    # the water stands on the floor: a stonewall's force is the impulse of the output's
    # cycle / dt, which pushes the wall or is 0 (no node stopped in that cycle), never pulls
    assert force[1:, 0].min() >= 0.0 and (force[1:, 0] > 0.0).sum() >= 4


def test_the_layout_of_lsdyna_d3plot(tmp_path):
    """LS-DYNA R12.2.1's own d3plot of its 2D SPH unit test (tests/data/lsdyna_r12_sph_test)
    and ours of the same deck: the same SPH variables per particle (ISPHFG), the deck's title,
    LS-DYNA's version word, and in both the particles' internal energies sum to the global
    internal energy (a particle's energy, not per mass or volume). LS-DYNA's wall-drawing
    shell is not compared."""
    theirs = lasso.D3plot(os.path.join(LSDYNA, "d3plot"))
    r = sphdyna("run", os.path.join(LSDYNA, "sph_test.k"), "--out", tmp_path, "--end-time",
                "0.013", "--format", "d3plot")
    assert r.returncode == 0, r.stderr
    ours = lasso.D3plot(str(tmp_path / "sph_test.d3plot"))
    sph = sorted(k for k in theirs.arrays if k.startswith("sph_"))
    assert sph == sorted(k for k in ours.arrays if k.startswith("sph_"))
    for k in ("title", "version", "nmsph", "ngpsph", "ndim", "icode", "it", "iu", "iv",
              "ia"):
        assert ours.header.raw_header[k] == theirs.header.raw_header[k], k
    for f in ("n_sph_array_length", "has_influence_radius", "has_particle_pressure",
              "has_stresses", "has_plastic_strain", "has_material_density",
              "has_internal_energy", "has_n_affecting_neighbors", "has_strain",
              "has_strainrate", "has_true_strains", "has_mass", "n_sph_history_vars"):
        assert getattr(ours._sph_info, f) == getattr(theirs._sph_info, f), f
    # the particles in LS-DYNA's node order (its 4 more nodes draw the wall)
    np.testing.assert_array_equal(ours.arrays[A.node_ids], theirs.arrays[A.node_ids][:25])
    for p in (theirs, ours):
        e = p.arrays[A.sph_internal_energy]
        ie = p.arrays[A.global_internal_energy]
        assert ie[-1] > 1.0
        np.testing.assert_allclose(e.sum(axis=1), ie, rtol=1e-5, atol=1e-6 * ie.max())


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    d = tmp_path_factory.mktemp("d3")
    r = sphdyna("run", _deck(d / "block.k"), "--out", d / "o", "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    return d / "o"


def test_every_state_array_is_the_vtu_state(blocks):
    """3D, two parts: each state against the VTU state of the same cycle, node by node."""
    plot = lasso.D3plot(str(blocks / "block.d3plot"))
    states = read_pvd(blocks / "block.pvd")
    a = plot.arrays
    assert sorted(os.listdir(blocks)).count("block.d3plot03") == 1
    assert len(a[A.global_timesteps]) == len(states) == 3
    m0 = meshio.read(states[0][1])
    n = m0.points.shape[0]
    assert n == 64 + 128
    ids = a[A.node_ids]
    np.testing.assert_array_equal(ids, np.sort(m0.point_data["node_id"]))
    rows0 = _rows_by_id(ids, m0.point_data["node_id"])
    np.testing.assert_array_equal(a[A.sph_node_indexes], np.arange(n))
    np.testing.assert_array_equal(a[A.sph_node_material_index],
                                  m0.point_data["part_id"][rows0] - 1)
    np.testing.assert_array_equal(a[A.part_ids], [1, 2])
    assert [t.decode().strip() for t in a[A.part_titles]] == ["water", "second block"]
    _close(a[A.node_coordinates], m0.points[rows0])
    gl = _glstat(blocks / "block_glstat.csv")
    for k, (t, path) in enumerate(states):
        m = meshio.read(path)
        pd = m.point_data
        r = _rows_by_id(ids, pd["node_id"])
        assert a[A.global_timesteps][k] == pytest.approx(t, rel=1e-7)
        _close(a[A.node_displacement][k], m.points[r])
        _close(a[A.node_velocity][k], pd["velocity"][r])
        _close(a[A.node_acceleration][k], pd["acceleration"][r])
        _close(a[A.sph_radius][k], pd["h"][r])
        _close(a[A.sph_density][k], pd["density"][r])
        _close(a[A.sph_pressure][k], pd["pressure"][r])
        _close(a[A.sph_internal_energy][k], (pd["mass"] * pd["internal_energy"])[r])
        _close(a[A.sph_mass][k], pd["mass"][r])
        _close(a[A.sph_strainrate][k], pd["strain_rate"][r])
        np.testing.assert_array_equal(a[A.sph_n_neighbors][k], pd["neighbours"][r])
        # a fluid's stress: -p on the diagonal, no shear, no plastic strain
        s = a[A.sph_stress][k]
        for c in range(3):
            _close(s[:, c], -pd["pressure"][r])
        assert not s[:, 3:].any() and not a[A.sph_effective_plastic_strain][k].any()
        assert not a[A.sph_deletion][k].any()
        row = next(r for r in gl if float(r["time"]) == pytest.approx(t, rel=1e-11))
        for name, col in ((A.global_kinetic_energy, "kinetic_energy"),
                          (A.global_internal_energy, "internal_energy"),
                          (A.global_total_energy, "total_energy")):
            assert a[name][k] == pytest.approx(float(row[col]), rel=1e-6, abs=1e-30)
        # each part's mass, energies and velocity (brute-force sums of the VTU state)
        for j, pid in enumerate((1, 2)):
            sel = pd["part_id"] == pid
            mass = pd["mass"][sel]
            v = pd["velocity"][sel]
            assert a[A.part_mass][k, j] == pytest.approx(mass.sum(), rel=1e-6)
            assert a[A.part_kinetic_energy][k, j] == pytest.approx(
                0.5 * (mass * (v ** 2).sum(axis=1)).sum(), rel=1e-6, abs=1e-30)
            _close(a[A.part_velocity][k, j], (mass[:, None] * v).sum(axis=0) / mass.sum(),
                   scale=max(np.abs(v).max(), 1e-30))
    # the block falls: the states are not all the same
    assert a[A.node_displacement][2][:, 2].min() < a[A.node_displacement][0][:, 2].min()
    # a symmetry plane is no rigid wall: no wall words
    assert A.rigid_wall_force not in a
    assert plot.header.raw_header["nglbv"] == 6 + 7 * 2


@pytest.mark.slow
def test_solid_stress_and_plastic_strain(tmp_path):
    from sphdyna.validation.cases import DECKS
    r = sphdyna("run", f"{DECKS}/taylor_bar_3d.k", "--out", tmp_path, "--end-time", "2e-5",
                "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    plot = lasso.D3plot(str(tmp_path / "taylor_bar_3d.d3plot"))
    t, path = read_pvd(tmp_path / "taylor_bar_3d.pvd")[-1]
    pd = meshio.read(path).point_data
    r = _rows_by_id(plot.arrays[A.node_ids], pd["node_id"])
    s = plot.arrays[A.sph_stress][-1]
    eps = plot.arrays[A.sph_effective_plastic_strain][-1]
    assert plot.arrays[A.global_timesteps][-1] == pytest.approx(t, rel=1e-7)
    assert eps.max() > 0.0
    _close(s, pd["stress"][r])
    _close(eps, pd["effective_plastic_strain"][r])


def test_rigid_surfaces_are_shells(tmp_path):
    """The bird's target plate: its faces as shells of the plate's part, its nodes where the
    surfaces' VTU puts them."""
    from sphdyna.validation.cases import DECKS
    r = sphdyna("run", f"{DECKS}/bird_on_plate_3d.k", "--out", tmp_path, "--end-time",
                "2e-5", "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    plot = lasso.D3plot(str(tmp_path / "bird_on_plate_3d.d3plot"))
    a = plot.arrays
    surf = meshio.read(read_pvd(tmp_path / "bird_on_plate_3d_surfaces.pvd")[-1][1])
    nsph = a[A.sph_node_indexes].size
    quads = sum(c.data.shape[0] for c in surf.cells if c.type in ("quad", "triangle"))
    assert a[A.element_shell_node_indexes].shape == (quads, 4)
    assert a[A.element_shell_node_indexes].min() >= nsph
    _close(a[A.node_displacement][-1][nsph:], surf.points)
    pids = list(a[A.part_ids])
    surf_pids = np.concatenate([surf.cell_data["part_id"][i] for i, c in enumerate(surf.cells)
                                if c.type in ("quad", "triangle")])
    np.testing.assert_array_equal(np.asarray(pids)[a[A.element_shell_part_indexes]],
                                  surf_pids)


def test_d3plot_alone_writes_no_vtu(tmp_path):
    r = sphdyna("run", _deck(tmp_path / "block.k"), "--out", tmp_path / "o", "--format",
                "d3plot", "--end-time", "0.002")
    assert r.returncode == 0, r.stderr
    names = os.listdir(tmp_path / "o")
    assert "block.d3plot" in names and "block.d3plot01" in names
    assert not [x for x in names if x.endswith((".vtu", ".pvd"))]
    assert not [x for x in names if x.startswith(".")]    # no scratch folder left
    assert len(lasso.D3plot(str(tmp_path / "o" / "block.d3plot"))
               .arrays[A.global_timesteps]) == 2


@pytest.mark.parametrize("fmt, message", [
    ("vtk", "'vtk': give vtu, d3plot or vtu,d3plot"),
    (",", "give vtu, d3plot or vtu,d3plot"),
])
def test_bad_formats_are_refused(tmp_path, fmt, message):
    r = sphdyna("run", _deck(tmp_path / "block.k"), "--format", fmt)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_without_lasso_a_one_line_message(tmp_path):
    """lasso-python hidden from the import system: exit 2 and how to install it."""
    code = ("import sys; sys.modules['lasso'] = None; sys.modules['lasso.dyna'] = None;"
            "from sphdyna.cli import main; sys.argv = ['sphdyna'] + sys.argv[1:]; main()")
    r = subprocess.run([sys.executable, "-c", code, "run", str(_deck(tmp_path / "b.k")),
                        "--format", "vtu,d3plot"], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "d3plot output needs lasso-python" in r.stderr and "pip install" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_restarted_run_continues_the_family(blocks, tmp_path):
    """Stopped at 5 ms (a checkpoint at the end) and restarted to 10 ms: the same d3plot
    states as the uninterrupted run, bit for bit."""
    deck = _deck(tmp_path / "block.k", extra="*DATABASE_BINARY_D3DUMP\n" + f"{0:>10}")
    out = tmp_path / "o"
    r = sphdyna("run", deck, "--out", out, "--format", "vtu,d3plot", "--end-time", "0.005")
    assert r.returncode == 0, r.stderr
    assert sorted(x for x in os.listdir(out) if ".d3plot" in x) == [
        "block.d3plot", "block.d3plot01", "block.d3plot02"]
    r = sphdyna("run", deck, "--restart", out, "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    got = lasso.D3plot(str(out / "block.d3plot")).arrays
    want = lasso.D3plot(str(blocks / "block.d3plot")).arrays
    assert len(got[A.global_timesteps]) == 3
    for name in (A.node_ids, A.global_timesteps, A.node_displacement, A.node_velocity,
                 A.sph_pressure, A.sph_radius, A.sph_density, A.sph_internal_energy,
                 A.sph_strainrate, A.part_kinetic_energy):
        np.testing.assert_array_equal(got[name], want[name])


def test_vtu_states_carry_component_names_and_part_titles(blocks):
    """Read with VTK itself (as ParaView does): velocity's components x, y, z, the stress
    of a solid xx ... zx, and the part titles as field data."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    states = read_pvd(blocks / "block.pvd")
    rd = vtk.vtkXMLUnstructuredGridReader()
    rd.SetFileName(states[-1][1])
    rd.Update()
    grid = rd.GetOutput()
    pd = grid.GetPointData()
    vel = pd.GetArray("velocity")
    assert [vel.GetComponentName(i) for i in range(3)] == ["x", "y", "z"]
    sr = pd.GetArray("strain_rate")
    assert [sr.GetComponentName(i) for i in range(6)] == ["xx", "yy", "zz", "xy", "yz", "zx"]
    assert pd.GetArray("h").GetComponentName(0) is None
    fd = grid.GetFieldData()
    names = [fd.GetArrayName(i) for i in range(fd.GetNumberOfArrays())]
    assert names == ["part 1: water", "part 2: second block"]
    assert [int(vtk_to_numpy(fd.GetArray(k))[0]) for k in names] == [1, 2]
    # the data themselves are what meshio reads, and meshio reads the titles too
    m = meshio.read(states[-1][1])
    assert sorted(m.field_data) == names
    np.testing.assert_array_equal(vtk_to_numpy(vel), m.point_data["velocity"])
    assert b'<AppendedData encoding="raw">' in open(states[-1][1], "rb").read()


# ---- deformable parts: shells and solids -------------------------------------------------

DECKS = os.path.join(HERE, "decks")


def _deck_cards(path, keyword, width):
    """The rows of the deck's ``keyword`` cards as numbers (the test decks' columns are
    blank-separated), ``width`` fields each."""
    rows, inside = [], False
    for line in open(path):
        if line.startswith("*"):
            inside = line.strip() == keyword
            continue
        if inside and not line.startswith("$") and line.strip():
            rows.append([float(v) for v in line.split()[:width]])
    return np.array(rows)


def _variant(tmp_path, name, changes, extra=""):
    """A copy of tests/decks/NAME with each (old, new) replaced and ``extra`` cards added."""
    text = open(os.path.join(DECKS, name)).read()
    for old, new in changes:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text.replace("*END", extra + "*END"))
    return path


def _surface_rows(ids, m):
    """The surfaces VTU's points of node ``ids`` among its deformable points (the rigid
    parts' come first, and a node of both is a point of each)."""
    nid = m.point_data["node_id"]
    return _rows_by_id(ids, nid[-len(ids):]) + (len(nid) - len(ids))


# the plate of fe_contact_plate.k in *MAT_024 with FAIL 5e-4 (SIGY 1 MPa): the water erodes
# 14 of its 36 shells
FAIL_PLATE = [("*MAT_ELASTIC\n         2      7850     2e+11       0.3\n",
               "*MAT_PIECEWISE_LINEAR_PLASTICITY\n         2      7850     2e+11       0.3"
               "     1e+06       0.0    0.0005\n")]


@pytest.fixture(scope="module", params=["elastic", "failing"])
def plate(request, tmp_path_factory):
    """fe_contact_plate.k (water on a free Belytschko-Tsay plate, NIP 2), states every
    0.5 ms: elastic as written, and with FAIL."""
    d = tmp_path_factory.mktemp("plate")
    deck = _variant(d, "fe_contact_plate.k", FAIL_PLATE if request.param == "failing" else [],
                    "*DATABASE_BINARY_D3PLOT\n    0.0005\n")
    r = sphdyna("run", deck, "--out", d / "o", "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    return deck, d / "o", request.param


def test_shells_are_the_decks_with_their_vtu_state(plate):
    """The plate's nodes and shells as the deck gives them, beside the particles; each
    state's nodes, layer stresses (NIP 2: mid the points' mean, inner and outer the two
    points), plastic strain, thickness and deletion flags those of the surfaces VTU of
    the same cycle, node by node; the particles still those of the particles' VTU."""
    deck, out, kind = plate
    a = lasso.D3plot(str(out / "fe_contact_plate.d3plot")).arrays
    nodes = _deck_cards(deck, "*NODE", 4)
    shells = _deck_cards(deck, "*ELEMENT_SHELL", 6).astype(np.int64)
    ids = a[A.node_ids]
    nsph = a[A.sph_node_indexes].size
    assert nsph == 32 and ids.size == 32 + 49
    np.testing.assert_array_equal(ids[nsph:], np.sort(nodes[:, 0]).astype(np.int64))
    _close(a[A.node_coordinates][nsph:], nodes[np.argsort(nodes[:, 0]), 1:])
    np.testing.assert_array_equal(ids[a[A.element_shell_node_indexes]], shells[:, 2:])
    np.testing.assert_array_equal(a[A.element_shell_ids], shells[:, 0])
    np.testing.assert_array_equal(a[A.part_ids][a[A.element_shell_part_indexes]], shells[:, 1])
    assert [t.decode().strip() for t in a[A.part_titles]] == ["water", "plate"]
    surf = read_pvd(out / "fe_contact_plate_surfaces.pvd")
    sph = read_pvd(out / "fe_contact_plate.pvd")
    assert len(surf) == len(sph) == len(a[A.global_timesteps]) == 5
    orders = []
    for k, ((t, path), (_, spath)) in enumerate(zip(surf, sph)):
        m, ms = meshio.read(path), meshio.read(spath)
        orders.append(ms.point_data["node_id"])
        assert a[A.global_timesteps][k] == pytest.approx(t, rel=1e-7)
        r = _surface_rows(ids[nsph:], m)
        _close(a[A.node_displacement][k][nsph:], m.points[r])
        _close(a[A.node_velocity][k][nsph:], m.point_data["velocity"][r])
        rs = _rows_by_id(ids[:nsph], ms.point_data["node_id"])
        _close(a[A.node_displacement][k][:nsph], ms.points[rs])
        cd = {name: v[0] for name, v in m.cell_data.items()}    # one block: the quads
        s = a[A.element_shell_stress][k]
        scale = max(np.abs(cd["stress_top"]).max(), np.abs(cd["stress_bottom"]).max(), 1.0)
        for layer, name in enumerate(("stress_mid", "stress_bottom", "stress_top")):
            _close(s[:, layer], cd[name], scale=scale)
        eps = a[A.element_shell_effective_plastic_strain][k]
        _close(eps.max(axis=1), cd["effective_plastic_strain"])
        _close(a[A.element_shell_thickness][k], cd["thickness"])
        np.testing.assert_array_equal(a[A.element_shell_is_alive][k], ~cd["eroded"].astype(bool))
    # the grid re-sorted the particles: the file's order is not the engine's
    assert any(not np.array_equal(o, orders[0]) for o in orders[1:])
    # the water has hit the plate: its shells are stressed, and the failing plate erodes
    assert np.abs(a[A.element_shell_stress][-1]).max() > 1e5
    dead = (a[A.element_shell_is_alive] == 0).sum(axis=1)
    if kind == "failing":
        assert dead[0] == 0 and dead[-1] >= 10 and np.all(np.diff(dead) >= 0)
        # an eroded shell has reached FAIL at both of its points
        gone = a[A.element_shell_is_alive][-1] == 0
        assert a[A.element_shell_effective_plastic_strain][-1][gone][:, 1:].min() >= 5e-4
    else:
        assert not dead.any()


def test_part_energies_of_the_shells(plate):
    """The plate's part globals: its mass rho t A, its internal energy the glstat's less
    the particles' (and the shells' energy densities times their volume sum to it), the
    parts' kinetic energies glstat's, the hourglass energy glstat's."""
    deck, out, _ = plate
    a = lasso.D3plot(str(out / "fe_contact_plate.d3plot")).arrays
    gl = _glstat(out / "fe_contact_plate_glstat.csv")
    conn = a[A.element_shell_node_indexes]
    np.testing.assert_allclose(a[A.part_mass][:, 1], 7850.0 * 0.002 * 0.1 * 0.1, rtol=1e-6)
    for k, t in enumerate(a[A.global_timesteps]):
        row = next(r for r in gl if float(r["time"]) == pytest.approx(float(t), rel=1e-6))
        ie_sph = a[A.sph_internal_energy][k].sum()
        ie = float(row["internal_energy"]) - ie_sph
        scale = max(float(row["kinetic_energy"]), 1e-9)
        assert a[A.part_internal_energy][k, 1] == pytest.approx(ie, abs=1e-6 * scale)
        x = a[A.node_displacement][k]
        area = 0.5 * np.linalg.norm(np.cross(x[conn[:, 2]] - x[conn[:, 0]],
                                             x[conn[:, 3]] - x[conn[:, 1]]), axis=1)
        # the energy density of each shell (eroded ones keep the energy they had) times its
        # volume: the part's internal energy
        assert (a[A.element_shell_internal_energy][k] * area
                * a[A.element_shell_thickness][k]).sum() == pytest.approx(
                    ie, rel=1e-5, abs=1e-6 * scale)
        assert a[A.part_kinetic_energy][k].sum() == pytest.approx(
            float(row["kinetic_energy"]), rel=1e-6)
        assert a[A.part_hourglass_energy][k, 1] == pytest.approx(
            float(row["hourglass_energy"]), rel=1e-5, abs=1e-9 * scale)
        assert a[A.part_hourglass_energy][k, 0] == 0.0
    # the water's momentum went into the plate
    assert a[A.part_velocity][-1, 1, 2] < -0.1


# fe_bar.k's last two hexahedra as a pentahedron and a tetrahedron, written as LS-DYNA
# writes them (N5 N5 N6 N6; N4 N4 N4 N4 N4)
DEGENERATE = [
    ("      39       7    1153    1154    1155    1156    1157    1158    1159    1160\n",
     "      39       7    1153    1154    1155    1156    1157    1157    1160    1160\n"),
    ("      40       7    1157    1158    1159    1160    1161    1162    1163    1164\n",
     "      40       7    1157    1158    1160    1161    1161    1161    1161    1161\n")]


def test_solids_are_the_decks_with_their_vtu_state(tmp_path):
    """fe_bar.k (hexahedra alone, no particle) with a pentahedron and a tetrahedron: the
    solids' rows as the deck writes them, their ids and part, each state's stress and plastic
    strain those of the surfaces VTU's hexahedra, no deletion."""
    deck = _variant(tmp_path, "fe_bar.k", DEGENERATE)
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--format", "vtu,d3plot",
                "--end-time", "3e-4")
    assert r.returncode == 0, r.stderr
    a = lasso.D3plot(str(tmp_path / "o" / "fe_bar.d3plot")).arrays
    solids = _deck_cards(deck, "*ELEMENT_SOLID", 10).astype(np.int64)
    ids = a[A.node_ids]
    assert A.sph_node_indexes not in a
    np.testing.assert_array_equal(ids, np.unique(solids[:, 2:]))
    np.testing.assert_array_equal(ids[a[A.element_solid_node_indexes]], solids[:, 2:])
    np.testing.assert_array_equal(a[A.element_solid_ids], solids[:, 0])
    np.testing.assert_array_equal(a[A.part_ids], [7])
    assert not a[A.element_solid_part_indexes].any()
    surf = read_pvd(tmp_path / "o" / "fe_bar_surfaces.pvd")
    assert len(surf) == len(a[A.global_timesteps]) == 2
    for k, (t, path) in enumerate(surf):
        m = meshio.read(path)
        r = _surface_rows(ids, m)
        _close(a[A.node_displacement][k], m.points[r])
        _close(a[A.node_velocity][k], m.point_data["velocity"][r])
        hexa = [i for i, c in enumerate(m.cells) if c.type == "hexahedron"]
        assert len(hexa) == 1 and len(m.cells[hexa[0]].data) == 40
        s = a[A.element_solid_stress][k][:, 0]
        _close(s, m.cell_data["stress_mid"][hexa[0]],
               scale=max(np.abs(m.cell_data["stress_mid"][hexa[0]]).max(), 1.0))
        _close(a[A.element_solid_effective_plastic_strain][k][:, 0],
               m.cell_data["effective_plastic_strain"][hexa[0]])
        assert a[A.element_solid_is_alive][k].all()
    # the bar is in its axial mode: stressed along x
    assert np.abs(a[A.element_solid_stress][-1][:, 0, 0]).max() > 1e6


def test_rigid_and_deformable_shells_together(tmp_path):
    """rotor_bird.k's Hughes-Liu blade (NIP 5) beside its rigid hub, the hub on nodes of
    its own: the material types mark the hub rigid (LS-DYNA's 20), so its shell has no
    state data and the blade's has; the blade keeps its deck id, the hub's face is
    numbered after it."""
    deck = _variant(tmp_path, "rotor_bird.k", [
        ("       2       2       5       1       2       6\n",
         "       2       2       5       7       8       6\n"),
        ("       6           -0.05             0.1             0.1\n",
         "       6           -0.05             0.1             0.1\n"
         "       7            0.05            -0.1             0.1\n"
         "       8            0.05             0.1             0.1\n")])
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    plot = lasso.D3plot(str(tmp_path / "o" / "rotor_bird.d3plot"))
    a = plot.arrays
    np.testing.assert_array_equal(a[A.part_ids], [101, 2, 1])
    np.testing.assert_array_equal(a[A.part_material_type], [9, 20, 24])
    assert plot.header.raw_header["ndim"] == 5
    ids = a[A.node_ids]
    np.testing.assert_array_equal(ids[a[A.element_shell_node_indexes]],
                                  [[5, 7, 8, 6], [1, 4, 3, 2]])
    np.testing.assert_array_equal(a[A.element_shell_ids], [2, 1])
    assert a[A.element_shell_stress].shape == (2, 1, 3, 6)
    assert a[A.element_shell_is_alive].shape == (2, 2) and a[A.element_shell_is_alive].all()
    _close(a[A.element_shell_thickness], 0.003)
    surf = meshio.read(read_pvd(tmp_path / "o" / "rotor_bird_surfaces.pvd")[-1][1])
    nsph = a[A.sph_node_indexes].size
    np.testing.assert_array_equal(ids[nsph:], surf.point_data["node_id"])
    _close(a[A.node_displacement][-1][nsph:], surf.points)


def test_a_node_of_a_rigid_and_a_deformable_part_is_written_once(tmp_path):
    """rotor_bird.k as written: the blade's root nodes 1 and 2 are also the hub's (two
    copies here, at one place: the hub carries the blade's). The file holds each node id
    once; the hub's face and the blade's shell both name nodes 1 and 2 as the deck does,
    and every node of the file is where the surfaces' VTU puts it, in every state."""
    r = sphdyna("run", os.path.join(DECKS, "rotor_bird.k"), "--out", tmp_path / "o",
                "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    a = lasso.D3plot(str(tmp_path / "o" / "rotor_bird.d3plot")).arrays
    ids = a[A.node_ids]
    assert np.unique(ids).size == ids.size
    shells = _deck_cards(os.path.join(DECKS, "rotor_bird.k"), "*ELEMENT_SHELL", 6)
    np.testing.assert_array_equal(ids[a[A.element_shell_node_indexes]],
                                  shells[np.argsort(shells[:, 1] != 2), 2:])   # hub first
    nsph = a[A.sph_node_indexes].size
    surf = read_pvd(tmp_path / "o" / "rotor_bird_surfaces.pvd")
    assert len(surf) == len(a[A.global_timesteps]) == 2   # the start and the end
    for k, (_, path) in enumerate(surf):
        m = meshio.read(path)
        nid = m.point_data["node_id"].astype(np.int64)
        assert set(nid) == set(ids[nsph:])        # the VTU draws the two copies
        row = {int(n): i for i, n in enumerate(nid)}
        _close(a[A.node_displacement][k][nsph:], m.points[[row[int(n)] for n in ids[nsph:]]])
    moved = a[A.node_displacement][-1][nsph:] - a[A.node_displacement][0][nsph:]
    assert np.abs(moved[np.isin(ids[nsph:], [1, 2])]).max() > 1e-3   # the hub turned


@pytest.mark.parametrize("nip, mid", [(3, [1]), (4, [1, 2]), (5, [2])])
def test_shell_layers_are_lsdyna_mid_inner_outer(nip, mid):
    """MAXINT 3 from NIP points (bottom to top): the middle point, or the mean of the two
    middle points for an even NIP, then the first and the last; in an element whose frame is
    the global axes the frame stresses (xx, yy, xy) land in Voigt xx, yy, xy, the
    transverse shear Q / t in yz and zx."""
    from sphdyna.engine.fe import shell
    from sphdyna.io.d3plot import _shell_layers
    x = np.array([[0.0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]])
    el = shell.ShellSet.build([[0, 1, 2, 3]], [0.01], [shell.elastic(2e11, 0.3, 7850.0)],
                              nip=nip)
    el.sig[0] = np.arange(3 * nip, dtype=float).reshape(nip, 3) * 1e6
    el.epsp[0] = np.arange(nip) * 0.01
    el.qs[0] = [3e3, 5e3]                     # N/m: Q / t = 3e5, 5e5 Pa
    el.eint[0] = 4.0
    stress, eps, thick, energy, alive = _shell_layers(el, x)
    want = [el.sig[0, mid].mean(axis=0), el.sig[0, 0], el.sig[0, -1]]
    for k in range(3):
        np.testing.assert_allclose(stress[0, k], [want[k][0], want[k][1], 0.0, want[k][2],
                                                  5e5, 3e5], rtol=1e-12)
    np.testing.assert_allclose(eps[0], [0.01 * np.mean(mid), 0.0, 0.01 * (nip - 1)])
    assert thick[0] == 0.01 and alive[0]
    assert energy[0] == pytest.approx(4.0 / (2.0 * 0.01), rel=1e-12)   # per unit volume


def test_solid_rows_as_the_deck_writes_them():
    """deck_solids undoes hexa.collapse: a tetrahedron is written N1 N2 N3 N4 N4 N4 N4 N4
    again, a pentahedron and a hexahedron stay as they are."""
    from sphdyna.engine.fe import hexa
    from sphdyna.io.d3plot import deck_solids
    rows = np.array([[0, 1, 2, 3, 4, 5, 6, 7], [0, 1, 2, 3, 4, 4, 5, 5],
                     [0, 1, 2, 3, 3, 3, 3, 3]])
    run = hexa.collapse(rows)
    assert list(run[2]) == [0, 1, 2, 2, 3, 3, 3, 3]
    np.testing.assert_array_equal(deck_solids(run), rows)


@pytest.mark.slow
def test_a_restarted_fe_run_continues_the_family(plate, tmp_path):
    """The plate run stopped at 1 ms and restarted to its end: the same d3plot states as
    the uninterrupted run, bit for bit (the parts' mass shares are taken again from the
    restarted model)."""
    deck, straight, _ = plate
    copy = tmp_path / deck.name
    copy.write_text(deck.read_text())
    out = tmp_path / "o"
    r = sphdyna("run", copy, "--out", out, "--format", "vtu,d3plot", "--end-time", "0.001")
    assert r.returncode == 0, r.stderr
    r = sphdyna("run", copy, "--restart", out, "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    got = lasso.D3plot(str(out / "fe_contact_plate.d3plot")).arrays
    want = lasso.D3plot(str(straight / "fe_contact_plate.d3plot")).arrays
    assert len(got[A.global_timesteps]) == 5
    for name in (A.node_ids, A.element_shell_ids, A.element_shell_node_indexes,
                 A.global_timesteps, A.node_displacement, A.node_velocity,
                 A.element_shell_stress, A.element_shell_effective_plastic_strain,
                 A.element_shell_thickness, A.element_shell_internal_energy,
                 A.element_shell_is_alive, A.part_kinetic_energy, A.part_internal_energy,
                 A.part_mass, A.part_hourglass_energy):
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)


def test_eroded_solids_are_deleted(tmp_path):
    """fe_contact_block.k's slab in *MAT_024 (SIGY 1 MPa, FAIL 0.01): the water at 100 m/s
    erodes 12 of its 16 hexahedra; each state's deletion flags are the surfaces VTU's
    `eroded`, an eroded solid's plastic strain is at FAIL, and the flags never come back."""
    deck = _variant(tmp_path, "fe_contact_block.k", [
        ("*MAT_ELASTIC\n         2      7850     2e+11       0.3\n",
         "*MAT_PIECEWISE_LINEAR_PLASTICITY\n         2      7850     2e+11       0.3"
         "     1e+06       0.0      0.01\n")], "*DATABASE_BINARY_D3PLOT\n   0.00025\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o", "--format", "vtu,d3plot")
    assert r.returncode == 0, r.stderr
    a = lasso.D3plot(str(tmp_path / "o" / "fe_contact_block.d3plot")).arrays
    alive = a[A.element_solid_is_alive]
    surf = read_pvd(tmp_path / "o" / "fe_contact_block_surfaces.pvd")
    assert len(surf) == alive.shape[0] == 5
    for k, (_, path) in enumerate(surf):
        m = meshio.read(path)
        hexa = [i for i, c in enumerate(m.cells) if c.type == "hexahedron"][0]
        np.testing.assert_array_equal(alive[k], ~m.cell_data["eroded"][hexa].astype(bool))
    dead = (alive == 0).sum(axis=1)
    assert dead[0] == 0 and dead[-1] == 12 and np.all(np.diff(dead) >= 0)
    assert np.all(alive[1:] <= alive[:-1])
    assert a[A.element_solid_effective_plastic_strain][-1][alive[-1] == 0].min() >= 0.01
