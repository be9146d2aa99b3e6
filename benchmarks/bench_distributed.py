"""Dataset generation on local processes (joblib's loky) versus a Dask cluster, same workers.

    python benchmarks/bench_distributed.py [--preset sf] [--scale small] [--workers 2]
                                           [--sampling physical] [--motion 1] [--repeat 1]

Both backends get ``--workers`` single-threaded worker processes on this machine: loky through
``n_jobs``, Dask through a ``LocalCluster`` on 127.0.0.1 reached by ``scheduler=`` (the path a
remote cluster takes: TCP, serialised tasks and results). Each backend first makes a tiny
dataset (worker start-up and FMU unpacking, timed apart as "warm-up"), then generates the
dataset from scratch; the two datasets are checked to be the same bytes. Other processes compete
for the cores: the load average before each run is printed with it.
"""

import argparse
import filecmp
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from distributed import LocalCluster  # noqa: E402

from gluondiag.data import make_dataset  # noqa: E402


def timed(label: str, make, scratch: Path, args) -> tuple[float, Path]:
    """Warm up ``make`` on a tiny dataset, then time the real one; returns (seconds, path)."""
    start = time.perf_counter()
    make(out=scratch / f"warm_{label}", preset=args.preset, scale="tiny", progress=False)
    warm_up = time.perf_counter() - start
    best, out = float("inf"), None
    for repeat in range(args.repeat):
        out = scratch / f"{label}_{repeat}"
        load = os.getloadavg()[0]
        start = time.perf_counter()
        dataset = make(out=out, preset=args.preset, scale=args.scale, sampling=args.sampling,
                       motion=args.motion, progress=False)
        seconds = time.perf_counter() - start
        best = min(best, seconds)
        print(f"{label}: {len(dataset)} windows from {len(dataset.meta['runs'])} runs in "
              f"{seconds:.1f} s = {len(dataset) / seconds:.1f} windows/s (warm-up {warm_up:.1f} s;"
              f" load average before {load:.2f})")
    return best, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="sf")
    parser.add_argument("--scale", default="small")
    parser.add_argument("--sampling", default="physical")
    parser.add_argument("--motion", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="runs per backend; best is kept")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="bench_distributed_") as scratch:
        scratch = Path(scratch)
        local, local_path = timed(f"loky, {args.workers} workers",
                                  lambda **kw: make_dataset(n_jobs=args.workers, **kw),
                                  scratch, args)
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None,
                          worker_dashboard_address=None) as cluster:
            dask, dask_path = timed(
                f"dask LocalCluster, {args.workers} workers",
                lambda **kw: make_dataset(scheduler=cluster.scheduler_address, **kw),
                scratch, args)
        same = all(filecmp.cmp(local_path / name, dask_path / name, shallow=False)
                   for name in ("X.npy", "y.npy", "y_label.npy", "groups.npy"))
    print(f"dask / loky time: {dask / local:.2f}; same bytes: {same}")


if __name__ == "__main__":
    main()
