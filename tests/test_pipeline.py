"""Tests of gluondiag.pipeline: two-stage learning in both modes, the estimator contract,
bad input, the baselines and the envelope-spectrum features."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.dummy import DummyClassifier
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import Pipeline
from sklearn.utils.estimator_checks import parametrize_with_checks

from gluondiag import labels
from gluondiag.features import EnvelopeSpectrumFeatures
from gluondiag.nets import DCNNClassifier, LSTMClassifier
from gluondiag.pipeline import (
    BASELINES,
    JointMaskClassifier,
    TwoStageDiagnoser,
    make_baseline,
    make_locator,
    make_typer,
)
from signal_helpers import every, ring, struck

N_STEPS = 256
# Steps between impacts for fault types 1-5: the rate is what stage 2 has to tell apart.
IMPACT_PERIODS = {1: 8, 2: 11, 3: 15, 4: 21, 5: 29}
# Each impact rings at a quarter of the sampling rate and decays within a few steps (fs = 1:
# the ring's frequency in cycles a step, its decay in steps).
RING = ring(0.25, 1.0, 3.0, 16)
NOISE_STD = 0.15
NEIGHBOUR_GAIN = 0.25  # a fault also shows, weaker, at the joints beside it


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """Train on one core: the tests share the machine with other work."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


def synthetic_windows(n, *, seed, label_set=labels.ALL_LABELS, fault_probability=None):
    """Windows (n, N_STEPS, 6) float32 and fault codes Y (n, 6).

    The faulty joints come from stage-1 labels drawn from ``label_set`` or, with
    ``fault_probability``, from independent draws per joint (any combination). Each faulty
    joint gets a random type 1-5; its channel carries that type's impact train (an impact every
    ``IMPACT_PERIODS`` steps from a random phase), its neighbours a weaker copy; every channel
    has Gaussian noise.
    """
    rng = np.random.default_rng(seed)
    if fault_probability is None:
        faulty = labels.label_to_mask(rng.choice(label_set, n))
    else:
        faulty = rng.random((n, labels.N_JOINTS)) < fault_probability
    Y = np.where(faulty, rng.integers(1, labels.N_FAULT_TYPES, size=faulty.shape), 0)
    X = rng.normal(0.0, NOISE_STD, size=(n, N_STEPS, labels.N_JOINTS))
    for window, joint in zip(*np.nonzero(Y)):
        period = IMPACT_PERIODS[Y[window, joint]]
        train = struck(every(N_STEPS, period, rng.integers(period)), RING)
        X[window, :, joint] += train
        for neighbour in (joint - 1, joint + 1):
            if 0 <= neighbour < labels.N_JOINTS:
                X[window, :, neighbour] += NEIGHBOUR_GAIN * train
    return X.astype(np.float32), Y


def small_typer(random_state=0):
    """CWT images and a small DenseNet. Early stopping restores the best epoch's weights:
    ending on the last epoch instead, about one run in three scored 0.5-0.85, its
    batch-norm statistics lagging the weights."""
    return make_typer(
        cwt__n_scales=32,
        cwt__image_size=(32, 64),
        dcnn__module__block_layers=(2, 2),
        dcnn__lr=0.003,
        dcnn__max_epochs=20,
        dcnn__validation_fraction=0.15,
        dcnn__early_stopping=5,
        dcnn__random_state=random_state,
    )


def quick_diagnoser(**params):
    """A diagnoser of classical stages that fits in a fraction of a second."""
    return TwoStageDiagnoser(make_baseline("envelope"), make_baseline("envelope"), **params)


@pytest.fixture(scope="module")
def paper_test_data():
    return synthetic_windows(200, seed=2)


