"""The virtual user study of the paper's protocol (§VI-B) with simulated operators.

For each novice operator (NO), drawn from the novice population by a seed, and one skilled
operator (SO):

1. **MSt** — the NO does 3 cycles manually on a fresh trench.
2. **DSt** — the SO demonstrates 3 cycles manually on a fresh trench; the subgoals are
   identified from that log by MCV + BNPC (a separate demonstration per NO, as in the paper:
   "the identified subgoals are also slightly different since different demonstrations
   generate different data sets").
3. **BSC-St** — the NO does 9 cycles with BSC (nominal subgoals) on a fresh trench.
4. **BSC/SA-St** — the NO does 9 cycles with BSC and subgoal adjustment on a fresh trench.

Each cycle's time and the dirt it delivered to the truck are scored from observation by
:mod:`sc_drake.task.monitor`. Nothing is tuned per operator or per stage: one study holds every
parameter for the whole study. A :class:`StudyConfig` is the study as it is asked for — its
settings (:class:`~sc_drake.study.settings.StudySettings`), the
:class:`~sc_drake.sim.scenario.Scenario` every trial runs with (machine, soil, monitor and
shared-control preset) and optionally a population — and is never changed;
:meth:`StudyConfig.resolved` gives the :class:`ResolvedStudy` that runs: the population read
(by :mod:`sc_drake.study.population`) and the settings as they take effect. The settings and
the scenario are two YAML documents (:mod:`sc_drake.study.settings`): a study document that
names its scenario file, so that the two files reproduce the study.

**Arms.** The stages are *arms*, each one entry of :data:`ARM_REGISTRY` (an :class:`Arm`: its
mode, description, shared-control rule and groups; :data:`ARMS`, the groups and ``--arms`` are
read from it): ``manual``, ``bsc`` and ``bsc_sa`` under the
study's shared-control preset, plus ablation arms (``bsc_sa_no_swai``: the AEHR hold of
Remark 3 without SWAI, β = 0; ``bsc_sa_deviation``: the deviation SWAI variant;
``bsc_tuned`` / ``bsc_sa_tuned``: the ``tuned`` preset; the readings' arms of
:data:`READING_ARMS`, each switching one reading of an ambiguous passage or the AEHR floor;
the oracle arms of :data:`ORACLE_ARMS`, ``bsc_oracle`` / ``bsc_sa_oracle``, in which the
blender's target is the subgoal the novice intends, at confidence 1: a diagnostic bound on
prediction).
Every arm runs the same novices with
the same seeds (:func:`operator_seeds`): the manual arm the behaviour seed, every assisted arm
the behaviour seed + 1 (:func:`arm_seed`), each on a fresh trench, so arms differ only in the
controller. The calibration (:mod:`sc_drake.study.calibrate`) runs its arms with the same rule.

**Demonstration trench.** The skilled operator demonstrates on a trench that deepens as it
digs (``demo_trench="deepening"``, the default: the paper's skilled operator dug sand during
its demonstration) or on one reset to its initial shape after every cycle (``"reset"``).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from sc_drake.control.presets import SharedControlParams, departures
from sc_drake.identification.identify import IdentificationParams, SubgoalIdentifier
from sc_drake.identification.identify import departures as identification_departures
from sc_drake.identification.logio import DemoLog
from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.checks import is_integer
from sc_drake.machine.conventions import COMMAND_COLUMNS, POSITION_COLUMNS
from sc_drake.operators.params import SKILLED, NovicePopulation, SkillParams
from sc_drake.operators.practice import practised_demonstrator
from sc_drake.sim.runs import TrialResult, TrialSpec, run_trial
from sc_drake.sim.scenario import MODES, Override, Scenario, SharedControlConfig
from sc_drake.study.diagnostics import (
    cycle_diagnostics,
    cycle_fates,
    monitor_cycle_index,
    phase_subgoals,
)
from sc_drake.study.population import resolve_population
from sc_drake.study.scale import cycle_mass_balance
from sc_drake.study.settings import StudySettings
from sc_drake.task.metrics import assistance_shares, prediction_measures
from sc_drake.viz.meshcat import start_meshcat

#: A rule for an arm's shared controller: the study's controller (``scenario.shared_control``)
#: → the arm's.
SharedRule = Callable[[SharedControlConfig], SharedControlConfig]

#: An override part of a :class:`Variant`: (field name, value) pairs, in order.
Overrides = tuple[tuple[str, Override], ...]


def study_controller(base: SharedControlConfig) -> SharedControlConfig:
    """The study's controller itself (the standard assisted arms)."""
    return base


def tuned_preset(base: SharedControlConfig) -> SharedControlConfig:
    """The ``tuned`` preset, whatever the study's controller."""
    return SharedControlConfig(preset="tuned")


