"""The scenario: the simulated world of a run, as one typed tree loaded from YAML.

A :class:`Scenario` holds the machine (:class:`PlantConfig`, :class:`HydraulicsConfig`), the
soil (:class:`SoilConfig`), the task monitor (:class:`MonitorConfig`), the shared controller
(:class:`SharedControlConfig`: a named preset and optional overrides) and the station the
controller drives (:class:`StationConfig`). Each sub-config converts to the runtime
parameters the systems take (``to_params()``: ``HydraulicParams``, ``SoilParams``,
``MonitorParams``, ``SharedControlParams``). Who operates is not part of it: a study's, a
calibration's and a single run's settings (its simulated operators) are YAML documents of
their own that name a scenario (:mod:`sc_drake.study.settings`,
:mod:`sc_drake.study.calibration.config`, :mod:`sc_drake.sim.run_document`).

Scenarios are loaded from YAML with pydrake's typed loader (:func:`load_scenario`: the files
in ``diagrams/`` by name, or any file) and written back with its typed dumper
(:func:`dump_scenario`, :func:`save_scenario`). A YAML file lists only what differs from the
defaults; a written scenario lists every value, so that it reproduces the run it came from.
The same loader reads the documents that name a scenario (:func:`load_config_yaml`,
:func:`dump_config_yaml`, :func:`load_document`, :func:`dump_document`). A scenario file of
the older format, which also carries a study's settings (a ``study:`` section) or the
simulated operators of a single run (``operator:``, ``demonstrator:``), still loads:
:func:`read_scenario` sets those sections aside for the documents to read, and
:func:`load_scenario` warns that they are not read.

**Frozen configs and the typed loader.** ``pydrake.common.yaml.yaml_load_typed`` fills an
object field by field (``setattr``) and reads YAML sequences as ``list`` only, so it cannot
fill a frozen dataclass or a ``tuple`` field. Each config class therefore has a *loadable
twin*, made from it by :func:`loadable_schema`: a mutable dataclass with the same field names
and defaults, with ``list`` for ``tuple`` and twins for nested configs. YAML is loaded into the
twin, which is then converted back into the frozen config (every ``__post_init__`` check runs);
dumping goes the other way.
"""

# No `from __future__ import annotations`: the typed loader needs real type objects.

import dataclasses as dc
import functools
import math
import operator
import re
import types
import typing
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import DiscreteContactApproximation

from sc_drake.control.presets import PRESET_NAMES, SharedControlParams, preset
from sc_drake.machine.checks import POSITIVE, check, require_choice
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.hydraulics import HydraulicParams
from sc_drake.soil.params import SoilParams
from sc_drake.task.monitor import MonitorParams

#: The closed loop's modes: ``manual`` (u_b = u_h), ``bsc`` (intent prediction + DSC
#: blending), ``bsc_sa`` (``bsc`` plus subgoal adjustment).
MODES: tuple[str, ...] = ("manual", "bsc", "bsc_sa")

#: A value of a shared-control override (a scalar field of IntentParams, BlendParams or
#: AdjustParams).
Override = float | bool | str | None


def _positive(owner: str, name: str, value: float) -> None:
    check(f"{owner}.{name}", value, POSITIVE)


def _floats(owner: str, name: str, values, n: int = NUM_JOINTS) -> tuple[float, ...]:
    out = tuple(float(v) for v in values)
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{owner}.{name} needs {n} finite values, got {list(values)}")
    return out


