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

from . import channels as layouts
from . import introspection, labels, persist
from .data import sliding_windows

UNKNOWN_FAULT = labels.UNKNOWN_FAULT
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
    channels : tuple of str or None
        Their layout (:mod:`gluondiag.channels`), e.g. ``acc[1]`` … ``acc[6]``, ``q[1]`` …
        ``q[6]``; None where the model does not record it (its channels are then the signal's
        columns as given).
    """

    fs: float | None
    n_steps: int
    n_channels: int
    channels: tuple[str, ...] | None = None

    @property
    def reads_angles(self) -> bool:
        """Whether the windows carry joint angles (``q[j]``)."""
        return self.channels is not None and any(c.startswith("q[") for c in self.channels)

    def describe(self) -> str:
        """E.g. ``"windows of 1000 samples x 6 channels at 100 Hz (10 s)"``."""
        rate = "at an unrecorded rate" if self.fs is None else (
            f"at {self.fs:g} Hz ({self.n_steps / self.fs:g} s)")
        names = "" if self.channels is None else f" ({', '.join(self.channels)})"
        return f"windows of {self.n_steps} samples x {self.n_channels} channels{names} {rate}"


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
    InputSpec(fs=None, n_steps=64, n_channels=6, channels=None)
    """
    if isinstance(model, (str, os.PathLike)):
        manifest = persist.read_manifest(model)
        described, source = manifest["estimator"], str(model)
        metadata = manifest.get("metadata", {})
        n_steps, n_channels = described.get("n_features_in_"), described.get("n_channels_in_")
        fs = described.get("fs") if described.get("fs") is not None else metadata.get("fs")
        channels = described.get("channels") or metadata.get("channels")
    else:
        n_steps = introspection.fitted_attribute(model, "n_features_in_")
        n_channels = introspection.fitted_attribute(model, "n_channels_in_")
        fs, source = introspection.sampling_rate(model), f"the {type(model).__name__}"
        channels = introspection.channel_layout(model)
    if not all(isinstance(n, Integral) and not isinstance(n, bool) for n in (n_steps, n_channels)):
        raise ValueError(f"{source} records no window shape (n_features_in_, n_channels_in_): "
                         f"it is not a fitted model of windows (n, n_steps, n_channels)")
    if fs is not None and not (isinstance(fs, Real) and np.isfinite(fs) and fs > 0):
        raise ValueError(f"{source} records the sampling rate {fs!r}, not a positive number")
    if channels is not None:
        channels = layouts.check_layout(channels)
        if len(channels) != n_channels:
            raise ValueError(f"{source} records {len(channels)} channel names for "
                             f"{n_channels} channels")
    return InputSpec(None if fs is None else float(fs), int(n_steps), int(n_channels), channels)


def cut_windows(acc, fs: float, spec: InputSpec, stride: int | None = None, *,
                q=None) -> np.ndarray:
    """Windows of a run's signals in the layout, the shape and at the rate of ``spec``.

    Parameters
    ----------
    acc : array_like, shape (n, n_channels), or (n, 6) where the model reads angles
        Accelerometer signals [m/s²] sampled at ``fs``, first sample at t = 0: the model's
        channels as they are, or, for a model whose layout holds joint angles, the six
        accelerometers (``acc[1]`` … ``acc[6]``).
    fs : float
        Their sampling rate [Hz]: ``spec.fs`` or an integer multiple of it, which is point
        sampled (every k-th sample kept, no anti-alias filter), as :mod:`gluondiag.data`
        makes its ``paper`` windows from the 2 kHz simulation. Any rate if ``spec.fs`` is None.
    spec : InputSpec
        The model's windows (:func:`input_spec`).
    stride : int or None, default=None
        Start-to-start distance of the windows [samples at ``spec.fs``]; default
        ``spec.n_steps // 10`` (at least 1).
    q : array_like, shape (n, 6), or None
        The joint angles [rad] at the same samples (the encoders), needed where the model's
        layout holds ``q[j]`` channels.

    Returns
    -------
    windows : ndarray of float32, shape (k, spec.n_steps, spec.n_channels)
        Window i starts at sample ``i * stride`` of the point-sampled signal.

    Raises
    ------
    ValueError
        For a signal that is not 2-D, has another number of channels than ``spec``, holds
        NaN or infinity, is shorter than one window, or is sampled at a rate that is not a
        multiple of ``spec.fs``; missing angles where the model reads them; a stride that is
        not a positive integer.

    Examples
    --------
    >>> spec = InputSpec(fs=100.0, n_steps=4, n_channels=1)
    >>> acc = np.arange(24.0)[:, None]  # 200 Hz: every 2nd sample is kept
    >>> cut_windows(acc, 200.0, spec, stride=3)[:, :, 0].tolist()
    [[0.0, 2.0, 4.0, 6.0], [6.0, 8.0, 10.0, 12.0], [12.0, 14.0, 16.0, 18.0]]
    """
    acc = _model_columns(acc, q, spec)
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


