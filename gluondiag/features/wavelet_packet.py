"""Wavelet-packet band energies and energy entropy of each channel."""

from __future__ import annotations

import warnings

import numpy as np
import pywt
from scipy.special import entr
from sklearn.utils.validation import check_is_fitted

from ..mapped import read_rows
from ._base import BATCH_WINDOWS, WindowTransformer
from ..validation import check_positive_int


class WaveletPacketEnergy(WindowTransformer):
    """Energies and energy entropy of the wavelet-packet bands of each channel.

    Each channel of a window is decomposed by the wavelet packet transform to ``level``; the
    ``2**level`` terminal nodes, in natural frequency order (lowest band first), give the band
    energies ``E_k`` (sums of squared coefficients). With ``entropy=True`` the relative
    energies ``p_k = E_k / sum(E)`` add the per-band energy-entropy terms ``-p_k log p_k`` and
    their sum, the Shannon energy entropy of the channel.

    Parameters
    ----------
    wavelet : str, default="db4"
        A discrete wavelet known to PyWavelets (``pywt.wavelist(kind="discrete")``).
    level : int, default=3
        Decomposition depth (>= 1); gives ``2**level`` bands of width ``fs / 2**(level + 1)``.
    mode : str, default="symmetric"
        Signal extension mode (``pywt.Modes.modes``). Only "periodization" with an orthogonal
        wavelet makes the band energies sum exactly to the window's energy.
    entropy : bool, default=True
        Whether to append the ``2**level`` per-band entropy terms and the total entropy.

    Attributes
    ----------
    n_features_in_ : int
        Time steps per window seen in ``fit`` (scikit-learn's ``X.shape[1]``).
    n_channels_in_ : int
        Channels seen in ``fit``.
    n_bands_ : int
        ``2**level``.
    n_features_out_ : int
        ``n_channels_in_ * (2 * n_bands_ + 1)`` with entropy, else ``n_channels_in_ * n_bands_``.

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels); a 2-D (n_windows, n_steps) array is read as one
    channel. The output is ``(n_windows, n_features_out_)`` float64, channel by channel:
    ``E_0 … E_{K-1}`` then, with entropy, ``-p_0 log p_0 … -p_{K-1} log p_{K-1}, H``
    (see ``get_feature_names_out``). A window of zero energy has zero entropy terms.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.features import WaveletPacketEnergy
    >>> X = np.random.default_rng(0).normal(size=(4, 256, 2))
    >>> wpe = WaveletPacketEnergy(level=2).fit(X)
    >>> wpe.transform(X).shape
    (4, 18)
    >>> wpe.get_feature_names_out()[:5].tolist()
    ['ch0_energy0', 'ch0_energy1', 'ch0_energy2', 'ch0_energy3', 'ch0_entropy0']
    """

    _accepts_2d = True
    _output_dtype = "float64"

    def __init__(self, *, wavelet="db4", level=3, mode="symmetric", entropy=True):
        self.wavelet = wavelet
        self.level = level
        self.mode = mode
        self.entropy = entropy

    def fit(self, X, y=None):
        """Check the parameters and record the window shape.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Training windows.
        y : None
            Ignored.

        Returns
        -------
        self : WaveletPacketEnergy
        """
        level = check_positive_int("level", self.level)
        wavelet = _discrete_wavelet(self.wavelet)
        if self.mode not in pywt.Modes.modes:
            raise ValueError(f"mode must be one of {pywt.Modes.modes}, got {self.mode!r}")
        X = self._validate_windows(X, reset=True)
        max_level = pywt.dwt_max_level(X.shape[1], wavelet.dec_len)
        if level > max_level:
            warnings.warn(
                f"level={level} is deeper than the {max_level} that windows of {X.shape[1]} "
                f"steps support with {wavelet.name}: every band is dominated by boundary effects",
                UserWarning,
                stacklevel=2,
            )
        self.n_bands_ = 2**level
        per_channel = 2 * self.n_bands_ + 1 if self.entropy else self.n_bands_
        self.n_features_out_ = self.n_channels_in_ * per_channel
        return self

    def transform(self, X):
        """Compute the band features of each channel.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels) or (n_windows, n_steps)
            Windows with the fit's steps and channels.

        Returns
        -------
        features : ndarray of shape ``(n_windows, n_features_out_)``, float64
        """
        check_is_fitted(self)
        X = self._validate_windows(X, reset=False)
        energy = np.empty((len(X), self.n_channels_in_, self.n_bands_))
        for start in range(0, len(X), BATCH_WINDOWS):  # the packets are windows-sized per level
            batch = read_rows(X, slice(start, start + BATCH_WINDOWS))
            signals = np.moveaxis(batch, 1, 2).astype(np.float64)  # (n, C, T): pywt's last axis
            energy[start : start + BATCH_WINDOWS] = band_energies(signals, self.wavelet,
                                                                  self.level, self.mode)
        features = [energy]
        if self.entropy:
            total = energy.sum(axis=-1, keepdims=True)
            share = np.divide(energy, total, out=np.zeros_like(energy), where=total > 0)
            terms = entr(share)
            features += [terms, terms.sum(axis=-1, keepdims=True)]
        return np.concatenate(features, axis=-1).reshape(len(X), -1)

    def get_feature_names_out(self, input_features=None):
        """Names of the output features, e.g. ``ch0_energy3``, ``ch1_entropy0``, ``ch1_entropy``.

        Parameters
        ----------
        input_features : array-like of str or None, default=None
            Only checked against ``n_features_in_``: the outputs do not map to input steps.

        Returns
        -------
        feature_names_out : ndarray of str objects, shape ``(n_features_out_,)``
        """
        check_is_fitted(self)
        if input_features is not None and len(input_features) != self.n_features_in_:
            raise ValueError(
                f"input_features should have length equal to number of features "
                f"({self.n_features_in_}), got {len(input_features)}"
            )
        bands = range(self.n_bands_)
        per_channel = [f"energy{k}" for k in bands]
        if self.entropy:
            per_channel += [f"entropy{k}" for k in bands] + ["entropy"]
        names = [f"ch{c}_{name}" for c in range(self.n_channels_in_) for name in per_channel]
        return np.asarray(names, dtype=object)


def band_energies(signals: np.ndarray, wavelet, level: int, mode: str) -> np.ndarray:
    """Energies of the terminal wavelet-packet nodes, in natural frequency order.

    Parameters
    ----------
    signals : ndarray of shape (..., n_steps)
        Signals along the last axis; all leading axes are decomposed at once.
    wavelet : str or pywt.Wavelet
        Discrete wavelet.
    level : int
        Decomposition depth.
    mode : str
        PyWavelets extension mode.

    Returns
    -------
    energies : ndarray of shape (..., 2**level)
    """
    nodes = signals[..., np.newaxis, :]
    for _ in range(level):
        approx, detail = pywt.dwt(nodes, wavelet, mode=mode, axis=-1)
        children = np.stack((approx, detail), axis=-2)  # (..., n_nodes, 2, n_coefficients)
        # A high-pass split mirrors the spectrum: the children of every odd node in frequency
        # order swap places (Gray-code ordering, pywt's order="freq").
        children[..., 1::2, :, :] = children[..., 1::2, ::-1, :].copy()
        nodes = children.reshape(*children.shape[:-3], -1, children.shape[-1])
    return np.einsum("...i,...i->...", nodes, nodes)


def _discrete_wavelet(name) -> pywt.Wavelet:
    try:
        return pywt.Wavelet(name)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"wavelet must name a discrete wavelet, got {name!r}: {exc}") from exc
