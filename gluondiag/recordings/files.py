"""Reading a recording from a file of any known format, each file as it is: its own rate and
speed where it carries them, the caller's where it does not, and a refusal where the two
contradict."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .formats import READERS, TIME_COLUMNS, is_text, read_table
from .recording import (Recording, RecordingError, angle_from_rpm, angle_from_tachometer,
                        is_positive_number)

RATE_TOLERANCE = 1e-3
"""Relative difference above which a given rate contradicts the file's."""
SPEED_TOLERANCE = 0.02
"""Relative difference above which a given speed contradicts one measured in the file (slip
moves an induction motor's speed by a few per cent with its load, not more)."""


def read_recording(path, *, fs: float | None = None, rpm: float | None = None,
                   tachometer: str | None = None, pulses_per_rev: int = 1,
                   angle: str | None = None, channels=None) -> Recording:
    """Read a vibration recording and the shaft's angle at each sample.

    Parameters
    ----------
    path : path-like
        ``.mat`` (the CWRU or MFPT layout, or numeric vectors as channels), ``.csv``,
        ``.tsv`` or ``.txt`` (a text table, its first row naming the channels or not),
        ``.npz`` (one array per channel, an ``fs`` scalar optional) or ``.wav`` (its rate,
        channels ``ch1``, ``ch2``, ...); the formats of
        :data:`gluondiag.recordings.formats.READERS`. A text file of another suffix is read
        as a table.
    fs : float or None
        Sampling rate [Hz] where the file does not give it (a known CWRU number, an MFPT
        ``sr``, a WAV header, an NPZ ``fs``, a time column). A rate that contradicts the
        file's is refused.
    rpm, tachometer, angle : at most one of them
        The shaft's speed where the file does not give it: a constant ``rpm``; the name of a
        tachometer channel with ``pulses_per_rev`` marks per revolution; or the name of a
        channel holding the shaft angle [rad] (the channel named is not a vibration channel).
        A given ``rpm`` that contradicts a speed measured in the file (CWRU's ``RPM``, MFPT's
        ``rate``) by more than :data:`SPEED_TOLERANCE` is refused; it replaces a data set's
        nominal speed (CWRU's table, for files without ``RPM``).
    channels : str, sequence of str or None
        The vibration channels to keep (None: all).

    Returns
    -------
    Recording
        With ``origin`` saying where its rate and speed came from.

    Raises
    ------
    RecordingError
        A file that cannot be read, without a vibration channel, with values that are not
        finite, without a rate or a speed, or with a rate or speed given that contradicts the
        file's.

    Examples
    --------
    >>> import tempfile, os
    >>> t = np.arange(2000) / 1000.0
    >>> path = os.path.join(tempfile.mkdtemp(), "run.csv")
    >>> np.savetxt(path, np.column_stack([t, np.sin(300 * t)]), delimiter=",",
    ...            header="time,acc", comments="")
    >>> rec = read_recording(path, rpm=1500)
    >>> rec.channels, rec.fs, round(rec.speed_hz, 3), rec.origin["fs"]
    (('acc',), 1000.0, 25.0, 'its time column')
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    speeds = [name for name, value in (("rpm", rpm), ("tachometer", tachometer),
                                       ("angle", angle)) if value is not None]
    if len(speeds) > 1:
        raise RecordingError("give one shaft speed ({rpm}, {tachometer} or {angle}), got "
                             + " and ".join(f"{{{name}}}" for name in speeds))
    reader = READERS.get(path.suffix.lower())
    if reader is None and is_text(path):
        reader = read_table
    if reader is None:
        raise RecordingError(f"{path}: unknown recording format {path.suffix!r} (expected "
                             f"{', '.join(READERS)}, or a text table)")
    contents = reader(path)
    rate, rate_origin = _rate(path, fs, contents)
    columns = dict(contents.columns)
    named = tachometer or angle
    if named is not None and named not in columns:
        raise RecordingError(f"{path} has no channel {named!r}; it has {', '.join(columns)}")
    n_samples = len(next(iter(columns.values()))) if columns else 0
    if tachometer is not None:
        shaft = angle_from_tachometer(columns.pop(tachometer), rate, pulses_per_rev)
        speed_origin = f"the tachometer channel {tachometer!r}"
    elif angle is not None:
        shaft = np.unwrap(columns.pop(angle))
        shaft, speed_origin = shaft - shaft[0], f"the angle channel {angle!r}"
    else:
        speed, speed_origin = _speed(path, rpm, contents)
        shaft = angle_from_rpm(speed, n_samples, rate)
    if not columns:
        raise RecordingError(f"{path}: no vibration channel beside the speed channel")
    recording = Recording(np.column_stack(list(columns.values())), tuple(columns), rate, shaft,
                          contents.label, str(path), contents.bearings,
                          {"fs": rate_origin, "speed": speed_origin})
    return recording if channels is None else recording.kept(channels)


def _rate(path, fs, contents) -> tuple[float, str]:
    """The sampling rate and where it came from: the file's (a given one must agree with it)
    or the caller's."""
    if fs is not None and not is_positive_number(fs):
        raise RecordingError(f"{path}: the sampling rate ({{fs}}) must be a positive number "
                             f"of Hz, got {fs!r}")
    if contents.fs is not None:
        if fs is not None and abs(fs - contents.fs) > RATE_TOLERANCE * contents.fs:
            raise RecordingError(f"{path} is sampled at {contents.fs:g} Hz ({contents.fs_origin})"
                                 f": the rate given, {fs:g} Hz ({{fs}}), contradicts it; leave "
                                 "it out")
        return float(contents.fs), contents.fs_origin
    if fs is None:
        raise RecordingError(f"{path}: the sampling rate is not known (the file does not say "
                             f"it, nor a time column named {', '.join(TIME_COLUMNS)}): give "
                             "{fs} [Hz]")
    return float(fs), "given"


def _speed(path, rpm, contents) -> tuple[float, str]:
    """A constant shaft speed [rpm] and where it came from."""
    if rpm is not None and not is_positive_number(rpm):
        raise RecordingError(f"{path}: the shaft speed ({{rpm}}) must be a positive number of "
                             f"rpm, got {rpm!r}")
    if contents.rpm is not None and (rpm is None or contents.rpm_measured):
        if rpm is not None and abs(rpm - contents.rpm) > SPEED_TOLERANCE * contents.rpm:
            raise RecordingError(f"{path}: its shaft turns at {contents.rpm:g} rpm "
                                 f"({contents.rpm_origin}): the speed given, {rpm:g} rpm "
                                 "({rpm}), contradicts it; leave it out")
        return contents.rpm, contents.rpm_origin
    if rpm is None:
        raise RecordingError(f"{path}: the shaft speed is not known (the file does not say "
                             "it): give {speed}")
    return float(rpm), "given"
