"""The paper protocol: one run per label at fixed conditions, split by window; ours by run."""

import json

import numpy as np
import pytest

from gluondiag import labels
from gluondiag.cli import main
from gluondiag.data import PAPER_CONDITIONS, PRESETS, SAMPLINGS, DatasetError, load, make_dataset
from gluondiag.data import plan_paper_runs
from gluondiag.data.presets import MIXED_SPLIT
from gluondiag.data.protocols import PaperConditions

PAPER_SF = dict(preset="sf", scale="tiny", sampling="paper", protocol="paper", progress=False)


def shared_samples(dataset, a, b) -> int:
    """Samples windows ``a`` and ``b`` of one run share."""
    gap = abs(int(dataset.position[a]) - int(dataset.position[b])) * dataset.meta["stride"]
    return max(0, dataset.meta["window"] - gap)


@pytest.fixture(scope="module")
def paper_sf(tmp_path_factory):
    return make_dataset(out=tmp_path_factory.mktemp("paper") / "sf", n_jobs=2, **PAPER_SF)


@pytest.fixture(scope="module")
def ours_sf(tmp_path_factory):
    return make_dataset("sf", out=tmp_path_factory.mktemp("ours") / "sf", scale="tiny",
                        sampling="paper", progress=False, n_jobs=2)


def test_paper_plans_one_run_per_label_at_fixed_conditions():
    for name in ("sf", "mf", "jf-mf"):
        spec = PRESETS[name]
        plans = plan_paper_runs(spec, spec.labels, 2, spec.windows_per_label("paper"),
                                SAMPLINGS["paper"], seed=3)
        assert [p.label for p in plans] == list(spec.labels)
        for plan in plans:
            s = plan.scenario
            faulty = np.asarray(s.faults) != 0
            assert plan.split == MIXED_SPLIT and s.motion == 2
            assert s.noise_std == PAPER_CONDITIONS.noise_std
            assert np.allclose(np.asarray(s.defect_width)[faulty], PAPER_CONDITIONS.defect_width_m)
            assert not np.asarray(s.defect_width)[~faulty].any()
            if spec.stage == 1:
                assert set(np.asarray(s.faults)[faulty]) <= {PAPER_CONDITIONS.fault_type}
                assert labels.mask_to_label(faulty, spec.labels) == plan.label
            else:  # the label names joint 2's type; companion joint 3 has the fixed type
                assert s.faults[1] == labels.fault_code(plan.label)
                assert s.faults[2] == PAPER_CONDITIONS.fault_type
            # the paper's proportions: 1000 + 200 (stage 1), 500 + 100 (stage 2) per label
            n_train, n_test = spec.windows_per_label("paper")
            assert plan.n_windows == n_train + n_test and len(plan.test_windows) == n_test
            assert len(set(plan.test_windows)) == n_test


def test_paper_test_windows_overlap_training_windows_of_the_same_run(paper_sf):
    assert paper_sf.protocol == "paper" and paper_sf.meta["stride"] == 10  # 99 % overlap
    train, test = paper_sf.train_test()
    assert len(train) == 14 and len(test) == 7
    assert set(test.y_label) == set(train.y_label) == set(paper_sf.labels)
    for k in np.flatnonzero(paper_sf.split == "test"):
        same_run = np.flatnonzero((paper_sf.groups == paper_sf.groups[k])
                                  & (paper_sf.split == "train"))
        assert same_run.size and max(shared_samples(paper_sf, k, m) for m in same_run) >= 980
    # the split is by window: windows of one run are in both splits
    assert set(train.groups.tolist()) == set(test.groups.tolist())


def test_ours_never_splits_a_run(ours_sf):
    train, test = ours_sf.train_test()
    assert ours_sf.protocol == "ours"
    assert not set(train.groups.tolist()) & set(test.groups.tolist())
    assert {run["split"] for run in ours_sf.meta["runs"]} == {"train", "test"}


def test_a_paper_window_is_the_run_cut_at_its_position(paper_sf):
    """Consecutive windows of a run are the same signal shifted by one stride."""
    stride = paper_sf.meta["stride"]
    run = np.flatnonzero(paper_sf.groups == paper_sf.groups[0])
    first, second = np.asarray(paper_sf.X[run[0]]), np.asarray(paper_sf.X[run[1]])
    assert paper_sf.position[run].tolist() == [0, 1, 2]
    np.testing.assert_array_equal(first[stride:], second[:-stride])


def test_the_protocol_is_in_meta_and_keeps_datasets_apart(paper_sf, tmp_path):
    meta = json.loads((paper_sf.path / "meta.json").read_text())
    assert meta["protocol"] == "paper" and meta["config"]["protocol"] == "paper"
    assert meta["config"]["conditions"]["defect_width_m"] == PAPER_CONDITIONS.defect_width_m
    reloaded = load(paper_sf.path)
    np.testing.assert_array_equal(reloaded.split, paper_sf.split)
    # the same directory cannot silently become a dataset of the other protocol
    with pytest.raises(DatasetError, match="another configuration|overwrite"):
        make_dataset("sf", out=paper_sf.path, scale="tiny", sampling="paper", progress=False)


def test_paper_stride_can_be_set_and_is_validated(tmp_path):
    ds = make_dataset(out=tmp_path / "s100", stride=100, labels=["Norm"], **PAPER_SF)
    assert ds.meta["stride"] == 100 and ds.X.shape[0] == 3
    with pytest.raises(ValueError, match="stride must be a positive number of samples"):
        make_dataset(out=tmp_path / "bad", stride=0, **PAPER_SF)
    with pytest.raises(ValueError, match="unknown protocol 'papers'"):
        make_dataset("sf", out=tmp_path / "bad", protocol="papers", progress=False)


def test_conditions_give_the_stride_of_their_overlap():
    assert PAPER_CONDITIONS.stride(1000) == 10 and PAPER_CONDITIONS.stride(10) == 1
    assert PaperConditions(overlap=0.9).stride(10_000) == 1000


def test_corrupt_test_windows_are_refused(paper_sf, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(paper_sf.path, copy)
    meta = json.loads((copy / "meta.json").read_text())
    meta["runs"][0]["test_windows"] = [99]
    (copy / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(DatasetError, match="malformed test windows"):
        load(copy)


def test_cli_makes_and_describes_a_paper_dataset(tmp_path, capsys):
    out = tmp_path / "jf"
    assert main(["dataset", "--preset", "jf-sf", "--scale", "tiny", "--sampling", "paper",
                 "--protocol", "paper", "--labels", "JF0,JF1", "-q", "-o", str(out)]) == 0
    assert "protocol paper" in capsys.readouterr().out
    assert main(["dataset", "info", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "protocol paper" in shown and "2 train+test" in shown


def test_ours_can_draw_only_some_fault_types(tmp_path):
    ds = make_dataset("sf", out=tmp_path / "if", scale="tiny", sampling="paper", window=100,
                      fault_types=["IF"], labels=["SF2", "SF3"], progress=False)
    assert set(ds.y[ds.y > 0].tolist()) == {1} and ds.meta["config"]["fault_types"] == [1]
    with pytest.raises(ValueError, match="must name faults"):
        make_dataset("sf", out=tmp_path / "bad", fault_types=["Norm"], progress=False)
