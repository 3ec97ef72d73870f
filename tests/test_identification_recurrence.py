"""Tests of the recurrent subgoal rule: its steps on hand-built inputs, then whole
identifications at small sizes (K against the truth, the bound, the cycle count)."""

import dataclasses

import numpy as np
import pytest

from sc_drake.identification import (
    ClusteringParams,
    IdentificationParams,
    RecurrenceParams,
    SubgoalIdentifier,
    generate_demo,
)
from sc_drake.identification.demo_styles import (
    NoisyDemoParams,
    StaggeredDemoParams,
    generate_hesitant_demo,
    generate_noisy_demo,
    generate_staggered_demo,
)
from sc_drake.identification.recurrence import (
    count_visits,
    event_poses,
    mcv_events,
    recurrent_subgoals,
    state_speed,
)
from sc_drake.identification.synthetic import SyntheticDemoParams, score_poses


def test_mcv_events_are_the_prominent_maxima_above_the_level():
    """Maxima above the level count; one that does not stand out by prominence x level, or
    lies within the separation of a larger one, does not; NaN is never an event."""
    m = np.zeros(60)
    m[10], m[30], m[33], m[50] = 1.0, 0.8, 0.9, 0.35  # 50 is below the level 0.4
    m[20:23] = [0.5, 0.55, 0.5]  # above the level but stands out by 0.55 only
    m[0] = np.nan
    p = RecurrenceParams(peak_separation=0.5, peak_prominence=0.5)
    # level 0.4: prominence needed 0.2; separation 0.5 x 10 = 5 samples
    got = mcv_events(m, level=0.4, window=10, params=p)
    assert got.tolist() == [10, 21, 33]  # 30 is within 5 samples of the larger 33
    strict = dataclasses.replace(p, peak_prominence=1.5)  # needs 0.6
    assert mcv_events(m, 0.4, 10, strict).tolist() == [10, 33]


def test_event_pose_is_the_slowest_sample_within_reach_and_halfway():
    """Each event moves to the least speed within the reach, never past the midpoint to a
    neighbouring event; two events that find the same sample are one."""
    speed = np.array([5, 4, 3, 2, 1, 2, 3, 4, 0.5, 4, 5, 6, 7, 8, 9, 0.1], dtype=float)
    # events 3 and 9: midpoint 6; reach 3 -> event 3 looks at 0..6, event 9 at 6..12
    assert event_poses(np.array([3, 9]), speed, reach=3).tolist() == [4, 8]
    # event 13 alone: reach 2 -> 11..15 -> 15 (speed 0.1)
    assert event_poses(np.array([13]), speed, reach=2).tolist() == [15]
    # events 4 and 5 both find sample 4
    assert event_poses(np.array([4, 5]), speed, reach=1).tolist() == [4]


def test_state_speed_is_the_moving_average_of_the_step_length():
    x = np.zeros((8, 2))
    x[4:, 0] = 3.0
    x[4:, 1] = 4.0  # one step of length 5 at sample 4
    assert state_speed(x, window=2, smoothing=0.5).tolist() == [0, 0, 0, 0, 5, 0, 0, 0]
    # a 2-sample average (window 4 x 0.5) takes each sample and the one before it
    np.testing.assert_allclose(state_speed(x, window=4, smoothing=0.5)[3:6], [0, 2.5, 2.5])


def test_visits_are_runs_of_one_cluster():
    assert count_visits(np.array([0, 0, 1, 1, 0, 2, 2, 0]), 3).tolist() == [3, 1, 1]
    assert count_visits(np.array([], dtype=int), 2).tolist() == [0, 0]


def _cycle_events(rng, poses, cycles, stray):
    """Event poses of ``cycles`` cycles through ``poses`` (2 events per visit), plus one stray
    event at ``stray`` in the second cycle; speed 0 at every event."""
    pts = []
    for c in range(cycles):
        for p in poses:
            pts += [p + rng.normal(0, 0.01, p.size) for _ in range(2)]
            if c == 1 and p is poses[1]:
                pts.append(stray)
    z = np.repeat(np.array(pts), 5, axis=0)  # 5 samples per event, at rest
    events = np.arange(len(pts)) * 5 + 2
    return z, events


