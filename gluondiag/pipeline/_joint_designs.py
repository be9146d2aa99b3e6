"""The design matrices of :class:`~gluondiag.pipeline.JointDiagnoser`: which order-tracking
features (:mod:`~gluondiag.features.joint_layout`) each of its heads reads, and how."""

from __future__ import annotations

import numpy as np

from .. import labels
from ..bearing import LINE_FAMILIES

N_TYPES = labels.N_PLANT_FAULT_TYPES - 1  # fault codes 1-6: Table 6 and the ball fault


class JointDesigns:
    """The feature rows of a :class:`~gluondiag.pipeline.JointDiagnoser` and its heads'
    designs (a mixin: it reads ``features_``, ``n_units_``, ``neighbours_``,
    ``min_revolutions``, ``reads_ball_`` and the templates)."""

    def _rows(self, X, progress: bool = False):
        """Per-slot feature rows (n * n_units_, F), joint index and observability of windows X."""
        return self._rows_of(self.features_.joint_features(X, progress))

    def _rows_of(self, features):
        """:meth:`_rows` of the windows' features (n, n_units_, F)."""
        rows = features.reshape(len(features) * self.n_units_, -1)
        joint = np.tile(np.arange(self.n_units_), len(features))
        observable = rows[:, self._columns("revolutions")[0]] >= self.min_revolutions
        return rows, joint, observable

    def _columns(self, kind: str) -> list[int]:
        """Indices of one kind of feature (``_FEATURE_KINDS``) in a feature row, of the line
        families the model reads (``_families``)."""
        found = self.features_.columns(_FEATURE_KINDS[kind], self._families())
        if kind == "family lines":  # each family's first line
            names, first = self.features_.feature_names_, _FIRST_LINES
            found = [i for i in found if names[i] in first]
        return list(found)

    def _families(self) -> tuple[str, ...]:
        """The line families the model reads: the races', and the ball's where its training
        runs held ball defects (lines of a type it never saw would only add noise)."""
        return tuple(family for family in LINE_FAMILIES
                     if family not in BALL_FAMILIES or getattr(self, "reads_ball_", False))

    def _detection_design(self, rows, joint):
        """Each line's excess in the joint's channel where it is louder there than in the
        neighbours' channels (0 elsewhere: a neighbour's defect whose shaft turns in step with
        this one rings loudest at its own sensor) and as it is, beside the neighbours' (each
        compressed by a signed square root, so that a few very strong lines cannot swamp the
        linear score); each joint's own weights on the excess profile over the band's bins
        (its housing's modes: a neighbour's impacts ring in the neighbour's); the revolutions
        (the evidence grows with them) and the joint."""
        band, full, beside = (rows[:, self._columns(kind)]
                              for kind in ("band lines", "full lines", "neighbour lines"))
        louder_here = band > beside
        profiles = np.sqrt(np.maximum(rows[:, self._columns("profiles")], 0.0))
        turned = np.log1p(rows[:, self._columns("revolutions")])
        return np.hstack([_compressed(band * louder_here), _compressed(full * louder_here),
                          _compressed(band), _compressed(beside),
                          _per_joint(profiles, joint, self.n_units_), turned,
                          _one_hot(joint, self.n_units_)])

    def _type_design(self, rows, joint):
        """Own order lines (outer race, inner race, ball), and how alike the races' band
        profiles (line power shares and line levels per bin) are to each fault type's mean
        profiles at that joint (the force's direction, through the joint's own housing
        modes)."""
        n_families = len(self._families())
        return np.hstack([rows[:, self._columns("own lines")],
                          _template_similarity(rows[:, self._columns("shares")],
                                               self.band_templates_[joint], n_families),
                          _template_similarity(self._profiles(rows),
                                               self.profile_templates_[joint], n_families),
                          _one_hot(joint, self.n_units_)])

    def _profiles(self, rows):
        """Each family's line-level profile over the band, less its mean (its shape)."""
        return np.hstack([part - part.mean(axis=1, keepdims=True)
                          for part in np.split(rows[:, self._columns("profiles")],
                                               len(self._families()), axis=1)])

    def _size_design(self, rows, joint, codes, neighbour_lines):
        """Absolute line levels with per-joint and per-type weights (the impact force of a
        width reaches each sensor through its own housing, and each type excites it its way),
        the shaft's speed and revolutions (the envelope's lines follow the impact rate) and
        the neighbours' own line levels (a faulty neighbour's impacts add to this sensor's)."""
        levels = rows[:, self._columns("levels")]
        conditions = np.column_stack([rows[:, self._columns("speed")],
                                      np.log1p(rows[:, self._columns("revolutions")])])
        types = np.eye(N_TYPES)[np.asarray(codes) - 1]
        by_type = (levels[:, None, :] * types[:, :, None]).reshape(len(levels), -1)
        n = self.n_units_
        return np.hstack([_per_joint(levels, joint, n), _per_joint(conditions, joint, n),
                          by_type, neighbour_lines, _one_hot(joint, n), types])

    def _reference_covariates(self, rows, joint):
        """What the healthy reference follows: the joint, its shaft's revolutions and speed in
        the window, and how much louder the neighbours' channels hear this joint's lines than
        its own channel does (a compressed level and its square: a neighbour's defect, whose
        shaft turns in step with this one, rings at this joint's orders, loudest at the
        neighbour's sensor; a defect of this joint's own rings loudest here, and does not raise
        its reference)."""
        band, beside = (rows[:, self._columns(kind)]
                        for kind in ("band lines", "neighbour lines"))
        louder_beside = np.sqrt(np.maximum((beside - band).max(axis=1), 0.0))
        return np.column_stack([_one_hot(joint, self.n_units_),
                                np.log1p(rows[:, self._columns("revolutions")]),
                                rows[:, self._columns("speed")], louder_beside,
                                louder_beside ** 2])

    def _neighbour_lines(self, rows):
        """The strongest excess of each family's first line (``bpfo_z``, ``bpfi_z``,
        ``2bsf_z``) of each slot's neighbouring joints (``neighbours_``: j - 1, j + 1 on the
        arm) in their own channels and angles, (n * n_units_, 3): how loud a neighbour's own
        defect is (0 where it did not turn, or where a unit has no neighbour)."""
        n_families = len(self._families())
        own = rows[:, self._columns("family lines")].reshape(-1, self.n_units_, n_families)
        loudest = np.zeros_like(own)
        for unit, neighbours in enumerate(self.neighbours_):
            if neighbours:
                loudest[:, unit] = own[:, list(neighbours)].max(axis=1)
        return loudest.reshape(-1, n_families)


