"""Tests of sc_drake.soil.model: cutting, carrying, spilling, dumping, conservation, input."""

import copy
import math

import numpy as np
import pytest

from sc_drake.machine.kinematics import bucket_holds_soil, forward_kinematics
from sc_drake.soil import Soil, SoilParams, edge_pose
from sc_drake.soil.cycle import edge_q

FLAT = SoilParams(capacity=1e-3)
LAT0 = np.array([0.0, 1.0])  # edge direction at swing 0
CURLED = -2.8  # bucket pitch with the opening facing up (elevation ~71°)
OPEN = -0.2  # bucket pitch with the opening facing down (elevation ~-78°)


def _flat_soil(params=FLAT, z=0.0):
    s = Soil(params)
    s.reset(np.full(params.grid_shape, z))
    return s


def _drag(soil, x_from, x_to, z, step=0.002, y=0.0, pitch=-1.6, lateral=LAT0):
    n = max(1, int(round(abs(x_to - x_from) / step)))
    for k in range(n + 1):
        x = x_from + (x_to - x_from) * k / n
        soil.step_edge(np.array([x, y, z]), lateral, pitch)


def _fill(soil, depth=0.02):
    """Drag through the flat ground at y=0 and lift the edge out, curled."""
    _drag(soil, 0.70, 0.45, -depth)
    soil.step_edge(np.array([0.45, 0.0, 0.05]), LAT0, CURLED)
    return soil.bucket_volume


def test_edge_pose_matches_forward_kinematics():
    """edge_pose's scalar chain agrees with kinematics.forward_kinematics to 1e-12."""
    rng = np.random.default_rng(0)
    for q in rng.uniform([-2, -0.7, 0.5, -0.7], [2, 0.9, 2.5, 1.8], size=(50, 4)):
        e = edge_pose(q)
        pts = forward_kinematics(q)
        np.testing.assert_allclose(e.center, pts.bucket_tip, atol=1e-12)
        assert e.bucket_pitch == pytest.approx(float(pts.bucket_pitch), abs=1e-12)
        np.testing.assert_allclose(e.lateral, [-math.sin(q[0]), math.cos(q[0])], atol=1e-15)


def test_initial_volume_is_the_sum_over_cells():
    """initial_volume = c² Σ (h - floor), worked out from the terrain, and nothing is loaded."""
    s = Soil()
    h = s.terrain.heights
    assert s.initial_volume == pytest.approx(25e-6 * np.sum(h + 0.3), rel=1e-13)
    assert s.bucket_volume == s.truck_volume == s.spilled_volume == 0.0
    assert s.volume_error == 0.0


@pytest.mark.parametrize("step", [0.001, 0.003, 0.007])
@pytest.mark.parametrize("swing", [0.0, 0.2, -0.25])
def test_edge_through_block_removes_analytic_volume(step, swing):
    """An edge dragged 0.2 m at 20 mm depth through flat soil removes w·L·d within 2 %."""
    s = _flat_soil()
    u = np.array([math.cos(swing), math.sin(swing)])
    lat = np.array([-math.sin(swing), math.cos(swing)])
    n = int(round(0.2 / step))
    for k in range(n + 1):
        r = 0.65 - 0.2 * k / n
        s.step_edge(np.array([*(r * u), -0.02]), lat, -1.6)
    expected = 0.08 * 0.2 * 0.02
    assert s.bucket_volume == pytest.approx(expected, rel=0.02)
    assert s.ground_volume == pytest.approx(s.initial_volume - s.bucket_volume, rel=1e-14)
    # the cut strip is at the edge height, cells beside it untouched
    t = s.terrain
    assert t.height_at(0.55 * u[0], 0.55 * u[1]) == pytest.approx(-0.02, abs=1e-12)
    assert t.height_at(0.55 * u[0] - 0.06 * lat[0], 0.55 * u[1] - 0.06 * lat[1]) == 0.0


