"""Tests of the synthetic demonstrations and of the scoring (sc_drake.identification.synthetic)."""

import numpy as np
import pytest

from sc_drake.identification.synthetic import (
    EXCAVATOR_SUBGOALS,
    SyntheticDemoParams,
    generate_demo,
    normalized_distances,
    score_subgoals,
)
from sc_drake.machine.conventions import NOMINAL_RATES
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER


def _planned_targets(demo):
    c, k = demo.cycle_waypoints.shape[0] - 1, demo.subgoals.shape[0]
    rows = [demo.cycle_waypoints[i, j] for i in range(c) for j in range(k)]
    return np.array(rows + [demo.cycle_waypoints[c, 0]])


def test_seeded_and_deterministic():
    """The same seed gives the same demonstration; another seed a different one."""
    a, b, c = generate_demo(seed=4), generate_demo(seed=4), generate_demo(seed=5)
    np.testing.assert_array_equal(a.log.commands, b.log.commands)
    np.testing.assert_array_equal(a.log.states, b.log.states)
    assert a.log.n_samples != c.log.n_samples or not np.array_equal(a.log.states, c.log.states)


def test_states_integrate_v_max_times_command():
    """Commands are joint velocity over v_max: x[k+1] - x[k] = dt v_max u[k], |u| <= 1."""
    demo = generate_demo(seed=1)
    log = demo.log
    dt = 1.0 / 50.0
    np.testing.assert_allclose(
        np.diff(log.states, axis=0), dt * log.commands[:-1] * NOMINAL_RATES, atol=1e-12
    )
    assert np.max(np.abs(log.commands)) <= 1.0
    np.testing.assert_allclose(np.diff(log.t), dt)


def test_known_subgoals_cycles_and_limits():
    """3 cycles of the 7 excavator subgoals within joint limits, the demo ending at subgoal 0."""
    demo = generate_demo(seed=2)
    np.testing.assert_array_equal(demo.subgoals, EXCAVATOR_SUBGOALS)
    assert demo.subgoals.shape == (7, 4)
    assert np.all(demo.subgoals >= JOINT_LOWER) and np.all(demo.subgoals <= JOINT_UPPER)
    np.testing.assert_array_equal(demo.visit_labels, list(range(7)) * 3 + [0])
    assert np.all(demo.cycle_waypoints >= JOINT_LOWER - 1e-12)
    jitter = demo.cycle_waypoints - demo.subgoals[None]
    assert 0.005 < np.std(jitter) < 0.06  # waypoints jittered per cycle (std 0.03 rad)


def test_noise_free_moves_land_on_the_waypoints():
    """Without noise or taps each pause starts at its waypoint (joints below min_move stay)."""
    params = SyntheticDemoParams(command_noise_std=0.0, tap_probability=0.0)
    demo = generate_demo(params, seed=3)
    err = np.abs(demo.log.states[demo.arrival_index] - _planned_targets(demo))
    assert np.max(err) <= params.min_move + 1e-9
    pauses = [
        demo.log.commands[a:d]
        for a, d in zip(demo.arrival_index, demo.departure_index, strict=True)
    ]
    assert all(np.all(p == 0.0) for p in pauses)


def test_joint_starts_are_uncoordinated_and_pauses_vary():
    """Within a move the joints start at different samples; pause lengths vary."""
    params = SyntheticDemoParams(command_noise_std=0.0, tap_probability=0.0)
    demo = generate_demo(params, seed=6)
    u = demo.log.commands
    spreads = []
    for d, a in zip(demo.departure_index[:-1], demo.arrival_index[1:], strict=True):
        seg = u[d:a]
        starts = [int(np.argmax(seg[:, j] != 0)) for j in range(4) if np.any(seg[:, j] != 0)]
        if len(starts) > 1:
            spreads.append(max(starts) - min(starts))
    assert max(spreads) >= 3
    lengths = demo.departure_index - demo.arrival_index
    assert np.ptp(lengths[:-1]) >= 10


