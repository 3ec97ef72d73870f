"""The demonstrators' bucket fill and delivery per cycle, beside the handbook's fill factors.

    python benchmarks/demonstrator.py [--seeds 0,1,2,3,4] [--cycles 3] [--trench deepening]

For each demonstrator of the study (``skilled``: a fixed 0.03 m cut; ``skilled_practice``: the
cut that fills the bucket at the sand fill factor, carried curled) and each seed, a manual
demonstration of ``--cycles`` cycles on the study's trench, and per cycle:

- the peak fill: the largest bucket content over the rated heaped capacity. The handbook range
  for fine, free-flowing material is 95–100 % (Caterpillar), 100–110 % for easy digging
  (Komatsu);
- the delivered share: the truck load gained in the cycle over that peak;
- the cycle time, and the number of subgoals identified from the demonstration.

Nothing is chosen from these figures; they check the demonstrators against their sources.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake

import numpy as np  # noqa: E402

from sc_drake.sim.scenario import Scenario  # noqa: E402
from sc_drake.study.protocol import demonstrate  # noqa: E402
from sc_drake.study.settings import DEMONSTRATORS  # noqa: E402
from sc_drake.task.metrics import cycle_fill  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--trench", choices=("deepening", "reset"), default="deepening")
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    print("| demonstrator | seed | cycle | peak fill | delivered share | cycle time s | K |")
    print("|---|---|---|---|---|---|---|")
    summary = {}
    for name in DEMONSTRATORS:
        scenario = Scenario()
        fills, shares = [], []
        for seed in seeds:
            demo, model = demonstrate(
                scenario, seed, args.cycles, trench=args.trench, demonstrator_spec=name
            )
            capacity = scenario.soil.capacity
            rows = cycle_fill(demo.logs, capacity)
            for row, c in zip(rows, demo.cycles, strict=False):
                fills.append(row.peak_fill)
                shares.append(row.delivered_share)
                print(
                    f"| {name} | {seed} | {row.cycle + 1} | {100 * row.peak_fill:.1f} % | "
                    f"{100 * row.delivered_share:.1f} % | {c.cycle_time:.1f} | "
                    f"{model.n_subgoals} |"
                )
        summary[name] = (np.array(fills), np.array(shares))
    print("\n| demonstrator | cycles | peak fill mean (min–max) | delivered share mean (min–max) |")
    print("|---|---|---|---|")
    for name, (f, s) in summary.items():
        print(
            f"| {name} | {f.size} | {100 * f.mean():.1f} % ({100 * f.min():.1f}–"
            f"{100 * f.max():.1f}) | {100 * s.mean():.1f} % ({100 * s.min():.1f}–"
            f"{100 * s.max():.1f}) |"
        )
    print("handbook fill factor: 95-100 % fine material (Caterpillar); 100-110 % easy (Komatsu)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
