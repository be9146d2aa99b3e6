"""The paper's headline nets refitted with further model seeds: how far one fit is one draw.

Under the paper's LSTM settings (500 units, Adam at lr 0.01, 20 epochs) a fit's outcome can turn
on rounding: the same data and seed gave 0.307 and 1.000 on mf, motion 1, with two torch
threads or one. A table of single fits then shows one draw of that lottery; this section
refits each headline net on the same datasets with ``model_seeds - 1`` further seeds (the
initial weights and the batch order change, the data do not) and reports the spread.
"""

from __future__ import annotations

import time

import numpy as np

from .evaluation import rate_cell
from .paper_results import published_accuracy
from .zoo import PAPER_PAIR

HEADLINES = {1: PAPER_PAIR["locator"], 2: PAPER_PAIR["typer"]}
TABLE_LEVEL = 0.95
"""The level of the paper's Tables 5 and 9 that the spread is held against (mean recall)."""


def seed_spread_section(ctx, report, stages: dict) -> None:
    """Refit the headline nets of ``stages`` (stage -> {(preset, motion): {model: Result}})
    with the seeds after ``ctx.seed`` up to ``ctx.model_seeds`` in all, and write the table."""
    start = time.perf_counter()
    seeds = [ctx.seed + k for k in range(ctx.model_seeds)]
    report.heading("The headline nets over model seeds")
    report.text(
        f"Each of the paper's headline nets refitted on the same datasets with model seeds "
        f"{', '.join(map(str, seeds))} (the first is the fit of the tables above): the initial "
        f"weights and the order of the batches change, the data do not. Mean recall on the "
        f"test split (the accuracy on its balanced test sets), per seed and over the seeds, "
        f"beside the paper's and the number of seeds at the level of its tables "
        f"(≥ {TABLE_LEVEL:g}). A single fit is one draw of this spread.")
    rows = []
    for stage, headline in HEADLINES.items():
        for (preset, motion), models in stages[stage].items():
            name, dataset = ctx.dataset(preset, motion)
            results = [models[headline]] + [ctx.fit(stage, headline, name, dataset, seed=seed)
                                            for seed in seeds[1:]]
            recalls = np.array([float(np.mean(r.recall)) for r in results])
            alarms = [r.false_alarm_rate for r in results]
            rows.append((f"{preset} m{motion}", headline,
                         ", ".join(f"{r:.3f}" for r in recalls), float(np.median(recalls)),
                         float(recalls.min()), float(recalls.max()),
                         f"{int(np.sum(recalls >= TABLE_LEVEL))} of {len(recalls)}",
                         published_accuracy(stage, preset, headline, motion),
                         rate_cell(float(np.max(alarms))) if stage == 1 else "-"))
    report.table(["dataset", "model", "mean recall per seed", "median", "min", "max",
                  f"seeds ≥ {TABLE_LEVEL:g}", "paper", "most false alarms"], rows)
    report.text("Most false alarms: the highest share of healthy (Norm) test windows called "
                "faulty over the seeds (stage 1 only).")
    ctx.timings[f"{len(seeds) - 1} further seeds of the headline nets"] = (
        time.perf_counter() - start)


def seed_spread_sections(ctx, report, stages: dict) -> list:
    """The section as a (title, callable) list for the report's run: empty with one seed."""
    if ctx.model_seeds == 1:
        return []
    return [("headline nets over model seeds", lambda: seed_spread_section(ctx, report, stages))]
