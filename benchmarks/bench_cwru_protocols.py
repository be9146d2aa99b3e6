"""Supervised location of defects in the real CWRU drive-end records under protocols that
cannot leak, beside the usual random split of windows and the sample memoriser (issue "Real
bearings").

Run by hand (seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru_protocols.py [--cwru ../shared/cwru] [--json out.json]

Detection stays physics only: a ``BearingDiagnoser`` fitted on the first half of the normal
record (97.mat, the only one; its second half is a test record in every protocol) says
whether a record (or a window) shows a defect. Where it does, a multinomial logistic
regression (classes weighted by their windows) on the four physics statistics of each window
of 1 s (BPFO and BPFI lines, the ball's pairs, the 2 x BSF line, standardised on that half)
names the location, learned from the training records' windows: the fault class of the
largest mean probability over the record's windows.

- ``held-out size``: leave one fault size out (0.007, 0.014, 0.021 in): the test bearings'
  defects, at all four loads, were never seen;
- ``held-out load``: leave one load out (0-3 hp): the test records' defects were seen at the
  other loads (one physical defect per fault and size), so the split still shares them;
- beside each held-out score, the same over the records whose spectra show their label's
  location (the physics-only verdict of ``bench_cwru.py``, fitted on the whole normal record,
  names it): Smith and Randall's (2015) reading of this set record by record;
- ``random windows``: windows of 1 s every 0.5 s of every record, split at random 50/50, the
  usual protocol of published classifiers on this set (the logistic regression alone, four
  classes, on the statistics standardised on the whole normal record); the sample memoriser
  (``gluondiag.leakage.SampleMemoriser``, which learns nothing about faults) beside it.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from cwru_options import cwru_parser, finish
from gluondiag.experiments.real_report import diagnose_records
from gluondiag.leakage import SampleMemoriser
from gluondiag.pipeline import BearingDiagnoser
from gluondiag.recordings import read_recording, rig_bearings
from gluondiag.recordings.cwru import SHARED_RECORDS as CWRU_RECORDS

WINDOW_S = 1.0
NORMAL_RECORD = 97


def load(cwru: Path) -> dict:
    """Record number -> (label, windows (n, 12000, 2), windows every half window)."""
    records = {}
    for number in sorted(CWRU_RECORDS):
        recording = read_recording(cwru / f"{number}.mat")
        step = int(WINDOW_S * recording.fs)
        whole = recording.windows(WINDOW_S, "DE")
        halves = recording.windows(WINDOW_S / 2, "DE")
        overlapping = np.stack([np.concatenate([halves[k], halves[k + 1]]) for k in
                                range(len(halves) - 1)])
        overlapping[:, :, 1] -= overlapping[:, :1, 1]
        assert overlapping.shape[1] == step
        records[number] = (recording.label, whole, overlapping)
    return records


def classifier():
    """Classes weighted by their windows (they differ by record counts)."""
    return make_pipeline(StandardScaler(), LogisticRegression(C=1.0, max_iter=2000,
                                                              class_weight="balanced"))


def held_out(records: dict, test_numbers, fs: float) -> dict:
    """Train on the records not in ``test_numbers``, judge the test records and the normal
    record's second half: normal where the physics-only diagnoser fitted on its first half
    shows no defect, else the fault class of the largest mean probability."""
    normal = records[NORMAL_RECORD][1]
    half = len(normal) // 2
    physics = BearingDiagnoser(fs=fs, **rig_bearings()).fit(normal[:half])
    train = [(windows, label.fault) for n, (label, windows, _) in records.items()
             if n != NORMAL_RECORD and n not in test_numbers]
    tests = [("97 (second half)", normal[half:], "normal")] + [
        (str(n), records[n][1], records[n][0]["fault"]) for n in test_numbers]
    model = classifier().fit(np.concatenate([physics.standardised(w)[0] for w, _ in train]),
                             np.concatenate([[c] * len(w) for w, c in train]))
    rows, window_right = [], []
    for name, windows, truth in tests:
        probability = model.predict_proba(physics.standardised(windows)[0])
        found = physics.predict(windows) != "normal"
        window_right.extend(np.where(found, model.classes_[np.argmax(probability, axis=1)],
                                     "normal") == truth)
        verdict = (model.classes_[np.argmax(probability.mean(axis=0))]
                   if physics.verdict(windows).locations else "normal")
        rows.append({"record": name, "truth": truth, "verdict": str(verdict),
                     "p": float(probability.mean(axis=0).max())})
    return {"records": rows, "record_accuracy": float(np.mean([r["truth"] == r["verdict"]
                                                               for r in rows])),
            "window_accuracy": float(np.mean(window_right))}


def random_windows(records: dict, fs: float, seed: int = 0) -> dict:
    """The usual protocol: overlapping windows of every record split at random, and the sample
    memoriser on the same split."""
    windows = np.concatenate([overlapping for _, _, overlapping in records.values()])
    truth = np.concatenate([[label.fault] * len(overlapping)
                            for label, _, overlapping in records.values()])
    test = np.random.default_rng(seed).permutation(len(windows)) < len(windows) // 2
    physics = BearingDiagnoser(fs=fs, **rig_bearings()).fit(records[NORMAL_RECORD][1])
    features = physics.standardised(windows)[0]
    model = classifier().fit(features[~test], truth[~test])
    memoriser = SampleMemoriser().fit(windows[~test, :, :1].astype(np.float32), truth[~test])
    return {"windows": int(len(windows)),
            "accuracy": float(np.mean(model.predict(features[test]) == truth[test])),
            "memoriser_accuracy": float(np.mean(
                memoriser.predict(windows[test, :, :1].astype(np.float32)) == truth[test]))}


def report(name: str, folds: dict, showing_another: set) -> None:
    """The protocol's record and window scores, the records missed, and the records right
    among those whose spectra show their label's location (``showing_another`` left out)."""
    rows = [row for fold in folds.values() for row in fold["records"]]
    right = [r["truth"] == r["verdict"] for r in rows]
    missed = [f"{r['record']} ({r['truth']} -> {r['verdict']})" for r in rows
              if r["truth"] != r["verdict"]]
    windows = np.mean([fold["window_accuracy"] for fold in folds.values()])
    shown = [ok for r, ok in zip(rows, right) if r["record"] not in showing_another]
    print(f"{name}: records {sum(right)} of {len(rows)} right ({np.mean(right):.3f}), windows "
          f"{windows:.3f} (mean over folds); missed: {', '.join(missed) or 'none'}; on the "
          f"records whose spectra show their label's location: {sum(shown)} of {len(shown)} "
          f"({np.mean(shown):.3f})")


