"""Subgoal identification from demonstrations (pure numpy / scikit-learn, no Drake).

Pipeline (paper §III, §VI-A): eq. 9 normalization → motion command variance (eqs. 1–7,
Algorithm 1, window values attached ``start``/``center``/``cover``) → subgoal distribution
(eq. 8) → subgoals: by default the distribution's switching events, one pose each, clustered
by a Bayesian nonparametric mixture and kept only where they recur over the cycles
(``subgoal_rule="recurrent"``); or, as the paper describes, every distribution state clustered
and each cluster a subgoal (``subgoal_rule="paper"``) (DP Gaussian mixture, truncation bound
raised until it does not limit K) → temporal order and transition matrix →
:class:`SubgoalModel` (JSON).
Baselines: thresholded primitives, and PELT change points (``ruptures``).

Typical use::

    from sc_drake.identification import IdentificationParams, SubgoalIdentifier, read_log

    log = read_log("demo.csv", "time", ["u1", "u2"], ["x1", "x2"])
    model = SubgoalIdentifier(IdentificationParams(gamma=0.2)).fit(log)
    model.save("subgoals.json")
"""

from sc_drake.identification.bnpc import (
    ClusteringParams,
    ClusterResult,
    PrunedComponent,
    cluster_states,
)
from sc_drake.identification.changepoint import ChangePointParams
from sc_drake.identification.identify import (
    DEFAULT_GAMMA,
    DEFAULT_SUBGOAL_RULE,
    DEFAULT_WINDOW_ALIGN,
    DEFAULT_WINDOW_ALIGNS,
    DEFAULT_WINDOW_S,
    SUBGOAL_RULES,
    IdentificationParams,
    SubgoalIdentifier,
)
from sc_drake.identification.logio import (
    DemoLog,
    LogFormatError,
    TruncatedRowWarning,
    read_log,
    save_log,
    write_log,
)
from sc_drake.identification.mcv import (
    ALIGNMENTS,
    attach_window_values,
    mcv_algorithm1,
    motion_command_variance,
    select_distribution,
    window_covariances,
    window_variances,
)
from sc_drake.identification.model import SubgoalModel
from sc_drake.identification.normalize import channel_range, denormalize, normalize
from sc_drake.identification.ordering import (
    temporal_order,
    transition_counts,
    transition_matrix,
    visit_sequence,
)
from sc_drake.identification.recurrence import RecurrenceParams, RecurrentSubgoals
from sc_drake.identification.synthetic import (
    PoseScore,
    SubgoalScore,
    SyntheticDemo,
    SyntheticDemoParams,
    generate_demo,
    score_poses,
    score_subgoals,
)
from sc_drake.identification.threshold import (
    ThresholdParams,
    estimate_neutral,
    primitive_changes,
    primitives,
    threshold_distribution,
)

__all__ = [
    "ALIGNMENTS",
    "DEFAULT_GAMMA",
    "DEFAULT_SUBGOAL_RULE",
    "DEFAULT_WINDOW_ALIGN",
    "DEFAULT_WINDOW_ALIGNS",
    "DEFAULT_WINDOW_S",
    "ChangePointParams",
    "ClusterResult",
    "ClusteringParams",
    "DemoLog",
    "IdentificationParams",
    "LogFormatError",
    "PoseScore",
    "PrunedComponent",
    "RecurrenceParams",
    "RecurrentSubgoals",
    "SUBGOAL_RULES",
    "SubgoalIdentifier",
    "SubgoalModel",
    "SubgoalScore",
    "SyntheticDemo",
    "SyntheticDemoParams",
    "ThresholdParams",
    "TruncatedRowWarning",
    "attach_window_values",
    "channel_range",
    "cluster_states",
    "denormalize",
    "estimate_neutral",
    "generate_demo",
    "mcv_algorithm1",
    "motion_command_variance",
    "normalize",
    "primitive_changes",
    "primitives",
    "read_log",
    "save_log",
    "score_poses",
    "score_subgoals",
    "select_distribution",
    "temporal_order",
    "threshold_distribution",
    "transition_counts",
    "transition_matrix",
    "visit_sequence",
    "window_covariances",
    "window_variances",
    "write_log",
]
