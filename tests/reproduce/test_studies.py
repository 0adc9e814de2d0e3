"""Every study of ``ditchsim reproduce`` recovers what was built into its runs.

The run directories here are synthetic: a bundled case resolved as the study would run it, and a
forces.csv (and, where a study reads one, a snapshot) that follows a known analytic law, written through
the same writers the solver uses (RunDir, write_csv with FORCE_COLUMNS, write_vtu and PvdSeries). The
references are those laws: Eq. 11 / Eq. 14 with a chosen C_alpha, Eq. 8 for a wedge, a chosen added-mass
width, a chosen wetted length; nothing is captured output.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from ditchsim.cases import case_hash, dump_case, load_case
from ditchsim.io.csv import FORCE_COLUMNS, read_csv, write_csv
from ditchsim.io.rundir import RunDir
from ditchsim.io.vtu import PvdSeries, write_vtu
from ditchsim.post import fits as an
from ditchsim.reproduce.plan import (
    BIAS_ANGLES,
    LADDER_CASES,
    MODES,
    TABLE2,
    c0_check_spec,
    equivalent_spec,
    ladder_keys,
    plate_spec,
    runs_for,
    table2_spec,
    wedge_spec,
)
from ditchsim.reproduce.runner import Outcome
from ditchsim.reproduce.studies import (
    PAPER_C_ROUNDING,
    STUDY_FUNCTIONS,
    Biases,
    Budget,
    Context,
    Section,
    verdict,
)
from ditchsim.theory.added_mass import width_factor
from ditchsim.theory.plate import C_ALPHA_TABLE, c_alpha_fit, force_inclined
from ditchsim.theory.wedge import force_constant_speed

#: the quick mode with the sound-speed pair that full mode runs, so that the pair's logic is tested at the quick
#: mode's spacing (the quick mode itself runs none: test_calpha_without_a_pair_*)
QUICK = dataclasses.replace(MODES["quick"], c0_pair=True)


@pytest.fixture(autouse=True)
def _no_seeded_c0_bias(tmp_path_factory, monkeypatch):
    """The C_alpha budget's sound-speed term is the bundled seeded measurement (ditchsim.reproduce.c0_bias)
    where there is one: here none, so that the studies count the bias checks built into their runs; the
    tests of the seeded term write their own file."""
    from ditchsim.reproduce import c0_bias

    monkeypatch.setattr(c0_bias, "FILE", tmp_path_factory.mktemp("c0") / "none.json")


ROWS = 240  # rows of forces.csv, evenly spaced in depth up to run.until_depth
NOISE = 0.02  # relative noise of the noisy laws


def _noise(n: int) -> np.ndarray:
    """The same realisation for every run: a ratio built in between two runs stays exact in their fits."""
    return 1.0 + NOISE * np.random.default_rng(20240611).standard_normal(n)


def plate_law(c_alpha: float):
    """Eq. 14 (Eq. 11 at vx = 0): F = C_alpha (pi/2)^2 rho (V_x0 + V_y0 cot alpha)^2 y per metre of span."""
    def law(case, y):
        m = case.motion
        return force_inclined(y, float(m.vx), float(m.vy), math.radians(case.body.alpha_deg),
                              rho=float(case.water.density), span=1.0, c_alpha=c_alpha)
    return law


def wedge_law(factor: float = 1.0, model: str = "modified"):
    """``factor`` x a wedge theory at constant speed (Eq. 8 for ``modified``)."""
    def law(case, y):
        return factor * force_constant_speed(y, float(case.motion.vy), math.radians(case.body.deadrise_deg),
                                             rho=float(case.water.density), model=model)
    return law


def added_mass_law(k: float):
    """A wedge whose added mass is the semicircle of radius k x (x = y cot beta): F = rho pi k^2 V^2 cot^2(beta) y."""
    def law(case, y):
        b = math.radians(case.body.deadrise_deg)
        v = float(case.motion.vy)
        return float(case.water.density) * math.pi * k * k * v * v / math.tan(b) ** 2 * y
    return law


def write_run(root, spec, law, *, noise: bool = False, snapshot=None) -> Outcome:
    """A completed run directory of ``spec`` whose forces follow ``law(case, depth)``; ``snapshot(case, t,
    depth)`` gives the fields of one snapshot at the last row."""
    case = load_case(spec.case, list(spec.all_overrides))
    rd = RunDir(root / spec.dirname).prepare(fresh=True)
    rd.write_case(dump_case(case))
    depth = np.linspace(0.0, float(case.run.until_depth), ROWS + 1)[1:]
    t = (depth - float(case.body.start_depth)) / float(case.motion.vy)
    fy = np.asarray(law(case, depth), dtype=float) * (_noise(depth.size) if noise else 1.0)
    write_csv(rd.forces, FORCE_COLUMNS, zip(t, depth, np.zeros_like(fy), fy, strict=True))
    if snapshot is not None:
        write_vtu(rd.snapshot(0), snapshot(case, float(t[-1]), float(depth[-1])))
        PvdSeries(rd.pvd).add(float(t[-1]), rd.snapshot(0))
    rd.write_summary({"status": "completed", "case_hash": case_hash(case), "steps": ROWS, "particles": 1000,
                      "n_fluid": 1000, "c0": 300.0, "excluded_particles": 0, "left_tank_particles": 4,
                      "wall_time_s": 0.0})
    return Outcome(spec, rd.path, "ran")


def _ctx(tmp_path, outcomes, mode=QUICK) -> Context:
    return Context(tmp_path / "report", mode, {o.spec.dirname: o for o in outcomes})


def _section(name: str) -> Section:
    return Section(name, name, "")


def _fields(x, y, vx, vy, kind) -> dict:
    n = len(x)
    return {"position": np.column_stack([x, y]), "velocity": np.column_stack([vx, vy]),
            "pressure": np.zeros(n), "density": np.full(n, 1000.0), "kind": np.asarray(kind, dtype=np.int32)}


def _unit(case) -> float:
    a = math.radians(case.body.alpha_deg)
    return an.slope_unit(float(case.motion.vy) + float(case.motion.vx) * math.tan(a), a, float(case.water.density))


# ------------------------------------------------------------------------------------------------ verdicts
def test_budget_is_the_root_sum_of_squares_and_needs_the_biases():
    b = Budget(0.8, 0.01, 0.02, PAPER_C_ROUNDING, -0.05, 0.01)
    assert b.domain == pytest.approx(0.04) and b.c0 == pytest.approx(0.008)
    # a bias known to +- its standard error counts as its root mean square: a change of 0 +- 3 % as 3 %
    noisy = Budget(0.8, 0.01, 0.02, PAPER_C_ROUNDING, 0.0, 0.04, 0.03, 0.03)
    assert noisy.domain == pytest.approx(0.8 * 0.03) and noisy.c0 == pytest.approx(0.8 * 0.05)
    assert Biases.resolved(0.061, 0.03) == "yes" and Biases.resolved(-0.059, 0.03) == "no"
    assert Biases.resolved(math.nan, 0.03) == "n/a"
    assert b.combined == pytest.approx(math.sqrt(0.01 ** 2 + 0.02 ** 2 + 0.0125 ** 2 + 0.04 ** 2 + 0.008 ** 2))
    assert verdict(2.0 * b.combined, b) == "agrees"
    assert verdict(2.01 * b.combined, b) == "disagrees"
    no_ladder = Budget(0.8, 0.01, math.nan, PAPER_C_ROUNDING, -0.05, 0.01)
    assert no_ladder.combined == pytest.approx(math.sqrt(0.01 ** 2 + 0.0125 ** 2 + 0.04 ** 2 + 0.008 ** 2))
    unmeasured = Budget(0.8, 0.01, 0.02, PAPER_C_ROUNDING, math.nan, 0.01)
    assert math.isnan(unmeasured.combined)
    assert verdict(0.0, unmeasured).startswith("cannot tell")


# ------------------------------------------------------------------------------------------------- calpha
def _paper_c(a: float) -> float:
    return C_ALPHA_TABLE.get(a, float(c_alpha_fit(a)))


#: the (larger domain, 2 x c0) ratios built into the bias checks of each BIAS_ANGLES plate: those of the
#: 30 deg plate are the larger (root sum of squares 0.051 against 0.030)
BIASES = {15.0: (0.97, 1.005), 30.0: (0.95, 1.01)}


def _calpha_runs(tmp_path, scale: float = 1.0, *, biases: dict | None = None, finer: float | None = 1.02,
                 mode=QUICK) -> list[Outcome]:
    """The runs of the C_alpha study (``runs_for("calpha")``): plates at every angle with C_alpha = scale x
    the paper's (Table 1, else Eq. 10), 2 % noise; the bias checks of each plate of ``biases`` (angle ->
    (larger domain, 2 x c0) ratios; default BIASES); and, unless ``finer`` is None, the finer runs of the
    resolution ladder's plates at ``finer`` x."""
    biases = BIASES if biases is None else biases
    out = [write_run(tmp_path, plate_spec(a, mode), plate_law(scale * _paper_c(a)), noise=True) for a in mode.angles]
    for a, (domain, c0) in biases.items():
        c = scale * _paper_c(a)
        out.append(write_run(tmp_path, plate_spec(a, mode, big=True), plate_law(domain * c), noise=True))
        out.append(write_run(tmp_path, c0_check_spec(plate_spec(a, mode)), plate_law(c0 * c), noise=True))
    if finer is not None:
        h = mode.ladder[1]
        for a in _fine_plates(mode):
            out.append(write_run(tmp_path, plate_spec(a, mode, h), plate_law(finer * scale * _paper_c(a)), noise=True))
    return out


