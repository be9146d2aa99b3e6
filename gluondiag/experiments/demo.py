"""``gluondiag demo``: simulate a faulty robot, learn to diagnose it, diagnose a new run.

The whole story in one call, on embedded defaults: the FMU is checked (rebuilt when its
sources changed), two runs are simulated and plotted, a stage-1 dataset (``sf``, motion 1,
``cycle`` sampling: windows of a whole 10 s motion cycle at 10 kHz) is generated, a
:class:`~gluondiag.pipeline.TwoStageDiagnoser` of the pair that works best on our plant (band-
energy profile, then envelope spectrum; ``zoo.PHYSICS_PAIR``) is trained on its training runs
and scored on its test runs, and a run it has never seen (an inner-race defect at joint 3, a
fresh seed) is diagnosed window by window.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from sklearn.metrics import confusion_matrix

from .. import labels, persist
from ..data import make_dataset
from ..data.presets import get_sampling
from ..data.scenarios import FMU_SEED_PERIOD
from . import DEMO_SCALES, figures, zoo

HELD_OUT_FAULTS = "3=IF"
HELD_OUT_CYCLES = {"tiny": 1, "small": 3}
SAMPLING = "cycle"


@dataclass
class DemoResult:
    """What the demo made: the output folder, the model artifact, scores and the diagnosis."""

    out: Path
    model_path: Path
    scores: dict
    diagnosis: object
    truth: np.ndarray
    figures: list


def ensure_fmu(log=print) -> Path:
    """The FMU ``simulate`` runs, rebuilt first when the Modelica or exporter sources changed."""
    from ..plant.build import build_fmu, built_hash, default_paths, source_hash

    modelica_dir, fmu_dir, fmu_path = default_paths()
    if not modelica_dir.is_dir():
        return fmu_path  # an installed package: its FMU is the one it was built with
    if fmu_path.is_file() and built_hash(fmu_path) == source_hash(modelica_dir, fmu_dir):
        log(f"FMU up to date: {fmu_path}")
        return fmu_path
    log("FMU missing or stale: building it")
    return build_fmu().path


def run_demo(out="gluondiag-demo", *, scale: str = "small", seed: int = 0,
             n_jobs: int | None = None, progress: bool = True, log=print) -> DemoResult:
    """Run the demo into ``out``; see the module docstring.

    Parameters
    ----------
    out : path-like, default="gluondiag-demo"
        Output folder: ``model.zip``, ``figures/*.png``, the dataset under ``data/``
        (reused by a second run).
    scale : {"tiny", "small"}, default="small"
        ``small``: 700 training windows of 10 s (about 2 min on 2 cores, 2 GB of disk);
        ``tiny`` only exercises the code.
    seed : int, default=0
    n_jobs : int or None, default=None
        Simulation workers.
    progress : bool, default=True
    log : callable, default=print

    Returns
    -------
    DemoResult
    """
    from ..inference import diagnose_run
    from ..plant import Scenario, simulate
    from ..plant.signals_io import plot_signals

    if scale not in DEMO_SCALES:
        raise ValueError(f"unknown demo scale {scale!r}; use one of {DEMO_SCALES}")
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    ensure_fmu(log)

    log("1/4 simulating a healthy and a faulty run (motion 1, 10 kHz)")
    made = []
    for name, faults in (("healthy", "Norm"), ("faulty", HELD_OUT_FAULTS)):
        signals = simulate(Scenario(motion=1, duration=2.0 if scale == "tiny" else 10.0,
                                    faults=faults, seed=seed))
        made.append(plot_signals(out / "figures" / f"signals_{name}.png", signals))

    log(f"2/4 generating the training data (preset sf, motion 1, {SAMPLING} sampling)")
    data_path = out / "data" / "sf_m1"
    dataset = make_dataset("sf", out=data_path, motion=1, scale=scale, seed=seed,
                           sampling=SAMPLING, n_jobs=n_jobs, progress=progress)
    train, test = dataset.train_test()
    fs = dataset.meta["fs"]

    log(f"3/4 training both stages on {len(train)} windows")
    diagnoser = zoo.make_two_stage(fs=fs, n_steps=dataset.X.shape[1], budget=scale, seed=seed,
                                   **zoo.PHYSICS_PAIR)
    diagnoser.fit(np.asarray(train.X), train.y)
    X_test = np.asarray(test.X)
    scores = diagnoser.stage_scores(X_test, test.y)
    log("   held-out runs: " + ", ".join(f"{k} {v:.3f}" for k, v in scores.items()))
    model_path = out / "model.zip"
    persist.save(diagnoser, model_path, metadata={"dataset": str(data_path), "scores": scores})
    made += _confusions(out, diagnoser, X_test, test)

    cycles = HELD_OUT_CYCLES[scale]
    log(f"4/4 diagnosing a new run: {HELD_OUT_FAULTS}, motion 1, {cycles} cycle(s)")
    scenario = _held_out_scenario(dataset.meta, seed, cycles)
    signals = simulate(scenario)
    diagnosis = diagnose_run(diagnoser, signals.acc, signals.fs)
    truth = np.asarray(scenario.fault_vector())
    log(diagnosis.describe(truth=truth))
    made.append(_scalogram(out, diagnoser, signals, fs))
    log(f"wrote {model_path} and {len(made)} figures to {out / 'figures'} "
        f"({time.perf_counter() - start:.0f} s)")
    return DemoResult(out, model_path, scores, diagnosis, truth, made)


def _held_out_scenario(meta: dict, seed: int, cycles: int):
    """The fresh run: same sampling as the dataset, a seed none of its runs used."""
    from ..plant import Scenario

    sampling = get_sampling(meta["sampling"])
    used = {run["seed"] for run in meta["runs"]}
    fresh = next(s for s in range(seed + 1, FMU_SEED_PERIOD) if s not in used)
    return Scenario(motion=1, duration=cycles * 10.0 - 1.0 / sampling.simulation_fs,
                    faults=HELD_OUT_FAULTS, noise_std=0.03, seed=fresh,
                    **sampling.simulation_settings())


def _confusions(out: Path, diagnoser, X_test, test) -> list:
    stage1 = diagnoser.locator_.predict(X_test)
    names = list(diagnoser.stage1_classes_)
    codes = list(range(labels.N_FAULT_TYPES))
    per_joint = confusion_matrix(test.y.ravel(), diagnoser.predict(X_test).ravel(), labels=codes)
    return [
        figures.confusion(out / "figures" / "confusion_stage1.png",
                          confusion_matrix(test.y_label, stage1, labels=names), names,
                          title="Stage 1: faulty joints (test runs)"),
        figures.confusion(out / "figures" / "confusion_joints.png", per_joint,
                          [labels.FAULT_TYPES[c].short for c in codes],
                          title="Both stages: fault type per joint (test runs)"),
    ]


def _scalogram(out: Path, diagnoser, signals, fs: float) -> Path:
    from ..features import CWTScalogram

    step = int(round(signals.fs / fs))
    window = signals.acc[::step][: diagnoser.n_features_in_, 2][None, :, None]
    cwt = CWTScalogram(fs=fs, n_scales=64, image_size=(64, 64))
    image = cwt.fit_transform(window)
    return figures.scalograms(out / "figures" / "scalogram_joint3.png", image,
                              [f"joint 3, {HELD_OUT_FAULTS.split('=')[1]}"],
                              duration_s=window.shape[1] / fs, frequencies=cwt.frequencies_,
                              title="CWT scalogram of the new run (normalised |coefficients|)")
