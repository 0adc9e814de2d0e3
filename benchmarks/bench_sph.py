"""Throughput of the 2D SPH solver: particle-updates per second, bytes per particle, seconds per step.

Particle-updates per second = (all particles, fluid + dummies) x steps / solver seconds (the peers' measure).
Part 1 scales a dam-break tank to N ~ 1e4, 1e5 (and 4e5 with --large). Part 2 runs the peer dam break
(DualSPHysics' CaseDambreakVal2D, examples/main/01_DamBreak of its repository; Dominguez et al. 2022,
Comput. Part. Mech. 9, 867-895: a 1 m x 2 m column in a 4 m x 3 m tank, dx = 0.01 m, 0.1 s, h = sqrt(2) dx,
Wendland C2, alpha 0.02, delta 0.1, c0 = 88.4 m/s, CFL 0.2) with ditchsim, with and without its 2D neighbour
list (numerics.neighbour_list), then, back to back in the same invocation on the same machine, with the peers
that are installed here:

* DualSPHysics, when DSPH_BIN (its CPU executable) and DSPH_CASE (the GenCase output of CaseDambreakVal2D,
  path and name without extension) are set: ``DSPH_BIN -name DSPH_CASE -dirout OUT -ompthreads:N -tmax:0.1
  -sv:none -svres:1`` with LD_LIBRARY_PATH = the executable's directory; steps, particles and the simulation
  runtime come from OUT/Run.out;
* PySPH, when PYSPH (its command) is set or ``pysph`` is on PATH: its own dam_break_2d.

No peer figure is ever quoted from elsewhere: a peer that is not run here has no figure. The peers get the
environment this benchmark was given (not ditchsim's OMP_WAIT_POLICY default); N threads = Numba's. The
threading layer in use and the load of other processes are printed (shared machine).

    python benchmarks/bench_sph.py [--large] [--threads N] [--quick]
    DSPH_BIN=/path/to/DualSPHysics5.4CPU_linux64 DSPH_CASE=/path/to/CaseDambreakVal2D_out/CaseDambreakVal2D \
        PYSPH=/path/to/pysph python benchmarks/bench_sph.py
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from ditchsim import _threads

# the peer scheme, pinned here so that edits of the bundled case do not change the benchmark
PEER_SCHEME = ["numerics.kernel='wendland_c2'", "numerics.h_over_dx=1.4142", "numerics.artificial_viscosity=0.02",
               "numerics.density_diffusion=0.1", "numerics.cfl=0.2", "water.sound_speed=88.4",
               "numerics.shifting=false", "numerics.pressure_floor='none'"]
PEER_DX, PEER_TMAX = 0.01, 0.1


def _load() -> str:
    try:
        return "load average (1, 5, 15 min): " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "load average unavailable"


def _timed(sim, steps: int | None = None, until: float | None = None) -> tuple[float, int]:
    t0 = time.perf_counter()
    n = 0
    while (steps is not None and n < steps) or (until is not None and sim.t < until):
        sim.step()
        n += 1
    return time.perf_counter() - t0, n


def scaling(sizes: list[float]) -> None:
    from ditchsim.cases import load_case
    from ditchsim.sph.simulation import Simulation

    print("N target | particles | array bytes/particle | s/step (best) | updates/s best | updates/s median")
    for n_target in sizes:
        # dam-break tank 4 m x 3 m with a 1 x 2 m column: fluid ~ 2 m^2 / dx^2
        dx = math.sqrt(2.0 / n_target)
        case = load_case("dambreak", [f"numerics.dx={dx:.6g}", "run.until_time=1.0", *PEER_SCHEME])
        sim = Simulation.from_case(case)
        _timed(sim, steps=3)  # warm-up (compilation is cached, first touches of memory)
        tot = sim.info["n_total"]
        per_batch = max(4, int(4e5 / tot))
        # five batches: the best one is the least disturbed by the other processes on this shared machine
        secs = sorted(_timed(sim, steps=per_batch)[0] / per_batch for _ in range(5))
        print(f"{n_target:8.0e} | {tot:9d} | {sim.info['bytes_per_particle']:20.1f} | {secs[0]:13.5f} | "
              f"{tot / secs[0]:14.3e} | {tot / secs[2]:.3e}")


#: ditchsim's variants in the side-by-side table: (label, overrides): the default (the 2D neighbour list with the
#: candidates kept across steps), the list searched by the cell walk every step, and no list (every pass walks)
VARIANTS = (("ditchsim", []),
            ("ditchsim, neighbour_skin = 0", ["numerics.neighbour_skin=0"]),
            ("ditchsim, neighbour_list = false", ["numerics.neighbour_list=false"]))


def peer_case(dx: float = PEER_DX, tmax: float = PEER_TMAX, label: str = "ditchsim",
              sets: list[str] | None = None) -> dict:
    """ditchsim on the peer dam break with the case overrides ``sets`` (:data:`VARIANTS`); returns its row of
    the side-by-side table."""
    from ditchsim.cases import load_case
    from ditchsim.sph.simulation import Simulation

    t0 = time.perf_counter()
    case = load_case("dambreak", [f"numerics.dx={dx:g}", f"run.until_time={tmax:g}", *PEER_SCHEME, *(sets or [])])
    sim = Simulation.from_case(case)
    build = time.perf_counter() - t0
    info = sim.info
    print(f"peer dam break: {info['n_fluid']} fluid + {info['n_wall']} wall particles, dx = {info['dx']} m, "
          f"h = {info['h']:.5f} m, c0 = {info['c0']} m/s; {_load()}")
    sec, n = _timed(sim, until=tmax)
    rate = info["n_total"] * n / sec
    q = sim.skin
    print(f"  {label}: " + (f"candidates rebuilt {q.rebuilds} times in {n} steps" if q is not None else
                            "no candidates kept (the cells are sorted every step)"))
    print(f"  ditchsim: {tmax:g} s simulated in {n} steps, {sec:.2f} s solver time ({build:.2f} s to build): "
          f"{rate:.3e} particle-updates/s ({info['n_fluid'] * n / sec:.3e} counting fluid particles only; we "
          f"carry {info['n_layers']} wall layers); threading layer {_threads.layer_in_use()}")
    return {"code": label, "particles": int(info["n_total"]),
            "steps": n, "wall": build + sec, "runtime": sec, "rate": rate}


def _peer_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """The environment this benchmark was given (without ditchsim's defaults), plus ``extra``."""
    env = _threads.user_environ()
    env.update(extra or {})
    return env


def _int(text: str) -> int:
    return int(text.replace(",", ""))


def dualsphysics_side_by_side(exe: str, case: str, threads: int, tmax: float = PEER_TMAX) -> dict | None:
    """Run DualSPHysics on its CaseDambreakVal2D to ``tmax`` and return its row (None if it failed)."""
    lib = os.path.dirname(os.path.abspath(exe))
    old = os.environ.get("LD_LIBRARY_PATH")
    env = _peer_env({"LD_LIBRARY_PATH": lib + (f":{old}" if old else "")})
    print(f"DualSPHysics {exe} on {case}, {threads} OpenMP threads; {_load()}")
    with tempfile.TemporaryDirectory() as out:
        cmd = [exe, "-name", case, "-dirout", out, f"-ompthreads:{threads}", f"-tmax:{tmax:g}", "-sv:none",
               "-svres:1"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=3600)
        wall = time.perf_counter() - t0
        log = Path(out) / "Run.out"
        text = log.read_text(errors="replace") if log.exists() else ""
    steps = re.search(r"Steps of simulation\.*:\s*([\d,]+)", text)
    runtime = re.search(r"Simulation Runtime\.*:\s*([0-9.eE+-]+)", text)
    particles = re.search(r"Particles of simulation \(initial\)\s*:\s*([\d,]+)", text)
    if proc.returncode != 0 or not (steps and runtime and particles):
        tail = (proc.stdout + proc.stderr).strip().splitlines()[-5:]
        print(f"  DualSPHysics failed (exit code {proc.returncode}; Run.out {'found' if text else 'missing'}): "
              + " | ".join(tail))
        return None
    n, k, rt = _int(particles.group(1)), _int(steps.group(1)), float(runtime.group(1))
    rate = n * k / rt
    print(f"  DualSPHysics: {tmax:g} s simulated in {k} steps, {rt:.2f} s simulation runtime (Run.out), "
          f"{wall:.2f} s wall: {rate:.3e} particle-updates/s ({n} particles)")
    return {"code": "DualSPHysics", "particles": n, "steps": k, "wall": wall, "runtime": rt, "rate": rate}


def pysph_side_by_side(pysph: str, tmax: float = PEER_TMAX) -> list[dict]:
    """Run PySPH's own dam_break_2d (its default dx = 0.03 and, at our peer resolution, dx = 0.01) to ``tmax``
    in this same invocation and return its rows: particle-updates per second = particles x acceleration
    evaluations / run seconds, from its profile_info.csv. ``pysph``: its command (env PYSPH, or on PATH; it may
    live in another virtual environment, e.g. ``python -m venv /tmp/p && /tmp/p/bin/pip install pysph``)."""
    rows = []
    for dx, extra in (("0.03", []), ("0.03", ["--openmp"]), ("0.01", ["--openmp"])):
        label = f"PySPH dam_break_2d dx {dx}{' OpenMP' if extra else ' serial'}"
        with tempfile.TemporaryDirectory() as out:
            cmd = [pysph, "run", "dam_break_2d", "--tf", f"{tmax:g}", "--disable-output", "--dx", dx, "-d", out,
                   *extra]
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800, env=_peer_env())
            wall = time.perf_counter() - t0
            total = re.search(r"Total:\s*(\d+)", proc.stdout)
            took = re.search(r"Run took:\s*([0-9.eE+-]+)", proc.stdout)
            prof = Path(out) / "profile_info.csv"
            if proc.returncode != 0 or not (total and took and prof.exists()):
                print(f"  {label}: failed (exit code {proc.returncode})")
                continue
            calls = max(int(row.split(",")[3]) for row in prof.read_text().splitlines()[1:]
                        if row.split(",")[2].startswith("acceleration_eval"))
        n, rt = int(total.group(1)), float(took.group(1))
        rows.append({"code": label, "particles": n, "steps": calls, "wall": wall, "runtime": rt,
                     "rate": n * calls / rt})
        print(f"  {label}: {calls} steps, {rt:.2f} s run, {wall:.2f} s wall: {n * calls / rt:.3e} "
              f"particle-updates/s ({n} particles)")
    return rows


