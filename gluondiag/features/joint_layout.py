"""The layout of a joint's order-tracking features
(:class:`~gluondiag.features.OrderTrackingFeatures`): one table of blocks, from which the
features' names, their neutral values and the columns a model selects
(:func:`layout_columns`) follow.

The blocks, in row order (:data:`FEATURE_BLOCKS`):

- ``band lines``, ``{line}_z`` (13 + 1, :data:`LINE_NAMES`): the line's excess over the floor
  in the log envelope (:func:`~gluondiag.orders.line_excess`), averaged over the sub-bands
  (each sub-band weighs by its own floor, so the bins where the impacts ring count most); a
  healthy joint's excess has the same distribution whatever the program, its speed and its
  revolutions; and ``2bsf_pairs_z``, the same for the ball defect's pairs of strikes
  (:func:`~gluondiag.orders.pair_contrast`, scaled by the bins its regions average);
- ``full lines``, ``{line}_full_z``: the same on the whole band's power;
- ``neighbour lines``, ``{line}_neighbour_z``: the strongest excess of each of joint j's lines
  (sub-band average, in j's angle) in the neighbours' channels: a defect rings strongest at
  its own sensor, a neighbour's defect whose shaft turns in step with j's (its lines then
  stand at fixed orders of j's angle too) at the neighbour's;
- ``shares``, ``bpfo_share_{k}``, ``bpfi_share_{k}``, ``bsf_share_{k}`` (one per frequency
  bin): how the line power above the floor of the outer-race, inner-race and ball family
  (``gluondiag.bearing.LINE_FAMILIES``) spreads over the frequency bins, summing to 1
  (uniform where there is none);
- ``profiles``, ``bpfo_bin_z_{k}``, ...: each family's mean line excess in the log envelope of
  that bin alone (the same profile over the band, less noisy where the lines are weak; a
  defect's lines stand in the bins of its own housing's modes, a neighbour's in the
  neighbour's);
- ``revolutions``: the shaft's turns over the frames used;
- ``speed``, ``log_speed``: log10 of its mean speed [rev/s] over those frames (the impacts'
  rate and the healthy background both follow it);
- ``levels``, ``bpfo_level``, ``bpfi_level``, ``bsf_level``: log10 of each family's line power
  density above the floor (absolute levels, which grow with the defect width);
- ``floor level``, ``floor_level``: log10 of the floor at BPFO, summed over the bins.

A column of a line family (the lines of ``LINE_FAMILIES``, the pairs with the ball's) is left
out of a selection that does not read that family.
"""

from __future__ import annotations

import functools

import numpy as np

from ..bearing import LINE_FAMILIES, bearing_orders
from ..orders import LEVEL_FLOOR

LINE_NAMES = (*bearing_orders(), "2bsf_pairs")
"""The lines a joint's features read: the bearing orders and the ball defect's pairs."""
FEATURE_BLOCKS = ("band lines", "full lines", "neighbour lines", "shares", "profiles",
                  "revolutions", "speed", "levels", "floor level")
"""The blocks of a joint's feature row, in order."""


def feature_layout(n_bins: int) -> tuple[tuple[str, str, str | None], ...]:
    """(block, name, line family or None) of each column of a joint's features with ``n_bins``
    frequency bins in the band, in row order.

    Examples
    --------
    >>> feature_layout(19)[0], feature_layout(19)[-1], len(feature_layout(19))
    (('band lines', 'bpfo_z', 'bpfo'), ('floor level', 'floor_level', None), 162)
    """
    family_of = {line: family for family, lines in LINE_FAMILIES.items() for line in lines}
    family_of["2bsf_pairs"] = "bsf"
    columns = [(block, f"{line}{suffix}", family_of.get(line))
               for block, suffix in (("band lines", "_z"), ("full lines", "_full_z"),
                                     ("neighbour lines", "_neighbour_z"))
               for line in LINE_NAMES]
    columns += [(block, f"{family}_{kind}_{k}", family)
                for block, kind in (("shares", "share"), ("profiles", "bin_z"))
                for family in LINE_FAMILIES for k in range(n_bins)]
    columns += [("revolutions", "revolutions", None), ("speed", "log_speed", None)]
    columns += [("levels", f"{family}_level", family) for family in LINE_FAMILIES]
    return (*columns, ("floor level", "floor_level", None))


@functools.lru_cache(maxsize=256)
def layout_columns(n_bins: int, blocks: tuple, families: tuple) -> tuple[int, ...]:
    """Indices of the columns of ``blocks`` (:data:`FEATURE_BLOCKS`) in a joint's feature row of
    ``n_bins`` frequency bins, in row order, of no line family or one of ``families``; looked up
    once per layout (a model's ``predict`` asks for a dozen selections).

    Examples
    --------
    >>> [feature_layout(2)[i][1] for i in layout_columns(2, ("levels",), ("bpfo", "bpfi"))]
    ['bpfo_level', 'bpfi_level']
    """
    unknown = set(blocks) - set(FEATURE_BLOCKS)
    if unknown:
        raise ValueError(f"unknown feature blocks {sorted(unknown)}; use {FEATURE_BLOCKS}")
    return tuple(i for i, (block, _, family) in enumerate(feature_layout(n_bins))
                 if block in blocks and (family is None or family in families))


def neutral_features(n_bins: int, turned: float, log_speed: float) -> np.ndarray:
    """The features of a joint that turned too little to read: no line excess, uniform shares,
    flat profiles and levels at the log floor, with its true revolutions and speed."""
    n_families, level = len(LINE_FAMILIES), np.log10(LEVEL_FLOOR)
    blocks = dict.fromkeys(("band lines", "full lines", "neighbour lines"),
                           np.zeros(len(LINE_NAMES)))
    blocks.update({"shares": np.full(n_families * n_bins, 1.0 / n_bins),
                   "profiles": np.zeros(n_families * n_bins), "revolutions": [turned],
                   "speed": [log_speed], "levels": np.full(n_families, level),
                   "floor level": [level]})
    return np.concatenate([blocks[block] for block in FEATURE_BLOCKS])
