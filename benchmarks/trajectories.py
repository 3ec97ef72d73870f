"""Bit-for-bit trajectory check: save every logged signal of a fixed set of short trials, or
compare two such files.

A refactoring or an optimization that must not change the numerics is checked by saving the
trajectories before and after it and comparing the two files byte for byte. Where a change is
meant to alter the numerics (a different hold, a step size), the comparison prints the largest
absolute difference of every signal that moved.

The trials: a 2-cycle skilled manual demonstration (seed 7), the subgoals identified from it,
and novice 3 (seed 11) for 2 cycles in ``manual``, ``bsc`` and ``bsc_sa`` under the ``paper``
and ``tuned`` presets.

    python benchmarks/trajectories.py save OUT.npz
    python benchmarks/trajectories.py compare A.npz B.npz      (exit 0 identical, 1 different)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's sc_drake

import numpy as np  # noqa: E402


def save(out: str) -> None:
    from sc_drake.operators.params import SKILLED
    from sc_drake.operators.specs import operator_from_spec
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.sim.scenario import Scenario, SharedControlConfig
    from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial

    arrays: dict[str, np.ndarray] = {}
    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 7, 2))
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    arrays["model"] = np.asarray(model.subgoals)
    trials = {"demo": demo}
    novice = operator_from_spec("novice:3")
    for mode in ("manual", "bsc", "bsc_sa"):
        for name in ("paper", "tuned") if mode != "manual" else ("paper",):
            sc = Scenario(mode=mode, shared_control=SharedControlConfig(preset=name))
            trials[f"{mode}_{name}"] = run_trial(
                sc, TrialSpec(novice, 11, 2), model if mode != "manual" else None
            )
    for key, r in trials.items():
        for sig, (t, v) in r.logs.items():
            arrays[f"{key}/{sig}/t"] = np.asarray(t)
            arrays[f"{key}/{sig}/v"] = np.asarray(v)
        arrays[f"{key}/heights_final"] = np.asarray(r.heights_final)
        arrays[f"{key}/cycles"] = np.array([[c.cycle_time, c.dirt_kg] for c in r.cycles])
        if r.subgoals_final is not None:
            arrays[f"{key}/subgoals_final"] = np.asarray(r.subgoals_final.subgoals)
    np.savez(out, **arrays)
    print(f"wrote {out}: {len(arrays)} arrays")


def compare(a: str, b: str) -> int:
    A, B = np.load(a), np.load(b)
    bad = [f"{k}: only in one file" for k in sorted(set(A.files) ^ set(B.files))]
    for k in sorted(set(A.files) & set(B.files)):
        x, y = A[k], B[k]
        if x.shape != y.shape:
            bad.append(f"{k}: shape {x.shape} vs {y.shape}")
        elif x.tobytes() != y.tobytes():
            bad.append(f"{k}: largest difference {np.nanmax(np.abs(x - y)):.3g}")
    print("IDENTICAL" if not bad else "DIFFERENT:\n" + "\n".join(bad))
    return 0 if not bad else 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("save").add_argument("out")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args()
    if args.cmd == "save":
        save(args.out)
    else:
        sys.exit(compare(args.a, args.b))


if __name__ == "__main__":
    main()
