"""Shared control at system level: assistance share, target match, subgoal adjustment, creep.

    python benchmarks/shared_control_report.py [--cycles 9] [--novice 3] [--seed 0]

1. BSC with a novice: share of time p* > 0 and, of that, the share in which the predicted
   target is the operator's intended target.
2. BSC/SA on a deepening trench: displacement of the digging subgoals after the trial, and
   the change of their cutting-edge height.
3. Control experiment: BSC/SA on a trench reset to its initial shape after every cycle —
   every subgoal's displacement after the trial (it should not creep).
The subgoals come from a skilled demonstration identified by MCV + BNPC.
"""

from __future__ import annotations

import argparse

import numpy as np

from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial
from sc_drake.task.metrics import assistance_shares, dig_subgoals, subgoal_displacements


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cycles", type=int, default=9)
    ap.add_argument("--novice", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 11, 3))
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    sg = model.subgoals
    print(f"{sg.shape[0]} subgoals identified from a 3-cycle skilled demonstration")
    skill = novice(args.novice)

    bsc = run_trial(Scenario(mode="bsc"), TrialSpec(skill, args.seed, args.cycles), model)
    shares = assistance_shares(bsc.logs, sg)
    print(
        f"\n1. bsc, {skill.name}, {len(bsc.cycles)} cycles ({bsc.real_time_factor:.1f}x real time):"
    )
    print(
        f"   assistance active (p* > 0): {100 * shares.active:.1f} % of {shares.n_samples} samples"
    )
    print(
        f"   predicted target = operator's intended target: {100 * shares.target_match:.1f} % "
        f"of the active time"
    )

    sa = run_trial(Scenario(mode="bsc_sa"), TrialSpec(skill, args.seed, args.cycles), model)
    d, dn = subgoal_displacements(sa.subgoals_initial.subgoals, sa.subgoals_final.subgoals)
    digs = dig_subgoals(sg)
    z0 = forward_kinematics(sa.subgoals_initial.subgoals).bucket_tip[:, 2]
    z1 = forward_kinematics(sa.subgoals_final.subgoals).bucket_tip[:, 2]
    print(
        f"\n2. bsc_sa on a deepening trench, {len(sa.cycles)} cycles; surface at the dig line "
        f"fell {1000 * (sa.heights_initial - sa.heights_final).max():.0f} mm (max):"
    )
    for i in range(sg.shape[0]):
        tag = "dig" if i in digs else "   "
        print(
            f"   {tag} subgoal {i}: d = {np.round(d[i], 3)} rad, |d|/range = {dn[i]:.3f}, "
            f"edge height {1000 * z0[i]:+.0f} -> {1000 * z1[i]:+.0f} mm"
        )

    ctl = run_trial(
        Scenario(mode="bsc_sa"),
        TrialSpec(skill, args.seed, args.cycles, reset_trench_each_cycle=True),
        model,
    )
    d, dn = subgoal_displacements(ctl.subgoals_initial.subgoals, ctl.subgoals_final.subgoals)
    print(f"\n3. control experiment (trench reset every cycle), {len(ctl.cycles)} cycles:")
    for i in range(sg.shape[0]):
        print(f"   subgoal {i}: d = {np.round(d[i], 3)} rad, |d|/range = {dn[i]:.3f}")
    print(f"   largest displacement {dn.max():.3f} of the joint range")


if __name__ == "__main__":
    main()
