"""Cost per call of the operator's step, old code against new, on the steps of a closed loop.

:mod:`replay_calls` replays a method whose arguments it can share between the two codes; the
operator's step (:meth:`HumanOperator.step`) changes its memory and the memory's class is each
package's own, so this benchmark records each code's own calls instead: the ``bsc_sa`` loop of
:mod:`tick_ab` (novice 3, behaviour seed 0) is run for ``--seconds`` with the old code (a git
revision imported as ``sc_drake_old``) and with the new, keeping each step's inputs
(``q``, ``v``, terrain, load, time) and the operator's memory before the first step. Both
records must hold the same inputs and the same commands bit for bit (the run fails
otherwise). Then alternating passes step a copy of that first memory through the recorded
inputs, each step on a deep copy of the memory it follows (as Drake's update does), timing
only the steps in thread CPU time; prints the best and the median per step of each over the
passes and their ratio.

    python benchmarks/replay_operator.py --subgoals sg.json [--old HEAD] [--seconds 20]
        [--passes 8]

Warm (no simulator between steps), so its microseconds are below those of :mod:`closed_loop`;
the ratio is the measurement.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import statistics
import sys
import tempfile
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake, not an installed copy
sys.path.insert(0, str(_HERE))

import numpy as np  # noqa: E402
from tick_ab import build, extract_old  # noqa: E402


def record(package: str, subgoals_json: str, seconds: float) -> tuple[object, object, list]:
    """(the operator, its memory before the first step, [(args, command)] per step) of the
    loop of ``package`` over ``seconds``."""
    human = importlib.import_module(f"{package}.operators.human")
    cls = human.HumanOperator
    original = cls.step
    calls: list = []
    first: list = []

    def recorder(self, state, q, v, terrain, bucket_load=None, time=None):
        if not first:
            first.extend((self, copy.deepcopy(state)))
        args = (np.array(q), np.array(v), terrain, bucket_load, time)
        out = original(self, state, q, v, terrain, bucket_load, time)
        calls.append((args, np.array(out)))
        return out

    cls.step = recorder
    try:
        sim, _, _ = build(package, subgoals_json)
        sim.AdvanceTo(seconds)
    finally:
        cls.step = original
    return first[0], first[1], calls


def replay(operator, state0, calls: list) -> float:
    """Thread CPU time of the recorded steps from ``state0``, µs per step."""
    step = type(operator).step
    state = copy.deepcopy(state0)
    total = 0
    for args, _ in calls:
        state = copy.deepcopy(state)
        t0 = time.thread_time_ns()
        step(operator, state, *args)
        total += time.thread_time_ns() - t0
    return total / len(calls) / 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subgoals", required=True, help="SubgoalModel JSON")
    ap.add_argument("--old", default="HEAD", help="git revision of the old code")
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated stretch, s")
    ap.add_argument("--passes", type=int, default=8, help="timed passes of each")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        extract_old(args.old, Path(tmp))
        sys.path.insert(0, tmp)
        runs = {
            "old": record("sc_drake_old", args.subgoals, args.seconds),
            "new": record("sc_drake", args.subgoals, args.seconds),
        }
        old_calls, new_calls = runs["old"][2], runs["new"][2]
        if len(old_calls) != len(new_calls) or any(
            a[0].tobytes() != b[0].tobytes()
            or a[1].tobytes() != b[1].tobytes()
            or ca.tobytes() != cb.tobytes()
            for (a, ca), (b, cb) in zip(old_calls, new_calls, strict=True)
        ):
            raise SystemExit("old and new steps differ: not the same trajectory")
        for key in ("old", "new"):  # the replay reproduces the loop's commands
            op, s0, calls = runs[key]
            state = copy.deepcopy(s0)
            for a, command in calls:
                state = copy.deepcopy(state)
                if np.asarray(op.step(state, *a)).tobytes() != command.tobytes():
                    raise SystemExit(f"the {key} replay does not reproduce the loop's commands")
        times: dict[str, list[float]] = {"old": [], "new": []}
        for p in range(args.passes):
            for key in ("old", "new") if p % 2 == 0 else ("new", "old"):
                times[key].append(replay(*runs[key]))
    old, new = min(times["old"]), min(times["new"])
    print(f"HumanOperator.step: {len(new_calls)} steps, commands identical; old {args.old}")
    print(
        f"  per step (thread CPU), best of {args.passes}: old {old:.2f} us, new {new:.2f} us, "
        f"ratio {new / old:.3f}; medians {statistics.median(times['old']):.2f}, "
        f"{statistics.median(times['new']):.2f}"
    )


if __name__ == "__main__":
    main()
