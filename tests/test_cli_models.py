"""`gluondiag train`, `evaluate` and `diagnose` on tiny datasets of the FMU at 100 Hz."""

import json
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest
import torch

from gluondiag import cli, labels, persist
from gluondiag.data import make_dataset
from gluondiag.pipeline import make_baseline
from gluondiag.plant import Scenario, simulate
from gluondiag.plant.signals_io import write_signals
from artifact_helpers import edit_manifest

# The "paper" sampling (100 Hz point samples of a 2 kHz run) with 2 s windows keeps runs short.
SMALL_PAPER = dict(scale="tiny", sampling="paper", window=200, stride=50, progress=False,
                   n_jobs=1)


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """Train on one core: the tests share the machine with other work."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture(scope="module")
def sf_data(tmp_path_factory):
    """sf at tiny scale: 21 runs, 21 windows of 200 samples x 12 channels (accelerometers and
    joint angles) at 100 Hz."""
    return make_dataset("sf", out=tmp_path_factory.mktemp("sf") / "ds", **SMALL_PAPER).path


@pytest.fixture(scope="module")
def jf_data(tmp_path_factory):
    """jf-sf at tiny scale: windows of joint 2's channel, labels JF0-JF5."""
    return make_dataset("jf-sf", out=tmp_path_factory.mktemp("jf") / "ds", **SMALL_PAPER).path


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    return tmp_path_factory.mktemp("models")


@pytest.fixture(scope="module")
def two_stage(sf_data, models):
    """The default model (two-stage LSTM + DCNN) of sf, trained at the tiny budget."""
    path = models / "two_stage.zip"
    assert cli.main(["train", str(sf_data), "-o", str(path), "--budget", "tiny"]) == 0
    return path


@pytest.fixture(scope="module")
def nbc(sf_data, models):
    """A stage-1 label classifier (NBC) of sf."""
    path = models / "new" / "folder" / "nbc.zip"  # missing folders are created
    assert cli.main(["train", str(sf_data), "-o", str(path), "--model", "nbc"]) == 0
    return path


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    """A 2.5 s run of motion 1 with joint 3 IF at 2 kHz, as `gluondiag simulate -o` writes it."""
    scenario = Scenario(motion=1, duration=2.5, faults="3=IF", fs=2000.0,
                        parameters={"sensors.noise_rate": 100.0})
    return write_signals(tmp_path_factory.mktemp("run") / "run.csv", simulate(scenario))


def joint_rows(out):
    """The split rows of the per-joint table of `gluondiag diagnose`."""
    lines = out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("joint"))
    return [line.split() for line in lines[header + 1:header + 7]]


def run_cli(capsys, *argv):
    code = cli.main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --- normal use -------------------------------------------------------------------------------


def test_train_saves_a_two_stage_model_with_its_dataset_and_score(two_stage, sf_data):
    manifest = persist.read_manifest(two_stage)
    metadata = manifest["metadata"]
    assert manifest["estimator"]["class"].endswith("TwoStageDiagnoser")
    assert metadata["target"] == "fault_codes" and metadata["model"] == "two-stage"
    assert (metadata["preset"], metadata["sampling"], metadata["fs"], metadata["window"]) == (
        "sf", "paper", 100.0, 200)
    assert metadata["dataset"] == str(sf_data.resolve()) and metadata["budget"] == "tiny"
    assert 0.0 <= metadata["test_score"] <= 1.0 and metadata["n_test"] == 7


