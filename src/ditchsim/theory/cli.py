"""``ditchsim theory ...``: the closed-form theory from the command line (CSV to stdout or --out)."""

from __future__ import annotations

import math
import sys
from typing import Annotated

import numpy as np
import typer

from ditchsim.bodies.flaperon import FLAPERON_B777
from ditchsim.errors import InputError, check_range
from ditchsim.theory.envelope import SectionParameters
from ditchsim.theory.tables import (
    FORCE_MODELS,
    GUIDED_DITCHING,
    PAPER_APPROACHES,
    Table,
    calpha_table,
    envelope_table,
    equivalence_table,
    force_table,
    rupture_depth_table,
    stress_table,
)

theory_app = typer.Typer(help="Closed-form water-impact theory of the paper (Eqs 1-20), CSV out.",
                         no_args_is_help=True)
F = FLAPERON_B777

Out = Annotated[str | None, typer.Option("--out", help="write the CSV to this file instead of stdout")]
Plot = Annotated[str | None, typer.Option("--plot", help="also draw the figure into this PNG file")]
Alpha = Annotated[float, typer.Option("--alpha", help="plate angle to the water / wedge deadrise [deg], (0, 90)")]
Rho = Annotated[float, typer.Option("--rho", help="water density [kg/m^3]")]
Span = Annotated[float, typer.Option("--span", help="span l [m]")]
CAlpha = Annotated[float | None, typer.Option("--c-alpha", help="C_alpha [-] (default: Eq. 10)")]
# the section parameters of Eq. 18 (defaults: the representative flaperon), shared by every envelope command
CSigma = Annotated[float, typer.Option("--c-sigma", help="C_sigma, [2, 3] (Eq. 19)")]
C3d = Annotated[float, typer.Option(
    "--c3d", help="C_3D (Eq. 20). Default: the paper's 3/4. Measured in 3D SPH by `ditchsim reproduce --only c3d` "
    "(docs/sph3d.md): 0.56-0.93 for 30 deg plates of span 0.5-4 chords, 0.84 for the rigid flaperon at one "
    "spacing, not yet converged")]
ArmD = Annotated[float, typer.Option("--d", help="moment arm d [m]")]
WidthW = Annotated[float, typer.Option("--w", help="section width w [m]")]
NPly = Annotated[int, typer.Option("--n-ply", help="plies per skin")]
TPly = Annotated[float, typer.Option("--t-ply", help="ply thickness [m]")]


def register(app: typer.Typer) -> None:
    app.add_typer(theory_app, name="theory")


def parse_depth(text: str, option: str = "--depth") -> np.ndarray:
    """One depth or an inclusive range ``start:stop:step`` [m]; depths must be >= 0."""
    parts = text.split(":")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{option} = {text!r} is not a number or a range start:stop:step (m)") from None
    if len(vals) == 1:
        out = np.array(vals)
    elif len(vals) == 3:
        start, stop, step = vals
        if not step > 0 or not stop >= start:
            raise InputError(f"{option} = {text!r}: a range needs step > 0 and stop >= start")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > 10_000_000:
            raise InputError(f"{option} = {text!r} gives {n} depths; allowed: at most 10,000,000")
        out = start + step * np.arange(n)
    else:
        raise InputError(f"{option} = {text!r} is not a number or a range start:stop:step (m)")
    if np.any(~np.isfinite(out)) or np.any(out < 0):
        raise InputError(f"{option} = {text!r}: depth must be >= 0 m")
    return out


def _speeds(vx: float, vy: float) -> tuple[float, float]:
    return (check_range("--vx", vx, 0.0, None, unit="m/s"), check_range("--vy", vy, 0.0, None, unit="m/s"))


def _alpha(alpha: float) -> float:
    return math.radians(check_range("--alpha", alpha, 0.0, 90.0, lo_open=True, hi_open=True, unit="deg"))


def _emit(table: Table, out: str | None) -> None:
    text = table.to_csv()
    if out:
        from ditchsim.io.atomic import atomic_write_text

        atomic_write_text(out, text)
    else:
        sys.stdout.write(text)


def _section(rho, c_alpha, c3d, c_sigma, d, w, n_ply, t_ply) -> SectionParameters:
    check_range("--rho", rho, 0.0, None, lo_open=True, unit="kg/m^3")
    check_range("--c3d", c3d, 0.0, None, lo_open=True)
    check_range("--d", d, 0.0, None, lo_open=True, unit="m")
    check_range("--w", w, 0.0, None, lo_open=True, unit="m")
    check_range("--n-ply", n_ply, 1, None)
    check_range("--t-ply", t_ply, 0.0, None, lo_open=True, unit="m")
    if c_alpha is not None:
        check_range("--c-alpha", c_alpha, 0.0, None, lo_open=True)
    return SectionParameters(d=d, w=w, n_ply=n_ply, t_ply=t_ply, c_3d=c3d, c_sigma=c_sigma, rho=rho,
                             c_alpha=c_alpha)


