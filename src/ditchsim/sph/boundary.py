"""Dummy-particle walls and bodies: pressure extrapolated from the fluid (Adami, Hu & Adams 2012).

For a wall or body particle w with fluid neighbours f (Adami et al. 2012, J. Comput. Phys. 231, Eq. 27):

    p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf,    r_wf = r_w - r_f,

where g is the gravity vector (0, -g) in 2D, (0, -g, 0) in 3D (y up), and a_w the wall acceleration (zero for
the tank, each body particle's own acceleration for a moving body), so that an accelerating body feels the
right pressure. The dummy density follows from the inverse EOS, rho_w = rho0 (1 + p_w/B)^(1/7). A dummy
particle with no fluid neighbour gets p_w = 0. The tank walls carry kind 1, the body kind 2; their velocities
(prescribed) enter the continuity equation and the artificial viscosity, so the walls are free-slip apart from
that viscosity. One implementation for 2D and 3D (:func:`wall_pressure`, compiled per dimension).
"""

from __future__ import annotations

from functools import cache

from numba import njit, prange

from ditchsim.sph.eos import density
from ditchsim.sph.kernels import w_const_dim, w_of_q
from ditchsim.sph.neighbours import cell_coords, image_planes, pair_offset, row_span


@cache
def wall_pressure(dim: int):
    """``extrapolate_wall_pressure`` compiled for ``dim`` = 2 or 3."""
    three = dim == 3
    n_images = 3 if three else 1  # the neighbours, and in 3D their images in the symmetry planes

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def extrapolate_wall_pressure(pos, rho, p, kind, pid, cell, cell_start, ncx, ncy, ncz, h, kid, rho0, b, g,
                                  b0, body_acc, p_floor, use_floor, sym, lz, lo_cells, hi_cell0):
        """Overwrite ``p`` and ``rho`` of every wall (1) and body (2) particle from its fluid neighbours; a
        body particle's own acceleration is ``body_acc[:, pid - b0]`` (module :mod:`ditchsim.sph.body`).

        Reads only fluid p and rho, writes only dummy entries, so the loop is race-free and deterministic.
        """
        support2 = 4.0 * h * h
        reach = 2.0 * h
        inv_h = 1.0 / h
        wc = w_const_dim(h, kid, dim)
        x = pos[0]
        y = pos[1]
        z = pos[dim - 1]
        for i in prange(x.shape[0]):
            ki = kind[i]
            if ki == 0 or ki >= 3:  # fluid, excluded spray
                continue
            gx, gy, gz = wall_gravity(ki, pid[i] - b0, body_acc, g, three)
            xi = x[i]
            yi = y[i]
            zi = z[i]
            sw = 0.0
            spw = 0.0
            srx = 0.0
            sry = 0.0
            srz = 0.0
            cx, cy, cz = cell_coords(cell[i], ncx, ncy)
            for kimg in range(n_images):
                p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, reach, sym, lz, lo_cells, hi_cell0)
                for pz in range(p0, p1):
                    for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                        j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                        for j in range(j0, j1):
                            if kind[j] != 0:
                                continue
                            dx, dy, dz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2:
                                continue
                            sw, spw, srx, sry, srz = wall_pair(sw, spw, srx, sry, srz, j, dx, dy, dz, r2, p, rho,
                                                               inv_h, wc, kid, three)
            wall_state(i, sw, spw, srx, sry, srz, gx, gy, gz, p, rho, rho0, b, p_floor, use_floor, three)

    return extrapolate_wall_pressure


@njit(cache=True, inline="always")
def wall_gravity(ki, jb, body_acc, g, three):
    """g - a_w of Eq. 27 for a wall (kind 1: (0, -g, 0)) or body particle (kind 2, its own acceleration
    ``body_acc[:, jb]``, rows x, y[, z])."""
    gx = 0.0
    gy = -g
    gz = 0.0
    if ki == 2:
        gx -= body_acc[0, jb]
        gy -= body_acc[1, jb]
        if three:
            gz -= body_acc[body_acc.shape[0] - 1, jb]
    return gx, gy, gz


@njit(cache=True, inline="always")
def wall_pair(sw, spw, srx, sry, srz, j, dx, dy, dz, r2, p, rho, inv_h, wc, kid, three):
    """A fluid neighbour j's share of the sums of Adami et al.'s Eq. 27 (module docstring): sum W, sum p W and
    sum rho r W. The one statement of these terms, inlined into the cell walk and the pair list's loop."""
    w = w_of_q(r2 ** 0.5 * inv_h, wc, kid)
    sw += w
    spw += p[j] * w
    rw = rho[j] * w
    srx += rw * dx
    sry += rw * dy
    if three:
        srz += rw * dz
    return sw, spw, srx, sry, srz


@njit(cache=True, inline="always")
def wall_state(i, sw, spw, srx, sry, srz, gx, gy, gz, p, rho, rho0, b, p_floor, use_floor, three):
    """p and rho of the dummy particle i from its sums (Eq. 27, then the inverse EOS)."""
    pw = 0.0
    if sw > 0.0:
        num = spw + gx * srx + gy * sry
        if three:
            num += gz * srz
        pw = num / sw
    if use_floor and pw < p_floor:
        pw = p_floor
    p[i] = pw
    rho[i] = density(pw, rho0, b)


@njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
def extrapolate_wall_pressure_listed(pos, rho, p, kind, pid, nbr, count, h, kid, rho0, b, g, b0, body_acc, p_floor,
                                     use_floor):
    """2D :func:`wall_pressure` over the neighbour list (:class:`ditchsim.sph.neighbours.PairList`: a dummy's
    list holds its fluid neighbours, in the cell walk's order), bit for bit the same numbers."""
    inv_h = 1.0 / h
    wc = w_const_dim(h, kid, 2)
    x = pos[0]
    y = pos[1]
    for i in prange(x.shape[0]):
        ki = kind[i]
        if ki == 0 or ki >= 3:  # fluid, excluded spray
            continue
        gx, gy, _ = wall_gravity(ki, pid[i] - b0, body_acc, g, False)
        xi = x[i]
        yi = y[i]
        sw = 0.0
        spw = 0.0
        srx = 0.0
        sry = 0.0
        srz = 0.0
        for k in range(count[i]):
            j = nbr[i, k]
            if kind[j] >= 3:  # excluded since the list was recorded (exclude_spray, this step): parked far away
                continue
            dx = xi - x[j]
            dy = yi - y[j]
            sw, spw, srx, sry, srz = wall_pair(sw, spw, srx, sry, srz, j, dx, dy, 0.0, dx * dx + dy * dy, p, rho,
                                               inv_h, wc, kid, False)
        wall_state(i, sw, spw, srx, sry, srz, gx, gy, 0.0, p, rho, rho0, b, p_floor, use_floor, False)
