"""``gluondiag diagnose --recording``: one bearing's recording, physics only."""

from __future__ import annotations

import argparse
import math

from ..recording_diagnosis import DEFAULT_BAND_HZ, DEFAULT_FALSE_ALARM_RATE, KURTOGRAM
from .common import EXIT_OK, load_model, write_json

RECORDING_FLAGS = {"fs": "--fs", "rpm": "--rpm", "speed": "--rpm (its constant speed)",
                   "channels": "--channel", "window": "--window", "band": "--band"}
"""The flags that give what a recording's reader or windows ask for (``RecordingError``)."""
HEALTHY_FLAGS = {**RECORDING_FLAGS, "fs": "--healthy-fs", "rpm": "--healthy-rpm",
                 "speed": "--healthy-rpm (its constant speed)"}


def add_recording_options(parser, run_group) -> None:
    """The options of a recorded bearing (``run_group``: the choice of what to diagnose)."""
    run_group.add_argument("--recording", metavar="FILE",
                           help="a bearing's recording (CWRU or MFPT .mat, any .mat of "
                           "numeric vectors, CSV, NPZ, WAV) to diagnose physics only: against "
                           "--healthy, by --model, or with neither against its own background")
    parser.add_argument("--healthy", metavar="FILE",
                        help="with --recording: a recording of the same bearing in health, "
                        "whose windows set the thresholds (its own rate and speed: "
                        "--healthy-fs, --healthy-rpm)")
    parser.add_argument("--save-model", metavar="FILE",
                        help="with --recording: save the bearing diagnoser it fitted as an "
                        "artifact, for --model next time")
    parser.add_argument("--channel", help="with --recording: the vibration channel (default: "
                        "the first; CWRU: DE, FE, BA; MFPT: gs), the healthy recording's too")
    parser.add_argument("--rpm", type=float, help="with --recording: its constant shaft speed "
                        "where the file does not say it (a CWRU file without RPM, CSV, NPZ, "
                        "WAV)")
    parser.add_argument("--fs", type=float, help="with --recording: its sampling rate [Hz] "
                        "where the file does not say it (a rate a file or a data set's table "
                        "gives is never overridden: a contradicting one is refused)")
    parser.add_argument("--healthy-rpm", type=float, help="with --healthy: its shaft speed, "
                        "where its file does not say it")
    parser.add_argument("--healthy-fs", type=float, help="with --healthy: its sampling rate "
                        "[Hz], where its file does not say it")
    parser.add_argument("--bearing", metavar="NAME|d,D,Z[,ALPHA]",
                        help="with --recording: the bearing, by name (gluondiag.bearing."
                        "BEARINGS: 6205-2RS, 6203-2RS, NICE) or dimensions: ball and pitch "
                        "diameter [mm], number of balls, contact angle [deg] (default: the "
                        "data set's bearing beside the channel, else 6205-2RS)")
    parser.add_argument("--other-bearing", action="append", metavar="NAME|d,D,Z[,ALPHA]",
                        help="with --recording: another bearing on the same shaft, whose lines "
                        "the sensor hears too and the diagnosis leaves out; repeat for more "
                        "(default: the data set's rig, e.g. CWRU's other end)")
    parser.add_argument("--band", type=_band, default=DEFAULT_BAND_HZ,
                        metavar="LOW,HIGH|kurtogram",
                        help="with --recording: resonance band [Hz] (default 2000,5000), or "
                        "'kurtogram': the recording's most impulsive band "
                        "(gluondiag.features.resonance_band)")
    parser.add_argument("--window", type=float, metavar="S",
                        help="with --recording: window length [s] (default 1, or as long as "
                        "20 revolutions of the slowest shaft)")
    parser.add_argument("--false-alarm-rate", type=float, default=DEFAULT_FALSE_ALARM_RATE,
                        help="with --recording: share of healthy records called faulty "
                        f"(default {DEFAULT_FALSE_ALARM_RATE:g})")


def diagnose_recording(args) -> int:
    """Read the recording (and the healthy one) each with its own rate and speed, diagnose it
    (:func:`gluondiag.recording_diagnosis.diagnose_recording`) and print the verdict."""
    from ..recordings import RecordingError

    if args.healthy is not None and args.model is not None:
        args.usage_error("give --healthy FILE (a recording of the same bearing in health) or "
                         "--model FILE (a diagnoser saved with --save-model), not both")
    given = [flag for flag, value in (("--healthy-fs", args.healthy_fs),
                                      ("--healthy-rpm", args.healthy_rpm)) if value is not None]
    if given and args.healthy is None:
        args.usage_error(f"{' and '.join(given)} describe --healthy FILE, which is not given")
    if args.window is not None and not args.window > 0:
        args.usage_error(f"--window must be a positive number of seconds, got {args.window:g}")
    try:
        diagnosis, recording = _diagnosis(args)
    except RecordingError as error:
        raise ValueError(error.worded(RECORDING_FLAGS)) from None
    _report(args, diagnosis, recording)
    return EXIT_OK


