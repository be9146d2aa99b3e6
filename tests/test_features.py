"""Tests of gluondiag.features: the scikit-learn contract, the signal processing, bad input."""

from __future__ import annotations

import pickle

import matplotlib
import numpy as np
import pytest
import pywt
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.utils.estimator_checks import parametrize_with_checks

from gluondiag.features import (
    BandEnergyProfile,
    CWTScalogram,
    EnvelopeDemodulator,
    SelectChannels,
    SequenceScaler,
    WaveletPacketEnergy,
    squared_envelope_spectrum,
)
from gluondiag.features._base import BATCH_WINDOWS
from gluondiag.features._fft_cwt import FilterBank
from gluondiag.features._resize import BandedResampler, resize_matrix
from gluondiag.features.envelope import DB_FLOOR
from gluondiag.features.wavelet_packet import band_energies
from signal_helpers import passes, ring, struck

FS = 10_000.0


def windows(n=4, n_steps=256, n_channels=3, seed=0):
    """Random float64 windows (n, n_steps, n_channels)."""
    return np.random.default_rng(seed).normal(size=(n, n_steps, n_channels))


# --- scikit-learn's estimator checks ---------------------------------------------------------

# The checks feed tiny 2-D (n_samples, n_features) arrays. WaveletPacketEnergy and CWTScalogram
# read 2-D input as one channel (documented) and pass every check. The three sequence
# transformers take 3-D windows only and answer 2-D input with the "expected 3-D" ValueError,
# so each check listed below, all of which fit on 2-D data, fails at its first fit; that and
# nothing else is the reason. test_contract_on_windows runs the same contract (fit returns
# self, parameters untouched, idempotent fit, pickling, n_features_in_, dtypes, read-only
# input) on 3-D windows.
#
# Rather than sklearn's xfail marks (expected_failed_checks), test_sklearn_checks asserts that
# each expected failure comes from exactly that ValueError: a check failing for another reason,
# or passing, fails the test. It is also quicker: pytest spends ~0.4 s formatting each xfail's
# traceback through sklearn's estimator_checks module.
FITS_ON_2D = "fits 2-D (n_samples, n_features) data; 3-D windows are required by design"
WINDOWS_ONLY_FAILURES = {
    name: FITS_ON_2D
    for name in (
        "check_dict_unchanged",
        "check_dont_overwrite_parameters",
        "check_dtype_object",
        "check_estimators_dtypes",
        "check_estimators_fit_returns_self",
        "check_estimators_nan_inf",  # NaN/inf raise; the follow-up fit on finite 2-D data fails
        "check_estimators_overwrite_params",
        "check_estimators_pickle",
        "check_f_contiguous_array_estimator",
        "check_fit2d_1feature",
        "check_fit2d_1sample",
        "check_fit2d_predict1d",
        "check_fit_check_is_fitted",
        "check_fit_idempotent",
        "check_fit_score_takes_y",
        "check_methods_sample_order_invariance",
        "check_methods_subset_invariance",
        "check_n_features_in",
        "check_n_features_in_after_fitting",
        "check_pipeline_consistency",
        "check_positive_only_tag_during_fit",
        "check_readonly_memmap_input",
        "check_transformer_data_not_an_array",
        "check_transformer_general",
        "check_transformer_preserve_dtypes",
    )
}
WINDOWS_ONLY = (BandEnergyProfile, EnvelopeDemodulator, SequenceScaler, SelectChannels)


def expected_failures(estimator) -> dict[str, str]:
    """The checks each estimator is expected to fail, with the reason."""
    return WINDOWS_ONLY_FAILURES if isinstance(estimator, WINDOWS_ONLY) else {}


