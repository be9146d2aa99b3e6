"""Plant speed (and optionally accuracy): the full FMU at 10 kHz output through the driver.

    python benchmarks/bench_plant.py [--seconds 10] [--repeats 3] [--baseline OLD.fmu ...]
                                     [--profile] [--build] [--accuracy 1.0]
                                     [--motion 1|2|random] [--period 60]

Prints simulated seconds per wall second of ``gluondiag.plant.simulate`` (one core; target
>= 40x real time), for the repository's FMU and, with --baseline (may be repeated), for other
FMU files in the same run, the FMUs taking turns (compare speeds within one run, never across
machines). --profile
rebuilds each FMU's own sources with -DGLUONDIAG_PROFILE (and today's compiler flags, so an old
FMU's profile is of its code, not of its binary) and splits the time into the wrapper's blocks
(slow segments, fast force, fast exponential step, outputs, the rest of the wrapper) and the
Python driver; the timers cost a little, so the profiled total is slower than the plain
one. --build times ``gluondiag build-fmu`` into a scratch file; --accuracy T gives the relative
RMS error of acc and the max error of q against the reference solution over T seconds of each
motion. --motion picks what the robot plays (default motion 1, embedded in the FMU); "random" a
random program of --period seconds (``random_program(seed=3)``), handed over as a 1 kHz table
(its rows, size and build time are printed).
"""

import argparse
import ctypes
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from gluondiag.plant import Scenario, build_fmu, simulate  # noqa: E402
from gluondiag.plant.build import default_paths, recompiled  # noqa: E402
from gluondiag.plant.driver import Cosimulation, _as_trajectory, _trajectory_table  # noqa: E402
from gluondiag.robot import random_program  # noqa: E402

BLOCKS = ("slow segments (RK4, cut values)", "fast force", "fast exponential step", "outputs")


def speeds(scenario: Scenario, fmus: list[Path], repeats: int) -> list[float]:
    """The best wall time of each FMU over ``repeats`` rounds, the FMUs taking turns in each
    round, so that a machine whose speed drifts over seconds slows them all alike."""
    for fmu in fmus:
        simulate(Scenario(motion=1, duration=0.1), fmu)  # extract each FMU once
    walls = np.full((repeats, len(fmus)), np.inf)
    for r in range(repeats):
        for k, fmu in enumerate(fmus):
            start = time.perf_counter()
            simulate(scenario, fmu)
            walls[r, k] = time.perf_counter() - start
    return list(walls.min(axis=0))


def profile(scenario: Scenario, fmu: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        copy = recompiled(fmu, Path(tmp) / fmu.name, ("GLUONDIAG_PROFILE",))
        simulate(Scenario(motion=1, duration=0.1), copy)  # extract it once, as speeds() does
        n = int(round(scenario.total_duration() * scenario.fs))
        start = time.perf_counter()
        with Cosimulation(scenario, copy) as run:
            if not hasattr(run._slave.dll, "gluondiag_profile"):
                print(f"  {fmu}: built before the wrapper had timers, no profile")
                return
            read = run._slave.dll.gluondiag_profile
            read.argtypes = [ctypes.c_void_p]
            read(np.zeros(5).ctypes.data)  # reset: initialisation is not a step
            run.advance(n)
            seconds = np.zeros(5)
            read(seconds.ctypes.data)
        wall = time.perf_counter() - start
    steps = seconds[4]
    print(f"  profile of {fmu.name} ({scenario.total_duration():g} s simulated, {wall:.3f} s "
          f"with timers):")
    for name, value in zip(BLOCKS, seconds[:4]):
        print(f"    {name:34s} {value:7.3f} s  {100 * value / wall:5.1f} %")
    rest = steps - seconds[:4].sum()
    print(f"    {'rest of the wrapper':34s} {rest:7.3f} s  {100 * rest / wall:5.1f} %")
    print(f"    {'Python driver (fmpy, numpy)':34s} {wall - steps:7.3f} s  "
          f"{100 * (wall - steps) / wall:5.1f} %")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", type=Path, action="append", default=[],
                        help="another FMU to time in the same run (may be repeated)")
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--build", action="store_true")
    parser.add_argument("--accuracy", type=float, default=0.0, metavar="T")
    parser.add_argument("--motion", choices=("1", "2", "random"), default="1")
    parser.add_argument("--period", type=float, default=60.0,
                        help="cycle of the random program [s]")
    args = parser.parse_args()

    if args.build:
        with tempfile.TemporaryDirectory() as tmp:
            report = build_fmu(output=Path(tmp) / "fault_robot.fmu")
        print(f"build-fmu: {report.seconds:.1f} s ({report.n_slow} slow + {report.n_fast} fast "
              f"states; instructions {report.instructions})")

    motion = random_program(3, period=args.period) if args.motion == "random" \
        else int(args.motion)
    if args.motion == "random":
        start = time.perf_counter()
        table, _ = _trajectory_table(_as_trajectory(motion))
        print(f"random program of {args.period:g} s: a {table.shape[0]}-row table of "
              f"{table.shape[1]} columns ({table.nbytes / 1e6:.1f} MB), built in "
              f"{time.perf_counter() - start:.3f} s")
    played = "the random program" if args.motion == "random" else f"motion {args.motion}"
    scenario = Scenario(motion=motion, duration=args.seconds, faults="2=IF,3=OFY", seed=1)
    fmus = [default_paths()[2], *args.baseline]
    for fmu, best in zip(fmus, speeds(scenario, fmus, args.repeats)):
        print(f"{fmu}: {args.seconds:g} s of {played} at 10 kHz output in {best:.3f} s "
              f"(best of {args.repeats}) = {args.seconds / best:.1f}x real time")
        if args.profile:
            profile(scenario, fmu)

    if args.accuracy:
        from gluondiag.plant.reference import reference_solution

        for motion_id in (1, 2):
            sc = Scenario(motion=motion_id, duration=args.accuracy, faults=(1, 3, 2, 4, 5, 1), seed=7)
            reference, _ = reference_solution(sc)
            signals = simulate(sc)
            error = signals.acc - reference[:, :6]
            relative = np.sqrt((error**2).mean(0)) / np.sqrt((reference[:, :6] ** 2).mean(0))
            print(f"motion {motion_id}, {args.accuracy:g} s: acc relative RMS error per channel "
                  f"{' '.join(f'{v:.1e}' for v in relative)}; max |q error| "
                  f"{np.abs(signals.q - reference[:, 6:12]).max():.2e} rad")


if __name__ == "__main__":
    main()
