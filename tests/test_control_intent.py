"""Tests of sc_drake.control.intent: the transition × action-direction intent predictor."""

import dataclasses
import math

import numpy as np
import pytest

from sc_drake.control.intent import (
    IntendedSubgoalOracle,
    IntentModel,
    IntentState,
    IntentStateLike,
    TransitionDirectionPredictor,
    intended_subgoal,
)
from sc_drake.control.params import IntentParams
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.cylinders import JOINT_RANGE

E4 = math.exp(-4.0)  # = 0.01831564, the direction likelihood at cos θ = 0 with κ_d = 4
G0 = np.array([0.0, 0.1, 1.2, 0.3])
STICK = np.array([0.0, 0.0, 1.0, 0.0])
BOOM = np.array([0.0, 1.0, 0.0, 0.0])


def three_subgoals(t0=(0.0, 0.5, 0.5)) -> SubgoalSet:
    """g1 along +stick and g2 along +boom from g0, each 0.3 of the range away."""
    g = np.stack([G0, G0 + 0.3 * JOINT_RANGE * STICK, G0 + 0.3 * JOINT_RANGE * BOOM])
    t = np.array([t0, [0.1, 0.1, 0.8], [0.8, 0.1, 0.1]])
    return SubgoalSet(g, t)


def pushed(pred, sg, u, steps, dt=0.01):
    """The state after ``steps`` updates at g0 with command ``u``, from L = g0."""
    s = pred.initial_state(sg, 0)
    for _ in range(steps):
        s = pred.update(s, G0, u, sg, False, dt)
    return s


def test_protocols():
    """The default predictor satisfies IntentModel and its state IntentStateLike."""
    pred = TransitionDirectionPredictor()
    assert isinstance(pred, IntentModel)
    assert isinstance(pred.initial_state(three_subgoals()), IntentStateLike)


def test_initial_state_prior():
    """The initial belief is the prior row of L (uniform when L is unknown)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s = pred.initial_state(sg, 1)
    np.testing.assert_allclose(s.belief, [0.1, 0.1, 0.8])
    assert (s.target_index, s.last_visited, s.confidence) == (2, 1, pytest.approx(0.8))
    np.testing.assert_array_equal(s.target, sg.subgoals[2])
    s = pred.initial_state(sg)
    np.testing.assert_allclose(s.belief, 1 / 3)
    assert s.last_visited == -1


def test_posterior_hand_value():
    """Action along +stick from g0: P = (0, 1, e^−4) / (1 + e^−4) = (0, 0.98201379, 0.01798621)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(IntentParams(smoothing_time=0.0))
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    np.testing.assert_allclose(s.belief, [0.0, 0.98201379, 0.01798621], atol=1e-8)
    assert s.target_index == 1
    assert s.confidence == pytest.approx(1.0 / (1.0 + E4))


def test_direction_uses_range_normalised_action():
    """The action is v_max ⊙ u_h over the range: a command mixing boom and stick is compared
    with the candidates in normalised space (hand value of cos θ for g1)."""
    sg = three_subgoals(t0=(0.0, 0.5, 0.5))
    prm = IntentParams(smoothing_time=0.0)
    pred = TransitionDirectionPredictor(prm)
    u = np.array([0.0, 0.5, 0.5, 0.0])
    a_n = np.array(prm.v_max) * u / JOINT_RANGE
    cos1 = a_n[2] / np.linalg.norm(a_n)  # g1 − g0 is along the stick
    cos2 = a_n[1] / np.linalg.norm(a_n)
    lik = np.array([math.exp(4 * (c - 1)) for c in (cos1, cos2)])
    s = pred.update(pred.initial_state(sg, 0), G0, u, sg, False, 0.01)
    np.testing.assert_allclose(s.belief[1:], lik / lik.sum(), rtol=1e-12)


def test_exponential_smoothing():
    """One tick mixes b ← (1 − λ) b + λ P with λ = 1 − exp(−dt/τ)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(IntentParams(smoothing_time=0.15))
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    lam = 1.0 - math.exp(-0.01 / 0.15)
    post = np.array([0.0, 1.0, E4]) / (1.0 + E4)
    np.testing.assert_allclose(s.belief, (1 - lam) * np.array([0, 0.5, 0.5]) + lam * post)


def test_belief_converges_to_directed_target():
    """Pushing toward g2 for 1 s makes g2 the target with a high confidence."""
    s = pushed(TransitionDirectionPredictor(), three_subgoals(), BOOM, 100)
    assert s.target_index == 2 and s.confidence > 0.95


def test_idle_holds_belief():
    """With the operator idle the belief does not change."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s0 = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    s1 = pred.update(s0, G0, np.full(4, 0.01), sg, False, 0.01)
    np.testing.assert_array_equal(s1.belief, s0.belief)


