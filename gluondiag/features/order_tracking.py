"""Computed order tracking of the arm (or any machine of geared shafts): per-joint bearing-order
features of windows of accelerometers and joint angles, read by
:class:`~gluondiag.pipeline.JointDiagnoser`.

Each joint's impact envelope is resampled in its motor shaft's angle (gear ratio × joint
angle, from the encoders) and its order spectrum read at the bearing's orders, with the order
analysis of :mod:`gluondiag.orders` (a robot joint never turns at constant speed: in time its
lines smear, in its shaft's angle they stand at fixed orders).

Why a neighbour's impacts are taken out of a joint's channel: a defect's impacts travel along
the arm and reach the neighbouring housings' sensors too, weaker. Not periodic in this joint's
shaft angle, they raise its envelope's floor and bury a smaller defect of its own (the hard
case of a multi-joint fault). Fitted on windows with their fault codes,
:class:`OrderTrackingFeatures` measures how loud each joint's impacts are at each sensor
(:mod:`.line_coupling`) and sets, for each pair of neighbours, the ratio between what either
joint's impacts give; a frame of joint j's channel is then left out of j's own envelope where
neighbour k's channel holds an impact and j's channel is quieter, against k's, than j's own
impacts would make it.

A joint's features are laid out by one table (:mod:`.joint_layout`): their names, their
neutral values and the columns a model selects (:meth:`OrderTrackingFeatures.columns`).
"""

from __future__ import annotations

import numpy as np
from joblib import Parallel, delayed, effective_n_jobs
from sklearn.utils.validation import check_is_fitted

from .. import channels as layouts
from .._lazy import moved_attributes
from ..bearing import BEARING_6205_2RS, LINE_FAMILIES, RESONANCE_BAND_HZ, bearing_orders
from ..mapped import read_rows
from ..orders import (FLOOR_HALFWIDTH_ORDERS, LEVEL_FLOOR, LINE_BANDWIDTH_ORDERS, LINE_TOLERANCE,
                      PAIR_HALFWIDTH, angle_domain, band_frequencies, banded_order_spectrum,
                      check_samples_per_rev, highest_order, line_excess, line_levels, pair_contrast,
                      shaft_band_power, shaft_motion)
from ..progress import progress_bar
from ..validation import check_positive_int, check_sampling_rate
from ._base import WindowTransformer
from ._units import gear_ratio_of, neighbour_impacts, neighbours_of
from .joint_layout import FEATURE_BLOCKS, feature_layout, layout_columns, neutral_features

BATCH_WINDOWS = 8  # windows whose short-time power is held at a time (~4.5 MB each at 10 kHz)
FLOOR_BINS = 2.1  # a line's floor needs bins up to ~2 resolutions away: revolutions >= 2.1/half


# the order-analysis core lived here before 0.9.2 (the names this module still imports aside)
__getattr__ = moved_attributes(__name__, {
    "gluondiag.orders": ("band_power", "impact_frames", "line_search", "lines_overlap",
                         "motor_revolutions", "order_bands", "order_spectrum", "remove_lines",
                         "PAIR_HARMONICS"),
    "gluondiag.bearing": ("FAMILY_LOCATIONS",)}, since="0.9.2", until="0.10")

