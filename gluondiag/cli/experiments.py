"""``gluondiag demo`` and ``gluondiag reproduce``: the quick story and the paper's experiments."""

from __future__ import annotations

import argparse

from ..experiments import DEMO_SCALES, PROTOCOLS, REPRODUCE_SCALES
from .common import EXIT_OK


def _demo(args) -> int:
    from ..experiments.demo import run_demo

    run_demo(args.output, scale=args.scale, seed=args.seed, n_jobs=args.jobs,
             progress=not args.quiet)
    return EXIT_OK


def _reproduce(args) -> int:
    from ..experiments.reproduce import reproduce

    if args.real is not None:
        from ..experiments.real_report import real_report

        print(f"wrote {real_report(args.real, args.output)}")
        return EXIT_OK

    reproduce(args.output, scale=args.scale, protocol=args.protocol, seed=args.seed,
              n_jobs=args.jobs, progress=not args.quiet, densenet_weights=args.densenet_weights,
              model_seeds=args.model_seeds)
    return EXIT_OK


def _add_common(parser: argparse.ArgumentParser, scales, default_out: str) -> None:
    parser.add_argument("--scale", choices=scales, default="small",
                        help="dataset sizes and training budget (default small)")
    parser.add_argument("-o", "--output", default=default_out,
                        help=f"output folder (default {default_out}); datasets in it are reused")
    parser.add_argument("--seed", type=int, default=0, help="seed of the data and the models")
    parser.add_argument("-j", "--jobs", type=int, default=-1,
                        help="parallel workers (default -1: all cores)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")


def register(commands) -> None:
    """Add the commands to the ``gluondiag`` subparsers."""
    demo = commands.add_parser(
        "demo", help="simulate a faulty robot, train the per-joint diagnoser, diagnose new runs",
        description="The whole story in minutes: check the FMU; draw a robot program the "
        "diagnoser will not see in training, simulate and plot a healthy and a faulty run of "
        "it; generate a stage-1 dataset of single- and multi-joint faults (all: Norm, SF1-SF6, "
        "MF1-MF6) in which every run plays a random program of its own at 30-100 % speed "
        "with a payload of up to 0.5 kg "
        "(10 s windows at 10 kHz with the joint angles; 25 training runs of one or two windows "
        "and 10 test runs of one per label); train the per-joint order-tracking diagnoser (1 % false alarms), score it on "
        "the held-out runs of other programs (accuracy beside the false-alarm rate), and "
        "diagnose two new runs of the new program, one minute each, an inner-race defect at "
        "joint 3 and a healthy robot, joint by joint. Writes model.zip and figures/*.png to "
        "the output folder.",
        epilog="example: gluondiag demo -o demo")
    _add_common(demo, DEMO_SCALES, "gluondiag-demo")
    demo.set_defaults(run=_demo)

    reproduce = commands.add_parser(
        "reproduce", help="regenerate the paper's experiments and write a report",
        description="Simulate the paper's datasets (sf, mf, jf-sf, jf-mf; motions 1 and 2), "
        "train and score LSTM, RNN, BPNN, SVM, NBC (stage 1) and DCNN, CNN, BPNN, SVM, NBC "
        "(stage 2) and the leakage probe (a sample memoriser) on run-grouped splits, and write "
        "report.md with the analogues of Fig. 10-12 and Tables 5, 8 and 9 beside the paper's "
        "numbers, plus motion transfer, noise and sampling-rate studies. With --protocol "
        "paper: the same tables under the paper's protocol (one run per label at fixed "
        "conditions, 99 %% overlapping windows split at random), DenseNet-121, the same "
        "models under our protocol, the paper's LSTM settings alone, and an ablation that "
        "changes one condition at a time. With --real DIR: the real-data report instead, "
        "every CWRU drive-end record in DIR diagnosed physics only (real_report.md, "
        "records.csv, one order spectrum per record).",
        epilog="example: gluondiag reproduce --scale small -o report   (19 min and 19 GB of "
        "disk on a 2-core AMD EPYC, measured; --protocol paper: 36 min; --scale paper is the "
        "paper's sizes, a GPU is advised); gluondiag reproduce --real ../shared/cwru -o real")
    _add_common(reproduce, REPRODUCE_SCALES, "gluondiag-report")
    reproduce.add_argument("--protocol", choices=PROTOCOLS, default=PROTOCOLS[0],
                           help="ours (default): splits by run at varied conditions; paper: "
                           "the paper's protocol, beside ours")
    reproduce.add_argument("--densenet-weights", metavar="FILE",
                           help="--protocol paper: a local state dict of torchvision's "
                           "ImageNet DenseNet-121, for Table 8's transfer row (needs "
                           "torchvision; nothing is downloaded)")
    reproduce.add_argument("--model-seeds", type=int, default=1, metavar="N",
                           help="fit each headline net (the LSTM of Table 5, the DCNN of Table "
                           "9) with N model seeds and report their spread (default 1; each "
                           "further seed is one more fit per dataset)")
    reproduce.add_argument("--real", metavar="DIR",
                           help="write the real-data report of the CWRU drive-end records in "
                           "DIR instead (physics only; the other options do not apply)")
    reproduce.set_defaults(run=_reproduce)
