"""Study 9: C_3D measured instead of assumed (Eqs 18-20 multiply the 2D load by C_3D ~ 3/4, which the paper
took from its 3D SPH of a rigid flaperon, Figs 15-16).

The 30 deg plate of the bundled ``plate30`` enters at 10 m/s with spans of 0.5, 1, 2 and 4 chords, each as
half a plate against a free-slip symmetry plane at mid-span (:data:`ditchsim.reproduce.plan.C3D_ASPECTS`),
beside the 2D plate at the same dx; the same plates also enter at the inclined 55 / 20 m/s of Fig. 11
(``plate30_inclined``: the square one in quick mode, all four in full mode), and in full mode the rigid
flaperon of ``flaperon3d_guided`` (chord 1.2 m, span 2 m, a half model) is guided at 68.42 / 10.16 m/s
beside its section in 2D, a polygon of the same outline (Figs 15-16: force against depth, against Eq. 14 x
span, and the pressure on its lower skin). C_3D = F_3D / (F_2D per
metre x span):

* against depth: both forces averaged over the same depth bins (the acoustic ringing of the 2D and 3D runs
  differs; the bins average it out of the ratio);
* over the linear range (2 cm to the end): the ratio of the mean forces, mean F_3D / mean (F_2D x span) at the
  same depths, one number per body (the table's ``C_3D [-]``). Not a least-squares slope of F_3D on
  F_2D x span: the 2D run's own ringing would bias that low (regression dilution, by 1 / (1 + (rms / mean)^2)
  of the 2D force; 10-15 % for the guided flaperon, whose force rings by 30-40 %);
* against the aspect ratio of the wetted footprint, span / L_w with Wagner's wetted length L_w = (pi/2) y /
  sin(alpha) (:func:`ditchsim.theory.end_effect.wetted_length`), beside 3D added-mass theory: the rectangle of
  DNV-RP-C205 Table A-2 and Lamb's ellipse (:mod:`ditchsim.theory.end_effect`), and the paper's 3/4.

The prose states only what the printed numbers show.
"""

from __future__ import annotations

import math

import numpy as np

from ditchsim.io.csv import write_csv
from ditchsim.post.figures import _plt
from ditchsim.reproduce.plan import C3D_DEPTH, c3d_flaperon_specs, c3d_plate_specs
from ditchsim.reproduce.studies.common import Context, Section, _f, _table
from ditchsim.theory.end_effect import c3d_ellipse, c3d_rectangle, wetted_length

PAPER_C3D = 0.75  # Eq. 20's free flaperon
FIT_FROM = 0.02  # m: the linear range starts past the first contact's transient
N_BINS = 6


def _bins() -> np.ndarray:
    return np.linspace(FIT_FROM * 0.5, C3D_DEPTH, N_BINS + 1)


def _binned(depth: np.ndarray, force: np.ndarray, edges: np.ndarray) -> np.ndarray:
    out = np.full(len(edges) - 1, np.nan)
    for k, (a, b) in enumerate(zip(edges, edges[1:], strict=False)):
        m = (depth > a) & (depth <= b)
        if np.any(m):
            out[k] = float(np.mean(force[m]))
    return out


def c3d_of(depth3: np.ndarray, force3: np.ndarray, span: float, depth2: np.ndarray, force2: np.ndarray,
           edges: np.ndarray | None = None):
    """(bin centres [m], C_3D per bin, C_3D over the linear range) of a 3D body's whole force ``force3`` [N]
    against the 2D force per metre ``force2`` [N/m] at the same dx (module docstring), on the depth bins
    ``edges`` (default: the plates', :data:`N_BINS` from FIT_FROM / 2 to C3D_DEPTH)."""
    edges = _bins() if edges is None else edges
    centres = 0.5 * (edges[1:] + edges[:-1])
    per_bin = _binned(depth3, force3, edges) / (_binned(depth2, force2, edges) * span)
    sel = depth3 >= FIT_FROM
    f2 = np.interp(depth3[sel], depth2, force2) * span
    linear = float(np.sum(force3[sel]) / np.sum(f2)) if np.any(sel) else math.nan
    return centres, per_bin, linear