def test_evaluate_a_two_stage_model_prints_both_stages_and_writes_json(
        two_stage, sf_data, tmp_path, capsys):
    out_json = tmp_path / "scores.json"
    code, out, err = run_cli(capsys, "evaluate", "--model", two_stage, sf_data, "--json", out_json)
    assert code == 0 and err == ""
    for text in ("exact-match accuracy", "per-joint accuracy", ":  J1 ", "stage-1 label accuracy",
                 "over the 7 runs resampled",
                 "precision    recall  f1-score", "confusion matrix", "fault types over all"):
        assert text in out
    scores = json.loads(out_json.read_text())
    assert scores["split"] == "test" and scores["n_windows"] == 7
    assert scores["accuracy"] == persist.read_manifest(two_stage)["metadata"]["test_score"]
    assert len(scores["per_joint_accuracy"]) == 6
    assert np.sum(scores["stage1"]["confusion"]["matrix"]) == 7
    assert np.sum(scores["fault_confusion"]["matrix"]) == 7 * 6


def test_evaluate_a_label_classifier_on_every_split(nbc, sf_data, capsys):
    sizes = {}
    for split in ("train", "test", "all"):
        code, out, _ = run_cli(capsys, "evaluate", "--model", nbc, sf_data, "--split", split)
        assert code == 0 and "\naccuracy " in out and "SF6" in out
        sizes[split] = int(out.split(" windows of ")[0].rsplit(" ", 1)[1])
    assert sizes == {"train": 14, "test": 7, "all": 21}


def test_evaluate_refuses_to_score_across_protocols_unless_told(nbc, sf_data, tmp_path, capsys):
    paper = make_dataset("sf", out=tmp_path / "paper", protocol="paper", **SMALL_PAPER).path
    assert persist.read_manifest(nbc)["metadata"]["protocol"] == "ours"
    code, _, err = run_cli(capsys, "evaluate", "--model", nbc, paper)
    assert code == 1 and "trained under protocol ours" in err and "--cross-protocol" in err
    out_json = tmp_path / "cross.json"
    code, out, _ = run_cli(capsys, "evaluate", "--model", nbc, paper, "--cross-protocol",
                           "--json", out_json)
    assert code == 0 and "CROSS-PROTOCOL" in out and "protocol paper" in out
    scores = json.loads(out_json.read_text())
    assert (scores["protocol"], scores["model_protocol"]) == ("paper", "ours")
    # the same protocol needs no flag, and says which it is
    code, out, _ = run_cli(capsys, "evaluate", "--model", nbc, sf_data)
    assert code == 0 and "protocol ours" in out and "CROSS-PROTOCOL" not in out


def test_diagnose_simulates_a_run_at_the_models_rate(two_stage, capsys):
    """A 100 Hz model's run is simulated at 2 kHz and point sampled, as its dataset was. (The
    tiny two-stage nets learn nothing, so the verdict is checked on the per-joint models.)"""
    code, out, err = run_cli(capsys, "diagnose", "--model", two_stage, "--fault", "3=IF",
                             "--duration", "2.5")
    assert code == 0 and err == ""
    assert "on simulated motion 1, faults 3=IF: 5001 samples at 2000 Hz (2.5 s)" in out
    assert "3 windows starting every 0.2 s from 0 to 0.4 s" in out
    assert [row[0] for row in joint_rows(out)] == ["1", "2", "3", "4", "5", "6"]


def test_a_model_of_another_release_series_is_diagnosed_with_the_flag_only(nbc, run_csv,
                                                                          tmp_path, capsys):
    other = tmp_path / "other.zip"
    other.write_bytes(nbc.read_bytes())
    edit_manifest(other, lambda manifest: manifest["versions"].update(gluondiag="0.8.0"))
    command = ["diagnose", "--model", other, "--signals", run_csv, "--stride", 0.25]
    code, _, err = run_cli(capsys, *command)
    assert code != 0 and "0.8.0" in err and "give --allow-version-mismatch" in err
    with pytest.warns(UserWarning, match="incompatible versions"):
        code, out, _ = run_cli(capsys, *command, "--allow-version-mismatch")
    assert code == 0 and "3 windows starting every 0.25 s" in out