def _model_columns(acc, q, spec: InputSpec) -> np.ndarray:
    """The run's signals as the model's channels (n, spec.n_channels)."""
    acc = np.asarray(acc, dtype=float)
    if acc.ndim != 2:
        raise ValueError(f"acc must have shape (n_samples, n_channels), got {acc.shape}")
    if not spec.reads_angles:
        if acc.shape[1] != spec.n_channels:
            raise ValueError(f"the signal has {acc.shape[1]} channels; the model reads "
                             f"{spec.describe()}")
        return acc
    angles = [c for c in spec.channels if c.startswith("q[")]
    if q is None:
        raise ValueError(f"the model reads the joint angles {', '.join(angles)} beside the "
                         f"accelerometers: give q, the encoders' angles (n_samples, "
                         f"{labels.N_JOINTS}) [rad], e.g. signals.q")
    q = np.asarray(q, dtype=float)
    for name, values in (("acc", acc), ("q", q)):
        if values.shape != (len(acc), labels.N_JOINTS):
            raise ValueError(f"{name} must have shape ({len(acc)}, {labels.N_JOINTS}) (one "
                             f"column per joint) for a model of {', '.join(spec.channels)}, "
                             f"got {values.shape}")
    return layouts.signal_columns(_Run(acc, q), spec.channels)


@dataclass(frozen=True)
class _Run:
    acc: np.ndarray
    q: np.ndarray