def full_edge(base: SharedControlConfig) -> SharedControlConfig:
    """The study's controller with eq. 15's delta read as the full edge and the floor that
    keeps the same smallest box: a full-edge floor is twice a half-edge floor."""
    adjust = base.to_params().adjust
    floor = adjust.edge_floor * (1.0 if adjust.edge_reading == "full" else 2.0)
    return base.variant("edge_full", adjust={"edge_reading": "full", "edge_floor": floor})


def oracle_target(base: SharedControlConfig) -> SharedControlConfig:
    """The study's controller with the operator's intended subgoal as the blender's target
    (``intent_source="oracle"``), labelled ``<label>_oracle``."""
    return dataclasses.replace(base, name=f"{base.label}_oracle", intent_source="oracle")


@dataclass(frozen=True)
class Variant:
    """The study's controller with some values changed, labelled ``<label>_<suffix>``
    (:meth:`~sc_drake.sim.scenario.SharedControlConfig.variant`).

    Attributes:
        suffix: appended to the study controller's label.
        intent, blend, adjust: (field name, value) overrides of that part, in order; empty:
            the part as the study has it.
    """

    suffix: str
    intent: Overrides = ()
    blend: Overrides = ()
    adjust: Overrides = ()

    def __call__(self, base: SharedControlConfig) -> SharedControlConfig:
        """The arm's controller with the study's controller ``base``."""
        parts = {
            part: dict(values)
            for part, values in (
                ("intent", self.intent),
                ("blend", self.blend),
                ("adjust", self.adjust),
            )
            if values
        }
        return base.variant(self.suffix, **parts)


#: The groups of arms ``--arms`` accepts → what they hold, in words (the ``--arms`` help).
#: Which arms a group holds is said by the arms themselves (:attr:`Arm.groups`).
ARM_GROUPS: dict[str, str] = {
    "standard": "the paper's stages",
    "ablation": "the standard arms and every ablation arm",
    "readings": "the standard arms and each reading of the preset switched",
    "oracle": "the standard arms and their oracle arms, whose target is the novice's intended "
    "subgoal",
}


@dataclass(frozen=True)
class Arm:
    """One arm of the study, as the registry (:data:`ARM_REGISTRY`) holds it.

    Attributes:
        name: the arm's name (``StudySettings.arms``, ``--arms``).
        mode: the closed loop's mode, one of :data:`~sc_drake.sim.scenario.MODES`.
        description: one line on what the arm changes.
        shared: how the arm's shared controller derives from the study's; ``None`` exactly
            when the mode is ``manual``.
        groups: the groups of :data:`ARM_GROUPS` the arm belongs to.

    Raises:
        ValueError: naming the arm, when any of these is missing or wrong.
    """

    name: str
    mode: str
    description: str
    shared: SharedRule | None = None
    groups: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "groups", tuple(self.groups))
        problem = None
        if not self.name or not self.description:
            problem = "needs a name and a description"
        elif self.mode not in MODES:
            problem = f"mode must be one of {', '.join(MODES)}, got {self.mode!r}"
        elif self.mode != "manual" and not callable(self.shared):
            problem = f"the assisted mode {self.mode!r} needs a shared-control rule"
        elif self.mode == "manual" and self.shared is not None:
            problem = "the manual mode runs no shared controller, got a shared-control rule"
        elif unknown := [g for g in self.groups if g not in ARM_GROUPS]:
            problem = f"unknown groups {unknown} (known: {', '.join(ARM_GROUPS)})"
        elif len(set(self.groups)) != len(self.groups):
            problem = f"a group is repeated in {self.groups}"
        if problem is not None:
            raise ValueError(f"arm {self.name!r}: {problem}")


def arm_registry(arms: tuple[Arm, ...]) -> dict[str, Arm]:
    """Name → arm, in the order of ``arms``.

    Raises:
        ValueError: an arm named twice, or a group of :data:`ARM_GROUPS` no arm belongs to.
    """
    registry: dict[str, Arm] = {}
    for arm in arms:
        if arm.name in registry:
            raise ValueError(f"arm {arm.name!r}: defined twice")
        registry[arm.name] = arm
    for group in ARM_GROUPS:
        if not any(group in arm.groups for arm in arms):
            raise ValueError(f"arm group {group!r}: no arm belongs to it")
    return registry


#: The standard arms belong to every group: each group runs them beside its own.
_EVERY_GROUP = tuple(ARM_GROUPS)

