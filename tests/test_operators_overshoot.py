"""Tests of two operator behaviours: slowing down after an overshoot
(``overshoot_slowdown``) and pushing on once the corrections are spent
(``persist_after_corrections``)."""

import numpy as np
import pytest
from test_operators_human import _in_a_phase, run

from sc_drake.operators.motor import slow_levers
from sc_drake.operators.params import novice, with_overrides
from sc_drake.operators.plan import PHASES


def test_slow_levers_keeps_the_share_of_the_deflection_beyond_the_dead_band():
    """dead band 0.1: 0.6 at 0.5 -> 0.1 + 0.5 * 0.5 = 0.35; -0.6 -> -0.35; 0.05 (inside the
    dead band) and a factor of 1 leave the lever as it is."""
    out = slow_levers([0.6, -0.6, 0.05, 0.8], [0.5, 0.5, 0.5, 1.0], 0.1)
    assert out == pytest.approx([0.35, -0.35, 0.05, 0.8])
    assert slow_levers([1.0, -1.0, 0.0, 0.3], [0.25] * 4, 0.1) == pytest.approx(
        [0.325, -0.325, 0.0, 0.15]
    )


def test_a_lever_taken_up_the_other_way_has_overshot():
    """Taking the swing up toward +, then again toward + (no overshoot), then toward −
    (overshot) halves its factor once; the boom taken up once is not slowed."""
    op, st, _, _ = _in_a_phase(novice(2))
    assert st.slowdown == (1.0, 1.0, 1.0, 1.0)
    op._note_overshoots(st, 1.0, {0, 1}, [0.2, -0.1, 0.0, 0.0])
    op._note_overshoots(st, 2.0, {0}, [0.1, 0.0, 0.0, 0.0])
    assert st.slowdown == (1.0, 1.0, 1.0, 1.0)
    op._note_overshoots(st, 3.0, {0}, [-0.05, 0.0, 0.0, 0.0])
    assert st.slowdown == (0.5, 1.0, 1.0, 1.0)
    op._note_overshoots(st, 4.0, {0}, [0.03, 0.0, 0.0, 0.0])
    assert st.slowdown == (0.25, 1.0, 1.0, 1.0)
    assert st.drive_sign == (1.0, -1.0, 0.0, 0.0)
    # the machine seen moving by itself since the swing was last taken up: it may have
    # carried the joint past the goal, so the reversal does not slow the lever
    st.machine_moved_at = 4.5
    op._note_overshoots(st, 5.0, {0}, [-0.02, 0.0, 0.0, 0.0])
    assert st.slowdown == (0.25, 1.0, 1.0, 1.0)
    op._note_overshoots(st, 6.0, {0}, [0.01, 0.0, 0.0, 0.0])
    assert st.slowdown == (0.125, 1.0, 1.0, 1.0)


def _overshooting_novice(seed, slowdown):
    """A one-lever novice with a bang-bang lever (γ 0.5), a 0.3 s lever revision period and a
    0.2 s perception delay: its joints overshoot their goals."""
    return with_overrides(
        novice(seed),
        lever_gamma=0.5,
        intermittent_period=0.3,
        reversal_pause=0.5,
        max_active_joints=1,
        deadband_compensation=0.35,
        neuromuscular_lag=0.17,
        perception_delay=0.2,
        overshoot_slowdown=slowdown,
    )


@pytest.mark.parametrize("seed", [1, 7])
def test_an_overshooting_novice_that_slows_down_finishes_its_phases(seed):
    """Against the stand-in machine, the novice above abandons a phase by timeout in two
    cycles when it never slows down (``overshoot_slowdown`` = 1); slowing down after each
    overshoot, it finishes every phase."""

    def phases(res):
        return [p for c in res.records for p in c.phases]

    off = run(_overshooting_novice(seed, 1.0), seed, cycles=2, t_max=300.0)
    on = run(_overshooting_novice(seed, 0.5), seed, cycles=2, t_max=300.0)
    assert any(p.outcome == "timeout" for p in phases(off))
    assert len(on.records) == 2
    assert not any(p.outcome == "timeout" for p in phases(on))


