"""The SPH solver API used by the run loop (``ditchsim.sph.run``): build from a case, step, report.

A step (:meth:`Simulation.step`) is the composition, in this order, of
body motion -> ``kick`` + ``drift`` (one pass) -> cell-list sort (2D: at a rebuild) -> ``continuity_rate`` ->
``drift_density`` -> ``fluid_pressure`` (Tait EOS) -> ``extrapolate_wall_pressure`` (Adami et al. 2012) ->
``momentum_rate`` -> ``body_force`` -> ``kick`` -> free-body update -> ``stable_dt``
(see :mod:`ditchsim.sph.integrator` for the scheme). In 2D the continuity pass also records each particle's
neighbours, which the wall pressure and momentum passes read instead of walking the cells again
(``numerics.neighbour_list``, :class:`ditchsim.sph.neighbours.PairList`; the same numbers bit for bit), and it
searches them among the candidates kept across steps (``numerics.neighbour_skin``,
:class:`ditchsim.sph.neighbours.SkinList`): the sort and the cell walk then run only at a rebuild. In 3D
the continuity and momentum passes evaluate each fluid pair once and add it to both particles
(:func:`ditchsim.sph.equations.symmetric_rates`), in blocks whose order the sorted state alone fixes. Every other
kernel writes only its own particle's entries and every reduction is serial (or an exact max), so a run is the
same for any number of threads, and one restored from :meth:`state_arrays` continues bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numba
import numpy as np

from ditchsim.bodies.motion import motion_from_case
from ditchsim.cases import neighbour_skin
from ditchsim.errors import InputError, SimulationError
from ditchsim.sph import boundary, eos, equations, forces, integrator, neighbours, probes, shifting
from ditchsim.sph.body import Body, body_from_case
from ditchsim.sph.kernels import kernel_id
from ditchsim.sph.layout import (
    Layout,
    all_particles,
    count_cells,
    count_particles,
    empty_body,
    pair_list_bytes,
    peak_memory_bytes,
    plan_layout,
)
from ditchsim.sph.sound_speed import SoundSpeedChoice, choose_sound_speed, contact_line_speed

FLUID, WALL, BODY = 0, 1, 2
# spray taken out of the simulation (integrator.exclude_spray): below the density bound, or over the walls
EXCLUDED_DENSITY, LEFT_TANK = 3, 4
# x rho0: a fluid particle above the upper bound is a blow-up; one below the lower bound is spray torn off
# the sheet and is excluded, unless more than MAX_EXCLUDED_FRACTION of the water goes that way
DENSITY_BOUNDS = (0.5, 2.0)
MAX_EXCLUDED_FRACTION = 0.005
# the state a checkpoint keeps: the rows of pos, vel, acc (x, y[, z]) under these names, then rho and drho
_AXES = ("x", "y", "z")


#: particles per chunk of the build's vectorised steps (its temporaries stay this small)
_CHUNK = 1 << 18


def _state_rows(dim: int, blocks: list[np.ndarray]) -> tuple[np.ndarray, tuple[int, int, int]]:
    """The (n, dim) blocks (fluid, wall, body) as the state's (dim, n) position rows, and their counts. The list
    is emptied as the blocks are copied, so that the caller's last reference to each goes with it."""
    counts = tuple(len(b) for b in blocks)
    pos = np.empty((dim, sum(counts)))
    lo = 0
    while blocks:
        block = blocks.pop(0)
        pos[:, lo:lo + len(block)] = block.T
        lo += len(block)
        del block
    return pos, counts


def _gather_columns(rows: np.ndarray, order: np.ndarray) -> np.ndarray:
    """``rows[:, order].T`` as a new C-ordered (n, dim) array in the snapshots' single precision
    (:mod:`ditchsim.io.vtu`), built a row at a time: a snapshot's peak memory holds one copy of the field."""
    out = np.empty((order.size, rows.shape[0]), dtype=np.float32)
    for k in range(rows.shape[0]):
        out[:, k] = rows[k, order]
    return out


@dataclass(frozen=True)
class SchemeConfig:
    """Numerical scheme parameters (SI)."""

    dx: float
    h: float
    kid: int
    rho0: float
    c0: float
    gravity: float
    alpha: float
    delta: float
    cfl: float
    p_floor: float | None
    shifting: bool = False
    dim: int = 2
    wall_viscosity: float = 1.0  # factor on alpha between the water and the walls and bodies

    @property
    def alpha_wall(self) -> float:
        """alpha of the water's pairs with wall and body particles (exactly alpha at the factor 1)."""
        return self.alpha * self.wall_viscosity

    @property
    def b(self) -> float:
        return eos.tait_b(self.rho0, self.c0)

    @property
    def mass(self) -> float:
        """Particle mass: per metre of span in 2D, rho0 dx^2 [kg/m]; rho0 dx^3 [kg] in 3D."""
        if self.dim == 3:
            return self.rho0 * self.dx * self.dx * self.dx
        return self.rho0 * self.dx * self.dx