def test_diagnose_a_signals_csv_with_a_label_classifier(nbc, run_csv, capsys):
    code, out, _ = run_cli(capsys, "diagnose", "--model", nbc, "--signals", run_csv,
                           "--stride", 0.25)
    assert code == 0 and "5001 samples at 2000 Hz" in out
    assert "3 windows starting every 0.25 s" in out and "truth" not in out
    # the label names the faulty joint, not its type; the others stay healthy
    assert [row[1] for row in joint_rows(out)] == ["Norm", "Norm", "Fault?", "Norm", "Norm", "Norm"]


def test_train_on_a_stage2_dataset_defaults_to_the_dcnn_on_labels(jf_data, models, capsys):
    path = models / "dcnn.zip"
    code, out, _ = run_cli(capsys, "train", jf_data, "-o", path, "--budget", "tiny")
    assert code == 0 and "training DCNN" in out and "test accuracy" in out
    epochs = [line for line in out.splitlines() if line.strip().startswith("epoch ")]
    assert epochs and "train_loss" in epochs[0] and epochs[-1].endswith("done)")
    assert "\x1b[" not in out  # plain text: no colour codes in piped output
    code, out, _ = run_cli(capsys, "train", jf_data, "-o", path, "--budget", "tiny", "-q")
    assert code == 0 and "train_loss" not in out
    manifest = persist.read_manifest(path)
    assert manifest["metadata"]["target"] == "labels"
    assert manifest["estimator"]["classes_"] == list(labels.FAULT_LABELS)
    code, out, _ = run_cli(capsys, "evaluate", "--model", path, jf_data)
    assert code == 0 and "JF5" in out


def test_every_command_has_help_with_an_example():
    for command in ("train", "evaluate", "diagnose"):
        result = subprocess.run([sys.executable, "-m", "gluondiag.cli", command, "--help"],
                                capture_output=True, text=True, check=True)
        assert "example" in result.stdout and f"gluondiag {command} " in result.stdout


def test_gitignore_covers_the_default_output_folders():
    from pathlib import Path

    ignored = set(Path(__file__).parents[1].joinpath(".gitignore").read_text().split())
    subcommands = next(a for a in cli.build_parser()._actions if a.dest == "command").choices
    for command in ("demo", "reproduce"):
        default = subcommands[command].get_default("output")
        assert f"/{default}/" in ignored, f"{command} writes {default}/ by default"


# --- bad input --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def misfits(models):
    """Artifacts that do not fit sf: one channel (stage 2), 100-sample windows, MF labels,
    and a damaged file."""
    rng = np.random.default_rng(0)
    one_channel = make_baseline("nbc").fit(rng.normal(size=(12, 200, 1)), labels.FAULT_LABELS * 2)
    short = make_baseline("nbc").fit(rng.normal(size=(4, 100, 6)), ["Norm", "SF1"] * 2)
    mf = make_baseline("nbc").fit(rng.normal(size=(4, 200, 12)), ["Norm", "MF1"] * 2)
    paths = {}
    for name, model in (("one_channel", one_channel), ("short", short), ("mf", mf)):
        paths[name] = models / f"{name}.zip"
        persist.save(model, paths[name], metadata={"fs": 100.0})
    paths["damaged"] = models / "damaged.zip"
    with zipfile.ZipFile(paths["damaged"], "w") as archive:
        archive.writestr("model.joblib", b"not a model")
    paths["text"] = models / "text.zip"
    paths["text"].write_text("hello")
    return paths


