"""Live diagnosis: co-simulate the FMU hop by hop and diagnose the latest window as it comes.

:func:`monitor` advances the plant (:class:`gluondiag.plant.driver.Cosimulation`, fmpy's
``FMU2Slave``) one hop of simulated time at a time, keeps the latest window of the six
accelerometer channels in the length and at the rate the model was trained on (from the
artifact's manifest, or the fitted estimator's ``n_features_in_``, ``n_channels_in_`` and
``fs``), and yields a :class:`MonitorUpdate` per hop: each joint's predicted fault type, the
fault types actually in effect, and the wall time ``predict`` took. Switch a fault on mid-run
with ``Scenario(fault_onset=...)``.
"""

from __future__ import annotations

import os
import time as wallclock
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from . import channels as layouts
from . import labels, persist
from .inference import InputSpec, input_spec
from .labels import N_JOINTS
from .plant.driver import Cosimulation, Scenario

DEFAULT_HOP_S = 0.25


@dataclass(frozen=True)
class MonitorUpdate:
    """One diagnosis of a monitored run.

    Attributes
    ----------
    time : float
        Simulated time at the end of the diagnosed window [s].
    states : ndarray of int, shape (6,)
        Diagnosed code per joint (0 Norm, 1 IF, 2 OFZ, 3 OFY, 4 IF+OF, 5 OF+OF, or
        :data:`gluondiag.labels.NOT_OBSERVABLE`).
    truth : ndarray of int, shape (6,)
        Fault code in effect per joint at ``time`` (0 before the joint's onset).
    latency_ms : float
        Wall time of the model's ``predict`` on the window [ms].
    step_ms : float
        Wall time of co-simulating since the previous update [ms].
    wall_s : float
        Wall time since the run started [s].
    verdict : JointVerdict or None
        For a model that combines evidence: the verdict's details (probability of a defect,
        width, windows combined).
    window : ndarray of float32, shape (n_steps, n_channels), or None
        The window diagnosed, in the model's channel layout.
    """

    time: float
    states: np.ndarray
    truth: np.ndarray
    latency_ms: float
    step_ms: float
    wall_s: float
    verdict: object = None
    window: np.ndarray | None = None

    @property
    def names(self) -> list[str]:
        """Short names of ``states`` (``Norm``, ``IF``, ``OFZ`` ... ``n/o``)."""
        return [labels.code_name(code) for code in self.states]


def model_input(model) -> InputSpec:
    """The windows a diagnoser reads (:func:`gluondiag.inference.input_spec`), checked
    against the FMU's six accelerometers.

    Parameters
    ----------
    model : estimator or path-like
        A fitted per-joint diagnoser (e.g. :class:`~gluondiag.pipeline.TwoStageDiagnoser`) or
        an artifact written by :func:`gluondiag.persist.save`, whose manifest is read without
        unpickling the payload.

    Returns
    -------
    InputSpec

    Raises
    ------
    ValueError
        If the model records no window shape, or reads other than the six accelerometers (and
        joint angles); ``persist.ArtifactError`` (a ValueError) for a file that is not a valid
        artifact.
    FileNotFoundError
        If there is no artifact at the path.
    """
    spec = input_spec(model)
    layout = spec.channels if spec.channels is not None else (
        layouts.ACCELEROMETERS if spec.n_channels == N_JOINTS else None)
    if layout is None or not set(layouts.ACCELEROMETERS) <= set(layout):
        raise ValueError(f"the model reads {spec.describe()}, but the FMU gives the "
                         f"{N_JOINTS} joints' accelerometers acc[1..6] and angles q[1..6]: "
                         f"use a model of all six joints")
    return InputSpec(spec.fs, spec.n_steps, spec.n_channels, tuple(layout))


