"""Initial particle layout of a case: the water lattice, the tank walls and the body's dummy particles.

Axes (x forward, y up): calm water surface at y = 0, water below down to the bottom at y = -water.depth.
The body is placed with its lowest point at y = -body.start_depth (a wedge's keel, a plate's trailing edge
at x = 0; a polygon keeps its x). The tank, when 'auto', is sized from the body travel to the final depth:
it spans the body's horizontal extent at the start and at the end of the run (forward speed x duration),
plus a margin of max(half the body width, 2 x final depth, 20 dx) ahead and behind. Walls (bottom, left,
right; open top) and rigid bodies get n = ceil(2h/dx) layers of dummy particles, enough to fill the kernel
support; baffles (fixed walls inside the tank) and flexible strips (:mod:`ditchsim.coupling.strip`) are
filled through on the particle lattice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ditchsim.bodies.geometry import Polygon, body_particles, flat_plate, wedge
from ditchsim.bodies.motion import FreeDrop, PrescribedMotion, TableMotion, motion_from_case
from ditchsim.coupling.strip import Strip, flaperon_outline, strip_outline
from ditchsim.errors import InputError

# The solver's own arrays (Simulation.nbytes): float64 x, y, vx, vy, rho, p, ax, ay and drho (max |mu_ij| shares
# drho's row, the sort's scratch row and shifting's displacements the accelerations': each is dead while the
# other lives); int8 kind, int32 id, int32 cell x2 and order; int32 cell starts (per cell, not counted here); and
# the 2D neighbour list (pair_list_bytes, not counted here). Not what a run needs: see below.
BYTES_PER_PARTICLE = 8 * 9 + 1 + 4 + 4 * 3
# What the memory check counts (Simulation.estimate_memory): the peak resident memory of a run, measured.
# A run's peak is its arrays plus a VTU snapshot. A snapshot holds the inverse of the sort's permutation (4
# bytes/particle) and, one piece of io.vtu.PIECE_PARTICLES particles at a time, the piece's fields and meshio
# encoding them (about 3 MB, in the base); a checkpoint writes views of the state; building the case puts the
# lattice blocks straight into the state's rows and stays below the arrays.
# Measured 2026-12-21 by benchmarks/bench_memory.py on the project's 2-core x86_64 machine (23.5 GiB, Python
# 3.11.7, NumPy + Numba 0.68.1, omp layer), `ditchsim run --max-steps` (initial snapshot and checkpoints
# included): wedge30 at dx = 0.0025, 0.0018, 0.0012 m (100,968 / 192,325 / 427,348 particles) peaked at 268.5 /
# 318.2 / 445.7 MB: growth 544.4 and 542.4 bytes/particle, of which the 2D neighbour list (numerics.neighbour_list,
# on by default) is 448 at its exact size (pair_list_bytes, counted on top): 94-96 for the rest (base 213.7 MB);
# the smaller wedge of tests/sph/test_memory.py, 30,753 -> 117,622 particles, grew by 550.2 (102.2 for the rest).
# With the candidates kept across steps (numerics.neighbour_skin 0.2, 2026-12-21: pair_list_bytes 688 in all) the
# same three runs peaked at 296.6 / 367.1 / 551.5 MB, growth 771.7 and 784.9 bytes/particle: 84-97 for the rest.
# The rest was 211-216 before the snapshots went in pieces and the dead rows were shared (2026-12-20), 235-243
# before the in-place sort and 331-344 before the single-precision snapshots. The check counts 110 (~8 % over
# 102) over a 280 MB base; tests/sph/test_memory.py keeps the per-particle figures above a new measurement.
PEAK_BYTES_PER_PARTICLE = 110
PEAK_BASE_BYTES = 280_000_000
# 3D (case.dimension = 3: a third row of positions, velocities and accelerations; 115-117 bytes/particle of
# solver arrays with the cell list). Measured 2026-12-21 on the same machine by benchmarks/bench_memory.py
# --set case.dimension=3 (`ditchsim run`, 3 steps): hydrostatic with z walls (tank.span 0.3) at 108,863 / 289,017
# particles grew by 119.2 bytes/particle (base 212.9 MB), the dam break between symmetry planes (tank.span 0.2)
# at 146,048 / 288,426 / 718,796 by 118.9 and 128.8 (base 211.9 MB); the smaller hydrostatic tank of
# tests/sph/test_memory.py, 37,188 -> 254,226 particles, by 123.7-126.2 (to 108,863: 124-149, too few particles
# for the 1-2 MB the peak moves by). Before the pieces and the shared rows 221 and 243, before the in-place sort
# 249.5 and 275.4, before the single-precision snapshots 330 and 355. The check counts 145 (~13 % over the
# largest of the large runs).
PEAK_BYTES_PER_PARTICLE_3D = 145


def peak_memory_bytes(n: int, n_cells: int, dim: int = 2, pair_bytes: int = 0) -> int:
    """The memory check's figure [bytes] for n particles on a grid of n_cells cells: the measured peak of a
    run (PEAK_BASE_BYTES + PEAK_BYTES_PER_PARTICLE(_3D) per particle), plus the 2D neighbour list's
    ``pair_bytes`` per particle (:func:`pair_list_bytes`) and the cell starts (int32), which grow with the domain
    rather than the water. Particle shifting adds nothing: its displacements use the accelerations' rows."""
    per = (PEAK_BYTES_PER_PARTICLE_3D if dim == 3 else PEAK_BYTES_PER_PARTICLE) + pair_bytes
    return int(PEAK_BASE_BYTES + n * per + 4 * (n_cells + 1))


