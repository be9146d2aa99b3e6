"""gluondiag.inference (input specs, windows of a run, the per-joint vote) and read_signals."""

import numpy as np
import pytest

from gluondiag import labels, persist
from gluondiag.data import sliding_windows
from gluondiag.inference import (
    UNKNOWN_FAULT, InputSpec, RunDiagnosis, cut_windows, diagnose_run, input_spec,
)
from gluondiag.pipeline import TwoStageDiagnoser, make_baseline
from gluondiag.plant.driver import Signals
from gluondiag.plant.signals_io import read_signals, write_signals

FS, WINDOW, STRIDE = 1000.0, 128, 32
SPEC = InputSpec(fs=FS, n_steps=WINDOW, n_channels=6)
RUN_FAULTS = {"Norm": (0, 0, 0, 0, 0, 0), "SF1": (2, 0, 0, 0, 0, 0), "SF3": (0, 0, 5, 0, 0, 0)}


def synthetic_run(faults, n=640, seed=0):
    """(n, 6) noise with impacts every 4 * code + 4 samples on each faulty joint's channel."""
    acc = np.random.default_rng(seed).normal(scale=0.5, size=(n, 6))
    for joint, code in enumerate(faults):
        if code:
            acc[:: 4 * code + 4, joint] += 3.0
    return acc


@pytest.fixture(scope="module")
def diagnoser():
    """A two-stage diagnoser (NBC, envelope baseline) of windows of the three synthetic runs."""
    X, Y = [], []
    for seed, faults in enumerate(RUN_FAULTS.values()):
        windows = sliding_windows(synthetic_run(faults, seed=seed), WINDOW, STRIDE)
        X.append(windows)
        Y.append(np.tile(faults, (len(windows), 1)))
    typer = make_baseline("envelope", features__n_bins=8)
    return TwoStageDiagnoser(make_baseline("nbc"), typer, fs=FS).fit(np.concatenate(X),
                                                                    np.concatenate(Y))


@pytest.fixture(scope="module")
def label_classifier(diagnoser):
    """Stage 1 alone: the diagnoser's fitted NBC pipeline, predicting Table 3 labels."""
    return diagnoser.locator_


# --- input_spec -------------------------------------------------------------------------------


def test_input_spec_of_a_diagnoser_and_of_a_pipeline(diagnoser, label_classifier):
    assert input_spec(diagnoser) == SPEC
    assert input_spec(label_classifier) == InputSpec(fs=None, n_steps=WINDOW, n_channels=6)


def test_input_spec_of_an_artifact_takes_fs_from_the_metadata_if_the_estimator_has_none(
        label_classifier, tmp_path):
    persist.save(label_classifier, tmp_path / "nbc.zip", metadata={"fs": 250.0})
    assert input_spec(tmp_path / "nbc.zip") == InputSpec(250.0, WINDOW, 6)
    persist.save(label_classifier, tmp_path / "bare.zip")
    assert input_spec(str(tmp_path / "bare.zip")).fs is None


def test_input_spec_refuses_an_unfitted_model_and_a_missing_artifact(tmp_path):
    with pytest.raises(ValueError, match="records no window shape"):
        input_spec(make_baseline("nbc"))
    with pytest.raises(FileNotFoundError):
        input_spec(tmp_path / "missing.zip")


# --- cut_windows ------------------------------------------------------------------------------


def test_default_stride_is_a_tenth_of_a_window():
    acc = synthetic_run(RUN_FAULTS["Norm"], n=WINDOW + 24)
    windows = cut_windows(acc, FS, SPEC)
    assert windows.shape == (3, WINDOW, 6) and windows.dtype == np.float32
    np.testing.assert_array_equal(windows[2], acc[24:24 + WINDOW].astype(np.float32))
    assert cut_windows(acc, FS, SPEC, stride=5).shape[0] == 24 // 5 + 1
    tiny = InputSpec(fs=FS, n_steps=5, n_channels=6)
    assert cut_windows(acc[:7], FS, tiny).shape == (3, 5, 6)  # stride at least 1


