"""Make sure a run of the reproduction exists: reuse a finished one, resume an interrupted one, run a new
one; a failure is recorded and returned, never raised, so the other runs go on.

A run directory is reused only when its ``summary.json`` says ``completed`` for the same case hash (the
resolved case, :func:`ditchsim.cases.case_hash`): changing the case or the ditchsim numerics re-simulates,
and says so. A run that failed before is not re-simulated either (it is deterministic and would fail again)
unless ``retry_failed``; its diagnostic is reported again.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from ditchsim.cases import case_hash, load_case
from ditchsim.errors import InputError, SimulationError
from ditchsim.io.checkpoint import latest_checkpoint, load_checkpoint
from ditchsim.io.rundir import RunDir
from ditchsim.reproduce.plan import RunSpec

__all__ = ["Outcome", "ensure_run"]


@dataclass
class Outcome:
    """What became of one run: ``status`` is reused | ran | resumed | rerun | failed | missing (not run:
    ``simulate=False``)."""

    spec: RunSpec
    run_dir: Path
    status: str
    message: str = ""
    wall_s: float = 0.0

    @property
    def ok(self) -> bool:
        """The run is complete and can be analysed."""
        return self.status not in ("failed", "missing")

    def summary(self) -> dict:
        """The run's summary.json ({} when there is none)."""
        try:
            return json.loads((self.run_dir / "summary.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}


def _read_summary(rd: RunDir) -> dict | None:
    try:
        return json.loads(rd.summary.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def ensure_run(spec: RunSpec, runs_dir: Path, *, console=None, progress: bool = True,
               retry_failed: bool = False, simulate: bool = True) -> Outcome:
    """Reuse, resume or make the run ``spec`` under ``runs_dir``; return its :class:`Outcome`.

    With ``simulate=False`` nothing is simulated: a run that is not complete is "missing".
    """
    from ditchsim.sph.run import run_case

    rd = RunDir(Path(runs_dir) / spec.dirname)
    try:
        case = load_case(spec.case, list(spec.all_overrides))
    except InputError as exc:
        return Outcome(spec, rd.path, "failed", str(exc))
    h = case_hash(case)
    prior = _read_summary(rd)
    note = ""
    if prior is not None:
        same = prior.get("case_hash") == h
        if same and prior.get("status") == "completed":
            return Outcome(spec, rd.path, "reused", "finished earlier: reused, not re-simulated")
        if same and prior.get("status") == "failed" and not retry_failed:
            return Outcome(spec, rd.path, "failed", f"failed earlier (not retried): {prior.get('diagnostic')}")
        if not same:
            note = "the case changed since the earlier run: re-simulated"
    if not simulate:
        return Outcome(spec, rd.path, "missing", "not run yet (--report-only)")
    resume = None
    ck = latest_checkpoint(rd.checkpoints) if rd.path.is_dir() else None
    if ck is not None and not note:
        try:
            load_checkpoint(ck, expected_hash=h)
            resume = rd.path
        except (InputError, OSError, ValueError):
            resume = None
    t0 = time.perf_counter()
    try:
        if resume is not None:
            run_case(case, resume=resume, progress=progress, console=console)
            status, message = "resumed", f"resumed from {ck.name}"
        else:
            run_case(case, rd.path, progress=progress, console=console)
            status, message = ("rerun", note) if note else ("ran", "")
    except (InputError, SimulationError) as exc:
        return Outcome(spec, rd.path, "failed", str(exc), time.perf_counter() - t0)
    return Outcome(spec, rd.path, status, message, time.perf_counter() - t0)
