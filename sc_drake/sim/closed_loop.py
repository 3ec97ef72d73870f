"""One builder for the closed loop in the three modes, from the run's scenario.

    operator ──u_h──► [IntentPredictor ─► DscBlender] ──u_b──► HydraulicActuator ─► plant
       ▲  ▲                ▲        ▲ hold / subgoals                                  │
       │  └── terrain ◄── SoilModel ◄───────────────────────────────────── state ◄────┤
       └─────────────────── state ◄── [SubgoalAdjuster] ◄── state, u_h ◄──────────────┘
                                      TaskMonitor, loggers, Meshcat overlays

- ``manual``: u_b = u_h (the operator drives the valves directly; no predictor or blender).
- ``bsc``: intent prediction + DSC blending toward the nominal (fixed) subgoals.
- ``bsc_sa``: ``bsc`` plus the SubgoalAdjuster (Algorithm 2): its subgoal set feeds the
  predictor and its ``hold`` (the S flag) feeds predictor and blender (Remark 3).

The operator is any system with an ``operator_command`` output (4) — the simulated
:class:`~sc_drake.systems.operator_system.OperatorModel`, or a person's device
(:class:`~sc_drake.systems.teleop.MeshcatOperatorInput`) — and optional ``state``,
``terrain`` and ``bucket_load`` inputs, which are connected when present.

Everything else comes from the :class:`~sc_drake.sim.scenario.Scenario`: the mode, the
control period, the machine, the soil, the task monitor and the shared controller.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, VectorLogSink

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.sim.builder import ExcavatorHandles, add_excavator
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.shared_control import DscBlender, IntentPredictor, SubgoalAdjuster
from sc_drake.systems.soil_system import SoilModel
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.task.monitor import CycleResult, MonitorParams, score_log
from sc_drake.viz.shared_control_viz import SharedControlVisualizer
from sc_drake.viz.terrain import add_terrain_visualizer


class LogChannel:
    """One logged signal: rows ``rows`` of the closed loop's single log sink.

    Every signal of the loop is logged by one :class:`VectorLogSink` behind a
    :class:`Multiplexer` (one system instead of one sink per signal: each system adds work to
    every simulator step, and the loop has about twenty signals). :meth:`FindLog` gives the
    signal's own log, as a sink of its own would.
    """

    def __init__(self, sink: VectorLogSink, rows: slice) -> None:
        self.sink = sink
        self.rows = rows

    def FindLog(self, context) -> _ChannelLog:  # noqa: N802 (Drake's name)
        return _ChannelLog(self.sink.FindLog(context), self.rows)


class _ChannelLog:
    """The part of a :class:`VectorLog` that is one signal (``sample_times``, ``data``)."""

    def __init__(self, log, rows: slice) -> None:
        self._log = log
        self._rows = rows

    def num_samples(self) -> int:
        return self._log.num_samples()

    def sample_times(self) -> np.ndarray:
        """(N,) s."""
        return self._log.sample_times()

    def data(self) -> np.ndarray:
        """(n, N), one column per sample."""
        return self._log.data()[self._rows]


@dataclass(frozen=True)
class ClosedLoopParts:
    """The systems :func:`add_closed_loop` added, and the loop's logs.

    Attributes:
        scenario: the scenario the loop was built from.
        excavator: the plant, scene graph, hydraulics and visualizer.
        operator: the operator system (simulated or a person's device).
        soil: the soil model.
        monitor: the task monitor.
        predictor, blender: the intent predictor and DSC blender (None in ``manual``).
        adjuster: the subgoal adjuster (``bsc_sa`` only, else None).
        logs: signal name → its channel of the loop's log sink (see :class:`LogChannel`).
    """

    scenario: Scenario
    excavator: ExcavatorHandles
    operator: LeafSystem
    soil: SoilModel
    monitor: TaskMonitor
    predictor: IntentPredictor | None
    blender: DscBlender | None
    adjuster: SubgoalAdjuster | None
    logs: dict[str, LogChannel]

    @property
    def mode(self) -> str:
        """``manual``, ``bsc`` or ``bsc_sa``."""
        return self.scenario.mode

    def log(self, context, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(t (N,), values (N, n)) of a logged signal."""
        log = self.logs[name].FindLog(context)
        return log.sample_times().copy(), log.data().T.copy()

    def cycles(self, context, params: MonitorParams | None = None) -> list[CycleResult]:
        """Finished cycles scored from the logged swing and truck load."""
        t, x = self.log(context, "state")
        _, load = self.log(context, "truck_load")
        return score_log(t, x[:, 0], load[:, 0], params or self.monitor.params)


@dataclass(frozen=True)
class ClosedLoop(ClosedLoopParts):
    """A built closed-loop diagram: :class:`ClosedLoopParts` and the ``diagram``."""

    diagram: Diagram


def _connect_if_present(builder, src_port, system: LeafSystem, name: str) -> None:
    if system.HasInputPort(name):
        builder.Connect(src_port, system.GetInputPort(name))


def add_closed_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    operator: LeafSystem,
    subgoals=None,
    meshcat: Meshcat | None = None,
) -> ClosedLoopParts:
    """Add the closed loop of ``scenario`` (its mode) to ``builder``.

    Args:
        builder: the diagram builder.
        scenario: the run's scenario.
        operator: the operator system (see the module docstring); added to ``builder`` here.
        subgoals: the nominal subgoal set, (K, 4) rad, or anything
            :meth:`~sc_drake.control.subgoals.SubgoalSet.from_any` reads (required in ``bsc``
            and ``bsc_sa``; in ``manual`` only drawn).
        meshcat: draw the machine, the terrain and the shared control in Meshcat.

    Raises:
        ValueError: an assisted mode without subgoals.
    """
    mode = scenario.mode
    if mode != "manual" and subgoals is None:
        raise ValueError(f"mode {mode!r} needs a subgoal set (got None)")
    shared = scenario.shared_control.to_params()
    period = scenario.control_period
    exc = add_excavator(builder, scenario, meshcat)
    state_port = exc.plant.get_state_output_port(exc.model)
    soil = builder.AddNamedSystem("soil", SoilModel(scenario.soil.to_params(), period=period))
    builder.Connect(state_port, soil.GetInputPort("state"))
    if meshcat is not None:
        add_terrain_visualizer(builder, soil, state_port, meshcat)
    if not operator.get_name():
        operator.set_name("operator")
    builder.AddSystem(operator)
    _connect_if_present(builder, state_port, operator, "state")
    _connect_if_present(builder, soil.GetOutputPort("terrain"), operator, "terrain")
    _connect_if_present(builder, soil.GetOutputPort("bucket_load"), operator, "bucket_load")
    u_h = operator.GetOutputPort("operator_command")

    predictor = blender = adjuster = None
    logged: dict = {}  # signal name -> output port, logged together at the end
    if mode == "manual":
        builder.Connect(u_h, exc.hydraulics.GetInputPort("valve_command"))
        u_b = u_h
    else:
        sg = SubgoalSet.from_any(subgoals)
        predictor = builder.AddNamedSystem(
            "intent_predictor", IntentPredictor(sg, shared.intent, period=period)
        )
        blender = builder.AddNamedSystem("dsc_blender", DscBlender(shared.blend, period=period))
        builder.Connect(state_port, predictor.GetInputPort("state"))
        builder.Connect(u_h, predictor.GetInputPort("operator_command"))
        builder.Connect(u_h, blender.GetInputPort("operator_command"))
        builder.Connect(state_port, blender.GetInputPort("state"))
        builder.Connect(predictor.GetOutputPort("target"), blender.GetInputPort("target"))
        builder.Connect(predictor.GetOutputPort("confidence"), blender.GetInputPort("confidence"))
        if mode == "bsc_sa":
            adjuster = builder.AddNamedSystem(
                "subgoal_adjuster", SubgoalAdjuster(sg, shared.adjust, period=period)
            )
            builder.Connect(state_port, adjuster.GetInputPort("state"))
            builder.Connect(u_h, adjuster.GetInputPort("operator_command"))
            builder.Connect(
                predictor.GetOutputPort("target_index"), adjuster.GetInputPort("target_index")
            )
            builder.Connect(
                predictor.GetOutputPort("last_visited"), adjuster.GetInputPort("last_visited")
            )
            builder.Connect(adjuster.GetOutputPort("subgoals"), predictor.GetInputPort("subgoals"))
            builder.Connect(adjuster.GetOutputPort("hold"), predictor.GetInputPort("hold"))
            builder.Connect(adjuster.GetOutputPort("hold"), blender.GetInputPort("hold"))
            logged["hold"] = adjuster.GetOutputPort("hold")
            logged["aehr"] = adjuster.GetOutputPort("aehr")
        u_b = blender.GetOutputPort("blended_command")
        builder.Connect(u_b, exc.hydraulics.GetInputPort("valve_command"))
        for name in ("target", "target_index", "confidence", "last_visited"):
            logged[name] = predictor.GetOutputPort(name)
        for name in ("assist_command", "blend_weight", "oem"):
            logged[name] = blender.GetOutputPort(name)

    if meshcat is not None and subgoals is not None:
        viz = builder.AddNamedSystem(
            "shared_control_viz",
            SharedControlVisualizer(meshcat, subgoals, assistance=mode != "manual"),
        )
        if predictor is not None:
            builder.Connect(
                predictor.GetOutputPort("target_index"), viz.GetInputPort("target_index")
            )
            builder.Connect(blender.GetOutputPort("blend_weight"), viz.GetInputPort("blend_weight"))
        if adjuster is not None:
            builder.Connect(adjuster.GetOutputPort("subgoals"), viz.GetInputPort("subgoals"))
            builder.Connect(adjuster.GetOutputPort("aehr"), viz.GetInputPort("aehr"))

    monitor = builder.AddNamedSystem(
        "task_monitor", TaskMonitor(scenario.monitor.to_params(), period=period)
    )
    builder.Connect(state_port, monitor.GetInputPort("state"))
    builder.Connect(soil.GetOutputPort("truck_load"), monitor.GetInputPort("truck_load"))

    logged["state"] = state_port
    logged["operator_command"] = u_h
    logged["blended_command"] = u_b
    for name in ("bucket_load", "truck_load", "spilled"):
        logged[name] = soil.GetOutputPort(name)
    for name in ("intended_target", "phase", "cycle"):
        if operator.HasOutputPort(name):
            logged[f"operator_{name}"] = operator.GetOutputPort(name)
    logged["monitor_cycle"] = monitor.GetOutputPort("cycle")
    # one sink for every signal, at the control period (see LogChannel)
    sizes = [port.size() for port in logged.values()]
    mux = builder.AddNamedSystem("logged_signals", Multiplexer(sizes))
    for i, port in enumerate(logged.values()):
        builder.Connect(port, mux.get_input_port(i))
    sink = LogVectorOutput(mux.get_output_port(0), builder, period)
    sink.set_name("log")
    logs: dict[str, LogChannel] = {}
    start = 0
    for name, size in zip(logged, sizes, strict=True):
        logs[name] = LogChannel(sink, slice(start, start + size))
        start += size
    return ClosedLoopParts(
        scenario=scenario,
        excavator=exc,
        operator=operator,
        soil=soil,
        monitor=monitor,
        predictor=predictor,
        blender=blender,
        adjuster=adjuster,
        logs=logs,
    )


def build_closed_loop(
    scenario: Scenario,
    operator: LeafSystem,
    subgoals=None,
    meshcat: Meshcat | None = None,
) -> ClosedLoop:
    """Build the closed loop of ``scenario`` (arguments as :func:`add_closed_loop`)."""
    builder = DiagramBuilder()
    parts = add_closed_loop(builder, scenario, operator, subgoals, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"closed_loop_{scenario.mode}")
    fields = {f.name: getattr(parts, f.name) for f in dataclasses.fields(parts)}
    return ClosedLoop(**fields, diagram=diagram)
