"""Band-energy profile: how a window's impact energy is distributed over time, per channel."""

from __future__ import annotations

import numpy as np
from scipy import signal
from sklearn.utils.validation import check_is_fitted

from ..mapped import read_rows
from ._base import BATCH_WINDOWS, WindowTransformer
from ..validation import check_positive_int, check_sampling_rate
from .envelope import bandpass_sos

# Energies below this (squared window units) count as this in the logarithm.
ENERGY_FLOOR = 1e-12


class BandEnergyProfile(WindowTransformer):
    """Sorted log energies of a band in consecutive segments of each channel.

    Each channel is band-pass filtered (around the resonance the bearing impacts excite),
    cut into ``n_segments`` equal segments, and the log of each segment's mean squared value
    is taken. Per channel the segment values are sorted, so the features describe how much
    of the window is how loud, not when: a defect strikes only while its joint turns, and
    where in a window that happens depends on the window's start in the motion cycle. The
    window's median log energy (over all channels and segments) is subtracted, which cancels
    a sensor noise level common to the channels.

    Parameters
    ----------
    band : (float, float)
        ``(f_lo, f_hi)`` of the band-pass [Hz], below ``fs / 2``.
    fs : float
        Sampling rate of the windows [Hz].
    n_segments : int, default=40
        Segments per window.
    order : int, default=4
        Butterworth prototype order of the band-pass.

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit``.
    n_channels_in_ : int
        Channels seen in ``fit``.
    sos_ : ndarray of shape (order, 6)
        The band-pass.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(2, 4000, 2))
    >>> X[0, :1000, 1] += 5 * np.sin(2 * np.pi * 0.3 * np.arange(1000))  # loud start, ch. 1
    >>> profile = BandEnergyProfile(band=(2_000.0, 4_000.0), fs=10_000.0, n_segments=4).fit(X)
    >>> features = profile.transform(X)
    >>> features.shape  # (window, channel x segment), quietest segment first
    (2, 8)
    >>> bool(features[0, 7] > features[0, 6] + 1.0) and bool(abs(features[1, 7]) < 1.0)
    True
    """

    def __init__(self, band, fs, *, n_segments=40, order=4):
        self.band = band
        self.fs = fs
        self.n_segments = n_segments
        self.order = order

    def fit(self, X, y=None):
        """Check the parameters against the windows and design the band-pass.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Training windows (only their shape is used).
        y : None
            Ignored.

        Returns
        -------
        self : BandEnergyProfile
        """
        sos = bandpass_sos(self.band, check_sampling_rate(self.fs), self.order)
        n_segments = check_positive_int("n_segments", self.n_segments)
        X = self._validate_windows(X, reset=True)
        if X.shape[1] < n_segments:
            raise ValueError(f"windows of {X.shape[1]} steps cannot be cut into "
                             f"n_segments={n_segments} segments")
        self.sos_ = sos
        return self

    def transform(self, X):
        """The sorted, median-referenced log band energies of each channel's segments.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)

        Returns
        -------
        features : ndarray of shape (n_windows, n_channels * n_segments), float32
            Channel by channel, the segments' log energies in ascending order.
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        n, steps, channels = X.shape
        usable = steps // self.n_segments * self.n_segments
        features = np.empty((n, channels, self.n_segments), dtype=np.float32)
        for start in range(0, n, BATCH_WINDOWS):
            batch = read_rows(X, slice(start, start + BATCH_WINDOWS))
            band = signal.sosfilt(self.sos_, batch, axis=1)[:, :usable]
            energy = (band**2).reshape(len(band), self.n_segments, -1, channels).mean(axis=2)
            log_energy = np.log(np.maximum(energy, ENERGY_FLOOR))
            log_energy -= np.median(log_energy, axis=(1, 2), keepdims=True)
            features[start : start + BATCH_WINDOWS] = np.sort(log_energy, axis=1).transpose(0, 2, 1)
        return features.reshape(n, channels * self.n_segments)
