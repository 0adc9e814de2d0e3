"""``ditchsim reproduce`` orchestration with the solver's test double: finished runs are reused, not
re-simulated; a failed run is reported and the rest go on; an interrupted run resumes; a changed case
re-simulates and says so."""

from __future__ import annotations

import json

import pytest

from ditchsim.cli import main
from ditchsim.reproduce import reproduce
from ditchsim.reproduce.plan import MODES, plate_spec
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


def _mtimes(root):
    return {p: p.stat().st_mtime_ns for p in root.rglob("forces.csv")}


def test_failed_run_is_reported_the_rest_go_on_and_runs_are_reused(fake20, tmp_path):
    res = reproduce(tmp_path, "quick", ["calpha"], progress=False)
    status = {o.spec.dirname: o.status for o in res.outcomes}
    assert status.pop("plate_a20_dx0.01") == "failed"
    assert set(status.values()) == {"ran"} and len(status) == len(MODES["quick"].angles) - 1
    text = res.report.read_text()
    assert "plate_a20_dx0.01" in text and "density out of bounds" in text
    assert "## C_alpha from our SPH" in text and "## Runs" in text
    before = _mtimes(tmp_path / "runs")
    again = reproduce(tmp_path, "quick", ["calpha"], progress=False)
    st2 = {o.spec.dirname: o.status for o in again.outcomes}
    assert st2.pop("plate_a20_dx0.01") == "failed"  # deterministic: not retried unless asked
    assert set(st2.values()) == {"reused"}
    assert _mtimes(tmp_path / "runs") == before  # nothing re-simulated
    meta = json.loads((tmp_path / "report.json").read_text())
    assert meta["runs"]["plate_a30_dx0.01"]["status"] == "reused"


def test_cli_exit_code_1_when_a_run_failed(fake20, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--only", "calpha", "--out", str(tmp_path), "--no-progress"])
    assert exc.value.code == 1
    assert "plate_a20_dx0.01" in capsys.readouterr().err


def test_interrupted_run_resumes_and_changed_case_reruns(fake, tmp_path):
    spec = plate_spec(30.0, MODES["quick"])
    from ditchsim.cases import load_case

    run_case(load_case(spec.case, list(spec.all_overrides)), tmp_path / spec.dirname, progress=False,
             max_steps=7)
    o = ensure_run(spec, tmp_path, progress=False)
    assert o.status == "resumed" and o.ok
    assert ensure_run(spec, tmp_path, progress=False).status == "reused"
    # the same directory holding another case (here: other speeds) is re-simulated, and the outcome says so
    other = spec.__class__(spec.key, spec.case, ("motion.vy=12.0",), spec.dx)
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
    assert "Table 1, Eq. 10" in out[2] and " 6 runs" in out[2]
