"""A machine's units (shafts, each with a bearing, a sensor and an angle): their gear ratios
and which of them hear each other."""

from __future__ import annotations

import numpy as np

from ..orders import impact_frames


def gear_ratio_of(gear_ratio) -> np.ndarray:
    """The units' gear ratios, checked (None: the arm's joints)."""
    if gear_ratio is None:
        from ..robot import GLUON_6L3

        return np.asarray(GLUON_6L3.gear_ratio, dtype=np.float64)
    ratio = np.asarray(gear_ratio, dtype=np.float64)
    if (ratio.ndim != 1 or ratio.size == 0 or not np.all(np.isfinite(ratio))
            or np.any(ratio <= 0)):
        raise ValueError(f"gear_ratio must be one positive number per unit, got {gear_ratio!r}")
    return ratio


def chain(n_units: int) -> tuple[tuple[int, ...], ...]:
    """Each unit's neighbours along a chain (0-based): j - 1 and j + 1."""
    return tuple(tuple(k for k in (j - 1, j + 1) if 0 <= k < n_units) for j in range(n_units))


def neighbours_of(neighbours, n_units: int) -> tuple[tuple[int, ...], ...]:
    """``neighbours`` (1-based, one sequence per unit) as 0-based tuples, checked."""
    if neighbours is None:
        return chain(n_units)
    try:
        found = tuple(tuple(int(k) - 1 for k in unit) for unit in neighbours)
    except (TypeError, ValueError):
        raise ValueError(f"neighbours must hold one sequence of unit numbers per unit, got "
                         f"{neighbours!r}") from None
    if len(found) != n_units:
        raise ValueError(f"neighbours names {len(found)} units, the gear ratios {n_units}")
    for unit, near in enumerate(found):
        if any(not 0 <= k < n_units or k == unit for k in near) or len(set(near)) < len(near):
            raise ValueError(f"unit {unit + 1}'s neighbours {[k + 1 for k in near]} must be "
                             f"other units among 1-{n_units}, each once")
    return found


def neighbour_impacts(power: np.ndarray, boundary, neighbours) -> np.ndarray:
    """(n_frames, n_units): the frames where each unit's channel hears a neighbour's impact, an
    impact in the neighbour's channel (:func:`~gluondiag.orders.impact_frames`) against which
    it is quieter than ``boundary``
    (:func:`~gluondiag.features.line_coupling.measure_coupling`; none where None), from a
    window's band power (n_frames, n_units, n_bins) and each unit's neighbours (0-based)."""
    heard = np.zeros(power.shape[:2], dtype=bool)
    if boundary is None:
        return heard
    total = power.sum(axis=2)
    struck = impact_frames(total)
    for unit, near in enumerate(neighbours):
        for k in near:
            heard[:, unit] |= struck[:, k] & (total[:, unit] < boundary[unit, k] * total[:, k])
    return heard