def test_reaching_a_subgoal_updates_last_visited():
    """Entering the reach region of g1 sets L = 1 and restarts the belief from T[1, :]."""
    sg = three_subgoals()
    prm = IntentParams(reach_radius=0.02)
    pred = TransitionDirectionPredictor(prm)
    s = pred.initial_state(sg, 0)
    near = sg.subgoals[1] + 0.019 * JOINT_RANGE * np.array([1, -1, 1, -1])
    s = pred.update(s, near, np.zeros(4), sg, False, 0.01)
    assert s.last_visited == 1
    np.testing.assert_allclose(s.belief, [0.1, 0.1, 0.8])
    outside = sg.subgoals[2] + 0.021 * JOINT_RANGE * STICK
    s = pred.update(s, outside, np.zeros(4), sg, False, 0.01)
    assert s.last_visited == 1


def test_unknown_last_visited_resolves_to_nearest():
    """The first update with L unknown picks the nearest subgoal (Algorithm 2: robot at L)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s = pred.update(pred.initial_state(sg), sg.subgoals[2] + 0.05, np.zeros(4), sg, False, 0.01)
    assert s.last_visited == 2
    np.testing.assert_allclose(s.belief, [0.8, 0.1, 0.1])


def test_hold_freezes_target_and_release_sets_last_visited():
    """Remark 3: under hold the target and confidence are held; on release L ← target."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s = pushed(pred, sg, STICK, 50)
    target, conf = s.target_index, s.confidence
    assert target == 1
    for _ in range(50):
        s = pred.update(s, G0, BOOM, sg, True, 0.01)  # evidence for g2 is ignored
        assert (s.target_index, s.confidence, s.held) == (target, conf, True)
    near_target = sg.subgoals[1] - 0.05 * JOINT_RANGE * STICK  # left the AEHR, not reached
    s = pred.update(s, near_target, np.zeros(4), sg, False, 0.01)
    assert s.last_visited == 1 and not s.held
    np.testing.assert_allclose(s.belief, [0.1, 0.1, 0.8])
    assert s.target_index == 2


def test_held_target_tracks_adjusted_set():
    """Under hold the target index is kept and its position follows the (adjusted) set."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    moved = sg.moved(s.target_index, sg.subgoals[s.target_index] + 0.1)
    s2 = pred.update(s, G0, STICK, moved, True, 0.01)
    np.testing.assert_array_equal(s2.target, moved.subgoals[s.target_index])


def test_prior_floor_excludes_candidates():
    """Candidates with T[L, j] ≤ prior_floor get no mass whatever the action says."""
    sg = three_subgoals(t0=(0.0, 0.96, 0.04))
    pred = TransitionDirectionPredictor(IntentParams(prior_floor=0.05, smoothing_time=0.0))
    s = pred.update(pred.initial_state(sg, 0), G0, BOOM, sg, False, 0.01)
    np.testing.assert_allclose(s.belief, [0.0, 1.0, 0.0])


def test_proximity_factor_hand_value():
    """Two candidates in the same direction at 0.1 and 0.4 (normalised): with σ = 0.2 the odds
    are exp(−0.01/0.08) / exp(−0.16/0.08) = e^1.875."""
    g = np.stack([G0, G0 + 0.1 * JOINT_RANGE * STICK, G0 + 0.4 * JOINT_RANGE * STICK])
    sg = SubgoalSet(g, np.array([[0, 0.5, 0.5], [0, 0, 1], [1, 0, 0]], float))
    pred = TransitionDirectionPredictor(IntentParams(proximity_sigma=0.2, smoothing_time=0.0))
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    odds = math.exp(1.875)
    np.testing.assert_allclose(s.belief, [0.0, odds / (1 + odds), 1 / (1 + odds)], atol=1e-12)


def test_single_subgoal():
    """K = 1 works: the only subgoal is the target with confidence 1."""
    sg = SubgoalSet(G0[None, :], np.ones((1, 1)))
    pred = TransitionDirectionPredictor()
    s = pred.update(pred.initial_state(sg), G0 + 0.2, STICK, sg, False, 0.01)
    assert (s.target_index, s.confidence) == (0, 1.0)


def test_state_is_immutable():
    """The state's arrays are read-only and deepcopy returns the same object."""
    import copy

    s = TransitionDirectionPredictor().initial_state(three_subgoals(), 0)
    assert isinstance(s, IntentState)
    with pytest.raises(ValueError):
        s.belief[0] = 1.0
    assert copy.deepcopy(s) is s


