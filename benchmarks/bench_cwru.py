"""Physics-only diagnosis of the real CWRU drive-end records by ``BearingDiagnoser`` (issue
"Real bearings"): nothing learned from a fault record.

Run by hand (seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru.py [--cwru ../shared/cwru] [--json out.json]

The drive-end channel in 1 s windows (about 30 shaft revolutions), diagnosed by
:func:`gluondiag.experiments.real_report.diagnose_records` (as ``gluondiag diagnose
--recording`` and ``gluondiag reproduce --real`` diagnose them): fitted on the normal record's
windows alone (97.mat, 0 hp: its only healthy record), one verdict per fault record from all
its windows; a record counts as named as ``names_label`` says (its strongest location for a
race, a rolling-element defect among its locations for a ball), exactly when nothing else is
named. False alarms on healthy data are measured without fitting on it: each normal window
judged by a diagnoser fitted on the other 19, and each half of the normal record by a
diagnoser fitted on the other half. Last, the fan-end bearing (a 6203-2RS, healthy in every
record) is diagnosed the same way on its own channel: what it flags are false alarms on a real
healthy bearing that hears the drive end's defect.
"""

from __future__ import annotations

import time

from cwru_options import cwru_parser, finish
from gluondiag.experiments.real_report import diagnose_records, named_counts


def main() -> None:
    parser = cwru_parser(__doc__)
    args = parser.parse_args()
    started = time.perf_counter()
    result = diagnose_records(args.cwru)
    rows = result["records"]
    for name, alarms in result["healthy"].items():
        print(f"{name}: windows flagged, each by a model fitted on the others: "
              f"{alarms['windows_flagged']} of {alarms['windows']}; its halves, each by a "
              f"model fitted on the other: {', '.join(alarms['half_records'])}")
    print("file      label        size in  load   outer z  inner z  ball z  verdict  [s]")
    for row in rows:
        print(f"{row['file']:<9} {row['fault']:<12} {row['size_in']:7.3f} {row['load']:>5}  "
              f"{row['z outer race']:7.1f}  {row['z inner race']:7.1f}  {row['z ball']:6.1f}  "
              f"{row['verdict']}  [{row['seconds']:.2f}]"
              + ("" if row["exact"] else "  <- named" if row["diagnosable"] else "  <- differs"))
    for line in named_counts(rows):
        print(line)
    fan_end = diagnose_records(args.cwru, channel="FE")
    flagged = [row for row in fan_end["records"] if row["verdict"] != "normal"]
    print(f"the fan-end bearing (6203-2RS, healthy in every record) on its own channel: "
          f"{len(flagged)} of {len(fan_end['records'])} records flagged ("
          + ", ".join(f"{row['file']} {row['verdict']}" for row in flagged) + ")")
    finish(args, {"records": rows, "healthy": result["healthy"],
                  "fan_end": fan_end["records"]}, started)


if __name__ == "__main__":
    main()
