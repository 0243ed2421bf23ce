"""Bucket-sort grid and Verlet neighbour list (CSR) with a skin.

Layout
------
Particles are binned into cubic cells of side ``c >= r_max / m`` where
``r_max = support * max(h) + skin`` is the largest interaction radius and ``m``
(``cells_per_cutoff``) subdivides it.  Only *occupied* cells exist: they live in
an open-addressing hash table keyed by integer cell coordinates, so memory is
O(N) whatever the bounding box (an escaped particle 1e6 away costs one cell, not
a dense grid over the box).  Occupied cells are ordered lexicographically
(last axis major, axis 0 minor) and particles are counting-sorted by that order,
so particles of a cell - and of a whole row of cells along axis 0 - are
contiguous in memory; inside a cell they are sorted by x, so a row is x-sorted
and each particle's candidates in it are narrowed by binary search to an
x-window (see ``_window``).  ``build`` returns the permutation ``order``; the caller
applies it to every per-particle array (``permute(order, *arrays)``), after
which the list's indices refer to the permuted arrays.

The list is *full* (j in list(i) <=> i in list(j)) so pair passes can run
``prange`` over i and write only to i.  A pair (i, j), i != j, is listed when

    |x_i - x_j| < support * (h_i + h_j) / 2 + skin           (h_ij = mean, our choice)

computed exactly as ``d2 < ((hs_i + hs_j) + skin) ** 2`` with ``hs = 0.5 * support * h``
and ``d2`` summed over axes in order (the brute-force test oracle does the same).

Staleness bound (``needs_rebuild``)
-----------------------------------
Let d_i = |x_i - x_i^0| (displacement since the build) and dh_i = h_i - h_i^0.
A pair in range now, |x_i - x_j| < S (h_i + h_j)/2, satisfies

    |x_i^0 - x_j^0| <= |x_i - x_j| + d_i + d_j
                     < S (h_i^0 + h_j^0)/2 + e_i + e_j,   e_i = d_i + S dh_i / 2,

so it is in the list whenever e_i + e_j <= skin.  The list is therefore valid
while the sum of the two largest e_i is <= skin; this is tighter than, and
implied by, 2 max d + S max dh <= skin.  ``needs_rebuild`` returns True as soon
as that sum exceeds the skin.  Pair passes must still test r < S h_ij
themselves (the list holds up to ``skin`` more).

Parallelism: the count and fill passes run ``prange`` over chunks of sorted
particles holding equal particle counts, so even "all particles in one cell"
is split between threads.  Speed figures and the design choices behind them:
docs/perf/grid.md.
"""

from typing import NamedTuple

import numba as nb
import numpy as np

_P1 = np.uint64(0x9E3779B97F4A7C15)
_P2 = np.uint64(0xC2B2AE3D27D4EB4F)
_P3 = np.uint64(0x165667B19E3779F9)
_S32 = np.uint64(32)

DEFAULT_SKIN_FRACTION = 0.1  # skin = 0.1 * support * max(h) unless told


class NeighbourList(NamedTuple):
    """CSR neighbour list; indices refer to the arrays permuted by ``order``."""

    start: np.ndarray  # int64[N + 1]
    nbr: np.ndarray  # int32[start[N]]
    x0: np.ndarray  # float64[N, dim], positions at build (permuted order)
    h0: np.ndarray  # float64[N], h at build (permuted order)
    support: float  # kernel support in units of h used at build
    skin: float
    cell_size: float
    n_cells: int

    @property
    def n(self):
        return self.start.shape[0] - 1

    def counts(self):
        """Listed neighbours per particle (includes the skin)."""
        return np.diff(self.start)


def permute(order, *arrays):
    """Apply the build permutation: returns ``tuple(a[order] for a in arrays)``.

    Works for 1-D arrays and for positions/velocities ``[N, dim]`` (rows are
    permuted).  Rows come back C-contiguous.
    """
    return tuple(np.ascontiguousarray(a[order]) for a in arrays)


