"""Band power, shaft angle, angle domain, order spectrum and order bands: the order analysis
of any shaft's windows (:mod:`gluondiag.orders`)."""

from __future__ import annotations

import functools

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft, ndimage, sparse
from threadpoolctl import ThreadpoolController

from ..validation import check_band

LEVEL_FLOOR = 1e-30
"""Power floor of log levels, so that a silent channel stays finite."""
IMPACT_FACTOR = 4.0
"""A frame this many times louder than its running median is an impact."""
IMPACT_MEDIAN_FRAMES = 51
"""Frames of that running median (51 ms at a 1 ms hop)."""


def shaft_band_power(X, fs: float, band, frame: int, hop: int, vibration, angles, gear_ratio):
    """Windows to what an order analysis reads: the short-time band power of the vibration
    channels (:func:`band_power`) and each shaft's angle at the frames' centres
    (:func:`motor_revolutions`).

    Parameters
    ----------
    X : array-like of shape (n_windows, n_steps, n_channels)
    fs, band, frame, hop
        As :func:`band_power`.
    vibration, angles : sequence of int
        The channels of the vibration sensors, and of each shaft's angle [rad].
    gear_ratio : array-like of shape (len(angles),)
        Shaft turns per turn of each angle.

    Returns
    -------
    power : ndarray of float32, shape (n_windows, n_frames, len(vibration), n_bins)
    revolutions : ndarray of shape (n_windows, n_frames, len(angles))

    Examples
    --------
    >>> t = np.arange(4_000) / 10_000.0
    >>> X = np.stack([np.sin(2 * np.pi * 2_500.0 * t), 2 * np.pi * 10.0 * t], axis=1)[None]
    >>> power, revolutions = shaft_band_power(X, 10_000.0, (2_000.0, 3_000.0), 64, 10, [0], [1],
    ...                                       [1.0])
    >>> power.shape, round(float(revolutions[0, -1, 0] - revolutions[0, 0, 0]), 2)
    ((1, 394, 1, 7), 3.93)
    """
    X = np.asarray(X)
    power, centres, _ = band_power(X[:, :, list(vibration)], fs, band, frame, hop)
    return power, motor_revolutions(X[:, centres[:, None], list(angles)], gear_ratio)


def shaft_motion(revolutions, fs: float, hop: int, min_speed: float = 0.0):
    """The one rule for where a shaft turns: its speed [rev/s] at each frame (``hop`` samples
    apart at ``fs``), the frames where it turns faster than ``min_speed`` (those an order
    spectrum reads) and the revolutions it turned over them.

    Examples
    --------
    >>> speed, moving, turned = shaft_motion(np.r_[np.zeros(5), np.arange(1, 11) / 100.0],
    ...                                      1_000.0, 10)
    >>> round(float(speed[-1]), 6), int(moving.sum()), round(turned, 2)
    (1.0, 11, 0.1)
    """
    revolutions = np.asarray(revolutions, dtype=np.float64)
    speed = np.gradient(revolutions) * fs / hop
    moving = speed > min_speed
    turned = float(np.ptp(revolutions[moving])) if moving.any() else 0.0
    return speed, moving, turned


def banded_order_spectrum(envelope, samples_per_rev: int, width: float,
                          highest: float | None = None):
    """:func:`order_spectrum` of angle-domain envelopes read in bands of ``width`` orders
    (:func:`order_bands`): (band centres, bands, spectral bins per band)."""
    orders, spectrum = order_spectrum(envelope, samples_per_rev)
    return order_bands(orders, spectrum, width, highest)


