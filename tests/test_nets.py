"""Tests of gluondiag.nets: learning, the scikit-learn contract, seeding, persistence, bad input."""

from __future__ import annotations

import importlib.util
import pickle
import re
import sys
import types

import joblib
import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.utils.estimator_checks import parametrize_with_checks
from skorch.callbacks import Callback
from skorch.dataset import ValidSplit
from torch import nn

from gluondiag.features import CWTScalogram, SequenceScaler
from gluondiag.nets import (
    CNN1DClassifier,
    DCNNClassifier,
    DenseNet121Module,
    DenseNetModule,
    LSTMClassifier,
    LSTMModule,
    RNNClassifier,
    TorchvisionBackbone,
)
from gluondiag.nets.batchnorm import batchnorm_layers

SEQUENCE_CLASSIFIERS = (LSTMClassifier, RNNClassifier, CNN1DClassifier)
ALL = (*SEQUENCE_CLASSIFIERS, DCNNClassifier)
HAS_TORCHVISION = importlib.util.find_spec("torchvision") is not None
# A DenseNet small enough for one-core tests (two blocks of two layers).
SMALL_DENSENET = {"module__block_layers": (2, 2), "module__growth_rate": 8}


def name_of(cls) -> str:
    return cls.__name__


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """Train on one core: the tests share the machine with benchmarks."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


def impulse_trains(n, n_steps=64, periods=(4, 6, 8), noise=0.2, labels=None, seed=0):
    """Windows (n, n_steps, len(periods)): class k has unit impulses every periods[k] steps
    on channel k (random phase) plus Gaussian noise everywhere. Returns float32 X and y
    (``labels[k]``, or k)."""
    rng = np.random.default_rng(seed)
    k = rng.integers(len(periods), size=n)
    X = rng.normal(0.0, noise, size=(n, n_steps, len(periods)))
    for window, cls in zip(X, k):
        period = periods[cls]
        window[rng.integers(period) :: period, cls] += 1.0
    return X.astype(np.float32), k if labels is None else np.asarray(labels)[k]


def stripe_images(n, size=32, period=6, noise=0.3, seed=0):
    """Gray images (n, 1, size, size): horizontal (class 0), vertical (1) or diagonal (2)
    sinusoidal stripes of random phase, plus noise."""
    rng = np.random.default_rng(seed)
    y = rng.integers(3, size=n)
    rows, cols = np.mgrid[:size, :size]
    along = [rows, cols, rows + cols]
    phase = rng.uniform(0, 2 * np.pi, size=(n, 1, 1))
    X = np.sin(2 * np.pi * np.stack([along[c] for c in y]) / period + phase)
    X = X + rng.normal(0.0, noise, size=X.shape)
    return X[:, np.newaxis].astype(np.float32), y


def tiny(cls, **params):
    """A classifier that trains in a fraction of a second."""
    small = SMALL_DENSENET if cls is DCNNClassifier else {}
    return cls(**{"max_epochs": 2, "random_state": 0, **small, **params})


def training_data(cls, n=40, seed=0):
    if cls is DCNNClassifier:
        return stripe_images(n, size=16, seed=seed)
    return impulse_trains(n, n_steps=24, seed=seed)


@pytest.fixture(scope="module")
def fitted():
    """One tiny fitted classifier of each kind, with its training data."""
    return {cls: (tiny(cls).fit(*training_data(cls)), training_data(cls)[0]) for cls in ALL}


# --- learning --------------------------------------------------------------------------------

# Training settings per classifier that reach >= 0.97 for every seed 0-5 we tried (the
# recurrent nets need more steps than the convolutional ones).
LEARNING_SETTINGS = {
    LSTMClassifier: {"max_epochs": 25, "batch_size": 16},
    RNNClassifier: {"max_epochs": 40},
    CNN1DClassifier: {},
    DCNNClassifier: SMALL_DENSENET,
}


@pytest.mark.parametrize("cls", SEQUENCE_CLASSIFIERS, ids=name_of)
def test_sequence_classifiers_learn_impulse_trains(cls):
    X_train, y_train = impulse_trains(200, seed=1)
    X_test, y_test = impulse_trains(100, seed=2)
    model = make_pipeline(SequenceScaler(), cls(random_state=0, **LEARNING_SETTINGS[cls]))
    assert model.fit(X_train, y_train).score(X_test, y_test) >= 0.95
    proba = model.predict_proba(X_test)
    assert proba.shape == (100, 3) and proba.dtype == np.float32
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, rtol=1e-5)


def test_dcnn_learns_stripe_images():
    X_train, y_train = stripe_images(200, seed=1)
    X_test, y_test = stripe_images(100, seed=2)
    clf = DCNNClassifier(random_state=0, **LEARNING_SETTINGS[DCNNClassifier])
    assert clf.fit(X_train, y_train).score(X_test, y_test) >= 0.95


def test_dcnn_takes_rgb_scalograms():
    X, y = impulse_trains(24, n_steps=64, seed=3)
    images = CWTScalogram(n_scales=16, image_size=(16, 16), rgb=True).fit_transform(X)
    clf = tiny(DCNNClassifier).fit(images, y)
    assert clf.n_channels_in_ == 3 and clf.predict(images).shape == (24,)


# --- scikit-learn's estimator checks ---------------------------------------------------------

# The checks feed 2-D (n_samples, n_features) arrays. The sequence classifiers take 3-D
# windows only and DCNNClassifier 4-D images only, so every check below that fits on such
# data fails at its first fit, with the "expected 3-D" or "expected 4-D" ValueError; the
# other tests of this file run the same contract on windows and images. Two more checks
# fail for other reasons: check_no_attributes_set_in_init because skorch's
# NeuralNet.__init__ itself sets history_, initialized_ and virtual_params_; and
# check_fit2d_1sample because one sample is one class, which our two-class check reports
# before the single-sample error the check looks for.
#
# As in test_features.py, test_sklearn_checks asserts that each expected failure comes
# from exactly that error: a check failing for another reason, or passing, fails the test.
FITS_ON_2D = "fits 2-D (n_samples, n_features) data; 3-D windows or 4-D images are required"
EXPECTED_FAILURES = {
    **{
        name: (FITS_ON_2D, r"expected [34]-D \(n_(windows|images), ")
        for name in (
            "check_classifier_data_not_an_array",
            "check_classifiers_classes",
            "check_classifiers_train",
            "check_dict_unchanged",
            "check_dont_overwrite_parameters",
            "check_dtype_object",
            "check_estimators_dtypes",
            "check_estimators_fit_returns_self",
            "check_estimators_nan_inf",
            "check_estimators_overwrite_params",
            "check_estimators_partial_fit_n_features",
            "check_estimators_pickle",
            "check_f_contiguous_array_estimator",
            "check_fit2d_1feature",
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
            "check_supervised_y_2d",
        )
    },
    "check_no_attributes_set_in_init": (
        "skorch's NeuralNet.__init__ sets history_, initialized_ and virtual_params_",
        r"\['history_', 'initialized_', 'virtual_params_'\]",
    ),
    "check_fit2d_1sample": (
        "one sample is one class: the two-class check answers first",
        "needs at least two classes",
    ),
}


# check_set_params sets every parameter to -inf, inf and None in turn; once `callbacks` has
# been inf, skorch's set_params rebuilds the callbacks from it before taking the next value
# and raises TypeError, which the check reports as warnings (not failures).
@pytest.mark.filterwarnings("ignore:TypeError occurred during set_params:UserWarning")
@pytest.mark.filterwarnings("ignore:Estimator's parameters changed after set_params:UserWarning")
@parametrize_with_checks([cls(max_epochs=1) for cls in ALL])
def test_sklearn_checks(estimator, check):
    name = check.func.__name__
    if name not in EXPECTED_FAILURES:
        check(estimator)
        return
    _, message = EXPECTED_FAILURES[name]
    with pytest.raises((ValueError, AssertionError)) as raised:
        check(estimator)
    error = raised.value
    # Some checks re-raise the estimator's error as an AssertionError "from" it.
    text = f"{error} {error.__cause__ or ''}"
    assert re.search(message, text), text


# --- the contract on windows and images ------------------------------------------------------


def params_hash(estimator) -> dict[str, str]:
    return {name: joblib.hash(value) for name, value in estimator.get_params().items()}


@pytest.mark.parametrize("cls", ALL, ids=name_of)
def test_contract_on_windows_and_images(cls, fitted):
    clf, X = fitted[cls]
    fresh = clone(clf)
    assert not hasattr(fresh, "module_") and not hasattr(fresh, "classes_")
    assert params_hash(fresh) == params_hash(clf)  # fit left the parameters alone
    assert fresh.fit(X, training_data(cls)[1]) is fresh
    np.testing.assert_array_equal(fresh.predict_proba(X), clf.predict_proba(X))  # idempotent
    assert clf.n_channels_in_ == X.shape[1 if cls is DCNNClassifier else 2]
    assert clf.n_features_in_ == X.shape[1]
    # torch picks other float32 kernels for other batch sizes on some CPUs: last-bit differences
    np.testing.assert_allclose(clf.predict_proba(X[3:7]), clf.predict_proba(X)[3:7], rtol=1e-5,
                               atol=1e-6)
    read_only = X.astype(np.float64)
    read_only.setflags(write=False)
    np.testing.assert_allclose(clf.predict_proba(read_only), clf.predict_proba(X), atol=1e-6)


@pytest.mark.parametrize("cls", ALL, ids=name_of)
def test_pickle_and_joblib_round_trips(cls, fitted, tmp_path):
    clf, X = fitted[cls]
    expected = clf.predict_proba(X)
    joblib.dump(clf, tmp_path / "clf.joblib")
    for loaded in (pickle.loads(pickle.dumps(clf)), joblib.load(tmp_path / "clf.joblib")):
        np.testing.assert_array_equal(loaded.predict_proba(X), expected)
        np.testing.assert_array_equal(loaded.classes_, clf.classes_)


def test_get_params_set_params_and_clone_with_skorch_prefixes():
    clf = LSTMClassifier(module__hidden_size=8, optimizer__weight_decay=1e-4, max_epochs=1)
    params = clf.get_params()
    assert params["module__hidden_size"] == 8 and params["optimizer__weight_decay"] == 1e-4
    assert params["callbacks__gradient_clipping__gradient_clip_value"] == 1.0
    assert not any(name.startswith("_") for name in params)
    clf.set_params(module__num_layers=2, lr=0.05, iterator_train__shuffle=False)
    twin = clone(clf)
    assert twin.get_params(deep=False) == clf.get_params(deep=False)
    X, y = training_data(LSTMClassifier)
    twin.fit(X, y)
    assert (twin.module_.recurrent.hidden_size, twin.module_.recurrent.num_layers) == (8, 2)
    assert twin.optimizer_.param_groups[0]["lr"] == 0.05
    assert twin.optimizer_.param_groups[0]["weight_decay"] == 1e-4
    twin.set_params(module__hidden_size=5)  # skorch rebuilds the module of a fitted net
    assert twin.module_.recurrent.hidden_size == 5 and twin.predict(X).shape == (len(X),)


def test_callback_parameters_by_prefix():
    clf = LSTMClassifier(early_stopping=4, validation_fraction=0.25, max_epochs=2)
    assert clf.get_params()["callbacks__early_stopping__patience"] == 4
    clf.set_params(callbacks__early_stopping__patience=2, callbacks__gradient_clipping=None)
    twin = clone(clf).fit(*training_data(LSTMClassifier))
    callbacks = dict(twin.callbacks_)
    assert callbacks["early_stopping"].patience == 2 and callbacks["early_stopping"].load_best
    assert "gradient_clipping" not in callbacks


# --- seeding ---------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", [LSTMClassifier, DCNNClassifier], ids=name_of)
def test_same_seed_same_model(cls):
    X, y = training_data(cls)
    torch_state = torch.get_rng_state()
    first = tiny(cls, random_state=7, validation_fraction=0.25).fit(X, y)
    assert torch.equal(torch.get_rng_state(), torch_state)  # fit restores torch's generator
    first = first.predict_proba(X)
    second = tiny(cls, random_state=7, validation_fraction=0.25).fit(X, y).predict_proba(X)
    other = tiny(cls, random_state=8, validation_fraction=0.25).fit(X, y).predict_proba(X)
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(first, other)


def test_unseeded_models_follow_the_global_generators():
    X, y = training_data(LSTMClassifier)
    runs = []
    for _ in range(2):
        torch.manual_seed(0)
        runs.append(tiny(LSTMClassifier, random_state=None).fit(X, y).predict_proba(X))
    np.testing.assert_array_equal(*runs)


# --- labels, validation, early stopping, incremental training --------------------------------


def test_string_labels_round_trip():
    X, y = impulse_trains(60, n_steps=24, labels=["SF2", "Norm", "SF1"])
    clf = tiny(CNN1DClassifier).fit(X, y)
    assert clf.classes_.tolist() == ["Norm", "SF1", "SF2"]
    assert set(clf.predict(X)) <= {"Norm", "SF1", "SF2"}
    assert clf.predict_proba(X).shape == (60, 3) and 0 <= clf.score(X, y) <= 1


def test_integer_labels_keep_their_values():
    X, y = impulse_trains(60, n_steps=24, labels=[3, 7, 10])
    clf = tiny(CNN1DClassifier).fit(X, y)
    assert clf.classes_.tolist() == [3, 7, 10] and set(clf.predict(X)) <= {3, 7, 10}


def test_declared_classes_may_be_missing_from_y():
    X, y = impulse_trains(40, n_steps=24, labels=["a", "b", "c"])
    clf = tiny(CNN1DClassifier, classes=["a", "b", "c", "d"]).fit(X, y)
    assert clf.predict_proba(X).shape == (40, 4) and clf.classes_.tolist() == list("abcd")


def test_validation_split_scores_decoded_labels():
    X, y = impulse_trains(200, seed=1, labels=["JF1", "JF2", "JF3"])
    clf = CNN1DClassifier(validation_fraction=0.2, random_state=0).fit(X, y)
    last = clf.history[-1]
    assert sum(batch.get("valid_batch_size", 0) for batch in last["batches"]) == 40
    assert last["valid_acc"] >= 0.9  # compares class indices with encoded targets


def test_verbose_prints_a_plain_line_per_epoch_with_the_time_left(capsys):
    X, y = impulse_trains(40, seed=1, labels=["a", "b", "c"])
    CNN1DClassifier(max_epochs=3, verbose=1, validation_fraction=0.25, random_state=0).fit(X, y)
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0].strip() for line in lines] == ["epoch 1/3", "epoch 2/3", "epoch 3/3"]
    assert "train_loss" in lines[0] and "valid_acc" in lines[0] and "s left)" in lines[0]
    assert lines[-1].endswith("done)") and not any("\x1b" in line for line in lines)


def test_groups_hold_out_whole_runs_for_validation():
    X, y = impulse_trains(90, seed=1, labels=["JF1", "JF2", "JF3"])
    runs = np.repeat(np.arange(9), 10)  # nine runs of ten windows
    clf = CNN1DClassifier(validation_fraction=0.3, max_epochs=2, random_state=0)
    clf.fit(X, y, groups=runs)
    held_out = clf.validation_groups_
    assert 1 <= len(held_out) < 9 and set(held_out) <= set(runs)
    valid = sum(batch.get("valid_batch_size", 0) for batch in clf.history[-1]["batches"])
    assert valid == 10 * len(held_out)  # every window of the held-out runs, no other
    assert CNN1DClassifier(validation_fraction=0.3, max_epochs=1).fit(X, y).validation_groups_ is None
    again = CNN1DClassifier(validation_fraction=0.3, max_epochs=2, random_state=0)
    assert again.fit(X, y, groups=runs).validation_groups_.tolist() == held_out.tolist()


@pytest.mark.parametrize("params, groups, message", [
    ({}, np.repeat(np.arange(9), 10), "set validation_fraction > 0"),
    ({"validation_fraction": 0.2}, np.zeros(90), "holds one run"),
    ({"validation_fraction": 0.2}, np.arange(80), "groups has 80 entries for 90 samples"),
])
def test_bad_groups_are_refused(params, groups, message):
    X, y = impulse_trains(90, seed=1, labels=["JF1", "JF2", "JF3"])
    with pytest.raises(ValueError, match=message):
        CNN1DClassifier(max_epochs=1, **params).fit(X, y, groups=groups)


def test_early_stopping_stops_on_noise():
    X, _ = training_data(LSTMClassifier, n=80)
    y = np.random.default_rng(0).integers(2, size=80)  # nothing to learn
    clf = LSTMClassifier(early_stopping=2, validation_fraction=0.25, max_epochs=40, random_state=0)
    clf.fit(X, y)
    assert len(clf.history) < 40
    assert dict(clf.callbacks_)["early_stopping"].patience == 2
    default = LSTMClassifier(early_stopping=True).get_params()
    assert default["callbacks__early_stopping__patience"] == 5


def test_partial_fit_continues_training():
    X, y = training_data(LSTMClassifier)
    clf = tiny(LSTMClassifier)
    clf.partial_fit(X[:20], y[:20], classes=[0, 1, 2])
    clf.partial_fit(X[20:], y[20:])
    assert len(clf.history) == 4 and clf.classes_.tolist() == [0, 1, 2]
    with pytest.raises(ValueError, match=r"labels \[9\] that are not among the classes"):
        clf.partial_fit(X[:2], [9, 0])
    clf.set_params(warm_start=True).fit(X, y)  # warm start: fit goes on as well
    assert len(clf.history) == 6


# --- paper presets, devices ------------------------------------------------------------------


PAPER_LSTM = {"module__hidden_size": 500, "lr": 0.01, "max_epochs": 20, "batch_size": 50}
PAPER_DCNN = {"lr": 0.001, "max_epochs": 15, "batch_size": 20}


@pytest.mark.parametrize(
    "cls, expected",
    [
        (LSTMClassifier, PAPER_LSTM),
        (RNNClassifier, PAPER_LSTM),
        (CNN1DClassifier, PAPER_DCNN),
        (DCNNClassifier, PAPER_DCNN),
    ],
    ids=lambda value: getattr(value, "__name__", ""),
)
def test_paper_presets(cls, expected):
    params = cls.paper().get_params()
    assert {name: params[name] for name in expected} == expected
    assert params["validation_fraction"] == 0.1
    assert params["optimizer"] is torch.optim.Adam
    assert params["criterion"] is torch.nn.CrossEntropyLoss
    assert cls.paper(device="cuda", max_epochs=3).get_params()["max_epochs"] == 3
    assert cls.paper().get_params()["max_epochs"] == expected["max_epochs"]  # preset intact


def test_paper_lstm_size():
    # Keras's LSTM(500) on 6 channels has 1,014,000 weights; torch adds a second bias
    # vector (4 x 500); the dense layer to 7 classes has 3,507.
    module = LSTMModule(n_channels=6, n_classes=7, hidden_size=500)
    assert sum(p.numel() for p in module.parameters()) == 1_014_000 + 2_000 + 3_507


def test_small_defaults():
    params = LSTMClassifier().get_params()
    assert (params["max_epochs"], params["batch_size"], params["lr"]) == (10, 32, 0.01)
    assert params["validation_fraction"] == 0.0 and params["early_stopping"] is False
    assert params["device"] == "cpu" and params["verbose"] == 0
    assert LSTMClassifier().fit(*training_data(LSTMClassifier)).module_.recurrent.hidden_size == 32


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
@pytest.mark.parametrize("cls", [LSTMClassifier, DCNNClassifier], ids=name_of)
def test_cuda(cls):
    X, y = training_data(cls)
    clf = tiny(cls, device="cuda").fit(X, y)
    assert next(clf.module_.parameters()).is_cuda
    assert clf.predict_proba(X).shape == (len(X), 3)


# --- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", ALL, ids=name_of)
def test_predict_before_fit_raises(cls):
    X, _ = training_data(cls)
    for method in (cls().predict, cls().predict_proba):
        with pytest.raises(NotFittedError):
            method(X)
    with pytest.raises(NotFittedError, match="call fit"):
        cls().initialize()


@pytest.mark.parametrize("cls", ALL, ids=name_of)
@pytest.mark.parametrize("bad, match", [(np.nan, "NaN"), (np.inf, "infinity")])
def test_nan_and_inf_rejected(cls, bad, match, fitted):
    clf, X = fitted[cls]
    X = X.copy()
    X.flat[5] = bad
    with pytest.raises(ValueError, match=match):
        clone(clf).fit(X, training_data(cls)[1])
    with pytest.raises(ValueError, match=match):
        clf.predict(X)


@pytest.mark.parametrize("cls", ALL, ids=name_of)
def test_channel_count_must_match_fit(cls, fitted):
    clf, X = fitted[cls]
    axis = 1 if cls is DCNNClassifier else 2
    more = np.concatenate([X, X.take([0], axis=axis)], axis=axis)
    n = clf.n_channels_in_
    match = f"X has {n + 1} channels, but {cls.__name__} was fitted with {n} channels"
    with pytest.raises(ValueError, match=match):
        clf.predict(more)


@pytest.mark.parametrize("cls", SEQUENCE_CLASSIFIERS, ids=name_of)
def test_sequences_must_be_3d(cls):
    X, y = training_data(cls)
    with pytest.raises(ValueError, match=r"expected 3-D \(n_windows, n_steps, n_channels\)"):
        cls().fit(X[..., 0], y)
    with pytest.raises(ValueError, match="expected 3-D"):
        cls().fit(X[..., np.newaxis], y)


def test_images_must_be_4d_and_large_enough():
    X, y = training_data(DCNNClassifier)
    with pytest.raises(ValueError, match=r"expected 4-D \(n_images, n_channels, height, width\)"):
        DCNNClassifier().fit(X[:, 0], y)
    with pytest.raises(ValueError, match="at least 16x16 pixels, got 8x16"):
        DCNNClassifier().fit(X[:, :, :8], y)


@pytest.mark.parametrize(
    "y, match",
    [
        (np.zeros(40), "needs at least two classes, got \\[0.0\\]"),
        (np.linspace(0, 1, 40), "Unknown label type"),
        (np.zeros((40, 6), dtype=int), "1d array"),
        (np.arange(39) % 2, "inconsistent numbers of samples"),
        (np.r_[np.zeros(20), np.full(20, np.nan)], "Input y contains NaN"),
        (np.array(["a", "b", None, "a"] * 10, dtype=object), "labels must be of one sortable type"),
    ],
    ids=["one class", "continuous", "multi-output", "too short", "NaN", "mixed"],
)
def test_bad_labels_rejected(y, match):
    X, _ = training_data(LSTMClassifier)
    with pytest.raises(ValueError, match=match):
        LSTMClassifier().fit(X, y)


def test_labels_outside_declared_classes_rejected():
    X, _ = training_data(LSTMClassifier)
    y = np.repeat(["a", "b", "c", "d"], 10)
    with pytest.raises(ValueError, match=r"labels \['c', 'd'\] that are not among"):
        LSTMClassifier(classes=["a", "b"]).fit(X, y)
    with pytest.raises(ValueError, match="at least two classes"):
        LSTMClassifier(classes=[]).fit(X, y)


def test_empty_input_rejected():
    for y in ([], [0, 1]):
        with pytest.raises(ValueError, match="0 sample"):
            LSTMClassifier().fit(np.zeros((0, 24, 3)), y)


@pytest.mark.parametrize(
    "params, match",
    [
        ({"validation_fraction": 1.0}, r"validation_fraction must be a number in \[0, 1\)"),
        ({"validation_fraction": -0.1}, r"validation_fraction must be a number in \[0, 1\)"),
        ({"early_stopping": 3}, "early_stopping needs a validation split"),
        ({"early_stopping": 0, "validation_fraction": 0.2}, "early_stopping must be an integer"),
        ({"early_stopping": 2.5, "validation_fraction": 0.2}, "early_stopping must be an integer"),
        ({"warmup_epochs": -1}, "warmup_epochs must be an integer >= 0"),
        ({"warmup_epochs": 1.5}, "warmup_epochs must be an integer >= 0"),
        ({"warmup_epochs": True}, "warmup_epochs must be an integer >= 0"),
        ({"n_init": 0}, "n_init must be an integer >= 1"),
        ({"n_init": 2.0}, "n_init must be an integer >= 1"),
        ({"n_init": True}, "n_init must be an integer >= 1"),
        ({"n_init": 2}, "n_init > 1 keeps the fit with the lowest validation loss"),
    ],
    ids=repr,
)
def test_invalid_parameters_raise_at_fit(params, match):
    with pytest.raises(ValueError, match=match):
        LSTMClassifier(**params).fit(*training_data(LSTMClassifier))


@pytest.mark.parametrize(
    "params, match",
    [
        ({"weights_path": "w.pt"}, "weights_path needs a backbone"),
        ({"backbone": "resnet18", "module": nn.Linear}, "either module or backbone"),
        ({"batchnorm_statistics": "exact"}, "batchnorm_statistics must be one of"),
        ({"batchnorm_statistics": None}, "batchnorm_statistics must be one of"),
    ],
    ids=repr,
)
def test_invalid_dcnn_parameters_raise_at_fit(params, match):
    with pytest.raises(ValueError, match=match):
        DCNNClassifier(**params).fit(*training_data(DCNNClassifier))


# --- learning-rate warm-up -------------------------------------------------------------------


class LearningRates(Callback):
    """Records the learning rate of every training batch."""

    def initialize(self):
        self.rates = []
        return self

    def on_batch_end(self, net, training=False, **kwargs):
        if training:
            self.rates.append(net.optimizer_.param_groups[0]["lr"])


def test_warmup_raises_the_learning_rate_linearly_then_keeps_it():
    X, y = training_data(LSTMClassifier, n=40)  # 4 batches of 10 an epoch
    rates = LearningRates()
    clf = tiny(LSTMClassifier, lr=0.01, batch_size=10, warmup_epochs=2, max_epochs=3,
               callbacks=[("rates", rates)]).fit(X, y)
    np.testing.assert_allclose(rates.rates, [0.01 * k / 8 for k in range(1, 9)] + [0.01] * 4)
    clf.partial_fit(X, y)  # continues the schedule: no second warm-up
    np.testing.assert_allclose(rates.rates[12:], [0.01] * 12)
    assert [name for name, _ in clf.callbacks_].count("warmup") == 1


def test_no_warmup_by_default():
    rates = LearningRates()
    clf = tiny(LSTMClassifier, lr=0.01, batch_size=10, callbacks=[("rates", rates)])
    clf.fit(*training_data(LSTMClassifier, n=40))
    assert rates.rates == [0.01] * 8 and "warmup" not in dict(clf.callbacks_)


# --- several initialisations ----------------------------------------------------------------


class CountedSplit:
    """A stratified validation split that counts its calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self, dataset, y=None, **kwargs):
        self.calls += 1
        return ValidSplit(0.25, stratified=True, random_state=0)(dataset, y, **kwargs)