# --------------------------------------------------------------------------- hashing


@nb.njit(cache=True, inline="always")
def _hash3(a, b, c, mask):
    k = np.uint64(a) * _P1 + np.uint64(b) * _P2 + np.uint64(c) * _P3
    k ^= k >> _S32
    return np.int64(k & np.uint64(mask))


@nb.njit(cache=True, inline="always")
def _lookup(keys, vals, mask, a, b, c):
    s = _hash3(a, b, c, mask)
    while True:
        v = vals[s]
        if v < 0:
            return -1
        if keys[s, 0] == a and keys[s, 1] == b and keys[s, 2] == c:
            return v
        s = (s + 1) & mask


@nb.njit(cache=True, parallel=True)
def _cell_coords(x, lo, inv_c, pad):
    n, dim = x.shape
    cc = np.zeros((n, 3), np.int64)
    for i in nb.prange(n):
        for k in range(dim):
            cc[i, k] = np.int64(np.floor((x[i, k] - lo[k]) * inv_c)) + pad
    return cc


@nb.njit(cache=True, inline="always")
def _insert(keys, vals, mask, a, b, c, v):
    s = _hash3(a, b, c, mask)
    while vals[s] >= 0:
        s = (s + 1) & mask
    keys[s, 0] = a
    keys[s, 1] = b
    keys[s, 2] = c
    vals[s] = v


@nb.njit(cache=True)
def _group(cc):
    """Hash every particle's cell; returns per-particle cell id (first-seen order).

    The table starts small and doubles at half load, so its size follows the
    number of occupied cells (dense scenes: ~N/20), not N.
    """
    n = cc.shape[0]
    size = 64
    while size < n // 4:
        size *= 2
    mask = size - 1
    keys = np.empty((size, 3), np.int64)
    vals = np.full(size, -1, np.int64)
    cell_id = np.empty(n, np.int64)
    ncell = 0
    pa = pb = pc = np.int64(-1)
    pid = -1
    for i in range(n):
        a = cc[i, 0]
        b = cc[i, 1]
        c = cc[i, 2]
        # particles arrive sorted from the previous build: most repeat the cell
        if a == pa and b == pb and c == pc:
            cell_id[i] = pid
            continue
        s = _hash3(a, b, c, mask)
        while True:
            v = vals[s]
            if v < 0:
                keys[s, 0] = a
                keys[s, 1] = b
                keys[s, 2] = c
                vals[s] = ncell
                v = ncell
                ncell += 1
                if 2 * ncell > size:
                    nsize = 2 * size
                    nkeys = np.empty((nsize, 3), np.int64)
                    nvals = np.full(nsize, -1, np.int64)
                    for t in range(size):
                        if vals[t] >= 0:
                            _insert(nkeys, nvals, nsize - 1, keys[t, 0], keys[t, 1], keys[t, 2], vals[t])
                    keys = nkeys
                    vals = nvals
                    size = nsize
                    mask = size - 1
                break
            if keys[s, 0] == a and keys[s, 1] == b and keys[s, 2] == c:
                break
            s = (s + 1) & mask
        cell_id[i] = v
        pa, pb, pc, pid = a, b, c, v
    ucells = np.empty((ncell, 3), np.int64)
    for s in range(size):
        if vals[s] >= 0:
            ucells[vals[s], 0] = keys[s, 0]
            ucells[vals[s], 1] = keys[s, 1]
            ucells[vals[s], 2] = keys[s, 2]
    return cell_id, keys, vals, ucells


