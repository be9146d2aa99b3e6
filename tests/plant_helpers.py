"""Shared pieces of the plant tests: the committed FMU and a band-passed vibration measure."""

import numpy as np
from scipy.signal import butter, sosfiltfilt

from gluondiag.bearing import RESONANCE_BAND_HZ
from gluondiag.plant.build import CFLAGS, default_paths

MODELICA_DIR, FMU_DIR, FMU_PATH = default_paths()
UNOPTIMISED_CFLAGS = tuple("-O0" if flag == "-O3" else flag for flag in CFLAGS)
"""The FMU's compiler flags, unoptimised: the same bits (nothing contracts or reorders) in a
fraction of the compile time."""
HOUSING_BAND_HZ = RESONANCE_BAND_HZ


EDGE_S = 0.02


def vibration_rms(acc: np.ndarray, fs: float) -> np.ndarray:
    """RMS per channel of the housing-resonance band (rigid-body motion and gravity removed).

    The filter's edge transients (the rigid-body part is a large offset) are left out.
    """
    sos = butter(4, HOUSING_BAND_HZ, btype="bandpass", fs=fs, output="sos")
    edge = int(EDGE_S * fs)
    band = sosfiltfilt(sos, acc - acc.mean(axis=0), axis=0)[edge:-edge]
    return np.sqrt((band**2).mean(axis=0))
