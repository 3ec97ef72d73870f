"""A study's settings, and the study as a YAML document of its own that names a scenario.

:class:`StudySettings` are the virtual study's own values (operators, seeds, cycles, arms,
population, demonstrator, subgoal rule). A :class:`StudyDocument` is a study as a file: the
scenario its trials run (a scenario file, a shipped scenario's name, the scenario given
inline, or the default study scenario) and those settings. It is loaded and written with
pydrake's typed YAML loader and dumper, as a scenario is (:func:`load_study`,
:func:`dump_study`, :func:`save_study`). A study's output folder holds the two files it ran
with, ``scenario.yaml`` and a ``study.yaml`` that names it, so that
``sc-drake study --study OUT/study.yaml`` runs the same study again::

    # sc_drake study
    scenario: scenario.yaml
    study:
      n_operators: 10
      seed: 2024
      arms: [manual, bsc, bsc_sa]
      population: calibrated

**The older format.** A scenario file written before the settings had a document of their
own carries them as its ``study`` section; :func:`legacy_settings` reads that section as
:class:`StudySettings` (``sc-drake study --scenario OLD/scenario.yaml`` still runs the study
it describes, and says that the format is the older one).
"""

# No `from __future__ import annotations`: the typed loader needs real type objects.

from dataclasses import dataclass, field
from pathlib import Path

from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE, SUBGOAL_RULES
from sc_drake.machine.checks import require_choice, require_count
from sc_drake.machine.conventions import DEFAULT_POPULATION, SKILLED_SPECS
from sc_drake.sim.scenario import (
    MODES,
    Scenario,
    ScenarioFile,
    dump_document,
    load_config_yaml,
    load_document,
    save_document,
    scenario_named,
)

#: The study's demonstrators (:attr:`StudySettings.demonstrator`).
DEMONSTRATORS: tuple[str, ...] = SKILLED_SPECS


@dataclass(frozen=True)
class StudySettings:
    """The virtual study (``sc-drake study``; see :mod:`sc_drake.study.protocol`).

    Attributes:
        n_operators: novice operators.
        seed: master seed; the operators' and demonstrations' seeds are drawn from it.
        manual_cycles, assisted_cycles, demo_cycles: cycles per stage (3, 9, 3 in the paper).
        arms: the arms to run, in order (names of :data:`sc_drake.study.protocol.ARMS`).
        demo_trench: ``deepening`` or ``reset`` (the demonstration's trench).
        record: record the first operator's BSC/SA stage in Meshcat.
        population: the novice population: ``calibrated`` (the one shipped with the
            package; the default, :data:`~sc_drake.machine.conventions.DEFAULT_POPULATION`),
            ``hand`` (the hand-set ranges) or a population JSON file.
        demonstrator: the skilled operator who demonstrates (one of :data:`DEMONSTRATORS`):
            ``skilled_practice`` (the default: the cut that fills the bucket at a handbook
            fill factor, carried curled; :mod:`sc_drake.operators.practice`) or ``skilled``
            (a fixed 0.03 m cut, carried at the task's carry pitch).
        subgoal_rule: how the demonstration's subgoals are formed (one of
            :data:`~sc_drake.identification.identify.SUBGOAL_RULES`): ``recurrent`` (the
            default, switching events that recur over the cycles; a departure from the paper)
            or ``paper`` (every state of eq. 8's distribution clustered, as the paper does).
    """

    n_operators: int = 10
    seed: int = 2024
    manual_cycles: int = 3
    assisted_cycles: int = 9
    demo_cycles: int = 3
    arms: tuple[str, ...] = MODES
    demo_trench: str = "deepening"
    record: bool = True
    population: str = DEFAULT_POPULATION
    demonstrator: str = "skilled_practice"
    subgoal_rule: str = DEFAULT_SUBGOAL_RULE

    def __post_init__(self) -> None:
        object.__setattr__(self, "arms", tuple(self.arms))
        require_choice(self, "subgoal_rule", SUBGOAL_RULES)
        require_choice(self, "demonstrator", DEMONSTRATORS)
        require_count(self, "seed", minimum=0)
        require_count(self, "n_operators", "manual_cycles", "assisted_cycles", "demo_cycles")


def default_study_scenario() -> Scenario:
    """The scenario of a study that names none: every value its default, named ``study``."""
    return Scenario(name="study")


@dataclass(frozen=True)
class StudyDocument:
    """A study as a YAML document of its own (see the module docstring).

    Attributes:
        scenario: the scenario every trial runs (each arm sets its mode and shared
            controller): a scenario YAML file (a relative path is read from the document's
            folder), the name of a shipped scenario, the scenario itself (a mapping in the
            YAML: given inline) or empty: :func:`default_study_scenario`.
        study: the study's settings.
    """

    scenario: Scenario | str = ""
    study: StudySettings = field(default_factory=StudySettings)

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, (Scenario, str)):
            raise ValueError(
                f"StudyDocument.scenario must be a Scenario or a file name, got "
                f"{type(self.scenario).__name__}"
            )
        if not isinstance(self.study, StudySettings):
            raise ValueError(
                f"StudyDocument.study must be a StudySettings, got {type(self.study).__name__}"
            )

    def scenario_file(self, folder: Path | None = None) -> ScenarioFile:
        """The scenario the document names, read (``folder``: the document's folder, for a
        relative file name; see :func:`~sc_drake.sim.scenario.scenario_named`).

        Raises:
            ValueError: a scenario that does not load.
        """
        return scenario_named(self.scenario, folder, default_study_scenario())


def load_study(filename: str | Path | None = None, data: str | None = None) -> StudyDocument:
    """A :class:`StudyDocument` from a YAML file or text
    (:func:`~sc_drake.sim.scenario.load_document`).

    Raises:
        ValueError: as :func:`~sc_drake.sim.scenario.load_document`.
    """
    return load_document(StudyDocument, filename, data)


def dump_study(document: StudyDocument) -> str:
    """``document`` as YAML, every value written (:func:`load_study` reads it back)."""
    return dump_document(document)


def save_study(document: StudyDocument, path: str | Path) -> Path:
    """Write :func:`dump_study` to ``path`` (its folder is created); returns the path."""
    return save_document(document, path, "study")


def legacy_settings(read: ScenarioFile) -> StudySettings | None:
    """The study settings an older-format scenario file carried as its ``study`` section
    (None: the file has none).

    Raises:
        ValueError: a section that is not study settings, naming the file.
    """
    text = read.legacy.get("study")
    if text is None:
        return None
    return load_config_yaml(StudySettings, text, f"{read.source} (its study section)")
