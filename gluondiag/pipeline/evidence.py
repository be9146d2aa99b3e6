"""Per-joint evidence of windows, its combination over consecutive windows, and thresholds.

A detector scores each (window, joint), standardised by the healthy reference of its conditions
(:mod:`~gluondiag.pipeline.calibration`); over ``k`` consecutive windows of a run (one motion
cycle each) the mean standardised score, each window's capped at the one-window threshold, is
the test statistic (:func:`combined_statistic`), and the threshold of each ``k`` is the level
that healthy joints exceed at the set false-alarm rate (:func:`false_alarm_thresholds`). The
mean of ``k`` healthy scores spreads less than one score, so its threshold is lower, and a
defect too small to cross the one-window threshold crosses it after enough cycles: a
fixed-sample test on the last ``k`` windows, the monitor's evidence growing as the cycles come.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .. import labels
from ..metrics.scores import finite_or_none

DEFAULT_FALSE_ALARM_RATE = 0.01
"""Share of healthy joints, windows or records the diagnosers call faulty by default."""
MONTE_CARLO_DRAWS = 20_000


def false_alarm_thresholds(healthy_scores, rate: float, max_windows: int,
                           correlation: float = 0.0, random_state=0, *,
                           confidence: float | None = None,
                           n_independent: int | None = None) -> np.ndarray:
    """Thresholds of the mean score of 1 … ``max_windows`` windows at a false-alarm rate.

    Parameters
    ----------
    healthy_scores : array-like of shape (n,)
        Standardised detection scores of healthy (window, joint) slots that the detector did
        not train on (out-of-fold scores), mean 0 and variance 1.
    rate : float
        Share of healthy slots allowed above the threshold, in (0, 1).
    max_windows : int
        Longest evidence, in windows.
    correlation : float, default=0.0
        Correlation of two windows' scores of one healthy joint in one run (what the run
        shares: its noise level, its background), in [0, 1): the mean of ``k`` windows keeps
        the share ``correlation`` of one score's variance however large ``k``.
    random_state : int or numpy.random.Generator
        Seed of the Monte Carlo draws.
    confidence : float or None, default=None
        None: the rate holds on average over training sets. A probability in (0, 1): the rate
        holds for this training set with that probability (a tolerance bound: the threshold
        leaves above it the largest share ``m / n_independent`` of the scores such that the
        exceedance probability of that order statistic, Beta(m + 1, n - m), stays below
        ``rate`` with probability ``confidence``; the largest score where no share does, and
        ``1 / (n_independent + 1)`` for ``k > 1``).
    n_independent : int or None, default=None
        With ``confidence``: how many of the scores are independent (e.g. the healthy
        (run, joint) slots, where the windows of a run overlap); None: all ``n``.

    Returns
    -------
    thresholds : ndarray of shape (max_windows,)
        Entry ``k - 1``: the threshold of the mean of ``k`` windows (never below that of a
        longer record, whatever the Monte Carlo noise). ``k = 1`` takes the conformal order
        statistic (the ``ceil((n + 1)(1 - rate))``-th smallest score, the
        largest where that exceeds ``n``), which a new healthy score exceeds with probability at
        most ``rate``; ``k > 1`` the ``1 - rate`` quantile of the statistic of
        :func:`combined_statistic` over ``k`` windows ``sqrt(c) u + sqrt(1 - c) e_i``, ``u`` and
        ``e_i`` drawn from the healthy scores (``c`` the correlation; each window's score
        capped at the one-window threshold, as the statistic does).
        With ``confidence``, the share above the threshold replaces ``rate`` in both.

    Examples
    --------
    >>> scores = np.random.default_rng(0).normal(size=10_000)
    >>> np.round(false_alarm_thresholds(scores, 0.01, 4), 1).tolist()
    [2.3, 1.6, 1.3, 1.1]
    >>> np.round(false_alarm_thresholds(scores, 0.01, 4, correlation=0.5), 1).tolist()
    [2.3, 2.0, 1.9, 1.8]
    >>> np.round(false_alarm_thresholds(scores, 0.01, 1, confidence=0.9, n_independent=1_000), 1)
    array([2.5])
    """
    scores = np.sort(np.asarray(healthy_scores, dtype=float))
    if scores.ndim != 1 or scores.size == 0 or not np.all(np.isfinite(scores)):
        raise ValueError("healthy_scores must be a non-empty 1-D array of finite scores")
    if not 0.0 < rate < 1.0:
        raise ValueError(f"rate must be in (0, 1), got {rate!r}")
    if not 0.0 <= correlation < 1.0:
        raise ValueError(f"correlation must be in [0, 1), got {correlation!r}")
    if confidence is None:
        rank = min(int(np.ceil((scores.size + 1) * (1.0 - rate))), scores.size)
    else:
        n = scores.size if n_independent is None else n_independent
        rate = _tolerance_rate(rate, confidence, n)
        rank = min(max(int(np.ceil(scores.size * (1.0 - rate))), 1), scores.size)
        rate = max(rate, 1.0 / (n + 1))  # none: the largest score's own rate for k > 1
    single = scores[rank - 1]
    rng = np.random.default_rng(random_state)
    shared = rng.choice(scores, size=(MONTE_CARLO_DRAWS, 1))
    windows = np.sqrt(correlation) * shared + np.sqrt(1.0 - correlation) * rng.choice(
        scores, size=(MONTE_CARLO_DRAWS, max_windows))
    # the same draws for every k (the first k), so that the thresholds fall smoothly
    means = np.cumsum(np.minimum(windows, single), axis=1) / np.arange(1, max_windows + 1)
    thresholds = [single] + [np.quantile(means[:, k - 1], 1.0 - rate)
                             for k in range(2, max_windows + 1)]
    # where the Monte Carlo quantiles of two lengths cross by their noise, the longer keeps
    # the higher one: more windows never lower the bar below what a longer record needs
    return np.maximum.accumulate(np.asarray(thresholds)[::-1])[::-1]


def combined_statistic(z, observed, cap: float) -> np.ndarray:
    """The test statistic of consecutive windows: each unit's mean standardised score over the
    windows that observed it, each window's score capped at ``cap`` (the one-window threshold)
    where more than one window did.

    One window can raise an alarm alone; over several, none may count for more than an alarm's
    worth, so that a single loud healthy window (a neighbour's defect ringing in step with this
    shaft for a cycle) cannot carry the mean of six over the lower bar of six. One window's
    statistic is its score.

    Parameters
    ----------
    z : array-like of shape (n_windows, n_units)
    observed : array-like of bool, shape (n_windows, n_units)
    cap : float

    Returns
    -------
    statistic : ndarray of shape (n_units,)
        NaN where no window observed the unit.

    Examples
    --------
    >>> z = np.array([[9.0, 1.0], [0.0, 2.0]])
    >>> combined_statistic(z, np.ones_like(z, bool), cap=3.0).tolist()
    [1.5, 1.5]
    >>> combined_statistic(z[:1], np.ones((1, 2), bool), cap=3.0).tolist()
    [9.0, 1.0]
    """
    z, observed = np.asarray(z, dtype=float), np.asarray(observed, dtype=bool)
    several = observed.sum(axis=0) > 1
    return mean_over(observed, np.where(several, np.minimum(z, cap), z))


def mean_over(mask, values) -> np.ndarray:
    """Mean of ``values`` (n, m) over the rows where ``mask`` is True, per column; NaN where
    it never is."""
    counts = mask.sum(axis=0)
    total = np.sum(np.where(mask, values, 0.0), axis=0)
    return np.where(counts > 0, total / np.maximum(counts, 1), np.nan)


def cycle_correlation(scores, runs, starts, min_gap: float, *, confidence: float | None = None,
                      resamples: int = 1000, random_state=0) -> tuple[float, int]:
    """Correlation of one unit's scores in two windows of a run that share no samples.

    What a run repeats from cycle to cycle (its program, its noise level, its background)
    keeps a healthy joint's score from averaging out over windows; this measures how much, from
    the pairs of windows of each run whose starts lie at least ``min_gap`` apart.

    Parameters
    ----------
    scores : array-like of shape (n,)
        Standardised scores of healthy slots of one kind (e.g. one joint each).
    runs : array-like of shape (n,)
        The run (and unit) of each score: pairs are formed within a run only.
    starts : array-like of shape (n,)
        Start of each score's window within its run [samples].
    min_gap : float
        Least distance of two starts whose windows share no samples (the window length).
    confidence : float or None
        None: the estimate. A probability in (0, 1): its upper bound at that confidence over
        runs resampled with replacement (the conservative value for a threshold).
    resamples : int
    random_state : int or numpy.random.Generator

    Returns
    -------
    correlation : float
        Pearson correlation over the pairs, clipped to [0, 0.99]; NaN without pairs.
    n_runs : int
        Runs that gave at least one pair.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> offset = np.repeat(rng.normal(size=300), 4)           # shared by a run's 4 windows
    >>> scores = np.sqrt(0.3) * offset + np.sqrt(0.7) * rng.normal(size=1200)
    >>> runs, starts = np.repeat(np.arange(300), 4), np.tile([0, 10, 20, 30], 300)
    >>> value, n_runs = cycle_correlation(scores, runs, starts, min_gap=10)
    >>> round(value, 1), n_runs
    (0.3, 300)
    """
    scores, starts = np.asarray(scores, dtype=float), np.asarray(starts, dtype=float)
    if scores.size == 0:
        return float("nan"), 0
    runs = np.unique(np.asarray(runs), return_inverse=True)[1]
    first, second, owner = [], [], []
    order = np.lexsort((starts, runs))
    bounds = np.flatnonzero(np.diff(runs[order])) + 1
    for members in np.split(order, bounds):
        i, k = np.triu_indices(members.size, 1)
        apart = np.abs(starts[members[i]] - starts[members[k]]) >= min_gap
        first.append(scores[members[i[apart]]])
        second.append(scores[members[k[apart]]])
        owner.append(np.full(int(apart.sum()), runs[members[0]]))
    owner = np.concatenate(owner) if owner else np.empty(0, dtype=int)
    if owner.size < 2:
        return float("nan"), 0
    a, b = np.concatenate(first), np.concatenate(second)
    pair_runs, pair_index = np.unique(owner, return_inverse=True)

    def correlation(weights) -> float:
        x, y = np.r_[a, b], np.r_[b, a]          # both orders: a symmetric estimate
        w = np.r_[weights, weights]
        mean = np.average(x, weights=w)
        spread = np.average((x - mean) ** 2, weights=w)
        return float(np.average((x - mean) * (y - mean), weights=w) / max(spread, 1e-12))

    value = correlation(np.ones(a.size))
    if confidence is not None:
        rng = np.random.default_rng(random_state)
        draws = [correlation(np.bincount(rng.integers(pair_runs.size, size=pair_runs.size),
                                         minlength=pair_runs.size)[pair_index].astype(float))
                 for _ in range(resamples)]
        value = float(np.quantile(draws, confidence))
    return float(np.clip(value, 0.0, 0.99)), int(pair_runs.size)


def _tolerance_rate(rate: float, confidence: float, n: int) -> float:
    """Share ``m / n`` of ``n`` independent scores to leave above a threshold so that the
    exceedance probability stays below ``rate`` with probability ``confidence`` (0: none)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n_independent must be a positive integer, got {n!r}")
    from scipy import stats   # a second to import: only where thresholds are fitted

    above = np.arange(n)
    allowed = above[stats.beta.cdf(rate, above + 1, n - above) >= confidence]
    return float(allowed.max()) / n if allowed.size else 0.0


