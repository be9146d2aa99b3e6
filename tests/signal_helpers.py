"""Synthetic bearing vibration: a damped ring struck at each pass of a defect, the passes locked
to a shaft's angle. The tests build their signals from these pieces."""

from __future__ import annotations

import numpy as np

from gluondiag.bearing import BEARING_6205_2RS


def ring(frequency_hz: float, fs: float, decay_s: float, n_samples: int) -> np.ndarray:
    """``n_samples`` at ``fs`` of a sine at ``frequency_hz`` decaying as exp(-t / ``decay_s``)."""
    t = np.arange(n_samples) / fs
    return np.exp(-t / decay_s) * np.sin(2 * np.pi * frequency_hz * t)


def passes(revolutions: np.ndarray, ratio: float, *, phase: float = 0.0,
           slip: float = 0.0) -> np.ndarray:
    """1 at each sample where floor(``ratio`` × (1 + ``slip``) × revolutions + ``phase``) steps
    up, else 0: a defect's passes, ``ratio`` a revolution of the shaft, locked to its angle."""
    count = np.floor(ratio * revolutions * (1 + slip) + phase)
    return (np.diff(count, prepend=count[0]) > 0).astype(float)


def every(n_samples: int, period: int, start: int = 0) -> np.ndarray:
    """1 every ``period`` samples from ``start``, else 0: passes at a fixed rate."""
    pulses = np.zeros(n_samples)
    pulses[start::period] = 1.0
    return pulses


def load_zone(revolutions: np.ndarray, ratio: float = 1.0) -> np.ndarray:
    """An impact's weight by where it falls, 1 in the load zone to 0 opposite it, the zone
    turning ``ratio`` times a revolution."""
    return 0.5 * (1 + np.cos(2 * np.pi * ratio * revolutions))


def struck(pulses: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """``ring`` struck at each pulse, scaled by it: ``pulses`` convolved with it, cut to their
    length."""
    return np.convolve(pulses, ring)[: len(pulses)]


def vibration(kind: str, revolutions: np.ndarray, fs: float, rng, *, bearing=BEARING_6205_2RS,
              amplitude: float = 3.0, slip: float = 0.0) -> np.ndarray:
    """Noise plus a 3.5 kHz ring at each impact of a defect of ``bearing`` on a shaft that turns
    through ``revolutions``: ``"outer"`` at BPFO, ``"inner"`` at BPFI through the shaft-rate
    load zone, ``"ball"`` both races once in 30 % of the spins (2 x BSF), ``"healthy"`` none.
    ``slip``: the spread of the race rates' relative error (one draw a signal)."""
    pulses = _defect_passes(kind, revolutions, bearing, rng, slip)
    rung = struck(pulses, ring(3_500.0, fs, 8e-4, int(0.004 * fs)))
    return rng.normal(size=len(revolutions)) + amplitude * rung


def _defect_passes(kind: str, revolutions: np.ndarray, bearing, rng, slip: float) -> np.ndarray:
    """The pulses of ``vibration``'s ``kind`` of defect."""
    if kind == "healthy":
        return np.zeros(len(revolutions))
    if kind == "ball":
        count = np.floor(2 * bearing.bsf_ratio * revolutions)
        on_track = rng.uniform(size=int(count.max()) // 2 + 2) < 0.3
        return on_track[(count // 2).astype(int)] * passes(revolutions, 2 * bearing.bsf_ratio)
    ratio = {"outer": bearing.bpfo_ratio, "inner": bearing.bpfi_ratio}[kind]
    race = passes(revolutions, ratio, slip=slip * rng.normal() if slip else 0.0)
    return race if kind == "outer" else load_zone(revolutions) * race


def impact_train(kind: str, seconds: float, fs: float, speed_hz: float, seed: int,
                 bearing=BEARING_6205_2RS, amplitude: float = 3.0) -> np.ndarray:
    """The ``vibration`` of a shaft at ``speed_hz`` from a random angle, with 1 % slip."""
    rng = np.random.default_rng(seed)
    revolutions = speed_hz * np.arange(int(round(seconds * fs))) / fs + rng.uniform()
    return vibration(kind, revolutions, fs, rng, bearing=bearing, amplitude=amplitude, slip=0.01)
