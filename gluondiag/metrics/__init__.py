"""Metrics of diagnoses: per-joint scores with their spread over runs, detection curves."""

from .detection import DetectionCurve, detection_curve, detection_curves
from .scores import (INTERVAL, JOINT_SCORES, finite_or_none, format_interval_scores,
                     interval_scores, joint_scores, width_error_mm)

__all__ = ["DetectionCurve", "INTERVAL", "JOINT_SCORES", "detection_curve", "detection_curves",
           "finite_or_none", "format_interval_scores", "interval_scores", "joint_scores", "width_error_mm"]
