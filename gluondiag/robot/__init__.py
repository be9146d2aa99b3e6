"""The Gluon-6L3 robot: parameters, kinematics, CasADi dynamics and planned motions."""

from .dynamics import (
    actuator_torque,
    coriolis,
    dynamics_functions,
    forward_dynamics,
    gravity,
    inverse_dynamics,
    mass_matrix,
    motor_torque,
)
from .kinematics import forward_kinematics, kinematics_functions, sensor_positions
from .motions import MOTIONS, Motion, Move, Trajectory, constant_speed, from_waypoints, motion
from .params import GLUON_6L3, Link, Robot, Sensor
from .programs import from_log, random_program, read_program, write_program
from .torque_table import feedforward_table, input_names

__all__ = [
    "GLUON_6L3", "Link", "Robot", "Sensor",
    "forward_kinematics", "sensor_positions", "kinematics_functions",
    "dynamics_functions", "inverse_dynamics", "mass_matrix", "coriolis", "gravity",
    "forward_dynamics", "actuator_torque", "motor_torque",
    "MOTIONS", "Motion", "Move", "Trajectory", "motion", "constant_speed", "from_waypoints",
    "feedforward_table", "input_names",
    "random_program", "read_program", "from_log", "write_program",
]