def test_n_init_keeps_the_fit_with_the_lowest_validation_loss():
    X, y = training_data(LSTMClassifier)
    split = CountedSplit()
    settings = {"n_init": 3, "max_epochs": 3, "random_state": 1}
    torch_state = torch.get_rng_state()
    clf = tiny(LSTMClassifier, train_split=split, **settings).fit(X, y)
    assert torch.equal(torch.get_rng_state(), torch_state)  # torch's generator restored
    losses = clf.init_validation_losses_
    assert losses.shape == (3,) and len(set(losses)) == 3  # three different fits
    assert losses.argmin() == 1  # kept: not the last fit (seed 1 on these data)
    assert split.calls == 1  # one validation split, shared by the three
    # The kept module and its history belong together: its last epoch's validation loss
    # (the weights training left) is the smallest.
    assert len(clf.history_) == 3
    np.testing.assert_allclose(clf.history_[-1, "valid_loss"], losses.min(), rtol=1e-6)
    # The first initialisation is the fit n_init=1 gives.
    single = tiny(LSTMClassifier, train_split=CountedSplit(), **{**settings, "n_init": 1})
    np.testing.assert_allclose(single.fit(X, y).init_validation_losses_, losses[:1], rtol=1e-6)
    again = tiny(LSTMClassifier, train_split=CountedSplit(), **settings).fit(X, y)
    np.testing.assert_array_equal(again.predict_proba(X), clf.predict_proba(X))


