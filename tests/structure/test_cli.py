"""``ditchsim structure CASE``: the one-way section run of a flaperon case of the one case schema; outputs
with units, first-failure report, one-line errors."""

import csv
import json
import re

import pytest

from ditchsim.cases import list_cases, load_case
from ditchsim.cli import main
from ditchsim.errors import InputError


def run_cli(args, capsys):
    try:
        main(args)
        code = 0
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_bundled_case_is_the_paper_guided_ditching():
    from ditchsim.coupling.strip import flaperon_parts

    assert "flaperon_guided_fsi" in list_cases()
    c = load_case("flaperon_guided_fsi")
    assert (c.motion.vx, c.motion.vy) == (68.42, 10.16)
    params, opt = flaperon_parts(c, mesh_rule=False)
    assert params.alpha_deg == 30.0 == c.body.alpha_deg
    assert opt.element_size == c.numerics.dx  # element_length = "auto"


def test_structure_command_writes_run_directory(tmp_path, capsys):
    out = tmp_path / "run"
    code, stdout, err = run_cli(["structure", "flaperon_guided_fsi", "--set", "run.until_depth=0.016",
                                 "--set", "run.snapshots=4", "--set", "structure.flaperon={te_spar_x = 0.74}",
                                 "--set", "numerics.cfl=0.1", "--out", str(out)], capsys)
    assert code in (0, None)
    # the SPH numerics mean nothing without water: a note names the one set
    assert err == "note: not used by a one-way section run (no SPH water): numerics.cfl\n"
    assert "first ply failure" in stdout and "trailing-edge spar" in stdout
    for name in ("case.resolved.toml", "history.csv", "chord.csv", "summary.json", "section.pvd",
                 "plots/chord.png", "plots/history.png", "snapshots/section_0000.vtu"):
        assert (out / name).is_file(), name
    with open(out / "history.csv") as fh:
        header = next(csv.reader(fh))
    assert header[:3] == ["time [s]", "depth [m]", "Fn [N/m]"]
    with open(out / "chord.csv") as fh:
        header = next(csv.reader(fh))
    assert "chord_x [m]" in header and "failure_index [-]" in header and "d1 [-]" in header
    summ = json.loads((out / "summary.json").read_text())
    assert summ["first_ply_failure"]["chord_x"] is not None
    # the resolved case reloads to the same case; the summary spells out every flaperon value
    again = load_case(str(out / "case.resolved.toml"))
    assert again.run.until_depth == pytest.approx(0.016)
    assert again.structure.flaperon == {"te_spar_x": 0.74}
    assert summ["flaperon"]["te_spar_x"] == 0.74 and summ["flaperon"]["ply_angles_deg"] == [45.0, 0.0, 45.0]
    # the VTU snapshots open in meshio with the chordwise fields as cell data
    import meshio

    mesh = meshio.read(out / "snapshots" / "section_0000.vtu")
    assert {"failure_index", "d1", "eroded"} <= set(mesh.cell_data)
    assert len(mesh.cells[0].data) == summ["n_elements"]


@pytest.mark.parametrize("args,key", [
    (["structure", "no_such_case"], "no_such_case"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.c_sigma=9"], "structure.c_sigma"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.flaperon={te_spar_x = 2.0}"], "te_spar_x"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.flaperon={t_ply = 0}"], "structure.flaperon.t_ply"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.flaperon={alpha_deg = 20}"], "body.alpha_deg"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.nonsense=1"], "nonsense"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.flaperon={nonsense = 1}"], "nonsense"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.te_closure_height=0.2"], "te_closure_height"),
    (["structure", "flaperon_guided_fsi", "--set", "structure.element_length=0.2"], "structure.element_length"),
    (["structure", "flaperon_guided_fsi", "--set", "loads.c_alpha=-1"], "loads.c_alpha"),
    (["structure", "flaperon_guided_fsi", "--set", "loads.distribution=parabolic"], "loads.distribution"),
    (["structure", "flaperon_guided_fsi", "--set", "motion.vy=0"], "motion.vy"),
    (["structure", "flaperon_guided_fsi", "--set", "body.start_depth=0.01"], "body.start_depth"),
    (["structure", "plate30"], "body.shape"),
    (["structure", "elastic_gate"], "body.shape"),
])
def test_bad_input_is_one_line_exit_2(args, key, capsys, tmp_path):
    code, _, err = run_cli(args + ["--out", str(tmp_path / "x")], capsys)
    assert code == 2
    assert key in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_nested_key_of_the_wrong_kind_stops_the_command(capsys, tmp_path):
    """structure.flaperon={t_ply=true} once ran with 1 m plies and reported "no ply failure"."""
    out = tmp_path / "x"
    code, stdout, err = run_cli(["structure", "flaperon_guided_fsi", "--set", "structure.flaperon={t_ply=true}",
                                 "--set", "run.until_depth=0.002", "--out", str(out)], capsys)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "structure.flaperon.t_ply = True" in err and "not a number" in err
    assert stdout == "" and not out.exists()


