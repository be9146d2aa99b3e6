"""How a spall grows: a Paris-law-like rate in the load cycles the defect sees.

A rolling-contact spall widens as the balls pass over its trailing edge. Fracture mechanics
(Paris' law, ``da/dN = C ΔK^m`` with ``ΔK ∝ P sqrt(a)``) gives a rate that grows with the load
and with the width itself. :class:`SpallGrowth` writes it per ball pass::

    dw/dn = rate · L^p · w_ref · (w / w_ref)^β

with ``n`` the defect's load cycles (ball passes over it: the location's order times the motor's
revolutions), ``L`` the bearing load relative to the plant's reference (the joint's rms motor
torque over that of motion 1, as the FMU scales its impacts), ``p`` the load exponent (3 by
default, the exponent of the rolling bearing's rating life, ISO 281) and ``β`` the width exponent
(1 by default: growth exponential in the cycles, a Paris exponent m = 2). :func:`joint_duty`
reads ``n`` per hour and ``L`` from a robot program, so the same defect grows faster on a joint
that turns more or carries more.

The FMU simulates windows of seconds, over which a spall does not grow measurably (a 1 mm
defect's life is hundreds of operating hours): a history is a chain of windows, each simulated
at the width the law gives at its operating time (:mod:`gluondiag.health.history`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bearing import bearing_orders
from ..labels import N_JOINTS

REFERENCE_WIDTH_M = 1e-3
"""``w_ref`` of the growth law [m]."""
LOCATION_ORDERS = {"inner race": "bpfi", "outer race": "bpfo"}
"""The line (:func:`gluondiag.bearing.bearing_orders`) whose passes load each location."""


@dataclass(frozen=True)
class SpallGrowth:
    """A spall's growth law (module docstring) from ``initial_width_m`` at operating time 0.

    Parameters
    ----------
    rate : float
        Relative growth per million load cycles at the reference load and ``w = w_ref`` [1/Mcycle].
    initial_width_m : float
        Width at operating time 0 (the spall's start) [m].
    load_exponent : float, default=3
        ``p``: the rate scales with the load to this power.
    width_exponent : float, default=1
        ``β``: 1 grows exponentially in the cycles; above 1 faster than exponential.

    Examples
    --------
    >>> law = SpallGrowth(rate=0.05, initial_width_m=0.1e-3)
    >>> round(float(law.width_m(2.0)) * 1e3, 4)    # after 2 million cycles at the reference load
    0.1105
    >>> round(law.cycles_to(0.2e-3) / 1e6, 1)      # it doubles after ln 2 / 0.05 Mcycles
    13.9
    >>> round(law.cycles_to(0.2e-3, load_ratio=2.0) / 1e6, 2)   # twice the load: 8 x faster
    1.73
    """

    rate: float
    initial_width_m: float
    load_exponent: float = 3.0
    width_exponent: float = 1.0

    def __post_init__(self):
        for name in ("rate", "initial_width_m"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be positive and finite, got {value}")
        if not np.isfinite(self.load_exponent) or self.load_exponent < 0:
            raise ValueError(f"load_exponent must be >= 0, got {self.load_exponent}")
        if not np.isfinite(self.width_exponent) or self.width_exponent < 0:
            raise ValueError(f"width_exponent must be >= 0, got {self.width_exponent}")

    def width_m(self, mcycles, load_ratio=1.0) -> np.ndarray:
        """Width [m] after ``mcycles`` million load cycles at ``load_ratio`` (inf once it
        diverges, for ``β`` > 1)."""
        mcycles, load_ratio = _checked(mcycles, "mcycles"), _checked(load_ratio, "load_ratio")
        k = self.rate * load_ratio ** self.load_exponent
        relative = self.initial_width_m / REFERENCE_WIDTH_M
        beta = self.width_exponent
        if np.isclose(beta, 1.0):
            return self.initial_width_m * np.exp(k * mcycles)
        # d(w/w_ref)/dn = k (w/w_ref)^β  →  (w/w_ref)^(1-β) = relative^(1-β) + (1-β) k n,
        # which reaches 0 (the width diverges) in finite cycles for β > 1
        base = relative ** (1.0 - beta) + (1.0 - beta) * k * mcycles
        with np.errstate(divide="ignore", invalid="ignore"):
            return REFERENCE_WIDTH_M * np.where(base > 0, np.abs(base) ** (1.0 / (1.0 - beta)),
                                                np.inf)

    def cycles_to(self, width_m: float, load_ratio: float = 1.0) -> float:
        """Load cycles from the start until the width reaches ``width_m`` (0 if it starts wider)."""
        if not np.isfinite(width_m) or width_m <= 0:
            raise ValueError(f"width_m must be positive and finite, got {width_m}")
        if width_m <= self.initial_width_m:
            return 0.0
        k = self.rate * float(_checked(load_ratio, "load_ratio")) ** self.load_exponent
        start, end = self.initial_width_m / REFERENCE_WIDTH_M, width_m / REFERENCE_WIDTH_M
        beta = self.width_exponent
        if np.isclose(beta, 1.0):
            mcycles = np.log(end / start) / k
        else:
            mcycles = (end ** (1.0 - beta) - start ** (1.0 - beta)) / ((1.0 - beta) * k)
        return float(mcycles) * 1e6


@dataclass(frozen=True)
class JointDuty:
    """What a robot program asks of each joint's motor bearing, per operating hour.

    Attributes
    ----------
    revolutions_per_hour : ndarray of shape (6,)
        Motor revolutions per operating hour (either direction).
    load_ratio : ndarray of shape (6,)
        The rms motor torque over the plant's reference (the bare arm on motion 1).
    """

    revolutions_per_hour: np.ndarray
    load_ratio: np.ndarray

    def mcycles_per_hour(self, joint: int, location: str) -> float:
        """Million load cycles per hour that a defect at ``location`` of ``joint`` (1-6) sees."""
        if location not in LOCATION_ORDERS:
            raise ValueError(f"location must be one of {sorted(LOCATION_ORDERS)}, got {location!r}")
        if joint not in range(1, N_JOINTS + 1):
            raise ValueError(f"joint must be 1 to {N_JOINTS}, got {joint}")
        order = bearing_orders()[LOCATION_ORDERS[location]]
        return float(order * self.revolutions_per_hour[joint - 1]) / 1e6


def joint_duty(trajectory, payload_kg: float = 0.0) -> JointDuty:
    """The :class:`JointDuty` of a program played over and over (one cycle of ``trajectory``).

    Examples
    --------
    >>> from gluondiag.robot import motion
    >>> duty = joint_duty(motion(1))
    >>> duty.load_ratio.round(2).tolist()      # motion 1 is the plant's reference load
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    """
    from ..plant.modelica_data import reference_motor_torque
    from ..robot import GLUON_6L3, motor_torque

    t = trajectory.t
    duration = t[-1] - t[0]
    speed = np.abs(trajectory.qd) * GLUON_6L3.gear_ratio / (2.0 * np.pi)  # motor rev/s
    revolutions = _integral(speed, t)
    torque = motor_torque(trajectory.q, trajectory.qd, trajectory.qdd, payload_kg=payload_kg)
    rms = np.sqrt(_integral(torque ** 2, t) / duration)
    return JointDuty(revolutions_per_hour=revolutions / duration * 3600.0,
                     load_ratio=rms / reference_motor_torque())


def _integral(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Trapezoidal integral over time of each column."""
    return 0.5 * ((values[1:] + values[:-1]) * np.diff(t)[:, None]).sum(axis=0)


def _checked(values, name: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(values)) or np.any(values < 0):
        raise ValueError(f"{name} must be finite and >= 0")
    return values
