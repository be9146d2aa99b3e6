"""The paper's headline nets refitted with further model seeds: how far one fit is one draw.

Under the paper's LSTM settings (500 units, Adam at lr 0.01, 20 epochs) a fit's outcome can turn
on rounding: the same data and seed gave 0.307 and 1.000 on mf, motion 1, with two torch
threads or one. A table of single fits then shows one draw of that lottery; this section
refits each headline net on the same datasets with ``model_seeds - 1`` further seeds (the
initial weights and the batch order change, the data do not) and reports the spread. Under
the paper's protocol a second section refits its LSTM with the paper's settings alone
(without ``catalogue.PAPER_BUDGET_ADDITIONS``' warm-up and second initialisation), so the report
shows what those additions change.
"""

from __future__ import annotations

import time

import numpy as np

from ..catalogue import PAPER_PAIR, PAPER_SETTINGS_ALONE
from .evaluation import rate_cell
from .paper_results import published_accuracy
from .report import Report
from .run import ReportRun

HEADLINES = {1: PAPER_PAIR["locator"], 2: PAPER_PAIR["typer"]}
SEEDS = "seeds"
"""Key of ``stages`` under which the spread keeps its fits: (stage, preset, motion) -> list."""
TABLE_LEVEL = 0.95
"""The level of the paper's Tables 5 and 9 that the spread is held against (mean recall)."""


def seed_spread_section(ctx: ReportRun, report: Report, stages: dict) -> None:
    """Refit the headline nets of ``stages`` (stage -> {(preset, motion): {model: Result}})
    with the seeds after ``ctx.seed`` up to ``ctx.model_seeds`` in all, and write the table."""
    start = time.perf_counter()
    seeds = _seeds(ctx)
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
            stages.setdefault(SEEDS, {})[stage, preset, motion] = results
            recalls = _recalls(results)
            rows.append((f"{preset} m{motion}", headline, _listed(recalls),
                         float(np.median(recalls)), float(recalls.min()), float(recalls.max()),
                         _at_level(recalls), published_accuracy(stage, preset, headline, motion),
                         _most_alarms(results) if stage == 1 else "-"))
    report.table(["dataset", "model", "mean recall per seed", "median", "min", "max",
                  f"seeds ≥ {TABLE_LEVEL:g}", "paper", "most false alarms"], rows)
    report.text("Most false alarms: the highest share of healthy (Norm) test windows called "
                "faulty over the seeds (stage 1 only).")
    ctx.timings[f"{len(seeds) - 1} further seeds of the headline nets"] = (
        time.perf_counter() - start)


def settings_alone_section(ctx: ReportRun, report: Report, stages: dict) -> None:
    """Refit Table 5's LSTM on each of its datasets with the paper's settings alone, once per
    model seed, and write its scores beside those of the paper budget's fits with the same
    seeds (Table 5's, and the spread's where it ran before)."""
    start = time.perf_counter()
    seeds = _seeds(ctx)
    headline = HEADLINES[1]
    report.heading("The paper's LSTM settings alone")
    report.text(
        f"Table 5's LSTM refitted with the paper's settings alone (Table 4: Adam at lr 0.01 "
        f"from the first batch, one initialisation; model seeds {', '.join(map(str, seeds))}), "
        f"beside its fits with the paper budget's additions (here "
        f"{_table5_settings(stages, headline)}; "
        f"`gluondiag.catalogue.PAPER_BUDGET_ADDITIONS`) and the same seeds: Table 5's "
        f"fit, and the spread's above where it ran. Mean recall on the test split; "
        f"fits at the level of the paper's tables (≥ {TABLE_LEVEL:g}); the most false alarms "
        f"over the fits.")
    rows = []
    for (preset, motion), models in stages[1].items():
        name, dataset = ctx.dataset(preset, motion)
        alone = [ctx.fit(1, headline, name, dataset, seed=seed, **PAPER_SETTINGS_ALONE)
                 for seed in seeds]
        added = stages.get(SEEDS, {}).get((1, preset, motion), [models[headline]])
        rows.append((f"{preset} m{motion}", *_fits_cells(alone), *_fits_cells(added),
                     published_accuracy(1, preset, headline, motion)))
    report.table(["dataset", "settings alone: mean recall per seed", f"fits ≥ {TABLE_LEVEL:g}",
                  "most false alarms", "with the additions: mean recall per seed",
                  f"fits ≥ {TABLE_LEVEL:g}", "most false alarms", "paper"], rows)
    ctx.timings["the paper's LSTM settings alone"] = time.perf_counter() - start


def _seeds(ctx) -> list:
    """The model seeds of the run: ``ctx.seed`` and the ``ctx.model_seeds - 1`` after it."""
    return [ctx.seed + k for k in range(ctx.model_seeds)]


def _fits_cells(results: list) -> tuple:
    """(recalls, count at the tables' level, most false alarms) of some stage-1 fits."""
    recalls = _recalls(results)
    return _listed(recalls), _at_level(recalls), _most_alarms(results)


def _recalls(results: list) -> np.ndarray:
    """The mean recall of each fit."""
    return np.array([float(np.mean(r.recall)) for r in results])


def _listed(recalls: np.ndarray) -> str:
    """The recalls as text, in seed order."""
    return ", ".join(f"{r:.3f}" for r in recalls)


def _at_level(recalls: np.ndarray) -> str:
    """How many of the fits reach the tables' level, as "k of n"."""
    return f"{int(np.sum(recalls >= TABLE_LEVEL))} of {len(recalls)}"


def _most_alarms(results: list):
    """The highest false-alarm rate of some stage-1 fits, for a table."""
    return rate_cell(float(np.max([r.false_alarm_rate for r in results])))


def _table5_settings(stages: dict, model: str) -> str:
    """The values Table 5's fit of ``model`` has for what ``PAPER_SETTINGS_ALONE`` sets."""
    params = next(iter(stages[1].values()))[model].estimator.get_params()
    return ", ".join(f"`{key.split('__', 1)[1]}={params[key]}`" for key in PAPER_SETTINGS_ALONE)


def seed_spread_sections(ctx: ReportRun, report: Report, stages: dict) -> list:
    """The spread section as a (title, callable) list for the report's run: empty with one
    seed."""
    if ctx.model_seeds == 1:
        return []
    return [("headline nets over model seeds", lambda: seed_spread_section(ctx, report, stages))]
