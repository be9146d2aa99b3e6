"""``gluondiag reproduce --protocol paper``: the paper's numbers under its own protocol, then
what leakage and fixed conditions buy.

The sections after the paper's tables: its LSTM with the paper's settings alone
(:mod:`~gluondiag.experiments.seed_spread`), DenseNet-121 (Table 8), the same models under our
protocol, and an ablation that changes one condition at a time, ending in steps under our
split by run from the paper's conditions to ours.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..catalogue import MEMORISER
from ..data import PAPER_CONDITIONS
from ..data.scenarios import DEFECT_WIDTH_RANGE_M
from ..leakage import train_overlap
from . import figures
from .evaluation import rate_cell
from .paper_results import TABLE8_BACKBONES, published_accuracy
from .report import Report
from .run import ReportRun
from .seed_spread import seed_spread_sections, settings_alone_section
from .stages import stage_section

# The datasets and models the comparisons read: one per stage, motion 1 (under ours, mf and
# jf-mf are in the report of `gluondiag reproduce --protocol ours`).
PROBES = {1: ("sf", ("LSTM", "SVM", MEMORISER)), 2: ("jf-sf", ("DCNN", "SVM", MEMORISER))}
# New runs that change one condition of the paper's protocol: (row, conditions, stages).
ABLATION = (
    ("new runs, the same conditions", {}, (1, 2)),
    ("new runs, defect width 0.3 mm", {"defect_width_m": 0.3e-3}, (1, 2)),
    ("new runs, defect width 0.7 mm", {"defect_width_m": 0.7e-3}, (1, 2)),
    ("new runs, noise 0.05 m/s²", {"noise_std": 0.05}, (1, 2)),
    ("new runs, outer-race faults (OFY)", {"fault_type": 3}, (1,)),
)
TINY_ABLATION_ROWS = 2  # tiny only exercises the code
_PAPER_CONDITIONS_BY_RUN = {
    "defect_width_m": (PAPER_CONDITIONS.defect_width_m,) * 2,
    "noise_std": (PAPER_CONDITIONS.noise_std,) * 2,
    "fault_types": (PAPER_CONDITIONS.fault_type,)}
# Our protocol's split by run, from the paper's conditions towards ours one step at a time:
# (row, dataset tag, make_dataset options); the last step, all of ours, is the report's row.
SPLIT_BY_RUN = (
    ("split by run, the paper's conditions", "byrun", _PAPER_CONDITIONS_BY_RUN),
    ("split by run, defect widths varied (0.3-0.7 mm)", "byrun_widths",
     {**_PAPER_CONDITIONS_BY_RUN, "defect_width_m": DEFECT_WIDTH_RANGE_M}),
)
OVERLAP_STRIDES = {"90 % overlap": 0.9}
HEADLINE_BUDGETS = {"tiny": "tiny", "small": "paper", "paper": "paper"}
"""Training budget of the paper's headline nets (its LSTM and DCNN) at each scale: from small
up, the paper's settings (Tables 4 and 7: 500 LSTM units, 20 epochs; DCNN 15 epochs)."""
RECURRENT_STEPS = 100  # steps of the envelope the recurrent nets read, at 10 kHz as at 100 Hz
NEW_RUN_SEED_OFFSET = 1000  # the seed of the new runs, past the dataset's


INTRODUCTION = """
The experiments of Sections 4.1-4.2 of the paper under **the paper's protocol**
(`gluondiag.data.protocols`): per label one long run at fixed conditions (defect width
0.5 mm, inner-race faults, noise 0.02 m/s²), windows of 1000 points at 100 Hz cut with
99 % overlap (stride 10 points), and a random split by window in the paper's proportions
(5:1). Test windows thus share up to 99 % of their samples with training windows of the
same run.

The `Memoriser` (`gluondiag.leakage.SampleMemoriser`) learns nothing but the
training samples themselves; its score is what the overlap alone buys. The sections after
the paper's tables score the same models on new runs, one condition changed at a time, and
under our protocol (split by run, varied widths, types and noise).

From the small scale up the paper's LSTM and DCNN train with its settings (Tables 4 and 7:
500 LSTM units, Adam at lr 0.01, 20 epochs, batches of 50; DCNN Adam at lr 0.001, 15 epochs,
batches of 20); the LSTM reads the envelope of the aliased resonance band (10-45 Hz),
decimated to 100 steps per window, where the paper fed it normalised raw samples (from which
an LSTM did not learn on our plant: 0.21 on a fixed-condition SF task that WPT + SVM solves).
Four things are ours (`gluondiag.catalogue.PAPER_BUDGET_ADDITIONS`): the LSTM's
learning rate rises to 0.01 over its first five epochs (without, half its fits on mf stayed
at chance), and it trains from two initialisations, keeping the one with the lower loss on
its validation split (one fit in five or six was still thrown off at lr 0.01); the DCNN is
a compact DenseNet of three blocks of four layers (the paper's DenseNet121 is Table 8's),
whose BatchNorm statistics are recomputed after training. The section "The paper's LSTM
settings alone" refits the LSTM without its two additions.
"""


