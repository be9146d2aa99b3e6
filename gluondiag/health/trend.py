"""A joint's health over time from its verdicts: onset, growth, remaining life, alarm level.

The functional core of trending (:func:`joint_trend`), on plain arrays of one joint's verdicts in
operating-time order:

1. **Onset** (:func:`onset_rule`, :func:`find_onset`): k of the last n verdicts found faulty. The
   diagnoser holds a false-alarm rate ``α`` per healthy verdict; k is the smallest count whose
   chance of firing on a healthy joint, ``α · P(Binomial(n - 1, α) >= k - 1)`` per verdict times
   the verdicts per day, stays under the false onsets per day asked for.
2. **Growth** (:func:`fit_growth`): from the onset on, the log of the width estimates is a straight
   line in operating hours (the growth law of :mod:`gluondiag.health.growth` with β = 1 at a
   steady duty), fitted by least squares weighted by each estimate's own interval.
3. **Remaining life** to ``failure_width_m``: where the fitted line crosses it, with the interval
   of that crossing (Fieller's: the hours where the line's confidence band holds the failure
   width), the band widened by ``bias_sd``, a width error common to all of one joint's verdicts.
4. **Alarm level**, from the trend and never from one verdict: ``ok`` (no onset), ``watch``
   (onset; the life not yet short, or the growth not yet significant: its interval unbounded),
   ``plan`` (the life's lower bound within ``plan_hours``), ``act`` (within ``act_hours``, or the
   latest width's whole interval above the failure width).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

ALARM_LEVELS = ("ok", "watch", "plan", "act")
"""The alarm levels, from none to the most urgent."""
DEFAULT_FAILURE_WIDTH_M = 0.7e-3
"""The widest defect the default datasets train on (``DEFECT_WIDTH_RANGE_M``): past it a width
estimate extrapolates."""
DEFAULT_FIT_FROM_M = 0.3e-3
"""The narrowest defect the default datasets train on (``DEFECT_WIDTH_RANGE_M``)."""
MIN_TREND_POINTS = 4
"""Width estimates after the onset that a growth fit needs."""


@dataclass(frozen=True)
class OnsetRule:
    """Onset once ``k`` of the last ``n`` verdicts are faulty; ``false_onsets_per_day`` is the
    bound it holds on a healthy joint."""

    k: int
    n: int
    false_onsets_per_day: float


def onset_rule(false_alarm_rate: float, verdicts_per_day: float,
               false_onsets_per_day: float, n: int = 8) -> OnsetRule:
    """The smallest k of ``n`` whose false onsets per day stay under ``false_onsets_per_day``.

    Examples
    --------
    >>> rule = onset_rule(0.005, 24.0, 1e-3)     # hourly verdicts, one false onset in 1000 days
    >>> rule.k, rule.n, f"{rule.false_onsets_per_day:.1e}"
    (3, 8, '6.2e-05')
    """
    for name, value in (("false_alarm_rate", false_alarm_rate),
                        ("verdicts_per_day", verdicts_per_day),
                        ("false_onsets_per_day", false_onsets_per_day)):
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be positive and finite, got {value}")
    if false_alarm_rate >= 1:
        raise ValueError(f"false_alarm_rate must be below 1, got {false_alarm_rate}")
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    for k in range(1, n + 1):
        per_day = verdicts_per_day * false_alarm_rate * _at_least(k - 1, n - 1,
                                                                  false_alarm_rate)
        if per_day <= false_onsets_per_day:
            return OnsetRule(k=k, n=n, false_onsets_per_day=float(per_day))
    raise ValueError(f"no k of {n} verdicts holds {false_onsets_per_day:g} false onsets per day "
                     f"at a false-alarm rate of {false_alarm_rate:g} per verdict and "
                     f"{verdicts_per_day:g} verdicts per day: ask for a longer n")


def find_onset(faulty, rule: OnsetRule) -> int | None:
    """Index of the first faulty verdict of the first run of ``rule.n`` that holds ``rule.k``
    faulty ones, or None.

    Examples
    --------
    >>> find_onset([0, 1, 0, 0, 1, 1, 1, 1], OnsetRule(k=3, n=4, false_onsets_per_day=0.0))
    4
    """
    faulty = np.asarray(faulty, dtype=bool)
    counts = np.convolve(faulty, np.ones(rule.n, dtype=int))[:len(faulty)]
    fired = np.flatnonzero(counts >= rule.k)
    if fired.size == 0:
        return None
    last = int(fired[0])
    return int(np.flatnonzero(faulty[max(0, last - rule.n + 1):last + 1])[0]) + max(
        0, last - rule.n + 1)


@dataclass(frozen=True)
class GrowthFit:
    """``log w = intercept + rate · (hours - centre)``, fitted with its uncertainty."""

    intercept: float
    rate_per_hour: float
    centre_hours: float
    scale: float
    weight_sum: float
    sxx: float
    dof: int

    def mean_variance(self, hours, bias_sd: float = 0.0):
        """Variance of the fitted log width at ``hours`` (``bias_sd`` added)."""
        offset = np.asarray(hours, dtype=float) - self.centre_hours
        return self.scale ** 2 * (1.0 / self.weight_sum + offset ** 2 / self.sxx) + bias_sd ** 2


def fit_growth(hours, width_m, width_interval_m=None) -> GrowthFit | None:
    """Weighted least-squares line through ``log(width_m)`` over ``hours``; None with fewer
    than :data:`MIN_TREND_POINTS` points or a single time.

    Each point weighs by the inverse square of its relative spread, its interval's width over
    its estimate (``width_interval_m``, (n, 2)): a diagnoser whose error is about constant in
    metres gives a small spall's estimate little weight. Without intervals, all weigh alike.
    """
    hours, width_m = np.asarray(hours, dtype=float), np.asarray(width_m, dtype=float)
    if width_interval_m is None:
        spread = np.ones_like(width_m)
    else:
        interval = np.asarray(width_interval_m, dtype=float).reshape(len(width_m), 2)
        spread = (interval[:, 1] - interval[:, 0]) / width_m
    keep = np.isfinite(width_m) & (width_m > 0) & np.isfinite(spread) & (spread > 0)
    hours, width_m, spread = hours[keep], width_m[keep], spread[keep]
    if len(hours) < MIN_TREND_POINTS or np.ptp(hours) == 0:
        return None
    y, weight = np.log(width_m), (spread.min() / spread) ** 2
    centre = float(np.sum(weight * hours) / weight.sum())
    x = hours - centre
    sxx = float(np.sum(weight * x ** 2))
    intercept = float(np.sum(weight * y) / weight.sum())
    rate = float(np.sum(weight * x * (y - intercept)) / sxx)
    residual = y - intercept - rate * x
    dof = len(y) - 2
    scale = float(np.sqrt(np.sum(weight * residual ** 2) / dof))
    return GrowthFit(intercept, rate, centre, scale, float(weight.sum()), sxx, dof)


def crossing_interval(fit: GrowthFit, width_m: float, coverage: float,
                      bias_sd: float = 0.0) -> tuple[float, float, float]:
    """Hours at which the fitted width reaches ``width_m``: (estimate, low, high) of its
    ``coverage`` interval (Fieller's); inf where the growth is not significant."""
    target = np.log(width_m) - fit.intercept
    q = stats.t.ppf(0.5 + coverage / 2.0, fit.dof)
    estimate = fit.centre_hours + target / fit.rate_per_hour if fit.rate_per_hour > 0 else np.inf
    # (intercept + rate u - log w)^2 = q^2 var(u), a quadratic in u = hours - centre
    a = fit.rate_per_hour ** 2 - q ** 2 * fit.scale ** 2 / fit.sxx
    b = -2.0 * fit.rate_per_hour * target
    c = target ** 2 - q ** 2 * (fit.scale ** 2 / fit.weight_sum + bias_sd ** 2)
    if a <= 0 or fit.rate_per_hour <= 0:
        return float(estimate), -np.inf, np.inf
    disc = max(b * b - 4 * a * c, 0.0)
    roots = (-b - np.sqrt(disc)) / (2 * a), (-b + np.sqrt(disc)) / (2 * a)
    return float(estimate), fit.centre_hours + roots[0], fit.centre_hours + roots[1]


@dataclass(frozen=True)
class Trend:
    """A joint's trend at ``hours`` (its latest verdict).

    Attributes
    ----------
    alarm : str
        One of :data:`ALARM_LEVELS`.
    onset_hours : float
        Operating time of the onset's first faulty verdict (NaN without onset).
    rate_per_hour : float
        Relative growth of the width per operating hour (NaN until it can be fitted).
    width_m : float
        The fitted width now (NaN until fitted).
    life_hours : float
        Remaining operating hours until the width reaches the failure width (NaN until fitted;
        inf where the growth is not significant).
    life_interval_hours : (float, float)
        Its ``coverage`` interval.
    points : int
        Width estimates the growth was fitted to.
    """

    hours: float
    alarm: str
    onset_hours: float = np.nan
    rate_per_hour: float = np.nan
    width_m: float = np.nan
    life_hours: float = np.nan
    life_interval_hours: tuple = (np.nan, np.nan)
    points: int = 0


def joint_trend(hours, faulty, width_m, width_interval_m=None, *, false_alarm_rate: float,
                false_onsets_per_year: float = 0.1,
                failure_width_m: float = DEFAULT_FAILURE_WIDTH_M, coverage: float = 0.8,
                bias_sd: float = 0.07, plan_hours: float = 720.0, act_hours: float = 168.0,
                n: int = 8, fit_from_m: float = DEFAULT_FIT_FROM_M) -> Trend:
    """One joint's :class:`Trend` from its verdicts (module docstring).

    Parameters
    ----------
    hours : array-like of shape (n_verdicts,)
        Operating time of each verdict [h], increasing.
    faulty : array-like of bool
        The verdict found the joint faulty.
    width_m : array-like of float
        Its width estimate [m] (NaN where not faulty).
    width_interval_m : array-like of shape (n_verdicts, 2), optional
        Each width's interval [m]: it weighs the growth fit, and ``act`` follows as soon as the
        latest one lies wholly above the failure width, whatever the trend.
    false_alarm_rate : float
        The diagnoser's false-alarm rate per healthy verdict.
    false_onsets_per_year : float, default=0.1
        Onsets on a healthy joint per year of operation (365 days of 24 operating hours) the
        rule allows: 0.1 per joint is 0.6 per six-joint robot.
    failure_width_m : float, default=0.7e-3
        The width at which the bearing must have been changed [m].
    coverage : float, default=0.8
        Coverage of the remaining life's interval.
    bias_sd : float, default=0.07
        Standard deviation of a width error shared by one joint's verdicts, relative (log):
        0.07 gave the default diagnoser's 80 % intervals their coverage on simulated
        run-to-failure histories (``benchmarks/bench_health.py``, its tuning seed).
    plan_hours, act_hours : float
        Alarm horizons for the life's lower bound [operating hours].
    n : int, default=8
        The onset rule's span of verdicts.
    fit_from_m : float, default=0.3e-3
        The growth is fitted to the width estimates from this width up: below the narrowest
        defect the default datasets train on, an estimate extrapolates (and comes out low).
    """
    hours = np.asarray(hours, dtype=float)
    faulty, width_m = np.asarray(faulty, dtype=bool), np.asarray(width_m, dtype=float)
    if hours.ndim != 1 or faulty.shape != hours.shape or width_m.shape != hours.shape:
        raise ValueError("hours, faulty and width_m must be 1-D arrays of one length")
    if len(hours) == 0:
        raise ValueError("no verdicts to trend")
    if not np.all(np.isfinite(hours)) or np.any(np.diff(hours) < 0):
        raise ValueError("hours must be finite and non-decreasing")
    if not 0 < coverage < 1:
        raise ValueError(f"coverage must be in (0, 1), got {coverage}")
    if not np.isfinite(failure_width_m) or failure_width_m <= 0:
        raise ValueError(f"failure_width_m must be positive, got {failure_width_m}")
    span_days = max(np.ptp(hours), np.median(np.diff(hours)) if len(hours) > 1 else 1.0) / 24.0
    per_day = max(len(hours) / span_days, 1.0) if len(hours) > 1 else 1.0
    start = find_onset(faulty, onset_rule(false_alarm_rate, per_day, false_onsets_per_year / 365.0, n))
    now = float(hours[-1])
    if start is None:
        return Trend(hours=now, alarm="ok")
    after = slice(start, None)
    intervals = None if width_interval_m is None else np.asarray(
        width_interval_m, dtype=float).reshape(len(hours), 2)[after]
    fitted = faulty[after] & (width_m[after] >= fit_from_m)
    fit = fit_growth(hours[after], np.where(fitted, width_m[after], np.nan), intervals)
    onset = float(hours[start])
    if fit is None:
        return Trend(hours=now, alarm="watch", onset_hours=onset)
    estimate, low, high = crossing_interval(fit, failure_width_m, coverage, bias_sd)
    life = (estimate - now, max(low - now, 0.0), max(high - now, 0.0))
    bounded = np.isfinite(high)
    alarm = "plan" if bounded and life[1] <= plan_hours else "watch"
    over = intervals is not None and _latest(intervals[:, 0]) > failure_width_m
    if (bounded and life[1] <= act_hours) or over:
        alarm = "act"
    return Trend(hours=now, alarm=alarm, onset_hours=onset, rate_per_hour=fit.rate_per_hour,
                 width_m=float(np.exp(fit.intercept + fit.rate_per_hour * (now - fit.centre_hours))),
                 life_hours=max(life[0], 0.0), life_interval_hours=life[1:],
                 points=int(fitted.sum()))


def _at_least(k: int, n: int, p: float) -> float:
    """P(Binomial(n, p) >= k)."""
    return sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(max(k, 0), n + 1))


def _latest(values) -> float:
    """The last finite value (NaN if none)."""
    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values)]
    return float(finite[-1]) if finite.size else np.nan
