"""Tests of sc_drake.control.adjust: Algorithm 2, SWAI (eq. 16), update (eq. 18), Remark 3."""

import numpy as np
import pytest

from sc_drake.control.adjust import SubgoalAdjusterCore
from sc_drake.control.dsc import DscBlenderCore
from sc_drake.control.intent import TransitionDirectionPredictor
from sc_drake.control.params import DEFAULT_V_MAX, AdjustParams, BlendParams
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.cylinders import JOINT_RANGE, JOINT_UPPER

DT = 0.01
V_MAX = np.array(DEFAULT_V_MAX)
G0 = np.array([0.0, 0.1, 1.2, 0.3])
STICK = np.array([0.0, 0.0, 1.0, 0.0])
BOOM = np.array([0.0, 1.0, 0.0, 0.0])
U = np.array([0.2, -0.3, 0.1, 0.4])


def subgoal_set() -> SubgoalSet:
    """g0; g1 = g0 + 0.3 range along the stick; g2 = g1 + 0.3 range along the boom."""
    g1 = G0 + 0.3 * JOINT_RANGE * STICK
    g2 = g1 + 0.3 * JOINT_RANGE * BOOM
    t = np.array([[0.05, 0.9, 0.05], [0.05, 0.05, 0.9], [0.9, 0.05, 0.05]])
    return SubgoalSet(np.stack([G0, g1, g2]), t)


def inside_g1(sg: SubgoalSet) -> np.ndarray:
    """A pose inside g1's AEHR (half-edge 0.1 along the stick) but not at g1 (tol 0.02)."""
    return sg.subgoals[1] - 0.05 * JOINT_RANGE * STICK


def run(core, state, q, u, ticks, target=1, last=0):
    for _ in range(ticks):
        state = core.update(state, q, u, target, last, DT)
    return state


def test_constant_action_shifts_target_by_beta_a_T():
    """Eqs. 16–18: a constant action inside the AEHR for T s moves the target by β a T."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore(AdjustParams(beta=0.1))
    s = run(core, core.initial_state(sg), inside_g1(sg), U, 100)  # T = 1 s
    assert s.in_aehr and s.index == 1
    np.testing.assert_allclose(s.rho, 0.1 * V_MAX * U * 1.0, atol=1e-12)
    np.testing.assert_array_equal(s.subgoals.subgoals, sg.subgoals)  # not applied yet
    outside = sg.subgoals[1] - 0.2 * JOINT_RANGE * STICK
    s = core.update(s, outside, U, 1, 0, DT)  # leaves the AEHR: eq. 18
    assert not s.in_aehr and s.num_updates == 1
    expected = sg.subgoals[1] + 0.1 * V_MAX * U * 1.0
    np.testing.assert_allclose(s.subgoals.subgoals[1], expected, atol=1e-12)
    np.testing.assert_allclose(s.last_shift, 0.1 * V_MAX * U, atol=1e-12)


def test_only_target_moves():
    """Eq. 18 changes the target subgoal λ_k only."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = run(core, core.initial_state(sg), inside_g1(sg), U, 30)
    s = core.update(s, G0, U, 1, 0, DT)
    new = s.subgoals.subgoals
    np.testing.assert_array_equal(new[[0, 2]], sg.subgoals[[0, 2]])
    assert np.any(new[1] != sg.subgoals[1])


def test_no_shift_outside_aehr():
    """Acting outside the AEHR encodes nothing and never raises hold."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = core.initial_state(sg)
    q = sg.subgoals[1] - 0.15 * JOINT_RANGE * STICK
    for _ in range(200):
        s = core.update(s, q, U, 1, 0, DT)
        assert not s.in_aehr
    assert s.subgoals is sg and s.num_updates == 0


def test_no_shift_once_target_reached():
    """At G (X = G) the indicator is 0: no shift, and the reached subgoal is not re-armed."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = core.initial_state(sg)
    for _ in range(100):
        s = core.update(s, sg.subgoals[1], U, 1, 0, DT)
        assert not s.in_aehr
    np.testing.assert_array_equal(s.subgoals.subgoals, sg.subgoals)
    assert s.released == 1