def _diagnosis(args):
    """The recording read and judged; a RecordingError names the recording's flags (the
    healthy file's are named where its reading fails)."""
    from ..bearing import parse_bearing
    from ..recording_diagnosis import diagnose_recording as diagnose
    from ..recordings import RecordingError, read_recording

    recording = read_recording(args.recording, fs=args.fs, rpm=args.rpm)
    channel = args.channel or recording.channels[0]
    bearing = _parsed(parse_bearing, "--bearing", args.bearing) if args.bearing else None
    others = ([_parsed(parse_bearing, "--other-bearing", text) for text in args.other_bearing]
              if args.other_bearing else None)
    healthy = model = None
    if args.healthy is not None:
        try:
            healthy = read_recording(args.healthy, fs=args.healthy_fs, rpm=args.healthy_rpm)
        except RecordingError as error:
            raise ValueError(error.worded(HEALTHY_FLAGS)) from None
    if args.model is not None:
        if bearing is not None or others is not None:
            args.usage_error("a saved diagnoser keeps its bearings: leave --bearing and "
                             "--other-bearing out with --model")
        model = _saved_diagnoser(args)
    diagnosis = diagnose(recording, channel=channel, healthy=healthy, model=model,
                         bearing=bearing, other_bearings=others, band=args.band,
                         window_s=args.window, false_alarm_rate=args.false_alarm_rate)
    if args.save_model:
        from .. import persist

        persist.save(diagnosis.model, args.save_model,
                     metadata={"healthy": str(args.healthy), "channel": channel})
        print(f"saved the diagnoser to {args.save_model}")
    return diagnosis, recording


def _report(args, diagnosis, recording) -> None:
    verdict, model = diagnosis.verdict, diagnosis.model
    known = recording.label.describe()
    print(f"{args.recording}, channel {diagnosis.channel}, {recording.duration_s:.1f} s at "
          f"{recording.fs:g} Hz ({recording.origin.get('fs', 'given')}), shaft "
          f"{60 * recording.speed_hz:.0f} rpm ({recording.origin.get('speed', 'given')})"
          + (f"; file label: {known}" if known else ""))
    bearing = model.bearing.name if model.bearing is not None else "6205-2RS"
    others = ", ".join(other.name for other in model.other_bearings)
    print(f"bearing {bearing}" + (f", its lines read apart from {others}'s" if others else ""))
    if args.model is not None:
        print(f"the diagnoser saved in {args.model}")
    for note in diagnosis.notes:
        print(note)
    print(f"thresholds from {diagnosis.reference}: a location is shown above "
          f"{verdict.threshold:.2f}")
    print(f"verdict: {verdict.label} from {verdict.n_windows} windows of "
          f"{diagnosis.window_s:.3g} s")
    for name, z in verdict.z.items():
        after = verdict.z_after[name]
        after_text = f"z {after:.2f}" if math.isfinite(after) else "nothing left to read"
        second = ("" if not verdict.locations or name == verdict.locations[0]
                  else f"  once {verdict.locations[0]}'s lines are out: {after_text}")
        print(f"  {name:<10} z {z:7.2f}  p {verdict.p[name]:.2g}" + second
              + (f"  unreadable: {verdict.unreadable[name]}" if name in verdict.unreadable
                 else ""))
    if args.json:
        write_json(args.json, {
            "recording": str(args.recording), "reference": diagnosis.reference,
            "healthy": None if args.healthy is None else str(args.healthy),
            "channel": diagnosis.channel, "fs": diagnosis.fs, "window_s": diagnosis.window_s,
            "label": _label_json(recording.label), "verdict": verdict.label,
            "locations": list(verdict.locations), "z": verdict.z, "z_after": verdict.z_after,
            "p": verdict.p, "statistics": verdict.statistics, "threshold": verdict.threshold,
            "unreadable": verdict.unreadable, "n_windows": verdict.n_windows,
            "notes": list(diagnosis.notes)})


def _parsed(parse, flag: str, text: str):
    try:
        return parse(text)
    except ValueError as error:
        raise ValueError(f"{flag}: {error}") from None


def _label_json(label) -> dict:
    from dataclasses import asdict

    return {key: value for key, value in asdict(label).items() if value is not None}


def _saved_diagnoser(args):
    """The ``BearingDiagnoser`` artifact of ``--model``."""
    from ..pipeline import BearingDiagnoser

    model = load_model(args)
    if not isinstance(model, BearingDiagnoser):
        raise ValueError(f"{args.model} holds a {type(model).__name__}, not a BearingDiagnoser: "
                         "save one with --recording ... --save-model")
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
