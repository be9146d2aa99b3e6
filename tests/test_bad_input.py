"""Bad input, in one place: every public function and every CLI command refuses it clearly.

A Python case is ``bad(id, call, Error, pattern)``: ``call(ctx)`` must raise ``Error`` with a
message matching ``pattern`` (``ctx`` holds a temporary directory and small windows). A CLI case
is ``cli(id, argv, pattern)``: ``gluondiag ARGV`` exits with 1 and prints exactly one line,
``gluondiag <command>: error: ...`` matching ``pattern``; ``usage(...)`` is the same for
argparse's refusals (exit 2, usage lines, then the error line). No case may end in a traceback.

Add a case to the table of its layer (new CLI commands: to ``CLI_CASES``). Deeper checks of one
layer stay with its tests: ``make_dataset`` arguments and corrupt dataset directories in
test_data.py, damaged artifacts in test_persist.py, the FMU's own refusals in test_plant_fmu.py
and test_fmu_fuzz.py, estimator contracts in test_features.py, test_nets.py, test_pipeline.py.
"""

from __future__ import annotations

import contextlib
import io
import re
from types import SimpleNamespace

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from gluondiag import bearing, data, features, labels, nets, persist, pipeline, robot
from gluondiag.cli import main
from gluondiag.data import ClusterError, DatasetError
from gluondiag.plant import FMUError, Scenario, build_fmu, simulate


def bad(id_, call, error, pattern, **marks):
    return pytest.param(call, error, pattern, id=id_, **marks)


def quick(**fields) -> Scenario:
    return Scenario(duration=0.01, **fields)


def fitted_lstm(ctx):
    return nets.LSTMClassifier(max_epochs=1, module__hidden_size=4).fit(ctx.X, ctx.y)


ROBOT = [
    bad("motion id", lambda ctx: robot.motion(3), ValueError, r"unknown motion id 3"),
    bad("motion rate", lambda ctx: robot.motion(1, fs=-1), ValueError, r"fs must be a positive"),
    bad("motion cycles", lambda ctx: robot.motion(1, cycles=0), ValueError,
        r"cycles must be a positive integer"),
    bad("inverse dynamics shape", lambda ctx: robot.inverse_dynamics(
        np.zeros(5), np.zeros(6), np.zeros(6)), ValueError, r"q must have shape \(6,\)"),
    bad("inverse dynamics NaN", lambda ctx: robot.inverse_dynamics(
        np.full(6, np.nan), np.zeros(6), np.zeros(6)), ValueError, r"NaN or infinite"),
    bad("forward kinematics shape", lambda ctx: robot.forward_kinematics(np.zeros(7)),
        ValueError, r"got \(7,\)"),
    bad("constant speed joint", lambda ctx: robot.constant_speed(7, 0.1, 1.0), ValueError,
        r"joint must be an integer in 1..6"),
    bad("constant speed duration", lambda ctx: robot.constant_speed(1, 0.1, -1.0), ValueError,
        r"need duration > 0"),
    bad("waypoints shape", lambda ctx: robot.from_waypoints([0, 1], np.zeros((3, 6))),
        ValueError, r"need times \(k,\) and positions"),
    bad("waypoints order", lambda ctx: robot.from_waypoints([1, 0], np.zeros((2, 6))),
        ValueError, r"strictly increasing"),
    bad("trajectory shapes", lambda ctx: robot.Trajectory(
        np.arange(3.0), np.zeros((2, 6)), np.zeros((3, 6)), np.zeros((3, 6))), ValueError,
        r"q must have shape \(3, n_joints\)"),
    bad("feed-forward table of no trajectory", lambda ctx: robot.feedforward_table("x"),
        TypeError, r"trajectory must be a Trajectory, got str"),
]

