"""The Python API: what the command line does, for notebooks and scripts.

>>> import ditchsim
>>> r = ditchsim.run("wedge30", out="runs/w", set={"numerics.dx": 0.02, "run.until_depth": 0.03})
>>> r.fy.max(), r.summary["steps"]                      # forces as NumPy arrays, summary.json as a dict
>>> r2 = ditchsim.load_run("runs/w")                    # any finished run directory
>>> s = ditchsim.sweep("my_sweep.toml", workers=2)      # or client=distributed.Client(...)
>>> s.column("Fy_peak [N/m]")

Nothing here prints unless asked (``progress=True``); bad input raises :class:`ditchsim.errors.InputError`
with the same one-line message as the command line, a run that blows up raises
:class:`ditchsim.errors.SimulationError`.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["RunResult", "load_run", "run", "sweep"]


def _overrides(set: Mapping[str, Any] | Iterable[str] | None) -> list[str]:
    """``{"numerics.dx": 0.01}`` or ``["numerics.dx=0.01"]`` as ``--set`` strings."""
    if set is None:
        return []
    if isinstance(set, Mapping):
        from ditchsim.sweeps.spec import override_text

        return [override_text(k, v) for k, v in set.items()]
    return [str(s) for s in set]


@dataclass(frozen=True)
class RunResult:
    """A finished run directory, read back (never re-simulated).

    ``forces``: every column of forces.csv by its name (``"time [s]"``, ``"depth [m]"``, ``"Fx [N/m]"``,
    ``"Fy [N/m]"``) as NumPy arrays, with the shortcuts ``time, depth, fx, fy``; ``probes``: probes.csv the
    same way (empty when the run has none); ``summary``: summary.json; ``case``: the resolved case.
    """

    path: Path

    @cached_property
    def summary(self) -> dict[str, Any]:
        from ditchsim.io.rundir import RunDir

        return RunDir(self.path).read_summary()

    @cached_property
    def case(self):
        from ditchsim.io.rundir import RunDir

        return RunDir(self.path).read_case()

    @staticmethod
    def _table(path: Path) -> dict[str, np.ndarray]:
        from ditchsim.io.csv import read_csv

        if not path.is_file():
            return {}
        t = read_csv(path)
        return {c: np.asarray(t[c]) for c in t.columns}

    @cached_property
    def forces(self) -> dict[str, np.ndarray]:
        return self._table(self.path / "forces.csv")

    @cached_property
    def probes(self) -> dict[str, np.ndarray]:
        return self._table(self.path / "probes.csv")

    def _col(self, name: str) -> np.ndarray:
        return self.forces.get(name, np.empty(0))

    @property
    def time(self) -> np.ndarray:
        return self._col("time [s]")

    @property
    def depth(self) -> np.ndarray:
        return self._col("depth [m]")

    @property
    def fx(self) -> np.ndarray:
        return self._col("Fx [N/m]")

    @property
    def fy(self) -> np.ndarray:
        return self._col("Fy [N/m]")

    @property
    def status(self) -> str:
        return str(self.summary.get("status", ""))


def load_run(path: str | os.PathLike[str]) -> RunResult:
    """A run directory written by ``ditchsim run`` (or a sweep, or the reproduction) as a :class:`RunResult`."""
    from ditchsim.io.rundir import RunDir

    rd = RunDir(Path(path)).require_run()
    rd.read_summary()  # InputError, one line, when the run never wrote its summary
    return RunResult(rd.path)


def run(case: str | os.PathLike[str], out: str | os.PathLike[str] | None = None,
        set: Mapping[str, Any] | Iterable[str] | None = None, *, reuse: bool = False,
        progress: bool = False) -> RunResult:
    """Run a bundled case (by name) or a case file, with overrides, into ``out`` (default runs/<case name>).

    ``set``: ``{"section.key": value}`` or ``["section.key=value"]``, as ``--set``. With ``reuse=True`` a
    finished run of the same case by the same code in ``out`` is reused and an interrupted one resumes
    (the rule of ``ditchsim sweep``); otherwise the run starts afresh, as ``ditchsim run`` does.
    """
    from rich.console import Console

    from ditchsim.cases import load_case
    from ditchsim.errors import SimulationError
    from ditchsim.sph.ensure import ensure_run_dir
    from ditchsim.sph.run import run_case

    c = load_case(case, _overrides(set))
    target = Path(out) if out is not None else Path("runs") / c.case.name
    console = Console(highlight=False, quiet=not progress)
    if reuse:
        e = ensure_run_dir(c, target, console=console, progress=progress, retry_failed=True)
        if not e.ok:
            raise SimulationError(e.message)
    else:
        run_case(c, target, progress=progress, console=console)
    return RunResult(target)


def sweep(spec, out: str | os.PathLike[str] | None = None, *, client=None, scheduler: str | None = None,
          workers: int | None = None, reuse_any: bool = False, retry_failed: bool = False, progress: bool = False):
    """Run a sweep (a SPEC file, a bundled sweep name, or a SPEC as a dict) on Dask; see ``ditchsim sweep``.

    ``client``: an existing ``distributed.Client`` (a LocalCluster of ``workers`` on 127.0.0.1 otherwise,
    or the cluster of ``scheduler``). Returns a :class:`ditchsim.sweeps.runner.SweepResult`: ``rows`` (one
    dict per point, sweep.csv's columns), ``column(name)``, ``failed``, ``csv``; each row's ``run_dir``
    (relative to ``out``) loads with :func:`load_run`.
    """
    from rich.console import Console

    from ditchsim.sweeps.runner import run_sweep
    from ditchsim.sweeps.spec import load_spec

    s = load_spec(spec)
    target = Path(out) if out is not None else Path("sweeps") / s.name
    return run_sweep(s, target, client=client, scheduler=scheduler, workers=workers, reuse_any=reuse_any,
                     retry_failed=retry_failed, progress=progress, console=Console(highlight=False, quiet=not progress))
