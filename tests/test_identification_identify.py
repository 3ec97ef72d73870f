"""Tests of the whole identification on synthetic demonstrations (SubgoalIdentifier)."""

import numpy as np
import pytest

from sc_drake.identification import (
    ClusteringParams,
    DemoLog,
    IdentificationParams,
    LogFormatError,
    SubgoalIdentifier,
    SubgoalModel,
    SyntheticDemoParams,
    generate_demo,
    score_subgoals,
)
from sc_drake.identification.normalize import half_span
from sc_drake.identification.synthetic import score_poses

SEEDS = range(10)


def _score(demo, **kw):
    model = SubgoalIdentifier(IdentificationParams(**kw)).fit(demo.log)
    sc = score_subgoals(model.subgoals, demo.subgoals, half_span(model.state_range))
    return model, sc


@pytest.fixture(scope="module")
def demos():
    return [generate_demo(seed=s) for s in SEEDS]


@pytest.fixture(scope="module")
def scores(demos):
    mcv = [_score(d, method="mcv", window_align="start")[1] for d in demos]
    thr = [_score(d, method="threshold")[1] for d in demos]
    return mcv, thr


@pytest.mark.slow
def test_default_alignment_places_the_seven_subgoals_within_a_tenth_of_a_radian(demos):
    """Under the paper's rule, the default ``cover`` alignment gives every true subgoal of the
    10 seeds a recovered subgoal within 0.1 rad (max over joints); ``start`` leaves some
    farther (measured 51/70)."""
    assert IdentificationParams(subgoal_rule="paper").window_align == "cover"
    found, redundant, found_start = 0, 0, 0
    for demo in demos:
        model = SubgoalIdentifier(IdentificationParams(subgoal_rule="paper")).fit(demo.log)
        sc = score_poses(model.subgoals, demo.subgoals)
        found, redundant = found + sc.found[0], redundant + sc.redundant
        start = SubgoalIdentifier(
            IdentificationParams(window_align="start", subgoal_rule="paper")
        ).fit(demo.log)
        found_start += score_poses(start.subgoals, demo.subgoals).found[0]
    assert found == 7 * len(SEEDS)
    assert found_start < found
    assert redundant <= 20  # measured 17: cover's price (start: 2)


@pytest.mark.slow
def test_mcv_recovers_the_seven_subgoals_over_ten_seeds(scores):
    """MCV (start alignment) + BNPC finds all 7 subgoals (tolerance 0.3 eq.-9 units) in every
    one of 10 seeds."""
    mcv, _ = scores
    assert [s.found for s in mcv] == [7] * len(SEEDS)
    assert sum(s.redundant for s in mcv) <= 3


@pytest.mark.slow
def test_mcv_has_fewer_redundant_subgoals_than_the_threshold_baseline(scores):
    """On the same data the threshold baseline yields more redundant subgoals (Fig. 10 vs 11)."""
    mcv, thr = scores
    assert sum(s.redundant for s in mcv) < sum(s.redundant for s in thr)
    assert sum(m.redundant < t.redundant for m, t in zip(mcv, thr, strict=True)) >= 8
    assert sum(s.found for s in mcv) >= sum(s.found for s in thr)


@pytest.mark.parametrize("rule", ["paper", "recurrent"])
def test_model_order_transitions_and_round_trip(demos, rule):
    """Subgoals follow the cycle order; the transition matrix is a smoothed shifted identity."""
    demo = demos[0]
    model, sc = _score(demo, window_align="start", subgoal_rule=rule)
    assert sc.redundant == 0 and sc.missed == 0
    assert sorted((r, t) for r, t, _ in sc.matches) == [(i, i) for i in range(7)]
    k = model.n_subgoals
    np.testing.assert_allclose(model.transition.sum(axis=1), 1.0)
    assert all(int(np.argmax(model.transition[i])) == (i + 1) % k for i in range(k))
    seq = np.array(model.visit_sequence)
    assert seq[0] == 0 and np.all((np.diff(seq) % k) == 1)
    # counts: each of the V-1 observed steps plus the wrap-around, Laplace a = 1
    n_next = np.sum((seq[:-1] == 0) & (seq[1:] == 1)) + (seq[-1] == 0 and seq[0] == 1)
    assert model.transition[0, 1] == pytest.approx((n_next + 1) / (n_next + k))
    if rule == "paper":
        assert model.support.sum() == model.params["n_distribution_points"]
    else:  # every kept event is in one subgoal
        rec = model.params["recurrence_result"]
        assert model.support.sum() == rec["n_events"] - rec["n_events_dropped"]
        assert rec["recurrence_applied"] and rec["n_clusters_dropped"] == 0
    assert model.params["window"] == 25 and model.params["method"] == "mcv"
    assert SubgoalModel.from_json(model.to_json()) == model


