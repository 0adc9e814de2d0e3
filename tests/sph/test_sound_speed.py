"""c0 rules: flow-speed factor and rho c0 V above Wagner's peak pressure (Wagner 1932; Monaghan 1994)."""

import math

import pytest

from ditchsim.cases import load_case
from ditchsim.sph.layout import plan_layout
from ditchsim.sph.simulation import sound_speed_for
from ditchsim.sph.sound_speed import choose_sound_speed, contact_line_speed, slamming_sound_speed


def test_slamming_rule_formula():
    assert slamming_sound_speed(10.0, math.radians(30.0)) == pytest.approx(math.pi ** 2 / 8 * 10 * 3.0)


def test_flow_rule_governs_at_30_deg_with_the_spray_root_speed():
    case = load_case("wedge30", ["numerics.dx=0.01", "numerics.c0_factor=10.0"])
    ch = sound_speed_for(case, plan_layout(case))
    # the fastest water is the spray root, Wagner's dc/dt = (pi/2) V cot(beta) = 27.2 m/s at 10 m/s, 30 deg
    assert contact_line_speed(10.0, math.radians(30.0)) == pytest.approx(math.pi / 2 * 10 * math.sqrt(3.0))
    assert ch.c0 == pytest.approx(10.0 * math.pi / 2 * 10.0 * math.sqrt(3.0))
    assert "flow-speed rule" in ch.reason and "spray-root speed" in ch.reason and "37.01 m/s" in ch.reason


def test_slamming_rule_governs_at_small_deadrise():
    # slamming / flow rule = (pi/4) cot(beta) / c0_factor: the slamming rule governs below ~4.5 deg
    case = load_case("wedge30", ["numerics.dx=0.01", "body.deadrise_deg=2.0", "numerics.c0_factor=10.0"])
    ch = sound_speed_for(case, plan_layout(case))
    expected = math.pi ** 2 / 8 * 10.0 / math.tan(math.radians(2.0)) ** 2
    assert ch.c0 == pytest.approx(expected, rel=1e-9)
    assert "slamming rule" in ch.reason
    # rho c0 V then equals Wagner's peak pressure rho V^2 (pi^2/8) cot^2(beta)
    assert 1000 * ch.c0 * 10.0 == pytest.approx(1000 * 100 * math.pi ** 2 / 8 / math.tan(math.radians(2)) ** 2)


def test_inclined_plate_uses_equivalent_vertical_speed():
    case = load_case("plate30_inclined", ["numerics.dx=0.01", "numerics.c0_factor=10.0"])
    ch = sound_speed_for(case, plan_layout(case))
    v_eq = 20.0 + 55.0 * math.tan(math.radians(30.0))  # paper Table 2: V0 = 51.75 m/s
    assert ch.c0 == pytest.approx(10.0 * math.pi / 2 * v_eq * math.sqrt(3.0))
    assert f"V = {v_eq:.4g} m/s" in ch.reason


def test_given_value_is_kept_and_flagged_when_low():
    ch = choose_sound_speed(10.0, 10.0, given=50.0)
    assert ch.c0 == 50.0 and "WARNING" in ch.reason


@pytest.mark.parametrize("alpha", [30.0, 45.0, 60.0, 75.0])
def test_plate_deadrise_is_its_face_angle_at_any_angle(alpha):
    # the plate's end (its thickness, at 90 - alpha) is flatter than its face above 45 deg, but the water
    # slams on the face: the governing deadrise is alpha itself (paper Eqs 9-14)
    case = load_case("plate30", ["numerics.dx=0.01", f"body.alpha_deg={alpha}"])
    assert plan_layout(case).body.keel_deadrise() == pytest.approx(math.radians(alpha), rel=1e-12)


def test_sixty_degree_plate_c0_and_equivalent_speed():
    a = math.radians(60.0)
    vertical = load_case("plate30", ["numerics.dx=0.01", "body.alpha_deg=60", "numerics.c0_factor=10.0"])
    ch = sound_speed_for(vertical, plan_layout(vertical))
    # 10 m/s down at 60 deg: the spray root, (pi/2) 10 cot(60) = 9.07 m/s, is slower than the body, so the
    # flow rule takes the body speed: c0 = 10 x 10 m/s (the end face at 30 deg gave 272 m/s)
    assert ch.c0 == pytest.approx(100.0, rel=1e-12)
    inclined = load_case("plate30_inclined", ["numerics.dx=0.01", "body.alpha_deg=60", "numerics.c0_factor=10.0"])
    ch = sound_speed_for(inclined, plan_layout(inclined))
    v0 = 20.0 + 55.0 * math.tan(a)  # Eqs 12-13: 115.3 m/s (the end face's 30 deg gave 51.75 m/s)
    assert f"V = {v0:.4g} m/s" in ch.reason
    assert ch.c0 == pytest.approx(10.0 * max(55.0 * math.hypot(1.0, 20.0 / 55.0), v0), rel=1e-9)


@pytest.mark.parametrize("case_name", ["plate30", "wedge30"])
def test_held_diffusion_path_keeps_the_rules_diffusivity(case_name, monkeypatch):
    """validation/c0_seeds.py --hold-diffusion: at every c0 factor the delta-SPH diffusivity delta h c0 is the
    rule's (factor 10), as the artificial viscosity's alpha h c is (numerics.viscosity_speed = 'rule'); without it
    delta is fixed and the diffusivity grows in proportion to c0. The held runs are cached apart from the others
    at the factors where they differ, and share the rule's own."""
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[2] / "validation"))
    import c0_seeds

    def diffusivity(factor, sets):
        case = load_case(case_name, ["numerics.dx=0.02", f"numerics.c0_factor={factor:g}", *sets])
        return float(case.numerics.density_diffusion) * sound_speed_for(case, plan_layout(case)).c0

    rule = diffusivity(10.0, c0_seeds.held_diffusion(case_name, 10.0))
    assert c0_seeds.held_diffusion(case_name, 10.0) == ()
    for factor in (20.0, 40.0):
        assert diffusivity(factor, c0_seeds.held_diffusion(case_name, factor)) == pytest.approx(rule, rel=1e-12)
        assert diffusivity(factor, ()) == pytest.approx(factor / 10.0 * rule, rel=1e-12)
    bodies = {case_name: 2}
    held = {s.key: s for s in c0_seeds.specs(bodies, hold=True)}
    fixed = {s.key: s for s in c0_seeds.specs(bodies)}
    assert {k for k, s in held.items() if s.c0_factor is None} == {k for k, s in fixed.items() if s.c0_factor is None}
    apart = set(held) - set(fixed)
    assert len(apart) == 2 * 2 and all(held[k].c0_factor in (20.0, 40.0) for k in apart)
