"""What a sweep checks of its points before any run: ``ditchsim sweep`` and its ``--dry-run`` alike.

:func:`ditchsim.sweeps.spec.build_points` validates every point's case against the schema. The checks here
are those a run makes before it allocates anything, made for every point up front, so that a point that
cannot run is refused (one line naming the point, exit code 2) instead of failing on a worker:

* the layout (:func:`ditchsim.sph.layout.plan_layout`: the body in its tank, the stop reachable, a structure's
  element rule) and the particle and cell counts the solver can number (:func:`~ditchsim.sph.layout.check_counts`);
* a body that holds no particle at the spacing (2D sections; a mesh body is filled on the water's lattice and
  is only counted by the run);
* the memory check of a single run (:func:`ditchsim.sph.run.check_memory`, with the solver's estimate
  ``Simulation.estimate_memory``), against the memory one run gets: on the local cluster, this machine's
  available memory shared by the workers that run at once; on a cluster (``--scheduler``, or a client given
  from Python), the largest limit its workers report per task (``memory_limit`` over ``nthreads``: what
  :func:`ditchsim.sweeps.cluster.worker_memory_limit` gives each run). Workers that report no limit are
  said to, and nothing is refused on memory.

Only the points a run would simulate (:func:`ditchsim.sph.ensure.plan_run`: run, rerun, resume) are held to
the memory, count and body checks: a finished run that is reused needs none. The local cluster gets no more
workers than there are such points (:func:`local_workers`), so the workers that run at once are the workers,
and each worker's own limit (Dask's: the machine's memory over the workers) is no smaller than its share.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ditchsim.errors import InputError

__all__ = ["MemoryLimit", "SIMULATES", "SweepCheck", "check_body", "check_fits", "check_local", "check_sweep",
           "cluster_memory_limit", "local_memory_limit", "local_workers", "plan_points", "point_label",
           "preflight_point", "spec_source"]

#: the plans (ditchsim.sph.ensure.Plan.action) that simulate, and so need the memory
SIMULATES = ("run", "rerun", "resume")
#: a body whose estimated particle count is at least this holds particles for sure: it is not built to count
_SURELY_HOLDS = 1000
_GIB = 2.0**30


@dataclass(frozen=True)
class MemoryLimit:
    """The memory [bytes] one run of a sweep may have (None: not known, nothing refused on memory) and where
    that figure comes from (for the error line and the notes)."""

    bytes: int | None
    where: str


def spec_source(spec) -> str:
    """How the error lines name a SPEC: its file name (``sweep`` for one given from Python)."""
    return spec.path.name if spec.path is not None else "sweep"


def plan_points(points, out: Path, *, retry_failed: bool = False, reuse_any: bool = False) -> list:
    """What a run would do with each point's run directory (:func:`ditchsim.sph.ensure.plan_run`), in order."""
    from ditchsim.sph.ensure import plan_run

    return [plan_run(p.case, Path(out) / "runs" / p.dirname, retry_failed=retry_failed, reuse_any=reuse_any)
            for p in points]


@dataclass(frozen=True)
class SweepCheck:
    """What :func:`check_sweep` found of a sweep's points: how its errors name the SPEC (``src``), the threads of
    one run, each point's plan (in order), the points a run would simulate, and the estimates
    (:func:`preflight_point`, by point number) of those, or of every point."""

    src: str
    threads: int
    plans: list
    simulated: list
    estimates: dict[int, dict[str, Any]]


def check_sweep(spec, points, out: Path, *, retry_failed: bool = False, reuse_any: bool = False,
                every_point: bool = False) -> SweepCheck:
    """The checks ``ditchsim sweep`` and its ``--dry-run`` make alike before anything is written or run: the
    output directory, what a run would do with each point, and the estimates of the points it would simulate
    (a reused run needs none; ``every_point``: of all, for the dry run's table). The memory follows, against
    the local workers (:func:`check_local`) or a cluster's limit (:func:`cluster_memory_limit`)."""
    from ditchsim.io.rundir import check_out_dir

    check_out_dir(out)
    src, threads = spec_source(spec), spec.sweep.threads_per_run
    plans = plan_points(points, out, retry_failed=retry_failed, reuse_any=reuse_any)
    simulated = [p for p, pl in zip(points, plans, strict=True) if pl.action in SIMULATES]
    estimates = {p.index: preflight_point(p, src, threads) for p in (points if every_point else simulated)}
    return SweepCheck(src, threads, plans, simulated, estimates)


def check_local(check: SweepCheck, workers: int | None) -> tuple[int, MemoryLimit]:
    """The local cluster's workers for ``check``'s points (:func:`local_workers`) and the memory each run gets
    (:func:`local_memory_limit`), once every point to simulate fits it (:func:`check_fits`)."""
    n = local_workers(workers, check.threads, len(check.simulated))
    limit = local_memory_limit(n)
    check_fits(check.simulated, check.estimates, limit, check.src)
    return n, limit


def local_workers(workers: int | None, threads: int, n_simulated: int) -> int:
    """The workers of a local cluster for a sweep with ``n_simulated`` points to simulate: ``workers`` (default
    :func:`ditchsim.sweeps.cluster.default_workers`), but no more than the points (one at least), so that
    every worker's share of the memory goes to a run."""
    from ditchsim.sweeps.cluster import default_workers

    n = default_workers(threads) if workers is None else int(workers)
    return max(1, min(n, int(n_simulated)))


