"""Run-to-failure histories: onset delay, false onsets, remaining-life coverage and error.

    python benchmarks/bench_health.py --model joint.zip [--histories 50] [--healthy 10]
        [--every-hours 2] [--healthy-days 30] [--seed 0] [-j 2] [--store health.db]
        [--out health.json]

Draws ``--histories`` robots (``gluondiag.health.draw_history``: a random program of its own,
speed override and payload, one joint's inner- or outer-race spall growing from 0.1 mm to the
failure width 0.7 mm, doubling in 40-250 operating hours) and ``--healthy`` healthy robots of
``--healthy-days``. One window of the model's length is simulated every ``--every-hours``
operating hours (the FMU at the width the law gives then, from a random point of the program's
cycle), judged by the model, and its six
verdicts written to a health store. Then, at each sampled time, each joint's trend is read from
the verdicts so far (``gluondiag.health.joint_trend`` with its defaults, as `gluondiag
history` reads them), and the script reports:

- onset delay: the hours from the true width crossing 0.35 mm to the first onset;
- false onsets: onsets on a joint before its spall has started (every joint of a healthy robot,
  and every joint but the failing one), per robot-year of operation; each robot's verdicts are
  read as `gluondiag history` reads them, a neighbour's louder defect attributed to it
  (``gluondiag.health.attribute_to_neighbours``);
- coverage: the share of the remaining-life intervals, from the first onset on, that hold the
  true remaining life (intervals left unbounded, "n.s.", counted apart);
- the remaining-life error at half-life: where the true life left is half of that at the onset.

No history's program, FMU seed or growth was seen in tuning the trend (its defaults were set
before this script first ran).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

ONSET_WIDTH_M = 0.35e-3
HOURS_PER_YEAR = 365.0 * 24.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, required=True, help="per-joint diagnoser artifact")
    parser.add_argument("--histories", type=int, default=50)
    parser.add_argument("--healthy", type=int, default=10)
    parser.add_argument("--every-hours", type=float, default=2.0)
    parser.add_argument("--healthy-days", type=float, default=30.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--store", type=Path, help="health store written (default: a scratch file)")
    parser.add_argument("--out", type=Path, help="JSON of the figures")
    args = parser.parse_args()

    from gluondiag import persist
    from gluondiag.health import HealthStore, draw_history, simulate_fleet

    model = persist.load(args.model)
    rng = np.random.default_rng(args.seed)
    plans = [draw_history(rng, f"run-{k}", every_hours=args.every_hours)
             for k in range(args.histories)]
    plans += [draw_history(rng, f"healthy-{k}", healthy=True, every_hours=args.every_hours,
                           healthy_hours=24.0 * args.healthy_days) for k in range(args.healthy)]
    print(f"{len(plans)} histories, {sum(len(plan.sample_hours()) for plan in plans)} windows "
          f"({sum(plan.end_hours for plan in plans) / HOURS_PER_YEAR:.2f} robot-years)",
          flush=True)
    store_path = args.store or Path(tempfile.mkdtemp()) / "health.db"
    start = time.perf_counter()
    with HealthStore(store_path) as store:
        windows = simulate_fleet(model, plans, store, seed=int(rng.integers(2**17)),
                                 n_jobs=args.jobs, progress=True)
        simulated_s = time.perf_counter() - start
        figures = evaluate(plans, store)
    figures.update(windows=windows, simulate_and_judge_s=simulated_s, store=str(store_path))
    report(figures)
    if args.out:
        args.out.write_text(json.dumps(figures, indent=1, default=float))


def evaluate(plans, store) -> dict:
    """The figures of the module docstring, each joint's trend read causally."""
    from gluondiag.health import UNJUDGED, attribute_to_neighbours, column_trend, joint_columns

    delays, covered, unbounded, half_errors, false_onsets, missed = [], [], 0, [], 0, 0
    for plan in plans:
        columns = attribute_to_neighbours(store.columns(plan.robot))
        failure = plan.end_hours if plan.joint is None else _failure_hours(plan)
        for joint in range(1, 7):
            own = joint_columns(columns, joint)
            own = {name: values[~np.isin(own["state"], UNJUDGED)]
                   for name, values in own.items()}
            trends = [column_trend({name: values[:k + 1] for name, values in own.items()})
                      for k in range(len(own["hours"]))]
            onset = next((k for k, trend in enumerate(trends) if trend.alarm != "ok"), None)
            if onset is None:
                missed += joint == plan.joint
                continue
            hours = own["hours"][onset]
            if joint != plan.joint or hours < plan.start_hours:
                false_onsets += 1
                continue
            delays.append(hours - _crossing_hours(plan, ONSET_WIDTH_M))
            for trend in trends[onset:]:
                low, high = trend.life_interval_hours
                if not math.isfinite(high):
                    unbounded += 1
                    continue
                covered.append(low <= failure - trend.hours <= high)
            half = hours + (failure - hours) / 2.0
            at = min(trends[onset:], key=lambda trend: abs(trend.hours - half))
            if math.isfinite(at.life_interval_hours[1]):
                half_errors.append((at.life_hours - (failure - at.hours)) / (failure - at.hours))
    robot_years = sum(plan.end_hours for plan in plans) / HOURS_PER_YEAR
    return {"failing_histories": sum(plan.joint is not None for plan in plans),
            "onsets_missed": missed, "onset_delay_h": delays,
            "onset_delay_median_h": float(np.median(delays)) if delays else math.nan,
            "false_onsets": false_onsets, "robot_years": robot_years,
            "false_onsets_per_robot_year": false_onsets / robot_years,
            "life_checks": len(covered), "life_unbounded_checks": unbounded,
            "life_coverage": float(np.mean(covered)) if covered else math.nan,
            "half_life_relative_errors": half_errors,
            "half_life_median_abs_error": (float(np.median(np.abs(half_errors)))
                                           if half_errors else math.nan)}


def _crossing_hours(plan, width_m: float) -> float:
    per_hour, load = plan.mcycles_per_hour()
    return plan.start_hours + plan.growth.cycles_to(width_m, load) / 1e6 / per_hour


def _failure_hours(plan) -> float:
    from gluondiag.health.trend import DEFAULT_FAILURE_WIDTH_M

    return _crossing_hours(plan, DEFAULT_FAILURE_WIDTH_M)


def report(figures: dict) -> None:
    delays = np.asarray(figures["onset_delay_h"])
    print(f"onset: {len(delays)} of {figures['failing_histories']} failing joints found "
          f"({figures['onsets_missed']} missed); delay after 0.35 mm median "
          f"{figures['onset_delay_median_h']:.1f} h (p10 {np.percentile(delays, 10):.1f}, "
          f"p90 {np.percentile(delays, 90):.1f})" if delays.size else "onset: none found")
    print(f"false onsets: {figures['false_onsets']} in {figures['robot_years']:.2f} robot-years "
          f"= {figures['false_onsets_per_robot_year']:.2f} per robot-year")
    print(f"remaining life: 80 % intervals hold the truth on {figures['life_coverage']:.3f} of "
          f"{figures['life_checks']} checks from the onset on ({figures['life_unbounded_checks']} "
          f"more not yet significant); error at half-life median "
          f"{100 * figures['half_life_median_abs_error']:.0f} % "
          f"({len(figures['half_life_relative_errors'])} histories)")
    print(f"{figures['windows']} windows simulated and judged in "
          f"{figures['simulate_and_judge_s']:.0f} s; store {figures['store']}")


if __name__ == "__main__":
    main()
