"""Temporal ordering of subgoals and the smoothed transition matrix (pure numpy).

The clustered distribution points, taken in time order, give a label sequence. Consecutive
equal labels are merged into one *visit*; visits made of fewer than ``min_visit_points``
points (a few boundary points that fell into a neighbouring cluster) are dropped and the
sequence merged again. The result is the demonstration's sequence of visited subgoals.

- **Order**: subgoals are put in the order of their first visit in the demonstration (a
  cluster that never forms a visit is placed by the time of its first point), and this order
  is then rotated cyclically so that the subgoal nearest the demonstration's initial state
  comes first. The rotation matters when the first subgoal's *departure* is too gentle to
  pass eq. 8 (so the first detected visit is the second subgoal): the cycle still starts where
  the demonstration started, and the cyclic order of the task is kept.
- **Transitions**: ``n_ij`` counts visits of j right after i, including the wrap-around from
  the last visit to the first (a cyclic task), and ``T_ij = (n_ij + a) / (sum_k n_ik + K a)``
  (Laplace smoothing, a > 0), so every row is a probability distribution and unseen
  transitions keep some mass.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sc_drake.machine.checks import POSITIVE, check, check_count

IntArray = NDArray[np.int64]


def visit_sequence(
    labels: np.ndarray, sample_index: np.ndarray, min_visit_points: int = 1
) -> tuple[IntArray, IntArray]:
    """Sequence of visited subgoals from the time-ordered cluster labels.

    Args:
        labels: cluster label of each distribution point, shape (P,).
        sample_index: the demonstration sample index of each point, shape (P,), increasing.
        min_visit_points: visits with fewer points are dropped (>= 1).

    Returns:
        (visits, first_sample): the visited labels with no two consecutive equal, shape (V,),
        and the sample index at which each visit begins, shape (V,).
    """
    lab = np.asarray(labels, dtype=np.int64)
    idx = np.asarray(sample_index, dtype=np.int64)
    if lab.shape != idx.shape or lab.ndim != 1:
        raise ValueError(f"labels and sample_index must be 1-D of equal length, got {lab.shape}")
    if idx.size > 1 and np.any(np.diff(idx) <= 0):
        raise ValueError("sample_index must be strictly increasing")
    check_count("min_visit_points", min_visit_points)
    if lab.size == 0:
        return lab, idx
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    run_lab = lab[starts]
    run_size = np.diff(np.r_[starts, lab.size])
    run_first = idx[starts]
    keep = run_size >= min_visit_points
    if not np.any(keep):
        keep[int(np.argmax(run_size))] = True
    run_lab, run_size, run_first = run_lab[keep], run_size[keep], run_first[keep]
    merged_starts = np.flatnonzero(np.r_[True, run_lab[1:] != run_lab[:-1]])
    return run_lab[merged_starts], run_first[merged_starts]


def temporal_order(
    visits: np.ndarray,
    labels: np.ndarray,
    sample_index: np.ndarray,
    n_clusters: int,
    first: int | None = None,
) -> IntArray:
    """Permutation of cluster ids by first visit (then first point) time, rotated.

    Args:
        visits: visit sequence from :func:`visit_sequence`, shape (V,).
        labels: label of each distribution point, shape (P,).
        sample_index: sample index of each point, shape (P,).
        n_clusters: K.
        first: cluster id to rotate to the front (the one nearest the initial state); None
            for no rotation.

    Returns:
        ``order`` (K,): ``order[r]`` is the cluster id of the r-th subgoal in the cycle.
    """
    big = np.iinfo(np.int64).max
    first_visit = np.full(n_clusters, big, dtype=np.int64)
    for rank, c in enumerate(np.asarray(visits, dtype=np.int64)):
        if first_visit[c] == big:
            first_visit[c] = rank
    first_point = np.full(n_clusters, big, dtype=np.int64)
    lab = np.asarray(labels, dtype=np.int64)
    idx = np.asarray(sample_index, dtype=np.int64)
    np.minimum.at(first_point, lab, idx)
    order = np.lexsort((first_point, first_visit)).astype(np.int64)
    if first is not None:
        if not 0 <= first < n_clusters:
            raise ValueError(f"first must be a cluster id in 0..{n_clusters - 1}, got {first}")
        order = np.roll(order, -int(np.flatnonzero(order == first)[0]))
    return order


def transition_counts(visits: np.ndarray, n_clusters: int, wrap: bool = True) -> IntArray:
    """Counts ``n_ij`` of visits of j right after i (K, K), with the wrap-around last -> first.

    The wrap-around is counted only when the last and first visits differ (no self-loop).
    """
    v = np.asarray(visits, dtype=np.int64)
    counts = np.zeros((n_clusters, n_clusters), dtype=np.int64)
    if v.size >= 2:
        np.add.at(counts, (v[:-1], v[1:]), 1)
        if wrap and v[-1] != v[0]:
            counts[v[-1], v[0]] += 1
    return counts


def transition_matrix(counts: np.ndarray, smoothing: float = 1.0) -> NDArray[np.float64]:
    """Laplace-smoothed row-stochastic matrix ``T_ij = (n_ij + a) / (sum_k n_ik + K a)``.

    Args:
        counts: transition counts (K, K), >= 0.
        smoothing: a > 0.
    """
    c = np.asarray(counts, dtype=float)
    if c.ndim != 2 or c.shape[0] != c.shape[1] or c.shape[0] == 0:
        raise ValueError(f"counts must be a non-empty square matrix, got {c.shape}")
    if np.any(c < 0):
        raise ValueError("counts must be >= 0")
    check("smoothing", smoothing, POSITIVE)
    k = c.shape[0]
    return (c + smoothing) / (c.sum(axis=1, keepdims=True) + k * smoothing)
