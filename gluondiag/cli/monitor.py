"""``gluondiag monitor``: diagnose a co-simulated robot live, joint by joint."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..bearing import DEFAULT_DEFECT_WIDTH_M
from .common import (EXIT_OK, FAULT_HELP, add_program_options, add_version_option,
                     in_flag_words, program_name, run_program)

DEFAULT_FS_HZ = 10_000.0
COLUMN = 7  # width of one joint's state: the longest name, "IF+OF", plus a margin


def _header(n_joints: int) -> str:
    joints = "".join(f"{f'J{j}':<{COLUMN}}" for j in range(1, n_joints + 1))
    return f"{'time [s]':>9}  {joints}{'truth':<16}{'windows':>8}{'predict [ms]':>13}"


def _line(update) -> str:
    from .. import labels

    states = "".join(
        f"{name + ('*' if code != true else ''):<{COLUMN}}"
        for name, code, true in zip(update.names, update.states, update.truth))
    windows = "1" if update.verdict is None else str(int(update.verdict.n_windows.max()))
    return (f"{update.time:>9.2f}  {states}{labels.format_fault_spec(update.truth):<16}"
            f"{windows:>8}{update.latency_ms:>13.1f}")


def _monitor(args) -> int:
    from ..labels import parse_fault_spec
    from ..monitor import model_input, monitor
    from ..plant import Scenario
    from ..labels import N_JOINTS

    if (args.store is None) != (args.robot is None):
        raise ValueError("--store and --robot go together")
    expected = model_input(args.model)
    if args.fault_at is not None and not parse_fault_spec(args.fault).any():
        raise ValueError("--fault-at needs a faulty joint in --fault (e.g. --fault 3=IF)")
    scenario = Scenario(motion=run_program(args), speed_override=args.speed_override,
                        payload_kg=args.payload,
                        duration=args.duration, faults=args.fault,
                        defect_width=args.width, fault_onset=args.fault_at or 0.0,
                        noise_std=args.noise, seed=args.seed,
                        fs=args.fs or expected.fs or DEFAULT_FS_HZ)
    writer = None if args.store is None else _StoreWriter(args, expected)
    with in_flag_words():
        updates = monitor(args.model if writer is None else writer.model, scenario,
                          hop=args.hop, realtime=args.realtime)
    if args.fault_at is not None and args.fault_at >= scenario.total_duration():
        print(f"gluondiag monitor: warning: --fault-at {args.fault_at:g} s is at or past the end "
              f"of the run ({scenario.total_duration():g} s): no fault will appear",
              file=sys.stderr)
    onset = f" from {args.fault_at:g} s" if args.fault_at else ""
    print(f"monitoring {program_name(args)} for {scenario.total_duration():g} s, faults "
          f"{args.fault}{onset}: {expected.n_steps}-sample windows at {scenario.fs:g} Hz "
          f"every {args.hop:g} s (* = differs from the truth)")
    print(_header(N_JOINTS), flush=True)
    latencies, step_ms, slow = [], 0.0, False
    for last in updates:
        print(_line(last), flush=True)
        if writer is not None:
            writer.write(last)
        latencies.append(last.latency_ms)
        step_ms += last.step_ms
        if last.latency_ms > 1e3 * args.hop and not slow:
            slow = True
            print(f"gluondiag monitor: warning: a diagnosis took {last.latency_ms:.0f} ms, longer "
                  f"than the hop ({1e3 * args.hop:g} ms): at real time it cannot keep up "
                  f"(choose a longer --hop)", file=sys.stderr)
    simulated = scenario.total_duration()
    print(f"simulated {simulated:g} s in {last.wall_s:.2f} s of wall time "
          f"({simulated / last.wall_s:.1f}x real time; the plant alone "
          f"{simulated / (step_ms / 1e3):.1f}x); predict latency median "
          f"{np.median(latencies):.1f} ms, max {max(latencies):.1f} ms")
    if writer is not None:
        writer.close()
        print(f"stored {writer.stored} verdicts of robot {args.robot} in {args.store}, "
              f"from {writer.start_hours:.2f} operating hours")
    return EXIT_OK


class _StoreWriter:
    """Writes each update whose window does not overlap the last one stored (the onset rule
    counts independent verdicts) to the health store, at the robot's operating hours."""

    def __init__(self, args, expected):
        from .. import persist
        from ..health.store import HealthStore

        self.store = HealthStore(args.store)
        self.robot = args.robot
        self.start_hours = self.store.last_hours(args.robot) if args.hours is None else args.hours
        self.model = persist.load(args.model)
        self.false_alarm_rate = float(getattr(self.model, "false_alarm_rate", np.nan))
        self.window_s = expected.n_steps / (args.fs or expected.fs or DEFAULT_FS_HZ)
        self.last_time, self.stored = -np.inf, 0

    def write(self, update) -> None:
        from ..health.spectra import joint_order_spectra
        from ..health.verdicts import update_verdicts

        if update.time < self.last_time + self.window_s - 1e-9:
            return
        hours = self.start_hours + update.time / 3600.0
        self.store.add(update_verdicts(update, self.robot, hours, self.false_alarm_rate))
        tracker = getattr(self.model, "features_", None)
        if hasattr(tracker, "angles_"):  # an order-tracking diagnoser: its spectra too
            self.store.set_spectra(self.robot, hours, joint_order_spectra(update.window, tracker))
        self.last_time, self.stored = update.time, self.stored + 1

    def close(self) -> None:
        self.store.close()


