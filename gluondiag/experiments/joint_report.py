"""The report's per-joint diagnosis section: order tracking, false alarms and detection curves.

Beyond the paper: :class:`~gluondiag.pipeline.JointDiagnoser` on whole-cycle 10 kHz windows
with the joint angles (preset ``all``: Norm, SF1-SF6 and MF1-MF6), scored on held-out runs with
the false-alarm rate beside the accuracy and intervals over runs, from one cycle and from six
(fresh runs of six cycles), across motions, with the probability of detection against defect
width per joint and fault type; and trained on random programs (a new one per run, at varied
speed overrides and payloads), tested on held-out programs and on motions 1 and 2 beside the
per-motion models.
"""

from __future__ import annotations

import time

import numpy as np

from .. import labels
from ..data.programs import PAYLOAD_RANGE_KG, SPEED_OVERRIDE_RANGE
from . import figures
from ..metrics import JOINT_SCORES, detection_curves, interval_scores
from .evaluation import score_diagnoser
from .held_out import held_out_scenarios, judge_runs, truths, verdicts
from .report import Report
from .run import ReportRun

SIX_CYCLE_RUNS = {"tiny": 1, "small": 4, "paper": 10}
"""Fresh six-cycle runs per label and width range."""
CYCLES = {"tiny": 2, "small": 6, "paper": 6}
HELD_OUT_LABELS = {"tiny": ("Norm", "SF2", "MF4")}
"""Labels of the fresh runs where not all of Table 3 (``tiny`` only exercises the code)."""
SCORE_NAMES = {"joint": "per-joint", "exact_match": "exact match",
               "false_alarm_rate": "false alarms", "detection_rate": "detected",
               "stage2": "type right"}
WIDTH_SETS_M = {"scores": (0.3e-3, 0.7e-3), "curves": (0.15e-3, 0.5e-3)}
PROGRAM_SCORES = ("joint_observed", "exact_observed", "false_alarm_rate", "detection_rate",
                  "stage2", "not_observable")
PROGRAM_SCORE_NAMES = {"joint_observed": "per-joint", "exact_observed": "exact match",
                       "false_alarm_rate": "false alarms", "detection_rate": "detected",
                       "stage2": "type right", "not_observable": "not observable"}
PROGRAM_STRIDE = 50_000  # 5 s: a run's windows 10 s apart share no samples


def joint_diagnosis_section(ctx: ReportRun, report: Report) -> None:
    """Train and score the per-joint diagnoser; write its tables and figures into ``report``."""
    from ..pipeline import JointDiagnoser

    report.heading("Beyond the paper: the per-joint diagnoser (computed order tracking)")
    report.text("Windows of one whole 10 s motion cycle at 10 kHz with the joint angles (what "
                "the encoders give), preset `all` (Norm, SF1-SF6, MF1-MF6), defect widths "
                "0.3-0.7 mm, noise 0.01-0.05 m/s², a fault type drawn per faulty joint. "
                "`JointDiagnoser` at 1 % false alarms: each joint's resonance-band envelope "
                "resampled in its motor-shaft angle and read at the bearing orders, then "
                "detection, fault type and width per joint. Every score is on held-out runs, "
                "with its 5-95 % range over resampled runs.")
    models, datasets = {}, {}
    for motion in (1, 2):
        name, dataset = ctx.dataset("all", motion, sampling="cycle")
        train, _ = dataset.train_test()
        start = time.perf_counter()
        models[motion] = JointDiagnoser(fs=dataset.meta["fs"], channels=dataset.channels,
                                        n_jobs=ctx.n_jobs).fit(
            train.X, train.y, defect_width=train.defect_width, groups=train.groups)
        ctx.timings[f"fit per-joint diagnoser on {name}"] = time.perf_counter() - start
        datasets[motion] = dataset
    rows = []
    for trained, tested in ((1, 1), (2, 2), (1, 2)):
        _, test = datasets[tested].train_test()
        scores = score_diagnoser(models[trained], test)
        ctx.log(f"  per-joint diagnoser, motion {trained} -> {tested}: exact match "
                f"{scores['exact_match']['value']:.3f}, false alarms "
                f"{scores['false_alarm_rate']['value']:.3f}")
        rows.append((f"motion {trained} → {tested}", len(set(test.groups.tolist())),
                     *(_cell(scores[key]) for key in JOINT_SCORES),
                     f"{scores['width_mae_mm']:.3f}"))
    report.text("**One cycle**: each test run's window judged alone (trained on motion 1 and "
                "tested on motion 2 beside trained and tested on motion 2).")
    report.table(["train → test", "test runs", *SCORE_NAMES.values(), "width MAE [mm]"], rows)
    for path, caption in _six_cycle_part(ctx, report, models[1], datasets[1]):
        report.figure(path, caption)
    _programs_part(ctx, report, models, datasets)