@dataclass(frozen=True)
class PlantConfig:
    """The MultibodyPlant of the excavator (welded on the site, PD-controlled joints).

    Attributes:
        time_step: the discrete plant's step, s; it must divide the hydraulics period. 10 ms:
            the largest of 5, 10 and 20 ms that passes the plant-step rule against a 1 ms
            step (``benchmarks/step_size.py``, docs/performance.md): the joints lag by half
            a step (5 ms, within one control period), the pose at rest agrees within
            0.09 mrad, the soil per cycle within 1.2 %, and every mean of the 10-novice
            study lies inside the 1 ms study's 95 % CI (20 ms fails there: 12 of 14).
        initial_q: initial joint positions, rad, joint order (a carry pose over the trench).
        pd_kp: PD stiffness per joint actuator, N·m/rad. Chosen as I·ω² with I the largest
            diagonal of the mass matrix over the workspace and ω = 100 rad/s, so that tracking
            (≈ 10 ms) is fast against the 50 ms spool lag.
        pd_kd: PD damping per joint actuator, N·m·s/rad: 2·I·ω (critical damping).
        gravity_compensation: feed the plant's gravity torque forward on the actuation input
            (Drake's InverseDynamics in gravity-compensation mode), so that the PD loop holds
            its reference with no steady offset under any pose.
        contact_approximation: the discrete solver (a ``DiscreteContactApproximation`` name).
            PD-controlled actuators need a SAP-based approximation (measured on Drake 1.51:
            with ``kTamsi`` the desired-state input is ignored and the arm does not move).
    """

    time_step: float = 0.01
    initial_q: tuple[float, ...] = (0.0, 0.35, 1.45, 1.2)
    pd_kp: tuple[float, ...] = (5800.0, 4900.0, 520.0, 30.0)
    pd_kd: tuple[float, ...] = (117.0, 98.0, 10.4, 0.6)
    gravity_compensation: bool = True
    contact_approximation: str = "kLagged"

    def __post_init__(self) -> None:
        for name in ("initial_q", "pd_kp", "pd_kd"):
            object.__setattr__(self, name, _floats("PlantConfig", name, getattr(self, name)))
        _positive("PlantConfig", "time_step", self.time_step)
        names = tuple(DiscreteContactApproximation.__members__)
        require_choice(self, "contact_approximation", names)


_HYDRAULICS = HydraulicParams()


@dataclass(frozen=True)
class HydraulicsConfig:
    """The hydraulic actuator: the settable fields of
    :class:`~sc_drake.machine.hydraulics.HydraulicParams` (see its docstring for each value's
    source; the rated angles and the swing displacement keep their defaults).

    Attributes:
        rated_rates: full-command joint rates at the rated angles, rad/s, joint order.
        dead_band: joystick-side dead band per function, fraction of the lever.
        spool_tau: spool time constant, s.
        pump_share: pump flow limit, fraction of the four functions' summed maximum flows.
        period: update period of the discrete model, s.
    """

    rated_rates: tuple[float, ...] = _HYDRAULICS.rated_rates
    dead_band: tuple[float, ...] = _HYDRAULICS.dead_band
    spool_tau: float = _HYDRAULICS.spool_tau
    pump_share: float = _HYDRAULICS.pump_share
    period: float = _HYDRAULICS.period

    def __post_init__(self) -> None:
        for name in ("rated_rates", "dead_band"):
            object.__setattr__(self, name, _floats("HydraulicsConfig", name, getattr(self, name)))
        self.to_params()  # HydraulicParams checks the values

    def to_params(self) -> HydraulicParams:
        """The runtime parameters."""
        return HydraulicParams(
            rated_rates=self.rated_rates,
            dead_band=self.dead_band,
            spool_tau=self.spool_tau,
            pump_share=self.pump_share,
            period=self.period,
        )


_SOIL = SoilParams()


