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
import traceback
from dataclasses import dataclass, field, replace
from pathlib import Path

from ditchsim.errors import InputError, check_range
from ditchsim.io.atomic import atomic_write_text
from ditchsim.post import fits as an
from ditchsim.provenance import code_identity, code_label
from ditchsim.reproduce.plan import MODES, STUDIES, Mode, study_names
from ditchsim.reproduce.runner import Outcome, ensure_run
from ditchsim.reproduce.studies import STUDY_FUNCTIONS, Context, Section, required_runs

__all__ = ["NUMERICS_KEYS", "ReproduceResult", "reproduce", "resolve_mode", "resolve_studies"]

#: the numerical set-up every run must share (all of [numerics] but the spacing, and the c0 choice)
#: m, the coarsest spacing: the c3d study's quick spacing, and the coarsest at which the 30 deg plate's C_alpha
#: was measured (0.660 +- 0.080 at dx = 0.02 m, the plate thickened to 0.06 m, against 0.660 +- 0.031 at 0.01 m)
MAX_DX = 0.02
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

    @property
    def failed_studies(self) -> list[Section]:
        """The studies whose analysis raised (their ``error`` says what)."""
        return [s for s in self.sections if s.failed]


def resolve_mode(mode: str, dx: float | None = None) -> Mode:
    """The :class:`Mode` named ``mode``; ``dx`` replaces its spacing, and the ladder becomes (dx, dx / 2)."""
    if mode not in MODES:
        raise InputError(f"mode {mode!r} is unknown; allowed: {', '.join(MODES)}")
    m = MODES[mode]
    if dx is None:
        return m
    dx = check_range("--dx", dx, 0.0, MAX_DX, lo_open=True)
    return replace(m, dx=float(dx), ladder=(float(dx), 0.5 * dx), dx_given=True)


def resolve_studies(only: list[str] | None) -> list[str]:
    """Study names from ``--only`` (comma-separated or repeated); all of them when empty."""
    names = study_names()
    if not only:
        return names
    chosen = [s.strip() for item in only for s in item.split(",") if s.strip()]
    if not chosen:
        raise InputError(f"--only {','.join(only)!r} names no study; allowed: {', '.join(names)}")
    for s in chosen:
        if s not in names:
            raise InputError(f"--only {s!r}: no such study; allowed: {', '.join(names)}")
    return [n for n in names if n in chosen]


def _run_all(specs, runs_dir: Path, console, progress: bool, retry_failed: bool, simulate: bool,
             cluster: dict | None = None, reuse_any: bool = False) -> list[Outcome]:
    if cluster is not None and simulate:
        return _run_on_cluster(specs, runs_dir, console, progress, retry_failed, reuse_any, **cluster)
    outcomes = []
    for i, spec in enumerate(specs, 1):
        console.print(f"[{i}/{len(specs)}] {spec.dirname}: {spec.command}")
        o = ensure_run(spec, runs_dir, console=console, progress=progress, retry_failed=retry_failed,
                       simulate=simulate, reuse_any=reuse_any)
        _say(console, o, f"[{i}/{len(specs)}]")
        outcomes.append(o)
    return outcomes


def _say(console, o: Outcome, where: str) -> None:
    tail = f" in {o.wall_s:.1f} s" if o.status in ("ran", "resumed", "rerun") else ""
    console.print(f"{where} {o.spec.dirname}: {o.status}{tail}" + (f" ({o.message})" if o.message else ""))


def ensure_on_worker(task: tuple) -> Outcome:
    """One reproduction run as a Dask task: the worker's thread count and memory limit, then
    :func:`ensure_run` (the same reuse rule as on one machine)."""
    from ditchsim.sweeps.cluster import set_task_threads, worker_memory_limit

    spec, runs_dir, retry_failed, reuse_any, threads = task
    set_task_threads(threads)
    return ensure_run(spec, runs_dir, progress=False, retry_failed=retry_failed, reuse_any=reuse_any,
                      memory_limit=worker_memory_limit())


