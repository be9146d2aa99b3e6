"""Reading a bearing's lines in an order-band spectrum: the functional core of
:class:`~gluondiag.pipeline.BearingDiagnoser`, usable without it.

The spectrum is the order spectrum of a window's log band power averaged in bands of a fixed
width (:func:`~gluondiag.orders.order_bands`), one value per band; a band set to NaN is
left out (another location's line, :func:`masked`). Each function reads one
1-D spectrum:

- :func:`line_ratio`: a line's level (its largest band within slip) over its local floor (the
  median of the bands around it);
- :func:`line_log_p`: how unlikely that ratio is where there is no line, for a Gaussian (or any
  stationary) background: the bands of a Hann-tapered periodogram averaged over ``m`` bins
  are Gamma distributed about the local level, with a shape that follows from the taper
  (:func:`band_shape`), so the largest of ``k`` bands over the median of ``n`` others has a
  known distribution;
- :func:`pair_log_contrast` and :func:`detrended_pair_contrast`: the broad trace of a ball
  defect's pairs of strikes (:func:`~gluondiag.orders.pair_contrast`);
- :func:`family_orders`: the orders where a defect location's lines stand (harmonics, shaft
  and cage sidebands), which :func:`masked` leaves out before another location is read;
- :func:`other_sources` and :func:`confounded`: the other lines the sensor hears (the shaft's
  orders, other bearings'), and the bearing's lines that cannot be told from them.
"""

from __future__ import annotations

import numpy as np
from scipy import special, stats

from ..bearing import bearing_orders
from ..labels import BALL, INNER_RACE, OUTER_RACE
from ..orders import (LEVEL_FLOOR, LINE_BANDWIDTH_ORDERS, LINE_TOLERANCE, PAIR_HALFWIDTH,
                      line_search, lines_overlap)

QUADRATURE_POINTS = 400
"""Points of the quadrature over the floor's median in :func:`line_log_p`."""
SHAFT_SIDEBANDS = 3
"""Shaft orders each side of a race line's harmonics that belong to its family (a defect's
impacts are modulated by anything that turns with the shaft: the load zone, unbalance)."""
CAGE_SIDEBANDS = 2
"""Cage orders each side of a ball line's harmonics that belong to its family."""


def band_shape(n_samples: int, n_fft: int, bins_per_band: float) -> float:
    """Gamma shape of one band of the periodogram of ``n_samples`` Hann-tapered values
    (zero-padded to ``n_fft``) averaged over ``bins_per_band`` bins, where the underlying
    spectrum is flat: 1 / the variance of the band's mean over its expectation, from the
    taper's correlation of neighbouring bins (0.44 between adjacent bins of a Hann taper).

    Examples
    --------
    >>> round(band_shape(1200, 1200, 1), 2), round(band_shape(1200, 1200, 3), 2)
    (1.0, 1.86)
    """
    m = max(int(round(bins_per_band)), 1)
    squared = np.hanning(n_samples) ** 2
    lags = np.arange(m)
    phases = np.exp(-2j * np.pi * np.outer(lags, np.arange(n_samples)) / n_fft)
    rho = np.abs(phases @ squared) ** 2 / squared.sum() ** 2
    variance = (m + 2 * np.sum((m - lags[1:]) * rho[1:])) / m**2
    return float(1.0 / variance)


def record_shape(shapes, weights) -> float:
    """Gamma shape of a weighted mean of independent bands of equal expectation (a record's
    windows averaged by their bins): its variance matched."""
    shapes, weights = np.asarray(shapes, dtype=float), np.asarray(weights, dtype=float)
    return float(weights.sum() ** 2 / np.sum(weights**2 / shapes))


def line_ratio(centres, bands, order: float, tolerance: float, floor_halfwidth: float):
    """A line's level over its local floor: (ratio, bands searched, floor bands).

    The level is the largest band within ``tolerance`` × ``order`` (at least one band) of the
    order; the floor the median of the other bands within ``floor_halfwidth`` orders. NaN bands
    are left out; the ratio is NaN where no band is searched or fewer than 3 make the floor.

    Examples
    --------
    >>> centres = np.arange(100) * 0.1 + 0.05
    >>> bands = np.ones(100); bands[35] = 8.0          # a line at order 3.55
    >>> line_ratio(centres, bands, 3.585, 0.02, 1.0)
    (8.0, 2, 18)
    """
    resolution = centres[1] - centres[0]
    distance = np.abs(np.asarray(centres) - order)
    finite = np.isfinite(bands)
    near_all = distance <= max(tolerance * order, 1.01 * resolution)
    near = near_all & finite
    around = (distance <= floor_halfwidth) & ~near_all & finite
    if not near.any() or around.sum() < 3:
        return float("nan"), int(near.sum()), int(around.sum())
    floor = max(float(np.median(bands[around])), LEVEL_FLOOR)
    return float(np.max(bands[near])) / floor, int(near.sum()), int(around.sum())


