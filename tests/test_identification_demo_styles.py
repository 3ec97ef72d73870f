"""Tests of the noisy and staggered demonstration styles and of the RC-logger format."""

import numpy as np
import pytest

from sc_drake.identification.demo_styles import (
    RC_COMMANDS,
    RC_STATES,
    RC_TIME,
    NoisyDemoParams,
    RcLogParams,
    StaggeredDemoParams,
    generate_noisy_demo,
    generate_staggered_demo,
    joints_to_rc_states,
    rc_format_table,
    rc_states_to_joints,
    write_rc_csv,
)
from sc_drake.identification.logio import read_log
from sc_drake.identification.synthetic import EXCAVATOR_SUBGOALS
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER


def _visits(demo):
    n_cycles = demo.cycle_waypoints.shape[0] - 1
    k = demo.subgoals.shape[0]
    return [(c, j) for c in range(n_cycles) for j in range(k)] + [(n_cycles, 0)]


@pytest.mark.parametrize("gen", [generate_noisy_demo, generate_staggered_demo])
def test_styles_are_deterministic_and_reach_their_waypoints(gen):
    """Same seed, same log; each pause starts near the targeted (jittered) waypoint."""
    a, b = gen(seed=4), gen(seed=4)
    np.testing.assert_array_equal(a.log.commands, b.log.commands)
    assert not np.array_equal(a.log.commands, gen(seed=5).log.commands)
    np.testing.assert_array_equal(a.subgoals, np.array(EXCAVATOR_SUBGOALS))
    err = [
        np.max(np.abs(a.log.states[i] - a.cycle_waypoints[c, j]))
        for i, (c, j) in zip(a.arrival_index, _visits(a), strict=True)
    ]
    assert max(err) < 0.1  # integrated white noise only
    assert np.all(np.abs(a.log.commands) <= 1.0)


def test_noisy_style_is_noisy_only_while_moving():
    """Command noise during moves is about motion_noise_std; during pauses the base noise."""
    demo = generate_noisy_demo(NoisyDemoParams(motion_noise_std=0.15), seed=0)
    u = demo.log.commands
    pauses = np.concatenate(
        [np.arange(a, d) for a, d in zip(demo.arrival_index, demo.departure_index, strict=True)]
    )
    still = np.ones(u.shape[0], bool)
    still[pauses] = False
    # during a pause the clean command is zero except for a possible tap: use the median
    assert np.median(np.abs(u[pauses])) < 0.04
    d = np.diff(u[still], axis=0)  # white noise dominates sample-to-sample changes in moves
    assert 0.12 < np.median(np.std(d, axis=0)) / np.sqrt(2) < 0.18


def test_staggered_moves_start_joints_one_after_another_and_tap_near_the_subgoal():
    """Joint starts within a move are spread out; small taps come before each pause."""
    params = StaggeredDemoParams()
    params = StaggeredDemoParams(base=params.base.__class__(command_noise_std=0.0))
    demo = generate_staggered_demo(params, seed=1)
    u = demo.log.commands
    spreads, taps = [], 0
    for v in range(1, len(demo.arrival_index)):
        seg = u[demo.departure_index[v - 1] : demo.arrival_index[v]]
        moving = np.abs(seg) > 1e-9
        starts = [int(np.argmax(moving[:, j])) for j in range(4) if moving[:, j].any()]
        spreads.append((max(starts) - min(starts)) / 50.0)
        # the tail of the segment (after the main moves) holds only small pulses
        tail = seg[-int(0.5 * 50) :]
        if np.any(np.abs(tail) > 1e-9):
            taps += 1
            assert np.max(np.abs(tail)) <= params.tap_amplitude_max + 1e-12
    assert np.median(spreads) > 0.3  # seconds between the first and last joint start
    assert taps >= len(spreads) // 2
    err = [
        np.max(np.abs(demo.log.states[i] - demo.cycle_waypoints[c, j]))
        for i, (c, j) in zip(demo.arrival_index, _visits(demo), strict=True)
    ]
    # without noise the taps land exactly on the waypoint, up to the joints left still
    assert max(err) <= params.base.min_move + 1e-9


