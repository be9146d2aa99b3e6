"""Deep-groove ball bearing: geometry, characteristic frequencies and defect impact force.

The one source of bearing numbers. Every joint's motor bearing is a 6205-2RS
(``BEARING_6205_2RS``) of GCr15 steel (``GCR15``); everything is in SI units.

Characteristic frequencies
--------------------------
With the outer race fixed, shaft frequency f_r and γ = (d_b/D_m) cos α (paper Eqs. 14, 16):

* FTF  = (f_r/2)(1 − γ)             cage (fundamental train)
* BPFO = (Z/2) f_r (1 − γ)          ball pass, outer race
* BPFI = (Z/2) f_r (1 + γ)          ball pass, inner race
* BSF  = (D_m/(2 d_b)) f_r (1 − γ²)  ball spin; a ball defect strikes both races, so it rings
  at 2·BSF (the 4.7135·f_r quoted for the 6205 in the CWRU bearing data).

For the 6205-2RS: BPFO = 3.5848 f_r and BPFI = 5.4152 f_r (107.54 Hz and 162.46 Hz at 30 Hz).

Defect impact force (paper Eqs. 11-12)
---------------------------------------
A ball of diameter d_b crossing a localized defect of width w_d on a raceway of diameter d
(d_i = D_m − d_b cos α, d_o = D_m + d_b cos α; rolling-direction radius r = d/(2 cos α))
drops by the sagitta of its own surface over the chord w_d, and the raceway under the chord
falls away (convex inner race, +) or rises (concave outer race, −) by its sagitta:

    δ = (d_b/2)(1 − cos(w_d/d_b)) ± r (1 − cos(w_d/(2r)))                       (Eq. 12)

Eq. 12 as printed swaps the two cosine arguments (and writes w_b for w_d); read literally it
gives a negative δ on the outer race (−46 µm at w_d = 0.5 mm), so the sagitta form above is
the one used. The Hertz point contact (Hamrock & Brewe 1983 approximations) then gives

    P = π κ E' sqrt(2 ε R δ³ / (9 F³)) = K δ^(3/2)                               (Eq. 11)

with curvature sums 1/R_x = 2/d_b ± 1/r (+ inner, − outer), 1/R_y = 2/d_b − 1/(f d_b)
(groove conformity f = groove radius / d_b, 0.52 for both races), 1/R = 1/R_x + 1/R_y,
κ = (R_y/R_x)^(2/π), ε = 1 + (π/2 − 1) R_x/R_y, F = π/2 + (π/2 − 1) ln(R_y/R_x) and
E' = E/(1 − ν²). The paper calls ε the first and F the second elliptic integral; Eq. 11 holds
with ε the second and F the first, which is how it is used here.

For the 6205-2RS in GCr15 at w_d = 0.5 mm, consistent SI gives δ_o = 6.539 µm, δ_i = 9.879 µm,
**P_o = 447.0 N and P_i = 795.0 N** (exact elliptic integrals: 448.0 N and 785.0 N).
The paper's P_o = 0.4311 N and P_i = 0.7950 N are reproduced to all four digits by the same
formulas with two slips:

1. E entered in GPa with lengths in mm, which yields kN, reported as N (a factor 1e-3);
2. the outer raceway curvature taken with a convex sign, 1/R_x = 2/d_b + 1/r_o
   (447.0 → 431.1 before the factor 1e-3); the inner race is unaffected.

Ball defects
------------
A defect on a ball meets the outer and the inner race once each per spin revolution (2·BSF)
with the Hertz force of its width on each race, and the cage carries it through the load zone
(FTF). It meets them only where the ball's spin axis puts it on the contact track: the ball's
axis wanders, so a spin's great circle passes the defect at a random distance. For an axis
that wanders over every direction, the defect lies within an angle β of the track's great
circle with probability sin β (the share of a sphere's surface within β of a great circle),
β = (a + w_d/2)/(d_b/2), a the semi-axis of the Hertz contact ellipse across the rolling
direction (Hamrock & Brewe: a = (6 κ² ε Q R / (π E'))^(1/3)). At the reference ball load
``REFERENCE_BALL_LOAD_N`` (100 N: about 5 F_r / Z of a 6205 carrying a 180 N radial load, a
servo motor's belt or gear mesh) a = 0.61 mm on the inner race, and a 0.5 mm defect strikes in
21 % of the spins (``ball_strike_probability``): the plant's default. That is why a ball
defect's envelope lines stand lower than a race defect's of the same width, and why they are
hard to find in real recordings.

The project uses the consistent SI value (``convention="si"``, the default);
``convention="paper"`` returns the paper's numbers. The force is that of the defect's
additional deformation alone and does not depend on the bearing load; the plant scales it by
the bearing's radial load.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .labels import BALL, INNER_RACE, OUTER_RACE

Race = Literal["inner", "outer"]
RACES = ("inner", "outer")
CONVENTIONS = ("si", "paper")
DEFAULT_DEFECT_WIDTH_M = 0.5e-3
RESONANCE_BAND_HZ = (1500.0, 4500.0)
"""Band [Hz] where the defect impacts ring: it holds the housings' radial modes
(``modelica/GluonRobot/HousingChain.mo``: first modes 1.8-3.2 kHz, second modes 1.2 times
higher), so it is the band-pass of envelope analysis."""
_PAPER_KN_REPORTED_AS_N = 1e-3
REFERENCE_BALL_LOAD_N = 100.0
"""Ball load [N] at which the contact track of ``ball_strike_probability`` is taken."""


@dataclass(frozen=True)
class BallBearing:
    """A ball bearing's geometry.

    Parameters
    ----------
    pitch_diameter_m : float
        Pitch diameter D_m [m].
    ball_diameter_m : float
        Ball diameter d_b [m], smaller than ``pitch_diameter_m``.
    n_balls : int
        Number of balls Z.
    contact_angle_rad : float
        Contact angle α [rad], 0 for a radially loaded deep-groove bearing.
    inner_groove_conformity, outer_groove_conformity : float
        Groove radius over ball diameter, above 0.5 [-].
    name : str
        Designation.
    """

    pitch_diameter_m: float
    ball_diameter_m: float
    n_balls: int
    contact_angle_rad: float = 0.0
    inner_groove_conformity: float = 0.52
    outer_groove_conformity: float = 0.52
    name: str = ""

    def __post_init__(self):
        if not (np.isfinite(self.pitch_diameter_m) and self.pitch_diameter_m > 0):
            raise ValueError(f"pitch_diameter_m must be positive, got {self.pitch_diameter_m}")
        if not (np.isfinite(self.ball_diameter_m) and self.ball_diameter_m > 0):
            raise ValueError(f"ball_diameter_m must be positive, got {self.ball_diameter_m}")
        if self.ball_diameter_m >= self.pitch_diameter_m:
            raise ValueError(
                f"ball_diameter_m ({self.ball_diameter_m}) must be smaller than "
                f"pitch_diameter_m ({self.pitch_diameter_m})"
            )
        if (
            isinstance(self.n_balls, bool)
            or not isinstance(self.n_balls, (int, np.integer))
            or self.n_balls < 1
        ):
            raise ValueError(f"n_balls must be a positive integer, got {self.n_balls}")
        if not 0.0 <= self.contact_angle_rad < np.pi / 2:
            raise ValueError(
                f"contact_angle_rad must be in [0, pi/2), got {self.contact_angle_rad}"
            )
        for field in ("inner_groove_conformity", "outer_groove_conformity"):
            value = getattr(self, field)
            if not (np.isfinite(value) and value > 0.5):
                raise ValueError(f"{field} must be above 0.5 (the ball must fit), got {value}")

    @property
    def diameter_ratio(self) -> float:
        """γ = (d_b/D_m) cos α [-]."""
        return self.ball_diameter_m / self.pitch_diameter_m * np.cos(self.contact_angle_rad)

    @property
    def ftf_ratio(self) -> float:
        """Cage frequency per shaft frequency [-]."""
        return 0.5 * (1.0 - self.diameter_ratio)

    @property
    def bpfo_ratio(self) -> float:
        """Outer-race ball-pass frequency per shaft frequency [-]."""
        return 0.5 * self.n_balls * (1.0 - self.diameter_ratio)

    @property
    def bpfi_ratio(self) -> float:
        """Inner-race ball-pass frequency per shaft frequency [-]."""
        return 0.5 * self.n_balls * (1.0 + self.diameter_ratio)

    @property
    def bsf_ratio(self) -> float:
        """Ball spin frequency per shaft frequency [-]."""
        return self.pitch_diameter_m / (2.0 * self.ball_diameter_m) * (1.0 - self.diameter_ratio**2)

    def raceway_diameter_m(self, race: Race) -> float:
        """Diameter [m] of the ``"inner"`` or ``"outer"`` raceway at the ball contact."""
        sign = -1.0 if _check_race(race) == "inner" else 1.0
        return self.pitch_diameter_m + sign * self.ball_diameter_m * np.cos(self.contact_angle_rad)

    def groove_conformity(self, race: Race) -> float:
        """Groove radius over ball diameter of the ``"inner"`` or ``"outer"`` race [-]."""
        if _check_race(race) == "inner":
            return self.inner_groove_conformity
        return self.outer_groove_conformity


@dataclass(frozen=True)
class BearingMaterial:
    """An isotropic elastic material: Young's modulus [Pa], Poisson ratio [-]."""

    name: str
    youngs_modulus_pa: float
    poisson_ratio: float

    def __post_init__(self):
        if not (np.isfinite(self.youngs_modulus_pa) and self.youngs_modulus_pa > 0):
            raise ValueError(f"youngs_modulus_pa must be positive, got {self.youngs_modulus_pa}")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio must be in (-1, 0.5), got {self.poisson_ratio}")

    @property
    def effective_modulus_pa(self) -> float:
        """E' = E/(1 − ν²) [Pa] of a contact between two bodies of this material."""
        return self.youngs_modulus_pa / (1.0 - self.poisson_ratio**2)