def test_taps_and_noise_are_present_by_default():
    """Default demos have noisy commands during pauses and some corrective taps."""
    demo = generate_demo(seed=0)
    pauses = np.concatenate(
        [
            demo.log.commands[a:d]
            for a, d in zip(demo.arrival_index, demo.departure_index, strict=True)
        ]
    )
    assert 0.02 < np.median(np.abs(pauses)) / 0.6745 < 0.04  # robust noise std ≈ 0.03
    assert np.max(np.abs(pauses)) > 0.15  # at least one tap (amplitude 0.1–0.25)


def test_any_m_works():
    """A 2-D task with given waypoints and rates generates a valid log with default names."""
    params = SyntheticDemoParams(
        waypoints=((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)), v_max=(1.0, 0.5)
    )
    demo = generate_demo(params, seed=0)
    assert demo.log.m == 2 and demo.log.command_names == ("u_0", "u_1")
    assert demo.subgoals.shape == (4, 2)


def test_scoring_by_hand():
    """Found / redundant / missed under the one-to-one matching and tolerance (hand-worked)."""
    true = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    scale = np.array([0.5, 0.5])  # eq.-9 unit = 0.5 state units
    exact = score_subgoals(true, true, scale, tolerance=0.3)
    assert (exact.found, exact.redundant, exact.missed) == (3, 0, 0)
    # one recovered 0.1 away (0.2 eq.-9 units, found), one extra far away, one true missing
    rec = np.array([[0.1, 0.0], [1.0, 0.0], [5.0, 5.0]])
    sc = score_subgoals(rec, true, scale, tolerance=0.3)
    assert (sc.found, sc.redundant, sc.missed) == (2, 1, 1)
    # two recovered near the same true subgoal: only one can be found
    dup = np.array([[0.0, 0.0], [0.05, 0.0]])
    sc = score_subgoals(dup, true[:1], scale, tolerance=0.3)
    assert (sc.found, sc.redundant, sc.missed) == (1, 1, 0)
    assert normalized_distances(rec[:1], true[:1], scale)[0, 0] == pytest.approx(0.2)


def test_invalid_parameters_raise():
    """Waypoints outside the joint limits and bad rates or ranges raise ValueError."""
    with pytest.raises(ValueError, match="limits"):
        SyntheticDemoParams(waypoints=((0.0, 5.0, 1.0, 0.0), (0.0, 0.0, 1.0, 0.0)))
    with pytest.raises(ValueError, match="v_max"):
        SyntheticDemoParams(waypoints=((0.0,), (1.0,)), v_max=(1.0, 1.0))
    with pytest.raises(ValueError, match="pause_s"):
        SyntheticDemoParams(pause_s=(1.0, 0.5))
    with pytest.raises(ValueError, match="peak_command"):
        SyntheticDemoParams(peak_command=(0.5, 1.5))


def test_score_poses_by_max_joint_error():
    """Pose scoring: one-to-one matching on the max abs joint error, found per tolerance."""
    from sc_drake.identification.synthetic import score_poses

    true = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    rec = np.array(
        [
            [0.05, -0.02],  # 0.05 from true 0
            [1.0, 0.12],  # 0.12 from true 1
            [1.0, 0.13],  # a duplicate of true 1: redundant
            [3.0, 3.0],  # far from everything: redundant
        ]
    )
    sc = score_poses(rec, true)
    assert sc.tolerances == (0.1, 0.15) and sc.found == (1, 2)
    assert sc.redundant == 2 and sc.missed == 1
    np.testing.assert_allclose(sc.errors, [0.05, 0.12, 1.0])
    assert sc.mean_error == pytest.approx((0.05 + 0.12 + 1.0) / 3)
    with pytest.raises(ValueError, match="tolerances"):
        score_poses(rec, true, (0.2, 0.1))
    with pytest.raises(ValueError, match="no recovered"):
        score_poses(np.zeros((0, 2)), true)
