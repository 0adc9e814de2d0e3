"""The 2D passes over the neighbour list against the cell walk they replace: the same numbers, bit for bit.

Two implementations of the same sums (neighbours.PairList read by equations.listed_rates and
boundary.extrapolate_wall_pressure_listed; the cell walk of equations.rates(2) and boundary.wall_pressure(2),
which 3D uses): every term is computed in the same order from the same operands, so the results must be
identical, not close (numerics.neighbour_skin = 0: the neighbours found by the cell walk every step). A
splashing plate entry (fluid, tank, body and spray particles) after some steps. With the skin (the candidates
kept across steps, neighbours.SkinList) the list holds the same neighbours with the same F, in the order of the
last rebuild's walk, and a run differs from one without it by the rounding of its sums' order alone.
"""

import numpy as np
import pytest

from ditchsim.cases import load_case
from ditchsim.sph import boundary, equations, neighbours
from ditchsim.sph.kernels import kernel_gradient_factors, kernel_values
from ditchsim.sph.simulation import Simulation


def _walked_passes(sim):
    """(p, rho, acc, mu) of the cell walk's wall-pressure and momentum passes (boundary.wall_pressure(2),
    equations.rates(2)) from the simulation's present state (its pressures as they stand, its fluid's)."""
    s, g, c, b = sim.scheme, sim.grid, sim.cells, sim._kin
    mirror = (0, 0.0, 0, 0)
    pf = s.p_floor if s.p_floor is not None else 0.0
    p, rho = sim.p.copy(), sim.rho.copy()
    boundary.wall_pressure(2)(sim.pos, rho, p, sim.kind, sim.pid, c.cell_sorted, c.cell_start, g.ncx, g.ncy, g.ncz,
                              s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf, s.p_floor is not None, *mirror)
    acc, mu = np.empty_like(sim.acc), np.empty_like(sim.mu)
    equations.rates(2)[1](sim.pos, sim.vel, rho, p, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, g.ncz, s.h,
                          s.kid, s.mass, s.c0, s.alpha, s.alpha_wall, s.gravity, acc, mu, *mirror)
    return p, rho, acc, mu


def test_listed_passes_equal_the_cell_walk_bit_for_bit():
    sim = Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", "numerics.neighbour_skin=0"]))
    for _ in range(40):
        sim.step()
    s, g, c, q = sim.scheme, sim.grid, sim.cells, sim.pairs
    assert q is not None and (sim.kind == 2).any() and (sim.kind == 1).any()
    cont_walk = equations.rates(2)[0]
    cont_list, mom_list = equations.listed_rates()
    mirror = (0, 0.0, 0, 0)

    drho_walk = np.empty_like(sim.drho)
    cont_walk(sim.pos, sim.vel, sim.rho, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy, g.ncz, s.h, s.kid,
              s.mass, s.c0, s.delta, s.rho0, s.gravity, drho_walk, *mirror)
    drho_list = np.empty_like(sim.drho)
    rec = neighbours.PairList(len(sim.rho), s.h / s.dx)
    biggest = cont_list(sim.pos, sim.vel, sim.rho, sim.kind, c.cell_sorted, c.cell_start, g.ncx, g.ncy,
                        *sim._no_candidates, s.h, s.kid, s.mass, s.c0, s.delta, s.rho0, s.gravity, drho_list, rec.cap,
                        rec.nbr, rec.nbf, rec.count)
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
    p_walk, rho_walk, acc_walk, mu_walk = _walked_passes(sim)
    p_list, rho_list = sim.p.copy(), sim.rho.copy()
    boundary.extrapolate_wall_pressure_listed(sim.pos, rho_list, p_list, sim.kind, sim.pid, rec.nbr, rec.count,
                                              s.h, s.kid, s.rho0, s.b, s.gravity, b.b0, b.pa, pf,
                                              s.p_floor is not None)
    np.testing.assert_array_equal(p_list, p_walk)
    np.testing.assert_array_equal(rho_list, rho_walk)
    assert np.abs(p_walk[sim.kind == 2]).max() > 0.0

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
        sim = Simulation.from_case(load_case("elastic_gate", ["numerics.dx=0.002", f"numerics.neighbour_list={flag}",
                                                              "numerics.neighbour_skin=0"]))
        assert (sim.pairs is not None) == (flag == "true")
        for _ in range(30):
            sim.step()
        states.append(sim.state_arrays())
    for k in states[0]:
        np.testing.assert_array_equal(states[0][k], states[1][k], err_msg=k)


