"""Rates of change of the weakly-compressible SPH equations, one neighbour pass per equation:
continuity with delta-SPH density diffusion, and momentum with pressure, Monaghan artificial viscosity
and gravity, in 2D or 3D (the same code: :func:`rates` compiles it for one dimension).

With r_ij = r_i - r_j, v_ij = v_i - v_j, F_ij = (1/r) dW/dr (so grad_i W_ij = F_ij r_ij), particle mass m:

Continuity (Monaghan 1992) with density diffusion (Molteni & Colagrossi 2009) and the hydrostatic
correction of Fourtakas et al. (2019), linearised (rho^H_j - rho^H_i = rho0 g (y_i - y_j) / c0^2); the
diffusion acts between fluid particles only, as in Fourtakas et al.:

    d rho_i/dt = sum_j m v_ij . r_ij F_ij
                 + delta h c0 sum_j (m/rho_j) 2 (rho_j - rho_i - rho^H_ji) (-F_ij)

Momentum (Monaghan 1992, 2005):

    dv_i/dt = - sum_j m [ (p_i + p_j)/(rho_i rho_j) + Pi_ij ] F_ij r_ij + g,
    Pi_ij = - alpha c0 mu_ij / rho_bar_ij  if v_ij . r_ij < 0 else 0,   mu_ij = h v_ij.r_ij / (r^2 + 0.01 h^2).

(The mean sound speed in Pi is taken as c0: with |rho/rho0 - 1| ~ 1 % the difference is below 4 %.) Between
the water and the wall or body particles Pi takes alpha_wall = alpha x numerics.wall_viscosity (the factor
DualSPHysics calls ViscoBoundFactor): 1 the same alpha, 0 no viscous friction at walls (free slip).
Gravity acts along -y (y up, in 2D and 3D). Fluid particles see every neighbour (fluid, tank, body), with the
dummies' extrapolated p and rho and their prescribed velocity. Body particles (kind 2) evaluate the same
momentum sum over their FLUID neighbours only, without gravity: the pair terms are antisymmetric, so
m sum_body a_b is exactly minus the force the body exerts on the fluid (Newton's third law), i.e. the force of
the water on the body. Tank particles get no rates. In :func:`rates` each particle writes only its own outputs
(gather), so the passes are race-free and deterministic; :func:`symmetric_rates` (below) write to both particles
of a pair, in blocks that never race. ``error_model="numpy"`` drops Python's zero-division checks from the
hot loops (no division there can be by zero: r = 0 only for i = j, which is skipped); results are otherwise
identical.

Positions, velocities and accelerations are structure-of-arrays rows ``pos[k]`` (k = x, y[, z]). The
dimension is a compile-time constant of each compiled pass (a closure variable, so the 3D terms do not exist
in the 2D code): the 2D passes do exactly the arithmetic they did before 3D existed.

Each pair's terms are written once (:func:`continuity_pair`, :func:`momentum_pair`) and inlined into the
drivers: the cell walk of :func:`rates` (2D and 3D), and in 2D :func:`listed_rates`, whose continuity pass
records the neighbours it walks (:class:`ditchsim.sph.neighbours.PairList`) for the momentum pass to read.

Symmetric passes (:func:`symmetric_rates`, the 3D solver's). Both sums are pair sums whose terms i and j share:
v_ij . r_ij F_ij is the same for both, the momentum terms are equal and opposite, |mu_ij| is the same, and the
diffusion term differs only by 1/rho_j against 1/rho_i. So each fluid pair is evaluated once, by the particle
behind (the lower cell row, or the lower index in one row), which adds its share to both: half the distance
tests and half the kernel evaluations of the gather. Walls and bodies own no pair: a fluid particle takes its
wall and body neighbours, before and behind it, into its own sum (rows behind it that hold no wall or body
particle are skipped in O(1), :func:`ditchsim.sph.neighbours.any_dummy`), a body particle gathers over its fluid
neighbours as in :func:`rates`, and the mirror images in 3D symmetry planes are gathered too. A particle that
writes to its neighbours races with the particles that write to them at the same time: the passes sweep blocks
of 2 cell bands (planes in 3D, rows in 2D) by 4 cells in x in 6 phases, 2 colours of bands by 3 of x blocks,
and no two blocks of one phase write to the same particle (writes reach 2 cells ahead, and across x 2 cells
each side); the blocks go to the threads one at a time (:class:`ditchsim.sph.simulation.Simulation` runs the
passes under a parallel chunk size of 1), since they hold unequal shares of the water. Each particle's terms
then arrive in an order fixed by the sorted state alone: the result is
deterministic and the same for any number of threads, and equal to the gather's up to the order of the terms of
each sum (a test compares the two within 1e-12, relative).
"""

