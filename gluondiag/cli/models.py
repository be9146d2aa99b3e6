"""``gluondiag train``, ``evaluate`` and ``diagnose``: fit a model, score it, diagnose a run."""

from __future__ import annotations

import time
from pathlib import Path

from ..bearing import DEFAULT_DEFECT_WIDTH_M
from ..pipeline.evidence import DEFAULT_FALSE_ALARM_RATE
from .common import (EXIT_OK, add_program_options, add_renamed, add_version_option, in_flag_words,
                     load_model, program_name, run_program, seconds_as_samples, write_json)
from .recording import add_recording_options, diagnose_recording

TWO_STAGE = "two-stage"
JOINT = "joint"  # the per-joint order-tracking diagnoser (gluondiag.catalogue.JOINT)
DEFAULT_MODELS = {1: TWO_STAGE, 2: "DCNN"}  # where the windows carry no angles
SPLITS = ("test", "train", "all")
OTHER_LABEL = "other"  # a predicted set of faulty joints that no Table 3 label names
DIAGNOSE_WINDOWS = 6  # consecutive windows of a simulated run (one minute of 10 s windows)


# --- train ------------------------------------------------------------------------------------


def _train(args) -> int:
    from .. import persist
    from ..data import load

    dataset = load(args.data)
    meta = dataset.meta
    name, estimator, target = _new_model(args, meta)
    train, test = dataset.train_test()
    fit_y, test_y = (train.y, test.y) if target == "fault_codes" else (train.y_label, test.y_label)
    print(f"training {name} (budget {args.budget}, seed {args.seed}) on {len(train)} windows of "
          f"{len(set(train.groups.tolist()))} runs of {args.data}: protocol {dataset.protocol}, "
          f"preset {meta['preset']}, "
          f"motion {meta['motion']}, {meta['fs']:g} Hz, {meta['window']} samples x "
          f"{len(meta['channels'])} channels", flush=True)
    if not args.quiet:
        _show_progress(estimator, name)
    start = time.perf_counter()
    if name == JOINT:
        estimator.fit(train.X, fit_y, defect_width=train.defect_width, groups=train.groups)
    else:
        estimator.fit(train.X, fit_y)
    fit_s = time.perf_counter() - start
    score = float(estimator.score(test.X, test_y)) if len(test) else None
    scored = "no test windows" if score is None else (
        f"test {_score_name(target)} {score:.3f} on {len(test)} windows of "
        f"{len(set(test.groups.tolist()))} held-out runs")
    if score is not None and name == JOINT:
        rates = estimator.stage_scores(test.X, test.y)
        scored += (f", false alarms on {100 * rates['false_alarm_rate']:.1f} % of healthy "
                   f"joints (set: {100 * estimator.false_alarm_rate:g} %)")
    metadata = {
        "dataset": str(Path(args.data).resolve()), "preset": meta["preset"],
        "protocol": dataset.protocol, "stage": meta["stage"], "motion": meta["motion"],
        "sampling": meta["sampling"],
        "fs": meta["fs"], "window": meta["window"], "stride": meta["stride"],
        "channels": meta["channels"], "labels": meta["labels"], "target": target,
        "model": name, "budget": args.budget, "seed": args.seed, "mode": args.mode,
        "runs": {"train": len(set(train.groups.tolist())), "test": len(set(test.groups.tolist()))},
        "n_train": len(train), "n_test": len(test), "fit_s": round(fit_s, 3),
        "test_score": score,
    }
    persist.save(estimator, args.output, metadata=metadata)
    print(f"fitted in {fit_s:.1f} s; {scored}; wrote {args.output}")
    return EXIT_OK


