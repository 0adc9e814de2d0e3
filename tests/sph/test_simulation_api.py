"""The Simulation API of the S/A interface contract: info, memory estimate, restore bit for bit, health."""

import numpy as np
import pytest

from ditchsim.errors import SimulationError
from ditchsim.sph.simulation import Simulation, StepResult

from .conftest import coarse_wedge


def test_info_and_memory_estimate(wedge_case):
    est = Simulation.estimate_memory(wedge_case)
    sim = Simulation.from_case(wedge_case)
    info = sim.info
    for key in ("n_fluid", "n_wall", "n_body", "n_total", "dx", "h", "c0", "c0_reason", "bytes_per_particle",
                "memory_estimate_bytes", "tank"):
        assert key in info
    assert info["n_total"] == info["n_fluid"] + info["n_wall"] + info["n_body"] == len(sim.x)
    # the arrays: the state (layout.BYTES_PER_PARTICLE), the 2D neighbour list at its initial rows
    # (layout.pair_list_bytes) and the int32 cell starts, which grow with the domain
    from ditchsim.sph.layout import BYTES_PER_PARTICLE, pair_list_bytes

    n = info["n_total"]
    cells = 4 * (sim.grid.n_cells + 1) / n
    assert info["bytes_per_particle"] == pytest.approx(BYTES_PER_PARTICLE + pair_list_bytes(wedge_case) + cells,
                                                       rel=1e-9)
    assert info["memory_estimate_bytes"] > sim.nbytes
    assert est == pytest.approx(info["memory_estimate_bytes"], rel=0.2)
    assert info["h"] == pytest.approx(1.5 * info["dx"])
    assert "m/s" in info["c0_reason"]


def test_step_result_and_probes(wedge_case):
    sim = Simulation.from_case(wedge_case)
    r = sim.step()
    assert isinstance(r, StepResult)
    assert r.depth == pytest.approx(10.0 * r.t, rel=1e-12)  # keel at y = 0 at t = 0, 10 m/s down
    assert r.body_vy == -10.0 and r.body_vx == 0.0
    pts = sim.probe_points()
    assert pts.shape == (wedge_case.run.probes, 2)
    assert sim.probe_pressures().shape == (wedge_case.run.probes,)
    f = sim.snapshot_fields()
    assert f["position"].shape == (len(sim.x), 2)
    assert set(np.unique(f["kind"])) == {0, 1, 2}


def test_snapshot_fields_are_the_state_in_particle_id_order(wedge_case):
    sim = Simulation.from_case(wedge_case)
    for _ in range(3):
        sim.step()
    assert not np.array_equal(sim.pid, np.arange(len(sim.pid)))  # the cell sort has reordered the particles
    f = sim.snapshot_fields()
    o = np.argsort(sim.pid)
    # single precision (io.vtu): the state rounded once, in particle-id order
    assert f["position"].dtype == np.float32 and np.array_equal(f["position"], sim.pos[:, o].T.astype(np.float32))
    assert np.array_equal(f["velocity"], sim.vel[:, o].T.astype(np.float32))
    assert np.array_equal(f["pressure"], sim.p[o].astype(np.float32))
    assert np.array_equal(f["kind"], sim.kind[o])


def test_checkpoint_views_are_the_state_and_copies_are_not():
    sim = Simulation.from_case(coarse_wedge())
    views, copies = sim.state_arrays(copy=False), sim.state_arrays()
    assert np.shares_memory(views["x"], sim.pos) and np.shares_memory(views["rho"], sim.rho)
    assert not np.shares_memory(copies["x"], sim.pos)
    assert all(np.array_equal(views[k], copies[k]) for k in copies)


@pytest.mark.parametrize("skin", [0.0, 0.3])
def test_restore_continues_bit_for_bit(skin):
    """With the skin (numerics.neighbour_skin) the checkpoint falls between two rebuilds of the candidates: the
    restored run finds the same candidates from the positions of the last rebuild, and rebuilds when the first
    run does."""
    case = coarse_wedge("motion.kind='free_drop'", "motion.mass_per_span=50.0", f"numerics.neighbour_skin={skin}")
    a = Simulation.from_case(case)
    for _ in range(15):
        a.step()
    saved = {k: v.copy() for k, v in a.state_arrays().items()}
    if skin:
        assert not np.array_equal(saved["x"], saved["x_ref"])  # between rebuilds
        before = a.skin.rebuilds
    steps = 40 if skin else 15
    ref = [a.step() for _ in range(steps)]
    if skin:
        assert a.skin.rebuilds > before  # the continuation rebuilds
    b = Simulation.restore(case, saved)
    assert b.step_count == 15 and b.t == saved["scalars"][0]
    got = [b.step() for _ in range(steps)]
    assert [(r.t, r.fx, r.fy, r.body_vy) for r in got] == [(r.t, r.fx, r.fy, r.body_vy) for r in ref]
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.rho, b.rho)