PLANT = [
    bad("fault code", lambda ctx: simulate(quick(faults=(9, 0, 0, 0, 0, 0))), ValueError,
        r"fault codes must be in 0-6, got \[9\]"),
    bad("fault spec joint", lambda ctx: simulate(quick(faults="7=IF")), ValueError,
        r"joint 7 in '7=IF' is outside 1-6"),
    bad("defect width", lambda ctx: simulate(quick(defect_width=-1)), ValueError,
        r"defect widths must be finite and >= 0"),
    bad("duration", lambda ctx: simulate(Scenario(duration=-1)), ValueError,
        r"duration must be positive"),
    bad("rate", lambda ctx: simulate(quick(fs=0)), ValueError, r"fs must be positive"),
    bad("motion", lambda ctx: simulate(quick(motion=3)), FMUError, r"motion = 3: choose 0"),
    bad("seed", lambda ctx: simulate(quick(seed=-1)), FMUError,
        r"parameter seed = -1 is outside \[0, 131071\]"),
    bad("noise NaN", lambda ctx: simulate(quick(noise_std=float("nan"))), FMUError,
        r"NaN or infinite"),
    bad("unknown parameter", lambda ctx: simulate(quick(parameters={"nope": 1})), ValueError,
        r"the FMU has no parameter 'nope'"),
    bad("missing FMU", lambda ctx: simulate(quick(), fmu_path=ctx.tmp / "none.fmu"),
        FileNotFoundError, r"none\.fmu"),
    bad("build without sources", lambda ctx: build_fmu(modelica_dir=ctx.tmp / "missing"),
        FileNotFoundError, r"missing/GluonRobot"),
]

DATA = [
    bad("dataset seed", lambda ctx: data.make_dataset("sf", out=ctx.tmp / "ds", seed=-1),
        ValueError, r"seed must be a non-negative integer"),
    bad("dataset width range", lambda ctx: data.make_dataset(
        "sf", out=ctx.tmp / "ds", defect_width_m=(1, 0)), ValueError,
        r"defect_width_m must be a range \(low, high\)"),
    bad("dataset noise range", lambda ctx: data.make_dataset(
        "sf", out=ctx.tmp / "ds", noise_std=(-1, 1)), ValueError, r"noise_std must be a range"),
    bad("dataset stride", lambda ctx: data.make_dataset("sf", out=ctx.tmp / "ds", stride=-3),
        ValueError, r"stride must be a positive number of samples, got -3"),
    bad("dataset no labels", lambda ctx: data.make_dataset("sf", out=ctx.tmp / "ds", labels=[]),
        ValueError, r"labels must name at least one label"),
    bad("dataset output is a file", lambda ctx: data.make_dataset(
        "sf", out=ctx.file, scale="tiny", progress=False), DatasetError,
        r"exists and is not a directory"),
    bad("dataset scheduler address", lambda ctx: data.make_dataset(
        "sf", out=ctx.tmp / "ds", scale="tiny", progress=False, scheduler="nonsense"),
        ClusterError, r"cannot reach the Dask scheduler at 'nonsense'.*missing port"),
    bad("load a file", lambda ctx: data.load(ctx.file), DatasetError, r"is not a directory"),
    bad("windows of 1-D", lambda ctx: data.sliding_windows(np.zeros(10), 4, 2), ValueError,
        r"signal must have shape \(n, C\)"),
    bad("windows too short", lambda ctx: data.sliding_windows(np.zeros((3, 1)), 4, 2),
        ValueError, r"a signal of 3 samples holds 0 windows"),
    bad("windows of 0 samples", lambda ctx: data.sliding_windows(np.zeros((10, 1)), 0, 2),
        ValueError, r"window must be a positive number of samples, got 0"),
    bad("windows stride 0", lambda ctx: data.sliding_windows(np.zeros((10, 1)), 4, 0),
        ValueError, r"stride must be a positive number of samples, got 0"),
    bad("augmentation noise", lambda ctx: data.Augmentation(noise_std=-1), ValueError,
        r"noise_std must be >= 0"),
    bad("augmentation scale", lambda ctx: data.Augmentation(scale=(2, 1)), ValueError,
        r"scale must be a range"),
    bad("augmentation shape", lambda ctx: data.Augmentation()(np.zeros((2, 3))), ValueError,
        r"X must have shape \(n, T, C\)"),
    bad("run scenario of no run", lambda ctx: data.run_scenario({}), ValueError,
        r"not a run of a dataset's meta.*'motion'"),
]