def line_log_p(ratio: float, shape: float, n_searched: int, n_floor: int) -> float:
    """Log of the probability that, without a line, the largest of ``n_searched`` bands stands
    ``ratio`` times over the median of ``n_floor`` others, every band Gamma(``shape``) about
    the same level (0 for a NaN ratio: nothing read).

    The median's own spread is integrated over (its distribution is that of an order
    statistic); the bands are taken as independent, which neighbouring bands of a tapered
    periodogram nearly are (a little conservative).

    Examples
    --------
    >>> p = np.exp([line_log_p(r, 1.86, 1, 18) for r in (1.05, 5.0)])
    >>> p.round(2).tolist()                       # about the median, and the 1 % tail
    [0.5, 0.01]
    """
    if not np.isfinite(ratio):
        return 0.0
    rank = (n_floor + 1) // 2
    u = (np.arange(QUADRATURE_POINTS) + 0.5) / QUADRATURE_POINTS
    log_weights = stats.beta.logpdf(u, rank, n_floor + 1 - rank)
    log_weights -= special.logsumexp(log_weights)
    median = stats.gamma.ppf(u, shape)
    log_sf = stats.gamma.logsf(ratio * median, shape)
    # log(1 - F**k), F = 1 - sf: its tail k * sf where sf is too small for 1 - F to hold it
    with np.errstate(divide="ignore"):
        exact = np.log(-np.expm1(n_searched * np.log1p(-np.minimum(np.exp(log_sf),
                                                                   1 - 1e-16))))
    tail = np.where(log_sf < -30, np.log(n_searched) + log_sf, exact)
    return float(min(special.logsumexp(log_weights + tail), 0.0))


def normal_z(log_p: float) -> float:
    """The standard normal quantile with upper tail exp(``log_p``): a p-value as a z.

    Examples
    --------
    >>> round(normal_z(np.log(0.01 / 3)), 3), round(normal_z(-800.0), 1)
    (2.713, 39.9)
    """
    if log_p > -700:
        return float(-special.ndtri(np.exp(log_p)))
    if not np.isfinite(log_p):
        return float("inf")
    return float(np.sqrt(-2 * log_p - np.log(-4 * np.pi * log_p)))  # the tail's expansion


def pair_log_contrast(centres, bands, pair_order: float, harmonics: int,
                      halfwidth: float = PAIR_HALFWIDTH) -> float:
    """Log of :func:`~gluondiag.orders.pair_contrast` of one spectrum, NaN
    bands left out: the 1 / k-weighted mean over the multiples k of ``pair_order`` of the log
    of each peak region's mean band over its troughs' (NaN where no multiple can be read)."""
    centres = np.asarray(centres)
    bands = np.maximum(np.asarray(bands, dtype=float), LEVEL_FLOOR, where=np.isfinite(bands),
                       out=np.full(len(bands), np.nan))
    top = centres[np.isfinite(bands)].max() - halfwidth

    def log_mean_at(centre):
        values = bands[(np.abs(centres - centre) <= halfwidth) & np.isfinite(bands)]
        return np.log(values.mean()) if values.size else np.nan

    logs, weights = [], []
    for k in range(1, harmonics + 1):
        troughs = [value for m in (k - 0.5, k + 0.5) if m * pair_order <= top
                   and np.isfinite(value := log_mean_at(m * pair_order))]
        value = log_mean_at(k * pair_order) - np.mean(troughs) if troughs else np.nan
        if np.isfinite(value):
            logs.append(value)
            weights.append(1.0 / k)
    return float(np.average(logs, weights=weights)) if logs else float("nan")


