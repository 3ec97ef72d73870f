"""Reliance on the machine: a joint held back while the machine moves by itself is adopted."""

import numpy as np
from test_operators_human import DT, V_MAX, StandInMachine, run

from sc_drake.operators.human import MachineBelief
from sc_drake.operators.params import novice, with_overrides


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


def _boom_drift(skill, machine):
    res = run(skill, 3, machine=machine, cycles=1, t_max=150.0)
    return np.array([p.final_target[1] - p.target.q[1] for r in res.records for p in r.phases])


def test_held_back_joint_is_adopted_when_the_machine_moves_by_itself():
    """Boom at 10 % of its lever's rate while the bucket moves uncommanded: the boom goal
    drifts back toward where the machine holds it (against the lever), by more with more
    reliance, and not at all with reliance 0."""
    base = novice(3)
    assist = np.array([0.0, 0.0, 0.0, 0.15])
    drifts = {}
    for rel in (0.0, 0.3, 0.9):
        sk = with_overrides(base, reliance=rel)
        d = _boom_drift(sk, HeldBackMachine([1.0, 0.1, 1.0, 1.0], assist=assist))
        assert np.all(np.abs(d) <= sk.max_reliance_drift + 1e-12)
        drifts[rel] = float(np.abs(d).sum())
    assert drifts[0.0] == 0.0
    assert 0.0 < drifts[0.3] < drifts[0.9]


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