@dataclass(frozen=True)
class SoilConfig:
    """The heightmap soil: the scalar fields of :class:`~sc_drake.soil.params.SoilParams` (see
    its docstring for units and sources). The site layout and the arm geometry are those the
    shipped models are built from, and the soil is stepped at the scenario's control period.

    Attributes:
        cell_size: heightmap cell edge, m.
        capacity: heaped bucket capacity, m³.
        repose_angle: angle of repose, rad.
        dump_angle: bucket-opening elevation at or below which the bucket holds nothing, rad.
        full_angle: elevation at or above which it holds its full capacity, rad.
        spill_rate: spill rate of the excess over what a tilted bucket holds, m³/s.
        bulk_density: soil bulk density, kg/m³.
        soil_depth: diggable layer below the ground, m.
        max_sweep: longest edge displacement in one step that cuts, m.
        relax_sweeps: repose-relaxation sweeps per step, >= 0.
        relax_tolerance: slope excess below which a neighbour pair counts as relaxed, m.
        pour_radius: radius of the disc over which soil poured on the ground spreads, m.
    """

    cell_size: float = _SOIL.cell_size
    capacity: float = _SOIL.capacity
    repose_angle: float = _SOIL.repose_angle
    dump_angle: float = _SOIL.dump_angle
    full_angle: float = _SOIL.full_angle
    spill_rate: float = _SOIL.spill_rate
    bulk_density: float = _SOIL.bulk_density
    soil_depth: float = _SOIL.soil_depth
    max_sweep: float = _SOIL.max_sweep
    relax_sweeps: int = _SOIL.relax_sweeps
    relax_tolerance: float = _SOIL.relax_tolerance
    pour_radius: float = _SOIL.pour_radius

    def __post_init__(self) -> None:
        self.to_params()  # SoilParams checks the values

    def to_params(self) -> SoilParams:
        """The runtime parameters (the default site and geometry)."""
        return SoilParams(**{f.name: getattr(self, f.name) for f in dc.fields(self)})


_MONITOR = MonitorParams()


@dataclass(frozen=True)
class MonitorConfig:
    """The task monitor's cycle rule (:class:`~sc_drake.task.monitor.MonitorParams`).

    Attributes:
        truck_swing: swing angle beyond which the arm is over the truck side, rad.
        return_swing: swing angle below which the arm is back over the trench, rad.
        bulk_density: dirt bulk density for the scored mass, kg/m³.
    """

    truck_swing: float = _MONITOR.truck_swing
    return_swing: float = _MONITOR.return_swing
    bulk_density: float = _MONITOR.bulk_density

    def __post_init__(self) -> None:
        self.to_params()  # MonitorParams checks the values

    def to_params(self) -> MonitorParams:
        """The runtime parameters."""
        return MonitorParams(self.truck_swing, self.return_swing, self.bulk_density)


_PARTS = ("intent", "blend", "adjust")

#: Where the blender's target comes from: ``predicted`` (the intent predictor, the method) or
#: ``oracle`` (the subgoal the simulated operator intends, at confidence 1: a diagnostic
#: bound on what prediction could give, never a default; it needs a simulated operator).
INTENT_SOURCES: tuple[str, ...] = ("predicted", "oracle")


@dataclass(frozen=True)
class SharedControlConfig:
    """The shared controller: a named preset of :mod:`sc_drake.control.presets`, optionally
    with some of its scalar values changed.

    Attributes:
        preset: ``paper`` (the equations as written) or ``tuned``.
        name: the label of the resulting parameters (empty: the preset's name); recorded in
            the outputs.
        intent, blend, adjust: field name → value overrides of the preset's
            :class:`~sc_drake.control.params.IntentParams`, ``BlendParams`` and
            ``AdjustParams`` (scalar fields only), e.g. ``adjust: {beta: 0.0}``. Treat them as
            read-only.
        intent_source: one of :data:`INTENT_SOURCES`: ``predicted`` (default) or the
            diagnostic ``oracle``.
    """

    preset: str = PRESET_NAMES[0]
    name: str = ""
    intent: dict[str, Override] = field(default_factory=dict)
    blend: dict[str, Override] = field(default_factory=dict)
    adjust: dict[str, Override] = field(default_factory=dict)
    intent_source: str = INTENT_SOURCES[0]

    def __post_init__(self) -> None:
        require_choice(self, "intent_source", INTENT_SOURCES)
        for part in _PARTS:
            object.__setattr__(self, part, dict(getattr(self, part)))
        self.to_params()  # the preset exists and the overrides fit it

    @property
    def label(self) -> str:
        """The name of the resulting parameters."""
        return self.name or self.preset

    def to_params(self) -> SharedControlParams:
        """The runtime parameters: the preset itself when nothing is changed.

        Raises:
            ValueError: an unknown preset, an unknown field or a value the field rejects.
        """
        base = preset(self.preset)
        changes = {part: getattr(self, part) for part in _PARTS if getattr(self, part)}
        if not changes and self.label == base.name:
            return base
        try:
            return base.variant(self.label, **changes)
        except TypeError as err:  # dataclasses.replace with an unknown field name
            raise ValueError(f"SharedControlConfig: {err}") from None

    def variant(self, suffix: str, **changes: dict[str, Override]) -> "SharedControlConfig":
        """A copy labelled ``<label>_<suffix>`` with more overrides, e.g.
        ``variant("no_swai", adjust={"beta": 0.0})``."""
        parts = {}
        for part, values in changes.items():
            if part not in _PARTS:
                raise ValueError(f"variant: unknown part {part!r} (intent, blend or adjust)")
            parts[part] = {**getattr(self, part), **values}
        return dc.replace(self, name=f"{self.label}_{suffix}", **parts)