#: Every arm of the study, in order: the groups list their arms in this order (and the
#: study's tables report them in the order the study runs them). The manual arm runs no shared
#: controller; ``bsc`` / ``bsc_sa`` run the study's own.
ARM_REGISTRY: dict[str, Arm] = arm_registry(
    (
        Arm("manual", "manual", "no assistance", None, _EVERY_GROUP),
        Arm("bsc", "bsc", "BSC, nominal subgoals (study preset)", study_controller, _EVERY_GROUP),
        Arm(
            "bsc_sa",
            "bsc_sa",
            "BSC with subgoal adjustment (study preset)",
            study_controller,
            _EVERY_GROUP,
        ),
        Arm(
            "bsc_sa_no_swai",
            "bsc_sa",
            "AEHR hold (Remark 3) without SWAI: beta = 0",
            Variant("no_swai", adjust=(("beta", 0.0),)),
            ("ablation",),
        ),
        Arm(
            "bsc_sa_deviation",
            "bsc_sa",
            "SWAI integrates only the non-approach action",
            Variant("deviation", adjust=(("swai_mode", "deviation"),)),
            ("ablation",),
        ),
        Arm("bsc_tuned", "bsc", "BSC under the tuned preset", tuned_preset, ("ablation",)),
        Arm("bsc_sa_tuned", "bsc_sa", "BSC/SA under the tuned preset", tuned_preset, ("ablation",)),
        Arm(
            "bsc_oem_signed",
            "bsc",
            "BSC, eq. 12 read signed (omega < 0 turns the DSC around)",
            Variant("oem_signed", blend=(("oem_reading", "signed"),)),
            ("readings",),
        ),
        Arm(
            "bsc_sa_oem_signed",
            "bsc_sa",
            "BSC/SA, eq. 12 read signed",
            Variant("oem_signed", blend=(("oem_reading", "signed"),)),
            ("readings",),
        ),
        Arm(
            "bsc_sa_edge_full",
            "bsc_sa",
            "BSC/SA, eq. 15's delta read as the full edge (floor 0.13: the same smallest box)",
            full_edge,
            ("readings",),
        ),
        Arm(
            "bsc_sa_no_floor",
            "bsc_sa",
            "BSC/SA without the AEHR floor (eq. 15 alone)",
            Variant("no_floor", adjust=(("edge_floor", 0.0),)),
            ("readings",),
        ),
        Arm(
            "bsc_blend_lever",
            "bsc",
            "BSC, eq. 10 blending the valve commands as they are",
            Variant("blend_lever", blend=(("blend_space", "lever"),)),
            ("readings",),
        ),
        Arm(
            "bsc_sa_blend_lever",
            "bsc_sa",
            "BSC/SA, eq. 10 blending the valve commands as they are",
            Variant("blend_lever", blend=(("blend_space", "lever"),)),
            ("readings",),
        ),
        Arm(
            "bsc_sa_hold_release",
            "bsc_sa",
            "BSC/SA with the hold released on evidence (the filter runs in the AEHR; a departure)",
            Variant(
                "hold_release",
                intent=(("hold_release", True),),
                adjust=(("release_on_retarget", True),),
            ),
            ("readings",),
        ),
        Arm(
            "bsc_blend_velocity",
            "bsc",
            "BSC, eq. 10 blending the velocities the commands stand for",
            Variant("blend_velocity", blend=(("blend_space", "velocity"),)),
        ),
        Arm(
            "bsc_sa_blend_velocity",
            "bsc_sa",
            "BSC/SA, eq. 10 blending the velocities the commands stand for",
            Variant("blend_velocity", blend=(("blend_space", "velocity"),)),
        ),
        Arm(
            "bsc_oracle",
            "bsc",
            "BSC with the operator's intended subgoal as the target (diagnostic)",
            oracle_target,
            ("oracle",),
        ),
        Arm(
            "bsc_sa_oracle",
            "bsc_sa",
            "BSC/SA with the operator's intended subgoal as the target (diagnostic)",
            oracle_target,
            ("oracle",),
        ),
    )
)


def group_arms(group: str) -> tuple[str, ...]:
    """The arms of ``group`` (one of :data:`ARM_GROUPS`), in the registry's order, the manual
    arm included.

    Raises:
        ValueError: an unknown group.
    """
    if group not in ARM_GROUPS:
        raise ValueError(f"arm group must be one of {', '.join(ARM_GROUPS)}, got {group!r}")
    return tuple(name for name, arm in ARM_REGISTRY.items() if group in arm.groups)


def _assisted(arms: tuple[str, ...]) -> tuple[str, ...]:
    """``arms`` without the manual arm (the groups' own lists, as the runner reports them)."""
    return tuple(name for name in arms if ARM_REGISTRY[name].mode != "manual")


