"""Explicit solver: nodal step load with damping settles on the static solution; pressure follower loads."""

import numpy as np
import pytest

from ditchsim.structure import solver
from ditchsim.structure.beam_section import homogeneous_section
from ditchsim.structure.frame import Frame

E, RHO, L, H = 200e9, 7850.0, 1.0, 0.05


def beam(n, angle=0.0):
    sec = homogeneous_section(E, 0.0, RHO, H, shear_modulus=E / 2.6)
    s = np.linspace(0.0, L, n + 1)
    nodes = np.c_[s * np.cos(angle), s * np.sin(angle)]
    return Frame(nodes, np.c_[np.arange(n), np.arange(1, n + 1)], np.zeros(n, int), [sec])


def test_damped_step_load_settles_on_static_deflection():
    n, P = 10, 1000.0
    fr = beam(n)
    omega1 = 1.875104069**2 * np.sqrt(E * H**2 / (12 * RHO)) / L**2
    load = solver.NodalLoad(np.array([3 * n + 1]), lambda t: np.array([P]))
    opts = solver.SolverOptions(t_end=12 * 2 * np.pi / omega1, damping=omega1)  # zeta = 1/2
    res = solver.run(fr, opts, supports=solver.Supports(fixed=np.array([0, 1, 2])), loads=[load])
    G = E / 2.6
    ref = P * L**3 / (3 * E * H**3 / 12) + P * L / (5 / 6 * G * H)
    # the discrete (one-point Timoshenko) static answer is ref (1 - 1/(4 n^2)) in the bending part
    w = res.state.u[3 * n + 1]
    assert w == pytest.approx(ref, rel=0.01)
    e = res.energies
    # with damping the energy balance includes the damping loss
    assert abs(e.balance_error()[-1]) < 1e-3 * e.external_work[-1]
    assert e.damping_work[-1] > 0.0


@pytest.mark.parametrize("angle", [0.0, 0.7])
def test_pressure_follower_load_resultant(angle):
    fr = beam(8, angle)
    p = 2.0e5
    load = solver.PressureLoad(np.arange(8), np.ones(8), lambda t: np.full(8, p))
    f = np.zeros(3 * fr.n_nodes)
    load.add_forces(fr, 0.0, fr.nodes, f)
    total = np.array([f[0::3].sum(), f[1::3].sum()])
    # loaded face is the left side (outward normal (-sin, cos)); pressure pushes the other way
    np.testing.assert_allclose(total, -p * L * np.array([-np.sin(angle), np.cos(angle)]), rtol=1e-12)


def test_dt_above_critical_is_refused():
    fr = beam(4)
    from ditchsim.errors import InputError

    with pytest.raises(InputError, match="critical"):
        solver.run(fr, solver.SolverOptions(t_end=1e-3, dt=10 * fr.stable_time_step()))


def test_prescribed_motion_support_work_balances_energy():
    # a cantilever whose root is driven up and down (v = V sin(w t)): the support's work feeds the
    # kinetic and elastic energy of the beam
    n = 10
    fr = beam(n)
    V, w = 0.5, 400.0
    sup = solver.Supports(fixed=np.array([0, 2]), prescribed_dofs=np.array([1]),
                          velocity=lambda t: np.array([V * np.sin(w * t)]))
    res = solver.run(fr, solver.SolverOptions(t_end=0.05, output_interval=1e-4), supports=sup)
    e = res.energies
    scale = max(np.max(e.kinetic), np.max(e.elastic))
    assert np.max(np.abs(e.support_work)) > 0.5 * scale
    assert np.max(np.abs(e.balance_error())) < 0.01 * scale
    # the root follows the imposed displacement V (1 - cos(w t)) / w
    assert res.state.u[1] == pytest.approx(V * (1 - np.cos(w * 0.05)) / w, rel=1e-3, abs=1e-6)


