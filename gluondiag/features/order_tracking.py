"""Computed order tracking: each joint's impact envelope resampled in its motor shaft's angle.

A bearing defect strikes once per ball pass, a fixed number of times per motor revolution
(BPFO = 3.58, BPFI = 5.42 for the 6205-2RS; a ball defect 2 × BSF = 4.71, in a share of the
spins), however the joint's speed varies; a robot joint never turns at constant speed, so in
time the impact rate sweeps and its envelope-spectrum lines smear. Resampled in the shaft
angle (gear ratio × joint angle, from the encoders) the impacts are periodic again, and their
lines stand at fixed *orders* (events per revolution).

The functional core, usable without ``fit``:

- :func:`band_power`: short-time power of each channel in each frequency bin of the resonance
  band, the squared envelope of each sub-band (frames of ``frame`` samples every ``hop``).
- :func:`motor_revolutions`: the angle each motor shaft has turned through [rev], counting both
  directions (a ball passes whichever way the shaft turns).
- :func:`angle_domain`: frames averaged into bins of 1/``samples_per_rev`` revolution, using only
  the frames where the shaft turns.
- :func:`order_spectrum`, :func:`order_bands` and :func:`line_levels`: the power spectral
  density over orders, averaged into bands of a fixed width in orders, and the level of each
  bearing order (its largest band within a tolerance) against the local floor (the median of
  the bands around it).
- :func:`line_excess`: a line's level over its floor in units of the floor's own spread, which
  a healthy shaft gives the same distribution however far it turned.
- :func:`impact_frames`: the frames where a channel's band power stands far above its running
  median (an impact).

Why a neighbour's impacts are taken out of a joint's channel: a defect's impacts travel along
the arm and reach the neighbouring housings' sensors too, weaker. Not periodic in this joint's
shaft angle, they raise its envelope's floor and bury a smaller defect of its own (the hard
case of a multi-joint fault). Fitted on windows with their fault codes,
:class:`OrderTrackingFeatures` measures how loud each joint's impacts are at each sensor (the
median power ratio of the impact frames of the single-fault windows) and sets, for each pair of
neighbours, the ratio between what either joint's impacts give; a frame of joint j's channel is
then left out of j's own envelope where neighbour k's channel holds an impact and j's channel is
quieter, against k's, than j's own impacts would make it.

Why bands of a fixed width: the order resolution of a window is one over the revolutions its
shaft turned. Read in bins of that resolution, the largest of the bins within a line's slip
tolerance is the largest of more noise bins the further the shaft turned, so a healthy line
rose with the revolutions (by about 3 dB from 10 to 80 revolutions) and a model learned on one
program raised false alarms on a faster one. Averaged over bands of a fixed width, a line is
read in the same number of bands whatever the revolutions, and its noise shrinks as more bins
are averaged; :func:`line_excess` scales it by that, so the healthy statistic keeps its
distribution and a defect's grows with the square root of the revolutions (the evidence).


:class:`OrderTrackingFeatures` turns windows of accelerometers and joint angles into per-joint
features: line excesses of the bearing orders (:func:`bearing_orders`) in the joint's own
channel, sub-band by sub-band and for the whole band, in its neighbours' channels, how the line
power spreads over the sub-bands (which carries the direction of the defect force: the
housing's modes answer a force along the sensor axis and one across it differently), the
revolutions the shaft turned and its speed, and the absolute line levels (which grow with the
defect width).
"""

from __future__ import annotations

import numpy as np
from joblib import Parallel, delayed
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft, ndimage, sparse
from sklearn.utils.validation import check_is_fitted

from .. import channels as layouts
from ..bearing import BEARING_6205_2RS, RESONANCE_BAND_HZ, BallBearing
from ..labels import BALL, INNER_RACE, OUTER_RACE
from ..mapped import read_rows
from ..progress import progress_bar
from ._base import WindowTransformer
from ..validation import check_band, check_positive_int, check_sampling_rate

LINE_TOLERANCE = 0.02
"""Relative half-width of a line's search: slip jitters the ball passes by 1-2 % of their order."""
LINE_BANDWIDTH_ORDERS = 0.1
"""Width [orders] of the bands an order spectrum is read in: as wide as a slipping line."""
FLOOR_HALFWIDTH_ORDERS = 1.0
"""Half-width [orders] of the neighbourhood whose median is a line's floor."""
BATCH_WINDOWS = 8  # windows whose short-time power is held at a time (~4.5 MB each at 10 kHz)
FLOOR_BINS = 2.1  # a line's floor needs bins up to ~2 resolutions away: revolutions >= 2.1/half
LEVEL_FLOOR = 1e-30  # power floor of log levels, so that a silent channel stays finite
IMPACT_FACTOR = 4.0  # a frame this many times louder than its running median: an impact
IMPACT_MEDIAN_FRAMES = 51  # frames of that running median (51 ms at the default 1 ms hop)
COUPLING_WINDOWS = 200  # single-fault training windows that measure how impacts travel
MIN_IMPACT_FRAMES = 20  # impact frames of a window's faulty joint that measure its coupling
PAIR_HALFWIDTH = 0.5  # orders: half-width of the regions a ball defect's pair spectrum is read in
PAIR_HARMONICS = 3   # multiples of 2 x BSF whose pair-spectrum contrast is averaged
LINE_FAMILIES = {"bpfo": ("bpfo", "2bpfo", "3bpfo"),
                 "bpfi": ("bpfi", "2bpfi", "bpfi-1x", "bpfi+1x"),
                 "bsf": ("2bsf", "2bsf-ftf", "2bsf+ftf", "bsf")}
