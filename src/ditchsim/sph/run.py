"""The run loop: a case in, a run directory out (the stages of ditchsim talk through run directories).

:func:`run_case` composes, in this order:

1. memory check (:func:`check_memory`) from the solver's estimate, before anything is allocated;
2. build (``Simulation.from_case``) or restore from the newest checkpoint (``--resume``);
3. steps until ``run.until_depth`` or ``run.until_time``, writing a row of ``forces.csv`` / ``probes.csv``
   every ``run.output_every`` steps (and at the last step), VTU snapshots at evenly spaced fractions of the
   run, a health check at every output row, and a checkpoint every ``run.checkpoint_every_s`` wall-clock
   seconds and at the end;
4. ``summary.json``.

Determinism: what is written depends only on the step sequence, never on the wall clock, so a run that is
killed and resumed from its last checkpoint (the CSV tables are truncated back to the checkpoint's byte
size) ends with exactly the ``forces.csv`` of an uninterrupted run.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ditchsim.cases import Case, case_hash, dump_case
from ditchsim.errors import InputError, SimulationError
from ditchsim.io.checkpoint import UnreadableCheckpoint, checkpoint_files, load_checkpoint, save_checkpoint
from ditchsim.io.csv import (
    CHORD_COLUMNS,
    ENERGY_KEYS,
    FORCE_COLUMNS,
    FORCE_COLUMNS_3D,
    SECTION_COLUMNS,
    STRUCTURE_COLUMNS,
    CsvAppender,
    energy_residual,
    probe_columns,
    write_csv,
)
from ditchsim.io.rundir import RunDir
from ditchsim.io.vtu import PvdSeries, write_vtu
from ditchsim.provenance import code_identity

__all__ = ["RunSummary", "available_memory_bytes", "check_memory", "run_case"]

# Refuse a case whose estimate exceeds this share of the available memory: leave room for Python, Numba
# and the output buffers.
MEMORY_SHARE = 0.8
# A run to a depth that has not got there after this many times its nominal duration has stalled.
STALL_FACTOR = 20.0


@dataclass
class RunSummary:
    """What ``summary.json`` holds: the run's size, cost and outcome."""

    run_dir: str
    case: str
    status: str  # "completed" | "interrupted" | "failed"
    steps: int
    t: float  # s, simulated time reached
    depth: float  # m, body depth reached (nan without a body)
    particles: int
    n_fluid: int
    n_wall: int
    n_body: int
    wall_time_s: float
    solver_time_s: float
    particle_updates_per_s: float  # all particles x steps / solver seconds
    c0: float  # m/s
    c0_reason: str
    dt_min: float  # s
    dt_max: float  # s
    memory_estimate_bytes: int  # the memory check's figure: the measured peak of a run (layout.peak_memory_bytes)
    array_bytes: int = 0  # the solver's own arrays (Simulation.nbytes), about 0.4 x the estimate per particle
    resumes: int = 0
    case_hash: str = ""  # ditchsim.cases.case_hash: what a resume must match
    diagnostic: str | None = None
    last_checkpoint: str | None = None
    probe_points: list[list[float]] = field(default_factory=list)
    excluded_particles: int = 0  # spray particles taken out below the density bound (Simulation.step)
    left_tank_particles: int = 0  # spray particles that flew over the side walls and left the tank
    code: dict[str, str] = field(default_factory=dict)  # ditchsim.provenance.code_identity: who made the run
    structure: dict[str, Any] = field(default_factory=dict)  # a flexible body: mesh, substeps, energy account

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (NaN becomes None)."""
        d = asdict(self)
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


def available_memory_bytes() -> int | None:
    """Memory available to a new process [bytes]: ``MemAvailable`` of /proc/meminfo, else sysconf."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(case: Case, estimate_bytes: int, available_bytes: int | None) -> None:
    """Refuse (InputError naming numerics.dx, with the figures) a case that would not fit in memory."""
    if available_bytes is None or estimate_bytes <= MEMORY_SHARE * available_bytes:
        return
    gib = 2.0**30
    from ditchsim.sph.layout import pair_list_bytes

    pairs = pair_list_bytes(case)
    hint = (f", or set numerics.neighbour_list = false (the 2D neighbour list takes {pairs} bytes per particle)"
            if pairs else "")
    raise InputError(
        f"numerics.dx = {case.numerics.dx} m needs about {estimate_bytes / gib:.2f} GiB of memory but only "
        f"{available_bytes / gib:.2f} GiB is available ({MEMORY_SHARE:.0%} usable); increase numerics.dx "
        f"(memory grows as 1/dx^{case.case.dimension}){hint}")