def test_a_signal_of_exactly_one_window_gives_one_window():
    acc = synthetic_run(RUN_FAULTS["SF1"], n=WINDOW)
    np.testing.assert_array_equal(cut_windows(acc, FS, SPEC)[0], acc.astype(np.float32))
    with pytest.raises(ValueError, match=r"holds 127 samples at 1000 Hz .* fewer than one window"):
        cut_windows(acc[:-1], FS, SPEC)


def test_a_multiple_of_the_rate_is_point_sampled_as_the_datasets_are():
    acc = synthetic_run(RUN_FAULTS["SF3"], n=20 * (WINDOW + 10))
    windows = cut_windows(acc, 20 * FS, SPEC, stride=10)
    expected = sliding_windows(acc[::20], WINDOW, 10)  # gluondiag.data's "paper" sampling
    np.testing.assert_array_equal(windows, expected)
    with pytest.raises(ValueError, match="fewer than one window"):
        cut_windows(acc[: 20 * WINDOW - 20], 20 * FS, SPEC)


def test_a_model_without_a_rate_windows_the_signal_as_it_comes():
    acc = synthetic_run(RUN_FAULTS["Norm"], n=WINDOW)
    assert cut_windows(acc, 333.0, InputSpec(None, WINDOW, 6)).shape == (1, WINDOW, 6)


@pytest.mark.parametrize("acc, fs, stride, message", [
    (np.zeros((200, 5)), FS, None, "the signal has 5 channels; the model reads windows of 128"),
    (np.zeros(200), FS, None, r"shape \(n_samples, n_channels\)"),
    (np.zeros((200, 6)), 1500.0, None, "sampled at 1500 Hz.*integer multiple"),
    (np.zeros((200, 6)), 500.0, None, "sampled at 500 Hz"),
    (np.zeros((200, 6)), -1.0, None, "positive sampling rate"),
    (np.zeros((200, 6)), FS, 0, "stride must be a positive number"),
    (np.zeros((200, 6)), FS, 2.5, "stride must be a positive number"),
])
def test_bad_signals_rates_and_strides_are_refused(acc, fs, stride, message):
    with pytest.raises(ValueError, match=message):
        cut_windows(acc, fs, SPEC, stride)


def test_nan_and_infinity_are_refused_with_the_first_bad_sample():
    acc = np.zeros((200, 6))
    acc[150, 2], acc[170, 0] = np.nan, np.inf
    with pytest.raises(ValueError, match=r"NaN or infinity \(2 samples, the first at sample 150"):
        cut_windows(acc, FS, SPEC)


# --- RunDiagnosis -----------------------------------------------------------------------------


def test_the_verdict_is_each_joints_most_frequent_code_with_its_agreement():
    codes = [[1, 0, 0, 0, 0, 3], [1, 0, 2, 0, 0, 3], [4, 0, 2, 0, 0, 0], [1, 0, 0, 0, 0, 0]]
    diagnosis = RunDiagnosis.from_window_codes(codes, [0.0, 1.0, 2.0, 3.0])
    assert diagnosis.verdict.tolist() == [1, 0, 0, 0, 0, 0]  # ties go to the lower code
    np.testing.assert_allclose(diagnosis.agreement, [0.75, 1, 0.5, 1, 1, 0.5])
    table = diagnosis.describe(truth="1=IF,3=OFZ")
    assert "4 windows starting every 1 s from 0 to 3 s" in table
    assert table.splitlines()[2].split() == ["1", "IF", "75%", "IF"]
    assert table.splitlines()[4].split() == ["3", "Norm", "50%", "OFZ", "<-", "differs"]
    assert "truth" not in diagnosis.describe()
    assert diagnosis.describe(truth=[1, 0, 2, 0, 0, 0]) == table


