"""Pure-numpy geometry and kinematics (forward, inverse) of the 1/12-scale excavator (no Drake).

The same numbers generate ``models/excavator.urdf`` (see :mod:`sc_drake.machine.urdf_gen`), and a
system test checks that these functions agree with Drake's MultibodyPlant to 1e-9 m.

Geometry sources (public machine data, scaled by s = 1/12):

- Hitachi ZX200 (20 t class) URDF, ``pwri-opera/zx200_ros2``: boom 5.65 m, arm 2.89 m,
  bucket pivot to tip 1.14–1.56 m  →  0.47 m, 0.24 m, 0.12 m at 1/12.
- The MASI RC excavator (a real ~1/12 machine): boom 0.468 m, arm 0.249 m (cross-check).
- Boom foot ≈ 0.1 m above ground; swing bearing on top of a 0.06 m undercarriage.

Frames: world x forward, y left, z up, origin on the ground at the swing axis. Joint
conventions are those of :mod:`sc_drake.machine.conventions`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import require_positive
from sc_drake.machine.conventions import NUM_JOINTS


@dataclass(frozen=True)
class ExcavatorGeometry:
    """Link lengths and offsets of the arm (m).

    Attributes:
        swing_height: height of the swing joint (top of the undercarriage) above ground, m.
        boom_foot_x: forward offset of the boom foot pin from the swing axis, m.
        boom_foot_z: height of the boom foot pin above the swing joint, m.
        boom_length: boom foot pin to stick pivot pin, m (ZX200 5.65 m / 12).
        stick_length: stick pivot pin to bucket pivot pin, m (ZX200 2.89 m / 12).
        bucket_length: bucket pivot pin to cutting edge (tooth tip), m (1.44 m / 12).
        bucket_width: width of the cutting edge, m (ZX200 0.8 m³ bucket ≈ 1.0 m wide / 12).
    """

    swing_height: float = 0.06
    boom_foot_x: float = 0.02
    boom_foot_z: float = 0.04
    boom_length: float = 0.47
    stick_length: float = 0.24
    bucket_length: float = 0.12
    bucket_width: float = 0.08

    def __post_init__(self) -> None:
        require_positive(
            self, "swing_height", "boom_length", "stick_length", "bucket_length", "bucket_width"
        )

    @property
    def boom_foot_height(self) -> float:
        """Height of the boom foot pin above ground, m."""
        return self.swing_height + self.boom_foot_z


DEFAULT_GEOMETRY = ExcavatorGeometry()


@dataclass(frozen=True)
class ArmPoints:
    """Positions of the arm's pins in the world frame, each shape (..., 3), m."""

    boom_foot: np.ndarray
    stick_pivot: np.ndarray
    bucket_pivot: np.ndarray
    bucket_tip: np.ndarray
    #: absolute pitch of the bucket line (pivot → tip) above horizontal, rad, shape (...)
    bucket_pitch: np.ndarray

    def as_polyline(self) -> np.ndarray:
        """The wireframe of the arm as points, shape (..., 4, 3): foot, stick, bucket, tip."""
        return np.stack([self.boom_foot, self.stick_pivot, self.bucket_pivot, self.bucket_tip], -2)


