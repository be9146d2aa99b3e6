"""The ``gluondiag`` command line: one module per group of commands, each with ``register``."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from . import calibrate, dataset, experiments, health, models, monitor, plant
from .common import EXIT_ERROR, EXIT_OK

COMMAND_GROUPS = (plant, calibrate, dataset, models, monitor, health, experiments)

__all__ = ["COMMAND_GROUPS", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gluondiag",
        description="Bearing-fault diagnosis of the Gluon-6L3 six-axis robot.",
    )
    parser.add_argument("--version", action="version", version=f"gluondiag {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    for group in COMMAND_GROUPS:
        group.register(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_OK
    try:
        return args.run(args)
    except (ValueError, OSError, RuntimeError) as exc:
        print(f"gluondiag {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
