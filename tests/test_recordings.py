"""Reading recordings as users bring them: every format's reader under one contract, the CWRU
and MFPT files, generic CSV / NPZ / WAV / MAT files, rates and speeds each file's own."""

import csv

import numpy as np
import pytest
from scipy.io import savemat, wavfile

from gluondiag import bearing
from gluondiag.features.envelope import squared_envelope_spectrum
from gluondiag.recordings import (CWRU_RECORDS, READERS, Recording, RecordingError,
                                  RecordingLabel, angle_from_tachometer, read_recording)
from gluondiag.pipeline.bearing_diagnoser import DEFAULT_BAND_HZ
from gluondiag.recordings.cwru import SHARED_RECORDS
from recording_helpers import CWRU_DIR, FORMATS, HOLDS_RATE, HOLDS_SPEED, MFPT_DIR, write

needs_cwru = pytest.mark.skipif(not (CWRU_DIR / "index.csv").is_file(),
                                reason=f"the CWRU recordings are not in {CWRU_DIR}")
needs_mfpt = pytest.mark.skipif(not (MFPT_DIR / "index.csv").is_file(),
                                reason=f"the MFPT recordings are not in {MFPT_DIR}")
FAULTS = {"normal": "normal", "inner_race": "inner race", "ball": "ball",
          "outer_race_6": "outer race", "outer_race": "outer race"}


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_every_reader_keeps_the_contract(tmp_path, fmt):
    """What every format's reader promises: the samples as written, the rate and speed the
    file holds (or the caller's, said so in ``origin``), a rate that contradicts the file's
    refused, a missing speed asked for by its argument, a record too short for a window
    said so, and non-finite samples refused."""
    fs, rpm = 8_000.0, 1_500.0
    signal = np.sin(2 * np.pi * 300 * np.arange(4_000) / fs)
    path = write(tmp_path / f"4242{FORMATS[fmt]}", fmt, signal, fs, rpm)
    rate = {} if fmt in HOLDS_RATE else {"fs": fs}
    speed = ({} if fmt in HOLDS_SPEED else {"rpm": rpm}) | rate
    recording = read_recording(path, **speed)
    assert isinstance(recording, Recording) and recording.fs == fs
    assert recording.speed_hz == pytest.approx(rpm / 60)
    scale = 1.0 if fmt != "wav" else np.abs(recording.signals).max()
    np.testing.assert_allclose(recording.signals[:, 0] / scale, signal, atol=1e-3)
    assert recording.origin["fs"] and recording.origin["speed"]
    assert isinstance(recording.label, RecordingLabel)
    if fmt in HOLDS_RATE:
        with pytest.raises(RecordingError, match="contradicts"):
            read_recording(path, fs=2 * fs, **speed)
    if fmt not in HOLDS_SPEED:
        with pytest.raises(RecordingError, match="the shaft speed is not known .*give rpm="):
            read_recording(path, **rate)
    with pytest.raises(RecordingError, match="shorter than one window of 1 s"):
        recording.windows(1.0)
    broken = write(tmp_path / f"4243{FORMATS[fmt]}", fmt, np.r_[signal[:10], np.nan,
                                                                  signal[11:]], fs, rpm) \
        if fmt != "wav" else None
    if broken is not None:
        with pytest.raises(RecordingError, match="not finite at sample 10"):
            read_recording(broken, **speed)


@pytest.mark.parametrize("fmt", ["csv", "npz", "mat", "mfpt"])
def test_a_file_without_its_rate_is_read_at_the_rate_given(tmp_path, fmt):
    signal = np.random.default_rng(0).normal(size=3_000)
    path = write(tmp_path / f"run{FORMATS[fmt]}", fmt, signal, 6_000.0, 900.0,
                 with_rate=False)
    speed = {} if fmt in HOLDS_SPEED else {"rpm": 900.0}
    with pytest.raises(RecordingError, match="sampling rate is not known.*give fs="):
        read_recording(path, **speed)
    recording = read_recording(path, fs=6_000.0, **speed)
    assert recording.fs == 6_000.0 and recording.origin["fs"] == "given"


def test_errors_name_what_the_caller_can_give_in_its_own_words():
    error = RecordingError("x.csv: the sampling rate is not known: give {fs} [Hz]")
    assert str(error).endswith("give fs= [Hz]")
    assert error.worded({"fs": "--healthy-fs"}).endswith("give --healthy-fs [Hz]")