@pytest.mark.parametrize(
    ("q", "u_h", "dt", "match"),
    [
        (np.array([np.nan, 0, 1, 0]), np.zeros(4), 0.01, "q"),
        (np.zeros(5), np.zeros(4), 0.01, "q"),
        (G0, np.zeros(3), 0.01, "u_h"),
        (G0, np.array([0, 0, 2.0, 0]), 0.01, "u_h"),
        (G0, np.zeros(4), -0.01, "dt"),
    ],
)
def test_bad_input(q, u_h, dt, match):
    """NaN state, wrong sizes, out-of-range commands and bad dt raise clear errors."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    with pytest.raises(ValueError, match=match):
        pred.update(pred.initial_state(sg, 0), q, u_h, sg, False, dt)


def test_mismatched_subgoal_count():
    """A subgoal set with a different K than the state raises."""
    pred = TransitionDirectionPredictor()
    s = pred.initial_state(three_subgoals(), 0)
    other = SubgoalSet(G0[None, :], np.ones((1, 1)))
    with pytest.raises(ValueError, match="subgoals"):
        pred.update(s, G0, STICK, other, False, 0.01)


def test_initial_last_visited_out_of_range():
    """An initial last visited index outside [0, K) raises."""
    with pytest.raises(ValueError, match="last_visited"):
        TransitionDirectionPredictor().initial_state(three_subgoals(), 3)


def test_hold_onset_reverts_to_target_seen_by_adjuster():
    """If the target changed on the tick the adjuster armed, the hold restores the previous one
    (the adjuster read the output of the tick before)."""
    sg = three_subgoals(t0=(0.0, 0.5, 0.5))
    pred = TransitionDirectionPredictor(IntentParams(smoothing_time=0.0))
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    assert s.target_index == 1
    s = pred.update(s, G0, BOOM, sg, False, 0.01)  # switches to g2 on this tick ...
    assert s.target_index == 2
    s = pred.update(s, G0, BOOM, sg, True, 0.01)  # ... but the adjuster armed g1's AEHR
    assert s.target_index == 1 and s.held
    np.testing.assert_array_equal(s.target, sg.subgoals[1])
    s = pred.update(s, G0, BOOM, sg, True, 0.01)
    assert s.target_index == 1


def test_pass_visit_rule_waits_until_the_operator_is_done():
    """visit_rule='pass': inside the region, L changes only once the action stops heading there."""
    from sc_drake.control.intent import TransitionDirectionPredictor
    from sc_drake.control.params import IntentParams
    from sc_drake.control.subgoals import SubgoalSet

    sg = SubgoalSet(
        subgoals=np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.5, 1.0, 0.0]]),
        transition=np.array([[0.1, 0.9], [0.9, 0.1]]),
    )
    pred = TransitionDirectionPredictor(IntentParams(reach_radius=0.1, visit_rule="pass"))
    state = pred.initial_state(sg, last_visited=0)
    near = np.array([0.0, 0.45, 1.0, 0.0])  # inside subgoal 1's region (0.05 rad of boom)
    toward = np.array([0.0, 1.0, 0.0, 0.0])  # still pushing the boom up toward subgoal 1
    state = pred.update(state, near, toward, sg, hold=False, dt=0.02)
    assert state.last_visited == 0
    state = pred.update(state, near, np.zeros(4), sg, hold=False, dt=0.02)  # idle: done
    assert state.last_visited == 1
    region = TransitionDirectionPredictor(IntentParams(reach_radius=0.1))
    s2 = region.update(region.initial_state(sg, 0), near, toward, sg, hold=False, dt=0.02)
    assert s2.last_visited == 1


# --- forward filter, near radius, target hysteresis ----------------------------------------


def filter_params(**kw) -> IntentParams:
    return IntentParams(belief_update="filter", **kw)


def test_switch_matrix_hand_value():
    """T' drops the diagonal and renormalises: row 1 (0.1, 0.1, 0.8) -> (1/9, 0, 8/9); a row
    left empty by the floor stays on its subgoal."""
    sg = three_subgoals()
    t = TransitionDirectionPredictor(filter_params()).switch_matrix(sg)
    np.testing.assert_allclose(t, [[0, 0.5, 0.5], [1 / 9, 0, 8 / 9], [8 / 9, 1 / 9, 0]])
    floored = TransitionDirectionPredictor(filter_params(prior_floor=0.85)).switch_matrix(sg)
    np.testing.assert_array_equal(floored, np.eye(3))


def test_filter_step_hand_value():
    """From L = 0, b = (0, 0.5, 0.5); action +stick at g0, h = 1/s, τ_e = 0.5 s, dt = 0.01 s:
    η = 1 − e^−0.01, moved = (1 − η) b + η (0.5, 1/18, 4/9); likelihoods (g0 at the pose and
    g2 across: cos 0; g1 ahead: cos 1) raised to 0.02: (e^−0.08, 1, e^−0.08)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(filter_params(switch_rate=1.0, evidence_time=0.5))
    s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    eta = 1.0 - math.exp(-0.01)
    moved = (1 - eta) * np.array([0.0, 0.5, 0.5]) + eta * np.array([0.5, 1 / 18, 4 / 9])
    score = moved * np.array([math.exp(-0.08), 1.0, math.exp(-0.08)])
    np.testing.assert_allclose(s.belief, score / score.sum(), rtol=1e-12)
    assert s.target_index == 1 and s.confidence == pytest.approx(score[1] / score.sum())


