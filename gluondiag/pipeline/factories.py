"""Ready-made pipelines: the classical baselines and the default stages of the diagnoser.

Every factory returns an unfitted :class:`sklearn.pipeline.Pipeline` of windows shaped
(n_windows, n_steps, n_channels) and routes its keyword arguments to the steps with
scikit-learn's ``step__parameter`` names (``classifier__C=10``, ``lstm__max_epochs=5``).
"""

from __future__ import annotations

from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import GaussianNB
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from gluondiag.bearing import RESONANCE_BAND_HZ
from gluondiag.features import (
    BandEnergyProfile,
    CWTScalogram,
    EnvelopeDemodulator,
    EnvelopeSpectrumFeatures,
    SequenceScaler,
    WaveletPacketEnergy,
)

# Stage-2 images: 64 scales resized to 64x64 and a two-layer-per-block DenseNet keep the
# two stages within DESIGN §6's 10 ms per window on one CPU core (benchmarks/bench_pipeline.py).
TYPER_IMAGE_SIZE = (64, 64)
TYPER_DENSENET = {"module__growth_rate": 8, "module__block_layers": (2, 2, 2)}

# Stage-1 envelope: decimation in the resonance band, and the band (fractions of fs) used when
# the resonance lies above the Nyquist frequency.
RESONANCE_DECIMATION = 10
PLANT_RATE_HZ = 10_000.0  # gluondiag.plant.Scenario's default output rate (not imported: heavy)
ALIASED_BAND = (0.1, 0.45)


def _wavelet_steps(classifier) -> list:
    return [
        ("features", WaveletPacketEnergy()),
        ("scale", StandardScaler()),
        ("classifier", classifier),
    ]


def _envelope_steps() -> list:
    return [
        ("features", EnvelopeSpectrumFeatures()),
        ("scale", StandardScaler()),
        ("classifier", LogisticRegression(max_iter=1000)),
    ]


def _profile_steps() -> list:
    return [
        ("features", BandEnergyProfile(band=RESONANCE_BAND_HZ, fs=PLANT_RATE_HZ)),
        ("scale", StandardScaler()),
        ("classifier", LogisticRegression(C=0.1, max_iter=3000)),
    ]


_BASELINE_STEPS = {
    "profile": _profile_steps,
    "svm": lambda: _wavelet_steps(SVC()),
    "nbc": lambda: _wavelet_steps(GaussianNB()),
    "bpnn": lambda: _wavelet_steps(MLPClassifier(hidden_layer_sizes=(64,), max_iter=1000)),
    "envelope": _envelope_steps,
}
BASELINES = tuple(sorted(_BASELINE_STEPS))
"""Names :func:`make_baseline` accepts."""


def make_baseline(name: str, **params) -> Pipeline:
    """A classical fault classifier of windows: features, standardisation, a classifier.

    - ``"svm"``, ``"nbc"``, ``"bpnn"``: the paper's comparisons. Wavelet-packet band
      energies and energy entropy of every channel
      (:class:`~gluondiag.features.WaveletPacketEnergy`), standardised, fed to a support
      vector machine (``SVC``, RBF kernel), Gaussian naive Bayes or a back-propagation
      neural network (``MLPClassifier``, one hidden layer of 64).
    - ``"profile"``: which channels ring how long: sorted log energies of 40 segments of
      each channel in the resonance band (:class:`~gluondiag.features.BandEnergyProfile`,
      10 kHz by default: give ``features__fs`` and ``features__band`` at other rates),
      standardised, fed to an L2-regularised logistic regression (C = 0.1). It finds
      faulty joints in windows of a whole motion cycle whatever their start.
    - ``"envelope"``: the physics baseline, what an engineer tries first. Band levels of
      each channel's squared envelope spectrum on a log-spaced grid
      (:class:`EnvelopeSpectrumFeatures`; give it the resonance band and rate with
      ``features__band=(f_lo, f_hi), features__fs=fs``), standardised, fed to a logistic
      regression.

    The steps are named ``features``, ``scale`` and ``classifier``.

    Parameters
    ----------
    name : {"bpnn", "envelope", "nbc", "profile", "svm"}
        The baseline.
    **params
        Step parameters by scikit-learn's ``step__parameter`` names, e.g.
        ``features__level=4`` or ``classifier__C=10``.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Unfitted; ``fit(X, y)`` takes windows (n_windows, n_steps, n_channels) and labels.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the choices) or parameter.

    Notes
    -----
    ``SVC`` decides by its decision function and has no ``predict_proba`` (scikit-learn 1.9
    deprecated ``probability=True``); wrap it in
    :class:`~sklearn.calibration.CalibratedClassifierCV` where probabilities are needed.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.pipeline import make_baseline
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 128, 2))
    >>> X[:20, ::8, 1] += 3.0  # impacts on channel 1 of the first 20 windows
    >>> y = np.repeat(["SF2", "Norm"], 20)
    >>> make_baseline("nbc").fit(X, y).score(X, y)
    1.0
    >>> make_baseline("svm", classifier__C=10.0).get_params()["classifier__C"]
    10.0
    """
    if name not in _BASELINE_STEPS:
        raise ValueError(f"unknown baseline {name!r}; choose one of {BASELINES}")
    return _configured(_BASELINE_STEPS[name](), params)