#: Arm name → (mode, description), from :data:`ARM_REGISTRY`. The shared controller of each
#: arm comes from :func:`arm_shared`.
ARMS: dict[str, tuple[str, str]] = {
    name: (arm.mode, arm.description) for name, arm in ARM_REGISTRY.items()
}
#: The standard arms (``--arms standard``): the paper's stages, one per mode.
STAGES: tuple[str, ...] = group_arms("standard")
#: The ablation's arms, in the order they are reported.
ABLATION_ARMS: tuple[str, ...] = _assisted(group_arms("ablation"))
#: The arms of the readings' ablation (``--arms readings``): each switches one reading of the
#: study's preset, or its floor, against the preset itself.
READING_ARMS: tuple[str, ...] = _assisted(group_arms("readings"))
#: The oracle bound on prediction (``--arms oracle``): each assisted arm beside the same arm
#: with the predicted target replaced by the operator's intended subgoal at confidence 1.
ORACLE_ARMS: tuple[str, ...] = _assisted(group_arms("oracle"))
DEMO_TRENCHES = ("deepening", "reset")


def registered_arm(arm: str) -> Arm:
    """The registry's entry of ``arm``.

    Raises:
        ValueError: an arm the registry does not hold.
    """
    if arm not in ARM_REGISTRY:
        raise ValueError(f"arm must be one of {', '.join(ARM_REGISTRY)}, got {arm!r}")
    return ARM_REGISTRY[arm]


def arm_shared(arm: str, base: SharedControlConfig) -> SharedControlConfig | None:
    """The shared controller of ``arm`` with the study's controller ``base`` (None: manual)."""
    rule = registered_arm(arm).shared
    return None if rule is None else rule(base)


def arm_scenario(arm: str, scenario: Scenario) -> Scenario:
    """The scenario the trials of ``arm`` run: the study's, with the arm's mode and shared
    controller."""
    shared = arm_shared(arm, scenario.shared_control)
    return dataclasses.replace(
        scenario,
        mode=registered_arm(arm).mode,
        shared_control=shared or scenario.shared_control,
    )


def arm_seed(arm: str, behaviour_seed: int) -> int:
    """The seed an operator runs ``arm`` with: its behaviour seed in the manual arm, that seed
    + 1 in every assisted arm (see the module docstring)."""
    return behaviour_seed if registered_arm(arm).mode == "manual" else behaviour_seed + 1


def arm_cycles(arm: str, manual_cycles: int, assisted_cycles: int) -> int:
    """The cycles ``arm`` runs: ``manual_cycles`` in the manual arm, ``assisted_cycles`` in
    every assisted arm (the study's rule, which the calibration follows)."""
    return manual_cycles if registered_arm(arm).mode == "manual" else assisted_cycles


def operator_seeds(seed: int, n_operators: int) -> list[tuple[int, int, int]]:
    """(novice population seed, novice behaviour seed, skilled demo seed) of each of
    ``n_operators`` operators, drawn from the master seed ``seed``."""
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, 2**31 - 1, size=(n_operators, 3))
    return [tuple(int(v) for v in row) for row in draws]


#: Identification settings for the excavator task (used by the study and the demo):
#: eq. 9 with the joystick's full range [-1, 1] (the device range is known, so a demonstration
#: that never uses full lever travel is not stretched), the default MCV ratio gamma = 0.2 and
#: window 0.5 s, and the swing weighted 2 in eqs. 6-7 — the paper's weights exist "to
#: selectively emphasize the motion of one or more specific robot DOF, which will cause a more
#: significant change of robot configuration": the swing carries the whole arm between the
#: trench and the truck. Measured on a 3-cycle skilled demonstration: with unit weights gamma =
#: 0.2 finds no subgoal at the truck; with w_swing = 2 it finds 7 subgoals, one per phase, each
#: within 0.03-0.08 of the joint range of the operator's own phase target.
#: The transition matrix is smoothed with a = 0.1 (not 1): a 3-cycle demonstration gives each
#: row only ~3 counts, and a = 1 would spread a third of every row over unseen transitions.
#: The subgoals are the identification's defaults, chosen on synthetic tuning seeds, never on
#: the study's demonstrations: the recurrent rule (switching events that recur over the
#: cycles) with the ``start`` window alignment. (Under the paper's rule this task used
#: ``center``, measured on the study's own 10 skilled demonstrations: 75.7 % of the phase
#: targets within 0.1 rad, K = 8.5 on average for 7 phases.)
TASK_IDENTIFICATION = IdentificationParams(
    gamma=0.2,
    weights=(2.0, 1.0, 1.0, 1.0),
    command_range=((-1.0,) * 4, (1.0,) * 4),
    transition_smoothing=0.1,
)


def with_subgoal_rule(params: IdentificationParams, rule: str) -> IdentificationParams:
    """``params`` with the subgoal rule ``rule`` and that rule's own default window alignment
    (:data:`~sc_drake.identification.identify.DEFAULT_WINDOW_ALIGNS`)."""
    return dataclasses.replace(params, subgoal_rule=rule, window_align=None)


