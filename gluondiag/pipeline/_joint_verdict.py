"""What the verdict of :class:`~gluondiag.pipeline.JointDiagnoser` is held to: the thresholds
of several windows (the cycle correlation, the thresholds beside a faulty joint), the width
interval, and the rules that explain a joint's evidence away (beside a stronger neighbour, or
a neighbour that turns in step)."""

from __future__ import annotations

import numpy as np
from sklearn.linear_model import Ridge
from sklearn.model_selection import GroupKFold, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from .. import labels
from ..bearing import FAMILY_LOCATIONS, LINE_FAMILIES
from .evidence import cycle_correlation, false_alarm_thresholds

DEFAULT_CYCLE_CORRELATION = 0.25
"""``cycle_correlation="auto"`` where the training windows give too few runs to measure it."""
MIN_CORRELATION_SLOTS = 20  # (run, joint) slots with two windows apart to measure it
MIN_INTERVAL_SLOTS = 20  # fewer faulty slots of a kind: the pooled width interval
IN_STEP_TOLERANCE = 0.01
"""Two motors turn in step in a window where their revolutions and mean speeds differ by at
most this share (a program that moves them together by the same motor angle)."""


class JointVerdicts:
    """The parts of :class:`~gluondiag.pipeline.JointDiagnoser` that its verdict is held to,
    fitted from the out-of-fold scores and widths of the training slots, and the rules that
    explain evidence away (a mixin of the diagnoser's fitted attributes)."""

    def _fit_cycle_correlation(self, z, groups, joint, starts) -> None:
        """``cycle_correlation_`` (and the runs it was measured on) from healthy slots whose
        window start is known (NaN: a window that does not hold a whole cycle)."""
        self.cycle_correlation_slots_ = 0
        if self.cycle_correlation != "auto":
            self.cycle_correlation_ = float(self.cycle_correlation)
            return
        self.cycle_correlation_ = DEFAULT_CYCLE_CORRELATION
        measured = None if starts is None else self._slot_correlation(z, groups, joint, starts)
        if measured is not None:
            self.cycle_correlation_, self.cycle_correlation_slots_ = measured

    def _fit_beside_thresholds(self, healthy_z, n_slots, z, groups, joint, starts) -> None:
        """``thresholds_beside_``, from the healthy training slots beside a faulty joint
        (``z`` …): a faulty neighbour whose shaft turns in step rings at this joint's orders,
        so their scores reach higher, and in every cycle, so they repeat more from cycle to
        cycle than a healthy robot's. One window's threshold leaves above it no larger share
        of their scores than ``thresholds_[0]`` leaves of all healthy ones (``healthy_z``, of
        ``n_slots`` independent slots); those of several windows follow from the healthy
        scores with their correlation (``cycle_correlation_beside_``, measured as
        ``cycle_correlation_`` is, never below it). Each never below ``thresholds_``, which
        it is where fewer than ``MIN_CORRELATION_SLOTS`` such slots were trained on."""
        self.thresholds_beside_ = self.thresholds_.copy()
        self.cycle_correlation_beside_ = self.cycle_correlation_
        self.cycle_correlation_beside_slots_ = 0
        if np.unique(_slot_ids(groups, joint)).size < MIN_CORRELATION_SLOTS:
            return
        share = np.mean(healthy_z > self.thresholds_[0])
        single = np.max(z) if share == 0 else false_alarm_thresholds(z, share, 1)[0]
        self.thresholds_beside_[0] = max(single, self.thresholds_[0])
        measured = (None if starts is None or self.cycle_correlation != "auto"
                    else self._slot_correlation(z, groups, joint, starts))
        if measured is not None and measured[0] > self.cycle_correlation_:
            self.cycle_correlation_beside_, self.cycle_correlation_beside_slots_ = measured
            self.thresholds_beside_[1:] = np.maximum(self.thresholds_, false_alarm_thresholds(
                healthy_z, self.false_alarm_rate, self.max_windows,
                self.cycle_correlation_beside_, self.random_state,
                confidence=self.false_alarm_confidence, n_independent=n_slots))[1:]

    def _slot_correlation(self, values, groups, joint, starts):
        """(upper bound at ``false_alarm_confidence``, slots) of the correlation of a (run,
        joint) slot's values in two windows that share no samples, from the windows whose
        start is known (NaN: one that does not hold a whole cycle); None from fewer than
        ``MIN_CORRELATION_SLOTS`` slots."""
        kept = np.isfinite(starts)
        units = _slot_ids(groups, joint)
        value, n_slots = cycle_correlation(values[kept], units[kept], starts[kept],
                                          self.n_features_in_,
                                          confidence=self.false_alarm_confidence,
                                          random_state=self.random_state)
        return (value, n_slots) if n_slots >= MIN_CORRELATION_SLOTS else None

    def _fit_sizer(self, rows, joint, typed, codes, widths, slot_groups, beside, found,
                   starts) -> None:
        """The width regression, and its interval's half-widths from the out-of-fold errors of
        the faulty slots the detector finds (a verdict sizes only those; the faint defects it
        misses are sized worst), all faulty slots where too few are found; the correlation
        of a slot's errors in windows of a run that share no samples (as the cycles')."""
        self.sizer_, self.width_halfwidth_m_ = None, np.full(2, np.nan)
        self.width_correlation_ = 1.0
        if widths is None:
            return
        target = 1e3 * widths.ravel()[typed]
        design = self._size_design(rows[typed], joint[typed], codes,
                                   self._neighbour_lines(rows)[typed])
        sizer = make_pipeline(StandardScaler(), Ridge(alpha=1.0))
        n_folds = min(self.cv, np.unique(slot_groups[typed]).size)
        if n_folds >= 2:
            estimate = cross_val_predict(sizer, design, target, groups=slot_groups[typed],
                                         cv=GroupKFold(n_folds))
            used = found if found.sum() >= MIN_INTERVAL_SLOTS else np.ones_like(found)
            signed, beside = (estimate - target)[used], beside[typed][used]
            measured = None if starts is None else self._slot_correlation(
                signed, slot_groups[typed][used], joint[typed][used], starts[used])
            if measured is not None:   # 1 (no narrowing) where it cannot be measured
                self.width_correlation_ = measured[0]
            error = np.abs(signed)
            pooled = np.quantile(error, self.width_coverage)
            self.width_halfwidth_m_ = 1e-3 * np.array([
                np.quantile(error[part], self.width_coverage)
                if part.sum() >= MIN_INTERVAL_SLOTS else pooled for part in (~beside, beside)])
        self.sizer_ = sizer.fit(design, target)

    def _explained_away(self, statistic, threshold, beside_threshold):
        """(The threshold each unit is held to, whether it is found faulty.) The units over
        their threshold are confirmed strongest first (by how far they exceed it); a unit
        beside one already confirmed is held to ``thresholds_beside_`` instead: a neighbour's
        defect that rings at its orders in every cycle is left out of its evidence, and it
        is flagged only where its own evidence stands above that."""
        bar = threshold.copy()
        detected = np.zeros(len(statistic), dtype=bool)
        margin = np.where(statistic > threshold, statistic - threshold, -np.inf)
        for unit in np.argsort(-margin, kind="stable"):
            if np.isneginf(margin[unit]):
                break
            if detected[list(self.neighbours_[unit])].any():
                bar[unit] = beside_threshold[unit]
            detected[unit] = statistic[unit] > bar[unit]
        beside = _beside_faulty(detected[None], self.neighbours_)[0] & ~detected
        return np.where(beside, beside_threshold, bar), detected

    def _in_step_explained(self, evidence, detected, likeliest) -> np.ndarray:
        """(n_units,) int: for each unit found faulty, the neighbour found faulty (1-based)
        whose defect explains its lines; 0 where none. Two motors that turn in step (in every
        window that observed both, revolutions and mean speed within ``IN_STEP_TOLERANCE``)
        hear each other's defect at their own orders, in every cycle: a unit's lines are its
        neighbour's where, in every line family of the two units' types, their power at its
        sensor over that at the neighbour's (the mean over those windows) is no more than
        the neighbour's defects gave there in training (``features_.heard_level_``)."""
        explained = np.zeros(self.n_units_, dtype=int)
        heard = getattr(self.features_, "heard_level_", None)
        if heard is None or evidence.line_level is None or evidence.revolutions is None \
                or evidence.log_speed is None:
            return explained
        for unit in np.flatnonzero(detected):
            for other in self.neighbours_[unit]:
                both = evidence.observable[:, unit] & evidence.observable[:, other]
                if not detected[other] or not both.any() \
                        or not _in_step(evidence, unit, other)[both].all():
                    continue
                families = [k for k, family in enumerate(LINE_FAMILIES)
                            if any(FAMILY_LOCATIONS[family] in labels.fault_locations(code)
                                   for code in (likeliest[unit], likeliest[other]))]
                louder = (evidence.line_level[both][:, unit, families]
                          - evidence.line_level[both][:, other, families]).mean(axis=0)
                if np.all(louder <= heard[other, unit, families]):
                    explained[unit] = other + 1
                    break
        return explained

    def _calibrated(self, score):
        slope, intercept = self.calibration_
        return slope * score + intercept


