"""The classic envelope analysis on the real CWRU drive-end records: the physics-only baseline
that a bearing diagnoser has to beat (issue "Real bearings").

Run by hand (a few seconds; the records in ``../shared/cwru`` or ``--cwru DIR``):

    python benchmarks/bench_cwru_envelope.py [--cwru ../shared/cwru] [--json out.json]

For each record (:func:`gluondiag.recordings.read_recording`): the drive-end channel, band
2-5 kHz, the squared envelope spectrum of 1 s segments (no overlap), and the level of each
fault line, BPFO, BPFI and 2 x BSF of :mod:`gluondiag.bearing` at the record's speed (the
largest bin within 1 % of the line) over the median of the spectrum within 10 Hz of it, in dB.
Thresholds from the normal record's segments alone: each line's largest level over them. A
record shows a line when the median of its segments' levels is above that line's threshold;
its verdict is the line furthest above its threshold, or "normal". Each record's strongest
envelope line between 1 and 6 shaft orders is printed beside it (in shaft orders), so that
what the data shows can be read next to its label.
"""

from __future__ import annotations

import time

import numpy as np

from cwru_options import cwru_parser, finish
from gluondiag import bearing
from gluondiag.features.envelope import squared_envelope_spectrum
from gluondiag.pipeline.bearing_diagnoser import DEFAULT_BAND_HZ
from gluondiag.recordings import read_recording
from gluondiag.recordings.cwru import SHARED_RECORDS as CWRU_RECORDS

BAND_HZ = DEFAULT_BAND_HZ
SEGMENT_S = 1.0
LINE_TOLERANCE = 0.01
FLOOR_HALFWIDTH_HZ = 10.0
LINES = {"outer race": bearing.bpfo, "inner race": bearing.bpfi,
         "ball": lambda fr: 2 * bearing.bsf(fr)}


def segment_spectra(recording):
    """Frequencies and the squared envelope spectra (n_segments, n_freqs) of the DE channel."""
    n = int(SEGMENT_S * recording.fs)
    signal = recording.channel("DE")
    segments = signal[: len(signal) // n * n].reshape(-1, n)
    return squared_envelope_spectrum(segments, recording.fs, band=BAND_HZ)


def line_levels_db(freqs, spectra, line_hz: float) -> np.ndarray:
    """Each segment's level of a line over its local median [dB]."""
    near = np.abs(freqs - line_hz) <= LINE_TOLERANCE * line_hz
    around = np.abs(freqs - line_hz) <= FLOOR_HALFWIDTH_HZ
    return 10 * np.log10(spectra[:, near].max(axis=1) / np.median(spectra[:, around], axis=1))


def strongest_order(freqs, spectra, shaft_hz: float) -> float:
    """The shaft order of the strongest line of the mean spectrum between 1 and 6 orders."""
    mean = spectra.mean(axis=0)
    inside = (freqs >= shaft_hz) & (freqs <= 6 * shaft_hz)
    return float(freqs[inside][np.argmax(mean[inside])] / shaft_hz)


def main() -> None:
    parser = cwru_parser(__doc__)
    args = parser.parse_args()
    started = time.perf_counter()
    levels, orders, labels = {}, {}, {}
    for number in sorted(CWRU_RECORDS):
        recording = read_recording(args.cwru / f"{number}.mat")
        freqs, spectra = segment_spectra(recording)
        levels[number] = {name: line_levels_db(freqs, spectra, line(recording.speed_hz))
                          for name, line in LINES.items()}
        orders[number] = strongest_order(freqs, spectra, recording.speed_hz)
        labels[number] = recording.label
    normal = [n for n in levels if labels[n]["fault"] == "normal"]
    thresholds = {name: max(levels[n][name].max() for n in normal) for name in LINES}
    rows, found = [], {}
    print(f"thresholds (largest level over the {sum(len(levels[n]['ball']) for n in normal)} "
          "normal segments): " + ", ".join(f"{k} {v:.1f} dB" for k, v in thresholds.items()))
    print("file  label            size in  load  BPFO dB  BPFI dB  2xBSF dB  strongest order  "
          "verdict")
    for number in sorted(levels):
        label = labels[number]
        median = {name: float(np.median(levels[number][name])) for name in LINES}
        margins = {name: median[name] - thresholds[name] for name in LINES}
        best = max(margins, key=margins.get)
        verdict = best if margins[best] > 0 else "normal"
        size = label.diameter_m / 0.0254
        print(f"{number:<5} {label['fault']:<16} {size:7.3f}  {label['load_hp']:4d}  "
              f"{median['outer race']:7.1f}  {median['inner race']:7.1f}  {median['ball']:8.1f}  "
              f"{orders[number]:15.2f}  {verdict}" + ("" if verdict == label.fault else
                                                      "  <- differs"))
        found.setdefault(label.fault, []).append(verdict == label.fault)
        rows.append({"file": number, **label, "levels_db": median, "verdict": verdict,
                     "strongest_order": orders[number]})
    normal_flags = [bool(np.any([levels[n][name] > thresholds[name] for name in LINES]))
                    for n in normal]
    print("named right: " + ", ".join(f"{fault} {sum(v)} of {len(v)}"
                                      for fault, v in found.items()))
    finish(args, {"thresholds_db": thresholds, "records": rows,
                  "normal_flagged": normal_flags}, started)


if __name__ == "__main__":
    main()
