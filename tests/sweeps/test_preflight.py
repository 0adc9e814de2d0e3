"""A sweep refuses, before any run and in one line, every point that its run would refuse when it starts: one
that cannot fit in the memory a run gets (the local workers' share of this machine, or the largest limit a
cluster's workers report), one whose layout or body the solver refuses, a metric a run cannot give, an --out
that cannot be made. ``--dry-run`` refuses the same points the same way."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from ditchsim.errors import InputError
from ditchsim.sweeps.runner import run_sweep
from ditchsim.sweeps.spec import load_spec, spec_from_dict
from tests.conftest import run_cli

SETS = ["numerics.dx=0.02", "run.until_depth=0.02", "run.snapshots=0", "run.probes=0"]
GIB = 2.0**30


def _spec_file(tmp_path, axes: str, sets=SETS, name="p", extra="") -> str:
    spec = tmp_path / f"{name}.toml"
    quoted = ", ".join(f'"{s}"' for s in sets)
    spec.write_text(f'[sweep]\nname = "{name}"\nbase = "wedge30"\nset = [{quoted}]\n{extra}[axes]\n{axes}\n')
    return str(spec)


def _one_line(code, out, err) -> str:
    assert code == 2, (code, out, err)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ditchsim: error: "), lines[0]
    return lines[0]


def _physical_memory() -> int:
    return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def _estimate(*sets: str) -> float:
    from ditchsim.cases import load_case
    from ditchsim.sph.simulation import Simulation

    return float(Simulation.estimate_memory(load_case("wedge30", [*SETS, *sets])))


def _dx_for(target: float) -> float:
    """A spacing whose memory estimate is about ``target`` bytes (it grows as 1 / dx^2 over a fixed base)."""
    dx = 0.02
    while _estimate(f"numerics.dx={dx:.6g}") < target:
        dx /= 1.02
    return float(f"{dx:.6g}")


# ---------------------------------------------------------------------------------------------- local memory


def test_a_point_larger_than_the_machine_is_refused_by_the_dry_run_and_the_sweep_before_anything_runs(tmp_path):
    est = _estimate("numerics.dx=1e-05")
    if not est > _physical_memory():
        pytest.skip("this machine has more memory than the huge point needs")
    spec = _spec_file(tmp_path, '"numerics.dx" = [0.02, 1e-05]')
    out = tmp_path / "out"
    for extra in (["--dry-run", "--workers", "2"], ["--workers", "2", "--no-progress"]):
        r = subprocess.run([sys.executable, "-m", "ditchsim", "sweep", spec, "--out", str(out), *extra],
                           capture_output=True, text=True, timeout=300)
        line = _one_line(r.returncode, "", r.stderr)
        assert r.stdout == ""  # no table, no progress: nothing listed as if it could run
        # the point (its number and its key value), its estimate (the single-run check's figure) and the limit
        assert "point 1 (numerics.dx = 1e-05)" in line, line
        assert f"needs about {est / GIB:.2f} GiB" in line, line
        assert "GiB is available" in line and "2 local workers run at once" in line, line
        assert not out.exists()  # nothing written, nothing ran


def test_the_local_limit_is_this_machines_memory_shared_by_the_workers_that_run_at_once(tmp_path, monkeypatch):
    from ditchsim.sph import run as run_mod
    from ditchsim.sph.run import MEMORY_SHARE

    avail = 8 * GIB  # the machine's available memory, held fixed: it moves between two reads on a busy machine
    monkeypatch.setattr(run_mod, "available_memory_bytes", lambda: avail)
    # a run that fits this machine (0.8 of its memory) but not half of it (0.4): one at 0.6
    dx = _dx_for(0.6 * avail)
    est = _estimate(f"numerics.dx={dx}")
    assert MEMORY_SHARE * avail / 2 < est < MEMORY_SHARE * avail
    two = _spec_file(tmp_path, f'"numerics.dx" = [{dx}, {dx * 1.001:.6g}]', name="two")
    one = _spec_file(tmp_path, f'"numerics.dx" = [{dx}]', name="one")
    out = str(tmp_path / "out")
    # two such runs on two workers at once: each gets half the machine, refused
    line = _one_line(*run_cli("sweep", two, "--dry-run", "--workers", "2", "--out", out))
    assert "point 0" in line and "2 local workers run at once" in line, line
    # one worker runs them one at a time; and one point runs alone on two workers (the cluster gets one)
    for spec, workers in ((two, "1"), (one, "2")):
        code, text, err = run_cli("sweep", spec, "--dry-run", "--workers", workers, "--out", out)
        assert code == 0, err
        assert "would" in text and "run" in text  # the dry run's table, as before
    assert not os.path.exists(out)


def test_a_reused_finished_point_is_not_held_to_the_memory_check(tmp_path, monkeypatch):
    """A point whose run directory holds a finished run of this code runs nothing: a limit too small for any
    run refuses the other points, not it."""
    from ditchsim.sph.ensure import ensure_run_dir
    from ditchsim.sweeps import preflight
    from ditchsim.sweeps.spec import build_points

    spec = spec_from_dict({"sweep": {"name": "r", "base": "wedge30", "set": SETS}, "axes": {"motion.vy": [5.0, 6.0]}})
    pts = build_points(spec)
    out = tmp_path / "out"
    assert ensure_run_dir(pts[0].case, out / "runs" / pts[0].dirname).status == "ran"
    monkeypatch.setattr(preflight, "local_memory_limit",
                        lambda n: preflight.MemoryLimit(1, "a test limit of one byte"))
    with pytest.raises(InputError) as e:
        run_sweep(spec, out, workers=1, progress=False)
    assert "point 1 (motion.vy = 6.0)" in str(e.value) and "a test limit of one byte" in str(e.value)
    assert not (out / "sweep.csv").exists()


def test_a_dry_run_says_when_this_machines_memory_is_not_known(tmp_path, monkeypatch, capsys):
    """Without this machine's available memory nothing is refused on memory, and the local dry run says so."""
    from ditchsim.sph import run as run_mod
    from ditchsim.sweeps.cli import dry_run
    from ditchsim.sweeps.spec import build_points

    monkeypatch.setattr(run_mod, "available_memory_bytes", lambda: None)
    spec = spec_from_dict({"sweep": {"name": "m", "base": "wedge30", "set": SETS}, "axes": {"motion.vy": [5.0]}})
    dry_run(spec, build_points(spec), 1, tmp_path / "out")
    assert "memory: this machine's available memory is not known" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------- cluster memory


