"""The README's Python example: simulate a dataset, fit the two-stage diagnoser, save it as an
artifact, load it back and predict.

    python examples/quickstart.py [--scale small --out quickstart/]
"""

import argparse
from pathlib import Path

import numpy as np

from gluondiag import persist
from gluondiag.data import make_dataset
from gluondiag.pipeline import TwoStageDiagnoser


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", choices=("tiny", "small"), default="small")
    parser.add_argument("--out", type=Path, default=Path("quickstart"))
    args = parser.parse_args(argv)

    # --- the README example -------------------------------------------------------------
    data = make_dataset("sf", out=args.out / "sf_m1", motion=1, scale=args.scale,
                        sampling="paper", overwrite=True)
    train, test = data.train_test()  # split by simulated run
    model = TwoStageDiagnoser(fs=data.meta["fs"]).fit(train.X, train.y)
    persist.save(model, args.out / "model.zip")
    model = persist.load(args.out / "model.zip")
    print("predicted fault codes per joint:\n", model.predict(test.X[:3]))
    print("true fault codes per joint:\n", np.asarray(test.y[:3]))
    print("scores:", model.stage_scores(test.X, test.y))


if __name__ == "__main__":
    main()
