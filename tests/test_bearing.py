"""Bearing geometry, characteristic frequencies and defect impact force against the paper."""

import math

import hertz_helpers
import numpy as np
import pytest

from gluondiag.bearing import (
    BEARING_6203_2RS,
    BEARING_6205_2RS,
    BEARINGS,
    DEFAULT_DEFECT_WIDTH_M,
    GCR15,
    BallBearing,
    BearingMaterial,
    bpfi,
    bpfo,
    bsf,
    contact_stiffness,
    defect_deformation,
    defect_impact_force,
    ftf,
)


def test_6205_geometry_and_material_are_the_papers():
    assert BEARING_6205_2RS.pitch_diameter_m == 39.04e-3
    assert BEARING_6205_2RS.ball_diameter_m == 7.94e-3
    assert BEARING_6205_2RS.n_balls == 9
    assert BEARING_6205_2RS.contact_angle_rad == 0.0
    assert GCR15.youngs_modulus_pa == 207e9
    assert GCR15.poisson_ratio == 0.29
    assert DEFAULT_DEFECT_WIDTH_M == 0.5e-3


def test_frequency_ratios_of_6205():
    assert BEARING_6205_2RS.bpfo_ratio == pytest.approx(3.5848, abs=5e-5)
    assert BEARING_6205_2RS.bpfi_ratio == pytest.approx(5.4152, abs=5e-5)
    # The CWRU bearing table for the same 6205 geometry: cage 0.39828, ball defect (2·BSF) 4.7135.
    assert BEARING_6205_2RS.ftf_ratio == pytest.approx(0.39828, abs=5e-5)
    assert 2 * BEARING_6205_2RS.bsf_ratio == pytest.approx(4.7135, abs=5e-5)


def test_frequency_ratios_of_the_cwru_fan_end_6203():
    # CWRU's table for its fan-end 6203-2RS JEM: 4.9469, 3.0530, 0.3817, 2 x BSF 3.9874
    bearing = BEARINGS["6203-2RS"]
    assert bearing is BEARING_6203_2RS and BEARINGS["6205-2RS"] is BEARING_6205_2RS
    assert bearing.bpfi_ratio == pytest.approx(4.9469, abs=5e-4)
    assert bearing.bpfo_ratio == pytest.approx(3.0530, abs=5e-4)
    assert bearing.ftf_ratio == pytest.approx(0.3817, abs=5e-4)
    assert 2 * bearing.bsf_ratio == pytest.approx(3.9874, abs=5e-4)


def test_frequencies_of_the_ims_rigs_za_2115_at_2000_rpm():
    # the IMS data set's readme: BPFO 236.4 Hz, BPFI 296.9 Hz, BSF 139.9 Hz, FTF 14.8 Hz
    bearing, shaft_hz = BEARINGS["ZA-2115"], 2000 / 60
    for ratio, hz in ((bearing.bpfo_ratio, 236.4), (bearing.bpfi_ratio, 296.9),
                      (bearing.bsf_ratio, 139.9), (bearing.ftf_ratio, 14.8)):
        assert ratio * shaft_hz == pytest.approx(hz, abs=0.05)


def test_paper_frequencies_at_30_hz():
    assert bpfo(30.0) == pytest.approx(107.54, abs=0.005)
    assert bpfi(30.0) == pytest.approx(162.46, abs=0.005)


def test_frequencies_are_vectorised_and_linear_in_shaft_frequency():
    f_r = np.array([[0.0, 10.0], [30.0, 45.5]])
    for func, ratio in [
        (ftf, BEARING_6205_2RS.ftf_ratio),
        (bpfo, BEARING_6205_2RS.bpfo_ratio),
        (bpfi, BEARING_6205_2RS.bpfi_ratio),
        (bsf, BEARING_6205_2RS.bsf_ratio),
    ]:
        out = func(f_r)
        assert out.shape == f_r.shape
        np.testing.assert_allclose(out, ratio * f_r)


def test_contact_angle_enters_through_cos():
    angled = BallBearing(39.04e-3, 7.94e-3, 9, contact_angle_rad=math.radians(15))
    gamma = 7.94 / 39.04 * math.cos(math.radians(15))
    assert angled.bpfo_ratio == pytest.approx(4.5 * (1 - gamma))
    assert angled.bpfi_ratio == pytest.approx(4.5 * (1 + gamma))


WIDTHS_M = (0.2e-3, 0.5e-3, 1.0e-3)  # where Eq. 12's arc and chord readings agree to 0.7 %


def test_defect_deformation_at_half_a_millimetre():
    # Sagitta form of Eq. 12: δ = (d_b/2)(1 − cos(w/d_b)) ± (d/2)(1 − cos(w/d)).
    assert defect_deformation("inner") == pytest.approx(9.8785e-6, rel=1e-4)
    assert defect_deformation("outer") == pytest.approx(6.5386e-6, rel=1e-4)
    for race in ("inner", "outer"):  # the chord sagittas of the geometry
        assert defect_deformation(race, WIDTHS_M) == pytest.approx(
            hertz_helpers.deformation(race, np.array(WIDTHS_M)), rel=7e-3)


