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


def _window_neighbours(pos, cl, grid, i, h, sym, lz):
    """(neighbour, image) pairs of particle i within 2h as the solver's passes walk them: image_planes, then
    the rows of row_window (cells of side h), in order."""
    from ditchsim.sph.neighbours import cell_coords, image_planes, in_grid, plane_gap, row_window

    three = pos.shape[0] == 3
    support2, reach = 4.0 * h * h, 2.0 * h
    xi, yi, zi = pos[0, i], pos[1, i], pos[-1, i]
    lo_cells = min(grid.ncz, int((reach - grid.z0) // grid.size) + 1) if three else 0
    hi_cell0 = max(0, int((lz - reach - grid.z0) // grid.size)) if three else 0
    cx, cy, cz = cell_coords(cl.cell_sorted[i], grid.ncx, grid.ncy)
    inside = in_grid(xi, yi, zi, grid.x0, grid.y0, grid.z0, h, grid.ncx, grid.ncy, grid.ncz, three)
    out = []
    for kimg in range(3 if three else 1):
        p0, p1, zs, zsh = image_planes(kimg, cz, grid.ncz, zi, reach, sym, lz, lo_cells, hi_cell0)
        for pz in range(p0, p1):
            gz = plane_gap(zi, grid.z0, h, pz, zs, zsh, inside and three)
            for row in range(max(cy - 2, 0), min(cy + 3, grid.ncy)):
                j0, j1 = row_window(cl.cell_start, grid.ncx, pz * grid.ncy + row, row, cx, xi, yi, grid.x0,
                                    grid.y0, h, gz, support2, inside)
                for j in range(j0, j1):
                    d = pos[:, i] - pos[:, j]
                    if three:
                        d[2] = zi - (zs * pos[2, j] + zsh)
                    if d @ d < support2 and not (j == i and kimg == 0):
                        out.append((j, kimg))
    return out


@settings(max_examples=25, deadline=None)
@given(st.integers(min_value=2, max_value=200), st.integers(min_value=0, max_value=2 ** 31 - 1),
       st.sampled_from([2, 3]), st.booleans())
def test_the_solvers_narrowed_windows_find_exactly_the_neighbours_within_2h(n, seed, dim, on_faces):
    """row_window leaves out only cells wholly beyond 2h: every pair (and, at a symmetry plane, every mirror
    image) closer than 2h is found, whatever the particle's place: inside the grid, on a cell face exactly
    (on_faces: coordinates on the lattice of cell faces), or outside the grid's box (clamped)."""
    h = 0.05
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.2, 1.2, size=(n, dim))
    if on_faces:
        pts = np.round(pts / h) * h
    lz = 1.0
    sym = 3 if dim == 3 else 0
    if dim == 3:
        pts[:, 2] = np.clip(pts[:, 2], 0.0, lz)  # the water stays between its symmetry planes (reflect_z)
    grid = (CellGrid.covering(0.0, 0.0, 1.0, 1.0, h) if dim == 2 else CellGrid.covering(0.0, 0.0, 1.0, 1.0, h, 0.0, lz))
    cl = CellList(grid, n)
    order = cl.build(np.ascontiguousarray(pts.T))
    pos = np.ascontiguousarray(pts[order].T)
    for i in range(n):
        found = _window_neighbours(pos, cl, grid, i, h, sym, lz)
        assert len(found) == len(set(found))
        d = pos - pos[:, i:i + 1]
        expect = {(j, 0) for j in np.flatnonzero(np.sum(d * d, axis=0) < 4 * h * h) if j != i}
        if dim == 3:
            for kimg, (zs, zsh) in ((1, (-1.0, 0.0)), (2, (-1.0, 2.0 * lz))):
                img = pos.copy()
                img[2] = zs * img[2] + zsh
                d = img - pos[:, i:i + 1]
                expect |= {(j, kimg) for j in np.flatnonzero(np.sum(d * d, axis=0) < 4 * h * h)}
        assert set(found) == expect
