"""System-level tests of the closed loop (issue 6): modes wired as specified."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.builder import Scenario, make_excavator_diagram
from sc_drake.sim.closed_loop import build_closed_loop
from sc_drake.systems.operator_system import OperatorModel


def test_manual_mode_is_transparent_and_matches_direct_drive():
    """manual: u_b = u_h exactly, and the plant follows the same trajectory driven directly."""
    sc = Scenario(mode="manual")
    op = OperatorModel(SKILLED, seed=5, period=sc.control_period, max_cycles=1)
    loop = build_closed_loop(sc, op)
    sim = Simulator(loop.diagram)
    sim.AdvanceTo(6.0)
    ctx = sim.get_context()
    t, u_h = loop.log(ctx, "operator_command")
    _, u_b = loop.log(ctx, "blended_command")
    np.testing.assert_array_equal(u_b, u_h)
    _, x_loop = loop.log(ctx, "state")
    assert np.ptp(u_h, axis=0).max() > 0.5, "the operator moved the levers"

    # Replay the operator's commands open loop into the excavator diagram alone.
    ed = make_excavator_diagram(sc)
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    builder = DiagramBuilder()
    exc = builder.AddSystem(ed.diagram)
    # A sample logged at t_k is the operator's output before its update at t_k (Drake
    # publishes at the end of a step). The operator's unrestricted update at t_k runs before
    # the hydraulics' discrete update at t_k, which therefore reads the sample logged at
    # t_{k+1}. Breaks half a period early keep rounding of t_k from picking the wrong segment.
    h = sc.control_period
    breaks = np.concatenate([t - 1.5 * h, [t[-1] - h / 2]])
    values = np.vstack([u_h, u_h[-1:]]).T
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values)))
    builder.Connect(src.get_output_port(), exc.GetInputPort("valve_command"))
    logger = LogVectorOutput(exc.GetOutputPort("state"), builder, sc.control_period)
    d = builder.Build()
    sim2 = Simulator(d)
    sim2.AdvanceTo(6.0)
    x_direct = logger.FindLog(sim2.get_context()).data().T
    n = min(len(x_direct), len(x_loop))
    np.testing.assert_allclose(x_direct[:n], x_loop[:n], atol=1e-9)


def test_assisted_modes_need_subgoals_and_valid_mode():
    """bsc without subgoals, or an unknown mode, is a clear error."""
    op = OperatorModel(novice(1), seed=1)
    with pytest.raises(ValueError, match="needs a subgoal set"):
        build_closed_loop(Scenario(mode="bsc"), op)
    with pytest.raises(ValueError, match="mode"):
        Scenario(mode="auto")
