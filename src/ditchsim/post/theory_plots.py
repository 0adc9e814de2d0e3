"""Plots of the closed-form theory that a reader of the paper recognises (Figs 8-11, 21, section X)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ditchsim.io.atomic import save_figure  # noqa: E402
from ditchsim.theory import plate  # noqa: E402
from ditchsim.theory.tables import plate_force, wedge_force  # noqa: E402

LABELS = {"karman": "von Karman (x), Eq. 6", "wagner": "Wagner ((pi/2) x)",
          "modified": "modified (sqrt(pi/2) x), Eq. 8", "mlm": "MLM (Korobkin 2004)"}


def force_depth(path, depth, vx, vy, alpha, body="plate", rho=1000.0, span=1.0, c_alpha=None):
    """Force versus depth: the wedge for each added-mass model, and the plate of Eq. 14 (or all for a plate)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    if body == "wedge":
        for m in LABELS:
            ax.plot(depth, wedge_force(depth, vy, alpha, rho, span, m) / 1e3, label=f"wedge, {LABELS[m]}")
        ax.plot(depth, plate_force(depth, 0.0, vy, alpha, rho, span, c_alpha) / 1e3, "k--",
                label="plate (half wedge x C_alpha), Eq. 9/11")
        title = f"wedge {np.degrees(alpha):g} deg deadrise at {vy:g} m/s"
    else:
        for m in ("karman", "wagner", "modified"):
            ax.plot(depth, plate_force(depth, vx, vy, alpha, rho, span, c_alpha, m) / 1e3,
                    label=f"plate, {LABELS[m]}" + (" = Eq. 14" if m == "modified" else ""))
        title = f"plate at {np.degrees(alpha):g} deg, vx = {vx:g} m/s, vy = {vy:g} m/s (Vn = " \
                f"{float(plate.normal_speed(vx, vy, alpha)):.2f} m/s)"
    ax.set_xlabel("immersion depth y [m]")
    ax.set_ylabel(f"vertical force Fv [kN] over {span:g} m span")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def stress_band(path, table, vx, vy, alpha):
    """Paper Fig. 21: sigma_max versus depth for each C_sigma, shading the band between them."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cs_col = table["C_sigma [-]"]
    curves = []
    for cs in np.unique(cs_col):
        sel = cs_col == cs
        d, s = table["depth [m]"][sel], table["sigma_max [Pa]"][sel] / 1e6
        ax.plot(d * 100, s, label=f"C_sigma = {cs:g}")
        curves.append((d, s))
    if len(curves) >= 2:
        ax.fill_between(curves[0][0] * 100, curves[0][1], curves[-1][1], alpha=0.15)
    ax.axvspan(8, 10, color="grey", alpha=0.12, label="8-10 cm: damage in the paper's FE run")
    ax.set_xlabel("immersion depth y [cm]")
    ax.set_ylabel("sigma_max at the fastener line [MPa], Eq. 18")
    ax.set_title(f"maximal local skin stress, {vx:g} m/s forward, {vy:g} m/s down, "
                 f"alpha = {np.degrees(alpha):g} deg", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def envelope_map(path, sigma_r, alpha, depth, section, vmax=(100.0, 40.0), n=400, approaches=()):
    """sigma_max over (vx, vy) at one depth, with the rupture line and iso-V_n lines (section X)."""
    vx = np.linspace(0.0, vmax[0], n)
    vy = np.linspace(0.0, vmax[1], n)
    gx, gy = np.meshgrid(vx, vy)
    s = section.stress(depth, gx, gy, alpha, force=True) / 1e6
    fig, ax = plt.subplots(figsize=(7, 5))
    im = ax.pcolormesh(gx, gy, s, shading="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="sigma_max [MPa], Eq. 18")
    vn = plate.normal_speed(gx, gy, alpha)
    cs = ax.contour(gx, gy, vn, levels=np.arange(10, 100, 10), colors="w", linewidths=0.6, linestyles=":")
    ax.clabel(cs, fmt="Vn=%g", fontsize=7)
    ax.contour(gx, gy, s, levels=[sigma_r / 1e6], colors="r", linewidths=2)
    ax.plot([], [], "r-", label=f"rupture: sigma_max = {sigma_r / 1e6:g} MPa at y = {depth * 100:g} cm")
    for ax_vx, ax_vy in approaches:
        ax.plot(ax_vx, ax_vy, "o", ms=4, color="orange")
    ax.set_xlabel("forward speed vx [m/s]")
    ax.set_ylabel("downward speed vy [m/s]")
    ax.set_title(f"ditching envelope, alpha = {np.degrees(alpha):g} deg, C_sigma = {section.c_sigma:g}", fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    save_figure(fig, path)


def calpha_plot(path, table_angles, fit_angles, marked=()):
    """Table 1 and Eq. 10, with Eq. 10 marked at the angles ``marked`` [deg] (`theory calpha --alpha`)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    a = np.asarray(fit_angles, dtype=float)
    ax.plot(a, plate.c_alpha_fit(a), label="Eq. 10: 1.3561 - 0.206 ln(alpha)")
    ta = np.array(sorted(table_angles))
    ax.plot(ta, [plate.C_ALPHA_TABLE[t] for t in ta], "ko", label="Table 1 (paper, VPS SPH)")
    if len(marked):
        m = np.asarray(marked, dtype=float)
        ax.plot(m, plate.c_alpha_fit(m), "rx", ms=9, label="Eq. 10 at --alpha")
    ax.set_xlabel("alpha [deg]")
    ax.set_ylabel("C_alpha [-]")
    ax.grid(alpha=0.3)
    ax.legend()
    save_figure(fig, path)
