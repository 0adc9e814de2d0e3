"""Run the points of a sweep on a Dask cluster and write DIR/sweep.csv.

::

    DIR/
      sweep.toml     the SPEC as given
      sweep.csv      one row per point: point, the axis values, the metrics, status, outcome, run_dir,
                     case_hash, code, message (rewritten atomically as points finish)
      runs/          one ordinary run directory per point, <case name>-<point key> (the case hash and the
                     [run] keys, Point.key), reused when the sweep is run again (the rule of ditchsim.sph.ensure)

Each point is one Dask task. A finished run is reused, an interrupted one (Ctrl-C, a worker killed)
resumes from its checkpoint; a failing point is reported in its row and the others go on. sweep.csv lists
each point exactly once, whatever happened to the workers: rows are keyed by point, and a task that the
scheduler gave to a second worker after the first died reports once.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from ditchsim.cases import validate_case
from ditchsim.errors import InputError
from ditchsim.io.atomic import atomic_write_text
from ditchsim.sweeps.metrics import collect, columns
from ditchsim.sweeps.spec import Point, SweepSpec, build_points

__all__ = ["PointTask", "SweepResult", "estimate_point", "run_point", "run_sweep", "sweep_columns"]

#: particle-updates per second of one Numba thread, for --dry-run's time estimate: the dam break of issue 9
#: on one thread of the project's 2-core machine, 23,018 particles x 3,153 steps in 47.8 s
UPDATES_PER_THREAD_S = 1.5e6
#: steps per acoustic estimate t_end c0 / (CFL h): the viscous term of the step limit (the demo: 5,121
#: steps for 4,667 estimated)
STEP_FACTOR = 1.1


@dataclass(frozen=True)
class PointTask:
    """What a worker needs to make one point's run (plain data: it travels to the worker)."""

    index: int
    case_data: dict[str, Any]
    path: str
    metrics: tuple[str, ...]
    threads: int = 1
    retry_failed: bool = False
    reuse_any: bool = False


def run_point(task: PointTask) -> dict[str, Any]:
    """On a worker: ensure the point's run (reuse, resume or run), then read its metrics. Never raises for a
    run that fails: the row says ``failed`` with the reason."""
    from ditchsim.io.rundir import RunDir
    from ditchsim.provenance import code_label
    from ditchsim.sph.ensure import ensure_run_dir
    from ditchsim.sweeps.cluster import set_task_threads, worker_memory_limit

    set_task_threads(task.threads)
    case = validate_case(task.case_data, source=f"point {task.index}")
    e = ensure_run_dir(case, task.path, retry_failed=task.retry_failed, reuse_any=task.reuse_any,
                       memory_limit=worker_memory_limit())
    row: dict[str, Any] = {"point": task.index, "status": "completed" if e.ok else "failed",
                           "outcome": e.status, "code": code_label(e.code), "message": e.message,
                           "wall_s": e.wall_s}
    if e.ok:
        try:
            summary = RunDir(Path(task.path)).read_summary()
        except (OSError, ValueError, InputError) as exc:
            return {**row, "status": "failed", "message": f"summary.json could not be read: {exc}"}
        values, problems = collect(list(task.metrics), Path(task.path), case, summary)
        row.update(values)
        if problems:
            row["message"] = "; ".join([*([e.message] if e.message else []), *problems])
    return row


def sweep_columns(spec: SweepSpec) -> list[str]:
    """sweep.csv's header: point, axes with units, metrics, then the bookkeeping columns."""
    from ditchsim.cases import _unit

    axes = [f"{a.key} [{_unit(*a.key.split('.', 1)) or '-'}]" for a in spec.axes]
    return ["point", *axes, *columns(spec.sweep.metrics), "status", "outcome", "run_dir", "case_hash", "code",
            "message"]


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.10g}"
    return str(v)


def _write_csv(path: Path, header: list[str], rows: list[dict[str, Any]]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in header])
    atomic_write_text(path, buf.getvalue())


@dataclass
class SweepResult:
    """A finished (or interrupted) sweep: its points, one row per point, and where they are."""

    out: Path
    points: list[Point]
    rows: list[dict[str, Any]]
    header: list[str] = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def csv(self) -> Path:
        return self.out / "sweep.csv"

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r.get("status") != "completed"]

    def column(self, name: str) -> list[Any]:
        """One column of sweep.csv by its header name, in point order."""
        return [r.get(name) for r in self.rows]


def _row_base(p: Point, spec: SweepSpec, header: list[str]) -> dict[str, Any]:
    base: dict[str, Any] = {"point": p.index, "run_dir": f"runs/{p.dirname}", "case_hash": p.hash}
    for a, col in zip(spec.axes, header[1:1 + len(spec.axes)], strict=True):
        base[col] = p.values[a.key]
    return base


