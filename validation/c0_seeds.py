"""The sound speed's effect on the slamming force with the force's noise averaged out (issue 9: c0 within 2 %
of its incompressible limit).

The single runs of ``validation/c0_study.py`` cannot answer the question: one run's force rings by 20-40 %
rms, and a change of c0 shifts the phase of that ringing, so one run's fitted coefficient moves by 4-6 % for
no reason but its noise (``docs/force-noise/realisations.md``: the spread over seeds). Here every c0 runs the
same seeds, the fluid's start positions displaced at random by up to +-0.05 dx (far below anything the force
resolves; ``validation/force_noise.py``, study 4), and the seeds' mean is compared.

Set-up: the 30 deg plate and the 30 deg wedge (bundled ``plate30``, ``wedge30``), vertical entry at 10 m/s,
gravity off, dx = 0.01 m (``--dx``), in the quick reproduction's domain (1.5 m of water below and beside the body:
``ditchsim.reproduce.plan.OPEN_WATER``), for c0 = factor x the rule's speed (``numerics.c0_factor``) with the
factors 10 (the rule), 20 and 40. All factors run in the same tank. At factor 10 no echo of its walls comes
back within the run; at 20 and 40 the echoes do, and that is part of what a finite c0 does: as c0 grows
without bound the run tends to the incompressible flow in that same tank, which differs from open water by
the tank's blockage (measured apart: the reproduction's confinement check). So the limit here is that of the
tank, and the bias measured is the sound speed's alone.

Measured: each run's coefficient C fitted as the reproduction does (F = k y through the origin over
:func:`ditchsim.post.fits.linear_window`, on every 10th step as ``forces.csv`` keeps): C_alpha for the plate
(Eq. 11, k over Eq. 14's slope per unit C_alpha), F / (rho V^3 t) for the wedge. For each factor the seeds'
mean and its standard error (sample spread / sqrt(seeds)). The incompressible limit from the three means,
weighted by their errors, two ways: C(M) = C_inf + a M (M = 1 / factor: first order in the Mach number) and
C(M) = C_inf + b M^2 (second order: the density fluctuations of weakly-compressible SPH scale as M^2,
Monaghan 1994, J. Comput. Phys. 110, 399-406), each with its standard error and the chi^2 of its fit, and
the rule's bias (C(0.1) - C_inf) / C_inf. The similarity solution's wedge force (Zhao & Faltinsen 1993, as
fitted by Wen et al. 2022: ``validation/wedge_similarity.csv``) is printed beside the wedge's.

Two paths to the same limit. The artificial viscosity's alpha h c is held at the rule's speed at every factor
(``numerics.viscosity_speed = "rule"``), but the density diffusion's delta h c0 grows with c0 at a fixed delta.
Its effect on the flow, delta h / c0 times the Laplacian of p / rho in the continuity equation, vanishes as c0
grows either way, so both paths end at the same incompressible limit; they differ only at the factors between.
``--hold-diffusion`` takes the second path (delta x 10 / factor, so that delta h c0 is the rule's at every
factor): where the two extrapolations disagree by more than their errors, the low-order models do not describe
how the force approaches its limit, and the rule's bias is known only to that disagreement.

Run by hand (at dx = 0.01 m about 1.2 h on a shared 2-core machine, one process per body with ``--bodies``; at
the quick reproduction's dx = 0.015 m, ``--dx 0.015``, about 18 min); each run is kept in runs/force_noise/, so
an interrupted study goes on where it stopped, and ``--report-only`` prints from what is there. ``--record``
writes the result into ``ditchsim/reproduce/c0_bias.json``, one measurement per spacing, which the
reproduction's C_alpha verdicts count as the rule's sound-speed bias (:mod:`ditchsim.reproduce.c0_bias`).
Plates coarser than a third of their 0.03 m are thickened to three spacings, as the reproduction does
(``ditchsim.reproduce.plan.PLATE_THICKNESS``)::

    nice -n 10 .venv/bin/python validation/c0_seeds.py --md docs/c0-study/seeds.md --record
    nice -n 10 .venv/bin/python validation/c0_seeds.py --dx 0.015 --md docs/c0-study/seeds-dx0.015.md --record
    nice -n 10 .venv/bin/python validation/c0_seeds.py --hold-diffusion --md docs/c0-study/seeds-held.md
    nice -n 10 .venv/bin/python validation/c0_seeds.py --dx 0.015 --hold-diffusion \\
        --md docs/c0-study/seeds-held-dx0.015.md
"""

