"""Cell-linked list against brute force, in 2D and 3D."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ditchsim.sph.neighbours import CellGrid, CellList, neighbours_of_point


def _check(pts, radius, grid):
    cl = CellList(grid, len(pts))
    order = cl.build(np.ascontiguousarray(pts.T))
    pos = np.ascontiguousarray(pts[order].T)
    assert np.all(np.diff(cl.cell_sorted) >= 0)  # sorted by cell
    out = np.zeros(len(pts), dtype=np.int64)
    for i in range(len(pts)):
        n = neighbours_of_point(pos[:, i].copy(), pos, cl.cell_start, grid.x0, grid.y0, grid.z0, grid.size,
                                grid.ncx, grid.ncy, grid.ncz, radius, out)
        found = set(order[out[:n]].tolist())
        d2 = np.sum((pts - pts[order[i]]) ** 2, axis=1)
        assert found == set(np.flatnonzero(d2 < radius * radius).tolist())


@settings(max_examples=30, deadline=None)
@given(st.integers(min_value=1, max_value=300), st.integers(min_value=0, max_value=2 ** 31 - 1),
       st.sampled_from([2, 3]))
def test_matches_brute_force(n, seed, dim):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.5, 1.5, size=(n, dim))  # some points outside the grid box: clamped, still exact
    radius = 0.1
    size = radius * (0.5 if seed % 2 else 1.0)
    grid = (CellGrid.covering(0.0, 0.0, 1.0, 1.0, size) if dim == 2
            else CellGrid.covering(0.0, 0.0, 1.0, 1.0, size, 0.0, 1.0))
    _check(pts, radius, grid)


@pytest.mark.parametrize("dim", [2, 3])
def test_sort_is_stable_and_deterministic(dim):
    rng = np.random.default_rng(1)
    pts = np.ascontiguousarray(rng.uniform(0, 1, size=(500, dim)).T)
    grid = (CellGrid.covering(0.0, 0.0, 1.0, 1.0, 0.05) if dim == 2
            else CellGrid.covering(0.0, 0.0, 1.0, 1.0, 0.05, 0.0, 1.0))
    a = CellList(grid, 500).build(pts).copy()
    b = CellList(grid, 500).build(pts).copy()
    np.testing.assert_array_equal(a, b)
    cl = CellList(grid, 500)
    cl.build(pts)
    for c in np.unique(cl.cell_sorted):
        idx = a[cl.cell_sorted == c]
        assert np.all(np.diff(idx) > 0)  # original order kept inside a cell
