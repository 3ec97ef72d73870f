"""Prediction quality of the intent predictor on the virtual study's novices, before and after.

    python benchmarks/prediction.py [--operators 10] [--cycles 9] [--workers 2]
                                    [--presets paper tuned] [--intents before after]
                                    [--population hand|calibrated|FILE] [--seed 2024]

For each operator of the study (its seeds from
:func:`~sc_drake.study.protocol.operator_seeds`, as in
:func:`sc_drake.study.protocol.run_operator`): the study's skilled 3-cycle demonstration (its
demonstrator) identified with ``TASK_IDENTIFICATION``, then the novice's ``bsc`` and ``bsc_sa``
trials of ``--cycles``
cycles, both with the behaviour seed + 1 as in the study, once with the intent settings of
"before" (``TASK_INTENT``) and once with those of "after" (``PAPER_INTENT``), everything else
from the preset; ``--intents`` adds "retuned" (``RETUNED_INTENT`` below, a candidate that is not
part of any preset). The novices come from ``--population`` (default ``hand``, the hand-set ranges;
``calibrated`` is the study's default population). ``--seed`` is the study's master seed
(default 2024, the study's own); another seed gives operators disjoint from the study's, on
which settings can be chosen without looking at the study's novices. Printed per preset,
intent setting and mode:

- **match**: the share of the assisted time (ticks with p* > 0) in which the predicted target
  is the operator's intended subgoal (:func:`sc_drake.task.metrics.assistance_shares`, against the
  identified, nominal subgoal set), as the mean over operators and pooled over all their ticks;
- **changes per cycle** (:func:`sc_drake.task.metrics.target_changes`): the mean over operators of
  (changes / cycles), the largest count in any one cycle, and that largest count over K;
- **K**: the number of identified subgoals (min–max over operators).

The target is at most 2 K changes in every cycle (the match has no target: the study's oracle
arms measure what its misses cost, ``sc-drake study --arms oracle``). Each operator is
one Dask task on a local cluster of ``--workers`` processes (one thread each); results are put
back in operator order, so the numbers do not depend on the number of workers.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass, fields

import numpy as np

from sc_drake.control.presets import PAPER_INTENT, TASK_INTENT, preset
from sc_drake.study.protocol import operator_seeds
from sc_drake.study.settings import StudySettings

MODES = ("bsc", "bsc_sa")
#: A candidate for the ``paper`` preset's intent, re-examined on the calibrated novices by
#: replaying the pure predictor over their logged ``bsc`` trials (docs/prediction.md): no
#: near radius (``PAPER_INTENT`` uses 0.06) and a sharper direction likelihood (κ_d 8, not 4).
RETUNED_INTENT = dataclasses.replace(PAPER_INTENT, near_radius=0.0, direction_kappa=8.0)
ALL_INTENTS = {"before": TASK_INTENT, "after": PAPER_INTENT, "retuned": RETUNED_INTENT}
INTENTS = {k: ALL_INTENTS[k] for k in ("before", "after")}


@dataclass
class TrialFigures:
    """One trial's prediction figures."""

    matched: int  # assisted ticks with predicted target = intended subgoal
    active: int  # assisted ticks (p* > 0, operator with a goal)
    changes: int  # ticks where the target changed
    cycles: int  # operator cycles
    max_per_cycle: int  # largest number of changes in one cycle
    k: int  # number of subgoals
    wall: float  # s


def trial_figures(trial, subgoals: np.ndarray, wall: float) -> TrialFigures:
    """The figures of one assisted trial (its logs, against the nominal subgoals)."""
    from sc_drake.task.metrics import assistance_shares, target_changes

    shares = assistance_shares(trial.logs, subgoals)
    ch = target_changes(trial.logs["target_index"][1], trial.logs["operator_cycle"][1])
    return TrialFigures(
        matched=int(round(shares.target_match * shares.n_active)),
        active=shares.n_active,
        changes=ch.total,
        cycles=ch.n_cycles,
        max_per_cycle=ch.max_per_cycle,
        k=int(subgoals.shape[0]),
        wall=wall,
    )


def measure_operator(
    index: int,
    configs: list[tuple[str, str, object]],
    cycles: int,
    n_operators: int,
    population: str = "hand",
    seed: int = StudySettings.seed,
) -> dict[tuple[str, str, str], TrialFigures]:
    """One operator: demonstration, identification, then both modes for every config.

    ``configs``: (preset name, intent label, SharedControlConfig); ``population``: a
    population spec of :func:`sc_drake.study.population.resolve_population`; ``seed``: the
    study's master seed. Deterministic.
    """
    from sc_drake.operators.params import novice
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.sim.scenario import Scenario
    from sc_drake.study.population import resolve_population
    from sc_drake.study.protocol import TASK_IDENTIFICATION, demonstrate

    pop_seed, behaviour_seed, demo_seed = operator_seeds(seed, n_operators)[index]
    skill = novice(pop_seed, resolve_population(population)[0])
    # the study's demonstration (its demonstrator, skilled_practice by default)
    _, model = demonstrate(Scenario(mode="manual"), demo_seed, 3, TASK_IDENTIFICATION)
    out = {}
    for preset_name, label, shared in configs:
        for mode in MODES:
            wall = time.perf_counter()
            scenario = Scenario(mode=mode, shared_control=shared)
            trial = run_trial(scenario, TrialSpec(skill, behaviour_seed + 1, cycles), model)
            out[(preset_name, label, mode)] = trial_figures(
                trial, model.subgoals, time.perf_counter() - wall
            )
    return out


