"""The seven studies of the reproduction, each turning finished runs into a report section: figures,
tables, CSV files and the headline numbers (``Section.metrics``) that the report and the tests read.

Theory is always the closed form of :mod:`ditchsim.theory` (paper equation numbers given); the simulated
force is fitted only over the linear range of :func:`ditchsim.post.fits.linear_window`, the same
rule for every run. A study whose runs failed says which, and reports what the others allow.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ditchsim.io.csv import write_csv
from ditchsim.io.rundir import RunDir
from ditchsim.post import fits as an
from ditchsim.post.figures import (
    Curve,
    calpha_figure,
    collapse_figure,
    field_figure,
    force_figure,
    resolution_figure,
)
from ditchsim.reproduce.data import RunData
from ditchsim.reproduce.plan import (
    TABLE2,
    Mode,
    RunSpec,
    c0_check_spec,
    equivalent_spec,
    plate_spec,
    runs_for,
    table2_spec,
    wedge_spec,
)
from ditchsim.theory.added_mass import width_factor
from ditchsim.theory.plate import C_ALPHA_TABLE, c_alpha_fit, force_inclined
from ditchsim.theory.wedge import force_constant_speed

__all__ = ["STUDY_FUNCTIONS", "Context", "Section", "plate_result"]

#: the paper's C_alpha are multiples of 0.5/20: a rounding of +-0.0125
PAPER_C_ROUNDING = 0.0125
EQ10 = (1.3561, -0.206)


@dataclass
class Section:
    """One study's part of the report."""

    name: str
    title: str
    paper: str
    lines: list[str] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    csvs: list[Path] = field(default_factory=list)
    metrics: dict[str, float] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)  # runs that failed, with the reason

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)


@dataclass
class Context:
    """Where a study reads its runs and writes its figures and tables."""

    out: Path
    mode: Mode
    outcomes: dict  # RunSpec.dirname -> runner.Outcome

    def data(self, spec: RunSpec, section: Section) -> RunData | None:
        o = self.outcomes.get(spec.dirname)
        if o is None or not o.ok:
            why = "not run" if o is None else o.message
            line = f"`{spec.dirname}`: {why}"
            if line not in section.missing:
                section.missing.append(line)
            return None
        return RunData(spec, o.run_dir)

    def figure(self, name: str) -> Path:
        p = self.out / "figures" / f"{name}.png"
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def csv(self, name: str) -> Path:
        p = self.out / "csv" / f"{name}.csv"
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def rel(self, p: Path) -> str:
        return p.relative_to(self.out).as_posix()


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out + [""]


def _f(v: float, fmt: str = ".3f") -> str:
    return "n/a" if v is None or not math.isfinite(v) else format(v, fmt)


def _pct(v: float) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{100.0 * v:+.1f} %"


def _verdict(diff: float, unc: float) -> str:
    if not (math.isfinite(diff) and math.isfinite(unc)):
        return "cannot tell"
    return "agrees" if abs(diff) <= 2.0 * unc else "disagrees"


# ------------------------------------------------------------------------------------------------- fits
@dataclass
class PlateResult:
    """The linear-range fit of one plate (or wedge) run against the closed form."""

    run: RunData
    window: tuple[float, float]
    fit: an.LinearFit | None
    c_alpha: float  # C_alpha of Eq. 11 / Eq. 14 (plates); k-factor for wedges elsewhere
    c_unc: float
    eq10_mean: float  # mean relative difference from Eq. 14 with Eq. 10's C_alpha
    eq10_lsq: float
    reason: str = ""


def plate_result(run: RunData) -> PlateResult:
    """Fit F = k y over the linear range of ``run``; C_alpha = k / ((pi/2)^2 rho V0^2 cot^2 alpha).

    Several studies read the same run: the fit is made once per run directory and its forces.csv.
    """
    key = (str(run.path), RunDir(run.path).forces.stat().st_mtime_ns)
    if key not in _FITS:
        _FITS[key] = _plate_result(run)
    return _FITS[key]


_FITS: dict[tuple[str, int], PlateResult] = {}


def _plate_result(run: RunData) -> PlateResult:
    rho = float(run.case.water.density)
    win = an.linear_window(run.alpha, run.face_length, float(np.max(run.depth, initial=0.0)), run.dx)
    if win[1] <= win[0]:
        return PlateResult(run, win, None, math.nan, math.nan, math.nan, math.nan,
                           f"no linear range resolved at dx = {run.dx:g} m (window {win[0]:.3f}-{win[1]:.3f} m)")
    try:
        fit = an.fit_through_origin(run.depth, run.fy, *win)
    except ValueError as exc:
        return PlateResult(run, win, None, math.nan, math.nan, math.nan, math.nan, str(exc))
    unit = an.slope_unit(run.v0, run.alpha, rho)
    th = _eq14(run, run.depth)
    mean, lsq = an.relative_difference(run.depth, run.fy, th, *win)
    return PlateResult(run, win, fit, fit.slope / unit, fit.uncertainty / unit, mean, lsq)


def _eq14(run: RunData, y, c=None) -> np.ndarray:
    m = run.case.motion
    return force_inclined(np.asarray(y, dtype=float), float(m.vx), float(m.vy), run.alpha,
                          rho=float(run.case.water.density), span=1.0, c_alpha=c)