@pytest.fixture(scope="module")
def paper_diagnoser():
    """The paper's stages on SF and MF windows: a stage-1 label classifier (the envelope
    baseline, which learns this task faster and more reliably than the small nets) and a
    CWT + DCNN stage 2."""
    X, Y = synthetic_windows(260, seed=1)
    return TwoStageDiagnoser(make_baseline("envelope"), small_typer(), fs=10_000.0).fit(X, Y)


# --- learning --------------------------------------------------------------------------------


def test_paper_mode_learns_sf_and_mf_windows(paper_diagnoser, paper_test_data):
    X_test, Y_test = paper_test_data
    assert paper_diagnoser.stage1_classes_.tolist() == sorted(labels.ALL_LABELS)
    assert paper_diagnoser.stage2_classes_.tolist() == [1, 2, 3, 4, 5]
    Y_pred = paper_diagnoser.predict(X_test)
    assert Y_pred.shape == (200, 6) and Y_pred.dtype.kind == "i"
    assert paper_diagnoser.score(X_test, Y_test) >= 0.9


def test_multilabel_mode_learns_any_combination():
    X, Y = synthetic_windows(260, seed=3, fault_probability=0.3)
    X_test, Y_test = synthetic_windows(200, seed=4, fault_probability=0.3)
    table = labels.label_to_mask(labels.ALL_LABELS)
    outside_tables = ~((Y_test != 0)[:, np.newaxis, :] == table).all(axis=-1).any(axis=-1)
    assert outside_tables.sum() > 50
    diagnoser = quick_diagnoser(mode="multilabel").fit(X, Y)
    assert isinstance(diagnoser.locator_, JointMaskClassifier)
    assert diagnoser.stage1_classes_.tolist() == [1, 2, 3, 4, 5, 6]
    assert diagnoser.score(X_test, Y_test) >= 0.9
    with pytest.raises(ValueError, match="matches no label .* use mode='multilabel'"):
        quick_diagnoser(mode="paper").fit(X, Y)


def test_predict_proba_combines_both_stages(paper_diagnoser, paper_test_data):
    X_test, Y_test = paper_test_data
    proba = paper_diagnoser.predict_proba(X_test[:40])
    assert proba.shape == (40, 6, 6)
    np.testing.assert_allclose(proba.sum(axis=-1), 1.0, rtol=1e-6)
    assert (proba >= 0).all()
    stage1 = paper_diagnoser.locator_.predict_proba(X_test[:40])
    p_faulty = stage1 @ labels.label_to_mask(paper_diagnoser.stage1_classes_)
    np.testing.assert_allclose(proba[..., 0], 1.0 - p_faulty, rtol=1e-6)
    assert np.mean(proba.argmax(axis=-1) == Y_test[:40]) >= 0.95


def test_stage_scores(paper_diagnoser, paper_test_data):
    X_test, Y_test = paper_test_data
    scores = paper_diagnoser.stage_scores(X_test, Y_test)
    assert scores.keys() == {"stage1", "stage2", "joint", "exact_match"}
    assert scores["exact_match"] == paper_diagnoser.score(X_test, Y_test)
    assert scores["stage1"] >= scores["exact_match"] and scores["stage2"] >= 0.95
    assert scores["joint"] >= scores["exact_match"]


def test_default_stages_fit_and_predict():
    X, Y = synthetic_windows(24, seed=5, label_set=("Norm", "SF1", "MF1"))
    diagnoser = TwoStageDiagnoser(fs=10_000.0).fit(X[:, :128], Y)
    assert [name for name, _ in diagnoser.locator_.steps] == ["envelope", "scale", "lstm"]
    assert diagnoser.locator_[0].fs == 10_000.0
    assert isinstance(diagnoser.locator_[-1], LSTMClassifier)
    assert isinstance(diagnoser.typer_[-1], DCNNClassifier)
    assert diagnoser.typer_[0].fs == 10_000.0 and diagnoser.typer_[0].image_size == (64, 64)
    assert diagnoser.predict(X[:3, :128]).shape == (3, 6)
    assert diagnoser.locator is None and diagnoser.typer is None


