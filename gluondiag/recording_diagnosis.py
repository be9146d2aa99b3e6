"""Diagnosing one bearing's recording, physics only, the same way from every entry point (the
command line, the real-data report, Python): the recording and its reference brought to one
rate, its bearing and the other bearings on its shaft settled, cut into windows, one verdict.

Recordings at different rates and speeds meet in the order domain: the diagnoser's front end
(frames of ``frame`` samples, the resonance band) is defined at one rate, so the recording at
the higher rate is resampled (polyphase, anti-aliased) to the lower one before either is cut
into windows, and the speed is read from each recording's own shaft angle. Resampling down
loses nothing the band holds, provided the band lies below the lower rate's Nyquist frequency;
it keeps the frames' length in time, which sets how the impacts' envelope is smoothed, the
same for both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bearing import BEARING_6205_2RS
from .pipeline import BearingDiagnoser
from .pipeline.bearing_diagnoser import DEFAULT_BAND_HZ
from .pipeline.evidence import DEFAULT_FALSE_ALARM_RATE
from .recordings import Recording, RecordingError

DEFAULT_WINDOW_S = 1.0
WINDOW_REVOLUTIONS = 20.0
"""A default window turns the slowest shaft at least this much (twice ``min_revolutions``)."""
KURTOGRAM = "kurtogram"


@dataclass(frozen=True)
class RecordingDiagnosis:
    """One recording's verdict and how it was reached.

    Attributes
    ----------
    verdict : BearingVerdict
    model : BearingDiagnoser
        The diagnoser that judged it (fitted on the healthy recording, loaded, or reading the
        record against its own background).
    channel : str
    window_s : float
        Window length [s].
    fs : float
        The rate the windows were cut at [Hz] (the recording's, or a common one).
    reference : str
        What the thresholds came from, in words.
    notes : tuple of str
        What was done to read the recordings as they are (resampling, a band found, a window
        lengthened for a slow shaft).
    """

    verdict: object
    model: BearingDiagnoser
    channel: str
    window_s: float
    fs: float
    reference: str
    notes: tuple = ()


def bearings_of(recording: Recording, channel: str, bearing=None, other_bearings=None):
    """The bearing beside ``channel`` and the others on its shaft: as given, else as the
    recording's data set knows its rig (:attr:`Recording.bearings`), else the 6205-2RS
    alone."""
    known = recording.bearings.get(channel)
    if bearing is None:
        bearing = known.bearing if known is not None else BEARING_6205_2RS
        if other_bearings is None and known is not None:
            other_bearings = known.others
    return bearing, tuple(other_bearings or ())


def diagnose_recording(recording: Recording, *, channel: str | None = None,
                       healthy: Recording | None = None, model: BearingDiagnoser | None = None,
                       bearing=None, other_bearings=None, band=DEFAULT_BAND_HZ,
                       window_s: float | None = None,
                       false_alarm_rate: float = DEFAULT_FALSE_ALARM_RATE) -> RecordingDiagnosis:
    """Judge one channel of ``recording``: against ``healthy`` (a recording of the same bearing
    in health, whose windows set the thresholds), by ``model`` (a fitted
    :class:`~gluondiag.pipeline.BearingDiagnoser`), or, with neither, against its own
    background.

    Parameters
    ----------
    recording : Recording
    channel : str or None
        The vibration channel (default: the first); the healthy recording's of the same name.
    healthy : Recording or None
    model : BearingDiagnoser or None
        Not with ``healthy``; it keeps its own bearing, band and window.
    bearing, other_bearings : BallBearing, sequence of BallBearing or None
        Default: :func:`bearings_of`.
    band : (float, float) or "kurtogram"
        Resonance band [Hz]; ``"kurtogram"``: the recording's most impulsive
        (:func:`~gluondiag.features.spectral_kurtosis.resonance_band`).
    window_s : float or None
        Window length [s]; None: 1 s, or ``WINDOW_REVOLUTIONS`` of the slowest shaft.
    false_alarm_rate : float

    Returns
    -------
    RecordingDiagnosis
    """
    if healthy is not None and model is not None:
        raise ValueError("give a healthy recording or a fitted diagnoser, not both")
    channel = recording.channels[0] if channel is None else channel
    recording.channel(channel)
    notes = []
    if model is not None:
        if band == KURTOGRAM:
            raise ValueError("a saved diagnoser keeps its band: the kurtogram finds one only "
                             "when the diagnoser is fitted")
        recording = _at_rate(recording, model.fs, model.band, notes)
        fitted_window = (model.n_features_in_ / model.fs if hasattr(model, "n_features_in_")
                         else None)
        if window_s is not None and fitted_window is not None and \
                not np.isclose(window_s, fitted_window):
            raise RecordingError(f"the diagnoser reads windows of {fitted_window:g} s: leave "
                                 "{window} out")
        window_s = fitted_window or window_s or _default_window(notes, recording)
        return _judged(model, recording, channel, window_s, _reference_of(model), notes)
    rate = recording.fs if healthy is None else min(recording.fs, healthy.fs)
    if band == KURTOGRAM:
        from .features.spectral_kurtosis import resonance_band

        recording = _at_rate(recording, rate, None, notes)
        band = resonance_band(recording.channel(channel), rate)
        notes.append(f"band from the kurtogram of {recording.source or 'the recording'}: "
                     f"{band[0]:g}-{band[1]:g} Hz")
    else:
        recording = _at_rate(recording, rate, band, notes)
    bearing, other_bearings = bearings_of(recording, channel, bearing, other_bearings)
    model = BearingDiagnoser(fs=rate, bearing=bearing, other_bearings=other_bearings,
                             band=tuple(band), false_alarm_rate=false_alarm_rate)
    if healthy is None:
        window_s = window_s or _default_window(notes, recording)
        model.fit()
    else:
        healthy = _at_rate(healthy, rate, band, notes)
        window_s = window_s or _default_window(notes, recording, healthy)
        model.fit(healthy.windows(window_s, channel))
    return _judged(model, recording, channel, window_s, _reference_of(model, healthy), notes)


def _judged(model, recording, channel, window_s, reference, notes) -> RecordingDiagnosis:
    verdict = model.verdict(recording.windows(window_s, channel))
    return RecordingDiagnosis(verdict, model, channel, window_s, model.fs, reference,
                              tuple(notes))


def _reference_of(model: BearingDiagnoser, healthy: Recording | None = None) -> str:
    if model.reference_ == "record":
        return "the record's own background"
    source = f" of {healthy.source}" if healthy is not None and healthy.source else ""
    return f"{model.n_healthy_} healthy windows{source}"


def _at_rate(recording: Recording, fs: float, band, notes: list) -> Recording:
    """``recording`` at ``fs``, refused where the band reaches past its own Nyquist frequency
    (resampling up adds nothing the recording did not hold)."""
    if band is not None and max(band) >= recording.fs / 2:
        raise RecordingError(f"{recording.source or 'the recording'} is sampled at "
                             f"{recording.fs:g} Hz: the band {band[0]:g}-{band[1]:g} Hz "
                             f"reaches past its Nyquist frequency ({recording.fs / 2:g} Hz): "
                             "give a {band} below it, or the kurtogram's")
    if np.isclose(recording.fs, fs, rtol=1e-9):
        return recording
    notes.append(f"{recording.source or 'the recording'} resampled from {recording.fs:g} to "
                 f"{fs:g} Hz (the order domain needs one front end)")
    return recording.resampled(fs)


def _default_window(notes: list, *recordings: Recording) -> float:
    """1 s, or ``WINDOW_REVOLUTIONS`` of the slowest shaft."""
    slowest = min(recording.speed_hz for recording in recordings)
    window_s = max(DEFAULT_WINDOW_S, WINDOW_REVOLUTIONS / slowest)
    if window_s > DEFAULT_WINDOW_S:
        notes.append(f"windows of {window_s:.3g} s: {WINDOW_REVOLUTIONS:g} revolutions of the "
                     f"shaft at {60 * slowest:.0f} rpm")
    return window_s