BEARING_6205_2RS = BallBearing(
    pitch_diameter_m=39.04e-3, ball_diameter_m=7.94e-3, n_balls=9, name="6205-2RS"
)
BEARING_6203_2RS = BallBearing(
    pitch_diameter_m=1.122 * 25.4e-3, ball_diameter_m=0.2656 * 25.4e-3, n_balls=8,
    name="6203-2RS"
)
"""The fan-end bearing of the CWRU rig (1.122 in pitch, 0.2656 in balls)."""
BEARING_NICE = BallBearing(
    pitch_diameter_m=1.245 * 25.4e-3, ball_diameter_m=0.235 * 25.4e-3, n_balls=8, name="NICE"
)
"""The MFPT rig's NICE bearing (its data set's NiceBearing.m: 1.245 in pitch, 8 rollers of
0.235 in, contact angle 0)."""
BEARING_ZA_2115 = BallBearing(
    pitch_diameter_m=2.815 * 25.4e-3, ball_diameter_m=0.331 * 25.4e-3, n_balls=16,
    contact_angle_rad=float(np.radians(15.17)), name="ZA-2115"
)
"""The Rexnord ZA-2115 of the IMS (University of Cincinnati) run-to-failure rig: two rows of
16 rollers of 0.331 in on a 2.815 in pitch, contact angle 15.17° (its data set's readme; at
its 2000 rpm, BPFO 236.4 Hz and BPFI 296.9 Hz)."""
BEARINGS = {bearing.name: bearing for bearing in (BEARING_6205_2RS, BEARING_6203_2RS,
                                                  BEARING_NICE, BEARING_ZA_2115)}
