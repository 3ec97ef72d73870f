"""Where one simulated second of the ``bsc_sa`` closed loop goes: a profile by system.

Runs the loop of :mod:`closed_loop` (novice 3, identified subgoals) for ``--seconds`` under
:mod:`cProfile` and books the time:

- **C++**: the simulator, the plant, the scene graph and Drake's primitives, i.e. wall time
  not spent inside a Python callback (``AdvanceTo``'s own time in the profile);
- **per system**: the cumulative time of each Python system's callbacks (update events and
  output calculations; a callback that evaluates an upstream Python output through an input
  port has that output's time booked to the upstream system, not to itself);
- **per callback**: calls per simulated second (200/s = every 5 ms plant step, 50/s = every
  20 ms control tick) and microseconds per call.

``--fixed-costs`` also times what the diagram costs before any callback runs: a Python
``LeafSystem`` with nothing declared, and the plant when the arm moves (:func:`fixed_costs`).

cProfile adds a fixed cost to every Python call, so the Python shares it prints are upper
bounds; the wall time of an unprofiled run of the same stretch is printed beside them. For a
sampling profile without that cost, run py-spy on this script and summarise its raw output:

    python benchmarks/profile_loop.py [--seconds 30] [--subgoals sg.json] [--top 25]
        [--fixed-costs]
    py-spy record -r 200 -f raw -o loop.txt -- python benchmarks/profile_loop.py --no-profile
    python benchmarks/profile_loop.py --py-spy loop.txt
"""

from __future__ import annotations

import argparse
import collections
import cProfile
import os
import pstats
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake, not an installed copy
sys.path.insert(0, str(_HERE))

from closed_loop import closed_loop_sim, demo_subgoals  # noqa: E402

#: Modules whose classes are the loop's Python systems (file name → label).
SYSTEM_FILES = {
    "shared_control.py": None,  # three systems: labelled by class
    "operator_system.py": "OperatorModel",
    "soil_system.py": "SoilModel",
    "task_monitor.py": "TaskMonitor",
    "hydraulic_actuator.py": "HydraulicActuator",
}
CALLBACK_PREFIXES = ("_update", "_calc")


def _callback_names() -> dict[tuple[str, int], str]:
    """(file name, first line) → ``Class.method`` of every callback of the loop's systems."""
    import inspect

    from sc_drake.systems import (
        hydraulic_actuator,
        operator_system,
        shared_control,
        soil_system,
        task_monitor,
    )

    names = {}
    for module in (shared_control, operator_system, soil_system, task_monitor, hydraulic_actuator):
        for cls_name, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ != module.__name__:
                continue
            for name, fn in vars(cls).items():
                if name.startswith(CALLBACK_PREFIXES) and inspect.isfunction(fn):
                    code = fn.__code__
                    names[(os.path.basename(code.co_filename), code.co_firstlineno)] = (
                        f"{cls_name}.{name}"
                    )
    return names


def _subgoals(path: str | None):
    if path:
        from sc_drake.identification.model import SubgoalModel

        return SubgoalModel.load(path)
    return demo_subgoals()


def run_profile(subgoals, seconds: float, top: int) -> None:
    sim = closed_loop_sim(subgoals)
    sim.Initialize()
    w0 = time.perf_counter()
    sim.AdvanceTo(seconds)
    plain = time.perf_counter() - w0

    sim = closed_loop_sim(subgoals)
    sim.Initialize()
    prof = cProfile.Profile()
    w0 = time.perf_counter()
    prof.enable()
    sim.AdvanceTo(seconds)
    prof.disable()
    profiled = time.perf_counter() - w0
    stats = pstats.Stats(prof)
    labels = _callback_names()
    # callbacks: the Python functions Drake calls (their callers are not Python functions)
    rows = []
    for (filename, _line, funcname), (_cc, nc, _tt, ct, _callers) in stats.stats.items():
        base = os.path.basename(filename)
        if base in SYSTEM_FILES and funcname.startswith(CALLBACK_PREFIXES):
            # exclusive of other callbacks called through input ports
            nested = sum(
                sub_ct
                for (f2, _l2, fn2), (_c2, _n2, _t2, sub_ct, _cl) in stats.stats.items()
                if (filename, _line, funcname) in _cl
                and os.path.basename(f2) in SYSTEM_FILES
                and fn2.startswith(CALLBACK_PREFIXES)
            )
            label = labels.get((base, _line), f"{base}:{funcname}")
            rows.append((label.split(".")[0], label, nc, ct - nested))
    per_sim_s = 1e3 / seconds
    print(f"simulated {seconds:g} s: wall {plain:.2f} s unprofiled, {profiled:.2f} s profiled")
    print(f"\nper simulated second (ms; profiled run, {profiled * per_sim_s:.1f} ms in all)")
    callbacks = sum(r[3] for r in rows)
    print(
        f"  {'C++ (simulator, plant, scene graph, primitives, port plumbing)':62s} "
        f"{(profiled - callbacks) * per_sim_s:7.2f}"
    )
    by_file: dict[str, float] = collections.defaultdict(float)
    for base, _f, _n, t in rows:
        by_file[base] += t
    for base, t in sorted(by_file.items(), key=lambda kv: -kv[1]):
        print(f"  {base:62s} {t * per_sim_s:7.2f}")
    print("\nper callback: calls per simulated s, µs per call (exclusive), ms per simulated s")
    for _base, funcname, nc, t in sorted(rows, key=lambda r: -r[3]):
        print(f"  {funcname:40s} {nc / seconds:6.0f}/s {t / nc * 1e6:8.1f} µs {t * per_sim_s:7.2f}")
    print(f"\ntop {top} functions by own time (profiled):")
    stats.sort_stats("tottime").print_stats(top)


