"""VTU states and the PVD collection that ParaView opens as a time series.

Every file is written beside its final name and renamed into place, so a reader (or a crash,
or Ctrl-C) never sees half a file; the PVD is rewritten after each state and so always lists
exactly the states that exist. Its time of each state is the state's own time.

A state is VTK's XML UnstructuredGrid with its arrays appended raw (write_vtu says why),
written here directly; meshio (which the tests and the tools read states with) reads it.
"""
from __future__ import annotations

import os
import re
import zlib
from xml.sax.saxutils import quoteattr

import numpy as np

from .glstat import clean_time


def _replace(tmp, path):
    os.replace(tmp, path)


#: ParaView's component labels (VTK's ComponentName_i) of the arrays that have them
COMPONENTS = {name: ("x", "y", "z") for name in ("velocity", "displacement", "acceleration")}
COMPONENTS.update({name: ("xx", "yy", "zz", "xy", "yz", "zx")
                   for name in ("stress", "strain_rate", "stress_rate")})

#: VTK's type name of each numpy kind and item size the states hold
_VTK_TYPE = {(k, s): f"{name}{8 * s}" for k, name in (("f", "Float"), ("i", "Int"),
                                                      ("u", "UInt"))
             for s in (1, 2, 4, 8) if (k, s) not in (("f", 1), ("f", 2))}
#: VTK's cell type of a polygon row of k points (vertex, line, triangle, quad, hexahedron)
_CELL_TYPE = {1: 1, 2: 3, 3: 5, 4: 9, 8: 12}
#: VTK's default block size of compressed arrays (its readers take any)
_BLOCK = 1 << 15


def _iov_max():
    """The most buffers one writev takes: the system's IOV_MAX (1024 on Linux), else
    POSIX's least."""
    try:
        return max(16, min(1024, os.sysconf("SC_IOV_MAX")))
    except (AttributeError, ValueError, OSError):
        return 16


_IOV_MAX = _iov_max()


def _array(arr):
    """arr as a C-ordered little-endian buffer VTK has a type for (bool as UInt8): a view
    of the caller's array whenever it already is one."""
    arr = np.asarray(arr)
    if arr.dtype == bool:
        arr = arr.view(np.uint8)
    if (arr.dtype.kind, arr.dtype.itemsize) not in _VTK_TYPE:
        raise TypeError(f"a VTU array cannot hold {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<"))


def _point_arrays(points, point_data):
    """(points [N, 3] float64, {name: array}): 2D points and 2-column vectors get z = 0."""
    points = np.asarray(points, dtype=np.float64)
    n = points.shape[0]
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(n)])
    data = {}
    for name, arr in point_data.items():
        arr = np.asarray(arr)
        if arr.ndim == 2 and arr.shape[1] == 2:  # vectors of a 2D run get z = 0 for ParaView
            arr = np.column_stack([arr, np.zeros(n, dtype=arr.dtype)])
        data[name] = _array(arr)
    return _array(points), data


def _cell_arrays(n, cells, cell_data):
    """(connectivity, offsets, types, {name: array}): one vertex per point when cells is
    None, else the rows of each size (-1 padded) grouped by kind, lines, triangles, quads
    then hexahedra, as meshio groups them, their cell data in the same order. Rows of any
    other size are left out."""
    if cells is None:
        return (np.arange(n, dtype=np.int64), np.arange(1, n + 1, dtype=np.int64),
                np.ones(n, np.uint8), {})
    cells = np.asarray(cells, dtype=np.int64)
    size = (cells >= 0).sum(axis=1)
    rows, conn = [], []
    for k in (2, 3, 4, 8):
        r = np.flatnonzero(size == k)
        rows.append(r)
        conn.append(cells[r, :k].ravel())
    rows = np.concatenate(rows)
    sizes = size[rows]
    types = np.zeros(len(rows), np.uint8)
    for k, t in _CELL_TYPE.items():
        types[sizes == k] = t
    data = {name: _array(np.asarray(arr)[rows]) for name, arr in (cell_data or {}).items()}
    return _array(np.concatenate(conn)), np.cumsum(sizes, dtype=np.int64), types, data


