"""``ditchsim sweep SPEC [--scheduler ADDRESS | --workers N] [--out DIR] [--dry-run]``.

SPEC is a sweep file or a bundled sweep (``ditchsim sweep --list``). Points run as Dask tasks on a
LocalCluster of N workers on 127.0.0.1 (default: one per core), or on the cluster behind ADDRESS. Exit code
1 when a point failed (its row in sweep.csv says why), 2 for a bad SPEC or a point that cannot run (one line,
before any run; ``--dry-run`` refuses the same: :mod:`ditchsim.sweeps.preflight`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ditchsim.errors import InputError


def _fmt_s(s: float) -> str:
    return f"{s:.0f} s" if s < 120 else (f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h")


def dry_run(spec, points, workers: int | None, out: Path, *, retry_failed: bool = False,
            reuse_any: bool = False, scheduler: str | None = None) -> None:
    """List the points with their estimated particles, memory and time, and what a run would do with each
    (the reuse rule of ditchsim.sph.ensure, from the files alone); run nothing. A point that the sweep would
    refuse (ditchsim.sweeps.preflight: its layout, its memory on the local workers or on the cluster of
    ``scheduler``, its body) is refused here the same way, in one line, before the table."""
    from rich.console import Console
    from rich.table import Table

    from ditchsim.sweeps import preflight as pf

    chk = pf.check_sweep(spec, points, out, retry_failed=retry_failed, reuse_any=reuse_any, every_point=True)
    threads, plans, estimates = chk.threads, chk.plans, chk.estimates
    if scheduler is not None:
        from ditchsim.sweeps.cluster import open_client

        try:
            with open_client(scheduler=scheduler, timeout="10s") as c:
                limit = pf.cluster_memory_limit(c)
        except InputError as exc:  # a dry run lists the points offline too; the sweep itself will need it
            limit = pf.MemoryLimit(None, f"not checked: {exc}")
        pf.check_fits(chk.simulated, estimates, limit, chk.src)
    else:  # the local cluster gets no more workers than points to run: the memory and the time are theirs
        workers, limit = pf.check_local(chk, workers)
    table = Table(title=f"sweep {spec.name}: {len(points)} points ({spec.sweep.design})", show_lines=False)
    for col in ("point", *(a.key for a in spec.axes), "run directory", "particles", "memory", "steps", "time",
                "would"):
        table.add_column(col, justify="right" if col not in ("run directory", "would") else "left")
    todo, peak = 0.0, 0.0
    for p, pl in zip(points, plans, strict=True):
        e = estimates[p.index]
        if pl.action in pf.SIMULATES:
            todo += e["time"]  # a resume is counted whole: an upper bound
        peak = max(peak, e["memory"])
        table.add_row(str(p.index), *(f"{p.values[a.key]:g}" if isinstance(p.values[a.key], float)
                                     else str(p.values[a.key]) for a in spec.axes),
                      p.dirname, f"{e['particles']:,.0f}", f"{e['memory'] / 2**20:,.0f} MiB",
                      f"{e['steps']:,.0f}", _fmt_s(e["time"]), pl.action)
    con = Console(highlight=False, width=max(120, Console().width))
    con.print(table)
    per = (f"on {workers} worker{'s' if workers != 1 else ''} about {_fmt_s(todo / workers)}" if workers else
           "on a cluster: this over its number of single-threaded workers")
    con.print(f"to run: {_fmt_s(todo)} of run time at {threads} thread(s) per run (estimate: particles x steps at "
              f"1.5e6 particle-updates/s per thread); {per}; largest run {peak / 2**30:.2f} GiB")
    if limit.bytes is None:
        con.print(f"memory: {limit.where}")


def register(app: typer.Typer) -> None:
    """Add ``sweep`` to the top-level app."""

    @app.command("sweep")
    def sweep_cmd(
        spec: Annotated[str | None, typer.Argument(
            help="Sweep SPEC: a .toml file or a bundled sweep name (see --list).", show_default=False)] = None,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", help="Address of a Dask scheduler (tcp://host:8786, tls://...): run on its cluster.",
            show_default=False)] = None,
        workers: Annotated[int | None, typer.Option(
            "--workers", help="Workers of the local cluster (127.0.0.1; default: the usable cores over the "
                              "SPEC's threads_per_run).",
            show_default=False)] = None,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Output directory (default: sweeps/<sweep name>).", show_default=False)] = None,
        dry_run_: Annotated[bool, typer.Option(
            "--dry-run", help="List the points with their memory and time estimates; run nothing.")] = False,
        reuse_any: Annotated[bool, typer.Option(
            "--reuse-any", help="Reuse finished runs made by other code (sweep.csv says which code).")] = False,
        retry_failed: Annotated[bool, typer.Option("--retry-failed",
                                                   help="Run again the points that failed before.")] = False,
        list_: Annotated[bool, typer.Option("--list", help="List the bundled sweeps and exit.")] = False,
        no_progress: Annotated[bool, typer.Option("--no-progress", help="No progress bar.")] = False,
    ) -> None:
        """Run a case over axes of its keys on a Dask cluster; write DIR/sweep.csv (one row per point)."""
        from ditchsim.sweeps.spec import build_points, bundled_sweeps, load_spec

        if list_:
            for name in bundled_sweeps():
                typer.echo(f"{name:<18} {load_spec(name).sweep.description}")
            return
        if spec is None:
            raise InputError("SPEC is required: a sweep .toml file or a bundled sweep (see `ditchsim sweep --list`)")
        from ditchsim.sweeps.cluster import check_cluster_options

        check_cluster_options(scheduler, workers)
        s = load_spec(spec)
        target = out or Path("sweeps") / s.name
        if dry_run_:
            from ditchsim.sweeps.cluster import default_workers

            n = None if scheduler else (workers or default_workers(s.sweep.threads_per_run))
            dry_run(s, build_points(s), n, target, retry_failed=retry_failed, reuse_any=reuse_any,
                    scheduler=scheduler)
            return
        from ditchsim.sweeps.runner import run_sweep

        res = run_sweep(s, target, scheduler=scheduler, workers=workers, reuse_any=reuse_any,
                        retry_failed=retry_failed, progress=not no_progress)
        outcomes: dict[str, int] = {}
        for r in res.rows:
            outcomes[r.get("outcome", "?")] = outcomes.get(r.get("outcome", "?"), 0) + 1
        typer.echo(f"sweep {s.name}: {len(res.rows)} points in {res.wall_s:.1f} s ("
                   + ", ".join(f"{n} {k}" for k, n in sorted(outcomes.items())) + f"); table: {res.csv}")
        if res.failed:
            n = len(res.failed)
            typer.echo(f"{n} point{'s' if n != 1 else ''} failed: "
                       + ", ".join(str(r["point"]) for r in res.failed) + " (reasons in sweep.csv)", err=True)
            raise typer.Exit(1)