#: What the controller drives: ``sim`` the simulated station in the same diagram; ``lcm`` a
#: machine over LCM (the simulated machine of ``sc-drake machine``, or a real one);
#: ``lcm_loopback`` both: the interface and the simulated machine in one process over
#: ``memq://`` (a test of the whole chain on one computer).
STATION_KINDS = ("sim", "lcm", "lcm_loopback")


@dataclass(frozen=True)
class StationConfig:
    """The station the controller drives, and the LCM link to a machine.

    Attributes:
        kind: one of :data:`STATION_KINDS`.
        lcm_url: the LCM URL (``lcm`` kind). The default is LCM's multicast group with
            ``ttl=0``: every process on this computer, and nothing beyond it.
        state_channel, command_channel, soil_channel, terrain_channel: the channel names
            (joint state, from the machine; valve command, to it; bucket, truck and spilled
            volumes, and the terrain heightmap, from it).
        state_period: the machine publishes its joint state (and soil volumes) every this, s.
            The valve command goes every ``Scenario.control_period``.
        terrain_period: the machine publishes the terrain heightmap every this, s.
        timeout: a joint state (at the controller) or a valve command (at the machine) older
            than this holds the machine, s: five messages at 50 Hz, so that one or two late
            or lost messages do not stop it, while the blind motion stays below 0.1 rad at
            the machine's fastest joint rate of about 1 rad/s.
        machine_has_soil: the machine publishes its soil volumes (a real machine usually does
            not: then they read 0, and the cycles the controller side counts carry no dirt).
        machine_has_terrain: the machine publishes its terrain (else the controller side sees
            the scenario's fresh trench).
    """

    kind: str = "sim"
    lcm_url: str = "udpm://239.255.76.67:7667?ttl=0"
    state_channel: str = "EXCAVATOR_STATE"
    command_channel: str = "EXCAVATOR_VALVE_COMMAND"
    soil_channel: str = "EXCAVATOR_SOIL"
    terrain_channel: str = "EXCAVATOR_TERRAIN"
    state_period: float = 0.02
    terrain_period: float = 0.1
    timeout: float = 0.1
    machine_has_soil: bool = True
    machine_has_terrain: bool = True

    def __post_init__(self) -> None:
        require_choice(self, "kind", STATION_KINDS)
        for name in ("state_period", "terrain_period", "timeout"):
            _positive("StationConfig", name, getattr(self, name))
        channels = (self.state_channel, self.command_channel, self.soil_channel)
        channels += (self.terrain_channel,)
        if len(set(channels)) != 4 or not all(channels):
            raise ValueError(f"StationConfig channels must be 4 distinct names, got {channels}")