from __future__ import annotations

from functools import cache

from numba import njit, prange

from ditchsim.sph.kernels import f_of_q, w_const_dim
from ditchsim.sph.neighbours import (
    SWEEP_PHASES,
    any_dummy,
    cell_coords,
    image_planes,
    largest,
    pair_offset,
    record_pair,
    row_span,
    sweep_block,
    sweep_phase,
)


@njit(cache=True, inline="always")
def continuity_pair(sd, sdiff, j, f, dx, dy, dz, zs, vxi, vyi, vzi, rhoi, yi, vx, vy, vz, rho, y, kind, hyd, three):
    """The pair (i, j)'s terms of the continuity sum (module docstring), added to (sd, sdiff): the divergence
    sum_j v_ij . r_ij F_ij and, between fluid particles, the density diffusion's sum. ``zs`` is the sign of
    vz of j's mirror image (:func:`ditchsim.sph.neighbours.image_planes`); ``three`` a compile-time constant.
    The one statement of these terms, inlined into the cell walk (2D, 3D) and the pair list's loop (2D)."""
    vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy
    if three:
        vr += (vzi - zs * vz[j]) * dz
    sd += vr * f
    if kind[j] == 0:
        rhoj = rho[j]
        sdiff -= (rhoj - rhoi - hyd * (yi - y[j])) * f / rhoj
    return sd, sdiff


@njit(cache=True, inline="always")
def momentum_pair(sx, sy, sz, mumax, j, f, dx, dy, dz, r2, zs, ki, vxi, vyi, vzi, rhoi, pri, vx, vy, vz, rho, p,
                  kind, h, eta2, c0, alpha, alpha_wall, three):
    """The pair (i, j)'s pressure and artificial-viscosity terms of the momentum sum (module docstring), added to
    (sx, sy, sz) without the factor m, and max |mu_ij| so far; arguments as :func:`continuity_pair`."""
    rhoj = rho[j]
    vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy
    if three:
        vr += (vzi - zs * vz[j]) * dz
    mu = h * vr / (r2 + eta2)
    pij = (pri + p[j]) / (rhoi * rhoj)
    if vr < 0.0:
        kj = kind[j]
        a = alpha_wall if (ki == 2 or kj == 1 or kj == 2) else alpha
        pij -= a * c0 * mu / (0.5 * (rhoi + rhoj))
        mu = -mu
    if mu > mumax:
        mumax = mu
    fac = pij * f
    sx -= fac * dx
    sy -= fac * dy
    if three:
        sz -= fac * dz
    return sx, sy, sz, mumax


