"""One reader per file format, each turning a file into its :class:`FileContents`: text tables
(CSV, TSV, TXT), NPZ, WAV and MATLAB (the CWRU and MFPT layouts, or any file of numeric
vectors).

:data:`READERS` maps a suffix to its reader, :data:`MAT_LAYOUTS` the layouts a MATLAB file is
recognised by, in order (the first whose test passes reads it).
"""

from __future__ import annotations

import re

import numpy as np

from .contents import FileContents, one_length, scalar
from .cwru import cwru_contents, is_cwru
from .mfpt import is_mfpt, mfpt_contents
from .recording import RecordingError

TIME_COLUMNS = ("time", "t", "time_s")
"""A table column or NPZ array of one of these names is the time [s] of each sample (in a
table also with its unit: ``Time (s)``, ``time [ms]``)."""
TIME_UNITS = {"": 1.0, "s": 1.0, "sec": 1.0, "ms": 1e-3}
"""A table's time column's unit -> seconds."""
DELIMITERS = (",", ";", "\t")
"""A table's column separators, the first found in its first two rows taken; else white
space."""
_UNIT = re.compile(r"^(?P<name>[^\[(]*?)\s*(?:[\[(]\s*(?P<unit>[^\])]*?)\s*[\])])?$")
RATE_NAMES = ("fs", "Fs", "sr", "sample_rate", "sampling_rate")
"""A scalar of one of these names in an NPZ or a plain MATLAB file is its rate [Hz]."""
SPEED_NAMES = ("rpm", "RPM")
"""A scalar of one of these names in a plain MATLAB file is its shaft speed [rpm]."""


def read_table(path) -> FileContents:
    """A text table (``.csv``, ``.tsv``, ``.txt``): columns split by the first of
    :data:`DELIMITERS` in the first two rows (else by white space), the first row naming them
    unless it is all numbers (then the channels are ``ch1``, ``ch2``, ...); rows starting with
    ``#`` are skipped. A time column gives the rate."""
    with open(path, errors="replace") as handle:
        rows = ((k, line) for k, line in enumerate(handle)
                if line.strip() and not line.startswith("#"))
        (skipped, first), (_, second) = next(rows, (0, "")), next(rows, (0, ""))
    delimiter = next((d for d in DELIMITERS if d in first + second), None)
    fields = [field.strip() for field in first.split(delimiter)]
    try:
        np.asarray(fields, dtype=float)
        header = False
    except ValueError:   # a field that is not a number: the row names the columns
        header = True
    if not first or (header and not all(fields)):
        raise RecordingError(f"{path}: the first row must name every column or hold numbers")
    try:
        values = np.loadtxt(path, delimiter=delimiter, skiprows=skipped + header,
                            comments="#", ndmin=2)
    except ValueError as error:
        raise RecordingError(f"{path}: not a table of numbers ({error})") from None
    names = fields if header else [f"ch{k + 1}" for k in range(len(fields))]
    if not values.size:
        raise RecordingError(f"{path}: no rows of numbers under its first row")
    if values.shape[1] != len(names):
        raise RecordingError(f"{path}: {len(names)} names for {values.shape[1]} columns")
    columns = dict(_in_seconds(names, values.T))
    if len(columns) < len(names):
        raise RecordingError(f"{path}: two columns of one name (or two time columns): "
                             + ", ".join(names))
    return _timed(path, columns)


def is_text(path, probe: int = 4096) -> bool:
    """Whether a file's first ``probe`` bytes read as text (ASCII or UTF-8, no NUL): a table
    whatever its suffix (a data logger's ``.dat``, a rig's time-stamped file names)."""
    with open(path, "rb") as handle:
        head = handle.read(probe)
    if not head or b"\0" in head:
        return False
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as error:    # a probe may cut a character in two
        return error.start >= len(head) - 3
    return True


def _in_seconds(names, columns):
    """(name, column) pairs, a time column named with its unit renamed ``time`` and given in
    seconds; the others as they are."""
    for name, column in zip(names, columns):
        parts = _UNIT.match(name) or {"name": name, "unit": "?"}   # e.g. "acc (x) raw"
        base, unit = parts["name"], (parts["unit"] or "").lower()
        base = base if base == "T" else base.lower()   # "T" may be a temperature
        if base in TIME_COLUMNS and unit in TIME_UNITS:
            yield "time", column * TIME_UNITS[unit]
        else:
            yield name, column


