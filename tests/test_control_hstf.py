"""Tests of sc_drake.control.hstf: HSTF (eqs. 14–15) and the AEHR box (eq. 17)."""

import numpy as np
import pytest

from sc_drake.control.hstf import aehr_box, hstf, in_box, normalized_distance
from sc_drake.control.params import AdjustParams, HstfParams, JointSpace
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_RANGE, JOINT_UPPER

FIG7 = HstfParams(mu=0.2, kappa=20.0, xi=0.95)


@pytest.mark.parametrize(
    ("d", "expected"),
    [
        # d = 0.1: ξd = 0.095, κ(ξd − μ) = −2.1, tanh = −0.97045194,
        # (1 + tanh)/2 = 0.01477403, × (μ − ξd) = 0.105 → 0.00155127; δ = 0.095 + 0.00155127.
        (0.1, 0.09655127),
        # d = 0.3: ξd = 0.285, κ(ξd − μ) = 1.7, tanh = 0.93540907,
        # (1 + tanh)/2 = 0.96770454, × (μ − ξd) = −0.085 → −0.08225489; δ = 0.285 − 0.08225489.
        (0.3, 0.20274511),
        # d = μ/ξ: ξd = μ, tanh(0) = 0, δ = μ + 0.5·0 = 0.2 exactly.
        (0.2 / 0.95, 0.2),
        # d = 0: (1 + tanh(−4))/2 · μ = (1 − 0.99932930)/2 · 0.2 = 6.707e−5.
        (0.0, 6.707e-5),
    ],
)
def test_hstf_hand_values(d, expected):
    """Eq. 15 with μ=0.2, κ=20, ξ=0.95 matches values worked out by hand."""
    assert float(hstf(d, FIG7)) == pytest.approx(expected, abs=1e-7)


def test_hstf_small_distance_is_xi_d():
    """For close subgoals δ ≈ ξ d (Fig. 7, left branch)."""
    d = np.array([0.005, 0.01, 0.02, 0.04])
    np.testing.assert_allclose(hstf(d, FIG7), 0.95 * d, atol=3e-4)


def test_hstf_large_distance_tends_to_mu():
    """For far-apart subgoals δ → μ (Fig. 7, right branch)."""
    d = np.array([0.5, 0.7, 1.0])
    np.testing.assert_allclose(hstf(d, FIG7), 0.2, atol=5e-6)


def test_hstf_positive_and_bounded():
    """δ is positive, rises on the close branch and overshoots μ by less than 0.01 (the bump)."""
    d = np.linspace(0.0, 1.0, 2001)
    delta = hstf(d, FIG7)
    assert np.all(delta > 0)
    assert np.all(np.diff(delta[d <= 0.2]) > 0)
    assert 0.2 < delta.max() < 0.2 + 0.01


def test_hstf_rejects_negative_or_nan():
    """A negative or NaN distance raises a clear error."""
    with pytest.raises(ValueError, match="normalised distance"):
        hstf(-0.1)
    with pytest.raises(ValueError, match="normalised distance"):
        hstf(np.array([0.1, np.nan]))


def test_normalized_distance_eq14():
    """Eq. 14: per-joint |λ_i − λ_j| over the joint range."""
    a = np.array([0.0, 0.1, 1.0, 0.2])
    b = np.array([0.52, -0.1, 1.5, 0.2])
    np.testing.assert_allclose(normalized_distance(a, b), np.abs(b - a) / JOINT_RANGE)


def test_aehr_box_full_edge_centred_on_target():
    """The box is centred on G with full edge δ_r·range_r (δ from eq. 15, above the floor)."""
    prm = AdjustParams(hstf=FIG7, edge_floor=0.0)
    target = np.array([0.0, 0.1, 1.5, 0.5])
    last = target - 0.1 * JOINT_RANGE  # d_r = 0.1 on every joint
    lo, hi = aehr_box(target, last, prm)
    np.testing.assert_allclose(hi - lo, 0.09655127 * JOINT_RANGE, rtol=1e-6)
    np.testing.assert_allclose(0.5 * (hi + lo), target, atol=1e-12)
    assert not in_box(last, lo, hi)


def test_aehr_box_edge_floor():
    """A joint on which L and G coincide gets the floor edge, not a degenerate one."""
    prm = AdjustParams(hstf=FIG7, edge_floor=0.06)
    target = np.array([0.0, 0.1, 1.5, 0.5])
    last = target.copy()
    last[2] -= 0.5 * JOINT_RANGE[2]  # far along the stick only
    lo, hi = aehr_box(target, last, prm)
    edges = (hi - lo) / JOINT_RANGE
    np.testing.assert_allclose(edges[[0, 1, 3]], 0.06, rtol=1e-9)
    assert edges[2] == pytest.approx(0.2, abs=1e-5)


def test_aehr_box_clipped_to_joint_space():
    """Ω ∩ Δ: a box around a target at a joint limit is clipped to that limit."""
    prm = AdjustParams(hstf=FIG7)
    target = np.array([0.0, JOINT_UPPER[1], 1.5, JOINT_LOWER[3]])
    last = target - np.array([0.5, 0.5, 0.5, -0.5]) * JOINT_RANGE
    lo, hi = aehr_box(target, last, prm)
    assert hi[1] == JOINT_UPPER[1]
    assert lo[3] == JOINT_LOWER[3]
    assert lo[1] == pytest.approx(JOINT_UPPER[1] - 0.1 * JOINT_RANGE[1], abs=1e-5)


def test_aehr_box_custom_joint_space():
    """The box uses the configured joint space's ranges."""
    js = JointSpace(lower=(-1.0, -1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0, 1.0))
    prm = AdjustParams(hstf=FIG7, edge_floor=0.0, joints=js)
    lo, hi = aehr_box(np.zeros(4), np.full(4, -1.0), prm)  # d = 0.5 → δ ≈ 0.2, edge 0.4 rad
    np.testing.assert_allclose(hi - lo, 0.4, atol=1e-5)


def test_in_box_closed():
    """in_box is inclusive at the faces."""
    lo, hi = np.zeros(4), np.ones(4)
    assert in_box(np.ones(4), lo, hi)
    assert not in_box(np.array([0.5, 0.5, 1.0 + 1e-9, 0.5]), lo, hi)
