"""The excavator station: the machine and its worksite as one named sub-diagram.

:class:`ExcavatorStation` is what a controller drives: the plant and scene graph (with the
gravity feed-forward), the hydraulic actuator and its reference hold, the soil (the trench that
changes shape as it is dug, the bucket and the truck) and the task monitor, built from the
run's :class:`~sc_drake.sim.scenario.Scenario`. Given a Meshcat it also draws the machine, its
cylinders and the terrain.

Exported ports: :data:`STATION_PORTS`, the one table every station kind exports (sizes in
brackets; units in :mod:`sc_drake.machine.conventions`):

- in ``valve_command`` [4]: the valve opening per joint, [-1, 1];
- out ``state`` [8]: ``[q (rad), v (rad/s)]`` in joint order;
- out ``terrain`` (abstract): the soil's terrain (heightmap, m) for operators that look at it;
- out ``bucket_load``, ``truck_load``, ``spilled`` [1 each]: soil volumes, m³;
- out ``cycle`` [1]: cycles the task monitor has counted;
- out ``last_cycle_time`` [1], s, and ``last_cycle_dirt`` [1], kg: the last counted cycle.

The controller side never reaches inside: everything it needs comes through these ports, so a
twin with the same ports (a machine behind a network link, say) can stand in its place. What
a run may look at beyond the ports (the soil model, the task monitor, the Meshcat
visualizer) it finds by name (:data:`STATION_SYSTEMS`, :func:`find_subsystem`); a station kind
that has no such system simply has none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, System

from sc_drake.sim.builder import VISUALIZER_NAME, add_excavator
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.soil_system import SoilModel
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.viz.terrain import add_terrain_visualizer


@dataclass(frozen=True)
class StationPorts:
    """The ports of a station, in export order, grouped by what produces them.

    Attributes:
        inputs: input port names (``valve_command``, [-1, 1]).
        state: the machine's joint state output (``[q (rad), v (rad/s)]``, 8).
        terrain: the terrain output (abstract heightmap, m).
        volumes: the soil-volume outputs (1 each, m³), in the order of the LCM soil channel.
        monitor: the task monitor's outputs (cycles counted; last cycle's time, s, dirt, kg).
        sizes: port name → size (0: abstract).
    """

    inputs: tuple[str, ...]
    state: str
    terrain: str
    volumes: tuple[str, ...]
    monitor: tuple[str, ...]
    sizes: tuple[tuple[str, int], ...]

    def __post_init__(self) -> None:
        named = (*self.inputs, *self.outputs)
        if len(set(named)) != len(named) or sorted(named) != sorted(n for n, _ in self.sizes):
            raise ValueError(f"StationPorts: expected one size per port name, got {self.sizes}")

    @property
    def outputs(self) -> tuple[str, ...]:
        """Every output port name, in export order."""
        return (self.state, self.terrain, *self.volumes, *self.monitor)

    def size(self, name: str) -> int:
        """The size of port ``name`` (0: abstract); KeyError for a name not in the table."""
        return dict(self.sizes)[name]


#: The station's port table: what :class:`ExcavatorStation` and its LCM twin
#: (:class:`~sc_drake.sim.lcm_station.ExcavatorStationInterface`) both export.
STATION_PORTS = StationPorts(
    inputs=("valve_command",),
    state="state",
    terrain="terrain",
    volumes=("bucket_load", "truck_load", "spilled"),
    monitor=("cycle", "last_cycle_time", "last_cycle_dirt"),
    sizes=(
        ("valve_command", 4),
        ("state", 8),
        ("terrain", 0),
        ("bucket_load", 1),
        ("truck_load", 1),
        ("spilled", 1),
        ("cycle", 1),
        ("last_cycle_time", 1),
        ("last_cycle_dirt", 1),
    ),
)


@dataclass(frozen=True)
class StationSystems:
    """Names of the systems inside a station that a run may look at (not part of the ports).

    Attributes:
        soil: the :class:`~sc_drake.systems.soil_system.SoilModel` (simulated station only).
        monitor: the :class:`~sc_drake.systems.task_monitor.TaskMonitor` (every kind).
        visualizer: the ``MeshcatVisualizer`` of the machine (simulated station with Meshcat).
    """

    soil: str = "soil"
    monitor: str = "task_monitor"
    visualizer: str = VISUALIZER_NAME


#: The names :func:`find_subsystem` looks for in a station.
STATION_SYSTEMS = StationSystems()


def find_subsystem(diagram: Diagram, name: str, *, nested: bool = False) -> System | None:
    """The subsystem of ``diagram`` named ``name``, or None when it has none.

    Args:
        diagram: the diagram to look in (any other system has no subsystems: None).
        name: the subsystem's name (:meth:`System.get_name`).
        nested: also look inside the sub-diagrams, depth first, in the order they were added.
    """
    if not isinstance(diagram, Diagram):
        return None
    if diagram.HasSubsystemNamed(name):
        return diagram.GetSubsystemByName(name)
    if nested:
        for system in diagram.GetSystems():
            found = find_subsystem(system, name, nested=True)
            if found is not None:
                return found
    return None


class ExcavatorStation(Diagram):
    """The machine, the hydraulics, the soil and the task monitor of ``scenario``.

    Args:
        scenario: the run's scenario (its ``plant``, ``hydraulics``, ``soil``, ``monitor`` and
            ``control_period`` sections are read here).
        meshcat: draw the machine, its cylinders and the terrain in this Meshcat.

    Attributes:
        scenario: the scenario it was built from.
        plant, scene_graph, model: the MultibodyPlant, its SceneGraph and the excavator's
            model instance.
        hydraulics, reference_hold: the hydraulic actuator and the ramp to the plant's
            desired state.
        visualizer: the MeshcatVisualizer (None without Meshcat).
        soil: the soil model (its context holds the terrain: :meth:`SoilModel.set_heights`).
        monitor: the task monitor.
    """

    def __init__(self, scenario: Scenario | None = None, meshcat: Meshcat | None = None) -> None:
        super().__init__()
        scenario = scenario or Scenario()
        self.scenario = scenario
        builder = DiagramBuilder()
        exc = add_excavator(builder, scenario, meshcat)
        state = exc.plant.get_state_output_port(exc.model)
        period = scenario.control_period
        soil = builder.AddNamedSystem(
            STATION_SYSTEMS.soil, SoilModel(scenario.soil.to_params(), period=period)
        )
        builder.Connect(state, soil.GetInputPort("state"))
        if meshcat is not None:
            add_terrain_visualizer(builder, soil, state, meshcat)
        monitor = builder.AddNamedSystem(
            STATION_SYSTEMS.monitor, TaskMonitor(scenario.monitor.to_params(), period=period)
        )
        builder.Connect(state, monitor.GetInputPort("state"))
        builder.Connect(soil.GetOutputPort("truck_load"), monitor.GetInputPort("truck_load"))

        ports = STATION_PORTS
        (valve,) = ports.inputs
        builder.ExportInput(exc.hydraulics.GetInputPort(valve), valve)
        builder.ExportOutput(state, ports.state)
        for name in (ports.terrain, *ports.volumes):
            builder.ExportOutput(soil.GetOutputPort(name), name)
        for name in ports.monitor:
            builder.ExportOutput(monitor.GetOutputPort(name), name)
        builder.BuildInto(self)
        self.set_name("excavator_station")
        self.plant = exc.plant
        self.scene_graph = exc.scene_graph
        self.model = exc.model
        self.hydraulics = exc.hydraulics
        self.reference_hold = exc.reference_hold
        self.visualizer = exc.visualizer
        self.soil = soil
        self.monitor = monitor

    def terrain_heights(self, root_context) -> np.ndarray:
        """The terrain heightmap now, m, (nx, ny) (a copy)."""
        soil_ctx = self.soil.GetMyContextFromRoot(root_context)
        return self.soil.get_soil(soil_ctx).terrain.heights.copy()

    def set_terrain_heights(self, root_context, heights: np.ndarray) -> None:
        """Replace the terrain heightmap, m, (nx, ny), in ``root_context`` (mutable)."""
        self.soil.set_heights(self.soil.GetMyMutableContextFromRoot(root_context), heights)
