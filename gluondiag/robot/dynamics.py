"""Rigid-body dynamics of a standard-DH arm by the recursive Newton–Euler method, in CasADi.

``dynamics_functions(robot)`` returns the symbolic ``casadi.Function`` objects:

* ``inverse_dynamics(q, qd, qdd) -> tau`` = M(q) q̈ + C(q, q̇) q̇ + G(q) (paper Eq. 2);
* ``mass_matrix(q) -> M``, ``coriolis(q, qd) -> C(q, q̇) q̇``, ``gravity(q) -> G``;
* ``forward_dynamics(q, qd, tau) -> qdd``;
* ``actuator_torque(q, qd, qdd)``: the joint-side torque a drive must apply, rigid body plus the
  rotor inertia seen through the gear (N² J_m q̈) plus friction;
* ``motor_torque(q, qd, qdd)``: the same on the motor side of the gear (divided by N);
* ``payload_torque``, ``payload_mass_matrix``, ``payload_coriolis``, ``payload_gravity``: the
  same terms of a 1 kg point mass at the tool centre (``Robot.tool_centre``). A point mass's
  dynamics are linear in its mass, so a payload of m kg adds m times them.

The NumPy functions of the same names validate their input, accept one state (6,) or a whole
trajectory (m, 6), take the payload's mass (``payload_kg``, 0 by default) and evaluate natively
compiled code over all rows at once.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from .compiled import compile_function, evaluate_rows
from .kinematics import dh_transform
from .params import GLUON_6L3, Robot
from .validation import as_states

_Z = ca.DM([0.0, 0.0, 1.0])


def _origin_in_own_frame(link) -> ca.DM:
    """Position of frame i's origin relative to frame i-1's, expressed in frame i."""
    return ca.DM([link.a, link.d * np.sin(link.alpha), link.d * np.cos(link.alpha)])


def newton_euler(robot: Robot, q, qd, qdd, gravity, *, payload: float = 0.0,
                 links: bool = True) -> ca.SX:
    """Joint torques of the recursive Newton–Euler equations (standard DH, link frames).

    ``payload`` [kg] is a point mass at ``robot.tool_centre`` on the last link; ``links=False``
    leaves the links' own masses out (the payload's torques alone)."""
    w, wd = ca.SX.zeros(3), ca.SX.zeros(3)
    vd = -ca.DM(np.asarray(gravity, dtype=float))  # base acceleration carries gravity
    rotations, forces, moments = [], [], []
    for i, link in enumerate(robot.links):
        rt = dh_transform(link, q[i])[:3, :3].T
        p = _origin_in_own_frame(link)
        com, inertia = ca.DM(link.com), ca.DM(link.inertia)
        wd = ca.mtimes(rt, wd + _Z * qdd[i] + ca.cross(w, _Z * qd[i]))
        w = ca.mtimes(rt, w + _Z * qd[i])
        vd = ca.cross(wd, p) + ca.cross(w, ca.cross(w, p)) + ca.mtimes(rt, vd)
        vc = ca.cross(wd, com) + ca.cross(w, ca.cross(w, com)) + vd
        rotations.append(rt.T)
        forces.append(link.mass * vc if links else ca.SX.zeros(3))
        moments.append(ca.mtimes(inertia, wd) + ca.cross(w, ca.mtimes(inertia, w)) if links
                       else ca.SX.zeros(3))

    tau = [None] * robot.n_joints
    tool = ca.DM(robot.tool_centre)  # the payload's wrench on the last link, about its frame
    f = payload * (ca.cross(wd, tool) + ca.cross(w, ca.cross(w, tool)) + vd)
    n = ca.cross(tool, f)
    for i in reversed(range(robot.n_joints)):
        link = robot.links[i]
        if i + 1 < robot.n_joints:
            f, n = ca.mtimes(rotations[i + 1], f), ca.mtimes(rotations[i + 1], n)
        p, com = _origin_in_own_frame(link), ca.DM(link.com)
        n = n + ca.cross(p, f) + ca.cross(p + com, forces[i]) + moments[i]
        f = f + forces[i]
        axis = ca.DM([0.0, np.sin(link.alpha), np.cos(link.alpha)])  # z_{i-1} in frame i
        tau[i] = ca.dot(n, axis)
    return ca.vertcat(*tau)


def drive_torque(robot: Robot, qd, qdd) -> ca.SX:
    """Joint-side torque of the drives themselves: reflected rotor inertia and friction."""
    out = []
    for i, link in enumerate(robot.links):
        out.append(
            link.gear_ratio**2 * link.rotor_inertia * qdd[i]
            + link.viscous_friction * qd[i]
            + link.coulomb_friction * ca.tanh(qd[i] / link.friction_speed)
        )
    return ca.vertcat(*out)


@lru_cache(maxsize=None)
def dynamics_functions(robot: Robot = GLUON_6L3) -> dict[str, ca.Function]:
    """The robot's dynamics as symbolic ``casadi.Function`` objects (see the module docstring)."""
    n = robot.n_joints
    q, qd, qdd, tau = (ca.SX.sym(name, n) for name in ("q", "qd", "qdd", "tau"))
    zero, no_gravity = ca.SX.zeros(n), (0.0, 0.0, 0.0)
    rigid = newton_euler(robot, q, qd, qdd, robot.gravity)
    mass = ca.jacobian(newton_euler(robot, q, zero, qdd, no_gravity), qdd)
    coriolis = newton_euler(robot, q, qd, zero, no_gravity)
    gravity = newton_euler(robot, q, zero, zero, robot.gravity)
    accel = ca.solve(mass, tau - newton_euler(robot, q, qd, zero, robot.gravity))
    actuator = rigid + drive_torque(robot, qd, qdd)
    gears = ca.DM(robot.gear_ratio)

    def carried(qd_, qdd_, g):
        return newton_euler(robot, q, qd_, qdd_, g, payload=1.0, links=False)

    load = {"payload_torque": carried(qd, qdd, robot.gravity),
            "payload_mass_matrix": ca.jacobian(carried(zero, qdd, no_gravity), qdd),
            "payload_coriolis": carried(qd, zero, no_gravity),
            "payload_gravity": carried(zero, zero, robot.gravity)}
    load = {name: ca.densify(e) for name, e in load.items()}
    rigid, mass, coriolis, gravity, accel, actuator = (
        ca.densify(e) for e in (rigid, mass, coriolis, gravity, accel, actuator)
    )
    return {
        "payload_torque": ca.Function("payload_torque", [q, qd, qdd], [load["payload_torque"]],
                                      ["q", "qd", "qdd"], ["tau"]),
        "payload_mass_matrix": ca.Function("payload_mass_matrix", [q],
                                           [load["payload_mass_matrix"]], ["q"], ["M"]),
        "payload_coriolis": ca.Function("payload_coriolis", [q, qd], [load["payload_coriolis"]],
                                        ["q", "qd"], ["c"]),
        "payload_gravity": ca.Function("payload_gravity", [q], [load["payload_gravity"]],
                                       ["q"], ["g"]),
        "inverse_dynamics": ca.Function("inverse_dynamics", [q, qd, qdd], [rigid],
                                        ["q", "qd", "qdd"], ["tau"]),
        "mass_matrix": ca.Function("mass_matrix", [q], [mass], ["q"], ["M"]),
        "coriolis": ca.Function("coriolis", [q, qd], [coriolis], ["q", "qd"], ["c"]),
        "gravity": ca.Function("gravity", [q], [gravity], ["q"], ["g"]),
        "forward_dynamics": ca.Function("forward_dynamics", [q, qd, tau], [accel],
                                        ["q", "qd", "tau"], ["qdd"]),
        "actuator_torque": ca.Function("actuator_torque", [q, qd, qdd], [actuator],
                                       ["q", "qd", "qdd"], ["tau"]),
        "motor_torque": ca.Function("motor_torque", [q, qd, qdd], [actuator / gears],
                                    ["q", "qd", "qdd"], ["tau_motor"]),
    }


