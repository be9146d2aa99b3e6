"""Memory-mapped windows read without being mapped: the rows asked for, and no page left."""

import sys
import time

import numpy as np
import pytest

from gluondiag.data import store
from gluondiag.mapped import file_position, read_rows
from gluondiag.pipeline import JointDiagnoser
from gluondiag.validation import validate_windows

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="reads the mappings in /proc/self/smaps")


def resident_kb(path) -> int:
    """Resident size of this process's mappings of ``path`` [kB]."""
    total, ours = 0, False
    with open("/proc/self/smaps") as smaps:
        for line in smaps:
            fields = line.split()
            if "-" in fields[0] and len(fields) >= 5:   # a mapping's header line
                ours = len(fields) >= 6 and fields[-1] == str(path)
            elif ours and fields[0] == "Rss:":
                total += int(fields[1])
    return total


@pytest.fixture
def stored(tmp_path):
    windows = np.random.default_rng(0).normal(size=(40, 5000, 12)).astype(np.float32)
    np.save(tmp_path / "X.npy", windows)
    return windows, np.load(tmp_path / "X.npy", mmap_mode="r"), tmp_path / "X.npy"


@pytest.mark.parametrize("index", [slice(3, 17), slice(None), np.array([0, 1, 2, 9, 8, 20]),
                                   np.array([-1, 5, 5])])
def test_the_rows_asked_for_from_a_mapping_a_view_of_it_and_an_array(stored, index):
    windows, mapped, _ = stored
    for X, expected in ((mapped, windows), (mapped[4:30], windows[4:30]),
                        (np.asarray(mapped)[2:], windows[2:]), (windows, windows)):
        picked = read_rows(X, index)
        np.testing.assert_array_equal(picked, expected[index])
        assert not isinstance(picked, np.memmap)
        assert picked.flags.owndata or X is windows


def test_only_a_c_ordered_view_of_a_file_mapping_is_read_from_its_file(stored, tmp_path):
    windows, mapped, path = stored
    assert file_position(mapped) == (str(path), mapped.offset)
    assert file_position(mapped[2:]) == (str(path), mapped.offset + 2 * windows[0].nbytes)
    copy_on_write = np.load(path, mmap_mode="c")
    for other in (windows, mapped[::2], mapped[:, ::2], copy_on_write, [[1.0]]):
        assert file_position(other) is None


@linux_only
def test_reading_in_batches_leaves_no_page_of_the_file_mapped(stored):
    _, mapped, path = stored
    for start in range(0, len(mapped), 8):
        read_rows(mapped, slice(start, start + 8)).sum()
    validate_windows(JointDiagnoser(fs=1e4), mapped, reset=True)   # the finiteness pass too
    assert resident_kb(path) <= 64
    np.asarray(mapped).sum()                                       # what indexing would hold
    assert resident_kb(path) >= 0.9 * mapped.nbytes / 1024


def test_a_mapped_window_with_nan_is_refused_naming_it(tmp_path):
    windows = np.zeros((30, 100, 2), np.float32)
    windows[21, 50, 1] = np.nan
    np.save(tmp_path / "X.npy", windows)
    with pytest.raises(ValueError, match=r"NaN or infinity \(window 21\)"):
        validate_windows(JointDiagnoser(fs=1e4), np.load(tmp_path / "X.npy", mmap_mode="r"),
                         reset=True)


def test_the_windows_file_takes_runs_at_their_place_and_refuses_what_does_not_fit(tmp_path):
    (tmp_path / store.RUNS).mkdir()
    work = store.open_work(tmp_path, (5, 4, 3))
    run = np.arange(24, dtype=np.float32).reshape(2, 4, 3)
    work.write(3, run)
    work.write(0, run[:1] + 100)
    stored = np.load(work.path)
    np.testing.assert_array_equal(stored[3:], run)
    np.testing.assert_array_equal(stored[0], run[0] + 100)
    assert not stored[1:3].any()
    for start, windows in ((4, run), (-1, run[:1]), (0, np.zeros((1, 4, 2), np.float32))):
        with pytest.raises(ValueError, match="do not fit"):
            work.write(start, windows)
    assert store.open_work(tmp_path, (5, 4, 3)).offset == work.offset   # reused: runs kept
    np.testing.assert_array_equal(np.load(work.path)[3:], run)


def test_a_read_only_map_found_finite_is_read_again_once_its_file_changes(tmp_path):
    windows = np.zeros((30, 100, 2), np.float32)
    np.save(tmp_path / "X.npy", windows)
    estimator = JointDiagnoser(fs=1e4)
    validate_windows(estimator, np.load(tmp_path / "X.npy", mmap_mode="r"), reset=True)
    time.sleep(0.05)   # past the file system's clock tick
    mapped = np.load(tmp_path / "X.npy", mmap_mode="r")
    with open(tmp_path / "X.npy", "rb+") as handle:   # window 7 becomes NaN
        handle.seek(file_position(mapped)[1] + 7 * windows[0].nbytes)
        handle.write(np.full(3, np.nan, np.float32).tobytes())
    with pytest.raises(ValueError, match=r"\(window 7\)"):
        validate_windows(estimator, np.load(tmp_path / "X.npy", mmap_mode="r"), reset=True)