def _new_model(args, meta: dict):
    """(name, unfitted estimator, target) for the dataset described by ``meta``."""
    from .. import catalogue

    stage, channels = meta["stage"], meta["channels"]
    names = {1: catalogue.STAGE1_MODELS, 2: catalogue.STAGE2_MODELS}[stage]
    joint = stage == 1 and catalogue.reads_angles(meta["fs"], channels)
    extra = ((JOINT,) if joint else ()) + ((TWO_STAGE,) if stage == 1 else ())
    allowed = {n.lower(): n for n in names + extra}
    default = JOINT if joint else DEFAULT_MODELS[stage]
    name = allowed.get((args.model or default).lower())
    if name is None:
        raise ValueError(f"unknown model {args.model!r} for the stage-{stage} dataset "
                         f"{args.data} (preset {meta['preset']}); use one of "
                         f"{', '.join(allowed.values())}")
    if args.mode is not None and name != TWO_STAGE:
        raise ValueError(f"--mode applies to the {TWO_STAGE} model only, not {name}")
    if args.false_alarm is not None and name != JOINT:
        raise ValueError(f"--false-alarm-rate applies to the {JOINT} model only, not {name}")
    if name == JOINT:
        rate = {} if args.false_alarm is None else {"false_alarm_rate": args.false_alarm}
        return name, catalogue.make_diagnoser(fs=meta["fs"], channels=channels, **rate), \
            "fault_codes"
    settings = dict(fs=meta["fs"], n_steps=meta["window"], budget=args.budget, seed=args.seed,
                    channels=channels)
    if name == TWO_STAGE:
        return name, catalogue.make_two_stage(mode=args.mode or "paper", **settings), "fault_codes"
    return name, catalogue.make_model(stage, name, **settings), "labels"


def _show_progress(estimator, name: str) -> None:
    """Let the per-joint diagnoser show its feature extraction, and the skorch nets inside
    ``estimator`` print a line per epoch."""
    from skorch import NeuralNet

    if name == JOINT:
        estimator.set_params(verbose=1)
        return
    nets = [key for key, value in estimator.get_params().items() if isinstance(value, NeuralNet)]
    estimator.set_params(**{f"{key}__verbose": 1 for key in nets})


def _score_name(target: str) -> str:
    return "exact-match accuracy" if target == "fault_codes" else "accuracy"


# --- evaluate ---------------------------------------------------------------------------------


def _evaluate(args) -> int:
    from .. import persist
    from ..data import load
    from ..inference import input_spec

    manifest = persist.read_manifest(args.model)
    dataset = load(args.data)
    target = _check_fits(args, input_spec(args.model), manifest, dataset)
    trained_under = _check_protocol(args, manifest, dataset)
    estimator = load_model(args)
    part = dataset if args.split == "all" else dict(zip(("train", "test"),
                                                        dataset.train_test()))[args.split]
    if not len(part):
        raise ValueError(f"{args.data} has no {args.split} windows")
    results = (_two_stage_results if target == "fault_codes" else _label_results)(estimator, part)
    split = "all runs" if args.split == "all" else f"{args.split} split"
    print(f"{args.model} on {args.data} ({split}, {len(part)} windows of "
          f"{len(set(part.groups.tolist()))} runs, protocol {dataset.protocol})")
    if trained_under != dataset.protocol:
        print(f"CROSS-PROTOCOL: the model was trained under protocol {trained_under}, the "
              f"dataset follows {dataset.protocol}; these scores compare with neither "
              "protocol's own scores")
    print(results.pop("text"))
    if args.json:
        results = {"model": str(args.model), "data": str(args.data), "split": args.split,
                   "n_windows": len(part), "target": target, "protocol": dataset.protocol,
                   "model_protocol": trained_under, **results}
        write_json(args.json, results)
    return EXIT_OK


def _check_fits(args, spec, manifest: dict, dataset) -> str:
    """The model's target ("fault_codes" or "labels"), or a ValueError if it misfits the data."""
    from ..inference import InputSpec

    _, n_steps, n_channels = dataset.X.shape
    data_spec = InputSpec(float(dataset.meta["fs"]), n_steps, n_channels, dataset.channels)
    if (spec.n_steps, spec.n_channels) != (n_steps, n_channels) or (
            spec.fs is not None and abs(spec.fs - data_spec.fs) > 1e-9 * data_spec.fs) or (
            spec.channels is not None and spec.channels != data_spec.channels):
        raise ValueError(f"{args.model} does not fit {args.data}: the model reads "
                         f"{spec.describe()}, the dataset holds {data_spec.describe()}")
    described = manifest["estimator"]
    target = manifest["metadata"].get("target") or (
        "fault_codes" if "stage1_classes_" in described else "labels")
    learned = described.get("stage1_classes_" if target == "fault_codes" else "classes_") or []
    if any(isinstance(label, str) for label in learned):  # not a multilabel two-stage model
        unknown = [label for label in dataset.labels if label not in learned]
        if unknown:
            raise ValueError(f"{args.model} does not fit {args.data}: the dataset holds labels "
                             f"{', '.join(unknown)}, the model learned only "
                             f"{', '.join(map(str, learned))}")
    return target