def test_filter_evidence_rate_does_not_depend_on_the_period():
    """τ_e makes the evidence a rate: 1 s of the same action at dt = 0.01 s or 0.02 s gives the
    same belief when switching is negligible (h tiny)."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(filter_params(switch_rate=1e-9, evidence_time=0.5))
    beliefs = [pushed(pred, sg, STICK, n, dt).belief for dt, n in ((0.01, 100), (0.02, 50))]
    np.testing.assert_allclose(beliefs[0], beliefs[1], rtol=1e-6, atol=1e-9)
    # odds of g1 over g2 after 1 s: prior 1:1 times exp(κ_d · 1 · 1 s / τ_e) = e^8
    assert beliefs[0][1] / beliefs[0][2] == pytest.approx(math.exp(8.0), rel=1e-6)


def test_filter_keeps_belief_on_a_visit_but_updates_last_visited():
    """Entering g1's region sets L = 1 in both forms; the smoothing restarts from T[1, :], the
    filter keeps its belief (the operator may still be working toward a goal near g1)."""
    sg = three_subgoals()
    near = sg.subgoals[1] + 0.019 * JOINT_RANGE * np.array([1, -1, 1, -1])
    smoothing = TransitionDirectionPredictor(IntentParams(reach_radius=0.02))
    filt = TransitionDirectionPredictor(filter_params(reach_radius=0.02))
    for pred, expected in ((smoothing, [0.1, 0.1, 0.8]), (filt, [0.0, 0.5, 0.5])):
        s = pred.update(pred.initial_state(sg, 0), near, np.zeros(4), sg, False, 0.01)
        assert s.last_visited == 1
        np.testing.assert_allclose(s.belief, expected)


def test_filter_hold_release_restarts_from_the_target_row():
    """Remark 3 in the filter form: on release L ← G and the belief restarts from T[G, :]."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(filter_params())
    s = pushed(pred, sg, STICK, 50)
    assert s.target_index == 1
    s = pred.update(s, G0, BOOM, sg, True, 0.01)
    near_target = sg.subgoals[1] - 0.05 * JOINT_RANGE * STICK  # left the AEHR, not reached
    s = pred.update(s, near_target, np.zeros(4), sg, False, 0.01)
    assert s.last_visited == 1 and not s.held
    np.testing.assert_allclose(s.belief, [0.1, 0.1, 0.8])


