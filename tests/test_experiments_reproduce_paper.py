"""``gluondiag reproduce`` under the paper's protocol at tiny scale (its own file, so that the
test run can put it beside the other reproduce test; both sort early, so they start early)."""

from __future__ import annotations

import numpy as np
import pytest

from gluondiag.data import PAPER_CONDITIONS, load as load_dataset
from gluondiag.experiments.reproduce import reproduce
from gluondiag.experiments.run import ReportRun
from report_helpers import (assert_cells_finite_and_in_range, assert_seed_spread_rows,
                            assert_settings_alone_rows)

PAPER_PROTOCOL_SECTIONS = (
    "protocol paper", "Table 5 analogue", "Table 9 analogue", "DenseNet-121, from scratch "
    "(DenseNet121Module)", "The same models under our protocol", "one condition at a time",
    "new runs, the same conditions", "paper protocol at 10 kHz", "Memoriser",
    "windows and runs per label and split", "accuracy against the overlap",
    "The paper's LSTM settings alone",
)


def test_reproduce_under_the_paper_protocol_at_tiny_scale(tmp_path):
    path = reproduce(tmp_path / "paper", "tiny", protocol="paper", n_jobs=2, progress=False,
                     log=lambda line: None, model_seeds=3)
    text = path.read_text()
    for section in PAPER_PROTOCOL_SECTIONS:
        assert section in text, section
    assert assert_cells_finite_and_in_range(text) >= 15
    lines = text.splitlines()
    rows = assert_seed_spread_rows(lines, 3)
    recall_column = lines[lines.index("**sf**") + 2].split("|").index(" recall ")
    seed0 = np.mean([float(line.split("|")[recall_column]) for line in lines
                     if line.startswith("| motion 1 |")][:7])  # Table 5, sf, motion 1
    assert float(rows[0][2].split(",")[0]) == pytest.approx(seed0, abs=1e-3)
    alone = assert_settings_alone_rows(lines, 3)
    assert [row[4] for row in alone] == [row[2] for row in rows[:4]]  # beside the spread's fits
    assert "did not run" in text  # no weights file: the transfer row says why it is missing
    assert all((tmp_path / "paper" / "figures" / f"overlap_stage{k}.png").stat().st_size
               for k in (1, 2))
    # the memoriser scores 1.0 on the paper's split (its test windows share samples) ...
    lines = text.splitlines()
    header = next(line for line in lines if "Memoriser test acc" in line)
    column = [cell.strip() for cell in header.split("|")].index("Memoriser test acc")
    row = next(line for line in lines if line.startswith("| sf m1 |"))
    assert float(row.split("|")[column]) == 1.0
    # ... and raises no false alarm there; every stage-1 table has the false-alarm rates
    header = next(line for line in lines if "Memoriser false alarms" in line)
    column = [cell.strip() for cell in header.split("|")].index("Memoriser false alarms")
    row = next(line for line in lines[lines.index(header):] if line.startswith("| sf m1 |"))
    assert float(row.split("|")[column]) == 0.0
    assert "false alarms, our protocol" in text
    assert sum("LSTM false alarms" in line for line in lines) == 2  # stage 1 and its ablation
    assert_split_by_run_ladder(tmp_path / "paper", lines)


def assert_split_by_run_ladder(out, lines: list) -> None:
    """The ablation's steps under our split by run: rows in both stages' tables, on datasets
    split by run at the paper's conditions, then with only the defect widths varied."""
    for row in ("split by run, the paper's conditions", "split by run, defect widths varied"):
        assert sum(line.startswith(f"| {row}") for line in lines) == 2, row
    for preset in ("sf", "jf-sf"):
        fixed, widths = (load_dataset(out / "data" / f"{preset}_m1_{tag}")
                         for tag in ("byrun", "byrun_widths"))
        for dataset in (fixed, widths):
            train, test = dataset.train_test()
            assert dataset.protocol == "ours" and not set(train.groups) & set(test.groups)
            assert {run["noise_std"] for run in dataset.meta["runs"]} == {0.02}
            if preset == "sf":  # the type of every faulty joint is the paper's (JF1)
                assert {code for run in dataset.meta["runs"] for code in run["fault_types"]
                        if code} == {PAPER_CONDITIONS.fault_type}
        faulty = fixed.defect_width[fixed.defect_width > 0]
        assert faulty.size and np.all(faulty == 0.5e-3)
        varied = widths.defect_width[widths.defect_width > 0]
        assert varied.min() >= 0.3e-3 and varied.max() <= 0.7e-3 and np.ptp(varied) > 0


def test_a_refit_with_another_model_seed_changes_the_model_seed_only(tmp_path):
    lines = []
    ctx = ReportRun(tmp_path, "tiny", 0, 1, False, lines.append, "paper")
    name, dataset = ctx.dataset("sf", 1)
    default, refit = ctx.fit(1, "LSTM", name, dataset), ctx.fit(1, "LSTM", name, dataset, seed=7)
    assert default.estimator.named_steps["lstm"].random_state == 0
    assert refit.estimator.named_steps["lstm"].random_state == 7
    assert refit.estimator.get_params()["lstm__max_epochs"] == default.estimator.get_params()[
        "lstm__max_epochs"]
    assert "(model seed 7)" in lines[-1] and "model seed" not in lines[-2]