@dataclass(frozen=True)
class JointEvidence:
    """What each window says about each joint, before any decision.

    Attributes
    ----------
    score : ndarray of shape (n_windows, 6)
        Detection score: the detector's log-odds of a defect.
    z : ndarray of shape (n_windows, 6)
        The score standardised by the healthy reference of the window's conditions.
    observable : ndarray of bool, shape (n_windows, 6)
        Whether the joint turned enough in the window to be judged.
    type_log_proba : ndarray of shape (n_windows, 6, n_types)
        Log-probability of each fault type the typer knows, were the joint faulty.
    width_m : ndarray of shape (n_windows, 6, n_types)
        Defect width estimate [m] were the joint faulty with each fault type 1-6 (NaN without
        a width model).
    revolutions, log_speed : ndarray of shape (n_windows, 6), or None
        How far each motor turned in the window [rev] and log10 of its mean speed [rev/s]:
        two motors that turn alike turn in step (None: not known).
    line_level : ndarray of shape (n_windows, 6, n_families), or None
        log10 of each line family's power at the joint's own sensor (``LINE_FAMILIES``:
        outer race, inner race, ball): where two motors turn in step, the defect is where its
        lines ring louder than its neighbour's would make them.
    """

    score: np.ndarray
    z: np.ndarray
    observable: np.ndarray
    type_log_proba: np.ndarray
    width_m: np.ndarray
    revolutions: np.ndarray | None = None
    log_speed: np.ndarray | None = None
    line_level: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.score)

    def last(self, n_windows: int) -> "JointEvidence":
        """The evidence of the last ``n_windows`` windows."""
        return self[max(len(self) - n_windows, 0):]

    def __getitem__(self, index) -> "JointEvidence":
        """The evidence of some windows (a slice or indices)."""
        if isinstance(index, (int, np.integer)):
            index = slice(index, index + 1 if index != -1 else None)
        return JointEvidence(*(None if values is None else values[index]
                               for values in self._values()))

    @staticmethod
    def concatenate(evidences) -> "JointEvidence":
        """The evidence of consecutive windows, in order (a field one of them lacks: None)."""
        return JointEvidence(*(None if any(part is None for part in parts)
                               else np.concatenate(parts)
                               for parts in zip(*(evidence._values() for evidence in evidences))))

    def _values(self) -> tuple:
        return tuple(getattr(self, field.name) for field in fields(self))