def _wedge_theories(run: RunData, y) -> dict[str, np.ndarray]:
    from ditchsim.theory.mlm import force_constant_speed as mlm_force

    v, b, rho = float(run.case.motion.vy), run.alpha, float(run.case.water.density)
    y = np.asarray(y, dtype=float)
    return {"modified von Karman, Eq. 8": force_constant_speed(y, v, b, rho=rho, model="modified"),
            "von Karman, Eq. 6": force_constant_speed(y, v, b, rho=rho, model="karman"),
            "Wagner": force_constant_speed(y, v, b, rho=rho, model="wagner"),
            "MLM (Korobkin 2004)": mlm_force(y, v, b, rho=rho)}


def _force_csv(ctx: Context, name: str, run: RunData, theories: dict[str, np.ndarray]) -> Path:
    cols = ["depth [m]", "Fy SPH [N/m]", *(f"Fy {k.split(',')[0]} [N/m]".replace(",", "") for k in theories)]
    p = ctx.csv(name)
    write_csv(p, cols, zip(run.depth, run.fy, *theories.values(), strict=True))
    return p


def wetted_length(snap, alpha: float, dx: float) -> float:
    """Wetted length [m] along a plate in a snapshot: the furthest point, measured from the trailing edge
    (the lowest body point) along the plate, of the water within 1.5 dx of a body particle."""
    from scipy.spatial import cKDTree

    body = snap.kind == 2
    fluid = snap.kind == 0
    if not (np.any(body) and np.any(fluid)):
        return math.nan
    bx, by = snap.x[body], snap.y[body]
    tree = cKDTree(np.column_stack([bx, by]))
    d, _ = tree.query(np.column_stack([snap.x[fluid], snap.y[fluid]]), distance_upper_bound=1.5 * dx)
    near = np.isfinite(d)
    if not np.any(near):
        return 0.0
    i0 = int(np.argmin(by))
    s = (snap.x[fluid][near] - bx[i0]) * math.cos(alpha) + (snap.y[fluid][near] - by[i0]) * math.sin(alpha)
    return float(np.max(s))


# ------------------------------------------------------------------------------------------------ study 1
def _k_impulse(run: RunData, t_end: float, x_half: float) -> tuple[float, float]:
    """(m_a [kg/m], k = r / x): the added mass of the impulse up to ``t_end`` and the radius of its
    semicircle, m_a = rho pi (k x)^2 / 2, over von Karman's half width ``x_half``."""
    upto = run.time <= t_end * (1.0 + 1e-12)
    v = float(run.case.motion.vy)
    m_a = an.added_mass_from_impulse(np.concatenate([[0.0], run.time[upto]]), np.concatenate([[0.0], run.fy[upto]]),
                                     v)
    rho = float(run.case.water.density)
    return m_a, (math.sqrt(2.0 * m_a / (rho * math.pi)) / x_half if m_a > 0.0 else math.nan)


def added_mass(ctx: Context, sec: Section) -> None:
    run = ctx.data(wedge_spec(30.0, ctx.mode), sec)
    if run is None:
        return
    snap = run.snapshot()
    if snap is None:
        sec.missing.append(f"`{run.spec.dirname}`: no snapshot")
        return
    v = float(run.case.motion.vy)
    beta = run.alpha
    depth = v * snap.time + float(run.case.body.start_depth)
    x_half = depth / math.tan(beta)  # von Karman's half width at the calm surface
    body = snap.kind == 2
    keel_x = float(snap.x[body][np.argmin(snap.y[body])])
    fluid = snap.kind == 0
    rho = float(run.case.water.density)
    m_a, k_imp = _k_impulse(run, snap.time, x_half)
    res = plate_result(run)
    k_force = (math.sqrt(res.fit.slope / (rho * math.pi * v * v / math.tan(beta) ** 2))
               if res.fit is not None and res.fit.slope > 0.0 else math.nan)
    models = [("von Karman, x", "karman", "gold"), ("modified, sqrt(pi/2) x", "modified", "red"),
              ("Wagner, (pi/2) x", "wagner", "tab:blue")]
    radii = [width_factor(m) * x_half for _, m, _ in models]
    shares = an.circle_shares(snap.x[fluid], snap.y[fluid], snap.vy[fluid], keel_x, radii, v)
    span = 1.2 * radii[-1]
    fig = field_figure(ctx.figure("fig05_added_mass"), snap, v,
                       f"Fig. 5: 30 deg wedge at {v:g} m/s, depth {depth:.3f} m: vertical velocity and the "
                       f"added-mass semicircles", what="vy",
                       window=(keel_x - span, keel_x + span, -span, 0.5 * span),
                       circles=[(keel_x, r, c, f"{lab} (r = {r:.3f} m)") for (lab, _, c), r in zip(models, radii,
                                                                                               strict=True)])
    sec.figures.append(fig)
    rows = [[lab, _f(width_factor(m), ".4f"), _f(r, ".4f"), _f(s, ".2f"), _f(mv, ".3f")]
            for (lab, m, _), r, (s, mv) in zip(models, radii, shares, strict=True)]
    p = ctx.csv("added_mass")
    write_csv(p, ["width factor k [-]", "radius [m]", "share of downward momentum [-]", "mean vy/V [-]"],
              [(width_factor(m), r, s, mv) for (_, m, _), r, (s, mv) in zip(models, radii, shares, strict=True)])
    sec.csvs.append(p)
    sec.metrics.update(k_impulse=k_imp, k_force=k_force)
    sec.add(f"The last snapshot of the 30 deg wedge at {v:g} m/s (depth {depth:.3f} m, von Karman half width "
            f"x = {x_half:.3f} m), water coloured by its vertical velocity, with the three semicircles on the calm "
            f"surface.", "", f"![Fig. 5]({ctx.rel(fig)})", "")
    sec.add(*_table(["added mass of", "k = r / x", "radius [m]", "share of the downward momentum inside",
                     "mean vy / V inside"], rows))
    sec.add(f"The added mass the SPH force implies: the momentum theory of Eqs 1-3 writes the impulse of the "
            f"force as m_a V, so m_a = {m_a:.1f} kg/m at this depth, the semicircle of radius "
            f"**k = {_f(k_imp)} x**. The force slope over the linear range gives k = {_f(k_force)} "
            f"(F = rho pi k^2 V^2 cot^2(beta) y). The paper's modified width is sqrt(pi/2) = 1.253, Wagner's "
            f"pi/2 = 1.571, von Karman's 1.", "")
    if math.isfinite(k_imp):
        where = ("between the paper's modified semicircle and Wagner's" if 1.2533 < k_imp < 1.5708 else
                 "below the paper's modified semicircle" if k_imp <= 1.2533 else "beyond Wagner's semicircle")
        sec.add(f"Reading: the water our SPH sets in motion corresponds to a semicircle {where}; the paper "
                f"chose sqrt(pi/2) as a visual compromise (its Fig. 5), and this number puts that choice on a "
                f"scale.", "")
    sec.metrics["k_modified_over_sph"] = 1.2533 / k_imp if math.isfinite(k_imp) else math.nan
    big = ctx.outcomes.get(wedge_spec(30.0, ctx.mode, big=True).dirname)
    if big is not None and big.ok:
        _, k_b = _k_impulse(RunData(wedge_spec(30.0, ctx.mode, big=True), big.run_dir), snap.time, x_half)
        sec.metrics["k_impulse_larger_domain"] = k_b
        sec.add(f"In the larger domain of the confinement check ({', '.join(ctx.mode.big_domain)}) the same "
                f"impulse gives k = {_f(k_b)}: the tank of this study adds water to the added mass.", "")


