"""``gluondiag history`` and ``gluondiag serve``: a fleet's stored verdicts and each joint's
trend, as text or as a page."""

from __future__ import annotations

import argparse
import math

from .common import EXIT_OK


def _interval(low: float, high: float) -> str:
    return f"{low:.0f}–{high:.0f}" if math.isfinite(low) and math.isfinite(high) else "–"


def _trend_row(joint: int, columns, options) -> str:
    """One joint's line of the table, from its verdict columns."""
    from ..health.verdicts import column_trend

    count, last = len(columns["hours"]), columns["state"][-1]
    try:
        trend = column_trend(columns, **options)
    except ValueError as exc:  # nothing observed, or no false-alarm rate recorded
        return f"J{joint:<3}{count:>9}  {last:<7}{'':>44}{'unknown':<8}({exc})"
    onset = f"{trend.onset_hours:.1f}" if math.isfinite(trend.onset_hours) else "–"
    width = f"{1e3 * trend.width_m:.2f}" if math.isfinite(trend.width_m) else "–"
    significant = math.isfinite(trend.life_interval_hours[1])
    rate = (f"{100 * trend.rate_per_hour:.2f}" if significant else
            "n.s." if math.isfinite(trend.rate_per_hour) else "–")
    life = f"{trend.life_hours:.0f}" if significant else "–"
    return (f"J{joint:<3}{count:>9}  {last:<7}{onset:>10}{width:>8}{rate:>9}"
            f"{life:>7} {_interval(*trend.life_interval_hours):<11}{trend.alarm:<6}")


def _history(args) -> int:
    from ..health.store import HealthStore
    from ..health.verdicts import attribute_to_neighbours, joint_columns
    from ..labels import N_JOINTS

    options = {"failure_width_m": args.failure_width, "coverage": args.coverage,
               "false_onsets_per_year": args.false_onsets_per_year,
               "plan_hours": args.plan_hours, "act_hours": args.act_hours}
    with HealthStore(args.store, create=False) as store:
        robots = [args.robot] if args.robot else store.robots()
        if not robots:
            print(f"{args.store}: no verdicts stored yet")
            return EXIT_OK
        for robot in robots:
            columns = attribute_to_neighbours(store.columns(robot))
            joints = [args.joint] if args.joint else range(1, N_JOINTS + 1)
            shown = {joint: joint_columns(columns, joint) for joint in joints}
            count, hours = sum(own["hours"].size for own in shown.values()), columns["hours"]
            print(f"robot {robot}: {count} verdicts to "
                  f"{float(hours[-1]) if hours.size else 0.0:.1f} operating hours; life to "
                  f"{1e3 * args.failure_width:g} mm, {100 * args.coverage:g} % interval")
            print(f"{'joint':<4}{'verdicts':>9}  {'state':<7}{'onset [h]':>10}{'w [mm]':>8}"
                  f"{'%/h':>9}{'life':>7} {'[h]':<11}{'alarm':<6}")
            for joint, own in shown.items():
                if own["hours"].size:
                    print(_trend_row(joint, own, options))
            if args.joint and args.verdicts:
                _print_verdicts(store.history(robot, args.joint))
    return EXIT_OK


def _print_verdicts(history) -> None:
    print(f"{'hours':>10}  {'state':<7}{'p faulty':>9}{'w [mm]':>8}  {'interval':<12}"
          f"{'recorded (UTC)':<26}")
    for verdict in history:
        width = (f"{verdict.width_mm:.2f}", f"{verdict.width_low_mm:.2f}–"
                 f"{verdict.width_high_mm:.2f}") if math.isfinite(verdict.width_mm) else ("–", "")
        p = f"{verdict.p_faulty:.3f}" if math.isfinite(verdict.p_faulty) else "–"
        print(f"{verdict.hours:>10.2f}  {verdict.state:<7}{p:>9}{width[0]:>8}  {width[1]:<12}"
              f"{verdict.recorded:<26}")


def _positive(text: str) -> float:
    value = float(text)
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def _add_store(parser, role: str) -> None:
    parser.add_argument("--store", required=True,
                        help=f"the health store {role}: a SQLite file or a SQLAlchemy URL")


