"""``gluondiag demo``: simulate a faulty robot, learn to diagnose it, diagnose new runs.

The whole story in one call, on embedded defaults: the FMU is checked (rebuilt when its
sources changed), two runs are simulated and plotted, a stage-1 dataset (``sf``, motion 1,
``cycle`` sampling: windows of a whole 10 s motion cycle at 10 kHz, with the joint angles) is
generated, the per-joint order-tracking diagnoser (:class:`~gluondiag.pipeline.JointDiagnoser`,
1 % false alarms) is trained on its training runs and scored on its held-out test runs (many
runs per label, every fault type, healthy runs; the false-alarm rate beside the accuracy), and
two runs it has never seen, an inner-race defect at joint 3 and a healthy robot (fresh seeds),
are diagnosed from their consecutive cycles.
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
from .detection import detection_curves

HELD_OUT_RUNS = {"faulty": "3=IF", "healthy": "Norm"}
HELD_OUT_CYCLES = {"tiny": 1, "small": 6}
SAMPLING = "cycle"


@dataclass
class DemoResult:
    """What the demo made: the output folder, the model artifact, scores and the diagnoses."""

    out: Path
    model_path: Path
    scores: dict
    diagnoses: dict
    truths: dict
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
        ``small``: 20 training runs (100 windows of 10 s) and 20 test runs per label, new runs
        of six cycles; ``tiny`` only exercises the code.
    seed : int, default=0
    n_jobs : int or None, default=None
        Simulation and feature workers.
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
    for name, faults in (("healthy", "Norm"), ("faulty", HELD_OUT_RUNS["faulty"])):
        signals = simulate(Scenario(motion=1, duration=2.0 if scale == "tiny" else 10.0,
                                    faults=faults, seed=seed))
        made.append(plot_signals(out / "figures" / f"signals_{name}.png", signals))

    log(f"2/4 generating the training data (preset sf, motion 1, {SAMPLING} sampling: "
        f"accelerometers and joint angles)")
    data_path = out / "data" / "sf_m1"
    dataset = make_dataset("sf", out=data_path, motion=1, scale=scale, seed=seed,
                           sampling=SAMPLING, n_jobs=n_jobs, progress=progress)
    train, test = dataset.train_test()
    fs = dataset.meta["fs"]
    log(f"   {_runs_text(train)} for training, {_runs_text(test)} held out; test faults by "
        f"type: " + ", ".join(f"{labels.FAULT_TYPES[c].short} {n}" for c, n in
                              _type_counts(test).items()))

    log(f"3/4 training the per-joint diagnoser on {len(train)} windows")
    diagnoser = zoo.make_diagnoser(fs=fs, channels=dataset.channels).set_params(
        n_jobs=n_jobs, verbose=int(progress))
    diagnoser.fit(np.asarray(train.X), train.y, defect_width=train.defect_width,
                  groups=train.groups)
    predicted = diagnoser.predict(test.X)
    scores = _scores(diagnoser, predicted, test)
    log("   held-out runs, each window alone: " + _scores_text(scores))
    if scores.get("width_mae_mm") is not None:
        log(f"   defect width: mean absolute error {scores['width_mae_mm']:.3f} mm")
    model_path = out / "model.zip"
    persist.save(diagnoser, model_path, metadata={"dataset": str(data_path), "scores": scores,
                                                  "channels": list(dataset.channels),
                                                  "protocol": dataset.protocol})
    made += _figures(out, predicted, test)

    cycles = HELD_OUT_CYCLES[scale]
    diagnoses, truths, seeds = {}, {}, []
    for name, faults in HELD_OUT_RUNS.items():
        log(f"4/4 diagnosing a new {name} run: {faults}, motion 1, {cycles} cycle(s)")
        scenario = _held_out_scenario(dataset.meta, seed, cycles, faults, taken=seeds)
        seeds.append(scenario.seed)
        signals = simulate(scenario)
        diagnoses[name] = diagnose_run(diagnoser, signals.acc, signals.fs, q=signals.q)
        truths[name] = np.asarray(scenario.fault_vector())
        log(diagnoses[name].describe(truth=truths[name]))
    log(f"wrote {model_path} and {len(made)} figures to {out / 'figures'} "
        f"({time.perf_counter() - start:.0f} s)")
    return DemoResult(out, model_path, scores, diagnoses, truths, made)


def _runs_text(part) -> str:
    return f"{len(part)} windows of {len(set(part.groups.tolist()))} runs"


def _type_counts(part) -> dict:
    """Faulty runs of each fault type 1-5 among the part's runs."""
    first = np.unique(part.groups, return_index=True)[1]
    codes = part.y[first]
    return {code: int(np.sum(codes == code)) for code in range(1, labels.N_FAULT_TYPES)}


def _scores(diagnoser, predicted, test) -> dict:
    from ..pipeline.joint_diagnoser import joint_scores

    scores = joint_scores(predicted, test.y)
    width, _ = diagnoser.predict_width(test.X)
    found = (predicted > 0) & (test.y > 0)
    error = 1e3 * np.abs(width[found] - test.defect_width[found])
    named = {"per_joint_accuracy": scores["joint"], "exact_match": scores["exact_match"],
             "false_alarm_rate": scores["false_alarm_rate"],
             "detection_rate": scores["detection_rate"], "type_right": scores["stage2"],
             "width_mae_mm": float(error.mean()) if error.size else None}
    # undefined (no healthy or no detected faulty joint): None, saved as null
    return {name: None if value is None or np.isnan(value) else value
            for name, value in named.items()}


def _scores_text(scores: dict) -> str:
    """The held-out scores but the width error, ``n/a`` where undefined."""
    return ", ".join(f"{name} {'n/a' if value is None else f'{value:.3f}'}"
                     for name, value in scores.items() if name != "width_mae_mm")


def _held_out_scenario(meta: dict, seed: int, cycles: int, faults: str, taken=()):
    """A fresh run: same sampling as the dataset, a seed none of its runs (nor ``taken``) used."""
    from ..plant import Scenario

    sampling = get_sampling(meta["sampling"])
    used = {run["seed"] for run in meta["runs"]} | set(taken)
    fresh = next(s for s in range(seed + 1, FMU_SEED_PERIOD) if s not in used)
    return Scenario(motion=1, duration=cycles * 10.0 - 1.0 / sampling.simulation_fs,
                    faults=faults, noise_std=0.03, seed=fresh, **sampling.simulation_settings())


def _figures(out: Path, predicted, test) -> list:
    codes = list(range(labels.N_FAULT_TYPES))
    per_joint = confusion_matrix(test.y.ravel(), np.where(predicted < 0, 0, predicted).ravel(),
                                 labels=codes)
    curves = detection_curves(predicted, test.y, test.defect_width, test.groups)
    return [
        figures.confusion(out / "figures" / "confusion_joints.png", per_joint,
                          [labels.FAULT_TYPES[c].short for c in codes],
                          title="Fault type per joint (held-out runs, one window each)"),
        figures.pod_curves(out / "figures" / "detection_curves.png",
                           {name: curves[name] for name in
                            ("all", *(f"joint {j}" for j in range(1, 7)))},
                           title="Detection against defect width (held-out runs, one cycle)"),
    ]
