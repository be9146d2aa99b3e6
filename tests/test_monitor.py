"""gluondiag.monitor, `gluondiag monitor`, and the FMU's fault onset that switches faults on."""

import re

import numpy as np

from gluondiag.channels import ACCELEROMETERS
import pytest

from gluondiag import cli, labels, persist
from gluondiag.cli import monitor as monitor_cli
from gluondiag.data.windows import sliding_windows
from gluondiag.features import EnvelopeDemodulator
from gluondiag.inference import InputSpec
from gluondiag.monitor import model_input, monitor
from gluondiag.pipeline import TwoStageDiagnoser, make_baseline
from gluondiag.plant import Scenario, simulate
from gluondiag.robot import constant_speed
from plant_helpers import vibration_rms

JOINT, SPEED = 3, 1.5  # rad/s, as in test_plant_physics: joint 3 turns throughout
POSE = np.deg2rad([0.0, 30.0, -60.0, 0.0, 30.0, 0.0])
FS, WINDOW = 10_000.0, 1000  # 0.1 s windows
ONSET_S = 0.5


def turning_joint(duration=1.0):
    return constant_speed(JOINT, SPEED, duration, fs=1000.0, pose=POSE)


def joint_faults(code):
    faults = [0] * 6
    faults[JOINT - 1] = code
    return tuple(faults)