def test_n_init_restarts_only_a_new_module():
    X, y = training_data(LSTMClassifier)
    clf = tiny(LSTMClassifier, n_init=2, validation_fraction=0.25).partial_fit(X, y)
    losses = clf.init_validation_losses_.copy()
    clf.partial_fit(X, y)  # continues the kept module
    assert len(clf.history_) == 4
    np.testing.assert_array_equal(clf.init_validation_losses_, losses)


def test_no_validation_split_no_validation_losses():
    X, y = training_data(LSTMClassifier)
    assert tiny(LSTMClassifier).fit(X, y).init_validation_losses_ is None


# --- BatchNorm statistics --------------------------------------------------------------------


def test_precise_batchnorm_statistics_are_those_of_the_final_weights():
    """With batches that divide the images, the first BatchNorm's recomputed mean is the mean
    of its inputs over all images; the weights are those of the same fit without it."""
    X, y = training_data(DCNNClassifier, n=40)
    settings = {"batch_size": 10}
    running = tiny(DCNNClassifier, **settings).fit(X, y)
    precise = tiny(DCNNClassifier, batchnorm_statistics="precise", **settings).fit(X, y)
    for (name, weight), (_, same) in zip(running.module_.named_parameters(),
                                         precise.module_.named_parameters()):
        assert torch.equal(weight, same), name
    first = batchnorm_layers(precise.module_)[0]
    stem = precise.module_.features[0]  # the compact stem: one convolution, then BatchNorm
    with torch.no_grad():
        inputs = stem(torch.as_tensor(X))
    np.testing.assert_allclose(first.running_mean.numpy(), inputs.mean(dim=(0, 2, 3)).numpy(),
                               rtol=1e-4, atol=1e-6)
    assert not np.allclose(batchnorm_layers(running.module_)[0].running_mean.numpy(),
                           first.running_mean.numpy())
    assert first.momentum == 0.1 and precise.module_.training == running.module_.training
    assert [name for name, _ in precise.callbacks_][-1] == "batchnorm_statistics"


