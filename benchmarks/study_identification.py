"""Window alignment of the study's identification, scored against the demonstrator's targets.

    python benchmarks/study_identification.py [--operators 10] [--seed 2024]

For each skilled demonstration of the default study (3 cycles, the demonstration seeds of
``StudyConfig``) and each MCV window alignment (``start``, ``center``, ``cover``), prints K, the
share of the 7 phase targets (the demonstrator's own mean target per phase) with an identified
subgoal within 0.1 rad (max over joints), and the mean of that distance (rad), under the
study's identification (``TASK_IDENTIFICATION``, the recurrent subgoal rule). A measurement:
the study takes the identification's default alignment, chosen on synthetic tuning seeds.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from sc_drake.identification.mcv import ALIGNMENTS
from sc_drake.operators.params import SKILLED
from sc_drake.operators.plan import PHASES
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, StudyConfig, identify_from_trial
from sc_drake.study.settings import StudySettings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args()
    settings = StudySettings(n_operators=args.operators, seed=args.seed, population="hand")
    cfg = StudyConfig(settings).resolved()
    res: dict[str, list] = {a: [] for a in ALIGNMENTS}
    for i, (_, _, demo_seed) in enumerate(cfg.seeds()):
        demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, demo_seed, 3))
        recs = demo.operator_cycles
        targets = [
            np.mean([r.targets[ph] for r in recs if ph in r.targets], axis=0) for ph in PHASES
        ]
        line = []
        for a in ALIGNMENTS:
            params = dataclasses.replace(TASK_IDENTIFICATION, window_align=a)
            sg = identify_from_trial(demo, params).subgoals
            d = np.array([np.min(np.max(np.abs(sg - t), axis=1)) for t in targets])
            res[a].append((sg.shape[0], float(np.mean(d <= 0.1)), float(np.mean(d))))
            line.append(f"{a}: K {sg.shape[0]:2d}, {np.mean(d <= 0.1):.2f}, {np.mean(d):.3f}")
        print(f"demonstration {i}: " + "; ".join(line), flush=True)
    print(f"\n{'alignment':9s} {'K':>5s} {'within 0.1 rad':>15s} {'mean distance [rad]':>20s}")
    for a, rows in res.items():
        v = np.array(rows)
        print(f"{a:9s} {v[:, 0].mean():5.1f} {100 * v[:, 1].mean():14.1f}% {v[:, 2].mean():20.4f}")


if __name__ == "__main__":
    main()