def test_factories_route_parameters_to_steps():
    assert make_locator(lstm__max_epochs=3).get_params()["lstm__max_epochs"] == 3
    assert make_typer(fs=5.0).get_params()["cwt__fs"] == 5.0
    with pytest.raises(ValueError, match="Invalid parameter"):
        make_locator(lstm__no_such_parameter=1)


# --- the estimator contract ------------------------------------------------------------------


def test_fit_clones_the_given_stages():
    X, Y = synthetic_windows(60, seed=6, label_set=labels.SF_LABELS)
    locator, typer = make_baseline("nbc"), make_baseline("nbc")
    diagnoser = TwoStageDiagnoser(locator, typer).fit(X, Y)
    assert diagnoser.locator is locator and diagnoser.typer is typer
    assert diagnoser.locator_ is not locator and diagnoser.typer_ is not typer
    for unfitted in (locator, typer):
        with pytest.raises(NotFittedError):
            unfitted.predict(X)
    assert diagnoser.n_features_in_ == N_STEPS and diagnoser.n_channels_in_ == 6
    assert diagnoser.classes_.tolist() == [0, 1, 2, 3, 4, 5]


def test_clone_and_nested_parameters():
    diagnoser = TwoStageDiagnoser(make_baseline("svm"), small_typer(), mode="multilabel", fs=2.0)
    params = diagnoser.get_params(deep=True)
    assert params["locator__classifier__C"] == 1.0 and params["typer__dcnn__max_epochs"] == 20
    diagnoser.set_params(locator__classifier__C=5.0, typer__dcnn__max_epochs=2, mode="paper")
    assert diagnoser.locator[-1].C == 5.0 and diagnoser.typer[-1].max_epochs == 2
    copy = clone(diagnoser)
    assert copy.locator is not diagnoser.locator
    assert copy.get_params()["locator__classifier__C"] == 5.0 and copy.mode == "paper"
    assert repr(copy) == repr(diagnoser)


@pytest.mark.parametrize("method", ["predict", "predict_proba"])
def test_not_fitted(method):
    X, _ = synthetic_windows(2, seed=0)
    with pytest.raises(NotFittedError):
        getattr(TwoStageDiagnoser(), method)(X)


def test_typer_channel_transform_reads_other_layouts():
    X, Y = synthetic_windows(80, seed=7, label_set=labels.SF_LABELS)
    twelve = np.concatenate([X, -X], axis=2)  # e.g. accelerations and motor torques
    with pytest.raises(ValueError, match="one channel per joint"):
        quick_diagnoser().fit(twelve, Y)
    diagnoser = quick_diagnoser(typer_channel_transform=joint_and_mirror).fit(twelve, Y)
    assert diagnoser.typer_[0].n_channels_in_ == 2
    assert diagnoser.score(twelve, Y) >= 0.9


def joint_and_mirror(X, joint):
    """Joint ``joint``'s two channels of 12-channel windows."""
    return X[:, :, [joint, joint + 6]]


def test_joint_labels_restrict_the_paper_label_set():
    X, Y = synthetic_windows(60, seed=8, label_set=labels.MF_LABELS)
    with pytest.raises(ValueError, match=r"matches no label of \('Norm', 'SF1'"):
        quick_diagnoser(joint_labels=labels.SF_LABELS).fit(X, Y)
    fitted = quick_diagnoser(joint_labels=labels.MF_LABELS).fit(X, Y)
    assert set(fitted.stage1_classes_) <= set(labels.MF_LABELS)


# --- bad input -------------------------------------------------------------------------------

X_GOOD, Y_GOOD = synthetic_windows(30, seed=9, label_set=labels.SF_LABELS)


def with_value(array, index, value):
    changed = array.astype(float)
    changed[index] = value
    return changed


