"""Run the studies and write ``report.md`` (figures under ``figures/``, numbers under ``csv/``, headline
numbers in ``report.json``), all atomically. Runs live under ``runs/`` and are reused when the command is
run again (:mod:`ditchsim.reproduce.runner`).
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from ditchsim.errors import InputError, check_range
from ditchsim.io.atomic import atomic_write_text
from ditchsim.post import fits as an
from ditchsim.reproduce.plan import MODES, STUDIES, Mode, study_names
from ditchsim.reproduce.runner import Outcome, ensure_run
from ditchsim.reproduce.studies import STUDY_FUNCTIONS, Context, Section, required_runs

__all__ = ["NUMERICS_KEYS", "ReproduceResult", "reproduce", "resolve_mode", "resolve_studies"]

#: the numerical set-up every run must share (all of [numerics] but the spacing, and the c0 choice)
#: m, the coarsest spacing: the bundled plates (0.03 m thick) keep three particle rows, a full kernel support
MAX_DX = 0.01
NUMERICS_KEYS = ("h_over_dx", "kernel", "cfl", "artificial_viscosity", "density_diffusion", "shifting",
                 "pressure_floor", "c0_factor")


@dataclass
class ReproduceResult:
    """Where the report is, what became of each run and each study."""

    out: Path
    report: Path
    outcomes: list[Outcome]
    sections: list[Section]
    numerics: dict[str, object] = field(default_factory=dict)
    numerics_differ: list[str] = field(default_factory=list)

    @property
    def failed_runs(self) -> list[Outcome]:
        return [o for o in self.outcomes if o.status == "failed"]


def resolve_mode(mode: str, dx: float | None = None) -> Mode:
    """The :class:`Mode` named ``mode``; ``dx`` replaces its spacing, and the ladder becomes (dx, dx / 2)."""
    if mode not in MODES:
        raise InputError(f"mode {mode!r} is unknown; allowed: {', '.join(MODES)}")
    m = MODES[mode]
    if dx is None:
        return m
    dx = check_range("--dx", dx, 0.0, MAX_DX, lo_open=True)
    return replace(m, dx=float(dx), ladder=(float(dx), 0.5 * dx))


def resolve_studies(only: list[str] | None) -> list[str]:
    """Study names from ``--only`` (comma-separated or repeated); all of them when empty."""
    names = study_names()
    if not only:
        return names
    chosen = [s.strip() for item in only for s in item.split(",") if s.strip()]
    for s in chosen:
        if s not in names:
            raise InputError(f"--only {s!r}: no such study; allowed: {', '.join(names)}")
    return [n for n in names if n in chosen]


def _run_all(specs, runs_dir: Path, console, progress: bool, retry_failed: bool,
             simulate: bool) -> list[Outcome]:
    outcomes = []
    for i, spec in enumerate(specs, 1):
        console.print(f"[{i}/{len(specs)}] {spec.dirname}: {spec.command}")
        o = ensure_run(spec, runs_dir, console=console, progress=progress, retry_failed=retry_failed,
                       simulate=simulate)
        tail = f" in {o.wall_s:.1f} s" if o.status in ("ran", "resumed", "rerun") else ""
        console.print(f"[{i}/{len(specs)}] {spec.dirname}: {o.status}{tail}" + (f" ({o.message})" if o.message
                                                                                 else ""))
        outcomes.append(o)
    return outcomes


def _numerics(outcomes: list[Outcome]) -> tuple[dict[str, object], list[str]]:
    """The shared numerical set-up of the completed runs, and the keys on which runs differ."""
    from ditchsim.reproduce.data import RunData

    values: dict[str, set] = {k: set() for k in (*NUMERICS_KEYS, "sound_speed")}
    for o in outcomes:
        if not o.ok or any(v.startswith("numerics.") for v in o.spec.overrides):
            continue  # the resolution study's sound-speed check changes c0 on purpose
        case = RunData(o.spec, o.run_dir).case
        for k in NUMERICS_KEYS:
            values[k].add(str(getattr(case.numerics, k)))
        values["sound_speed"].add(str(case.water.sound_speed))
    shared = {k: (next(iter(v)) if len(v) == 1 else sorted(v)) for k, v in values.items() if v}
    differ = [k for k, v in values.items() if len(v) > 1]
    return shared, differ


_BUNDLED_DOMAIN = ("the bundled tanks: 0.5 m of water, about 0.3 m beyond the body (one more body length ahead "
                   "of a travelling one)")


def _setup_lines(mode: Mode, numerics: dict[str, object], differ: list[str]) -> list[str]:
    lines = ["## Numerical set-up (one for every study)", ""]
    if differ:
        lines += [f"**WARNING: the runs do not share one set-up; they differ in {', '.join(differ)}.**", ""]
    lines += ["| key | value |", "|---|---|"]
    lines += [f"| numerics.{k} | {v} |" for k, v in numerics.items() if k != "sound_speed"]
    lines += [f"| water.sound_speed | {numerics.get('sound_speed', 'auto')}: c0 = max(c0_factor x Wagner's "
              f"spray-root speed (pi/2) V0 cot(alpha), the speed at which rho c0 V0 exceeds Wagner's peak "
              f"pressure) |",
              f"| particle spacing dx | {mode.dx:g} m for every study; resolution ladder "
              f"{', '.join(f'{h:g}' for h in mode.ladder)} m |",
              f"| domain | {', '.join(mode.domain) if mode.domain else _BUNDLED_DOMAIN} |",
              "| spray | fluid particles below 0.5 rho0, or flown over the side walls, leave the simulation "
              "(counted in each run's summary.json) |",
              f"| linear range of a fit | from where Wagner's wetted length (pi/2) y / sin(alpha) spans "
              f"{an.MIN_WETTED_DX:g} dx (and at least {an.MIN_START_FRACTION:g} of the end) to "
              f"{an.EDGE_MARGIN:g} of the depth at which it reaches the chord, or the end of the run |", ""]
    lines += ["Gravity is off in every study (first impact: the Froude numbers are above 30), as in the "
              "bundled cases. Nothing is tuned per case: only the body angle, the speeds and dx change (and, in "
              "the resolution study's sound-speed check alone, c0).", ""]
    return lines


def _runs_lines(outcomes: list[Outcome]) -> list[str]:
    lines = ["## Runs", "", "Each is a bundled case; the command reruns it alone (add `--out DIR`).", "",
             "| run | command | particles | c0 [m/s] | steps | wall time [s] | spray out | status |",
             "|---|---|---|---|---|---|---|---|"]
    for o in outcomes:
        s = o.summary()
        spray = (int(s.get("excluded_particles", 0) or 0) + int(s.get("left_tank_particles", 0) or 0)) if s else 0
        wall = s.get("wall_time_s")
        lines.append(f"| {o.spec.dirname} | `{o.spec.command}` | {s.get('particles', '')} | "
                     f"{_num(s.get('c0'), '.0f')} | {s.get('steps', '')} | {_num(wall, '.1f')} | {spray} | "
                     f"{o.status}{': ' + o.message if o.message and not o.ok else ''} |")
    return lines + [""]


def _num(v, fmt: str) -> str:
    return format(v, fmt) if isinstance(v, int | float) and math.isfinite(v) else ""


def _section_lines(sec: Section) -> list[str]:
    lines = [f"## {sec.title} [{sec.paper}]", ""]
    if sec.missing:
        lines += ["Runs missing from this study (reported, the rest went on):", ""]
        lines += [f"- {m}" for m in sec.missing] + [""]
    lines += sec.lines
    if sec.csvs:
        lines += ["Numbers: " + ", ".join(f"`{p.parent.name}/{p.name}`" for p in sec.csvs), ""]
    return lines


def reproduce(out: str | os.PathLike[str], mode: str = "quick", only: list[str] | None = None,
              dx: float | None = None, *, progress: bool = True, retry_failed: bool = False,
              simulate: bool = True, console=None) -> ReproduceResult:
    """Run (or reuse) what the chosen studies need and write ``out/report.md``; see the module docstring.

    ``simulate=False`` writes the report from the runs that are complete, listing the others as missing.
    """
    from rich.console import Console

    from ditchsim import __version__

    console = console or Console(highlight=False)
    m = resolve_mode(mode, dx)
    names = resolve_studies(only)
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    specs = required_runs(names, m)
    console.print(f"ditchsim reproduce ({m.name}, dx = {m.dx:g} m): {len(specs)} runs for "
                  f"{', '.join(names)} -> {out_dir}")
    outcomes = _run_all(specs, out_dir / "runs", console, progress, retry_failed, simulate)
    ctx = Context(out_dir, m, {o.spec.dirname: o for o in outcomes})
    sections = []
    for study in STUDIES:
        if study.name not in names:
            continue
        sec = Section(study.name, study.title, study.paper)
        try:
            STUDY_FUNCTIONS[study.name](ctx, sec)
        except Exception as exc:  # one study's analysis must not cost the others their report
            sec.missing.append(f"the analysis failed: {type(exc).__name__}: {exc}")
        sections.append(sec)
    numerics, differ = _numerics(outcomes)
    wall = time.perf_counter() - t0
    sim_wall = sum(float(o.summary().get("wall_time_s") or 0.0) for o in outcomes if o.ok)
    n_fail = sum(o.status == "failed" for o in outcomes)
    n_missing = sum(o.status == "missing" for o in outcomes)
    lines = ["# Reproduction of Kamoulakos, 'Aspects of analysis and simulation of a flaperon ditching "
             "scenario', Sections IV-VI", "",
             f"ditchsim {__version__}, `ditchsim reproduce --{m.name}" + (f" --dx {m.dx:g}" if dx else "")
             + (f" --only {','.join(names)}" if only else "") + ("" if simulate else " --report-only")
             + f"`, {_dt.date.today().isoformat()}; "
             f"{len(outcomes)} runs ({sum(o.status == 'reused' for o in outcomes)} reused, {n_fail} failed"
             + (f", {n_missing} not run yet" if n_missing else "") + "); the runs took "
             f"{sim_wall:.0f} s of wall-clock time on this machine, this command {wall:.0f} s.", "",
             "Every figure of the paper's Sections IV-VI redrawn from our own SPH beside the closed-form "
             "theory, with the paper's fitted coefficients next to ours. Differences are SPH minus "
             "reference, over the reference.", ""]
    lines += _setup_lines(m, numerics, differ)
    for sec in sections:
        lines += _section_lines(sec)
    lines += _runs_lines(outcomes)
    report = out_dir / "report.md"
    atomic_write_text(report, "\n".join(lines) + "\n")
    metrics = {s.name: {k: (v if isinstance(v, float) and math.isfinite(v) else None) for k, v in s.metrics.items()}
               for s in sections}
    atomic_write_text(out_dir / "report.json", json.dumps(
        {"mode": m.name, "dx": m.dx, "ladder": list(m.ladder), "studies": names, "numerics": numerics,
         "numerics_differ": differ, "metrics": metrics,
         "runs": {o.spec.dirname: {"status": o.status, "message": o.message, "command": o.spec.command}
                  for o in outcomes}}, indent=2, default=str) + "\n")
    console.print(f"report: {report} ({wall:.0f} s; {n_fail} of {len(outcomes)} runs failed)")
    return ReproduceResult(out_dir, report, outcomes, sections, numerics, differ)