RACE_FAMILIES = ("bpfo", "bpfi")
"""The line families whose sub-band profile the typer compares with each type's (the first
of ``LINE_FAMILIES``)."""
BALL_FAMILIES = ("bsf",)
"""The line families read only by a model that learned ball defects."""

_FEATURE_KINDS = {
    "band lines": ("band lines",), "full lines": ("full lines",),
    "neighbour lines": ("neighbour lines",), "own lines": ("band lines", "full lines"),
    "shares": ("shares",), "profiles": ("profiles",), "levels": ("levels", "floor level"),
    "family lines": ("band lines",), "revolutions": ("revolutions",), "speed": ("speed",),
}
"""Which :class:`~gluondiag.features.OrderTrackingFeatures` blocks
(:data:`~gluondiag.features.order_tracking.FEATURE_BLOCKS`) feed which head."""
_FIRST_LINES = frozenset(f"{lines[0]}_z" for lines in LINE_FAMILIES.values())
"""The ``family lines``: each family's first line in the joint's own channel."""


def _compressed(values) -> np.ndarray:
    """Signed square root."""
    return np.sign(values) * np.sqrt(np.abs(values))


def _one_hot(joint, n_units: int) -> np.ndarray:
    return np.eye(n_units)[joint]


def _band_templates(shares, joint, codes, n_units: int) -> np.ndarray:
    """(n_units, 6, n_shares): the mean band profile of each fault type 1-6 at each joint."""
    templates = np.zeros((n_units, N_TYPES, shares.shape[1]))
    for j in range(n_units):
        for code in range(1, N_TYPES + 1):
            chosen = (joint == j) & (codes == code)
            if chosen.any():
                templates[j, code - 1] = shares[chosen].mean(axis=0)
    return templates


def _template_similarity(shares, templates, n_families: int) -> np.ndarray:
    """Cosine similarity (n, 2 * 6) of each row's race families' parts of ``shares`` (n,
    n_families * n_bins) to those of its templates (n, 6, n_families * n_bins). How a race
    defect's line power spreads over the band carries the direction of its force (Table 6
    tells OF-Y from OF-Z by it); the ball defect's one type has no direction to tell, so its
    family is left out."""
    columns = []
    rows, means = (np.split(part, n_families, axis=-1) for part in (shares[:, None], templates))
    for a, b in zip(rows[:len(RACE_FAMILIES)], means[:len(RACE_FAMILIES)]):
        norms = np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2)
        columns.append(np.sum(a * b, axis=2) / np.maximum(norms, 1e-12))
    return np.hstack(columns)


def _per_joint(values, joint, n_units: int) -> np.ndarray:
    """``values`` (n, F) spread into one block of columns per joint (n, n_units * F): each
    joint learns its own weights (its own housing modes)."""
    return (values[:, None, :] * _one_hot(joint, n_units)[:, :, None]).reshape(len(values), -1)