def test_no_pressure_on_eroded_elements_nor_on_parts_cut_loose():
    """A pressure on a chain of 8 elements anchored at node 0: eroding element 2 takes away its own face
    and cuts elements 3..7 loose from the support: only elements 0 and 1 keep their water load."""
    fr = beam(8)
    p = 1.0e5
    f = np.zeros(3 * fr.n_nodes)
    eroded = np.zeros(8)
    load = solver.PressureLoad(np.arange(8), np.ones(8), lambda t: np.full(8, p), anchor_nodes=np.array([0]))
    load.add_forces(fr, 0.0, fr.nodes, f, eroded)
    assert f[1::3].sum() == pytest.approx(-p * L, rel=1e-12)
    eroded[2] = 1.0
    f[:] = 0.0
    load.add_forces(fr, 0.0, fr.nodes, f, eroded)
    assert f[1::3].sum() == pytest.approx(-p * 2 * L / 8, rel=1e-12)
    assert np.all(f[3 * np.arange(3, 9) + 1] == 0.0)
    # without anchors only the eroded element itself is unloaded
    free = solver.PressureLoad(np.arange(8), np.ones(8), lambda t: np.full(8, p))
    f[:] = 0.0
    free.add_forces(fr, 0.0, fr.nodes, f, eroded)
    assert f[1::3].sum() == pytest.approx(-p * 7 * L / 8, rel=1e-12)


def test_stiffness_damping_gives_the_rayleigh_damping_ratio():
    """Axial vibration of one element (node 0 clamped, node 1 free to slide): with beta K damping the mode
    at omega decays as exp(-zeta_w omega t), zeta_w = beta omega / 2 (Hughes 1987, sec. 9.3), beta = 2 zeta /
    omega_max; the energy balance holds with the damping loss."""
    fr = beam(1)
    zeta = 0.5
    m = fr.mass[3]
    omega = np.sqrt(E * H / L / m)
    omega_max = 2.0 / fr.stable_time_step()
    zeta_w = zeta * omega / omega_max
    v0 = np.zeros(6)
    v0[3] = 1.0
    period = 2 * np.pi / omega
    ts, us = [], []
    opts = solver.SolverOptions(t_end=6 * period, dt=period / 2000, stiffness_damping=zeta,
                                output_interval=period / 200)
    res = solver.run(fr, opts, supports=solver.Supports(fixed=np.array([0, 1, 2, 4, 5])), v0=v0,
                     on_output=lambda s: (ts.append(s.t), us.append(s.u[3])))
    ts, us = np.array(ts), np.array(us)
    peaks = [k for k in range(1, len(us) - 1) if us[k] > us[k - 1] and us[k] >= us[k + 1] and us[k] > 0]
    rate = -np.polyfit(ts[peaks], np.log(us[peaks]), 1)[0]
    assert rate == pytest.approx(zeta_w * omega, rel=0.02)
    e = res.energies
    assert abs(e.balance_error()[-1]) < 1e-3 * e.kinetic[0]
    assert e.damping_work[-1] > 0.5 * e.kinetic[0]


def test_mass_damping_leaves_a_guided_body_s_translation_alone():
    """A beam whose root node is driven at a constant 30 m/s across and down, the rest free, with strong
    mass-proportional damping: damping acts on the velocity relative to the supports' rigid motion, so the
    beam translates rigidly (Galilean invariance: at constant velocity nothing deforms), with no strain and
    no damping loss; damping on the absolute velocity would drag the free nodes behind the root."""
    n = 10
    fr = beam(n)
    vel = np.array([20.0, -30.0])
    sup = solver.Supports(fixed=np.array([2]), prescribed_dofs=np.array([0, 1]), velocity=lambda t: vel.copy(),
                          rigid_velocity=lambda t: vel.copy())
    v0 = np.zeros(3 * fr.n_nodes)
    v0[0::3], v0[1::3] = vel
    omega1 = 1.875104069**2 * np.sqrt(E * H**2 / (12 * RHO)) / L**2
    t_end = 2 * 2 * np.pi / omega1
    res = solver.run(fr, solver.SolverOptions(t_end=t_end, damping=omega1), supports=sup, v0=v0)
    u = res.state.u
    np.testing.assert_allclose(u[0::3], vel[0] * t_end, rtol=1e-9)
    np.testing.assert_allclose(u[1::3], vel[1] * t_end, rtol=1e-9)
    np.testing.assert_allclose(u[2::3], 0.0, atol=1e-12)
    e = res.energies
    assert abs(e.damping_work[-1]) < 1e-9 * e.kinetic[0]
    assert e.elastic[-1] < 1e-9 * e.kinetic[0]

