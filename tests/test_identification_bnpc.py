"""Tests of the DP Gaussian-mixture clustering (sc_drake.identification.bnpc)."""

import numpy as np
import pytest

from sc_drake.identification.bnpc import ClusteringParams, cluster_states

CENTRES = np.array([[-0.6, -0.5], [0.5, -0.4], [0.0, 0.6]])


def _blobs(seed: int, sizes=(150, 150, 150), spread: float = 0.04) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.vstack(
        [c + rng.normal(0, spread, (k, 2)) for c, k in zip(CENTRES, sizes, strict=True)]
    )


def test_three_blobs_give_three_clusters_at_their_centres():
    """Three separated blobs are found as three clusters whose means are the blob centres."""
    res = cluster_states(_blobs(0), ClusteringParams(random_state=0))
    assert res.means.shape == (3, 2)
    for c in CENTRES:
        assert np.min(np.linalg.norm(res.means - c, axis=1)) < 0.02
    assert sorted(res.support.tolist()) == [150, 150, 150]
    assert res.weights.sum() == pytest.approx(1.0)
    assert res.labels.max() == 2 and res.n_fitted == 12


def test_small_component_is_pruned_by_support():
    """A 3-point group is pruned (min_support 5) and its points join a retained cluster."""
    pts = np.vstack([_blobs(1), [[0.9, 0.9], [0.91, 0.9], [0.9, 0.91]]])
    res = cluster_states(pts, ClusteringParams(min_support=5, min_weight=0.0))
    assert res.means.shape[0] == 3
    assert res.support.sum() == pts.shape[0]


def test_fit_is_deterministic_for_a_seed():
    """The same points and seed give identical clusters."""
    a = cluster_states(_blobs(2), ClusteringParams(random_state=4))
    b = cluster_states(_blobs(2), ClusteringParams(random_state=4))
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.means, b.means)


def test_bad_input_and_parameters_raise():
    """Fewer than two points, NaN, and invalid parameters raise ValueError."""
    with pytest.raises(ValueError, match="at least 2"):
        cluster_states(np.zeros((1, 2)), ClusteringParams())
    with pytest.raises(ValueError, match="NaN"):
        cluster_states(np.array([[0.0, np.nan], [1.0, 1.0]]), ClusteringParams())
    with pytest.raises(ValueError, match="max_components"):
        ClusteringParams(max_components=0)
    with pytest.raises(ValueError, match="concentration"):
        ClusteringParams(concentration=-1.0)
    with pytest.raises(ValueError, match="min_weight"):
        ClusteringParams(min_weight=1.0)