FEATURES = [
    bad("scaler not fitted", lambda ctx: features.SequenceScaler().transform(ctx.X),
        NotFittedError, r"SequenceScaler instance is not fitted"),
    bad("scaler 2-D", lambda ctx: features.SequenceScaler().fit(np.zeros((2, 3))), ValueError,
        r"expected 3-D \(n_windows, n_steps, n_channels\)"),
    bad("scaler channels", lambda ctx: features.SequenceScaler().fit(ctx.X).transform(
        ctx.X[:, :, :3]), ValueError, r"X has 3 channels, but SequenceScaler was fitted with 6"),
    bad("wavelet packet level", lambda ctx: features.WaveletPacketEnergy(level=-1).fit(ctx.X),
        ValueError, r"level must be an integer >= 1"),
    bad("wavelet name", lambda ctx: features.WaveletPacketEnergy(wavelet="nope").fit(ctx.X),
        ValueError, r"wavelet must name a discrete wavelet"),
    bad("scalogram rate", lambda ctx: features.CWTScalogram(fs=-1).fit(ctx.X), ValueError,
        r"fs must be a positive sampling rate"),
    bad("scalogram size", lambda ctx: features.CWTScalogram(image_size=(0, 5)).fit(ctx.X),
        ValueError, r"image_size must be a pair of positive ints"),
    bad("scalogram channel", lambda ctx: features.CWTScalogram(channel=9).fit(ctx.X),
        ValueError, r"channel=9, but X has 6 channel"),
    bad("select channels", lambda ctx: features.SelectChannels(channels=[9]).fit(ctx.X),
        ValueError, r"channels must be an int or a non-empty sequence"),
    bad("envelope band", lambda ctx: features.EnvelopeDemodulator(
        band=(1000, 6000), fs=1e4).fit(ctx.X), ValueError, r"f_hi < fs/2 = 5000 Hz"),
    bad("energy profile segments", lambda ctx: features.BandEnergyProfile(
        band=(1000, 2000), fs=1e4, n_segments=0).fit(ctx.X), ValueError,
        r"n_segments must be an integer >= 1"),
    bad("envelope spectrum rate", lambda ctx: features.squared_envelope_spectrum(
        np.zeros(10), fs=-1), ValueError, r"fs must be a positive sampling rate"),
]

NETS = [
    bad("LSTM not fitted", lambda ctx: nets.LSTMClassifier().predict(ctx.X), NotFittedError,
        r"LSTMClassifier instance is not fitted"),
    bad("CNN1D not fitted", lambda ctx: nets.CNN1DClassifier().predict_proba(ctx.X),
        NotFittedError, r"CNN1DClassifier instance is not fitted"),
    bad("LSTM 2-D", lambda ctx: nets.LSTMClassifier().fit(ctx.X[:, :, 0], ctx.y), ValueError,
        r"expected 3-D .* add a channel axis"),
    bad("LSTM one class", lambda ctx: nets.LSTMClassifier().fit(ctx.X, np.zeros(8)),
        ValueError, r"needs at least two classes"),
    bad("LSTM lengths", lambda ctx: nets.LSTMClassifier().fit(ctx.X, ctx.y[:5]), ValueError,
        r"inconsistent numbers of samples: \[8, 5\]"),
    bad("LSTM NaN", lambda ctx: nets.LSTMClassifier().fit(np.full_like(ctx.X, np.nan), ctx.y),
        ValueError, r"Input X contains NaN"),
    bad("LSTM channels", lambda ctx: fitted_lstm(ctx).predict(ctx.X[:, :, :3]), ValueError,
        r"X has 3 channels, but LSTMClassifier was fitted with 6"),
    bad("DCNN sequences", lambda ctx: nets.DCNNClassifier().fit(ctx.X, ctx.y), ValueError,
        r"expected 4-D \(n_images, n_channels, height, width\)"),
]

PIPELINE = [
    bad("diagnoser not fitted", lambda ctx: pipeline.TwoStageDiagnoser().predict(ctx.X),
        NotFittedError, r"TwoStageDiagnoser instance is not fitted"),
    bad("diagnoser targets", lambda ctx: pipeline.TwoStageDiagnoser().fit(
        ctx.X, np.zeros((8, 5), int)), ValueError, r"Y must hold one fault code per joint"),
    bad("diagnoser mode", lambda ctx: pipeline.TwoStageDiagnoser(mode="nope").fit(
        ctx.X, np.zeros((8, 6), int)), ValueError, r"mode must be one of"),
    bad("baseline name", lambda ctx: pipeline.make_baseline("nope"), ValueError,
        r"unknown baseline 'nope'"),
    bad("locator parameter", lambda ctx: pipeline.make_locator(nope__x=1), ValueError,
        r"Invalid parameter 'nope'"),
    bad("joint mask of no classifier", lambda ctx: pipeline.JointMaskClassifier(None).fit(
        ctx.X, np.zeros((8, 6), int)), TypeError, r"estimator must be a scikit-learn classifier"),
]

