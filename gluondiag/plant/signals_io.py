"""Write simulated signals as CSV, read them back (CSV, fmpy CSV or .npz), and plot them."""

from __future__ import annotations

import warnings
import zipfile
from pathlib import Path

import numpy as np

from ..labels import N_JOINTS
from ..robot.torque_table import write_csv
from .driver import OUTPUT_GROUPS, Signals

UNITS = {"acc": "m/s²", "q": "rad", "qd": "rad/s", "tau_motor": "N·m"}
# Largest spread of the time steps of a CSV, relative to the step, still read as uniform
# sampling (write_signals writes 17 significant digits).
TIME_STEP_TOLERANCE = 1e-6


def signals_table(signals: Signals) -> np.ndarray:
    """Structured array: time, then acc[j], q[j], qd[j], tau_motor[j] for j = 1..6."""
    names = ["time"] + [f"{g}[{j}]" for g in OUTPUT_GROUPS for j in range(1, N_JOINTS + 1)]
    columns = [signals.t] + [getattr(signals, g)[:, j] for g in OUTPUT_GROUPS for j in range(N_JOINTS)]
    return np.rec.fromarrays(columns, names=names).view(np.ndarray)


def write_signals(path, signals: Signals) -> Path:
    return write_csv(path, signals_table(signals))


def read_signals(path) -> Signals:
    """Signals from a CSV or an ``.npz`` file.

    A CSV needs a header row naming ``time`` [s] and ``acc[1]`` ... ``acc[6]`` [m/s²], as
    ``gluondiag simulate -o`` and ``fmpy simulate --output-file`` write them (fmpy quotes the
    names). An ``.npz`` holds the same columns by name, or arrays ``t`` (or ``time``) of shape
    (n,) and ``acc`` (and ``q``, ``qd``, ``tau_motor``) of shape (n, 6). The sampling must be
    uniform; the other outputs (``q[j]``, ``qd[j]``, ``tau_motor[j]``) are read where present and
    NaN otherwise, so a measurement of the six accelerometers alone is read too.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    Signals
        ``t`` from the file, ``fs`` from its time step; ``meta`` holds the ``source`` path,
        ``fs`` and the output groups ``missing`` from the file.

    Raises
    ------
    FileNotFoundError
        If there is no file at ``path``.
    ValueError
        If the file lacks ``time`` or an ``acc[j]`` column, a value is not a number, there are
        fewer than two rows, or the time does not grow in equal steps.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no signals file {path}")
    columns = _npz_columns(path) if path.suffix.lower() == ".npz" else _csv_columns(path)
    required = ["time"] + [f"acc[{j}]" for j in range(1, N_JOINTS + 1)]
    missing = [name for name in required if name not in columns]
    if missing:
        raise ValueError(f"{path} has no column {', '.join(missing)}: a signals file needs "
                         f"time and acc[1] ... acc[{N_JOINTS}]")
    lengths = {len(column) for column in columns.values()}
    if len(lengths) > 1 or min(lengths) < 2:
        raise ValueError(f"{path} holds columns of {sorted(lengths)} samples; a run needs at "
                         f"least two samples in every column")
    t = columns["time"]
    steps = np.diff(t)
    step = float(np.median(steps))
    uneven = np.flatnonzero(np.abs(steps - step) > TIME_STEP_TOLERANCE * abs(step))
    if step <= 0 or uneven.size:
        row = int(uneven[0]) + 2 if uneven.size else 2
        raise ValueError(f"{path}: the time does not grow in equal steps (step {step:g} s, "
                         f"but not between rows {row - 1} and {row} of the data)")
    fs = float((len(t) - 1) / (t[-1] - t[0]))
    absent = [group for group in OUTPUT_GROUPS
              if any(f"{group}[{j}]" not in columns for j in range(1, N_JOINTS + 1))]
    nan = np.full(len(t), np.nan)
    groups = {group: np.column_stack([columns.get(f"{group}[{j}]", nan)
                                      for j in range(1, N_JOINTS + 1)])
              for group in OUTPUT_GROUPS}
    return Signals(t=t, fs=fs, meta={"source": str(path), "fs": fs, "missing": absent}, **groups)


def _csv_columns(path: Path) -> dict[str, np.ndarray]:
    with path.open() as file:
        names = [name.strip().strip('"').strip() for name in file.readline().strip().split(",")]
    try:
        with warnings.catch_warnings():  # a header alone is refused below, by name
            warnings.filterwarnings("ignore", "loadtxt: input contained no data")
            values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{path} is not a numeric CSV: {exc}") from None
    if values.shape[0] and values.shape[1] != len(names):
        raise ValueError(f"{path} holds rows of {values.shape[1]} values under {len(names)} "
                         f"column names")
    return dict(zip(names, values.T if values.shape[0] else np.zeros((len(names), 0))))


def _npz_columns(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: np.asarray(archive[name]) for name in archive.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path} is not a readable .npz file: {exc}") from None
    columns = {}
    for name, array in arrays.items():
        if not np.issubdtype(array.dtype, np.number):
            raise ValueError(f"{path}: {name} is not numeric ({array.dtype})")
        name = "time" if name == "t" else name
        if name in OUTPUT_GROUPS:
            if array.ndim != 2 or array.shape[1] != N_JOINTS:
                raise ValueError(f"{path}: {name} must have shape (n, {N_JOINTS}), got "
                                 f"{array.shape}")
            columns |= {f"{name}[{j + 1}]": array[:, j].astype(float) for j in range(N_JOINTS)}
        elif array.ndim == 1:
            columns[name] = array.astype(float)
        else:
            raise ValueError(f"{path}: {name} must be one column, got shape {array.shape}")
    return columns


def plot_signals(path, signals: Signals) -> Path:
    """Accelerometer channels (one panel each) and joint angles, to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(N_JOINTS + 1, 1, figsize=(10, 12), sharex=True)
    faults = signals.meta.get("fault_types", [0] * N_JOINTS)
    for j, ax in enumerate(axes[:N_JOINTS]):
        ax.plot(signals.t, signals.acc[:, j], lw=0.4)
        ax.set_ylabel(f"acc[{j + 1}]\n[{UNITS['acc']}]")
        ax.set_title(f"joint {j + 1} accelerometer (fault type {faults[j]})", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1].plot(signals.t, signals.q, lw=1)
    axes[-1].set_ylabel(f"q [{UNITS['q']}]")
    axes[-1].legend([f"joint {j}" for j in range(1, N_JOINTS + 1)], ncol=6, fontsize=7,
                    loc="upper right")  # "best" searches 100 000 points, slowly
    axes[-1].set_xlabel("time t [s]")
    axes[-1].grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
