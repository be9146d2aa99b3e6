"""A stored dataset in memory: memory-mapped windows, labels, run groups and the split."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import channels as layouts
from . import store
from .augment import Augmentation
from .presets import MIXED_SPLIT, SPLITS
from .programs import program_cycle_s, source_name
from .protocols import DEFAULT_PROTOCOL


def window_arrays(runs: list[dict]) -> dict:
    """``y``, ``y_label`` and ``groups`` (one row per window) of the runs described in a meta."""
    counts = [run["n_windows"] for run in runs]
    return {
        "y": np.repeat(np.array([run["fault_types"] for run in runs], dtype=np.int64), counts,
                       axis=0),
        "y_label": np.repeat(np.array([run["label"] for run in runs], dtype=str), counts),
        "groups": np.repeat(np.array([run["run"] for run in runs], dtype=np.int64), counts),
    }


def window_positions(runs: list[dict]) -> dict:
    """``split`` (``"train"`` or ``"test"``) and ``position`` (index of the window within its
    run) of each window of the runs described in a meta."""
    splits, positions = [], []
    for run in runs:
        mixed = run["split"] == MIXED_SPLIT
        split = np.full(run["n_windows"], "train" if mixed else run["split"],
                        dtype=f"<U{max(map(len, SPLITS))}")
        if mixed:
            split[np.asarray(run["test_windows"], dtype=np.int64)] = "test"
        splits.append(split)
        positions.append(np.arange(run["n_windows"]))
    return {"split": np.concatenate(splits), "position": np.concatenate(positions)}


@dataclass(frozen=True, eq=False)
class Dataset:
    """Windows of simulated runs with their labels.

    Attributes
    ----------
    X : ndarray of float32, shape (n, T, C)
        Accelerometer windows [m/s²] (memory-mapped when loaded).
    y : ndarray of int, shape (n, 6)
        Per-joint fault codes 0-5 (Table 6) of each window's run.
    y_label : ndarray of str, shape (n,)
        The label of each window: a Table 3 name (stage 1) or ``JF0``-``JF5`` (stage 2).
    groups : ndarray of int, shape (n,)
        Run id of each window. Under the ``ours`` protocol a run is wholly in the training or
        wholly in the test split; under ``paper`` its windows go to both.
    split : ndarray of str, shape (n,)
        ``"train"`` or ``"test"`` for each window.
    position : ndarray of int, shape (n,)
        Index of each window within its run: windows ``k`` and ``m`` of a run share
        ``max(0, window - |k - m| * stride)`` samples.
    meta : dict
        The dataset's meta.json (it describes the whole stored dataset, also for a subset).
    path : Path or None
        The dataset directory it was loaded from.
    """

    X: np.ndarray
    y: np.ndarray
    y_label: np.ndarray
    groups: np.ndarray
    split: np.ndarray
    position: np.ndarray
    meta: dict
    path: Path | None = None

    def __len__(self) -> int:
        return len(self.groups)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(self.meta["labels"])

    @property
    def channels(self) -> tuple[str, ...]:
        """The channel layout of ``X`` (e.g. ``acc[1]`` … ``acc[6]``, ``q[1]`` … ``q[6]``)."""
        return tuple(self.meta["channels"])

    @property
    def protocol(self) -> str:
        """``"ours"`` (split by run, varied conditions) or ``"paper"`` (see :mod:`.protocols`)."""
        return self.meta.get("protocol", DEFAULT_PROTOCOL)

    @property
    def defect_width(self) -> np.ndarray:
        """Defect width [m] of each joint in each window's run, (n, 6); 0 where healthy."""
        runs = self.meta["runs"]
        by_run = np.zeros((max(run["run"] for run in runs) + 1, len(runs[0]["defect_width_m"])))
        by_run[[run["run"] for run in runs]] = [run["defect_width_m"] for run in runs]
        return by_run[self.groups]

    @property
    def program(self) -> np.ndarray:
        """The robot program of each window's run (str, n,): ``"motion 1"``, ``"random
        <seed>"`` or a user program's name and hash; a grouping for splits that hold out whole
        programs (with ``motion="random"`` every run has its own)."""
        return self._by_run(lambda run: run.get("program", f"motion {run['motion']}"), str)

    @property
    def speed_override(self) -> np.ndarray:
        """The speed override of each window's run (n,), 1 at full speed."""
        return self._by_run(lambda run: run.get("speed_override", 1.0), float)

    @property
    def payload_kg(self) -> np.ndarray:
        """The payload [kg] of each window's run (n,), 0 without one."""
        return self._by_run(lambda run: run.get("payload_kg", 0.0), float)

    @property
    def cycle_s(self) -> np.ndarray:
        """The cycle of each window's program as the robot played it [s] (n,): the program's
        period over the speed override, NaN where the program does not repeat. A window at
        least that long holds the whole program (``JointDiagnoser.fit(cycle_s=...)``)."""
        return self._by_run(lambda run: program_cycle_s(run["motion"])
                            / run.get("speed_override", 1.0), float)

    @property
    def window_start(self) -> np.ndarray:
        """Start of each window within its run [samples] (``position`` × stride): windows of a
        run whose starts differ by at least the window length share no samples."""
        return self.position * int(self.meta["stride"])

    def _by_run(self, value, dtype) -> np.ndarray:
        runs = self.meta["runs"]
        by_run = {run["run"]: value(run) for run in runs}
        return np.asarray([by_run[group] for group in self.groups.tolist()], dtype=dtype)

    def subset(self, selection) -> "Dataset":
        """The windows picked by a boolean mask (n,) or indices; a view if they are contiguous."""
        index = np.arange(len(self))[selection]
        if index.size and index[-1] - index[0] + 1 == index.size:
            index = slice(int(index[0]), int(index[-1]) + 1)
        return replace(self, X=self.X[index], y=self.y[index], y_label=self.y_label[index],
                       groups=self.groups[index], split=self.split[index],
                       position=self.position[index])

    def train_test(self, augment: Augmentation | None = None,
                   random_state=None) -> tuple["Dataset", "Dataset"]:
        """The training and the test windows: split by run (``ours``) or by window
        (``paper``).

        Parameters
        ----------
        augment : Augmentation, optional
            Applied to the training windows only (which are then read into memory); the test
            windows stay as stored.
        random_state : int or numpy.random.Generator, optional
            Seed of the augmentation.

        Returns
        -------
        (Dataset, Dataset)
            Memory-mapped views of the stored arrays (``ours``: the training set is stored
            first); under ``paper`` copies in memory (the splits interleave).
        """
        split = self.split
        train, test = self.subset(split == "train"), self.subset(split == "test")
        if augment is not None:
            train = replace(train, X=augment(train.X, random_state))
        return train, test

    def counts(self) -> dict[str, dict[str, int]]:
        """Windows per label and split: ``{label: {"train": n, "test": n}}``."""
        split = self.split
        return {label: {part: int(np.sum((self.y_label == label) & (split == part)))
                        for part in SPLITS}
                for label in self.labels}

    def run_counts(self) -> dict[str, dict[str, int]]:
        """Runs (the unit of independence) per label and split: ``{label: {"train": n, ...}}``;
        under ``paper`` a label's one run counts in both splits."""
        split = self.split
        return {label: {part: int(np.unique(self.groups[(self.y_label == label)
                                                        & (split == part)]).size)
                        for part in SPLITS}
                for label in self.labels}

    def describe(self) -> str:
        """A few lines on sizes, sampling, labels and windows per label and split."""
        meta, (n, steps, channels) = self.meta, self.X.shape
        present = set(self.groups.tolist())
        runs = {run["run"]: run["split"] for run in meta["runs"] if run["run"] in present}
        lines = [
            f"preset {meta['preset']} ({meta['description']}), {source_name(meta['motion'])}, "
            f"scale {meta['scale']}, seed {meta['seed']}, protocol {self.protocol}",
            f"X {n} x {steps} x {channels} {self.X.dtype} ({self.X.nbytes / 1e6:.1f} MB), "
            f"channels {', '.join(meta['channels'])}",
            f"sampling {meta['sampling']}: {meta['fs']:g} Hz, window {meta['window']} samples "
            f"({meta['window'] / meta['fs']:g} s), stride {meta['stride']} "
            f"({meta['stride'] / meta['fs']:g} s)",
            f"runs {len(runs)}: " + ", ".join(
                f"{sum(part == split for part in runs.values())} {split}"
                for split in SPLITS + ((MIXED_SPLIT,) if MIXED_SPLIT in runs.values() else ())),
            f"{'label':<8}{'windows (runs)':>16}{'':>16}",
            f"{'':<8}{'train':>16}{'test':>16}",
        ]
        counts, runs = self.counts(), self.run_counts()

        def cell(windows: int, n_runs: int) -> str:
            return f"{windows} ({n_runs})"

        lines += [f"{label:<8}" + "".join(f"{cell(c[part], runs[label][part]):>16}"
                                          for part in SPLITS)
                  for label, c in counts.items()]
        totals = [cell(sum(c[part] for c in counts.values()),
                       sum(r[part] for r in runs.values())) for part in SPLITS]
        lines.append(f"{'total':<8}{totals[0]:>16}{totals[1]:>16}")
        return "\n".join(lines)