class _Info:
    def __init__(self, workers):
        self.workers = workers

    def scheduler_info(self):
        return {"workers": self.workers}


def test_the_cluster_limit_is_the_largest_a_worker_reports_per_run():
    from ditchsim.sweeps.preflight import cluster_memory_limit

    lim = cluster_memory_limit(_Info({"tcp://a:1": {"memory_limit": 8 * 2**30, "nthreads": 4},  # 2 GiB a run
                                      "tcp://b:1": {"memory_limit": 3 * 2**30, "nthreads": 1},  # 3 GiB
                                      "tcp://c:1": {"memory_limit": None, "nthreads": 1}}))
    assert lim.bytes == 3 * 2**30 and "tcp://b:1" in lim.where
    none = cluster_memory_limit(_Info({"tcp://a:1": {"memory_limit": 0, "nthreads": 1}}))
    assert none.bytes is None and "report no memory limit" in none.where


def _cluster(memory_limit):
    """A one-worker cluster in this process on 127.0.0.1, its worker reporting ``memory_limit``."""
    import logging

    distributed = pytest.importorskip("distributed")
    return distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0", memory_limit=memory_limit,
                                    silence_logs=logging.CRITICAL)


@pytest.fixture(scope="module")
def limited_cluster():
    with _cluster(2**30) as cluster:
        yield cluster


def test_with_a_scheduler_a_point_over_the_workers_limit_is_refused_before_any_task(tmp_path, limited_cluster):
    from ditchsim.sph.run import MEMORY_SHARE

    dx = _dx_for(1.5 * GIB)  # over 0.8 of the worker's 1 GiB, far under this machine's memory
    est = _estimate(f"numerics.dx={dx}")
    assert est > MEMORY_SHARE * GIB
    spec = _spec_file(tmp_path, f'"numerics.dx" = [0.02, {dx}]')
    out = tmp_path / "out"
    addr = limited_cluster.scheduler_address
    for extra in (["--dry-run"], ["--no-progress"]):
        line = _one_line(*run_cli("sweep", spec, "--scheduler", addr, "--out", str(out), *extra))
        assert f"point 1 (numerics.dx = {dx})" in line and f"needs about {est / GIB:.2f} GiB" in line, line
        assert "memory_limit 1.00 GiB" in line, line
        assert not out.exists()
    assert not limited_cluster.scheduler.tasks  # no task reached the cluster
    # the small point alone fits the worker: the dry run lists it
    ok = _spec_file(tmp_path, '"numerics.dx" = [0.02]', name="ok")
    code, text, err = run_cli("sweep", ok, "--scheduler", addr, "--out", str(out), "--dry-run")
    assert code == 0 and "would" in text, err


def test_workers_without_a_memory_limit_are_said_to_have_none_and_nothing_is_refused(tmp_path):
    dx = _dx_for(1.5 * GIB)
    spec = _spec_file(tmp_path, f'"numerics.dx" = [{dx}]')
    with _cluster(0) as cluster:
        code, text, err = run_cli("sweep", spec, "--scheduler", cluster.scheduler_address, "--out",
                                  str(tmp_path / "out"), "--dry-run")
    assert code == 0, err
    assert "report no memory limit" in text


