"""How many training runs the demo needs: its model fitted on subsets of a stored demo dataset's
training runs, each scored on all of its held-out runs (other programs), as the demo scores.

A subset is ``runs=N/positions=P,...[/first=K/rest=P,...][/last]``: N training runs of each
label (the first N, or the last N with ``last``), and of each run the windows at the positions
P (their index in the run: at a 5 s stride, positions 0 and 2 are the two windows of a 20 s
run that share no samples); with ``first=K``, only the first K of those runs keep
``positions``, the others keep ``rest``::

    gluondiag demo --out demo        # 0.9.1: 25 runs of four windows per label
    python benchmarks/bench_demo_sizes.py demo/data/all_random runs=25/positions=0,1,2,3 \
        runs=25/positions=0,2/first=13/rest=0 runs=15/positions=0,2 runs=15/positions=0,2/last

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


def subset(train, spec: str):
    """The training windows a ``runs=...`` spec (see the module docstring) picks."""
    fields = dict(field.partition("=")[::2] for field in spec.split("/"))
    runs_per_label = int(fields["runs"])
    positions = [int(p) for p in fields["positions"].split(",")]
    rest = [int(p) for p in fields.get("rest", fields["positions"]).split(",")]
    first = int(fields.get("first", runs_per_label))
    keep = np.zeros(len(train), dtype=bool)
    for label in np.unique(train.y_label):
        runs = list(dict.fromkeys(train.groups[train.y_label == label].tolist()))
        chosen = runs[-runs_per_label:] if "last" in fields else runs[:runs_per_label]
        for k, run in enumerate(chosen):
            keep |= (train.groups == run) & np.isin(train.position,
                                                    positions if k < first else rest)
    return train.subset(keep)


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
    parser.add_argument("subsets", nargs="+", metavar="runs=N/positions=P,...")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    dataset = load(args.data)
    train, test = dataset.train_test()
    test_X = np.asarray(test.X)
    for spec in args.subsets:
        print(json.dumps({"subset": spec, **measured(dataset, subset(train, spec), test_X, test,
                                                     args.jobs)}), flush=True)


if __name__ == "__main__":
    main()
