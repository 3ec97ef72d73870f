"""Subgoals as recurrent switching poses: the ``subgoal_rule="recurrent"`` stage (numpy, sklearn).

The paper clusters every state of the subgoal distribution (eq. 8) with a BNPC and takes each
cluster as a subgoal (``subgoal_rule="paper"``). A distribution of a real demonstration is a
set of path pieces: each switch contributes a window's worth of approach and departure states,
so a Gaussian mixture of those samples keeps finding structure along the paths as the data
grow, and K follows the truncation bound rather than the task. A stray switch (a hesitation, a
joint that starts late, a corrective tap) also becomes a cluster of its own once it has a few
dozen samples. This module reads the same MCV differently, keeping the paper's definition of a
subgoal as "a key point the operator reaches before initiating a different command pattern"
(§II, §VI-A) and adding the one property of a task step that a multi-cycle demonstration
shows: **a subgoal recurs**, the operator returns to it and switches at it every cycle.

1. **Switching events.** Each local maximum of M(t) (the eq. 6 metric, as attached by
   ``window_align``) above the eq. 8 level ``gamma max M`` marks one switch. Maxima closer than
   ``peak_separation`` windows keep the larger, and a maximum must stand out of the surrounding
   M by ``peak_prominence`` times the eq. 8 level (:func:`scipy.signal.find_peaks`), so that
   command noise on a moving joint does not count as a switch. The threshold and change-point
   baselines give their own events: each primitive change or change point is one.
2. **The pose of an event** is where the machine is slowest near it: the sample of least
   (smoothed, eq.-9-normalized) state speed within ``rest_reach`` windows of the event and no
   farther than halfway to the neighbouring events. A switch at a subgoal happens where the
   machine arrives or leaves; the window that detects it is centred on the command change, up
   to half a window before the stop.
3. **BNPC of the event poses** (the same Dirichlet-process mixture and truncation-bound search
   as the paper's stage, :func:`~sc_drake.identification.bnpc.cluster_states`). The data are
   now a few points per subgoal and cycle, so the mixture is spherical and its covariance
   prior states the spread of one subgoal's visits (``clustering.covariance_prior``).
4. **Recurrence.** Consecutive events of one cluster are one visit. A cluster is a subgoal
   only if it is visited at least ``max(min_visits, min_recurrence * V_ref)`` times; the events
   of the other clusters are switches that did not recur and are dropped. ``V_ref`` (the
   ``reference``) stands for the number of cycles a task step shows:
   - ``"median"`` (the default): the median visits of the clusters visited at least
     ``min_visits`` times. A task step shows in nearly every cycle, so the median is about the
     number of cycles; a pose visited twice a cycle, or a step the detector misses in some
     cycles, moves it little, as both are a few clusters among the recurring ones.
   - ``"max"``: the visits of the most visited cluster (the earlier rule). One pose visited
     twice a cycle doubles it, and with it the bar for every other cluster; a step that makes
     an event in half of the cycles then falls below ``min_recurrence`` and is dropped.

   A demonstration of one cycle shows no recurrence (at most the start pose is visited again,
   at the end): when fewer than two clusters reach ``min_visits``, every cluster is kept and
   the report says that the rule could not apply (``recurrence_applied`` false).
4a. **Rest** (``min_dwell``; 0 switches it off). A task step is a pose the machine is brought
   to: it stays there, if only for a moment, before the next command pattern. A switch in
   the middle of a move (one joint of a staggered move starting or stopping while the others
   run, noise on a moving lever) happens where the machine passes through. Such switches
   recur too, as the path is about the same every cycle, and the lower ``min_recurrence``
   that keeps a step left out of some cycles would keep them. The *dwell* of an event is the
   number of consecutive samples around its pose whose state lies within ``dwell_radius``
   (eq. 9 units) of that pose, in windows; a cluster is a subgoal only if the median dwell of
   its events is at least ``min_dwell``. A rest at a pose that is not a step (a hesitation
   mid-move) passes this test; it is left to the recurrence, as its pose differs from cycle
   to cycle.
4b. **Two tiers** (``rest_recurrence``; None switches them off). With the rest test alone,
   every subgoal must rest, and a step the operator runs through without stopping (a carry
   pose passed straight into the dump) is lost with the mid-move switches. With two tiers a
   cluster visited at least ``min_recurrence`` times the reference is a subgoal by its
   recurrence alone, resting or not; a cluster visited fewer times, but at least
   ``rest_recurrence`` times the reference, is a subgoal only if it also rests (median dwell
   at least ``min_dwell``). A step left out of some cycles passes the lower bar if the
   machine stops there; a switch that recurs in some cycles without a stop is dropped.
   On by default (0.9 and 0.65 of the reference, ``min_dwell`` 1.0 window, event level 1.0,
   chosen by the tuning rule of ``docs/parameters_identification.md``); ``rest_recurrence=
   None, event_level=0.75, min_dwell=0`` is the earlier one-tier default.
4c. **Recovered visits** (``recover_radius``; None switches them off). The detector can miss a
   step's switch in a cycle (an MCV maximum under the level, or merged into a neighbour's),
   while the machine still goes to the step and rests there. Visits counted on events alone
   then make the step look as if the operator had left it out. With ``recover_radius``, each
   cluster also counts as visits the stays of the machine within ``recover_radius`` of its
   location (step 5) for at least ``recover_stay`` windows (gaps shorter than ``rest_reach``
   windows bridged) in which none of its events lies (within ``rest_reach`` windows); the
   reference and both tiers then read these visits. A switch in the middle of a move gains
   nothing, as the machine does not stay there; a step the operator really leaves out gains
   nothing, as the machine does not go there; a step that makes no event in any cycle has no
   cluster to recover for. On by default (``recover_radius`` 0.2, ``recover_stay`` 1.5 windows,
   chosen by the tuning rule of ``docs/parameters_identification.md``). The speed estimate
   ``"displacement"`` and the location ``"mode"`` were compared by the same rule and not
   chosen; they stay available, off.
5. **Location.** A subgoal is the per-joint median of its events' poses (``location``), robust
   to the event of a late joint or a tap that joined a subgoal's cluster; ``"mean"`` takes the
   cluster mean as the paper's stage does. ``"mode"``: a cluster of a few events per cycle
   can hold, beside the step, poses of other switches that are not a step (a hesitation on
   the way, a late joint) and that the mixture did not separate; the median then lies
   between them. The step is where the events of most visits agree: for each event pose,
   the number of the cluster's visits with an event within ``mode_radius`` of it; the pose
   with the most (ties: the most events within the radius, then the earliest) and the
   per-joint median of the cluster's events within ``mode_radius`` of it.

Every setting is a field of :class:`RecurrenceParams`; the choice of each value is in
``docs/parameters_identification.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks

from sc_drake.identification.bnpc import ClusteringParams, ClusterResult, cluster_states
from sc_drake.machine.checks import (
    Interval,
    OrNone,
    require_choice,
    require_count,
    require_fraction,
    require_nonnegative,
    require_positive,
    validate,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
LOCATIONS = ("median", "mean", "mode")
#: How the state speed of step 2 is estimated (:func:`state_speed`).
SPEED_ESTIMATES = ("steps", "displacement")
#: What decided each cluster (:attr:`RecurrentSubgoals.decided`): kept as it recurs often
#: enough (``recurs``), kept in the lower tier as it also rests (``rests``), kept as it recurs
#: and rests under the one-tier rest test (``recurs and rests``), kept because the rule could
#: not apply (``not applied``); dropped as it does not recur often enough (``does not recur``)
#: or recurs only as often as the rest tier asks, or the one-tier rest test, and does not rest
#: (``does not rest``).
DECISIONS = (
    "recurs",
    "rests",
    "recurs and rests",
    "not applied",
    "does not recur",
    "does not rest",
)
REFERENCES = ("median", "max")


def _event_clustering() -> ClusteringParams:
    """BNPC settings for event poses: spherical components, spread prior 0.05 (eq. 9 units)."""
    return ClusteringParams(
        covariance_type="spherical",
        covariance_prior=0.05,
        covariance_prior_weight=10.0,
        min_weight=0.0,
        min_support=1,
        reg_covar=1e-6,
        max_iter=2000,
    )


@dataclass(frozen=True)
class RecurrenceParams:
    """Parameters of the recurrent-subgoal stage (module docstring).

    Attributes:
        peak_separation: least distance between two MCV events, in windows (> 0).
        peak_prominence: least prominence of an MCV event, as a fraction of the eq. 8 level
            ``gamma max M`` (>= 0; 0 takes every local maximum above the level).
        rest_reach: how far from its event the pose of an event is looked for, in windows
            (> 0); never beyond halfway to a neighbouring event.
        speed_smoothing: length of the moving average of the state speed, in windows (> 0).
        min_recurrence: a subgoal is visited at least this fraction of the reference visits
            (``reference``), in [0, 1].
        event_level: an MCV event must lie above this fraction of the eq. 8 level
            ``gamma max M`` (in (0, 1]; 1: the eq. 8 level itself).
        reference: the reference visits, ``"median"`` (median visits of the clusters that
            recur) or ``"max"`` (visits of the most visited cluster; module docstring, 4).
        min_visits: and at least this many times (>= 1); 2 means "returned to at least once".
        location: ``"median"`` (per-joint median of the events' poses), ``"mean"``, or
            ``"mode"`` (the median of the events within ``mode_radius`` of the pose that the
            events of the most visits agree on; module docstring, 5).
        speed_estimate: ``"steps"`` (moving average of the per-sample step lengths) or
            ``"displacement"`` (length of the moving average of the steps: the displacement
            over the span divided by its samples; module docstring, 2), :func:`state_speed`.
        mode_radius: with ``location="mode"``, how close two event poses must be to agree,
            eq. 9 units (> 0).
        recover_radius: recovered visits (module docstring, 4c): a stay of at least
            ``recover_stay`` windows within this distance of a cluster's location (eq. 9
            units, > 0), with no event of the cluster, is a visit the detector missed. None:
            off.
        recover_stay: how long a recovered stay lasts at least, windows (> 0).
        min_dwell: a subgoal's events have a median dwell of at least this many windows
            (>= 0; 0: no rest test; module docstring, 4a). With ``rest_recurrence`` on, the
            test applies only to the clusters of the lower tier.
        rest_recurrence: the lower tier (module docstring, 4b): a cluster visited fewer than
            ``min_recurrence`` but at least this fraction of the reference visits is a
            subgoal if it rests (``min_dwell``, which must then be > 0). None, or a value
            equal to ``min_recurrence``: one tier, the rule without it. In [0,
            ``min_recurrence``] or None.
        dwell_radius: how far from an event's pose the state may be and still dwell there,
            eq. 9 units (> 0).
        clustering: BNPC of the event poses (spherical, with a spread prior).
    """

    peak_separation: float = 0.5
    peak_prominence: float = 0.5
    rest_reach: float = 1.0
    speed_smoothing: float = 0.5
    min_recurrence: float = 0.9
    min_visits: int = 2
    location: str = "median"
    reference: str = "median"
    event_level: float = 1.0
    min_dwell: float = 1.0
    dwell_radius: float = 0.05
    rest_recurrence: float | None = 0.65
    speed_estimate: str = "steps"
    mode_radius: float = 0.1
    recover_radius: float | None = 0.2
    recover_stay: float = 1.5
    clustering: ClusteringParams = field(default_factory=_event_clustering)

    def __post_init__(self) -> None:
        require_positive(
            self, "peak_separation", "rest_reach", "speed_smoothing", "dwell_radius", "mode_radius"
        )
        require_positive(self, "recover_stay")
        require_positive(self, "recover_radius", optional=True)
        require_choice(self, "speed_estimate", SPEED_ESTIMATES)
        require_nonnegative(self, "peak_prominence", "min_dwell")
        require_fraction(self, "min_recurrence")
        if not 0.0 < self.event_level <= 1.0:
            raise ValueError(
                f"RecurrenceParams.event_level must lie in (0, 1], got {self.event_level}"
            )
        require_count(self, "min_visits")
        require_choice(self, "reference", REFERENCES)
        require_choice(self, "location", LOCATIONS)
        validate(self, {"rest_recurrence": OrNone(Interval(0.0, self.min_recurrence))})
        if self.two_tier and self.min_dwell == 0:
            raise ValueError(
                "RecurrenceParams.rest_recurrence below min_recurrence needs a rest test "
                f"(min_dwell > 0), got min_dwell 0 (with no rest test the lower tier is "
                f"min_recurrence = {self.rest_recurrence})"
            )

    @property
    def two_tier(self) -> bool:
        """True if the lower tier is on (``rest_recurrence`` below ``min_recurrence``)."""
        return self.rest_recurrence is not None and self.rest_recurrence < self.min_recurrence


@dataclass(frozen=True, eq=False)
class RecurrentSubgoals:
    """Outcome of :func:`recurrent_subgoals`, in the eq.-9 units of the states.

    Attributes:
        event_index: sample index of each event's pose, (E,), increasing.
        event_poses: the events' poses, (E, m).
        event_labels: cluster of each event, (E,), -1 for the dropped ones (not recurrent);
            0..K-1 (cluster ids of :attr:`clusters`, not yet in temporal order) otherwise.
        kept: the cluster ids that are subgoals, (K,).
        locations: each kept cluster's subgoal, (K, m).
        visits: visits of every cluster of the fit (before the rule), (C,).
        dwell: median dwell of every cluster's events, windows, (C,) (module docstring, 4a).
        min_visits: the visits a cluster needed to be kept (1 if the rule could not apply);
            with two tiers, the visits that keep it without a rest.
        rest_min_visits: with two tiers (and the rule applied), the visits that keep a cluster
            that rests; None otherwise.
        decided: what decided each cluster, (C,), one of :data:`DECISIONS`.
        recovered: the visits of every cluster recovered where no event was (module
            docstring, 4c; included in ``visits``), (C,); None or zeros when off.
        applied: False if fewer than two clusters recur, so that every cluster was kept.
        clusters: the BNPC fit of all event poses.
    """

    event_index: IntArray
    event_poses: FloatArray
    event_labels: IntArray
    kept: IntArray
    locations: FloatArray
    visits: IntArray
    dwell: FloatArray
    min_visits: int
    applied: bool
    clusters: ClusterResult
    rest_min_visits: int | None = None
    decided: tuple[str, ...] = ()
    recovered: IntArray | None = None

    def report(self) -> dict[str, object]:
        """JSON-compatible summary: events, visits and dwell per cluster, the thresholds, what
        was kept and what was dropped."""
        kept = np.isin(np.arange(self.visits.size), self.kept)
        resting_out = [d == "does not rest" for d in self.decided]
        return {
            "n_events": int(self.event_index.size),
            "n_events_dropped": int(np.count_nonzero(self.event_labels < 0)),
            "visits_by_cluster": [int(v) for v in self.visits],
            "dwell_by_cluster": [round(float(d), 3) for d in self.dwell],
            "kept_by_cluster": [bool(k) for k in kept],
            "min_visits": int(self.min_visits),
            "min_visits_rest": self.rest_min_visits,
            "decided_by_cluster": list(self.decided),
            "n_clusters_dropped": int(self.visits.size - self.kept.size),
            "n_clusters_dropped_by_dwell": int(np.count_nonzero(resting_out)),
            "recovered_visits_by_cluster": (
                [] if self.recovered is None else [int(v) for v in self.recovered]
            ),
            "recurrence_applied": bool(self.applied),
        }


def mcv_events(mcv: np.ndarray, level: float, window: int, params: RecurrenceParams) -> IntArray:
    """Switching events: local maxima of M(t) above the eq. 8 level (module docstring, 1).

    Args:
        mcv: M(t), (N,), NaN where no window value is attached.
        level: the eq. 8 level ``gamma max M``.
        window: MCV window n, samples.
        params: separation and prominence.

    Returns:
        Sample indices of the events, increasing.
    """
    m = np.nan_to_num(np.asarray(mcv, dtype=float), nan=0.0)
    distance = max(1, int(round(params.peak_separation * window)))
    peaks, _ = find_peaks(
        m, height=level, distance=distance, prominence=params.peak_prominence * level
    )
    if peaks.size == 0:  # a single plateau (every window equal): its strongest sample
        peaks = np.array([int(np.argmax(m))])
    return peaks.astype(np.int64)


def state_speed(
    states: np.ndarray, window: int, smoothing: float, estimate: str = "steps"
) -> FloatArray:
    """State speed per sample, state units per sample, (N,), over L = ``smoothing`` windows:
    ``"steps"``, the moving average over L samples of ``||x(t) - x(t - 1)||``;
    ``"displacement"``, the length of the moving average of ``x(t) - x(t - 1)`` (module
    docstring, 2). ``states``: (N, m)."""
    z = np.asarray(states, dtype=float)
    step = np.diff(z, axis=0, prepend=z[:1])
    size = max(1, int(round(smoothing * window)))
    if estimate == "displacement":
        return np.linalg.norm(uniform_filter1d(step, size, axis=0, mode="nearest"), axis=1)
    return uniform_filter1d(np.linalg.norm(step, axis=1), size, mode="nearest")


def event_poses(events: np.ndarray, speed: np.ndarray, reach: int) -> IntArray:
    """For each event, the slowest sample within ``reach`` samples and halfway to its
    neighbours (module docstring, 2); duplicates merged. Returns sample indices, increasing."""
    ev = np.asarray(events, dtype=np.int64)
    n = speed.size
    bounds = np.r_[0, (ev[1:] + ev[:-1]) // 2, n - 1]
    out = np.empty(ev.size, dtype=np.int64)
    for i, e in enumerate(ev):
        lo = max(int(bounds[i]), int(e) - reach)
        hi = min(int(bounds[i + 1]), int(e) + reach) + 1
        out[i] = lo + int(np.argmin(speed[lo:hi]))
    return np.unique(out)


def dwell_times(states: np.ndarray, index: np.ndarray, radius: float, limit: int) -> FloatArray:
    """For each sample of ``index``, the number of consecutive samples around it (itself
    included, at most ``limit`` on either side) whose state lies within ``radius`` of its
    state (module docstring, 4a), (E,)."""
    z = np.asarray(states, dtype=float)
    out = np.empty(len(index))
    for k, i in enumerate(np.asarray(index, dtype=np.int64)):
        lo, hi = max(0, int(i) - limit), min(z.shape[0], int(i) + limit + 1)
        far = np.linalg.norm(z[lo:hi] - z[i], axis=1) > radius
        j = int(i) - lo
        before = np.flatnonzero(far[:j])
        after = np.flatnonzero(far[j + 1 :])
        start = before[-1] + 1 if before.size else 0
        stop = j + 1 + after[0] if after.size else hi - lo
        out[k] = stop - start
    return out


def count_visits(labels: np.ndarray, n_clusters: int) -> IntArray:
    """Visits per cluster: runs of consecutive equal labels, (n_clusters,)."""
    lab = np.asarray(labels, dtype=np.int64)
    if lab.size == 0:
        return np.zeros(n_clusters, dtype=np.int64)
    runs = lab[np.r_[True, lab[1:] != lab[:-1]]]
    return np.bincount(runs, minlength=n_clusters).astype(np.int64)


def visit_ids(labels: np.ndarray) -> IntArray:
    """Run index of each event: consecutive equal labels share one (a visit), (E,)."""
    lab = np.asarray(labels, dtype=np.int64)
    if lab.size == 0:
        return np.zeros(0, dtype=np.int64)
    return np.cumsum(np.r_[0, lab[1:] != lab[:-1]]).astype(np.int64)


def mode_location(poses: np.ndarray, visit: np.ndarray, radius: float) -> FloatArray:
    """The pose that the events of most visits agree on (module docstring, 5), (m,).

    Args:
        poses: one cluster's event poses, (E, m), eq. 9 units.
        visit: the visit (run index) of each event, (E,).
        radius: how close two poses must be to agree, eq. 9 units.

    Returns:
        The per-joint median of the poses within ``radius`` of the pose with the most visits
        within ``radius`` (ties: the most events, then the first).
    """
    pts = np.asarray(poses, dtype=float)
    near = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2) <= radius
    n_visits = np.array([np.unique(visit[row]).size for row in near])
    n_events = near.sum(axis=1)
    best = int(np.lexsort((np.arange(pts.shape[0]), -n_events, -n_visits))[0])
    return np.median(pts[near[best]], axis=0)


def recovered_visits(
    states: np.ndarray,
    location: np.ndarray,
    own_events: np.ndarray,
    radius: float,
    min_stay: int,
    margin: int,
) -> int:
    """Stays of the machine at a cluster's location with none of its events (module
    docstring, 4c).

    Args:
        states: eq.-9-normalized states, (N, m).
        location: the cluster's location, (m,).
        own_events: sample indices of the cluster's events, (E_c,).
        radius: a stay is within this distance of ``location``, eq. 9 units.
        min_stay: and lasts at least this many samples (>= 1); gaps shorter than
            ``margin`` samples inside a stay are bridged.
        margin: an event within this many samples of a stay makes it a visit already
            counted.

    Returns:
        The number of such stays.
    """
    near = np.linalg.norm(np.asarray(states, dtype=float) - location, axis=1) <= radius
    idx = np.flatnonzero(near)
    if idx.size == 0:
        return 0
    cut = np.flatnonzero(np.diff(idx) > max(1, margin))
    starts, stops = idx[np.r_[0, cut + 1]], idx[np.r_[cut, idx.size - 1]]
    ev = np.asarray(own_events, dtype=np.int64)
    count = 0
    for a, b in zip(starts, stops, strict=True):
        counted = np.any((ev >= a - margin) & (ev <= b + margin))
        if not counted and b - a + 1 >= min_stay:
            count += 1
    return count


#: How far the dwell of an event is followed on either side of its pose, in windows.
DWELL_LIMIT = 5.0


def _cluster_dwell(
    z: np.ndarray,
    idx: np.ndarray,
    labels: np.ndarray,
    k: int,
    window: int,
    params: RecurrenceParams,
) -> FloatArray:
    """Median dwell of each cluster's events, windows, (k,)."""
    limit = max(1, int(round(DWELL_LIMIT * window)))
    per_event = dwell_times(z, idx, params.dwell_radius, limit) / window
    return np.array([np.median(per_event[labels == c]) for c in range(k)], dtype=float)


