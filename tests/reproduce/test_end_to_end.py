"""One study of ``ditchsim reproduce`` end to end with the real solver at the quick mode's spacing (its plates
thickened to three spacings): runs, fits, figures, CSV and the report's structure. To keep the default suite
short, the quick mode is cut to two angles (15 and 45 deg) and its biases to those of the 45 deg plate (the
cheapest: c0 = 157 m/s)."""

from __future__ import annotations

import dataclasses
import json
import math

from ditchsim.io.csv import read_csv
from ditchsim.reproduce import plan, reproduce
from ditchsim.reproduce.plan import MODES


def test_calpha_study_end_to_end(tmp_path, monkeypatch):
    monkeypatch.setitem(MODES, "quick", dataclasses.replace(MODES["quick"], angles=(15.0, 45.0)))
    monkeypatch.setattr(plan, "BIAS_ANGLES", (45.0,))
    res = reproduce(tmp_path, "quick", ["calpha"], progress=False)
    assert not res.failed_runs
    assert not res.numerics_differ  # one numerical set-up for every run
    text = res.report.read_text()
    for heading in ("# Reproduction of Kamoulakos", "## Numerical set-up (one for every study)",
                    "## C_alpha from our SPH [Table 1, Eq. 10]", "## Runs"):
        assert heading in text
    assert "![C_alpha](figures/table1_calpha.png)" in text
    png = tmp_path / "figures" / "table1_calpha.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = read_csv(tmp_path / "csv" / "calpha.csv")
    assert list(table["alpha [deg]"]) == list(MODES["quick"].angles)
    metrics = json.loads((tmp_path / "report.json").read_text())["metrics"]["calpha"]
    for a in (15, 45):  # the paper's own values are 0.8 and 0.575
        c = metrics[f"c_alpha_{a}"]
        assert c is not None and math.isfinite(c) and 0.3 <= c <= 1.2, (a, c)
    # the smaller the angle, the weaker the end effect (Table 1's trend, and the log law of Eq. 10)
    assert metrics["c_alpha_15"] > metrics["c_alpha_45"]
    assert metrics["log_b"] < 0.0
