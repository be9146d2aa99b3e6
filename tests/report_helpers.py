"""Checks of the tables of a written report (``gluondiag reproduce``): every number finite and
in range, the seed-spread and settings-alone rows beside the fits they summarise."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

LABEL_COLUMNS = {"dataset", "dataset (motion 1)", "model", "motion", "label", "stages",
                 "sampling", "evidence", "faults", "step", "train → test", "test windows"}


UNBOUNDED_COLUMN = re.compile(r"\[s\]|seconds|parameters|\[mm\]|runs|windows|labels|joints|≥")


NUMBER = re.compile(r"\d[\d,]*(?:\.\d+)?(?:e[-+]?\d+)?|\bnan\b|\binf\b", re.IGNORECASE)


def assert_cells_finite_and_in_range(text: str) -> int:
    """Every number of every table finite and at least 0, scores (not counts, times, widths
    or sizes) at most 1; the number of tables."""
    lines = text.splitlines()
    starts = [k for k in range(len(lines) - 1)
              if lines[k].startswith("|") and lines[k + 1].startswith("|---")]
    for k in starts:
        header = [cell.strip() for cell in lines[k].split("|")[1:-1]]
        for row in itertools.takewhile(lambda line: line.startswith("|"), lines[k + 2:]):
            for name, cell in zip(header, row.split("|")[1:-1]):
                if name in LABEL_COLUMNS:
                    continue
                top = np.inf if UNBOUNDED_COLUMN.search(name) else 1.0
                for number in NUMBER.findall(cell):
                    value = float(number.replace(",", ""))
                    assert np.isfinite(value) and 0 <= value <= top, (name, row)
    return len(starts)


def assert_seed_spread_rows(lines: list, n_seeds: int) -> list:
    """The spread section's rows: every headline net of Tables 5 and 9 over both motions, with
    ``n_seeds`` mean recalls and their median, min, max and count at the tables' level."""
    start = lines.index("## The headline nets over model seeds") + 1
    end = next((k for k in range(start, len(lines)) if lines[k].startswith("## ")), len(lines))
    rows = [line.split("|")[1:-1] for line in lines[start:end]
            if re.match(r"\| j?f?-?[sm]f m", line)]
    assert [(r[0].strip(), r[1].strip()) for r in rows] == [
        (f"{preset} m{motion}", model) for preset, model in (
            ("sf", "LSTM"), ("mf", "LSTM"), ("jf-sf", "DCNN"), ("jf-mf", "DCNN"))
        for motion in (1, 2)]
    for row in rows:
        recalls = [float(v) for v in row[2].split(",")]
        assert len(recalls) == n_seeds
        assert [float(v) for v in row[3:6]] == pytest.approx(
            [np.median(recalls), min(recalls), max(recalls)], abs=5e-4)
        assert row[6].strip() == f"{sum(r >= 0.95 for r in recalls)} of {n_seeds}"
    return rows


def assert_settings_alone_rows(lines: list, n_seeds: int) -> list:
    """The rows of the paper's LSTM settings alone: Table 5's datasets, ``n_seeds`` mean
    recalls each, their count at the tables' level and the most false alarms among them."""
    start = lines.index("## The paper's LSTM settings alone") + 1
    assert "`warmup_epochs=0`, `n_init=1`" in lines[start + 1]  # tiny: no additions
    end = next((k for k in range(start, len(lines)) if lines[k].startswith("## ")), len(lines))
    rows = [line.split("|")[1:-1] for line in lines[start:end] if re.match(r"\| [sm]f m", line)]
    assert [r[0].strip() for r in rows] == ["sf m1", "sf m2", "mf m1", "mf m2"]
    for row in rows:
        for recalls_cell, count, alarms in (row[1:4], row[4:7]):
            recalls = [float(v) for v in recalls_cell.split(",")]
            assert len(recalls) == n_seeds and all(0 <= r <= 1 for r in recalls)
            assert count.strip() == f"{sum(r >= 0.95 for r in recalls)} of {n_seeds}"
            assert 0 <= float(alarms) <= 1
    return rows