def test_si_impact_forces():
    # Consistent SI, concave outer race: the exact Hertz ellipse gives 449.0 N and 786.3 N;
    # the Hamrock–Brewe approximations used here 446.98 N and 795.01 N.
    for race in ("inner", "outer"):
        exact = [hertz_helpers.hertz_force(race, hertz_helpers.deformation(race, w))
                 for w in WIDTHS_M]
        assert defect_impact_force(race, WIDTHS_M) == pytest.approx(exact, rel=0.015)
    assert hertz_helpers.hertz_force("outer", hertz_helpers.deformation("outer", 0.5e-3)) == \
        pytest.approx(449.0, abs=0.1)
    assert defect_impact_force("outer") == pytest.approx(446.98, abs=0.01)
    assert defect_impact_force("inner") == pytest.approx(795.01, abs=0.01)


def test_paper_convention_reproduces_the_papers_forces():
    # The paper's 0.4311 N and 0.7950 N are the same formulas evaluated with E in GPa and
    # lengths in mm (so kN, printed as N) and with the outer raceway given a convex curvature.
    assert defect_impact_force("outer", convention="paper") == pytest.approx(0.4311, abs=5e-5)
    assert defect_impact_force("inner", convention="paper") == pytest.approx(0.7950, abs=5e-5)
    for race, paper in (("outer", 0.4311), ("inner", 0.7950)):  # the exact ellipse, same slips
        assert hertz_helpers.paper_force(race, 0.5e-3) == pytest.approx(paper, rel=0.015)
        assert defect_impact_force(race, WIDTHS_M, convention="paper") == pytest.approx(
            [hertz_helpers.paper_force(race, w) for w in WIDTHS_M], rel=0.015)


def test_impact_force_is_vectorised_and_grows_with_width():
    widths = np.array([0.0, 0.1e-3, 0.5e-3, 1.0e-3])
    for race in ("inner", "outer"):
        force = defect_impact_force(race, widths)
        assert force.shape == widths.shape
        assert force[0] == 0.0
        assert np.all(np.diff(force) > 0)
        assert force[2] == pytest.approx(defect_impact_force(race))


def test_inner_race_defect_hits_harder():
    assert defect_impact_force("inner") > defect_impact_force("outer")


def test_effective_modulus():
    assert GCR15.effective_modulus_pa == pytest.approx(207e9 / (1 - 0.29**2))


@pytest.mark.parametrize("width", [-1e-4, np.nan, np.inf, [0.5e-3, -1e-6], 7.94e-3])
def test_bad_defect_width_raises(width):
    with pytest.raises(ValueError, match="defect_width_m"):
        defect_impact_force("outer", width)


@pytest.mark.parametrize("f_r", [-1.0, np.nan, [30.0, -0.1]])
def test_bad_shaft_frequency_raises(f_r):
    for func in (ftf, bpfo, bpfi, bsf):
        with pytest.raises(ValueError, match="shaft_frequency_hz"):
            func(f_r)


@pytest.mark.parametrize("race", ["middle", "Inner", None])
def test_bad_race_raises(race):
    with pytest.raises(ValueError, match="race"):
        defect_impact_force(race)
    with pytest.raises(ValueError, match="race"):
        contact_stiffness(race)


def test_bad_convention_raises():
    with pytest.raises(ValueError, match="convention"):
        defect_impact_force("outer", convention="mm")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(pitch_diameter_m=0.0), "pitch_diameter_m"),
        (dict(pitch_diameter_m=np.nan), "pitch_diameter_m"),
        (dict(ball_diameter_m=-7.94e-3), "ball_diameter_m"),
        (dict(ball_diameter_m=40e-3), "smaller than"),
        (dict(n_balls=0), "n_balls"),
        (dict(n_balls=9.5), "n_balls"),
        (dict(contact_angle_rad=-0.1), "contact_angle_rad"),
        (dict(contact_angle_rad=math.pi / 2), "contact_angle_rad"),
        (dict(inner_groove_conformity=0.5), "inner_groove_conformity"),
        (dict(outer_groove_conformity=np.nan), "outer_groove_conformity"),
    ],
)
def test_bad_geometry_raises(kwargs, match):
    args = dict(pitch_diameter_m=39.04e-3, ball_diameter_m=7.94e-3, n_balls=9) | kwargs
    with pytest.raises(ValueError, match=match):
        BallBearing(**args)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(youngs_modulus_pa=0.0), "youngs_modulus_pa"),
        (dict(youngs_modulus_pa=np.nan), "youngs_modulus_pa"),
        (dict(poisson_ratio=0.5), "poisson_ratio"),
        (dict(poisson_ratio=np.nan), "poisson_ratio"),
    ],
)
def test_bad_material_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        BearingMaterial(**(dict(name="x", youngs_modulus_pa=207e9, poisson_ratio=0.29) | kwargs))


def test_resonance_band_holds_the_housing_modes():
    """The envelope band of gluondiag.bearing brackets the modes HousingChain.mo declares."""
    import re
    from pathlib import Path

    from gluondiag.bearing import RESONANCE_BAND_HZ

    source = (Path(__file__).parents[1] / "modelica/GluonRobot/HousingChain.mo").read_text()
    f1 = [float(v) for v in re.search(r"f1\[6\].*?= \{([^}]*)\}", source).group(1).split(",")]
    ratio = float(re.search(r"f2_ratio.*?= ([0-9.]+)", source).group(1))
    low, high = RESONANCE_BAND_HZ
    assert low < min(f1) and max(f1) * ratio < high
