"""One port-contract suite over every system of the package: each LeafSystem and both
sub-diagrams (the station; the shared controller in each mode).

For every case:
- its input and output ports have the documented names and sizes (abstract ports: size 0);
- its declared direct feedthrough is exactly the documented (input, output) pairs;
- a wrong-size value on a vector input is refused with an error naming that port;
- a NaN on a vector input raises a ValueError naming that port, except where NaN is a
  documented value (a display that draws nothing for it, a logger that records it);
- the same inputs give the same outputs after the context is reset to its defaults.

A new LeafSystem or Diagram class in ``sc_drake`` must get a case here
(:func:`test_every_system_class_has_a_case`).
"""

from __future__ import annotations

import importlib
import inspect
import pickle
import pkgutil
from dataclasses import dataclass, field

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, LeafSystem, PortDataType

import sc_drake
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.operators.params import SKILLED
from sc_drake.sim.controller import SharedController
from sc_drake.sim.lcm_station import (
    COMMAND_NAMES,
    SOIL_NAMES,
    ExcavatorStationInterface,
    LcmExcavatorMachine,
)
from sc_drake.sim.scenario import Scenario, StationConfig
from sc_drake.sim.station import STATION_PORTS, ExcavatorStation, StationPorts
from sc_drake.systems.hydraulic_actuator import HydraulicActuator
from sc_drake.systems.lcm_io import (
    LcmSignalPublisher,
    LcmSignalReceiver,
    LcmTerrainPublisher,
    LcmTerrainReceiver,
)
from sc_drake.systems.operator_system import OperatorModel, ScriptedLevers
from sc_drake.systems.shared_control import (
    DscBlender,
    IntentPredictor,
    OracleIntentPredictor,
    SubgoalAdjuster,
)
from sc_drake.systems.soil_system import SoilModel
from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.systems.teleop import MeshcatOperatorInput, StreamingCsvLogger, ValveGate
from sc_drake.viz.excavator_viz import CylinderVisualizer
from sc_drake.viz.hud import TeleopHud
from sc_drake.viz.meshcat import start_meshcat
from sc_drake.viz.shared_control_viz import SharedControlVisualizer
from sc_drake.viz.terrain import TerrainVisualizer

Q = np.array([0.0, 0.5, 1.0, 0.5])
SUBGOALS = SubgoalSet(
    np.stack([Q, Q + [0.0, 0.2, 0.0, 0.0], Q + [0.0, 0.0, 0.3, 0.0]]), np.full((3, 3), 1 / 3)
)
_SOIL = SoilModel()
TERRAIN = _SOIL.GetOutputPort("terrain").Eval(_SOIL.CreateDefaultContext())
#: A valid value for each input port name the package uses.
VALID = {
    "state": np.concatenate([Q, np.zeros(4)]),
    "operator_command": np.array([0.2, -0.1, 0.3, 0.0]),
    "valve_command": np.array([0.0, 0.2, -0.2, 0.1]),
    "command": np.array([0.1, 0.0, 0.0, -0.1]),
    "link_status": np.array([1.0, 0.0, np.inf, 0.0]),  # no message yet: the age is infinite
    "target": Q + [0.0, 0.1, 0.0, 0.0],
    "intended_goal": Q + [0.0, 0.0, 0.25, 0.0],
    "confidence": np.array([0.6]),
    "hold": np.array([0.0]),
    "target_index": np.array([1.0]),
    "last_visited": np.array([0.0]),
    "bucket_load": np.array([1e-5]),
    "truck_load": np.array([2e-5]),
    "terrain_version": np.array([1.0]),
    "blend_weight": np.array([0.3]),
    "aehr": np.full(8, np.nan),  # no box
    "cycle": np.array([1.0]),
    "terrain": TERRAIN,
    "subgoals": SUBGOALS,
    "value": np.array([1e-5, 2e-5, 0.0]),
}
#: Simulated time each case runs, s.
RUN_TIME = 0.05

_MESHCAT: Meshcat | None = None


def meshcat() -> Meshcat:
    """One headless Meshcat for every display case."""
    global _MESHCAT
    if _MESHCAT is None:
        _MESHCAT = start_meshcat()
    return _MESHCAT


