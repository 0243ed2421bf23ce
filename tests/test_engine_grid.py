"""Cell grid + neighbour list against an O(N^2) brute-force oracle."""

import os

# libgomp worker threads spin after every parallel region by default; on a shared
# 2-core machine they steal the core the Python glue between calls needs (x10
# slower tests). Must be set before the first parallel call.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import resource

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sphdyna.engine import grid

S = 2.0  # cubic support


def oracle_matrix(xs, hs_len, support, skin):
    """Pairs the list must hold, computed the way the module documents it."""
    hs = 0.5 * support * hs_len
    d2 = ((xs[:, None, :] - xs[None, :, :]) ** 2).sum(axis=-1)
    rc = (hs[:, None] + hs[None, :]) + skin
    a = d2 < rc * rc
    np.fill_diagonal(a, False)
    return a


def true_pairs(xs, h, support):
    """Pairs truly in range now: r < support * h_ij."""
    return oracle_matrix(xs, h, support, 0.0)


def list_matrix(nl):
    n = nl.n
    b = np.zeros((n, n), bool)
    rows = np.repeat(np.arange(n), np.diff(nl.start))
    b[rows, nl.nbr] = True
    # no duplicates in a row
    assert b.sum() == nl.nbr.shape[0]
    return b


def check_build(x, h, support=S, skin=None, m=1):
    order, nl = grid.build(x, h, support, skin, cells_per_cutoff=m)
    assert np.array_equal(np.sort(order), np.arange(x.shape[0]))
    xs, hs = grid.permute(order, x, h)
    assert np.array_equal(xs, nl.x0) and np.array_equal(hs, nl.h0)
    assert nl.start.dtype == np.int64 and nl.nbr.dtype == np.int32
    assert nl.start[0] == 0 and nl.start.shape == (x.shape[0] + 1,)
    a = oracle_matrix(xs, hs, support, nl.skin)
    b = list_matrix(nl)
    assert np.array_equal(a, b), f"{(a & ~b).sum()} missing, {(b & ~a).sum()} extra"
    assert np.array_equal(b, b.T)  # full, symmetric list
    # neighbours of each particle sorted by memory position (the sort keeps locality)
    return order, nl, xs, hs


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("m", [1, 2])
def test_random_variable_h(dim, m):
    rng = np.random.default_rng(10 + dim)
    n = 1200
    x = rng.random((n, dim))
    h = (0.015 if dim == 2 else 0.06) * (0.5 + rng.random(n))
    _, nl, _, _ = check_build(x, h, m=m)
    assert x.shape[1] == dim and nl.x0.shape[1] == dim
    assert nl.nbr.shape[0] > 4 * n  # a real test, not an empty list


@pytest.mark.parametrize("dim", [2, 3])
def test_clustered_and_spread(dim):
    rng = np.random.default_rng(3)
    blobs = [rng.normal(c, 0.01, size=(300, dim)) for c in rng.random((3, dim)) * 50]
    sparse = rng.random((200, dim)) * 50
    x = np.concatenate(blobs + [sparse])
    h = np.where(np.arange(x.shape[0]) < 900, 0.004, 0.8) * (0.7 + 0.6 * rng.random(x.shape[0]))
    check_build(x, h)
    check_build(x, h, skin=0.0)
    check_build(x, h, skin=1.0, m=2)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("frac", [1.0, 0.5, 1.0 / 3.0])
def test_lattice_on_cell_borders(dim, frac):
    """Spacing = (a fraction of) the interaction radius: particles sit on cell faces and
    pair distances hit the cutoff exactly (excluded by the strict '<')."""
    h0 = 0.1
    skin = 0.05
    rmax = S * h0 + skin
    k = 9 if dim == 2 else 6
    g = np.arange(k) * rmax * frac
    x = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim).copy()
    h = np.full(x.shape[0], h0)
    check_build(x, h, skin=skin)
    check_build(x, h, skin=skin, m=2)
    # and shifted to a far, large-coordinate origin
    check_build(x + 1234.5, h, skin=skin)


def test_exact_cell_multiples():
    # place particles exactly on the grid's own cell borders (found from a first build)
    rng = np.random.default_rng(1)
    n = 600
    h = np.full(n, 0.05)
    x = np.zeros((n, 3))
    _, nl0 = grid.build(np.array([[0.0, 0, 0], [1.0, 1.0, 1.0]]), h[:2], S)
    c = nl0.cell_size
    x = rng.integers(0, 8, size=(n, 3)).astype(float) * c
    x[0] = 0.0
    x[1] = 1.0
    x += 0.0
    # many duplicates: coincident particles must be listed (0 < rc)
    check_build(x, h)


