"""Tests of sc_drake.systems.shared_control: IntentPredictor, DscBlender, SubgoalAdjuster."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from sc_drake.control import (
    DEFAULT_V_MAX,
    AdjustParams,
    BlendParams,
    DscBlenderCore,
    IntentState,
    SubgoalSet,
    TransitionDirectionPredictor,
)
from sc_drake.machine.cylinders import JOINT_RANGE
from sc_drake.systems.shared_control import DscBlender, IntentPredictor, SubgoalAdjuster

DT = 0.01
V_MAX = np.array(DEFAULT_V_MAX)
G0 = np.array([0.0, 0.1, 1.2, 0.3])
STICK = np.array([0.0, 0.0, 1.0, 0.0])
BOOM = np.array([0.0, 1.0, 0.0, 0.0])


def subgoal_set() -> SubgoalSet:
    """A 3-subgoal cycle: g0; +0.3 range along the stick; then +0.3 range along the boom."""
    g1 = G0 + 0.3 * JOINT_RANGE * STICK
    g2 = g1 + 0.3 * JOINT_RANGE * BOOM
    t = np.array([[0.05, 0.9, 0.05], [0.05, 0.05, 0.9], [0.9, 0.05, 0.05]])
    return SubgoalSet(np.stack([G0, g1, g2]), t)


def state(q) -> np.ndarray:
    return np.concatenate([q, np.zeros(4)])


def advance_ticks(system, context, ticks: int) -> None:
    """Run exactly ``ticks`` periodic updates (at t = 0, DT, ..., (ticks − 1) DT)."""
    sim = Simulator(system, context)
    sim.AdvanceTo((ticks - 0.5) * DT)


def test_predictor_predicts_directed_target():
    """With a flat prior, pushing the boom up from g0 makes g2 the target (subgoals and hold
    unconnected: the constructor's set is used and hold reads 0)."""
    sg = subgoal_set()
    sg = SubgoalSet(sg.subgoals, np.full((3, 3), 1.0 / 3.0))
    sys = IntentPredictor(sg, initial_last_visited=0)
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("state").FixValue(ctx, state(G0))
    sys.GetInputPort("operator_command").FixValue(ctx, BOOM)  # g2 − g0 has a boom part
    advance_ticks(sys, ctx, 100)
    assert sys.GetOutputPort("target_index").Eval(ctx)[0] == 2
    np.testing.assert_array_equal(sys.GetOutputPort("target").Eval(ctx), sg.subgoals[2])
    assert sys.GetOutputPort("confidence").Eval(ctx)[0] > 0.8
    assert sys.GetOutputPort("last_visited").Eval(ctx)[0] == 0


def test_predictor_prior_dominates_weak_evidence():
    """With the sequential prior T[0, 1] = 0.9, the same push keeps g1 (skip needs strong
    evidence: 0.9·e^−4 > 0.05·e^(4(cos 45° − 1)))."""
    sg = subgoal_set()
    sys = IntentPredictor(sg, initial_last_visited=0)
    ctx = sys.CreateDefaultContext()
    assert sys.GetOutputPort("target_index").Eval(ctx)[0] == 1  # from the prior T[0, :]
    sys.GetInputPort("state").FixValue(ctx, state(G0))
    sys.GetInputPort("operator_command").FixValue(ctx, BOOM)
    advance_ticks(sys, ctx, 100)
    assert sys.GetOutputPort("target_index").Eval(ctx)[0] == 1


def test_predictor_matches_pure_model():
    """The LeafSystem's state after N ticks equals N pure updates."""
    sg = subgoal_set()
    sys = IntentPredictor(sg, initial_last_visited=0)
    ctx = sys.CreateDefaultContext()
    u = np.array([0.1, 0.3, 0.6, -0.2])
    sys.GetInputPort("state").FixValue(ctx, state(G0 + 0.01))
    sys.GetInputPort("operator_command").FixValue(ctx, u)
    sys.GetInputPort("hold").FixValue(ctx, [0.0])
    sys.GetInputPort("subgoals").FixValue(ctx, AbstractValue.Make(sg))
    advance_ticks(sys, ctx, 7)
    pred = TransitionDirectionPredictor()
    s = pred.initial_state(sg, 0)
    for _ in range(7):
        s = pred.update(s, G0 + 0.01, u, sg, False, DT)
    np.testing.assert_allclose(sys.get_intent_state(ctx).belief, s.belief, rtol=1e-12)


def test_predictor_hold_input():
    """hold = 1 freezes target and confidence (Remark 3)."""
    sg = subgoal_set()
    sys = IntentPredictor(sg, initial_last_visited=0)
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("state").FixValue(ctx, state(G0))
    sys.GetInputPort("operator_command").FixValue(ctx, BOOM)
    sys.GetInputPort("hold").FixValue(ctx, [1.0])
    before = (
        sys.GetOutputPort("target_index").Eval(ctx)[0],
        sys.GetOutputPort("confidence").Eval(ctx)[0],
    )
    advance_ticks(sys, ctx, 100)
    after = (
        sys.GetOutputPort("target_index").Eval(ctx)[0],
        sys.GetOutputPort("confidence").Eval(ctx)[0],
    )
    assert before == after


class ConstantTargetModel:
    """A trivial swapped-in IntentModel: always predicts subgoal 2 with confidence 1."""

    def initial_state(self, subgoals, last_visited=None):
        return IntentState(np.eye(subgoals.num_subgoals)[2], -1, 2, subgoals.subgoals[2], 1.0)

    def update(self, state, q, u_h, subgoals, hold, dt):
        return IntentState(state.belief, 1, 2, subgoals.subgoals[2], 1.0)


def test_predictor_accepts_other_model():
    """Another IntentModel can be swapped in through the constructor."""
    sg = subgoal_set()
    sys = IntentPredictor(sg, model=ConstantTargetModel())
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("state").FixValue(ctx, state(G0))
    sys.GetInputPort("operator_command").FixValue(ctx, STICK)
    advance_ticks(sys, ctx, 3)
    assert sys.GetOutputPort("last_visited").Eval(ctx)[0] == 1
    assert sys.GetOutputPort("target_index").Eval(ctx)[0] == 2


def fixed_blender(p_conf=0.95, hold=0.0, feedthrough=True):
    sys = DscBlender(BlendParams(), direct_feedthrough=feedthrough)
    ctx = sys.CreateDefaultContext()
    q = np.array([0.0, 0.1, 1.2, 0.3])
    target = q + np.array([0.05, -0.1, 0.3, 0.0])
    u_h = np.array([0.2, -0.4, 0.8, 0.1])
    sys.GetInputPort("operator_command").FixValue(ctx, u_h)
    sys.GetInputPort("state").FixValue(ctx, state(q))
    sys.GetInputPort("target").FixValue(ctx, target)
    sys.GetInputPort("confidence").FixValue(ctx, [p_conf])
    sys.GetInputPort("hold").FixValue(ctx, [hold])
    return sys, ctx, q, target, u_h


def test_blender_matches_pure_core():
    """After one tick the outputs equal DscBlenderCore.update (eqs. 10–13)."""
    sys, ctx, q, target, u_h = fixed_blender()
    advance_ticks(sys, ctx, 1)
    core = DscBlenderCore(BlendParams())
    s = core.update(core.initial_state(), u_h, q, target, 0.95, False, DT)
    np.testing.assert_allclose(sys.GetOutputPort("assist_command").Eval(ctx), s.u_a)
    assert sys.GetOutputPort("blend_weight").Eval(ctx)[0] == pytest.approx(s.p)
    assert sys.GetOutputPort("oem").Eval(ctx)[0] == pytest.approx(s.omega)
    np.testing.assert_allclose(sys.GetOutputPort("blended_command").Eval(ctx), s.u_b)


def test_blender_feedthrough_of_operator_command():
    """blended_command uses the current u_h with the stored p* and u_a."""
    sys, ctx, *_ = fixed_blender()
    advance_ticks(sys, ctx, 1)
    p = sys.GetOutputPort("blend_weight").Eval(ctx)[0]
    u_a = sys.GetOutputPort("assist_command").Eval(ctx)
    new_u = np.array([-1.0, 0.0, 0.5, 0.5])
    sys.GetInputPort("operator_command").FixValue(ctx, new_u)
    np.testing.assert_allclose(
        sys.GetOutputPort("blended_command").Eval(ctx), (1 - p) * new_u + p * u_a
    )


def test_blender_zero_weight_is_transparent():
    """With p* = 0 (low confidence) blended_command equals u_h exactly, also before any tick."""
    sys, ctx, _, _, u_h = fixed_blender(p_conf=0.2)
    np.testing.assert_array_equal(sys.GetOutputPort("blended_command").Eval(ctx), u_h)
    advance_ticks(sys, ctx, 5)
    assert sys.GetOutputPort("blend_weight").Eval(ctx)[0] == 0.0
    np.testing.assert_array_equal(sys.GetOutputPort("blended_command").Eval(ctx), u_h)


def test_blender_without_feedthrough_holds_last_command():
    """direct_feedthrough=False outputs the u_b stored at the last update."""
    sys, ctx, *_ = fixed_blender(feedthrough=False)
    advance_ticks(sys, ctx, 1)
    before = sys.GetOutputPort("blended_command").Eval(ctx).copy()
    sys.GetInputPort("operator_command").FixValue(ctx, np.zeros(4))
    np.testing.assert_array_equal(sys.GetOutputPort("blended_command").Eval(ctx), before)


def test_blender_hold_fixes_weight():
    """hold = 1 gives p* = p_hold (Remark 3)."""
    sys, ctx, *_ = fixed_blender(hold=1.0)
    advance_ticks(sys, ctx, 3)
    assert sys.GetOutputPort("blend_weight").Eval(ctx)[0] == BlendParams().p_hold


def fixed_adjuster(q, u, target=1, last=0, beta=0.1):
    sg = subgoal_set()
    sys = SubgoalAdjuster(sg, AdjustParams(beta=beta))
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("state").FixValue(ctx, state(q))
    sys.GetInputPort("operator_command").FixValue(ctx, u)
    sys.GetInputPort("target_index").FixValue(ctx, [float(target)])
    sys.GetInputPort("last_visited").FixValue(ctx, [float(last)])
    return sg, sys, ctx


def test_adjuster_swai_shift():
    """A constant action inside the AEHR for T = 0.5 s moves the target by β a T (eq. 16–18)."""
    sg = subgoal_set()
    q_in = sg.subgoals[1] - 0.05 * JOINT_RANGE * STICK
    u = np.array([0.2, -0.3, 0.1, 0.4])
    sg, sys, ctx = fixed_adjuster(q_in, u)
    sim = Simulator(sys, ctx)
    sim.AdvanceTo(49.5 * DT)  # ticks at 0 … 0.49 s: 50 ticks inside
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    lo_hi = sys.GetOutputPort("aehr").Eval(ctx)
    assert np.all(lo_hi[:4] <= q_in) and np.all(q_in <= lo_hi[4:])
    sys.GetInputPort("state").FixValue(ctx, state(G0))  # leave the AEHR
    sim.AdvanceTo(50.5 * DT)
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 0.0
    out = sys.GetOutputPort("subgoals").Eval(ctx)
    np.testing.assert_allclose(out.subgoals[1], sg.subgoals[1] + 0.1 * V_MAX * u * 0.5)
    np.testing.assert_array_equal(out.subgoals[[0, 2]], sg.subgoals[[0, 2]])
    assert sys.get_subgoals(ctx) is out


@pytest.mark.parametrize(
    ("system", "port", "value", "match"),
    [
        ("adjuster", "state", state(np.array([0, 0, np.inf, 0])), "state"),
        ("predictor", "operator_command", np.array([0, 0, 3.0, 0]), "u_h"),
        ("adjuster", "target_index", np.array([7.0]), "target_index"),
    ],
)
def test_bad_port_values(system, port, value, match):
    """An infinite state, out-of-range commands and indices raise a ValueError naming the
    system (NaN on every port: tests/test_port_contracts.py)."""
    sg = subgoal_set()
    if system == "predictor":
        sys = IntentPredictor(sg, initial_last_visited=0)
    elif system == "blender":
        sys = fixed_blender()[0]
    else:
        sys = fixed_adjuster(G0, np.zeros(4))[1]
    ctx = sys.CreateDefaultContext()
    defaults = {
        "state": state(G0),
        "operator_command": np.zeros(4),
        "target": G0,
        "confidence": [0.5],
        "hold": [0.0],
        "target_index": [1.0],
        "last_visited": [0.0],
    }
    for i in range(sys.num_input_ports()):
        name = sys.get_input_port(i).get_name()
        if name in defaults:
            sys.get_input_port(i).FixValue(ctx, defaults[name])
    sys.GetInputPort(port).FixValue(ctx, value)
    with pytest.raises(ValueError, match=match):
        advance_ticks(sys, ctx, 1)


def test_unconnected_required_port():
    """An unconnected required input port raises Drake's error naming it."""
    sys = DscBlender()
    ctx = sys.CreateDefaultContext()
    with pytest.raises(RuntimeError, match="not connected"):
        advance_ticks(sys, ctx, 1)


def test_bad_constructor_arguments():
    """Empty or wrong-dimension subgoal sets and bad periods are rejected at construction."""
    with pytest.raises(ValueError, match="empty"):
        IntentPredictor(SubgoalSet.from_any(np.zeros((0, 4)), np.zeros((0, 0))))
    with pytest.raises(ValueError, match=r"shape \(K, 4\)"):
        SubgoalAdjuster(SubgoalSet.from_any(np.zeros((2, 3)), np.eye(2)))
    with pytest.raises(ValueError, match="period"):
        DscBlender(period=0.0)


class KinematicArm(LeafSystem):
    """Test plant: q ← q + v_max ⊙ u dt, output [q, v] from state."""

    def __init__(self, q0):
        super().__init__()
        self._u = self.DeclareVectorInputPort("command", 4)
        self._x = self.DeclareDiscreteState(np.concatenate([q0, np.zeros(4)]))
        self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)
        self.DeclareStateOutputPort("state", self._x)

    def _update(self, context, xd):
        x = context.get_discrete_state(self._x).get_value()
        v = V_MAX * np.clip(self._u.Eval(context), -1, 1)
        xd.get_mutable_vector(self._x).SetFromVector(np.concatenate([x[:4] + v * DT, v]))


