"""Squared-envelope-spectrum band features, the inputs of the physics baseline."""

from __future__ import annotations

import numpy as np
from sklearn.utils.validation import check_is_fitted

from ..validation import check_band, check_positive_int, check_sampling_rate
from ._base import WindowTransformer
from .envelope import squared_envelope_spectrum

STATISTICS = ("energy", "peak")
# Band values are returned in decibels; a silent band is read as this value, so an all-zero
# channel gives finite features (-300 dB).
VALUE_FLOOR = 1e-30


class EnvelopeSpectrumFeatures(WindowTransformer):
    """Band levels of each channel's squared envelope spectrum on a log-spaced frequency grid.

    What an engineer tries first on a bearing: band-pass each channel around the resonance
    the impacts excite, take the squared Hilbert envelope and its spectrum
    (:func:`~gluondiag.features.squared_envelope_spectrum`), where a defect shows as peaks at
    its impact rate (BPFO, BPFI) and harmonics. The spectrum is summarised in ``n_bins``
    log-spaced bands (equal ratios from the lowest to the highest frequency, each band at
    least one frequency bin wide) by their energy or peak, in decibels.

    Parameters
    ----------
    band : (float, float) or None, default=None
        ``(f_lo, f_hi)`` [Hz, or cycles per sample without ``fs``] of the band-pass applied
        before the envelope; None: the raw channel.
    fs : float or None, default=None
        Sampling rate [Hz]; None reads frequencies in cycles per sample (``fs = 1``).
    n_bins : int, default=16
        Number of log-spaced bands.
    frequency_range : (float, float) or None, default=None
        ``(f_min, f_max)`` covered by the bands [Hz, or cycles per sample]; None: from the
        lowest non-zero frequency bin, ``fs / n_steps``, to Nyquist.
    statistic : {"energy", "peak"}, default="energy"
        Per band, the sum of squared spectrum amplitudes or the largest amplitude.
    order : int, default=4
        Butterworth prototype order of the band-pass.

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit`` (scikit-learn's ``X.shape[1]``).
    n_channels_in_ : int
        Channels seen in ``fit``.
    bin_edges_ : ndarray of shape (n_bins + 1,)
        Indices into the spectrum's frequency bins: band k holds bins
        ``bin_edges_[k]:bin_edges_[k + 1]``.
    band_edges_ : ndarray of shape (n_bins + 1,)
        The same edges as frequencies [Hz, or cycles per sample].
    n_features_out_ : int
        ``n_channels_in_ * n_bins``.

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels); a 2-D (n_windows, n_steps) array is read as
    one channel. ``transform`` returns ``(n_windows, n_features_out_)`` float64, channel by
    channel, in dB: ``10 log10`` of the band value (values below 1e-30 count as 1e-30). The
    lowest bands of a log grid are narrower than the spectrum's resolution ``fs / n_steps``;
    they are widened to one bin each, so they are log-spaced only above that.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.features import EnvelopeSpectrumFeatures
    >>> t = np.arange(1_000) / 10_000.0
    >>> am = (1 + np.cos(2 * np.pi * 120.0 * t)) * np.sin(2 * np.pi * 3_000.0 * t)
    >>> X = am[np.newaxis, :, np.newaxis]
    >>> ses = EnvelopeSpectrumFeatures(band=(2_000.0, 4_000.0), fs=10_000.0, n_bins=8).fit(X)
    >>> features = ses.transform(X)
    >>> features.shape
    (1, 8)
    >>> low, high = ses.band_edges_[np.argmax(features[0]) : np.argmax(features[0]) + 2]
    >>> bool(low <= 120.0 < high)
    True
    """

    _accepts_2d = True
    _output_dtype = "float64"

    def __init__(
        self, *, band=None, fs=None, n_bins=16, frequency_range=None, statistic="energy", order=4
    ):
        self.band = band
        self.fs = fs
        self.n_bins = n_bins
        self.frequency_range = frequency_range
        self.statistic = statistic
        self.order = order

    def fit(self, X, y=None):
        """Check the parameters and lay out the frequency bands for the window length.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Training windows (only their shape is used).
        y : None
            Ignored.

        Returns
        -------
        self : EnvelopeSpectrumFeatures
        """
        fs = self._sampling_rate()
        if self.band is not None:
            check_band(self.band, fs)
        check_positive_int("order", self.order)
        if self.statistic not in STATISTICS:
            raise ValueError(f"statistic must be one of {STATISTICS}, got {self.statistic!r}")
        n_bins = check_positive_int("n_bins", self.n_bins)
        X = self._validate_windows(X, reset=True)
        if X.shape[1] < 2:
            raise ValueError(
                f"{type(self).__name__} needs windows of at least 2 steps (one frequency bin "
                f"above 0 Hz), got n_features = {X.shape[1]} step(s)"
            )
        freqs = np.fft.rfftfreq(X.shape[1], 1 / fs)
        self.bin_edges_ = _log_bin_edges(freqs, n_bins, self._frequency_range(fs, X.shape[1]))
        self.band_edges_ = np.append(freqs, freqs[-1] + fs / X.shape[1])[self.bin_edges_]
        self.n_features_out_ = self.n_channels_in_ * n_bins
        return self

    def transform(self, X):
        """Band levels of each channel's squared envelope spectrum.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Windows with the fit's steps and channels.

        Returns
        -------
        features : ndarray of shape ``(n_windows, n_features_out_)``, float64
            Levels [dB], channel by channel (see ``get_feature_names_out``).
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        _, ses = squared_envelope_spectrum(
            X, self._sampling_rate(), self.band, order=self.order, axis=1
        )
        spectrum = np.moveaxis(ses, 1, 2)  # (n, C, n_freqs)
        values = ses_band_values(spectrum, self.bin_edges_, self.statistic)
        return 10 * np.log10(np.maximum(values, VALUE_FLOOR)).reshape(len(X), -1)

    def get_feature_names_out(self, input_features=None):
        """Names of the output features, ``ch0_ses0`` … ``ch{C-1}_ses{n_bins-1}``.

        Parameters
        ----------
        input_features : array-like of str or None, default=None
            Only checked against ``n_features_in_``: the outputs do not map to input steps.

        Returns
        -------
        feature_names_out : ndarray of str objects, shape ``(n_features_out_,)``
        """
        check_is_fitted(self)
        if input_features is not None and len(input_features) != self.n_features_in_:
            raise ValueError(
                f"input_features should have length equal to number of features "
                f"({self.n_features_in_}), got {len(input_features)}"
            )
        n_bands = len(self.bin_edges_) - 1
        names = [f"ch{c}_ses{k}" for c in range(self.n_channels_in_) for k in range(n_bands)]
        return np.asarray(names, dtype=object)

    def _sampling_rate(self) -> float:
        return 1.0 if self.fs is None else check_sampling_rate(self.fs)

    def _frequency_range(self, fs: float, n_steps: int) -> tuple[float, float]:
        if self.frequency_range is None:
            return fs / n_steps, fs / 2
        return check_band(self.frequency_range, fs, "frequency_range", allow_nyquist=True)


def ses_band_values(spectrum: np.ndarray, bin_edges: np.ndarray, statistic: str) -> np.ndarray:
    """Energy (sum of squares) or peak of a spectrum in each band.

    Parameters
    ----------
    spectrum : ndarray of shape (..., n_freqs)
        Amplitude spectra along the last axis.
    bin_edges : ndarray of int, shape (n_bands + 1,)
        Strictly increasing bin indices; band k is ``spectrum[..., edges[k]:edges[k + 1]]``.
    statistic : {"energy", "peak"}

    Returns
    -------
    values : ndarray of shape (..., n_bands)
    """
    starts = bin_edges[:-1]
    if statistic == "energy":
        return np.add.reduceat(np.square(spectrum[..., : bin_edges[-1]]), starts, axis=-1)
    return np.maximum.reduceat(spectrum[..., : bin_edges[-1]], starts, axis=-1)


def _log_bin_edges(freqs: np.ndarray, n_bins: int, frequency_range) -> np.ndarray:
    """Edges (bin indices) of ``n_bins`` log-spaced bands over ``frequency_range``, each band
    holding at least one bin of ``freqs``."""
    f_min, f_max = frequency_range
    first = int(np.searchsorted(freqs, f_min))  # lowest bin at or above f_min
    stop = int(np.searchsorted(freqs, f_max, side="right"))  # one past the highest <= f_max
    if stop - first < n_bins:
        raise ValueError(
            f"n_bins={n_bins} bands need at least as many frequency bins, but "
            f"frequency_range ({f_min:g}, {f_max:g}) holds {max(stop - first, 0)} at a "
            f"resolution of {freqs[1]:g}; use fewer bands, a wider range or longer windows"
        )
    offsets = np.arange(n_bins + 1)
    log_edges = np.ceil(np.geomspace(first, stop, n_bins + 1) - 1e-9).astype(int)
    # Lift the low edges until each band holds a bin: edges - offsets must not decrease.
    edges = np.maximum.accumulate(log_edges - offsets) + offsets
    # The lifting pushes edges up; the upper ones are also capped so that the last ends at stop.
    return np.minimum(edges, stop - n_bins + offsets)
