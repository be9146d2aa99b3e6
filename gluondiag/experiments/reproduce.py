"""``gluondiag reproduce``: the paper's experiments regenerated on our plant, as a report.

Every dataset is simulated by :func:`gluondiag.data.make_dataset` (resumable: a second call
reuses finished datasets) and split by run, so no test window shares a run with a training
window. The main tables use the paper's sampling (100 Hz point samples, one 10 s cycle per
window); the extra sections compare it with 10 kHz windows of 1 s, test across motions and
add noise.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import catalogue, labels
from . import PROTOCOLS, REPRODUCE_SCALES, figures
from .evaluation import add_noise
from .joint_report import joint_diagnosis_section
from .paper_results import TABLE8_BACKBONES
from .report import Report
from .run import ReportRun
from .seed_spread import seed_spread_sections
from .stages import STAGE1_PRESETS, STAGE2_PRESETS, stage_section

SNR_DB = (30.0, 20.0, 10.0, 5.0, 0.0)
# Table 8 analogue: DenseNet sizes of the built-in DCNN (torchvision backbones when installed).
DENSENET_VARIANTS = {
    "DenseNet 3x2, growth 8 (default)": {},
    "DenseNet 3x4, growth 12": {"dcnn__module__block_layers": (4, 4, 4),
                                "dcnn__module__growth_rate": 12},
}
TORCHVISION_BACKBONES = ("densenet121", "mobilenet_v2", "resnet50")
SAMPLING_MODELS = {1: ("LSTM", "SVM", "Profile"), 2: ("DCNN", "Envelope")}
FIG10_FAULTS = {"healthy": "Norm", "fault at joint 2": "2=IF", "fault at joint 3": "3=IF",
                "fault at joint 4": "4=IF"}


def reproduce(out, scale: str = "small", *, protocol: str = "ours", seed: int = 0,
              n_jobs: int | None = None, progress: bool = True, log=print,
              densenet_weights=None, model_seeds: int = 1) -> Path:
    """Run the paper's experiments at ``scale`` and write ``out/report.md`` with its figures.

    Parameters
    ----------
    out : path-like
        Output directory: ``report.md``, ``figures/*.png`` and the datasets under ``data/``
        (kept, so a second call reuses them).
    scale : {"tiny", "small", "paper"}, default="small"
        Dataset sizes (see :mod:`gluondiag.data.presets`) and the nets' training budget
        (:mod:`gluondiag.catalogue`). At ``small``, ``ours`` took 19 min and
        ``protocol="paper"`` 36 min on a 2-core AMD EPYC (measured 2026-12-18); ``paper`` is
        the paper's sizes and settings (a GPU is advised).
    protocol : {"ours", "paper"}, default="ours"
        ``ours``: splits by run at varied conditions, and the sections beyond the paper.
        ``paper``: the paper's protocol (:mod:`gluondiag.data.protocols`), its tables beside
        the paper's, its LSTM with the paper's settings alone, the leakage probe, the same
        models under ours, and the ablation (:mod:`gluondiag.experiments.paper_protocol`).
    seed : int, default=0
        Seed of the datasets and the models.
    n_jobs : int or None, default=None
        Parallel simulation workers (joblib).
    progress : bool, default=True
        Progress bars while simulating.
    log : callable, default=print
        Receives one line per step.
    densenet_weights : path-like or None, default=None
        ``paper``: a local ImageNet state-dict file of torchvision's DenseNet-121, for the
        transfer-learning row of Table 8 (needs torchvision; nothing is downloaded).
    model_seeds : int, default=1
        Fits of each headline net (the LSTM of Table 5, the DCNN of Table 9) with the model
        seeds ``seed``, ``seed + 1``, ...: above 1, a section reports their spread
        (:mod:`gluondiag.experiments.seed_spread`), each further seed costing one fit per
        dataset.

    Returns
    -------
    Path
        The report.
    """
    if scale not in REPRODUCE_SCALES:
        raise ValueError(f"unknown scale {scale!r}; use one of {REPRODUCE_SCALES}")
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}; use one of {PROTOCOLS}")
    if isinstance(model_seeds, bool) or not isinstance(model_seeds, int) or model_seeds < 1:
        raise ValueError(f"model_seeds must be a positive integer, got {model_seeds!r}")
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    ctx = ReportRun(out, scale, seed, n_jobs, progress, log, protocol, model_seeds)
    start = time.perf_counter()
    report = Report(out, f"gluondiag reproduce — scale {scale}, protocol {protocol}")
    if protocol == "paper":
        from .paper_protocol import INTRODUCTION, paper_sections

        report.text(INTRODUCTION)
        sections = paper_sections(ctx, report, densenet_weights)
    else:
        report.text(_INTRODUCTION)
        sections = _our_sections(ctx, report)
    sections.append(("datasets", lambda: _datasets_section(ctx, report)))
    for k, (title, run_section) in enumerate(sections, 1):
        if progress:
            log(f"[{k}/{len(sections)}] {title} ({(time.perf_counter() - start) / 60:.1f} min "
                f"so far)")
        run_section()
    ctx.timings["total"] = time.perf_counter() - start
    report.heading("Run time")
    report.table(["step", "seconds"], [(k, f"{v:.1f}") for k, v in ctx.timings.items()])
    path = report.write()
    log(f"wrote {path} ({ctx.timings['total'] / 60:.1f} min)")
    return path


def _our_sections(ctx: ReportRun, report: Report) -> list:
    """The report's sections under our protocol: (title, callable) in order."""
    stages = {}
    return [
        ("Fig. 10: signals", lambda: _signals_section(ctx, report)),
        ("stage 1: Table 5, Fig. 11", lambda: stages.update({1: stage_section(ctx, report, 1)})),
        ("stage 2: Table 9, Fig. 12", lambda: stages.update({2: stage_section(ctx, report, 2)})),
        *seed_spread_sections(ctx, report, stages),
        ("Table 8: backbones", lambda: _backbone_section(ctx, report)),
        ("motion transfer", lambda: _cross_motion_section(ctx, report, stages[1], stages[2])),
        ("noise", lambda: _noise_section(ctx, report, stages[1], stages[2])),
        ("sampling rate", lambda: _sampling_section(ctx, report, stages[1], stages[2])),
        ("two-stage pipelines", lambda: _two_stage_section(ctx, report)),
        ("per-joint diagnosis", lambda: joint_diagnosis_section(ctx, report)),
    ]


_INTRODUCTION = """
The experiments of Sections 4.1-4.2 of the paper, regenerated on the gluondiag plant (the
Modelica robot exported as an FMU). What differs from the paper:

- **Splits by run.** Test windows come from simulated runs that no training window comes
  from (the paper split windows of the same runs, which overlap). This is harder and honest.
- **Sampling.** The main tables use the paper's sampling: 100 Hz point samples (its simulator
  wrote every 0.01 s, with no anti-alias filter), windows of 1000 points (one 10 s cycle),
  1 s apart. The bearing impacts ring at 1.8-3.9 kHz, so at 100 Hz they alias; the last
  sections compare windows of 1 s at 10 kHz.
- **Plant.** Our robot reads accelerometers that also see the arm's rigid-body acceleration,
  sensor noise (0.01-0.05 m/s² per run), random slip and defect widths per run; a joint's
  defect only strikes while that joint turns.
- **Front ends.** LSTM, RNN and 1-D CNN read the envelope of each channel
  (`gluondiag.pipeline.make_locator`), not raw samples; the DCNN reads 64x64 CWT scalograms
  (the paper: 140x140x3 into ImageNet backbones).
"""


def _signals_section(ctx: ReportRun, report: Report) -> None:
    from ..plant import Scenario, simulate

    report.heading("Fig. 10 analogue: joint-2 vibration, healthy and faulty")
    duration = 2.0 if ctx.scale == "tiny" else 10.0
    panels = {}
    for case, fault in FIG10_FAULTS.items():
        signals = simulate(Scenario(motion=1, duration=duration, faults=fault, seed=ctx.seed))
        acc = signals.acc[:, 1]
        panels[case] = {"10 kHz": (signals.t, acc), "100 Hz points": (signals.t[::100], acc[::100])}
    path = figures.signal_panels(ctx.out / "figures" / "fig10_signals.png", panels,
                                 title="Accelerometer of joint 2, motion 1 (faults: inner race)",
                                 ylabel="acc [m/s²]")
    report.figure(path, "Joint-2 acceleration for a healthy robot and an inner-race defect at "
                  "joint 2, 3 or 4 (left: 10 kHz, right: the paper's 100 Hz point samples)")


def _backbone_section(ctx: ReportRun, report: Report) -> None:
    report.heading("Table 8 analogue: DCNN backbones on the SF dataset (jf-sf, motion 1)")
    name, dataset = ctx.dataset("jf-sf", 1)
    variants = dict(DENSENET_VARIANTS)
    try:
        import torchvision  # noqa: F401
    except ImportError:
        report.text("torchvision is not installed: the paper's ImageNet backbones "
                    f"({', '.join(TORCHVISION_BACKBONES)}) are skipped; `pip install "
                    "torchvision` adds them (trained from scratch, no download).")
    else:
        variants.update({b: {"dcnn__backbone": b, "cwt__colormap": "viridis"}
                         for b in TORCHVISION_BACKBONES})
    rows = []
    for variant, params in variants.items():
        result = ctx.fit(2, "DCNN", name, dataset, **params)
        rows.append((variant, result.train_accuracy, result.test_accuracy,
                     f"{result.n_parameters:,}", f"{result.fit_seconds:.0f}"))
    rows += [(f"paper: {k}", v[0], v[1], f"{v[2]:,}", "-") for k, v in TABLE8_BACKBONES.items()]
    report.table(["model", "train accuracy", "test accuracy", "parameters", "fit [s]"], rows)


def _cross_motion_section(ctx: ReportRun, report: Report, stage1, stage2) -> None:
    report.heading("Beyond the paper: train on motion 1, test on motion 2")
    rows = ([_cross_row(ctx, preset, "LSTM", stage1) for preset in STAGE1_PRESETS]
            + [_cross_row(ctx, preset, "DCNN", stage2) for preset in STAGE2_PRESETS])
    report.table(["dataset", "model", "motion 1 → 1", "motion 1 → 2", "motion 2 → 2"], rows)


def _cross_row(ctx, preset: str, model: str, results: dict) -> tuple:
    _, dataset = ctx.dataset(preset, 2)
    _, test = dataset.train_test()
    trained_on_1 = results[preset, 1][model]
    return (preset, model, trained_on_1.test_accuracy,
            trained_on_1.score_on(np.asarray(test.X), test.y_label),
            results[preset, 2][model].test_accuracy)


def _noise_section(ctx: ReportRun, report: Report, stage1, stage2) -> None:
    report.heading("Beyond the paper: accuracy against added noise")
    report.text("White Gaussian noise added to the test windows of motion 1 at a signal-to-noise "
                "ratio relative to each window-channel's power (models trained without it).")
    rng = np.random.default_rng(ctx.seed)
    for stage, (preset, results, models) in enumerate(
            ((STAGE1_PRESETS[0], stage1, ("LSTM", "SVM")),
             (STAGE2_PRESETS[0], stage2, ("DCNN", "SVM"))), start=1):
        _, dataset = ctx.dataset(preset, 1)
        _, test = dataset.train_test()
        noisy = {snr: add_noise(test.X, snr, rng) for snr in SNR_DB}
        series = {m: [results[preset, 1][m].score_on(noisy[snr], test.y_label) for snr in SNR_DB]
                  for m in models}
        path = figures.curves(ctx.out / "figures" / f"snr_stage{stage}.png", SNR_DB, series,
                              xlabel="SNR [dB]", ylabel="test accuracy",
                              title=f"Stage {stage} ({preset}, motion 1) under added noise")
        report.figure(path, f"Stage {stage}: test accuracy against SNR")
        report.table(["model"] + [f"{snr:g} dB" for snr in SNR_DB] + ["clean"],
                     [(m, *series[m], results[preset, 1][m].test_accuracy) for m in models])


def _sampling_section(ctx: ReportRun, report: Report, stage1, stage2) -> None:
    report.heading("Beyond the paper: 100 Hz cycle windows against 10 kHz windows")
    report.text("`paper`: the paper's 100 Hz point samples, windows of one 10 s motion cycle. "
                "`physical`: 10 kHz, windows of 1 s, 0.25 s apart: a window sees the bearing "
                "resonance but a tenth of the cycle, and one taken while the faulty joint "
                "rests shows no impacts. `cycle`: 10 kHz, windows of a whole cycle.")
    rows = []
    for stage, preset, results, models in ((1, "sf", stage1, SAMPLING_MODELS[1]),
                                           (2, "jf-sf", stage2, SAMPLING_MODELS[2])):
        scores = {model: [results[preset, 1][model].test_accuracy] for model in models}
        for sampling in ("physical", "cycle"):
            name, dataset = ctx.dataset(preset, 1, sampling=sampling)
            for model in models:
                scores[model].append(ctx.fit(stage, model, name, dataset).test_accuracy)
        rows += [(preset, model, *values) for model, values in scores.items()]
    report.table(["dataset (motion 1)", "model", "paper (100 Hz, 10 s)", "physical (10 kHz, 1 s)",
                  "cycle (10 kHz, 10 s)"], rows)


def _datasets_section(ctx: ReportRun, report: Report) -> None:
    report.heading("Datasets: windows and runs per label and split")
    report.text("A run is the unit of independence: its windows overlap and share its defect "
                "widths, noise level and seed. Under our protocol every split is by run; "
                "under the paper's a label's one run holds both its training and its test "
                "windows.")
    rows = []
    for name, dataset in ctx.datasets.items():
        windows, runs = dataset.counts(), dataset.run_counts()
        rows.append((name, dataset.meta["sampling"], len(dataset.labels),
                     *(f"{sum(c[part] for c in windows.values())} "
                       f"({sum(r[part] for r in runs.values())} runs, "
                       f"{_span(r[part] for r in runs.values())} per label)"
                       for part in ("train", "test"))))
    report.table(["dataset", "sampling", "labels", "train windows (runs)", "test windows (runs)"],
                 rows)


def _span(values) -> str:
    """``"20"`` or ``"18-20"``: the least and most of some counts."""
    values = sorted(values)
    return str(values[0]) if values[0] == values[-1] else f"{values[0]}-{values[-1]}"


def _two_stage_section(ctx: ReportRun, report: Report) -> None:
    report.heading("Both stages together: TwoStageDiagnoser on sf, motion 1")
    report.text("Stage 1 and stage 2 trained on the same training runs (stage 2 on every faulty "
                "joint's channel) and scored on the test runs: the paper's pair at the paper's "
                "sampling, and the physics pair (band-energy profile, then envelope spectrum) "
                "on whole-cycle 10 kHz windows.")
    rows = []
    for sampling, pair in (("paper", catalogue.PAPER_PAIR), ("cycle", catalogue.PHYSICS_PAIR)):
        name, dataset = ctx.dataset("sf", 1, sampling=sampling)
        train, test = dataset.train_test()
        diagnoser = catalogue.make_two_stage(fs=dataset.meta["fs"], n_steps=dataset.X.shape[1],
                                       budget=ctx.scale, seed=ctx.seed,
                                       channels=dataset.channels, **pair)
        start = time.perf_counter()
        diagnoser.fit(np.asarray(train.X), train.y)
        fit_s = time.perf_counter() - start
        X_test = np.asarray(test.X)
        scores = diagnoser.stage_scores(X_test, test.y)
        per_joint = np.mean(diagnoser.predict(X_test) == test.y, axis=0)
        ctx.log(f"two-stage {pair['locator']} + {pair['typer']} on {name}: exact match "
                f"{scores['exact_match']:.3f} ({fit_s:.0f} s)")
        rows.append((f"{pair['locator']} + {pair['typer']}", sampling, scores["stage1"],
                     scores["stage2"], scores["exact_match"], *per_joint.tolist(),
                     f"{fit_s:.0f}"))
    report.table(["stages", "sampling", "stage 1", "stage 2 (given stage 1)", "exact match"]
                 + [f"joint {j}" for j in range(1, labels.N_JOINTS + 1)] + ["fit [s]"], rows)
    report.text("stage 1: share of test windows whose faulty joints are found exactly; stage 2: "
                "accuracy of the fault type on the truly faulty joints; exact match: all six "
                "joints right; joint j: share of windows with joint j right.")
