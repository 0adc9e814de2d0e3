"""Throughput of the 3D SPH solver: particle-updates per second, bytes per particle, seconds per step against N.

The bundled dam break (a 1 m x 2 m column in a 4 m x 3 m tank, its peer scheme pinned as in bench_sph.py) with
``case.dimension = 3``, ``tank.span`` = 0.2 m between two free-slip symmetry planes (tank.z_low / z_high =
'symmetry': no z walls, so the particles are mostly water), at the dx that gives each target N (from the layout,
nothing allocated). Numba compiles on a coarse copy first; each size then takes 2 warm-up steps and 3 timed
batches of max(2, 1e6 / N) steps: s/step is the best batch (the least disturbed on a shared machine), with the
median beside it. Particle-updates per second = all particles (fluid + dummies) x steps / solver seconds;
array bytes/particle = Simulation.nbytes / n. Linearity: the time per particle-update at each size and the
least-squares line s/step = a + b N. A size whose step is predicted (linearly from the last) to exceed
--max-step-s is not run, and the run says so.

DualSPHysics runs side by side (its own 3D case, as bench_sph.py runs it in 2D: ``-tmax``, ``-sv:none``, figures
from Run.out) when DSPH_BIN (its CPU executable) and DSPH_CASE3D (a GenCase output, path and name without
extension) are set; otherwise it is not run and no peer figure is given (none is ever quoted from elsewhere).
Its case has its own smoothing length (h = hdp dp, read from GenCase's ``CASE.out``): ditchsim then runs again
at that h / dx and the peer's particle count, in the same invocation, for the ratio at equal work per update.

    python benchmarks/bench_sph3d.py [--sizes 1e5,2.5e5,5e5,1e6] [--span 0.2] [--threads N] [--quick]
    DSPH_BIN=/path/to/DualSPHysics5.4CPU_linux64 DSPH_CASE3D=/path/to/CaseDambreak_out/CaseDambreak \\
        python benchmarks/bench_sph3d.py
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from ditchsim import _threads

# bench_sph.PEER_SCHEME: the peer dam break's scheme, pinned against edits of the bundled case
SCHEME = ["numerics.kernel='wendland_c2'", "numerics.h_over_dx=1.4142", "numerics.artificial_viscosity=0.02",
          "numerics.density_diffusion=0.1", "numerics.cfl=0.2", "water.sound_speed=88.4",
          "numerics.shifting=false", "numerics.pressure_floor='none'"]


def _load() -> str:
    try:
        return "load average (1, 5, 15 min): " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "load average unavailable"


def _sets(span: float, extra: list[str]) -> list[str]:
    return ["case.dimension=3", f"tank.span={span:g}", "tank.z_low='symmetry'", "tank.z_high='symmetry'",
            "run.until_time=10.0", *SCHEME, *extra]


def _dx_for(case: str, sets: list[str], target: float) -> tuple[float, int]:
    """The dx whose layout holds ~target particles (N ~ dx^-3, three corrections), and that count."""
    from ditchsim.cases import load_case
    from ditchsim.sph.layout import count_particles, plan_layout

    dx = 0.02
    for _ in range(4):
        n = sum(count_particles(plan_layout(load_case(case, [*sets, f"numerics.dx={dx:.6g}"]))))
        dx *= (n / target) ** (1.0 / 3.0)
    dx = float(f"{dx:.4g}")
    return dx, sum(count_particles(plan_layout(load_case(case, [*sets, f"numerics.dx={dx:g}"]))))


def _timed(sim, steps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return time.perf_counter() - t0


def scaling(case: str, sets: list[str], sizes: list[float], max_step: float) -> list[dict]:
    from ditchsim.cases import load_case
    from ditchsim.sph.simulation import Simulation

    t0 = time.perf_counter()  # compile (or load Numba's cache) on a coarse copy, outside every figure
    _timed(Simulation.from_case(load_case(case, [*sets, f"numerics.dx={_dx_for(case, sets, 1e4)[0]:g}"])), 2)
    print(f"warm-up (Numba compile or cache load, N ~ 1e4): {time.perf_counter() - t0:.1f} s")
    print("N target | particles |     dx [m] | steps | build [s] | array B/particle | s/step best | s/step median "
          "| updates/s best | ns/update")
    rows: list[dict] = []
    for target in sizes:
        dx, n_plan = _dx_for(case, sets, target)
        guess = rows[-1]["best"] * n_plan / rows[-1]["n"] if rows else 0.0
        if guess > max_step:
            print(f"{target:8.3g} | not run: {n_plan} particles would take ~{guess:.1f} s/step (linear from the "
                  f"last size), over --max-step-s {max_step:g}; stopped here")
            break
        t0 = time.perf_counter()
        sim = Simulation.from_case(load_case(case, [*sets, f"numerics.dx={dx:g}"]))
        build = time.perf_counter() - t0
        _timed(sim, 2)  # warm-up: first touches of memory, the cell list's first sizes
        n = int(sim.info["n_total"])
        per_batch = max(2, int(1e6 / n))
        secs = sorted(_timed(sim, per_batch) / per_batch for _ in range(3))
        rows.append({"n": n, "best": secs[0], "median": statistics.median(secs)})
        print(f"{target:8.3g} | {n:9d} | {dx:10.5g} | {3 * per_batch:5d} | {build:9.1f} | "
              f"{sim.nbytes / n:16.1f} | {secs[0]:11.4f} | {rows[-1]['median']:13.4f} | {n / secs[0]:14.3e} | "
              f"{1e9 * secs[0] / n:9.1f}")
        del sim
        if secs[0] > max_step:
            print(f"  one step takes {secs[0]:.1f} s, over --max-step-s {max_step:g}: no larger size")
            break
    if len(rows) >= 2:
        ns = np.array([r["n"] for r in rows], dtype=float)
        t = np.array([r["best"] for r in rows])
        b, a = np.polyfit(ns, t, 1)
        per = 1e9 * t / ns
        print(f"linearity: s/step = {a:.4f} s + {1e9 * b:.1f} ns x N (least squares); ns per particle-update "
              f"{per.min():.1f} to {per.max():.1f} over N = {int(ns[0]):,} to {int(ns[-1]):,} "
              f"(largest / smallest {per.max() / per.min():.2f}; 1.00 is exactly linear)")
    return rows


def _peer_hdp(case: str) -> float | None:
    """The peer case's h / dp, from its GenCase output (``CASE.out``: "Coefh:... (hdp:1.732051)"), or None."""
    import re

    out = Path(case + ".out")
    m = re.search(r"\(hdp:\s*([0-9.]+)\)", out.read_text(errors="replace")) if out.is_file() else None
    return float(m.group(1)) if m else None


