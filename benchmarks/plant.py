"""Real-time factor of (a) the plant alone tracking a fixed desired state with Drake's PD
actuators and (b) plant + HydraulicActuator under a varying command; prints both and b/a.

The two runs alternate ``--repeats`` times and each one's best is kept (the least disturbed
estimate on a shared machine). Target: b/a >= 0.5.

    python benchmarks/plant.py [--seconds 10] [--repeats 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sc_drake.sim.builder import add_actuation_feedforward, add_excavator, add_plant
from sc_drake.sim.scenario import Scenario
from sc_drake.sim.scripted import dig_and_dump_script, script_source


def plant_only(scenario: Scenario, extra=None):
    """The same plant (URDF, PD gains, gravity feed-forward), desired state held fixed;
    ``extra(builder, plant, model)``, if given, adds more systems before the diagram is built."""
    builder = DiagramBuilder()
    plant, _, model = add_plant(builder, scenario)
    add_actuation_feedforward(builder, plant, model, scenario)
    q0 = np.array(scenario.plant.initial_q)
    src = builder.AddSystem(ConstantVectorSource(np.concatenate([q0, np.zeros(4)])))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(model))
    if extra is not None:
        extra(builder, plant, model)
    diagram = builder.Build()
    sim = Simulator(diagram)
    plant.SetPositions(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), q0)
    return sim


def with_hydraulics(scenario: Scenario, extra=None):
    """The plant driven through the hydraulics by the scripted dig-and-dump command;
    ``extra(builder)``, if given, adds more systems before the diagram is built."""
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario)
    if extra is not None:
        extra(builder)
    src = builder.AddSystem(script_source(dig_and_dump_script(repeat=3)))
    builder.Connect(src.get_output_port(), handles.hydraulics.GetInputPort("valve_command"))
    return Simulator(builder.Build())


def rtf(sim: Simulator, seconds: float) -> float:
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(seconds)
    return seconds / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    sc = Scenario()
    # Alternate the two runs and keep each one's best: on a noisy machine the best of
    # several interleaved runs is the least disturbed estimate of each.
    a_runs, b_runs = [], []
    for _ in range(args.repeats):
        a_runs.append(rtf(plant_only(sc), args.seconds))
        b_runs.append(rtf(with_hydraulics(sc), args.seconds))
    a, b = max(a_runs), max(b_runs)
    print(f"runs (a): {' '.join(f'{v:.1f}' for v in a_runs)}")
    print(f"runs (b): {' '.join(f'{v:.1f}' for v in b_runs)}")
    print(f"(a) plant alone, fixed desired state:   real-time factor {a:8.1f}")
    print(f"(b) plant + HydraulicActuator, varying: real-time factor {b:8.1f}")
    print(f"ratio b/a = {b / a:.2f}   (target >= 0.5)")


if __name__ == "__main__":
    main()