def pair_list_bytes(case) -> int:
    """Bytes per particle of the 2D neighbour list at its initial rows (``numerics.neighbour_list``; 0 in 3D or
    without it), with the candidates kept across steps when it has a skin (``numerics.neighbour_skin``):
    :meth:`ditchsim.sph.neighbours.PairList.bytes_per_particle` and
    :meth:`ditchsim.sph.neighbours.SkinList.bytes_per_particle`, exact, so not part of the measured figure above."""
    from ditchsim.cases import neighbour_skin
    from ditchsim.sph.neighbours import PairList, SkinList

    if int(case.case.dimension) == 3 or not case.numerics.neighbour_list:
        return 0
    h_dx = float(case.numerics.h_over_dx)
    skin = neighbour_skin(case)
    cand = SkinList.bytes_per_particle(SkinList.initial_capacity(h_dx, skin), 2) if skin > 0.0 else 0
    return PairList.bytes_per_particle(PairList.initial_capacity(h_dx)) + cand


# Particle ids, cell indices and sort orders are int32: no case may need more particles, more neighbour cells
# or more particle spacings along one length than an int32 can number. plan_layout refuses such a length (and
# any that overflows to inf or nan) with an InputError naming the key, so that the memory check that follows
# it never meets an overflow; check_counts refuses the totals just before the particles are allocated.
MAX_COUNT = 2**31 - 1


@dataclass(frozen=True)
class Layout:
    """Where everything goes, computed from the case without allocating particles."""

    dx: float
    h: float
    n_layers: int
    tank_x0: float
    tank_x1: float
    bottom: float
    top: float
    column_x1: float
    body: Polygon | None
    t_end: float
    final_depth: float
    domain: tuple[float, float, float, float]
    strip: Strip | None = None  # the flexible strip of body.shape = 'strip' (body is its outline)
    baffles: tuple[tuple[float, float, float, float], ...] = ()  # fixed walls inside the tank [m]
    # 3D (case.dimension = 3): the 2D layout above is the x-y section, extruded along z between z walls at
    # z = 0 and z = span; the body occupies body_z = (z0, z1) of it (the whole span with body.span unset)
    dim: int = 2
    span: float = 0.0
    body_z: tuple[float, float] = (0.0, 0.0)
    z_symmetry: tuple[bool, bool] = (False, False)  # free-slip mirror planes at z = 0, z = span (else walls)
    mesh: object | None = None  # a body.shape = 'mesh' surface (trimesh), placed; body is its section's hull

    @property
    def symmetry_flags(self) -> int:
        """The kernels' flags of the symmetry planes: 1 at z = 0, 2 at z = span (neighbours.image_planes)."""
        return int(self.z_symmetry[0]) + 2 * int(self.z_symmetry[1])

    @property
    def z_range(self) -> tuple[float, float]:
        """The z extent of the 3D domain: the tank's span and its z walls, with a spare cell [m]."""
        pad = (self.n_layers + 1) * self.dx
        return (-pad, self.span + pad)

    @property
    def nz(self) -> int:
        """Lattice cells across the tank's span (3D); 1 in 2D."""
        return max(int(round(self.span / self.dx)), 1) if self.dim == 3 else 1

    @property
    def nz_body(self) -> int:
        """Lattice slices across the body's span (3D plate or wedge); 1 in 2D."""
        return max(int(round(self.body_span / self.dx)), 1) if self.dim == 3 else 1

    @property
    def body_span(self) -> float:
        """The body's extent along z [m] (3D); 1 m in 2D, where forces are per metre of span."""
        return self.body_z[1] - self.body_z[0] if self.dim == 3 else 1.0

    @property
    def tank_width(self) -> float:
        return self.tank_x1 - self.tank_x0

    @property
    def tank_height(self) -> float:
        return self.top - self.bottom


