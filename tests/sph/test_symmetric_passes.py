"""The symmetric passes (each fluid pair evaluated once, its share added to both particles) against the gather
(each particle sums all its neighbours itself), which transcribes the equations term by term.

The two compute the same sums with their terms in another order, so they agree to round-off: within 1e-12 of
each array's largest entry (a sum of ~100 terms of one sign loses at most ~1e-14 relative to reordering; a term
that were lost or counted twice would move a particle's rate by ~1 % of the scale). max |mu_ij| is a max over
the same values, computed from the same operands, negated exactly: it must be identical. Set-ups with every
kind of neighbour: a splashing plate (fluid, tank, body, spray) in 2D, and in 3D a plate beside a free-slip
symmetry plane (mirror images) in a tank with walls.
"""

import numba
import numpy as np
import pytest

from ditchsim.cases import load_case
from ditchsim.sph import equations, neighbours
from ditchsim.sph.simulation import Simulation

SETUPS = {
    "2d plate": ("plate30", ["numerics.dx=0.01"], 40),
    "3d plate at a symmetry plane": ("plate30", ["case.dimension=3", "numerics.dx=0.025", "body.span=0.1",
                                                 "tank.z_low=symmetry"], 25),
}


def _passes(sim, threads=None, chunk=1):
    """(drho, acc, mu) by the gather and by the symmetric passes from the simulation's present state, on
    ``threads`` Numba threads (all when None), the blocks handed out ``chunk`` at a time (0: in equal shares)."""
    s, g, c, dim = sim.scheme, sim.grid, sim.cells, sim.dim
    mirror = sim._mirror if dim == 3 else (0, 0.0, 0, 0)
    dummies = np.zeros(len(sim.kind), dtype=np.int32)
    neighbours.count_dummies(sim.kind, dummies)
    np.testing.assert_array_equal(dummies, np.cumsum(sim.kind != 0))
    out = {}
    for name, (cont, mom) in (("gather", equations.rates(dim)), ("symmetric", equations.symmetric_rates(dim))):
        extra = () if name == "gather" else (dummies,)
        drho, acc, mu = np.full_like(sim.drho, np.nan), np.full_like(sim.acc, np.nan), np.full_like(sim.mu, np.nan)
        before = numba.get_num_threads()
        numba.set_num_threads(threads or numba.config.NUMBA_NUM_THREADS)
        try:
            with numba.parallel_chunksize(chunk):
                cont(sim.pos, sim.vel, sim.rho, sim.kind, c.cell_sorted, c.cell_start, *extra, g.ncx, g.ncy, g.ncz,
                     s.h, s.kid, s.mass, s.c0, s.delta, s.rho0, s.gravity, drho, *mirror)
                mom(sim.pos, sim.vel, sim.rho, sim.p, sim.kind, c.cell_sorted, c.cell_start, *extra, g.ncx, g.ncy,
                    g.ncz, s.h, s.kid, s.mass, s.c0, s.alpha, s.alpha_wall, s.gravity, acc, mu, *mirror)
        finally:
            numba.set_num_threads(before)
        out[name] = (drho, acc, mu)
    return out


@pytest.mark.parametrize("setup", list(SETUPS))
def test_symmetric_passes_equal_the_gather_to_round_off(setup):
    name, sets, steps = SETUPS[setup]
    sim = Simulation.from_case(load_case(name, sets))
    for _ in range(steps):
        sim.step()
    sim._pressures()
    assert (sim.kind == 1).any() and (sim.kind == 2).any()
    if sim.dim == 3:
        assert sim._sym and (sim.pos[2][sim.kind == 0] < 2.0 * sim.scheme.h).any()  # images in the sums
    res = _passes(sim)
    (d_g, a_g, m_g), (d_s, a_s, m_s) = res["gather"], res["symmetric"]
    assert np.abs(d_g).max() > 0.0 and np.abs(a_g[:, sim.kind == 2]).max() > 0.0
    np.testing.assert_allclose(d_s, d_g, rtol=0.0, atol=1e-12 * np.abs(d_g).max())
    np.testing.assert_allclose(a_s, a_g, rtol=0.0, atol=1e-12 * np.abs(a_g).max())
    np.testing.assert_array_equal(m_s, m_g)
    body = sim.kind == 2  # the force of the water on the body: its particles' sum
    np.testing.assert_allclose(a_s[:, body].sum(axis=1), a_g[:, body].sum(axis=1), rtol=1e-12,
                               atol=1e-12 * np.abs(a_g[:, body]).sum())


def test_symmetric_passes_do_not_depend_on_how_the_blocks_are_shared():
    """The blocks of a phase never write to the same particle, and each particle's terms arrive in an order
    the sorted state fixes: one thread, or all, with the blocks handed out one at a time or in equal shares,
    give the same numbers bit for bit."""
    name, sets, steps = SETUPS["3d plate at a symmetry plane"]
    sim = Simulation.from_case(load_case(name, sets))
    for _ in range(steps):
        sim.step()
    sim._pressures()
    ref = _passes(sim, threads=1)["symmetric"]
    for threads, chunk in ((None, 1), (None, 0), (1, 0)):
        for a, b in zip(_passes(sim, threads, chunk)["symmetric"], ref, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("ncx,n_bands", [(1, 1), (7, 3), (13, 9), (40, 22)])
def test_the_sweep_visits_every_cell_once_and_no_two_blocks_of_a_phase_write_to_one_cell(ncx, n_bands):
    """Every (band, x cell) lies in exactly one block; the cells a block writes to (2 bands and 2 x cells
    ahead, 2 x cells behind) are disjoint between the blocks of one phase."""
    seen = np.zeros((n_bands, ncx), dtype=int)
    for phase in range(neighbours.SWEEP_PHASES):
        n_blocks, nxx = neighbours.sweep_phase(phase, ncx, n_bands)
        written = np.zeros((n_bands, ncx), dtype=int)
        for k in range(n_blocks):
            b0, b1, x0, x1 = neighbours.sweep_block(phase, k, nxx, ncx, n_bands)
            seen[b0:b1, x0:x1] += 1
            written[b0:min(b1 + 2, n_bands), max(x0 - 2, 0):min(x1 + 2, ncx)] += 1
        assert written.max() <= 1
    assert (seen == 1).all()
