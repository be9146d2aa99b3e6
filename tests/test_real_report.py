"""The real-data report on a few CWRU and MFPT records (skipped without ../shared)."""

import pytest

from gluondiag import cli
from gluondiag.experiments.real_report import diagnose_records, real_report
from gluondiag.recording_diagnosis import diagnose_recording
from gluondiag.recordings import read_recording
from recording_helpers import CWRU_DIR, MFPT_DIR

needs_records = pytest.mark.skipif(
    not ((CWRU_DIR / "97.mat").is_file() and (MFPT_DIR / "index.csv").is_file()),
    reason=f"the CWRU and MFPT recordings are not in {CWRU_DIR.parent}")
CWRU_FILES = ("97.mat", "105.mat", "130.mat", "188.mat", "169.mat")
MFPT_FILES = ("OuterRaceFault_vload_1.mat", "InnerRaceFault_vload_1.mat")


@pytest.fixture()
def few_records(tmp_path):
    """CWRU's normal record, an inner-race, an outer-race and a ball record, and two MFPT
    records (no healthy one), linked into one folder."""
    folder = tmp_path / "records"
    folder.mkdir()
    for directory, names in ((CWRU_DIR, CWRU_FILES), (MFPT_DIR, MFPT_FILES)):
        for name in names:
            (folder / name).symlink_to(directory / name)
    return folder


@needs_records
def test_the_report_names_each_records_fault_and_says_how_it_read_it(few_records, tmp_path):
    report = real_report(few_records, tmp_path / "out")
    text = report.read_text()
    rows = {line.split("|")[1].split("]")[0].strip("[ "): line.split("|")
            for line in text.splitlines() if line.startswith("| [")}
    assert {name: row[6].strip() for name, row in rows.items()} == {
        "105.mat": "inner race", "130.mat": "outer race", "188.mat": "ball",
        "169.mat": "inner race", "OuterRaceFault_vload_1.mat": "outer race",
        "InnerRaceFault_vload_1.mat": "inner race"}
    assert rows["105.mat"][5].strip() == "against 97.mat"
    assert rows["OuterRaceFault_vload_1.mat"][5].strip() == "own background"
    assert all(row[11].strip() == "yes" for row in rows.values())
    assert "0 of 20 windows flagged" in text and "normal, normal" in text
    assert len(list((tmp_path / "out" / "figures").iterdir())) == 6


@needs_records
def test_the_report_the_command_and_the_python_api_agree_record_by_record(few_records,
                                                                          tmp_path, capsys):
    """One record and one reference, three entry points: the same verdict and evidence (the
    command and the report read the rig's other bearing as the Python API does)."""
    rows = {row["file"]: row for row in diagnose_records(few_records)["records"]}
    normal = read_recording(few_records / "97.mat")
    for name in ("169.mat", "130.mat", "OuterRaceFault_vload_1.mat"):
        recording = read_recording(few_records / name)
        healthy = normal if name.endswith(".mat") and name[0].isdigit() else None
        verdict = diagnose_recording(recording, healthy=healthy).verdict
        command = ["diagnose", "--recording", str(few_records / name), "--json",
                   str(tmp_path / "v.json")] + (["--healthy", str(few_records / "97.mat")]
                                                if healthy is not None else [])
        assert cli.main(command) == 0
        import json

        written = json.loads((tmp_path / "v.json").read_text())
        assert rows[name]["verdict"] == verdict.label == written["verdict"], name
        for location, z in verdict.z.items():
            assert rows[name][f"z {location}"] == pytest.approx(z)
            assert written["z"][location] == pytest.approx(z)
    capsys.readouterr()


@needs_records
def test_the_command_line_writes_the_report(few_records, tmp_path, capsys):
    assert cli.main(["reproduce", "--real", str(few_records), "-o", str(tmp_path / "r")]) == 0
    assert "real_report.md" in capsys.readouterr().out


def test_a_folder_without_a_recording_is_refused(tmp_path):
    (tmp_path / "notes.csv").write_text("acc\n1\n2\n")
    with pytest.raises(FileNotFoundError, match="holds no recording that reads as it is"):
        diagnose_records(tmp_path)
