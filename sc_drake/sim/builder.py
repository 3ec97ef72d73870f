"""Builds the excavator diagram: plant + scene graph + hydraulics + site (+ Meshcat).

Scenarios are :class:`Scenario` dataclasses, documented field by field and loaded from YAML in
``diagrams/`` with ``pydrake.common.yaml.yaml_load_typed`` (:func:`load_scenario`).
"""

# No `from __future__ import annotations`: yaml_load_typed needs real type objects.

import dataclasses as dc
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sc_drake.machine.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.machine.hydraulics import HydraulicParams
from sc_drake.systems.hydraulic_actuator import HydraulicActuator
from sc_drake.viz.excavator_viz import CylinderVisualizer


@dataclass
class HydraulicsConfig:
    """YAML view of :class:`sc_drake.machine.hydraulics.HydraulicParams` (see its docstring)."""

    rated_rates: list[float] = field(default_factory=lambda: list(HydraulicParams().rated_rates))
    dead_band: list[float] = field(default_factory=lambda: list(HydraulicParams().dead_band))
    spool_tau: float = HydraulicParams().spool_tau
    pump_share: float = HydraulicParams().pump_share
    period: float = HydraulicParams().period

    def to_params(self) -> HydraulicParams:
        return HydraulicParams(
            rated_rates=tuple(self.rated_rates),
            dead_band=tuple(self.dead_band),
            spool_tau=self.spool_tau,
            pump_share=self.pump_share,
            period=self.period,
        )


@dataclass
class Scenario:
    """A simulation scenario.

    Attributes:
        name: a label for outputs.
        time_step: the discrete MultibodyPlant's step, s. 5 ms: joint rates match a 2 ms step
            within 0.1 % (measured) at 2.3× the speed.
        control_period: period of the operator, soil and shared-control systems, s. 50 Hz:
            the low end of ARCHITECTURE.md's 50–100 Hz, ample for operators with 0.2–0.5 s
            delays and 50 ms spools, and half the cost of 100 Hz.
        initial_q: initial joint positions, rad, joint order (a carry pose over the trench).
        pd_kp: PD stiffness per joint actuator, N·m/rad. Chosen as I·ω² with I the largest
            diagonal of the mass matrix over the workspace and ω = 100 rad/s, so that tracking
            (≈ 10 ms) is fast against the 50 ms spool lag.
        pd_kd: PD damping per joint actuator, N·m·s/rad: 2·I·ω (critical damping).
        gravity_compensation: feed the plant's gravity torque forward on the actuation input
            (Drake's InverseDynamics in gravity-compensation mode), so that the PD loop holds
            its reference with no steady offset under any pose.
        hydraulics: hydraulic actuator parameters.
        contact_approximation: the discrete solver (``DiscreteContactApproximation`` name).
            PD-controlled actuators need a SAP-based approximation (measured on Drake 1.51:
            with ``kTamsi`` the desired-state input is ignored and the arm does not move).
        mode: shared-control mode, ``manual``, ``bsc`` or ``bsc_sa`` (used by the closed loop).
    """

    name: str = "default"
    time_step: float = 0.005
    control_period: float = 0.02
    initial_q: list[float] = field(default_factory=lambda: [0.0, 0.35, 1.45, 1.2])
    pd_kp: list[float] = field(default_factory=lambda: [5800.0, 4900.0, 520.0, 30.0])
    pd_kd: list[float] = field(default_factory=lambda: [117.0, 98.0, 10.4, 0.6])
    gravity_compensation: bool = True
    contact_approximation: str = "kLagged"
    hydraulics: HydraulicsConfig = field(default_factory=HydraulicsConfig)
    mode: str = "manual"

    def __post_init__(self) -> None:
        for name in ("initial_q", "pd_kp", "pd_kd"):
            if len(getattr(self, name)) != NUM_JOINTS:
                raise ValueError(f"Scenario.{name} needs {NUM_JOINTS} values")
        if self.mode not in ("manual", "bsc", "bsc_sa"):
            raise ValueError(f"Scenario.mode must be manual, bsc or bsc_sa, got {self.mode!r}")
        if not self.time_step > 0 or not self.control_period > 0:
            raise ValueError("Scenario.time_step and control_period must be > 0")


def _data_dir(package: str, source_folder: str) -> Path:
    """An installed data package's folder, or the source tree's folder when run from a clone."""
    try:
        return Path(str(resources.files(package)))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[2] / source_folder