def test_rows_too_short_for_a_step_grow_and_the_step_stays_exact():
    """A particle with more neighbours than the rows hold (rows cut to 6 here) makes the continuity pass's
    list incomplete: the rows grow, the list is built again, and the step equals the cell walk's."""
    sims = [Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", f"numerics.neighbour_list={flag}",
                                                       "numerics.neighbour_skin=0"]))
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


def _sorted_pairs(q, i):
    """Particle i's row of a PairList as (neighbour, F) pairs in neighbour order."""
    k = q.count[i]
    order = np.argsort(q.nbr[i, :k], kind="stable")
    return q.nbr[i, :k][order], q.nbf[i, :k][order]


def _walked_list(sim):
    """The list the cell walk finds on the simulation's current positions, sorted afresh on cells of side 1.01 h:
    (the permutation of that sort, the list in its order). Cells of side h exactly can lose a lattice pair at
    2h less a rounding error (r/2h = 1 - 4e-16 was seen, with F ~ 1e-48 of its scale): the cell of the one
    particle rounds down to 3 cells away. The 1 % margin keeps such a pair within reach."""
    s, n = sim.scheme, len(sim.rho)
    grid = neighbours.CellGrid.covering(*sim.layout.domain, 1.01 * s.h)
    cl = neighbours.CellList(grid, n)
    order = cl.build(sim.pos).copy()
    pos = np.ascontiguousarray(sim.pos[:, order])
    vel, rho, kind = np.ascontiguousarray(sim.vel[:, order]), sim.rho[order], sim.kind[order]
    rec = neighbours.PairList(n, s.h / s.dx)
    cont_list, _ = equations.listed_rates()
    rec.fill(lambda *rows: cont_list(pos, vel, rho, kind, cl.cell_sorted, cl.cell_start, grid.ncx, grid.ncy,
                                     *sim._no_candidates, s.h, s.kid, s.mass, s.c0, s.delta, s.rho0, s.gravity,
                                     np.empty(n), *rows))
    return order, rec


def test_with_the_skin_the_list_holds_the_walks_neighbours_and_F_at_every_step():
    """Between rebuilds the state is not sorted and the cells are the last rebuild's: the list found among the
    candidates holds, at every step, the same neighbours with the same F bit for bit (F comes from the pair's
    distance alone) as the cell walk on the current positions, in a splashing plate entry whose body moves through
    the water; and the cells (h + s/2 wide) still let a probe find every particle within 2h."""
    sim = Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", "numerics.neighbour_skin=0.3"]))
    s, q = sim.scheme, sim.pairs
    assert sim.skin is not None and sim.grid.size == pytest.approx(1.15 * s.h)
    n = len(sim.rho)
    for _ in range(60):  # into the water: the body's particles and the probes have fluid neighbours
        sim.step()
    assert np.abs(sim.force).max() > 0.0
    start = sim.skin.rebuilds
    steps, kept, wet_checks, excluded = 40, 0, 0, 0
    for step in range(steps):
        before = sim.skin.rebuilds
        sim.step()
        if sim.skin.rebuilds == before:  # the cells are an earlier step's: a probe still finds every particle
            kept += 1
            if kept % 4 == 1:
                wet_checks += _check_probes(sim)
        order, rec = _walked_list(sim)
        back = np.empty(n, dtype=np.int64)
        back[order] = np.arange(n)  # sorted slot of each particle
        for i in range(step % 5, n, 5):
            nb, f = _sorted_pairs(q, i)
            # spray excluded in this step, after the list was recorded: the listed passes skip it (the test
            # below), as the walk after the exclusion does not find it
            live = sim.kind[nb] < 3
            excluded += int(np.count_nonzero(~live))
            nb, f = nb[live], f[live]
            k = back[i]
            nb_walk = order[rec.nbr[k, :rec.count[k]]]
            srt = np.argsort(nb_walk, kind="stable")
            np.testing.assert_array_equal(nb, nb_walk[srt])
            np.testing.assert_array_equal(f, rec.nbf[k, :rec.count[k]][srt])
    # the list was kept over most steps and rebuilt when the particles had moved
    assert sim.skin.rebuilds - start >= 1 and kept >= steps // 2 and wet_checks >= 2


