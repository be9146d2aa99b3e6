"""The per-joint diagnoser: detection at a set false-alarm rate, type, width, "not observable",
evidence over windows, the estimator contract and bad input; first on windows with
angle-locked impacts (joint_helpers), then on the FMU's own runs."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from sklearn.base import clone

from gluondiag import labels, persist
from gluondiag.channels import ACCELEROMETERS
from gluondiag.features import OrderTrackingFeatures
from gluondiag.pipeline import JointDiagnoser, JointEvidence, JointVerdict
from gluondiag.pipeline._joint_verdict import DEFAULT_CYCLE_CORRELATION, _beside_faulty
from gluondiag.pipeline.joint_diagnoser import joint_scores
from gluondiag.plant import Scenario, simulate
from joint_helpers import FS, impact_windows, shaft_windows


def random_faults(n, seed, p=0.3):
    rng = np.random.default_rng(seed)
    faults = np.where(rng.uniform(size=(n, 6)) < p, rng.integers(1, 6, size=(n, 6)), 0)
    widths = np.where(faults > 0, rng.uniform(0.35, 0.7, size=(n, 6)), 0.0)
    return faults, widths


@pytest.fixture(scope="module")
def data():
    """60 training and 30 test windows, each joint faulty with probability 0.3."""
    Y, W = random_faults(90, seed=0)
    X = impact_windows(Y, widths_mm=W, seed=0)
    return X[:60], Y[:60], 1e-3 * W[:60], X[60:], Y[60:], 1e-3 * W[60:]


@pytest.fixture(scope="module")
def model(data):
    X, Y, W, *_ = data
    return JointDiagnoser(fs=FS).fit(X, Y, defect_width=W, groups=np.arange(len(X)))


def test_detects_types_and_sizes_each_joint_of_new_windows(model, data):
    *_, X, Y, W = data
    predicted = model.predict(X)
    scores = joint_scores(predicted, Y)
    assert scores["joint"] >= 0.95 and scores["false_alarm_rate"] <= 0.02
    assert scores["detection_rate"] >= 0.9 and scores["stage2"] >= 0.85
    assert scores["not_observable"] == 0.0
    width, interval = model.predict_width(X)
    found = (predicted > 0) & (Y > 0)
    assert np.nanmean(np.abs(width[found] - W[found])) < 0.05e-3
    assert np.all(np.isnan(width[predicted == 0]))
    assert np.all(interval[found][:, 0] <= width[found]) and \
        np.all(width[found] <= interval[found][:, 1])
    assert model.score(X, Y) == pytest.approx(np.mean(np.all(predicted == Y, axis=1)))


def test_thresholds_hold_the_false_alarm_rate_on_out_of_fold_healthy_scores(model):
    oof = model.oof_scores_
    healthy = ~oof["faulty"]
    z = oof["z"][healthy]
    assert np.mean(z > model.thresholds_[0]) <= model.false_alarm_rate + 1.0 / healthy.sum()
    assert model.thresholds_.shape == (model.max_windows,)
    assert np.all(np.diff(model.thresholds_) <= 0)  # more windows: no higher threshold
    assert model.thresholds_[-1] < 0.7 * model.thresholds_[0]


def test_with_a_confidence_the_rate_holds_for_most_training_sets_not_on_average():
    from scipy.stats import norm

    from gluondiag.pipeline.evidence import false_alarm_thresholds

    rng = np.random.default_rng(0)
    realised = {confidence: [] for confidence in (None, 0.9)}
    for _ in range(300):
        healthy = rng.normal(size=400)
        for confidence in realised:
            threshold = false_alarm_thresholds(healthy, 0.05, 1, confidence=confidence)[0]
            realised[confidence].append(norm.sf(threshold))  # the true false-alarm rate
    held = {c: np.mean(np.asarray(r) <= 0.05) for c, r in realised.items()}
    assert held[0.9] >= 0.85 and 0.3 <= held[None] <= 0.7, held
    # fewer independent scores than scores (overlapping windows): a higher threshold
    healthy = rng.normal(size=400)
    assert false_alarm_thresholds(healthy, 0.05, 1, confidence=0.9, n_independent=80)[0] > \
        false_alarm_thresholds(healthy, 0.05, 1, confidence=0.9)[0]
    with pytest.raises(ValueError, match="confidence must be in"):
        false_alarm_thresholds(healthy, 0.05, 1, confidence=1.0)
    with pytest.raises(ValueError, match="n_independent must be a positive integer"):
        false_alarm_thresholds(healthy, 0.05, 1, confidence=0.9, n_independent=0)


def test_predict_proba_is_calibrated_shaped_and_sums_to_one(model, data):
    *_, X, Y, _ = data
    proba = model.predict_proba(X)
    assert proba.shape == (len(X), 6, 7) and np.all(proba >= 0)  # codes 0-6
    np.testing.assert_allclose(proba.sum(axis=-1), 1.0)
    p_faulty = 1.0 - proba[..., 0]
    assert p_faulty[Y > 0].mean() > 0.8 and p_faulty[Y == 0].mean() < 0.2
    typed = model.predict(X) > 0
    np.testing.assert_array_equal(proba[typed][:, 1:].argmax(axis=1) + 1,
                                  model.predict(X)[typed])


def test_types_a_ball_defect_beside_the_race_defects():
    """Trained with ball defects (code 6) among the types, the typer names them on new
    windows from their 2 x BSF lines, and still tells the races."""
    rng = np.random.default_rng(3)
    Y = np.where(rng.uniform(size=(90, 6)) < 0.3, rng.integers(1, 7, size=(90, 6)), 0)
    W = np.where(Y > 0, rng.uniform(0.4, 0.7, size=Y.shape), 0.0)
    X = impact_windows(Y, widths_mm=W, seed=3)
    model = JointDiagnoser(fs=FS).fit(X[:60], Y[:60], defect_width=1e-3 * W[:60])
    predicted, truth = model.predict(X[60:]), Y[60:]
    assert 6 in model.stage2_classes_
    found = (predicted > 0) & (truth > 0)
    ball, race = found & (truth == 6), found & (truth != 6)
    assert ball.sum() >= 5 and np.mean(predicted[ball] == 6) >= 0.8
    assert np.mean(predicted[race] == truth[race]) >= 0.75
    assert np.mean(predicted[truth == 0] > 0) <= 0.02


def test_ball_lines_are_read_only_by_a_model_that_learned_ball_defects(model):
    names = np.asarray(model.features_.feature_names_)
    read = names[sorted({c for kind in ("own lines", "shares", "profiles", "levels")
                         for c in model._columns(kind)})]
    assert not model.reads_ball_ and not any("bsf" in name for name in read)
    assert any("bsf" in name for name in names)   # computed, not read


def test_a_joint_that_never_turns_is_not_observable_never_healthy(model):
    X = impact_windows([[0, 3, 0, 0, 0, 0]], seed=5, still=(1, 3))
    codes = model.predict(X)[0]
    assert codes[1] == codes[3] == labels.NOT_OBSERVABLE
    assert labels.code_name(codes[1]) == "n/o"
    proba = model.predict_proba(X)[0, 1]
    np.testing.assert_allclose(proba.sum(), 1.0)
    verdict = model.verdict(model.evidence(X))
    assert verdict.n_windows[1] == 0 and np.isnan(verdict.statistic[1])
    assert model.stage_scores(X, [[0, 3, 0, 0, 0, 0]])["not_observable"] == pytest.approx(2 / 6)


def test_evidence_of_consecutive_windows_finds_what_one_window_misses(model):
    faults = np.zeros((8, 6), dtype=int)
    faults[:, 2] = 3
    X = impact_windows(faults, widths_mm=np.full((8, 6), 0.24), seed=9)
    evidence = model.evidence(X)
    single = model.predict(X)[:, 2]
    verdict = model.verdict(evidence)
    assert isinstance(verdict, JointVerdict) and verdict.n_windows.tolist() == [8] * 6
    assert np.mean(single > 0) < 0.5 and verdict.codes[2] > 0
    assert verdict.statistic[2] > verdict.threshold[2]
    assert verdict.p_faulty[2] > np.median(1.0 - model.predict_proba(X)[:, 2, 0])
    assert verdict.threshold[2] == pytest.approx(model.thresholds_[7])
    assert verdict.as_dict()["names"][2] == labels.code_name(verdict.codes[2])
    # in bearing terms: the outer race, whichever housing direction it is typed as
    assert verdict.codes[2] in (2, 3) and verdict.locations[2] == ("outer race",)
    assert verdict.as_dict()["locations"][:3] == [[], [], ["outer race"]]
    last = model.verdict(evidence.last(1))
    assert last.n_windows.tolist() == [1] * 6


def test_the_cycle_correlation_is_measured_on_windows_of_a_run_that_share_no_samples(data):
    """... and that hold a whole cycle of their program, where the cycles are given."""
    X, Y, W, *_ = data
    runs = np.arange(len(X)) // 3          # 20 runs of three windows, one window length apart
    starts = (np.arange(len(X)) % 3) * X.shape[1]
    measured = JointDiagnoser(fs=FS).fit(X, Y, defect_width=W, groups=runs,
                                         window_start=starts)
    assert measured.cycle_correlation_slots_ >= 20
    assert 0.0 <= measured.cycle_correlation_ < 1.0
    # overlapping windows (or none given) cannot tell it: the documented default
    overlapping = JointDiagnoser(fs=FS).fit(X, Y, groups=runs, window_start=starts // 10)
    unknown = JointDiagnoser(fs=FS).fit(X, Y, groups=runs)
    for model in (overlapping, unknown):
        assert model.cycle_correlation_slots_ == 0
        assert model.cycle_correlation_ == DEFAULT_CYCLE_CORRELATION
    # only windows that hold a whole cycle of their program repeat what it does to a joint
    window_s = X.shape[1] / FS
    cycles = np.where(runs % 2 == 0, window_s, 3.0 * window_s)
    whole = JointDiagnoser(fs=FS).fit(X, Y, groups=runs, window_start=starts, cycle_s=cycles)
    assert 20 <= whole.cycle_correlation_slots_ < measured.cycle_correlation_slots_
    longer = JointDiagnoser(fs=FS).fit(X, Y, groups=runs, window_start=starts,
                                       cycle_s=np.full(len(X), np.nan))  # none repeats
    assert longer.cycle_correlation_slots_ == 0
    assert longer.cycle_correlation_ == DEFAULT_CYCLE_CORRELATION
    with pytest.raises(ValueError, match="cycle_s must be positive"):
        JointDiagnoser(fs=FS).fit(X, Y, groups=runs, window_start=starts, cycle_s=-cycles)
    fixed = JointDiagnoser(fs=FS, cycle_correlation=0.6).fit(X, Y, groups=runs,
                                                             window_start=starts)
    assert fixed.cycle_correlation_ == 0.6 and fixed.cycle_correlation_slots_ == 0
    # a higher correlation keeps the threshold of many windows higher
    assert fixed.thresholds_[-1] > unknown.thresholds_[-1]


def leaky_runs(n_runs, seed, windows=3, leak=0.3):
    """Runs of ``windows`` windows apart (no shared samples), two in three with one faulty
    joint whose impacts its neighbours hear at ``leak`` of its sensor in every cycle (the
    motors turn in step: the leak falls on the neighbours' orders)."""
    rng = np.random.default_rng(seed)
    faults = np.zeros((n_runs, 6), dtype=int)
    faulty = np.arange(n_runs) % 3 > 0
    faults[faulty, rng.integers(6, size=faulty.sum())] = rng.integers(1, 6, size=faulty.sum())
    widths = np.where(faults > 0, rng.uniform(0.35, 0.7, size=(n_runs, 6)), 0.0)
    X = np.concatenate([impact_windows(faults, widths_mm=widths, seed=100 * seed + k,
                                       leak=(leak, leak)) for k in range(windows)])
    runs = np.tile(np.arange(n_runs), windows)
    starts = np.repeat(np.arange(windows) * float(X.shape[1]), n_runs)
    return X, np.tile(faults, (windows, 1)), runs, starts


def test_the_thresholds_beside_a_faulty_joint_follow_how_its_healthy_scores_repeat():
    X, Y, runs, starts = leaky_runs(60, seed=1)
    model = JointDiagnoser(fs=FS).fit(X, Y, groups=runs, window_start=starts)
    assert model.cycle_correlation_beside_slots_ >= 20
    assert model.cycle_correlation_beside_ > model.cycle_correlation_
    assert np.all(model.thresholds_beside_[1:] > model.thresholds_[1:])
    assert model.thresholds_beside_[0] >= model.thresholds_[0]
    # one window's: no larger share of the healthy scores beside a faulty joint above it
    # than of all healthy scores above the threshold of all
    oof, beside = model.oof_scores_, _beside_faulty(Y > 0, model.neighbours_).ravel()
    healthy = ~oof["faulty"]
    near = beside[model._rows(X)[2]][healthy]
    z = oof["z"][healthy]
    assert np.mean(z[near] > model.thresholds_beside_[0]) <= np.mean(z > model.thresholds_[0])
    assert np.all(np.diff(model.thresholds_beside_) <= 0)
    # without windows apart (or with the correlation given) their correlation is not told:
    # the first window of each run, and the first two
    once, twice = slice(0, 60), slice(0, 120)
    for unmeasured in (JointDiagnoser(fs=FS).fit(X[once], Y[once], groups=runs[once]),
                       JointDiagnoser(fs=FS, cycle_correlation=0.3).fit(
                           X[twice], Y[twice], groups=runs[twice],
                           window_start=starts[twice])):
        assert unmeasured.cycle_correlation_beside_slots_ == 0
        np.testing.assert_array_equal(unmeasured.thresholds_beside_[1:],
                                      unmeasured.thresholds_[1:])


def test_a_joint_beside_a_stronger_faulty_one_is_held_to_the_thresholds_beside_one(model):
    """Windows in which joint 3 is loud (faulty) and joints 2 and 6 sit between the
    thresholds for a healthy joint and for one beside a faulty joint: joint 2, beside joint 3,
    is not flagged, joint 6 (beside none) is; two loud neighbours both are."""
    model = copy.deepcopy(model)
    model.thresholds_beside_ = model.thresholds_ + 1.0
    quiet = model.evidence(impact_windows(np.zeros((6, 6), dtype=int), seed=5))

    def judged(z, windows=6):
        return model.verdict(JointEvidence(quiet.score, z, np.ones((6, 6), bool),
                                           quiet.type_log_proba, quiet.width_m)[:windows])

    between, loud = model.thresholds_[5] + 0.5, 3 * model.thresholds_[0]
    z = np.zeros((6, 6))
    z[:, 2], z[:, 1], z[:, 5] = loud, between, between
    verdict = judged(z)
    assert (verdict.codes > 0).tolist() == [False, False, True, False, False, True]
    assert verdict.threshold[1] == pytest.approx(model.thresholds_beside_[5])
    assert verdict.threshold[5] == pytest.approx(model.thresholds_[5])
    z[:, 1] = loud                              # a faulty neighbour of its own: both stand
    assert (judged(z).codes > 0).tolist() == [False, True, True, False, False, True]
    z[:, 1] = z[:, 5] = model.thresholds_[0] + 0.5        # one window: one window's
    assert (judged(z, windows=1).codes > 0).tolist() == [False, False, True, False, False, True]


def test_of_two_motors_in_step_the_lines_are_the_defect_where_they_ring_louder_than_an_echo(
        model):
    """Joints 2 and 3 both over their thresholds in six windows; joint 2's outer-race lines
    stand 1.5 decades below joint 3's at its own sensor. Where the two motors turn in step,
    and joint 3's defect gives joint 2's sensor no less in training, joint 2's lines are
    joint 3's: joint 2 is called healthy and joint 3 named; not in step, louder than the
    echo, or with evidence that knows no motion, both are flagged."""
    model = copy.deepcopy(model)
    quiet = model.evidence(impact_windows(np.zeros((6, 6), dtype=int), seed=5))
    loud = 3 * model.thresholds_[0]
    z = np.zeros((6, 6))
    z[:, 1] = z[:, 2] = loud
    level = np.zeros((6, 6, 3))
    level[:, 2] = 2.0
    level[:, 1] = 0.5
    type_log = np.full_like(quiet.type_log_proba, -5.0)
    type_log[..., 2] = 0.0                                  # OFY (code 3) everywhere
    heard = np.full((6, 6, 3), np.nan)
    heard[2, 1] = heard[1, 2] = -1.0                        # a decade down, either way

    def judged(revolutions, line_level=level, fields=True):
        model.features_.heard_level_ = heard
        motion = dict(revolutions=revolutions, log_speed=np.zeros((6, 6)),
                      line_level=line_level) if fields else {}
        return model.verdict(JointEvidence(quiet.score, z, np.ones((6, 6), bool), type_log,
                                           quiet.width_m, **motion))

    in_step = np.full((6, 6), 20.0)
    verdict = judged(in_step)
    assert verdict.codes.tolist() == [0, 0, 3, 0, 0, 0]
    assert verdict.explained_by.tolist() == [0, 3, 0, 0, 0, 0]
    assert verdict.p_faulty[1] < verdict.p_faulty[2]
    apart = in_step.copy()
    apart[:, 2] = 25.0                                       # joint 3 turns further
    louder = level.copy()
    louder[:, 1] = 1.5                                       # half a decade down: its own
    for flagged in (judged(apart), judged(in_step, louder), judged(in_step, fields=False)):
        assert flagged.codes.tolist() == [0, 3, 3, 0, 0, 0]
        assert flagged.explained_by.tolist() == [0] * 6


def test_the_width_interval_follows_whether_a_neighbour_is_found_faulty(model, data):
    *_, X, Y, W = data
    assert model.width_halfwidth_m_.shape == (2,) and np.all(model.width_halfwidth_m_ > 0)
    predicted = model.predict(X)
    width, interval = model.predict_width(X)
    padded = np.pad(predicted > 0, ((0, 0), (1, 1)))
    beside = (padded[:, :-2] | padded[:, 2:]) & (predicted > 0)
    alone = ~beside & (predicted > 0)
    halfwidth = (interval[..., 1] - width)
    np.testing.assert_allclose(halfwidth[beside], model.width_halfwidth_m_[1])
    np.testing.assert_allclose(halfwidth[alone], model.width_halfwidth_m_[0])


def test_the_width_interval_of_several_cycles_narrows_as_their_errors_correlate():
    """Two windows of each run (same defects, no shared samples): the fit measures how a
    joint's width errors correlate from cycle to cycle, and a verdict of k windows narrows
    the interval as a mean of errors that correlate that much, never below k independent
    ones'."""
    Y, W = random_faults(40, seed=3, p=0.4)
    X = np.concatenate([impact_windows(Y, widths_mm=W, seed=s) for s in (3, 4)])
    runs = np.tile(np.arange(40), 2)
    starts = np.repeat([0.0, X.shape[1]], 40)
    model = JointDiagnoser(fs=FS).fit(X, np.tile(Y, (2, 1)),
                                      defect_width=1e-3 * np.tile(W, (2, 1)), groups=runs,
                                      window_start=starts)
    rho = model.width_correlation_
    assert 0.0 <= rho < 1.0
    evidence = model.evidence(X[runs == 0][:1].repeat(6, axis=0))
    one, six = model.verdict(evidence[:1]), model.verdict(evidence)
    found = (one.codes > 0) & (six.codes > 0)
    assert found.any()
    half_one = (one.width_interval_m[:, 1] - one.width_m)[found]
    half_six = (six.width_interval_m[:, 1] - six.width_m)[found]
    np.testing.assert_allclose(half_six, half_one * np.sqrt(rho + (1 - rho) / 6))
    assert np.all(half_six < half_one) and np.all(half_six >= half_one / np.sqrt(6))


def test_scores_over_the_observable_slots_leave_out_joints_that_did_not_turn():
    truth = np.array([[0, 3, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]])
    predicted = np.array([[0, 3, labels.NOT_OBSERVABLE, 0, 0, 0], [1, 0, 0, 0, 0, 2]])
    scores = joint_scores(predicted, truth)
    assert scores["joint"] == pytest.approx(10 / 12) and scores["exact_match"] == 0.0
    assert scores["joint_observed"] == pytest.approx(10 / 11)
    assert scores["exact_observed"] == pytest.approx(0.5)
    assert scores["not_observable"] == pytest.approx(1 / 12)


def test_clone_and_artifact_round_trip(model, data, tmp_path):
    *_, X, _, _ = data
    assert clone(model).get_params() == model.get_params()
    persist.save(model, tmp_path / "joint.zip")
    loaded = persist.load(tmp_path / "joint.zip")
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
    np.testing.assert_allclose(loaded.predict_proba(X), model.predict_proba(X))


def test_bad_input_gets_one_clear_error(model, data):
    X, Y, W, X_test, *_ = data
    with pytest.raises(ValueError, match=r"the per-joint diagnoser needs channel\(s\) q\[1\]"):
        JointDiagnoser(fs=FS, channels=ACCELEROMETERS).fit(X[:, :, :6], Y)
    with pytest.raises(ValueError, match="X has 6 channels, but JointDiagnoser was fitted "
                                         "with 12 channels"):
        model.predict(X_test[:, :, :6])
    with pytest.raises(ValueError, match=r"shape \(n_windows, 6\)"):
        JointDiagnoser(fs=FS).fit(X, Y[:, :5])
    with pytest.raises(ValueError, match="healthy and faulty joints"):
        JointDiagnoser(fs=FS).fit(X, np.zeros_like(Y))
    with pytest.raises(ValueError, match=r"fault codes must be in 0-6, got \[7\]"):
        JointDiagnoser(fs=FS).fit(X, np.where(Y > 0, 7, 0))
    with pytest.raises(ValueError, match="at least 2 runs"):
        JointDiagnoser(fs=FS).fit(X, Y, groups=np.zeros(len(X)))
    with pytest.raises(ValueError, match=r"defect_width must have shape \(60, 6\)"):
        JointDiagnoser(fs=FS).fit(X, Y, defect_width=W[:10])
    with pytest.raises(ValueError, match="false_alarm_rate must be in"):
        JointDiagnoser(fs=FS, false_alarm_rate=0.0).fit(X, Y)
    with pytest.raises(ValueError, match="false_alarm_confidence must be in"):
        JointDiagnoser(fs=FS, false_alarm_confidence=1.5).fit(X, Y)
    with pytest.raises(ValueError, match="cycle_correlation must be 'auto' or in"):
        JointDiagnoser(fs=FS, cycle_correlation=1.0).fit(X, Y)
    with pytest.raises(ValueError, match="inconsistent numbers of samples"):
        JointDiagnoser(fs=FS).fit(X, Y, window_start=np.zeros(3))
    with pytest.raises(ValueError, match="no width model"):
        JointDiagnoser(fs=FS).fit(X, Y).predict_width(X_test)
    with pytest.raises(ValueError, match="at least one window"):
        model.verdict(model.evidence(X_test)[0:0])
    bad = X_test.copy()
    bad[0, 5, 7] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        model.predict(bad)


# --- the FMU's own runs --------------------------------------------------------------------

def plant_windows(n_runs, seed):
    """Windows of 4 s of motion 1 at 10 kHz (every joint turns 8-18 motor revolutions), one per
    run: healthy or one joint faulty with a random type, 0.5-0.7 mm, noise 0.02 m/s²."""
    rng = np.random.default_rng(seed)
    X, Y = [], []
    for run in range(n_runs):
        faults = np.zeros(6, dtype=int)
        if run % 3:
            faults[rng.integers(6)] = rng.integers(1, 6)
        signals = simulate(Scenario(motion=1, duration=4.0 - 1e-4, faults=tuple(faults),
                                    defect_width=float(rng.uniform(0.5e-3, 0.7e-3)),
                                    seed=seed * 100 + run))
        X.append(np.hstack([signals.acc, signals.q]).astype(np.float32))
        Y.append(faults)
    return np.stack(X), np.stack(Y)


@pytest.fixture(scope="module")
def plant_runs():
    return plant_windows(30, seed=1), plant_windows(12, seed=2)


def test_on_the_plant_finds_the_faulty_joint_and_no_false_alarm(plant_runs):
    (X, Y), (X_test, Y_test) = plant_runs
    model = JointDiagnoser(fs=10_000.0).fit(X, Y, groups=np.arange(len(X)))
    scores = joint_scores(model.predict(X_test), Y_test)
    assert scores["false_alarm_rate"] <= 0.05 and scores["detection_rate"] >= 0.85, scores
    assert scores["stage1"] >= 0.8, scores


def test_any_machine_of_geared_shafts_not_only_the_arm():
    # two shafts with a 6205 each (not six joints): the units come from the features' gear
    # ratios, the neighbours from theirs
    rng = np.random.default_rng(4)
    Y = rng.choice([0, 0, 1, 3], size=(60, 2))
    X = shaft_windows(Y, seed=5)
    features = OrderTrackingFeatures(fs=FS, channels=("acc[1]", "acc[2]", "q[1]", "q[2]"),
                                     gear_ratio=[1.0, 1.0], neighbours=[[2], [1]])
    model = JointDiagnoser(fs=FS, features=features).fit(X[:40], Y[:40],
                                                         groups=np.arange(40) // 2)
    predicted = model.predict(X[40:])
    assert predicted.shape == (20, 2) and model.n_units_ == 2
    assert np.mean(predicted == Y[40:]) >= 0.95
    assert not np.any(predicted[Y[40:] == 0])                      # no false alarm
    assert model.predict_proba(X[40:]).shape == (20, 2, 7)
    with pytest.raises(ValueError, match=r"shape \(n_windows, 2\), got \(40, 6\)"):
        JointDiagnoser(fs=FS, features=features).fit(X[:40], np.zeros((40, 6), int))
    with pytest.raises(ValueError, match=r"shape \(n_windows, 2\)"):
        model.score(X[40:], np.zeros((20, 6), int))
