"""Robot programs: random programs inside the limits, speed overrides and controller logs."""

import numpy as np
import pytest

from gluondiag.robot import GLUON_6L3, motion, random_program, read_program, write_program
from gluondiag.robot.motions import MOTION_1, Motion, Trajectory
from gluondiag.robot.programs import from_log


def _revolutions(trajectory: Trajectory) -> np.ndarray:
    return np.abs(np.diff(trajectory.q, axis=0)).sum(axis=0) * GLUON_6L3.gear_ratio / (2 * np.pi)


@pytest.mark.parametrize("seed", range(12))
def test_random_programs_stay_inside_the_limits_and_repeat_smoothly(seed):
    program = random_program(seed)
    assert program.cyclic and 4.0 <= program.period <= 60.0
    trajectory = program.sample(fs=500.0, cycles=2)
    trajectory.check_limits()
    assert trajectory.is_periodic()
    margin = 0.1 * (GLUON_6L3.q_max - GLUON_6L3.q_min)
    assert np.all(trajectory.q >= GLUON_6L3.q_min + margin - 1e-12)
    assert np.all(trajectory.q <= GLUON_6L3.q_max - margin + 1e-12)
    assert np.any(_revolutions(trajectory) > 5.0)   # something turns


def test_random_programs_are_seeded_and_varied():
    assert random_program(3) == random_program(3)
    programs = [random_program(seed) for seed in range(40)]
    assert len({p.period for p in programs}) == 40
    peak = np.array([p.peak_rates()[0] / GLUON_6L3.qd_max for p in programs])
    moving = peak > 0
    # joints that rest, slow moves and moves near the speed limit, several joints at once
    assert 0.05 < np.mean(~moving) < 0.4
    assert peak[moving].min() < 0.3 and peak.max() > 0.9
    overlaps = 0
    for p in programs:
        spans = sorted((m.start, m.end) for m in p.moves)
        overlaps += sum(b[0] < a[1] for a, b in zip(spans, spans[1:]))
    assert overlaps > 40
    # cycles drawn log-uniformly: as many of 4-8 s (repeating within a 10 s window) as of 30-60 s
    periods = np.array([random_program(seed).period for seed in range(300)])
    assert periods.min() >= 4.0 and periods.max() <= 60.0
    assert 0.17 < np.mean(periods <= 8.0) < 0.35 and 0.17 < np.mean(periods >= 30.0) < 0.35