def _check_probes(sim) -> bool:
    """The probes' Shepard sums over the simulation's cells equal the brute-force ones; whether any was wet."""
    h = sim.scheme.h
    pts = sim.probe_points()
    got = sim.probe_pressures()
    wet = sim.kind == 0
    for p, v in zip(pts, got, strict=True):
        r = np.hypot(sim.x[wet] - p[0], sim.y[wet] - p[1])
        w = kernel_values(r, h) * (r < 2.0 * h)
        assert v == pytest.approx(np.sum(w * sim.p[wet]) / np.sum(w) if w.sum() > 0 else 0.0, rel=1e-12, abs=1e-9)
    return bool(np.abs(got).max() > 0.0)


def test_a_particle_excluded_after_the_list_was_recorded_drops_out_of_the_listed_passes():
    """exclude_spray runs between the continuity pass, which records the list, and the wall-pressure and momentum
    passes, which read it: a particle it parks far away must drop out of them as it drops out of the cell walk
    (by its distance), bit for bit, not enter them with its recorded F and its new, huge distance."""
    sim = Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", "numerics.neighbour_skin=0"]))
    for _ in range(40):
        sim.step()
    s, q = sim.scheme, sim.pairs
    sim._continuity()  # records the list of the present positions
    # a fluid particle beside the body, in a wall particle's and a fluid particle's rows: excluded now
    body = np.flatnonzero(sim.kind == 2)
    near = [j for j in np.flatnonzero(sim.kind == 0)
            if np.min(np.hypot(sim.x[body] - sim.x[j], sim.y[body] - sim.y[j])) < 1.5 * s.h]
    j = int(near[0])
    listed_by = [i for i in range(len(sim.rho)) if j in q.nbr[i, :q.count[i]]]
    assert any(sim.kind[i] == 2 for i in listed_by) and any(sim.kind[i] == 0 for i in listed_by)
    sim.kind[j] = 3
    sim.pos[:, j] = sim._park
    sim.vel[:, j] = 0.0
    sim._momentum()  # the listed wall pressure and momentum
    p_walk, rho_walk, acc_walk, mu_walk = _walked_passes(sim)
    np.testing.assert_array_equal(sim.p, p_walk)
    np.testing.assert_array_equal(sim.rho, rho_walk)
    np.testing.assert_array_equal(sim.acc, acc_walk)
    np.testing.assert_array_equal(sim.mu, mu_walk)


def test_a_run_with_the_skin_differs_from_one_without_by_rounding_alone():
    """The same neighbours in another order: after 60 steps of the plate entry (body, walls, splash) the state
    agrees to about the rounding of its sums (positions to 1e-12 of dx, densities and velocities to 1e-9 relative),
    while the neighbour search ran a fraction of the steps."""
    sims = [Simulation.from_case(load_case("plate30", ["numerics.dx=0.01", f"numerics.neighbour_skin={s}"]))
            for s in (0.0, 0.3)]
    for _ in range(60):
        for sim in sims:
            sim.step()
    a, b = (sim.state_arrays() for sim in sims)
    dx = sims[0].scheme.dx
    order = [np.argsort(st["pid"]) for st in (a, b)]  # the two runs' particles are in different orders
    for k in ("x", "y"):
        np.testing.assert_allclose(a[k][order[0]], b[k][order[1]], rtol=0.0, atol=1e-12 * dx, err_msg=k)
    vmax = np.abs(a["vy"]).max()
    for k in ("vx", "vy"):
        np.testing.assert_allclose(a[k][order[0]], b[k][order[1]], rtol=0.0, atol=1e-9 * vmax, err_msg=k)
    np.testing.assert_allclose(a["rho"][order[0]], b["rho"][order[1]], rtol=1e-9, err_msg="rho")
    assert sims[0].force[1] == pytest.approx(sims[1].force[1], rel=1e-8)
    assert abs(sims[0].force[1]) > 0.0
    assert sims[1].skin.rebuilds < 30
