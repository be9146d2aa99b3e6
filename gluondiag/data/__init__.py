"""Datasets: the paper's fault scenarios, simulated in parallel, windowed, split by run.

- :func:`make_dataset` plans a preset's runs (label set × motion × seeded runs), simulates them
  with ``joblib.Parallel`` (resumable; any joblib backend, or a Dask cluster with
  ``scheduler=``) and stores X, y, groups and meta.
- :func:`load` opens a stored dataset (X memory-mapped) as a :class:`Dataset`;
  ``Dataset.train_test()`` splits it by run.
- ``PRESETS`` (``sf``, ``mf``, ``jf-sf``, ``jf-mf``), ``SAMPLINGS`` (``physical``, ``paper``)
  and ``SCALES`` (``tiny``, ``small``, ``paper``) hold the choices; :class:`Augmentation`
  scales and noises training windows.
"""

from .augment import Augmentation
from .cluster import ClusterError
from .dataset import Dataset, load
from .generate import make_dataset
from .presets import PRESETS, SAMPLINGS, SCALES, Preset, Sampling
from .scenarios import RunPlan, plan_runs, run_scenario
from .store import DatasetError
from .windows import sliding_windows

__all__ = [
    "Augmentation",
    "ClusterError",
    "Dataset",
    "DatasetError",
    "PRESETS",
    "Preset",
    "RunPlan",
    "SAMPLINGS",
    "SCALES",
    "Sampling",
    "load",
    "make_dataset",
    "plan_runs",
    "run_scenario",
    "sliding_windows",
]