def test_far_outlier_memory_bounded():
    rng = np.random.default_rng(5)
    n = 3000
    x = rng.random((n, 3))
    x[17] = [1.0e6, -1.0e6, 1.0e6]
    h = np.full(n, 0.03)
    grid.build(x[:10], h[:10], S)  # compiled and warm
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    grid.build(x, h, S)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert (rss1 - rss0) < 50_000  # KiB: no dense grid over the 1e6 box
    order, nl, xs, _ = check_build(x, h)
    assert nl.n_cells <= n
    k = int(np.flatnonzero(order == 17)[0])
    assert nl.start[k + 1] == nl.start[k]  # the outlier has no neighbours
    # also a 2D outlier and one at 1e12 with tiny h
    x2 = rng.random((500, 2))
    x2[0] = [1e12, 3.0]
    check_build(x2, np.full(500, 1e-3))


def test_all_in_one_cell():
    rng = np.random.default_rng(7)
    x = rng.random((700, 3))
    h = np.full(700, 5.0)  # support radius >> box
    _, nl, _, _ = check_build(x, h)
    assert nl.n_cells == 1
    assert nl.nbr.shape[0] == 700 * 699


def test_tiny_and_degenerate():
    for dim in (2, 3):
        order, nl = grid.build(np.zeros((0, dim)), np.zeros(0), S)
        assert order.shape == (0,) and nl.start.tolist() == [0] and nl.nbr.shape == (0,)
        assert not grid.needs_rebuild(nl, np.zeros((0, dim)), np.zeros(0))
        assert grid.bare_pair_sum(nl, np.zeros((0, dim)), np.zeros(0)) == 0
        order, nl = grid.build(np.ones((1, dim)), np.ones(1), S)
        assert order.tolist() == [0] and nl.start.tolist() == [0, 0]
        assert not grid.needs_rebuild(nl, np.full((1, dim), 1e9), np.ones(1) * 1e9)
        check_build(np.zeros((2, dim)), np.ones(2))  # coincident pair
        check_build(np.array([[0.0] * dim, [1.0] * dim]), np.zeros(2), skin=0.0)  # h = 0
        # all on one axis: flat extents in the other axes
        x = np.zeros((50, dim))
        x[:, 0] = np.linspace(0, 1, 50)
        check_build(x, np.full(50, 0.02))
    with pytest.raises(ValueError):
        grid.build(np.array([[np.nan, 0.0]]), np.ones(1), S)


@settings(max_examples=int(os.environ.get("SPHDYNA_HYPOTHESIS_EXAMPLES", "25")), deadline=None)
@given(
    st.integers(0, 60),
    st.sampled_from([2, 3]),
    st.integers(0, 2**31 - 1),
    st.floats(0.0, 0.3),
)
def test_property_random_small(n, dim, seed, skin):
    rng = np.random.default_rng(seed)
    # coarse coordinates produce duplicates and exact ties
    x = np.round(rng.random((n, dim)) * 4) / 4 if seed % 2 else rng.random((n, dim))
    h = rng.random(n) * 0.3
    if n:
        check_build(x, h, skin=skin)


@pytest.mark.parametrize("dim", [2, 3])
def test_bare_pair_sum_and_counts(dim):
    rng = np.random.default_rng(2)
    n = 800
    x = rng.random((n, dim))
    h = 0.03 * (1 + rng.random(n))
    order, nl = grid.build(x, h, S)
    xs, hs = grid.permute(order, x, h)
    t = true_pairs(xs, hs, S)
    assert grid.bare_pair_sum(nl, xs, hs) == t.sum()
    np.testing.assert_array_equal(grid.neighbour_counts(nl, xs, hs), t.sum(axis=1))


@pytest.mark.parametrize("dim", [2, 3])
def test_stale_list_stays_valid_until_rebuild(dim):
    """Move particles and grow h without re-sorting: while needs_rebuild is False the
    stale list must contain every true pair; it must eventually ask for a rebuild."""
    rng = np.random.default_rng(40 + dim)
    n = 400
    x = rng.random((n, dim))
    h = np.full(n, 0.04 if dim == 3 else 0.02) * (1 + 0.5 * rng.random(n))
    order, nl = grid.build(x, h, S)
    x, h = grid.permute(order, x, h)
    listed = list_matrix(nl)
    v = rng.normal(size=(n, dim))
    growth = 1.0 + 0.004 * rng.random(n)
    dt = 0.03 * nl.skin / np.abs(v).max()
    rebuilds = 0
    checked = 0
    for step in range(200):
        x = x + v * dt
        h = h * growth
        if grid.needs_rebuild(nl, x, h):
            rebuilds += 1
            order, nl = grid.build(x, h, S)
            x, h, v, growth = grid.permute(order, x, h, v, growth)
            listed = list_matrix(nl)
            continue
        missing = true_pairs(x, h, S) & ~listed
        assert not missing.any(), f"pair missed at step {step} without a rebuild request"
        checked += 1
    assert rebuilds >= 3 and checked > 100