def test_shift_stops_when_target_reached():
    """Integrating for 0.5 s and then reaching G applies exactly β a · 0.5 s."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore(AdjustParams(beta=0.2))
    s = run(core, core.initial_state(sg), inside_g1(sg), U, 50)
    at_goal = sg.subgoals[1] + 0.01 * JOINT_RANGE  # within the 0.02 reach tolerance
    s = core.update(s, at_goal, U, 1, 0, DT)
    s = run(core, s, at_goal, U, 50)
    np.testing.assert_allclose(s.subgoals.subgoals[1] - sg.subgoals[1], 0.2 * V_MAX * U * 0.5)
    assert s.num_updates == 1


def test_hold_flag_and_frozen_box():
    """S is raised inside the AEHR; the box is frozen while S even if the target input changes."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = core.update(core.initial_state(sg), inside_g1(sg), U, 1, 0, DT)
    lo, hi = s.box_lo.copy(), s.box_hi.copy()
    assert s.in_aehr
    s = core.update(s, inside_g1(sg), U, 2, 1, DT)
    assert s.in_aehr and s.index == 1
    np.testing.assert_array_equal(s.box_lo, lo)
    np.testing.assert_array_equal(s.box_hi, hi)


def test_box_follows_prediction_outside():
    """Outside the AEHR the box is rebuilt around the current target; unknown L gives NaN."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = core.update(core.initial_state(sg), G0, U, 1, 0, DT)
    np.testing.assert_allclose(0.5 * (s.box_lo + s.box_hi), sg.subgoals[1])
    s = core.update(s, G0, U, 2, 1, DT)
    np.testing.assert_allclose(0.5 * (s.box_lo + s.box_hi), sg.subgoals[2])
    s = core.update(s, G0, U, 2, -1, DT)
    assert np.all(np.isnan(s.box_lo)) and not s.in_aehr
    s = core.update(s, sg.subgoals[2], U, 2, 2, DT)  # target == last visited: no AEHR
    assert not s.in_aehr


def test_release_guard_clears_on_new_target():
    """The released subgoal is re-armed only after the target input has changed."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore()
    s = run(core, core.initial_state(sg), inside_g1(sg), U, 5)
    s = core.update(s, sg.subgoals[1], U, 1, 0, DT)  # reach G
    s = core.update(s, inside_g1(sg), U, 1, 0, DT)
    assert not s.in_aehr and s.released == 1
    s = core.update(s, G0, U, 2, 1, DT)
    assert s.released == -1
    s = core.update(s, inside_g1(sg), U, 1, 0, DT)
    assert s.in_aehr


def test_adjusted_subgoal_clipped_to_joint_space():
    """A shift beyond a joint limit is clipped to Ω."""
    g1 = G0.copy()
    g1[1] = JOINT_UPPER[1] - 0.001
    sg = SubgoalSet(np.stack([G0 - 0.3 * JOINT_RANGE * BOOM, g1]), np.array([[0, 1.0], [1.0, 0]]))
    core = SubgoalAdjusterCore(AdjustParams(beta=1.0))
    q = g1 - 0.025 * JOINT_RANGE * BOOM
    s = run(core, core.initial_state(sg), q, BOOM, 100, target=1, last=0)
    s = core.update(s, G0 - 0.3 * JOINT_RANGE * BOOM, BOOM, 1, 0, DT)
    assert s.subgoals.subgoals[1, 1] == JOINT_UPPER[1]