def test_precise_batchnorm_runs_after_early_stopping_and_skips_nets_without_batchnorm():
    X, y = training_data(DCNNClassifier, n=40)
    clf = tiny(DCNNClassifier, batchnorm_statistics="precise", validation_fraction=0.25,
               early_stopping=1, max_epochs=3).fit(X, y)
    names = [name for name, _ in clf.callbacks_]
    assert names.index("early_stopping") < names.index("batchnorm_statistics")
    no_batchnorm = DCNNClassifier(module=FlatImageModule, batchnorm_statistics="precise",
                                  max_epochs=1, random_state=0)
    assert no_batchnorm.fit(X, y).predict(X).shape == (40,)


class FlatImageModule(nn.Module):
    """16x16 images to logits through one linear layer: no BatchNorm."""

    def __init__(self, n_channels, n_classes):
        super().__init__()
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(n_channels * 16 * 16, n_classes))

    def forward(self, x):
        return self.head(x)


# --- torchvision backbones -------------------------------------------------------------------


@pytest.mark.skipif(HAS_TORCHVISION, reason="torchvision is installed")
def test_backbone_without_torchvision_says_so():
    with pytest.raises(ImportError, match="backbone='resnet18' needs torchvision"):
        DCNNClassifier(backbone="resnet18").fit(*training_data(DCNNClassifier))


