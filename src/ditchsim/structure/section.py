"""The chordwise 2D flaperon section as a frame of layered co-rotational beams.

Built from :class:`ditchsim.bodies.flaperon.FlaperonParameters` and a few section-only options
(:class:`SectionOptions`). Members, on their mid-surfaces, in the body frame (x from the trailing edge
towards the leading edge, y normal to the lower skin, up):

* lower and upper skins: sandwich of two fabric laminates (``ply_angles_deg`` each, ``t_ply``) on the
  honeycomb core (``core_thickness``), paper section IX / Fig. 17; the upper skin runs from the leading
  edge (height ``le_height``) over the front spar (``front_spar_height``) and the trailing-edge spar
  (height ``w``, the section S of Eq. 16) to the trailing-edge closure (``te_closure_height``);
* front spar, trailing-edge spar at ``te_spar_x``, leading-edge closure: solid fabric laminates of
  ``spar_plies`` plies alternating +-45 and 0/90; the trailing-edge closure is the solid wedge where the
  skins meet, ``te_closure_plies`` plies (default 40 x 0.3 mm = 12 mm, about its height, so that the
  closure is a block rather than a thin web; representative);
* fastener lines: skins are joined to spar webs at shared nodes; skin elements within ``fastener_zone``
  of a spar line carry the stress concentration ``c_sigma`` (paper Eq. 18-19, 2 <= C_sigma <= 3).

Geometry heights other than ``w`` are representative (the paper gives none).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ditchsim.bodies.flaperon import FlaperonParameters
from ditchsim.errors import InputError, check_range
from ditchsim.structure.beam_section import LayeredSection, section_from_laminate
from ditchsim.structure.frame import Frame
from ditchsim.structure.laminate import Laminate
from ditchsim.structure.materials import get_material
from ditchsim.structure.sandwich import Sandwich

PARTS = ("lower_skin", "upper_skin", "front_spar", "te_spar", "te_closure", "le_closure")

MAX_POINTS = 2_000_000
"""Most integration points a section may have, elements x the most points of a section (two Gauss points per
ply): 42 times the bundled section's 593 x 80; the state holds 14 numbers per point, some 0.2 GiB at this bound."""


@dataclass(frozen=True)
class SectionOptions:
    """Section-only options (SI). Heights are representative of a 777-class flaperon."""

    element_size: float = 0.005
    front_spar_height: float = 0.22
    le_height: float = 0.10
    te_closure_height: float = 0.012
    spar_plies: int = 10
    te_closure_plies: int = 40
    c_sigma: float = 2.0
    fastener_zone: float = 0.006
    erode_rotation: float = 0.5
    """[rad] distortion limit: elements whose local rotation exceeds it are eroded (debris)."""

    def __post_init__(self) -> None:
        check_range("structure.element_length", self.element_size, 0.0, 0.05, lo_open=True, unit="m")
        for key in ("front_spar_height", "le_height", "te_closure_height", "fastener_zone"):
            check_range(f"structure.{key}", getattr(self, key), 0.0, 1.0, lo_open=True, unit="m")
        for key in ("spar_plies", "te_closure_plies"):
            v = getattr(self, key)
            if int(v) != v or v < 1:
                raise InputError(f"structure.{key} = {v!r} must be an integer >= 1")
        check_range("structure.c_sigma", self.c_sigma, 1.0, 5.0)
        check_range("structure.erode_rotation", self.erode_rotation, 0.0, np.pi, lo_open=True, unit="rad")


@dataclass
class FlaperonSection:
    """The frame plus what the loads and the report need to know about it."""

    frame: Frame
    params: FlaperonParameters
    options: SectionOptions
    part_of_element: np.ndarray          # index into PARTS
    chord_x: np.ndarray                  # element mid-point, distance from the leading edge [m]
    lower_elements: np.ndarray
    lower_face_sign: np.ndarray
    lower_s_from_te: np.ndarray          # (n, 2) element ends, distance from the trailing edge [m]
    hinge_nodes: np.ndarray
    fastener_elements: np.ndarray


