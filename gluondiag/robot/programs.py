"""Robot programs beyond the paper's two motions: random programs and controller logs.

A robot in a plant runs whatever program its owner wrote. Two sources here, besides
:func:`~gluondiag.robot.motions.from_waypoints`:

- :func:`random_program`: a seeded program inside the planning limits: a cycle of a few
  seconds to a minute in which each joint rests or makes a few rest-to-rest moves, slow and
  fast, several joints at once, back to its start pose at the end (so it repeats smoothly).
- :func:`read_program`: a controller's log of ``time, q[1..6]`` (CSV), resampled to a uniform
  rate, smoothed and differentiated (Savitzky-Golay) for the speeds and accelerations, and
  checked: too few rows, NaN, a jump between two rows and a joint past its range, speed or
  acceleration limit each raise one ``ValueError`` that names the joint and the time.

Both give what the plant takes: a :class:`~gluondiag.robot.motions.Motion` (``.sample()``) or a
:class:`~gluondiag.robot.motions.Trajectory`; ``at_speed`` of either plays it at a speed
override.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

from .motions import QUINTIC_PEAK_ACCEL, QUINTIC_PEAK_SPEED, Motion, Move, Trajectory
from .params import GLUON_6L3, Robot

PERIOD_RANGE_S = (4.0, 60.0)
"""Cycle lengths [s] that :func:`random_program` draws from by default."""
SPEED_FRACTION_RANGE = (0.1, 1.0)
"""Peak speed of a move as a share of the joint's planning limit, drawn per move."""
MIN_MOVE_S = 0.3
SECONDS_PER_MOVE = 2.5  # random_program's default: at most one move of a joint per 2.5 s
LIMIT_USE = 0.999  # moves plan to just inside the limits, so that rounding never crosses them
FILL = 0.9  # the moves of a joint take at most this share of the cycle
MIN_LOG_ROWS = 8
JUMP_FACTOR = 2.0  # a step between two log rows faster than this × the speed limit is a jump
LOG_SMOOTHING_S = 0.02  # Savitzky-Golay window of a controller log [s]
CYCLE_CLOSURE_RAD = 1e-3  # a log whose ends meet this closely is one cycle of a program


