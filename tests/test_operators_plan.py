"""Tests of sc_drake.operators.plan (task plan and terrain-following goals)."""

import numpy as np
import pytest

from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import bucket_holds_soil, forward_kinematics
from sc_drake.machine.site import DEFAULT_SITE
from sc_drake.operators.params import SKILLED, with_overrides
from sc_drake.operators.plan import (
    PHASES,
    FlatTerrain,
    JointLimits,
    TaskParams,
    TerrainView,
    derive_target,
    perceive_surface,
)

EXACT = with_overrides(
    SKILLED, target_position_noise=0.0, target_pitch_noise=0.0, depth_perception_noise=0.0
)
Q_HOME = np.array([0.0, 0.6, 1.3, 0.6])


class StepTerrain:
    """Test stand-in view: ground at 0, a rectangular pit of given depth over the trench."""

    def __init__(self, depth: float) -> None:
        self.xs = np.linspace(0.25, 0.85, 61)
        self.ys = np.linspace(-0.2, 0.2, 41)
        self.depth = depth
        self.heights = np.array([[self.height_at(x, y) for y in self.ys] for x in self.xs])

    def height_at(self, x: float, y: float) -> float:
        s = DEFAULT_SITE
        inside = s.trench_x[0] <= x <= s.trench_x[1] and s.trench_y[0] <= y <= s.trench_y[1]
        return -self.depth if inside else 0.0


def _targets(view, skill=EXACT, seed=0):
    rng = np.random.default_rng(seed)
    return {p: derive_target(p, view, Q_HOME, skill, rng) for p in PHASES}


def test_stand_in_views_satisfy_the_protocol():
    """The flat default and the test's stand-in both satisfy TerrainView (duck typing)."""
    assert isinstance(FlatTerrain(), TerrainView)
    assert isinstance(StepTerrain(0.02), TerrainView)
    flat = FlatTerrain(-0.01)
    assert flat.heights.shape == (flat.xs.size, flat.ys.size)
    assert not flat.heights.flags.writeable


def test_each_goal_is_the_bucket_pose_it_names():
    """FK of every joint target reproduces its intended tip and bucket pitch."""
    for tgt in _targets(StepTerrain(0.02)).values():
        assert tgt.reachable, tgt.phase
        pts = forward_kinematics(tgt.q)
        np.testing.assert_allclose(pts.bucket_tip, tgt.tip, atol=1e-9)
        assert float(pts.bucket_pitch) == pytest.approx(tgt.pitch, abs=1e-9)


def test_dig_goals_cut_below_the_seen_surface():
    """Insert and scoop aim the edge `penetration` below the surface; position sits above it."""
    t = _targets(StepTerrain(0.02))
    assert t["insert"].surface_z == pytest.approx(-0.02)
    assert t["insert"].tip[2] == pytest.approx(-0.02 - EXACT.penetration)
    assert t["scoop"].tip[2] == pytest.approx(-0.02 - EXACT.penetration)
    assert t["position"].tip[2] == pytest.approx(-0.02 + TaskParams().position_clearance)
    assert t["scoop"].tip[0] < t["insert"].tip[0]  # the scoop pulls the edge toward the cab


def test_dig_goals_go_deeper_by_exactly_the_deepening():
    """A trench 0.06 m deeper moves every dig goal's edge 0.06 m down; other goals stay."""
    a, b = _targets(StepTerrain(0.02)), _targets(StepTerrain(0.08))
    for phase in PHASES:
        dz = b[phase].tip[2] - a[phase].tip[2]
        if phase in ("position", "insert", "scoop"):
            assert dz == pytest.approx(-0.06, abs=1e-12)
            assert not np.allclose(a[phase].q, b[phase].q)
        else:
            assert dz == pytest.approx(0.0, abs=1e-12)


