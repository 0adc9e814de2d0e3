"""The reproduction's runs: ordinary bundled cases, one numerical set-up, rerunnable alone."""

from __future__ import annotations

import math

import pytest

from ditchsim.cases import load_case
from ditchsim.errors import InputError
from ditchsim.reproduce.plan import (
    BIAS_ANGLES,
    C0_CHECK,
    LADDER_CASES,
    LARGER_WATER,
    MODES,
    OPEN_WATER,
    SHALLOW_LARGER_WATER,
    SHALLOW_WATER,
    TABLE2,
    bias_specs,
    c0_check_spec,
    ladder_keys,
    ladder_specs,
    plate_spec,
    runs_for,
    study_names,
    table2_spec,
    wedge_spec,
)
from ditchsim.reproduce.report import resolve_mode, resolve_studies

ALL_SPECS = {s.dirname: s for m in MODES.values() for n in study_names() for s in runs_for(n, m)}
#: the sound-speed checks: the only runs allowed a numerical override (C0_CHECK)
CHECK_SPECS = {d: s for d, s in ALL_SPECS.items() if C0_CHECK in s.overrides}
#: every other run, of every study (the resolution ladder and the larger domains included)
STUDY_SPECS = {d: s for d, s in ALL_SPECS.items() if d not in CHECK_SPECS}


def _numeric(spec) -> list[str]:
    """The overrides of ``spec`` that set a numerical parameter (the mode's spacing aside)."""
    return [o for o in (*spec.overrides, *spec.domain) if o.startswith(("numerics.", "water.sound_speed"))]


def test_only_the_sound_speed_check_changes_a_numerical_parameter():
    assert CHECK_SPECS and STUDY_SPECS
    for spec in ALL_SPECS.values():
        load_case(spec.case, list(spec.all_overrides))  # every run, checks included, is a valid case
        numeric = _numeric(spec)
        assert numeric in ([], [C0_CHECK]), spec.dirname
        assert bool(numeric) == (spec.dirname in CHECK_SPECS) == ("_c0x2" in spec.dirname), spec.dirname


def test_the_sound_speed_check_doubles_the_bundled_c0_factor_and_changes_nothing_else():
    for spec in CHECK_SPECS.values():
        base = ALL_SPECS[spec.dirname.replace("_c0x2", "")]  # the checked run is itself a run of the plan
        assert c0_check_spec(base) == spec
        check = load_case(spec.case, list(spec.all_overrides)).model_dump()
        ref = load_case(base.case, list(base.all_overrides)).model_dump()
        assert check["numerics"]["c0_factor"] == pytest.approx(2.0 * ref["numerics"]["c0_factor"]), spec.dirname
        check["numerics"].pop("c0_factor")
        ref["numerics"].pop("c0_factor")
        assert check == ref, spec.dirname
    rule = load_case("wedge30").numerics.c0_factor
    assert C0_CHECK == f"numerics.c0_factor={2.0 * rule:g}"


def test_every_run_is_a_valid_bundled_case_with_one_numerical_setup():
    ref = None
    for spec in STUDY_SPECS.values():
        case = load_case(spec.case, list(spec.all_overrides))  # what `spec.command` runs
        assert case.numerics.dx == spec.dx
        setup = case.numerics.model_dump(exclude={"dx"})
        setup["sound_speed"] = case.water.sound_speed
        # gravity off in every impact; the elastic gate (a validation case of the coupling) is the water's
        # collapse under gravity itself
        setup["gravity"] = case.physics.gravity if spec.case != "elastic_gate" else 0.0
        ref = ref or setup
        assert setup == ref, spec.dirname


def test_a_run_directory_names_one_set_up():
    """Runs shared by studies are run once, by directory name: one name must never mean two set-ups."""
    for m in MODES.values():
        seen = {}
        for n in study_names():
            runs = runs_for(n, m)
            assert len({s.dirname for s in runs}) == len(runs), (m.name, n)  # no run listed twice
            for s in runs:
                assert seen.setdefault(s.dirname, s) == s, s.dirname


def _water(overrides: tuple[str, ...]) -> tuple[float, float]:
    d = dict(o.split("=") for o in overrides)
    return float(d["water.depth"]), float(d["tank.clearance"])


def _entry_angle(case) -> float | None:
    """The angle of a vertical entry of a plate or wedge (the shallow domain's criterion), None otherwise."""
    if case.motion.kind != "prescribed" or float(case.motion.vx) != 0.0 or case.body.shape not in ("plate",
                                                                                                    "wedge"):
        return None
    return float(case.body.alpha_deg if case.body.shape == "plate" else case.body.deadrise_deg)


