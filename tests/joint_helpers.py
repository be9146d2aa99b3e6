"""Windows of accelerometers and joint angles with bearing impacts locked to each shaft angle.

A small stand-in for the plant, for the order-tracking unit tests that need many windows fast
(the diagnoser's tests on the FMU's own runs are in test_joint_diagnoser.py): every joint
sweeps its angle back and forth, a faulty joint's sensor rings at each ball pass (outer race:
BPFO per motor revolution; inner race: BPFI, weighted by the load zone once per revolution;
ball: 2 x BSF in half the spins, weighted by the load zone once per cage revolution),
with amplitude growing with the defect width, plus white noise. The ring tells the direction of
the force as the housing's two modes do: a force along the sensor rings at the joint's
``RING_HZ``, one across it at 1.2 times that, both for OF+OF.
"""

from __future__ import annotations

import numpy as np

from gluondiag.bearing import BEARING_6205_2RS
from gluondiag.robot import GLUON_6L3
from signal_helpers import load_zone, passes, ring, struck

FS = 10_000.0
N_STEPS = 20_000  # 2 s
RING_HZ = np.array([1800.0, 2000.0, 2300.0, 2600.0, 2900.0, 3200.0])
RING_STEPS = 60
RING_DECAY_S = 0.003
NOISE_STD = 1.0
BALL_STRIKES = 0.5  # share of the spins in which a ball defect strikes (the plant's: 0.21)


def joint_angles(n_steps: int = N_STEPS, revolutions: float = 15.0, still=()) -> np.ndarray:
    """(n_steps, 6) angles [rad]: each motor turns ``revolutions`` out and back once; the
    joints in ``still`` (0-based) hold."""
    phase = np.linspace(0.0, 2.0 * np.pi, n_steps)
    sweep = 0.25 * (1.0 - np.cos(phase))  # 0 -> 0.5 -> 0, smooth at the ends
    amplitude = 2.0 * np.pi * revolutions / GLUON_6L3.gear_ratio  # out and back: 2 x 0.5 turns
    q = sweep[:, None] * amplitude[None, :]
    q[:, list(still)] = 0.0
    return q


def impact_windows(faults, *, seed: int, widths_mm=None, n_steps: int = N_STEPS,
                   revolutions: float = 15.0, still=(), gain: float = 3.0,
                   leak=(0.0, 0.0)) -> np.ndarray:
    """Windows (n, n_steps, 12) float32 in the WITH_ANGLES layout for fault codes (n, 6).

    Codes 2, 3 and 5 strike at BPFO, 1 at BPFI, 4 at both, 6 (ball) at 2 x BSF in
    ``BALL_STRIKES`` of the spins; the amplitude is ``gain`` ×
    (width / 0.5 mm)^1.5 of a ring at the joint's ``RING_HZ`` (across the sensor, code 2: at
    1.2 times it; code 5: both). ``leak``: the share of a joint's impacts that its neighbours
    j - 1 and j + 1 hear (the arm carries them along).
    """
    faults = np.atleast_2d(faults)
    widths = np.full(faults.shape, 0.5) if widths_mm is None else np.atleast_2d(widths_mm)
    rng = np.random.default_rng(seed)
    q = joint_angles(n_steps, revolutions, still)
    revs = np.concatenate([np.zeros((1, 6)), np.cumsum(np.abs(np.diff(q, axis=0)), axis=0)])
    revs *= GLUON_6L3.gear_ratio / (2.0 * np.pi)
    bearing = BEARING_6205_2RS
    X = np.empty((len(faults), n_steps, 12), dtype=np.float32)
    for i, (codes, width) in enumerate(zip(faults, widths)):
        acc = rng.normal(scale=NOISE_STD, size=(n_steps, 6))
        for joint, code in enumerate(codes):
            if code == 0:
                continue
            before = acc[:, joint].copy()
            amplitude = gain * (width[joint] / 0.5) ** 1.5
            along, across = (ring(RING_HZ[joint] * ratio, FS, RING_DECAY_S, RING_STEPS)
                             for ratio in (1.0, 1.2))
            outer = {2: across, 3: along, 4: along, 5: along + across}.get(code)
            if outer is not None:
                pulses = passes(revs[:, joint], bearing.bpfo_ratio, phase=rng.uniform())
                acc[:, joint] += amplitude * struck(pulses, outer)
            if code in (1, 4):
                pulses = (load_zone(revs[:, joint])
                          * passes(revs[:, joint], bearing.bpfi_ratio, phase=rng.uniform()))
                acc[:, joint] += 2.0 * amplitude * struck(pulses, along)
            if code == 6:
                spins = np.floor(bearing.bsf_ratio * revs[:, joint]).astype(int)
                on_track = rng.uniform(size=spins.max() + 1) < BALL_STRIKES
                pulses = (load_zone(revs[:, joint], bearing.ftf_ratio) * on_track[spins]
                          * passes(revs[:, joint], 2 * bearing.bsf_ratio, phase=rng.uniform()))
                acc[:, joint] += 2.0 * amplitude * struck(pulses, along)
            for neighbour, share in zip((joint - 1, joint + 1), leak):
                if 0 <= neighbour < 6:
                    acc[:, neighbour] += share * (acc[:, joint] - before)
        X[i, :, :6] = acc
        X[i, :, 6:] = q
    return X


SHAFT_HZ = (25.0, 9.0)   # the two shafts of shaft_windows [rev/s]


def shaft_windows(faults, *, seed: int, heard: float = 1 / 3) -> np.ndarray:
    """(n, 2 s, 4) windows of a machine with two shafts at ``SHAFT_HZ``, each with a 6205 and
    its own accelerometer, in the layout acc[1], acc[2], q[1], q[2]; ``faults`` (n, 2) codes 0
    (healthy), 1 (inner race, through the shaft-rate load zone) or 3 (outer race), each ringing
    at its own sensor's mode (2.5 and 3.2 kHz) and heard at ``heard`` of it by the other."""
    faults = np.atleast_2d(faults)
    rng = np.random.default_rng(seed)
    t = np.arange(N_STEPS) / FS
    revs = t[:, None] * np.asarray(SHAFT_HZ)[None, :]
    X = np.empty((len(faults), N_STEPS, 4))
    for i, codes in enumerate(faults):
        acc = rng.normal(scale=NOISE_STD, size=(N_STEPS, 2))
        for unit, code in enumerate(codes):
            if code == 0:
                continue
            if code == 1:
                pulses = (2.0 * load_zone(revs[:, unit])
                          * passes(revs[:, unit], BEARING_6205_2RS.bpfi_ratio, phase=rng.uniform()))
            else:
                pulses = passes(revs[:, unit], BEARING_6205_2RS.bpfo_ratio, phase=rng.uniform())
            rung = struck(pulses, ring((2_500.0, 3_200.0)[unit], FS, RING_DECAY_S, RING_STEPS))
            acc += 3.0 * rung[:, None] * np.where(np.arange(2) == unit, 1.0, heard)
        X[i] = np.hstack([acc, 2 * np.pi * revs])
    return X
