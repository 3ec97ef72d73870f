"""Median compute per control tick of the pure shared controller (predictor + blender + adjuster).

Runs a kinematic closed loop (q̇ = v_max ⊙ u_b) in which a scripted operator drives toward a
cycle of synthetic subgoals (K = 6) with a noisy P-controller, and times only the three pure
updates of each tick (``TransitionDirectionPredictor.update``, ``DscBlenderCore.update``,
``SubgoalAdjusterCore.update``). Prints the median, 90th percentile and mean per tick, plus how
often the loop was inside an AEHR (so the timed path covers both branches of Algorithm 2).

Usage: ``python benchmarks/control_tick.py [--ticks N] [--seed S]``. Target: median ≤ 0.2 ms.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sc_drake.control import (
    DEFAULT_V_MAX,
    DscBlenderCore,
    SubgoalAdjusterCore,
    SubgoalSet,
    TransitionDirectionPredictor,
)


def synthetic_subgoals(k: int = 6) -> SubgoalSet:
    """A cycle of k subgoals inside the joint limits, sequential transitions (Laplace-smoothed)."""
    base = np.array([0.0, 0.3, 1.4, 0.4])
    amp = np.array([0.8, 0.25, 0.5, 0.6])
    phase = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    g = base + amp * np.stack(
        [np.sin(phase), np.cos(phase), np.sin(2 * phase), np.cos(phase + 1.0)], axis=1
    )
    counts = np.roll(np.eye(k), 1, axis=1) * 10.0 + 0.5
    return SubgoalSet(g, counts / counts.sum(axis=1, keepdims=True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    dt = 0.01
    v_max = np.array(DEFAULT_V_MAX)
    sg = synthetic_subgoals()
    predictor = TransitionDirectionPredictor()
    blender = DscBlenderCore()
    adjuster = SubgoalAdjusterCore()
    ps = predictor.initial_state(sg, 0)
    bs = blender.initial_state()
    ads = adjuster.initial_state(sg)
    q = sg.subgoals[0].copy()
    goal = 1
    times = np.empty(args.ticks)
    inside = 0
    for i in range(args.ticks):
        err = sg.subgoals[goal] - q
        if np.max(np.abs(err)) < 0.03:
            goal = (goal + 1) % sg.num_subgoals
        u_h = np.clip(3.0 * err / v_max + 0.1 * rng.standard_normal(4), -1.0, 1.0)
        t0 = time.perf_counter()
        hold = ads.in_aehr
        cur = ads.subgoals
        ps_new = predictor.update(ps, q, u_h, cur, hold, dt)
        bs = blender.update(bs, u_h, q, ps.target, ps.confidence, hold, dt)
        ads = adjuster.update(ads, q, u_h, ps.target_index, ps.last_visited, dt)
        ps = ps_new
        times[i] = time.perf_counter() - t0
        inside += ads.in_aehr
        q = q + v_max * bs.u_b * dt
    us = times * 1e6
    print(
        f"ticks: {args.ticks}, inside AEHR: {inside / args.ticks:.1%}, "
        f"eq. 18 updates: {ads.num_updates}"
    )
    print(
        f"per tick (predictor + blender + adjuster): median {np.median(us):.1f} us, "
        f"p90 {np.percentile(us, 90):.1f} us, mean {us.mean():.1f} us (target <= 200 us)"
    )


if __name__ == "__main__":
    main()
