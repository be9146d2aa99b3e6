"""The Gluon-6L3 arm as data: the one source of its numbers.

Kinematics are the paper's Table 1 (standard Denavit–Hartenberg). The paper gives no masses or
inertias, so they are derived here from simple shapes of a desktop arm of this size:

* every link ``i`` is an aluminium tube (outer radius ``TUBE_OUTER_RADIUS_M``, wall
  ``TUBE_WALL_M``) running straight from the origin of DH frame ``i-1`` to the origin of frame ``i``;
* the motor (with its gear and bearing housing) of joint ``i+1`` is a solid cylinder centred on the
  origin of frame ``i`` with its axis along ``z_i``, carried by link ``i``; joint 1's motor sits on
  the fixed base and moves with nothing;
* link 6 also carries a tool flange (solid cylinder along ``z_6`` at the frame-6 origin).

Centres of mass and inertia tensors (about the centre of mass) are expressed in DH frame ``i``,
which in standard DH sits at the distal end of link ``i``. Everything is in SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ALUMINIUM_DENSITY_KG_M3 = 2700.0
TUBE_OUTER_RADIUS_M = 0.030
TUBE_WALL_M = 0.003
GRAVITY_M_S2 = (0.0, 0.0, -9.81)
TOOL_CENTRE_M = (0.0, 0.0, 0.03)  # where a payload sits: 30 mm out along the flange axis, frame 6
RATED_PAYLOAD_KG = 0.5  # the paper gives none: a desktop arm of this size, 3.8 kg moving mass


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder: mass [kg], radius [m], length [m] along its own axis."""

    mass: float
    radius: float
    length: float

    def inertia_about_centre(self, axis: np.ndarray) -> np.ndarray:
        """Inertia tensor [kg·m²] about the centre, for the cylinder's axis along unit ``axis``."""
        return _axisymmetric_inertia(
            axial=0.5 * self.mass * self.radius**2,
            transverse=self.mass * (3.0 * self.radius**2 + self.length**2) / 12.0,
            axis=axis,
        )


