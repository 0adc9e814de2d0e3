"""Sweeps on a real Dask LocalCluster: one row per run directory, reuse, a failing point, a worker killed
in the middle of a run, Ctrl-C and a second start. Small real SPH runs (dx 0.02 / 0.01 m wedges)."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ditchsim.sweeps.runner import run_sweep
from ditchsim.sweeps.spec import spec_from_dict

distributed = pytest.importorskip("distributed")

QUICK = ["numerics.dx=0.02", "run.until_depth=0.06", "run.snapshots=0", "run.probes=0"]
# a few seconds per run on one thread, with checkpoints every 0.2 s: long enough to be killed in the middle
LONG = ["numerics.dx=0.01", "run.until_depth=0.1", "run.snapshots=0", "run.probes=0", "run.output_every=5",
        "run.checkpoint_every_s=0.2"]


def _spec(axes, sets, name="s", **sweep):
    return spec_from_dict({"sweep": {"name": name, "base": "wedge30", "set": sets, "metrics": ["Fy_peak", "depth"],
                                     **sweep}, "axes": axes})


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "sweep.csv", newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _summary(out: Path, row: dict[str, str]) -> dict:
    return json.loads((out / row["run_dir"] / "summary.json").read_text())


def _one_to_one(out: Path, n: int) -> list[dict[str, str]]:
    rows = _rows(out)
    assert sorted(int(r["point"]) for r in rows) == list(range(n))  # every point exactly once
    dirs = {p.name for p in (out / "runs").iterdir() if p.is_dir()}
    assert {Path(r["run_dir"]).name for r in rows} == dirs and len(dirs) == n  # rows <-> run directories
    for r in rows:
        assert _summary(out, r)["case_hash"] == r["case_hash"]
    return rows


@pytest.fixture(scope="module")
def client():
    from ditchsim.sweeps.cluster import open_client

    with open_client(workers=2) as c:
        yield c


def test_local_cluster_listens_on_loopback_only_with_one_thread_per_worker(client):
    info = client.scheduler_info()
    assert client.scheduler.address.startswith("tcp://127.0.0.1:")
    assert len(info["workers"]) == 2
    for addr, w in info["workers"].items():
        assert addr.startswith("tcp://127.0.0.1:") and w["nthreads"] == 1
    env = client.run(lambda: (os.environ.get("NUMBA_NUM_THREADS"), os.environ.get("OMP_WAIT_POLICY")))
    assert set(env.values()) == {("1", "PASSIVE")}
    dash = client.dashboard_link or ""
    assert dash == "" or "127.0.0.1" in dash


def test_sweep_writes_one_row_per_run_reuses_finished_runs_and_reports_a_failure(client, tmp_path):
    # point 1 gets a sound speed far below the flow's (Mach 16) and CFL 1: it blows up (a real run failure),
    # the others go on
    spec = _spec({"motion.vy": [6.0, 8.0, 10.0], "water.sound_speed": ["auto", 0.5, "auto"],
                  "numerics.cfl": [0.2, 1.0, 0.2]}, QUICK, design="zip")
    res = run_sweep(spec, tmp_path, client=client, progress=False)
    rows = _one_to_one(tmp_path, 3)
    by = {int(r["point"]): r for r in rows}
    assert by[1]["status"] == "failed" and by[1]["message"]
    assert [by[i]["status"] for i in (0, 2)] == ["completed", "completed"]
    assert [r["point"] for r in res.failed] == [1]
    # the metric is what the run wrote: the largest |Fy| of its forces.csv
    for i in (0, 2):
        fy = np.loadtxt(tmp_path / by[i]["run_dir"] / "forces.csv", delimiter=",", skiprows=1)[:, 3]
        assert float(by[i]["Fy_peak [N/m]"]) == pytest.approx(fy[np.argmax(np.abs(fy))], rel=1e-9)
        assert float(by[i]["depth [m]"]) >= 0.06
    # a faster entry gives a larger force (Wagner: F ~ V^2 at a given depth)
    assert float(by[2]["Fy_peak [N/m]"]) > float(by[0]["Fy_peak [N/m]"])
    mtimes = {i: (tmp_path / by[i]["run_dir"] / "forces.csv").stat().st_mtime_ns for i in (0, 2)}
    again = run_sweep(spec, tmp_path, client=client, progress=False)
    rows2 = {int(r["point"]): r for r in _one_to_one(tmp_path, 3)}
    assert [rows2[i]["outcome"] for i in (0, 2)] == ["reused", "reused"]
    assert rows2[1]["outcome"] == "failed" and "not retried" in rows2[1]["message"]
    assert {i: (tmp_path / rows2[i]["run_dir"] / "forces.csv").stat().st_mtime_ns for i in (0, 2)} == mtimes
    assert len(again.rows) == 3


def _wait_for(pred, timeout: float, what: str):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def _mid_run(out: Path) -> Path | None:
    """A run directory with a checkpoint past step 0 and no summary yet: a run in the middle."""
    runs = out / "runs"
    if not runs.is_dir():
        return None
    for d in runs.iterdir():
        ck = sorted((d / "checkpoints").glob("checkpoint_*.npz")) if (d / "checkpoints").is_dir() else []
        if ck and int(ck[-1].stem.split("_")[1]) > 0 and not (d / "summary.json").exists():
            return d
    return None


def test_a_worker_killed_mid_run_loses_nothing_and_duplicates_nothing(tmp_path):
    """Kill the worker process running a point (SIGKILL, for real): the scheduler gives the task to another
    worker, the run resumes from its checkpoint, and sweep.csv has every point exactly once."""
    import threading

    from ditchsim.sweeps.cluster import open_client

    spec = _spec({"motion.vy": [5.0, 7.0, 9.0]}, LONG, name="kill")
    with open_client(workers=2) as c:
        result = {}
        th = threading.Thread(target=lambda: result.setdefault("r", run_sweep(spec, tmp_path, client=c,
                                                                             progress=False)))
        th.start()
        pids = c.run(os.getpid)

        def running_now():
            """A run in the middle and the worker process holding its lock, seen in one poll."""
            d = _mid_run(tmp_path)
            if d is None:
                return None
            lock = str((d / ".lock").resolve())
            for pid in pids.values():
                with contextlib.suppress(OSError):
                    if any(os.path.realpath(f) == lock for f in Path(f"/proc/{pid}/fd").iterdir()):
                        return d, pid
            return None

        victim, owner = _wait_for(running_now, 120, "a run in the middle and its worker")
        os.kill(owner, signal.SIGKILL)
        th.join(timeout=300)
        assert not th.is_alive()
    res = result["r"]
    rows = _one_to_one(tmp_path, 3)
    assert all(r["status"] == "completed" for r in rows), [r["message"] for r in rows]
    killed = next(r for r in rows if Path(r["run_dir"]).name == victim.name)
    s = _summary(tmp_path, killed)
    assert killed["outcome"] == "resumed" and s["resumes"] >= 1 and s["status"] == "completed"
    t = np.loadtxt(victim / "forces.csv", delimiter=",", skiprows=1)[:, 0]
    assert np.all(np.diff(t) > 0)  # the resumed table continues, with no row written twice
    assert s["depth"] >= 0.1
    assert len(res.rows) == 3


def test_ctrl_c_then_the_same_command_reruns_nothing_that_had_finished(tmp_path):
    spec_file = tmp_path / "spec.toml"
    sets = ", ".join(f'"{s}"' for s in [*LONG[:1], "run.until_depth=0.15", *LONG[2:]])
    spec_file.write_text(f'[sweep]\nname = "cc"\nbase = "wedge30"\nset = [{sets}]\nmetrics = ["Fy_peak"]\n'
                         '[axes]\n"motion.vy" = [4.0, 5.0, 6.0, 7.0]\n')
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "ditchsim", "sweep", str(spec_file), "--workers", "2", "--out", str(out),
           "--no-progress"]
    # its own process group, as a terminal's: Ctrl-C sends SIGINT to the command and its workers alike
    # SIGINT at its default in the command: a shell that starts a job in the background (CI, nohup) leaves it
    # ignored, and the child would inherit that
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        _wait_for(lambda: (out / "sweep.csv").is_file() and _mid_run(out), 240, "a finished point and a running one")
        os.killpg(p.pid, signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == 130 and "interrupted (Ctrl-C)" in err and "Traceback" not in err, err
    assert any(r["status"] == "completed" for r in _rows(out))  # the rows written before the interrupt
    # every run that had finished by now (also one that finished while the sweep shut down)
    finished = {}
    for d in (out / "runs").iterdir():
        s = d / "summary.json"
        if s.is_file() and json.loads(s.read_text())["status"] == "completed":
            finished[f"runs/{d.name}"] = (d / "forces.csv").stat().st_mtime_ns
    assert finished and len(finished) < 4
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = _one_to_one(out, 4)
    for row in rows:
        if row["run_dir"] in finished:
            assert row["outcome"] == "reused"
            assert (out / row["run_dir"] / "forces.csv").stat().st_mtime_ns == finished[row["run_dir"]]
        else:
            assert row["outcome"] in ("resumed", "ran")
    assert any(row["outcome"] == "resumed" for row in rows)


def test_reproduce_runs_its_plan_on_the_cluster_with_the_same_reuse_rule(client, tmp_path):
    from ditchsim.reproduce.plan import RunSpec
    from ditchsim.reproduce.report import _run_on_cluster
    from ditchsim.reproduce.runner import ensure_run

    specs = [RunSpec(f"w{v:g}", "wedge30", (f"motion.vy={v}", *QUICK[1:]), dx=0.02) for v in (6.0, 9.0)]
    from rich.console import Console

    quiet = Console(quiet=True)
    outs = _run_on_cluster(specs, tmp_path, quiet, False, False, False, client=client)
    assert [o.status for o in outs] == ["ran", "ran"]
    assert all((tmp_path / s.dirname / "summary.json").is_file() for s in specs)
    # on one machine the same directories are finished runs of this code: reused, not re-simulated
    assert [ensure_run(s, tmp_path, progress=False).status for s in specs] == ["reused", "reused"]
    # and on the cluster again
    assert [o.status for o in _run_on_cluster(specs, tmp_path, quiet, False, False, False, client=client)] == \
        ["reused", "reused"]


@pytest.mark.parametrize("args", [["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], ["--workers", "0"]])
def test_reproduce_and_sweep_refuse_bad_cluster_options_in_one_line(args, capsys):
    from ditchsim.cli import main

    for cmd in (["reproduce", "--only", "calpha"], ["sweep", "envelope_30deg"]):
        with pytest.raises(SystemExit) as e:
            main([*cmd, *args])
        err = capsys.readouterr().err.strip().splitlines()
        assert e.value.code == 2 and len(err) == 1 and "--workers" in err[0]


def test_an_unreachable_scheduler_is_one_line():
    from ditchsim.errors import InputError
    from ditchsim.sweeps.cluster import open_client

    with pytest.raises(InputError, match="--scheduler 'tcp://127.0.0.1:9': cannot connect"), \
            open_client(scheduler="tcp://127.0.0.1:9", timeout="2s"):
        pass


def test_each_worker_checks_a_run_against_its_own_memory_limit(client, tmp_path):
    from ditchsim.cases import load_case
    from ditchsim.sph.run import MEMORY_SHARE, available_memory_bytes
    from ditchsim.sph.simulation import Simulation
    from ditchsim.sweeps.cluster import worker_memory_limit
    from ditchsim.sweeps.runner import PointTask, run_point

    info = client.scheduler_info()["workers"]
    limits = {a: client.submit(worker_memory_limit, workers=[a], pure=False).result() for a in info}
    assert limits == {a: w["memory_limit"] // w["nthreads"] for a, w in info.items()}
    limit = min(limits.values())
    avail = MEMORY_SHARE * (available_memory_bytes() or 0)
    # a run that fits the machine but not one worker's share of it: a spacing whose estimate lies between
    base = load_case("wedge30", QUICK)
    e0 = Simulation.estimate_memory(base)
    target = 0.5 * (limit + avail)
    if not avail > 1.05 * limit:
        pytest.skip("this machine's free memory is no larger than one worker's limit")
    dx, est, case = 0.02, e0, base
    while est < target:  # the estimate grows as 1 / dx^2 over its base
        dx /= 1.05
        case = load_case("wedge30", [*QUICK[1:], f"numerics.dx={dx:.6g}"])
        est = Simulation.estimate_memory(case)
    assert limit < est < avail
    task = PointTask(0, case.model_dump(mode="python"), str(tmp_path / "r"), ("Fy_peak",))
    row = client.submit(run_point, task, pure=False).result()
    assert row["status"] == "failed" and "needs about" in row["message"] and "numerics.dx" in row["message"]
    assert not (tmp_path / "r" / "summary.json").exists()  # refused before anything ran


def test_workers_that_do_not_share_the_output_directory_are_refused(tmp_path):
    from ditchsim.errors import InputError
    from ditchsim.sweeps.cluster import check_shared

    class Blind:  # a cluster whose second worker runs on a node without the file system
        def run(self, fn, path):
            return {"tcp://a:1": fn(path), "tcp://b:1": False}

    with pytest.raises(InputError, match="not visible to 1 of 2 workers"):
        check_shared(Blind(), tmp_path)
    assert list(tmp_path.iterdir()) == []  # the probe file is gone


def test_the_command_exits_1_when_a_point_failed_and_names_it(tmp_path):
    spec = tmp_path / "f.toml"
    sets = ", ".join(f'"{s}"' for s in QUICK)
    spec.write_text(f'[sweep]\nname = "f"\nbase = "wedge30"\nset = [{sets}]\ndesign = "zip"\n[axes]\n'
                    '"motion.vy" = [6.0, 8.0]\n"water.sound_speed" = ["auto", 0.5]\n"numerics.cfl" = [0.2, 1.0]\n')
    r = subprocess.run([sys.executable, "-m", "ditchsim", "sweep", str(spec), "--workers", "1", "--out",
                        str(tmp_path / "o"), "--no-progress"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "1 point failed: 1" in r.stderr
    rows = _one_to_one(tmp_path / "o", 2)
    assert [row["status"] for row in rows] == ["completed", "failed"]
