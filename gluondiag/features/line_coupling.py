"""How a defect's lines reach the neighbours' sensors (``OrderTrackingFeatures.heard_level_``).

On training windows where one unit alone is faulty, each of its line families' power above the
floor is read in its own shaft angle at its own sensor and at each neighbour's: their ratio is
what the defect puts at a neighbour's sensor. Where two motors turn in step, a healthy unit's
own lines are its neighbour's defect heard that way, and no louder
(:meth:`gluondiag.pipeline.JointDiagnoser.verdict`).
"""

from __future__ import annotations

import numpy as np

from ..mapped import read_rows
from .order_tracking import (BATCH_WINDOWS, FLOOR_BINS, LEVEL_FLOOR, LINE_FAMILIES,
                             MIN_IMPACT_FRAMES, angle_domain, band_power, impact_frames,
                             line_levels, motor_revolutions, order_bands, order_spectrum,
                             single_fault_windows)

HEARD_QUANTILE = 0.9
"""The share of single-fault windows whose ratio stays at or below ``heard_level_``."""
MIN_HEARD_WINDOWS = 5
"""Single-fault windows of a unit with impacts needed to measure what its neighbours hear."""


def heard_levels(features, X, y) -> np.ndarray:
    """``[source, sensor, family]``: log10 of the line power of each family (``LINE_FAMILIES``)
    at ``sensor`` over that at ``source``, in the source's shaft angle, its ``HEARD_QUANTILE``
    over the windows of ``X`` where ``source`` alone is faulty (``y``, with impacts and turning
    enough to read a line); NaN where ``sensor`` is not a neighbour of ``source`` or fewer
    than ``MIN_HEARD_WINDOWS`` windows measure it.

    Parameters
    ----------
    features : OrderTrackingFeatures
        Fitted but for this attribute (its layout, band, orders and neighbours).
    X : array-like of shape (n_windows, n_steps, n_channels)
    y : ndarray of int, shape (n_windows, n_units)

    Returns
    -------
    ndarray of shape (n_units, n_units, len(LINE_FAMILIES))
    """
    n_units = features.n_units_
    ratios = [[[] for _ in range(n_units)] for _ in range(n_units)]
    picked = single_fault_windows(y)
    for start in range(0, len(picked), BATCH_WINDOWS):
        batch = picked[start:start + BATCH_WINDOWS]
        windows = read_rows(X, batch)
        power, centres, _ = band_power(windows[:, :, features.accelerometers_], features.fs,
                                       features.band, features.frame, features.hop)
        revolutions = motor_revolutions(windows[:, centres][:, :, features.angles_],
                                        features.gear_ratio_)
        for k, source in enumerate(np.argmax(y[batch] != 0, axis=1)):
            struck = impact_frames(power[k, :, source].sum(axis=1)[:, None])[:, 0]
            if struck.sum() < MIN_IMPACT_FRAMES:
                continue
            sensors = [source, *features.neighbours_[source]]
            levels = _family_levels(features, power[k][:, sensors], revolutions[k, :, source])
            if levels is not None:
                for sensor, heard in zip(sensors[1:], levels[1:] - levels[0]):
                    ratios[source][sensor].append(heard)
    heard = np.full((n_units, n_units, len(LINE_FAMILIES)), np.nan)
    for source in range(n_units):
        for sensor in range(n_units):
            if len(ratios[source][sensor]) >= MIN_HEARD_WINDOWS:
                heard[source, sensor] = np.quantile(ratios[source][sensor], HEARD_QUANTILE,
                                                    axis=0)
    return heard


def _family_levels(features, power, revolutions):
    """(n_sensors, n_families): log10 of each family's line power above the floor, summed over
    the band's bins, of each sensor's band power (n_frames, n_sensors, n_bins) in the shaft
    angle ``revolutions``, as ``OrderTrackingFeatures`` reads its ``{family}_level``; None
    where the shaft turned too little to read a line."""
    speed = np.gradient(revolutions) * features.fs / features.hop
    moving = speed > features.min_speed
    if not moving.any() or np.ptp(revolutions[moving]) < FLOOR_BINS / features.floor_halfwidth:
        return None
    n_sensors, n_bins = power.shape[1:]
    envelope = angle_domain(power.reshape(len(power), -1), revolutions, moving,
                            features.samples_per_rev)
    orders, spectrum = order_spectrum(envelope, features.samples_per_rev)
    centres, bands, _ = order_bands(orders, spectrum, features.line_bandwidth,
                                    features._highest_order())
    peak, floor = line_levels(centres, bands, list(features.orders_.values()),
                              features.tolerance, features.floor_halfwidth)
    excess = np.maximum(peak - np.maximum(floor, LEVEL_FLOOR), 0.0)
    names = list(features.orders_)
    levels = np.empty((n_sensors, len(LINE_FAMILIES)))
    for f, family in enumerate(LINE_FAMILIES.values()):
        rows = [names.index(name) for name in family]
        by_bin = excess[rows].reshape(len(rows), n_sensors, n_bins).sum(axis=0)
        levels[:, f] = np.log10(np.maximum(by_bin.sum(axis=1), LEVEL_FLOOR))
    return levels
