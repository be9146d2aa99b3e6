"""OrderTrackingFeatures on windows whose impacts are locked to each motor's shaft angle
(joint_helpers); the order-analysis core it reads is tested in test_orders."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import threadpoolctl
from sklearn.base import clone

from gluondiag.channels import ACCELEROMETERS, WITH_ANGLES
from gluondiag.features import OrderTrackingFeatures
from gluondiag.features.order_tracking import BATCH_WINDOWS, _batches
from joint_helpers import FS, impact_windows, shaft_windows


def test_a_ball_defects_pairs_stand_at_its_joint_and_not_at_an_outer_race_defect():
    # joint_helpers' ball defect strikes both races in half the spins, through the load zone
    faults = np.array([[0, 0, 6, 0, 0, 0]] * 4 + [[0] * 6] * 4 + [[0, 0, 2, 0, 0, 0]] * 4)
    X = impact_windows(faults, seed=3, widths_mm=np.full(faults.shape, 0.4))
    features = OrderTrackingFeatures(fs=FS).fit(X)
    pairs = features.joint_features(X)[:, :, list(features.feature_names_).index(
        "2bsf_pairs_full_z")]
    healthy = np.quantile(pairs[4:8], 0.95)
    assert np.all(pairs[:4, 2] > 2 * healthy)
    assert np.all(pairs[8:, 2] < healthy)


@pytest.fixture(scope="module")
def windows():
    """OFY at joint 2, IF at joint 5, and a healthy window."""
    faults = np.array([[0, 3, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0], [0] * 6])
    return impact_windows(faults, seed=1), faults


def test_the_defect_lines_stand_at_the_faulty_joint_only(windows):
    X, faults = windows
    features = OrderTrackingFeatures(fs=FS).fit(X)
    F = features.joint_features(X)
    names = features.feature_names_
    bpfo, bpfi = F[..., names.index("bpfo_z")], F[..., names.index("bpfi_z")]
    assert bpfo[0, 1] > 10.0 and bpfi[1, 4] > 15.0
    others = np.ones((3, 6), bool)
    others[0, 1] = others[1, 4] = False
    assert bpfo[others].max() < 4.0 and bpfi[others].max() < 4.0
    # every joint turns in step here, so the OFY lines of joint 2 stand at joints 1 and 3's
    # orders too, but loudest in joint 2's own channel: their neighbour feature says so
    beside = F[0, :, names.index("bpfo_neighbour_z")]
    assert beside[0] > 10.0 and beside[2] > 10.0 and beside[1] < bpfo[0, 1] / 2
    shares = F[..., [i for i, n in enumerate(names) if n.startswith("bpfo_share")]]
    np.testing.assert_allclose(shares.sum(axis=-1), 1.0)
    ring_bin = np.argmin(np.abs(features.frequencies_ - 2_000.0))  # joint 2 rings at 2 kHz
    assert abs(np.argmax(shares[0, 1]) - ring_bin) <= 1
    profile = F[0, 1, [i for i, n in enumerate(names) if n.startswith("bpfo_bin_z")]]
    assert abs(np.argmax(profile) - ring_bin) <= 1 and profile.max() > 30.0
    np.testing.assert_allclose(F[..., names.index("revolutions")], 15.0, atol=0.2)


def test_a_joint_that_does_not_turn_gets_neutral_features(windows):
    X = impact_windows([[0, 3, 0, 0, 0, 0]], seed=2, still=(1,))
    features = OrderTrackingFeatures(fs=FS).fit(X)
    F = features.joint_features(X)[0, 1]
    names = features.feature_names_
    assert F[names.index("revolutions")] == 0.0 and F[names.index("bpfo_z")] == 0.0


def test_transform_flattens_joint_by_joint_and_names_every_feature(windows):
    X, _ = windows
    features = OrderTrackingFeatures(fs=FS).fit(X)
    flat, per_joint = features.transform(X), features.joint_features(X)
    assert flat.shape == (3, 6 * features.n_joint_features_) and flat.dtype == np.float64
    np.testing.assert_array_equal(flat, per_joint.reshape(3, -1))
    names = features.get_feature_names_out()
    assert len(names) == flat.shape[1] and names[0] == "j1_bpfo_z" and names[-1] == \
        "j6_floor_level"


def test_any_machine_by_its_units_gear_ratios_and_neighbours():
    # two shafts, not an arm: the units come from the gear ratios, the neighbours are given
    X = shaft_windows([[0, 3], [3, 0], [0, 0]], seed=0)
    channels = ("acc[1]", "acc[2]", "q[1]", "q[2]")
    features = OrderTrackingFeatures(fs=FS, channels=channels, gear_ratio=[1.0, 1.0],
                                     neighbours=[[2], [1]]).fit(X)
    F = features.joint_features(X)
    names = features.feature_names_
    bpfo = F[..., names.index("bpfo_z")]
    assert F.shape == (3, 2, 162) and features.n_units_ == 2
    assert bpfo[0, 1] > 10.0 and bpfo[1, 0] > 10.0
    assert bpfo[0, 0] < 4.0 and bpfo[1, 1] < 4.0 and bpfo[2].max() < 4.0
    np.testing.assert_allclose(F[2, :, names.index("revolutions")], [50.0, 18.0], atol=0.3)
    assert list(features.get_feature_names_out()[[0, -1]]) == ["j1_bpfo_z", "j2_floor_level"]
    alone = OrderTrackingFeatures(fs=FS, channels=channels, gear_ratio=[1.0, 1.0],
                                  neighbours=[[], []]).fit(X).joint_features(X)
    assert np.all(alone[..., names.index("bpfo_neighbour_z")] == 0.0)
    assert alone[0, 1, names.index("bpfo_z")] == bpfo[0, 1]


def test_estimator_contract(windows):
    X, _ = windows
    estimator = OrderTrackingFeatures(fs=FS, samples_per_rev=30)
    params = estimator.get_params()
    fitted = clone(estimator).fit(X)
    assert fitted.get_params() == params and clone(fitted).get_params() == params
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(fitted)).transform(X),
                                  fitted.transform(X))
    read_only = X.copy()
    read_only.setflags(write=False)
    np.testing.assert_allclose(fitted.transform(read_only), fitted.transform(X))
    # one window alone or in a batch: the same to float32 rounding (the band power is one float32
    # matrix product, and BLAS may round a product of other shape differently: 2e-6 seen on AMD)
    np.testing.assert_allclose(fitted.transform(X[1:2]), fitted.transform(X)[1:2], rtol=2e-5)


def test_windows_without_the_angles_are_refused_naming_the_channels(windows):
    X, _ = windows
    with pytest.raises(ValueError, match=r"order tracking needs channel\(s\) q\[1\], q\[2\]"):
        OrderTrackingFeatures(fs=FS, channels=ACCELEROMETERS).fit(X[:, :, :6])
    with pytest.raises(ValueError, match="X has 6 channels, but the layout names 12"):
        OrderTrackingFeatures(fs=FS).fit(X[:, :, :6])
    fitted = OrderTrackingFeatures(fs=FS).fit(X)
    with pytest.raises(ValueError, match="12 channels"):
        fitted.transform(X[:, :, :10])
    with pytest.raises(ValueError, match="unknown channel"):
        OrderTrackingFeatures(fs=FS, channels=WITH_ANGLES[:11] + ("gyro[1]",)).fit(X)


@pytest.mark.parametrize("params, match", [
    ({"fs": 100.0}, "Nyquist"),
    ({"fs": -1.0}, "fs must be a positive"),
    ({"fs": FS, "frame": 1}, "frame must be an integer >= 2"),
    ({"fs": FS, "samples_per_rev": 2}, "samples_per_rev"),
    ({"fs": FS, "samples_per_rev": 16}, "resolves orders up to 8; the bearing lines"),
    ({"fs": FS, "min_speed": 0.0}, "min_speed must be positive"),
    ({"fs": FS, "gear_ratio": [1.0, 2.0]}, r"unknown channel\(s\) acc\[3\].*j = 1-2"),
    ({"fs": FS, "gear_ratio": []}, "gear_ratio must be one positive number per unit"),
    ({"fs": FS, "gear_ratio": [1.0, 0.0, 1, 1, 1, 1]}, "one positive number per unit"),
    ({"fs": FS, "neighbours": [[2]] * 5}, "neighbours names 5 units, the gear ratios 6"),
    ({"fs": FS, "neighbours": [[1], [1], [2], [3], [4], [5]]}, "unit 1's neighbours"),
    ({"fs": FS, "neighbours": [[7], [1], [2], [3], [4], [5]]}, "among 1-6"),
    ({"fs": FS, "neighbours": [2, 1, 2, 3, 4, 5]}, "one sequence of unit numbers per unit"),
])
def test_invalid_parameters_are_refused_at_fit(windows, params, match):
    X, _ = windows
    with pytest.raises(ValueError, match=match):
        OrderTrackingFeatures(**params).fit(X)


def test_nan_and_short_windows_are_refused(windows):
    X, _ = windows
    bad = X.copy()
    bad[0, 10, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        OrderTrackingFeatures(fs=FS).fit(bad)
    with pytest.raises(ValueError, match="shorter than one frame"):
        OrderTrackingFeatures(fs=FS).fit(X[:, :20])


def test_parallel_batches_give_the_same_features(windows):
    X = np.concatenate([windows[0]] * 4)  # 12 windows: two batches
    one = OrderTrackingFeatures(fs=FS).fit(X).joint_features(X)
    two = OrderTrackingFeatures(fs=FS, n_jobs=2).fit(X).joint_features(X, progress=True)
    np.testing.assert_array_equal(one, two)


def test_a_windows_features_do_not_depend_on_the_windows_judged_with_it(windows):
    """The same bits alone, in batches of any size and on several BLAS threads: a verdict at
    its threshold cannot flip with what else was sent to predict."""
    X = np.concatenate([windows[0]] * 4)[:11]  # 11 windows: batches of 8 and 3, or 6 and 5
    features = OrderTrackingFeatures(fs=FS).fit(X)
    batched = features.joint_features(X)
    alone = np.concatenate([features.joint_features(X[i:i + 1]) for i in range(len(X))])
    np.testing.assert_array_equal(batched, alone)
    with threadpoolctl.threadpool_limits(2):
        np.testing.assert_array_equal(features.joint_features(X[2:9]), batched[2:9])


def test_batches_share_the_windows_evenly_among_the_workers():
    sizes = lambda n, workers: [b.stop - b.start for b in _batches(n, workers)]  # noqa: E731
    assert sizes(40, 2) == [7, 6, 7, 7, 6, 7]  # 20 windows a worker (batches of 8: 24 and 16)
    assert sizes(40, 1) == [8] * 5
    assert sizes(8, 2) == [8] and sizes(9, 2) == [4, 5] and sizes(0, 2) == []
    assert sum(sizes(1001, 3)) == 1001 and max(sizes(1001, 3)) <= BATCH_WINDOWS


@pytest.mark.parametrize("revolutions", [3.0, 3.7, 4.5, 6.0])
def test_short_turns_give_finite_features_neutral_below_a_floor(revolutions):
    X = impact_windows([[0, 3, 0, 0, 0, 0]], seed=3, revolutions=revolutions)
    features = OrderTrackingFeatures(fs=FS).fit(X)
    F = features.joint_features(X)[0]
    names = features.feature_names_
    assert np.all(np.isfinite(F))
    turned = F[:, names.index("revolutions")]  # the frames above min_speed: a bit less
    assert np.all(turned < revolutions) and np.all(turned > revolutions - 0.3)
    neutral = F[:, names.index("bpfo_z")] == 0.0
    np.testing.assert_array_equal(neutral, turned < 2.1 / features.floor_halfwidth)


# --- the neighbour gate: a neighbour's impacts left out of a joint's own channel -------------

LEAK = (0.2, 0.5)  # the arm carries a joint's impacts to j - 1 at 0.2 and to j + 1 at 0.5


@pytest.fixture(scope="module")
def single_faults():
    """One OFY window per joint whose impacts leak to its neighbours, and a healthy one."""
    faults = np.vstack([3 * np.eye(6, dtype=int), np.zeros((1, 6), int)])
    return impact_windows(faults, seed=5, leak=LEAK, gain=8.0), faults


def test_the_gate_learns_which_sensor_hears_which_joints_impacts(single_faults):
    X, faults = single_faults
    boundary = OrderTrackingFeatures(fs=FS).fit(X, faults).gate_boundary_
    assert boundary.shape == (6, 6)
    np.testing.assert_allclose(boundary * boundary.T, 1.0, rtol=1e-6)
    for j in range(5):
        # joint j + 1's impacts reach sensor j at 0.2, joint j's reach sensor j + 1 at 0.5:
        # at sensor j, frames quieter than about sqrt(0.2² / 0.5²) = 0.4 of sensor j + 1 (more:
        # the noise adds to both) are j + 1's
        assert 0.4 < boundary[j, j + 1] < 0.75 and boundary[j + 1, j] > 1.3


def test_a_neighbours_impacts_heard_in_a_joints_channel_are_left_out_of_it(single_faults):
    X, faults = single_faults
    # joint 4 strikes hard, in step with joint 5 (every joint sweeps alike here), so without
    # the gate its impacts stand at joint 5's own orders in joint 5's channel
    loud = impact_windows([[0, 0, 0, 3, 0, 0]], seed=6, leak=LEAK, gain=6.0)
    gated = OrderTrackingFeatures(fs=FS).fit(X, faults)
    plain = OrderTrackingFeatures(fs=FS, neighbour_gate=False).fit(X, faults)
    assert plain.gate_boundary_ is None
    column = gated.feature_names_.index("bpfo_z")
    heard = plain.joint_features(loud)[0, :, column]
    kept = gated.joint_features(loud)[0, :, column]
    assert heard[4] > 10.0 and kept[4] < heard[4] / 4   # joint 5: the neighbour's lines go
    assert kept[3] > 10.0 and kept[3] > 0.8 * heard[3]   # joint 4 keeps its own


def test_fit_measures_how_much_of_a_defects_lines_each_neighbours_sensor_hears():
    # six OFY windows per joint; joint j's impacts reach sensor j + 1 at 0.5, sensor j - 1 at
    # 0.2 of their amplitude: line power (of the power envelope) goes as its fourth power
    faults = np.vstack([3 * np.eye(6, dtype=int)] * 6)
    X = impact_windows(faults, seed=9, leak=LEAK, gain=8.0)
    heard = OrderTrackingFeatures(fs=FS).fit(X, faults).heard_level_
    assert heard.shape == (6, 6, 3)
    outer = heard[..., 0]
    for j in range(6):
        near = [k for k in (j - 1, j + 1) if 0 <= k < 6]
        assert np.all(np.isnan(np.delete(outer[j], near)))
        assert np.all(outer[j, near] < -0.5)       # a neighbour hears less than the source
    for j in range(5):
        assert outer[j, j + 1] > outer[j + 1, j] + 0.5   # 0.5 of the amplitude beats 0.2
    assert OrderTrackingFeatures(fs=FS).fit(X).heard_level_ is None


def test_without_fault_codes_the_gate_is_not_learned(single_faults):
    X, faults = single_faults
    assert OrderTrackingFeatures(fs=FS).fit(X).gate_boundary_ is None
    labels_per_window = np.arange(len(X))       # e.g. a label per window in a Pipeline
    assert OrderTrackingFeatures(fs=FS).fit(X, labels_per_window).gate_boundary_ is None
    healthy_only = np.zeros_like(faults)        # no impacts to measure the coupling on
    assert OrderTrackingFeatures(fs=FS).fit(X, healthy_only).gate_boundary_ is None


def test_features_pickled_by_0_9_0_load_without_the_in_step_reading(single_faults):
    """0.9.1 added ``heard_level_``; a 0.9.0 artifact (the same series) gets None, and the
    same features."""
    X, faults = single_faults
    fitted = OrderTrackingFeatures(fs=FS).fit(X, faults)
    old = pickle.loads(pickle.dumps(fitted))
    del old.heard_level_                             # what 0.9.0 pickled
    restored = pickle.loads(pickle.dumps(old))
    assert restored.heard_level_ is None
    np.testing.assert_array_equal(restored.transform(X[:2]), fitted.transform(X[:2]))
