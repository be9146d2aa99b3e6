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

A joint's features are laid out by one table (:data:`FEATURE_BLOCKS`, :meth:`OrderTrackingFeatures.
columns`): their names, their neutral values and the columns a model selects follow from it.
"""

from __future__ import annotations

import functools

import numpy as np
from joblib import Parallel, delayed
from sklearn.utils.validation import check_is_fitted

from .. import channels as layouts
from ..bearing import BEARING_6205_2RS, LINE_FAMILIES, RESONANCE_BAND_HZ, bearing_orders
from ..mapped import read_rows
from ..orders import (FLOOR_HALFWIDTH_ORDERS, LEVEL_FLOOR, LINE_BANDWIDTH_ORDERS,
                      LINE_TOLERANCE, PAIR_HALFWIDTH, angle_domain, band_frequencies,
                      banded_order_spectrum,
                      highest_order, impact_frames, line_excess, line_levels, pair_contrast,
                      shaft_band_power, shaft_motion)
from ..progress import progress_bar
from ..validation import check_positive_int, check_sampling_rate
from ._base import WindowTransformer

BATCH_WINDOWS = 8  # windows whose short-time power is held at a time (~4.5 MB each at 10 kHz)
FLOOR_BINS = 2.1  # a line's floor needs bins up to ~2 resolutions away: revolutions >= 2.1/half
LINE_NAMES = (*bearing_orders(), "2bsf_pairs")
"""The lines a joint's features read: the bearing orders and the ball defect's pairs
(:func:`~gluondiag.orders.pair_contrast`)."""
FEATURE_BLOCKS = ("band lines", "full lines", "neighbour lines", "shares", "profiles",
                  "revolutions", "speed", "levels", "floor level")
"""The blocks of a joint's feature row, in order (:meth:`OrderTrackingFeatures.columns`)."""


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
        self.frequencies_ = band_frequencies(fs, self.band, frame)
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
        power, revolutions = shaft_band_power(batch, self.fs, self.band, self.frame, self.hop,
                                              self.accelerometers_, self.angles_,
                                              self.gear_ratio_)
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

    def columns(self, blocks, families=None) -> tuple[int, ...]:
        """Indices in a joint's feature row of the ``blocks`` named (:data:`FEATURE_BLOCKS`), in
        row order, leaving out the columns of line families (``LINE_FAMILIES``) not among
        ``families`` (None: every family)."""
        check_is_fitted(self)
        families = tuple(LINE_FAMILIES) if families is None else tuple(families)
        return _layout_columns(len(self.frequencies_), tuple(blocks), families)

    def _names(self) -> tuple[str, ...]:
        return tuple(name for _, name, _ in _layout(len(self.frequencies_)))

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
            return self._neutral(turned, log_speed, n_bins)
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

    def _families(self, excess: np.ndarray, own_excess: np.ndarray) -> dict:
        """The family blocks: each family's share of the line power above the floor per bin,
        its mean line excess per bin and its absolute level, from the lines' power excess and
        log-envelope excess per bin (n_orders, n_bins)."""
        names, n_bins = list(self.orders_), excess.shape[1]
        shares, profiles, levels = [], [], []
        for family in LINE_FAMILIES.values():
            rows = [names.index(name) for name in family]
            power_by_bin = excess[rows].sum(axis=0)
            total = power_by_bin.sum()
            shares.append(power_by_bin / total if total > 0 else np.full(n_bins, 1.0 / n_bins))
            profiles.append(own_excess[rows].mean(axis=0))
            levels.append(np.log10(max(total, LEVEL_FLOOR)))
        return {"shares": np.concatenate(shares), "profiles": np.concatenate(profiles),
                "levels": levels}

    def _neutral(self, turned: float, log_speed: float, n_bins: int) -> np.ndarray:
        """The features of a joint that turned too little to read (:data:`FEATURE_BLOCKS`)."""
        n_families, level = len(LINE_FAMILIES), np.log10(LEVEL_FLOOR)
        blocks = dict.fromkeys(("band lines", "full lines", "neighbour lines"),
                               np.zeros(len(LINE_NAMES)))
        blocks.update({"shares": np.full(n_families * n_bins, 1.0 / n_bins),
                       "profiles": np.zeros(n_families * n_bins), "revolutions": [turned],
                       "speed": [log_speed], "levels": np.full(n_families, level),
                       "floor level": [level]})
        return np.concatenate([blocks[block] for block in FEATURE_BLOCKS])


def _layout(n_bins: int) -> tuple[tuple[str, str, str | None], ...]:
    """(block, name, line family or None) of each column of a joint's features, in order."""
    family_of = {line: family for family, lines in LINE_FAMILIES.items() for line in lines}
    family_of["2bsf_pairs"] = "bsf"
    columns = [(block, f"{line}{suffix}", family_of.get(line))
               for block, suffix in (("band lines", "_z"), ("full lines", "_full_z"),
                                     ("neighbour lines", "_neighbour_z"))
               for line in LINE_NAMES]
    columns += [(block, f"{family}_{kind}_{k}", family)
                for block, kind in (("shares", "share"), ("profiles", "bin_z"))
                for family in LINE_FAMILIES for k in range(n_bins)]
    columns += [("revolutions", "revolutions", None), ("speed", "log_speed", None)]
    columns += [("levels", f"{family}_level", family) for family in LINE_FAMILIES]
    return (*columns, ("floor level", "floor_level", None))


@functools.lru_cache(maxsize=256)
def _layout_columns(n_bins: int, blocks: tuple, families: tuple) -> tuple[int, ...]:
    """:meth:`OrderTrackingFeatures.columns`, looked up once per layout (a model's ``predict``
    asks for a dozen selections)."""
    unknown = set(blocks) - set(FEATURE_BLOCKS)
    if unknown:
        raise ValueError(f"unknown feature blocks {sorted(unknown)}; use {FEATURE_BLOCKS}")
    return tuple(i for i, (block, _, family) in enumerate(_layout(n_bins))
                 if block in blocks and (family is None or family in families))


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
