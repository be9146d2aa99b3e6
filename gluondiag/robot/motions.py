"""Planned joint motions: the paper's two 10 s cycles, constant-speed runs and user motions.

A ``Motion`` is a start pose plus per-joint moves. A move takes one joint rest-to-rest to a
target angle along a quintic (minimum-jerk) blend, so q, q̇ and q̈ are continuous everywhere; a
joint holds its angle between moves. A cyclic motion brings every joint back to the start pose by
the end of its period, so repeated cycles are smooth across the wrap too. ``Trajectory`` holds
samples (t, q, q̇, q̈) of any motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .params import GLUON_6L3, Robot

# Peak speed and acceleration of the quintic blend 10s³ − 15s⁴ + 6s⁵ per unit (Δ/T, Δ/T²).
QUINTIC_PEAK_SPEED = 1.875
QUINTIC_PEAK_ACCEL = 10.0 / np.sqrt(3.0)
PERIODICITY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Trajectory:
    """Samples of a joint motion: t (n,) [s]; q [rad], qd [rad/s], qdd [rad/s²], each (n, 6)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"t must be 1-D with at least 2 samples, got shape {t.shape}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError("t must be finite and strictly increasing")
        object.__setattr__(self, "t", t)
        for name in ("q", "qd", "qdd"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 2 or arr.shape[0] != t.size:
                raise ValueError(f"{name} must have shape ({t.size}, n_joints), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contains NaN or infinite values")
            object.__setattr__(self, name, arr)
        if not self.q.shape == self.qd.shape == self.qdd.shape:
            raise ValueError("q, qd and qdd must have the same shape")

    @classmethod
    def from_positions(cls, t, q) -> "Trajectory":
        """Trajectory through sampled positions (n, 6), differentiated by a C² cubic spline.

        If the last sample equals the first, the spline is periodic, so the trajectory repeats
        smoothly.
        """
        t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
        if q.ndim != 2 or t.ndim != 1 or q.shape[0] != t.size or t.size < 4:
            raise ValueError(f"need t (n,) and q (n, n_joints) with n >= 4, got {t.shape}, {q.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise ValueError("t and q must be finite")
        periodic = np.allclose(q[0], q[-1], rtol=0.0, atol=PERIODICITY_TOLERANCE)
        spline = CubicSpline(t, q, axis=0, bc_type="periodic" if periodic else "not-a-knot")
        return cls(t, q, spline(t, 1), spline(t, 2))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def fs(self) -> float:
        """Sampling rate [Hz] of a uniformly sampled trajectory."""
        steps = np.diff(self.t)
        if not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            raise ValueError("the trajectory is not uniformly sampled")
        return 1.0 / float(steps[0])

    def is_periodic(self) -> bool:
        """Whether the last sample repeats the first (q, q̇ and q̈)."""
        return all(
            np.allclose(a[0], a[-1], rtol=0.0, atol=PERIODICITY_TOLERANCE)
            for a in (self.q, self.qd, self.qdd)
        )

    def repeat(self, cycles: int) -> "Trajectory":
        """The trajectory played ``cycles`` times back to back (it must be periodic)."""
        if not isinstance(cycles, (int, np.integer)) or cycles < 1:
            raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
        if not self.is_periodic():
            raise ValueError("only a periodic trajectory (last sample = first) can be repeated")
        body = slice(0, -1)
        t = np.concatenate([self.t[body] + k * self.duration for k in range(cycles)])
        t = np.append(t, self.t[0] + cycles * self.duration)
        parts = [np.vstack([a[body]] * cycles + [a[-1:]]) for a in (self.q, self.qd, self.qdd)]
        return Trajectory(t, *parts)

    def at_speed(self, override: float) -> "Trajectory":
        """The same path played at a speed override in (0, 1] (a controller's override: 0.5
        takes twice as long, at half the speed and a quarter of the acceleration)."""
        override = _check_override(override)
        return Trajectory(self.t[0] + (self.t - self.t[0]) / override, self.q,
                          self.qd * override, self.qdd * override**2)

    def check_limits(self, robot: Robot = GLUON_6L3, margin: float = 1e-9) -> None:
        """Raise ``ValueError`` naming the first joint that leaves its range, speed or acceleration."""
        for name, values, low, high, unit in (
            ("angle", self.q, robot.q_min, robot.q_max, "rad"),
            ("speed", self.qd, -robot.qd_max, robot.qd_max, "rad/s"),
            ("acceleration", self.qdd, -robot.qdd_max, robot.qdd_max, "rad/s²"),
        ):
            outside = (values < low - margin) | (values > high + margin)
            if np.any(outside):
                row, joint = np.argwhere(outside)[0]
                raise ValueError(
                    f"joint {joint + 1} {name} {values[row, joint]:.4g} {unit} at t = "
                    f"{self.t[row]:.4g} s is outside [{low[joint]:.4g}, {high[joint]:.4g}] {unit}"
                )


@dataclass(frozen=True)
class Move:
    """Joint ``joint`` (1-based) goes rest-to-rest to ``target`` [rad] between ``start`` and ``end`` [s]."""

    joint: int
    start: float
    end: float
    target: float


@dataclass(frozen=True)
class Motion:
    """A start pose [rad] and per-joint moves over ``period`` [s]; see the module docstring."""

    name: str
    home: tuple[float, ...]
    moves: tuple[Move, ...]
    period: float
    cyclic: bool = True

    def __post_init__(self):
        n = len(self.home)
        if not np.isfinite(self.period) or self.period <= 0:
            raise ValueError(f"period must be positive, got {self.period}")
        for joint in range(1, n + 1):
            angle, last_end = self.home[joint - 1], -np.inf
            for move in self._moves_of(joint):
                if not 0 <= move.start < move.end <= self.period:
                    raise ValueError(f"{move}: need 0 <= start < end <= period ({self.period} s)")
                if move.start < last_end:
                    raise ValueError(f"{move} overlaps the previous move of joint {joint}")
                angle, last_end = move.target, move.end
            if self.cyclic and abs(angle - self.home[joint - 1]) > PERIODICITY_TOLERANCE:
                raise ValueError(
                    f"cyclic motion {self.name!r}: joint {joint} ends at {angle:.6g} rad, "
                    f"not at its start {self.home[joint - 1]:.6g} rad"
                )
        unknown = [m.joint for m in self.moves if not 1 <= m.joint <= n]
        if unknown:
            raise ValueError(f"moves name joints {unknown}, but the motion has joints 1..{n}")

    def at_speed(self, override: float) -> "Motion":
        """The motion at a speed override in (0, 1]: every move and the period take
        1 / ``override`` times as long (the path is the same)."""
        override = _check_override(override)
        if override == 1.0:
            return self
        moves = tuple(Move(m.joint, m.start / override, m.end / override, m.target)
                      for m in self.moves)
        return Motion(f"{self.name} at {100 * override:g} %", self.home, moves,
                      self.period / override, self.cyclic)

    def describe(self) -> dict:
        """JSON-ready description (name, period [s], start pose [rad], moves)."""
        return {"name": self.name, "period_s": float(self.period), "cyclic": bool(self.cyclic),
                "home_rad": [float(a) for a in self.home],
                "moves": [[int(m.joint), float(m.start), float(m.end), float(m.target)]
                          for m in self.moves]}

    @classmethod
    def from_description(cls, description: dict) -> "Motion":
        """The motion that :meth:`describe` described."""
        return cls(description["name"], tuple(description["home_rad"]),
                   tuple(Move(int(j), float(s), float(e), float(a))
                         for j, s, e, a in description["moves"]),
                   float(description["period_s"]), bool(description["cyclic"]))

    def _moves_of(self, joint: int) -> list[Move]:
        return sorted((m for m in self.moves if m.joint == joint), key=lambda m: m.start)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ at times ``t`` (m,) as (m, n) arrays; a cyclic motion repeats with its period."""
        t = np.asarray(t, dtype=float)
        local = np.mod(t, self.period) if self.cyclic else np.clip(t, 0.0, self.period)
        if self.cyclic:  # the end of a cycle is the end of the period, not the start of the next
            local = np.where((local == 0.0) & (t > 0.0), self.period, local)
        n = len(self.home)
        q = np.tile(np.asarray(self.home, dtype=float), (t.size, 1))
        qd, qdd = np.zeros_like(q), np.zeros_like(q)
        for j in range(n):
            moves = self._moves_of(j + 1)
            if not moves:
                continue
            start, end, target = (np.array([getattr(m, name) for m in moves])
                                  for name in ("start", "end", "target"))
            previous = np.concatenate([[self.home[j]], target[:-1]])
            # the last move begun at each instant: it moves the joint, or holds its target
            k = np.searchsorted(start, local, side="right") - 1
            begun = k >= 0
            k = np.maximum(k, 0)
            duration, delta = end[k] - start[k], target[k] - previous[k]
            s = np.clip((local - start[k]) / duration, 0.0, 1.0)
            active = begun & (local > start[k]) & (local < end[k])
            q[:, j] = np.where(begun, previous[k] + delta * _blend(s), q[:, j])
            qd[:, j] = np.where(active, delta / duration * _blend_rate(s), 0.0)
            qdd[:, j] = np.where(active, delta / duration**2 * _blend_accel(s), 0.0)
        return q, qd, qdd

    def sample(self, fs: float = 1000.0, cycles: int = 1, start: float = 0.0) -> Trajectory:
        """Samples at ``fs`` [Hz] over ``cycles`` periods, both ends included, from ``start``
        [s] into the cycle (a cyclic motion only; its time axis still begins at 0)."""
        _check_rate(fs)
        if not isinstance(cycles, (int, np.integer)) or cycles < 1:
            raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
        if not self.cyclic and cycles != 1:
            raise ValueError(f"motion {self.name!r} is not cyclic: it cannot repeat")
        if not (np.isfinite(start) and 0.0 <= start < self.period):
            raise ValueError(f"start must be in [0, {self.period:g}) s, got {start!r}")
        if start and not self.cyclic:
            raise ValueError(f"motion {self.name!r} is not cyclic: it starts at its beginning")
        steps = int(round(cycles * self.period * fs))
        t = np.arange(steps + 1) / fs
        return Trajectory(t, *self.evaluate(t + start))

    def peak_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact peak ``|q̇|`` [rad/s] and ``|q̈|`` [rad/s²] per joint over the motion."""
        n = len(self.home)
        speed, accel = np.zeros(n), np.zeros(n)
        for j in range(n):
            previous = self.home[j]
            for move in self._moves_of(j + 1):
                delta, duration = abs(move.target - previous), move.end - move.start
                speed[j] = max(speed[j], QUINTIC_PEAK_SPEED * delta / duration)
                accel[j] = max(accel[j], QUINTIC_PEAK_ACCEL * delta / duration**2)
                previous = move.target
        return speed, accel


def _check_override(override) -> float:
    if isinstance(override, bool) or not isinstance(override, (int, float, np.floating)) \
            or not 0.0 < override <= 1.0:
        raise ValueError(f"a speed override must be in (0, 1], got {override!r}")
    return float(override)


def _check_rate(fs: float) -> None:
    if not np.isfinite(fs) or fs <= 0:
        raise ValueError(f"fs must be a positive rate in Hz, got {fs}")


def _blend(s):
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def _blend_rate(s):
    return 30.0 * s**2 * (1.0 - s) ** 2


def _blend_accel(s):
    return 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)


def _deg_moves(*rows) -> tuple[Move, ...]:
    return tuple(Move(j, start, end, np.deg2rad(target)) for j, start, end, target in rows)


MOTION_1 = Motion(
    name="motion 1",
    home=tuple(np.deg2rad([0.0, 30.0, -60.0, 0.0, 30.0, 0.0])),
    moves=_deg_moves(  # joints move one after another, then return (paper Fig. 9a in spirit)
        (1, 0.0, 2.5, 60.0), (1, 5.0, 7.5, 0.0),
        (2, 0.5, 2.5, 60.0), (2, 5.5, 8.0, 30.0),
        (3, 1.0, 3.0, -100.0), (3, 6.0, 8.5, -60.0),
        (4, 2.5, 4.5, 90.0), (4, 7.5, 9.5, 0.0),
        (5, 3.0, 4.5, 80.0), (5, 8.0, 9.5, 30.0),
        (6, 3.0, 5.0, 180.0), (6, 8.0, 10.0, 0.0),
    ),
    period=10.0,
)

MOTION_2 = Motion(
    name="motion 2",
    home=tuple(np.deg2rad([-30.0, 10.0, -30.0, 0.0, -45.0, 0.0])),
    moves=_deg_moves(  # overlapping sweeps with three strokes on some joints (Fig. 9b in spirit)
        (1, 0.0, 3.0, 40.0), (1, 4.0, 7.5, -60.0), (1, 8.0, 10.0, -30.0),
        (2, 1.0, 3.5, 45.0), (2, 6.0, 9.0, 10.0),
        (3, 1.0, 3.5, -90.0), (3, 4.5, 6.5, -10.0), (3, 7.0, 9.5, -30.0),
        (4, 0.5, 2.5, -90.0), (4, 2.5, 5.0, 90.0), (4, 5.5, 8.0, 0.0),
        (5, 2.0, 4.0, 30.0), (5, 6.5, 9.0, -45.0),
        (6, 0.0, 4.0, -270.0), (6, 5.0, 9.5, 0.0),
    ),
    period=10.0,
)

MOTIONS = {1: MOTION_1, 2: MOTION_2}


def motion(motion_id: int, fs: float = 1000.0, cycles: int = 1) -> Trajectory:
    """Planned motion 1 or 2 (10 s cycles) sampled at ``fs`` [Hz] over ``cycles`` cycles."""
    if motion_id not in MOTIONS or isinstance(motion_id, bool):
        raise ValueError(f"unknown motion id {motion_id!r}: choose one of {sorted(MOTIONS)}")
    return MOTIONS[motion_id].sample(fs=fs, cycles=cycles)


def from_waypoints(times, positions, fs: float = 1000.0, cyclic: bool = False) -> Trajectory:
    """A user motion through waypoints (k, 6) [rad] at ``times`` (k,) [s], rest-to-rest between them.

    With ``cyclic=True`` the last waypoint must equal the first and the motion may be repeated.
    """
    times, positions = np.asarray(times, dtype=float), np.asarray(positions, dtype=float)
    if times.ndim != 1 or positions.ndim != 2 or positions.shape[0] != times.size or times.size < 2:
        raise ValueError(
            f"need times (k,) and positions (k, n_joints) with k >= 2, got {times.shape}, "
            f"{positions.shape}"
        )
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(positions))):
        raise ValueError("times and positions must be finite")
    if np.any(np.diff(times) <= 0):
        raise ValueError("waypoint times must be strictly increasing")
    shifted = times - times[0]
    moves = tuple(
        Move(j + 1, shifted[k], shifted[k + 1], positions[k + 1, j])
        for k in range(times.size - 1)
        for j in range(positions.shape[1])
        if positions[k + 1, j] != positions[k, j]
    )
    spec = Motion("waypoints", tuple(positions[0]), moves, float(shifted[-1]), cyclic=cyclic)
    trajectory = spec.sample(fs=fs)
    return Trajectory(trajectory.t + times[0], trajectory.q, trajectory.qd, trajectory.qdd)


