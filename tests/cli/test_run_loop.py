"""The run loop (ditchsim.sph.run) against a test double of the solver.

The double has the solver's interface (ditchsim.sph.simulation.Simulation) and a chaotic but deterministic
state (a logistic map feeding a variable time step), so a resume that restored anything less than the full
state, or restarted the output tables at the wrong row, would produce a different forces.csv.
"""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from ditchsim.cases import load_case, validate_case
from ditchsim.errors import InputError, SimulationError
from ditchsim.io.checkpoint import latest_checkpoint, load_checkpoint
from ditchsim.io.csv import FORCE_COLUMNS, read_csv
from ditchsim.io.rundir import RunDir
from ditchsim.io.vtu import read_pvd, read_vtu
from ditchsim.sph import run as run_mod
from ditchsim.sph.run import check_memory, run_case
from ditchsim.sph.simulation import StepResult


class FakeSimulation:
    """Test double of the solver: N 'particles' whose state evolves by a logistic map."""

    fail_at: int | None = None  # step at which health() reports a blow-up
    memory_bytes: int | None = None  # override of the memory estimate

    def __init__(self, case, x, t=0.0, step=0):
        self.case, self.x, self.t, self.step_count = case, x, float(t), int(step)
        n = x.size
        self.info = {"n_fluid": n - 7, "n_wall": 5, "n_body": 2, "n_total": n, "c0": 123.0,
                     "c0_reason": "test double", "memory_estimate_bytes": 100 * n}

    @staticmethod
    def _n(case):
        return int(round(0.5 / case.numerics.dx)) * 10

    @classmethod
    def estimate_memory(cls, case):
        return cls.memory_bytes if cls.memory_bytes is not None else 100 * cls._n(case)

    @classmethod
    def from_case(cls, case):
        n = cls._n(case)
        return cls(case, np.linspace(0.1, 0.9, n))

    def _depth(self):
        return self.case.body.start_depth + self.case.motion.vy * self.t

    def step(self):
        self.x = 3.9 * self.x * (1.0 - self.x)  # chaotic: any lost digit shows up within a few steps
        dt = 1e-4 * (0.5 + self.x[0])
        self.t += dt
        self.step_count += 1
        return StepResult(self.t, dt, self._depth(), float(self.x.sum()), float(self.x.mean() * 1e3), 0.0,
                        self.case.motion.vy)

    def probe_points(self):
        return np.column_stack([np.linspace(0, 1, self.case.run.probes), np.zeros(self.case.run.probes)])

    def probe_pressures(self):
        return self.x[: self.case.run.probes] * 1e5

    def snapshot_fields(self):
        n = self.x.size
        return {"position": np.column_stack([self.x, np.arange(n) * 0.01]), "velocity": np.zeros((n, 2)),
                "pressure": self.x * 10, "density": 1000 + self.x, "kind": np.zeros(n, dtype=np.int8)}

    def snapshot_pieces(self):
        yield self.snapshot_fields()

    def health(self):
        if self.fail_at is not None and self.step_count >= self.fail_at:
            raise SimulationError(f"step {self.step_count}: density out of bounds at particle 3 (x = 0.1 m)")

    def state_arrays(self, copy=True):
        return {"x": self.x.copy() if copy else self.x, "t": np.array(self.t), "step": np.array(self.step_count)}

    @classmethod
    def restore(cls, case, arrays):
        return cls(case, arrays["x"].copy(), float(arrays["t"]), int(arrays["step"]))


def _case(**over):
    sets = ["numerics.dx=0.01", "run.until_depth=0.02", "run.output_every=3", "run.snapshots=4",
            "run.probes=3"] + [f"{k}={v}" for k, v in over.items()]
    return load_case("wedge30", sets)


def test_fresh_run_writes_the_run_directory(fake, tmp_path):
    case = _case()
    s = run_case(case, tmp_path / "r", progress=False)
    rd = RunDir(tmp_path / "r")
    assert s.status == "completed"
    # stopping rule: the first step at or past 0.02 m (vy = 10 m/s in the double)
    f = read_csv(rd.forces)
    assert f.columns == FORCE_COLUMNS
    assert f["depth"][-1] >= 0.02 and f["depth"][-2] < 0.02
    # one row every output_every steps, plus the final step
    assert len(f) == s.steps // 3 + (1 if s.steps % 3 else 0)
    p = read_csv(rd.probes)
    assert p.columns == ["time [s]", "depth [m]", "p0 [Pa]", "p1 [Pa]", "p2 [Pa]"]
    assert np.array_equal(p["time"], f["time"])
    # the resolved case reloads to the same case
    assert validate_case(tomllib.loads(rd.case_file.read_text())) == case
    # snapshots: initial state, evenly spaced, final; ParaView series lists them with increasing times
    series = read_pvd(rd.pvd)
    assert len(series) == 4
    times = [t for t, _ in series]
    assert times[0] == 0.0 and times == sorted(times) and times[-1] == pytest.approx(f["time"][-1])
    mesh = read_vtu(series[-1][1])
    assert mesh.points.shape == (FakeSimulation._n(case), 3)
    assert set(mesh.point_data) >= {"velocity", "pressure", "density", "kind"}
    summary = json.loads(rd.summary.read_text())
    assert summary["particles"] == FakeSimulation._n(case) and summary["steps"] == s.steps
    assert summary["c0"] == 123.0 and 0 < summary["dt_min"] <= summary["dt_max"]
    assert summary["particle_updates_per_s"] > 0
    assert latest_checkpoint(rd.checkpoints) is not None


