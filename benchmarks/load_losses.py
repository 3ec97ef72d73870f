"""Where a novice's bucket load is lost: the load that leaves the bucket without reaching the
truck, per operator phase, at one setting of the calibration's bounds (manual arm).

    python benchmarks/load_losses.py ["fast tempo, deep cut, patient"] [--novices 3] [--cycles 3]

The setting is one of ``benchmarks/tempo_corners.py``'s. For each of the first ``--novices``
calibration novices (the calibration's own seeds), every logged step in which the bucket's
content falls by more than the truck's rises counts the difference as lost in the phase the
operator was in. Prints each novice's sand per cycle and peak fill / delivered share, then
per phase the load taken into the bucket and the load lost, in buckets (rated capacities),
and the lost load's share of all that was lost.

Nothing is chosen from these figures: they say where the load goes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake
sys.path.insert(0, str(_HERE))

import numpy as np  # noqa: E402
from tempo_corners import SETTINGS, values_of  # noqa: E402

from sc_drake.operators.plan import PHASES  # noqa: E402
from sc_drake.sim.runs import TrialSpec, run_trial  # noqa: E402
from sc_drake.study.calibrate import (  # noqa: E402
    CalibrationConfig,
    calibration_seeds,
    population_from,
)
from sc_drake.study.protocol import arm_scenario, arm_seed  # noqa: E402
from sc_drake.task.metrics import cycle_fill  # noqa: E402

#: Label of samples whose phase index is not one of PHASES (between cycles).
OTHER = "between cycles"


def per_phase(logs: dict) -> tuple[dict[str, float], dict[str, float]]:
    """(lost, gained) per phase, m³, from a trial's ``bucket_load``, ``truck_load`` and
    ``operator_phase`` logs (each (t (N,), values (N, 1))): lost is a fall of the bucket's
    content not matched by a rise of the truck's, gained a rise of the bucket's content."""
    _, bucket = logs["bucket_load"]
    _, truck = logs["truck_load"]
    _, phase = logs["operator_phase"]
    n = min(len(bucket), len(truck), len(phase))
    bucket, truck, phase = bucket[:n, 0], truck[:n, 0], phase[:n, 0]
    d_bucket, d_truck = np.diff(bucket), np.diff(truck)
    lost = np.where(d_bucket < 0, np.clip(-d_bucket - d_truck, 0.0, None), 0.0)
    gained = np.clip(d_bucket, 0.0, None)
    out_lost = dict.fromkeys((*PHASES, OTHER), 0.0)
    out_gained = dict.fromkeys((*PHASES, OTHER), 0.0)
    for k, lo, ga in zip(phase[:-1], lost, gained, strict=True):
        if np.isfinite(k):
            name = PHASES[int(k)] if 0 <= int(k) < len(PHASES) else OTHER
            out_lost[name] += float(lo)
            out_gained[name] += float(ga)
    return out_lost, out_gained


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("setting", nargs="?", default="fast tempo, deep cut, patient")
    ap.add_argument("--novices", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=3)
    args = ap.parse_args()
    if args.setting not in SETTINGS:
        print(f"load_losses: setting must be one of {', '.join(SETTINGS)}", file=sys.stderr)
        return 2
    config = CalibrationConfig()
    scenario = arm_scenario("manual", config.scenario())
    capacity = scenario.soil.capacity
    pop = population_from(values_of(SETTINGS[args.setting]))
    total = dict.fromkeys((*PHASES, OTHER), 0.0)
    taken = dict.fromkeys((*PHASES, OTHER), 0.0)
    for pop_seed, behaviour_seed, _ in calibration_seeds(args.novices, config.seed):
        spec = TrialSpec(pop.sample(pop_seed), arm_seed("manual", behaviour_seed), args.cycles)
        r = run_trial(scenario, spec)
        fills = [f"{f.peak_fill:.2f}/{f.delivered_share:.2f}" for f in cycle_fill(r.logs, capacity)]
        print(
            f"novice {pop_seed}: sand kg {[round(c.dirt_kg, 3) for c in r.cycles]}, "
            f"peak fill / delivered share {fills}"
        )
        lost, gained = per_phase(r.logs)
        for name in total:
            total[name] += lost[name]
            taken[name] += gained[name]
    lost = sum(total.values())
    print(f"{args.setting}: load taken in and lost per phase, in buckets (share of all lost)")
    for name, amount in total.items():
        share = 100 * amount / lost if lost > 0 else 0.0
        print(
            f"  {name:15s} taken in {taken[name] / capacity:6.2f}   "
            f"lost {amount / capacity:6.2f} ({share:5.1f} %)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