"""The bearings known by name (the robot's motors' and the paper's 6205-2RS, the CWRU rig's
fan-end 6203-2RS, the MFPT rig's NICE, the IMS rig's ZA-2115)."""


def parse_bearing(text: str) -> BallBearing:
    """A bearing by its name in :data:`BEARINGS` or by its dimensions: ``"d,D,Z[,alpha]"``,
    the ball diameter and the pitch diameter [mm], the number of balls and the contact angle
    [deg] (default 0).

    Examples
    --------
    >>> parse_bearing("6205-2RS") is BEARING_6205_2RS
    True
    >>> round(float(parse_bearing("5.969,31.623,8").bpfo_ratio), 3)  # the NICE bearing
    3.245
    """
    text = str(text).strip()
    if text in BEARINGS:
        return BEARINGS[text]
    parts = text.split(",")
    if len(parts) == 1:
        raise ValueError(f"unknown bearing {text!r}: give one of {', '.join(sorted(BEARINGS))} "
                         "or its dimensions d,D,Z[,alpha] (ball and pitch diameter [mm], "
                         "number of balls, contact angle [deg])")
    try:
        if len(parts) not in (3, 4):
            raise ValueError
        ball_mm, pitch_mm = float(parts[0]), float(parts[1])
        n_balls = int(parts[2])
        angle_deg = float(parts[3]) if len(parts) == 4 else 0.0
        return BallBearing(pitch_diameter_m=pitch_mm * 1e-3, ball_diameter_m=ball_mm * 1e-3,
                           n_balls=n_balls, contact_angle_rad=np.deg2rad(angle_deg),
                           name=f"bearing {text}")
    except ValueError as error:
        why = f" ({error})" if str(error) else ""
        raise ValueError(f"bad bearing dimensions {text!r}{why}: give d,D,Z[,alpha], the ball "
                         "and pitch diameter [mm], the number of balls (an integer) and the "
                         "contact angle [deg], e.g. 7.94,39.04,9") from None