def _check(params: FlaperonParameters, opt: SectionOptions) -> None:
    check_range("structure.flaperon.t_ply", params.t_ply, 0.0, lo_open=True, unit="m")
    check_range("structure.flaperon.core_thickness", params.core_thickness, 0.0, lo_open=True, unit="m")
    for key in ("front_spar_x", "te_spar_x"):
        check_range(f"structure.flaperon.{key}", getattr(params, key), 0.0, params.chord, lo_open=True, hi_open=True,
                    unit="m")
    if not params.front_spar_x < params.te_spar_x:
        raise InputError(f"structure.flaperon.te_spar_x = {params.te_spar_x!r} m must lie aft of front_spar_x = "
                         f"{params.front_spar_x!r} m")
    if params.n_ply % 2:
        raise InputError(f"structure.flaperon.n_ply = {params.n_ply!r} must be even: the sandwich skin has two equal "
                         "fabric laminates (paper Fig. 17)")
    if not opt.te_closure_height < params.w:
        raise InputError(f"structure.te_closure_height = {opt.te_closure_height!r} m must be below the "
                         f"trailing-edge spar height w = {params.w!r} m")
    # physical upper bounds: no height of the section above its chord, no laminate thicker than its room
    for key, v in (("structure.flaperon.w", params.w), ("structure.front_spar_height", opt.front_spar_height),
                   ("structure.le_height", opt.le_height)):
        if not v < params.chord:
            raise InputError(f"{key} = {v!r} m is not below the chord, structure.flaperon.chord = {params.chord!r} m: "
                             f"a section taller than its chord is no flaperon (allowed: below {params.chord:g} m)")
    skin = params.n_ply * params.t_ply + params.core_thickness
    room = min(params.w, opt.front_spar_height, opt.le_height)
    if not skin < room:
        raise InputError(f"structure.flaperon: a skin of n_ply x t_ply + core_thickness = {params.n_ply} x "
                         f"{params.t_ply:g} m + {params.core_thickness:g} m = {skin:g} m is not thinner than the "
                         f"section's least height between the skins' mid-planes, {room:g} m (the least of w, "
                         f"structure.front_spar_height and structure.le_height): the two skins would overlap "
                         f"(allowed: a skin below {room:g} m)")
    gap = min(params.front_spar_x, params.te_spar_x - params.front_spar_x, params.chord - params.te_spar_x)
    for key in ("spar_plies", "te_closure_plies"):
        web = getattr(opt, key) * params.t_ply
        if not web < gap:
            raise InputError(f"structure.{key} x structure.flaperon.t_ply = {getattr(opt, key)} x {params.t_ply:g} m "
                             f"= {web:g} m: a web that thick does not fit the section, whose spars and ends lie "
                             f"{gap:g} m apart at the least (allowed: a web below {gap:g} m)")
    if not opt.fastener_zone < gap / 2:
        raise InputError(f"structure.fastener_zone = {opt.fastener_zone!r} m is not below half the least spacing of "
                         f"the spars and the section's ends, {gap / 2:g} m: the fastener lines' zones would run into "
                         f"each other or past the section (allowed: below {gap / 2:g} m)")
    if opt.element_size > gap / 4:
        raise InputError(f"structure.element_length = {opt.element_size!r} m is too coarse: at most {gap / 4:g} m "
                         "(four elements between spars)")
    n_el = sum(_polyline_elements(pts, opt.element_size) for pts in _outlines(params, opt).values())
    n_pt = 2 * max(params.n_ply + 1, opt.spar_plies, opt.te_closure_plies)
    if n_el * n_pt > MAX_POINTS:
        raise InputError(f"structure.element_length = {opt.element_size!r} m gives {n_el} elements of up to {n_pt} "
                         f"integration points (two a ply: structure.flaperon.n_ply = {params.n_ply} and the core, "
                         f"structure.spar_plies = {opt.spar_plies}, structure.te_closure_plies = "
                         f"{opt.te_closure_plies}), {n_el * n_pt:.3g} in all; allowed: up to {MAX_POINTS:.0e} (the "
                         f"bundled section has 4.7e+04): a longer element or fewer plies")


def _outlines(params: FlaperonParameters, opt: SectionOptions) -> dict[str, list[tuple[float, float]]]:
    """The members' mid-lines in the body frame (x from the trailing edge forwards), part -> polyline."""
    c, xf, xs = params.chord, params.front_spar_x, params.te_spar_x
    X = lambda chord_x: c - chord_x  # noqa: E731  body x runs from the trailing edge forwards
    return {
        "lower_skin": [(X(c), 0.0), (X(xs), 0.0), (X(xf), 0.0), (X(0.0), 0.0)],
        "upper_skin": [(X(c), opt.te_closure_height), (X(xs), params.w), (X(xf), opt.front_spar_height),
                       (X(0.0), opt.le_height)],
        "front_spar": [(X(xf), 0.0), (X(xf), opt.front_spar_height)],
        "te_spar": [(X(xs), 0.0), (X(xs), params.w)],
        "te_closure": [(X(c), 0.0), (X(c), opt.te_closure_height)],
        "le_closure": [(X(0.0), 0.0), (X(0.0), opt.le_height)],
    }


def _segment_elements(x0: float, y0: float, x1: float, y1: float, h: float) -> int:
    """How many elements of length at most ``h`` the mesh makes of one straight segment (one at least)."""
    return max(1, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / h - 1e-9)))


