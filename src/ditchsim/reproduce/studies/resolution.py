"""Study 7: the quantities the report quotes under refinement, the confinement check whose bias the verdicts'
budgets count, and (where the mode runs it) the sound-speed pair."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ditchsim.io.csv import write_csv
from ditchsim.post import fits as an
from ditchsim.post.figures import resolution_figure
from ditchsim.reproduce import plan
from ditchsim.reproduce.data import RunData
from ditchsim.reproduce.plan import (
    LADDER_CASES,
    ladder_keys,
    plate_spec,
    table2_spec,
    wedge_spec,
)
from ditchsim.reproduce.studies.budget import Biases, measured_biases, paired_change_se, ratio_change
from ditchsim.reproduce.studies.calpha import counted, needs_pair, plate_biases, rule_c0_bias
from ditchsim.reproduce.studies.common import (
    VERDICT_K,
    Context,
    Section,
    _f,
    _finite,
    _pct,
    _table,
    _upct,
    quantity,
)


def _pm_pct(change: float, se: float) -> str:
    """A signed relative change +- its standard error, in per cent."""
    return f"{_pct(change)} +- {_upct(se)}" if _finite(change, se) else _pct(change)


def _domain_text(run: RunData | None, fallback: Sequence[str]) -> str:
    """The domain of ``run`` as its case sets it (the overrides ``fallback`` when the run is missing)."""
    if run is None:
        return ", ".join(fallback) if fallback else "n/a"
    d = run.domain
    return (f"water.depth = {d.water_depth:g} m, tank.clearance = {d.clearance} ({d.behind:.2f} m of water "
            f"behind the body, {d.ahead:.2f} m ahead of its end position)")


def analyse(ctx: Context, sec: Section) -> None:
    m = ctx.mode
    lad = m.ladder
    series, rows, csv_rows = {}, [], []
    for key, (label, make) in LADDER_CASES.items():
        q, e = [], []
        for h in lad:
            if key not in ladder_keys(m, h):
                q.append(math.nan)
                e.append(math.nan)
                continue
            v, u = quantity(ctx.data(make(m, h), sec))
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
        sec.metrics[f"{key}_order"] = order
        sec.metrics[f"{key}_extrapolated"] = ext
        for h, v, u in zip(lad, qa, ea, strict=True):
            csv_rows.append((len(csv_rows), h, v, u))
    checks = (("wedge 30 deg, slope / Eq. 8", measured_biases(ctx, lambda big: wedge_spec(30.0, m, big=big)), "wedge"),
              *((f"plate {a:g} deg, C_alpha", measured_biases(ctx, lambda big, a=a: plate_spec(a, m, big=big)),
                 f"plate{a:g}") for a in plan.BIAS_ANGLES))
    conf_rows, mach_rows = [], []
    for label, b, metric in checks:
        for sp in b.missing:
            ctx.data(sp, sec)  # records why it is missing
        sec.metrics[f"confinement_{metric}"] = b.domain
        sec.metrics[f"c0x2_{metric}"] = b.c0
        sec.metrics[f"confinement_{metric}_stderr"] = b.domain_se
        sec.metrics[f"c0x2_{metric}_stderr"] = b.c0_se
        conf_rows.append([label, _f(b.here), _f(b.larger_domain), _pm_pct(b.domain, b.domain_se),
                          b.resolved(b.domain, b.domain_se)])
        mach_rows.append([label, _f(b.c0_here, ".0f"), _f(b.c0_check, ".0f"), _f(b.here), _f(b.double_c0),
                          _pm_pct(b.c0, b.c0_se), b.resolved(b.c0, b.c0_se)])
    travel = [ctx.optional(table2_spec(1, m, big=big)) for big in (False, True)]
    tq = [quantity(r)[0] for r in travel]
    t_change = ratio_change(*tq)
    t_se = paired_change_se(*travel)
    sec.metrics["confinement_plate30_vx55_vy20"] = t_change
    sec.metrics["confinement_plate30_vx55_vy20_stderr"] = t_se
    conf_rows.append(["plate 30 deg at 55/20 m/s, effective C_alpha", _f(tq[0]), _f(tq[1]), _pm_pct(t_change, t_se),
                      Biases.resolved(t_change, t_se)])
    for big, r in zip((False, True), travel, strict=True):
        if r is None:
            ctx.data(table2_spec(1, m, big=big), sec)  # records why it is missing
    p = ctx.csv("resolution")
    write_csv(p, ["row [-]", "dx [m]", "value [-]", "standard error [-]"], csv_rows)
    sec.csvs.append(p)
    fig = resolution_figure(ctx.figure("resolution"), series, "C_alpha, or SPH slope / Eq. 8 slope")
    sec.figures.append(fig)
    sec.add(f"The quantities the report quotes, at particle spacings {', '.join(f'{h:g}' for h in lad)} m "
            f"(+- the standard error of the fit). The fit window starts where Wagner's wetted length spans "
            f"{an.MIN_WETTED_DX:g} dx, so later on coarser grids. 'change' is the relative change between the "
            f"two finest spacings; the order and the extrapolated value (Richardson) are given only where "
            f"three spacings converge monotonically.", "")
    sec.add(*_table(["quantity", *(f"dx = {h:g} m" for h in lad), "change, finest pair", "observed order",
                     "extrapolated"], rows))
    changes = [v for k, v in sec.metrics.items() if k.endswith("_finest_change") and _finite(v)]
    if changes:
        worst = max(changes, key=abs)
        n_all = sum(k.endswith("_finest_change") for k in sec.metrics)
        sec.metrics["largest_finest_change"] = worst
        of = "" if len(changes) == n_all else f" (the {len(changes)} of {n_all} with both runs)"
        sec.add(f"Halving dx from {lad[-2]:g} to {lad[-1]:g} m changes these quantities{of} by at most "
                f"{_upct(abs(worst))}; the studies above run at dx = {m.dx:g} m.", "")
    sec.add(f"![resolution]({ctx.rel(fig)})", "")
    a_b, bias = plate_biases(ctx)
    here_spec, big_spec = plate_spec(a_b, m), plate_spec(a_b, m, big=True)
    plate_here, plate_big = ctx.optional(here_spec), ctx.optional(big_spec)
    shallow = (f" The vertical entries below {m.shallow_below:g} deg run in {', '.join(m.shallow_domain)} and "
               f"check it in {', '.join(m.shallow_big_domain)}; the others in {', '.join(m.domain)} and "
               f"{', '.join(m.big_domain)}." if m.shallow_below > 0.0 else "")
    sec.add(f"**Confinement.** The same bodies in a larger domain, both at dx = {m.dx:g} m. Domain of the "
            f"studies above: {_domain_text(plate_here, here_spec.domain)}; larger domain: "
            f"{_domain_text(plate_big, big_spec.domain)} (for the {a_b:g} deg plate).{shallow}", "")
    sec.add("'change' +- its standard error, from the difference of the two runs' forces (noise they share "
            "cancels, noise they do not adds up); 'resolved': "
            f"the change exceeds {VERDICT_K:g} standard errors.", "")
    sec.add(*_table(["quantity", "domain of the studies", "larger domain", "change", "resolved"], conf_rows))
    if m.c0_pair:
        sec.add(f"**Sound speed.** The same bodies in the same domain at dx = {m.dx:g} m in the sound-speed check "
                f"({a_b:g} deg plate: {bias.c0_change}; the c0 as the runs' summary.json report it):", "")
        sec.add(*_table(["quantity", "c0 of the study [m/s]", "c0 of the check [m/s]", "value, study",
                         "value, check", "change", "resolved"], mach_rows))
    else:
        sec.add(f"**Sound speed.** The {m.name} mode runs no sound-speed pair (2 x c0) of its own.", "")
    if counted(bias, needs_pair(ctx)):
        angles = " and ".join(f"{a:g}" for a in plan.BIAS_ANGLES)
        c0_rel, c0_se, rule = rule_c0_bias(ctx, bias)
        instead = " in place of this pair's change" if m.c0_pair else ""
        c0_text = (f"the rule's sound-speed bias measured with the noise averaged out ({rule.describe()}){instead}"
                   if rule is not None else
                   f"the sound-speed change ({_upct(abs(c0_rel))} +- {_upct(c0_se)})" if m.c0_pair else
                   "no sound-speed term (none is measured at this spacing), so no verdict is made")
        sec.add(f"The larger biases of the plates at {angles} deg are those "
                f"of the {a_b:g} deg plate. The budget of the C_alpha verdicts counts its domain bias "
                f"({_upct(abs(bias.domain))} +- {_upct(bias.domain_se)}) and {c0_text}, each as sqrt(bias^2 + "
                f"standard error^2).", "")
