"""The state a ``gluondiag reproduce`` report's sections share (:class:`ReportRun`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .. import catalogue
from ..data import make_dataset
from .evaluation import Result, fit_and_score


@dataclass
class ReportRun:
    """What the sections of one ``gluondiag reproduce`` report share: where and at what scale it
    runs, its seeds and workers, where it logs, and the datasets, budgets and timings it keeps.

    Parameters
    ----------
    out : Path
        The report's folder (datasets under ``out/data``, figures under ``out/figures``).
    scale : str
        Dataset sizes and the nets' default training budget.
    seed : int
        Seed of the datasets and of the models.
    n_jobs : int or None
        Parallel simulation workers.
    progress : bool
        Progress bars while simulating.
    log : callable
        Receives one line per step.
    protocol : {"ours", "paper"}
        The datasets' split protocol.
    model_seeds : int
        Fits of each headline net (model seeds ``seed``, ``seed + 1``, ...).
    """

    out: Path
    scale: str
    seed: int
    n_jobs: int | None
    progress: bool
    log: Callable[[str], object]
    protocol: str = "ours"
    model_seeds: int = 1
    budgets: dict = field(default_factory=dict)  # model -> training budget, where not the scale
    timings: dict = field(default_factory=dict)
    datasets: dict = field(default_factory=dict)

    def dataset(self, preset: str, motion, sampling: str = "paper", *,
                protocol: str | None = None, tag: str = "", **options):
        """The dataset, made (or, stored by an earlier call with the same settings, reused by
        ``make_dataset``) on its first use in this run; under the run's protocol unless
        ``protocol`` is given. ``options`` go to ``make_dataset``; ``tag`` names them."""
        protocol = protocol or self.protocol
        motion_name = f"m{motion}" if isinstance(motion, int) else str(motion)
        name = (f"{preset}_{motion_name}" + ("" if sampling == "paper" else f"_{sampling}")
                + ("" if protocol == "ours" else f"_{protocol}") + (f"_{tag}" if tag else ""))
        if name not in self.datasets:
            self.log(f"dataset {name} ({self.scale})")
            start = time.perf_counter()
            self.datasets[name] = make_dataset(
                preset, out=self.out / "data" / name, motion=motion, scale=self.scale,
                seed=options.pop("seed", self.seed), sampling=sampling, n_jobs=self.n_jobs,
                progress=self.progress, protocol=protocol, **options)
            self.timings[f"dataset {name}"] = time.perf_counter() - start
        return name, self.datasets[name]

    def fit(self, stage: int, model: str, name: str, dataset, seed: int | None = None,
            **params) -> Result:
        """``model`` fitted on the dataset's training split (the model seed: ``seed``, else
        the run's) and scored on its test split."""
        train, test = dataset.train_test()
        estimator = catalogue.make_model(
            stage, model, fs=dataset.meta["fs"], n_steps=dataset.X.shape[1],
            budget=self.budgets.get(model, self.scale), seed=self.seed if seed is None else seed,
            channels=dataset.channels).set_params(**params)
        result = fit_and_score(model, name, estimator, train, test, dataset.labels)
        seeded = "" if seed is None else f" (model seed {seed})"
        self.log(f"  {model:>9} on {name}{seeded}: test accuracy {result.test_accuracy:.3f} "
                 f"({result.fit_seconds:.1f} s)")
        return result
