"""Non-finite and overflowing inputs of ``theory``, ``envelope`` and ``sweep``: one line on stderr naming the
option, exit code 2, no traceback, no inf/NaN in an output with exit 0, and no hang.

Every check must come before any computation: the computing functions are replaced here by ones that fail
the test at once (:func:`no_compute`), so a check that slipped behind a computation fails instead of hanging.
"""

from __future__ import annotations

import math

import pytest

from ditchsim.errors import InputError, check_range
from tests.conftest import run_cli

# the theory tables and integrator a command calls once its options are checked
_COMPUTE = ["ditchsim.theory.cli.force_table", "ditchsim.theory.cli.stress_table", "ditchsim.theory.cli.envelope_table",
            "ditchsim.theory.cli.rupture_depth_table", "ditchsim.theory.cli.equivalence_table",
            "ditchsim.theory.entry.solve_ivp", "ditchsim.post.envelope_sph.read_sweep",
            "ditchsim.post.envelope_sph.fit_sweep"]


@pytest.fixture
def no_compute(monkeypatch):
    def refuse(*_a, **_k):
        raise AssertionError("computed before the options were checked")

    for target in _COMPUTE:
        monkeypatch.setattr(target, refuse)


@pytest.fixture
def sweep_dir(tmp_path):
    """A small valid sweep.csv (as ``ditchsim sweep`` writes it) for ``ditchsim envelope --sph``."""
    rows = ["point,status,run_dir,motion.vx [m/s],motion.vy [m/s],body.alpha_deg [deg],C_alpha_eff [-],"
            "C_alpha_eff_stderr [-],Fy_peak [N/m]"]
    for i, (vx, vy) in enumerate([(5.0, 10.0), (20.0, 10.0), (40.0, 10.0), (68.42, 10.16), (50.0, 5.0)]):
        rows.append(f"{i},completed,runs/p{i:03d},{vx!r},{vy!r},30.0,{0.62 + 0.035 * math.log(vx / vy)!r},0.01,1.0")
    d = tmp_path / "sweep"
    d.mkdir()
    (d / "sweep.csv").write_text("\n".join(rows) + "\n")
    return d


def assert_one_line_error(code, out, err, needle):
    assert code == 2, (code, err)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ditchsim: error: ") and needle in lines[0], lines[0]
    assert out == ""


# ------------------------------------------------------------------------------------ check_range itself


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, "inf", 10**400])
@pytest.mark.parametrize("lo, hi", [(None, None), (0.0, None), (None, 1.0), (0.0, 1.0)])
def test_check_range_refuses_non_finite_whatever_the_bounds(value, lo, hi):
    with pytest.raises(InputError, match=r"^--x = .* (is not finite|is too large for a float); allowed: a finite "
                                         r"number in ") as e:
        check_range("--x", value, lo, hi)
    assert "\n" not in str(e.value)


def test_check_range_still_passes_finite_values():
    assert check_range("--x", 1e300, 0.0, None, lo_open=True) == 1e300
    assert check_range("--x", -2, None, 0.0) == -2.0


# -------------------------------------------------------------- defect 1: inf/nan in every numeric option


THEORY_NUMERIC = {
    "force": ["--vx", "--vy", "--alpha", "--span", "--rho", "--c-alpha"],
    "stress": ["--vx", "--vy", "--alpha", "--c-sigma", "--c3d", "--d", "--w", "--t-ply", "--c-alpha", "--rho",
               "--span"],
    "envelope": ["--sigma-r", "--alpha", "--c-sigma", "--c3d", "--d", "--w", "--t-ply", "--c-alpha", "--rho"],
    "entry": ["--mass", "--vy", "--alpha", "--until-depth", "--gravity", "--span", "--rho", "--c-alpha"],
    "calpha": ["--alpha"],
}
CASES = [(cmd, opt, v) for cmd, opts in THEORY_NUMERIC.items() for opt in opts for v in ("inf", "-inf", "nan")]


@pytest.mark.parametrize("cmd, option, value", CASES)
def test_theory_option_non_finite_is_refused(cmd, option, value, no_compute):
    extra = ["--body", "plate"] if cmd == "entry" and option == "--c-alpha" else []
    assert_one_line_error(*run_cli("theory", cmd, option, value, *extra), option)


@pytest.mark.parametrize("args, option", [
    (["theory", "envelope", "--vx", "60", "--vy", "10", "--w", "inf"], "--w"),
    (["theory", "envelope", "--vx", "60", "--vy", "inf"], "--vy"),
    (["theory", "envelope", "--vx", "inf", "--vy", "10"], "--vx"),
    (["theory", "envelope", "--depth", "inf"], "--depth"),
    (["theory", "equivalence", "--vx", "inf", "--vy", "2"], "--vx"),
    (["theory", "equivalence", "--vx", "2", "--vy", "nan"], "--vy"),
    (["theory", "equivalence", "--vn", "inf"], "--vn"),
    (["theory", "equivalence", "--vn", "nan"], "--vn"),
    (["theory", "stress", "--c-sigma", "2", "--c-sigma", "inf", "--force"], "--c-sigma"),
    (["theory", "stress", "--c-sigma", "nan", "--force"], "--c-sigma"),
    (["theory", "calpha", "--alpha", "15", "--alpha", "inf"], "--alpha"),
])
def test_theory_non_finite_in_combinations(args, option, no_compute):
    assert_one_line_error(*run_cli(*args), option)