# ------------------------------------------------------------------------------------------------ study 2
def vertical(ctx: Context, sec: Section) -> None:
    dx = ctx.mode.dx
    rows = []
    plates: dict[float, PlateResult] = {}
    for angle in (15.0, 30.0, 45.0):
        wedge = ctx.data(wedge_spec(angle, ctx.mode), sec)
        plate = ctx.data(plate_spec(angle, ctx.mode), sec)
        curves: list[Curve] = []
        window = None
        if wedge is not None:
            wr = plate_result(wedge)
            th = _wedge_theories(wedge, wedge.depth)
            curves.append(Curve(f"SPH wedge {angle:g} deg", wedge.depth, wedge.fy, "o", 2.0))
            grid = np.linspace(0.0, float(np.max(wedge.depth)), 100)
            curves.append(Curve("wedge, Eq. 8 (modified von Karman)", grid,
                                _wedge_theories(wedge, grid)["modified von Karman, Eq. 8"], "k-"))
            p = _force_csv(ctx, f"force_wedge{angle:g}", wedge, th)
            sec.csvs.append(p)
            if wr.fit is not None:
                for label, f in th.items():
                    mean, lsq = an.relative_difference(wedge.depth, wedge.fy, f, *wr.window)
                    rows.append([f"wedge {angle:g} deg", label, _pct(mean), _pct(lsq)])
                    if label.startswith("modified"):
                        sec.metrics[f"wedge{angle:g}_eq8_lsq"] = lsq
                window = wr.window
            else:
                rows.append([f"wedge {angle:g} deg", "all", wr.reason, ""])
        if plate is not None:
            pr = plate_result(plate)
            plates[angle] = pr
            curves.append(Curve(f"SPH plate {angle:g} deg", plate.depth, plate.fy, "s", 2.0))
            grid = np.linspace(0.0, float(np.max(plate.depth)), 100)
            cp = C_ALPHA_TABLE[angle]
            curves.append(Curve(f"plate, Eq. 9 with the paper's C_alpha = {cp:.3f}", grid,
                                _eq14(plate, grid, cp), "r--"))
            if math.isfinite(pr.c_alpha):
                curves.append(Curve(f"plate, Eq. 9 with our C_alpha = {pr.c_alpha:.3f}", grid,
                                    _eq14(plate, grid, pr.c_alpha), "b:"))
                mean, lsq = an.relative_difference(plate.depth, plate.fy, _eq14(plate, plate.depth, cp), *pr.window)
                rows.append([f"plate {angle:g} deg", f"Eq. 9, paper's C_alpha {cp:.3f}", _pct(mean), _pct(lsq)])
                sec.metrics[f"plate{angle:g}_eq9_lsq"] = lsq
                window = pr.window
            else:
                rows.append([f"plate {angle:g} deg", "Eq. 9", pr.reason, ""])
            sec.csvs.append(_force_csv(ctx, f"force_plate{angle:g}", plate,
                                       {"Eq. 9 paper C_alpha": _eq14(plate, plate.depth, cp)}))
        if curves:
            n = {30.0: 8, 15.0: 9, 45.0: 10}[angle]
            fig = force_figure(ctx.figure(f"fig{n:02d}_force_{angle:g}deg"),
                               f"Fig. {n}: wedge and plate at {angle:g} deg, vertical entry at 10 m/s "
                               f"(dx = {dx:g} m)", curves, window)
            sec.figures.append(fig)
    for n, spec, what in ((6, wedge_spec(30.0, ctx.mode), "wedge"), (7, plate_spec(30.0, ctx.mode), "flat plate")):
        run = ctx.data(spec, sec)
        snap = run.snapshot() if run is not None else None
        if snap is None:
            continue
        body = snap.kind == 2
        cx = float(np.mean(snap.x[body]))
        w = 0.6
        fig = field_figure(ctx.figure(f"fig{n:02d}_velocity_{what.replace(' ', '_')}"), snap,
                           float(run.case.motion.vy), f"Fig. {n}: velocity vectors, 30 deg {what} at 10 m/s, "
                           f"t = {snap.time * 1e3:.2f} ms", what="speed", quiver=True,
                           window=(cx - w, cx + w, -0.35, 0.25))
        sec.figures.append(fig)
    sec.add("Force against depth over the linear range (shaded) for the wedges against Eq. 8 (and the other "
            "wedge theories) and for the plates against Eq. 9 with the paper's Table 1 coefficient. "
            "Differences are SPH minus theory, over theory: the mean over the rows, and the least-squares "
            "scale factor minus 1.", "")
    sec.add(*_table(["body", "theory", "mean relative difference", "least-squares difference"], rows))
    sec.add(*(f"![{p.stem}]({ctx.rel(p)})" for p in sec.figures), "")