class ScriptedOperator(LeafSystem):
    """Test operator: P-control toward a fixed cycle of goals; output from state."""

    def __init__(self, goals):
        super().__init__()
        self._goals = np.asarray(goals)
        self._state = self.DeclareVectorInputPort("state", 8)
        self._x = self.DeclareDiscreteState(5)  # [u (4), goal index]
        self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "operator_command", 4, self._calc, prerequisites_of_calc={self.xd_ticket()}
        )

    def _update(self, context, xd):
        x = context.get_discrete_state(self._x).get_value()
        q = self._state.Eval(context)[:4]
        k = int(x[4])
        err = self._goals[k] - q
        if np.max(np.abs(err) / JOINT_RANGE) < 0.015:
            k = (k + 1) % len(self._goals)
            err = self._goals[k] - q
        u = np.clip(3.0 * err / V_MAX, -1, 1)
        xd.get_mutable_vector(self._x).SetFromVector(np.concatenate([u, [k]]))

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(context.get_discrete_state(self._x).get_value()[:4])


def test_closed_loop_diagram_remark3():
    """Operator → predictor/blender → arm with the adjuster in the loop builds without an
    algebraic loop; while hold = 1 the logged target and p* stay constant, and the adjuster
    moves subgoals."""
    sg = subgoal_set()
    nominal = sg.subgoals.copy()
    b = DiagramBuilder()
    arm = b.AddSystem(KinematicArm(G0))
    op = b.AddSystem(ScriptedOperator(nominal[[1, 2, 0]] + 0.03 * JOINT_RANGE * BOOM))
    pred = b.AddSystem(IntentPredictor(sg, initial_last_visited=0))
    blend = b.AddSystem(DscBlender())
    adj = b.AddSystem(SubgoalAdjuster(sg, AdjustParams(beta=0.5)))
    x = arm.GetOutputPort("state")
    u_h = op.GetOutputPort("operator_command")
    b.Connect(x, op.GetInputPort("state"))
    for s in (pred, blend, adj):
        b.Connect(x, s.GetInputPort("state"))
        b.Connect(u_h, s.GetInputPort("operator_command"))
    b.Connect(adj.GetOutputPort("subgoals"), pred.GetInputPort("subgoals"))
    b.Connect(adj.GetOutputPort("hold"), pred.GetInputPort("hold"))
    b.Connect(adj.GetOutputPort("hold"), blend.GetInputPort("hold"))
    b.Connect(pred.GetOutputPort("target"), blend.GetInputPort("target"))
    b.Connect(pred.GetOutputPort("confidence"), blend.GetInputPort("confidence"))
    b.Connect(pred.GetOutputPort("target_index"), adj.GetInputPort("target_index"))
    b.Connect(pred.GetOutputPort("last_visited"), adj.GetInputPort("last_visited"))
    b.Connect(blend.GetOutputPort("blended_command"), arm.GetInputPort("command"))
    logs = {
        name: LogVectorOutput(port, b, publish_period=DT)
        for name, port in {
            "hold": adj.GetOutputPort("hold"),
            "target": pred.GetOutputPort("target_index"),
            "p": blend.GetOutputPort("blend_weight"),
        }.items()
    }
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(12.0)
    ctx = sim.get_context()
    data = {k: v.FindLog(ctx).data()[0] for k, v in logs.items()}
    hold = data["hold"] > 0.5
    assert hold.any() and (~hold).any()
    edges = np.flatnonzero(np.diff(hold.astype(int)))
    segments = np.split(np.arange(hold.size), edges + 1)
    held = [seg for seg in segments if hold[seg[0]]]
    assert len(held) >= 3
    for seg in held:
        # Outputs that react to hold lag it by one tick; check from the second sample on.
        inner = seg[1:]
        if inner.size:
            assert np.ptp(data["target"][inner]) == 0
            assert np.all(data["p"][inner] == BlendParams().p_hold)
    assert (data["p"] > 0).mean() > 0.3
    moved = adj.get_subgoals(adj.GetMyContextFromRoot(ctx)).subgoals
    assert np.any(np.abs(moved - nominal) > 1e-6)
