"""Study 3, the paper's Table 1 and Eq. 10: C_alpha fitted at every angle, with its uncertainty budget and
the verdict against the paper."""

from __future__ import annotations

import math

import numpy as np

from ditchsim.io.csv import write_csv
from ditchsim.post import fits as an
from ditchsim.post.figures import calpha_figure
from ditchsim.reproduce import plan
from ditchsim.reproduce.c0_bias import SeededBias, seeded_bias
from ditchsim.reproduce.plan import plate_spec
from ditchsim.reproduce.studies.budget import Biases, Budget, measured_biases, verdict
from ditchsim.reproduce.studies.common import (
    EQ10,
    PAPER_C_ROUNDING,
    VERDICT_K,
    Context,
    PlateResult,
    Section,
    _f,
    _finite,
    _pct,
    _runs_of,
    _table,
    _upct,
    plate_result,
    quantity,
)
from ditchsim.theory.plate import C_ALPHA_TABLE, c_alpha_fit


def plate_biases(ctx: Context) -> tuple[float, Biases]:
    """(angle [deg], biases): the domain and sound-speed biases of C_alpha measured on each plate of
    ``plan.BIAS_ANGLES``, those of the plate whose biases are the larger (root sum of squares; the domain bias
    alone, with its standard error, where the budget's sound-speed term is the seeded one of
    :func:`rule_c0_bias` or the mode runs no sound-speed pair); the first unmeasured plate's if any plate's
    are unmeasured (a run missing, or no value fitted)."""
    bs = [(a, measured_biases(ctx, lambda big, a=a: plate_spec(a, ctx.mode, big=big))) for a in plan.BIAS_ANGLES]
    pair = needs_pair(ctx)
    unmeasured = [ab for ab in bs if not counted(ab[1], pair)]
    if unmeasured:
        return unmeasured[0]
    if not pair:
        return max(bs, key=lambda ab: math.hypot(ab[1].domain, ab[1].domain_se))
    return max(bs, key=lambda ab: math.hypot(ab[1].domain, ab[1].c0))


def needs_pair(ctx: Context) -> bool:
    """Whether the verdicts' budget counts the sound-speed pair's change: only where the mode runs the pair
    and no seeded measurement of the rule's bias applies (:func:`rule_c0_bias`)."""
    return ctx.mode.c0_pair and seeded_bias(ctx.mode.dx) is None


def counted(b: Biases, pair: bool) -> bool:
    """Whether every bias term the budget takes from ``b`` is measured, with its standard error: the domain
    bias, and the pair's change where the budget counts it (``pair``)."""
    return _finite(b.domain, b.domain_se) and (not pair or _finite(b.c0, b.c0_se))


def rule_c0_bias(ctx: Context, b: Biases) -> tuple[float, float, SeededBias | None]:
    """The sound-speed term of the verdicts' budget, (relative bias, its standard error, its measurement): the
    rule's bias measured with the noise averaged out (:func:`ditchsim.reproduce.c0_bias.seeded_bias` at the
    mode's spacing); the pair of runs' change ``b.c0`` only where none applies."""
    rule = seeded_bias(ctx.mode.dx)
    if rule is None:
        return b.c0, b.c0_se, None
    return rule.bias, rule.stderr, rule


def _rule_line(rule: SeededBias | None, pair: bool = True) -> str:
    if rule is None:
        return (" No measurement of the rule's bias with the noise averaged out is bundled "
                "(ditchsim/reproduce/c0_bias.json): the budget counts "
                + ("this pair's sound-speed change." if pair else "no sound-speed term, and no verdict is made."))
    return (f" The budget's sound-speed term is {'not this pair' + chr(39) + 's change but ' if pair else ''}the "
            f"rule's bias against the incompressible limit, measured on the seeds of validation/c0_seeds.py: "
            f"{rule.describe()}.")


