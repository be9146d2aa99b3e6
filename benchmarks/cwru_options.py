"""The options every CWRU benchmark takes (where the records are, a JSON file to write) and
its last words."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

SHARED = Path(__file__).resolve().parents[2] / "shared"
"""The shared data beside the repository (``../shared``): the CWRU and MFPT records."""
DEFAULT_CWRU = SHARED / "cwru"


def cwru_parser(doc: str) -> argparse.ArgumentParser:
    """A parser described by the first line of ``doc``, with ``--cwru DIR`` and ``--json F``."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--cwru", type=Path, default=DEFAULT_CWRU,
                        help=f"the CWRU records (default {DEFAULT_CWRU})")
    parser.add_argument("--json", type=Path, help="also write the results to this JSON file")
    return parser


def finish(args, results, started: float) -> None:
    """Say how long the benchmark took (since ``started``, a ``time.perf_counter``) and write
    ``results`` to ``--json`` if asked."""
    print(f"all in {time.perf_counter() - started:.1f} s")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1, default=str) + "\n")
