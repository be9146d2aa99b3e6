"""Diagnose a recorded or simulated run with a fitted model: windows in, one verdict per joint.

:func:`input_spec` reads what windows a fitted model (or an artifact, from its manifest) was
trained on; :func:`cut_windows` cuts a run's accelerometer signals into such windows, point
sampling them down to the model's rate the way :mod:`gluondiag.data` does for the ``paper``
sampling; :func:`diagnose_run` predicts every window and votes per joint.

Models: a per-joint diagnoser such as :class:`~gluondiag.pipeline.TwoStageDiagnoser`, whose
``predict`` gives (k, 6) fault codes, or a stage-1 label classifier (``predict`` gives the
paper's Table 3 labels, ``Norm``, ``SF3``, ``MF2`` ...), which tells which joints are faulty but
not how: its faulty joints get the code :data:`UNKNOWN_FAULT`. A stage-2 classifier of one
joint's channel cannot diagnose a run of six channels and is refused.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

from . import labels, persist
from .data import sliding_windows

UNKNOWN_FAULT = -1
"""Window code of a joint found faulty by a model that does not tell the fault type."""
UNKNOWN_FAULT_NAME = "Fault?"
# Relative tolerance of "fs is an integer multiple of the model's rate" (rates read from CSV
# time columns are rounded).
RATE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class InputSpec:
    """The windows a model reads: ``n_steps`` samples of ``n_channels`` channels at ``fs``.

    Parameters
    ----------
    fs : float or None
        Sampling rate of the training windows [Hz]; None where the model does not record it
        (signals are then windowed at whatever rate they come).
    n_steps : int
        Samples per window (scikit-learn's ``n_features_in_``, ``X.shape[1]``).
    n_channels : int
        Channels per window.
    """

    fs: float | None
    n_steps: int
    n_channels: int

    def describe(self) -> str:
        """E.g. ``"windows of 1000 samples x 6 channels at 100 Hz (10 s)"``."""
        rate = "at an unrecorded rate" if self.fs is None else (
            f"at {self.fs:g} Hz ({self.n_steps / self.fs:g} s)")
        return f"windows of {self.n_steps} samples x {self.n_channels} channels {rate}"


def input_spec(model) -> InputSpec:
    """The window shape and sampling rate a fitted model was trained on.

    Parameters
    ----------
    model : estimator or path-like
        A fitted estimator of windows (n, n_steps, n_channels), or a pipeline whose first
        step saw them; or an artifact of :func:`gluondiag.persist.save`, whose manifest is
        read without unpickling the payload.

    Returns
    -------
    InputSpec
        ``fs`` from the estimator's ``fs`` parameter or a nested ``..__fs`` one; for an
        artifact whose estimator has none, from the metadata's ``fs`` (as ``gluondiag
        train`` writes it).

    Raises
    ------
    ValueError
        If the model records no window length or channel count (not fitted, or not a model
        of windows); ``persist.ArtifactError`` (a ValueError) for a file that is not an
        artifact.
    FileNotFoundError
        If there is no artifact at the path.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.pipeline import make_baseline
    >>> X, y = np.random.default_rng(0).normal(size=(8, 64, 6)), ["Norm", "SF1"] * 4
    >>> input_spec(make_baseline("nbc").fit(X, y))
    InputSpec(fs=None, n_steps=64, n_channels=6)
    """
    if isinstance(model, (str, os.PathLike)):
        manifest = persist.read_manifest(model)
        described, source = manifest["estimator"], str(model)
        n_steps, n_channels = described.get("n_features_in_"), described.get("n_channels_in_")
        fs = described.get("fs")
        if fs is None:
            fs = manifest.get("metadata", {}).get("fs")
    else:
        n_steps = persist.fitted_attribute(model, "n_features_in_")
        n_channels = persist.fitted_attribute(model, "n_channels_in_")
        fs, source = persist.sampling_rate(model), f"the {type(model).__name__}"
    if not all(isinstance(n, Integral) and not isinstance(n, bool) for n in (n_steps, n_channels)):
        raise ValueError(f"{source} records no window shape (n_features_in_, n_channels_in_): "
                         f"it is not a fitted model of windows (n, n_steps, n_channels)")
    if fs is not None and not (isinstance(fs, Real) and np.isfinite(fs) and fs > 0):
        raise ValueError(f"{source} records the sampling rate {fs!r}, not a positive number")
    return InputSpec(None if fs is None else float(fs), int(n_steps), int(n_channels))


def cut_windows(acc, fs: float, spec: InputSpec, stride: int | None = None) -> np.ndarray:
    """Windows of a run's accelerometer signals in the shape and at the rate of ``spec``.

    Parameters
    ----------
    acc : array_like, shape (n, n_channels)
        Signals [m/s²] sampled at ``fs``, first sample at t = 0.
    fs : float
        Their sampling rate [Hz]: ``spec.fs`` or an integer multiple of it, which is point
        sampled (every k-th sample kept, no anti-alias filter), as :mod:`gluondiag.data`
        makes its ``paper`` windows from the 2 kHz simulation. Any rate if ``spec.fs`` is None.
    spec : InputSpec
        The model's windows (:func:`input_spec`).
    stride : int or None, default=None
        Start-to-start distance of the windows [samples at ``spec.fs``]; default
        ``spec.n_steps // 10`` (at least 1).

    Returns
    -------
    windows : ndarray of float32, shape (k, spec.n_steps, spec.n_channels)
        Window i starts at sample ``i * stride`` of the point-sampled signal.

    Raises
    ------
    ValueError
        For a signal that is not 2-D, has another number of channels than ``spec``, holds
        NaN or infinity, is shorter than one window, or is sampled at a rate that is not a
        multiple of ``spec.fs``; a stride that is not a positive integer.

    Examples
    --------
    >>> spec = InputSpec(fs=100.0, n_steps=4, n_channels=1)
    >>> acc = np.arange(24.0)[:, None]  # 200 Hz: every 2nd sample is kept
    >>> cut_windows(acc, 200.0, spec, stride=3)[:, :, 0].tolist()
    [[0.0, 2.0, 4.0, 6.0], [6.0, 8.0, 10.0, 12.0], [12.0, 14.0, 16.0, 18.0]]
    """
    acc = np.asarray(acc, dtype=float)
    if acc.ndim != 2:
        raise ValueError(f"acc must have shape (n_samples, n_channels), got {acc.shape}")
    if acc.shape[1] != spec.n_channels:
        raise ValueError(f"the signal has {acc.shape[1]} channels; the model reads "
                         f"{spec.describe()}")
    bad = np.flatnonzero(~np.isfinite(acc).all(axis=1))
    if bad.size:
        raise ValueError(f"the signal holds NaN or infinity ({bad.size} samples, the first at "
                         f"sample {bad[0]})")
    kept = acc[::_decimation(fs, spec)]
    stride = _stride(spec, stride)
    if len(kept) < spec.n_steps:
        rate = _window_rate(fs, spec)
        raise ValueError(f"the signal holds {len(kept)} samples at {rate:g} Hz "
                         f"({len(kept) / rate:g} s), fewer than one window: the model reads "
                         f"{spec.describe()}")
    return sliding_windows(kept, spec.n_steps, stride)


@dataclass(frozen=True)
class RunDiagnosis:
    """The diagnosis of one run: each window's fault codes and each joint's vote.

    Attributes
    ----------
    window_codes : ndarray of int, shape (k, 6)
        Fault code 0-5 per window and joint (:data:`gluondiag.labels.FAULT_TYPES`), or
        :data:`UNKNOWN_FAULT` where the model finds a joint faulty without typing it.
    verdict : ndarray of int, shape (6,)
        Per joint the most frequent code over the windows (the lowest code on a tie).
    agreement : ndarray of float, shape (6,)
        Per joint the share of windows whose code is the verdict.
    window_starts : ndarray of float, shape (k,)
        Start time of each window [s] from the run's first sample.
    """

    window_codes: np.ndarray
    verdict: np.ndarray
    agreement: np.ndarray
    window_starts: np.ndarray

    @classmethod
    def from_window_codes(cls, window_codes, window_starts) -> "RunDiagnosis":
        """The vote of windows' codes (k, 6) starting at ``window_starts`` (k,) [s]."""
        codes = np.asarray(window_codes, dtype=int)
        # Shift so that UNKNOWN_FAULT (-1) counts in bincount.
        counts = np.stack([np.bincount(column - UNKNOWN_FAULT, minlength=labels.N_FAULT_TYPES + 1)
                           for column in codes.T])
        verdict = counts.argmax(axis=1) + UNKNOWN_FAULT
        return cls(window_codes=codes, verdict=verdict,
                   agreement=counts.max(axis=1) / len(codes),
                   window_starts=np.asarray(window_starts, dtype=float))

    def describe(self, truth=None) -> str:
        """A per-joint table: verdict, agreement of the windows, and the truth if given.

        Parameters
        ----------
        truth : array_like of int, shape (6,), or str, optional
            The true fault codes, or a spec such as ``"3=IF"``.

        Returns
        -------
        str
        """
        truth = None if truth is None else (
            labels.parse_fault_spec(truth) if isinstance(truth, str)
            else _fault_codes(truth))
        starts = self.window_starts
        span = (f"{len(starts)} windows starting every {starts[1] - starts[0]:g} s from "
                f"{starts[0]:g} to {starts[-1]:g} s" if len(starts) > 1
                else f"1 window starting at {starts[0]:g} s")
        lines = [span,
                 f"{'joint':<7}{'verdict':<9}{'agreement':>9}" + ("  truth" if truth is not None
                                                                  else "")]
        for joint, (code, share) in enumerate(zip(self.verdict, self.agreement)):
            line = f"{joint + 1:<7}{fault_name(code):<9}{100 * share:>8.0f}%"
            if truth is not None:
                mark = "" if _agrees(code, truth[joint]) else "  <- differs"
                line += f"  {fault_name(truth[joint])}{mark}"
            lines.append(line)
        return "\n".join(lines)


