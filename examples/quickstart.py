"""
Quick start: fit, save, load and diagnose
=========================================

The README's Python example: simulate a dataset, fit the per-joint diagnoser, save it as an
artifact, load it back and diagnose held-out runs::

    python examples/quickstart.py [--scale small --out quickstart/ --jobs 2]

The gallery runs it at ``--scale tiny`` (a few runs: its scores say little; ``small`` is the
README's scale).
"""

import argparse
from pathlib import Path

import numpy as np

from gluondiag import persist
from gluondiag.data import make_dataset
from gluondiag.pipeline import JointDiagnoser


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scale", choices=("tiny", "small"), default="small")
    parser.add_argument("--out", type=Path, default=Path("quickstart"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)

    # --- the README example -------------------------------------------------------------
    data = make_dataset("sf", out=args.out / "sf_m1", motion=1, scale=args.scale,
                        sampling="cycle", n_jobs=args.jobs)  # 10 s windows, acc + angles
    train, test = data.train_test()  # split by simulated run
    model = JointDiagnoser(fs=data.meta["fs"], channels=data.channels, n_jobs=args.jobs)
    model.fit(train.X, train.y, defect_width=train.defect_width, groups=train.groups)
    persist.save(model, args.out / "model.zip")
    model = persist.load(args.out / "model.zip")
    print("predicted fault codes per joint:\n", model.predict(test.X[-3:]))
    print("true fault codes per joint:\n", np.asarray(test.y[-3:]))
    print("defect widths [mm]:\n", np.round(1e3 * model.predict_width(test.X[-3:])[0], 2))
    print("scores on held-out runs:")
    for name, score in model.stage_scores(test.X, test.y).items():
        print(f"  {name:<17} {score:.3f}")


if __name__ == "__main__":
    main()
