"""Simulated operators in the closed loop (real plant, hydraulics, soil): measured figures.

    python benchmarks/operators_report.py [--novices 10] [--cycles 3] [--deep-cycles 9]

1. The skilled operator, manual, 3 cycles: cycle times and dirt delivered per cycle.
2. Ten novices (seeds 0..9), manual, 3 cycles each: mean and spread of cycle time and dirt,
   beside the paper's manual novice figures (45.53 ± 10.61 s; 3.78 ± 0.55 lb per 3 cycles).
3. Over 9 cycles on one trench, the operators' intended insertion depth per cycle.
4. A skilled demonstration through the identification: each phase target's distance to the
   nearest identified subgoal (fraction of the joint range).
"""

from __future__ import annotations

import argparse

import numpy as np

from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.machine.cylinders import JOINT_RANGE
from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial
from sc_drake.study.stats import mean_ci95

MANUAL = Scenario(mode="manual")


def _summary(label, trials):
    times = [np.mean([c.cycle_time for c in r.cycles]) for r in trials if r.cycles]
    dirt3 = [sum(c.dirt_kg for c in r.cycles[:3]) * LB_PER_KG for r in trials]
    m, lo, hi = mean_ci95(np.array(times))
    d, dlo, dhi = mean_ci95(np.array(dirt3))
    print(
        f"   {label}: cycle time {m:.1f} s (95% CI {lo:.1f}..{hi:.1f}, SD "
        f"{np.std(times, ddof=1) if len(times) > 1 else 0:.1f}); dirt per 3 cycles {d:.2f} lb "
        f"(95% CI {dlo:.2f}..{dhi:.2f})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--novices", type=int, default=10)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--deep-cycles", type=int, default=9)
    args = ap.parse_args()

    sk = run_trial(MANUAL, TrialSpec(SKILLED, 0, args.cycles))
    print(f"1. skilled, manual ({sk.real_time_factor:.1f}x real time):")
    for c in sk.cycles:
        print(
            f"   cycle {c.index}: {c.cycle_time:.1f} s, {c.dirt_kg:.3f} kg "
            f"({c.dirt_kg * LB_PER_KG:.2f} lb)"
        )
    print(f"   operator outcomes: {[r.outcome for r in sk.operator_cycles]}")

    novices = [run_trial(MANUAL, TrialSpec(novice(s), 0, args.cycles)) for s in range(args.novices)]
    print(f"2. {args.novices} novices, manual, {args.cycles} cycles:")
    for s, r in enumerate(novices):
        print(
            f"   novice:{s}: "
            + ", ".join(f"{c.cycle_time:.1f} s/{c.dirt_kg:.3f} kg" for c in r.cycles)
            + f"  outcomes {[x.outcome for x in r.operator_cycles]}"
        )
    _summary("skilled", [sk])
    _summary("novices", novices)
    within = [
        np.std([c.cycle_time for c in r.cycles], ddof=1) for r in novices if len(r.cycles) > 1
    ]
    print(
        f"   within-novice SD of cycle time: mean {np.mean(within):.1f} s (skilled "
        f"{np.std([c.cycle_time for c in sk.cycles], ddof=1):.1f} s)"
    )
    print("   paper, manual novices: 45.53 ± 10.61 s; 3.78 ± 0.55 lb per 3 cycles")

    print(
        f"3. insertion depth over {args.deep_cycles} cycles on one trench (intended edge height "
        "at insertion, mm):"
    )
    for label, skill in (("skilled", SKILLED), ("novice:3", novice(3))):
        r = run_trial(MANUAL, TrialSpec(skill, 1, args.deep_cycles))
        depths = [1000 * rec.dig_tip_z for rec in r.operator_cycles]
        print(
            f"   {label}: "
            + " ".join(f"{d:+.0f}" for d in depths)
            + f"   (dirt per cycle kg: {' '.join(f'{c.dirt_kg:.2f}' for c in r.cycles)})"
        )

    model = identify_from_trial(sk, TASK_IDENTIFICATION)
    phases = list(sk.operator_cycles[0].targets)
    targets = np.array(
        [np.mean([rec.targets[p] for rec in sk.operator_cycles], axis=0) for p in phases]
    )
    d = np.linalg.norm((targets[:, None, :] - model.subgoals[None]) / JOINT_RANGE, axis=2)
    print(f"4. identification of the skilled demonstration: {model.subgoals.shape[0]} subgoals")
    for p, dist in zip(phases, d.min(axis=1), strict=True):
        print(f"   {p:15s} nearest subgoal at {dist:.3f} of the joint range")
    print(f"   subgoals farther than 0.08 from every phase target: {int(np.sum(d.min(0) > 0.08))}")


if __name__ == "__main__":
    main()
