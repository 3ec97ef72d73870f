"""Reliance on the machine: a joint held back while the machine moves by itself is adopted."""

import numpy as np
import pytest
from test_operators_human import DT, V_MAX, StandInMachine

from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.belief import MachineBelief
from sc_drake.operators.human import HumanOperator
from sc_drake.operators.params import novice, with_overrides
from sc_drake.operators.plan import FlatTerrain


class HeldBackMachine(StandInMachine):
    """The stand-in with joint rates scaled by ``scale`` (a joint the machine holds back)."""

    def __init__(self, scale, **kw):
        super().__init__(**kw)
        self.scale = np.asarray(scale, float)

    def step(self, u):
        self.spool += (u - self.spool) * (1.0 - np.exp(-DT / 0.05))
        opening = np.sign(self.spool) * np.clip((np.abs(self.spool) - 0.1) / 0.9, 0.0, 1.0)
        rate = V_MAX * opening * self.scale + self.assist
        q_new = np.clip(self.q + rate * DT, self.lower, self.upper)
        self.v = (q_new - self.q) / DT
        self.q = q_new


def _boom_drift(skill, machine, seconds=20.0):
    """Boom goal drift (rad) of every phase entered in ``seconds``, the current one included."""
    op = HumanOperator(skill, dt=DT)
    st = op.initial_state(3)
    view = FlatTerrain(-0.02)
    for _ in range(int(seconds / DT)):
        machine.step(op.step(st, machine.q, machine.v, view))
    ended = [p.final_target[1] - p.target.q[1] for r in st.records for p in r.phases]
    ended += [p.final_target[1] - p.target.q[1] for p in st.phase_log]
    return np.array(ended + [st.drift[1]])


def test_held_back_joint_is_adopted_when_the_machine_moves_by_itself():
    """Boom at 10 % of its lever's rate while the bucket moves uncommanded: with reliance the
    boom goal drifts (toward where the machine holds it), within its bound; with reliance 0
    it does not drift at all."""
    base = novice(3)
    assist = np.array([0.0, 0.0, 0.0, 0.15])
    drifts = {}
    for rel in (0.0, 0.3):
        sk = with_overrides(base, reliance=rel)
        d = _boom_drift(sk, HeldBackMachine([1.0, 0.1, 1.0, 1.0], assist=assist))
        assert np.all(np.abs(d) <= sk.max_reliance_drift + 1e-12)
        drifts[rel] = float(np.abs(d).sum())
    assert drifts[0.0] == 0.0
    assert drifts[0.3] > 0.05


def test_a_held_back_joint_alone_is_not_mistaken_for_assistance():
    """The same slow boom with nothing moving by itself (a sluggish or blocked machine): no
    goal moves, so the operator keeps its own goal and relies on patience instead."""
    sk = with_overrides(novice(3), reliance=0.9)
    d = _boom_drift(sk, HeldBackMachine([1.0, 0.1, 1.0, 1.0]))
    np.testing.assert_array_equal(d, 0.0)


def test_slow_rule_can_be_switched_off():
    """slow_margin = inf: a held-back joint is never unexplained, only uncommanded motion is."""
    b = MachineBelief(slow_margin=float("inf"))
    assert b.slow_margin == float("inf")
    for bad in ({"slow_margin": 0.5}, {"attribution_window": -1.0}, {"limit_margin": np.nan}):
        try:
            MachineBelief(**bad)
        except ValueError as err:
            assert next(iter(bad)) in str(err)
        else:
            raise AssertionError(f"{bad} accepted")


class BlendingStandIn(StandInMachine):
    """The stand-in driven by eq. 10, ``u_b = (1 − p) u_h + p u_a``, with a proportional
    assistance ``u_a = clip(gain (λ − q), −1, 1)`` toward one subgoal λ (rad)."""

    def __init__(self, subgoal, p, gain=4.0, **kw):
        super().__init__(**kw)
        self.subgoal = np.asarray(subgoal, float)
        self.p = p
        self.gain = gain

        self.active = False  # assisting only while the operator inserts (a right prediction)

    def step(self, u):
        p = self.p if self.active else 0.0
        u_a = np.clip(self.gain * (self.subgoal - self.q), -1.0, 1.0)
        super().step((1.0 - p) * np.asarray(u, float) + p * u_a)