"""Orders whose line power makes each family's sub-band shares and absolute level."""
FAMILY_LOCATIONS = {"bpfo": OUTER_RACE, "bpfi": INNER_RACE, "bsf": BALL}
"""The defect location (``gluondiag.labels``) whose lines each family holds."""


def bearing_orders(bearing: BallBearing = BEARING_6205_2RS) -> dict[str, float]:
    """The orders [events per shaft revolution] where a defect of ``bearing`` shows.

    Outer race: BPFO and two harmonics. Inner race: BPFI, its second harmonic and its sidebands
    at ±1 shaft order (the defect turns through the load zone once per revolution). Ball: two
    contacts per spin (2 × BSF), its sidebands at ± the cage order FTF (the cage carries the
    ball through the load zone) and BSF itself (the two races' contacts differ in force).
    Shaft orders 1 and 2 (the inner-race modulation itself).

    Examples
    --------
    >>> {name: round(float(order), 3) for name, order in bearing_orders().items()}  # doctest: +NORMALIZE_WHITESPACE
    {'bpfo': 3.585, '2bpfo': 7.17, '3bpfo': 10.754, 'bpfi': 5.415, '2bpfi': 10.83,
     'bpfi-1x': 4.415, 'bpfi+1x': 6.415, '2bsf': 4.713, '2bsf-ftf': 4.315, '2bsf+ftf': 5.112,
     'bsf': 2.357, '1x': 1.0, '2x': 2.0}
    """
    outer, inner, ball = bearing.bpfo_ratio, bearing.bpfi_ratio, 2 * bearing.bsf_ratio
    return {"bpfo": outer, "2bpfo": 2 * outer, "3bpfo": 3 * outer, "bpfi": inner,
            "2bpfi": 2 * inner, "bpfi-1x": inner - 1.0, "bpfi+1x": inner + 1.0, "2bsf": ball,
            "2bsf-ftf": ball - bearing.ftf_ratio, "2bsf+ftf": ball + bearing.ftf_ratio,
            "bsf": bearing.bsf_ratio, "1x": 1.0, "2x": 2.0}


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
    products = frames.reshape(-1, frame) @ basis
    n_bins = frequencies.size
    np.square(products, out=products)
    power = products[:, :n_bins] + products[:, n_bins:]
    n, n_channels, n_frames = frames.shape[:3]
    power = power.reshape(n, n_channels, n_frames, n_bins).transpose(0, 2, 1, 3)
    return power, np.arange(n_frames) * hop + frame // 2, frequencies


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
    averaging = sparse.csr_matrix((weights, (index, used)), shape=(n_bins, len(power)))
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


def line_excess(peak, floor, bins_per_band: float) -> np.ndarray:
    """A line's level over its floor in units of the noise of one band: (peak / floor - 1)
    × sqrt(bins averaged per band). A band of m periodogram bins of noise spreads as about
    1 / sqrt(m) of its level, so a healthy line gives the same excess whatever the revolutions
    the spectrum spans, while a defect's grows with their square root."""
    return (np.asarray(peak) / np.maximum(floor, LEVEL_FLOOR) - 1.0) * np.sqrt(bins_per_band)


def pair_contrast(orders, spectrum, pair_order: float, halfwidth: float = PAIR_HALFWIDTH,
                  harmonics: int = PAIR_HARMONICS) -> np.ndarray:
    """How much higher a spectrum stands around the multiples of ``pair_order`` than halfway
    between them: the broad trace of impacts that come in pairs, each pair at a random time.

    A ball defect meets the outer and the inner race once each per spin revolution, 1 / (2 ×
    BSF) of a shaft revolution apart, but only in the spins whose axis puts it on the contact
    track (a random share p). The periodic part of its impact train, the line at 2 × BSF,
    holds p² of their power; the random part, p (1 - p), spreads over the orders as the
    spectrum of one pair, 1 + cos(2π f / (2 × BSF)): highest at the multiples of 2 × BSF,
    lowest at the odd multiples of BSF, about one order wide. Where strikes are rare (p ~ 0.2)
    that broad part holds several times the line's power, and it needs no phase kept over
    the window (slip does not smear it). Read as the mean over regions of ±``halfwidth``
    orders, so the line and its cage sidebands count too; each region holds one shaft order.
    The k-th multiple weighs 1 / k: the frames and each impact's ring smooth the envelope, so
    the pairs' power falls with the order (1 / k weights and means found more ball defects
    than equal weights and medians in out-of-fold training scores of the ball benchmark).

    Parameters
    ----------
    orders : ndarray of shape (n_orders,)
        Equally spaced from 0 (:func:`order_spectrum` or :func:`order_bands`).
    spectrum : ndarray of shape (n_orders, n_columns)
    pair_order : float
        Order of the pairs' repetition (2 × BSF).
    halfwidth : float
        Half-width [orders] of each region.
    harmonics : int
        Multiples k = 1 … ``harmonics`` of ``pair_order`` read; each against the geometric
        mean of the regions at (k ∓ 1/2) × ``pair_order`` that the spectrum reaches.

    Returns
    -------
    ndarray of shape (n_columns,)
        The weighted geometric mean over the multiples of each peak region's mean over its
        troughs' (about 1 without pairs).

    Examples
    --------
    >>> orders = np.arange(321) * 0.05
    >>> pairs = 1.0 + np.cos(2 * np.pi * orders / 4.71)[:, None]   # one pair's spectrum
    >>> float(pair_contrast(orders, 1.0 + 0.5 * pairs, 4.71)[0].round(2))
    1.9
    >>> float(pair_contrast(orders, np.ones((321, 1)), 4.71)[0])
    1.0
    """
    spectrum = np.maximum(np.asarray(spectrum, dtype=np.float64), LEVEL_FLOOR)

    def log_mean_at(centre):
        return np.log(spectrum[np.abs(orders - centre) <= halfwidth].mean(axis=0))

    top = orders[-1] - halfwidth
    logs = []
    for k in range(1, harmonics + 1):
        troughs = [log_mean_at(m * pair_order) for m in (k - 0.5, k + 0.5)
                   if m * pair_order <= top]
        logs.append(log_mean_at(k * pair_order) - np.mean(troughs, axis=0))
    return np.exp(np.average(logs, axis=0, weights=1.0 / np.arange(1, harmonics + 1)))