def test_rc_table_has_the_logger_format():
    """Columns time, boom, stick, bucket, swing; PWM around 7.5; lengths in cm; ~19 Hz, jitter."""
    rc = rc_format_table(RcLogParams(), seed=0)
    assert rc.columns == (RC_TIME, *RC_COMMANDS, *RC_STATES)
    assert [c.split()[0] for c in rc.columns[1:5]] == ["Boom", "Stick", "Bucket", "Swing"]
    t, pwm, x = rc.table[:, 0], rc.table[:, 1:5], rc.table[:, 5:]
    dt = np.diff(t)
    assert 1 / 20.5 < np.median(dt) < 1 / 17.5 and dt.min() > 0 and dt.std() > 0.005
    assert 180 < t[-1] - t[0] < 260  # 3-4 minutes
    assert np.all(np.abs(np.median(pwm, axis=0) - 7.5) < 0.15)
    assert pwm.min() >= 4.9 and pwm.max() <= 10.1
    assert np.all((x[:, :3] > 9.0) & (x[:, :3] < 27.0))  # cylinder lengths, cm
    assert np.abs(x[:, 3]).max() < 2.6  # swing, rad
    np.testing.assert_allclose(rc_states_to_joints(rc.subgoals_rc), rc.subgoals_joint)


def test_rc_state_conversion_round_trips():
    q = np.random.default_rng(0).uniform(JOINT_LOWER, JOINT_UPPER, (50, 4))
    np.testing.assert_allclose(rc_states_to_joints(joints_to_rc_states(q)), q, atol=1e-12)


def test_write_rc_csv_and_cut_row(tmp_path):
    """The written CSV reads back; the cut variant ends inside a number with no newline."""
    full, cut = tmp_path / "full.csv", tmp_path / "cut.csv"
    rc = write_rc_csv(full, seed=2)
    write_rc_csv(cut, seed=2, cut_final_row=True)
    text = cut.read_text()
    assert not text.endswith("\n") and len(text.splitlines()[-1].split(",")) == 8
    log = read_log(full, RC_TIME, list(RC_COMMANDS), list(RC_STATES))
    np.testing.assert_allclose(log.t, rc.table[:, 0])
    messages = []
    log_cut = read_log(cut, RC_TIME, list(RC_COMMANDS), list(RC_STATES), warn=messages.append)
    assert log_cut.n_samples == log.n_samples - 1 and len(messages) == 1


def test_bad_style_parameters_raise():
    with pytest.raises(ValueError, match="motion_noise_std"):
        NoisyDemoParams(motion_noise_std=-0.1)
    with pytest.raises(ValueError, match="miss"):
        StaggeredDemoParams(miss=(0.1, 0.05))
    with pytest.raises(ValueError, match="missing_joints"):
        StaggeredDemoParams(missing_joints=(2, 1))
    with pytest.raises(ValueError, match="tap_amplitude_max"):
        StaggeredDemoParams(tap_amplitude_max=0.0)
    with pytest.raises(ValueError, match="style"):
        RcLogParams(style="wobbly")
    with pytest.raises(ValueError, match="jitter"):
        RcLogParams(jitter=1.0)


def test_omitting_leaves_inner_steps_out_never_two_in_a_row_nor_the_start():
    from sc_drake.identification.demo_styles import OmittingDemoParams, generate_omitting_demo
    from sc_drake.identification.synthetic import SyntheticDemoParams

    p = OmittingDemoParams(SyntheticDemoParams(n_cycles=10), probability=0.5)
    d = generate_omitting_demo(p, seed=0)
    labels = d.visit_labels.tolist()
    counts = np.bincount(labels, minlength=7)
    assert counts[0] == 11 and counts[1:].min() < 10
    for a, b in zip(labels[:-1], labels[1:], strict=True):
        assert (b - a) % 7 in (1, 2), (a, b)
    np.testing.assert_array_equal(d.subgoals, np.asarray(EXCAVATOR_SUBGOALS))
    none = generate_omitting_demo(OmittingDemoParams(SyntheticDemoParams(n_cycles=3), 0.0), 1)
    assert np.bincount(none.visit_labels).tolist() == [4, 3, 3, 3, 3, 3, 3]