def link_pitches(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Absolute pitch above horizontal of boom, stick and bucket lines, rad.

    Args:
        q: joint positions, shape (..., 4), rad, joint order swing, boom, stick, bucket.
    """
    q = np.asarray(q, dtype=float)
    boom = q[..., 1]
    stick = boom - q[..., 2]
    bucket = stick - q[..., 3]
    return boom, stick, bucket


#: An angle or an array of angles, rad (broadcast elementwise).
Angle = np.ndarray | float


def _planar_chain(
    p_boom: Angle,
    p_stick: Angle,
    p_bucket: Angle,
    g: ExcavatorGeometry,
    cos: Callable,
    sin: Callable,
) -> tuple[tuple[Angle, Angle], tuple[Angle, Angle], tuple[Angle, Angle]]:
    """Stick pivot, bucket pivot and cutting edge ``(r, z)`` in the arm plane, m.

    ``r`` is the distance from the swing axis, ``z`` the height; the chain starts at the boom
    foot ``(boom_foot_x, boom_foot_height)`` and adds each link along its absolute pitch
    (rad). The one chain serves arrays (``np.cos``, ``np.sin``) and plain floats
    (``math.cos``, ``math.sin``).
    """
    r1 = g.boom_foot_x + g.boom_length * cos(p_boom)
    z1 = g.boom_foot_height + g.boom_length * sin(p_boom)
    r2 = r1 + g.stick_length * cos(p_stick)
    z2 = z1 + g.stick_length * sin(p_stick)
    r3 = r2 + g.bucket_length * cos(p_bucket)
    z3 = z2 + g.bucket_length * sin(p_bucket)
    return (r1, z1), (r2, z2), (r3, z3)


def forward_kinematics(q: np.ndarray, geometry: ExcavatorGeometry = DEFAULT_GEOMETRY) -> ArmPoints:
    """Positions of boom foot, stick pivot, bucket pivot and cutting edge centre.

    Args:
        q: joint positions, shape (4,) or (N, 4), rad.
        geometry: link lengths.

    Returns:
        :class:`ArmPoints` with arrays of shape (3,) or (N, 3), m, world frame.
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != NUM_JOINTS:
        raise ValueError(f"q must have {NUM_JOINTS} joint values in its last axis, got {q.shape}")
    g = geometry
    p_boom, p_stick, p_bucket = link_pitches(q)
    foot = (np.full(q.shape[:-1], g.boom_foot_x), np.full(q.shape[:-1], g.boom_foot_height))
    stick, bucket, tip = _planar_chain(p_boom, p_stick, p_bucket, g, np.cos, np.sin)
    c, s = np.cos(q[..., 0]), np.sin(q[..., 0])

    def world(rz: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        r, z = rz
        return np.stack([r * c, r * s, z], axis=-1)

    return ArmPoints(world(foot), world(stick), world(bucket), world(tip), p_bucket)


def cutting_edge(
    q: Sequence[float], geometry: ExcavatorGeometry = DEFAULT_GEOMETRY
) -> tuple[float, float, float, float, float, float]:
    """The cutting edge of one pose in plain floats: the fast path for per-step callers.

    The same chain as :func:`forward_kinematics` (a test checks that both agree), without
    checks or arrays.

    Args:
        q: joint positions, 4 floats (swing, boom, stick, bucket), rad, finite.
        geometry: link lengths.

    Returns:
        ``(x, y, z, cos swing, sin swing, bucket pitch)``: the edge centre in the world frame
        (m), the swing direction (the edge's lateral direction in plan is ``(-sin, cos)``) and
        the absolute pitch of the bucket line (rad).
    """
    swing, boom, stick, bucket = q
    p_stick = boom - stick
    p_bucket = p_stick - bucket
    r, z = _planar_chain(boom, p_stick, p_bucket, geometry, math.cos, math.sin)[2]
    c, s = math.cos(swing), math.sin(swing)
    return r * c, r * s, z, c, s, p_bucket


def arm_inverse(
    radius: float, height: float, pitch: float, geometry: ExcavatorGeometry = DEFAULT_GEOMETRY
) -> tuple[float, float, float, bool]:
    """Boom, stick and bucket angles that put the cutting edge at ``(radius, height)``.

    The closed-form inverse of :func:`forward_kinematics` in the arm's vertical plane (r
    along the swing direction, z up). With the boom foot at ``F = (boom_foot_x,
    boom_foot_height)``, boom length ``L1``, stick length ``L2`` and bucket length ``L3``, an
    edge target ``(r, z)`` with absolute bucket pitch ``phi`` puts the bucket pivot at
    ``P = (r - L3 cos phi, z - L3 sin phi)``. With ``d = P - F``:

        cos(q_stick) = (|d|^2 - L1^2 - L2^2) / (2 L1 L2)          (q_stick > 0: stick in)
        q_boom       = atan2(d_z, d_r) + atan2(L2 sin q_stick, L1 + L2 cos q_stick)
        q_bucket     = q_boom - q_stick - phi

    (link pitches per :mod:`~sc_drake.machine.conventions`). Outside the boom-stick annulus
    (``|cos q_stick| > 1``) the cosine is clamped: the arm points at the target, stretched or
    folded.

    Args:
        radius: horizontal distance of the cutting edge from the swing axis, m.
        height: cutting-edge height above ground (world z), m.
        pitch: absolute bucket-line pitch above horizontal, rad.
        geometry: link lengths.

    Returns:
        ``(q_boom, q_stick, q_bucket, in_reach)``, rad; ``in_reach`` is whether the bucket
        pivot lies inside the annulus (no joint limits are applied).
    """
    g = geometry
    l1, l2, l3 = g.boom_length, g.stick_length, g.bucket_length
    dr = radius - l3 * np.cos(pitch) - g.boom_foot_x
    dz = height - l3 * np.sin(pitch) - g.boom_foot_height
    c = (dr * dr + dz * dz - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    in_reach = bool(-1.0 <= c <= 1.0)
    q_stick = float(np.arccos(np.clip(c, -1.0, 1.0)))
    q_boom = float(np.arctan2(dz, dr) + np.arctan2(l2 * np.sin(q_stick), l1 + l2 * np.cos(q_stick)))
    return q_boom, q_stick, q_boom - q_stick - pitch, in_reach


def bucket_holds_soil(bucket_pitch: np.ndarray | float, dump_angle: float = 0.0) -> np.ndarray:
    """Whether the bucket's cavity faces up enough to hold soil.

    The cavity's opening normal points along pitch ``bucket_pitch - pi/2`` (a backhoe bucket
    curls toward the cab, so a curled bucket opens upward). The bucket holds its content while
    the normal's upward component ``-cos(bucket_pitch)`` exceeds ``sin(dump_angle)``.

    Args:
        bucket_pitch: absolute bucket-line pitch, rad.
        dump_angle: elevation of the opening normal below which content pours out, rad.
    """
    return -np.cos(np.asarray(bucket_pitch, dtype=float)) > np.sin(dump_angle)
