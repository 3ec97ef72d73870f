"""sc_drake.operators: simulated joystick operators (pure python/numpy, no Drake import).

- :mod:`~sc_drake.operators.params`: skill parameters, the skilled preset and the novice
  population (every value documented with its source).
- :mod:`~sc_drake.operators.plan`: the task plan of one trenching + truck-loading cycle, with
  goals derived from what the operator sees (terrain-following dig goals, dump over the truck).
- :mod:`~sc_drake.operators.human`: the human-like command generator (delays, neuromuscular lag,
  signal-dependent noise, crossover feedback, patience, reliance on automation).
- :mod:`~sc_drake.operators.ik`: planar inverse kinematics of the arm.

The Drake wrapper is :class:`sc_drake.systems.operator_system.OperatorModel`.
"""

from sc_drake.operators.human import (
    DONE_PHASE,
    TARGET_COLUMNS,
    CycleRecord,
    HumanOperator,
    MachineBelief,
    OperatorState,
    PhaseRecord,
    target_rows,
)
from sc_drake.operators.params import (
    NOVICE_POPULATION,
    SKILLED,
    NovicePopulation,
    SkillParams,
    novice,
    operator_from_spec,
)
from sc_drake.operators.plan import PHASES, FlatTerrain, PhaseTarget, TaskParams, TerrainView

__all__ = [
    "DONE_PHASE",
    "NOVICE_POPULATION",
    "PHASES",
    "SKILLED",
    "TARGET_COLUMNS",
    "CycleRecord",
    "FlatTerrain",
    "HumanOperator",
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
