"""K and the phase targets kept, on the study's own demonstrations, for recurrent-rule settings.

    python benchmarks/study_demo_subgoals.py [--operators 10] [--seed 2024]
        [--setting "min_recurrence=0.9,rest_recurrence=0.6,min_dwell=0.5"] ...
        [--cache benchmarks_out/study_demos.pkl]

Each demonstration is the study's DSt (:func:`sc_drake.study.protocol.demonstrate` with the
default study's scenario, demonstration seeds, cycles, trench and demonstrator), identified
with the study's ``TASK_IDENTIFICATION`` whose ``RecurrenceParams`` get the fields of each
``--setting`` (the first row is always the code's defaults). Per demonstration and setting it
prints K and, for each of the 7 phases, the distance (rad, largest joint error) from the
demonstrator's mean target of that phase to the nearest subgoal; a phase is kept when that
distance is at most 0.15 rad. ``swing_to_truck`` is the carry pose over the truck. A product
check: no setting is chosen on these demonstrations. The simulated demonstrations are cached
in ``--cache`` (delete it to simulate again).
"""

from __future__ import annotations

import argparse
import dataclasses
import pickle
from pathlib import Path

import numpy as np

from sc_drake.operators.plan import PHASES
from sc_drake.study.protocol import (
    TASK_IDENTIFICATION,
    StudyConfig,
    demonstrate,
    identify_from_trial,
)
from sc_drake.study.settings import StudySettings

#: A phase is kept when a subgoal lies within this distance of its mean target, rad (half the
#: least distance between two synthetic true subgoals, the quality benchmark's 0.15 rad).
KEPT_RAD = 0.15


def _setting(spec: str) -> dict[str, float | str | None]:
    """``RecurrenceParams`` fields of ``--setting`` (``None``, numbers, or text)."""
    from identification_quality import parse_recurrence

    return parse_recurrence(spec)


def _distance(subgoals: np.ndarray, targets: list) -> float:
    """Largest joint error (rad) from the mean of ``targets`` to the nearest subgoal."""
    if not targets:
        return float("nan")
    return float(np.min(np.max(np.abs(subgoals - np.mean(targets, axis=0)), axis=1)))


def _demos(n: int, seed: int, cache: Path) -> list:
    if cache.exists():
        stored = pickle.loads(cache.read_bytes())
        if stored["seed"] == seed and len(stored["demos"]) >= n:
            return stored["demos"][:n]
    settings = StudySettings(n_operators=n, seed=seed, population="hand")
    cfg = StudyConfig(settings).resolved()
    s = cfg.settings
    demos = []
    for i, (_, _, demo_seed) in enumerate(cfg.seeds()):
        trial, model = demonstrate(
            cfg.scenario, demo_seed, s.demo_cycles, cfg.identification, s.demo_trench,
            s.demonstrator,
        )  # fmt: skip
        print(f"simulated demonstration {i} (seed {demo_seed}): K = {model.n_subgoals}", flush=True)
        demos.append(trial)
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_bytes(pickle.dumps({"seed": seed, "demos": demos}))
    return demos


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--setting", action="append", default=[])
    ap.add_argument("--cache", default="benchmarks_out/study_demos.pkl")
    args = ap.parse_args()
    demos = _demos(args.operators, args.seed, Path(args.cache))
    settings = [""] + args.setting
    for spec in settings:
        rec = dataclasses.replace(TASK_IDENTIFICATION.recurrence, **_setting(spec))
        params = dataclasses.replace(TASK_IDENTIFICATION, recurrence=rec)
        ks, lost = [], []
        print(f"\nsetting: {spec or 'defaults'}")
        print("   demo | K | " + " | ".join(PHASES) + " | kept as")
        for i, demo in enumerate(demos):
            model = identify_from_trial(demo, params)
            sg = model.subgoals
            recs = demo.operator_cycles
            d = [_distance(sg, [r.targets[ph] for r in recs if ph in r.targets]) for ph in PHASES]
            why = model.params["recurrence_result"].get("decided_by_cluster", [])
            kept = [w for w in why if w in ("recurs", "rests", "recurs and rests")]
            tiers = ", ".join(f"{kept.count(w)} {w}" for w in dict.fromkeys(kept))
            ks.append(sg.shape[0])
            lost.append([ph for ph, v in zip(PHASES, d, strict=True) if v > KEPT_RAD])
            cells = " | ".join(f"{v:.3f}" for v in d)
            print(f"   {i} | {sg.shape[0]} | {cells} | {tiers}", flush=True)
        missing = sum(bool(x) for x in lost)
        print(f"   K: {', '.join(map(str, ks))}; demonstrations losing a phase: {missing}")
        for i, x in enumerate(lost):
            if x:
                print(f"     demonstration {i}: no subgoal within {KEPT_RAD} rad of {x}")


if __name__ == "__main__":
    main()
