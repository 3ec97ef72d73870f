"""Replay the pure intent predictor over logged ``bsc`` trials of the study's novices.

    python benchmarks/prediction_replay.py [--operators 10] [--population calibrated]
        [--seed 2024] [--workers 2] [--logs FILE.pkl] '{}' '{"near_radius": 0.0}' ...

Each positional argument is a JSON object of ``IntentParams`` fields that replace those of the
``paper`` preset's intent (``{}``: the preset itself). The first run simulates, for every
operator of the study (``StudyConfig`` seeds, as in :func:`sc_drake.study.protocol.run_operator`),
the study's skilled 3-cycle demonstration (its demonstrator, ``skilled_practice`` by
default), its identification and the novice's 9-cycle ``bsc`` trial
under the ``paper`` preset, and keeps the logs in ``--logs`` (default
``prediction_replay_<population>_<operators>[_seed<seed>].pkl`` in the working directory);
later runs with the same file only replay. ``--seed`` is the study's master seed (default
2024, the study's own); another seed gives a development set of operators disjoint from the
study's, so that a setting can be chosen on one set and measured on the other.

The replay feeds :class:`~sc_drake.control.intent.TransitionDirectionPredictor` the logged pose
and operator command of the tick before (what the predictor system reads), so the preset's own
settings reproduce the logged target tick for tick. Other settings are an approximation: in
closed loop the assistance would change the trajectory. Printed per setting:

- **match**: share of the assisted time (logged p* > 0) in which the replayed target is the
  operator's intended subgoal (the subgoal nearest to the goal it pursues), pooled over the
  operators and as their mean;
- **move**: the match over the assisted ticks in which the operator moves a lever (max |u_h|
  ≥ 0.3), as the mean over the operators; **lag**: the median over the operators of each one's
  median lag from its first lever motion after a change of goal to the first matching tick
  (:func:`sc_drake.task.metrics.prediction_measures`);
- **changes per cycle** of the replayed target, and per cycle over K (**/K**);
- **misses**, as shares of the assisted time: *late* (the target is a subgoal the operator
  intended in the 2 s before), *early* (one it intends in the 2 s after), *near-duplicate*
  (a subgoal within 0.1 of the range of the intended one) and *other*; and, overlapping with
  those, *ambig*: the misses on ticks where the intended subgoal is ambiguous (below).

Once per run it also prints, on the same ticks:

- what a predictor that always knew the intended subgoal, but 0.5 s or 1 s late, would score;
- what one would score that learned each new intended subgoal at the first tick on which the
  operator's command shows motion (``max |u_h| ≥ 0.3``, above the lever noise of a novice at
  rest), i.e. with no delay beyond the operator's own reaction;
- the share of the assisted time in which the intended subgoal is ambiguous: the operator's
  goal is as close, within 0.02, to a second subgoal as to the nearest one (range-normalised
  Euclidean distances, those that define the intended subgoal).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pickle
import time
from pathlib import Path

import numpy as np

from sc_drake.study.protocol import StudyConfig
from sc_drake.study.settings import StudySettings

LOGS = ("state", "operator_command", "blend_weight", "operator_intended_target")
#: Lever deflection (normalised) taken as the operator's first motion toward a new goal: above
#: the lever noise of a novice at rest (novices' σ₀ 0.04–0.06; peaks near 0.2 in the logs).
ONSET_LEVER = 0.3
#: Two subgoals are equally near the operator's goal when their distances differ by less than
#: this (range-normalised Euclidean distance; 0.02 of the boom's range is 2°).
AMBIGUOUS_GAP = 0.02


def simulate(index: int, n_operators: int, population: str, seed: int = StudySettings.seed) -> dict:
    """Demonstration, identification and the ``bsc`` trial of one study operator (master seed
    ``seed``)."""
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.study.protocol import arm_scenario, demonstrate

    settings = StudySettings(n_operators=n_operators, seed=seed, population=population)
    cfg = StudyConfig(settings).resolved()
    pop_seed, behaviour_seed, demo_seed = cfg.seeds()[index]
    # the study's demonstration: its demonstrator, trench and identification
    _, model = demonstrate(
        cfg.scenario, demo_seed, settings.demo_cycles, cfg.identification, settings.demo_trench
    )
    trial = run_trial(
        arm_scenario("bsc", cfg.scenario),
        TrialSpec(cfg.population.sample(pop_seed), behaviour_seed + 1, settings.assisted_cycles),
        model,
    )
    return {
        "model": model.to_json(),
        "logs": {k: trial.logs[k] for k in LOGS},
        "target_index": trial.logs["target_index"],
        "cycles": len(trial.cycles),
        "period": cfg.scenario.control_period,
    }


def replay(rec: dict, params) -> np.ndarray:
    """The predictor's target at every logged tick, (N,) subgoal indices."""
    from sc_drake.control.intent import TransitionDirectionPredictor
    from sc_drake.control.subgoals import SubgoalSet
    from sc_drake.identification.model import SubgoalModel

    subgoals = SubgoalSet.from_any(SubgoalModel.from_json(rec["model"]))
    predictor = TransitionDirectionPredictor(params)
    _, x = rec["logs"]["state"]
    _, u = rec["logs"]["operator_command"]
    state = predictor.initial_state(subgoals)
    out = np.empty(len(x), dtype=int)
    conf = np.empty(len(x))
    for i in range(len(x)):
        j = max(i - 1, 0)  # the predictor reads the pose and command of the tick before
        state = predictor.update(
            state, x[j, :4], np.clip(u[j], -1.0, 1.0), subgoals, False, rec["period"]
        )
        out[i] = state.target_index
        conf[i] = state.confidence
    return out, conf