def line_search(order, tolerance: float = LINE_TOLERANCE, width: float = LINE_BANDWIDTH_ORDERS):
    """Half-width [orders] of a line's search: ``tolerance`` × its order (slip), at least
    ``width`` (one band)."""
    return np.maximum(tolerance * np.asarray(order, dtype=np.float64), width)


def lines_overlap(order, other, tolerance: float = LINE_TOLERANCE,
                  width: float = LINE_BANDWIDTH_ORDERS):
    """Whether two lines' searches (:func:`line_search`) overlap: they cannot be told apart.

    Examples
    --------
    >>> bool(lines_overlap(3.053, 3.0)), bool(lines_overlap(3.585, 3.0))   # 6203 BPFO, 6205
    (True, False)
    """
    return (np.abs(np.asarray(order, dtype=np.float64) - other)
            <= line_search(order, tolerance, width) + line_search(other, tolerance, width))


def remove_lines(centres, spectrum, orders, keep=(), tolerance: float = LINE_TOLERANCE,
                 width: float = LINE_BANDWIDTH_ORDERS) -> np.ndarray:
    """The spectrum with the bands at other sources' ``orders`` (the shaft's harmonics, a
    neighbouring bearing's lines) replaced by the straight line between the bands beside them,
    so that a line that is not this bearing's raises neither a floor nor a pair region.

    An order whose search overlaps that of one of the bearing's own ``keep`` orders
    (:func:`lines_overlap`) is left alone: there the two cannot be told apart.

    Parameters
    ----------
    centres : ndarray of shape (n_bands,)
        Band centres [orders], equally spaced (:func:`order_bands`).
    spectrum : ndarray of shape (n_bands, n_columns)
    orders : sequence of float
        Orders to remove.
    keep : sequence of float
        The bearing's own line orders.
    tolerance, width : float
        Relative half-width of a line's search, and its least half-width [orders].

    Returns
    -------
    ndarray of shape (n_bands, n_columns)

    Examples
    --------
    >>> centres = np.arange(40) * 0.1 + 0.05
    >>> spectrum = np.ones((40, 1)); spectrum[29] = 50.0          # a line at order 2.95
    >>> float(remove_lines(centres, spectrum, [3.0])[29, 0])
    1.0
    >>> float(remove_lines(centres, spectrum, [3.0], keep=[3.05])[29, 0])   # too close to tell
    50.0
    """
    spectrum = np.array(spectrum, dtype=np.float64)
    keep = np.asarray(keep, dtype=np.float64)
    removed = np.zeros(len(centres), dtype=bool)
    for order in orders:
        if np.any(lines_overlap(keep, order, tolerance, width)):
            continue
        removed |= np.abs(centres - order) <= line_search(order, tolerance, width)
    if removed.any() and not removed.all():
        spectrum[removed] = _interpolated(centres[removed], centres[~removed], spectrum[~removed])
    return spectrum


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