class TinyVisionNet(nn.Module):
    """Stands in for a torchvision classifier: RGB stem, ImageNet-sized head."""

    def __init__(self):
        super().__init__()
        self.stem = nn.Conv2d(3, 4, 3, padding=1)
        self.pool = nn.AdaptiveAvgPool2d(1)
        self.fc = nn.Linear(4, 1000)

    def forward(self, x):
        return self.fc(self.pool(torch.relu(self.stem(x))).flatten(1))


@pytest.fixture
def fake_torchvision(monkeypatch):
    """A stand-in ``torchvision.models`` that knows one model, "tiny"."""
    models = types.SimpleNamespace(
        list_models=lambda: ["tiny"],
        get_model=lambda name, weights=None: TinyVisionNet(),
    )
    monkeypatch.setitem(sys.modules, "torchvision", types.ModuleType("torchvision"))
    monkeypatch.setitem(sys.modules, "torchvision.models", models)


def test_backbone_adapts_channels_head_and_loads_weights(fake_torchvision, tmp_path):
    source = TinyVisionNet()
    torch.save(source.state_dict(), tmp_path / "tiny.pt")
    gray = TorchvisionBackbone(1, 5, name="tiny", weights_path=tmp_path / "tiny.pt")
    # A gray image sees the sum of the RGB kernels: the response to the image in RGB.
    torch.testing.assert_close(gray.net.stem.weight, source.stem.weight.sum(dim=1, keepdim=True))
    torch.testing.assert_close(gray.net.stem.bias, source.stem.bias)
    assert gray.net.fc.out_features == 5
    image = torch.rand(2, 1, 16, 16)
    torch.testing.assert_close(
        gray.net.pool(torch.relu(gray.net.stem(image))),
        source.pool(torch.relu(source.stem(image.expand(-1, 3, -1, -1)))),
    )
    rgb = TorchvisionBackbone(3, 5, name="tiny", weights_path=tmp_path / "tiny.pt")
    torch.testing.assert_close(rgb.net.stem.weight, source.stem.weight)
    with pytest.raises(ValueError, match="torchvision has no model 'nope'"):
        TorchvisionBackbone(3, 5, name="nope")


