"""Tests of sc_drake.control.subgoals: the validated, immutable SubgoalSet."""

import copy
from types import SimpleNamespace

import numpy as np
import pytest

from sc_drake.control.subgoals import SubgoalSet

G = np.array([[0.0, 0.1, 1.2, 0.3], [0.2, -0.2, 1.8, 0.9]])
T = np.array([[0.1, 0.9], [0.8, 0.2]])


def test_valid_set():
    """A valid set keeps its arrays (read-only copies) and K."""
    sg = SubgoalSet(G, T)
    assert sg.num_subgoals == 2
    np.testing.assert_array_equal(sg.subgoals, G)
    with pytest.raises(ValueError):
        sg.subgoals[0, 0] = 1.0
    assert sg.covariances is None


@pytest.mark.parametrize(
    ("g", "t", "match"),
    [
        (np.zeros((0, 4)), np.zeros((0, 0)), "empty"),
        (np.zeros((2, 3)), T, r"shape \(K, 4\)"),
        (np.zeros(4), T, r"shape \(K, 4\)"),
        (np.array([[np.nan, 0, 0, 0], [0, 0, 0, 0]]), T, "finite"),
        (G, np.eye(3), r"shape \(2, 2\)"),
        (G, np.array([[0.5, 0.4], [0.5, 0.5]]), "row-stochastic"),
        (G, np.array([[1.5, -0.5], [0.5, 0.5]]), "non-negative"),
    ],
)
def test_invalid_sets(g, t, match):
    """Empty sets, wrong dimensions, NaN and non-stochastic transitions raise clear errors."""
    with pytest.raises(ValueError, match=match):
        SubgoalSet(g, t)


def test_covariances_validated():
    """Covariances must be (K, 4, 4), finite and symmetric."""
    cov = np.stack([np.eye(4) * 0.01] * 2)
    assert SubgoalSet(G, T, cov).covariances.shape == (2, 4, 4)
    with pytest.raises(ValueError, match="covariances"):
        SubgoalSet(G, T, np.eye(4))
    bad = cov.copy()
    bad[0, 0, 1] = 0.5
    with pytest.raises(ValueError, match="symmetric"):
        SubgoalSet(G, T, bad)


def test_from_any():
    """from_any accepts a SubgoalSet, a model-like object and arrays (needing a transition)."""
    sg = SubgoalSet(G, T)
    assert SubgoalSet.from_any(sg) is sg
    model = SimpleNamespace(subgoals=G, transition=T, covariances=None)
    np.testing.assert_array_equal(SubgoalSet.from_any(model).transition, T)
    np.testing.assert_array_equal(SubgoalSet.from_any(G, T).subgoals, G)
    with pytest.raises(ValueError, match="transition is required"):
        SubgoalSet.from_any(G)


def test_moved_changes_only_one_subgoal():
    """moved() returns a new set with one subgoal changed; the original is untouched."""
    sg = SubgoalSet(G, T)
    new = sg.moved(1, G[1] + 0.1)
    np.testing.assert_array_equal(new.subgoals[0], G[0])
    np.testing.assert_allclose(new.subgoals[1], G[1] + 0.1)
    np.testing.assert_array_equal(sg.subgoals, G)
    with pytest.raises(ValueError, match="index"):
        sg.moved(2, G[0])
    with pytest.raises(ValueError, match="position"):
        sg.moved(0, np.array([np.nan, 0, 0, 0]))


def test_deepcopy_is_identity():
    """The set is immutable, so deepcopy (used by Drake's abstract values) returns it."""
    sg = SubgoalSet(G, T)
    assert copy.deepcopy(sg) is sg
