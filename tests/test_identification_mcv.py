"""Tests of the MCV (eqs. 1–7, Algorithm 1) and of eq. 8 (sc_drake.identification.mcv)."""

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from sc_drake.identification.mcv import (
    attach_window_values,
    mcv_algorithm1,
    motion_command_variance,
    select_distribution,
    window_covariances,
    window_sums,
    window_variances,
)


@pytest.mark.parametrize("n", [2, 3, 10, 50, 257])
@pytest.mark.parametrize("m", [1, 2, 4])
def test_vectorized_mcv_equals_algorithm1_loop(n, m):
    """The vectorized MCV equals the paper's Algorithm 1 loop to 1e-12 (random data, weights)."""
    rng = np.random.default_rng(100 * n + m)
    o = rng.uniform(-1.0, 1.0, size=(1500, m))
    w = rng.uniform(0.2, 3.0, size=m)
    fast = motion_command_variance(o, n, w)
    slow = mcv_algorithm1(o, n, w)
    np.testing.assert_array_equal(np.isnan(fast), np.isnan(slow))
    assert np.nanmax(np.abs(fast - slow)) <= 1e-12


def test_hand_worked_step():
    """A unit step, n = 2: the only straddling window has variance 1/4; w = 2 scales M by 4."""
    o = np.array([[0.0], [0.0], [1.0], [1.0]])
    # windows start at 0: [0, 0] -> 0; at 1: [0, 1] -> mean 1/2, var 1/4; at 2: [1, 1] -> 0
    expected = np.array([0.0, 0.25, 0.0, np.nan])
    np.testing.assert_array_equal(motion_command_variance(o, 2), expected)
    np.testing.assert_array_equal(motion_command_variance(o, 2, [2.0]), 4.0 * expected)
    np.testing.assert_array_equal(mcv_algorithm1(o, 2), expected)


def test_two_channels_sum_weighted_diagonal():
    """M = w1^2 S11 + w2^2 S22: the off-diagonal covariance does not enter (eqs. 5–6)."""
    o = np.array([[0.0, 0.0], [2.0, 2.0], [0.0, 0.0]])  # fully correlated channels
    # window [0, 2]: var 1 in each channel; window [2, 0]: same.
    np.testing.assert_allclose(motion_command_variance(o, 2, [1.0, 3.0])[:2], [10.0, 10.0])
    cov = window_covariances(o, 2)
    np.testing.assert_allclose(cov[0], [[1.0, 1.0], [1.0, 1.0]])


def test_value_attached_to_window_start_and_nan_tail():
    """M[i] belongs to the window starting at i: a step at s is seen for s-n+1 <= i <= s-1."""
    n, s, num = 7, 40, 100
    o = np.zeros((num, 3))
    o[s:, 1] = 1.0
    mcv = motion_command_variance(o, n)
    positive = np.flatnonzero(mcv > 0)
    np.testing.assert_array_equal(positive, np.arange(s - n + 1, s))
    assert np.all(np.isnan(mcv[num - n + 1 :])) and np.all(np.isfinite(mcv[: num - n + 1]))


_SIZES = [2, 5, 127, 128, 129, 256, 257, 1025, 2049, 3073]
_WINDOWS = [2, 3, 127, 128, 129, 1025]


@pytest.mark.parametrize(("num", "n"), [(num, n) for num in _SIZES for n in _WINDOWS if n <= num])
def test_blocked_running_sums_equal_direct_sums(num, n):
    """Window sums are right at every block-boundary case (windows inside, ending at, crossing)."""
    x = np.random.default_rng(num + 7 * n).normal(size=(2, num))
    ref = sliding_window_view(x, n, axis=1).sum(axis=2)
    got = window_sums(x, n)
    assert got.shape == ref.shape
    assert np.max(np.abs(got - ref)) <= 1e-10


def test_window_covariances_match_numpy():
    """Window covariances equal numpy's population covariance of each window (eqs. 3–4)."""
    rng = np.random.default_rng(7)
    o = rng.normal(size=(300, 3)) + [5.0, -2.0, 0.0]
    n = 20
    cov = window_covariances(o, n)
    ref = np.stack([np.cov(o[i : i + n].T, bias=True) for i in range(o.shape[0] - n + 1)])
    assert np.max(np.abs(cov - ref)) <= 1e-12
    np.testing.assert_allclose(window_variances(o, n), np.diagonal(cov, axis1=1, axis2=2))


def test_precision_holds_on_long_offset_signals():
    """Raw PWM-like commands (offset 1500, 2e5 samples) keep the running sums accurate."""
    rng = np.random.default_rng(11)
    o = 1500.0 + 400.0 * np.cumsum(rng.normal(0, 0.02, size=(200_000, 2)), axis=0).clip(-1, 1)
    n = 50
    ref = sliding_window_view(o, n, axis=0).var(axis=2)
    var = window_variances(o, n)
    scale = float(np.max(ref))
    assert np.max(np.abs(var - ref)) <= 1e-12 * max(scale, 1.0) * 1e3  # 1e-9 of 400^2 range


def test_eq8_selection_equals_brute_force():
    """eq. 8's mask equals a sample-by-sample check of M(t) > gamma max M (NaN never chosen)."""
    rng = np.random.default_rng(5)
    mcv = motion_command_variance(rng.uniform(-1, 1, size=(400, 2)), 9)
    for gamma in (0.0, 0.3, 0.77, 1.0):
        top = max(v for v in mcv if not np.isnan(v))
        brute = np.array([(not np.isnan(v)) and v > gamma * top for v in mcv])
        np.testing.assert_array_equal(select_distribution(mcv, gamma), brute)
    assert not select_distribution(mcv, 1.0).any()  # strict inequality