def fault_name(code: int) -> str:
    """Short name of a window code: ``Norm``, ``IF`` ... (Table 6) or ``Fault?``."""
    return UNKNOWN_FAULT_NAME if code == UNKNOWN_FAULT else labels.FAULT_TYPES[code].short


def diagnose_run(model, acc, fs: float, stride: int | None = None) -> RunDiagnosis:
    """Diagnose a run: cut it into the model's windows, predict each, vote per joint.

    Parameters
    ----------
    model : estimator or path-like
        A fitted model of six-channel windows, or its artifact file: a per-joint diagnoser
        (``predict`` → (k, 6) fault codes, e.g. :class:`~gluondiag.pipeline.TwoStageDiagnoser`)
        or a stage-1 label classifier (``predict`` → Table 3 labels; its faulty joints get
        :data:`UNKNOWN_FAULT`).
    acc : array_like, shape (n, 6)
        The six accelerometer signals [m/s²] at ``fs``, first sample at t = 0.
    fs : float
        Their sampling rate [Hz] (the model's or an integer multiple; see :func:`cut_windows`).
    stride : int or None, default=None
        Start-to-start distance of the windows [samples at the model's rate]; default a
        tenth of a window.

    Returns
    -------
    RunDiagnosis

    Raises
    ------
    ValueError
        For a model that does not read six channels (e.g. a stage-2 classifier of one
        joint) or predicts neither (k, 6) fault codes nor Table 3 labels, and for the bad
        signals :func:`cut_windows` refuses.

    Examples
    --------
    >>> from gluondiag.plant import Scenario, simulate
    >>> run = simulate(Scenario(motion=1, duration=2.0, faults="3=IF"))  # doctest: +SKIP
    >>> print(diagnose_run("model.zip", run.acc, run.fs).describe(truth="3=IF"))  # doctest: +SKIP
    """
    spec = input_spec(model)
    if spec.n_channels != labels.N_JOINTS:
        raise ValueError(f"the model reads {spec.describe()}; diagnosing a run needs a model "
                         f"of all {labels.N_JOINTS} joints' channels (a stage-1 or two-stage "
                         f"model), not a fault-type classifier of one joint")
    windows = cut_windows(acc, fs, spec, stride)
    estimator = persist.load(model) if isinstance(model, (str, os.PathLike)) else model
    starts = np.arange(len(windows)) * _stride(spec, stride) / _window_rate(fs, spec)
    return RunDiagnosis.from_window_codes(_window_codes(estimator, windows), starts)