def main() -> None:
    parser = cwru_parser(__doc__)
    args = parser.parse_args()
    started = time.perf_counter()
    records = load(args.cwru)
    fs = read_recording(args.cwru / f"{NORMAL_RECORD}.mat").fs
    faults = {n: label for n, (label, _, _) in records.items() if n != NORMAL_RECORD}
    # the records whose physics-only verdict (fitted on the whole normal record) names another
    # location than their label's: what a physics reading cannot call right
    physics = diagnose_records(args.cwru)["records"]
    showing_another = {row["file"].removesuffix(".mat") for row in physics
                       if not row["diagnosable"]}
    print("records whose spectra show another location than their label's: "
          + ", ".join(sorted(showing_another)))
    results = {}
    for protocol, key in (("held-out size", "diameter_m"), ("held-out load", "load")):
        folds = {}
        for value in sorted({getattr(label, key) for label in faults.values()}):
            test = [n for n, label in faults.items() if getattr(label, key) == value]
            folds[str(value)] = held_out(records, test, fs)
        results[protocol] = folds
        report(protocol, folds, showing_another)
    results["random windows"] = random_windows(records, fs)
    split = results["random windows"]
    print(f"random windows ({split['windows']} windows of 1 s every 0.5 s, half in test): "
          f"accuracy {split['accuracy']:.3f}; the sample memoriser "
          f"{split['memoriser_accuracy']:.3f}")
    finish(args, results, started)


if __name__ == "__main__":
    main()
