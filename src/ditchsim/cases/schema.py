"""The case schema: the single documented list of case keys, their units, ranges and defaults.

A case is TOML data with the sections ``case, body, motion, water, tank, physics, numerics, run``
(the keys users reach for first), ``structure`` for a flexible body (``body.shape = 'strip'`` or
``'flaperon'``) and ``loads`` for the theory pressure of a one-way section run (``ditchsim structure``). Every
model forbids unknown keys, so a typo is an error naming the key. Units are SI; angles are degrees in the
case file (``*_deg``) and radians inside the solver.

Conventions: x forward, y up, calm water at y = 0, water below; a plate is inclined at ``alpha_deg`` to the
water with its trailing edge lowest; the body moves with velocity (vx, -vy), vx, vy >= 0.
"""

from __future__ import annotations

import math
import sys
import types
import typing
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic.fields import FieldInfo
from typing_extensions import TypedDict, is_typeddict

_FLOAT_MAX = sys.float_info.max

__all__ = [
    "reference",
    "BodySection",
    "Case",
    "CaseSection",
    "FlaperonTable",
    "LoadsSection",
    "MotionSection",
    "NumericsSection",
    "PhysicsSection",
    "RunSection",
    "StructureSection",
    "TankSection",
    "WaterSection",
]


def _field(default: Any, description: str, unit: str = "", **constraints: Any) -> Any:
    """A pydantic Field with its description and unit (shown by ``ditchsim cases`` and in the JSON schema)."""
    extra = {"unit": unit} if unit else None
    return Field(default, description=description, json_schema_extra=extra, **constraints)


def _forms(annotation: Any) -> tuple[set[type], set[Any]]:
    """(the types, the literal values) a key's annotation admits, through unions and Annotated."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _forms(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        kinds: set[type] = set()
        words: set[Any] = set()
        for a in typing.get_args(annotation):
            k, w = _forms(a)
            kinds |= k
            words |= w
        return kinds, words
    if origin is Literal:
        return set(), set(typing.get_args(annotation))
    return ({annotation} if isinstance(annotation, type) else set()), set()


#: words an optional number takes for "unset" or "auto" (the keys' own validators turn them into values)
_NUMBER_WORDS = ("none", "null", "", "auto")


def _unwrapped(annotation: Any, read: Any) -> Any:
    """``read(a)`` of the annotation itself, or of what it wraps (Annotated[a, ...]) or of the first member of
    a union that gives one (None when none does)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrapped(typing.get_args(annotation)[0], read)
    if origin in (typing.Union, types.UnionType):
        for a in typing.get_args(annotation):
            found = _unwrapped(a, read)
            if found is not None:
                return found
        return None
    return read(annotation)


def _items(annotation: Any) -> Any:
    """The annotation of item i of a list or tuple key, as a function of i (None: not a list or tuple key)."""
    return _unwrapped(annotation, _items_of)


def _items_of(annotation: Any) -> Any:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is list and args:
        return lambda i: args[0]
    if origin is tuple and args:
        if len(args) == 2 and args[1] is Ellipsis:
            return lambda i: args[0]
        return lambda i: args[i] if i < len(args) else None
    return None


def _refused(annotation: Any, v: Any) -> str | None:
    """Why ``v`` is a value of the wrong kind for a key of ``annotation``, None when it is not: true/false for a
    number, a quoted "0.01" for a number, 1 or "yes" for true/false; in a list or an array of rows, the same
    for every item, its place named ([1][0]: the first number of the second row)."""
    kinds, words = _forms(annotation)
    number = bool(kinds & {float, int})
    if isinstance(v, bool):
        if bool not in kinds and v not in words and (number or str in kinds or words):
            return f"{str(v).lower()} is not {'a number' if number else 'allowed here'}"
    elif isinstance(v, int | float):
        if bool in kinds and not number and v not in words:
            return "must be true or false, not a number"
    elif isinstance(v, str) and str not in kinds and v not in words:
        if number and v.strip().lower() not in _NUMBER_WORDS:
            return "must be a number, not quoted text"
        if bool in kinds and not number and not words:
            return "must be true or false, not text"
    elif isinstance(v, list | tuple):
        item = _items(annotation)
        for i, x in enumerate(v if item is not None else ()):
            a = item(i)
            why = None if a is None else _refused(a, x)
            if why is not None:
                inner = why.startswith("item [")
                return f"item [{i}]{why[5:] if inner else ': ' + why}"
    return None


class _Section(BaseModel):
    """Base of every section: unknown keys are errors, assignment is validated, numbers are finite (TOML's
    inf and nan, and a literal such as 1e999 that overflows to inf, are refused in every float key), and a
    value of the wrong kind is refused rather than converted: true/false for a number, a quoted "0.01" for a
    number, 1 or "yes" for true/false (pydantic's lax mode would run `motion.vy = true` at 1 m/s), in a key
    and in every item of a list key. A nested table (``structure.flaperon``) is a :class:`FlaperonTable`
    whose every key refuses them the same way (:func:`_strict`)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_conversion(cls, v: Any, info: ValidationInfo) -> Any:
        field = cls.model_fields.get(info.field_name or "")
        why = None if field is None else _refused(field.annotation, v)
        if why is not None:
            raise ValueError(why)
        return v


def _strict(annotation: Any) -> BeforeValidator:
    """The check of :meth:`_Section._no_conversion` for one key of a nested table (a TypedDict has no
    validators of its own): its error carries the table's key, e.g. structure.flaperon.t_ply."""

    def check(v: Any) -> Any:
        why = _refused(annotation, v)
        if why is not None:
            raise ValueError(why)
        return v

    return BeforeValidator(check)