def test_stability_band(demos):
    """Under the paper's rule, inside the band gamma in [0.1, 0.25], n in [15, 30] all
    subgoals are found (3 seeds, start alignment, where the band was measured)."""
    for demo in demos[:3]:
        for gamma in (0.1, 0.25):
            for n in (15, 30):
                _, sc = _score(
                    demo, gamma=gamma, window=n, window_align="start", subgoal_rule="paper"
                )
                assert sc.found == 7, (gamma, n)
                assert sc.redundant <= 1, (gamma, n)


def test_stability_band_of_the_recurrent_rule(demos):
    """The recurrent rule over the same band (gamma 0.1-0.25 x n 15-30, 3 seeds): never a
    redundant subgoal, and all 7 found in 45 of the 48 settings (measured: on seed 2, at n = 15
    with gamma 0.2 and 0.25 and at n = 20 with 0.25, one subgoal's cluster has events in only 2
    of the 3 cycles, and 0.7 x 3 visits asks for 3)."""
    complete = 0
    for demo in demos[:3]:
        for gamma in (0.1, 0.15, 0.2, 0.25):
            for n in (15, 20, 25, 30):
                _, sc = _score(demo, gamma=gamma, window=n)
                assert sc.redundant == 0, (gamma, n)
                complete += sc.found == 7
    assert complete >= 45


def test_two_dof_task():
    """m = 2: a 5-waypoint planar task is recovered, for MCV and with weights."""
    params = SyntheticDemoParams(
        waypoints=((0.0, 0.0), (1.0, 0.0), (1.0, 0.8), (0.3, 1.0), (-0.4, 0.5)),
        v_max=(1.0, 0.6),
        n_cycles=3,
    )
    demo = generate_demo(params, seed=7)
    for weights in (None, (1.0, 2.0)):
        model, sc = _score(demo, weights=weights)
        assert model.subgoals.shape[1] == 2
        assert sc.found == 5 and sc.redundant <= 1


def test_raw_device_units_give_the_same_subgoals(demos):
    """PWM commands 1500 + 400 u give the same subgoals as u (eq. 9 removes the scale)."""
    demo = demos[1]
    log = demo.log
    pwm = DemoLog(
        t=log.t,
        commands=1500.0 + 400.0 * log.commands,
        states=log.states,
        command_names=log.command_names,
        state_names=log.state_names,
    )
    for method in ("mcv", "threshold"):
        a = SubgoalIdentifier(IdentificationParams(method=method)).fit(log)
        b = SubgoalIdentifier(IdentificationParams(method=method)).fit(pwm)
        assert a.n_subgoals == b.n_subgoals
        np.testing.assert_allclose(a.subgoals, b.subgoals, atol=1e-6)


def test_given_ranges_and_diagnostics(demos):
    """Given eq. 9 ranges are used and recorded; fit diagnostics have consistent shapes."""
    demo = demos[2]
    rng = ((-1.0,) * 4, (1.0,) * 4)
    ident = SubgoalIdentifier(IdentificationParams(command_range=rng))
    model = ident.fit(demo.log)
    np.testing.assert_array_equal(model.command_range, rng)
    assert ident.mcv_.shape == (demo.log.n_samples,)
    assert ident.labels_.shape == ident.events_.shape == ident.event_labels_.shape
    assert np.all(np.diff(ident.events_) > 0)
    assert ident.labels_.max() == model.n_subgoals - 1
    paper = SubgoalIdentifier(IdentificationParams(command_range=rng, subgoal_rule="paper"))
    paper.fit(demo.log)
    assert paper.labels_.shape == (int(paper.distribution_mask_.sum()),)
    assert paper.events_ is None and paper.recurrence_ is None
    assert ident.selection_level_ == pytest.approx(0.2 * np.nanmax(ident.mcv_))


def test_bad_parameters_and_inputs():
    """Bad params, mismatched weights and a log shorter than the window raise clear errors."""
    with pytest.raises(ValueError, match="method"):
        IdentificationParams(method="kmeans")
    with pytest.raises(ValueError, match="gamma"):
        IdentificationParams(gamma=-0.1)
    with pytest.raises(ValueError, match="window"):
        IdentificationParams(window=1)
    demo = generate_demo(SyntheticDemoParams(n_cycles=1), seed=0)
    with pytest.raises(ValueError, match="weights has 2 values"):
        SubgoalIdentifier(IdentificationParams(weights=(1.0, 1.0))).fit(demo.log)
    with pytest.raises(LogFormatError, match="fewer than the MCV window"):
        SubgoalIdentifier(IdentificationParams(window=10**6)).fit(demo.log)
    with pytest.raises(ValueError, match="state_range"):
        SubgoalIdentifier(IdentificationParams(state_range=((0.0,), (1.0,)))).fit(demo.log)


def test_fit_is_deterministic(demos):
    """Two fits with the same parameters and seed give equal models."""
    p = IdentificationParams(clustering=ClusteringParams(random_state=3))
    assert SubgoalIdentifier(p).fit(demos[3].log) == SubgoalIdentifier(p).fit(demos[3].log)