# ------------------------------------------------------------------------------- points that cannot run at all


def test_a_body_without_particles_is_refused_as_its_run_would_be(tmp_path):
    from ditchsim.cases import load_case
    from ditchsim.sph.simulation import Simulation

    # the run's build refuses it: a wedge 2 mm wide holds no particle at dx = 2 cm
    with pytest.raises(InputError, match="holds no particle"):
        Simulation.from_case(load_case("wedge30", [*SETS, "body.half_width=0.001"]))
    spec = _spec_file(tmp_path, '"body.half_width" = [0.3, 0.001]')
    out = tmp_path / "out"
    line = _one_line(*run_cli("sweep", spec, "--dry-run", "--out", str(out)))
    assert "point 1 (body.half_width = 0.001)" in line and "holds no particle at numerics.dx = 0.02 m" in line
    with pytest.raises(InputError, match=r"point 1 \(body.half_width = 0.001\).*holds no particle"):
        run_sweep(load_spec(spec), out, workers=1, progress=False)
    assert not out.exists()


def test_a_point_whose_layout_is_refused_stops_the_sweep_before_its_other_points_run(tmp_path):
    # a body that does not move down never reaches run.until_depth: the run refuses it before it starts, so
    # the sweep refuses it before point 0 runs (it used to run point 0 and fail point 1)
    spec = _spec_file(tmp_path, '"motion.vy" = [5.0, 0.0]')
    out = tmp_path / "out"
    line = _one_line(*run_cli("sweep", spec, "--dry-run", "--out", str(out)))
    assert "point 1 (motion.vy = 0.0)" in line and "never reaches run.until_depth" in line, line
    with pytest.raises(InputError, match=r"point 1 \(motion.vy = 0.0\)"):
        run_sweep(load_spec(spec), out, workers=1, progress=False)
    assert not out.exists()


@pytest.mark.parametrize("metric", ["Fy_peak", "Fx_peak", "C_alpha_eff"])
def test_a_force_metric_of_a_3d_case_is_refused(tmp_path, metric):
    from ditchsim.io.csv import FORCE_COLUMNS_3D

    # what a 3D run writes has no force per metre of span for the metric to read
    assert "Fy [N/m]" not in FORCE_COLUMNS_3D and "Fx [N/m]" not in FORCE_COLUMNS_3D
    spec = spec_from_dict({"sweep": {"name": "d3", "base": "plate30", "set": ["numerics.dx=0.01", "case.dimension=3",
                                                                              "run.until_depth=0.02"],
                                     "metrics": [metric]}, "axes": {"motion.vy": [5.0]}})
    with pytest.raises(InputError) as e:
        run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    msg = str(e.value)
    assert "\n" not in msg and metric in msg and "case.dimension = 3" in msg and "allowed in 3D" in msg
    assert not (tmp_path / "out").exists()


def test_first_failure_depth_of_a_rigid_3d_flaperon_is_refused(tmp_path):
    spec = spec_from_dict({"sweep": {"name": "f3", "base": "flaperon3d_guided", "metrics": ["first_failure_depth"]},
                           "axes": {"motion.vy": [10.16]}})
    with pytest.raises(InputError, match="first_failure_depth.*rigid"):
        run_sweep(spec, tmp_path / "out", workers=1, progress=False)


@pytest.mark.parametrize("where", ["file", "below_file"])
def test_an_out_that_cannot_be_made_is_refused_by_the_dry_run_too(tmp_path, where):
    f = tmp_path / "afile"
    f.write_text("x")
    out = f if where == "file" else f / "sub"
    spec = _spec_file(tmp_path, '"motion.vy" = [5.0]')
    line = _one_line(*run_cli("sweep", spec, "--dry-run", "--out", str(out)))
    assert f"--out {str(out)!r}" in line and "not a directory" in line, line
    assert f.read_text() == "x"


def test_a_sweep_that_can_run_still_dry_runs_as_before(tmp_path):
    spec = _spec_file(tmp_path, '"motion.vy" = [5.0, 6.0]')
    code, text, err = run_cli("sweep", spec, "--dry-run", "--out", str(tmp_path / "out"))
    assert code == 0, err
    assert "sweep p: 2 points (grid)" in text and "to run:" in text and "largest run" in text
    assert "memory:" not in text  # a limit was known: no note


def test_the_dry_runs_time_is_shared_by_the_workers_the_cluster_will_have(tmp_path):
    # one point to run: the local cluster gets one worker, whatever --workers asks, and its time is the whole
    one = _spec_file(tmp_path, '"motion.vy" = [9.0]', name="one")
    code, text, err = run_cli("sweep", one, "--dry-run", "--workers", "2", "--out", str(tmp_path / "o"))
    assert code == 0, err
    flat = " ".join(text.split())
    total = re.search(r"to run: (\S+ \S+) of run time", flat).group(1)
    assert f"on 1 worker about {total}" in flat