@dataclass
class StepResult:
    """One step: time t [s], step size dt [s], depth of the lowest body point below y = 0 [m], force of the
    water on the body fx, fy (fz) [N/m per metre of span in 2D, N in 3D], body velocity [m/s] (y up)."""

    t: float
    dt: float
    depth: float
    fx: float
    fy: float
    body_vx: float
    body_vy: float
    fz: float = 0.0


def sound_speed_for(case, layout: Layout) -> SoundSpeedChoice:
    """c0 of the case: given, or from the flow speed and the slamming pressure (module sound_speed)."""
    motion = motion_from_case(case.motion)
    g = float(case.physics.gravity)
    given = None if case.water.sound_speed == "auto" else float(case.water.sound_speed)
    factor = float(case.numerics.c0_factor)
    if layout.body is None or (layout.strip is not None and motion.max_speed() == 0.0):
        # a tank, or a strip on still supports (a gate, a wall): the water's own collapse sets the speed
        v = math.sqrt(2.0 * g * float(case.water.depth))  # collapsing column front (Ritter)
        return choose_sound_speed(v, factor, given=given)
    vmax = motion.max_speed()
    beta = layout.body.keel_deadrise()
    if case.motion.kind == "table":
        vx, vy = float(np.max(motion.table[:, 1])), float(np.max(motion.table[:, 2]))
    else:
        vx, vy = motion.vx, motion.vy
    v_entry = vy + vx * math.tan(beta)  # Eqs 12-13: V0 = V_n / cos(alpha) (theory.plate.equivalent_vertical_speed)
    # the fastest water is at the spray root, dc/dt = (pi/2) V cot(beta), not at the body (sound_speed)
    c_dot = contact_line_speed(v_entry, beta) if v_entry > 0.0 else 0.0
    if c_dot > max(vmax, v_entry):
        return choose_sound_speed(c_dot, factor, v_entry=v_entry, deadrise=beta, given=given,
                                  speed_label="spray-root speed (pi/2) V cot(beta)")
    return choose_sound_speed(max(vmax, v_entry), factor, v_entry=v_entry, deadrise=beta, given=given)


class _NoBody:
    """What the kernels get in a tank without a body: no body particles, empty kinematics."""

    b0 = 0

    def __init__(self, dim: int) -> None:
        self.pd = self.pv = self.pa = np.zeros((dim, 0))


