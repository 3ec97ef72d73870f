"""Tests of sc_drake.systems.operator_system.OperatorModel (Drake LeafSystem)."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.params import SKILLED, novice
from sc_drake.operators.plan import PHASES, FlatTerrain, TaskParams
from sc_drake.systems.operator_system import OperatorModel

DT = 0.01
Q_HOME = np.array([0.0, 0.6, 1.3, 0.6])
V_MAX = np.array([1.0, 0.45, 1.0, 1.0])


class StandInPlant(LeafSystem):
    """Test stand-in machine: spool lag, dead band, rate v_max·u integration, joint limits.

    Discrete state [q (4), v (4), spool (4)]; output ``state`` = [q, v].
    """

    def __init__(self, q0=Q_HOME):
        super().__init__()
        self._u = self.DeclareVectorInputPort("valve_command", 4)
        self._x = self.DeclareDiscreteState(np.concatenate([q0, np.zeros(8)]))
        self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "state", 8, self._calc, prerequisites_of_calc={self.discrete_state_ticket(self._x)}
        )

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._x).get_value()
        q, spool = x[:4], x[8:]
        u = self._u.Eval(context)
        spool = spool + (u - spool) * (1.0 - np.exp(-DT / 0.05))
        opening = np.sign(spool) * np.clip((np.abs(spool) - 0.1) / 0.9, 0.0, 1.0)
        q_new = np.clip(q + V_MAX * opening * DT, JOINT_LOWER, JOINT_UPPER)
        discrete_state.get_mutable_vector(self._x).SetFromVector(
            np.concatenate([q_new, (q_new - q) / DT, spool])
        )

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(context.get_discrete_state(self._x).get_value()[:8])


def build(skill=SKILLED, seed=0, max_cycles=1, terrain=None, load=None):
    """Operator ↔ stand-in plant diagram with command and phase loggers."""
    b = DiagramBuilder()
    op = b.AddSystem(OperatorModel(skill, seed, period=DT, max_cycles=max_cycles))
    plant = b.AddSystem(StandInPlant())
    b.Connect(op.GetOutputPort("operator_command"), plant.get_input_port(0))
    b.Connect(plant.GetOutputPort("state"), op.GetInputPort("state"))
    if load is not None:
        src = b.AddSystem(ConstantVectorSource([load]))
        b.Connect(src.get_output_port(), op.GetInputPort("bucket_load"))
    u_log = LogVectorOutput(op.GetOutputPort("operator_command"), b, DT)
    phase_log = LogVectorOutput(op.GetOutputPort("phase"), b, DT)
    diagram = b.Build()
    return diagram, op, u_log, phase_log, terrain


def test_fixed_inputs_give_a_bounded_command_toward_the_first_goal():
    """With FixValue inputs the operator aims at the position goal over the flat default."""
    op = OperatorModel(SKILLED, seed=0)
    ctx = op.CreateDefaultContext()
    op.GetInputPort("state").FixValue(ctx, np.concatenate([Q_HOME, np.zeros(4)]))
    assert np.all(np.isnan(op.GetOutputPort("intended_target").Eval(ctx)))
    np.testing.assert_array_equal(op.GetOutputPort("operator_command").Eval(ctx), np.zeros(4))
    sim = Simulator(op, ctx)
    sim.AdvanceTo(1.0)
    target = op.GetOutputPort("intended_target").Eval(ctx)
    assert op.phase_name(ctx) == "position"
    assert op.GetOutputPort("phase").Eval(ctx)[0] == PHASES.index("position")
    tip_z = forward_kinematics(target).bucket_tip[2]
    assert tip_z == pytest.approx(0.0 + TaskParams().position_clearance, abs=0.015)
    u = op.GetOutputPort("operator_command").Eval(ctx)
    assert np.all(np.abs(u) <= 1.0) and np.any(np.abs(u) > 0.05)


def test_connected_terrain_moves_the_dig_goal():
    """A terrain view fixed on the port replaces the flat default: goals follow its surface."""
    tips = []
    for view in (None, FlatTerrain(-0.10)):
        op = OperatorModel(SKILLED, seed=0)
        ctx = op.CreateDefaultContext()
        op.GetInputPort("state").FixValue(ctx, np.concatenate([Q_HOME, np.zeros(4)]))
        if view is not None:
            op.GetInputPort("terrain").FixValue(ctx, AbstractValue.Make(view))
        Simulator(op, ctx).AdvanceTo(0.05)
        tips.append(forward_kinematics(op.GetOutputPort("intended_target").Eval(ctx)).bucket_tip)
    # same seed, same aiming error: the goal moves down by exactly the surface difference
    assert tips[1][2] - tips[0][2] == pytest.approx(-0.10, abs=1e-9)


def test_closed_loop_cycle_with_a_stand_in_plant():
    """In a diagram with a stand-in plant the skilled operator completes a cycle and stops."""
    diagram, op, u_log, phase_log, _ = build(max_cycles=1)
    sim = Simulator(diagram)
    sim.AdvanceTo(40.0)
    ctx = op.GetMyContextFromRoot(sim.get_context())
    (rec,) = op.cycle_records(ctx)
    assert rec.outcome == "completed"
    assert [p.outcome for p in rec.phases] == ["reached"] * len(PHASES)
    assert op.GetOutputPort("cycle").Eval(ctx)[0] == 1.0
    assert op.phase_name(ctx) == "done"
    rows = op.target_rows(ctx)
    assert [r["phase"] for r in rows] == list(PHASES)
    u = u_log.FindLog(sim.get_context()).data()
    assert np.max(np.abs(u)) <= 1.0
    phases = phase_log.FindLog(sim.get_context()).data()[0]
    assert set(np.unique(phases)) == set(range(len(PHASES) + 1))


def test_context_reset_replays_identically_and_seeds_differ():
    """Resetting the context replays the same commands; another seed gives other commands."""

    def commands(seed, reuse=None):
        diagram, op, u_log, _, _ = build(skill=novice(3), seed=seed, max_cycles=None)
        sim = Simulator(diagram)
        sim.AdvanceTo(4.0)
        first = u_log.FindLog(sim.get_context()).data().copy()
        ctx = sim.get_mutable_context()
        ctx.SetTime(0.0)
        diagram.SetDefaultContext(ctx)
        u_log.FindMutableLog(ctx).Clear()
        sim.Initialize()
        sim.AdvanceTo(4.0)
        return first, u_log.FindLog(ctx).data()

    a, a_again = commands(3)
    np.testing.assert_array_equal(a, a_again)
    b, _ = commands(4)
    assert not np.array_equal(a, b)


def test_observed_load_holds_the_dump_until_the_bucket_empties():
    """A bucket that never empties keeps the dump open up to dump_wait_max, else dump_dwell."""
    durations = []
    for load in (None, 2e-4):
        diagram, op, *_ = build(max_cycles=1, load=load)
        sim = Simulator(diagram)
        sim.AdvanceTo(40.0)
        (rec,) = op.cycle_records(op.GetMyContextFromRoot(sim.get_context()))
        dump = next(p for p in rec.phases if p.phase == "dump")
        durations.append(dump.end_time - dump.start_time)
    assert durations[1] > durations[0] + 0.5 * (SKILLED.dump_wait_max - SKILLED.dump_dwell)


def test_bad_state_input_raises():
    """A NaN machine state on the input port raises a ValueError naming the port."""
    op = OperatorModel(SKILLED, seed=0)
    ctx = op.CreateDefaultContext()
    op.GetInputPort("state").FixValue(ctx, np.full(8, np.nan))
    with pytest.raises(ValueError, match="state"):
        Simulator(op, ctx).AdvanceTo(0.05)
