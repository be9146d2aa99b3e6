"""Fault injection on dataset generation: `gluondiag dataset` killed (SIGKILL) at seeded random
points resumes to the bytes of an uninterrupted run and never reads as complete while partial;
a read-only directory and a full disk give a one-line error and leave a resumable directory."""

import ctypes
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gluondiag.data import DatasetError, load, make_dataset, store
from data_helpers import TINY_SF, assert_same_dataset

N_KILLS = 12
N_RUNS = 21  # of the tiny sf dataset
SEED = 20261213
COMMAND = [sys.executable, "-m", "gluondiag.cli", "dataset", "--preset", "sf", "--scale", "tiny",
           "-j", "1", "-q", "-o"]
ONE_LINE_ERROR = r"gluondiag dataset: error: cannot write the dataset in {out}: {reason}( \(.*\))?; " \
                 r"free space or choose another directory \(a rerun resumes the runs already " \
                 r"stored\)\n"


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return make_dataset(out=tmp_path_factory.mktemp("reference") / "ds", n_jobs=1, **TINY_SF)


def stored_runs(out: Path) -> int:
    return len(list(out.glob("runs/run_*.done")))


def assert_complete_or_refused(out: Path, reference) -> None:
    """A directory with meta.json is the whole dataset; any other reads as unfinished."""
    if (out / "meta.json").exists():
        assert_same_dataset(out, reference.path)
        assert len(load(out)) == len(reference)
    elif out.exists():
        with pytest.raises(DatasetError, match="unfinished generation|not a gluondiag dataset"):
            load(out)


def kill_point(rng, out: Path):
    """A seeded random moment to kill at: a time after the start, after some more stored runs,
    or once the dataset files are being written."""
    kind, start = rng.choice(["time", "runs", "finishing"]), time.time()
    if kind == "time":
        delay = rng.uniform(0.0, 2.5)
        return kind, lambda: time.time() - start >= delay
    if kind == "runs":
        target = stored_runs(out) + rng.integers(1, N_RUNS + 1)
        return kind, lambda: stored_runs(out) >= min(target, N_RUNS)
    labels = out / "y.npy"  # the first file finish() writes
    return kind, lambda: labels.exists() and labels.stat().st_mtime >= start


def kill_and_resume(tmp_path: Path, reference, n_kills: int, seed: int, time_limit_s: float):
    """Kill generators until ``n_kills`` kills; returns (kind of point, runs stored) of each."""
    rng = np.random.default_rng(seed)
    kills, round_ = [], 0
    out = tmp_path / "round0"
    deadline = time.monotonic() + time_limit_s
    while len(kills) < n_kills:
        assert time.monotonic() < deadline, f"only {len(kills)} kills in the time allowed"
        kind, due = kill_point(rng, out)
        child = subprocess.Popen(COMMAND + [str(out)], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.PIPE)
        while child.poll() is None and not due():
            time.sleep(0.001)
        if child.poll() is None:
            kills.append((str(kind), stored_runs(out)))
            child.kill()
        child.wait()
        assert child.returncode in (0, -9), child.stderr.read().decode()
        child.stderr.close()
        assert_complete_or_refused(out, reference)
        if (out / "meta.json").exists():  # finished before the kill: start a new round
            round_ += 1
            out = tmp_path / f"round{round_}"
    subprocess.run(COMMAND + [str(out)], check=True, capture_output=True, timeout=120)
    assert_same_dataset(out, reference.path)
    assert sorted(os.listdir(out)) == sorted(os.listdir(reference.path))
    print(f"{n_kills} kills (point, runs stored): {kills}; {round_ + 1} datasets made")
    return kills


def test_generation_killed_at_random_points_resumes_to_the_same_bytes(tmp_path, reference):
    kills = kill_and_resume(tmp_path, reference, N_KILLS, SEED, time_limit_s=150)
    assert {kind for kind, _ in kills} == {"time", "runs", "finishing"}


@pytest.mark.slow
def test_many_kills(tmp_path, reference):
    kill_and_resume(tmp_path, reference, 200, 7, time_limit_s=3600)


