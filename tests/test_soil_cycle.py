"""Acceptance tests of the soil model over 9 scripted dig-and-dump cycles (sc_drake.soil.cycle).

Pure numpy: joint trajectories through planar IK and forward kinematics, no plant.
"""

import math

import numpy as np
import pytest

from sc_drake.machine.conventions import NOMINAL_RATES
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.soil import Soil
from sc_drake.soil.cycle import (
    DigCycle,
    cycle_trajectory,
    cycle_waypoints,
    dig_height_for_volume,
    planar_ik,
    run_cycles,
    sample_waypoints,
    swept_volume_estimate,
)

N_CYCLES = 9


def _run(follow):
    soil = Soil()
    slopes = []

    def after(k, s):
        slopes.append((s.settled, s.max_slope_excess()))

    run = run_cycles(soil, N_CYCLES, follow_surface=follow, after_cycle=after)
    return soil, run, slopes


@pytest.fixture(scope="module")
def fixed():
    """9 cycles repeating the first cycle's joint poses."""
    return _run(False)


@pytest.fixture(scope="module")
def follow():
    """9 cycles whose poses follow the surface down."""
    return _run(True)


def test_planar_ik_round_trips_through_forward_kinematics():
    """planar_ik's joints put the edge at the requested (r, z) and pitch."""
    rng = np.random.default_rng(1)
    targets = rng.uniform([0.4, -0.15, -2.4], [0.6, 0.15, -1.0], size=(30, 3))
    for r, z, p in targets:
        q = np.concatenate([[0.3], planar_ik(r, z, p)])
        pts = forward_kinematics(q)
        assert math.hypot(*pts.bucket_tip[:2]) == pytest.approx(r, abs=1e-12)
        assert pts.bucket_tip[2] == pytest.approx(z, abs=1e-12)
        assert float(pts.bucket_pitch) == pytest.approx(p, abs=1e-12)
        assert q[2] > 0.0  # stick folded in


def test_planar_ik_bad_input_raises():
    """Out-of-reach or NaN targets raise ValueErrors."""
    with pytest.raises(ValueError, match="reach"):
        planar_ik(1.5, 0.0, -1.5)
    with pytest.raises(ValueError, match="finite"):
        planar_ik(float("nan"), 0.0, -1.5)


def test_sampled_trajectory_respects_rates():
    """sample_waypoints keeps every joint within rate_fraction of its nominal rate."""
    wp = cycle_waypoints(-0.05)
    q = sample_waypoints(wp, 0.01, 0.8)
    rate = np.abs(np.diff(q, axis=0)) / 0.01
    assert np.all(rate <= 0.8 * np.array(NOMINAL_RATES) + 1e-9)
    np.testing.assert_allclose(q[0], wp[0])
    np.testing.assert_allclose(q[-1], wp[-1])


def test_cycle_poses_are_reachable_and_dig_in_the_trench(fixed, follow):
    """Cycle joints stay within limits, the drag lies in the trench, the dump over the truck."""
    soil = Soil()
    cyc = DigCycle()
    for run in (fixed[1], follow[1]):
        for z in run.dig_z:
            q = cycle_trajectory(z, 0.01, cyc)
            assert np.all(q >= JOINT_LOWER) and np.all(q <= JOINT_UPPER)
            tips = forward_kinematics(q).bucket_tip
            wp = cycle_waypoints(z, cyc)
            drag = forward_kinematics(sample_waypoints(wp[1 : 1 + cyc.drag_points], 0.01))
            d = drag.bucket_tip
            assert len(d) > 30
            assert np.all(np.abs(d[:, 2] - z) < 5e-4)  # a straight drag at the dig height
            assert np.all((d[:, 0] > 0.42) & (d[:, 0] < 0.68))
            assert np.all(np.abs(d[:, 1]) < 1e-12)
            assert any(soil.params.site.over_truck(x, y) for x, y, _ in tips)


def test_volume_conserved_every_step(fixed, follow):
    """ground + bucket + truck + spilled equals the initial volume (rel. 1e-9) at every step."""
    for soil, run, _ in (fixed, follow):
        assert run.steps > 9 * 1000
        assert run.max_volume_error <= 1e-9
        assert soil.volume_error <= 1e-9


def test_slopes_at_repose_after_relaxation(fixed, follow):
    """At each cycle's end the terrain is relaxed: no 4-neighbour step above tan(repose)·cell."""
    for soil, _, slopes in (fixed, follow):
        tol = soil.params.relax_tolerance
        for settled, excess in slopes:
            assert settled
            assert excess <= tol
        assert soil.settle()
        assert soil.max_slope_excess() <= tol


def test_dumps_deliver_the_whole_bucket_to_the_truck(fixed, follow):
    """In the scripted cycle everything dug is dumped into the truck (none spilled)."""
    for soil, run, _ in (fixed, follow):
        np.testing.assert_allclose(run.dirt, run.peak_bucket, rtol=1e-12)
        assert soil.truck_volume == pytest.approx(run.dirt.sum(), rel=1e-12)
        assert soil.spilled_volume == 0.0
        assert soil.bucket_volume == 0.0


def test_fixed_pose_cycle_collects_less_as_the_trench_deepens(fixed):
    """Repeating the first cycle's joint poses, dirt per cycle falls >= 30 % first to last."""
    _, run, _ = fixed
    print("fixed-pose dirt per cycle (mL):", np.round(run.dirt * 1e6, 1))
    assert run.dirt[0] > 0.3e-3
    assert run.dirt[-1] <= 0.7 * run.dirt[0]
    assert np.all(np.diff(run.surface) <= 1e-9)  # the surface at the dig point never rises
    assert np.all(run.dig_z == run.dig_z[0])


def test_surface_following_cycle_keeps_its_dirt(follow):
    """Poses that follow the surface down keep dirt per cycle within 20 % of the first."""
    _, run, _ = follow
    print("surface-following dirt per cycle (mL):", np.round(run.dirt * 1e6, 1))
    assert np.all(np.abs(run.dirt / run.dirt[0] - 1.0) <= 0.2)
    assert np.all(np.diff(run.surface) < -1e-3)  # the trench deepens every cycle
    assert np.all(np.diff(run.dig_z) < 0.0)


def test_both_cycles_start_alike(fixed, follow):
    """The first cycle is the same joint script in both runs, so its dirt is identical."""
    assert fixed[1].dirt[0] == follow[1].dirt[0]


def test_dig_height_for_volume_inverts_the_estimate():
    """dig_height_for_volume returns the height whose swept-volume estimate is the target."""
    t = Soil().terrain
    z = dig_height_for_volume(t, 3e-4)
    assert swept_volume_estimate(t, z) == pytest.approx(3e-4, rel=1e-6)
    # flat floor at -0.02 over the strip: the estimate is w * L * (floor - z) by hand
    cyc = DigCycle()
    assert swept_volume_estimate(t, -0.03) == pytest.approx(
        0.08 * (cyc.r_start - cyc.r_end) * 0.01, rel=1e-9
    )
    with pytest.raises(ValueError, match="volume"):
        dig_height_for_volume(t, 0.0)
