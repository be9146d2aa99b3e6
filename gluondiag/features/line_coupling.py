"""How a defect's impacts reach the neighbours' sensors, measured on the training windows
where one unit alone is faulty (``OrderTrackingFeatures.gate_boundary_`` and
``heard_level_``).

- Frame by frame: the power ratio of each sensor to the faulty unit's over its impact frames
  sets the neighbour gate's boundary (a frame a unit's channel hears more quietly than that
  is its neighbour's impact).
- Line by line: each of the faulty unit's line families' power above the floor, read in its
  own shaft angle at its own sensor and at each neighbour's: where two motors turn in step,
  a healthy unit's own lines are its neighbour's defect heard that way, and no louder
  (:meth:`gluondiag.pipeline.JointDiagnoser.verdict`).
"""

from __future__ import annotations

import numpy as np

from ..bearing import LINE_FAMILIES
from ..mapped import read_rows
from ..orders import (LEVEL_FLOOR, angle_domain, banded_order_spectrum, impact_frames, line_levels,
                      shaft_band_power, shaft_motion)
from .order_tracking import BATCH_WINDOWS, FLOOR_BINS

HEARD_QUANTILE = 0.9
"""The share of single-fault windows whose ratio stays at or below ``heard_level_``."""
MIN_HEARD_WINDOWS = 5
"""Single-fault windows of a unit with impacts needed to measure what its neighbours hear."""
COUPLING_WINDOWS = 200
"""Single-fault training windows that measure how impacts travel."""
MIN_IMPACT_FRAMES = 20
"""Impact frames of a window's faulty unit that measure its coupling."""


def measure_coupling(features, X, y):
    """How impacts travel between the units' sensors, from the windows of ``X`` where one unit
    alone is faulty (``y``; ``single_fault_windows``), in one pass over them.

    Parameters
    ----------
    features : OrderTrackingFeatures
        Fitted but for these attributes (its layout, band, orders and neighbours).
    X : array-like of shape (n_windows, n_steps, n_channels)
    y : ndarray of int, shape (n_windows, n_units)

    Returns
    -------
    gate_boundary : ndarray of shape (n_units, n_units) or None
        ``b[j, k] = sqrt(c[k, j] / c[j, k])``, ``c[k, j]`` the median power ratio of sensor j
        to sensor k over the impact frames of windows where only unit k is faulty: the
        geometric mean of the ratio k's impacts give at j and the one j's own give; None
        where a unit has no such window with impacts.
    heard_level : ndarray of shape (n_units, n_units, len(LINE_FAMILIES))
        ``[source, sensor, family]``: log10 of the family's line power at ``sensor`` over that
        at ``source``, in the source's shaft angle, its ``HEARD_QUANTILE`` over the same
        windows (those that turn enough to read a line); NaN where ``sensor`` is not a
        neighbour of ``source`` or fewer than ``MIN_HEARD_WINDOWS`` windows measure it.
    """
    n_units = features.n_units_
    frame_ratios = [[] for _ in range(n_units)]
    line_ratios = [[[] for _ in range(n_units)] for _ in range(n_units)]
    picked = single_fault_windows(y)
    for start in range(0, len(picked), BATCH_WINDOWS):
        batch = picked[start:start + BATCH_WINDOWS]
        windows = read_rows(X, batch)
        power, revolutions = shaft_band_power(windows, features.fs, features.band,
                                              features.frame, features.hop,
                                              features.accelerometers_, features.angles_,
                                              features.gear_ratio_)
        for k, source in enumerate(np.argmax(y[batch] != 0, axis=1)):
            frames = power[k].sum(axis=2)
            struck = impact_frames(frames[:, [source]])[:, 0]
            if struck.sum() < MIN_IMPACT_FRAMES:
                continue
            frame_ratios[source].append(np.median(frames[struck] / frames[struck, source, None],
                                                  axis=0))
            sensors = [source, *features.neighbours_[source]]
            levels = _family_levels(features, power[k][:, sensors], revolutions[k, :, source])
            if levels is not None:
                for sensor, heard in zip(sensors[1:], levels[1:] - levels[0]):
                    line_ratios[source][sensor].append(heard)
    boundary = None
    if all(frame_ratios):
        # [source, sensor]
        coupling = np.stack([np.median(found, axis=0) for found in frame_ratios])
        boundary = np.sqrt(coupling.T / coupling).astype(np.float64)
    heard = np.full((n_units, n_units, len(LINE_FAMILIES)), np.nan)
    for source in range(n_units):
        for sensor in range(n_units):
            if len(line_ratios[source][sensor]) >= MIN_HEARD_WINDOWS:
                heard[source, sensor] = np.quantile(line_ratios[source][sensor],
                                                    HEARD_QUANTILE, axis=0)
    return boundary, heard


def _family_levels(features, power, revolutions):
    """(n_sensors, n_families): log10 of each family's line power above the floor, summed over
    the band's bins, of each sensor's band power (n_frames, n_sensors, n_bins) in the shaft
    angle ``revolutions``, as ``OrderTrackingFeatures`` reads its ``{family}_level``; None
    where the shaft turned too little to read a line."""
    _, moving, turned = shaft_motion(revolutions, features.fs, features.hop, features.min_speed)
    if turned < FLOOR_BINS / features.floor_halfwidth:
        return None
    n_sensors, n_bins = power.shape[1:]
    envelope = angle_domain(power.reshape(len(power), -1), revolutions, moving,
                            features.samples_per_rev)
    centres, bands, _ = banded_order_spectrum(envelope, features.samples_per_rev,
                                              features.line_bandwidth, features._highest_order())
    peak, floor = line_levels(centres, bands, list(features.orders_.values()),
                              features.tolerance, features.floor_halfwidth)
    excess = np.maximum(peak - np.maximum(floor, LEVEL_FLOOR), 0.0)
    by_bin = features._family_sums(excess.reshape(len(excess), n_sensors, n_bins))
    return np.log10(np.maximum(by_bin.sum(axis=2), LEVEL_FLOOR)).T


def single_fault_windows(y) -> np.ndarray:
    """Up to ``COUPLING_WINDOWS`` of the windows (rows of fault codes ``y``) where one unit alone
    is faulty, spread evenly over them: what measures how impacts travel."""
    single = np.flatnonzero((np.asarray(y) != 0).sum(axis=1) == 1)
    if not len(single):
        return single
    return single[np.unique(np.linspace(0, len(single) - 1, COUPLING_WINDOWS).astype(int))]