def _run_on_cluster(specs, runs_dir: Path, console, progress: bool, retry_failed: bool, reuse_any: bool, *,
                    client=None, scheduler: str | None = None, workers: int | None = None,
                    threads: int = 1) -> list[Outcome]:
    """The runs as Dask tasks (ditchsim.sweeps.cluster): a LocalCluster of ``workers``, or ``scheduler``."""
    from ditchsim.sweeps.cluster import check_shared, open_client, run_tasks

    runs_dir = Path(runs_dir).resolve()
    runs_dir.mkdir(parents=True, exist_ok=True)
    outcomes: dict[int, Outcome] = {}

    def done(i: int, result, error) -> tuple[bool, str]:
        o = result if error is None else Outcome(specs[i], runs_dir / specs[i].dirname, "failed",
                                                  f"{type(error).__name__}: {error}")
        outcomes[i] = o
        _say(console, o, f"[{len(outcomes)}/{len(specs)}]")
        return o.ok, f"{o.spec.dirname} {o.status}"

    with open_client(scheduler, workers, threads, client) as c:
        check_shared(c, runs_dir)
        console.print(f"{len(specs)} runs on the Dask cluster at {c.scheduler.address}")
        run_tasks(c, ensure_on_worker, [(s, runs_dir, retry_failed, reuse_any, threads) for s in specs], done,
                  title="reproduce", console=console, progress=progress)
    return [outcomes[i] for i in range(len(specs))]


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


