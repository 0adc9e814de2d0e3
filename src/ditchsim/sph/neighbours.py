"""Cell-linked list: particles sorted by cell, with the first index of every cell, in 2D and 3D.

The domain box is cut into square (cubic) cells of side h (half the kernel support 2h; h + s/2 in 2D with the
skin of :class:`SkinList`), numbered row by row and plane by plane, ``c = (cz * ncy + cy) * ncx + cx`` (2D: one
plane, ncz = 1, cz = 0). Every step (in 2D with the skin, at every rebuild) the
particles are counting-sorted by cell (stable, O(N), so the order is deterministic) and the state arrays are
permuted into that order; the neighbours of a particle in cell (cx, cy, cz) are then the contiguous index
ranges ``cell_start[row*ncx + cx-2] : cell_start[row*ncx + cx+3]`` of the rows ``row = cz'*ncy + cy'`` for
cy' = cy-2..cy+2 and cz' = cz-2..cz+2 (a 5h x 5h square in 2D, a 5h x 5h x 5h cube in 3D: 30 % and 55 %
fewer candidates than 3 x 3 (x 3) cells of side 2h). Particles outside the box are clamped into the border
cells: clamping never increases the cell distance of a pair, so every pair closer than 2h is still within
reach and the search stays exact (only slower). Positions are structure-of-arrays rows, ``pos[k]`` the k-th
coordinate of every particle (x, y and, in 3D, z).

In 2D the neighbours are searched once per step (:class:`PairList`): the continuity pass records every particle's
neighbours within 2h, in the order it meets them, with the kernel gradient factor F of each pair, and the
wall pressure and momentum passes read the list instead of walking the cells again (all three see the same
positions, r^{n+1}: module :mod:`ditchsim.sph.integrator`). Found by the cell walk, the sums run over the same
neighbours in the same order with the same F, so the result is bit for bit that of the walk. With a skin s
(``numerics.neighbour_skin``, the default; :class:`SkinList`) the continuity pass searches among candidates kept
across steps, every neighbour within 2h + s at the last rebuild, and the state is sorted by cell only at a
rebuild, when a particle has moved by s/2: the same neighbours, in the rebuild's order. The cells are then
h + s/2 wide, so that a walk of 2 cells each side over the rebuild's cells still reaches 2h + s, and every other
pass that walks them (probes, shifting) stays exact between rebuilds. In 3D a particle has about 4 times the
neighbours, and the list would take 1.1-1.4 kB per particle: the 3D passes walk the cells, each fluid pair
once (:func:`ditchsim.sph.equations.symmetric_rates`, in the blocks of :func:`sweep_phase`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ditchsim.sph.kernels import f_of_q


@dataclass(frozen=True)
class CellGrid:
    """A fixed box of cells: lower corner (x0, y0, z0) [m], cell side [m], counts ncx x ncy x ncz (ncz = 1 and
    z0 = 0 in 2D)."""

    x0: float
    y0: float
    size: float
    ncx: int
    ncy: int
    z0: float = 0.0
    ncz: int = 1

    @classmethod
    def covering(cls, xmin: float, ymin: float, xmax: float, ymax: float, size: float,
                 zmin: float | None = None, zmax: float | None = None) -> CellGrid:
        """Smallest grid of cells of side ``size`` covering the box, with one spare cell on each side (a 2D
        grid without zmin, zmax)."""
        ncx = int(np.ceil((xmax - xmin) / size)) + 2
        ncy = int(np.ceil((ymax - ymin) / size)) + 2
        if zmin is None or zmax is None:
            return cls(xmin - size, ymin - size, size, max(ncx, 1), max(ncy, 1))
        ncz = int(np.ceil((zmax - zmin) / size)) + 2
        return cls(xmin - size, ymin - size, size, max(ncx, 1), max(ncy, 1), zmin - size, max(ncz, 1))

    @property
    def n_cells(self) -> int:
        return self.ncx * self.ncy * self.ncz


@njit(cache=True, inline="always")
def row_span(cell_start, ncx, row, cx):
    """Index range [j0, j1) of the particles in the cells cx - 2 .. cx + 2 of cell row ``row``.

    Cells are h wide and the kernel support is 2h, so two cells each side cover it; particles are sorted by
    cell, so the five cells of a row are one contiguous range. Every neighbour loop walks the rows
    ``cz' * ncy + cy'`` for cy' = cy - 2 .. cy + 2 (and cz' = cz - 2 .. cz + 2 in 3D) and takes this range in
    each (the one place that knows the window).
    """
    return cell_start[row * ncx + max(cx - 2, 0)], cell_start[row * ncx + min(cx + 2, ncx - 1) + 1]


@njit(cache=True, inline="always")
def image_planes(kimg, cz, ncz, zi, reach, sym, lz, lo_cells, hi_cell0):
    """The cell planes to search, and the map z -> sign z + shift, for a particle at ``zi`` in cell plane
    ``cz``: its neighbours themselves (kimg = 0), or their mirror images in the free-slip symmetry planes of a
    3D tank, z = 0 (kimg = 1, image z = -z; flag 1 of ``sym``) and z = lz (kimg = 2, image z = 2 lz - z; flag
    2). An image plane is searched (its first ``lo_cells`` or its cells from ``hi_cell0`` up) only when the
    particle lies within ``reach`` of it; otherwise the range is empty. A mirror image has the neighbour's
    pressure and density, its velocity with vz reversed; a particle's own image counts (it is what keeps the
    water off the plane)."""
    if kimg == 0:
        return max(cz - 2, 0), min(cz + 3, ncz), 1.0, 0.0
    if kimg == 1:
        if (sym & 1) != 0 and zi < reach:
            return 0, lo_cells, -1.0, 0.0
        return 0, 0, -1.0, 0.0
    if (sym & 2) != 0 and zi > lz - reach:
        return hi_cell0, ncz, -1.0, 2.0 * lz
    return 0, 0, -1.0, 2.0 * lz


@njit(cache=True, inline="always")
def pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three):
    """(dx, dy, dz, r^2) from neighbour ``j`` (or its mirror image: z -> zs z + zsh, :func:`image_planes`) to
    the particle at (xi, yi, zi); dz = 0 and r^2 = dx^2 + dy^2 in 2D (``three`` False, a compile-time constant
    of the caller, so the 2D passes do exactly the 2D arithmetic)."""
    dx = xi - x[j]
    dy = yi - y[j]
    r2 = dx * dx + dy * dy
    dz = 0.0
    if three:
        dz = zi - (zs * z[j] + zsh)
        r2 += dz * dz
    return dx, dy, dz, r2


@njit(cache=True, inline="always")
def cell_coords(c, ncx, ncy):
    """(cx, cy, cz) of cell number ``c`` (cz = 0 in 2D, where c < ncx ncy)."""
    cx = c % ncx
    rest = c // ncx
    return cx, rest % ncy, rest // ncy


@njit(cache=True, fastmath=False, parallel=True)
def cell_index(pos, x0, y0, z0, size, ncx, ncy, ncz, out):
    """Cell number of every particle, clamped into the grid (``pos`` rows x, y[, z])."""
    inv = 1.0 / size
    three = pos.shape[0] == 3
    x = pos[0]
    y = pos[1]
    for i in prange(x.shape[0]):
        cx = int(np.floor((x[i] - x0) * inv)) if x[i] == x[i] else 0
        cy = int(np.floor((y[i] - y0) * inv)) if y[i] == y[i] else 0
        cx = min(max(cx, 0), ncx - 1)
        cy = min(max(cy, 0), ncy - 1)
        cz = 0
        if three:
            z = pos[2, i]
            cz = int(np.floor((z - z0) * inv)) if z == z else 0
            cz = min(max(cz, 0), ncz - 1)
        out[i] = (cz * ncy + cy) * ncx + cx


@njit(cache=True, fastmath=False)
def counting_sort(cell, n_cells, order, cell_start):
    """Stable counting sort by cell: ``order[k]`` is the old index of the k-th particle in cell order;
    ``cell_start`` (length n_cells + 1) receives the first sorted index of every cell."""
    cell_start[:] = 0
    for i in range(cell.shape[0]):
        cell_start[cell[i] + 1] += 1
    for c in range(n_cells):
        cell_start[c + 1] += cell_start[c]
    # cursor per cell, reusing a scratch copy of the starts
    cursor = cell_start[:-1].copy()
    for i in range(cell.shape[0]):
        c = cell[i]
        order[cursor[c]] = i
        cursor[c] += 1


@njit(cache=True, fastmath=False, parallel=True)
def gather_f8(src, order, dst):
    """dst[k] = src[order[k]] (float64)."""
    for k in prange(order.shape[0]):
        dst[k] = src[order[k]]


@njit(cache=True, fastmath=False, parallel=True)
def gather_i4(src, order, dst):
    """dst[k] = src[order[k]] (int32)."""
    for k in prange(order.shape[0]):
        dst[k] = src[order[k]]


@njit(cache=True, fastmath=False, parallel=True)
def gather_i1(src, order, dst):
    """dst[k] = src[order[k]] (int8)."""
    for k in prange(order.shape[0]):
        dst[k] = src[order[k]]


@njit(cache=True, fastmath=False)
def neighbours_of_point(pt, pos, cell_start, x0, y0, z0, size, ncx, ncy, ncz, radius, out):
    """Indices of the particles within ``radius`` of the point ``pt`` (x, y[, z]), written to ``out``; returns
    their count. Used for tests (the solver loops inline with reach 2 on cells of side h)."""
    three = pos.shape[0] == 3
    cx = min(max(int(np.floor((pt[0] - x0) / size)), 0), ncx - 1)
    cy = min(max(int(np.floor((pt[1] - y0) / size)), 0), ncy - 1)
    cz = min(max(int(np.floor((pt[2] - z0) / size)), 0), ncz - 1) if three else 0
    reach = int(np.ceil(radius / size))
    r2max = radius * radius
    n = 0
    for pz in range(max(cz - reach, 0), min(cz + reach + 1, ncz)):
        for row in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
            base = (pz * ncy + row) * ncx
            j0 = cell_start[base + max(cx - reach, 0)]
            j1 = cell_start[base + min(cx + reach, ncx - 1) + 1]
            for j in range(j0, j1):
                r2 = 0.0
                for k in range(pos.shape[0]):
                    d = pt[k] - pos[k, j]
                    r2 += d * d
                if r2 < r2max:
                    out[n] = j
                    n += 1
    return n


class CellList:
    """Scratch arrays of the cell-linked list for N particles on a fixed :class:`CellGrid`."""

    def __init__(self, grid: CellGrid, n: int):
        self.grid = grid
        self.cell = np.zeros(n, dtype=np.int32)
        self.cell_sorted = np.zeros(n, dtype=np.int32)
        self.order = np.zeros(n, dtype=np.int32)
        self.cell_start = np.zeros(grid.n_cells + 1, dtype=np.int32 if n < 2**31 else np.int64)

    def build(self, pos: np.ndarray) -> np.ndarray:
        """Sort by cell the particles at ``pos`` (rows x, y[, z]); return ``order`` (old index of each sorted
        slot). ``cell_sorted`` is then the cell of each particle in the new order, ``cell_start`` the first
        sorted index of each cell."""
        g = self.grid
        cell_index(pos, g.x0, g.y0, g.z0, g.size, g.ncx, g.ncy, g.ncz, self.cell)
        counting_sort(self.cell, g.n_cells, self.order, self.cell_start)
        gather_i4(self.cell, self.order, self.cell_sorted)
        return self.order

    @property
    def nbytes(self) -> int:
        return self.cell.nbytes + self.cell_sorted.nbytes + self.order.nbytes + self.cell_start.nbytes


@njit(cache=True, inline="always")
def record_pair(nbr, nbf, i, m, cap, j, r2, inv_h, wc, inv_h2, kid):
    """Put neighbour j (at r^2 = ``r2``) into slot m of particle i's row, if the row has one; return its F_ij."""
    f = f_of_q(r2 ** 0.5 * inv_h, wc, inv_h2, kid)
    if m < cap:
        nbr[i, m] = j
        nbf[i, m] = f
    return f