@lru_cache(maxsize=None)
def _compiled(robot: Robot, name: str) -> ca.Function:
    return compile_function(dynamics_functions(robot)[name])


def _evaluate(robot: Robot, name: str, **arrays) -> np.ndarray:
    values, single = as_states(robot, **arrays)
    (out,) = evaluate_rows(_compiled(robot, name), *values)
    if out.shape[2] == 1:
        out = out[:, :, 0]
    return out[0] if single else out


def inverse_dynamics(q, qd, qdd, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Rigid-body joint torques τ = M q̈ + C q̇ + G [N·m] for (6,) or (m, 6) states."""
    return _with_payload(robot, "inverse_dynamics", "payload_torque", payload_kg,
                         q=q, qd=qd, qdd=qdd)


def mass_matrix(q, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Joint-space inertia matrix M(q) [kg·m²]: (6, 6), or (m, 6, 6) for (m, 6) input."""
    return _with_payload(robot, "mass_matrix", "payload_mass_matrix", payload_kg, q=q)


def coriolis(q, qd, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Centrifugal and Coriolis torques C(q, q̇) q̇ [N·m]."""
    return _with_payload(robot, "coriolis", "payload_coriolis", payload_kg, q=q, qd=qd)


def gravity(q, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Gravity torques G(q) [N·m]."""
    return _with_payload(robot, "gravity", "payload_gravity", payload_kg, q=q)


def forward_dynamics(q, qd, tau, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Joint accelerations q̈ [rad/s²] of the rigid arm under joint torques ``tau`` [N·m]."""
    if _checked_payload(payload_kg) == 0.0:
        return _evaluate(robot, "forward_dynamics", q=q, qd=qd, tau=tau)
    inertia = mass_matrix(q, robot, payload_kg)
    bias = coriolis(q, qd, robot, payload_kg) + gravity(q, robot, payload_kg)
    return np.linalg.solve(inertia, (np.asarray(tau, dtype=float) - bias)[..., None])[..., 0]


def actuator_torque(q, qd, qdd, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Joint-side drive torque [N·m]: rigid body + reflected rotor inertia + friction."""
    return _with_payload(robot, "actuator_torque", "payload_torque", payload_kg,
                         q=q, qd=qd, qdd=qdd)


def motor_torque(q, qd, qdd, robot: Robot = GLUON_6L3, payload_kg: float = 0.0) -> np.ndarray:
    """Motor-side torque [N·m]: ``actuator_torque`` divided by each joint's gear ratio."""
    return actuator_torque(q, qd, qdd, robot, payload_kg) / robot.gear_ratio


def payload_torque(q, qd, qdd, robot: Robot = GLUON_6L3) -> np.ndarray:
    """Joint torques [N·m] of a 1 kg point mass at the tool centre (gravity included); a payload
    of m kg adds m times them."""
    return _evaluate(robot, "payload_torque", q=q, qd=qd, qdd=qdd)


def _with_payload(robot: Robot, name: str, load: str, payload_kg: float, **arrays) -> np.ndarray:
    """The bare arm's ``name`` plus ``payload_kg`` times the unit payload's ``load``."""
    value = _evaluate(robot, name, **arrays)
    if _checked_payload(payload_kg) == 0.0:
        return value
    return value + payload_kg * _evaluate(robot, load, **arrays)


def _checked_payload(payload_kg) -> float:
    if isinstance(payload_kg, bool) or not isinstance(payload_kg, (int, float, np.floating)) \
            or not (np.isfinite(payload_kg) and payload_kg >= 0):
        raise ValueError(f"payload_kg must be a finite mass >= 0 kg, got {payload_kg!r}")
    return float(payload_kg)
