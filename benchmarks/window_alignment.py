"""Window alignment of the MCV, against two baselines, over three demonstration styles, under
the paper's subgoal rule (every eq. 8 state clustered; ``subgoal_rule="paper"``), where the
alignment was chosen. The recurrent rule's settings are chosen by
``benchmarks/identification_quality.py``.

    python benchmarks/window_alignment.py [--seeds 10] [--tune-seeds 5] [--rc 5]
        [--only sweep,table,rc]

Prints measured figures (nothing is asserted):

1. the PELT penalty-scale sweep of the change-point baseline on the project's generator, with
   seeds 100.. kept apart from the evaluation seeds (the rule: most found within 0.15 rad minus
   redundant, ties broken by most found within 0.1 rad);
2. per demonstration style (the project's generator; white command noise while moving;
   staggered joint moves with corrective taps, :mod:`sc_drake.identification.demo_styles`)
   and per method (MCV with ``window_align`` start / center / cover, the threshold baseline,
   the PELT change-point baseline), over seeds 0..S-1, default parameters otherwise: subgoals
   found within 0.1 and 0.15 rad (max abs error over the joints, one-to-one matching,
   :func:`sc_drake.identification.synthetic.score_poses`), redundant subgoals (not found
   within 0.15 rad), missed ones, the mean pose error (nearest recovered subgoal of each true
   one) and the mean K;
3. the default alignment by the rule fixed beforehand: most subgoals found within 0.1 rad
   summed over the three styles, ties broken by fewer redundant subgoals (summed), then by the
   smaller mean pose error;
4. K on RC-logger CSV fixtures (seeds 0..R-1, the last one with its final row cut) with the
   truncation bound fixed at 12 (before the bound search) and with the bound search.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from sc_drake.identification import (
    ClusteringParams,
    IdentificationParams,
    SubgoalIdentifier,
    SyntheticDemo,
    generate_demo,
    read_log,
)
from sc_drake.identification.changepoint import ChangePointParams
from sc_drake.identification.demo_styles import (
    RC_COMMANDS,
    RC_STATES,
    RC_TIME,
    generate_noisy_demo,
    generate_staggered_demo,
    rc_states_to_joints,
    write_rc_csv,
)
from sc_drake.identification.mcv import ALIGNMENTS
from sc_drake.identification.synthetic import score_poses

#: The paper's rule with its default alignment, which this benchmark measures.
PAPER_RULE = IdentificationParams(subgoal_rule="paper")
STYLES: dict[str, Callable[[int], SyntheticDemo]] = {
    "project": lambda s: generate_demo(seed=s),
    "noisy": lambda s: generate_noisy_demo(seed=s),
    "staggered": lambda s: generate_staggered_demo(seed=s),
}
METHODS: dict[str, dict] = {
    **{f"mcv-{a}": {"method": "mcv", "window_align": a} for a in ALIGNMENTS},
    "threshold": {"method": "threshold"},
    "changepoint": {"method": "changepoint"},
}


def evaluate(demos: list[SyntheticDemo], **kw: object) -> dict[str, float]:
    """Totals over the demonstrations of one method's pose scores."""
    f1 = f2 = red = miss = 0
    errs, ks, raised = [], [], 0
    for demo in demos:
        ident = SubgoalIdentifier(IdentificationParams(**{"subgoal_rule": "paper", **kw}))
        model = ident.fit(demo.log)
        sc = score_poses(model.subgoals, demo.subgoals)
        f1, f2 = f1 + sc.found[0], f2 + sc.found[1]
        red, miss = red + sc.redundant, miss + sc.missed
        errs.append(sc.mean_error)
        ks.append(model.n_subgoals)
        raised += ident.clusters_.n_fitted != ident.clusters_.bounds[0]
    return {
        "found_010": f1,
        "found_015": f2,
        "redundant": red,
        "missed": miss,
        "mean_error": float(np.mean(errs)),
        "mean_k": float(np.mean(ks)),
        "raised": raised,
    }


def penalty_sweep(tune_seeds: int) -> None:
    demos = [generate_demo(seed=100 + s) for s in range(tune_seeds)]
    k = demos[0].subgoals.shape[0]
    print(
        f"\n1. PELT penalty scale, project generator, tuning seeds 100..{99 + tune_seeds} "
        f"({tune_seeds * k} true subgoals)"
    )
    print("   scale | found<=0.10 found<=0.15 redundant | found0.15-redundant | mean err rad")
    best = None
    for scale in (0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0):
        r = evaluate(
            demos, method="changepoint", changepoint=ChangePointParams(penalty_scale=scale)
        )
        key = (r["found_015"] - r["redundant"], r["found_010"])
        best = max(best or (key, scale), (key, scale))
        print(
            f"   {scale:5.3g} | {r['found_010']:11d} {r['found_015']:11d} {r['redundant']:9d} | "
            f"{r['found_015'] - r['redundant']:19d} | {r['mean_error']:.3f}"
        )
    print(f"   best by the rule: {best[1]} (default {ChangePointParams().penalty_scale})")