def summarise_py_spy(path: str) -> None:
    """Book py-spy's raw samples: C++ (no Python frame under AdvanceTo), per system, per line."""
    total = cpp = 0
    by_system: collections.Counter = collections.Counter()
    by_leaf: collections.Counter = collections.Counter()
    for line in open(path):
        stack, _, n = line.rstrip().rpartition(" ")
        frames = stack.split(";")
        idx = [i for i, f in enumerate(frames) if "AdvanceTo" in f or "run_loop" in f]
        if not idx:
            continue
        sub = frames[idx[-1] + 1 :]
        k = int(n)
        total += k
        if not sub:
            cpp += k
            continue
        first = next((f for f in sub if any(b in f for b in SYSTEM_FILES)), sub[0])
        by_system[first.split(" (")[0]] += k
        by_leaf[sub[-1]] += k
    print(f"{total} samples in the loop; C++ only {cpp / total:.1%}")
    for name, k in by_system.most_common(20):
        print(f"  {k / total:6.1%} {name}")
    print("own time by line:")
    for name, k in by_leaf.most_common(25):
        print(f"  {k / total:6.1%} {name}")


def fixed_costs(seconds: float, repeats: int = 3) -> None:
    """What a Python system costs by being in the diagram, and what the arm's motion costs the
    plant: best-of-``repeats`` interleaved wall time per simulated second of

    - the plant alone (``plant.py``'s baseline: PD actuators holding a fixed pose);
    - the same with 10 empty Python ``LeafSystem`` s (no port, no state, no event);
    - the same with 10 C++ ``PassThrough`` s fed by the plant's state;
    - the plant driven through the hydraulics by ``plant.py``'s scripted dig-and-dump command
      (the arm moving, the hydraulics' Python update every control period);
    - the same with six Python systems whose 50 Hz update does nothing: the floor of the
      ``bsc_sa`` loop's seven Python systems, every callback's body taking no time.
    """
    from plant import plant_only, with_hydraulics
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import LeafSystem
    from pydrake.systems.primitives import PassThrough

    from sc_drake.sim.scenario import Scenario

    sc = Scenario()

    class Idle(LeafSystem):
        """A control-rate Python system whose update does nothing."""

        def __init__(self) -> None:
            super().__init__()
            self.DeclareDiscreteState(1)
            self.DeclarePeriodicDiscreteUpdateEvent(sc.control_period, 0.0, self._update)

        def _update(self, context, discrete_state) -> None:
            pass

    def moving_with_idle() -> Simulator:
        return with_hydraulics(sc, extra=lambda b: [b.AddSystem(Idle()) for _ in range(6)])

    def padded(kind: str) -> Simulator:
        def add(builder, plant, model) -> None:
            for _ in range(10):
                if kind == "python":
                    builder.AddSystem(LeafSystem())
                else:
                    sys_ = builder.AddSystem(PassThrough(8))
                    builder.Connect(plant.get_state_output_port(model), sys_.get_input_port())

        return plant_only(sc, extra=add)

    variants = {
        "plant alone (fixed pose)": lambda: plant_only(sc),
        "+ 10 empty Python LeafSystems": lambda: padded("python"),
        "+ 10 C++ PassThroughs": lambda: padded("cpp"),
        "plant + hydraulics, scripted motion": lambda: with_hydraulics(sc),
        "  + 6 Python systems, empty 50 Hz update": moving_with_idle,
    }
    best = {name: float("inf") for name in variants}
    for _ in range(repeats):
        for name, make in variants.items():
            sim = make()
            sim.Initialize()
            w0 = time.perf_counter()
            sim.AdvanceTo(seconds)
            best[name] = min(best[name], (time.perf_counter() - w0) / seconds * 1e3)
    base = best["plant alone (fixed pose)"]
    print(f"fixed costs, ms per simulated second (best of {repeats} interleaved runs)")
    for name, ms in best.items():
        print(f"  {name:40s} {ms:7.2f}   (+{ms - base:5.2f})")
    print(
        f"  one Python LeafSystem in the diagram: "
        f"{(best['+ 10 empty Python LeafSystems'] - base) / 10:.2f} ms per simulated s"
    )


def run_loop(subgoals, seconds: float) -> None:
    sim = closed_loop_sim(subgoals)
    sim.Initialize()
    sim.AdvanceTo(seconds)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated stretch, s")
    ap.add_argument("--subgoals", default=None, help="SubgoalModel JSON (default: identify)")
    ap.add_argument("--top", type=int, default=25, help="functions listed by own time")
    ap.add_argument("--no-profile", action="store_true", help="run the loop only (for py-spy)")
    ap.add_argument("--py-spy", metavar="RAW", help="summarise a py-spy raw (collapsed) file")
    ap.add_argument(
        "--fixed-costs", action="store_true", help="also time the diagram's fixed costs"
    )
    args = ap.parse_args()
    if args.py_spy:
        summarise_py_spy(args.py_spy)
        return
    subgoals = _subgoals(args.subgoals)
    if args.no_profile:
        run_loop(subgoals, args.seconds)
    else:
        run_profile(subgoals, args.seconds, args.top)
    if args.fixed_costs:
        fixed_costs(min(args.seconds, 20.0))


if __name__ == "__main__":
    main()