def _dig(skill, machine, seed=3):
    """Run one operator through its insertion and scoop.

    Returns:
        the scoop's phase record, or None if the scoop was abandoned (phase timeout) or had
        not ended after 130 s.
    """
    op = HumanOperator(skill, dt=DT, max_cycles=1)
    st = op.initial_state(seed)
    view = FlatTerrain(-0.02)
    for _ in range(int(130.0 / DT)):
        machine.active = st.phase_name in ("insert", "scoop")
        u = op.step(st, machine.q, machine.v, view)
        machine.step(u)
        phases = [p for r in st.records for p in r.phases] + list(st.phase_log)
        done = [p for p in phases if p.phase == "scoop"]
        if done:
            return None if done[0].outcome == "timeout" else done[0]
    return None  # still not done: abandoned as far as this test is concerned


@pytest.mark.slow  # 16 closed-loop digs, operator against a blending stand-in machine
def test_more_reliance_brings_the_cut_closer_to_the_assisted_subgoal():
    """Closed loop operator ↔ blended machine (eq. 10, p = 0.6, assisting while the operator
    digs) whose scoop subgoal lies 0.2 rad of boom above each novice's own scoop target (a
    stale, too shallow subgoal), novices 0-7 with reliance 0 and 0.9: with more reliance the
    cut ends nearer the subgoal's depth (every novice that finishes both ways), sooner, and
    no more scoops are abandoned."""
    gaps, times, abandoned = {0.0: [], 0.9: []}, {0.0: [], 0.9: []}, {0.0: 0, 0.9: 0}
    for seed in range(8):
        base = novice(seed)
        own = _dig(with_overrides(base, reliance=0.0), StandInMachine())
        subgoal = np.array(own.target.q) + np.array([0.0, 0.2, 0.0, 0.0])
        z_sub = float(forward_kinematics(subgoal).bucket_tip[2])
        recs = {}
        for rel in (0.0, 0.9):
            rec = _dig(with_overrides(base, reliance=rel), BlendingStandIn(subgoal, 0.6))
            recs[rel] = rec
            abandoned[rel] += rec is None
            if rec is not None:
                times[rel].append(rec.end_time - rec.start_time)
        done = [rec for rec in recs.values() if rec is not None]
        # compare the novices that finish both ways with the same own judgement of the scoop
        # (an insertion that ends differently draws different aiming errors for the scoop)
        if len(done) == 2 and all(np.allclose(r.target.q, own.target.q) for r in done):
            for rel, rec in recs.items():
                gaps[rel].append(abs(float(forward_kinematics(rec.q_end).bucket_tip[2]) - z_sub))
    assert len(gaps[0.0]) >= 3
    assert all(g9 < g0 for g0, g9 in zip(gaps[0.0], gaps[0.9], strict=True))
    assert np.mean(times[0.9]) < 0.5 * np.mean(times[0.0])
    assert abandoned[0.9] <= abandoned[0.0]


def test_window_effects_are_the_lever_effects_of_each_joints_extremes():
    """``LeverModel.effects`` (inlined valve map) equals ``lever_effect`` of each joint's
    window min and max bit for bit, dead band and saturation included."""
    from sc_drake.operators.belief import LeverModel, lever_effect

    rng = np.random.default_rng(7)
    belief = MachineBelief()
    model = LeverModel(belief)
    for _ in range(2000):
        window = [tuple(rng.uniform(-1.2, 1.2, 4).round(rng.integers(1, 6))) for _ in range(11)]
        window[0] = (0.0, -0.0, belief.deadband, -belief.deadband)
        got = model.effects(window)
        for joint, (e_lo, e_hi) in enumerate(got):
            levers = [row[joint] for row in window]
            want = (
                lever_effect(min(levers), belief.deadband),
                lever_effect(max(levers), belief.deadband),
            )
            assert np.array([e_lo, e_hi]).tobytes() == np.array(want).tobytes()