def test_modes_run_in_open_water_and_check_it_in_a_larger_domain():
    q = MODES["quick"]
    assert q.domain == OPEN_WATER and q.big_domain == LARGER_WATER
    assert q.shallow_below == 30.0 and (q.shallow_domain, q.shallow_big_domain) == (SHALLOW_WATER,
                                                                                    SHALLOW_LARGER_WATER)
    for m in MODES.values():
        pairs = [(m.domain, m.domain_tag, m.big_domain, m.big_tag)]
        if m.shallow_below:
            pairs.append((m.shallow_domain, m.shallow_tag, m.shallow_big_domain, m.shallow_big_tag))
            assert _water(m.shallow_domain)[0] > _water(m.domain)[0]
        for dom, tag, big, big_tag in pairs:
            (depth, clear), (big_depth, big_clear) = _water(dom), _water(big)
            assert big_depth > depth and big_clear > clear
            assert (tag, big_tag) == (f"D{depth:g}", f"D{big_depth:g}")
            for h in m.ladder:  # the spacing divides the depths (the lattices of the two domains agree)
                assert abs(depth / h - round(depth / h)) < 1e-9 and abs(big_depth / h - round(big_depth / h)) < 1e-9
        big_runs = {s.dirname for s in bias_specs(m) if s.domain in (m.big_domain, m.shallow_big_domain)}
        for n in study_names():
            if n == "fsi":  # the coupled cases run in their own bundled tanks (the gate's is the experiment's)
                continue
            if n == "c3d":  # 3D over 2D in the same tank section: a ratio, not a force against theory; open
                continue   # water in 3D would cost ~20 times the particles (its confinement is not measured)
            for s in runs_for(n, m):
                case = load_case(s.case, list(s.all_overrides))
                angle = _entry_angle(case)
                shallow = angle is not None and angle < m.shallow_below
                dom, tag, big, big_tag = pairs[1] if shallow else pairs[0]
                assert (s.domain, s.domain_tag) in ((dom, tag), (big, big_tag)), s
                assert f"_{s.domain_tag}_dx" in s.dirname
                assert (case.water.depth, case.tank.clearance) == _water(s.domain), s.dirname
                if s.domain == big:  # the larger domain is the confinement check's only
                    assert s.dirname in big_runs and n in ("calpha", "resolution"), (n, s.dirname)


def test_bias_checks_are_the_bias_angles_plates_the_wedge_and_the_travelling_plate():
    assert not MODES["quick"].c0_pair and MODES["full"].c0_pair  # quick counts the seeded c0 bias instead
    for m in MODES.values():
        def pair(spec, m=m):
            return [c0_check_spec(spec)] if m.c0_pair else []
        plates = [s for a in BIAS_ANGLES for s in (plate_spec(a, m, big=True), *pair(plate_spec(a, m)))]
        assert bias_specs(m, wedge=False) == plates
        extra = [s for s in bias_specs(m) if s not in plates]
        # the 55/20 m/s plate gets the confinement check only
        assert extra == [wedge_spec(30.0, m, big=True), *pair(wedge_spec(30.0, m)), table2_spec(1, m, big=True)]
        assert all(s.dx == m.dx for s in bias_specs(m))


def test_the_calpha_study_makes_its_own_bias_checks():
    """``--only calpha`` can give a verdict: the three runs of each BIAS_ANGLES plate's biases (its study
    run, the larger domain, 2 x c0) are runs of the C_alpha study."""
    for m in (*MODES.values(), resolve_mode("quick", 0.008)):
        runs = runs_for("calpha", m)
        assert runs == [plate_spec(a, m) for a in m.angles] + bias_specs(m, wedge=False)
        for a in BIAS_ANGLES:
            pair = (c0_check_spec(plate_spec(a, m)),) if m.c0_pair else ()
            for s in (plate_spec(a, m), plate_spec(a, m, big=True), *pair):
                assert s in runs, (m.name, s.dirname)


def test_the_resolution_study_makes_every_run_of_its_checks():
    """``--only resolution`` reports complete checks: the study runs of the checked bodies are its runs."""
    for m in (*MODES.values(), resolve_mode("quick", 0.008)):
        runs = runs_for("resolution", m)
        for s in bias_specs(m):
            assert s in runs, s.dirname
        for s in (wedge_spec(30.0, m), *(plate_spec(a, m) for a in BIAS_ANGLES), table2_spec(1, m)):
            assert s in runs, (m.name, s.dirname)  # what the checks compare with


def test_the_ladder_refines_the_modes_ladder_cases():
    assert set(MODES["quick"].ladder_cases) == {"plate30", "wedge30"}
    for m in (*MODES.values(), resolve_mode("quick", 0.008)):
        assert set(m.ladder_cases) <= set(LADDER_CASES)
        for h in m.ladder:
            keys = ladder_keys(m, h)
            if h == m.dx or not m.ladder_cases:
                assert keys == list(LADDER_CASES), (m.name, h)
            else:
                assert keys == [k for k in LADDER_CASES if k in m.ladder_cases], (m.name, h)
            specs = ladder_specs(m, h)
            assert specs == [LADDER_CASES[k][1](m, h) for k in keys]
            assert all(s.dx == h and s.domain == m.domain_of(15.0 if s.key == "plate_a15" else None)[0]
                       for s in specs)
        runs = runs_for("resolution", m)
        ladder = [s for h in m.ladder for s in ladder_specs(m, h)]
        assert runs[:len(ladder)] == ladder
        assert set(runs) == {*ladder, *bias_specs(m), table2_spec(1, m)}
    quick = MODES["quick"]
    fine = [s.dirname for s in ladder_specs(quick, quick.ladder[1])]
    assert fine == [plate_spec(30.0, quick, quick.ladder[1]).dirname, wedge_spec(30.0, quick, quick.ladder[1]).dirname]


