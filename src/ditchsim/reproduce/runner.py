"""Make sure a run of the reproduction exists: reuse a finished one, resume an interrupted one, run a new
one; a failure is recorded and returned, never raised, so the other runs go on.

The reuse rule is :mod:`ditchsim.sph.ensure`'s: a run directory is reused only when its ``summary.json``
says ``completed`` for the same case hash and was made by this code (``reuse_any`` also reuses one made by
other code, and the report says which code made each number).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ditchsim.cases import load_case
from ditchsim.errors import InputError
from ditchsim.reproduce.plan import RunSpec
from ditchsim.sph.ensure import ensure_run_dir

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
    code: dict = field(default_factory=dict)  # the code that made the run (ditchsim.provenance)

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


def ensure_run(spec: RunSpec, runs_dir: Path, *, console=None, progress: bool = True,
               retry_failed: bool = False, simulate: bool = True, reuse_any: bool = False,
               memory_limit: int | None = None) -> Outcome:
    """Reuse, resume or make the run ``spec`` under ``runs_dir``; return its :class:`Outcome`.

    With ``simulate=False`` nothing is simulated: a run that is not complete is "missing".
    """
    path = Path(runs_dir) / spec.dirname
    try:
        case = load_case(spec.case, list(spec.all_overrides))
    except InputError as exc:
        return Outcome(spec, path, "failed", str(exc))
    e = ensure_run_dir(case, path, console=console, progress=progress, retry_failed=retry_failed,
                       simulate=simulate, reuse_any=reuse_any, memory_limit=memory_limit)
    return Outcome(spec, e.path, e.status, e.message, e.wall_s, e.code)