def peer(threads: int, rows: list[dict], tmax: float, case_name: str = "dambreak", sets: list[str] | None = None,
         max_step: float = 5.0) -> None:
    exe, case = os.environ.get("DSPH_BIN"), os.environ.get("DSPH_CASE3D")
    if not (exe and case):
        print("DualSPHysics: not run (set DSPH_BIN to its CPU executable and DSPH_CASE3D to the GenCase output of "
              "a 3D case); no peer figure")
        return
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_sph import dualsphysics_side_by_side

    row = dualsphysics_side_by_side(exe, case, threads, tmax)
    if row and rows:
        ours = min(rows, key=lambda r: abs(r["n"] - row["particles"]))
        ours_rate = ours["n"] / ours["best"]
        print(f"side by side, this invocation, {threads} threads: DualSPHysics {row['rate']:.3e} particle-updates/s "
              f"({row['particles']} particles, its own case), ditchsim {ours_rate:.3e} at its nearest size "
              f"({ours['n']} particles): DualSPHysics / ditchsim = {row['rate'] / ours_rate:.2f}; {_load()}")
    hdp = _peer_hdp(case)
    if row and sets is not None and hdp is not None:
        # the same work per update: a particle's neighbours grow as (h / dx)^3, so ditchsim runs again at the
        # peer's h / dp (GenCase's hdp), at the peer's particle count, right after it
        print(f"equal work: ditchsim at the peer's h = {hdp:g} dp (numerics.h_over_dx), {row['particles']} particles")
        eq = scaling(case_name, [*sets, f"numerics.h_over_dx={hdp:g}"], [float(row["particles"])], max_step)
        if eq:
            rate = eq[0]["n"] / eq[0]["best"]
            print(f"side by side at equal h, this invocation, {threads} threads: DualSPHysics {row['rate']:.3e}, "
                  f"ditchsim {rate:.3e} particle-updates/s ({eq[0]['n']} particles): ditchsim / DualSPHysics = "
                  f"{rate / row['rate']:.2f}; {_load()}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="dambreak", help="bundled case (default dambreak)")
    ap.add_argument("--span", type=float, default=0.2, help="tank.span [m] between the symmetry planes (0.2)")
    ap.add_argument("--sizes", default="1e5,2.5e5,5e5,1e6", help="target particle counts, comma-separated")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="case override (repeatable)")
    ap.add_argument("--max-step-s", type=float, default=5.0, help="no size whose step exceeds this (5 s)")
    ap.add_argument("--peer-tmax", type=float, default=0.1, help="DualSPHysics -tmax [s] (0.1)")
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default: all cores)")
    ap.add_argument("--quick", action="store_true", help="smoke check: N ~ 2e4 and 4e4 only, no peer")
    args = ap.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    threads = numba.get_num_threads()
    sets = _sets(args.span, args.set)
    print(f"ditchsim 3D SPH benchmark, {args.case}, {' '.join(sets[:4])}, {threads} Numba threads, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', 'unset')}; {_load()}")
    sizes = [2e4, 4e4] if args.quick else [float(v) for v in args.sizes.split(",")]
    rows = scaling(args.case, sets, sizes, args.max_step_s)
    print(f"threading layer in use: {_threads.layer_in_use()}")
    if args.quick:
        print("--quick: DualSPHysics not run")
    else:
        peer(threads, rows, args.peer_tmax, args.case, sets, args.max_step_s)
    print(_load())


if __name__ == "__main__":
    main()