def _check_protocol(args, manifest: dict, dataset) -> str:
    """The protocol the model was trained under (``ours`` when its manifest predates
    protocols); a ValueError if it is not the dataset's and ``--cross-protocol`` is not set."""
    trained_under = manifest["metadata"].get("protocol", "ours")
    if trained_under != dataset.protocol and not args.cross_protocol:
        raise ValueError(
            f"{args.model} was trained under protocol {trained_under}, {args.data} follows "
            f"protocol {dataset.protocol}: scores across protocols are not comparable (the "
            "paper's splits windows of one run, ours splits runs); pass --cross-protocol to "
            "score it anyway")
    return trained_under


def _label_results(estimator, part) -> dict:
    """Accuracy, per-label precision/recall/F1 and confusion of a label classifier."""
    predicted = estimator.predict(part.X)
    return _label_scores(part.y_label, predicted, part.labels, "accuracy")


def _two_stage_results(estimator, part) -> dict:
    """Both stages' scores, per-joint accuracy, and the stage-1 label and fault-type tables;
    for a per-joint diagnoser also false alarms, widths and detection curves."""
    import numpy as np

    from .. import labels
    from ..metrics import finite_or_none, interval_scores, joint_scores, width_error_mm

    predicted = estimator.predict(part.X)
    scores = joint_scores(predicted, part.y)
    ranges = {name: score["interval"]
              for name, score in interval_scores(predicted, part.y, part.groups).items()}
    per_joint = (predicted == part.y).mean(axis=0)
    stage1 = _label_scores(part.y_label, _stage1_labels(predicted > 0), part.labels,
                           "stage-1 label accuracy")
    stage1_text = stage1.pop("text")
    names = [fault.short for fault in labels.FAULT_TYPES]
    codes = np.arange(labels.N_FAULT_TYPES)
    fault_matrix = _confusion(part.y.ravel(), predicted.ravel(), codes)
    def within(name: str) -> str:
        low, high = ranges[name]
        return f"[{low:.3f}, {high:.3f}]"

    lines = [
        f"5-95 % ranges in brackets: over the {len(set(part.groups.tolist()))} runs resampled",
        f"exact-match accuracy (all six joints right) {scores['exact_match']:.3f} "
        f"{within('exact_match')}",
        f"per-joint accuracy {scores['joint']:.3f} {within('joint')}:  "
        + "  ".join(f"J{j + 1} {a:.3f}" for j, a in enumerate(per_joint)),
        f"false alarms on {100 * scores['false_alarm_rate']:.2f} % of healthy joints "
        f"{within('false_alarm_rate')}, {100 * scores['detection_rate']:.1f} % of faulty joints "
        f"detected, {100 * scores['not_observable']:.1f} % not observable",
        f"fault type right on {scores['stage2']:.3f} {within('stage2')} of the detected faulty "
        f"joints",
    ]
    results = {"accuracy": scores["exact_match"], "stage_scores": scores, "ranges": ranges,
               "per_joint_accuracy": per_joint.tolist()}
    if hasattr(estimator, "predict_width") and getattr(estimator, "sizer_", None) is not None:
        width, _ = estimator.predict_width(part.X)
        error = width_error_mm(width, part.defect_width, (predicted > 0) & (part.y > 0))
        results["width_mae_mm"] = finite_or_none(error)
        lines.append("defect width: no detected fault" if np.isnan(error) else
                     f"defect width: mean absolute error {error:.3f} mm on the detected faults")
    curves = _curves(predicted, part)
    if curves is not None:
        results["detection"], text = curves
        lines.append(text)
    lines += [stage1_text,
              "fault types over all (window, joint) pairs (rows: true, columns: predicted)",
              _matrix_text(names, fault_matrix)]
    return results | {"stage1": stage1,
                      "fault_confusion": {"labels": names, "matrix": fault_matrix.tolist()},
                      "text": "\n".join(lines)}


