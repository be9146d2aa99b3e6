"""Peak memory of training the per-joint diagnoser against the number of training runs.

The features grow with the runs, the windows should not: the windows of a stored dataset are
read from its memory-mapped file a batch at a time. This fits ``catalogue.make_diagnoser`` (the
demo's and ``gluondiag train``'s model) on the first quarter, half and all of a dataset's
training runs, each fit in a fresh process measured by ``bench_memory.measure`` (the process
and its feature workers summed, and the largest process's maximum resident set)::

    gluondiag demo --out demo                       # or any stored stage-1 dataset with angles
    python benchmarks/bench_train_memory.py demo/data/all_random [--jobs 2] [--shares 4]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_memory import measure  # noqa: E402

FIT = """
import sys
import numpy as np
from gluondiag import catalogue
from gluondiag.data import load
train = load(sys.argv[1]).train_test()[0]
runs = np.unique(train.groups)[:int(sys.argv[2])]
part = train.subset(np.isin(train.groups, runs))
model = catalogue.make_diagnoser(fs=part.meta["fs"], channels=part.channels).set_params(
    n_jobs=int(sys.argv[3]))
model.fit(part.X, part.y, defect_width=part.defect_width, groups=part.groups,
          window_start=part.window_start, cycle_s=part.cycle_s)
print(len(runs), "runs,", len(part), "windows,", part.X.nbytes / 1e9, "GB of windows")
"""


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--shares", type=int, default=4,
                        help="fit on 1/shares, 2/shares, ... of the training runs (1x to 4x)")
    args = parser.parse_args(argv)
    from gluondiag.data import load

    train = load(args.dataset).train_test()[0]
    n_runs = np.unique(train.groups).size
    results = []
    for share in sorted({1, args.shares // 2, args.shares} - {0}):
        runs = max(1, n_runs * share // args.shares)
        result = measure([sys.executable, "-c", FIT, str(args.dataset), str(runs),
                          str(args.jobs)])
        windows = int(np.isin(train.groups, np.unique(train.groups)[:runs]).sum())
        result = {"runs": runs, "windows": windows,
                  "windows_gb": round(windows * train.X[0].nbytes / 1e9, 2),
                  **{key: result[key] for key in ("wall_s", "peak_tree_gb",
                                                  "largest_process_maxrss_gb", "returncode")}}
        results.append(result)
        print(json.dumps(result), flush=True)
    largest = [r["largest_process_maxrss_gb"] for r in results]
    tree = [r["peak_tree_gb"] for r in results]
    print(f"from {results[0]['runs']} to {results[-1]['runs']} runs: largest process "
          f"{min(largest):.2f}-{max(largest):.2f} GB, with workers {min(tree):.2f}-"
          f"{max(tree):.2f} GB ({max(tree) / min(tree) - 1:+.0%})")


if __name__ == "__main__":
    main()
