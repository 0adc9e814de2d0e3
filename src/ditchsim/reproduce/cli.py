"""``ditchsim reproduce [--quick | --full] [--out DIR] [--only STUDY ...] [--scheduler ADDRESS | --workers N]``:
the paper's 2D studies with our SPH, written up in DIR/report.md; on a Dask cluster with --scheduler or
--workers. Finished runs in DIR/runs are reused; a failed run, or a study whose
analysis raises, is reported, the rest go on, and the command then exits with code 1."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ditchsim.errors import InputError


def register(app: typer.Typer) -> None:
    """Add ``reproduce`` to the top-level app."""

    @app.command("reproduce")
    def reproduce_cmd(
        quick: Annotated[bool, typer.Option("--quick", help="Coarse resolution (dx 0.015 m, the plates "
                                                            "thickened to 0.045 m; c3d's 3D runs 0.02 m, fsi's "
                                                            "0.01 m) in open water. The default. On 2 cores the "
                                                            "22 runs of the 2D studies take 19-21 min "
                                                            "(docs/reproduction), the c3d study's 16 min.")] = False,
        full: Annotated[bool, typer.Option("--full", help="Converged resolution (dx 0.005 m) and the "
                                                          "resolution ladder 0.01 / 0.005 / 0.0025 m: hours.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Output directory (default: reproduction-quick or reproduction-full).",
            show_default=False)] = None,
        only: Annotated[list[str] | None, typer.Option(
            "--only", help="Only these studies (repeatable or comma-separated): added_mass, vertical, calpha, "
                           "inclined, equivalence, guided, resolution, fsi, c3d.", show_default=False)] = None,
        dx: Annotated[float | None, typer.Option(
            "--dx", help="Particle spacing of every run instead of the mode's [m] (at most 0.02; above 0.01 the "
                         "2D studies' plates are thickened to three spacings, so that three rows of particles fill "
                         "the kernel support across), the 3D runs of c3d included and the coupled runs of fsi where "
                         "finer (their own defaults: 0.02 and 0.01 m in quick mode, 0.01 and 0.005 m in full); the "
                         "resolution ladder becomes dx, dx / 2.",
            show_default=False)] = None,
        retry_failed: Annotated[bool, typer.Option("--retry-failed",
                                                   help="Run again the runs that failed before.")] = False,
        list_: Annotated[bool, typer.Option(
            "--list", help="List the studies (name, paper figures, runs in the chosen mode) and exit.")] = False,
        report_only: Annotated[bool, typer.Option(
            "--report-only", help="Simulate nothing: write the report from the runs already complete.")] = False,
        no_progress: Annotated[bool, typer.Option("--no-progress", help="No progress bars.")] = False,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", help="Run on the Dask cluster of this scheduler (tcp://host:8786, tls://...).",
            show_default=False)] = None,
        workers: Annotated[int | None, typer.Option(
            "--workers", help="Run on a local Dask cluster of N workers (127.0.0.1, one run per worker).",
            show_default=False)] = None,
        reuse_any: Annotated[bool, typer.Option(
            "--reuse-any", help="Reuse finished runs made by other code (the report says which code).")] = False,
    ) -> None:
        """Reproduce the paper's 2D studies (Figs 5-13 and 18-21, Tables 1-2) and write a report with figures and
        CSV."""
        from ditchsim.reproduce import reproduce

        if quick and full:
            raise InputError("--quick and --full exclude each other: give one (default --quick)")
        mode = "full" if full else "quick"
        from ditchsim.sweeps.cluster import check_cluster_options

        check_cluster_options(scheduler, workers)
        if list_:
            from ditchsim.reproduce.plan import STUDIES, runs_for
            from ditchsim.reproduce.report import resolve_mode, resolve_studies

            m = resolve_mode(mode, dx)
            chosen = resolve_studies(only)
            for st in (s for s in STUDIES if s.name in chosen):
                runs = runs_for(st.name, m)
                typer.echo(f"{st.name:<12} {st.paper:<28} {len(runs):>3} runs  {st.title}")
            return
        cluster = {"scheduler": scheduler} if scheduler else ({"workers": workers} if workers else None)
        res = reproduce(out or Path(f"reproduction-{mode}"), mode, only, dx, progress=not no_progress,
                        retry_failed=retry_failed, simulate=not report_only, cluster=cluster, reuse_any=reuse_any)
        typer.echo(f"report: {res.report}")
        if res.failed_runs:
            typer.echo(f"{len(res.failed_runs)} runs failed (listed in the report): "
                       f"{', '.join(o.spec.dirname for o in res.failed_runs)}", err=True)
        for sec in res.failed_studies:
            typer.echo(f"study {sec.name} failed (in the report): {sec.error}", err=True)
        if res.failed_runs or res.failed_studies:
            raise typer.Exit(1)