def _decide(
    visits: np.ndarray,
    dwell: np.ndarray,
    need: int,
    need_rest: int | None,
    applied: bool,
    min_dwell: float,
) -> tuple[IntArray, tuple[str, ...]]:
    """The kept cluster ids, (K,), and what decided each cluster (:data:`DECISIONS`), (C,),
    from the visits (C,) and median dwell (C,, windows) of every cluster.

    ``need``: the visits that keep a cluster (with two tiers: without a rest); ``need_rest``:
    the visits that keep a cluster that rests (the lower tier; None: one tier).
    """
    k = visits.size
    recur = visits >= need
    if not applied:
        return np.flatnonzero(recur).astype(np.int64), ("not applied",) * k
    rests = dwell >= min_dwell
    if need_rest is not None:
        lower = ~recur & (visits >= need_rest)
        kept = recur | (lower & rests)
        decided = np.where(recur, "recurs", np.where(lower, "does not rest", "does not recur"))
        decided = np.where(lower & rests, "rests", decided)
        return np.flatnonzero(kept).astype(np.int64), tuple(str(d) for d in decided)
    resting = np.any(recur & rests)
    kept = recur & rests if resting else recur
    label = "recurs and rests" if resting and min_dwell > 0 else "recurs"
    decided = np.where(kept, label, np.where(recur, "does not rest", "does not recur"))
    return np.flatnonzero(kept).astype(np.int64), tuple(str(d) for d in decided)


