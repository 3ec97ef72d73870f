"""Bucket-pose goals to joint-space targets within the joint limits (pure numpy, no Drake import).

The operator thinks of its goals as bucket poses (where the cutting edge should be, how the
bucket should be tilted) and turns them into joint-space targets with the closed-form inverse
kinematics :func:`sc_drake.machine.kinematics.arm_inverse` (it is not an equation of the paper,
which works in joint space throughout; see its §VI), checked against the joint limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import check_limits
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry, arm_inverse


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
    lower, upper = check_limits("lower/upper", lower, upper)
    q_boom, q_stick, q_bucket, in_annulus = arm_inverse(radius, height, pitch, geometry)
    q = np.array([swing, q_boom, q_stick, q_bucket])
    within = bool(np.all(q >= lower) and np.all(q <= upper))
    return IkResult(q=np.clip(q, lower, upper), reachable=in_annulus and within)
