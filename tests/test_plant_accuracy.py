"""The FMU against an independent solution of the same Modelica source (gluondiag.plant.reference)."""

import numpy as np
import pytest

from gluondiag.plant import Scenario, simulate
from gluondiag.plant.reference import reference_solution
from plant_helpers import vibration_rms


def _compare(scenario):
    reference, names = reference_solution(scenario)
    signals = simulate(scenario)
    acc, q = reference[:, :6], reference[:, 6:12]
    assert names[:6] == [f"acc[{j}]" for j in range(1, 7)]
    error = signals.acc - acc
    relative = np.sqrt((error**2).mean(0)) / np.sqrt((acc**2).mean(0))
    return relative, np.abs(signals.q - q).max(), signals


@pytest.mark.parametrize("motion_id, duration", [
    (2, 0.4),
    (1, 0.8),  # joints 1 and 2 start from rest: impacts at near-zero shaft speed
])
def test_fmu_matches_a_4x_finer_single_rate_solution(motion_id, duration):
    scenario = Scenario(motion=motion_id, duration=duration, faults=(1, 3, 2, 4, 5, 1), seed=2)
    relative, q_error, signals = _compare(scenario)
    assert vibration_rms(signals.acc, signals.fs).max() > 0.02  # impacts did ring
    assert relative.max() <= 0.01
    # the motion tables' torque by Catmull-Rom (2.6e-10 rad here; linear interpolation: 1.6e-8)
    assert q_error <= 2e-9


@pytest.mark.slow
@pytest.mark.parametrize("motion_id", [1, 2])
def test_fmu_matches_the_reference_over_three_seconds(motion_id):
    scenario = Scenario(motion=motion_id, duration=3.0, faults=(1, 3, 2, 4, 5, 1), seed=7)
    relative, q_error, _ = _compare(scenario)
    assert relative.max() <= 0.01
    assert q_error <= 2e-8
