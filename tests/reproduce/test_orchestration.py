"""``ditchsim reproduce`` orchestration with the solver's test double: finished runs are reused, not
re-simulated; a failed run is reported and the rest go on; an interrupted run resumes; a changed case
re-simulates and says so."""

from __future__ import annotations

import dataclasses
import json

import pytest

from ditchsim.cli import main
from ditchsim.reproduce import reproduce
from ditchsim.reproduce.plan import MODES, plate_spec, runs_for
from ditchsim.reproduce.runner import ensure_run
from ditchsim.sph import run as run_mod
from ditchsim.sph.run import run_case
from tests.cli.test_run_loop import FakeSimulation


class _FailsAt20(FakeSimulation):
    """The double, blowing up for the 20 degree plate only."""

    def health(self):
        if self.case.body.alpha_deg == 20.0 and self.step_count >= 5:
            from ditchsim.errors import SimulationError

            raise SimulationError(f"step {self.step_count}: density out of bounds (test double)")


@pytest.fixture
def fake20(monkeypatch):
    monkeypatch.setattr(run_mod, "_simulation_class", lambda: _FailsAt20)
    return _FailsAt20


A20 = plate_spec(20.0, MODES["quick"]).dirname  # the run the double blows up
A30 = plate_spec(30.0, MODES["quick"]).dirname


def _mtimes(root):
    return {p: p.stat().st_mtime_ns for p in root.rglob("forces.csv")}


def test_failed_run_is_reported_the_rest_go_on_and_runs_are_reused(fake20, tmp_path):
    res = reproduce(tmp_path, "quick", ["calpha"], progress=False)
    status = {o.spec.dirname: o.status for o in res.outcomes}
    assert status.pop(A20) == "failed"
    n_runs = len(runs_for("calpha", MODES["quick"]))  # the angles and the bias checks
    assert set(status.values()) == {"ran"} and len(status) == n_runs - 1
    text = res.report.read_text()
    assert A20 in text and "density out of bounds" in text
    assert "## C_alpha from our SPH" in text and "## Runs" in text
    # the title names only the paper's sections the studies run (calpha: IV-VI, not the coupling's IX-X)
    assert text.splitlines()[0].endswith("Sections IV-VI")
    before = _mtimes(tmp_path / "runs")
    again = reproduce(tmp_path, "quick", ["calpha"], progress=False)
    st2 = {o.spec.dirname: o.status for o in again.outcomes}
    assert st2.pop(A20) == "failed"  # deterministic: not retried unless asked
    assert set(st2.values()) == {"reused"}
    assert _mtimes(tmp_path / "runs") == before  # nothing re-simulated
    meta = json.loads((tmp_path / "report.json").read_text())
    assert meta["runs"][A30]["status"] == "reused"