def constant_speed(
    joint: int,
    speed: float,
    duration: float,
    fs: float = 1000.0,
    start: float | None = None,
    ramp: float = 0.0,
    pose=None,
    robot: Robot = GLUON_6L3,
) -> Trajectory:
    """Joint ``joint`` (1-based) turning at ``speed`` [rad/s] for ``duration`` [s]; others hold ``pose``.

    ``ramp`` [s] > 0 brings the speed up smoothly from rest (q̈ continuous); ``start`` [rad]
    defaults to centring the travel on zero. The travel must fit the joint range.
    """
    n = robot.n_joints
    if not isinstance(joint, (int, np.integer)) or not 1 <= joint <= n:
        raise ValueError(f"joint must be an integer in 1..{n}, got {joint!r}")
    if not (np.isfinite(speed) and np.isfinite(duration) and np.isfinite(ramp)):
        raise ValueError("speed, duration and ramp must be finite")
    if duration <= 0 or ramp < 0 or ramp > duration:
        raise ValueError(f"need duration > 0 and 0 <= ramp <= duration, got {duration}, {ramp}")
    _check_rate(fs)
    j = joint - 1
    if abs(speed) > robot.qd_max[j]:
        raise ValueError(f"speed {speed} rad/s exceeds joint {joint}'s limit {robot.qd_max[j]} rad/s")
    steps = int(round(duration * fs))
    t = np.arange(steps + 1) / fs
    x = np.clip(t / ramp, 0.0, 1.0) if ramp > 0 else np.ones_like(t)
    # smoothstep speed profile during the ramp; its integral gives the angle
    rate = speed * x**2 * (3.0 - 2.0 * x)
    accel = speed * 6.0 * x * (1.0 - x) / ramp if ramp > 0 else np.zeros_like(t)
    travel = speed * (np.where(t < ramp, ramp * (x**3 - x**4 / 2.0), ramp / 2.0 + (t - ramp)))
    if start is None:
        start = -travel[-1] / 2.0
    q = np.tile(np.zeros(n) if pose is None else np.asarray(pose, dtype=float), (t.size, 1))
    q[:, j] = start + travel
    qd, qdd = np.zeros_like(q), np.zeros_like(q)
    qd[:, j], qdd[:, j] = rate, accel
    trajectory = Trajectory(t, q, qd, qdd)
    trajectory.check_limits(robot)
    return trajectory