def _bias_lines(ctx: Context, b: Biases, what: str, applied: str, rule: SeededBias | None, pair: bool) -> list[str]:
    """What the report says about the measured biases ``b`` of ``what`` (or why they are unmeasured), and the
    sound-speed term the budget counts (``rule``: :func:`rule_c0_bias`; ``pair``: :func:`needs_pair`)."""
    ran = ctx.mode.c0_pair
    if counted(b, pair):
        noise = [name for name, d, se in (("domain", b.domain, b.domain_se), ("sound-speed", b.c0, b.c0_se))
                 if b.resolved(d, se) == "no"]
        hidden = (f" The {' and the '.join(noise)} change{'s lie' if len(noise) > 1 else ' lies'} within "
                  f"{VERDICT_K:g} standard errors of zero: the runs' noise hides {'them' if len(noise) > 1 else 'it'}."
                  ) if noise else ""
        pair = (f"; in the sound-speed check (run `{b.runs[2].dirname}`: {b.c0_change}) {b.double_c0:.3f} "
                f"(sound-speed change {_upct(abs(b.c0))} +- {_upct(b.c0_se)})" if ran else
                "; this mode runs no sound-speed pair")
        return [f"Biases, measured on {what}: in the larger domain ({', '.join(b.runs[1].domain)}, run "
                f"`{b.runs[1].dirname}`) the value is {b.larger_domain:.3f} against {b.here:.3f} (domain bias "
                f"{_upct(abs(b.domain))} +- {_upct(b.domain_se)}){pair}. {applied}{hidden} The budget counts each "
                f"bias as sqrt(bias^2 + standard error^2).{_rule_line(rule, ran)}", ""]
    need = sorted({st for spec in b.missing for st in _runs_of(ctx.mode, spec)})
    how = f" (they are runs of `--only {','.join(need)}`)" if need else ""
    what = "domain and sound-speed biases are" if pair else "domain bias is"
    return [f"**The {what} not measured**: the runs "
            f"{', '.join(f'`{s.dirname}`' for s in b.missing)} are not complete{how}, so no verdict below can "
            f"be 'agrees' or 'disagrees'.", ""]