# ------------------------------------------------------------------------------------------------ study 3
def calpha(ctx: Context, sec: Section) -> None:
    results: list[PlateResult] = []
    for a in ctx.mode.angles:
        run = ctx.data(plate_spec(a, ctx.mode), sec)
        if run is not None:
            results.append(plate_result(run))
    if not results:
        return
    res_unc = _resolution_uncertainty(ctx)
    alpha = np.array([float(r.run.case.body.alpha_deg) for r in results])
    c = np.array([r.c_alpha for r in results])
    u = np.array([math.hypot(r.c_unc, res_unc.get(float(a), 0.0)) for r, a in zip(results, alpha, strict=True)])
    a_fit, b_fit = an.fit_log_law(alpha, c, u)  # weighted by 1 / u^2
    rows = []
    for r, a, ci, ui in zip(results, alpha, c, u, strict=True):
        paper = C_ALPHA_TABLE.get(round(float(a), 6), math.nan)
        eq10 = float(c_alpha_fit(a))
        diff = ci - (paper if math.isfinite(paper) else eq10)
        unc = math.hypot(ui, PAPER_C_ROUNDING)
        rows.append([f"{a:g}", f"{_f(ci)} +- {_f(ui)}", _f(paper), _f(eq10), _pct(diff / (paper if math.isfinite(paper)
                     else eq10)), _verdict(diff, unc) if math.isfinite(ci) else r.reason,
                     f"{r.window[0]:.3f}-{r.window[1]:.3f}", _f(r.fit.rms_rel if r.fit else math.nan, ".2f")])
        sec.metrics[f"c_alpha_{a:g}"] = float(ci)
        sec.metrics[f"c_alpha_{a:g}_unc"] = float(ui)
    sec.metrics.update(log_a=a_fit, log_b=b_fit)
    p = ctx.csv("calpha")
    write_csv(p, ["alpha [deg]", "C_alpha SPH [-]", "uncertainty [-]", "C_alpha paper Table 1 [-]",
                  "C_alpha Eq. 10 [-]", "window start [m]", "window end [m]"],
              [(a, ci, ui, C_ALPHA_TABLE.get(round(float(a), 6), math.nan), float(c_alpha_fit(a)), *r.window)
               for r, a, ci, ui in zip(results, alpha, c, u, strict=True)])
    sec.csvs.append(p)
    fig = calpha_figure(ctx.figure("table1_calpha"), alpha, c, u, C_ALPHA_TABLE, EQ10, (a_fit, b_fit),
                        f"ours: SPH, dx = {ctx.mode.dx:g} m, least squares over the linear range")
    sec.figures.append(fig)
    sec.add(f"C_alpha is the least-squares slope of F = k y over the linear range of each vertical 10 m/s "
            f"entry, divided by (pi/2)^2 rho V^2 cot^2(alpha) (Eq. 11). The uncertainty combines the slope's "
            f"standard error (corrected for correlated noise), half the difference between the two halves of "
            f"the window, and, where the resolution study ran that angle, the change from the finer "
            f"resolution. The paper's values are multiples of 0.5/20 (rounding +-{PAPER_C_ROUNDING}). "
            f"'agrees' means within twice the combined uncertainty.", "")
    sec.add(*_table(["alpha [deg]", "C_alpha, our SPH", "paper, Table 1", "paper, Eq. 10",
                     "ours vs paper", "verdict", "fit window [m]", "rms residual / F"], rows))
    sec.add(f"Our log fit of the same form as Eq. 10, weighted by the uncertainties: "
            f"**C_alpha = {_f(a_fit, '.4f')} {b_fit:+.4f} ln(alpha)** against the paper's 1.3561 - 0.206 "
            f"ln(alpha). The paper fitted Eq. 10 to 15, 30 and 45 deg only: at the other angles it is an "
            f"extrapolation.", "")
    big = ctx.outcomes.get(plate_spec(30.0, ctx.mode, big=True).dirname)
    if big is not None and big.ok and 30.0 in ctx.mode.angles:
        c_big = plate_result(RunData(plate_spec(30.0, ctx.mode, big=True), big.run_dir)).c_alpha
        c_here = float(c[list(alpha).index(30.0)])
        sec.metrics["c_alpha_30_larger_domain"] = c_big
        sec.add(f"Confinement (see the resolution study): in the larger domain ({', '.join(ctx.mode.big_domain)}) "
                f"C_alpha(30 deg) is {_f(c_big)} instead of {_f(c_here)} ({_pct(c_big / c_here - 1.0)}); "
                f"the paper's value is {C_ALPHA_TABLE[30.0]:.3f}. Measured at 30 deg only, the same bias probably "
                f"lifts the other angles' values above.", "")
    sec.add(f"![C_alpha]({ctx.rel(fig)})", "")


