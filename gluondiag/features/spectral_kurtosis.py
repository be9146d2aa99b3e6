"""The kurtogram: where in frequency a signal is most impulsive (Antoni, 2007).

A bearing defect's impacts ring the housing's modes; in the band they ring in, the complex
envelope is impulsive, elsewhere it is the stationary background. The **spectral kurtosis**
of a band, K = E|c|⁴ / (E|c|²)² − 2 of its complex envelope c, is 0 for stationary Gaussian
noise, −1 for a pure tone, and grows with the impulsiveness (Antoni, "The spectral kurtosis: a
useful tool for characterising non-stationary signals", MSSP 20, 2006). The kurtogram reads it
on the 1/3-binary grid of bands of Antoni's fast kurtogram ("Fast computation of the
kurtogram for the detection of transient faults", MSSP 21, 2007): level k splits [0, fs/2]
into 2^k bands, level k + 0.6 into 3 × 2^k, from level 0 to ``max_level``. Each band's complex
envelope is taken here from the signal's spectrum: the band's bins, shifted to 0 Hz and
transformed back at the band's own rate (the fast kurtogram's filter bank computes the same
quantity in a tree of decimating filters).

:func:`kurtogram` returns the grid; :func:`kurtogram_band` the most impulsive band within
limits (a band at least ``min_width`` wide, inside ``within``): the resonance band for
envelope or order analysis, chosen per record; :func:`resonance_band` with the limits an
order analysis in frames of ``frame`` samples needs.

Measured on the CWRU drive-end records (``benchmarks/bench_cwru_front_ends.py``): on the race
records it picks 2-4 kHz (spectral kurtosis 1.7-18), where the fixed band of the bearing
diagnoser lies; on the ball records, whose impulsiveness is low (0.2-15), its choice wanders
and the diagnoser names fewer of them than in the fixed band (see the results page).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft

from ..validation import check_band, check_sampling_rate


@dataclass(frozen=True)
class Kurtogram:
    """Spectral kurtosis on the 1/3-binary grid of bands.

    Attributes
    ----------
    levels : ndarray of shape (n_bands,)
        Each band's level (k: 2^k bands; k + 0.6: 3 × 2^k bands).
    bands : ndarray of shape (n_bands, 2)
        Each band's edges [Hz].
    kurtosis : ndarray of shape (n_bands,)
        Each band's spectral kurtosis.
    """

    levels: np.ndarray
    bands: np.ndarray
    kurtosis: np.ndarray


def band_grid(fs: float, max_level: int) -> tuple[np.ndarray, np.ndarray]:
    """Levels (n,) and edges (n, 2) [Hz] of the fast kurtogram's bands, levels 0-``max_level``.

    Examples
    --------
    >>> levels, bands = band_grid(12_000.0, 1)
    >>> levels.tolist(), bands[:, 0].tolist()
    ([0.0, 0.6, 0.6, 0.6, 1.0, 1.0], [0.0, 0.0, 2000.0, 4000.0, 0.0, 3000.0])
    """
    levels, bands = [], []
    for level in range(max_level + 1):
        splits = [(float(level), 2 ** level)]
        if level < max_level:
            splits.append((level + 0.6, 3 * 2 ** level))
        for name, count in splits:
            edges = np.linspace(0.0, fs / 2, count + 1)
            levels += [name] * count
            bands += list(zip(edges[:-1], edges[1:]))
    return np.asarray(levels), np.asarray(bands)


def kurtogram(x, fs: float, max_level: int = 4) -> Kurtogram:
    """The spectral kurtosis of ``x`` in every band of levels 0-``max_level``.

    Parameters
    ----------
    x : array-like of shape (n_samples,)
        One vibration channel, finite.
    fs : float
        Sampling rate [Hz].
    max_level : int, default=4
        Finest level (2^max_level bands of fs / 2^(max_level + 1)).

    Returns
    -------
    Kurtogram

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> grid = kurtogram(rng.normal(size=12_000), 12_000.0, max_level=2)
    >>> bool(np.all(np.abs(grid.kurtosis) < 0.3))          # stationary Gaussian noise: 0
    True
    """
    fs = check_sampling_rate(fs)
    if isinstance(max_level, bool) or not isinstance(max_level, (int, np.integer)) \
            or max_level < 0:
        raise ValueError(f"max_level must be an integer >= 0, got {max_level!r}")
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1 or x.size < 2 ** (max_level + 2):
        raise ValueError(f"x must be one channel of at least {2 ** (max_level + 2)} samples, "
                         f"got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("x holds NaN or infinite values")
    spectrum = fft.rfft(x - x.mean())
    frequency = fft.rfftfreq(x.size, 1.0 / fs)
    levels, bands = band_grid(fs, max_level)
    kurtosis = np.empty(len(bands))
    for k, (low, high) in enumerate(bands):
        inside = spectrum[(frequency >= low) & (frequency < high)]
        # the band's complex envelope, shifted to 0 Hz and sampled at the band's own rate
        power = np.abs(fft.ifft(inside, n=fft.next_fast_len(max(inside.size, 1)))) ** 2
        mean = power.mean()
        kurtosis[k] = (np.mean(power ** 2) / mean ** 2 - 2.0) if mean > 0 else 0.0
    return Kurtogram(levels, bands, kurtosis)


def kurtogram_band(x, fs: float, *, max_level: int = 4, min_width: float = 0.0,
                   within=None) -> tuple[float, float]:
    """The most impulsive band of ``x``: the largest spectral kurtosis among the kurtogram's
    bands at least ``min_width`` [Hz] wide that lie inside ``within`` (default: the whole
    spectrum; leave out the edges a sensor or its anti-alias filter does not hold).

    Examples
    --------
    >>> t = np.arange(24_000) / 12_000.0
    >>> rng = np.random.default_rng(1)
    >>> rings = np.zeros(t.size); rings[::400] = 1.0                  # 30 impacts per second
    >>> ring = np.exp(-np.arange(120) / 20.0) * np.sin(2 * np.pi * 3_300.0 * np.arange(120) / 12e3)
    >>> x = rng.normal(size=t.size) + 8.0 * np.convolve(rings, ring)[:t.size]
    >>> low, high = kurtogram_band(x, 12_000.0, min_width=375.0)
    >>> bool(low <= 3_300.0 <= high)
    True
    """
    grid = kurtogram(x, fs, max_level)
    low, high = (0.0, fs / 2) if within is None else check_band(within, fs, "within",
                                                                allow_nyquist=True)
    allowed = ((grid.bands[:, 1] - grid.bands[:, 0] >= min_width)
               & (grid.bands[:, 0] >= low) & (grid.bands[:, 1] <= high))
    if not allowed.any():
        raise ValueError(f"no kurtogram band of levels 0-{max_level} is {min_width:g} Hz wide "
                         f"within {low:g}-{high:g} Hz")
    best = np.flatnonzero(allowed)[np.argmax(grid.kurtosis[allowed])]
    return float(grid.bands[best, 0]), float(grid.bands[best, 1])


RESONANCE_SEARCH = (300.0, 0.9)
"""Where :func:`resonance_band` looks: from 300 Hz (above the shaft's and the lines' own
harmonics) to 0.9 × the Nyquist frequency (below the anti-alias filter's edge, where the CWRU
records' most impulsive band lies, healthy or not)."""


def resonance_band(x, fs: float, frame: int = 64, max_level: int = 4) -> tuple[float, float]:
    """The most impulsive band of ``x`` (:func:`kurtogram_band`) that an order analysis in
    frames of ``frame`` samples can read (at least two of its frequency bins wide), within
    ``RESONANCE_SEARCH``."""
    low, share = RESONANCE_SEARCH
    return kurtogram_band(x, fs, max_level=max_level, min_width=2 * fs / frame,
                          within=(low, share * fs / 2))
