"""Particle shifting: small position corrections that keep the particle distribution regular.

Fickian shifting (Lind et al. 2012, J. Comput. Phys. 231; velocity-scaled diffusion coefficient of Skillen
et al. 2013, Comput. Methods Appl. Mech. Eng. 265), with the anti-clumping term of Monaghan (2000):

    delta r_i = - D_i sum_j V_j [1 + R (W_ij / W(dx))^4] grad_i W_ij,    D_i = A h |v_i| dt,

A = 2, R = 0.2, V_j = m / rho_j, over all neighbours (fluid and dummies, so walls count as full support).
Free-surface particles (kernel sum sum_j V_j W_ij < 0.85, including the particle itself) are not shifted:
their concentration gradient points into the fluid and shifting would spread the surface. The shift is
capped at 0.1 dx per step. Other fields are not corrected (first-order terms in a displacement << dx).
One implementation for 2D and 3D (:func:`shifter` compiles it for one dimension).
"""

from __future__ import annotations

import math
from functools import cache

from numba import njit, prange

from ditchsim.sph.kernels import f_of_q, w_const_dim, w_of_q
from ditchsim.sph.neighbours import cell_coords, image_planes, pair_offset, row_span

SHIFT_A = 2.0
SHIFT_R = 0.2
SURFACE_KERNEL_SUM = 0.85
MAX_SHIFT_OVER_DX = 0.1


@cache
def shifter(dim: int):
    """``shift_positions`` compiled for ``dim`` = 2 or 3."""
    three = dim == 3
    n_images = 3 if three else 1  # the neighbours, and in 3D their images in the symmetry planes

    @njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
    def shift_positions(pos, vel, rho, kind, cell, cell_start, ncx, ncy, ncz, h, kid, mass, dx0, dt, shift, sym, lz,
                        lo_cells, hi_cell0):
        """Compute the shift of every fluid particle into ``shift`` (rows x, y[, z]) [m] (zero for others)."""
        support2 = 4.0 * h * h
        reach = 2.0 * h
        inv_h = 1.0 / h
        inv_h2 = inv_h * inv_h
        wc = w_const_dim(h, kid, dim)
        w_dx = w_of_q(dx0 * inv_h, wc, kid)
        cap = MAX_SHIFT_OVER_DX * dx0
        x = pos[0]
        y = pos[1]
        z = pos[dim - 1]
        for i in prange(x.shape[0]):
            for k in range(dim):
                shift[k, i] = 0.0
            if kind[i] != 0:
                continue
            xi = x[i]
            yi = y[i]
            zi = z[i]
            gx = 0.0
            gy = 0.0
            gz = 0.0
            ksum = mass / rho[i] * wc  # self contribution W(0) = wc
            cx, cy, cz = cell_coords(cell[i], ncx, ncy)
            for kimg in range(n_images):
                p0, p1, zs, zsh = image_planes(kimg, cz, ncz, zi, reach, sym, lz, lo_cells, hi_cell0)
                for pz in range(p0, p1):
                    for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
                        j0, j1 = row_span(cell_start, ncx, pz * ncy + row, cx)
                        for j in range(j0, j1):
                            ddx, ddy, ddz, r2 = pair_offset(xi, yi, zi, x, y, z, j, zs, zsh, three)
                            if r2 >= support2 or (j == i and kimg == 0):
                                continue
                            q = r2 ** 0.5 * inv_h
                            w = w_of_q(q, wc, kid)
                            vol = mass / rho[j]
                            ksum += vol * w
                            ratio = w / w_dx
                            ratio2 = ratio * ratio
                            fac = vol * (1.0 + SHIFT_R * ratio2 * ratio2) * f_of_q(q, wc, inv_h2, kid)
                            gx += fac * ddx
                            gy += fac * ddy
                            if three:
                                gz += fac * ddz
            if ksum < SURFACE_KERNEL_SUM:
                continue
            v2 = vel[0, i] * vel[0, i] + vel[1, i] * vel[1, i]
            if three:
                v2 += vel[dim - 1, i] * vel[dim - 1, i]
            d = SHIFT_A * h * math.sqrt(v2) * dt
            dxs = -d * gx
            dys = -d * gy
            dzs = -d * gz
            m2 = dxs * dxs + dys * dys
            if three:
                m2 += dzs * dzs
            mag = math.sqrt(m2)
            if mag > cap:
                dxs *= cap / mag
                dys *= cap / mag
                dzs *= cap / mag
            shift[0, i] = dxs
            shift[1, i] = dys
            if three:
                shift[dim - 1, i] = dzs

    return shift_positions


@njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
def apply_shift(pos, shift):
    """r += delta r (every row)."""
    for i in prange(pos.shape[1]):
        for k in range(pos.shape[0]):
            pos[k, i] += shift[k, i]