@theory_app.command("force")
def force_cmd(
    vx: Annotated[float, typer.Option("--vx", help="forward speed [m/s], >= 0")] = 0.0,
    vy: Annotated[float, typer.Option("--vy", help="downward speed [m/s], >= 0")] = 10.0,
    alpha: Alpha = 30.0,
    depth: Annotated[str, typer.Option("--depth", help="depth [m] or start:stop:step")] = "0:0.1:0.005",
    model: Annotated[str, typer.Option("--model", help=f"added-mass model: {', '.join(FORCE_MODELS)}")] = "modified",
    body: Annotated[str, typer.Option("--body", help="wedge or plate")] = "plate",
    span: Span = 1.0, rho: Rho = 1000.0, c_alpha: CAlpha = None, out: Out = None, plot: Plot = None,
) -> None:
    """Vertical and normal force versus depth (Eqs 6, 8, 9, 11, 14, 15; Wagner; MLM)."""
    vx, vy = _speeds(vx, vy)
    a = _alpha(alpha)
    y = parse_depth(depth)
    check_range("--span", span, 0.0, None, lo_open=True, unit="m")
    check_range("--rho", rho, 0.0, None, lo_open=True, unit="kg/m^3")
    if c_alpha is not None:
        check_range("--c-alpha", c_alpha, 0.0, None, lo_open=True)
    _emit(force_table(y, vx, vy, a, body, model, rho, span, c_alpha), out)
    if plot:
        from ditchsim.post.theory_plots import force_depth

        force_depth(plot, y, vx, vy, a, body, rho, span, c_alpha)


@theory_app.command("equivalence")
def equivalence_cmd(
    vx: Annotated[list[float] | None, typer.Option("--vx", help="forward speed(s) [m/s]")] = None,
    vy: Annotated[list[float] | None, typer.Option("--vy", help="downward speed(s) [m/s]")] = None,
    alpha: Alpha = 30.0,
    vn: Annotated[float | None, typer.Option("--vn", help="list the family of approaches with this normal "
                                             "speed [m/s] (vx from 0 to Vn / sin(alpha))")] = None,
    out: Out = None,
) -> None:
    """Paper Table 2: normal speed V_n (Eq. 13) and equivalent vertical speed V_0 (Eq. 12)."""
    a = _alpha(alpha)
    if vn is not None:
        if vx is not None or vy is not None:
            raise InputError("--vn lists a family of approaches; give it without --vx/--vy")
        vn = check_range("--vn", vn, 0.0, None, lo_open=True, unit="m/s")
        from ditchsim.theory.envelope import same_normal_speed

        fam_vx = np.linspace(0.0, vn / math.sin(a), 11)
        fam_vy = np.maximum(same_normal_speed(vn, a, fam_vx), 0.0)
        approaches = list(zip(fam_vx, fam_vy, strict=True))
    elif vx is None and vy is None:
        approaches = PAPER_APPROACHES
    else:
        vx, vy = vx or [0.0], vy or [0.0]
        if len(vx) != len(vy):
            raise InputError(f"--vx given {len(vx)} times and --vy {len(vy)} times; allowed: the same count")
        approaches = [_speeds(a, b) for a, b in zip(vx, vy, strict=True)]
    _emit(equivalence_table(approaches, alpha), out)



@theory_app.command("stress")
def stress_cmd(
    vx: Annotated[float, typer.Option("--vx", help="forward speed [m/s]")] = GUIDED_DITCHING[0],
    vy: Annotated[float, typer.Option("--vy", help="downward speed [m/s]")] = GUIDED_DITCHING[1],
    alpha: Alpha = F.alpha_deg,
    depth: Annotated[str, typer.Option("--depth", help="depth [m] or start:stop:step")] = "0:0.12:0.005",
    c_sigma: Annotated[list[float] | None, typer.Option("--c-sigma", help="C_sigma, [2, 3] (Eq. 19); "
                                                        "repeat for several (default 2 and 3)")] = None,
    c3d: C3d = F.c_3d, d: ArmD = F.d, w: WidthW = F.w, n_ply: NPly = F.n_ply, t_ply: TPly = F.t_ply,
    c_alpha: CAlpha = None, rho: Rho = 1000.0, span: Span = F.span,
    force: Annotated[bool, typer.Option("--force", help="allow C_sigma outside [2, 3]")] = False,
    out: Out = None, plot: Plot = None,
) -> None:
    """Skin stress at the fastener line versus depth (Eqs 14-18), as the paper's Fig. 21."""
    vx, vy = _speeds(vx, vy)
    a = _alpha(alpha)
    y = parse_depth(depth)
    check_range("--span", span, 0.0, None, lo_open=True, unit="m")
    sigmas = c_sigma or [2.0, 3.0]
    section = _section(rho, c_alpha, c3d, sigmas[0], d, w, n_ply, t_ply)
    table = stress_table(y, vx, vy, a, section, sigmas, span, force)
    _emit(table, out)
    if plot:
        from ditchsim.post.theory_plots import stress_band

        stress_band(plot, table, vx, vy, a)


