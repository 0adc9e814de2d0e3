"""The rupture envelope with the SPH effective C_alpha of a sweep (paper section X, issue 12 item 6).

The closed-form envelope (:mod:`ditchsim.theory.envelope`) takes C_alpha from Eq. 10, a function of the plate
angle alone, so its rupture locus is an iso-V_n line (Eq. 13). An SPH sweep over approaches (vx, vy) at one
angle measures the effective C_alpha of Eq. 14 at each,

.. math:: F_v = C_\\alpha (\\pi/2)^2 (v_{x0} + v_{y0}\\cot\\alpha)^2 \\rho y, \\qquad
          V_0 = v_{y0} + v_{x0}\\tan\\alpha,

and this module carries it into Eq. 18:

* :func:`read_sweep` reads ``SWEEP_DIR/sweep.csv`` (written by ``ditchsim sweep``);
* :func:`fit_ratio_law` fits C_alpha as a low-order function of the speed ratio r = vx / vy (:class:`CAlphaFit`);
* :func:`sph_rupture_locus` gives the (vx, vy) where Eq. 18 with that C_alpha reaches sigma_r at a depth y;
* :func:`sph_depth_at_rupture` and :func:`depth_map` answer the inverse question of section X: which
  approaches break the section behind the trailing-edge spar before a given depth;
* :func:`locus_table`, :func:`write_locus_csv` and :func:`envelope_sph_plot` write the results.

Units SI; ``alpha`` in radians inside the functions (degrees only in the case keys and on the plots).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ditchsim.errors import InputError
from ditchsim.theory.envelope import SectionParameters, rupture_locus, rupture_sum_speed
from ditchsim.theory.plate import c_alpha_fit
from ditchsim.theory.stress import sigma_max

__all__ = ["FIT_MODELS", "LOCUS_COLUMNS", "SWEEP_CSV", "CAlphaFit", "SweepData", "check_fit", "depth_map",
           "envelope_sph_plot", "fit_ratio_law", "fit_sweep", "locus_table", "read_sweep", "sph_depth_at_rupture",
           "sph_rupture_locus", "sph_stress", "write_locus_csv"]

SWEEP_CSV = "sweep.csv"
"""The table ``ditchsim sweep`` writes in its SWEEP_DIR."""

LOCUS_COLUMNS = ["vy [m/s]", "vx closed-form [m/s]", "vx SPH [m/s]"]
"""Columns of the loci CSV (:func:`write_locus_csv`)."""

# case keys read per sweep point: column name in sweep.csv -> (unit, how to get it from a resolved case)
_CASE_KEYS = {
    "motion.vx": ("m/s", lambda case: case.motion.vx),
    "motion.vy": ("m/s", lambda case: case.motion.vy),
    "body.alpha_deg": ("deg", lambda case: case.body.alpha_deg),
    "water.density": ("kg/m^3", lambda case: case.water.density),
}
_C_COL, _SE_COL = "C_alpha_eff", "C_alpha_eff_stderr"


# ----------------------------------------------------------------------------------------------- reading


@dataclass(frozen=True)
class SweepData:
    """The completed points of a sweep that carry an effective C_alpha.

    ``vx``, ``vy`` [m/s], ``c`` (C_alpha_eff of Eq. 14, [-]) and ``c_stderr`` (its standard error, NaN where
    the sweep left it empty) are arrays, one entry per point; ``alpha`` [rad] is the one plate angle of the
    sweep; ``rho`` [kg/m^3] the water density of its runs (None when the sweep does not say or its points
    differ); ``point`` the points' labels from the ``point`` column (text). ``skipped`` counts the completed
    rows without a C_alpha_eff (not used).
    """

    path: Path
    point: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    alpha: float
    c: np.ndarray
    c_stderr: np.ndarray
    rho: float | None = None
    skipped: int = 0

    @property
    def ratio(self) -> np.ndarray:
        """Speed ratio r = vx / vy [-] of each point."""
        return self.vx / self.vy

    def __len__(self) -> int:
        return int(self.vx.size)


def _sweep_csv(sweep_dir: str | os.PathLike[str]) -> Path:
    p = Path(sweep_dir)
    if p.is_file():
        return p
    f = p / SWEEP_CSV
    if not f.is_file():
        raise InputError(f"--sph {os.fspath(sweep_dir)!r}: no {SWEEP_CSV} in it (not a ditchsim sweep directory)")
    return f


def _columns(path: Path, header: list[str]) -> dict[str, tuple[int, str]]:
    """base name -> (index, unit) of each header column (``"motion.vx [m/s]"`` -> ``"motion.vx"``, ``"m/s"``)."""
    out: dict[str, tuple[int, str]] = {}
    for i, raw in enumerate(header):
        name = raw.strip()
        base, unit = name, ""
        if name.endswith("]") and " [" in name:
            base, unit = name[:-1].split(" [", 1)
        if base in out:
            raise InputError(f"{path}: column {base!r} appears twice in the header")
        out[base] = (i, unit)
    return out


def _number(path: Path, point: str, column: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}: point {point}: {column} = {text!r} is not a number") from None


def read_sweep(sweep_dir: str | os.PathLike[str]) -> SweepData:
    """Read the completed points of ``SWEEP_DIR/sweep.csv`` (or of that CSV file given directly).

    A case key absent from the columns (not swept: ``motion.vx``, ``motion.vy``, ``body.alpha_deg``,
    ``water.density``) is read from the point's run directory, ``run_dir`` (relative to SWEEP_DIR or
    absolute). Rows whose ``status`` is not ``completed`` are ignored, and so are completed rows with an empty
    ``C_alpha_eff`` (counted in :attr:`SweepData.skipped`). An empty ``C_alpha_eff_stderr`` reads as NaN.

    Raises :class:`InputError` (one line naming the file) when a column is missing, a value is not a number or
    out of range, no completed row carries a C_alpha_eff, or the plate angle differs between points.
    """
    path = _sweep_csv(sweep_dir)
    base_dir = path.parent
    with open(path, encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{path}: empty file, no header row")
    cols = _columns(path, rows[0])
    for need in ("status", _C_COL):
        if need not in cols:
            raise InputError(f"{path}: no column {need!r} (columns: {', '.join(c.strip() for c in rows[0])})")
    for key, (unit, _) in _CASE_KEYS.items():
        if key in cols and cols[key][1] not in ("", unit):
            raise InputError(f"{path}: column '{key} [{cols[key][1]}]' has the unit {cols[key][1]!r}; "
                             f"allowed: {unit!r}")

    def cell(row: list[str], name: str) -> str:
        i = cols[name][0] if name in cols else None
        return row[i].strip() if i is not None and i < len(row) else ""

    points, vx, vy, alpha_deg, c, se, rho = [], [], [], [], [], [], []
    skipped = 0
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != len(rows[0]):
            raise InputError(f"{path}: line {lineno} has {len(row)} fields for {len(rows[0])} columns")
        if cell(row, "status") != "completed":
            continue
        point = cell(row, "point") or f"on line {lineno}"
        c_text = cell(row, _C_COL)
        if c_text == "":
            skipped += 1
            continue
        cache: dict = {}  # the run directory's case, read only for keys the sweep did not write as columns
        got = {key: _key_value(path, base_dir, cell, row, point, key, key != "water.density", cache)
               for key in _CASE_KEYS}
        points.append(point)
        vx.append(got["motion.vx"])
        vy.append(got["motion.vy"])
        alpha_deg.append(got["body.alpha_deg"])
        rho.append(got["water.density"])
        c.append(_number(path, point, _C_COL, c_text))
        se_text = cell(row, _SE_COL)
        se.append(_number(path, point, _SE_COL, se_text) if se_text else math.nan)
    if not c:
        extra = f" ({skipped} completed without a {_C_COL})" if skipped else ""
        raise InputError(f"{path}: no completed point with a {_C_COL}{extra}")
    vx_a, vy_a, al_a, c_a = (np.array(v, dtype=float) for v in (vx, vy, alpha_deg, c))
    for name, arr, ok in (("motion.vx", vx_a, vx_a >= 0.0), ("motion.vy", vy_a, vy_a > 0.0),
                          (_C_COL, c_a, np.isfinite(c_a))):
        bad = ~(ok & np.isfinite(arr))
        if np.any(bad):
            i = int(np.argmax(bad))
            allowed = {"motion.vx": ">= 0 m/s", "motion.vy": "> 0 m/s (the speed ratio vx/vy needs it)",
                       _C_COL: "a finite number"}[name]
            raise InputError(f"{path}: point {points[i]}: {name} = {arr[i]!r}; allowed: {allowed}")
    if not np.allclose(al_a, al_a[0], rtol=0.0, atol=1e-9):
        raise InputError(f"{path}: the plate angle differs between points (body.alpha_deg = "
                         f"{', '.join(f'{a:g}' for a in np.unique(al_a))} deg); allowed: one angle per envelope")
    if not 0.0 < al_a[0] < 90.0:
        raise InputError(f"{path}: body.alpha_deg = {al_a[0]:g} deg; allowed: (0, 90) deg")
    rho_v = None
    if all(r is not None for r in rho) and np.allclose(rho, rho[0], rtol=1e-12, atol=0.0):
        rho_v = float(rho[0])
    return SweepData(path=path, point=np.array(points, dtype=object), vx=vx_a, vy=vy_a,
                     alpha=math.radians(float(al_a[0])), c=c_a, c_stderr=np.array(se, dtype=float), rho=rho_v,
                     skipped=skipped)


def _key_value(path: Path, base_dir: Path, cell, row: list[str], point: str, key: str, required: bool,
               cache: dict) -> float | None:
    """A case key of one sweep point: its column if the sweep wrote it, else the run directory's case."""
    text = cell(row, key)
    if text != "":
        return _number(path, point, key, text)
    if "case" not in cache:
        cache["case"] = _read_case(base_dir, cell(row, "run_dir"))
    case = cache["case"]
    if case is None:
        if required:
            raise InputError(f"{path}: point {point}: no column '{key} [{_CASE_KEYS[key][0]}]' and its run "
                             f"directory {cell(row, 'run_dir')!r} has no readable case.resolved.toml")
        return None
    return float(_CASE_KEYS[key][1](case))