@dataclass(frozen=True)
class Case:
    """A system and its documented contract.

    Attributes:
        make: builds the system.
        inputs, outputs: port name → size (0: abstract).
        feedthrough: the (input, output) pairs with direct feedthrough.
        nan_passes: vector inputs where NaN is a documented value (port → why).
    """

    make: object
    inputs: dict
    outputs: dict
    feedthrough: frozenset = frozenset()
    nan_passes: dict = field(default_factory=dict)


SHARED_IN = {"state": 8, "operator_command": 4}
STATION_OUT = {
    "state": 8,
    "terrain": 0,
    "bucket_load": 1,
    "truck_load": 1,
    "spilled": 1,
    "cycle": 1,
    "last_cycle_time": 1,
    "last_cycle_dirt": 1,
}
LCM_STATION = StationConfig(kind="lcm")


def memq() -> DrakeLcm:
    """An in-process LCM (no network traffic)."""
    return DrakeLcm("memq://")


PREDICTOR_OUT = {"target": 4, "target_index": 1, "confidence": 1, "last_visited": 1}
BLENDER_OUT = {"assist_command": 4, "blend_weight": 1, "oem": 1}
THROUGH = frozenset({("operator_command", "blended_command")})
DISPLAY_STATE = "the display hides what it cannot place from a non-finite pose"

