"""What a reader finds in a file, before the rate and the speed are settled: the columns, the
file's own rate and speed (and how far to trust them), its label and its rig."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .recording import RecordingError, RecordingLabel


@dataclass
class FileContents:
    """One file's contents, as a format's reader returns them (:mod:`gluondiag.recordings.files`
    settles the rate and the speed and makes the :class:`~gluondiag.recordings.Recording`).

    Attributes
    ----------
    columns : dict
        Name -> samples (n,): the vibration channels and any tachometer or angle channel.
    fs : float or None
        The file's rate [Hz] (its header, a table of its data set, a time column), None where
        it says none.
    fs_origin : str
        Where ``fs`` comes from, in words (``"the CWRU table (file 105)"``).
    rpm : float or None
        The file's shaft speed [rpm], None where it says none.
    rpm_origin : str
        Where ``rpm`` comes from.
    rpm_measured : bool
        Whether ``rpm`` was measured in the recording (a given speed must agree with it), not
        a nominal figure of the data set (a given speed replaces it).
    label, bearings
        As :class:`~gluondiag.recordings.Recording`'s.
    """

    columns: dict
    fs: float | None = None
    fs_origin: str = ""
    rpm: float | None = None
    rpm_origin: str = ""
    rpm_measured: bool = False
    label: RecordingLabel = field(default_factory=RecordingLabel)
    bearings: dict = field(default_factory=dict)


def one_length(path, columns: dict) -> dict:
    """``columns`` as float arrays, refused unless each is one channel of the same length."""
    arrays = {name: np.asarray(values) for name, values in columns.items()}
    lengths = {array.size for array in arrays.values()}
    if any(array.ndim != 1 for array in arrays.values()) or len(lengths) > 1:
        raise RecordingError(f"{path}: each channel must be one column of the same length, got "
                             + ", ".join(f"{n} {a.shape}" for n, a in arrays.items()))
    try:
        return {name: array.astype(float) for name, array in arrays.items()}
    except (TypeError, ValueError):
        raise RecordingError(f"{path}: channels must hold numbers") from None


def scalar(value, what: str, path) -> float:
    """A number stored as a MATLAB or NumPy scalar of any type (MFPT keeps its rate as uint16,
    its load as text)."""
    try:
        number = float(np.ravel(np.asarray(value))[0])
    except (TypeError, ValueError, IndexError):
        raise RecordingError(f"{path}: its {what} is not a number ({value!r})") from None
    if not np.isfinite(number):
        raise RecordingError(f"{path}: its {what} is not finite ({number!r})")
    return number
