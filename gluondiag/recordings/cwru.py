"""The CWRU Bearing Data Center's drive-end recordings: labels of known file numbers and the
reader of their MATLAB files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..labels import BALL, INNER_RACE, OUTER_RACE
from .recording import Recording, RecordingError, angle_from_rpm

INCH = 0.0254
CWRU_FS = 12_000.0
"""Rate of the 12 kHz drive-end set [Hz] (the files do not carry it)."""
CWRU_CHANNELS = {"DE": "_DE_time", "FE": "_FE_time", "BA": "_BA_time"}
"""Channel name → suffix of its MATLAB variable (drive end, fan end, base)."""

# Seeded faults of the drive-end SKF 6205-2RS JEM, 12 kHz: (fault, diameter [in]) → the file
# numbers at motor loads 0, 1, 2, 3 hp (the CWRU Bearing Data Center's numbering).
_CELLS = {
    (INNER_RACE, 0.007): (105, 106, 107, 108),
    (INNER_RACE, 0.014): (169, 170, 171, 172),
    (INNER_RACE, 0.021): (209, 210, 211, 212),
    (BALL, 0.007): (118, 119, 120, 121),
    (BALL, 0.014): (185, 186, 187, 188),
    (BALL, 0.021): (222, 223, 224, 225),
    (OUTER_RACE, 0.007): (130, 131, 132, 133),
    (OUTER_RACE, 0.014): (197, 198, 199, 200),
    (OUTER_RACE, 0.021): (234, 235, 236, 237),
}
CWRU_RECORDS = {97: {"fault": "normal", "diameter_m": 0.0, "load_hp": 0}} | {
    number: {"fault": fault, "diameter_m": diameter * INCH, "load_hp": load}
    | ({"position": "@6"} if fault == OUTER_RACE else {})
    for (fault, diameter), numbers in _CELLS.items() for load, number in enumerate(numbers)}
"""Label of each known drive-end file (12 kHz): the fault (``normal``, ``inner race``,
``ball``, ``outer race`` centred in the load zone, ``position`` ``@6``), its diameter [m] and
the motor load [hp]. The same faulty bearing was recorded at the four loads."""


def read_cwru(path, *, fs: float | None = None) -> Recording:
    """Read a CWRU ``.mat`` file: its channels by suffix, the shaft speed from ``RPM``.

    Parameters
    ----------
    path : path-like
        A file of the Bearing Data Center (variables ``X<nnn>_DE_time``, ``X<nnn>RPM``, ...).
    fs : float or None
        Sampling rate [Hz]; None: 12 kHz for a file number of :data:`CWRU_RECORDS` (the
        file's name, e.g. ``105.mat``), an error for any other.

    Returns
    -------
    Recording
        Channels ``DE``, ``FE``, ``BA`` as present; the shaft angle of the file's constant
        speed; the label of a known file number.
    """
    from scipy.io import loadmat

    path = Path(path)
    try:
        variables = {key: value for key, value in loadmat(path).items()
                     if not key.startswith("__")}
    except (OSError, ValueError, TypeError, NotImplementedError) as error:
        raise RecordingError(f"{path}: not a readable MATLAB file ({error})") from None
    number = int(path.stem) if path.stem.isdigit() else None
    label = dict(CWRU_RECORDS.get(number, {}))
    if fs is None:
        if not label:
            raise RecordingError(f"{path}: the sampling rate of CWRU file {path.stem!r} is not "
                                 "known (its number is not in CWRU_RECORDS); give fs=")
        fs = CWRU_FS
    signals, names = [], []
    for name, suffix in CWRU_CHANNELS.items():
        found = _own_variables(path, [key for key in variables if key.endswith(suffix)],
                               number, suffix)
        if found:
            signals.append(np.asarray(variables[found], dtype=float).ravel())
            names.append(name)
    if not signals:
        raise RecordingError(f"{path}: no vibration channel (no variable ending in "
                             f"{', '.join(CWRU_CHANNELS.values())})")
    if len({s.size for s in signals}) > 1:
        raise RecordingError(f"{path}: channels of different lengths "
                             f"({', '.join(f'{n} {s.size}' for n, s in zip(names, signals))})")
    rpm = _own_variables(path, [key for key in variables if re.fullmatch(r"X?\d*RPM", key)],
                         number, "RPM")
    if rpm is None:
        raise RecordingError(f"{path}: no shaft speed (no RPM variable); read it with "
                             "read_recording(..., rpm=) instead")
    speed = float(np.asarray(variables[rpm], dtype=float).ravel()[0])
    return Recording(np.column_stack(signals), tuple(names), fs,
                     angle_from_rpm(speed, signals[0].size, fs), label, str(path))


def _own_variables(path: Path, keys: list, number, what: str):
    """The one of ``keys`` that holds this file's ``what`` (None if none): alone, or the one
    named by the file's number (some files of the set carry a neighbour record's variables
    too, e.g. ``X098_DE_time`` beside ``X099_DE_time``)."""
    if len(keys) <= 1:
        return keys[0] if keys else None
    own = [key for key in keys
           if number is not None and (found := re.match(r"X(\d+)", key))
           and int(found.group(1)) == number]
    if len(own) != 1:
        raise RecordingError(f"{path}: several {what} variables ({', '.join(sorted(keys))}), "
                             "none named by the file's number")
    return own[0]