@parametrize_with_checks(
    [
        # The checks' windows have 1–4 steps: a level-1 Haar decomposition fits them.
        WaveletPacketEnergy(wavelet="haar", level=1),
        CWTScalogram(n_scales=8, image_size=(12, 10)),
        CWTScalogram(n_scales=8, image_size=(12, 10), rgb=True, normalize="global"),
        EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS),
        BandEnergyProfile(band=(1_000.0, 2_000.0), fs=FS, n_segments=1),
        SequenceScaler(),
        SelectChannels([1, 0]),
    ]
)
def test_sklearn_checks(estimator, check):
    if check.func.__name__ not in expected_failures(estimator):
        check(estimator)
        return
    # Some checks re-raise the estimator's error as an AssertionError "from" it.
    with pytest.raises((ValueError, AssertionError)) as raised:
        check(estimator)
    error = raised.value if isinstance(raised.value, ValueError) else raised.value.__cause__
    assert "expected 3-D (n_windows, n_steps, n_channels)" in str(error)


# --- the same contract on 3-D windows --------------------------------------------------------

ALL = [
    WaveletPacketEnergy(level=2),
    CWTScalogram(n_scales=8, image_size=(12, 10), rgb=True),
    EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS, decimate=4),
    BandEnergyProfile(band=(1_000.0, 2_000.0), fs=FS, n_segments=5),
    SequenceScaler(),
    SelectChannels([2, 0]),
]
IDS = [type(e).__name__ for e in ALL]
OUTPUT_DTYPE = {WaveletPacketEnergy: np.float64}


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
def test_contract_on_windows(estimator):
    X = windows()
    params = estimator.get_params()
    fresh = clone(estimator)
    assert fresh.get_params().keys() == params.keys()
    assert fresh.fit(X) is fresh
    assert repr(fresh.get_params()) == repr(params)  # fit leaves the parameters alone
    assert fresh.n_features_in_ == X.shape[1] and fresh.n_channels_in_ == X.shape[2]
    out = fresh.transform(X)
    assert out.shape[0] == len(X)
    assert out.dtype == OUTPUT_DTYPE.get(type(estimator), np.float32)
    np.testing.assert_array_equal(fresh.fit(X).transform(X), out)  # idempotent fit
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(fresh)).transform(X), out)
    np.testing.assert_array_equal(fresh.transform(X[1:3]), out[1:3])  # window by window
    read_only = X.astype(np.float32)
    read_only.setflags(write=False)
    np.testing.assert_allclose(clone(estimator).fit_transform(read_only), out, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
def test_transform_before_fit_raises(estimator):
    with pytest.raises(NotFittedError):
        clone(estimator).transform(windows())


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
@pytest.mark.parametrize("bad, match", [(np.nan, "NaN"), (np.inf, "infinity")])
def test_nan_and_inf_rejected(estimator, bad, match):
    X = windows()
    X[1, 7, 0] = bad
    with pytest.raises(ValueError, match=match):
        clone(estimator).fit(X)
    fitted = clone(estimator).fit(windows())
    with pytest.raises(ValueError, match=match):
        fitted.transform(X)


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
def test_channel_count_must_match_fit(estimator):
    fitted = clone(estimator).fit(windows(n_channels=3))
    with pytest.raises(ValueError, match="X has 4 channels, but .* fitted with 3 channels"):
        fitted.transform(windows(n_channels=4))


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
def test_step_count_must_match_fit(estimator):
    fitted = clone(estimator).fit(windows(n_steps=256))
    with pytest.raises(ValueError, match="X has 128 features, but .* expecting 256 features"):
        fitted.transform(windows(n_steps=128))


@pytest.mark.parametrize("estimator", ALL, ids=IDS)
def test_4d_input_rejected(estimator):
    with pytest.raises(ValueError, match="expected 3-D"):
        clone(estimator).fit(windows()[..., np.newaxis])


@pytest.mark.parametrize("estimator", [e for e in ALL if isinstance(e, WINDOWS_ONLY)], ids=type)
def test_2d_input_rejected_where_windows_are_required(estimator):
    with pytest.raises(ValueError, match=r"expected 3-D \(n_windows, n_steps, n_channels\)"):
        clone(estimator).fit(windows()[..., 0])


@pytest.mark.parametrize(
    "estimator",
    [WaveletPacketEnergy(level=2), CWTScalogram(n_scales=8, image_size=(12, 10))],
    ids=type,
)
def test_2d_input_is_one_channel_where_documented(estimator):
    X = windows()[..., :1]
    np.testing.assert_array_equal(
        clone(estimator).fit_transform(X[..., 0]), clone(estimator).fit_transform(X)
    )


def test_pipeline_of_window_transformers():
    pipe = make_pipeline(SelectChannels([0, 2]), SequenceScaler(), WaveletPacketEnergy(level=2))
    features = clone(pipe).fit(windows()).transform(windows(seed=1))
    assert features.shape == (4, 2 * (2 * 4 + 1))


# --- invalid parameters ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "estimator, match",
    [
        (WaveletPacketEnergy(level=-1), "level must be an integer >= 1"),
        (WaveletPacketEnergy(level=0), "level must be an integer >= 1"),
        (WaveletPacketEnergy(level=2.5), "level must be an integer >= 1"),
        (WaveletPacketEnergy(wavelet="morl"), "discrete wavelet"),
        (WaveletPacketEnergy(wavelet="nope"), "discrete wavelet"),
        (WaveletPacketEnergy(mode="bogus"), "mode must be one of"),
        (CWTScalogram(image_size=(0, 140)), "image_size must be a pair of positive ints"),
        (CWTScalogram(image_size=(140,)), "image_size must be a pair of positive ints"),
        (CWTScalogram(n_scales=0), "n_scales must be an integer >= 1"),
        (CWTScalogram(wavelet="db4"), "continuous wavelet"),
        (CWTScalogram(scales=[4.0, -1.0]), "scales must be a non-empty 1-D array of positive"),
        (CWTScalogram(scales=[0.01]), "scale 0.01 is too small"),
        (CWTScalogram(scales=[4.0], frequency_band=(1.0, 2.0), fs=FS), "not both"),
        (CWTScalogram(frequency_band=(100.0, 1_000.0)), "needs the sampling rate fs"),
        (CWTScalogram(frequency_band=(100.0, 6_000.0), fs=FS), "Nyquist"),
        (CWTScalogram(frequency_band=(100.0, 1_000.0), fs=-1.0), "fs must be a positive"),
        (CWTScalogram(channel=3), "channel=3, but X has 3 channel"),
        (CWTScalogram(rgb=True, colormap="no-such-map"), "colormap must be a matplotlib"),
        (CWTScalogram(normalize="max"), "normalize must be one of"),
        (EnvelopeDemodulator(band=(1_000.0, 6_000.0), fs=FS), r"Nyquist"),
        (EnvelopeDemodulator(band=(3_000.0, 2_000.0), fs=FS), r"0 < f_lo < f_hi"),
        (EnvelopeDemodulator(band=(3_000.0,), fs=FS), "must be a pair"),
        (EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=0.0), "fs must be a positive"),
        (EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS, decimate=0), "decimate must be"),
        (EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS, order=0), "order must be"),
        (EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS, decimate=300), "too short"),
        (EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS, db=True), "needs mean_free=False"),
        (SelectChannels(3), r"in \[-3, 2\]"),
        (SelectChannels(-4), r"in \[-3, 2\]"),
        (SelectChannels([]), "non-empty sequence"),
        (SelectChannels([0, 1.5]), "sequence of ints"),
        (SelectChannels("0"), "sequence of ints"),
    ],
    ids=repr,
)
def test_invalid_parameters_raise_at_fit(estimator, match):
    with pytest.raises(ValueError, match=match):
        estimator.fit(windows())