def _check_study(settings: StudySettings, record_operator: int | None) -> None:
    """Raise ``ValueError`` for arms, a demonstration trench or a recorded operator the study
    cannot run (the settings check their own values)."""
    if not settings.arms:
        raise ValueError("arms must name at least one arm")
    for arm in settings.arms:
        if arm not in ARM_REGISTRY:
            raise ValueError(f"arms: unknown arm {arm!r} (one of {', '.join(ARM_REGISTRY)})")
    if len(set(settings.arms)) != len(settings.arms):
        raise ValueError(f"arms must not repeat, got {settings.arms}")
    if settings.demo_trench not in DEMO_TRENCHES:
        raise ValueError(
            f"demo_trench must be one of {DEMO_TRENCHES}, got {settings.demo_trench!r}"
        )
    if record_operator is not None and not (
        is_integer(record_operator) and 0 <= record_operator < settings.n_operators
    ):
        raise ValueError(
            f"record_operator must be None or in [0, {settings.n_operators}), got {record_operator}"
        )


def _check_arm_controllers(settings: StudySettings, scenario: Scenario) -> None:
    """Raise ``ValueError`` naming the arm when an arm's shared controller cannot be built on
    the study's (for example an arm whose departure needs the goal filter, under a preset
    whose predictor is another)."""
    for arm in settings.arms:
        try:
            shared = arm_shared(arm, scenario.shared_control)
            if shared is not None:
                shared.to_params()
        except ValueError as err:
            raise ValueError(
                f"arms: arm {arm!r} cannot run on the study's shared controller: {err}"
            ) from None


def _check_types(settings: object, scenario: object) -> None:
    """Raise ``ValueError`` unless ``settings`` is a StudySettings and ``scenario`` a Scenario."""
    if not isinstance(settings, StudySettings):
        raise ValueError(f"settings must be a StudySettings, got {type(settings).__name__}")
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")


@dataclass(frozen=True)
class StudyConfig:
    """A study as it is asked for: its settings, the scenario of its trials and, optionally, a
    population. Nothing is changed on construction; :meth:`resolved` gives the study as it
    runs (:class:`ResolvedStudy`), with every value effective.

    Attributes:
        settings: the study's settings (default: the defaults of
            :class:`~sc_drake.study.settings.StudySettings`, whose population is
            :data:`~sc_drake.machine.conventions.DEFAULT_POPULATION`).
        scenario: the scenario of every trial (machine, soil, monitor and the study's shared
            controller; each arm sets its mode and shared controller, see
            :func:`arm_scenario`).
        identification: MCV + BNPC parameters; a subgoal rule other than
            ``settings.subgoal_rule`` is replaced by that rule, with its own window alignment
            (:func:`with_subgoal_rule`).
        record_operator: index of the operator whose BSC/SA stage is recorded in Meshcat
            (None: no recording; ``settings.record`` says only whether one is, and a study
            started from its settings, :meth:`from_settings`, records operator 0).
        population: the novice population the operators are drawn from (None: the one
            ``settings.population`` names, see
            :func:`~sc_drake.study.population.resolve_population`).

    Raises:
        ValueError: settings or a scenario of the wrong type, an unknown or repeated arm, no
            arm, an unknown demonstration trench or a recorded operator out of range.
    """

    settings: StudySettings = field(default_factory=StudySettings)
    scenario: Scenario = field(default_factory=Scenario)
    identification: IdentificationParams = TASK_IDENTIFICATION
    record_operator: int | None = 0
    population: NovicePopulation | None = None

    def __post_init__(self) -> None:
        _check_types(self.settings, self.scenario)
        _check_study(self.settings, self.record_operator)
        _check_arm_controllers(self.settings, self.scenario)

    @classmethod
    def from_settings(cls, settings: StudySettings, scenario: Scenario) -> StudyConfig:
        """The study of ``settings``, its trials run with ``scenario``; it records operator 0
        when ``settings.record`` is set (the study a study document describes)."""
        return cls(settings, scenario, record_operator=0 if settings.record else None)

    def resolved(self) -> ResolvedStudy:
        """The study as it runs: ``settings.record`` set from ``record_operator``; without a
        given population, the one ``settings.population`` names, read, and
        ``settings.population`` set to its source (``hand`` while no calibrated population
        is shipped); the identification under the settings' subgoal rule.

        Raises:
            ValueError: a population that is not ``calibrated``, ``hand`` or a readable
                population file.
        """
        settings = dataclasses.replace(self.settings, record=self.record_operator is not None)
        population = self.population
        if population is None:
            population, source = resolve_population(settings.population)
            settings = dataclasses.replace(settings, population=source)
        identification = self.identification
        if identification.subgoal_rule != settings.subgoal_rule:
            identification = with_subgoal_rule(identification, settings.subgoal_rule)
        return ResolvedStudy(
            settings=settings,
            scenario=self.scenario,
            identification=identification,
            record_operator=self.record_operator,
            population=population,
        )