def _fine_plates(mode=QUICK) -> list[float]:
    """The plate angles that the resolution ladder runs at its second spacing."""
    h = mode.ladder[1]
    fine = {s.dirname for s in runs_for("resolution", mode) if s.dx == h}
    return [a for a in mode.angles if plate_spec(a, mode, h).dirname in fine]


def _budget(m, a: float, domain: float, c0: float) -> float:
    """The root sum of squares the verdict counts, each bias as sqrt(change^2 + its standard error^2)."""
    key = f"c_alpha_{a:g}"
    c = m[key]
    terms = [m[f"{key}_stderr"], PAPER_C_ROUNDING, math.hypot(domain, m["domain_bias_stderr"]) * c,
             math.hypot(c0, m["c0_bias_stderr"]) * c]
    if math.isfinite(m[f"{key}_resolution"]):
        terms.append(m[f"{key}_resolution"])
    return math.sqrt(sum(t * t for t in terms))


def test_calpha_recovers_the_built_in_coefficients_and_agrees_with_the_paper(tmp_path):
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path)), sec)
    m = sec.metrics
    assert not sec.missing and not sec.failed
    for a in QUICK.angles:
        key = f"c_alpha_{a:g}"
        built = _paper_c(a)
        assert m[f"{key}_stderr"] > 0.0
        assert abs(m[key] - built) <= 3.0 * m[f"{key}_stderr"], (a, m[key], built)  # within the fit's own error
        assert sec.verdicts[key] == "agrees", (a, sec.verdicts[key])
    # the biases are the ratios built into the 30 deg plate's checks, the larger of the two plates' (the same
    # noise in both runs of each pair), as magnitudes in the budget
    assert m["domain_bias"] == pytest.approx(-0.05, abs=1e-9)
    assert m["c0_bias"] == pytest.approx(0.01, abs=1e-9)
    assert m["c_alpha_30_larger_domain"] == pytest.approx(0.95 * m["c_alpha_30"], rel=1e-9)
    assert "c_alpha_15_larger_domain" not in m
    # |C(dx) - C(dx/2)| = 0.02 C, up to the noise of two fits over different windows
    assert m["c_alpha_30_resolution"] == pytest.approx(0.02 * 0.65, abs=3.0 * math.sqrt(2.0) * m["c_alpha_30_stderr"])
    for a in QUICK.angles:  # the others are not in the ladder: left out of their budgets
        assert math.isfinite(m[f"c_alpha_{a:g}_resolution"]) == (a in _fine_plates()), a
    # the biases' standard errors, from the difference of the two runs' forces: every run here carries the same
    # noise, so the check's force is r x the study's row by row, the difference (r - 1) x the study's force,
    # and its slope's standard error |r - 1| x the study's: shared noise cancels
    c = m["c_alpha_30"]
    rel = m["c_alpha_30_stderr"] / c
    assert m["domain_bias_stderr"] == pytest.approx(0.05 * rel, rel=1e-6)
    assert m["c0_bias_stderr"] == pytest.approx(0.01 * rel, rel=1e-6)
    sd2, sc2 = m["domain_bias_stderr"] ** 2, m["c0_bias_stderr"] ** 2
    assert m["c_alpha_30_budget"] == pytest.approx(math.sqrt(
        m["c_alpha_30_stderr"] ** 2 + m["c_alpha_30_resolution"] ** 2 + PAPER_C_ROUNDING ** 2
        + (0.05 ** 2 + sd2) * c ** 2 + (0.01 ** 2 + sc2) * c ** 2), rel=1e-6)
    c20 = m["c_alpha_20"]
    assert m["c_alpha_20_budget"] == pytest.approx(math.sqrt(
        m["c_alpha_20_stderr"] ** 2 + PAPER_C_ROUNDING ** 2 + (0.05 ** 2 + sd2) * c20 ** 2
        + (0.01 ** 2 + sc2) * c20 ** 2), rel=1e-6)
    # the log law of Eq. 10's form through values that follow Eq. 10 (and Table 1 at its angles)
    assert m["log_b"] == pytest.approx(-0.206, abs=0.03)
    text = "\n".join(sec.lines)
    assert "probably" not in text and "half-window spread" in text
    # the smallest difference the verdict could call a disagreement: 2 x the budget over the paper's value
    assert f"| agrees | {100 * 2.0 * m['c_alpha_30_budget'] / 0.65:.1f} % |" in text
    assert "applied to every angle" in text and "domain bias 5.0 %" in text
    assert "measured on the 30 deg plate" in text
    table = read_csv(tmp_path / "report" / "csv" / "calpha.csv")
    assert list(table["alpha [deg]"]) == list(QUICK.angles)
    assert np.all(np.asarray(table["combined uncertainty [-]"]) > 0.0)


