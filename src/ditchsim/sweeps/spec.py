"""The sweep specification: a base case, axes over case keys, a design, the metrics to collect.

A SPEC is a TOML file (or the name of a bundled one, ``ditchsim.sweeps.bundled``)::

    [sweep]
    name = "plate_speeds"                 # default output directory: sweeps/<name>
    description = "30 deg plate, forward and downward speed"
    base = "plate30_inclined"             # a bundled case name, or a case file (relative to this file)
    set = ["numerics.dx=0.01"]            # overrides of the base case shared by every point
    design = "grid"                       # grid: every combination | zip: the axes side by side |
                                          # lhs: Latin hypercube of `samples` points (scipy.stats.qmc)
    metrics = ["Fy_peak", "C_alpha_eff"]  # see ditchsim.sweeps.metrics
    threads_per_run = 1                   # Numba threads of each run (one worker runs one run at a time)

    [axes]
    "motion.vx" = [40.0, 55.0, 70.0]                    # a list of values
    "motion.vy" = {start = 1.0, stop = 25.0, num = 6}   # num values from start to stop, both included
    "body.alpha_deg" = {start = 10, stop = 60, step = 10}  # start, start + step, ... up to stop included
    # with design = "lhs": "motion.vx" = {low = 40.0, high = 75.0}

Everything is checked before any run starts (:func:`load_spec`, :func:`build_points`): an unknown key in the
spec or among the axes, an empty axis, a design the axes do not fit, and a value out of range for its key
(every point's case is validated by the case schema) are refused with one line naming the key and the
value. Two points that are the same case are refused too (each point is a run directory keyed by its case
hash, and a sweep.csv row per run directory). What a point's run would refuse when it starts (its layout,
its memory, its body) is checked next, by :mod:`ditchsim.sweeps.preflight`, before any run.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import tomli_w
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ditchsim.cases import Case, case_hash, load_case, parse_override
from ditchsim.cases.schema import holds_table
from ditchsim.errors import InputError
from ditchsim.sph.ensure import run_keys

__all__ = ["Point", "SweepSection", "SweepSpec", "build_points", "bundled_sweeps", "load_spec"]

BUNDLED = Path(__file__).resolve().parent / "bundled"
#: more points than this is refused (a typo in a step, not a study)
MAX_POINTS = 100_000


class SweepSection(BaseModel):
    """``[sweep]`` of a SPEC."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str = Field(..., min_length=1, max_length=100, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$",
                      description="Sweep name (letters, digits, _ . -): the default output directory sweeps/<name>")
    description: str = Field("", description="One line on what the sweep asks")
    base: str = Field(..., min_length=1, description="Base case: bundled name or case file (relative to SPEC)")
    set: list[str] = Field(default_factory=list, description="section.key=value overrides of every point")
    design: Literal["grid", "zip", "lhs"] = Field("grid", description="grid | zip | lhs")
    samples: int = Field(0, ge=0, le=MAX_POINTS, description="Points of a Latin hypercube (design lhs)")
    seed: int = Field(0, ge=0, description="Seed of the Latin hypercube (design lhs)")
    metrics: list[str] = Field(default_factory=lambda: ["Fy_peak"], description="Metrics of sweep.csv")
    threads_per_run: int = Field(1, ge=1, le=1024, description="Numba threads of each run")


@dataclass(frozen=True)
class Axis:
    """One swept case key: its values (grid, zip) or its bounds (lhs)."""

    key: str  # section.key
    values: tuple[Any, ...] = ()
    bounds: tuple[float, float] | None = None  # lhs


@dataclass(frozen=True)
class SweepSpec:
    """A validated SPEC."""

    sweep: SweepSection
    axes: tuple[Axis, ...]
    path: Path | None  # the SPEC file (None: built in Python)

    @property
    def name(self) -> str:
        return self.sweep.name

    def as_dict(self) -> dict[str, Any]:
        """The SPEC as TOML data (what a SPEC file holding it would say)."""
        axes: dict[str, Any] = {}
        for a in self.axes:
            axes[a.key] = {"low": a.bounds[0], "high": a.bounds[1]} if a.bounds is not None else list(a.values)
        return {"sweep": self.sweep.model_dump(mode="python"), "axes": axes}

    def base_path(self) -> str:
        """The base case as :func:`ditchsim.cases.load_case` takes it (a file relative to the SPEC)."""
        b = self.sweep.base
        if self.path is not None and (b.endswith(".toml") or "/" in b):
            p = Path(b)
            return str(p if p.is_absolute() else self.path.parent / p)
        return b


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its number, the axis values, and the validated case it runs."""

    index: int
    values: dict[str, Any]
    case: Case
    hash: str  # ditchsim.cases.case_hash: the physics (what a checkpoint must match)
    key: str  # the physics and the [run] keys that decide what the run writes (ditchsim.sph.ensure.run_keys)

    @property
    def dirname(self) -> str:
        """Its run directory under DIR/runs: the case name and 12 hex digits of :attr:`key`."""
        return f"{self.case.case.name}-{self.key[:12]}"


def _where(src: str, what: str) -> str:
    return f"{src}: {what}"


def _toml_value(value: Any) -> str:
    """A value as TOML text on one line (a table as an inline table: ``--set`` reads one line)."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def override_text(key: str, value: Any) -> str:
    """``key=value`` as ``--set`` takes it, the value written as TOML."""
    return f"{key}={_toml_value(value)}"