def _resolution_uncertainty(ctx: Context) -> dict[float, float]:
    """Discretisation uncertainty of C_alpha per plate angle from the resolution ladder: |C(dx) - C(dx/2)|
    where a finer run exists, else |C(2 dx) - C(dx)| (conservative for any order >= 1)."""
    out: dict[float, float] = {}
    lad = list(ctx.mode.ladder)
    dx = ctx.mode.dx
    if dx not in lad or len(lad) < 2:
        return out
    i = lad.index(dx)
    other = lad[i + 1] if i + 1 < len(lad) else lad[i - 1]
    for a in (15.0, 30.0, 45.0):
        cs = []
        for h in (dx, other):
            o = ctx.outcomes.get(plate_spec(a, ctx.mode, h).dirname)
            if o is not None and o.ok:
                cs.append(plate_result(RunData(plate_spec(a, ctx.mode, h), o.run_dir)).c_alpha)
        if len(cs) == 2 and all(math.isfinite(v) for v in cs):
            out[a] = abs(cs[0] - cs[1])
    return out


# ------------------------------------------------------------------------------------------------ study 4
def inclined(ctx: Context, sec: Section) -> None:
    run = ctx.data(table2_spec(1, ctx.mode), sec)
    vert = ctx.data(plate_spec(30.0, ctx.mode), sec)
    if run is None:
        return
    r = plate_result(run)
    c_ours = plate_result(vert).c_alpha if vert is not None else math.nan
    grid = np.linspace(0.0, float(np.max(run.depth)), 100)
    curves = [Curve(f"SPH, dx = {run.dx:g} m", run.depth, run.fy, "o", 2.0),
              Curve(f"Eq. 14, C_alpha of Eq. 10 = {float(c_alpha_fit(30.0)):.3f}", grid, _eq14(run, grid), "k-")]
    rows = [["Eq. 14, C_alpha of Eq. 10", _pct(r.eq10_mean), _pct(r.eq10_lsq)]]
    sec.metrics.update(eq14_mean=r.eq10_mean, eq14_lsq=r.eq10_lsq, c_eff=r.c_alpha)
    if math.isfinite(c_ours):
        curves.append(Curve(f"Eq. 14 with our vertical-entry C_alpha = {c_ours:.3f}", grid, _eq14(run, grid, c_ours),
                            "b--"))
        mean, lsq = an.relative_difference(run.depth, run.fy, _eq14(run, run.depth, c_ours), *r.window)
        rows.append([f"Eq. 14, our C_alpha(30 deg) = {c_ours:.3f}", _pct(mean), _pct(lsq)])
        sec.metrics.update(eq14_ours_lsq=lsq)
    fig = force_figure(ctx.figure("fig11_inclined_55_20"), "Fig. 11: 30 deg plate, 55 m/s forward, 20 m/s down",
                       curves, r.window)
    sec.figures.append(fig)
    sec.csvs.append(_force_csv(ctx, "force_inclined_55_20", run, {"Eq. 14 Eq. 10 C_alpha": _eq14(run, run.depth)}))
    sec.add(f"Vertical force of the 30 deg plate ditching at 55 m/s forward and 20 m/s down against Eq. 14 "
            f"(V_n = {run.v0 * math.cos(run.alpha):.2f} m/s, V_0 = {run.v0:.2f} m/s). Over the linear range "
            f"({r.window[0]:.3f}-{r.window[1]:.3f} m) the force gives C_alpha = {_f(r.c_alpha)} +- {_f(r.c_unc)}.",
            "")
    sec.add(*_table(["theory", "mean relative difference", "least-squares difference"], rows))
    sec.add(f"![Fig. 11]({ctx.rel(fig)})", "")