@pytest.mark.parametrize(
    ("u", "expected_fraction"),
    [
        (STICK, 0.0),  # straight toward G (inside_g1 is below g1 along the stick): dropped
        (-STICK, 1.0),  # opposing the closed-loop direction: kept
        (BOOM, 1.0),  # orthogonal: kept
    ],
)
def test_deviation_swai_variant(u, expected_fraction):
    """swai_mode='deviation' integrates only the non-approach part of the action."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore(AdjustParams(beta=0.1, swai_mode="deviation"))
    s = run(core, core.initial_state(sg), inside_g1(sg), u, 20)
    np.testing.assert_allclose(s.rho, expected_fraction * 0.1 * V_MAX * u * 0.2, atol=1e-12)


def test_faithful_swai_integrates_approach():
    """The faithful form (default) integrates the approach toward G as well."""
    sg = subgoal_set()
    core = SubgoalAdjusterCore(AdjustParams(beta=0.1))
    s = run(core, core.initial_state(sg), inside_g1(sg), STICK, 20)
    np.testing.assert_allclose(s.rho, 0.1 * V_MAX * STICK * 0.2, atol=1e-12)


@pytest.mark.parametrize(
    ("q", "target", "last", "match"),
    [
        (np.array([np.nan, 0, 1, 0]), 1, 0, "q"),
        (np.zeros(3), 1, 0, "q"),
        (G0, 3, 0, "target_index"),
        (G0, 1.5, 0, "target_index"),
        (G0, 1, -2, "last_visited"),
    ],
)
def test_bad_input(q, target, last, match):
    """NaN state, wrong sizes and invalid indices raise clear errors."""
    core = SubgoalAdjusterCore()
    with pytest.raises(ValueError, match=match):
        core.update(core.initial_state(subgoal_set()), q, U, target, last, DT)


def test_empty_subgoal_set_rejected():
    """The adjuster cannot start from an empty subgoal set."""
    with pytest.raises(ValueError, match="empty"):
        SubgoalAdjusterCore().initial_state(SubgoalSet.from_any(np.zeros((0, 4)), np.zeros((0, 0))))


def test_remark3_closed_loop():
    """Remark 3 in a kinematic closed loop: while the adjuster holds, the predicted target and
    p* stay constant (p* = p_hold < 0.5); on release the predictor's L becomes that target."""
    sg = subgoal_set()
    pred = TransitionDirectionPredictor()
    blender = DscBlenderCore(BlendParams(p_hold=0.3))
    adj = SubgoalAdjusterCore(AdjustParams(beta=0.1))
    ps, bs, ads = pred.initial_state(sg, 0), blender.initial_state(), adj.initial_state(sg)
    q = G0.copy()
    goal = 1
    rng = np.random.default_rng(0)
    episodes, current = [], None
    for _ in range(1500):
        err = sg.subgoals[goal] - q
        if np.max(np.abs(err) / JOINT_RANGE) < 0.015:
            goal = (goal + 1) % 3
        u_h = np.clip(3.0 * err / V_MAX + 0.05 * rng.standard_normal(4), -1, 1)
        hold = ads.in_aehr
        ps_new = pred.update(ps, q, u_h, ads.subgoals, hold, DT)
        bs = blender.update(bs, u_h, q, ps.target, ps.confidence, hold, DT)
        ads_new = adj.update(ads, q, u_h, ps.target_index, ps.last_visited, DT)
        if hold:
            if current is None:
                current = []
                episodes.append(current)
            current.append((ps_new.target_index, ps_new.confidence, bs.p, ads.index))
        elif current is not None:
            assert ps_new.last_visited == current[0][3]  # L <- G on release
            current = None
        ps, ads = ps_new, ads_new
        q = q + V_MAX * bs.u_b * DT
    assert len(episodes) >= 3
    for ep in episodes:
        assert len({e[0] for e in ep}) == 1 and len({e[1] for e in ep}) == 1
        assert {e[2] for e in ep} == {0.3}
        assert ep[0][0] == ep[0][3]  # the held target is the AEHR's subgoal


def test_core_box_matches_aehr_box():
    """The state machine's box is the AEHR of hstf.aehr_box (eqs. 14–15, 17)."""
    from sc_drake.control.hstf import aehr_box

    sg = subgoal_set()
    prm = AdjustParams()
    lo, hi = SubgoalAdjusterCore(prm).box(sg.subgoals[2], sg.subgoals[1])
    lo2, hi2 = aehr_box(sg.subgoals[2], sg.subgoals[1], prm)
    np.testing.assert_array_equal(lo, lo2)
    np.testing.assert_array_equal(hi, hi2)


def test_release_on_retarget_ends_the_visit_with_eq18():
    """The adjuster's half of the hold-release departure: inside g1's AEHR, a target input
    that moves on to g2 ends the visit (eq. 18 with ρ = β a T, S ← False); without the
    departure the visit goes on (Algorithm 2 ends it only on leaving the box or reaching G)."""
    sg = subgoal_set()
    q = inside_g1(sg)
    for release, in_aehr in ((True, False), (False, True)):
        core = SubgoalAdjusterCore(AdjustParams(beta=0.1, release_on_retarget=release))
        s = run(core, core.initial_state(sg), q, U, 50)  # 0.5 s inside, target g1
        s = core.update(s, q, U, 2, 0, DT)  # the target moves on to g2
        assert s.in_aehr is in_aehr
        if release:
            np.testing.assert_allclose(
                s.subgoals.subgoals[1], sg.subgoals[1] + 0.1 * V_MAX * U * 0.5, atol=1e-12
            )
