"""The peer to beat: an off-the-shelf time-series classifier on the same held-out runs.

aeon's MiniRocket (multivariate; Dempster et al. 2021) with one ridge classifier per joint, on
the windows of a gluondiag dataset split by run exactly as ``Dataset.train_test`` splits it.
MiniRocket cannot take 100 000-step windows in useful time, so it gets the field's standard
front end, as a user of an off-the-shelf classifier would give it: each accelerometer's
squared envelope in the resonance band (1.5-4.5 kHz band-pass, Hilbert magnitude squared),
averaged down to 1 kHz, beside the joint angles at 1 kHz.

aeon pins NumPy below what gluondiag uses, so this script needs only NumPy, SciPy,
scikit-learn and aeon, in a virtual environment of its own, and reads the dataset's files:

    python -m venv peer && peer/bin/pip install aeon
    peer/bin/python benchmarks/bench_peer.py bench-diagnosis/all_m1_cycle

Prints per-joint accuracy, exact match, false alarms on healthy joints, detection rate, fault
type right on the detected faults, and the fit and predict times; ``--json`` writes them.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy import signal

BAND_HZ = (1500.0, 4500.0)  # gluondiag.bearing.RESONANCE_BAND_HZ
DECIMATION = 10
BATCH = 16


def load(path: Path):
    """Windows (memory-mapped), fault codes, run ids, splits and sampling rate of a dataset."""
    meta = json.loads((path / "meta.json").read_text())
    X = np.load(path / "X.npy", mmap_mode="r")
    y, groups = np.load(path / "y.npy"), np.load(path / "groups.npy")
    split = {run["run"]: run["split"] for run in meta["runs"]}
    is_train = np.array([split[g] == "train" for g in groups])
    return X, y, groups, is_train, meta


def front_end(X, channels, fs: float) -> np.ndarray:
    """(n, C, T / DECIMATION) float32: squared envelopes of the accelerometers, then angles."""
    sos = signal.butter(4, BAND_HZ, btype="bandpass", fs=fs, output="sos")
    acc = [i for i, c in enumerate(channels) if c.startswith("acc[")]
    angles = [i for i, c in enumerate(channels) if c.startswith("q[")]
    steps = X.shape[1] // DECIMATION
    out = np.empty((len(X), len(acc) + len(angles), steps), dtype=np.float32)
    for start in range(0, len(X), BATCH):
        batch = np.asarray(X[start:start + BATCH], dtype=np.float64)
        envelope = np.abs(signal.hilbert(signal.sosfiltfilt(sos, batch[:, :, acc], axis=1),
                                         axis=1)) ** 2
        pooled = envelope[:, :steps * DECIMATION].reshape(len(batch), steps, DECIMATION,
                                                          len(acc)).mean(axis=2)
        out[start:start + BATCH, :len(acc)] = pooled.transpose(0, 2, 1)
        out[start:start + BATCH, len(acc):] = batch[:, ::DECIMATION][:, :steps, angles] \
            .transpose(0, 2, 1)
    return out


def main() -> None:
    from aeon.transformations.collection.convolution_based import MiniRocket
    from sklearn.linear_model import RidgeClassifierCV
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--test", type=Path, help="another dataset to test on (default: the "
                        "first one's test runs)")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    X, y, groups, is_train, meta = load(args.dataset)
    start = time.perf_counter()
    features = front_end(X[np.flatnonzero(is_train)], meta["channels"], meta["fs"])
    front_s = time.perf_counter() - start
    start = time.perf_counter()
    rocket = MiniRocket(random_state=args.seed)
    train_features = rocket.fit_transform(features)
    heads = [make_pipeline(StandardScaler(), RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)))
             .fit(train_features, y[is_train, j]) for j in range(y.shape[1])]
    fit_s = time.perf_counter() - start

    if args.test is not None:
        X, y, groups, is_train, meta = load(args.test)
    test = np.flatnonzero(~is_train)
    start = time.perf_counter()
    test_features = rocket.transform(front_end(X[test], meta["channels"], meta["fs"]))
    predicted = np.column_stack([head.predict(test_features) for head in heads])
    predict_s = time.perf_counter() - start
    truth = y[test]
    healthy = truth == 0
    found = ~healthy & (predicted != 0)
    results = {
        "train_windows": int(is_train.sum()), "test_windows": int(test.size),
        "test_runs": int(np.unique(groups[test]).size),
        "joint": float(np.mean(predicted == truth)),
        "exact_match": float(np.mean(np.all(predicted == truth, axis=1))),
        "false_alarm_rate": float(np.mean(predicted[healthy] != 0)),
        "detection_rate": float(np.mean(predicted[~healthy] != 0)),
        "type_right": float(np.mean(predicted[found] == truth[found])) if found.any()
        else float("nan"),
        "front_end_s": front_s, "fit_s": fit_s, "predict_s_per_window": predict_s / test.size,
    }
    print(json.dumps(results, indent=1))
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