def test_envelope_needs_windows_longer_than_its_filters():
    with pytest.raises(ValueError, match="windows of 20 steps are too short"):
        EnvelopeDemodulator(band=(1_000.0, 2_000.0), fs=FS).fit(windows(n_steps=20))


def test_deep_wavelet_packet_level_warns():
    with pytest.warns(UserWarning, match="level=6 is deeper"):
        WaveletPacketEnergy(level=6).fit(windows(n_steps=64))


# --- wavelet-packet energies -----------------------------------------------------------------


def test_packet_energies_sum_to_signal_energy():
    X = windows(n_steps=1024)
    wpe = WaveletPacketEnergy(wavelet="db4", level=3, mode="periodization", entropy=False)
    energies = wpe.fit_transform(X).reshape(len(X), 3, 8)
    np.testing.assert_allclose(energies.sum(axis=-1), (X**2).sum(axis=1), rtol=1e-10)


@pytest.mark.parametrize("band", range(8))
def test_sine_energy_lands_in_its_band(band):
    # Level 3 splits 0 … 0.5 cycles/sample into 8 bands of 1/16; put the tone mid-band.
    steps = np.arange(1024)
    X = np.sin(2 * np.pi * (band + 0.5) / 16 * steps)[np.newaxis, :, np.newaxis]
    wpe = WaveletPacketEnergy(wavelet="db8", mode="periodization", entropy=False)
    energies = wpe.fit_transform(X)[0]
    assert np.argmax(energies) == band
    assert energies[band] > 0.75 * energies.sum()


