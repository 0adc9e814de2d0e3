"""The 2D passes over the neighbour list against the cell walk they replace: the same numbers, bit for bit.

Two implementations of the same sums (neighbours.PairList read by equations.listed_rates and
boundary.extrapolate_wall_pressure_listed; the cell walk of equations.rates(2) and boundary.wall_pressure(2),
which 3D uses): every term is computed in the same order from the same operands, so the results must be
identical, not close. A splashing plate entry (fluid, tank, body and spray particles) after some steps.
"""

import numpy as np

from ditchsim.cases import load_case
from ditchsim.sph import boundary, equations, neighbours
from ditchsim.sph.kernels import kernel_gradient_factors
from ditchsim.sph.simulation import Simulation


def test_listed_passes_equal_the_cell_walk_bit_for_bit():
    sim = Simulation.from_case(load_case("plate30", ["numerics.dx=0.01"]))
    for _ in range(40):
        sim.step()
    s, g, c, q = sim.scheme, sim.grid, sim.cells, sim.pairs
    assert q is not None and (sim.kind == 2).any() and (sim.kind == 1).any()
    cont_walk, mom_walk = equations.rates(2)
    cont_list, mom_list = equations.listed_rates()
    mirror = (0, 0.0, 0, 0)

    drho_walk = np.empty_like(sim.drho)
    cont_walk(sim.pos, sim.vel, sim.rho, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, g.ncz, s.h, s.kid,
              s.mass, s.c0, s.delta, s.rho0, s.gravity, drho_walk, *mirror)
    drho_list = np.empty_like(sim.drho)
    rec = neighbours.PairList(len(sim.rho), s.h / s.dx)
    biggest = cont_list(sim.pos, sim.vel, sim.rho, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, s.h, s.kid,
                        s.mass, s.c0, s.delta, s.rho0, s.gravity, drho_list, rec.cap, rec.nbr, rec.nbf, rec.count)
    assert biggest <= rec.cap
    np.testing.assert_array_equal(drho_list, drho_walk)
    assert np.abs(drho_walk).max() > 0.0

    # the list the continuity pass records: every neighbour within 2h (a dummy's fluid ones), with its F, by
    # brute force; and the one the simulation itself filled, entry for entry
    f_scale = abs(kernel_gradient_factors(np.zeros(1), s.h)[0])
    for i in range(0, len(sim.rho), 7):
        k = rec.count[i]
        d2 = np.sum((sim.pos - sim.pos[:, i:i + 1]) ** 2, axis=0)
        near = (d2 < 4.0 * s.h * s.h) & (np.arange(len(sim.rho)) != i)
        if sim.kind[i] != 0:
            near &= sim.kind == 0
        assert k == near.sum()
        assert set(rec.nbr[i, :k].tolist()) == set(np.flatnonzero(near).tolist())
        np.testing.assert_allclose(rec.nbf[i, :k], kernel_gradient_factors(np.sqrt(d2[rec.nbr[i, :k]]), s.h),
                                   rtol=1e-12, atol=1e-12 * f_scale)
        np.testing.assert_array_equal(rec.nbr[i, :k], q.nbr[i, :k])
        np.testing.assert_array_equal(rec.nbf[i, :k], q.nbf[i, :k])
    np.testing.assert_array_equal(rec.count, q.count)

    b = sim._kin
    pf = s.p_floor if s.p_floor is not None else 0.0
    p_walk, rho_walk = sim.p.copy(), sim.rho.copy()
    boundary.wall_pressure(2)(sim.pos, rho_walk, p_walk, sim.kind, sim.pid, c.cell_sorted, c.cell_start, g.ncx,
                              g.ncy, g.ncz, s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf,
                              s.p_floor is not None, *mirror)
    p_list, rho_list = sim.p.copy(), sim.rho.copy()
    boundary.extrapolate_wall_pressure_listed(sim.pos, rho_list, p_list, sim.kind, sim.pid, rec.nbr, rec.count,
                                              s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf,
                                              s.p_floor is not None)
    np.testing.assert_array_equal(p_list, p_walk)
    np.testing.assert_array_equal(rho_list, rho_walk)
    assert np.abs(p_walk[sim.kind == 2]).max() > 0.0

    acc_walk, mu_walk = np.empty_like(sim.acc), np.empty_like(sim.mu)
    mom_walk(sim.pos, sim.vel, rho_walk, p_walk, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, g.ncz, s.h,
             s.kid, s.mass, s.c0, s.alpha, s.alpha_wall, s.gravity, acc_walk, mu_walk, *mirror)
    acc_list, mu_list = np.empty_like(sim.acc), np.empty_like(sim.mu)
    mom_list(sim.pos, sim.vel, rho_list, p_list, sim.kind, rec.nbr, rec.nbf, rec.count, s.h, s.mass, s.c0, s.alpha,
             s.alpha_wall, s.gravity, acc_list, mu_list)
    np.testing.assert_array_equal(acc_list, acc_walk)
    np.testing.assert_array_equal(mu_list, mu_walk)
    assert np.abs(acc_walk[:, sim.kind == 2]).max() > 0.0


def test_a_run_with_the_list_equals_one_without_bit_for_bit():
    """numerics.neighbour_list changes the cost, not the numbers: the flexible gate in its dam break (fluid,
    tank and the beam's body particles) reaches the same state with and without it."""
    states = []
    for flag in ("true", "false"):
        sim = Simulation.from_case(load_case("elastic_gate", ["numerics.dx=0.002", f"numerics.neighbour_list={flag}"]))
        assert (sim.pairs is not None) == (flag == "true")
        for _ in range(30):
            sim.step()
        states.append(sim.state_arrays())
    for k in states[0]:
        np.testing.assert_array_equal(states[0][k], states[1][k], err_msg=k)


def test_rows_too_short_for_a_step_grow_and_the_step_stays_exact():
    """A particle with more neighbours than the rows hold (rows cut to 6 here) makes the continuity pass's
    list incomplete: the rows grow, the list is built again, and the step equals the cell walk's."""
    sims = [Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", f"numerics.neighbour_list={flag}"]))
            for flag in ("true", "false")]
    listed, walked = sims
    for _ in range(5):
        for sim in sims:
            sim.step()
    listed.pairs.grow(5)
    short = listed.pairs.cap
    for _ in range(5):
        for sim in sims:
            sim.step()
    assert short < listed.pairs.cap and listed.pairs.count.max() <= listed.pairs.cap
    a, b = listed.state_arrays(), walked.state_arrays()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
