"""The HydraulicActuator LeafSystem (FixValue/Eval) and the C++ reference hold between its
updates, alone and in a diagram."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sc_drake.machine.hydraulics import HydraulicModel, HydraulicParams
from sc_drake.sim.scenario import HydraulicsConfig, PlantConfig, Scenario
from sc_drake.systems.hydraulic_actuator import HydraulicActuator, reference_hold

Q0 = np.array([0.1, -0.4, 1.2, 0.6])
U = np.array([0.8, -0.6, 0.5, 1.0])


@pytest.mark.parametrize("u", [[1.7, -2.5, -0.0, 0.3], [-1.0, 1.0, 1e-3, -0.02]])
def test_update_clips_as_the_model_does(u):
    """A command beyond [-1, 1] is clipped by the system as the model's own check clips it:
    the same reference and rate bit for bit (the system hands the model a clipped command)."""
    act = HydraulicActuator(initial_q=Q0)
    ctx = act.CreateDefaultContext()
    act.GetInputPort("valve_command").FixValue(ctx, np.array(u))
    ctx.SetDiscreteState(act.EvalUniquePeriodicDiscreteUpdate(ctx))
    spool, q, rate = HydraulicModel().step(np.zeros(4), Q0, np.array(u))
    np.testing.assert_array_equal(act.GetOutputPort("reference").Eval(ctx), q)
    np.testing.assert_array_equal(act.GetOutputPort("rate").Eval(ctx), rate)
    np.testing.assert_array_equal(act.GetOutputPort("flows").Eval(ctx), act.model.flows(spool))


def test_update_matches_the_pure_model():
    """One forced discrete update gives the model's step; the state ports show it."""
    act = HydraulicActuator(initial_q=Q0)
    ctx = act.CreateDefaultContext()
    act.GetInputPort("valve_command").FixValue(ctx, U)
    np.testing.assert_array_equal(act.GetOutputPort("reference").Eval(ctx), Q0)
    np.testing.assert_array_equal(act.GetOutputPort("rate").Eval(ctx), np.zeros(4))
    new = act.EvalUniquePeriodicDiscreteUpdate(ctx)
    ctx.SetDiscreteState(new)
    spool, q, rate = HydraulicModel().step(np.zeros(4), Q0, U)
    np.testing.assert_array_equal(act.GetOutputPort("reference").Eval(ctx), q)
    np.testing.assert_array_equal(act.GetOutputPort("rate").Eval(ctx), rate)
    np.testing.assert_array_equal(act.GetOutputPort("flows").Eval(ctx), act.model.flows(spool))
    np.testing.assert_array_equal(act.reference(ctx), q)
    assert act.GetOutputPort("cylinder_lengths").Eval(ctx).shape == (3,)


def test_initial_reference_is_clipped_to_the_strokes():
    act = HydraulicActuator(initial_q=np.array([0.0, -10.0, 10.0, 0.0]))
    q = act.initial_reference(np.array([0.0, -10.0, 10.0, 0.0]))
    assert q[1] == act.model.lower[1] and q[2] == act.model.upper[2]


def test_hold_ramps_to_each_period_end():
    """What the plant reads at the j-th plant step of period k is the previous period's end
    reference plus j plant steps of period k's rate (worked out from the model's steps); at
    the period's end it lands on the actuator's reference. (After ``AdvanceTo(t)`` the context
    holds the values before the updates at t: what the plant's update at t reads.)"""
    h, dt = 0.02, 0.005
    builder = DiagramBuilder()
    act = builder.AddSystem(HydraulicActuator(HydraulicParams(period=h), initial_q=Q0))
    hold = builder.AddSystem(reference_hold(h, dt, Q0))
    src = builder.AddSystem(ConstantVectorSource(U))
    builder.Connect(src.get_output_port(), act.GetInputPort("valve_command"))
    builder.Connect(act.GetOutputPort("rate"), hold.get_input_port())
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    hold_ctx = hold.GetMyContextFromRoot(ctx)
    act_ctx = act.GetMyContextFromRoot(ctx)
    model = HydraulicModel(HydraulicParams(period=h))
    spool, q_end = np.zeros(4), Q0.copy()
    sim.Initialize()
    np.testing.assert_array_equal(hold.get_output_port().Eval(hold_ctx), np.r_[Q0, np.zeros(4)])
    for k in range(6):
        spool, q_next, rate = model.step(spool, q_end, U)  # the update at t = k h
        for j in range(1, 5):
            sim.AdvanceTo((4 * k + j) * dt)
            y = hold.get_output_port().Eval(hold_ctx)
            np.testing.assert_allclose(y[:4], q_end + j * dt * rate, rtol=0, atol=1e-14)
            np.testing.assert_array_equal(y[4:], rate)
            np.testing.assert_array_equal(act.GetOutputPort("reference").Eval(act_ctx), q_next)
        np.testing.assert_allclose(y[:4], q_next, rtol=0, atol=1e-14)
        q_end = q_next


def test_hold_needs_a_whole_number_of_plant_steps():
    with pytest.raises(ValueError, match="whole multiple"):
        reference_hold(0.02, 0.003, Q0)
    with pytest.raises(ValueError, match="hydraulics.period"):
        Scenario(plant=PlantConfig(time_step=0.003), hydraulics=HydraulicsConfig(period=0.02))