class Simulation:
    """Weakly-compressible SPH simulation of a tank, its water and a body (module :mod:`ditchsim.sph.body`:
    prescribed, free or flexible, with its kinematics per particle), in 2D or 3D.

    The particle state is structure-of-arrays: ``pos``, ``vel``, ``acc`` have one row per axis (x, y[, z]), and
    ``x``, ``y``, ``vx``, ... are views of the rows; ``rho``, ``p``, ``kind``, ``pid`` one entry per particle.
    The dimension is the layout's (2 or 3)."""

    def __init__(self, case, layout: Layout, scheme: SchemeConfig, c0_reason: str,
                 fluid: np.ndarray | None = None, wall: np.ndarray | None = None, body: np.ndarray | None = None,
                 *, pos: np.ndarray | None = None, counts: tuple[int, int, int] | None = None):
        """The particles are the (n, dim) blocks ``fluid``, ``wall`` and ``body``, or ``pos`` (dim, n) in that order
        with the blocks' ``counts`` (:meth:`from_case`: the state's rows are then the only copy of the lattice)."""
        self.case = case
        self.layout = layout
        self.scheme = scheme
        dim = self.dim = layout.dim
        if pos is None:
            pos, counts = _state_rows(dim, [fluid, wall, body])
        nf, nw, nb = counts
        n = nf + nw + nb
        self.pos = pos
        self.vel = np.zeros((dim, n))
        self.rho = np.full(n, scheme.rho0)
        if scheme.gravity > 0.0 and nf:
            for lo in range(0, nf, _CHUNK):  # hydrostatic density, a chunk at a time (the build's peak memory)
                hi = min(lo + _CHUNK, nf)
                self.rho[lo:hi] = eos.density_array(scheme.rho0 * scheme.gravity
                                                    * np.maximum(-self.pos[1, lo:hi], 0.0), scheme.rho0, scheme.c0)
        self.acc = np.zeros((dim, n))
        self.drho = np.zeros(n)
        self.p = np.zeros(n)
        # rows that are dead part of each step share storage (memory, bit for bit the same numbers):
        # max |mu_ij| is written by the momentum pass and read by the time step after drho was used (drift_density),
        # and the next continuity pass writes drho again
        self.mu = self.drho
        self.kind = np.empty(n, dtype=np.int8)
        self.kind[:nf], self.kind[nf:nf + nw], self.kind[nf + nw:] = FLUID, WALL, BODY
        self.pid = np.arange(n, dtype=np.int32)
        # the sort permutes the state in place, one row at a time, through one scratch row (also viewed as int8 and
        # int32 for kind and pid), and shifting writes its displacements: both between the first kick and the
        # momentum pass, while the accelerations are dead (the momentum pass writes them anew), so they use them
        self._scratch = self.acc[0]
        if scheme.shifting:
            self._shift = self.acc
        self._rho_min = 0.0 if scheme.p_floor is None else float(eos.density_array(scheme.p_floor, scheme.rho0,
                                                                                   scheme.c0))
        d = layout.domain
        # 2D with the list: the candidates are kept across steps with a skin s (neighbours.SkinList) and the
        # cells are h + s/2 wide, so that every walk of 2 cells each side stays exact between rebuilds
        use_list = dim == 2 and case.numerics.neighbour_list
        skin_over_h = neighbour_skin(case)
        cell = scheme.h + 0.5 * (skin_over_h * scheme.h)  # the skin s = skin_over_h h
        # excluded particles rest here: far outside the domain, beyond every kernel support
        self._park = np.zeros(dim)
        self._park[0], self._park[1] = d[0] - 1.0e3 * max(d[2] - d[0], d[3] - d[1]), d[1]
        if dim == 3:
            zr = layout.z_range
            self._park[2] = zr[0]
            self.grid = neighbours.CellGrid.covering(d[0], d[1], d[2], d[3], cell, zr[0], zr[1])
        else:
            self.grid = neighbours.CellGrid.covering(d[0], d[1], d[2], d[3], cell)  # reach-2 cells
        self.cells = neighbours.CellList(self.grid, n)
        # the 3D symmetry planes (neighbours.image_planes): flags, z = span, the cell planes their images need
        g, reach = self.grid, 2.0 * scheme.h
        self._sym = layout.symmetry_flags if dim == 3 else 0
        lz = layout.span if dim == 3 else 0.0
        self._mirror = (self._sym, lz, min(g.ncz, int((reach - g.z0) // g.size) + 1) if dim == 3 else 0,
                        max(0, int((lz - reach - g.z0) // g.size)) if dim == 3 else 0)
        self._symmetric = dim == 3  # each fluid pair once (equations.symmetric_rates); 2D: the neighbour list
        self._continuity_rate, self._momentum_rate = (equations.symmetric_rates(dim) if self._symmetric
                                                      else equations.rates(dim))
        self._wall_pressure = boundary.wall_pressure(dim)
        # 2D: one neighbour search per step, read by the three passes (neighbours.PairList), among the candidates
        # kept across steps (neighbours.SkinList) when there is a skin; 3D walks the cells
        h_dx = float(case.numerics.h_over_dx)
        self.pairs = neighbours.PairList(n, h_dx) if use_list else None
        self.skin = neighbours.SkinList(n, dim, scheme.h, skin_over_h, h_dx) if skin_over_h > 0.0 else None
        if self.pairs is not None:
            self._continuity_listed, self._momentum_listed = equations.listed_rates(self.skin is not None)
        self._no_candidates = (np.zeros((0, 1), dtype=np.int32), np.zeros(0, dtype=np.int32))  # without the skin
        self.n_fluid, self.n_wall, self.n_body = nf, nw, nb
        self.t = 0.0
        self.step_count = 0
        # the body (prescribed or free): its particles are the last block, ids nf + nw ... n - 1
        self.body: Body | None = (body_from_case(case, nb, nf + nw, scheme.gravity, layout.strip, dim,
                                                 layout.body_span) if nb else None)
        self._kin = self.body or _NoBody(dim)  # what the kernels read (the body's arrays change only in place)
        self.force = np.zeros(dim)  # the water's force on the body (N/m in 2D, N in 3D), last momentum pass
        self._low0 = layout.body.lowest_point() if layout.body is not None else np.zeros(2)  # (x, y)
        self._probe0 = (probes.points_along(layout.body.lower_face(), int(case.run.probes))
                        if layout.body is not None else np.zeros((0, 2)))
        if dim == 3:  # the probes lie on the section at mid-span (a symmetry plane is the mid-span of the body)
            z0, z1 = layout.body_z
            zp = (0.0 if layout.z_symmetry[0] and z0 == 0.0 else
                  layout.span if layout.z_symmetry[1] and z1 == layout.span and z0 > 0.0 else 0.5 * (z0 + z1))
            self._probe0 = np.column_stack([self._probe0, np.full(len(self._probe0), zp)])
        self._set_body_velocity()
        self._rebuild()
        self._build_pairs()
        self._momentum()
        if self.body is not None:
            self.body.start(self.force)
        self.dt_next = self._stable_dt()
        if self.body is not None:
            self.body.check_substeps(self.dt_next)
        self.dt_min = math.inf
        self.dt_max = 0.0
        self.info = {
            "n_fluid": nf, "n_wall": nw, "n_body": nb, "n_total": n, "dx": scheme.dx, "h": scheme.h,
            "c0": scheme.c0, "c0_reason": c0_reason, "artificial_viscosity_effective": scheme.alpha,
            # the solver's own arrays, and the memory check's figure (the measured peak of a run, layout)
            "array_bytes": self.nbytes, "bytes_per_particle": self.nbytes / max(n, 1),
            "memory_estimate_bytes": peak_memory_bytes(n, self.grid.n_cells, dim, pair_list_bytes(case)),
            "tank": (layout.tank_width, layout.tank_height) + ((layout.span,) if dim == 3 else ()),
            "dimension": dim,
            "n_layers": layout.n_layers, "mass_per_particle": scheme.mass,
        }

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_case(cls, case) -> Simulation:
        """Build tank, water, walls and body from a validated :class:`ditchsim.cases.Case`."""
        layout = plan_layout(case)
        choice = sound_speed_for(case, layout)
        num = case.numerics
        pf = None if num.pressure_floor == "none" else float(num.pressure_floor)
        # the artificial viscosity alpha c of the momentum equation, with c the speed of
        # numerics.viscosity_speed (sound_speed.SoundSpeedChoice): the kernels take alpha c0, so alpha is
        # scaled by c / c0 (exactly 1 at c0_factor 10, or with 'c0')
        visc = 1.0 if num.viscosity_speed == "c0" else choice.viscosity_speed / choice.c0
        scheme = SchemeConfig(layout.dx, layout.h, kernel_id(num.kernel), float(case.water.density),
                              choice.c0, float(case.physics.gravity), float(num.artificial_viscosity) * visc,
                              float(num.density_diffusion), float(num.cfl), pf, bool(num.shifting),
                              layout.dim, float(num.wall_viscosity))
        pos, counts = _state_rows(layout.dim, list(all_particles(layout)))
        if layout.body is not None and counts[2] == 0:
            raise InputError(empty_body(case.body, layout.dx))
        return cls(case, layout, scheme, choice.reason, pos=pos, counts=counts)

    @staticmethod
    def estimate_memory(case) -> int:
        """Peak resident memory [bytes] a run of ``case`` will need, from its layout alone (nothing allocated):
        the measured figures of :func:`ditchsim.sph.layout.peak_memory_bytes` (a fixed base, and per particle
        about 1.3 to 1.9 x what :attr:`nbytes` counts: the solver's arrays alone), which the memory check compares
        with the machine's available memory."""
        lay = plan_layout(case)
        return peak_memory_bytes(sum(count_particles(lay)), count_cells(lay), lay.dim, pair_list_bytes(case))

    # the rows of the state, by name (views: in-place changes reach the state)
    x = property(lambda self: self.pos[0])
    y = property(lambda self: self.pos[1])
    vx = property(lambda self: self.vel[0])
    vy = property(lambda self: self.vel[1])
    ax = property(lambda self: self.acc[0])
    ay = property(lambda self: self.acc[1])

    @property
    def nbytes(self) -> int:
        """Bytes of the solver's own arrays (state, the sort's scratch row, cell list; ~BYTES_PER_PARTICLE each)
        and the 2D neighbour list."""
        arrays = [self.pos, self.vel, self.rho, self.acc, self.drho, self.p, self.kind, self.pid]  # mu = drho
        return (sum(a.nbytes for a in arrays) + self.cells.nbytes
                + sum(q.nbytes for q in (self.pairs, self.skin) if q is not None))

    # ---------------------------------------------------------------- the step
    def _sort(self) -> None:
        """Sort the particles by cell: the state (positions, velocities, densities, kinds, ids) is permuted in
        place, row by row through one scratch row; accelerations, pressures and rates are recomputed after."""
        order = self.cells.build(self.pos)
        s = self._scratch
        for row in (*self.pos, *self.vel, self.rho):
            neighbours.gather_f8(row, order, s)
            row[:] = s
        n = len(order)
        k = s.view(np.int8)[:n]
        neighbours.gather_i1(self.kind, order, k)
        self.kind[:] = k
        i = s.view(np.int32)[:n]
        neighbours.gather_i4(self.pid, order, i)
        self.pid[:] = i
        if self._symmetric:  # the cell list's unsorted cells are free until the next sort
            neighbours.count_dummies(self.kind, self.cells.cell)

    def _rebuild(self) -> None:
        """Sort the particles by cell and, with a skin, find their candidates (neighbours.SkinList)."""
        self._sort()
        if self.skin is not None:
            self.skin.rebuild(self.pos, self.kind, self.cells)

    def _refresh(self) -> None:
        """After the particles moved: sort them again, or with a skin only when its candidates no longer hold
        every neighbour."""
        if self.skin is None or not self.skin.holds(self.pos):
            self._rebuild()

    def _record_pairs(self, drho: np.ndarray) -> None:
        """2D: the continuity pass over the cell walk (or the candidates) into ``drho``, recording the neighbour
        list as it goes."""
        s, g, c = self.scheme, self.grid, self.cells
        cand = (self.skin.nbr, self.skin.count) if self.skin is not None else self._no_candidates
        self.pairs.fill(lambda *rows: self._continuity_listed(
            self.pos, self.vel, self.rho, self.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, *cand, s.h, s.kid,
            s.mass, s.c0, s.delta, s.rho0, s.gravity, drho, *rows))

    def _build_pairs(self) -> None:
        """2D: the neighbour list of the sorted particles outside a step (its rates go to drho, which no one reads
        before the step's own continuity pass records the list and its rates again)."""
        if self.pairs is not None:
            self._record_pairs(self.drho)

    def _apply_shifting(self, dt: float) -> None:
        """Particle shifting (module :mod:`ditchsim.sph.shifting`), then re-sort the shifted particles."""
        s, g, c = self.scheme, self.grid, self.cells
        shifting.shifter(self.dim)(self.pos, self.vel, self.rho, self.kind, c.cell_sorted, c.cell_start, g.ncx,
                                   g.ncy, g.ncz, s.h, s.kid, s.mass, s.dx, dt, self._shift, *self._mirror)
        shifting.apply_shift(self.pos, self._shift)
        if self._sym:
            integrator.reflect_z(self.pos, self.vel, self.kind, self._sym, self._mirror[1])
        self._refresh()

    def _continuity(self) -> None:
        if self.pairs is not None:
            self._record_pairs(self.drho)
            return
        s, g, c = self.scheme, self.grid, self.cells
        if self._symmetric:
            with numba.parallel_chunksize(1):  # one block at a time to each free thread
                self._continuity_rate(self.pos, self.vel, self.rho, self.kind, c.cell_sorted, c.cell_start, c.cell,
                                      g.ncx, g.ncy, g.ncz, s.h, s.kid, s.mass, s.c0, s.delta, s.rho0, s.gravity,
                                      self.drho, *self._mirror)
            return
        self._continuity_rate(self.pos, self.vel, self.rho, self.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy,
                              g.ncz, s.h, s.kid, s.mass, s.c0, s.delta, s.rho0, s.gravity, self.drho, *self._mirror)

    def _pressures(self) -> None:
        """EOS of the fluid, then the dummies' pressure extrapolated from it (Adami et al. 2012)."""
        s, g, c = self.scheme, self.grid, self.cells
        use_floor = s.p_floor is not None
        pf = s.p_floor if use_floor else 0.0
        eos.fluid_pressure(self.rho, self.kind, self.p, s.rho0, s.b, pf, use_floor)
        b = self._kin
        if self.pairs is not None:
            q = self.pairs
            boundary.extrapolate_wall_pressure_listed(self.pos, self.rho, self.p, self.kind, self.pid, q.nbr, q.count,
                                                      s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf, use_floor)
            return
        self._wall_pressure(self.pos, self.rho, self.p, self.kind, self.pid, c.cell_sorted, c.cell_start, g.ncx,
                            g.ncy, g.ncz, s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf, use_floor, *self._mirror)

    def _momentum(self) -> None:
        """EOS, dummy pressures and the momentum pass; also the body force."""
        self._pressures()
        s, g, c = self.scheme, self.grid, self.cells
        if self.pairs is not None:
            q = self.pairs
            self._momentum_listed(self.pos, self.vel, self.rho, self.p, self.kind, q.nbr, q.nbf, q.count, s.h,
                                  s.mass, s.c0, s.alpha, s.alpha_wall, s.gravity, self.acc, self.mu)
        elif self._symmetric:
            with numba.parallel_chunksize(1):
                self._momentum_rate(self.pos, self.vel, self.rho, self.p, self.kind, c.cell_sorted, c.cell_start,
                                    c.cell, g.ncx, g.ncy, g.ncz, s.h, s.kid, s.mass, s.c0, s.alpha, s.alpha_wall,
                                    s.gravity, self.acc, self.mu, *self._mirror)
        else:
            self._momentum_rate(self.pos, self.vel, self.rho, self.p, self.kind, c.cell_sorted, c.cell_start,
                                g.ncx, g.ncy, g.ncz, s.h, s.kid, s.mass, s.c0, s.alpha, s.alpha_wall, s.gravity,
                                self.acc, self.mu, *self._mirror)
        forces.body_force(self.acc, self.kind, s.mass, self.force)
        b = self.body
        if b is not None and b.needs_particle_forces:
            forces.particle_forces(self.acc, self.kind, self.pid, b.b0, s.mass, b.pf)

    def _stable_dt(self) -> float:
        s = self.scheme
        dt = integrator.stable_dt(self.acc, self.mu, self.kind, s.h, s.c0, s.alpha, s.cfl)
        vb = self.body.max_speed() if self.body is not None else 0.0
        if vb > 0.0:  # a fast body moving into still water: its speed adds to the acoustic one
            dt = min(dt, s.cfl * s.h / (s.c0 + vb))
        return dt

    def step(self) -> StepResult:
        """Advance one kick-drift-kick step of size ``dt_next`` and return its :class:`StepResult`."""
        dt = self.dt_next
        if not (dt > 0.0 and math.isfinite(dt)):
            self.health()  # names the particle, node or element that blew up, when it can
            raise SimulationError(f"step {self.step_count + 1}, t = {self.t:.6g} s: time step dt = {dt!r} s "
                                  f"is not positive and finite (accelerations blew up)")
        half = 0.5 * dt
        if self.body is not None:  # the body's motion over the step (it reads no water velocity)
            self.body.begin_step(self.t, dt)
        b = self._kin
        integrator.kick_drift(self.pos, self.vel, self.acc, self.kind, self.pid, half, dt, b.b0, b.pd, b.pv)
        if self._sym:
            integrator.reflect_z(self.pos, self.vel, self.kind, self._sym, self._mirror[1])
        self.t += dt
        self.step_count += 1
        self._refresh()
        if self.scheme.shifting:
            self._apply_shifting(dt)
        self._continuity()  # 2D: also records the neighbour list of the momentum pass
        integrator.drift_density(self.rho, self.drho, self.kind, dt, self._rho_min)
        lay = self.layout
        integrator.exclude_spray(self.rho, self.kind, self.pos, self.vel, DENSITY_BOUNDS[0] * self.scheme.rho0,
                                 lay.tank_x0, lay.tank_x1, lay.top, self._park)
        self._momentum()
        integrator.kick(self.vel, self.acc, self.kind, half)
        if self.body is not None:
            self.body.end_step(self.t, dt, self.force)
            self._set_body_velocity()
        self.dt_next = self._stable_dt()
        self.dt_min = min(self.dt_min, dt)
        self.dt_max = max(self.dt_max, dt)
        if self.step_count % 25 == 0 or not math.isfinite(self.dt_next):
            self.health()
        v = self.body.vel if self.body is not None else (0.0, 0.0)
        return StepResult(self.t, dt, self.depth, float(self.force[0]), float(self.force[1]), float(v[0]),
                          float(v[1]), float(self.force[2]) if self.dim == 3 else 0.0)

    def _set_body_velocity(self) -> None:
        b = self._kin
        integrator.set_body_velocity(self.vel, self.kind, self.pid, b.b0, b.pv)

    # the rigid body's kinematics (y up), zero without a body
    @property
    def body_disp(self) -> np.ndarray:
        """Displacement of the body's reference point since t = 0 [m]."""
        return self.body.disp if self.body is not None else np.zeros(self.dim)

    @property
    def body_vel(self) -> np.ndarray:
        """Velocity of the body [m/s]."""
        return self.body.vel if self.body is not None else np.zeros(self.dim)

    @property
    def body_acc(self) -> np.ndarray:
        """Acceleration of the body [m/s^2]."""
        return self.body.acc if self.body is not None else np.zeros(self.dim)

    # ---------------------------------------------------------------- queries
    @property
    def depth(self) -> float:
        """Depth of the lowest body point below the calm surface y = 0 [m] (0 without a body)."""
        if self.layout.body is None:
            return 0.0
        return float(-(self._low0[1] + self.body_disp[1]))

    def probe_points(self) -> np.ndarray:
        """(n, 2) probe positions on the body's lower face, moving with the body [m]."""
        return self._probe0 + self.body_disp

    def sample_pressure(self, pts: np.ndarray) -> np.ndarray:
        """Shepard-interpolated fluid pressure at arbitrary points (n, 2) [Pa]."""
        pts = np.atleast_2d(np.asarray(pts, dtype=np.float64))
        out = np.zeros(len(pts))
        g = self.grid
        probes.shepard_pressure(np.ascontiguousarray(pts.T), self.pos, self.p, self.kind, self.cells.cell_start,
                                g.x0, g.y0, g.z0, g.size, g.ncx, g.ncy, g.ncz, self.scheme.h, self.scheme.kid, out)
        return out

    def probe_pressures(self) -> np.ndarray:
        """Pressure at the probe points [Pa]."""
        return self.sample_pressure(self.probe_points())

    def snapshot_fields(self) -> dict[str, np.ndarray]:
        """Particle fields in particle-id order, for VTU output (all particles at once)."""
        return next(iter(self.snapshot_pieces(len(self.pid))))

    def snapshot_pieces(self, size: int | None = None) -> Iterator[dict[str, np.ndarray]]:
        """:meth:`snapshot_fields` as pieces of ``size`` particle ids each (default
        :data:`ditchsim.io.vtu.PIECE_PARTICLES`), in id order, for :func:`ditchsim.io.vtu.write_vtu`: a snapshot
        then holds one piece's fields at a time, and the inverse of the sort's permutation (4 bytes per particle)."""
        if size is None:
            from ditchsim.io.vtu import PIECE_PARTICLES as size
        n = len(self.pid)
        o = np.empty(n, dtype=np.int32)  # particle-id order: pid is a permutation, o its inverse
        integrator.invert_permutation(self.pid, o)
        spray = self.kind.max(initial=0) >= EXCLUDED_DENSITY
        given = False
        for lo in range(0, max(n, 1), max(int(size), 1)):
            sel = o[lo:lo + size]
            if spray:
                sel = sel[self.kind[sel] < EXCLUDED_DENSITY]  # excluded spray is out of the simulation and pictures
            if sel.size == 0 and (given or lo + size < n):
                continue  # no empty pieces (but one, when there is nothing at all)
            given = True
            yield {"position": _gather_columns(self.pos, sel), "velocity": _gather_columns(self.vel, sel),
                   "pressure": self.p[sel].astype(np.float32), "density": self.rho[sel].astype(np.float32),
                   "kind": self.kind[sel].astype(np.int32)}

    @property
    def n_excluded(self) -> int:
        """Fluid particles taken out of the simulation below the density bound (kind 3)."""
        return int(np.count_nonzero(self.kind == EXCLUDED_DENSITY))

    @property
    def n_left(self) -> int:
        """Fluid particles that flew over the side walls and left the tank (kind 4)."""
        return int(np.count_nonzero(self.kind == LEFT_TANK))

    def energy(self) -> dict[str, float]:
        """The water's energy [J per m span]: kinetic, compressive (the Tait EOS's internal energy,
        e(rho) = int p / rho^2 d rho = (B / rho0) [((rho/rho0)^6 - 1) / 6 + rho0 / rho - 1]) and potential
        (m g y), over the fluid particles still in the simulation; with a flexible body, its account too
        (:meth:`ditchsim.coupling.flexible.FlexibleBody.energies`, keys prefixed ``structure_``)."""
        f = self.kind == FLUID
        s = self.scheme
        r = self.rho[f] / s.rho0
        out = {"water_kinetic": 0.5 * s.mass * float(np.sum(np.sum(self.vel[:, f] ** 2, axis=0))),
               "water_compressive": s.mass * s.b / s.rho0 * float(np.sum((r ** 6 - 1.0) / 6.0 + 1.0 / r - 1.0)),
               "water_potential": s.mass * s.gravity * float(np.sum(self.y[f]))}
        if self.body is not None:
            out.update({f"structure_{k}": v for k, v in self.body.energies().items()})
        return out

    def fluid_momentum(self) -> np.ndarray:
        """Total momentum of the water per metre of span [kg m/s / m] (diagnostic)."""
        f = self.kind == FLUID
        return self.scheme.mass * np.array([np.sum(v[f]) for v in self.vel])

    def health(self) -> None:
        """Raise :class:`SimulationError` naming the step, the quantity and where, on a blow-up."""
        f = self.kind == FLUID
        where = f"step {self.step_count}, t = {self.t:.6g} s"
        for name, a in self._named_rows()[:2 * self.dim + 1]:  # positions, velocities and density
            bad = f & ~np.isfinite(a)
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                raise SimulationError(f"{where}: non-finite {name} at fluid particle {self.pid[i]} "
                                      f"(x = {self.x[i]:.4g} m, y = {self.y[i]:.4g} m), "
                                      f"{int(np.count_nonzero(bad))} particles affected")
        lo, hi = DENSITY_BOUNDS
        r0 = self.scheme.rho0
        limit = max(10, int(MAX_EXCLUDED_FRACTION * self.n_fluid))
        if self.n_excluded > limit:
            raise SimulationError(f"{where}: {self.n_excluded} fluid particles fell below {lo * r0:g} kg/m^3 and "
                                  f"were excluded, more than {limit} ({MAX_EXCLUDED_FRACTION:.1%} of the water)")
        bad = f & ((self.rho < lo * r0) | (self.rho > hi * r0))
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise SimulationError(f"{where}: density {self.rho[i]:.5g} kg/m^3 outside [{lo * r0:g}, "
                                  f"{hi * r0:g}] at fluid particle {self.pid[i]} (x = {self.x[i]:.4g} m, "
                                  f"y = {self.y[i]:.4g} m), {int(np.count_nonzero(bad))} particles affected")
        lay = self.layout
        pad = 2.0 * self.scheme.h
        out = f & ((self.x < lay.tank_x0 - pad) | (self.x > lay.tank_x1 + pad) | (self.y < lay.bottom - pad))
        if self.dim == 3:
            out |= f & (self.y < lay.top) & ((self.pos[2] < -pad) | (self.pos[2] > lay.span + pad))
        n_out = int(np.count_nonzero(out))
        if n_out > max(10, self.n_fluid // 100):
            i = int(np.flatnonzero(out)[0])
            raise SimulationError(f"{where}: {n_out} fluid particles left the tank through its walls "
                                  f"(first: particle {self.pid[i]} at x = {self.x[i]:.4g} m, "
                                  f"y = {self.y[i]:.4g} m)")
        if self.body is not None:
            self.body.health(where)

    # ---------------------------------------------------------------- restart
    def state_arrays(self, copy: bool = True) -> dict[str, np.ndarray]:
        """Everything needed to continue bit for bit (particle arrays in their current order + scalars).

        ``copy=False`` gives views of the live particle arrays instead of copies, for a caller that writes
        them out before the next step (a checkpoint: no second copy of the state at the run's peak memory).
        """
        take = np.copy if copy else np.asarray
        out = {k: take(v) for k, v in self._named_rows()}
        out["kind"] = take(self.kind)
        out["pid"] = take(self.pid)
        out["scalars"] = np.array([self.t, float(self.step_count), self.dt_next, self.dt_min, self.dt_max])
        body = self.body.state() if self.body is not None else np.zeros(3 * self.dim)
        out["body"] = np.concatenate([body, self.force])
        if self.skin is not None:  # where the candidates were found: a restored run finds the same ones
            out.update({f"{a}_ref": take(self.skin.ref[k]) for k, a in enumerate(_AXES[:self.dim])})
        return out

    def _named_rows(self) -> list[tuple[str, np.ndarray]]:
        """The state a checkpoint keeps, by name: x, y[, z], vx, vy[, vz], rho, ax, ay[, az], drho (views)."""
        axes = _AXES[:self.dim]
        return ([(a, self.pos[k]) for k, a in enumerate(axes)] + [(f"v{a}", self.vel[k]) for k, a in enumerate(axes)]
                + [("rho", self.rho)] + [(f"a{a}", self.acc[k]) for k, a in enumerate(axes)]
                + [("drho", self.drho)])

    @classmethod
    def restore(cls, case, arrays: dict[str, np.ndarray]) -> Simulation:
        """A simulation of ``case`` continued from :meth:`state_arrays` output."""
        sim = cls.from_case(case)
        n = len(sim.x)
        if len(arrays["x"]) != n:
            raise SimulationError(f"checkpoint holds {len(arrays['x'])} particles but the case builds {n}: "
                                  f"it belongs to another case")
        for k, row in sim._named_rows():
            row[:] = arrays[k]
        sim.kind[:] = arrays["kind"]
        sim.pid[:] = arrays["pid"]
        t, step, dt_next, dt_min, dt_max = (float(v) for v in arrays["scalars"])
        sim.t, sim.step_count, sim.dt_next, sim.dt_min, sim.dt_max = t, int(step), dt_next, dt_min, dt_max
        b = np.asarray(arrays["body"], dtype=np.float64)
        d = sim.dim
        if sim.body is not None:
            sim.body.restore(b[:-d])
        sim.force[:] = b[-d:]
        # rebuild the derived fields (cell list, candidates, pressures) of the restored order exactly as a step
        # would: with a skin, from the positions of the last rebuild (the state is in their cell order), or from
        # these when the checkpoint has none (a run made without the skin)
        keys = [f"{a}_ref" for a in _AXES[:d]]
        kept = sim.skin is not None and all(k in arrays for k in keys)
        ref = np.array([arrays[k] for k in keys], dtype=np.float64) if kept else sim.pos
        sim.cells.build(ref)
        if sim.skin is not None:
            sim.skin.rebuild(ref, sim.kind, sim.cells)
        sim._build_pairs()
        sim._pressures()
        return sim
