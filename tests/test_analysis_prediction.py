"""Tests of sc_drake.task.metrics.target_changes and assistance_shares on hand-made logs."""

import numpy as np
import pytest

from sc_drake.task.metrics import assistance_shares, prediction_measures, target_changes


def test_changes_counted_per_cycle():
    """Targets 0 0 1 1 2 | 2 0 0 | 0 1 (cycles 0, 1, then after the last of 2 cycles): cycle 0
    has 2 changes (0→1, 1→2), cycle 1 has 1 (2→0), the tail 1 (0→1), total 4."""
    k = np.array([0, 0, 1, 1, 2, 2, 0, 0, 0, 1], float)
    c = np.array([0, 0, 0, 0, 0, 1, 1, 1, 2, 2], float)
    ch = target_changes(k, c)
    assert ch.total == 4
    assert ch.n_cycles == 2
    np.testing.assert_array_equal(ch.per_cycle, [2, 1])
    assert ch.mean_per_cycle == 2.0
    assert ch.max_per_cycle == 2


def test_change_at_a_cycle_boundary_belongs_to_the_new_cycle():
    """The tick that changes is the one counted: a change on the first tick of cycle 1 is
    cycle 1's, not cycle 0's."""
    ch = target_changes(np.array([[3], [3], [4], [4], [4]]), np.array([[0], [0], [1], [1], [2]]))
    np.testing.assert_array_equal(ch.per_cycle, [0, 1])
    assert (ch.total, ch.n_cycles) == (1, 2)


def test_no_finished_cycle_is_one_cycle_in_progress():
    """A log in which the operator finished no cycle: its changes are one cycle's."""
    ch = target_changes(np.array([1, 2, 1, 1, 0]), np.zeros(5))
    assert (ch.total, ch.n_cycles, ch.max_per_cycle) == (3, 1, 3)


def test_constant_target_never_changes():
    """The first tick is never a change, so a constant target gives 0 everywhere."""
    ch = target_changes(np.full(6, 2), np.array([0, 0, 1, 1, 2, 3]))
    assert ch.total == 0 and ch.n_cycles == 3
    np.testing.assert_array_equal(ch.per_cycle, [0, 0, 0])


def test_bad_logs():
    """Different lengths and an empty log raise."""
    with pytest.raises(ValueError, match="ticks"):
        target_changes(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="empty"):
        target_changes(np.zeros(0), np.zeros(0))


def test_assistance_shares_target_match_hand_value():
    """Two subgoals at 0 and at 0.5 of every range; intended goals nearest to subgoals 0, 0,
    1, 1, then none (NaN, left out); p* 0 on the first tick; predicted 0, 1, 1, 0. Active ticks
    with a goal: 1 (predicted 1, intended 0), 2 (1, 1), 3 (0, 1): 1 match of 3."""
    from sc_drake.machine.cylinders import JOINT_RANGE

    g = np.stack([np.zeros(4), 0.5 * JOINT_RANGE])
    intended = np.stack([g[0] + 0.01, g[0], g[1], g[1] - 0.01, np.full(4, np.nan)])
    logs = {
        "blend_weight": (None, np.array([[0.0], [0.5], [0.5], [0.8], [0.8]])),
        "target_index": (None, np.array([[0.0], [1.0], [1.0], [0.0], [0.0]])),
        "operator_intended_target": (None, intended),
    }
    sh = assistance_shares(logs, g)
    assert (sh.n_samples, sh.n_active) == (4, 3)
    assert sh.active == pytest.approx(0.75)
    assert sh.target_match == pytest.approx(1 / 3)


@pytest.mark.slow
def test_closed_loop_log_is_the_pure_filter_and_changes_are_counted():
    """One novice, 2 cycles of bsc with the paper preset (the forward filter): replaying the
    pure predictor over the logged pose and command reproduces the logged target of every tick
    (the log at t_i holds the output of the update at t_i − dt, which read the signals logged at
    t_i − dt), and target_changes counts exactly the ticks where that target changed."""
    from sc_drake.control.intent import TransitionDirectionPredictor
    from sc_drake.control.presets import PAPER
    from sc_drake.control.subgoals import SubgoalSet
    from sc_drake.operators.params import SKILLED, novice
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.sim.scenario import Scenario
    from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial

    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 7, 3))
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    trial = run_trial(Scenario(mode="bsc"), TrialSpec(novice(1), 5, 2), model)
    t, k = trial.logs["target_index"]
    _, x = trial.logs["state"]
    _, u = trial.logs["operator_command"]
    _, cycle = trial.logs["operator_cycle"]
    dt = float(t[1] - t[0])
    sg = SubgoalSet.from_any(model)
    pred = TransitionDirectionPredictor(PAPER.intent)
    s = pred.initial_state(sg)
    replayed = np.empty(len(t), int)
    for i in range(len(t)):
        replayed[i] = s.target_index
        s = pred.update(s, x[i, :4], u[i], sg, False, dt)
    np.testing.assert_array_equal(replayed, k[:, 0].astype(int))
    ch = target_changes(k, cycle)
    assert ch.total == int(np.count_nonzero(np.diff(replayed)))
    assert ch.n_cycles == 2 and ch.per_cycle.sum() <= ch.total


def test_prediction_measures_hand_values():
    """Three subgoals A = 0, B = 0.5 and C = 1.0 of every joint's range (from the lower limit
    0 here), ticks 0.1 s apart. The operator intends A for ticks 0–3, then B for ticks 4–9;
    it first moves a lever (|u| ≥ 0.3) toward B on tick 6. The target is A on ticks 0–7
    (still A after the change: lag), C on tick 8 (wrong) and B on tick 9; p* > 0 everywhere.
    By hand: match = ticks 0–3 and 9 = 5 of 10; while a lever moves (ticks 1, 6–9): ticks 1
    and 9 match, 2 of 5; the lag runs from tick 6 (first motion) to tick 9 (first match), 0.3
    s; misses: ticks 4–7 lag (4 of 10), tick 8 wrong (1 of 10); one change."""
    from sc_drake.machine.cylinders import JOINT_RANGE

    sg = np.stack([np.zeros(4), 0.5 * JOINT_RANGE, 1.0 * JOINT_RANGE])
    t = 0.1 * np.arange(10)
    intended = np.stack([sg[0]] * 4 + [sg[1]] * 6)
    target = np.array([0, 0, 0, 0, 0, 0, 0, 0, 2, 1], float)[:, None]
    u = np.zeros((10, 4))
    u[1, 0] = 0.4
    u[6:, 1] = 0.5
    logs = {
        "blend_weight": (t, np.full((10, 1), 0.8)),
        "target_index": (t, target),
        "operator_intended_target": (t, intended),
        "operator_command": (t, u),
    }
    m = prediction_measures(logs, sg)
    assert m.match == pytest.approx(0.5)
    assert m.moving_match == pytest.approx(0.4)
    assert m.median_lag == pytest.approx(0.3)
    assert m.misses == pytest.approx(
        {"hold": 0.0, "lag": 0.4, "early": 0.0, "tie": 0.0, "wrong": 0.1}
    )
    assert m.n_changes == 1
    # a hold over ticks 4-5 turns those misses into hold misses
    logs["hold"] = (t, np.array([0, 0, 0, 0, 1, 1, 0, 0, 0, 0], float)[:, None])
    m = prediction_measures(logs, sg)
    assert m.misses["hold"] == pytest.approx(0.2) and m.misses["lag"] == pytest.approx(0.2)
