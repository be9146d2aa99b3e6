"""Reading a recording from a file: CWRU ``.mat``, or CSV, NPZ and WAV given a rate and a speed."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .cwru import read_cwru
from .recording import Recording, RecordingError, angle_from_rpm, angle_from_tachometer

TIME_COLUMNS = ("time", "t", "time_s")
"""A CSV column or NPZ array of one of these names is the time [s] of each sample."""


def read_recording(path, *, fs: float | None = None, rpm: float | None = None,
                   tachometer: str | None = None, pulses_per_rev: int = 1,
                   angle: str | None = None, channels=None) -> Recording:
    """Read a vibration recording and the shaft's angle at each sample.

    Parameters
    ----------
    path : path-like
        ``.mat`` (a CWRU file: rate, speed and label from the file and its number), ``.csv``
        (a header row of channel names), ``.npz`` (one array per channel, an ``fs`` scalar
        optional) or ``.wav`` (its rate, channels ``ch1``, ``ch2``, ...).
    fs : float or None
        Sampling rate [Hz]; None: the file's (WAV, an NPZ ``fs``, a CSV/NPZ time column, a
        known CWRU number).
    rpm, tachometer, angle : one of them, except for a CWRU file
        The shaft's speed: a constant ``rpm``; the name of a tachometer channel with
        ``pulses_per_rev`` marks per revolution; or the name of a channel holding the shaft
        angle [rad]. The channel named is not a vibration channel.
    channels : sequence of str or None
        The vibration channels to keep (None: every other column).

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        A file that cannot be read, without a vibration channel, with values that are not
        finite, without a rate or a speed where one is needed.

    Examples
    --------
    >>> import tempfile, os
    >>> t = np.arange(2000) / 1000.0
    >>> path = os.path.join(tempfile.mkdtemp(), "run.csv")
    >>> np.savetxt(path, np.column_stack([t, np.sin(300 * t)]), delimiter=",",
    ...            header="time,acc", comments="")
    >>> rec = read_recording(path, rpm=1500)
    >>> rec.channels, rec.fs, round(rec.speed_hz, 3)
    (('acc',), 1000.0, 25.0)
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    suffix = path.suffix.lower()
    speeds = [name for name, value in (("rpm", rpm), ("tachometer", tachometer),
                                       ("angle", angle)) if value is not None]
    if len(speeds) > 1:
        raise RecordingError(f"give one shaft speed (rpm, tachometer or angle), got "
                             f"{' and '.join(speeds)}")
    if suffix == ".mat":
        recording = read_cwru(path, fs=fs)
        if not speeds:
            return _kept(recording, channels)
        raise RecordingError(f"{path}: a CWRU file carries its own speed (RPM); "
                             "give no rpm, tachometer or angle")
    readers = {".csv": _read_csv, ".npz": _read_npz, ".wav": _read_wav}
    if suffix not in readers:
        raise RecordingError(f"{path}: unknown recording format {suffix!r} (expected "
                             f".mat, {', '.join(readers)})")
    columns, file_fs = readers[suffix](path)
    fs = _rate(path, fs, file_fs, columns)
    if not speeds:
        raise RecordingError(f"{path}: the shaft speed is needed: give rpm=, tachometer= "
                             "(a pulse channel) or angle= (an angle channel [rad])")
    named = tachometer or angle
    if named is not None and named not in columns:
        raise RecordingError(f"{path} has no channel {named!r}; it has {', '.join(columns)}")
    n_samples = len(next(iter(columns.values())))
    if rpm is not None:
        shaft = angle_from_rpm(rpm, n_samples, fs)
    elif tachometer is not None:
        shaft = angle_from_tachometer(columns.pop(tachometer), fs, pulses_per_rev)
    else:
        shaft = np.unwrap(columns.pop(angle))
        shaft = shaft - shaft[0]
    if not columns:
        raise RecordingError(f"{path}: no vibration channel beside the speed channel")
    recording = Recording(np.column_stack(list(columns.values())), tuple(columns), fs, shaft,
                          source=str(path))
    return _kept(recording, channels)


def _kept(recording: Recording, channels) -> Recording:
    if channels is None:
        return recording
    channels = [channels] if isinstance(channels, str) else list(channels)
    if not channels:
        raise RecordingError("channels must name at least one channel")
    signals = np.column_stack([recording.channel(name) for name in channels])
    return Recording(signals, tuple(channels), recording.fs, recording.shaft_angle,
                     recording.label, recording.source)


def _rate(path, fs, file_fs, columns) -> float:
    """The sampling rate: given, the file's, or from a uniform time column (removed)."""
    times = next((columns.pop(name) for name in TIME_COLUMNS if name in columns), None)
    if fs is None and file_fs is not None:
        fs = file_fs
    if fs is None and times is not None:
        steps = np.diff(times)
        if steps.size == 0 or not np.all(steps > 0) or np.ptp(steps) > 1e-3 * steps.mean():
            raise RecordingError(f"{path}: the time column is not uniformly increasing; "
                                 "give fs=")
        fs = 1.0 / steps.mean()
    if fs is None:
        raise RecordingError(f"{path}: the sampling rate is not known: give fs= [Hz] (or a "
                             f"time column named {', '.join(TIME_COLUMNS)})")
    if not (isinstance(fs, (int, float, np.floating)) and np.isfinite(fs) and fs > 0):
        raise RecordingError(f"{path}: the sampling rate must be a positive number of Hz, "
                             f"got {fs!r}")
    return float(fs)


def _read_csv(path):
    with open(path, newline="") as handle:
        header = next(csv.reader(handle), None)
    if not header or not all(name.strip() for name in header):
        raise RecordingError(f"{path}: the first row must name every column")
    try:
        values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as error:
        raise RecordingError(f"{path}: not a table of numbers ({error})") from None
    if values.shape[1] != len(header):
        raise RecordingError(f"{path}: {len(header)} names for {values.shape[1]} columns")
    return {name.strip(): values[:, k] for k, name in enumerate(header)}, None


def _read_npz(path):
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: np.asarray(archive[name]) for name in archive.files}
    except (OSError, ValueError) as error:
        raise RecordingError(f"{path}: not a readable NPZ file ({error})") from None
    file_fs = arrays.pop("fs", None)
    file_fs = None if file_fs is None else float(np.ravel(file_fs)[0])
    lengths = {name: array.size for name, array in arrays.items()}
    if any(array.ndim != 1 for array in arrays.values()) or len(set(lengths.values())) > 1:
        raise RecordingError(f"{path}: each array must be one channel of the same length, got "
                             + ", ".join(f"{n} {a.shape}" for n, a in arrays.items()))
    return {name: array.astype(float) for name, array in arrays.items()}, file_fs


def _read_wav(path):
    from scipy.io import wavfile

    try:
        rate, data = wavfile.read(path)
    except (OSError, ValueError) as error:
        raise RecordingError(f"{path}: not a readable WAV file ({error})") from None
    data = data.reshape(len(data), -1).astype(float)
    return {f"ch{k + 1}": data[:, k] for k in range(data.shape[1])}, float(rate)