def test_a_pose_that_does_not_recur_is_dropped_and_the_median_locates_a_subgoal():
    """Three poses visited every cycle and one stray switch: K = 3, the stray's event is
    dropped (label -1), and each subgoal is its events' median."""
    rng = np.random.default_rng(0)
    poses = [np.array([0.0, 0.0]), np.array([0.8, 0.0]), np.array([0.0, 0.8])]
    z, events = _cycle_events(rng, poses, 3, np.array([0.8, 0.8]))
    rec = recurrent_subgoals(z, events, window=4, params=RecurrenceParams())
    assert rec.applied and rec.kept.size == 3
    assert rec.visits.max() == 3 and rec.min_visits == 3  # ceil(0.7 x median 3)
    assert np.count_nonzero(rec.event_labels < 0) == 1
    assert np.allclose(rec.event_poses[rec.event_labels < 0], [0.8, 0.8])
    for c, loc in zip(rec.kept, rec.locations, strict=True):
        np.testing.assert_array_equal(loc, np.median(rec.event_poses[rec.event_labels == c], 0))
    assert sorted(np.round(rec.locations, 1).tolist()) == [[0.0, 0.0], [0.0, 0.8], [0.8, 0.0]]
    report = rec.report()
    assert report["n_events_dropped"] == 1 and report["n_clusters_dropped"] == 1


def _sequence_events(rng, sequence):
    """Event poses visited in ``sequence`` (2 events per visit, 5 samples each, at rest)."""
    pts = [p + rng.normal(0, 0.01, p.size) for p in sequence for _ in range(2)]
    z = np.repeat(np.array(pts), 5, axis=0)
    return z, np.arange(len(pts)) * 5 + 2


def test_a_pose_visited_twice_a_cycle_does_not_raise_the_bar_for_the_others():
    """8 cycles of A B A C D, D left out of 2 cycles: visits A 16, B 8, C 8, D 6. At
    min_recurrence 0.7 the median reference (8) needs ceil(0.7 x 8) = 6 visits and keeps all
    four; the most visited cluster as the reference (16) needs 12 and keeps A alone."""
    rng = np.random.default_rng(2)
    a, b, c, d = (np.array(v) for v in ([0.0, 0.0], [0.8, 0.0], [0.0, 0.8], [0.8, 0.8]))
    seq = []
    for k in range(8):
        seq += [a, b, a, c] + ([d] if k not in (2, 5) else [])
    z, events = _sequence_events(rng, seq)
    params = RecurrenceParams(min_recurrence=0.7)
    rec = recurrent_subgoals(z, events, window=4, params=params)
    assert sorted(rec.visits.tolist()) == [6, 8, 8, 16]
    assert rec.min_visits == 6 and rec.kept.size == 4
    old_rule = dataclasses.replace(params, reference="max")
    old = recurrent_subgoals(z, events, window=4, params=old_rule)
    assert old.min_visits == 12 and old.kept.size == 1


def test_one_cycle_keeps_every_cluster_and_says_so():
    """One cycle shows no recurrence: the rule does not apply and every cluster is kept."""
    rng = np.random.default_rng(1)
    poses = [np.array([0.0, 0.0]), np.array([0.8, 0.0]), np.array([0.0, 0.8])]
    z, events = _cycle_events(rng, poses, 1, np.array([0.8, 0.8]))
    rec = recurrent_subgoals(z, events, window=4, params=RecurrenceParams())
    assert not rec.applied and rec.min_visits == 1
    assert rec.kept.size == rec.visits.size and np.all(rec.event_labels >= 0)
    with pytest.raises(ValueError, match="switching event"):
        recurrent_subgoals(z, events[:1], window=4, params=RecurrenceParams())