def _index(directory):
    with open(directory / "index.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@needs_cwru
def test_every_shared_cwru_file_reads_with_its_label_rate_speed_and_channels():
    rows = _index(CWRU_DIR)
    assert sorted(int(row["file"].split(".")[0]) for row in rows) == sorted(SHARED_RECORDS)
    for row in rows:
        recording = read_recording(CWRU_DIR / row["file"])
        label = recording.label
        assert label.fault == FAULTS[row["fault"]], row["file"]
        diameter = 0.0 if row["diam_in"] == "-" else float(row["diam_in"]) * 0.0254
        assert label.diameter_m == pytest.approx(diameter)
        assert label.load == int(row["load_hp"]) and label.load_unit == "hp"
        assert recording.fs == float(row["fs_hz"]) and len(recording.signals) == int(row["samples"])
        assert "+".join(recording.channels) == row["channels"]
        assert recording.speed_hz * 60 == pytest.approx(float(row["rpm_file"]))
        assert recording.bearings["DE"].bearing is bearing.BEARING_6205_2RS
        assert recording.bearings["DE"].others == (bearing.BEARING_6203_2RS,)


@needs_cwru
@pytest.mark.parametrize("number, race, other", [(105, "bpfi", "bpfo"), (130, "bpfo", "bpfi")])
def test_the_read_speed_and_rate_put_the_faults_line_where_the_bearing_says(number, race, other):
    """The squared envelope spectrum (2-5 kHz) of the drive end shows the labelled race's line at
    its order of the read speed (gluondiag.bearing), far above its surroundings and the other
    race's: a wrong rate or speed would move it."""
    recording = read_recording(CWRU_DIR / f"{number}.mat", channels="DE")
    freqs, ses = squared_envelope_spectrum(recording.signals[:, 0], recording.fs, band=DEFAULT_BAND_HZ)

    def line_over_floor(name):
        rate = getattr(bearing, name)(recording.speed_hz)
        near, around = np.abs(freqs - rate) < 1.0, np.abs(freqs - rate) < 20.0
        return ses[near].max() / np.median(ses[around])

    assert line_over_floor(race) > 50 and line_over_floor(other) < 10


def test_the_cwru_table_knows_the_48_khz_set_and_the_files_without_a_speed(tmp_path):
    assert CWRU_RECORDS[109][0] == 48_000.0 and CWRU_RECORDS[109][1].fault == "inner race"
    assert CWRU_RECORDS[144][1].position == "@3" and CWRU_RECORDS[3005][1].fault == "ball"
    rng = np.random.default_rng(0)
    savemat(tmp_path / "3002.mat", {"X3002_DE_time": rng.normal(size=(5000, 1))})
    recording = read_recording(tmp_path / "3002.mat")          # 0.028 in, 1 hp: no RPM
    assert recording.fs == 12_000.0 and recording.speed_hz * 60 == pytest.approx(1772)
    assert "table's speed at 1 hp" in recording.origin["speed"]
    assert read_recording(tmp_path / "3002.mat", rpm=1790).speed_hz * 60 == pytest.approx(1790)
    savemat(tmp_path / "110.mat", {"X110_DE_time": rng.normal(size=(5000, 1)),
                                   "X110RPM": np.array([[1772]])})
    assert read_recording(tmp_path / "110.mat").fs == 48_000.0
    with pytest.raises(RecordingError, match="sampled at 48000 Hz .* file 110.*contradicts"):
        read_recording(tmp_path / "110.mat", fs=12_000.0)
    with pytest.raises(RecordingError, match="turns at 1772 rpm .*contradicts"):
        read_recording(tmp_path / "110.mat", rpm=1500)


def test_a_renamed_cwru_file_is_known_by_the_number_its_variables_carry(tmp_path):
    rng = np.random.default_rng(0)
    savemat(tmp_path / "B007_0.mat", {"X118_DE_time": rng.normal(size=(5000, 1)),
                                      "X118_FE_time": rng.normal(size=(5000, 1))})
    recording = read_recording(tmp_path / "B007_0.mat")
    assert recording.fs == 12_000.0 and recording.label.fault == "ball"
    assert recording.speed_hz * 60 == pytest.approx(1797) and "file 118" in recording.origin["fs"]
    savemat(tmp_path / "OR021@12_2.mat", {"X264_DE_time": rng.normal(size=(5000, 1))})
    label = read_recording(tmp_path / "OR021@12_2.mat").label   # 48 kHz, @12, 2 hp
    assert (label.position, label.load, label.dataset) == ("@12", 2, "CWRU 48 kHz drive end")
    savemat(tmp_path / "two.mat", {"X098_DE_time": rng.normal(size=(5000, 1)),
                                   "X099_DE_time": rng.normal(size=(5000, 1))})
    with pytest.raises(RecordingError, match="several _DE_time variables"):
        read_recording(tmp_path / "two.mat", fs=12_000.0, rpm=1772)


def test_a_mat_file_outside_the_table_needs_its_rate_and_keeps_no_label(tmp_path):
    path = tmp_path / "4242.mat"
    rng = np.random.default_rng(0)
    savemat(path, {"X4242_DE_time": rng.normal(size=(5000, 1)), "X4242RPM": np.array([[1750]])})
    with pytest.raises(RecordingError, match="sampling rate is not known"):
        read_recording(path)
    recording = read_recording(path, fs=48_000)
    assert recording.channels == ("DE",) and recording.fs == 48_000 and not recording.label
    assert recording.speed_hz == pytest.approx(1750 / 60)
    savemat(tmp_path / "run.mat", {"X4242_DE_time": rng.normal(size=(5000, 1))})
    with pytest.raises(RecordingError, match="shaft speed is not known"):
        read_recording(tmp_path / "run.mat", fs=12_000.0)


@pytest.mark.parametrize("variables, message", [
    ({"X105_FOO": np.ones((2, 3)), "X105RPM": np.array([[1797]])}, "no vibration channel"),
    ({"X105_DE_time": np.r_[np.ones(50), np.nan, np.ones(49)][:, None],
      "X105RPM": np.array([[1797]])}, "channel 'DE' is not finite at sample 50"),
    ({"X105_DE_time": np.ones((100, 1)), "X105_FE_time": np.ones((90, 1)),
      "X105RPM": np.array([[1797]])}, "one column of the same length"),
    ({"X105_DE_time": np.ones((100, 1)), "X105RPM": np.array([["fast"]])},
     "RPM is not a number"),
])
def test_bad_mat_files_are_refused_with_the_reason(tmp_path, variables, message):
    path = tmp_path / "105.mat"
    savemat(path, variables)
    with pytest.raises(RecordingError, match=message):
        read_recording(path)


def test_a_file_carrying_a_neighbour_records_variables_is_read_by_its_own_number(tmp_path):
    # some files of the set hold the previous record's variables too (98 and 99 in 99.mat)
    path = tmp_path / "99.mat"
    savemat(path, {"X098_DE_time": np.zeros((100, 1)), "X099_DE_time": np.ones((100, 1)),
                   "X098RPM": np.array([[1772]]), "X099RPM": np.array([[1750]])})
    recording = read_recording(path, fs=12_000.0)
    assert recording.channels == ("DE",) and np.all(recording.channel("DE") == 1.0)
    assert recording.speed_hz == pytest.approx(1750 / 60)
    other = tmp_path / "77.mat"
    savemat(other, {"X098_DE_time": np.zeros((100, 1)), "X099_DE_time": np.ones((100, 1)),
                    "X099RPM": np.array([[1750]])})
    with pytest.raises(RecordingError, match="several _DE_time variables .* none named by"):
        read_recording(other, fs=12_000.0)


def test_a_corrupt_mat_file_is_refused(tmp_path):
    path = tmp_path / "105.mat"
    path.write_bytes(b"MATLAB 5.0 MAT-file, not really" + bytes(200))
    with pytest.raises(RecordingError, match="not a readable MATLAB file"):
        read_recording(path)


@needs_mfpt
def test_every_mfpt_file_reads_with_its_rate_speed_load_and_bearing():
    for row in _index(MFPT_DIR):
        recording = read_recording(MFPT_DIR / row["file"])
        assert recording.fs == float(row["fs_hz"]) and recording.channels == ("gs",)
        assert len(recording.signals) == int(row["n_samples"])
        assert recording.speed_hz == pytest.approx(float(row["shaft_hz"]))
        assert recording.label.fault == FAULTS[row["fault"]]
        assert recording.label.load == float(row["load_lbs"]) and recording.label.dataset == "MFPT"
        assert recording.bearings["gs"].bearing is bearing.BEARING_NICE


def test_an_mfpt_struct_with_its_rate_as_uint16_and_its_load_as_text(tmp_path):
    signal = np.random.default_rng(1).normal(size=48_828)
    path = write(tmp_path / "OuterRaceFault_3.mat", "mfpt", signal, 48_828.0, 1500.0)
    recording = read_recording(path)
    assert recording.fs == 48_828.0 and recording.label.fault == "outer race"
    assert recording.label.load == 150.0 and recording.speed_hz == pytest.approx(25.0)
    savemat(tmp_path / "bad.mat", {"bearing": {"gs": signal[:, None], "sr": 48828,
                                               "load": "heavy", "rate": 25}})
    with pytest.raises(RecordingError, match="load field is not a number"):
        read_recording(tmp_path / "bad.mat")


def test_resampling_keeps_the_shaft_and_the_band(tmp_path):
    fs, speed = 48_000.0, 29.0
    t = np.arange(int(fs)) / fs
    recording = Recording(np.sin(2 * np.pi * 3_000 * t)[:, None], ("acc",), fs,
                          2 * np.pi * speed * t)
    down = recording.resampled(12_000.0)
    assert down.fs == 12_000.0 and len(down.signals) == 12_000
    assert down.speed_hz == pytest.approx(speed, rel=1e-9)
    freqs = np.fft.rfftfreq(12_000, 1 / 12_000.0)
    assert freqs[np.argmax(np.abs(np.fft.rfft(down.signals[:, 0])))] == pytest.approx(3_000)
    assert "resampled from 48000 Hz" in down.origin["fs"]
    assert recording.resampled(fs) is recording


def test_every_reader_is_held_to_the_contract():
    """A new format's reader (``READERS``) needs a writer here (``FORMATS``), so that
    the contract test reads it."""
    assert {".mat", ".csv", ".npz", ".wav"} <= set(READERS)
    assert set(READERS) <= set(FORMATS.values())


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
    for bad in (0.0, float("nan")):
        with pytest.raises(RecordingError, match="fewer than 2 samples"):
            recording.windows(bad)
    with pytest.raises(RecordingError, match="lasts 2 s, shorter than one window of 10 s"):
        recording.windows(10.0)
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
    ({"acc": np.sin(T)}, {"fs": FS}, "the shaft speed is not known"),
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
    ("run.dat", b"\x00\x01\x02binary", "unknown recording format '.dat'"),
    ("2004.02.12.10.32.39", b"\xff\xfe\x00\x00", "unknown recording format '.39'"),
    ("run.csv", b"time,Time (s),acc\n0,0,1\n1,1,2\n", "two columns of one name"),
    ("run.csv", b"acc,acc\n1,2\n", "two columns of one name"),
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


def test_a_table_names_its_time_column_with_a_unit_and_its_channels_as_it_likes(tmp_path):
    path = tmp_path / "logger.csv"
    t = np.arange(1_000) / 5.0   # ms: 5 kHz
    rows = np.column_stack([t, np.sin(t), np.cos(t)])
    np.savetxt(path, rows, delimiter=";", header="Time [ms];acc (x) raw;T", comments="")
    recording = read_recording(path, rpm=600)
    assert recording.fs == pytest.approx(5_000) and recording.channels == ("acc (x) raw", "T")


def test_a_text_file_of_any_suffix_is_read_as_a_table(tmp_path):
    # a run-to-failure rig's files, named by their time stamp: tab-separated, no header
    path = tmp_path / "2004.02.12.10.32.39"
    rows = np.random.default_rng(0).normal(size=(2_000, 4))
    np.savetxt(path, rows, delimiter="\t", fmt="%.3f")
    recording = read_recording(path, fs=20_000, rpm=2_000, channels=["ch3"])
    assert recording.channels == ("ch3",) and recording.fs == 20_000
    np.testing.assert_allclose(recording.signals[:, 0], rows[:, 2], atol=5e-4)


def test_a_missing_file_and_channels_of_unequal_length_are_refused(tmp_path):
    with pytest.raises(RecordingError, match="no such file"):
        read_recording(tmp_path / "absent.csv", fs=FS, rpm=600)
    np.savez(tmp_path / "run.npz", a=np.ones(10), b=np.ones(9))
    with pytest.raises(RecordingError, match="same length"):
        read_recording(tmp_path / "run.npz", fs=FS, rpm=600)


def test_a_tachometer_needs_a_whole_number_of_marks():
    with pytest.raises(RecordingError, match="pulses_per_rev"):
        angle_from_tachometer(np.ones(10), FS, pulses_per_rev=0.5)
