"""gluondiag.data generation and storage: tiny datasets of every preset, determinism, resuming,
atomic writes, bad input, and the `gluondiag dataset` commands. Kills at random points and
write errors: test_fault_injection.py; Dask: test_distributed.py."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gluondiag import labels
from gluondiag.cli import main
from gluondiag.data import Augmentation, DatasetError, generate, load, make_dataset, run_scenario
from gluondiag.plant import simulate
from gluondiag.channels import ACCELEROMETERS, WITH_ANGLES
from data_helpers import TINY_SF, assert_same_dataset


@pytest.fixture(scope="module")
def sf_tiny(tmp_path_factory):
    """The sf preset at tiny scale, one worker: 21 runs of one window."""
    return make_dataset(out=tmp_path_factory.mktemp("sf") / "ds", n_jobs=1, **TINY_SF)


def assert_split_by_run(dataset):
    train, test = dataset.train_test()
    assert len(train) + len(test) == len(dataset) and len(test) > 0
    assert not set(train.groups.tolist()) & set(test.groups.tolist())
    for group in np.unique(dataset.groups):
        rows = dataset.groups == group
        assert len(set(dataset.y_label[rows])) == 1 and len(set(dataset.split[rows])) == 1


def test_sf_dataset_is_stored_as_documented(sf_tiny):
    ds, meta = sf_tiny, sf_tiny.meta
    assert ds.X.shape == (21, 10_000, 12) and ds.X.dtype == np.float32
    assert ds.channels == tuple(meta["channels"]) == WITH_ANGLES
    assert isinstance(ds.X, np.memmap) and ds.X.mode == "r"
    assert ds.y.shape == (21, 6) and ds.groups.shape == ds.y_label.shape == (21,)
    assert np.all(np.isfinite(ds.X)) and ds.X.std() > 0
    assert meta["labels"] == list(labels.SF_LABELS) and meta["fs"] == 10_000.0
    assert (meta["window"], meta["stride"], meta["seed"]) == (10_000, 2_500, 0)
    assert len(meta["fmu_sha256"]) == 64 and {"numpy", "fmpy", "joblib"} <= set(meta["versions"])
    assert len(meta["runs"]) == 21 and meta["n_windows"] == {"train": 14, "test": 7}
    assert ds.counts() == {label: {"train": 2, "test": 1} for label in labels.SF_LABELS}
    assert ds.run_counts() == ds.counts()  # tiny: one window per run
    widths = ds.defect_width
    assert widths.shape == (21, 6) and np.all((widths > 0) == (ds.y != 0))
    assert np.all((widths[ds.y != 0] >= 0.3e-3) & (widths[ds.y != 0] <= 0.7e-3))
    assert labels.mask_to_label(ds.y != 0, labels.SF_LABELS).tolist() == ds.y_label.tolist()
    assert sorted(os.listdir(ds.path)) == ["X.npy", "groups.npy", "meta.json", "y.npy",
                                           "y_label.npy"]
    assert_split_by_run(ds)


def test_windows_overlap_inside_a_run_and_are_the_simulated_signal(tmp_path):
    # small: each label's 100 training windows over 20 runs of 5, its 20 test windows over 20 runs
    ds = make_dataset("sf", out=tmp_path / "ds", scale="small", labels=["SF2"], window=1_000,
                      stride=250, progress=False, n_jobs=2)
    assert ds.run_counts() == {"SF2": {"train": 20, "test": 20}}
    run = ds.meta["runs"][3]
    assert run["n_windows"] == 5 and run["split"] == "train"
    first = ds.X[run["start"]]
    np.testing.assert_array_equal(ds.X[run["start"] + 1, :750], first[250:])
    scenario = replace(run_scenario(run), duration=0.05)
    signals = simulate(scenario)
    np.testing.assert_array_equal(first[:501, :6], signals.acc.astype(np.float32))
    np.testing.assert_array_equal(first[:501, 6:], signals.q.astype(np.float32))
    assert scenario.fs == 10_000.0 and scenario.faults == tuple(ds.y[run["start"]])


def test_windows_and_runs_per_label_can_be_given_instead_of_the_scale(tmp_path):
    # the demo's layout: runs of two windows a window apart (no shared samples), tests of one
    ds = make_dataset("sf", out=tmp_path / "ds", labels=["SF2"], window=1_000, stride=1_000,
                      windows_per_label=(4, 3), runs_per_label=(2, 3), progress=False, n_jobs=2)
    assert ds.run_counts() == {"SF2": {"train": 2, "test": 3}}
    train = [run for run in ds.meta["runs"] if run["split"] == "train"]
    assert [run["n_windows"] for run in train] == [2, 2]
    assert train[0]["duration_s"] == pytest.approx(0.2, abs=1e-3)
    assert ds.meta["config"]["runs_per_label"] == {"train": 2, "test": 3}


def test_train_test_views_the_stored_arrays_and_augments_training_only(sf_tiny):
    train, test = sf_tiny.train_test()
    assert np.shares_memory(train.X, sf_tiny.X) and np.shares_memory(test.X, sf_tiny.X)
    assert set(train.split) == {"train"} and set(test.split) == {"test"}
    augment = Augmentation(noise_std=0.05, scale=(0.8, 1.2))
    train_a, test_a = sf_tiny.train_test(augment=augment, random_state=1)
    assert not np.array_equal(train_a.X, train.X) and train_a.X.shape == train.X.shape
    np.testing.assert_array_equal(test_a.X, test.X)
    np.testing.assert_array_equal(train_a.X, sf_tiny.train_test(augment, 1)[0].X)


@pytest.mark.parametrize("preset, layout", [("mf", WITH_ANGLES), ("jf-sf", ("acc[2]", "q[2]")),
                                            ("jf-mf", ("acc[2]", "q[2]"))])
def test_every_preset_builds_at_tiny_scale(tmp_path, preset, layout):
    ds = make_dataset(preset, out=tmp_path / preset, scale="tiny", motion=2, seed=3,
                      progress=False)
    n_labels = len(ds.labels)
    assert ds.X.shape == (3 * n_labels, 10_000, len(layout)) and ds.meta["motion"] == 2
    assert ds.channels == layout
    if preset == "mf":
        assert ds.labels == labels.MF_LABELS
        assert labels.mask_to_label(ds.y != 0, labels.MF_LABELS).tolist() == ds.y_label.tolist()
    else:  # the label is joint 2's type; the full fault vector is kept
        assert ds.labels == labels.FAULT_LABELS
        assert labels.fault_label(ds.y[:, 1]).tolist() == ds.y_label.tolist()
        assert (ds.y[:, 2] > 0).all() if preset == "jf-mf" else (ds.y[:, 2] == 0).all()
        assert (ds.y[:, [0, 3, 4, 5]] == 0).all()
    assert_split_by_run(ds)


def test_paper_sampling_is_100_hz_point_sampling_of_the_simulation(tmp_path):
    ds = make_dataset("sf", out=tmp_path / "paper", scale="tiny", sampling="paper",
                      labels=["Norm", "SF2"], progress=False, angles=False)
    assert ds.X.shape == (6, 1_000, 6) and ds.meta["fs"] == 100.0
    assert ds.channels == ACCELEROMETERS  # the paper's windows: accelerometers only
    assert ds.meta["stride"] == 100 and ds.labels == ("Norm", "SF2")
    run = ds.meta["runs"][1]
    direct = simulate(replace(run_scenario(run), duration=2.0, fs=100.0, parameters={}))
    np.testing.assert_allclose(ds.X[run["start"], :201], direct.acc, rtol=1e-5, atol=1e-6)


def test_same_seed_same_bytes_for_one_and_two_workers(tmp_path, sf_tiny):
    two = make_dataset(out=tmp_path / "two", n_jobs=2, **TINY_SF)
    assert_same_dataset(tmp_path / "two", sf_tiny.path)
    other = make_dataset(out=tmp_path / "other", seed=1, n_jobs=2, **TINY_SF)
    assert not np.array_equal(other.X, two.X)


def test_an_interrupted_generation_resumes_to_the_same_dataset(tmp_path, monkeypatch, sf_tiny):
    out, calls = tmp_path / "ds", []
    real = generate.simulate_windows

    def failing_after_three(plan, *args):
        if len(calls) == 3:
            raise RuntimeError("worker lost")
        calls.append(plan.run)
        return real(plan, *args)

    monkeypatch.setattr(generate, "simulate_windows", failing_after_three)
    with pytest.raises(RuntimeError, match="worker lost"):
        make_dataset(out=out, n_jobs=1, **TINY_SF)
    assert len(list((out / "runs").glob("run_*.done"))) == 3
    with pytest.raises(DatasetError, match="unfinished generation.*resume"):
        load(out)
    monkeypatch.setattr(generate, "simulate_windows",
                        lambda plan, *args: calls.append(plan.run) or real(plan, *args))
    make_dataset(out=out, n_jobs=1, **TINY_SF)
    assert len(calls) == 21 and len(set(calls)) == 21  # the 3 stored runs were not redone
    assert sorted(os.listdir(out)) == sorted(os.listdir(sf_tiny.path))
    assert_same_dataset(out, sf_tiny.path)


def test_an_existing_dataset_is_reused_or_refused(sf_tiny, monkeypatch):
    path = sf_tiny.path
    monkeypatch.setattr(generate, "simulate_windows", lambda *args: pytest.fail("simulated"))
    again = make_dataset(out=path, n_jobs=1, **TINY_SF)
    np.testing.assert_array_equal(again.X, sf_tiny.X)
    with pytest.raises(DatasetError, match=r"another configuration; pass overwrite=True "
                                           r"\(--overwrite on the command line\)"):
        make_dataset(out=path, seed=9, **TINY_SF)


def test_overwrite_replaces_a_dataset_of_another_configuration(tmp_path, sf_tiny):
    path = shutil.copytree(sf_tiny.path, tmp_path / "ds")
    replaced = make_dataset(out=path, labels=["SF4"], overwrite=True, **TINY_SF)
    assert replaced.labels == ("SF4",) and load(path).X.shape == (3, 10_000, 12)


@pytest.mark.parametrize("kwargs, message", [
    (dict(preset="sf2"), "unknown preset 'sf2'"),
    (dict(labels=["Norm", "MF1"]), "unknown label 'MF1' for preset 'sf'"),
    (dict(scale="huge"), "unknown scale"),
    (dict(sampling="fast"), "unknown sampling"),
    (dict(window=200_000), "longer than the longest run"),
    (dict(motion=3), "unknown motion"),
    (dict(windows_per_label=(3,)), r"windows_per_label must be \(train, test\)"),
    (dict(runs_per_label=(2, 0)), "runs_per_label must be whole numbers >= 1"),
    (dict(windows_per_label=(2.5, 1)), "windows_per_label must be whole numbers"),
    (dict(runs_per_label=(1, 1), protocol="paper"), "runs_per_label is for the ours protocol"),
])
def test_bad_arguments_fail_before_anything_is_written(tmp_path, kwargs, message):
    arguments = TINY_SF | kwargs
    with pytest.raises(ValueError, match=message):
        make_dataset(out=tmp_path / "ds", **arguments)
    assert not (tmp_path / "ds").exists()


def test_a_foreign_output_directory_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(DatasetError, match="other files"):
        make_dataset(out=tmp_path, **TINY_SF)
    assert sorted(os.listdir(tmp_path)) == ["notes.txt"]


def corrupt_copy(source, target, damage):
    shutil.copytree(source, target)
    damage(Path(target))
    return target


def truncate_x(path):
    with open(path / "X.npy", "r+b") as handle:
        handle.truncate(path.joinpath("X.npy").stat().st_size // 2)


def change_y(path):
    y = np.load(path / "y.npy")
    y[0, 0] = 5
    np.save(path / "y.npy", y)


def edit_meta(path, **changes):
    meta = json.loads((path / "meta.json").read_text())
    (path / "meta.json").write_text(json.dumps(meta | changes))


def other_format(path):
    meta = json.loads((path / "meta.json").read_text())
    (path / "meta.json").write_text(json.dumps(meta | {"format_version": 99}))


@pytest.mark.parametrize("damage, message", [
    (truncate_x, "X.npy"),
    (change_y, "y.npy disagrees"),
    (other_format, "format version 99"),
    (lambda path: (path / "meta.json").write_text("{not json"), "cannot read"),
    (lambda path: (path / "meta.json").write_text('{"format": "other"}'), "not the meta"),
    (lambda path: (path / "groups.npy").unlink(), "groups.npy"),
    (lambda path: (path / "meta.json").unlink(), "not a gluondiag dataset"),
    (lambda path: edit_meta(path, channels=[f"acc[{j}]" for j in range(1, 7)]),
     r"X.npy holds 12 channels, but meta.json names 6: acc\[1\]"),
    (lambda path: edit_meta(path, channels=["acc[1]"] * 12), "bad channel layout.*more than once"),
])
def test_corrupt_or_foreign_directories_are_refused(tmp_path, sf_tiny, damage, message):
    path = corrupt_copy(sf_tiny.path, tmp_path / "copy", damage)
    with pytest.raises(DatasetError, match=message):
        load(path)


def test_load_refuses_what_is_not_a_directory(tmp_path):
    with pytest.raises(DatasetError, match="not a directory"):
        load(tmp_path / "missing")
    with pytest.raises(ValueError, match="no meta.json"):
        load(tmp_path)


def test_dataset_commands(tmp_path, capsys, sf_tiny):
    assert main(["dataset", "--preset", "jf-sf", "--scale", "tiny", "--labels", "JF0,JF4",
                 "--sampling", "paper", "--window", "2", "--stride", "0.5",
                 "-o", str(tmp_path / "jf"), "-q"]) == 0     # in seconds: 200 and 50 samples
    assert "6 windows (4 train, 2 test) of 200 samples" in capsys.readouterr().out
    assert load(tmp_path / "jf").labels == ("JF0", "JF4")
    assert load(tmp_path / "jf").meta["stride"] == 50
    assert main(["dataset", "--preset", "sf", "--scale", "tiny", "--labels", "SF3",
                 "--fault-types", "BF", "-o", str(tmp_path / "ball"), "-q"]) == 0
    assert set(load(tmp_path / "ball").y[:, 2]) == {6}   # the ball defect at joint 3
    assert main(["dataset", "info", str(sf_tiny.path)]) == 0
    out = capsys.readouterr().out
    assert "X 21 x 10000 x 12 float32" in out and "window 10000 samples (1 s)" in out
    assert "runs 21: 14 train, 7 test" in out and "SF6" in out and "2 (2)" in out
    assert main(["dataset", "info", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("gluondiag dataset: error:") and "\n" not in err
    assert main(["dataset", "make", "--preset", "sf", "--labels", "SF9", "-o",
                 str(tmp_path / "bad")]) == 1
    with pytest.raises(SystemExit) as exit_info:
        main(["dataset", "--scale", "tiny"])
    assert exit_info.value.code == 2