def body_outline(body_section) -> Polygon | None:
    """The body polygon in its own frame (lowest point at y = 0), or None for shape 'none'."""
    shape = body_section.shape
    if shape == "none":
        return None
    if shape == "wedge":
        poly = wedge(math.radians(body_section.deadrise_deg), float(body_section.half_width))
    elif shape == "plate":
        poly = flat_plate(float(body_section.length), float(body_section.thickness),
                          math.radians(body_section.alpha_deg))
    elif shape == "polygon":
        poly = Polygon.from_points(body_section.points)
    elif shape == "strip":
        poly = strip_outline(np.asarray(body_section.line, dtype=float), float(body_section.thickness))
    elif shape == "flaperon":
        raise InputError("body.shape = 'flaperon' needs its [structure]: use layout.flaperon_outline")
    else:
        raise InputError(f"body.shape = {shape!r} is not one of wedge, plate, polygon, strip, none")
    low = poly.lowest_point()
    return poly.translated(0.0, -low[1])


def run_duration(case, motion) -> float:
    """Simulated time [s] of the run (exact for prescribed motion, an upper estimate for a free drop)."""
    r = case.run
    if r.until_time is not None:
        return float(r.until_time)
    travel = float(r.until_depth) - float(case.body.start_depth)
    if travel <= 0.0:
        raise InputError(f"run.until_depth = {r.until_depth} m must exceed body.start_depth = "
                         f"{case.body.start_depth} m")
    if isinstance(motion, PrescribedMotion | FreeDrop):
        if motion.vy <= 0.0:
            raise InputError(f"motion.vy = {motion.vy} m/s: a body that does not move down never reaches "
                             f"run.until_depth = {r.until_depth} m (use run.until_time)")
        return travel / motion.vy * (2.0 if isinstance(motion, FreeDrop) else 1.0)
    assert isinstance(motion, TableMotion)
    tt = motion.table[:, 0]
    t_hi = tt[-1]
    vy_last = motion.table[-1, 2]
    if -motion.displacement(t_hi)[1] < travel:
        if vy_last <= 0.0:
            raise InputError(f"motion.table never reaches run.until_depth = {r.until_depth} m")
        t_hi = t_hi + (travel + motion.displacement(t_hi)[1]) / vy_last
    t_lo = 0.0
    for _ in range(60):  # bisection on the monotone depth(t)
        tm = 0.5 * (t_lo + t_hi)
        if -motion.displacement(tm)[1] < travel:
            t_lo = tm
        else:
            t_hi = tm
    return t_hi


def _check_span(what: str, length: float, dx: float) -> None:
    """Refuse a length that spans more than MAX_COUNT particle spacings, or is not finite.

    ``what`` names the key(s) and value(s) the length comes from, e.g. ``"tank.width = 1e+308 m"``.
    """
    n = length / dx
    if math.isfinite(n) and 0.0 <= n <= MAX_COUNT:
        return
    coarsest = length / MAX_COUNT  # the dx that would do, when the schema allows it (dx <= 1 m)
    alt = f", or numerics.dx >= {coarsest:.3g} m" if math.isfinite(coarsest) and coarsest <= 1.0 else ""
    raise InputError(f"{what} spans {n:.3g} particle spacings at numerics.dx = {dx!r} m, more than the "
                     f"{MAX_COUNT:,} the solver can number (int32); allowed: at most {MAX_COUNT * dx:.4g} m at "
                     f"this dx{alt}")


def body_keys(body) -> str:
    """The keys that size the body, with their values (for messages)."""
    if body.shape == "wedge":
        return f"body.half_width = {body.half_width!r} m, body.deadrise_deg = {body.deadrise_deg!r} deg"
    if body.shape == "plate":
        return f"body.length = {body.length!r} m, body.thickness = {body.thickness!r} m"
    if body.shape == "strip":
        return "body.line = " + " ".join(repr(list(p)) for p in (body.line or []))[:80]
    if body.shape == "flaperon":
        return f"body.alpha_deg = {body.alpha_deg!r} deg"
    if body.shape == "mesh":
        return f"body.file = {body.file!r}"
    return "body.points = " + " ".join(repr(list(p)) for p in (body.points or []))[:80]


def empty_body(body, dx: float) -> str:
    """The refusal of a body that holds no particle at the spacing ``dx`` [m] (the solver's build and a sweep's
    preflight say it alike)."""
    return f"{body_keys(body)}: the body holds no particle at numerics.dx = {dx:g} m (it is smaller than the spacing)"


def _stop_text(case) -> str:
    """How the run's duration is decided (for messages)."""
    r, m = case.run, case.motion
    if r.until_time is not None:
        return f"run.until_time = {r.until_time!r} s"
    speed = "motion.table" if m.kind == "table" else f"motion.vy = {m.vy!r} m/s"
    return f"run.until_depth = {r.until_depth!r} m at {speed}"


