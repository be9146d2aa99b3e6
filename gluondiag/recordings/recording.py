"""A vibration recording of one machine: its channels, its rate and its shaft's angle."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class RecordingError(ValueError):
    """A recording that cannot be read as asked: the message says what is missing or wrong."""


@dataclass(frozen=True)
class Recording:
    """Vibration channels sampled together, with the shaft angle at every sample.

    Attributes
    ----------
    signals : ndarray of shape (n_samples, n_channels)
        The vibration channels (acceleration, in the file's unit: g for CWRU).
    channels : tuple of str
        Their names (``"DE"``, ``"FE"``, ``"BA"`` for CWRU).
    fs : float
        Sampling rate [Hz].
    shaft_angle : ndarray of shape (n_samples,)
        The shaft's angle [rad], unwrapped (from a constant speed, tachometer pulses or an
        angle channel).
    label : dict
        What is known of the bearing (CWRU: ``fault``, ``diameter_m``, ``load_hp``); empty when
        nothing is.
    source : str
        The file it was read from.
    """

    signals: np.ndarray
    channels: tuple
    fs: float
    shaft_angle: np.ndarray
    label: dict = field(default_factory=dict)
    source: str = ""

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
        n_steps = int(round(window_s * self.fs)) if np.isfinite(window_s) else 0
        if n_steps < 2 or n_steps > len(self.signals):
            raise RecordingError(f"{self.source or 'recording'}: windows of {window_s!r} s "
                                 f"must hold 2 to {len(self.signals)} samples at {self.fs:g} Hz")
        values = self.channel(self.channels[0] if channel is None else channel)
        n = len(values) // n_steps * n_steps
        angle = self.shaft_angle[:n].reshape(-1, n_steps)
        return np.stack([values[:n].reshape(-1, n_steps), angle - angle[:, :1]], axis=2)

    def channel(self, name: str) -> np.ndarray:
        """One channel's samples."""
        if name not in self.channels:
            raise RecordingError(f"{self.source or 'recording'} has no channel {name!r}; it has "
                                 f"{', '.join(self.channels)}")
        return self.signals[:, self.channels.index(name)]


def angle_from_rpm(rpm: float, n_samples: int, fs: float) -> np.ndarray:
    """Shaft angle [rad] of a constant speed ``rpm``, zero at the first sample."""
    if not (np.isfinite(rpm) and rpm > 0):
        raise RecordingError(f"the shaft speed must be a positive number of rpm, got {rpm!r}")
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