@pytest.mark.parametrize("option", ["--sigma-r", "--depth", "--rho", "--c3d", "--d", "--w", "--t-ply", "--c-sigma"])
@pytest.mark.parametrize("value", ["inf", "nan"])
def test_envelope_sph_option_non_finite_is_refused_before_the_sweep_is_read(option, value, sweep_dir, no_compute):
    assert_one_line_error(*run_cli("envelope", "--sph", str(sweep_dir), option, value), option)
    assert not (sweep_dir / "envelope").exists()


@pytest.mark.parametrize("args, option", [
    (["theory", "force", "--vx", "1e300"], "--vx"),
    (["theory", "force", "--depth", "1e308"], "--depth"),
    (["theory", "stress", "--d", "1e300"], "--d"),
    (["theory", "equivalence", "--vn", "1e308"], "--vn"),
    (["theory", "entry", "--vy", "1e300"], "--vy"),
    (["theory", "entry", "--rho", "1e308", "--span", "1e308"], "--rho"),
    (["theory", "entry", "--gravity", "1e300"], "--gravity"),
])
@pytest.mark.filterwarnings("error")  # no numpy RuntimeWarning either
def test_finite_options_that_overflow_a_float_are_refused(args, option):
    # computed (closed form, or an integration refused before it starts or as soon as it fails): fast
    assert_one_line_error(*run_cli(*args), option)


def test_rupture_depth_of_a_still_approach_is_still_inf():
    # Vn = 0: the stress never grows, the depth before rupture is inf; a result, not an overflow
    code, out, err = run_cli("theory", "envelope", "--vx", "0", "--vy", "0")
    assert code == 0 and out.strip().splitlines()[1].split(",")[-1] == "inf"


# ------------------------------------------------------------------- defect 2: depth ranges, sweep axes


@pytest.mark.parametrize("depth", ["0:inf:1", "-inf:0:1", "0:1:inf", "inf:inf:1", "nan:1:0.1", "0:nan:0.1",
                                   "0:1:nan", "inf", "-inf", "nan", "-1e308:1e308:1e300"])
@pytest.mark.parametrize("cmd", ["force", "stress"])
@pytest.mark.filterwarnings("error")  # no numpy RuntimeWarning before the error line
def test_depth_range_with_non_finite_parts_is_refused(cmd, depth, no_compute):
    assert_one_line_error(*run_cli("theory", cmd, "--depth", depth), "--depth")


@pytest.mark.parametrize("depth, count", [("0:1:1e-300", "1e+300"), ("0:1:5e-324", "more than 1e308"),
                                          ("0:1e6:1", "1,000,001"), ("0:1e300:1", "1e+300")])
@pytest.mark.filterwarnings("error")
def test_depth_range_with_too_many_points_is_refused_with_the_count(depth, count, no_compute):
    code, out, err = run_cli("theory", "force", "--depth", depth)
    assert_one_line_error(code, out, err, "--depth")
    assert f"gives {count} depths" in err and "at most 1,000,000" in err


def test_depth_range_at_the_limit_is_still_made():
    from ditchsim.theory.cli import MAX_DEPTHS, parse_depth

    assert parse_depth("0:1:0.25").tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert parse_depth(f"0:{MAX_DEPTHS - 1}:1").size == MAX_DEPTHS


def _sweep_spec(tmp_path, axis):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nname = "t"\nbase = "wedge30"\n[axes]\n' f'"motion.vy" = {axis}\n')
    return spec


@pytest.mark.parametrize("axis, words", [
    ("{start = 1, stop = 1e308, step = 1e-300}", ["more than 1e308 values", "at most 100000"]),
    ("{start = 1, stop = 2, step = 5e-324}", ["more than 1e308 values"]),
    ("{start = 1, stop = 1e20, step = 1}", ["1e+20 values"]),
    ("{start = -1e308, stop = 1e308, step = 1e307}", ["overflows a float"]),
    ("{start = -1e308, stop = 1e308, num = 3}", ["overflows a float"]),
])
def test_sweep_axis_with_an_overflowing_count_is_refused_naming_the_axis(tmp_path, axis, words):
    code, out, err = run_cli("sweep", str(_sweep_spec(tmp_path, axis)), "--dry-run")
    assert_one_line_error(code, out, err, "axes.motion.vy")
    for w in words:
        assert w in err, err


# ------------------------------------------------------------------------ defect 3: theory entry --c-alpha


@pytest.mark.parametrize("value", ["-1", "0", "nan", "inf", "-inf"])
@pytest.mark.parametrize("body", ["plate", "wedge"])
def test_entry_c_alpha_has_the_range_of_force_and_stress(value, body, no_compute):
    assert_one_line_error(*run_cli("theory", "entry", "--body", body, "--c-alpha", value), "--c-alpha")
    # the same refusal as force and stress give
    for cmd in ("force", "stress"):
        code, _, err = run_cli("theory", cmd, "--c-alpha", value)
        assert code == 2 and "--c-alpha" in err


def test_entry_with_a_valid_c_alpha_still_runs():
    code, out, err = run_cli("theory", "entry", "--body", "plate", "--c-alpha", "0.7", "--mass", "50")
    assert code == 0 and "peak deceleration" in err
    assert "inf" not in out and "nan" not in out
