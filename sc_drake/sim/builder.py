"""The excavator's building blocks: plant + scene graph + hydraulics + site (+ Meshcat).

:class:`~sc_drake.sim.station.ExcavatorStation` assembles them, with the soil and the task
monitor, into the station sub-diagram.

Every function takes the run's :class:`~sc_drake.sim.scenario.Scenario` (its ``plant`` and
``hydraulics`` sections are read here).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sc_drake.machine.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.sim.scenario import Scenario, data_dir
from sc_drake.systems.hydraulic_actuator import HydraulicActuator, reference_hold
from sc_drake.viz.excavator_viz import CylinderVisualizer

#: Name of the machine's ``MeshcatVisualizer`` (:func:`add_excavator`, with a Meshcat).
VISUALIZER_NAME = "meshcat_visualizer"


def models_dir() -> Path:
    """Folder of the shipped models (with ``package.xml``): the source tree's ``models/`` when
    run from a checkout, otherwise the installed ``sc_drake.models`` data package
    (:func:`~sc_drake.sim.scenario.data_dir`)."""
    return data_dir("sc_drake.models", "models")


def configure_parser(parser: Parser) -> Parser:
    """Register the ``sc_drake`` package so that ``package://sc_drake/...`` resolves."""
    if not parser.package_map().Contains("sc_drake"):
        parser.package_map().AddPackageXml(str(models_dir() / "package.xml"))
    return parser


@dataclass
class ExcavatorHandles:
    """Systems added by :func:`add_excavator` (``reference_hold``: the C++ ramp from the
    actuator's reference to the plant's desired state, see
    :func:`~sc_drake.systems.hydraulic_actuator.reference_hold`)."""

    plant: MultibodyPlant
    scene_graph: object
    hydraulics: HydraulicActuator
    reference_hold: object
    visualizer: MeshcatVisualizer | None
    model: object


def add_plant(builder: DiagramBuilder, scenario: Scenario) -> tuple[MultibodyPlant, object, object]:
    """Add the finalized plant (excavator welded on the site, PD actuators) and scene graph.

    Returns:
        (plant, scene_graph, excavator model instance).
    """
    config = scenario.plant
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, config.time_step)
    plant.set_discrete_contact_approximation(
        DiscreteContactApproximation.__members__[config.contact_approximation]
    )
    parser = configure_parser(Parser(plant))
    (model,) = parser.AddModels(url="package://sc_drake/excavator.urdf")
    parser.AddModels(url="package://sc_drake/site.urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("undercarriage"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("site"))
    for i in range(plant.num_actuators()):
        act = plant.get_joint_actuator(JointActuatorIndex(i))
        k = JOINT_NAMES.index(act.joint().name())
        if k != i:
            raise RuntimeError("actuator order differs from the joint order")
        act.set_controller_gains(PdControllerGains(p=config.pd_kp[k], d=config.pd_kd[k]))
    plant.Finalize()
    for k, name in enumerate(JOINT_NAMES):
        plant.GetJointByName(name).set_default_angle(config.initial_q[k])
    return plant, scene_graph, model


def add_actuation_feedforward(
    builder: DiagramBuilder, plant: MultibodyPlant, model, scenario: Scenario
) -> None:
    """Connect the plant's actuation input: gravity feed-forward, or zero (see
    :class:`~sc_drake.sim.scenario.PlantConfig`)."""
    if scenario.plant.gravity_compensation:
        gcomp = builder.AddNamedSystem(
            "gravity_compensation",
            InverseDynamics(plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation),
        )
        builder.Connect(plant.get_state_output_port(model), gcomp.get_input_port(0))
        builder.Connect(gcomp.get_output_port(0), plant.get_actuation_input_port(model))
    else:
        zero = builder.AddSystem(ConstantVectorSource(np.zeros(NUM_JOINTS)))
        builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(model))


def add_excavator(
    builder: DiagramBuilder, scenario: Scenario, meshcat: Meshcat | None = None
) -> ExcavatorHandles:
    """Add the excavator, the site, the hydraulics and optionally Meshcat to ``builder``.

    The hydraulic actuator's ``valve_command`` input is left unconnected for the caller.
    """
    plant, scene_graph, model = add_plant(builder, scenario)
    params = scenario.hydraulics.to_params()
    hydraulics = builder.AddNamedSystem(
        "hydraulics", HydraulicActuator(params, initial_q=np.array(scenario.plant.initial_q))
    )
    hold = builder.AddNamedSystem(
        "hydraulic_reference_hold",
        reference_hold(
            params.period,
            scenario.plant.time_step,
            hydraulics.initial_reference(np.array(scenario.plant.initial_q)),
        ),
    )
    builder.Connect(hydraulics.GetOutputPort("rate"), hold.get_input_port())
    builder.Connect(hold.get_output_port(), plant.get_desired_state_input_port(model))
    add_actuation_feedforward(builder, plant, model, scenario)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder,
            scene_graph,
            meshcat,
            MeshcatVisualizerParams(role=Role.kIllustration, prefix="visualizer"),
        )
        visualizer.set_name(VISUALIZER_NAME)
        cylinders = builder.AddNamedSystem("cylinder_visualizer", CylinderVisualizer(meshcat))
        builder.Connect(plant.get_state_output_port(model), cylinders.get_input_port(0))
    return ExcavatorHandles(plant, scene_graph, hydraulics, hold, visualizer, model)
