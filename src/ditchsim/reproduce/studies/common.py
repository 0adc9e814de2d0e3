"""What every study of the reproduction shares: the report :class:`Section` a study fills, the
:class:`Context` it reads its runs from, the linear-range fit of a run (:func:`plate_result`), the closed
forms it is compared with, and the formatting of numbers (a comparison word only from printed values)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ditchsim.io.csv import write_csv
from ditchsim.io.rundir import RunDir
from ditchsim.post import fits as an
from ditchsim.reproduce.data import RunData
from ditchsim.reproduce.plan import Mode, RunSpec, runs_for, study_names
from ditchsim.theory.plate import force_inclined
from ditchsim.theory.wedge import force_constant_speed

#: the paper's C_alpha are multiples of 0.5/20: a rounding of +-0.0125
PAPER_C_ROUNDING = 0.0125
EQ10 = (1.3561, -0.206)
#: "agrees" when |ours - paper| <= VERDICT_K x the combined uncertainty of the budget
VERDICT_K = 2.0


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
    verdicts: dict[str, str] = field(default_factory=dict)  # quantity -> agrees | disagrees | cannot tell ...
    missing: list[str] = field(default_factory=list)  # runs that failed, with the reason
    error: str = ""  # one line: the exception that stopped the study's analysis ("" when it completed)

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    @property
    def failed(self) -> bool:
        return bool(self.error)


@dataclass
class Context:
    """Where a study reads its runs and writes its figures and tables."""

    out: Path
    mode: Mode
    outcomes: dict  # RunSpec.dirname -> runner.Outcome

    def data(self, spec: RunSpec, section: Section) -> RunData | None:
        """The completed run ``spec``, or None (recorded in ``section.missing``)."""
        o = self.outcomes.get(spec.dirname)
        if o is None or not o.ok:
            why = "not run" if o is None else o.message
            line = f"`{spec.dirname}`: {why}"
            if line not in section.missing:
                section.missing.append(line)
            return None
        return RunData(spec, o.run_dir)

    def optional(self, spec: RunSpec) -> RunData | None:
        """The completed run ``spec`` if there is one (a check another study makes; not recorded as missing)."""
        o = self.outcomes.get(spec.dirname)
        return RunData(spec, o.run_dir) if o is not None and o.ok else None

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


def _finite(*v: float | None) -> bool:
    return all(x is not None and math.isfinite(x) for x in v)


def _f(v: float | None, fmt: str = ".3f") -> str:
    return format(v, fmt) if _finite(v) else "n/a"


def _pct(v: float | None) -> str:
    return f"{100.0 * v:+.1f} %" if _finite(v) else "n/a"


def _upct(v: float | None) -> str:
    """An unsigned relative size, in per cent."""
    return f"{100.0 * v:.1f} %" if _finite(v) else "n/a"


def _compare(a: float, b: float, fmt: str = ".3f") -> str:
    """'larger than' / 'smaller than' / 'equal to' for a against b, judged on the printed digits."""
    sa, sb = format(a, fmt), format(b, fmt)
    if sa == sb:
        return "equal to"
    return "larger than" if a > b else "smaller than"


def _runs_of(mode: Mode, spec: RunSpec) -> list[str]:
    """The studies whose runs include ``spec`` (to say which ``--only`` makes it)."""
    return [n for n in study_names() if any(s.dirname == spec.dirname for s in runs_for(n, mode))]



@dataclass
class PlateResult:
    """The linear-range fit of one plate (or wedge) run against the closed form."""

    run: RunData
    window: tuple[float, float]
    fit: an.LinearFit | None
    c_alpha: float  # C_alpha of Eq. 11 / Eq. 14 (plates); k-factor for wedges elsewhere
    c_unc: float  # its standard error: the slope's, from the residuals' long-run variance (LinearFit.stderr)
    c_spread: float  # half the difference of the slopes on the two halves of the window, in C_alpha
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
    nan = math.nan
    try:
        fit, c, c_unc = an.fit_c_alpha(run.depth, run.fy, run.alpha, run.face_length, run.v0, run.dx, rho)
    except ValueError as exc:
        return PlateResult(run, win, None, nan, nan, nan, nan, nan, str(exc))
    unit = an.slope_unit(run.v0, run.alpha, rho)
    th = _eq14(run, run.depth)
    mean, lsq = an.relative_difference(run.depth, run.fy, th, *win)
    return PlateResult(run, win, fit, c, c_unc, fit.window_spread / unit, mean, lsq)


def quantity(run: RunData | None) -> tuple[float, float]:
    """What the resolution study and the bias checks follow, with its standard error: C_alpha for a plate
    (effective C_alpha when it travels), the SPH slope over Eq. 8's for a wedge; NaN for a missing run."""
    if run is None:
        return math.nan, math.nan
    r = plate_result(run)
    if run.case.body.shape != "wedge":
        return r.c_alpha, r.c_unc
    if r.fit is None:
        return math.nan, math.nan
    ref = float(_wedge_theories(run, np.array([1.0]))["modified von Karman, Eq. 8"][0])
    return r.fit.slope / ref, r.fit.stderr / ref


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


