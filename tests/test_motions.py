import numpy as np
import pytest

from gluondiag.robot import GLUON_6L3
from gluondiag.robot.motions import (
    MOTIONS, Motion, Move, Trajectory, constant_speed, from_waypoints, motion,
)


@pytest.mark.parametrize("motion_id", [1, 2])
def test_planned_motions_stay_within_joint_speed_and_acceleration_limits(motion_id):
    trajectory = motion(motion_id)
    assert trajectory.duration == 10.0 and trajectory.q.shape == (10001, 6)
    trajectory.check_limits(GLUON_6L3)
    speed, accel = MOTIONS[motion_id].peak_rates()
    np.testing.assert_allclose(np.abs(trajectory.qd).max(axis=0), speed, rtol=1e-3)
    assert np.all(accel <= GLUON_6L3.qdd_max)


@pytest.mark.parametrize("motion_id", [1, 2])
def test_every_joint_moves_at_some_time(motion_id):
    travel = np.ptp(motion(motion_id).q, axis=0)
    assert np.all(travel >= np.deg2rad(25))


@pytest.mark.parametrize("motion_id", [1, 2])
def test_motions_are_periodic_and_smooth_across_the_wrap(motion_id):
    fs = 2000.0
    trajectory = motion(motion_id, fs=fs, cycles=3)
    assert trajectory.is_periodic()
    assert trajectory.duration == 30.0
    one = motion(motion_id, fs=fs)
    np.testing.assert_allclose(trajectory.q[40000:], one.q, atol=1e-12)
    # derivatives are the derivatives (checked through both wraps), and q̈ has no jumps: its
    # sample-to-sample change is bounded by a finite jerk (quintic blends: jerk <= 60 Δ/T³)
    dt, max_jerk = 1.0 / fs, 60.0
    np.testing.assert_allclose(np.gradient(trajectory.q, dt, axis=0)[1:-1], trajectory.qd[1:-1],
                               atol=1e-4)
    np.testing.assert_allclose(np.gradient(trajectory.qd, dt, axis=0)[1:-1], trajectory.qdd[1:-1],
                               atol=max_jerk * dt / 2)
    assert np.abs(np.diff(trajectory.qdd, axis=0)).max() < max_jerk * dt


def test_repeat_of_a_sampled_cycle_equals_sampling_more_cycles():
    np.testing.assert_allclose(motion(2).repeat(2).q, motion(2, cycles=2).q, atol=1e-12)
    with pytest.raises(ValueError, match="periodic"):
        constant_speed(2, 0.5, 1.0).repeat(2)


def test_a_cycle_sampled_from_a_later_start_is_the_same_cycle_rolled():
    fs, start = 1000.0, 3.217
    rolled = MOTIONS[1].sample(fs=fs, start=start)
    assert rolled.t[0] == 0.0 and rolled.duration == MOTIONS[1].period and rolled.is_periodic()
    whole = MOTIONS[1].sample(fs=fs, cycles=2)
    for name in ("q", "qd", "qdd"):
        np.testing.assert_allclose(getattr(rolled, name)[:-217],
                                   getattr(whole, name)[3217:3217 + rolled.t.size - 217],
                                   atol=1e-12)
    lead = MOTIONS[1].evaluate([start])[0][0]
    np.testing.assert_allclose(rolled.q[0], lead, atol=0)


@pytest.mark.parametrize("start, message", [
    (-0.1, "start must be in"), (10.0, "start must be in"), (float("nan"), "start must be in")])
def test_a_start_outside_the_cycle_is_refused(start, message):
    with pytest.raises(ValueError, match=message):
        MOTIONS[1].sample(start=start)


def test_a_motion_that_does_not_repeat_starts_at_its_beginning():
    once = Motion("once", (0.0,) * 6, (Move(1, 0.0, 1.0, 0.5),), 2.0, cyclic=False)
    with pytest.raises(ValueError, match="not cyclic"):
        once.sample(start=0.5)