@dataclass(frozen=True)
class Scenario:
    """Everything a run is made of (see the module docstring).

    Attributes:
        name: a label for outputs.
        mode: the closed loop's mode, one of :data:`MODES` (the study and the demo run every
            mode and set it per trial).
        control_period: period of the operator, soil, shared-control and monitor systems and
            of the logs, s. 50 Hz: ample for operators with 0.2–0.5 s delays and 50 ms spools,
            and half the cost of 100 Hz.
        plant: the excavator's plant.
        hydraulics: the hydraulic actuator.
        soil: the soil model.
        monitor: the task monitor.
        shared_control: the shared controller (used in ``bsc`` and ``bsc_sa``).
        station: the station the controller drives (simulated, or a machine over LCM).
    """

    name: str = "default"
    mode: str = "manual"
    control_period: float = 0.02
    plant: PlantConfig = field(default_factory=PlantConfig)
    hydraulics: HydraulicsConfig = field(default_factory=HydraulicsConfig)
    soil: SoilConfig = field(default_factory=SoilConfig)
    monitor: MonitorConfig = field(default_factory=MonitorConfig)
    shared_control: SharedControlConfig = field(default_factory=SharedControlConfig)
    station: StationConfig = field(default_factory=StationConfig)

    def __post_init__(self) -> None:
        require_choice(self, "mode", MODES)
        _positive("Scenario", "control_period", self.control_period)
        for f in dc.fields(self):
            if dc.is_dataclass(f.type) and not isinstance(getattr(self, f.name), f.type):
                raise ValueError(
                    f"Scenario.{f.name} must be a {f.type.__name__}, got "
                    f"{type(getattr(self, f.name)).__name__}"
                )
        steps = self.hydraulics.period / self.plant.time_step
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ValueError(
                f"Scenario.hydraulics.period ({self.hydraulics.period} s) must be a whole "
                f"multiple of Scenario.plant.time_step ({self.plant.time_step} s)"
            )


# ---------------------------------------------------------------------------------- YAML


def _loadable_type(tp):
    """The loadable twin's type for a config field type (see the module docstring)."""
    if dc.is_dataclass(tp):
        return loadable_schema(tp)
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is tuple:
        return list[_loadable_type(args[0])]
    if origin is dict:
        return dict[args[0], _loadable_type(args[1])]
    if origin in (typing.Union, types.UnionType):
        mapped = tuple(_loadable_type(a) for a in args)
        return tp if mapped == args else functools.reduce(operator.or_, mapped)
    return tp


def _thaw(value):
    """A config value as its loadable twin's value (dataclasses → twins, tuples → lists)."""
    if dc.is_dataclass(value) and not isinstance(value, type):
        twin = loadable_schema(type(value))
        return twin(**{f.name: _thaw(getattr(value, f.name)) for f in dc.fields(value)})
    if isinstance(value, (tuple, list)):
        return [_thaw(v) for v in value]
    if isinstance(value, dict):
        return {k: _thaw(v) for k, v in value.items()}
    return value


def _freeze(value, tp):
    """A loadable twin's value as the config value of type ``tp`` (runs the checks)."""
    if dc.is_dataclass(tp):
        return tp(**{f.name: _freeze(getattr(value, f.name), f.type) for f in dc.fields(tp)})
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is tuple:
        return tuple(_freeze(v, args[0]) for v in value)
    if origin is dict:
        return {k: _freeze(v, args[1]) for k, v in value.items()}
    if origin in (typing.Union, types.UnionType):  # the member whose twin the value is
        for member in args:
            if isinstance(value, typing.get_origin(twin := _loadable_type(member)) or twin):
                return _freeze(value, member)
    return value


@functools.cache
def loadable_schema(cls: type) -> type:
    """The mutable twin of the frozen config class ``cls`` that ``yaml_load_typed`` can fill:
    the same field names and defaults, ``list`` for ``tuple``, twins for nested configs."""
    default = cls()
    fields = [
        (
            f.name,
            _loadable_type(f.type),
            field(default_factory=functools.partial(_thaw, getattr(default, f.name))),
        )
        for f in dc.fields(cls)
    ]
    twin = dc.make_dataclass(cls.__name__, fields)
    twin.__doc__ = f"Loadable twin of :class:`{cls.__module__}.{cls.__qualname__}`."
    return twin


def data_dir(package: str, source_folder: str) -> Path:
    """The source tree's folder when this code runs from a checkout (a clone, a worktree on
    ``PYTHONPATH``, an editable install), so that code and data come from the same tree;
    otherwise the installed data package's folder."""
    root = Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file() and (root / source_folder).is_dir():
        return root / source_folder
    return Path(str(resources.files(package)))


