"""The held-out demonstration styles: their visits and truth are what their docstrings say."""

import numpy as np
import pytest

from sc_drake.identification.demo_styles import StaggeredDemoParams
from sc_drake.identification.heldout_styles import (
    DUMP_POSE,
    TRUCK_POSE,
    MixedDemoParams,
    generate_mixed_demo,
    generate_revisit_demo,
    generate_skipping_demo,
)
from sc_drake.identification.synthetic import EXCAVATOR_SUBGOALS, SyntheticDemoParams


def _params(cycles, **kw):
    return MixedDemoParams(StaggeredDemoParams(SyntheticDemoParams(n_cycles=cycles)), **kw)


def test_mixed_visits_every_step_every_cycle_and_is_seeded():
    d = generate_mixed_demo(_params(4), seed=3)
    assert np.bincount(d.visit_labels).tolist() == [5, 4, 4, 4, 4, 4, 4]
    np.testing.assert_array_equal(d.subgoals, np.asarray(EXCAVATOR_SUBGOALS))
    again = generate_mixed_demo(_params(4), seed=3)
    np.testing.assert_array_equal(d.log.commands, again.log.commands)
    # noise on every sample, holding included: no command sample is exactly zero
    assert np.count_nonzero(d.log.commands == 0.0) == 0


def test_skipping_leaves_inner_steps_out_but_never_two_in_a_row_nor_the_start():
    d = generate_skipping_demo(_params(12, skip_probability=0.5), seed=0)
    labels = d.visit_labels.tolist()
    counts = np.bincount(labels, minlength=7)
    assert counts[0] == 13 and counts[1:].min() < 12  # some inner steps left out
    # consecutive visits never jump over two steps of a cycle
    for a, b in zip(labels[:-1], labels[1:], strict=True):
        gap = (b - a) % 7
        assert gap in (1, 2), (a, b)


def test_no_skipping_gives_the_mixed_visits():
    d = generate_skipping_demo(_params(3, skip_probability=0.0), seed=1)
    assert np.bincount(d.visit_labels).tolist() == [4, 3, 3, 3, 3, 3, 3]


def test_revisit_goes_back_to_the_truck_pose_after_each_dump():
    d = generate_revisit_demo(_params(3), seed=2)
    labels = d.visit_labels.tolist()
    assert np.bincount(labels).tolist() == [4, 3, 3, 3, 6, 3, 3]
    for i, lab in enumerate(labels):
        if lab == DUMP_POSE:
            assert labels[i + 1] == TRUCK_POSE


def test_bad_values_are_refused():
    with pytest.raises(ValueError, match="skip_probability"):
        MixedDemoParams(skip_probability=1.5)
    with pytest.raises(ValueError, match="noise_std"):
        MixedDemoParams(noise_std=-0.1)


# --- the second set ------------------------------------------------------------------------


def test_flowing_passes_some_inner_steps_without_a_pause_and_never_the_start():
    from sc_drake.identification.heldout_styles import FlowingDemoParams, generate_flowing_demo

    d = generate_flowing_demo(FlowingDemoParams(_params(6), flow_probability=0.5), seed=0)
    assert np.bincount(d.visit_labels).tolist() == [7, 6, 6, 6, 6, 6, 6]
    flowed = d.arrival_index == d.departure_index
    assert 0 < np.count_nonzero(flowed) < flowed.size
    assert not np.any(flowed[d.visit_labels == 0])  # the cycle start always has its pause
    never = generate_flowing_demo(FlowingDemoParams(_params(3), flow_probability=0.0), seed=0)
    assert np.all(never.departure_index > never.arrival_index)


def test_blended_steps_are_not_reached_and_never_two_in_a_row():
    from sc_drake.identification.heldout_styles import BlendedDemoParams, generate_blended_demo

    base = SyntheticDemoParams(n_cycles=10)
    d = generate_blended_demo(BlendedDemoParams(base, blend_probability=0.5), seed=1)
    labels = d.visit_labels.tolist()
    counts = np.bincount(labels, minlength=7)
    assert counts[0] == 11 and counts[1:].min() < 10
    for a, b in zip(labels[:-1], labels[1:], strict=True):
        assert (b - a) % 7 in (1, 2), (a, b)
    np.testing.assert_array_equal(d.subgoals, np.asarray(EXCAVATOR_SUBGOALS))
    plain = generate_blended_demo(BlendedDemoParams(base, blend_probability=0.0), seed=1)
    assert np.bincount(plain.visit_labels).tolist() == [11] + [10] * 6
    with pytest.raises(ValueError, match="overlap"):
        BlendedDemoParams(overlap=(0.5, 1.0))


def test_tremor_noise_is_low_pass_and_the_states_are_quantized():
    from sc_drake.identification.heldout_styles import TremorDemoParams, generate_tremor_demo

    p = TremorDemoParams(
        StaggeredDemoParams(SyntheticDemoParams(n_cycles=2, rate_hz=100.0)), quantum=0.005
    )
    d = generate_tremor_demo(p, seed=0)
    assert np.bincount(d.visit_labels).tolist() == [3, 2, 2, 2, 2, 2, 2]
    x = d.log.states
    np.testing.assert_allclose(x / 0.005, np.round(x / 0.005), atol=1e-6)
    # during the first pause the commands are the tremor alone: correlated from sample to sample
    u = d.log.commands[: d.departure_index[0], 0]
    assert np.corrcoef(u[:-1], u[1:])[0, 1] > 0.8
    again = generate_tremor_demo(p, seed=0)
    np.testing.assert_array_equal(d.log.states, again.log.states)