def test_the_table_says_where_a_joints_lines_are_its_neighbours():
    from gluondiag.pipeline import JointVerdict

    codes = np.array([0, 0, 3, 0, 0, 0])
    verdict = JointVerdict(codes=codes, p_faulty=np.array([0.0, 0.2, 0.9, 0, 0, 0]),
                           proba=np.zeros((6, 7)), width_m=np.full(6, np.nan),
                           width_interval_m=np.full((6, 2), np.nan), statistic=np.zeros(6),
                           threshold=np.ones(6), n_windows=np.full(6, 6),
                           explained_by=np.array([0, 3, 0, 0, 0, 0]))
    diagnosis = RunDiagnosis(np.tile(codes, (6, 1)), codes, np.ones(6), np.arange(6) * 10.0,
                             verdict)
    rows = diagnosis.describe().splitlines()[2:]
    assert rows[1].endswith("its lines are joint 3's (the two turn in step)")
    assert not any("its lines" in row for row in rows[:1] + rows[2:])
    assert verdict.as_dict()["explained_by"] == [0, 3, 0, 0, 0, 0]


def test_unknown_fault_types_vote_and_read_as_faulty():
    diagnosis = RunDiagnosis.from_window_codes([[UNKNOWN_FAULT, 0, 0, 0, 0, 0]] * 2, [0.0, 0.5])
    assert diagnosis.verdict[0] == UNKNOWN_FAULT
    assert diagnosis.describe(truth="1=IF").splitlines()[2].split() == ["1", "Fault?", "100%", "IF"]


# --- diagnose_run -----------------------------------------------------------------------------


def test_a_two_stage_diagnoser_finds_the_faulty_joint_and_its_type(diagnoser):
    acc = synthetic_run(RUN_FAULTS["SF3"], n=10 * WINDOW, seed=7)
    diagnosis = diagnose_run(diagnoser, acc, FS, stride=WINDOW)
    assert diagnosis.window_codes.shape == (10, 6)
    np.testing.assert_allclose(diagnosis.window_starts, np.arange(10) * WINDOW / FS)
    assert diagnosis.verdict.tolist() == list(RUN_FAULTS["SF3"])
    assert diagnosis.agreement.min() >= 0.8


def test_a_label_classifier_marks_faulty_joints_of_unknown_type(label_classifier, tmp_path):
    persist.save(label_classifier, tmp_path / "nbc.zip", metadata={"fs": FS})
    acc = synthetic_run(RUN_FAULTS["SF1"], n=4 * WINDOW, seed=8)
    diagnosis = diagnose_run(tmp_path / "nbc.zip", acc, FS)
    assert set(np.unique(diagnosis.window_codes)) <= {0, UNKNOWN_FAULT}
    assert diagnosis.verdict.tolist() == [UNKNOWN_FAULT, 0, 0, 0, 0, 0]


def test_a_one_channel_model_cannot_diagnose_a_run():
    X = np.random.default_rng(0).normal(size=(12, WINDOW, 1))
    typer = make_baseline("nbc").fit(X, labels.FAULT_LABELS * 2)
    with pytest.raises(ValueError, match="reads windows of 128 samples x 1 channels.*of one joint"):
        diagnose_run(typer, np.zeros((WINDOW, 6)), FS)


# --- read_signals -----------------------------------------------------------------------------


def signals_of(acc, fs):
    t = np.arange(len(acc)) / fs
    rest = {group: np.full_like(acc, k) for k, group in enumerate(("q", "qd", "tau_motor"))}
    return Signals(t=t, acc=acc, fs=fs, meta={}, **rest)


def test_signals_round_trip_through_csv(tmp_path):
    signals = signals_of(synthetic_run(RUN_FAULTS["SF1"], n=50), 2000.0)
    back = read_signals(write_signals(tmp_path / "run.csv", signals))
    assert back.fs == pytest.approx(2000.0, rel=1e-12) and back.meta["missing"] == []
    for group in ("t", "acc", "q", "qd", "tau_motor"):
        np.testing.assert_array_equal(getattr(back, group), getattr(signals, group))


def test_a_csv_of_time_and_acc_alone_is_read_with_nan_for_the_rest(tmp_path):
    path = tmp_path / "acc.csv"
    header = "time," + ",".join(f"acc[{j}]" for j in range(1, 7))
    np.savetxt(path, np.column_stack([np.arange(5) / 100.0, np.ones((5, 6))]), delimiter=",",
               header=header, comments="")
    signals = read_signals(path)
    assert signals.fs == pytest.approx(100.0) and signals.acc.shape == (5, 6)
    assert signals.meta["missing"] == ["q", "qd", "tau_motor"] and np.isnan(signals.q).all()


