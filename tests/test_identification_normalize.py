"""Tests of eq. 9 normalization (sc_drake.identification.normalize)."""

import numpy as np
import pytest

from sc_drake.identification.normalize import (
    channel_range,
    check_range,
    denormalize,
    half_span,
    normalize,
)


def test_min_and_max_map_to_minus_and_plus_one():
    """eq. 9 maps each channel's minimum to -1 and maximum to +1 (hand-worked values)."""
    y = np.array([[1500.0, -2.0], [1000.0, 0.0], [2000.0, 2.0], [1250.0, 1.0]])
    rng = channel_range(y)
    np.testing.assert_array_equal(rng, [[1000.0, -2.0], [2000.0, 2.0]])
    z = normalize(y, rng)
    # 2 (1500 - 1000) / 1000 - 1 = 0; 2 (1250 - 1000) / 1000 - 1 = -0.5; 2 (1 + 2) / 4 - 1 = 0.5
    np.testing.assert_allclose(z, [[0.0, -1.0], [-1.0, 0.0], [1.0, 1.0], [-0.5, 0.5]], atol=0)
    np.testing.assert_array_equal(z.min(axis=0), [-1.0, -1.0])
    np.testing.assert_array_equal(z.max(axis=0), [1.0, 1.0])


def test_denormalize_inverts_normalize():
    """denormalize(normalize(y)) returns y for random data and a given range."""
    rng_gen = np.random.default_rng(3)
    y = rng_gen.normal(size=(50, 3)) * [1.0, 100.0, 0.01] + [0.0, 1500.0, -5.0]
    given = np.array([[-5.0, 1000.0, -6.0], [5.0, 2000.0, -4.0]])
    np.testing.assert_allclose(denormalize(normalize(y, given), given), y, rtol=1e-13)
    np.testing.assert_allclose(half_span(given), [5.0, 500.0, 1.0])


def test_given_range_maps_its_limits_to_unit_bounds():
    """With a given range, its own limits map to -1 and +1 and outside values outside."""
    given = np.array([[0.0], [10.0]])
    z = normalize(np.array([[0.0], [10.0], [15.0]]), given)
    np.testing.assert_array_equal(z[:, 0], [-1.0, 1.0, 2.0])


def test_constant_channel_is_rejected_by_name():
    """A constant channel raises a ValueError naming it (eq. 9 divides by its range)."""
    y = np.array([[1.0, 3.0], [2.0, 3.0]])
    with pytest.raises(ValueError, match="'boom'.*constant"):
        channel_range(y, "state", ["swing", "boom"])


def test_nan_and_bad_shapes_are_rejected():
    """NaN data, empty data and a range of the wrong shape raise ValueError."""
    with pytest.raises(ValueError, match="NaN"):
        channel_range(np.array([[1.0], [np.nan]]))
    with pytest.raises(ValueError, match="shape"):
        channel_range(np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"\(2, 2\)"):
        check_range(np.zeros((3, 2)), 2)
    with pytest.raises(ValueError, match="degenerate"):
        normalize(np.zeros((2, 1)), np.array([[1.0], [1.0]]))
