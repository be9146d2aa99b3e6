"""Synthetic recordings in every format the readers take, of one signal of known rate and
speed: the shared input of the reader contract test and the diagnoses' tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.io import savemat, wavfile

SHARED = Path(__file__).resolve().parents[2] / "shared"
CWRU_DIR = SHARED / "cwru"
MFPT_DIR = SHARED / "mfpt"


def write(path, fmt: str, signal, fs: float, rpm: float, *, with_rate: bool = True,
          with_speed: bool = True) -> Path:
    """``signal`` in the format ``fmt`` (a name of ``FORMATS``), with its rate and speed where the format can hold them and
    ``with_rate`` / ``with_speed`` say so."""
    path = Path(path)
    signal = np.asarray(signal, dtype=float)
    if fmt == "cwru":
        number = path.stem
        variables = {f"X{number}_DE_time": signal[:, None]}
        if with_speed:
            variables[f"X{number}RPM"] = np.array([[rpm]])
        savemat(path, variables)
    elif fmt == "mfpt":
        struct = {"gs": signal[:, None], "load": "150"}
        if with_rate:
            struct["sr"] = np.array([[fs]], dtype=np.uint16 if fs < 65536 else float)
        if with_speed:
            struct["rate"] = np.array([[rpm / 60.0]])
        savemat(path, {"bearing": struct})
    elif fmt == "mat":
        variables = {"acc": signal[:, None]}
        if with_rate:
            variables["fs"] = np.array([[fs]])
        if with_speed:
            variables["rpm"] = np.array([[rpm]])
        savemat(path, variables)
    elif fmt == "csv":
        columns = ([np.arange(signal.size) / fs] if with_rate else []) + [signal]
        np.savetxt(path, np.column_stack(columns), delimiter=",",
                   header="time,acc" if with_rate else "acc", comments="")
    elif fmt == "tsv":
        columns = ([np.arange(signal.size) / fs * 1e3] if with_rate else []) + [signal]
        np.savetxt(path, np.column_stack(columns), delimiter="\t",
                   header="Time [ms]\tacc [g]" if with_rate else "acc [g]", comments="")
    elif fmt == "txt":
        np.savetxt(path, signal[:, None], header="exported by a data logger")
    elif fmt == "npz":
        np.savez(path, acc=signal, **({"fs": fs} if with_rate else {}))
    elif fmt == "wav":
        wavfile.write(path, int(fs), (signal / np.abs(signal).max() * 20000).astype(np.int16))
    else:
        raise ValueError(fmt)
    return path


FORMATS = {"cwru": ".mat", "mfpt": ".mat", "mat": ".mat", "csv": ".csv", "tsv": ".tsv",
           "txt": ".txt", "npz": ".npz", "wav": ".wav"}
"""Format -> suffix; the speed each holds (CWRU's RPM, MFPT's rate, a plain MAT's rpm; the
tables, NPZ and WAV hold none) is given to the reader where it does not. ``tsv``: a table with
a header and a time column in ms; ``txt``: a bare column of numbers under a ``#`` comment."""
HOLDS_SPEED = {"cwru", "mfpt", "mat"}
HOLDS_RATE = {"mfpt", "mat", "csv", "tsv", "npz", "wav"}
"""The formats whose file holds its rate (a CWRU file outside the table does not)."""
