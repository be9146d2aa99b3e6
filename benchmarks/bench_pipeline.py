"""Inference speed of the two-stage diagnoser at its default (small) stages, against DESIGN §6.

Fits :class:`~gluondiag.pipeline.TwoStageDiagnoser` with its default stages (the
resonance-band envelope, a SequenceScaler and a 32-unit LSTM; 64x64 CWT scalograms and a
small DenseNet) on synthetic SF and MF windows, where each faulty joint's channel carries
ringing impacts at a rate set by its fault type (weaker at the neighbouring joints), then
times:

- ``predict`` on one window (median over ``--calls`` calls), for windows of one faulty
  joint (SF) and of five (MF6): stage 2 runs once per joint stage 1 flags;
- ``predict_proba`` on one window, which runs stage 2 on all six joints (the worst case);
- ``predict`` on a batch, per window.

The target is 10 ms per window for both stages on CPU. Pin one core with::

    OMP_NUM_THREADS=1 python benchmarks/bench_pipeline.py --threads 1

Training uses ``--epochs`` per stage (3 by default, to keep the run short): the held-out
exact-match score is printed for context, not as an accuracy claim.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from gluondiag import labels
from gluondiag.pipeline import TwoStageDiagnoser, make_locator, make_typer

FS = 10_000.0  # Hz
# Impact spacing [steps] of fault types 1-5, and the ringing each impact excites (2.5 kHz).
IMPACT_PERIODS = {1: 20, 2: 28, 3: 38, 4: 53, 5: 73}
RING = np.exp(-np.arange(24) / 4.0) * np.sin(2 * np.pi * 0.25 * np.arange(24))
NEIGHBOUR_GAIN = 0.25
NOISE_STD = 0.15


def synthetic_windows(names, n_steps: int, rng: np.random.Generator):
    """Windows (n, n_steps, 6) float32 and fault codes (n, 6) for stage-1 label ``names``."""
    faulty = labels.label_to_mask(names)
    Y = np.where(faulty, rng.integers(1, labels.N_FAULT_TYPES, size=faulty.shape), 0)
    X = rng.normal(0.0, NOISE_STD, size=(len(names), n_steps, labels.N_JOINTS))
    for window, joint in zip(*np.nonzero(Y)):
        period = IMPACT_PERIODS[Y[window, joint]]
        impulses = np.zeros(n_steps)
        impulses[rng.integers(period) :: period] = 1.0
        train = np.convolve(impulses, RING)[:n_steps]
        X[window, :, joint] += train
        for neighbour in (joint - 1, joint + 1):
            if 0 <= neighbour < labels.N_JOINTS:
                X[window, :, neighbour] += NEIGHBOUR_GAIN * train
    return X.astype(np.float32), Y


def median_ms(function, calls: int) -> float:
    """Median wall time of ``calls`` calls of ``function`` [ms], after one warm-up call."""
    function()
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", "--windows", type=int, default=260, help="training windows")
    parser.add_argument("-T", "--steps", type=int, default=1000, help="samples per window")
    parser.add_argument("--epochs", type=int, default=3, help="training epochs of each stage")
    parser.add_argument("--mode", choices=["paper", "multilabel"], default="paper")
    parser.add_argument("--calls", type=int, default=100, help="timed single-window calls")
    parser.add_argument("--batch", type=int, default=100, help="windows of the timed batch")
    parser.add_argument("--threads", type=int, default=None, help="torch intra-op threads")
    args = parser.parse_args()

    if args.threads is not None:
        torch.set_num_threads(args.threads)
    rng = np.random.default_rng(0)
    X, Y = synthetic_windows(rng.choice(labels.ALL_LABELS, args.windows), args.steps, rng)
    X_test, Y_test = synthetic_windows(rng.choice(labels.ALL_LABELS, args.batch), args.steps, rng)
    diagnoser = TwoStageDiagnoser(
        make_locator(fs=FS, lstm__max_epochs=args.epochs, lstm__random_state=0),
        make_typer(fs=FS, dcnn__max_epochs=args.epochs, dcnn__random_state=0),
        mode=args.mode,
        fs=FS,
    )
    start = time.perf_counter()
    diagnoser.fit(X, Y)
    fit_s = time.perf_counter() - start
    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} thread(s); mode {args.mode}; "
        f"windows of {args.steps} steps x 6 channels at {FS:g} Hz"
    )
    print(
        f"fit on {args.windows} windows, {args.epochs} epochs per stage: {fit_s:.1f} s; "
        f"held-out exact match {diagnoser.score(X_test, Y_test):.3f}"
    )
    print(f"{'call':40} {'joints typed':>12} {'ms/window':>10}")
    for label in ("SF3", "MF6"):
        window, _ = synthetic_windows([label], args.steps, rng)
        flagged = int((diagnoser.predict(window) != 0).sum())
        ms = median_ms(lambda: diagnoser.predict(window), args.calls)
        print(f"{f'predict, one {label} window (median)':40} {flagged:>12} {ms:>10.2f}")
    window = X_test[:1]
    ms = median_ms(lambda: diagnoser.predict_proba(window), args.calls)
    print(f"{'predict_proba, one window (median)':40} {6:>12} {ms:>10.2f}")
    batch_ms = median_ms(lambda: diagnoser.predict(X_test), max(1, args.calls // 20))
    typed = int((diagnoser.predict(X_test) != 0).sum())
    print(
        f"{f'predict, batch of {len(X_test)}':40} {typed / len(X_test):>12.2f} "
        f"{batch_ms / len(X_test):>10.2f}"
    )


if __name__ == "__main__":
    main()
