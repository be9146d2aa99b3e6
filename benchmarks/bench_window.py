"""Cost of one 10 s window through the per-joint diagnoser (features + verdict), beside older code.

    python benchmarks/bench_window.py --data gluondiag-demo/data/all_random \\
        [--baseline /path/to/old/checkout ...] [--windows 40] [--rounds 3]

Each checkout (this one, then every ``--baseline``: a source tree such as ``git worktree add
/tmp/v080 0dde8b4``) runs in a process of its own: it fits its default diagnoser
(``catalogue.make_diagnoser``) on the training runs of the stored dataset ``--data`` (the demo's
random programs; made as the demo makes it when the folder does not exist), then times
``predict`` of ``--windows`` held-out windows one at a time on one core (BLAS limited to one
thread, features in the process), and ``predict`` of all of them as one batch with 1 and with 2
feature workers (the better of two calls each). The checkouts take turns for ``--rounds``
rounds, each round a fresh process per checkout (the model fitted in the first and loaded after),
so that a machine whose speed drifts over minutes slows them all alike; the figures are the
medians over the rounds. Compare times within one run only, never across machines.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True,
                        help="stored dataset with joint angles (made like the demo's if absent)")
    parser.add_argument("--baseline", type=Path, action="append", default=[],
                        help="another checkout to time in the same run (repeatable)")
    parser.add_argument("--windows", type=int, default=40, help="held-out windows timed")
    parser.add_argument("--rounds", type=int, default=3, help="turns each checkout takes")
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--model", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        print(json.dumps(_timed(args.worker, args.data, args.windows, args.model)))
        return
    if not (args.data / "meta.json").exists():
        _make_data(args.data)
    checkouts = [ROOT, *args.baseline]
    rounds = {str(checkout): [] for checkout in checkouts}
    with tempfile.TemporaryDirectory() as models:
        for _ in range(args.rounds):
            for k, checkout in enumerate(checkouts):
                done = subprocess.run(
                    [sys.executable, __file__, "--worker", str(checkout.resolve()), "--data",
                     str(args.data), "--windows", str(args.windows), "--model",
                     str(Path(models) / f"{k}.joblib")], capture_output=True, text=True, check=True)
                rounds[str(checkout)].append(json.loads(done.stdout.splitlines()[-1]))
    for checkout, found in rounds.items():
        each = " ".join(f"{run['median_ms']:.1f}" for run in found)
        median = {key: float(np.median([run[key] for run in found]))
                  for key in ("median_ms", "p10_ms", "p90_ms", "batch_1_ms", "batch_2_ms")}
        print(f"{checkout} ({found[0]['version']}): one window {median['median_ms']:.1f} ms median "
              f"(p10 {median['p10_ms']:.1f}, p90 {median['p90_ms']:.1f}) of {found[0]['windows']}; "
              f"a batch {median['batch_1_ms']:.1f} ms per window with 1 worker, "
              f"{median['batch_2_ms']:.1f} with 2; fit {found[0]['fit_s']:.0f} s; "
              f"the rounds' medians {each} ms",
              flush=True)


def _make_data(path: Path) -> None:
    from gluondiag.data import make_dataset
    from gluondiag.data.programs import PAYLOAD_RANGE_KG, SPEED_OVERRIDE_RANGE
    from gluondiag.experiments import demo

    print(f"making {path} as the demo does (several minutes)", flush=True)
    make_dataset(demo.PRESET, out=path, motion="random", scale="small", seed=0,
                 sampling=demo.SAMPLING, stride=demo.TRAIN_STRIDE,
                 speed_override=SPEED_OVERRIDE_RANGE, payload_kg=PAYLOAD_RANGE_KG, n_jobs=-1,
                 **demo.DEMO_RUNS["small"])


def _timed(checkout: Path, data: Path, n_windows: int, model_file: Path) -> dict:
    """Fit the checkout's default diagnoser on ``data`` (or load it from ``model_file``, where
    an earlier round left it) and time its ``predict``."""
    sys.path.insert(0, str(checkout))
    import joblib
    import threadpoolctl

    import gluondiag
    from gluondiag import catalogue
    from gluondiag.data import load

    if not Path(gluondiag.__file__).resolve().is_relative_to(checkout):
        raise SystemExit(f"imported {gluondiag.__file__}, not the checkout {checkout}")
    dataset = load(data)
    train, test = dataset.train_test()
    fit_s = float("nan")
    if model_file.exists():
        model = joblib.load(model_file)
    else:
        model = catalogue.make_diagnoser(fs=dataset.meta["fs"], channels=dataset.channels)
        model.set_params(n_jobs=2)
        start = time.perf_counter()
        model.fit(np.asarray(train.X), train.y, defect_width=train.defect_width,
                  groups=train.groups, window_start=train.window_start, cycle_s=train.cycle_s)
        fit_s = time.perf_counter() - start
        joblib.dump(model, model_file)
    windows = np.asarray(test.X[np.linspace(0, len(test.X) - 1, n_windows).astype(int)])
    model.features_.set_params(n_jobs=None)
    times = []
    with threadpoolctl.threadpool_limits(1):
        model.predict(windows[:1])
        for window in windows:
            start = time.perf_counter()
            model.predict(window[None])
            times.append(1e3 * (time.perf_counter() - start))
        batch = {}
        for workers in (1, 2):
            model.features_.set_params(n_jobs=workers)
            batch[workers] = min(_seconds(model.predict, windows) for _ in range(2)) \
                * 1e3 / len(windows)  # the better of two: the first starts the workers
    commit = subprocess.run(["git", "-C", str(checkout), "describe", "--always", "--dirty"],
                            capture_output=True, text=True).stdout.strip()
    return {"version": commit or "not a git checkout", "windows": len(windows),
            "median_ms": float(np.median(times)), "p10_ms": float(np.percentile(times, 10)),
            "p90_ms": float(np.percentile(times, 90)), "batch_1_ms": batch[1],
            "batch_2_ms": batch[2], "fit_s": fit_s}


def _seconds(function, *args) -> float:
    start = time.perf_counter()
    function(*args)
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