class _Appended:
    """The appended block: each array's bytes after its UInt64 header (its byte count, or
    with zlib the block table). The arrays lie in it in the reverse of their order in the
    XML: meshio's reader renumbers the offsets one at a time in the order of the data and
    looks each up by its old number, taking the first element in the XML that has it, and
    a renumbered one can carry a later array's old number; with the data reversed the
    element looked up always comes before any renumbered one. VTK reads either order."""

    def __init__(self, compress):
        self.compress = compress
        self.arrays = []

    def add(self, arr):
        """A mark standing for arr's offset in the XML until ``layout`` replaces it."""
        self.arrays.append(arr)
        return f"\0{len(self.arrays) - 1}\0"

    def layout(self, xml):
        """(xml with every offset in place, the chunks of the block in file order)."""
        chunks, offsets, at = [], [0] * len(self.arrays), 0
        for k in reversed(range(len(self.arrays))):
            offsets[k] = at
            for chunk in self._encoded(self.arrays[k]):
                chunks.append(chunk)
                at += len(chunk) if isinstance(chunk, bytes) else chunk.nbytes
        return re.sub("\0(\\d+)\0", lambda m: str(offsets[int(m.group(1))]), xml), chunks

    def _encoded(self, arr):
        raw = arr.reshape(-1).view(np.uint8)
        if not self.compress:
            return [np.array([raw.size], "<u8").tobytes(), raw]
        blocks = [zlib.compress(raw[i:i + _BLOCK], 1) for i in range(0, raw.size, _BLOCK)]
        last = raw.size - (len(blocks) - 1) * _BLOCK if blocks else 0
        head = np.array([len(blocks), _BLOCK, last] + [len(b) for b in blocks], "<u8")
        return [head.tobytes(), *blocks]


def _data_array(block, name, arr, labels=True):
    """The DataArray element of arr, its data added to the appended block."""
    attrs = f'type="{_VTK_TYPE[arr.dtype.kind, arr.dtype.itemsize]}" Name={quoteattr(name)}'
    if arr.ndim == 2:
        attrs += f' NumberOfComponents="{arr.shape[1]}"'
        comps = COMPONENTS.get(name) if labels else None
        if comps is not None and len(comps) == arr.shape[1]:
            attrs += "".join(f' ComponentName{i}="{c}"' for i, c in enumerate(comps))
    return f'<DataArray {attrs} format="appended" offset="{block.add(arr)}"/>'


def _field_data(titles):
    """Each part title as field data named "part PID: TITLE" holding the part id (ParaView's
    Information panel lists the names): a VTK string array would say it more directly, but
    meshio cannot read one."""
    if not titles:
        return []
    rows = []
    for p, t in titles:
        # a control character would make the XML unreadable
        name = "".join(c if c >= " " else " " for c in f"part {int(p)}: {t}".strip())
        rows.append(f'      <DataArray type="Int64" Name={quoteattr(name)} '
                    f'NumberOfTuples="1" format="ascii">{int(p)}</DataArray>')
    return ["    <FieldData>", *rows, "    </FieldData>"]


def _xml_head(points, point_data, cells, titles, block):
    """The XML up to the appended data's first byte, every array added to block (the
    offsets still marks)."""
    conn, offsets, types, cdata = cells
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
             'header_type="UInt64"' + (' compressor="vtkZLibDataCompressor"'
                                       if block.compress else "") + ">",
             "  <UnstructuredGrid>", *_field_data(titles),
             f'    <Piece NumberOfPoints="{points.shape[0]}" NumberOfCells="{types.size}">',
             "      <Points>", "        " + _data_array(block, "Points", points, False),
             "      </Points>", "      <Cells>"]
    lines += ["        " + _data_array(block, name, arr, False) for name, arr in
              (("connectivity", conn), ("offsets", offsets), ("types", types))]
    lines.append("      </Cells>")
    for tag, data in (("PointData", point_data), ("CellData", cdata)):
        if data:
            lines += [f"      <{tag}>",
                      *("        " + _data_array(block, k, v) for k, v in data.items()),
                      f"      </{tag}>"]
    lines += ["    </Piece>", "  </UnstructuredGrid>", '  <AppendedData encoding="raw">',
              "   _"]
    return "\n".join(lines)


def write_vtu(path, points, point_data, cells=None, cell_data=None, titles=None, *,
              compress=False):
    """points float[N, 2 or 3]; point_data name -> array[N] or array[N, k]; cells: None
    (one vertex per point, the particles) or rows of point indices, -1 padded (the polygons
    of a surface: 2 a line, 3 a triangle, 4 a quad; 8 a hexahedron), with cell_data
    name -> array[C];
    titles: [(part id, title)] carried as field data.

    Every array goes to the file straight from its buffer as raw appended binary, the form
    VTK reads fastest (no decoding, no inflating). Measured by ``python -m bench.vtu`` (a 3D
    state of 1e5 particles, 15 point arrays, on 2 shared cores): 9-12 ms and 24.2 MB raw;
    0.47-0.53 s and 18.5 MB with ``compress=True`` (zlib at its fastest level: float data
    hardly compresses); the meshio writer before (zlib at its default level, base64, the
    text read back and edited) 0.87-1.02 s and 24.6 MB. So raw: a third more disk than zlib
    for a fiftieth of the time on the step's path.
    """
    pts, data = _point_arrays(points, point_data)
    block = _Appended(compress)
    head, chunks = block.layout(
        _xml_head(pts, data, _cell_arrays(pts.shape[0], cells, cell_data), titles, block))
    tmp = f"{path}.part"
    # non-ASCII titles or names as character references: the XML itself stays ASCII;
    # meshio's reader finds the data's end by the newline after it
    _write_chunks(tmp, [head.encode("ascii", "xmlcharrefreplace"), *chunks,
                        b"\n  </AppendedData>\n</VTKFile>\n"])
    _replace(tmp, path)


