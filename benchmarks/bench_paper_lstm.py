"""Does the paper-settings LSTM learn the paper's fixed-condition task? (issue 12)

Run by hand (datasets are kept in --out; ``svm lstm-envelope`` took 8.8 min on a 2-core AMD
EPYC, 2026-12-18; ``lstm-raw`` reads 1000 recurrent steps, ten times as many):

    python benchmarks/bench_paper_lstm.py --out bench-paper-lstm --models svm lstm-envelope

The task: preset ``sf`` (Norm, SF1-SF6), motion 1, the paper's protocol at paper scale (one
130 s run per label at 100 Hz, width 0.5 mm, inner-race faults, noise 0.02 m/s², windows of
1000 points at stride 10), of which 100 training and 20 test windows per label are drawn:

- ``random``: at random from the whole run (test windows overlap training windows);
- ``block``: training windows start in the first 80 s, test windows 10 s after the last
  training window ends (no shared samples);
- ``new runs``: test windows of a second paper-protocol dataset (small scale: one 22 s run
  per label) with another seed.

Models: ``svm`` (WPT + SVM), ``lstm-raw`` (the paper's LSTM, 500 units, Adam lr 0.01,
20 epochs, batches of 50, on per-channel standardised raw windows, as the paper fed it) and
``lstm-envelope`` (the same LSTM behind the catalogue's envelope front end: the 10-45 Hz band's
envelope decimated to 100 steps, with the paper budget's warm-up and best of two
initialisations, ``catalogue.PAPER_BUDGET_ADDITIONS``; ``lstm-envelope-alone`` without them).
``--init torch`` uses PyTorch's initialisation instead of Keras's. Accuracies, false-alarm
rates (healthy test windows called faulty), epochs and fit times are printed and added to
``--out/results.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
from sklearn.pipeline import Pipeline

from gluondiag.data import make_dataset
from gluondiag import catalogue
from gluondiag.experiments.evaluation import false_alarm_rate
from gluondiag.features import SequenceScaler
from gluondiag.nets import LSTMClassifier
from gluondiag.nets.classifiers import LSTM_PAPER_SETTINGS

N_TRAIN, N_TEST = 100, 20
BLOCK_END_S, GAP_S = 80.0, 10.0


def splits(dataset, new_runs, rng) -> dict:
    """(train indices, test indices, test dataset) of each split, per label balanced."""
    fs, window, stride = dataset.meta["fs"], dataset.meta["window"], dataset.meta["stride"]
    start_s = dataset.position * stride / fs
    last_train = int(BLOCK_END_S * fs / stride)
    first_test = last_train + int((window + GAP_S * fs) / stride)
    out = {}
    for name in ("random", "block", "new runs"):
        train, test = [], []
        for label in dataset.labels:
            mine = np.flatnonzero(dataset.y_label == label)
            if name == "block":
                pool_train = mine[start_s[mine] < BLOCK_END_S]
                pool_test = mine[dataset.position[mine] >= first_test]
            else:
                pool_train = pool_test = mine
            chosen = rng.choice(pool_train, N_TRAIN, replace=False)
            train.append(chosen)
            rest = np.setdiff1d(pool_test, chosen)
            if name != "new runs":
                test.append(rng.choice(rest, N_TEST, replace=False))
        test_set = dataset
        if name == "new runs":
            test_set = new_runs
            test = [rng.choice(np.flatnonzero(new_runs.y_label == label), N_TEST, replace=False)
                    for label in dataset.labels]
        out[name] = (np.concatenate(train), np.concatenate(test), test_set)
    return out


def model(name: str, init: str, seed: int):
    settings = {**LSTM_PAPER_SETTINGS, "random_state": seed, "module__init": init,
                "verbose": 1}
    if name == "svm":
        return catalogue.make_model(1, "SVM", fs=100.0, seed=seed)
    if name == "lstm-raw":
        return Pipeline([("scale", SequenceScaler()), ("lstm", LSTMClassifier(**settings))])
    if name in ("lstm-envelope", "lstm-envelope-alone"):
        net = catalogue.make_model(1, "LSTM", fs=100.0, n_steps=1000, budget="paper", seed=seed)
        net.set_params(**{f"lstm__{key}": value for key, value in settings.items()})
        return net.set_params(**catalogue.PAPER_SETTINGS_ALONE) if name.endswith("alone") else net
    raise ValueError(f"unknown model {name!r}")


def epochs(estimator) -> int | None:
    """Epochs the kept network trained for (None for a model without a net)."""
    net = estimator.steps[-1][1] if hasattr(estimator, "steps") else estimator
    history = getattr(net, "history_", None)
    return None if history is None else len(history)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("bench-paper-lstm"))
    parser.add_argument("--models", nargs="+", default=["svm", "lstm-raw", "lstm-envelope"])
    parser.add_argument("--init", choices=("keras", "torch"), default="keras")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    common = dict(sampling="paper", protocol="paper", n_jobs=args.jobs, angles=False)
    dataset = make_dataset("sf", out=args.out / "sf_m1_paper", scale="paper", seed=args.seed,
                           **common)
    new_runs = make_dataset("sf", out=args.out / "sf_m1_paper_new", scale="small",
                            seed=args.seed + 1000, **common)
    rng = np.random.default_rng(args.seed)
    results = {}
    for split, (train, test, test_set) in splits(dataset, new_runs, rng).items():
        X_train, y_train = np.asarray(dataset.X[train]), dataset.y_label[train]
        X_test, y_test = np.asarray(test_set.X[test]), test_set.y_label[test]
        for name in args.models:
            estimator = model(name, args.init, args.seed)
            start = time.perf_counter()
            estimator.fit(X_train, y_train)
            fit_s = time.perf_counter() - start
            predicted = estimator.predict(X_test)
            scores = {"test": float(np.mean(predicted == y_test)),
                      "false_alarms": false_alarm_rate(y_test, predicted),
                      "train": float(estimator.score(X_train, y_train)), "fit_s": fit_s,
                      "epochs": epochs(estimator)}
            results[f"{name} {split}"] = scores
            print(f"{name:>19} {split:>8}: test {scores['test']:.3f}, false alarms "
                  f"{scores['false_alarms']:.3f}, train {scores['train']:.3f}, fit {fit_s:.0f} s"
                  f", epochs {scores['epochs']}", flush=True)
    stored = args.out / "results.json"  # a run of other models adds to the stored results
    earlier = json.loads(stored.read_text()) if stored.exists() else {}
    stored.write_text(json.dumps(earlier | results, indent=2))


if __name__ == "__main__":
    main()