def test_health_names_step_quantity_and_place(wedge_case):
    sim = Simulation.from_case(wedge_case)
    sim.step()
    sim.health()
    i = int(np.flatnonzero(sim.kind == 0)[3])
    sim.vx[i] = np.nan
    with pytest.raises(SimulationError, match=r"step 1.*non-finite vx at fluid particle .*x = "):
        sim.health()
    sim.vx[i] = 0.0
    sim.rho[i] = 3000.0
    with pytest.raises(SimulationError, match=r"density 3000 .* outside"):
        sim.health()
    sim.rho[i] = 1000.0
    f = np.flatnonzero(sim.kind == 0)[:200]
    sim.y[f] = -10.0
    with pytest.raises(SimulationError, match="left the tank"):
        sim.health()


def test_bad_motion_is_input_error():
    from ditchsim.errors import InputError

    with pytest.raises(InputError, match="motion.vy"):
        Simulation.from_case(coarse_wedge("motion.vy=0.0"))


def test_pressure_floor_bounds_fluid_and_dummy_pressure():
    case = coarse_wedge("numerics.pressure_floor=0.0")
    sim = Simulation.from_case(case)
    for _ in range(200):
        sim.step()
    assert sim.p.min() >= 0.0
    assert sim.rho[sim.kind == 0].min() >= 1000.0  # the density of p = 0: spray cannot drift below it
    free = Simulation.from_case(coarse_wedge())
    for _ in range(200):
        free.step()
    assert free.p.min() < 0.0  # without the floor the jet is in tension


def test_results_do_not_depend_on_the_thread_count():
    import numba

    def run():
        sim = Simulation.from_case(coarse_wedge())
        for _ in range(10):
            r = sim.step()
        return r, sim.x.copy(), sim.rho.copy()

    n = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        r1, x1, rho1 = run()
    finally:
        numba.set_num_threads(n)
    r2, x2, rho2 = run()
    assert (r1.fx, r1.fy) == (r2.fx, r2.fy)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(rho1, rho2)


def test_memory_estimate_of_a_huge_case_allocates_nothing():
    import tracemalloc

    from ditchsim.cases import load_case

    case = load_case("plate30_inclined", ["numerics.dx=0.0002"])
    tracemalloc.start()
    try:
        est = Simulation.estimate_memory(case)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    n_fluid = 1.3 * 0.5 / 0.0002 ** 2  # ~1.3 m x 0.5 m of water
    assert est > 100 * n_fluid  # > 100 bytes per particle: gigabytes
    assert peak < 10e6  # layout arithmetic only, nothing of the particles' size allocated


def test_snapshot_in_pieces_is_the_whole_snapshot(wedge_case, tmp_path):
    """A snapshot written piece by piece (the run's way: a bounded peak memory) reads back as the fields of
    all particles at once, in particle-id order."""
    from ditchsim.io.vtu import read_vtu, write_vtu

    sim = Simulation.from_case(wedge_case)
    for _ in range(3):
        sim.step()
    size = len(sim.pid) // 5 + 1
    pieces = list(sim.snapshot_pieces(size))
    assert len(pieces) == 5 and all(len(p["kind"]) <= size for p in pieces)
    write_vtu(tmp_path / "s.vtu", iter(pieces))
    whole = sim.snapshot_fields()
    m = read_vtu(tmp_path / "s.vtu")
    assert np.array_equal(m.points[:, :2], whole["position"])
    for name in ("velocity", "pressure", "density", "kind"):
        got = m.point_data[name]
        assert np.array_equal(got[:, :2] if got.ndim == 2 else got, whole[name])
    assert len(m.cells[0].data) == len(sim.pid)