def line_levels(orders, spectrum, targets, tolerance: float = LINE_TOLERANCE,
                floor_halfwidth: float = FLOOR_HALFWIDTH_ORDERS):
    """Peak and local floor of the spectrum at each target order.

    The peak is the largest bin within ``tolerance`` × the order (at least one bin: slip
    spreads a line by about 1-2 % of its order); the floor the median of the other bins
    within ``floor_halfwidth`` orders.

    Parameters
    ----------
    orders : ndarray of shape (n_orders,)
    spectrum : ndarray of shape (n_orders, n_columns)
    targets : sequence of float
        Orders of the lines.
    tolerance : float, default=LINE_TOLERANCE (0.02)
        Relative search half-width.
    floor_halfwidth : float, default=FLOOR_HALFWIDTH_ORDERS (1.0)
        Half-width [orders] of the floor's neighbourhood.

    Returns
    -------
    peak, floor : ndarray of shape (n_targets, n_columns)

    Examples
    --------
    >>> orders = np.arange(101) * 0.1
    >>> spectrum = np.ones((101, 1)); spectrum[36] = 50.0   # a line at order 3.6
    >>> peak, floor = line_levels(orders, spectrum, [3.585, 5.415])
    >>> (peak / floor)[:, 0].tolist()
    [50.0, 1.0]
    """
    resolution = orders[1] - orders[0]
    targets = np.asarray(targets, dtype=np.float64)
    distance = np.abs(orders[:, None] - targets)
    near = distance <= np.maximum(tolerance * targets, 1.01 * resolution)
    if not near.any(axis=0).all():
        raise ValueError(f"the spectrum's orders {orders[0]:g}-{orders[-1]:g} do not reach the "
                         f"lines at {targets[~near.any(axis=0)].round(3).tolist()}")
    around = (distance <= floor_halfwidth) & ~near
    peaks = _rows_by_target(spectrum, near, -np.inf).max(axis=1)
    return peaks, _median_by_target(spectrum, around)


def _rows_by_target(values, mask, fill) -> np.ndarray:
    """(n_targets, most rows, n_columns): for each column k of ``mask`` (n_rows, n_targets), the
    rows of ``values`` it selects in order, then ``fill`` up to the most any target selects (one
    array instead of a loop over the targets)."""
    counts = mask.sum(axis=0)
    target, row = np.nonzero(mask.T)
    slot = np.arange(len(row)) - np.repeat(np.cumsum(counts) - counts, counts)
    values = np.asarray(values)
    dtype = values.dtype if np.issubdtype(values.dtype, np.floating) else np.float64
    gathered = np.full((mask.shape[1], max(int(counts.max(initial=0)), 1), values.shape[1]), fill,
                       dtype=dtype)
    gathered[target, slot] = values[row]
    return gathered