def test_release_without_restart_keeps_the_held_belief():
    """release_restart=False: on release L ← G but the belief is the one held, so the target
    stays G until the evidence moves it."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(filter_params(release_restart=False))
    s = pushed(pred, sg, STICK, 50)
    held = s.belief
    s = pred.update(s, G0, BOOM, sg, True, 0.01)
    near_target = sg.subgoals[1] - 0.05 * JOINT_RANGE * STICK
    s = pred.update(s, near_target, np.zeros(4), sg, False, 0.01)
    assert (s.last_visited, s.target_index, s.held) == (1, 1, False)
    np.testing.assert_array_equal(s.belief, held)


def test_filter_idle_holds_belief():
    """Idle operator: no evidence and no switching in the filter either."""
    sg = three_subgoals()
    pred = TransitionDirectionPredictor(filter_params())
    s0 = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
    s1 = pred.update(s0, G0, np.full(4, 0.01), sg, False, 0.01)
    np.testing.assert_array_equal(s1.belief, s0.belief)


def test_near_radius_gives_full_likelihood():
    """Pose 0.01 of the boom range above g0, action +stick: g0 (within 0.02) gets cos = 1
    with near_radius = 0.02 and its plain cos = 0 (e^−4) without; g1 and g2 are unchanged."""
    sg = three_subgoals()
    q = G0 + 0.01 * JOINT_RANGE * BOOM
    cos1 = 0.3 / math.sqrt(0.3**2 + 0.01**2)  # g1 − q = 0.3 stick − 0.01 boom (normalised)
    expected = np.array([1.0, math.exp(4 * (cos1 - 1)), math.exp(-4.0)])
    near = TransitionDirectionPredictor(IntentParams(near_radius=0.02))
    np.testing.assert_allclose(near.likelihood(sg, q, STICK), expected, rtol=1e-12)
    plain = TransitionDirectionPredictor(IntentParams())
    np.testing.assert_allclose(
        plain.likelihood(sg, q, STICK), [math.exp(-4.0), *expected[1:]], rtol=1e-12
    )


def test_switch_margin_hysteresis():
    """Target g1 (after +stick); then a command that favours g2 by x = b2 − b1 (smoothing off):
    with a margin above x the target stays g1 (confidence b1), below x it switches."""
    sg = three_subgoals(t0=(0.0, 0.5, 0.5))
    u = np.array([0.0, 1.0, 0.4, 0.0])
    a_n = np.array(IntentParams().v_max) * u / JOINT_RANGE
    cos1, cos2 = (a_n[2], a_n[1]) / np.linalg.norm(a_n)
    lik = np.array([math.exp(4 * (cos1 - 1)), math.exp(4 * (cos2 - 1))])
    b1, b2 = lik / lik.sum()
    assert b2 > b1
    x = b2 - b1
    for margin, target, conf in ((x + 0.02, 1, b1), (x - 0.02, 2, b2)):
        pred = TransitionDirectionPredictor(IntentParams(smoothing_time=0.0, switch_margin=margin))
        s = pred.update(pred.initial_state(sg, 0), G0, STICK, sg, False, 0.01)
        assert s.target_index == 1
        s = pred.update(s, G0, u, sg, False, 0.01)
        assert s.target_index == target
        assert s.confidence == pytest.approx(conf, rel=1e-12)


def test_defaults_are_the_original_predictor():
    """The new parameters' defaults give bitwise the original update (TUNED's TASK_INTENT)."""
    from sc_drake.control.presets import TASK_INTENT

    sg = three_subgoals()
    explicit = replace_intent(
        TASK_INTENT, belief_update="smoothing", near_radius=0.0, switch_margin=0.0
    )
    rng = np.random.default_rng(3)
    a, b = TransitionDirectionPredictor(TASK_INTENT), TransitionDirectionPredictor(explicit)
    sa, sb = a.initial_state(sg), b.initial_state(sg)
    for _ in range(200):
        q = G0 + rng.uniform(-0.3, 0.3, 4) * JOINT_RANGE
        u = rng.uniform(-1, 1, 4)
        sa, sb = a.update(sa, q, u, sg, False, 0.02), b.update(sb, q, u, sg, False, 0.02)
        np.testing.assert_array_equal(sa.belief, sb.belief)
        assert sa.target_index == sb.target_index


def replace_intent(params: IntentParams, **kw) -> IntentParams:
    from dataclasses import replace

    return replace(params, **kw)


def test_presets_intent():
    """paper uses the goal filter (GOAL_INTENT, built on the direction filter PAPER_INTENT);
    tuned keeps TASK_INTENT exactly."""
    from sc_drake.control.presets import GOAL_INTENT, PAPER, PAPER_INTENT, TASK_INTENT, TUNED

    assert PAPER.intent == GOAL_INTENT and GOAL_INTENT.likelihood == "goal"
    assert (
        dataclasses.replace(
            GOAL_INTENT,
            likelihood="direction",
            near_radius=PAPER_INTENT.near_radius,
            proximity_sigma=PAPER_INTENT.proximity_sigma,
            goal_rationality=PAPER_INTENT.goal_rationality,
            arrival_rate=PAPER_INTENT.arrival_rate,
        )
        == PAPER_INTENT
    )

    assert PAPER_INTENT.belief_update == "filter"
    assert TUNED.intent == TASK_INTENT and TASK_INTENT.belief_update == "smoothing"


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"belief_update": "hmm"}, "belief_update"),
        ({"switch_rate": 0.0}, "switch_rate"),
        ({"switch_rate": math.inf}, "switch_rate"),
        ({"evidence_time": -1.0}, "evidence_time"),
        ({"near_radius": -0.01}, "near_radius"),
        ({"near_radius": math.nan}, "near_radius"),
        ({"switch_margin": 1.0}, "switch_margin"),
        ({"switch_margin": -0.1}, "switch_margin"),
        ({"release_restart": 0}, "release_restart"),
    ],
)
def test_new_params_validated(kw, match):
    """Out-of-range values of the new parameters raise, naming the parameter."""
    with pytest.raises(ValueError, match=match):
        IntentParams(**kw)


# --- the oracle (a diagnostic bound on prediction) -------------------------------------------


def test_intended_subgoal_nearest_in_range_units():
    """The subgoal nearest the operator's goal in range units (‖(λ − g) / range‖); -1 while
    the goal is unknown. Worked by hand: g1 and g2 are 0.3 of the range from g0 along the stick and
    the boom; a goal 0.2 of the range along the stick is 0.2 from g0 and 0.1 from g1."""
    sg = three_subgoals()
    inv = 1.0 / JOINT_RANGE
    assert intended_subgoal(sg, G0 + 0.2 * JOINT_RANGE * STICK, inv) == 1
    assert intended_subgoal(sg, G0 + 0.1 * JOINT_RANGE * STICK, inv) == 0
    assert intended_subgoal(sg, G0 + 0.25 * JOINT_RANGE * BOOM, inv) == 2
    # 0.16 of the range along the stick and 0.14 along the boom: 0.198 from g1, 0.213 from
    # g0, 0.226 from g2
    off = G0 + JOINT_RANGE * (0.16 * STICK + 0.14 * BOOM)
    assert intended_subgoal(sg, off, inv) == 1
    assert intended_subgoal(sg, np.full(4, np.nan), inv) == -1
    with pytest.raises(ValueError, match="shape"):
        intended_subgoal(sg, np.zeros(3), inv)


def test_oracle_replaces_the_target_at_full_confidence():
    """Pushing along +stick makes the predictor favour g1; an operator who intends g2 gets g2
    at confidence 1, and the predictor's bookkeeping (last visited) is kept."""
    sg = three_subgoals()
    oracle, pred = IntendedSubgoalOracle(), TransitionDirectionPredictor()
    s_o, s_p = oracle.initial_state(sg, 0), pred.initial_state(sg, 0)
    goal = sg.subgoals[2]
    for _ in range(50):
        s_o = oracle.update(s_o, G0, STICK, sg, False, 0.01, goal)
        s_p = pred.update(s_p, G0, STICK, sg, False, 0.01)
    assert s_p.target_index == 1
    assert s_o.target_index == 2 and s_o.confidence == 1.0
    np.testing.assert_array_equal(s_o.target, sg.subgoals[2])
    assert s_o.last_visited == s_p.last_visited == 0


