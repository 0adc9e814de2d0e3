"""Slow validation studies (``make validation``): dam break against experiments, wedge force, pressure
peak and keel pressure against the similarity solution / Wagner / MLM, and convergence with resolution.

References: validation/*.csv (sources in their headers); Wagner keel pressure rho V^2 (pi/2) cot(beta);
the Modified Logvinovich Model (Korobkin 2004, :mod:`ditchsim.theory.mlm`) for the wedge force: the
similarity solution's own force coefficient was not found in the available sources, and the MLM is the
closed-form model known to follow it closely at 30 deg (Korobkin 2004).
"""

import csv
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from ditchsim.cases import load_case
from ditchsim.sph.simulation import Simulation

VALIDATION = Path(__file__).resolve().parents[2] / "validation"
pytestmark = pytest.mark.slow


def _table(name):
    with open(VALIDATION / name) as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    return np.array([[float(v) for v in r] for r in rows[1:]])


# ------------------------------------------------------------------------------------------ dam break
@cache
def _dambreak_fronts(dx: float):
    case = load_case("dambreak", [f"numerics.dx={dx}", "run.until_time=0.75", "water.sound_speed=88.4",
                                  "numerics.h_over_dx=1.4142", "numerics.kernel='wendland_c2'"])
    sim = Simulation.from_case(case)
    L, g = 1.0, 9.81
    times = np.linspace(0.2, 3.6, 35)  # T = t sqrt(2 g / L)
    fronts = []
    for T in times:
        while sim.t < T / math.sqrt(2 * g / L):
            sim.step()
        f = sim.kind == 0
        low = f & (sim.y < sim.layout.bottom + 0.1 * L)  # the tongue on the floor, not spray
        fronts.append((np.max(sim.x[low]) - sim.layout.tank_x0) / L)
    return times, np.array(fronts)


def test_dambreak_front_against_koshizuka_oka_and_martin_moyce():
    T, X = _dambreak_fronts(0.02)
    ko = _table("dambreak_koshizuka_oka.csv")
    mm = _table("dambreak_martin_moyce.csv")
    mm = mm[mm[:, 1] < 3.9]  # the tank is 4 L long: later points are beyond its end wall
    for ref in (ko, mm):
        sim = np.interp(ref[:, 0], T, X)
        rel = (sim - ref[:, 1]) / ref[:, 1]
        # inviscid SPH on a free-slip floor runs ahead of the experiments (gate opening, friction): allow it
        assert np.max(np.abs(rel)) < 0.20
        assert np.mean(np.abs(rel)) < 0.12
    # and never faster than the shallow-water (Ritter) dry-bed front, x/L = 1 + 2 sqrt(H / 2L) T = 1 + 2T
    assert np.all(X[T > 0.5] < 1.0 + 2.0 * T[T > 0.5])


# ------------------------------------------------------------------------------------------ wedge
V, BETA = 10.0, math.radians(30.0)


@cache
def _wedge(dx: float, until: float = 0.1, c0: float = 200.0):
    """30 deg wedge at 10 m/s, c0 = 20 V; force coefficient F/(rho V^3 t) over the last 40 % of the depth
    and the time-averaged Cp profile along the face versus z/(V t)."""
    case = load_case("wedge30", [f"numerics.dx={dx}", f"run.until_depth={until}", "water.depth=0.3",
                                 f"water.sound_speed={c0}", "numerics.h_over_dx=1.5"])
    sim = Simulation.from_case(case)
    zs = np.linspace(-1.0, 1.0, 81)
    cp = np.zeros_like(zs)
    keel, coeff = [], []
    n = 0
    while sim.depth < until:
        r = sim.step()
        if sim.depth > 0.6 * until:
            coeff.append(r.fy / (1000.0 * V ** 3 * r.t))
            if sim.step_count % 4 == 0:
                vt = sim.depth
                s = (zs * vt + vt) / math.sin(BETA)
                pts = np.column_stack([s * math.cos(BETA), -vt + s * math.sin(BETA)])
                cp += 2.0 * sim.sample_pressure(pts) / (1000.0 * V ** 2)
                keel.append(2.0 * sim.sample_pressure(np.array([[0.0, -vt]]))[0] / (1000.0 * V ** 2))
                n += 1
    return float(np.mean(coeff)), zs, cp / n, float(np.mean(keel))


