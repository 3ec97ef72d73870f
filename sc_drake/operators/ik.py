"""Planar inverse kinematics of the arm (pure numpy, no Drake import).

The operator thinks of its goals as bucket poses (where the cutting edge should be, how the
bucket should be tilted) and turns them into joint-space targets with this closed-form solution,
the inverse of :func:`sc_drake.machine.kinematics.forward_kinematics` (it is not an equation of the
paper, which works in joint space throughout; see its §VI).

In the arm's vertical plane (r forward along the swing direction, z up), with the boom foot at
``F = (boom_foot_x, boom_foot_height)``, boom length ``L1``, stick length ``L2`` and bucket length
``L3``, a cutting-edge target ``(r, z)`` with absolute bucket pitch ``phi`` puts the bucket pivot
at ``P = (r - L3 cos phi, z - L3 sin phi)``. With ``d = P - F``:

    cos(q_stick) = (|d|^2 - L1^2 - L2^2) / (2 L1 L2)          (q_stick > 0: stick pulled in)
    q_boom       = atan2(d_z, d_r) + atan2(L2 sin q_stick, L1 + L2 cos q_stick)
    q_bucket     = q_boom - q_stick - phi

(link pitches per :mod:`~sc_drake.machine.conventions`: stick pitch ``q_boom - q_stick``, bucket
pitch ``q_boom - q_stick - q_bucket``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry


@dataclass(frozen=True)
class IkResult:
    """A joint-space solution of a bucket-pose goal.

    Attributes:
        q: joint positions, shape (4,), rad, clipped to the joint limits given to the solver.
        reachable: whether the goal lies inside the arm's annulus and inside the joint limits
            (if False, ``q`` is the nearest pose found: radius clamped to the annulus, joints
            clipped to their limits).
    """

    q: np.ndarray
    reachable: bool


def solve_bucket_pose(
    swing: float,
    radius: float,
    height: float,
    pitch: float,
    geometry: ExcavatorGeometry = DEFAULT_GEOMETRY,
    lower: np.ndarray = JOINT_LOWER,
    upper: np.ndarray = JOINT_UPPER,
) -> IkResult:
    """Joint positions that put the cutting edge at a point with a given bucket pitch.

    Args:
        swing: swing angle, rad (the arm plane's heading; +z rotation from world x).
        radius: horizontal distance of the cutting edge from the swing axis, m.
        height: cutting-edge height above ground (world z), m.
        pitch: absolute bucket-line pitch above horizontal, rad.
        geometry: link lengths.
        lower, upper: joint limits, each shape (4,), rad.

    Returns:
        :class:`IkResult` with ``q`` of shape (4,).

    Raises:
        ValueError: if an argument is not finite or the limits are malformed.
    """
    for name, val in (("swing", swing), ("radius", radius), ("height", height), ("pitch", pitch)):
        if not np.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val}")
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != (4,) or upper.shape != (4,) or not np.all(lower < upper):
        raise ValueError(f"lower/upper must be shape (4,) with lower < upper, got {lower}, {upper}")
    g = geometry
    l1, l2, l3 = g.boom_length, g.stick_length, g.bucket_length
    dr = radius - l3 * np.cos(pitch) - g.boom_foot_x
    dz = height - l3 * np.sin(pitch) - g.boom_foot_height
    c = (dr * dr + dz * dz - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    in_annulus = bool(-1.0 <= c <= 1.0)
    q_stick = float(np.arccos(np.clip(c, -1.0, 1.0)))
    q_boom = float(np.arctan2(dz, dr) + np.arctan2(l2 * np.sin(q_stick), l1 + l2 * np.cos(q_stick)))
    q_bucket = q_boom - q_stick - pitch
    q = np.array([swing, q_boom, q_stick, q_bucket])
    within = bool(np.all(q >= lower) and np.all(q <= upper))
    return IkResult(q=np.clip(q, lower, upper), reachable=in_annulus and within)
