"""``gluondiag demo``: simulate a faulty robot, learn to diagnose it, diagnose new runs.

The whole story in one call, on embedded defaults: the FMU is checked (rebuilt when its
sources changed); a robot program the diagnoser will never see is drawn, and a healthy and a
faulty run of it are simulated and plotted; a stage-1 dataset of single- and multi-joint faults
(``all``: Norm, SF1-SF6, MF1-MF6) is generated in which every run plays a random program of its
own at a speed override of 30-100 % with a payload of up to the rated 0.5 kg (``cycle``
sampling: 10 s windows at 10 kHz with the joint angles, 10 s apart); the per-joint
order-tracking diagnoser (:class:`~gluondiag.pipeline.JointDiagnoser`, 1 % false alarms) is
trained on its training runs and scored on its held-out test runs (other programs, every fault
type, healthy runs; the false-alarm rate beside the accuracy); and two runs of the new program,
an inner-race defect at joint 3 and a healthy robot, are diagnosed from their consecutive
windows.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from sklearn.metrics import confusion_matrix

from .. import catalogue, labels, persist
from ..data import make_dataset
from ..data.presets import get_sampling
from ..data.programs import PAYLOAD_RANGE_KG, PROGRAM_SEEDS, SPEED_OVERRIDE_RANGE
from ..data.scenarios import FMU_SEED_PERIOD
from ..metrics import detection_curves, finite_or_none, joint_scores, width_error_mm
from ..robot import GLUON_6L3, random_program
from . import DEMO_SCALES, figures

HELD_OUT_RUNS = {"faulty": "3=IF", "healthy": "Norm"}
HELD_OUT_CYCLES = {"tiny": 1, "small": 6}
"""Windows of 10 s (cycles of the paper's motions) each new run of the new program lasts."""
HELD_OUT_SPEED = 0.8  # the new program's speed override
HELD_OUT_PAYLOAD_KG = 0.3  # and the payload it carries
SAMPLING = "cycle"
PLOTTED_S = get_sampling(SAMPLING).window_s  # the plotted runs: one window
TRAIN_STRIDE = 100_000  # 10 s: a run's windows share no samples and measure the cycles' link
PRESET = "all"
DEMO_RUNS = {"small": {"runs_per_label": (25, 10), "windows_per_label": (38, 10)}}
"""Runs and windows per label of the small demo (train, test): 25 training runs, 13 of two
windows 10 s apart (what measures the cycles' link) and 12 of one, and 10 test runs of one;
tiny takes its scale's. What counts is the training runs, not their windows: fitted on the
0.9.1 demo's dataset (25 runs of four windows 5 s apart), its model scored 0.933 exact match
on the same 260 held-out runs with all four windows, 0.948 and 0.929 with these windows (two
picks), and 0.873-0.948 with the two windows of 15 runs (``benchmarks/bench_demo_sizes.py``,
2026-12-24, 2-core AMD EPYC)."""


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
    from ..plant.build import build_fmu, default_paths, is_current

    modelica_dir, fmu_dir, fmu_path = default_paths()
    if not modelica_dir.is_dir():
        return fmu_path  # an installed package: its FMU is the one it was built with
    if fmu_path.is_file() and is_current(fmu_path, modelica_dir, fmu_dir):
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
        ``small``: 25 training runs (38 windows of 10 s) and 10 test runs per label
        (``DEMO_RUNS``), new runs of six cycles; ``tiny`` only exercises the code.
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
    from ..plant import simulate

    if scale not in DEMO_SCALES:
        raise ValueError(f"unknown demo scale {scale!r}; use one of {DEMO_SCALES}")
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    ensure_fmu(log)

    program = new_program(seed)
    made = _plotted_runs(out, program, scale, seed, log)

    log(f"2/4 generating the training data (preset {PRESET}: single- and multi-joint faults; "
        f"a random program per run at {100 * SPEED_OVERRIDE_RANGE[0]:g}-"
        f"{100 * SPEED_OVERRIDE_RANGE[1]:g} % speed with {PAYLOAD_RANGE_KG[0]:g}-"
        f"{PAYLOAD_RANGE_KG[1]:g} kg; {SAMPLING} sampling: accelerometers and joint angles)")
    data_path = out / "data" / f"{PRESET}_random"
    dataset = make_dataset(PRESET, out=data_path, motion="random", scale=scale, seed=seed,
                           sampling=SAMPLING, stride=TRAIN_STRIDE,
                           speed_override=SPEED_OVERRIDE_RANGE, payload_kg=PAYLOAD_RANGE_KG,
                           n_jobs=n_jobs, progress=progress, **DEMO_RUNS.get(scale, {}))
    trained_on = {run["program"] for run in dataset.meta["runs"]}
    if f"random {program.name.split()[-1]}" in trained_on:
        raise RuntimeError(f"{program.name} is among the training programs: use another seed")
    train, test = dataset.train_test()
    log(f"   {_runs_text(train)} for training, {_runs_text(test)} held out (each run its own "
        f"program); test faults by type: " + ", ".join(
            f"{labels.FAULT_TYPES[c].short} {n}" for c, n in _type_counts(test).items()))

    log(f"3/4 training the per-joint diagnoser on {len(train)} windows")
    diagnoser = catalogue.make_diagnoser(fs=dataset.meta["fs"], channels=dataset.channels)
    diagnoser.set_params(n_jobs=n_jobs, verbose=int(progress))
    diagnoser.fit(np.asarray(train.X), train.y, defect_width=train.defect_width,
                  groups=train.groups, window_start=train.window_start,
                  cycle_s=train.cycle_s)
    verdicts = diagnoser.window_verdicts(test.X)      # the test windows' features, once
    predicted = np.stack([verdict.codes for verdict in verdicts])
    scores = _scores(predicted, np.stack([verdict.width_m for verdict in verdicts]), test)
    log("   held-out runs of other programs, each window alone (accuracies over the joints "
        "that turned enough to be judged): " + _scores_text(scores))
    if scores.get("width_mae_mm") is not None:
        log(f"   defect width: mean absolute error {scores['width_mae_mm']:.3f} mm")
    model_path = out / "model.zip"
    persist.save(diagnoser, model_path, metadata={
        "dataset": str(data_path), "scores": scores, "channels": list(dataset.channels),
        "protocol": dataset.protocol})
    made += _figures(out, predicted, test)

    cycles = HELD_OUT_CYCLES[scale]
    diagnoses, truths, seeds = {}, {}, []
    for name, faults in HELD_OUT_RUNS.items():
        log(f"4/4 diagnosing a new {name} run of {program.name}, never seen in training: "
            f"{faults}, {cycles} window(s) of 10 s")
        scenario = _held_out_scenario(dataset.meta, seed, cycles, faults, program, taken=seeds)
        seeds.append(scenario.seed)
        signals = simulate(scenario)
        diagnoses[name] = diagnose_run(diagnoser, signals.acc, signals.fs, q=signals.q)
        truths[name] = np.asarray(scenario.fault_vector())
        log(diagnoses[name].describe(truth=truths[name]))
    log(f"wrote {model_path} and {len(made)} figures to {out / 'figures'} "
        f"({time.perf_counter() - start:.0f} s)")
    return DemoResult(out, model_path, scores, diagnoses, truths, made)


def _plotted_runs(out: Path, program, scale: str, seed: int, log) -> list:
    """Step 1: a healthy and a faulty run of the new program, simulated and drawn."""
    from ..plant import Scenario, simulate
    from ..plant.signals_io import plot_signals

    log(f"1/4 simulating a healthy and a faulty run of {program.name} (a {program.period:g} s "
        f"cycle at {100 * HELD_OUT_SPEED:g} % speed with {HELD_OUT_PAYLOAD_KG:g} kg, 10 kHz), "
        "a program the diagnoser will not see in training")
    made = []
    for name, faults in (("healthy", "Norm"), ("faulty", HELD_OUT_RUNS["faulty"])):
        signals = simulate(Scenario(motion=program, speed_override=HELD_OUT_SPEED,
                                    payload_kg=HELD_OUT_PAYLOAD_KG,
                                    duration=2.0 if scale == "tiny" else PLOTTED_S, faults=faults,
                                    seed=seed))
        made.append(plot_signals(out / "figures" / f"signals_{name}.png", signals))
    return made


def _runs_text(part) -> str:
    return f"{len(part)} windows of {len(set(part.groups.tolist()))} runs"


def _type_counts(part) -> dict:
    """Faulty runs of each fault type 1-5 among the part's runs."""
    first = np.unique(part.groups, return_index=True)[1]
    codes = part.y[first]
    return {code: int(np.sum(codes == code)) for code in range(1, labels.N_FAULT_TYPES)}


def _scores(predicted, width, test) -> dict:
    """The held-out scores of the codes ``predicted`` and widths ``width`` [m] of ``test``."""
    scores = joint_scores(predicted, test.y)
    # a joint that did not turn enough in its window is not observable by any method: the
    # accuracies are over the observable joints, and their share is given beside them
    named = {"per_joint_accuracy": scores["joint_observed"],
             "exact_match": scores["exact_observed"],
             "false_alarm_rate": scores["false_alarm_rate"],
             "detection_rate": scores["detection_rate"], "type_right": scores["stage2"],
             "not_observable": scores["not_observable"],
             "width_mae_mm": width_error_mm(width, test.defect_width,
                                            (predicted > 0) & (test.y > 0))}
    # undefined (no healthy or no detected faulty joint): None, saved as null
    return {name: finite_or_none(value) for name, value in named.items()}


def _scores_text(scores: dict) -> str:
    """The held-out scores but the width error, ``n/a`` where undefined."""
    return ", ".join(f"{name} {'n/a' if value is None else f'{value:.3f}'}"
                     for name, value in scores.items() if name != "width_mae_mm")


def _held_out_scenario(meta: dict, seed: int, cycles: int, faults: str, program, taken=()):
    """A fresh run of ``program``: same sampling as the dataset, a seed none of its runs (nor
    ``taken``) used."""
    from ..plant import Scenario

    sampling = get_sampling(meta["sampling"])
    used = {run["seed"] for run in meta["runs"]} | set(taken)
    fresh = next(s for s in range(seed + 1, FMU_SEED_PERIOD) if s not in used)
    return Scenario(motion=program, speed_override=HELD_OUT_SPEED,
                    payload_kg=HELD_OUT_PAYLOAD_KG,
                    duration=cycles * sampling.window_s - 1.0 / sampling.simulation_fs,
                    faults=faults,
                    noise_std=0.03, seed=fresh, **sampling.simulation_settings())


def new_program(seed: int, min_revolutions: float = 20.0):
    """The demo's new program: the first random program from a seed of its own (far from the
    datasets' draws) in which every joint turns ``min_revolutions`` motor revolutions in every
    10 s stretch at the demo's speed, so that every joint can be judged."""
    for program_seed in range(PROGRAM_SEEDS - 1 - 1000 * seed, 0, -1):
        program = random_program(program_seed)
        played = program.at_speed(HELD_OUT_SPEED)
        cycles = int(np.ceil(20.0 / played.period)) + 1
        trajectory = played.sample(fs=100.0, cycles=cycles)
        turned = np.cumsum(np.abs(np.diff(trajectory.q, axis=0)), axis=0) \
            * GLUON_6L3.gear_ratio / (2 * np.pi)
        stretch = turned[1000:] - turned[:-1000]      # every 10 s stretch (100 Hz)
        if stretch.min() >= min_revolutions:
            return program
    raise RuntimeError("no random program turns every joint enough")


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