def analyse(ctx: Context, sec: Section) -> None:
    results: list[PlateResult] = []
    for a in ctx.mode.angles:
        run = ctx.data(plate_spec(a, ctx.mode), sec)
        if run is not None:
            results.append(plate_result(run))
    if not results:
        return
    res_unc = _resolution_uncertainty(ctx)
    a_bias, bias = plate_biases(ctx)
    c0_rel, c0_se, rule = rule_c0_bias(ctx, bias)
    pair = ctx.mode.c0_pair and rule is None  # needs_pair, from the measurement just read
    alpha = np.array([float(r.run.case.body.alpha_deg) for r in results])
    c = np.array([r.c_alpha for r in results])
    se = np.array([r.c_unc for r in results])
    res = np.array([res_unc.get(float(a), math.nan) for a in alpha])
    # the log fit is weighted by what differs from angle to angle; the biases, measured at one angle, scale
    # every angle alike
    w = np.hypot(se, np.nan_to_num(res, nan=0.0))
    a_fit, b_fit = an.fit_log_law(alpha, c, w)
    rows, brows, csv_rows, bars = [], [], [], []
    for r, a, ci, sei, resi in zip(results, alpha, c, se, res, strict=True):
        paper = C_ALPHA_TABLE.get(round(float(a), 6), math.nan)
        eq10 = float(c_alpha_fit(a))
        ref = paper if _finite(paper) else eq10
        diff = ci - ref
        bud = Budget(float(ci), float(sei), float(resi), PAPER_C_ROUNDING, bias.domain, c0_rel, bias.domain_se,
                     c0_se)
        v = verdict(diff, bud) if _finite(ci) else r.reason
        key = f"c_alpha_{a:g}"
        sec.verdicts[key] = v
        rows.append([f"{a:g}", f"{_f(ci)} +- {_f(sei)}", _f(paper), _f(eq10), _pct(diff / ref), v,
                     f"{r.window[0]:.3f}-{r.window[1]:.3f}", _f(r.fit.rms_rel if r.fit else math.nan, ".2f"),
                     _f(r.c_spread)])
        brows.append([f"{a:g}", _f(sei, ".4f"), _f(resi, ".4f") if _finite(resi) else "not in the ladder",
                      _f(bud.rounding, ".4f"), _f(bud.domain, ".4f"), _f(bud.c0, ".4f"), _f(bud.combined, ".4f"),
                      _f(abs(diff), ".4f"),
                      _f(abs(diff) / bud.combined, ".2f") if _finite(bud.combined) and bud.combined > 0 else "n/a",
                      v, _upct(VERDICT_K * bud.combined / ref) if _finite(bud.combined) else "n/a"])
        csv_rows.append((a, ci, sei, r.c_spread, resi, bud.rounding, bud.domain, bud.c0, bud.combined, paper, eq10,
                         *r.window))
        bars.append(bud.combined if _finite(bud.combined) else math.hypot(sei, 0.0 if not _finite(resi) else resi))
        sec.metrics.update({key: float(ci), f"{key}_stderr": float(sei), f"{key}_spread": float(r.c_spread),
                            f"{key}_resolution": float(resi), f"{key}_budget": bud.combined,
                            f"{key}_diff": float(diff)})
    sec.metrics.update(log_a=a_fit, log_b=b_fit, domain_bias=bias.domain, c0_bias=bias.c0,
                       domain_bias_stderr=bias.domain_se, c0_bias_stderr=bias.c0_se, rule_c0_bias=c0_rel,
                       rule_c0_bias_stderr=c0_se, rule_c0_dx=rule.dx if rule is not None else math.nan)
    if _finite(bias.larger_domain):
        sec.metrics[f"c_alpha_{a_bias:g}_larger_domain"] = bias.larger_domain
    p = ctx.csv("calpha")
    write_csv(p, ["alpha [deg]", "C_alpha SPH [-]", "standard error [-]", "half-window spread [-]",
                  "resolution change [-]", "paper rounding [-]", "domain bias [-]", "sound-speed bias [-]",
                  "combined uncertainty [-]", "C_alpha paper Table 1 [-]", "C_alpha Eq. 10 [-]",
                  "window start [m]", "window end [m]"], csv_rows)
    sec.csvs.append(p)
    measured = "combined uncertainty" if counted(bias, pair) else "standard error and resolution change"
    fig = calpha_figure(ctx.figure("table1_calpha"), alpha, c, np.array(bars), C_ALPHA_TABLE, EQ10, (a_fit, b_fit),
                        f"ours: SPH, dx = {ctx.mode.dx:g} m (error bars: {measured})")
    sec.figures.append(fig)
    sec.add("C_alpha is the least-squares slope of F = k y over the linear range of each vertical entry, "
            "divided by (pi/2)^2 rho V^2 cot^2(alpha) (Eq. 11); +- is the slope's standard error (from the "
            "residuals' long-run variance, an AR(4) fit: the noise is correlated from row to row, and "
            "oscillates). 'half-window spread' is half the difference between the slopes fitted on "
            "the two halves of the window, a measure of how linear the force is: it is printed, and it is not "
            "part of the verdict.", "")
    sec.add(*_table(["alpha [deg]", "C_alpha, our SPH", "paper, Table 1", "paper, Eq. 10",
                     "ours vs paper", "verdict", "fit window [m]", "rms residual / F", "half-window spread"], rows))
    angles = " and ".join(f"{a:g}" for a in plan.BIAS_ANGLES)
    sec.add(*_bias_lines(ctx, bias, f"the {a_bias:g} deg plate",
                         f"Measured at {angles} deg, the larger of them are applied to every "
                         f"angle's budget.", rule, pair))
    no_ladder = [f"{a:g}" for a, ri in zip(alpha, res, strict=True) if not _finite(ri)]
    sec.add(f"The verdict compares ours with the paper's Table 1 value (Eq. 10 where Table 1 has no such "
            f"angle): 'agrees' when the difference is at most {VERDICT_K:g} x the combined uncertainty, the root "
            f"sum of squares of the standard error, the change to the other spacing of the resolution ladder, "
            f"the paper's rounding (its values are multiples of 0.5/20: +-{PAPER_C_ROUNDING}) and the domain and "
            f"sound-speed biases above, each as sqrt(bias^2 + its standard error^2) times |C_alpha|."
            + (f" The ladder has no runs at {', '.join(no_ladder)} deg: their budgets lack the resolution term."
               if no_ladder else ""), "")
    sec.add(*_table(["alpha [deg]", "standard error", "resolution", "paper's rounding", "domain bias",
                     "sound-speed bias", "combined", "|ours - paper|", "|ours - paper| / combined", "verdict",
                     "'disagrees' beyond"], brows))
    sec.add(f"'disagrees' beyond: the smallest difference from the paper that the budget would call a "
            f"disagreement ({VERDICT_K:g} x the combined uncertainty, over the paper's value): the verdict cannot "
            f"tell apart values closer than that.", "")
    sec.add(f"Our log fit of the same form as Eq. 10, weighted by 1 / (standard error^2 + resolution change^2): "
            f"**C_alpha = {_f(a_fit, '.4f')} {b_fit:+.4f} ln(alpha)** against the paper's {EQ10[0]} - "
            f"{-EQ10[1]} ln(alpha). The paper fitted Eq. 10 to {', '.join(f'{k:g}' for k in C_ALPHA_TABLE)} deg: "
            f"at the other angles its value is an extrapolation.", "")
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
    for a in sorted({*ctx.mode.angles, *plan.BIAS_ANGLES}):
        cs = [quantity(ctx.optional(plate_spec(a, ctx.mode, h)))[0] for h in (dx, other)]
        if _finite(*cs):
            out[a] = abs(cs[0] - cs[1])
    return out