def analyse(ctx: Context, sec: Section) -> None:
    _plates(ctx, sec, c3d_plate_specs(ctx.mode), inclined=False)
    inclined = c3d_plate_specs(ctx.mode, inclined=True)
    if inclined:
        _plates(ctx, sec, inclined, inclined=True)
    else:
        sec.add(f"The plates at the inclined 55 / 20 m/s of Fig. 11 run in full mode only (not in {ctx.mode.name} "
                f"mode).", "")
    flaperon = c3d_flaperon_specs(ctx.mode)
    if flaperon:
        _flaperon(ctx, sec, *flaperon)
    else:
        sec.add(f"The rigid 3D flaperon in the guided ditching (Figs 15-16) runs in full mode only (not in "
                f"{ctx.mode.name} mode): at dx = 0.04 m its force rings by more than its mean.", "")


def _plates(ctx: Context, sec: Section, specs, inclined: bool) -> None:
    """C_3D of the plates ``specs`` (the 2D reference first, then the 3D half plates; each labelled by its own
    span / chord)."""
    from ditchsim.sph.layout import plan_layout

    ref = ctx.data(specs[0], sec)
    if ref is None:
        return
    alpha = ref.alpha
    m = ref.case.motion
    entry = f"{float(m.vx):g} / {float(m.vy):g} m/s" if inclined else f"{float(m.vy):g} m/s"
    tag = "_inclined" if inclined else ""
    rows, curves = [], []
    chord = float(ref.case.body.length)
    for spec in specs[1:]:
        run = ctx.data(spec, sec)
        if run is None:
            continue
        lay = plan_layout(run.case)
        halves = 2.0 if lay.z_symmetry[0] else 1.0  # a half model against the mid-span plane
        span = halves * lay.body_span
        # the planform asked for (body.span; the layout's span is whole spacings), of the run itself: a mode
        # may run some of C3D_ASPECTS only
        ar = round(halves * float(run.case.body.span) / chord, 6)
        d, c, lin = c3d_of(run.depth, halves * run.fy, span, ref.depth, ref.fy)
        fp = span / wetted_length(d, alpha)
        curves.append((ar, span, d, c, fp))
        lw = wetted_length(np.array([FIT_FROM, C3D_DEPTH]), alpha)
        rows.append((ar, span, lin, span / lw[1], span / lw[0], int(run.summary.get("particles", 0)),
                     int(run.summary.get("steps", 0))))
    if not rows:
        return
    table = ctx.csv(f"c3d_table{tag}")
    write_csv(table, ["aspect ratio [-]", "span [m]", "C_3D [-]", "footprint aspect ratio at the end [-]",
                      "footprint aspect ratio at 2 cm [-]", "particles [-]", "steps [-]"], rows)
    long = ctx.csv(f"c3d_curves{tag}")
    write_csv(long, ["aspect ratio [-]", "depth [m]", "footprint aspect ratio [-]", "C_3D [-]",
                     "C_3D rectangle (DNV-RP-C205) [-]", "C_3D ellipse (Lamb) [-]"],
              [(ar, float(dd), float(ff), float(cc), float(c3d_rectangle(ff)), float(c3d_ellipse(ff)))
               for ar, _, d, c, fp in curves for dd, cc, ff in zip(d, c, fp, strict=True)])
    sec.csvs += [table, long]
    what = f"The 30 deg plate at {entry}"
    sec.figures += [_depth_figure(ctx, curves, what, tag), _aspect_figure(ctx, curves, what, tag)]
    sec.add(f"{what}, chord {float(ref.case.body.length):g} m, dx = {ref.dx:g} m (3D and 2D alike), half plates "
            f"against a symmetry plane at mid-span; C_3D = F_3D / (F_2D per metre x span), over "
            f"{FIT_FROM * 100:g}-{C3D_DEPTH * 100:g} cm of depth:", "")
    theory = [(float(c3d_rectangle(r[3])), float(c3d_rectangle(r[4]))) for r in rows]
    sec.add(*_table(["span / chord", "span [m]", "C_3D (SPH)", "footprint span / L_w", "rectangle theory",
                     "paper"],
                    [(f"{r[0]:g}", f"{r[1]:g}", _f(r[2]), f"{r[3]:.2f} to {r[4]:.2f}",
                      f"{t[0]:.3f} to {t[1]:.3f}", f"{PAPER_C3D:g}") for r, t in zip(rows, theory, strict=True)]))
    suffix = f" at {entry}" if inclined else ""
    for r in rows:
        sec.metrics[f"C_3D span/chord {r[0]:g}{suffix}"] = r[2]
    lo = min(rows, key=lambda r: r[2])
    hi = max(rows, key=lambda r: r[2])
    sec.add((f"C_3D runs from {_f(lo[2])} (span / chord {lo[0]:g}) to {_f(hi[2])} (span / chord {hi[0]:g}). "
             if len(rows) > 1 else f"C_3D is {_f(lo[2])} (span / chord {lo[0]:g}). ") + _paper_words(rows), "")
    spread = _overlap_spread(curves)
    ratio = np.concatenate([c / c3d_rectangle(fp) for _, _, _, c, fp in curves])
    ratio = ratio[np.isfinite(ratio)]
    if spread is not None:
        sec.metrics[f"C_3D spread between plates at equal footprint aspect ratio{suffix}"] = spread
        sec.add(f"Against the wetted footprint's aspect ratio, the plates' curves differ by at most {spread:.3f} in "
                f"C_3D where their ranges overlap (interpolated in log aspect ratio).")
    if ratio.size:
        sec.add(f"SPH over rectangle theory at the same footprint aspect ratio: {ratio.min():.3f} to "
                f"{ratio.max():.3f}.", "")
    sec.add("Rectangle theory is DNV-RP-C205 (2010) Table A-2 at the footprint's aspect ratio over the same range "
            "of depth (the wetted length grows with depth, so the footprint's aspect ratio falls); the ellipse is "
            "Lamb's disk (1932, art. 373). Both are in the figures and in "
            f"`c3d_curves{tag}.csv`." + (" L_w is Wagner's wetted length of the vertical entry at the same depth "
                                         "(the equivalence of Eqs 12-13)." if inclined else ""), "")


