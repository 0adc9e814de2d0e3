"""docs/api.md's worked example runs as written, and what it prints holds: Wagner's F ~ V^2 at a given depth."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "api.md"


def test_the_api_example_in_the_docs_runs_and_finds_wagners_square_law(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(blocks[0], str(DOC), "exec"), {"__name__": "__docs__"})
    text = out.getvalue()
    m = re.search(r"Fy_peak ~ V\^([0-9.]+)", text)
    assert m, text
    # the similarity solution of a wedge at constant speed: F = rho V^2 y f(beta), exactly V^2 at a fixed
    # depth; the SPH at dx 0.02 m with c0 scaled with V keeps the exponent within 5 %
    assert abs(float(m.group(1)) - 2.0) < 0.1, text
    assert (tmp_path / "sweeps" / "wedge_speed" / "sweep.csv").is_file()
    assert "completed" in text
