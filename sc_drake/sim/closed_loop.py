"""The closed loop in the three modes: an operator, a shared controller and a station.

    operator ──u_h──► SharedController ──u_b──► [gate] ──valve_command──► ExcavatorStation
       ▲                    ▲  state                                          │
       └── state, terrain, bucket load ◄──────────────────────────────────────┘
                                      loggers, Meshcat overlays

The closed loop only wires three parts, each a named system:

- the **operator**: any system with an ``operator_command`` output (4) — the simulated
  :class:`~sc_drake.systems.operator_system.OperatorModel`, or a person's device
  (:class:`~sc_drake.systems.teleop.MeshcatOperatorInput`) — and optional ``state``,
  ``terrain`` and ``bucket_load`` inputs, which are connected when present;
- the **controller**, :class:`~sc_drake.sim.controller.SharedController` for the scenario's
  mode (``manual``: a pass-through; ``bsc``: intent prediction + DSC blending toward the
  nominal subgoals; ``bsc_sa``: ``bsc`` plus the subgoal adjuster);
- the **station**, :class:`~sc_drake.sim.station.ExcavatorStation`: plant, hydraulics, soil
  and task monitor; or its twin over LCM. The loop uses the station's ports
  (:data:`~sc_drake.sim.station.STATION_PORTS`) and finds its soil model, task monitor and
  Meshcat visualizer by name (:data:`~sc_drake.sim.station.STATION_SYSTEMS`); a kind without
  one of them gives None there.

An optional **gate** goes between the controller and the station: any system with a
``command`` input (4) and a ``valve_command`` output (4), such as teleop's
:class:`~sc_drake.systems.teleop.ValveGate`; its other inputs are the caller's to connect.

Everything else comes from the :class:`~sc_drake.sim.scenario.Scenario`: the mode, the
control period, the machine, the soil, the task monitor and the shared controller.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.systems.framework import Diagram, DiagramBuilder, System
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, VectorLogSink

from sc_drake.sim.controller import SharedController
from sc_drake.sim.lcm_station import ExcavatorStationInterface, make_station
from sc_drake.sim.scenario import Scenario
from sc_drake.sim.station import (
    STATION_PORTS,
    STATION_SYSTEMS,
    ExcavatorStation,
    find_subsystem,
)
from sc_drake.systems.shared_control import DscBlender, IntentPredictor, SubgoalAdjuster
from sc_drake.systems.soil_system import SoilModel
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.task.monitor import CycleResult, MonitorParams, score_log
from sc_drake.viz.shared_control_viz import SharedControlVisualizer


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
    """The parts :func:`add_closed_loop` added, and the loop's logs.

    Attributes:
        scenario: the scenario the loop was built from.
        station: the excavator station (plant, hydraulics, soil, task monitor).
        controller: the shared controller of the mode.
        operator: the operator system (simulated or a person's device).
        gate: the system between controller and station (None: none).
        logs: signal name → its channel of the loop's log sink (see :class:`LogChannel`).
    """

    scenario: Scenario
    station: ExcavatorStation | ExcavatorStationInterface
    controller: SharedController
    operator: System
    gate: System | None
    logs: dict[str, LogChannel]

    @property
    def mode(self) -> str:
        """``manual``, ``bsc`` or ``bsc_sa``."""
        return self.scenario.mode

    @property
    def soil(self) -> SoilModel | None:
        """The station's soil model, found by name (None when the station is a machine over
        LCM: the soil is at the machine)."""
        return find_subsystem(self.station, STATION_SYSTEMS.soil)

    @property
    def visualizer(self) -> MeshcatVisualizer | None:
        """The station's Meshcat visualizer of the machine, found by name.

        None without a Meshcat, and whenever the station is a twin over LCM: the interface
        draws nothing (in ``lcm_loopback`` the simulated machine beside it does, see
        :attr:`ClosedLoop.visualizer`; in ``lcm`` the machine is another process and draws in
        its own Meshcat, if any).
        """
        return find_subsystem(self.station, STATION_SYSTEMS.visualizer)

    def terrain(self, context):
        """The station's terrain now (a :class:`~sc_drake.soil.heightmap.TerrainView`)."""
        return self.station.GetOutputPort(STATION_PORTS.terrain).Eval(
            self.station.GetMyContextFromRoot(context)
        )

    def simulated_station(self) -> ExcavatorStation:
        """The simulated station, or a ValueError naming what the run needs it for."""
        if not isinstance(self.station, ExcavatorStation):
            raise ValueError(
                "this needs the simulated station (Scenario.station.kind 'sim'), not "
                f"{type(self.station).__name__}"
            )
        return self.station

    @property
    def monitor(self) -> TaskMonitor | None:
        """The station's task monitor, found by name (every station kind shipped has one)."""
        return find_subsystem(self.station, STATION_SYSTEMS.monitor)

    @property
    def predictor(self) -> IntentPredictor | None:
        """The controller's intent predictor (None in ``manual``)."""
        return self.controller.predictor

    @property
    def blender(self) -> DscBlender | None:
        """The controller's DSC blender (None in ``manual``)."""
        return self.controller.blender

    @property
    def adjuster(self) -> SubgoalAdjuster | None:
        """The controller's subgoal adjuster (``bsc_sa`` only, else None)."""
        return self.controller.adjuster

    def log(self, context, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(t (N,), values (N, n)) of a logged signal."""
        log = self.logs[name].FindLog(context)
        return log.sample_times().copy(), log.data().T.copy()

    def cycles(self, context, params: MonitorParams | None = None) -> list[CycleResult]:
        """Finished cycles scored from the logged swing and truck load (by ``params``;
        default: the station's task monitor's, else the scenario's cycle rule)."""
        t, x = self.log(context, "state")
        _, load = self.log(context, "truck_load")
        if params is None:
            monitor = self.monitor
            params = self.scenario.monitor.to_params() if monitor is None else monitor.params
        return score_log(t, x[:, 0], load[:, 0], params)


@dataclass(frozen=True)
class ClosedLoop(ClosedLoopParts):
    """A built closed-loop diagram: :class:`ClosedLoopParts` and the ``diagram``."""

    diagram: Diagram

    @property
    def visualizer(self) -> MeshcatVisualizer | None:
        """The machine's Meshcat visualizer anywhere in the loop, found by name: the
        station's, or in ``lcm_loopback`` the simulated machine's beside the interface.

        None without a Meshcat, and in ``lcm``: the machine runs in another process.
        """
        return find_subsystem(self.diagram, STATION_SYSTEMS.visualizer, nested=True)


#: Controller outputs logged, when the controller has them.
CONTROLLER_LOGGED = (
    "hold",
    "aehr",
    "target",
    "target_index",
    "confidence",
    "last_visited",
    "assist_command",
    "blend_weight",
    "oem",
)


def _connect_operator(builder, operator: System, station: ExcavatorStation) -> None:
    """Add the operator and feed it the station's outputs it has inputs for."""
    if not operator.get_name():
        operator.set_name("operator")
    builder.AddSystem(operator)
    for name in ("state", "terrain", "bucket_load"):
        if operator.HasInputPort(name):
            builder.Connect(station.GetOutputPort(name), operator.GetInputPort(name))


def _add_overlay(builder, meshcat: Meshcat, subgoals, controller: SharedController) -> None:
    """The subgoals (and, when assisted, the target, p* and the AEHR box) in Meshcat."""
    viz = builder.AddNamedSystem(
        "shared_control_viz",
        SharedControlVisualizer(meshcat, subgoals, assistance=controller.predictor is not None),
    )
    for name in ("target_index", "blend_weight", "subgoals", "aehr"):
        if controller.HasOutputPort(name):
            builder.Connect(controller.GetOutputPort(name), viz.GetInputPort(name))


def _add_log(builder, logged: dict, period: float) -> dict[str, LogChannel]:
    """One sink for every signal in ``logged`` (name → output port), at ``period`` s."""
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
    return logs


def _logged_ports(station, controller, operator) -> dict:
    """Signal name → output port of every signal the loop logs."""
    logged = {
        n: controller.GetOutputPort(n) for n in CONTROLLER_LOGGED if controller.HasOutputPort(n)
    }
    logged["state"] = station.GetOutputPort(STATION_PORTS.state)
    logged["operator_command"] = operator.GetOutputPort("operator_command")
    logged["blended_command"] = controller.GetOutputPort("blended_command")
    for name in STATION_PORTS.volumes:
        logged[name] = station.GetOutputPort(name)
    for name in ("intended_target", "phase", "cycle"):
        if operator.HasOutputPort(name):
            logged[f"operator_{name}"] = operator.GetOutputPort(name)
    logged["monitor_cycle"] = station.GetOutputPort("cycle")
    if station.HasOutputPort("link_status"):  # a machine over LCM
        logged["station_link"] = station.GetOutputPort("link_status")
    return logged


def add_closed_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    operator: System,
    subgoals=None,
    meshcat: Meshcat | None = None,
    gate: System | None = None,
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
        gate: a system between the controller's ``blended_command`` and the station's
            ``valve_command`` (its ``command`` input and ``valve_command`` output are wired
            here, its other inputs are the caller's); added to ``builder`` here.

    Raises:
        ValueError: an assisted mode without subgoals.
    """
    controller = builder.AddSystem(SharedController(scenario, subgoals))
    station = make_station(builder, scenario, meshcat)
    _connect_operator(builder, operator, station)
    u_h = operator.GetOutputPort("operator_command")
    builder.Connect(u_h, controller.GetInputPort("operator_command"))
    if controller.HasInputPort("state"):
        builder.Connect(
            station.GetOutputPort(STATION_PORTS.state), controller.GetInputPort("state")
        )
    if controller.HasInputPort("intended_goal"):
        if not operator.HasOutputPort("intended_target"):
            raise ValueError(
                "shared_control.intent_source 'oracle' needs a simulated operator (one with an "
                "'intended_target' output)"
            )
        builder.Connect(
            operator.GetOutputPort("intended_target"), controller.GetInputPort("intended_goal")
        )
    u_b = controller.GetOutputPort("blended_command")
    if gate is not None:
        builder.AddSystem(gate)
        builder.Connect(u_b, gate.GetInputPort("command"))
        u_b = gate.GetOutputPort("valve_command")
    (valve,) = STATION_PORTS.inputs
    builder.Connect(u_b, station.GetInputPort(valve))
    if meshcat is not None and subgoals is not None:
        _add_overlay(builder, meshcat, subgoals, controller)
    logs = _add_log(builder, _logged_ports(station, controller, operator), scenario.control_period)
    return ClosedLoopParts(scenario, station, controller, operator, gate, logs)


def build_closed_loop(
    scenario: Scenario,
    operator: System,
    subgoals=None,
    meshcat: Meshcat | None = None,
    builder: DiagramBuilder | None = None,
) -> ClosedLoop:
    """Build the closed loop of ``scenario`` (arguments as :func:`add_closed_loop`).

    ``builder``: a builder that already holds systems of the caller's (e.g. a clock of
    stopping points); a new one by default.
    """
    builder = builder or DiagramBuilder()
    parts = add_closed_loop(builder, scenario, operator, subgoals, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"closed_loop_{scenario.mode}")
    fields = {f.name: getattr(parts, f.name) for f in dataclasses.fields(parts)}
    return ClosedLoop(**fields, diagram=diagram)
