import numpy as np
import pytest

from gluondiag.labels import N_JOINTS
from gluondiag.robot import GLUON_6L3
from gluondiag.robot.params import Cylinder

PAPER_TABLE_1 = [  # alpha [deg], a [mm], d [mm], range [deg]
    (90, 0, 158.5, 140), (0, 173, 0, 90), (0, 173, 0, 140),
    (90, 0, 79.2, 140), (-90, 0, 79.2, 140), (0, 0, 41.7, 360),
]


def test_dh_table_is_the_papers_in_si_units():
    for link, (alpha, a, d, rng) in zip(GLUON_6L3.links, PAPER_TABLE_1):
        assert link.alpha == pytest.approx(np.deg2rad(alpha))
        assert link.a == pytest.approx(a / 1000.0)
        assert link.d == pytest.approx(d / 1000.0)
        assert (link.q_min, link.q_max) == pytest.approx((-np.deg2rad(rng), np.deg2rad(rng)))
        assert link.offset == 0.0


def test_masses_and_inertias_are_physical():
    assert 2.0 < GLUON_6L3.total_mass < 8.0  # a desktop arm of a few kg
    for link in GLUON_6L3.links:
        assert link.mass > 0
        assert np.allclose(link.inertia, link.inertia.T)
        principal = np.linalg.eigvalsh(link.inertia)
        assert principal.min() > 0
        # triangle inequality of principal moments holds for every real body
        assert principal[2] <= principal[0] + principal[1] + 1e-15
        assert np.linalg.norm(link.com) < 0.2


def test_drives_are_harmonic_drive_like_and_stable():
    for link in GLUON_6L3.links:
        assert 50 <= link.gear_ratio <= 120
        assert link.kp > 0 and link.kd > 0 and link.viscous_friction >= 0
        assert 0 < link.qd_max and 0 < link.qdd_max


def test_cylinder_inertia_matches_textbook_formula():
    c = Cylinder(mass=2.0, radius=0.1, length=0.3)
    inertia = c.inertia_about_centre(np.array([0.0, 0.0, 1.0]))
    assert inertia[2, 2] == pytest.approx(0.5 * 2.0 * 0.1**2)
    assert inertia[0, 0] == pytest.approx(2.0 * (3 * 0.1**2 + 0.3**2) / 12)


def test_one_sensor_per_joint_on_its_housing():
    # the label tables, the plant's outputs and the diagnosers size themselves on N_JOINTS
    assert len(GLUON_6L3.sensors) == GLUON_6L3.n_joints == N_JOINTS
    for joint, sensor in enumerate(GLUON_6L3.sensors):
        assert sensor.frame == joint  # joint j's housing rides on link j-1
        assert np.dot(sensor.axis, (0.0, 0.0, 1.0)) == 0.0  # radial to the joint axis z_{j-1}
        assert np.linalg.norm(sensor.position) > 0