def estimate_point(p: Point, threads: int = 1) -> dict[str, float]:
    """Particles, memory [bytes], steps and time [s] a point's run is expected to need (nothing is run), and
    the layout's body particles (``n_body``) and neighbour cells (``cells``)."""
    from ditchsim.sph.layout import count_cells, count_particles, plan_layout
    from ditchsim.sph.simulation import Simulation, sound_speed_for

    case = p.case
    lay = plan_layout(case)
    counts = count_particles(lay)
    n = sum(counts)
    c0 = sound_speed_for(case, lay).c0
    steps = STEP_FACTOR * lay.t_end * c0 / (float(case.numerics.cfl) * lay.h)
    return {"particles": n, "memory": float(Simulation.estimate_memory(case)), "steps": steps,
            "time": n * steps / (UPDATES_PER_THREAD_S * threads), "c0": c0, "n_body": counts[2],
            "cells": count_cells(lay), "strip": float(lay.strip is not None)}


def run_sweep(spec: SweepSpec, out: str | Path, *, client=None, scheduler: str | None = None,
              workers: int | None = None, reuse_any: bool = False, retry_failed: bool = False,
              progress: bool = True, console=None) -> SweepResult:
    """Run every point of ``spec`` into ``out`` on a Dask cluster (``client``, or one to ``scheduler``, or a
    LocalCluster of ``workers``) and write ``out/sweep.csv``; see the module docstring."""
    from rich.console import Console

    from ditchsim.sweeps import preflight as pf
    from ditchsim.sweeps.cluster import check_cluster_options, check_shared, open_client, run_tasks

    console = console or Console(highlight=False)
    check_cluster_options(scheduler, workers)
    points = build_points(spec)  # every point validated before anything is written or run
    out = Path(out)
    # every point that would be refused when its run starts (its layout, its memory, its body) is refused now,
    # in one line, before anything is written or run (ditchsim.sweeps.preflight; --dry-run checks the same)
    chk = pf.check_sweep(spec, points, out, retry_failed=retry_failed, reuse_any=reuse_any)
    threads = chk.threads
    local = client is None and scheduler is None
    n_local = None
    if local:  # checked before the cluster starts; it gets no more workers than the points to simulate
        n_local, _ = pf.check_local(chk, workers)

    def prepare() -> None:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "sweep.toml", spec.path.read_text(encoding="utf-8") if spec.path is not None
                          else "# the SPEC, given from Python\n" + tomli_w.dumps(spec.as_dict()))

    if local:
        prepare()
    header = sweep_columns(spec)
    rows: dict[int, dict[str, Any]] = {}
    t0 = time.perf_counter()
    tasks = [PointTask(p.index, p.case.model_dump(mode="python"), str((out / "runs" / p.dirname).resolve()),
                       tuple(spec.sweep.metrics), spec.sweep.threads_per_run, retry_failed, reuse_any)
             for p in points]

    def flush() -> None:
        _write_csv(out / "sweep.csv", header, [rows[i] for i in sorted(rows)])

    def done(i: int, result: dict | None, error: BaseException | None) -> tuple[bool, str]:
        p = points[i]
        row = _row_base(p, spec, header)
        if error is None:
            row.update(result)
        else:  # the cluster gave up on the task (KilledWorker) or the task crashed
            row.update(status="failed", outcome="failed", message=f"{type(error).__name__}: {error}")
        rows[p.index] = row
        flush()
        ok = row["status"] == "completed"
        if not ok:
            console.print(f"[red]point {p.index} failed[/red]: {row.get('message', '')}")
        return ok, f"point {p.index} {row['outcome']}"

    try:
        with open_client(scheduler, n_local, threads, client) as c:
            if not local:  # the cluster's workers say what memory a run gets
                limit = pf.cluster_memory_limit(c)
                pf.check_fits(chk.simulated, chk.estimates, limit, chk.src)
                if limit.bytes is None and chk.simulated:
                    console.print(f"memory: {limit.where}")
                prepare()
            check_shared(c, out / "runs")
            run_tasks(c, run_point, tasks, done, title="sweep", console=console, progress=progress)
    except KeyboardInterrupt:
        if (out / "runs").is_dir():
            flush()  # the points finished so far; running ones keep their checkpoints
        where = ("the local workers stopped with it" if local else
                 "runs already started on the cluster's workers go on to their end")
        console.print(f"sweep {spec.name} interrupted: {len(rows)} of {len(points)} points done ({where}); the "
                      "same command continues: finished runs are reused, interrupted ones resume")
        raise
    flush()
    return SweepResult(out, points, [rows[i] for i in sorted(rows)], header, time.perf_counter() - t0)
