"""A flexible body in the SPH water: a strip of co-rotational Timoshenko beams that carries its boundary
particles (two-way coupling of :mod:`ditchsim.sph` and :mod:`ditchsim.structure`).

**Kinematics.** Each boundary particle k is a material point of the strip: element e (nodes i, j), a
fraction xi along it and an offset z from the mid-line along the section's normal. With the nodal
displacements u = (u_x, u_y, theta) of the beam (Timoshenko: the section rotates with theta, interpolated
linearly like the displacements), phi = beta0_e + theta(xi), n(phi) = (-sin phi, cos phi) and
t(phi) = dn/dphi = (-cos phi, -sin phi)::

    x_k = (1 - xi) x_i + xi x_j + z n(phi)
    v_k = (1 - xi) v_i + xi v_j + z omega t(phi)                          omega = d theta / dt at xi
    a_k = (1 - xi) a_i + xi a_j + z (alpha t(phi) - omega^2 n(phi))       alpha = d omega / dt at xi

so that each particle has its own position and velocity. The wall pressure of Adami et al. (2012, Eq. 27)
takes the acceleration of the supports' rigid motion (the motion law's), not the elastic part a_k: that
part, lagged by the explicit step, feeds the pressure back on the structure's own acceleration, an added
mass applied explicitly, the classic instability of partitioned coupling (measured: the elastic gate at
dx = 2 mm gained structure energy from nowhere and blew up at t = 0.25 s, with either the last substep's
acceleration or the mean over the SPH step; without it the gate's energy account closes). The
acceleration of the formula above is what :func:`particle_kinematics` returns on request.

**Forces.** The water's force on particle k (its fluid-pair acceleration times its mass, as for a rigid
body: :mod:`ditchsim.sph.forces`) goes to the nodes through the transpose of the velocity map above: nodal
forces (1 - xi) f_k and xi f_k, nodal moments (1 - xi) z t.f_k and xi z t.f_k. The water's power on the
particles therefore equals the power of the nodal loads on the beam (virtual work), and the total force on
the nodes equals the total force on the particles: Newton's third law holds across the coupling.

**Time stepping** (within the SPH kick-drift-kick step of size dt, :meth:`FlexibleBody.begin_step` and
:meth:`FlexibleBody.end_step`)::

    v += dt/2 M^-1 F_water(t)                     external half kick, as the water's first kick
    n substeps of size dt/n: central differences with the internal forces, the strip's weight, the supports'
        prescribed motion and damping (n = ceil(dt / (dt_safety x the critical step)): a subcycle), made by
        the one-way solver's own stepper (ditchsim.structure.solver.CentralDifference)
    ... the water drifts with the particles' new positions, its forces at t + dt are evaluated ...
    v += dt/2 M^-1 F_water(t + dt)                external half kick, as the water's second kick

The water's impulse on the strip over the step, dt/2 (F(t) + F(t + dt)), is the exact opposite of the
strip's impulse on the water from the two kicks of the water, so water plus strip conserve momentum to
round-off (tests/coupling/test_flexible.py).

**Energy account** [J per m span]: the strip's kinetic, elastic (strain) and dissipated (damage) energy,
the work of its weight, of its damping, of the water on it and of its supports (the prescribed motion);
:meth:`ditchsim.sph.simulation.Simulation.energy` adds the water's kinetic, compressive and potential
energy.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ditchsim.bodies.motion import motion_from_case
from ditchsim.coupling.strip import Strip, material_point, particle_kinematics
from ditchsim.errors import InputError, SimulationError
from ditchsim.sph.body import Body
from ditchsim.structure.beam_section import homogeneous_section
from ditchsim.structure.frame import Frame
from ditchsim.structure.solver import W_KICKS, CentralDifference, Supports, critical_step

__all__ = ["MAX_SUBSTEPS", "FlexibleBody", "nodal_loads", "strip_frame"]

# A structure that needs more substeps than this in one SPH step has a collapsing step: stop.
MAX_SUBSTEPS = 100_000
# An element shorter than this fraction of its initial length has collapsed (a two-node beam cannot invert
# otherwise: any rotation, however large, is rigid for the co-rotational element; its distortion is the
# element's own erosion limit, structure.frame.Frame.erode_rotation).
MIN_STRETCH = 0.05

@njit(cache=True, fastmath=False)
def nodal_loads(u, conn, beta0, pe, pxi, pz, fx, fy, f):
    """Nodal forces and moments ``f`` (3 n_nodes) of the particle forces (fx, fy): the transpose of the
    velocity map of :func:`particle_kinematics`. Serial, in particle order: deterministic."""
    f[:] = 0.0
    for k in range(pe.shape[0]):
        i, j, r, s, z, phi = material_point(k, u, conn, beta0, pe, pxi, pz)
        m = z * (-math.cos(phi) * fx[k] - math.sin(phi) * fy[k])
        f[3 * i] += r * fx[k]
        f[3 * i + 1] += r * fy[k]
        f[3 * i + 2] += r * m
        f[3 * j] += s * fx[k]
        f[3 * j + 1] += s * fy[k]
        f[3 * j + 2] += s * m


def strip_frame(case, strip: Strip) -> Frame:
    """The Frame of the strip: one homogeneous isotropic section of the strip's thickness."""
    st = case.structure
    e = float(st.youngs_modulus)
    nu = float(st.poisson_ratio)
    g = e / (2.0 * (1.0 + nu))  # the shear modulus is the material's in either plane
    if st.plane == "stress":  # homogeneous_section is plane strain: E / (1 - nu^2) along the beam
        e = e * (1.0 - nu * nu)
    sec = homogeneous_section(e, nu, float(st.density), float(strip.thickness), shear_modulus=g)
    return Frame(strip.nodes, strip.elements, np.zeros(len(strip.elements), np.int64), [sec])


