"""The body interface (module ditchsim.sph.body): kinematics per body particle reach the kernels, and the
rigid bodies keep every particle on their own rigid motion."""

from __future__ import annotations

import numpy as np
import pytest

from ditchsim.cases import load_case
from ditchsim.sph import boundary, eos, integrator, neighbours
from ditchsim.sph.body import FreeBody, PrescribedBody, body_from_case
from ditchsim.sph.kernels import kernel_id, w_const, w_of_q
from ditchsim.sph.simulation import Simulation

DX, H, RHO0, C0 = 0.01, 0.015, 1000.0, 50.0


def _two_body_particles_under_water():
    """Fluid on a lattice above two body particles 0.2 m apart, each with the same neighbourhood."""
    xs = np.arange(-0.05, 0.3, DX)
    ys = np.arange(0.5 * DX, 0.05, DX)
    fx, fy = (a.ravel() for a in np.meshgrid(xs, ys))
    bx, by = np.array([0.0, 0.2]), np.zeros(2)
    x = np.concatenate([fx, bx])
    y = np.concatenate([fy, by])
    kind = np.concatenate([np.zeros(fx.size), np.full(2, 2)]).astype(np.int8)
    return x, y, kind, fx.size


def test_wall_pressure_uses_each_body_particles_own_acceleration():
    # Adami et al. (2012) Eq. 27 with still fluid at zero pressure and no gravity:
    # p_w = -a_w . sum_f rho_f (r_w - r_f) W_wf / sum_f W_wf
    x, y, kind, nf = _two_body_particles_under_water()
    n = x.size
    kid = kernel_id("wendland_c2")
    rho = np.full(n, RHO0)
    p = np.zeros(n)
    pid = np.arange(n, dtype=np.int32)
    grid = neighbours.CellGrid.covering(-0.1, -0.1, 0.4, 0.1, H)
    cells = neighbours.CellList(grid, n)
    order = cells.build(np.array([x, y]))
    x, y, kind, rho, p, pid = (a[order].copy() for a in (x, y, kind, rho, p, pid))
    pos = np.array([x, y])
    cells.build(pos)
    acc = np.array([[0.0, 0.0], [3.0, -40.0]])  # body particle 0 still, particle 1 accelerating
    b = eos.tait_b(RHO0, C0)
    boundary.wall_pressure(2)(pos, rho, p, kind, pid, cells.cell_sorted, cells.cell_start, grid.ncx, grid.ncy,
                              grid.ncz, H, kid, RHO0, b, 0.0, nf, np.ascontiguousarray(acc.T), 0.0, False, 0, 0.0,
                              0, 0)
    wc = w_const(H, kid)
    for k in range(2):
        i = int(np.flatnonzero(pid == nf + k)[0])
        f = kind == 0
        rx, ry = x[i] - x[f], y[i] - y[f]
        r = np.hypot(rx, ry)
        near = r < 2.0 * H
        w = np.array([w_of_q(q, wc, kid) for q in r[near] / H])
        expected = -(acc[k, 0] * np.sum(RHO0 * rx[near] * w) + acc[k, 1] * np.sum(RHO0 * ry[near] * w)) / w.sum()
        assert p[i] == pytest.approx(expected, rel=1e-12, abs=1e-9)
    p_still = p[np.flatnonzero(pid == nf)[0]]
    assert p_still == pytest.approx(0.0, abs=1e-9)
    # an upward-accelerating body (a_y > 0 with y up) would compress the water above it; this one falls away
    assert p[np.flatnonzero(pid == nf + 1)[0]] < 0.0


def test_drift_moves_each_body_particle_by_its_own_displacement():
    n_f, n_b = 3, 4
    x = np.zeros(n_f + n_b)
    y = np.zeros(n_f + n_b)
    vx = np.ones(n_f + n_b)
    vy = np.zeros(n_f + n_b)
    kind = np.array([0] * n_f + [2] * n_b, dtype=np.int8)
    pid = np.array([0, 1, 2, 6, 3, 5, 4], dtype=np.int32)  # sorted order: body ids out of order
    d = np.array([0.1, 0.2, 0.3, 0.4])
    v = np.array([-1.0, -2.0, -3.0, -4.0])
    pos, vel = np.array([x, y]), np.array([vx, vy])
    integrator.kick_drift(pos, vel, np.zeros_like(pos), kind, pid, 0.0, 0.5, n_f, np.array([d, 2 * d]),
                          np.array([v, 2 * v]))
    (x, y), (vx, vy) = pos, vel
    body = kind == 2
    np.testing.assert_array_equal(x[body], d[pid[body] - n_f])
    np.testing.assert_array_equal(y[body], 2 * d[pid[body] - n_f])
    np.testing.assert_array_equal(vx[body], v[pid[body] - n_f])
    np.testing.assert_array_equal(x[~body], 0.5)  # the fluid drifts with its own velocity


@pytest.mark.parametrize("sets, cls", [([], PrescribedBody),
                                       (["motion.kind='free_drop'", "motion.mass_per_span=20.0"], FreeBody),
                                       (["motion.kind='table'", "motion.table=[[0.0,0.0,5.0],[0.01,1.0,8.0]]"],
                                        PrescribedBody)])
def test_a_rigid_body_keeps_all_its_particles_on_one_rigid_motion(sets, cls):
    case = load_case("wedge30", ["numerics.dx=0.02", *sets])
    sim = Simulation.from_case(case)
    assert isinstance(sim.body, cls)
    b = sim.body
    first = {int(p): (x, y) for p, x, y in zip(sim.pid, sim.x, sim.y, strict=True) if sim.kind[sim.pid == p][0] == 2}
    for _ in range(20):
        sim.step()
    for arr, want in ((b.pvx, b.vel[0]), (b.pvy, b.vel[1])):
        np.testing.assert_array_equal(arr, want)
    # the acceleration the wall pressure used in the step is one value for all (a free body's own acc has
    # moved on to the end of the step since)
    assert np.unique(b.pax).size == 1 and np.unique(b.pay).size == 1
    body = sim.kind == 2
    moved = np.array([(x - first[int(p)][0], y - first[int(p)][1])
                      for p, x, y in zip(sim.pid[body], sim.x[body], sim.y[body], strict=True)])
    np.testing.assert_allclose(moved, np.broadcast_to(b.disp, moved.shape), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(sim.vx[body], b.vel[0])
    np.testing.assert_array_equal(sim.vy[body], b.vel[1])


def test_a_tank_without_a_body_has_none():
    case = load_case("hydrostatic", ["numerics.dx=0.05", "run.until_time=0.01"])
    assert body_from_case(case, 0, 0, 9.81) is None
    sim = Simulation.from_case(case)
    assert sim.body is None and sim.depth == 0.0
    sim.step()
    np.testing.assert_array_equal(sim.body_vel, 0.0)
