"""``gluondiag diagnose --recording``: one bearing's recording, physics only."""

from __future__ import annotations

import argparse

from ..bearing import BEARINGS
from .common import EXIT_OK, write_json

DEFAULT_WINDOW_S = 1.0
WINDOW_REVOLUTIONS = 20.0  # a window turns the shaft at least this much (twice min_revolutions)
DEFAULT_BAND_HZ = (2000.0, 5000.0)
KURTOGRAM = "kurtogram"


def add_recording_options(parser, run_group) -> None:
    """The options of a recorded bearing (``run_group``: the choice of what to diagnose)."""
    run_group.add_argument("--recording", metavar="FILE",
                           help="a bearing's recording (CWRU .mat, CSV, NPZ, WAV) to diagnose "
                           "physics only, against --healthy")
    parser.add_argument("--healthy", metavar="FILE",
                        help="with --recording: a recording of the same bearing in health, "
                        "whose windows set the thresholds (or --model, a diagnoser saved "
                        "with --save-model)")
    parser.add_argument("--save-model", metavar="FILE",
                        help="with --recording --healthy: save the fitted bearing diagnoser "
                        "as an artifact, for --model next time")
    parser.add_argument("--channel", help="with --recording: the vibration channel (default: "
                        "the first; CWRU: DE, FE, BA)")
    parser.add_argument("--rpm", type=float, help="with --recording: constant shaft speed "
                        "(not needed for a CWRU file)")
    parser.add_argument("--fs", type=float, help="with --recording: sampling rate [Hz] where "
                        "the file does not give it")
    parser.add_argument("--bearing", choices=sorted(BEARINGS), default="6205-2RS",
                        help="with --recording: the bearing's geometry (default 6205-2RS)")
    parser.add_argument("--band", type=_band, default=DEFAULT_BAND_HZ,
                        metavar="LOW,HIGH|kurtogram",
                        help="with --recording: resonance band [Hz] (default 2000,5000), or "
                        "'kurtogram': the recording's most impulsive band "
                        "(gluondiag.features.resonance_band)")
    parser.add_argument("--window", type=float, metavar="S",
                        help="with --recording: window length [s] (default 1, or as long as "
                        f"{WINDOW_REVOLUTIONS:g} revolutions of the healthy recording's shaft "
                        "where it turns slower)"),
    parser.add_argument("--false-alarm-rate", type=float, default=0.01,
                        help="with --recording: share of healthy windows called faulty "
                        "(default 0.01)")


def diagnose_recording(args) -> int:
    """Fit a ``BearingDiagnoser`` on the healthy recording (or load a saved one) and judge
    the other one."""
    import numpy as np

    from ..recordings import read_recording

    if (args.healthy is None) == (args.model is None):
        args.usage_error("--recording needs --healthy FILE (a recording of the same bearing "
                         "in health, whose windows set the thresholds: physics only) or "
                         "--model FILE (a diagnoser saved with --save-model), one of them")
    speed = {"fs": args.fs, "rpm": args.rpm}
    recording = read_recording(args.recording, **speed)
    channel = args.channel or recording.channels[0]
    if args.model is not None:
        if args.band == KURTOGRAM:
            args.usage_error("--band kurtogram fits the diagnoser in the recording's band: "
                             "give --healthy, not --model (a saved diagnoser keeps its band)")
        model, baseline = _saved_diagnoser(args.model, recording.fs), args.model
        if args.window is not None and not np.isclose(args.window * model.fs,
                                                      model.n_features_in_):
            args.usage_error(f"{args.model} reads windows of "
                             f"{model.n_features_in_ / model.fs:g} s: leave --window out")
    else:
        model, baseline = _fitted_diagnoser(args, recording, channel, speed), args.healthy
    window_s = model.n_features_in_ / model.fs
    verdict = model.verdict(recording.windows(window_s, channel))
    label = recording.label
    known = (f" (file label: {label['fault']}, {label['diameter_m'] * 1e3:.3f} mm, "
             f"{label['load_hp']} hp)" if label else "")
    print(f"{args.recording}, channel {channel}, {recording.duration_s:.1f} s at "
          f"{recording.fs:g} Hz, shaft {60 * recording.speed_hz:.0f} rpm{known}")
    print(f"thresholds from {model.n_healthy_} windows of {baseline}: a location is shown "
          f"above {verdict.threshold:.2f}")
    print(f"verdict: {verdict.label} from {verdict.n_windows} windows of {window_s:g} s")
    for name, z in verdict.z.items():
        print(f"  {name:<10} z {z:7.2f}  p {verdict.p[name]:.2g}"
              + (f"  unreadable: {verdict.unreadable[name]}" if name in verdict.unreadable
                 else ""))
    if args.json:
        write_json(args.json, {"recording": str(args.recording), "healthy": str(baseline),
                                "channel": channel, "label": label, "verdict": verdict.label,
                                "locations": list(verdict.locations), "z": verdict.z,
                                "p": verdict.p, "threshold": verdict.threshold,
                                "unreadable": verdict.unreadable,
                                "n_windows": verdict.n_windows})
    return EXIT_OK


