"""An independent Hertz solution of a ball crossing a raceway defect (paper Eqs. 11-12).

Written from the geometry of the 6205-2RS and GCr15 (paper Section 3.3) for the tests: exact
chord sagittas and the exact contact ellipse (complete elliptic integrals, the ellipticity solved
from the curvatures), where ``gluondiag.bearing`` uses arc sagittas and the Hamrock-Brewe
approximations. The two agree to 1.3 %.
"""

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

PITCH_DIAMETER, BALL_DIAMETER = 39.04e-3, 7.94e-3  # [m]
YOUNGS_MODULUS, POISSON_RATIO = 207e9, 0.29  # [Pa], [-]
GROOVE_CONFORMITY = 0.52  # groove radius / ball diameter, both races
KN_REPORTED_AS_N = 1e-3  # the paper's unit slip (E in GPa, lengths in mm)


def sagitta(radius, chord):
    """Height [m] of a circular arc of ``radius`` [m] over ``chord`` [m]."""
    return radius - np.sqrt(radius**2 - (chord / 2) ** 2)


def raceway_radius(race: str) -> float:
    """Radius [m] of the raceway in the rolling direction (contact angle 0)."""
    sign = -1 if race == "inner" else 1
    return (PITCH_DIAMETER + sign * BALL_DIAMETER) / 2


def deformation(race: str, width):
    """Eq. 12: the ball sinks by its own sagitta over the defect's chord, and the raceway under
    the chord falls away (convex inner race) or rises (concave outer race) by its sagitta.

    The paper's 1 − cos form takes the width as an arc: 0.2 % less at 0.5 mm, 2 % at 2 mm.
    """
    sign = 1 if race == "inner" else -1
    return sagitta(BALL_DIAMETER / 2, width) + sign * sagitta(raceway_radius(race), width)


def hertz_force(race: str, delta, outer_convex: bool = False):
    """Eq. 11, P = π k E' sqrt(2 ℰ R δ³ / (9 𝓕³)) [N], with the exact ellipticity k.

    ``outer_convex`` gives the outer raceway the paper's convex curvature.
    """
    race_sign = -1 if race == "outer" and not outer_convex else 1
    rx = 1 / (2 / BALL_DIAMETER + race_sign / raceway_radius(race))  # rolling direction
    ry = 1 / (2 / BALL_DIAMETER - 1 / (GROOVE_CONFORMITY * BALL_DIAMETER))  # across the groove
    r = 1 / (1 / rx + 1 / ry)

    def curvature_ratio_error(k):  # the ellipse a/b = k of curvatures R_y/R_x (Johnson 3.5)
        m = 1 - k**-2
        return (k**2 * ellipe(m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - ry / rx

    k = brentq(curvature_ratio_error, 1 + 1e-6, 1e3, xtol=1e-12)
    m = 1 - k**-2
    modulus = YOUNGS_MODULUS / (1 - POISSON_RATIO**2)  # E' of two bodies of this steel
    return np.pi * k * modulus * np.sqrt(2 * ellipe(m) * r * delta**3 / (9 * ellipk(m) ** 3))


def paper_force(race: str, width):
    """The force [N] as the paper computes it: the outer raceway convex, kN reported as N."""
    return KN_REPORTED_AS_N * hertz_force(race, deformation(race, width), outer_convex=True)
