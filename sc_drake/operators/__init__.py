"""sc_drake.operators: simulated joystick operators (pure python/numpy, no Drake import).

- :mod:`~sc_drake.operators.params`: skill parameters, the skilled preset and the novice
  population (every value documented with its source).
- :mod:`~sc_drake.operators.plan`: the task plan of one trenching + truck-loading cycle, with
  goals derived from what the operator sees (terrain-following dig goals, dump over the truck).
- :mod:`~sc_drake.operators.human`: the human-like command generator, the operator's phase and
  patience state machine (delays, crossover feedback, patience, reliance on automation).
- :mod:`~sc_drake.operators.motor`: its motor model (reaction time, minimum-jerk profile, lever
  shaping, signal-dependent noise, neuromuscular lag).
- :mod:`~sc_drake.operators.belief`: its belief about the machine (what its levers explain).
- :mod:`~sc_drake.operators.records`: the records of its phases and cycles.
- :mod:`~sc_drake.operators.ik`: planar inverse kinematics of the arm.

The Drake wrapper is :class:`sc_drake.systems.operator_system.OperatorModel`.
"""

from sc_drake.operators.belief import MachineBelief
from sc_drake.operators.human import DONE_PHASE, HumanOperator, OperatorState
from sc_drake.operators.params import (
    NOVICE_POPULATION,
    SKILLED,
    NovicePopulation,
    SkillParams,
    novice,
)
from sc_drake.operators.plan import (
    PHASES,
    FlatTerrain,
    JointLimits,
    PhaseTarget,
    TaskParams,
    TerrainView,
)
from sc_drake.operators.records import TARGET_COLUMNS, CycleRecord, PhaseRecord, target_rows
from sc_drake.operators.specs import operator_from_spec

__all__ = [
    "DONE_PHASE",
    "NOVICE_POPULATION",
    "PHASES",
    "SKILLED",
    "TARGET_COLUMNS",
    "CycleRecord",
    "FlatTerrain",
    "HumanOperator",
    "JointLimits",
    "MachineBelief",
    "NovicePopulation",
    "OperatorState",
    "PhaseRecord",
    "PhaseTarget",
    "SkillParams",
    "TaskParams",
    "TerrainView",
    "novice",
    "operator_from_spec",
    "target_rows",
]
