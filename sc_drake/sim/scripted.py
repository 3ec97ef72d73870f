"""Open-loop runs: the excavator driven by a fixed lever script (no operator, no soil).

A :class:`CommandScript` is a timed list of valve commands (each segment holds a command for a
duration); :func:`script_source` plays one as a Drake source and :func:`run_open_loop` drives
the bare excavator with it. :func:`dig_and_dump_script` is one trenching + truck-loading cycle
by hand-made lever moves, 19.5 s long. They check the plant, the hydraulics and their
Meshcat drawing without the closed loop (the browser test and the plant benchmark use them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.sim.builder import add_excavator
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.soil_system import SoilModel


@dataclass(frozen=True)
class CommandScript:
    """Piecewise-constant valve commands.

    Attributes:
        durations: segment durations, s, shape (S,), all > 0.
        commands: commands per segment, shape (S, 4), in [-1, 1].
    """

    durations: tuple[float, ...]
    commands: tuple[tuple[float, float, float, float], ...]

    def __post_init__(self) -> None:
        if len(self.durations) != len(self.commands) or not self.durations:
            raise ValueError("CommandScript needs one command per duration, at least one")
        if any(not d > 0 for d in self.durations):
            raise ValueError("CommandScript.durations must be > 0")
        c = np.asarray(self.commands, dtype=float)
        if c.shape[1] != 4 or np.any(np.abs(c) > 1) or not np.all(np.isfinite(c)):
            raise ValueError("CommandScript.commands must be finite 4-vectors in [-1, 1]")

    @property
    def total_time(self) -> float:
        return float(sum(self.durations))

    def breaks(self) -> np.ndarray:
        """Segment start times, s, shape (S + 1,) (the last entry is the end)."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])


def dig_and_dump_script(repeat: int = 1) -> CommandScript:
    """One (or ``repeat``) hand-made trenching and truck-loading cycles, 19.5 s each.

    From the carry pose: lower the boom and open the bucket over the trench, push in, pull
    the stick in while curling, lift, swing left to the truck, dump, swing back.
    """
    seg = [
        (2.0, (0.0, -0.8, -0.6, -0.7)),  # boom down, stick out, open bucket
        (1.5, (0.0, -0.6, 0.0, 0.0)),  # insert
        (2.5, (0.0, 0.0, 0.8, 0.6)),  # drag the stick in while curling
        (1.5, (0.0, 0.0, 0.0, 0.9)),  # curl closed
        (2.5, (0.0, 1.0, 0.0, 0.0)),  # lift
        (2.5, (0.8, 0.4, -0.3, 0.0)),  # swing left to the truck, raising
        (1.5, (0.0, 0.0, 0.0, -1.0)),  # dump
        (2.5, (-0.8, 0.0, 0.3, 0.0)),  # swing back
        (2.0, (0.0, -0.3, 0.2, 0.8)),  # back to carry
        (1.0, (0.0, 0.0, 0.0, 0.0)),  # hold
    ]
    seg = seg * repeat
    return CommandScript(tuple(d for d, _ in seg), tuple(c for _, c in seg))


def script_source(script: CommandScript) -> TrajectorySource:
    """A Drake source that plays ``script`` (zero-order hold; the last command after the end)."""
    breaks = script.breaks()
    values = np.array(list(script.commands) + [script.commands[-1]], dtype=float).T
    return TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values))


def run_open_loop(
    script: CommandScript, meshcat: Meshcat | None = None, scenario: Scenario | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Drive the excavator of ``scenario`` (default ``Scenario()``) with ``script``.

    With ``meshcat``, the run is recorded (call ``meshcat.StaticHtml()`` afterwards).

    Returns:
        (t (N,) s, state (N, 8): q rad, v rad/s), logged at the scenario's control period.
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


def add_scripted_soil_cycle(
    builder: DiagramBuilder, volume: float = 4e-4, dt: float = 0.01
) -> tuple[TrajectorySource, SoilModel, float]:
    """One scripted dig-and-dump cycle of the bucket driving a :class:`SoilModel` (no plant).

    The joint trajectory is :func:`sc_drake.soil.cycle.cycle_trajectory` through the dig height
    that cuts ``volume`` from the fresh trench (:func:`~sc_drake.soil.cycle.
    dig_height_for_volume`), sampled every ``dt`` and held first-order, fed to the soil as its
    ``state`` (8: q rad, v = 0).

    Args:
        builder: the diagram builder to add the source and the soil to.
        volume: soil to cut, m³.
        dt: trajectory sample step, s.

    Returns:
        (the trajectory source, the soil system, the cycle's end time in s).
    """
    from sc_drake.soil import Soil
    from sc_drake.soil.cycle import DigCycle, cycle_trajectory, dig_height_for_volume

    z = dig_height_for_volume(Soil().terrain, volume, DigCycle())
    q = cycle_trajectory(z, dt)
    t = np.arange(len(q)) * dt
    x = np.hstack([q, np.zeros_like(q)]).T
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, x)))
    soil = builder.AddSystem(SoilModel())
    builder.Connect(src.get_output_port(), soil.get_input_port())
    return src, soil, float(t[-1])


def scripted_levers(script: CommandScript, period: float, lead_in: float = 0.0):
    """A :class:`~sc_drake.systems.operator_system.ScriptedLevers` operator playing ``script``
    after ``lead_in`` s of neutral levers."""
    from sc_drake.systems.operator_system import ScriptedLevers

    breaks = script.breaks()
    commands = np.asarray(script.commands, dtype=float)
    if lead_in > 0:
        breaks = np.concatenate([[0.0], breaks + lead_in])
        commands = np.vstack([np.zeros(4), commands])
    return ScriptedLevers(breaks, commands, period)