LABELS_AND_BEARING = [
    bad("label", lambda ctx: labels.label_to_mask("XX"), ValueError, r"unknown label 'XX'"),
    bad("mask of no label", lambda ctx: labels.mask_to_label(np.ones((1, 6), bool), ("Norm",)),
        ValueError, r"matches no label of \('Norm',\)"),
    bad("fault spec type", lambda ctx: labels.parse_fault_spec("2=XYZ"), ValueError,
        r"unknown fault type 'XYZ'"),
    bad("fault name", lambda ctx: labels.fault_code("JF9"), ValueError, r"unknown fault type"),
    bad("fault code", lambda ctx: labels.fault_label(9), ValueError, r"must be in 0-6"),
    bad("fault vector", lambda ctx: labels.format_fault_spec([1, 2]), ValueError,
        r"must have shape \(6,\)"),
    bad("bearing size", lambda ctx: bearing.BallBearing(-1, 0.1, 9), ValueError,
        r"pitch_diameter_m must be positive"),
    bad("shaft frequency", lambda ctx: bearing.bpfo(-1.0), ValueError,
        r"finite and non-negative"),
    bad("race", lambda ctx: bearing.defect_impact_force("middle"), ValueError,
        r"race must be one of \('inner', 'outer'\)"),
]

PERSIST = [
    bad("save what cannot be pickled", lambda ctx: persist.save(lambda: 1, ctx.tmp / "m.zip"),
        TypeError, r"cannot save a function: it cannot be pickled"),
    bad("save bad metadata", lambda ctx: persist.save({}, ctx.tmp / "m.zip", metadata=[1]),
        ValueError, r"metadata must be a dict"),
    bad("load what is not an artifact", lambda ctx: persist.load(ctx.file),
        persist.ArtifactError, r"is not a gluondiag artifact"),
    bad("load a missing file", lambda ctx: persist.load(ctx.tmp / "none.zip"),
        FileNotFoundError, r"none\.zip"),
    bad("load with a wrong pin", lambda ctx: persist.load(ctx.artifact, expected_sha256="ab"),
        persist.ArtifactError, r"does not match the pinned expected_sha256 ab"),
    bad("manifest of what is not an artifact", lambda ctx: persist.read_manifest(ctx.file),
        persist.ArtifactError, r"not a zip archive"),
]


@pytest.fixture
def ctx(tmp_path):
    rng = np.random.default_rng(0)
    (tmp_path / "file.txt").write_text("not a dataset, not an artifact")
    persist.save({"a": 1}, tmp_path / "artifact.zip")
    return SimpleNamespace(tmp=tmp_path, file=tmp_path / "file.txt",
                           artifact=tmp_path / "artifact.zip",
                           X=rng.normal(size=(8, 64, 6)).astype(np.float32), y=np.arange(8) % 2)


@pytest.mark.parametrize("call, error, pattern", ROBOT + PLANT + DATA + FEATURES + NETS
                         + PIPELINE + LABELS_AND_BEARING + PERSIST)
def test_bad_input_is_refused_clearly(ctx, call, error, pattern):
    with pytest.raises(error, match=pattern):
        call(ctx)


# --- the command line --------------------------------------------------------------------------


def cli(id_, argv, pattern):
    return pytest.param(argv, 1, pattern, id=id_)


def usage(id_, argv, pattern):
    return pytest.param(argv, 2, pattern, id=id_)


