"""Sound-speed study: how the slamming force of our weakly-compressible SPH depends on the numerical sound
speed c0, in open water, and which c0 rule puts it within 2 % of its incompressible limit.

Bodies: symmetric wedges of 10, 20 and 30 deg deadrise and the 30 deg plate (bundled ``wedge30`` and
``plate30``), vertical entry at a constant 10 m/s, gravity off. For each, c0 = factor x the c0 rule's
expected speed (``numerics.c0_factor``: the spray-root speed (pi/2) V cot(beta) for these bodies, see
:mod:`ditchsim.sph.sound_speed`), for the factors 10 / 20 / 40, at each particle spacing of ``--dx``.

Measured: the force coefficient C = k / (rho V^2) of the least-squares line F = k y through the origin over
the linear window of :func:`ditchsim.post.fits.linear_window` (the same rule as the reproduction). For a
wedge at constant speed, C = F / (rho V^3 t), the coefficient of the similarity solution (Zhao & Faltinsen
1993, J. Fluid Mech. 246, 593-612); for the plate, C / ((pi/2)^2 cot^2(alpha)) is its C_alpha (Eq. 11).

The incompressible limit: with M = 1 / factor, C(M) = C_inf + a M fitted by least squares to the three
factors (the leading compressibility error of weakly-compressible SPH is first order in the Mach number of
the spray root for these impulsive flows; the script prints the observed order from the three values as a
check). The relative bias of each factor is (C(M) - C_inf) / C_inf, and the cost is the number of steps.

Usage (run by hand). docs/c0-study was made on 2 cores (about an hour) with::

    python validation/c0_study.py --out OUT --dx 0.02                       # all bodies, factors 10/20/40
    python validation/c0_study.py --out OUT --dx 0.02,0.01 --bodies wedge30,plate30 --max-factor 0.01:20
    python validation/c0_study.py --out OUT --dx 0.02,0.01 --bodies wedge10,wedge20 --max-factor 0.01:10
    python validation/c0_study.py --out OUT --dx 0.02,0.01 --report-only    # the tables and the figure

Each run's history (t, depth, Fy) is kept in OUT/runs/TAG.npz, so an interrupted study resumes and
``--report-only`` rewrites the tables from what is there. Writes OUT/c0_study.csv, OUT/c0_study.png and
OUT/c0_study.md.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ditchsim.cases import load_case
from ditchsim.io.atomic import atomic_write_text, save_figure
from ditchsim.io.csv import write_csv
from ditchsim.post import fits
from ditchsim.sph.layout import plan_layout
from ditchsim.sph.simulation import Simulation, sound_speed_for

V = 10.0
#: margin on the acoustic horizon: the tank's walls lie beyond c0 T / 2 x this
HORIZON_MARGIN = 1.1


@dataclass(frozen=True)
class Body:
    key: str
    case: str
    angle: float  # deg, deadrise or plate angle
    overrides: tuple[str, ...]
    until: float  # m, final depth: the spray root stays on the faces (Wagner) over the window
    face: float  # m, face length for the linear window


BODIES = {
    "wedge10": Body("wedge10", "wedge30", 10.0, ("body.deadrise_deg=10", "body.half_width=0.5"), 0.04,
                    0.5 / math.cos(math.radians(10.0))),
    "wedge20": Body("wedge20", "wedge30", 20.0, ("body.deadrise_deg=20", "body.half_width=0.5"), 0.08,
                    0.5 / math.cos(math.radians(20.0))),
    "wedge30": Body("wedge30", "wedge30", 30.0, (), 0.1, 0.3 / math.cos(math.radians(30.0))),
    "plate30": Body("plate30", "plate30", 30.0, (), 0.1, 0.6),
}


def acoustic_horizon(body: Body, factor: float) -> float:
    """c0 T / 2 [m]: the farthest wall whose echo returns to the body before the run ends (T = until / V)."""
    case = load_case(body.case, [*body.overrides, f"numerics.c0_factor={factor:g}", "numerics.dx=0.01",
                                 f"run.until_depth={body.until:g}"])
    c0 = sound_speed_for(case, plan_layout(case)).c0
    return 0.5 * c0 * body.until / V


def domain_for(body: Body, factor: float) -> tuple[str, str]:
    """Water depth and clearance beyond the acoustic horizon (at least 1 m, in steps of 0.5 m): no echo of
    the walls reaches the body, so the run is that of open water at its sound speed."""
    d = max(1.0, math.ceil(2.0 * HORIZON_MARGIN * acoustic_horizon(body, factor)) / 2.0)
    return f"water.depth={d:g}", f"tank.clearance={d:g}"


def _thickness(body: Body, dx: float) -> tuple[str, ...]:
    """Plates keep three particle rows across (0.03 m at dx <= 0.01 m, 3 dx above)."""
    return (f"body.thickness={3.0 * dx:g}",) if body.case.startswith("plate") and 3.0 * dx > 0.03 else ()


def tag(body: Body, dx: float, factor: float, viscosity: str = "rule") -> str:
    """Run name; Monaghan's viscosity (numerics.viscosity_speed = 'c0') is marked, and at factor 10 both
    viscosities are the same run."""
    mark = "_viscc0" if viscosity == "c0" and factor != 10.0 else ""
    return f"{body.key}_dx{dx:g}_f{factor:g}{mark}"


def run_one(body: Body, dx: float, factor: float, out: Path, viscosity: str = "rule") -> dict:
    """Run (or read back) one case; returns its history and cost."""
    path = out / "runs" / f"{tag(body, dx, factor, viscosity)}.npz"
    if path.exists():
        z = np.load(path)
        return {k: z[k] for k in z.files}
    sets = [*body.overrides, *_thickness(body, dx), f"numerics.dx={dx:g}", f"numerics.c0_factor={factor:g}",
            f"run.until_depth={body.until:g}", f"numerics.viscosity_speed={viscosity}"]
    case = load_case(body.case, [*sets, *domain_for(body, factor)])
    sim = Simulation.from_case(case)
    rows = []
    t0 = time.perf_counter()
    while sim.depth < body.until:
        r = sim.step()
        rows.append((r.t, r.depth, r.fy))
    wall = time.perf_counter() - t0
    a = np.array(rows)
    rec = {"t": a[:, 0], "depth": a[:, 1], "fy": a[:, 2], "steps": np.array(sim.step_count),
           "c0": np.array(sim.scheme.c0), "n": np.array(len(sim.x)), "wall": np.array(wall)}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **rec)
    tmp.replace(path)
    print(f"{tag(body, dx, factor, viscosity)}: {len(sim.x)} particles, c0 = {sim.scheme.c0:.4g} m/s, "
          f"{sim.step_count} steps, {wall:.0f} s", flush=True)
    return rec


def coefficient(body: Body, rec: dict, dx: float) -> tuple[float, float]:
    """C = k / (rho V^2) over the linear window, with the slope's standard error."""
    y = rec["depth"]
    win = fits.linear_window(math.radians(body.angle), body.face, float(np.max(y)), dx)
    fit = fits.fit_through_origin(y, rec["fy"], *win)
    unit = 1000.0 * V * V
    return fit.slope / unit, fit.stderr / unit