@dataclass(frozen=True)
class ResolvedStudy:
    """Every parameter of a study as it runs, fixed once: what :meth:`StudyConfig.resolved`
    gives, what the runner runs and keeps (``OUT/config.pickle``) and what the study's output
    lists (:meth:`describe`).

    Attributes:
        settings: the effective settings: ``record`` says whether an operator is recorded,
            ``population`` names where the population came from (``hand``, ``calibrated`` or
            a file path; the name the settings gave when the population was given).
        scenario: the scenario of every trial: the study's effective scenario
            (``OUT/scenario.yaml``, which ``OUT/study.yaml`` names).
        identification: MCV + BNPC parameters, under ``settings.subgoal_rule``.
        record_operator: index of the operator whose BSC/SA stage is recorded (None: none).
        population: the novice population the operators are drawn from.

    Raises:
        ValueError: what :class:`StudyConfig` rejects, or values that disagree
            (``settings.record`` against ``record_operator``, an identification under another
            subgoal rule).
    """

    settings: StudySettings
    scenario: Scenario
    identification: IdentificationParams
    record_operator: int | None
    population: NovicePopulation

    def __post_init__(self) -> None:
        _check_types(self.settings, self.scenario)
        _check_study(self.settings, self.record_operator)
        _check_arm_controllers(self.settings, self.scenario)
        if self.settings.record != (self.record_operator is not None):
            raise ValueError(
                f"settings.record ({self.settings.record}) must say whether an operator is "
                f"recorded (record_operator {self.record_operator})"
            )
        if self.identification.subgoal_rule != self.settings.subgoal_rule:
            raise ValueError(
                f"the identification's subgoal rule ({self.identification.subgoal_rule!r}) "
                f"must be the settings' ({self.settings.subgoal_rule!r})"
            )

    def resolved(self) -> ResolvedStudy:
        """The study itself: it is resolved already (so a runner takes either kind)."""
        return self

    @property
    def population_source(self) -> str:
        """Where ``population`` came from (``"hand"``: the hand-set ranges of
        :mod:`sc_drake.operators.params`; ``"calibrated"`` or a file path otherwise)."""
        return self.settings.population

    @property
    def shared(self) -> SharedControlParams:
        """The study's shared-control parameters (of the assisted standard arms)."""
        return self.scenario.shared_control.to_params()

    def seeds(self) -> list[tuple[int, int, int]]:
        """(novice population seed, novice behaviour seed, skilled demo seed) per operator."""
        return operator_seeds(self.settings.seed, self.settings.n_operators)

    def cycles_of(self, arm: str) -> int:
        """Cycles an arm runs (manual: ``manual_cycles``; assisted: ``assisted_cycles``)."""
        return arm_cycles(arm, self.settings.manual_cycles, self.settings.assisted_cycles)

    def describe(self) -> dict:
        """A JSON-able listing of the parameters."""

        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, (np.floating, np.integer)):
                return v.item()
            if isinstance(v, np.ndarray):
                return v.tolist()
            return v

        settings = asdict(self.settings)
        del settings["record"]  # record_operator says which operator is recorded
        settings["population_source"] = settings.pop("population")
        out = clean(
            {
                **settings,
                "scenario": asdict(self.scenario),
                "identification": asdict(self.identification),
                "record_operator": self.record_operator,
                "population": asdict(self.population),
            }
        )
        out["shared"] = self.shared.describe()
        out["departures"] = {
            "shared_control": departures(self.shared),
            "identification": identification_departures(self.identification),
        }
        base = self.scenario.shared_control
        out["arm_presets"] = {
            arm: None if arm_shared(arm, base) is None else arm_shared(arm, base).label
            for arm in self.settings.arms
        }
        return out


