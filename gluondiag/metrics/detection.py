"""Probability of detection against defect width, and the width found 90 % of the time (a90).

Hit/miss analysis as non-destructive testing does it (MIL-HDBK-1823A): each faulty joint of a
test run is a hit (detected) or a miss, with its defect width; the probability of detection is
fitted as a logistic curve in the log of the width, ``logit PoD(w) = b0 + b1 ln w``, and a90 is
the width where it reaches 0.9. Its uncertainty comes from resampling the test runs (the unit
of independence) with replacement. Where a fault is physically too small to be seen, this curve,
beside the false-alarm rate on healthy runs, says more than an accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

POD_LEVEL = 0.9
BOOTSTRAP_RESAMPLES = 200
BIN_EDGES_MM = (0.0, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, np.inf)


@dataclass(frozen=True)
class DetectionCurve:
    """Hit/miss data of faulty joints and the PoD curve fitted to them.

    Attributes
    ----------
    n_faults, n_hits : int
        Faulty joints and how many were detected.
    coefficients : (float, float) or None
        ``(b0, b1)`` of ``logit PoD = b0 + b1 ln(width / 1 mm)``; None where the data cannot
        fit a rising curve (all hits, all misses, or no spread of widths).
    a90_mm : float
        Width [mm] detected with probability 0.9; NaN without a curve.
    a90_interval_mm : (float, float)
        5-95 % of a90 over resampled runs (NaN where too few resamples fit).
    width_range_mm : (float, float)
        Smallest and largest width tested.
    bins : list of (str, int, int)
        Width bin, faulty joints in it, hits.
    """

    n_faults: int
    n_hits: int
    coefficients: tuple | None
    a90_mm: float
    a90_interval_mm: tuple
    width_range_mm: tuple
    bins: list

    @property
    def pod(self) -> float:
        """Share of the faulty joints detected."""
        return self.n_hits / self.n_faults if self.n_faults else float("nan")

    def a90_text(self) -> str:
        """a90 with its interval, or what the data say instead (e.g. "< 0.30": every width hit)."""
        low, high = self.width_range_mm
        if self.n_faults == 0:
            return "-"
        if self.n_hits == self.n_faults:
            return f"< {low:.2f}"
        if self.coefficients is None or not np.isfinite(self.a90_mm):
            return f"> {high:.2f}" if self.n_hits < self.n_faults else "-"
        text = f"{self.a90_mm:.3f}"
        if self.a90_mm < low:
            text = f"{self.a90_mm:.3f} (below the widths tested)"
        lo, hi = self.a90_interval_mm
        return text + (f" [{lo:.3f}, {hi:.3f}]" if np.isfinite(lo) and np.isfinite(hi) else "")

    def predict(self, width_mm) -> np.ndarray:
        """The fitted PoD at widths [mm] (NaN without a curve)."""
        width_mm = np.asarray(width_mm, dtype=float)
        if self.coefficients is None:
            return np.full(width_mm.shape, np.nan)
        b0, b1 = self.coefficients
        return 1.0 / (1.0 + np.exp(-(b0 + b1 * np.log(width_mm))))


def fit_pod(width_mm, hit) -> tuple | None:
    """``(b0, b1)`` of the logistic PoD curve in ln(width), or None if it does not rise.

    Examples
    --------
    >>> w = np.linspace(0.1, 0.7, 200)
    >>> hit = w > 0.3
    >>> b0, b1 = fit_pod(w, hit)
    >>> bool(b1 > 0 and abs(np.exp(-b0 / b1) - 0.3) < 0.02)   # PoD 0.5 at 0.3 mm
    True
    """
    width_mm, hit = np.asarray(width_mm, dtype=float), np.asarray(hit, dtype=bool)
    if hit.all() or not hit.any() or np.ptp(width_mm) == 0:
        return None
    from sklearn.linear_model import LogisticRegression   # seconds: only where a curve is fitted

    model = LogisticRegression(C=1e4, max_iter=1000).fit(np.log(width_mm)[:, None], hit)
    b0, b1 = float(model.intercept_[0]), float(model.coef_[0, 0])
    return (b0, b1) if b1 > 0 else None


def _a90(coefficients) -> float:
    if coefficients is None:
        return float("nan")
    b0, b1 = coefficients
    with np.errstate(over="ignore"):   # a curve that barely rises reaches 90 % nowhere: inf
        return float(np.exp((np.log(POD_LEVEL / (1 - POD_LEVEL)) - b0) / b1))


def detection_curve(width_m, hit, groups=None, *, resamples: int = BOOTSTRAP_RESAMPLES,
                    seed: int = 0) -> DetectionCurve:
    """The PoD curve and a90 of faulty joints' widths [m] and hits.

    Parameters
    ----------
    width_m : array-like of shape (n,)
        Defect width of each faulty joint [m].
    hit : array-like of bool, shape (n,)
        Whether it was detected.
    groups : array-like of shape (n,) or None
        Run of each faulty joint; runs are resampled for the a90 interval (None: each its own).
    resamples : int
        Bootstrap resamples of the runs.
    seed : int

    Returns
    -------
    DetectionCurve
    """
    width_mm = 1e3 * np.asarray(width_m, dtype=float)
    hit = np.asarray(hit, dtype=bool)
    if width_mm.shape != hit.shape or width_mm.ndim != 1:
        raise ValueError(f"width_m and hit must be 1-D of one length, got {width_mm.shape} and "
                         f"{hit.shape}")
    if width_mm.size and not (np.all(np.isfinite(width_mm)) and np.all(width_mm > 0)):
        raise ValueError("defect widths must be positive and finite")
    groups = np.arange(hit.size) if groups is None else np.asarray(groups)
    coefficients = fit_pod(width_mm, hit)
    draws = []
    runs = np.unique(groups)
    rng = np.random.default_rng(seed)
    for _ in range(resamples if coefficients is not None else 0):
        chosen = rng.choice(runs, size=runs.size)
        rows = np.concatenate([np.flatnonzero(groups == run) for run in chosen])
        draws.append(_a90(fit_pod(width_mm[rows], hit[rows])))
    finite = np.asarray([d for d in draws if np.isfinite(d)])
    interval = (tuple(float(v) for v in np.quantile(finite, [0.05, 0.95]))
                if finite.size >= 0.8 * max(resamples, 1) else (float("nan"), float("nan")))
    bins = []
    for low, high in zip(BIN_EDGES_MM[:-1], BIN_EDGES_MM[1:]):
        inside = (width_mm >= low) & (width_mm < high)
        if inside.any():
            label = f">= {low:g}" if not np.isfinite(high) else f"{low:g}-{high:g}"
            bins.append((label, int(inside.sum()), int(hit[inside].sum())))
    span = (float(width_mm.min()), float(width_mm.max())) if width_mm.size else (np.nan, np.nan)
    return DetectionCurve(n_faults=int(hit.size), n_hits=int(hit.sum()),
                          coefficients=coefficients, a90_mm=_a90(coefficients),
                          a90_interval_mm=interval, width_range_mm=span, bins=bins)


def detection_curves(predicted, truth, width_m, groups=None, **kwargs) -> dict:
    """PoD curves of per-joint verdicts: overall, per joint (1-6) and per fault type (1-5).

    Parameters
    ----------
    predicted, truth : array-like of int, shape (n, 6)
        Verdict and true fault codes; a faulty joint is a hit where the verdict is a fault
        (code > 0, whatever its type).
    width_m : array-like of shape (n, 6)
        True defect widths [m].
    groups : array-like of shape (n,) or None
        Run of each row.
    **kwargs
        Passed to :func:`detection_curve`.

    Returns
    -------
    dict
        ``{"all": DetectionCurve, "joint 1": ..., "IF": ...}``.
    """
    from .. import labels

    predicted, truth = np.asarray(predicted), np.asarray(truth)
    width_m = np.asarray(width_m, dtype=float)
    rows = np.arange(len(truth)) if groups is None else np.asarray(groups)
    rows = np.repeat(rows[:, None], truth.shape[1], axis=1)
    faulty = truth > 0
    hit = predicted > 0
    joint = np.broadcast_to(np.arange(truth.shape[1]), truth.shape)
    curves = {"all": detection_curve(width_m[faulty], hit[faulty], rows[faulty], **kwargs)}
    for j in range(truth.shape[1]):
        chosen = faulty & (joint == j)
        curves[f"joint {j + 1}"] = detection_curve(width_m[chosen], hit[chosen], rows[chosen],
                                                   **kwargs)
    for fault in labels.PLANT_FAULT_TYPES[1:]:  # Table 6's types; the ball's where present
        chosen = truth == fault.code
        if fault.code < labels.N_FAULT_TYPES or chosen.any():
            curves[fault.short] = detection_curve(width_m[chosen], hit[chosen], rows[chosen],
                                                  **kwargs)
    return curves