def paper_sections(ctx: ReportRun, report: Report, densenet_weights=None) -> list:
    """The report's sections under the paper's protocol: (title, callable) in order."""
    stages = {}
    ctx.budgets.update({model: HEADLINE_BUDGETS[ctx.scale] for model in ("LSTM", "DCNN")})
    return [
        ("stage 1: Table 5, Fig. 11", lambda: stages.update({1: stage_section(ctx, report, 1)})),
        ("stage 2: Table 9, Fig. 12", lambda: stages.update({2: stage_section(ctx, report, 2)})),
        *seed_spread_sections(ctx, report, stages),
        ("the paper's LSTM settings alone", lambda: settings_alone_section(ctx, report, stages)),
        ("Table 8: DenseNet-121", lambda: _densenet_section(ctx, report, densenet_weights)),
        ("our protocol", lambda: stages.update({"ours": _ours_section(ctx, report, stages)})),
        ("what makes the difference", lambda: _ablation_section(ctx, report, stages)),
    ]


def _densenet_section(ctx: ReportRun, report: Report, weights) -> None:
    report.heading("Table 8: DenseNet-121 on jf-sf, motion 1, under the paper's protocol")
    name, dataset = ctx.dataset("jf-sf", 1)
    rows, notes = [], []
    variants = {"DenseNet-121, from scratch": {"dcnn__backbone": "densenet121"}}
    if weights is None:
        notes.append("The ImageNet transfer row needs torchvision and a local weights file "
                     "(`--densenet-weights FILE`); none was given, so it did not run.")
    else:
        variants["DenseNet-121, ImageNet transfer"] = {
            "dcnn__backbone": "densenet121", "dcnn__weights_path": str(weights),
            "cwt__colormap": "viridis"}
    for variant, params in variants.items():
        try:
            result = ctx.fit(2, "DCNN", name, dataset, **params)
        except ImportError as exc:
            notes.append(f"{variant} did not run: {exc}")
            continue
        source = type(result.estimator.steps[-1][1].module_).__name__
        rows.append((f"{variant} ({source})", result.train_accuracy, result.test_accuracy,
                     f"{result.n_parameters:,}", f"{result.fit_seconds:.0f}"))
    paper = TABLE8_BACKBONES["DenseNet121"]
    rows.append(("paper: DenseNet121, ImageNet transfer", paper[0], paper[1], f"{paper[2]:,}",
                 "-"))
    report.table(["model", "train accuracy", "test accuracy", "parameters", "fit [s]"], rows)
    report.text("DenseNet-121 is built by `gluondiag.nets.DenseNet121Module` where torchvision "
                "is not importable (6-12-24-16 blocks, growth 32), by torchvision otherwise. "
                + " ".join(notes))


def _ours_section(ctx: ReportRun, report: Report, stages) -> dict:
    report.heading("The same models under our protocol (split by run, varied conditions)")
    report.text("sf and jf-sf, motion 1, under our protocol (mf and jf-mf are in the report of "
                "`--protocol ours`): many runs per "
                "label, each with its own defect widths (0.3-0.7 mm), fault types and noise "
                "(0.01-0.05 m/s²); test windows come from runs no training window comes from. "
                "Paper: the mean recall of its Table 5 or 9 (the accuracy on its balanced "
                "test sets).")
    rows, results = [], {}
    for stage, (preset, models) in PROBES.items():
        name, dataset = ctx.dataset(preset, 1, protocol="ours")
        for model in models:
            paper = stages[stage][preset, 1][model]
            result = results[preset, model] = ctx.fit(stage, model, name, dataset)
            rows.append((preset, model, paper.test_accuracy, result.test_accuracy,
                         published_accuracy(stage, preset, model),
                         rate_cell(paper.false_alarm_rate), rate_cell(result.false_alarm_rate)))
    report.table(["dataset (motion 1)", "model", "paper protocol", "our protocol",
                  "paper (published)", "false alarms, paper protocol",
                  "false alarms, our protocol"], rows)
    report.text("Accuracy on the test split; false alarms: the share of its healthy (Norm) "
                "windows called faulty (stage 1 only: stage 2 has no healthy class).")
    return results


