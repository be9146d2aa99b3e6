"""The per-joint diagnoser on robot programs it never saw: what issue 27's "Done when" measures.

Run by hand (the training dataset and the held-out runs' windows are kept in --out and
reused; with ``--runs 30 --curve-runs 12``, 40 min on 2 cores and 47 GB of held-out windows,
29 MB per run):

    python benchmarks/bench_programs.py --out bench-programs -j 2 --runs 30 --curve-runs 12
    python benchmarks/bench_programs.py --out bench-ball --fault-types IF,OFZ,OFY,IF+OF,OF+OF,BF

(``--fault-types``: the types drawn for the faulty joints in training and held-out runs; Table
6's by default, ``BF`` adds the plant's ball defect.)

1. Training data: preset ``all`` (Norm, SF1-SF6, MF1-MF6), a new random program per run
   (``motion="random"``), ``cycle`` sampling (10 s windows at 10 kHz with the joint angles),
   scale ``small``, windows 5 s apart (so that a run's windows 10 s or more apart share no
   samples and measure the correlation of its cycles), widths 0.3-0.7 mm, noise 0.01-0.05
   m/s², fault types drawn per faulty joint, speed override 30-100 %, payload from none to
   the rated 0.5 kg.
2. Fit time of :class:`~gluondiag.pipeline.JointDiagnoser` (``-j`` workers) and the latency of
   one 10 s window (one core).
3. Held-out runs of six windows (one minute) of every label on programs no training run used:
   new random programs, motion 1 and motion 2, each at speed overrides of 30-100 %, payloads
   of 0-0.5 kg and the same width and noise ranges; judged from the first window (one cycle)
   and from all six.
   Scores over the observable slots (a joint that did not turn 5 motor revolutions in the
   window is "not observable" by any method; the share is reported), false alarms per joint,
   the type on the detected faults, and the coverage of the 90 % width interval on single- and
   multi-joint runs.
4. Detection curves: six-window runs of widths 0.15-0.7 mm on the three program sources, a90
   per joint and fault type from six windows (the observable faulty joints).
5. The per-motion model beside it: the same diagnoser trained on motion 1 alone (``all``,
   ``cycle``, ``small``, full speed, the dataset of ``bench_diagnosis.py``), on the same
   held-out runs, and both on that dataset's own test split (motion 1 at full speed without a
   payload, one window each: the conditions the motion-1 model was made for).

The results are printed and written to ``--out/results.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
from bench_diagnosis import latency_ms

from gluondiag import labels
from gluondiag.data import make_dataset
from gluondiag.data.presets import fault_type_codes
from gluondiag.data.programs import PAYLOAD_RANGE_KG, SPEED_OVERRIDE_RANGE
from gluondiag.experiments import held_out
from gluondiag.metrics import detection_curves, interval_scores, width_error_mm
from gluondiag.pipeline import JointDiagnoser
from gluondiag.pipeline._joint_verdict import _beside_faulty

SCORES = ("joint_observed", "exact_observed", "false_alarm_rate", "detection_rate", "stage2",
          "not_observable", "exact_match")
SOURCES = {"random programs": "random", "motion 1": 1, "motion 2": 2}
TRAIN_STRIDE = 50_000  # 5 s: windows two strides apart share no samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("bench-programs"))
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--scale", default="small")
    parser.add_argument("--runs", type=int, default=6,
                        help="held-out six-window runs per label and program source")
    parser.add_argument("--curve-runs", type=int, default=4,
                        help="detection-curve runs per label and program source")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fault-types", type=lambda text: text.split(","), default=None,
                        help="types drawn for faulty joints, e.g. IF,OFZ,OFY,IF+OF,OF+OF,BF "
                        "(default: Table 6's)")
    args = parser.parse_args()
    types = None if args.fault_types is None else fault_type_codes(args.fault_types)
    results = {"machine": f"{os.cpu_count()} cores", "scale": args.scale, "fault_types": types}

    start = time.perf_counter()
    train_data = make_dataset("all", out=args.out / "all_random_cycle", motion="random",
                              scale=args.scale, sampling="cycle", seed=args.seed + 11,
                              stride=TRAIN_STRIDE, speed_override=SPEED_OVERRIDE_RANGE,
                              payload_kg=PAYLOAD_RANGE_KG, fault_types=types, n_jobs=args.jobs)
    motion_data = make_dataset("all", out=args.out / "all_m1_cycle", motion=1, scale=args.scale,
                               sampling="cycle", seed=args.seed + 1, fault_types=types,
                               n_jobs=args.jobs)
    results["datasets_s"] = time.perf_counter() - start
    models = {"programs": fit(train_data, args.jobs, results, "programs"),
              "motion 1": fit(motion_data, args.jobs, results, "motion 1")}
    models["programs"].features_.set_params(n_jobs=None)   # one core
    results["latency_ms"] = latency_ms(models["programs"], train_data)
    print(f"predict one 10 s window, one core: {results['latency_ms']:.1f} ms (median of 20)",
          flush=True)

    _, motion_test = motion_data.train_test()
    results["motion 1 test split"] = {}
    for model_name, model in models.items():
        codes = model.predict(motion_test.X)
        scores = interval_scores(codes, motion_test.y, motion_test.groups, names=SCORES)
        results["motion 1 test split"][f"{model_name} model"] = scores
        print(f"{model_name} model on the motion-1 test split (full speed, no payload, "
              f"{np.unique(motion_test.groups).size} runs, one window each): "
              + ", ".join(f"{key} {scores[key]['value']:.3f}" for key in SCORES), flush=True)

    used = {run["seed"] for data in (train_data, motion_data) for run in data.meta["runs"]}
    for name, widths, n_runs in (("held_out", (0.3e-3, 0.7e-3), args.runs),
                                 ("curves", (0.15e-3, 0.7e-3), args.curve_runs)):
        results[name] = {}
        for k, (source, motion) in enumerate(SOURCES.items()):
            scenarios = held_out.held_out_scenarios(
                n_runs, motion=motion, cycles=6, seed=args.seed + 100 + 10 * k + len(name),
                width_m=widths, exclude_seeds=used, speed_override=SPEED_OVERRIDE_RANGE,
                payload_kg=PAYLOAD_RANGE_KG, fault_types=types)
            used |= {s.seed for s in scenarios}
            for model_name, model in models.items():
                started = time.perf_counter()
                evidences = held_out.judge_runs(model, scenarios, n_jobs=args.jobs,
                                                progress=True, cache=args.out / "held_out_runs")
                entry = judge(model, evidences, scenarios, curves=name == "curves")
                entry["judge_s"] = time.perf_counter() - started
                results[name][f"{model_name} model on {source}"] = entry
                report(name, model_name, source, entry)
    (args.out / "results.json").write_text(json.dumps(results, indent=1, default=float) + "\n")
    print(f"wrote {args.out / 'results.json'}")


def fit(dataset, jobs: int, results: dict, name: str) -> JointDiagnoser:
    train, _ = dataset.train_test()
    start = time.perf_counter()
    model = JointDiagnoser(fs=dataset.meta["fs"], channels=dataset.channels, n_jobs=jobs).fit(
        train.X, train.y, defect_width=train.defect_width, groups=train.groups,
        window_start=train.window_start, cycle_s=train.cycle_s)
    seconds = time.perf_counter() - start
    results.setdefault("fit", {})[name] = {
        "seconds": seconds, "windows": len(train), "runs": int(np.unique(train.groups).size),
        "cycle_correlation": model.cycle_correlation_,
        "cycle_correlation_slots": model.cycle_correlation_slots_,
        "thresholds_1_2_6": model.thresholds_[[0, 1, 5]].tolist(),
        "width_halfwidth_mm": (1e3 * model.width_halfwidth_m_).tolist()}
    print(f"fit the {name} model: {len(train)} windows of {np.unique(train.groups).size} runs "
          f"in {seconds:.1f} s ({jobs} workers); cycle correlation "
          f"{model.cycle_correlation_:.3f} from {model.cycle_correlation_slots_} slots",
          flush=True)
    return model


def judge(model, evidences, scenarios, *, curves: bool) -> dict:
    """One-window and six-window scores of the held-out runs (or their detection curves)."""
    truth, width = held_out.truths(scenarios)
    runs = np.arange(len(truth))
    multi = np.repeat(((truth > 0).sum(axis=1) > 1)[:, None], labels.N_JOINTS, axis=1)
    entry = {"runs": len(scenarios)}
    for n_windows in ((6,) if curves else (1, 6)):
        judged = [model.verdict(evidence[:n_windows]) for evidence in evidences]
        codes = np.stack([v.codes for v in judged])
        if curves:
            observed = codes != labels.NOT_OBSERVABLE
            found = detection_curves(np.where(observed, codes, 0), np.where(observed, truth, 0),
                                     width, runs)
            entry["a90_mm"] = {key: curve.a90_text() for key, curve in found.items()}
            entry["not_observable_faulty"] = float(np.mean(~observed[truth > 0]))
            continue
        scores = interval_scores(codes, truth, runs, names=SCORES)
        interval = np.stack([v.width_interval_m for v in judged])
        detected = (codes > 0) & (truth > 0)
        inside = (width >= interval[..., 0]) & (width <= interval[..., 1])
        estimate = np.stack([v.width_m for v in judged])
        scores["width_coverage"] = {part: coverage(inside, detected & mask)
                                    for part, mask in (("single", ~multi), ("multi", multi))}
        scores["width_mae_mm"] = width_error_mm(estimate, width, detected)
        healthy = truth == 0
        scores["false_alarms_per_joint"] = [float(np.mean(codes[healthy[:, j], j] > 0))
                                            for j in range(labels.N_JOINTS)]
        scores["false_alarms_where"] = false_alarms_where(codes, truth, model.neighbours_)
        scores["type_right_by_fault"] = {
            labels.code_name(code): float(np.mean(codes[detected & (truth == code)] == code))
            for code in np.unique(truth[detected])}
        observed = codes != labels.NOT_OBSERVABLE
        scores["detected_by_fault"] = {
            labels.code_name(code): float(np.mean(codes[observed & (truth == code)] > 0))
            for code in np.unique(truth[observed & (truth > 0)])}
        entry[f"{n_windows}_windows"] = scores
    return entry


def false_alarms_where(codes, truth, neighbours) -> dict:
    """False alarms (flagged, observable slots) among the healthy joints beside a faulty
    one, the other healthy joints of faulty runs, and the joints of all-healthy runs."""
    healthy = (truth == 0) & (codes != labels.NOT_OBSERVABLE)
    beside = _beside_faulty(truth > 0, neighbours)
    all_healthy = ~(truth > 0).any(axis=1, keepdims=True)
    parts = {"beside a faulty joint": beside, "elsewhere in faulty runs": ~beside & ~all_healthy,
             "all-healthy runs": np.broadcast_to(all_healthy, truth.shape)}
    return {name: {"flagged": int(np.sum((codes > 0) & healthy & part)),
                   "slots": int(np.sum(healthy & part))} for name, part in parts.items()}


def coverage(inside, counted, resamples: int = 500) -> dict:
    """Share of the counted (run, joint) slots whose width lies inside its interval, with its
    5-95 % range over the runs (rows) resampled with replacement, and the number of slots."""
    if not counted.any():
        return {"value": float("nan"), "n": 0, "interval": [float("nan")] * 2}
    rng = np.random.default_rng(0)
    draws = [inside[rows][counted[rows]].mean()
             for rows in rng.integers(len(inside), size=(resamples, len(inside)))
             if counted[rows].any()]
    return {"value": float(inside[counted].mean()), "n": int(counted.sum()),
            "interval": np.quantile(draws, [0.05, 0.95]).tolist()}


def report(name: str, model_name: str, source: str, entry: dict) -> None:
    if name == "curves":
        print(f"a90 from six windows, {model_name} model on {source} ({entry['runs']} runs, "
              f"{entry['not_observable_faulty']:.3f} of the faulty joints not observable): "
              + ", ".join(f"{k} {v}" for k, v in entry["a90_mm"].items()), flush=True)
        return
    for n_windows in (1, 6):
        scores = entry[f"{n_windows}_windows"]
        values = ", ".join(f"{key} {scores[key]['value']:.3f} [{scores[key]['interval'][0]:.3f}, "
                           f"{scores[key]['interval'][1]:.3f}]" for key in SCORES)
        covered = ", ".join(
            f"{part} {c['value']:.3f} [{c['interval'][0]:.3f}, {c['interval'][1]:.3f}] of "
            f"{c['n']}" for part, c in scores["width_coverage"].items())
        print(f"{model_name} model on {source}, {n_windows} window(s) ({entry['runs']} runs): "
              f"{values}; width coverage {covered}, MAE {scores['width_mae_mm']:.3f} mm; "
              f"false alarms per "
              f"joint {np.round(scores['false_alarms_per_joint'], 3).tolist()}; "
              + ", ".join(f"{where} {c['flagged']}/{c['slots']}"
                          for where, c in scores["false_alarms_where"].items()) + "; "
              + "; ".join(f"{key.replace('_', ' ')} "
                          f"{({k: round(v, 3) for k, v in scores[key].items()})}"
                          for key in ("detected_by_fault", "type_right_by_fault")), flush=True)


if __name__ == "__main__":
    main()