def plan_layout(case) -> Layout:
    """Tank, water and body placement for ``case`` (no particles allocated).

    Raises InputError (naming the key) for a length that spans more particle spacings than the solver can
    number (MAX_COUNT) or overflows to inf or nan: part of the size check of ``ditchsim run``, before the
    memory check (Simulation.estimate_memory) and before anything is allocated.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow shows as inf / nan, refused below
        return _plan_layout(case)


def check_counts(lay: Layout) -> None:
    """Refuse (InputError naming numerics.dx) a layout with more particles or neighbour cells than int32 ids
    can number. Called before the particles are allocated, after the memory check (which refuses such a case
    first on any machine with less than about 0.7 TB of memory)."""
    n_fluid, n_wall, n_body = count_particles(lay)
    n = n_fluid + n_wall + n_body
    root = 1.0 / lay.dim  # counts grow as 1 / dx^dim
    span = f" x {lay.span:.4g} m" if lay.dim == 3 else ""
    if n > MAX_COUNT:
        raise InputError(f"numerics.dx = {lay.dx!r} m needs {n:.3g} particles (fluid {n_fluid:.3g}, wall "
                         f"{n_wall:.3g}, body {n_body:.3g}) in a {lay.tank_width:.4g} m x {lay.tank_height:.4g} m"
                         f"{span} tank, more than the {MAX_COUNT:,} the solver can number (int32); allowed: "
                         f"numerics.dx >= {lay.dx * (n / MAX_COUNT) ** root:.3g} m, or a smaller tank or body")
    d = lay.domain
    cells = count_cells(lay)
    if cells > MAX_COUNT:
        raise InputError(f"numerics.dx = {lay.dx!r} m needs {cells:.3g} neighbour cells of side h = "
                         f"{lay.h:.3g} m over the {d[2] - d[0]:.4g} m x {d[3] - d[1]:.4g} m{span} domain, more than "
                         f"the {MAX_COUNT:,} the solver can number (int32); allowed: numerics.dx >= "
                         f"{lay.dx * (cells / MAX_COUNT) ** root:.3g} m, or a smaller tank or body")


def _plan_layout(case) -> Layout:
    num = case.numerics
    dx = float(num.dx)
    h = float(num.h_over_dx) * dx
    n_layers = int(math.ceil(2.0 * h / dx - 1e-9))
    depth = float(case.water.depth)
    _check_span(f"water.depth = {case.water.depth!r} m", depth, dx)
    mesh = None
    if case.body.shape == "mesh":  # a closed surface (bodies.mesh): its section is its x-y projection's hull
        from ditchsim.bodies import mesh as meshes

        mesh = meshes.load(case.body.file, case.body.scale or 1.0)
        poly = meshes.section(mesh)
    else:
        poly = flaperon_outline(case) if case.body.shape == "flaperon" else body_outline(case.body)
    if case.body.shape in ("flaperon", "mesh"):
        low = float(poly.lowest_point()[1])
        poly = poly.translated(0.0, -low)
        if mesh is not None:
            mesh.apply_translation([0.0, -low - float(case.body.start_depth), 0.0])
    motion = motion_from_case(case.motion)
    start_depth = float(case.body.start_depth)
    t_end = run_duration(case, motion) if poly is not None else float(case.run.until_time or 0.0)
    if not math.isfinite(t_end):
        raise InputError(f"{_stop_text(case)} makes a run of {t_end} s; allowed: a finite duration "
                         f"(a larger downward speed or a finite run.until_time)")
    if poly is not None:
        poly = poly.translated(0.0, -start_depth)
        if isinstance(motion, TableMotion):
            sx = float(np.max(motion.table[:, 1])) * t_end
            final_depth = start_depth - motion.displacement(t_end)[1]
        else:
            sx = motion.vx * t_end
            final_depth = start_depth + motion.vy * t_end
        if case.run.until_depth is not None:
            final_depth = float(case.run.until_depth)
        bx0, by0, bx1, by1 = poly.bbox()
        shape = f"the {case.body.shape} of {body_keys(case.body)}"
        _check_span(f"{shape} ({bx1 - bx0:.3g} m wide)", bx1 - bx0, dx)
        _check_span(f"{shape} ({by1 - by0:.3g} m high)", by1 - by0, dx)
        speed = "motion.table" if isinstance(motion, TableMotion) else f"motion.vx = {case.motion.vx!r} m/s"
        _check_span(f"the forward travel ({sx:.3g} m) of {speed} over the {t_end:.3g} s run "
                    f"({_stop_text(case)})", sx, dx)
        clear = case.tank.clearance
        if clear != "auto":
            _check_span(f"tank.clearance = {clear!r} m", float(clear), dx)
        margin = max(0.5 * (bx1 - bx0), 2.0 * final_depth, 20.0 * dx) if clear == "auto" else float(clear)
        # a body that travels forward pushes water and its spray jet ahead: one more body length of water
        # there keeps the end wall from confining the flow under the body (the pile-up raised the force)
        ahead = margin + ((bx1 - bx0) if sx > 0.0 else 0.0)
        lo, hi = bx0 - margin, bx1 + sx + ahead
        standing = case.body.shape == "strip" and motion.max_speed() == 0.0  # a gate or wall on the bottom
        if not standing and not final_depth < depth - 4 * dx:
            if case.run.until_depth is None:
                raise InputError(f"{_stop_text(case)} takes the body to {final_depth:.4g} m depth, which leaves "
                                 f"no water under it: water.depth = {depth:g} m must exceed it by at least 4 dx "
                                 f"(allowed: a shorter run.until_time)")
            raise InputError(f"run.until_depth = {final_depth:g} m leaves no water under the body: "
                             f"water.depth = {depth:g} m must exceed it by at least 4 dx")
        body_top = by1
    else:
        sx, final_depth = 0.0, 0.0
        lo, hi = 0.0, 4.0 * depth
        body_top = 0.0
    if case.tank.width == "auto":
        x0, width = lo, hi - lo
        _check_span(f"tank.width = 'auto' ({width:.3g} m: the body's extent, its forward travel and the "
                    f"clearance each side)", width, dx)
    else:
        width = float(case.tank.width)
        _check_span(f"tank.width = {case.tank.width!r} m", width, dx)
        x0 = 0.0 if poly is None else 0.5 * (lo + hi) - 0.5 * width
    if case.tank.left is not None:
        x0 = float(case.tank.left)
    nx = max(int(round(width / dx)), 1)
    x1 = x0 + nx * dx
    bottom = -depth
    if case.tank.height == "auto":
        top = max(0.5 * depth, body_top + 2.0 * h)
    else:
        _check_span(f"tank.height = {case.tank.height!r} m", float(case.tank.height), dx)
        top = bottom + float(case.tank.height)
    cw = case.water.column_width
    if cw != "full":
        _check_span(f"water.column_width = {cw!r} m", float(cw), dx)
    column_x1 = x1 if cw == "full" else x0 + max(int(round(float(cw) / dx)), 1) * dx
    if column_x1 > x1 + 1e-12:
        raise InputError(f"water.column_width = {cw} m exceeds the tank width {x1 - x0:g} m")
    pad = (n_layers + 1) * dx
    domain = (x0 - pad, bottom - pad, x1 + pad, max(top, body_top + 2.0 * h) + pad)
    strip = None
    if poly is not None and case.body.shape == "strip":
        from ditchsim.coupling.strip import strip_from_case

        # the mid-line moves as its outline did (lowest point to y = -start_depth)
        raw = strip_outline(np.asarray(case.body.line, dtype=float), float(case.body.thickness))
        strip = strip_from_case(case, float(poly.vertices[0, 1] - raw.vertices[0, 1]))
    elif poly is not None and case.body.shape == "flaperon" and case.case.dimension == 2:  # 3D: rigid
        from ditchsim.coupling.strip import flaperon_strip

        strip = flaperon_strip(case, float(poly.vertices[0, 1] - flaperon_outline(case).vertices[0, 1]))
    baffles = tuple(tuple(float(c) for c in b) for b in (case.tank.baffles or ()))
    tol = 1e-9 * max(1.0, abs(x0), abs(x1), abs(bottom))
    where = f"the tank (x from {x0:.4g} to {x1:.4g} m, y from {bottom:.4g} m up)"
    for k, b in enumerate(baffles):
        _check_span(f"tank.baffles[{k}] = {list(b)} m", max(b[2] - b[0], b[3] - b[1]), dx)
        if b[0] < x0 - tol or b[2] > x1 + tol or b[1] < bottom - tol:
            raise InputError(f"tank.baffles[{k}] = {list(b)} m lies outside {where}; allowed: inside it")
    if poly is not None:  # the body as it starts (an 'auto' tank holds its travel too)
        bx0, by0, bx1, _ = poly.bbox()
        if bx0 < x0 - tol or bx1 > x1 + tol or by0 < bottom - tol:
            raise InputError(f"{shape} (x from {bx0:.4g} to {bx1:.4g} m, lowest y {by0:.4g} m) lies outside {where}; "
                             f"allowed: inside it (tank.left, tank.width, water.depth)")
    lay = Layout(dx, h, n_layers, x0, x1, bottom, top, column_x1, poly, t_end, final_depth, domain, strip,
                 baffles)
    if case.case.dimension == 3:
        lay = _extruded(case, lay, margin if poly is not None else 0.0, mesh)
    return lay


def _extruded(case, lay: Layout, margin: float, mesh=None) -> Layout:
    """The 3D layout: the 2D section ``lay`` with its span along z (tank.span, body.span; module docstring);
    a ``mesh`` body (bodies.mesh) spans its own z extent and is moved to its place along z here."""
    from dataclasses import replace

    dx = lay.dx
    sym = (case.tank.z_low == "symmetry", case.tank.z_high == "symmetry")
    bspan = None if case.body.span == "full" else case.body.span  # None: the whole span of the tank
    if mesh is not None:
        bspan = float(mesh.bounds[1][2] - mesh.bounds[0][2])
    elif case.body.span is None and case.body.shape == "flaperon":  # its own; the half against a symmetry plane
        from ditchsim.coupling.strip import flaperon_parts

        bspan = flaperon_parts(case, mesh_rule=False)[0].span * (0.5 if any(sym) else 1.0)
    if case.tank.span is not None:
        span = float(case.tank.span)
        _check_span(f"tank.span = {case.tank.span!r} m", span, dx)
    elif lay.body is not None and bspan is not None:
        span = float(bspan) + (2 - sum(sym)) * margin  # the clearance beyond each end that is a wall
        _check_span(f"tank.span = 'auto' ({span:.3g} m: body.span and the clearance each side)", span, dx)
    else:
        span = 20.0 * dx
    nz = max(int(round(span / dx)), 1)
    span = nz * dx
    if lay.body is None or bspan is None or mesh is not None:
        body_z = (0.0, span)
    else:
        _check_span(f"body.span = {bspan!r} m", float(bspan), dx)
        nzb = max(int(round(float(bspan) / dx)), 1)
        if nzb > nz:
            raise InputError(f"body.span = {bspan!r} m does not fit the tank's span {span:g} m (tank.span); allowed: "
                             f"body.span <= tank.span, or 'full'")
        # against a symmetry plane (the half of a symmetric body), else centred between the walls
        k0 = 0 if sym[0] else (nz - nzb if sym[1] else (nz - nzb) // 2)
        body_z = (k0 * dx, (k0 + nzb) * dx)
    if mesh is not None:  # its own extent, not the lattice's: against a symmetry plane, or centred
        lo, hi = float(mesh.bounds[0][2]), float(mesh.bounds[1][2])
        if hi - lo > span * (1 + 1e-9):
            raise InputError(f"body.file = {case.body.file!r}: the body ({hi - lo:.4g} m along z) does not fit the "
                             f"tank's span {span:g} m (tank.span); allowed: a body inside the tank")
        z0 = 0.0 if sym[0] else (span - (hi - lo) if sym[1] else 0.5 * (span - (hi - lo)))
        mesh.apply_translation([0.0, 0.0, z0 - lo])
        body_z = (z0, z0 + hi - lo)
    return replace(lay, dim=3, span=span, body_z=body_z, z_symmetry=sym, mesh=mesh)


def count_cells(lay: Layout) -> int:
    """Neighbour cells (side h, plus a ring) over the layout's domain, from the layout alone."""
    d = lay.domain
    n = (math.ceil((d[2] - d[0]) / lay.h) + 2) * (math.ceil((d[3] - d[1]) / lay.h) + 2)
    if lay.dim == 3:
        z0, z1 = lay.z_range
        n *= math.ceil((z1 - z0) / lay.h) + 2
    return n


