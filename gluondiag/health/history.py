"""Run-to-failure histories in simulation: a robot playing one program, one joint's spall
growing from its start to a failure width, and the windows a monitor samples along the way.

A :class:`JointHistory` is the plan; :meth:`JointHistory.scenarios` gives one FMU run per
sampled window, each simulated at the width the growth law gives at its operating time (the
spall does not grow measurably over one window) and from a random point of the program's cycle
(a monitor's window falls anywhere in it). :func:`draw_history` draws a plan: its program
(a random program of its own seed), speed override and payload, the faulty joint and location,
when the spall starts and how fast it grows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data.programs import PAYLOAD_RANGE_KG, SPEED_OVERRIDE_RANGE
from ..labels import N_JOINTS, parse_fault_spec
from .growth import SpallGrowth, joint_duty

FAULT_LOCATIONS = {"IF": "inner race", "OFZ": "outer race", "OFY": "outer race"}
"""The single-race fault types a history grows, and the location each loads."""
INITIAL_WIDTH_M = 0.1e-3
"""A spall's width when it starts, below what a diagnoser finds."""
MIN_REVOLUTIONS_PER_HOUR = 3600.0
"""A history's faulty joint turns its motor at least once a second on average."""
PHASE_STREAM = 1
"""Second seed word of the generator that draws the windows' points in the cycle."""


@dataclass(frozen=True)
class JointHistory:
    """One robot's run-to-failure plan (module docstring).

    Attributes
    ----------
    robot : str
    program_seed : int
        Seed of its :func:`gluondiag.robot.random_program`.
    speed_override, payload_kg : float
    joint : int or None
        The joint whose bearing fails (1-6); None for a healthy history.
    fault : str
        Its fault type (a key of :data:`FAULT_LOCATIONS`).
    growth : SpallGrowth or None
    start_hours : float
        Operating time at which the spall starts at ``growth.initial_width_m``.
    every_hours : float
        Operating hours between sampled windows.
    end_hours : float
        The last sampled window's time: at or just past the failure width, or the history's
        length for a healthy one.
    """

    robot: str
    program_seed: int
    speed_override: float
    payload_kg: float
    joint: int | None
    fault: str
    growth: SpallGrowth | None
    start_hours: float
    every_hours: float
    end_hours: float

    def program(self):
        """The program played (at its speed override)."""
        from ..robot import random_program

        return random_program(self.program_seed).at_speed(self.speed_override)

    def mcycles_per_hour(self) -> tuple[float, float]:
        """The faulty joint's load cycles per hour [million] and its load ratio."""
        duty = joint_duty(self.program().sample(), self.payload_kg)
        return (duty.mcycles_per_hour(self.joint, FAULT_LOCATIONS[self.fault]),
                float(duty.load_ratio[self.joint - 1]))

    def width_m(self, hours) -> np.ndarray:
        """The true width [m] at each operating time (0 before the spall starts)."""
        hours = np.asarray(hours, dtype=float)
        if self.joint is None:
            return np.zeros_like(hours)
        per_hour, load = self.mcycles_per_hour()
        grown = self.growth.width_m(np.maximum(hours - self.start_hours, 0.0) * per_hour, load)
        return np.where(hours >= self.start_hours, grown, 0.0)

    def sample_hours(self) -> np.ndarray:
        """Operating times of the sampled windows, from ``every_hours`` to ``end_hours``."""
        return np.arange(1, int(np.floor(self.end_hours / self.every_hours + 1e-9)) + 1) \
            * self.every_hours

    def scenarios(self, window_s: float, fs: float = 10_000.0, noise_std: float = 0.02,
                  seeds=None) -> list:
        """One :class:`~gluondiag.plant.Scenario` of ``window_s`` per sampled window, each
        from a random point of the cycle (drawn from the program seed, to the millisecond)
        and with its FMU seed (``seeds``: an iterator of them; default from the program seed)."""
        from ..plant import Scenario
        from ..data.scenarios import FMU_SEED_PERIOD

        hours = self.sample_hours()
        widths = self.width_m(hours)
        faults = (parse_fault_spec(f"{self.joint}={self.fault}") if self.joint is not None
                  else np.zeros(N_JOINTS, dtype=int))
        seeds = iter(seeds) if seeds is not None else iter(
            range(self.program_seed % FMU_SEED_PERIOD, 10 * FMU_SEED_PERIOD))
        program = self.program()
        starts = np.floor(np.random.default_rng((self.program_seed, PHASE_STREAM)).uniform(
            0.0, program.period, hours.size) * 1e3) / 1e3
        return [Scenario(motion=program, duration=window_s - 1.0 / fs,
                         payload_kg=self.payload_kg,
                         faults=tuple(int(f) for f in np.where(width > 0, faults, 0)),
                         defect_width=tuple(float(width) if f else 0.0 for f in faults),
                         noise_std=noise_std, seed=next(seeds) % FMU_SEED_PERIOD,
                         cycle_start=float(start), fs=fs)
                for width, start in zip(widths, starts)]


def draw_history(rng: np.random.Generator, robot: str, *, healthy: bool = False,
                 failure_width_m: float = 0.7e-3, every_hours: float = 4.0,
                 doubling_hours=(40.0, 250.0), start_hours=(24.0, 200.0),
                 healthy_hours: float = 720.0, speed_override=SPEED_OVERRIDE_RANGE,
                 payload_kg=PAYLOAD_RANGE_KG) -> JointHistory:
    """A random :class:`JointHistory`.

    The growth rate is drawn so that, at the history's duty, the width doubles in a time drawn
    log-uniformly from ``doubling_hours``: a fleet whose bearings last from days to weeks past
    the onset, each joint at its own load and speed. A faulty history ends at the first sample
    at or past ``failure_width_m``, a healthy one after ``healthy_hours``. The faulty joint is
    one whose motor turns (:data:`MIN_REVOLUTIONS_PER_HOUR`). The speed override and payload
    are drawn from the ranges the random-program datasets train on.
    """
    while True:  # a program in which some joint's motor turns (most do)
        plan = JointHistory(robot, int(rng.integers(2**31)), float(rng.uniform(*speed_override)),
                            float(rng.uniform(*payload_kg)), None, "IF", None, np.inf,
                            every_hours, healthy_hours)
        if healthy:
            return plan
        duty = joint_duty(plan.program().sample(), plan.payload_kg)
        turning = np.flatnonzero(duty.revolutions_per_hour > MIN_REVOLUTIONS_PER_HOUR) + 1
        if turning.size:
            break
    joint = int(rng.choice(turning))
    fault = str(rng.choice(list(FAULT_LOCATIONS)))
    per_hour = duty.mcycles_per_hour(joint, FAULT_LOCATIONS[fault])
    load = float(duty.load_ratio[joint - 1])
    doubling = float(np.exp(rng.uniform(*np.log(doubling_hours))))
    growth = SpallGrowth(rate=np.log(2.0) / (doubling * per_hour * load ** 3),
                         initial_width_m=INITIAL_WIDTH_M)
    start = float(rng.uniform(*start_hours))
    failure = start + growth.cycles_to(failure_width_m, load) / 1e6 / per_hour
    return JointHistory(robot, plan.program_seed, plan.speed_override, plan.payload_kg, joint,
                        fault, growth, start, every_hours,
                        float(np.ceil(failure / every_hours) * every_hours))