def band_power(x, fs: float, band, frame: int = 64, hop: int = 10):
    """Short-time power of each channel in the frequency bins of ``band``.

    Hann-windowed frames of ``frame`` samples every ``hop`` samples, transformed by the real DFT
    rows of the bins inside ``band`` only (one float32 matrix product).

    Parameters
    ----------
    x : array-like of shape (n_windows, n_steps, n_channels)
    fs : float
        Sampling rate [Hz].
    band : (float, float)
        ``(f_lo, f_hi)`` [Hz], below the Nyquist frequency.
    frame, hop : int
        Frame length and frame-to-frame step [samples].

    Returns
    -------
    power : ndarray of float32, shape (n_windows, n_frames, n_channels, n_bins)
        Power of each bin [unit of x squared, summed over the frame's Hann taper].
    frame_centres : ndarray of int, shape (n_frames,)
        Sample index at the centre of each frame.
    frequencies : ndarray of shape (n_bins,)
        The bins' frequencies [Hz].

    Examples
    --------
    >>> t = np.arange(2_000) / 10_000.0
    >>> x = np.sin(2 * np.pi * 2_500.0 * t)[None, :, None]
    >>> power, centres, freqs = band_power(x, 10_000.0, (2_000.0, 3_000.0))
    >>> float(freqs[np.argmax(power[0].mean(axis=(0, 1)))])
    2500.0
    """
    x = np.asarray(x, dtype=np.float32)
    if x.ndim != 3 or x.shape[1] < frame:
        raise ValueError(f"x must be (n_windows, n_steps >= {frame}, n_channels), got {x.shape}")
    frequencies, basis = _band_basis(fs, band, frame)
    frames = sliding_window_view(x.transpose(0, 2, 1), frame, axis=2)[:, :, ::hop]
    n, n_channels, n_frames = frames.shape[:3]
    n_bins = frequencies.size
    power = np.empty((n, n_channels * n_frames, n_bins), dtype=np.float32)
    # A product per window on one BLAS thread: a window's bits then depend neither on the
    # windows beside it in the batch nor on the threads (OpenBLAS splits a product by them).
    with _blas().limit(limits=1, user_api="blas"):
        for k in range(n):
            products = frames[k].reshape(-1, frame) @ basis
            np.square(products, out=products)
            np.add(products[:, :n_bins], products[:, n_bins:], out=power[k])
    power = power.reshape(n, n_channels, n_frames, n_bins).transpose(0, 2, 1, 3)
    return power, np.arange(n_frames) * hop + frame // 2, frequencies


@functools.cache
def _blas() -> ThreadpoolController:
    """numpy's BLAS, found once (finding it walks the loaded libraries: ms after scipy)."""
    return ThreadpoolController()


def band_frequencies(fs: float, band, frame: int) -> np.ndarray:
    """The frequencies [Hz] of the bins :func:`band_power` gives for ``band``.

    Examples
    --------
    >>> band_frequencies(10_000.0, (2_000.0, 3_000.0), 64).round(1).tolist()[:2]
    [2031.2, 2187.5]
    """
    return _band_basis(fs, band, frame)[0]


def _band_basis(fs: float, band, frame: int):
    """Frequencies of the DFT bins of a ``frame``-sample frame inside ``band``, and the
    Hann-tapered cosine and sine rows of those bins, (frame, 2 * n_bins) float32."""
    f_lo, f_hi = check_band(band, fs)
    frequencies = np.fft.rfftfreq(frame, 1.0 / fs)
    bins = np.flatnonzero((frequencies >= f_lo) & (frequencies <= f_hi))
    if bins.size == 0:
        raise ValueError(f"band ({f_lo:g}, {f_hi:g}) Hz holds no frequency bin of "
                         f"{frame}-sample frames at {fs:g} Hz ({fs / frame:g} Hz apart)")
    taper = np.hanning(frame + 1)[:-1]
    phase = 2.0 * np.pi * np.outer(np.arange(frame), bins) / frame
    basis = np.hstack([np.cos(phase), np.sin(phase)]) * taper[:, None]
    return frequencies[bins], basis.astype(np.float32)


def motor_revolutions(q, gear_ratio) -> np.ndarray:
    """Angle each motor shaft has turned through since the first sample [rev].

    ``gear_ratio`` × the cumulative absolute change of the joint angle, over 2π: it grows
    whichever way the shaft turns, as the ball passes do.

    Parameters
    ----------
    q : array-like of shape (..., n_steps, n_joints)
        Joint angles [rad].
    gear_ratio : array-like of shape (n_joints,)
        Motor turns per joint turn.

    Returns
    -------
    ndarray of float64, shape of ``q``

    Examples
    --------
    >>> q = np.array([[0.0], [np.pi], [0.0]])   # half a turn out and back, gear ratio 2
    >>> motor_revolutions(q, [2.0])[:, 0].tolist()
    [0.0, 1.0, 2.0]
    """
    q = np.asarray(q, dtype=np.float64)
    steps = np.abs(np.diff(q, axis=-2))
    turned = np.concatenate([np.zeros_like(q[..., :1, :]), np.cumsum(steps, axis=-2)], axis=-2)
    return turned * np.asarray(gear_ratio, dtype=np.float64) / (2.0 * np.pi)


