"""Tests of sc_drake.control.params: parameter validation and compatibility."""

import pytest

from sc_drake.control.params import (
    DEFAULT_V_MAX,
    AdjustParams,
    HstfParams,
    IntentParams,
    JointSpace,
    check_compatible,
)
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER


def test_defaults():
    """Defaults: nominal v_max, the project's joint limits, the paper's Fig. 7 HSTF values."""
    assert IntentParams().v_max == DEFAULT_V_MAX == (1.0, 0.45, 1.0, 1.0)
    assert JointSpace().lower == tuple(JOINT_LOWER) and JointSpace().upper == tuple(JOINT_UPPER)
    h = HstfParams()
    assert (h.mu, h.kappa, h.xi) == (0.2, 20.0, 0.95)
    assert AdjustParams().swai_mode == "faithful"
    check_compatible(IntentParams(), AdjustParams())


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: JointSpace(lower=(0, 0, 0), upper=(1, 1, 1)), "shape"),
        (lambda: JointSpace(lower=(0, 0, 0, 0), upper=(1, 1, 0, 1)), "exceed"),
        (lambda: JointSpace(lower=(0, 0, float("nan"), 0), upper=(1, 1, 1, 1)), "finite"),
        (lambda: IntentParams(v_max=(1, 0, 1, 1)), "v_max"),
        (lambda: IntentParams(direction_kappa=-1), "direction_kappa"),
        (lambda: IntentParams(smoothing_time=float("nan")), "smoothing_time"),
        (lambda: IntentParams(prior_floor=1.0), "prior_floor"),
        (lambda: IntentParams(proximity_sigma=0.0), "proximity_sigma"),
        (lambda: HstfParams(mu=1.0), "mu"),
        (lambda: HstfParams(kappa=0.0), "kappa"),
        (lambda: HstfParams(xi=1.0), "xi"),
        (lambda: AdjustParams(beta=-0.1), "beta"),
        (lambda: AdjustParams(edge_floor=1.5), "edge_floor"),
        (lambda: AdjustParams(reach_tolerance=-1), "reach_tolerance"),
        (lambda: AdjustParams(swai_mode="other"), "swai_mode"),
        (lambda: AdjustParams(v_max=(1, 1, 1)), "v_max"),
    ],
)
def test_invalid_params(factory, match):
    """Invalid parameters raise a ValueError naming the field."""
    with pytest.raises(ValueError, match=match):
        factory()


def test_check_compatible_rejects_large_reach():
    """Reach radii not below the smallest AEHR half-edge are rejected."""
    with pytest.raises(ValueError, match="half-width 0.03"):
        check_compatible(IntentParams(reach_radius=0.05), AdjustParams(edge_floor=0.06))
    # under the half-edge reading the same floor is a half-width of 0.06: compatible
    check_compatible(
        IntentParams(reach_radius=0.05), AdjustParams(edge_floor=0.06, edge_reading="half")
    )
    with pytest.raises(ValueError, match="half-width 0.04"):
        check_compatible(
            IntentParams(reach_radius=0.05), AdjustParams(edge_floor=0.04, edge_reading="half")
        )
    with pytest.raises(ValueError, match="joints"):
        check_compatible(
            IntentParams(),
            AdjustParams(joints=JointSpace(lower=(-1, -1, -1, -1), upper=(1, 1, 1, 1))),
        )
