"""From a diagnoser's verdicts to stored ones, and from the store to each joint's trend."""

from __future__ import annotations

import math

import numpy as np

from ..labels import N_JOINTS, code_name
from .store import Verdict
from .trend import Trend, joint_trend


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


def stored_trend(history: list[Verdict], **options) -> Trend:
    """:func:`~gluondiag.health.trend.joint_trend` of one joint's stored verdicts (the
    unobservable ones left out; the false-alarm rate is the verdicts' own unless given)."""
    judged = [verdict for verdict in history if verdict.state != "n/o"]
    if not judged:
        raise ValueError("no observed verdicts to trend")
    rates = [verdict.false_alarm_rate for verdict in judged
             if np.isfinite(verdict.false_alarm_rate)]
    if "false_alarm_rate" not in options:
        if not rates:
            raise ValueError("the verdicts record no false-alarm rate: give one")
        options["false_alarm_rate"] = max(rates)
    return joint_trend([verdict.hours for verdict in judged],
                       [verdict.faulty for verdict in judged],
                       [1e-3 * verdict.width_mm if verdict.faulty else math.nan
                        for verdict in judged],
                       [(1e-3 * verdict.width_low_mm, 1e-3 * verdict.width_high_mm)
                        for verdict in judged], **options)


def _finite(value) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None
