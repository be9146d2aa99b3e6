"""Diagnosis of one rolling-element bearing on one shaft, any machine: physics only.

A window holds the bearing housing's vibration and the shaft's angle. The resonance band's
short-time power (:func:`~gluondiag.features.order_tracking.band_power`) is resampled in the
shaft's angle (:func:`~gluondiag.features.order_tracking.angle_domain`), and the order
spectrum of its logarithm is read where each defect shows (the order-tracking core the robot's
per-joint diagnoser reads too):

- **outer race**: the line at BPFO against its local floor
  (its logarithm, scaled by the bins averaged: :func:`log_excess`);
- **inner race**: the line at BPFI;
- **rolling element**: the pairs of strikes
  (:func:`~gluondiag.features.order_tracking.pair_contrast`): a ball defect strikes both
  races once in each spin that puts it on the contact track, and those pairs, at random
  spins, raise the spectrum broadly at the multiples of 2 × BSF. The line at 2 × BSF itself
  is reported but not used: outer-race defects raise it too.

Before it is read, the spectrum loses the other sources the sensor hears
(:func:`~gluondiag.features.order_tracking.remove_lines`): the shaft's own orders and the
lines of other bearings on the shaft, except where one falls on this bearing's race lines.
There the two cannot be told apart (slip lets either wander by 2 %), and that race is
**unreadable** on this machine: never shown, and the verdict says why (the fan-end 6203 of the
CWRU rig: its BPFO, 3.053, beside the shaft's 3rd order, its BPFI, 4.947, beside the 5th).

Nothing is learned from faulty data: ``fit`` takes healthy windows only and standardises each
statistic by their mean and spread. A record of k windows (:meth:`verdict`) averages its
windows' order spectra (in bands of fixed width, as Welch's method) and reads the statistics
once: each is scaled by the square root of the bins it averages, so a healthy record's has
the distribution of a healthy window's, and a defect's grows with the revolutions. A location
is shown where its standardised statistic exceeds the prediction bound of a new healthy
record, Student's t with n - 1 degrees of freedom at the false-alarm rate shared among the
three statistics, times sqrt(1 + 1 / n) (the mean and spread come from n healthy windows,
which a Gaussian quantile would ignore). It holds if the healthy statistics are about
Gaussian, and it is checked on healthy windows and records that ``fit`` did not see.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from ..bearing import BEARING_6205_2RS, BallBearing
from ..features.order_tracking import (LEVEL_FLOOR, angle_domain, band_power,
                                       bearing_orders, line_levels, lines_overlap,
                                       motor_revolutions, order_bands,
                                       order_spectrum, pair_contrast, remove_lines,
                                       PAIR_HALFWIDTH, PAIR_HARMONICS)
from ..labels import FAULT_LOCATIONS, INNER_RACE, OUTER_RACE
from .calibration import PredictionBound
from ..validation import check_band, check_positive_int, check_sampling_rate, validate_windows

LOCATIONS = FAULT_LOCATIONS
"""The defect locations (``gluondiag.labels``), in the order of the statistics that show them."""
STATISTICS = ("bpfo_z", "bpfi_z", "pairs_z", "2bsf_z")
"""Per window: the BPFO and BPFI lines' excess, the pairs' and the 2 x BSF line's."""
NORMAL = "normal"
NOT_OBSERVABLE = "not observable"
MIN_HEALTHY_WINDOWS = 5
BAND_WIDTH_ORDERS = 0.1  # order bands a line is read in (as the robot's order tracking)
LINE_TOLERANCE = 0.02    # relative search half-width of a line (slip)
FLOOR_HALFWIDTH = 1.0    # orders around a line whose median is its floor