def _flaperon(ctx: Context, sec: Section, spec2, spec3) -> None:
    """The rigid flaperon in 3D (a half model) against its section in 2D and Eq. 14 (analogue of Figs 15-16)."""
    from ditchsim.coupling.strip import flaperon_parts
    from ditchsim.sph.layout import plan_layout
    from ditchsim.theory.plate import c_alpha_fit, force_inclined

    ref, run = ctx.data(spec2, sec), ctx.data(spec3, sec)
    if ref is None or run is None:
        return
    case = run.case
    lay = plan_layout(case)
    halves = 2.0 if any(lay.z_symmetry) else 1.0
    span = halves * lay.body_span
    alpha = math.radians(float(case.body.alpha_deg))
    m = case.motion
    vx, vy = float(m.vx), float(m.vy)
    end = float(case.run.until_depth)
    edges = np.linspace(0.5 * FIT_FROM, end, N_BINS + 1)
    centres, per_bin, lin = c3d_of(run.depth, halves * run.fy, span, ref.depth, ref.fy, edges)
    f3 = _binned(run.depth, halves * run.fy, edges)
    f2 = _binned(ref.depth, ref.fy, edges) * span
    eq14 = force_inclined(centres, vx, vy, alpha, rho=float(case.water.density), span=span)
    table = ctx.csv("c3d_flaperon")
    write_csv(table, ["depth [m]", "F_3D [N]", "F_2D x span [N]", "Eq. 14 x span [N]", "C_3D [-]",
                      "F_3D / Eq. 14 x span [-]"],
              [(float(a), float(b), float(c), float(d), float(e), float(b / d))
               for a, b, c, d, e in zip(centres, f3, f2, eq14, per_bin, strict=True)])
    sec.csvs.append(table)
    sec.metrics["C_3D flaperon, guided"] = lin
    sel = run.depth >= FIT_FROM
    th = force_inclined(run.depth[sel], vx, vy, alpha, rho=float(case.water.density), span=span)
    to_eq14 = float(np.dot(halves * run.fy[sel], th) / np.dot(th, th)) if np.any(sel) else math.nan
    sec.metrics["F_3D flaperon / Eq. 14 x span"] = to_eq14
    lw = wetted_length(np.array([FIT_FROM, end]), alpha)
    sec.add(f"**The rigid flaperon (Figs 15-16).** The bundled `{spec3.case}`: the representative section "
            f"(chord {flaperon_parts(case, mesh_rule=False)[0].chord:g} m, at {case.body.alpha_deg:g} deg) over a "
            f"span of {span:g} m, as a half model against a symmetry plane, "
            f"guided at {vx:g} m/s forward and {vy:g} m/s down, dx = {run.dx:g} m "
            f"({int(run.summary.get('particles', 0)):,} particles, {int(run.summary.get('steps', 0)):,} steps); "
            f"beside the same outline in 2D (a polygon, the same tank section and dx). Over "
            f"{FIT_FROM * 100:g}-{end * 100:g} cm, where the footprint's span / L_w falls from {span / lw[0]:.1f} "
            f"to {span / lw[1]:.1f}:", "")
    sec.add(*_table(["depth [cm]", "F_3D [kN]", "F_2D x span [kN]", "Eq. 14 x span [kN]", "C_3D (SPH)"],
                    [(f"{100 * a:.1f}", _f(b / 1e3, ".0f"), _f(c / 1e3, ".0f"), _f(d / 1e3, ".0f"), _f(e))
                     for a, b, c, d, e in zip(centres, f3, f2, eq14, per_bin, strict=True)]))
    past = per_bin[np.isfinite(per_bin) & (centres >= FIT_FROM)]
    spread = float(np.std(past, ddof=1)) if past.size > 1 else math.nan
    sec.metrics["C_3D flaperon, standard deviation of the bins"] = spread
    sec.add(f"C_3D of the flaperon over the linear range: {_f(lin)} (the paper's Eq. 20: {PAPER_C3D:g}); the "
            f"{past.size} bins past {FIT_FROM * 100:g} cm scatter about it by {_f(spread)} (standard deviation: the "
            f"force's ringing, which the 2D and 3D runs share only in part; standard error of their mean "
            f"{_f(spread / math.sqrt(past.size) if past.size > 1 else math.nan)}); its "
            f"whole 3D force is {_f(to_eq14)} of Eq. 14 x span (C_alpha of Eq. 10: "
            f"{float(c_alpha_fit(math.degrees(alpha))):.3f}).", "")
    sec.figures.append(_flaperon_force_figure(ctx, run, ref, halves, span, lin, edges, f3, f2))
    snap = _footprint_figure(ctx, run, alpha)
    if snap is not None:
        sec.figures.append(snap)


