"""Force noise of the reproduction's plate and wedge cases, its origin and its remedies (issue 9).

Run by hand (not by the test suite), one simulation after another:

    nice -n 10 .venv/bin/python validation/force_noise.py            # every run, the table, the figure
    nice -n 10 .venv/bin/python validation/force_noise.py --reuse    # reuse the runs in runs/force_noise/

Every run goes through the Simulation API and records (t, depth, Fy) at every step. Over the linear range of
:func:`ditchsim.post.fits.linear_window` it measures, with :func:`ditchsim.post.noise.force_noise`:

* the noise: RMS of Fy about the line F = k y through the origin, over the mean k y (``noise``); the same
  about a quadratic over the whole window (``noise q``: what is left once any curvature of the mean force is
  taken out), and the dominant period of the residual with its share of the residual variance (``tonal``);
* the mean force: the least-squares slope k of :func:`ditchsim.post.fits.fit_through_origin`, with its
  uncertainty from the rows the reproduction sees (forces.csv keeps one row every 10 steps), and the change
  of k under a remedy relative to the baseline of the same case, resolution and c0, with the combined
  uncertainty of the two slopes.

The studies:

1. every reproduction case (plate15, plate30, plate45, wedge30, plate30_inclined, plate30_uncontrolled) at
   dx = 0.01 m, without and with particle shifting (numerics.shifting = true; with the default delta-SPH
   density diffusion this is delta+-SPH); plate30_inclined also at dx = 0.005 m;
2. origin of the period: plate30_inclined at dx 0.01 and 0.005 m with the auto c0, and at dx 0.01 m with
   half that c0 (given as water.sound_speed). A period that follows dx / vy is the body crossing the rows of
   the initial lattice; one that follows a length / c0 is acoustic;
3. the initial lattice: plate30_inclined at dx 0.01 m with the fluid particles' start positions displaced
   at random by up to +-0.1 dx in x and y (seeded): an experiment made here, not a solver option.

Columns of the table: ``noise`` and ``noise q`` [%] as above; ``period``: the periodogram's highest peak;
``median period``: the period splitting the residual's power in halves (robust when, as here, the noise is
broadband: ``tonal`` is the share of the variance in the sinusoid at ``period``); ``k/Eq14``: the slope over
Eq. 14's with Eq. 10's C_alpha (plates); ``k unc``: the slope's 1-sigma uncertainty (stderr and half-window
spread of ``fit_through_origin``); ``mean change``: the remedy's slope change with its 1-sigma uncertainty.
The period table lists the demo case's runs with their three strongest spectral peaks beside the candidate
periods.

The 16 runs take ~17 min of wall time on the shared 2-core machine at nice 10 (the two dx = 0.005 m runs
~4 min each); ``--reuse`` redoes the table and the figure from the saved runs in seconds.

It writes docs/figures/force_noise_before_after.png: Fy against depth for plate30_inclined at dx = 0.005 m
without and with shifting, beside Eq. 14 (Eq. 10's C_alpha), and the two residuals.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

os.environ.setdefault("NUMBA_THREADING_LAYER", "workqueue")
os.environ.setdefault("MPLBACKEND", "Agg")

from ditchsim.cases import load_case  # noqa: E402
from ditchsim.errors import SimulationError  # noqa: E402
from ditchsim.post.fits import fit_through_origin, linear_window  # noqa: E402
from ditchsim.post.noise import force_noise  # noqa: E402
from ditchsim.sph.layout import plan_layout  # noqa: E402
from ditchsim.sph.simulation import FLUID, Simulation, sound_speed_for  # noqa: E402
from ditchsim.theory.plate import force_inclined  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "runs" / "force_noise"
FIGURE = ROOT / "docs" / "figures" / "force_noise_before_after.png"
CASES = ("plate15", "plate30", "plate45", "wedge30", "plate30_inclined", "plate30_uncontrolled")
OUTPUT_EVERY = 10  # rows of forces.csv: the cadence the reproduction's slope uncertainty is computed at
PERTURB = 0.1  # x dx: the initial-lattice experiment
DEMO = "plate30_inclined"


@dataclass(frozen=True)
class Spec:
    case: str
    dx: float
    remedy: str = "none"  # none | shifting | perturbed
    c0_scale: float = 1.0  # x the case's auto c0

    @property
    def key(self) -> str:
        return f"{self.case}_dx{self.dx:g}_{self.remedy}_c0x{self.c0_scale:g}"


def plan() -> list[Spec]:
    specs = [Spec(c, 0.01) for c in CASES] + [Spec(c, 0.01, "shifting") for c in CASES]
    specs += [Spec(DEMO, 0.01, c0_scale=0.5), Spec(DEMO, 0.01, "perturbed")]
    specs += [Spec(DEMO, 0.005), Spec(DEMO, 0.005, "shifting")]
    return specs


def _case(spec: Spec, c0: float | None = None):
    sets = [f"numerics.dx={spec.dx}"]
    if spec.remedy == "shifting":
        sets.append("numerics.shifting=true")
    if c0 is not None:
        sets.append(f"water.sound_speed={c0}")
    return load_case(spec.case, sets)


def simulate(spec: Spec) -> dict[str, np.ndarray | float]:
    """Run ``spec`` to the case's until_depth; (t, depth, Fy) at every step."""
    c0 = None
    if spec.c0_scale != 1.0:
        base = _case(spec)
        c0 = spec.c0_scale * sound_speed_for(base, plan_layout(base)).c0
    case = _case(spec, c0)
    sim = Simulation.from_case(case)
    if spec.remedy == "perturbed":
        rng = np.random.default_rng(12345)
        f = sim.kind == FLUID
        d = PERTURB * spec.dx
        sim.x[f] += rng.uniform(-d, d, int(f.sum()))
        sim.y[f] += rng.uniform(-d, d, int(f.sum()))
        sim.y[f] = np.minimum(sim.y[f], 0.0)  # nothing above the calm surface
        sim._sort()  # the cell list and the derived fields of the new positions, as the constructor does
        sim._build_pairs()
        sim._momentum()
        sim.dt_next = sim._stable_dt()
    target = float(case.run.until_depth)
    rows = []
    t0 = time.perf_counter()
    while sim.depth < target:
        r = sim.step()
        rows.append((r.t, r.depth, r.fy))
    a = np.asarray(rows)
    return {"t": a[:, 0], "depth": a[:, 1], "fy": a[:, 2], "c0": float(sim.scheme.c0),
            "wall_s": time.perf_counter() - t0, "steps": float(len(rows))}