def detrended_pair_contrast(centres, bands, pair_order: float, harmonics: int,
                            lowest: float = 1.0, halfwidth: float = PAIR_HALFWIDTH) -> float:
    """The pairs' contrast read robustly, for a record judged against its own background: the
    log spectrum less a cubic trend in the order (fitted above ``lowest``), each region's
    median band (a line in it moves a median little), peak less the mean of its two troughs,
    1 / k-weighted over ``harmonics`` multiples. NaN where a region cannot be read."""
    centres = np.asarray(centres)
    logs = np.log(np.maximum(np.asarray(bands, dtype=float), LEVEL_FLOOR))
    used = np.isfinite(bands) & (centres > lowest)
    if used.sum() < 10:
        return float("nan")
    residual = logs - np.polyval(np.polyfit(centres[used], logs[used], 3), centres)
    top = centres[used].max()

    def median_at(centre):
        inside = (np.abs(centres - centre) <= halfwidth) & used
        return np.median(residual[inside]) if centre + halfwidth <= top and \
            inside.sum() >= 3 else np.nan

    total = weight = 0.0
    for k in range(1, harmonics + 1):
        value = median_at(k * pair_order) - 0.5 * (median_at((k - 0.5) * pair_order)
                                                   + median_at((k + 0.5) * pair_order))
        if not np.isfinite(value):
            return float("nan")
        total, weight = total + value / k, weight + 1.0 / k
    return total / weight


def family_orders(orders: dict, location: str, highest: float) -> list:
    """The orders where a defect of ``location`` puts its lines, up to ``highest``: a race's
    line (BPFO, BPFI) and its harmonics, each with ``SHAFT_SIDEBANDS`` shaft orders either side
    (negative orders folded); a ball's 2 x BSF and its harmonics with ``CAGE_SIDEBANDS`` cage
    orders either side, and BSF.

    Examples
    --------
    >>> from gluondiag.bearing import bearing_orders
    >>> [round(o, 3) for o in family_orders(bearing_orders(), "outer race", 5.0)]
    [0.585, 1.585, 2.585, 3.585, 4.17, 4.585]
    """
    if location in (OUTER_RACE, INNER_RACE):
        line = orders["bpfo" if location == OUTER_RACE else "bpfi"]
        shifts = np.arange(-SHAFT_SIDEBANDS, SHAFT_SIDEBANDS + 1, dtype=float)
    elif location == BALL:
        line = orders["2bsf"]
        shifts = orders["ftf"] * np.arange(-CAGE_SIDEBANDS, CAGE_SIDEBANDS + 1)
    else:
        raise ValueError(f"unknown defect location {location!r}")
    found = {abs(k * line + shift) for k in range(1, int(highest / line) + 2) for shift in shifts}
    if location == BALL:
        found.add(orders["bsf"])
    return sorted(float(order) for order in found if 0.0 < order <= highest)


def masked(centres, bands, orders, tolerance: float, width: float) -> np.ndarray:
    """``bands`` with NaN where one of ``orders`` lies: each line's search (slip) and one band
    more on either side (a strong line leaks into the band beside it)."""
    bands = np.array(bands, dtype=float)
    centres = np.asarray(centres)
    for order in orders:
        bands[np.abs(centres - order) <= line_search(order, tolerance, width) + width] = np.nan
    return bands


def other_sources(highest: float, shaft_orders: bool, other_bearings) -> dict:
    """Name -> order of the other sources a bearing's sensor hears: the shaft's orders up to
    past ``highest`` (with ``shaft_orders``); each other bearing's BPFO, BPFI and 2 x BSF with
    their second and third multiples, and its inner race's shaft sidebands (+- 1x, +- 2x)."""
    sources = ({f"the shaft's order {k}": float(k) for k in range(1, int(highest) + 2)}
               if shaft_orders else {})
    for other in other_bearings:
        name, orders = other.name or "another bearing", bearing_orders(other)
        for line in ("bpfo", "bpfi", "2bsf"):
            for k in (1, 2, 3):
                sources[f"the {name}'s {line.upper()} x {k}"] = k * orders[line]
        for shift in (-2, -1, 1, 2):
            sources[f"the {name}'s BPFI {shift:+d}x"] = orders["bpfi"] + shift
    return sources


def confounded(lines_at: dict, sources: dict) -> dict:
    """Name -> why: each of ``lines_at`` (name -> order) that cannot be told from a source's
    (name -> order) line (:func:`~gluondiag.orders.lines_overlap`, as
    :func:`~gluondiag.orders.remove_lines` judges it)."""
    found = {}
    for name, line in lines_at.items():
        near = [(abs(order - line), source, order) for source, order in sources.items()
                if lines_overlap(line, order, LINE_TOLERANCE, LINE_BANDWIDTH_ORDERS)]
        if near:
            _, source, order = min(near)
            found[name] = (f"its line at order {line:.3f} lies within slip of "
                           f"{source} ({order:.3f})")
    return found