GCR15 = BearingMaterial(name="GCr15", youngs_modulus_pa=207e9, poisson_ratio=0.29)


def ftf(shaft_frequency_hz, bearing: BallBearing = BEARING_6205_2RS):
    """Cage (fundamental train) frequency [Hz] from shaft frequency [Hz], elementwise."""
    return bearing.ftf_ratio * _check_shaft_frequency(shaft_frequency_hz)


def bpfo(shaft_frequency_hz, bearing: BallBearing = BEARING_6205_2RS):
    """Outer-race ball-pass frequency [Hz] from shaft frequency [Hz], elementwise (Eq. 14).

    Examples
    --------
    >>> round(float(bpfo(30.0)), 2)
    107.54
    """
    return bearing.bpfo_ratio * _check_shaft_frequency(shaft_frequency_hz)


def bpfi(shaft_frequency_hz, bearing: BallBearing = BEARING_6205_2RS):
    """Inner-race ball-pass frequency [Hz] from shaft frequency [Hz], elementwise (Eq. 16).

    Examples
    --------
    >>> round(float(bpfi(30.0)), 2)
    162.46
    """
    return bearing.bpfi_ratio * _check_shaft_frequency(shaft_frequency_hz)


def bsf(shaft_frequency_hz, bearing: BallBearing = BEARING_6205_2RS):
    """Ball spin frequency [Hz] from shaft frequency [Hz], elementwise.

    A defect on a ball strikes both races, so it rings at 2·BSF.
    """
    return bearing.bsf_ratio * _check_shaft_frequency(shaft_frequency_hz)


LINE_FAMILIES = {"bpfo": ("bpfo", "2bpfo", "3bpfo"),
                 "bpfi": ("bpfi", "2bpfi", "bpfi-1x", "bpfi+1x"),
                 "bsf": ("2bsf", "2bsf-ftf", "2bsf+ftf", "bsf")}
"""Orders whose line power makes each family's sub-band shares and absolute level."""
FAMILY_LOCATIONS = {"bpfo": OUTER_RACE, "bpfi": INNER_RACE, "bsf": BALL}
"""The defect location (``gluondiag.labels``) whose lines each family holds."""