@dataclass(frozen=True)
class RunDiagnosis:
    """The diagnosis of one run: each window's fault codes and each joint's verdict.

    Attributes
    ----------
    window_codes : ndarray of int, shape (k, 6)
        Fault code 0-6 per window and joint (:data:`gluondiag.labels.PLANT_FAULT_TYPES`), each
        window judged alone; :data:`UNKNOWN_FAULT` where the model finds a joint faulty without
        typing it, :data:`gluondiag.labels.NOT_OBSERVABLE` where the joint did not turn.
    verdict : ndarray of int, shape (6,)
        Per joint: the evidence of the consecutive windows combined
        (:meth:`~gluondiag.pipeline.JointDiagnoser.verdict`) where the model can, else the most
        frequent code over the windows (the lowest code on a tie).
    agreement : ndarray of float, shape (6,)
        Per joint the share of windows whose own code is the verdict.
    window_starts : ndarray of float, shape (k,)
        Start time of each window [s] from the run's first sample.
    evidence : JointVerdict or None
        The combined verdict's details (probabilities, widths, statistic, threshold), for a
        model that combines evidence.
    """

    window_codes: np.ndarray
    verdict: np.ndarray
    agreement: np.ndarray
    window_starts: np.ndarray
    evidence: object = None

    @classmethod
    def from_window_codes(cls, window_codes, window_starts) -> "RunDiagnosis":
        """The vote of windows' codes (k, 6) starting at ``window_starts`` (k,) [s]."""
        codes = np.asarray(window_codes, dtype=int)
        # Shift so that the lowest verdict code counts in bincount.
        lowest = labels.NOT_OBSERVABLE
        counts = np.stack([np.bincount(column - lowest,
                                       minlength=labels.N_PLANT_FAULT_TYPES - lowest)
                           for column in codes.T])
        verdict = counts.argmax(axis=1) + lowest
        return cls(window_codes=codes, verdict=verdict,
                   agreement=counts.max(axis=1) / len(codes),
                   window_starts=np.asarray(window_starts, dtype=float))

    @classmethod
    def from_verdict(cls, window_codes, window_starts, verdict) -> "RunDiagnosis":
        """Windows' codes (k, 6) and the combined ``verdict`` (a ``JointVerdict``) of them."""
        codes = np.asarray(window_codes, dtype=int)
        return cls(window_codes=codes, verdict=np.asarray(verdict.codes),
                   agreement=np.mean(codes == verdict.codes, axis=0),
                   window_starts=np.asarray(window_starts, dtype=float), evidence=verdict)

    def describe(self, truth=None) -> str:
        """A per-joint table: verdict, agreement of the windows, and the truth if given.

        With combined evidence also each joint's probability of a defect, the defect width
        and its interval [mm], and how many windows observed it.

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
        evidence = self.evidence
        header = f"{'joint':<7}{'verdict':<9}{'agreement':>9}"
        if evidence is not None:
            span += (f"; verdicts combine the last {int(evidence.n_windows.max())} windows at "
                     f"the model's false-alarm rate")
            header += f"{'p(fault)':>10}{'width [mm]':>21}{'windows':>9}"
        lines = [span, header + ("  truth" if truth is not None else "")]
        for joint, (code, share) in enumerate(zip(self.verdict, self.agreement)):
            line = f"{joint + 1:<7}{fault_name(code):<9}{100 * share:>8.0f}%"
            if evidence is not None:
                line += (f"{evidence.p_faulty[joint]:>10.2f}"
                         f"{_width_text(evidence, joint):>21}{evidence.n_windows[joint]:>9}")
                source = 0 if evidence.explained_by is None else evidence.explained_by[joint]
                if source:
                    line += f"  its lines are joint {source}'s (the two turn in step)"
            if truth is not None:
                mark = "" if _agrees(code, truth[joint]) else "  <- differs"
                line += f"  {fault_name(truth[joint])}{mark}"
            lines.append(line)
        return "\n".join(lines)

    def as_dict(self) -> dict:
        """JSON-ready: per window and per joint codes and names, agreement, and the evidence."""
        return {"window_starts_s": self.window_starts.tolist(),
                "window_codes": self.window_codes.tolist(),
                "window_names": [[fault_name(c) for c in row] for row in self.window_codes],
                "verdict": self.verdict.tolist(),
                "verdict_names": [fault_name(c) for c in self.verdict],
                "agreement": self.agreement.tolist(),
                "evidence": None if self.evidence is None else self.evidence.as_dict()}


def _width_text(evidence, joint: int) -> str:
    width = evidence.width_m[joint]
    if not np.isfinite(width):
        return "-"
    low, high = 1e3 * evidence.width_interval_m[joint]
    return f"{1e3 * width:.2f} ({low:.2f}-{high:.2f})"


def fault_name(code: int) -> str:
    """Short name of a window code: ``Norm``, ``IF`` ... (Table 6), ``Fault?`` or ``n/o``."""
    return labels.code_name(code)


def diagnose_run(model, acc, fs: float, stride: int | None = None, *, q=None,
                 allow_version_mismatch: bool = False) -> RunDiagnosis:
    """Diagnose a run: cut it into the model's windows, diagnose each, combine per joint.

    A model that combines evidence (:class:`~gluondiag.pipeline.JointDiagnoser`) reads the
    run's consecutive windows (by default one after the other, no overlap: a window of a whole
    motion cycle each) and gives one verdict per joint from the last ``max_windows`` of them,
    at its false-alarm rate: a longer run finds smaller defects. Other models' windows vote.

    Parameters
    ----------
    model : estimator or path-like
        A fitted model of the six joints' windows, or its artifact file: a per-joint
        diagnoser (``predict`` → (k, 6) fault codes) or a stage-1 label classifier
        (``predict`` → Table 3 labels; its faulty joints get :data:`UNKNOWN_FAULT`).
    acc : array_like, shape (n, 6)
        The six accelerometer signals [m/s²] at ``fs``, first sample at t = 0.
    fs : float
        Their sampling rate [Hz] (the model's or an integer multiple; see :func:`cut_windows`).
    stride : int or None, default=None
        Start-to-start distance of the windows [samples at the model's rate]; default one
        window for a model that combines evidence (independent cycles), else a tenth of one.
    q : array_like, shape (n, 6), or None
        The joint angles [rad] (encoders), for a model that reads them.
    allow_version_mismatch : bool, default=False
        Load an artifact of another release series (:func:`gluondiag.persist.load`).

    Returns
    -------
    RunDiagnosis

    Raises
    ------
    ValueError
        For a model that does not read all six joints (e.g. a stage-2 classifier of one
        joint) or predicts neither (k, 6) fault codes nor Table 3 labels, and for the bad
        signals :func:`cut_windows` refuses.

    Examples
    --------
    With ``model.zip`` from ``gluondiag train`` (``tests/test_cli_models.py`` diagnoses runs
    so with tiny models), six cycles of motion 1 with an inner-race defect at joint 3::

        from gluondiag.plant import Scenario, simulate
        run = simulate(Scenario(motion=1, cycles=6, faults="3=IF"))
        print(diagnose_run("model.zip", run.acc, run.fs, q=run.q).describe(truth="3=IF"))
    """
    spec = input_spec(model)
    _check_all_joints(spec)
    estimator = (persist.load(model, allow_version_mismatch=allow_version_mismatch)
                 if isinstance(model, (str, os.PathLike)) else model)
    combines = hasattr(estimator, "verdict")
    if combines and stride is None:
        stride = spec.n_steps
    windows = cut_windows(acc, fs, spec, stride, q=q)
    starts = np.arange(len(windows)) * _stride(spec, stride) / _window_rate(fs, spec)
    if combines:
        evidence = estimator.evidence(windows)
        codes = [estimator.verdict(evidence[i]).codes for i in range(len(evidence))]
        return RunDiagnosis.from_verdict(codes, starts, estimator.verdict(evidence))
    return RunDiagnosis.from_window_codes(_window_codes(estimator, windows), starts)


def _check_all_joints(spec: InputSpec) -> None:
    """A ValueError unless the model reads every joint's accelerometer."""
    if spec.channels is not None:
        missing = [c for c in layouts.ACCELEROMETERS if c not in spec.channels]
        if not missing:
            return
    elif spec.n_channels == labels.N_JOINTS:
        return
    raise ValueError(f"the model reads {spec.describe()}; diagnosing a run needs a model of all "
                     f"{labels.N_JOINTS} joints' channels (a stage-1 or per-joint model), not a "
                     f"fault-type classifier of one joint")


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
