"""Input and parameter checks shared by the estimators (``features``, ``nets``, ``pipeline``).

:func:`validate_windows` is the one check of a batch of windows (n_windows, n_steps,
n_channels); the ``check_*`` functions validate the parameters they share (rates, bands,
positive integers), each with an error that names the parameter.
"""

from __future__ import annotations

from collections import OrderedDict
from numbers import Integral, Real

import numpy as np
from sklearn.utils.validation import validate_data

from .mapped import file_position, read_only_identity, read_rows

_FOUND_FINITE: OrderedDict = OrderedDict()   # read_only_identity of maps found finite
_FOUND_FINITE_KEPT = 32


def validate_windows(estimator, X, *, reset: bool, allow_2d: bool = False) -> np.ndarray:
    """Validate a batch of windows and return it as a float (n_windows, n_steps, n_channels) array.

    Runs scikit-learn's ``validate_data`` (numeric, finite, non-empty, dense; sets or checks
    ``n_features_in_``, which for windows is the number of time steps ``X.shape[1]``), then
    checks the rank and sets (``reset=True``) or checks ``estimator.n_channels_in_``.
    Memory-mapped windows (a stored dataset's) are checked finite a batch at a time, read
    from their file (:mod:`gluondiag.mapped`): the check maps none of them into memory.

    Parameters
    ----------
    estimator : BaseEstimator
        The transformer whose ``n_features_in_`` and ``n_channels_in_`` are set or checked.
    X : array-like of shape (n_windows, n_steps, n_channels), or (n_windows, n_steps)
        The windows. The 2-D form is one channel and is accepted only with ``allow_2d``.
    reset : bool
        True in ``fit`` (record the shape), False afterwards (compare with it).
    allow_2d : bool, default=False
        Whether a 2-D ``X`` is read as single-channel windows.

    Returns
    -------
    X : ndarray of shape (n_windows, n_steps, n_channels)
        float64, or float32 where the input was float32; a view of the input where possible.

    Raises
    ------
    ValueError
        On a wrong rank, NaN or infinite values, empty axes, or a time-step or channel count
        that differs from the one seen in ``fit``.
    """
    mapped = file_position(X) is not None  # its finiteness is read a few windows at a time
    X = validate_data(estimator, X, reset=reset, allow_nd=True, dtype=(np.float64, np.float32),
                      ensure_all_finite=not mapped)
    if mapped:
        _check_finite_in_batches(X)
    if X.ndim == 2 and allow_2d:
        X = X[:, :, np.newaxis]
    if X.ndim != 3:
        one_channel = " or 2-D (n_windows, n_steps) for one channel" if allow_2d else ""
        hint = "; add a channel axis with X[..., np.newaxis]" if X.ndim == 2 else ""
        raise ValueError(
            f"{type(estimator).__name__} expected 3-D (n_windows, n_steps, n_channels) "
            f"windows{one_channel}, got a {X.ndim}-D array of shape {X.shape}{hint}"
        )
    if 0 in X.shape:
        raise ValueError(f"windows need at least one time step and one channel, got {X.shape}")
    n_channels = X.shape[2]
    if reset:
        estimator.n_channels_in_ = n_channels
    elif n_channels != estimator.n_channels_in_:
        raise ValueError(
            f"X has {n_channels} channels, but {type(estimator).__name__} was fitted with "
            f"{estimator.n_channels_in_} channels"
        )
    return X


def _check_finite_in_batches(X, batch: int = 16) -> None:
    """The finiteness check of memory-mapped windows, read a batch at a time
    (:func:`gluondiag.mapped.read_rows`), so that it maps none of them into this process.
    Read-only maps found finite are not read again until their file changes (a fit checks
    its windows once, not in each of its estimators)."""
    identity = read_only_identity(X)
    if identity is not None and identity in _FOUND_FINITE:
        return
    for start in range(0, len(X), batch):
        windows = read_rows(X, slice(start, start + batch))
        bad = ~np.isfinite(windows.reshape(len(windows), -1)).all(axis=1)
        if bad.any():
            first = start + int(np.flatnonzero(bad)[0])
            raise ValueError(f"Input X contains NaN or infinity (window {first})")
    if identity is not None:
        _FOUND_FINITE[identity] = True
        while len(_FOUND_FINITE) > _FOUND_FINITE_KEPT:
            _FOUND_FINITE.popitem(last=False)


def check_positive_int(name: str, value, minimum: int = 1) -> int:
    """Return ``value`` as an int; raise ``ValueError`` unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_sampling_rate(fs) -> float:
    """Return the sampling rate ``fs`` [Hz] as a float, or raise ``ValueError`` unless it is > 0."""
    if isinstance(fs, bool) or not isinstance(fs, Real) or not np.isfinite(fs) or fs <= 0:
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    return float(fs)


def check_band(band, fs: float, name: str = "band", allow_nyquist: bool = False):
    """Return a frequency band [Hz] as ``(f_lo, f_hi)`` with ``0 < f_lo < f_hi < fs / 2``.

    ``allow_nyquist`` admits ``f_hi == fs / 2`` (fine for a wavelet scale, not for a digital
    filter's cut-off). Raises ``ValueError`` naming the Nyquist frequency when the band does not
    fit below it.
    """
    try:
        f_lo, f_hi = (float(f) for f in band)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a pair (f_lo, f_hi) in Hz, got {band!r}") from exc
    nyquist = fs / 2
    below_nyquist = f_hi <= nyquist if allow_nyquist else f_hi < nyquist
    if not (0 < f_lo < f_hi and below_nyquist):
        bound = "<=" if allow_nyquist else "<"
        raise ValueError(
            f"{name} = ({f_lo:g}, {f_hi:g}) Hz must satisfy 0 < f_lo < f_hi {bound} fs/2 = "
            f"{nyquist:g} Hz (the Nyquist frequency)"
        )
    return f_lo, f_hi