def bearing_orders(bearing: BallBearing = BEARING_6205_2RS) -> dict[str, float]:
    """The orders [events per shaft revolution] where a defect of ``bearing`` shows.

    Outer race: BPFO and two harmonics. Inner race: BPFI, its second harmonic and its sidebands
    at ±1 shaft order (the defect turns through the load zone once per revolution). Ball: two
    contacts per spin (2 × BSF), its sidebands at ± the cage order FTF (the cage carries the
    ball through the load zone) and BSF itself (the two races' contacts differ in force).
    Shaft orders 1 and 2 (the inner-race modulation itself).

    Examples
    --------
    >>> {name: round(float(order), 3)
    ...  for name, order in bearing_orders().items()}  # doctest: +NORMALIZE_WHITESPACE
    {'bpfo': 3.585, '2bpfo': 7.17, '3bpfo': 10.754, 'bpfi': 5.415, '2bpfi': 10.83,
     'bpfi-1x': 4.415, 'bpfi+1x': 6.415, '2bsf': 4.713, '2bsf-ftf': 4.315, '2bsf+ftf': 5.112,
     'bsf': 2.357, '1x': 1.0, '2x': 2.0}
    """
    outer, inner, ball = bearing.bpfo_ratio, bearing.bpfi_ratio, 2 * bearing.bsf_ratio
    return {"bpfo": outer, "2bpfo": 2 * outer, "3bpfo": 3 * outer, "bpfi": inner,
            "2bpfi": 2 * inner, "bpfi-1x": inner - 1.0, "bpfi+1x": inner + 1.0, "2bsf": ball,
            "2bsf-ftf": ball - bearing.ftf_ratio, "2bsf+ftf": ball + bearing.ftf_ratio,
            "bsf": bearing.bsf_ratio, "1x": 1.0, "2x": 2.0}


def defect_deformation(
    race: Race,
    defect_width_m=DEFAULT_DEFECT_WIDTH_M,
    bearing: BallBearing = BEARING_6205_2RS,
):
    """Additional contact deformation δ [m] of a ball crossing a defect of width [m] (Eq. 12).

    Elementwise over ``defect_width_m``; see the module docstring for the derivation.
    """
    sign = 1.0 if _check_race(race) == "inner" else -1.0
    width = _check_defect_width(defect_width_m, bearing)
    ball_radius = 0.5 * bearing.ball_diameter_m
    race_radius = _race_rolling_radius_m(race, bearing)
    return _sagitta(ball_radius, width) + sign * _sagitta(race_radius, width)


def contact_stiffness(
    race: Race,
    bearing: BallBearing = BEARING_6205_2RS,
    material: BearingMaterial = GCR15,
) -> float:
    """Hertz ball/raceway stiffness K [N/m^1.5] in P = K δ^1.5 (Eq. 11, Hamrock–Brewe).

    Examples
    --------
    >>> f"{contact_stiffness('inner'):.3e}"
    '2.561e+10'
    """
    race_sign = 1.0 if _check_race(race) == "inner" else -1.0
    return _hertz_stiffness(race, bearing, material, race_sign)


