"""Real memory footprint of an SPH run: peak resident memory against particle count, and the memory check.

Each size runs in a fresh interpreter (ditchsim.sph.footprint), which reports its peak resident set size
(getrusage ru_maxrss). Two paths are measured:

* ``sim``: Simulation.from_case + a few steps (the solver alone);
* ``run``: ``ditchsim run CASE --max-steps K`` (what a user runs: the initial VTU snapshot and the
  checkpoints as well, which copy the particle fields: the peak of a run).

The least-squares line of peak RSS against particles gives the growth per particle (the slope, bytes per
particle = delta peak RSS / delta n) and the fixed base (the intercept). The memory check's figures
(PEAK_BYTES_PER_PARTICLE, PEAK_BASE_BYTES in ditchsim.sph.layout, plus in 2D the neighbour list's exact size,
layout.pair_list_bytes) come from the ``run`` line of this benchmark; it says whether they still cover what
it measured. ``--set KEY=VALUE`` (repeatable) overrides the
case as ``ditchsim run --set`` does; a 3D case (``case.dimension = 3``, read from the loaded case) is compared
with PEAK_BYTES_PER_PARTICLE_3D instead.

    python benchmarks/bench_memory.py [--case wedge30] [--dx 0.0025,0.0018,0.0012] [--steps 5] [--set KEY=VALUE]
    python benchmarks/bench_memory.py --case hydrostatic --set case.dimension=3 --set tank.span=0.3 \
        --dx 0.013,0.009 --steps 3     # 3D: ~1.1e5 and ~2.9e5 particles

The default sizes are the bundled wedge30 (0.5 m of water) at ~1.0e5, ~2.0e5 and ~4.3e5 particles.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform

from ditchsim.cases import load_case
from ditchsim.sph.footprint import fit_growth, measure_peak
from ditchsim.sph.layout import (
    BYTES_PER_PARTICLE,
    PEAK_BASE_BYTES,
    PEAK_BYTES_PER_PARTICLE,
    PEAK_BYTES_PER_PARTICLE_3D,
    pair_list_bytes,
)

MB = 1.0e6


def _machine() -> str:
    mem = "?"
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            mem = f"{int(fh.readline().split()[1]) / 2**20:.1f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{platform.machine()} {os.cpu_count()} cores, {mem} RAM, Python {platform.python_version()}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="wedge30", help="bundled case (default wedge30)")
    ap.add_argument("--dx", default="0.0025,0.0018,0.0012", help="numerics.dx of each size, comma-separated")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="case override, as `ditchsim run --set` (repeatable), e.g. --set case.dimension=3")
    ap.add_argument("--steps", type=int, default=5, help="steps per size (default 5)")
    args = ap.parse_args()
    dxs = [float(v) for v in args.dx.split(",")]
    if len(dxs) < 2:
        ap.error("--dx needs at least two sizes")
    case = load_case(args.case, args.set)  # a bad key or value fails here, before any child
    dim = int(case.case.dimension)
    pairs = pair_list_bytes(case)  # the 2D neighbour list, counted at its exact size beside the measured figure
    print(f"ditchsim memory benchmark, {datetime.date.today()}, {_machine()}")
    if dim == 3:
        print(f"3D case {args.case}: {' '.join(args.set)}")
    # warm-up: the kernels are compiled into Numba's cache once, outside every measurement
    measure_peak("sim", args.case, [f"numerics.dx={max(dxs) * 2:g}", *args.set], steps=1)
    fits = {}
    sim_arrays = []  # the solver's arrays per particle (mode sim)
    for mode in ("sim", "run"):
        print(f"\n{mode}: {'Simulation.from_case + steps' if mode == 'sim' else 'ditchsim run --max-steps'}"
              f" ({args.steps} steps)")
        print("      dx [m] | particles | peak RSS [MB] | arrays [MB] | check's estimate [MB]")
        peaks = []
        for dx in dxs:
            p = measure_peak(mode, args.case, [f"numerics.dx={dx:g}", *args.set], steps=args.steps)
            peaks.append(p)
            if mode == "sim" and p.array_bytes:
                sim_arrays.append(p.array_bytes / p.n)
            arrays = f"{p.array_bytes / MB:11.1f}" if p.array_bytes else f"{'-':>11s}"
            print(f"  {dx:10.5g} | {p.n:9d} | {p.peak_rss / MB:13.1f} | {arrays} | {p.estimate / MB:.1f}")
        for a, b in zip(peaks, peaks[1:], strict=False):
            print(f"  growth {a.n:,} -> {b.n:,}: {(b.peak_rss - a.peak_rss) / (b.n - a.n):.1f} bytes/particle")
        per, base = fit_growth(peaks)
        worst = max([per] + [(b.peak_rss - a.peak_rss) / (b.n - a.n) for a, b in zip(peaks, peaks[1:],
                                                                                   strict=False)])
        fits[mode] = per, base, worst
        print(f"  fit: {per:.1f} bytes/particle + {base / MB:.1f} MB base (threading layer "
              f"{peaks[-1].layer or '?'})")
    per, base, worst = fits["run"]
    if dim == 3:  # layout.BYTES_PER_PARTICLE is the 2D layout: give the 3D arrays as measured
        arrays = f"{sim_arrays[-1]:.1f} bytes/particle (Simulation.nbytes / n, 3D, largest size)"
        name, figure = "PEAK_BYTES_PER_PARTICLE_3D", PEAK_BYTES_PER_PARTICLE_3D
    else:
        arrays = (f"{sim_arrays[-1]:.1f} bytes/particle (Simulation.nbytes / n, largest size: "
                  f"layout.BYTES_PER_PARTICLE = {BYTES_PER_PARTICLE} and the neighbour list's {pairs})")
        name, figure = f"PEAK_BYTES_PER_PARTICLE + the list's {pairs}", PEAK_BYTES_PER_PARTICLE + pairs
    print(f"\nthe solver's arrays: {arrays}; the peak of a run: {per:.1f} bytes/particle + {base / MB:.1f} MB")
    ok = figure >= worst
    print(f"memory check: {name} = {figure} "
          f"({'covers' if ok else 'is BELOW'} the largest measured growth, {worst:.1f}), PEAK_BASE_BYTES = "
          f"{PEAK_BASE_BYTES / MB:.0f} MB (measured {base / MB:.1f} MB)")


if __name__ == "__main__":
    main()