def test_packet_energies_follow_pywt_frequency_order():
    X = windows(n=2, n_steps=300, n_channels=2)
    features = WaveletPacketEnergy(entropy=False).fit_transform(X).reshape(2, 2, 8)
    for window, channel in np.ndindex(2, 2):
        packet = pywt.WaveletPacket(X[window, :, channel], "db4", "symmetric", maxlevel=3)
        expected = [np.sum(node.data**2) for node in packet.get_level(3, order="freq")]
        np.testing.assert_allclose(features[window, channel], expected, rtol=1e-12)


def test_energy_entropy_features():
    X = windows(n_steps=512, n_channels=2)
    X[0, :, 0] = np.sin(2 * np.pi * 0.03 * np.arange(512))  # one band: low entropy
    wpe = WaveletPacketEnergy(wavelet="db8", mode="periodization").fit(X)
    features = wpe.transform(X).reshape(4, 2, 17)
    energy, terms, total = features[..., :8], features[..., 8:16], features[..., 16]
    share = energy / energy.sum(axis=-1, keepdims=True)
    np.testing.assert_allclose(terms, -share * np.log(share), rtol=1e-12)
    np.testing.assert_allclose(total, terms.sum(axis=-1), rtol=1e-12)
    assert total[0, 0] < 0.5 * total[1, 0]  # a tone is far more ordered than noise
    names = wpe.get_feature_names_out()
    assert names.shape == (wpe.n_features_out_,) == (34,)
    expected = ["ch0_energy0", "ch0_entropy0", "ch0_entropy", "ch1_energy0"]
    assert names[[0, 8, 16, 17]].tolist() == expected


def test_packet_energies_in_batches_are_those_of_all_windows_at_once():
    """The transform's batches of BATCH_WINDOWS (which bound its memory) change no bit."""
    X = windows(n=BATCH_WINDOWS + 3, n_steps=300, n_channels=2)
    features = WaveletPacketEnergy(entropy=False).fit_transform(X)
    at_once = band_energies(np.moveaxis(X, 1, 2).astype(np.float64), "db4", 3, "symmetric")
    np.testing.assert_array_equal(features, at_once.reshape(len(X), -1))


def test_zero_window_has_zero_entropy():
    features = WaveletPacketEnergy(level=2).fit_transform(np.zeros((1, 64, 1)))
    np.testing.assert_array_equal(features, 0.0)


# --- CWT scalograms --------------------------------------------------------------------------


@pytest.mark.parametrize("wavelet", ["morl", "mexh", "cmor1.5-1.0"])
@pytest.mark.parametrize("n_steps", [1000, 37])
def test_fft_filter_bank_equals_pywt_cwt(wavelet, n_steps):
    signal = np.random.default_rng(1).normal(size=(2, n_steps))
    scales = np.geomspace(1.0, 200.0, 12)  # kernels far shorter and far longer than a window
    bank = FilterBank(pywt.ContinuousWavelet(wavelet), scales, n_steps)
    ours = bank.magnitude(signal.astype(np.float32))
    reference = np.abs(pywt.cwt(signal, scales, wavelet, method="fft", axis=-1)[0])
    reference = reference.transpose(1, 0, 2)  # (n_scales, n, T) -> (n, n_scales, T)
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-5 * reference.max())


