"""Measures of how the shared controller behaved in a trial (pure numpy).

- :func:`assistance_shares`: the share of time assistance was active (p* > 0), and, of that
  time, the share in which the predicted target was the operator's intended target — the
  subgoal nearest (in range-normalised joint space) to the goal the operator was pursuing.
- :func:`target_changes`: how often the predicted target changed, in total and per operator
  cycle.
- :func:`dig_subgoals`: which subgoals are digging poses (over the trench, edge below ground).
- :func:`subgoal_displacements`: per-subgoal displacement, rad and normalised by joint range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.cylinders import JOINT_RANGE
from sc_drake.machine.kinematics import forward_kinematics


@dataclass(frozen=True)
class AssistanceShares:
    """Shares of a trial's time (0..1) and the sample counts behind them."""

    active: float
    target_match: float
    n_samples: int
    n_active: int


def nearest_subgoal(subgoals: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Index of the nearest subgoal (range-normalised distance) for each row of q (N, 4)."""
    d = (q[:, None, :] - subgoals[None, :, :]) / JOINT_RANGE
    return np.argmin(np.linalg.norm(d, axis=2), axis=1)


def assistance_shares(logs: dict, subgoals: np.ndarray) -> AssistanceShares:
    """From a trial's logs (``blend_weight``, ``target_index``, ``operator_intended_target``).

    Samples where the operator had no goal (NaN intended target, e.g. after its last cycle)
    are left out.
    """
    _, p = logs["blend_weight"]
    _, k = logs["target_index"]
    _, intended = logs["operator_intended_target"]
    n = min(len(p), len(k), len(intended))
    p, k, intended = p[:n, 0], k[:n, 0].astype(int), intended[:n]
    ok = np.all(np.isfinite(intended), axis=1)
    if not np.any(ok):
        raise ValueError("assistance_shares: the operator never had a goal in this log")
    p, k, intended = p[ok], k[ok], intended[ok]
    active = p > 1e-9
    nearest = nearest_subgoal(np.asarray(subgoals, float), intended)
    match = np.mean(k[active] == nearest[active]) if np.any(active) else 0.0
    return AssistanceShares(float(np.mean(active)), float(match), int(ok.sum()), int(active.sum()))


@dataclass(frozen=True)
class TargetChanges:
    """How often the predicted target changed in a trial.

    Attributes:
        total: ticks whose target index differs from the tick before, over the whole log.
        n_cycles: operator cycles in the trial: the cycles the operator finished (1 when it
            finished none: the log is one cycle in progress).
        per_cycle: (n_cycles,) changes in the ticks of each cycle (cycle c: the ticks where the
            operator had finished c cycles); changes after the last cycle count in ``total``
            only.
    """

    total: int
    n_cycles: int
    per_cycle: np.ndarray

    @property
    def mean_per_cycle(self) -> float:
        """``total / n_cycles`` (changes per cycle, averaged over the trial)."""
        return self.total / self.n_cycles

    @property
    def max_per_cycle(self) -> int:
        """The largest number of changes in one cycle."""
        return int(self.per_cycle.max())


def target_changes(target_index: np.ndarray, operator_cycle: np.ndarray) -> TargetChanges:
    """Count the ticks where the predicted target changed (pure).

    Args:
        target_index: (N,) or (N, 1) logged target index per tick.
        operator_cycle: (N,) or (N, 1) logged count of the operator's finished cycles per tick
            (the tick's cycle is that count; the first tick has no previous one, so it is never
            a change).

    Raises:
        ValueError: for logs of different lengths or an empty log.
    """
    k = np.asarray(target_index, float).reshape(-1)
    c = np.asarray(operator_cycle, float).reshape(-1)
    if k.shape != c.shape:
        raise ValueError(f"target_changes: {k.shape[0]} target ticks but {c.shape[0]} cycle ticks")
    if k.size == 0:
        raise ValueError("target_changes: empty log")
    cycle = np.round(c).astype(int)
    changed = np.zeros(k.shape, bool)
    changed[1:] = k[1:] != k[:-1]
    # the ticks after the last finished cycle belong to no cycle; a log in which no cycle
    # finished is one cycle in progress
    n_cycles = max(int(cycle.max()), 1)
    per_cycle = np.bincount(cycle[changed & (cycle < n_cycles)], minlength=n_cycles)
    return TargetChanges(int(changed.sum()), n_cycles, per_cycle[:n_cycles])


def dig_subgoals(subgoals: np.ndarray, ground_z: float = 0.0, max_swing: float = 0.3) -> np.ndarray:
    """Indices of digging subgoals: arm over the trench, cutting edge below the ground."""
    s = np.asarray(subgoals, float)
    tip = forward_kinematics(s).bucket_tip
    return np.flatnonzero((np.abs(s[:, 0]) < max_swing) & (tip[:, 2] < ground_z))


def subgoal_displacements(initial: np.ndarray, final: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(displacement (K, 4) rad, its range-normalised norm (K,))."""
    d = np.asarray(final, float) - np.asarray(initial, float)
    return d, np.linalg.norm(d / JOINT_RANGE, axis=1)


@dataclass(frozen=True)
class CycleFill:
    """How full the bucket got in one operator cycle and how much of it reached the truck.

    Attributes:
        cycle: the operator cycle, from 0.
        peak_load: the largest bucket content during the cycle, m³.
        peak_fill: ``peak_load`` over the bucket's rated capacity, [-] (the fill factor).
        delivered: the truck load gained during the cycle, m³.
        delivered_share: ``delivered / peak_load`` (0 when the bucket stayed empty), [-].
    """

    cycle: int
    peak_load: float
    peak_fill: float
    delivered: float
    delivered_share: float


def cycle_fill(logs: dict, capacity: float) -> list[CycleFill]:
    """Per finished operator cycle, from a trial's logs (``bucket_load``, ``truck_load``,
    ``operator_cycle``; cycle k is the samples where the operator had finished k cycles).

    Args:
        logs: the trial's logs, name → (t (N,), values (N, 1)).
        capacity: the bucket's rated heaped capacity, m³ (> 0).
    """
    if not capacity > 0:
        raise ValueError(f"cycle_fill: capacity must be > 0 m³, got {capacity}")
    _, bucket = logs["bucket_load"]
    _, truck = logs["truck_load"]
    _, cycle = logs["operator_cycle"]
    n = min(len(bucket), len(truck), len(cycle))
    bucket, truck, cycle = bucket[:n, 0], truck[:n, 0], cycle[:n, 0]
    rows = []
    for k in range(int(np.nanmax(cycle)) if n else 0):
        m = cycle == k
        if not m.any():
            continue
        peak = float(bucket[m].max())
        delivered = float(truck[m].max() - truck[m].min())
        share = delivered / peak if peak > 0 else 0.0
        rows.append(CycleFill(k, peak, peak / capacity, delivered, share))
    return rows
