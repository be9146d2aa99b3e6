"""Reading a bearing's record as users bring it: against its own background (no healthy
record), one defect named once, and the command line's answers to bad input."""

from __future__ import annotations

import numpy as np
import pytest

from gluondiag import cli
from gluondiag.bearing import BEARING_NICE
from gluondiag.pipeline import BearingDiagnoser
from gluondiag.pipeline import bearing_diagnoser
from gluondiag.pipeline.bearing_lines import line_log_p, normal_z
from recording_helpers import write
from signal_helpers import impact_train

FS = 12_000.0
SHAFT_HZ = 29.95


def _windows(signal: np.ndarray, speed_hz: float = SHAFT_HZ, window_s: float = 1.0):
    """(n, window, 2) windows of ``signal`` beside the angle of a shaft at ``speed_hz``."""
    n = int(window_s * FS)
    count = len(signal) // n
    angle = 2 * np.pi * speed_hz * np.arange(n) / FS
    return np.stack([np.column_stack([signal[k * n:(k + 1) * n], angle])
                     for k in range(count)])


def _record(kind: str, seconds: float, seed: int, **kwargs) -> np.ndarray:
    return _windows(impact_train(kind, seconds, FS, SHAFT_HZ, seed, **kwargs))


def test_a_gaussian_background_raises_false_alarms_at_the_rate_stated():
    """Against its own background, 500 windows of noise (each its own record): the share
    called faulty stays within the 1 % asked (0.5-0.7 % over 1500 windows, three seeds)."""
    model = BearingDiagnoser(fs=FS).fit()
    rng = np.random.default_rng(7)
    labels = model.predict(_windows(rng.normal(size=int(500 * FS))))
    assert np.mean(labels != "normal") <= 0.012
    whole = model.verdict(_windows(rng.normal(size=int(20 * FS))))
    assert whole.label == "normal" and whole.reference == "record"