# ------------------------------------------------------------------------------------------------ study 5
def equivalence(ctx: Context, sec: Section) -> None:
    inc = ctx.data(table2_spec(0, ctx.mode), sec)
    ver = ctx.data(equivalent_spec(ctx.mode), sec)
    if inc is not None and ver is not None:
        ri = plate_result(inc)
        grid = np.linspace(0.0, float(np.max(inc.depth)), 100)
        fv = np.interp(inc.depth, ver.depth, ver.fy, right=np.nan)
        mean, lsq = an.relative_difference(inc.depth, inc.fy, fv, *ri.window)
        sec.metrics.update(inclined_vs_vertical_mean=mean, inclined_vs_vertical_lsq=lsq)
        curves = [Curve("SPH inclined, 55 m/s forward, 10 m/s down", inc.depth, inc.fy, "o", 2.0),
                  Curve("SPH vertical, 41.76 m/s (the Eq. 12 equivalent)", ver.depth, ver.fy, "s", 2.0),
                  Curve("Eq. 14 / Eq. 11, C_alpha of Eq. 10", grid, _eq14(inc, grid), "k-")]
        fig = force_figure(ctx.figure("fig13_equivalence"), "Fig. 13: inclined 55/10 m/s against vertical 41.76 m/s",
                           curves, ri.window)
        sec.figures.append(fig)
        rv = plate_result(ver)
        sec.add(f"The inclined 55/10 m/s ditching against its equivalent vertical entry at 41.76 m/s. Over the "
                f"linear range the inclined force differs from the vertical one by {_pct(mean)} (mean of the "
                f"rows; least squares {_pct(lsq)}). Eq. 14 with Eq. 10's C_alpha: inclined {_pct(ri.eq10_lsq)}, "
                f"vertical {_pct(rv.eq10_lsq)} (least squares).", "", f"![Fig. 13]({ctx.rel(fig)})", "")
    rows, raw, scaled, ceff, slopes, csv_rows = [], [], [], [], [], []
    collapse = None
    markers = iter(["o", "s", "^", "v", "D", "x"])
    for i, (vx, vy, vn_p, v0_p, _, _) in enumerate(TABLE2):
        run = ctx.data(table2_spec(i, ctx.mode), sec)
        alpha = math.radians(30.0)
        vn = vx * math.sin(alpha) + vy * math.cos(alpha)  # Eq. 13
        v0 = vn / math.cos(alpha)  # Eq. 12
        if run is None:
            rows.append([f"{vx:g}", f"{vy:g}", f"{vx / vy:.1f}", f"{vn:.2f} ({vn_p})", f"{v0:.2f} ({v0_p})",
                         "failed", "", ""])
            continue
        r = plate_result(run)
        m = next(markers)
        raw.append(Curve(f"{vx:g}/{vy:g} m/s", run.depth, run.fy, m, 1.5))
        scaled.append(Curve(f"{vx:g}/{vy:g} m/s (V0 = {v0:.1f})", run.depth,
                            run.fy / an.slope_unit(v0, alpha, float(run.case.water.density)), m, 1.5))
        ceff.append(r.c_alpha)
        slopes.append(r.fit.slope if r.fit else math.nan)
        rows.append([f"{vx:g}", f"{vy:g}", f"{vx / vy:.1f}", f"{vn:.2f} ({vn_p})", f"{v0:.2f} ({v0_p})",
                     f"{_f(r.c_alpha)} +- {_f(r.c_unc)}", _pct(r.eq10_mean), _pct(r.eq10_lsq)])
        csv_rows.append((vx, vy, vn, v0, vn_p, v0_p, r.c_alpha, r.c_unc, r.eq10_mean, r.eq10_lsq))
    if csv_rows:
        p = ctx.csv("table2_equivalence")
        write_csv(p, ["Vx0 [m/s]", "Vy0 [m/s]", "Vn Eq. 13 [m/s]", "V0 Eq. 12 [m/s]", "Vn paper [m/s]",
                      "V0 paper [m/s]", "C_alpha effective [-]", "uncertainty [-]", "mean rel. diff. Eq. 14 [-]",
                      "lsq rel. diff. Eq. 14 [-]"], csv_rows)
        sec.csvs.append(p)
    c = np.array(ceff, dtype=float)
    s = np.array(slopes, dtype=float)
    ok = np.isfinite(c)
    if ok.sum() >= 2:
        cv_c = float(np.std(c[ok]) / np.mean(c[ok]))
        cv_s = float(np.std(s[ok]) / np.mean(s[ok]))
        sec.metrics.update(collapse_cv=cv_c, raw_cv=cv_s, c_eff_mean=float(np.mean(c[ok])))
        grid = np.linspace(0.0, 0.1, 50)
        collapse = collapse_figure(ctx.figure("table2_collapse"), raw, scaled,
                              Curve(f"Eq. 14: C_alpha y, C_alpha of Eq. 10 = {float(c_alpha_fit(30.0)):.3f}", grid,
                                    float(c_alpha_fit(30.0)) * grid))
        sec.figures.append(collapse)
        sec.add(f"All six approaches of Table 2. V_n and V_0 are ours from Eqs 13 and 12 (the paper's in "
                f"brackets). Divided by (pi/2)^2 rho V0^2 cot^2(alpha), Eq. 14 says every force becomes the same "
                f"C_alpha y. The slopes of the raw forces spread by {100 * cv_s:.1f} % (coefficient of "
                f"variation); the effective C_alpha by **{100 * cv_c:.1f} %**: that is how well the normal speed "
                f"collapses the forces in our SPH.", "")
    sec.add(*_table(["Vx0 [m/s]", "Vy0 [m/s]", "Vx0 / Vy0", "Vn [m/s] (paper)", "V0 [m/s] (paper)",
                     "effective C_alpha",
                     "Eq. 14 mean rel. diff.", "Eq. 14 least-squares diff."], rows))
    if collapse is not None:
        sec.add(f"![Table 2 collapse]({ctx.rel(collapse)})", "")


