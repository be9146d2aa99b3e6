"""The real-data report on a few CWRU records (skipped without ../shared/cwru)."""

from pathlib import Path

import pytest

from gluondiag import cli
from gluondiag.experiments.real_report import diagnose_records, real_report

CWRU = Path(__file__).resolve().parents[2] / "shared" / "cwru"
needs_cwru = pytest.mark.skipif(not (CWRU / "97.mat").is_file(),
                                reason=f"the CWRU recordings are not in {CWRU}")


@pytest.fixture()
def few_records(tmp_path):
    """The normal record, an inner-race, an outer-race and a ball record, linked."""
    folder = tmp_path / "cwru"
    folder.mkdir()
    for number in (97, 105, 130, 188):
        (folder / f"{number}.mat").symlink_to(CWRU / f"{number}.mat")
    return folder


@needs_cwru
def test_the_report_names_each_records_fault_with_its_table_and_figures(few_records, tmp_path):
    report = real_report(few_records, tmp_path / "out")
    text = report.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| [")]
    assert [row.split("|")[5].strip() for row in rows] == ["inner race", "outer race", "ball"]
    assert all(row.rstrip("| ").endswith("yes") for row in rows)
    assert "0 of 20 flagged" in text and "normal, normal" in text
    assert sorted(p.name for p in (tmp_path / "out" / "figures").iterdir()) == [
        "105.png", "130.png", "188.png"]
    assert (tmp_path / "out" / "records.csv").read_text().count("\n") == 4


@needs_cwru
def test_the_command_line_writes_the_report(few_records, tmp_path, capsys):
    assert cli.main(["reproduce", "--real", str(few_records), "-o", str(tmp_path / "r")]) == 0
    assert "real_report.md" in capsys.readouterr().out


def test_a_folder_without_the_normal_record_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="normal record 97.mat"):
        diagnose_records(tmp_path)