def test_resume_reproduces_forces_exactly(fake, tmp_path):
    case = _case(**{"run.checkpoint_every_s": 1e-9})  # periodic checkpoints at wall-clock-dependent steps
    ref = run_case(case, tmp_path / "ref", progress=False)
    part = run_case(case, tmp_path / "cut", progress=False, max_steps=17)
    assert part.status == "interrupted" and part.steps == 17
    rd = RunDir(tmp_path / "cut")
    # a kill after the checkpoint: rows past it and a half-written line must not survive the resume
    with open(rd.forces, "a") as fh:
        fh.write("9.9,9.9,9.9,9.9\n1.0,2.")
    done = run_case(case, resume=tmp_path / "cut", progress=False)
    assert done.status == "completed" and done.steps == ref.steps and done.resumes == 1
    ref_rd = RunDir(tmp_path / "ref")
    assert rd.forces.read_bytes() == ref_rd.forces.read_bytes()
    assert rd.probes.read_bytes() == ref_rd.probes.read_bytes()
    assert [t for t, _ in read_pvd(rd.pvd)] == [t for t, _ in read_pvd(ref_rd.pvd)]


def test_resume_in_several_pieces(fake, tmp_path):
    case = _case()
    ref = run_case(case, tmp_path / "ref", progress=False)
    run_case(case, tmp_path / "cut", progress=False, max_steps=5)
    while run_case(case, resume=tmp_path / "cut", progress=False, max_steps=4).status != "completed":
        pass
    assert (tmp_path / "cut/forces.csv").read_bytes() == (tmp_path / "ref/forces.csv").read_bytes()
    assert json.loads((tmp_path / "cut/summary.json").read_text())["steps"] == ref.steps


def test_resume_refuses_another_case(fake, tmp_path):
    run_case(_case(), tmp_path / "r", progress=False, max_steps=3)
    with pytest.raises(InputError, match="different case"):
        run_case(_case(**{"body.deadrise_deg": 20}), resume=tmp_path / "r", progress=False)


def test_resume_needs_a_checkpoint(fake, tmp_path):
    with pytest.raises(InputError, match="not a ditchsim run directory"):
        run_case(_case(), resume=tmp_path, progress=False)


def test_blow_up_keeps_the_last_good_checkpoint(fake, tmp_path):
    fake.fail_at = 10
    with pytest.raises(SimulationError, match="density out of bounds"):
        run_case(_case(), tmp_path / "r", progress=False)
    rd = RunDir(tmp_path / "r")
    summary = json.loads(rd.summary.read_text())
    assert summary["status"] == "failed" and "step 1" in summary["diagnostic"]
    ck = load_checkpoint(summary["last_checkpoint"])
    assert ck.meta["step"] < 10  # written before the blow-up, from a state that passed the health check
    # the rows written before the failure are complete, and the failed state is there to look at
    assert len(read_csv(rd.forces)) >= 1
    assert read_vtu(rd.snapshots / "failure.vtu").points.shape[0] == summary["particles"]


def test_memory_refusal_names_dx_and_the_figure(fake, tmp_path):
    fake.memory_bytes = 10**15  # 1 PB: more than any machine here
    with pytest.raises(InputError, match=r"numerics\.dx = 0\.01 m needs about \d+\.\d+ GiB"):
        run_case(_case(), tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()  # refused before anything was written


def test_check_memory_threshold():
    case = _case()
    check_memory(case, 79, 100)  # within the 80 % share: accepted
    with pytest.raises(InputError, match="increase numerics.dx"):
        check_memory(case, 81, 100)
    check_memory(case, 10**18, None)  # unknown availability: not refused


def test_available_memory_is_plausible():
    avail = run_mod.available_memory_bytes()
    assert avail is None or 1e7 < avail < 1e14


def test_until_time_stops_at_the_time(fake, tmp_path):
    case = load_case("wedge30", ["numerics.dx=0.01", "run.until_time=0.002", "run.output_every=3"])
    s = run_case(case, tmp_path / "r", progress=False)
    f = read_csv(tmp_path / "r/forces.csv")
    assert f["time"][-1] >= 0.002 and f["time"][-2] < 0.002 and math.isclose(s.t, f["time"][-1])


def test_a_stalled_body_stops_the_run(fake, tmp_path, monkeypatch):
    # a body that stops short of run.until_depth (e.g. a light free drop) must not run for ever
    monkeypatch.setattr(FakeSimulation, "_depth", lambda self: min(0.005, self.case.motion.vy * self.t))
    with pytest.raises(SimulationError, match="stalled"):
        run_case(_case(), tmp_path / "r", progress=False)
    assert json.loads((tmp_path / "r/summary.json").read_text())["status"] == "failed"


def test_until_depth_needs_a_downward_speed(fake, tmp_path):
    with pytest.raises(InputError, match="motion.vy"):
        run_case(_case(**{"motion.vy": 0.0}), tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()
