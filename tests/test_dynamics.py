import dataclasses

import casadi as ca
import numpy as np
import pytest

from gluondiag.robot import (
    GLUON_6L3, actuator_torque, coriolis, dynamics_functions, forward_dynamics, gravity,
    inverse_dynamics, mass_matrix, motor_torque,
)
from gluondiag.robot.energy import energy_functions


def _relative(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-12)


def test_mass_matrix_is_symmetric_positive_definite(random_states):
    m = mass_matrix(random_states[0])
    assert m.shape == (500, 6, 6)
    np.testing.assert_allclose(m, m.transpose(0, 2, 1), rtol=0, atol=1e-14)
    assert np.linalg.eigvalsh(m).min() > 0


def test_inverse_dynamics_is_the_sum_of_its_terms(random_states):
    q, qd, qdd = random_states
    tau = inverse_dynamics(q, qd, qdd)
    parts = np.einsum("nij,nj->ni", mass_matrix(q), qdd) + coriolis(q, qd) + gravity(q)
    assert _relative(tau, parts) <= 1e-10


def test_forward_and_inverse_dynamics_invert_each_other(random_states):
    q, qd, qdd = random_states
    tau = inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics(q, qd, tau), qdd, rtol=0, atol=1e-9)
    np.testing.assert_allclose(inverse_dynamics(q, qd, forward_dynamics(q, qd, tau)), tau,
                               rtol=0, atol=1e-9)


def test_dynamics_agree_with_euler_lagrange_from_the_energy(random_states):
    """Independent derivation: d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q by automatic differentiation."""
    energy = energy_functions()
    q, qd, qdd = (ca.SX.sym(name, 6) for name in ("q", "qd", "qdd"))
    kinetic, potential = energy["kinetic_energy"](q, qd), energy["potential_energy"](q)
    momentum = ca.gradient(kinetic, qd)
    lagrange = (ca.mtimes(ca.jacobian(momentum, qd), qdd) + ca.mtimes(ca.jacobian(momentum, q), qd)
                - ca.gradient(kinetic, q) + ca.gradient(potential, q))
    reference = ca.Function("lagrange", [q, qd, qdd], [lagrange]).map(500)
    expected = np.asarray(reference(*(a.T for a in random_states))).T
    assert _relative(inverse_dynamics(*random_states), expected) <= 1e-8
    gravity_reference = ca.Function("dV", [q], [ca.gradient(potential, q)]).map(500)
    expected_g = np.asarray(gravity_reference(random_states[0].T)).T
    assert _relative(gravity(random_states[0]), expected_g) <= 1e-8


def test_free_motion_conserves_energy():
    """No gravity, friction or torque: a tight integration keeps T constant."""
    weightless = dataclasses.replace(GLUON_6L3, gravity=(0.0, 0.0, 0.0))
    accel = dynamics_functions(weightless)["forward_dynamics"]
    kinetic = energy_functions(weightless)["kinetic_energy"]
    x = ca.SX.sym("x", 12)
    ode = {"x": x, "ode": ca.vertcat(x[6:], accel(x[:6], x[6:], ca.DM.zeros(6)))}
    grid = np.linspace(0.0, 2.0, 21)
    solver = ca.integrator("free", "cvodes", ode, 0.0, grid, {"abstol": 1e-13, "reltol": 1e-13})
    x0 = np.r_[0.3, 0.4, -0.8, 0.2, 0.5, -0.1, 1.0, -0.8, 1.2, 2.0, -1.5, 2.5]
    states = np.asarray(solver(x0=x0)["xf"])
    energies = np.array([float(kinetic(s[:6], s[6:])) for s in states.T])
    assert energies[0] > 0.05
    assert np.abs(energies / energies[0] - 1).max() <= 1e-8
    assert np.abs(states[:6, -1] - x0[:6]).max() > 0.5  # the arm really moved


def test_static_gravity_torque_of_the_stretched_arm_is_plausible():
    tau = gravity(np.zeros(6))
    assert tau[0] == pytest.approx(0.0, abs=1e-12)  # vertical axis carries no gravity torque
    assert 3.0 < tau[1] < 15.0  # shoulder holds a few kg at ~0.2 m