def mach_limit(factors, values) -> tuple[float, float, float]:
    """(C_inf, slope a, observed order p) of C = C_inf + a / factor (least squares over the factors)."""
    m = 1.0 / np.asarray(factors, dtype=float)
    c = np.asarray(values, dtype=float)
    ok = np.isfinite(c)
    if ok.sum() < 3:  # two factors give a line through noise: no limit
        return math.nan, math.nan, math.nan
    a, c_inf = np.polyfit(m[ok], c[ok], 1)
    p = math.nan
    if ok.sum() == 3 and len(c) == 3:
        d1, d2 = c[0] - c[1], c[1] - c[2]
        if d2 != 0.0 and d1 / d2 > 0.0:
            p = math.log(d1 / d2) / math.log(factors[1] / factors[0])
    return float(c_inf), float(a), p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("c0-study"))
    ap.add_argument("--dx", default="0.02,0.01")
    ap.add_argument("--factors", default="10,20,40")
    ap.add_argument("--bodies", default=",".join(BODIES))
    ap.add_argument("--contrast", default="wedge10:0.02,wedge20:0.02",
                    help="BODY:DX pairs also run with Monaghan's viscosity (numerics.viscosity_speed = c0)")
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("--max-factor", default="", help="per-dx largest factor run, e.g. 0.01:20 (costs grow as "
                    "factor^3: the horizon widens the tank with c0)")
    a = ap.parse_args(argv)
    dxs = [float(v) for v in a.dx.split(",")]
    factors = [float(v) for v in a.factors.split(",")]
    bodies = [BODIES[k] for k in a.bodies.split(",")]
    fmax = {float(k): float(v) for k, v in (kv.split(":") for kv in a.max_factor.split(",") if kv)}
    contrast = {(k, float(v)) for k, v in (kv.split(":") for kv in a.contrast.split(",") if kv)}
    a.out.mkdir(parents=True, exist_ok=True)
    rows, table = [], []
    curves = {}
    series = [(body, dx, "rule") for body in bodies for dx in dxs]
    series += [(BODIES[k], dx, "c0") for k, dx in sorted(contrast)]
    for body, dx, visc in series:
        cs, es, steps = [], [], []
        for f in factors:
            p = a.out / "runs" / f"{tag(body, dx, f, visc)}.npz"
            if (a.report_only and not p.exists()) or (not p.exists() and f > fmax.get(dx, math.inf)):
                cs.append(math.nan), es.append(math.nan), steps.append(0)
                continue
            rec = run_one(body, dx, f, a.out, visc)
            c, e = coefficient(body, rec, dx)
            cs.append(c), es.append(e), steps.append(int(rec["steps"]))
            rows.append((body.angle, float(body.key.startswith("wedge")), dx, f, float(visc == "rule"),
                         float(rec["c0"]), int(rec["steps"]), int(rec["n"]), float(rec["wall"]), c, e))
        c_inf, slope, order = mach_limit(factors, cs)
        curves[(body.key, dx, visc)] = (factors, cs, es, c_inf)
        bias = [(c / c_inf - 1.0) if math.isfinite(c_inf) else math.nan for c in cs]
        table.append((body, dx, visc, cs, es, steps, c_inf, order, bias))
    write_csv(a.out / "c0_study.csv", ["angle [deg]", "wedge (1) or plate (0) [-]", "dx [m]", "c0 factor [-]",
                                       "viscosity at the rule's speed (1) or at c0 (0) [-]", "c0 [m/s]",
                                       "steps [-]", "particles [-]", "wall time [s]", "C [-]", "C stderr [-]"],
              rows)
    _figure(a.out / "c0_study.png", curves)
    _markdown(a.out / "c0_study.md", table, factors)
    for body, dx, visc, cs, _, steps, c_inf, order, bias in table:
        print(f"{body.key:8s} dx {dx:g} viscosity {visc}: C = {', '.join(f'{c:.3f}' for c in cs)}; limit "
              f"{c_inf:.3f}; bias {', '.join(f'{100 * b:+.1f} %' for b in bias)}; order {order:.2f}; "
              f"steps {steps}")
    return 0


