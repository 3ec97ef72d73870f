"""Real-time factor of the whole ``bsc_sa`` closed loop against the plant alone.

Prints, from one run:

1. the real-time factor (simulated s / wall s) of the ``bsc_sa`` closed loop — simulated novice
   operator, soil, intent predictor, DSC blender, subgoal adjuster, hydraulics, task monitor
   and every logger, no visualization — over a fixed simulated stretch (``--seconds``, the
   operator keeps working, ``max_cycles=None``);
2. the plant-only baseline of ``benchmarks/plant.py`` (:func:`plant.plant_only`: the same
   plant, PD gains and gravity feed-forward with the desired state held fixed, at a 5 ms
   step), timed the same way over the same stretch;
3. their ratio (target >= 0.5), also printed as the line ``throughput vs 5 ms plant: X``
   (the baseline plant always runs at a 5 ms step, so X measures the loop's speed on any
   machine whatever the default step is);
4. the median compute per control tick of predictor + blender + adjuster *inside the
   diagram* (target <= 0.15 ms): a separate, instrumented run wraps every Python callback of
   the leaf systems (update events and output calculations) with ``time.perf_counter`` and
   books each call's *exclusive* time (nested callbacks, e.g. an upstream output evaluated
   through an input port, are booked to their own system) to its control tick. The per-tick
   medians of the other systems are printed too.

The machine is noisy: the closed-loop and plant runs are interleaved ``--repeats`` times and
both the best (least disturbed) and the median are reported; wall and process-CPU figures are
given (CPU time is less sensitive to other processes). The timed stretch excludes building
the diagram and ``Simulator.Initialize``.

The subgoal set is identified (MCV + BNPC, default parameters) from a 3-cycle skilled
demonstration recorded first, unless ``--subgoals`` names a ``SubgoalModel`` JSON.

    python benchmarks/closed_loop.py [--seconds 60] [--repeats 3] [--subgoals sg.json]
        [--trials]

``--trials`` also times two ``run_trial`` calls, novice(3) in ``bsc_sa`` and SKILLED in
``manual``, 3 cycles each (the trials of the study), and prints their RTFs.
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake, not an installed copy
sys.path.insert(0, str(_HERE))

import numpy as np  # noqa: E402
from plant import plant_only  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from step_size import with_step  # noqa: E402

from sc_drake.operators.params import SKILLED, novice  # noqa: E402
from sc_drake.sim.closed_loop import build_closed_loop  # noqa: E402
from sc_drake.sim.scenario import Scenario  # noqa: E402
from sc_drake.systems.operator_system import OperatorModel  # noqa: E402

#: The novice of the benchmark (population seed) and its behaviour seed.
NOVICE_SEED, BEHAVIOUR_SEED = 3, 0


def demo_subgoals():
    """Subgoals identified (default parameters) from a 3-cycle skilled demonstration (seed 0)."""
    from sc_drake.identification.identify import IdentificationParams
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.study.protocol import identify_from_trial

    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 0, 3))
    return identify_from_trial(demo, IdentificationParams())


def closed_loop_sim(subgoals) -> Simulator:
    """The bsc_sa closed loop with a novice who keeps working (no cycle limit)."""
    sc = Scenario(mode="bsc_sa")
    op = OperatorModel(novice(NOVICE_SEED), seed=BEHAVIOUR_SEED, period=sc.control_period)
    loop = build_closed_loop(sc, op, subgoals)
    return Simulator(loop.diagram)


def timed_advance(sim: Simulator, seconds: float) -> tuple[float, float]:
    """(wall s, CPU s) of ``sim.AdvanceTo(seconds)`` after ``sim.Initialize()``."""
    sim.Initialize()
    w0, c0 = time.perf_counter(), time.process_time()
    sim.AdvanceTo(seconds)
    return time.perf_counter() - w0, time.process_time() - c0


# ------------------------------------------------------------------ per-callback timing
class CallbackTimer:
    """Exclusive wall time of Python LeafSystem callbacks, booked per (system, control tick).

    :meth:`install` replaces the named methods on the classes (before the systems are built,
    since Drake binds the callbacks at declaration); :meth:`uninstall` restores them.
    """

    def __init__(self, period: float) -> None:
        self.period = period
        self.per_tick: dict[str, dict[int, float]] = defaultdict(lambda: defaultdict(float))
        self._stack: list[float] = []  # child time accumulated per open call
        self._saved: list[tuple[type, str, object]] = []

    def _wrap(self, label: str, fn):
        stack = self._stack
        book = self.per_tick[label]
        period = self.period

        @functools.wraps(fn)
        def wrapper(system, context, *args):
            stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return fn(system, context, *args)
            finally:
                elapsed = time.perf_counter() - t0
                child = stack.pop()
                if stack:
                    stack[-1] += elapsed
                tick = int(context.get_time() / period + 1e-6)
                book[tick] += elapsed - child

        return wrapper

    def install(self, cls: type, label: str, names: tuple[str, ...]) -> None:
        for name in names:
            fn = cls.__dict__.get(name)
            if fn is None:
                continue
            self._saved.append((cls, name, fn))
            setattr(cls, name, self._wrap(label, fn))

    def uninstall(self) -> None:
        for cls, name, fn in reversed(self._saved):
            setattr(cls, name, fn)
        self._saved.clear()

    def ticks(self, labels: tuple[str, ...], n_ticks: int) -> np.ndarray:
        """Per-tick sum over ``labels`` (s), ticks 1..n_ticks-1 (tick 0 is the first update)."""
        out = np.zeros(n_ticks)
        for label in labels:
            for k, v in self.per_tick[label].items():
                if 0 <= k < n_ticks:
                    out[k] += v
        return out[1:]


def _callback_names(cls: type) -> tuple[str, ...]:
    return tuple(
        n for n, v in vars(cls).items() if callable(v) and n.startswith(("_update", "_calc"))
    )


def instrumented_run(subgoals, seconds: float) -> tuple[CallbackTimer, int]:
    from sc_drake.systems.hydraulic_actuator import HydraulicActuator
    from sc_drake.systems.shared_control import DscBlender, IntentPredictor, SubgoalAdjuster
    from sc_drake.systems.soil_system import SoilModel
    from sc_drake.systems.task_monitor import TaskMonitor

    period = Scenario().control_period
    timer = CallbackTimer(period)
    for cls, label in (
        (IntentPredictor, "predictor"),
        (DscBlender, "blender"),
        (SubgoalAdjuster, "adjuster"),
        (OperatorModel, "operator"),
        (SoilModel, "soil"),
        (HydraulicActuator, "hydraulics"),
        (TaskMonitor, "monitor"),
    ):
        timer.install(cls, label, _callback_names(cls))
    try:
        sim = closed_loop_sim(subgoals)
        sim.AdvanceTo(seconds)
    finally:
        timer.uninstall()
    return timer, int(round(seconds / period))


def _stats(values: list[float]) -> str:
    return f"best {max(values):6.2f}  median {statistics.median(values):6.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated stretch, s")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    ap.add_argument("--subgoals", default=None, help="SubgoalModel JSON (default: identify)")
    ap.add_argument("--trials", action="store_true", help="also time two run_trial calls")
    args = ap.parse_args()
    print(f"load average (1, 5, 15 min): {' '.join(f'{v:.2f}' for v in os.getloadavg())}")

    t0 = time.perf_counter()
    if args.subgoals:
        from sc_drake.identification.model import SubgoalModel

        subgoals = SubgoalModel.load(args.subgoals)
        source = args.subgoals
    else:
        subgoals = demo_subgoals()
        source = "skilled demonstration (seed 0, 3 cycles)"
    k = np.asarray(subgoals.subgoals).shape[0]
    print(f"subgoals: K = {k} from {source} ({time.perf_counter() - t0:.1f} s)")

    sc = Scenario()
    # the baseline plant at a 5 ms step whatever the default step is (a fixed yardstick)
    sc5 = with_step(sc, 5.0)
    loop_wall, loop_cpu, plant_wall, plant_cpu = [], [], [], []
    for _ in range(args.repeats):
        w, c = timed_advance(closed_loop_sim(subgoals), args.seconds)
        loop_wall.append(args.seconds / w)
        loop_cpu.append(args.seconds / c)
        w, c = timed_advance(plant_only(sc5), args.seconds)
        plant_wall.append(args.seconds / w)
        plant_cpu.append(args.seconds / c)
    print(f"\nreal-time factor over {args.seconds:g} s simulated, {args.repeats} interleaved runs")
    print(f"  runs, closed loop (wall): {' '.join(f'{v:.2f}' for v in loop_wall)}")
    print(f"  runs, plant only  (wall): {' '.join(f'{v:.2f}' for v in plant_wall)}")
    print(f"  bsc_sa closed loop   wall RTF {_stats(loop_wall)}   CPU RTF {_stats(loop_cpu)}")
    print(f"  plant only (plant.py) wall RTF {_stats(plant_wall)}   CPU RTF {_stats(plant_cpu)}")
    ratio_best = max(loop_wall) / max(plant_wall)
    ratio_med = statistics.median(loop_wall) / statistics.median(plant_wall)
    ratio_cpu = max(loop_cpu) / max(plant_cpu)
    print(
        f"  ratio closed loop / plant: best {ratio_best:.3f}, median {ratio_med:.3f}, "
        f"CPU best {ratio_cpu:.3f}   (target >= 0.5)"
    )
    print(f"throughput vs 5 ms plant: {ratio_best:.2f}")

    timer, n_ticks = instrumented_run(subgoals, min(args.seconds, 30.0))
    shared = timer.ticks(("predictor", "blender", "adjuster"), n_ticks) * 1e3
    print(f"\ncompute per control tick inside the diagram ({n_ticks - 1} ticks, exclusive, ms)")
    print(
        f"  predictor + blender + adjuster: median {np.median(shared):.3f}, "
        f"p90 {np.percentile(shared, 90):.3f}, mean {shared.mean():.3f}   (target <= 0.15)"
    )
    for label in ("predictor", "blender", "adjuster", "operator", "soil", "hydraulics", "monitor"):
        v = timer.ticks((label,), n_ticks) * 1e3
        print(f"    {label:10s} median {np.median(v):.3f}  mean {v.mean():.3f}")

    if args.trials:
        from sc_drake.sim.runs import TrialSpec, run_trial

        print("\nrun_trial real-time factors (simulation loop only)")
        for mode, skill, name in (
            ("bsc_sa", novice(NOVICE_SEED), f"novice({NOVICE_SEED})"),
            ("manual", SKILLED, "SKILLED"),
        ):
            sc = Scenario(mode=mode)
            r = run_trial(sc, TrialSpec(skill, 0, 3), subgoals if mode != "manual" else None)
            print(
                f"  run_trial({mode!r}, {name}, 0, 3): {r.sim_time:.1f} s simulated in "
                f"{r.wall_time:.1f} s, RTF {r.real_time_factor:.2f}"
            )
    print(f"load average (1, 5, 15 min): {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
