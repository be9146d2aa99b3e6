"""Order analysis of any shaft, the core both diagnosers read: windows of vibration and shaft
angle to order spectra, and the bearing lines in them.

A bearing defect strikes a fixed number of times per shaft revolution (its orders,
:func:`gluondiag.bearing.bearing_orders`) however the shaft's speed varies; in time the impact
rate sweeps and its envelope-spectrum lines smear. Resampled in the shaft angle the impacts
are periodic again, and their lines stand at fixed orders.

- :func:`shaft_band_power`: windows to the short-time power of the resonance band
  (:func:`band_power`, the squared envelope of each sub-band) and each shaft's angle
  (:func:`motor_revolutions`, counting both directions: a ball passes whichever way it turns).
- :func:`shaft_motion`: the one rule for where a shaft turns (the frames an order spectrum
  reads).
- :func:`angle_domain`: frames averaged into bins of 1/``samples_per_rev`` revolution.
- :func:`banded_order_spectrum` (:func:`order_spectrum`, :func:`order_bands`): the power
  spectral density over orders, averaged into bands of a fixed width in orders.
- :func:`line_levels`, :func:`line_excess`: each line's level (its largest band within a
  tolerance) against the local floor (the median of the bands around it), and its excess in
  units of the floor's own spread, which a healthy shaft gives the same distribution however
  far it turned; :func:`highest_order`: how far a reading reaches.
- :func:`pair_contrast`: the broad trace of a ball defect's pairs of strikes.
- :func:`remove_lines`, :func:`lines_overlap`, :func:`line_search`: other sources' lines (the
  shaft's orders, other bearings') taken out, and where they cannot be told apart.
- :func:`impact_frames`: the frames where a channel stands far above its running median.

Why bands of a fixed width: the order resolution of a window is one over the revolutions its
shaft turned. Read in bins of that resolution, the largest of the bins within a line's slip
tolerance is the largest of more noise bins the further the shaft turned, so a healthy line
rose with the revolutions (by about 3 dB from 10 to 80 revolutions) and a model learned on one
program raised false alarms on a faster one. Averaged over bands of a fixed width, a line is
read in the same number of bands whatever the revolutions, and its noise shrinks as more bins
are averaged; :func:`line_excess` scales it by that, so the healthy statistic keeps its
distribution and a defect's grows with the square root of the revolutions (the evidence).
"""

from ._lines import (FLOOR_HALFWIDTH_ORDERS, LINE_BANDWIDTH_ORDERS, LINE_TOLERANCE,
                     MIN_SAMPLES_PER_REV, PAIR_HALFWIDTH, PAIR_HARMONICS, check_samples_per_rev, highest_order, line_excess, line_levels,
                     line_search, lines_overlap, pair_contrast, remove_lines)
from ._spectra import (IMPACT_FACTOR, IMPACT_MEDIAN_FRAMES, LEVEL_FLOOR, angle_domain,
                       band_frequencies, band_power, banded_order_spectrum, impact_frames,
                       motor_revolutions, order_bands, order_spectrum, shaft_band_power,
                       shaft_motion)

__all__ = [
    "FLOOR_HALFWIDTH_ORDERS", "IMPACT_FACTOR", "IMPACT_MEDIAN_FRAMES", "LEVEL_FLOOR",
    "LINE_BANDWIDTH_ORDERS", "LINE_TOLERANCE", "MIN_SAMPLES_PER_REV", "PAIR_HALFWIDTH",
    "PAIR_HARMONICS",
    "angle_domain", "band_frequencies", "band_power", "banded_order_spectrum",
    "check_samples_per_rev", "highest_order", "impact_frames", "line_excess", "line_levels",
    "line_search", "lines_overlap",
    "motor_revolutions", "order_bands", "order_spectrum", "pair_contrast", "remove_lines",
    "shaft_band_power", "shaft_motion",
]