def random_program(seed: int, *, period: float | None = None,
                   period_range=PERIOD_RANGE_S, speed_fraction=SPEED_FRACTION_RANGE,
                   rest_probability: float = 0.1, max_moves: int | None = None,
                   synchronized: float = 0.5, margin: float = 0.1,
                   robot: Robot = GLUON_6L3) -> Motion:
    """A seeded random program: one cycle of rest-to-rest joint moves inside the limits.

    Each joint rests the whole cycle with probability ``rest_probability`` (at least one joint
    moves). The others move in one of two styles, drawn per program:

    - synchronized (probability ``synchronized``), as a controller plays point-to-point
      moves: 1 to ``max_moves`` segments to random waypoints and one back to the start pose,
      in each of which a random subset of the joints moves, all of them starting and stopping
      together (so their speeds stay in proportion), with random dwells between segments;
    - independent: each joint makes 1 to ``max_moves`` moves to random targets and one back,
      with random rests between them, on its own schedule, so several joints often move at
      once at unrelated speeds.

    Each move (or segment) peaks at a share drawn from ``speed_fraction`` of the speed limit
    of its slowest joint (or less, where the acceleration limit keeps a short move slower);
    where the moves would not fit in the cycle their targets come closer to the start pose.
    No target comes closer than ``margin`` × the joint's range to its ends.

    Parameters
    ----------
    seed : int
        Everything random follows from it.
    period : float, optional
        Cycle length [s]; default: drawn from ``period_range``. Rounded to 1 ms.
    period_range : (float, float)
        Range [s] the period is drawn from, log-uniformly (as many cycles of 4-8 s as of 30-60
        s: short programs repeat within a window, as motions 1 and 2 do).
    speed_fraction : (float, float)
        Range of each move's peak speed, as a share of the joint's speed limit, in (0, 1].
    rest_probability : float
        Probability that a joint rests the whole cycle, in [0, 1).
    max_moves : int or None
        Most moves (segments) away from the start pose per cycle (then one back); None: one
        per ``SECONDS_PER_MOVE`` of the cycle, at least 2 (a long program does more, it does
        not rest longer).
    synchronized : float
        Probability, in [0, 1], that the program's joints move in synchronized segments.
    margin : float
        Share of each joint's range kept free at both ends, in [0, 0.5).
    robot : Robot

    Returns
    -------
    Motion
        Cyclic, named ``"random program <seed>"``; ``.sample(fs)`` gives its Trajectory.

    Examples
    --------
    >>> program = random_program(7, period=12.0)
    >>> program.period, program.cyclic
    (12.0, True)
    >>> trajectory = program.sample(fs=100.0)
    >>> trajectory.check_limits()             # inside the planning limits
    >>> bool(np.all(np.abs(trajectory.q[0] - trajectory.q[-1]) < 1e-12))  # one whole cycle
    True
    """
    _check_seed(seed)
    rng = np.random.default_rng(seed)
    low_period, high_period = _check_range(period_range, "period_range", minimum=1.0)
    low_speed, high_speed = _check_range(speed_fraction, "speed_fraction", minimum=1e-3)
    if high_speed > 1.0:
        raise ValueError(f"speed_fraction must lie in (0, 1], got {speed_fraction}")
    if not 0.0 <= rest_probability < 1.0:
        raise ValueError(f"rest_probability must be in [0, 1), got {rest_probability!r}")
    if max_moves is not None and (isinstance(max_moves, bool)
                                  or not isinstance(max_moves, (int, np.integer))
                                  or max_moves < 1):
        raise ValueError(f"max_moves must be a positive integer or None, got {max_moves!r}")
    if not 0.0 <= margin < 0.5:
        raise ValueError(f"margin must be in [0, 0.5), got {margin!r}")
    if not 0.0 <= synchronized <= 1.0:
        raise ValueError(f"synchronized must be in [0, 1], got {synchronized!r}")
    period = float(np.exp(rng.uniform(np.log(low_period), np.log(high_period)))) \
        if period is None else float(period)
    period = round(period, 3)
    if not (np.isfinite(period) and period >= 2 * MIN_MOVE_S):
        raise ValueError(f"period must be at least {2 * MIN_MOVE_S:g} s, got {period!r}")
    if max_moves is None:
        max_moves = max(2, int(np.ceil(period / SECONDS_PER_MOVE)))
    n = robot.n_joints
    low = robot.q_min + margin * (robot.q_max - robot.q_min)
    high = robot.q_max - margin * (robot.q_max - robot.q_min)
    home = rng.uniform(low, high)
    moving = rng.random(n) >= rest_probability
    if not moving.any():
        moving[rng.integers(n)] = True
    limits = (robot.qd_max * LIMIT_USE, robot.qdd_max * LIMIT_USE)
    if rng.random() < synchronized:
        moves = _segment_moves(rng, moving, home, low, high, period, max_moves,
                               (low_speed, high_speed), limits)
    else:
        moves = []
        for j in np.flatnonzero(moving).tolist():
            moves += _joint_moves(rng, j, home[j], low[j], high[j], period, max_moves,
                                  (low_speed, high_speed), (limits[0][j], limits[1][j]))
    return Motion(name=f"random program {seed}", home=tuple(float(a) for a in home),
                  moves=tuple(moves), period=period)


def _joint_moves(rng, j: int, home: float, low: float, high: float, period: float,
                 max_moves: int, speed_fraction, limits) -> list[Move]:
    """Moves of joint ``j`` (0-based): a few to random targets, one back home, each as fast
    as its drawn share of the speed limit allows, with random rests between them."""
    count = int(rng.integers(1, max_moves + 1))
    targets = np.append(rng.uniform(low, high, count), home)
    shares = rng.uniform(*speed_fraction, count + 1)
    path, durations = _fitted(targets[:, None], np.array([home]), shares, limits, period)
    starts = _starts(rng, durations, period)
    return [Move(j + 1, float(begin), float(begin + duration), float(target))
            for begin, duration, target in zip(starts, durations, path[:, 0])]


def _segment_moves(rng, moving, home, low, high, period: float, max_moves: int,
                   speed_fraction, limits) -> list[Move]:
    """Synchronized segments: in each, some joints go to a random waypoint together (one
    start, one end); the last takes every joint home."""
    count = int(rng.integers(1, max_moves + 1))
    taking_part = (rng.random((count, len(home))) < rng.uniform(0.5, 1.0)) & moving
    for j in np.flatnonzero(moving & ~taking_part.any(axis=0)):  # every moving joint moves
        taking_part[rng.integers(count), j] = True
    targets = np.vstack([home, rng.uniform(low, high, (count, len(home))), home])
    for k in range(1, count + 1):  # a joint that sits out a segment holds its angle
        targets[k] = np.where(taking_part[k - 1], targets[k], targets[k - 1])
    shares = rng.uniform(*speed_fraction, count + 1)
    path, durations = _fitted(targets[1:], home, shares, limits, period)
    starts = _starts(rng, durations, period)
    previous = np.vstack([home, path[:-1]])
    return [Move(j + 1, float(begin), float(begin + duration), float(path[k, j]))
            for k, (begin, duration) in enumerate(zip(starts, durations))
            for j in range(len(home)) if path[k, j] != previous[k, j]]