def test_a_pose_revisited_every_cycle_keeps_the_task_steps():
    """Held-out revisit style at 8 cycles (seed 0; the truck pose twice a cycle): the default
    places all 7 task steps within 0.10 rad (measured K 10: 3 redundant), the most visited
    cluster as the reference only 1 (measured K 1)."""
    from sc_drake.identification.heldout_styles import MixedDemoParams, generate_revisit_demo

    demo = generate_revisit_demo(
        MixedDemoParams(StaggeredDemoParams(SyntheticDemoParams(n_cycles=8))), seed=0
    )
    found = score_poses(SubgoalIdentifier().fit(demo.log).subgoals, demo.subgoals).found[0]
    old = IdentificationParams(recurrence=RecurrenceParams(reference="max"))
    before = score_poses(SubgoalIdentifier(old).fit(demo.log).subgoals, demo.subgoals).found[0]
    assert found == 7 and before <= 2


def test_bad_recurrence_parameters_name_the_field():
    with pytest.raises(ValueError, match="RecurrenceParams.location"):
        RecurrenceParams(location="mode_of_means")
    with pytest.raises(ValueError, match="RecurrenceParams.min_recurrence"):
        RecurrenceParams(min_recurrence=1.5)
    with pytest.raises(ValueError, match="RecurrenceParams.reference"):
        RecurrenceParams(reference="mean")
    with pytest.raises(ValueError, match="RecurrenceParams.peak_prominence"):
        RecurrenceParams(peak_prominence=-1.0)
    with pytest.raises(ValueError, match="subgoal_rule"):
        IdentificationParams(subgoal_rule="kmeans")
    with pytest.raises(ValueError, match="ClusteringParams.covariance_type"):
        ClusteringParams(covariance_type="tied")


def test_the_window_alignment_defaults_to_the_rule_s_own():
    assert IdentificationParams().window_align == "start"
    assert IdentificationParams(subgoal_rule="paper").window_align == "cover"
    assert IdentificationParams(window_align="center").window_align == "center"


def _fixed(params: IdentificationParams, bound: int) -> IdentificationParams:
    rec = params.recurrence
    clustering = dataclasses.replace(rec.clustering, max_components=bound, bound_ceiling=bound)
    return dataclasses.replace(params, recurrence=dataclasses.replace(rec, clustering=clustering))


@pytest.mark.parametrize(
    "make",
    [
        lambda c: generate_noisy_demo(
            NoisyDemoParams(SyntheticDemoParams(n_cycles=c, command_noise_std=0.12), 0.12), 5
        ),
        lambda c: generate_staggered_demo(StaggeredDemoParams(SyntheticDemoParams(n_cycles=c)), 5),
        lambda c: generate_hesitant_demo(seed=5),
    ],
    ids=["noise", "staggered-taps", "hesitant"],
)
def test_k_is_the_task_s_whatever_the_bound(make):
    """K = 7 true subgoals (+- 1) on noisy, staggered and hesitant demonstrations, and
    doubling the truncation bound from 12 leaves K as it is (within 1)."""
    demo = make(3)
    params = IdentificationParams()
    ks = [SubgoalIdentifier(_fixed(params, b)).fit(demo.log).n_subgoals for b in (12, 24, 48)]
    model = SubgoalIdentifier(params).fit(demo.log)
    assert abs(model.n_subgoals - 7) <= 1
    assert max(ks) - min(ks) <= 1
    assert score_poses(model.subgoals, demo.subgoals, norm="euclidean").found[0] >= 6


@pytest.mark.slow
def test_k_does_not_grow_with_the_cycles():
    """3, 6 and 10 cycles of the noisy style give the same K (+- 1, measured 7, 7, 7), where
    the paper's rule over-segments (measured 15, 19, 18 on this seed)."""
    ks, paper = [], []
    for c in (3, 6, 10):
        p = NoisyDemoParams(SyntheticDemoParams(n_cycles=c, command_noise_std=0.12), 0.12)
        demo = generate_noisy_demo(p, seed=3)
        ks.append(SubgoalIdentifier().fit(demo.log).n_subgoals)
        paper.append(
            SubgoalIdentifier(IdentificationParams(subgoal_rule="paper")).fit(demo.log).n_subgoals
        )
    assert max(ks) - min(ks) <= 1 and all(abs(k - 7) <= 1 for k in ks)
    assert paper[-1] > ks[-1]


