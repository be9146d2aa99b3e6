"""The scores of per-joint verdicts (gluondiag.metrics)."""

import warnings

import numpy as np

from gluondiag import labels
from gluondiag.metrics import finite_or_none, interval_scores, joint_scores, width_error_mm

NO = labels.NOT_OBSERVABLE


def test_joint_scores_count_the_observable_joints_apart():
    truth = np.array([[1, 0, 0, 0, 0, 0], [0, 2, 0, 0, 0, 0]])
    verdict = np.array([[1, 0, NO, 0, 0, 0], [0, 0, 0, 0, 0, 3]])
    scores = joint_scores(verdict, truth)
    assert scores["joint"] == 9 / 12 and scores["joint_observed"] == 9 / 11
    assert scores["exact_match"] == 0.0 and scores["exact_observed"] == 0.5
    assert scores["false_alarm_rate"] == 1 / 10 and scores["detection_rate"] == 0.5
    assert scores["stage2"] == 1.0 and scores["not_observable"] == 1 / 12


def test_an_undefined_score_is_nan_and_ranges_come_from_the_runs():
    healthy = np.zeros((4, 6), dtype=int)
    scores = joint_scores(healthy, healthy)
    assert np.isnan(scores["detection_rate"]) and np.isnan(scores["stage2"])
    ranged = interval_scores(healthy, healthy, np.arange(4), names=("false_alarm_rate",))
    assert ranged == {"false_alarm_rate": {"value": 0.0, "interval": [0.0, 0.0]}}


def test_width_error_is_over_the_detected_faults_only():
    estimate = np.array([[0.5e-3, 0.4e-3], [np.nan, 0.0]])
    truth = np.array([[0.4e-3, 0.1e-3], [0.3e-3, 0.0]])
    detected = np.array([[True, False], [False, False]])
    assert np.isclose(width_error_mm(estimate, truth, detected), 0.1)
    assert np.isnan(width_error_mm(estimate, truth, np.zeros_like(detected)))


def test_an_undefined_score_is_saved_as_none():
    assert [finite_or_none(v) for v in (0.25, np.float64(1.0), np.nan, np.inf, None)] == [
        0.25, 1.0, None, None, None]


def test_a_pod_curve_that_barely_rises_reaches_90_percent_at_no_finite_width():
    # a bootstrap resample can fit a slope of 1e-6: its a90 is infinite, without a warning
    from gluondiag.metrics.detection import _a90

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _a90((0.0, 1e-6)) == np.inf
    assert np.isnan(_a90(None))
