"""Can the novices' bounds reach the paper's manual stage? The manual arm at corners of the
calibration's bounds.

    python benchmarks/tempo_corners.py [--novices 5] [--cycles 3] [--workers 2]

For each setting below, the manual arm (3 cycles) of the first ``--novices`` calibration
novices (the calibration's own seeds, never the evaluation study's), and the mean cycle time
and the mean sand per 3 cycles beside the paper's 45.53 ± 10.61 s and 3.78 ± 0.55 lb:

- ``centre``: every free parameter at the middle of its bounds;
- ``slow tempo``: the tempo values at their slow ends (longest revision interval and reversal
  pause, largest pause share and one-function share, smallest lever limit), the rest centred;
- ``slow, deep``: the slow tempo with the deepest cut and the slowest reactions and crossover;
- ``slow, deep, patient``: the same with the longest patience;
- ``fast tempo``: the tempo values at their fast ends, the rest centred; then with the deepest
  cut, and with the longest patience as well.

Each row also gives the bucket's peak fill per cycle (over its rated capacity) and the share
of that peak delivered to the truck (:func:`sc_drake.task.metrics.cycle_fill`).

Nothing is chosen from these figures: they say whether the bounds contain the paper's manual
stage, and what limits it if not.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake

import numpy as np  # noqa: E402

from sc_drake.machine.conventions import LB_PER_KG  # noqa: E402
from sc_drake.sim.runs import TrialSpec, run_trial  # noqa: E402
from sc_drake.study.calibrate import (  # noqa: E402
    PARAMETERS,
    CalibrationConfig,
    calibration_seeds,
    population_from,
)
from sc_drake.study.protocol import arm_scenario, arm_seed  # noqa: E402
from sc_drake.task.metrics import cycle_fill  # noqa: E402

SLOW_TEMPO = {
    "intermittent_period": "high",
    "reversal_pause": "high",
    "pause_share": "high",
    "single_function_share": "high",
    "lever_limit": "low",
}
FAST_TEMPO = {name: "low" if end == "high" else "high" for name, end in SLOW_TEMPO.items()}
DEEP = {"penetration": "high", "reaction_time": "high", "crossover_frequency": "low"}
SETTINGS = {
    "centre": {},
    "slow tempo": SLOW_TEMPO,
    "slow, deep": {**SLOW_TEMPO, **DEEP},
    "slow, deep, patient": {**SLOW_TEMPO, **DEEP, "patience": "high"},
    "fast tempo": FAST_TEMPO,
    "fast tempo, deep cut": {**FAST_TEMPO, "penetration": "high"},
    "fast tempo, deep cut, patient": {**FAST_TEMPO, "penetration": "high", "patience": "high"},
}


def values_of(corner: dict[str, str]) -> dict[str, float]:
    """Every free parameter at its centre, or at the end ``corner`` names."""
    out = {}
    for p in PARAMETERS:
        end = corner.get(p.name)
        out[p.name] = p.high if end == "high" else p.low if end == "low" else 0.5 * (p.low + p.high)
    return out


def run_one(label: str, pop_seed: int, behaviour_seed: int, cycles: int) -> dict:
    """One calibration novice of setting ``label`` in the manual arm (a Dask task)."""
    config = CalibrationConfig()
    scenario = arm_scenario("manual", config.scenario())
    pop = population_from(values_of(SETTINGS[label]))
    r = run_trial(
        scenario, TrialSpec(pop.sample(pop_seed), arm_seed("manual", behaviour_seed), cycles)
    )
    return {
        "times": [c.cycle_time for c in r.cycles],
        "sand": sum(c.dirt_kg for c in r.cycles) * LB_PER_KG * 3 / cycles,
        "done": sum(o.outcome == "completed" for o in r.operator_cycles),
        "fills": [
            (f.peak_fill, f.delivered_share) for f in cycle_fill(r.logs, scenario.soil.capacity)
        ],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--novices", type=int, default=5)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from sc_drake.study.cluster import dask_client

    seeds = calibration_seeds(args.novices, CalibrationConfig().seed)
    jobs = [(label, ps, bs) for label in SETTINGS for ps, bs, _ in seeds]
    with dask_client(args.workers) as client:
        futures = [client.submit(run_one, *job, args.cycles, pure=False) for job in jobs]
        results = client.gather(futures)
    print(
        "| setting | cycle time s (mean over novices) | sand lb per 3 cycles | completed | "
        "peak fill | delivered share |"
    )
    print("|---|---|---|---|---|---|")
    for label in SETTINGS:
        rows = [r for (lab, _, _), r in zip(jobs, results, strict=True) if lab == label]
        times = [t for r in rows for t in r["times"]]
        fill, share = np.mean([f for r in rows for f in r["fills"]], axis=0)
        done = sum(r["done"] for r in rows)
        print(
            f"| {label} | {np.mean(times):.1f} | {np.mean([r['sand'] for r in rows]):.2f} | "
            f"{done}/{args.cycles * len(rows)} | {100 * fill:.1f} % | {100 * share:.1f} % |"
        )
    print("paper: 45.53 +/- 10.61 s per cycle, 3.78 +/- 0.55 lb per 3 cycles")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