def test_edge_through_finite_block_removes_its_slice():
    """An edge passing 10 mm above the floor through a 30 mm block removes w × 0.1 m × 20 mm."""
    p = SoilParams(capacity=1e-3, relax_sweeps=0)
    s = Soil(p)
    xs, ys = s.terrain.xs, s.terrain.ys
    h = np.zeros(p.grid_shape)
    block = (xs[:, None] > 0.5) & (xs[:, None] < 0.6) & (np.abs(ys[None, :]) < 0.1)
    h[block] = 0.03
    s.reset(h)
    _drag(s, 0.70, 0.40, 0.01, step=0.003)
    assert s.bucket_volume == pytest.approx(0.08 * 0.1 * 0.02, rel=0.02)
    assert s.terrain.height_at(0.55, 0.0) == pytest.approx(0.01)
    assert s.terrain.height_at(0.55, 0.07) == pytest.approx(0.03)  # beside the edge
    assert s.terrain.height_at(0.45, 0.0) == 0.0  # the floor below the edge is untouched


def test_cut_follows_a_sloped_edge_path():
    """An edge descending linearly leaves a surface at its height along the path (wedge)."""
    s = _flat_soil()
    n = 100
    for k in range(n + 1):
        x = 0.70 - 0.2 * k / n
        s.step_edge(np.array([x, 0.0, -0.04 * k / n]), LAT0, -1.6)
    t = s.terrain
    for x in (0.55, 0.60, 0.65):
        assert t.height_at(x, 0.0) == pytest.approx(-0.04 * (0.70 - x) / 0.2, abs=4e-4)
    # wedge volume w * L * d / 2
    assert s.bucket_volume == pytest.approx(0.08 * 0.2 * 0.04 / 2, rel=0.02)


def test_plunge_without_motion_across_the_edge_cuts_nothing():
    """A purely vertical plunge, or a move along the edge, cuts nothing (documented)."""
    s = _flat_soil()
    for z in np.linspace(0.02, -0.05, 30):
        s.step_edge(np.array([0.5, 0.0, z]), LAT0, -1.6)
    for y in np.linspace(0.0, 0.05, 10):
        s.step_edge(np.array([0.5, y, -0.05]), LAT0, -1.6)
    assert s.bucket_volume == 0.0
    assert s.edge_in_soil


def test_jump_longer_than_max_sweep_cuts_nothing():
    """An edge that jumps farther than max_sweep in one step (a teleport) cuts nothing."""
    s = _flat_soil()
    s.step_edge(np.array([0.70, 0.0, -0.02]), LAT0, -1.6)
    s.step_edge(np.array([0.64, 0.0, -0.02]), LAT0, -1.6)  # 60 mm > 50 mm
    assert s.bucket_volume == 0.0
    s.step_edge(np.array([0.60, 0.0, -0.02]), LAT0, -1.6)  # 40 mm: cuts
    assert s.bucket_volume == pytest.approx(0.08 * 0.04 * 0.02, rel=0.02)


def test_caller_arrays_are_copied():
    """Mutating the caller's centre array after a step does not change the recorded pose."""
    s = _flat_soil()
    c = np.array([0.70, 0.0, -0.02])
    s.step_edge(c, LAT0, -1.6)
    c[0] = 0.60
    s.step_edge(np.array([0.69, 0.0, -0.02]), LAT0, -1.6)
    assert s.bucket_volume == pytest.approx(0.08 * 0.01 * 0.02, rel=0.02)


def test_capacity_caps_the_cut_and_conserves_volume():
    """Cutting more than the capacity fills the bucket exactly and leaves the rest in place."""
    p = SoilParams(capacity=2e-4)
    s = _flat_soil(p)
    _drag(s, 0.70, 0.40, -0.03)  # 0.72 L available
    assert s.bucket_volume == pytest.approx(2e-4, rel=1e-12)
    assert s.ground_volume + s.bucket_volume == pytest.approx(s.initial_volume, rel=1e-14)


def test_bucket_outside_map_cuts_nothing():
    """An edge dragged below ground outside the map cuts nothing and changes no volume."""
    s = Soil()
    v0 = s.ground_volume
    _drag(s, 0.20, 0.05, -0.05)  # x < map_x[0] = 0.25
    s.lift_off()
    _drag(s, 0.60, 0.40, -0.05, y=0.35)  # y > map_y[1] = 0.2
    assert s.bucket_volume == 0.0
    assert s.ground_volume == v0
    assert s.terrain.height_at(0.1, 0.0) == s.params.site.ground_z


