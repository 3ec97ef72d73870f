"""Tests of the recurrent rule's recovered visits, displacement speed and mode location, on
hand-built inputs whose values are worked out by hand in each docstring."""

import numpy as np
import pytest

from sc_drake.identification import RecurrenceParams
from sc_drake.identification.recurrence import (
    mode_location,
    recovered_visits,
    recurrent_subgoals,
    state_speed,
    visit_ids,
)


def test_displacement_speed_ignores_noise_that_step_lengths_count():
    """A channel alternating +1, -1 (noise at rest): every step has length 2, so the step
    lengths average 2; over 2 samples the steps +2 and -2 average 0. On a straight move
    (x = t) both are 1 away from the ends."""
    x = np.array([1.0, -1.0] * 6)[:, None]
    steps = state_speed(x, window=4, smoothing=0.5, estimate="steps")
    disp = state_speed(x, window=4, smoothing=0.5, estimate="displacement")
    np.testing.assert_allclose(steps[2:], 2.0)
    np.testing.assert_allclose(disp[2:], 0.0, atol=1e-12)
    ramp = np.arange(10.0)[:, None]
    np.testing.assert_allclose(state_speed(ramp, 4, 0.5, "displacement")[2:], 1.0)
    np.testing.assert_allclose(state_speed(ramp, 4, 0.5, "steps")[2:], 1.0)


def test_visit_ids_are_run_indices():
    assert visit_ids(np.array([3, 3, 1, 3, 3, 2])).tolist() == [0, 0, 1, 2, 2, 3]
    assert visit_ids(np.array([], dtype=int)).tolist() == []


def test_mode_location_is_where_most_visits_agree():
    """Three visits at about (0, 0) and four stray events at (1, 1) in one visit: the per-joint
    median of all seven lies at the strays (x: 0, 0.02, 0, 1, 1, 1, 1.02 -> 1), the mode at the
    three visits (median of (0, 0), (0.02, 0), (0, 0.02) = (0, 0))."""
    poses = np.array([[0, 0], [1, 1], [1, 1], [1, 1], [1.02, 1], [0.02, 0], [0, 0.02]], dtype=float)
    visit = np.array([0, 0, 0, 0, 0, 1, 2])
    np.testing.assert_allclose(np.median(poses, axis=0), [1.0, 1.0])
    np.testing.assert_allclose(mode_location(poses, visit, radius=0.1), [0.0, 0.0])
    # with a radius that joins everything, the median of all seven
    np.testing.assert_allclose(mode_location(poses, visit, radius=5.0), [1.0, 1.0])


def _path() -> np.ndarray:
    """1-D states: rest at 0 (samples 0-9), a move to 1 (10-19), rest at 1 (20-29), back to 0
    (30-39, reaching 0 at 39), rest at 0 (40-49), away to 1 (50-59)."""
    return np.r_[
        np.zeros(10),
        np.linspace(0.1, 1.0, 10),
        np.ones(10),
        np.linspace(0.9, 0.0, 10),
        np.zeros(10),
        np.linspace(0.1, 1.0, 10),
    ][:, None]


def test_a_stay_without_an_event_is_a_recovered_visit():
    """Stays within 0.05 of 0: samples 0-9 (the event at 5 is in it: counted already) and
    39-49 (11 samples, no event): 1 recovered. A stay must last 12 samples: none; an event at
    45: none."""
    z = _path()
    loc = np.array([0.0])
    assert recovered_visits(z, loc, np.array([5]), 0.05, min_stay=8, margin=2) == 1
    assert recovered_visits(z, loc, np.array([5]), 0.05, min_stay=12, margin=2) == 0
    assert recovered_visits(z, loc, np.array([5, 45]), 0.05, min_stay=8, margin=2) == 0
    # at 1: the stay 19-30 has no event of a cluster at 1 -> 1 (from 19: 1.0 at sample 19)
    assert recovered_visits(z, np.array([1.0]), np.array([], int), 0.05, 8, 2) == 1