def test_calpha_gives_verdicts_from_its_own_runs_alone(tmp_path):
    """``--only calpha``: without the resolution ladder's runs the verdicts are still made, with no
    resolution term."""
    runs = _calpha_runs(tmp_path, finer=None)
    assert {o.spec.dirname for o in runs} == {s.dirname for s in runs_for("calpha", QUICK)}
    assert set(BIASES) == set(BIAS_ANGLES)
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, runs), sec)
    assert not sec.missing
    assert set(sec.verdicts.values()) == {"agrees"}, sec.verdicts
    for a in QUICK.angles:
        assert math.isnan(sec.metrics[f"c_alpha_{a:g}_resolution"])
        assert sec.metrics[f"c_alpha_{a:g}_budget"] == pytest.approx(_budget(sec.metrics, a, 0.05, 0.01), rel=1e-9)


@pytest.mark.parametrize("biases,angle", [
    # the 15 deg plate's biases are the larger as a whole (0.053), though its domain bias is the smaller
    ({15.0: (0.96, 1.035), 30.0: (0.95, 1.01)}, 15.0),
    # the 30 deg plate's are the larger (0.051), though its sound-speed bias is the smaller
    ({15.0: (0.99, 1.03), 30.0: (0.95, 1.01)}, 30.0),
])
def test_calpha_counts_the_biases_of_the_plate_whose_biases_are_the_larger(tmp_path, biases, angle):
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path, biases=biases)), sec)
    m = sec.metrics
    domain, c0 = biases[angle][0] - 1.0, biases[angle][1] - 1.0
    other = next(a for a in BIAS_ANGLES if a != angle)
    assert math.hypot(domain, c0) > math.hypot(biases[other][0] - 1.0, biases[other][1] - 1.0)  # as built
    # both biases are the one plate's: neither is the larger component of the other plate
    assert m["domain_bias"] == pytest.approx(domain, abs=1e-9)
    assert m["c0_bias"] == pytest.approx(c0, abs=1e-9)
    assert f"c_alpha_{angle:g}_larger_domain" in m and f"c_alpha_{other:g}_larger_domain" not in m
    for a in QUICK.angles:  # at every angle's budget
        assert m[f"c_alpha_{a:g}_budget"] == pytest.approx(_budget(m, a, abs(domain), abs(c0)), rel=1e-9), a
    text = "\n".join(sec.lines)
    assert f"measured on the {angle:g} deg plate" in text
    assert f"domain bias {100 * abs(domain):.1f} %" in text and f"sound-speed change {100 * abs(c0):.1f} %" in text
    assert c0_check_spec(plate_spec(angle, QUICK)).dirname in text


def test_calpha_window_spread_is_printed_but_not_in_the_verdict(tmp_path):
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path)), sec)
    m = sec.metrics
    for a in QUICK.angles:
        key = f"c_alpha_{a:g}"
        assert m[f"{key}_spread"] > 0.0
        assert m[f"{key}_budget"] == pytest.approx(_budget(m, a, 0.05, 0.01), rel=1e-9)


def test_calpha_30_percent_off_with_small_biases_disagrees(tmp_path):
    biases = {15.0: (0.985, 1.004), 30.0: (0.98, 1.005)}
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path, scale=1.3, biases=biases)), sec)
    assert set(sec.verdicts.values()) == {"disagrees"}, sec.verdicts
    assert sec.metrics["c_alpha_45_diff"] == pytest.approx(0.3 * 0.575, abs=3 * sec.metrics["c_alpha_45_stderr"])
    assert sec.metrics["domain_bias"] == pytest.approx(-0.02, abs=1e-9)


def test_calpha_without_the_bias_runs_cannot_tell(tmp_path):
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path, biases={})), sec)
    assert all(v.startswith("cannot tell") for v in sec.verdicts.values()), sec.verdicts
    text = "\n".join(sec.lines)
    assert "| agrees |" not in text and "| disagrees |" not in text
    assert "not measured" in "\n".join(sec.lines)
    assert math.isnan(sec.metrics["c_alpha_30_budget"]) and math.isnan(sec.metrics["domain_bias"])


@pytest.mark.parametrize("measured", BIAS_ANGLES)
def test_calpha_with_one_plates_bias_runs_only_cannot_tell(tmp_path, measured):
    """Both plates' biases are needed: the larger of them cannot be known from one."""
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path, biases={measured: BIASES[measured]})), sec)
    assert all(v.startswith("cannot tell") for v in sec.verdicts.values()), sec.verdicts
    assert math.isnan(sec.metrics["domain_bias"]) and math.isnan(sec.metrics["c_alpha_30_budget"])
    text = "\n".join(sec.lines)
    assert "| agrees |" not in text and "| disagrees |" not in text
    lacking = next(a for a in BIAS_ANGLES if a != measured)
    for s in (plate_spec(lacking, QUICK, big=True), c0_check_spec(plate_spec(lacking, QUICK))):
        assert f"`{s.dirname}`" in text  # named, with the study that makes it
    assert "--only calpha" in text


@pytest.mark.parametrize("unfitted", BIAS_ANGLES)
def test_calpha_with_a_bias_check_that_fits_no_value_cannot_tell(tmp_path, unfitted):
    """A complete check run with no fitted value (here: no finite force) leaves its plate's biases
    unmeasured, whichever the plate: the verdicts cannot count the larger biases."""
    check = c0_check_spec(plate_spec(unfitted, QUICK))
    runs = [o for o in _calpha_runs(tmp_path) if o.spec != check]
    runs.append(write_run(tmp_path, check, lambda case, y: np.full_like(y, np.nan)))
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, runs), sec)
    assert all(v.startswith("cannot tell") for v in sec.verdicts.values()), sec.verdicts
    assert math.isnan(sec.metrics["c0_bias"])


def _seeded_entry(dx: float, m: tuple[float, float], m2: tuple[float, float]) -> dict:
    return {"dx": dx, "date": "2026-12-21", "command": "python validation/c0_seeds.py", "code": "0.1.0+test",
            "bodies": {"plate30": {"seeds": 8}, "wedge30": {"seeds": 6}}, "combined": {"M": list(m), "M2": list(m2)}}


def test_the_seeded_c0_bias_is_the_nearest_spacings_under_the_more_conservative_model(tmp_path):
    from ditchsim.reproduce import c0_bias

    f = tmp_path / "c0_bias.json"
    assert c0_bias.seeded_bias(0.01, f) is None  # no file
    c0_bias.merge(_seeded_entry(0.01, (-0.028, 0.024), (-0.023, 0.017)), f)
    c0_bias.merge(_seeded_entry(0.016, (-0.01, 0.01), (-0.04, 0.01)), f)
    c0_bias.merge(_seeded_entry(0.016, (-0.01, 0.01), (-0.03, 0.01)), f)  # replaces the one at the same dx
    assert [e["dx"] for e in c0_bias.load(f)] == [0.01, 0.016]
    b = c0_bias.seeded_bias(0.01, f)
    assert (b.dx, b.bias, b.stderr, b.model, b.other) == (0.01, -0.028, 0.024, "M", (-0.023, 0.017))
    assert b.rms == pytest.approx(math.hypot(0.028, 0.024))
    b = c0_bias.seeded_bias(0.015, f)  # nearer 0.016 than 0.01
    assert (b.dx, b.bias, b.model) == (0.016, -0.03, "M2")
    assert c0_bias.seeded_bias(0.005, f).dx == 0.01
    assert c0_bias.seeded_bias(0.02, f) is None  # measured only on finer lattices, whose bias is the smaller
    assert c0_bias.seeded_bias(0.0175, f).dx == 0.016  # within DX_TOLERANCE above it
    text = c0_bias.seeded_bias(0.016, f).describe()
    assert "-3.0 +- 1.0 % (C_inf + b M^2; C_inf + a M: -1.0 +- 1.0 %)" in text and "dx = 0.016 m" in text
    assert "8 seeds of plate30, 6 seeds of wedge30" in text


