"""Physics-only diagnosis of the real CWRU drive-end records by ``BearingDiagnoser`` (issue
"Real bearings"): nothing learned from a fault record.

Run by hand (seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru.py [--cwru ../shared/cwru] [--json out.json]

The drive-end channel in 1 s windows (about 30 shaft revolutions). The diagnoser is fitted on
the normal record's windows alone (97.mat, 0 hp: its only healthy record) and gives each fault
record one verdict from all its windows (:meth:`BearingDiagnoser.verdict`). A record counts as
named when its strongest location is its label's (inner and outer race) or when its verdict
shows a rolling-element defect (ball records; those of 0.021 in show inner-race lines too).
False alarms on healthy data are measured without fitting on it: each normal window judged by
a diagnoser fitted on the other 19 (leave one out), and each half of the normal record (10
windows, one verdict) by a diagnoser fitted on the other half.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from gluondiag.pipeline import BearingDiagnoser
from gluondiag.recordings import CWRU_RECORDS, read_recording

WINDOW_S = 1.0
NORMAL_RECORD = 97


def named(verdict, fault: str) -> bool:
    """Whether a verdict names a record's labelled fault (see the module docstring)."""
    if fault == "ball":
        return "ball" in verdict.locations
    if fault == "normal":
        return not verdict.locations
    return bool(verdict.locations) and verdict.locations[0] == fault


def healthy_false_alarms(windows: np.ndarray, fs: float) -> dict:
    """Leave-one-out window verdicts and cross-fitted half-record verdicts of healthy data."""
    flagged = []
    for i in range(len(windows)):
        model = BearingDiagnoser(fs=fs).fit(np.delete(windows, i, axis=0))
        flagged.append(model.predict(windows[i:i + 1])[0] != "normal")
    half = len(windows) // 2
    halves = [windows[:half], windows[half:2 * half]]
    records = [BearingDiagnoser(fs=fs).fit(halves[1 - k]).verdict(halves[k]).label
               for k in range(2)]
    return {"windows": len(windows), "windows_flagged": int(np.sum(flagged)),
            "half_records": records}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cwru", type=Path,
                        default=Path(__file__).resolve().parents[2] / "shared" / "cwru")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    started = time.perf_counter()
    normal = read_recording(args.cwru / f"{NORMAL_RECORD}.mat")
    healthy = normal.windows(WINDOW_S, "DE")
    model = BearingDiagnoser(fs=normal.fs).fit(healthy)
    alarms = healthy_false_alarms(healthy, normal.fs)
    print(f"fitted on the {model.n_healthy_} windows of {NORMAL_RECORD}.mat; threshold "
          f"{model.threshold_:.2f} (false-alarm rate {model.false_alarm_rate} per window, "
          "shared among the three locations)")
    print(f"normal windows flagged, each by a model fitted on the others: "
          f"{alarms['windows_flagged']} of {alarms['windows']}; its halves, each by a model "
          f"fitted on the other: {', '.join(alarms['half_records'])}")
    print("file  label       size in  load  outer z  inner z  ball z  2xBSF z  verdict  "
          "[s per file]")
    rows, counts = [], {}
    for number in sorted(CWRU_RECORDS):
        if number == NORMAL_RECORD:
            continue
        one = time.perf_counter()
        recording = read_recording(args.cwru / f"{number}.mat")
        verdict = model.verdict(recording.windows(WINDOW_S, "DE"))
        seconds = time.perf_counter() - one
        label = recording.label
        right = named(verdict, label["fault"])
        z = verdict.z
        print(f"{number:<5} {label['fault']:<11} {label['diameter_m'] / 0.0254:7.3f}  "
              f"{label['load_hp']:4d}  {z['outer race']:7.1f}  {z['inner race']:7.1f}  "
              f"{z['ball']:6.1f}  {z['2bsf line']:7.1f}  {verdict.label}  [{seconds:.2f}]"
              + ("" if right else "  <- differs"))
        size = f"{label['diameter_m'] / 0.0254:.3f}"
        counts.setdefault((label["fault"], size), []).append(right)
        rows.append({"file": number, **label, "verdict": verdict.label, "z": z,
                     "p": verdict.p, "named": right, "seconds": seconds})
    for fault in ("inner race", "outer race", "ball"):
        cells = {size: v for (f, size), v in counts.items() if f == fault}
        print(f"{fault} named: {sum(map(sum, cells.values()))} of "
              f"{sum(map(len, cells.values()))} ("
              + ", ".join(f"{size} in {sum(v)}/{len(v)}" for size, v in sorted(cells.items()))
              + ")")
    alone = sum(r["verdict"] == "ball" for r in rows if r["fault"] == "ball")
    print(f"ball records whose verdict is the ball alone: {alone}")
    total = time.perf_counter() - started
    print(f"all in {total:.1f} s; one file read and diagnosed in "
          f"{max(r['seconds'] for r in rows):.2f} s at most")
    if args.json:
        args.json.write_text(json.dumps({"threshold": model.threshold_, "healthy": alarms,
                                         "records": rows, "seconds": total}, indent=1) + "\n")


if __name__ == "__main__":
    main()