def _write_chunks(path, chunks):
    """The chunks, one after the other, as the file at path: gathered into as few system
    calls as the system allows (a quarter less time than a write a chunk, measured at 1e4
    particles), or written one by one where it has no writev."""
    if not hasattr(os, "writev"):
        with open(path, "wb") as fh:
            for chunk in chunks:
                fh.write(chunk)
        return
    views = [memoryview(c).cast("B") for c in chunks]
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
    try:
        i = 0
        while i < len(views):
            done = os.writev(fd, views[i:i + _IOV_MAX])
            if not done:
                raise OSError(f"{path}: nothing written")
            # a short write goes on from the first byte that did not go
            while i < len(views) and done >= len(views[i]):
                done -= len(views[i])
                i += 1
            if done:
                views[i] = views[i][done:]
    finally:
        os.close(fd)


def clear_run_files(out_dir, stem, keep=()):
    """Remove what an earlier run of ``stem`` left in ``out_dir`` (its PVD, partial PVD,
    states, glstat, time histories, log and run record), so a new run never lists or sits beside stale
    states. Nothing else in the folder is touched, nor the names in ``keep``."""
    state = re.compile(re.escape(stem)
                       + r"((_surfaces)?_\d{4,}\.vtu(\.part)?|\.d3plot(\d{2,})?)$")
    own = {f"{stem}.pvd", f"{stem}.partial.pvd", f"{stem}_glstat.csv", f"{stem}.log",
           f"{stem}_run.json", f"{stem}_surfaces.pvd", f"{stem}_surfaces.partial.pvd",
           f"{stem}_rcforc.csv", f"{stem}_rbdout.csv", f"{stem}_nodout.csv",
           f"{stem}_sphout.csv", f"{stem}_matsum.csv", f"{stem}_probes.csv",
           f"{stem}_rwforc.csv",
           f"{stem}.restart"} - set(keep)
    for name in os.listdir(out_dir):
        if name in own or state.match(name) or name in {f + ".part" for f in own}:
            os.remove(os.path.join(out_dir, name))


class PvdSeries:
    """DIR/<stem>_NNNN.vtu, one per state, listed while the run goes by
    DIR/<stem>.partial.pvd; ``finish()`` renames it DIR/<stem>.pvd. So a <stem>.pvd exists
    only for a run that ended normally (a build tool can rely on it), and a failed or
    interrupted run leaves its readable states listed in the partial PVD."""

    def __init__(self, out_dir, stem, entries=None, titles=None):
        """entries: a restart's states so far (their files are kept; any state file past
        them, written after the checkpoint, is removed); titles: [(part id, title)] that
        every state carries."""
        self.titles = list(titles or [])
        self.out_dir = os.fspath(out_dir)
        self.stem = stem
        self.entries: list[tuple[float, str]] = list(entries or [])
        os.makedirs(self.out_dir, exist_ok=True)
        self.final_path = os.path.join(self.out_dir, f"{stem}.pvd")
        self.pvd_path = os.path.join(self.out_dir, f"{stem}.partial.pvd")
        if entries is not None:
            kept = {name for _, name in self.entries}
            state = re.compile(re.escape(stem) + r"_\d{4,}\.vtu$")
            for name in os.listdir(self.out_dir):
                if state.match(name) and name not in kept:
                    os.remove(os.path.join(self.out_dir, name))
            for stale in (self.final_path, self.pvd_path):
                if os.path.exists(stale):
                    os.remove(stale)
            self._write_pvd()

    def finish(self):
        _replace(self.pvd_path, self.final_path)
        self.pvd_path = self.final_path

    def add(self, time, points, point_data, cells=None, cell_data=None):
        name = f"{self.stem}_{len(self.entries):04d}.vtu"
        write_vtu(os.path.join(self.out_dir, name), points, point_data, cells, cell_data,
                  titles=self.titles)
        self.entries.append((float(time), name))
        self._write_pvd()
        return name

    def _write_pvd(self):
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        for t, name in self.entries:
            lines.append(f'    <DataSet timestep="{clean_time(t)}" group="" part="0" '
                         f'file={quoteattr(name)}/>')
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.pvd_path + ".part"
        with open(tmp, "w") as f:
            f.write("\n".join(lines))
        _replace(tmp, self.pvd_path)
