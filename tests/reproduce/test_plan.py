"""The reproduction's runs: ordinary bundled cases, one numerical set-up, rerunnable alone."""

from __future__ import annotations

import math

import pytest

from ditchsim.cases import load_case
from ditchsim.errors import InputError
from ditchsim.reproduce.plan import MODES, TABLE2, runs_for, study_names
from ditchsim.reproduce.report import resolve_mode, resolve_studies

ALL_SPECS = {s.dirname: s for m in MODES.values() for n in study_names() for s in runs_for(n, m)}
STUDY_SPECS = {s.dirname: s for m in MODES.values() for n in study_names() if n != "resolution"
               for s in runs_for(n, m)}


def test_only_the_sound_speed_check_changes_a_numerical_parameter():
    from ditchsim.reproduce.plan import C0_CHECK

    for spec in ALL_SPECS.values():
        load_case(spec.case, list(spec.all_overrides))  # every run, checks included, is a valid case
        numeric = [o for o in spec.overrides if o.startswith(("numerics.", "water.sound_speed"))]
        assert numeric in ([], [C0_CHECK]), spec.dirname
        assert not numeric or spec.dirname not in STUDY_SPECS


def test_every_run_is_a_valid_bundled_case_with_one_numerical_setup():
    ref = None
    for spec in STUDY_SPECS.values():
        case = load_case(spec.case, list(spec.all_overrides))  # what `spec.command` runs
        assert case.numerics.dx == spec.dx
        setup = case.numerics.model_dump(exclude={"dx"})
        setup["sound_speed"] = case.water.sound_speed
        setup["gravity"] = case.physics.gravity
        ref = ref or setup
        assert setup == ref, spec.dirname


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
    with pytest.raises(InputError, match="--dx"):
        resolve_mode("quick", 0.02)  # coarser than the plates' thickness
    with pytest.raises(InputError, match="mode 'slow'"):
        resolve_mode("slow")
    assert resolve_studies(["guided,calpha"]) == ["calpha", "guided"]
    with pytest.raises(InputError, match="'fig99'.*allowed: added_mass"):
        resolve_studies(["fig99"])


def test_plate_coarser_than_its_thickness_is_refused():
    with pytest.raises(InputError, match=r"numerics.dx = 0.04 m is coarser than body.thickness = 0.03 m"):
        load_case("plate30", ["numerics.dx=0.04"])