def angle_domain(power, revolutions, moving, samples_per_rev: int) -> np.ndarray:
    """Frames averaged into equal steps of shaft angle, over the frames where the shaft turns.

    Parameters
    ----------
    power : array-like of shape (n_frames, n_columns)
        Frame values (e.g. sub-band powers) in time order.
    revolutions : array-like of shape (n_frames,)
        The shaft angle [rev] at each frame (non-decreasing, see :func:`motor_revolutions`).
    moving : array-like of bool, shape (n_frames,)
        Frames to use: those where the shaft turns.
    samples_per_rev : int
        Angle bins per revolution.

    Returns
    -------
    ndarray of shape (n_bins, n_columns)
        Bin k averages the moving frames whose angle, counted from the first moving frame, lies
        in [k, k + 1) / ``samples_per_rev``; empty bins (a shaft turning faster than the frames
        follow) are interpolated from their neighbours. Empty (0 bins) if no frame moves.

    Examples
    --------
    >>> revs = np.array([0.0, 0.1, 0.5, 0.6, 0.6, 1.0])
    >>> values = np.array([[1.0], [3.0], [5.0], [7.0], [9.0], [11.0]])
    >>> angle_domain(values, revs, revs < 0.9, 2)[:, 0].tolist()
    [2.0, 7.0]
    """
    power = np.asarray(power)
    if not np.issubdtype(power.dtype, np.floating):
        power = power.astype(np.float64)
    used = np.flatnonzero(moving)
    if used.size == 0:
        return np.empty((0, power.shape[1]))
    angle = np.asarray(revolutions, dtype=np.float64)[used]
    index = np.floor((angle - angle[0]) * samples_per_rev).astype(np.intp)
    if np.any(np.diff(index) < 0):
        raise ValueError("revolutions must not decrease (the angle turned through, see "
                         "motor_revolutions)")
    n_bins = int(index[-1]) + 1
    counts = np.bincount(index, minlength=n_bins)
    # Bin means as one sparse product (bins x frames, weight 1/count): far faster than a
    # reduceat over the rows of a wide array.
    weights = (1.0 / counts[index]).astype(power.dtype)
    rows = np.concatenate([[0], np.cumsum(counts)])  # the frames come in bin order
    averaging = sparse.csr_matrix((weights, used, rows), shape=(n_bins, len(power)))
    binned = np.asarray(averaging @ power, dtype=np.float64)
    filled = np.flatnonzero(counts)
    if filled.size < n_bins:
        empty = np.flatnonzero(counts == 0)
        right = np.searchsorted(filled, empty)
        low, high = filled[right - 1], filled[right]
        weight = ((empty - low) / (high - low))[:, None]
        binned[empty] = (1.0 - weight) * binned[low] + weight * binned[high]
    return binned


def order_spectrum(envelope, samples_per_rev: int):
    """Power spectral density over orders of angle-domain envelopes (mean removed, Hann taper).

    The tapered envelope is zero-padded to the next length with small prime factors (a length
    with a large prime factor would make the FFT several times slower). Scaled as a density
    (by the taper's energy and the rate), its level does not depend on the envelope's length.

    Parameters
    ----------
    envelope : array-like of shape (n_bins, n_columns)
        Angle-domain values, ``samples_per_rev`` per revolution.
    samples_per_rev : int

    Returns
    -------
    orders : ndarray of shape (n_fft // 2 + 1,)
        Events per revolution of each spectral bin (``samples_per_rev`` / n_fft apart, n_fft
        the padded length).
    spectrum : ndarray of shape (n_fft // 2 + 1, n_columns)
        [unit of the envelope squared per order]

    Examples
    --------
    >>> envelope = np.cos(2 * np.pi * 3.5 * np.arange(640) / 32)[:, None]  # 20 revolutions
    >>> orders, spectrum = order_spectrum(envelope, 32)
    >>> float(orders[np.argmax(spectrum[:, 0])])
    3.5
    """
    envelope = np.asarray(envelope, dtype=np.float64)
    centred = envelope - envelope.mean(axis=0)
    n_fft = fft.next_fast_len(len(envelope), real=True)
    taper = np.hanning(len(envelope))
    transform = fft.rfft(centred * taper[:, None], n=n_fft, axis=0)
    spectrum = (transform.real ** 2 + transform.imag ** 2) / (samples_per_rev * np.sum(taper**2))
    return np.fft.rfftfreq(n_fft, 1.0 / samples_per_rev), spectrum


