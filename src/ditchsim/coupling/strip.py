"""The geometry of a flexible strip: its beam mesh along a mid-line and the boundary particles it carries.

A strip of thickness t along a polyline (``body.line``) is meshed with two-node beams (a node at every
vertex) and filled with one particle per dx x dx cell: rows about dx apart along each segment, round(t / dx)
layers across. Each particle is a material point of the beam: its element, the fraction xi along it and its
offset z from the mid-line (module :mod:`ditchsim.coupling.flexible` for the kinematics and the loads).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ditchsim.bodies.geometry import Polygon
from ditchsim.errors import InputError

__all__ = ["ELEMENT_PER_DX", "Strip", "flaperon_outline", "flaperon_strip", "make_strip", "strip_from_case",
           "strip_outline"]

# The rule for the beam mesh against the particle spacing dx: element length from 0.5 dx (shorter elements
# carry less than one particle row each and only shorten the structure's step) to 4 dx (longer ones bend
# the particles' surface in straight pieces longer than the kernel support).
ELEMENT_PER_DX = (0.5, 4.0)


@njit(cache=True, inline="always")
def material_point(k, u, conn, beta0, pe, pxi, pz):
    """Particle k as a material point of its element: its nodes i, j, the weights 1 - xi and xi, its offset
    z and the current angle phi of its section (initial element angle + the interpolated rotation)."""
    e = pe[k]
    i = conn[e, 0]
    j = conn[e, 1]
    s = pxi[k]
    r = 1.0 - s
    return i, j, r, s, pz[k], beta0[e] + r * u[3 * i + 2] + s * u[3 * j + 2]


@njit(cache=True, fastmath=False)
def particle_kinematics(x0, u, v, a, conn, beta0, pe, pxi, pz, px, py, pvx, pvy, pax, pay):
    """Position, velocity and acceleration of every strip particle from the nodal u, v, a
    (:mod:`ditchsim.coupling.flexible`). ``a`` may be empty: then the accelerations are left as they are."""
    has_a = a.shape[0] > 0
    for k in range(pe.shape[0]):
        i, j, r, s, z, phi = material_point(k, u, conn, beta0, pe, pxi, pz)
        om = r * v[3 * i + 2] + s * v[3 * j + 2]
        c = math.cos(phi)
        sn = math.sin(phi)
        nx, ny = -sn, c
        tx, ty = -c, -sn
        px[k] = r * (x0[i, 0] + u[3 * i]) + s * (x0[j, 0] + u[3 * j]) + z * nx
        py[k] = r * (x0[i, 1] + u[3 * i + 1]) + s * (x0[j, 1] + u[3 * j + 1]) + z * ny
        pvx[k] = r * v[3 * i] + s * v[3 * j] + z * om * tx
        pvy[k] = r * v[3 * i + 1] + s * v[3 * j + 1] + z * om * ty
        if has_a:
            al = r * a[3 * i + 2] + s * a[3 * j + 2]
            pax[k] = r * a[3 * i] + s * a[3 * j] + z * (al * tx - om * om * nx)
            pay[k] = r * a[3 * i + 1] + s * a[3 * j + 1] + z * (al * ty - om * om * ny)


@dataclass(frozen=True)
class Strip:
    """The strip's beam mesh and its particles: nodes (n, 2) and elements (n_el, 2) along the mid-line
    ``line`` (vertices of the line are nodes, ``vertex_node[k]`` the node of vertex k); one particle per
    dx x dx cell of the strip, each with its element, fraction ``xi`` along it and offset ``z`` [m]."""

    line: np.ndarray
    thickness: float
    nodes: np.ndarray
    elements: np.ndarray
    vertex_node: np.ndarray
    pe: np.ndarray
    pxi: np.ndarray
    pz: np.ndarray
    frame: object | None = None  # a Frame of its own (the flaperon section); None: one homogeneous section
    pinned_nodes: np.ndarray | None = None  # its supports (None: structure.clamped / pinned of the line)
    section: object | None = None  # the FlaperonSection it was built from (parts, chord positions, fasteners)

    @property
    def n_particles(self) -> int:
        return len(self.pe)

    def outline(self) -> Polygon:
        """The strip as a polygon (:func:`strip_outline`)."""
        return strip_outline(self.line, self.thickness)

    def beta0(self) -> np.ndarray:
        """Initial angle [rad] of each element (as :class:`ditchsim.structure.frame.Frame` computes it)."""
        d = self.nodes[self.elements[:, 1]] - self.nodes[self.elements[:, 0]]
        return np.arctan2(d[:, 1], d[:, 0])

    def positions(self) -> np.ndarray:
        """(n, 2) particle positions of the undeformed strip, by the kinematics of the coupled body."""
        n = self.n_particles
        px, py, vx, vy = (np.zeros(n) for _ in range(4))
        nd = np.zeros(3 * len(self.nodes))
        particle_kinematics(np.ascontiguousarray(self.nodes), nd, nd, np.zeros(0), self.elements, self.beta0(),
                            self.pe, self.pxi, self.pz, px, py, vx, vy, vx, vy)
        return np.column_stack([px, py])


def strip_outline(line: np.ndarray, thickness: float) -> Polygon:
    """A strip as a polygon: the mid-line offset by +-thickness/2, mitred at the corners."""
    p = np.asarray(line, dtype=float)
    d = np.diff(p, axis=0)
    n = np.column_stack([-d[:, 1], d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]
    vn = np.vstack([n[:1], n[:-1] + n[1:], n[-1:]])  # vertex normals; at a corner the mitre reaches t/2
    if len(p) > 2:
        mid = vn[1:-1] / np.hypot(vn[1:-1, 0], vn[1:-1, 1])[:, None]
        cosang = np.einsum("ij,ij->i", mid, n[1:])
        vn[1:-1] = mid / np.maximum(cosang, 0.2)[:, None]
    half = 0.5 * float(thickness)
    return Polygon.from_points(np.vstack([p + half * vn, (p - half * vn)[::-1]]))


def _fill_convex_corners(line, nodes, vertex_node, zs, dx, pe, pxi, pz) -> None:
    """At a corner of the mid-line, the rows of the two segments part on its convex side: the layer at
    offset z has a gap of about dx + 2 |z| tan(turn / 2) there. Where it exceeds 1.5 dx, one particle goes
    to the layer's mitre point, attached to the first element after the corner (xi < 0: the element's
    linear map extended back to the mitre, exact for the rigid part of the motion)."""
    for k in range(1, len(line) - 1):
        v, a, b = line[k], line[k - 1], line[k + 1]
        t1 = (v - a) / np.hypot(*(v - a))
        t2 = (b - v) / np.hypot(*(b - v))
        n1, n2 = np.array([-t1[1], t1[0]]), np.array([-t2[1], t2[0]])
        cross = t1[0] * t2[1] - t1[1] * t2[0]
        if abs(cross) < 1e-12:
            continue
        mid = (n1 + n2) / np.hypot(*(n1 + n2))
        mitre = mid / float(np.dot(mid, n2))
        e2 = int(vertex_node[k])  # the elements run along the chain: element j joins nodes j and j + 1
        l2 = float(np.hypot(*(np.asarray(nodes[e2 + 1]) - np.asarray(nodes[e2]))))
        ds1 = np.hypot(*(v - a)) / max(1, int(round(np.hypot(*(v - a)) / dx)))
        ds2 = np.hypot(*(b - v)) / max(1, int(round(np.hypot(*(b - v)) / dx)))
        for z in zs:
            if z * cross >= 0.0:  # the concave side: the rows overlap there, no gap
                continue
            p1 = v - 0.5 * ds1 * t1 + z * n1
            p2 = v + 0.5 * ds2 * t2 + z * n2
            if np.hypot(*(p2 - p1)) <= 1.5 * dx:
                continue
            m = z * mitre  # the mitre point, from v
            pe.append(e2)
            pxi.append(float(np.dot(m, t2)) / l2)
            pz.append(float(z))


def make_strip(line, thickness: float, dx: float, element_length: float) -> Strip:
    """The beam mesh (elements about ``element_length`` long, a node at every vertex) and the particles
    (rows of spacing about dx along each segment, round(thickness / dx) layers across) of a strip."""
    line = np.asarray(line, dtype=float)
    nodes = [line[0]]
    elements, vertex_node = [], [0]
    pe, pxi, pz = [], [], []
    n_t = max(1, int(round(thickness / dx)))
    zs = -0.5 * thickness + (np.arange(n_t) + 0.5) * thickness / n_t
    for a, b in zip(line[:-1], line[1:], strict=True):
        seg = float(np.hypot(*(b - a)))
        n_el = max(1, int(round(seg / element_length)))
        first = len(elements)
        i0 = len(nodes) - 1
        for k in range(1, n_el + 1):
            nodes.append(a + (b - a) * k / n_el)
            elements.append((i0 + k - 1, i0 + k))
        vertex_node.append(len(nodes) - 1)
        n_s = max(1, int(round(seg / dx)))
        s = (np.arange(n_s) + 0.5) / n_s * n_el  # along the segment, in elements
        e = np.minimum(np.floor(s).astype(np.int64), n_el - 1)
        for ee, ss in zip(e, s - e, strict=True):
            for z in zs:
                pe.append(first + ee)
                pxi.append(ss)
                pz.append(z)
    _fill_convex_corners(line, nodes, vertex_node, zs, dx, pe, pxi, pz)
    return Strip(line, float(thickness), np.array(nodes), np.array(elements, dtype=np.int64),
                 np.array(vertex_node, dtype=np.int64), np.array(pe, dtype=np.int64), np.array(pxi),
                 np.array(pz))


def element_length_given(case) -> str:
    """structure.element_length as the case gives it, for messages: ``'auto' (numerics.dx = 0.02 m)`` or
    ``0.01 m``."""
    given = _element_length(case)
    return f"'auto' (numerics.dx = {case.numerics.dx:g} m)" if given == "auto" else f"{given:g} m"


def _element_length(case) -> float | str:
    """structure.element_length as given: a length [m] or 'auto'."""
    return case.structure.element_length if case.structure is not None else "auto"


def element_length_of(case) -> float:
    """The beam element length of ``case`` [m], checked against the rule ELEMENT_PER_DX (InputError)."""
    dx = float(case.numerics.dx)
    given = case.structure.element_length
    le = dx if given == "auto" else float(given)
    lo, hi = ELEMENT_PER_DX
    if not lo * dx * (1 - 1e-9) <= le <= hi * dx * (1 + 1e-9):
        raise InputError(f"structure.element_length = {le:g} m is {'too fine' if le < lo * dx else 'too coarse'} "
                         f"for numerics.dx = {dx:g} m: the rule is {lo:g} dx <= element length <= {hi:g} dx, "
                         f"here {lo * dx:g} to {hi * dx:g} m (each element carries about one to four particle "
                         f"rows)")
    return le


def strip_from_case(case, start_depth_shift: float) -> Strip:
    """The strip of a ``body.shape = 'strip'`` case, its mid-line shifted down by ``start_depth_shift``."""
    line = np.asarray(case.body.line, dtype=float) + np.array([0.0, start_depth_shift])
    return make_strip(line, float(case.body.thickness), float(case.numerics.dx), element_length_of(case))





# --- the flaperon section as a flexible body ---------------------------------------------------------------

SECTION_KEYS = ("front_spar_height", "le_height", "te_closure_height", "spar_plies", "te_closure_plies",
                "fastener_zone", "erode_rotation")  # the [structure] keys of structure.section.SectionOptions


def flaperon_parts(case, mesh_rule: bool = True):
    """(FlaperonParameters, SectionOptions) of a ``body.shape = 'flaperon'`` case: the representative section
    with ``structure.flaperon``'s changes, at ``body.alpha_deg``, and its element length, checked against the
    SPH mesh rule unless ``mesh_rule`` is False (a one-way section run has no particles)."""
    from ditchsim.bodies.flaperon import FLAPERON_B777
    from ditchsim.cases.schema import StructureSection
    from ditchsim.structure.materials import MATERIALS
    from ditchsim.structure.section import SectionOptions

    st = case.structure if case.structure is not None else StructureSection()  # optional on a rigid 3D flaperon
    # the schema's FlaperonTable has checked the keys and the kind of every value (structure.flaperon.*)
    changes = {k: (tuple(v) if isinstance(v, list) else v) for k, v in (st.flaperon or {}).items()}
    changes["alpha_deg"] = float(case.body.alpha_deg)
    try:
        params = FLAPERON_B777.with_(**changes)
    except InputError as exc:  # FlaperonParameters names its own fields flaperon.*
        raise InputError(f"structure.{exc}" if str(exc).startswith("flaperon.") else str(exc)) from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"structure.flaperon: {exc}") from None
    for key in ("ply_material", "core_material"):
        if getattr(params, key) not in MATERIALS:
            raise InputError(f"structure.flaperon.{key} = {getattr(params, key)!r} is unknown; known: "
                             f"{', '.join(sorted(MATERIALS))}")
    if mesh_rule:
        le = element_length_of(case)
    else:
        le = float(case.numerics.dx) if st.element_length == "auto" else float(st.element_length)
    return params, SectionOptions(element_size=le, c_sigma=float(st.c_sigma),
                                  **{k: getattr(st, k) for k in SECTION_KEYS})


def flaperon_section(case, mesh_rule: bool = True):
    """The flaperon section of a ``body.shape = 'flaperon'`` case (:func:`ditchsim.structure.section.build_section`
    of :func:`flaperon_parts`); a refusal names the case's keys: an element length of 'auto' is numerics.dx, and
    the message says so (``structure.element_length = 'auto' (numerics.dx = 0.02 m)``)."""
    from ditchsim.structure.section import build_section

    params, opt = flaperon_parts(case, mesh_rule)
    try:
        return build_section(params, opt)
    except InputError as exc:
        text = str(exc)
        as_built = f"structure.element_length = {opt.element_size!r} m"
        if _element_length(case) == "auto" and text.startswith(as_built):
            raise InputError(f"structure.element_length = {element_length_given(case)}"
                             f"{text[len(as_built):]}") from None
        if not text.startswith("structure."):  # a message of the mesh that names no key
            raise InputError(f"structure.flaperon: {text}") from None
        raise


def _rotation(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[c, -s], [s, c]])


def flaperon_outline(case) -> Polygon:
    """The section's outer contour (skins and closures, the wetted face at half the skin thickness below the
    lower skin's mid-plane), at body.alpha_deg with its trailing edge lowest (a rigid 3D flaperon has no beam
    elements, so no element-length rule)."""
    params, opt = flaperon_parts(case, mesh_rule=case.case.dimension == 2)
    c, xf, xs = params.chord, params.front_spar_x, params.te_spar_x
    t = params.n_ply * params.t_ply + params.core_thickness
    body = np.array([[0.0, -0.5 * t], [c, -0.5 * t], [c, opt.le_height], [c - xf, opt.front_spar_height],
                     [c - xs, params.w], [0.0, opt.te_closure_height]])
    return Polygon.from_points(body @ _rotation(math.radians(case.body.alpha_deg)).T)


def flaperon_strip(case, shift_y: float) -> Strip:
    """The representative flaperon section (:func:`ditchsim.structure.section.build_section`) at
    body.alpha_deg, trailing edge lowest, moved up by ``shift_y``: its frame in the water's axes, and its
    boundary particles: rows about dx apart along the lower skin, ceil(2h / dx) layers deep inward from the
    wetted face (the water only ever sees that face); pinned at the hinge (both ends of the front spar)."""
    from ditchsim.structure.frame import Frame

    sec = flaperon_section(case)
    params = sec.params
    fr0 = sec.frame
    rot = _rotation(math.radians(case.body.alpha_deg))
    nodes = fr0.nodes @ rot.T + np.array([0.0, shift_y])
    frame = Frame(nodes, fr0.elements, fr0.element_section, fr0.sections, notch=fr0.notch, groups=fr0.groups,
                  rotary_scaling=fr0.rotary_scaling, erode_rotation=fr0.erode_rotation)
    dx = float(case.numerics.dx)
    n_layers = int(math.ceil(2.0 * float(case.numerics.h_over_dx) - 1e-9))
    t = params.n_ply * params.t_ply + params.core_thickness
    pe, pxi, pz = [], [], []
    for e, face in zip(sec.lower_elements, sec.lower_face_sign, strict=True):
        rows = max(1, int(round(frame.l0[e] / dx)))
        for r in range(rows):
            for k in range(n_layers):
                pe.append(int(e))
                pxi.append((r + 0.5) / rows)
                pz.append(float(face) * (0.5 * t - (k + 0.5) * dx))  # from the wetted face inward
    lower = frame.elements[sec.lower_elements]
    le_node = int(lower[np.argmax(nodes[lower[:, 1], 0]), 1])
    te_node = int(lower[np.argmin(nodes[lower[:, 0], 0]), 0])
    line = np.array([nodes[le_node], nodes[te_node]])
    return Strip(line, float(t), nodes, fr0.elements, np.array([le_node, te_node], dtype=np.int64),
                 np.array(pe, dtype=np.int64), np.array(pxi), np.array(pz), frame=frame,
                 pinned_nodes=np.asarray(sec.hinge_nodes, dtype=np.int64), section=sec)
