"""The leakage probe: the sample memoriser and the train-test overlap of each protocol."""

import numpy as np
import pytest
from sklearn.base import clone

from gluondiag.data import make_dataset
from gluondiag.leakage import SampleMemoriser, train_overlap

TINY = dict(scale="tiny", sampling="paper", window=200, progress=False, n_jobs=2)


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("leak")
    return {protocol: make_dataset("sf", out=root / protocol, protocol=protocol, **TINY)
            for protocol in ("paper", "ours")}


def test_the_memoriser_scores_by_overlap_alone(datasets):
    paper_train, paper_test = datasets["paper"].train_test()
    memoriser = SampleMemoriser().fit(np.asarray(paper_train.X), paper_train.y_label)
    assert memoriser.score(np.asarray(paper_test.X), paper_test.y_label) == 1.0
    assert (memoriser.matched_fraction(paper_test.X) > 0.9).all()
    ours_train, ours_test = datasets["ours"].train_test()
    memoriser = clone(memoriser).fit(np.asarray(ours_train.X), ours_train.y_label)
    assert not memoriser.matched_fraction(ours_test.X).any()
    # nothing remembered: every window gets the most frequent training label
    assert len(set(memoriser.predict(ours_test.X))) == 1


def test_overlap_is_large_under_paper_and_nil_under_ours(datasets):
    paper, ours = datasets["paper"], datasets["ours"]
    overlap = train_overlap(paper)
    assert np.isnan(overlap[paper.split == "train"]).all()
    stride, window = paper.meta["stride"], paper.meta["window"]
    assert stride == 2 and (overlap[paper.split == "test"] >= 1 - 2 * stride / window).all()
    assert (train_overlap(ours)[ours.split == "test"] == 0).all()


def test_the_memoriser_refuses_bad_input():
    X = np.zeros((3, 10, 2), dtype=np.float32)
    memoriser = SampleMemoriser()
    with pytest.raises(ValueError, match="one label per window"):
        memoriser.fit(X, ["a", "b"])
    bad = X.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        memoriser.fit(bad, ["a", "b", "c"])
    memoriser.fit(X, ["a", "b", "c"])
    with pytest.raises(ValueError, match="channels|features"):
        memoriser.predict(np.zeros((1, 10, 3), dtype=np.float32))
    with pytest.raises(Exception, match="not fitted"):
        SampleMemoriser().predict(X)


def test_a_sample_shared_by_labels_is_forgotten():
    X = np.random.default_rng(1).normal(size=(2, 5, 1)).astype(np.float32)
    X[1, 0] = X[0, 0]  # both runs start alike
    memoriser = SampleMemoriser().fit(X, ["a", "b"])
    assert memoriser.n_keys_ == 8
    probe = X[:1].copy()
    probe[0, 1:] = 99.0  # only the shared first sample is known
    assert memoriser.matched_fraction(probe).tolist() == [0.0]
