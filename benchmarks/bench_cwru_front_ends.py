"""The field's front ends tried on the real CWRU records, physics only (issue "Real bearings",
item 3): which resonance band and which pre-processing the bearing diagnoser reads best.

Run by hand (seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru_front_ends.py [--cwru ../shared/cwru] [--json out.json]

Each front end is the same ``BearingDiagnoser`` (the rig's bearings, the other one's lines left
out), fitted on the normal record's windows in its band and judging every fault record:

- ``fixed band``: 2-5 kHz, the diagnoser's default;
- ``kurtogram band``: per record, its most impulsive band
  (:func:`gluondiag.features.resonance_band`: the fast kurtogram's grid, levels 0-4, 300 Hz
  to 0.9 × Nyquist, at least two frequency bins wide), the healthy model fitted in that band;
- ``whole band``: 300 Hz to 0.9 × Nyquist, no choice at all;
- ``pre-whitened, whole band`` and ``pre-whitened, fixed band``: cepstral pre-whitening of
  each record first (its spectrum's magnitude set to one, the phase kept: Randall and
  Sawalhi, 2011), which levels the resonances and removes the discrete lines.

For each: the races and the ball named on the drive end (the outer race at 0.007 and
0.021 in), the fan end's healthy 6203 flagged on its own channel, and the normal record's
halves (each judged by a model fitted on the other).
"""

from __future__ import annotations

import time

import numpy as np
from scipy import fft

from cwru_options import cwru_parser, finish
from gluondiag.experiments.real_report import names_label
from gluondiag.features import resonance_band
from gluondiag.pipeline import BearingDiagnoser
from gluondiag.pipeline.bearing_diagnoser import DEFAULT_BAND_HZ
from gluondiag.recordings import read_recording, rig_bearings
from gluondiag.recordings.cwru import SHARED_RECORDS as CWRU_RECORDS
from gluondiag.recordings.recording import Recording

WINDOW_S = 1.0
FIXED_BAND = DEFAULT_BAND_HZ
WHOLE_BAND = (300.0, 5400.0)
ODD_CELL = ("outer race", 0.014)   # 197-200: the inner race's lines, not the outer race's


def prewhitened(recording: Recording, channel: str) -> Recording:
    """The recording with ``channel`` cepstrally pre-whitened: ifft(X / |X|)."""
    x = recording.channel(channel)
    spectrum = fft.rfft(x - x.mean())
    magnitude = np.maximum(np.abs(spectrum), 1e-12 * np.abs(spectrum).max())
    signals = recording.signals.copy()
    signals[:, recording.channels.index(channel)] = fft.irfft(spectrum / magnitude, n=x.size)
    return Recording(signals, recording.channels, recording.fs, recording.shaft_angle,
                     recording.label, recording.source)


def front_ends():
    """Name -> (pre-processing, band of a recording's channel)."""
    def fixed(band):
        return lambda x, fs: band

    def keep(recording, channel):
        return recording

    return {"fixed band": (keep, fixed(FIXED_BAND)),
            "kurtogram band": (keep, resonance_band),
            "whole band": (keep, fixed(WHOLE_BAND)),
            "pre-whitened, whole band": (prewhitened, fixed(WHOLE_BAND)),
            "pre-whitened, fixed band": (prewhitened, fixed(FIXED_BAND))}


def judge(records: dict, channel: str, prepare, choose_band) -> dict:
    """Verdicts of every fault record (file -> label) and of the normal record's halves."""
    normal = prepare(records[97], channel)
    healthy = normal.windows(WINDOW_S, channel)
    models = {}

    def model_for(band):
        if band not in models:
            models[band] = BearingDiagnoser(fs=normal.fs, band=band,
                                            **rig_bearings(channel)).fit(healthy)
        return models[band]

    verdicts, bands = {}, {}
    for number, recording in records.items():
        if number == 97:
            continue
        prepared = prepare(recording, channel)
        bands[number] = choose_band(prepared.channel(channel), prepared.fs)
        verdicts[number] = model_for(bands[number]).verdict(prepared.windows(WINDOW_S,
                                                                             channel))
    band = choose_band(normal.channel(channel), normal.fs)
    half = len(healthy) // 2
    halves = [BearingDiagnoser(fs=normal.fs, band=band, **rig_bearings(channel)).fit(
        healthy[fit]).verdict(healthy[test]).label
        for fit, test in ((slice(half, None), slice(None, half)),
                          (slice(None, half), slice(half, None)))]
    return {"verdicts": verdicts, "bands": bands, "halves": halves}


def main() -> None:
    args = cwru_parser(__doc__).parse_args()
    started = time.perf_counter()
    records = {n: read_recording(args.cwru / f"{n}.mat") for n in CWRU_RECORDS
               if (args.cwru / f"{n}.mat").is_file()}
    results = {}
    for name, (prepare, choose_band) in front_ends().items():
        drive = judge(records, "DE", prepare, choose_band)
        fan = judge(records, "FE", prepare, choose_band)
        named = {}
        for number, verdict in drive["verdicts"].items():
            label = records[number].label
            cell = (label.fault, round(label.diameter_m / 0.0254, 3))
            if cell != ODD_CELL:
                named[label.fault] = named.get(label.fault, 0) + names_label(
                    verdict, label.fault)
        flagged = [n for n, v in fan["verdicts"].items() if v.locations]
        results[name] = {"named": named, "fan_end_flagged": flagged,
                         "normal_halves": {"DE": drive["halves"], "FE": fan["halves"]},
                         "bands": {str(n): b for n, b in drive["bands"].items()}}
        print(f"{name:<26} inner race {named.get('inner race', 0)}/12, outer race "
              f"{named.get('outer race', 0)}/8, ball {named.get('ball', 0)}/12; fan end "
              f"flagged {len(flagged)}/{len(fan['verdicts'])}; normal halves DE "
              f"{', '.join(drive['halves'])}, FE {', '.join(fan['halves'])}")
    finish(args, results, started)


if __name__ == "__main__":
    main()
