"""Cylinder kinematics: law of cosines on the pin triangle, inverse, moment arm."""

import numpy as np
import pytest

from sc_drake.machine.cylinders import (
    BOOM_CYLINDER,
    BUCKET_CYLINDER,
    CYLINDERS,
    JOINT_LOWER,
    JOINT_UPPER,
    STICK_CYLINDER,
    TriangleCylinder,
)

ALL = [BOOM_CYLINDER, STICK_CYLINDER, BUCKET_CYLINDER]


@pytest.mark.parametrize("cyl", ALL, ids=["boom", "stick", "bucket"])
def test_length_angle_round_trip(cyl):
    """Length → angle → length and angle → length → angle agree within 1e-9."""
    lo, hi = cyl.joint_limits
    theta = np.linspace(lo, hi, 201)
    assert np.max(np.abs(cyl.angle(cyl.length(theta)) - theta)) < 1e-9
    lengths = np.linspace(cyl.length_min, cyl.length_max, 201)
    assert np.max(np.abs(cyl.length(cyl.angle(lengths)) - lengths)) < 1e-9


@pytest.mark.parametrize("cyl", ALL, ids=["boom", "stick", "bucket"])
def test_moment_arm_is_derivative(cyl):
    """The analytic moment arm equals a central finite difference of L(theta) within 1e-6."""
    lo, hi = cyl.joint_limits
    theta = np.linspace(lo + 1e-3, hi - 1e-3, 101)
    h = 1e-6
    fd = (cyl.length(theta + h) - cyl.length(theta - h)) / (2 * h)
    assert np.max(np.abs(cyl.moment_arm(theta) - fd)) < 1e-6
    assert np.all(cyl.moment_arm(theta) > 0), "cylinder extends as the joint angle grows"


def test_law_of_cosines_by_hand():
    """A 3-4-5 right triangle: phi = pi/2 gives L = 5 and moment arm a·b/L = 2.4."""
    cyl = TriangleCylinder(
        a=3.0,
        b=4.0,
        theta0=np.pi / 2,
        gain=1.0,
        length_min=2.0,
        length_max=6.0,
        piston_diameter=0.1,
    )
    assert cyl.length(0.0) == pytest.approx(5.0, abs=1e-12)
    assert cyl.moment_arm(0.0) == pytest.approx(12.0 / 5.0, abs=1e-12)


def test_stroke_limits_define_joint_limits():
    """Joint limits are the angles at the stroke ends."""
    for k, cyl in enumerate(CYLINDERS):
        if cyl is None:
            continue
        assert cyl.length(JOINT_LOWER[k]) == pytest.approx(cyl.length_min, abs=1e-12)
        assert cyl.length(JOINT_UPPER[k]) == pytest.approx(cyl.length_max, abs=1e-12)


def test_bad_geometry_rejected():
    """A stroke outside the triangle's range is a clear error."""
    with pytest.raises(ValueError, match="stroke"):
        TriangleCylinder(
            a=1, b=1, theta0=0, gain=1, length_min=0.5, length_max=2.5, piston_diameter=0.1
        )
    with pytest.raises(ValueError, match="geometric range"):
        BOOM_CYLINDER.angle(10.0)


def test_pin_positions_match_lengths():
    """The drawn pins are |PQ| = L(theta) apart at random poses."""
    from sc_drake.machine.cylinders import cylinder_pins

    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(JOINT_LOWER, JOINT_UPPER)
        for k, (p, qq) in enumerate(cylinder_pins(q), start=1):
            assert np.linalg.norm(qq - p) == pytest.approx(
                float(CYLINDERS[k].length(q[k])), abs=1e-12
            )