def test_oracle_holds_its_own_target_and_keeps_the_predictor_without_a_goal():
    """Under hold the target is the oracle's earlier one (at confidence 1) even when the goal
    moves; with no goal yet the predictor's state comes through unchanged."""
    sg = three_subgoals()
    oracle, pred = IntendedSubgoalOracle(), TransitionDirectionPredictor()
    s = oracle.update(oracle.initial_state(sg, 0), G0, STICK, sg, False, 0.01, sg.subgoals[2])
    s = oracle.update(s, G0, STICK, sg, False, 0.01, sg.subgoals[2])
    held = oracle.update(s, G0, STICK, sg, True, 0.01, sg.subgoals[1])
    assert held.held and held.target_index == 2 and held.confidence == 1.0
    s0 = pred.initial_state(sg, 0)
    alone = pred.update(s0, G0, STICK, sg, False, 0.01)
    blind = oracle.update(s0, G0, STICK, sg, False, 0.01, np.full(4, np.nan))
    assert blind.target_index == alone.target_index
    assert blind.confidence == alone.confidence
    np.testing.assert_array_equal(blind.belief, alone.belief)


GOAL = IntentParams(belief_update="filter", likelihood="goal", goal_rationality=10.0)


def test_goal_likelihood_hand_values():
    """Candidates A (0.1 of the range along +boom) and B (0.1 along +stick); boom lever 0.55,
    dead band 0.1: V = 0.45 / 0.9 = 0.5, commanded boom rate 0.45 · 0.5 = 0.225 rad/s, i.e.
    0.225 / 1.74879754 = 0.12865983 per s of the normalised range; it shortens the way to A at
    that rate and to B not at all. β = 10, dt = 0.02: L_A = exp(10 · 0.12865983 · 0.02) =
    exp(0.02573197) = 1.02606591, L_B = 1. From the belief (0.5, 0.5) with A ↔ B as each
    other's successors (the switch step keeps 0.5, 0.5), the posterior on A is
    1 / (1 + exp(-0.02573197)) = 0.50643264."""
    q = np.array([0.0, 0.2, 1.2, 0.4])
    r = GOAL.joints.range_array
    sg = SubgoalSet(
        np.stack([q + 0.1 * r * BOOM, q + 0.1 * r * STICK]), np.array([[0.0, 1.0], [1.0, 0.0]])
    )
    pred = TransitionDirectionPredictor(GOAL)
    u = np.array([0.0, 0.55, 0.0, 0.0])
    np.testing.assert_allclose(pred.goal_likelihood(sg, q, u, 0.02), [1.02606591, 1.0], atol=1e-8)
    d = (sg.subgoals - q) / r
    b = pred._goal_filter(
        sg, np.array([0.5, 0.5]), u.tolist(), d.tolist(), np.abs(d).max(axis=1).tolist(), 0.02
    )
    np.testing.assert_allclose(b, [0.50643264, 0.49356736], atol=1e-8)
    # a lever inside the dead band commands nothing: no evidence, and away from any subgoal
    # the belief is held
    idle = pred._goal_filter(
        sg,
        np.array([0.7, 0.3]),
        (u * 0.15).tolist(),
        d.tolist(),
        np.abs(d).max(axis=1).tolist(),
        0.02,
    )
    np.testing.assert_array_equal(idle, [0.7, 0.3])