# --- helpers ----------------------------------------------------------------------------------


def _decimation(fs, spec: InputSpec) -> int:
    """Samples at ``fs`` per sample at the model's rate, or a ValueError if not a whole number."""
    if not (isinstance(fs, Real) and np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive sampling rate [Hz], got {fs!r}")
    if spec.fs is None:
        return 1
    ratio = fs / spec.fs
    factor = round(ratio)
    if factor < 1 or abs(ratio - factor) > RATE_TOLERANCE * ratio:
        raise ValueError(f"the signal is sampled at {fs:g} Hz; the model reads "
                         f"{spec.describe()}: give the signal at {spec.fs:g} Hz or an integer "
                         f"multiple of it")
    return factor


def _window_rate(fs: float, spec: InputSpec) -> float:
    return float(fs) if spec.fs is None else spec.fs


def _stride(spec: InputSpec, stride) -> int:
    if stride is None:
        return max(spec.n_steps // 10, 1)
    if isinstance(stride, bool) or not isinstance(stride, Integral) or stride < 1:
        raise ValueError(f"stride must be a positive number of samples, got {stride!r}")
    return int(stride)


def _window_codes(estimator, windows: np.ndarray) -> np.ndarray:
    """(k, 6) codes of the model's predictions: fault codes as they are, labels as masks."""
    predicted = np.asarray(estimator.predict(windows))
    if predicted.shape == (len(windows), labels.N_JOINTS):
        return _fault_codes(predicted)
    if predicted.shape == (len(windows),):
        try:
            masks = labels.label_to_mask(predicted)
        except ValueError as exc:
            raise ValueError(f"the model predicts labels that name no joints ({exc}): "
                             f"diagnosing a run needs a stage-1 or two-stage model") from None
        return np.where(masks, UNKNOWN_FAULT, 0)
    raise ValueError(f"the model's predict gave shape {predicted.shape} for {len(windows)} "
                     f"windows: neither (k, 6) fault codes nor (k,) stage-1 labels")


def _fault_codes(values) -> np.ndarray:
    labels.faults_to_mask(values)  # raises for anything but codes 0-5 of six joints
    return np.asarray(values).astype(int)


def _agrees(code: int, true_code: int) -> bool:
    return code == true_code or (code == UNKNOWN_FAULT and true_code != 0)
