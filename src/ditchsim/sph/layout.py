"""Initial particle layout of a case: the water lattice, the tank walls and the body's dummy particles.

Axes (DESIGN.md): calm water surface at y = 0, water below down to the bottom at y = -water.depth.
The body is placed with its lowest point at y = -body.start_depth (a wedge's keel, a plate's trailing edge
at x = 0; a polygon keeps its x). The tank, when 'auto', is sized from the body travel to the final depth:
it spans the body's horizontal extent at the start and at the end of the run (forward speed x duration),
plus a margin of max(half the body width, 2 x final depth, 20 dx) ahead and behind. Walls (bottom, left,
right; open top) and bodies get n = ceil(2h/dx) layers of dummy particles, enough to fill the kernel support.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ditchsim.bodies.geometry import Polygon, body_particles, flat_plate, wedge
from ditchsim.bodies.motion import FreeDrop, PrescribedMotion, TableMotion, motion_from_case
from ditchsim.errors import InputError

# float64: x, y, vx, vy, rho (x2 for the sort's double buffer), p, ax, ay, drho, mu_max;
# int8 kind x2, int32 id x2, int32 cell x2 and order.
BYTES_PER_PARTICLE = 8 * (5 * 2 + 5) + 1 * 2 + 4 * 2 + 4 * 3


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
    else:
        raise InputError(f"body.shape = {shape!r} is not one of wedge, plate, polygon, none")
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


def plan_layout(case) -> Layout:
    """Tank, water and body placement for ``case`` (no particles allocated)."""
    num = case.numerics
    dx = float(num.dx)
    h = float(num.h_over_dx) * dx
    n_layers = int(math.ceil(2.0 * h / dx - 1e-9))
    depth = float(case.water.depth)
    poly = body_outline(case.body)
    motion = motion_from_case(case.motion)
    start_depth = float(case.body.start_depth)
    t_end = run_duration(case, motion) if poly is not None else float(case.run.until_time or 0.0)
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
        clear = case.tank.clearance
        margin = max(0.5 * (bx1 - bx0), 2.0 * final_depth, 20.0 * dx) if clear == "auto" else float(clear)
        # a body that travels forward pushes water and its spray jet ahead: one more body length of water
        # there keeps the end wall from confining the flow under the body (the pile-up raised the force)
        ahead = margin + ((bx1 - bx0) if sx > 0.0 else 0.0)
        lo, hi = bx0 - margin, bx1 + sx + ahead
        if final_depth >= depth - 4 * dx:
            raise InputError(f"run.until_depth = {final_depth:g} m leaves no water under the body: "
                             f"water.depth = {depth:g} m must exceed it by at least 4 dx")
        body_top = by1
    else:
        sx, final_depth = 0.0, 0.0
        lo, hi = 0.0, 4.0 * depth
        body_top = 0.0
    if case.tank.width == "auto":
        x0, width = lo, hi - lo
    else:
        width = float(case.tank.width)
        x0 = 0.0 if poly is None else 0.5 * (lo + hi) - 0.5 * width
    nx = max(int(round(width / dx)), 1)
    x1 = x0 + nx * dx
    bottom = -depth
    if case.tank.height == "auto":
        top = max(0.5 * depth, body_top + 2.0 * h)
    else:
        top = bottom + float(case.tank.height)
    cw = case.water.column_width
    column_x1 = x1 if cw == "full" else x0 + max(int(round(float(cw) / dx)), 1) * dx
    if column_x1 > x1 + 1e-12:
        raise InputError(f"water.column_width = {cw} m exceeds the tank width {x1 - x0:g} m")
    pad = (n_layers + 1) * dx
    domain = (x0 - pad, bottom - pad, x1 + pad, max(top, body_top + 2.0 * h) + pad)
    return Layout(dx, h, n_layers, x0, x1, bottom, top, column_x1, poly, t_end, final_depth, domain)


def count_particles(lay: Layout) -> tuple[int, int, int]:
    """(n_fluid, n_wall, n_body) estimated from the layout alone (for memory checks)."""
    dx, nl = lay.dx, lay.n_layers
    nxf = int(round((lay.column_x1 - lay.tank_x0) / dx))
    ny = int(round(-lay.bottom / dx))
    nx = int(round(lay.tank_width / dx))
    nyt = int(round(lay.tank_height / dx))
    n_wall = nl * (nx + 2 * nl) + 2 * nl * nyt
    n_body = 0
    if lay.body is not None:
        a, b = lay.body.edges
        perim = float(np.sum(np.hypot(*(b - a).T)))
        n_body = int(perim / dx * nl) + 1
    return nxf * ny, n_wall, n_body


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
    fluid, wall = tank_particles(lay)
    if lay.body is None:
        return fluid, wall, np.zeros((0, 2))
    body = body_particles(lay.body, lay.dx, lay.n_layers)
    bx0, by0, bx1, by1 = lay.body.bbox()
    near = ((fluid[:, 0] > bx0 - lay.dx) & (fluid[:, 0] < bx1 + lay.dx) & (fluid[:, 1] > by0 - lay.dx)
            & (fluid[:, 1] < by1 + lay.dx))
    if np.any(near):
        idx = np.flatnonzero(near)
        clash = lay.body.signed_distance(fluid[idx]) < 0.5 * lay.dx * 0.99
        fluid = np.delete(fluid, idx[clash], axis=0)
    return fluid, wall, body
