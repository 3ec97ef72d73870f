"""Tests of sc_drake.operators.ik (planar inverse kinematics)."""

import numpy as np
import pytest

from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.ik import solve_bucket_pose


@pytest.mark.parametrize(
    "swing, radius, height, pitch",
    [
        (0.0, 0.62, -0.05, -1.4),
        (0.0, 0.47, -0.04, -2.3),
        (0.3, 0.55, 0.24, -2.0),
        (np.pi / 2, 0.55, 0.24, -0.7),
        (-0.4, 0.6, 0.12, -1.3),
    ],
)
def test_solution_reproduces_the_goal_through_forward_kinematics(swing, radius, height, pitch):
    """FK of the IK solution puts the cutting edge at the goal with the goal's bucket pitch."""
    res = solve_bucket_pose(swing, radius, height, pitch)
    assert res.reachable
    pts = forward_kinematics(res.q)
    expected = np.array([radius * np.cos(swing), radius * np.sin(swing), height])
    np.testing.assert_allclose(pts.bucket_tip, expected, atol=1e-12)
    assert float(pts.bucket_pitch) == pytest.approx(pitch, abs=1e-12)
    assert res.q[2] > 0  # stick pulled in: the elbow branch of the machine


def test_round_trip_from_random_poses():
    """IK recovers random in-limit poses exactly from their own FK (unique elbow branch)."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = JOINT_LOWER + (JOINT_UPPER - JOINT_LOWER) * rng.random(4)
        q[0] = rng.uniform(-1.5, 1.5)
        pts = forward_kinematics(q)
        r = np.hypot(pts.bucket_tip[0], pts.bucket_tip[1])
        res = solve_bucket_pose(q[0], r, pts.bucket_tip[2], float(pts.bucket_pitch))
        assert res.reachable
        np.testing.assert_allclose(res.q, q, atol=1e-9)


def test_goal_out_of_reach_is_flagged_and_clipped_to_limits():
    """A goal beyond the arm's annulus is flagged unreachable and the pose respects the limits."""
    res = solve_bucket_pose(0.0, 2.0, 0.0, -1.4)
    assert not res.reachable
    assert np.all(res.q >= JOINT_LOWER) and np.all(res.q <= JOINT_UPPER)
    res = solve_bucket_pose(0.0, 0.62, -0.05, 1.5)  # bucket tilt beyond the bucket's range
    assert not res.reachable


def test_bad_input_raises():
    """Non-finite goals and malformed limits raise a ValueError naming the input."""
    with pytest.raises(ValueError, match="height"):
        solve_bucket_pose(0.0, 0.5, np.nan, -1.0)
    with pytest.raises(ValueError, match="lower/upper"):
        solve_bucket_pose(0.0, 0.5, 0.0, -1.0, lower=JOINT_UPPER, upper=JOINT_LOWER)
