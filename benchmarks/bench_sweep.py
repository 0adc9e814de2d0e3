"""A 12-run sweep on a 2-worker Dask LocalCluster against the same 12 runs one after another.

Prints, from one invocation on one machine:

* serial: the 12 runs back to back in this process, with Numba on all cores (what a user would do
  without a cluster) and with one thread (a worker's set-up);
* sweep: the same 12 points as ``ditchsim sweep --workers 2`` (fresh run directories), its wall time
  with and without the cluster's start, and the ratio to the serial time;
* scheduling overhead per run: (workers x sweep wall time - sum of the runs' own times on their workers,
  set-up included) / runs, i.e. the time a worker was not making a run: task transfer, reading the metrics,
  writing sweep.csv, idling at the end.

The runs are the bundled 30 deg wedge at dx 0.01 m to 0.06 m depth (about 10,000 particles, 1,000 steps,
2-4 s each), at 12 entry speeds. Nothing is asserted: the figures go into the issue's closing note.

    python benchmarks/bench_sweep.py [--runs 12] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from ditchsim import _threads

SETS = ["numerics.dx=0.01", "run.until_depth=0.06", "run.snapshots=0", "run.probes=0"]


def _serial(cases, root: Path, threads: int) -> float:
    import numba
    from rich.console import Console

    from ditchsim.sph.run import run_case

    numba.set_num_threads(threads)
    quiet = Console(quiet=True)
    t0 = time.perf_counter()
    for i, c in enumerate(cases):
        run_case(c, root / f"r{i}", progress=False, console=quiet)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=12)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    import numba

    from ditchsim.cases import load_case
    from ditchsim.sweeps.cluster import open_client
    from ditchsim.sweeps.runner import run_sweep
    from ditchsim.sweeps.spec import spec_from_dict

    speeds = [4.0 + 0.5 * i for i in range(args.runs)]
    cases = [load_case("wedge30", [*SETS, f"motion.vy={v}"]) for v in speeds]
    cores = numba.config.NUMBA_NUM_THREADS
    with tempfile.TemporaryDirectory(prefix="ditchsim-bench-sweep-") as tmp:
        root = Path(tmp)
        _serial(cases[:1], root / "warm", cores)  # compile (or load from Numba's cache) outside the timing
        print(f"bench_sweep: {args.runs} runs of wedge30 ({', '.join(SETS)}), vy {speeds[0]:g}-{speeds[-1]:g} "
              f"m/s; {os.cpu_count()} cores; threading layer {_threads.layer_in_use()}")
        t_all = _serial(cases, root / "serial_all", cores)
        t_one = _serial(cases, root / "serial_one", 1)
        print(f"serial, {cores} threads: {t_all:7.1f} s   ({t_all / args.runs:.2f} s per run)")
        print(f"serial, 1 thread:  {t_one:7.1f} s   ({t_one / args.runs:.2f} s per run)")
        spec = spec_from_dict({"sweep": {"name": "bench", "base": "wedge30", "set": SETS, "metrics": ["Fy_peak"]},
                               "axes": {"motion.vy": speeds}})
        t0 = time.perf_counter()
        with open_client(workers=args.workers) as c:
            c.run(lambda: __import__("ditchsim.sph.simulation"))  # the workers import the solver before the clock
            t_start = time.perf_counter() - t0
            t1 = time.perf_counter()
            res = run_sweep(spec, root / "sweep", client=c, progress=False)
            t_sweep = time.perf_counter() - t1
        t_total = time.perf_counter() - t0
        inside = sum(float(r.get("wall_s") or 0.0) for r in res.rows)  # each run, set-up included, on its worker
        overhead = (args.workers * t_sweep - inside) / args.runs
        ok = sum(r["status"] == "completed" for r in res.rows)
        print(f"sweep, {args.workers} workers x 1 thread: {t_sweep:7.1f} s for {ok}/{args.runs} points "
              f"(+ {t_start:.1f} s to start the cluster and import the solver: {t_total:.1f} s in all)")
        print(f"sweep / serial {cores} threads: {t_sweep / t_all:.2f} (with the start: {t_total / t_all:.2f}); "
              f"sweep / serial 1 thread: {t_sweep / t_one:.2f}")
        print(f"scheduling overhead: {overhead:.2f} s per run (sum of runs' own wall time {inside:.1f} s on "
              f"{args.workers} workers over {t_sweep:.1f} s)")
        try:
            print("load average (1, 5, 15 min): " + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
        except OSError:
            pass


if __name__ == "__main__":
    main()