def _figure(path: Path, curves: dict) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    colours = {}
    for (key, dx, visc), (factors, cs, es, _c_inf) in curves.items():
        m = 1.0 / np.asarray(factors)
        ref = cs[0]  # each series against its factor-10 run
        if not math.isfinite(ref):
            continue
        col = colours.setdefault((key, dx), f"C{len(colours) % 10}")
        ax.errorbar(m, np.asarray(cs) / ref, yerr=np.asarray(es) / ref, marker="o" if visc == "rule" else "x",
                    ls="-" if visc == "rule" else "--", color=col, capsize=2,
                    label=f"{key}, dx = {dx:g} m" + (", Monaghan viscosity (alpha c0)" if visc == "c0" else ""))
    ax.axhspan(0.98, 1.02, color="0.9", label="+-2 % of factor 10")
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_xlabel("1 / c0 factor (Mach number of the spray root x 10)")
    ax.set_ylabel("C / C(factor 10) of its series")
    ax.set_xlim(left=0.0)
    ax.legend(fontsize=6)
    ax.set_title("Slamming force coefficient against the numerical sound speed, open water")
    save_figure(fig, path)
    plt.close(fig)


def _markdown(path: Path, table, factors) -> None:
    head = (["body", "dx [m]", "viscosity"] + [f"C, factor {f:g}" for f in factors]
            + [f"change {f:g} vs {factors[0]:g}" for f in factors[1:]] + ["C(M -> 0), 3 factors"]
            + [f"steps, factor {f:g}" for f in factors])
    lines = ["# Sound-speed study", "",
             "Force coefficient C = F / (rho V^2 y) over the linear window (F / (rho V^3 t) for the wedges), "
             "vertical entry at 10 m/s, in open water: every tank extends beyond the acoustic horizon c0 T / 2 "
             "(x 1.1), so no echo of its walls reaches the body during the run; c0 = factor x the rule's "
             "expected speed (numerics.c0_factor). 'viscosity rule': the artificial viscosity at the rule's "
             "speed (fixed nu = alpha h c / 8 as c0 rises, the default); 'c0': Monaghan's alpha c0 (nu grows "
             "with c0). +- is the fit's standard error (from the residuals' long-run variance); a change is marked * "
             "where it exceeds twice its standard error (root sum of squares of the two). C(M -> 0) is the "
             "least-squares line C = C_inf + a / factor through three factors.",
             "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for body, dx, visc, cs, es, steps, c_inf, _order, _bias in table:
        changes = []
        for c, e in zip(cs[1:], es[1:], strict=True):
            if math.isfinite(c) and math.isfinite(cs[0]):
                d, u = c / cs[0] - 1.0, math.hypot(e / cs[0], es[0] * c / cs[0] ** 2)
                changes.append(f"{100 * d:+.1f} +- {100 * u:.1f} %" + (" *" if abs(d) > 2.0 * u else ""))
            else:
                changes.append("not run")
        n_ok = sum(math.isfinite(c) for c in cs)
        cells = [body.key, f"{dx:g}", visc,
                 *(f"{c:.3f} +- {e:.3f}" if math.isfinite(c) else "not run" for c, e in zip(cs, es, strict=True)),
                 *changes, f"{c_inf:.3f}" if n_ok == len(factors) else "-", *(str(n) if n else "-" for n in steps)]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "'not run': too costly on 2 cores. An echo-free tank grows with c0 (its area as the factor "
              "squared, its steps as the factor), so a run costs about the factor cubed (c0_study.csv lists "
              "each run's particles, steps and wall time).", "",
              "Made by `python validation/c0_study.py` (its docstring gives the commands); the runs' histories "
              "stay in its output folder, not in the repository.", "", "![c0 study](c0_study.png)", ""]
    atomic_write_text(path, "\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
