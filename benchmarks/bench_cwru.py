"""Physics-only diagnosis of the real CWRU drive-end records by ``BearingDiagnoser`` (issue
"Real bearings"): nothing learned from a fault record.

Run by hand (seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru.py [--cwru ../shared/cwru] [--json out.json]

The drive-end channel in 1 s windows (about 30 shaft revolutions), diagnosed by
:func:`gluondiag.experiments.real_report.diagnose_records`: fitted on the normal record's
windows alone (97.mat, 0 hp: its only healthy record), one verdict per fault record from all
its windows; a record counts as named as ``names_label`` says (its strongest location for a
race, a rolling-element defect among its locations for a ball). False alarms on healthy data
are measured without fitting on it: each normal window judged by a diagnoser fitted on the
other 19, and each half of the normal record (10 windows, one verdict) by a diagnoser
fitted on the other half. ``gluondiag reproduce --real DIR`` writes the same as a report with
one order spectrum per record. Last, the fan-end bearing (a 6203-2RS, healthy in every record)
is diagnosed the same way on its own channel: what it flags are false alarms on a real
healthy bearing that hears the drive end's defect.
"""

from __future__ import annotations

import json
import time

from cwru_options import cwru_parser
from gluondiag.experiments.real_report import diagnose_records, named_counts


def main() -> None:
    parser = cwru_parser(__doc__)
    args = parser.parse_args()
    started = time.perf_counter()
    result = diagnose_records(args.cwru)
    model, alarms, rows = result["model"], result["healthy"], result["records"]
    print(f"fitted on the {model.n_healthy_} windows of {result['normal']}.mat; threshold "
          f"{model.threshold_:.2f} (false-alarm rate {model.false_alarm_rate} per window, "
          "shared among the three locations)")
    print(f"normal windows flagged, each by a model fitted on the others: "
          f"{alarms['windows_flagged']} of {alarms['windows']}; its halves, each by a model "
          f"fitted on the other: {', '.join(alarms['half_records'])}")
    print("file  label       size in  load  outer z  inner z  ball z  2xBSF z  verdict  "
          "[s per file]")
    for row in rows:
        print(f"{row['file']:<5} {row['fault']:<11} {row['size_in']:7.3f}  "
              f"{row['load_hp']:4d}  {row['z outer race']:7.1f}  {row['z inner race']:7.1f}  "
              f"{row['z ball']:6.1f}  {row['z 2bsf line']:7.1f}  {row['verdict']}  "
              f"[{row['seconds']:.2f}]" + ("" if row["diagnosable"] else "  <- differs"))
    print("named " + "; ".join(named_counts(rows)))
    alone = sum(row["verdict"] == "ball" for row in rows if row["fault"] == "ball")
    print(f"ball records whose verdict is the ball alone: {alone}")
    fan_end = diagnose_records(args.cwru, channel="FE")
    flagged = [row for row in fan_end["records"] if row["verdict"] != "normal"]
    print(f"the fan-end bearing (6203-2RS, healthy in every record) on its own channel: "
          f"{len(flagged)} of {len(fan_end['records'])} records flagged ("
          + ", ".join(f"{row['file']} {row['verdict']}" for row in flagged) + "); its normal "
          f"windows {fan_end['healthy']['windows_flagged']} of "
          f"{fan_end['healthy']['windows']}, halves {', '.join(fan_end['healthy']['half_records'])}")
    total = time.perf_counter() - started
    print(f"all in {total:.1f} s; one file read and diagnosed in "
          f"{max(row['seconds'] for row in rows):.2f} s at most")
    if args.json:
        args.json.write_text(json.dumps({"threshold": model.threshold_, "healthy": alarms,
                                         "records": rows, "fan_end": fan_end["records"],
                                         "seconds": total}, indent=1, default=str) + "\n")


if __name__ == "__main__":
    main()