def side_by_side(threads: int, quick: bool) -> None:
    """ditchsim on the peer dam break, then every installed peer, back to back; one table at the end."""
    if quick:  # a smoke check of the script: a coarse, short dam break, no peers
        peer_case(dx=0.02, tmax=0.01)
        print("--quick: no peer was run (the peer comparison needs the full dx = 0.01 m, 0.1 s case)")
        return
    rows = [peer_case(label=label, sets=sets) for label, sets in VARIANTS]
    exe, case = os.environ.get("DSPH_BIN"), os.environ.get("DSPH_CASE")
    if exe and case:
        row = dualsphysics_side_by_side(exe, case, threads)
        if row:
            rows.append(row)
    else:
        print("DualSPHysics: not run (set DSPH_BIN to its CPU executable and DSPH_CASE to the GenCase output "
              "of CaseDambreakVal2D)")
    pysph = os.environ.get("PYSPH") or shutil.which("pysph")
    if pysph:
        print(f"PySPH {pysph}; {_load()}")
        rows += pysph_side_by_side(pysph)
    else:
        print("PySPH: not run (set PYSPH=/path/to/pysph or put it on PATH)")
    if len(rows) == len(VARIANTS):
        print("no peer was run: the figures above are ditchsim's alone (its variants)")
        return
    dsph = next((r for r in rows if r["code"] == "DualSPHysics"), None)
    ours = rows[0]["rate"]
    print(f"\nside by side, this invocation, this machine ({threads} threads), {_load()}:")
    print(f"  {'code':38s} | particles | steps | wall [s] | run [s] | particle-updates/s | vs ditchsim"
          + (" | wall / DualSPHysics wall" if dsph else ""))
    for r in rows:
        print(f"  {r['code']:38s} | {r['particles']:9d} | {r['steps']:5d} | {r['wall']:8.2f} | {r['runtime']:7.2f} "
              f"| {r['rate']:18.3e} | {r['rate'] / ours:.2f}" + (f" | {r['wall'] / dsph['wall']:.2f}" if dsph else ""))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--large", action="store_true", help="also run N = 4e5 (takes a minute or more)")
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default: all cores)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke check: N = 1e4 only and a coarse 0.01 s dam break, no peers")
    args = ap.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    threads = numba.get_num_threads()
    print(f"ditchsim SPH benchmark, {threads} Numba threads, OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', 'unset')}; {_load()}")
    scaling([1e4] if args.quick else [1e4, 1e5] + ([4e5] if args.large else []))
    print(f"threading layer in use: {_threads.layer_in_use()}")
    side_by_side(threads, args.quick)
    print(_load())


if __name__ == "__main__":
    main()