def diagrams_dir() -> Path:
    """Folder of the shipped YAML scenarios."""
    return data_dir("sc_drake.diagrams", "diagrams")


def shipped_scenarios() -> tuple[str, ...]:
    """Names of the shipped scenarios (``diagrams/<name>.yaml``)."""
    return tuple(sorted(p.stem for p in diagrams_dir().glob("*.yaml")))


#: What the YAML parser and the typed loader raise on bad input (a section given as a scalar
#: fails one of the loader's assertions).
_LOAD_ERRORS = (
    yaml.YAMLError,
    RuntimeError,
    ValueError,
    TypeError,
    KeyError,
    AssertionError,
    NotImplementedError,
)

#: The sections that scenario files of the older format carry beside the simulated world,
#: each now part of a document of its own, with the command line's option that reads it:
#: ``study`` (a study's settings, a study document, :mod:`sc_drake.study.settings`),
#: ``operator`` and ``demonstrator`` (the simulated operators of ``sc-drake simulate`` and
#: ``sc-drake demo``, a run document, :mod:`sc_drake.sim.run_document`).
#: :func:`read_scenario` sets them aside.
LEGACY_SECTIONS: dict[str, str] = {
    "study": "sc-drake study --study FILE",
    "operator": "sc-drake simulate/demo --run FILE",
    "demonstrator": "sc-drake simulate/demo --run FILE",
}


class LegacyScenarioWarning(FutureWarning):
    """A scenario file of the older format: it carries a section of :data:`LEGACY_SECTIONS`,
    which the scenario does not read."""


def read_yaml_file(filename: str | Path) -> str:
    """The text of a YAML file.

    Raises:
        ValueError: a file that cannot be read, naming it.
    """
    try:
        return Path(filename).read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{filename}: {err}") from None


def load_config_yaml(cls: type, data: str | None, source: str, name: str | None = None):
    """A frozen config of class ``cls`` from YAML text with pydrake's typed loader (through
    its loadable twin, see the module docstring); the values the text does not give keep
    their defaults (``cls()``).

    Args:
        cls: a frozen config dataclass whose fields all have defaults.
        data: YAML text (None, empty or comments only: the defaults).
        source: where the text came from, for the messages (a file name or ``<data>``).
        name: top-level key to read (default: the whole document).

    Raises:
        ValueError: YAML that does not parse, an unknown field, a value of the wrong type or
            one a config rejects; the message starts with ``source``.
    """
    defaults = cls()
    if data is None:
        return defaults
    try:
        if yaml.safe_load(data) is None:  # empty, or comments only: nothing changed
            return defaults
        twin = yaml_load_typed(
            schema=loadable_schema(cls), data=data, child_name=name, defaults=_thaw(defaults)
        )
        return _freeze(twin, cls)
    except _LOAD_ERRORS as err:
        raise ValueError(f"{source}: {type(err).__name__}: {err}") from None


def dump_config_yaml(config) -> str:
    """A frozen config as YAML, every value written (:func:`load_config_yaml` reads it back)."""
    return yaml_dump_typed(_thaw(config))


def split_sections(data: str, names: tuple[str, ...]) -> tuple[str, dict[str, str]]:
    """YAML text without its top-level sections ``names``, and those sections' own text
    (section → YAML text; empty when the text has none of them). The other values are kept
    as they are written (the text is re-emitted from its parsed nodes, not from values).

    Raises:
        yaml.YAMLError: text that does not parse.
    """
    node = yaml.compose(data, Loader=yaml.SafeLoader)
    if not isinstance(node, yaml.MappingNode):
        return data, {}
    kept, found = [], {}
    for key, value in node.value:
        if isinstance(key, yaml.ScalarNode) and key.value in names:
            found[key.value] = yaml.serialize(value, Dumper=yaml.SafeDumper)
        else:
            kept.append((key, value))
    if not found:
        return data, {}
    node.value = kept
    return yaml.serialize(node, Dumper=yaml.SafeDumper), found