def test_the_null_of_a_line_over_its_floor_is_the_gamma_tail():
    """Line ratios of independent Gamma bands exceed a threshold as often as line_log_p says
    (Monte Carlo, 20 000 draws of a line searched in 2 bands over a floor of 18)."""
    rng = np.random.default_rng(0)
    shape, draws = 5.0, 20_000
    bands = rng.gamma(shape, 1 / shape, size=(draws, 20))
    ratios = bands[:, :2].max(axis=1) / np.median(bands[:, 2:], axis=1)
    for level in (1.5, 2.0, 2.5):   # the median's spread makes it a little conservative
        stated = np.exp(line_log_p(level, shape, 2, 18))
        assert 0.75 * stated <= np.mean(ratios > level) <= 1.02 * stated + 1e-3
    assert normal_z(np.log(0.5)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("kind, location", [("outer", "outer race"), ("inner", "inner race")])
def test_a_race_defect_is_named_without_a_healthy_record(kind, location):
    verdict = BearingDiagnoser(fs=FS).fit().verdict(_record(kind, 6.0, seed=3))
    assert verdict.locations == (location,) and verdict.reference == "record"
    assert verdict.z[location] > verdict.threshold == pytest.approx(normal_z(np.log(0.01 / 3)))


@pytest.mark.parametrize("fitted", [True, False])
def test_a_lone_line_beside_the_first_location_does_not_name_a_second(fitted):
    """An inner-race defect (NICE bearing) with a lone line at BPFO, no harmonics: as an inner
    race's comb puts one at the 6205's BPFO (its BPFI's 9th shaft sideband, folded: CWRU
    169-171). The line stands once the inner race's lines are out, but no second line of the
    outer race's own (2 x BPFO) confirms it: the outer race is not named."""
    record = _windows(impact_train("inner", 10.0, FS, SHAFT_HZ, seed=11, amplitude=4.0,
                                   bearing=BEARING_NICE))
    record[:, :, 0] *= 1 + 0.1 * np.cos(BEARING_NICE.bpfo_ratio * record[:, :, 1])
    model = BearingDiagnoser(fs=FS, bearing=BEARING_NICE)
    model = model.fit(_record("healthy", 20.0, seed=12)) if fitted else model.fit()
    verdict = model.verdict(record)
    assert verdict.locations[0] == "inner race" and "outer race" not in verdict.locations
    assert verdict.z_after["outer race"] > verdict.threshold       # it stands, unconfirmed


def test_two_defects_each_standing_on_their_own_are_both_named():
    """An outer- and an inner-race defect of the NICE bearing, whose race lines lie apart
    from each other's shaft sidebands (on the 6205 BPFO + 2 lies 0.17 orders from BPFI: there
    the stronger one alone is named)."""
    both = _windows(sum(impact_train(kind, 10.0, FS, SHAFT_HZ, seed=seed, amplitude=4.0,
                                     bearing=BEARING_NICE)
                        for kind, seed in (("outer", 13), ("inner", 14))))
    healthy = _windows(impact_train("healthy", 20.0, FS, SHAFT_HZ, seed=15))
    for model in (BearingDiagnoser(fs=FS, bearing=BEARING_NICE).fit(),
                  BearingDiagnoser(fs=FS, bearing=BEARING_NICE).fit(healthy)):
        verdict = model.verdict(both)
        assert verdict.locations == ("outer race", "inner race")
        assert verdict.z_after["inner race"] > verdict.threshold


def test_the_verdicts_follow_the_statistics_by_name_not_by_position(monkeypatch):
    record = _record("outer", 6.0, seed=16)
    model = BearingDiagnoser(fs=FS).fit(_record("healthy", 12.0, seed=17))
    before = model.verdict(record)
    monkeypatch.setattr(bearing_diagnoser, "LOCATIONS", tuple(reversed(
        bearing_diagnoser.LOCATIONS)))
    monkeypatch.setattr(bearing_diagnoser, "STATISTICS", tuple(reversed(
        bearing_diagnoser.STATISTICS)))
    monkeypatch.setattr(bearing_diagnoser, "STATISTIC_NAMES", tuple(
        s.name for s in bearing_diagnoser.STATISTICS))
    reordered = BearingDiagnoser(fs=FS).fit(_record("healthy", 12.0, seed=17))
    after = reordered.verdict(record)
    assert after.locations == before.locations == ("outer race",)
    for location, z in before.z.items():
        assert after.z[location] == pytest.approx(z)


def test_a_record_read_against_its_own_background_takes_any_window_length():
    model = BearingDiagnoser(fs=FS).fit()
    assert model.verdict(_windows(impact_train("outer", 6.0, FS, SHAFT_HZ, seed=18),
                                  window_s=2.0)).locations == ("outer race",)
    assert model.threshold_ == pytest.approx(2.713, abs=1e-3) and model.n_healthy_ == 0


# --- the command line ---------------------------------------------------------------------


@pytest.fixture()
def files(tmp_path):
    rpm = 60 * SHAFT_HZ
    return {
        "faulty": write(tmp_path / "faulty.csv", "csv",
                        impact_train("outer", 6.0, FS, SHAFT_HZ, seed=20), FS, rpm),
        "healthy": write(tmp_path / "healthy.npz", "npz",
                         impact_train("healthy", 12.0, FS, SHAFT_HZ, seed=21), FS, rpm),
        "no speed": write(tmp_path / "3001.mat", "cwru",
                          impact_train("inner", 6.0, FS, 1797 / 60, seed=22), FS, 1797,
                          with_speed=False),
        "mfpt": write(tmp_path / "InnerRaceFault_9.mat", "mfpt",
                      impact_train("inner", 3.0, 48_828.0, 25.0, seed=23, amplitude=4.0,
                                   bearing=BEARING_NICE),
                      48_828.0, 1500.0),
        "short": write(tmp_path / "short.csv", "csv",
                       impact_train("outer", 0.5, FS, SHAFT_HZ, seed=24), FS, rpm),
    }


def test_the_command_diagnoses_without_a_healthy_record(files, capsys):
    assert cli.main(["diagnose", "--recording", str(files["faulty"]),
                     "--rpm", str(60 * SHAFT_HZ)]) == 0
    out = capsys.readouterr().out
    assert "thresholds from the record's own background" in out
    assert "verdict: outer race from 6 windows of 1 s" in out


def test_a_cwru_file_without_a_speed_is_read_at_the_speed_given(files, capsys):
    assert cli.main(["diagnose", "--recording", str(files["no speed"]), "--rpm", "1797"]) == 0
    out = capsys.readouterr().out
    assert "shaft 1797 rpm (given)" in out and "file label: inner race" in out
    assert "verdict: inner race" in out


def test_an_mfpt_file_is_read_with_its_own_rate_speed_and_bearing(files, capsys):
    assert cli.main(["diagnose", "--recording", str(files["mfpt"])]) == 0
    out = capsys.readouterr().out
    assert "at 48828 Hz (its sr field)" in out and "1500 rpm (its rate field)" in out
    assert "bearing NICE" in out and "verdict: inner race" in out


def test_any_bearing_by_name_or_dimensions_and_the_others_on_its_shaft(files, capsys):
    faulty = str(files["faulty"])
    speed = ["--rpm", str(60 * SHAFT_HZ)]
    assert cli.main(["diagnose", "--recording", faulty, *speed,
                     "--bearing", "7.94,39.04,9"]) == 0
    assert "verdict: outer race" in capsys.readouterr().out
    assert cli.main(["diagnose", "--recording", faulty, *speed, "--bearing", "5.969,31.623,8",
                     "--other-bearing", "6205-2RS"]) == 0
    out = capsys.readouterr().out
    assert "apart from 6205-2RS's" in out and "verdict: outer race" not in out


@pytest.mark.parametrize("extra, message", [
    (["--fs", "48000"], "sampled at 12000 Hz (its time column): the rate given, 48000 Hz "
                        "(--fs), contradicts it"),
    ([], "the shaft speed is not known (the file does not say it): give --rpm"),
    (["--bearing", "6299"], "--bearing: unknown bearing '6299'"),
    (["--bearing", "7.94,39.04"], "--bearing: bad bearing dimensions '7.94,39.04'"),
    (["--other-bearing", "1,2,x"], "--other-bearing: bad bearing dimensions"),
    (["--healthy-rpm", "1800"], "--healthy-rpm describe --healthy FILE, which is not given"),
])
def test_bad_input_gets_one_line_naming_the_flag(files, capsys, extra, message):
    speed = [] if not extra or extra[0] not in ("--bearing", "--other-bearing", "--fs",
                                                 "--healthy-rpm") else \
        ["--rpm", str(60 * SHAFT_HZ)]
    try:
        code = cli.main(["diagnose", "--recording", str(files["faulty"]), *speed, *extra])
    except SystemExit as exit_:
        code = exit_.code
    err = capsys.readouterr().err.strip()
    assert message in err
    assert code == 2 or (code == 1 and len(err.splitlines()) == 1)  # a usage error: usage too


def test_a_record_shorter_than_a_window_and_a_table_rate_contradicted(files, capsys):
    assert cli.main(["diagnose", "--recording", str(files["short"]),
                     "--rpm", str(60 * SHAFT_HZ)]) == 1
    err = capsys.readouterr().err
    assert "lasts 0.5 s, shorter than one window of 1 s: give --window of at most 0.5 s" in err
    assert cli.main(["diagnose", "--recording", str(files["no speed"]), "--rpm", "1797",
                     "--fs", "48000"]) == 1
    assert "sampled at 12000 Hz (the CWRU table" in capsys.readouterr().err
