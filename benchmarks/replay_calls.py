"""Cost per call of one pure method, old code against new, on the calls of a closed-loop run.

Records every call of ``--method`` (``module:Class.method`` under ``sc_drake``, e.g.
``control.intent:TransitionDirectionPredictor.update``) during ``--seconds`` of the ``bsc_sa``
loop of :func:`closed_loop.closed_loop_sim` (this checkout's code), then replays the recorded
arguments through the old code (a git revision, imported as ``sc_drake_old`` as in
:mod:`tick_ab`; an instance built from the recorded instance's ``params``) and through the
new, in alternating passes, timing each pass in thread CPU time. First every call's old and
new results are compared (arrays and floats byte for byte, dataclasses field by field); a
mismatch fails the run. Prints the best and the median per-call time of each over the passes
and their ratio.

    python benchmarks/replay_calls.py --subgoals sg.json --method MODULE:CLASS.METHOD
        [--old HEAD] [--seconds 20] [--passes 8]

A replay is warm (the same few objects in cache, no simulator between calls), so its
microseconds are below those of :mod:`closed_loop`; the ratio is the measurement.
"""

from __future__ import annotations

import argparse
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
from closed_loop import closed_loop_sim  # noqa: E402
from tick_ab import extract_old  # noqa: E402


def same(a, b) -> bool:
    """Whether two results are identical: arrays and floats bit for bit, containers and
    dataclasses element by element, anything else by ``==``."""
    if isinstance(a, np.ndarray):
        b = np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if hasattr(a, "__dataclass_fields__"):
        return all(same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return a == b


def record(cls: type, method: str, subgoals_json: str, seconds: float) -> list[tuple]:
    """(instance, args, kwargs) of every call of ``cls.method`` in the loop's first
    ``seconds``."""
    from sc_drake.identification.model import SubgoalModel

    calls = []
    original = getattr(cls, method)

    def recorder(self, *args, **kwargs):
        out = original(self, *args, **kwargs)
        calls.append((self, args, kwargs))
        return out

    setattr(cls, method, recorder)
    try:
        sim = closed_loop_sim(SubgoalModel.load(subgoals_json))
        sim.Initialize()
        sim.AdvanceTo(seconds)
    finally:
        setattr(cls, method, original)
    return calls


def resolve(package: str, spec: str) -> tuple[type, str]:
    """(class, method name) of ``module:Class.method`` in ``package``."""
    module, qualified = spec.split(":")
    cls_name, method = qualified.rsplit(".", 1)
    return getattr(importlib.import_module(f"{package}.{module}"), cls_name), method


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subgoals", required=True, help="SubgoalModel JSON")
    ap.add_argument("--method", required=True, help="MODULE:CLASS.METHOD under sc_drake")
    ap.add_argument("--old", default="HEAD", help="git revision of the old code")
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated stretch, s")
    ap.add_argument("--passes", type=int, default=8, help="timed passes of each")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        extract_old(args.old, Path(tmp))
        sys.path.insert(0, tmp)
        new_cls, method = resolve("sc_drake", args.method)
        old_cls, _ = resolve("sc_drake_old", args.method)
        calls = record(new_cls, method, args.subgoals, args.seconds)
        old_self = old_cls(calls[0][0].params)
        new_fn, old_fn = getattr(new_cls, method), getattr(old_cls, method)
        for self, a, k in calls:
            if not same(old_fn(old_self, *a, **k), new_fn(self, *a, **k)):
                raise SystemExit(f"old and new results differ on a call of {args.method}")
        times: dict[str, list[float]] = {"old": [], "new": []}
        runs = {"old": (old_fn, old_self), "new": (new_fn, calls[0][0])}
        for p in range(args.passes):
            for key in ("old", "new") if p % 2 == 0 else ("new", "old"):
                fn, self = runs[key]
                t0 = time.thread_time()
                for _, a, k in calls:
                    fn(self, *a, **k)
                times[key].append((time.thread_time() - t0) / len(calls) * 1e6)
    old, new = min(times["old"]), min(times["new"])
    print(f"{args.method}: {len(calls)} calls, results identical; old {args.old} vs checkout")
    print(
        f"  per call (thread CPU), best of {args.passes}: old {old:.2f} us, new {new:.2f} us, "
        f"ratio {new / old:.3f}; medians {statistics.median(times['old']):.2f}, "
        f"{statistics.median(times['new']):.2f}"
    )


if __name__ == "__main__":
    main()