def test_arrival_hazard_moves_the_belief_on_by_hand():
    """Idle at subgoal A (within the reach radius) with belief (0.9, 0.1) on A and its
    successor B, arrival rate 2 /s, dt 0.02: a share 1 − exp(−0.04) = 0.03921056 of A's belief
    moves to B: (0.86471050, 0.13528950). Without the hazard the belief is held."""
    q = np.array([0.0, 0.2, 1.2, 0.4])
    r = GOAL.joints.range_array
    sg = SubgoalSet(np.stack([q, q + 0.3 * r * STICK]), np.array([[0.0, 1.0], [1.0, 0.0]]))
    for rate, want in ((2.0, [0.86471050, 0.13528950]), (0.0, [0.9, 0.1])):
        pred = TransitionDirectionPredictor(
            IntentParams(belief_update="filter", likelihood="goal", arrival_rate=rate)
        )
        d = (sg.subgoals - q) / r
        b = pred._goal_filter(
            sg, np.array([0.9, 0.1]), [0.0] * 4, d.tolist(), np.abs(d).max(axis=1).tolist(), 0.02
        )
        np.testing.assert_allclose(b, want, atol=1e-8)


def test_goal_filter_does_not_lock_on_the_subgoal_at_the_pose():
    """At subgoal A with the belief on A, a lever that heads to A's successor B moves the
    target to B within a second (the direction likelihood's near-radius lock gives A the full
    likelihood there); the ``"goal"`` model gives the candidate at the pose no credit."""
    q = np.array([0.0, 0.2, 1.2, 0.4])
    r = GOAL.joints.range_array
    sg = SubgoalSet(np.stack([q, q + 0.3 * r * STICK]), np.array([[0.0, 1.0], [1.0, 0.0]]))
    pred = TransitionDirectionPredictor(
        IntentParams(
            belief_update="filter", likelihood="goal", switch_margin=0.2, reach_radius=0.06
        )
    )
    s = pred.initial_state(sg, 0)
    s = dataclasses.replace(s, belief=np.array([0.95, 0.05]), target_index=0)
    for _ in range(50):  # 1 s of full stick lever at A
        s = pred.update(s, q, np.array([0.0, 0.0, 1.0, 0.0]), sg, False, 0.02)
    assert s.target_index == 1


