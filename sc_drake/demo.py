"""``sc-drake demo``: the main job, with embedded defaults."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.builder import Scenario, add_excavator
from sc_drake.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.recording import save_static_html
from sc_drake.scripted import CommandScript, dig_and_dump_script


def script_source(script: CommandScript) -> TrajectorySource:
    """A Drake source that plays ``script`` (zero-order hold)."""
    breaks = script.breaks()
    values = np.array(list(script.commands) + [script.commands[-1]], dtype=float).T
    return TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values))


def run_open_loop(
    script: CommandScript, meshcat=None, scenario: Scenario | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Drive the excavator with ``script``; returns (t (N,), state (N, 8)).

    With ``meshcat``, the run is recorded (call ``meshcat.StaticHtml()`` afterwards).
    """
    scenario = scenario or Scenario()
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario, meshcat)
    source = builder.AddNamedSystem("script", script_source(script))
    builder.Connect(source.get_output_port(), handles.hydraulics.GetInputPort("valve_command"))
    logger = LogVectorOutput(
        handles.plant.get_state_output_port(handles.model), builder, scenario.control_period
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if handles.visualizer is not None:
        handles.visualizer.StartRecording(False)
    simulator.AdvanceTo(script.total_time)
    if handles.visualizer is not None:
        handles.visualizer.StopRecording()
        handles.visualizer.PublishRecording()
    log = logger.FindLog(simulator.get_context())
    return log.sample_times().copy(), log.data().T.copy()


def print_pose_summary(t: np.ndarray, x: np.ndarray) -> None:
    """Joint ranges reached and the final pose, one line per joint."""
    q = x[:, :NUM_JOINTS]
    print(f"{'joint':8s} {'min [rad]':>10s} {'max [rad]':>10s} {'final [rad]':>12s}")
    for k, name in enumerate(JOINT_NAMES):
        print(f"{name:8s} {q[:, k].min():10.3f} {q[:, k].max():10.3f} {q[-1, k]:12.3f}")
    print(f"simulated {t[-1]:.1f} s")


def run_demo(out_dir: Path, meshcat_port: int | None = None) -> int:
    """The open-loop dig-and-dump demonstration with a Meshcat recording."""
    from sc_drake.cli import _start_meshcat

    out_dir = Path(out_dir)
    meshcat = _start_meshcat(meshcat_port)
    print(f"Meshcat: {meshcat.web_url()}")
    wall = time.perf_counter()
    t, x = run_open_loop(dig_and_dump_script(), meshcat)
    print_pose_summary(t, x)
    html = save_static_html(meshcat, out_dir / "open_loop_recording.html")
    print(f"recording: {html}  ({time.perf_counter() - wall:.1f} s wall)")
    return 0
