"""``sc-drake teleop``: drive the excavator by hand in Meshcat, in real time."""

from __future__ import annotations

import argparse
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from sc_drake.builder import add_excavator, load_scenario
from sc_drake.devices import KEYBOARD_KEYS
from sc_drake.systems.teleop import MeshcatOperatorInput


def build_teleop(meshcat, scenario):
    """The excavator diagram with the person's device as the operator."""
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario, meshcat)
    device = builder.AddNamedSystem(
        "operator_input", MeshcatOperatorInput(meshcat, period=scenario.control_period)
    )
    builder.Connect(
        device.GetOutputPort("operator_command"), handles.hydraulics.GetInputPort("valve_command")
    )
    return builder.Build(), handles, device


def run_teleop(args: argparse.Namespace) -> int:
    from sc_drake.cli import CliError, _start_meshcat

    try:
        scenario = load_scenario(args.scenario)
    except (FileNotFoundError, ValueError) as err:
        raise CliError(str(err)) from None
    meshcat = _start_meshcat(args.port)
    diagram, handles, _ = build_teleop(meshcat, scenario)
    simulator = Simulator(diagram)
    simulator.set_target_realtime_rate(args.realtime)
    simulator.Initialize()
    print(f"Meshcat: {meshcat.web_url()}  (open it in a browser)")
    print("Gamepad (ISO): left stick = swing / stick, right stick = boom / bucket.")
    keys = ", ".join(f"{j}: {a[-1]}/{b[-1]}" for j, (a, b) in KEYBOARD_KEYS.items())
    print(f"Keyboard: {keys} (decrease/increase); Space stops. Ctrl-C ends.")
    end = args.duration
    step = 0.1
    wall = time.perf_counter()
    try:
        while end is None or simulator.get_context().get_time() < end - 1e-9:
            t = simulator.get_context().get_time()
            simulator.AdvanceTo(t + step if end is None else min(t + step, end))
    except KeyboardInterrupt:
        print("teleop: stopped")
    t = simulator.get_context().get_time()
    print(f"teleop: simulated {t:.1f} s in {time.perf_counter() - wall:.1f} s wall")
    return 0
