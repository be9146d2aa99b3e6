"""The leakage probe: a classifier that only memorises samples, and the train-test overlap.

Under the paper's protocol test windows are cut from the same run as training windows, a
stride apart, so they share most of their samples bit for bit. :class:`SampleMemoriser`
learns nothing about faults: it remembers every training sample (the channel vector of one
time step) with its label and labels a window by the remembered samples it contains. Its
accuracy is what the overlap alone buys; :func:`train_overlap` says how much of each test
window a training window holds.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from .validation import validate_windows

# Odd 64-bit multipliers that mix the channels' bit patterns into one key per sample.
_MIX = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9,
                 0xD6E8FEB86659FD93, 0xFF51AFD7ED558CCD, 0xC4CEB9FE1A85EC53], dtype=np.uint64)


class SampleMemoriser(ClassifierMixin, BaseEstimator):
    """Label windows by the training samples they contain (exact float32 matches).

    ``fit`` keys every time step of every training window by the bit pattern of its channel
    vector (a sample seen under several labels is forgotten); ``predict`` gives a window the
    label that most of its remembered samples carry,
    and a window that holds none the most frequent training label (what a classifier that
    learnt nothing gives). Its accuracy on windows that share no samples with the training
    set is chance; on the paper's overlapping windows it is the score leakage alone reaches.

    Attributes
    ----------
    classes_ : ndarray
        The training labels, sorted.
    n_keys_ : int
        Distinct samples remembered (those seen under one label only).

    Examples
    --------
    >>> import numpy as np
    >>> run = np.random.default_rng(0).normal(size=(2, 40, 3)).astype(np.float32)
    >>> X = np.stack([run[0, :20], run[1, :20], run[0, 10:30], run[1, 10:30]])
    >>> SampleMemoriser().fit(X[:2], ["a", "b"]).predict(X[2:]).tolist()
    ['a', 'b']
    """

    def fit(self, X, y):
        X = validate_windows(self, X, reset=True)
        y = np.asarray(y)
        if y.shape != (X.shape[0],):
            raise ValueError(f"y must hold one label per window, shape ({X.shape[0]},), "
                             f"got {y.shape}")
        self.classes_, codes = np.unique(y, return_inverse=True)
        keys = _sample_keys(X)
        labels = np.repeat(codes, X.shape[1])
        order = np.argsort(keys, kind="stable")
        keys, labels = keys[order], labels[order]
        starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
        # a sample seen under several labels (e.g. the same start of every run) says nothing
        single = (np.minimum.reduceat(labels, starts) == np.maximum.reduceat(labels, starts))
        self._keys, self._labels = keys[starts[single]], labels[starts[single]]
        self._fallback = int(np.bincount(codes).argmax())
        self.n_keys_ = int(self._keys.size)
        return self

    def predict(self, X):
        found, where = self._look_up(X)
        votes = np.zeros((found.shape[0], self.classes_.size), dtype=np.int64)
        rows = np.repeat(np.arange(found.shape[0]), found.shape[1]).reshape(found.shape)
        np.add.at(votes, (rows[found], self._labels[where[found]]), 1)
        choice = np.where(votes.any(axis=1), votes.argmax(axis=1), self._fallback)
        return self.classes_[choice]

    def matched_fraction(self, X) -> np.ndarray:
        """Share (n,) of each window's samples that the training set holds."""
        return self._look_up(X)[0].mean(axis=1)

    def _look_up(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Whether each sample (n, T) is remembered, and where among the keys."""
        check_is_fitted(self, "n_keys_")
        X = validate_windows(self, X, reset=False)
        keys = _sample_keys(X).reshape(X.shape[0], X.shape[1])
        if not self._keys.size:  # every training sample was seen under several labels
            return np.zeros(keys.shape, dtype=bool), np.zeros(keys.shape, dtype=np.int64)
        where = np.clip(np.searchsorted(self._keys, keys), 0, self._keys.size - 1)
        return self._keys[where] == keys, where


def _sample_keys(X: np.ndarray, chunk: int = 256) -> np.ndarray:
    """One uint64 key per time step (n * T,) from the bit patterns of its channels."""
    mix = np.resize(_MIX, X.shape[2])
    keys = np.empty(X.shape[:2], dtype=np.uint64)
    for start in range(0, X.shape[0], chunk):
        part = np.ascontiguousarray(X[start:start + chunk], dtype=np.float32)
        with np.errstate(over="ignore"):
            mixed = (part.view(np.uint32).astype(np.uint64) * mix).sum(axis=2, dtype=np.uint64)
        keys[start:start + chunk] = mixed ^ (mixed >> np.uint64(29))
    return keys.reshape(-1)


def train_overlap(dataset) -> np.ndarray:
    """Share (n,) of each test window's samples that one training window of its run holds
    (0 under a split by run); NaN for training windows.

    ``dataset`` is a :class:`~gluondiag.data.Dataset`: windows ``k`` and ``m`` of a run share
    ``max(0, window - |k - m| * stride)`` samples.
    """
    window, stride = int(dataset.meta["window"]), int(dataset.meta["stride"])
    overlap = np.full(len(dataset), np.nan)
    train = dataset.split == "train"
    for run in np.unique(dataset.groups):
        in_run = dataset.groups == run
        test = np.flatnonzero(in_run & ~train)
        seen = dataset.position[in_run & train]
        if not test.size:
            continue
        if not seen.size:
            overlap[test] = 0.0
            continue
        gaps = np.abs(dataset.position[test, None] - seen[None, :]).min(axis=1)
        overlap[test] = np.maximum(0, window - gaps * stride) / window
    return overlap
