"""Bearing lines in an order spectrum: their levels and floors, their excess, the ball
defect's pairs, and other sources' lines removed (:mod:`gluondiag.orders`)."""

from __future__ import annotations

import numpy as np

from ._spectra import LEVEL_FLOOR, _interpolated

LINE_TOLERANCE = 0.02
"""Relative half-width of a line's search: slip jitters the ball passes by 1-2 % of their order."""
LINE_BANDWIDTH_ORDERS = 0.1
"""Width [orders] of the bands an order spectrum is read in: as wide as a slipping line."""
FLOOR_HALFWIDTH_ORDERS = 1.0
"""Half-width [orders] of the neighbourhood whose median is a line's floor."""
PAIR_HALFWIDTH = 0.5
"""Half-width [orders] of the regions a ball defect's pair spectrum is read in."""
PAIR_HARMONICS = 3
"""Multiples of 2 x BSF whose pair-spectrum contrast is averaged."""
MIN_SAMPLES_PER_REV = 40
"""The fewest angle bins per revolution ``samples_per_rev="auto"`` takes."""


def highest_order(line_orders, pair_order: float, tolerance: float = LINE_TOLERANCE,
                  floor_halfwidth: float = FLOOR_HALFWIDTH_ORDERS) -> float:
    """The highest order a reading reaches: its highest line's search and floor, or the
    ball defect's pair regions (:func:`pair_contrast` at ``pair_order``)."""
    return max(max(line_orders) * (1 + tolerance) + floor_halfwidth,
               PAIR_HARMONICS * pair_order + PAIR_HALFWIDTH)


def check_samples_per_rev(samples_per_rev, highest: float, what: str) -> int:
    """Angle bins per revolution that resolve ``highest`` (:func:`highest_order`), the order
    that ``what`` reaches: ``samples_per_rev`` itself, refused if too few; ``"auto"``: at least
    :data:`MIN_SAMPLES_PER_REV`, more for a bearing whose lines reach higher.

    >>> check_samples_per_rev("auto", 19.0, "lines"), check_samples_per_rev("auto", 27.8, "lines")
    (40, 56)
    """
    if samples_per_rev == "auto":
        return max(MIN_SAMPLES_PER_REV, int(2 * highest) + 1)
    if samples_per_rev / 2 <= highest:
        raise ValueError(f"samples_per_rev={samples_per_rev} resolves orders up to "
                         f"{samples_per_rev / 2:g}; {what} reach {highest:.2f}: use at least "
                         f"{int(2 * highest) + 1}")
    return samples_per_rev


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