def defect_impact_force(
    race: Race,
    defect_width_m=DEFAULT_DEFECT_WIDTH_M,
    bearing: BallBearing = BEARING_6205_2RS,
    material: BearingMaterial = GCR15,
    *,
    convention: Literal["si", "paper"] = "si",
):
    """Impact force [N] of a ball crossing a localized defect on a race (Eqs. 11-12).

    Parameters
    ----------
    race : {"inner", "outer"}
        Raceway carrying the defect.
    defect_width_m : float or array_like
        Defect width w_d [m], at least 0 and below the ball diameter.
    bearing : BallBearing
    material : BearingMaterial
    convention : {"si", "paper"}
        ``"si"``: consistent SI units (the project's force). ``"paper"``: the paper's
        numbers, with its outer-race curvature sign and kN reported as N (module docstring).

    Returns
    -------
    float or ndarray
        Force [N], shaped like ``defect_width_m``; not yet scaled by the bearing load.

    Examples
    --------
    >>> round(float(defect_impact_force("inner")), 1)
    795.0
    >>> round(float(defect_impact_force("outer", convention="paper")), 4)
    0.4311
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    delta = defect_deformation(race, defect_width_m, bearing)
    if convention == "si":
        return contact_stiffness(race, bearing, material) * delta**1.5
    paper_stiffness = _hertz_stiffness(race, bearing, material, race_sign=1.0)
    return _PAPER_KN_REPORTED_AS_N * paper_stiffness * delta**1.5


def contact_halfwidth(
    race: Race,
    ball_load_n: float = REFERENCE_BALL_LOAD_N,
    bearing: BallBearing = BEARING_6205_2RS,
    material: BearingMaterial = GCR15,
) -> float:
    """Semi-axis a [m] of the Hertz contact ellipse across the rolling direction (Hamrock–Brewe).

    Examples
    --------
    >>> round(contact_halfwidth("inner") * 1e3, 3)
    0.607
    """
    if not (np.isfinite(ball_load_n) and ball_load_n > 0):
        raise ValueError(f"ball_load_n must be a positive load [N], got {ball_load_n!r}")
    race_sign = 1.0 if _check_race(race) == "inner" else -1.0
    kappa, second_kind, _, r_eff = _contact_shape(race, bearing, race_sign)
    return float((6.0 * kappa**2 * second_kind * ball_load_n * r_eff
                  / (np.pi * material.effective_modulus_pa)) ** (1.0 / 3.0))


def ball_strike_probability(
    defect_width_m=DEFAULT_DEFECT_WIDTH_M,
    bearing: BallBearing = BEARING_6205_2RS,
    ball_load_n: float = REFERENCE_BALL_LOAD_N,
    material: BearingMaterial = GCR15,
):
    """Share of a defective ball's spin revolutions in which the defect meets the races.

    sin((a + w_d/2)/(d_b/2)) for a spin axis that wanders over every direction, a the inner
    race's contact half-width (the narrower track); see the module docstring.

    Examples
    --------
    >>> round(float(ball_strike_probability(0.5e-3)), 3)
    0.214
    """
    width = _check_defect_width(defect_width_m, bearing)
    track = contact_halfwidth("inner", ball_load_n, bearing, material)
    return np.sin(np.minimum((track + width / 2.0) / (bearing.ball_diameter_m / 2.0), np.pi / 2))


def _contact_shape(race, bearing, race_sign):
    """(κ, ε, F, R) of the ball/raceway contact: ellipticity, the second and first elliptic
    integrals and the effective radius [m] (Hamrock–Brewe approximations)."""
    ball_curvature = 2.0 / bearing.ball_diameter_m
    rx = 1.0 / (ball_curvature + race_sign / _race_rolling_radius_m(race, bearing))
    groove_radius = bearing.groove_conformity(race) * bearing.ball_diameter_m
    ry = 1.0 / (ball_curvature - 1.0 / groove_radius)
    r_eff = 1.0 / (1.0 / rx + 1.0 / ry)
    ratio = max(rx, ry) / min(rx, ry)
    kappa = ratio ** (2.0 / np.pi)
    second_kind = 1.0 + (np.pi / 2.0 - 1.0) / ratio
    first_kind = np.pi / 2.0 + (np.pi / 2.0 - 1.0) * np.log(ratio)
    return kappa, second_kind, first_kind, r_eff


def _hertz_stiffness(race, bearing, material, race_sign) -> float:
    """K [N/m^1.5]; ``race_sign`` +1 treats the race as convex, −1 as concave."""
    kappa, second_kind, first_kind, r_eff = _contact_shape(race, bearing, race_sign)
    return float(
        np.pi * kappa * material.effective_modulus_pa
        * np.sqrt(2.0 * second_kind * r_eff / (9.0 * first_kind**3))
    )


def _race_rolling_radius_m(race, bearing) -> float:
    """Radius of curvature [m] of the raceway in the rolling direction."""
    return bearing.raceway_diameter_m(race) / (2.0 * np.cos(bearing.contact_angle_rad))


def _sagitta(radius_m, chord_m):
    """Height [m] of an arc of radius [m] over a chord [m], half-angle ≈ chord/(2·radius)."""
    return radius_m * (1.0 - np.cos(chord_m / (2.0 * radius_m)))


def _check_race(race) -> str:
    if race not in RACES:
        raise ValueError(f"race must be one of {RACES}, got {race!r}")
    return race


def _check_shaft_frequency(shaft_frequency_hz) -> np.ndarray:
    f = np.asarray(shaft_frequency_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("shaft_frequency_hz must be finite and non-negative")
    return f


def _check_defect_width(defect_width_m, bearing) -> np.ndarray:
    width = np.asarray(defect_width_m, dtype=float)
    if not np.all(np.isfinite(width)) or np.any(width < 0):
        raise ValueError("defect_width_m must be finite and non-negative")
    if np.any(width >= bearing.ball_diameter_m):
        raise ValueError(
            f"defect_width_m must be below the ball diameter ({bearing.ball_diameter_m} m): "
            "the model covers localized defects the ball bridges"
        )
    return width