def _value(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _flat_case(case) -> dict[str, str]:
    """``section.key -> value`` of a resolved case, without its [case] identification and without the
    [body] keys that its shape does not use (their description names another shape, e.g. "(wedge)")."""
    from ditchsim.cases.schema import section_model

    shape = case.body.shape
    shapes = {"wedge", "plate", "polygon", "strip", "flaperon"}
    out: dict[str, str] = {}
    for section, values in case.model_dump().items():
        if section == "case" or values is None:  # an optional section the case has not
            continue
        fields = section_model(section).model_fields
        for k, v in values.items():
            desc = (fields[k].description or "").rstrip()
            if section in ("body", "structure") and desc.endswith(")"):
                applies = {w.strip() for w in desc[desc.rfind("(") + 1:-1].split(",")}
                if applies <= shapes and shape not in applies:
                    continue
            out[f"{section}.{k}"] = _value(v)
    return out


def _cases(outcomes: list[Outcome]) -> dict[str, object]:
    """The resolved case of every completed run, by run directory name."""
    from ditchsim.reproduce.data import RunData

    out = {}
    for o in outcomes:
        if o.ok:
            try:
                out[o.spec.dirname] = RunData(o.spec, o.run_dir).case
            except (InputError, OSError, ValueError):
                continue
    return out


def case_differences(cases: dict[str, object]) -> dict[str, dict[str, list[str]]]:
    """The keys whose values differ between the runs: ``key -> {value: [run, ...]}`` (only runs that use the
    key; the [case] identification aside)."""
    per_key: dict[str, dict[str, list[str]]] = {}
    for name, case in cases.items():
        for k, v in _flat_case(case).items():
            per_key.setdefault(k, {}).setdefault(v, []).append(name)
    order = _key_order()
    return {k: per_key[k] for k in sorted(per_key, key=lambda k: order.get(k, len(order))) if len(per_key[k]) > 1}


def _key_order() -> dict[str, int]:
    """``section.key -> position`` in the case schema (the order of the tables of a case file)."""
    from ditchsim.cases.schema import Case, section_model

    keys = [f"{sec}.{k}" for sec in Case.model_fields for k in section_model(sec).model_fields]
    return {k: i for i, k in enumerate(keys)}


def _differences_lines(cases: dict[str, object]) -> list[str]:
    diff = case_differences(cases)
    if not cases:
        return ["No run is complete: nothing to compare.", ""]
    if not diff:
        return [f"The {len(cases)} completed runs have the same resolved case (the [case] names aside).", ""]
    lines = [f"What differs between the {len(cases)} completed runs' resolved cases (every other key is the same "
             f"in all of them; the [case] names aside, and the [body] keys of another shape left out):", "",
             "| key | value (number of runs) | runs with a value that 3 or fewer runs have |", "|---|---|---|"]
    for k, vals in diff.items():
        order = sorted(vals.items(), key=lambda kv: (-len(kv[1]), kv[0]))
        few = [f"{v}: {', '.join(runs)}" for v, runs in order[1:] if len(runs) <= 3]
        lines.append(f"| {k} | {', '.join(f'{v} ({len(r)})' for v, r in order)} | {'; '.join(few)} |")
    return lines + [""]


def _gravity_line(cases: dict[str, object]) -> str:
    g: dict[str, int] = {}
    for c in cases.values():
        g[_value(float(c.physics.gravity))] = g.get(_value(float(c.physics.gravity)), 0) + 1
    if not g:
        return "Gravity: no run is complete."
    if len(g) == 1:
        return f"physics.gravity = {next(iter(g))} m/s^2 in all {len(cases)} completed runs."
    return "physics.gravity differs between the runs: " + ", ".join(f"{v} m/s^2 in {n}" for v, n in g.items()) + "."


def _range(v: list[float]) -> str:
    return f"{min(v):.2f}" if max(v) - min(v) < 0.005 else f"{min(v):.2f}-{max(v):.2f}"


def _domain_line(cases: dict[str, object]) -> str:
    """The domains of the runs, grouped by water depth and clearance, with the water around the body."""
    from ditchsim.reproduce.data import domain_of

    groups: dict[tuple[str, str], list] = {}
    for c in cases.values():
        try:
            d = domain_of(c)
        except (InputError, ValueError):
            continue
        groups.setdefault((_value(d.water_depth), d.clearance), []).append(d)
    parts = []
    for (depth, clear), ds in groups.items():
        beh = [d.behind for d in ds if math.isfinite(d.behind)]
        ahe = [d.ahead for d in ds if math.isfinite(d.ahead)]
        around = (f": {_range(beh)} m of water behind the body at the start, {_range(ahe)} m ahead of its end "
                  f"position" if beh and ahe else "")
        parts.append(f"water.depth = {depth} m, tank.clearance = {clear} ({len(ds)} runs){around}")
    return "; ".join(parts) if parts else "n/a"


def _dx_line(mode: Mode, outcomes: list[Outcome]) -> str:
    """The spacings the runs used, from their specs: the mode's for the studies, and any other with its runs."""
    other: dict[float, list[str]] = {}
    for o in outcomes:
        if o.spec.dx != mode.dx and o.spec.dx not in mode.ladder:
            other.setdefault(o.spec.dx, []).append(o.spec.key)
    extra = "".join(f"; {dx:g} m for {', '.join(keys)}" for dx, keys in sorted(other.items()))
    return f"{mode.dx:g} m for the studies; resolution ladder {', '.join(f'{h:g}' for h in mode.ladder)} m{extra}"


def _setup_lines(mode: Mode, numerics: dict[str, object], differ: list[str], outcomes: list[Outcome]) -> list[str]:
    cases = _cases(outcomes)
    head = ("## Numerical set-up (one for every study)" if not differ else
            "## Numerical set-up (the study runs do not share one)")
    lines = [head, ""]
    if differ:
        lines += [f"**WARNING: the runs do not share one set-up; they differ in {', '.join(differ)}.**", ""]
    lines += ["The numerical keys of the runs (those whose overrides set a numerics key aside: they are in the "
              "table of differences below):", "", "| key | value |", "|---|---|"]
    lines += [f"| numerics.{k} | {v} |" for k, v in numerics.items() if k != "sound_speed"]
    lines += [f"| water.sound_speed | {numerics.get('sound_speed', 'n/a')} (the c0 of each run is in the Runs "
              f"table, and why in its summary.json, c0_reason) |",
              f"| particle spacing dx | {_dx_line(mode, outcomes)} |",
              f"| domain | {_domain_line(cases)} |",
              "| spray | fluid particles below the solver's density bound, or flown over the side walls, leave the "
              "simulation (counted in each run's summary.json) |",
              f"| linear range of a fit | from where Wagner's wetted length (pi/2) y / sin(alpha) spans "
              f"{an.MIN_WETTED_DX:g} dx (and at least {an.MIN_START_FRACTION:g} of the end) to "
              f"{an.EDGE_MARGIN:g} of the depth at which it reaches the chord, or the end of the run |", ""]
    lines += [_gravity_line(cases), ""]
    lines += _differences_lines(cases)
    return lines


def _runs_lines(outcomes: list[Outcome]) -> list[str]:
    lines = ["## Runs", "", "Each is a bundled case; the command reruns it alone (add `--out DIR`).", "",
             "| run | command | particles | c0 [m/s] | steps | wall time [s] | spray out | status | code |",
             "|---|---|---|---|---|---|---|---|---|"]
    for o in outcomes:
        s = o.summary()
        spray = (int(s.get("excluded_particles", 0) or 0) + int(s.get("left_tank_particles", 0) or 0)) if s else 0
        wall = s.get("wall_time_s")
        lines.append(f"| {o.spec.dirname} | `{o.spec.command}` | {s.get('particles', '')} | "
                     f"{_num(s.get('c0'), '.0f')} | {s.get('steps', '')} | {_num(wall, '.1f')} | {spray} | "
                     f"{o.status}{': ' + o.message if o.message and not o.ok else ''} | "
                     f"{code_label(s.get('code')) if s else ''} |")
    return lines + [""]


def _code_line(outcomes: list[Outcome]) -> str:
    """Which code made the report's numbers: this code, or (runs reused with --reuse-any) which others."""
    mine = code_label(code_identity())
    made = {}
    for o in outcomes:
        if o.ok:
            label = code_label(o.code)
            made.setdefault(label, []).append(o.spec.dirname)
    other = {k: v for k, v in made.items() if k != mine}
    if not other:
        return f"Every run was made by this code, ditchsim {mine} (version + hash of the solver source)."
    return (f"This report is ditchsim {mine}; runs made by other code (reused with --reuse-any): "
            + "; ".join(f"{k}: {len(v)} runs ({', '.join(v[:3])}{', ...' if len(v) > 3 else ''})"
                        for k, v in sorted(other.items())) + ".")


def _num(v, fmt: str) -> str:
    return format(v, fmt) if isinstance(v, int | float) and math.isfinite(v) else ""


def _section_lines(sec: Section) -> list[str]:
    lines = [f"## {sec.title} [{sec.paper}]", ""]
    if sec.failed:
        lines += [f"**This study failed**: its analysis raised `{sec.error}`; it has no results.", ""]
    if sec.missing:
        lines += ["Runs missing from this study (reported, the rest went on):", ""]
        lines += [f"- {m}" for m in sec.missing] + [""]
    lines += sec.lines
    if sec.csvs:
        lines += ["Numbers: " + ", ".join(f"`{p.parent.name}/{p.name}`" for p in sec.csvs), ""]
    return lines


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def run_study(name: str, title: str, paper: str, ctx: Context, console=None) -> Section:
    """Run the analysis of study ``name``; an exception makes it a failed section (``Section.error``, one
    line; the traceback goes to the console) and the other studies go on."""
    sec = Section(name, title, paper)
    try:
        STUDY_FUNCTIONS[name](ctx, sec)
    except Exception as exc:  # one study's analysis must not cost the others their report
        sec.error = _one_line(exc)
        sec.lines, sec.figures, sec.csvs, sec.metrics, sec.verdicts = [], [], [], {}, {}
        if console is not None:
            console.print(f"study {name} failed: {sec.error}")
            console.print(traceback.format_exc(), markup=False, highlight=False)
    return sec


def reproduce(out: str | os.PathLike[str], mode: str = "quick", only: list[str] | None = None,
              dx: float | None = None, *, progress: bool = True, retry_failed: bool = False,
              simulate: bool = True, console=None, cluster: dict | None = None,
              reuse_any: bool = False) -> ReproduceResult:
    """Run (or reuse) what the chosen studies need and write ``out/report.md``; see the module docstring.

    ``simulate=False`` writes the report from the runs that are complete, listing the others as missing.
    ``cluster``: run on Dask, ``{"workers": N}`` (a LocalCluster), ``{"scheduler": ADDRESS}`` or
    ``{"client": Client}`` (:mod:`ditchsim.sweeps.cluster`); the same reuse rule either way. ``reuse_any``:
    reuse finished runs made by other code (the report's run table says which code made each run).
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
    outcomes = _run_all(specs, out_dir / "runs", console, progress, retry_failed, simulate, cluster, reuse_any)
    ctx = Context(out_dir, m, {o.spec.dirname: o for o in outcomes})
    sections = []
    for study in STUDIES:
        if study.name not in names:
            continue
        sections.append(run_study(study.name, study.title, study.paper, ctx, console))
    numerics, differ = _numerics(outcomes)
    wall = time.perf_counter() - t0
    sim_wall = sum(float(o.summary().get("wall_time_s") or 0.0) for o in outcomes if o.ok)
    n_fail = sum(o.status == "failed" for o in outcomes)
    n_missing = sum(o.status == "missing" for o in outcomes)
    parts = [p for p, studies in (("IV-VI", set(names) - {"fsi"}), ("IX-X", {"fsi"} & set(names))) if studies]
    lines = ["# Reproduction of Kamoulakos, 'Aspects of analysis and simulation of a flaperon ditching "
             f"scenario', Sections {' and '.join(parts)}", "",
             f"ditchsim {__version__}, `ditchsim reproduce --{m.name}" + (f" --dx {m.dx:g}" if dx else "")
             + (f" --only {','.join(names)}" if only else "") + ("" if simulate else " --report-only")
             + f"`, {_dt.date.today().isoformat()}; "
             f"{len(outcomes)} runs ({sum(o.status == 'reused' for o in outcomes)} reused, {n_fail} failed"
             + (f", {n_missing} not run yet" if n_missing else "") + "); the runs took "
             f"{sim_wall:.0f} s of wall-clock time on this machine, this command {wall:.0f} s.", "",
             _code_line(outcomes), "",
             "The paper's figures of the studies below redrawn from our own SPH beside the closed-form "
             "theory, with the paper's fitted coefficients next to ours. Differences are SPH minus "
             "reference, over the reference. A verdict against the paper weighs the difference against the "
             "uncertainty budget printed beside it, measured biases included; 'cannot tell' where a term of "
             "the budget is not measured.", ""]
    failed = [s for s in sections if s.failed]
    if failed:
        lines += [f"**{len(failed)} of {len(sections)} studies failed**: "
                  + "; ".join(f"{s.name} (`{s.error}`)" for s in failed) + ".", ""]
    lines += _setup_lines(m, numerics, differ, outcomes)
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
         "verdicts": {s.name: dict(s.verdicts) for s in sections if s.verdicts},
         "failed_studies": {s.name: s.error for s in failed},
         "code": code_identity(),
         "runs": {o.spec.dirname: {"status": o.status, "message": o.message, "command": o.spec.command,
                                   "code": o.summary().get("code")} for o in outcomes}}, indent=2, default=str) + "\n")
    console.print(f"report: {report} ({wall:.0f} s; {n_fail} of {len(outcomes)} runs failed"
                  + (f", {len(failed)} of {len(sections)} studies failed" if failed else "") + ")")
    return ReproduceResult(out_dir, report, outcomes, sections, numerics, differ)
