"""False alarms beside a faulty joint, from one cycle and from six (issue "Real recordings as
users bring them", item 6: the same rule on the arm).

A faulty joint's lines fall on a neighbour's orders in every cycle where the program turns
the two motors in step; evidence over cycles then adds up what one window lets through. This
trains the demo's model (preset ``all``, a random program per run, ``cycle`` sampling, scale
``small``, windows 5 s apart; the dataset is kept in ``--out`` and reused) and judges held-out
six-cycle runs on programs no training run used:

- new random programs, motion 1 and motion 2: every label of Table 3, ``--runs`` runs each;
- **programs in step**: a new random program in which joint j + 1 copies joint j's moves
  turned into the same motor revolutions (j drawn per program, gear ratios 100, 100, 100, 80,
  80, 50), one run each of SF j, SF j + 1 and Norm, ``--in-step`` programs: the neighbours'
  worst case, which the random programs rarely draw.

Printed per source and evidence length: the false alarms among the healthy joints beside a
faulty one, elsewhere in faulty runs and in all-healthy runs, and the faulty joints found;
for the model as fitted, with one set of thresholds for every joint (0.8's rule), and without
the reading of motors in step (0.9.0's: no joint's lines taken for its neighbour's).

    python benchmarks/bench_neighbours.py --out bench-neighbours -j 2

(2 cores: 10 min for the dataset, 2 min for the fit, 12 min for the held-out runs, whose
windows are kept in ``--out`` so that a second model simulates nothing.)
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path

import numpy as np
from bench_programs import TRAIN_STRIDE, false_alarms_where

from gluondiag import catalogue, labels
from gluondiag.data import make_dataset
from gluondiag.data.programs import PAYLOAD_RANGE_KG, SPEED_OVERRIDE_RANGE
from gluondiag.experiments import held_out
from gluondiag.robot import GLUON_6L3, random_program
from gluondiag.robot.motions import Motion, Move

WIDTHS_M = (0.3e-3, 0.7e-3)   # the training range
IN_STEP_SEEDS = 7_000          # far from the datasets' and the demo's program seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("bench-neighbours"))
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--runs", type=int, default=4,
                        help="held-out runs per label on random programs, motions 1 and 2")
    parser.add_argument("--in-step", type=int, default=30, help="programs in step")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    start = time.perf_counter()
    data = make_dataset("all", out=args.out / "all_random_cycle", motion="random",
                        scale="small", sampling="cycle", seed=args.seed + 11,
                        stride=TRAIN_STRIDE, speed_override=SPEED_OVERRIDE_RANGE,
                        payload_kg=PAYLOAD_RANGE_KG, n_jobs=args.jobs)
    train, _ = data.train_test()
    model = catalogue.make_diagnoser(fs=data.meta["fs"], channels=data.channels).set_params(
        n_jobs=args.jobs)
    model.fit(np.asarray(train.X), train.y, defect_width=train.defect_width,
              groups=train.groups, window_start=train.window_start, cycle_s=train.cycle_s)
    results = {"fit": {"thresholds_1_2_6": model.thresholds_[[0, 1, 5]].tolist(),
                       "thresholds_beside_1_2_6": model.thresholds_beside_[[0, 1, 5]].tolist(),
                       "cycle_correlation": model.cycle_correlation_,
                       "cycle_correlation_beside": model.cycle_correlation_beside_,
                       "beside_slots": model.cycle_correlation_beside_slots_}}
    print(f"fitted in {time.perf_counter() - start:.0f} s: {results['fit']}", flush=True)
    # the same evidence judged as before the thresholds beside a faulty joint: those of all
    # healthy joints for every joint (what the verdict did in 0.8)
    ablated = copy.copy(model)
    ablated.thresholds_beside_ = model.thresholds_
    # and without the in-step reading (what the verdict did in 0.9.0): no joint's lines are
    # taken for its neighbour's
    alone = copy.copy(model)
    alone.features_ = copy.copy(model.features_)
    alone.features_.heard_level_ = None
    used = {run["seed"] for run in data.meta["runs"]}
    sources = {name: held_out.held_out_scenarios(
        args.runs, motion=motion, cycles=6, seed=args.seed + 200 + k, width_m=WIDTHS_M,
        exclude_seeds=used, speed_override=SPEED_OVERRIDE_RANGE, payload_kg=PAYLOAD_RANGE_KG)
        for k, (name, motion) in enumerate({"random programs": "random", "motion 1": 1,
                                            "motion 2": 2}.items())}
    sources["programs in step"] = in_step_scenarios(args.in_step, args.seed, used)
    for name, scenarios in sources.items():
        evidences = held_out.judge_runs(model, scenarios, n_jobs=args.jobs, progress=True,
                                        cache=args.out / "held_out_runs")
        truth, _ = held_out.truths(scenarios)
        for rule, judge in (("", model), (" (one set of thresholds)", ablated),
                            (" (no in-step reading)", alone)):
            results[name + rule] = {}
            for n_windows in (1, 6):
                entry = counts(judge, evidences, truth, n_windows)
                results[name + rule][f"{n_windows} cycles"] = entry
                print(f"{name}{rule} ({len(scenarios)} runs), {n_windows} cycle(s): "
                      + ", ".join(f"{where} {c['flagged']}/{c['slots']}"
                                  for where, c in entry.items()), flush=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    print(f"all in {time.perf_counter() - start:.0f} s; wrote {args.out / 'results.json'}")


def counts(model, evidences, truth, n_windows: int) -> dict:
    """False alarms by where the healthy joint sits, and the faulty joints found, of the runs
    judged from their first ``n_windows`` windows."""
    codes, _ = held_out.verdicts(model, evidences, n_windows)
    entry = false_alarms_where(codes, truth, model.neighbours_)
    faulty = (truth > 0) & (codes != labels.NOT_OBSERVABLE)
    entry["faulty joints found"] = {"flagged": int(np.sum(faulty & (codes > 0))),
                                    "slots": int(faulty.sum())}
    return entry


def in_step_program(seed: int, rng) -> tuple[Motion, int]:
    """The first random program from ``seed`` on in which a drawn joint j (1-5) moves and
    whose copy of j's moves at joint j + 1 (the same motor revolutions, either way) stays in
    the limits: that program with j + 1's own moves replaced, and j."""
    ratio = GLUON_6L3.gear_ratio
    for program_seed in range(seed, seed + 10_000):
        program = random_program(program_seed)
        joint = int(rng.integers(1, labels.N_JOINTS))
        own = [move for move in program.moves if move.joint == joint]
        if not own:
            continue
        scale = ratio[joint - 1] / ratio[joint] * rng.choice([-1.0, 1.0])
        home, beside = program.home[joint - 1], program.home[joint]
        copied = tuple(Move(joint + 1, move.start, move.end,
                            beside + (move.target - home) * scale) for move in own)
        try:
            stepped = Motion(f"{program.name}, joint {joint + 1} in step with {joint}",
                             program.home, tuple(m for m in program.moves
                                                 if m.joint != joint + 1) + copied,
                             program.period)
            stepped.sample(fs=100.0).check_limits()
        except ValueError:
            continue
        return stepped, joint
    raise RuntimeError(f"no program in step from seed {seed}")


def in_step_scenarios(n_programs: int, seed: int, used: set) -> list:
    """SF j, SF j + 1 and Norm, one six-cycle run each, on ``n_programs`` programs in step."""
    rng = np.random.default_rng(seed + 5)
    scenarios = []
    for k in range(n_programs):
        program, joint = in_step_program(IN_STEP_SEEDS + 37 * k, rng)
        scenarios += held_out.held_out_scenarios(
            1, motion=program, cycles=6, seed=seed + 500 + k, width_m=WIDTHS_M,
            label_names=(f"SF{joint}", f"SF{joint + 1}", "Norm"), exclude_seeds=used,
            speed_override=SPEED_OVERRIDE_RANGE, payload_kg=PAYLOAD_RANGE_KG)
        used |= {s.seed for s in scenarios}
    return scenarios


if __name__ == "__main__":
    main()