def _curves(predicted, part):
    """Detection-curve summary (JSON, text) of the part's faulty joints, None if none."""
    from ..metrics import detection_curves

    if not (part.y > 0).any():
        return None
    curves = detection_curves(predicted, part.y, part.defect_width, part.groups)
    rows = [f"{name:<8}{c.n_faults:>8}{100 * c.pod:>9.1f}%  {c.a90_text()}"
            for name, c in curves.items() if c.n_faults]
    text = "\n".join(["detection against defect width, one window each (a90: width found 90 % "
                      "of the time [mm], 5-95 % over resampled runs)",
                      f"{'':<8}{'faults':>8}{'found':>10}  a90"] + rows)
    summary = {name: {"n_faults": c.n_faults, "pod": c.pod, "a90_mm": c.a90_mm,
                      "a90_interval_mm": list(c.a90_interval_mm), "bins": c.bins}
               for name, c in curves.items() if c.n_faults}
    return summary, text


def _stage1_labels(masks):
    """Table 3 label of each predicted set of faulty joints (n, 6), OTHER_LABEL where none."""
    import numpy as np

    from .. import labels

    table = labels.label_to_mask(labels.ALL_LABELS)
    matches = (masks[:, None, :] == table).all(axis=-1)
    return np.where(matches.any(axis=1), np.asarray(labels.ALL_LABELS)[matches.argmax(axis=1)],
                    OTHER_LABEL)


def _label_scores(truth, predicted, order, what: str) -> dict:
    from sklearn.metrics import accuracy_score, classification_report

    names = list(order) + sorted(set(map(str, predicted)) - set(order))
    matrix = _confusion(truth, predicted, names)
    text = "\n".join([
        f"{what} {accuracy_score(truth, predicted):.3f}",
        classification_report(truth, predicted, labels=names, digits=3, zero_division=0),
        "confusion matrix (rows: true, columns: predicted)",
        _matrix_text(names, matrix),
    ])
    report = classification_report(truth, predicted, labels=names, zero_division=0,
                                   output_dict=True)
    return {"accuracy": float(accuracy_score(truth, predicted)), "report": report,
            "confusion": {"labels": names, "matrix": matrix.tolist()}, "text": text}


def _confusion(truth, predicted, names):
    from sklearn.metrics import confusion_matrix

    return confusion_matrix(truth, predicted, labels=names)


def _matrix_text(names, matrix) -> str:
    width = max(6, *(len(str(name)) + 1 for name in names), len(str(matrix.max())) + 1)
    lines = [" " * width + "".join(f"{name:>{width}}" for name in names)]
    lines += [f"{name:<{width}}" + "".join(f"{count:>{width}}" for count in row)
              for name, row in zip(names, matrix)]
    return "\n".join(lines)


# --- diagnose ---------------------------------------------------------------------------------


def _diagnose(args) -> int:
    if args.recording is not None:
        return diagnose_recording(args)
    from ..inference import diagnose_run, input_spec
    from ..plant.signals_io import read_signals

    if args.model is None:
        args.usage_error("--model is required (except with --recording)")
    spec = input_spec(args.model)
    if args.signals is not None:
        given = [flag for flag, value in (("--duration", args.duration), ("--seed", args.seed),
                                          ("--noise", args.noise), ("--width", args.width))
                 if value is not None]
        if given:
            args.usage_error(f"{', '.join(given)} describe a simulated run, not --signals")
        signals, truth = read_signals(args.signals), None
        source = args.signals
    else:
        signals, truth = _simulated(args, spec)
        source = f"simulated {program_name(args)}, faults {args.fault}"
    angles = None if "q" in signals.meta.get("missing", ()) else signals.q
    stride = None if args.stride is None else seconds_as_samples(
        "--stride", args.stride, spec.fs or signals.fs, signals.t[-1] - signals.t[0], "the run")
    with in_flag_words():
        diagnosis = diagnose_run(args.model, signals.acc, signals.fs, stride=stride, q=angles,
                                 allow_version_mismatch=args.allow_version_mismatch)
    print(f"{args.model} ({spec.describe()}) on {source}: "
          f"{len(signals.t)} samples at {signals.fs:g} Hz ({signals.t[-1] - signals.t[0]:g} s)")
    print(diagnosis.describe(truth))
    if args.json:
        content = {"model": str(args.model), "source": str(source), "fs": signals.fs,
                   "truth": None if truth is None else truth.tolist(), **diagnosis.as_dict()}
        write_json(args.json, content)
    return EXIT_OK


