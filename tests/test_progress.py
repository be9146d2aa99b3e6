"""Progress output: lines, not carriage-return frames, where stderr is a file or a pipe."""

import numpy as np

from gluondiag.progress import progress_bar


def _lines(err: str) -> list[str]:
    assert "\r" not in err
    return err.splitlines()


def test_piped_progress_is_a_line_per_tenth_of_the_work(capsys):
    assert list(progress_bar(range(25), total=25, desc="simulating", unit="run")) == list(range(25))
    lines = _lines(capsys.readouterr().err)
    assert lines[0] == "simulating: 0/25 runs (0 s)" and lines[-1].startswith("simulating: 25/25 runs")
    assert len(lines) == 11
    done = [int(line.split(": ")[1].split("/")[0]) for line in lines]
    assert done == sorted(done)


def test_counted_progress_resumes_from_the_work_done_before(capsys):
    with progress_bar(total=4, initial=3, desc="dataset", unit="run") as bar:
        bar.update(1)
    assert [line.split(" (")[0] for line in _lines(capsys.readouterr().err)] == [
        "dataset: 3/4 runs", "dataset: 4/4 runs"]


def test_disabled_progress_writes_nothing(capsys):
    with progress_bar(total=5, desc="x", unit="run", enabled=False) as bar:
        bar.update(5)
    assert capsys.readouterr().err == ""


def test_order_tracking_progress_piped_to_a_file_holds_no_carriage_return(joint_data, capsys):
    from gluondiag.data import load
    from gluondiag.features import OrderTrackingFeatures

    data = load(joint_data)
    features = OrderTrackingFeatures(data.meta["fs"], channels=data.channels).fit(data.X[:2])
    assert np.isfinite(features.joint_features(data.X[:2], progress=True)).all()
    assert _lines(capsys.readouterr().err)[-1].startswith("order tracking: 2/2 windows")
