"""Wall time and peak memory of a command, its worker processes included.

``/usr/bin/time -v`` reports the largest resident set of one process; a command whose joblib
workers compute features holds the sum of them. This runs the command, samples the resident
memory of it and all its descendants every ``--interval`` seconds, and prints the wall time,
the peak of the sum, the peak of the main process alone (and how much of it was file pages
mapped in: a memory-mapped dataset) and the largest single process's maximum resident set as
the kernel counts it (what ``/usr/bin/time`` gives)::

    python benchmarks/bench_memory.py -- gluondiag demo --out /tmp/demo
    python benchmarks/bench_memory.py --json out.json -- python examples/quickstart.py
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import psutil


def _resident(process: psutil.Process) -> tuple[int, int]:
    """(resident bytes, of which file-backed or shared) of one process; (0, 0) once gone."""
    try:
        memory = process.memory_info()
    except (psutil.NoSuchProcess, psutil.AccessDenied):
        return 0, 0
    return memory.rss, getattr(memory, "shared", 0)    # Linux: RssFile + RssShmem


def measure(command: list[str], interval: float = 0.2) -> dict:
    """Run ``command`` to its end and return its wall time and peak memory [bytes]."""
    start = time.perf_counter()
    child = subprocess.Popen(command)
    main = psutil.Process(child.pid)
    peak_tree = peak_main = peak_main_file = 0
    while True:
        finished, status, usage = os.wait4(child.pid, os.WNOHANG)
        if finished:
            break
        try:
            family = [main, *main.children(recursive=True)]
        except psutil.NoSuchProcess:
            family = []
        sizes = [_resident(process) for process in family]
        peak_tree = max(peak_tree, sum(rss for rss, _ in sizes))
        if sizes and sizes[0][0] > peak_main:
            peak_main, peak_main_file = sizes[0]
        time.sleep(interval)
    child.returncode = os.waitstatus_to_exitcode(status)
    largest = usage.ru_maxrss * 1024  # Linux: kB; the command or its largest descendant
    return {"command": command, "returncode": child.returncode,
            "wall_s": round(time.perf_counter() - start, 1),
            "peak_tree_gb": round(peak_tree / 1e9, 3), "peak_main_gb": round(peak_main / 1e9, 3),
            "main_file_pages_gb_at_peak": round(peak_main_file / 1e9, 3),
            "largest_process_maxrss_gb": round(largest / 1e9, 3)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--interval", type=float, default=0.2, help="sampling period [s]")
    parser.add_argument("--json", help="also write the result to this file")
    parser.add_argument("command", nargs=argparse.REMAINDER,
                        help="the command, after --")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the command to measure after --")
    result = measure(command, args.interval)
    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            handle.write(text + "\n")
    return result["returncode"]


if __name__ == "__main__":
    sys.exit(main())