def _simulated(args, spec):
    """A run of the scenario of ``args`` at the model's rate, and its fault codes."""
    import numpy as np

    from ..data import SAMPLINGS
    from ..data.programs import program_cycle_s, program_source
    from ..plant import Scenario, simulate

    if spec.fs is None:
        raise ValueError(f"{args.model} records no sampling rate to simulate at; "
                         f"give --signals RUN.csv")
    # The data presets' rates are simulated as gluondiag.data does (the paper's 100 Hz at
    # 2 kHz, point sampled by cut_windows, the sensor noise drawn at 100 Hz).
    sampling = next((s for s in SAMPLINGS.values() if s.fs == spec.fs), None)
    # Six consecutive windows (the evidence a per-joint diagnoser combines), a cycle at least.
    program = run_program(args)
    cycle_s = program_cycle_s(program_source(program).config) / args.speed_override
    default_s = max(DIAGNOSE_WINDOWS * spec.n_steps / spec.fs, np.nan_to_num(cycle_s))
    scenario = Scenario(
        motion=program, speed_override=args.speed_override,
        payload_kg=args.payload, faults=args.fault,
        duration=default_s - 1.0 / spec.fs if args.duration is None else args.duration,
        defect_width=DEFAULT_DEFECT_WIDTH_M if args.width is None else args.width,
        noise_std=0.02 if args.noise is None else args.noise,
        seed=0 if args.seed is None else args.seed,
        **({"fs": spec.fs} if sampling is None else sampling.simulation_settings()))
    truth = scenario.fault_vector()
    return simulate(scenario), truth


# --- parsers ----------------------------------------------------------------------------------


def register(commands) -> None:
    """Add the commands to the ``gluondiag`` subparsers."""
    _register_train(commands)
    _register_evaluate(commands)
    _register_diagnose(commands)


def _register_train(commands) -> None:
    train = commands.add_parser(
        "train", help="fit a model on a stored dataset and save it as an artifact",
        description="Fit a model on the training runs of a dataset (gluondiag dataset), score "
        "it on the held-out test runs and save it with gluondiag.persist. Stage-1 datasets "
        "(presets sf, mf) train a per-joint diagnoser on the per-joint fault codes by "
        "default: with the joint angles at 10 kHz (cycle or physical sampling) the order-"
        "tracking diagnoser (detection at a set false-alarm rate, fault type, defect width), "
        "otherwise the paper's two stages; stage-2 datasets (jf-sf, jf-mf) the DCNN on the JF "
        "labels. The models of gluondiag.catalogue learn the dataset's labels.",
        epilog="examples: gluondiag train data/sf_m1 -o sf.zip; "
        "gluondiag train data/sf_m1 -o sf_paper.zip --model two-stage --budget small; "
        "gluondiag train data/sf_m1 -o sf_svm.zip --model SVM; "
        "gluondiag train data/jfsf_m1 -o jf.zip --model Envelope")
    train.add_argument("data", help="dataset directory")
    train.add_argument("-o", "--output", required=True, help="artifact file to write (.zip)")
    train.add_argument("--model", help=f"{JOINT} (default for stage-1 data with the joint "
                       f"angles at 10 kHz: per-joint order tracking), {TWO_STAGE} (the paper's "
                       "LSTM then DCNN; default for stage-1 data without angles), DCNN (default "
                       "for stage-2 data), or another model of gluondiag.catalogue for "
                       "the dataset's stage, e.g. LSTM, SVM, NBC (an unknown name lists them)")
    train.add_argument("--budget", choices=("tiny", "small", "paper"), default="small",
                       help="training budget of the nets: tiny (2 epochs), small (default), "
                       "paper (the paper's settings)")
    train.add_argument("--seed", type=int, default=0, help="seed of the nets and baselines")
    train.add_argument("--mode", choices=("paper", "multilabel"),
                       help=f"{TWO_STAGE} stage 1: paper (Table 3 labels, default) or "
                       "multilabel (one decision per joint, any combination)")
    train.add_argument("--false-alarm-rate", dest="false_alarm", type=float, metavar="RATE",
                       help=f"{JOINT}: share of healthy joints allowed to be called faulty "
                       f"(default {DEFAULT_FALSE_ALARM_RATE:g}), as diagnose --recording's")
    add_renamed(train, "--false-alarm", "--false-alarm-rate", dest="false_alarm", type=float)
    train.add_argument("-q", "--quiet", action="store_true",
                       help="no epoch lines of the nets, no progress bar")
    train.set_defaults(run=_train)