def test_edge_half_over_the_map_border_cuts_the_inside_half():
    """An edge centred on the map's y border cuts only the half of its width inside the map."""
    s = _flat_soil()
    _drag(s, 0.65, 0.45, -0.02, y=0.2)
    assert s.bucket_volume == pytest.approx(0.5 * 0.08 * 0.2 * 0.02, rel=0.02)


def test_dump_over_truck_adds_exactly_the_bucket_content():
    """Opening the bucket over the truck bed moves exactly its content into truck_volume."""
    s = _flat_soil()
    v = _fill(s)
    assert v > 1e-4
    ground = s.ground_volume
    s.lift_off()
    over = np.array([0.0, 0.6, 0.2])
    lat = np.array([-1.0, 0.0])
    for _ in range(5):  # carried curled: nothing leaves
        s.step_edge(over, lat, CURLED)
    assert s.bucket_volume == v
    for _ in range(200):
        s.step_edge(over, lat, OPEN)
    assert s.bucket_volume == 0.0
    assert s.truck_volume == pytest.approx(v, rel=1e-14)
    assert s.ground_volume == pytest.approx(ground, rel=1e-14)
    assert s.spilled_volume == 0.0
    assert s.truck_mass == pytest.approx(v * 1600.0)


def test_dump_rate_is_the_spill_rate():
    """An open bucket pours spill_rate·dt per step until empty."""
    s = _flat_soil()
    v = _fill(s)
    s.lift_off()
    over, lat = np.array([0.0, 0.6, 0.2]), np.array([-1.0, 0.0])
    s.step_edge(over, lat, OPEN, dt=0.01)
    assert s.truck_volume == pytest.approx(FLAT.spill_rate * 0.01, rel=1e-12)
    assert s.bucket_volume == pytest.approx(v - FLAT.spill_rate * 0.01, rel=1e-12)


def test_dump_over_ground_adds_it_to_the_ground_under_the_edge():
    """Dumping over the map (not the truck) adds the bucket content to the ground under it."""
    s = _flat_soil()
    v = _fill(s)
    ground = s.ground_volume
    before = s.terrain.height_at(0.33, 0.1)
    s.lift_off()
    for _ in range(300):
        s.step_edge(np.array([0.33, 0.1, 0.12]), LAT0, OPEN)
    assert s.bucket_volume == 0.0 and s.truck_volume == 0.0 and s.spilled_volume == 0.0
    assert s.ground_volume == pytest.approx(ground + v, rel=1e-13)
    assert s.terrain.height_at(0.33, 0.1) > before + 0.005


def test_dump_outside_map_and_truck_is_spilled():
    """Dumping where there is neither map nor truck counts the content as spilled."""
    s = _flat_soil()
    v = _fill(s)
    s.lift_off()
    for _ in range(300):
        s.step_edge(np.array([0.1, -0.5, 0.1]), LAT0, OPEN)
    assert s.spilled_volume == pytest.approx(v, rel=1e-14)
    assert s.spilled_mass == pytest.approx(v * 1600.0)
    assert s.volume_error <= 1e-12


def test_dump_disc_across_map_border_splits_ground_and_spilled():
    """A pour whose disc straddles the map edge puts the in-map share on the ground."""
    s = _flat_soil()
    v = _fill(s)
    ground = s.ground_volume
    s.lift_off()
    for _ in range(300):
        s.step_edge(np.array([0.5, 0.2 - 1e-4, 0.1]), LAT0, OPEN)
    assert 0.2 * v < s.spilled_volume < 0.5 * v
    assert s.ground_volume - ground + s.spilled_volume == pytest.approx(v, rel=1e-12)


