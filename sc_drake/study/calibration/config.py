"""What a calibration depends on: :class:`CalibrationConfig`, the calibration's seeds, and
the calibration as a YAML document of its own that names its scenario
(:class:`CalibrationDocument`).

**Seeds**: calibration novices come from their own master seed; their seeds are checked to
be disjoint from the evaluation study's (drawn as the study draws them,
:func:`~sc_drake.study.protocol.operator_seeds`) and both sets are recorded. Each arm runs as in
the study: the study's scenario of the arm (:func:`~sc_drake.study.protocol.arm_scenario`), the
arm's seed (:func:`~sc_drake.study.protocol.arm_seed`) and the study's skilled demonstration
(:func:`~sc_drake.study.protocol.demonstrate`).

**The document.** A :class:`CalibrationDocument` is the scenario the trials run (a scenario
file, a shipped scenario's name, the scenario given inline, or the default scenario) and the
:class:`CalibrationConfig`; it is loaded and written with pydrake's typed YAML loader and
dumper, as a scenario is (:func:`load_calibration`, :func:`save_calibration`). A calibration's
output folder holds the two files it runs with, ``scenario.yaml`` and a ``calibration.yaml``
that names it::

    # sc_drake calibration
    scenario: scenario.yaml
    calibration:
      trials: 30
      novices: 10
      cycles: 9
      preset: paper
"""

# No `from __future__ import annotations`: the typed loader needs real type objects.

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE, SUBGOAL_RULES
from sc_drake.machine.checks import require_choice, require_count
from sc_drake.sim.scenario import (
    Scenario,
    ScenarioFile,
    SharedControlConfig,
    dump_document,
    load_document,
    save_document,
    scenario_named,
)
from sc_drake.study.protocol import arm_cycles, operator_seeds
from sc_drake.study.settings import StudySettings

#: The optimizers :class:`CalibrationConfig` offers (see its ``optimizer``).
OPTIMIZERS = ("tpe", "tpe_median", "cmaes")


def calibration_seeds(n: int, seed: int) -> list[tuple[int, int, int]]:
    """(population seed, behaviour seed, demo seed) per calibration novice (``n`` rows)."""
    rng = np.random.default_rng([seed, 0xCA1])
    draws = rng.integers(0, 2**31 - 1, size=(n, 3))
    return [tuple(int(v) for v in row) for row in draws]


