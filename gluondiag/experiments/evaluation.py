"""Fit a classifier on a run-grouped split and score it per label."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from sklearn.metrics import confusion_matrix, precision_recall_fscore_support

from ..labels import HEALTHY_LABEL
from ..metrics import interval_scores, width_error_mm


@dataclass
class Result:
    """Scores of one model on one dataset's test split.

    Attributes
    ----------
    model, dataset : str
        Names (``"LSTM"``, ``"sf_m1"``).
    labels : tuple of str
        The label order of the per-label arrays and the confusion matrix.
    train_accuracy, test_accuracy : float
    precision, recall, f1 : ndarray of shape (n_labels,)
        Per label on the test split (0 where a label is never predicted).
    confusion : ndarray of shape (n_labels, n_labels)
        Rows: true label; columns: predicted label.
    fit_seconds : float
    n_parameters : int or None
        Trainable parameters of a net; None for the shallow models.
    estimator : object
        The fitted estimator.
    """

    model: str
    dataset: str
    labels: tuple
    train_accuracy: float
    test_accuracy: float
    precision: np.ndarray
    recall: np.ndarray
    f1: np.ndarray
    confusion: np.ndarray
    fit_seconds: float
    n_parameters: int | None
    estimator: object

    @property
    def false_alarm_rate(self) -> float:
        """Share of the healthy test windows called faulty (NaN without healthy windows)."""
        if HEALTHY_LABEL not in self.labels:
            return float("nan")
        k = self.labels.index(HEALTHY_LABEL)
        healthy = self.confusion[k].sum()
        return float(1 - self.confusion[k, k] / healthy) if healthy else float("nan")

    def score_on(self, X, y) -> float:
        """Accuracy of the fitted estimator on other windows (e.g. another motion)."""
        return self.scores_on(X, y)[0]

    def scores_on(self, X, y) -> tuple[float, float]:
        """(accuracy, false-alarm rate) of the fitted estimator on other windows."""
        predicted = self.estimator.predict(X)
        return float(np.mean(predicted == np.asarray(y))), false_alarm_rate(y, predicted)


def rate_cell(value: float):
    """A false-alarm rate for a table: "-" where there are no healthy windows."""
    return "-" if np.isnan(value) else value


def fit_and_score(model: str, dataset: str, estimator, train, test, labels) -> Result:
    """Fit ``estimator`` on ``train`` (a :class:`~gluondiag.data.Dataset`), score on ``test``."""
    X_train, X_test = np.asarray(train.X), np.asarray(test.X)
    start = time.perf_counter()
    estimator.fit(X_train, train.y_label)
    fit_seconds = time.perf_counter() - start
    predicted = estimator.predict(X_test)
    precision, recall, f1, _ = precision_recall_fscore_support(
        test.y_label, predicted, labels=list(labels), zero_division=0)
    return Result(
        model=model, dataset=dataset, labels=tuple(labels),
        train_accuracy=float(np.mean(estimator.predict(X_train) == train.y_label)),
        test_accuracy=float(np.mean(predicted == test.y_label)),
        precision=precision, recall=recall, f1=f1,
        confusion=confusion_matrix(test.y_label, predicted, labels=list(labels)),
        fit_seconds=fit_seconds, n_parameters=count_parameters(estimator), estimator=estimator,
    )


def false_alarm_rate(truth, predicted) -> float:
    """Share of the windows labelled healthy (``Norm``) that are predicted as anything else;
    NaN where no window is healthy (stage 2, say).

    >>> false_alarm_rate(["Norm", "Norm", "SF1", "Norm"], ["Norm", "SF2", "SF1", "Norm"])
    0.3333333333333333
    """
    healthy = np.asarray(truth) == HEALTHY_LABEL
    if not healthy.any():
        return float("nan")
    return float(np.mean(np.asarray(predicted)[healthy] != HEALTHY_LABEL))


def count_parameters(estimator) -> int | None:
    """Trainable parameters of the torch module in ``estimator`` (or its last step)."""
    final = estimator.steps[-1][1] if hasattr(estimator, "steps") else estimator
    module = getattr(final, "module_", None)
    if module is None:
        return None
    return int(sum(p.numel() for p in module.parameters() if p.requires_grad))


def add_noise(X, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """``X`` (n, T, C) plus white Gaussian noise at ``snr_db`` below each window-channel's power."""
    X = np.asarray(X, dtype=np.float64)
    power = np.mean((X - X.mean(axis=1, keepdims=True)) ** 2, axis=1, keepdims=True)
    noise = rng.standard_normal(X.shape) * np.sqrt(power / 10.0 ** (snr_db / 10.0))
    return (X + noise).astype(np.float32)


def score_diagnoser(model, part) -> dict:
    """:func:`interval_scores` of a per-joint diagnoser on a dataset part (each window alone),
    and ``"width_mae_mm"``, the mean absolute width error on the detected faults."""
    predicted = model.predict(part.X)
    scores = interval_scores(predicted, part.y, part.groups)
    width, _ = model.predict_width(part.X)
    scores["width_mae_mm"] = width_error_mm(width, part.defect_width,
                                            (predicted > 0) & (part.y > 0))
    return scores
