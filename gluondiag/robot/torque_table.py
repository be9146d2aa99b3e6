"""Feed-forward tables: reference motion and drive torques in the FMU's input format.

Columns are ``time`` then ``q_ref[j]`` [rad], ``qd_ref[j]`` [rad/s] and ``tau_ff[j]`` [N·m] for
j = 1..n, the FMU's input names, so ``fmpy simulate fault_robot.fmu --input-file`` reads the CSV as
it is. ``tau_ff`` is the joint-side drive torque: rigid body + reflected rotor inertia + friction
(``actuator_torque``), which is what the servo's feed-forward path must supply.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .dynamics import actuator_torque
from .motions import Trajectory
from .params import GLUON_6L3, Robot

INPUT_GROUPS = ("q_ref", "qd_ref", "tau_ff")


def input_names(n_joints: int = GLUON_6L3.n_joints) -> list[str]:
    """The FMU input names in table order: q_ref[1..n], qd_ref[1..n], tau_ff[1..n]."""
    return [f"{group}[{j}]" for group in INPUT_GROUPS for j in range(1, n_joints + 1)]


def feedforward_table(trajectory: Trajectory, robot: Robot = GLUON_6L3) -> np.ndarray:
    """Structured array with fields ``time`` and ``input_names()``, one row per sample."""
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
    tau = actuator_torque(trajectory.q, trajectory.qd, trajectory.qdd, robot=robot)
    columns = np.hstack([trajectory.t[:, None], trajectory.q, trajectory.qd, tau])
    dtype = [(name, float) for name in ["time", *input_names(robot.n_joints)]]
    return np.rec.fromarrays(columns.T, dtype=dtype).view(np.ndarray)


def write_csv(path, table: np.ndarray) -> Path:
    """Write a structured array as CSV with a header row; atomic (never leaves half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    values = np.column_stack([table[name] for name in table.dtype.names])
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            np.savetxt(handle, values, delimiter=",", header=",".join(table.dtype.names),
                       comments="", fmt="%.17g")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path