def make_locator(fs=None, band=RESONANCE_BAND_HZ, **params) -> Pipeline:
    """The default stage 1 of :class:`TwoStageDiagnoser`: envelope, scaling and a small LSTM.

    Steps: ``envelope`` (:class:`~gluondiag.features.EnvelopeDemodulator`), ``scale``
    (:class:`~gluondiag.features.SequenceScaler`) and ``lstm``
    (:class:`~gluondiag.nets.LSTMClassifier` with its small defaults: 32 units, 10 epochs).
    The envelope turns the impacts' ringing into the impact-energy sequence an LSTM can
    follow, free of the arm's rigid-body acceleration:

    - when ``band`` fits below the Nyquist frequency (10 kHz sampling), it is taken in
      ``band`` and decimated by 10, which also shortens 1 s windows to 1000 steps;
    - at lower rates (the paper's 100 Hz point sampling) the ringing aliases across the
      whole spectrum while the motion stays below a few hertz, so it is taken in
      ``ALIASED_BAND`` × ``fs`` (10-45 Hz at 100 Hz), not decimated, and with its level
      kept (``mean_free=False``): the aliased energy's level says which joints are faulty.
      ``envelope__db=True`` gives that level in decibels. Measured under the paper's protocol
      (small scale, the paper's LSTM settings): it made the LSTM learn mf motion 1 (0.993,
      where on the linear level training diverged: 0.307), but it lowered the LSTM on sf
      motion 1 (1.000 → 0.950 on the test split, 0.807 → 0.614 on new runs) and the simple
      RNN on all four stage-1 datasets (0.61 → 0.44 on average), so it is not the default.

    Without ``fs`` the LSTM reads the scaled raw windows (steps ``scale`` and ``lstm``).

    Parameters
    ----------
    fs : float or None, default=None
        Sampling rate of the windows [Hz].
    band : (float, float), default=gluondiag.bearing.RESONANCE_BAND_HZ
        Resonance band of the impacts [Hz].
    **params
        Step parameters, e.g. ``lstm__max_epochs=20`` or ``envelope__decimate=5``.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Unfitted.

    Examples
    --------
    >>> from gluondiag.pipeline import make_locator
    >>> make_locator(fs=10_000.0).named_steps["envelope"].band
    (1500.0, 4500.0)
    >>> make_locator(fs=100.0).named_steps["envelope"].band
    (10.0, 45.0)
    >>> [name for name, _ in make_locator().steps]
    ['scale', 'lstm']
    >>> make_locator(lstm__module__hidden_size=500).get_params()["lstm__module__hidden_size"]
    500
    """
    from gluondiag.nets import LSTMClassifier   # torch, imported only for a net

    steps = [("scale", SequenceScaler()), ("lstm", LSTMClassifier())]
    if fs is not None:
        impacts = impact_band(fs, band)
        resolved = impacts == tuple(band)
        decimate = RESONANCE_DECIMATION if resolved else 1
        steps.insert(0, ("envelope", EnvelopeDemodulator(impacts, fs, decimate=decimate,
                                                         mean_free=resolved)))
    return _configured(steps, params)


def impact_band(fs: float, band=RESONANCE_BAND_HZ) -> tuple[float, float]:
    """Where the impacts' energy lies at the sampling rate ``fs`` [Hz]: the resonance
    ``band`` if it fits below the Nyquist frequency, else ``ALIASED_BAND`` × ``fs``.

    Examples
    --------
    >>> impact_band(10_000.0), impact_band(100.0)
    ((1500.0, 4500.0), (10.0, 45.0))
    """
    if band[1] < fs / 2:
        return tuple(band)
    return (ALIASED_BAND[0] * fs, ALIASED_BAND[1] * fs)


def make_typer(fs=None, **params) -> Pipeline:
    """The default stage 2 of :class:`TwoStageDiagnoser`: 64x64 CWT scalograms and a DCNN.

    Steps: ``cwt`` (:class:`~gluondiag.features.CWTScalogram`, 64 scales, 64x64 gray images,
    of the first channel) and ``dcnn`` (:class:`~gluondiag.nets.DCNNClassifier`, a DenseNet
    of three blocks of two layers, growth rate 8, 10 epochs).

    Parameters
    ----------
    fs : float or None, default=None
        Sampling rate [Hz], given to the scalogram (its ``frequencies_`` are then in Hz).
    **params
        Step parameters, e.g. ``cwt__frequency_band=(500.0, 5_000.0)`` or
        ``dcnn__max_epochs=15``.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Unfitted; it takes single-channel windows (n_windows, n_steps, 1).

    Examples
    --------
    >>> from gluondiag.pipeline import make_typer
    >>> make_typer(fs=10_000.0).get_params()["cwt__image_size"]
    (64, 64)
    """
    from gluondiag.nets import DCNNClassifier   # torch, imported only for a net

    steps = [
        ("cwt", CWTScalogram(n_scales=TYPER_IMAGE_SIZE[0], image_size=TYPER_IMAGE_SIZE, fs=fs)),
        ("dcnn", DCNNClassifier(**TYPER_DENSENET)),
    ]
    return _configured(steps, params)


def _configured(steps: list, params: dict) -> Pipeline:
    return Pipeline(steps).set_params(**params)