def test_cli_exit_code_1_when_a_run_failed(fake20, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--only", "calpha", "--out", str(tmp_path), "--no-progress"])
    assert exc.value.code == 1
    assert A20 in capsys.readouterr().err


def test_interrupted_run_resumes_and_changed_case_reruns(fake, tmp_path):
    spec = plate_spec(30.0, MODES["quick"])
    from ditchsim.cases import load_case

    run_case(load_case(spec.case, list(spec.all_overrides)), tmp_path / spec.dirname, progress=False,
             max_steps=7)
    o = ensure_run(spec, tmp_path, progress=False)
    assert o.status == "resumed" and o.ok
    assert ensure_run(spec, tmp_path, progress=False).status == "reused"
    # the same directory holding another case (here: other speeds) is re-simulated, and the outcome says so
    other = dataclasses.replace(spec, overrides=("motion.vy=12.0",))
    o2 = ensure_run(other, tmp_path, progress=False)
    assert o2.status == "rerun" and "changed" in o2.message


@pytest.mark.parametrize("args,key", [
    (["reproduce", "--quick", "--full"], "--quick and --full"),
    (["reproduce", "--only", "fig99"], "fig99"),
    (["reproduce", "--dx", "0.05"], "--dx"),
])
def test_bad_reproduce_input_is_one_line_exit_2(args, key, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0]


def test_list_names_every_study_with_its_runs(capsys):
    from ditchsim.reproduce.plan import STUDIES

    main(["reproduce", "--list"])
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == [st.name for st in STUDIES]
    assert "Table 1, Eq. 10" in out[2]
    for line, st in zip(out, STUDIES, strict=True):  # the runs of the default (quick) mode
        assert f" {len(runs_for(st.name, MODES['quick']))} runs " in line, line


def _boom(ctx, sec):
    raise RuntimeError("synthetic analysis failure\nsecond line of the message")


def test_a_study_that_raises_is_reported_failed_and_the_others_go_on(fake, tmp_path, monkeypatch, capsys):
    from ditchsim.reproduce import studies

    monkeypatch.setitem(studies.STUDY_FUNCTIONS, "guided", _boom)
    res = reproduce(tmp_path, "quick", ["calpha", "guided"], progress=False)
    assert not res.failed_runs
    assert [s.name for s in res.failed_studies] == ["guided"]
    assert res.failed_studies[0].error == "RuntimeError: synthetic analysis failure"  # one line
    text = res.report.read_text()
    assert "**1 of 2 studies failed**: guided (`RuntimeError: synthetic analysis failure`)" in text
    assert "**This study failed**: its analysis raised `RuntimeError: synthetic analysis failure`" in text
    assert "| 30 | " in text  # the C_alpha study still reported its table
    meta = json.loads((tmp_path / "report.json").read_text())
    assert meta["failed_studies"] == {"guided": "RuntimeError: synthetic analysis failure"}
    assert "c_alpha_30" in meta["metrics"]["calpha"]
    with pytest.raises(SystemExit) as exc:  # the runs are reused; the study fails again: exit code 1
        main(["reproduce", "--only", "calpha,guided", "--out", str(tmp_path), "--no-progress"])
    assert exc.value.code == 1
    assert "study guided failed (in the report): RuntimeError: synthetic analysis failure" in capsys.readouterr().err


@pytest.mark.parametrize("mode", ["quick", "full"])
def test_setup_lists_what_differs_between_the_runs_and_the_gravity_of_their_cases(fake, tmp_path, mode):
    from collections import Counter

    from ditchsim.cases import load_case
    from ditchsim.reproduce.plan import C0_CHECK

    quick = MODES[mode]
    specs = runs_for("calpha", quick)  # the angles' plates and their bias checks
    res = reproduce(tmp_path, mode, ["calpha"], progress=False)
    text = res.report.read_text()
    lines = text.splitlines()
    assert f"physics.gravity = 0 m/s^2 in all {len(specs)} completed runs." in text
    # the sound-speed checks change c0 on purpose: the other runs still share one set-up, the rule's
    assert "## Numerical set-up (one for every study)" in text and "WARNING" not in text
    assert f"| numerics.c0_factor | {load_case('wedge30').numerics.c0_factor} |" in lines
    alphas = Counter(f"{load_case(s.case, list(s.all_overrides)).body.alpha_deg:g}" for s in specs)
    assert set(alphas) == {f"{a:g}" for a in quick.angles}
    row = next(ln for ln in lines if ln.startswith("| body.alpha_deg |"))
    assert all(f"{a} ({n})" in row for a, n in alphas.items()), row
    checks = [s for s in specs if C0_CHECK in s.overrides]
    assert bool(checks) == quick.c0_pair  # the quick mode runs no sound-speed pair
    rows = [ln for ln in lines if ln.startswith("| numerics.c0_factor |") and "(" in ln]
    if checks:
        assert f"{C0_CHECK.split('=')[1]} ({len(checks)})" in rows[0] and all(s.dirname in rows[0] for s in checks)
    else:
        assert not rows
    row = next(ln for ln in lines if ln.startswith("| domain |"))
    domains = Counter(s.domain for s in specs)  # the shallow angles' and the others', each with its check
    assert len(domains) == (4 if quick.shallow_below else 2)
    for dom, k in domains.items():
        depth = float(dict(o.split("=") for o in dom)["water.depth"])
        assert f"water.depth = {depth:g} m, tank.clearance = {depth:g} ({k} runs)" in row, row
    assert "| numerics.dx |" not in text  # every run of this study has the same spacing
    assert "Gravity is off" not in text and "only the body angle" not in text


def test_case_differences_compare_the_keys_each_shape_uses():
    from ditchsim.cases import load_case
    from ditchsim.reproduce.report import case_differences

    cases = {"w30": load_case("wedge30", ["numerics.dx=0.01"]),
             "w15": load_case("wedge30", ["body.deadrise_deg=15", "body.half_width=0.5", "numerics.dx=0.01"]),
             "p30": load_case("plate30", ["numerics.dx=0.005", "water.depth=1.0", "tank.clearance=1.0"]),
             "p45": load_case("plate45", ["numerics.dx=0.005"])}
    diff = case_differences(cases)
    assert diff["body.half_width"] == {"0.3": ["w30"], "0.5": ["w15"]}  # a wedge key: the plates do not count
    assert diff["body.alpha_deg"] == {"30": ["p30"], "45": ["p45"]}
    assert diff["numerics.dx"] == {"0.01": ["w30", "w15"], "0.005": ["p30", "p45"]}
    assert diff["water.depth"] == {"0.5": ["w30", "w15", "p45"], "1": ["p30"]}
    assert "physics.gravity" not in diff and "case.name" not in diff
