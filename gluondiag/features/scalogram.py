"""CWT scalogram images of one channel of each window."""

from __future__ import annotations

from numbers import Integral

import numpy as np
import pywt
from sklearn.utils.validation import check_is_fitted

from ._base import WindowTransformer
from ._fft_cwt import FilterBank
from ._resize import BandedResampler, resize_matrix
from ..validation import check_band, check_positive_int, check_sampling_rate

# Without scales or a band: from Nyquist down five octaves, in cycles per sample
# (156 Hz … 5 kHz at 10 kHz sampling, which holds the structural resonances).
DEFAULT_BAND_CYCLES_PER_SAMPLE = (1 / 64, 1 / 2)
# Windows per batch are chosen so that one batch's spectra hold about this many values.
BATCH_VALUES = 2**21
NORMALIZE_OPTIONS = ("per_image", "global")


class CWTScalogram(WindowTransformer):
    """Scalogram images: the modulus of the continuous wavelet transform of one channel, resized and scaled.

    For each window, one channel goes through the CWT (computed as one FFT filter bank over
    the batch, equal to ``pywt.cwt``), its magnitude is resized to ``image_size`` (area
    averaging when shrinking, linear interpolation when enlarging) and scaled to [0, 1];
    optionally a matplotlib colormap turns it into RGB (the paper used 140×140×3).

    Parameters
    ----------
    wavelet : str, default="morl"
        A continuous wavelet known to PyWavelets (``pywt.wavelist(kind="continuous")``);
        complex ones (e.g. "cmor1.5-1.0") give the modulus of complex coefficients.
    scales : array-like of shape (n_scales,) or None, default=None
        Explicit positive scales [samples]. Excludes ``frequency_band``.
    n_scales : int, default=64
        Number of geometrically spaced scales when ``scales`` is None.
    frequency_band : (float, float) or None, default=None
        ``(f_lo, f_hi)`` [Hz] the scales cover (needs ``fs``; ``f_hi`` up to Nyquist). Without
        it and without ``scales``: normalised frequencies 1/64 … 1/2 cycles per sample.
    fs : float or None, default=None
        Sampling rate [Hz]; needed by ``frequency_band``, and gives ``frequencies_`` in Hz.
    image_size : (int, int), default=(140, 140)
        ``(height, width)``: rows follow ``scales_`` (row 0 = highest frequency when the
        scales come from a band), columns follow time.
    channel : int, default=0
        The channel imaged.
    rgb : bool, default=False
        Whether to map the image through ``colormap`` to three channels.
    colormap : str, default="jet"
        A matplotlib colormap name, used when ``rgb``.
    normalize : {"per_image", "global"}, default="per_image"
        "per_image": each image min–max scaled to [0, 1]. "global": divided by the largest
        value of the training images (``image_max_``) and clipped to [0, 1], which keeps
        amplitude differences between windows.

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit`` (scikit-learn's ``X.shape[1]``).
    n_channels_in_ : int
        Channels seen in ``fit``.
    scales_ : ndarray of shape (n_scales,)
        The scales used [samples].
    frequencies_ : ndarray of shape (n_scales,)
        Centre frequency of each scale: Hz with ``fs``, else cycles per sample.
    image_max_ : float
        With ``normalize="global"``: the largest resized ``|CWT|`` value over the training windows.

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels); a 2-D (n_windows, n_steps) array is read as
    one channel. ``transform`` returns (n_windows, 1, height, width), or
    (n_windows, 3, height, width) with ``rgb``, float32 in [0, 1]. Windows are processed in
    batches, so memory beyond the output stays bounded.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.features import CWTScalogram
    >>> t = np.arange(1000) / 10_000.0
    >>> X = np.sin(2 * np.pi * 1_000.0 * t)[np.newaxis, :, np.newaxis]
    >>> cwt = CWTScalogram(frequency_band=(100.0, 5_000.0), fs=10_000.0, rgb=True).fit(X)
    >>> images = cwt.transform(X)
    >>> images.shape, images.dtype
    ((1, 3, 140, 140), dtype('float32'))
    """

    _accepts_2d = True

    def __init__(
        self,
        *,
        wavelet="morl",
        scales=None,
        n_scales=64,
        frequency_band=None,
        fs=None,
        image_size=(140, 140),
        channel=0,
        rgb=False,
        colormap="jet",
        normalize="per_image",
    ):
        self.wavelet = wavelet
        self.scales = scales
        self.n_scales = n_scales
        self.frequency_band = frequency_band
        self.fs = fs
        self.image_size = image_size
        self.channel = channel
        self.rgb = rgb
        self.colormap = colormap
        self.normalize = normalize

    def fit(self, X, y=None):
        """Check the parameters and build the filter bank and resize matrices for the windows.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Training windows (only their shape is used, and with ``normalize="global"`` their
            largest ``|CWT|`` value).
        y : None
            Ignored.

        Returns
        -------
        self : CWTScalogram
        """
        wavelet = _continuous_wavelet(self.wavelet)
        height, width = _check_image_size(self.image_size)
        if self.normalize not in NORMALIZE_OPTIONS:
            raise ValueError(
                f"normalize must be one of {NORMALIZE_OPTIONS}, got {self.normalize!r}"
            )
        X = self._validate_windows(X, reset=True)
        channel = check_positive_int("channel", self.channel, minimum=0)
        if channel >= self.n_channels_in_:
            raise ValueError(f"channel={channel}, but X has {self.n_channels_in_} channel(s)")
        self.scales_ = self._scales(wavelet)
        unit = 1.0 if self.fs is None else check_sampling_rate(self.fs)
        self.frequencies_ = np.atleast_1d(pywt.scale2frequency(wavelet, self.scales_)) * unit
        self._bank = FilterBank(wavelet, self.scales_, X.shape[1])
        self._rows = resize_matrix(self.scales_.size, height)
        self._columns = BandedResampler(X.shape[1], width)
        self._lut = _colormap_table(self.colormap) if self.rgb else None
        if self.normalize == "global":
            self.image_max_ = max(float(batch.max()) for batch in self._resized_batches(X))
        return self

    def transform(self, X):
        """Turn each window's channel into a scalogram image.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Windows with the fit's steps and channels.

        Returns
        -------
        images : ndarray of shape (n_windows, 1 or 3, height, width), float32 in [0, 1]
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        height, width = self._rows.shape[0], self._columns.n_out
        images = np.empty((len(X), 1 if self._lut is None else 3, height, width), np.float32)
        start = 0
        for batch in self._resized_batches(X):
            self._colour(self._scaled(batch), out=images[start : start + len(batch)])
            start += len(batch)
        return images

    def _scales(self, wavelet) -> np.ndarray:
        if self.scales is not None:
            if self.frequency_band is not None:
                raise ValueError("give scales or frequency_band, not both")
            scales = np.asarray(self.scales, dtype=float)
            positive = np.all(np.isfinite(scales) & (scales > 0))
            if scales.ndim != 1 or scales.size == 0 or not positive:
                raise ValueError(
                    f"scales must be a non-empty 1-D array of positive values, got {self.scales!r}"
                )
            return scales
        if self.frequency_band is None:
            f_lo, f_hi = DEFAULT_BAND_CYCLES_PER_SAMPLE
        else:
            if self.fs is None:
                raise ValueError("frequency_band is in Hz and needs the sampling rate fs")
            fs = check_sampling_rate(self.fs)
            band = check_band(self.frequency_band, fs, "frequency_band", allow_nyquist=True)
            f_lo, f_hi = (f / fs for f in band)
        n_scales = check_positive_int("n_scales", self.n_scales)
        return np.atleast_1d(pywt.frequency2scale(wavelet, np.geomspace(f_hi, f_lo, n_scales)))

    def _resized_batches(self, X: np.ndarray):
        """Yield the resized ``|CWT|`` of the imaged channel, (batch, height, width) float32."""
        batch_size = max(1, BATCH_VALUES // self._bank.spectra.size)
        for start in range(0, len(X), batch_size):
            signals = X[start : start + batch_size, :, self.channel].astype(np.float32)
            magnitude = self._bank.magnitude(signals)  # (batch, n_scales, n_steps)
            yield np.matmul(self._rows, self._columns(magnitude))

    def _scaled(self, images: np.ndarray) -> np.ndarray:
        if self.normalize == "global":
            # An all-zero training set has image_max_ 0: its images stay zero, not NaN.
            return np.clip(images / np.float32(self.image_max_ or 1.0), 0.0, 1.0)
        low = images.min(axis=(1, 2), keepdims=True)
        span = images.max(axis=(1, 2), keepdims=True) - low
        return np.divide(images - low, span, out=np.zeros_like(images), where=span > 0)

    def _colour(self, images: np.ndarray, out: np.ndarray) -> None:
        """Write (batch, H, W) images in [0, 1] to ``out``, (batch, 1 or 3, H, W): gray or RGB."""
        if self._lut is None:
            out[:, 0] = images
            return
        # As matplotlib does: value v picks entry floor(v * N); "clip" sends v = 1 to the last.
        index = (images * self._lut.shape[1]).astype(np.intp)
        for colour, table in enumerate(self._lut):
            np.take(table, index, out=out[:, colour], mode="clip")


def _continuous_wavelet(name) -> pywt.ContinuousWavelet:
    try:
        return pywt.ContinuousWavelet(name)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"wavelet must name a continuous wavelet, got {name!r}: {exc}") from exc


def _check_image_size(image_size) -> tuple[int, int]:
    valid = (
        isinstance(image_size, (tuple, list))
        and len(image_size) == 2
        and all(isinstance(n, Integral) and not isinstance(n, bool) and n > 0 for n in image_size)
    )
    if not valid:
        raise ValueError(
            f"image_size must be a pair of positive ints (height, width), got {image_size!r}"
        )
    return int(image_size[0]), int(image_size[1])


def _colormap_table(name) -> np.ndarray:
    """The colormap's colours as a (3, N) float32 table."""
    # Imported here, not at module level: matplotlib is slow to import and only RGB needs it.
    import matplotlib

    try:
        cmap = matplotlib.colormaps[name]
    except (KeyError, ValueError, TypeError) as exc:
        raise ValueError(f"colormap must be a matplotlib colormap name, got {name!r}") from exc
    return cmap(np.arange(cmap.N))[:, :3].T.astype(np.float32)
