"""Real recordings as users bring them (issue "Real recordings as users bring them"): the CWRU
drive-end records against the normal record and against their own background, the MFPT NICE
rig's records against their own background (it has no healthy record), and the false alarms
on healthy bearings the diagnosis did not tune on.

Run by hand (about a minute; the records in ``../shared/cwru`` and ``../shared/mfpt``):

    python benchmarks/bench_real_recordings.py [--cwru DIR] [--mfpt DIR] [--json out.json]

Every verdict comes from :func:`gluondiag.recording_diagnosis.diagnose_recording`, the function
``gluondiag diagnose --recording`` calls: 1 s windows of the drive-end channel (CWRU) or the
rig's channel (MFPT), the rig's bearings (CWRU: the other end's lines left out).

- CWRU against 97: each of the 36 fault records by a diagnoser fitted on 97's windows; the
  race records of the Done-when (inner race 12, outer race @6 of 0.007 and 0.021 in: 8) named
  (their strongest location the label's) and named alone (no second location); the ball
  records named (the ball among the locations); 97's windows, each judged by a diagnoser
  fitted on the other 19, and its halves, each by one fitted on the other.
- Baseline-free: the same records and the MFPT records from each 3 s record and from its first
  second; false alarms on healthy recordings: 97's windows one by one, its halves and the
  whole record, on the drive-end and the fan-end channels; the fan end's 6203 on each of the
  36 fault records (a healthy bearing that hears the drive end's defect; its races are
  unreadable there, its ball is read); healthy runs of the plant (``--plant-runs``, joint 6's
  motor at the rig's speeds, 3 s each, as ``bench_cwru_sim_to_real.py`` simulates them), each
  run and each of its windows.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from joblib import Parallel, delayed

from bench_cwru_sim_to_real import simulated_windows
from cwru_options import SHARED
from gluondiag.pipeline import BearingDiagnoser
from gluondiag.recording_diagnosis import diagnose_recording
from gluondiag.recordings import read_recording
from gluondiag.recordings.cwru import SHARED_RECORDS, rig_bearings

NORMAL = 97
WINDOW_S = 1.0


def counted(rows, fault, sizes=None) -> dict:
    """Of the rows of ``fault`` (and ``sizes`` [in]): how many are named and named alone."""
    chosen = [row for row in rows if row["fault"] == fault
              and (sizes is None or round(row["size_in"], 3) in sizes)]
    if fault == "ball":
        named = [row for row in chosen if "ball" in row["locations"]]
    else:
        named = [row for row in chosen if row["locations"][:1] == [fault]]
    alone = [row for row in named if row["locations"] == [fault]]
    return {"records": len(chosen), "named": len(named), "alone": len(alone)}


def cwru_rows(directory, healthy, channel="DE") -> list:
    rows = []
    for number in SHARED_RECORDS:
        if number == NORMAL or not (directory / f"{number}.mat").is_file():
            continue
        recording = read_recording(directory / f"{number}.mat")
        verdict = diagnose_recording(recording, channel=channel, healthy=healthy,
                                     window_s=WINDOW_S).verdict
        label = recording.label
        rows.append({"file": number, "fault": label.fault,
                     "size_in": label.diameter_m / 0.0254, "load_hp": label.load,
                     "locations": list(verdict.locations),
                     **{f"z {k}": v for k, v in verdict.z.items()},
                     **{f"after {k}": v for k, v in verdict.z_after.items()}})
    return rows


def healthy_alarms(normal, channel) -> dict:
    """97's windows and halves, fitted on the rest (healthy reference) or on nothing."""
    windows = normal.windows(WINDOW_S, channel)
    params = rig_bearings(channel)
    fs = normal.fs
    fitted = [BearingDiagnoser(fs=fs, **params).fit(np.delete(windows, k, axis=0))
              .predict(windows[k:k + 1])[0] for k in range(len(windows))]
    half = len(windows) // 2
    halves = (windows[:half], windows[half:2 * half])
    fitted_halves = [BearingDiagnoser(fs=fs, **params).fit(halves[1 - k]).verdict(halves[k])
                     .label for k in range(2)]
    free = BearingDiagnoser(fs=fs, **params).fit()
    return {"windows": len(windows),
            "fitted windows flagged": int(sum(v != "normal" for v in fitted)),
            "fitted halves": fitted_halves,
            "free windows flagged": int(sum(v != "normal" for v in free.predict(windows))),
            "free halves": [free.verdict(h).label for h in halves],
            "free whole": free.verdict(windows).label}