def test_drive_torques_add_rotor_inertia_and_friction(random_states):
    q, qd, qdd = random_states
    extra = actuator_torque(q, qd, qdd) - inverse_dynamics(q, qd, qdd)
    for j, link in enumerate(GLUON_6L3.links):
        expected = (link.gear_ratio**2 * link.rotor_inertia * qdd[:, j]
                    + link.viscous_friction * qd[:, j]
                    + link.coulomb_friction * np.tanh(qd[:, j] / link.friction_speed))
        np.testing.assert_allclose(extra[:, j], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(motor_torque(q, qd, qdd) * GLUON_6L3.gear_ratio,
                               actuator_torque(q, qd, qdd), rtol=1e-12)


def test_single_state_and_batch_give_the_same_answer(random_states):
    q, qd, qdd = (a[:3] for a in random_states)
    batch = inverse_dynamics(q, qd, qdd)
    assert batch.shape == (3, 6)
    np.testing.assert_array_equal(inverse_dynamics(q[1], qd[1], qdd[1]), batch[1])
    assert mass_matrix(q[0]).shape == (6, 6)


@pytest.mark.parametrize("kwargs, message", [
    ({"q": np.zeros(5)}, r"q must have shape \(6,\)"),
    ({"qd": np.zeros((2, 6))}, "qd has shape"),
    ({"qdd": np.array([0, 0, np.nan, 0, 0, 0])}, "qdd contains NaN"),
    ({"q": np.array([2.5, 0, 0, 0, 0, 0])}, r"q\[1\] = 2.5 rad is outside the joint range"),
    ({"q": np.zeros((0, 6)), "qd": np.zeros((0, 6)), "qdd": np.zeros((0, 6))}, "shape"),
])
def test_bad_input_raises_value_error_naming_the_problem(kwargs, message):
    args = {"q": np.zeros(6), "qd": np.zeros(6), "qdd": np.zeros(6)} | kwargs
    with pytest.raises(ValueError, match=message):
        inverse_dynamics(**args)


def test_functions_are_casadi_functions_for_symbolic_use():
    functions = dynamics_functions()
    for name in ("inverse_dynamics", "mass_matrix", "coriolis", "gravity", "forward_dynamics"):
        assert isinstance(functions[name], ca.Function)
    q = ca.SX.sym("q", 6)
    assert functions["gravity"](q).shape == (6, 1)


def _carrying(robot, mass: float):
    """The robot with its last link carrying a point mass at the tool centre (parallel axes)."""
    last = robot.links[-1]
    point = np.asarray(robot.tool_centre, dtype=float)
    total = last.mass + mass
    com = (last.mass * last.com + mass * point) / total

    def shifted(m, r):
        return m * (r @ r * np.eye(3) - np.outer(r, r))

    inertia = last.inertia + shifted(last.mass, last.com - com) + shifted(mass, point - com)
    links = robot.links[:-1] + (dataclasses.replace(last, mass=total, com=com, inertia=inertia),)
    return dataclasses.replace(robot, links=links)


def test_a_payload_is_a_point_mass_at_the_tool_centre(random_states):
    q, qd, qdd = (states[:50] for states in random_states)
    heavy = _carrying(GLUON_6L3, 0.7)
    np.testing.assert_allclose(inverse_dynamics(q, qd, qdd, payload_kg=0.7),
                               inverse_dynamics(q, qd, qdd, robot=heavy), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mass_matrix(q, payload_kg=0.7), mass_matrix(q, robot=heavy),
                               rtol=1e-9, atol=1e-12)
    tau = actuator_torque(q, qd, qdd, payload_kg=0.7)
    np.testing.assert_allclose(forward_dynamics(q, qd, tau - actuator_torque(q, qd, qdd) +
                                                inverse_dynamics(q, qd, qdd), payload_kg=0.7),
                               qdd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(motor_torque(q, qd, qdd, payload_kg=0.7), tau / GLUON_6L3.gear_ratio)
    assert np.all(gravity(q, payload_kg=0.0) == gravity(q))
    for bad in (-0.1, float("nan"), "1 kg", True):
        with pytest.raises(ValueError, match="payload_kg must be a finite mass"):
            inverse_dynamics(q, qd, qdd, payload_kg=bad)


def test_long_inputs_go_in_blocks_mapped_once_and_give_each_rows_own_value(monkeypatch):
    # a long table crosses a block boundary; its rows give what each row gives alone, and a
    # second table of another length maps no new function (mapping costs ~45 ms per length)
    from gluondiag.robot import compiled

    monkeypatch.setattr(compiled, "MAP_ROWS", 64)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-1.0, 1.0, size=(150, 6)) for _ in range(3))
    whole = actuator_torque(q, qd, qdd, payload_kg=0.2)
    alone = np.stack([actuator_torque(q[k], qd[k], qdd[k], payload_kg=0.2) for k in range(150)])
    np.testing.assert_array_equal(whole, alone)
    built = compiled._mapped.cache_info().misses
    actuator_torque(q[:148], qd[:148], qdd[:148], payload_kg=0.2)   # blocks 64, 64, 20 (as 32)
    assert compiled._mapped.cache_info().misses == built
