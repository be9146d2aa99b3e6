"""scikit-learn's estimator checks that apply to the two diagnosers.

Both read 3-D windows (and JointDiagnoser per-joint fault codes; BearingDiagnoser no labels at
all), so every check that fits on sklearn's 2-D data fails at its first fit, by design; the
checks of the estimator's conventions run here (parameters stored untouched by ``__init__``,
``get_params`` / ``set_params`` / ``clone`` round trips, repr, tags, mixin order), and the fit
contract on windows is tested beside each diagnoser (test_joint_diagnoser, test_bearing_diagnoser).
"""

import pytest
from sklearn.base import clone
from sklearn.utils import estimator_checks

from gluondiag.pipeline import BearingDiagnoser, JointDiagnoser

CONVENTIONS = ("check_no_attributes_set_in_init", "check_get_params_invariance",
               "check_set_params", "check_estimator_repr", "check_estimator_cloneable",
               "check_estimator_tags_renamed", "check_valid_tag_types", "check_mixin_order",
               "check_do_not_raise_errors_in_init_or_set_params",
               "check_parameters_default_constructible")
DIAGNOSERS = (JointDiagnoser(fs=10_000.0, false_alarm_rate=0.02, max_windows=4),
              BearingDiagnoser(fs=12_000.0, band=(2_500.0, 4_500.0), min_revolutions=8.0))


@pytest.mark.parametrize("check", CONVENTIONS)
@pytest.mark.parametrize("diagnoser", DIAGNOSERS, ids=lambda d: type(d).__name__)
def test_the_diagnosers_keep_scikit_learns_conventions(diagnoser, check):
    getattr(estimator_checks, check)(type(diagnoser).__name__, clone(diagnoser))