@dataclass
class StageResult:
    """One arm of one operator: cycle times (s), dirt per cycle (kg), outcomes, diagnostics.

    Attributes:
        stage: the arm's name.
        cycle_times: scored cycle times, s, in cycle order.
        dirt_kg: dirt delivered per scored cycle, kg.
        outcomes: the operator's own cycle outcomes (``completed`` / ``timeout``).
        diagnostics: per-cycle mechanism diagnostics (dicts of
            :class:`~sc_drake.study.diagnostics.CycleDiagnostics`, with the cycle's sand
            budget of :class:`~sc_drake.study.scale.CycleMassBalance` merged in).
        target_match: share of the assisted time in which the predicted target was the
            operator's intended subgoal (NaN in manual).
        target_changes_per_cycle: predicted-target changes per operator cycle (NaN in manual).
        fates: per operator cycle, what became of it (dicts of
            :class:`~sc_drake.study.diagnostics.CycleFate`: scored, unscored with the
            monitor's reason, or timed out with the phase; and the phases accepted, by
            reason).
        prediction: how the predicted target followed the intended subgoal
            (:class:`~sc_drake.task.metrics.PredictionMeasures` as a dict; empty in manual).
        cycle_index: per scored cycle, the operator cycle (0-based) it belongs to
            (:func:`~sc_drake.study.diagnostics.monitor_cycle_index`), which sets its group;
            empty: the n-th scored cycle is the n-th cycle (results of earlier versions).
    """

    stage: str
    cycle_times: list[float]
    dirt_kg: list[float]
    outcomes: list[str]
    diagnostics: list[dict] = field(default_factory=list)
    target_match: float = float("nan")
    target_changes_per_cycle: float = float("nan")
    fates: list[dict] = field(default_factory=list)
    prediction: dict = field(default_factory=dict)
    cycle_index: list[int] = field(default_factory=list)


@dataclass
class OperatorResult:
    """Everything one operator's session produced (picklable, for Dask; JSON for resuming)."""

    index: int
    operator: str
    seeds: tuple[int, int, int]
    stages: dict[str, StageResult]
    subgoals: np.ndarray
    subgoals_adjusted: np.ndarray
    heights_initial: np.ndarray
    heights_after_bsc_sa: np.ndarray
    n_subgoals: int
    roles: dict[str, int] = field(default_factory=dict)
    recording_html: str | None = None
    sim_time: float = 0.0
    wall_time: float = 0.0

    def to_json(self) -> dict:
        """A JSON-able dict (floats as Python floats; arrays as nested lists; no recording)."""
        return {
            "index": self.index,
            "operator": self.operator,
            "seeds": list(self.seeds),
            "stages": {k: asdict(v) for k, v in self.stages.items()},
            "subgoals": self.subgoals.tolist(),
            "subgoals_adjusted": self.subgoals_adjusted.tolist(),
            "heights_initial": self.heights_initial.tolist(),
            "heights_after_bsc_sa": self.heights_after_bsc_sa.tolist(),
            "n_subgoals": self.n_subgoals,
            "roles": dict(self.roles),
            "sim_time": self.sim_time,
            "wall_time": self.wall_time,
        }

    @classmethod
    def from_json(cls, d: dict) -> OperatorResult:
        """Inverse of :meth:`to_json` (the recording is not kept)."""
        return cls(
            index=int(d["index"]),
            operator=str(d["operator"]),
            seeds=tuple(int(v) for v in d["seeds"]),
            stages={k: StageResult(**v) for k, v in d["stages"].items()},
            subgoals=np.asarray(d["subgoals"], dtype=float),
            subgoals_adjusted=np.asarray(d["subgoals_adjusted"], dtype=float),
            heights_initial=np.asarray(d["heights_initial"], dtype=float),
            heights_after_bsc_sa=np.asarray(d["heights_after_bsc_sa"], dtype=float),
            n_subgoals=int(d["n_subgoals"]),
            roles={k: int(v) for k, v in d.get("roles", {}).items()},
            sim_time=float(d["sim_time"]),
            wall_time=float(d["wall_time"]),
        )


def identify_from_trial(trial, params: IdentificationParams) -> SubgoalModel:
    """Identify subgoals (MCV + BNPC) from a demonstration trial's logs."""
    t, u = trial.logs["operator_command"]
    _, x = trial.logs["state"]
    log = DemoLog(
        t=t,
        commands=u,
        states=x[:, :4],
        command_names=COMMAND_COLUMNS,
        state_names=POSITION_COLUMNS,
    )
    return SubgoalIdentifier(params).fit(log)


def demonstrate(
    scenario: Scenario,
    seed: int,
    cycles: int,
    identification: IdentificationParams = TASK_IDENTIFICATION,
    trench: str = "deepening",
    demonstrator_spec: str = StudySettings.demonstrator,
) -> tuple[TrialResult, SubgoalModel]:
    """DSt: the skilled operator's (:func:`demonstrator` of ``demonstrator_spec``, the
    study's ``StudySettings.demonstrator``) manual demonstration of ``cycles`` cycles under
    ``scenario`` (on a trench that deepens as it digs, or one reset after every cycle:
    ``trench`` is ``"reset"``) and the subgoals identified from it."""
    demo = run_trial(
        arm_scenario("manual", scenario),
        TrialSpec(
            demonstrator(demonstrator_spec, scenario),
            seed,
            cycles,
            reset_trench_each_cycle=trench == "reset",
        ),
    )
    return demo, identify_from_trial(demo, identification)