def test_the_bundled_seeded_c0_biases_combine_their_bodies_by_inverse_variance():
    """Each measurement in the package: both bodies and every factor seeded, and its combined bias the
    1 / se^2-weighted mean of the bodies' biases of the rule, for both models."""
    from ditchsim.reproduce import c0_bias

    entries = c0_bias.load(Path(c0_bias.__file__).with_name("c0_bias.json"))
    assert entries and {e["dx"] for e in entries} >= {0.01}
    for e in entries:
        assert set(e["bodies"]) == {"plate30", "wedge30"}
        for body in e["bodies"].values():
            assert set(body["factors"]) == {"10", "20", "40"} and min(f["seeds"] for f in body["factors"].values()) >= 2
        for model in c0_bias.MODELS:
            b = np.array([[v["fits"][model]["bias_rule"], v["fits"][model]["bias_rule_stderr"]]
                          for v in e["bodies"].values()])
            w = 1.0 / b[:, 1] ** 2
            assert e["combined"][model] == pytest.approx([np.sum(w * b[:, 0]) / w.sum(), 1.0 / math.sqrt(w.sum())])


def test_the_bundled_seeded_c0_bias_covers_every_modes_spacing():
    """A mode whose spacing changes needs the seeds run again at it (validation/c0_seeds.py --dx ... --record):
    else its verdicts would count a bias measured on a finer lattice, or none. The quick mode's is measured at
    its own spacing."""
    from ditchsim.reproduce import c0_bias

    bundled = Path(c0_bias.__file__).with_name("c0_bias.json")
    for m in MODES.values():
        b = c0_bias.seeded_bias(m.dx, bundled)
        assert b is not None and b.dx * c0_bias.DX_TOLERANCE >= m.dx, m.name
    assert c0_bias.seeded_bias(MODES["quick"].dx, bundled).dx == MODES["quick"].dx


def test_calpha_counts_the_seeded_sound_speed_bias_and_the_plates_larger_domain_bias(tmp_path, monkeypatch):
    """With a seeded measurement the budget's sound-speed term is the rule's bias, not the pair's change;
    the domain term is the plate whose domain bias is the larger, whatever its pair's change."""
    from ditchsim.reproduce import c0_bias

    f = tmp_path / "c0_bias.json"
    c0_bias.merge(_seeded_entry(QUICK.dx, (-0.03, 0.02), (-0.02, 0.01)), f)
    monkeypatch.setattr(c0_bias, "FILE", f)
    # the 15 deg plate's pair change (+10 %) would make its biases the larger; its domain bias is the smaller
    biases = {15.0: (0.99, 1.10), 30.0: (0.95, 1.01)}
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, _calpha_runs(tmp_path, biases=biases)), sec)
    m = sec.metrics
    assert m["domain_bias"] == pytest.approx(-0.05, abs=1e-9) and m["c0_bias"] == pytest.approx(0.01, abs=1e-9)
    assert (m["rule_c0_bias"], m["rule_c0_bias_stderr"], m["rule_c0_dx"]) == (-0.03, 0.02, QUICK.dx)
    for a in QUICK.angles:
        key = f"c_alpha_{a:g}"
        c = m[key]
        terms = [m[f"{key}_stderr"], PAPER_C_ROUNDING, math.hypot(0.05, m["domain_bias_stderr"]) * c,
                 math.hypot(0.03, 0.02) * c]
        if math.isfinite(m[f"{key}_resolution"]):
            terms.append(m[f"{key}_resolution"])
        assert m[f"{key}_budget"] == pytest.approx(math.sqrt(sum(t * t for t in terms)), rel=1e-9), a
        assert sec.verdicts[key] == "agrees"
    text = "\n".join(sec.lines)
    assert "measured on the 30 deg plate" in text and "validation/c0_seeds.py" in text
    assert "-3.0 +- 2.0 % (C_inf + a M" in text


def test_calpha_with_the_seeded_bias_needs_no_pair_run(tmp_path, monkeypatch):
    """A mode that runs the sound-speed pair but counts the seeded bias gives its verdicts without a pair run
    that is missing (the pair is printed, not counted), and picks the plate by its domain bias."""
    from ditchsim.reproduce import c0_bias

    f = tmp_path / "c0_bias.json"
    c0_bias.merge(_seeded_entry(QUICK.dx, (-0.03, 0.02), (-0.02, 0.01)), f)
    monkeypatch.setattr(c0_bias, "FILE", f)
    check = c0_check_spec(plate_spec(15.0, QUICK))
    runs = [o for o in _calpha_runs(tmp_path) if o.spec != check]
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, runs), sec)
    assert set(sec.verdicts.values()) == {"agrees"}, sec.verdicts
    assert sec.metrics["domain_bias"] == pytest.approx(-0.05, abs=1e-9)  # the 30 deg plate's, the larger
    assert "not measured" not in "\n".join(sec.lines)


@pytest.mark.parametrize("seeded", [True, False])
def test_calpha_without_a_pair_counts_the_seeded_bias_or_cannot_tell(tmp_path, monkeypatch, seeded):
    """The quick mode runs no sound-speed pair: its verdicts count the seeded measurement of the rule's bias,
    and without one they cannot be made."""
    from ditchsim.reproduce import c0_bias

    mode = MODES["quick"]
    assert not mode.c0_pair
    if seeded:
        f = tmp_path / "c0_bias.json"
        c0_bias.merge(_seeded_entry(mode.dx, (-0.03, 0.02), (-0.02, 0.01)), f)
        monkeypatch.setattr(c0_bias, "FILE", f)
    runs = [o for o in _calpha_runs(tmp_path, mode=mode) if "_c0x2" not in o.spec.dirname]
    assert {o.spec.dirname for o in runs} >= {s.dirname for s in runs_for("calpha", mode)}
    sec = _section("calpha")
    STUDY_FUNCTIONS["calpha"](_ctx(tmp_path, runs, mode), sec)
    m = sec.metrics
    text = "\n".join(sec.lines)
    assert "this mode runs no sound-speed pair" in text and not sec.missing
    assert m["domain_bias"] == pytest.approx(-0.05, abs=1e-9) and math.isnan(m["c0_bias"])
    if seeded:
        assert set(sec.verdicts.values()) == {"agrees"}, sec.verdicts
        c = m["c_alpha_20"]
        assert m["c_alpha_20_budget"] == pytest.approx(math.sqrt(
            m["c_alpha_20_stderr"] ** 2 + PAPER_C_ROUNDING ** 2 + (0.05 ** 2 + m["domain_bias_stderr"] ** 2) * c ** 2
            + (0.03 ** 2 + 0.02 ** 2) * c ** 2), rel=1e-9)
    else:
        assert all(v.startswith("cannot tell") for v in sec.verdicts.values()), sec.verdicts
        assert "no verdict is made" in text