def read_npz(path) -> FileContents:
    """One array per channel, an ``fs`` scalar (or a time array) optional."""
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: np.asarray(archive[name]) for name in archive.files}
    except (OSError, ValueError) as error:
        raise RecordingError(f"{path}: not a readable NPZ file ({error})") from None
    rate = next((name for name in RATE_NAMES if name in arrays), None)
    fs = scalar(arrays.pop(rate), rate, path) if rate else None
    contents = _timed(path, one_length(path, arrays))
    if fs is not None:
        contents.fs, contents.fs_origin = fs, f"its {rate} array"
    return contents


def read_wav(path) -> FileContents:
    """Channels ``ch1``, ``ch2``, ... at the header's rate."""
    from scipy.io import wavfile

    try:
        rate, data = wavfile.read(path)
    except (OSError, ValueError) as error:
        raise RecordingError(f"{path}: not a readable WAV file ({error})") from None
    data = data.reshape(len(data), -1).astype(float)
    return FileContents({f"ch{k + 1}": data[:, k] for k in range(data.shape[1])},
                        fs=float(rate), fs_origin="its WAV header")


def read_mat(path) -> FileContents:
    """A MATLAB file in the first of :data:`MAT_LAYOUTS` that recognises its variables."""
    from scipy.io import loadmat

    try:
        variables = {key: value for key, value in loadmat(path).items()
                     if not key.startswith("__")}
    except (OSError, ValueError, TypeError, NotImplementedError) as error:
        raise RecordingError(f"{path}: not a readable MATLAB file ({error})") from None
    for _, recognises, contents in MAT_LAYOUTS:
        if recognises(variables):
            return contents(path, variables)
    raise RecordingError(f"{path}: no vibration channel (no variable of the "
                         + ", ".join(name for name, _, _ in MAT_LAYOUTS)
                         + f" layouts; variables: {', '.join(sorted(variables)) or 'none'})")


def _is_plain(variables: dict) -> bool:
    return any(_is_vector(value) for value in variables.values())


def _is_vector(value) -> bool:
    return (isinstance(value, np.ndarray) and np.issubdtype(value.dtype, np.number)
            and value.size > 1 and value.ndim <= 2 and min(value.shape) == 1)


def plain_mat_contents(path, variables: dict) -> FileContents:
    """Each numeric vector is a channel (all of one length); a scalar named in
    :data:`RATE_NAMES` is the rate, one in :data:`SPEED_NAMES` the speed."""
    contents = FileContents(one_length(path, {name: value.ravel() for name, value
                                              in variables.items() if _is_vector(value)}))
    rate = next((name for name in RATE_NAMES if name in variables), None)
    if rate is not None:
        contents.fs, contents.fs_origin = scalar(variables[rate], rate, path), f"its {rate}"
    speed = next((name for name in SPEED_NAMES if name in variables), None)
    if speed is not None:
        contents.rpm = scalar(variables[speed], speed, path)
        contents.rpm_origin, contents.rpm_measured = f"its {speed} variable", True
    return contents


def _timed(path, columns: dict) -> FileContents:
    """Contents whose time column (removed) gives the rate, where there is one."""
    times = next((columns.pop(name) for name in TIME_COLUMNS if name in columns), None)
    if times is None:
        return FileContents(columns)
    steps = np.diff(times)
    if steps.size == 0 or not np.all(steps > 0) or np.ptp(steps) > 1e-3 * steps.mean():
        raise RecordingError(f"{path}: the time column is not uniformly increasing; give {{fs}}")
    return FileContents(columns, fs=1.0 / steps.mean(), fs_origin="its time column")


MAT_LAYOUTS = (("CWRU", is_cwru, cwru_contents), ("MFPT", is_mfpt, mfpt_contents),
               ("plain (numeric vectors)", _is_plain, plain_mat_contents))
"""(name, recognises(variables), contents(path, variables)) of each MATLAB layout."""
READERS = {".mat": read_mat, ".csv": read_table, ".tsv": read_table, ".txt": read_table,
           ".npz": read_npz, ".wav": read_wav}
"""File suffix -> the reader of that format."""
