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

from sc_drake.machine.checks import POSITIVE, check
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
    check("cycle_fill: capacity", capacity, POSITIVE)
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


#: Lever deflection (normalised) that counts as the operator moving a lever: above a novice's
#: lever noise at rest (σ₀ 0.04–0.06, peaks near 0.2).
MOVING_LEVER: float = 0.3
#: Two subgoals are equally near the operator's goal when their range-normalised distances
#: differ by less than this.
TIE_DISTANCE: float = 0.02
#: Causes of a missed target (:func:`prediction_measures`), in the order they are tested.
MISS_CAUSES: tuple[str, ...] = ("hold", "lag", "early", "tie", "wrong")


@dataclass(frozen=True)
class PredictionMeasures:
    """How the predicted target followed the operator's intended subgoal in one trial.

    Attributes:
        match: share of the assisted time (p* > 0) in which the target is the intended subgoal.
        moving_match: the same over the assisted ticks in which the operator moves a lever
            (``max |u_h| ≥`` :data:`MOVING_LEVER`); NaN without such ticks.
        median_lag: median over the changes of the intended subgoal of the time from the
            operator's first lever motion after the change to the first tick the target is the
            new intended subgoal, s (0 when it already was; a change that the target never
            followed before the next one counts with the time to that next change); NaN
            without a change.
        misses: the share of the assisted time missed, per cause (:data:`MISS_CAUSES`):
            ``hold`` (the AEHR hold of Remark 3 kept the target), ``lag`` (the target is the
            intended subgoal of the segment before), ``early`` (that of the segment after),
            ``tie`` (the target is as near the operator's goal as the intended subgoal, within
            :data:`TIE_DISTANCE`) and ``wrong`` (any other subgoal).
        n_changes: changes of the intended subgoal.
    """

    match: float
    moving_match: float
    median_lag: float
    misses: dict
    n_changes: int

    def as_dict(self) -> dict:
        return {
            "match": self.match,
            "moving_match": self.moving_match,
            "median_lag_s": self.median_lag,
            "misses": dict(self.misses),
            "n_changes": self.n_changes,
        }


def prediction_measures(logs: dict, subgoals: np.ndarray) -> PredictionMeasures:
    """:class:`PredictionMeasures` from a trial's logs (``blend_weight``, ``target_index``,
    ``operator_intended_target``, ``operator_command`` and, in bsc_sa, ``hold``), against the
    nominal ``subgoals`` (K, 4) rad that define the intended subgoal.

    Raises:
        ValueError: if the operator never had a goal in the log.
    """
    t, p = logs["blend_weight"]
    _, k = logs["target_index"]
    _, intended = logs["operator_intended_target"]
    _, u_h = logs["operator_command"]
    hold = logs["hold"][1][:, 0] if "hold" in logs else None
    n = min(len(p), len(k), len(intended), len(u_h), len(hold) if hold is not None else len(p))
    t, p, k = np.asarray(t)[:n], p[:n, 0], k[:n, 0].astype(int)
    intended, u_h = intended[:n], u_h[:n]
    ok = np.all(np.isfinite(intended), axis=1)
    if not np.any(ok):
        raise ValueError("prediction_measures: the operator never had a goal in this log")
    sg = np.asarray(subgoals, dtype=float)
    dist = np.full((n, sg.shape[0]), np.inf)
    dist[ok] = np.linalg.norm((intended[ok, None, :] - sg[None, :, :]) / JOINT_RANGE, axis=2)
    nearest = np.where(ok, dist.argmin(axis=1), -1)
    moving = np.abs(u_h).max(axis=1) >= MOVING_LEVER
    active = (p > 1e-9) & ok
    hit = k == nearest
    match = float(hit[active].mean()) if active.any() else 0.0
    am = active & moving
    moving_match = float(hit[am].mean()) if am.any() else float("nan")
    # segments of constant intended subgoal
    starts = [i for i in range(n) if ok[i] and (i == 0 or nearest[i] != nearest[i - 1])]
    seg_of = np.full(n, -1)
    for s_i, s in enumerate(starts):
        end = starts[s_i + 1] if s_i + 1 < len(starts) else n
        seg_of[s:end] = s_i
    lags = []
    for s_i, s in enumerate(starts[1:], start=1):
        end = starts[s_i + 1] if s_i + 1 < len(starts) else n
        move = np.flatnonzero(moving[s:end])
        if move.size == 0:
            continue
        m0 = s + int(move[0])
        follow = np.flatnonzero(hit[s:end])
        if follow.size and s + int(follow[0]) <= m0:
            lags.append(0.0)
            continue
        later = np.flatnonzero(hit[m0:end])
        t_end = t[m0 + int(later[0])] if later.size else (t[end] if end < n else t[-1])
        lags.append(float(t_end - t[m0]))
    misses = dict.fromkeys(MISS_CAUSES, 0.0)
    n_active = max(int(active.sum()), 1)
    for i in np.flatnonzero(active & ~hit):
        si = seg_of[i]
        before = nearest[starts[si - 1]] if si > 0 else -2
        after = nearest[starts[si + 1]] if si + 1 < len(starts) else -2
        if hold is not None and hold[i] > 0.5:
            cause = "hold"
        elif k[i] == before:
            cause = "lag"
        elif k[i] == after:
            cause = "early"
        elif 0 <= k[i] < sg.shape[0] and dist[i, k[i]] - dist[i, nearest[i]] < TIE_DISTANCE:
            cause = "tie"
        else:
            cause = "wrong"
        misses[cause] += 1.0 / n_active
    return PredictionMeasures(
        match=match,
        moving_match=moving_match,
        median_lag=float(np.median(lags)) if lags else float("nan"),
        misses=misses,
        n_changes=max(len(starts) - 1, 0),
    )
