"""Where a 2D step's time goes: the wall time of each pass of ``Simulation.step`` on the peer dam break.

Issue 11's 2D target (half of DualSPHysics' wall time on its 2D dam break) needs to know which passes to speed
up. This wraps the step's passes with timers (the solver's own functions, unchanged: the wrappers only add a
``time.perf_counter`` on either side) and prints each one's share of the step, the step itself, and the
particle-updates per second, for the peer dam break (``bench_sph.PEER_SCHEME``) at one or more spacings.
Timings are this machine's, and vary by tens of per cent between invocations on a shared one: only the shares
within one invocation compare. Nothing here is a pass/fail test.

    .venv/bin/python benchmarks/bench_passes.py              # dx = 0.01 m (23,018 particles), 400 steps
    .venv/bin/python benchmarks/bench_passes.py --dx 0.01 0.005 --steps 300
    .venv/bin/python benchmarks/bench_passes.py --set numerics.neighbour_skin=0   # without the kept candidates
    .venv/bin/python benchmarks/bench_passes.py --case wedge30 --dx 0.005           # a bundled case, its scheme
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_sph import PEER_SCHEME, _load  # noqa: E402
from ditchsim import _threads  # noqa: E402

#: (label, owner, attribute): the step's passes in the order Simulation.step calls them; owners are the solver's
#: modules (functions called from the step) or "sim" (methods of the Simulation instance)
PASSES = (
    ("kick + drift", "integrator", "kick_drift"),
    ("second kick", "integrator", "kick"),
    ("neighbour refresh (skin check; at a rebuild the sort and the candidates)", "sim", "_refresh"),
    ("continuity + neighbour list", "sim", "_continuity"),
    ("density update", "integrator", "drift_density"),
    ("spray exclusion", "integrator", "exclude_spray"),
    ("EOS + wall pressure", "sim", "_pressures"),
    ("momentum (+ body force)", "sim", "_momentum"),
    ("time step", "sim", "_stable_dt"),
    ("health check (every 25 steps)", "sim", "health"),
)


def _wrap(totals: dict[str, float], label: str, fn):
    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[label] += time.perf_counter() - t0
    return timed


def profile(dx: float, steps: int, sets: list[str], name: str = "dambreak") -> None:
    from ditchsim.cases import load_case
    from ditchsim.sph import integrator
    from ditchsim.sph.simulation import Simulation

    peer = name == "dambreak"
    case = load_case(name, [f"numerics.dx={dx:g}", *(["run.until_time=1.0", *PEER_SCHEME] if peer else []), *sets])
    sim = Simulation.from_case(case)
    for _ in range(5):  # warm-up: compilation is cached, first touches of memory
        sim.step()
    totals: dict[str, float] = defaultdict(float)
    saved = []
    for label, owner, attr in PASSES:
        target = integrator if owner == "integrator" else sim
        saved.append((target, attr, getattr(target, attr)))
        setattr(target, attr, _wrap(totals, label, getattr(target, attr)))
    try:
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step()
        wall = time.perf_counter() - t0
    finally:
        for target, attr, fn in reversed(saved):
            if target is sim:
                delattr(sim, attr)  # back to the class's method
            else:
                setattr(target, attr, fn)
    n = int(sim.info["n_total"])
    # _momentum calls _pressures: report the momentum pass without it
    totals["momentum (+ body force)"] -= totals["EOS + wall pressure"]
    print(f"\n{'peer dam break' if peer else name}, dx = {dx:g} m: {n} particles, {steps} steps in {wall:.2f} s = "
          f"{1e3 * wall / steps:.3f} ms per step, {n * steps / wall:.3e} particle-updates/s; "
          f"threading layer {_threads.layer_in_use()}; {_load()}")
    q = sim.skin
    print(f"neighbour skin {case.numerics.neighbour_skin:g} h: " + (f"{q.rebuilds} rebuilds in {steps + 5} steps "
          f"and the build, every {(steps + 5) / max(q.rebuilds - 1, 1):.1f} steps" if q is not None else "none, "
          "the cells are sorted and walked every step") + (f"; {' '.join(sets)}" if sets else ""))
    print("| pass | ms per step | share of the step | ns per particle |")
    print("|---|---|---|---|")
    for label, _, _ in PASSES:
        t = totals[label]
        print(f"| {label} | {1e3 * t / steps:.3f} | {100 * t / wall:.1f} % | {1e9 * t / steps / n:.1f} |")
    rest = wall - sum(totals.values())
    print(f"| the rest (body motion, Python around the passes) | {1e3 * rest / steps:.3f} | "
          f"{100 * rest / wall:.1f} % | {1e9 * rest / steps / n:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.01], help="spacings [m] (default 0.01)")
    ap.add_argument("--steps", type=int, default=400, help="timed steps per spacing (default 400)")
    ap.add_argument("--case", default="dambreak",
                    help="a bundled case instead of the peer dam break (its own scheme), e.g. wedge30")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a case override on top of the peer scheme, e.g. numerics.neighbour_skin=0 (repeatable)")
    args = ap.parse_args()
    for dx in args.dx:
        profile(dx, args.steps, args.set, args.case)


if __name__ == "__main__":
    main()
