"""Tests of the SoilModel LeafSystem (sc_drake.systems.soil_system), with Drake."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.soil import Soil, SoilParams, TerrainView
from sc_drake.soil.cycle import DigCycle, cycle_trajectory, dig_height_for_volume
from sc_drake.systems.soil_system import SoilModel

DT = 0.01


def _cycle_q():
    z = dig_height_for_volume(Soil().terrain, 4e-4, DigCycle())
    return cycle_trajectory(z, DT)


def _diagram(q, **kwargs):
    """TrajectorySource([q, 0]) -> SoilModel, the samples at the soil's update times."""
    t = np.arange(len(q)) * DT
    x = np.hstack([q, np.zeros_like(q)]).T
    builder = DiagramBuilder()
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, x)))
    soil = builder.AddSystem(SoilModel(**kwargs))
    builder.Connect(src.get_output_port(), soil.get_input_port())
    return builder.Build(), soil, t[-1]


def _held_above_ground(soil: SoilModel, t_end: float) -> Simulator:
    """The simulator of ``soil`` alone, advanced to ``t_end`` s with the bucket held still
    above the ground (it owns the context)."""
    ctx = soil.CreateDefaultContext()
    x = np.zeros(8)
    x[:4] = [0.0, 0.6, 1.0, 0.0]
    soil.get_input_port(0).FixValue(ctx, x)
    sim = Simulator(soil, ctx)
    sim.AdvanceTo(t_end)
    return sim


@pytest.fixture(scope="module")
def one_cycle():
    """One scripted cycle simulated through the LeafSystem."""
    q = _cycle_q()
    diagram, soil_sys, t_end = _diagram(q)
    sim = Simulator(diagram)
    sim.AdvanceTo(t_end)
    return q, diagram, soil_sys, sim


def test_fixed_input_keeps_the_initial_terrain():
    """With the state input fixed above the ground, nothing is cut and outputs are initial."""
    s = SoilModel()
    sim = _held_above_ground(s, 0.5)
    ctx = sim.get_context()
    t = s.GetOutputPort("terrain").Eval(ctx)
    assert isinstance(t, TerrainView)
    np.testing.assert_array_equal(t.heights, Soil().terrain.heights)
    assert s.GetOutputPort("terrain_version").Eval(ctx)[0] == s.get_soil(ctx).version
    assert s.GetOutputPort("bucket_load").Eval(ctx)[0] == 0.0
    assert s.GetOutputPort("truck_load").Eval(ctx)[0] == 0.0


def test_cycle_through_the_system_matches_the_pure_soil(one_cycle):
    """A cycle fed through a TrajectorySource loads the truck exactly as the pure Soil does."""
    q, diagram, soil_sys, sim = one_cycle
    ref = Soil()
    for qk in q:
        ref.step(qk, dt=DT)
    ctx = soil_sys.GetMyContextFromRoot(sim.get_context())
    truck = soil_sys.GetOutputPort("truck_load").Eval(ctx)[0]
    assert truck > 3e-4
    assert truck == pytest.approx(ref.truck_volume, rel=1e-9)
    assert soil_sys.GetOutputPort("spilled").Eval(ctx)[0] == ref.spilled_volume
    assert soil_sys.get_soil(ctx).volume_error <= 1e-12
    np.testing.assert_allclose(
        soil_sys.GetOutputPort("terrain").Eval(ctx).heights, ref.terrain.heights, atol=1e-12
    )


def test_dirt_mass_is_volume_times_density(one_cycle):
    """dirt_mass = (bucket, truck, spilled) volumes × bulk density."""
    _, _, soil_sys, sim = one_cycle
    ctx = soil_sys.GetMyContextFromRoot(sim.get_context())
    m = soil_sys.GetOutputPort("dirt_mass").Eval(ctx)
    s = soil_sys.get_soil(ctx)
    rho = SoilParams().bulk_density
    np.testing.assert_allclose(
        m, rho * np.array([s.bucket_volume, s.truck_volume, s.spilled_volume]), rtol=1e-15
    )


def test_bucket_load_rises_while_digging():
    """Mid-dig, bucket_load is positive (as in the pure Soil) and the truck still empty."""
    q = _cycle_q()[:80]
    diagram, soil_sys, _ = _diagram(q)
    sim = Simulator(diagram)
    sim.AdvanceTo(79 * DT)
    ctx = soil_sys.GetMyContextFromRoot(sim.get_context())
    ref = Soil()
    for qk in q[:-1]:  # the update at t = 79 dt has not run yet at AdvanceTo(79 dt)
        ref.step(qk)
    load = soil_sys.GetOutputPort("bucket_load").Eval(ctx)[0]
    assert load > 5e-5
    assert load == pytest.approx(ref.bucket_volume, rel=1e-9)
    assert soil_sys.GetOutputPort("truck_load").Eval(ctx)[0] == 0.0


def test_terrain_output_is_an_immutable_snapshot():
    """The terrain output is read-only and keeps its values as the simulation goes on."""
    q = _cycle_q()
    diagram, soil_sys, t_end = _diagram(q)
    sim = Simulator(diagram)
    ctx = soil_sys.GetMyContextFromRoot(sim.get_context())
    before = soil_sys.GetOutputPort("terrain").Eval(ctx)
    version0 = soil_sys.GetOutputPort("terrain_version").Eval(ctx)[0]
    h0 = before.heights.copy()
    with pytest.raises(ValueError):
        before.heights[0, 0] = 1.0
    sim.AdvanceTo(2.0)
    after = soil_sys.GetOutputPort("terrain").Eval(ctx)
    np.testing.assert_array_equal(before.heights, h0)
    assert after.heights.min() < h0.min()
    assert soil_sys.GetOutputPort("terrain_version").Eval(ctx)[0] != version0


def test_bad_period_raises():
    """A non-positive period raises."""
    with pytest.raises(ValueError, match="period"):
        SoilModel(period=0.0)


def test_none_params_and_custom_period():
    """params=None means the defaults; the update period can differ from params.time_step."""
    s = SoilModel(None, period=0.02)
    assert s.params == SoilParams() and s.period == 0.02
    sim = _held_above_ground(s, 0.1)
    ctx = sim.get_context()
    assert s.GetOutputPort("truck_load").Eval(ctx)[0] == 0.0


def test_set_heights_resets_the_context_soil():
    """set_heights installs a new surface and it becomes the initial volume."""
    s = SoilModel()
    ctx = s.CreateDefaultContext()
    h = np.zeros(SoilParams().grid_shape)
    s.set_heights(ctx, h)
    assert s.GetOutputPort("terrain").Eval(ctx).heights.max() == 0.0
    assert s.get_soil(ctx).initial_volume == pytest.approx(0.6 * 0.4 * 0.3, rel=1e-12)