@dataclass(frozen=True)
class CalibrationConfig:
    """Everything a calibration depends on (stored beside its results).

    Attributes:
        trials: Optuna trials to run in all (a resumed run continues up to this number).
        novices: calibration novices per trial (the same novices in every trial).
        cycles: assisted cycles (by default the study's ``assisted_cycles``, 9: the paper's
            BSC stage; fewer for a quick check).
        manual_cycles: manual cycles (by default the study's, 3).
        demo_cycles: cycles of each skilled demonstration (by default the study's, 3).
        seed: the calibration novices' master seed.
        sampler_seed: the Optuna TPE sampler's seed.
        evaluation_seed, evaluation_novices: the evaluation study's master seed (by default
            the study's, :class:`~sc_drake.study.settings.StudySettings`) and size, whose
            novices must not be among the calibration's.
        preset: the shared-control preset of the BSC arm (it replaces the shared controller
            of the scenario the trials run, :meth:`scenario`).
        optimizer: how trials are chosen and stopped, one of :data:`OPTIMIZERS`: ``tpe``
            (Optuna's TPE sampler, every trial runs all its novices), ``tpe_median`` (TPE with
            Optuna's median pruner: a trial whose partial loss after a batch of novices is
            worse than the median of earlier trials at that batch is stopped) or ``cmaes``
            (Optuna's CMA-ES sampler, with the same random start as TPE).
        subgoal_rule: how the demonstrations' subgoals are formed (``recurrent`` or
            ``paper``, :class:`~sc_drake.study.settings.StudySettings`).
        novice_batch: novices per batch: after each batch (in novice order, the same novices
            in every trial), the trial's partial loss on the novices so far is reported.
    """

    trials: int = 30
    novices: int = 10
    cycles: int = StudySettings.assisted_cycles
    manual_cycles: int = StudySettings.manual_cycles
    demo_cycles: int = StudySettings.demo_cycles
    seed: int = 31337
    sampler_seed: int = 0
    evaluation_seed: int = StudySettings.seed
    evaluation_novices: int = 20
    preset: str = "paper"
    optimizer: str = "tpe"
    novice_batch: int = 5
    subgoal_rule: str = DEFAULT_SUBGOAL_RULE

    def __post_init__(self) -> None:
        require_count(self, "trials", "novices", "cycles", "manual_cycles", "demo_cycles")
        require_count(self, "evaluation_novices", "novice_batch")
        require_choice(self, "optimizer", OPTIMIZERS)
        require_choice(self, "subgoal_rule", SUBGOAL_RULES)

    @classmethod
    def of_cycles(cls, cycles: int, **fields) -> "CalibrationConfig":
        """A configuration with ``cycles`` assisted cycles and, as ``sc-drake calibrate``
        sets them, the study's manual and demonstration cycles (3 each), at most ``cycles``."""
        return cls(
            cycles=cycles,
            manual_cycles=min(StudySettings.manual_cycles, cycles),
            demo_cycles=min(StudySettings.demo_cycles, cycles),
            **fields,
        )

    def batches(self) -> list[range]:
        """The novice batches, in order (the last may be shorter)."""
        n, b = self.novices, self.novice_batch
        return [range(i, min(i + b, n)) for i in range(0, n, b)]

    def seeds(self) -> list[tuple[int, int, int]]:
        """(population, behaviour, demo) seed per calibration novice (:func:`calibration_seeds`)."""
        return calibration_seeds(self.novices, self.seed)

    def evaluation_seeds(self) -> list[tuple[int, int, int]]:
        """The evaluation study's operator seeds (drawn as the study draws them)."""
        return operator_seeds(self.evaluation_seed, self.evaluation_novices)

    def scenario(self, base: Scenario | None = None) -> Scenario:
        """The scenario the calibration's trials run (each arm's as the study sets it, see
        :func:`~sc_drake.study.protocol.arm_scenario`): ``base`` (default: the default
        scenario) with the preset as its shared controller."""
        base = Scenario() if base is None else base
        return dataclasses.replace(base, shared_control=SharedControlConfig(preset=self.preset))

    def cycles_of(self, arm: str) -> int:
        """Cycles an arm runs (manual: ``manual_cycles``; assisted: ``cycles``)."""
        return arm_cycles(arm, self.manual_cycles, self.cycles)


@dataclass(frozen=True)
class CalibrationDocument:
    """A calibration as a YAML document of its own (see the module docstring).

    Attributes:
        scenario: the scenario the trials run, under :attr:`CalibrationConfig.preset`
            (:meth:`CalibrationConfig.scenario`): a scenario YAML file (a relative path is
            read from the document's folder), the name of a shipped scenario, the scenario
            itself (a mapping in the YAML: given inline) or empty: the default scenario.
        calibration: the calibration's settings.
    """

    scenario: Scenario | str = ""
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, (Scenario, str)):
            raise ValueError(
                f"CalibrationDocument.scenario must be a Scenario or a file name, got "
                f"{type(self.scenario).__name__}"
            )
        if not isinstance(self.calibration, CalibrationConfig):
            raise ValueError(
                f"CalibrationDocument.calibration must be a CalibrationConfig, got "
                f"{type(self.calibration).__name__}"
            )

    def scenario_file(self, folder: Path | None = None) -> ScenarioFile:
        """The scenario the document names, read (``folder``: the document's folder, for a
        relative file name; see :func:`~sc_drake.sim.scenario.scenario_named`).

        Raises:
            ValueError: a scenario that does not load.
        """
        return scenario_named(self.scenario, folder, Scenario())


def load_calibration(
    filename: str | Path | None = None, data: str | None = None
) -> CalibrationDocument:
    """A :class:`CalibrationDocument` from a YAML file or text; the values it does not give
    keep their defaults.

    Raises:
        ValueError: as :func:`~sc_drake.sim.scenario.load_document`.
    """
    return load_document(CalibrationDocument, filename, data)


def dump_calibration(document: CalibrationDocument) -> str:
    """``document`` as YAML, every value written (:func:`load_calibration` reads it back)."""
    return dump_document(document)


def save_calibration(document: CalibrationDocument, path: str | Path) -> Path:
    """Write :func:`dump_calibration` to ``path`` (its folder is created); returns the path."""
    return save_document(document, path, "calibration")
