"""Figures of the reproduction, drawn as the paper's: force against immersion depth beside the theory
(Figs 8-11, 13), the water's velocity around the body (Figs 5-7, 12), C_alpha against the angle (Table 1,
Eq. 10), the collapse by normal speed (Table 2) and the resolution study. Each is written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ditchsim.io.atomic import save_figure

__all__ = ["Curve", "Snapshot", "calpha_figure", "collapse_figure", "field_figure", "force_figure",
           "resolution_figure"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@dataclass
class Curve:
    """A force-depth curve: depth [m], force [N/m], label and Matplotlib format."""

    label: str
    depth: np.ndarray
    force: np.ndarray
    fmt: str = "-"
    marker_size: float = 2.0

    @property
    def is_data(self) -> bool:
        """Markers (a simulation), not a line (a theory)."""
        return not any(ch in self.fmt for ch in "-:")


def _binned(depth: np.ndarray, force: np.ndarray, n: int = 25) -> tuple[np.ndarray, np.ndarray]:
    """Mean force in ``n`` equal depth bins (the acoustic noise of weakly-compressible SPH averages out)."""
    d, f = np.asarray(depth, dtype=float), np.asarray(force, dtype=float)
    if d.size < 2 * n:
        return d, f
    edges = np.linspace(float(d.min()), float(d.max()), n + 1)
    idx = np.clip(np.digitize(d, edges) - 1, 0, n - 1)
    cnt = np.bincount(idx, minlength=n)
    ok = cnt > 0
    return (np.bincount(idx, d, minlength=n)[ok] / cnt[ok], np.bincount(idx, f, minlength=n)[ok] / cnt[ok])


def _plot_curve(ax, c: Curve, scale: float) -> None:
    """A simulated curve as faint points plus its binned mean; a theory as a line."""
    f = np.asarray(c.force) * scale
    if not c.is_data:
        ax.plot(c.depth, f, c.fmt, lw=1.3, label=c.label)
        return
    pts = ax.plot(c.depth, f, c.fmt, ms=c.marker_size, alpha=0.3)
    bd, bf = _binned(c.depth, f)
    ax.plot(bd, bf, "-", color=pts[0].get_color(), lw=1.6, marker=c.fmt[0] if c.fmt[0] not in "-:." else None,
            ms=3.5, label=f"{c.label} (points; line: mean of 25 depth bins)")


@dataclass
class Snapshot:
    """Particles of one VTU snapshot: positions, velocities [m/s], kinds (0 fluid, 1 wall, 2 body), time."""

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    kind: np.ndarray
    time: float

    @classmethod
    def read(cls, path: Path, time: float) -> Snapshot:
        from ditchsim.io.vtu import read_vtu

        m = read_vtu(path)
        v = np.asarray(m.point_data["velocity"])
        return cls(np.asarray(m.points[:, 0]), np.asarray(m.points[:, 1]), v[:, 0], v[:, 1],
                   np.asarray(m.point_data["kind"]).astype(int), time)


def force_figure(path: Path, title: str, curves: Sequence[Curve], window: tuple[float, float] | None = None,
                 scale: float = 1e-3, ylabel: str = "vertical force Fy [kN/m]") -> Path:
    """Force against depth: simulated curves as markers, theory as lines; the fit window shaded."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    for c in curves:
        _plot_curve(ax, c, scale)
    if window is not None:
        ax.axvspan(window[0], window[1], color="0.9", zorder=0, label="linear range (fit window)")
    ax.set_xlabel("immersion depth y [m]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, path)


def field_figure(path: Path, snap: Snapshot, v_ref: float, title: str, *, what: str = "vy",
                 window: tuple[float, float, float, float] | None = None,
                 circles: Sequence[tuple[float, float, str, str]] = (), quiver: bool = False) -> Path:
    """The water coloured by vy / V (``what="vy"``) or |v| / V (``"speed"``), optionally with velocity
    vectors, the body in grey and semicircles (centre x, radius, colour, label) on the calm surface."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8.0, 4.6))
    f = snap.kind == 0
    b = snap.kind == 2
    if window is not None:
        x0, x1, y0, y1 = window
        inside = (snap.x >= x0) & (snap.x <= x1) & (snap.y >= y0) & (snap.y <= y1)
        f &= inside
    val = snap.vy[f] / v_ref if what == "vy" else np.hypot(snap.vx[f], snap.vy[f]) / v_ref
    lim = (-1.0, 1.0) if what == "vy" else (0.0, float(np.nanpercentile(val, 99.5)) if val.size else 1.0)
    cmap = "RdBu_r" if what == "vy" else "viridis"
    label = "vy / V" if what == "vy" else "|v| / V"
    if quiver and np.any(f):
        # Figs 6-7: arrows on a thinned lattice, coloured by |v| / V; an arrow of speed V is 4 % of the view
        ax.scatter(snap.x[f], snap.y[f], s=1.0, color="0.85", linewidths=0)
        idx = np.flatnonzero(f)
        idx = idx[:: max(1, idx.size // 900)]
        span = (window[1] - window[0]) if window is not None else float(np.ptp(snap.x[f]))
        q = ax.quiver(snap.x[idx], snap.y[idx], snap.vx[idx], snap.vy[idx], val[np.searchsorted(np.flatnonzero(f),
                      idx)], cmap=cmap, clim=lim, angles="xy", scale_units="xy", scale=v_ref / (0.04 * span),
                      width=0.0022)
        fig.colorbar(q, ax=ax, label=label)
    else:
        sc = ax.scatter(snap.x[f], snap.y[f], c=val, s=2.0, cmap=cmap, vmin=lim[0], vmax=lim[1], linewidths=0)
        fig.colorbar(sc, ax=ax, label=label)
    ax.plot(snap.x[b], snap.y[b], ".", color="0.4", ms=1.5)
    theta = np.linspace(np.pi, 2.0 * np.pi, 200)
    for cx, r, colour, label in circles:
        ax.plot(cx + r * np.cos(theta), r * np.sin(theta), color=colour, lw=1.8, label=label)
    ax.axhline(0.0, color="k", lw=0.6, ls=":", label="calm surface")
    if window is not None:
        ax.set_xlim(window[0], window[1])
        ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    return save_figure(fig, path)


def calpha_figure(path: Path, alpha: np.ndarray, c: np.ndarray, err: np.ndarray, paper: dict[float, float],
                  eq10: tuple[float, float], ours: tuple[float, float], label: str) -> Path:
    """C_alpha against alpha: our fits with error bars, the paper's Table 1, Eq. 10 and our log fit."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ok = np.isfinite(c)
    ax.errorbar(alpha[ok], c[ok], yerr=err[ok], fmt="o", color="tab:blue", capsize=3, label=label)
    ax.plot(list(paper), list(paper.values()), "s", color="tab:red", ms=7, mfc="none",
            label="paper, Table 1 (fitted to its SPH)")
    grid = np.linspace(min(alpha.min(), 10.0), max(alpha.max(), 60.0), 200)
    ax.plot(grid, eq10[0] + eq10[1] * np.log(grid), "r-", lw=1.2,
            label=f"paper, Eq. 10: {eq10[0]:.4g} {eq10[1]:+.4g} ln(alpha)")
    if np.isfinite(ours[0]):
        ax.plot(grid, ours[0] + ours[1] * np.log(grid), "b--", lw=1.2,
                label=f"ours, same form: {ours[0]:.4g} {ours[1]:+.4g} ln(alpha)")
    ax.set_xlabel("plate angle alpha [deg]")
    ax.set_ylabel("C_alpha")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure(fig, path)


def collapse_figure(path: Path, raw: Sequence[Curve], scaled: Sequence[Curve], reference: Curve) -> Path:
    """Left: force against depth for every approach; right: the same divided by (pi/2)^2 rho V0^2 cot^2(alpha),
    which Eq. 14 says is C_alpha y for all of them."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.0, 4.4))
    for c in raw:
        _plot_curve(a1, c, 1e-3)
    for c in scaled:
        _plot_curve(a2, c, 1.0)
    a2.plot(reference.depth, reference.force, "k-", lw=1.5, label=reference.label)
    a1.set_ylabel("vertical force Fy [kN/m]")
    a2.set_ylabel("Fy / [(pi/2)^2 rho V0^2 cot^2(alpha)]  [m]")
    for a in (a1, a2):
        a.set_xlabel("immersion depth y [m]")
        a.grid(alpha=0.3)
        a.legend(fontsize=6)
    a1.set_title("force by approach (Table 2)", fontsize=10)
    a2.set_title("scaled by the equivalent vertical speed V0 (Eq. 12)", fontsize=10)
    return save_figure(fig, path)


def resolution_figure(path: Path, series: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
                      ylabel: str) -> Path:
    """A quantity (with error bars) against the particle spacing dx, one line per case."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for label, (dx, q, e) in series.items():
        ax.errorbar(dx, q, yerr=e, fmt="o-", capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_xlabel("particle spacing dx [m]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return save_figure(fig, path)