def _table_key(annotation: Any, unit: str = "", **constraints: Any) -> Any:
    """A key of a nested table: its kind (refused, not converted, when wrong), unit and range."""
    extra = {"unit": unit} if unit else None
    return Annotated[annotation, _strict(annotation), Field(json_schema_extra=extra, **constraints)]


#: a length of the flaperon table [m]: no control surface is 100 m long (its relations to the chord and the
#: section's heights are checked where the section is built); a count of plies, as structure.n_ply's range
_Length = _table_key(float, "m", gt=0.0, le=100.0)
_Count = _table_key(int, "", ge=1, le=1000)
_Angles = _table_key(list[float], "deg", min_length=1)
_Name = _table_key(str)
_Factor = _table_key(float, "", gt=0.0)


class FlaperonTable(TypedDict, total=False):
    """``structure.flaperon``: changes to the representative section, fields of
    :class:`ditchsim.bodies.flaperon.FlaperonParameters` (its alpha_deg is body.alpha_deg, its notes are no
    input). A key of the wrong kind (``t_ply = true``, ``n_ply = "6"``) is refused, not converted; the
    relations between keys (spars within the chord, skins thinner than the section) are checked where the
    section is built (:func:`ditchsim.structure.section.build_section`)."""

    __pydantic_config__ = ConfigDict(extra="forbid", allow_inf_nan=False)  # type: ignore[misc]

    chord: _Length
    span: _Length
    front_spar_x: _Length
    te_spar_x: _Length
    w: _Length
    d: _Length
    n_ply: _Count
    t_ply: _Length
    ply_angles_deg: _Angles
    core_thickness: _Length
    ply_material: _Name
    core_material: _Name
    c_3d: _Factor


def table_fields(annotation: Any) -> dict[str, FieldInfo] | None:
    """The keys of the nested table that a key of ``annotation`` holds (name -> its Field: unit, range), or
    None when it holds no table."""
    return _unwrapped(annotation, _table_fields_of)


def _table_fields_of(annotation: Any) -> dict[str, FieldInfo] | None:
    if not is_typeddict(annotation):
        return None
    out = {}
    for name, hint in typing.get_type_hints(annotation, include_extras=True).items():
        meta = typing.get_args(hint)[1:] if typing.get_origin(hint) is typing.Annotated else ()
        out[name] = next((m for m in meta if isinstance(m, FieldInfo)), FieldInfo())
    return out


def _none_word(v: Any) -> Any:
    """Accept the words "none"/"null" for an optional number (TOML has no null; handy with ``--set``)."""
    if isinstance(v, str) and v.strip().lower() in ("none", "null", ""):
        return None
    return v


class CaseSection(_Section):
    """``[case]``: identification of the case."""

    name: str = _field(..., "Case name, used for the default run directory runs/NAME (a plain name: no "
                       "folder separators, not starting with a dot)", min_length=1)
    description: str = _field("", "One-line description, shown by `ditchsim cases`")
    dimension: Literal[2, 3] = _field(
        2, "Spatial dimension of the SPH model: 2 (plane strain, forces per metre of span) or 3 (x forward, y up, "
           "z along the span; forces in N; body.shape none, plate or wedge)")

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str) -> str:
        if "/" in v or "\\" in v or v.startswith(".") or not v.isprintable():
            raise ValueError("must be a plain name (it names the run directory runs/NAME): no '/' or '\\', "
                             "not starting with '.'")
        return v


def _positive_or_word(v: Any, word: str) -> Any:
    """A key that is ``word`` or a finite number > 0: refuse any other number."""
    if isinstance(v, float) and not (v > 0.0 and math.isfinite(v)):
        raise ValueError(f"must be '{word}' or a number > 0")
    return v