def test_constant_speed_motion_ramps_smoothly_then_holds_speed():
    trajectory = constant_speed(3, speed=1.2, duration=2.0, fs=1000.0, ramp=0.5)
    qd = trajectory.qd[:, 2]
    assert qd[0] == 0.0 and np.all(qd[500:] == pytest.approx(1.2))
    np.testing.assert_allclose(np.gradient(trajectory.q[:, 2], 1e-3)[1:-1], qd[1:-1], atol=1e-5)
    assert trajectory.q[-1, 2] - trajectory.q[0, 2] == pytest.approx(1.2 * (2.0 - 0.25))
    others = np.delete(trajectory.q, 2, axis=1)
    assert np.all(others == 0.0)
    steady = constant_speed(1, speed=-0.8, duration=1.0)
    assert np.all(steady.qd[:, 0] == -0.8) and np.all(steady.qdd == 0)


def test_waypoint_motion_passes_through_its_waypoints_at_rest():
    times = [0.0, 1.0, 2.5, 4.0]
    points = np.deg2rad([[0, 0, 0, 0, 0, 0], [30, 20, -40, 10, 0, 90],
                         [-20, 20, -10, 0, 30, 0], [0, 0, 0, 0, 0, 0]])
    trajectory = from_waypoints(times, points, fs=100.0, cyclic=True)
    for time, point in zip(times, points):
        k = int(round(time * 100))
        np.testing.assert_allclose(trajectory.q[k], point, atol=1e-12)
        np.testing.assert_allclose(trajectory.qd[k], 0.0, atol=1e-12)
    assert trajectory.is_periodic()
    trajectory.check_limits()


def test_trajectory_from_sampled_positions_differentiates_them():
    t = np.linspace(0.0, 2.0, 401)
    q = np.outer(np.sin(np.pi * t), np.linspace(0.1, 0.6, 6))
    trajectory = Trajectory.from_positions(t, q)
    expected_qd = np.outer(np.pi * np.cos(np.pi * t), np.linspace(0.1, 0.6, 6))
    np.testing.assert_allclose(trajectory.qd, expected_qd, atol=1e-4)
    assert trajectory.fs == pytest.approx(200.0)


@pytest.mark.parametrize("call, message", [
    (lambda: motion(3), "unknown motion id 3"),
    (lambda: motion(True), "unknown motion id"),
    (lambda: motion(1, fs=0.0), "fs must be a positive"),
    (lambda: motion(1, cycles=0), "cycles must be a positive integer"),
    (lambda: constant_speed(7, 1.0, 1.0), "joint must be an integer in 1..6"),
    (lambda: constant_speed(2, 5.0, 1.0), "exceeds joint 2's limit"),
    (lambda: constant_speed(2, 1.5, 3.0), "joint 2 angle"),
    (lambda: from_waypoints([0, 1], np.zeros((3, 6))), "need times"),
    (lambda: from_waypoints([1, 0], np.zeros((2, 6))), "strictly increasing"),
    (lambda: from_waypoints([0, 1], [[0] * 6, [1] * 6], cyclic=True), "not at its start"),
    (lambda: Motion("m", (0.0,) * 6, (Move(1, 0, 2, 1.0), Move(1, 1, 3, 0.0)), 4.0), "overlaps"),
    (lambda: Motion("m", (0.0,) * 6, (Move(9, 0, 1, 0.0),), 4.0), "joints 1..6"),
    (lambda: Trajectory([0, 1], np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6))), "shape"),
    (lambda: Trajectory([0, 0], np.zeros((2, 6)), np.zeros((2, 6)), np.zeros((2, 6))),
     "strictly increasing"),
])
def test_bad_motion_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_check_limits_names_the_joint_and_time():
    t = np.linspace(0, 1, 11)
    q = np.zeros((11, 6))
    qd = np.zeros((11, 6))
    qd[5, 4] = 10.0
    with pytest.raises(ValueError, match=r"joint 5 speed 10 rad/s at t = 0.5 s"):
        Trajectory(t, q, qd, np.zeros((11, 6))).check_limits()
