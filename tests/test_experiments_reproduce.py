"""``gluondiag reproduce`` under our protocol at tiny scale: every section and figure written."""

from __future__ import annotations

import re

from gluondiag.experiments.report import Report
from gluondiag.experiments.reproduce import reproduce
from gluondiag.experiments.run import ReportRun
from gluondiag.experiments.seed_spread import seed_spread_sections
from report_helpers import assert_cells_finite_and_in_range, assert_seed_spread_rows

REPORT_SECTIONS = (
    "Fig. 10 analogue", "Table 5 analogue", "Table 9 analogue", "Table 8 analogue",
    "train on motion 1, test on motion 2", "accuracy against added noise",
    "100 Hz cycle windows against 10 kHz windows", "Both stages together",
    "the per-joint diagnoser (computed order tracking)", "**Detection curves**",
    "**Any robot program**", "random programs → motion 1",
    "windows and runs per label and split", "Run time",
)


def test_reproduce_writes_every_section_at_tiny_scale(tmp_path):
    lines = []
    path = reproduce(tmp_path / "report", "tiny", n_jobs=2, progress=False, log=lines.append,
                     model_seeds=2)
    text = path.read_text()
    for section in REPORT_SECTIONS:
        assert section in text, section
    for figure in re.findall(r"\]\((figures/[^)]+\.png)\)", text):
        assert (path.parent / figure).stat().st_size > 10_000, figure
    assert len(re.findall(r"\]\(figures/", text)) >= 10
    assert any(line.startswith("wrote") for line in lines)
    assert_seed_spread_rows(text.splitlines(), 2)
    assert assert_cells_finite_and_in_range(text) >= 15


def test_one_model_seed_has_no_spread_section(tmp_path):
    ctx = ReportRun(tmp_path, "tiny", 0, 1, False, print, "paper", model_seeds=1)
    assert seed_spread_sections(ctx, Report(tmp_path, "T"), {}) == []