def _read_case(base_dir: Path, run_dir: str):
    """The resolved case of a sweep point's run directory, or None if there is none to read."""
    if not run_dir:
        return None
    from ditchsim.io.rundir import RunDir

    try:
        return RunDir(base_dir / run_dir).read_case()
    except (OSError, ValueError):  # no file, bad TOML, invalid case (pydantic's error is a ValueError)
        return None


# ----------------------------------------------------------------------------------------------- the fit


def _basis_log(r):
    return np.log(r)


def _basis_log1p(r):
    return np.log1p(r)


def _basis_linear(r):
    return np.asarray(r, dtype=float)


FIT_MODELS = {
    "log1p": (_basis_log1p, "ln(1 + r)"),
    "log": (_basis_log, "ln r"),
    "linear": (_basis_linear, "r"),
    "const": (None, ""),
}
"""Models C_alpha = a + b g(r) of :func:`fit_ratio_law`: name -> (g, text of g); ``const`` is C_alpha = a."""


@dataclass(frozen=True)
class CAlphaFit:
    """C_alpha(r) = a + b g(r), r = vx / vy, fitted to a sweep's effective C_alpha (Eq. 14).

    ``a``, ``b`` and their standard errors ``a_stderr``, ``b_stderr`` and covariance ``cov_ab``; ``scatter``:
    the RMS of the residuals C_i - C(r_i) [-] (unweighted, in C_alpha units); ``chi2_red``: the weighted sum
    of squared residuals over the degrees of freedom (NaN without weights or without a degree of freedom);
    ``n`` points; ``r_min``, ``r_max``: the sampled range of r. Outside it the fit is held at its end
    values, C(r) = C(clip(r, r_min, r_max)): a low-order fit says nothing beyond its data, and the rupture
    locus reaches r = 0 (vx = 0) and r = inf (vy = 0). Call it as ``fit(vx, vy)`` (vectorised, broadcast).
    """

    model: str
    a: float
    b: float
    a_stderr: float
    b_stderr: float
    cov_ab: float
    scatter: float
    chi2_red: float
    n: int
    r_min: float
    r_max: float
    weighted: bool = True

    def basis(self, r):
        """g(r) of the model (0 for ``const``)."""
        g = FIT_MODELS[self.model][0]
        return np.zeros_like(np.asarray(r, dtype=float)) if g is None else g(r)

    def at_ratio(self, r):
        """C_alpha [-] at speed ratio(s) r, held constant outside [r_min, r_max]."""
        rc = np.clip(np.asarray(r, dtype=float), self.r_min, self.r_max)
        out = self.a + self.b * self.basis(rc)
        return float(out) if np.ndim(out) == 0 else out

    def stderr_at_ratio(self, r):
        """Standard error [-] of the fitted C_alpha at r (from the parameters' covariance)."""
        g = self.basis(np.clip(np.asarray(r, dtype=float), self.r_min, self.r_max))
        var = self.a_stderr**2 + g**2 * self.b_stderr**2 + 2.0 * g * self.cov_ab
        out = np.sqrt(np.maximum(var, 0.0))
        return float(out) if np.ndim(out) == 0 else out

    def __call__(self, vx, vy):
        """C_alpha [-] for approaches (vx, vy) [m/s] (broadcast); r = inf for vy = 0, and vx = vy = 0 (no
        load, any C) takes r_min."""
        vx, vy = np.broadcast_arrays(np.asarray(vx, dtype=float), np.asarray(vy, dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(vy > 0.0, vx / np.where(vy > 0.0, vy, 1.0), np.where(vx > 0.0, np.inf, self.r_min))
        return self.at_ratio(r)

    @property
    def c_range(self) -> tuple[float, float]:
        """(smallest, largest) C_alpha of the fit over all r (the models are monotonic in r)."""
        ends = np.array([self.at_ratio(self.r_min), self.at_ratio(self.r_max)])
        return float(ends.min()), float(ends.max())

    def formula(self) -> str:
        """The fitted law as text, with the standard errors."""
        a = f"({self.a:.3f} +- {self.a_stderr:.3f})"
        if self.model == "const":
            return f"C_alpha = {a}"
        return f"C_alpha = {a} + ({self.b:.3f} +- {self.b_stderr:.3f}) {FIT_MODELS[self.model][1]}"

    def summary(self) -> str:
        """One line: the law, the residual scatter, chi^2 per degree of freedom, n and the range of r."""
        chi = "" if not math.isfinite(self.chi2_red) else f", chi2/dof {self.chi2_red:.3g}"
        w = "weighted 1/stderr^2" if self.weighted else "unweighted"
        return (f"{self.formula()}, r = vx/vy; residual scatter {self.scatter:.3g}{chi}; {self.n} points, "
                f"{w}, r in [{self.r_min:.4g}, {self.r_max:.4g}]")


def _weights(stderr, n: int) -> tuple[np.ndarray, bool]:
    """1/sigma per point (sqrt of the 1/stderr^2 weights) and whether the fit is weighted at all.

    A stderr that is NaN, infinite, zero or negative says nothing (an empty cell, a fit that did not give
    one): it takes the median of the valid ones, so such a point neither dominates the fit (zero) nor drops
    out of it. Valid ones are floored at 1e-3 times that median, so no single point takes all the weight.
    Without any valid stderr the fit is unweighted.
    """
    if stderr is None:
        return np.ones(n), False
    s = np.broadcast_to(np.asarray(stderr, dtype=float), (n,)).copy()
    valid = np.isfinite(s) & (s > 0.0)
    if not np.any(valid):
        return np.ones(n), False
    med = float(np.median(s[valid]))
    s = np.where(valid, np.maximum(s, 1e-3 * med), med)
    return 1.0 / s, True


def fit_ratio_law(vx, vy, c, c_stderr=None, model: str = "log1p") -> CAlphaFit:
    """Weighted least-squares fit of the SPH effective C_alpha (Eq. 14) against r = vx / vy.

    Why a function of r alone: without gravity, viscosity and compressibility a plate at a fixed angle
    entering at a constant (vx, vy) has a self-similar flow whose shape depends on the direction of the
    velocity, not on its magnitude (the force scales as V^2 y, which Eq. 14 takes out). At one angle the
    effective C_alpha is therefore a function of r only, and the sweep's points at different |V| with the
    same r measure the same thing.

    Why ``log1p``, C_alpha = a + b ln(1 + r), by default:

    * it is finite at r = 0, the vertical entry of Table 1 / Eq. 10, where a is the SPH value directly
      comparable to Eq. 10, and a sweep naturally includes that point; ln r is not (``log`` needs r > 0);
    * for r >> 1, the ditching regime (the guided ditching of section IX has r = 68.42 / 10.16 = 6.7), it
      behaves as a + b ln r: the logarithmic form the paper fits to C_alpha(alpha) (Eq. 10), which spreads the
      decade of r a sweep covers evenly;
    * two parameters: each point is an SPH run and a sweep holds few of them; a third parameter would fit
      the scatter. The residual scatter is reported so the adequacy can be judged, and ``log``
      (a + b ln r), ``linear`` (a + b r) and ``const`` (a) are there to compare.

    Weights are 1 / stderr^2 (see :func:`_weights` for the guard against zero or NaN stderr). The
    parameters' standard errors are those of the weighted fit, scaled by sqrt(chi^2/dof) when the residuals
    scatter more than the stderr allow (never scaled down: the stderr of one run do not cover the
    differences between runs); unweighted, by the residual variance as in ordinary least squares. With no
    degree of freedom left (n = number of parameters) unweighted errors are NaN.

    Parameters
    ----------
    vx, vy : array_like
        Forward and downward speed of each point [m/s], vx >= 0, vy > 0.
    c, c_stderr : array_like
        Effective C_alpha of Eq. 14 [-] and its standard error (None or NaN: unknown).
    model : str
        One of :data:`FIT_MODELS`.
    """
    if model not in FIT_MODELS:
        raise InputError(f"model = {model!r} is unknown; allowed: {', '.join(FIT_MODELS)}")
    vx = np.atleast_1d(np.asarray(vx, dtype=float))
    vy = np.atleast_1d(np.asarray(vy, dtype=float))
    c = np.atleast_1d(np.asarray(c, dtype=float))
    if not vx.shape == vy.shape == c.shape or vx.ndim != 1:
        raise InputError(f"fit_ratio_law: vx, vy and C_alpha need the same 1-D shape, got {vx.shape}, {vy.shape}, "
                         f"{c.shape}")
    if np.any(~np.isfinite(vx) | (vx < 0)) or np.any(~np.isfinite(vy) | (vy <= 0)) or np.any(~np.isfinite(c)):
        raise InputError("fit_ratio_law: needs finite vx >= 0, vy > 0 and C_alpha at every point")
    r = vx / vy
    g_fun = FIT_MODELS[model][0]
    if model == "log" and np.any(r <= 0.0):
        raise InputError(f"model 'log' (C_alpha = a + b ln r) needs vx > 0 at every point, got r = {r.min():g}; "
                         "use 'log1p' for a sweep with vertical entries")
    n = int(r.size)
    cols = [np.ones(n)] if g_fun is None else [np.ones(n), g_fun(r)]
    p = len(cols)
    X = np.column_stack(cols)
    if n < p or (p == 2 and np.ptp(X[:, 1]) <= 1e-12 * max(1.0, float(np.abs(X[:, 1]).max()))):
        raise InputError(f"model {model!r} needs at least {p} points with different speed ratios r = vx/vy, got "
                         f"{n} point(s), r = {', '.join(f'{v:g}' for v in np.unique(r))}")
    sw, weighted = _weights(c_stderr, n)
    coef, *_ = np.linalg.lstsq(X * sw[:, None], c * sw, rcond=None)
    res = c - X @ coef
    chi2 = float(np.sum((res * sw) ** 2))
    dof = n - p
    cov = np.linalg.inv((X * sw[:, None]).T @ (X * sw[:, None]))
    if weighted:
        chi2_red = chi2 / dof if dof > 0 else math.nan
        cov = cov * (max(1.0, chi2_red) if dof > 0 else 1.0)
    else:
        chi2_red = math.nan
        cov = cov * (chi2 / dof if dof > 0 else math.nan)
    a = float(coef[0])
    b = float(coef[1]) if p == 2 else 0.0
    a_se = math.sqrt(cov[0, 0]) if np.isfinite(cov[0, 0]) else math.nan
    b_se = (math.sqrt(cov[1, 1]) if np.isfinite(cov[1, 1]) else math.nan) if p == 2 else 0.0
    cov_ab = float(cov[0, 1]) if p == 2 else 0.0
    return CAlphaFit(model=model, a=a, b=b, a_stderr=a_se, b_stderr=b_se, cov_ab=cov_ab,
                     scatter=float(np.sqrt(np.mean(res**2))), chi2_red=chi2_red, n=n,
                     r_min=float(r.min()), r_max=float(r.max()), weighted=weighted)


def fit_sweep(data: SweepData, model: str = "log1p") -> CAlphaFit:
    """:func:`fit_ratio_law` on the points of a sweep."""
    try:
        return fit_ratio_law(data.vx, data.vy, data.c, data.c_stderr, model)
    except InputError as exc:
        raise InputError(f"{data.path}: {exc}") from None


# ----------------------------------------------------------------------------------------------- Eq. 18


def check_fit(fit: CAlphaFit) -> None:
    lo, _ = fit.c_range
    if not lo > 0.0:
        raise InputError(f"the fitted C_alpha reaches {lo:.4g} <= 0 over r in [{fit.r_min:.4g}, {fit.r_max:.4g}] "
                         f"({fit.formula()}): not an end-effect coefficient; try another --model")


def sph_stress(depth, vx, vy, alpha, section: SectionParameters, fit: CAlphaFit, force=False):
    """Paper Eq. 18, sigma_max [Pa] at depth y [m], with C_alpha = fit(vx, vy) in place of Eq. 10.

    ``section.c_alpha`` is ignored: the SPH fit gives it.
    """
    return sigma_max(depth, vx, vy, alpha, section.d, section.w, section.n_ply, section.t_ply, section.rho,
                     fit(vx, vy), section.c_3d, section.c_sigma, force)


def _sum_speed(sigma_r, alpha, depth, section: SectionParameters, c: float, force) -> float:
    """S of Eq. 18 rearranged (theory.envelope) with a constant C_alpha = c."""
    return float(rupture_sum_speed(sigma_r, alpha, depth, replace(section, c_alpha=float(c)), force))


def sph_rupture_locus(sigma_r, alpha, depth, section: SectionParameters, fit: CAlphaFit, vy=None, n=101,
                      vx_max=None, force=False):
    """Points (vx, vy) [m/s] where Eq. 18 with the SPH C_alpha = fit(vx, vy) reaches sigma_r at depth y.

    With a constant C_alpha this is the straight iso-V_n line of :func:`ditchsim.theory.envelope.rupture_locus`
    (Eq. 18 is then a function of vx + vy cot(alpha) only); with C_alpha varying with r = vx/vy it bends. For
    each vy, vx is the smallest forward speed in [0, vx_max] at which sigma_max rises to sigma_r (a scan of
    the interval, then :func:`scipy.optimize.brentq` in the first bracket); NaN where sigma_max exceeds
    sigma_r already at vx = 0 or stays below it up to vx_max.

    ``vy`` defaults to ``n`` values from 0 to where the locus meets vx = 0. ``vx_max`` defaults to the S of
    Eq. 18 with the smallest C_alpha of the fit, beyond which no root lies (C_alpha >= that everywhere).
    Returns (vx, vy) as arrays.
    """
    check_fit(fit)
    c_lo, _ = fit.c_range
    if vy is None:
        top = _sum_speed(sigma_r, alpha, depth, section, fit.at_ratio(0.0), force) * math.tan(alpha)
        vy = np.linspace(0.0, top, n)
    vy = np.atleast_1d(np.asarray(vy, dtype=float))
    if vx_max is None:
        vx_max = 1.001 * _sum_speed(sigma_r, alpha, depth, section, c_lo, force) + 1e-9
    vx_max = float(vx_max)
    scan = np.linspace(0.0, vx_max, 65)
    tol = 1e-12 * float(sigma_r)
    vx = np.full(vy.shape, np.nan)
    for k, vyk in np.ndenumerate(vy):
        def f(v, _vy=float(vyk)):
            return sph_stress(depth, v, _vy, alpha, section, fit, force) - sigma_r

        fs = np.asarray(f(scan), dtype=float)
        if abs(fs[0]) <= tol:
            vx[k] = 0.0
            continue
        if fs[0] > 0.0:
            continue
        up = np.nonzero(fs >= 0.0)[0]
        if up.size == 0:
            continue
        i = int(up[0])
        if fs[i] == 0.0:
            vx[k] = scan[i]
            continue
        vx[k] = brentq(lambda v: float(f(v)), scan[i - 1], scan[i], xtol=1e-12, rtol=1e-14, maxiter=200)
    return vx, vy


def sph_depth_at_rupture(sigma_r, vx, vy, alpha, section: SectionParameters, fit: CAlphaFit, force=False):
    """Depth y [m] at which Eq. 18 with the SPH C_alpha reaches sigma_r for the approach (vx, vy).

    Eq. 18 is linear in y, so y = sigma_r / sigma_max(y = 1 m); inf for vx = vy = 0 (no load). The approaches
    consistent with a rupture behind the trailing-edge spar before a depth y_given (section X) are those with
    ``sph_depth_at_rupture(...) <= y_given``.
    """
    check_fit(fit)
    unit = np.asarray(sph_stress(1.0, vx, vy, alpha, section, fit, force), dtype=float)
    with np.errstate(divide="ignore"):
        out = np.where(unit > 0.0, float(sigma_r) / np.where(unit > 0.0, unit, 1.0), np.inf)
    return float(out) if out.ndim == 0 else out


def depth_map(sigma_r, alpha, section: SectionParameters, fit: CAlphaFit, vx, vy, force=False):
    """Depth at rupture [m] (:func:`sph_depth_at_rupture`) on the grid of the 1-D ``vx`` x ``vy`` [m/s].

    Returns (gx, gy, depth), arrays of shape (len(vy), len(vx)) as from ``np.meshgrid(vx, vy)``.
    """
    gx, gy = np.meshgrid(np.asarray(vx, dtype=float), np.asarray(vy, dtype=float))
    return gx, gy, sph_depth_at_rupture(sigma_r, gx, gy, alpha, section, fit, force)


def locus_table(sigma_r, alpha, depth, section: SectionParameters, fit: CAlphaFit, n=101, force=False):
    """Both loci on one vy grid: (vy, vx closed form, vx SPH) [m/s].

    The closed form is :func:`ditchsim.theory.envelope.rupture_locus` with ``section.c_alpha`` (None: Eq. 10);
    vy runs from 0 to the larger of the two loci's vy at vx = 0, and a locus beyond its own end is NaN.
    """
    s_cf = float(rupture_sum_speed(sigma_r, alpha, depth, section, force))
    top_sph = _sum_speed(sigma_r, alpha, depth, section, fit.at_ratio(0.0), force)
    vy = np.linspace(0.0, max(s_cf, top_sph) * math.tan(alpha), n)
    vx_cf, _ = rupture_locus(sigma_r, alpha, depth, section, vy=vy, force=force)
    vx_cf = np.where(vx_cf >= -1e-9 * s_cf, np.maximum(vx_cf, 0.0), np.nan)
    vx_sph, _ = sph_rupture_locus(sigma_r, alpha, depth, section, fit, vy=vy, force=force)
    return vy, vx_cf, vx_sph


def write_locus_csv(path, vy, vx_closed, vx_sph) -> Path:
    """Write the loci as a CSV (:data:`LOCUS_COLUMNS`, NaN where a locus has no point) atomically."""
    from ditchsim.io.csv import write_csv

    write_csv(path, LOCUS_COLUMNS, zip(vy, vx_closed, vx_sph, strict=True))
    return Path(path)


# ----------------------------------------------------------------------------------------------- the figure


def envelope_sph_plot(path, data: SweepData, fit: CAlphaFit, sigma_r, depth, section: SectionParameters,
                      approach=None, loci=None, n_grid=300, force=False) -> Path:
    """Two panels, written atomically as a PNG.

    (a) the sweep's effective C_alpha (Eq. 14) against r = vx/vy, with error bars and coloured by value, the
    fitted C(r) with its 1-sigma band, and Eq. 10's constant at the sweep's angle;
    (b) the (vx, vy) plane: the closed-form rupture locus (Eq. 18 with ``section.c_alpha``, None: Eq. 10), the
    locus with the SPH C_alpha, the approaches that rupture before depth y shaded, the sweep's points and
    ``approach`` (default: the paper's guided ditching, :data:`ditchsim.theory.tables.GUIDED_DITCHING`).
    ``loci``: the (vy, vx closed form, vx SPH) of :func:`locus_table`, computed when None.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ditchsim.io.atomic import save_figure
    from ditchsim.theory.tables import GUIDED_DITCHING

    alpha = data.alpha
    alpha_deg = math.degrees(alpha)
    approach = GUIDED_DITCHING if approach is None else approach
    vy_l, vx_cf, vx_sph = locus_table(sigma_r, alpha, depth, section, fit, force=force) if loci is None else loci
    c10 = float(c_alpha_fit(alpha_deg))
    c_cf = c10 if section.c_alpha is None else float(section.c_alpha)
    cf_label = "Eq. 10" if section.c_alpha is None else "given"

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12.5, 5))
    cmin, cmax = float(np.min(data.c)), float(np.max(data.c))
    norm = matplotlib.colors.Normalize(vmin=cmin - 1e-6, vmax=cmax + 1e-6)
    r = data.ratio
    err = np.where(np.isfinite(data.c_stderr), data.c_stderr, 0.0)
    ax1.errorbar(r, data.c, yerr=err, fmt="none", ecolor="0.5", elinewidth=0.8, capsize=2)
    sc = ax1.scatter(r, data.c, c=data.c, cmap="viridis", norm=norm, edgecolors="k", zorder=3,
                     label="SPH sweep: C_alpha_eff (Eq. 14)")
    rr = np.linspace(fit.r_min, fit.r_max, 200) if fit.r_max > fit.r_min else np.array([fit.r_min, fit.r_min])
    cc, ce = fit.at_ratio(rr), fit.stderr_at_ratio(rr)
    ax1.plot(rr, cc, "C3-", label=f"fit: {fit.formula()}")
    ax1.fill_between(rr, cc - ce, cc + ce, color="C3", alpha=0.15)
    ax1.axhline(c10, color="k", ls="--", lw=1, label=f"Eq. 10 at {alpha_deg:g} deg: {c10:.4g}")
    ax1.set_xlabel("speed ratio r = vx / vy [-]")
    ax1.set_ylabel("C_alpha [-]")
    ax1.set_title(f"(a) effective C_alpha, alpha = {alpha_deg:g} deg (scatter {fit.scatter:.2g})", fontsize=10)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7, loc="best")
    fig.colorbar(sc, ax=ax1, label="C_alpha_eff [-]")

    vx_top = np.nanmax(np.concatenate([vx_cf, vx_sph, data.vx, [approach[0]]]))
    vy_top = np.nanmax(np.concatenate([vy_l, data.vy, [approach[1]]]))
    gx, gy, dep = depth_map(sigma_r, alpha, section, fit, np.linspace(0.0, 1.15 * vx_top, n_grid),
                            np.linspace(0.0, 1.15 * vy_top, n_grid), force)
    ax2.contourf(gx, gy, (dep <= depth).astype(float), levels=[0.5, 1.5], colors=["C1"], alpha=0.2)
    ax2.fill([], [], color="C1", alpha=0.2, label=f"rupture before y = {depth * 100:g} cm (SPH C_alpha)")
    ax2.plot(vx_cf, vy_l, "k--", lw=1.5, label=f"closed form, C_alpha = {c_cf:.4g} ({cf_label})")
    ax2.plot(vx_sph, vy_l, "C3-", lw=2, label="with the SPH C_alpha(r)")
    ax2.scatter(data.vx, data.vy, c=data.c, cmap="viridis", norm=norm, edgecolors="k", zorder=3,
                label="sweep points")
    ax2.plot(*approach, "*", ms=14, color="gold", markeredgecolor="k", zorder=4,
             label=f"guided ditching ({approach[0]:g}, {approach[1]:g} m/s)")
    ax2.set_xlim(0.0, 1.15 * vx_top)
    ax2.set_ylim(0.0, 1.15 * vy_top)
    ax2.set_xlabel("forward speed vx [m/s]")
    ax2.set_ylabel("downward speed vy [m/s]")
    ax2.set_title(f"(b) sigma_max = {sigma_r / 1e6:g} MPa at y = {depth * 100:g} cm (Eq. 18), "
                  f"C_sigma = {section.c_sigma:g}, C_3D = {section.c_3d:g}", fontsize=10)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path)