def cannot_override_permissions() -> bool:
    """Root ignores directory modes (CAP_DAC_OVERRIDE); the children below drop that power."""
    return os.geteuid() == 0


def drop_override():  # runs in the child between fork and exec
    PR_CAPBSET_DROP, CAP_DAC_OVERRIDE = 24, 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0)


def run_generator(out: Path, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(COMMAND + [str(out)], capture_output=True, text=True, timeout=120,
                          **kwargs)


def test_a_read_only_directory_gives_a_one_line_error(tmp_path):
    parent = tmp_path / "read-only"
    parent.mkdir()
    parent.chmod(0o555)
    preexec = drop_override if cannot_override_permissions() else None
    try:
        probe = subprocess.run(["touch", str(parent / "probe")], preexec_fn=preexec,
                               capture_output=True)
        if probe.returncode == 0:
            pytest.skip("this process cannot give up root's permission override")
        result = run_generator(parent / "ds", preexec_fn=preexec)
    finally:
        parent.chmod(0o755)
    assert result.returncode == 1
    assert re.fullmatch(ONE_LINE_ERROR.format(out=re.escape(str(parent / "ds")),
                                              reason="Permission denied"), result.stderr)


def limit_file_size():  # runs in the child: files may not grow past 1 MiB (RLIMIT_FSIZE)
    import resource

    resource.setrlimit(resource.RLIMIT_FSIZE, (2**20, 2**20))


def test_a_file_size_limit_gives_a_one_line_error_and_the_rerun_completes(tmp_path, reference):
    """The kernel refuses to grow a file past RLIMIT_FSIZE (EFBIG) as a full disk would; the
    5 MB windows file is allocated before any run is simulated."""
    out = tmp_path / "ds"
    result = run_generator(out, preexec_fn=limit_file_size)
    assert result.returncode == 1
    assert re.fullmatch(ONE_LINE_ERROR.format(out=re.escape(str(out)), reason="File too large"),
                        result.stderr)
    with pytest.raises(DatasetError, match="unfinished generation"):
        load(out)
    make_dataset(out=out, n_jobs=1, **TINY_SF)
    assert_same_dataset(out, reference.path)


@pytest.fixture
def tiny_tmpfs(tmp_path):
    """A 1 MiB tmpfs (needs the right to mount, e.g. root), unmounted afterwards."""
    mount_point = tmp_path / "tmpfs"
    mount_point.mkdir()
    if shutil.which("mount") is None or subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount_point)],
            capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here")
    yield mount_point
    subprocess.run(["umount", str(mount_point)], check=True)


def test_a_full_disk_gives_a_one_line_error_with_the_sizes_before_writing_windows(tiny_tmpfs,
                                                                                 reference):
    out = tiny_tmpfs / "ds"
    result = run_generator(out)
    assert result.returncode == 1
    assert re.fullmatch(ONE_LINE_ERROR.format(out=re.escape(str(out)),
                                              reason="No space left on device"), result.stderr)
    need = f"{np.asarray(reference.X).nbytes / 1e6:.1f} MB"
    assert f"(its windows need {need}, 1.0 MB are free)" in result.stderr
    assert not (out / "runs" / "X.npy").exists()
    with pytest.raises(DatasetError, match="unfinished generation"):
        load(out)


def test_a_failed_allocation_leaves_no_windows_file_taking_the_space(tiny_tmpfs, monkeypatch):
    """Past the free-space check (told here that there is room), the file system refuses the
    allocation itself: the new windows file goes, and the space with it."""
    free = shutil.disk_usage(tiny_tmpfs).free
    room = shutil.disk_usage(tiny_tmpfs)._replace(free=2**40)
    monkeypatch.setattr(store.shutil, "disk_usage", lambda path: room)
    with pytest.raises(DatasetError, match="No space left on device"):
        make_dataset(out=tiny_tmpfs / "ds", n_jobs=1, **TINY_SF)
    monkeypatch.undo()
    assert not (tiny_tmpfs / "ds" / "runs" / "X.npy").exists()
    assert shutil.disk_usage(tiny_tmpfs).free >= free - 2**16  # the directories' few blocks
