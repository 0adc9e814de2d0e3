"""The flexible body's beam alone, without water: Turek & Hron's CSM1 (static) and CSM3 (dynamic) flag
under its own weight, with the co-rotational layered Timoshenko beams of ditchsim.structure (reference data
in validation/turek_hron_csm.csv, with its source). The beam is the plane-strain strip of the benchmark:
homogeneous_section with nu = 0.4 has the modulus E / (1 - nu^2) along the beam."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from ditchsim.structure import solver, static
from ditchsim.structure.beam_section import homogeneous_section
from ditchsim.structure.frame import Frame
from tests.conftest import VALIDATION

L, H, RHO, E, NU, G = 0.35, 0.02, 1000.0, 1.4e6, 0.4, 2.0
N = 32  # elements along the flag


def _reference() -> dict[tuple[str, str], float]:
    with open(VALIDATION / "turek_hron_csm.csv", encoding="utf-8") as fh:
        rows = csv.DictReader(ln for ln in fh if not ln.startswith("#"))
        return {(r["test"], r["quantity"]): float(r["value"]) for r in rows}


REF = _reference()


def _flag() -> Frame:
    x = np.linspace(0.0, L, N + 1)
    return Frame(np.c_[x, 0 * x], np.c_[np.arange(N), np.arange(1, N + 1)], np.zeros(N, int),
                 [homogeneous_section(E, NU, RHO, H)])


def _weight(fr: Frame) -> np.ndarray:
    return -fr.mass[1::3] * G  # lumped nodal weights [N per m of span]


def test_csm1_static_tip_displacement_under_gravity_within_3_percent():
    fr = _flag()
    f = np.zeros(3 * (N + 1))
    f[1::3] = _weight(fr)
    u = static.solve(fr, f, np.array([0, 1, 2]), n_increments=5).u
    assert u[3 * N + 1] == pytest.approx(REF["CSM1", "uy_A"], rel=0.03)
    # the shortening of the chord is a purely geometric (large-rotation) effect: linear theory gives 0
    assert u[3 * N] == pytest.approx(REF["CSM1", "ux_A"], rel=0.03)


def test_csm3_oscillation_under_gravity_frequency_mean_and_amplitude_within_3_percent():
    fr = _flag()
    w = _weight(fr)
    t, ux, uy = [], [], []

    def record(s):
        t.append(s.t)
        ux.append(s.u[3 * N])
        uy.append(s.u[3 * N + 1])

    solver.run(fr, solver.SolverOptions(t_end=5.0, output_interval=2e-3),
               supports=solver.Supports(fixed=np.array([0, 1, 2])),
               loads=[solver.NodalLoad(np.arange(1, 3 * (N + 1), 3), lambda _t: w)], on_output=record)
    t, ux, uy = (np.array(a) for a in (t, ux, uy))
    mean, amp = 0.5 * (uy.max() + uy.min()), 0.5 * (uy.max() - uy.min())
    s = uy - mean
    i = np.flatnonzero(np.sign(s[:-1]) != np.sign(s[1:]))
    tz = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
    freq = (len(tz) - 1) / (2.0 * (tz[-1] - tz[0]))
    assert len(tz) >= 9  # at least four periods measured
    assert freq == pytest.approx(REF["CSM3", "frequency"], rel=0.03)
    assert mean == pytest.approx(REF["CSM3", "uy_A_mean"], rel=0.03)
    assert amp == pytest.approx(REF["CSM3", "uy_A_amplitude"], rel=0.03)
    # undamped and started from rest: the tip returns to (nearly) the undeformed position each period
    assert uy.max() == pytest.approx(0.0, abs=0.03 * amp)
    assert 0.5 * (ux.max() + ux.min()) == pytest.approx(REF["CSM3", "ux_A_mean"], rel=0.1)