@cache
def rates(dim: int):
    """(continuity_rate, momentum_rate) compiled for ``dim`` = 2 or 3."""
    three = dim == 3
    n_images = 3 if three else 1  # the neighbours, and in 3D their images in the symmetry planes

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def continuity_rate(pos, vel, rho, kind, cell, cell_start, ncx, ncy, ncz, h, kid, mass, c0, delta, rho0, g,
                        drho, sym, lz, lo_cells, hi_cell0):
        """Fill drho [kg/m^3/s] of the fluid particles (0 elsewhere)."""
        support2 = 4.0 * h * h
        reach = 2.0 * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, dim)
        diff = 2.0 * delta * h * c0
        hyd = rho0 * g / (c0 * c0)
        x = pos[0]
        y = pos[1]
        z = pos[dim - 1]
        vx = vel[0]
        vy = vel[1]
        vz = vel[dim - 1]
        for i in prange(x.shape[0]):
            if kind[i] != 0:
                drho[i] = 0.0
                continue
            xi = x[i]
            yi = y[i]
            zi = z[i]
            vxi = vx[i]
            vyi = vy[i]
            vzi = vz[i]
            rhoi = rho[i]
            sd = 0.0
            sdiff = 0.0
            cx, cy, cz = cell_coords(cell[i], ncx, ncy)
            for kimg in range(n_images):
                p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, reach, sym, lz, lo_cells, hi_cell0)
                for pz in range(p0, p1):
                    for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                        j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                        for j in range(j0, j1):
                            dx, dy, dz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2 or (j == i and kimg == 0):
                                continue
                            f = f_of_q(r2 ** 0.5 * inv_h, wc, inv_h2, kid)
                            sd, sdiff = continuity_pair(sd, sdiff, j, f, dx, dy, dz, zs, vxi, vyi, vzi, rhoi, yi,
                                                        vx, vy, vz, rho, y, kind, hyd, three)
            drho[i] = mass * (sd + diff * sdiff)

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def momentum_rate(pos, vel, rho, p, kind, cell, cell_start, ncx, ncy, ncz, h, kid, mass, c0, alpha,
                      alpha_wall, g, acc, mu_max, sym, lz, lo_cells, hi_cell0):
        """Fill acc [m/s^2] of fluid and body particles and mu_max = max_j |mu_ij| [m/s] (time step)."""
        support2 = 4.0 * h * h
        reach = 2.0 * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, dim)
        eta2 = 0.01 * h * h
        x = pos[0]
        y = pos[1]
        z = pos[dim - 1]
        vx = vel[0]
        vy = vel[1]
        vz = vel[dim - 1]
        for i in prange(x.shape[0]):
            ki = kind[i]
            if ki == 1 or ki >= 3:  # tank wall, excluded spray
                for k in range(dim):
                    acc[k, i] = 0.0
                mu_max[i] = 0.0
                continue
            xi = x[i]
            yi = y[i]
            zi = z[i]
            vxi = vx[i]
            vyi = vy[i]
            vzi = vz[i]
            rhoi = rho[i]
            pri = p[i]
            sx = 0.0
            sy = 0.0
            sz = 0.0
            mumax = 0.0
            cx, cy, cz = cell_coords(cell[i], ncx, ncy)
            for kimg in range(n_images):
                p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, reach, sym, lz, lo_cells, hi_cell0)
                for pz in range(p0, p1):
                    for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                        j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                        for j in range(j0, j1):
                            if ki == 2 and kind[j] != 0:
                                continue
                            dx, dy, dz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2 or (j == i and kimg == 0):
                                continue
                            f = f_of_q(r2 ** 0.5 * inv_h, wc, inv_h2, kid)
                            sx, sy, sz, mumax = momentum_pair(sx, sy, sz, mumax, j, f, dx, dy, dz, r2, zs, ki, vxi,
                                                              vyi, vzi, rhoi, pri, vx, vy, vz, rho, p, kind, h,
                                                              eta2, c0, alpha, alpha_wall, three)
            acc[0, i] = mass * sx
            acc[1, i] = mass * sy - (g if ki == 0 else 0.0)
            if three:
                acc[dim - 1, i] = mass * sz
            mu_max[i] = mumax

    return continuity_rate, momentum_rate


