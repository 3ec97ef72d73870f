"""The excavator station: the machine and its worksite as one named sub-diagram.

:class:`ExcavatorStation` is what a controller drives: the plant and scene graph (with the
gravity feed-forward), the hydraulic actuator and its reference hold, the soil (the trench that
changes shape as it is dug, the bucket and the truck) and the task monitor, built from the
run's :class:`~sc_drake.sim.scenario.Scenario`. Given a Meshcat it also draws the machine, its
cylinders and the terrain.

Exported ports (sizes in brackets; units in :mod:`sc_drake.machine.conventions`):

- in ``valve_command`` [4]: the valve opening per joint, [-1, 1];
- out ``state`` [8]: ``[q (rad), v (rad/s)]`` in joint order;
- out ``terrain`` (abstract): the soil's terrain (heightmap, m) for operators that look at it;
- out ``bucket_load``, ``truck_load``, ``spilled`` [1 each]: soil volumes, m³;
- out ``cycle`` [1]: cycles the task monitor has counted;
- out ``last_cycle_time`` [1], s, and ``last_cycle_dirt`` [1], kg: the last counted cycle.

The controller side never reaches inside: everything it needs comes through these ports, so a
twin with the same ports (a machine behind a network link, say) can stand in its place.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder

from sc_drake.sim.builder import add_excavator
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.soil_system import SoilModel
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.viz.terrain import add_terrain_visualizer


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
        soil = builder.AddNamedSystem("soil", SoilModel(scenario.soil.to_params(), period=period))
        builder.Connect(state, soil.GetInputPort("state"))
        if meshcat is not None:
            add_terrain_visualizer(builder, soil, state, meshcat)
        monitor = builder.AddNamedSystem(
            "task_monitor", TaskMonitor(scenario.monitor.to_params(), period=period)
        )
        builder.Connect(state, monitor.GetInputPort("state"))
        builder.Connect(soil.GetOutputPort("truck_load"), monitor.GetInputPort("truck_load"))

        builder.ExportInput(exc.hydraulics.GetInputPort("valve_command"), "valve_command")
        builder.ExportOutput(state, "state")
        for name in ("terrain", "bucket_load", "truck_load", "spilled"):
            builder.ExportOutput(soil.GetOutputPort(name), name)
        for name in ("cycle", "last_cycle_time", "last_cycle_dirt"):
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