def test_tilted_bucket_spills_down_to_what_it_can_hold():
    """Partly tilted in the air, the bucket spills to holdable_volume(e), no further."""
    p = SoilParams(capacity=1e-3)
    s = _flat_soil(p)
    v = _fill(s, depth=0.04)
    s.lift_off()
    pitch = -1.7
    e = math.asin(-math.cos(pitch))
    hold = p.holdable_volume(e)
    assert 0.0 < hold < v
    for _ in range(500):
        s.step_edge(np.array([0.33, 0.0, 0.1]), LAT0, pitch)
    assert s.bucket_volume == pytest.approx(hold, rel=1e-12)
    assert s.ground_volume + s.bucket_volume == pytest.approx(s.initial_volume, rel=1e-13)
    assert bool(bucket_holds_soil(pitch, p.dump_angle))


def test_curled_bucket_holds_its_content():
    """A bucket curled past full_angle keeps everything while carried."""
    s = _flat_soil()
    v = _fill(s)
    for k in range(300):
        s.step_edge(np.array([0.45 - 0.001 * k, 0.0, 0.1]), LAT0, CURLED)
    assert s.bucket_volume == v


def test_no_pour_while_edge_in_soil():
    """An open bucket whose edge is below the surrounding surface keeps its content."""
    s = _flat_soil()
    v = _fill(s)
    s.lift_off()
    for _ in range(50):
        s.step_edge(np.array([0.35, 0.0, -0.01]), LAT0, OPEN)
    assert s.edge_in_soil
    assert s.bucket_volume == v


def test_relaxation_slumps_cut_walls_to_repose():
    """After a deep cut, settle() brings every slope within tolerance of repose."""
    s = _flat_soil()
    _drag(s, 0.70, 0.45, -0.04)
    assert s.max_slope_excess() > 0.03  # 40 mm walls, not relaxed while in the soil
    s.step_edge(np.array([0.45, 0.0, 0.1]), LAT0, CURLED)
    assert s.settle()
    assert s.max_slope_excess() <= s.params.relax_tolerance
    assert s.volume_error <= 1e-12


def test_relaxation_runs_during_steps_out_of_soil_only():
    """Relaxation is paused while the edge is in the soil and proceeds once it is out."""
    s = _flat_soil()
    _drag(s, 0.70, 0.45, -0.04)
    excess = s.max_slope_excess()
    for _ in range(10):
        s.step_edge(np.array([0.45, 0.0, -0.04]), LAT0, -1.6)
    assert s.max_slope_excess() == excess
    for _ in range(400):
        s.step_edge(np.array([0.45, 0.0, 0.1]), LAT0, CURLED)
    assert s.settled
    assert s.max_slope_excess() <= s.params.relax_tolerance


def test_terrain_is_a_read_only_snapshot():
    """terrain is read-only and does not change when the soil is dug afterwards."""
    s = _flat_soil()
    t = s.terrain
    with pytest.raises(ValueError):
        t.heights[0, 0] = 1.0
    _drag(s, 0.70, 0.45, -0.02)
    assert t.heights.max() == 0.0
    assert s.terrain.heights.min() == pytest.approx(-0.02)
    assert s.terrain.cell_size == 0.005 and s.terrain.xs.shape == (120,)


def test_copy_is_independent():
    """A copy (and a deepcopy) evolves independently of the original."""
    s = _flat_soil()
    c = copy.deepcopy(s)
    _drag(s, 0.70, 0.45, -0.02)
    assert c.bucket_volume == 0.0 and c.ground_volume == c.initial_volume
    assert s.bucket_volume > 0.0


def test_reset_restores_the_initial_state():
    """reset() empties bucket and truck and restores the trench."""
    s = Soil()
    h0 = s.terrain.heights.copy()
    _drag(s, 0.65, 0.45, -0.05)
    s.reset()
    assert s.bucket_volume == 0.0
    np.testing.assert_array_equal(s.terrain.heights, h0)


@pytest.mark.parametrize(
    "heights, match",
    [
        (np.zeros((3, 3)), "shape"),
        (np.full((120, 80), np.nan), "finite"),
        (np.full((120, 80), -1.0), "floor"),
    ],
)
def test_reset_bad_heights_raise(heights, match):
    """reset with wrongly shaped, NaN or below-floor heights raises."""
    with pytest.raises(ValueError, match=match):
        Soil().reset(heights)


