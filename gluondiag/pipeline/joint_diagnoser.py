"""The per-joint diagnoser: order-tracking features, then detect, type and size each joint."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.dummy import DummyClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import GroupKFold, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_consistent_length, check_is_fitted

from .. import channels as layouts
from .. import labels
from ..bearing import LINE_FAMILIES
from ..features import OrderTrackingFeatures
from ..metrics.scores import joint_scores
from ..validation import check_sampling_rate, validate_windows
from .calibration import HealthyReference
from .evidence import (DEFAULT_FALSE_ALARM_RATE, JointEvidence, JointVerdict, combined_statistic,
                       false_alarm_thresholds, mean_over)
from ._joint_designs import N_TYPES, JointDesigns, _band_templates
from ._joint_verdict import JointVerdicts, _beside_faulty, _slot_ids, _softmax
from .per_joint import PerJointClassifierMixin, check_fault_codes



class JointDiagnoser(JointVerdicts, JointDesigns, PerJointClassifierMixin, BaseEstimator):
    """Bearing diagnosis of each joint from its accelerometer and its encoder angle.

    Features are computed order tracking (:class:`~gluondiag.features.OrderTrackingFeatures`):
    each joint's resonance-band envelope resampled in its motor-shaft angle and read at the
    bearing orders. Then, per joint:

    1. **detection** (stage 1): a logistic regression of the order lines scores the joint; the
       score is standardised by a healthy reference
       (:class:`~gluondiag.pipeline.calibration.HealthyReference`) that follows what the
       encoders and the neighbouring sensors say about the window, not the program: the
       joint, its shaft's revolutions and speed, and how much louder its lines are in the
       neighbours' channels than in its own (a faulty neighbour whose shaft turns in step
       rings at this joint's orders, loudest at its own sensor). The joint is faulty when the
       standardised score exceeds a threshold that only
       ``false_alarm_rate`` of healthy joints exceed, with probability
       ``false_alarm_confidence`` over the draw of the training runs (a tolerance bound on
       the independent healthy (run, joint) slots, not only on average). Both are read from
       out-of-fold scores (``cv`` folds by run, ``groups``), which the final detector did not
       train on, so they hold on new runs;
    2. **fault type** (stage 2) of a detected joint, 1-6, from the order lines (outer or inner
       race) and from how the line power and the line levels spread over the resonance band
       (the direction of the defect force);
    3. **defect width** [m] with an interval (split-conformal, ``width_coverage``, on the
       out-of-fold errors of the faulty joints the detector finds), from the absolute line
       levels (the Hertz impact force grows with the width) of the joint and the fault type
       found, when ``fit`` is given the training widths;
    4. **not observable** (:data:`gluondiag.labels.NOT_OBSERVABLE`) for a joint whose shaft
       turned less than ``min_revolutions`` in the window: no impacts, so no verdict, never a
       silent "healthy".

    One model serves all six joints (a joint indicator is among its inputs), so a joint with
    few faulty training examples learns from the others.

    Consecutive windows of a run (one motion cycle each) combine into one verdict
    (:meth:`verdict`): the mean standardised score of the ``k`` windows, each capped at the
    one-window threshold (:func:`~gluondiag.pipeline.evidence.combined_statistic`: one loud
    window counts for one alarm's worth, no more), is tested against the threshold of ``k``
    windows, the same false-alarm rate with less spread, so smaller defects
    are found from a minute of running than from one cycle. The scores of one healthy joint in
    one run are not independent from cycle to cycle (``cycle_correlation``: what a run repeats,
    its program above all): their mean keeps that share of one score's spread, which sets how
    far the threshold comes down. By default it is measured on the training runs, from the
    out-of-fold scores of windows of one run that share no samples (``fit``'s
    ``window_start``) and hold a whole cycle of their program (``cycle_s``: such windows
    repeat what the program does to a healthy joint, as a robot repeating its program does),
    as an upper bound at ``false_alarm_confidence``, so that six cycles do not raise the
    false-alarm rate above one cycle's. A healthy joint beside a faulty one repeats more: its
    neighbour's lines fall on its orders in every cycle where a program moves the two in step.
    The joints found faulty are confirmed strongest first, and one beside a joint already
    confirmed is held to thresholds set on the healthy training joints beside a faulty one
    (``thresholds_beside_``: their scores' heavier tail for one window, their cycles'
    correlation for several): it is flagged only where its own evidence stands once what its
    neighbour puts at its orders is left out.

    Parameters
    ----------
    fs : float
        Sampling rate of the windows [Hz] (the resonance band must lie below its Nyquist
        frequency: 10 kHz windows, not the paper's 100 Hz).
    channels : sequence of str, default=gluondiag.channels.WITH_ANGLES
        The windows' channel layout; it must hold every ``acc[j]`` and ``q[j]``.
    false_alarm_rate : float, default=0.01
        Share of healthy joints called faulty, in (0, 1).
    false_alarm_confidence : float or None, default=0.9
        Probability that the false-alarm rate on new runs stays at or below
        ``false_alarm_rate`` (:func:`~gluondiag.pipeline.evidence.false_alarm_thresholds`),
        in (0, 1); the fewer the healthy training runs, the higher the threshold it takes.
        None: the rate holds on average only (the conformal threshold).
    min_revolutions : float, default=5.0
        Motor revolutions a joint must turn in a window to be judged (about 18 outer-race ball
        passes).
    max_windows : int, default=12
        Longest evidence :meth:`verdict` combines, in windows (the latest ones).
    cycle_correlation : float or "auto", default="auto"
        Correlation of a healthy joint's scores in two cycles of one run, in [0, 1). "auto":
        measured in ``fit`` (:func:`~gluondiag.pipeline.evidence.cycle_correlation`) from the
        training windows of a run that share no samples (``window_start``) and, with
        ``cycle_s``, hold a whole cycle of their program, its upper bound at
        ``false_alarm_confidence``; ``DEFAULT_CYCLE_CORRELATION`` (0.25) where fewer than
        ``MIN_CORRELATION_SLOTS`` healthy (run, joint) slots have two such windows
        (overlapping windows cannot tell it).
    width_coverage : float, default=0.9
        Coverage of the defect-width interval, in (0, 1).
    C : float, default=1.0
        Inverse L2 regularisation of the detector's and the typer's logistic regressions.
    cv : int, default=5
        Folds (by run) of the out-of-fold scores that set the thresholds and calibrate.
    features : OrderTrackingFeatures or None, default=None
        The order-tracking front end; None: ``OrderTrackingFeatures(fs, channels=channels,
        n_jobs=n_jobs)``, the arm's six joints. Cloned in ``fit``. Another machine's units
        (shafts with a bearing, an accelerometer and an angle each) come in as its
        ``gear_ratio`` and ``neighbours``: ``Y`` is then (n_windows, n_units) and every
        per-joint output has that many columns.
    random_state : int, default=0
        Seed of the threshold's Monte Carlo draws.
    n_jobs : int or None, default=None
        Processes of the default front end's feature extraction (joblib; None: one).
    verbose : int, default=0
        1: a progress bar of the feature extraction in ``fit``.

    Attributes
    ----------
    features_ : OrderTrackingFeatures
        The fitted front end.
    n_units_, neighbours_ : int, tuple
        Its units (the arm's 6 joints) and each unit's neighbours (0-based).
    detector_, typer_ : Pipeline or DummyClassifier
        Stage 1 (faulty or not) and stage 2 (code 1-6) on per-joint feature rows.
    sizer_ : Pipeline or None
        The width regression [mm] (None when ``fit`` had no widths).
    healthy_reference_ : HealthyReference
        Location and spread of the out-of-fold healthy scores under the window's conditions,
        which standardise the scores.
    thresholds_ : ndarray of shape (max_windows,)
        Threshold of the mean standardised score of 1 … ``max_windows`` windows.
    thresholds_beside_ : ndarray of shape (max_windows,)
        The same for a joint beside one found faulty, from the healthy training joints beside
        a faulty one: for one window, the share of their scores above it at most the share of
        all healthy scores above ``thresholds_[0]``; for several, from their correlation.
        Never lower than ``thresholds_``.
    cycle_correlation_beside_, cycle_correlation_beside_slots_ : float, int
        That correlation and the slots it was measured on (0: ``cycle_correlation_``).
    cycle_correlation_ : float
        The correlation the thresholds of several windows assume.
    cycle_correlation_slots_ : int
        Healthy (run, joint) slots of the training runs it was measured on (0: the parameter or
        the default).
    calibration_ : (float, float)
        Slope and intercept turning a standardised score into the log-odds of a defect (Platt
        scaling of the out-of-fold scores).
    prior_log_odds_ : float
        Log-odds of a defect among the observable training joints.
    type_prior_ : ndarray of shape (5,)
        Share of each fault type 1-6 among the faulty training joints.
    band_templates_ : ndarray of shape (6, 5, n_shares)
        Mean band profile (``*_share_*`` features) of each fault type 1-6 at each joint over
        the faulty training joints (zeros where the type never occurred there).
    profile_templates_ : ndarray of shape (6, 5, n_profiles)
        The same for the line-excess profiles (``*_bin_z_*``, less their mean over the band).
    width_halfwidth_m_ : ndarray of shape (2,)
        Half-width [m] of the width interval of a joint without and with a faulty neighbour
        (whose impacts add to its levels; found faulty at prediction): the ``width_coverage``
        quantile of the out-of-fold width errors of the faulty joints found from one window;
        NaN without a width model. A verdict of k windows narrows it by
        ``sqrt(rho + (1 - rho) / k)``, ``rho`` = ``width_correlation_``.
    width_correlation_ : float
        Upper bound (``false_alarm_confidence``) of the correlation of a faulty joint's width
        errors in two windows of a run that share no samples and each hold a whole cycle of
        its program (``fit`` with ``window_start``); 1 where it cannot be measured.
    stage1_classes_ : ndarray
        The joint numbers 1-6 (one detection each).
    stage2_classes_ : ndarray of int
        The fault codes the typer learned.
    classes_ : ndarray of int, shape (6,)
        Fault codes 0-6 (6: the ball fault), the last axis of ``predict_proba``.
    n_features_in_, n_channels_in_ : int
        Time steps and channels per window seen in ``fit``.
    oof_scores_ : dict
        Out-of-fold ``"score"``, its standardised ``"z"``, ``"faulty"`` and ``"joint"`` (0-5) of
        the observable training slots (for the calibration report).

    Examples
    --------
    >>> import tempfile
    >>> from gluondiag.data import make_dataset
    >>> folder = tempfile.TemporaryDirectory()
    >>> data = make_dataset("sf", out=folder.name, scale="tiny", sampling="cycle",
    ...                     window=40_000, stride=10_000, progress=False, seed=1)
    >>> train, test = data.train_test()  # 4 s windows at 10 kHz, accelerometers and angles
    >>> model = JointDiagnoser(fs=10_000.0).fit(
    ...     train.X, train.y, defect_width=train.defect_width, groups=train.groups)
    >>> model.predict(test.X).shape, model.predict_width(test.X)[0].shape  # per window, joint
    ((7, 6), (7, 6))
    >>> scores = model.stage_scores(test.X, test.y)  # held-out runs, each window alone
    >>> scores["detection_rate"] > 0.8, scores["false_alarm_rate"] < 0.05
    (True, True)
    >>> folder.cleanup()
    """

    def __init__(self, fs, *, channels=layouts.WITH_ANGLES,
                 false_alarm_rate=DEFAULT_FALSE_ALARM_RATE, false_alarm_confidence=0.9,
                 min_revolutions=5.0, max_windows=12, cycle_correlation="auto",
                 width_coverage=0.9, C=1.0, cv=5, features=None, random_state=0,
                 n_jobs=None, verbose=0):
        self.fs = fs
        self.channels = channels
        self.false_alarm_rate = false_alarm_rate
        self.false_alarm_confidence = false_alarm_confidence
        self.min_revolutions = min_revolutions
        self.max_windows = max_windows
        self.cycle_correlation = cycle_correlation
        self.width_coverage = width_coverage
        self.C = C
        self.cv = cv
        self.features = features
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.verbose = verbose

    # --- training -------------------------------------------------------------------------

    def fit(self, X, Y, defect_width=None, groups=None, window_start=None, cycle_s=None):
        """Learn detection, fault type and (with ``defect_width``) defect width.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)
            Training windows in the layout ``channels``.
        Y : array-like of int, shape (n_windows, 6)
            Fault code of each joint, 0-6 (6: a ball defect); healthy and faulty joints are
            both needed.
        defect_width : array-like of shape (n_windows, 6) or None
            Defect width of each joint [m] (any value where healthy); None: no width model.
        groups : array-like of shape (n_windows,) or None
            Run of each window. The out-of-fold scores are split by run, so that overlapping
            windows of a run never straddle a fold; None: each window is its own run.
        window_start : array-like of shape (n_windows,) or None
            Start of each window within its run [samples] (``Dataset.window_start``): with
            ``cycle_correlation="auto"``, windows of a run that share no samples measure the
            correlation of a run's cycles.
        cycle_s : array-like of shape (n_windows,) or None
            The cycle of each window's program as played [s] (``Dataset.cycle_s``; NaN where
            it does not repeat). Given, the correlation is measured on the windows that hold a
            whole cycle of their program: as a robot repeating its program every window
            does, they repeat whatever the program does to a healthy joint's score, which two
            windows of different parts of a longer program do not. None: on all windows.

        Returns
        -------
        self : JointDiagnoser
        """
        self._check_params()
        X = validate_windows(self, X, reset=True)
        front = OrderTrackingFeatures(self.fs, channels=self.channels, n_jobs=self.n_jobs) \
            if self.features is None else self.features
        ratio = getattr(front, "gear_ratio", None)
        units = labels.N_JOINTS if ratio is None else np.size(ratio)   # the front end's units
        Y = check_fault_codes(Y, labels.N_PLANT_FAULT_TYPES, units)
        self.reads_ball_ = bool(np.any(Y == labels.BALL_FAULT.code))
        check_consistent_length(X, Y)
        groups = np.arange(len(X)) if groups is None else np.asarray(groups)
        check_consistent_length(X, groups)
        starts = None if window_start is None else np.asarray(window_start, dtype=float)
        if starts is not None:
            check_consistent_length(X, starts)
            if cycle_s is not None:
                cycle_s = np.asarray(cycle_s, dtype=float)
                check_consistent_length(X, cycle_s)
                if np.any(cycle_s <= 0) or np.any(np.isinf(cycle_s)):
                    raise ValueError("cycle_s must be positive and finite [s], NaN where a "
                                     "program does not repeat")
                whole = cycle_s * self.fs <= X.shape[1]   # NaN: never
                starts = np.where(whole, starts, np.nan)
        widths = None if defect_width is None else _check_widths(defect_width, Y)
        self.features_ = clone(front).fit(X, Y)
        self.n_units_, self.neighbours_ = self.features_.n_units_, self.features_.neighbours_
        rows, joint, observable = self._rows(X, progress=bool(self.verbose))
        faulty = Y.ravel() != 0
        slot_groups = np.repeat(groups, self.n_units_)
        if not (faulty[observable].any() and (~faulty[observable]).any()):
            raise ValueError("fit needs healthy and faulty joints that turned at least "
                             f"min_revolutions={self.min_revolutions} in their windows")
        slot_starts = None if starts is None else np.repeat(starts, self.n_units_)[observable]
        beside = _beside_faulty(Y != 0, self.neighbours_).ravel()
        self._fit_detector(self._detection_design(rows, joint)[observable], faulty[observable],
                           slot_groups[observable], joint[observable], slot_starts,
                           self._reference_covariates(rows, joint)[observable],
                           beside[observable])
        typed = observable & faulty
        codes = Y.ravel()[typed]
        self.band_templates_ = _band_templates(rows[typed][:, self._columns("shares")],
                                               joint[typed], codes, self.n_units_)
        self.profile_templates_ = _band_templates(self._profiles(rows[typed]), joint[typed],
                                                  codes, self.n_units_)
        type_design = self._type_design(rows[typed], joint[typed])
        self.typer_ = (_logistic(self.C).fit(type_design, codes) if np.unique(codes).size > 1
                       else DummyClassifier(strategy="most_frequent").fit(type_design, codes))
        self.stage2_classes_ = np.asarray(self.typer_.classes_)
        self.type_prior_ = np.bincount(codes - 1, minlength=N_TYPES) / codes.size
        found = np.zeros(len(rows), dtype=bool)  # out of fold, from one window
        found[observable] = self.oof_scores_["z"] > self.thresholds_[0]
        self._fit_sizer(rows, joint, typed, codes, widths, slot_groups,
                        beside, found[typed],
                        None if starts is None else np.repeat(starts, self.n_units_)[typed])
        self.stage1_classes_ = np.arange(1, self.n_units_ + 1)
        self.classes_ = np.arange(labels.N_PLANT_FAULT_TYPES)
        return self

    def _check_params(self) -> None:
        check_sampling_rate(self.fs)
        if self.features is None:     # the arm's (a machine's own features check theirs)
            layouts.require(self.channels, layouts.WITH_ANGLES, "the per-joint diagnoser")
        for name in ("false_alarm_rate", "width_coverage", "false_alarm_confidence"):
            value = getattr(self, name)
            if name == "false_alarm_confidence" and value is None:
                continue
            if not (isinstance(value, (int, float)) and 0.0 < value < 1.0):
                raise ValueError(f"{name} must be in (0, 1), got {value!r}")
        if not (self.cycle_correlation == "auto"
                or (isinstance(self.cycle_correlation, (int, float))
                    and 0.0 <= self.cycle_correlation < 1.0)):
            raise ValueError(f"cycle_correlation must be 'auto' or in [0, 1), got "
                             f"{self.cycle_correlation!r}")
        if not (np.isfinite(self.min_revolutions) and self.min_revolutions >= 0):
            raise ValueError(f"min_revolutions must be >= 0, got {self.min_revolutions!r}")
        for name, minimum in (("max_windows", 1), ("cv", 2)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                    or value < minimum:
                raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
        if not (np.isfinite(self.C) and self.C > 0):
            raise ValueError(f"C must be positive, got {self.C!r}")

    def _fit_detector(self, design, faulty, groups, joint, starts, covariates,
                      beside) -> None:
        n_folds = min(self.cv, np.unique(groups).size)
        if n_folds < 2:
            raise ValueError("fit needs windows of at least 2 runs (groups) to set the "
                             "false-alarm threshold on runs the detector did not train on")
        scores = cross_val_predict(_logistic(self.C), design, faulty, groups=groups,
                                   cv=GroupKFold(n_folds), method="decision_function")
        self.detector_ = _logistic(self.C).fit(design, faulty)
        healthy = ~faulty
        self.healthy_reference_ = HealthyReference(n_indicators=self.n_units_).fit(
            scores[healthy], covariates[healthy])
        # the windows of one run overlap: the independent healthy scores are (run, joint) slots
        n_slots = np.unique(_slot_ids(groups, joint)[healthy]).size
        z = self.healthy_reference_.standardise(scores, covariates)
        self._fit_cycle_correlation(z[healthy], groups[healthy], joint[healthy],
                                    None if starts is None else starts[healthy])
        self.thresholds_ = false_alarm_thresholds(
            z[healthy], self.false_alarm_rate, self.max_windows, self.cycle_correlation_,
            self.random_state, confidence=self.false_alarm_confidence,
            n_independent=n_slots)
        near = healthy & beside
        self._fit_beside_thresholds(z[healthy], n_slots, z[near], groups[near], joint[near],
                                    None if starts is None else starts[near])
        platt = LogisticRegression(C=1e6).fit(z[:, None], faulty)
        self.calibration_ = (float(platt.coef_[0, 0]), float(platt.intercept_[0]))
        self.prior_log_odds_ = float(np.log(faulty.mean() / (1.0 - faulty.mean())))
        self.oof_scores_ = {"score": scores, "z": z, "faulty": faulty, "joint": joint}

    # --- evidence and verdicts ------------------------------------------------------------

    def evidence(self, X) -> JointEvidence:
        """Each window's detection score, observability, type log-probabilities and width.

        Parameters
        ----------
        X : array-like of shape (n_windows, n_steps, n_channels)

        Returns
        -------
        JointEvidence
        """
        check_is_fitted(self)
        X = validate_windows(self, X, reset=False)
        return self.evidence_of_features(self.features_.joint_features(X))

    def evidence_of_features(self, features) -> JointEvidence:
        """:meth:`evidence` of windows whose features are given:
        ``features_.joint_features(X)`` (what a cache of judged runs keeps: 47 kB for six
        10 s windows of the arm, whose samples take 58 MB as float64).

        Parameters
        ----------
        features : array-like of shape (n_windows, n_units, n_features)
            ``features_.joint_features(X)``: ``n_units_`` units of
            ``features_.n_joint_features_`` features each.

        Returns
        -------
        JointEvidence
        """
        check_is_fitted(self)
        features = np.asarray(features, dtype=float)
        expected = (self.n_units_, self.features_.n_joint_features_)
        if features.ndim != 3 or features.shape[1:] != expected:
            raise ValueError(f"features must be (n_windows, {expected[0]}, {expected[1]}) "
                             f"(features_.joint_features), got {features.shape}")
        rows, joint, observable = self._rows_of(features)
        shape = (len(features), self.n_units_)
        score = self.detector_.decision_function(self._detection_design(rows, joint))
        type_log_proba = np.full((len(rows), N_TYPES), -np.inf)
        known = self.stage2_classes_ - 1
        with np.errstate(divide="ignore"):
            type_log_proba[:, known] = np.log(
                self.typer_.predict_proba(self._type_design(rows, joint)))
        width = np.full((len(rows), N_TYPES), np.nan)
        if self.sizer_ is not None:  # every slot sized as each type, in one call
            codes = np.repeat(np.arange(1, N_TYPES + 1), len(rows))
            design = self._size_design(np.tile(rows, (N_TYPES, 1)), np.tile(joint, N_TYPES),
                                       codes, np.tile(self._neighbour_lines(rows), (N_TYPES, 1)))
            width = 1e-3 * np.maximum(self.sizer_.predict(design), 0.0).reshape(N_TYPES, -1).T
        z = self.healthy_reference_.standardise(score, self._reference_covariates(rows, joint))
        columns = self.features_.columns
        levels = rows[:, list(columns(("levels",)))]
        return JointEvidence(score=score.reshape(shape), z=z.reshape(shape),
                             observable=observable.reshape(shape),
                             type_log_proba=type_log_proba.reshape(shape + (N_TYPES,)),
                             width_m=width.reshape(shape + (N_TYPES,)),
                             revolutions=rows[:, columns(("revolutions",))[0]].reshape(shape),
                             log_speed=rows[:, columns(("speed",))[0]].reshape(shape),
                             line_level=levels.reshape(shape + (len(LINE_FAMILIES),)))

    def verdict(self, evidence: JointEvidence) -> JointVerdict:
        """One diagnosis per joint from consecutive windows of a run (the last ``max_windows``).

        The mean standardised score of the windows that observed a joint (each capped at the
        one-window threshold where there are several) is tested against the threshold of that
        many windows (``thresholds_beside_`` for a joint beside a stronger one found
        faulty), and turned into a probability as one window's statistic at the same
        distance from its threshold (for a joint found faulty, from the uncapped mean: many
        loud cycles are more certain than one); the type is the one most probable over those
        windows, the width the mean of their estimates for that type.

        Parameters
        ----------
        evidence : JointEvidence
            Of consecutive windows, e.g. ``evidence(windows_of_a_run)``.

        Returns
        -------
        JointVerdict
        """
        check_is_fitted(self)
        if len(evidence) == 0:
            raise ValueError("a verdict needs the evidence of at least one window")
        recent = evidence.last(self.max_windows)
        observed = recent.observable
        counts = observed.sum(axis=0)
        seen = counts > 0
        mean_score = combined_statistic(recent.z, observed, self.thresholds_[0])
        length = np.maximum(counts, 1) - 1
        threshold, detected = self._explained_away(
            mean_score, np.where(seen, self.thresholds_[length], np.nan),
            np.where(seen, self.thresholds_beside_[length], np.nan))
        type_log = np.sum(np.where(observed[..., None], recent.type_log_proba, 0.0), axis=0)
        likeliest = np.argmax(type_log, axis=1) + 1
        explained_by = self._in_step_explained(recent, detected, likeliest)
        detected &= explained_by == 0
        codes = np.where(detected, likeliest, 0)
        codes[~seen] = labels.NOT_OBSERVABLE
        # k windows: the statistic rescaled so that the threshold of k maps onto that of one;
        # a joint found faulty reads its windows uncapped (many loud cycles are more certain
        # than one), a joint found healthy capped (one loud cycle does not make it likely faulty)
        evidence_mean = np.where(detected, mean_over(observed, recent.z),
                                 np.where(explained_by > 0, np.minimum(mean_score, threshold),
                                          mean_score))
        single_window = evidence_mean * self.thresholds_[0] / threshold
        log_odds = np.where(seen, self._calibrated(single_window), self.prior_log_odds_)
        p_faulty = 1.0 / (1.0 + np.exp(-log_odds))
        type_proba = np.where(seen[:, None], _softmax(type_log), self.type_prior_)
        proba = np.column_stack([1.0 - p_faulty, p_faulty[:, None] * type_proba])
        width_of_type = np.take_along_axis(recent.width_m, (likeliest - 1)[None, :, None],
                                           axis=2)[..., 0]
        width = np.where(detected, mean_over(observed, width_of_type), np.nan)
        # the mean of k windows' estimates: its error shrinks as a mean of errors that
        # correlate width_correlation_ (older artifacts: 1, the one-window interval)
        rho = getattr(self, "width_correlation_", 1.0)
        halfwidth = (self.width_halfwidth_m_[
            _beside_faulty(detected[None], self.neighbours_)[0].astype(int)]
                     * np.sqrt(rho + (1.0 - rho) / np.maximum(counts, 1)))
        interval = np.column_stack([np.maximum(width - halfwidth, 0.0), width + halfwidth])
        return JointVerdict(codes=codes, p_faulty=p_faulty, proba=proba, width_m=width,
                            width_interval_m=interval, statistic=mean_score,
                            threshold=threshold, n_windows=counts, explained_by=explained_by)

    # --- per-window predictions -----------------------------------------------------------

    def decision_function(self, X):
        """Detection score (n_windows, 6): the detector's log-odds of a defect per joint."""
        return self.evidence(X).score

    def predict(self, X):
        """Fault code of every joint of every window, each window judged alone.

        Returns
        -------
        Y : ndarray of int, shape (n_windows, 6)
            Codes 0-6, or :data:`gluondiag.labels.NOT_OBSERVABLE` (-2) where the joint did not
            turn ``min_revolutions`` in the window.
        """
        return np.stack([verdict.codes for verdict in self.window_verdicts(X)])

    def predict_proba(self, X):
        """Probability of each fault code 0-6 per window and joint, (n_windows, 6, 7).

        ``proba[..., 0]`` is one minus the calibrated probability of a defect (Platt scaling of
        out-of-fold scores); the fault types share the rest by the typer's probabilities. A
        joint that is not observable gets the training prior. (:meth:`verdict` gives the same
        for several windows, their statistic mapped onto one window's by the ratio of the
        thresholds, so that every evidence length puts its threshold at the same probability.)
        """
        return np.stack([verdict.proba for verdict in self.window_verdicts(X)])

    def predict_width(self, X):
        """Defect width [m] of each detected joint, (n_windows, 6), and its interval
        (n_windows, 6, 2); NaN where no defect is detected."""
        if self.sizer_ is None:
            raise ValueError("this JointDiagnoser was fitted without defect_width: it has no "
                             "width model")
        verdicts = self.window_verdicts(X)
        return (np.stack([v.width_m for v in verdicts]),
                np.stack([v.width_interval_m for v in verdicts]))

    def window_verdicts(self, X) -> list[JointVerdict]:
        """The verdict of each window alone, from one pass of the features: what
        :meth:`predict`, :meth:`predict_proba` and :meth:`predict_width` read."""
        evidence = self.evidence(X)
        return [self.verdict(evidence[i]) for i in range(len(evidence))]

    def score(self, X, Y, sample_weight=None):
        """Exact-match accuracy: the share of windows whose six joints are all right."""
        Y = check_fault_codes(Y, labels.N_PLANT_FAULT_TYPES, self.n_units_)
        check_consistent_length(X, Y, sample_weight)
        return float(np.average(np.all(self.predict(X) == Y, axis=1), weights=sample_weight))

    def stage_scores(self, X, Y) -> dict[str, float]:
        """Detection, typing and overall scores on windows judged one by one.

        Returns
        -------
        scores : dict
            ``"stage1"``: share of windows whose set of faulty joints is found exactly;
            ``"stage2"``: share of the detected faulty joints typed right; ``"joint"``: share
            of (window, joint) slots right; ``"exact_match"``; ``"false_alarm_rate"``: share of
            healthy slots called faulty; ``"detection_rate"``: share of faulty slots detected;
            ``"not_observable"``: share of slots not observable (counted wrong above);
            ``"joint_observed"`` and ``"exact_observed"``: the same as ``"joint"`` and
            ``"exact_match"`` over the observable slots only (a joint that did not turn
            cannot be judged by any method; the encoders tell which).
        """
        Y = check_fault_codes(Y, labels.N_PLANT_FAULT_TYPES, self.n_units_)
        predicted = self.predict(X)
        check_consistent_length(predicted, Y)
        return joint_scores(predicted, Y)

def _logistic(C: float):
    return make_pipeline(StandardScaler(), LogisticRegression(C=C, max_iter=5000))


def _check_widths(defect_width, Y) -> np.ndarray:
    """``defect_width`` as (n, 6) floats [m], positive and finite where ``Y`` is faulty."""
    widths = np.asarray(defect_width, dtype=float)
    if widths.shape != Y.shape:
        raise ValueError(f"defect_width must have shape {Y.shape}, got {widths.shape}")
    faulty = widths[Y != 0]
    if not (np.all(np.isfinite(faulty)) and np.all(faulty > 0)):
        raise ValueError("defect_width must be positive and finite at the faulty joints")
    return widths


