"""Bayesian nonparametric clustering (BNPC) of a subgoal distribution (numpy + scikit-learn).

The states of the subgoal distribution (eq. 8, or the threshold baseline's) are clustered with
scikit-learn's :class:`~sklearn.mixture.BayesianGaussianMixture` under a Dirichlet-process
prior (``weight_concentration_prior_type="dirichlet_process"``), fitted by variational
inference on the *truncated* stick-breaking representation:

- ``n_components`` is a **truncation bound**, not the number of subgoals: the variational
  posterior drives the weights of unneeded components toward zero, and the number of
  subgoals K is the number of components that keep a non-negligible weight and support after
  pruning.
- **The bound never decides K.** The first fit uses :attr:`ClusteringParams.max_components`
  (b). Its K is accepted only if (i) K stays clear of the bound, ``K < b - margin``
  (:attr:`~ClusteringParams.bound_margin`), and (ii) a check fit at the larger bound
  ``b' = growth * b`` (:attr:`~ClusteringParams.bound_growth`) does not find more than
  ``K + margin`` components. Otherwise the bound becomes b' and the test is repeated. (ii) is
  needed because a truncation below the number of clusters in the data can also make the
  variational fit *collapse* to far fewer components than the bound (20 separated blobs:
  K = 7 at b = 12, 20 at b = 24), which (i) alone would accept; the slack of ``margin`` keeps
  one stray extra component of the larger fit (7 at b = 12, 8 at 24, 7 at 48 on the project's
  synthetic demonstration) from raising the bound. When accepted, the fit at b is returned,
  so a bound that does not limit K leaves the result as it was. The bound never exceeds the
  number of points nor the hard :attr:`~ClusteringParams.bound_ceiling`; a fit accepted at
  the ceiling with K within the margin, or raised to it (so left without a check fit), says
  so (:attr:`ClusterResult.bound_limit`). Every
  bound fitted and its K are kept (:attr:`ClusterResult.bounds`,
  :attr:`ClusterResult.k_by_bound`).
- **Pruning.** Of the final fit's non-empty components (at least one hard-assigned point:
  K before pruning), those with a mixture weight below ``min_weight`` and then those with
  fewer than ``min_support`` points are pruned, and their points go to the retained component
  of highest responsibility; a retained component left with no point is dropped too. What was
  pruned, and why, is kept (:attr:`ClusterResult.pruned`).
- ``weight_concentration_prior`` (:attr:`ClusteringParams.concentration`) is the DP
  concentration alpha: each stick is Beta(1, alpha), so a small alpha puts the prior mass on
  few large components (fewer subgoals) and a large alpha on many small ones. scikit-learn's
  default is ``1 / n_components``; ours is 0.1. With the hundreds of distribution points per
  subgoal of a real demonstration the data dominate the prior: over alpha in [0.001, 10] the
  synthetic benchmark's results do not change, and the pruning (``min_weight``,
  ``min_support``) decides which weak components count as subgoals.

Clustering runs on eq.-9-normalized states (so joints of different ranges weigh alike);
means and covariances are mapped back to state units by the caller. The fit is seeded
(``random_state``) and therefore deterministic. It runs with BLAS limited to one thread
(``threadpoolctl``, a scikit-learn dependency): the m x m algebra gains nothing from threads,
and oversubscribed threads on a busy machine made it 10-50x slower.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import BayesianGaussianMixture
from threadpoolctl import threadpool_limits

from sc_drake.machine.checks import (
    Interval,
    is_integer,
    require_choice,
    require_count,
    require_positive,
    validate,
)

FloatArray = NDArray[np.float64]
#: Component covariance forms of :class:`ClusteringParams`.
COVARIANCE_TYPES = ("full", "spherical")


@dataclass(frozen=True)
class ClusteringParams:
    """Parameters of the DP Gaussian mixture and of the pruning.

    Attributes:
        max_components: initial truncation bound of the stick-breaking DP (>= 1).
        bound_margin: the bound is raised while K >= bound - bound_margin (>= 0).
        bound_growth: factor by which the bound is raised, integer >= 2.
        bound_ceiling: hard ceiling of the bound (>= max_components); equal to
            ``max_components`` to keep the bound fixed (a fit that reaches it is reported).
        concentration: DP concentration alpha (``weight_concentration_prior``), > 0; None
            for scikit-learn's default ``1 / bound`` (of each fit).
        min_weight: components whose mixture weight is below this are pruned, in [0, 1).
        min_support: components with fewer hard-assigned points than this are pruned (>= 1).
        reg_covar: variance added to the covariance diagonals, in eq.-9 units squared (> 0);
            keeps clusters of nearly identical states (the machine at rest) well posed.
        max_iter: variational EM iterations (>= 1).
        n_init: number of initializations, the best lower bound is kept (>= 1).
        random_state: seed of the initialization (deterministic fits).
        covariance_type: ``"full"`` (default; a subgoal distribution has hundreds of points
            per cluster) or ``"spherical"`` (one variance per component: the few switching
            events per subgoal of :mod:`~sc_drake.identification.recurrence` cannot support
            m (m + 1) / 2 free entries).
        covariance_prior: Wishart / inverse-gamma prior scale of the component covariances,
            as a standard deviation in the points' units (its square is scikit-learn's
            ``covariance_prior``), > 0; None for scikit-learn's default (the data's own
            covariance, a prior that favours components as wide as the whole data set).
        covariance_prior_weight: degrees of freedom of that prior (scikit-learn's
            ``degrees_of_freedom_prior``), > m - 1; None for scikit-learn's default (m).
    """

    max_components: int = 12
    bound_margin: int = 2
    bound_growth: int = 2
    bound_ceiling: int = 96
    concentration: float | None = 0.1
    min_weight: float = 0.02
    min_support: int = 5
    reg_covar: float = 1e-4
    max_iter: int = 500
    n_init: int = 1
    random_state: int = 0
    covariance_type: str = "full"
    covariance_prior: float | None = None
    covariance_prior_weight: float | None = None

    def __post_init__(self) -> None:
        require_choice(self, "covariance_type", COVARIANCE_TYPES)
        require_positive(self, "covariance_prior", "covariance_prior_weight", optional=True)
        require_count(self, "max_components", "min_support", "max_iter", "n_init")
        require_count(self, "bound_margin", minimum=0)
        require_count(self, "bound_growth", minimum=2)
        require_count(self, "bound_ceiling", minimum=self.max_components)
        require_positive(self, "concentration", optional=True)
        require_positive(self, "reg_covar")
        validate(self, {"min_weight": Interval(0, 1, closed="left")})
        if not is_integer(self.random_state):
            raise ValueError(
                f"ClusteringParams.random_state must be an integer, got {self.random_state}"
            )


@dataclass(frozen=True)
class PrunedComponent:
    """A non-empty component of the final fit that the pruning removed.

    Attributes:
        mean: its mean, shape (m,), units of the input points.
        weight: its mixture weight in the fit (not renormalized).
        support: number of points hard-assigned to it before pruning.
        reason: ``"weight"`` (below ``min_weight``), ``"support"`` (below ``min_support``) or
            ``"emptied"`` (kept by both rules but left with no point after reassignment).
    """

    mean: FloatArray
    weight: float
    support: int
    reason: str


@dataclass(frozen=True)
class ClusterResult:
    """Retained clusters of a BNPC fit, in the (normalized) units of the input points.

    Attributes:
        labels: cluster index of each input point, shape (P,), in 0..K-1.
        means: cluster means, shape (K, m).
        covariances: cluster covariances, shape (K, m, m).
        weights: mixture weights renormalized over the retained clusters, shape (K,).
        support: number of points assigned to each cluster, shape (K,).
        n_fitted: truncation bound of the accepted fit.
        converged: whether variational EM of the accepted fit converged within max_iter.
        bounds: every truncation bound fitted, in order (the accepted one and the check fits).
        k_by_bound: K after pruning of each of those fits.
        bound_limit: ``""`` if the accepted bound does not limit K; ``"ceiling"`` if the
            bound stopped at ``bound_ceiling`` with K within the margin, or was raised to it
            and could not be checked by a larger fit; ``"points"`` if it stopped at the number
            of points with K within the margin.
        k_before_pruning: non-empty components of the accepted fit (K before pruning).
        pruned: the components the pruning removed (K before = K + len(pruned)).
    """

    labels: NDArray[np.int64]
    means: FloatArray
    covariances: FloatArray
    weights: FloatArray
    support: NDArray[np.int64]
    n_fitted: int
    converged: bool
    bounds: tuple[int, ...] = ()
    k_by_bound: tuple[int, ...] = ()
    bound_limit: str = ""
    k_before_pruning: int = 0
    pruned: tuple[PrunedComponent, ...] = ()

    @property
    def n_clusters(self) -> int:
        """K, the number of retained clusters."""
        return int(self.means.shape[0])

    def pruned_count(self, reason: str) -> int:
        """Number of components pruned for ``reason`` (weight, support, emptied)."""
        return sum(1 for c in self.pruned if c.reason == reason)

    def report(self) -> dict[str, object]:
        """JSON-compatible record of the bound search and of the pruning."""
        return {
            "bounds": list(self.bounds),
            "k_by_bound": list(self.k_by_bound),
            "final_bound": self.n_fitted,
            "bound_limit": self.bound_limit or None,
            "k_before_pruning": self.k_before_pruning,
            "k_after_pruning": self.n_clusters,
            "pruned_by_weight": self.pruned_count("weight"),
            "pruned_by_support": self.pruned_count("support"),
            "pruned_emptied": self.pruned_count("emptied"),
            "converged": self.converged,
        }


def _fit_and_prune(z: FloatArray, k: int, params: ClusteringParams) -> ClusterResult:
    """One truncated DP fit with ``k`` components, then the pruning (module docstring)."""
    m = z.shape[1]
    prior = None
    if params.covariance_prior is not None:
        var = params.covariance_prior**2
        prior = var if params.covariance_type == "spherical" else var * np.eye(m)
    bgm = BayesianGaussianMixture(
        n_components=k,
        covariance_type=params.covariance_type,
        covariance_prior=prior,
        degrees_of_freedom_prior=params.covariance_prior_weight,
        weight_concentration_prior_type="dirichlet_process",
        weight_concentration_prior=params.concentration,
        reg_covar=params.reg_covar,
        max_iter=params.max_iter,
        n_init=params.n_init,
        init_params="kmeans",
        random_state=params.random_state,
    )
    # The m x m algebra of a low-dimensional mixture gains nothing from BLAS threads, and on a
    # busy machine oversubscribed threads slow the fit by 10-50x: run it on one thread.
    with threadpool_limits(limits=1), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        bgm.fit(z)
        resp = bgm.predict_proba(z)
    hard = np.argmax(resp, axis=1)
    support_all = np.bincount(hard, minlength=k)
    heavy = bgm.weights_ >= params.min_weight
    keep = heavy & (support_all >= params.min_support)
    if not np.any(keep):
        keep[int(np.argmax(support_all))] = True
    reasons: dict[int, str] = {}
    for c in np.flatnonzero((support_all > 0) & ~keep):
        reasons[int(c)] = "weight" if not heavy[c] else "support"
    kept = np.flatnonzero(keep)
    labels = np.argmax(resp[:, kept], axis=1)
    support = np.bincount(labels, minlength=kept.size)
    # A retained component can lose all its points to the others after pruning: drop it.
    alive = support > 0
    for c in kept[~alive]:
        if support_all[c] > 0:
            reasons[int(c)] = "emptied"
    kept = kept[alive]
    labels = np.argmax(resp[:, kept], axis=1)
    support = np.bincount(labels, minlength=kept.size).astype(np.int64)
    weights = bgm.weights_[kept] / bgm.weights_[kept].sum()
    covariances = np.asarray(bgm.covariances_, dtype=float)
    if params.covariance_type == "spherical":  # (k,) variances -> (k, m, m)
        covariances = covariances[:, None, None] * np.eye(m)[None]
    pruned = tuple(
        PrunedComponent(
            mean=np.array(bgm.means_[c], dtype=float),
            weight=float(bgm.weights_[c]),
            support=int(support_all[c]),
            reason=reasons[c],
        )
        for c in sorted(reasons)
    )
    return ClusterResult(
        labels=labels.astype(np.int64),
        means=np.array(bgm.means_[kept], dtype=float),
        covariances=np.array(covariances[kept], dtype=float),
        weights=weights,
        support=support,
        n_fitted=k,
        converged=bool(bgm.converged_),
        k_before_pruning=int(np.count_nonzero(support_all)),
        pruned=pruned,
    )


def cluster_states(points: np.ndarray, params: ClusteringParams) -> ClusterResult:
    """Cluster points with a DP Gaussian mixture, prune negligible components, relabel; raise
    the truncation bound until it no longer limits K (module docstring).

    Args:
        points: the subgoal distribution, shape (P, m), eq.-9-normalized state units.
        params: clustering parameters.

    Returns:
        :class:`ClusterResult` of the accepted fit, with K >= 1 clusters. Points of pruned
        components are given to the retained component of highest responsibility.

    Raises:
        ValueError: if there are fewer than 2 points or they contain NaN.
    """
    z = np.asarray(points, dtype=float)
    if z.ndim != 2 or z.shape[0] == 0 or z.shape[1] == 0:
        raise ValueError(f"points must have shape (P, m), got {z.shape}")
    if z.shape[0] < 2:
        raise ValueError(
            f"the subgoal distribution has {z.shape[0]} point(s); clustering needs at least 2 "
            "(lower gamma, or check that the commands change)"
        )
    if not np.all(np.isfinite(z)):
        raise ValueError("points contain NaN or infinite values")
    n_points = z.shape[0]
    fits: dict[int, ClusterResult] = {}
    order: list[int] = []

    def fit(k: int) -> ClusterResult:
        if k not in fits:
            fits[k] = _fit_and_prune(z, k, params)
            order.append(k)
        return fits[k]

    bound = int(min(params.max_components, n_points))
    while True:
        res = fit(bound)
        near = res.n_clusters >= bound - params.bound_margin
        larger = int(min(bound * params.bound_growth, params.bound_ceiling, n_points))
        if larger <= bound:  # the bound cannot grow: accept, and say so if it may limit K
            if bound >= n_points:
                limit = "points" if near else ""
            else:  # near the ceiling, or raised to it and left unchecked
                limit = "ceiling" if near or bound != order[0] else ""
            break
        check = fit(larger)
        if not near and check.n_clusters <= res.n_clusters + params.bound_margin:
            limit = ""
            break
        bound = larger
    return replace(
        res,
        bounds=tuple(order),
        k_by_bound=tuple(fits[k].n_clusters for k in order),
        bound_limit=limit,
    )
