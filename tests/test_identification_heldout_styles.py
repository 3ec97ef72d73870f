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