@dataclass(frozen=True)
class ScenarioFile:
    """A scenario as read from YAML, with what an older-format file carried beside it.

    Attributes:
        scenario: the scenario.
        source: the file it was read from (``<data>`` for text, ``<default>`` for none).
        legacy: the sections of :data:`LEGACY_SECTIONS` the YAML carried, as YAML text
            (section → text; empty for a scenario in the current format).
    """

    scenario: Scenario
    source: str
    legacy: dict[str, str] = field(default_factory=dict)


def shipped_file(filename: str | Path, folder: Path, what: str, shipped_what: str) -> Path:
    """The file of ``filename``: the file itself, or the shipped ``folder/<filename>.yaml``.

    Raises:
        ValueError: neither a file nor a shipped file's name; the message names ``what`` was
            asked for and lists the ``shipped_what`` (the stems of ``folder``'s YAML files).
    """
    path = Path(filename)
    if path.is_file():
        return path
    shipped = folder / f"{filename}.yaml"
    if path.suffix or not shipped.is_file():
        names = ", ".join(sorted(p.stem for p in folder.glob("*.yaml")))
        raise ValueError(f"no {what} {str(filename)!r} ({shipped_what}: {names})")
    return shipped


def scenario_path(filename: str | Path) -> Path:
    """The file of ``filename``: the file itself, or the shipped scenario of that name.

    Raises:
        ValueError: neither a file nor a shipped scenario's name.
    """
    return shipped_file(filename, diagrams_dir(), "scenario file", "shipped scenarios")


def read_scenario(
    filename: str | Path | None = None, data: str | None = None, name: str | None = None
) -> ScenarioFile:
    """:func:`load_scenario`'s scenario, with the older format's sections it set aside (the
    study layer maps a ``study`` section onto a study's settings).

    Raises:
        ValueError: as :func:`load_scenario`.
    """
    source = "<data>" if data is not None else "<default>"
    if filename is not None and data is None:
        path = scenario_path(filename)
        source = str(path)
        data = read_yaml_file(path)
    legacy: dict[str, str] = {}
    if data is not None and name is None:
        try:
            data, legacy = split_sections(data, tuple(LEGACY_SECTIONS))
        except yaml.YAMLError as err:
            raise ValueError(f"{source}: {type(err).__name__}: {err}") from None
    return ScenarioFile(load_config_yaml(Scenario, data, source, name), source, legacy)


def scenario_named(spec: "Scenario | str", folder: Path | None, default: Scenario) -> ScenarioFile:
    """The scenario a document names (a study's, a calibration's or a run's ``scenario`` field).

    Args:
        spec: a scenario itself (given inline), empty (``default``), a YAML file (a relative
            path is read from ``folder`` when the file is there) or a shipped scenario's name.
        folder: the folder of the document (None: relative paths from the working folder).
        default: the scenario of an empty ``spec``.

    Raises:
        ValueError: as :func:`load_scenario`.
    """
    if isinstance(spec, Scenario):
        return ScenarioFile(spec, "<inline>")
    if not spec:
        return ScenarioFile(default, "<default>")
    path = Path(spec)
    if folder is not None and not path.is_absolute() and (Path(folder) / path).is_file():
        path = Path(folder) / path
    return read_scenario(path)


def _not_a_scenario(data: str, source: str, expected: type) -> None:
    """Raise ``ValueError`` when YAML text meant as ``expected`` (a document naming a
    scenario) holds a scenario's own sections: a scenario file given in its place."""
    try:
        doc = yaml.safe_load(data)
    except yaml.YAMLError:
        return  # the typed loader says what is wrong
    if not isinstance(doc, dict):
        return
    own = list(expected.__dataclass_fields__)
    sections = [k for k in doc if k not in own and k in Scenario.__dataclass_fields__]
    if sections:
        raise ValueError(
            f"{source}: expected a {expected.__name__} ({', '.join(own)}), got a scenario's "
            f"sections ({', '.join(map(str, sections))}): name the scenario file in its "
            "'scenario' field, or give it as --scenario"
        )