@pytest.mark.parametrize(
    "X, Y, match",
    [
        (X_GOOD[:, :, 0], Y_GOOD, "expected 3-D"),
        (with_value(X_GOOD, (3, 5, 1), np.nan), Y_GOOD, "NaN"),
        (with_value(X_GOOD, (3, 5, 1), np.inf), Y_GOOD, "infinity"),
        (X_GOOD[:, :, :5], Y_GOOD, "one channel per joint"),
        (X_GOOD, Y_GOOD[:, :5], r"shape \(n_windows, 6\)"),
        (X_GOOD, Y_GOOD[:, 0], r"shape \(n_windows, 6\)"),
        (X_GOOD, with_value(Y_GOOD, (0, 0), 7), r"fault codes must be in 0-6, got \[7"),
        (X_GOOD, with_value(Y_GOOD, (0, 0), -1), r"fault codes must be in 0-6, got \[-1"),
        (X_GOOD, with_value(Y_GOOD, (0, 0), 6), r"fault codes \[6\] \(BF\) are beyond"),
        (X_GOOD, with_value(Y_GOOD, (0, 0), 1.5), "fault codes must be integers"),
        (X_GOOD, with_value(Y_GOOD, (0, 0), np.nan), "fault codes must be integers"),
        (X_GOOD, Y_GOOD[:20], "inconsistent numbers of samples"),
        (X_GOOD, np.zeros_like(Y_GOOD), "no faulty joint"),
    ],
    ids=[
        "2-D X", "NaN", "inf", "5 channels", "Y 5 joints", "Y 1-D", "code 7", "code -1",
        "code 6 (BF)",
        "code 1.5", "code NaN", "lengths", "no faulty joint",
    ],
)
def test_bad_training_data_rejected(X, Y, match):
    with pytest.raises(ValueError, match=match):
        quick_diagnoser().fit(X, Y)


@pytest.mark.parametrize(
    "params, match",
    [
        ({"mode": "joint"}, "mode must be one of"),
        ({"fs": -1.0}, "fs must be a positive sampling rate"),
        ({"joint_labels": ["SF9"]}, "unknown label 'SF9'"),
    ],
)
def test_bad_parameters_rejected(params, match):
    with pytest.raises(ValueError, match=match):
        quick_diagnoser(**params).fit(X_GOOD, Y_GOOD)


def test_bad_prediction_input_rejected():
    diagnoser = quick_diagnoser().fit(X_GOOD, Y_GOOD)
    with pytest.raises(ValueError, match="X has 5 channels, but TwoStageDiagnoser was fitted"):
        diagnoser.predict(X_GOOD[:, :, :5])
    with pytest.raises(ValueError, match="X has 128 features, but .* expecting 256"):
        diagnoser.predict_proba(X_GOOD[:, :128])
    with pytest.raises(ValueError, match="NaN"):
        diagnoser.predict(with_value(X_GOOD, (0, 0, 0), np.nan))
    with pytest.raises(ValueError, match="fault codes must be in 0-6"):
        diagnoser.score(X_GOOD, with_value(Y_GOOD, (0, 0), 9))


# --- the multi-label stage 1 -----------------------------------------------------------------


def test_joint_mask_classifier_answers_constant_columns():
    X, Y = synthetic_windows(80, seed=10, label_set=labels.MF_LABELS)  # joint 6 never faulty
    clf = JointMaskClassifier(make_baseline("envelope")).fit(X, Y != 0)
    assert isinstance(clf.estimators_[5], DummyClassifier) and clf.n_outputs_ == 6
    masks, proba = clf.predict(X), clf.predict_proba(X)
    assert masks.dtype == bool and masks.shape == proba.shape == (80, 6)
    assert not masks[:, 5].any() and (proba[:, 5] == 0).all()
    assert clf.score(X, Y != 0) >= 0.9


