"""Cylinder kinematics of boom, stick and bucket (pure numpy, no Drake import).

Each cylinder joins a pin P on the parent link and a pin Q on the child link; with the joint
at O, ``a = |OP|``, ``b = |OQ|`` and the pin angle ``phi = theta0 + gain * theta`` between OP and
OQ, the law of cosines on triangle OPQ gives the cylinder (pin-to-pin) length

    L(theta)^2 = a^2 + b^2 - 2 a b cos(phi),
    theta(L)   = (acos((a^2 + b^2 - L^2) / (2 a b)) - theta0) / gain,
    dL/dtheta  = gain * a * b * sin(phi) / L        (the moment arm r, m/rad).

Boom and stick use the pin triangle directly (gain = 1). The bucket is driven through a
four-bar linkage (H-link and side link) on a real machine; here it is a **documented triangle
approximation**: an equivalent rocker triangle whose angle moves ``gain = 0.6`` times the
bucket angle, which reproduces the linkage's amplification (the bucket turns ≈ 1.7× the rocker)
and its bell-shaped moment arm over the stroke, without the closed-chain solve.

Stroke limits ``[L_min, L_max]`` define the joint limits (:attr:`TriangleCylinder.joint_limits`):
the URDF is generated from them.

Pin geometry: chosen at 1/12 scale so that the retracted length is ≈ 1.5–1.7× the stroke and
the pin angle stays within ≈ [0.5, 2.6] rad (moment arm never below ≈ 1/3 of its peak), the
ranges of the ZX200's joints (boom −20°…55° about its own zero, arm 45°…145°, bucket
−70°…80°; pwri-opera/zx200_ros2) and typical full-size strokes scaled by 1/12 (boom cylinder
stroke ≈ 1.3 m → 0.106 m; arm ≈ 1.2 m → 0.102 m; bucket ≈ 0.7 m → 0.057 m).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import require_positive

#: A float or an array of floats (broadcast elementwise).
Value = np.ndarray | float


def pin_triangle(
    phi: Value,
    a2b2: Value,
    ab2: Value,
    gain: Value,
    cos: Callable = np.cos,
    sin: Callable = np.sin,
    sqrt: Callable = np.sqrt,
) -> tuple[Value, Value]:
    """Cylinder length ``L`` (m) and moment arm ``dL/dtheta`` (m/rad) of a pin triangle.

    ``L = sqrt(a² + b² - 2ab cos phi)`` and ``dL/dtheta = gain · ab · sin(phi) / L`` (module
    docstring), from the triangle constants ``a2b2 = a² + b²`` and ``ab2 = 2ab``
    (:attr:`TriangleCylinder.triangle_constants`). The one formula serves arrays (the default
    numpy functions, any broadcastable shapes) and plain floats (pass ``math.cos``,
    ``math.sin``, ``math.sqrt``: cheaper per call for a handful of values).

    Args:
        phi: pin angle(s), rad.
        a2b2, ab2: triangle constants, m².
        gain: d(phi)/d(theta) of each triangle.
        cos, sin, sqrt: the elementary functions to evaluate with.

    Returns:
        ``(L, dL/dtheta)``, each the broadcast shape of the inputs (floats for floats).
    """
    length = sqrt(a2b2 - ab2 * cos(phi))
    return length, gain * 0.5 * ab2 * sin(phi) / length


@dataclass(frozen=True)
class TriangleCylinder:
    """A cylinder on a pin triangle.

    Attributes:
        a: joint-to-base-pin distance |OP|, m.
        b: joint-to-rod-pin distance |OQ|, m.
        theta0: pin angle at joint angle zero, rad.
        gain: d(phi)/d(theta), dimensionless (1 for a direct triangle; <1 for a linkage).
        length_min: fully retracted pin-to-pin length, m.
        length_max: fully extended pin-to-pin length, m.
        piston_diameter: bore, m (sets the piston area A = pi d^2 / 4).
    """

    a: float
    b: float
    theta0: float
    gain: float
    length_min: float
    length_max: float
    piston_diameter: float

    def __post_init__(self) -> None:
        require_positive(self, "a", "b", "piston_diameter")
        if self.gain == 0:
            raise ValueError("gain must be non-zero")
        lo, hi = abs(self.a - self.b), self.a + self.b
        if not (lo < self.length_min < self.length_max < hi):
            raise ValueError(
                f"stroke [{self.length_min}, {self.length_max}] m must lie strictly inside the "
                f"triangle's range ({lo}, {hi}) m"
            )

    @property
    def piston_area(self) -> float:
        """Piston (cap-side) area, m²."""
        return float(np.pi * self.piston_diameter**2 / 4.0)

    @property
    def stroke(self) -> float:
        """Usable stroke, m."""
        return self.length_max - self.length_min

    @property
    def triangle_constants(self) -> tuple[float, float]:
        """``(a² + b², 2ab)``, m², the constants of :func:`pin_triangle`."""
        return self.a**2 + self.b**2, 2.0 * self.a * self.b

    @property
    def joint_limits(self) -> tuple[float, float]:
        """Joint angle range (rad) set by the stroke limits, (lower, upper)."""
        t0 = float(self.angle(self.length_min))
        t1 = float(self.angle(self.length_max))
        return (min(t0, t1), max(t0, t1))

    def length(self, theta: np.ndarray | float) -> np.ndarray:
        """Cylinder length L(theta), m; theta in rad, any shape."""
        return self._evaluate(theta)[0]

    def angle(self, length: np.ndarray | float) -> np.ndarray:
        """Joint angle theta(L), rad, the inverse of :meth:`length` on the stroke branch.

        Raises:
            ValueError: if a length is outside the triangle's geometric range |a-b|..a+b.
        """
        length = np.asarray(length, dtype=float)
        a2b2, ab2 = self.triangle_constants
        c = (a2b2 - length**2) / ab2
        if np.any(np.abs(c) > 1.0 + 1e-12) or np.any(~np.isfinite(c)):
            raise ValueError(
                f"cylinder length outside the geometric range [{abs(self.a - self.b)}, "
                f"{self.a + self.b}] m"
            )
        return (np.arccos(np.clip(c, -1.0, 1.0)) - self.theta0) / self.gain

    def moment_arm(self, theta: np.ndarray | float) -> np.ndarray:
        """dL/dtheta at theta, m/rad (the cylinder's moment arm about the joint); any shape."""
        return self._evaluate(theta)[1]

    def _evaluate(self, theta: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """:func:`pin_triangle` at joint angle(s) ``theta`` (rad): (length, moment arm)."""
        phi = self.theta0 + self.gain * np.asarray(theta, dtype=float)
        a2b2, ab2 = self.triangle_constants
        return pin_triangle(phi, a2b2, ab2, self.gain)


#: Boom cylinder: base pin 0.07 m below-behind the boom foot, rod pin 0.20 m up the boom.
BOOM_CYLINDER = TriangleCylinder(
    a=0.07,
    b=0.20,
    theta0=1.40,
    gain=1.0,
    length_min=0.1504,
    length_max=0.2560,
    piston_diameter=0.018,  # 2 × 150 mm boom cylinders ≈ one 212 mm bore / 12
)
#: Stick (arm) cylinder on top of the boom; extends to pull the stick in.
STICK_CYLINDER = TriangleCylinder(
    a=0.16,
    b=0.06,
    theta0=0.07,
    gain=1.0,
    length_min=0.1120,
    length_max=0.2141,
    piston_diameter=0.014,  # 170 mm arm cylinder / 12
)
#: Bucket cylinder, triangle approximation of the four-bar (gain 0.6).
BUCKET_CYLINDER = TriangleCylinder(
    a=0.13,
    b=0.04,
    theta0=1.23,
    gain=0.6,
    length_min=0.1044,
    length_max=0.1611,
    piston_diameter=0.012,  # 145 mm bucket cylinder / 12
)

#: Cylinders in joint order (the swing has a hydraulic motor, no cylinder).
CYLINDERS: tuple[TriangleCylinder | None, ...] = (
    None,
    BOOM_CYLINDER,
    STICK_CYLINDER,
    BUCKET_CYLINDER,
)

#: Swing range, rad: a software limit (hose routing on the scale machine), not a stroke.
SWING_LIMITS: tuple[float, float] = (-2.6, 2.6)


def joint_limits() -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint limits in joint order, rad, each shape (4,)."""
    lims = [SWING_LIMITS] + [c.joint_limits for c in CYLINDERS[1:]]
    return np.array([lo for lo, _ in lims]), np.array([hi for _, hi in lims])


JOINT_LOWER, JOINT_UPPER = joint_limits()
#: Joint ranges, rad, shape (4,), used to normalise joint-space distances (eq. 14).
JOINT_RANGE = JOINT_UPPER - JOINT_LOWER


#: Pitch (relative to the parent link's line) of the base pin P seen from the joint, rad.
#: The rod pin Q lies at ``psi_p - theta0`` relative to the child link's line (boom, stick),
#: or, for the bucket's equivalent rocker, at ``psi_p - phi`` relative to the stick's line.
_BASE_PIN_PITCH = (-BOOM_CYLINDER.theta0, np.pi - 0.30, np.pi - 0.25)


def cylinder_pins(q: np.ndarray, geometry=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """World positions of each cylinder's base pin P and rod pin Q, m.

    Boom: P on the upper structure below the boom foot, Q on the boom line. Stick: P on the
    boom behind the stick pivot, Q on the stick's rear extension. Bucket: P on the stick, Q at
    the end of the equivalent rocker of the triangle approximation (the linkage's H-link
    joint). By construction ``|PQ|`` equals :meth:`TriangleCylinder.length` (tested).

    Args:
        q: joint positions, shape (4,), rad.
        geometry: :class:`sc_drake.machine.kinematics.ExcavatorGeometry` (default geometry if None).

    Returns:
        ``[(P, Q)]`` for boom, stick, bucket; each point shape (3,).
    """
    from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, forward_kinematics, link_pitches

    g = geometry or DEFAULT_GEOMETRY
    q = np.asarray(q, dtype=float)
    pts = forward_kinematics(q, g)
    p_boom, p_stick, _ = link_pitches(q)
    c, s = np.cos(q[0]), np.sin(q[0])

    def at(origin: np.ndarray, dist: float, pitch: float) -> np.ndarray:
        dr, dz = dist * np.cos(pitch), dist * np.sin(pitch)
        return origin + np.array([dr * c, dr * s, dz])

    out = []
    cb, cs, ck = BOOM_CYLINDER, STICK_CYLINDER, BUCKET_CYLINDER
    psi = _BASE_PIN_PITCH
    # boom: P at pitch psi (fixed, the upper structure does not pitch), Q on the boom line;
    # the angle between them is q_boom - psi = q_boom + theta0 (theta0 = -psi)
    out.append((at(pts.boom_foot, cb.a, psi[0]), at(pts.boom_foot, cb.b, p_boom)))
    out.append(
        (
            at(pts.stick_pivot, cs.a, p_boom + psi[1]),
            at(pts.stick_pivot, cs.b, p_stick + psi[1] - cs.theta0),
        )
    )
    phi = ck.theta0 + ck.gain * q[3]
    out.append(
        (
            at(pts.bucket_pivot, ck.a, p_stick + psi[2]),
            at(pts.bucket_pivot, ck.b, p_stick + psi[2] - phi),
        )
    )
    return out