def count_particles(lay: Layout) -> tuple[int, int, int]:
    """(n_fluid, n_wall, n_body) estimated from the layout alone (for memory checks)."""
    dx, nl = lay.dx, lay.n_layers
    nxf = int(round((lay.column_x1 - lay.tank_x0) / dx))
    ny = int(round(-lay.bottom / dx))
    nx = int(round(lay.tank_width / dx))
    nyt = int(round(lay.tank_height / dx))
    n_wall = nl * (nx + 2 * nl) + 2 * nl * nyt
    n_wall += sum((i1 - i0) * (j1 - j0) for i0, i1, j0, j1 in (_baffle_cells(lay, b) for b in lay.baffles))
    n_body = 0
    if lay.strip is not None:
        n_body = lay.strip.n_particles
    elif lay.mesh is not None:  # a shell n_layers deep under the surface: at most area / dx^2 per layer
        n_body = int(float(lay.mesh.area) / (dx * dx) * nl) + 1
    elif lay.body is not None:
        a, b = lay.body.edges
        perim = float(np.sum(np.hypot(*(b - a).T)))
        n_body = int(perim / dx * nl) + 1
    if lay.dim == 3:  # the section on every z slice, and the z walls (not at a symmetry plane) over its section
        nz = lay.nz
        nzb = 1 if lay.mesh is not None else lay.nz_body  # the mesh's count is already its whole shell
        n_zw = 2 - sum(lay.z_symmetry)
        return nxf * ny * nz, n_wall * nz + n_zw * nl * (nx + 2 * nl) * (nyt + nl), n_body * nzb
    return nxf * ny, n_wall, n_body


