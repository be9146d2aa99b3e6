"""Overlapping windows of a run (the paper's "overlap sampling").

Window ``k`` of a run starts at sample ``k * stride``; a run of ``n`` samples holds
``(n - window) // stride + 1`` windows.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view


def check_samples(what: str, value) -> int:
    """``value`` if it is a positive number of samples (an int >= 1), else a ValueError."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{what} must be a positive number of samples, got {value!r}")
    return int(value)


def count_windows(n_samples: int, window: int, stride: int) -> int:
    """Windows of ``window`` samples every ``stride`` samples that fit in ``n_samples``."""
    return max((n_samples - window) // stride + 1, 0)


def samples_for(n_windows: int, window: int, stride: int) -> int:
    """Samples a run needs to hold ``n_windows`` windows."""
    if n_windows < 1:
        raise ValueError(f"n_windows must be positive, got {n_windows}")
    return (n_windows - 1) * stride + window


def split_counts(n_windows: int, per_run: int, min_runs: int = 1) -> list[int]:
    """Windows of each run when ``n_windows`` are spread evenly over at least ``min_runs`` runs
    (at most one run per window) of at most ``per_run`` windows each.

    Examples
    --------
    >>> split_counts(100, 40), split_counts(100, 40, min_runs=20)[:3], split_counts(3, 40, 20)
    ([34, 33, 33], [5, 5, 5], [1, 1, 1])
    """
    if n_windows < 1 or per_run < 1 or min_runs < 1:
        raise ValueError(f"need n_windows, per_run and min_runs >= 1, got {n_windows}, "
                         f"{per_run}, {min_runs}")
    runs = max(-(-n_windows // per_run), min(min_runs, n_windows))
    base, extra = divmod(n_windows, runs)
    return [base + (run < extra) for run in range(runs)]


def sliding_windows(signal, window: int, stride: int, n_windows: int | None = None) -> np.ndarray:
    """Windows (k, window, C) float32 of a signal (n, C), starting every ``stride`` samples.

    Parameters
    ----------
    signal : array_like, shape (n, C)
    window, stride : int
        Window length and start-to-start distance [samples].
    n_windows : int, optional
        Take exactly this many (the first ones); by default all that fit.

    Raises
    ------
    ValueError
        If ``window`` or ``stride`` is not a positive int, or the signal is shorter than one
        window, or than ``n_windows`` windows.

    Examples
    --------
    >>> sliding_windows(np.arange(10.0)[:, None], window=4, stride=3)[:, :, 0].tolist()
    [[0.0, 1.0, 2.0, 3.0], [3.0, 4.0, 5.0, 6.0], [6.0, 7.0, 8.0, 9.0]]
    """
    window, stride = check_samples("window", window), check_samples("stride", stride)
    signal = np.asarray(signal)
    if signal.ndim != 2:
        raise ValueError(f"signal must have shape (n, C), got {signal.shape}")
    available = count_windows(signal.shape[0], window, stride)
    wanted = available if n_windows is None else n_windows
    if available < 1 or wanted > available:
        raise ValueError(
            f"a signal of {signal.shape[0]} samples holds {available} windows of {window} "
            f"samples at stride {stride}, not {max(wanted, 1)}"
        )
    views = sliding_window_view(signal, window, axis=0)[::stride][:wanted]
    return np.ascontiguousarray(views.transpose(0, 2, 1), dtype=np.float32)