@dataclass(frozen=True)
class BearingVerdict:
    """What a record of windows says of its bearing.

    Attributes
    ----------
    locations : tuple of str
        The defect locations shown (``LOCATIONS``), strongest first; empty when none.
    z : dict
        Each location's standardised statistic over the record (read on its windows' mean
        order spectrum), and the 2 x BSF line's (``"2bsf line"``).
    p : dict
        Each statistic's one-sided p-value against healthy records (Student's t, see
        :meth:`BearingDiagnoser.threshold`).
    threshold : float
        The combined statistic above which a location is shown (NaN where no window is
        observable).
    n_windows : int
        Observable windows the verdict read (a window where the shaft turned less than
        ``min_revolutions`` is not read).
    unreadable : dict
        Location -> why it cannot be read on this machine (its line coincides with another
        source's, :attr:`BearingDiagnoser.unreadable_`): never shown, its z reported.
    orders, spectrum : ndarray
        The record's mean order spectrum it read (:meth:`BearingDiagnoser.record_spectrum`;
        empty for a single window's verdict).
    """

    locations: tuple
    z: dict
    p: dict
    threshold: float
    n_windows: int
    unreadable: dict = field(default_factory=dict)
    orders: np.ndarray = field(default_factory=lambda: np.empty(0))
    spectrum: np.ndarray = field(default_factory=lambda: np.empty(0))

    @property
    def label(self) -> str:
        """``"normal"``, ``"not observable"`` or the locations joined by ``" + "``."""
        if self.n_windows == 0:
            return NOT_OBSERVABLE
        return " + ".join(self.locations) if self.locations else NORMAL


def log_excess(ratio, bins: float) -> np.ndarray:
    """A level ratio over its floor as log(ratio) × sqrt(bins averaged): the spread of healthy
    ratios shrinks as 1 / sqrt(bins), and their logarithm is far less skewed than the ratio
    (a line's peak is the largest band near it), so that a mean and a spread from a few
    healthy windows describe it."""
    return np.log(np.maximum(np.asarray(ratio, dtype=float), LEVEL_FLOOR)) * np.sqrt(bins)


