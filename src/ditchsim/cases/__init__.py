"""Case files: load (bundled name or path), override with ``--set key=value``, validate, dump.

>>> from ditchsim.cases import load_case
>>> case = load_case("wedge30", ["numerics.dx=0.01"])
>>> case.numerics.dx
0.01

Every error in a case file or an override is an :class:`ditchsim.errors.InputError` with one line naming the
key, the value and what is allowed.
"""

from __future__ import annotations

import hashlib
import os
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import ValidationError

from ditchsim.cases.schema import Case, holds_table, section_model, table_fields
from ditchsim.errors import InputError

__all__ = ["Case", "bundled_path", "case_description", "case_hash", "dump_case", "list_cases", "load_case",
           "neighbour_skin",
           "parse_override", "unused_keys", "validate_case"]

_BUNDLED = Path(__file__).parent / "bundled"

# Setting one of these on the command line drops the other from the file: they are mutually exclusive.
_EXCLUSIVE = {"run.until_depth": "run.until_time", "run.until_time": "run.until_depth"}


def list_cases() -> list[str]:
    """Names of the bundled cases (``ditchsim run NAME``), sorted."""
    return sorted(p.stem for p in _BUNDLED.glob("*.toml"))


def bundled_path(name: str) -> Path:
    """Path of the bundled case file ``name`` (InputError if there is none)."""
    p = _BUNDLED / f"{name}.toml"
    if not p.is_file():
        raise InputError(f"case {name!r} is neither a file nor a bundled case "
                         f"(bundled: {', '.join(list_cases())})")
    return p


def case_description(name: str) -> str:
    """The one-line ``case.description`` of a bundled case."""
    return load_case(name).case.description


def _unit(section: str, key: str) -> str:
    model = section_model(section)
    if model is None or key not in model.model_fields:
        return ""
    return _field_unit(model.model_fields[key])


def _field_unit(f: Any) -> str:
    extra = getattr(f, "json_schema_extra", None)
    return extra.get("unit", "") if isinstance(extra, dict) else ""


def _shown_key(key: str) -> str:
    """A key as typed, or its repr when it holds spaces or unprintable characters (a newline in a key must
    not break the one-line error)."""
    return key if key.isprintable() and " " not in key else repr(key)


