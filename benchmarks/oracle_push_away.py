"""What the oracle target at confidence 1 does while a novice pushes away from it.

    python benchmarks/oracle_push_away.py [--novices 4] [--cycles 3] [--seed 2024]

For the study's first ``--novices`` novices (the study's master seed, its calibrated
population and its demonstrations), runs the ``bsc_oracle`` arm (the blender's target is the
subgoal the novice intends, at confidence 1, so p* = p_max = 0.8 throughout) under each reading
of eq. 10's blend space, and prints, over the assisted time:

- the share of the time the novice pushes a lever beyond the valve's dead band while the OEM is
  0 (its action points away from, or across, the intended subgoal: it aims past it);
- in those ticks, the share in which every pushed lever's blended command falls inside the dead
  band (the machine does not move at all), and the median of the blended command's velocity
  over the velocity the novice's own lever calls for (both through the valve map);
- per cycle: phases accepted because the machine held the novice, and timeouts.

Nothing is chosen from these figures: they describe the oracle bound.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout's sc_drake

import numpy as np  # noqa: E402

from sc_drake.machine.valve import lever_to_velocity  # noqa: E402
from sc_drake.sim.runs import TrialSpec, run_trial  # noqa: E402
from sc_drake.study.protocol import (  # noqa: E402
    StudyConfig,
    arm_scenario,
    arm_seed,
    demonstrate,
)
from sc_drake.study.settings import StudySettings  # noqa: E402

_V = np.vectorize(lever_to_velocity)


def push_away(logs: dict, deadband: float) -> tuple[float, float, float]:
    """(share of the assisted time pushing away with ω = 0, share of those ticks with nothing
    passing the dead band, median velocity ratio in them) from a trial's logs."""
    _, u_h = logs["operator_command"]
    _, u_b = logs["blended_command"]
    _, p = logs["blend_weight"]
    _, omega = logs["oem"]
    n = min(len(u_h), len(u_b), len(p), len(omega))
    u_h, u_b, p, omega = u_h[:n], u_b[:n], p[:n, 0], omega[:n, 0]
    assisted = p > 0
    pushed = np.abs(u_h) > deadband
    away = assisted & pushed.any(axis=1) & (omega == 0.0)
    if not away.any():
        return 0.0, float("nan"), float("nan")
    v_h = np.abs(_V(u_h[away], deadband))
    v_b = np.abs(_V(u_b[away], deadband))
    mask = pushed[away]
    still = np.all(~mask | (v_b == 0.0), axis=1)
    ratio = v_b[mask] / np.maximum(v_h[mask], 1e-12)
    return float(away.sum() / max(assisted.sum(), 1)), float(still.mean()), float(np.median(ratio))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--novices", type=int, default=4)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args()
    if args.novices < 1 or args.cycles < 1:
        print("oracle_push_away: --novices and --cycles must be >= 1", file=sys.stderr)
        return 2
    config = StudyConfig(StudySettings(n_operators=args.novices, seed=args.seed)).resolved()
    base = arm_scenario("bsc_oracle", config.scenario)
    deadband = config.scenario.hydraulics.dead_band[0]
    print(f"bsc_oracle, {args.novices} study novices x {args.cycles} cycles, seed {args.seed}")
    print("space     novice  push-away  all-closed  v_b/v_h  held/cycle  timeouts")
    for space in ("lever", "velocity"):
        shared = base.shared_control.variant(space, blend={"blend_space": space})
        scenario = dataclasses.replace(base, shared_control=shared)
        rows = []
        for i, (pop_seed, behaviour_seed, demo_seed) in enumerate(config.seeds()):
            skill = config.population.sample(pop_seed)
            _, model = demonstrate(
                config.scenario,
                demo_seed,
                config.settings.demo_cycles,
                config.identification,
                config.settings.demo_trench,
            )
            spec = TrialSpec(skill, arm_seed("bsc_oracle", behaviour_seed), args.cycles)
            r = run_trial(scenario, spec, model)
            share, closed, ratio = push_away(r.logs, deadband)
            held = sum(
                p.outcome == "accepted" and p.reason == "held"
                for c in r.operator_cycles
                for p in c.phases
            )
            n_cyc = max(len(r.operator_cycles), 1)
            timeouts = sum(c.outcome == "timeout" for c in r.operator_cycles)
            rows.append((share, closed, ratio))
            print(
                f"{space:9s} {i:6d}  {share:8.1%}  {closed:10.1%}  {ratio:7.3f}  "
                f"{held / n_cyc:10.2f}  {timeouts:8d}"
            )
        a = np.array(rows)
        print(
            f"{space:9s}   mean  {np.nanmean(a[:, 0]):8.1%}  {np.nanmean(a[:, 1]):10.1%}  "
            f"{np.nanmean(a[:, 2]):7.3f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