def test_scoop_and_carry_hold_soil_and_the_dump_pours_over_the_truck():
    """Scoop/lift/swing goals hold soil; the dump goal pours with the edge over the truck bed."""
    t = _targets(StepTerrain(0.02))
    for phase in ("scoop", "lift", "swing_to_truck"):
        assert bucket_holds_soil(forward_kinematics(t[phase].q).bucket_pitch), phase
    q_carry = t["swing_to_truck"].q
    dump = derive_target("dump", StepTerrain(0.02), q_carry, EXACT, np.random.default_rng(0))
    np.testing.assert_allclose(dump.q[:3], q_carry[:3])  # only the bucket lever moves
    pts = forward_kinematics(dump.q)
    assert not bucket_holds_soil(pts.bucket_pitch)
    assert DEFAULT_SITE.over_truck(*forward_kinematics(q_carry).bucket_tip[:2])
    wall_top = DEFAULT_SITE.truck_bed_z + DEFAULT_SITE.truck_wall_height
    assert forward_kinematics(q_carry).bucket_tip[2] > wall_top


def test_aiming_noise_is_seeded_and_scaled_by_skill():
    """Same seed, same goals; the goal spread grows with the skill's aiming noise."""
    view = StepTerrain(0.02)
    a, b = _targets(view, SKILLED, 5), _targets(view, SKILLED, 5)
    for p in PHASES:
        np.testing.assert_array_equal(a[p].q, b[p].q)

    def spread(skill):
        tips = [_targets(view, skill, s)["insert"].tip for s in range(200)]
        return np.std(np.array(tips), axis=0)

    sloppy = with_overrides(SKILLED, target_position_noise=0.02, depth_perception_noise=0.01)
    assert np.all(spread(sloppy)[[0, 2]] > 3 * spread(SKILLED)[[0, 2]])
    assert spread(SKILLED)[0] == pytest.approx(SKILLED.target_position_noise, rel=0.2)


def test_perceived_surface_is_the_mean_across_the_bucket_width():
    """The seen height averages the view at three points across the bucket's width."""

    class Slope:
        xs, ys = np.zeros(1), np.zeros(1)
        heights = np.zeros((1, 1))

        def height_at(self, x, y):
            return 0.1 * y + (0.3 if y > 0.02 else 0.0)

    w = 0.09
    expected = np.mean([0.1 * (-w / 3), 0.0, 0.1 * (w / 3) + 0.3])
    assert perceive_surface(Slope(), 0.5, 0.0, w) == pytest.approx(expected)


def test_goals_respect_the_joint_limits_given():
    """A goal beyond the limits the operator respects is clipped to them and unreachable."""
    free = derive_target("insert", FlatTerrain(), Q_HOME, EXACT, np.random.default_rng(0))
    assert free.reachable
    upper = JOINT_UPPER.copy()
    upper[3] = free.q[3] - 0.1  # the bucket may not curl as far as the goal needs
    limits = JointLimits(JOINT_LOWER, upper)
    held = derive_target(
        "insert", FlatTerrain(), Q_HOME, EXACT, np.random.default_rng(0), limits=limits
    )
    assert not held.reachable and held.q[3] == pytest.approx(upper[3])
    assert not limits.upper.flags.writeable and JOINT_UPPER.flags.writeable
    with pytest.raises(ValueError, match="JointLimits"):
        JointLimits(JOINT_UPPER, JOINT_LOWER)


def test_bad_inputs_raise():
    """Unknown phases, bad poses, off-trench dig lines and NaN terrain raise ValueErrors."""
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="phase"):
        derive_target("dig", FlatTerrain(), Q_HOME, EXACT, rng)
    with pytest.raises(ValueError, match="q_now"):
        derive_target("insert", FlatTerrain(), np.zeros(3), EXACT, rng)
    with pytest.raises(ValueError, match="dig_x_far"):
        TaskParams(dig_x_far=0.9)
    with pytest.raises(ValueError, match="dump"):
        TaskParams(dump_radius=0.2)
    with pytest.raises(ValueError, match="scoop_pitch"):
        TaskParams(scoop_pitch=-1.0)
    with pytest.raises(ValueError, match="height"):
        FlatTerrain(float("nan"))

    class Broken(StepTerrain):
        def height_at(self, x, y):
            return float("nan")

    with pytest.raises(ValueError, match="non-finite"):
        derive_target("insert", Broken(0.0), Q_HOME, EXACT, rng)