def test_sine_peaks_at_the_scale_of_its_frequency():
    t = np.arange(1000) / FS
    X = np.sin(2 * np.pi * 1_200.0 * t)[np.newaxis, :, np.newaxis]
    cwt = CWTScalogram(frequency_band=(200.0, 5_000.0), fs=FS, n_scales=64, image_size=(64, 50))
    image = cwt.fit_transform(X)[0, 0]
    assert cwt.frequencies_[[0, -1]] == pytest.approx([5_000.0, 200.0])
    peak = cwt.frequencies_[np.argmax(image[:, 10:-10].mean(axis=1))]  # away from the edges
    assert peak == pytest.approx(1_200.0, rel=0.06)  # one scale step is 5.2 %


def test_gray_images_are_min_max_scaled():
    images = CWTScalogram(image_size=(20, 30)).fit_transform(windows(n_steps=200))
    assert images.shape == (4, 1, 20, 30) and images.dtype == np.float32
    np.testing.assert_allclose(images.min(axis=(1, 2, 3)), 0.0)
    np.testing.assert_allclose(images.max(axis=(1, 2, 3)), 1.0)


def test_rgb_images_follow_the_colormap():
    X = windows(n_steps=200)
    gray = CWTScalogram(image_size=(20, 30), channel=1).fit_transform(X)
    rgb = CWTScalogram(image_size=(20, 30), channel=1, rgb=True, colormap="viridis")
    rgb = rgb.fit_transform(X)
    assert rgb.shape == (4, 3, 20, 30) and rgb.dtype == np.float32
    assert rgb.min() >= 0.0 and rgb.max() <= 1.0
    expected = matplotlib.colormaps["viridis"](gray[:, 0])[..., :3]
    np.testing.assert_allclose(np.moveaxis(rgb, 1, -1), expected, atol=1e-6)


def test_global_normalisation_keeps_amplitude():
    X = windows(n_steps=200)
    X[1] = 0.5 * X[0]
    cwt = CWTScalogram(image_size=(20, 30), normalize="global").fit(X[:1])
    images = cwt.transform(X[:2])
    assert images[0].max() == pytest.approx(1.0)
    np.testing.assert_allclose(images[1], 0.5 * images[0], atol=1e-6)


def test_resize_matrices():
    np.testing.assert_allclose(resize_matrix(4, 2), [[0.5, 0.5, 0, 0], [0, 0, 0.5, 0.5]])
    np.testing.assert_allclose(resize_matrix(2, 4) @ [1.0, 3.0], [1.0, 1.5, 2.5, 3.0])
    np.testing.assert_array_equal(resize_matrix(5, 5), np.eye(5))
    for n_in, n_out in [(1000, 140), (64, 140), (7, 3), (1, 9)]:
        np.testing.assert_allclose(resize_matrix(n_in, n_out).sum(axis=1), 1.0, rtol=1e-6)


@pytest.mark.parametrize("n_in, n_out", [(1000, 140), (64, 140), (37, 5), (1, 4)])
def test_banded_resampler_equals_the_dense_product(n_in, n_out):
    a = np.random.default_rng(2).random((3, 5, n_in), dtype=np.float32)
    expected = a @ resize_matrix(n_in, n_out).T
    np.testing.assert_allclose(BandedResampler(n_in, n_out)(a), expected, rtol=1e-5, atol=1e-6)


# --- envelopes -------------------------------------------------------------------------------


def am_carrier(modulation_hz=50.0, carrier_hz=3_000.0, seconds=1.0):
    t = np.arange(int(seconds * FS)) / FS
    return (1 + 0.8 * np.cos(2 * np.pi * modulation_hz * t)) * np.sin(2 * np.pi * carrier_hz * t)