def configs_for(presets: list[str], intents: dict | None = None) -> list[tuple[str, str, object]]:
    """(preset, intent label, SharedControlConfig) for every preset and intent setting: the
    preset with the intent fields that differ from its own overridden."""
    from sc_drake.sim.scenario import SharedControlConfig

    intents = INTENTS if intents is None else intents
    out = []
    for name in presets:
        base = preset(name)
        for label, intent in intents.items():
            changes = {
                f.name: getattr(intent, f.name)
                for f in fields(intent)
                if getattr(intent, f.name) != getattr(base.intent, f.name)
            }
            out.append((name, label, SharedControlConfig(preset=name, intent=changes)))
    return out


def run_all(
    configs,
    operators: int,
    cycles: int,
    workers: int,
    population: str = "hand",
    seed: int = StudySettings.seed,
) -> list[dict]:
    """Every operator's figures, in operator order."""
    if workers <= 1:
        return [
            measure_operator(i, configs, cycles, operators, population, seed)
            for i in range(operators)
        ]
    from sc_drake.study.cluster import dask_client

    with dask_client(workers) as client:
        futures = [
            client.submit(
                measure_operator,
                i,
                configs,
                cycles,
                operators,
                population,
                seed,
                key=f"prediction-{i}",
                pure=False,
            )
            for i in range(operators)
        ]
        return [f.result() for f in futures]


def summarize(results: list[dict], key: tuple[str, str, str]) -> dict:
    """Mean and pooled match, changes per cycle (mean, max, max / K) and K over operators."""
    figs = [r[key] for r in results]
    matches = [f.matched / f.active for f in figs if f.active > 0]
    return {
        "match_mean": 100.0 * float(np.mean(matches)) if matches else float("nan"),
        "match_pooled": 100.0 * sum(f.matched for f in figs) / max(sum(f.active for f in figs), 1),
        "changes_mean": float(np.mean([f.changes / f.cycles for f in figs])),
        "changes_max": max(f.max_per_cycle for f in figs),
        "changes_max_over_k": max(f.max_per_cycle / f.k for f in figs),
        "k_min": min(f.k for f in figs),
        "k_max": max(f.k for f in figs),
        "wall": sum(f.wall for f in figs),
    }


def format_table(results: list[dict], configs) -> str:
    head = (
        f"{'preset':7} {'intent':7} {'mode':7} {'match mean %':>12} {'pooled %':>9} "
        f"{'chg/cycle':>9} {'max/cycle':>9} {'max/K':>6} {'K':>6}"
    )
    lines = [head, "-" * len(head)]
    for preset_name, label, _ in configs:
        for mode in MODES:
            s = summarize(results, (preset_name, label, mode))
            lines.append(
                f"{preset_name:7} {label:7} {mode:7} {s['match_mean']:12.1f} "
                f"{s['match_pooled']:9.1f} {s['changes_mean']:9.1f} {s['changes_max']:9d} "
                f"{s['changes_max_over_k']:6.2f} {s['k_min']:>3}-{s['k_max']:<2}"
            )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--operators", type=int, default=10, help="novice operators (default 10)")
    ap.add_argument("--cycles", type=int, default=9, help="cycles per assisted trial (default 9)")
    ap.add_argument("--workers", type=int, default=2, help="Dask worker processes (default 2)")
    ap.add_argument(
        "--presets", nargs="+", default=["paper", "tuned"], help="presets (default paper tuned)"
    )
    ap.add_argument(
        "--intents",
        nargs="+",
        default=list(INTENTS),
        choices=list(ALL_INTENTS),
        help="intent settings (default before after)",
    )
    ap.add_argument(
        "--population",
        default="hand",
        help="novice population: hand (default), calibrated (the study's default) or a FILE",
    )
    ap.add_argument(
        "--seed",
        type=int,
        default=StudySettings.seed,
        help=f"the study's master seed (default {StudySettings.seed}, the study's)",
    )
    args = ap.parse_args()
    if args.operators < 1 or args.cycles < 1 or args.workers < 1:
        ap.error("--operators, --cycles and --workers must be >= 1")
    if args.seed < 0:
        ap.error(f"--seed must be >= 0, got {args.seed}")
    from sc_drake.study.population import resolve_population

    try:
        resolve_population(args.population)
    except ValueError as exc:
        ap.error(f"--population: {exc}")
    configs = configs_for(args.presets, {k: ALL_INTENTS[k] for k in args.intents})
    wall = time.perf_counter()
    results = run_all(
        configs, args.operators, args.cycles, args.workers, args.population, args.seed
    )
    wall = time.perf_counter() - wall
    print(
        f"{args.operators} operators x {args.cycles} cycles, population {args.population}, "
        f"seed {args.seed}; "
        f"before = TASK_INTENT, after = PAPER_INTENT, retuned = RETUNED_INTENT; "
        f"target: max/K <= 2 (the match is reported, with no target)"
    )
    print(format_table(results, configs))
    print(f"\nwall {wall:.0f} s with {args.workers} worker(s)")


if __name__ == "__main__":
    main()