def test_dcnn_with_a_backbone(fake_torchvision, tmp_path):
    torch.save(TinyVisionNet().state_dict(), tmp_path / "tiny.pt")
    X, y = training_data(DCNNClassifier)
    clf = DCNNClassifier(backbone="tiny", weights_path=str(tmp_path / "tiny.pt"), max_epochs=2)
    clf.fit(X, y)
    assert isinstance(clf.module_, TorchvisionBackbone)
    assert clf.predict_proba(X).shape == (len(X), 3)


@pytest.mark.skipif(not HAS_TORCHVISION, reason="torchvision is not installed")
@pytest.mark.parametrize("backbone", ["resnet18", "mobilenet_v3_small"])
def test_torchvision_backbones(backbone):
    X, y = stripe_images(12, size=32)
    clf = DCNNClassifier(backbone=backbone, max_epochs=1, batch_size=4, random_state=0)
    assert clf.fit(X, y).predict_proba(X).shape == (12, 3)


def test_densenet121_has_the_imagenet_architecture():
    """Blocks 6-12-24-16, growth 32, bottleneck 4, 64-map stem: torchvision's 7 978 856
    parameters with ImageNet's head."""
    net = DenseNet121Module(n_channels=3, n_classes=1000)
    assert sum(p.numel() for p in net.parameters()) == 7_978_856
    dense = [m for m in net.modules() if type(m).__name__ == "_DenseLayer"]
    assert len(dense) == 6 + 12 + 24 + 16
    assert net.eval()(torch.zeros(1, 3, 32, 32)).shape == (1, 1000)
    with pytest.raises(ValueError, match="stem must be"):
        DenseNetModule(1, 2, stem="big")