# ------------------------------------------------------------------------------------------------ study 6
def guided(ctx: Context, sec: Section) -> None:
    run = ctx.data(table2_spec(3, ctx.mode), sec)
    if run is None:
        return
    r = plate_result(run)
    grid = np.linspace(0.0, float(np.max(run.depth)), 100)
    fig = force_figure(ctx.figure("fig12_guided_force"), "Guided ditching: 68.42 m/s forward, 2.54 m/s down",
                       [Curve(f"SPH, dx = {run.dx:g} m", run.depth, run.fy, "o", 1.5),
                        Curve("Eq. 14, C_alpha of Eq. 10", grid, _eq14(run, grid), "k-")], r.window)
    sec.figures.append(fig)
    snap = run.snapshot()
    if snap is not None:
        body = snap.kind == 2
        cx = float(np.mean(snap.x[body]))
        fsnap = field_figure(ctx.figure("fig12_guided_velocity"), snap, float(np.hypot(run.case.motion.vx,
                             run.case.motion.vy)), f"Fig. 12: velocity magnitude, guided ditching, t = "
                             f"{snap.time * 1e3:.1f} ms", what="speed", window=(cx - 0.9, cx + 0.7, -0.3, 0.4))
        sec.figures.append(fsnap)
    excl = int(run.summary.get("excluded_particles", 0) or 0)
    left = int(run.summary.get("left_tank_particles", 0) or 0)
    if snap is not None:
        y_end = float(run.case.motion.vy) * snap.time + float(run.case.body.start_depth)
        wl = wetted_length(snap, run.alpha, run.dx)
        wagner = 0.5 * math.pi * y_end / math.sin(run.alpha)
        sec.metrics.update(wetted_length=wl, wetted_length_wagner=wagner)
        sec.add(f"At the last snapshot (depth {y_end:.3f} m) the water wets {wl:.3f} m of the "
                f"{float(run.case.body.length):g} m plate, against Wagner's (pi/2) y / sin(alpha) = {wagner:.3f} m "
                f"of the equivalent vertical impact on which Eq. 14 and our fit window rest: the water piles up "
                f"ahead of a plate that travels {float(run.case.motion.vx) / float(run.case.motion.vy):.0f} times "
                f"faster than it sinks.", "")
    sec.metrics.update(eq14_mean=r.eq10_mean, eq14_lsq=r.eq10_lsq, c_eff=r.c_alpha)
    sec.csvs.append(_force_csv(ctx, "force_guided", run, {"Eq. 14 Eq. 10 C_alpha": _eq14(run, run.depth)}))
    sec.add(f"The plate travels {float(run.case.motion.vx) * float(run.time[-1]):.2f} m forward while it sinks "
            f"{float(run.depth[-1]):.2f} m. Over the linear range the force gives an effective C_alpha = "
            f"{_f(r.c_alpha)} +- {_f(r.c_unc)}; against Eq. 14 with Eq. 10's C_alpha the difference is "
            f"{_pct(r.eq10_mean)} (mean) and {_pct(r.eq10_lsq)} (least squares). "
            f"{excl} spray particles fell below half the water density and {left} flew over the end walls; "
            f"both left the simulation ({(excl + left) / max(int(run.summary.get('n_fluid', 1)), 1):.3%} of the "
            f"water).", "")
    if math.isfinite(r.eq10_lsq) and abs(r.eq10_lsq) > 0.1:
        sec.add(f"Reading: Eq. 14 makes the force a function of the normal speed V_n alone. The guided approach, "
                f"V_x0 / V_y0 = {float(run.case.motion.vx) / float(run.case.motion.vy):.0f}, is the furthest of "
                f"Table 2 from a vertical impact, and here our SPH departs most from it ({_pct(r.eq10_lsq)}); the "
                f"equivalence study shows the same trend with V_x0 / V_y0. A likely cause is the speed along the "
                f"plate, which Eq. 14 leaves out; the confinement of the tank, not measured for the inclined "
                f"runs in this mode, adds to it.", "")
    sec.add(*(f"![{p.stem}]({ctx.rel(p)})" for p in sec.figures), "")


# ------------------------------------------------------------------------------------------------ study 7
def _quantity(run: RunData | None) -> tuple[float, float]:
    """What the resolution study follows, with its uncertainty: C_alpha for a plate (effective C_alpha when
    it travels), the SPH slope over Eq. 8's for a wedge; NaN for a missing run."""
    if run is None:
        return math.nan, math.nan
    r = plate_result(run)
    if run.case.body.shape != "wedge":
        return r.c_alpha, r.c_unc
    if r.fit is None:
        return math.nan, math.nan
    ref = float(_wedge_theories(run, np.array([1.0]))["modified von Karman, Eq. 8"][0])
    return r.fit.slope / ref, r.fit.uncertainty / ref

