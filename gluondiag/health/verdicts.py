"""From a diagnoser's verdicts to stored ones, and from the store to each joint's trend."""

from __future__ import annotations

import numpy as np

from ..labels import N_JOINTS, code_name
from .store import TREND_COLUMNS, Verdict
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
    """:func:`column_trend` of a list of one joint's stored verdicts."""
    return column_trend({name: np.asarray([getattr(verdict, name) for verdict in history],
                                          dtype=object if name == "state" else float)
                         for name in TREND_COLUMNS if name != "joint"}, **options)


def column_trend(columns: dict, **options) -> Trend:
    """:func:`~gluondiag.health.trend.joint_trend` of one joint's verdicts as columns
    (:meth:`~gluondiag.health.store.HealthStore.columns`): the unobservable ones left out, the
    false-alarm rate the verdicts' own unless given."""
    judged = columns["state"] != "n/o"
    if not judged.any():
        raise ValueError("no observed verdicts to trend")
    if "false_alarm_rate" not in options:
        rates = columns["false_alarm_rate"][judged]
        if not np.isfinite(rates).any():
            raise ValueError("the verdicts record no false-alarm rate: give one")
        options["false_alarm_rate"] = float(np.nanmax(rates))
    faulty = ~np.isin(columns["state"][judged], ("Norm", "n/o"))
    width = np.where(faulty, 1e-3 * columns["width_mm"][judged], np.nan)
    interval = 1e-3 * np.column_stack([columns["width_low_mm"][judged],
                                       columns["width_high_mm"][judged]])
    return joint_trend(columns["hours"][judged], faulty, width, interval, **options)


def _finite(value) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None