@nb.njit(cache=True)
def _counting_sort(cell_id, rank, vals):
    """Stable counting sort of particles by cell rank; remaps the table to ranks."""
    n = cell_id.shape[0]
    ncell = rank.shape[0]
    for s in range(vals.shape[0]):
        if vals[s] >= 0:
            vals[s] = rank[vals[s]]
    cell_start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        cell_start[rank[cell_id[i]] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fillp = cell_start[:-1].copy()
    order = np.empty(n, np.int64)
    pcell = np.empty(n, np.int64)
    for i in range(n):
        r = rank[cell_id[i]]
        p = fillp[r]
        order[p] = i
        pcell[p] = r
        fillp[r] = p + 1
    return order, pcell, cell_start


class _Grid(NamedTuple):
    order: np.ndarray
    pcell: np.ndarray  # sorted particle -> cell rank
    cell_start: np.ndarray
    cells: np.ndarray  # int64[ncell, 3] coords in rank order
    keys: np.ndarray
    vals: np.ndarray
    cell_size: float
    lo: np.ndarray
    pad: int


def _make_grid(x, cell_size, pad):
    n, dim = x.shape
    lo = x.min(axis=0)
    hi = x.max(axis=0)
    ext = float((hi - lo).max())
    scale = float(max(np.abs(lo).max(), np.abs(hi).max(), 1e-300))
    # the float cell index of a point may be off by a rounding error near a
    # border: widen the cell so that error can never hide a pair
    cell_size = cell_size * (1.0 + 1e-9) + 16.0 * np.finfo(np.float64).eps * scale
    # keep integer coordinates far from int64 overflow, whatever the scene
    cell_size = max(cell_size, ext / 2.0**52)
    cc = _cell_coords(x, lo, 1.0 / cell_size, pad)
    cell_id, keys, vals, ucells = _group(cc)
    perm = np.lexsort((ucells[:, 0], ucells[:, 1], ucells[:, 2]))
    rank = np.empty(perm.shape[0], np.int64)
    rank[perm] = np.arange(perm.shape[0])
    order, pcell, cell_start = _counting_sort(cell_id, rank, vals)
    return _Grid(order, pcell, cell_start, np.ascontiguousarray(ucells[perm]), keys, vals,
                 cell_size, lo, pad)


# --------------------------------------------------------------------------- list build


@nb.njit(cache=True, parallel=True)
def _sort_cells_by_x(order, cell_start, x):
    """Order each cell's particles by x[:, 0] (stable).

    Cells along axis 0 are ordered and hold disjoint x ranges, so every row of
    cells is then sorted by x and a binary search finds the x-window of a
    particle in it.
    """
    for c in nb.prange(cell_start.shape[0] - 1):
        a = cell_start[c]
        b = cell_start[c + 1]
        if b - a <= 32:
            for p in range(a + 1, b):
                o = order[p]
                key = x[o, 0]
                q = p - 1
                while q >= a and x[order[q], 0] > key:
                    order[q + 1] = order[q]
                    q -= 1
                order[q + 1] = o
        else:
            k = b - a
            keys = np.empty(k)
            seg = np.empty(k, np.int64)
            for p in range(k):
                seg[p] = order[a + p]
                keys[p] = x[seg[p], 0]
            _stable_sort(keys, seg)
            for p in range(k):
                order[a + p] = seg[p]


@nb.njit(cache=True)
def _stable_sort(keys, vals):
    """keys ascending, vals carried along, equal keys in their first order: a bottom-up
    merge sort. numba's np.argsort(kind="mergesort") does the same but took 3.5 s of the
    first run's compiling."""
    n = keys.shape[0]
    sk = keys
    sv = vals
    dk = np.empty(n)
    dv = np.empty(n, np.int64)
    width = 1
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i = lo
            j = mid
            for o in range(lo, hi):
                if j >= hi or (i < mid and sk[i] <= sk[j]):
                    dk[o] = sk[i]
                    dv[o] = sv[i]
                    i += 1
                else:
                    dk[o] = sk[j]
                    dv[o] = sv[j]
                    j += 1
        sk, dk = dk, sk
        sv, dv = dv, sv
        width *= 2
    if sk is not keys:
        for p in range(n):
            keys[p] = sk[p]
            vals[p] = sv[p]


@nb.njit(cache=True, parallel=True)
def _cell_boxes(x, cell_start):
    """Per cell, the min/max of its particles' coordinates on axes 1 and 2."""
    ncell = cell_start.shape[0] - 1
    dim = x.shape[1]
    bb = np.zeros((ncell, 4))
    for c in nb.prange(ncell):
        for k in range(1, dim):
            lo = np.inf
            hi = -np.inf
            for p in range(cell_start[c], cell_start[c + 1]):
                lo = min(lo, x[p, k])
                hi = max(hi, x[p, k])
            bb[c, 2 * (k - 1)] = lo
            bb[c, 2 * (k - 1) + 1] = hi
    return bb


@nb.njit(cache=True, inline="always")
def _rows_for_cell(c, cells, keys, vals, mask, cell_start, cbox, offs, m, rows, rbox):
    """Particle ranges of the (2m+1)^(dim-1) rows of cells around cell c.

    A row is the run of cells (a-m .. a+m, b+db, c+dc): consecutive in the
    lexicographic cell order, so its particles are one contiguous range.
    ``rbox`` gets the row's extent on axes 1, 2 (from its particles).
    """
    a = cells[c, 0]
    b = cells[c, 1]
    cz = cells[c, 2]
    nr = 0
    for r in range(offs.shape[0]):
        bb = b + offs[r, 0]
        zz = cz + offs[r, 1]
        first = -1
        last = -1
        y0 = np.inf
        y1 = -np.inf
        z0 = np.inf
        z1 = -np.inf
        for da in range(-m, m + 1):
            v = _lookup(keys, vals, mask, a + da, bb, zz)
            if v >= 0:
                if first < 0:
                    first = v
                last = v
                y0 = min(y0, cbox[v, 0])
                y1 = max(y1, cbox[v, 1])
                z0 = min(z0, cbox[v, 2])
                z1 = max(z1, cbox[v, 3])
        if first >= 0:
            rows[nr, 0] = cell_start[first]
            rows[nr, 1] = cell_start[last + 1]
            rbox[nr, 0] = y0
            rbox[nr, 1] = y1
            rbox[nr, 2] = z0
            rbox[nr, 3] = z1
            nr += 1
    return nr


@nb.njit(cache=True, inline="always")
def _d2t(xt, i, j, dim):
    # on the transposed copy xt[dim, N]: candidates j of a row are consecutive,
    # so these are unit-stride vector loads, not gathers.  The sum order
    # ((dx^2 + dy^2) + dz^2) is the documented one (no fastmath here: no FMA)
    if dim == 3:
        a = xt[0, i] - xt[0, j]
        b = xt[1, i] - xt[1, j]
        c = xt[2, i] - xt[2, j]
        return a * a + b * b + c * c
    if dim == 2:
        a = xt[0, i] - xt[0, j]
        b = xt[1, i] - xt[1, j]
        return a * a + b * b
    d2 = 0.0
    for k in range(dim):
        a = xt[k, i] - xt[k, j]
        d2 += a * a
    return d2


_EPS = np.finfo(np.float64).eps


@nb.njit(cache=True, inline="always")
def _lower_bound(v, a, b, key):
    # first p in [a, b) with v[p] >= key
    while a < b:
        mid = (a + b) >> 1
        if v[mid] < key:
            a = mid + 1
        else:
            b = mid
    return a


@nb.njit(cache=True, inline="always")
def _window(i, xt, rmax, rows, rbox, r, dim):
    """Index range of row r that can hold a partner of i (possibly empty).

    A conservative bound: rmax >= every rc_ij of i, the row's box on axes 1, 2
    bounds |y_i - y_j|, |z_i - z_j| from below, and the x half-width is padded
    for rounding; the exact test runs on every candidate afterwards.
    """
    dyz2 = 0.0
    if dim >= 2:
        yi = xt[1, i]
        dy = max(0.0, max(rbox[r, 0] - yi, yi - rbox[r, 1]))
        dyz2 = dy * dy
        if dim == 3:
            zi = xt[2, i]
            dz = max(0.0, max(rbox[r, 2] - zi, zi - rbox[r, 3]))
            dyz2 = dyz2 + dz * dz
    r2 = rmax * rmax
    if dyz2 >= r2:
        return 0, 0
    xi = xt[0, i]
    w = np.sqrt((r2 - dyz2) + 8.0 * _EPS * r2) * (1.0 + 1e-12) + 4.0 * _EPS * abs(xi)
    x0s = xt[0]
    lo = _lower_bound(x0s, rows[r, 0], rows[r, 1], xi - w)
    hi = _lower_bound(x0s, lo, rows[r, 1], np.nextafter(xi + w, np.inf))
    return lo, hi


@nb.njit(cache=True, inline="always")
def _scan_rows(i, dim, xt, hs, hsmax, skin, rows, rbox, nr, flags, out, off):
    """Write the listed neighbours of i from out[off]; returns their number.

    Per row: the distance tests go to ``flags`` in a loop LLVM vectorises,
    then a branch-free compaction writes every candidate and advances the
    cursor only on a hit (so ``out`` needs one spare slot past the last hit).
    """
    hi_ = hs[i]
    rmax = (hi_ + hsmax) + skin
    cnt = 0
    for r in range(nr):
        j0, j1 = _window(i, xt, rmax, rows, rbox, r, dim)
        nj = j1 - j0
        for t in range(nj):
            j = j0 + t
            # (hs_i + hs_j) + skin is bitwise symmetric in i, j: so is the list
            rc = (hi_ + hs[j]) + skin
            flags[t] = (_d2t(xt, i, j, dim) < rc * rc) & (j != i)
        for t in range(nj):
            out[off + cnt] = j0 + t
            cnt += flags[t]
    return cnt


@nb.njit(cache=True, inline="always")
def _count_rows(i, dim, xt, hs, hsmax, skin, rows, rbox, nr):
    hi_ = hs[i]
    rmax = (hi_ + hsmax) + skin
    cnt = 0
    for r in range(nr):
        j0, j1 = _window(i, xt, rmax, rows, rbox, r, dim)
        for j in range(j0, j1):
            rc = (hi_ + hs[j]) + skin
            cnt += (_d2t(xt, i, j, dim) < rc * rc) & (j != i)
    return cnt


@nb.njit(cache=True, inline="always")
def _count_chunk(dim, a, b, xt, hs, hsmax, skin, pcell, cells, keys, vals, cell_start, cbox, offs, m,
                 counts):
    mask = keys.shape[0] - 1
    rows = np.empty((offs.shape[0], 2), np.int64)
    rbox = np.empty((offs.shape[0], 4))
    cur = -1
    nr = 0
    for i in range(a, b):
        c = pcell[i]
        if c != cur:
            nr = _rows_for_cell(c, cells, keys, vals, mask, cell_start, cbox, offs, m, rows, rbox)
            cur = c
        counts[i] = _count_rows(i, dim, xt, hs, hsmax, skin, rows, rbox, nr)


@nb.njit(cache=True, inline="always")
def _fill_chunk(dim, a, b, xt, hs, hsmax, skin, pcell, cells, keys, vals, cell_start, cbox, offs, m,
                maxrow, maxc, start, nbr):
    mask = keys.shape[0] - 1
    rows = np.empty((offs.shape[0], 2), np.int64)
    rbox = np.empty((offs.shape[0], 4))
    tmp = np.empty(maxc + 1, np.int32)
    flags = np.empty(maxrow, np.int32)
    cur = -1
    nr = 0
    for i in range(a, b):
        c = pcell[i]
        if c != cur:
            nr = _rows_for_cell(c, cells, keys, vals, mask, cell_start, cbox, offs, m, rows, rbox)
            cur = c
        if start[i + 1] < start[b]:
            # the spare slot belongs to a later particle of this chunk, which
            # rewrites it after us
            _scan_rows(i, dim, xt, hs, hsmax, skin, rows, rbox, nr, flags, nbr, start[i])
        else:
            # the spare slot is another thread's (or past the end): go via tmp
            k = _scan_rows(i, dim, xt, hs, hsmax, skin, rows, rbox, nr, flags, tmp, 0)
            for q in range(k):
                nbr[start[i] + q] = tmp[q]


# The passes call their chunk body with dim a compile-time constant (a closure value): with
# dim a run-time value the candidate loops keep their dim branches and run ~2x slower. One
# pair of passes per dimension, compiled only when a scene of that dimension runs.
_PASSES = {}


def _passes(dim):
    if dim in _PASSES:
        return _PASSES[dim]
    D = dim

    @nb.njit(cache=True, parallel=True)
    def count_pass(xt, hs, hsmax, skin, pcell, cells, keys, vals, cell_start, cbox, offs, m,
                   chunks, counts):
        for ch in nb.prange(chunks.shape[0] - 1):
            _count_chunk(D, chunks[ch], chunks[ch + 1], xt, hs, hsmax, skin, pcell, cells, keys,
                         vals, cell_start, cbox, offs, m, counts)
        return 0

    @nb.njit(cache=True, parallel=True)
    def fill_pass(xt, hs, hsmax, skin, pcell, cells, keys, vals, cell_start, cbox, offs, m,
                  chunks, maxrow, counts, start, nbr):
        """Write the CSR rows; every particle's row is exactly counts[i] long."""
        maxc = 0
        for i in range(counts.shape[0]):
            maxc = max(maxc, counts[i])
        for ch in nb.prange(chunks.shape[0] - 1):
            _fill_chunk(D, chunks[ch], chunks[ch + 1], xt, hs, hsmax, skin, pcell, cells, keys,
                        vals, cell_start, cbox, offs, m, maxrow, maxc, start, nbr)
        return 0

    _PASSES[dim] = (count_pass, fill_pass)
    return _PASSES[dim]


def _row_offsets(dim, m):
    if dim == 1:
        return np.zeros((1, 2), np.int64)
    rng = np.arange(-m, m + 1)
    if dim == 2:
        return np.stack([rng, np.zeros_like(rng)], axis=1).astype(np.int64)
    bb, zz = np.meshgrid(rng, rng, indexing="ij")
    return np.ascontiguousarray(np.stack([bb.ravel(), zz.ravel()], axis=1).astype(np.int64))


def _chunks(n, nchunk):
    nchunk = max(1, min(nchunk, n))
    return np.linspace(0, n, nchunk + 1).astype(np.int64)


def default_skin(h, support):
    """0.1 * support * max(h)."""
    return DEFAULT_SKIN_FRACTION * support * (float(np.max(h)) if len(h) else 0.0)


def build(x, h, support, skin=None, cells_per_cutoff=1):
    """Sort particles into cells and build the full CSR neighbour list.

    Parameters
    ----------
    x : float64[N, dim]  positions (any order; e.g. the previous build's)
    h : float64[N]        smoothing lengths
    support : float      kernel support in units of h (``kernels.support(kern)``)
    skin : float or None list margin; default ``0.1 * support * max(h)``
    cells_per_cutoff : int  cells per interaction radius (1: 3^d stencil,
                         2: 5^d stencil of half-size cells, fewer candidates)

    Returns ``(order, nl)``: apply ``order`` to all per-particle arrays
    (``permute``); ``nl`` then indexes the permuted arrays.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    h = np.ascontiguousarray(h, dtype=np.float64)
    if x.ndim != 2 or h.shape != (x.shape[0],):
        raise ValueError("x must be [N, dim] and h [N]")
    n, dim = x.shape
    support = float(support)
    if skin is None:
        skin = default_skin(h, support)
    skin = float(skin)
    if skin < 0:
        raise ValueError("skin must be >= 0")
    if n == 0:
        nl = NeighbourList(np.zeros(1, np.int64), np.zeros(0, np.int32), x.copy(), h.copy(),
                           support, skin, 0.0, 0)
        return np.zeros(0, np.int64), nl
    if not (np.isfinite(x).all() and np.isfinite(h).all()):
        raise ValueError("non-finite position or smoothing length")
    m = int(cells_per_cutoff)
    r_max = support * float(h.max()) + skin
    if r_max <= 0.0:
        r_max = 1.0  # nothing can interact; any cell size is valid
    g = _make_grid(x, r_max / m, m)
    order = g.order
    _sort_cells_by_x(order, g.cell_start, x)
    xs = np.ascontiguousarray(x[order])
    hsrt = np.ascontiguousarray(h[order])
    hs = 0.5 * support * hsrt
    hsmax = float(hs.max())
    xt = np.ascontiguousarray(xs.T)
    cbox = _cell_boxes(xs, g.cell_start)
    offs = _row_offsets(dim, m)
    chunks = _chunks(n, 8 * nb.get_num_threads())
    counts = np.empty(n, np.int64)
    maxrow = (2 * m + 1) * int(np.diff(g.cell_start).max())  # a row spans at most 2m+1 cells
    count_pass, fill_pass = _passes(dim)
    count_pass(xt, hs, hsmax, skin, g.pcell, g.cells, g.keys, g.vals, g.cell_start, cbox, offs, m,
               chunks, counts)
    start = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=start[1:])
    # two passes and direct writes: the list's memory is touched once (a fresh
    # page costs more than recomputing the distances on the machines we run on)
    nbr = np.empty(start[-1], np.int32)
    fill_pass(xt, hs, hsmax, skin, g.pcell, g.cells, g.keys, g.vals, g.cell_start, cbox, offs, m,
              chunks, maxrow, counts, start, nbr)
    nl = NeighbourList(start, nbr, xs, hsrt, support, skin, float(g.cell_size), int(g.cells.shape[0]))
    return order, nl


# --------------------------------------------------------------------------- staleness


@nb.njit(cache=True, parallel=True)
def _top2_excess(x, x0, h, h0, half_s, nchunk):
    n = x.shape[0]
    # np.empty: every chunk writes its pair, and an np.full here would be a parallel loop
    # (another wake-up of the workers) of its own
    t1 = np.empty(nchunk)
    t2 = np.empty(nchunk)
    for ch in nb.prange(nchunk):
        a = -np.inf
        b = -np.inf
        for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            a, b = top2(a, b, excess(i, x, x0, h, h0, half_s))
        t1[ch] = a
        t2[ch] = b
    return merge_top2(t1, t2)


@nb.njit(cache=True, inline="always")
def excess(i, x, x0, h, h0, half_s):
    """e_i = |x_i - x_i^0| + support (h_i - h_i^0) / 2 (module doc)."""
    d2 = 0.0
    for k in range(x.shape[1]):
        dx = x[i, k] - x0[i, k]
        d2 += dx * dx
    return np.sqrt(d2) + half_s * (h[i] - h0[i])


@nb.njit(cache=True, inline="always")
def top2(a, b, e):
    """The two largest of a >= b and e."""
    if e > a:
        return e, a
    if e > b:
        return a, e
    return a, b


@nb.njit(cache=True)
def merge_top2(t1, t2):
    """Sum of the two largest over the chunks' pairs of largest values."""
    a = -np.inf
    b = -np.inf
    for ch in range(t1.shape[0]):
        a, b = top2(a, b, t1[ch])
        a, b = top2(a, b, t2[ch])
    return a + b


def used_margin(nl, x, h, support=None):
    """Sum of the two largest e_i = |x_i - x_i^0| + support (h_i - h_i^0)/2 (see module doc)."""
    n = nl.start.shape[0] - 1
    if n < 2:
        return -np.inf
    s = nl.support if support is None else float(support)
    nchunk = max(1, min(n, 4 * nb.get_num_threads()))
    return float(_top2_excess(np.ascontiguousarray(x), nl.x0, h, nl.h0, 0.5 * s, nchunk))


def needs_rebuild(nl, x, h, support=None):
    """True once some pair now in range might be missing from ``nl``.

    ``x`` and ``h`` are the current arrays in the list's (permuted) order.
    """
    return used_margin(nl, x, h, support) > nl.skin


# --------------------------------------------------------------------------- bare loop


@nb.njit(cache=True, parallel=True, fastmath=True)
def _bare(start, nbr, x, hs):
    n, dim = x.shape
    tot = 0
    for i in nb.prange(n):
        cnt = 0
        hi_ = hs[i]
        for p in range(start[i], start[i + 1]):
            j = nbr[p]
            d2 = 0.0
            for k in range(dim):
                dx = x[i, k] - x[j, k]
                d2 += dx * dx
            rc = hi_ + hs[j]
            if d2 < rc * rc:
                cnt += 1
        tot += cnt
    return tot


def bare_pair_sum(nl, x, h, support=None):
    """Floor loop: visit every listed pair once per particle, count those with r < S h_ij.

    Returns the number of ordered in-range pairs (2 x the unordered count).
    """
    s = nl.support if support is None else float(support)
    return int(_bare(nl.start, nl.nbr, np.ascontiguousarray(x), 0.5 * s * np.asarray(h, np.float64)))


@nb.njit(cache=True, parallel=True)
def _true_counts(start, nbr, x, hs, out):
    n, dim = x.shape
    for i in nb.prange(n):
        cnt = 0
        for p in range(start[i], start[i + 1]):
            j = nbr[p]
            d2 = 0.0
            for k in range(dim):
                dx = x[i, k] - x[j, k]
                d2 += dx * dx
            rc = hs[i] + hs[j]
            if d2 < rc * rc:
                cnt += 1
        out[i] = cnt


def neighbour_counts(nl, x, h, support=None):
    """Neighbours strictly in range (r < S h_ij) per particle, int64[N]."""
    s = nl.support if support is None else float(support)
    out = np.empty(nl.start.shape[0] - 1, np.int64)
    _true_counts(nl.start, nl.nbr, np.ascontiguousarray(x), 0.5 * s * np.asarray(h, np.float64), out)
    return out


# --------------------------------------------------------------------------- nearest neighbour


def _nearest_all(x):
    """Nearest other point of each point of one part: a k-d tree (scipy's cKDTree, exact)
    over the distinct positions. It replaced a compiled ring search over this module's
    cells that cost 6 s of compiling at every fresh install for a pass done once at set-up,
    and took the same time warm (1e5 to 1e6 points). Coincident points are taken out first:
    a tree cannot split a crowd of equal points and would search it pair by pair."""
    from scipy.spatial import cKDTree
    n = x.shape[0]
    out = np.full(n, np.inf)
    if n < 2:
        return out
    order = np.lexsort(x.T[::-1])
    xs = x[order]
    same = (xs[1:] == xs[:-1]).all(axis=1)          # row k+1 repeats row k
    first = np.concatenate(([True], ~same))         # the first row of each distinct position
    group = np.cumsum(first) - 1
    u = xs[first]
    d = np.full(u.shape[0], np.inf)
    if u.shape[0] > 1:
        d = cKDTree(u).query(u, k=2, workers=nb.get_num_threads())[0][:, 1]
    d[np.bincount(group) > 1] = 0.0
    out[order] = d[group]
    return out


def nearest_same_part(x, part_index):
    """Distance from each particle to its nearest other particle of the same part.

    ``part_index`` int[N] (any non-negative ids).  Returns float64[N] in the
    input order.  A particle alone in its part gets ``inf`` (it has no
    same-part neighbour); coincident particles give 0.  Each part is searched
    on its own grid, sized to that part's spacing.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    part_index = np.asarray(part_index)
    n = x.shape[0]
    out = np.full(n, np.inf)
    if n == 0:
        return out
    if not np.isfinite(x).all():
        raise ValueError("non-finite position")
    # python loop over parts only (few); all per-particle work is compiled
    srt = np.argsort(part_index, kind="stable")
    ps = part_index[srt]
    bounds = np.flatnonzero(np.diff(ps)) + 1
    for idx in np.split(srt, bounds):
        out[idx] = _nearest_all(np.ascontiguousarray(x[idx]))
    return out