def test_mcv_has_fewer_redundant_subgoals_than_the_threshold_method_under_noise():
    """The paper's claim (Fig. 10 against Fig. 11), under the same rule for both: white
    command noise makes the threshold's primitive changes recur, MCV's maxima do not."""
    p = NoisyDemoParams(SyntheticDemoParams(n_cycles=3, command_noise_std=0.12), 0.12)
    demo = generate_noisy_demo(p, seed=2)
    mcv = SubgoalIdentifier().fit(demo.log)
    thr = SubgoalIdentifier(IdentificationParams(method="threshold")).fit(demo.log)
    red = [score_poses(m.subgoals, demo.subgoals, norm="euclidean").redundant for m in (mcv, thr)]
    assert red[0] < red[1]


def test_the_fit_records_the_events_and_their_subgoals():
    """events_, event_labels_ and the JSON record agree; every kept subgoal's support is its
    kept events."""
    demo = generate_demo(seed=4)
    ident = SubgoalIdentifier()
    model = ident.fit(demo.log)
    rec = model.params["recurrence_result"]
    assert ident.events_.size == rec["n_events"]
    assert np.count_nonzero(ident.event_labels_ < 0) == rec["n_events_dropped"]
    assert np.bincount(ident.event_labels_[ident.event_labels_ >= 0]).tolist() == (
        model.support.tolist()
    )
    assert "recurrence" in model.params and "clustering" not in model.params
    assert model.params["window_align"] == "start"


def test_two_tiers_keep_what_recurs_or_what_rests_and_drop_a_switch_that_does_neither():
    """Hand-built visits and dwell, reference 3 cycles: a carry pose passed without a stop in
    every cycle (3 visits, dwell 0.2 windows), steps that rest (3 visits), a step left out of
    one cycle that rests (2 visits, dwell 1.0), a mid-move switch in 2 cycles (dwell 0.1) and a
    stray (1 visit). One tier at 0.9 drops the step left out; one tier at 0.65 with the rest
    test drops the carry pose; two tiers (0.9, and 0.65 if it rests) keep both and drop the
    switch and the stray."""
    from sc_drake.identification.recurrence import _decide

    visits = np.array([3, 3, 3, 2, 2, 1])
    dwell = np.array([0.2, 1.0, 1.5, 1.0, 0.1, 1.0])
    kept, why = _decide(visits, dwell, need=3, need_rest=None, applied=True, min_dwell=0.0)
    assert kept.tolist() == [0, 1, 2]
    kept, why = _decide(visits, dwell, need=2, need_rest=None, applied=True, min_dwell=0.5)
    assert kept.tolist() == [1, 2, 3]
    assert why == ("does not rest",) + ("recurs and rests",) * 3 + (
        "does not rest",
        "does not recur",
    )
    kept, why = _decide(visits, dwell, need=3, need_rest=2, applied=True, min_dwell=0.5)
    assert kept.tolist() == [0, 1, 2, 3]
    assert why == ("recurs", "recurs", "recurs", "rests", "does not rest", "does not recur")
    kept, why = _decide(visits, dwell, need=1, need_rest=None, applied=False, min_dwell=0.5)
    assert kept.tolist() == list(range(6)) and set(why) == {"not applied"}


def _tour(side_cycles):
    """States (N, 2) and events of cycles A -> B -> (pass P) -> C [-> S] -> A: A, B, C and S
    rest 11 samples, P is passed half-way from B to C (slowest there, steps of 0.16 > the
    dwell radius), S only in the cycles ``side_cycles`` says."""
    a, b, c, s = (np.array(v, dtype=float) for v in ((0, 0), (4, 0), (4, 4), (0, 4)))
    u = np.linspace(0, 1, 19)
    steps = 0.08 + 0.3 * np.abs(u - 0.5)
    frac = np.cumsum(steps) / (steps.sum() + steps[-1])
    pts: list = []
    events: list = []

    def rest(p):
        events.append(len(pts) + 5)
        pts.extend([p] * 11)

    def move(p, q, mark=False):
        if mark:
            events.append(len(pts) + 9)
        pts.extend(p + frac[:, None] * (q - p))

    for side in side_cycles:
        rest(a), move(a, b), rest(b), move(b, c, mark=True), rest(c)
        if side:
            move(c, s), rest(s), move(s, a)
        else:
            move(c, a)
    rest(a)
    z = np.array(pts) + np.random.default_rng(0).normal(0, 0.005, (len(pts), 2))
    return z, np.array(events)