def table(seeds: int) -> None:
    print(f"\n2. Seeds 0..{seeds - 1} per style, default parameters otherwise")
    head = (
        "   style     | method           | found<=0.10 found<=0.15 | redundant missed | "
        "mean err rad | mean K | bound raised"
    )
    print(head)
    totals: dict[str, list[float]] = {m: [0, 0, 0] for m in METHODS}
    for style, gen in STYLES.items():
        t0 = time.perf_counter()
        demos = [gen(s) for s in range(seeds)]
        k = demos[0].subgoals.shape[0]
        for name, kw in METHODS.items():
            r = evaluate(demos, **kw)
            totals[name][0] += r["found_010"]
            totals[name][1] += r["redundant"]
            totals[name][2] += r["mean_error"] / len(STYLES)
            print(
                f"   {style:9s} | {name:16s} | {r['found_010']:8d}/{seeds * k} "
                f"{r['found_015']:8d}/{seeds * k} | {r['redundant']:9d} {r['missed']:6d} | "
                f"{r['mean_error']:12.3f} | {r['mean_k']:6.1f} | {r['raised']:5d}/{seeds}",
                flush=True,
            )
        print(f"   ({style}: {time.perf_counter() - t0:.0f} s)")
    print("\n3. Totals over the styles (found <= 0.10 rad, redundant, mean pose error)")
    for name, (f, red, err) in totals.items():
        print(f"   {name:16s}: found {int(f)}, redundant {int(red)}, mean error {err:.3f} rad")
    ranked = sorted(
        ALIGNMENTS,
        key=lambda a: (-totals[f"mcv-{a}"][0], totals[f"mcv-{a}"][1], totals[f"mcv-{a}"][2]),
    )
    print(f"   default alignment by the rule: {ranked[0]}")


def rc_fixtures(count: int) -> None:
    print(f"\n4. K on RC-logger fixtures (seeds 0..{count - 1}; seed {count - 1} cut mid-row)")
    print(
        f"   default window_align {PAPER_RULE.window_align}; 'near' = K within "
        f"{ClusteringParams.bound_margin} of the fixed bound"
    )
    print("   seed | rows | K bound fixed at 12 | K with the bound search (bounds fitted)")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(count):
            path = Path(tmp) / f"rc_{seed}.csv"
            rc = write_rc_csv(path, seed=seed, cut_final_row=seed == count - 1)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                log = read_log(path, RC_TIME, list(RC_COMMANDS), list(RC_STATES))
            fixed = ClusteringParams(bound_ceiling=ClusteringParams.max_components)
            before = SubgoalIdentifier(dataclasses.replace(PAPER_RULE, clustering=fixed))
            k_before = before.fit(log).n_subgoals
            after = SubgoalIdentifier(PAPER_RULE)
            model = after.fit(log)
            sc = score_poses(rc_states_to_joints(model.subgoals), rc.subgoals_joint)
            note = f"; dropped: {caught[0].message}" if caught else ""
            print(
                f"   {seed:4d} | {log.n_samples:4d} | {k_before:3d}"
                f"{' (near)' if before.clusters_.bound_limit else '       '} | "
                f"{model.n_subgoals:3d} "
                f"{list(after.clusters_.bounds)}, found within 0.15 rad {sc.found[1]}/"
                f"{rc.subgoals_joint.shape[0]}{note}"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--tune-seeds", type=int, default=5)
    parser.add_argument("--rc", type=int, default=5, help="number of RC-logger fixtures")
    parser.add_argument("--only", default="sweep,table,rc", help="comma-separated sections to run")
    args = parser.parse_args()
    sections = set(args.only.split(","))
    load = os.getloadavg()
    print(
        f"machine: {os.cpu_count()} CPUs, load average {load[0]:.1f} / {load[1]:.1f} / "
        f"{load[2]:.1f} (1 / 5 / 15 min)"
    )
    if "sweep" in sections:
        penalty_sweep(args.tune_seeds)
    if "table" in sections:
        table(args.seeds)
    if "rc" in sections:
        rc_fixtures(args.rc)


if __name__ == "__main__":
    main()