@njit(cache=True)
def largest(count):
    """The largest entry of ``count`` (0 for none): serial, exact."""
    biggest = 0
    for i in range(count.shape[0]):
        if count[i] > biggest:
            biggest = count[i]
    return biggest


def lattice_neighbours(h_over_dx: float, reach_over_h: float = 2.0) -> int:
    """Neighbours within ``reach_over_h`` h (the kernel support 2h by default) of a particle of the square lattice
    of spacing dx (itself not counted)."""
    reach = reach_over_h * h_over_dx
    k = int(np.ceil(reach))
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    return int(np.count_nonzero(i * i + j * j < reach * reach)) - 1


class PairList:
    """The 2D neighbour list of N particles (module docstring): ``nbr`` (int32) and ``nbf`` (float64 F_ij)
    rows of ``cap`` entries, ``count`` per particle (12 bytes per entry).

    The rows start at :attr:`INITIAL` times the lattice's neighbours (24 at h = 1.5 dx): the most a fluid
    particle had in the bundled cases, tracked every 10 steps over whole runs, was 1.29 (plate30, dx 0.01 m),
    1.33 (wedge30, 0.005 m), 1.38 (elastic_gate, 0.002 m, to 0.2 s) and 1.45 times (dambreak, 0.02 m, to 1.2 s,
    through the impact on the far wall). A particle with more makes the rows :attr:`PAIR_MARGIN` times its
    count and the pass walks again (:meth:`fill`), so the list is always complete. The rows are per particle,
    the layout a CPU thread reads best; a GPU backend would store them slot by slot (``nbr[k, i]``), so that
    neighbouring threads read neighbouring addresses."""

    INITIAL = 1.5
    PAIR_MARGIN = 1.25

    def __init__(self, n: int, h_over_dx: float):
        self.n = n
        self.count = np.zeros(n, dtype=np.int32)
        self._alloc(self.initial_capacity(h_over_dx))

    @classmethod
    def initial_capacity(cls, h_over_dx: float) -> int:
        return int(np.ceil(cls.INITIAL * lattice_neighbours(h_over_dx))) + 1

    def _alloc(self, cap: int) -> None:
        self.cap = cap
        self.nbr = np.zeros((self.n, cap), dtype=np.int32)
        self.nbf = np.zeros((self.n, cap), dtype=np.float64)

    def fill(self, walk) -> None:
        """Fill the list by ``walk(cap, nbr, nbf, count)``, a pass that records every particle's neighbours into
        the rows (:func:`ditchsim.sph.equations.listed_rates`' continuity pass) and returns the largest count:
        while a particle had more than the rows hold, the rows grow and the pass walks again."""
        fill_rows(self, walk, ("nbr", "nbf"))

    def grow(self, biggest: int) -> None:
        """Rows for ``biggest`` neighbours with the margin (the contents are lost: fill again)."""
        self._alloc(int(np.ceil(self.PAIR_MARGIN * biggest)))

    @staticmethod
    def bytes_per_particle(cap: int) -> int:
        return cap * (4 + 8) + 4

    @property
    def nbytes(self) -> int:
        return self.nbr.nbytes + self.nbf.nbytes + self.count.nbytes