def _fitted(targets, home, shares, limits, period: float):
    """The waypoints (segments, joints), brought towards ``home`` until their moves fit in
    ``FILL`` of the cycle, and each segment's duration (set by its slowest joint)."""
    speed_limit, accel_limit = (np.broadcast_to(limit, home.shape) for limit in limits)
    scale = 1.0
    while True:
        path = home + scale * (targets - home)
        travel = np.abs(np.diff(np.vstack([home, path]), axis=0))
        durations = np.max([_durations(travel[:, j], shares, speed_limit[j], accel_limit[j])
                            for j in range(home.size)], axis=0)
        if durations.sum() <= FILL * period:
            return path, durations
        scale *= 0.8


def _starts(rng, durations, period: float) -> np.ndarray:
    """Start times of consecutive moves with random rests before, between and after them."""
    rests = rng.dirichlet(np.ones(durations.size + 1))[:-1] * (period - durations.sum())
    return np.cumsum(rests) + np.concatenate([[0.0], np.cumsum(durations)[:-1]])


def _durations(travel, shares, speed_limit: float, accel_limit: float) -> np.ndarray:
    """Durations [s] of quintic moves of ``travel`` [rad] peaking at ``shares`` of the speed
    limit, long enough for the acceleration limit and at least ``MIN_MOVE_S``."""
    return np.maximum.reduce([QUINTIC_PEAK_SPEED * travel / (shares * speed_limit),
                              np.sqrt(QUINTIC_PEAK_ACCEL * travel / accel_limit),
                              np.full(len(travel), MIN_MOVE_S)])


