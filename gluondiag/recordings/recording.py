"""A vibration recording of one machine: its channels, its rate, its shaft's angle and what is
known of it."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._worded import WordedError
from ..bearing import BallBearing

ARGUMENT_NAMES = {"fs": "fs=", "rpm": "rpm=", "tachometer": "tachometer=", "angle": "angle=",
                  "speed": "rpm= (a constant speed), tachometer= (a pulse channel) or angle= "
                  "(an angle channel [rad])", "channels": "channels=", "window": "window_s=",
                  "band": "band="}
"""How an error names what the caller can give: the Python arguments of the readers (the
command line passes its own flags to :meth:`RecordingError.worded`)."""


class RecordingError(WordedError):
    """A recording that cannot be read as asked: the message says what is missing or wrong.

    The message is written with placeholders (``{fs}``, ``{rpm}``, ...) for what the caller
    can give; ``str(error)`` names the Python arguments, :meth:`worded` any other spelling (a
    command's flags).

    Examples
    --------
    >>> error = RecordingError("run.csv: the sampling rate is not known: give {fs}")
    >>> print(error)
    run.csv: the sampling rate is not known: give fs=
    >>> print(error.worded({"fs": "--fs HZ"}))
    run.csv: the sampling rate is not known: give --fs HZ
    """

    NAMES = ARGUMENT_NAMES


@dataclass(frozen=True)
class RecordingLabel:
    """What a data set says of a recording's bearing (every field None where it says nothing).

    Attributes
    ----------
    fault : str or None
        ``"normal"`` or a defect location of :data:`gluondiag.labels.FAULT_LOCATIONS`.
    diameter_m : float or None
        The seeded defect's diameter [m] (0 for a normal record).
    load : float or None
        The machine's load, in ``load_unit``.
    load_unit : str or None
        ``"hp"`` (CWRU's motor load), ``"lbs"`` (MFPT's radial load).
    position : str or None
        An outer-race defect's clock position relative to the load zone (CWRU: ``"@6"``
        centred in it, ``"@3"`` orthogonal, ``"@12"`` opposite).
    dataset : str or None
        The data set and its part (``"CWRU 12 kHz drive end"``, ``"MFPT"``).
    """

    fault: str | None = None
    diameter_m: float | None = None
    load: float | None = None
    load_unit: str | None = None
    position: str | None = None
    dataset: str | None = None

    def __bool__(self) -> bool:
        return self.fault is not None

    def describe(self) -> str:
        """One line: ``"inner race, 0.178 mm, 2 hp (CWRU 12 kHz drive end)"``; empty if
        nothing is known."""
        if not self:
            return ""
        parts = [self.fault + (f" {self.position}" if self.position else "")]
        if self.diameter_m:
            parts.append(f"{self.diameter_m * 1e3:.3f} mm")
        if self.load is not None:
            parts.append(f"{self.load:g} {self.load_unit}")
        return ", ".join(parts) + (f" ({self.dataset})" if self.dataset else "")


@dataclass(frozen=True)
class SensorBearing:
    """The bearing a sensor sits beside and the other bearings on its shaft, whose lines it
    hears too (a data set's rig: ``BearingDiagnoser(bearing=..., other_bearings=...)``)."""

    bearing: BallBearing
    others: tuple = ()


@dataclass(frozen=True)
class Recording:
    """Vibration channels sampled together, with the shaft angle at every sample.

    Attributes
    ----------
    signals : ndarray of shape (n_samples, n_channels)
        The vibration channels (acceleration, in the file's unit: g for CWRU and MFPT).
    channels : tuple of str
        Their names (``"DE"``, ``"FE"``, ``"BA"`` for CWRU).
    fs : float
        Sampling rate [Hz].
    shaft_angle : ndarray of shape (n_samples,)
        The shaft's angle [rad], unwrapped (from a constant speed, tachometer pulses or an
        angle channel).
    label : RecordingLabel
        What is known of the bearing (empty, ``bool(label)`` false, when nothing is).
    source : str
        The file it was read from.
    bearings : dict
        Channel -> :class:`SensorBearing`, where the data set knows its rig.
    origin : dict
        Where the rate (``"fs"``) and the speed (``"speed"``) came from, in words.
    """

    signals: np.ndarray
    channels: tuple
    fs: float
    shaft_angle: np.ndarray
    label: RecordingLabel = field(default_factory=RecordingLabel)
    source: str = ""
    bearings: dict = field(default_factory=dict)
    origin: dict = field(default_factory=dict)

    def __post_init__(self):
        name = self.source or "recording"
        signals = np.asarray(self.signals, dtype=float)
        if signals.ndim != 2 or signals.shape[1] == 0 or signals.shape[0] < 2:
            raise RecordingError(f"{name}: signals must be (n_samples >= 2, "
                                 f"n_channels >= 1), got shape {signals.shape}")
        if len(self.channels) != signals.shape[1]:
            raise RecordingError(f"{name}: {len(self.channels)} channel "
                                 f"names for {signals.shape[1]} channels")
        if not np.all(np.isfinite(signals)):
            bad = np.argwhere(~np.isfinite(signals))[0]
            raise RecordingError(f"{name}: channel "
                                 f"{self.channels[bad[1]]!r} is not finite at sample {bad[0]}")
        if not (np.isfinite(self.fs) and self.fs > 0):
            raise RecordingError(f"{name}: the sampling rate must be a "
                                 f"positive number of Hz, got {self.fs!r}")
        angle = np.asarray(self.shaft_angle, dtype=float)
        if angle.shape != (signals.shape[0],) or not np.all(np.isfinite(angle)):
            raise RecordingError(f"{name}: the shaft angle must be finite, "
                                 f"one value per sample ({signals.shape[0]}), got shape "
                                 f"{angle.shape}")
        if not isinstance(self.label, RecordingLabel):
            raise RecordingError(f"{name}: label must be a RecordingLabel, got "
                                 f"{type(self.label).__name__}")
        object.__setattr__(self, "signals", signals)
        object.__setattr__(self, "channels", tuple(self.channels))
        object.__setattr__(self, "fs", float(self.fs))
        object.__setattr__(self, "shaft_angle", angle)

    @property
    def duration_s(self) -> float:
        return len(self.signals) / self.fs

    @property
    def speed_hz(self) -> float:
        """Mean shaft speed over the recording [rev/s]."""
        turned = self.shaft_angle[-1] - self.shaft_angle[0]
        return float(turned / (2 * np.pi) / ((len(self.shaft_angle) - 1) / self.fs))

    def windows(self, window_s: float, channel: str | None = None) -> np.ndarray:
        """Consecutive windows of ``window_s`` seconds of one channel (default: the first)
        beside the shaft angle, as ``BearingDiagnoser`` reads them: (n_windows, n_steps, 2),
        the angle counted from each window's start [rad]; the tail shorter than a window is
        left out."""
        name = self.source or "recording"
        n_steps = int(round(window_s * self.fs)) if np.isfinite(window_s) and window_s > 0 else 0
        if n_steps < 2:
            raise RecordingError(f"{name}: windows of {window_s!r} s hold fewer than 2 samples "
                                 f"at {self.fs:g} Hz: give a longer {{window}}")
        if n_steps > len(self.signals):
            raise RecordingError(f"{name} lasts {self.duration_s:.3g} s, shorter than one "
                                 f"window of {window_s:g} s: give {{window}} of at most "
                                 f"{self.duration_s:.3g} s, or a longer recording")
        values = self.channel(self.channels[0] if channel is None else channel)
        n = len(values) // n_steps * n_steps
        angle = self.shaft_angle[:n].reshape(-1, n_steps)
        return np.stack([values[:n].reshape(-1, n_steps), angle - angle[:, :1]], axis=2)

    def channel(self, name: str) -> np.ndarray:
        """One channel's samples."""
        if name not in self.channels:
            raise RecordingError(f"{self.source or 'recording'} has no channel {name!r}; it has "
                                 f"{', '.join(self.channels)}: choose one with {{channels}}")
        return self.signals[:, self.channels.index(name)]

    def kept(self, channels) -> "Recording":
        """The recording with only ``channels`` (a name or names), in that order."""
        channels = [channels] if isinstance(channels, str) else list(channels)
        if not channels:
            raise RecordingError(f"{self.source or 'recording'}: {{channels}} must name at "
                                 "least one channel")
        signals = np.column_stack([self.channel(name) for name in channels])
        return replace(self, signals=signals, channels=tuple(channels),
                       bearings={c: b for c, b in self.bearings.items() if c in channels})

    def resampled(self, fs: float) -> "Recording":
        """The recording at another rate: polyphase resampling (anti-aliased, scipy's
        ``resample_poly`` with the ratio of the two rates to 1 ppm), the shaft angle
        interpolated at the new samples' times."""
        from fractions import Fraction

        from scipy.signal import resample_poly

        if not is_positive_number(fs):
            raise RecordingError(f"the rate to resample to must be a positive number of Hz, "
                                 f"got {fs!r}")
        if np.isclose(fs, self.fs, rtol=1e-9):
            return self
        ratio = Fraction(fs / self.fs).limit_denominator(1_000_000)
        signals = resample_poly(self.signals, ratio.numerator, ratio.denominator, axis=0)
        times = np.arange(len(signals)) / fs
        original = np.arange(len(self.signals)) / self.fs
        angle = np.interp(times, original, self.shaft_angle)
        after = times > original[-1]      # the last samples' times: on at the last speed
        angle[after] = self.shaft_angle[-1] + (times[after] - original[-1]) * (
            self.shaft_angle[-1] - self.shaft_angle[-2]) * self.fs
        return replace(self, signals=signals, fs=fs, shaft_angle=angle,
                       origin={**self.origin, "fs": f"resampled from {self.fs:g} Hz"})


def is_positive_number(value) -> bool:
    """Whether ``value`` is a finite number above 0 (a rate, a speed)."""
    return (isinstance(value, (int, float, np.number)) and not isinstance(value, bool)
            and bool(np.isfinite(value)) and value > 0)


def angle_from_rpm(rpm: float, n_samples: int, fs: float) -> np.ndarray:
    """Shaft angle [rad] of a constant speed ``rpm``, zero at the first sample."""
    if not is_positive_number(rpm):
        raise RecordingError(f"the shaft speed must be a positive number of rpm ({{rpm}}), "
                             f"got {rpm!r}")
    return 2 * np.pi * rpm / 60.0 * np.arange(n_samples) / fs


def angle_from_tachometer(pulses, fs: float, pulses_per_rev: int = 1) -> np.ndarray:
    """Shaft angle [rad] from a tachometer signal: a rising crossing of its mid level marks each
    of ``pulses_per_rev`` marks per revolution, the angle between them linear in time (and
    extrapolated at the speed of the nearest two pulses before the first and after the last)."""
    pulses = np.asarray(pulses, dtype=float)
    if isinstance(pulses_per_rev, bool) or not isinstance(pulses_per_rev, (int, np.integer)) \
            or pulses_per_rev < 1:
        raise RecordingError(f"pulses_per_rev must be an integer >= 1, got {pulses_per_rev!r}")
    level = 0.5 * (pulses.min() + pulses.max())
    above = pulses > level
    rising = np.flatnonzero(~above[:-1] & above[1:])
    if rising.size < 3:
        raise RecordingError(f"the tachometer channel shows {rising.size} pulses: at least 3 "
                             "are needed to follow the shaft")
    # the crossing time between the two samples, by linear interpolation
    low, high = pulses[rising], pulses[rising + 1]
    times = (rising + (level - low) / (high - low)) / fs
    angles = 2 * np.pi / pulses_per_rev * np.arange(rising.size)
    t = np.arange(pulses.size) / fs
    angle = np.interp(t, times, angles)
    before, after = t < times[0], t > times[-1]
    angle[before] = angles[0] - (times[0] - t[before]) * (angles[1] - angles[0]) / (
        times[1] - times[0])
    angle[after] = angles[-1] + (t[after] - times[-1]) * (angles[-1] - angles[-2]) / (
        times[-1] - times[-2])
    return angle - angle[0]