def test_goal_likelihood_needs_the_filter():
    with pytest.raises(ValueError, match="needs belief_update 'filter'"):
        IntentParams(likelihood="goal")
    with pytest.raises(ValueError, match="IntentParams.likelihood"):
        IntentParams(likelihood="gaze")


def test_hold_release_moves_the_target_on_evidence_and_keeps_l_at_the_held_one():
    """With the departure ``hold_release``, a hold on A whose operator heads to B (full stick
    lever toward B) moves the target to B once B's belief exceeds A's by the margin, while the
    hold is still on; when the hold ends, L is A (the subgoal held), not B. Without it the
    target stays A for the whole hold (Remark 3)."""
    q = np.array([0.0, 0.2, 1.2, 0.4])
    r = GOAL.joints.range_array
    a = q + 0.03 * r * BOOM
    b = q + 0.3 * r * STICK
    sg = SubgoalSet(np.stack([a, b]), np.array([[0.0, 1.0], [1.0, 0.0]]))
    u = np.array([0.0, 0.0, 1.0, 0.0])
    for release, want in ((True, 1), (False, 0)):
        pred = TransitionDirectionPredictor(
            dataclasses.replace(GOAL, hold_release=release, switch_margin=0.2)
        )
        s = dataclasses.replace(pred.initial_state(sg, 1), belief=np.array([0.9, 0.1]))
        s = dataclasses.replace(s, target_index=0, previous_target_index=0)
        for _ in range(100):  # 2 s held
            s = pred.update(s, q, u, sg, True, 0.02)
        assert s.held and s.held_target == 0 and s.target_index == want
        s = pred.update(s, q, u, sg, False, 0.02)  # the hold ends
        assert s.last_visited == 0
    with pytest.raises(ValueError, match="hold_release needs"):
        IntentParams(hold_release=True)


def _goal_filter_arrays(pred, subgoals, belief, u_h, q, dt):
    """The ``"goal"`` filter in array form (numpy's ``einsum``, ``@`` and ``sum``): the form
    the plain-float one must reproduce bit for bit."""
    prm = pred.params
    d = (subgoals.subgoals - q) * pred._inv_range
    dist = np.abs(d).max(axis=1)
    t = pred._cached_switch(subgoals)
    fractions = pred._fractions(u_h.tolist())
    if not any(fractions):
        near = dist <= prm.reach_radius
        if prm.arrival_rate <= 0.0 or not near.any():
            return belief
        leave = np.where(near, (1.0 - np.exp(-prm.arrival_rate * dt)) * belief, 0.0)
        out = belief - leave + leave @ t
        return out / out.sum()
    c = pred._v_max * np.array(fractions) * pred._inv_range
    norm = np.sqrt(np.einsum("ij,ij->i", d, d))
    s = (d @ c) / np.maximum(norm, max(prm.reach_radius, 1e-12))
    eta = 1.0 - np.exp(-prm.switch_rate * dt)
    moved = (1.0 - eta) * belief + eta * (belief @ t)
    log_l = prm.goal_rationality * s * dt
    score = moved * np.exp(log_l - log_l.max())
    total = score.sum()
    return score / total if total > 0 else moved / moved.sum()


@pytest.mark.parametrize("k", [1, 2, 6, 9, 12])
def test_goal_filter_floats_are_the_array_form_bit_for_bit(k):
    """The plain-float ``"goal"`` filter (per-tick arithmetic on 4-vectors) gives the numbers
    of its array form exactly, on random sets, poses, levers and beliefs."""
    rng = np.random.default_rng(k)
    prm = dataclasses.replace(GOAL, arrival_rate=1.0, reach_radius=0.06)
    pred = TransitionDirectionPredictor(prm)
    r = prm.joints.range_array
    for _ in range(300):
        q = rng.uniform(-1.0, 1.0, 4)
        sg = SubgoalSet(
            q + rng.normal(size=(k, 4)) * r * 10.0 ** rng.uniform(-2.5, 0.0),
            rng.dirichlet(np.ones(k), size=k),
        )
        belief = rng.dirichlet(np.ones(k))
        u = rng.uniform(-1.0, 1.0, 4) * rng.choice([0.05, 1.0])
        d, dist = pred._offsets(sg, q.tolist())
        got = pred._goal_filter(sg, belief, u.tolist(), d, dist, 0.02)
        want = _goal_filter_arrays(pred, sg, belief, u, q, 0.02)
        assert got.tobytes() == want.tobytes()