@dataclass(frozen=True)
class JointVerdict:
    """The diagnosis of each joint from one window or several consecutive ones.

    Attributes
    ----------
    codes : ndarray of int, shape (6,)
        Fault code 0-6 (:data:`gluondiag.labels.PLANT_FAULT_TYPES`), or
        :data:`gluondiag.labels.NOT_OBSERVABLE` for a joint no window could judge.
    p_faulty : ndarray of shape (6,)
        Probability that the joint is faulty (the prior where not observable).
    proba : ndarray of shape (6, 7)
        Probability of each fault code 0-6 per joint.
    width_m : ndarray of shape (6,)
        Defect width estimate [m] of the faulty joints, NaN elsewhere.
    width_interval_m : ndarray of shape (6, 2)
        Its interval [m] (the model's ``width_coverage``), NaN where there is no estimate.
    statistic : ndarray of shape (6,)
        Mean standardised score over the windows that observed the joint, each capped at the
        one-window threshold where there are several (:func:`combined_statistic`; NaN where
        none did).
    threshold : ndarray of shape (6,)
        The false-alarm threshold of that many windows.
    n_windows : ndarray of int, shape (6,)
        Windows that observed each joint.
    explained_by : ndarray of int, shape (6,), or None
        The neighbour (1-based) whose defect explains a joint's lines, which is then called
        healthy: the two motors turn in step, and the joint's lines are no louder than the
        neighbour's defect makes them at its sensor; 0 where none.
    """

    codes: np.ndarray
    p_faulty: np.ndarray
    proba: np.ndarray
    width_m: np.ndarray
    width_interval_m: np.ndarray
    statistic: np.ndarray
    threshold: np.ndarray
    n_windows: np.ndarray
    explained_by: np.ndarray | None = None

    @property
    def names(self) -> list[str]:
        """Short names of ``codes`` (``Norm``, ``IF``, ``OFZ`` … or ``n/o``)."""
        return [labels.code_name(code) for code in self.codes]

    @property
    def locations(self) -> list[tuple[str, ...]]:
        """Each joint's bearing defect locations (``labels.FAULT_LOCATIONS``: outer race,
        inner race, ball), whatever housing direction its code names; empty where healthy or
        not observable."""
        return [labels.fault_locations(int(code)) if code >= 0 else () for code in self.codes]

    def as_dict(self) -> dict:
        """JSON-ready per-joint lists (NaN as None)."""
        def clean(values):
            return [finite_or_none(v) for v in np.asarray(values, dtype=float).tolist()]

        return {"codes": self.codes.tolist(), "names": self.names,
                "locations": [list(found) for found in self.locations],
                "p_faulty": clean(self.p_faulty.astype(float)),
                "proba": [clean(row) for row in self.proba.astype(float)],
                "width_mm": clean((1e3 * self.width_m).astype(float)),
                "width_interval_mm": [clean(row) for row in (1e3 * self.width_interval_m)],
                "statistic": clean(self.statistic.astype(float)),
                "threshold": clean(self.threshold.astype(float)),
                "n_windows": self.n_windows.tolist(),
                "explained_by": (None if self.explained_by is None
                                 else self.explained_by.tolist())}