CLI_CASES = [
    usage("unknown command", ["nope"], r"gluondiag: error: argument COMMAND: invalid choice"),
    usage("torques motion", ["torques", "--motion", "3", "-o", "{tmp}/t.csv"],
          r"gluondiag torques: error: argument --motion: invalid choice: 3"),
    usage("torques output", ["torques"], r"required: -o/--output"),
    cli("torques rate", ["torques", "--fs", "-5", "-o", "{tmp}/t.csv"],
        r"fs must be a positive rate in Hz, got -5.0"),
    cli("torques cycles", ["torques", "--cycles", "0", "-o", "{tmp}/t.csv"],
        r"cycles must be a positive integer, got 0"),
    cli("simulate joint", ["simulate", "--fault", "9=IF"], r"joint 9 in '9=IF' is outside 1-6"),
    cli("simulate type", ["simulate", "--fault", "3=XX"], r"unknown fault type 'XX'"),
    cli("simulate width", ["simulate", "--width", "-1", "--duration", "0.01"],
        r"defect widths must be finite and >= 0"),
    cli("simulate duration", ["simulate", "--duration", "-2"], r"duration must be positive"),
    cli("simulate rate", ["simulate", "--fs", "0", "--duration", "0.01"], r"fs must be positive"),
    cli("simulate noise", ["simulate", "--noise", "nan", "--duration", "0.01"],
        r"NaN or infinite"),
    cli("simulate seed", ["simulate", "--seed", "-4", "--duration", "0.01"],
        r"parameter seed = -4 is outside"),
    usage("simulate number", ["simulate", "--duration", "abc"],
          r"argument --duration: invalid float value: 'abc'"),
    usage("build-fmu option", ["build-fmu", "--bogus"], r"unrecognized arguments: --bogus"),
    cli("dataset preset", ["dataset", "--preset", "nope", "-o", "{tmp}/ds"],
        r"unknown preset 'nope'"),
    cli("dataset scale", ["dataset", "--preset", "sf", "--scale", "huge", "-o", "{tmp}/ds"],
        r"unknown scale 'huge'"),
    cli("dataset window", ["dataset", "--preset", "sf", "--window", "0", "-o", "{tmp}/ds"],
        r"--window must be a positive duration \[s\], got 0"),
    cli("dataset window in samples", ["dataset", "--preset", "sf", "--sampling", "paper",
                                      "--window", "1000", "-o", "{tmp}/ds"],
        r"--window takes seconds since 0\.9\.2 \(it counted samples before\): 1000 s is longer "
        r"than a run of the paper sampling \(29\.99 s\); 1000 samples at 100 Hz are "
        r"--window 10"),
    cli("dataset stride", ["dataset", "--preset", "sf", "--stride", "0.00015", "-o", "{tmp}/ds"],
        r"--stride 0\.00015 s is not a whole number of samples at 10000 Hz \(1\.5\)"),
    cli("dataset fault type", ["dataset", "--preset", "sf", "--fault-types", "IF,XX", "-o",
                               "{tmp}/ds"], r"unknown fault type 'XX'"),
    cli("dataset label", ["dataset", "make", "--preset", "sf", "--labels", "SF9", "-o",
                          "{tmp}/ds"], r"unknown label 'SF9' for preset 'sf'"),
    cli("dataset output", ["dataset", "--preset", "sf", "--scale", "tiny", "-o", "{file}"],
        r"exists and is not a directory"),
    cli("dataset scheduler", ["dataset", "--preset", "sf", "--scale", "tiny", "-q",
                              "--scheduler", "nonsense", "-o", "{tmp}/ds"],
        r"cannot reach the Dask scheduler at 'nonsense'"),
    usage("dataset jobs", ["dataset", "--preset", "sf", "--jobs", "abc", "-o", "{tmp}/ds"],
          r"argument -j/--jobs: invalid int value: 'abc'"),
    usage("dataset required", ["dataset", "--scale", "tiny"],
          r"required: --preset, -o/--output"),
    cli("dataset info", ["dataset", "info", "{file}"], r"is not a directory"),
    cli("train data", ["train", "{file}", "-o", "{tmp}/m.zip"], r"is not a directory"),
    usage("train output", ["train", "{tmp}"], r"required: -o/--output"),
    cli("evaluate model", ["evaluate", "--model", "{file}", "{tmp}"],
        r"is not a gluondiag artifact"),
    cli("evaluate missing", ["evaluate", "--model", "{tmp}/none.zip", "{tmp}"],
        r"No such file or directory"),
    cli("diagnose model", ["diagnose", "--model", "{artifact}", "--fault", "3=IF"],
        r"records no window shape"),
    usage("diagnose run", ["diagnose", "--model", "{artifact}"],
          r"one of the arguments --signals --fault --recording is required"),
    usage("diagnose healthy and model", ["diagnose", "--recording", "{file}", "--healthy",
                                         "{file}", "--model", "{artifact}"],
          r"or --model FILE \(a diagnoser saved with --save-model\), not both"),
    usage("diagnose model needed", ["diagnose", "--fault", "3=IF"],
          r"--model is required \(except with --recording\)"),
    usage("diagnose band", ["diagnose", "--recording", "{file}", "--band", "5000"],
          r"argument --band: give LOW,HIGH in Hz or .kurtogram., got .5000."),
    cli("diagnose recording", ["diagnose", "--recording", "{file}", "--healthy", "{file}",
                               "--rpm", "1800"], r"file\.txt: no rows of numbers under its first row"),
    usage("calibrate fault", ["calibrate", "--recording", "{file}", "--fault-location", "ball",
                              "-o", "{tmp}/plant.json"], r"describe --fault-recording FILE"),
    cli("calibrate recording", ["calibrate", "--recording", "{file}", "--rpm", "1800", "--fs",
                                "12000", "-o", "{tmp}/plant.json"],
        r"file\.txt: no rows of numbers under its first row"),
    cli("simulate plant params", ["simulate", "--duration", "0.1", "--plant-params", "{file}"],
        r"file\.txt: not a plant calibration"),
    cli("dataset plant params", ["dataset", "--preset", "sf", "--scale", "tiny", "-q",
                                 "--plant-params", "{file}", "-o", "{tmp}/d"],
        r"file\.txt: not a plant calibration"),
    cli("monitor missing", ["monitor", "--model", "{tmp}/none.zip"], r"No such file or directory"),
    cli("monitor model", ["monitor", "--model", "{artifact}"], r"records no window shape"),
    cli("monitor store", ["monitor", "--model", "{artifact}", "--store", "{tmp}/h.db"],
        r"--store and --robot go together"),
    cli("history missing", ["history", "--store", "{tmp}/none.db"], r"no store at .*none\.db"),
    cli("history corrupt", ["history", "--store", "{file}"],
        r"cannot read the health store .*file\.txt \(DatabaseError: file is not a database\)"),
    usage("history joint", ["history", "--store", "{file}", "--joint", "7"],
          r"argument --joint: invalid choice: 7"),
    usage("history coverage", ["history", "--store", "{file}", "--coverage", "80"],
          r"argument --coverage: must be between 0 and 1, got 80"),
    cli("serve missing", ["serve", "--store", "{tmp}/none.db"], r"no store at .*none\.db"),
    usage("serve port", ["serve", "--store", "{file}", "--port", "web"],
          r"argument --port: invalid int value: 'web'"),
    cli("fleet robots", ["fleet", "--model", "{artifact}", "--store", "{tmp}/f.db", "--robots",
                         "0"], r"need at least one robot and a positive number of days"),
    cli("fleet share", ["fleet", "--model", "{artifact}", "--store", "{tmp}/f.db", "--failing",
                        "2"], r"failing must be a share in \[0, 1\], got 2"),
    cli("demo output", ["demo", "--scale", "tiny", "-q", "-o", "{file}"], r"Not a directory"),
    usage("demo scale", ["demo", "--scale", "paper"], r"argument --scale: invalid choice"),
    cli("reproduce output", ["reproduce", "--scale", "tiny", "-q", "-o", "{file}"],
        r"Not a directory"),
    usage("reproduce scale", ["reproduce", "--scale", "huge"], r"argument --scale: invalid"),
    cli("reproduce real", ["reproduce", "--real", "{tmp}", "-o", "{tmp}/r"],
        r"holds no recording that reads as it is"),
    cli("reproduce seeds", ["reproduce", "--scale", "tiny", "-q", "--model-seeds", "0", "-o",
                            "{tmp}/report"], r"model_seeds must be a positive integer, got 0"),
    usage("reproduce seeds type", ["reproduce", "--model-seeds", "two"],
          r"argument --model-seeds: invalid int value: 'two'"),
]


