"""The kurtogram: spectral kurtosis on the fast kurtogram's grid of bands, checked against its
published properties (Antoni 2006, 2007): 0 for stationary Gaussian noise, -1 for a pure tone,
largest in the band a train of impacts rings in."""

from __future__ import annotations

import numpy as np
import pytest

from gluondiag.features import kurtogram, kurtogram_band, resonance_band
from gluondiag.features.spectral_kurtosis import band_grid
from signal_helpers import every, ring, struck

FS = 12_000.0


def _impacts(ring_hz: float, seed: int = 0, amplitude: float = 8.0, seconds: float = 2.0):
    """White noise plus a ring at ``ring_hz`` every 1/30 s."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    return rng.normal(size=n) + amplitude * struck(every(n, 400), ring(ring_hz, FS, 1.5e-3, 120))


def test_the_grid_splits_each_level_into_2_to_the_k_and_3_times_2_to_the_k_bands():
    levels, bands = band_grid(FS, 3)
    for level, count in ((0, 1), (0.6, 3), (1, 2), (1.6, 6), (2, 4), (2.6, 12), (3, 8)):
        edges = bands[levels == level]
        assert len(edges) == count
        assert edges[0, 0] == 0.0 and edges[-1, 1] == FS / 2
        np.testing.assert_allclose(edges[1:, 0], edges[:-1, 1])
    assert 3.6 not in levels


def test_stationary_gaussian_noise_has_no_spectral_kurtosis_and_a_tone_minus_one():
    rng = np.random.default_rng(1)
    noise = kurtogram(rng.normal(size=48_000), FS, max_level=3)
    assert np.all(np.abs(noise.kurtosis) < 0.15)
    tone = kurtogram(np.sin(2 * np.pi * 1_234.0 * np.arange(48_000) / FS), FS, max_level=3)
    holding = (tone.bands[:, 0] <= 1_234.0) & (tone.bands[:, 1] > 1_234.0)
    np.testing.assert_allclose(tone.kurtosis[holding], -1.0, atol=0.02)


@pytest.mark.parametrize("ring_hz", [1_700.0, 3_300.0, 4_600.0])
def test_impacts_are_most_impulsive_in_the_band_they_ring_in(ring_hz):
    x = _impacts(ring_hz)
    grid = kurtogram(x, FS)
    low, high = kurtogram_band(x, FS, min_width=375.0)
    assert low <= ring_hz <= high
    elsewhere = (grid.bands[:, 1] < ring_hz - 1_000.0) | (grid.bands[:, 0] > ring_hz + 1_000.0)
    assert grid.kurtosis[elsewhere].max() < 0.2 * grid.kurtosis.max()


def test_the_resonance_band_stays_inside_what_an_order_analysis_reads():
    # ringing at 5.8 kHz, above 0.9 x Nyquist: the band found lies below it, two bins wide
    low, high = resonance_band(_impacts(5_800.0) + _impacts(2_600.0, seed=3, amplitude=3.0),
                               FS, frame=64)
    assert 300.0 <= low and high <= 0.9 * FS / 2 and high - low >= 2 * FS / 64
    assert low <= 2_600.0 <= high


@pytest.mark.parametrize("x, params, match", [
    (np.ones((10, 2)), {}, "one channel"),
    (np.ones(20), {}, "at least 64 samples"),
    (np.r_[np.ones(100), np.nan], {}, "NaN"),
    (np.ones(1000), {"max_level": -1}, "max_level must be an integer >= 0"),
    (np.ones(1000), {"max_level": True}, "max_level"),
])
def test_bad_signals_and_levels_are_refused(x, params, match):
    with pytest.raises(ValueError, match=match):
        kurtogram(x, FS, **params)


def test_limits_no_band_meets_are_refused():
    with pytest.raises(ValueError, match="no kurtogram band of levels 0-2 is 4000 Hz wide"):
        kurtogram_band(_impacts(3_000.0), FS, max_level=2, min_width=4_000.0,
                       within=(1_000.0, 5_000.0))
    with pytest.raises(ValueError, match="Nyquist"):
        kurtogram_band(_impacts(3_000.0), FS, within=(1_000.0, 9_000.0))
