"""From a diagnoser's verdicts to stored ones, and from the store to each joint's trend."""

from __future__ import annotations

import numpy as np

from ..labels import N_JOINTS, code_name
from .store import Verdict
from .trend import Trend, joint_trend

HEARD = "heard"
"""The state :func:`attribute_to_neighbours` gives a faulty verdict a neighbour explains."""
UNJUDGED = ("n/o", HEARD)
"""States a joint's trend leaves out: not observable, or a neighbour's fault heard."""
NOT_FAULTY = ("Norm", *UNJUDGED)
"""States that are not a fault found at the joint itself."""


def update_verdicts(update, robot: str, hours: float, false_alarm_rate: float) -> list[Verdict]:
    """The six joints' :class:`~gluondiag.health.store.Verdict` of a monitor update
    (:class:`gluondiag.monitor.MonitorUpdate`) at operating time ``hours``."""
    return joint_verdicts(update.states, update.verdict, robot, hours, false_alarm_rate)


def joint_verdicts(codes, verdict, robot: str, hours: float,
                   false_alarm_rate: float) -> list[Verdict]:
    """The six joints' :class:`~gluondiag.health.store.Verdict` from their fault ``codes`` and
    the diagnoser's :class:`~gluondiag.pipeline.JointVerdict` (None: codes alone)."""
    rows = []
    for joint in range(N_JOINTS):
        numbers = {}
        if verdict is not None:
            low, high = verdict.width_interval_m[joint]
            numbers = {"p_faulty": float(verdict.p_faulty[joint]),
                       "width_mm": 1e3 * float(verdict.width_m[joint]),
                       "width_low_mm": 1e3 * float(low), "width_high_mm": 1e3 * float(high),
                       "windows": int(verdict.n_windows[joint]),
                       "evidence": {"statistic": _finite(verdict.statistic[joint]),
                                    "threshold": _finite(verdict.threshold[joint])}}
        rows.append(Verdict(robot=robot, joint=joint + 1, hours=hours,
                            state=code_name(codes[joint]), false_alarm_rate=false_alarm_rate,
                            **numbers))
    return rows


def attribute_to_neighbours(columns: dict) -> dict:
    """A robot's verdicts (:meth:`~gluondiag.health.store.HealthStore.columns`, every joint)
    with each faulty verdict that a neighbour explains marked :data:`HEARD`.

    A spall rings loudest at its own joint's sensor; the joint beside it in the arm's chain
    (j - 1, j + 1) hears it too, weaker, and in a long run its diagnoser now and then calls
    it a fault there, sized narrower. A faulty verdict is heard when, in the same window (the
    same operating time), a neighbouring joint is faulty with a wider width estimate (a
    verdict without a width estimate is never heard, nor heard from). Heard verdicts count
    neither for nor against the joint's trend.
    """
    state, joint = columns["state"], np.asarray(columns["joint"], dtype=int)
    faulty = ~np.isin(state, NOT_FAULTY)
    width = np.where(faulty & np.isfinite(columns["width_mm"]), columns["width_mm"], -np.inf)
    windows, window = np.unique(columns["hours"], return_inverse=True)
    # each window's faulty widths by joint, a joint of its own on either side of the arm
    grid = np.full((len(windows), N_JOINTS + 2), -np.inf)
    grid[window, joint] = width
    beside = np.maximum(grid[window, joint - 1], grid[window, joint + 1])
    heard = faulty & np.isfinite(width) & (beside > width)
    return {**columns, "state": np.where(heard, HEARD, state).astype(object)}


def joint_columns(columns: dict, joint: int) -> dict:
    """One joint's rows of a robot's verdict columns."""
    own = columns["joint"] == joint
    return {name: values[own] for name, values in columns.items()}


def column_trend(columns: dict, **options) -> Trend:
    """:func:`~gluondiag.health.trend.joint_trend` of one joint's verdicts as columns
    (:meth:`~gluondiag.health.store.HealthStore.columns`, best after
    :func:`attribute_to_neighbours`): the unobservable and the heard ones left out, the
    false-alarm rate the verdicts' own unless given."""
    judged = ~np.isin(columns["state"], UNJUDGED)
    if not judged.any():
        raise ValueError("no observed verdicts to trend")
    if "false_alarm_rate" not in options:
        rates = columns["false_alarm_rate"][judged]
        if not np.isfinite(rates).any():
            raise ValueError("the verdicts record no false-alarm rate: give one")
        options["false_alarm_rate"] = float(np.nanmax(rates))
    faulty = ~np.isin(columns["state"][judged], NOT_FAULTY)
    width = np.where(faulty, 1e-3 * columns["width_mm"][judged], np.nan)
    interval = 1e-3 * np.column_stack([columns["width_low_mm"][judged],
                                       columns["width_high_mm"][judged]])
    return joint_trend(columns["hours"][judged], faulty, width, interval, **options)


def _finite(value) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None
