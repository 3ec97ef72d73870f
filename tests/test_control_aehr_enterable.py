"""Every AEHR of the study's identified subgoals can be adjusted: it is wider than the
predictor's reach radius on every joint (so the box is entered before its target counts as
reached), and under ``paper`` it never holds the last visited subgoal (Remark 1)."""

import dataclasses

import numpy as np
import pytest

from sc_drake.control.hstf import aehr_half_widths, normalized_distance
from sc_drake.control.presets import PAPER, TUNED
from sc_drake.operators.params import SKILLED
from sc_drake.operators.plan import PHASES
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.study.protocol import StudyConfig, arm_scenario, identify_from_trial
from sc_drake.study.settings import StudySettings

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def demonstrations():
    """The first 3 skilled demonstrations of the default study, identified as the study does:
    (subgoals (K, 4) in cycle order, index of the insertion subgoal)."""
    cfg = StudyConfig(StudySettings(n_operators=3, population="hand")).resolved()
    out = []
    for _, _, demo_seed in cfg.seeds():
        demo = run_trial(arm_scenario("manual", cfg.scenario), TrialSpec(SKILLED, demo_seed, 3))
        goals = identify_from_trial(demo, cfg.identification).subgoals
        insert = np.mean([c.targets["insert"] for c in demo.operator_cycles], axis=0)
        out.append((goals, int(np.argmin(np.linalg.norm(goals - insert, axis=1)))))
    assert "insert" in PHASES
    return out


def _boxes(goals, adjust):
    """(half-widths (4,), normalised distances to the predecessor (4,)) of each subgoal's box
    sized from the subgoal before it in the cycle."""
    for k in range(goals.shape[0]):
        d = normalized_distance(goals[k - 1], goals[k], adjust.joints)
        yield k, aehr_half_widths(d, adjust), d


@pytest.mark.parametrize("params", [PAPER, TUNED], ids=["paper", "tuned"])
def test_every_box_is_enterable_before_its_target_counts_as_reached(demonstrations, params):
    """Half-width >= the reach radius on every joint, for every subgoal (the insertion one
    included); under ``paper`` the last visited subgoal is also outside every box, under
    ``tuned`` Remark 1 is the rule that gives way (its floor may hold it)."""
    reach = params.intent.reach_radius
    for goals, insert in demonstrations:
        for k, half, d in _boxes(goals, params.adjust):
            assert np.all(half >= reach), (k, insert, half)
            if params is PAPER:
                assert np.any(d > half), (k, "the last visited subgoal is inside the box")


def test_the_full_edge_reading_leaves_the_insertion_box_thinner_than_the_reach(demonstrations):
    """The contrast: δ read as the full edge (floor 0.13, the same smallest box elsewhere) and
    Remark 1's cap give the insertion subgoal a half-width below the reach radius 0.06 along the
    joint that separates it from its predecessor, on a demonstration that identifies it."""
    full = dataclasses.replace(PAPER.adjust, edge_reading="full", edge_floor=0.13)
    thinnest = []
    for goals, insert in demonstrations:
        d = normalized_distance(goals[insert - 1], goals[insert], full.joints)
        thinnest.append(float(aehr_half_widths(d, full).min()))
    assert min(thinnest) < PAPER.intent.reach_radius
