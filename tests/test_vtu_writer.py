"""The VTU writer (sphdyna.io.vtu.write_vtu) read back: by meshio, as the tests and tools
read states, and by real ParaView. Every array comes back exactly (points, point data, the
cells of each kind and their cell data), with the component names and the part titles,
in 2D and 3D, for particles and for surfaces."""
import os
import shutil
import subprocess
import textwrap

import meshio
import numpy as np
import pytest

from sphdyna.io.vtu import COMPONENTS, PvdSeries, write_vtu

TITLES = [(1, "water"), (7, "plate & <rim> \u00e9")]
KINDS = (("line", 2), ("triangle", 3), ("quad", 4), ("hexahedron", 8))


def particles(dim, n=257, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.random((n, dim))
    data = {"h": rng.random(n), "velocity": rng.standard_normal((n, dim)),
            "strain_rate": rng.standard_normal((n, 6)), "part_id": rng.integers(1, 3, n),
            "neighbours": rng.integers(0, 60, n).astype(np.int32),
            "active": rng.random(n) > 0.3, "failed": np.zeros(n, np.uint8),
            "nearest_distance": np.where(rng.random(n) > 0.9, np.nan, rng.random(n)),
            # a strided view: written from a copy, the same values
            "density": rng.random((n, 2))[:, 1]}
    return x, data


def surfaces(dim, seed=1):
    """Points and -1 padded rows of every kind, mixed in order, with cell arrays."""
    rng = np.random.default_rng(seed)
    n = 40
    x = rng.random((n, dim))
    sizes = [2, 4, 3, 8, 2, 3, 4, 4, 8, 3] if dim == 3 else [2, 2, 2, 2]
    cells = -np.ones((len(sizes), 8 if dim == 3 else 2), np.int64)
    for r, k in enumerate(sizes):
        cells[r, :k] = rng.choice(n, k, replace=False)
    c = len(sizes)
    data = {"velocity": rng.standard_normal((n, dim)), "node_id": np.arange(100, 100 + n)}
    cdata = {"part_id": rng.integers(1, 9, c), "stress_mid": rng.standard_normal((c, 6)),
             "eroded": rng.random(c) > 0.5}
    return x, data, cells, cdata


def padded(a, dim):
    a = np.asarray(a)
    if a.dtype == bool:
        a = a.astype(np.uint8)
    if a.ndim == 2 and a.shape[1] == 2:
        a = np.column_stack([a, np.zeros(len(a), a.dtype)])
    return a


def check_common(path, x, data, dim):
    m = meshio.read(path)
    np.testing.assert_array_equal(m.points, padded(x, dim))
    assert m.points.shape[1] == 3
    assert list(m.point_data) == list(data)
    for name, arr in data.items():
        got, want = m.point_data[name], padded(arr, dim)
        assert got.dtype == want.dtype, name
        np.testing.assert_array_equal(got, want, err_msg=name)
    assert list(m.field_data) == ["part 1: water", "part 7: plate & <rim> \u00e9"]
    assert [int(v[0]) for v in m.field_data.values()] == [1, 7]
    text = open(path, "rb").read()
    head = text[:text.index(b"<AppendedData")].decode("ascii")
    for name, comps in COMPONENTS.items():
        if name in data and padded(data[name], dim).shape[1] == len(comps):
            labels = "".join(f' ComponentName{i}="{c}"' for i, c in enumerate(comps))
            assert f'Name="{name}" NumberOfComponents="{len(comps)}"{labels}' in head
    for line in head.splitlines():
        if 'Name="' in line and line.split('Name="')[1].split('"')[0] not in COMPONENTS:
            assert "ComponentName" not in line
    assert not os.path.exists(f"{path}.part")
    return m


@pytest.mark.parametrize("compress", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
def test_particles_read_back_exactly(tmp_path, dim, compress):
    x, data = particles(dim)
    path = tmp_path / "s.vtu"
    write_vtu(path, x, data, titles=TITLES, compress=compress)
    m = check_common(path, x, data, dim)
    assert [c.type for c in m.cells] == ["vertex"]
    np.testing.assert_array_equal(m.cells[0].data.ravel(), np.arange(len(x)))
    head = open(path, "rb").read(300)
    assert (b'compressor="vtkZLibDataCompressor"' in head) == compress


@pytest.mark.parametrize("dim", [2, 3])
def test_surfaces_read_back_exactly(tmp_path, dim):
    x, data, cells, cdata = surfaces(dim)
    path = tmp_path / "s.vtu"
    write_vtu(path, x, data, cells, cdata, titles=TITLES)
    m = check_common(path, x, data, dim)
    size = (cells >= 0).sum(axis=1)
    want = [(kind, np.flatnonzero(size == k)) for kind, k in KINDS if (size == k).any()]
    assert [c.type for c in m.cells] == [kind for kind, _ in want]
    for b, (kind, rows) in enumerate(want):
        k = dict(KINDS)[kind]
        np.testing.assert_array_equal(m.cells[b].data, cells[rows, :k])
        for name, arr in cdata.items():
            np.testing.assert_array_equal(m.cell_data[name][b], padded(arr, dim)[rows])


def test_empty_and_the_series(tmp_path):
    """No particles still makes a whole state (meshio cannot read a grid without cells,
    ParaView can); the series lists what it wrote."""
    s = PvdSeries(tmp_path, "e", titles=TITLES)
    s.add(0.0, np.zeros((0, 3)), {"h": np.zeros(0)})
    x, data = particles(3, n=5)
    s.add(1.5e-3, x, data)
    s.finish()
    empty = (tmp_path / "e_0000.vtu").read_bytes()
    assert b'NumberOfPoints="0" NumberOfCells="0"' in empty
    assert empty.endswith(b"</AppendedData>\n</VTKFile>\n")
    np.testing.assert_array_equal(meshio.read(tmp_path / "e_0001.vtu").point_data["h"],
                                  data["h"])
    assert 'timestep="0.0015"' in (tmp_path / "e.pvd").read_text()


PV = """
import sys
import numpy as np
from paraview.simple import XMLUnstructuredGridReader
from paraview import servermanager
from vtk.util.numpy_support import vtk_to_numpy
out = {}
for tag, f in (("p", sys.argv[1]), ("s", sys.argv[2])):
    r = XMLUnstructuredGridReader(FileName=[f])
    r.UpdatePipeline()
    d = servermanager.Fetch(r)
    out[tag + ":points"] = vtk_to_numpy(d.GetPoints().GetData())
    out[tag + ":types"] = np.array([d.GetCellType(i) for i in range(d.GetNumberOfCells())])
    for kind, data in (("pd", d.GetPointData()), ("cd", d.GetCellData())):
        for i in range(data.GetNumberOfArrays()):
            a = data.GetArray(i)
            out[f"{tag}:{kind}:{a.GetName()}"] = vtk_to_numpy(a)
            out[f"{tag}:names:{a.GetName()}"] = np.array(
                [str(a.GetComponentName(c)) for c in range(a.GetNumberOfComponents())])
    fd = d.GetFieldData()
    out[tag + ":titles"] = np.array([fd.GetArrayName(i) for i in range(fd.GetNumberOfArrays())])
np.savez(sys.argv[3], **out)
print("DONE")
"""


@pytest.mark.skipif(shutil.which("pvpython") is None and not os.environ.get("CI"),
                    reason="pvpython not installed (make test installs it)")
def test_paraview_reads_them(tmp_path):
    """Real ParaView's reader: the same numbers, cell types, component names and titles."""
    x, data = particles(3)
    write_vtu(tmp_path / "p.vtu", x, data, titles=TITLES)
    sx, sdata, cells, cdata = surfaces(3)
    write_vtu(tmp_path / "s.vtu", sx, sdata, cells, cdata, titles=TITLES)
    script = tmp_path / "read.py"
    script.write_text(textwrap.dedent(PV))
    r = subprocess.run(["pvpython", str(script), str(tmp_path / "p.vtu"),
                        str(tmp_path / "s.vtu"), str(tmp_path / "got.npz")],
                       capture_output=True, text=True, timeout=300)
    assert "DONE" in r.stdout, r.stdout + r.stderr
    got = np.load(tmp_path / "got.npz")
    np.testing.assert_array_equal(got["p:points"], x)
    assert set(got["p:types"]) == {1}
    for name, arr in data.items():
        np.testing.assert_array_equal(got[f"p:pd:{name}"], padded(arr, 3), err_msg=name)
    assert list(got["p:names:velocity"]) == ["x", "y", "z"]
    assert list(got["p:names:strain_rate"]) == ["xx", "yy", "zz", "xy", "yz", "zx"]
    assert list(got["p:names:h"]) == ["None"]
    size = (cells >= 0).sum(axis=1)
    order = np.concatenate([np.flatnonzero(size == k) for _, k in KINDS])
    vtk_type = {2: 3, 3: 5, 4: 9, 8: 12}
    np.testing.assert_array_equal(got["s:types"], [vtk_type[k] for k in size[order]])
    for name, arr in cdata.items():
        np.testing.assert_array_equal(got[f"s:cd:{name}"], padded(arr, 3)[order])
    for tag in "ps":
        assert list(got[tag + ":titles"]) == [f"part {p}: {t}" for p, t in TITLES]


def test_short_writes_and_few_buffers_a_call(tmp_path, monkeypatch):
    """A system that takes a few buffers per call and writes only part of them (as it
    may) still gets every byte, in order."""
    from sphdyna.io import vtu
    if not hasattr(os, "writev"):
        pytest.skip("no writev here")
    def short(fd, buffers):  # the first 777 bytes of what was asked, across buffers
        return os.write(fd, b"".join(bytes(b) for b in buffers)[:777])
    monkeypatch.setattr(vtu, "_IOV_MAX", 3)
    monkeypatch.setattr(vtu.os, "writev", short)
    x, data = particles(3, n=300)
    write_vtu(tmp_path / "s.vtu", x, data, titles=TITLES)
    check_common(tmp_path / "s.vtu", x, data, 3)


def test_offsets_meshio_could_mistake(tmp_path):
    """meshio's raw reader renumbers the offsets one array at a time, in the order of the
    data, and looks each up by its old number: a renumbered one can carry a later array's
    old number. 16 hexahedra over 50 points give such a pair (a deformable slab's surfaces
    state), read back exactly."""
    rng = np.random.default_rng(3)
    x = rng.random((50, 3))
    cells = rng.integers(0, 50, (16, 8))
    data = {"velocity": rng.random((50, 3)), "displacement": rng.random((50, 3)),
            "node_id": np.arange(50)}
    write_vtu(tmp_path / "s.vtu", x, data, cells, {"part_id": np.full(16, 2)}, titles=TITLES)
    m = check_common(tmp_path / "s.vtu", x, data, 3)
    np.testing.assert_array_equal(m.cells[0].data, cells)


def test_many_sizes_read_back(tmp_path):
    """Every size from 1 to 80 points, particles and hexahedra: no layout meshio misreads."""
    rng = np.random.default_rng(4)
    for n in range(1, 81):
        x = rng.random((n, 3))
        data = {"velocity": rng.random((n, 3)), "h": rng.random(n), "node_id": np.arange(n)}
        cells = rng.integers(0, n, (1 + n // 3, 8))
        for c in (None, cells):
            write_vtu(tmp_path / "s.vtu", x, data, c, None if c is None else
                      {"part_id": np.arange(len(c))}, titles=TITLES)
            m = meshio.read(tmp_path / "s.vtu")
            np.testing.assert_array_equal(m.points, x)
            for name, arr in data.items():
                np.testing.assert_array_equal(m.point_data[name], arr, err_msg=f"{n} {name}")
