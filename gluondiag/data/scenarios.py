"""Scenario sets: label set × motion × runs, each run a seeded scenario of the plant.

A dataset is planned before anything is simulated, so the plan (and everything drawn at random)
depends only on the arguments, never on the number of workers. Runs are numbered train first,
then test, label by label. Run ``i`` draws its fault types, defect widths and noise level from
``SeedSequence(seed).spawn(n_runs)[i]``; its FMU seed is ``(offset + i) mod 2**17`` with the
offset drawn from the dataset seed, so no two runs of a dataset share slip, impact-amplitude
and noise streams.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..plant import Scenario
from .presets import SPLITS, Preset, Sampling
from .windows import samples_for, split_counts

# The FMU hashes 128 * seed + stream index modulo 2**24: seeds 2**17 apart give equal runs.
FMU_SEED_PERIOD = 2**17
DEFECT_WIDTH_RANGE_M = (0.3e-3, 0.7e-3)
NOISE_STD_RANGE = (0.01, 0.05)


@dataclass(frozen=True)
class RunPlan:
    """One run of a dataset: which label and split it serves and the scenario it simulates.

    ``n_windows`` windows are cut from it; ``scenario.duration`` holds exactly those.
    """

    run: int
    label: str
    split: str
    n_windows: int
    scenario: Scenario

    def describe(self) -> dict:
        """JSON-ready description (the dataset's meta lists one per run)."""
        s = self.scenario
        return {"run": self.run, "label": self.label, "split": self.split,
                "n_windows": self.n_windows, "motion": s.motion, "duration_s": s.duration,
                "fault_types": list(s.faults), "defect_width_m": list(s.defect_width),
                "noise_std": s.noise_std, "seed": s.seed, "fs": s.fs,
                "parameters": dict(s.parameters)}


def run_scenario(run: dict) -> Scenario:
    """The plant scenario of a run described in a dataset's meta (an entry of ``meta["runs"]``).

    ``simulate(run_scenario(dataset.meta["runs"][i]))`` simulates run ``i`` again, e.g. with
    ``dataclasses.replace(..., duration=60.0)`` for a longer stretch of it.
    """
    try:
        return Scenario(motion=run["motion"], duration=run["duration_s"],
                        faults=tuple(run["fault_types"]),
                        defect_width=tuple(run["defect_width_m"]), noise_std=run["noise_std"],
                        seed=run["seed"], fs=run["fs"], parameters=dict(run["parameters"]))
    except (KeyError, TypeError) as exc:
        raise ValueError(f"not a run of a dataset's meta (an entry of meta['runs']): "
                         f"{exc!r}") from None


def plan_runs(preset: Preset, label_names, motion: int, windows_per_label: tuple[int, int],
              sampling: Sampling, seed: int, defect_width_m=DEFECT_WIDTH_RANGE_M,
              noise_std=NOISE_STD_RANGE, runs_per_label: tuple[int, int] = (1, 1)
              ) -> list[RunPlan]:
    """The runs of a dataset, train runs first.

    Parameters
    ----------
    preset : Preset
    label_names : sequence of str
        Labels of ``preset`` to include.
    motion : int
        Planned motion, 1 or 2.
    windows_per_label : (int, int)
        Training and test windows per label.
    sampling : Sampling
    seed : int
        Dataset seed.
    defect_width_m, noise_std : (float, float)
        Ranges [m] and [m/s²] of the uniformly drawn defect width of each faulty joint and of
        each run's accelerometer noise.
    runs_per_label : (int, int)
        Least training and test runs per label (fewer only if there are fewer windows); the
        windows are spread evenly over them.

    Returns
    -------
    list of RunPlan
    """
    low_width, high_width = _check_range(defect_width_m, "defect_width_m")
    low_noise, high_noise = _check_range(noise_std, "noise_std")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    per_run = (sampling.max_run_samples - sampling.window) // sampling.stride + 1
    layout = [
        (split, label, count)
        for split, total, least in zip(SPLITS, windows_per_label, runs_per_label)
        for label in label_names
        for count in split_counts(total, per_run, least)
    ]
    if len(layout) > FMU_SEED_PERIOD:
        raise ValueError(f"{len(layout)} runs exceed the FMU's {FMU_SEED_PERIOD} distinct seeds")
    root = np.random.SeedSequence(seed)
    offset = int(np.random.default_rng(root).integers(FMU_SEED_PERIOD))
    plans = []
    for run, ((split, label, count), child) in enumerate(zip(layout, root.spawn(len(layout)))):
        rng = np.random.default_rng(child)
        faults = preset.fault_vector(label, rng)
        widths = np.where(faults != 0, rng.uniform(low_width, high_width, faults.size), 0.0)
        n_samples = samples_for(count, sampling.window, sampling.stride)
        scenario = Scenario(
            motion=motion, duration=(n_samples - 1) / sampling.fs,
            faults=tuple(int(code) for code in faults),
            defect_width=tuple(float(width) for width in widths),
            noise_std=float(rng.uniform(low_noise, high_noise)),
            seed=(offset + run) % FMU_SEED_PERIOD, **sampling.simulation_settings(),
        )
        plans.append(RunPlan(run, label, split, count, scenario))
    return plans


def _check_range(bounds, what: str) -> tuple[float, float]:
    low, high = (float(value) for value in bounds)
    if not (np.isfinite(low) and np.isfinite(high) and 0 <= low <= high):
        raise ValueError(f"{what} must be a range (low, high) with 0 <= low <= high, got {bounds}")
    return low, high
