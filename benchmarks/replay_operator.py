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
    """(the operator, the method the system calls, its memory before the first step,
    [(args, command)] per step) of the loop of ``package`` over ``seconds``.

    The method is ``step_values`` where the code has it (the system calls it since
    ``96ee32e``), else ``step``; a terrain handed as a function is recorded as the view it
    returns at that step."""
    human = importlib.import_module(f"{package}.operators.human")
    cls = human.HumanOperator
    name = "step_values" if hasattr(cls, "step_values") else "step"
    original = getattr(cls, name)
    calls: list = []
    first: list = []

    def recorder(self, state, q, v, terrain, bucket_load=None, time=None):
        if not first:
            first.extend((self, copy.deepcopy(state)))
        view = terrain() if callable(terrain) else terrain
        args = (
            q.copy() if hasattr(q, "copy") else list(q),
            v.copy() if hasattr(v, "copy") else list(v),
            view,
            bucket_load,
            time,
        )
        out = original(self, state, q, v, terrain, bucket_load, time)
        calls.append((args, np.array(out)))
        return out

    setattr(cls, name, recorder)
    try:
        sim, _, _ = build(package, subgoals_json)
        sim.AdvanceTo(seconds)
    finally:
        setattr(cls, name, original)
    return first[0], original, first[1], calls


def replay(operator, step, state0, calls: list) -> float:
    """Thread CPU time of the recorded steps from ``state0``, µs per step."""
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
        old_calls, new_calls = runs["old"][3], runs["new"][3]
        if len(old_calls) != len(new_calls) or any(
            np.asarray(a[0]).tobytes() != np.asarray(b[0]).tobytes()
            or np.asarray(a[1]).tobytes() != np.asarray(b[1]).tobytes()
            or ca.tobytes() != cb.tobytes()
            for (a, ca), (b, cb) in zip(old_calls, new_calls, strict=True)
        ):
            raise SystemExit("old and new steps differ: not the same trajectory")
        for key in ("old", "new"):  # the replay reproduces the loop's commands
            op, step, s0, calls = runs[key]
            state = copy.deepcopy(s0)
            for a, command in calls:
                state = copy.deepcopy(state)
                if np.asarray(step(op, state, *a)).tobytes() != command.tobytes():
                    raise SystemExit(f"the {key} replay does not reproduce the loop's commands")
        times: dict[str, list[float]] = {"old": [], "new": []}
        for p in range(args.passes):
            for key in ("old", "new") if p % 2 == 0 else ("new", "old"):
                times[key].append(replay(*runs[key]))
    old, new = min(times["old"]), min(times["new"])
    methods = f"{runs['old'][1].__name__} / {runs['new'][1].__name__}"
    print(f"HumanOperator.{methods}: {len(new_calls)} steps, commands identical; old {args.old}")
    print(
        f"  per step (thread CPU), best of {args.passes}: old {old:.2f} us, new {new:.2f} us, "
        f"ratio {new / old:.3f}; medians {statistics.median(times['old']):.2f}, "
        f"{statistics.median(times['new']):.2f}"
    )


if __name__ == "__main__":
    main()
