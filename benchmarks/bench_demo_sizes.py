"""How many training runs the demo needs: its model fitted on subsets of a stored demo dataset's
training runs, each scored on all of its held-out runs (other programs), as the demo scores.

A subset is ``RUNS:POSITIONS``: the first RUNS training runs of each label, and of each run the
windows at POSITIONS (their index in the run; at a 5 s stride, positions 0 and 2 are the two
windows of a 20 s run that share no samples)::

    gluondiag demo --out demo        # a dataset of 25 runs of four windows per label (0.9.1)
    python benchmarks/bench_demo_sizes.py demo/data/all_random 25:0,1,2,3 25:0,2 15:0,2 10:0,2

One JSON line per subset: its windows, the fit and judging times, and the held-out scores
(``gluondiag.experiments.demo``'s: exact match, per-joint accuracy, false alarms, type).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from gluondiag import catalogue
from gluondiag.data import load
from gluondiag.experiments.demo import _scores


def subset(train, runs_per_label: int, positions: tuple[int, ...]):
    """The first ``runs_per_label`` runs of each label, their windows at ``positions``."""
    first_runs = []
    for label in np.unique(train.y_label):
        runs = train.groups[train.y_label == label]
        first_runs += list(dict.fromkeys(runs.tolist()))[:runs_per_label]
    return train.subset(np.isin(train.groups, first_runs) & np.isin(train.position, positions))


def measured(dataset, part, test_X, test, n_jobs: int) -> dict:
    start = time.perf_counter()
    model = catalogue.make_diagnoser(fs=dataset.meta["fs"], channels=dataset.channels)
    model.set_params(n_jobs=n_jobs, verbose=0)
    model.fit(np.asarray(part.X), part.y, defect_width=part.defect_width, groups=part.groups,
              window_start=part.window_start, cycle_s=part.cycle_s)
    fit_s = time.perf_counter() - start
    start = time.perf_counter()
    verdicts = model.window_verdicts(test_X)
    scores = _scores(np.stack([v.codes for v in verdicts]),
                     np.stack([v.width_m for v in verdicts]), test)
    return {"windows": len(part), "fit_s": round(fit_s, 1),
            "judge_s": round(time.perf_counter() - start, 1),
            **{name: None if value is None else round(value, 4)
               for name, value in scores.items()}}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data", help="a stored demo dataset (DEMO/data/all_random)")
    parser.add_argument("subsets", nargs="+", metavar="RUNS:POSITIONS")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    dataset = load(args.data)
    train, test = dataset.train_test()
    test_X = np.asarray(test.X)
    for spec in args.subsets:
        runs, positions = spec.split(":")
        chosen = tuple(int(p) for p in positions.split(","))
        part = subset(train, int(runs), chosen)
        print(json.dumps({"runs_per_label": int(runs), "positions": chosen,
                          **measured(dataset, part, test_X, test, args.jobs)}), flush=True)


if __name__ == "__main__":
    main()