def _simulation_class():
    """The solver class (a function, so that tests can substitute a test double)."""
    from ditchsim.sph.simulation import Simulation

    return Simulation


class _Stop:
    """The stop criterion and the progress fraction (0 at the start, 1 at the end) it implies."""

    def __init__(self, case: Case) -> None:
        r = case.run
        self.by_depth = r.until_depth is not None
        self.target = float(r.until_depth if self.by_depth else r.until_time)  # type: ignore[arg-type]
        self.start = case.body.start_depth if self.by_depth else 0.0
        self.t_cap = math.inf
        if self.by_depth:
            m = case.motion
            vy = max((row[2] for row in m.table), default=0.0) if m.kind == "table" and m.table else m.vy
            if vy <= 0.0 and m.kind != "free_drop":
                raise InputError(f"run.until_depth = {self.target} m is never reached: motion.vy = {vy} m/s "
                                 "(the body does not move down); give a downward speed or run.until_time")
            if vy > 0.0:
                self.t_cap = STALL_FACTOR * (self.target - self.start) / vy + 1e-3

    def fraction(self, t: float, depth: float) -> float:
        x = (depth - self.start) / (self.target - self.start) if self.by_depth else t / self.target
        return min(max(x, 0.0), 1.0) if math.isfinite(x) else 0.0

    def done(self, t: float, depth: float) -> bool:
        if self.by_depth:
            if t > self.t_cap:
                raise SimulationError(f"run.until_depth = {self.target} m not reached by t = {t:.4g} s "
                                      f"(body at depth {depth:.4g} m): the body stalled")
            return depth >= self.target
        return t >= self.target * (1.0 - 1e-12)


def _snapshot_targets(n: int) -> list[float]:
    """Progress fractions of the snapshots: evenly spaced from the start (0) to the end (1)."""
    if n <= 0:
        return []
    if n == 1:
        return [1.0]
    return [k / (n - 1) for k in range(n)]


