"""The station over LCM: an interface twin of the station for the controller, and the
simulated machine that answers it.

:class:`ExcavatorStationInterface` has the ports of
:class:`~sc_drake.sim.station.ExcavatorStation` (and one more, ``link_status``), so the same
controller and operator drive it. Inside, it publishes ``valve_command`` on the command
channel and subscribes to the machine's joint state, soil volumes and terrain. Its state is
the last valid message of each channel with its receive time. A joint state older than
``StationConfig.timeout``, a malformed one, or none yet, holds the machine: the command sent
is zero (not the last one). When valid states arrive again, the controller's command goes
through again at once. The task monitor runs on this side, on the received state and truck
load.

:class:`LcmExcavatorMachine` is :class:`~sc_drake.sim.station.ExcavatorStation` behind an LCM
adapter: it publishes the state, soil and terrain channels and subscribes to the command
channel. A command older than the timeout holds the valves (zero), so a controller that stops
stops the machine. It is what ``sc-drake machine`` runs, and what a board at a real machine
does (docs/hardware.md gives the channels and a worked example).

:func:`make_station` adds the station a scenario asks for (``Scenario.station.kind``) to a
builder.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    ConstantValueSource,
    ConstantVectorSource,
    Demultiplexer,
    Multiplexer,
)

from sc_drake.machine.conventions import JOINT_NAMES, POSITION_COLUMNS
from sc_drake.sim.scenario import Scenario
from sc_drake.sim.station import STATION_PORTS, STATION_SYSTEMS, ExcavatorStation
from sc_drake.soil.model import Soil
from sc_drake.systems.lcm_io import (
    LcmSignalPublisher,
    LcmSignalReceiver,
    LcmTerrainPublisher,
    LcmTerrainReceiver,
)
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.systems.teleop import ValveGate

#: Value names of the joint-state channel: q (rad) then v (rad/s), in joint order.
STATE_NAMES = POSITION_COLUMNS + tuple(f"v_{j}" for j in JOINT_NAMES)
#: Value names of the command channel: the valve opening per joint, [-1, 1].
COMMAND_NAMES = tuple(f"valve_{j}" for j in JOINT_NAMES)
#: Value names of the soil channel, m³.
SOIL_NAMES = ("bucket_load_m3", "truck_load_m3", "spilled_m3")
#: The station's soil-volume ports, in the soil channel's order (:data:`SOIL_NAMES`).
SOIL_PORTS = STATION_PORTS.volumes


def fresh_terrain(scenario: Scenario):
    """The scenario's fresh trench as a terrain view (the heightmap's grid and start)."""
    return Soil(scenario.soil.to_params()).terrain


class ExcavatorStationInterface(Diagram):
    """The station's twin over LCM (see the module docstring).

    Args:
        scenario: the run's scenario (``station`` gives channels, periods and the timeout;
            ``control_period`` the command's period; ``monitor`` the cycle rule).
        lcm: the ``DrakeLcm`` (default: one on ``scenario.station.lcm_url``).

    Ports: :data:`~sc_drake.sim.station.STATION_PORTS`, and ``link_status`` (4: live, hold
    reason, age of the last state s, state messages) of the state channel.

    Systems a run may find by name (:data:`~sc_drake.sim.station.STATION_SYSTEMS`): the task
    monitor only. The soil model and the machine's drawing are at the machine, not here.
    """

    def __init__(self, scenario: Scenario, lcm: DrakeLcm | None = None) -> None:
        super().__init__()
        cfg = scenario.station
        self.lcm = lcm or DrakeLcm(cfg.lcm_url)
        period = scenario.control_period
        builder = DiagramBuilder()
        q0 = np.array(scenario.plant.initial_q)
        self.state_receiver = builder.AddNamedSystem(
            "state_receiver",
            LcmSignalReceiver(
                self.lcm, cfg.state_channel, STATE_NAMES, period, cfg.timeout,
                initial=np.concatenate([q0, np.zeros(len(q0))]),
            ),
        )  # fmt: skip
        gate = builder.AddNamedSystem("hold_gate", ValveGate("valve_command"))
        builder.Connect(
            self.state_receiver.GetOutputPort("link_status"), gate.GetInputPort("link_status")
        )
        self.command_publisher = builder.AddNamedSystem(
            "command_publisher",
            LcmSignalPublisher(self.lcm, cfg.command_channel, COMMAND_NAMES, period),
        )
        builder.Connect(
            gate.GetOutputPort("valve_command"), self.command_publisher.get_input_port()
        )
        (valve,) = STATION_PORTS.inputs
        builder.ExportInput(gate.GetInputPort("valve_command"), valve)
        state = self.state_receiver.GetOutputPort("value")
        builder.ExportOutput(state, STATION_PORTS.state)
        volumes = self._add_soil_and_terrain(builder, scenario)
        monitor = builder.AddNamedSystem(
            STATION_SYSTEMS.monitor, TaskMonitor(scenario.monitor.to_params(), period=period)
        )
        builder.Connect(state, monitor.GetInputPort("state"))
        builder.Connect(volumes[SOIL_PORTS.index("truck_load")], monitor.GetInputPort("truck_load"))
        for name in STATION_PORTS.monitor:
            builder.ExportOutput(monitor.GetOutputPort(name), name)
        builder.ExportOutput(self.state_receiver.GetOutputPort("link_status"), "link_status")
        builder.BuildInto(self)
        self.set_name("excavator_station_interface")
        self.scenario = scenario
        self.gate = gate
        #: The simulated machine at the other end (``lcm_loopback`` only), else None.
        self.machine: LcmExcavatorMachine | None = None

    def _add_soil_and_terrain(self, builder: DiagramBuilder, scenario: Scenario):
        """The ``terrain`` and soil-volume outputs: received, or fixed when the machine has
        none (the fresh trench; zero volumes). Returns the soil volumes' ports."""
        cfg, period = scenario.station, scenario.control_period
        template = fresh_terrain(scenario)
        terrain = _received_or_fixed(
            builder,
            cfg.machine_has_terrain,
            ("terrain_receiver", "terrain"),
            lambda: LcmTerrainReceiver(
                self.lcm, cfg.terrain_channel, template, period, cfg.timeout
            ),
            ("fresh_terrain", lambda: ConstantValueSource(AbstractValue.Make(template))),
        )
        builder.ExportOutput(terrain, STATION_PORTS.terrain)
        volumes = _received_or_fixed(
            builder,
            cfg.machine_has_soil,
            ("soil_receiver", "value"),
            lambda: LcmSignalReceiver(self.lcm, cfg.soil_channel, SOIL_NAMES, period, cfg.timeout),
            ("no_soil", lambda: ConstantVectorSource(np.zeros(len(SOIL_NAMES)))),
        )
        demux = builder.AddNamedSystem("soil_volumes", Demultiplexer(len(SOIL_NAMES)))
        builder.Connect(volumes, demux.get_input_port())
        ports = [demux.get_output_port(i) for i in range(len(SOIL_NAMES))]
        for name, port in zip(SOIL_PORTS, ports, strict=True):
            builder.ExportOutput(port, name)
        return ports


