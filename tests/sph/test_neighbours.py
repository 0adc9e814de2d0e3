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


def _pair_list(pts, kind, h, cap=None, skin=0.0, moved=None):
    """The list as the solver fills it: the 2D continuity pass records it on its cell walk (PairList.fill), here
    with water at rest (the list depends on the positions and kinds alone). With a ``skin`` (x h) the cells are
    h + s/2 wide and the candidates are found at ``pts``, the list among them after the particles moved by
    ``moved`` (n, 2), as between two rebuilds."""
    from ditchsim.sph.equations import listed_rates
    from ditchsim.sph.neighbours import PairList, SkinList

    s = skin * h
    grid = CellGrid.covering(0.0, 0.0, 1.0, 1.0, h + 0.5 * s)  # the solver's cells
    cl = CellList(grid, len(pts))
    order = cl.build(np.ascontiguousarray(pts.T))
    pos = np.ascontiguousarray(pts[order].T)
    kind = np.ascontiguousarray(kind[order])
    q = PairList(len(pts), 1.5)
    if cap is not None:
        q.grow(cap / q.PAIR_MARGIN)
    cand = (np.zeros((0, 1), dtype=np.int32), np.zeros(0, dtype=np.int32))
    if s > 0.0:
        sk = SkinList(len(pts), 2, h, skin, 1.5)
        assert sk.skin == s
        if cap is not None:
            sk.grow(cap / sk.PAIR_MARGIN)
        sk.rebuild(pos, kind, cl)
        if moved is not None:
            pos = pos + np.ascontiguousarray(moved[order].T)
            assert sk.holds(pos)
        cand = (sk.nbr, sk.count)
    continuity = listed_rates(s > 0.0)[0]
    vel, rho, drho = np.zeros_like(pos), np.full(len(pts), 1000.0), np.empty(len(pts))
    q.fill(lambda *rows: continuity(pos, vel, rho, kind, cl.cell_sorted, cl.cell_start, grid.ncx, grid.ncy, *cand,
                                    h, 0, 1.0, 10.0, 0.1, 1000.0, 0.0, drho, *rows))
    return pos, kind, q


def _brute_pairs(pos, kind, i, h):
    d2 = np.sum((pos - pos[:, i:i + 1]) ** 2, axis=0)
    near = (d2 < 4.0 * h * h) & (np.arange(pos.shape[1]) != i)
    if kind[i] != 0:
        near &= kind == 0  # a dummy's passes read only its fluid neighbours
    return near, np.sqrt(d2)


@settings(max_examples=20, deadline=None)
@given(st.integers(min_value=2, max_value=400), st.integers(min_value=0, max_value=2 ** 31 - 1),
       st.sampled_from([0.0, 0.2, 0.5]))
def test_pair_list_holds_every_neighbour_within_2h_with_its_kernel_gradient(n, seed, skin):
    """The 2D neighbour list against brute force: the same neighbours (fluid, wall and body for a fluid
    particle, fluid only for a dummy, none for excluded spray), each with F = (1/r) dW/dr of its distance. With a
    skin, after every particle moved in a random direction by up to just under s/2 since the candidates were
    found (the most a rebuild allows: SkinList.holds), some pairs closing by almost s."""
    from ditchsim.sph.kernels import kernel_gradient_factors

    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.2, 1.2, size=(n, 2))
    kind = rng.choice(np.array([0, 0, 0, 1, 2, 3], dtype=np.int8), size=n)
    h = 0.06
    f_scale = abs(kernel_gradient_factors(np.zeros(1), h)[0])
    angle = rng.uniform(0.0, 2.0 * np.pi, n)
    reach = 0.5 * skin * h * (1.0 - 1e-9) * np.sqrt(rng.uniform(0.8, 1.0, n))
    moved = np.column_stack([np.cos(angle), np.sin(angle)]) * reach[:, None]
    moved[kind == 1] = 0.0  # the tank walls stay
    pos, kind, q = _pair_list(pts, kind, h, skin=skin, moved=moved)
    for i in range(n):
        near, r = _brute_pairs(pos, kind, i, h)
        if kind[i] >= 3:
            near[:] = False
        assert q.count[i] == near.sum() <= q.cap
        listed = q.nbr[i, :q.count[i]]
        assert set(listed.tolist()) == set(np.flatnonzero(near).tolist())
        # round-off of q = r/h, relative to F's scale (F -> 0 at the support's edge, where rtol alone fails)
        np.testing.assert_allclose(q.nbf[i, :q.count[i]], kernel_gradient_factors(r[listed], h), rtol=1e-12,
                                   atol=1e-12 * f_scale)


def test_pair_list_grows_for_a_particle_with_more_neighbours_than_its_rows():
    """Water squeezed to a third of its spacing has ~9 times the lattice's neighbours: the rows grow and the
    list is complete."""
    h = 0.03
    g = np.arange(0.3, 0.5, 0.02 / 3.0)
    pts = np.array([(a, b) for a in g for b in g])
    kind = np.zeros(len(pts), dtype=np.int8)
    pos, kind, q = _pair_list(pts, kind, h, cap=8)
    assert q.cap >= q.count.max() > 8
    for i in range(0, len(pts), 37):
        near, _ = _brute_pairs(pos, kind, i, h)
        assert set(q.nbr[i, :q.count[i]].tolist()) == set(np.flatnonzero(near).tolist())


@pytest.mark.parametrize("skin", [0.0, 0.3])
def test_pair_list_grows_for_a_particle_with_more_neighbours_than_its_rows_with_a_skin(skin):
    """The same squeezed water with the candidates kept (their rows cut to 8 too): both lists grow."""
    h = 0.03
    g = np.arange(0.3, 0.5, 0.02 / 3.0)
    pts = np.array([(a, b) for a in g for b in g])
    kind = np.zeros(len(pts), dtype=np.int8)
    pos, kind, q = _pair_list(pts, kind, h, cap=8, skin=skin)
    assert q.cap >= q.count.max() > 8  # the neighbour list's rows grew (and the candidates' before them)
    for i in range(0, len(pts), 37):
        near, _ = _brute_pairs(pos, kind, i, h)
        assert set(q.nbr[i, :q.count[i]].tolist()) == set(np.flatnonzero(near).tolist())


def test_a_particle_moved_by_half_the_skin_or_a_nan_calls_for_a_rebuild():
    from ditchsim.sph.neighbours import SkinList

    h = 0.06
    sk = SkinList(3, 2, h, 0.3, 1.5)
    skin = sk.skin
    assert skin == 0.3 * h
    pos = np.zeros((2, 3))
    sk.ref[:] = pos
    assert sk.holds(pos)
    pos[0, 1] = 0.5 * skin * (1.0 - 1e-12)
    assert sk.holds(pos)
    pos[0, 1] = 0.5 * skin
    assert not sk.holds(pos)
    pos[0, 1] = 0.0
    pos[1, 2] = np.nan
    assert not sk.holds(pos)