# ------------------------------------------------------------------------------------------------ vertical
def test_vertical_wedges_follow_eq8_and_plates_eq9(tmp_path):
    runs = []
    for a in (15.0, 30.0, 45.0):
        runs.append(write_run(tmp_path, wedge_spec(a, QUICK), wedge_law(1.0)))
        runs.append(write_run(tmp_path, plate_spec(a, QUICK), plate_law(C_ALPHA_TABLE[a])))
    sec = _section("vertical")
    STUDY_FUNCTIONS["vertical"](_ctx(tmp_path, runs), sec)
    for a in (15, 30, 45):
        assert sec.metrics[f"wedge{a}_eq8_lsq"] == pytest.approx(0.0, abs=1e-9)
        assert sec.metrics[f"plate{a}_eq9_lsq"] == pytest.approx(0.0, abs=1e-9)
    # Eq. 8 over von Karman's Eq. 6 is the squared width factor pi/2 (the table's row)
    row = next(ln for ln in sec.lines if ln.startswith("| wedge 30 deg | von Karman, Eq. 6"))
    assert f"+{100 * (math.pi / 2 - 1):.1f} %" in row
    assert len([p for p in sec.figures if p.name.startswith("fig") and "force" in p.name]) == 3


# ----------------------------------------------------------------------------------------------- added mass
def _wedge_snapshot(k_field: float):
    """A 30 deg wedge at its last depth, with the water moving down at V inside the semicircle of radius
    k_field x on the calm surface and at rest outside it."""
    def snap(case, t, y):
        b = math.radians(case.body.deadrise_deg)
        v = float(case.motion.vy)
        u = np.linspace(0.0, float(case.body.half_width), 40)
        bx = np.concatenate([-u[::-1], u[1:]])
        by = -y + np.abs(bx) * math.tan(b)
        g = np.arange(-0.4, 0.4, 0.004) + 0.002
        gx, gy = np.meshgrid(g, np.arange(-0.4, 0.0, 0.004) + 0.002)
        gx, gy = gx.ravel(), gy.ravel()
        r = k_field * y / math.tan(b)
        vy = np.where(gx ** 2 + gy ** 2 <= r * r, -v, 0.0)
        kind = np.concatenate([np.full(bx.size, 2), np.zeros(gx.size, dtype=int)])
        return _fields(np.concatenate([bx, gx]), np.concatenate([by, gy]), np.zeros(kind.size),
                       np.concatenate([np.full(bx.size, -v), vy]), kind)
    return snap


def test_added_mass_recovers_the_width_of_the_built_in_semicircle(tmp_path):
    k = 1.4
    runs = [write_run(tmp_path, wedge_spec(30.0, QUICK), added_mass_law(k),
                      snapshot=_wedge_snapshot(width_factor("modified"))),
            write_run(tmp_path, wedge_spec(30.0, QUICK, big=True), added_mass_law(0.9 * k))]
    sec = _section("added_mass")
    STUDY_FUNCTIONS["added_mass"](_ctx(tmp_path, runs), sec)
    m = sec.metrics
    assert m["k_impulse"] == pytest.approx(k, rel=1e-6)  # impulse = m_a V, m_a = rho pi (k x)^2 / 2
    assert m["k_force"] == pytest.approx(k, rel=1e-6)  # F = rho pi k^2 V^2 cot^2(beta) y
    assert m["k_impulse_larger_domain"] == pytest.approx(0.9 * k, rel=1e-6)
    # the water moves inside the modified semicircle only: all of its momentum is inside it and inside
    # Wagner's, the area ratio (1 / 1.2533)^2 of it inside von Karman's
    assert m["share_modified"] == pytest.approx(1.0, abs=0.02)
    assert m["share_wagner"] == pytest.approx(1.0, abs=1e-12)
    assert m["share_karman"] == pytest.approx(1.0 / width_factor("modified") ** 2, abs=0.03)
    text = "\n".join(sec.lines)
    assert "Reading" not in text and "between modified's 1.253 and Wagner's 1.571" in text
    assert "smaller than the 1.400" in text


# ------------------------------------------------------------------------------------------------ inclined
def test_inclined_matches_eq14_with_eq10_and_our_vertical_coefficient(tmp_path):
    c_v = 0.7
    runs = [write_run(tmp_path, table2_spec(1, QUICK), plate_law(None), noise=True),
            write_run(tmp_path, plate_spec(30.0, QUICK), plate_law(c_v))]
    sec = _section("inclined")
    STUDY_FUNCTIONS["inclined"](_ctx(tmp_path, runs), sec)
    m = sec.metrics
    c10 = float(c_alpha_fit(30.0))
    assert abs(m["c_eff"] - c10) <= 3.0 * m["c_eff_stderr"]
    assert abs(m["eq14_lsq"]) <= 3.0 * m["c_eff_stderr"] / c10
    assert m["eq14_ours_lsq"] == pytest.approx(c10 / c_v - 1.0, abs=3.0 * m["c_eff_stderr"] / c_v)


# --------------------------------------------------------------------------------------------- equivalence
def test_equivalence_collapses_by_v0_and_finds_the_largest_difference(tmp_path):
    c10 = float(c_alpha_fit(30.0))
    excess = (0.1, -0.02, 0.0, 0.4, 0.25, -0.05)  # effective C_alpha / Eq. 10's - 1, one per Table 2 row
    runs = [write_run(tmp_path, table2_spec(i, QUICK), plate_law(c10 * (1.0 + d))) for i, d in enumerate(excess)]
    runs.append(write_run(tmp_path, equivalent_spec(QUICK), plate_law(c10)))
    sec = _section("equivalence")
    STUDY_FUNCTIONS["equivalence"](_ctx(tmp_path, runs), sec)
    m = sec.metrics
    cs = c10 * (1.0 + np.array(excess))
    assert m["collapse_cv"] == pytest.approx(float(np.std(cs) / np.mean(cs)), rel=1e-6)
    v0 = np.array([vy + vx * math.tan(math.radians(30.0)) for vx, vy, *_ in TABLE2])
    slopes = cs * v0 ** 2
    assert m["raw_cv"] == pytest.approx(float(np.std(slopes) / np.mean(slopes)), rel=1e-6)
    assert m["largest_eq14_lsq"] == pytest.approx(0.4, abs=1e-9)
    assert m["largest_eq14_lsq_ratio"] == pytest.approx(68.42 / 2.54)
    # the 55/10 m/s approach (V0 = 41.754 m/s) against the vertical 41.76 m/s, both C = 1.1 c10 and c10
    v0_inc = 10.0 + 55.0 * math.tan(math.radians(30.0))
    assert m["inclined_vs_vertical_lsq"] == pytest.approx(1.1 * (v0_inc / 41.76) ** 2 - 1.0, abs=1e-9)
    text = "\n".join(sec.lines)
    assert "that is how well" not in text and "smaller than the raw one" in text