from __future__ import annotations

import argparse
import datetime
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import force_noise as fn  # noqa: E402  (the seeds' runs: one Spec, one simulate, one cache)
from ditchsim.cases import load_case  # noqa: E402
from ditchsim.post.fits import power_limit  # noqa: E402
from ditchsim.provenance import code_identity, code_label  # noqa: E402
from ditchsim.reproduce import c0_bias  # noqa: E402
from ditchsim.reproduce.plan import OPEN_WATER, plate_overrides_at  # noqa: E402

FACTORS = (10.0, 20.0, 40.0)
SEEDS = {"plate30": 8, "wedge30": 6}
DX = 0.01


def _thickness(case: str, dx: float) -> tuple[str, ...]:
    """A plate's thickness override at ``dx`` as the reproduction sets it (none for the wedge)."""
    return plate_overrides_at(dx) if case.startswith("plate") else ()


def held_diffusion(case: str, factor: float) -> tuple[str, ...]:
    """The delta-SPH coefficient at c0 factor ``factor`` that keeps the case's diffusivity delta h c0 of the
    rule's factor 10 (``--hold-diffusion``; none at factor 10 itself)."""
    if factor == 10.0:
        return ()
    delta = float(load_case(case).numerics.density_diffusion)
    return (f"numerics.density_diffusion={delta * 10.0 / factor!r}",)


def specs(bodies: dict[str, int] = SEEDS, factors: tuple[float, ...] = FACTORS, dx: float = DX,
          hold: bool = False) -> list[fn.Spec]:
    """Seed by seed, every factor of a seed together (an interrupted study leaves whole seeds); with ``hold``
    the density diffusion's delta h c0 held at the rule's (:func:`held_diffusion`), as the artificial
    viscosity's alpha h c is (c the rule's speed, ``numerics.viscosity_speed = "rule"``, the default)."""
    out = []
    for case, n in bodies.items():
        for k in range(1, n + 1):
            for f in factors:
                extra = held_diffusion(case, f) if hold else ()
                out.append(fn.Spec(case, dx, "perturbed", seed=k, perturb=fn.ENSEMBLE_PERTURB, domain=OPEN_WATER,
                                   face_bins=case.startswith("plate"), c0_factor=None if f == 10.0 else f,
                                   numerics=(*_thickness(case, dx), *extra)))
    return out


def coefficient(spec: fn.Spec, d: dict) -> float:
    """C_alpha (plate) or F / (rho V^3 t) (wedge) of one run, fitted as the reproduction does."""
    case = fn._case(spec)
    alpha, length = fn._geometry(case)
    depth, fy = d["depth"], d["fy"]
    lo, hi = fn.linear_window(alpha, length, float(depth.max()), spec.dx)
    rows = slice(fn.OUTPUT_EVERY - 1, None, fn.OUTPUT_EVERY)
    k = fn.fit_through_origin(depth[rows], fy[rows], lo, hi).slope
    if case.body.shape == "plate":
        return k / fn._c_alpha_unit(case)
    v = float(case.motion.vy)
    return k / (float(case.water.density) * v * v)


