"""sc_drake.control: the shared controller's pure algorithms (no Drake import).

- :mod:`~sc_drake.control.subgoals`: :class:`SubgoalSet`, the validated, immutable subgoal set.
- :mod:`~sc_drake.control.intent`: intent prediction (our construction; the paper defers it to
  its reference [5]) behind the :class:`IntentModel` protocol.
- :mod:`~sc_drake.control.dsc`: DSC (eq. 11), OEM (eqs. 12–13), blending (eq. 10), p*.
- :mod:`~sc_drake.control.hstf`: HSTF (eqs. 14–15) and the AEHR Ω ∩ Δ (eq. 17).
- :mod:`~sc_drake.control.adjust`: Algorithm 2 with SWAI (eq. 16) and the update (eq. 18).
- :mod:`~sc_drake.control.params`: the parameter dataclasses.
"""

from sc_drake.control.adjust import AdjusterState, SubgoalAdjusterCore
from sc_drake.control.dsc import (
    BlendState,
    DscBlenderCore,
    blend,
    blend_weight,
    closed_loop_direction,
    dsc,
    gain,
    oem,
)
from sc_drake.control.hstf import aehr_box, hstf, in_box, normalized_distance
from sc_drake.control.intent import (
    IntendedSubgoalOracle,
    IntentModel,
    IntentState,
    IntentStateLike,
    TransitionDirectionPredictor,
    intended_subgoal,
)
from sc_drake.control.params import (
    DEFAULT_V_MAX,
    AdjustParams,
    BlendParams,
    HstfParams,
    IntentParams,
    JointSpace,
    check_compatible,
)
from sc_drake.control.subgoals import SubgoalSet

__all__ = [
    "DEFAULT_V_MAX",
    "AdjustParams",
    "AdjusterState",
    "BlendParams",
    "BlendState",
    "DscBlenderCore",
    "HstfParams",
    "IntentModel",
    "IntentParams",
    "IntentState",
    "IntentStateLike",
    "IntendedSubgoalOracle",
    "JointSpace",
    "SubgoalAdjusterCore",
    "SubgoalSet",
    "TransitionDirectionPredictor",
    "aehr_box",
    "blend",
    "blend_weight",
    "check_compatible",
    "closed_loop_direction",
    "dsc",
    "gain",
    "hstf",
    "in_box",
    "intended_subgoal",
    "normalized_distance",
    "oem",
]