def fill_rows(rows, walk, fields: tuple[str, ...]) -> None:
    """Fill a list's rows (:class:`PairList`, :class:`SkinList`) by ``walk(cap, *rows.<fields>, count)``, a pass that
    records at most ``cap`` entries per particle and returns the largest true count: while a particle had more
    than the rows hold, the rows grow (``rows.grow``, new arrays) and the pass walks again."""
    while (biggest := walk(rows.cap, *(getattr(rows, f) for f in fields), rows.count)) > rows.cap:
        rows.grow(biggest)


class SkinList:
    """The 2D candidate list of N particles, kept across steps (a Verlet list with a skin; Verlet 1967): every
    particle's neighbours within 2h + s at the last rebuild, ``s`` the skin (``numerics.neighbour_skin`` x h), in
    the cell walk's order, and the positions ``ref`` they were found at (a dummy's fluid neighbours only, as
    :class:`PairList`).

    A pair closer than 2h now was closer than 2h + s at the rebuild while no particle has moved by s/2 since
    (:meth:`holds`): each step's continuity pass then finds its neighbours among the candidates
    (:func:`ditchsim.sph.equations.listed_rates`, skin variant) instead of walking the cells, and the state is
    sorted by cell only at a rebuild. The cells are h + s/2 wide (:class:`ditchsim.sph.simulation.Simulation`), so
    every other pass that walks 2 cells each side (probes, shifting) still reaches every particle within 2h of a
    particle or a point while the cells are those of the rebuild: the search stays exact between rebuilds.
    ``nbr`` (int32) rows of ``cap`` entries and ``count`` (4 bytes per entry), ``ref`` dim rows (8 bytes)."""

    INITIAL = PairList.INITIAL
    PAIR_MARGIN = PairList.PAIR_MARGIN

    def __init__(self, n: int, dim: int, h: float, skin_over_h: float, h_over_dx: float):
        self.n = n
        self.skin = skin_over_h * h
        self.radius2 = (2.0 * h + self.skin) ** 2
        self.count = np.zeros(n, dtype=np.int32)
        self.ref = np.zeros((dim, n))
        self.rebuilds = 0
        self._alloc(self.initial_capacity(h_over_dx, skin_over_h))  # as layout.pair_list_bytes counts it

    @classmethod
    def initial_capacity(cls, h_over_dx: float, skin_over_h: float) -> int:
        return int(np.ceil(cls.INITIAL * lattice_neighbours(h_over_dx, 2.0 + skin_over_h))) + 1

    def _alloc(self, cap: int) -> None:
        self.cap = cap
        self.nbr = np.zeros((self.n, cap), dtype=np.int32)

    def grow(self, biggest: int) -> None:
        """Rows for ``biggest`` candidates with the margin (the contents are lost: fill again)."""
        self._alloc(int(np.ceil(self.PAIR_MARGIN * biggest)))

    def holds(self, pos: np.ndarray) -> bool:
        """Whether the list still holds every pair within 2h at positions ``pos``: no particle has moved by s/2
        or more since the rebuild (a pair's distance then changed by less than s)."""
        return not moved_beyond(pos, self.ref, 0.25 * self.skin * self.skin)

    def rebuild(self, pos: np.ndarray, kind: np.ndarray, cells: CellList) -> None:
        """The candidates of the particles at ``pos``, sorted by cell in ``cells`` (their order now)."""
        self.ref[:] = pos
        g = cells.grid
        fill_rows(self, lambda cap, nbr, count: record_candidates(self.ref, kind, cells.cell_sorted,
                                                                  cells.cell_start, g.ncx, g.ncy, self.radius2,
                                                                  cap, nbr, count), ("nbr",))
        self.rebuilds += 1

    @staticmethod
    def bytes_per_particle(cap: int, dim: int) -> int:
        return cap * 4 + 4 + 8 * dim

    @property
    def nbytes(self) -> int:
        return self.nbr.nbytes + self.count.nbytes + self.ref.nbytes