@theory_app.command("envelope")
def envelope_cmd(
    sigma_r: Annotated[float, typer.Option("--sigma-r", help="rupture stress [Pa], > 0")] = 500e6,
    alpha: Alpha = F.alpha_deg,
    depth: Annotated[str, typer.Option("--depth", help="depth [m] at which rupture is judged")] = "0.09",
    vx: Annotated[float | None, typer.Option("--vx", help="with --vy: depth reached before rupture")] = None,
    vy: Annotated[float | None, typer.Option("--vy", help="with --vx: depth reached before rupture")] = None,
    c_sigma: CSigma = 2.0,
    c3d: C3d = F.c_3d, d: ArmD = F.d, w: WidthW = F.w, n_ply: NPly = F.n_ply, t_ply: TPly = F.t_ply,
    c_alpha: CAlpha = None, rho: Rho = 1000.0,
    force: Annotated[bool, typer.Option("--force", help="allow C_sigma outside [2, 3]")] = False,
    out: Out = None, plot: Plot = None,
) -> None:
    """Rupture envelope (Eq. 18 rearranged): the (vx, vy) locus reaching sigma_r, or one approach's depth."""
    sigma_r = check_range("--sigma-r", sigma_r, 0.0, None, lo_open=True, unit="Pa")
    a = _alpha(alpha)
    section = _section(rho, c_alpha, c3d, c_sigma, d, w, n_ply, t_ply)
    from ditchsim.theory.stress import check_c_sigma

    check_c_sigma(c_sigma, force)
    if (vx is None) != (vy is None):
        raise InputError("--vx and --vy go together (an approach); give both or neither")
    if vx is not None:
        vx, vy = _speeds(vx, vy)
        _emit(rupture_depth_table(sigma_r, vx, vy, a, section, force=True), out)
        return
    y = parse_depth(depth)
    if y.size != 1 or y[0] <= 0:
        raise InputError(f"--depth = {depth!r}: the envelope needs one depth > 0 m")
    _emit(envelope_table(sigma_r, a, float(y[0]), section, force=True), out)
    if plot:
        from ditchsim.post.theory_plots import envelope_map

        envelope_map(plot, sigma_r, a, float(y[0]), section, approaches=PAPER_APPROACHES + (GUIDED_DITCHING,))


@theory_app.command("entry")
def entry_cmd(
    mass: Annotated[float, typer.Option("--mass", help="body mass M over the span [kg], > 0")] = 100.0,
    vy: Annotated[float, typer.Option("--vy", help="impact speed V0 [m/s], > 0")] = 10.0,
    alpha: Alpha = 30.0,
    until_depth: Annotated[float, typer.Option("--until-depth", help="stop at this depth [m]")] = 0.2,
    model: Annotated[str, typer.Option("--model", help="karman, wagner or modified")] = "modified",
    body: Annotated[str, typer.Option("--body", help="wedge or plate")] = "wedge",
    gravity: Annotated[float, typer.Option("--gravity", help="g [m/s^2]; 0 (default) is Eq. 1")] = 0.0,
    span: Span = 1.0, rho: Rho = 1000.0, c_alpha: CAlpha = None, out: Out = None,
) -> None:
    """Finite-mass entry in time (Eqs 1-2): V(t), y(t), F(t); the peak deceleration goes to stderr."""
    from ditchsim.theory.entry import integrate_entry

    a = _alpha(alpha)
    check_range("--gravity", gravity, 0.0, None, unit="m/s^2")
    check_range("--span", span, 0.0, None, lo_open=True, unit="m")
    check_range("--rho", rho, 0.0, None, lo_open=True, unit="kg/m^3")
    if model not in ("karman", "wagner", "modified"):
        raise InputError(f"--model = {model!r} is unknown; allowed: karman, wagner, modified")
    try:
        r = integrate_entry(mass, vy, a, until_depth, rho, span, body, model, c_alpha, gravity, n_out=201)
    except InputError as exc:
        raise InputError(str(exc).replace("M =", "--mass =").replace("V0 =", "--vy =")
                         .replace("until_depth =", "--until-depth =").replace("body =", "--body =")) from None
    _emit(Table({"time [s]": r.t, "depth [m]": r.depth, "V [m/s]": r.speed, "Fv [N]": r.force,
                 "deceleration [m/s^2]": r.deceleration}), out)
    print(f"peak deceleration {r.peak_deceleration:.6g} m/s^2 ({r.peak_deceleration / 9.81:.4g} g) at depth "
          f"{r.depth_at_peak:.6g} m, t = {r.time_at_peak:.6g} s", file=sys.stderr)


@theory_app.command("calpha")
def calpha_cmd(
    alpha: Annotated[list[float] | None, typer.Option("--alpha", help="angle(s) [deg]; default Table 1")] = None,
    out: Out = None, plot: Plot = None,
) -> None:
    """C_alpha: the paper's Table 1 beside its fit, Eq. 10."""
    if alpha:
        for v in alpha:
            check_range("--alpha", v, 0.0, 90.0, lo_open=True, hi_open=True, unit="deg")
    _emit(calpha_table(alpha), out)
    if plot:
        from ditchsim.post.theory_plots import calpha_plot
        from ditchsim.theory.plate import C_ALPHA_TABLE

        calpha_plot(plot, list(C_ALPHA_TABLE), np.linspace(5, 75, 71))