def _register_evaluate(commands) -> None:
    evaluate = commands.add_parser(
        "evaluate", help="score a saved model on a dataset",
        description="Accuracy, per-label precision/recall/F1 and the confusion matrix of a "
        "saved model on a dataset's split; for a two-stage model also the exact-match and "
        "per-joint accuracy, stage-1 label accuracy and stage 2's accuracy. A model trained "
        "on other windows (rate, length, channels) or labels than the dataset's is refused, "
        "and so is one trained under another protocol unless --cross-protocol is given.",
        epilog="example: gluondiag evaluate --model sf.zip data/sf_m2 --split all "
        "--json sf_on_m2.json")
    evaluate.add_argument("--model", required=True, help="artifact file (gluondiag train)")
    add_version_option(evaluate)
    evaluate.add_argument("data", help="dataset directory")
    evaluate.add_argument("--split", choices=SPLITS, default="test",
                          help="the runs scored (default test; all: the whole dataset)")
    evaluate.add_argument("--json", help="also write the scores to this JSON file")
    evaluate.add_argument("--cross-protocol", action="store_true",
                          help="score a model trained under one protocol (ours, paper) on a "
                          "dataset of the other, marked as such (refused without it)")
    evaluate.set_defaults(run=_evaluate)


def _register_diagnose(commands) -> None:
    diagnose = commands.add_parser(
        "diagnose", help="diagnose a run, recorded or simulated, joint by joint",
        description="Cut a run's signals (the six accelerometers, and the joint angles where "
        "the model reads them) into the model's windows, point sampling them down to its "
        "rate, diagnose each window and combine them per joint: the per-joint diagnoser "
        "combines the evidence of consecutive windows into one verdict at its false-alarm "
        "rate (with the probability of a defect and its width), other models' windows vote "
        "(the most frequent fault type, with the share of windows agreeing). The run is a CSV "
        "(gluondiag simulate -o) or is simulated at the model's rate, then printed beside "
        "the truth.",
        epilog="examples: gluondiag diagnose --model sf.zip --motion 1 --fault 3=IF; "
        "gluondiag diagnose --model sf.zip --motion cell7.csv --speed-override 0.6 --fault "
        "2=OFY; "
        "gluondiag diagnose --model sf.zip --signals run.csv; "
        "gluondiag diagnose --recording 105.mat --healthy 97.mat; "
        "gluondiag diagnose --recording OuterRaceFault_vload_1.mat (against its own background)")
    diagnose.add_argument("--model", help="artifact file (gluondiag train; with --recording: "
                          "a bearing diagnoser saved by --save-model)")
    add_version_option(diagnose)
    run = diagnose.add_mutually_exclusive_group(required=True)
    run.add_argument("--signals", metavar="RUN", help="signals file: a CSV of gluondiag simulate "
                     "-o or fmpy simulate --output-file, or an .npz (time, acc[1..6], ...)")
    run.add_argument("--fault", help="simulate a run with these faults, e.g. 3=IF or "
                     "2=OFY,3=JF4 (Norm: healthy)")
    add_program_options(diagnose)
    diagnose.add_argument("--duration", type=float,
                          help="simulated time [s] (default: six windows, at least one motion "
                          "cycle)")
    diagnose.add_argument("--seed", type=int, help="seed of the simulated run (default 0)")
    diagnose.add_argument("--noise", type=float,
                          help="accelerometer noise rms [m/s²] (default 0.02)")
    diagnose.add_argument("--width", type=float,
                          help=f"defect width [m] (default {DEFAULT_DEFECT_WIDTH_M})")
    diagnose.add_argument("--stride", type=float, metavar="S",
                          help="window start-to-start distance [s] "
                          "(default: one window for a model that combines evidence, else a "
                          "tenth of one)")
    diagnose.add_argument("--json", metavar="FILE",
                          help="also write the diagnosis (per window and per joint) as JSON")
    add_recording_options(diagnose, run)
    diagnose.set_defaults(run=_diagnose, usage_error=diagnose.error)