class OrderTrackingFeatures(WindowTransformer):
    """Per-joint bearing-order features of windows of accelerometers and joint angles.

    The arm's six joints by default; any machine's units (shafts, each with a bearing, an
    accelerometer and an angle) by their ``gear_ratio`` and ``neighbours``. For each joint j
    (:mod:`gluondiag.orders`), the short-time power of the resonance band of its own
    accelerometer and of its neighbours' (j - 1, j + 1 by default) is resampled in joint j's
    motor-shaft angle over the frames where the shaft turns faster than ``min_speed``; the
    order spectra of its logarithm (the lines, robust to a louder neighbour's impacts) and of
    itself (the absolute levels), in bands of ``line_bandwidth`` orders, are read at the
    bearing orders against the local floor. The features of each joint come in the blocks of
    :mod:`~gluondiag.features.joint_layout`, named there.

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
        Width [orders] of the bands the order spectrum is averaged into: as wide as a
        slipping line (1-2 % of BPFI), so that a line is read in a band of the same width
        whatever the revolutions.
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
        Name -> order of the lines read (:func:`~gluondiag.bearing.bearing_orders`).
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
        if "gear_ratio_" in state:  # fitted by 0.9.0: no in-step reading
            state.setdefault("heard_level_", None)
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
        self.frequencies_ = band_frequencies(fs, self.band, frame)
        self.gear_ratio_ = gear_ratio_of(self.gear_ratio)
        self.n_units_ = len(self.gear_ratio_)
        self.neighbours_ = neighbours_of(self.neighbours, self.n_units_)
        layout = layouts.check_layout(self.channels, self.n_units_)
        accelerometers, angles = layouts.unit_channels(self.n_units_)
        self.accelerometers_ = np.asarray(layouts.require(layout, accelerometers,
                                                          "order tracking", self.n_units_))
        self.angles_ = np.asarray(layouts.require(layout, angles, "order tracking",
                                                  self.n_units_))
        self.orders_ = bearing_orders(BEARING_6205_2RS if self.bearing is None else self.bearing)
        check_samples_per_rev(self.samples_per_rev, self._highest_order(),
                              "the bearing lines and their floor")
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
        batches = _batches(len(X), 1 if self.n_jobs is None else effective_n_jobs(self.n_jobs))
        with progress_bar(total=len(X), unit="window", desc="order tracking", enabled=progress,
                          leave=False) as bar:
            if self.n_jobs in (None, 1) or len(batches) <= 1:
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
        power, revolutions = shaft_band_power(batch, self.fs, self.band, self.frame, self.hop,
                                              self.accelerometers_, self.angles_,
                                              self.gear_ratio_)
        rows = []
        for k in range(len(batch)):
            heard = neighbour_impacts(power[k], getattr(self, "gate_boundary_", None),
                                      self.neighbours_)
            rows.append([self._joint(power[k], revolutions[k, :, joint], joint, heard[:, joint])
                         for joint in range(self.n_units_)])
        return np.stack(rows)

    def get_feature_names_out(self, input_features=None):
        """``j1_bpfo_z`` … ``j6_floor_level``: unit by unit, ``feature_names_`` each."""
        check_is_fitted(self)
        return np.asarray([f"j{joint}_{name}" for joint in range(1, self.n_units_ + 1)
                           for name in self.feature_names_], dtype=object)

    def columns(self, blocks, families=None) -> tuple[int, ...]:
        """Indices in a joint's feature row of the ``blocks`` named (:data:`FEATURE_BLOCKS`), in
        row order, leaving out the columns of line families (``LINE_FAMILIES``) not among
        ``families`` (None: every family)."""
        check_is_fitted(self)
        families = tuple(LINE_FAMILIES) if families is None else tuple(families)
        return layout_columns(len(self.frequencies_), tuple(blocks), families)

    def _names(self) -> tuple[str, ...]:
        return tuple(name for _, name, _ in feature_layout(len(self.frequencies_)))

    def _highest_order(self) -> float:
        """The highest order a line or its floor reaches."""
        return highest_order(self.orders_.values(), self.orders_["2bsf"], self.tolerance,
                             self.floor_halfwidth)

    def _joint(self, power: np.ndarray, revolutions: np.ndarray, joint: int,
               heard: np.ndarray) -> np.ndarray:
        """One joint's features from the window's band power (n_frames, 6, n_bins), the
        joint's shaft angle at the frames [rev] and the frames its channel hears a neighbour's
        impact in."""
        n_bins = power.shape[2]
        speed, moving, turned = shaft_motion(revolutions, self.fs, self.hop, self.min_speed)
        log_speed = float(np.log10(speed[moving].mean())) if moving.any() else 0.0
        if turned < FLOOR_BINS / self.floor_halfwidth:
            return neutral_features(n_bins, turned, log_speed)
        sensors = [joint, *self.neighbours_[joint]]
        envelopes = self._envelopes(power, revolutions, sensors, moving, heard)
        blocks = self._read(envelopes, len(sensors), n_bins)
        blocks.update({"revolutions": [turned], "speed": [log_speed]})
        return np.concatenate([blocks[block] for block in FEATURE_BLOCKS])

    def _envelopes(self, power, revolutions, sensors, moving, heard) -> np.ndarray:
        """Angle-domain band power of the joint's sensor and its neighbours' (n_angle_bins,
        len(sensors) * n_bins); the joint's own read only where it hears no neighbour's impact,
        unless that leaves fewer than half of the moving frames."""
        n_bins = power.shape[2]
        envelopes = angle_domain(power[:, sensors].reshape(len(power), -1), revolutions, moving,
                                 self.samples_per_rev)
        kept = moving & ~heard
        if heard.any() and kept.sum() > moving.sum() / 2:
            own = angle_domain(power[:, sensors[0]], revolutions, kept, self.samples_per_rev)
            length = min(len(own), len(envelopes))
            envelopes = np.hstack([own[:length], envelopes[:length, n_bins:]])
        return envelopes

    def _read(self, envelopes: np.ndarray, n_sensors: int, n_bins: int) -> dict:
        """The line blocks of a joint's features (:data:`FEATURE_BLOCKS`) from its envelopes."""
        own = envelopes[:, :n_bins]
        # Lines are read in the log envelope: a louder neighbour's impacts, not periodic in this
        # shaft's angle, would otherwise raise the floor and mask a smaller defect here. The
        # absolute levels (and the band shares) come from the power envelope of the own channel.
        logs = np.hstack([envelopes, own.sum(axis=1, keepdims=True)])
        logs = np.log(np.maximum(logs, LEVEL_FLOOR))  # (order_spectrum removes the mean)
        centres, bands, per_band = banded_order_spectrum(
            np.hstack([logs, own]), self.samples_per_rev, self.line_bandwidth,
            self._highest_order())
        targets = list(self.orders_.values())
        peak, floor = line_levels(centres, bands, targets, self.tolerance, self.floor_halfwidth)
        floor = np.maximum(floor, LEVEL_FLOOR)
        n_logs = logs.shape[1]
        # the ball defect's pairs of strikes, as one more "line" of each channel
        ratio = np.vstack([peak[:, :n_logs] / floor[:, :n_logs],
                           pair_contrast(centres, bands[:, :n_logs], self.orders_["2bsf"])])
        per_sensor = ratio[:, :-1].reshape(len(ratio), n_sensors, n_bins).mean(axis=2)
        # the strongest of each line in the neighbours' channels: a defect here rings loudest
        # at this sensor, while a neighbour's defect whose shaft turns in step with this one
        # (its lines then fall at fixed orders of this angle too) rings loudest at its own
        beside = per_sensor[:, 1:].max(axis=1) if n_sensors > 1 else np.ones(len(ratio))
        # a line is read in one band, the pairs' contrast in regions of 2 x PAIR_HALFWIDTH
        averaged = np.r_[np.full(len(targets), per_band),
                         2 * PAIR_HALFWIDTH / self.line_bandwidth * per_band]
        blocks = {"band lines": line_excess(per_sensor[:, 0], 1.0, averaged),
                  "full lines": line_excess(ratio[:, -1], 1.0, averaged),
                  "neighbour lines": line_excess(beside, 1.0, averaged)}
        power_peak, power_floor = peak[:, n_logs:], floor[:, n_logs:]
        blocks.update(self._families(np.maximum(power_peak - power_floor, 0.0),
                                     line_excess(ratio[:len(targets), :n_bins], 1.0, per_band)))
        blocks["floor level"] = [np.log10(power_floor[list(self.orders_).index("bpfo")].sum())]
        return blocks

    def _family_sums(self, excess: np.ndarray) -> np.ndarray:
        """Each of ``LINE_FAMILIES``: its lines' rows of ``excess`` (n_orders, ...) summed."""
        names = list(self.orders_)
        return np.stack([excess[[names.index(name) for name in family]].sum(axis=0)
                         for family in LINE_FAMILIES.values()])

    def _families(self, excess: np.ndarray, own_excess: np.ndarray) -> dict:
        """The family blocks: each family's share of the line power above the floor per bin,
        its mean line excess per bin and its absolute level, from the lines' power excess and
        log-envelope excess per bin (n_orders, n_bins)."""
        n_bins, shares, levels = excess.shape[1], [], []
        sizes = np.array([len(family) for family in LINE_FAMILIES.values()])[:, None]
        profiles = self._family_sums(own_excess) / sizes
        for power_by_bin in self._family_sums(excess):
            total = power_by_bin.sum()
            shares.append(power_by_bin / total if total > 0 else np.full(n_bins, 1.0 / n_bins))
            levels.append(np.log10(max(total, LEVEL_FLOOR)))
        return {"shares": np.concatenate(shares), "profiles": profiles.ravel(), "levels": levels}


def _batches(n_windows: int, n_workers: int) -> list[slice]:
    """Batches of at most ``BATCH_WINDOWS`` windows, as many as a multiple of the workers and
    of sizes that differ by one at most, so that every worker gets the same share."""
    count = -(-n_windows // BATCH_WINDOWS)
    if n_workers > 1 and count > 1:
        count = -(-count // n_workers) * n_workers
    edges = np.linspace(0, n_windows, count + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]