@pytest.mark.parametrize("Y", [np.zeros(10), np.full((10, 6), 2)], ids=["1-D", "not 0/1"])
def test_joint_mask_classifier_rejects_bad_masks(Y):
    with pytest.raises(ValueError, match="Y must"):
        JointMaskClassifier(DummyClassifier()).fit(np.zeros((10, 4, 6)), Y)


# --- baselines -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def stage1_task():
    """SF and MF windows with their stage-1 label names, for training and for testing."""
    X, Y = synthetic_windows(260, seed=11)
    X_test, Y_test = synthetic_windows(200, seed=12)
    return X, labels.mask_to_label(Y != 0), X_test, labels.mask_to_label(Y_test != 0)


@pytest.mark.parametrize("name", BASELINES)
def test_baselines_learn_the_stage1_task(name, stage1_task):
    X, y, X_test, y_test = stage1_task
    model = make_baseline(name, **({"classifier__random_state": 0} if name == "bpnn" else {}))
    assert isinstance(model, Pipeline)
    assert [step for step, _ in model.steps] == ["features", "scale", "classifier"]
    assert model.fit(X, y).score(X_test, y_test) >= 0.8  # chance: 1/13


def test_make_baseline_routes_parameters_and_rejects_unknown_names():
    model = make_baseline("envelope", features__n_bins=8, classifier__C=3.0)
    assert model.get_params()["features__n_bins"] == 8 and model[-1].C == 3.0
    with pytest.raises(ValueError, match=r"unknown baseline 'lstm'; choose one of \('bpnn', "):
        make_baseline("lstm")


# --- envelope-spectrum features --------------------------------------------------------------

# The checks feed 2-D (n_samples, n_features) data, which the transformer reads as one-channel
# windows of n_features steps; with one band they all apply and pass.
@parametrize_with_checks([EnvelopeSpectrumFeatures(n_bins=1)])
def test_envelope_features_sklearn_checks(estimator, check):
    check(estimator)


def test_envelope_features_find_the_impact_rate():
    fs = 10_000.0
    t = np.arange(2_000) / fs
    rates = (105.0, 162.0)  # Hz, e.g. BPFO and BPFI
    X = np.stack([(1 + np.cos(2 * np.pi * r * t)) * np.sin(2 * np.pi * 3e3 * t) for r in rates],
                 axis=-1)[np.newaxis]
    ses = EnvelopeSpectrumFeatures(band=(2e3, 4e3), fs=fs, n_bins=24, statistic="peak").fit(X)
    features = ses.transform(X).reshape(2, 24)
    for rate, levels in zip(rates, features):
        low, high = ses.band_edges_[np.argmax(levels) : np.argmax(levels) + 2]
        assert low <= rate < high
    assert ses.get_feature_names_out()[[0, 24]].tolist() == ["ch0_ses0", "ch1_ses0"]
    assert np.isfinite(ses.transform(np.zeros_like(X))).all()


def test_envelope_features_bands_are_log_spaced_and_cover_the_range():
    ses = EnvelopeSpectrumFeatures(fs=1_000.0, n_bins=6, frequency_range=(10.0, 400.0))
    edges = ses.fit(np.zeros((1, 1_000, 1))).band_edges_
    assert edges[0] == 10.0 and edges[-1] == 401.0  # the last band holds the 400 Hz bin
    np.testing.assert_allclose(np.diff(np.log(edges)), np.log(40.1) / 6, rtol=0.1)


@pytest.mark.parametrize(
    "params, match",
    [
        ({"statistic": "mean"}, "statistic must be one of"),
        ({"n_bins": 200}, "n_bins=200 bands need at least as many frequency bins"),
        ({"band": (0.1, 0.6)}, "Nyquist"),
        ({"frequency_range": (0.0, 0.5)}, "frequency_range"),
    ],
)
def test_envelope_features_bad_parameters(params, match):
    with pytest.raises(ValueError, match=match):
        EnvelopeSpectrumFeatures(**params).fit(np.zeros((2, 256, 1)))