def _received_or_fixed(builder, received: bool, receiver, make_receiver, fixed):
    """The output port of a receiver (``receiver`` = (system name, port name), built by
    ``make_receiver``) when the machine sends the reading, else of a fixed source (``fixed`` =
    (system name, factory))."""
    if received:
        name, port = receiver
        return builder.AddNamedSystem(name, make_receiver()).GetOutputPort(port)
    name, make = fixed
    return builder.AddNamedSystem(name, make()).get_output_port()


class LcmExcavatorMachine(Diagram):
    """The simulated machine over LCM (see the module docstring).

    Args:
        scenario: the run's scenario (the station as simulated, and ``station``'s channels).
        lcm: the ``DrakeLcm`` (default: one on ``scenario.station.lcm_url``).
        meshcat: draw the machine and the terrain.

    Ports: the station's outputs, passed through (for logs), and ``command_status`` (4) of
    the command channel, in the link-status layout.
    """

    def __init__(self, scenario: Scenario, lcm: DrakeLcm | None = None,
                 meshcat: Meshcat | None = None) -> None:  # fmt: skip
        super().__init__()
        cfg = scenario.station
        self.lcm = lcm or DrakeLcm(cfg.lcm_url)
        builder = DiagramBuilder()
        station = builder.AddSystem(ExcavatorStation(scenario, meshcat))
        receiver = builder.AddNamedSystem(
            "command_receiver",
            LcmSignalReceiver(
                self.lcm, cfg.command_channel, COMMAND_NAMES, scenario.control_period,
                cfg.timeout,
            ),
        )  # fmt: skip
        gate = builder.AddNamedSystem("hold_gate", ValveGate())
        builder.Connect(receiver.GetOutputPort("value"), gate.GetInputPort("command"))
        builder.Connect(receiver.GetOutputPort("link_status"), gate.GetInputPort("link_status"))
        builder.Connect(gate.GetOutputPort("valve_command"), station.GetInputPort("valve_command"))
        self.publishers = self._add_publishers(builder, scenario, station)
        for i in range(station.num_output_ports()):
            port = station.get_output_port(i)
            builder.ExportOutput(port, port.get_name())
        builder.ExportOutput(gate.GetOutputPort("valve_command"), "valve_command")
        builder.ExportOutput(receiver.GetOutputPort("link_status"), "command_status")
        builder.BuildInto(self)
        self.set_name("lcm_excavator_machine")
        self.station, self.command_receiver = station, receiver

    def _add_publishers(self, builder, scenario: Scenario, station: ExcavatorStation) -> dict:
        cfg = scenario.station
        state = builder.AddNamedSystem(
            "state_publisher",
            LcmSignalPublisher(self.lcm, cfg.state_channel, STATE_NAMES, cfg.state_period),
        )
        builder.Connect(station.GetOutputPort(STATION_PORTS.state), state.get_input_port())
        publishers = {"state": state}
        if cfg.machine_has_soil:
            mux = builder.AddNamedSystem("soil_volumes", Multiplexer(len(SOIL_NAMES)))
            for i, name in enumerate(SOIL_PORTS):
                builder.Connect(station.GetOutputPort(name), mux.get_input_port(i))
            soil = builder.AddNamedSystem(
                "soil_publisher",
                LcmSignalPublisher(self.lcm, cfg.soil_channel, SOIL_NAMES, cfg.state_period),
            )
            builder.Connect(mux.get_output_port(), soil.get_input_port())
            publishers["soil"] = soil
        if cfg.machine_has_terrain:
            terrain = builder.AddNamedSystem(
                "terrain_publisher",
                LcmTerrainPublisher(
                    self.lcm, cfg.terrain_channel, fresh_terrain(scenario), cfg.terrain_period
                ),
            )
            builder.Connect(station.GetOutputPort(STATION_PORTS.terrain), terrain.get_input_port())
            publishers["terrain"] = terrain
        return publishers


def make_station(builder: DiagramBuilder, scenario: Scenario, meshcat: Meshcat | None = None):
    """Add the station ``scenario.station.kind`` asks for to ``builder``; return the system
    whose ports the controller drives.

    - ``sim``: :class:`~sc_drake.sim.station.ExcavatorStation` (drawn in ``meshcat``);
    - ``lcm``: :class:`ExcavatorStationInterface` on ``scenario.station.lcm_url``;
    - ``lcm_loopback``: the interface and an :class:`LcmExcavatorMachine` (drawn in
      ``meshcat``), both in ``builder``, over one ``memq://`` LCM.
    """
    kind = scenario.station.kind
    if kind == "sim":
        return builder.AddSystem(ExcavatorStation(scenario, meshcat))
    if kind == "lcm":
        return builder.AddSystem(ExcavatorStationInterface(scenario))
    lcm = DrakeLcm("memq://")
    machine = builder.AddSystem(LcmExcavatorMachine(scenario, lcm, meshcat))
    interface = builder.AddSystem(ExcavatorStationInterface(scenario, lcm))
    interface.machine = machine  # the other end of the link, for runs that look at both
    return interface
