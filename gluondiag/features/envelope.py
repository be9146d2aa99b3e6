"""Envelope demodulation around a resonance band, and the squared envelope spectrum."""

from __future__ import annotations

import numpy as np
from scipy import fft, signal
from sklearn.utils.validation import check_is_fitted

from ..mapped import read_rows
from ._base import BATCH_WINDOWS, WindowTransformer
from ..validation import check_band, check_positive_int, check_sampling_rate

ANTIALIAS_ORDER = 8  # scipy.signal.decimate's Chebyshev type I default
MAX_DECIMATION_STAGE = 13  # scipy.signal.decimate: "call decimate multiple times" above 13
DB_FLOOR = 1e-6  # envelope [m/s²] below which db=True reports the same level: far under any noise


class EnvelopeDemodulator(WindowTransformer):
    """Envelope of each channel in a resonance band, mean-free (by default) and decimated.

    Each channel is band-pass filtered around the resonance the bearing impacts excite
    (Butterworth, forward–backward so without phase shift), its Hilbert envelope is taken,
    the window's mean envelope removed (``mean_free``), and the result decimated by an integer
    factor after
    an anti-alias filter (that of ``scipy.signal.decimate``, zero phase). What remains follows the
    impact rate (BPFO, BPFI) rather than the kHz ringing.

    Parameters
    ----------
    band : (float, float)
        ``(f_lo, f_hi)`` [Hz] of the band-pass filter, ``0 < f_lo < f_hi < fs / 2``.
    fs : float
        Sampling rate of the windows [Hz].
    decimate : int, default=10
        Integer decimation factor (1 keeps the rate). Above 13, scipy advises decimating in
        stages; the output rate is ``fs / decimate``.
    order : int, default=4
        Butterworth prototype order (the band-pass has twice as many poles).
    mean_free : bool, default=True
        Remove each window's mean envelope, keeping its rhythm only. False keeps its level:
        where the impacts alias into broadband energy (100 Hz sampling) the level of each
        channel, not its rhythm, says which joints are faulty.
    db : bool, default=False
        Give the decimated envelope in decibels, ``20 log10`` of it re 1 m/s² (floored at
        ``DB_FLOOR``); needs ``mean_free=False``. Where the level carries the information it
        spans decades between healthy and faulty channels and bursts well above its typical
        value: its logarithm is a well-scaled input for a net trained at one learning rate.

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit`` (scikit-learn's ``X.shape[1]``).
    n_channels_in_ : int
        Channels seen in ``fit``.
    sos_ : ndarray of shape (order, 6)
        Second-order sections of the band-pass filter.
    antialias_ : list of (int, ndarray)
        The decimation stages: factor and anti-alias second-order sections of each.
    fs_out_ : float
        Sampling rate of the output [Hz].

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels), 3-D only; ``transform`` returns
    (n_windows, n_steps // decimate, n_channels) float32. The forward–backward filters need
    windows of more than ``3 * (2 * n_sections + 1)`` steps (27 for ``order=4``).

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.features import EnvelopeDemodulator
    >>> t = np.arange(10_000) / 10_000.0
    >>> am = (1 + np.cos(2 * np.pi * 50.0 * t)) * np.sin(2 * np.pi * 3_000.0 * t)
    >>> X = am[np.newaxis, :, np.newaxis]
    >>> demod = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=10_000.0).fit(X)
    >>> demod.transform(X).shape, demod.fs_out_
    ((1, 1000, 1), 1000.0)
    """

    def __init__(self, band, fs, *, decimate=10, order=4, mean_free=True, db=False):
        self.band = band
        self.fs = fs
        self.decimate = decimate
        self.order = order
        self.mean_free = mean_free
        self.db = db

    def fit(self, X, y=None):
        """Check the band against Nyquist, design the filter and check the window length.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Training windows (only their shape is used).
        y : None
            Ignored.

        Returns
        -------
        self : EnvelopeDemodulator
        """
        fs = check_sampling_rate(self.fs)
        sos = bandpass_sos(self.band, fs, self.order)
        factor = check_positive_int("decimate", self.decimate)
        if self.db and self.mean_free:
            raise ValueError("db=True needs mean_free=False: a mean-free envelope has no level "
                             "in decibels")
        X = self._validate_windows(X, reset=True)
        # sosfiltfilt pads by up to 3 * (2 * n_sections + 1) steps and needs more than that.
        n_sections = max(len(sos), ANTIALIAS_ORDER // 2 if factor > 1 else 0)
        shortest = max(3 * (2 * n_sections + 1) + 1, factor)
        if X.shape[1] < shortest:
            raise ValueError(
                f"windows of {X.shape[1]} steps are too short: the filters need at least "
                f"{shortest} steps"
            )
        self.sos_ = sos
        self.antialias_ = [(stage, antialias_sos(stage)) for stage in _decimation_stages(factor)]
        self.fs_out_ = fs / factor
        return self

    def transform(self, X):
        """Demodulate and decimate each channel.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Windows with the fit's steps and channels.

        Returns
        -------
        envelopes : ndarray of shape (n_windows, n_steps // decimate, n_channels), float32
            [m/s²], or [dB re 1 m/s²] with ``db``.
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        n_out = X.shape[1] // self.decimate
        envelopes = np.empty((X.shape[0], n_out, X.shape[2]), dtype=np.float32)
        for start in range(0, X.shape[0], BATCH_WINDOWS):
            batch = read_rows(X, slice(start, start + BATCH_WINDOWS))
            envelope = np.abs(signal.hilbert(signal.sosfiltfilt(self.sos_, batch, axis=1), axis=1))
            if self.mean_free:
                envelope -= envelope.mean(axis=1, keepdims=True)
            for stage, antialias in self.antialias_:
                envelope = signal.sosfiltfilt(antialias, envelope, axis=1)[:, ::stage]
            if self.db:
                envelope = 20.0 * np.log10(np.maximum(envelope, DB_FLOOR))
            envelopes[start : start + BATCH_WINDOWS] = envelope[:, :n_out]
        return envelopes


def antialias_sos(factor: int) -> np.ndarray:
    """The zero-phase anti-alias filter of ``scipy.signal.decimate`` (Chebyshev type I of
    order ``ANTIALIAS_ORDER``, 0.05 dB ripple, edge at 0.8 of the new Nyquist frequency), as
    second-order sections designed once instead of at every call."""
    return signal.cheby1(ANTIALIAS_ORDER, 0.05, 0.8 / factor, output="sos")


def _decimation_stages(factor: int) -> list[int]:
    """Stages whose product is ``factor``: each the largest divisor up to
    ``MAX_DECIMATION_STAGE`` of what remains (scipy advises stages above 13); a prime factor
    above it stays one stage."""
    stages, rest = [], factor
    while rest > 1:
        stage = next((f for f in range(min(rest, MAX_DECIMATION_STAGE), 1, -1) if rest % f == 0),
                     rest)
        stages.append(stage)
        rest //= stage
    return stages


def squared_envelope_spectrum(x, fs, band=None, *, order=4, window="hann", axis=-1):
    """Amplitude spectrum of the squared envelope, the classic bearing-diagnosis spectrum.

    Optionally band-pass filters ``x`` around a resonance, takes the squared magnitude of the
    analytic signal, removes its mean, applies ``window`` and returns the amplitude spectrum
    ``|rfft| / sum(window)``. Periodic impacts (a defect passing the balls) show as peaks at
    their rate and its harmonics.

    Parameters
    ----------
    x : array-like of shape (..., n_steps, ...)
        Signal(s), time along ``axis``.
    fs : float
        Sampling rate [Hz].
    band : (float, float) or None, default=None
        ``(f_lo, f_hi)`` [Hz] band-pass applied first (Butterworth, zero phase).
    order : int, default=4
        Butterworth prototype order of the band-pass.
    window : str or tuple, default="hann"
        Taper, as ``scipy.signal.get_window`` takes it ("boxcar" for none). Without one, a rate
        halfway between two frequency bins loses 36 % of its peak and can fall below its own
        harmonics; a Hann taper loses 15 %.
    axis : int, default=-1
        The time axis.

    Returns
    -------
    freqs : ndarray of shape (n_steps // 2 + 1,)
        Frequencies [Hz].
    ses : ndarray, ``x``'s shape with ``axis`` of length n_steps // 2 + 1
        Squared envelope spectrum [unit of x squared].

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.features import squared_envelope_spectrum
    >>> t = np.arange(10_000) / 10_000.0
    >>> am = (1 + 0.5 * np.cos(2 * np.pi * 30.0 * t)) * np.sin(2 * np.pi * 2_000.0 * t)
    >>> freqs, ses = squared_envelope_spectrum(am, fs=10_000.0)
    >>> float(freqs[np.argmax(ses)])
    30.0
    """
    fs = check_sampling_rate(fs)
    x = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    if x.ndim == 0 or x.shape[-1] < 2 or not np.all(np.isfinite(x)):
        raise ValueError(
            f"x must be a finite signal of at least 2 steps along axis {axis}, got shape {x.shape}"
        )
    if band is not None:
        sos = bandpass_sos(band, fs, order)
        x = signal.sosfiltfilt(sos, x, axis=-1)
    squared = np.abs(signal.hilbert(x, axis=-1)) ** 2
    squared -= squared.mean(axis=-1, keepdims=True)
    taper = signal.get_window(window, x.shape[-1], fftbins=True)
    ses = np.abs(fft.rfft(squared * taper, axis=-1)) / taper.sum()
    return fft.rfftfreq(x.shape[-1], 1 / fs), np.moveaxis(ses, -1, axis)


def bandpass_sos(band, fs: float, order) -> np.ndarray:
    """Butterworth band-pass of prototype ``order`` for ``band`` [Hz], as second-order sections;
    ``ValueError`` for a band outside (0, fs / 2) or an order that is not a positive integer."""
    band = check_band(band, fs)
    order = check_positive_int("order", order)
    return signal.butter(order, band, btype="bandpass", fs=fs, output="sos")