def _locations(
    poses: np.ndarray, labels: np.ndarray, k: int, params: RecurrenceParams
) -> FloatArray:
    """Every cluster's location by ``params.location`` (module docstring, 5), (k, m)."""
    if params.location == "mode":
        visit = visit_ids(labels)
        return np.array(
            [mode_location(poses[labels == c], visit[labels == c], params.mode_radius)
             for c in range(k)]
        )  # fmt: skip
    reducer = np.median if params.location == "median" else np.mean
    return np.array([reducer(poses[labels == c], axis=0) for c in range(k)])


def _recovered(
    z: np.ndarray,
    idx: np.ndarray,
    labels: np.ndarray,
    where: np.ndarray,
    window: int,
    params: RecurrenceParams,
) -> IntArray:
    """Recovered visits of every cluster (module docstring, 4c), (k,); zeros when off."""
    k = where.shape[0]
    if params.recover_radius is None:
        return np.zeros(k, dtype=np.int64)
    stay = max(1, int(np.ceil(params.recover_stay * window - 1e-9)))
    margin = max(1, int(round(params.rest_reach * window)))
    return np.array(
        [recovered_visits(z, where[c], idx[labels == c], params.recover_radius, stay, margin)
         for c in range(k)],
        dtype=np.int64,
    )  # fmt: skip


