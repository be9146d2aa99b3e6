"""The paper's two stages in a report: Tables 5 and 9, Figs. 11 and 12, under either protocol."""

from __future__ import annotations

import numpy as np

from .. import catalogue
from . import figures
from .paper_results import TABLE5_LSTM, TABLE9_DCNN
from .report import Report
from .run import ReportRun

MOTIONS = (1, 2)
STAGE1_PRESETS = ("sf", "mf")
STAGE2_PRESETS = ("jf-sf", "jf-mf")


def stage_section(ctx: ReportRun, report: Report, stage: int) -> dict:
    """Table 5 (stage 1, the LSTM) or Table 9 (stage 2, the DCNN) beside the paper's, Figs. 11
    or 12 and a confusion matrix: every model of the stage fitted on each preset and motion.
    Returns the results by (preset, motion) and model."""
    presets, models = ((STAGE1_PRESETS, catalogue.STAGE1_MODELS) if stage == 1
                       else (STAGE2_PRESETS, catalogue.STAGE2_MODELS))
    headline, paper_table = ("LSTM", TABLE5_LSTM) if stage == 1 else ("DCNN", TABLE9_DCNN)
    results = {}
    for preset in presets:
        for motion in MOTIONS:
            name, dataset = ctx.dataset(preset, motion)
            ctx.log(f"stage {stage}: {name}")
            results[preset, motion] = {m: ctx.fit(stage, m, name, dataset) for m in models}
    table_no, fig_no = ("5", "11") if stage == 1 else ("9", "12")
    report.heading(f"Table {table_no} analogue: {headline} precision, recall and F1 per label")
    report.text(f"Ours beside the paper's, on the test split at the paper's sampling: "
                f"precision, recall and F1 per label, then the paper's three.")
    for preset in presets:
        rows = []
        for motion in MOTIONS:
            result = results[preset, motion][headline]
            for k, label in enumerate(result.labels):
                paper = paper_table[preset][motion].get(label)
                rows.append((f"motion {motion}", label, result.precision[k], result.recall[k],
                             result.f1[k], *(paper if paper else ("-",) * 3)))
        report.text(f"**{preset}**")
        report.table(["motion", "label", "precision", "recall", "F1", "paper P", "paper R",
                      "paper F1"], rows)
    for motion in MOTIONS:
        accuracies = {p.upper(): {m: results[p, motion][m].test_accuracy for m in models}
                      for p in presets}
        path = figures.accuracy_bars(
            ctx.out / "figures" / f"fig{fig_no}_stage{stage}_motion{motion}.png", accuracies,
            title=f"Stage {stage}, motion {motion}: test accuracy",
            chance=1.0 / len(results[presets[0], motion][headline].labels))
        report.figure(path, f"Fig. {fig_no} analogue, motion {motion}: stage-{stage} test accuracy")
    report.table(["dataset"] + [f"{m} test acc" for m in models] + [f"{headline} train acc"],
                 [(f"{p} m{mo}", *(results[p, mo][m].test_accuracy for m in models),
                   results[p, mo][headline].train_accuracy) for p in presets for mo in MOTIONS])
    if stage == 1:
        report.text("False alarms: the share of the healthy (Norm) test windows each model "
                    "calls faulty.")
        report.table(["dataset"] + [f"{m} false alarms" for m in models],
                     [(f"{p} m{mo}", *(results[p, mo][m].false_alarm_rate for m in models))
                      for p in presets for mo in MOTIONS])
    first = results[presets[0], 1][headline]
    path = figures.confusion(ctx.out / "figures" / f"confusion_stage{stage}.png", first.confusion,
                             first.labels, title=f"{headline}, {first.dataset}, test split")
    report.figure(path, f"Confusion matrix of the {headline} on {first.dataset}")
    if stage == 2:
        _scalogram_figure(ctx, report, presets[0])
    return results


def _scalogram_figure(ctx: ReportRun, report: Report, preset: str) -> None:
    from ..features import CWTScalogram

    _, dataset = ctx.dataset(preset, 1)
    train, _ = dataset.train_test()
    picks = [int(np.flatnonzero(train.y_label == label)[0]) for label in dataset.labels]
    cwt = CWTScalogram(fs=dataset.meta["fs"], n_scales=64, image_size=(64, 64))
    images = cwt.fit_transform(np.asarray(train.X[picks]))
    duration = dataset.X.shape[1] / dataset.meta["fs"]
    path = figures.scalograms(ctx.out / "figures" / "scalograms.png", images, dataset.labels,
                              duration_s=duration, frequencies=cwt.frequencies_,
                              title=f"DCNN inputs: CWT scalograms of joint 2 ({preset}, motion 1)")
    report.figure(path, "One training scalogram per fault label (what the DCNN sees)")
