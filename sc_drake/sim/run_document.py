"""A single run's simulated operators, as a YAML document of its own that names a scenario.

``sc-drake simulate`` runs one simulated operator in a scenario; ``sc-drake demo`` runs a
skilled demonstrator, then a novice. Who they are (:class:`OperatorConfig`: a spec, a
behaviour seed, a cycle count) is not part of the scenario, which describes the machine,
soil, monitor, controller and station only (:mod:`sc_drake.sim.scenario`): it is a
:class:`RunDocument`, the scenario the run uses (a scenario file, a shipped scenario's name,
the scenario given inline, or the command's default) and its operators. It is loaded and
written with pydrake's typed YAML loader and dumper, as a scenario is (:func:`load_run`,
:func:`dump_run`, :func:`save_run`). A run's output folder holds the two files it ran with,
``scenario.yaml`` and a ``run.yaml`` that names it, so that ``--run OUT/run.yaml`` runs the
same operators in the same scenario again::

    # sc_drake run
    scenario: scenario.yaml
    operator:
      spec: novice:1
      seed: 7
      cycles: 9
    demonstrator:
      spec: skilled_practice
      seed: 11
      cycles: 3

The demo's run document is shipped (``diagrams/runs/demo.yaml``, :func:`shipped_runs`); it
names the shipped ``demo`` scenario.

**The older format.** A scenario file written while the scenario carried the operators has
them as its ``operator`` and ``demonstrator`` sections; :func:`legacy_operators` reads them
as a run document's (``sc-drake simulate --scenario OLD/scenario.yaml`` still runs the
operator it describes, and says that the format is the older one).
"""

# No `from __future__ import annotations`: the typed loader needs real type objects.

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from sc_drake.machine.checks import require_count
from sc_drake.operators.params import SkillParams
from sc_drake.operators.specs import operator_from_spec
from sc_drake.sim.scenario import (
    Scenario,
    ScenarioFile,
    diagrams_dir,
    dump_document,
    load_config_yaml,
    load_document,
    save_document,
    scenario_named,
    shipped_file,
)


@dataclass(frozen=True)
class OperatorConfig:
    """A simulated operator, as a run document names it (a trial takes it as a
    :class:`~sc_drake.sim.runs.TrialSpec`, ``TrialSpec.from_operator``, whose docstring says
    why both exist).

    Attributes:
        spec: ``skilled`` or ``novice:SEED`` (the novice the hand-set population draws with
            SEED; see :func:`~sc_drake.operators.specs.operator_from_spec`).
        seed: the operator's behaviour seed (reaction-time draws, motor noise, choices).
        cycles: cycles to run, >= 1.
    """

    spec: str = "novice:1"
    seed: int = 0
    cycles: int = 9

    def __post_init__(self) -> None:
        self.skill()
        require_count(self, "seed", minimum=0)
        require_count(self, "cycles")

    def skill(self) -> SkillParams:
        """The operator's skill parameters."""
        return operator_from_spec(self.spec)


def default_demonstrator() -> OperatorConfig:
    """The demonstrator of a run document that names none: the practised skilled operator,
    seed 0, 3 cycles."""
    return OperatorConfig(spec="skilled_practice", seed=0, cycles=3)


#: The sections of a run document that name operators (those an older-format scenario file
#: carried, :data:`~sc_drake.sim.scenario.LEGACY_SECTIONS`).
OPERATOR_SECTIONS: tuple[str, ...] = ("operator", "demonstrator")

#: The demonstration is at most this many cycles long when :meth:`RunDocument.with_cycles`
#: shortens a run.
MAX_DEMO_CYCLES = 3


