"""TaskMonitor: cycles and dirt per cycle counted from observation."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.systems.task_monitor import TaskMonitor
from sc_drake.task.monitor import MonitorParams, score_log


def _two_cycles():
    """Swing out to the truck and back twice; the truck gains 0.4 L then 0.1 L."""
    t = np.arange(0.0, 40.0, 0.01)
    swing = np.where((t > 8) & (t < 14), 1.5, 0.0) + np.where((t > 25) & (t < 30), 1.5, 0.0)
    load = np.where(t > 11, 4e-4, 0.0) + np.where(t > 27, 1e-4, 0.0)
    return t, swing, load


def test_cycles_by_hand():
    """Two out-and-back swings give two cycles ending on the return, with the truck's gain."""
    t, swing, load = _two_cycles()
    cycles = score_log(t, swing, load)
    assert [c.index for c in cycles] == [1, 2]
    assert cycles[0].t_start == 0.0 and cycles[0].t_end == pytest.approx(14.0, abs=0.011)
    assert cycles[1].t_start == cycles[0].t_end
    assert cycles[1].t_end == pytest.approx(30.0, abs=0.011)
    assert cycles[0].dirt_m3 == pytest.approx(4e-4)
    assert cycles[1].dirt_kg == pytest.approx(1e-4 * 1600.0)
    assert cycles[1].dirt_lb == pytest.approx(0.16 * 2.2046226, rel=1e-6)


def test_no_return_no_cycle_and_bad_input():
    """An arm still over the truck has not finished its cycle; bad logs are rejected."""
    t = np.arange(0, 5, 0.1)
    assert score_log(t, np.full(t.shape, 1.5), np.zeros(t.shape)) == []
    with pytest.raises(ValueError, match="increase"):
        score_log([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite"):
        score_log([0.0, 1.0], [0.0, np.nan], [0.0, 0.0])
    with pytest.raises(ValueError, match="equal-length"):
        score_log([0.0, 1.0], [0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="return_swing"):
        MonitorParams(truck_swing=0.2, return_swing=0.3)


def test_leaf_system_matches_log_scoring():
    """The TaskMonitor LeafSystem counts the same cycles as score_log on the same signals."""
    t, swing, load = _two_cycles()
    builder = DiagramBuilder()
    x = np.zeros((8, t.size))
    x[0] = swing
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, x)))
    ld = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, load[None, :])))
    mon = builder.AddSystem(TaskMonitor())
    builder.Connect(src.get_output_port(), mon.GetInputPort("state"))
    builder.Connect(ld.get_output_port(), mon.GetInputPort("truck_load"))
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(39.0)
    ctx = mon.GetMyContextFromRoot(sim.get_context())
    assert mon.GetOutputPort("cycle").Eval(ctx)[0] == 2
    expected = score_log(t, swing, load)
    assert mon.GetOutputPort("last_cycle_dirt").Eval(ctx)[0] == pytest.approx(expected[1].dirt_kg)
    assert mon.GetOutputPort("last_cycle_time").Eval(ctx)[0] == pytest.approx(
        expected[1].cycle_time, abs=0.011
    )
