"""The per-joint diagnoser on held-out runs of the plant: what issue 11's "Done when" measures.

Run by hand (tens of minutes on 2 cores; datasets are kept in --out and reused):

    python benchmarks/bench_diagnosis.py --out bench-diagnosis -j 2

1. Datasets: preset ``all`` (Norm, SF1-SF6, MF1-MF6), ``cycle`` sampling (whole 10 s cycles at
   10 kHz, accelerometers and joint angles), scale ``small`` (20 training runs of 5 windows and
   20 test runs of 1 window per label), widths 0.3-0.7 mm, noise 0.01-0.05 m/s², fault types
   drawn per faulty joint; motions 1 and 2.
2. Training time of :class:`~gluondiag.pipeline.JointDiagnoser` on the motion-1 training runs
   (``-j`` workers), and its latency on one window (one core).
3. One cycle: each test run's window judged alone. Per-joint accuracy, exact match, false
   alarms on healthy joints, detection rate, fault type on the detected faults, width error,
   each with a 90 % interval over resampled runs.
4. Six cycles: fresh six-cycle runs of every label (widths 0.3-0.7 mm) judged from their first
   cycle and from all six; then runs of widths 0.15-0.5 mm for the detection curves (a90 per
   joint and fault type).
5. Motion transfer: trained on motion 1, tested on motion 2, beside trained and tested on 2.

The results are printed and written to ``--out/results.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time
from pathlib import Path

import numpy as np

from gluondiag.data import make_dataset
from gluondiag.experiments import held_out
from gluondiag.experiments.evaluation import score_diagnoser
from gluondiag.metrics import detection_curves, format_interval_scores, interval_scores
from gluondiag.pipeline import JointDiagnoser


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("bench-diagnosis"))
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--scale", default="small")
    parser.add_argument("--six-cycle-runs", type=int, default=8,
                        help="six-cycle runs per label for each of the two six-cycle sets")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    results = {"machine": f"{os.cpu_count()} cores", "scale": args.scale}
    memory = PeakAnonymousMemory()

    data = {motion: make_dataset("all", out=args.out / f"all_m{motion}_cycle", motion=motion,
                                 scale=args.scale, sampling="cycle", seed=args.seed + motion,
                                 n_jobs=args.jobs)
            for motion in (1, 2)}
    for motion, dataset in data.items():
        counts = dataset.run_counts()
        results[f"runs_motion{motion}"] = {
            "train": sum(c["train"] for c in counts.values()),
            "test": sum(c["test"] for c in counts.values()),
            "per_label": counts[dataset.labels[0]]}

    models, fit_s = {}, {}
    for motion, dataset in data.items():
        train, _ = dataset.train_test()
        start = time.perf_counter()
        models[motion] = JointDiagnoser(fs=dataset.meta["fs"], channels=dataset.channels,
                                        n_jobs=args.jobs).fit(
            train.X, train.y, defect_width=train.defect_width, groups=train.groups)
        fit_s[motion] = time.perf_counter() - start
        print(f"fit on motion {motion}: {len(train)} windows of "
              f"{len(set(train.groups.tolist()))} runs in {fit_s[motion]:.1f} s "
              f"({args.jobs} workers)", flush=True)
    results["fit_s"] = fit_s
    results["latency_ms"] = latency_ms(models[1], data[1])
    print(f"predict one 10 s window, one core: {results['latency_ms']:.1f} ms (median of 20)")

    results["one_cycle"] = {}
    for trained, tested in ((1, 1), (2, 2), (1, 2)):
        _, test = data[tested].train_test()
        scores = score_diagnoser(models[trained], test)
        results["one_cycle"][f"train m{trained} test m{tested}"] = scores
        print(f"one cycle, trained on motion {trained}, tested on motion {tested} "
              f"({len(set(test.groups.tolist()))} runs): {format_interval_scores(scores)}; "
              f"width MAE {scores['width_mae_mm']:.3f} mm", flush=True)

    used = {run["seed"] for run in data[1].meta["runs"]}
    for name, widths in (("six_cycles", (0.3e-3, 0.7e-3)), ("curves", (0.15e-3, 0.5e-3))):
        scenarios = held_out.held_out_scenarios(
            args.six_cycle_runs, motion=1, cycles=6, seed=args.seed + 100 + len(name),
            width_m=widths, exclude_seeds=used)
        used |= {s.seed for s in scenarios}
        start = time.perf_counter()
        evidences = held_out.judge_runs(models[1], scenarios, n_jobs=args.jobs, progress=True,
                                        cache=args.out / "held_out_runs")
        truth, true_width = held_out.truths(scenarios)
        results[name] = {"runs": len(scenarios), "widths_mm": [1e3 * w for w in widths],
                         "judge_s": time.perf_counter() - start}
        for cycles in (1, 6):
            codes, width = held_out.verdicts(models[1], evidences, cycles)
            entry = interval_scores(codes, truth, np.arange(len(truth)))
            found = (codes > 0) & (truth > 0)
            entry["width_mae_mm"] = float(1e3 * np.abs(width[found] - true_width[found]).mean())
            curves = detection_curves(codes, truth, true_width, np.arange(len(truth)))
            entry["a90_mm"] = {key: curve.a90_text() for key, curve in curves.items()}
            results[name][f"{cycles}_cycles"] = entry
            print(f"{name}, motion 1, from {cycles} cycle(s), {len(scenarios)} runs of widths "
                  f"{1e3 * widths[0]:g}-{1e3 * widths[1]:g} mm: "
                  f"{format_interval_scores(entry)}; width MAE {entry['width_mae_mm']:.3f} mm",
                  flush=True)
            print("   a90 [mm]: " + ", ".join(f"{k} {v}" for k, v in entry["a90_mm"].items()),
                  flush=True)
    results["peak_memory_mb"] = {
        "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "anonymous": memory.stop(),
        "largest_worker_rss": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}
    print(f"peak memory of this process: {results['peak_memory_mb']['anonymous']:.0f} MB "
          f"anonymous, {results['peak_memory_mb']['rss']:.0f} MB RSS with the memory-mapped "
          f"dataset pages; largest worker {results['peak_memory_mb']['largest_worker_rss']:.0f} "
          f"MB RSS")
    (args.out / "results.json").write_text(json.dumps(results, indent=1, default=float) + "\n")
    print(f"wrote {args.out / 'results.json'}")


class PeakAnonymousMemory:
    """Samples this process's anonymous resident memory (RssAnon: what is not the memory-mapped
    dataset files, whose pages the kernel can drop) in a thread; ``peak_mb`` is its maximum."""

    def __init__(self, interval_s: float = 0.2):
        import threading

        self.peak_mb, self._stop = 0.0, threading.Event()
        self._thread = threading.Thread(target=self._sample, args=(interval_s,), daemon=True)
        self._thread.start()

    def _sample(self, interval_s: float) -> None:
        while not self._stop.wait(interval_s):
            for line in Path("/proc/self/status").read_text().splitlines():
                if line.startswith("RssAnon:"):
                    self.peak_mb = max(self.peak_mb, int(line.split()[1]) / 1024)

    def stop(self) -> float:
        self._stop.set()
        self._thread.join()
        return self.peak_mb


def latency_ms(model, dataset) -> float:
    import threadpoolctl

    _, test = dataset.train_test()
    window = np.asarray(test.X[:1])
    times = []
    with threadpoolctl.threadpool_limits(1):
        for _ in range(20):
            start = time.perf_counter()
            model.predict(window)
            times.append(1e3 * (time.perf_counter() - start))
    return float(np.median(times))


if __name__ == "__main__":
    main()
