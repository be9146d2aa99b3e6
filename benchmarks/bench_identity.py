"""Behaviour before and after a refactor, bit for bit: the arm's order-tracking features (with
the neighbour gate and the in-step coupling), a JointDiagnoser's thresholds, evidence, verdict
and predictions, and BearingDiagnoser's verdict and statistics on every shared CWRU record
(against 97 and against its own background) and MFPT record (its own background).

    python benchmarks/bench_identity.py --data DIR --out before.joblib     # on the old checkout
    python benchmarks/bench_identity.py --data DIR --out after.joblib      # on the new one
    python benchmarks/bench_identity.py --compare before.joblib after.joblib

``--data``: a stored dataset of windows with the joint angles (``gluondiag dataset --preset all
--motion random --sampling cycle``, e.g. the demo's ``data/all_random``); 160 of its training
windows fit the features and the diagnoser, 60 of its test windows are judged (about 2 min on
two cores). To run an old checkout, put it first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import time

import joblib
import numpy as np

from cwru_options import SHARED

N_TRAIN, N_FEATURES, N_TEST = 160, 40, 60


def measured(data_dir) -> dict:
    """Everything the comparison holds, computed by the gluondiag that is imported."""
    from gluondiag import catalogue
    from gluondiag.data import load
    from gluondiag.features import OrderTrackingFeatures
    from gluondiag.recording_diagnosis import diagnose_recording
    from gluondiag.recordings import read_recording

    data = load(data_dir)
    train, test = data.train_test()
    rows = np.sort(np.random.default_rng(0).choice(len(train.y), N_TRAIN, replace=False))
    X, Y = np.asarray(train.X[rows], dtype=np.float64), train.y[rows]
    features = OrderTrackingFeatures(fs=data.meta["fs"], channels=data.channels).fit(X, Y)
    found = {"gate": features.gate_boundary_, "heard": features.heard_level_,
             "features": features.transform(X[:N_FEATURES]),
             "names": list(features.get_feature_names_out())}
    model = catalogue.make_diagnoser(fs=data.meta["fs"], channels=data.channels)
    model.fit(X, Y, defect_width=train.defect_width[rows], groups=train.groups[rows],
              window_start=train.window_start[rows], cycle_s=train.cycle_s[rows])
    found |= {name: getattr(model, name) for name in (
        "thresholds_", "thresholds_beside_", "cycle_correlation_", "cycle_correlation_beside_")}
    judged = np.asarray(test.X[np.linspace(0, len(test.y) - 1, N_TEST).astype(int)],
                        dtype=np.float64)
    evidence = model.evidence(judged)
    found["evidence"] = {name: getattr(evidence, name) for name in (
        "score", "z", "observable", "type_log_proba", "width_m")}
    found["predict"], found["verdict"] = model.predict(judged), repr(model.verdict(evidence))
    healthy = read_recording(SHARED / "cwru" / "97.mat")
    records = {}
    for path in sorted((SHARED / "cwru").glob("*.mat")) + sorted((SHARED / "mfpt").glob("*.mat")):
        recording = read_recording(path)
        for reference in ((healthy,) if path.parent.name == "cwru" else ()) + (None,):
            verdict = diagnose_recording(recording, healthy=reference).verdict
            records[path.name, reference is None] = (
                verdict.locations, verdict.z, verdict.z_after, verdict.statistics,
                verdict.threshold, verdict.n_windows, verdict.spectrum)
    found["recordings"] = records
    return found


def differences(before, after, where="") -> list[str]:
    """Where two measurements differ (NaN equal to NaN)."""
    if isinstance(before, dict):
        if before.keys() != after.keys():
            return [f"{where}: keys {sorted(map(str, before))} != {sorted(map(str, after))}"]
        return [d for key in before for d in differences(before[key], after[key],
                                                          f"{where}/{key}")]
    if isinstance(before, (tuple, list)) and not all(isinstance(v, str) for v in before):
        if len(before) != len(after):
            return [f"{where}: {len(before)} items != {len(after)}"]
        return [d for k, (a, b) in enumerate(zip(before, after))
                for d in differences(a, b, f"{where}[{k}]")]
    if isinstance(before, (np.ndarray, float)) or before is None:
        same = (before is None and after is None) or (
            before is not None and after is not None
            and np.array_equal(np.asarray(before), np.asarray(after), equal_nan=True))
    else:
        same = before == after
    return [] if same else [f"{where}: {str(before)[:80]} != {str(after)[:80]}"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", help="dataset of windows with the joint angles")
    parser.add_argument("--out", help="file to write the measurements to")
    parser.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    args = parser.parse_args()
    if args.compare:
        found = differences(*(joblib.load(path) for path in args.compare))
        print("\n".join(found) if found else "identical: every value bit for bit")
        raise SystemExit(1 if found else 0)
    if not (args.data and args.out):
        parser.error("give --data and --out, or --compare BEFORE AFTER")
    start = time.perf_counter()
    joblib.dump(measured(args.data), args.out)
    print(f"wrote {args.out} ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
