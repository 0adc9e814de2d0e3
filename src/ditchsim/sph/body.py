"""Bodies in the SPH water: one interface for a prescribed, a free and a flexible body.

A body owns the last block of the particle arrays: its dummy particles, with particle ids ``b0`` to
``b0 + n - 1``. Its per-particle arrays have one row per axis (``pd``, ``pv``, ``pa``: x, y[, z]), in 2D and
3D alike; ``pdx``, ``pvy``, ... are views of their rows. The SPH step
(:meth:`ditchsim.sph.simulation.Simulation.step`, kick-drift-kick) talks to it
in three places, and the wall kernels read its kinematics *per particle*, from structure-of-arrays indexed
by ``pid - b0`` (so that an elastic body, whose particles move differently, needs no other kernel):

1. :meth:`Body.begin_step` ``(t, dt)``, before the drift: the displacement of every body particle over the
   step (``pd``), its velocity at mid-step (``pv``), and the acceleration that the wall pressure
   extrapolation (Adami et al. 2012, Eq. 27) uses at the end of the step (``pa``);
2. the water's force on the body, from the momentum pass, in between;
3. :meth:`Body.end_step` ``(t, dt, force)``, after the second kick: the velocity at the end of the step
   (a free body integrates its equation of motion here), written into ``pv`` for the next rate
   evaluation.

Besides, a body gives the displacement of its reference point (``disp``: the depth and the probes follow
it), its fastest speed (the time step), and the few numbers a checkpoint needs to continue bit for bit.

* :class:`PrescribedBody`: a rigid translation by a motion law (constant velocity or a time table);
* :class:`FreeBody`: a rigid body of mass M per span falling freely, M dV/dt = F_y - M g (paper Eqs 1-5),
  integrated by the same kick-drift-kick as the water; its forward speed stays constant;
* :class:`ditchsim.coupling.flexible.FlexibleBody`: a strip of beams carrying its particles, still, guided by
  a motion law at its supports, or free; it takes the water's force on each particle
  (``needs_particle_forces``: the simulation fills its ``pf`` (rows x, y) after every momentum pass).
"""

from __future__ import annotations

import numpy as np

from ditchsim.bodies.motion import FreeDrop, motion_from_case

__all__ = ["Body", "FreeBody", "PrescribedBody", "body_from_case"]


class Body:
    """A body's kinematics: per particle (SoA, index ``pid - b0``) and of its reference point.

    The rigid bodies below keep one displacement, velocity and acceleration (``disp``, ``vel``, ``acc``; y up)
    and copy them to every particle; the arrays are per particle so that a flexible body fits the same
    kernels.
    """

    needs_particle_forces = False  # a flexible body sets it: the simulation then fills pf

    def __init__(self, n: int, b0: int, dim: int = 2) -> None:
        self.n, self.b0, self.dim = int(n), int(b0), int(dim)
        self.disp = np.zeros(dim)  # m, of the reference point since t = 0
        self.vel = np.zeros(dim)  # m/s
        self.acc = np.zeros(dim)  # m/s^2
        # per particle, one row per axis (x, y[, z]); pdx, pvx, pax, ... are views of the rows
        self.pd = np.zeros((dim, self.n))  # m, displacement over the step
        self.pv = np.zeros((dim, self.n))  # m/s
        self.pa = np.zeros((dim, self.n))  # m/s^2, what the wall pressure uses in a step
        self.pdx, self.pdy = self.pd[0], self.pd[1]
        self.pvx, self.pvy = self.pv[0], self.pv[1]
        self.pax, self.pay = self.pa[0], self.pa[1]

    # --- the rigid bodies' copy to the particles --------------------------------------------------------
    def _spread_velocity(self) -> None:
        for k in range(self.dim):
            self.pv[k].fill(self.vel[k])

    def _spread_kinematics(self) -> None:
        self._spread_velocity()
        for k in range(self.dim):
            self.pa[k].fill(self.acc[k])

    def _spread_step(self, step: np.ndarray) -> None:
        self.disp += step
        for k in range(self.dim):
            self.pd[k].fill(step[k])
        self._spread_kinematics()

    # --- the interface --------------------------------------------------------------------------------
    def start(self, force: np.ndarray) -> None:
        """After the first momentum pass at t = 0, with the water's force [N/m] on the body."""

    def begin_step(self, t: float, dt: float) -> None:
        """Before the drift over [t, t + dt]: displacements, mid-step velocity, end-of-step acceleration."""
        raise NotImplementedError

    def end_step(self, t: float, dt: float, force: np.ndarray) -> None:
        """After the second kick (t is the end of the step): the velocity at t, from the water's force."""
        raise NotImplementedError

    def max_speed(self) -> float:
        """The fastest body particle [m/s] (its speed adds to c0 in the time step)."""
        return float(np.hypot(*self.vel)) if self.dim == 2 else float(np.linalg.norm(self.vel))

    def check_substeps(self, dt: float) -> None:
        """Refuse (InputError) a body that cannot take the first step ``dt`` (a rigid one always can)."""

    def energies(self) -> dict[str, float]:
        """The body's own energy account [J/m] (a rigid body keeps none)."""
        return {}

    def health(self, where: str) -> None:
        """Raise :class:`ditchsim.errors.SimulationError` on a blow-up of the body itself (a rigid one has
        nothing to check)."""

    def state(self) -> np.ndarray:
        """What a checkpoint keeps to continue bit for bit: displacement, velocity, acceleration."""
        return np.concatenate([self.disp, self.vel, self.acc])

    def restore(self, b: np.ndarray) -> None:
        """Continue from :meth:`state`."""
        b = np.asarray(b, dtype=np.float64)
        d = self.dim
        self.disp[:], self.vel[:], self.acc[:] = b[0:d], b[d:2 * d], b[2 * d:3 * d]
        self._spread_kinematics()


