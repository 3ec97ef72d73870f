"""Tests of the temporal ordering and transition matrix (sc_drake.identification.ordering)."""

import numpy as np
import pytest

from sc_drake.identification.ordering import (
    temporal_order,
    transition_counts,
    transition_matrix,
    visit_sequence,
)


def test_visit_sequence_merges_runs_and_drops_blips():
    """Runs are merged into visits; a 1-point blip is dropped with min_visit_points = 2."""
    labels = np.array([2, 2, 2, 0, 2, 2, 1, 1, 1, 1, 2, 2])
    idx = np.arange(labels.size) * 10
    visits, first = visit_sequence(labels, idx, min_visit_points=1)
    np.testing.assert_array_equal(visits, [2, 0, 2, 1, 2])
    np.testing.assert_array_equal(first, [0, 30, 40, 60, 100])
    visits2, first2 = visit_sequence(labels, idx, min_visit_points=2)
    np.testing.assert_array_equal(visits2, [2, 1, 2])
    np.testing.assert_array_equal(first2, [0, 60, 100])


def test_order_by_first_visit_and_rotation():
    """Clusters are ordered by first visit; ``first`` rotates the cyclic order."""
    visits = np.array([2, 0, 1, 2, 0, 1])
    labels = np.array([2, 0, 1, 2, 0, 1])
    idx = np.arange(6)
    np.testing.assert_array_equal(temporal_order(visits, labels, idx, 3), [2, 0, 1])
    np.testing.assert_array_equal(temporal_order(visits, labels, idx, 3, first=1), [1, 2, 0])
    # a cluster without visits is placed by its first point, after the visited ones
    np.testing.assert_array_equal(
        temporal_order(np.array([1, 0]), np.array([1, 3, 0]), np.array([0, 1, 2]), 4),
        [1, 0, 3, 2],
    )


def test_transition_counts_and_laplace_smoothing_by_hand():
    """Counts include the wrap-around and T = (n + a) / (row sum + K a) (hand-worked)."""
    visits = np.array([0, 1, 2, 0, 1, 2])
    counts = transition_counts(visits, 3)
    np.testing.assert_array_equal(counts, [[0, 2, 0], [0, 0, 2], [2, 0, 0]])
    t = transition_matrix(counts, smoothing=1.0)
    np.testing.assert_allclose(t[0], [1 / 5, 3 / 5, 1 / 5])
    np.testing.assert_allclose(t.sum(axis=1), 1.0)
    # no self-loop from the wrap-around when the sequence ends where it started
    np.testing.assert_array_equal(transition_counts(np.array([0, 1, 0]), 2), [[0, 1], [1, 0]])


def test_bad_inputs_raise():
    """Non-increasing sample indices, bad smoothing and bad counts raise ValueError."""
    with pytest.raises(ValueError, match="increasing"):
        visit_sequence(np.array([0, 1]), np.array([3, 3]))
    with pytest.raises(ValueError, match="smoothing"):
        transition_matrix(np.zeros((2, 2)), smoothing=0.0)
    with pytest.raises(ValueError, match="square"):
        transition_matrix(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="first"):
        temporal_order(np.array([0]), np.array([0]), np.array([0]), 1, first=3)