class BodySection(_Section):
    """``[body]``: the rigid body entering the water (or ``none`` for tank-only cases)."""

    shape: Literal["wedge", "plate", "polygon", "strip", "flaperon", "mesh", "none"] = _field(
        ..., "Body shape: wedge, plate, polygon (rigid), strip or flaperon (flexible: [structure]; a 3D flaperon is "
        "rigid, its [structure] optional), mesh (a closed STL or OBJ surface, 3D), or none (hydrostatic tank, dam "
        "break)")
    deadrise_deg: float = _field(30.0, "Wedge deadrise angle to the calm water (wedge)", "deg",
                                 gt=0.0, lt=90.0)
    half_width: float = _field(0.3, "Wedge half width at its top (wedge)", "m", gt=0.0)
    alpha_deg: float = _field(30.0, "Plate (or flaperon section) angle to the water, trailing edge lowest "
                              "(plate, flaperon)", "deg", gt=0.0, lt=90.0)
    length: float = _field(0.6, "Plate length along its chord (plate)", "m", gt=0.0)
    thickness: float = _field(0.01, "Plate thickness (plate)", "m", gt=0.0)
    points: list[tuple[float, float]] | None = _field(
        None, "Polygon vertices [[x, y], ...] in order, at least 3, closed implicitly (polygon)", "m")
    line: list[tuple[float, float]] | None = _field(
        None, "Mid-line of a flexible strip [[x, y], ...], at least 2 points; its thickness is body.thickness "
        "(strip)", "m")
    file: str | None = _field(
        None, "A closed triangulated surface, STL or OBJ, in the case's axes (x forward, y up, z along the span); "
        "placed with its lowest point at -start_depth and centred in the tank's span (mesh, case.dimension = 3)")
    scale: float | None = _field(None, "Factor from the file's units to metres, e.g. 0.001 for millimetres "
                                 "(unset: 1) (mesh)", "", gt=0.0, le=1.0e6)
    start_depth: float = _field(
        0.0, "Immersion of the lowest body point at t = 0 (0 = touching the calm surface)", "m", ge=0.0)
    span: Literal["full"] | float | None = _field(
        None, "Extent of a 3D plate, wedge or flaperon along z, centred in the tank (against a symmetry plane: the "
        "modelled half); 'full' spans the tank from z wall to z wall, quasi-2D; unset: 'full', except for a "
        "flaperon: its own structure.flaperon.span (2 m), half of it against a symmetry plane "
        "(case.dimension = 3)", "m")

    @field_validator("span", mode="before")
    @classmethod
    def _span_word(cls, v: Any) -> Any:
        return "full" if isinstance(v, str) and v.strip().lower() == "full" else _none_word(v)

    @field_validator("span")
    @classmethod
    def _span_positive(cls, v: Any) -> Any:
        return _positive_or_word(v, "full")

    @field_validator("points")
    @classmethod
    def _polygon_valid(cls, pts: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        if pts is None:
            return pts
        if len(pts) >= 2 and pts[0] == pts[-1]:
            pts = pts[:-1]  # an explicitly closed ring: drop the repeated vertex
        if len(pts) < 3:
            raise ValueError(f"a polygon needs at least 3 distinct vertices, got {len(pts)}")
        for p in pts:
            if not all(math.isfinite(c) for c in p):
                raise ValueError(f"vertex {list(p)} is not finite")
        area = _signed_area(pts)
        if not math.isfinite(area):  # coordinates so large that the area overflows
            big = max(abs(c) for p in pts for c in p)
            raise ValueError(f"polygon is too large: its area overflows (coordinates up to {big:.3g} m; "
                             f"allowed: an area below {_FLOAT_MAX:.3g} m^2)")
        if _self_intersects(pts):
            raise ValueError("polygon edges cross each other (not a simple polygon)")
        if abs(area) <= 1e-12:
            raise ValueError("polygon has zero area")
        return pts

    @field_validator("line")
    @classmethod
    def _line_valid(cls, pts: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        if pts is None:
            return pts
        if len(pts) < 2:
            raise ValueError(f"a strip's mid-line needs at least 2 points, got {len(pts)}")
        for p in pts:
            if not all(math.isfinite(c) and abs(c) < 1e6 for c in p):
                raise ValueError(f"point {list(p)} is not finite or beyond 1e6 m")
        for a, b in zip(pts, pts[1:], strict=False):
            if math.hypot(b[0] - a[0], b[1] - a[1]) <= 1e-9:
                raise ValueError(f"repeated point {list(a)}: every segment needs a length")
        return pts


class MotionSection(_Section):
    """``[motion]``: how the body moves. Velocity is (vx, -vy): vx forward, vy downward, both >= 0."""

    kind: Literal["prescribed", "table", "free_drop"] = _field(
        "prescribed", "prescribed: constant (vx, vy); table: piecewise-linear (t, vx, vy); "
                      "free_drop: vertical entry of a body of given mass per span (Eqs 1-5)")
    vx: float = _field(0.0, "Forward speed (initial speed for free_drop)", "m/s", ge=0.0)
    vy: float = _field(10.0, "Downward speed, positive down (initial speed for free_drop)", "m/s", ge=0.0)
    table: list[tuple[float, float, float]] | None = _field(
        None, "Rows [t, vx, vy] with t strictly increasing from 0, linear in between (kind = table)",
        "s, m/s, m/s")
    mass_per_span: float | None = _field(None, "Body mass per metre of span (kind = free_drop)", "kg/m",
                                         gt=0.0)

    @field_validator("table")
    @classmethod
    def _table_valid(cls, rows: list[tuple[float, float, float]] | None) -> Any:
        if rows is None:
            return rows
        if len(rows) < 2:
            raise ValueError(f"a motion table needs at least 2 rows [t, vx, vy], got {len(rows)}")
        if rows[0][0] != 0.0:
            raise ValueError(f"the first table time must be 0 s, got {rows[0][0]}")
        for a, b in zip(rows, rows[1:], strict=False):
            if not b[0] > a[0]:
                raise ValueError(f"table times must increase strictly, got {a[0]} then {b[0]}")
        for r in rows:
            if not all(math.isfinite(c) for c in r):
                raise ValueError(f"table row {list(r)} is not finite")
            if r[1] < 0.0 or r[2] < 0.0:
                raise ValueError(f"table speeds must be >= 0 (vx forward, vy downward), got row {list(r)}")
        sx = sy = 0.0
        for a, b in zip(rows, rows[1:], strict=False):  # the travel the table implies (trapezoids)
            sx += 0.5 * (b[0] - a[0]) * (a[1] + b[1])
            sy += 0.5 * (b[0] - a[0]) * (a[2] + b[2])
        if not (math.isfinite(sx) and math.isfinite(sy)):
            raise ValueError(f"the table moves the body beyond float range ({sx:.3g} m forward, {sy:.3g} m "
                             f"down; allowed: a travel below {_FLOAT_MAX:.3g} m)")
        return rows

    @model_validator(mode="after")
    def _kind_needs(self) -> MotionSection:
        if self.kind == "table" and self.table is None:
            raise ValueError("motion.table is required when motion.kind = 'table'")
        if self.kind == "free_drop" and self.mass_per_span is None:
            raise ValueError("motion.mass_per_span is required when motion.kind = 'free_drop'")
        return self


class WaterSection(_Section):
    """``[water]``: the water body."""

    density: float = _field(1000.0, "Reference density rho0", "kg/m^3", gt=0.0)
    depth: float = _field(0.5, "Still-water depth (column height for a dam break)", "m", gt=0.0)
    column_width: Literal["full"] | float = _field(
        "full", "Width of the water column from the left wall; 'full' fills the tank (dam break)", "m")
    sound_speed: Literal["auto"] | float = _field(
        "auto", "Numerical sound speed c0; 'auto' chooses it from the flow and the slamming pressure", "m/s")

    @field_validator("column_width", "sound_speed")
    @classmethod
    def _positive(cls, v: Any, info: ValidationInfo) -> Any:
        if isinstance(v, float) and not (v > 0.0 and math.isfinite(v)):
            word = "full" if info.field_name == "column_width" else "auto"
            raise ValueError(f"must be '{word}' or a number > 0")
        return v


class TankSection(_Section):
    """``[tank]``: the tank walls; 'auto' sizes it from the body travel to the final depth."""

    width: Literal["auto"] | float = _field("auto", "Inner tank width", "m")
    height: Literal["auto"] | float = _field("auto", "Inner tank height (must exceed water.depth)", "m")
    clearance: Literal["auto"] | float = _field(
        "auto", "Water between the body's swept extent and each end wall when width = 'auto' (auto: the "
        "larger of half the body width, twice the final depth and 20 dx; one more body length ahead of a body "
        "that travels forward either way)", "m")
    left: float | None = _field(
        None, "x of the left wall's inner face (unset: 0 without a body, else the tank is centred on the body's "
        "travel)", "m")
    span: float | None = _field(
        None, "Inner tank extent along z, between its two z walls (case.dimension = 3); unset (or 'auto'): "
        "body.span plus the x clearance each side, or 20 dx for a body spanning the tank or no body", "m", gt=0.0)
    z_low: Literal["wall", "symmetry"] | None = _field(
        None, "The tank's end at z = 0 (case.dimension = 3): 'wall' (unset: dummy-particle walls) or 'symmetry', a "
        "free-slip mirror plane, e.g. the mid-span of a symmetric body: the case then holds half of it, from z = 0 "
        "to body.span")
    z_high: Literal["wall", "symmetry"] | None = _field(
        None, "The tank's end at z = tank.span (case.dimension = 3): 'wall' (unset) or 'symmetry'; 'symmetry' at "
        "both ends is a quasi-2D slab, the 3D model of an infinitely long body")
    baffles: list[tuple[float, float, float, float]] | None = _field(
        None, "Fixed rigid walls inside the tank, rectangles [[x0, y0, x1, y1], ...] filled with wall particles "
        "(e.g. the wall above a gate)", "m")

    @field_validator("left")
    @classmethod
    def _left_finite(cls, v: float | None) -> float | None:
        if v is not None and not abs(v) < 1e6:
            raise ValueError("must be a finite number below 1e6 m in size")
        return v

    @field_validator("baffles")
    @classmethod
    def _baffles_valid(cls, rows: list[tuple[float, float, float, float]] | None) -> Any:
        for r in rows or []:
            if not all(math.isfinite(c) and abs(c) < 1e6 for c in r):
                raise ValueError(f"baffle {list(r)} is not finite or beyond 1e6 m")
            if not (r[2] > r[0] and r[3] > r[1]):
                raise ValueError(f"baffle {list(r)} must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0")
        return rows

    @field_validator("span", mode="before")
    @classmethod
    def _span_word(cls, v: Any) -> Any:
        return None if isinstance(v, str) and v.strip().lower() == "auto" else _none_word(v)

    @field_validator("width", "height", "clearance")
    @classmethod
    def _positive(cls, v: Any) -> Any:
        if isinstance(v, float) and not (v > 0.0 and math.isfinite(v)):
            raise ValueError("must be 'auto' or a number > 0")
        return v


class PhysicsSection(_Section):
    """``[physics]``: body forces."""

    gravity: float = _field(9.81, "Gravitational acceleration (0 switches it off, first-impact studies)",
                            "m/s^2", ge=0.0, le=100.0)


class NumericsSection(_Section):
    """``[numerics]``: discretisation and scheme parameters of the SPH solver."""

    dx: float = _field(0.004, "Initial particle spacing", "m", gt=0.0, le=1.0)
    h_over_dx: float = _field(1.5, "Smoothing length over particle spacing, h = h_over_dx * dx", "",
                              ge=1.0, le=3.0)
    kernel: Literal["wendland_c2", "cubic_spline"] = _field("wendland_c2", "SPH kernel")
    cfl: float = _field(0.2, "Courant number of the acoustic time-step limit", "", gt=0.0, le=1.0)
    artificial_viscosity: float = _field(0.02, "Monaghan artificial viscosity coefficient alpha", "",
                                         ge=0.0, le=1.0)
    wall_viscosity: float = _field(
        1.0, "Factor on the artificial viscosity between the water and the walls and bodies (1: the same alpha; "
        "0: no viscous friction at walls, free slip)", "", ge=0.0, le=1.0)
    density_diffusion: float = _field(0.1, "delta-SPH density diffusion coefficient delta", "",
                                      ge=0.0, le=1.0)
    shifting: bool = _field(False, "Particle shifting (regularises the particle distribution)")
    neighbour_list: bool = _field(
        True, "2D: search the neighbours once per step and keep them, with their kernel gradients, for the wall "
        "pressure and momentum passes (faster; about 12 bytes per neighbour, some 300-450 per particle, and "
        "with neighbour_skin 4 bytes per candidate, some 250 more); false: every pass walks the cells, as 3D "
        "always does. The results are the same bit for bit (with neighbour_skin = 0)")
    neighbour_skin: float = _field(
        0.2, "2D with neighbour_list: skin s of the candidate list kept across steps (a Verlet list), as a "
        "fraction of h: the neighbours are searched among the candidates within 2h + s of the last rebuild, which "
        "comes when a particle has moved by s/2 (the same neighbours; the sums' order, and so their rounding, "
        "is the rebuild's). 0: search the cells every step", "", ge=0.0, le=1.0)
    pressure_floor: Literal["none"] | float = _field(
        "none", "Lower bound on the pressure (e.g. 0 or a small negative value); 'none' keeps tension", "Pa")
    c0_factor: float = _field(10.0, "Automatic c0 is at least c0_factor x the largest expected speed", "",
                              ge=1.0, le=100.0)
    viscosity_speed: Literal["rule", "c0"] = _field(
        "rule", "Speed that scales the artificial viscosity, nu = alpha h c / 8: 'rule' takes the automatic c0 "
        "at c0_factor 10 (a larger c0_factor then lowers the Mach number without raising nu), 'c0' takes c0 "
        "itself (Monaghan's form); a given water.sound_speed uses c0")

    @field_validator("pressure_floor")
    @classmethod
    def _finite(cls, v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError("must be 'none' or a finite number")
        return v


class RunSection(_Section):
    """``[run]``: when to stop and what to write."""

    until_depth: float | None = _field(None, "Stop when the lowest body point reaches this depth", "m",
                                       gt=0.0)
    until_time: float | None = _field(None, "Stop at this simulated time", "s", gt=0.0)
    snapshots: int = _field(20, "Number of VTU snapshots, evenly spaced in time or depth (0: none)", "",
                            ge=0, le=10000)
    probes: int = _field(5, "Pressure probes evenly spaced along the wetted face of the body", "",
                         ge=0, le=1000)
    output_every: int = _field(10, "Write a row of forces.csv / probes.csv every this many steps", "steps",
                               ge=1, le=1000000)
    checkpoint_every_s: float = _field(60.0, "Wall-clock interval between checkpoints", "s", gt=0.0)

    @field_validator("until_depth", "until_time", mode="before")
    @classmethod
    def _optional(cls, v: Any) -> Any:
        return _none_word(v)


class StructureSection(_Section):
    """``[structure]``: the flexible body of ``body.shape = 'strip'`` (co-rotational Timoshenko beams of one
    isotropic material along ``body.line``) or ``'flaperon'`` (the representative composite flaperon section
    of :mod:`ditchsim.bodies.flaperon`, with ply damage and erosion, pinned at its hinge), module
    :mod:`ditchsim.coupling.flexible`. Its supports follow ``[motion]``: still supports for zero speeds, a
    guided elastic body otherwise (the rigid motion of the supports plus the body's own deformation)."""

    youngs_modulus: float | None = _field(None, "Young's modulus E of the strip's isotropic material (strip)",
                                          "Pa", gt=0.0, le=1.0e13)
    poisson_ratio: float = _field(0.3, "Poisson ratio nu (strip)", "", ge=0.0, lt=0.5)
    density: float | None = _field(None, "Density of the strip's material (strip)", "kg/m^3", gt=0.0,
                                   le=1.0e5)
    plane: Literal["strain", "stress"] = _field(
        "strain", "strain: a strip of a wide panel (modulus E / (1 - nu^2) along it); stress: a narrow one (E) "
        "(strip)")
    element_length: Literal["auto"] | float = _field(
        "auto", "Beam element length (auto: the particle spacing numerics.dx; allowed 0.5 to 4 dx)", "m")
    clamped: list[int] = _field([0], "Vertices of body.line that are clamped (0 first, -1 last; none with "
                                "pinned = [] too: a free strip, started at the motion's velocity) (strip)")
    pinned: list[int] = _field([], "Vertices of body.line that are pinned (translation held, rotation free) "
                               "(strip)")
    flaperon: FlaperonTable | None = _field(
        None, "Changes to the representative section, any field of ditchsim.bodies.flaperon.FlaperonParameters "
        "but alpha_deg (body.alpha_deg) and notes, e.g. {te_spar_x = 0.7, t_ply = 0.35e-3}; lengths in m; each "
        "of its kind (a number, an integer n_ply, a list of angles, a material name), not converted; a skin, "
        "n_ply x t_ply + core_thickness, thinner than the section's heights, and w below the chord (flaperon)")
    c_sigma: float = _field(2.0, "Stress concentration of the fastener lines at the spars (paper Eq. 19: 2 to "
                            "3) (flaperon)", "", ge=1.0, le=5.0)
    criterion: Literal["max_stress", "tsai_wu", "hashin", "hashin_fabric"] = _field(
        "hashin_fabric", "Ply failure criterion for the first ply failure (flaperon)")
    damping: float = _field(0.0, "Mass-proportional damping c of the structure (0: none; for settling studies)",
                            "1/s", ge=0.0, le=1.0e6)
    stiffness_damping: float = _field(
        0.0, "Stiffness-proportional damping, as the damping ratio of the mesh's highest mode (a mode at omega "
        "gets it times omega / omega_max)", "", ge=0.0, le=1.0)
    dt_safety: float = _field(0.8, "Structure substep as a fraction of its critical step", "", gt=0.0, le=1.0)
    front_spar_height: float = _field(0.22, "Height of the front spar, between the skins' mid-planes; below the "
                                      "chord, and above the skin's thickness (flaperon)", "m", gt=0.0, le=1.0)
    le_height: float = _field(0.10, "Height of the leading-edge closure; below the chord, and above the skin's "
                              "thickness (flaperon)", "m", gt=0.0, le=1.0)
    te_closure_height: float = _field(0.012, "Height of the trailing-edge closure (flaperon)", "m",
                                      gt=0.0, le=1.0)
    spar_plies: int = _field(10, "Plies of each spar laminate, and of the leading-edge closure; the laminate, "
                             "plies x t_ply, thinner than the least spacing of the spars and the section's ends "
                             "(flaperon)", "", ge=1, le=1000)
    te_closure_plies: int = _field(40, "Plies of the trailing-edge closure; its laminate thinner than the least "
                                   "spacing of the spars and the section's ends (flaperon)", "", ge=1, le=1000)
    fastener_zone: float = _field(0.006, "Half-width of a fastener line about its spar, where C_sigma applies; "
                                  "below half the least spacing of the spars and the section's ends (flaperon)",
                                  "m", gt=0.0, le=1.0)
    erode_rotation: float = _field(0.5, "Distortion limit: an element whose local rotation exceeds it is eroded "
                                   "(flaperon)", "rad", gt=0.0, le=math.pi)
    output_interval: float = _field(2.0e-5, "Output interval of a one-way section run, `ditchsim structure`, "
                                    "at least the structure solver's time step (the SPH run writes every "
                                    "run.output_every steps) (flaperon)", "s", gt=0.0, le=1.0)

    @field_validator("element_length")
    @classmethod
    def _positive(cls, v: Any) -> Any:
        return _positive_or_word(v, "auto")

    @field_validator("flaperon", mode="before")
    @classmethod
    def _section_angle(cls, v: Any) -> Any:
        if isinstance(v, dict) and "alpha_deg" in v:
            raise ValueError(f"structure.flaperon.alpha_deg = {v['alpha_deg']!r}: the section's angle is "
                             f"body.alpha_deg (set that instead)")
        return v


class LoadsSection(_Section):
    """``[loads]``: the theory pressure of a one-way section run (``ditchsim structure``: the flaperon section
    loaded by Eqs 14-15 instead of the SPH water; module :mod:`ditchsim.structure.loads`)."""

    distribution: Literal["wagner", "uniform"] = _field(
        "wagner", "Chordwise shape of the normal force F_n (Eqs 14-15): wagner (the flat plate's sqrt(xi / (1 - xi)), "
                  "peaking at the spray root) or uniform")
    c_alpha: Literal["fit"] | float = _field("fit", "Force coefficient C_alpha: 'fit' (Eq. 10) or a number")

    @field_validator("c_alpha")
    @classmethod
    def _c_alpha(cls, v: Any) -> Any:
        if isinstance(v, float) and not (0.0 < v <= 10.0):
            raise ValueError("must be 'fit' or a number in (0, 10]")
        return v


class Case(_Section):
    """A complete, validated ditchsim case (one TOML file)."""

    case: CaseSection = _field(..., "Identification of the case")
    body: BodySection = _field(..., "The rigid body (or shape = 'none')")
    motion: MotionSection = _field(MotionSection(), "Motion of the body")
    water: WaterSection = _field(WaterSection(), "Water body")
    tank: TankSection = _field(TankSection(), "Tank walls")
    physics: PhysicsSection = _field(PhysicsSection(), "Body forces")
    numerics: NumericsSection = _field(NumericsSection(), "SPH discretisation")
    run: RunSection = _field(..., "Stopping criterion and outputs")
    structure: StructureSection | None = _field(None, "The flexible body (body.shape = 'strip' or 'flaperon')")
    loads: LoadsSection | None = _field(None, "Theory pressure of a one-way section run (ditchsim structure)")

    @model_validator(mode="after")
    def _consistent(self) -> Case:
        r = self.run
        if self.body.shape == "none":
            if r.until_time is None or r.until_depth is not None:
                raise ValueError("run.until_time (s) is required and run.until_depth not allowed "
                                 "when body.shape = 'none'")
        elif (r.until_depth is None) == (r.until_time is None):
            raise ValueError("exactly one of run.until_depth (m) or run.until_time (s) must be given")
        if r.until_depth is not None and r.until_depth <= self.body.start_depth:
            raise ValueError(f"run.until_depth = {r.until_depth} m must exceed "
                             f"body.start_depth = {self.body.start_depth} m")
        if self.body.shape == "polygon" and self.body.points is None:
            raise ValueError("body.points is required when body.shape = 'polygon'")
        rigid_flaperon = self.body.shape == "flaperon" and self.case.dimension == 3  # a rigid body in 3D SPH
        if self.body.shape in ("strip", "flaperon") and not rigid_flaperon:
            if self.structure is None:
                raise ValueError(f"a [structure] section is required when body.shape = '{self.body.shape}'")
            if self.motion.kind == "free_drop":
                raise ValueError("motion.kind = 'free_drop' is for rigid bodies; a flexible body's supports "
                                 "follow 'prescribed' or 'table' motion")
        if self.body.shape == "strip":
            st = self.structure
            for key in ("youngs_modulus", "density"):
                if getattr(st, key) is None:
                    raise ValueError(f"structure.{key} is required when body.shape = 'strip'")
            if self.body.line is None:
                raise ValueError("body.line is required when body.shape = 'strip'")
            n = len(self.body.line)
            for key in ("clamped", "pinned"):
                for k in getattr(self.structure, key):
                    if not -n <= k < n:
                        raise ValueError(f"structure.{key} = {k} is not a vertex of body.line "
                                         f"(allowed: {-n} to {n - 1})")
        elif self.structure is not None and self.body.shape != "flaperon":
            raise ValueError(f"a [structure] section applies to body.shape = 'strip' or 'flaperon' only, not "
                             f"{self.body.shape!r}")
        if self.case.dimension == 3:
            if self.body.shape not in ("none", "plate", "wedge", "flaperon", "mesh"):
                raise ValueError(f"body.shape = {self.body.shape!r} is 2D only; allowed with case.dimension = 3: "
                                 f"'none', 'plate', 'wedge', 'flaperon' (rigid) or 'mesh'")
            if self.body.shape == "mesh" and self.body.file is None:
                raise ValueError("body.file (an STL or OBJ surface) is required when body.shape = 'mesh'")
            if self.tank.baffles:
                raise ValueError("tank.baffles are 2D only (allowed with case.dimension = 3: none)")
            sp, tsp = self.body.span, self.tank.span
            sp = None if sp == "full" else sp
            if sp is not None and tsp is not None and sp > tsp:
                raise ValueError(f"body.span = {sp} m does not fit the tank: tank.span = {tsp} m (allowed: "
                                 f"body.span <= tank.span, or 'full')")
            if sp is not None and sp < self.numerics.dx * (1.0 - 1e-9):
                raise ValueError(f"body.span = {sp} m is thinner than numerics.dx = {self.numerics.dx} m: the body "
                                 f"would get no particle across it (allowed: body.span >= dx)")
        elif self.body.shape == "mesh":
            raise ValueError("body.shape = 'mesh' is a 3D body (allowed with case.dimension = 3)")
        if self.loads is not None and self.body.shape != "flaperon":
            raise ValueError(f"a [loads] section applies to body.shape = 'flaperon' only (the one-way section run "
                             f"of `ditchsim structure`), not {self.body.shape!r}")
        if isinstance(self.tank.height, float) and self.tank.height <= self.water.depth:
            raise ValueError(f"tank.height = {self.tank.height} m must exceed "
                             f"water.depth = {self.water.depth} m")
        if isinstance(self.tank.width, float) and isinstance(self.water.column_width, float) \
                and self.water.column_width > self.tank.width:
            raise ValueError(f"water.column_width = {self.water.column_width} m exceeds "
                             f"tank.width = {self.tank.width} m")
        if self.body.shape in ("plate", "strip") and self.body.thickness < self.numerics.dx * (1.0 - 1e-9):
            raise ValueError(f"numerics.dx = {self.numerics.dx} m is coarser than body.thickness = "
                             f"{self.body.thickness} m: the plate would get no full row of particles and the "
                             f"water would pass through it (allowed: dx <= {self.body.thickness} m, or a "
                             f"thicker plate)")
        if self.numerics.dx > 0.25 * self.water.depth:
            raise ValueError(f"numerics.dx = {self.numerics.dx} m is too coarse: at least 4 particles are "
                             f"needed across water.depth = {self.water.depth} m "
                             f"(dx <= {0.25 * self.water.depth} m)")
        return self


def _signed_area(pts: list[tuple[float, float]]) -> float:
    """Shoelace formula: positive for counter-clockwise vertices."""
    n = len(pts)
    return 0.5 * sum(pts[i][0] * pts[(i + 1) % n][1] - pts[(i + 1) % n][0] * pts[i][1] for i in range(n))


def _segments_cross(p1, p2, q1, q2) -> bool:
    """True when segments p1p2 and q1q2 intersect (including touching and collinear overlap)."""
    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return 0 if abs(v) < 1e-15 else (1 if v > 0 else -1)

    def on_seg(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    o1, o2, o3, o4 = orient(p1, p2, q1), orient(p1, p2, q2), orient(q1, q2, p1), orient(q1, q2, p2)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on_seg(p1, p2, q1)) or (o2 == 0 and on_seg(p1, p2, q2))
            or (o3 == 0 and on_seg(q1, q2, p1)) or (o4 == 0 and on_seg(q1, q2, p2)))


def _self_intersects(pts: list[tuple[float, float]]) -> bool:
    """Check every pair of non-adjacent edges for a crossing (O(n^2), polygons are small)."""
    n = len(pts)
    for i in range(n):
        a1, a2 = pts[i], pts[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or (i + 1) % n == j:
                continue  # adjacent edges share a vertex
            if _segments_cross(a1, a2, pts[j], pts[(j + 1) % n]):
                return True
    return False


def _allowed(f) -> str:
    """Human-readable allowed values of a field: its range (from the constraints) or its words."""
    parts = []
    for m in f.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(m, attr, None)
            if v is not None:
                parts.append(f"{sym} {v:g}")
    words = []

    def walk(tp) -> None:
        if typing.get_origin(tp) is Literal:
            words.extend(repr(a) for a in typing.get_args(tp))
        elif typing.get_origin(tp) in (typing.Union, types.UnionType):
            for a in typing.get_args(tp):
                walk(a)
        elif typing.get_origin(tp) is list:
            words.append("list")
        elif tp is float:
            words.append("number")
        elif tp is int:
            words.append("integer")
        elif tp is str:
            words.append("text")
        elif tp is bool:
            words.append("true | false")
        elif tp is type(None):
            words.append("unset")

    walk(f.annotation)
    table = table_fields(f.annotation)
    if table is not None:
        words.insert(0, f"table of {', '.join(table)}")
    text = " | ".join(dict.fromkeys(words)) if words else ""
    return f"{text} ({', '.join(parts)})" if parts else text


def holds_table(section: str, key: str) -> bool:
    """Whether case key ``section.key`` holds a nested table (structure.flaperon), whose keys are set and swept
    with their table."""
    model = section_model(section)
    f = model.model_fields.get(key) if model is not None else None
    return f is not None and table_fields(f.annotation) is not None


def section_model(section: str) -> type[BaseModel] | None:
    """The model of a case section (``[structure]``, which is optional, unwrapped), None if there is none."""
    f = Case.model_fields.get(section)
    if f is None:
        return None
    tp = f.annotation
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        tp = next(a for a in typing.get_args(tp) if a is not type(None))
    return tp  # type: ignore[return-value]


def reference() -> list[tuple[str, str, str, str, str]]:
    """(key, default, unit, allowed, description) for every case key: the case-file reference."""
    rows = []
    for section in Case.model_fields:
        model = section_model(section)
        for key, f in model.model_fields.items():  # type: ignore[union-attr]
            default = "required" if f.is_required() else ("unset" if f.default is None else repr(f.default))
            extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
            rows.append((f"{section}.{key}", default, str(extra.get("unit", "")), _allowed(f),
                         f.description or ""))
    return rows


def reference_markdown() -> str:
    """The case-file reference as a Markdown table (``docs/cases.md`` is this, kept in sync by a test)."""
    lines = ["| key | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    for key, default, unit, allowed, desc in reference():
        cells = (f"`{key}`", default, unit, allowed, desc)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