def _programs_part(ctx: ReportRun, report: Report, models, datasets) -> None:
    """Trained on random programs, tested on held-out programs and on motions 1 and 2, beside
    the per-motion models (each test window alone; scores over the observable joints)."""
    from ..pipeline import JointDiagnoser

    name, programs = ctx.dataset("all", "random", sampling="cycle", stride=PROGRAM_STRIDE,
                                 speed_override=SPEED_OVERRIDE_RANGE,
                                 payload_kg=PAYLOAD_RANGE_KG)
    train, _ = programs.train_test()
    start = time.perf_counter()
    models["programs"] = JointDiagnoser(fs=programs.meta["fs"], channels=programs.channels,
                                        n_jobs=ctx.n_jobs).fit(
        train.X, train.y, defect_width=train.defect_width, groups=train.groups,
        window_start=train.window_start, cycle_s=train.cycle_s)
    ctx.timings[f"fit per-joint diagnoser on {name}"] = time.perf_counter() - start
    datasets["programs"] = programs
    rows = []
    for trained, tested in (("programs", "programs"), ("programs", 1), ("programs", 2),
                            (1, 1), (2, 2), (1, "programs"), (1, 2)):
        _, test = datasets[tested].train_test()
        scores = interval_scores(models[trained].predict(test.X), test.y, test.groups,
                                 names=PROGRAM_SCORES)
        rows.append((f"{_source(trained)} → {_source(tested)}", len(set(test.groups.tolist())),
                     *(_cell(scores[key]) for key in PROGRAM_SCORES)))
    report.text(f"**Any robot program**: trained on random programs (a new one per run, at "
                f"{100 * SPEED_OVERRIDE_RANGE[0]:g}-{100 * SPEED_OVERRIDE_RANGE[1]:g} % speed "
                f"with {PAYLOAD_RANGE_KG[0]:g}-{PAYLOAD_RANGE_KG[1]:g} kg), tested on the "
                "held-out runs of other random programs and on motions 1 and 2 (never trained "
                "on), beside the per-motion models; each test window alone, the accuracies over "
                "the joints that turned enough to be judged, their share beside them.")
    report.table(["train → test", "test runs", *PROGRAM_SCORE_NAMES.values()], rows)


def _source(key) -> str:
    return "random programs" if key == "programs" else f"motion {key}"


def _six_cycle_part(ctx: ReportRun, report: Report, model, dataset) -> list:
    """Fresh runs of several cycles: scores from one cycle and from all, detection curves."""
    cycles = CYCLES[ctx.scale]
    used = {run["seed"] for run in dataset.meta["runs"]}
    made, rows, a90_rows = [], [], []
    for kind, widths in WIDTH_SETS_M.items():
        scenarios = held_out_scenarios(
            SIX_CYCLE_RUNS[ctx.scale], motion=1, cycles=cycles, seed=ctx.seed + len(kind),
            width_m=widths, exclude_seeds=used,
            label_names=HELD_OUT_LABELS.get(ctx.scale, labels.ALL_LABELS))
        used |= {s.seed for s in scenarios}
        start = time.perf_counter()
        evidences = judge_runs(model, scenarios, n_jobs=ctx.n_jobs, progress=ctx.progress)
        ctx.timings[f"{len(scenarios)} held-out runs of {cycles} cycles ({kind})"] = \
            time.perf_counter() - start
        truth, true_width = truths(scenarios)
        curves = {}
        for n in (1, cycles):
            codes, width = verdicts(model, evidences, n)
            if kind == "scores":
                scores = interval_scores(codes, truth, np.arange(len(truth)))
                found = (codes > 0) & (truth > 0)
                mae = 1e3 * np.abs(width[found] - true_width[found]).mean() if found.any() \
                    else float("nan")
                rows.append((f"{n} cycle(s)", len(scenarios),
                             *(_cell(scores[key]) for key in JOINT_SCORES), f"{mae:.3f}"))
            else:
                curves[n] = detection_curves(codes, truth, true_width, np.arange(len(truth)))
        if kind == "curves":
            for name in curves[1]:
                a90_rows.append((name, curves[1][name].n_faults, curves[1][name].a90_text(),
                                 curves[cycles][name].a90_text()))
            for n, by_name in curves.items():
                made.append((figures.pod_curves(
                    ctx.out / "figures" / f"detection_{n}_cycles.png",
                    {name: by_name[name] for name in ("all", *(f"joint {j}" for j in
                                                              range(1, 7)))},
                    title=f"Detection against defect width, motion 1, {n} cycle(s)"),
                    f"Probability of detection against defect width from {n} cycle(s) "
                    f"(fresh runs of {1e3 * widths[0]:g}-{1e3 * widths[1]:g} mm)"))
    report.text(f"**{cycles} cycles**: fresh runs of {cycles} cycles (widths 0.3-0.7 mm, motion "
                f"1, {SIX_CYCLE_RUNS[ctx.scale]} per label) judged from their first cycle and "
                f"from all {cycles}: the evidence of consecutive cycles at the same false-alarm "
                f"rate.")
    report.table(["evidence", "runs", *SCORE_NAMES.values(), "width MAE [mm]"], rows)
    report.text("**Detection curves**: fresh runs of widths 0.15-0.5 mm; a90 is the width found "
                "90 % of the time (logistic hit/miss fit in log width, 5-95 % over resampled "
                "runs; `<` where every width tested was found).")
    report.table(["faults", "faulty joints", "a90 [mm], 1 cycle", f"a90 [mm], {cycles} cycles"],
                 a90_rows)
    return made


def _cell(score: dict) -> str:
    """A score and its range, ``n/a`` where it is undefined (e.g. no fault was detected)."""
    if not np.isfinite(score["value"]):
        return "n/a"
    low, high = score["interval"]
    return f"{score['value']:.3f} [{low:.3f}, {high:.3f}]"