def _three_cycles(missing_b: bool):
    """3 cycles through A = (0, 0), B = (1, 0), C = (0, 1), rests of 20 samples joined by
    10-sample moves; one event in the middle of every rest, but none at B in cycle 2 when
    ``missing_b``."""
    poses = [np.array(p, dtype=float) for p in ([0, 0], [1, 0], [0, 1])]
    z, events, t = [], [], 0
    for c in range(3):
        for j, p in enumerate(poses):
            prev = z[-1] if z else p
            z += list(np.linspace(prev, p, 11)[1:]) if t else []
            t = len(z)
            z += [p] * 20
            if not (missing_b and c == 1 and j == 1):
                events.append(t + 10)
            t = len(z)
    return np.array(z), np.array(events)


def test_recovery_keeps_a_step_whose_event_is_missed_in_a_cycle():
    """One tier (rest_recurrence None), min_recurrence 0.9, min_dwell 1 window (10 samples):
    visits A 3, B 2, C 3, median 3, need ceil(2.7) = 3. Without recovery B (2) is dropped;
    with recover_radius 0.1 its 20-sample rest in cycle 2 is a recovered visit: 3, kept."""
    z, events = _three_cycles(missing_b=True)
    base = dict(min_recurrence=0.9, rest_recurrence=None, min_dwell=1.0)
    off_params = RecurrenceParams(**base, recover_radius=None)
    off = recurrent_subgoals(z, events, window=10, params=off_params)
    assert sorted(off.visits.tolist()) == [2, 3, 3] and off.kept.size == 2
    on_params = RecurrenceParams(**base, recover_radius=0.1)
    on = recurrent_subgoals(z, events, window=10, params=on_params)
    assert sorted(on.visits.tolist()) == [3, 3, 3] and on.kept.size == 3
    assert sorted(on.recovered.tolist()) == [0, 0, 1]
    assert sorted(on.report()["recovered_visits_by_cluster"]) == [0, 0, 1]
    # nothing is missed: nothing is recovered
    full = recurrent_subgoals(*_three_cycles(missing_b=False), window=10, params=on_params)
    assert full.recovered.tolist() == [0, 0, 0] and full.kept.size == 3


def test_recovery_is_on_by_default_and_independent_of_the_rest_test():
    """The default recovers stays of 1.5 windows within 0.2 (eq. 9 units), with or without
    the rest test."""
    p = RecurrenceParams(min_dwell=0.0, rest_recurrence=None)
    assert (p.recover_radius, p.recover_stay) == (0.2, 1.5)


def test_bad_new_parameters_name_the_field():
    with pytest.raises(ValueError, match="RecurrenceParams.recover_stay"):
        RecurrenceParams(recover_stay=0.0)
    with pytest.raises(ValueError, match="RecurrenceParams.recover_radius"):
        RecurrenceParams(recover_radius=-0.1)
    with pytest.raises(ValueError, match="RecurrenceParams.recover_radius"):
        RecurrenceParams(recover_radius=0.0)
    with pytest.raises(ValueError, match="RecurrenceParams.speed_estimate"):
        RecurrenceParams(speed_estimate="fast")
    with pytest.raises(ValueError, match="RecurrenceParams.mode_radius"):
        RecurrenceParams(mode_radius=0.0)


def test_gentle_style_moves_gently_but_still_reaches_every_step():
    """Probability 1: every move touches an inner step, so every lever stays under 0.3 x 0.9
    plus the 0.03 noise (4 sigma: 0.39), against a peak of at least 0.6 in the project's
    moves (probability 0); each visit still starts at its jittered waypoint."""
    from sc_drake.identification.demo_styles import GentleDemoParams, generate_gentle_demo
    from sc_drake.identification.synthetic import SyntheticDemoParams

    base = SyntheticDemoParams(n_cycles=2)
    soft = generate_gentle_demo(GentleDemoParams(base, probability=1.0), seed=3)
    hard = generate_gentle_demo(GentleDemoParams(base, probability=0.0), seed=3)
    assert np.abs(soft.log.commands).max() < 0.39 < 0.6 <= np.abs(hard.log.commands).max()
    for demo in (soft, hard):
        reached = demo.log.states[demo.arrival_index]
        cycles = np.r_[np.repeat(np.arange(2), 7), 2]
        targets = demo.cycle_waypoints[cycles, demo.visit_labels]
        assert np.abs(reached - targets).max() < 0.05
    with pytest.raises(ValueError, match="GentleDemoParams.scale"):
        GentleDemoParams(scale=0.0)