CASES = {
    "HydraulicActuator": Case(
        lambda: HydraulicActuator(initial_q=Q),
        {"valve_command": 4},
        {"reference": 4, "rate": 4, "cylinder_lengths": 3, "flows": 4},
    ),
    "OperatorModel": Case(
        lambda: OperatorModel(SKILLED, seed=0),
        {"state": 8, "terrain": 0, "bucket_load": 1},
        {"operator_command": 4, "intended_target": 4, "phase": 1, "cycle": 1},
    ),
    "IntentPredictor": Case(
        lambda: IntentPredictor(SUBGOALS),
        {"state": 8, "operator_command": 4, "subgoals": 0, "hold": 1},
        PREDICTOR_OUT,
    ),
    "OracleIntentPredictor": Case(
        lambda: OracleIntentPredictor(SUBGOALS),
        {"state": 8, "operator_command": 4, "subgoals": 0, "hold": 1, "intended_goal": 4},
        PREDICTOR_OUT,
        nan_passes={"intended_goal": "NaN is the documented 'no goal yet' value"},
    ),
    "DscBlender": Case(
        lambda: DscBlender(),
        {"operator_command": 4, "state": 8, "target": 4, "confidence": 1, "hold": 1},
        {"blended_command": 4, **BLENDER_OUT},
        THROUGH,
    ),
    "SubgoalAdjuster": Case(
        lambda: SubgoalAdjuster(SUBGOALS),
        {"state": 8, "operator_command": 4, "target_index": 1, "last_visited": 1},
        {"subgoals": 0, "hold": 1, "aehr": 8},
    ),
    "SoilModel": Case(
        lambda: SoilModel(),
        {"state": 8},
        {
            "terrain": 0,
            "terrain_version": 1,
            "bucket_load": 1,
            "truck_load": 1,
            "spilled": 1,
            "dirt_mass": 3,
        },
    ),
    "TaskMonitor": Case(
        lambda: TaskMonitor(),
        {"state": 8, "truck_load": 1},
        {"cycle": 1, "last_cycle_time": 1, "last_cycle_dirt": 1},
    ),
    "MeshcatOperatorInput": Case(
        lambda: MeshcatOperatorInput(meshcat()),
        {},
        {"operator_command": 4, "input_source": 1, "link_status": 4},
    ),
    "ValveGate": Case(
        lambda: ValveGate(),
        {"command": 4, "link_status": 4},
        {"valve_command": 4},
        frozenset({("command", "valve_command"), ("link_status", "valve_command")}),
    ),
    "StreamingCsvLogger": Case(
        lambda: StreamingCsvLogger([("state", tuple(f"x{i}" for i in range(8)))], 0.01),
        {"state": 8},
        {},
        nan_passes={"state": "a logger records what it is given"},
    ),
    "CylinderVisualizer": Case(lambda: CylinderVisualizer(meshcat()), {"state": 8}, {}),
    "TeleopHud": Case(
        lambda: TeleopHud(meshcat(), "bsc", 3),
        {
            "state": 8,
            "link_status": 4,
            "cycle": 1,
            "bucket_load": 1,
            "truck_load": 1,
            "blend_weight": 1,
            "target": 4,
            "target_index": 1,
        },
        {},
        nan_passes={
            "state": DISPLAY_STATE,
            "target": "no target line is drawn for a non-finite target",
            "target_index": "no target line is drawn for a non-finite index",
        },
    ),
    "SharedControlVisualizer": Case(
        lambda: SharedControlVisualizer(meshcat(), SUBGOALS, assistance=True),
        {"subgoals": 0, "target_index": 1, "blend_weight": 1, "aehr": 8},
        {},
        nan_passes={"aehr": "NaN is the documented 'no box' value"},
    ),
    "TerrainVisualizer": Case(
        lambda: TerrainVisualizer(meshcat(), _SOIL.params),
        {"state": 8, "terrain": 0, "terrain_version": 1, "bucket_load": 1, "truck_load": 1},
        {},
        nan_passes={"state": DISPLAY_STATE},
    ),
    "ScriptedLevers": Case(
        lambda: ScriptedLevers([0.0, 0.02, 1.0], [[0.0] * 4, [0.5, 0.0, -0.5, 0.0]], 0.01),
        {},
        {"operator_command": 4},
    ),
    "LcmSignalPublisher": Case(
        lambda: LcmSignalPublisher(memq(), "SOIL", SOIL_NAMES, 0.01), {"value": 3}, {}
    ),
    "LcmTerrainPublisher": Case(
        lambda: LcmTerrainPublisher(memq(), "TERRAIN", TERRAIN, 0.01), {"terrain": 0}, {}
    ),
    "LcmSignalReceiver": Case(
        lambda: LcmSignalReceiver(memq(), "COMMAND", COMMAND_NAMES, 0.01, 0.1),
        {},
        {"value": 4, "link_status": 4},
    ),
    "LcmTerrainReceiver": Case(
        lambda: LcmTerrainReceiver(memq(), "TERRAIN", TERRAIN, 0.01, 0.1),
        {},
        {"terrain": 0, "link_status": 4},
    ),
    "ExcavatorStationInterface": Case(
        lambda: ExcavatorStationInterface(Scenario(station=LCM_STATION), memq()),
        {"valve_command": 4},
        {**STATION_OUT, "link_status": 4},
    ),
    "LcmExcavatorMachine": Case(
        lambda: LcmExcavatorMachine(Scenario(station=LCM_STATION), memq()),
        {},
        {**STATION_OUT, "valve_command": 4, "command_status": 4},
    ),
    "ExcavatorStation": Case(
        lambda: ExcavatorStation(Scenario()),
        {"valve_command": 4},
        STATION_OUT,
    ),
    "SharedController[manual]": Case(
        lambda: SharedController(Scenario(mode="manual")),
        {"operator_command": 4},
        {"blended_command": 4},
        THROUGH,
        nan_passes={"operator_command": "a pass-through: the station's valve check stops NaN"},
    ),
    "SharedController[bsc]": Case(
        lambda: SharedController(Scenario(mode="bsc"), SUBGOALS),
        SHARED_IN,
        {"blended_command": 4, **PREDICTOR_OUT, **BLENDER_OUT},
        THROUGH,
    ),
    "SharedController[bsc_sa]": Case(
        lambda: SharedController(Scenario(mode="bsc_sa"), SUBGOALS),
        SHARED_IN,
        {"blended_command": 4, **PREDICTOR_OUT, **BLENDER_OUT, "hold": 1, "aehr": 8, "subgoals": 0},
        THROUGH,
    ),
}


def _inputs(system):
    return [system.get_input_port(i) for i in range(system.num_input_ports())]


def _outputs(system):
    return [system.get_output_port(i) for i in range(system.num_output_ports())]


def _is_vector(port) -> bool:
    return port.get_data_type() == PortDataType.kVectorValued


def _fix_valid(system, context, override: dict | None = None) -> None:
    values = {**VALID, **(override or {})}
    for port in _inputs(system):
        value = values[port.get_name()]
        if _is_vector(port):
            port.FixValue(context, np.asarray(value, dtype=float))
        else:
            port.FixValue(context, AbstractValue.Make(value))