# -------------------------------------------------------------------------------------------------- guided
def _plate_snapshot(wet: float):
    """A plate at its last depth with water within 1 dx below its lower face up to ``wet`` m from the
    trailing edge, and water further than 1.5 dx from it beyond."""
    def snap(case, t, y):
        a = math.radians(case.body.alpha_deg)
        dx = float(case.numerics.dx)
        e, n = np.array([math.cos(a), math.sin(a)]), np.array([math.sin(a), -math.cos(a)])
        s = np.arange(0.0, float(case.body.length), 0.5 * dx)
        te = np.array([0.0, -y])
        body = te + np.outer(s, e)
        near = te + np.outer(s[s <= wet], e) + dx * n
        far = te + np.outer(s[s > wet], e) + 4.0 * dx * n
        pts = np.vstack([body, near, far])
        kind = np.concatenate([np.full(len(body), 2), np.zeros(len(near) + len(far), dtype=int)])
        return _fields(pts[:, 0], pts[:, 1], np.zeros(len(pts)), np.zeros(len(pts)), kind)
    return snap


def test_guided_recovers_its_coefficient_and_the_wetted_length(tmp_path):
    c10 = float(c_alpha_fit(30.0))
    wet = 0.45
    runs = [write_run(tmp_path, table2_spec(3, QUICK), plate_law(1.3 * c10), snapshot=_plate_snapshot(wet))]
    sec = _section("guided")
    STUDY_FUNCTIONS["guided"](_ctx(tmp_path, runs), sec)
    m = sec.metrics
    assert m["eq14_lsq"] == pytest.approx(0.3, abs=1e-9)
    assert m["c_eff"] == pytest.approx(1.3 * c10, rel=1e-9)
    assert m["wetted_length"] == pytest.approx(wet, abs=0.5 * QUICK.dx)
    assert m["wetted_length_wagner"] == pytest.approx(0.5 * math.pi * 0.1 / math.sin(math.radians(30.0)))
    text = "\n".join(sec.lines)
    assert "likely" not in text and "Reading" not in text and "piles up" not in text
    assert "4 that left over the end walls" in text


# ---------------------------------------------------------------------------------------------- resolution
#: what each ladder quantity is built to be at the mode's dx: the law and its coefficient
_LADDER_LAWS = {"plate15": (plate_law, 0.8), "plate30": (plate_law, 0.65), "plate45": (plate_law, 0.575),
                "wedge30": (wedge_law, 1.05), "plate30_vx55_vy10": (plate_law, 0.7)}
#: the (larger domain, 2 x c0) ratios built into the checks of each body (the travelling plate: confinement only)
_CHECKS = {"wedge": (0.9, 1.04), "plate15": (0.94, 1.02), "plate30": (0.92, 0.99), "plate30_vx55_vy20": (0.93, None)}


def _resolution_runs(tmp_path, mode=QUICK, refine: float = 1.03) -> list[Outcome]:
    """The runs of the resolution study (``runs_for("resolution")``): the ladder's quantities at the mode's
    dx as _LADDER_LAWS, ``refine`` x that at the finer spacings, and the checks of _CHECKS."""
    runs = []
    for h in mode.ladder:
        f = 1.0 if h == mode.dx else refine
        for key in ladder_keys(mode, h):
            law, c = _LADDER_LAWS[key]
            runs.append(write_run(tmp_path, LADDER_CASES[key][1](mode, h), law(f * c)))
    bodies = {"wedge": (lambda big=False: wedge_spec(30.0, mode, big=big), wedge_law, 1.05),
              **{f"plate{a:g}": (lambda big=False, a=a: plate_spec(a, mode, big=big), plate_law, _paper_c(a))
                 for a in BIAS_ANGLES},
              "plate30_vx55_vy20": (lambda big=False: table2_spec(1, mode, big=big), plate_law, 0.72)}
    done = {o.spec.dirname for o in runs}
    for name, (make, law, c) in bodies.items():
        domain, c0 = _CHECKS[name]
        if make().dirname not in done:  # not a ladder quantity: its run in the studies' domain
            runs.append(write_run(tmp_path, make(), law(c)))
        runs.append(write_run(tmp_path, make(True), law(domain * c)))
        if c0 is not None:
            runs.append(write_run(tmp_path, c0_check_spec(make()), law(c0 * c)))
    return runs


def test_resolution_recovers_the_changes_built_into_the_ladder_and_the_checks(tmp_path):
    runs = _resolution_runs(tmp_path)
    assert sorted(o.spec.dirname for o in runs) == sorted(s.dirname for s in runs_for("resolution", QUICK))
    sec = _section("resolution")
    STUDY_FUNCTIONS["resolution"](_ctx(tmp_path, runs), sec)
    m = sec.metrics
    assert not sec.missing  # `--only resolution` makes every run it reads
    fine = QUICK.ladder[1]
    for key, (label, _) in LADDER_CASES.items():
        metric = label.split(",")[0].replace(" ", "_").replace("/", "_")
        if key in ladder_keys(QUICK, fine):
            assert m[f"{metric}_finest_change"] == pytest.approx(0.03 / 1.03, rel=1e-6), key
        else:  # not refined in this mode: no change, and not reported missing
            assert math.isnan(m[f"{metric}_finest_change"]), key
    assert m["largest_finest_change"] == pytest.approx(0.03 / 1.03, rel=1e-6)
    for name, (domain, c0) in _CHECKS.items():
        assert m[f"confinement_{name}"] == pytest.approx(domain - 1.0, abs=1e-9), name
        if c0 is not None:
            assert m[f"c0x2_{name}"] == pytest.approx(c0 - 1.0, abs=1e-9), name
    text = "\n".join(sec.lines)
    n_fine = len(ladder_keys(QUICK, fine))
    assert f"(the {n_fine} of {len(LADDER_CASES)} with both runs)" in text
    assert "loads the body more" not in text
    for over in (QUICK.domain, QUICK.big_domain):  # the domains as the runs' cases set them
        assert f"water.depth = {float(over[0].split('=')[1]):g} m" in text
    # the biases of the 30 deg plate (root sum of squares 0.081) are the larger (15 deg: 0.063)
    assert max(BIAS_ANGLES, key=lambda a: math.hypot(*(r - 1.0 for r in _CHECKS[f"plate{a:g}"]))) == 30.0
    assert "are those of the 30 deg plate" in text and "(for the 30 deg plate)" in text
    # noiseless laws: the changes are exact, their standard errors zero, and every change is resolved
    assert "domain bias (8.0 % +- 0.0 %)" in text and "the sound-speed change (1.0 % +- 0.0 %)" in text
    for name in _CHECKS:
        assert m[f"confinement_{name}_stderr"] == pytest.approx(0.0, abs=1e-9), name
    assert "| no |" not in text and "| yes |" in text


def test_resolution_order_and_extrapolation_on_a_three_spacing_ladder(tmp_path):
    full = MODES["full"]
    c_inf, k = 0.6, 400.0  # C(h) = C_inf (1 + k h^2): second order
    runs = [write_run(tmp_path, plate_spec(30.0, full, h), plate_law(c_inf * (1.0 + k * h * h))) for h in full.ladder]
    sec = _section("resolution")
    STUDY_FUNCTIONS["resolution"](_ctx(tmp_path, runs, full), sec)
    assert sec.metrics["plate_30_deg_order"] == pytest.approx(2.0, abs=1e-6)
    assert sec.metrics["plate_30_deg_extrapolated"] == pytest.approx(c_inf, rel=1e-6)
    assert any("plate_a15" in ln for ln in sec.missing)  # the runs it lacks are listed, the rest reported