def run_cli(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exit_:
            code = exit_.code
    return code, err.getvalue()


@pytest.mark.parametrize("argv, code, pattern", CLI_CASES)
def test_bad_command_lines_give_one_error_line(ctx, argv, code, pattern):
    argv = [arg.format(tmp=ctx.tmp, file=ctx.file, artifact=ctx.artifact) for arg in argv]
    returned, err = run_cli(argv)
    assert returned == code, err
    lines = err.splitlines()
    assert "Traceback" not in err and lines, err
    assert re.fullmatch(r"gluondiag( [\w-]+)?: error: .*", lines[-1]), err
    assert re.search(pattern, lines[-1]), err
    if code == 1:
        assert len(lines) == 1, err


# Commands whose bad-input cases are still to be added to CLI_CASES.
KNOWN_WITHOUT_CASES: set[str] = set()


def test_every_command_has_a_bad_input_case():
    """A new command without a case in CLI_CASES (or KNOWN_WITHOUT_CASES) fails here."""
    from gluondiag.cli import build_parser

    commands = set(build_parser()._subparsers._group_actions[0].choices)
    covered = {case.values[0][0] for case in CLI_CASES}
    assert commands - covered <= KNOWN_WITHOUT_CASES, sorted(commands - covered)
    assert not covered & KNOWN_WITHOUT_CASES, "drop the covered ones from KNOWN_WITHOUT_CASES"