def _baffle_cells(lay: Layout, rect: tuple[float, float, float, float]) -> tuple[int, int, int, int]:
    """Index ranges [i0, i1) x [j0, j1) of the tank lattice cells whose centres lie in a baffle rectangle."""
    dx = lay.dx
    x0, y0, x1, y1 = rect
    i0 = math.ceil((x0 - lay.tank_x0) / dx - 0.5 - 1e-9)
    i1 = math.floor((x1 - lay.tank_x0) / dx - 0.5 + 1e-9) + 1
    j0 = math.ceil((y0 - lay.bottom) / dx - 0.5 - 1e-9)
    j1 = math.floor((y1 - lay.bottom) / dx - 0.5 + 1e-9) + 1
    return i0, max(i1, i0), j0, max(j1, j0)


def baffle_particles(lay: Layout) -> np.ndarray:
    """Wall particles (n, 2) filling the baffles on the tank's lattice (the cell centres inside each)."""
    out = [np.zeros((0, 2))]
    for rect in lay.baffles:
        i0, i1, j0, j1 = _baffle_cells(lay, rect)
        ix, iy = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), indexing="ij")
        out.append(np.column_stack([lay.tank_x0 + (ix.ravel() + 0.5) * lay.dx,
                                    lay.bottom + (iy.ravel() + 0.5) * lay.dx]))
    return np.concatenate(out)


