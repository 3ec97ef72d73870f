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


def _grid_blobs(k: int, per: int = 60, spread: float = 0.01, seed: int = 0) -> np.ndarray:
    """k well-separated blobs on a grid in [-1, 1]^2."""
    side = int(np.ceil(np.sqrt(k)))
    g = np.linspace(-0.9, 0.9, side)
    centres = np.array([(x, y) for x in g for y in g])[:k]
    rng = np.random.default_rng(seed)
    return np.vstack([c + rng.normal(0, spread, (per, 2)) for c in centres])


@pytest.mark.parametrize(("per", "spread"), [(200, 0.05), (60, 0.01)])
def test_bound_is_raised_until_it_no_longer_limits_k(per, spread):
    """20 separated blobs, initial bound 12: at 12 the fit either fills the bound (K = 12) or
    collapses (K = 7); either way the bound is raised to 24, where K = 20, confirmed at 48."""
    pts = _grid_blobs(20, per=per, spread=spread)
    res = cluster_states(pts, ClusteringParams(max_components=12))
    assert res.n_clusters == 20 and res.n_fitted == 24
    assert res.bounds == (12, 24, 48) and res.k_by_bound[1:] == (20, 20)
    assert res.k_by_bound[0] <= 12 and res.bound_limit == ""
    assert res.report()["final_bound"] == 24 and res.report()["k_after_pruning"] == 20


def test_fixed_bound_reports_the_limit():
    """With the ceiling at the initial bound, K stays capped and the result says so."""
    pts = _grid_blobs(20, per=200, spread=0.05)
    fixed = cluster_states(pts, ClusteringParams(max_components=12, bound_ceiling=12))
    assert fixed.bounds == (12,) and fixed.n_clusters == 12 and fixed.bound_limit == "ceiling"


def test_bound_not_raised_when_k_is_clear_of_it():
    """Three blobs: one fit at the initial bound, nothing reported."""
    res = cluster_states(_blobs(0), ClusteringParams())
    assert res.bounds == (12, 24) and res.k_by_bound == (3, 3) and res.bound_limit == ""
    assert res.report()["final_bound"] == 12 and res.report()["bound_limit"] is None


def test_bound_stops_at_ceiling_and_at_the_number_of_points():
    """The bound never passes the ceiling nor the number of points, and says which stopped it."""
    res = cluster_states(_grid_blobs(30, per=100, spread=0.03), ClusteringParams(bound_ceiling=20))
    assert res.bounds == (12, 20) and res.n_fitted == 20 and res.bound_limit == "ceiling"
    # 3 points: the bound is the number of points and any K is within the margin of it
    few = cluster_states(np.array([[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]]), ClusteringParams())
    assert few.bounds == (3,) and few.bound_limit == "points"


def test_pruning_is_reported_per_rule():
    """K before pruning = K after + pruned; each pruned component says why, with its mean."""
    pts = np.vstack([_blobs(1), [[0.9, 0.9], [0.91, 0.9], [0.9, 0.91]]])
    res = cluster_states(pts, ClusteringParams(min_support=5, min_weight=0.0))
    assert res.k_before_pruning == res.n_clusters + len(res.pruned)
    small = [c for c in res.pruned if c.reason == "support"]
    assert len(small) >= 1 and small[0].support < 5 and small[0].weight < 0.02
    rep = res.report()
    assert rep["k_after_pruning"] == 3
    assert rep["pruned_by_support"] == len(small) and rep["pruned_by_weight"] == 0
    heavy = cluster_states(pts, ClusteringParams(min_support=1, min_weight=0.05))
    assert heavy.n_clusters == 3 and heavy.pruned_count("weight") >= 1
    assert heavy.k_before_pruning == 3 + len(heavy.pruned)


def test_bound_parameters_are_validated():
    """bound_margin, bound_growth and bound_ceiling are checked, naming the field."""
    with pytest.raises(ValueError, match="bound_margin"):
        ClusteringParams(bound_margin=-1)
    with pytest.raises(ValueError, match="bound_growth"):
        ClusteringParams(bound_growth=1)
    with pytest.raises(ValueError, match="bound_ceiling"):
        ClusteringParams(max_components=12, bound_ceiling=8)
