"""The two-stage diagnoser: stage 1 finds the faulty joints, stage 2 types each one's fault."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_consistent_length, check_is_fitted

from gluondiag import channels as layouts
from gluondiag import labels
from gluondiag.validation import check_sampling_rate, validate_windows

from .factories import make_locator, make_typer
from .joint_mask import JointMaskClassifier
from .per_joint import PerJointClassifierMixin, check_fault_codes

MODES = ("multilabel", "paper")


class TwoStageDiagnoser(PerJointClassifierMixin, BaseEstimator):
    """Bearing-fault diagnosis of the six joints: which joints are faulty, then how.

    Stage 1 (``locator``) sees all channels of a window and learns which joints are faulty.
    Stage 2 (``typer``) sees one joint's channel and learns its fault type 1-5
    (:data:`gluondiag.labels.FAULT_TYPES`); it is trained on every faulty (window, joint)
    pair of the training data, whichever the joint, and at prediction applied to each joint
    stage 1 flags. Joints not flagged are healthy (0).

    Parameters
    ----------
    locator : classifier or None, default=None
        Stage 1, a classifier of windows (n_windows, n_steps, n_channels); cloned in ``fit``.
        None: :func:`make_locator` with ``fs`` (the envelope in the resonance band when
        ``fs`` resolves it, a :class:`~gluondiag.features.SequenceScaler` and a small
        :class:`~gluondiag.nets.LSTMClassifier`).
    typer : classifier or None, default=None
        Stage 2, a classifier of one joint's windows (n_pairs, n_steps, 1) (or of what
        ``typer_channel_transform`` returns); cloned in ``fit``. None: :func:`make_typer`
        (64x64 CWT scalograms and a small :class:`~gluondiag.nets.DCNNClassifier`).
    mode : {"paper", "multilabel"}, default="paper"
        "paper": stage 1 tells the labels of the paper's Table 3 (``Norm``, ``SF1``-``SF6``,
        ``MF1``-``MF6``) that occur in the training data, so only those joint combinations
        can be predicted. "multilabel": stage 1 is a :class:`JointMaskClassifier`, one
        binary clone of ``locator`` per joint, which handles any combination of joints
        (and costs up to six stage-1 models at prediction).
    joint_labels : sequence of str or None, default=None
        With mode="paper": the label set the training combinations must belong to, e.g.
        :data:`gluondiag.labels.SF_LABELS`; None: all of Table 3. Ignored with "multilabel".
    fs : float or None, default=None
        Sampling rate of the windows [Hz]: recorded in artifacts
        (:func:`gluondiag.persist.save`) and given to the default locator's envelope and
        the default typer's scalogram.
    typer_channel_transform : callable or None, default=None
        ``f(X, joint) -> inputs``: what stage 2 sees of joint ``joint`` (0-5) of windows
        ``X`` (n, n_steps, n_channels), one input per window. None: the joint's own channel,
        ``X[:, :, joint:joint + 1]``, which needs one channel per joint (6). A module-level
        function keeps the estimator picklable.
    channels : sequence of str or None, default=None
        The windows' channel layout (:mod:`gluondiag.channels`), e.g. ``WITH_ANGLES``: both
        stages then read only the accelerometers (the paper's models), stage 1 all six and
        stage 2 joint j's ``acc[j]`` (unless ``typer_channel_transform``). None: every channel
        goes to stage 1 and channel j to stage 2.

    Attributes
    ----------
    locator_ : classifier
        The fitted stage 1 (a :class:`JointMaskClassifier` with mode="multilabel").
    typer_ : classifier
        The fitted stage 2.
    stage1_classes_ : ndarray of shape (n_stage1_classes,)
        mode="paper": the stage-1 labels learned (e.g. ``["MF1", "Norm", "SF1"]``);
        "multilabel": the joint numbers 1-6, one binary output each.
    stage2_classes_ : ndarray of int, shape (n_types,)
        The fault codes (1-5) stage 2 learned.
    classes_ : ndarray of int, shape (6,)
        The fault codes 0-5, the last axis of ``predict_proba``.
    n_features_in_ : int
        Time steps per window seen in ``fit`` (scikit-learn's ``X.shape[1]``).
    n_channels_in_ : int
        Channels seen in ``fit``.
    accelerometers_ : ndarray of int or None
        With ``channels``: the channels of ``acc[1]`` … ``acc[6]`` in the layout.

    Notes
    -----
    ``predict`` is the two-stage decision: stage 1's prediction (its most probable label
    in mode="paper", each joint's own decision in "multilabel"), then stage 2's most
    probable type for each flagged joint. ``predict_proba`` combines the two stages' soft
    outputs per joint (see there); where stage 1 is unsure, its argmax over the last axis
    can differ from ``predict``.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.pipeline import TwoStageDiagnoser, make_baseline
    >>> rng = np.random.default_rng(0)
    >>> Y = np.zeros((60, 6), dtype=int)
    >>> Y[:20, 0], Y[20:40, 2] = 2, 5  # SF1 with fault type 2, SF3 with type 5, then Norm
    >>> X = rng.normal(scale=0.5, size=(60, 128, 6))
    >>> for (i, j), code in np.ndenumerate(Y):
    ...     X[i, :: 4 * code + 4, j] += 3.0 * (code > 0)  # impact spacing follows the type
    >>> typer = make_baseline("envelope", features__n_bins=8)
    >>> diagnoser = TwoStageDiagnoser(make_baseline("nbc"), typer)
    >>> diagnoser.fit(X, Y).stage1_classes_.tolist()
    ['Norm', 'SF1', 'SF3']
    >>> diagnoser.predict(X[[0, 25, 50]]).tolist()
    [[2, 0, 0, 0, 0, 0], [0, 0, 5, 0, 0, 0], [0, 0, 0, 0, 0, 0]]
    >>> diagnoser.score(X, Y)
    1.0
    """

    def __init__(
        self,
        locator=None,
        typer=None,
        *,
        mode="paper",
        joint_labels=None,
        fs=None,
        typer_channel_transform=None,
        channels=None,
    ):
        self.locator = locator
        self.typer = typer
        self.mode = mode
        self.joint_labels = joint_labels
        self.fs = fs
        self.typer_channel_transform = typer_channel_transform
        self.channels = channels

    # --- training -------------------------------------------------------------------------

    def fit(self, X, Y):
        """Train stage 1 on which joints are faulty and stage 2 on the faulty joints' types.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Training windows, one channel per joint (6) unless ``typer_channel_transform``
            says otherwise.
        Y : array-like of int, shape (n_windows, 6)
            Fault type of each joint, codes 0-5 (0 healthy); some must be faulty.

        Returns
        -------
        self : TwoStageDiagnoser

        Raises
        ------
        ValueError
            For windows that are not 3-D, hold NaN or infinity, or lack one channel per
            joint; ``Y`` not (n_windows, 6) codes 0-5 or without a faulty joint; with
            mode="paper", a joint combination outside ``joint_labels``.
        """
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        if self.fs is not None:
            check_sampling_rate(self.fs)
        self.accelerometers_ = None if self.channels is None else np.asarray(layouts.require(
            self.channels, layouts.ACCELEROMETERS, "the two-stage diagnoser"))
        X = self._validate_X(X, reset=True)
        Y = check_fault_codes(Y)
        check_consistent_length(X, Y)
        faulty = Y != 0
        if not faulty.any():
            raise ValueError(
                "Y has no faulty joint (every code is 0): stage 2 needs faulty joints to learn "
                "fault types from"
            )
        locator = self.locator if self.locator is not None else make_locator(fs=self.fs)
        typer = self.typer if self.typer is not None else make_typer(fs=self.fs)
        if self.mode == "paper":
            stage1_targets = self._paper_labels(faulty)
            self.locator_ = clone(locator).fit(self._stage1_X(X), stage1_targets)
            self.stage1_classes_ = self.locator_.classes_
        else:
            self.locator_ = JointMaskClassifier(clone(locator)).fit(self._stage1_X(X), faulty)
            self.stage1_classes_ = np.arange(1, labels.N_JOINTS + 1)
        inputs, rows, joints = self._stage2_inputs(X, faulty)
        self.typer_ = clone(typer).fit(inputs, Y[rows, joints])
        self.stage2_classes_ = np.asarray(self.typer_.classes_)
        self.classes_ = np.arange(labels.N_FAULT_TYPES)
        return self

    def _paper_labels(self, faulty: np.ndarray) -> np.ndarray:
        """Table-3 label names of the training masks, or a ValueError naming the misfit."""
        label_set = labels.ALL_LABELS if self.joint_labels is None else self.joint_labels
        labels.label_to_mask(label_set)  # an unknown name is reported as such, not as a misfit
        try:
            return labels.mask_to_label(faulty, label_set)
        except ValueError as exc:
            raise ValueError(
                f"mode='paper' learns the joint combinations of the paper's label tables: "
                f"{exc}; use mode='multilabel' (--mode multilabel on the command line) for any "
                f"combination"
            ) from exc

    # --- prediction -----------------------------------------------------------------------

    def predict(self, X):
        """Fault type of every joint: stage 1's faulty joints, typed by stage 2.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Windows with the steps and channels of ``fit``.

        Returns
        -------
        Y : ndarray of int, shape (n_windows, 6)
            Codes 0-5; 0 where stage 1 found the joint healthy.
        """
        check_is_fitted(self)
        X = self._validate_X(X, reset=False)
        return self._typed(X, self._stage1_masks(X))

    def predict_proba(self, X):
        """Probability of each fault type at each joint, both stages combined.

        For window i and joint j, with ``p`` stage 1's probability that the joint is faulty
        and ``q_k`` stage 2's probability of type k on the joint's channel::

            proba[i, j, 0] = 1 - p
            proba[i, j, k] = p * q_k     (k = 1 … 5; 0 for types stage 2 never saw)

        so each ``proba[i, j]`` sums to 1. ``p`` is, in mode="paper", the summed
        probability of the stage-1 labels that include joint j, and in "multilabel" that
        joint's binary classifier's. Stage 2 runs on all six joints here (``predict`` runs it
        on the flagged ones only).

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Windows with the steps and channels of ``fit``.

        Returns
        -------
        proba : ndarray of shape (n_windows, 6, 6)
            Axes: window, joint (0-5), fault code (0-5, ``classes_``).
        """
        check_is_fitted(self)
        X = self._validate_X(X, reset=False)
        p_faulty = self._stage1_fault_proba(X)
        every_joint = np.ones_like(p_faulty, dtype=bool)
        inputs, rows, joints = self._stage2_inputs(X, every_joint)
        type_proba = np.zeros((len(rows), labels.N_FAULT_TYPES))
        type_proba[:, self.stage2_classes_] = self.typer_.predict_proba(inputs)
        proba = np.empty(p_faulty.shape + (labels.N_FAULT_TYPES,))
        proba[rows, joints] = p_faulty[rows, joints, np.newaxis] * type_proba
        proba[..., 0] = 1.0 - p_faulty
        return proba

    def score(self, X, Y, sample_weight=None):
        """Exact-match accuracy: the share of windows whose six joints are all right.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Windows.
        Y : array-like of int, shape (n_windows, 6)
            True fault codes.
        sample_weight : array-like of shape (n_windows,) or None, default=None
            Window weights.

        Returns
        -------
        score : float
        """
        Y = check_fault_codes(Y)
        check_consistent_length(X, Y, sample_weight)
        return float(np.average(np.all(self.predict(X) == Y, axis=1), weights=sample_weight))

    def stage_scores(self, X, Y) -> dict[str, float]:
        """Accuracies of each stage and of the whole, as the paper reports them.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Windows.
        Y : array-like of int, shape (n_windows, 6)
            True fault codes.

        Returns
        -------
        scores : dict
            ``"stage1"``: share of windows whose set of faulty joints stage 1 finds exactly;
            ``"stage2"``: stage 2's accuracy on the truly faulty (window, joint) pairs, as if
            stage 1 were right (nan without faulty joints); ``"joint"``: share of (window,
            joint) pairs the two stages get right; ``"exact_match"``: ``score(X, Y)``.
        """
        check_is_fitted(self)
        X = self._validate_X(X, reset=False)
        Y = check_fault_codes(Y)
        check_consistent_length(X, Y)
        faulty = Y != 0
        predicted = self._typed(X, self._stage1_masks(X))
        stage2 = self._typed(X, faulty)[faulty] == Y[faulty]
        return {
            "stage1": float(np.mean(np.all((predicted != 0) == faulty, axis=1))),
            "stage2": float(np.mean(stage2)) if stage2.size else float("nan"),
            "joint": float(np.mean(predicted == Y)),
            "exact_match": float(np.mean(np.all(predicted == Y, axis=1))),
        }

    # --- the stages -----------------------------------------------------------------------

    def _stage1_X(self, X: np.ndarray) -> np.ndarray:
        """What stage 1 reads: every channel, or the accelerometers of the layout."""
        return X if self.accelerometers_ is None else X[:, :, self.accelerometers_]

    def _stage1_masks(self, X: np.ndarray) -> np.ndarray:
        """(n, 6) bool: the joints stage 1 finds faulty."""
        decision = self.locator_.predict(self._stage1_X(X))
        if self.mode == "paper":
            return labels.label_to_mask(decision).reshape(len(X), labels.N_JOINTS)
        return decision

    def _stage1_fault_proba(self, X: np.ndarray) -> np.ndarray:
        """(n, 6): stage 1's probability that each joint is faulty."""
        proba = self.locator_.predict_proba(self._stage1_X(X))
        if self.mode == "paper":
            return proba @ labels.label_to_mask(self.stage1_classes_)
        return proba

    def _typed(self, X: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(n, 6) codes: stage 2's type where ``mask`` is True, 0 elsewhere."""
        types = np.zeros(mask.shape, dtype=int)
        if mask.any():
            inputs, rows, joints = self._stage2_inputs(X, mask)
            types[rows, joints] = self.typer_.predict(inputs)
        return types

    def _stage2_inputs(self, X: np.ndarray, mask: np.ndarray):
        """Stage-2 inputs of the (window, joint) pairs where ``mask`` (n, 6) is True.

        Returns the inputs, one per pair, and the pairs' window and joint indices; pairs are
        grouped by joint so that each joint's channels are taken in one call.
        """
        joints, rows = np.nonzero(mask.T)
        per_joint = [
            self._joint_inputs(X[rows[joints == joint]], joint) for joint in np.unique(joints)
        ]
        return np.concatenate(per_joint), rows, joints

    def _joint_inputs(self, X: np.ndarray, joint: int):
        if self.typer_channel_transform is not None:
            return np.asarray(self.typer_channel_transform(X, int(joint)))
        channel = joint if self.accelerometers_ is None else self.accelerometers_[joint]
        return X[:, :, channel : channel + 1]

    def _validate_X(self, X, *, reset: bool) -> np.ndarray:
        X = validate_windows(self, X, reset=reset)
        if reset and self.channels is not None and X.shape[2] != len(self.channels):
            raise ValueError(f"X has {X.shape[2]} channels, but the layout names "
                             f"{len(self.channels)}: {', '.join(self.channels)}")
        if reset and self.channels is None and self.typer_channel_transform is None \
                and X.shape[2] != labels.N_JOINTS:
            raise ValueError(
                f"X has {X.shape[2]} channels, but stage 2 reads joint j from channel j and "
                f"needs one channel per joint ({labels.N_JOINTS}); give a "
                f"typer_channel_transform for other layouts"
            )
        return X
