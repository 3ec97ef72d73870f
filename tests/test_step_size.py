"""The plant-step criteria of ``benchmarks/step_size.py`` on hand-built signals, and the plant
steps the scenario accepts and refuses."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from sc_drake.sim.lcm_selftest import equivalence, scripted_run
from sc_drake.sim.scenario import PlantConfig, Scenario

DT = 0.001


@pytest.fixture(scope="module")
def step_size():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "step_size.py"
    spec = importlib.util.spec_from_file_location("step_size", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def _ramp(t: np.ndarray, delay: float = 0.0) -> np.ndarray:
    """0 until 1 s, a smooth rise of 1 rad over 1–3 s, then 1 (shifted later by ``delay``)."""
    s = np.clip((t - 1.0 - delay) / 2.0, 0.0, 1.0)
    return s * s * (3 - 2 * s)


def test_the_shift_of_a_delayed_signal_is_its_delay(step_size):
    t = np.arange(0, 5, DT)
    ref = _ramp(t)
    moving = np.abs(np.gradient(ref, DT)) >= 0.01
    for delay in (0.0, 0.013, 0.037, -0.021):
        shift, left = step_size.best_shift(ref, _ramp(t, delay), moving, DT, 0.2)
        assert shift == pytest.approx(delay, abs=1e-9) and left < 1e-3
    # a constant offset outside the motion does not move it; the error left shows it
    run = _ramp(t, 0.025) + np.where(t > 3.5, 0.01, 0.0)
    shift, left = step_size.best_shift(ref, run, moving, DT, 0.2)
    assert shift == pytest.approx(0.025, abs=1e-9) and left < 1e-3
    # a delay beyond the grid lands on its edge
    shift, _ = step_size.best_shift(ref, _ramp(t, 0.3), moving, DT, 0.2)
    assert shift == pytest.approx(0.2)
    with pytest.raises(ValueError, match="no moving sample"):
        step_size.best_shift(ref, ref, np.zeros_like(moving), DT, 0.2)


def test_joint_shifts_each_joint_over_its_own_motion(step_size):
    t = np.arange(0, 5, DT)
    delays = (0.0, 0.005, 0.018, 0.04)
    q_ref = np.column_stack([_ramp(t)] * 4)
    q = np.column_stack([_ramp(t, d) for d in delays])
    ref = {"q": q_ref, "v": np.gradient(q_ref, DT, axis=0)}
    run = {"q": q, "v": np.gradient(q, DT, axis=0)}
    shifts, left = step_size.joint_shifts(ref, run, DT)
    np.testing.assert_allclose(shifts, delays, atol=1e-9)
    assert left.max() < 1e-3


def test_rest_error_counts_only_where_both_runs_rest(step_size):
    n = 10
    v_ref = np.zeros((n, 4))
    v = np.zeros((n, 4))
    v_ref[2:5, 1] = 0.5  # the reference moves at samples 2-4
    v[4:7, 2] = -0.02  # the candidate still moves at samples 4-6
    q_ref = np.zeros((n, 4))
    q = np.full((n, 4), 0.4e-3)
    q[2:7, 0] = 0.05  # large differences only while one of them moves
    q[9, 3] = -0.9e-3
    ref, run = {"q": q_ref, "v": v_ref}, {"q": q, "v": v}
    err, count = step_size.rest_error(ref, run)
    assert count == 5 and err == pytest.approx(0.9e-3)
    err, count = step_size.rest_error(ref, {"q": q, "v": np.ones((n, 4))})
    assert count == 0 and np.isnan(err)


def test_soil_moved_per_cycle_and_its_relative_error(step_size):
    t = np.arange(0, 4.0, 0.02)
    truck = np.where(t >= 1.5, 0.002, 0.0) + np.where(t >= 3.5, 0.003, 0.0)
    edges = np.array([0.2, 2.2, 4.2 - 0.22])
    np.testing.assert_allclose(step_size.gain(t, truck, edges), [0.002, 0.003])
    bucket = np.where((t > 1.0) & (t < 1.5), 0.5e-3, 0.0) + np.where(t > 3.0, 0.4e-3, 0.0)
    np.testing.assert_allclose(step_size.peak_fill(t, bucket, edges), [0.5e-3, 0.4e-3])
    assert step_size.relative_error([0.0021, 0.003], [0.002, 0.003]) == pytest.approx(0.05)
    assert step_size.relative_error([0.0, 0.003], [0.0, 0.003]) == 0.0
    assert step_size.relative_error([0.001], [0.0]) == np.inf


def _row(stage, cycles, metric, mean, lo, hi, n=10):
    key = (stage, cycles, metric)
    return key, {"mean": str(mean), "ci95_low": str(lo), "ci95_high": str(hi), "n": str(n)}


def test_study_means_inside_the_reference_intervals(step_size):
    base = dict(
        [
            _row("manual", "1-3", "cycle_time_s", 40.0, 35.0, 45.0),
            _row("bsc", "1-3", "dirt_kg", 1.5, 1.2, 1.8),
            _row("bsc", "7-9", "dirt_kg", 1.0, "nan", "nan", n=1),
        ]
    )
    inside = dict(
        [
            _row("manual", "1-3", "cycle_time_s", 44.9, 40.0, 50.0),
            _row("bsc", "1-3", "dirt_kg", 1.2, 1.0, 1.4),
            _row("bsc", "7-9", "dirt_kg", 9.0, 8.0, 10.0),
        ]
    )
    c = step_size.compare_study(base, inside)
    assert c.ok and c.compared == 2 and c.not_compared == ["bsc/7-9/dirt_kg (n = 1)"]
    outside = dict(inside)
    outside.update([_row("manual", "1-3", "cycle_time_s", 45.1, 40.0, 50.0)])
    c = step_size.compare_study(base, outside)
    assert not c.ok and c.outside == ["manual/1-3/cycle_time_s 45.100 outside [35.000, 45.000]"]
    missing = {k: v for k, v in inside.items() if k[0] != "bsc"}
    c = step_size.compare_study(base, missing)
    assert not c.ok and c.outside[0].startswith("bsc/1-3/dirt_kg: no mean")
    assert not step_size.compare_study({}, inside).ok  # nothing compared: no pass


def test_the_verdict_needs_all_four(step_size):
    assert step_size.verdict((True, True, True, True)) is True
    assert step_size.verdict((True, False, True, None)) is False
    assert step_size.verdict((True, True, True, None)) is None


@pytest.mark.parametrize("step", [0.003, 0.007, 0.04])
def test_a_plant_step_that_does_not_divide_the_hydraulics_period_is_refused(step):
    with pytest.raises(ValueError, match="whole multiple of Scenario.plant.time_step"):
        Scenario(plant=PlantConfig(time_step=step))


@pytest.mark.slow
def test_the_lcm_station_is_the_direct_diagram_one_period_later_at_a_20_ms_step():
    """At a plant step equal to the state period, the loopback still adds exactly one control
    period, bit for bit (the LCM station stays a valid stand-in)."""
    scenario = Scenario(plant=PlantConfig(time_step=0.02))
    check = equivalence(scripted_run("sim", scenario), scripted_run("lcm_loopback", scenario))
    assert check.ok, check.text
