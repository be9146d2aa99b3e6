"""A multi-label stage 1: one binary classifier per joint."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, MultiOutputMixin, clone
from sklearn.dummy import DummyClassifier
from sklearn.utils.validation import check_is_fitted


class JointMaskClassifier(MultiOutputMixin, ClassifierMixin, BaseEstimator):
    """Predicts joint masks (which joints are faulty) with one binary classifier per joint.

    A clone of ``estimator`` learns each output column (faulty or not) on its own, so any
    combination of faulty joints can be predicted, also ones absent from the training
    data. A column that is constant in the training data (e.g. a joint that is never
    faulty) gets a :class:`~sklearn.dummy.DummyClassifier` answering that constant, where a
    classifier would refuse a single class.

    Parameters
    ----------
    estimator : classifier
        Any scikit-learn classifier of the windows, e.g. the default stage 1
        (:func:`make_locator`) or a baseline (:func:`make_baseline`); ``predict_proba``
        needs one with ``predict_proba``.

    Attributes
    ----------
    estimators_ : list of classifiers, length n_outputs
        The fitted per-column classifiers, trained on the targets 0 and 1.
    n_outputs_ : int
        Columns of the training masks (6 for joints).

    Notes
    -----
    Unlike :class:`~sklearn.multioutput.MultiOutputClassifier`, ``predict_proba`` returns
    one (n_samples, n_outputs) array of positive-class probabilities, not a list of
    (n_samples, 2) arrays. Inference runs all the classifiers: with one net per joint it
    costs up to ``n_outputs`` times one net's time.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.pipeline import JointMaskClassifier, make_baseline
    >>> rng = np.random.default_rng(0)
    >>> masks = rng.integers(2, size=(60, 3)).astype(bool)
    >>> X = rng.normal(size=(60, 128, 3))
    >>> X[:, ::8, :] += 3.0 * masks[:, np.newaxis, :]  # impacts where a joint is faulty
    >>> clf = JointMaskClassifier(make_baseline("nbc")).fit(X, masks)
    >>> clf.predict(X[:2]).tolist() == masks[:2].tolist()
    True
    >>> clf.predict_proba(X[:2]).shape
    (2, 3)
    """

    def __init__(self, estimator):
        self.estimator = estimator

    def fit(self, X, Y):
        """Fit one classifier per column of ``Y``.

        Parameters
        ----------
        X : array-like
            Training inputs, as ``estimator`` takes them.
        Y : array-like of bool or {0, 1}, shape (n_samples, n_outputs)
            Masks, e.g. which joints of each window are faulty.

        Returns
        -------
        self : JointMaskClassifier
        """
        if not (hasattr(self.estimator, "fit") and hasattr(self.estimator, "get_params")):
            raise TypeError(f"estimator must be a scikit-learn classifier, got {self.estimator!r}")
        Y = _check_masks(Y)
        self.estimators_ = [_column_classifier(self.estimator, X, column) for column in Y.T]
        self.n_outputs_ = Y.shape[1]
        return self

    def predict(self, X):
        """Masks: each column classifier's decision.

        Parameters
        ----------
        X : array-like
            Inputs shaped as in ``fit``.

        Returns
        -------
        masks : ndarray of bool, shape (n_samples, n_outputs)
        """
        check_is_fitted(self)
        return np.column_stack([est.predict(X) == 1 for est in self.estimators_])

    def predict_proba(self, X):
        """Probability of each column being positive (e.g. each joint being faulty).

        Parameters
        ----------
        X : array-like
            Inputs shaped as in ``fit``.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_outputs)
        """
        check_is_fitted(self)
        return np.column_stack([_positive_proba(est, X) for est in self.estimators_])

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.single_output = False
        return tags


def _check_masks(Y) -> np.ndarray:
    Y = np.asarray(Y)
    if Y.ndim != 2 or 0 in Y.shape:
        raise ValueError(f"Y must be a non-empty 2-D (n_samples, n_outputs) mask, got {Y.shape}")
    if not np.isin(Y, (0, 1)).all():
        raise ValueError("Y must hold booleans (0 or 1)")
    return Y.astype(int)


def _column_classifier(estimator, X, column: np.ndarray):
    """A clone of ``estimator`` fitted on one 0/1 column, or a constant answer if it is one."""
    if np.all(column == column[0]):
        return DummyClassifier(strategy="constant", constant=column[0]).fit(X, column)
    return clone(estimator).fit(X, column)


def _positive_proba(estimator, X) -> np.ndarray:
    """Column of ``predict_proba`` for class 1; zeros where the classifier never saw it."""
    proba = estimator.predict_proba(X)
    positive = np.flatnonzero(estimator.classes_ == 1)
    return proba[:, positive[0]] if positive.size else np.zeros(len(proba))