def demonstrator(spec: str, scenario: Scenario) -> SkillParams:
    """The skilled operator ``spec`` names (one of
    :data:`~sc_drake.study.settings.DEMONSTRATORS`): :data:`SKILLED`, or the practised
    demonstrator for the scenario's bucket capacity
    (:func:`~sc_drake.operators.practice.practised_demonstrator`)."""
    if spec == "skilled_practice":
        return practised_demonstrator(capacity=scenario.soil.capacity)
    return SKILLED


def _stage(trial, stage: str, roles, nominal) -> StageResult:
    diags = cycle_diagnostics(
        trial.logs,
        trial.operator_cycles,
        trial.snapshots,
        roles if nominal is not None else None,
        nominal,
    )
    match = changes = float("nan")
    prediction: dict = {}
    if nominal is not None:
        try:
            match = assistance_shares(trial.logs, nominal).target_match
            prediction = prediction_measures(trial.logs, nominal).as_dict()
        except ValueError:
            match = float("nan")
        _, k = trial.logs["target_index"]
        n_cyc = max(len(trial.operator_cycles), 1)
        changes = float(np.count_nonzero(np.diff(k[:, 0]) != 0)) / n_cyc
    soil = trial.scenario.soil.to_params()
    balance = {
        b.cycle: b.as_dict()
        for b in cycle_mass_balance(
            trial.logs, trial.operator_cycles, trial.snapshots, soil.capacity, soil.bulk_density
        )
    }
    rows = []
    for d in diags:
        extra = {k: v for k, v in balance.get(d.cycle, {}).items() if k not in ("cycle", "outcome")}
        rows.append({**d.as_dict(), **extra})
    t_log, x_log = trial.logs["state"]
    swing_rule = (
        t_log,
        x_log[:, 0],
        trial.operator_cycles,
        trial.scenario.monitor.truck_swing,
        trial.scenario.monitor.return_swing,
    )
    fates = cycle_fates(*swing_rule)
    index = monitor_cycle_index(*swing_rule)
    if len(index) != len(trial.cycles):  # the monitor stopped early: keep the cycle order
        index = list(range(len(trial.cycles)))
    return StageResult(
        stage=stage,
        cycle_times=[c.cycle_time for c in trial.cycles],
        dirt_kg=[c.dirt_kg for c in trial.cycles],
        outcomes=[r.outcome for r in trial.operator_cycles],
        diagnostics=rows,
        target_match=float(match),
        target_changes_per_cycle=float(changes),
        fates=[f.as_dict() for f in fates],
        prediction=prediction,
        cycle_index=index,
    )


def run_operator(index: int, config: ResolvedStudy) -> OperatorResult:
    """One novice operator's whole session (MSt, DSt and the assisted arms); deterministic."""
    seeds = config.seeds()[index]
    pop_seed, behaviour_seed, demo_seed = seeds
    skill = config.population.sample(pop_seed)
    settings = config.settings
    wall = time.perf_counter()
    demo, model = demonstrate(
        config.scenario,
        demo_seed,
        settings.demo_cycles,
        config.identification,
        settings.demo_trench,
        settings.demonstrator,
    )
    nominal = model.subgoals.copy()
    roles = phase_subgoals(demo.operator_cycles, nominal)
    trials = [demo]
    stages: dict[str, StageResult] = {}
    adjusted, heights0, heights1 = nominal.copy(), None, None
    html = None
    for arm in settings.arms:
        mode = ARM_REGISTRY[arm].mode
        meshcat = None
        record = arm == "bsc_sa" and config.record_operator == index
        if record:
            meshcat = start_meshcat()
        trial = run_trial(
            arm_scenario(arm, config.scenario),
            TrialSpec(skill, arm_seed(arm, behaviour_seed), config.cycles_of(arm)),
            None if mode == "manual" else model,
            meshcat=meshcat,
            record=record,
        )
        if meshcat is not None:
            html = meshcat.StaticHtml()
        trials.append(trial)
        stages[arm] = _stage(trial, arm, roles, None if mode == "manual" else nominal)
        if heights0 is None:
            heights0 = trial.heights_initial
        if arm == "bsc_sa" or (mode == "bsc_sa" and heights1 is None):
            adjusted = trial.subgoals_final.subgoals.copy()
            heights1 = trial.heights_final
    return OperatorResult(
        index=index,
        operator=skill.name,
        seeds=seeds,
        stages=stages,
        subgoals=nominal,
        subgoals_adjusted=adjusted,
        heights_initial=heights0,
        heights_after_bsc_sa=heights1 if heights1 is not None else heights0,
        n_subgoals=int(nominal.shape[0]),
        roles=roles,
        recording_html=html,
        sim_time=sum(tr.sim_time for tr in trials),
        wall_time=time.perf_counter() - wall,
    )