def _stalled_with_corrections_spent(skill):
    """The patience rule on an operator at the home pose, its goal 0.3 rad of swing away and
    no progress for 20 s, its corrections spent and never having seen the machine move by
    itself: it may not accept (it covered nothing). Returns (corrections, plan pending)."""
    op, st, view, q0 = _in_a_phase(skill)
    st.target = st.own_target = q0 + np.array([0.3, 0.0, 0.0, 0.0])
    q_seen = tuple(q0.tolist())
    st.initial_distance = st.best_distance = op._distance(st, q_seen)
    t = st.phase_start + 20.0
    st.last_progress = st.phase_start
    st.react_until = st.motion_from = st.phase_start
    st.plan_pending = False
    st.corrections = skill.max_corrections
    op._check_progress(st, t, q_seen, view, None)
    return st.corrections, st.plan_pending, st.phase


def test_corrections_spent_the_operator_keeps_its_levers_on_the_goal():
    """With ``persist_after_corrections`` (the default) the stall neither accepts nor
    re-plans (no new plan, the same corrections, the same phase); without it the operator
    re-plans, releasing its levers for a reaction time."""
    skill = novice(2)
    corrections, pending, phase = _stalled_with_corrections_spent(skill)
    assert (corrections, pending, phase) == (skill.max_corrections, False, 0)
    off = with_overrides(skill, persist_after_corrections=False)
    corrections, pending, phase = _stalled_with_corrections_spent(off)
    assert (corrections, pending, phase) == (skill.max_corrections + 1, True, 0)


def test_the_new_values_are_validated():
    with pytest.raises(ValueError, match="overshoot_slowdown"):
        with_overrides(novice(3), overshoot_slowdown=0.0)
    with pytest.raises(ValueError, match="overshoot_slowdown"):
        with_overrides(novice(3), overshoot_slowdown=1.5)


def test_a_lever_the_machine_holds_back_is_no_longer_slowed():
    """A swing lever pushed at 0.8 through the whole response window while the swing stands
    still is held back by the machine: its slowdown returns to 1 (the boom's stays)."""
    op, st, _, q0 = _in_a_phase(novice(2))
    st.slowdown = (0.25, 0.5, 1.0, 1.0)
    window = [(0.8, 0.0, 0.0, 0.0)] * len(op._window_rows[0])
    effects = op.lever_model.effects(window)
    op._watch_hold(st, window, tuple(q0.tolist()), (0.0, 0.0, 0.0, 0.0), effects)
    assert st.held_mask[0] and not st.held_mask[1]
    assert st.slowdown == (1.0, 0.5, 1.0, 1.0)


def _at_the_dump(skill, q_seen, load, entry=1.0):
    """Whether an operator in its dump phase, its own dump pose over the truck at swing 1.75
    (edge tilt -0.83 rad), takes the dump as done at ``q_seen`` with ``load`` (kg) left
    of ``entry``."""
    op, st, _, _ = _in_a_phase(skill)
    st.phase = PHASES.index("dump")
    st.target = st.own_target = np.array([1.75, 0.62, 0.7, 0.75])
    st.dump_entry_load = entry
    return op._emptied_over_truck(st, tuple(q_seen), load)


def test_a_dump_is_done_once_the_bucket_is_empty_over_the_truck():
    """Over the truck bed (swing 1.55: edge at y 0.72 m, inside 0.46-0.74), opened to the
    dump tilt (bucket 0.6: tilt -0.85) and empty: done, short of the own dump pose. Not with
    load left (more than 5 % of the entry load), not curled (bucket 1.9: tilt -2.15), not over
    the trench (swing 0), not with an unobserved load (now or at the dump's start), and not
    with ``dump_when_emptied`` off."""
    skill = novice(2)
    over_open = (1.55, 0.61, 0.86, 0.6)
    assert _at_the_dump(skill, over_open, 0.0)
    assert _at_the_dump(skill, over_open, 0.04)  # 4 % of the entry load
    assert not _at_the_dump(skill, over_open, 0.2)
    assert not _at_the_dump(skill, (1.55, 0.61, 0.86, 1.9), 0.0)
    assert not _at_the_dump(skill, (0.0, 0.61, 0.86, 0.6), 0.0)
    assert not _at_the_dump(skill, over_open, None)
    assert not _at_the_dump(skill, over_open, 0.0, entry=float("nan"))
    assert not _at_the_dump(with_overrides(skill, dump_when_emptied=False), over_open, 0.0)