def test_envelope_recovers_the_modulation_frequency():
    X = np.stack([am_carrier(50.0), am_carrier(80.0)], axis=-1)[np.newaxis]  # (1, 10000, 2)
    demod = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS, decimate=10).fit(X)
    envelope = demod.transform(X)
    assert envelope.shape == (1, 1000, 2) and envelope.dtype == np.float32
    assert demod.fs_out_ == 1_000.0
    spectrum = np.abs(np.fft.rfft(envelope[0], axis=0))
    freqs = np.fft.rfftfreq(1000, 1 / demod.fs_out_)
    np.testing.assert_allclose(freqs[np.argmax(spectrum, axis=0)], [50.0, 80.0])
    assert abs(envelope.mean()) < 1e-3  # mean removed


def test_envelope_can_keep_its_level():
    """mean_free=False keeps the carrier's mean amplitude (1 for the AM carrier); the rhythm
    is the mean-free envelope plus that level."""
    X = am_carrier()[np.newaxis, :, np.newaxis]
    kept = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS, mean_free=False).fit_transform(X)
    free = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS).fit_transform(X)
    assert abs(kept.mean() - 1.0) < 0.02
    np.testing.assert_allclose(kept - free, kept.mean(), atol=0.02)


def test_envelope_level_in_decibels_is_20_log10_of_the_level_floored():
    X = np.stack([am_carrier(), 1e-9 * am_carrier()], axis=-1)[np.newaxis]  # one channel ~ 0
    kept = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS, mean_free=False).fit_transform(X)
    db = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS, mean_free=False,
                             db=True).fit_transform(X)
    assert db.shape == kept.shape and db.dtype == np.float32
    np.testing.assert_allclose(db[..., 0], 20 * np.log10(kept[..., 0]), atol=1e-3)
    np.testing.assert_array_equal(db[..., 1], 20 * np.log10(DB_FLOOR))


def test_make_locator_keeps_the_level_of_aliased_envelopes():
    from gluondiag.pipeline import make_locator

    assert make_locator(fs=100.0).named_steps["envelope"].mean_free is False
    assert make_locator(fs=10_000.0).named_steps["envelope"].mean_free is True
    assert make_locator(fs=100.0, envelope__db=True).named_steps["envelope"].db is True


def test_envelope_without_decimation_keeps_length():
    X = am_carrier(seconds=0.1)[np.newaxis, :, np.newaxis]
    out = EnvelopeDemodulator(band=(2_000.0, 4_000.0), fs=FS, decimate=1).fit_transform(X)
    assert out.shape == X.shape


def impact_train(rate_hz=107.5, slip=0.01, resonance_hz=3_000.0, damping=0.02, seed=0):
    """1 s of impacts at ``rate_hz``, off by ``slip`` times a normal draw, ringing a resonance
    of damping ratio ``damping``, plus noise, sampled at FS."""
    rng = np.random.default_rng(seed)
    n = int(FS)
    pulses = passes(np.arange(n) / FS, rate_hz, slip=slip * rng.normal())
    resonance = ring(resonance_hz, FS, 1 / (damping * 2 * np.pi * resonance_hz), n)
    return struck(pulses, resonance) + 0.05 * rng.normal(size=n)


@pytest.mark.parametrize("slip", [0.0, 0.01])
def test_squared_envelope_spectrum_shows_the_impact_rate(slip):
    freqs, ses = squared_envelope_spectrum(impact_train(slip=slip), FS, band=(2_000.0, 4_000.0))
    assert freqs.shape == ses.shape == (5001,)
    low = (freqs > 20.0) & (freqs < 1_000.0)
    assert freqs[low][np.argmax(ses[low])] == pytest.approx(107.5, rel=0.02)


def test_squared_envelope_spectrum_along_an_axis():
    x = np.stack([impact_train(seed=0), impact_train(seed=1)], axis=-1)  # (n_steps, 2)
    freqs, ses = squared_envelope_spectrum(x, FS, axis=0)
    assert ses.shape == (freqs.size, 2)


@pytest.mark.parametrize(
    "x, fs, band, match",
    [
        (np.ones(100), FS, (1_000.0, 5_000.0), "Nyquist"),
        (np.ones(100), -1.0, None, "fs must be a positive"),
        (np.array([1.0, np.nan, 2.0]), FS, None, "finite"),
        (np.ones(1), FS, None, "at least 2 steps"),
    ],
)
def test_squared_envelope_spectrum_rejects_bad_input(x, fs, band, match):
    with pytest.raises(ValueError, match=match):
        squared_envelope_spectrum(x, fs, band=band)


