import subprocess
import sys
from pathlib import Path

import pytest
from recording_helpers import CWRU_DIR

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_motion_plots_example_writes_both_figures(tmp_path):
    subprocess.run([sys.executable, str(EXAMPLES / "plot_motions.py"), "--out", str(tmp_path),
                    "--fs", "50"], check=True, capture_output=True)
    for motion_id in (1, 2):
        assert (tmp_path / f"motion_{motion_id}.png").stat().st_size > 10_000


def test_envelope_spectrum_example_writes_its_figure(tmp_path):
    subprocess.run([sys.executable, str(EXAMPLES / "envelope_spectrum.py"), "--out", str(tmp_path),
                    "--seconds", "0.6"], check=True, capture_output=True)
    assert (tmp_path / "envelope_spectra.png").stat().st_size > 20_000


def test_quickstart_example_fits_saves_loads_and_predicts(tmp_path):
    result = subprocess.run([sys.executable, str(EXAMPLES / "quickstart.py"), "--scale", "tiny",
                             "--out", str(tmp_path)], check=True, capture_output=True, text=True)
    assert "predicted fault codes per joint" in result.stdout and "exact_match" in result.stdout
    assert "defect widths [mm]" in result.stdout and "false_alarm_rate" in result.stdout
    assert (tmp_path / "model.zip").is_file()


@pytest.mark.skipif(not CWRU_DIR.is_dir(), reason="the CWRU records are not in ../shared/cwru")
def test_real_bearing_example_names_each_records_location_and_draws_them(tmp_path):
    result = subprocess.run([sys.executable, str(EXAMPLES / "real_bearing.py"), "--cwru",
                             str(CWRU_DIR), "--out", str(tmp_path)], check=True,
                            capture_output=True, text=True)
    for number, location in ((105, "inner race"), (130, "outer race"), (188, "ball")):
        assert f"{number}.mat" in result.stdout and f"): {location}\n" in result.stdout
        assert (tmp_path / f"cwru_{number}.png").stat().st_size > 20_000
    assert "fan end (6203-2RS, healthy) of 105.mat: normal" in result.stdout
    assert "outer race unreadable" in result.stdout