@njit(cache=True)
def moved_beyond(pos, ref, limit2):
    """Whether any particle is at a squared distance ``limit2`` or more from its position in ``ref`` (serial, with
    an early exit: exact)."""
    for i in range(pos.shape[1]):
        d2 = 0.0
        for k in range(pos.shape[0]):
            d = pos[k, i] - ref[k, i]
            d2 += d * d
        if not d2 < limit2:  # NaN too: a blown-up particle forces a rebuild, and the health check names it
            return True
    return False


@njit(cache=True, fastmath=False, parallel=True)
def record_candidates(pos, kind, cell, cell_start, ncx, ncy, radius2, cap, nbr, count):
    """2D: every particle's neighbours j != i closer than sqrt(``radius2``), in the cell walk's order, into
    ``nbr[i, :count[i]]`` (a wall or body particle's fluid neighbours, excluded spray none; at most ``cap``, the
    true count in ``count``); returns the largest count (:func:`fill_rows`). The cells must be at least half the
    radius wide (2 cells each side)."""
    x = pos[0]
    y = pos[1]
    for i in prange(x.shape[0]):
        ki = kind[i]
        m = 0
        if ki < 3:
            xi = x[i]
            yi = y[i]
            cx, cy, cz = cell_coords(cell[i], ncx, ncy)
            for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                j0, j1 = row_span(cell_start, ncx, row, cx)
                for j in range(j0, j1):
                    if ki != 0 and kind[j] != 0:
                        continue
                    dx = xi - x[j]
                    dy = yi - y[j]
                    if dx * dx + dy * dy >= radius2 or j == i:
                        continue
                    if m < cap:
                        nbr[i, m] = j
                    m += 1
        count[i] = m
    return largest(count)