def load_or_run(spec: Spec, reuse: bool) -> dict:
    path = CACHE / f"{spec.key}.npz"
    if reuse and path.exists():
        with np.load(path) as z:
            return {k: (z[k] if z[k].ndim else float(z[k])) for k in z.files}
    out = simulate(spec)
    CACHE.mkdir(parents=True, exist_ok=True)
    np.savez(path, **out)
    return out


def _geometry(case):
    b = case.body
    alpha = math.radians(b.alpha_deg if b.shape == "plate" else b.deadrise_deg)
    length = float(b.length) if b.shape == "plate" else float(b.half_width) / math.cos(alpha)
    return alpha, length


@dataclass
class Measured:
    spec: Spec
    c0: float
    window: tuple[float, float]
    rms: float
    rms_quad: float
    period: float
    median_period: float
    tonal: float
    slope: float
    slope_unc: float
    eq14: float  # k / Eq. 14's slope (plates), NaN for the wedge
    wall_s: float
    steps: int
    d: dict


def measure(spec: Spec, d: dict) -> Measured:
    case = _case(spec)
    alpha, length = _geometry(case)
    depth, fy, t = d["depth"], d["fy"], d["t"]
    lo, hi = linear_window(alpha, length, float(depth.max()), spec.dx)
    line = force_noise(depth, fy, lo, hi, time=t)
    quad = force_noise(depth, fy, lo, hi, time=t, smoothing="savgol", span=hi - lo)  # one quadratic
    rows = slice(OUTPUT_EVERY - 1, None, OUTPUT_EVERY)
    fit = fit_through_origin(depth[rows], fy[rows], lo, hi)
    k_all = fit_through_origin(depth, fy, lo, hi).slope
    eq14 = math.nan
    if case.body.shape == "plate":
        k_th = float(force_inclined(1.0, case.motion.vx, case.motion.vy, alpha, rho=case.water.density))
        eq14 = k_all / k_th
    return Measured(spec, float(d["c0"]), (lo, hi), line.rms_rel, quad.rms_rel, line.period,
                    line.median_period, line.tonal_fraction, k_all, fit.uncertainty, eq14, float(d["wall_s"]),
                    int(d["steps"]), d)


