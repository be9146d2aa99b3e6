"""Synthetic recordings in every format the readers take, of one signal of known rate and
speed: the shared input of the reader contract test and the diagnoses' tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.io import savemat, wavfile

from gluondiag.bearing import BEARING_6205_2RS

SHARED = Path(__file__).resolve().parents[2] / "shared"
CWRU_DIR = SHARED / "cwru"
MFPT_DIR = SHARED / "mfpt"


def impact_train(kind: str, seconds: float, fs: float, speed_hz: float, seed: int,
                 bearing=BEARING_6205_2RS, amplitude: float = 3.0) -> np.ndarray:
    """Noise plus a 3.5 kHz ring at each impact of a defect (``"outer"`` at BPFO,
    ``"inner"`` at BPFI through the shaft-rate load zone, ``"healthy"``: none) on a shaft at
    ``speed_hz``, with 1 % slip jitter."""
    rng = np.random.default_rng(seed)
    n = int(round(seconds * fs))
    revolutions = speed_hz * np.arange(n) / fs + rng.uniform()
    pulses = np.zeros(n)
    if kind in ("outer", "inner"):
        ratio = bearing.bpfo_ratio if kind == "outer" else bearing.bpfi_ratio
        count = np.floor(ratio * revolutions * (1 + 0.01 * rng.normal()))
        struck = np.flatnonzero(np.diff(count, prepend=count[0]) > 0)
        pulses[struck] = 1.0 if kind == "outer" else \
            0.5 * (1 + np.cos(2 * np.pi * revolutions[struck]))
    ring_t = np.arange(int(0.004 * fs)) / fs
    ring = np.exp(-ring_t / 8e-4) * np.sin(2 * np.pi * 3_500.0 * ring_t)
    return rng.normal(size=n) + amplitude * np.convolve(pulses, ring)[:n]


def write(path, fmt: str, signal, fs: float, rpm: float, *, with_rate: bool = True,
          with_speed: bool = True) -> Path:
    """``signal`` in the format ``fmt`` (``"cwru"``, ``"mfpt"``, ``"mat"``, ``"csv"``,
    ``"npz"``, ``"wav"``), with its rate and speed where the format can hold them and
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
    elif fmt == "npz":
        np.savez(path, acc=signal, **({"fs": fs} if with_rate else {}))
    elif fmt == "wav":
        wavfile.write(path, int(fs), (signal / np.abs(signal).max() * 20000).astype(np.int16))
    else:
        raise ValueError(fmt)
    return path


FORMATS = {"cwru": ".mat", "mfpt": ".mat", "mat": ".mat", "csv": ".csv", "npz": ".npz",
           "wav": ".wav"}
"""Format -> suffix; the speed each holds (CWRU's RPM, MFPT's rate, a plain MAT's rpm; CSV,
NPZ and WAV hold none) is given to the reader where it does not."""
HOLDS_SPEED = {"cwru", "mfpt", "mat"}
HOLDS_RATE = {"mfpt", "mat", "csv", "npz", "wav"}
"""The formats whose file holds its rate (a CWRU file outside the table does not)."""