# ------------------------------------------------------------------------------------------------ c3d

def test_c3d_recovers_the_end_effect_built_into_the_3d_runs(tmp_path):
    """3D half plates whose whole force is C x the 2D force per metre x span, for a chosen C per planform:
    the study recovers C over the linear range and per depth bin, and writes the table with the issue's
    columns."""
    from ditchsim.reproduce.plan import C3D_ASPECTS, c3d_plate_specs

    specs = c3d_plate_specs(QUICK)  # the vertical entry (the inclined one's runs are left missing)
    law2 = plate_law(0.7)
    built = dict(zip(C3D_ASPECTS, (0.45, 0.6, 0.8, 0.9), strict=True))
    outcomes = [write_run(tmp_path, specs[0], law2)]
    outcomes += [_write_3d(tmp_path, s, law2, built[ar]) for s, ar in zip(specs[1:], C3D_ASPECTS, strict=True)]
    sec = _section("c3d")
    STUDY_FUNCTIONS["c3d"](_ctx(tmp_path, outcomes), sec)
    # the inclined entry stops at its missing 2D reference, and says so
    assert not sec.error and len(sec.missing) == 1 and "c3d_incl_2d" in sec.missing[0]
    for ar, c in built.items():
        assert sec.metrics[f"C_3D span/chord {ar:g}"] == pytest.approx(c, rel=1e-9)
    table = read_csv(tmp_path / "report" / "csv" / "c3d_table.csv")
    assert "aspect ratio [-]" in table.columns and "C_3D [-]" in table.columns
    np.testing.assert_allclose(table["C_3D [-]"], list(built.values()), rtol=1e-9)
    curves = read_csv(tmp_path / "report" / "csv" / "c3d_curves.csv")
    np.testing.assert_allclose(curves["C_3D [-]"], np.repeat(list(built.values()), len(curves["C_3D [-]"]) // 4),
                               rtol=1e-9)
    assert any("0.75" in line for line in sec.lines)  # the paper's value beside ours


def _write_3d(root, spec, law2, c: float, snapshot=None) -> Outcome:
    """A completed 3D run of ``spec`` (a half model) whose force is ``c`` x the 2D law per metre x its own
    span; ``snapshot(case, t)`` gives the fields of one snapshot at the last row."""
    from ditchsim.io.csv import FORCE_COLUMNS_3D
    from ditchsim.sph.layout import plan_layout

    case = load_case(spec.case, list(spec.all_overrides))
    half = plan_layout(case).body_span
    rd = RunDir(root / spec.dirname).prepare(fresh=True)
    rd.write_case(dump_case(case))
    depth = np.linspace(0.0, float(case.run.until_depth), ROWS + 1)[1:]
    t = depth / float(case.motion.vy)
    fy = c * np.asarray(law2(case, depth)) * half
    zero = np.zeros_like(fy)
    write_csv(rd.forces, FORCE_COLUMNS_3D, zip(t, depth, zero, fy, zero, strict=True))
    if snapshot is not None:
        write_vtu(rd.snapshot(0), snapshot(case, float(t[-1])))
        PvdSeries(rd.pvd).add(float(t[-1]), rd.snapshot(0))
    rd.write_summary({"status": "completed", "case_hash": case_hash(case), "steps": ROWS, "particles": 1000})
    return Outcome(spec, rd.path, "ran")


def _skin_snapshot(case, t):
    """Body particles on a 30 deg lower skin (the trailing edge lowest), loaded by a linear pressure."""
    a = math.radians(case.body.alpha_deg)
    s, z = np.meshgrid(np.linspace(0.0, 0.4, 9), np.linspace(0.0, 1.0, 6))
    s, z = s.ravel(), z.ravel()
    pos = np.column_stack([s * math.cos(a), s * math.sin(a) - 0.1, z])
    n = len(s)
    return {"position": pos, "velocity": np.zeros((n, 3)), "pressure": 1e5 * (0.4 - s),
            "density": np.full(n, 1000.0), "kind": np.full(n, 2, dtype=np.int32)}


def test_c3d_full_mode_recovers_the_inclined_plates_and_the_flaperon(tmp_path):
    """Full mode adds the plates at 55 / 20 m/s and the rigid flaperon (whole force C x its section's 2D force
    per metre x its 2 m span): the study recovers every C, writes the flaperon's table and both figures."""
    from ditchsim.reproduce.plan import C3D_ASPECTS, c3d_flaperon_specs, c3d_plate_specs

    full = MODES["full"]
    vertical, inclined = c3d_plate_specs(full), c3d_plate_specs(full, inclined=True)
    flaperon = c3d_flaperon_specs(full)
    assert len(inclined) == len(vertical) == len(C3D_ASPECTS) + 1 and len(flaperon) == 2
    assert all(load_case(s.case, list(s.all_overrides)).motion.vx == 55.0 for s in inclined)
    law2 = plate_law(0.7)
    built_v = dict(zip(C3D_ASPECTS, (0.45, 0.6, 0.8, 0.9), strict=True))
    built_i = dict(zip(C3D_ASPECTS, (0.5, 0.65, 0.85, 0.95), strict=True))
    outcomes = [write_run(tmp_path, vertical[0], law2), write_run(tmp_path, inclined[0], law2),
                write_run(tmp_path, flaperon[0], law2)]
    outcomes += [_write_3d(tmp_path, s, law2, built_v[ar]) for s, ar in zip(vertical[1:], C3D_ASPECTS, strict=True)]
    outcomes += [_write_3d(tmp_path, s, law2, built_i[ar]) for s, ar in zip(inclined[1:], C3D_ASPECTS, strict=True)]
    outcomes.append(_write_3d(tmp_path, flaperon[1], law2, 0.77, snapshot=_skin_snapshot))
    sec = _section("c3d")
    STUDY_FUNCTIONS["c3d"](_ctx(tmp_path, outcomes, full), sec)
    assert not sec.missing and not sec.error
    for ar in C3D_ASPECTS:
        assert sec.metrics[f"C_3D span/chord {ar:g}"] == pytest.approx(built_v[ar], rel=1e-9)
        assert sec.metrics[f"C_3D span/chord {ar:g} at 55 / 20 m/s"] == pytest.approx(built_i[ar], rel=1e-9)
    assert sec.metrics["C_3D flaperon, guided"] == pytest.approx(0.77, rel=1e-9)
    assert sec.metrics["C_3D flaperon, standard deviation of the bins"] == pytest.approx(0.0, abs=1e-9)
    # the 2D law is Eq. 14 with C_alpha 0.7: the whole flaperon is 0.77 x 0.7 / C_alpha(Eq. 10) of Eq. 14 x span
    assert sec.metrics["F_3D flaperon / Eq. 14 x span"] == pytest.approx(0.77 * 0.7 / c_alpha_fit(30.0), rel=1e-9)
    table = read_csv(tmp_path / "report" / "csv" / "c3d_flaperon.csv")
    np.testing.assert_allclose(table["C_3D [-]"], 0.77, rtol=1e-9)
    np.testing.assert_allclose(table["F_3D [N]"] / table["F_2D x span [N]"], 0.77, rtol=1e-9)
    names = {p.name for p in sec.figures}
    assert {"c3d_flaperon_force.png", "c3d_flaperon_footprint.png", "c3d_depth_inclined.png"} <= names
    np.testing.assert_allclose(read_csv(tmp_path / "report" / "csv" / "c3d_table_inclined.csv")["C_3D [-]"],
                               list(built_i.values()), rtol=1e-9)


def test_c3d_quick_mode_runs_the_square_inclined_plate_and_says_what_it_leaves_to_full_mode(tmp_path):
    from ditchsim.reproduce.plan import c3d_flaperon_specs, c3d_plate_specs, c3d_specs

    inclined = c3d_plate_specs(QUICK, inclined=True)
    assert len(inclined) == 2 and c3d_flaperon_specs(QUICK) == []
    assert c3d_specs(QUICK) == c3d_plate_specs(QUICK) + inclined
    law2 = plate_law(0.7)
    outcomes = [write_run(tmp_path, inclined[0], law2), _write_3d(tmp_path, inclined[1], law2, 0.65)]
    sec = _section("c3d")
    STUDY_FUNCTIONS["c3d"](_ctx(tmp_path, outcomes, QUICK), sec)
    # the one inclined plate is labelled by its own planform (span / chord 1), not by the first of C3D_ASPECTS
    assert sec.metrics["C_3D span/chord 1 at 55 / 20 m/s"] == pytest.approx(0.65, rel=1e-9)
    assert not any(k.startswith("C_3D span/chord 0.5 at") for k in sec.metrics)
    text = "\n".join(sec.lines)
    assert "C_3D is 0.650 (span / chord 1)" in text
    assert "flaperon in the guided ditching (Figs 15-16) runs in full mode only" in text


def test_c3d_is_not_biased_low_by_the_2d_forces_own_noise():
    """C_3D over the linear range is the ratio of the mean forces: with a 2D force that rings by 40 % (rms)
    about its law and a 3D force exactly C x the law, it recovers C to the noise's standard error, where a
    least-squares slope of F_3D on F_2D would come out 1 / (1 + 0.4^2) = 0.86 of it (regression dilution)."""
    from ditchsim.reproduce.studies.c3d import c3d_of

    depth = np.linspace(0.0, 0.08, 2001)[1:]
    law = 1e6 * depth
    ring = 1.0 + 0.4 * np.random.default_rng(7).standard_normal(depth.size)
    _, _, c = c3d_of(depth, 0.8 * 2.0 * law, 2.0, depth, law * ring)
    se = 0.4 / math.sqrt(np.count_nonzero(depth >= 0.02))
    assert abs(c / 0.8 - 1.0) < 4.0 * se
    sel = depth >= 0.02
    f2 = 2.0 * law[sel] * ring[sel]
    slope = np.dot(0.8 * 2.0 * law[sel], f2) / np.dot(f2, f2)
    assert slope / 0.8 < 1.0 - 10.0 * se  # what the least-squares slope would have said


# ------------------------------------------------------------------------------------------------ fsi
def _write_structure(root, spec, columns: dict) -> Outcome:
    """A completed coupled run of ``spec`` whose structure.csv holds ``columns`` (name -> values over time);
    the columns not given (the energy account) are zero."""
    from ditchsim.io.csv import STRUCTURE_COLUMNS

    case = load_case(spec.case, list(spec.all_overrides))
    rd = RunDir(root / spec.dirname).prepare(fresh=True)
    rd.write_case(dump_case(case))
    n = len(columns["time [s]"])
    data = [np.asarray(columns.get(c, np.zeros(n)), dtype=float) for c in STRUCTURE_COLUMNS]
    write_csv(rd.structure, STRUCTURE_COLUMNS, zip(*data, strict=True))
    write_csv(rd.forces, FORCE_COLUMNS, zip(columns["time [s]"], np.zeros(n), np.zeros(n), np.zeros(n), strict=True))
    rd.write_summary({"status": "completed", "case_hash": case_hash(case), "steps": n, "particles": 1000})
    return Outcome(spec, rd.path, "ran")


def test_fsi_recovers_the_gate_and_the_wedge_built_into_their_runs(tmp_path):
    """A gate whose free end moves by 0.9 x the experiment (dy by 1.1 x) and a wedge whose panel deflects by
    1.05 x the analysis: the study's tables give -10 %, +10 % and +5 %, the models' ranges beside them, and
    the flaperon's missing run is listed, not fatal."""
    from ditchsim.reproduce.plan import fsi_specs
    from ditchsim.reproduce.studies.fsi import gate_series, wedge_deflection

    specs = fsi_specs(QUICK)
    ex_dx = gate_series("antoci2007_gate.csv", "tip_dx")["experiment"]
    ex_dy = gate_series("antoci2007_gate.csv", "tip_dy")["experiment"]
    t = np.unique(np.concatenate([np.linspace(0.0, 0.3, 301), ex_dx[:, 0], ex_dy[:, 0]]))
    t = t[t >= 0.0]
    gate = {"time [s]": t, "depth [m]": np.full(t.size, 0.14),
            "tip_dx [m]": 0.9 * np.interp(t, np.r_[0.0, ex_dx[:, 0]], np.r_[0.0, ex_dx[:, 1]]),
            "tip_dy [m]": 1.1 * np.interp(t, ex_dy[:, 0], ex_dy[:, 1])}
    ref_w = wedge_deflection()
    tw = np.linspace(0.0, 0.0022, 221)
    wedge = {"time [s]": tw, "depth [m]": 30.0 * tw,
             "w_mid [m]": 1.05 * np.interp(tw, ref_w[:, 0], ref_w[:, 1]) / math.cos(math.radians(10.0))}
    outcomes = [_write_structure(tmp_path, specs[1], gate), _write_structure(tmp_path, specs[2], wedge)]
    sec = _section("fsi")
    STUDY_FUNCTIONS["fsi"](_ctx(tmp_path, outcomes), sec)
    assert not sec.error
    assert len(sec.missing) == 1 and "flaperon_fsi" in sec.missing[0]
    assert sec.metrics["gate_peak_dx"] == pytest.approx(0.9 * ex_dx[:, 1].max(), rel=1e-9)
    assert sec.metrics["gate_peak_time"] == pytest.approx(ex_dx[np.argmax(ex_dx[:, 1]), 0], rel=1e-9)
    assert sec.metrics["gate_peak_dy"] == pytest.approx(1.1 * ex_dy[:, 1].max(), rel=1e-9)
    assert sec.metrics["wedge_w_22ms"] == pytest.approx(1.05 * np.interp(0.0022, ref_w[:, 0], ref_w[:, 1]), rel=1e-9)
    text = "\n".join(sec.lines)
    assert "| -10% |" in text and "| +10% |" in text and "| +5% |" in text
    # the published models' peak range (from their file, not from the run) stands beside the experiment
    models = gate_series("antoci2007_gate_models.csv", "tip_dx")
    assert set(models) == {"yang2012", "khayyer2018", "ng2020"}
    peaks = [r[:, 1].max() * 1e3 for r in models.values()]
    assert f"{min(peaks):.3g}-{max(peaks):.3g}" in text
    assert "E 12 MPa, nu 0.4, plane stress" in text