@njit(cache=True, inline="always")
def listed_pair(i, ki, j, m, sd, sdiff, xi, yi, vxi, vyi, rhoi, x, y, vx, vy, rho, kind, support2, inv_h, wc, inv_h2,
                kid, hyd, cap, nbr, nbf):
    """Candidate j of particle i in :func:`listed_rates`' continuity pass: when it is a neighbour (within 2h, not i;
    a dummy's fluid ones only), record it in slot m of i's row with its F and, for a fluid i, add its continuity
    terms; returns (m, sd, sdiff) after it."""
    if ki != 0 and kind[j] != 0:  # a dummy records its fluid neighbours only
        return m, sd, sdiff
    dx = xi - x[j]
    dy = yi - y[j]
    r2 = dx * dx + dy * dy
    if r2 >= support2 or j == i:
        return m, sd, sdiff
    f = record_pair(nbr, nbf, i, m, cap, j, r2, inv_h, wc, inv_h2, kid)
    if ki == 0:
        sd, sdiff = continuity_pair(sd, sdiff, j, f, dx, dy, 0.0, 1.0, vxi, vyi, 0.0, rhoi, yi, vx, vy, vy, rho, y,
                                    kind, hyd, False)
    return m + 1, sd, sdiff


@cache
def listed_rates(skin: bool = False):
    """2D (continuity_rate, momentum_rate) with the neighbour list (:class:`ditchsim.sph.neighbours.PairList`).
    The continuity pass finds every particle's neighbours and records them on the way (with their F, which it
    computes anyway; a dummy's fluid neighbours); the momentum pass then reads them. Without ``skin`` it finds
    them by walking the cells as :func:`rates` does: the same sums as :func:`rates` (2), term by term in the same
    order, the same numbers bit for bit. With it, among the candidates kept across steps
    (:class:`ditchsim.sph.neighbours.SkinList`: the same neighbours, in the order of the last rebuild's walk).
    Both take the cells and the candidates (``snbr``, ``scount``: empty rows without the skin)."""

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def continuity_rate(pos, vel, rho, kind, cell, cell_start, ncx, ncy, snbr, scount, h, kid, mass, c0, delta,
                        rho0, g, drho, cap, nbr, nbf, count):
        """Fill drho [kg/m^3/s] of the fluid particles (0 elsewhere) and the neighbour list: every particle's
        neighbours j != i within 2h, in the walk's (or the candidates') order, with their F_ij, into
        ``nbr[i, :count[i]]`` and ``nbf`` (a wall or body particle's fluid neighbours only, excluded spray none).
        ``count[i]`` is the true number even above the rows' ``cap`` (the row then holds the first ``cap``);
        returns the largest count (above ``cap`` the list is incomplete:
        :meth:`ditchsim.sph.neighbours.PairList.fill` walks again with longer rows; drho is right either way)."""
        support2 = 4.0 * h * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, 2)
        diff = 2.0 * delta * h * c0
        hyd = rho0 * g / (c0 * c0)
        x = pos[0]
        y = pos[1]
        vx = vel[0]
        vy = vel[1]
        for i in prange(x.shape[0]):
            ki = kind[i]
            m = 0
            if ki >= 3:  # excluded spray
                drho[i] = 0.0
                count[i] = 0
                continue
            xi = x[i]
            yi = y[i]
            vxi = vx[i]
            vyi = vy[i]
            rhoi = rho[i]
            sd = 0.0
            sdiff = 0.0
            if skin:
                for k in range(scount[i]):
                    m, sd, sdiff = listed_pair(i, ki, snbr[i, k], m, sd, sdiff, xi, yi, vxi, vyi, rhoi, x, y, vx, vy,
                                               rho, kind, support2, inv_h, wc, inv_h2, kid, hyd, cap, nbr, nbf)
            else:
                cx, cy, cz = cell_coords(cell[i], ncx, ncy)
                for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                    j0, j1 = row_span(cell_start, ncx, row, cx)
                    for j in range(j0, j1):
                        m, sd, sdiff = listed_pair(i, ki, j, m, sd, sdiff, xi, yi, vxi, vyi, rhoi, x, y, vx, vy,
                                                   rho, kind, support2, inv_h, wc, inv_h2, kid, hyd, cap, nbr, nbf)
            count[i] = m
            drho[i] = mass * (sd + diff * sdiff) if ki == 0 else 0.0
        return largest(count)

    return continuity_rate, listed_momentum_rate


@njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
def listed_momentum_rate(pos, vel, rho, p, kind, nbr, nbf, count, h, mass, c0, alpha, alpha_wall, g, acc, mu_max):
    """2D momentum pass over the neighbour list (:func:`listed_rates`): fill acc [m/s^2] of fluid and body
    particles and mu_max = max_j |mu_ij| [m/s] (time step)."""
    three = False
    eta2 = 0.01 * h * h
    x = pos[0]
    y = pos[1]
    vx = vel[0]
    vy = vel[1]
    for i in prange(x.shape[0]):
        ki = kind[i]
        if ki == 1 or ki >= 3:  # tank wall, excluded spray
            acc[0, i] = 0.0
            acc[1, i] = 0.0
            mu_max[i] = 0.0
            continue
        xi = x[i]
        yi = y[i]
        vxi = vx[i]
        vyi = vy[i]
        rhoi = rho[i]
        pri = p[i]
        sx = 0.0
        sy = 0.0
        sz = 0.0
        mumax = 0.0
        for k in range(count[i]):  # a body particle's list holds its fluid neighbours only
            j = nbr[i, k]
            if kind[j] >= 3:  # excluded since the list was recorded (exclude_spray, this step): parked far away
                continue
            dx = xi - x[j]
            dy = yi - y[j]
            sx, sy, sz, mumax = momentum_pair(sx, sy, sz, mumax, j, nbf[i, k], dx, dy, 0.0, dx * dx + dy * dy,
                                              1.0, ki, vxi, vyi, 0.0, rhoi, pri, vx, vy, vy, rho, p, kind, h,
                                              eta2, c0, alpha, alpha_wall, three)
        acc[0, i] = mass * sx
        acc[1, i] = mass * sy - (g if ki == 0 else 0.0)
        mu_max[i] = mumax


@njit(cache=True, inline="always")
def segment(kimg, pz, row, cz, cy, seg, j0, j1, i, owner, dummies):
    """The part ``seg`` of the row range [j0, j1) that particle i walks in a symmetric pass: (start, end, ahead,
    walls_only). Ahead of an ``owner`` (a fluid particle: its own cell row from i + 1, the rows above it in its
    plane, the planes above) lie the pairs it owns; behind it (the rest of the 5 x 5 (x 5) window) it looks only
    for walls and bodies, and a range behind it that holds none (:func:`ditchsim.sph.neighbours.any_dummy`) is
    empty. Mirror images, and every neighbour of a particle that owns no pair (a body's), are its own sum only.
    The own row has two parts (seg 0 behind, 1 ahead), every other row one (seg 1 is empty)."""
    if kimg == 0 and pz == cz and row == cy:
        a, e, ahead = (j0, i, False) if seg == 0 else (i + 1, j1, True)
    elif seg == 1:
        return j0, j0, False, False
    else:
        a, e, ahead = j0, j1, kimg == 0 and (pz > cz or (pz == cz and row > cy))
    if not owner:
        return a, e, False, False
    walls_only = kimg == 0 and not ahead
    if walls_only and not any_dummy(dummies, a, e):
        return a, a, False, True
    return a, e, ahead, walls_only