def resolution(ctx: Context, sec: Section) -> None:
    m = ctx.mode
    lad = m.ladder
    cases: dict[str, Callable[[float], RunSpec]] = {
        "plate 15 deg, C_alpha": lambda h: plate_spec(15.0, ctx.mode, h),
        "plate 30 deg, C_alpha": lambda h: plate_spec(30.0, ctx.mode, h),
        "plate 45 deg, C_alpha": lambda h: plate_spec(45.0, ctx.mode, h),
        "wedge 30 deg, slope / Eq. 8": lambda h: wedge_spec(30.0, ctx.mode, h),
        "plate 30 deg at 55/10 m/s, effective C_alpha": lambda h: table2_spec(0, ctx.mode, h),
    }
    series, rows, csv_rows = {}, [], []
    for label, make in cases.items():
        q, e = [], []
        for h in lad:
            v, u = _quantity(ctx.data(make(h), sec))
            q.append(v)
            e.append(u)
        qa, ea = np.array(q), np.array(e)
        series[label] = (np.array(lad), qa, ea)
        ext, order = an.richardson(lad, qa) if len(lad) == 3 else (math.nan, math.nan)
        change = (qa[-1] - qa[-2]) / abs(qa[-1]) if len(lad) >= 2 and np.all(np.isfinite(qa[-2:])) else math.nan
        rows.append([label, *(f"{_f(v)} +- {_f(u)}" for v, u in zip(qa, ea, strict=True)), _pct(change),
                     _f(order, ".2f"), _f(ext)])
        key = label.split(",")[0].replace(" ", "_").replace("/", "_")
        sec.metrics[f"{key}_finest_change"] = change
        for h, v, u in zip(lad, qa, ea, strict=True):
            csv_rows.append((len(csv_rows), h, v, u))
    conf_rows = []
    for label, make, metric in (("wedge 30 deg, slope / Eq. 8", lambda big: wedge_spec(30.0, m, big=big), "wedge"),
                                ("plate 30 deg, C_alpha", lambda big: plate_spec(30.0, m, big=big), "plate")):
        vals = [_quantity(ctx.data(make(big), sec)) for big in (False, True)]
        change = vals[1][0] / vals[0][0] - 1.0 if all(math.isfinite(v[0]) for v in vals) else math.nan
        sec.metrics[f"confinement_{metric}"] = change
        conf_rows.append([label, *(f"{_f(v)} +- {_f(u)}" for v, u in vals), _pct(change)])
    mach_rows = []
    for label, spec, metric in (("wedge 30 deg, slope / Eq. 8", wedge_spec(30.0, m), "wedge"),
                                ("plate 30 deg, C_alpha", plate_spec(30.0, m), "plate")):
        vals = [_quantity(ctx.data(sp, sec)) for sp in (spec, c0_check_spec(spec))]
        change = vals[1][0] / vals[0][0] - 1.0 if all(math.isfinite(v[0]) for v in vals) else math.nan
        sec.metrics[f"c0x2_{metric}"] = change
        mach_rows.append([label, *(f"{_f(v)} +- {_f(u)}" for v, u in vals), _pct(change)])
    p = ctx.csv("resolution")
    write_csv(p, ["row [-]", "dx [m]", "value [-]", "uncertainty [-]"], csv_rows)
    sec.csvs.append(p)
    fig = resolution_figure(ctx.figure("resolution"), series, "C_alpha, or SPH slope / Eq. 8 slope")
    sec.figures.append(fig)
    sec.add(f"The quantities the report quotes, at particle spacings {', '.join(f'{h:g}' for h in lad)} m "
            f"(the same numerical set-up; the linear-range window starts later on coarse grids, where fewer "
            f"particles span the wetted face). 'change' is the relative change between the two finest "
            f"spacings; the order and the extrapolated value (Richardson) are given only where three "
            f"spacings converge monotonically.", "")
    sec.add(*_table(["quantity", *(f"dx = {h:g} m" for h in lad), "change, finest pair", "observed order",
                     "extrapolated"], rows))
    changes = [v for k, v in sec.metrics.items() if k.endswith("_finest_change") and math.isfinite(v)]
    if changes:
        worst = max(changes, key=abs)
        sec.metrics["largest_finest_change"] = worst
        sec.add(f"Halving dx from {lad[-2]:g} to {lad[-1]:g} m changes these quantities by at most "
                f"{_pct(worst)}; the studies above run at dx = {m.dx:g} m.", "")
    sec.add(f"![resolution]({ctx.rel(fig)})", "")
    here = (", ".join(m.domain) if m.domain else
            "the bundled tanks: 0.5 m of water, about 0.3 m of water beyond the body")
    sec.add(f"**Confinement.** The tank walls and the bottom hold the water in, and a confined flow loads the "
            f"body more (the displaced water must rise everywhere). Domain of the studies above: {here}; "
            f"larger domain: {', '.join(m.big_domain)}, both at dx = {m.dx:g} m:", "")
    sec.add(*_table(["quantity", "domain of the studies", "larger domain", "change"], conf_rows))
    sec.add(f"**Sound speed.** Weakly-compressible SPH sets c0 by a rule (here 10 x Wagner's spray-root speed); "
            f"twice that c0 halves every Mach number. Same domain and dx = {m.dx:g} m (this is the one check in "
            f"the report that changes a numerical parameter):", "")
    sec.add(*_table(["quantity", "c0 of the rule", "2 x c0", "change"], mach_rows))


STUDY_FUNCTIONS: dict[str, Callable[[Context, Section], None]] = {
    "added_mass": added_mass, "vertical": vertical, "calpha": calpha, "inclined": inclined,
    "equivalence": equivalence, "guided": guided, "resolution": resolution,
}


def required_runs(names: Sequence[str], mode: Mode) -> list[RunSpec]:
    """The distinct runs of the studies ``names``, in study order."""
    seen: dict[str, RunSpec] = {}
    for n in names:
        for s in runs_for(n, mode):
            seen.setdefault(s.dirname, s)
    return list(seen.values())