# --- scaling and channel selection -----------------------------------------------------------


def test_scaler_statistics_and_inverse():
    X = windows(n=6, n_steps=50) * [1.0, 3.0, 0.5] + [0.0, 9.81, -2.0]
    scaler = SequenceScaler().fit(X)
    np.testing.assert_allclose(scaler.mean_, X.mean(axis=(0, 1)))
    np.testing.assert_allclose(scaler.var_, X.var(axis=(0, 1)))
    Z = scaler.transform(X)
    np.testing.assert_allclose(Z.mean(axis=(0, 1)), 0.0, atol=1e-5)
    np.testing.assert_allclose(Z.std(axis=(0, 1)), 1.0, rtol=1e-5)
    np.testing.assert_allclose(scaler.inverse_transform(Z), X, rtol=1e-5, atol=1e-5)


def test_scaler_guards_constant_channels_and_options():
    X = windows(n_steps=20)
    X[..., 1] = 4.0
    scaler = SequenceScaler().fit(X)
    assert scaler.scale_[1] == 1.0
    np.testing.assert_array_equal(scaler.transform(X)[..., 1], 0.0)
    np.testing.assert_allclose(SequenceScaler(with_mean=False).fit_transform(X)[..., 1], 4.0)
    unscaled = SequenceScaler(with_std=False).fit(X)
    np.testing.assert_array_equal(unscaled.scale_, 1.0)
    np.testing.assert_allclose(unscaled.transform(X), X - X.mean(axis=(0, 1)), atol=1e-6)


def test_select_channels():
    X = windows(n_channels=4)
    picked = SelectChannels([3, 1]).fit_transform(X)
    np.testing.assert_array_equal(picked, X[:, :, [3, 1]].astype(np.float32))
    single = SelectChannels(2).fit(X)
    assert single.transform(X).shape == (4, 256, 1)
    assert SelectChannels(-1).fit(X).channels_.tolist() == [3]


def test_envelope_batches_and_staged_decimation_match_window_by_window():
    """Batches of BATCH_WINDOWS and a 100-fold decimation (in stages of 10) change nothing."""
    rng = np.random.default_rng(11)
    X = rng.normal(size=(BATCH_WINDOWS + 3, 4000, 2))
    demodulator = EnvelopeDemodulator((1500.0, 4500.0), 10_000.0, decimate=100).fit(X)
    together = demodulator.transform(X)
    one_by_one = np.concatenate([demodulator.transform(X[k : k + 1]) for k in range(len(X))])
    assert together.shape == (len(X), 40, 2)
    np.testing.assert_array_equal(together, one_by_one)


@pytest.mark.parametrize("params, match", [
    ({"n_segments": 0}, "n_segments must be an integer >= 1"),
    ({"n_segments": 600}, "cannot be cut into n_segments=600"),
    ({"band": (1_000.0, 6_000.0)}, "band"),
    ({"fs": -1.0}, "fs must be a positive sampling rate"),
])
def test_band_energy_profile_refuses_bad_parameters(params, match):
    profile = BandEnergyProfile(**({"band": (1_000.0, 2_000.0), "fs": FS} | params))
    with pytest.raises(ValueError, match=match):
        profile.fit(np.zeros((2, 500, 1)))


def test_band_energy_profile_ignores_where_the_loud_part_is_and_a_common_noise_level():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(1, 4000, 2))
    X[0, :800, 0] += 4 * np.sin(2 * np.pi * 0.15 * np.arange(800))
    moved = np.roll(X, 2400, axis=1)
    profile = BandEnergyProfile(band=(1_000.0, 2_000.0), fs=FS, n_segments=10).fit(X)
    np.testing.assert_allclose(profile.transform(moved), profile.transform(X), atol=0.1)
    np.testing.assert_allclose(profile.transform(3.0 * X), profile.transform(X), atol=1e-4)
