"""Tests of the primitive-based threshold baseline (sc_drake.identification.threshold)."""

import numpy as np
import pytest

from sc_drake.identification.threshold import (
    ThresholdParams,
    estimate_neutral,
    primitive_changes,
    primitives,
    threshold_distribution,
)


def test_primitives_by_hand_around_a_pwm_neutral():
    """Range [1000, 2000], neutral 1500, dead band 0.1 eq.-9 units = +-50 raw (hand-worked)."""
    u = np.array([[1500.0], [1549.0], [1551.0], [1449.0], [1000.0], [2000.0]])
    p = primitives(u, neutral=[1500.0], threshold=0.1)
    np.testing.assert_array_equal(p[:, 0], [0, 0, 1, -1, -1, 1])


def test_changes_are_tuple_changes():
    """A sample is a change iff its primitive tuple differs from the previous one."""
    p = np.array([[0, 0], [0, 0], [1, 0], [1, 0], [1, -1], [0, 0], [0, 0]])
    brute = [False] + [not np.array_equal(p[i], p[i - 1]) for i in range(1, len(p))]
    np.testing.assert_array_equal(primitive_changes(p), brute)


def test_neutral_estimate_is_the_rest_value_not_the_median():
    """The modal estimate finds the rest value of a channel pushed mostly one way."""
    rng = np.random.default_rng(0)
    rest = np.full(400, 1500.0) + rng.normal(0, 2.0, 400)
    pushed = rng.uniform(1700.0, 2000.0, 600)
    u = np.concatenate([rest, pushed, [1000.0]])[:, None]
    est = estimate_neutral(u, bins=101)
    assert abs(est[0] - 1500.0) <= 10.0  # one bin is 1000 / 101 ≈ 9.9 wide
    assert np.median(u) > 1700.0  # the median would be far off


def test_distribution_uses_given_or_estimated_neutral():
    """threshold_distribution marks the changes, with the given neutral or its estimate."""
    u = np.zeros((20, 1))
    u[5:10, 0] = 1.0
    u[15, 0] = -1.0
    mask, neutral = threshold_distribution(u, ThresholdParams(threshold=0.2))
    assert neutral[0] == pytest.approx(0.0, abs=0.02)
    np.testing.assert_array_equal(np.flatnonzero(mask), [5, 10, 15, 16])
    mask2, neutral2 = threshold_distribution(u, ThresholdParams(threshold=0.2, neutral=(0.0,)))
    np.testing.assert_array_equal(mask2, mask)
    assert neutral2.tolist() == [0.0]


def test_bad_parameters_raise():
    """Non-positive thresholds, a wrong-length neutral and too few bins raise ValueError."""
    with pytest.raises(ValueError, match="threshold"):
        ThresholdParams(threshold=0.0)
    with pytest.raises(ValueError, match="neutral_bins"):
        ThresholdParams(neutral_bins=2)
    with pytest.raises(ValueError, match="neutral"):
        threshold_distribution(np.eye(3), ThresholdParams(neutral=(0.0,)))