def _pct(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{100 * v:+.1f}"


def table(ms: list[Measured]) -> None:
    base = {(m.spec.case, m.spec.dx, m.spec.c0_scale): m for m in ms if m.spec.remedy == "none"}
    print("| case | dx [m] | c0 [m/s] | remedy | window [m] | noise [%] | noise q [%] | period [ms] "
          "| median period [ms] | tonal | k/Eq14 | k unc [%] | mean change [%] | run [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for m in ms:
        b = base.get((m.spec.case, m.spec.dx, m.spec.c0_scale))
        if b is not None and b is not m:
            ch = m.slope / b.slope - 1.0
            unc = math.hypot(m.slope_unc, b.slope_unc) / b.slope
            change = f"{_pct(ch)} +- {100 * unc:.1f}"
        else:
            change = "-"
        print(f"| {m.spec.case} | {m.spec.dx:g} | {m.c0:.0f} | {m.spec.remedy} | {m.window[0]:.3f}-"
              f"{m.window[1]:.3f} | {100 * m.rms:.1f} | {100 * m.rms_quad:.1f} | {1e3 * m.period:.3f} | "
              f"{1e3 * m.median_period:.3f} | {m.tonal:.2f} | {m.eq14:.3f} | {100 * m.slope_unc / m.slope:.1f} | "
              f"{change} | {m.wall_s:.0f} |")


def spectral_peaks(m: Measured, count: int = 3) -> list[float]:
    """Periods [s] of the ``count`` strongest local maxima of the residual's periodogram (same residual,
    grid, taper and band as :func:`force_noise`): the peak alone hops between modes of similar power."""
    lo, hi = m.window
    y, f, t = m.d["depth"], m.d["fy"], m.d["t"]
    s = (y >= lo) & (y <= hi)
    ts, r = t[s], f[s] - m.slope * y[s]
    tu = np.linspace(ts[0], ts[-1], ts.size)
    ru = np.interp(tu, ts, r)
    ru = ru - np.polyval(np.polyfit(tu - tu[0], ru, 1), tu - tu[0])
    nfft = 1 << int(math.ceil(math.log2(16 * ru.size)))
    power = np.abs(np.fft.rfft(ru * np.hanning(ru.size), nfft)) ** 2
    freqs = np.fft.rfftfreq(nfft, tu[1] - tu[0])
    band = freqs >= 2.0 / (tu[-1] - tu[0])
    i = np.flatnonzero((power[1:-1] > power[:-2]) & (power[1:-1] > power[2:]) & band[1:-1]) + 1
    i = i[np.argsort(power[i])[::-1][:count]]
    return sorted(1.0 / freqs[i], reverse=True)


def period_study(ms: list[Measured]) -> None:
    print("\nperiod of the demo case's noise against the candidates (lattice row crossing dx / vy, "
          "lattice column crossing dx / vx, acoustic: water depth / c0):")
    print("| dx [m] | c0 [m/s] | remedy | period [ms] | 3 strongest peaks [ms] | median period [ms] | dx/vy [ms] "
          "| dx/vx [ms] | H/c0 [ms] | median / (dx/vy) | median x c0 / H |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for m in ms:
        if m.spec.case != DEMO:
            continue
        case = _case(m.spec)
        vx, vy, depth = case.motion.vx, case.motion.vy, float(case.water.depth)
        peaks = ", ".join(f"{1e3 * p:.2f}" for p in spectral_peaks(m))
        print(f"| {m.spec.dx:g} | {m.c0:.0f} | {m.spec.remedy} | {1e3 * m.period:.3f} | {peaks} | "
              f"{1e3 * m.median_period:.3f} | "
              f"{1e3 * m.spec.dx / vy:.3f} | {1e3 * m.spec.dx / vx:.3f} | {1e3 * depth / m.c0:.3f} | "
              f"{m.median_period / (m.spec.dx / vy):.2f} | {m.median_period * m.c0 / depth:.2f} |")


def figure(ms: list[Measured]) -> None:
    import matplotlib.pyplot as plt

    pick = {m.spec.remedy: m for m in ms if m.spec.case == DEMO and m.spec.dx == 0.005
            and m.spec.c0_scale == 1.0 and m.spec.remedy in ("none", "shifting")}
    if len(pick) < 2:
        return
    case = _case(pick["none"].spec)
    alpha, _ = _geometry(case)
    fig, (ax, ar) = plt.subplots(2, 1, figsize=(7.5, 7.0), sharex=True, height_ratios=[2.2, 1.0])
    lo, hi = pick["none"].window
    yy = np.linspace(0.0, case.run.until_depth, 200)
    th = force_inclined(yy, case.motion.vx, case.motion.vy, alpha, rho=case.water.density)
    styles = {"none": ("tab:blue", "SPH, no shifting"), "shifting": ("tab:orange", "SPH, particle shifting")}
    for remedy, m in pick.items():
        col, lab = styles[remedy]
        y, f = m.d["depth"], m.d["fy"]
        ax.plot(y, f / 1e3, color=col, lw=0.7, label=f"{lab}: noise {100 * m.rms:.1f} %, k/Eq.14 {m.eq14:.3f}")
        ax.plot(yy, m.slope * yy / 1e3, color=col, lw=1.2, ls=":")
        sel = (y >= lo) & (y <= hi)
        ar.plot(y[sel], 100 * (f[sel] - m.slope * y[sel]) / (m.slope * 0.5 * (lo + hi)), color=col, lw=0.7,
                label=f"{lab}: period {1e3 * m.period:.3f} ms")
    ax.plot(yy, th / 1e3, "k--", lw=1.4, label="Eq. 14, C_alpha of Eq. 10")
    for a in (ax, ar):
        a.axvspan(lo, hi, color="0.92", zorder=0)
        a.grid(alpha=0.3)
    ax.set_ylabel("vertical force Fy [kN/m]")
    ax.set_title("plate30_inclined (0.6 m, 30 deg, 55 / 20 m/s), dx = 0.005 m\n"
                 "shaded: linear window; dotted: F = k y fitted over it")
    ax.legend(fontsize=8, loc="upper left")
    ar.set_xlabel("depth of the trailing edge y [m]")
    ar.set_ylabel("(Fy - k y) / mean k y [%]")
    ar.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=130)
    plt.close(fig)
    print(f"\nwrote {FIGURE.relative_to(ROOT)}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reuse", action="store_true", help="reuse the runs saved in runs/force_noise/")
    ap.add_argument("--only", default="", help="comma-separated run keys (see --list)")
    ap.add_argument("--list", action="store_true", help="list the runs and stop")
    args = ap.parse_args(argv)
    specs = plan()
    if args.list:
        print("\n".join(s.key for s in specs))
        return 0
    if args.only:
        keep = set(args.only.split(","))
        specs = [s for s in specs if s.key in keep]
    t0 = time.perf_counter()
    ms = []
    for s in specs:
        try:
            d = load_or_run(s, args.reuse)
        except SimulationError as exc:  # reported, and the others go on
            print(f"{s.key}: FAILED: {exc}", flush=True)
            continue
        ms.append(measure(s, d))
        print(f"{s.key}: {int(d['steps'])} steps, {float(d['wall_s']):.0f} s", file=sys.stderr, flush=True)
    table(ms)
    period_study(ms)
    figure(ms)
    print(f"\ntotal wall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
