"""Which code made a run: summary.json carries it, and the reuse rule refuses a run made by other code
unless asked (--reuse-any)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import ditchsim
from ditchsim import provenance
from ditchsim.cases import load_case
from ditchsim.sph.ensure import ensure_run_dir
from ditchsim.sph.run import run_case

CASE = ["numerics.dx=0.02", "run.until_depth=0.02"]


def test_the_source_hash_follows_the_solver_and_only_the_solver(tmp_path, monkeypatch):
    pkg = Path(provenance.__file__).resolve().parent
    copy = tmp_path / "ditchsim"
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns("__pycache__"))

    def hash_of() -> str:
        provenance._source_hash.cache_clear()
        monkeypatch.setattr(provenance, "__file__", str(copy / "provenance.py"))
        return provenance._source_hash()

    h0 = hash_of()
    assert h0 == hash_of()  # deterministic
    (copy / "theory" / "wagner.py").write_text((copy / "theory" / "wagner.py").read_text() + "\n# note\n")
    assert hash_of() == h0  # the theory does not make SPH runs
    k = copy / "sph" / "kernels.py"
    k.write_text(k.read_text() + "\n# a changed kernel file\n")
    h1 = hash_of()
    assert h1 != h0
    b = copy / "cases" / "bundled" / "wedge30.toml"
    b.write_text(b.read_text() + "\n# a changed default\n")
    assert hash_of() not in (h0, h1)
    provenance._source_hash.cache_clear()


def test_summary_says_which_code_made_the_run(fake, tmp_path):
    s = run_case(load_case("wedge30", CASE), tmp_path / "r", progress=False)
    saved = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert saved["code"] == provenance.code_identity() == s.code
    assert saved["code"]["version"] == ditchsim.__version__ and len(saved["code"]["source_hash"]) == 64


def _other_code(path: Path) -> None:
    p = path / "summary.json"
    s = json.loads(p.read_text())
    s["code"] = {"version": "0.0.1", "source_hash": "f" * 64}
    p.write_text(json.dumps(s))


def test_a_run_made_by_other_code_is_rerun_or_reused_only_when_asked(fake, tmp_path):
    case = load_case("wedge30", CASE)
    d = tmp_path / "r"
    assert ensure_run_dir(case, d).status == "ran"
    assert ensure_run_dir(case, d).status == "reused"
    _other_code(d)
    e = ensure_run_dir(case, d, reuse_any=True)
    assert e.status == "reused" and "0.0.1+ffffffffff" in e.message and e.code["version"] == "0.0.1"
    e = ensure_run_dir(case, d)
    assert e.status == "rerun" and "other code" in e.message
    assert json.loads((d / "summary.json").read_text())["code"] == provenance.code_identity()
    # a run without any code record (made before provenance) is not this code either
    s = json.loads((d / "summary.json").read_text())
    del s["code"]
    (d / "summary.json").write_text(json.dumps(s))
    assert ensure_run_dir(case, d).status == "rerun"


def test_an_interrupted_run_resumes_only_from_a_checkpoint_of_this_code(fake, tmp_path, monkeypatch):
    case = load_case("wedge30", CASE)
    d = tmp_path / "r"
    run_case(case, d, progress=False, max_steps=3)
    assert ensure_run_dir(case, d).status == "resumed"
    run_case(case, d, progress=False, max_steps=3)
    from ditchsim.sph import ensure

    monkeypatch.setattr(ensure, "same_code", lambda code: False)  # as if the solver had changed since
    assert ensure_run_dir(case, d).status == "ran"