class FlexibleBody(Body):
    """The strip as a body of the SPH simulation (module docstring). Its reference point (``disp``,
    ``vel``, ``acc``: the depth and the probes follow it) moves with the supports' prescribed motion."""

    needs_particle_forces = True
    N_ENERGY = 7  # kinetic is recomputed; these accumulate: strain work, gravity, damping, water, supports, ..

    def __init__(self, n: int, b0: int, case, strip: Strip, gravity: float) -> None:
        super().__init__(n, b0)
        if n != strip.n_particles:
            raise ValueError(f"the strip has {strip.n_particles} particles, the simulation {n}")
        self.strip = strip
        self.frame = fr = strip.frame if strip.frame is not None else strip_frame(case, strip)
        self.motion = motion_from_case(case.motion)
        st = case.structure
        nn = fr.n_nodes
        ndof = 3 * nn
        self.mass = fr.mass
        nv = len(strip.vertex_node)
        if strip.pinned_nodes is not None:  # a section with supports of its own (the flaperon's hinge)
            clamped, pinned = [], sorted(int(k) for k in strip.pinned_nodes)
        else:
            clamped = sorted({int(strip.vertex_node[k % nv]) for k in st.clamped})
            pinned = sorted({int(strip.vertex_node[k % nv]) for k in st.pinned} - set(clamped))
        self.trans_dofs = np.array([3 * n_ + c for n_ in clamped + pinned for c in (0, 1)], dtype=np.int64)
        self.rot_dofs = np.array([3 * n_ + 2 for n_ in clamped], dtype=np.int64)
        self.f_grav = np.zeros(ndof)
        self.f_grav[1::3] = -fr.mass[1::3] * gravity
        motion = self.motion
        n_held = len(clamped) + len(pinned)
        # the held nodes translate with the motion law and the clamped ones do not rotate
        supports = Supports(fixed=self.rot_dofs, prescribed_dofs=self.trans_dofs,
                            velocity=lambda t: np.tile(motion.velocity(t), n_held),
                            rigid_velocity=motion.velocity)
        zeta = float(st.stiffness_damping)
        self.crit = critical_step(fr, zeta)
        self.dt_sub_max = float(st.dt_safety) * self.crit
        v0 = self.motion.velocity(0.0)
        v_init = np.zeros(ndof)
        v_init[0::3], v_init[1::3] = v0[0], v0[1]
        # the structure's stepper, shared with the one-way solver: the weight is its load in the substeps,
        # the water's comes as kicks at the SPH step's ends (module docstring)
        self.cd = CentralDifference(fr, supports, self.f_grav, damping=float(st.damping), stiffness_damping=zeta,
                                    v0=v_init)
        self.f_water = np.zeros(ndof)  # nodal loads of the water at the last momentum pass
        self.u_step0 = np.zeros(ndof)
        self.pf = np.zeros((2, n))  # N/m, the water's force on each particle (rows x, y)
        self.pfx, self.pfy = self.pf[0], self.pf[1]
        self.px, self.py = np.zeros(n), np.zeros(n)
        self.substeps = np.array([np.inf, 0.0])  # fewest, most substeps in one SPH step
        self.vel[:] = v0
        self.acc[:] = self.motion.acceleration(0.0)
        self._kinematics()
        self.pdx.fill(0.0)
        self.pdy.fill(0.0)

    # --- the stepper's state ----------------------------------------------------------------------------
    @property
    def u(self) -> np.ndarray:
        return self.cd.u

    @property
    def v(self) -> np.ndarray:
        return self.cd.v

    @property
    def elem(self) -> dict[str, np.ndarray]:
        return self.cd.elem

    @property
    def w(self) -> np.ndarray:
        """The works [J/m]: internal (strain + damage), weight, damping, water, supports
        (:data:`ditchsim.structure.solver.W_INTERNAL` ...: the weight is the substeps' external load, the
        water's the kicks')."""
        return self.cd.w

    # --- helpers ----------------------------------------------------------------------------------------
    def _kinematics(self) -> None:
        """Particle positions and velocities from the nodes; the acceleration in the wall pressure is the
        supports' rigid one (module docstring: the elastic part, used explicitly, is unstable)."""
        s, fr = self.strip, self.frame
        particle_kinematics(fr.nodes, self.u, self.v, np.zeros(0), fr.elements, fr.beta0, s.pe, s.pxi, s.pz,
                            self.px, self.py, self.pvx, self.pvy, self.pax, self.pay)
        self.pax.fill(self.acc[0])
        self.pay.fill(self.acc[1])

    def _water_loads(self) -> np.ndarray:
        s, fr = self.strip, self.frame
        f = np.zeros(3 * fr.n_nodes)
        nodal_loads(self.u, fr.elements, fr.beta0, s.pe, s.pxi, s.pz, self.pfx, self.pfy, f)
        return f

    def check_substeps(self, dt: float) -> None:
        """Refuse (InputError, one line) a structure whose critical step would need more than MAX_SUBSTEPS
        substeps in the first SPH step ``dt``: a case that cannot run, named by its keys."""
        ns = math.ceil(dt / self.dt_sub_max - 1e-12)
        if ns > MAX_SUBSTEPS:
            raise InputError(f"the structure's critical step {self.crit:.3g} s needs {ns:,} substeps in an SPH step "
                             f"of {dt:.3g} s, more than {MAX_SUBSTEPS:,}: structure.youngs_modulus, "
                             f"structure.density or structure.element_length make it too stiff or too light "
                             f"for numerics.dx")

    # --- the Body interface -----------------------------------------------------------------------------
    def start(self, force: np.ndarray) -> None:
        self.f_water = self._water_loads()
        self.cd.set_reaction(self.f_water)
        self._kinematics()

    def begin_step(self, t: float, dt: float) -> None:
        self.u_step0 = self.u.copy()  # (used within the step only)
        self.cd.kick(dt, self.f_water)
        ns = int(math.ceil(dt / self.dt_sub_max - 1e-12))
        if ns > MAX_SUBSTEPS:
            raise SimulationError(f"t = {t:.6g} s: the structure needs {ns} substeps in one SPH step of "
                                  f"{dt:.3g} s (critical step {self.crit:.3g} s): its step collapsed")
        self.substeps[0] = min(self.substeps[0], ns)
        self.substeps[1] = max(self.substeps[1], ns)
        h = dt / ns
        weight = self.f_grav
        for k in range(ns):
            self.cd.step(t + k * h, h, lambda _t, _u: weight, self.f_water)
        x_old, y_old = self.px.copy(), self.py.copy()
        d0, d1 = self.motion.displacement(t), self.motion.displacement(t + dt)
        self.disp += (d1[0] - d0[0], d1[1] - d0[1])
        self.vel[:] = self.motion.velocity(t + 0.5 * dt)
        self.acc[:] = self.motion.acceleration(t + dt)
        self._kinematics()
        np.subtract(self.px, x_old, out=self.pdx)
        np.subtract(self.py, y_old, out=self.pdy)

    def end_step(self, t: float, dt: float, force: np.ndarray) -> None:
        f_new = self._water_loads()
        self.cd.kick(dt, f_new)
        # on the held dofs the supports carry the water's load (their reaction takes it out again)
        du = self.u - self.u_step0
        c = self.cd.cons
        self.w[W_KICKS] += 0.5 * float(np.dot(self.f_water[c] + f_new[c], du[c]))
        self.f_water = f_new
        self.vel[:] = self.motion.velocity(t)
        self._kinematics()

    def max_speed(self) -> float:
        return float(np.sqrt(np.max(self.pvx * self.pvx + self.pvy * self.pvy))) if self.n else 0.0

    # --- diagnostics ------------------------------------------------------------------------------------
    def momentum(self) -> np.ndarray:
        """Linear momentum of the strip [kg m/s per m span] (lumped masses)."""
        return np.array([np.dot(self.mass[0::3], self.v[0::3]), np.dot(self.mass[1::3], self.v[1::3])])

    def energies(self) -> dict[str, float]:
        """The strip's energy account [J/m]: kinetic, strain (recoverable), dissipated by damage, and the
        works of its weight, damping, the water and the supports since t = 0."""
        el = float(self.elem["e_el"].sum())
        w_int, w_g, w_d, w_w, w_s = (float(x) for x in self.w)
        return {"kinetic": self.cd.kinetic(), "strain": el,
                "damage": w_int - el, "work_weight": w_g, "work_damping": w_d, "work_water": w_w,
                "work_supports": w_s}

    def node_displacement(self, vertex: int) -> np.ndarray:
        """(u_x, u_y) [m] of a vertex of the mid-line, relative to the supports' rigid motion."""
        nd = int(self.strip.vertex_node[vertex % len(self.strip.vertex_node)])
        return self.u[3 * nd:3 * nd + 2] - self.disp

    def node_rotation(self, vertex: int) -> float:
        """Rotation [rad, counter-clockwise] of a vertex of the mid-line's section (the supports do not
        rotate). With it, a point of the end face at offset o from the mid-line moves by
        u + (R(theta) - I) o: the gate's corner, which some studies track instead of the mid-line."""
        nd = int(self.strip.vertex_node[vertex % len(self.strip.vertex_node)])
        return float(self.u[3 * nd + 2])

    def deflection_mid(self) -> float:
        """Deflection [m] of the node nearest the middle of the mid-line's first segment (for a flaperon:
        of its lower skin), normal to that segment (along its left normal), relative to the supports' rigid
        motion: the mid-panel deflection."""
        a, b = self.strip.line[0], self.strip.line[1]
        mid = int(np.argmin(np.hypot(*(self.frame.nodes - 0.5 * (a + b)).T)))
        n = np.array([a[1] - b[1], b[0] - a[0]]) / np.hypot(*(b - a))
        return float(np.dot(self.u[3 * mid:3 * mid + 2] - self.disp, n))

    def health(self, where: str) -> None:
        """Raise SimulationError naming the node or element and the quantity on a structure blow-up."""
        bad = ~np.isfinite(self.u) | ~np.isfinite(self.v)
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            name = ("u_x", "u_y", "theta")[k % 3]
            raise SimulationError(f"{where}: structure blew up: non-finite {name} (displacement or velocity) "
                                  f"at node {k // 3}, {int(np.count_nonzero(bad))} dofs affected")
        fr = self.frame
        x = fr.current_positions(self.u)
        d = x[fr.elements[:, 1]] - x[fr.elements[:, 0]]
        stretch = np.hypot(d[:, 0], d[:, 1]) / fr.l0
        bad = (self.elem["eroded"] < 0.5) & (stretch < MIN_STRETCH)
        if np.any(bad):
            e = int(np.flatnonzero(bad)[0])
            raise SimulationError(f"{where}: structure element {e} collapsed: length {stretch[e]:.3g} x its "
                                  f"initial length, below {MIN_STRETCH:g} ({int(np.count_nonzero(bad))} elements)")

    # --- a composite section: ply failure, the fastener line, damage along the chord --------------------
    def _te_fastener_elements(self, parts: tuple[int, ...] = (0,)) -> np.ndarray:
        """Elements of the skins ``parts`` (0 lower, 1 upper) on the trailing-edge spar fastener line."""
        sec = self.strip.section
        xs, zone = sec.params.te_spar_x, sec.options.fastener_zone
        return np.flatnonzero(np.isin(sec.part_of_element, parts) & (np.abs(sec.chord_x - xs) <= zone))

    def section_row(self, criterion: str) -> tuple[float, float, float, int]:
        """Largest ply failure index, largest notch-root fibre stress sigma_1 and largest sigma_x [Pa] in the
        lower skin at the trailing-edge spar fastener line, and the count of eroded elements."""
        from ditchsim.structure.run_section import element_failure

        pts = self.elem["points"]
        idx, _ = element_failure(self.strip.section, pts, criterion, with_mode=False)
        te = self._te_fastener_elements()
        ok = self._valid_points()[te]
        return (float(idx.max()), float(np.where(ok, pts[te, :, 0], -np.inf).max()),
                float(np.where(ok, pts[te, :, 7], -np.inf).max()), int(np.count_nonzero(self.elem["eroded"] > 0.5)))

    def _valid_points(self) -> np.ndarray:
        """(n_el, n_points_max) mask of the integration points each element's section really has."""
        fr = self.frame
        return np.arange(fr.n_points_max)[None, :] < fr.pn[fr.element_section][:, None]

    def first_failure(self, criterion: str, t: float, depth: float) -> dict | None:
        """Where the first ply failed (site, ply, mode), with ``t`` and ``depth``, or None while none has."""
        from ditchsim.structure.run_section import element_failure
        from ditchsim.structure.section import PARTS

        sec = self.strip.section
        pts = self.elem["points"]
        idx, mode = element_failure(sec, pts, criterion)
        if idx.max() < 1.0:
            return None
        fr = self.frame
        e, p = (int(k) for k in np.unravel_index(int(np.argmax(idx)), idx.shape))
        k = int(fr.pply[fr.element_section[e], p])
        ply = fr.sections[fr.element_section[e]].plies[k]
        return {"time [s]": float(t), "depth [m]": float(depth), "element": e,
                "part": PARTS[sec.part_of_element[e]], "chord_x [m]": float(sec.chord_x[e]), "ply": k,
                "ply_angle [deg]": float(ply.angle_deg), "z [m]": float(fr.pz[fr.element_section[e], p]),
                "mode": str(mode[e, p]), "index": float(idx[e, p]),
                "at_fastener": bool(e in set(sec.fastener_elements.tolist())),
                "at_te_spar_fastener_line": bool(e in set(self._te_fastener_elements((0, 1)).tolist()))}

    def chord_rows(self, criterion: str) -> list[tuple]:
        """One row per element: chord position, part, failure index and mode, extreme ply stresses, damage
        (d1, d2, d12: the largest over its points) and erosion."""
        from ditchsim.structure.run_section import element_failure
        from ditchsim.structure.section import PARTS

        sec = self.strip.section
        pts = self.elem["points"]
        idx, mode = element_failure(sec, pts, criterion)
        ok = self._valid_points()
        best = np.where(ok, idx, -np.inf).argmax(axis=1)
        d = np.where(ok[:, :, None], pts[:, :, 3:6], -np.inf).max(axis=1)
        s1_max = np.where(ok, pts[:, :, 0], -np.inf).max(axis=1)
        s1_min = np.where(ok, pts[:, :, 0], np.inf).min(axis=1)
        # the element and its erosion flag as words: integers in the CSV, not repr(float)
        return [(str(e), PARTS[sec.part_of_element[e]], float(sec.chord_x[e]), float(idx[e, best[e]]),
                 str(mode[e, best[e]]), float(s1_max[e]), float(s1_min[e]), float(d[e, 0]), float(d[e, 1]),
                 float(d[e, 2]), str(int(self.elem["eroded"][e] > 0.5))) for e in range(len(idx))]

    # --- checkpoints ------------------------------------------------------------------------------------
    def _parts(self) -> list[np.ndarray]:
        e = self.elem
        cd = self.cd
        return [self.disp, self.vel, self.acc, cd.u, cd.v, cd.a, cd.f_int, self.f_water,
                e["hist"].ravel(), e["eroded"], e["e_el"], e["points"].ravel(), cd.w, self.substeps,
                cd.v_rigid, cd.reaction]

    def state(self) -> np.ndarray:
        return np.concatenate([np.asarray(p, dtype=np.float64).ravel() for p in self._parts()])

    def restore(self, b: np.ndarray) -> None:
        b = np.asarray(b, dtype=np.float64)
        parts = self._parts()
        need = sum(p.size for p in parts)
        if b.size != need:
            raise SimulationError(f"checkpoint body state has {b.size} numbers, the strip needs {need}: "
                                  "it belongs to another case")
        o = 0
        for p in parts:
            p.reshape(-1)[:] = b[o:o + p.size]
            o += p.size
        self._kinematics()