def _in_step(evidence, unit: int, other: int) -> np.ndarray:
    """(n_windows,) bool: whether the two units' motors turned alike in each window."""
    turned = evidence.revolutions[:, [unit, other]]
    speed = evidence.log_speed[:, [unit, other]]
    return ((np.abs(turned[:, 0] - turned[:, 1]) <= IN_STEP_TOLERANCE * turned.max(axis=1))
            & (np.abs(speed[:, 0] - speed[:, 1]) <= np.log10(1.0 + IN_STEP_TOLERANCE)))


def _beside_faulty(faulty, neighbours) -> np.ndarray:
    """Whether a neighbouring unit (``neighbours``, 0-based per unit) is faulty, from
    ``faulty`` (n, n_units)."""
    faulty = np.asarray(faulty, dtype=bool)
    return np.column_stack([faulty[:, list(near)].any(axis=1) if near
                            else np.zeros(len(faulty), dtype=bool) for near in neighbours])


def _softmax(log_values) -> np.ndarray:
    finite = np.where(np.isfinite(log_values), log_values, -np.inf)
    shifted = finite - finite.max(axis=-1, keepdims=True)
    weights = np.exp(shifted)
    return weights / weights.sum(axis=-1, keepdims=True)


def _slot_ids(groups, joint) -> np.ndarray:
    """The (run, joint) slot of each row, numbered 0, 1, ..."""
    runs = np.unique(groups, return_inverse=True)[1].ravel()
    return np.unique(np.column_stack([runs, joint]), axis=0, return_inverse=True)[1].ravel()