def point_label(src: str, p) -> str:
    """``SPEC: point 3 (numerics.dx = 1e-05)``: a point named by its number and its axis values."""
    shown = ", ".join(f"{k} = {v!r}" for k, v in p.values.items())
    return f"{src}: point {p.index} ({shown})"


def preflight_point(p, src: str, threads: int = 1) -> dict[str, Any]:
    """The estimates of :func:`ditchsim.sweeps.runner.estimate_point` for point ``p``, its layout and counts
    checked on the way; InputError naming the point when its run would be refused before it starts."""
    from ditchsim.sweeps.runner import estimate_point

    try:
        return estimate_point(p, threads)
    except InputError as exc:
        raise InputError(f"{point_label(src, p)}: {exc}") from None


def check_body(p, src: str, n_body_estimate: float, strip: bool = False) -> None:
    """Refuse (InputError naming the point and the body's keys) a point whose body holds no particle at its
    spacing, as the run's build would (``Simulation.from_case``, :func:`ditchsim.sph.layout.empty_body`);
    ``n_body_estimate``: the layout's count (:func:`ditchsim.sph.layout.count_particles`), above which the
    body is not built to count;
    ``strip``: the body is a strip (a flexible body's), whose count is exact: it is not built either."""
    if n_body_estimate >= _SURELY_HOLDS or (strip and n_body_estimate > 0):
        return
    from ditchsim.bodies.geometry import body_particles
    from ditchsim.sph.layout import empty_body, plan_layout

    lay = plan_layout(p.case)
    if lay.body is None or lay.mesh is not None:
        return
    n = len(lay.strip.positions()) if lay.strip is not None else len(body_particles(lay.body, lay.dx,
                                                                                   lay.n_layers))
    if n == 0:  # Simulation.from_case's refusal, named by the point
        raise InputError(f"{point_label(src, p)}: {empty_body(p.case.body, lay.dx)}")


def local_memory_limit(workers: int) -> MemoryLimit:
    """The memory of one run on a local cluster of ``workers`` workers that run at once: this machine's
    available memory (:func:`ditchsim.sph.run.available_memory_bytes`) over them."""
    from ditchsim.sph.run import available_memory_bytes

    avail = available_memory_bytes()
    if avail is None:
        return MemoryLimit(None, "this machine's available memory is not known")
    n = max(1, int(workers))
    if n == 1:
        return MemoryLimit(avail, f"one local worker: this machine's {avail / _GIB:.2f} GiB available")
    return MemoryLimit(avail // n, f"{n} local workers run at once: this machine's {avail / _GIB:.2f} GiB "
                                   f"available shared by them; fewer --workers give each run more")


def cluster_memory_limit(client) -> MemoryLimit:
    """The largest memory of one run on ``client``'s cluster: its workers' ``memory_limit`` over their
    ``nthreads`` (a worker runs as many runs at once as it has threads), from ``client.scheduler_info()``."""
    workers = client.scheduler_info().get("workers", {}) or {}
    best, who = None, ""
    for addr, w in workers.items():
        lim = w.get("memory_limit")
        if not lim:
            continue
        per = int(lim) // max(1, int(w.get("nthreads", 1) or 1))
        if best is None or per > best:
            best, who = per, f"{addr}: memory_limit {int(lim) / _GIB:.2f} GiB over {w.get('nthreads', 1)} thread(s)"
    if not workers:
        return MemoryLimit(None, "the cluster has no workers yet, so no memory limit to check the points against")
    if best is None:
        return MemoryLimit(None, f"the cluster's {len(workers)} worker(s) report no memory limit, so the points "
                                 "are not checked against one")
    return MemoryLimit(best, f"the largest limit per run that the cluster's workers report ({who})")


def check_fits(points, estimates: dict[int, dict[str, Any]], limit: MemoryLimit, src: str) -> None:
    """Refuse (InputError, one line naming the point, its estimate and the limit) the first of ``points`` whose
    memory estimate the single-run check (:func:`ditchsim.sph.run.check_memory`) refuses against ``limit``;
    then, of the points that fit, one with more particles or cells than the solver can number
    (:func:`ditchsim.sph.layout.check_counts`) or a body without particles (:func:`check_body`).
    ``estimates``: :func:`preflight_point` of each point, by its number."""
    from ditchsim.sph.run import check_memory

    if limit.bytes is not None:
        for p in points:
            try:
                check_memory(p.case, int(estimates[p.index]["memory"]), int(limit.bytes))
            except InputError as exc:
                raise InputError(f"{point_label(src, p)}: {exc} (per run: {limit.where})") from None
    from ditchsim.sph.layout import MAX_COUNT, check_counts, plan_layout

    for p in points:
        e = estimates[p.index]
        if e["particles"] > MAX_COUNT or e["cells"] > MAX_COUNT:  # more than the solver can number
            try:
                check_counts(plan_layout(p.case))
            except InputError as exc:
                raise InputError(f"{point_label(src, p)}: {exc}") from None
        check_body(p, src, e["n_body"], bool(e.get("strip", 0.0)))