@cache
def symmetric_rates(dim: int):
    """(continuity_rate, momentum_rate) for ``dim`` = 2 or 3 that evaluate every fluid pair once (module
    docstring, "Symmetric passes"): the same sums as :func:`rates` up to the order of their terms."""
    three = dim == 3
    n_images = 3 if three else 1

    @njit(cache=True, inline="always")
    def continuity_owner(i, x, y, z, vx, vy, vz, rho, kind, cell, cell_start, dummies, ncx, ncy, ncz, h, kid,
                         mass, c0, delta, rho0, g, drho, sym, lz, lo_cells, hi_cell0):
        """Fluid particle i's pairs: its own sum, and its share of the fluid neighbours' ahead of it."""
        support2 = 4.0 * h * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, dim)
        diff = 2.0 * delta * h * c0
        hyd = rho0 * g / (c0 * c0)
        xi, yi, zi = x[i], y[i], z[i]
        vxi, vyi, vzi = vx[i], vy[i], vz[i]
        rhoi = rho[i]
        sd = 0.0
        sdiff = 0.0
        cx, cy, cz = cell_coords(cell[i], ncx, ncy)
        for kimg in range(n_images):
            p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, 2.0 * h, sym, lz, lo_cells, hi_cell0)
            for pz in range(p0, p1):
                for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                    j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                    for seg in range(2):
                        a, e, ahead, walls_only = segment(kimg, pz, row, cz, cy, seg, j0, j1, i, True, dummies)
                        for j in range(a, e):
                            fj = kind[j] == 0
                            if fj and walls_only:
                                continue  # a fluid pair behind i: the other particle's
                            dx, dy, dz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2:
                                continue
                            f = f_of_q(r2 ** 0.5 * inv_h, wc, inv_h2, kid)
                            if not (ahead and fj):  # a wall, a body or an image: i's sum only
                                sd, sdiff = continuity_pair(sd, sdiff, j, f, dx, dy, dz, zs, vxi, vyi, vzi, rhoi,
                                                            yi, vx, vy, vz, rho, y, kind, hyd, three)
                                continue
                            vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy
                            if three:
                                vr += (vzi - vz[j]) * dz
                            vr *= f
                            rhoj = rho[j]
                            tt = (rhoj - rhoi - hyd * (yi - y[j])) * f
                            sd += vr
                            sdiff -= tt / rhoj
                            drho[j] += mass * (vr + diff * (tt / rhoi))
        drho[i] += mass * (sd + diff * sdiff)

    @njit(cache=True, inline="always")
    def momentum_owner(i, ki, x, y, z, vx, vy, vz, rho, p, kind, cell, cell_start, dummies, ncx, ncy, ncz, h, kid,
                       c0, alpha, alpha_wall, ax, ay, az, mu_max, sym, lz, lo_cells, hi_cell0):
        """Particle i's pairs (fluid: its own sum and its share of the fluid neighbours' ahead of it; a body
        particle: its sum over all its fluid neighbours), without the factor m."""
        support2 = 4.0 * h * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, dim)
        eta2 = 0.01 * h * h
        fi = ki == 0
        xi, yi, zi = x[i], y[i], z[i]
        vxi, vyi, vzi = vx[i], vy[i], vz[i]
        rhoi = rho[i]
        pri = p[i]
        sx = 0.0
        sy = 0.0
        sz = 0.0
        mumax = 0.0
        cx, cy, cz = cell_coords(cell[i], ncx, ncy)
        for kimg in range(n_images):
            p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, 2.0 * h, sym, lz, lo_cells, hi_cell0)
            for pz in range(p0, p1):
                for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                    j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                    for seg in range(2):
                        a, e, ahead, walls_only = segment(kimg, pz, row, cz, cy, seg, j0, j1, i, fi, dummies)
                        for j in range(a, e):
                            kj = kind[j]
                            if kj == 0 and walls_only:
                                continue  # a fluid pair behind i: the other particle's
                            if not fi and kj != 0:
                                continue  # a body particle's fluid neighbours only
                            dx, dy, dz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2 or (j == i and kimg == 0):
                                continue
                            f = f_of_q(r2 ** 0.5 * inv_h, wc, inv_h2, kid)
                            if not (ahead and kj == 0):  # a wall, a body or an image; a body's sum: i's only
                                sx, sy, sz, mumax = momentum_pair(sx, sy, sz, mumax, j, f, dx, dy, dz, r2, zs, ki,
                                                                  vxi, vyi, vzi, rhoi, pri, vx, vy, vz, rho, p,
                                                                  kind, h, eta2, c0, alpha, alpha_wall, three)
                                continue
                            rhoj = rho[j]
                            vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy
                            if three:
                                vr += (vzi - vz[j]) * dz
                            mu = h * vr / (r2 + eta2)
                            pij = (pri + p[j]) / (rhoi * rhoj)
                            if vr < 0.0:
                                pij -= alpha * c0 * mu / (0.5 * (rhoi + rhoj))
                                mu = -mu
                            if mu > mumax:
                                mumax = mu
                            if mu > mu_max[j]:
                                mu_max[j] = mu
                            fac = pij * f
                            fx = fac * dx
                            fy = fac * dy
                            sx -= fx
                            sy -= fy
                            ax[j] += fx
                            ay[j] += fy
                            if three:
                                fz = fac * dz
                                sz -= fz
                                az[j] += fz
        ax[i] += sx
        ay[i] += sy
        if three:
            az[i] += sz
        if mumax > mu_max[i]:
            mu_max[i] = mumax

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def continuity_rate(pos, vel, rho, kind, cell, cell_start, dummies, ncx, ncy, ncz, h, kid, mass, c0, delta,
                        rho0, g, drho, sym, lz, lo_cells, hi_cell0):
        """Fill drho [kg/m^3/s] of the fluid particles (0 elsewhere); ``dummies`` from
        :func:`ditchsim.sph.neighbours.count_dummies` of the sorted kinds."""
        x, y, z = pos[0], pos[1], pos[dim - 1]
        vx, vy, vz = vel[0], vel[1], vel[dim - 1]
        for i in range(x.shape[0]):  # serial: run under a chunk size of 1 (Simulation), for the blocks' prange
            drho[i] = 0.0
        lines = ncy if three else 1  # cell rows per band
        n_bands = ncz if three else ncy
        for phase in range(SWEEP_PHASES):
            n_blocks, nxx = sweep_phase(phase, ncx, n_bands)
            for blk in prange(n_blocks):  # dynamic: blocks hold unequal shares of the water
                b0, b1, x0, x1 = sweep_block(phase, blk, nxx, ncx, n_bands)
                for line in range(b0 * lines, b1 * lines):
                    for i in range(cell_start[line * ncx + x0], cell_start[line * ncx + x1]):
                        if kind[i] == 0:
                            continuity_owner(i, x, y, z, vx, vy, vz, rho, kind, cell, cell_start, dummies, ncx,
                                             ncy, ncz, h, kid, mass, c0, delta, rho0, g, drho, sym, lz,
                                             lo_cells, hi_cell0)

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def momentum_rate(pos, vel, rho, p, kind, cell, cell_start, dummies, ncx, ncy, ncz, h, kid, mass, c0, alpha,
                      alpha_wall, g, acc, mu_max, sym, lz, lo_cells, hi_cell0):
        """Fill acc [m/s^2] of fluid and body particles and mu_max = max_j |mu_ij| [m/s] (time step)."""
        x, y, z = pos[0], pos[1], pos[dim - 1]
        vx, vy, vz = vel[0], vel[1], vel[dim - 1]
        ax, ay, az = acc[0], acc[1], acc[dim - 1]
        n = x.shape[0]
        for i in range(n):  # serial, as in continuity_rate
            for k in range(dim):
                acc[k, i] = 0.0
            mu_max[i] = 0.0
        lines = ncy if three else 1
        n_bands = ncz if three else ncy
        for phase in range(SWEEP_PHASES):
            n_blocks, nxx = sweep_phase(phase, ncx, n_bands)
            for blk in prange(n_blocks):  # dynamic: blocks hold unequal shares of the water
                b0, b1, x0, x1 = sweep_block(phase, blk, nxx, ncx, n_bands)
                for line in range(b0 * lines, b1 * lines):
                    for i in range(cell_start[line * ncx + x0], cell_start[line * ncx + x1]):
                        ki = kind[i]
                        if ki == 0 or ki == 2:  # not the tank walls, nor excluded spray
                            momentum_owner(i, ki, x, y, z, vx, vy, vz, rho, p, kind, cell, cell_start, dummies,
                                           ncx, ncy, ncz, h, kid, c0, alpha, alpha_wall, ax, ay, az, mu_max, sym,
                                           lz, lo_cells, hi_cell0)
        for i in range(n):
            for k in range(dim):
                acc[k, i] *= mass
            if kind[i] == 0:
                acc[1, i] -= g

    return continuity_rate, momentum_rate