#: Confidence bins of the calibration table (lower edges; the last bin is [0.9, 1]).
CONFIDENCE_BINS = (0.0, 0.5, 0.6, 0.7, 0.8, 0.9)


def confidence_table(rec: dict, target: np.ndarray, conf: np.ndarray) -> np.ndarray:
    """(ticks, hits) per confidence bin, (len(CONFIDENCE_BINS), 2), over the ticks on which
    the operator has a goal: a hit is a target equal to the intended subgoal."""
    from sc_drake.identification.model import SubgoalModel
    from sc_drake.task.metrics import nearest_subgoal

    subgoals = SubgoalModel.from_json(rec["model"]).subgoals
    _, goal = rec["logs"]["operator_intended_target"]
    n = min(len(target), len(goal))
    has = np.all(np.isfinite(goal[:n]), axis=1)
    intended = nearest_subgoal(subgoals, goal[:n][has])
    hit = target[:n][has] == intended
    b = np.searchsorted(CONFIDENCE_BINS, conf[:n][has], side="right") - 1
    out = np.zeros((len(CONFIDENCE_BINS), 2))
    for k in range(len(CONFIDENCE_BINS)):
        out[k] = (np.sum(b == k), np.sum(hit[b == k]))
    return out


def figures(rec: dict, target: np.ndarray) -> dict:
    """Matched, assisted and missed tick counts of one replayed trial (see the docstring)."""
    from sc_drake.identification.model import SubgoalModel
    from sc_drake.machine.cylinders import JOINT_RANGE
    from sc_drake.task.metrics import nearest_subgoal

    subgoals = SubgoalModel.from_json(rec["model"]).subgoals
    _, p = rec["logs"]["blend_weight"]
    _, goal = rec["logs"]["operator_intended_target"]
    n = min(len(target), len(p), len(goal))
    target, p, goal = target[:n], p[:n, 0], goal[:n]
    has_goal = np.all(np.isfinite(goal), axis=1)
    intended = np.full(n, -1)
    intended[has_goal] = nearest_subgoal(subgoals, goal[has_goal])
    assisted = has_goal & (p > 1e-9)
    miss = np.flatnonzero(assisted & (target != intended))
    w = int(round(2.0 / rec["period"]))
    gap = np.abs((subgoals[:, None] - subgoals[None]) / JOINT_RANGE).max(axis=2)
    late = early = dup = 0
    for i in miss:
        if target[i] in intended[max(0, i - w) : i]:
            late += 1
        elif target[i] in intended[i + 1 : i + 1 + w]:
            early += 1
        elif gap[target[i], intended[i]] < 0.1:
            dup += 1
    # learns each new intended subgoal at the first tick the command shows motion (it reads
    # the tick before, as the predictor does)
    _, u = rec["logs"]["operator_command"]
    moving = np.abs(u[:n]).max(axis=1) >= ONSET_LEVER
    onset = np.empty(n, dtype=int)
    known = intended[0]
    for i in range(n):
        j = max(i - 1, 0)
        if moving[j] or known < 0:
            known = intended[j]
        onset[i] = known
    # distances as in nearest_subgoal (the intended subgoal's definition)
    d = np.sort(np.linalg.norm((goal[assisted][:, None] - subgoals[None]) / JOINT_RANGE, axis=2), 1)
    tie = np.zeros(n, dtype=bool)
    if len(subgoals) > 1:
        tie[assisted] = d[:, 1] - d[:, 0] < AMBIGUOUS_GAP
    late_by = {}
    for delay in (0.5, 1.0):
        lag = int(round(delay / rec["period"]))
        late_by[delay] = int(np.sum(assisted[lag:] & (intended[:-lag] == intended[lag:])))
    from sc_drake.task.metrics import prediction_measures

    logs = dict(rec["logs"])
    logs["target_index"] = (logs["blend_weight"][0][:n], target[:n, None].astype(float))
    pm = prediction_measures(logs, subgoals)
    return {
        "moving_match": pm.moving_match,
        "median_lag": pm.median_lag,
        "changes_per_k": int(np.sum(target[1:] != target[:-1]))
        / max(rec["cycles"], 1)
        / len(subgoals),
        "oracle_0.5": late_by[0.5],
        "oracle_1.0": late_by[1.0],
        "oracle_onset": int(np.sum(assisted & (onset == intended))),
        "ambiguous": int(tie.sum()),
        "missed_ambiguous": int(np.sum(tie[miss])),
        "assisted": int(assisted.sum()),
        "matched": int(assisted.sum() - len(miss)),
        "late": late,
        "early": early,
        "dup": dup,
        "other": len(miss) - late - early - dup,
        "changes": int(np.sum(target[1:] != target[:-1])),
        "cycles": rec["cycles"],
    }