def order_bands(orders, spectrum, width: float, highest: float | None = None):
    """The spectrum averaged over bands of ``width`` orders (band k: [k, k + 1) × ``width``).

    Parameters
    ----------
    orders : ndarray of shape (n_orders,)
        Equally spaced, from 0 (see :func:`order_spectrum`).
    spectrum : ndarray of shape (n_orders, n_columns)
    width : float
        Band width [orders].
    highest : float, optional
        Highest order needed (the bands above it are left out); default: all.

    Returns
    -------
    centres : ndarray of shape (n_bands,)
        Each band's centre [orders].
    bands : ndarray of shape (n_bands, n_columns)
        Mean of the bins in each band; a band that holds no bin (the resolution is coarser
        than ``width``) is interpolated from its neighbours.
    bins_per_band : float
        How many bins of the spectrum a band averages (``width`` / resolution, at least 1).

    Examples
    --------
    >>> orders = np.arange(41) * 0.05                # 20 revolutions: bins 0.05 apart
    >>> centres, bands, m = order_bands(orders, np.ones((41, 1)), 0.2)
    >>> centres[:3].round(2).tolist(), bands[:3, 0].tolist(), m
    ([0.1, 0.3, 0.5], [1.0, 1.0, 1.0], 4.0)
    """
    resolution = orders[1] - orders[0]
    top = orders[-1] if highest is None else min(highest, orders[-1])
    n_bands = int(np.floor(top / width)) + 1
    index = np.floor(orders / width + 1e-9).astype(np.intp)
    keep = index < n_bands
    index, values = index[keep], np.asarray(spectrum)[keep]
    counts = np.bincount(index, minlength=n_bands)
    starts = np.flatnonzero(np.r_[True, np.diff(index) > 0])
    filled = index[starts]
    bands = np.empty((n_bands, values.shape[1]))
    bands[filled] = np.add.reduceat(values, starts, axis=0) / counts[filled][:, None]
    centres = (np.arange(n_bands) + 0.5) * width
    if filled.size < n_bands:
        bands = _interpolated(centres, centres[filled], bands[filled])
    return centres, bands, float(max(width / resolution, 1.0))


def impact_frames(power, factor: float = IMPACT_FACTOR,
                  median_frames: int = IMPACT_MEDIAN_FRAMES) -> np.ndarray:
    """Frames where a channel's power stands ``factor`` times above its running median over
    ``median_frames`` frames (an impact: the median follows the background, which changes
    with the shaft's speed, and passes over the short impacts).

    Against the window's median instead, a healthy channel's background in its fast moves
    counts as impacts, and a healthy joint beside it loses those frames.

    Parameters
    ----------
    power : array-like of shape (n_frames, n_channels)
        Band power of each frame (e.g. :func:`band_power` summed over its bins).
    factor : float
    median_frames : int

    Returns
    -------
    ndarray of bool, shape (n_frames, n_channels)

    Examples
    --------
    >>> power = np.ones((100, 1)); power[[20, 60]] = 10.0
    >>> np.flatnonzero(impact_frames(power)[:, 0]).tolist()
    [20, 60]
    """
    power = np.asarray(power, dtype=np.float64)
    local = [ndimage.median_filter(column, size=median_frames, mode="nearest")
             for column in power.T]   # column by column: a (k, 1) filter is far slower
    return power > factor * np.column_stack(local) if local else np.zeros(power.shape, bool)


def _interpolated(x, known, values) -> np.ndarray:
    """``np.interp(x, known, values[:, k])`` of every column k at once (the same operations,
    the same bits): the rows ``values`` at the increasing positions ``known``, linearly
    interpolated at ``x``, the end rows held beyond them."""
    x, known = np.asarray(x, dtype=np.float64), np.asarray(known, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if len(known) == 1:
        return np.repeat(values, len(x), axis=0)
    left = np.clip(np.searchsorted(known, x, side="right") - 1, 0, len(known) - 2)
    slope = (values[left + 1] - values[left]) / (known[left + 1] - known[left])[:, None]
    result = slope * (x - known[left])[:, None] + values[left]
    result[x <= known[0]] = values[0]
    result[x >= known[-1]] = values[-1]
    return result
