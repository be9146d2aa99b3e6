"""What the per-joint diagnosers share: windows (n, T, C) in, one fault code per joint out."""

from __future__ import annotations

import numpy as np
from sklearn.base import ClassifierMixin, MultiOutputMixin

from gluondiag import labels


class PerJointClassifierMixin(MultiOutputMixin, ClassifierMixin):
    """A classifier of 3-D windows whose target is a fault code per joint, (n_windows, 6)."""

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.single_output = False
        tags.input_tags.two_d_array = False
        tags.input_tags.three_d_array = True
        return tags


def check_fault_codes(Y, n_codes: int = labels.N_FAULT_TYPES,
                      n_units: int = labels.N_JOINTS) -> np.ndarray:
    """``Y`` as an (n, ``n_units``) int array of fault codes below ``n_codes`` (default: the
    codes 0-5 of Table 6, which the paper's models learn, on the arm's 6 joints), or a
    ValueError."""
    Y = np.asarray(Y)
    if Y.ndim != 2 or Y.shape[1] != n_units:
        raise ValueError(
            f"Y must hold one fault code per joint, shape (n_windows, {n_units}), got {Y.shape}"
        )
    labels.checked_codes(Y)  # raises for non-integer codes or codes outside 0-6
    beyond = np.unique(Y[Y >= n_codes]).astype(int).tolist()
    if beyond:
        names = [labels.code_name(code) for code in beyond]
        raise ValueError(f"fault codes {beyond} ({', '.join(names)}) are beyond what this "
                         f"estimator learns (codes 0-{n_codes - 1}"
                         + (", the paper's Table 6)" if n_codes == labels.N_FAULT_TYPES
                            else ")"))
    return Y.astype(int)