def _similarity_30() -> tuple[float, float]:
    """F / (rho V^3 t) of the 30 deg wedge and its relative uncertainty (validation/wedge_similarity.csv)."""
    lines = [ln for ln in Path(fn.__file__).with_name("wedge_similarity.csv").read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    row = next(r for r in ([float(v) for v in ln.split(",")] for ln in lines[1:]) if r[0] == 30.0)
    return row[3], row[4]


def report(results: dict[tuple[str, float], list[float]], steps: dict[tuple[str, float], list[int]],
           dx: float = DX, hold: bool = False) -> dict:
    """Print the study's tables; return its measurement as :mod:`ditchsim.reproduce.c0_bias` keeps it (the
    combined biases NaN where a body lacks a factor)."""
    biases: dict[int, list[tuple[float, float]]] = {1: [], 2: []}  # per model: each body's factor-10 bias
    entry: dict = {"dx": dx, "bodies": {}, "combined": {}}
    for case in SEEDS:
        got = [(f, np.array(results[(case, f)])) for f in FACTORS if len(results.get((case, f), [])) >= 2]
        if not got:
            continue
        name = "C_alpha" if case.startswith("plate") else "F / (rho V^3 t)"
        thick = f", {_thickness(case, dx)[0]}" if _thickness(case, dx) else ""
        held = (f", numerics.density_diffusion = {float(load_case(case).numerics.density_diffusion):g} x 10 / factor "
                "(delta h c0 held at the rule's)" if hold else "")
        print(f"\n{case} at dx = {dx:g} m{thick}, 10 m/s, in {', '.join(OPEN_WATER)}{held}: {name} of each seed, "
              f"the seeds' mean +- its standard error, and the change against the rule's factor 10")
        body = entry["bodies"].setdefault(case, {"seeds": 0, "factors": {}, "fits": {}})
        print("| c0 factor | seeds | " + " | ".join(f"seed {k}" for k in range(1, SEEDS[case] + 1))
              + " | mean | spread | change against factor 10 | steps |")
        print("|---|---|" + "---|" * SEEDS[case] + "---|---|---|---|")
        base = None
        ms, cs, ses = [], [], []
        for f, c in got:
            mean, sd = float(c.mean()), float(np.std(c, ddof=1))
            se = sd / math.sqrt(c.size)
            if f == 10.0:
                base = (mean, se)
            change = "-" if base is None or f == 10.0 else (
                f"{100 * (mean / base[0] - 1):+.1f} +- {100 * math.hypot(se, base[1]) / base[0]:.1f} %")
            cells = " | ".join(f"{v:.3f}" for v in c) + " | -" * (SEEDS[case] - c.size)
            print(f"| {f:g} | {c.size} | {cells} | {mean:.3f} +- {se:.3f} | {sd:.3f} ({100 * sd / mean:.1f} %) | "
                  f"{change} | {int(np.mean(steps[(case, f)]))} |")
            ms.append(1.0 / f)
            cs.append(mean)
            ses.append(se)
            body["seeds"] = max(body["seeds"], int(c.size))
            body["factors"][f"{f:g}"] = {"mean": mean, "stderr": se, "seeds": int(c.size),
                                         "steps": int(np.mean(steps[(case, f)]))}
        if len(ms) < 3:
            continue
        m, c, se = np.array(ms), np.array(cs), np.array(ses)
        print(f"\n{case}: the incompressible limit of the tank from the three means (M = 1 / factor); the bias "
              "of a factor is the model's a M^p / C_inf, +- its standard error")
        print("| model | C_inf | bias of factor 10 | bias of factor 20 | chi^2 per degree of freedom |")
        print("|---|---|---|---|---|")
        for power, label in ((1, "C_inf + a M"), (2, "C_inf + b M^2")):
            fit = power_limit(m, c, se, power)
            (b10, u10), (b20, u20) = fit.bias(0.1), fit.bias(0.05)
            biases[power].append((b10, u10))
            body["fits"][("M", "M2")[power - 1]] = {"limit": fit.limit, "limit_stderr": fit.limit_stderr,
                                                    "bias_rule": b10, "bias_rule_stderr": u10, "chi2": fit.chi2}
            print(f"| {label} | {fit.limit:.3f} +- {fit.limit_stderr:.3f} | {100 * b10:+.1f} +- {100 * u10:.1f} % | "
                  f"{100 * b20:+.1f} +- {100 * u20:.1f} % | {fit.chi2:.2f} |")
        if not case.startswith("plate"):
            ref, unc = _similarity_30()
            print(f"\nthe similarity solution's F / (rho V^3 t) at 30 deg, in open water: {ref:.2f} +- "
                  f"{100 * unc:.0f} % (Zhao & Faltinsen 1993, as fitted by Wen et al. 2022)")
    if all(len(v) >= 2 for v in biases.values()):
        print("\nthe rule's bias on both bodies together (c0 is the same multiple of each one's spray-root speed): "
              "the mean of their factor-10 biases weighted by 1 / standard error^2")
        print("| model | bias of factor 10 | bias of factor 20 |")
        print("|---|---|---|")
        for power, label in ((1, "C_inf + a M"), (2, "C_inf + b M^2")):
            b = np.array(biases[power])
            w = 1.0 / b[:, 1] ** 2
            mean, se = float(np.sum(w * b[:, 0]) / w.sum()), float(1.0 / math.sqrt(w.sum()))
            half = 0.5 ** power  # the model's bias at factor 20 is this times factor 10's
            entry["combined"][("M", "M2")[power - 1]] = [mean, se]
            print(f"| {label} | {100 * mean:+.1f} +- {100 * se:.1f} % | {100 * half * mean:+.1f} +- "
                  f"{100 * half * se:.1f} % |")
    return entry


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--report-only", action="store_true", help="print from the runs already made; run nothing")
    ap.add_argument("--md", type=Path, help="also write what is printed to this markdown file")
    ap.add_argument("--bodies", default=",".join(SEEDS), help="of " + ", ".join(SEEDS))
    ap.add_argument("--dx", type=float, default=DX, help=f"particle spacing [m] (default {DX:g})")
    ap.add_argument("--hold-diffusion", action="store_true",
                    help="scale the delta-SPH coefficient as 10 / factor, so that its diffusivity delta h c0 is the "
                         "rule's at every factor (the viscosity's alpha h c is, c the rule's speed)")
    ap.add_argument("--record", action="store_true",
                    help="write the rule's bias into ditchsim/reproduce/c0_bias.json (needs every body and factor)")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = ap.parse_args(argv)
    if args.record and args.hold_diffusion:  # refused before anything runs
        ap.error("--record keeps the solver's own path to the limit (delta fixed as c0_factor grows, as a case with "
                 "a larger numerics.c0_factor runs); the --hold-diffusion path is printed, not recorded")
    args.command = shlex.join(["python", "validation/c0_seeds.py", *argv])
    if args.md is not None:
        return fn._tee(args.md, lambda: _run(args), "Sound speed", "c0_seeds.py")
    return _run(args)


def _run(args) -> int:
    bodies = {b: SEEDS[b] for b in args.bodies.split(",") if b}
    results: dict[tuple[str, float], list[float]] = {}
    steps: dict[tuple[str, float], list[int]] = {}
    t0 = time.perf_counter()
    run_s = 0.0  # the runs' own wall time, when they were made (reused ones too)
    for s in specs(bodies, dx=args.dx, hold=args.hold_diffusion):
        path = fn.CACHE / f"{s.key}.npz"
        if args.report_only and not path.exists():
            continue
        d = fn.load_or_run(s, reuse=True)
        run_s += float(d["wall_s"])
        f = 10.0 if s.c0_factor is None else s.c0_factor
        results.setdefault((s.case, f), []).append(coefficient(s, d))
        steps.setdefault((s.case, f), []).append(int(d["steps"]))
        print(f"{s.key}: {int(d['steps'])} steps, {float(d['wall_s']):.0f} s, C = {results[(s.case, f)][-1]:.4f}",
              file=sys.stderr, flush=True)
    entry = report(results, steps, args.dx, args.hold_diffusion)
    print(f"\nthe runs took {run_s:.0f} s of wall-clock time when they were made; this command "
          f"{time.perf_counter() - t0:.0f} s")
    if args.record:
        complete = all(len(results.get((case, f), [])) == n for case, n in SEEDS.items() for f in FACTORS)
        if not complete or set(entry["combined"]) != set(c0_bias.MODELS):
            print("--record: not every body has all its seeds at every factor; nothing recorded", file=sys.stderr)
            return 1
        entry.update(date=datetime.date.today().isoformat(), command=args.command,
                     code=code_label(code_identity()))
        c0_bias.merge(entry)
        print(f"recorded in {c0_bias.FILE}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