def read_program(path, *, fs: float = 1000.0, degrees: bool = False,
                 smoothing_s: float = LOG_SMOOTHING_S, robot: Robot = GLUON_6L3) -> Trajectory:
    """A program as a controller logs it: a CSV of ``time, q[1..6]``, as a Trajectory.

    The log is resampled to ``fs`` (cubic spline through the rows), smoothed and differentiated
    by a Savitzky-Golay filter of ``smoothing_s`` (cubic), which gives q, q̇ and q̈ consistently.
    A log whose last pose equals its first (within 1 mrad) is one cycle of a program: its
    small mismatch is spread over the cycle and the trajectory is periodic, so it can repeat.

    Parameters
    ----------
    path : path-like
        CSV file: a column of times [s] (strictly increasing) and one of angles per joint,
        an optional header row (any names).
    fs : float
        Rate of the trajectory [Hz].
    degrees : bool
        The angles are in degrees (default radians).
    smoothing_s : float
        Savitzky-Golay window [s]: longer smooths more (quantised encoders, jittered logs).
    robot : Robot
        Its limits are checked.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        Too few rows (fewer than 8), a row that is not numbers, NaN, times that do not
        increase, a jump between two rows (faster than twice the joint's speed limit) or a
        joint outside its range, speed or acceleration limit: the message names the joint,
        the time and the file.
    """
    path = Path(path)
    t, q = _read_log(path, robot.n_joints)
    if degrees:
        q = np.deg2rad(q)
    try:
        return from_log(t, q, fs=fs, smoothing_s=smoothing_s, robot=robot)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def from_log(t, q, *, fs: float = 1000.0, smoothing_s: float = LOG_SMOOTHING_S,
             robot: Robot = GLUON_6L3) -> Trajectory:
    """A Trajectory from logged times (m,) [s] and joint angles (m, 6) [rad]; see
    :func:`read_program`."""
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    n = robot.n_joints
    if t.ndim != 1 or q.shape != (t.size, n):
        raise ValueError(f"need times (m,) and angles (m, {n}), got {t.shape} and {q.shape}")
    if t.size < MIN_LOG_ROWS:
        raise ValueError(f"a program log needs at least {MIN_LOG_ROWS} rows, got {t.size}")
    bad = ~np.isfinite(q)
    if bad.any() or not np.all(np.isfinite(t)):
        row, joint = np.argwhere(bad)[0] if bad.any() else (int(np.argmin(np.isfinite(t))), -1)
        where = f"joint {joint + 1} " if joint >= 0 else "the time column "
        raise ValueError(f"{where}is not a number in row {row + 1} (t = {t[row]:.4g} s)")
    steps = np.diff(t)
    if np.any(steps <= 0):
        row = int(np.argmax(steps <= 0))
        raise ValueError(f"times must increase: row {row + 2} (t = {t[row + 1]:.4g} s) does "
                         f"not come after row {row + 1} (t = {t[row]:.4g} s)")
    rate = np.abs(np.diff(q, axis=0)) / steps[:, None]
    jump = rate > JUMP_FACTOR * robot.qd_max
    if jump.any():
        row, joint = np.argwhere(jump)[0]
        raise ValueError(f"joint {joint + 1} jumps by {q[row + 1, joint] - q[row, joint]:.4g} "
                         f"rad between t = {t[row]:.4g} s and t = {t[row + 1]:.4g} s (faster "
                         f"than {JUMP_FACTOR:g} x its speed limit {robot.qd_max[joint]:.4g} "
                         "rad/s): a glitch or an angle wrap in the log")
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive rate in Hz, got {fs!r}")
    n_samples = int(np.floor((t[-1] - t[0]) * fs + 1e-9)) + 1
    grid = t[0] + np.arange(n_samples) / fs
    cyclic = np.all(np.abs(q[-1] - q[0]) <= CYCLE_CLOSURE_RAD)
    if cyclic:  # spread the closure error over the cycle, then wrap exactly
        q = q - np.outer((t - t[0]) / (t[-1] - t[0]), q[-1] - q[0])
    resampled = CubicSpline(t, q, axis=0, bc_type="periodic" if cyclic else "not-a-knot")(grid)
    length = max(5, int(round(smoothing_s * fs)) | 1)
    if length > n_samples - (n_samples % 2 == 0):
        raise ValueError(f"the log spans {t[-1] - t[0]:.4g} s, too short for smoothing over "
                         f"{smoothing_s:g} s at {fs:g} Hz")
    mode = "wrap" if cyclic else "interp"
    body = resampled[:-1] if cyclic else resampled
    derivatives = [savgol_filter(body, length, 3, deriv=k, delta=1.0 / fs, axis=0, mode=mode)
                   for k in range(3)]
    if cyclic:
        derivatives = [np.vstack([d, d[:1]]) for d in derivatives]
    trajectory = Trajectory(grid, *derivatives)
    trajectory.check_limits(robot)
    return trajectory


def _read_log(path: Path, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """Times and angles of a CSV log; a header row is skipped."""
    try:
        with open(path, newline="") as handle:
            rows = [row for row in csv.reader(handle) if row and any(c.strip() for c in row)]
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read the program log {path}: {exc}") from None
    if rows and not _is_numeric(rows[0][0]):
        rows = rows[1:]
    values = []
    for number, row in enumerate(rows, start=1):
        if len(row) != n_joints + 1:
            raise ValueError(f"{path}: row {number} has {len(row)} columns, need time and "
                             f"{n_joints} joint angles")
        try:
            values.append([float(cell) for cell in row])
        except ValueError:
            raise ValueError(f"{path}: row {number} is not numbers: {row}") from None
    if len(values) < MIN_LOG_ROWS:
        raise ValueError(f"{path}: a program log needs at least {MIN_LOG_ROWS} rows, got "
                         f"{len(values)}")
    table = np.asarray(values)
    return table[:, 0], table[:, 1:]


def _is_numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def write_program(path, trajectory: Trajectory, *, every: int = 1) -> None:
    """Write ``time, q[1..6]`` of a trajectory as a controller log (every ``every``-th row)."""
    rows = np.column_stack([trajectory.t, trajectory.q])[::every]
    header = ["time"] + [f"q[{j + 1}]" for j in range(trajectory.q.shape[1])]
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows.tolist())


def _check_seed(seed) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")


def _check_range(bounds, what: str, minimum: float) -> tuple[float, float]:
    try:
        low, high = (float(value) for value in bounds)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a range (low, high), got {bounds!r}") from None
    if not (np.isfinite(low) and np.isfinite(high) and minimum <= low <= high):
        raise ValueError(f"{what} must be a range (low, high) with {minimum:g} <= low <= high, "
                         f"got {bounds!r}")
    return low, high