#: the symmetric passes' blocks: 2 bands (cell planes in 3D, cell rows in 2D) by SWEEP_WIDTH cells in x
SWEEP_WIDTH = 4
SWEEP_PHASES = 6  # 2 colours of band pairs x 3 colours of x blocks


@njit(cache=True, inline="always")
def sweep_phase(phase, ncx, n_bands):
    """(blocks in ``phase``, x blocks per band pair in it) of the symmetric passes' sweep: phase = 3 c + k takes
    the band pairs 2 b + c and the x blocks 3 m + k (``n_bands`` cell planes in 3D, cell rows in 2D)."""
    nzb = (n_bands + 1) // 2
    nxb = (ncx + SWEEP_WIDTH - 1) // SWEEP_WIDTH
    bc = phase // 3
    xc = phase % 3
    nz = (nzb - bc + 1) // 2 if nzb > bc else 0
    nx = (nxb - xc + 2) // 3 if nxb > xc else 0
    return nz * nx, nx


@njit(cache=True, inline="always")
def sweep_block(phase, k, nxx, ncx, n_bands):
    """(band0, band1, x0, x1): the bands [band0, band1) and x cells [x0, x1) of block ``k`` of ``phase``."""
    zb = phase // 3 + 2 * (k // nxx)
    xb = phase % 3 + 3 * (k % nxx)
    x0 = xb * SWEEP_WIDTH
    return 2 * zb, min(2 * zb + 2, n_bands), x0, min(x0 + SWEEP_WIDTH, ncx)


@njit(cache=True)
def count_dummies(kind, out):
    """out[k] = how many of the particles 0..k are not fluid (kind != 0): serial, exact."""
    c = 0
    for k in range(kind.shape[0]):
        if kind[k] != 0:
            c += 1
        out[k] = c


@njit(cache=True, inline="always")
def any_dummy(dummies, j0, j1):
    """Whether the sorted particles j0 .. j1 - 1 hold one that is not fluid (``dummies`` of :func:`count_dummies`)."""
    if j1 <= j0:
        return False
    return dummies[j1 - 1] > (dummies[j0 - 1] if j0 > 0 else 0)
