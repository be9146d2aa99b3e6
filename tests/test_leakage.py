"""The leakage probe: the sample memoriser and the train-test overlap of each protocol."""

import numpy as np
import pytest
from sklearn.base import clone

from gluondiag.data import make_dataset
from gluondiag.experiments.leakage import SampleMemoriser, train_overlap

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
