"""Per-tick cost of the seven Python systems, old code against new, in one process.

The per-tick figures of :mod:`closed_loop` move by tens of percent between runs on a shared
machine, more than most single optimizations are worth. This benchmark compares two versions
of ``sc_drake`` under the same disturbances: the old one (a git revision, extracted with
``git archive`` and imported as ``sc_drake_old``) and the new one (this checkout's). Each
builds the ``bsc_sa`` loop of :func:`closed_loop.closed_loop_sim` (novice 3, behaviour seed 0)
with every Python callback timed by :class:`closed_loop.CallbackTimer` (exclusive time, booked
per system and control tick), and the two simulators advance in alternating chunks of
``--chunk`` simulated seconds (the order swapped every chunk) over ``--seconds``. The whole is
repeated ``--rounds`` times with fresh simulators; the median over rounds of each system's
per-tick median is printed, with the ratio new / old. Both loops must log the same state (the
run fails otherwise), so the figures compare the same trajectory.

    python benchmarks/tick_ab.py --subgoals sg.json [--old HEAD] [--seconds 30] [--chunk 0.2]
        [--rounds 3]

Absolute figures are higher than :mod:`closed_loop`'s (two loops share the caches); the ratio
is the measurement.
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake, not an installed copy
sys.path.insert(0, str(_HERE))

import numpy as np  # noqa: E402
from closed_loop import BEHAVIOUR_SEED, NOVICE_SEED, CallbackTimer, _callback_names  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402

LABELS = ("predictor", "blender", "adjuster", "operator", "soil", "hydraulics", "monitor")
#: (module, class) of each system, in the order of :data:`LABELS`.
SYSTEMS = (
    ("systems.shared_control", "IntentPredictor"),
    ("systems.shared_control", "DscBlender"),
    ("systems.shared_control", "SubgoalAdjuster"),
    ("systems.operator_system", "OperatorModel"),
    ("systems.soil_system", "SoilModel"),
    ("systems.hydraulic_actuator", "HydraulicActuator"),
    ("systems.task_monitor", "TaskMonitor"),
)


def extract_old(revision: str, into: Path) -> None:
    """``sc_drake`` at ``revision`` as the package ``sc_drake_old`` under ``into``."""
    root = _HERE.parent
    data = subprocess.run(
        ["git", "-C", str(root), "archive", revision, "sc_drake"], check=True, capture_output=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    package = into / "sc_drake_old"
    (into / "sc_drake").rename(package)
    for path in package.rglob("*.py"):
        text = re.sub(r"\b(from|import) sc_drake\b", r"\1 sc_drake_old", path.read_text())
        path.write_text(text)


def build(
    package: str, subgoals_json: str, instrument: bool = True
) -> tuple[Simulator, CallbackTimer, object]:
    """The loop of ``package``, its callbacks timed unless ``instrument`` is False:
    (initialised simulator, its timer, the loop)."""

    def module(name: str):
        return importlib.import_module(f"{package}.{name}")

    scenario = module("sim.scenario").Scenario(mode="bsc_sa")
    timer = CallbackTimer(scenario.control_period)
    for (mod, name), label in zip(SYSTEMS, LABELS, strict=True):
        cls = getattr(module(mod), name)
        if instrument:
            timer.install(cls, label, _callback_names(cls))
    try:
        skill = module("operators.params").novice(NOVICE_SEED)
        operator = module("systems.operator_system").OperatorModel(
            skill, seed=BEHAVIOUR_SEED, period=scenario.control_period
        )
        subgoals = module("identification.model").SubgoalModel.load(subgoals_json)
        loop = module("sim.closed_loop").build_closed_loop(scenario, operator, subgoals)
    finally:
        timer.uninstall()  # the systems bound their callbacks at declaration
    sim = Simulator(loop.diagram)
    sim.Initialize()
    return sim, timer, loop


def one_round(subgoals_json: str, seconds: float, chunk: float) -> dict[str, dict[str, float]]:
    """Both loops over ``seconds`` in alternating chunks: {old|new: {label: median µs}}."""
    runs = {"old": build("sc_drake_old", subgoals_json), "new": build("sc_drake", subgoals_json)}
    order, t = ["old", "new"], 0.0
    while t < seconds - 1e-9:
        t = min(t + chunk, seconds)
        for key in order:
            runs[key][0].AdvanceTo(t)
        order.reverse()
    states = [
        loop.log(sim.get_context(), "state")[1] for sim, _, loop in (runs["old"], runs["new"])
    ]
    if states[0].shape != states[1].shape or not np.array_equal(*states):
        raise SystemExit("the two loops logged different states: not the same trajectory")
    out = {}
    n_ticks = int(round(seconds / runs["new"][1].period))
    for key, (_, timer, _) in runs.items():
        med = {label: float(np.median(timer.ticks((label,), n_ticks))) * 1e6 for label in LABELS}
        med["sum"] = sum(med.values())
        out[key] = med
    return out


def wall_round(subgoals_json: str, seconds: float, chunk: float) -> dict[str, float]:
    """Both loops uninstrumented in alternating chunks: {old|new: wall s per simulated s}."""
    runs = {
        key: build(package, subgoals_json, instrument=False)
        for key, package in (("old", "sc_drake_old"), ("new", "sc_drake"))
    }
    wall = {"old": 0.0, "new": 0.0}
    order, t = ["old", "new"], 0.0
    while t < seconds - 1e-9:
        t = min(t + chunk, seconds)
        for key in order:
            t0 = time.perf_counter()
            runs[key][0].AdvanceTo(t)
            wall[key] += time.perf_counter() - t0
        order.reverse()
    states = [loop.log(sim.get_context(), "state")[1] for sim, _, loop in runs.values()]
    if states[0].shape != states[1].shape or not np.array_equal(*states):
        raise SystemExit("the two loops logged different states: not the same trajectory")
    return {key: w / seconds for key, w in wall.items()}


def print_wall(rounds: list[dict[str, float]]) -> None:
    """The whole loop's wall time per simulated second, old and new, and the ratio."""
    print("whole loop, uninstrumented: wall ms per simulated s      old      new   new/old")
    for r in rounds:
        print(
            f"  round {'':38s} {r['old'] * 1e3:7.2f}  {r['new'] * 1e3:7.2f}  "
            f"{r['new'] / r['old']:7.3f}"
        )
    old = statistics.median(r["old"] for r in rounds)
    new = statistics.median(r["new"] for r in rounds)
    ratio = statistics.median(r["new"] / r["old"] for r in rounds)
    print(f"  median {'':37s} {old * 1e3:7.2f}  {new * 1e3:7.2f}  {ratio:7.3f} (median ratio)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subgoals", required=True, help="SubgoalModel JSON")
    ap.add_argument("--old", default="HEAD", help="git revision of the old code")
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated stretch, s")
    ap.add_argument("--chunk", type=float, default=0.2, help="alternation chunk, simulated s")
    ap.add_argument("--rounds", type=int, default=3, help="repeats with fresh simulators")
    ap.add_argument(
        "--wall", action="store_true", help="time the whole loops, uninstrumented, instead"
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        extract_old(args.old, Path(tmp))
        sys.path.insert(0, tmp)
        if args.wall:
            walls = [
                wall_round(args.subgoals, args.seconds, args.chunk) for _ in range(args.rounds)
            ]
            print(
                f"old {args.old} vs this checkout; {args.rounds} rounds x {args.seconds:g} s; "
                f"load average {os.getloadavg()[0]:.2f}"
            )
            print_wall(walls)
            return
        rounds = [one_round(args.subgoals, args.seconds, args.chunk) for _ in range(args.rounds)]
    print(
        f"old {args.old} vs this checkout; {args.rounds} rounds x {args.seconds:g} s simulated, "
        f"chunks of {args.chunk:g} s; load average {os.getloadavg()[0]:.2f}"
    )
    print("per-tick median, us (median over rounds)     old      new   new/old")
    for label in (*LABELS, "sum"):
        old = statistics.median(r["old"][label] for r in rounds)
        new = statistics.median(r["new"][label] for r in rounds)
        print(f"  {label:40s} {old:7.1f}  {new:7.1f}  {new / old:7.3f}")
    for key in ("old", "new"):
        print(f"  sums per round, {key}: " + " ".join(f"{r[key]['sum']:.1f}" for r in rounds))


if __name__ == "__main__":
    main()
