"""The base class of the transformers that take batches of windows."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from ..validation import validate_windows

BATCH_WINDOWS = 32
"""Windows a transformer computes at a time, which bounds its float64 intermediates (a 10 s
window at 10 kHz holds a million values per channel)."""


class WindowTransformer(TransformerMixin, BaseEstimator):
    """Base of transformers whose input is windows shaped (n_windows, n_steps, n_channels).

    Subclasses declare two class attributes: ``_accepts_2d`` (whether a 2-D
    (n_windows, n_steps) input is read as one channel) and ``_output_dtype`` (the dtype of
    what ``transform`` returns, announced to scikit-learn through the ``preserves_dtype`` tag).
    """

    _accepts_2d = False
    _output_dtype = "float32"

    def _validate_windows(self, X, *, reset: bool) -> np.ndarray:
        return validate_windows(self, X, reset=reset, allow_2d=self._accepts_2d)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.transformer_tags.preserves_dtype = [self._output_dtype]
        return tags