def test_wedge_force_against_mlm_and_bounds():
    from ditchsim.theory.mlm import force_coefficient

    coeff, *_ = _wedge(0.004)
    ref = float(force_coefficient(BETA))
    assert math.pi / math.tan(BETA) ** 2 < coeff < (math.pi ** 3 / 4) / math.tan(BETA) ** 2
    # measured: +1.1 % at dx = 0.004 (c0 = 20 V). Caution (the reproduction's confinement study): this tank,
    # 0.3 m deep with 0.3 m of water beside the wedge, confines the flow; in a 1 m / 1 m domain the force is
    # 10-12 % lower at dx = 0.01 (F/(rho V^3 t) = 13.4 at dx = 0.01 and 14.1 at dx = 0.005, rising with
    # resolution), so this agreement with the MLM is that of the confined tank, not of open water.
    assert coeff == pytest.approx(ref, rel=0.05)


def test_wedge_pressure_peak_against_zhao_faltinsen():
    zf = _table("wedge_zhao_faltinsen.csv")
    cp_ref, z_ref = zf[zf[:, 0] == 30.0][0, 1:]
    _, zs, cp, _ = _wedge(0.004)
    i = int(np.argmax(cp))
    assert zs[i] == pytest.approx(z_ref, abs=0.1)
    assert cp[i] == pytest.approx(cp_ref, rel=0.30)
    # dry above the spray root (Wagner: z = (pi/2 - 1) V t = 0.57 V t)
    assert np.all(np.abs(cp[zs > 0.8]) < 0.3 * cp_ref)


def test_keel_pressure_against_wagner():
    from ditchsim.theory.wagner import keel_pressure

    *_, keel = _wedge(0.004)
    ref = 2.0 * keel_pressure(V, BETA) / (1000.0 * V ** 2)
    assert keel == pytest.approx(ref, rel=0.25)


def test_wedge_force_converges_with_resolution():
    # force coefficient at three resolutions, ratio sqrt(2); observed order from the three values
    dxs = (0.008, 0.008 / math.sqrt(2.0), 0.004)
    c = [_wedge(dx)[0] for dx in dxs]
    d1, d2 = c[1] - c[0], c[2] - c[1]
    order = math.log(abs(d1 / d2)) / math.log(math.sqrt(2.0)) if d2 != 0 else math.inf
    print(f"wedge force coefficient at dx = {dxs}: {c}; observed order {order:.2f}")
    assert abs(d2) < abs(d1)  # the differences shrink: converging
    assert order > 0.3


# ------------------------------------------------------------------------------------------ free drop
def test_free_drop_speed_between_von_karman_and_wagner():
    # finite-mass entry of the paper's Eqs 1-5 (gravity off): M V0 = (M + m_added) V, with the added mass
    # of von Karman (pi/2 rho x^2) and Wagner ((pi/2)^2 times more) bracketing the real one
    from ditchsim.theory.wedge import speed_finite_mass

    M, V0 = 50.0, 10.0
    case = load_case("wedge30", ["numerics.dx=0.004", "run.until_depth=0.08", "water.depth=0.3",
                                 "motion.kind='free_drop'", f"motion.mass_per_span={M}", f"motion.vy={V0}",
                                 "water.sound_speed=200.0"])
    sim = Simulation.from_case(case)
    checked = 0
    for target in (0.04, 0.06, 0.08):
        while sim.depth < target:
            r = sim.step()
        x = r.depth / math.tan(BETA)
        v_k = float(speed_finite_mass(x, V0, M, BETA, model="karman"))
        v_w = float(speed_finite_mass(x, V0, M, BETA, model="wagner"))
        assert v_w < -r.body_vy < v_k
        checked += 1
    assert checked == 3
