"""The verdict of a comparison with the paper: the measured domain and sound-speed biases
(:class:`Biases`), the uncertainty budget (:class:`Budget`) and :func:`verdict`. "agrees" only when every
term of the budget is measured; the spread between the two halves of a fit window is not a term."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ditchsim.post import fits as an
from ditchsim.reproduce.data import RunData
from ditchsim.reproduce.plan import RunSpec, c0_check_spec
from ditchsim.reproduce.studies.common import VERDICT_K, Context, _f, _finite, plate_result, quantity


@dataclass(frozen=True)
class Biases:
    """Relative biases of a quantity measured on one body: the value in the larger domain, and with twice
    the sound speed, over the value in the study's set-up, minus 1 (signed; NaN: not measured).

    ``domain_se``, ``c0_se``: their standard errors, from the difference of the two runs' forces
    (:func:`paired_change_se`): a change is resolved only where it exceeds ``VERDICT_K`` of them
    (:meth:`resolved`)."""

    domain: float
    c0: float
    here: float  # the quantity in the study's set-up
    larger_domain: float
    double_c0: float
    runs: tuple[RunSpec, ...]  # the three runs: study set-up, larger domain, 2 x c0
    missing: tuple[RunSpec, ...]  # those of them that are not complete
    c0_here: float = math.nan  # m/s, the sound speed of the study's run and of the check (summary.json)
    c0_check: float = math.nan
    factor_here: float = math.nan  # numerics.c0_factor of the study's run and of the check
    factor_check: float = math.nan
    domain_se: float = math.nan
    c0_se: float = math.nan

    @staticmethod
    def resolved(change: float, se: float) -> str:
        """'yes' when |change| exceeds VERDICT_K standard errors, 'no' when not, 'n/a' when unknown."""
        if not _finite(change, se):
            return "n/a"
        return "yes" if abs(change) > VERDICT_K * se else "no"

    @property
    def c0_change(self) -> str:
        """What the sound-speed check changes, as its cases and summaries say."""
        return (f"numerics.c0_factor {_f(self.factor_here, 'g')} -> {_f(self.factor_check, 'g')}, c0 "
                f"{_f(self.c0_here, '.0f')} -> {_f(self.c0_check, '.0f')} m/s")


def ratio_change(a: float, b: float) -> float:
    """b / a - 1 (NaN when either is unknown or a is 0)."""
    return b / a - 1.0 if _finite(a, b) and a != 0.0 else math.nan


def paired_change_se(a: RunData | None, b: RunData | None) -> float:
    """Standard error of k_b / k_a - 1, the change of the fitted slope from run ``a`` to run ``b``, from the
    difference of their force curves: b's force at a's rows of a's fit window (linear in depth), D = F_b -
    F_a, the standard error of D's slope through the origin (the long-run variance of its residual,
    :func:`ditchsim.post.fits.slope_stderr`) over k_a. Noise the runs share cancels in D (a larger domain
    starts from the same lattice and hears nothing different until an echo returns), noise they do not share
    adds up (a changed c0 shifts the ringing): neither is assumed. Over the part of a's window that b's
    rows cover (the runs end within a row of each other); NaN when a run or a fit is missing, or b covers
    less than half of a's window."""
    if a is None or b is None:
        return math.nan
    fa = plate_result(a).fit
    if fa is None or fa.slope == 0.0:
        return math.nan
    ya, ga = np.asarray(a.depth, dtype=float), np.asarray(a.fy, dtype=float)
    yb, gb = np.asarray(b.depth, dtype=float), np.asarray(b.fy, dtype=float)
    ok = np.isfinite(yb) & np.isfinite(gb)
    yb, gb = yb[ok], gb[ok]
    if yb.size < 2:
        return math.nan
    lo, hi = max(fa.y_lo, float(yb.min())), min(fa.y_hi, float(yb.max()))  # where both runs are
    if hi - lo < 0.5 * (fa.y_hi - fa.y_lo):
        return math.nan
    order = np.argsort(yb, kind="stable")
    sel = (ya >= lo) & (ya <= hi) & np.isfinite(ga)
    d = np.interp(ya[sel], yb[order], gb[order]) - ga[sel]
    try:
        fd = an.fit_through_origin(ya[sel], d, lo, hi)
    except ValueError:
        return math.nan
    return abs(fd.stderr / fa.slope)