def _polyline_elements(pts, h: float) -> int:
    """How many elements :meth:`_Mesher.polyline` makes of ``pts`` at element length ``h``."""
    return sum(_segment_elements(x0, y0, x1, y1, h) for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:], strict=True))


def skin_section(params: FlaperonParameters) -> tuple[LayeredSection, Sandwich]:
    """The sandwich skin: laminate (angles bottom up), core, the same laminate mirrored on top."""
    ply_mat, core_mat = get_material(params.ply_material), get_material(params.core_material)
    n_face = max(1, params.n_ply // 2)
    angles = [params.ply_angles_deg[k % len(params.ply_angles_deg)] for k in range(n_face)]
    bottom = tuple(ply_mat.ply(params.t_ply, a) for a in angles)
    top = tuple(ply_mat.ply(params.t_ply, a) for a in reversed(angles))
    sw = Sandwich(bottom=bottom, core=core_mat.ply(params.core_thickness, 0.0), top=top)
    return section_from_laminate(sw.laminate(), shear_stiffness=sw.core_shear_stiffness()), sw


def spar_section(params: FlaperonParameters, n_plies: int) -> LayeredSection:
    mat = get_material(params.ply_material)
    plies = [mat.ply(params.t_ply, 45.0 if k % 2 == 0 else 0.0) for k in range(n_plies)]
    return section_from_laminate(Laminate(plies))


class _Mesher:
    def __init__(self) -> None:
        self.nodes: list[tuple[float, float]] = []
        self.index: dict[tuple[int, int], int] = {}

    def node(self, x: float, y: float) -> int:
        key = (round(x * 1e9), round(y * 1e9))
        if key not in self.index:
            self.index[key] = len(self.nodes)
            self.nodes.append((x, y))
        return self.index[key]

    def polyline(self, pts, h: float) -> list[tuple[int, int]]:
        elems = []
        for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:], strict=True):
            n = _segment_elements(x0, y0, x1, y1, h)
            ids = [self.node(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n + 1)]
            elems += list(zip(ids[:-1], ids[1:], strict=True))
        return elems


def build_section(params: FlaperonParameters, options: SectionOptions | None = None) -> FlaperonSection:
    """Mesh the section; raises a one-line InputError for inconsistent parameters."""
    opt = options or SectionOptions()
    _check(params, opt)
    c, xf, xs = params.chord, params.front_spar_x, params.te_spar_x
    X = lambda chord_x: c - chord_x  # noqa: E731  body x runs from the trailing edge forwards
    h = opt.element_size
    m = _Mesher()
    parts = {name: m.polyline(pts, h) for name, pts in _outlines(params, opt).items()}
    skin, _ = skin_section(params)
    spar = spar_section(params, int(opt.spar_plies))
    closure = spar_section(params, int(opt.te_closure_plies))
    elems, sec_of, part_of = [], [], []
    for k, name in enumerate(PARTS):
        for e in parts[name]:
            elems.append(e)
            sec_of.append(0 if name.endswith("skin") else (2 if name == "te_closure" else 1))
            part_of.append(k)
    nodes = np.array(m.nodes)
    elems = np.array(elems, dtype=np.int64)
    part_of = np.array(part_of)
    mid = 0.5 * (nodes[elems[:, 0]] + nodes[elems[:, 1]])
    chord_x = c - mid[:, 0]
    is_skin = part_of <= 1
    near = np.minimum(np.abs(chord_x - xf), np.abs(chord_x - xs)) <= opt.fastener_zone
    fast = np.where(is_skin & near)[0]
    notch = np.ones(len(elems))
    notch[fast] = opt.c_sigma
    frame = Frame(nodes, elems, np.array(sec_of), [skin, spar, closure], notch=notch,
                  groups={name: np.where(part_of == k)[0] for k, name in enumerate(PARTS)},
                  erode_rotation=opt.erode_rotation)
    frame.snap_back_check("structure.element_length", h)
    lower = frame.groups["lower_skin"]
    dxe = nodes[elems[lower, 1], 0] - nodes[elems[lower, 0], 0]
    # outward normal of the wetted face is -y; the left normal of an element running +x is +y
    face = np.where(dxe > 0.0, -1.0, 1.0)
    s_te = np.stack([nodes[elems[lower, 0], 0], nodes[elems[lower, 1], 0]], axis=1)
    hinge = np.array([m.node(X(xf), 0.0), m.node(X(xf), opt.front_spar_height)])
    return FlaperonSection(frame=frame, params=params, options=opt, part_of_element=part_of, chord_x=chord_x,
                           lower_elements=lower, lower_face_sign=face, lower_s_from_te=s_te, hinge_nodes=hinge,
                           fastener_elements=fast)