def _ablation_section(ctx: ReportRun, report: Report, stages) -> None:
    report.heading("What makes the difference: one condition at a time")
    report.text("The models trained under the paper's protocol (motion 1), scored on test "
                "windows that differ from its own in one respect each: new runs (no shared "
                "samples) at the same conditions, then with one condition changed; then "
                "models trained and tested at 10 kHz (1 s windows) or with less overlap "
                "under the paper's protocol; then models trained and tested under our split "
                "by run (many runs per label, test runs apart from training runs), first at "
                "the paper's fixed conditions, then with only the defect widths varied; "
                "last, our protocol (widths, noise and fault types varied). Overlap: the "
                "mean share of a test window's samples that a training window of its run "
                "holds.")
    for stage, (preset, models) in PROBES.items():
        # (row, overlap, (accuracy, false-alarm rate) per model, on the overlap figure?)
        rows = [("paper protocol (its test split)", _mean_overlap(ctx.dataset(preset, 1)[1]),
                 [_scores(stages[stage][preset, 1][m]) for m in models], True)]
        ablation = [a for a in ABLATION if stage in a[2]]
        for row, changes, _ in ablation[:TINY_ABLATION_ROWS if ctx.scale == "tiny" else None]:
            _, new = ctx.dataset(preset, 1, tag=_tag(changes),
                                 seed=ctx.seed + NEW_RUN_SEED_OFFSET,
                                 conditions=replace(PAPER_CONDITIONS, **changes))
            _, test = new.train_test()
            X = np.asarray(test.X)
            rows.append((row, 0.0, [stages[stage][preset, 1][m].scores_on(X, test.y_label)
                                    for m in models], not changes))
        for row, overlap in OVERLAP_STRIDES.items():
            name, dataset = ctx.dataset(preset, 1, tag=f"overlap{round(100 * overlap)}",
                                        conditions=replace(PAPER_CONDITIONS, overlap=overlap))
            rows.append((f"paper protocol, {row}", _mean_overlap(dataset),
                         [_scores(ctx.fit(stage, m, name, dataset)) for m in models], True))
        name, dataset = ctx.dataset(preset, 1, sampling="physical")
        rows.append(("paper protocol at 10 kHz (1 s windows)", _mean_overlap(dataset),
                     [_scores(ctx.fit(stage, m, name, dataset, **_steps(m, dataset)))
                      for m in models], False))
        for row, tag, options in SPLIT_BY_RUN:
            name, dataset = ctx.dataset(preset, 1, protocol="ours", tag=tag, **options)
            rows.append((row, _mean_overlap(dataset),
                         [_scores(ctx.fit(stage, m, name, dataset)) for m in models], False))
        rows.append(("our protocol (split by run, varied conditions)", 0.0,
                     [_scores(stages["ours"][preset, m]) for m in models], False))
        report.text(f"**Stage {stage}: {preset}, motion 1**")
        header = ["test windows", "overlap"] + [f"{m} accuracy" for m in models]
        if stage == 1:
            header += [f"{m} false alarms" for m in models]
        report.table(header, [(row, overlap, *_ablation_cells(scores, stage))
                              for row, overlap, scores, _ in rows])
        _overlap_figure(ctx, report, stage, preset, models, rows)


def _overlap_figure(ctx: ReportRun, report: Report, stage: int, preset: str, models,
                    rows) -> None:
    """Accuracy against the train-test overlap, over the rows at the paper's conditions."""
    points = sorted((overlap, scores) for _, overlap, scores, same in rows if same)
    path = figures.curves(
        ctx.out / "figures" / f"overlap_stage{stage}.png", [overlap for overlap, _ in points],
        {m: [scores[k][0] for _, scores in points] for k, m in enumerate(models)},
        xlabel="overlap: mean share of a test window's samples in a training window",
        ylabel="test accuracy", title=f"Stage {stage} ({preset}, motion 1), paper's conditions")
    report.figure(path, f"Stage {stage}: accuracy against the overlap between test and "
                        "training windows (new runs, 90 % and 99 % overlap)")


def _scores(result) -> tuple[float, float]:
    """(accuracy, false-alarm rate) of a fitted model on its test split."""
    return result.test_accuracy, result.false_alarm_rate


def _ablation_cells(scores: list, stage: int) -> list:
    """The accuracy per model, then (stage 1) the false-alarm rate per model, from one
    (accuracy, false-alarm rate) pair per model."""
    return [a for a, _ in scores] + ([rate_cell(f) for _, f in scores] if stage == 1 else [])


def _steps(model: str, dataset) -> dict:
    """Parameters that let the LSTM read ``RECURRENT_STEPS`` envelope steps of a window."""
    if model != "LSTM":
        return {}
    return {"envelope__decimate": max(1, dataset.X.shape[1] // RECURRENT_STEPS)}


def _tag(changes: dict) -> str:
    """A dataset-name suffix for new runs with ``changes`` to the paper's conditions."""
    return "new" + "".join(f"_{key}{value:g}" for key, value in changes.items())


def _mean_overlap(dataset) -> float:
    overlap = train_overlap(dataset)
    return float(np.nanmean(overlap)) if np.isfinite(overlap).any() else 0.0