def load(path, mmap_mode: str | None = "r") -> Dataset:
    """Open the dataset stored in directory ``path``.

    Parameters
    ----------
    path : str or Path
    mmap_mode : str or None
        ``numpy.load`` mode of X (``"r"``: memory-mapped, read-only; None: read into memory).

    Raises
    ------
    DatasetError
        If ``path`` is not a complete gluondiag dataset (unfinished, foreign, another format
        version) or its arrays disagree with its meta.json.
    """
    path = Path(path)
    meta = store.read_meta(path)
    arrays = store.open_arrays(path, meta, mmap_mode)
    try:
        expected = window_arrays(meta["runs"])
    except (KeyError, TypeError, ValueError) as exc:
        raise store.DatasetError(f"{path / store.META} has malformed runs: {exc!r}") from None
    for name, values in expected.items():
        if not np.array_equal(np.asarray(arrays[name]), values):
            raise store.DatasetError(f"{path / (name + '.npy')} disagrees with the runs in "
                                     f"{store.META}: corrupt dataset")
    if {run["split"] for run in meta["runs"]} - {*SPLITS, MIXED_SPLIT}:
        raise store.DatasetError(f"{path / store.META} names splits other than "
                                 f"{(*SPLITS, MIXED_SPLIT)}")
    try:
        positions = window_positions(meta["runs"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise store.DatasetError(f"{path / store.META} has malformed test windows: "
                                 f"{exc!r}") from None
    try:
        layout = layouts.check_layout(meta.get("channels", ()))
    except ValueError as exc:
        raise store.DatasetError(f"{path / store.META} has a bad channel layout: {exc}") from None
    if len(layout) != arrays["X"].shape[2]:
        raise store.DatasetError(f"{path / 'X.npy'} holds {arrays['X'].shape[2]} channels, but "
                                 f"{store.META} names {len(layout)}: {', '.join(layout)}")
    return Dataset(X=arrays["X"], y=arrays["y"], y_label=arrays["y_label"],
                   groups=arrays["groups"], meta=meta, path=path, **positions)
