"""The practised demonstrator: a cut that fills the bucket at a handbook fill factor, and a
carry that keeps the load (sc_drake.operators.practice)."""

import math

import numpy as np
import pytest

from sc_drake.machine.conventions import BUCKET_RATED_CAPACITY
from sc_drake.operators.params import SKILLED, with_overrides
from sc_drake.operators.plan import FlatTerrain, TaskParams, derive_target
from sc_drake.operators.practice import (
    SAND_FILL_FACTOR,
    SKILLED_PRACTICE,
    fill_depth,
    practised_demonstrator,
)
from sc_drake.operators.specs import operator_from_spec
from sc_drake.sim.scenario import Scenario, SoilConfig
from sc_drake.soil.params import SoilParams
from sc_drake.study.protocol import demonstrator
from sc_drake.study.settings import StudySettings

EXACT = dict(target_position_noise=0.0, target_pitch_noise=0.0, depth_perception_noise=0.0)
Q_HOME = np.array([0.0, 0.6, 1.3, 0.6])


def test_fill_depth_hand_value():
    """0.5 L × 1.0 over an 0.08 m wide, 0.15 m long cut: 5e-4 / 0.012 = 0.041667 m."""
    assert fill_depth(5.0e-4, 1.0, 0.08, 0.15) == pytest.approx(0.0416667, abs=1e-7)
    assert fill_depth(5.0e-4, 0.95, 0.08, 0.15) == pytest.approx(0.0395833, abs=1e-7)
    for bad in (0.0, -1.0, math.nan, True):
        with pytest.raises(ValueError, match="fill_depth: fill_factor"):
            fill_depth(5.0e-4, bad, 0.08, 0.15)


def test_practised_demonstrator_values():
    """Its depth is the default bucket's fill depth over the task's dig line, it carries
    curled, and everything else is the default demonstrator's."""
    task = TaskParams()
    assert SAND_FILL_FACTOR == 1.0 and SoilParams().capacity == BUCKET_RATED_CAPACITY
    drag = task.dig_x_far - task.dig_x_near
    assert SKILLED_PRACTICE.penetration == pytest.approx(
        BUCKET_RATED_CAPACITY / (task.geometry.bucket_width * drag)
    )
    assert SKILLED_PRACTICE.carry_curled and not SKILLED.carry_curled
    same = with_overrides(
        SKILLED_PRACTICE, name=SKILLED.name, penetration=SKILLED.penetration, carry_curled=False
    )
    assert same == SKILLED
    assert operator_from_spec("skilled_practice") is SKILLED_PRACTICE
    half = practised_demonstrator(capacity=2.5e-4)
    assert half.penetration == pytest.approx(0.5 * SKILLED_PRACTICE.penetration)


def test_curled_carry_holds_the_full_load():
    """The lift and swing goals keep the scoop's pitch, whose bucket opening is above the soil
    model's full-holding elevation; the default demonstrator's carry pitch is below it."""
    soil = SoilParams()
    view = FlatTerrain(0.0)
    for skill, full in ((SKILLED_PRACTICE, True), (SKILLED, False)):
        skill = with_overrides(skill, **EXACT)
        for phase in ("lift", "swing_to_truck"):
            goal = derive_target(phase, view, Q_HOME, skill, np.random.default_rng(0))
            elevation = math.asin(-math.cos(goal.pitch))
            assert (elevation >= soil.full_angle) is full, (phase, goal.pitch)
            assert (soil.holdable_volume(elevation) == soil.capacity) is full
    assert derive_target(
        "lift", view, Q_HOME, with_overrides(SKILLED_PRACTICE, **EXACT), np.random.default_rng(0)
    ).pitch == pytest.approx(TaskParams().scoop_pitch)


def test_study_demonstrator_setting():
    """The study's demonstrator is chosen by name (the practised one by default), and the
    practised one follows the scenario's bucket capacity."""
    assert demonstrator("skilled", Scenario()) is SKILLED
    spec = StudySettings().demonstrator
    assert spec == "skilled_practice"
    practice = demonstrator(spec, Scenario())
    assert practice.penetration == pytest.approx(SKILLED_PRACTICE.penetration)
    small = Scenario(soil=SoilConfig(capacity=4.0e-4))
    assert demonstrator(spec, small).penetration == pytest.approx(
        0.8 * SKILLED_PRACTICE.penetration
    )
    with pytest.raises(ValueError, match="demonstrator"):
        StudySettings(demonstrator="expert")


@pytest.mark.slow
def test_practised_demonstrator_fills_and_delivers():
    """Two manual cycles on the deepening trench: the practised demonstrator fills the bucket
    to at least 95 % of its capacity (the handbook's 95–100 % for fine material) and delivers
    at least 95 % of its peak load to the truck; the default demonstrator's first cycle
    fills less than 80 %."""
    from sc_drake.sim.runs import TrialSpec, run_trial
    from sc_drake.task.metrics import cycle_fill

    fills = {}
    for skill in (SKILLED_PRACTICE, SKILLED):
        r = run_trial(Scenario(mode="manual"), TrialSpec(skill, 0, 2))
        fills[skill.name] = cycle_fill(r.logs, SoilParams().capacity)
    practice = fills["skilled_practice"]
    assert len(practice) == 2
    for row in practice:
        assert row.peak_fill >= 0.95 and row.delivered_share >= 0.95, practice
    assert fills["skilled"][0].peak_fill < 0.8, fills["skilled"]