def test_bad_inputs_raise():
    """Windows < 2 or > N, NaN commands, bad weights, bad gamma and constant MCV raise."""
    o = np.random.default_rng(0).normal(size=(10, 2))
    with pytest.raises(ValueError, match=">= 2"):
        motion_command_variance(o, 1)
    with pytest.raises(ValueError, match="fewer than the window"):
        motion_command_variance(o, 11)
    with pytest.raises(ValueError, match="NaN"):
        motion_command_variance(np.where(o > 1, np.nan, o), 3)
    with pytest.raises(ValueError, match="weights"):
        motion_command_variance(o, 3, [1.0, -1.0])
    with pytest.raises(ValueError, match="2 entries"):
        motion_command_variance(o, 3, [1.0])
    with pytest.raises(ValueError, match="gamma"):
        select_distribution(np.ones(3), 1.5)
    with pytest.raises(ValueError, match="never change"):
        select_distribution(motion_command_variance(np.ones((10, 2)), 3), 0.5)


def _reference_aligned(o: np.ndarray, n: int, w: np.ndarray, align: str) -> np.ndarray:
    """Slow reference: Algorithm 1's loop, one window at a time, then step 4 by hand.

    start: the window starting at s gives its value to sample s (eq. 2).
    center: to its middle sample s + (n - 1) // 2.
    cover: to each of its n samples; a sample keeps the largest value it receives.
    """
    num = o.shape[0]
    out = [None] * num
    for s in range(num - n + 1):
        window = o[s : s + n]
        mu = window.mean(axis=0)
        value = float(sum(w[j] ** 2 * np.mean((window[:, j] - mu[j]) ** 2) for j in range(len(w))))
        if align == "start":
            targets = [s]
        elif align == "center":
            targets = [s + (n - 1) // 2]
        else:
            targets = list(range(s, s + n))
        for i in targets:
            out[i] = value if out[i] is None else max(out[i], value)
    return np.array([np.nan if v is None else v for v in out])


@pytest.mark.parametrize("align", ["start", "center", "cover"])
@pytest.mark.parametrize("n", [2, 3, 4, 9, 50])
def test_aligned_mcv_equals_reference_loop(align, n):
    """Every alignment of the vectorized MCV equals the slow reference (NaN where it has none)."""
    rng = np.random.default_rng(7 * n + len(align))
    o = rng.uniform(-1.0, 1.0, size=(300, 3))
    o[100:140] = 0.2  # a constant stretch: exact zeros
    w = rng.uniform(0.5, 2.0, size=3)
    fast = motion_command_variance(o, n, w, align=align)
    slow = _reference_aligned(o, n, w, align)
    np.testing.assert_array_equal(np.isnan(fast), np.isnan(slow))
    assert np.nanmax(np.abs(fast - slow)) <= 1e-12


@pytest.mark.parametrize("n", [2, 5, 6])
def test_alignment_of_a_step(n):
    """A step at sample s: start marks s-n+1..s-1, center shifts that by (n-1)//2, cover
    marks s-n+1..s+n-2 (every sample of a straddling window)."""
    s, num = 40, 100
    o = np.zeros((num, 2))
    o[s:, 0] = 1.0
    half = (n - 1) // 2
    start = np.flatnonzero(motion_command_variance(o, n, align="start") > 0)
    center = np.flatnonzero(motion_command_variance(o, n, align="center") > 0)
    cover = motion_command_variance(o, n, align="cover")
    np.testing.assert_array_equal(start, np.arange(s - n + 1, s))
    np.testing.assert_array_equal(center, np.arange(s - n + 1 + half, s + half))
    np.testing.assert_array_equal(np.flatnonzero(cover > 0), np.arange(s - n + 1, s + n - 1))
    assert not np.any(np.isnan(cover))
    # the largest value (the window split evenly by the step) reaches every sample it covers
    peak = float(np.nanmax(motion_command_variance(o, n)))
    assert cover[s - 1] == peak and cover[s] == peak


def test_attach_window_values_nan_layout_and_errors():
    """NaN counts per alignment; bad alignments and shapes raise naming the input."""
    v = np.arange(1.0, 8.0)  # N - n + 1 = 7 windows, n = 4 -> N = 10
    start = attach_window_values(v, 4, "start")
    center = attach_window_values(v, 4, "center")
    cover = attach_window_values(v, 4, "cover")
    np.testing.assert_array_equal(np.flatnonzero(np.isnan(start)), [7, 8, 9])
    np.testing.assert_array_equal(np.flatnonzero(np.isnan(center)), [0, 8, 9])
    np.testing.assert_array_equal(cover, [1, 2, 3, 4, 5, 6, 7, 7, 7, 7])
    with pytest.raises(ValueError, match="align"):
        attach_window_values(v, 4, "end")
    with pytest.raises(ValueError, match="align"):
        motion_command_variance(np.eye(5), 2, align="middle")
    with pytest.raises(ValueError, match="values"):
        attach_window_values(np.ones((2, 2)), 4)
    with pytest.raises(ValueError, match="window n"):
        attach_window_values(v, 1)