def _shown_value(value: Any, limit: int = 80) -> str:
    """repr of a value, cut to ``limit`` characters (a 10,000-element list stays a short line)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _range(section: str, key: str) -> str:
    """The numeric bounds of a key from the schema, e.g. '> 0, <= 1' (empty when it has none)."""
    model = section_model(section)
    return _field_range(None if model is None else model.model_fields.get(key))


def _field_range(f: Any) -> str:
    parts = []
    for m in getattr(f, "metadata", ()):
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(m, attr, None)
            if v is not None:
                parts.append(f"{sym} {v:g}")
    return ", ".join(parts)


def _located(loc: tuple, unknown: bool) -> tuple[str, str, Any, str, list[str]]:
    """What an error's ``loc`` names: (its key as typed, section.key or section.key.sub of a nested table,
    without list positions; where its key sits, '[section]' or 'structure.flaperon'; its Field; the keys
    allowed there). Past section.key, an int is a list position ([0]), a string a key of a nested table
    (``structure.flaperon.t_ply``; the last one is the unknown key itself when ``unknown``) or else a union
    branch tag, which is left out."""
    if len(loc) < 2:
        name = _shown_key(str(loc[0])) if loc else ""
        return name, name, None, "the case file", list(Case.model_fields)
    section, key = str(loc[0]), str(loc[1])
    model = section_model(section)
    field = None if model is None else model.model_fields.get(key)
    shown, base = f"{_shown_key(section)}.{_shown_key(key)}", f"{section}.{key}"
    where, allowed = f"[{section}]", list(model.model_fields) if model is not None else []
    table = None if field is None else table_fields(field.annotation)
    for k, part in enumerate(loc[2:], start=3):
        if isinstance(part, int):
            shown += f"[{part}]"
        elif table is not None and (part in table or (unknown and k == len(loc))):
            where, allowed = base, list(table)
            shown, base = f"{shown}.{_shown_key(str(part))}", f"{base}.{part}"
            field, table = table.get(str(part)), None
    return shown, base, field, where, allowed


# 'word' | float keys whose number must be > 0 (their validators); numerics.pressure_floor may be negative
_POSITIVE_OR_WORD = {"water.column_width", "water.sound_speed", "tank.width", "tank.height", "tank.clearance"}


def _allowed_keys(section: str) -> str:
    model = section_model(section)
    return ", ".join(model.model_fields) if model is not None else ""


def parse_override(text: str) -> tuple[str, str, Any]:
    """Split ``section.key=value`` into (section, key, value); the value is TOML, else a bare string.

    An unknown section or key is an InputError naming it and listing the allowed ones.
    """
    if "=" not in text:
        raise InputError(f"--set {text!r}: expected section.key=value, e.g. body.alpha_deg=15")
    path, raw = (s.strip() for s in text.split("=", 1))
    parts = path.split(".")
    if len(parts) == 3 and parts[2] and holds_table(parts[0], parts[1]):
        raise InputError(f"--set {text!r}: a key of the table {parts[0]}.{parts[1]} is set with its table: "
                         f"--set '{parts[0]}.{parts[1]}={{{parts[2]} = {raw}}}' (it replaces the file's table whole)")
    if len(parts) != 2 or not all(parts):
        raise InputError(f"--set {text!r}: the key must be section.key "
                         f"(sections: {', '.join(Case.model_fields)})")
    section, key = parts
    model = section_model(section)
    if model is None:
        raise InputError(f"--set {text!r}: unknown section {section!r} "
                         f"(allowed: {', '.join(Case.model_fields)})")
    if key not in model.model_fields:
        raise InputError(f"--set {text!r}: unknown key {_shown_key(f'{section}.{key}')} (allowed in "
                         f"[{section}]: {_allowed_keys(section)})")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word such as auto, none, wedge
    return section, key, value


def _apply_overrides(data: dict[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    parsed = [parse_override(o) for o in overrides]
    given = {f"{s}.{k}" for s, k, _ in parsed}
    for section, key, value in parsed:
        sec = data.setdefault(section, {})
        if not isinstance(sec, dict):
            raise InputError(f"[{section}] in the case file is not a table")
        sec[key] = value
        other = _EXCLUSIVE.get(f"{section}.{key}")
        if other is not None and other not in given:
            data.get("run", {}).pop(other.split(".")[1], None)
    return data


def _error_line(exc: ValidationError) -> str:
    """One line from a ValidationError: key path, value, and what is allowed (units and allowed keys)."""
    grouped: dict[str, list[dict[str, Any]]] = {}
    for e in exc.errors():
        key = _located(tuple(e.get("loc", ())), e.get("type") == "extra_forbidden")[0]
        grouped.setdefault(key, []).append(e)
    parts = []
    for key, errs in grouped.items():
        e = errs[0]
        kind = e.get("type", "")
        _, base, field, where, allowed = _located(tuple(e.get("loc", ())), kind == "extra_forbidden")
        unit = _field_unit(field)
        u = f" {unit}" if unit else ""
        if kind == "extra_forbidden":
            parts.append(f"unknown key {key} (allowed in {where}: {', '.join(allowed)})")
            continue
        if kind == "missing":
            parts.append(f"missing required key {key}{u}")
            continue
        inp = e.get("input")
        numeric = isinstance(inp, int | float) and not isinstance(inp, bool)
        shown = "" if isinstance(inp, dict) else f" = {_shown_value(inp)}{u if numeric else ''}"
        if len(errs) > 1:  # a union such as 'auto' | float: say every accepted form
            forms = []
            for x in errs:
                m = x.get("msg", "")
                if x.get("type") == "literal_error":
                    forms.append(m.removeprefix("Input should be "))
                elif "number" in m or "float" in x.get("type", ""):
                    forms.append("a finite number > 0" if base in _POSITIVE_OR_WORD else "a finite number")
                else:
                    forms.append(m.removeprefix("Value error, "))
            msg = "must be " + " or ".join(dict.fromkeys(forms))
        elif kind == "finite_number":  # inf or nan in a float key: say the range as well
            bounds = _field_range(field)
            msg = "must be a finite number" + (f" (allowed: {bounds})" if bounds else "")
        else:
            msg = e.get("msg", "invalid").removeprefix("Value error, ")
        parts.append(msg if not key or (not shown and key in msg) else f"{key}{shown}: {msg}")
    return "; ".join(parts)


def validate_case(data: dict[str, Any], source: str = "case") -> Case:
    """Validate a parsed TOML mapping into a :class:`Case` (InputError, one line, on any problem)."""
    try:
        return Case.model_validate(data)
    except ValidationError as exc:
        raise InputError(f"{source}: {_error_line(exc)}") from None


# Keys that only mean something for some bodies or motions: (the key that decides, the values it applies to)
_APPLIES_TO = {
    "body.deadrise_deg": ("body.shape", {"wedge"}), "body.half_width": ("body.shape", {"wedge"}),
    "body.alpha_deg": ("body.shape", {"plate", "flaperon"}), "body.length": ("body.shape", {"plate"}),
    "body.thickness": ("body.shape", {"plate", "strip"}), "body.points": ("body.shape", {"polygon"}),
    "body.line": ("body.shape", {"strip"}),
    "body.file": ("body.shape", {"mesh"}), "body.scale": ("body.shape", {"mesh"}),
    "motion.table": ("motion.kind", {"table"}), "motion.mass_per_span": ("motion.kind", {"free_drop"}),
    "motion.vx": ("motion.kind", {"prescribed", "free_drop"}),
    "motion.vy": ("motion.kind", {"prescribed", "free_drop"}),
    "body.span": ("case.dimension", {3}), "tank.span": ("case.dimension", {3}),
    "tank.z_low": ("case.dimension", {3}), "tank.z_high": ("case.dimension", {3}),
    **{f"structure.{k}": ("body.shape", {"strip"})
       for k in ("youngs_modulus", "poisson_ratio", "density", "plane", "clamped", "pinned")},
    **{f"structure.{k}": ("body.shape", {"flaperon"})
       for k in ("flaperon", "c_sigma", "criterion", "front_spar_height", "le_height", "te_closure_height",
                 "spar_plies", "te_closure_plies", "fastener_zone", "erode_rotation", "output_interval")},
}
# What a rigid flaperon (case.dimension = 3) reads of its [structure]: the section's outline, nothing of its plies
_RIGID_FLAPERON_READS = {"structure.flaperon", "structure.front_spar_height", "structure.le_height",
                         "structure.te_closure_height"}
# What a one-way section run (`ditchsim structure`: the flaperon under the theory pressure, no SPH water) reads
# besides [case], [body], [motion], [structure] and [loads]; and the keys that only it reads
_SECTION_READS = {"water.density", "numerics.dx", "run.until_depth", "run.until_time", "run.snapshots"}
_SECTION_ONLY = {"structure.output_interval", "loads.distribution", "loads.c_alpha"}


def _read(name_or_path: str | Path) -> tuple[Path, dict[str, Any]]:
    p = Path(name_or_path)
    if not p.is_file():
        if str(name_or_path).endswith(".toml") or p.parent != Path("."):  # a path, not a bundled name
            what = "is a directory, not a case file" if p.is_dir() else "does not exist"
            raise InputError(f"case file {str(name_or_path)!r} {what}")
        p = bundled_path(str(name_or_path))
    try:
        return p, tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text (byte {exc.start}); a case file is TOML in UTF-8") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot be read ({exc.strerror or exc})") from None


def unused_keys(name_or_path: str | Path, overrides: Iterable[str] = (), command: str = "run", *,
                case: Case | None = None) -> list[str]:
    """Keys given in the file or with ``--set`` that this case's body or motion does not use, in an SPH run
    (``command = 'run'``) or a one-way section run (``'structure'``: it reads no tank, numerics or physics, and
    names those keys when they come from ``--set``; the file itself may serve the SPH run as well).

    Not an error (a case file may keep a plate's keys while trying a wedge), but worth a note: a key that is
    silently ignored is usually a mistake (pyro2 reports unused parameters the same way). ``case``: the case
    :func:`load_case` made of the same arguments, when the caller has it (it is not read and validated again).
    """
    _, data = _read(name_or_path)
    data = _apply_overrides(data, overrides)
    case = case if case is not None else load_case(name_or_path, overrides)
    given = {".".join(parse_override(o)[:2]) for o in overrides}
    decided = {"body.shape": case.body.shape, "motion.kind": case.motion.kind, "case.dimension": case.case.dimension}
    out = []
    for section, table in data.items():
        if not isinstance(table, dict):
            continue
        for key in table:
            name = f"{section}.{key}"
            rule = _APPLIES_TO.get(name)
            if command == "structure" and section in ("water", "tank", "physics", "numerics", "run") \
                    and name not in _SECTION_READS:
                if name in given:  # the file may serve the SPH run too; a --set for the water is a slip
                    out.append(name)  # the one-way run has no SPH water
            elif command == "run" and name in _SECTION_ONLY:
                out.append(name)
            elif section == "structure" and case.body.shape == "flaperon" and case.case.dimension == 3 \
                    and name not in _RIGID_FLAPERON_READS:
                out.append(name)  # the 3D flaperon is rigid: only its outline's keys apply
            elif section == "motion" and case.body.shape == "none":
                out.append(f"{section}.{key}")  # no body: nothing moves
            elif rule is not None and decided[rule[0]] not in rule[1]:
                out.append(f"{section}.{key}")
    return out


def load_case(name_or_path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Load a case from a bundled name or a TOML path, apply ``--set`` overrides and validate it.

    Parameters
    ----------
    name_or_path : name of a bundled case (see :func:`list_cases`) or path of a TOML file.
    overrides : ``section.key=value`` strings; values are TOML (``15``, ``"auto"``, ``[[0,0],[1,0],[0,1]]``)
        or bare words (``auto``); setting ``run.until_time`` drops ``run.until_depth`` and vice versa.
    """
    p, data = _read(name_or_path)
    _anchor_mesh_file(data, p.parent)  # a file's body.file is relative to the file
    data = _apply_overrides(data, overrides)
    _anchor_mesh_file(data, Path.cwd())  # one typed with --set is relative to where it was typed
    return validate_case(data, source=p.name)


def _anchor_mesh_file(data: dict[str, Any], base: Path) -> None:
    """Make a relative ``body.file`` absolute from ``base``, so that the resolved case a run writes (and its
    resume, and ``ditchsim plot``) finds the surface from any working directory."""
    body = data.get("body")
    f = body.get("file") if isinstance(body, dict) else None
    if isinstance(f, str) and f.strip() and not Path(f).expanduser().is_absolute():
        body["file"] = os.path.abspath(os.path.join(base, os.path.expanduser(f)))


def dump_case(case: Case) -> str:
    """The case as TOML text (every key, defaults included; unset optional keys are left out)."""
    header = (f"# ditchsim resolved case {case.case.name!r}: every key with its value (SI units).\n"
              "# Keys and units: ditchsim.cases.schema. Load it again with `ditchsim run <this file>`.\n\n")
    return header + tomli_w.dumps(case.model_dump(mode="python", exclude_none=True))


def neighbour_skin(case: Case) -> float:
    """The skin of the 2D neighbour list's candidates in use, as a fraction of h (``numerics.neighbour_skin``):
    0 in 3D and without the list (``numerics.neighbour_list``), which have none."""
    if int(case.case.dimension) != 2 or not case.numerics.neighbour_list:
        return 0.0
    return float(case.numerics.neighbour_skin)


def case_hash(case: Case) -> str:
    """SHA-256 of everything that defines the physics (all but [run], the description and
    ``numerics.neighbour_list``, which changes the cost and not the numbers: tests/sph/test_listed_passes.py; its
    ``neighbour_skin`` changes the rounding and counts in 2D when the list is on and the skin not 0).

    A checkpoint stores it; a resume with a different physical case is refused, while the stop criterion
    and the outputs may change between the run and its resume. A run made before a key that does not change
    the numbers existed keeps its hash.
    """
    data = case.model_dump(mode="python", exclude_none=True)
    data.pop("run", None)
    data["case"].pop("description", None)
    data["case"].pop("name", None)
    data["numerics"].pop("neighbour_list", None)
    # the skin changes the rounding (the order of the sums), and only with the 2D list; without it (and in 3D)
    # the hash is the one of a run made before the skin existed
    if neighbour_skin(case) == 0.0:
        data["numerics"].pop("neighbour_skin", None)
    return hashlib.sha256(tomli_w.dumps(data).encode()).hexdigest()