def monitor(model, scenario: Scenario, *, hop: float = DEFAULT_HOP_S, realtime: bool = False,
            fmu_path=None, allow_version_mismatch: bool = False) -> Iterator[MonitorUpdate]:
    """Co-simulate ``scenario`` and diagnose the latest window every ``hop`` of simulated time.

    Parameters
    ----------
    model : estimator or path-like
        A fitted per-joint diagnoser (``predict`` of (1, n_steps, 6) windows gives (1, 6) fault
        codes) or its artifact file (see :func:`model_input`).
    scenario : Scenario
        The run; its ``fs`` must be the model's sampling rate where the model records one.
    hop : float, default=0.25
        Simulated time between diagnoses [s], rounded to whole samples. The first diagnosis
        comes at the first hop that completes a window.
    realtime : bool, default=False
        Pace the run at real time: each window is diagnosed no earlier than its simulated time
        after the start (the plant simulates much faster than real time).
    fmu_path : path-like, optional
        The FMU (default ``fmu/fault_robot.fmu``).
    allow_version_mismatch : bool, default=False
        Load an artifact of another release series (:func:`gluondiag.persist.load`).

    Returns
    -------
    iterator of MonitorUpdate
        Lazy: the plant runs as it is consumed. The arguments are checked on the call.

    Raises
    ------
    ValueError
        For a model that does not fit the FMU's output (see :func:`model_input`, or another
        sampling rate than the scenario's), a hop that is not positive, shorter than one
        sample or longer than the run, or a run shorter than the model's window.

    Examples
    --------
    With ``model.zip`` from ``gluondiag train`` (``tests/test_monitor.py`` monitors runs so
    with a tiny model), a defect at joint 3 that appears after 2 s::

        from gluondiag.plant import Scenario
        run = Scenario(motion=1, duration=4.0, faults="3=IF", fault_onset=2.0)
        for update in monitor("model.zip", run):
            print(f"{update.time:5.2f} s", *update.names, f"{update.latency_ms:.1f} ms")
    """
    expected = model_input(model)
    duration, fs = scenario.total_duration(), float(scenario.fs)
    faults, onsets = scenario.fault_vector(), scenario.onsets()
    if expected.fs is not None and not np.isclose(expected.fs, fs):
        raise ValueError(f"the model was trained on windows sampled at {expected.fs:g} Hz, "
                         f"the scenario samples at {fs:g} Hz")
    if not np.isfinite(hop) or hop <= 0 or hop > duration:
        raise ValueError(f"hop must be positive and at most the duration ({duration:g} s), "
                         f"got {hop}")
    hop_samples = int(round(hop * fs))
    if hop_samples < 1:
        raise ValueError(f"hop {hop:g} s is shorter than one sample at {fs:g} Hz")
    if expected.n_steps > duration * fs + 1:
        raise ValueError(f"the run ({duration:g} s) is shorter than the model's window "
                         f"({expected.n_steps} samples, {expected.n_steps / fs:g} s)")
    estimator = (persist.load(model, allow_version_mismatch=allow_version_mismatch)
                 if isinstance(model, (str, os.PathLike)) else model)
    return _updates(estimator, scenario, (faults, onsets), expected, hop_samples,
                    int(round(duration * fs)), realtime, fmu_path)


def _updates(estimator, scenario, truth, expected: InputSpec, hop_samples, n_total, realtime,
             fmu_path):
    faults, onsets = truth
    n_steps = expected.n_steps
    judge = _EvidenceChain(estimator, n_steps) if hasattr(estimator, "verdict") else None
    start = wallclock.perf_counter()
    with Cosimulation(scenario, fmu_path) as plant:
        channels = [plant.outputs.index(name) for name in expected.channels]
        history = plant.initial[channels][np.newaxis]
        step_ms = 0.0
        while plant.n_samples < n_total:
            tick = wallclock.perf_counter()
            block = plant.advance(min(hop_samples, n_total - plant.n_samples))
            step_ms += 1e3 * (wallclock.perf_counter() - tick)
            history = np.concatenate([history, block[:, channels]])[-n_steps:]
            if len(history) < n_steps:
                continue
            now = plant.n_samples / plant.fs
            if realtime:
                wallclock.sleep(max(0.0, now - (wallclock.perf_counter() - start)))
            tick = wallclock.perf_counter()
            window = history[np.newaxis].astype(np.float32)
            verdict = None if judge is None else judge.add(plant.n_samples, window)
            states = estimator.predict(window) if verdict is None else verdict.codes[None]
            latency_ms = 1e3 * (wallclock.perf_counter() - tick)
            yield MonitorUpdate(time=now, states=_per_joint_codes(states),
                                truth=np.where(now >= onsets, faults, 0), latency_ms=latency_ms,
                                step_ms=step_ms, wall_s=wallclock.perf_counter() - start,
                                verdict=verdict, window=window[0])
            step_ms = 0.0


class _EvidenceChain:
    """The evidence of every window diagnosed so far, by its last sample; a window's verdict
    combines it with the windows that end whole windows before it (consecutive cycles)."""

    def __init__(self, estimator, n_steps: int):
        self.estimator, self.n_steps = estimator, n_steps
        self.by_end: dict[int, object] = {}

    def add(self, end: int, window: np.ndarray):
        self.by_end[end] = self.estimator.evidence(window)
        span = self.estimator.max_windows * self.n_steps
        for old in [key for key in self.by_end if key <= end - span]:
            del self.by_end[old]  # no later chain reaches back that far
        chain, key = [], end
        while key in self.by_end:
            chain.append(self.by_end[key])
            key -= self.n_steps
        return self.estimator.verdict(chain[0] if len(chain) == 1
                                      else type(chain[0]).concatenate(chain[::-1]))


def _per_joint_codes(prediction) -> np.ndarray:
    codes = np.asarray(prediction)
    if codes.shape != (1, N_JOINTS):
        raise ValueError(f"the model's predict gave shape {codes.shape} for one window, not one "
                         f"fault code per joint (1, {N_JOINTS}): use a per-joint diagnoser "
                         "such as TwoStageDiagnoser")
    labels.faults_to_mask(np.where(codes == labels.NOT_OBSERVABLE, 0, codes))  # codes 0-5 or n/o
    return codes[0].astype(int)