@dataclass(frozen=True)
class RunDocument:
    """A single run's simulated operators, as a YAML document of its own (see the module
    docstring).

    Attributes:
        scenario: the scenario the run uses (the command's options may change it): a scenario
            YAML file (a relative path is read from the document's folder), the name of a
            shipped scenario, the scenario itself (a mapping in the YAML: given inline) or
            empty: the command's default (``simulate``: the shipped scenario of its
            ``--mode``; ``demo``: the shipped ``demo`` scenario).
        operator: the simulated operator of ``sc-drake simulate``, and the demo's novice.
        demonstrator: the demo's skilled demonstrator (:func:`default_demonstrator`).
    """

    scenario: Scenario | str = ""
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    demonstrator: OperatorConfig = field(default_factory=default_demonstrator)

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, (Scenario, str)):
            raise ValueError(
                f"RunDocument.scenario must be a Scenario or a file name, got "
                f"{type(self.scenario).__name__}"
            )
        for name in OPERATOR_SECTIONS:
            if not isinstance(getattr(self, name), OperatorConfig):
                raise ValueError(
                    f"RunDocument.{name} must be an OperatorConfig, got "
                    f"{type(getattr(self, name)).__name__}"
                )

    def scenario_file(
        self, folder: Path | None = None, default: Scenario | None = None
    ) -> ScenarioFile:
        """The scenario the document names, read (``folder``: the document's folder, for a
        relative file name; ``default``: the scenario of an empty name, ``Scenario()`` if
        None; see :func:`~sc_drake.sim.scenario.scenario_named`).

        Raises:
            ValueError: a scenario that does not load.
        """
        return scenario_named(self.scenario, folder, Scenario() if default is None else default)

    def with_cycles(self, cycles: int) -> "RunDocument":
        """The document with ``cycles`` cycles for the operator and ``min(3, cycles)`` for the
        demonstrator (a short run, for smoke tests).

        Raises:
            ValueError: ``cycles`` < 1.
        """
        return dataclasses.replace(
            self,
            operator=dataclasses.replace(self.operator, cycles=cycles),
            demonstrator=dataclasses.replace(
                self.demonstrator, cycles=min(MAX_DEMO_CYCLES, cycles)
            ),
        )


def runs_dir() -> Path:
    """Folder of the shipped run documents (``diagrams/runs``)."""
    return diagrams_dir() / "runs"


def shipped_runs() -> tuple[str, ...]:
    """Names of the shipped run documents (``diagrams/runs/<name>.yaml``)."""
    return tuple(sorted(p.stem for p in runs_dir().glob("*.yaml")))


def run_path(filename: str | Path) -> Path:
    """The file of ``filename``: the file itself, or the shipped run document of that name.

    Raises:
        ValueError: neither a file nor a shipped run document's name.
    """
    return shipped_file(filename, runs_dir(), "run document", "shipped run documents")


def load_run(filename: str | Path | None = None, data: str | None = None) -> RunDocument:
    """A :class:`RunDocument` from a YAML file (or the name of a shipped one,
    :func:`shipped_runs`) or text; the values it does not give keep their defaults.

    Raises:
        ValueError: as :func:`~sc_drake.sim.scenario.load_document`, and a name that is
            neither a file nor a shipped run document.
    """
    if filename is not None and data is None:
        filename = run_path(filename)
    return load_document(RunDocument, filename, data)


def dump_run(document: RunDocument) -> str:
    """``document`` as YAML, every value written (:func:`load_run` reads it back)."""
    return dump_document(document)


def save_run(document: RunDocument, path: str | Path) -> Path:
    """Write :func:`dump_run` to ``path`` (its folder is created); returns the path."""
    return save_document(document, path, "run")


def legacy_operators(read: ScenarioFile, document: RunDocument | None = None) -> RunDocument:
    """``document`` (default: ``RunDocument()``) with the operators an older-format scenario
    file carried as its ``operator`` and ``demonstrator`` sections (a section it does not carry
    is the document's; the values a section does not give, the run document's defaults, which
    are those the older scenario had).

    Raises:
        ValueError: a section that is not an operator, naming the file.
    """
    document = RunDocument() if document is None else document
    names = [name for name in OPERATOR_SECTIONS if name in read.legacy]
    if not names:
        return document
    source = f"{read.source} (its {', '.join(names)} section{'s' if len(names) > 1 else ''})"
    try:
        sections = {name: yaml.safe_load(read.legacy[name]) for name in names}
    except yaml.YAMLError as err:  # the sections parsed once already: not expected
        raise ValueError(f"{source}: {err}") from None
    sections = {name: value for name, value in sections.items() if value is not None}
    legacy = load_config_yaml(RunDocument, yaml.safe_dump(sections), source)
    return dataclasses.replace(document, **{name: getattr(legacy, name) for name in names})