def _fraction(text: str) -> float:
    value = float(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must be between 0 and 1, got {text}")
    return value


def _serve(args) -> int:
    from ..health.store import HealthStore
    from ..health.web import create_app

    HealthStore(args.store, create=False).close()  # a store that cannot be read: one line now
    print(f"the fleet of {args.store} at http://{args.host}:{args.port}/ (Ctrl-C stops)",
          flush=True)
    create_app(args.store, args.failure_width).run(host=args.host, port=args.port)
    return EXIT_OK


def _fleet(args) -> int:
    from .. import persist
    from ..health import HealthStore, draw_fleet, simulate_fleet

    plans = draw_fleet(args.robots, args.days, failing=args.failing,
                       every_hours=args.every_hours, seed=args.seed)
    model = persist.load(args.model)
    failing = [plan for plan in plans if plan.joint is not None]
    print(f"{len(plans)} robots for {args.days:g} days, a window every {args.every_hours:g} h; "
          f"{len(failing)} with a growing spall: " + (", ".join(
              f"{plan.robot} J{plan.joint} {plan.fault} from {plan.start_hours:.0f} h"
              for plan in failing) or "none"), flush=True)
    with HealthStore(args.store) as store:
        windows = simulate_fleet(model, plans, store, seed=args.seed, n_jobs=args.jobs,
                                 scheduler=args.scheduler, progress=not args.quiet)
    print(f"stored {windows} windows' verdicts in {args.store}: gluondiag history --store "
          f"{args.store}")
    return EXIT_OK


def _register_fleet(commands) -> None:
    fleet = commands.add_parser(
        "fleet", help="simulate a fleet of robots whose spalls start and grow, into a store",
        description="Simulate --robots robots playing random programs of their own for --days\n"
        "days; a share --failing of them has an inner- or outer-race spall at one joint that\n"
        "starts at a random time and grows with the load cycles it sees. One window every\n"
        "--every-hours operating hours is simulated, judged by --model and its verdicts\n"
        "stored, as `monitor --store` stores them.",
        epilog="example:\n  gluondiag fleet --model joint.zip --robots 20 --days 30 "
        "--store fleet.db\n  gluondiag serve --store fleet.db",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    fleet.add_argument("--model", required=True, help="artifact of a per-joint diagnoser")
    _add_store(fleet, "to write")
    fleet.add_argument("--robots", type=int, default=20, help="robots (default 20)")
    fleet.add_argument("--days", type=_positive, default=30.0, help="days of operation (30)")
    fleet.add_argument("--failing", type=float, default=0.3,
                       help="share of robots with a growing spall (default 0.3)")
    fleet.add_argument("--every-hours", type=_positive, default=4.0,
                       help="operating hours between sampled windows (default 4)")
    fleet.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    fleet.add_argument("-j", "--jobs", type=int, default=None, help="parallel simulations")
    fleet.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run the simulations on this Dask scheduler's workers")
    fleet.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    fleet.set_defaults(run=_fleet)


def _register_serve(commands) -> None:
    from ..health.trend import DEFAULT_FAILURE_WIDTH_M

    server = commands.add_parser(
        "serve", help="a local web page of the fleet's joints, their trends and alarms",
        description="Serve the fleet page of a health store: each robot's joints with their\n"
        "state, alarm level and remaining life, and a joint's width trend; the page reads the\n"
        "store again every 5 s (?refresh=SECONDS), so it follows a monitor writing to it.\n"
        "Flask's own server: for a local page, not for the open network.",
        epilog="example:\n  gluondiag serve --store health.db --port 8050",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_store(server, "to serve")
    server.add_argument("--host", default="127.0.0.1", help="address (default 127.0.0.1)")
    server.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    server.add_argument("--failure-width", type=_positive, default=DEFAULT_FAILURE_WIDTH_M,
                        help=f"defect width [m] the remaining life runs to (default "
                        f"{DEFAULT_FAILURE_WIDTH_M})")
    server.set_defaults(run=_serve)


def register(commands) -> None:
    """Add ``history``, ``serve`` and ``fleet`` to the ``gluondiag`` subparsers."""
    from ..health.trend import DEFAULT_FAILURE_WIDTH_M

    _register_fleet(commands)
    _register_serve(commands)



    parser = commands.add_parser(
        "history", help="the stored verdicts of a fleet, each joint's trend and alarm level",
        description="Read a health store (written by `gluondiag monitor --store`) and print,\n"
        "per robot and joint: the verdicts stored, the latest state, the onset (k of the last\n"
        "n verdicts faulty, at the stated false onsets per year), the fitted width and its\n"
        "growth in % per operating hour (n.s.: not yet significant), the remaining life to\n"
        "the failure width with its interval, and the alarm level the trend gives: ok (no\n"
        "onset), watch, plan (the life's lower bound within --plan-hours), act (within\n"
        "--act-hours, or the latest width's interval past the failure width).",
        epilog="examples:\n"
        "  gluondiag history --store health.db\n"
        "  gluondiag history --store health.db --robot cell-3 --joint 2 --verdicts\n"
        "  gluondiag history --store postgresql+psycopg://monitor@plant/health",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_store(parser, "to read")
    parser.add_argument("--robot", help="one robot (default: every robot in the store)")
    parser.add_argument("--joint", type=int, choices=range(1, 7), metavar="1-6",
                        help="one joint (default: all six)")
    parser.add_argument("--verdicts", action="store_true",
                        help="with --joint: list the joint's verdicts too")
    parser.add_argument("--failure-width", type=_positive, default=DEFAULT_FAILURE_WIDTH_M,
                        help=f"defect width [m] the remaining life runs to (default "
                        f"{DEFAULT_FAILURE_WIDTH_M}, the widest the default datasets train on)")
    parser.add_argument("--coverage", type=_fraction, default=0.8,
                        help="coverage of the life's interval (default 0.8)")
    parser.add_argument("--false-onsets-per-year", type=_positive, default=0.1,
                        help="false onsets per healthy joint and year of operation the onset "
                        "rule allows (default 0.1)")
    parser.add_argument("--plan-hours", type=_positive, default=720.0,
                        help="'plan' once the life's lower bound is within this many operating "
                        "hours (default 720)")
    parser.add_argument("--act-hours", type=_positive, default=168.0,
                        help="'act' within this many (default 168)")
    parser.set_defaults(run=_history)