@pytest.mark.parametrize("text, message", [
    ("time,acc[1],acc[2]\n0,1,2\n", r"has no column acc\[3\], acc\[4\], acc\[5\], acc\[6\]"),
    ("t," + ",".join(f"acc[{j}]" for j in range(1, 7)) + "\n", "has no column time"),
    ("time," + ",".join(f"acc[{j}]" for j in range(1, 7)) + "\n0,1,1,1,1,1,x\n",
     "is not a numeric CSV"),
    ("time," + ",".join(f"acc[{j}]" for j in range(1, 7)) + "\n0,1,1,1,1,1,1\n",
     "at least two samples"),
    ("time," + ",".join(f"acc[{j}]" for j in range(1, 7)) + "\n"
     + "".join(f"{t},1,1,1,1,1,1\n" for t in (0.0, 0.01, 0.02, 0.04, 0.05)),
     "does not grow in equal steps .* between rows 3 and 4"),
    ("time," + ",".join(f"acc[{j}]" for j in range(1, 7)) + "\n"
     + "".join(f"{t},1,1,1,1,1,1\n" for t in (0.0, -0.01, -0.02)), "equal steps"),
])
def test_bad_signal_files_are_refused(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_signals(path)


def test_an_fmpy_result_csv_with_quoted_names_is_read(tmp_path):
    from fmpy import simulate_fmu
    from fmpy.util import write_csv

    from gluondiag.plant.build import default_paths

    result = simulate_fmu(str(default_paths()[2]), stop_time=0.05, output_interval=1e-4,
                          start_values={"fault_type[3]": 1})
    path = tmp_path / "fmpy.csv"
    write_csv(str(path), result)
    assert path.read_text().startswith('"time","acc[1]"')  # fmpy quotes its names
    signals = read_signals(path)
    assert signals.fs == pytest.approx(1e4) and signals.meta["missing"] == []
    np.testing.assert_array_equal(signals.acc[:, 2], result["acc[3]"])
    np.testing.assert_array_equal(signals.tau_motor[:, 5], result["tau_motor[6]"])


@pytest.mark.parametrize("layout", ["groups", "columns"])
def test_npz_signals_by_group_or_by_column(tmp_path, layout):
    signals = signals_of(synthetic_run(RUN_FAULTS["SF1"], n=50), 2000.0)
    if layout == "groups":
        arrays = {"t": signals.t, "acc": signals.acc, "q": signals.q}
    else:
        arrays = {"time": signals.t, **{f"acc[{j + 1}]": signals.acc[:, j] for j in range(6)}}
    np.savez(tmp_path / "run.npz", **arrays)
    back = read_signals(tmp_path / "run.npz")
    assert back.fs == pytest.approx(2000.0, rel=1e-12)
    np.testing.assert_array_equal(back.acc, signals.acc)
    expected_missing = ["qd", "tau_motor"] if layout == "groups" else ["q", "qd", "tau_motor"]
    assert back.meta["missing"] == expected_missing
    if layout == "groups":
        np.testing.assert_array_equal(back.q, signals.q)


@pytest.mark.parametrize("arrays, message", [
    ({"t": np.arange(5.0), "acc": np.ones((5, 3))}, r"acc must have shape \(n, 6\)"),
    ({"t": np.arange(5.0), "acc": np.ones((4, 6))}, "columns of .* samples"),
    ({"t": np.array(["a", "b"]), "acc": np.ones((2, 6))}, "t is not numeric"),
    ({"acc": np.ones((5, 6))}, "has no column time"),
    ({"t": np.ones((5, 2)), "acc": np.ones((5, 6))}, "must be one column"),
])
def test_bad_npz_signals_are_refused(tmp_path, arrays, message):
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match=message):
        read_signals(tmp_path / "bad.npz")


def test_a_corrupt_npz_is_refused(tmp_path):
    (tmp_path / "broken.npz").write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(ValueError, match="not a readable .npz"):
        read_signals(tmp_path / "broken.npz")


def test_a_missing_signal_file_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="no signals file .*nope.csv"):
        read_signals(tmp_path / "nope.csv")