def test_two_tiers_keep_a_pose_passed_every_cycle_and_a_rest_shown_in_most():
    """On a hand-built tour the carry pose P is passed without a stop in each of 6 cycles and
    S rests in 4 of them: the default keeps P and drops S, the one-tier rest test (0.65, dwell
    0.5) keeps S and drops P, two tiers keep both, and the report says what decided each."""
    z, events = _tour([True, False, True, True, False, True])
    p_pose, s_pose = [4.0, 2.0], [0.0, 4.0]

    def near(rec, pose):
        return bool(np.any(np.linalg.norm(rec.locations - pose, axis=1) < 0.2))

    one_tier = RecurrenceParams(rest_recurrence=None, min_dwell=0.0)
    old = recurrent_subgoals(z, events, 4, one_tier)
    rest = dataclasses.replace(one_tier, min_recurrence=0.65, min_dwell=0.5)
    one = recurrent_subgoals(z, events, 4, rest)
    two = recurrent_subgoals(z, events, 4, RecurrenceParams(rest_recurrence=0.65, min_dwell=0.5))
    assert (near(old, p_pose), near(old, s_pose)) == (True, False)
    assert (near(one, p_pose), near(one, s_pose)) == (False, True)
    assert (near(two, p_pose), near(two, s_pose)) == (True, True) and two.kept.size == 5
    report = two.report()
    assert report["min_visits"] == 6 and report["min_visits_rest"] == 4
    assert sorted(report["decided_by_cluster"]) == ["recurs"] * 4 + ["rests"]
    assert old.report()["min_visits_rest"] is None


def test_two_tiers_off_reproduce_the_one_tier_rule():
    """rest_recurrence None, or equal to min_recurrence, is the rule without it (with and
    without the rest test), on the hand-built tour and on a staggered demonstration."""
    z, events = _tour([True, False, True])
    demo = generate_staggered_demo(StaggeredDemoParams(SyntheticDemoParams(n_cycles=3)), seed=1)
    one_tier = RecurrenceParams(event_level=0.75, min_dwell=0.0, rest_recurrence=None)
    for base in (one_tier, dataclasses.replace(one_tier, min_recurrence=0.65, min_dwell=0.5)):
        same = dataclasses.replace(base, rest_recurrence=base.min_recurrence)
        assert not same.two_tier and not base.two_tier
        a = recurrent_subgoals(z, events, 4, base)
        b = recurrent_subgoals(z, events, 4, same)
        assert a.kept.tolist() == b.kept.tolist() and a.report() == b.report()
        np.testing.assert_array_equal(a.locations, b.locations)
        fits = [
            SubgoalIdentifier(IdentificationParams(recurrence=p)).fit(demo.log)
            for p in (base, same)
        ]
        np.testing.assert_array_equal(fits[0].subgoals, fits[1].subgoals)


def test_bad_two_tier_parameters_name_the_field():
    with pytest.raises(ValueError, match="RecurrenceParams.rest_recurrence"):
        RecurrenceParams(rest_recurrence=0.95)  # above min_recurrence 0.9
    with pytest.raises(ValueError, match="RecurrenceParams.rest_recurrence"):
        RecurrenceParams(rest_recurrence=-0.1)
    with pytest.raises(ValueError, match="min_dwell > 0"):
        RecurrenceParams(rest_recurrence=0.6, min_dwell=0.0)  # a lower tier, no rest test
    assert RecurrenceParams(rest_recurrence=0.6, min_dwell=0.5).two_tier
