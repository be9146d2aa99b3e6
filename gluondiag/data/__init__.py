"""Datasets: the paper's fault scenarios, simulated in parallel, windowed, split by run.

- :func:`make_dataset` plans a preset's runs (label set × motion × seeded runs), simulates them
  with ``joblib.Parallel`` (resumable; any joblib backend, or a Dask cluster with
  ``scheduler=``) and stores X, y, groups and meta; ``protocol="paper"`` plans the paper's
  one run per label at fixed conditions, split by window (:mod:`.protocols`).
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
from .protocols import PAPER_CONDITIONS, PROTOCOLS
from .scenarios import RunPlan, plan_paper_runs, plan_runs, run_scenario
from .store import DatasetError
from .windows import sliding_windows

__all__ = [
    "Augmentation",
    "ClusterError",
    "Dataset",
    "DatasetError",
    "PAPER_CONDITIONS",
    "PRESETS",
    "PROTOCOLS",
    "Preset",
    "RunPlan",
    "SAMPLINGS",
    "SCALES",
    "Sampling",
    "load",
    "make_dataset",
    "plan_paper_runs",
    "plan_runs",
    "run_scenario",
    "sliding_windows",
]
