"""Tests of sc_drake.control.intent: the transition × action-direction intent predictor."""

import math

import numpy as np
import pytest

from sc_drake.control.intent import (
    IntentModel,
    IntentState,
    IntentStateLike,
    TransitionDirectionPredictor,
)
from sc_drake.control.params import IntentParams
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.cylinders import JOINT_RANGE

E4 = math.exp(-4.0)  # = 0.01831564, the direction likelihood at cos θ = 0 with κ_d = 4
G0 = np.array([0.0, 0.1, 1.2, 0.3])
STICK = np.array([0.0, 0.0, 1.0, 0.0])
BOOM = np.array([0.0, 1.0, 0.0, 0.0])


def three_subgoals(t0=(0.0, 0.5, 0.5)) -> SubgoalSet:
    """g1 along +stick and g2 along +boom from g0, each 0.3 of the range away."""
    g = np.stack([G0, G0 + 0.3 * JOINT_RANGE * STICK, G0 + 0.3 * JOINT_RANGE * BOOM])
    t = np.array([t0, [0.1, 0.1, 0.8], [0.8, 0.1, 0.1]])
    return SubgoalSet(g, t)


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
    sg = three_subgoals()
    pred = TransitionDirectionPredictor()
    s = pred.initial_state(sg, 0)
    for _ in range(100):
        s = pred.update(s, G0, BOOM, sg, False, 0.01)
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
    s = pred.initial_state(sg, 0)
    for _ in range(50):
        s = pred.update(s, G0, STICK, sg, False, 0.01)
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