def _median_by_target(values, mask) -> np.ndarray:
    """Median of the rows of ``values`` each column of ``mask`` selects, (n_targets, n_columns):
    the mean of the two middle values of the sorted rows (the one middle value twice), as
    ``np.median`` gives; NaN where a target selects none."""
    ordered = np.sort(_rows_by_target(values, mask, np.inf), axis=1)
    counts = mask.sum(axis=0)
    low, high = (np.maximum(middle, 0)[:, None, None]
                 for middle in ((counts - 1) // 2, counts // 2))
    median = (np.take_along_axis(ordered, low, axis=1)
              + np.take_along_axis(ordered, high, axis=1))[:, 0] / 2
    median[counts == 0] = np.nan
    return median


class OrderTrackingFeatures(WindowTransformer):
    """Per-joint bearing-order features of windows of accelerometers and joint angles.

    The arm's six joints by default; any machine's units (shafts, each with a bearing, an
    accelerometer and an angle) by their ``gear_ratio`` and ``neighbours``. For each joint j,
    the short-time power of the resonance band (:func:`band_power`, one column per frequency
    bin) of its own accelerometer and of its neighbours' (``neighbours``: j - 1, j + 1) is
    resampled in joint j's motor-shaft angle (:func:`motor_revolutions` of ``q[j]`` and the
    gear ratio), over the frames where the shaft turns faster than ``min_speed``, and the order
    spectra (:func:`order_spectrum`, in bands of ``line_bandwidth`` orders, :func:`order_bands`)
    of its logarithm (the lines, robust to a louder neighbour's impacts) and of itself (the
    absolute levels) are read at the bearing orders (:func:`bearing_orders`) against the local
    floor (:func:`line_levels`). The features of each joint, in this order:

    - ``{order}_z`` (13 + 1): the line's excess over the floor in the log envelope
      (:func:`line_excess`), averaged over the sub-bands (each sub-band weighs by its own floor,
      so the bins where the impacts ring count most); a healthy joint's excess has the same
      distribution whatever the program, its speed and its revolutions; and
      ``2bsf_pairs_z``, the same for the ball defect's pairs of strikes
      (:func:`pair_contrast`, scaled by the bins its regions average);
    - ``{order}_full_z`` (13 + 1): the same on the whole band's power;
    - ``{order}_neighbour_z`` (13 + 1): the strongest excess of each of joint j's lines (sub-band
      average, in j's angle) in the neighbours' channels: a defect rings strongest at its own
      sensor, a neighbour's defect whose shaft turns in step with j's (its lines then stand
      at fixed orders of j's angle too) at the neighbour's;
    - ``bpfo_share_{k}``, ``bpfi_share_{k}``, ``bsf_share_{k}`` (one per frequency bin): how
      the line power above the floor of the outer-race, inner-race and ball family
      (``LINE_FAMILIES``) spreads over the frequency bins, summing to 1 (uniform where there is
      none);
    - ``bpfo_bin_z_{k}``, ``bpfi_bin_z_{k}``, ``bsf_bin_z_{k}`` (one per frequency bin): each
      family's mean line excess in the log envelope of that bin alone (the same profile over
      the band, less noisy where the lines are weak; a defect's lines stand in the bins of its
      own housing's modes, a neighbour's in the neighbour's);
    - ``revolutions``: the shaft's turns over the frames used;
    - ``log_speed``: log10 of its mean speed [rev/s] over those frames (the impacts' rate and
      the healthy background both follow it);
    - ``bpfo_level``, ``bpfi_level``, ``bsf_level``: log10 of each family's line power density
      above the floor, and ``floor_level``: log10 of the floor at BPFO, summed over the bins
      (absolute levels, which grow with the defect width).

    The joint's own channel reads only the frames that hold no neighbour's impact
    (``neighbour_gate``, learned in ``fit`` from the windows' fault codes; see the module
    docstring), unless that would leave fewer than half of them (a neighbour striking that
    often leaves too little to read).

    A joint that turned too little in the window for an order spectrum with a floor around each
    line (``2.1 / floor_halfwidth`` revolutions, 2.1 by default) gets neutral features (0
    excess, uniform shares, 0 dB profiles, levels at the log floor) with its true
    ``revolutions`` and speed: the diagnoser calls it not observable.

    Parameters
    ----------
    fs : float
        Sampling rate of the windows [Hz]; ``band`` must lie below its Nyquist frequency.
    channels : sequence of str, default=gluondiag.channels.WITH_ANGLES
        The windows' channel layout; it must hold ``acc[j]`` and ``q[j]`` of every unit j
        (``gluondiag.channels.unit_channels``).
    band : (float, float), default=gluondiag.bearing.RESONANCE_BAND_HZ
        Resonance band [Hz] of the impacts.
    frame, hop : int, default=64, 10
        Frame length and step of the short-time power [samples] (6.4 ms and 1 ms at 10 kHz:
        the frames resolve the housing modes 156 Hz apart and follow impacts up to 500 Hz).
    samples_per_rev : int, default=32
        Angle-domain bins per shaft revolution (orders up to 16).
    min_speed : float, default=1.0
        Slowest shaft speed [rev/s] whose frames are used.
    tolerance : float, default=0.02
        Relative half-width of the search for a line (slip jitters the ball passes by 1-2 %).
    floor_halfwidth : float, default=1.0
        Half-width [orders] of the neighbourhood whose median is a line's floor.
    line_bandwidth : float, default=0.1
        Width [orders] of the bands the order spectrum is averaged into (:func:`order_bands`):
        as wide as a slipping line (1-2 % of BPFI), so that a line is read in a band of the
        same width whatever the revolutions.
    gear_ratio : array-like of shape (n_units,) or None, default=None
        Motor turns per turn of each unit's angle ``q[j]``; their number is the number of
        units (the arm's joints, or the shafts of another machine, 1 for a directly measured
        shaft). None: ``gluondiag.robot.GLUON_6L3.gear_ratio``, the arm's 6 joints.
    neighbours : sequence of sequences of int, or None, default=None
        For each unit, the units (1-based) whose sensors hear its defects and whose defects
        its sensor hears (the neighbour features and the gate). None: a chain, as along the
        arm: j - 1 and j + 1.
    bearing : BallBearing or None, default=None
        The motor bearing; None: the 6205-2RS of ``gluondiag.bearing``.
    neighbour_gate : bool, default=True
        Learn in ``fit`` (given the fault codes ``y``) how each joint's impacts reach its
        neighbours' sensors, and leave the neighbours' impacts out of each joint's own channel.
    n_jobs : int or None, default=None
        Processes that compute batches of windows in parallel (joblib; None: one).

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit``.
    n_channels_in_ : int
        Channels seen in ``fit``.
    frequencies_ : ndarray of shape (n_bins,)
        Frequencies [Hz] of the resonance-band bins.
    orders_ : dict
        Name -> order of the lines read (:func:`bearing_orders`).
    feature_names_ : tuple of str
        Names of one joint's features.
    n_joint_features_ : int
        Features per joint.
    n_units_ : int
        Units read (``len(gear_ratio)``).
    neighbours_ : tuple of tuples of int
        Each unit's neighbours (0-based).
    gate_boundary_ : ndarray of shape (n_units, n_units) or None
        ``[j, k]``: below this ratio of joint j's channel power to neighbour k's, an impact frame
        is k's; None where the gate is off or ``fit`` had no single-fault windows of every joint
        with impacts to measure it.
    heard_level_ : ndarray of shape (n_units, n_units, n_families) or None
        ``[k, j, family]``: log10 of the line power unit k's defect gives at neighbour j's
        sensor over that at its own, in k's angle (:mod:`.line_coupling`); None where ``fit``
        had no fault codes.

    Notes
    -----
    ``transform`` returns ``(n_windows, n_units_ * n_joint_features_)`` float64, unit by unit;
    :meth:`joint_features` the same as ``(n_windows, n_units_, n_joint_features_)``.

    Examples
    --------
    >>> from gluondiag.channels import WITH_ANGLES
    >>> rng = np.random.default_rng(0)
    >>> X = np.zeros((1, 20_000, 12))
    >>> X[0, :, :6] = rng.normal(size=(20_000, 6))                 # healthy: noise only
    >>> X[0, :, 6:] = np.linspace(0, 1.0, 20_000)[:, None]         # every joint turns 1 rad
    >>> features = OrderTrackingFeatures(fs=10_000.0).fit(X)
    >>> features.joint_features(X).shape, features.n_joint_features_
    ((1, 6, 162), 162)
    """

    _output_dtype = "float64"

    def __init__(self, fs, *, channels=layouts.WITH_ANGLES, band=RESONANCE_BAND_HZ, frame=64,
                 hop=10, samples_per_rev=32, min_speed=1.0, tolerance=LINE_TOLERANCE,
                 floor_halfwidth=FLOOR_HALFWIDTH_ORDERS, line_bandwidth=LINE_BANDWIDTH_ORDERS,
                 gear_ratio=None, bearing=None,
                 neighbours=None, neighbour_gate=True, n_jobs=None):
        self.fs = fs
        self.channels = channels
        self.band = band
        self.frame = frame
        self.hop = hop
        self.samples_per_rev = samples_per_rev
        self.min_speed = min_speed
        self.tolerance = tolerance
        self.floor_halfwidth = floor_halfwidth
        self.line_bandwidth = line_bandwidth
        self.gear_ratio = gear_ratio
        self.bearing = bearing
        self.neighbours = neighbours
        self.neighbour_gate = neighbour_gate
        self.n_jobs = n_jobs

    def __setstate__(self, state):
        # fitted before the gate existed: it reads every frame, as it did; before units, the arm
        state.setdefault("neighbour_gate", False)
        state.setdefault("neighbours", None)
        if "gear_ratio_" in state:
            state.setdefault("heard_level_", None)  # before 0.9.1: no in-step reading
            state.setdefault("n_units_", len(state["gear_ratio_"]))
            state.setdefault("neighbours_", _chain(state["n_units_"]))
        super().__setstate__(state)

    def fit(self, X, y=None):
        """Check the parameters and the layout against the windows.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Training windows: their shape, and with ``y`` their impacts.
        y : array-like of int, shape (n_windows, n_units), or None
            Fault code of each unit (0 healthy): with ``neighbour_gate``, the single-fault
            windows measure how impacts reach the neighbours (``gate_boundary_``). None (or a
            label per window): no gate.

        Returns
        -------
        self : OrderTrackingFeatures
        """
        fs = check_sampling_rate(self.fs)
        frame = check_positive_int("frame", self.frame, minimum=2)
        check_positive_int("hop", self.hop)
        check_positive_int("samples_per_rev", self.samples_per_rev, minimum=4)
        for name in ("min_speed", "tolerance", "floor_halfwidth", "line_bandwidth"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value!r}")
        self.frequencies_, _ = _band_basis(fs, self.band, frame)
        self.gear_ratio_ = _gear_ratio(self.gear_ratio)
        self.n_units_ = len(self.gear_ratio_)
        self.neighbours_ = _neighbours(self.neighbours, self.n_units_)
        layout = layouts.check_layout(self.channels, self.n_units_)
        accelerometers, angles = layouts.unit_channels(self.n_units_)
        self.accelerometers_ = np.asarray(layouts.require(layout, accelerometers,
                                                          "order tracking", self.n_units_))
        self.angles_ = np.asarray(layouts.require(layout, angles, "order tracking",
                                                  self.n_units_))
        self.orders_ = bearing_orders(BEARING_6205_2RS if self.bearing is None else self.bearing)
        highest = self._highest_order()
        if self.samples_per_rev / 2 <= highest:
            raise ValueError(f"samples_per_rev={self.samples_per_rev} resolves orders up to "
                             f"{self.samples_per_rev / 2:g}; the bearing lines and their floor "
                             f"reach {highest:.2f}: use at least {int(2 * highest) + 1}")
        self.feature_names_ = self._names()
        self.n_joint_features_ = len(self.feature_names_)
        X = self._validate_windows(X, reset=True)
        if X.shape[2] != len(layout):
            raise ValueError(f"X has {X.shape[2]} channels, but the layout names {len(layout)}: "
                             f"{', '.join(layout)}")
        if X.shape[1] < frame:
            raise ValueError(f"windows of {X.shape[1]} steps are shorter than one frame "
                             f"({frame} steps)")
        self.gate_boundary_ = self.heard_level_ = None
        codes = None if y is None else np.asarray(y)
        if codes is not None and codes.shape == (len(X), self.n_units_):
            from .line_coupling import measure_coupling

            boundary, self.heard_level_ = measure_coupling(self, X, codes)
            self.gate_boundary_ = boundary if self.neighbour_gate else None
        return self

    def transform(self, X):
        """Per-joint order features, joint by joint.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)

        Returns
        -------
        features : ndarray of shape ``(n_windows, n_units_ * n_joint_features_)``, float64
        """
        return self.joint_features(X).reshape(len(X), -1)

    def joint_features(self, X, progress: bool = False) -> np.ndarray:
        """The features as ``(n_windows, n_units_, n_joint_features_)`` float64.

        ``progress`` shows a bar of the windows done (worth it from a few hundred windows: a
        10 s window at 10 kHz takes about 0.1 s).
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        batches = [slice(start, start + BATCH_WINDOWS)
                   for start in range(0, len(X), BATCH_WINDOWS)]
        with progress_bar(total=len(X), unit="window", desc="order tracking", enabled=progress,
                          leave=False) as bar:
            if self.n_jobs in (None, 1) or len(X) <= BATCH_WINDOWS:
                # memory-mapped windows read a batch at a time, none left mapped
                computed = (self._batch(read_rows(X, batch)) for batch in batches)
            else:  # the workers map their batches of a memory-mapped X, and let them go
                parallel = Parallel(n_jobs=self.n_jobs, return_as="generator")
                computed = parallel(delayed(self._batch)(X[batch]) for batch in batches)
            parts = []
            for part in computed:
                parts.append(part)
                bar.update(len(part))
        return np.concatenate(parts) if parts else np.empty((0, self.n_units_,
                                                             self.n_joint_features_))

    def _batch(self, batch: np.ndarray) -> np.ndarray:
        """Features (len(batch), n_units_, n_joint_features_) of a few windows."""
        power, centres, _ = band_power(batch[:, :, self.accelerometers_], self.fs, self.band,
                                       self.frame, self.hop)
        revolutions = motor_revolutions(batch[:, centres][:, :, self.angles_], self.gear_ratio_)
        rows = []
        for k in range(len(batch)):
            heard = self._neighbour_impacts(power[k])
            rows.append([self._joint(power[k], revolutions[k, :, joint], joint, heard[:, joint])
                         for joint in range(self.n_units_)])
        return np.stack(rows)

    def _neighbour_impacts(self, power: np.ndarray) -> np.ndarray:
        """(n_frames, n_units_): the frames where each unit's channel hears a neighbour's impact, an
        impact in the neighbour's channel against which it is quieter than ``gate_boundary_``
        (none without a boundary)."""
        heard = np.zeros(power.shape[:2], dtype=bool)
        boundary = getattr(self, "gate_boundary_", None)
        if boundary is None:
            return heard
        total = power.sum(axis=2)
        struck = impact_frames(total)
        for joint, neighbours in enumerate(self.neighbours_):
            for k in neighbours:
                heard[:, joint] |= struck[:, k] & (total[:, joint]
                                                   < boundary[joint, k] * total[:, k])
        return heard

    def get_feature_names_out(self, input_features=None):
        """``j1_bpfo_z`` … ``j6_floor_level``: unit by unit, ``feature_names_`` each."""
        check_is_fitted(self)
        return np.asarray([f"j{joint}_{name}" for joint in range(1, self.n_units_ + 1)
                           for name in self.feature_names_], dtype=object)

    @staticmethod
    def _line_names() -> tuple[str, ...]:
        """The bearing orders' lines and the ball defect's pairs (:func:`pair_contrast`)."""
        return tuple(bearing_orders()) + ("2bsf_pairs",)

    def _names(self) -> tuple[str, ...]:
        orders = self._line_names()
        by_bin = tuple(f"{family}_{kind}_{k}" for kind in ("share", "bin_z")
                       for family in LINE_FAMILIES for k in range(len(self.frequencies_)))
        return (tuple(f"{order}_z" for order in orders)
                + tuple(f"{order}_full_z" for order in orders)
                + tuple(f"{order}_neighbour_z" for order in orders)
                + by_bin + ("revolutions", "log_speed")
                + tuple(f"{family}_level" for family in LINE_FAMILIES) + ("floor_level",))

    def _highest_order(self) -> float:
        """The highest order a line or its floor reaches."""
        return max(max(self.orders_.values()) * (1 + self.tolerance) + self.floor_halfwidth,
                   PAIR_HARMONICS * self.orders_["2bsf"] + PAIR_HALFWIDTH)

    def _joint(self, power: np.ndarray, revolutions: np.ndarray, joint: int,
               heard: np.ndarray) -> np.ndarray:
        """One joint's features from the window's band power (n_frames, 6, n_bins), the
        joint's shaft angle at the frames [rev] and the frames its channel hears a neighbour's
        impact in."""
        n_bins = power.shape[2]
        speed = np.gradient(revolutions) * self.fs / self.hop
        moving = speed > self.min_speed
        turned = float(np.ptp(revolutions[moving])) if moving.any() else 0.0
        log_speed = float(np.log10(speed[moving].mean())) if moving.any() else 0.0
        if turned < FLOOR_BINS / self.floor_halfwidth:
            return self._neutral(turned, log_speed, n_bins)
        neighbours = list(self.neighbours_[joint])
        sensors = [joint] + neighbours
        envelopes = angle_domain(power[:, sensors].reshape(len(power), -1), revolutions, moving,
                                 self.samples_per_rev)
        kept = moving & ~heard
        if heard.any() and kept.sum() > moving.sum() / 2:
            own = angle_domain(power[:, joint], revolutions, kept, self.samples_per_rev)
            length = min(len(own), len(envelopes))
            envelopes = np.hstack([own[:length], envelopes[:length, n_bins:]])
        own = envelopes[:, :n_bins]
        # Lines are read in the log envelope: a louder neighbour's impacts, not periodic in this
        # shaft's angle, would otherwise raise the floor and mask a smaller defect here. The
        # absolute levels (and the band shares) come from the power envelope of the own channel.
        logs = np.hstack([envelopes, own.sum(axis=1, keepdims=True)])
        logs = np.log(np.maximum(logs, LEVEL_FLOOR))  # (order_spectrum removes the mean)
        orders, spectrum = order_spectrum(np.hstack([logs, own]), self.samples_per_rev)
        centres, bands, per_band = order_bands(orders, spectrum, self.line_bandwidth,
                                               self._highest_order())
        targets = list(self.orders_.values())
        peak, floor = line_levels(centres, bands, targets, self.tolerance,
                                  self.floor_halfwidth)
        floor = np.maximum(floor, LEVEL_FLOOR)
        n_logs = logs.shape[1]
        ratio = peak[:, :n_logs] / floor[:, :n_logs]
        power_peak, power_floor = peak[:, n_logs:], floor[:, n_logs:]
        # the ball defect's pairs of strikes, as one more "line" of each channel
        pairs = pair_contrast(centres, bands[:, :n_logs], self.orders_["2bsf"])
        ratio = np.vstack([ratio, pairs])
        per_sensor = ratio[:, :-1].reshape(len(ratio), len(sensors), n_bins).mean(axis=2)
        names = list(self.orders_)
        # the strongest of each line in the neighbours' channels: a defect here rings loudest
        # at this sensor, while a neighbour's defect whose shaft turns in step with this one
        # (its lines then fall at fixed orders of this angle too) rings loudest at its own
        neighbour_ratio = per_sensor[:, 1:].max(axis=1) if neighbours else np.ones(len(ratio))
        excess = np.maximum(power_peak - power_floor, 0.0)
        own_excess = line_excess(ratio[:len(targets), :n_bins], 1.0, per_band)
        shares, profiles, levels = [], [], []
        for family in LINE_FAMILIES.values():
            rows = [names.index(name) for name in family]
            power_by_bin = excess[rows].sum(axis=0)
            total = power_by_bin.sum()
            shares.append(power_by_bin / total if total > 0 else np.full(n_bins, 1.0 / n_bins))
            profiles.append(own_excess[rows].mean(axis=0))
            levels.append(np.log10(max(total, LEVEL_FLOOR)))
        floor_level = np.log10(power_floor[names.index("bpfo")].sum())
        lines = np.concatenate([per_sensor[:, 0], ratio[:, -1], neighbour_ratio])
        # a line is read in one band, the pairs' contrast in regions of 2 x PAIR_HALFWIDTH
        averaged = np.tile(np.r_[np.full(len(targets), per_band),
                                 2 * PAIR_HALFWIDTH / self.line_bandwidth * per_band], 3)
        return np.concatenate([
            line_excess(lines, 1.0, averaged), *shares, *profiles, [turned, log_speed], levels,
            [floor_level]])

    def _neutral(self, turned: float, log_speed: float, n_bins: int) -> np.ndarray:
        n_lines = 3 * len(self._line_names())
        level = np.log10(LEVEL_FLOOR)
        n_families = len(LINE_FAMILIES)
        return np.concatenate([np.zeros(n_lines), np.full(n_families * n_bins, 1.0 / n_bins),
                               np.zeros(n_families * n_bins), [turned, log_speed],
                               np.full(n_families + 1, level)])


def single_fault_windows(y) -> np.ndarray:
    """Up to ``COUPLING_WINDOWS`` of the windows (rows of fault codes ``y``) where one unit alone
    is faulty, spread evenly over them: what measures how impacts travel."""
    single = np.flatnonzero((np.asarray(y) != 0).sum(axis=1) == 1)
    if not len(single):
        return single
    return single[np.unique(np.linspace(0, len(single) - 1, COUPLING_WINDOWS).astype(int))]


def _gear_ratio(gear_ratio) -> np.ndarray:
    if gear_ratio is None:
        from ..robot import GLUON_6L3

        return np.asarray(GLUON_6L3.gear_ratio, dtype=np.float64)
    ratio = np.asarray(gear_ratio, dtype=np.float64)
    if (ratio.ndim != 1 or ratio.size == 0 or not np.all(np.isfinite(ratio))
            or np.any(ratio <= 0)):
        raise ValueError(f"gear_ratio must be one positive number per unit, got {gear_ratio!r}")
    return ratio


def _chain(n_units: int) -> tuple[tuple[int, ...], ...]:
    """Each unit's neighbours along a chain (0-based): j - 1 and j + 1."""
    return tuple(tuple(k for k in (j - 1, j + 1) if 0 <= k < n_units) for j in range(n_units))


def _neighbours(neighbours, n_units: int) -> tuple[tuple[int, ...], ...]:
    """``neighbours`` (1-based, one sequence per unit) as 0-based tuples, checked."""
    if neighbours is None:
        return _chain(n_units)
    try:
        found = tuple(tuple(int(k) - 1 for k in unit) for unit in neighbours)
    except (TypeError, ValueError):
        raise ValueError(f"neighbours must hold one sequence of unit numbers per unit, got "
                         f"{neighbours!r}") from None
    if len(found) != n_units:
        raise ValueError(f"neighbours names {len(found)} units, the gear ratios {n_units}")
    for unit, near in enumerate(found):
        if any(not 0 <= k < n_units or k == unit for k in near) or len(set(near)) < len(near):
            raise ValueError(f"unit {unit + 1}'s neighbours {[k + 1 for k in near]} must be "
                             f"other units among 1-{n_units}, each once")
    return found