def test_an_output_interval_below_the_solver_step_is_refused(capsys, tmp_path):
    """An output every 1e-12 s cannot be: the solver writes at its steps. The message states the step as the
    least interval, and that interval runs."""
    from ditchsim.structure.run_section import plan_section

    code, _, err = run_cli(["structure", "flaperon_guided_fsi", "--set", "structure.output_interval=1e-12",
                            "--set", "run.until_depth=0.002", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "structure.output_interval = 1e-12 s" in err and "time step" in err
    plan = plan_section(load_case("flaperon_guided_fsi", ["run.until_depth=0.002"]))
    least = float(re.search(r"allowed: (\S+) s to 1 s", err).group(1))
    assert plan.dt <= least < plan.dt * (1 + 1e-3)  # the step, rounded up as printed: the printed value passes
    plan_section(load_case("flaperon_guided_fsi", ["run.until_depth=0.002", f"structure.output_interval={least}"]))
    plan_section(load_case("flaperon_guided_fsi", ["run.until_depth=0.002", f"structure.output_interval={plan.dt}"]))
    # at any speed: here the step printed to 4 figures is below the step itself (5.698006e-07 s)
    sets = ["motion.vy=9.0", "run.until_depth=0.002"]
    code, _, err = run_cli(["structure", "flaperon_guided_fsi", *(a for kv in sets for a in ("--set", kv)), "--set",
                            "structure.output_interval=1e-12", "--out", str(tmp_path / "y")], capsys)
    least = float(re.search(r"allowed: (\S+) s to 1 s", err).group(1))
    plan_section(load_case("flaperon_guided_fsi", [*sets, f"structure.output_interval={least}"]))
    with pytest.raises(InputError, match="structure.output_interval"):
        plan_section(load_case("flaperon_guided_fsi", ["run.until_depth=0.002",
                                                       f"structure.output_interval={plan.dt / 2}"]))


def test_a_run_beyond_the_work_bound_is_refused_before_it_starts():
    """At motion.vy = 1e-4 m/s the trailing edge takes 1200 s to 12 cm: some 2e9 solver steps. Refused, naming
    the keys that set the work, instead of running for days."""
    from ditchsim.structure.run_section import MAX_WORK, plan_section

    base = plan_section(load_case("flaperon_guided_fsi"))
    frame = base.section.frame
    assert base.n_steps * frame.n_elements * frame.n_points_max < MAX_WORK / 50  # the bundled run is far inside
    with pytest.raises(InputError) as e:
        plan_section(load_case("flaperon_guided_fsi", ["motion.vy=1e-4"]))
    msg = str(e.value)
    assert "run.until_depth = 0.12 m" in msg and "motion.vy = 0.0001 m/s" in msg
    assert "structure.element_length" in msg and "\n" not in msg


@pytest.mark.parametrize("sets,words", [
    (["structure.flaperon={t_ply=1e9}"], ["structure.flaperon.t_ply", "less than or equal to 100"]),  # ran hours
    (["structure.flaperon={t_ply=1.0}"], ["structure.flaperon", "t_ply", "0.1 m"]),
    (["structure.spar_plies=1000"], ["structure.spar_plies", "0.12 m"]),
    (["structure.flaperon={w=1.5}"], ["structure.flaperon.w = 1.5 m", "chord"]),
    (["structure.fastener_zone=0.5"], ["structure.fastener_zone = 0.5 m", "0.06 m"]),
    (["structure.element_length=5e-5"], ["structure.element_length = 5e-05 m", "elements"]),
])
def test_thicknesses_and_lengths_beyond_the_section_stop_the_command_at_once(sets, words, tmp_path):
    """In a subprocess with a time limit: before, these ran (a 1e9 m ply for some 2e8 solver steps)."""
    import subprocess
    import sys

    args = [sys.executable, "-m", "ditchsim", "structure", "flaperon_guided_fsi", "--out", str(tmp_path / "x")]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    for w in words:
        assert w in r.stderr, (w, r.stderr)
    assert not (tmp_path / "x").exists()


def test_a_3d_flaperon_case_is_named_as_no_structure_case(capsys, tmp_path):
    """flaperon3d_guided is a rigid flaperon in 3D SPH water: the one-way section run says so (it asked to
    refine a mesh that case does not have)."""
    code, _, err = run_cli(["structure", "flaperon3d_guided", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "case.dimension = 3" in err and "rigid" in err and "flaperon_guided_fsi" in err
    assert "crack-band" not in err


@pytest.mark.parametrize("sets,key", [
    (["numerics.dx=0.02"], "structure.element_length = 'auto' (numerics.dx = 0.02 m)"),
    (["structure.element_length=0.02"], "structure.element_length = 0.02 m"),
])
def test_an_element_beyond_the_crack_band_names_the_keys_that_set_it(sets, key, capsys, tmp_path):
    """The crack-band limit of the plies, 2 G_f Q11 / X^2 (about 1.1 cm for the carbon fabric), is stated with
    the case keys that set the element length and their values; the limit it states is the one that holds."""
    import re

    from ditchsim.structure.run_section import plan_section

    args = ["structure", "flaperon_guided_fsi", "--out", str(tmp_path / "x")]
    for s in sets:
        args += ["--set", s]
    code, _, err = run_cli(args, capsys)
    assert code == 2 and err.count("\n") == 1
    assert key in err and "crack-band" in err
    lim = float(re.search(r"below ([0-9.e+-]+) m$", err.strip()).group(1))
    assert 0.010 < lim < 0.012
    short = ["run.until_depth=0.001"]
    plan_section(load_case("flaperon_guided_fsi", [*short, f"structure.element_length={0.99 * lim}"]))
    with pytest.raises(InputError, match="crack-band"):
        plan_section(load_case("flaperon_guided_fsi", [*short, f"structure.element_length={1.01 * lim}"]))


def test_structure_never_writes_over_what_it_did_not_make(tmp_path, capsys):
    """--out of a one-way run: a new or empty directory or an earlier one-way run's; an SPH run's directory,
    a folder of the user's files and a file are refused in one line before any work, and keep every byte."""
    args = ["structure", "flaperon_guided_fsi", "--set", "run.until_depth=0.004", "--set", "run.snapshots=2"]
    sph = tmp_path / "sph"
    (sph / "checkpoints").mkdir(parents=True)
    for name, text in (("forces.csv", "t [s],Fy [N/m]\n0,1\n"), ("case.resolved.toml", "[case]\n"),
                       ("summary.json", "{}")):
        (sph / name).write_text(text)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    afile = tmp_path / "afile"
    afile.write_text("x")
    for target, what in ((sph, "SPH run"), (mine, "holds files"), (afile, "not a directory")):
        before = {p: p.read_bytes() for p in [target, *target.rglob("*")] if p.is_file()}
        code, _, err = run_cli([*args, "--out", str(target)], capsys)
        assert code == 2 and what in err and err.count("\n") == 1 and "Traceback" not in err
        assert {p: p.read_bytes() for p in [target, *target.rglob("*")] if p.is_file()} == before
    out = tmp_path / "run"
    assert run_cli([*args, "--out", str(out)], capsys)[0] in (0, None)
    (out / "snapshots" / "section_0099.vtu").write_text("an earlier run's")
    assert run_cli([*args, "--out", str(out)], capsys)[0] in (0, None)  # an earlier one-way run: written again
    assert not (out / "snapshots" / "section_0099.vtu").exists()
    assert (out / "snapshots" / "section_0000.vtu").is_file()


def test_a_failed_rerun_keeps_the_earlier_run_whole_and_a_bad_out_is_refused_first(tmp_path, capsys, monkeypatch):
    args = ["structure", "flaperon_guided_fsi", "--set", "run.until_depth=0.004", "--set", "run.snapshots=3"]
    out = tmp_path / "run"
    assert run_cli([*args, "--out", str(out)], capsys)[0] in (0, None)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert len([p for p in before if p.suffix == ".vtu"]) >= 2
    from ditchsim.errors import SimulationError
    from ditchsim.structure import run_section as rs

    def blow_up(case, plan):
        raise SimulationError("non-finite displacement at step 7")

    monkeypatch.setattr(rs, "run_section", blow_up)
    code, _, err = run_cli([*args, "--out", str(out)], capsys)
    assert code != 0 and "non-finite" in err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # the earlier run, whole
    afile = tmp_path / "afile"
    afile.write_text("x")
    called = []
    monkeypatch.setattr(rs, "run_section", lambda case, plan: called.append(1))
    code, _, err = run_cli([*args, "--out", str(afile / "sub")], capsys)
    assert code == 2 and "is a file, not a directory" in err and not called  # refused before any work


@pytest.mark.parametrize("kv, key", [("structure.flaperon={chord=1e308}", "structure.flaperon.chord"),
                                     ("structure.flaperon={span=1e300}", "structure.flaperon.span"),
                                     ("structure.flaperon={n_ply=100000}", "structure.flaperon.n_ply"),
                                     ("structure.dt_safety=5e-324", "structure.dt_safety")])
def test_huge_sections_and_vanishing_steps_are_one_line_not_an_overflow(kv, key, tmp_path, capsys):
    code, _, err = run_cli(["structure", "flaperon_guided_fsi", "--set", kv, "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and key in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "x").exists()