def tank_particles(lay: Layout) -> tuple[np.ndarray, np.ndarray]:
    """Water lattice (cell centres of spacing dx) and tank wall dummy particles, each (n, 2) [m]."""
    dx, nl = lay.dx, lay.n_layers
    nxf = int(round((lay.column_x1 - lay.tank_x0) / dx))
    ny = int(round(-lay.bottom / dx))
    ix, iy = np.meshgrid(np.arange(nxf), np.arange(ny), indexing="ij")
    fluid = np.column_stack([lay.tank_x0 + (ix.ravel() + 0.5) * dx, lay.bottom + (iy.ravel() + 0.5) * dx])
    nx = int(round(lay.tank_width / dx))
    nyt = int(round(lay.tank_height / dx))
    walls = []
    bx = lay.tank_x0 + (np.arange(-nl, nx + nl) + 0.5) * dx
    wy = lay.bottom + (np.arange(nyt) + 0.5) * dx
    for k in range(nl):
        off = (k + 0.5) * dx
        walls.append(np.column_stack([bx, np.full_like(bx, lay.bottom - off)]))
        walls.append(np.column_stack([np.full_like(wy, lay.tank_x0 - off), wy]))
        walls.append(np.column_stack([np.full_like(wy, lay.tank_x1 + off), wy]))
    return fluid, np.concatenate(walls)


