"""Finite-mass water entry integrated in time (paper Eqs 1-2, beyond the closed form in x).

A body of mass M (over span l) touches the water at speed V0 and is slowed by the growth of its added mass
m_a(x), x = y cot(alpha) (Eq. 2). Newton's law for body + added mass,

.. math:: \\frac{d}{dt}\\big[(M + m_a) V\\big] = M g,

reduces for g = 0 to the momentum balance of Eq. 1, (M + m_a) V = M V0, whose closed form in x is Eq. 5.
The water force on the body is F = d(m_a V)/dt = V^2 dm_a/dy + m_a dV/dt. The wedge uses the added mass of
:mod:`ditchsim.theory.added_mass`; a plate is half a wedge times C_alpha (the premise of Eq. 9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ditchsim.errors import InputError, check_range
from ditchsim.theory.added_mass import width_factor
from ditchsim.theory.plate import c_alpha_fit


@dataclass(frozen=True)
class EntryResult:
    """Time history of a finite-mass entry (SI): arrays over time, plus the peak deceleration."""

    t: np.ndarray
    depth: np.ndarray
    speed: np.ndarray
    half_width: np.ndarray
    force: np.ndarray
    deceleration: np.ndarray
    added_mass: np.ndarray
    peak_deceleration: float
    depth_at_peak: float
    time_at_peak: float


def added_mass_coefficient(body: str, alpha: float, model: str = "modified", c_alpha: float | None = None) -> float:
    """a in m_a = a rho l x^2: (pi/2) k^2 for a wedge, C_alpha (pi/4) k^2 for a plate (half wedge)."""
    k2 = width_factor(model) ** 2
    if body == "wedge":
        return 0.5 * np.pi * k2
    if body == "plate":
        if c_alpha is None:
            ca = float(c_alpha_fit(np.degrees(alpha)))
        else:
            ca = check_range("c_alpha", c_alpha, 0.0, None, lo_open=True)
        return 0.25 * np.pi * k2 * ca
    raise InputError(f"body = {body!r} is unknown; allowed: wedge, plate")


def _given(M, V0, until_depth, rho, span, gravity) -> str:
    return (f"M = {M:g} kg, V0 = {V0:g} m/s, until_depth = {until_depth:g} m, rho = {rho:g} kg/m^3, "
            f"span = {span:g} m, gravity = {gravity:g} m/s^2")


def _check_scales(M, V0, until_depth, rho, span, gravity, a, cot) -> None:
    """Refuse inputs (each finite) whose equations of motion overflow a float before the integration starts:
    there the solver would return NaN, fail or never finish. The bounds are the largest terms of the right-hand
    side over the entry: the speed is at most sqrt(V0^2 + 2 g until_depth), the added mass grows with depth."""
    with np.errstate(over="ignore", invalid="ignore"):
        f = np.float64
        v_max = np.hypot(f(V0), np.sqrt(f(2.0) * gravity * until_depth))
        x_max = f(until_depth) * cot
        terms = {"V^2 dm_a/dy": v_max * v_max * (f(2.0) * a * x_max * cot), "M g": f(M) * gravity,
                 "M + m_a": f(M) + a * x_max * x_max, "the time scale": f(1e3) * until_depth / V0}
    for what, v in terms.items():
        if not np.isfinite(v):
            raise InputError(f"{_given(M, V0, until_depth, rho, span, gravity)}: {what} overflows a float; allowed: "
                             "magnitudes of a physical entry")


def integrate_entry(M: float, V0: float, alpha: float, until_depth: float, rho: float = 1000.0,
                    span: float = 1.0, body: str = "wedge", model: str = "karman",
                    c_alpha: float | None = None, gravity: float = 0.0, n_out: int = 2001) -> EntryResult:
    """Integrate the entry of mass ``M`` [kg] at ``V0`` [m/s] down to ``until_depth`` [m] (or until it stops).

    DOP853 with rtol 1e-12; with ``gravity=0`` the momentum (M + m_a) V stays M V0 to ~1e-12.
    """
    M = check_range("M", M, 0.0, None, lo_open=True, unit="kg")
    V0 = check_range("V0", V0, 0.0, None, lo_open=True, unit="m/s")
    until_depth = check_range("until_depth", until_depth, 0.0, None, lo_open=True, unit="m")
    rho = check_range("rho", rho, 0.0, None, lo_open=True, unit="kg/m^3")
    span = check_range("span", span, 0.0, None, lo_open=True, unit="m")
    gravity = check_range("gravity", gravity, 0.0, None, unit="m/s^2")
    a = added_mass_coefficient(body, alpha, model, c_alpha) * rho * span
    cot = 1.0 / np.tan(alpha)
    _check_scales(M, V0, until_depth, rho, span, gravity, a, cot)

    def rhs(_t, s):
        y, v = s
        x = max(y, 0.0) * cot
        ma = a * x * x
        dma_dy = 2.0 * a * x * cot
        return [v, (M * gravity - v * v * dma_dy) / (M + ma)]

    reached = lambda _t, s: s[0] - until_depth  # noqa: E731
    reached.terminal = True
    stopped = lambda _t, s: s[1] - 1e-9 * V0  # noqa: E731
    stopped.terminal = True
    # the entry time scale: distance over speed, with generous room for slowing down
    t_end = 1e3 * until_depth / V0
    sol = solve_ivp(rhs, (0.0, t_end), [0.0, V0], method="DOP853", rtol=1e-12, atol=1e-14,
                    events=(reached, stopped), dense_output=True)
    if not sol.success or sol.sol is None:
        raise InputError(f"{_given(M, V0, until_depth, rho, span, gravity)}: the integration failed ({sol.message}); "
                         "allowed: magnitudes of a physical entry")
    t = np.linspace(0.0, sol.t[-1], n_out)
    y, v = sol.sol(t)
    x = np.maximum(y, 0.0) * cot
    ma = a * x**2
    dvdt = (M * gravity - v**2 * 2.0 * a * x * cot) / (M + ma)
    force = v**2 * 2.0 * a * x * cot + ma * dvdt
    decel = -dvdt
    i = int(np.argmax(decel))
    return EntryResult(t=t, depth=y, speed=v, half_width=x, force=force, deceleration=decel, added_mass=ma,
                       peak_deceleration=float(decel[i]), depth_at_peak=float(y[i]), time_at_peak=float(t[i]))