class BearingDiagnoser(BaseEstimator):
    """Physics-only diagnosis of one bearing from windows of its vibration and shaft angle.

    Parameters
    ----------
    fs : float
        Sampling rate [Hz].
    bearing : BallBearing or None, default=None
        The bearing's geometry; None: the 6205-2RS of ``gluondiag.bearing``.
    band : (float, float), default=(2000.0, 5000.0)
        Resonance band [Hz] the impacts ring in, below the Nyquist frequency.
    false_alarm_rate : float, default=0.01
        Share of healthy windows called faulty, in (0, 1), shared among the three locations.
    min_revolutions : float, default=10.0
        Shaft revolutions a window must turn to be read (a line's floor needs a few orders'
        resolution; below it the window is not observable).
    shaft_orders : bool, default=True
        Leave the shaft's own orders (1, 2, 3, ...: unbalance, misalignment, looseness) out
        of the spectrum before reading it
        (:func:`~gluondiag.features.order_tracking.remove_lines`), except where one falls on
        this bearing's race lines.
    other_bearings : sequence of BallBearing, default=()
        Bearings on the same shaft whose lines (BPFO, BPFI, 2 x BSF and their second and third
        multiples, and the inner race's shaft sidebands BPFI +- 1x, +- 2x: its defect turns
        through the load zone) the sensor hears too: left out the same way.
    frame, hop : int, default=64, 10
        Frame length and step of the short-time band power [samples].
    samples_per_rev : int, default=40
        Angle-domain bins per revolution (above twice the highest order read).

    Attributes
    ----------
    orders_ : dict
        The bearing's orders (:func:`~gluondiag.features.order_tracking.bearing_orders`).
    highest_order_ : float
        The highest order read (a line's floor, the pairs' third multiple).
    removed_orders_ : list of float
        The other sources' orders left out of the spectrum (``shaft_orders``,
        ``other_bearings``).
    unreadable_ : dict
        Location -> why its line cannot be told from another source's: a race line within
        the search of a shaft order or another bearing's line (slip lets either wander by
        ``LINE_TOLERANCE``; e.g. the 6203's BPFO, 3.053, beside the shaft's 3rd order). Such a
        location is never shown (the other source would raise it), and the verdict says so.
    reference_ : PredictionBound
        Mean and spread of each statistic (``STATISTICS``) over the healthy windows, and the
        bound a new healthy window or record exceeds.
    threshold_ : float
        The standardised statistic above which a window or a record shows a defect
        (:meth:`threshold`).
    n_healthy_ : int
        Observable healthy windows ``fit`` read.

    Notes
    -----
    ``X`` is (n_windows, n_steps, 2): channel 0 the vibration, channel 1 the shaft angle
    [rad] (:meth:`gluondiag.recordings.Recording.windows` cuts a recording into them).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(12_000) / 12_000.0
    >>> X = np.stack([np.column_stack([rng.normal(size=t.size), 2 * np.pi * 30.0 * t])
    ...               for _ in range(8)])                    # healthy, 30 rev/s
    >>> model = BearingDiagnoser(fs=12_000.0).fit(X)
    >>> model.verdict(X).label
    'normal'
    """

    def __init__(self, fs, *, bearing=None, band=(2000.0, 5000.0), false_alarm_rate=0.01,
                 min_revolutions=10.0, shaft_orders=True, other_bearings=(), frame=64,
                 hop=10, samples_per_rev=40):
        self.fs = fs
        self.bearing = bearing
        self.shaft_orders = shaft_orders
        self.other_bearings = other_bearings
        self.band = band
        self.false_alarm_rate = false_alarm_rate
        self.min_revolutions = min_revolutions
        self.frame = frame
        self.hop = hop
        self.samples_per_rev = samples_per_rev

    def fit(self, X, y=None):
        """Standardise the statistics on healthy windows.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, 2)
            Windows of a healthy bearing: vibration and shaft angle [rad].
        y : None
            Physics only: no labels (faulty windows would teach the threshold their defects).

        Returns
        -------
        self : BearingDiagnoser
        """
        if y is not None:
            raise ValueError("BearingDiagnoser learns from healthy windows only (physics "
                             "only): call fit(X) with windows of a healthy bearing, no labels")
        self._check_params()
        X = validate_windows(self, X, reset=True)
        if X.shape[2] != 2:
            raise ValueError(f"X must hold 2 channels (vibration, shaft angle [rad]), got "
                             f"{X.shape[2]}")
        bands, bins = self._spectra(X)
        observable = bins > 0
        if observable.sum() < MIN_HEALTHY_WINDOWS:
            raise ValueError(f"fit needs at least {MIN_HEALTHY_WINDOWS} healthy windows whose "
                             f"shaft turned {self.min_revolutions:g} revolutions, got "
                             f"{int(observable.sum())}: cut longer windows of a slow shaft")
        healthy = np.stack([self._read(bands[k], bins[k]) for k in np.flatnonzero(observable)])
        self.reference_ = PredictionBound().fit(healthy)
        self.n_healthy_ = int(observable.sum())
        self.threshold_ = self.threshold()
        return self

    def threshold(self) -> float:
        """The standardised statistic that a healthy window or record exceeds with
        probability ``false_alarm_rate`` / 3: t(n - 1) × sqrt(1 + 1 / n)."""
        check_is_fitted(self, "n_healthy_")
        return self.reference_.bound(self.false_alarm_rate / len(LOCATIONS))

    def standardised(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Each window's standardised statistics (n, 4, in ``STATISTICS`` order; NaN where
        not observable) and whether it is observable (n,)."""
        check_is_fitted(self)
        X = validate_windows(self, X, reset=False)
        bands, bins = self._spectra(X)
        z = np.full((len(X), len(STATISTICS)), np.nan)
        for k in np.flatnonzero(bins > 0):
            z[k] = self.reference_.standardise(self._read(bands[k], bins[k]))
        return z, bins > 0

    def predict(self, X) -> np.ndarray:
        """Each window's label: ``"normal"``, ``"not observable"`` or its locations joined by
        ``" + "`` (strongest first)."""
        z, observable = self.standardised(X)
        return np.asarray([self._verdict(row, int(seen)).label
                           for row, seen in zip(z, observable)], dtype=object)

    def verdict(self, X) -> BearingVerdict:
        """One verdict for windows of one record: their order spectra averaged (weighted by
        the bins each holds) and read once."""
        orders, mean, bins, n_windows = self.record_spectrum(X)
        z = (self.reference_.standardise(self._read(mean, bins)) if n_windows
             else np.full(len(STATISTICS), np.nan))
        return self._verdict(z, n_windows, orders, mean)

    def record_spectrum(self, X) -> tuple[np.ndarray, np.ndarray, float, int]:
        """The order spectrum a verdict reads: band centres [orders], the observable windows'
        mean spectrum of the log band power in bands of ``BAND_WIDTH_ORDERS`` (NaN where none
        is observable), the spectral bins each band averages and the windows used."""
        check_is_fitted(self)
        X = validate_windows(self, X, reset=False)
        bands, bins = self._spectra(X)
        seen = bins > 0
        centres = _band_centres(bands.shape[1])
        if not seen.any():
            return centres, np.full(bands.shape[1], np.nan), 0.0, 0
        return (centres, np.average(bands[seen], axis=0, weights=bins[seen]),
                float(bins[seen].sum()), int(seen.sum()))

    def _verdict(self, z, n_windows: int, *spectrum) -> BearingVerdict:
        """The verdict of standardised statistics ``z`` (``STATISTICS`` order: the three
        locations', then the 2 x BSF line's) read on ``n_windows`` windows."""
        names = LOCATIONS + ("2bsf line",)
        if n_windows == 0:
            nan = dict.fromkeys(names, float("nan"))
            return BearingVerdict((), nan, nan, float("nan"), 0, dict(self.unreadable_),
                                  *spectrum)
        threshold = self.threshold_
        shown = sorted((k for k in range(len(LOCATIONS))
                        if z[k] > threshold and LOCATIONS[k] not in self.unreadable_),
                       key=lambda k: -z[k])
        return BearingVerdict(
            tuple(LOCATIONS[k] for k in shown),
            {name: float(v) for name, v in zip(names, z)},
            {name: float(p) for name, p in zip(names, self.reference_.p_value(z))},
            threshold, n_windows, dict(self.unreadable_), *spectrum)

    def _check_params(self) -> None:
        fs = check_sampling_rate(self.fs)
        check_band(self.band, fs)
        check_positive_int("frame", self.frame, minimum=2)
        check_positive_int("hop", self.hop)
        check_positive_int("samples_per_rev", self.samples_per_rev, minimum=4)
        rate = self.false_alarm_rate
        if not (isinstance(rate, (int, float)) and 0.0 < rate < 1.0):
            raise ValueError(f"false_alarm_rate must be in (0, 1), got {rate!r}")
        if not (np.isfinite(self.min_revolutions) and self.min_revolutions > 0):
            raise ValueError(f"min_revolutions must be positive, got {self.min_revolutions!r}")
        bearing = BEARING_6205_2RS if self.bearing is None else self.bearing
        if not isinstance(bearing, BallBearing):
            raise ValueError(f"bearing must be a gluondiag.bearing.BallBearing, got "
                             f"{bearing!r}")
        self.orders_ = bearing_orders(bearing)
        for other in self.other_bearings:
            if not isinstance(other, BallBearing):
                raise ValueError(f"other_bearings must hold gluondiag.bearing.BallBearing, got "
                                 f"{other!r}")
        highest = max(self.orders_["bpfi"] * (1 + LINE_TOLERANCE) + FLOOR_HALFWIDTH,
                      PAIR_HARMONICS * self.orders_["2bsf"] + PAIR_HALFWIDTH)
        self.highest_order_ = highest
        self.own_lines_ = [k * self.orders_[name] for name in ("bpfo", "bpfi") for k in (1, 2, 3)]
        sources = _other_sources(highest, self.shaft_orders, self.other_bearings)
        self.removed_orders_ = list(sources.values())
        self.unreadable_ = _confounded({OUTER_RACE: self.orders_["bpfo"],
                                        INNER_RACE: self.orders_["bpfi"]}, sources)
        if self.samples_per_rev / 2 <= highest:
            raise ValueError(f"samples_per_rev={self.samples_per_rev} resolves orders up to "
                             f"{self.samples_per_rev / 2:g}; this bearing's lines reach "
                             f"{highest:.2f}: use at least {int(2 * highest) + 1}")

    def _spectra(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Each window's order spectrum of the log band power in bands of
        ``BAND_WIDTH_ORDERS`` (n, n_bands) and the spectral bins each band averages (n,; 0
        where the shaft turned less than ``min_revolutions``)."""
        power, centres, _ = band_power(X[:, :, :1], self.fs, self.band, self.frame, self.hop)
        total = power[:, :, 0].sum(axis=2)                      # (n, frames)
        revolutions = motor_revolutions(X[:, centres, 1:], [1.0])[:, :, 0]
        n_bands = int(np.floor(self.highest_order_ / BAND_WIDTH_ORDERS)) + 1
        bands = np.full((len(X), n_bands), np.nan)
        bins = np.zeros(len(X))
        for k in range(len(X)):
            moving = np.gradient(revolutions[k]) > 0
            if not moving.any() or np.ptp(revolutions[k][moving]) < self.min_revolutions:
                continue
            envelope = angle_domain(total[k][:, None], revolutions[k], moving,
                                    self.samples_per_rev)
            orders, spectrum = order_spectrum(np.log(np.maximum(envelope, LEVEL_FLOOR)),
                                              self.samples_per_rev)
            _, banded, bins[k] = order_bands(orders, spectrum, BAND_WIDTH_ORDERS,
                                             self.highest_order_)
            bands[k] = banded[:, 0]
        return bands, bins

    def _read(self, bands, bins: float) -> np.ndarray:
        """The statistics (``STATISTICS``) of one order-band spectrum whose bands average
        ``bins`` spectral bins each."""
        centres = _band_centres(len(bands))
        bands = remove_lines(centres, bands[:, None], self.removed_orders_, self.own_lines_,
                             LINE_TOLERANCE, BAND_WIDTH_ORDERS)
        lines = [self.orders_["bpfo"], self.orders_["bpfi"], self.orders_["2bsf"]]
        peak, floor = line_levels(centres, bands, lines, LINE_TOLERANCE, FLOOR_HALFWIDTH)
        excess = log_excess(peak[:, 0] / floor[:, 0], bins)
        pairs = log_excess(pair_contrast(centres, bands, self.orders_["2bsf"])[0],
                           2 * PAIR_HALFWIDTH / BAND_WIDTH_ORDERS * bins)
        return np.array([excess[0], excess[1], pairs, excess[2]])


def _band_centres(n_bands: int) -> np.ndarray:
    """Centres [orders] of the order bands a spectrum is read in (as :func:`order_bands`)."""
    return (np.arange(n_bands) + 0.5) * BAND_WIDTH_ORDERS


def _other_sources(highest: float, shaft_orders: bool, other_bearings) -> dict:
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


def _confounded(lines: dict, sources: dict) -> dict:
    """Location -> why: each of ``lines`` (location -> order) that cannot be told from a
    source's (name -> order) line (:func:`~gluondiag.features.order_tracking.lines_overlap`,
    as :func:`~gluondiag.features.order_tracking.remove_lines` judges it)."""
    found = {}
    for location, line in lines.items():
        near = [(abs(order - line), name, order) for name, order in sources.items()
                if lines_overlap(line, order, LINE_TOLERANCE, BAND_WIDTH_ORDERS)]
        if near:
            _, name, order = min(near)
            found[location] = (f"its line at order {line:.3f} lies within slip of "
                               f"{name} ({order:.3f})")
    return found