def _check_key(src: str, key: Any) -> str:
    if not isinstance(key, str):
        raise InputError(_where(src, f"axis key {key!r} must be a string section.key"))
    parts = key.split(".")
    if len(parts) == 3 and parts[2] and holds_table(parts[0], parts[1]):  # the axis takes the whole table
        table = f"{parts[0]}.{parts[1]}"
        raise InputError(_where(src, f"[axes] {key!r}: a key of the table {table} is swept with its table, "
                                     f'"{table}" = [{{{parts[2]} = ...}}, {{{parts[2]} = ...}}] (each replaces the '
                                     "base case's table whole)"))
    probe = f"{key}=0"
    try:
        parse_override(probe)
    except InputError as exc:
        raise InputError(_where(src, f"[axes] {str(exc).removeprefix(f'--set {probe!r}: ')}")) from None
    return key


def _number(src: str, key: str, name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(_where(src, f"axes.{key}.{name} = {v!r}: must be a finite number"))
    return float(v)


def _check_span(src: str, key: str, lo_name: str, lo: float, hi_name: str, hi: float) -> None:
    """``hi - lo`` must be a finite float (an axis from -1e308 to 1e308 would make inf values)."""
    if not math.isfinite(hi - lo):
        raise InputError(_where(src, f"axes.{key}: {hi_name} - {lo_name} = {hi:g} - {lo:g} overflows a float; "
                                     "allowed: a range whose width is finite"))


def _tidy(v: float) -> float:
    """A range value rounded to 12 significant digits: 0.1 + 2 x 0.1 is the 0.3 a list would give (the same
    case, the same run directory)."""
    return float(f"{v:.12g}")


def _axis(src: str, key: str, raw: Any, design: str) -> Axis:
    key = _check_key(src, key)
    if isinstance(raw, list):
        if not raw:
            raise InputError(_where(src, f"axes.{key} is empty: give at least one value"))
        if design == "lhs":
            raise InputError(_where(src, f"axes.{key} is a list, but design = 'lhs' needs {{low, high}}"))
        return Axis(key, tuple(raw))
    if not isinstance(raw, dict):
        if design == "lhs":
            raise InputError(_where(src, f"axes.{key} = {raw!r}: design = 'lhs' needs {{low, high}} (a fixed "
                                         "value goes into sweep.set)"))
        return Axis(key, (raw,))  # one value
    given = set(raw)
    forms = ({"start", "stop", "num"}, {"start", "stop", "step"}, {"low", "high"})
    if given not in forms:
        raise InputError(_where(src, f"axes.{key} = {raw!r}: allowed a list, {{start, stop, num}}, "
                                     "{start, stop, step} or (design lhs) {low, high}"))
    if given == {"low", "high"}:
        if design != "lhs":
            raise InputError(_where(src, f"axes.{key} = {{low, high}} needs design = 'lhs' (it is {design!r})"))
        lo, hi = (_number(src, key, n, raw[n]) for n in ("low", "high"))
        if not hi > lo:
            raise InputError(_where(src, f"axes.{key}: high = {hi:g} must be > low = {lo:g}"))
        _check_span(src, key, "low", lo, "high", hi)
        return Axis(key, (), (lo, hi))
    if design == "lhs":
        raise InputError(_where(src, f"axes.{key}: design = 'lhs' needs {{low, high}}"))
    start, stop = (_number(src, key, n, raw[n]) for n in ("start", "stop"))
    _check_span(src, key, "start", start, "stop", stop)
    if "num" in raw:
        num = raw["num"]
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_POINTS:
            raise InputError(_where(src, f"axes.{key}.num = {num!r}: must be an integer in [1, {MAX_POINTS}]"))
        if num == 1:
            if start != stop:
                raise InputError(_where(src, f"axes.{key}: num = 1 needs start = stop"))
            return Axis(key, (start,))
        return Axis(key, tuple(_tidy(start + (stop - start) * i / (num - 1)) for i in range(num)))
    step = _number(src, key, "step", raw["step"])
    if not step > 0 or stop < start:
        raise InputError(_where(src, f"axes.{key}: a range needs step > 0 and stop >= start "
                                     f"(start = {start:g}, stop = {stop:g}, step = {step:g})"))
    # the count as a float first: a tiny step overflows it to inf (refused here, never made an int or a tuple)
    count = (stop - start) / step + 1
    n = int(math.floor(count - 1 + 1e-9)) + 1 if count <= 10 * MAX_POINTS else None
    if n is None or n > MAX_POINTS:
        many = f"{n}" if n is not None else (f"{count:.3g}" if math.isfinite(count) else "more than 1e308")
        raise InputError(_where(src, f"axes.{key}: start = {start:g}, stop = {stop:g}, step = {step:g} gives "
                                     f"{many} values; allowed at most {MAX_POINTS}"))
    return Axis(key, tuple(_tidy(start + i * step) for i in range(n)))


def _pydantic_line(src: str, exc: ValidationError) -> str:
    e = exc.errors()[0]
    loc = ".".join(str(p) for p in e.get("loc", ()))
    if e.get("type") == "extra_forbidden":
        return _where(src, f"unknown key sweep.{loc} (allowed in [sweep]: {', '.join(SweepSection.model_fields)})")
    if e.get("type") == "missing":
        return _where(src, f"missing required key sweep.{loc}")
    return _where(src, f"sweep.{loc} = {e.get('input')!r}: {e.get('msg', 'invalid')}")


def bundled_sweeps() -> list[str]:
    """Names of the bundled sweep SPECs."""
    return sorted(p.stem for p in BUNDLED.glob("*.toml"))


def spec_from_dict(data: dict[str, Any], src: str = "sweep", path: Path | None = None) -> SweepSpec:
    """Validate a parsed SPEC (see the module docstring); InputError, one line, on any problem."""
    if not isinstance(data, dict):
        raise InputError(_where(src, "a SPEC is a TOML table with [sweep] and [axes]"))
    extra = set(data) - {"sweep", "axes"}
    if extra:
        raise InputError(_where(src, f"unknown section [{sorted(extra)[0]}] (allowed: [sweep], [axes])"))
    if "sweep" not in data:
        raise InputError(_where(src, "missing section [sweep]"))
    try:
        sec = SweepSection.model_validate(data["sweep"])
    except ValidationError as exc:
        raise InputError(_pydantic_line(src, exc)) from None
    for s in sec.set:
        try:
            parse_override(s)
        except InputError as exc:
            raise InputError(_where(src, f"sweep.set: {exc}")) from None
    from ditchsim.sweeps.metrics import METRICS

    for m in sec.metrics:
        if m not in METRICS:
            raise InputError(_where(src, f"sweep.metrics: unknown metric {m!r} (allowed: {', '.join(METRICS)})"))
    raw_axes = data.get("axes", {})
    if not isinstance(raw_axes, dict) or not raw_axes:
        raise InputError(_where(src, "[axes] is missing or empty: give at least one swept key"))
    axes = tuple(_axis(src, k, v, sec.design) for k, v in raw_axes.items())
    if sec.design == "zip":
        sizes = {a.key: len(a.values) for a in axes}
        if len(set(sizes.values())) > 1:
            raise InputError(_where(src, "design = 'zip' needs axes of one length; they have "
                                         + ", ".join(f"{k}: {n}" for k, n in sizes.items())))
    if sec.design == "lhs" and sec.samples < 1:
        raise InputError(_where(src, f"sweep.samples = {sec.samples}: design = 'lhs' needs samples >= 1"))
    if sec.design == "grid" and math.prod(len(a.values) for a in axes) > MAX_POINTS:
        raise InputError(_where(src, f"the grid has more than {MAX_POINTS} points"))
    return SweepSpec(sec, axes, path)


def load_spec(spec: str | Path | dict[str, Any]) -> SweepSpec:
    """A SPEC from a file, a bundled name (``ditchsim.sweeps.bundled``) or a dict; validated."""
    if isinstance(spec, dict):
        return spec_from_dict(spec)
    p = Path(spec)
    if not p.is_file():
        if str(spec).endswith(".toml") or p.parent != Path("."):
            raise InputError(f"sweep SPEC {str(spec)!r} does not exist")
        if str(spec) not in bundled_sweeps():
            raise InputError(f"sweep SPEC {str(spec)!r} is neither a file nor a bundled sweep "
                             f"(bundled: {', '.join(bundled_sweeps()) or 'none'})")
        p = BUNDLED / f"{spec}.toml"
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot be read ({exc})") from None
    return spec_from_dict(data, p.name, p.resolve())


def _design_values(spec: SweepSpec) -> list[dict[str, Any]]:
    axes = spec.axes
    d = spec.sweep.design
    if d == "grid":
        return [dict(zip((a.key for a in axes), combo, strict=True))
                for combo in itertools.product(*(a.values for a in axes))]
    if d == "zip":
        return [dict(zip((a.key for a in axes), combo, strict=True))
                for combo in zip(*(a.values for a in axes), strict=True)]
    from scipy.stats import qmc

    unit = qmc.LatinHypercube(d=len(axes), seed=spec.sweep.seed).random(spec.sweep.samples)
    lo = [a.bounds[0] for a in axes]  # type: ignore[index]
    hi = [a.bounds[1] for a in axes]  # type: ignore[index]
    scaled = qmc.scale(unit, lo, hi)
    return [{a.key: float(row[j]) for j, a in enumerate(axes)} for row in scaled]


def _idle_axes(base, sets: list[str], values: dict, case) -> set[str]:
    """The axis keys of one point (its ``case``, loaded from ``base`` and ``sets``) that the case does not use
    (:func:`ditchsim.cases.unused_keys`: a wedge's half width for a plate, a drop's mass for a prescribed
    motion, ...)."""
    from ditchsim.cases import unused_keys

    unused = set(unused_keys(base, sets, case=case))
    return {k for k in values if k in unused}


def _check_axes_used(points: list[Point], idle: list[set[str]], src: str) -> None:
    """Refuse an axis whose key no point's case uses: its points would all run the same simulation under
    different names (one a point uses, as a drop's mass beside a motion.kind axis, is kept)."""
    never = set.intersection(*idle) if idle else set()
    if never:
        p = points[0]
        shown = ", ".join(f"{k} = {p.values[k]!r}" for k in sorted(never))
        raise InputError(_where(src, f"point 0 ({shown}): not used by this case nor by any other point (the "
                                     "keys `ditchsim run` notes as unused), so the points would be the same run "
                                     "under different names; sweep a key the case uses"))


def build_points(spec: SweepSpec) -> list[Point]:
    """Every point of ``spec`` with its validated case (InputError, one line, naming the first bad point)."""
    src = spec.path.name if spec.path is not None else "sweep"
    base = spec.base_path()
    points: list[Point] = []
    idle: list[set[str]] = []
    runs: list[str] = []  # what makes each point's run: its case without the axis values it does not use
    seen: dict[str, int] = {}
    for i, values in enumerate(_design_values(spec)):
        sets = [*spec.sweep.set, *(override_text(k, v) for k, v in values.items())]
        try:
            case = load_case(base, sets)
        except InputError as exc:
            shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise InputError(_where(src, f"point {i} ({shown}): {exc}")) from None
        idle.append(_idle_axes(base, sets, values, case))
        h = case_hash(case)
        key = hashlib.sha256((h + json.dumps(run_keys(case), sort_keys=True)).encode()).hexdigest()
        # the same run: the same case once the axis values it does not use are left out (a drop's mass beside
        # motion.kind = 'prescribed' makes no other run)
        same = case if not idle[-1] else load_case(base, [*spec.sweep.set, *(override_text(k, v) for k, v in
                                                                           values.items() if k not in idle[-1])])
        runs.append(key if same is case else hashlib.sha256((case_hash(same) + json.dumps(
            run_keys(same), sort_keys=True)).encode()).hexdigest())
        points.append(Point(i, values, case, h, key))
    _check_axes_used(points, idle, src)  # an axis no point uses, named as such before the pairs it makes
    for p, unused, run in zip(points, idle, runs, strict=True):
        if run in seen:
            why = (f": {', '.join(sorted(unused))} not used by point {p.index}'s case" if unused
                   else " (repeated axis values)")
            raise InputError(_where(src, f"points {seen[run]} and {p.index} are the same run{why}"))
        seen[run] = p.index
    from ditchsim.sweeps.metrics import check_metrics

    for p in points:
        check_metrics(spec.sweep.metrics, p.case, f"{src}: point {p.index}" if len(points) > 1 else src)
    return points