def test_rebuild_bound_is_tight_head_on():
    """Two particles approaching head-on: the list is exact until the bound fires."""
    h = np.array([0.1, 0.1])
    skin = 0.02
    rc0 = S * 0.1 + skin
    x = np.array([[0.0, 0.0, 0.0], [rc0 * (1 + 1e-9), 0.0, 0.0]])  # just outside the list
    order, nl = grid.build(x, h, S, skin)
    assert nl.nbr.shape[0] == 0
    x, h = grid.permute(order, x, h)
    direction = np.sign(x[1, 0] - x[0, 0])
    step = skin / 2000.0
    for _ in range(3000):
        x[0, 0] += direction * step / 2
        x[1, 0] -= direction * step / 2
        if grid.needs_rebuild(nl, x, h):
            break
        # still not in true range, so nothing is missed
        assert abs(x[1, 0] - x[0, 0]) >= S * 0.1
    else:
        pytest.fail("needs_rebuild never fired")
    assert abs(x[1, 0] - x[0, 0]) >= S * 0.1 - 2 * step


def test_rebuild_bound_h_growth_only():
    x = np.array([[0.0, 0.0], [0.5, 0.0]])
    h = np.array([0.2, 0.2])
    skin = 0.05
    order, nl = grid.build(x, h, S, skin)
    x, h = grid.permute(order, x, h)
    assert nl.nbr.shape[0] == 0  # 0.5 >= 2*0.2 + 0.05
    for _ in range(10000):
        h = h * 1.0001
        if grid.needs_rebuild(nl, x, h):
            break
        assert 0.5 >= S * h.mean()  # the pair is not yet in range
    else:
        pytest.fail("needs_rebuild never fired")
    # shrinking h never asks for a rebuild by itself
    assert not grid.needs_rebuild(nl, x, nl.h0 * 0.5)


# --------------------------------------------------------------------------- nearest


def brute_nearest(x, part):
    d = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=-1))
    np.fill_diagonal(d, np.inf)
    d[part[:, None] != part[None, :]] = np.inf
    return d.min(axis=1)


def lattice(dim, k, dx, jitter, rng):
    g = np.arange(k) * dx
    x = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    return x + jitter * dx * (rng.random(x.shape) - 0.5)


@pytest.mark.parametrize("dim", [2, 3])
def test_nearest_lattices_and_clouds(dim):
    rng = np.random.default_rng(dim)
    k = 30 if dim == 2 else 10
    xa = lattice(dim, k, 0.01, 0.0, rng)
    d = grid.nearest_same_part(xa, np.zeros(len(xa), int))
    np.testing.assert_allclose(d, 0.01, rtol=1e-12)
    xb = lattice(dim, k, 0.01, 0.3, rng) + 0.5
    xc = rng.random((700, dim)) * 3 - 1
    xd = np.concatenate([rng.normal(0, 1e-3, (300, dim)), rng.random((30, dim)) * 100])
    x = np.concatenate([xa, xb, xc, xd])
    part = np.concatenate([np.zeros(len(xa)), np.ones(len(xb)), np.full(len(xc), 2), np.full(len(xd), 3)]).astype(int)
    perm = rng.permutation(len(x))
    x, part = x[perm], part[perm]
    np.testing.assert_allclose(grid.nearest_same_part(x, part), brute_nearest(x, part), rtol=1e-12)


def test_nearest_interleaved_parts_and_edge_cases():
    rng = np.random.default_rng(11)
    x = rng.random((900, 3))
    part = rng.integers(0, 4, 900)
    part[5] = 9  # alone in its part
    np.testing.assert_allclose(grid.nearest_same_part(x, part), brute_nearest(x, part), rtol=1e-12)
    assert np.isinf(grid.nearest_same_part(x, part)[5])
    # outlier, duplicates, collinear points
    y = rng.random((400, 2))
    y[0] = [1e6, 1e6]
    y[1] = y[2]
    np.testing.assert_allclose(grid.nearest_same_part(y, np.zeros(400, int)), brute_nearest(y, np.zeros(400, int)), rtol=1e-12)
    z = np.zeros((40, 3))
    z[:, 2] = np.cumsum(rng.random(40))
    np.testing.assert_allclose(grid.nearest_same_part(z, np.zeros(40, int)), brute_nearest(z, np.zeros(40, int)), rtol=1e-12)
    same = np.ones((25, 3))
    assert (grid.nearest_same_part(same, np.zeros(25, int)) == 0).all()
    assert grid.nearest_same_part(np.zeros((0, 3)), np.zeros(0, int)).shape == (0,)
    assert np.isinf(grid.nearest_same_part(np.zeros((1, 2)), np.zeros(1, int))).all()


def test_stable_sort_is_numpys_stable_argsort():
    """The merge sort that orders a crowded cell by x (grid._stable_sort) against numpy's
    stable argsort: same order, ties kept in their first order."""
    rng = np.random.default_rng(7)
    for n in (0, 1, 2, 3, 5, 31, 33, 64, 100, 1000, 4097):
        keys = rng.integers(0, 25, n).astype(np.float64)
        vals = rng.permutation(n).astype(np.int64)
        ref = np.argsort(keys, kind="stable")
        k, v = keys.copy(), vals.copy()
        grid._stable_sort(k, v)
        assert np.array_equal(v, vals[ref]) and np.array_equal(k, keys[ref]), n
