"""Synthetic bearing vibration: a damped ring struck at each pass of a defect, the passes locked
to a shaft's angle. The tests build their signals from these pieces."""

from __future__ import annotations

import numpy as np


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


def load_zone(revolutions: np.ndarray, ratio: float = 1.0) -> np.ndarray:
    """An impact's weight by where it falls, 1 in the load zone to 0 opposite it, the zone
    turning ``ratio`` times a revolution."""
    return 0.5 * (1 + np.cos(2 * np.pi * ratio * revolutions))


def struck(pulses: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """``ring`` struck at each pulse, scaled by it: ``pulses`` convolved with it, cut to their
    length."""
    return np.convolve(pulses, ring)[: len(pulses)]
