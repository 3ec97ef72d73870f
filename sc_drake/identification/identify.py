"""Subgoal identification from one demonstration: the estimator (pure numpy + scikit-learn).

``SubgoalIdentifier(params).fit(log) -> SubgoalModel`` runs, on a :class:`DemoLog`:

1. eq. 9 on commands and states (range from the demonstration, or given);
2. ``method="mcv"``: the MCV ``M(t)`` over windows of n samples (eqs. 1–7, Algorithm 1), each
   window's value attached to samples as ``window_align`` says, and the subgoal distribution
   of eq. 8, ``{x(t) | M(t) > gamma max M}``;
   ``method="threshold"``: the primitive-based baseline (§II-A, Fig. 11), the states where the
   tuple of thresholded commands changes;
   ``method="changepoint"``: the PELT change points of the normalized commands
   (:mod:`sc_drake.identification.changepoint`, ``ruptures``), the states at them;
3. ``subgoal_rule="recurrent"`` (the default): the switching events of the distribution (the
   MCV's local maxima, or each primitive change or change point), one pose per event, the BNPC
   of those poses, and only the clusters that recur kept
   (:mod:`sc_drake.identification.recurrence`); ``subgoal_rule="paper"``: the BNPC of every
   normalized state of the distribution, each cluster a subgoal, as the paper describes (DP
   Gaussian mixture, pruned; the truncation bound is raised until it no longer limits K);
4. temporal ordering of the clusters (order of first visit, rotated to start at the subgoal
   nearest the initial state) and the smoothed transition matrix;
5. a :class:`SubgoalModel` with the subgoals back in state units: the cluster means under the
   ``"paper"`` rule, the per-joint medians of the kept events' poses under the ``"recurrent"``
   rule (``RecurrenceParams.location``).

Diagnostics of the last fit are kept in attributes ending in ``_`` (scikit-learn style).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from sc_drake.identification.bnpc import ClusteringParams, ClusterResult, cluster_states
from sc_drake.identification.changepoint import ChangePointParams
from sc_drake.identification.logio import DemoLog
from sc_drake.identification.mcv import ALIGNMENTS, motion_command_variance, select_distribution
from sc_drake.identification.model import SubgoalModel
from sc_drake.identification.normalize import (
    channel_range,
    check_range,
    denormalize,
    half_span,
    normalize,
)
from sc_drake.identification.ordering import (
    temporal_order,
    transition_counts,
    transition_matrix,
    visit_sequence,
)
from sc_drake.identification.recurrence import (
    RecurrenceParams,
    RecurrentSubgoals,
    mcv_events,
    recurrent_subgoals,
)
from sc_drake.identification.threshold import ThresholdParams, threshold_distribution
from sc_drake.machine.checks import (
    require_choice,
    require_count,
    require_fraction,
    require_positive,
)

#: Default MCV ratio gamma of eq. 8, chosen from the gamma x n sweep of
#: ``benchmarks/identification.py`` (10 seeds of synthetic 3-cycle, 7-subgoal excavator
#: demonstrations at 50 Hz, tolerance 0.3 in eq. 9 units). The stable band, where all 70
#: subgoals are found with at most 4 redundant ones, is gamma in [0.1, 0.25] for windows of
#: 10–25 samples (0.2–0.5 s) and [0.1, 0.2] at 30 (0.6 s; 0.25 misses one). Below 0.1 the
#: command noise floods eq. 8 with redundant clusters (16 at gamma 0.05, n 10; 40+ at 0.02);
#: from 0.3 the gentlest command changes (slow single-joint departures) fall under the level
#: and subgoals are missed; windows of 0.8 s blur neighbouring events (12+ redundant). 0.2 at
#: 0.5 s sits inside the band, one step from each edge, where redundant subgoals are fewest
#: (2 over the 10 seeds). That sweep was measured with the ``start`` window alignment.
DEFAULT_GAMMA = 0.2
#: Default MCV window, s (25 samples at 50 Hz): the longest window of the stable band of the
#: sweep above, where gamma 0.2 finds every subgoal with the fewest redundant ones.
DEFAULT_WINDOW_S = 0.5
#: Default attachment of the MCV window values to samples (Algorithm 1 step 4), per subgoal
#: rule. ``"paper"``: ``cover``, chosen by ``benchmarks/window_alignment.py`` (10 seeds x 3
#: demonstration styles; the rule and table are in ``docs/parameters_identification.md``):
#: ``cover`` places the most subgoals within 0.1 rad of the true poses (199 of 210, against 169
#: for ``center`` and 136 for ``start``), at the price of more redundant subgoals (198 against
#: 161 and 154). ``"recurrent"``: ``start``, chosen with ``min_recurrence`` by the tuning
#: section of ``benchmarks/identification_quality.py`` (tuning seeds 100-102 of 7 styles x 3,
#: 6, 10 cycles; found within 0.10 rad minus redundant: 437 for ``start``, 431 for ``center``
#: and ``cover``), when the recurrence reference was the most visited cluster; kept when it
#: became the median (the event level and ``min_recurrence`` were chosen again then).
DEFAULT_WINDOW_ALIGNS = {"recurrent": "start", "paper": "cover"}
METHODS = ("mcv", "threshold", "changepoint")
#: How subgoals are formed from the distribution: ``"recurrent"`` (switching events that recur,
#: :mod:`~sc_drake.identification.recurrence`) or ``"paper"`` (every distribution state
#: clustered, each cluster a subgoal).
SUBGOAL_RULES = ("recurrent", "paper")
#: Default subgoal rule, chosen by ``benchmarks/identification_quality.py`` on tuning seeds
#: (docs/parameters_identification.md): with ``"paper"`` K follows the truncation bound on
#: long or noisy demonstrations.
DEFAULT_SUBGOAL_RULE = "recurrent"
#: The default rule's default alignment.
DEFAULT_WINDOW_ALIGN = DEFAULT_WINDOW_ALIGNS[DEFAULT_SUBGOAL_RULE]


@dataclass(frozen=True)
class IdentificationParams:
    """Parameters of the identification.

    Attributes:
        method: ``"mcv"`` (the paper's method), ``"threshold"`` (the primitive baseline) or
            ``"changepoint"`` (the PELT baseline).
        window: MCV window n in samples (>= 2); None to use ``window_s``.
        window_s: MCV window in seconds, converted with the log's median time step:
            ``n = max(2, round(window_s / median(diff(t))))`` (irregular sampling allowed).
        window_align: attachment of each window's MCV to samples, one of
            :data:`~sc_drake.identification.mcv.ALIGNMENTS` (``"start"``: eq. 2's window
            starting at the sample; ``"center"``: centred on it; ``"cover"``: the largest value
            of the windows that contain it); None (the default) for the subgoal rule's own,
            :data:`DEFAULT_WINDOW_ALIGNS` (``start`` for ``recurrent``, ``cover`` for
            ``paper``).
        gamma: MCV ratio of eq. 8, in [0, 1]; default :data:`DEFAULT_GAMMA` (0.2, chosen from
            the stability sweep, see its note).
        weights: MCV weights w (eq. 7), m values > 0; None for ones.
        command_range: given (2, m) eq. 9 range of the commands (e.g. the device's full
            scale); None to take the demonstration's min/max.
        state_range: given (2, m) eq. 9 range of the states; None for the demonstration's.
        threshold: parameters of the threshold baseline.
        changepoint: parameters of the PELT change-point baseline.
        clustering: BNPC parameters of the ``"paper"`` rule (the distribution's states).
        subgoal_rule: one of :data:`SUBGOAL_RULES`; default :data:`DEFAULT_SUBGOAL_RULE`.
        recurrence: parameters of the ``"recurrent"`` rule (its own BNPC of event poses in
            ``recurrence.clustering``).
        transition_smoothing: Laplace smoothing a of the transition matrix, > 0.
        min_visit_points: visits with fewer distribution points are dropped from the visit
            sequence (ordering module); None for 3 with MCV under the ``"paper"`` rule (its
            distribution is dense in time) and 1 otherwise (one point per event).
    """

    method: str = "mcv"
    window: int | None = None
    window_s: float = DEFAULT_WINDOW_S
    window_align: str | None = None
    gamma: float = DEFAULT_GAMMA
    weights: tuple[float, ...] | None = None
    command_range: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    state_range: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    threshold: ThresholdParams = field(default_factory=ThresholdParams)
    changepoint: ChangePointParams = field(default_factory=ChangePointParams)
    clustering: ClusteringParams = field(default_factory=ClusteringParams)
    subgoal_rule: str = DEFAULT_SUBGOAL_RULE
    recurrence: RecurrenceParams = field(default_factory=RecurrenceParams)
    transition_smoothing: float = 1.0
    min_visit_points: int | None = None

    def __post_init__(self) -> None:
        require_choice(self, "method", METHODS)
        require_count(self, "window", minimum=2, optional=True)
        require_positive(self, "window_s")
        require_choice(self, "subgoal_rule", SUBGOAL_RULES)
        if self.window_align is None:
            object.__setattr__(self, "window_align", DEFAULT_WINDOW_ALIGNS[self.subgoal_rule])
        require_choice(self, "window_align", ALIGNMENTS)
        require_fraction(self, "gamma")  # the MCV ratio
        if self.weights is not None:
            w = tuple(float(v) for v in self.weights)
            if not w or not all(np.isfinite(w)) or min(w) <= 0:
                raise ValueError(f"weights must be finite values > 0, got {self.weights}")
            object.__setattr__(self, "weights", w)
        for name in ("command_range", "state_range"):
            r = getattr(self, name)
            if r is not None:
                arr = np.asarray(r, dtype=float)
                if arr.ndim != 2 or arr.shape[0] != 2:
                    raise ValueError(f"{name} must be (2, m) (min row, max row), got {arr.shape}")
                check_range(arr, arr.shape[1], name)
                object.__setattr__(self, name, tuple(tuple(row) for row in arr.tolist()))
        require_positive(self, "transition_smoothing")
        require_count(self, "min_visit_points", optional=True)


class SubgoalIdentifier:
    """Estimator: ``SubgoalIdentifier(params).fit(log)`` returns the :class:`SubgoalModel`.

    Attributes set by :meth:`fit`:
        window_: MCV window n used (samples), or None for the threshold method.
        mcv_: M(t), shape (N,) (NaN where no window's value is attached), or None.
        selection_level_: ``gamma * max M`` (eq. 8 threshold), or None.
        distribution_mask_: (N,) mask of the subgoal distribution's samples.
        labels_: subgoal index (temporal order) of each clustered point, shape (P,): the
            distribution's samples (``"paper"``), or the events (``"recurrent"``, -1 for a
            dropped event).
        neutral_: command neutral used by the threshold method (m,), or None.
        penalty_: PELT penalty used by the change-point method, or None.
        command_range_, state_range_: (2, m) eq. 9 ranges used.
        clusters_: the raw :class:`ClusterResult` (cluster ids before ordering; the bound
            search and the pruned components): of the distribution's states under the
            ``"paper"`` rule, of the event poses under ``"recurrent"``.
        events_: sample index of each switching event's pose, (E,), or None (``"paper"``).
        event_labels_: subgoal index (temporal order) of each event, (E,), -1 for the events
            of clusters that did not recur; or None.
        recurrence_: the :class:`RecurrentSubgoals` of the fit, or None.
        model_: the returned model.
    """

    def __init__(self, params: IdentificationParams | None = None) -> None:
        self.params = params if params is not None else IdentificationParams()

    def fit(self, log: DemoLog) -> SubgoalModel:
        """Identify the subgoals of one demonstration.

        Args:
            log: the demonstration (validated :class:`DemoLog`).

        Returns:
            The :class:`SubgoalModel`.

        Raises:
            LogFormatError: if the log has fewer samples than the window.
            ValueError: on parameters that do not fit the log (weights or ranges of the wrong
                length), or an empty subgoal distribution.
        """
        p = self.params
        m = log.m
        cr = self._range(p.command_range, log.commands, m, "command_range", log.command_names)
        sr = self._range(p.state_range, log.states, m, "state_range", log.state_names)
        zc = normalize(log.commands, cr)
        zs = normalize(log.states, sr)
        mask = self._distribution(log, zc, cr)
        idx, labels, means, cov, support, weights, clusters = self._subgoals(log, zs, mask)
        # MCV's distribution is dense in time under the paper's rule; one point per event else
        dense = p.method == "mcv" and p.subgoal_rule == "paper"
        min_visit = p.min_visit_points if p.min_visit_points is not None else (3 if dense else 1)
        k = means.shape[0]
        visits, _ = visit_sequence(labels, idx, min_visit)
        nearest_start = int(np.argmin(np.linalg.norm(means - zs[0], axis=1)))
        order = temporal_order(visits, labels, idx, k, first=nearest_start)
        rank = np.empty(k, dtype=np.int64)
        rank[order] = np.arange(k)
        scale = half_span(sr)
        subgoals = denormalize(means[order], sr)
        cov = cov[order] * scale[None, :, None] * scale[None, None, :]
        cov = 0.5 * (cov + np.swapaxes(cov, 1, 2))
        ordered_visits = rank[visits]
        counts = transition_counts(ordered_visits, k)
        if self.recurrence_ is not None:
            remap = np.full(self.recurrence_.visits.size, -1, dtype=np.int64)
            remap[self.recurrence_.kept] = rank
            ev = self.recurrence_.event_labels
            self.event_labels_ = np.where(ev >= 0, remap[np.maximum(ev, 0)], -1)
        model = SubgoalModel(
            subgoals=subgoals,
            covariances=cov,
            transition=transition_matrix(counts, p.transition_smoothing),
            support=support[order],
            weights=weights[order] / weights[order].sum(),
            visit_sequence=tuple(int(v) for v in ordered_visits),
            state_names=log.state_names,
            command_names=log.command_names,
            state_range=sr,
            command_range=cr,
            params=self._params_record(log, mask, min_visit, clusters, sr),
        )
        self.distribution_mask_ = mask
        self.labels_ = rank[labels] if self.event_labels_ is None else self.event_labels_
        self.command_range_ = cr
        self.state_range_ = sr
        self.clusters_: ClusterResult = clusters
        self.model_ = model
        return model

    def _distribution(self, log: DemoLog, zc: np.ndarray, cr: np.ndarray) -> np.ndarray:
        """Step 2: the subgoal distribution's mask (N,) of the method; sets the method's
        diagnostics (``window_``, ``mcv_``, ``selection_level_``, ``neutral_``, ``penalty_``)."""
        p = self.params
        m = log.m
        self.window_ = None
        self.mcv_ = None
        self.selection_level_ = None
        self.neutral_ = None
        self.penalty_ = None
        if p.method == "mcv":
            n = int(p.window) if p.window is not None else log.window_samples(p.window_s)
            log.require_samples(n)
            if p.weights is not None and len(p.weights) != m:
                raise ValueError(f"weights has {len(p.weights)} values, the log has m = {m}")
            mcv = motion_command_variance(zc, n, p.weights, p.window_align)
            self.window_ = n
            self.mcv_ = mcv
            self.selection_level_ = p.gamma * float(np.nanmax(mcv))
            return select_distribution(mcv, p.gamma)
        if p.method == "threshold":
            mask, self.neutral_ = threshold_distribution(log.commands, p.threshold, cr)
            return mask
        from sc_drake.identification.changepoint import changepoint_distribution

        mask, self.penalty_ = changepoint_distribution(zc, p.changepoint)
        return mask

    def _subgoals(self, log: DemoLog, zs: np.ndarray, mask: np.ndarray) -> tuple:
        """Step 3, by the subgoal rule: the clustered points' sample indices (P,) and labels
        (P,), the subgoals (K, m), covariances (K, m, m), support (K,) and weights (K,), all
        in eq.-9 units and cluster order, and the :class:`ClusterResult`; sets ``events_``
        and ``recurrence_`` (None under the paper's rule)."""
        p = self.params
        self.events_ = None
        self.event_labels_ = None
        self.recurrence_ = None
        if p.subgoal_rule == "paper":
            idx = np.flatnonzero(mask)
            c = cluster_states(zs[idx], p.clustering)
            return idx, c.labels, c.means, c.covariances, c.support, c.weights, c
        n = log.window_samples(p.window_s) if self.window_ is None else self.window_
        if p.method == "mcv":
            level = p.recurrence.event_level * self.selection_level_
            events = mcv_events(self.mcv_, level, n, p.recurrence)
        else:
            events = np.flatnonzero(mask)
        rec = recurrent_subgoals(zs, events, n, p.recurrence)
        self.recurrence_ = rec
        self.events_ = rec.event_index
        return (*self._kept(rec), rec.clusters)

    @staticmethod
    def _kept(rec: RecurrentSubgoals) -> tuple[np.ndarray, ...]:
        """The kept events and clusters of the recurrent rule, relabelled 0..K-1: sample
        indices (E',), labels (E',), locations (K, m), covariances (K, m, m), support (K,),
        weights (K,)."""
        keep = rec.event_labels >= 0
        remap = np.full(rec.visits.size, -1, dtype=np.int64)
        remap[rec.kept] = np.arange(rec.kept.size)
        labels = remap[rec.event_labels[keep]]
        support = np.bincount(labels, minlength=rec.kept.size).astype(np.int64)
        return (
            rec.event_index[keep],
            labels,
            rec.locations,
            rec.clusters.covariances[rec.kept],
            support,
            rec.clusters.weights[rec.kept],
        )

    @staticmethod
    def _range(
        given: tuple[tuple[float, ...], tuple[float, ...]] | None,
        data: np.ndarray,
        m: int,
        name: str,
        names: tuple[str, ...],
    ) -> NDArray[np.float64]:
        if given is None:
            return channel_range(data, name.split("_")[0], names)
        r = np.asarray(given, dtype=float)
        if r.shape != (2, m):
            raise ValueError(f"{name} must have shape (2, {m}) for this log, got {r.shape}")
        return check_range(r, m, name, names)

    def _params_record(
        self,
        log: DemoLog,
        mask: np.ndarray,
        min_visit: int,
        clusters: ClusterResult,
        state_range: NDArray[np.float64],
    ) -> dict:
        p = self.params
        rec = asdict(p)
        report = clusters.report()
        report["pruned"] = [
            {
                "mean": denormalize(c.mean, state_range).tolist(),
                "weight": c.weight,
                "support": c.support,
                "reason": c.reason,
            }
            for c in clusters.pruned
        ]
        rec["clustering_result"] = report
        if self.recurrence_ is not None:
            rec["recurrence_result"] = self.recurrence_.report()
            rec.pop("clustering")
        else:
            rec.pop("recurrence")
        rec["window"] = self.window_
        rec["min_visit_points"] = min_visit
        rec["sample_period"] = log.sample_period
        rec["n_samples"] = log.n_samples
        rec["n_distribution_points"] = int(np.count_nonzero(mask))
        if self.selection_level_ is not None:
            rec["selection_level"] = self.selection_level_
        if self.neutral_ is not None:
            rec["neutral"] = [float(v) for v in self.neutral_]
        if self.penalty_ is not None:
            rec["changepoint_penalty"] = self.penalty_
        if p.method != "threshold":
            rec.pop("threshold")
        if p.method != "changepoint":
            rec.pop("changepoint")
        if p.method != "mcv":
            for key in ("window", "window_s", "window_align", "gamma", "weights"):
                rec.pop(key)
        return rec


def departures(params: IdentificationParams) -> dict[str, bool]:
    """Which departures from the paper's identification (eqs. 1-9, Algorithm 1 and the BNPC of
    eq. 8's states) are switched on in ``params``; each can be switched off.

    Keys: ``recurrent_subgoals`` (subgoals are switching events that recur over the cycles,
    :mod:`~sc_drake.identification.recurrence`, not every state of eq. 8's distribution
    clustered; off: ``subgoal_rule="paper"``), ``window_alignment`` (each window's MCV is not
    given to the window's first sample, as Algorithm 1 does; off: ``window_align="start"``),
    ``given_command_range`` and ``given_state_range`` (eq. 9 normalizes with a given range,
    not the demonstration's min/max; off: ``None``), ``baseline_method`` (the distribution
    comes from a baseline, not from MCV; off: ``method="mcv"``), ``recovered_visits`` (under
    the recurrent rule, a stay at a cluster's location with no event counts as a visit,
    :attr:`~sc_drake.identification.recurrence.RecurrenceParams.recover_radius`; off: None).
    The window, gamma and the weights are the paper's own parameters, not departures.
    """
    recurrent = params.subgoal_rule != "paper"
    return {
        "recurrent_subgoals": recurrent,
        "recovered_visits": recurrent and params.recurrence.recover_radius is not None,
        "window_alignment": params.window_align != "start",
        "given_command_range": params.command_range is not None,
        "given_state_range": params.state_range is not None,
        "baseline_method": params.method != "mcv",
    }