def _run(system, context) -> list:
    """Simulate ``RUN_TIME`` s, publish, and return every output's value (comparable)."""
    Simulator(system, context).AdvanceTo(RUN_TIME)
    system.ForcedPublish(context)
    values = []
    for port in _outputs(system):
        value = port.Eval(context)
        values.append(np.array(value, copy=True) if _is_vector(port) else pickle.dumps(value))
    return values


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    return request.param, CASES[request.param]


def test_names_and_sizes(case):
    name, c = case
    system = c.make()
    got_in = {p.get_name(): (p.size() if _is_vector(p) else 0) for p in _inputs(system)}
    got_out = {p.get_name(): (p.size() if _is_vector(p) else 0) for p in _outputs(system)}
    assert got_in == c.inputs, name
    assert got_out == c.outputs, name


def test_declared_feedthrough(case):
    name, c = case
    system = c.make()
    pairs = {
        (i.get_name(), o.get_name())
        for i in _inputs(system)
        for o in _outputs(system)
        if system.HasDirectFeedthrough(i.get_index(), o.get_index())
    }
    assert pairs == set(c.feedthrough), name


def test_wrong_size_input_names_its_port(case):
    name, c = case
    system = c.make()
    for port in filter(_is_vector, _inputs(system)):
        context = system.CreateDefaultContext()
        with pytest.raises(RuntimeError, match=f"input port '{port.get_name()}'"):
            port.FixValue(context, np.zeros(port.size() + 1))


def test_nan_input_names_its_port(case):
    name, c = case
    system = c.make()
    for port in filter(_is_vector, _inputs(system)):
        pname = port.get_name()
        context = system.CreateDefaultContext()
        _fix_valid(system, context, {pname: np.full(port.size(), np.nan)})
        if pname in c.nan_passes:
            _run(system, context)  # documented: NaN is a value here
            continue
        with pytest.raises(ValueError, match=f"'{pname}'"):
            _run(system, context)


def test_same_output_after_a_context_reset(case):
    name, c = case
    system = c.make()
    context = system.CreateDefaultContext()
    _fix_valid(system, context)
    first = _run(system, context)
    system.SetDefaultContext(context)
    context.SetTime(0.0)
    second = _run(system, context)
    for port, a, b in zip(_outputs(system), first, second, strict=True):
        if isinstance(a, bytes):
            assert a == b, f"{name}: output '{port.get_name()}' differs after a reset"
        else:
            np.testing.assert_array_equal(a, b, err_msg=f"{name}: '{port.get_name()}'")


STATIONS = ("ExcavatorStation", "ExcavatorStationInterface", "LcmExcavatorMachine")


def test_the_station_port_table_is_the_documented_one():
    """STATION_PORTS holds the documented station ports, sizes included."""
    assert {n: STATION_PORTS.size(n) for n in STATION_PORTS.inputs} == {"valve_command": 4}
    assert {n: STATION_PORTS.size(n) for n in STATION_PORTS.outputs} == STATION_OUT
    with pytest.raises(ValueError, match="one size per port name"):
        StationPorts(("valve_command",), "state", "terrain", (), (), (("state", 8),))


@pytest.mark.parametrize("name", STATIONS)
def test_every_station_kind_exports_the_port_table_first(name):
    """Each station builder (and the machine that passes the station through) exports the
    table's outputs, in its order, before any port of its own; the two stations the controller
    drives take exactly the table's inputs."""
    system = CASES[name].make()
    outputs = [p.get_name() for p in _outputs(system)]
    assert outputs[: len(STATION_PORTS.outputs)] == list(STATION_PORTS.outputs), name
    if name != "LcmExcavatorMachine":
        assert tuple(p.get_name() for p in _inputs(system)) == STATION_PORTS.inputs, name


def test_every_system_class_has_a_case():
    """Every public LeafSystem and Diagram class defined in sc_drake is covered above."""
    found = set()
    for info in pkgutil.walk_packages(sc_drake.__path__, "sc_drake."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for cls_name, cls in vars(module).items():
            if (
                inspect.isclass(cls)
                and cls.__module__ == module.__name__
                and not cls_name.startswith("_")  # private bases: their subclasses have cases
                and issubclass(cls, LeafSystem | Diagram)
            ):
                found.add(cls_name)
    covered = {key.split("[")[0] for key in CASES}
    assert found == covered, f"without a case: {found - covered}; stale: {covered - found}"