def _flaperon_force_figure(ctx: Context, run, ref, halves: float, span: float, c3d: float, edges, f3, f2):
    from ditchsim.io.atomic import save_figure
    from ditchsim.theory.plate import force_inclined

    case = run.case
    alpha = math.radians(float(case.body.alpha_deg))
    m = case.motion
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    ax.plot(100 * run.depth, halves * run.fy / 1e3, "-", color="C0", lw=0.4, alpha=0.35)
    ax.plot(100 * ref.depth, ref.fy * span / 1e3, "-", color="C1", lw=0.4, alpha=0.35)
    c = 0.5 * (edges[1:] + edges[:-1])
    ax.plot(100 * c, f3 / 1e3, "o-", color="C0", ms=4, label=f"3D SPH, whole flaperon ({span:g} m), bin means")
    ax.plot(100 * c, f2 / 1e3, "s-", color="C1", ms=4, label="2D SPH x span, bin means")
    y = np.linspace(0.0, float(np.max(run.depth)), 50)
    eq = force_inclined(y, float(m.vx), float(m.vy), alpha, rho=float(case.water.density), span=span)
    ax.plot(100 * y, eq / 1e3, "k-", lw=1.2, label="Eq. 14 x span")
    ax.plot(100 * y, PAPER_C3D * eq / 1e3, "k--", lw=1.0, label=f"Eq. 14 x span x {PAPER_C3D:g} (paper's C_3D)")
    if math.isfinite(c3d):
        ax.plot(100 * y, c3d * eq / 1e3, "C0:", lw=1.2, label=f"Eq. 14 x span x {c3d:.3f} (this C_3D)")
    ax.set_xlabel("immersion depth of the trailing edge [cm]")
    ax.set_ylabel("vertical force Fy [kN]")
    ax.set_title(f"Rigid flaperon, guided {float(m.vx):g} / {float(m.vy):g} m/s: 3D against 2D (Fig. 16 analogue)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, ctx.figure("c3d_flaperon_force"))


def _footprint_figure(ctx: Context, run, alpha: float):
    """The pressure on the flaperon's lower skin at the last snapshot, over chord and span (Fig. 15 analogue);
    None without a snapshot."""
    from ditchsim.io.atomic import save_figure
    from ditchsim.io.vtu import read_pvd, read_vtu

    snaps = read_pvd(run.path / "snapshots" / "particles.pvd") if (run.path / "snapshots").is_dir() else []
    if not snaps:
        return None
    t, path = snaps[-1]
    mesh = read_vtu(path)
    kind = np.asarray(mesh.point_data["kind"]).astype(int)
    pts = np.asarray(mesh.points)[kind == 2]
    p = np.asarray(mesh.point_data["pressure"])[kind == 2]
    lowest = pts[np.argmin(pts[:, 1])]
    rel = pts - lowest
    s = rel[:, 0] * math.cos(alpha) + rel[:, 1] * math.sin(alpha)  # along the chord from the trailing edge
    n = -rel[:, 0] * math.sin(alpha) + rel[:, 1] * math.cos(alpha)  # above the lower skin's line
    skin = n < 1.5 * run.dx  # the layer next to the wetted face
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    sc = ax.scatter(s[skin], pts[skin, 2], c=p[skin] / 1e6, s=6, cmap="viridis", vmin=0.0)
    fig.colorbar(sc, ax=ax, label="pressure [MPa]")
    ax.set_xlabel("distance along the chord from the trailing edge [m]")
    ax.set_ylabel("z: from the mid-span plane [m]")
    ax.set_aspect("equal")
    depth = float(np.interp(t, run.time, run.depth))
    ax.set_title(f"Pressure on the lower skin at {100 * depth:.1f} cm depth (t = {1e3 * t:.2f} ms; Fig. 15 analogue)",
                 fontsize=10)
    return save_figure(fig, ctx.figure("c3d_flaperon_footprint"))


def _overlap_spread(curves) -> float | None:
    """The largest difference in C_3D between two plates' curves at equal footprint aspect ratio, where their
    ranges overlap (each curve interpolated in log aspect ratio); None without an overlap."""
    worst = None
    for i, a in enumerate(curves):
        for b in curves[i + 1:]:
            ka, kb = np.isfinite(a[3]), np.isfinite(b[3])
            la, lb = np.log(a[4][ka]), np.log(b[4][kb])
            ca, cb = a[3][ka], b[3][kb]
            if la.size < 2 or lb.size < 2:
                continue
            lo, hi = max(la.min(), lb.min()), min(la.max(), lb.max())
            pts = np.concatenate([la[(la >= lo) & (la <= hi)], lb[(lb >= lo) & (lb <= hi)]])
            if pts.size == 0:
                continue
            oa, ob = np.argsort(la), np.argsort(lb)
            d = np.abs(np.interp(pts, la[oa], ca[oa]) - np.interp(pts, lb[ob], cb[ob]))
            worst = max(worst or 0.0, float(d.max()))
    return worst


def _paper_words(rows) -> str:
    near = [f"{r[0]:g}" for r in rows if abs(r[2] - PAPER_C3D) <= 0.05]
    if near:
        return (f"Within 0.05 of the paper's {PAPER_C3D:g}: span / chord {', '.join(near)}. The paper's value "
                f"holds for those planforms at these depths.")
    return f"No plate here comes within 0.05 of the paper's {PAPER_C3D:g}."


def _depth_figure(ctx: Context, curves, what: str, tag: str):
    from ditchsim.io.atomic import save_figure

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    for ar, span, d, c, _ in curves:
        ax.plot(d * 100, c, "o-", ms=3, lw=1.2, label=f"SPH, span / chord {ar:g} ({span:g} m)")
    ax.axhline(PAPER_C3D, color="k", ls="--", lw=1.0, label="paper, C_3D = 3/4")
    ax.axhline(1.0, color="0.6", ls=":", lw=1.0)
    ax.set_xlabel("immersion depth of the trailing edge [cm]")
    ax.set_ylabel("C_3D = F_3D / (F_2D x span)")
    ax.set_title(f"End effect: {what}, 3D SPH over 2D SPH", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, ctx.figure(f"c3d_depth{tag}"))


def _aspect_figure(ctx: Context, curves, what: str, tag: str):
    from ditchsim.io.atomic import save_figure

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    for ar, _, _, c, fp in curves:
        ax.plot(fp, c, "o-", ms=3, lw=1.2, label=f"SPH, span / chord {ar:g}")
    grid = np.geomspace(0.3, 30.0, 200)
    ax.plot(grid, c3d_rectangle(grid), "k-", lw=1.2, label="rectangle, DNV-RP-C205 Table A-2")
    ax.plot(grid, c3d_ellipse(grid), "k-.", lw=1.0, label="ellipse, Lamb (1932) art. 373")
    ax.axhline(PAPER_C3D, color="k", ls="--", lw=1.0, label="paper, 3/4")
    ax.set_xscale("log")
    ax.set_xlabel("aspect ratio of the wetted footprint, span / L_w  (L_w = (pi/2) y / sin alpha)")
    ax.set_ylabel("C_3D")
    ax.set_title(f"C_3D against the wetted footprint's aspect ratio: {what}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return save_figure(fig, ctx.figure(f"c3d_aspect{tag}"))
