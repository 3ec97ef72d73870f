"""Pure-numpy geometry and forward kinematics of the 1/12-scale excavator (no Drake import).

The same numbers generate ``models/excavator.urdf`` (see :mod:`sc_drake.machine.urdf_gen`), and a
system test checks that these functions agree with Drake's MultibodyPlant to 1e-9 m.

Geometry sources (public machine data, scaled by s = 1/12; research notes §1.3):

- Hitachi ZX200 (20 t class) URDF, ``pwri-opera/zx200_ros2``: boom 5.65 m, arm 2.89 m,
  bucket pivot to tip 1.14–1.56 m  →  0.47 m, 0.24 m, 0.12 m at 1/12.
- The MASI RC excavator (a real ~1/12 machine): boom 0.468 m, arm 0.249 m (cross-check).
- Boom foot ≈ 0.1 m above ground; swing bearing on top of a 0.06 m undercarriage.

Frames: world x forward, y left, z up, origin on the ground at the swing axis. Joint
conventions are those of :mod:`sc_drake.machine.conventions`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
        for name in (
            "swing_height",
            "boom_length",
            "stick_length",
            "bucket_length",
            "bucket_width",
        ):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"ExcavatorGeometry.{name} must be > 0, got {getattr(self, name)}")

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
    r0 = np.full(q.shape[:-1], g.boom_foot_x)
    z0 = np.full(q.shape[:-1], g.boom_foot_height)
    r1 = r0 + g.boom_length * np.cos(p_boom)
    z1 = z0 + g.boom_length * np.sin(p_boom)
    r2 = r1 + g.stick_length * np.cos(p_stick)
    z2 = z1 + g.stick_length * np.sin(p_stick)
    r3 = r2 + g.bucket_length * np.cos(p_bucket)
    z3 = z2 + g.bucket_length * np.sin(p_bucket)
    c, s = np.cos(q[..., 0]), np.sin(q[..., 0])

    def world(r: np.ndarray, z: np.ndarray) -> np.ndarray:
        return np.stack([r * c, r * s, z], axis=-1)

    return ArmPoints(world(r0, z0), world(r1, z1), world(r2, z2), world(r3, z3), p_bucket)


def planar_tip(q: np.ndarray, geometry: ExcavatorGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Cutting-edge position in the arm's vertical plane, (r, z), shape (..., 2), m."""
    pts = forward_kinematics(q, geometry)
    tip = pts.bucket_tip
    return np.stack([np.hypot(tip[..., 0], tip[..., 1]), tip[..., 2]], axis=-1)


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
