"""The case schema and loader: bundled cases, validation errors naming the key, overrides, round trips."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from ditchsim.cases import (
    bundled_path,
    case_hash,
    dump_case,
    list_cases,
    load_case,
    parse_override,
    validate_case,
)
from ditchsim.cases.schema import Case, section_model
from ditchsim.errors import InputError

REQUIRED_CASES = {"hydrostatic", "dambreak", "wedge30", "plate30", "plate30_inclined"}


def _sections():
    for name in Case.model_fields:
        yield name, section_model(name)


def test_required_cases_are_bundled():
    assert REQUIRED_CASES <= set(list_cases())


@pytest.mark.parametrize("name", list_cases())
def test_bundled_case_loads_and_round_trips(name):
    case = load_case(name)
    assert case.case.name == name and case.case.description
    again = validate_case(tomllib.loads(dump_case(case)))
    assert again == case


@pytest.mark.parametrize("name", list_cases())
def test_bundled_case_values_all_commented(name):
    # DualSPHysics style: every value in a case carries a comment (with its unit where it has one)
    for line in bundled_path(name).read_text().splitlines():
        s = line.strip()
        if "=" in s and not s.startswith("#"):
            assert "#" in s, f"{name}: uncommented value line {s!r}"


def test_every_key_is_documented():
    for section, model in _sections():
        assert issubclass(model, BaseModel)
        assert Case.model_fields[section].description
        for key, f in model.model_fields.items():
            assert f.description, f"{section}.{key} has no description"


def test_dambreak_is_the_peer_case():
    # DualSPHysics CaseDambreakVal2D (repository DualSPHysics/DualSPHysics, examples/main/01_DamBreak)
    c = load_case("dambreak")
    assert c.body.shape == "none"
    assert (c.tank.width, c.tank.height) == (4.0, 3.0)
    assert (c.water.column_width, c.water.depth) == (1.0, 2.0)
    assert c.numerics.dx == 0.01 and c.numerics.kernel == "wendland_c2"
    assert c.numerics.h_over_dx == pytest.approx(math.sqrt(2.0), abs=1e-4)
    assert c.numerics.artificial_viscosity == 0.02 and c.numerics.density_diffusion == 0.1
    # the peer's coefsound 20: c0 = 20 sqrt(2 g) = 88.4 m/s (the peer rounds its still-water height)
    assert c.water.sound_speed == 88.4
    assert c.water.sound_speed == pytest.approx(20 * math.sqrt(2 * 9.81), rel=5e-3)
    assert c.numerics.cfl == 0.2 and c.physics.gravity == 9.81


def test_paper_cases_match_the_paper():
    w = load_case("wedge30")
    assert (w.body.shape, w.body.deadrise_deg, w.motion.vx, w.motion.vy, w.physics.gravity) == \
        ("wedge", 30.0, 0.0, 10.0, 0.0)
    p = load_case("plate30")
    assert (p.body.shape, p.body.alpha_deg, p.motion.vx, p.motion.vy) == ("plate", 30.0, 0.0, 10.0)
    i = load_case("plate30_inclined")  # paper Fig. 11
    assert (i.body.alpha_deg, i.motion.vx, i.motion.vy) == (30.0, 55.0, 20.0)
    for c in (w, p, i):
        assert c.run.until_depth == pytest.approx(0.1)


def _err(tmp_path, text, overrides=()):
    f = tmp_path / "c.toml"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        load_case(f, overrides)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


MINIMAL = '[case]\nname = "t"\n[body]\nshape = "wedge"\n[run]\nuntil_depth = 0.1\n'


def test_minimal_case_takes_the_documented_defaults(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(MINIMAL)
    c = load_case(f)
    assert c.numerics.dx == 0.004 and c.numerics.h_over_dx == 1.5 and c.water.sound_speed == "auto"
    assert c.physics.gravity == 9.81 and c.run.snapshots == 20 and c.run.checkpoint_every_s == 60.0


def test_unknown_key_in_file_names_it_and_lists_allowed(tmp_path):
    msg = _err(tmp_path, MINIMAL.replace('shape = "wedge"', 'shape = "wedge"\ndeadrize_deg = 10'))
    assert "body.deadrize_deg" in msg and "deadrise_deg" in msg and "unknown key" in msg


def test_unknown_section_in_file(tmp_path):
    msg = _err(tmp_path, MINIMAL + "[solver]\nx = 1\n")
    assert "solver" in msg and "numerics" in msg


@pytest.mark.parametrize("drop,key", [('name = "t"\n', "case.name"), ('shape = "wedge"\n', "body.shape")])
def test_missing_key_names_it(tmp_path, drop, key):
    msg = _err(tmp_path, MINIMAL.replace(drop, ""))
    assert key in msg and "missing" in msg


@pytest.mark.parametrize("override,key", [
    ("numerics.dx=-0.01", "numerics.dx"),
    ("body.deadrise_deg=90", "body.deadrise_deg"),
    ("motion.vy=-1", "motion.vy"),
    ("numerics.cfl=1.5", "numerics.cfl"),
    ("numerics.kernel=gauss", "numerics.kernel"),
    ("water.sound_speed=fast", "water.sound_speed"),
    ("water.sound_speed=-5", "water.sound_speed"),
    ("run.snapshots=-1", "run.snapshots"),
    ("tank.height=0.2", "tank.height"),
    ("numerics.dx=0.2", "numerics.dx"),
])
def test_out_of_range_names_key_and_value(override, key):
    with pytest.raises(InputError) as e:
        load_case("wedge30", [override])
    msg = str(e.value)
    assert key in msg and override.split("=")[1] in msg and "\n" not in msg


def test_exactly_one_stop_criterion(tmp_path):
    assert "exactly one" in _err(tmp_path, MINIMAL.replace("until_depth = 0.1", ""))
    assert "exactly one" in _err(tmp_path, MINIMAL + "until_time = 1.0\n")
    c = load_case("wedge30", ["run.until_time=0.01"])  # setting one drops the other
    assert c.run.until_time == 0.01 and c.run.until_depth is None
    c = load_case("hydrostatic", ["run.until_time=0.5"])
    assert c.run.until_time == 0.5
    with pytest.raises(InputError, match="until_time"):
        load_case("hydrostatic", ["run.until_depth=0.1"])  # no body: only a time can stop the run


def test_until_depth_beyond_start_depth():
    with pytest.raises(InputError, match="start_depth"):
        load_case("wedge30", ["body.start_depth=0.2"])


@pytest.mark.parametrize("points,why", [
    ("[[0,0],[1,0]]", "at least 3"),
    ("[[0,0],[1,0],[2,0]]", "zero area"),
    ("[[0,0],[1,1],[1,0],[0,1]]", "cross"),
    ("[[0,0],[1,0],[0,0]]", "at least 3"),
])
def test_bad_polygons(points, why):
    with pytest.raises(InputError, match=why):
        load_case("wedge30", ["body.shape=polygon", f"body.points={points}"])


def test_good_polygon_and_closed_ring():
    c = load_case("wedge30", ["body.shape=polygon",
                              "body.points=[[-0.3, 0.17], [0, 0], [0.3, 0.17], [0, 0.2]]"])
    assert len(c.body.points) == 4
    assert validate_case(tomllib.loads(dump_case(c))) == c
    c = load_case("wedge30", ["body.shape=polygon", "body.points=[[0,0],[1,0],[0,1],[0,0]]"])
    assert len(c.body.points) == 3  # the repeated closing vertex is dropped
    with pytest.raises(InputError, match="body.points is required"):
        load_case("wedge30", ["body.shape=polygon"])


def test_motion_table_must_be_monotonic():
    ok = load_case("wedge30", ["motion.kind=table", "motion.table=[[0, 0, 10], [0.01, 0, 5]]"])
    assert ok.motion.table[1] == (0.01, 0.0, 5.0)
    assert validate_case(tomllib.loads(dump_case(ok))) == ok
    for table, why in [("[[0,0,10],[0,0,5]]", "increase strictly"), ("[[0,0,10]]", "at least 2"),
                       ("[[0.1,0,10],[0.2,0,5]]", "first table time"), ("[[0,0,10],[1,0,-5]]", ">= 0")]:
        with pytest.raises(InputError, match=why):
            load_case("wedge30", ["motion.kind=table", f"motion.table={table}"])
    with pytest.raises(InputError, match="motion.table is required"):
        load_case("wedge30", ["motion.kind=table"])
    with pytest.raises(InputError, match="mass_per_span is required"):
        load_case("wedge30", ["motion.kind=free_drop"])


def test_override_values_are_toml():
    assert parse_override("body.alpha_deg=15") == ("body", "alpha_deg", 15)
    assert parse_override("numerics.dx = 2e-3") == ("numerics", "dx", 0.002)
    assert parse_override("water.sound_speed=auto") == ("water", "sound_speed", "auto")
    assert parse_override('case.name="my run"') == ("case", "name", "my run")
    assert parse_override("numerics.shifting=true") == ("numerics", "shifting", True)
    assert parse_override("body.points=[[0,0],[1,0],[0,1]]")[2] == [[0, 0], [1, 0], [0, 1]]
    c = load_case("plate30", ["body.alpha_deg=15", "water.sound_speed=400", "numerics.shifting=true"])
    assert c.body.alpha_deg == 15.0 and isinstance(c.body.alpha_deg, float)
    assert c.water.sound_speed == 400.0 and c.numerics.shifting is True


@pytest.mark.parametrize("text,words", [
    ("body.alpha=15", ["body.alpha", "alpha_deg"]),
    ("bodies.alpha_deg=15", ["bodies", "numerics"]),
    ("alpha_deg=15", ["section.key"]),
    ("body.alpha_deg", ["section.key=value"]),
])
def test_bad_overrides_name_the_key(text, words):
    with pytest.raises(InputError) as e:
        load_case("plate30", [text])
    for w in words:
        assert w in str(e.value)


def test_unknown_case_name_lists_bundled():
    with pytest.raises(InputError, match="wedge30"):
        load_case("wedge31")
    with pytest.raises(InputError, match="does not exist"):
        load_case("nowhere/case.toml")


def test_case_hash_ignores_run_section_only():
    base = load_case("wedge30")
    assert case_hash(base) == case_hash(load_case("wedge30", ["run.until_depth=0.05", "run.snapshots=3"]))
    assert case_hash(base) != case_hash(load_case("wedge30", ["numerics.dx=0.005"]))
    assert case_hash(base) != case_hash(load_case("wedge30", ["motion.vy=5"]))
    # the neighbour list changes the cost, not the numbers (bit for bit: tests/sph/test_listed_passes.py); its
    # skin (the default) changes their rounding, and without the list there is no skin
    off = case_hash(load_case("wedge30", ["numerics.neighbour_list=false"]))
    assert off == case_hash(load_case("wedge30", ["numerics.neighbour_skin=0"]))
    assert off == case_hash(load_case("wedge30", ["numerics.neighbour_list=false", "numerics.neighbour_skin=0.5"]))
    assert base.numerics.neighbour_skin > 0.0 and case_hash(base) != off
    assert case_hash(base) != case_hash(load_case("wedge30", ["numerics.neighbour_skin=0.5"]))
    # 3D has no list and no skin: its hash is the one it had before the skin existed
    three = ["case.dimension=3", "body.span=0.1"]
    hashes = {case_hash(load_case("plate30", [*three, *skin])) for skin in ([], ["numerics.neighbour_skin=0"],
                                                                             ["numerics.neighbour_skin=0.5"])}
    assert len(hashes) == 1


def test_reference_lists_every_key_with_its_range():
    from ditchsim.cases.schema import reference

    rows = {r[0]: r for r in reference()}
    assert len(rows) == sum(len(m.model_fields) for _, m in _sections())
    key, default, unit, allowed, desc = rows["numerics.dx"]
    assert (default, unit) == ("0.004", "m") and "> 0" in allowed and desc
    assert rows["body.shape"][1] == "required" and "'polygon'" in rows["body.shape"][3]
    assert "'auto'" in rows["water.sound_speed"][3] and "number" in rows["water.sound_speed"][3]


def test_unused_keys_are_reported():
    from ditchsim.cases import unused_keys

    for name in list_cases():
        assert unused_keys(name) == [], name  # bundled cases only say what they use
    assert unused_keys("plate30", ["body.shape=wedge"]) == ["body.alpha_deg", "body.length", "body.thickness"]
    assert unused_keys("wedge30", ["motion.mass_per_span=50"]) == ["motion.mass_per_span"]
    assert unused_keys("hydrostatic", ["motion.vy=3"]) == ["motion.vy"]
    # [structure] keys of the other flexible body, and the one-way run's keys in an SPH run
    assert unused_keys("elastic_gate", ["structure.c_sigma=3"]) == ["structure.c_sigma"]
    assert unused_keys("flaperon_guided_fsi", ["structure.youngs_modulus=1e9", "loads.c_alpha=0.7"]) == \
        ["structure.youngs_modulus", "loads.c_alpha"]
    # a one-way section run has no SPH water: the tank, numerics (but dx) and physics keys set with --set are
    # unused (the file's own serve its SPH run)
    assert unused_keys("flaperon_guided_fsi", command="structure") == []
    sets = ["numerics.cfl=0.1", "tank.width=3", "physics.gravity=0", "numerics.dx=0.004", "water.density=1025",
            "run.until_depth=0.05", "run.snapshots=5"]
    assert set(unused_keys("flaperon_guided_fsi", sets, command="structure")) == \
        {"numerics.cfl", "tank.width", "physics.gravity"}


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=1e-5, max_value=0.125, allow_nan=False))
def test_override_float_round_trips_exactly(dx):
    c = load_case("wedge30", [f"numerics.dx={dx!r}"])
    assert c.numerics.dx == dx
    assert validate_case(tomllib.loads(dump_case(c))).numerics.dx == dx


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 12), st.floats(0.01, 2.0), st.booleans())
def test_regular_polygons_are_valid_either_way_round(n, r, clockwise):
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False) * (-1 if clockwise else 1)
    pts = [[float(r * np.cos(a)), float(r * np.sin(a)) + r] for a in ang]
    c = load_case("wedge30", ["body.shape=polygon", f"body.points={pts}"])
    assert len(c.body.points) == n


def test_docs_case_reference_is_in_sync_with_the_schema():
    from pathlib import Path

    from ditchsim.cases.schema import Case, reference_markdown

    doc = (Path(__file__).resolve().parents[2] / "docs" / "cases.md").read_text()
    assert reference_markdown() in doc
    # and every key of every section is in it
    for section in Case.model_fields:
        for key in section_model(section).model_fields:
            assert f"`{section}.{key}`" in doc


def test_loads_section_is_for_the_flaperon_only():
    """[loads] is the theory pressure of a one-way flaperon section run; on another body it is refused."""
    from ditchsim.cases import load_case
    from ditchsim.errors import InputError

    assert load_case("flaperon_guided_fsi", ["loads.c_alpha=0.65"]).loads.c_alpha == 0.65
    with pytest.raises(InputError, match=r"\[loads\] section applies to body.shape = 'flaperon' only"):
        load_case("plate30", ["loads.distribution=uniform"])


@pytest.mark.parametrize("override,key", [
    ("motion.vy=true", "motion.vy"),  # lax mode would run at 1 m/s
    ("numerics.dx=true", "numerics.dx"),
    ('numerics.dx="0.01"', "numerics.dx"),
    ('run.snapshots="3"', "run.snapshots"),
    ("numerics.shifting=1", "numerics.shifting"),
    ('numerics.shifting="yes"', "numerics.shifting"),
])
def test_a_value_of_the_wrong_kind_is_refused_not_converted(override, key):
    from ditchsim.cases import load_case
    from ditchsim.errors import InputError

    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        load_case("plate30", [override])


@pytest.mark.parametrize("override", ["tank.width=auto", "tank.span=auto", "numerics.pressure_floor=none",
                                      "water.sound_speed=auto", "water.sound_speed=300", "numerics.shifting=true",
                                      "run.snapshots=3", "motion.vy=5"])
def test_the_words_and_numbers_a_key_takes_still_pass(override):
    from ditchsim.cases import load_case

    load_case("plate30", [override])


@pytest.mark.parametrize("override,key,shown", [
    ("structure.flaperon={t_ply=true}", "structure.flaperon.t_ply", "True"),  # lax mode took it as a 1 m ply
    ('structure.flaperon={t_ply="0.3e-3"}', "structure.flaperon.t_ply", "'0.3e-3'"),
    ("structure.flaperon={n_ply=true}", "structure.flaperon.n_ply", "True"),
    ('structure.flaperon={n_ply="6"}', "structure.flaperon.n_ply", "'6'"),
    ("structure.flaperon={chord=false}", "structure.flaperon.chord", "False"),
    ("structure.flaperon={ply_angles_deg=[true, 0]}", "structure.flaperon.ply_angles_deg", "[True, 0]"),
    ('structure.flaperon={ply_angles_deg=["45"]}', "structure.flaperon.ply_angles_deg", "['45']"),
    ("structure.flaperon={ply_material=true}", "structure.flaperon.ply_material", "True"),
])
def test_a_nested_table_refuses_the_wrong_kind_naming_its_dotted_key(override, key, shown):
    """structure.flaperon is a table in [structure]: its keys refuse a value of the wrong kind as the section
    keys do (test_a_value_of_the_wrong_kind_is_refused_not_converted), and the message names the key inside
    it and the value as given."""
    with pytest.raises(InputError) as e:
        load_case("flaperon_guided_fsi", [override])
    msg = str(e.value)
    assert f"{key} = {shown}" in msg and "\n" not in msg


@pytest.mark.parametrize("name,override,key", [
    ("elastic_gate", "structure.clamped=[true]", "structure.clamped"),  # lax mode: vertex 1
    ("wedge30", "body.shape=polygon", "body.points"),
    ("wedge30", "motion.kind=table", "motion.table"),
    ("dambreak", 'tank.baffles=[[0, 0, 0.1, "0.2"]]', "tank.baffles"),
])
def test_every_item_of_a_list_key_refuses_the_wrong_kind(name, override, key):
    sets = {"body.points": ["body.points=[[0,0],[1,0.2],[true,0.2]]"],
            "motion.table": ['motion.table=[[0,0,10],["1",0,5]]']}.get(key, [])
    with pytest.raises(InputError) as e:
        load_case(name, [override, *sets])
    msg = str(e.value)
    assert f"{key} = " in msg and "item [" in msg and "\n" not in msg


def test_a_nested_table_names_an_unknown_key_and_its_allowed_keys():
    from dataclasses import fields

    from ditchsim.bodies.flaperon import FlaperonParameters

    with pytest.raises(InputError) as e:
        load_case("flaperon_guided_fsi", ["structure.flaperon={t_plies = 0.3e-3}"])
    msg = str(e.value)
    assert "unknown key structure.flaperon.t_plies" in msg and "\n" not in msg
    # the table's keys are the section's parameters, less the angle (body.alpha_deg) and the notes
    wanted = {f.name for f in fields(FlaperonParameters)} - {"alpha_deg", "notes"}
    allowed = msg.split("allowed in structure.flaperon: ")[1].rstrip(")").split(", ")
    assert set(allowed) == wanted
    with pytest.raises(InputError, match=r"structure\.flaperon\.alpha_deg.*body\.alpha_deg"):
        load_case("flaperon_guided_fsi", ["structure.flaperon={alpha_deg = 20}"])


def test_a_nested_table_takes_its_values_of_the_right_kind_unchanged():
    c = load_case("flaperon_guided_fsi", ["structure.flaperon={te_spar_x = 0.7, t_ply = 0.35e-3, n_ply = 8, "
                                          "ply_angles_deg = [45, 0, 45], ply_material = 'carbon_fabric'}"])
    assert c.structure.flaperon == {"te_spar_x": 0.7, "t_ply": 0.35e-3, "n_ply": 8,
                                    "ply_angles_deg": [45.0, 0.0, 45.0], "ply_material": "carbon_fabric"}
    assert validate_case(tomllib.loads(dump_case(c))) == c


def test_every_bundled_sweep_point_loads():
    from ditchsim.sweeps.spec import build_points, bundled_sweeps, load_spec

    for name in bundled_sweeps():
        assert build_points(load_spec(name)), name


def test_a_dotted_key_of_a_table_on_the_command_line_says_how_to_set_it():
    """The errors name structure.flaperon.t_ply; typed as --set structure.flaperon.t_ply=..., the answer is the
    table form, which then loads."""
    with pytest.raises(InputError) as e:
        load_case("flaperon_guided_fsi", ["structure.flaperon.t_ply=0.35e-3"])
    msg = str(e.value)
    form = msg.split("--set '")[2].split("'")[0]
    assert form == "structure.flaperon={t_ply = 0.35e-3}" and "\n" not in msg
    assert load_case("flaperon_guided_fsi", [form]).structure.flaperon == {"t_ply": 0.35e-3}