def _thresholds(visits: np.ndarray, params: RecurrenceParams) -> tuple[int, int | None, bool]:
    """The visits that keep a cluster (1 if the rule cannot apply), those that keep one that
    rests (the lower tier, or None), and whether the rule applies (step 4)."""
    recurring = visits[visits >= params.min_visits]
    applied = recurring.size >= 2
    ref = float(np.median(recurring)) if params.reference == "median" and applied else visits.max()
    if not applied:
        return 1, None, False
    need = max(params.min_visits, int(np.ceil(params.min_recurrence * ref - 1e-9)))
    need_rest = None
    if params.two_tier:
        need_rest = max(params.min_visits, int(np.ceil(params.rest_recurrence * ref - 1e-9)))
    return need, need_rest, True


def recurrent_subgoals(
    states: np.ndarray, events: np.ndarray, window: int, params: RecurrenceParams
) -> RecurrentSubgoals:
    """Subgoals that recur, from switching events (module docstring, steps 2-5).

    Args:
        states: eq.-9-normalized states, (N, m).
        events: sample indices of the switching events (MCV maxima, primitive changes or
            change points), increasing.
        window: MCV window n in samples (the unit of the reach and smoothing).
        params: the stage's parameters.

    Returns:
        :class:`RecurrentSubgoals`.

    Raises:
        ValueError: if fewer than 2 events are given (nothing recurs).
    """
    z = np.asarray(states, dtype=float)
    ev = np.unique(np.asarray(events, dtype=np.int64))
    if ev.size < 2:
        raise ValueError(
            f"the demonstration has {ev.size} switching event(s); subgoals that recur need at "
            "least 2 (lower gamma, or check that the commands change)"
        )
    speed = state_speed(z, window, params.speed_smoothing, params.speed_estimate)
    idx = event_poses(ev, speed, max(1, int(round(params.rest_reach * window))))
    poses = z[idx]
    clusters = cluster_states(poses, params.clustering)
    k = clusters.n_clusters
    where = _locations(poses, clusters.labels, k, params)
    recovered = _recovered(z, idx, clusters.labels, where, window, params)
    visits = count_visits(clusters.labels, k) + recovered
    need, need_rest, applied = _thresholds(visits, params)
    dwell = _cluster_dwell(z, idx, clusters.labels, k, window, params)
    kept, decided = _decide(visits, dwell, need, need_rest, applied, params.min_dwell)
    labels = np.where(np.isin(clusters.labels, kept), clusters.labels, -1).astype(np.int64)
    return RecurrentSubgoals(
        event_index=idx,
        event_poses=poses,
        event_labels=labels,
        kept=kept,
        locations=where[kept].reshape(-1, z.shape[1]),
        visits=visits,
        dwell=dwell,
        min_visits=int(need),
        applied=applied,
        clusters=clusters,
        rest_min_visits=need_rest,
        decided=decided,
        recovered=recovered,
    )