def evaluate(recs: list[dict], changes: dict) -> dict:
    """Pooled figures of one setting over every operator."""
    from sc_drake.control.presets import preset

    params = dataclasses.replace(preset("paper").intent, **changes)
    per, table = [], np.zeros((len(CONFIDENCE_BINS), 2))
    for rec in recs:
        target, conf = replay(rec, params)
        per.append(figures(rec, target))
        table += confidence_table(rec, target, conf)
    total = {k: sum(f[k] for f in per) for k in per[0]}
    total["mean_match"] = float(np.mean([f["matched"] / max(f["assisted"], 1) for f in per]))
    total["moving_match"] = float(np.nanmean([f["moving_match"] for f in per]))
    total["median_lag"] = float(np.nanmedian([f["median_lag"] for f in per]))
    total["changes_per_k"] = float(np.mean([f["changes_per_k"] for f in per]))
    total["confidence_table"] = table.tolist()
    total["ticks"] = float(table[:, 0].sum())
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("settings", nargs="*", default=["{}"], help="JSON IntentParams overrides")
    ap.add_argument("--operators", type=int, default=10, help="study operators (default 10)")
    ap.add_argument("--population", default="calibrated", help="hand, calibrated or a FILE")
    ap.add_argument(
        "--seed",
        type=int,
        default=StudySettings.seed,
        help=f"master seed (default {StudySettings.seed}, the study's)",
    )
    ap.add_argument("--workers", type=int, default=2, help="Dask worker processes (default 2)")
    ap.add_argument("--logs", type=Path, default=None, help="cache of the simulated logs (.pkl)")
    args = ap.parse_args()
    if args.operators < 1 or args.workers < 1:
        ap.error("--operators and --workers must be >= 1")
    if args.seed < 0:
        ap.error(f"--seed must be >= 0, got {args.seed}")
    try:
        settings = [json.loads(s) for s in args.settings]
    except json.JSONDecodeError as exc:
        ap.error(f"settings: not JSON ({exc})")
    if not all(isinstance(s, dict) for s in settings):
        ap.error("settings: each must be a JSON object of IntentParams fields")
    from sc_drake.control.params import IntentParams
    from sc_drake.control.presets import preset

    names = {f.name for f in dataclasses.fields(IntentParams)}
    for s in settings:
        if set(s) - names:
            ap.error(f"settings: unknown IntentParams fields {sorted(set(s) - names)}")
        try:
            dataclasses.replace(preset("paper").intent, **s)
        except (TypeError, ValueError) as exc:
            ap.error(f"settings: {json.dumps(s)}: {exc}")
    tag = "" if args.seed == StudySettings.seed else f"_seed{args.seed}"
    logs = args.logs or Path(
        f"prediction_replay_{Path(args.population).stem}_{args.operators}{tag}.pkl"
    )

    from sc_drake.study.cluster import dask_client

    wall = time.perf_counter()
    with dask_client(args.workers) as client:
        if logs.is_file():
            recs = pickle.loads(logs.read_bytes())
        else:
            futures = [
                client.submit(simulate, i, args.operators, args.population, args.seed, pure=False)
                for i in range(args.operators)
            ]
            recs = [f.result() for f in futures]
            logs.write_bytes(pickle.dumps(recs))
            print(f"simulated {args.operators} operators in {time.perf_counter() - wall:.0f} s")
        scattered = client.scatter(recs, broadcast=True)
        futures = [client.submit(evaluate, scattered, s, pure=False) for s in settings]
        width = max(len("setting"), *(len(json.dumps(s)) for s in settings))
        print(
            f"{'setting':{width}} {'match %':>7} {'mean %':>6} {'move %':>6} {'lag s':>5} "
            f"{'chg/cyc':>7} {'/K':>5} {'late':>5} {'early':>5} {'dup':>5} {'other':>5} "
            f"{'ambig':>5}"
        )
        for s, f in zip(settings, futures, strict=True):
            r = f.result()
            a = r["assisted"]
            if s is settings[0]:
                oracle = [100 * r[k] / a for k in ("oracle_0.5", "oracle_1.0", "oracle_onset")]
                ambiguous = 100 * r["ambiguous"] / a
            print(
                f"{json.dumps(s):{width}} {100 * r['matched'] / a:7.1f} "
                f"{100 * r['mean_match']:6.1f} {100 * r['moving_match']:6.1f} "
                f"{r['median_lag']:5.2f} {r['changes'] / r['cycles']:7.1f} "
                f"{r['changes_per_k']:5.2f} "
                + " ".join(
                    f"{100 * r[k] / a:5.1f}"
                    for k in ("late", "early", "dup", "other", "missed_ambiguous")
                )
            )
            cells = []
            for lo, (ticks, hits) in zip(CONFIDENCE_BINS, r["confidence_table"], strict=True):
                acc = f"{100 * hits / ticks:.0f} %" if ticks else "-"
                cells.append(f">={lo:.1f}: {acc} of {100 * ticks / max(r['ticks'], 1):.0f} %")
            print("    accuracy per confidence bin (share of the ticks): " + "; ".join(cells))
    print(
        f"always right but late: by 0.5 s {oracle[0]:.1f} %, by 1 s {oracle[1]:.1f} % "
        "of the assisted time"
    )
    print(
        f"right from the first lever motion after each goal change (|u| >= {ONSET_LEVER}): "
        f"{oracle[2]:.1f} %"
    )
    print(
        f"intended subgoal ambiguous (a second subgoal within {AMBIGUOUS_GAP} as near the "
        f"goal): {ambiguous:.1f} % of the assisted time"
    )
    print(f"wall {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