@pytest.fixture(scope="module")
def training_windows():
    """Windows of 1 s runs with joint 3 healthy, IF and OFY (19 windows each)."""
    X, Y = [], []
    for code in (0, 1, 3):
        signals = simulate(Scenario(motion=turning_joint(), faults=joint_faults(code), seed=code))
        windows = sliding_windows(signals.acc, WINDOW, WINDOW // 2)
        X.append(windows)
        Y.append(np.tile(joint_faults(code), (len(windows), 1)))
    return np.concatenate(X).astype(np.float32), np.concatenate(Y)


def diagnoser(fs=FS):
    return TwoStageDiagnoser(locator=make_baseline("nbc"), typer=make_baseline("nbc"), fs=fs)


@pytest.fixture(scope="module")
def model(training_windows):
    return diagnoser().fit(*training_windows)


@pytest.fixture(scope="module")
def artifact(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("monitor") / "model.zip"
    persist.save(model, path)
    return path


@pytest.fixture
def gluondiag_main(monkeypatch):
    """``gluondiag.cli.main`` with the monitor command registered (until the lead adds it)."""
    if monitor_cli not in cli.COMMAND_GROUPS:
        monkeypatch.setattr(cli, "COMMAND_GROUPS", (*cli.COMMAND_GROUPS, monitor_cli))
    return cli.main


def test_model_input_comes_from_the_manifest_or_the_estimator(model, artifact):
    expected = InputSpec(fs=FS, n_steps=WINDOW, n_channels=6, channels=ACCELEROMETERS)
    assert model_input(artifact) == expected and model_input(model) == expected


def test_updates_come_every_hop_with_six_states_and_the_latency(artifact):
    run = Scenario(motion=turning_joint(), duration=1.0, faults=joint_faults(3),
                   fault_onset=ONSET_S, seed=9)
    updates = list(monitor(artifact, run, hop=0.1))
    np.testing.assert_allclose([u.time for u in updates], np.arange(1, 11) / 10)
    for update in updates:
        assert update.states.shape == (6,) and len(update.names) == 6
        assert set(update.names) <= {fault.short for fault in labels.FAULT_TYPES}
        assert 0 < update.latency_ms < 1000 and update.step_ms > 0
        assert update.truth.tolist() == list(joint_faults(3 if update.time >= ONSET_S else 0))
    # the model is tiny but the fault is plain: every joint healthy before the onset, the
    # faulty one found with its type after it (once a window holds the fault), no other
    faulty = ["OFY" if j == JOINT else "Norm" for j in range(1, 7)]
    assert [u.names for u in updates if u.time < ONSET_S] == [["Norm"] * 6] * 4
    assert [u.names for u in updates if u.time >= ONSET_S + 0.1] == [faulty] * 5


@pytest.mark.parametrize("faults, expected", [
    ("3=IF", ["Norm", "Norm", "IF", "Norm", "Norm", "Norm"]), ("Norm", ["Norm"] * 6)])
def test_a_per_joint_diagnoser_combines_the_cycles_it_has_seen(joint_model, faults, expected):
    """The order-tracking diagnoser (4 s windows with the angles) judges each hop from every
    whole window so far: the faulty joint with its type, no false alarm."""
    run = Scenario(motion=1, duration=12.0, faults=faults, seed=5)
    updates = list(monitor(joint_model, run, hop=4.0))
    assert [u.verdict.n_windows.max() for u in updates] == [1, 2, 3]
    assert [u.names for u in updates] == [expected] * 3


def test_realtime_paces_each_diagnosis_at_its_simulated_time(model):
    run = Scenario(motion=turning_joint(0.5), duration=0.5, seed=1)
    updates = list(monitor(model, run, hop=0.25, realtime=True))
    assert [u.time for u in updates] == [0.25, 0.5]
    assert all(u.wall_s >= u.time for u in updates)


def test_fault_onset_switches_the_impacts_on_in_the_plant():
    """Before the onset the run is the healthy one; after it, the faulty one (once the
    housing's ringing from the first impacts settles, ~50 ms)."""
    runs = {onset: simulate(Scenario(motion=turning_joint(), faults=joint_faults(3),
                                     fault_onset=onset, seed=4))
            for onset in (0.0, ONSET_S, 2.0)}  # always faulty, switched on, never (healthy)
    level = lambda onset, start, stop: vibration_rms(  # noqa: E731
        runs[onset].acc[int(start * FS):int(stop * FS)], FS)[JOINT - 1]
    before, after = (0.1, ONSET_S), (ONSET_S + 0.05, 1.0)
    assert level(ONSET_S, *before) == pytest.approx(level(2.0, *before), rel=1e-6)
    assert level(ONSET_S, *after) == pytest.approx(level(0.0, *after), rel=1e-3)
    assert level(ONSET_S, *after) > 2.5 * level(2.0, *after)
    assert level(0.0, *before) > 2.5 * level(2.0, *before)
    np.testing.assert_array_equal(runs[ONSET_S].acc[:int(ONSET_S * FS)],
                                  runs[2.0].acc[:int(ONSET_S * FS)])


def test_cli_prints_a_readable_line_per_hop(artifact, gluondiag_main, capsys):
    assert gluondiag_main(["monitor", "--model", str(artifact), "--motion", "1", "--fault",
                           "3=IF", "--fault-at", "1.5", "--duration", "2", "--hop", "0.25"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("monitoring motion 1 for 2 s, faults 3=IF from 1.5 s")
    assert lines[1].split() == ["time", "[s]", "J1", "J2", "J3", "J4", "J5", "J6", "truth",
                                "windows", "predict", "[ms]"]
    rows = [line.split() for line in lines[2:-1]]
    assert [float(row[0]) for row in rows] == [0.25 * k for k in range(1, 9)]
    for row in rows:
        assert len(row) == 10 and float(row[-1]) > 0 and row[8] == "1"
        assert row[7] == ("3=IF" if float(row[0]) >= 1.5 else "Norm")
    assert "x real time" in lines[-1] and "predict latency median" in lines[-1]


def test_cli_stores_one_verdict_per_window_and_history_trends_them(joint_model, tmp_path,
                                                                     capsys):
    """Updates every 2 s of 4 s windows: the windows that do not overlap (4, 8, 12 s) are
    stored, at the robot's operating hours, with the width and the model's false-alarm rate; a
    second run goes on from the last stored hour; `history` reads them back."""
    from gluondiag.health.store import HealthStore

    store = tmp_path / "health.db"
    base = ["monitor", "--model", str(joint_model), "--duration", "12", "--hop", "2", "--fault",
            "3=IF", "--seed", "5", "--store", str(store), "--robot", "cell-7"]
    assert cli.main([*base, "--hours", "100"]) == 0
    assert "stored 3 verdicts of robot cell-7" in capsys.readouterr().out
    assert cli.main(base) == 0
    with HealthStore(store, create=False) as health:
        history = health.history("cell-7", joint=3)
        hours, orders, level = health.spectrum("cell-7", 3)  # the last window's
    assert hours == pytest.approx(100 + 24 / 3600) and len(orders) == len(level) > 100
    start = 100 + 12 / 3600
    expected = [100 + t / 3600 for t in (4, 8, 12)] + [start + t / 3600 for t in (4, 8, 12)]
    assert [v.hours for v in history] == pytest.approx(expected)
    assert {v.state for v in history} == {"IF"} and {v.false_alarm_rate for v in history} == {0.02}
    assert all(v.width_low_mm <= v.width_mm <= v.width_high_mm for v in history)
    capsys.readouterr()
    assert cli.main(["history", "--store", str(store), "--robot", "cell-7"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("J")]
    assert [row[0] for row in rows] == [f"J{j}" for j in range(1, 7)]
    assert rows[2][1:3] == ["6", "IF"] and rows[0][2] == "Norm"


def test_fleet_simulates_robots_whose_spall_grows_into_the_store(joint_model, tmp_path,
                                                                   capsys):
    """Two robots for half a day, both with a spall that starts and grows: three windows each
    (one every 4 h), the failing joints' true widths rising, their verdicts stored."""
    from gluondiag.health import HealthStore, draw_fleet

    store = tmp_path / "fleet.db"
    assert cli.main(["fleet", "--model", str(joint_model), "--robots", "2", "--days", "0.5",
                     "--failing", "1", "--seed", "2", "--store", str(store), "-q"]) == 0
    out = capsys.readouterr().out
    plans = draw_fleet(2, 0.5, failing=1.0, seed=2)
    assert all(f"{plan.robot} J{plan.joint} {plan.fault}" in out for plan in plans)
    stored = []
    with HealthStore(store, create=False) as health:
        assert health.robots() == [plan.robot for plan in plans]
        for plan in plans:
            history = health.history(plan.robot)
            assert [v.hours for v in history[::6]] == list(plan.sample_hours())
            spectra = [health.spectrum(plan.robot, joint) for joint in range(1, 7)]
            stored.extend(s[0] - plan.sample_hours()[-1] for s in spectra if s is not None)
    assert stored and set(stored) == {0.0}  # the last windows' (of the joints that turn)
    for plan in plans:
        widths = plan.width_m(plan.sample_hours())
        assert np.all(np.diff(widths[widths > 0]) > 0) and widths[-1] > 0


def test_cli_reports_the_overall_real_time_factor_beside_the_plants(artifact, gluondiag_main,
                                                                     capsys):
    assert gluondiag_main(["monitor", "--model", str(artifact), "--duration", "0.5"]) == 0
    last = capsys.readouterr().out.splitlines()[-1]
    simulated, wall = (float(v) for v in re.findall(r"simulated ([\d.]+) s in ([\d.]+) s", last)[0])
    overall, plant = (float(v) for v in re.findall(r"\(([\d.]+)x real time; the plant alone "
                                                    r"([\d.]+)x\)", last)[0])
    # the wall time is printed to 10 ms, the factors to 0.1
    assert simulated / (wall + 0.005) - 0.05 <= overall <= simulated / (wall - 0.005) + 0.05
    assert plant >= overall


def test_cli_warns_of_an_onset_past_the_end_and_of_a_diagnosis_slower_than_the_hop(
        artifact, gluondiag_main, capsys):
    assert gluondiag_main(["monitor", "--model", str(artifact), "--fault", "3=IF", "--fault-at",
                           "99", "--duration", "0.1003", "--hop", "0.0001"]) == 0
    err = capsys.readouterr().err
    assert "--fault-at 99 s is at or past the end of the run (0.1003 s)" in err
    assert "longer than the hop (0.1 ms): at real time it cannot keep up" in err


def test_cli_help_has_an_example(gluondiag_main, capsys):
    with pytest.raises(SystemExit):
        gluondiag_main(["monitor", "--help"])
    assert "  gluondiag monitor --model model.zip --fault 3=IF --fault-at 2" in capsys.readouterr().out


@pytest.fixture(scope="module")
def bad_artifacts(training_windows, tmp_path_factory):
    """Artifacts the monitor must refuse: other rate, other channels, not per joint, not one."""
    X, Y = training_windows
    folder = tmp_path_factory.mktemp("bad")
    persist.save(diagnoser(fs=20_000.0).fit(X, Y), folder / "rate.zip")
    persist.save(EnvelopeDemodulator(band=(1500.0, 4500.0), fs=FS).fit(X[:, :, :3]),
                 folder / "channels.zip")
    persist.save(make_baseline("nbc").fit(X, Y[:, JOINT - 1]), folder / "stage1.zip")
    (folder / "text.zip").write_text("not an artifact")
    return folder


@pytest.mark.parametrize("args, message", [
    (["--model", "{bad}/missing.zip"], "No such file"),
    (["--model", "{bad}/text.zip"], "is not a gluondiag artifact"),
    (["--model", "{bad}/rate.zip", "--fs", "10000"], "trained on windows sampled at 20000 Hz"),
    (["--model", "{bad}/channels.zip"], "x 3 channels at 10000 Hz (0.1 s), but the FMU gives the 6 joints"),
    (["--model", "{bad}/stage1.zip", "--duration", "0.5"], "not one fault code per joint"),
    (["--fault", "9=IF"], "outside 1-6"),
    (["--fault", "3=XX"], "unknown fault type"),
    (["--fault", "3=IF", "--fault-at", "-1"], "fault onsets must be finite and >= 0"),
    (["--fault-at", "1"], "--fault-at needs a faulty joint"),
    (["--duration", "1", "--hop", "2"], "hop must be positive and at most the duration"),
    (["--duration", "0.05", "--hop", "0.05"], "shorter than the model's window"),
])
def test_cli_bad_input_exits_1_with_one_line(args, message, artifact, bad_artifacts,
                                             gluondiag_main, capsys):
    args = [a.format(bad=bad_artifacts) for a in args]
    argv = ["monitor", *([] if "--model" in args else ["--model", str(artifact)]), *args]
    assert gluondiag_main(argv) == 1
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