def load_document(cls: type, filename: str | Path | None = None, data: str | None = None):
    """A document of class ``cls`` that names a scenario (a study's, a calibration's or a
    run's) from a YAML file or text; the values it does not give keep their defaults.

    Raises:
        ValueError: a missing file, YAML that does not parse, an unknown field, a value of the
            wrong type or one a config rejects, or a scenario file in its place; the message
            names the source.
    """
    source = "<data>"
    if filename is not None and data is None:
        if not Path(filename).is_file():
            raise ValueError(f"no such file {str(filename)!r}")
        source = str(filename)
        data = read_yaml_file(filename)
    if data is not None:
        _not_a_scenario(data, source, cls)
    return load_config_yaml(cls, data, source)


def dump_document(document) -> str:
    """A document naming a scenario (its ``scenario`` field) as YAML, every value written; a
    scenario given by its file name is written as a plain string (the typed dumper tags the
    second member of the field's union, ``!!str``, which YAML does not need: a scalar there is
    a name, a mapping the scenario itself)."""
    text = dump_config_yaml(document)
    if isinstance(document.scenario, str):
        text = re.sub(r"^scenario: !!str ", "scenario: ", text, count=1, flags=re.MULTILINE)
    return text


def save_document(document, path: str | Path, kind: str) -> Path:
    """Write :func:`dump_document` to ``path`` under the header ``# sc_drake <kind>`` (its
    folder is created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"# sc_drake {kind}\n" + dump_document(document))
    return path


def load_scenario(
    filename: str | Path | None = None, data: str | None = None, name: str | None = None
) -> Scenario:
    """Load a :class:`Scenario` from YAML; the values it does not give keep their defaults.

    A file of the older format, which also carries a section of :data:`LEGACY_SECTIONS`
    (``study:``, ``operator:``, ``demonstrator:``), loads: the section is not read, and a
    :class:`LegacyScenarioWarning` says so (``sc-drake study`` reads a ``study`` section as
    the study's settings, :mod:`sc_drake.study.settings`; ``simulate`` and ``demo`` read the
    operators as their run document's, :mod:`sc_drake.sim.run_document`).

    Args:
        filename: a YAML file, or the name of a shipped scenario (``manual``, ``bsc``,
            ``bsc_sa``, ``demo``; :func:`shipped_scenarios`).
        data: YAML text instead of a file.
        name: top-level key to read (default: the whole document).

    Raises:
        ValueError: a missing file, YAML that does not parse, an unknown field, a value of the
            wrong type or one a config rejects; the message names the source.
    """
    read = read_scenario(filename, data, name)
    if read.legacy:
        warnings.warn(older_format(read, [legacy_note(read)]), LegacyScenarioWarning, stacklevel=2)
    return read.scenario


def legacy_note(read: ScenarioFile, sections: "tuple[str, ...] | None" = None) -> str:
    """What :func:`load_scenario` says of the older format's ``sections`` that ``read`` carries
    (default: all it carries): that they are not read, and the option that reads each kind
    (:data:`LEGACY_SECTIONS`); empty when it carries none of them."""
    names = [s for s in read.legacy if sections is None or s in sections]
    if not names:
        return ""
    options = ", ".join(dict.fromkeys(LEGACY_SECTIONS[s] for s in names))
    what = "section is" if len(names) == 1 else "sections are"
    return f"its {', '.join(names)} {what} not read (now given by {options})"


def older_format(read: ScenarioFile, notes: list[str]) -> str:
    """The one warning line of a scenario file of the older format: its source, then the
    ``notes`` (what each of its sections does; empty ones left out)."""
    return f"{read.source}: a scenario file of the older format: " + "; ".join(
        n for n in notes if n
    )


def dump_scenario(scenario: Scenario) -> str:
    """``scenario`` as YAML, every value written (:func:`load_scenario` reads it back)."""
    return dump_config_yaml(scenario)


def save_scenario(scenario: Scenario, path: str | Path) -> Path:
    """Write :func:`dump_scenario` to ``path`` (its folder is created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"# sc_drake scenario {scenario.name!r}\n" + dump_scenario(scenario))
    return path