def all_particles(lay: Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(fluid, wall, body) positions; water overlapping the body (start_depth > 0) is removed."""
    check_counts(lay)
    fluid, wall = tank_particles(lay)
    if lay.baffles:  # the water lattice's cells that the baffles' wall particles take
        ix = np.rint((fluid[:, 0] - lay.tank_x0) / lay.dx - 0.5)
        iy = np.rint((fluid[:, 1] - lay.bottom) / lay.dx - 0.5)
        inside = np.zeros(len(fluid), dtype=bool)
        for rect in lay.baffles:
            i0, i1, j0, j1 = _baffle_cells(lay, rect)
            inside |= (ix >= i0) & (ix < i1) & (iy >= j0) & (iy < j1)
        fluid = fluid[~inside]
        wall = np.concatenate([wall, baffle_particles(lay)])
    if lay.body is None:
        if lay.dim == 3:
            return _extrude_tank(lay, fluid, wall) + (np.zeros((0, 3)),)
        return fluid, wall, np.zeros((0, 2))
    if lay.mesh is not None:  # a closed surface filled on the water's lattice (bodies.mesh)
        from ditchsim.bodies import mesh as meshes

        fluid3, wall3 = _extrude_tank(lay, fluid, wall)
        body, gone = meshes.fill(lay.mesh, fluid3, np.array([lay.tank_x0, lay.bottom, 0.0]), lay.dx, lay.n_layers)
        return fluid3[~gone], wall3, body
    body = lay.strip.positions() if lay.strip is not None else body_particles(lay.body, lay.dx, lay.n_layers)
    bx0, by0, bx1, by1 = lay.body.bbox()
    near = ((fluid[:, 0] > bx0 - lay.dx) & (fluid[:, 0] < bx1 + lay.dx) & (fluid[:, 1] > by0 - lay.dx)
            & (fluid[:, 1] < by1 + lay.dx))
    clash = np.zeros(len(fluid), dtype=bool)
    if np.any(near):
        idx = np.flatnonzero(near)
        clash[idx] = lay.body.signed_distance(fluid[idx]) < 0.5 * lay.dx * 0.99
    if lay.dim == 3:
        return _extrude_body(lay, fluid, wall, body, clash)
    return fluid[~clash], wall, body


def _slices(points: np.ndarray, z: np.ndarray) -> np.ndarray:
    """2D points (m, 2) on every z of ``z``: (m len(z), 3), slice by slice."""
    m = len(points)
    out = np.empty((m * len(z), 3))
    out[:, :2] = np.tile(points, (len(z), 1))
    out[:, 2] = np.repeat(z, m)
    return out


def _extrude_tank(lay: Layout, fluid: np.ndarray, wall: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """3D water and tank walls: the section's on every z slice of the span, and n_layers z-wall slabs beyond
    z = 0 and z = span covering the tank's whole section (its walls included, so edges and corners are full)."""
    dx, nl = lay.dx, lay.n_layers
    z = (np.arange(lay.nz) + 0.5) * dx
    nx, nyt = int(round(lay.tank_width / dx)), int(round(lay.tank_height / dx))
    ix, iy = np.meshgrid(np.arange(-nl, nx + nl), np.arange(-nl, nyt), indexing="ij")
    section = np.column_stack([lay.tank_x0 + (ix.ravel() + 0.5) * dx, lay.bottom + (iy.ravel() + 0.5) * dx])
    lo, hi = lay.z_symmetry  # a symmetry plane has no wall: the mirror images of the particles are its wall
    zw = np.concatenate([np.zeros(0) if lo else -(np.arange(nl) + 0.5) * dx,
                         np.zeros(0) if hi else lay.span + (np.arange(nl) + 0.5) * dx])
    return _slices(fluid, z), np.concatenate([_slices(wall, z), _slices(section, zw)])


def _extrude_body(lay: Layout, fluid: np.ndarray, wall: np.ndarray, body: np.ndarray,
                  clash: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """3D water, walls and body: the body's section on the z slices of body_z; the water it displaces (``clash``:
    the 2D test) removed on those slices. An end of the body inside the tank (not at a z wall or symmetry plane)
    gets a solid cap n_layers deep (every lattice point inside its section), so that the water cannot enter a
    hollow section from that end, and the water within half a spacing of an end face goes too."""
    dx, nl = lay.dx, lay.n_layers
    fluid3, wall3 = _extrude_tank(lay, fluid, wall)
    z0, z1 = lay.body_z
    zb = z0 + (np.arange(lay.nz_body) + 0.5) * dx
    cap_lo, cap_hi = z0 > 0.0, z1 < lay.span  # an end at a tank end (wall or symmetry plane) needs no cap
    if cap_lo or cap_hi:
        bx0, by0, bx1, by1 = lay.body.bbox()
        gx = np.arange(math.floor(bx0 / dx) - 1, math.ceil(bx1 / dx) + 1) * dx
        gy = np.arange(math.floor(by0 / dx) - 1, math.ceil(by1 / dx) + 1) * dx
        # the body's own lattice: its section's particles are on (x0 + (i + 1/2) dx) only for a lattice-aligned
        # body, so the cap fills its section at the spacing of its particles' rows, from their lowest point
        lo = body.min(axis=0)
        px, py = np.meshgrid(lo[0] + np.round((gx - lo[0]) / dx) * dx, lo[1] + np.round((gy - lo[1]) / dx) * dx,
                             indexing="ij")
        pts = np.unique(np.column_stack([px.ravel(), py.ravel()]), axis=0)
        solid = pts[lay.body.signed_distance(pts) < -0.25 * dx]
        solid = np.concatenate([body, solid[_far_from(solid, body, 0.5 * dx)]])
        k = min(nl, len(zb) // (int(cap_lo) + int(cap_hi)))
        k_lo, k_hi = (k if cap_lo else 0), (k if cap_hi else 0)
        caps = np.concatenate([zb[:k_lo], zb[len(zb) - k_hi:]])
        middle = zb[k_lo:len(zb) - k_hi]
        body3 = np.concatenate([_slices(body, middle), _slices(solid, caps)])
    else:
        body3 = _slices(body, zb)
    # the water the body displaces: inside its section over its span, or within half a spacing of an end face
    near_z = (fluid3[:, 2] > z0 - 0.5 * dx * 0.99) & (fluid3[:, 2] < z1 + 0.5 * dx * 0.99)
    m = len(fluid)
    gone = near_z & np.tile(clash, len(fluid3) // m)
    return fluid3[~gone], wall3, body3


def _far_from(points: np.ndarray, others: np.ndarray, dist: float) -> np.ndarray:
    """Mask of ``points`` farther than ``dist`` from every point of ``others``."""
    from scipy.spatial import cKDTree

    if len(points) == 0 or len(others) == 0:
        return np.ones(len(points), dtype=bool)
    d, _ = cKDTree(others).query(points)
    return d > dist