@pytest.mark.skipif(HAS_TORCHVISION, reason="torchvision is installed")
def test_densenet121_backbone_without_torchvision_is_our_own():
    X, y = stripe_images(6, size=32)
    clf = DCNNClassifier(backbone="densenet121", max_epochs=1, batch_size=6,
                         validation_fraction=0, random_state=0)
    assert clf.fit(X, y).predict_proba(X).shape == (6, 3)
    assert isinstance(clf.module_, DenseNet121Module)
    with pytest.raises(ImportError, match="needs torchvision"):  # ImageNet weights: torchvision's
        DCNNClassifier(backbone="densenet121", weights_path="w.pt").fit(X, y)


@pytest.mark.skipif(HAS_TORCHVISION, reason="torchvision is installed")
def test_a_backbone_leaves_out_the_built_in_densenet_parameters():
    from gluondiag.pipeline import make_typer

    typer = make_typer(dcnn__backbone="densenet121", dcnn__max_epochs=1,
                       dcnn__validation_fraction=0, cwt__image_size=(32, 32))
    X = np.random.default_rng(0).normal(size=(4, 256, 1)).astype(np.float32)
    typer.fit(X, ["a", "b", "a", "b"])
    assert isinstance(typer.named_steps["dcnn"].module_, DenseNet121Module)