def _fitted_diagnoser(args, recording, channel: str, speed: dict):
    """A ``BearingDiagnoser`` fitted on ``--healthy`` in the band asked (``kurtogram``: the
    recording's most impulsive), in windows of ``--window`` (default: 1 s, or
    ``WINDOW_REVOLUTIONS`` of a slower shaft), saved with ``--save-model``."""
    import numpy as np

    from ..pipeline import BearingDiagnoser
    from ..recordings import read_recording

    healthy = read_recording(args.healthy, **speed)
    if not np.isclose(healthy.fs, recording.fs, rtol=1e-6):
        raise ValueError(f"{args.healthy} is sampled at {healthy.fs:g} Hz and "
                         f"{args.recording} at {recording.fs:g} Hz: give recordings at one rate")
    band = args.band
    if band == DEFAULT_BAND_HZ and band[1] >= recording.fs / 2:
        raise ValueError(f"the default band {band[0]:g}-{band[1]:g} Hz does not fit below the "
                         f"Nyquist frequency of {args.recording} ({recording.fs / 2:g} Hz): "
                         "give --band LOW,HIGH below it, or --band kurtogram")
    if band == KURTOGRAM:
        from ..features.spectral_kurtosis import resonance_band

        band = resonance_band(recording.channel(channel), recording.fs)
        print(f"band from the kurtogram of {args.recording}: {band[0]:g}-{band[1]:g} Hz")
    window_s = args.window
    if window_s is None:
        window_s = max(DEFAULT_WINDOW_S, WINDOW_REVOLUTIONS / healthy.speed_hz)
        if window_s > DEFAULT_WINDOW_S:
            print(f"windows of {window_s:.3g} s: {WINDOW_REVOLUTIONS:g} revolutions of the "
                  f"shaft at {60 * healthy.speed_hz:.0f} rpm")
    model = BearingDiagnoser(fs=recording.fs, bearing=BEARINGS[args.bearing], band=band,
                             false_alarm_rate=args.false_alarm_rate)
    model.fit(healthy.windows(window_s, channel))
    if args.save_model:
        from .. import persist

        persist.save(model, args.save_model, metadata={"healthy": str(args.healthy),
                                                       "channel": channel})
        print(f"saved the diagnoser to {args.save_model}")
    return model


def _saved_diagnoser(path, fs: float):
    """A ``BearingDiagnoser`` artifact fitted at the recording's rate."""
    from .. import persist
    from ..pipeline import BearingDiagnoser

    model = persist.load(path)
    if not isinstance(model, BearingDiagnoser):
        raise ValueError(f"{path} holds a {type(model).__name__}, not a BearingDiagnoser: "
                         "save one with --recording ... --healthy ... --save-model")
    if not abs(model.fs - fs) <= 1e-6 * fs:
        raise ValueError(f"{path} was fitted at {model.fs:g} Hz and the recording is sampled "
                         f"at {fs:g} Hz")
    return model


def _band(text: str):
    if text.strip().lower() == KURTOGRAM:
        return KURTOGRAM
    try:
        low, high = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"give LOW,HIGH in Hz or 'kurtogram', got "
                                         f"{text!r}") from None
    return low, high
