"""System-level tests of the closed loop: modes wired as specified."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.closed_loop import ClosedLoop, ClosedLoopParts, build_closed_loop
from sc_drake.sim.scenario import Scenario
from sc_drake.sim.station import ExcavatorStation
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
    ed = ExcavatorStation(sc)
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    builder = DiagramBuilder()
    exc = builder.AddSystem(ed)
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


def test_build_closed_loop_returns_typed_parts_from_the_scenario():
    """build_closed_loop gives a typed ClosedLoop whose systems take the scenario's values."""
    from sc_drake.sim.scenario import MonitorConfig, SoilConfig

    sc = Scenario(
        mode="manual",
        soil=SoilConfig(capacity=4.0e-4),
        monitor=MonitorConfig(truck_swing=1.1),
    )
    op = OperatorModel(novice(1), seed=1, period=sc.control_period, max_cycles=1)
    loop = build_closed_loop(sc, op)
    assert isinstance(loop, ClosedLoop) and isinstance(loop, ClosedLoopParts)
    assert loop.mode == "manual" and loop.scenario is sc
    assert loop.predictor is None and loop.blender is None and loop.adjuster is None
    assert loop.soil.params.capacity == 4.0e-4 and loop.monitor.params.truck_swing == 1.1
    assert {"state", "operator_command", "blended_command", "truck_load"} <= set(loop.logs)


def test_scenario_yaml_round_trip_and_frozen():
    """A scenario dumps to YAML and loads back equal; configs are frozen, tuples stay tuples."""
    import dataclasses

    from sc_drake.sim.scenario import (
        PlantConfig,
        SharedControlConfig,
        dump_scenario,
        load_scenario,
    )

    sc = Scenario(
        name="x",
        mode="bsc_sa",
        plant=PlantConfig(initial_q=[0.1, 0.3, 1.4, 1.1]),
        shared_control=SharedControlConfig(preset="tuned", adjust={"beta": 0.02}),
    )
    assert sc.plant.initial_q == (0.1, 0.3, 1.4, 1.1)
    again = load_scenario(data=dump_scenario(sc))
    assert again == sc and isinstance(again.plant.initial_q, tuple)
    assert again.shared_control.to_params().adjust.beta == 0.02
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.mode = "manual"  # type: ignore[misc]
    partial = load_scenario(data="mode: bsc\nplant:\n  time_step: 0.004\n")
    assert partial.plant.time_step == 0.004 and partial.plant.pd_kp == Scenario().plant.pd_kp
    assert load_scenario(data="# nothing\n") == Scenario()
    with pytest.raises(ValueError, match="unknown"):
        load_scenario(data="plant:\n  wheels: 4\n")
    with pytest.raises(ValueError, match="betta"):
        SharedControlConfig(adjust={"betta": 0.0})


def test_oracle_intent_needs_a_simulated_operator():
    """The oracle reads the operator's own goal: an operator without an 'intended_target'
    output (scripted levers, a person's device) is refused with a clear error."""
    from sc_drake.control.subgoals import SubgoalSet
    from sc_drake.sim.scenario import SharedControlConfig
    from sc_drake.systems.operator_system import ScriptedLevers

    q = np.array([0.0, 0.5, 1.0, 0.5])
    subgoals = SubgoalSet(np.stack([q, q + [0.0, 0.2, 0.0, 0.0]]), np.full((2, 2), 0.5))
    levers = ScriptedLevers([0.0, 1.0], [[0.0] * 4], 0.02)
    scenario = Scenario(mode="bsc", shared_control=SharedControlConfig(intent_source="oracle"))
    with pytest.raises(ValueError, match="intended_target"):
        build_closed_loop(scenario, levers, subgoals)
