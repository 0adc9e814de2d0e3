"""Symplectic kick-drift-kick (leapfrog) time integration and the adaptive time step.

Positions AND densities are the "coordinates", velocities the "momenta" (the acoustic system
d rho/dt = -rho div v, dv/dt = -grad p / rho is then integrated by a symplectic leapfrog, stable for
c0 dt / h below ~1; evaluating the continuity rate with the half-step velocity is what makes it so: a
single rate evaluation at the half-kicked state would be forward Euler for the sound waves and blow up).
One step of size dt (velocity Verlet in kick-drift-kick form, e.g. Monaghan 2005, section 9):

1. kick        v^{n+1/2} = v^n + dt/2 a^n                        (fluid)
2. drift       r^{n+1} = r^n + dt v^{n+1/2}                       (fluid; bodies follow their motion law)
3. continuity  rho^{n+1} = rho^n + dt (d rho/dt)(r^{n+1}, v^{n+1/2}, rho^n)
4. momentum    a^{n+1} = a(r^{n+1}, rho^{n+1}, v^{n+1/2})
5. kick        v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}

Time step (Monaghan & Kos 1999, as in DualSPHysics), with CFL number C:
dt = C min( min_i sqrt(h/|a_i|),  h / (c0 + max_ij |mu_ij|),  h / (alpha c0) )
(force, acoustic and viscous limits; the viscous one is the artificial viscosity nu = alpha h c0 / 8
in 2D with dt <= 0.125 h^2/nu; the 3D nu = alpha h c0 / 10 is smaller, so the same limit holds).
Every kernel here loops over the rows of the structure-of-arrays state (x, y[, z]), in 2D and 3D alike.
"""

from __future__ import annotations

import math

from numba import njit, prange


@njit(cache=True, fastmath=False, parallel=True)
def kick(vel, acc, kind, half_dt):
    """Fluid particles: v += half_dt a (every row of the structure-of-arrays ``vel``, ``acc``)."""
    for i in prange(vel.shape[1]):
        if kind[i] == 0:
            for k in range(vel.shape[0]):
                vel[k, i] += half_dt * acc[k, i]


@njit(cache=True, fastmath=False, parallel=True)
def drift_density(rho, drho, kind, dt, rho_min):
    """Fluid particles: rho += dt drho/dt, not below ``rho_min`` (the density of the pressure floor, 0 when
    there is none: below it the pressure is floored anyway, so a spray particle expanding freely must not
    drift to an unphysical density)."""
    for i in prange(rho.shape[0]):
        if kind[i] == 0:
            r = rho[i] + dt * drho[i]
            rho[i] = r if r > rho_min else rho_min


@njit(cache=True, fastmath=False)
def exclude_spray(rho, kind, pos, vel, rho_lo, x_lo, x_hi, y_top, park):
    """Take spray out of the simulation; return (how many fell below ``rho_lo``, how many left the tank).

    A fluid particle with rho < ``rho_lo`` is spray that has torn off the sheet (DualSPHysics excludes
    particles out of its density range in the same way): it becomes kind 3. One beyond the side walls
    (x < ``x_lo`` or x > ``x_hi``) above their top ``y_top`` has flown over them and left the tank: kind 4.
    Both are put at rest at the parking point ``park`` (x, y[, z]), far outside the domain, so that no particle
    ever has them within its kernel support and every neighbour pass ignores them through the distance test
    alone. Serial: the counts are exact reductions.
    """
    n_rho = 0
    n_left = 0
    x = pos[0]
    y = pos[1]
    for i in range(rho.shape[0]):
        if kind[i] != 0:
            continue
        if rho[i] < rho_lo:
            kind[i] = 3
            n_rho += 1
        elif (x[i] < x_lo or x[i] > x_hi) and y[i] > y_top:
            kind[i] = 4
            n_left += 1
        else:
            continue
        for k in range(pos.shape[0]):
            pos[k, i] = park[k]
            vel[k, i] = 0.0
    return n_rho, n_left


@njit(cache=True, fastmath=False, parallel=True)
def kick_drift(pos, vel, acc, kind, pid, half_dt, dt, b0, body_d, body_v):
    """Steps 1 and 2 in one pass over the particles. Fluid: v += half_dt a (as :func:`kick`), then r += dt v.
    Body particles (kind 2): r += their displacement over the step, v = their velocity, per particle
    (``body_*[:, pid - b0]``: module :mod:`ditchsim.sph.body`)."""
    for i in prange(pos.shape[1]):
        k = kind[i]
        if k == 0:
            for r in range(pos.shape[0]):
                v = vel[r, i] + half_dt * acc[r, i]
                vel[r, i] = v
                pos[r, i] += dt * v
        elif k == 2:
            j = pid[i] - b0
            for r in range(pos.shape[0]):
                pos[r, i] += body_d[r, j]
                vel[r, i] = body_v[r, j]


@njit(cache=True, fastmath=False, parallel=True)
def set_body_velocity(vel, kind, pid, b0, body_v):
    """Velocity of the body particles (kind 2) for the rate evaluation, per particle (``body_v[:, pid - b0]``)."""
    for i in prange(vel.shape[1]):
        if kind[i] == 2:
            j = pid[i] - b0
            for r in range(vel.shape[0]):
                vel[r, i] = body_v[r, j]


@njit(cache=True, fastmath=False)
def stable_dt(acc, mu_max, kind, h, c0, alpha, cfl):
    """Adaptive time step [s] from the force, acoustic and viscous limits (module docstring).

    Maximum reductions are exact in any order, so this is deterministic.
    """
    amax = 0.0
    mumax = 0.0
    for i in range(acc.shape[1]):
        if kind[i] == 0:
            a2 = 0.0
            for k in range(acc.shape[0]):
                a2 += acc[k, i] * acc[k, i]
            if a2 > amax:
                amax = a2
            if mu_max[i] > mumax:
                mumax = mu_max[i]
    dt = h / (c0 + mumax)
    if amax > 0.0:
        dt_f = math.sqrt(h / math.sqrt(amax))
        if dt_f < dt:
            dt = dt_f
    if alpha > 0.0:
        dt_v = h / (alpha * c0)
        if dt_v < dt:
            dt = dt_v
    return cfl * dt


@njit(cache=True, fastmath=False, parallel=True)
def reflect_z(pos, vel, kind, sym, lz):
    """3D free-slip symmetry planes (flags ``sym``: 1 at z = 0, 2 at z = lz): a fluid particle that crossed one
    during the drift is put back at its mirror position with vz reversed, where its image would have come from
    (the images keep the water off the planes, so this is a rare correction of order dt v)."""
    for i in prange(pos.shape[1]):
        if kind[i] != 0:
            continue
        z = pos[2, i]
        if (sym & 1) != 0 and z < 0.0:
            pos[2, i] = -z
            vel[2, i] = -vel[2, i]
        elif (sym & 2) != 0 and z > lz:
            pos[2, i] = 2.0 * lz - z
            vel[2, i] = -vel[2, i]


@njit(cache=True, fastmath=False, parallel=True)
def invert_permutation(perm, out):
    """out[perm[k]] = k: the inverse of a permutation, without a temporary."""
    for k in prange(perm.shape[0]):
        out[perm[k]] = k
