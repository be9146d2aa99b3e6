"""Held-out runs of several motion cycles, judged cycle by cycle: the data of detection curves.

:func:`held_out_scenarios` draws runs of every label of Table 3 (or a chosen set) with defect
widths spread over a range (wider than the training range, so that the curve shows where
detection fails) and noise levels, on FMU seeds that no training run used;
:func:`judge_runs` simulates them in parallel and keeps, for each run, only the per-joint
evidence of its consecutive windows (a few numbers per window: memory stays small however
long the runs); :func:`verdicts` then diagnoses each run from its first ``k`` windows, so that
one and six cycles are compared on the same runs.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import joblib
from joblib import Parallel, delayed

from .. import labels
from ..data.generate import fmu_digest
from ..data.presets import SAMPLINGS, fault_type_codes
from ..data.programs import Conditions, program_source
from ..data.scenarios import FMU_SEED_PERIOD, NOISE_STD_RANGE
from ..progress import progress_bar

DETECTION_WIDTHS_M = (0.15e-3, 0.7e-3)
"""Widths of the detection-curve runs: from well below the training range (0.3-0.7 mm)."""


def held_out_scenarios(n_runs_per_label: int, *, motion, cycles: int, seed: int,
                       label_names=labels.ALL_LABELS, width_m=DETECTION_WIDTHS_M,
                       noise_std=NOISE_STD_RANGE, exclude_seeds=(), fs: float = 10_000.0,
                       speed_override=None, payload_kg=None,
                       cycle_s: float = SAMPLINGS["cycle"].window_s, fault_types=None):
    """Scenarios of ``n_runs_per_label`` runs of each label, ``cycles`` windows long.

    Each faulty joint draws its type from ``fault_types`` (names or codes; default JF1-JF5,
    Table 6)
    and its width uniformly from ``width_m``;
    each run its noise level from ``noise_std``, its speed override from ``speed_override``
    (None: full speed), its payload [kg] from ``payload_kg`` (None: none) and, with
    ``motion="random"``, a random program of its own. FMU seeds
    skip ``exclude_seeds`` (e.g. the training dataset's, ``{run["seed"] for run in
    meta["runs"]}``).

    Parameters
    ----------
    motion : int, "random", Motion, Trajectory or path
        The robot program, as for :func:`gluondiag.data.make_dataset`.
    cycles : int
        Windows of ``cycle_s`` [s] each run lasts (default: the ``cycle`` sampling's window,
        one cycle of the paper's motions).

    Returns
    -------
    list of Scenario
    """
    from ..plant import Scenario

    rng = np.random.default_rng(seed)
    types = np.asarray(range(1, labels.N_FAULT_TYPES) if fault_types is None
                       else fault_type_codes(fault_types))
    source = program_source(motion)
    conditions = Conditions(speed_override=speed_override, payload_kg=payload_kg)
    excluded = set(exclude_seeds)
    free = (s for s in range(int(rng.integers(FMU_SEED_PERIOD)), 10 * FMU_SEED_PERIOD)
            if s % FMU_SEED_PERIOD not in excluded)
    scenarios = []
    for label in label_names:
        for _ in range(n_runs_per_label):
            faults = np.where(labels.label_to_mask(label),
                              types[rng.integers(types.size, size=labels.N_JOINTS)], 0)
            widths = np.where(faults > 0, rng.uniform(*width_m, labels.N_JOINTS), 0.0)
            noise = float(rng.uniform(*noise_std))
            program = source.draw(rng)[0]
            scenario = Scenario(
                motion=program, duration=cycles * cycle_s - 1.0 / fs, **conditions.draw(rng),
                faults=tuple(int(f) for f in faults), defect_width=tuple(float(w) for w in widths),
                noise_std=noise, seed=next(free) % FMU_SEED_PERIOD, fs=fs)
            source.check_run(scenario.duration, scenario.speed_override)
            scenarios.append(scenario)
    return scenarios


def judge_runs(model, scenarios, *, n_jobs=None, progress: bool = False, cache=None) -> list:
    """Simulate each scenario and return the model's evidence of its consecutive windows.

    Parameters
    ----------
    model : JointDiagnoser
        Fitted; its windows' length sets the windows (one after the other, no overlap).
    scenarios : sequence of Scenario
    n_jobs : int or None
        Parallel simulations (joblib).
    progress : bool
    cache : path-like or None
        Folder keeping each run's features (``.npy``, named by the scenario, the FMU, the
        windows and the model's fitted front end: about 8 kB a window), so that judging the
        same runs again with a model of the same front end (another detector, other
        thresholds) simulates nothing.

    Returns
    -------
    list of JointEvidence
        One per scenario, one row per window.
    """
    parallel = Parallel(n_jobs=n_jobs, return_as="generator")
    jobs = (delayed(_judge)(model, scenario, cache) for scenario in scenarios)
    return list(progress_bar(parallel(jobs), total=len(scenarios), unit="run", enabled=progress,
                             desc="held-out runs"))


def _judge(model, scenario, cache):
    from ..inference import input_spec

    spec = input_spec(model)
    if cache is None:
        return model.evidence(_windows(scenario, spec))
    described = asdict(replace(scenario, motion=None)) | {
        "motion": program_source(scenario.motion).config}
    key = json.dumps({"scenario": described, "fmu": fmu_digest(), "spec": asdict(spec),
                      "front end": joblib.hash(model.features_)}, sort_keys=True, default=str)
    path = Path(cache) / f"features_{hashlib.sha256(key.encode()).hexdigest()[:24]}.npy"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        with open(partial, "wb") as handle:
            np.save(handle, model.features_.joint_features(_windows(scenario, spec)))
        os.replace(partial, path)
    return model.evidence_of_features(np.load(path))


def _windows(scenario, spec):
    from ..inference import cut_windows
    from ..plant import simulate

    signals = simulate(scenario)
    return cut_windows(signals.acc, signals.fs, spec, stride=spec.n_steps, q=signals.q)


def verdicts(model, evidences, n_windows: int):
    """Codes (n_runs, 6) and widths [m] (n_runs, 6) of each run judged from its first
    ``n_windows`` windows (fewer where a run has fewer)."""
    judged = [model.verdict(evidence[:n_windows]) for evidence in evidences]
    return (np.stack([v.codes for v in judged]), np.stack([v.width_m for v in judged]))


def truths(scenarios):
    """True fault codes (n_runs, 6) and widths [m] (n_runs, 6) of the scenarios."""
    codes = np.stack([s.fault_vector() for s in scenarios])
    return codes, np.where(codes > 0, np.stack([s.widths() for s in scenarios]), 0.0)
