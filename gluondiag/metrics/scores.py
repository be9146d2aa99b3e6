"""Scores of per-joint verdicts against the truth, with their spread over runs."""

from __future__ import annotations

import numpy as np

from .. import labels

INTERVAL = (0.05, 0.95)
JOINT_SCORES = ("joint", "exact_match", "false_alarm_rate", "detection_rate", "stage2")
"""The per-joint scores that :func:`interval_scores` resamples by default."""


def joint_scores(predicted, Y) -> dict[str, float]:
    """Scores of per-joint verdicts (n, 6) against the true codes (n, 6).

    ``joint`` and ``exact_match``: the share of right joints and of windows with every joint
    right; ``joint_observed`` and ``exact_observed`` the same over the joints that were
    observable (a verdict other than :data:`~gluondiag.labels.NOT_OBSERVABLE`);
    ``stage1``: windows whose faulty joints are exactly the ones called faulty; ``stage2``:
    the type right on the detected faults; ``false_alarm_rate`` on the healthy joints,
    ``detection_rate`` on the faulty ones; ``not_observable``: the share of such verdicts.
    A score with nothing to count is NaN.
    """
    predicted, Y = np.asarray(predicted), np.asarray(Y)
    faulty, called = Y != 0, predicted > 0
    observable = predicted != labels.NOT_OBSERVABLE
    detected_faulty = faulty & called
    judged = observable.any(axis=1)
    return {
        "joint_observed": float(np.mean(predicted[observable] == Y[observable]))
        if observable.any() else float("nan"),
        "exact_observed": float(np.mean(np.all((predicted == Y) | ~observable,
                                               axis=1)[judged])) if judged.any()
        else float("nan"),
        "stage1": float(np.mean(np.all(called == faulty, axis=1))),
        "stage2": float(np.mean(predicted[detected_faulty] == Y[detected_faulty]))
        if detected_faulty.any() else float("nan"),
        "joint": float(np.mean(predicted == Y)),
        "exact_match": float(np.mean(np.all(predicted == Y, axis=1))),
        "false_alarm_rate": float(np.mean(called[~faulty])) if (~faulty).any() else float("nan"),
        "detection_rate": float(np.mean(called[faulty])) if faulty.any() else float("nan"),
        "not_observable": float(np.mean(~observable)),
    }


def interval_scores(predicted, truth, groups, *, resamples: int = 500, seed: int = 0,
                    names=JOINT_SCORES) -> dict:
    """Per-joint scores of verdicts (n, 6) against the truth (n, 6), each with its 5-95 % range
    over the runs (``groups``, the unit of independence) resampled with replacement.

    Returns
    -------
    dict
        ``{name: {"value": float, "interval": [low, high]}}`` for the scores ``names`` (of
        :func:`joint_scores`).
    """
    predicted, truth, groups = np.asarray(predicted), np.asarray(truth), np.asarray(groups)
    scores = joint_scores(predicted, truth)
    runs = [np.flatnonzero(groups == run) for run in np.unique(groups)]
    rng = np.random.default_rng(seed)
    draws = {name: [] for name in names}
    for _ in range(resamples):
        chosen = np.concatenate([runs[k] for k in rng.integers(len(runs), size=len(runs))])
        drawn = joint_scores(predicted[chosen], truth[chosen])
        for name in names:
            draws[name].append(drawn[name])
    return {name: {"value": scores[name], "interval": np.nanquantile(draws[name],
                                                                     INTERVAL).tolist()}
            for name in names}


def format_interval_scores(scores: dict) -> str:
    """``"per-joint 0.97 [0.96, 0.98], exact 0.85 [...], ..."``."""
    names = {"joint": "per-joint", "exact_match": "exact", "false_alarm_rate": "false alarms",
             "detection_rate": "detected", "stage2": "type right"}
    return ", ".join(f"{label} {scores[key]['value']:.3f} [{scores[key]['interval'][0]:.3f}, "
                     f"{scores[key]['interval'][1]:.3f}]" for key, label in names.items())


def finite_or_none(value):
    """A score as JSON takes it: None where it is undefined (None, NaN or infinite)."""
    return None if value is None or not np.isfinite(value) else float(value)


def width_error_mm(estimate_m, truth_m, detected) -> float:
    """Mean absolute defect-width error [mm] over the ``detected`` faulty slots (NaN if none)."""
    detected = np.asarray(detected, dtype=bool)
    error = 1e3 * np.abs(np.asarray(estimate_m)[detected] - np.asarray(truth_m)[detected])
    return float(error.mean()) if error.size else float("nan")