def diagrams_dir() -> Path:
    """Folder of the shipped YAML scenarios."""
    return _data_dir("sc_drake.diagrams", "diagrams")


def models_dir() -> Path:
    """Folder of the shipped models (with ``package.xml``)."""
    return _data_dir("sc_drake.models", "models")


def load_scenario(
    filename: str | Path | None = None, data: str | None = None, name: str | None = None
) -> Scenario:
    """Load a :class:`Scenario` from YAML.

    Args:
        filename: a YAML file, or the name of a shipped scenario (``manual``, ``bsc``, ...).
        data: YAML text instead of a file.
        name: top-level key to read (default: the whole document).
    """
    if filename is not None and data is None:
        path = Path(filename)
        if not path.exists():
            shipped = diagrams_dir() / f"{filename}.yaml"
            if not shipped.exists():
                raise FileNotFoundError(f"no scenario file {filename!r} (nor shipped {shipped})")
            path = shipped
        data = path.read_text()
    if data is None:
        return Scenario()
    return yaml_load_typed(schema=Scenario, data=data, child_name=name, defaults=Scenario())


def configure_parser(parser: Parser) -> Parser:
    """Register the ``sc_drake`` package so that ``package://sc_drake/...`` resolves."""
    if not parser.package_map().Contains("sc_drake"):
        parser.package_map().AddPackageXml(str(models_dir() / "package.xml"))
    return parser


@dataclass
class ExcavatorHandles:
    """Systems added by :func:`add_excavator`."""

    plant: MultibodyPlant
    scene_graph: object
    hydraulics: HydraulicActuator
    visualizer: MeshcatVisualizer | None
    model: object


def add_plant(builder: DiagramBuilder, scenario: Scenario) -> tuple[MultibodyPlant, object, object]:
    """Add the finalized plant (excavator welded on the site, PD actuators) and scene graph.

    Returns:
        (plant, scene_graph, excavator model instance).
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, scenario.time_step)
    plant.set_discrete_contact_approximation(
        DiscreteContactApproximation.__members__[scenario.contact_approximation]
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
        act.set_controller_gains(PdControllerGains(p=scenario.pd_kp[k], d=scenario.pd_kd[k]))
    plant.Finalize()
    for k, name in enumerate(JOINT_NAMES):
        plant.GetJointByName(name).set_default_angle(scenario.initial_q[k])
    return plant, scene_graph, model


def add_actuation_feedforward(
    builder: DiagramBuilder, plant: MultibodyPlant, model, scenario: Scenario
) -> None:
    """Connect the plant's actuation input: gravity feed-forward, or zero (see Scenario)."""
    if scenario.gravity_compensation:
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
    hydraulics = builder.AddNamedSystem(
        "hydraulics",
        HydraulicActuator(scenario.hydraulics.to_params(), initial_q=np.array(scenario.initial_q)),
    )
    builder.Connect(
        hydraulics.GetOutputPort("desired_state"), plant.get_desired_state_input_port(model)
    )
    add_actuation_feedforward(builder, plant, model, scenario)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder,
            scene_graph,
            meshcat,
            MeshcatVisualizerParams(role=Role.kIllustration, prefix="visualizer"),
        )
        cylinders = builder.AddNamedSystem("cylinder_visualizer", CylinderVisualizer(meshcat))
        builder.Connect(plant.get_state_output_port(model), cylinders.get_input_port(0))
    return ExcavatorHandles(plant, scene_graph, hydraulics, visualizer, model)


@dataclass
class ExcavatorDiagram:
    """A built excavator diagram with exported ``valve_command`` input and ``state`` output."""

    diagram: Diagram
    handles: ExcavatorHandles
    scenario: Scenario

    @property
    def plant(self) -> MultibodyPlant:
        return self.handles.plant


def make_excavator_diagram(
    scenario: Scenario | None = None, meshcat: Meshcat | None = None
) -> ExcavatorDiagram:
    """The excavator diagram: ``valve_command`` (4) in, ``state`` (8) out."""
    scenario = scenario or Scenario()
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario, meshcat)
    builder.ExportInput(handles.hydraulics.GetInputPort("valve_command"), "valve_command")
    builder.ExportOutput(handles.plant.get_state_output_port(handles.model), "state")
    diagram = builder.Build()
    diagram.set_name(f"excavator_{scenario.name}")
    return ExcavatorDiagram(diagram, handles, dc.replace(scenario))