@pytest.mark.parametrize(
    "q, match",
    [
        (np.array([0.0, np.nan, 1.0, 0.0]), "q"),
        (np.array([0.0, 0.1, 1.0]), "shape"),
        (np.array([np.inf, 0.1, 1.0, 0.0]), "q"),
    ],
)
def test_bad_joint_pose_raises(q, match):
    """A NaN/inf or wrongly shaped joint pose raises a ValueError naming q."""
    s = Soil()
    with pytest.raises(ValueError, match=match):
        s.step(q)
    assert s.volume_error == 0.0


def test_bad_edge_input_raises():
    """NaN edge centre, zero lateral, NaN pitch or dt <= 0 raise ValueErrors naming them."""
    s = Soil()
    with pytest.raises(ValueError, match="center"):
        s.step_edge(np.array([0.5, np.nan, 0.0]), LAT0, -1.6)
    with pytest.raises(ValueError, match="lateral"):
        s.step_edge(np.array([0.5, 0.0, 0.0]), np.zeros(2), -1.6)
    with pytest.raises(ValueError, match="bucket_pitch"):
        s.step_edge(np.array([0.5, 0.0, 0.0]), LAT0, float("nan"))
    with pytest.raises(ValueError, match="dt"):
        s.step(edge_q(0.0, 0.5, 0.1, -1.6), dt=0.0)


def test_step_from_joint_pose_digs_in_the_trench():
    """step(q) through planar-IK poses along the trench cuts soil into the bucket."""
    s = Soil()
    for r in np.linspace(0.65, 0.50, 40):
        s.step(edge_q(0.0, r, -0.05, -1.6))
    assert s.bucket_volume == pytest.approx(0.08 * 0.15 * 0.03, rel=0.05)
    assert s.bucket_mass == pytest.approx(s.bucket_volume * 1600.0)


def test_ground_dump_forms_a_repose_cone():
    """A pour onto flat ground makes a cone at repose: apex (3 V tan²φ / π)^(1/3), stable."""
    p = SoilParams(capacity=1e-3, pour_radius=0.0, relax_sweeps=0)
    s = _flat_soil(p)
    v = _fill(s, depth=0.04)
    s.lift_off()
    x, y = 0.3325, 0.1025  # a cell centre
    for _ in range(400):
        s.step_edge(np.array([x, y, 0.2]), LAT0, OPEN)
    assert s.bucket_volume == 0.0
    tan_phi = math.tan(p.repose_angle)
    apex = (3.0 * v * tan_phi**2 / math.pi) ** (1.0 / 3.0)
    assert s.terrain.height_at(x, y) == pytest.approx(apex, rel=0.03)
    # the flank 20 mm from the apex stands tan(phi) * 20 mm lower
    assert s.terrain.height_at(x + 0.02, y) == pytest.approx(apex - 0.02 * tan_phi, rel=0.05)
    assert s.volume_error <= 1e-12
    # the pile itself is at repose (the cut strip elsewhere is not: relaxation is off)
    pile = s.terrain.heights[:40, 50:]
    assert np.abs(np.diff(pile, axis=0)).max() <= p.max_step + 1e-12
    assert np.abs(np.diff(pile, axis=1)).max() <= p.max_step + 1e-12


def test_step_values_matches_step_bit_for_bit():
    """step_values (a checked pose as floats) leaves the soil exactly as step does: heights,
    volumes and version state, along a digging stroke and a dump."""
    a, b = Soil(), Soil()
    peak = 0.0
    poses = [edge_q(0.0, r, -0.05, -1.6) for r in np.linspace(0.65, 0.50, 30)]
    poses += [edge_q(0.3, 0.6, 0.3, -0.2)] * 20
    for q in poses:
        a.step(q, dt=0.02)
        b.step_values(np.asarray(q, dtype=float).tolist(), 0.02)
        assert np.array_equal(a.terrain.heights, b.terrain.heights)
        assert (a.bucket_volume, a.truck_volume, a.spilled_volume) == (
            b.bucket_volume,
            b.truck_volume,
            b.spilled_volume,
        )
        assert a.edge_in_soil == b.edge_in_soil and a.settled == b.settled
        peak = max(peak, a.bucket_volume)
    assert peak > 0.0 and a.bucket_volume < peak  # it cut, then poured
