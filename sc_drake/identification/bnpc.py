"""Bayesian nonparametric clustering (BNPC) of a subgoal distribution (numpy + scikit-learn).

The states of the subgoal distribution (eq. 8, or the threshold baseline's) are clustered with
scikit-learn's :class:`~sklearn.mixture.BayesianGaussianMixture` under a Dirichlet-process
prior (``weight_concentration_prior_type="dirichlet_process"``), fitted by variational
inference on the *truncated* stick-breaking representation:

- ``n_components`` (:attr:`ClusteringParams.max_components`) is a **truncation bound**, not
  the number of subgoals: the variational posterior drives the weights of unneeded
  components toward zero, and the number of subgoals is the number of components that keep
  a non-negligible weight and support after pruning.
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
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import BayesianGaussianMixture
from threadpoolctl import threadpool_limits

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ClusteringParams:
    """Parameters of the DP Gaussian mixture and of the pruning.

    Attributes:
        max_components: truncation bound of the stick-breaking DP (>= 1).
        concentration: DP concentration alpha (``weight_concentration_prior``), > 0; None
            for scikit-learn's default ``1 / max_components``.
        min_weight: components whose mixture weight is below this are pruned, in [0, 1).
        min_support: components with fewer hard-assigned points than this are pruned (>= 1).
        reg_covar: variance added to the covariance diagonals, in eq.-9 units squared (> 0);
            keeps clusters of nearly identical states (the machine at rest) well posed.
        max_iter: variational EM iterations (>= 1).
        n_init: number of initializations, the best lower bound is kept (>= 1).
        random_state: seed of the initialization (deterministic fits).
    """

    max_components: int = 12
    concentration: float | None = 0.1
    min_weight: float = 0.02
    min_support: int = 5
    reg_covar: float = 1e-4
    max_iter: int = 500
    n_init: int = 1
    random_state: int = 0

    def __post_init__(self) -> None:
        for name in ("max_components", "min_support", "max_iter", "n_init"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise ValueError(f"ClusteringParams.{name} must be an integer >= 1, got {v}")
        if self.concentration is not None and not (
            np.isfinite(self.concentration) and self.concentration > 0
        ):
            raise ValueError(
                f"ClusteringParams.concentration must be > 0 or None, got {self.concentration}"
            )
        if not 0.0 <= self.min_weight < 1.0:
            raise ValueError(
                f"ClusteringParams.min_weight must be in [0, 1), got {self.min_weight}"
            )
        if not (np.isfinite(self.reg_covar) and self.reg_covar > 0):
            raise ValueError(f"ClusteringParams.reg_covar must be > 0, got {self.reg_covar}")
        if int(self.random_state) != self.random_state:
            raise ValueError(
                f"ClusteringParams.random_state must be an integer, got {self.random_state}"
            )


@dataclass(frozen=True)
class ClusterResult:
    """Retained clusters of a BNPC fit, in the (normalized) units of the input points.

    Attributes:
        labels: cluster index of each input point, shape (P,), in 0..K-1.
        means: cluster means, shape (K, m).
        covariances: cluster covariances, shape (K, m, m).
        weights: mixture weights renormalized over the retained clusters, shape (K,).
        support: number of points assigned to each cluster, shape (K,).
        n_fitted: number of components of the truncated fit (the bound actually used).
        converged: whether variational EM converged within max_iter.
    """

    labels: NDArray[np.int64]
    means: FloatArray
    covariances: FloatArray
    weights: FloatArray
    support: NDArray[np.int64]
    n_fitted: int
    converged: bool


def cluster_states(points: np.ndarray, params: ClusteringParams) -> ClusterResult:
    """Cluster points with a DP Gaussian mixture, prune negligible components, relabel.

    Args:
        points: the subgoal distribution, shape (P, m), eq.-9-normalized state units.
        params: clustering parameters.

    Returns:
        :class:`ClusterResult` with K >= 1 clusters. Points of pruned components are given to
        the retained component of highest responsibility.

    Raises:
        ValueError: if there are fewer than 2 points or they contain NaN.
    """
    z = np.asarray(points, dtype=float)
    if z.ndim != 2 or z.shape[1] == 0:
        raise ValueError(f"points must have shape (P, m), got {z.shape}")
    if z.shape[0] < 2:
        raise ValueError(
            f"the subgoal distribution has {z.shape[0]} point(s); clustering needs at least 2 "
            "(lower gamma, or check that the commands change)"
        )
    if not np.all(np.isfinite(z)):
        raise ValueError("points contain NaN or infinite values")
    k = int(min(params.max_components, z.shape[0]))
    bgm = BayesianGaussianMixture(
        n_components=k,
        covariance_type="full",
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
    keep = (bgm.weights_ >= params.min_weight) & (support_all >= params.min_support)
    if not np.any(keep):
        keep[int(np.argmax(support_all))] = True
    kept = np.flatnonzero(keep)
    labels = np.argmax(resp[:, kept], axis=1)
    support = np.bincount(labels, minlength=kept.size)
    # A retained component can lose all its points to the others after pruning: drop it.
    alive = support > 0
    kept = kept[alive]
    labels = np.argmax(resp[:, kept], axis=1)
    support = np.bincount(labels, minlength=kept.size).astype(np.int64)
    weights = bgm.weights_[kept] / bgm.weights_[kept].sum()
    return ClusterResult(
        labels=labels.astype(np.int64),
        means=np.array(bgm.means_[kept], dtype=float),
        covariances=np.array(bgm.covariances_[kept], dtype=float),
        weights=weights,
        support=support,
        n_fitted=k,
        converged=bool(bgm.converged_),
    )