def test_table2_runs_have_the_papers_speeds_and_eq13_normal_speed():
    for i, (vx, vy, vn_paper, v0_paper, _, _) in enumerate(TABLE2):
        spec = runs_for("equivalence", MODES["quick"])[i]
        case = load_case(spec.case, list(spec.all_overrides))
        assert (case.motion.vx, case.motion.vy) == (vx, vy)
        a = math.radians(case.body.alpha_deg)
        assert vx * math.sin(a) + vy * math.cos(a) == pytest.approx(vn_paper, abs=0.006)  # Eq. 13
        assert vy + vx * math.tan(a) == pytest.approx(v0_paper, abs=0.006)  # Eq. 12


def test_modes_and_study_names_are_checked():
    assert resolve_mode("full").dx == 0.005
    assert resolve_mode("quick", 0.01).ladder == (0.01, 0.005)
    assert resolve_mode("quick", 0.02).ladder == (0.02, 0.01)
    with pytest.raises(InputError, match=r"--dx = 0.03 is outside the allowed range \(0, 0.02\]"):
        resolve_mode("quick", 0.03)  # coarser than any spacing measured
    with pytest.raises(InputError, match="mode 'slow'"):
        resolve_mode("slow")
    assert resolve_studies(["guided,calpha"]) == ["calpha", "guided"]
    with pytest.raises(InputError, match="'fig99'.*allowed: added_mass"):
        resolve_studies(["fig99"])


def test_plate_coarser_than_its_thickness_is_refused():
    with pytest.raises(InputError, match=r"numerics.dx = 0.04 m is coarser than body.thickness = 0.03 m"):
        load_case("plate30", ["numerics.dx=0.04"])


def test_reproduce_dx_reaches_the_3d_study_too():
    """`reproduce --dx` is the spacing of every run, the c3d study's 3D plates and flaperon included; without
    it each mode keeps its own 3D spacing."""
    from ditchsim.reproduce.plan import C3D_DX, C3D_FLAPERON_DX, c3d_specs

    for name in MODES:
        default = {s.dx for s in c3d_specs(MODES[name])}
        assert default <= {C3D_DX[name], C3D_FLAPERON_DX.get(name)}, name
        given = c3d_specs(resolve_mode(name, 0.008))
        assert given and {s.dx for s in given} == {0.008}, name
        assert all("_dx0.008" in s.dirname for s in given)


def test_every_plate_has_three_rows_of_particles_across_and_one_thickness_down_the_ladder():
    """2 h = 3 dx: a plate three spacings thick fills the kernel support across it. The ladder refines one body,
    so every plate of a mode's 2D studies (every rung, both domains, the checks) has the same thickness; full
    mode runs the bundled plates as they are. (The c3d study's 3D plates and their 2D references share their
    own spacing and thickness; C_3D is their ratio.)"""
    from ditchsim.reproduce.plan import PLATE_THICKNESS

    for m in (*MODES.values(), resolve_mode("quick", 0.02), resolve_mode("full", 0.008)):
        thick = set()
        for n in study_names():
            if n in ("c3d", "fsi"):
                continue
            for s in runs_for(n, m):
                case = load_case(s.case, list(s.all_overrides))
                if case.body.shape == "plate":
                    assert case.body.thickness >= 3.0 * s.dx - 1e-12, (m.name, s.dirname)
                    thick.add(case.body.thickness)
        assert len(thick) == 1, (m.name, thick)
        assert thick == {max(PLATE_THICKNESS, 3.0 * max(m.ladder))}, m.name
    assert all("body.thickness" not in o for n in study_names() for s in runs_for(n, MODES["full"])
               for o in s.overrides)


def test_the_coupled_runs_keep_their_own_spacing_unless_dx_is_given():
    """The quick mode's coarser water does not reach the coupled runs (the gate is 5 mm thick, at a fifth of
    the spacing); a finer ``reproduce --dx`` does."""
    from ditchsim.reproduce.plan import FSI_DX, fsi_specs

    for name, m in MODES.items():
        assert [s.dx for s in fsi_specs(m)] == [FSI_DX[name], round(FSI_DX[name] / 5.0, 6), FSI_DX[name]]
    assert [s.dx for s in fsi_specs(resolve_mode("quick", 0.008))] == [0.008, 0.0016, 0.008]
    assert [s.dx for s in fsi_specs(resolve_mode("quick", 0.02))] == [0.01, 0.002, 0.01]  # never coarser