def _fmt_bytes(b: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if b < 1024.0 or unit == "GiB":
            return f"{b:.1f} {unit}"
        b /= 1024.0
    return f"{b:.1f} GiB"


def _info_int(info: dict[str, Any], key: str) -> int:
    return int(info.get(key, 0) or 0)


class _Loop:
    """State of one run segment (a fresh run or one resume); see :func:`run_case`."""

    def __init__(self, case: Case, rd: RunDir, sim, console, progress: bool) -> None:
        self.case, self.rd, self.sim, self.console, self.show_progress = case, rd, sim, console, progress
        self.stop = _Stop(case)
        self.has_body = case.body.shape != "none"
        self.info = dict(sim.info)
        self.n_total = _info_int(self.info, "n_total")
        self.hash = case_hash(case)
        self.snap_targets = _snapshot_targets(case.run.snapshots)
        self.pvd = PvdSeries(rd.pvd)
        self.next_snap = 0
        self.dt_min, self.dt_max = math.inf, 0.0
        self.wall_before = self.solver_before = 0.0  # earlier segments
        self.resumes = 0
        self.last = {"t": float(sim.t), "depth": case.body.start_depth if self.has_body else math.nan,
                     "fx": 0.0, "fy": 0.0}
        self.last_ckpt: Path | None = None
        self.forces: CsvAppender | None = None
        self.probes: CsvAppender | None = None
        self.structure: CsvAppender | None = None
        self.n_probes = len(sim.probe_points()) if self.has_body else 0
        body = getattr(sim, "body", None)
        self.flex = body if getattr(body, "needs_particle_forces", False) else None
        self.energy0: dict[str, float] = sim.energy() if self.flex is not None else {}
        self.section = self.flex is not None and self.flex.strip.section is not None  # a composite section
        self.criterion = case.structure.criterion if self.section else ""
        self.first_failure: dict | None = None
        self.structure_columns = STRUCTURE_COLUMNS + (SECTION_COLUMNS if self.section else [])
        self.three = case.case.dimension == 3
        self.force_columns = FORCE_COLUMNS_3D if self.three else FORCE_COLUMNS

    # --- outputs -------------------------------------------------------------------------------------
    def open_tables(self, meta: dict[str, Any] | None) -> None:
        pcols = probe_columns(self.n_probes)
        if meta is None:
            if self.has_body:
                self.forces = CsvAppender.create(self.rd.forces, self.force_columns)
            if self.n_probes:
                self.probes = CsvAppender.create(self.rd.probes, pcols)
            if self.flex is not None:
                self.structure = CsvAppender.create(self.rd.structure, self.structure_columns)
            return
        try:
            if self.has_body:
                self.forces = CsvAppender.resume(self.rd.forces, self.force_columns, int(meta["forces_size"]))
            if self.n_probes:
                self.probes = CsvAppender.resume(self.rd.probes, pcols, int(meta["probes_size"]))
            if self.flex is not None:
                self.structure = CsvAppender.resume(self.rd.structure, self.structure_columns,
                                                    int(meta["structure_size"]))
        except (OSError, ValueError) as exc:
            raise InputError(f"--resume {self.rd.path}: cannot continue the output tables ({exc}); "
                             "run.probes must stay as it was") from None

    def write_row(self, res) -> None:
        if self.forces is not None:
            self.forces.append((res.t, res.depth, res.fx, res.fy, res.fz) if self.three
                               else (res.t, res.depth, res.fx, res.fy))
        if self.probes is not None:
            self.probes.append((res.t, res.depth, *np.asarray(self.sim.probe_pressures(), dtype=float)))
        if self.structure is not None:
            b, e = self.flex, self.sim.energy()
            tip = b.node_displacement(-1)
            extra = b.section_row(self.criterion) if self.section else ()
            self.structure.append((res.t, res.depth, tip[0], tip[1], b.node_rotation(-1), b.deflection_mid(),
                                   *(e[k] for k in ENERGY_KEYS), energy_residual(e, self.energy0), *extra))
            if self.section and self.first_failure is None and extra[0] >= 1.0:
                self.first_failure = b.first_failure(self.criterion, res.t, res.depth)

    def write_chord(self) -> None:
        """chord.csv: a composite section's state along the chord now (the end of the run)."""
        if self.section:
            write_csv(self.rd.path / "chord.csv", CHORD_COLUMNS, self.flex.chord_rows(self.criterion))

    def snapshots_due(self, force_final: bool) -> None:
        frac = self.stop.fraction(self.last["t"], self.last["depth"])
        while self.next_snap < len(self.snap_targets) and (
                frac >= self.snap_targets[self.next_snap] - 1e-12
                or (force_final and self.next_snap == len(self.snap_targets) - 1)):
            path = self.rd.snapshot(self.next_snap)
            write_vtu(path, self.sim.snapshot_pieces())
            self.pvd.add(self.last["t"], path)
            self.next_snap += 1

    def failure_snapshot(self) -> None:
        """The blown-up state as snapshots/failure.vtu, to see where it went wrong (best effort)."""
        # a diagnostic aid must never hide the diagnostic itself
        with contextlib.suppress(Exception):
            write_vtu(self.rd.snapshots / "failure.vtu", self.sim.snapshot_pieces())

    def checkpoint(self, wall_s: float, solver_s: float) -> None:
        self.sim.health()  # only a state that passed the health check becomes a checkpoint
        meta = {
            "case_hash": self.hash, "step": int(self.sim.step_count), "t": float(self.sim.t),
            "last": self.last, "next_snapshot": self.next_snap, "pvd": self.pvd.entries,
            "forces_size": self.forces.sync() if self.forces else 0,
            "probes_size": self.probes.sync() if self.probes else 0,
            "structure_size": self.structure.sync() if self.structure else 0, "energy0": self.energy0,
            "first_ply_failure": self.first_failure,
            "dt_min": self.dt_min if math.isfinite(self.dt_min) else None, "dt_max": self.dt_max,
            "wall_time_s": self.wall_before + wall_s, "solver_time_s": self.solver_before + solver_s,
            "resumes": self.resumes, "code": code_identity(),
        }
        self.last_ckpt = save_checkpoint(self.rd.checkpoints, self.sim.step_count, self.sim.state_arrays(copy=False),
                                         meta)

    def restore_meta(self, meta: dict[str, Any]) -> None:
        self.last = dict(meta["last"])
        self.next_snap = int(meta["next_snapshot"])
        self.pvd.entries = [(float(t), str(f)) for t, f in meta["pvd"]]
        self.dt_min = math.inf if meta["dt_min"] is None else float(meta["dt_min"])
        self.dt_max = float(meta["dt_max"])
        self.wall_before = float(meta["wall_time_s"])
        self.solver_before = float(meta["solver_time_s"])
        self.resumes = int(meta.get("resumes", 0)) + 1
        self.energy0 = {k: float(v) for k, v in meta.get("energy0", {}).items()}
        self.first_failure = meta.get("first_ply_failure")

    def summary(self, status: str, wall_s: float, solver_s: float,
                diagnostic: str | None = None) -> RunSummary:
        steps = int(self.sim.step_count)
        solver_total = self.solver_before + solver_s
        dim = int(getattr(self.sim, "dim", 2))
        pts = np.asarray(self.sim.probe_points(), dtype=float).reshape(-1, dim) if self.n_probes else []
        return RunSummary(
            run_dir=str(self.rd.path), case=self.case.case.name, status=status, steps=steps,
            t=float(self.last["t"]), depth=float(self.last["depth"]), particles=self.n_total,
            n_fluid=_info_int(self.info, "n_fluid"), n_wall=_info_int(self.info, "n_wall"),
            n_body=_info_int(self.info, "n_body"), wall_time_s=self.wall_before + wall_s,
            solver_time_s=solver_total,
            particle_updates_per_s=(self.n_total * steps / solver_total) if solver_total > 0 else 0.0,
            c0=float(self.info.get("c0", math.nan)), c0_reason=str(self.info.get("c0_reason", "")),
            dt_min=self.dt_min if math.isfinite(self.dt_min) else math.nan,
            dt_max=self.dt_max if self.dt_max > 0 else math.nan,
            memory_estimate_bytes=_info_int(self.info, "memory_estimate_bytes"),
            array_bytes=_info_int(self.info, "array_bytes"), resumes=self.resumes,
            case_hash=self.hash,
            diagnostic=diagnostic, last_checkpoint=str(self.last_ckpt) if self.last_ckpt else None,
            probe_points=[[float(c) for c in p] for p in pts],
            excluded_particles=int(getattr(self.sim, "n_excluded", 0)),
            left_tank_particles=int(getattr(self.sim, "n_left", 0)), code=code_identity(),
            structure=self.structure_summary())

    def structure_summary(self) -> dict[str, Any]:
        """A flexible body's mesh, its substeps per SPH step and its energy account at the end."""
        b = self.flex
        if b is None:
            return {}
        e = self.sim.energy()
        fewest, most = (int(x) if np.isfinite(x) else 0 for x in b.substeps)
        return {"nodes": int(b.frame.n_nodes), "elements": int(b.frame.n_elements),
                "critical_step_s": float(b.crit), "substep_max_s": float(b.dt_sub_max),
                "substeps_per_sph_step": [fewest, most],
                "energy_J_per_m": {k: e[k] - self.energy0.get(k, 0.0) for k in ENERGY_KEYS},
                "energy_residual_J_per_m": energy_residual(e, self.energy0),
                "tip_displacement_m": [float(x) for x in b.node_displacement(-1)],
                **({"first_ply_failure": self.first_failure} if self.section else {})}

    def close(self) -> None:
        for t in (self.forces, self.probes, self.structure):
            if t is not None:
                t.close()

    # --- the loop ------------------------------------------------------------------------------------
    def run(self, max_steps: int | None) -> RunSummary:
        run = self.case.run
        t0 = time.perf_counter()
        solver_s = 0.0
        last_ckpt_wall = t0
        taken = 0
        status = "completed"
        bar = _Progress(self.console, self.show_progress, self.stop)
        try:
            with bar:
                done = self.stop.done(self.last["t"], self.last["depth"]) if self.resumes else False
                while not done:
                    if max_steps is not None and taken >= max_steps:
                        status = "interrupted"
                        break
                    s0 = time.perf_counter()
                    res = self.sim.step()
                    solver_s += time.perf_counter() - s0
                    taken += 1
                    self.dt_min, self.dt_max = min(self.dt_min, res.dt), max(self.dt_max, res.dt)
                    self.last = {"t": float(res.t), "depth": float(res.depth) if self.has_body else math.nan,
                                 "fx": float(res.fx), "fy": float(res.fy)}
                    done = self.stop.done(self.last["t"], self.last["depth"])
                    if done or self.sim.step_count % run.output_every == 0:
                        self.sim.health()
                        self.write_row(res)
                    self.snapshots_due(force_final=done)
                    now = time.perf_counter()
                    if now - last_ckpt_wall >= run.checkpoint_every_s and not done:
                        self.checkpoint(now - t0, solver_s)
                        last_ckpt_wall = time.perf_counter()
                    bar.update(self.last, res.dt, force=done)
            wall = time.perf_counter() - t0
            self.checkpoint(wall, solver_s)
        except SimulationError as exc:
            wall = time.perf_counter() - t0
            self.close()
            self.failure_snapshot()
            with contextlib.suppress(Exception):  # the state along the chord as it blew up (best effort)
                self.write_chord()
            s = self.summary("failed", wall, solver_s, diagnostic=str(exc))
            self.rd.write_summary(s.to_dict())
            raise
        except KeyboardInterrupt:
            wall = time.perf_counter() - t0
            self.close()
            self.rd.write_summary(self.summary("interrupted", wall, solver_s, "interrupted by the user")
                                  .to_dict())
            raise
        self.close()
        self.write_chord()
        s = self.summary(status, wall, solver_s)
        self.rd.write_summary(s.to_dict())
        return s


class _Progress:
    """Rich progress bar over the run's progress fraction, with simulated time, depth, dt and ETA."""

    def __init__(self, console, enabled: bool, stop: _Stop) -> None:
        self.enabled, self.stop, self._next = enabled, stop, 0.0
        if enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self._p = Progress(TextColumn("[bold]SPH"), BarColumn(), TextColumn("{task.percentage:>5.1f}%"),
                               TextColumn("{task.fields[state]}"), TimeElapsedColumn(), TextColumn("ETA"),
                               TimeRemainingColumn(), console=console, transient=False)
            self._task = self._p.add_task("run", total=1.0, state="")

    def __enter__(self) -> _Progress:
        if self.enabled:
            self._p.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.enabled:
            self._p.__exit__(*exc)  # type: ignore[arg-type]

    def update(self, last: dict[str, float], dt: float, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now < self._next and not force:
            return  # redraw at most 10 times a second: the step may be far shorter than a redraw
        self._next = now + 0.1
        state = f"t = {last['t']:.4e} s  depth = {last['depth']:.4f} m  dt = {dt:.2e} s"
        self._p.update(self._task, completed=self.stop.fraction(last["t"], last["depth"]), state=state)


def _restore_newest(case: Case, rd: RunDir, sim_cls, console, where: str):
    """(checkpoint, simulation) from the newest checkpoint of ``rd`` that can be read; an unreadable one
    (empty, truncated: the machine died as it was written) is named and the older one beside it taken."""
    files = checkpoint_files(rd.checkpoints)
    if not files:
        raise InputError(f"--resume {where!r}: no checkpoint in {rd.checkpoints}")
    problems = []
    expected = case_hash(case)
    for path in files:
        try:
            ckpt = load_checkpoint(path, expected_hash=expected)
            try:
                sim = sim_cls.restore(case, ckpt.arrays)
            except (KeyError, ValueError, IndexError) as exc:
                raise UnreadableCheckpoint(f"checkpoint {path.name} does not hold this solver's state "
                                           f"({type(exc).__name__}: {exc})") from None
        except UnreadableCheckpoint as exc:
            problems.append(str(exc))
            console.print(f"note: {exc}; trying an older one")
            continue
        return ckpt, sim
    raise InputError(f"--resume {where!r}: no readable checkpoint in {rd.checkpoints} ({'; '.join(problems)})")


def run_case(case: Case, out_dir: str | os.PathLike[str] | None = None,
             resume: str | os.PathLike[str] | None = None, progress: bool = True, *,
             max_steps: int | None = None, console=None) -> RunSummary:
    """Run ``case`` into the run directory ``out_dir`` (or continue the run in ``resume``).

    Parameters
    ----------
    case : the validated case (with ``resume``: it must match the checkpoint's case except in ``[run]``).
    out_dir : run directory for a fresh run; earlier outputs there are replaced.
    resume : run directory to continue from its newest checkpoint; outputs continue in place.
    progress : show the Rich progress bar.
    max_steps : stop after this many steps of this call, with a checkpoint (status "interrupted"); for tests
        and for splitting long runs.
    console : a :class:`rich.console.Console` for the messages (default: stdout).

    Raises
    ------
    InputError : the case does not fit in memory (naming numerics.dx), or a bad resume.
    SimulationError : the run blew up; summary.json holds the diagnostic and the last good checkpoint stays.
    """
    from rich.console import Console

    console = console or Console(highlight=False)
    if resume is not None:
        if out_dir is not None and Path(out_dir).resolve() != Path(resume).resolve():
            raise InputError(f"--out {os.fspath(out_dir)!r} and --resume {os.fspath(resume)!r} differ; "
                             "a resumed run continues in its own directory")
        rd = RunDir(Path(resume)).require_run()
    elif out_dir is None:
        raise InputError("an output directory (--out) is required")
    else:
        rd = RunDir(Path(out_dir))
    _Stop(case)  # refuses a stop criterion that can never be met, before anything is written
    sim_cls = _simulation_class()
    estimate = int(sim_cls.estimate_memory(case))
    avail = available_memory_bytes()
    check_memory(case, estimate, avail)

    ckpt = None
    if resume is not None:
        ckpt, sim = _restore_newest(case, rd, sim_cls, console, os.fspath(resume))
        rd.prepare(fresh=False)
    else:
        sim = sim_cls.from_case(case)  # every fault of the case is found before the directory is touched
        rd.prepare(fresh=True)

    loop = _Loop(case, rd, sim, console, progress)
    info = loop.info
    verb = f"resuming at step {sim.step_count}, t = {float(sim.t):.4e} s" if ckpt else "starting"
    console.print(f"ditchsim run {case.case.name} -> {rd.path} ({verb})")
    console.print(f"particles: {loop.n_total:,} (fluid {_info_int(info, 'n_fluid'):,}, wall "
                  f"{_info_int(info, 'n_wall'):,}, body {_info_int(info, 'n_body'):,}); memory estimate "
                  f"{_fmt_bytes(estimate)}" + (f" of {_fmt_bytes(avail)} available" if avail else "")
                  + f"; dx = {case.numerics.dx:g} m")
    reason = str(info.get("c0_reason", ""))
    c0_line = f"c0 = {float(info.get('c0', math.nan)):.4g} m/s"
    console.print(reason if reason.startswith("c0 =") else f"{c0_line}: {reason}")
    if ckpt is not None:
        loop.restore_meta(ckpt.meta)
        loop.last_ckpt = ckpt.path
        loop.open_tables(ckpt.meta)
        rd.write_case(dump_case(case))  # only once the resume is known to fit the run directory
    else:
        rd.write_case(dump_case(case))
        loop.open_tables(None)
        loop.snapshots_due(force_final=False)  # the initial state is snapshot 0
        loop.checkpoint(0.0, 0.0)  # a good state to fall back on from the very start
    summary = loop.run(max_steps)
    reached = f", depth {summary.depth:.4f} m" if math.isfinite(summary.depth) else ""
    console.print(f"{summary.status}: {summary.steps:,} steps to t = {summary.t:.4e} s{reached} in "
                  f"{summary.wall_time_s:.1f} s ({summary.particle_updates_per_s:.3g} particle-updates/s)")
    n_f = max(summary.n_fluid, 1)
    if summary.excluded_particles or summary.left_tank_particles:
        console.print(f"spray out of the simulation: {summary.excluded_particles} particles below the density "
                      f"bound ({summary.excluded_particles / n_f:.3%} of the water), "
                      f"{summary.left_tank_particles} over the side walls ({summary.left_tank_particles / n_f:.3%})")
    return summary