def measured_biases(ctx: Context, make: Callable[[bool], RunSpec]) -> Biases:
    """The domain and sound-speed biases of the quantity of :func:`quantity` for the body of
    ``make(big)`` (the study's run for ``big=False``, the larger domain's for ``big=True``); the sound-speed
    pair's only where the mode runs it (``Mode.c0_pair``: else NaN, and its run not missing)."""
    specs = (make(False), make(True), c0_check_spec(make(False)))
    checked = specs if ctx.mode.c0_pair else specs[:2]
    found = [ctx.optional(s) for s in checked]
    runs = found + [None] * (len(specs) - len(checked))
    q = [quantity(r)[0] for r in runs]
    return Biases(ratio_change(q[0], q[1]), ratio_change(q[0], q[2]), q[0], q[1], q[2], specs,
                  tuple(s for s, r in zip(checked, found, strict=True) if r is None), _c0(runs[0]), _c0(runs[2]),
                  *(float(r.case.numerics.c0_factor) if r is not None else math.nan for r in (runs[0], runs[2])),
                  paired_change_se(runs[0], runs[1]), paired_change_se(runs[0], runs[2]))


def _c0(run: RunData | None) -> float:
    """The sound speed [m/s] a run's summary.json reports (NaN when it has none)."""
    v = run.summary.get("c0") if run is not None else None
    return float(v) if isinstance(v, int | float) else math.nan


@dataclass(frozen=True)
class Budget:
    """The uncertainty a verdict against the paper counts, every term an absolute 1-sigma uncertainty of
    the quantity, combined as a root sum of squares:

    * ``stderr``: the fitted slope's standard error, from the residuals' long-run variance
      (``LinearFit.stderr``);
    * ``resolution``: the change to the other spacing of the resolution ladder (NaN: not in the ladder;
      then left out, and the table says so);
    * ``rounding``: the paper's rounding of its coefficient;
    * ``domain``, ``c0``: the measured relative biases (the domain's from :class:`Biases`, the c0 rule's
      from :func:`ditchsim.reproduce.studies.calpha.rule_c0_bias`) times |value|, each as its root
      mean square given its measurement d +- s, sqrt(d^2 + s^2) (``domain_se_rel``, ``c0_se_rel``: s; 0
      when not given): a change measured between two noisy runs is known only to its standard error, and
      one the noise hides (|d| < 2 s) still counts by s (NaN: not measured; then no verdict).

    The spread between the two halves of the fit window is a measure of linearity, printed beside it,
    and is not part of the budget.
    """

    value: float
    stderr: float
    resolution: float
    rounding: float
    domain_rel: float
    c0_rel: float
    domain_se_rel: float = 0.0
    c0_se_rel: float = 0.0

    @property
    def domain(self) -> float:
        return math.hypot(self.domain_rel, self.domain_se_rel) * abs(self.value)

    @property
    def c0(self) -> float:
        return math.hypot(self.c0_rel, self.c0_se_rel) * abs(self.value)

    @property
    def biases_measured(self) -> bool:
        return _finite(self.domain_rel, self.c0_rel, self.domain_se_rel, self.c0_se_rel)

    @property
    def combined(self) -> float:
        """Root sum of squares of the terms (NaN when the value, its standard error or a bias is unknown)."""
        terms = [self.stderr, self.rounding, self.domain, self.c0]
        if not _finite(self.value, *terms):
            return math.nan
        if _finite(self.resolution):
            terms.append(self.resolution)
        return math.sqrt(sum(t * t for t in terms))


def verdict(diff: float, budget: Budget) -> str:
    """'agrees' when |diff| <= VERDICT_K x the combined uncertainty, else 'disagrees'; 'cannot tell' when
    the difference or a term of the budget is unknown (the biases unmeasured among them)."""
    if not _finite(diff, budget.value, budget.stderr):
        return "cannot tell"
    if not budget.biases_measured:
        return "cannot tell (biases not measured)"
    return "agrees" if abs(diff) <= VERDICT_K * budget.combined else "disagrees"