def show(title, rows):
    print(title)
    for row in rows:
        print(f"  {row['file']:<28} {row['fault']:<11} {row['size_in'] or 0:5.3f} "
              f"{row['load_hp']!s:>4}  " + " ".join(f"{k[2:7]} {row[k]:6.1f}" for k in row
                                                    if k.startswith("z "))
              + f"  -> {' + '.join(row['locations']) or 'normal'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cwru", type=Path, default=SHARED / "cwru")
    parser.add_argument("--mfpt", type=Path, default=SHARED / "mfpt")
    parser.add_argument("--plant-runs", type=int, default=24,
                        help="healthy plant runs judged against their own background")
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    started = time.perf_counter()
    normal = read_recording(args.cwru / f"{NORMAL}.mat")
    results = {}
    against_97 = cwru_rows(args.cwru, normal)
    free = cwru_rows(args.cwru, None)
    show("CWRU, fitted on 97:", against_97)
    show("CWRU, each record against its own background:", free)
    for name, rows in (("against 97", against_97), ("baseline-free", free)):
        results[f"cwru {name}"] = {
            "inner race": counted(rows, "inner race"),
            "outer race 0.007, 0.021 in": counted(rows, "outer race", (0.007, 0.021)),
            "outer race 0.014 in": counted(rows, "outer race", (0.014,)),
            "ball": counted(rows, "ball")}
        print(f"CWRU {name}: {results[f'cwru {name}']}")
    for channel in ("DE", "FE"):
        results[f"97 {channel}"] = healthy_alarms(normal, channel)
        print(f"97, channel {channel}: {results[f'97 {channel}']}")
    fan_end = [row for row in cwru_rows(args.cwru, None, "FE") if row["locations"]]
    results["fan end baseline-free flagged"] = [(r["file"], r["locations"]) for r in fan_end]
    fan_end_97 = [row for row in cwru_rows(args.cwru, normal, "FE") if row["locations"]]
    results["fan end against 97 flagged"] = [(r["file"], r["locations"]) for r in fan_end_97]
    print(f"the fan end's healthy 6203 on the 36 fault records, baseline-free: "
          f"{len(fan_end)} flagged {results['fan end baseline-free flagged']}; against 97: "
          f"{len(fan_end_97)} flagged {results['fan end against 97 flagged']}")
    mfpt_rows = []
    for path in sorted(args.mfpt.glob("*.mat")):
        recording = read_recording(path)
        for part, piece in (("3 s", recording), ("first 1 s", _first_second(recording))):
            verdict = diagnose_recording(piece, window_s=WINDOW_S).verdict
            mfpt_rows.append({"file": f"{path.stem} {part}", "fault": recording.label.fault,
                              "size_in": None, "load_hp": recording.label.load,
                              "locations": list(verdict.locations),
                              **{f"z {k}": v for k, v in verdict.z.items()}})
    show("MFPT, each record against its own background:", mfpt_rows)
    for part in ("3 s", "first 1 s"):
        rows = [row for row in mfpt_rows if row["file"].endswith(part)]
        results[f"mfpt {part}"] = {fault: counted(rows, fault)
                                   for fault in ("outer race", "inner race")}
        print(f"MFPT {part}: {results[f'mfpt {part}']}")
    if args.plant_runs:
        runs = Parallel(n_jobs=args.jobs)(delayed(simulated_windows)("normal", 0.0, 5000 + k)
                                          for k in range(args.plant_runs))
        free = BearingDiagnoser(fs=12_000.0).fit()
        records = [free.verdict(windows).label for windows in runs]
        windows = np.concatenate([free.predict(w) for w in runs])
        results["plant healthy"] = {
            "runs": len(runs), "runs flagged": int(sum(v != "normal" for v in records)),
            "windows": int(windows.size),
            "windows flagged": int(np.sum(windows != "normal"))}
        print(f"healthy plant runs (joint 6, 1720-1800 rpm, 3 s) against their own background: "
              f"{results['plant healthy']}")
    print(f"all in {time.perf_counter() - started:.0f} s")
    if args.json:
        import json

        args.json.write_text(json.dumps(results, indent=1, default=str) + "\n")


def _first_second(recording):
    n = int(round(recording.fs))
    return replace(recording, signals=recording.signals[:n],
                   shaft_angle=recording.shaft_angle[:n])


if __name__ == "__main__":
    main()