def register(commands) -> None:
    """Add ``monitor`` to the ``gluondiag`` subparsers."""
    parser = commands.add_parser(
        "monitor", help="co-simulate the robot and diagnose each joint live with a model",
        description="Co-simulate the FMU step by step (fmpy), buffer the accelerometers (and\n"
        "the joint angles, for a model that reads them) into windows of the length and rate\n"
        "the model was trained on, and every --hop of simulated time print each joint's\n"
        "diagnosed state (Norm, IF, OFZ, OFY, IF+OF, OF+OF, n/o: not observable), the faults\n"
        "actually present, the windows whose evidence the verdict combines (the per-joint\n"
        "diagnoser joins consecutive cycles) and the latency of the diagnosis.\n"
        "--fault-at switches the faults on mid-run.",
        epilog="examples:\n"
        "  gluondiag monitor --model model.zip --fault 3=IF --fault-at 2 --duration 6\n"
        "  gluondiag monitor --model model.zip --motion 2 --fault 2=OFY,3=IF --realtime\n"
        "  gluondiag monitor --model model.zip --motion random --program-seed 3 --fault 5=IF",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--model", required=True,
                        help="artifact of a fitted per-joint diagnoser (gluondiag.persist.save)")
    add_version_option(parser)
    add_program_options(parser)
    parser.add_argument("--fault", default="Norm", help=FAULT_HELP + "; default Norm")
    parser.add_argument("--fault-at", type=float, default=None, metavar="SECONDS",
                        help="simulated time at which the faults appear (default: from the start)")
    parser.add_argument("--width", type=float, default=DEFAULT_DEFECT_WIDTH_M,
                        help=f"defect width [m] (default {DEFAULT_DEFECT_WIDTH_M})")
    parser.add_argument("--duration", type=float, default=10.0,
                        help="simulated time [s] (default 10, one cycle)")
    parser.add_argument("--hop", type=float, default=0.25,
                        help="simulated time between diagnoses [s] (default 0.25)")
    parser.add_argument("--realtime", action="store_true",
                        help="pace the run at real time (default: as fast as it simulates)")
    parser.add_argument("--fs", type=float, default=None,
                        help="output rate [Hz] (default: the model's rate, else 10000)")
    parser.add_argument("--noise", type=float, default=0.02,
                        help="accelerometer noise rms [m/s²] (default 0.02)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--store", default=None,
                        help="health store (SQLite file or SQLAlchemy URL) to write the verdicts "
                        "to, one per window that does not overlap the last (needs --robot); "
                        "read them with `gluondiag history`")
    parser.add_argument("--robot", default=None, help="the robot's name in the store")
    parser.add_argument("--hours", type=float, default=None,
                        help="the robot's operating hours at the start of the run (default: "
                        "those of its latest stored verdict)")
    parser.set_defaults(run=_monitor)
