"""Dummy-particle walls and bodies: pressure extrapolated from the fluid (Adami, Hu & Adams 2012).

For a wall or body particle w with fluid neighbours f (Adami et al. 2012, J. Comput. Phys. 231, Eq. 27):

    p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf,    r_wf = r_w - r_f,

where g is the gravity vector (0, -g) and a_w the wall acceleration (zero for the tank, each body particle's
own acceleration for a moving body), so that an accelerating body feels the right pressure. The dummy density
follows from the inverse EOS, rho_w = rho0 (1 + p_w/B)^(1/7). A dummy particle with no fluid neighbour gets
p_w = 0. The tank walls carry kind 1, the body kind 2; their velocities (prescribed) enter the continuity
equation and the artificial viscosity, so the walls are free-slip apart from that viscosity.
"""

from __future__ import annotations

from numba import njit, prange

from ditchsim.sph.eos import density
from ditchsim.sph.kernels import w_const, w_of_q
from ditchsim.sph.neighbours import row_span


@njit(cache=True, fastmath=False, parallel=True, error_model="numpy")
def extrapolate_wall_pressure(x, y, rho, p, kind, pid, cell, cell_start, ncx, ncy, h, kid, rho0, b, g,
                              b0, body_ax, body_ay, p_floor, use_floor):
    """Overwrite ``p`` and ``rho`` of every wall (1) and body (2) particle from its fluid neighbours; a body
    particle's own acceleration is ``body_a*[pid - b0]`` (module :mod:`ditchsim.sph.body`).

    Reads only fluid p and rho, writes only dummy entries, so the loop is race-free and deterministic.
    """
    support2 = 4.0 * h * h
    inv_h = 1.0 / h
    wc = w_const(h, kid)
    for i in prange(x.shape[0]):
        ki = kind[i]
        if ki == 0 or ki >= 3:  # fluid, excluded spray
            continue
        gx = 0.0
        gy = -g
        if ki == 2:
            gx -= body_ax[pid[i] - b0]
            gy -= body_ay[pid[i] - b0]
        xi = x[i]
        yi = y[i]
        sw = 0.0
        spw = 0.0
        srx = 0.0
        sry = 0.0
        c = cell[i]
        cx = c % ncx
        cy = c // ncx
        for row in range(max(cy - 2, 0), min(cy + 3, ncy)):
            j0, j1 = row_span(cell_start, ncx, row, cx)
            for j in range(j0, j1):
                if kind[j] != 0:
                    continue
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 >= support2:
                    continue
                w = w_of_q(r2 ** 0.5 * inv_h, wc, kid)
                sw += w
                spw += p[j] * w
                rw = rho[j] * w
                srx += rw * dx
                sry += rw * dy
        pw = 0.0
        if sw > 0.0:
            pw = (spw + gx * srx + gy * sry) / sw
        if use_floor and pw < p_floor:
            pw = p_floor
        p[i] = pw
        rho[i] = density(pw, rho0, b)
