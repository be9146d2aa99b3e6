"""Reading real recordings: the CWRU drive-end files and generic CSV / NPZ / WAV files."""

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy.io import savemat, wavfile

from gluondiag import bearing
from gluondiag.features.envelope import squared_envelope_spectrum
from gluondiag.recordings import (CWRU_RECORDS, RecordingError, angle_from_tachometer,
                                  read_cwru, read_recording)

CWRU_DIR = Path(__file__).resolve().parents[2] / "shared" / "cwru"
needs_cwru = pytest.mark.skipif(not (CWRU_DIR / "index.csv").is_file(),
                                reason=f"the CWRU recordings are not in {CWRU_DIR}")
FAULTS = {"normal": "normal", "inner_race": "inner race", "ball": "ball",
          "outer_race_6": "outer race"}


def _index():
    with open(CWRU_DIR / "index.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@needs_cwru
def test_every_cwru_file_reads_with_its_label_speed_and_channels():
    rows = _index()
    assert len(rows) == len(CWRU_RECORDS) == 37
    for row in rows:
        recording = read_recording(CWRU_DIR / row["file"])
        assert recording.label["fault"] == FAULTS[row["fault"]], row["file"]
        diameter = 0.0 if row["diam_in"] == "-" else float(row["diam_in"]) * 0.0254
        assert recording.label["diameter_m"] == pytest.approx(diameter)
        assert recording.label["load_hp"] == int(row["load_hp"])
        assert recording.fs == float(row["fs_hz"]) and len(recording.signals) == int(row["samples"])
        assert "+".join(recording.channels) == row["channels"]
        assert recording.speed_hz * 60 == pytest.approx(float(row["rpm_file"]))


@needs_cwru
@pytest.mark.parametrize("number, race, other", [(105, "bpfi", "bpfo"), (130, "bpfo", "bpfi")])
def test_the_read_speed_and_rate_put_the_faults_line_where_the_bearing_says(number, race, other):
    """The squared envelope spectrum (2-5 kHz) of the drive end shows the labelled race's line at
    its order of the read speed (gluondiag.bearing), far above its surroundings and the other
    race's: a wrong rate or speed would move it."""
    recording = read_recording(CWRU_DIR / f"{number}.mat", channels="DE")
    freqs, ses = squared_envelope_spectrum(recording.signals[:, 0], recording.fs, band=(2e3, 5e3))

    def line_over_floor(name):
        rate = getattr(bearing, name)(recording.speed_hz)
        near, around = np.abs(freqs - rate) < 1.0, np.abs(freqs - rate) < 20.0
        return ses[near].max() / np.median(ses[around])

    assert line_over_floor(race) > 50 and line_over_floor(other) < 10


def test_a_mat_file_outside_the_table_needs_its_rate_and_keeps_no_label(tmp_path):
    path = tmp_path / "4242.mat"
    rng = np.random.default_rng(0)
    savemat(path, {"X4242_DE_time": rng.normal(size=(5000, 1)), "X4242RPM": np.array([[1750]])})
    with pytest.raises(RecordingError, match="sampling rate of CWRU file '4242' is not known"):
        read_recording(path)
    recording = read_recording(path, fs=48_000)
    assert recording.channels == ("DE",) and recording.fs == 48_000 and recording.label == {}
    assert recording.speed_hz == pytest.approx(1750 / 60)


@pytest.mark.parametrize("variables, message", [
    ({"X105_FOO": np.ones((100, 1)), "X105RPM": np.array([[1797]])}, "no vibration channel"),
    ({"X105_DE_time": np.ones((100, 1))}, "no shaft speed"),
    ({"X105_DE_time": np.r_[np.ones(50), np.nan, np.ones(49)][:, None],
      "X105RPM": np.array([[1797]])}, "channel 'DE' is not finite at sample 50"),
    ({"X105_DE_time": np.ones((100, 1)), "X105_FE_time": np.ones((90, 1)),
      "X105RPM": np.array([[1797]])}, "channels of different lengths"),
])
def test_bad_mat_files_are_refused_with_the_reason(tmp_path, variables, message):
    path = tmp_path / "105.mat"
    savemat(path, variables)
    with pytest.raises(RecordingError, match=message):
        read_cwru(path)


def test_a_file_carrying_a_neighbour_records_variables_is_read_by_its_own_number(tmp_path):
    # some files of the set hold the previous record's variables too (98 and 99 in 99.mat)
    path = tmp_path / "99.mat"
    savemat(path, {"X098_DE_time": np.zeros((100, 1)), "X099_DE_time": np.ones((100, 1)),
                   "X098RPM": np.array([[1772]]), "X099RPM": np.array([[1750]])})
    recording = read_cwru(path, fs=12_000.0)
    assert recording.channels == ("DE",) and np.all(recording.channel("DE") == 1.0)
    assert recording.speed_hz == pytest.approx(1750 / 60)
    other = tmp_path / "77.mat"
    savemat(other, {"X098_DE_time": np.zeros((100, 1)), "X099_DE_time": np.ones((100, 1)),
                    "X099RPM": np.array([[1750]])})
    with pytest.raises(RecordingError, match="several _DE_time variables .* none named by"):
        read_cwru(other, fs=12_000.0)


def test_a_corrupt_mat_file_is_refused(tmp_path):
    path = tmp_path / "105.mat"
    path.write_bytes(b"MATLAB 5.0 MAT-file, not really" + bytes(200))
    with pytest.raises(RecordingError, match="not a readable MATLAB file"):
        read_recording(path)


def _csv(path, columns: dict):
    names = list(columns)
    np.savetxt(path, np.column_stack([columns[n] for n in names]), delimiter=",",
               header=",".join(names), comments="")
    return path


FS = 2000.0
T = np.arange(4000) / FS


def test_a_csv_with_a_time_column_takes_its_rate_and_a_constant_speed(tmp_path):
    path = _csv(tmp_path / "run.csv", {"time": T, "acc_x": np.sin(T), "acc_y": np.cos(T)})
    recording = read_recording(path, rpm=600)
    assert recording.channels == ("acc_x", "acc_y") and recording.fs == pytest.approx(FS)
    np.testing.assert_allclose(recording.shaft_angle, 2 * np.pi * 10 * T, atol=1e-9)
    assert read_recording(path, rpm=600, channels=["acc_y"]).channels == ("acc_y",)


def test_windows_cut_one_channel_beside_the_angle_from_each_start(tmp_path):
    path = _csv(tmp_path / "run.csv", {"time": T, "acc_x": np.sin(T), "acc_y": np.cos(T)})
    recording = read_recording(path, rpm=600)
    windows = recording.windows(0.75, "acc_y")          # 1500 samples: two whole windows
    assert windows.shape == (2, 1500, 2)
    np.testing.assert_allclose(windows[1, :, 0], np.cos(T[1500:3000]))
    np.testing.assert_allclose(windows[1, :, 1], 2 * np.pi * 10 * (T[1500:3000] - T[1500]),
                               atol=1e-9)
    assert recording.windows(0.75)[0, 10, 0] == pytest.approx(np.sin(T[10]))
    for bad in (0.0, 10.0, float("nan")):
        with pytest.raises(RecordingError, match="windows of"):
            recording.windows(bad)
    with pytest.raises(RecordingError, match="no channel 'z'"):
        recording.windows(0.5, "z")


def test_a_tachometer_channel_gives_the_shaft_angle_of_a_speeding_shaft(tmp_path):
    """Two marks per revolution of a shaft speeding up from 5 to 15 rev/s: between its first
    and last pulse the angle read from the pulses follows the true one within a few degrees
    (before and after them it is extrapolated at the nearest pulses' speed)."""
    true_angle = 2 * np.pi * (5 * T + 2.5 * T**2)                      # speed 5 + 5 t rev/s
    pulses = (np.mod(2 * true_angle, 2 * np.pi) < 0.6).astype(float)  # 2 marks per turn
    path = _csv(tmp_path / "run.csv", {"acc": np.sin(50 * T), "tacho": pulses})
    recording = read_recording(path, fs=FS, tachometer="tacho", pulses_per_rev=2)
    assert recording.channels == ("acc",)
    error = (recording.shaft_angle - true_angle)[(T > 0.1) & (T < 1.95)]
    assert np.abs(error - np.median(error)).max() < np.deg2rad(5)
    assert recording.speed_hz == pytest.approx(10.0, rel=0.02)


def test_an_angle_channel_is_unwrapped(tmp_path):
    angle = np.mod(2 * np.pi * 7 * T, 2 * np.pi) - np.pi
    arrays = {"fs": FS, "acc": np.sin(T), "theta": angle}
    np.savez(tmp_path / "run.npz", **arrays)
    recording = read_recording(tmp_path / "run.npz", angle="theta")
    assert recording.fs == FS and recording.channels == ("acc",)
    assert recording.speed_hz == pytest.approx(7.0, rel=1e-3)


def test_a_wav_file_carries_its_rate(tmp_path):
    data = (1000 * np.column_stack([np.sin(T), np.cos(T)])).astype(np.int16)
    wavfile.write(tmp_path / "run.wav", int(FS), data)
    recording = read_recording(tmp_path / "run.wav", rpm=1200)
    assert recording.fs == FS and recording.channels == ("ch1", "ch2")
    np.testing.assert_array_equal(recording.signals, data)


@pytest.mark.parametrize("columns, kwargs, message", [
    ({"acc": np.sin(T)}, {"fs": FS}, "the shaft speed is needed"),
    ({"acc": np.sin(T)}, {"rpm": 600}, "sampling rate is not known"),
    ({"acc": np.sin(T)}, {"fs": -1.0, "rpm": 600}, "positive number of Hz"),
    ({"acc": np.sin(T)}, {"fs": FS, "rpm": 0}, "positive number of rpm"),
    ({"acc": np.sin(T)}, {"fs": FS, "rpm": 600, "angle": "acc"}, "give one shaft speed"),
    ({"acc": np.sin(T)}, {"fs": FS, "tachometer": "tacho"}, "no channel 'tacho'"),
    ({"acc": np.sin(T)}, {"fs": FS, "angle": "acc"}, "no vibration channel beside"),
    ({"acc": np.sin(T), "tacho": np.zeros_like(T)}, {"fs": FS, "tachometer": "tacho"},
     "shows 0 pulses"),
    ({"time": T ** 2, "acc": np.sin(T)}, {"rpm": 600}, "not uniformly increasing"),
    ({"acc": np.sin(T)}, {"fs": FS, "rpm": 600, "channels": ["gyro"]}, "no channel 'gyro'"),
    ({"acc": np.where(T > 1, np.inf, 0.0)}, {"fs": FS, "rpm": 600}, "'acc' is not finite"),
])
def test_bad_csv_recordings_are_refused_with_the_reason(tmp_path, columns, kwargs, message):
    path = _csv(tmp_path / "run.csv", columns)
    with pytest.raises(RecordingError, match=message):
        read_recording(path, **kwargs)


@pytest.mark.parametrize("name, content, message", [
    ("run.txt", b"1,2\n", "unknown recording format '.txt'"),
    ("run.csv", b"acc,\n1,2\n", "first row must name every column"),
    ("run.csv", b"acc,vel\n1,2\n3,x\n", "not a table of numbers"),
    ("run.csv", b"acc\n1,2\n3,4\n", "1 names for 2 columns"),
    ("run.npz", b"PK not a zip", "not a readable NPZ file"),
    ("run.wav", b"RIFF....WAVE", "not a readable WAV file"),
])
def test_unreadable_files_are_refused(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(RecordingError, match=message):
        read_recording(path, fs=FS, rpm=600)


def test_a_missing_file_and_channels_of_unequal_length_are_refused(tmp_path):
    with pytest.raises(RecordingError, match="no such file"):
        read_recording(tmp_path / "absent.csv", fs=FS, rpm=600)
    np.savez(tmp_path / "run.npz", a=np.ones(10), b=np.ones(9))
    with pytest.raises(RecordingError, match="same length"):
        read_recording(tmp_path / "run.npz", fs=FS, rpm=600)


def test_a_tachometer_needs_a_whole_number_of_marks():
    with pytest.raises(RecordingError, match="pulses_per_rev"):
        angle_from_tachometer(np.ones(10), FS, pulses_per_rev=0.5)
