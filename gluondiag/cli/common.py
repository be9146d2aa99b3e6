"""What every ``gluondiag`` command shares: exit codes, the robot-program options, the fault
spec's help and JSON output."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from pathlib import Path

from ..labels import N_PLANT_FAULT_TYPES, PLANT_FAULT_TYPES

EXIT_OK, EXIT_ERROR = 0, 1

MOTION_HELP = ("the robot program: 1 or 2 (the paper's motions), random (a random program "
               "inside the limits), or FILE, a controller log: CSV of time, q[1..6] [rad]")
FAULT_HELP = ("faults per joint, e.g. 3=IF or 2=OFY,3=JF4 (types: "
              + ", ".join(fault.short for fault in PLANT_FAULT_TYPES)
              + f" or JF0-JF{N_PLANT_FAULT_TYPES - 1}; BF, a ball defect, is beyond the paper)")


class _Renamed(argparse.Action):
    """A flag's old spelling: stores its value where the new one does and says it is renamed."""

    def __init__(self, option_strings, dest, renamed_to: str, **kwargs):
        self.renamed_to = renamed_to
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"gluondiag: {option_string} is renamed {self.renamed_to} (the old spelling goes "
              "in 0.10)", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_renamed(parser: argparse.ArgumentParser, old: str, new: str, **kwargs) -> None:
    """Accept ``old`` for the flag ``new`` (same ``dest`` and type), hidden from ``--help``, with
    a line that says it is renamed."""
    parser.add_argument(old, action=_Renamed, renamed_to=new, help=argparse.SUPPRESS, **kwargs)


def add_version_option(parser: argparse.ArgumentParser) -> None:
    """``--allow-version-mismatch``: what ``persist.load(..., allow_version_mismatch=True)``
    says, on the command line."""
    parser.add_argument("--allow-version-mismatch", action="store_true",
                        help="load a model artifact saved by another release series of "
                             "gluondiag, scikit-learn or torch, as it is (a warning; no "
                             "migration)")


@contextlib.contextmanager
def in_flag_words():
    """An artifact's refusal in the command's words: the flag, not the Python argument."""
    from ..persist import ArtifactError

    try:
        yield
    except ArtifactError as error:
        raise ArtifactError(error.worded(
            {"allow_version_mismatch": "give --allow-version-mismatch"})) from None


def load_model(args: argparse.Namespace):
    """The artifact ``--model`` by :func:`gluondiag.persist.load`, with
    ``--allow-version-mismatch``."""
    from .. import persist

    with in_flag_words():
        return persist.load(args.model, allow_version_mismatch=args.allow_version_mismatch)


def seconds_as_samples(flag: str, seconds: float, rate: float, longest: float, what: str) -> int:
    """A duration flag [s] as whole samples at ``rate`` [Hz]. Windows and strides counted
    samples before 0.9.2: a value longer than ``longest`` [s] (``what``) is such a count, and is
    refused with its value in seconds, never read as seconds."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"{flag} must be a positive duration [s], got {seconds:g}")
    if seconds > longest:
        raise ValueError(f"{flag} takes seconds since 0.9.2 (it counted samples before): "
                         f"{seconds:g} s is longer than {what} ({longest:g} s); {seconds:g} "
                         f"samples at {rate:g} Hz are {flag} {seconds / rate:g}")
    samples = seconds * rate
    if abs(samples - round(samples)) > 1e-6 * samples:
        raise ValueError(f"{flag} {seconds:g} s is not a whole number of samples at {rate:g} Hz "
                         f"({samples:g})")
    return int(round(samples))


def add_program_options(parser: argparse.ArgumentParser, *, dataset: bool = False) -> None:
    """``--motion 1|2|FILE|random``, ``--speed-override`` and ``--payload`` (and, for one run,
    ``--program-seed``)."""
    parser.add_argument("--motion", default="1", metavar="1|2|random|FILE",
                        help=MOTION_HELP + (" (random: a new program per run)" if dataset
                                            else ""))
    if dataset:
        parser.add_argument("--speed-override", type=_range, metavar="LOW[,HIGH]",
                            help="each run's speed override, drawn from LOW-HIGH in (0, 1] "
                            "(e.g. 0.3,1: 30-100 %%; default: full speed)")
        parser.add_argument("--payload", type=_range, metavar="LOW[,HIGH]",
                            help="each run's payload at the tool centre [kg], drawn from "
                            "LOW-HIGH (e.g. 0,0.5: none to the rated load; default: none)")
    else:
        parser.add_argument("--speed-override", type=float, default=1.0, metavar="SHARE",
                            help="play the program at this share of its speed, in (0, 1] "
                            "(default 1)")
        parser.add_argument("--payload", type=float, default=0.0, metavar="KG",
                            help="payload at the tool centre [kg] (default 0)")
        parser.add_argument("--program-seed", type=int, default=0,
                            help="seed of --motion random (default 0)")


def dataset_motion(text: str):
    """``make_dataset``'s ``motion`` from ``--motion``: 1, 2, "random" or a path."""
    return int(text) if text in ("1", "2") else text


def run_program(args):
    """The ``Scenario.motion`` of a one-run command's ``--motion`` and ``--program-seed``."""
    from ..robot import random_program, read_program

    if args.motion in ("1", "2"):
        return int(args.motion)
    if args.motion == "random":
        return random_program(args.program_seed)
    return read_program(args.motion)


def program_name(args) -> str:
    """How a one-run command names its program in its output."""
    name = {"1": "motion 1", "2": "motion 2",
            "random": f"random program {getattr(args, 'program_seed', 0)}"}.get(
        args.motion, f"program {args.motion}")
    if getattr(args, "speed_override", 1.0) not in (None, 1.0):
        name += f" at {100 * args.speed_override:g} % speed"
    if getattr(args, "payload", 0.0):
        name += f" with {args.payload:g} kg"
    return name


def _range(text: str):
    """A value or a range ``LOW,HIGH`` (checked by gluondiag.data)."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number or a range LOW,HIGH: {text!r}") from None
    if len(values) not in (1, 2):
        raise argparse.ArgumentTypeError(f"need a number or LOW,HIGH, got {text!r}")
    return values[0] if len(values) == 1 else tuple(values)


def write_json(path, content: dict) -> None:
    """Write ``content`` as JSON (NaN as null), creating missing folders, and say so."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(finite(content), indent=2) + "\n")
    print(f"wrote {path}")


def finite(value):
    """``value`` with NaN and infinite floats as None, for strict JSON."""
    if isinstance(value, dict):
        return {key: finite(item) for key, item in value.items()}
    if isinstance(value, list):
        return [finite(item) for item in value]
    return None if isinstance(value, float) and not math.isfinite(value) else value