@dataclass(frozen=True)
class Sensor:
    """An accelerometer on the outer surface of a joint's motor housing.

    ``frame`` is the DH frame the housing is fixed to (joint j's housing rides on link j-1, frame
    j-1), ``position`` [m] the sensor point in that frame, ``axis`` its sensitive unit direction,
    radial to the joint axis ``z_{frame}``.
    """

    frame: int
    position: tuple[float, float, float]
    axis: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class Link:
    """One link and the joint that drives it (standard DH, SI units).

    ``com`` [m] and ``inertia`` [kg·m², about the centre of mass] are in DH frame i. Friction is
    joint-side: viscous ``viscous_friction`` [N·m·s/rad] plus smooth Coulomb
    ``coulomb_friction``·tanh(q̇/``friction_speed``) [N·m]. ``rotor_inertia`` [kg·m²] is the motor
    rotor's, seen at the joint as ``gear_ratio``² times it. Servo gains ``kp`` [N·m/rad] and
    ``kd`` [N·m·s/rad] act joint-side.
    """

    a: float
    alpha: float
    d: float
    offset: float
    q_min: float
    q_max: float
    qd_max: float
    qdd_max: float
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    gear_ratio: float
    rotor_inertia: float
    viscous_friction: float
    coulomb_friction: float
    friction_speed: float
    kp: float
    kd: float


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial arm: its links (base to tool), gravity [m/s²] and one sensor per joint.

    A payload is a point mass at ``tool_centre`` [m] in the last link's frame, up to
    ``rated_payload`` [kg]; the dynamics take its mass as an argument (``payload_kg``).
    """

    name: str
    links: tuple[Link, ...]
    sensors: tuple[Sensor, ...]
    gravity: tuple[float, float, float] = field(default=GRAVITY_M_S2)
    tool_centre: tuple[float, float, float] = field(default=TOOL_CENTRE_M)
    rated_payload: float = RATED_PAYLOAD_KG

    @property
    def n_joints(self) -> int:
        return len(self.links)

    def _column(self, name: str) -> np.ndarray:
        return np.array([getattr(link, name) for link in self.links], dtype=float)

    @property
    def q_min(self) -> np.ndarray:
        return self._column("q_min")

    @property
    def q_max(self) -> np.ndarray:
        return self._column("q_max")

    @property
    def qd_max(self) -> np.ndarray:
        return self._column("qd_max")

    @property
    def qdd_max(self) -> np.ndarray:
        return self._column("qdd_max")

    @property
    def gear_ratio(self) -> np.ndarray:
        return self._column("gear_ratio")

    @property
    def total_mass(self) -> float:
        """Mass of the moving links [kg] (joint 1's motor on the base excluded)."""
        return float(self._column("mass").sum())


def _axisymmetric_inertia(axial: float, transverse: float, axis: np.ndarray) -> np.ndarray:
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return transverse * np.eye(3) + (axial - transverse) * np.outer(u, u)


def _shift(inertia: np.ndarray, mass: float, offset: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about a point ``offset`` away from the centre of mass."""
    r = np.asarray(offset, dtype=float)
    return inertia + mass * (r @ r * np.eye(3) - np.outer(r, r))


def previous_origin(a: float, alpha: float, d: float) -> np.ndarray:
    """Origin of DH frame i-1 expressed in frame i [m]; constant for a revolute joint."""
    return np.array([-a, -d * np.sin(alpha), -d * np.cos(alpha)])


def _link_body(a, alpha, d, carried: Cylinder | None):
    """Mass, centre of mass and inertia about it (frame i) of a tube link plus what it carries."""
    start = previous_origin(a, alpha, d)
    length = float(np.linalg.norm(start))
    inner = TUBE_OUTER_RADIUS_M - TUBE_WALL_M
    tube_mass = ALUMINIUM_DENSITY_KG_M3 * np.pi * (TUBE_OUTER_RADIUS_M**2 - inner**2) * length
    tube_inertia = _axisymmetric_inertia(
        axial=0.5 * tube_mass * (TUBE_OUTER_RADIUS_M**2 + inner**2),
        transverse=tube_mass * (3.0 * (TUBE_OUTER_RADIUS_M**2 + inner**2) + length**2) / 12.0,
        axis=start,
    )
    parts = [(tube_mass, start / 2.0, tube_inertia)]
    if carried is not None:
        parts.append((carried.mass, np.zeros(3), carried.inertia_about_centre(np.array([0, 0, 1.0]))))
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(_shift(i, m, c - com) for m, c, i in parts)
    return mass, com, inertia


_DEG = np.pi / 180.0

# Per joint: DH (paper Table 1) and the drive. Motor j+1 is carried by link j (see module docstring).
_DH = [  # a [m], alpha [rad], d [m], range [deg]
    (0.0, 90 * _DEG, 0.1585, 140),
    (0.173, 0.0, 0.0, 90),
    (0.173, 0.0, 0.0, 140),
    (0.0, 90 * _DEG, 0.0792, 140),
    (0.0, -90 * _DEG, 0.0792, 140),
    (0.0, 0.0, 0.0417, 360),
]
_CARRIED = [  # the motor of the next joint, or the tool flange on link 6
    Cylinder(mass=0.90, radius=0.040, length=0.080),
    Cylinder(mass=0.60, radius=0.035, length=0.070),
    Cylinder(mass=0.40, radius=0.030, length=0.060),
    Cylinder(mass=0.40, radius=0.030, length=0.060),
    Cylinder(mass=0.30, radius=0.025, length=0.050),
    Cylinder(mass=0.20, radius=0.030, length=0.020),
]
_DRIVE = [  # gear ratio, rotor inertia [kg·m²], viscous [N·m·s/rad], Coulomb [N·m], kp, kd
    (100.0, 1.2e-5, 0.60, 0.50, 400.0, 20.0),
    (100.0, 1.2e-5, 0.60, 0.50, 400.0, 20.0),
    (100.0, 8.0e-6, 0.40, 0.30, 250.0, 12.0),
    (80.0, 5.0e-6, 0.20, 0.15, 80.0, 4.0),
    (80.0, 5.0e-6, 0.20, 0.15, 80.0, 4.0),
    (50.0, 4.0e-6, 0.10, 0.05, 20.0, 1.0),
]
# Planning limits, well inside what geared desktop motors reach (≈3000 rpm at the motor).
_QD_MAX = [2.0, 2.0, 2.5, 3.0, 3.0, 4.0]  # [rad/s]
_QDD_MAX = [8.0, 8.0, 10.0, 12.0, 12.0, 16.0]  # [rad/s²]
_FRICTION_SPEED_RAD_S = 0.01
# Sensor on the housing surface, radial distance = motor radius; joint 1's motor sits on the base.
_SENSOR_RADII_M = [0.045, 0.040, 0.035, 0.030, 0.030, 0.025]


def _gluon_6l3() -> Robot:
    links = []
    for (a, alpha, d, rng), carried, drive, qd_max, qdd_max in zip(
        _DH, _CARRIED, _DRIVE, _QD_MAX, _QDD_MAX
    ):
        mass, com, inertia = _link_body(a, alpha, d, carried)
        gear, rotor, viscous, coulomb, kp, kd = drive
        links.append(
            Link(
                a=a, alpha=alpha, d=d, offset=0.0,
                q_min=-rng * _DEG, q_max=rng * _DEG, qd_max=qd_max, qdd_max=qdd_max,
                mass=mass, com=com, inertia=inertia,
                gear_ratio=gear, rotor_inertia=rotor, viscous_friction=viscous,
                coulomb_friction=coulomb, friction_speed=_FRICTION_SPEED_RAD_S, kp=kp, kd=kd,
            )
        )
    sensors = tuple(
        Sensor(frame=j, position=(r, 0.0, 0.0), axis=(1.0, 0.0, 0.0))
        for j, r in enumerate(_SENSOR_RADII_M)
    )
    return Robot(name="Gluon-6L3", links=tuple(links), sensors=sensors)


GLUON_6L3 = _gluon_6l3()
"""The Gluon-6L3 six-axis desktop arm (paper Table 1 kinematics, shape-derived inertias)."""
