"""Shared control in the closed loop with a simulated novice (system level).

Stated levels (`benchmarks/shared_control_report.py` prints the measured values):
- bsc: assistance active (p* > 0) at least 25 % of the time, and the predicted target is the
  operator's intended target at least 35 % of the active time;
- bsc_sa on a deepening trench: some digging subgoal moves (the adjuster acts);
- control experiment (trench reset every cycle): no subgoal moves more than 0.15 of its joint
  range over 2 cycles.
"""

import numpy as np
import pytest

from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial
from sc_drake.task.metrics import assistance_shares, dig_subgoals, subgoal_displacements

pytestmark = pytest.mark.slow  # full multi-cycle closed-loop trials


@pytest.fixture(scope="module")
def model():
    """Subgoals identified from a 3-cycle skilled demonstration."""
    return identify_from_trial(
        run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 11, 3)), TASK_IDENTIFICATION
    )


def test_bsc_assists_toward_the_intended_target(model):
    """bsc with a novice: assistance is active and mostly aims at what the operator seeks."""
    r = run_trial(Scenario(mode="bsc"), TrialSpec(novice(3), 0, 2), model)
    shares = assistance_shares(r.logs, model.subgoals)
    assert shares.active >= 0.25, shares
    assert shares.target_match >= 0.35, shares
    _, p = r.logs["blend_weight"]
    assert np.all((p >= 0) & (p < 1)), "p* stays below 1: the operator keeps authority"


def test_bsc_sa_adjusts_subgoals_and_holds_in_the_aehr(model):
    """bsc_sa: the AEHR logic runs (hold) and subgoals are adjusted by SWAI."""
    r = run_trial(Scenario(mode="bsc_sa"), TrialSpec(novice(3), 0, 2), model)
    _, hold = r.logs["hold"]
    assert hold.max() == 1.0 and hold.min() == 0.0
    d, dn = subgoal_displacements(r.subgoals_initial.subgoals, r.subgoals_final.subgoals)
    assert dn.max() > 1e-3, "no subgoal was adjusted"
    assert len(dig_subgoals(model.subgoals)) >= 1


def test_control_experiment_no_creep(model):
    """A trench reset every cycle: no subgoal creeps more than 0.15 of the range in 2 cycles."""
    r = run_trial(
        Scenario(mode="bsc_sa"), TrialSpec(novice(3), 0, 2, reset_trench_each_cycle=True), model
    )
    _, dn = subgoal_displacements(r.subgoals_initial.subgoals, r.subgoals_final.subgoals)
    assert dn.max() <= 0.15, dn


def test_oracle_bsc_targets_the_intended_subgoal(model):
    """The oracle arm's controller aims where the novice means to go: its target is the
    intended subgoal (the same rule as the prediction's match score) at confidence 1. The
    match falls short of 1 only by the loop's one-tick latency at the operator's goal changes
    and by the hold inside an AEHR (not in bsc), so at most a tick per goal change."""
    from sc_drake.sim.scenario import SharedControlConfig

    oracle = Scenario(mode="bsc", shared_control=SharedControlConfig(intent_source="oracle"))
    r = run_trial(oracle, TrialSpec(novice(3), 0, 1), model)
    shares = assistance_shares(r.logs, model.subgoals)
    assert shares.active >= 0.25, shares
    assert shares.target_match >= 0.99, shares
    _, c = r.logs["confidence"]
    _, goal = r.logs["operator_intended_target"]
    known = np.all(np.isfinite(goal), axis=1)[: len(c)]
    assert np.all(c[1:][known[:-1]] == 1.0), "confidence 1 once the operator has a goal"


def _short_of(q_goal, q_from, distance):
    """The pose on the joint-space segment from ``q_goal`` toward ``q_from`` whose cutting
    edge lies ``distance`` (m) from the goal's (bisection)."""
    from sc_drake.machine.kinematics import cutting_edge

    tip = np.array(cutting_edge(q_goal.tolist())[:3])
    lo, hi = 0.0, 1.0
    for _ in range(60):
        a = 0.5 * (lo + hi)
        q = q_goal + a * (q_from - q_goal)
        d = np.linalg.norm(np.array(cutting_edge(q.tolist())[:3]) - tip)
        lo, hi = (a, hi) if d < distance else (lo, a)
    return q_goal + lo * (q_from - q_goal)


@pytest.mark.parametrize("space", ["lever", "velocity"])
def test_a_novice_whose_goal_lies_past_its_subgoal_ends_the_phase(space):
    """The first goal of a calibrated novice lies 1.5 position tolerances past its subgoal; the
    controller targets that subgoal at confidence 1 (p* = 0.8). The DSC parks the bucket at the
    subgoal, short of the novice's goal; the novice (reliance 0, so it never lets the machine
    decide) still ends its phase within 10 s of simulated time, under each reading of eq. 10's
    blend space."""
    import dataclasses
    from types import SimpleNamespace

    from sc_drake.sim.scenario import SharedControlConfig
    from sc_drake.study.population import resolve_population

    skill = dataclasses.replace(resolve_population("calibrated")[0].sample(1), reliance=0.0)
    manual = run_trial(Scenario(mode="manual"), TrialSpec(skill, 0, 1))
    phases = manual.operator_cycles[0].phases
    goals = [np.array(p.target.q) for p in phases]
    q0 = manual.logs["state"][1][0, :4]
    subgoals = np.array([_short_of(goals[0], q0, 1.5 * skill.position_tolerance), *goals[1:]])
    k = len(subgoals)
    model = SimpleNamespace(subgoals=subgoals, transition=np.roll(np.eye(k), 1, axis=1))
    shared = SharedControlConfig(intent_source="oracle", blend={"blend_space": space})
    r = run_trial(
        Scenario(mode="bsc", shared_control=shared), TrialSpec(skill, 0, 1, time_limit=12.0), model
    )
    t, phase = r.logs["operator_phase"]
    _, p = r.logs["blend_weight"]
    assert p.max() == pytest.approx(0.8)
    left = t[np.flatnonzero(phase[:, 0] != 0)]
    assert left.size and left[0] <= 10.0, "the first phase did not end within 10 s"
