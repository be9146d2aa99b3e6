"""Dataset generation on a Dask cluster (a LocalCluster of two worker processes on 127.0.0.1):
the same bytes as a local run, a worker killed mid-run has its runs redone, clear errors."""

import collections
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import joblib
import pytest

from gluondiag.data import ClusterError, make_dataset
from gluondiag.data.cluster import dask_backend
from data_helpers import TINY_SF, assert_same_dataset

distributed = pytest.importorskip("distributed")
from distributed.diagnostics.plugin import SchedulerPlugin  # noqa: E402

# Eight runs of 5-9 s of signal (about a second of work each): long enough to kill a worker
# while it simulates one.
# 12 runs of 4 s: long enough that a worker is still busy when it is killed.
FOUR_LABELS = dict(preset="sf", scale="tiny", labels=["Norm", "SF1", "SF2", "SF3"],
                   window=40_000, stride=10_000, progress=False)


def local_cluster():
    return distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address=None,
                                    worker_dashboard_address=None)


@pytest.fixture(scope="module")
def cluster():
    with local_cluster() as cluster:
        yield cluster


@pytest.fixture(scope="module")
def sf_tiny(tmp_path_factory):
    return make_dataset(out=tmp_path_factory.mktemp("local") / "ds", n_jobs=1, **TINY_SF)


def test_scheduler_address_gives_the_local_bytes(tmp_path, cluster, sf_tiny):
    dataset = make_dataset(out=tmp_path / "dask", scheduler=cluster.scheduler_address, **TINY_SF)
    assert_same_dataset(tmp_path / "dask", sf_tiny.path)
    assert len(set(dataset.groups.tolist())) == len(dataset.meta["runs"]) == 21


def test_joblib_dask_backend_in_force_gives_the_local_bytes(tmp_path, cluster, sf_tiny):
    """make_dataset fixes no backend: a Client and `parallel_config(backend="dask")` put it on
    Dask."""
    with distributed.Client(cluster), joblib.parallel_config(backend="dask"):
        make_dataset(out=tmp_path / "dask", **TINY_SF)
    assert_same_dataset(tmp_path / "dask", sf_tiny.path)


def test_the_cli_runs_on_a_scheduler(tmp_path, cluster, sf_tiny):
    from gluondiag.cli import main

    assert main(["dataset", "--preset", "sf", "--scale", "tiny", "-o", str(tmp_path / "cli"),
                 "--scheduler", cluster.scheduler_address, "-q"]) == 0
    assert_same_dataset(tmp_path / "cli", sf_tiny.path)


class ProcessingCount(SchedulerPlugin):
    """How often the scheduler sent each task to a worker."""

    def __init__(self):
        self.starts = collections.Counter()

    def transition(self, key, start, finish, *args, **kwargs):
        if finish == "processing":
            self.starts[key] += 1


def test_a_worker_killed_mid_run_has_its_runs_redone(tmp_path):
    local = make_dataset(out=tmp_path / "local", n_jobs=2, **FOUR_LABELS)
    out, results = tmp_path / "dask", []
    with local_cluster() as cluster, distributed.Client(cluster) as client:
        count = ProcessingCount()
        cluster.scheduler.add_plugin(count)
        pids = client.run(os.getpid)
        generation = threading.Thread(target=lambda: results.append(make_dataset(
            out=out, scheduler=cluster.scheduler_address, **FOUR_LABELS)))
        generation.start()
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # a worker busy, and a run already stored
            busy = {worker: keys for worker, keys in client.processing().items() if keys}
            if busy and list(out.glob("runs/run_*.done")):
                break
            time.sleep(0.005)
        victim, lost = next(iter(busy.items()))
        os.kill(pids[victim], signal.SIGKILL)
        generation.join(timeout=180)
    assert results, "the generation did not finish after a worker was killed"
    n_done = len(list(out.glob("runs/run_*.done")))
    assert n_done == 0  # the work files are gone: the dataset is complete
    assert all(count.starts[key] >= 2 for key in lost), (lost, count.starts)
    assert_same_dataset(out, local.path)
    runs = results[0].meta["runs"]
    assert sorted(set(results[0].groups.tolist())) == [run["run"] for run in runs] == list(range(12))


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_an_unreachable_scheduler_fails_fast_with_a_clear_error(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    start = time.monotonic()
    with pytest.raises(ClusterError, match=f"cannot reach the Dask scheduler at '{address}' "
                                           "within 1 s"):
        with dask_backend(address, timeout_s=1.0):
            pass
    assert time.monotonic() - start < 5


def test_a_scheduler_without_workers_is_reported():
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as empty:
        with pytest.raises(ClusterError, match="has no worker after 1 s"):
            with dask_backend(empty.scheduler_address, timeout_s=1.0):
                pass


def test_missing_distributed_is_a_one_line_cli_error(tmp_path):
    """A fresh interpreter in which `import distributed` fails, as without the extra."""
    code = ("import sys; sys.modules['distributed'] = None; from gluondiag.cli import main; "
            f"sys.exit(main(['dataset', '--preset', 'sf', '--scale', 'tiny', '-q', '-o', "
            f"{str(tmp_path / 'ds')!r}, '--scheduler', 'tcp://127.0.0.1:8786']))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 1
    assert result.stderr.strip() == (
        "gluondiag dataset: error: running on a Dask scheduler needs dask.distributed: "
        "pip install 'gluondiag[distributed]'")
