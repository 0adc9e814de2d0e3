"""Without gravity a constant-speed entry has no velocity scale but V itself, and the c0 rule scales with V:
the whole weakly-compressible simulation is then self-similar, F / V^2 a function of depth alone. This is the
exact form, in our scheme, of the paper's equivalence of a vertical impact at V0 with any other speed (Eq. 12,
Table 2), and it would fail if any part of the scheme (time step, viscosity, c0) broke the scaling."""

import numpy as np
import pytest

from ditchsim.cases import load_case
from ditchsim.sph.simulation import Simulation


def _run(v):
    case = load_case("plate30", ["numerics.dx=0.01", "run.until_depth=0.02", f"motion.vy={v}"])
    sim = Simulation.from_case(case)
    rows = []
    while sim.depth < 0.02:
        r = sim.step()
        rows.append((r.depth, r.fy / v ** 2, sim.step_count))
    return np.array(rows), sim.scheme.c0


def test_force_over_speed_squared_is_the_same_function_of_depth():
    a, c_a = _run(10.0)
    b, c_b = _run(41.76)  # the equivalent vertical speed of 55 / 10 m/s ditching (Table 2)
    assert c_b / c_a == pytest.approx(4.176, rel=1e-12)
    assert len(a) == len(b)
    np.testing.assert_allclose(b[:, 0], a[:, 0], rtol=1e-9)
    scale = np.max(np.abs(a[:, 1]))
    np.testing.assert_allclose(b[:, 1], a[:, 1], rtol=0, atol=1e-10 * scale)  # measured: 2e-14