@pytest.mark.parametrize("argv, message", [
    (["train", "{missing}", "-o", "{out}"], "is not a directory"),
    (["train", "{sf}", "-o", "{out}", "--model", "Transformer"],
     "unknown model 'Transformer' for the stage-1 dataset .* use one of LSTM, RNN"),
    (["train", "{jf}", "-o", "{out}", "--model", "two-stage"], "stage-2 dataset .* DCNN, CNN"),
    (["train", "{sf}", "-o", "{out}", "--model", "SVM", "--mode", "multilabel"],
     "--mode applies to the two-stage model only, not SVM"),
    (["evaluate", "--model", "{missing}", "{sf}"], "No such file"),
    (["evaluate", "--model", "{text}", "{sf}"], "not a gluondiag artifact"),
    (["evaluate", "--model", "{damaged}", "{sf}"], "no manifest.json"),
    (["evaluate", "--model", "{one_channel}", "{sf}"],
     r"one_channel.zip does not fit .*ds: the model reads windows of 200 samples x 1 channels at "
     r"100 Hz \(2 s\), the dataset holds windows of 200 samples x 12 channels \(acc\[1\]"),
    (["evaluate", "--model", "{short}", "{sf}"], "model reads windows of 100 samples x 6"),
    (["evaluate", "--model", "{mf}", "{sf}"],
     "the dataset holds labels SF1, SF2, .* the model learned only MF1, Norm"),
    (["evaluate", "--model", "{two_stage}", "{jf}"],
     r"x 12 channels \(acc\[1\].* x 2 channels \(acc\[2\], q\[2\]\)"),
    (["evaluate", "--model", "{two_stage}", "{missing}"], "is not a directory"),
    (["diagnose", "--model", "{one_channel}", "--fault", "3=IF"], "not a fault-type classifier"),
    (["diagnose", "--model", "{two_stage}", "--signals", "{missing}"], "no signals file"),
    (["diagnose", "--model", "{two_stage}", "--signals", "{text}"], "has no column time"),
    (["diagnose", "--model", "{two_stage}", "--fault", "3=XF"], "unknown fault type 'XF'"),
    (["diagnose", "--model", "{two_stage}", "--fault", "3=IF", "--duration", "1"],
     "fewer than one window"),
    (["diagnose", "--model", "{damaged}", "--fault", "3=IF"], "no manifest.json"),
])
def test_bad_input_exits_1_with_one_line(argv, message, sf_data, jf_data, two_stage, misfits,
                                         tmp_path, capsys):
    where = {"sf": sf_data, "jf": jf_data, "two_stage": two_stage, "out": tmp_path / "m.zip",
             "missing": tmp_path / "missing", "tmp": tmp_path, **misfits}
    code, out, err = run_cli(capsys, *(arg.format(**where) for arg in argv))
    assert code == 1
    assert len(err.strip().splitlines()) == 1 and err.startswith(f"gluondiag {argv[0]}: error:")
    assert re.search(message, err), err


@pytest.mark.parametrize("argv", [
    ["train", "data"],  # no -o
    ["evaluate", "--model", "m.zip", "data", "--split", "validation"],
    ["diagnose", "--model", "m.zip"],  # neither --signals nor --fault
    ["diagnose", "--model", "m.zip", "--signals", "r.csv", "--fault", "3=IF"],
    ["diagnose", "--model", "m.zip", "--frobnicate"],
])
def test_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(argv)
    assert exit_info.value.code == 2 and "usage: gluondiag" in capsys.readouterr().err


def test_simulation_options_are_refused_with_a_signals_csv(two_stage, run_csv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["diagnose", "--model", str(two_stage), "--signals", str(run_csv),
                  "--seed", "3"])
    assert exit_info.value.code == 2
    assert "--seed describe a simulated run, not --signals" in capsys.readouterr().err


# --- the per-joint diagnoser (joint_data, joint_model: conftest.py) ----------------------------


def test_train_defaults_to_the_per_joint_diagnoser_where_windows_carry_angles(
        joint_model, joint_data, capsys):
    manifest = persist.read_manifest(joint_model)
    assert manifest["estimator"]["class"].endswith("JointDiagnoser")
    assert manifest["estimator"]["channels"] == [f"acc[{j}]" for j in range(1, 7)] + \
        [f"q[{j}]" for j in range(1, 7)]
    metadata = manifest["metadata"]
    assert metadata["model"] == "joint" and metadata["runs"] == {"train": 14, "test": 7}
    code, out, err = run_cli(capsys, "evaluate", "--model", joint_model, joint_data)
    assert code == 0 and err == ""
    for text in ("false alarms on", "% of healthy joints", "faulty joints detected",
                 "defect width: mean absolute error", "detection against defect width",
                 "a90"):
        assert text in out