class PrescribedBody(Body):
    """A rigid body translated by a motion law (:mod:`ditchsim.bodies.motion`): velocity, displacement and
    acceleration come from the law at the step's times, never from the water."""

    def __init__(self, n: int, b0: int, motion, dim: int = 2) -> None:
        super().__init__(n, b0, dim)
        self.motion = motion
        self.vel[:2] = motion.velocity(0.0)  # the motion laws move in the x-y plane (3D: no spanwise motion)
        self.acc[:2] = motion.acceleration(0.0)
        self._spread_step(np.zeros(dim))

    def begin_step(self, t: float, dt: float) -> None:
        m = self.motion
        d0, d1 = m.displacement(t), m.displacement(t + dt)
        self.vel[:2] = m.velocity(t + 0.5 * dt)
        self.acc[:2] = m.acceleration(t + dt)
        step = np.zeros(self.dim)
        step[0], step[1] = d1[0] - d0[0], d1[1] - d0[1]
        self._spread_step(step)

    def end_step(self, t: float, dt: float, force: np.ndarray) -> None:
        self.vel[:2] = self.motion.velocity(t)
        self._spread_velocity()


class FreeBody(Body):
    """A rigid body of mass ``mass_per_span`` [kg/m] entering freely: M dV_y/dt = F_y - M g, by the solver's
    kick-drift-kick (half kick, drift, force, half kick); the forward speed stays constant."""

    def __init__(self, n: int, b0: int, motion: FreeDrop, gravity: float, dim: int = 2, span: float = 1.0) -> None:
        super().__init__(n, b0, dim)
        # kg per metre of span in 2D (forces per metre); the body's whole mass over its span in 3D (forces in N)
        self.mass, self.gravity = float(motion.mass_per_span) * (span if dim == 3 else 1.0), float(gravity)
        self.vel[:2] = (motion.vx, -motion.vy)
        self.acc[:2] = (0.0, -self.gravity)
        self._spread_step(np.zeros(dim))

    def _update_acc(self, force: np.ndarray) -> None:
        self.acc[1] = force[1] / self.mass - self.gravity

    def start(self, force: np.ndarray) -> None:
        self._update_acc(force)  # the first half kick uses the initial water force

    def begin_step(self, t: float, dt: float) -> None:
        self.vel[1] += 0.5 * dt * self.acc[1]
        self._spread_step(dt * self.vel)

    def end_step(self, t: float, dt: float, force: np.ndarray) -> None:
        self._update_acc(force)
        self.vel[1] += 0.5 * dt * self.acc[1]
        self._spread_velocity()


def body_from_case(case, n: int, b0: int, gravity: float, strip=None, dim: int = 2,
                   span: float = 1.0) -> Body | None:
    """The body of ``case`` (None for a tank without one), owning particles ``b0`` to ``b0 + n - 1``; a
    flexible strip (``body.shape = 'strip'``) is built on ``strip`` (:class:`ditchsim.coupling.strip.Strip`);
    a 3D body of ``span`` [m] (its free-drop mass is motion.mass_per_span times it)."""
    if case.body.shape == "none":
        return None
    if case.body.shape == "strip" or (case.body.shape == "flaperon" and dim == 2):  # a 3D flaperon is rigid
        from ditchsim.coupling.flexible import FlexibleBody

        return FlexibleBody(n, b0, case, strip, gravity)
    motion = motion_from_case(case.motion)
    if isinstance(motion, FreeDrop):
        return FreeBody(n, b0, motion, gravity, dim, span)
    return PrescribedBody(n, b0, motion, dim)