def test_random_program_options_and_bad_values():
    still = random_program(5, rest_probability=0.0, period=20.0)
    assert still.period == 20.0 and len({m.joint for m in still.moves}) == 6
    slow = random_program(5, speed_fraction=(0.1, 0.2), period=30.0)
    assert np.all(slow.peak_rates()[0] <= 0.2 * GLUON_6L3.qd_max + 1e-9)
    for kwargs, match in (({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
                          ({"seed": 0, "period": 0.2}, "period"),
                          ({"seed": 0, "speed_fraction": (0.5, 1.5)}, "speed_fraction"),
                          ({"seed": 0, "period_range": (10.0, 5.0)}, "period_range"),
                          ({"seed": 0, "rest_probability": 1.0}, "rest_probability"),
                          ({"seed": 0, "max_moves": 0}, "max_moves"),
                          ({"seed": 0, "margin": 0.5}, "margin")):
        with pytest.raises(ValueError, match=match):
            random_program(**kwargs)


def test_a_program_description_round_trips():
    program = random_program(11)
    assert Motion.from_description(program.describe()) == program
    assert Motion.from_description(MOTION_1.describe()) == MOTION_1


def test_speed_override_stretches_time_and_keeps_the_path():
    half = MOTION_1.at_speed(0.5)
    assert half.period == 20.0 and MOTION_1.at_speed(1.0) is MOTION_1
    np.testing.assert_allclose(half.peak_rates()[0], 0.5 * MOTION_1.peak_rates()[0])
    np.testing.assert_allclose(half.sample(fs=50.0).q, MOTION_1.sample(fs=100.0).q, atol=1e-12)
    sampled = motion(1, fs=200.0).at_speed(0.5)
    assert sampled.duration == pytest.approx(20.0)
    np.testing.assert_allclose(sampled.qd, 0.5 * motion(1, fs=200.0).qd)
    np.testing.assert_allclose(sampled.qdd, 0.25 * motion(1, fs=200.0).qdd)
    for bad in (0.0, 1.2, -0.5, float("nan"), True, "fast"):
        with pytest.raises(ValueError, match="override"):
            MOTION_1.at_speed(bad)
        with pytest.raises(ValueError, match="override"):
            sampled.at_speed(bad)


def test_a_controller_log_reads_back_as_the_program(tmp_path):
    truth = random_program(2, period=12.0).sample(fs=1000.0)
    path = tmp_path / "log.csv"
    write_program(path, truth, every=4)   # a 250 Hz controller log
    trajectory = read_program(path, fs=1000.0)
    assert trajectory.is_periodic() and trajectory.duration == pytest.approx(12.0)
    np.testing.assert_allclose(trajectory.q, truth.q, atol=2e-4)
    speed_scale = np.abs(truth.qd).max()
    assert np.abs(trajectory.qd - truth.qd).max() < 0.02 * speed_scale
    assert np.sqrt(np.mean((trajectory.qdd - truth.qdd) ** 2)) < 0.1 * np.abs(truth.qdd).max()
    assert np.all(np.isclose(trajectory.repeat(2).q[12000:], trajectory.q))


def test_a_log_in_degrees_without_a_header_and_not_a_cycle(tmp_path):
    t = np.linspace(0.0, 2.0, 401)
    q = np.zeros((t.size, 6))
    q[:, 3] = 20.0 * t   # 20 deg/s on joint 4, not back at its start
    path = tmp_path / "deg.csv"
    np.savetxt(path, np.column_stack([t, q]), delimiter=",")
    trajectory = read_program(path, degrees=True)
    assert not trajectory.is_periodic()
    np.testing.assert_allclose(trajectory.qd[50:-50, 3], np.deg2rad(20.0), rtol=1e-6)


def _log(tmp_path, q, t=None, name="log.csv"):
    t = np.arange(len(q)) * 0.004 if t is None else t
    path = tmp_path / name
    np.savetxt(path, np.column_stack([t, q]), delimiter=",", header="time,q1,q2,q3,q4,q5,q6",
               comments="")
    return path


def test_bad_controller_logs_are_one_clear_error(tmp_path):
    rest = np.zeros((200, 6))
    past = rest.copy()
    past[:, 2] = np.linspace(2.3, 2.6, 200)    # joint 3 beyond its 140 deg (2.44 rad) range
    with pytest.raises(ValueError, match=r"joint 3 angle .* at t = .* outside"):
        read_program(_log(tmp_path, past))
    jump = rest.copy()
    jump[100:, 5] = 1.0                         # a step of 1 rad in 4 ms
    with pytest.raises(ValueError, match=r"joint 6 jumps by 1 rad between t = 0.396 s"):
        read_program(_log(tmp_path, jump))
    nan = rest.copy()
    nan[50, 1] = np.nan
    with pytest.raises(ValueError, match=r"joint 2 is not a number in row 51"):
        read_program(_log(tmp_path, nan))
    with pytest.raises(ValueError, match="at least 8 rows, got 5"):
        read_program(_log(tmp_path, rest[:5]))
    with pytest.raises(ValueError, match="times must increase"):
        read_program(_log(tmp_path, rest, t=np.r_[np.arange(100), np.arange(100)] * 0.01))
    fast = rest.copy()
    fast[:, 0] = 0.24 * np.sin(np.arange(200) * 0.004 * 2 * np.pi * 2.0)  # 3 rad/s peak
    with pytest.raises(ValueError, match=r"joint 1 speed .* outside"):
        read_program(_log(tmp_path, fast))
    text = tmp_path / "text.csv"
    text.write_text("time,q1,q2,q3,q4,q5,q6\n" + "0,0,0,0,0,0,x\n" * 10)
    with pytest.raises(ValueError, match="row 1 is not numbers"):
        read_program(text)
    short = tmp_path / "short.csv"
    short.write_text("0,0,0,0\n" * 10)
    with pytest.raises(ValueError, match="row 1 has 4 columns"):
        read_program(short)
    with pytest.raises(ValueError, match="cannot read"):
        read_program(tmp_path / "missing.csv")
    with pytest.raises(ValueError, match=r"need times \(m,\) and angles"):
        from_log(np.arange(10.0), np.zeros((10, 5)))