FAULTY_JOINT_3 = ["Norm", "Norm", "IF", "Norm", "Norm", "Norm"]


@pytest.mark.parametrize("faults, expected", [("3=IF", FAULTY_JOINT_3), ("Norm", ["Norm"] * 6)])
def test_diagnose_a_simulated_run_beside_the_truth(joint_model, faults, expected, capsys):
    """The faulty joint is named with its type, and no healthy joint is called faulty."""
    code, out, err = run_cli(capsys, "diagnose", "--model", joint_model, "--fault", faults,
                             "--duration", 12)
    assert code == 0 and err == ""
    assert f"faults {faults}: 120001 samples at 10000 Hz (12 s)" in out
    rows = joint_rows(out)
    assert [row[0] for row in rows] == ["1", "2", "3", "4", "5", "6"]
    assert [row[1] for row in rows] == expected  # the verdict
    assert [row[-1] for row in rows] == expected and "differs" not in out  # the truth beside


def test_diagnose_combines_consecutive_windows_and_writes_json(joint_model, tmp_path, capsys):
    out_json = tmp_path / "diagnosis.json"
    code, out, err = run_cli(capsys, "diagnose", "--model", joint_model, "--fault", "3=IF",
                             "--width", "0.6e-3", "--json", out_json)
    assert code == 0 and err == ""
    assert "6 windows starting every 4 s from 0 to 20 s; verdicts combine the last 6" in out
    assert "p(fault)" in out and "width [mm]" in out
    assert [row[1] for row in joint_rows(out)] == FAULTY_JOINT_3
    content = json.loads(out_json.read_text())
    assert content["truth"] == [0, 0, 1, 0, 0, 0] and len(content["window_codes"]) == 6
    assert content["verdict_names"] == FAULTY_JOINT_3  # a 0.6 mm inner-race defect is found
    evidence = content["evidence"]
    assert max(evidence["n_windows"]) == 6 and len(evidence["p_faulty"]) == 6
    assert evidence["p_faulty"][2] > 0.9 and max(np.delete(evidence["p_faulty"], 2)) < 0.5
    # a width for the faulty joint only (at this size its estimate is poor: 0.2 mm)
    assert [width is not None for width in evidence["width_mm"]] == [False, False, True, False,
                                                                      False, False]


def test_a_model_of_angles_refuses_signals_without_them(joint_model, tmp_path, capsys):
    signals = simulate(Scenario(motion=1, duration=4.5))
    csv = write_signals(tmp_path / "acc_only.csv", signals)
    lines = csv.read_text().splitlines()
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if not name.startswith("q[")]
    csv.write_text("\n".join(",".join(row.split(",")[i] for i in keep) for row in lines) + "\n")
    code, _, err = run_cli(capsys, "diagnose", "--model", joint_model, "--signals", csv)
    assert code == 1 and "reads the joint angles q[1], q[2]" in err and "give q" in err


def test_train_takes_the_false_alarm_rate_by_the_flag_diagnose_uses_and_the_old_one_with_a_line(
        capsys):
    parser = cli.build_parser()
    new = parser.parse_args(["train", "data", "-o", "m.zip", "--false-alarm-rate", "0.02"])
    assert new.false_alarm == 0.02 and capsys.readouterr().err == ""
    old = parser.parse_args(["train", "data", "-o", "m.zip", "--false-alarm", "0.03"])
    assert old.false_alarm == 0.03
    assert "--false-alarm is renamed --false-alarm-rate" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parser.parse_args(["train", "--help"])
    shown = capsys.readouterr().out
    assert "--false-alarm-rate RATE" in shown and "--false-alarm RATE" not in shown
