"""The sand budget per cycle (study.scale) on hand-made logs."""

from types import SimpleNamespace

import numpy as np
import pytest

from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.plan import PHASES
from sc_drake.study.scale import cycle_mass_balance, stage_scale

Q = np.array([0.0, 0.35, 1.45, 1.2])


def _logs():
    """Two cycles of 5 samples: the bucket fills to 3e-4 m³, spills 0.5e-4, delivers 2.5e-4."""
    t = np.arange(10) * 0.02
    x = np.tile(np.r_[Q, np.zeros(4)], (10, 1))
    x[2, 1] -= 0.1  # the boom lowered once during cycle 0's insertion: the lowest edge
    phase = np.array([0, 1, 1, 2, 4, 0, 1, 2, 3, 4]) * 1.0
    cyc = np.array([0] * 5 + [1] * 5) * 1.0
    bucket = np.array([0, 1, 3, 3, 0, 0, 2, 2, 2, 0]) * 1e-4
    truck = np.array([0, 0, 0, 0, 2.5, 2.5, 2.5, 2.5, 2.5, 4.5]) * 1e-4
    spill = np.array([0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]) * 1e-4
    col = lambda v: (t, np.asarray(v, float).reshape(-1, 1))  # noqa: E731
    return {
        "state": (t, x),
        "operator_phase": col(phase),
        "operator_cycle": col(cyc),
        "bucket_load": col(bucket),
        "truck_load": col(truck),
        "spilled": col(spill),
    }


def test_budget_of_hand_made_cycles():
    recs = [
        SimpleNamespace(index=0, outcome="completed"),
        SimpleNamespace(index=1, outcome="timeout"),
    ]
    surface = 0.05
    snaps = [SimpleNamespace(cycle=0, dig_line_z=np.array([0.0, surface]))]
    assert PHASES.index("insert") == 1 and PHASES.index("scoop") == 2
    out = cycle_mass_balance(_logs(), recs, snaps, capacity=5e-4, bulk_density=1600.0)
    c0, c1 = out
    lowest = forward_kinematics(np.r_[Q[0], Q[1] - 0.1, Q[2:]]).bucket_tip[2]
    assert c0.cut_depth == pytest.approx(surface - lowest)
    assert c0.peak_fill == pytest.approx(3e-4) and c0.fill_fraction == pytest.approx(0.6)
    assert c0.spilled == pytest.approx(0.5e-4) and c0.delivered == pytest.approx(2.5e-4)
    assert c0.delivered_kg == pytest.approx(0.4)
    assert np.isnan(c1.cut_depth)  # no snapshot of cycle 1
    assert c1.delivered == pytest.approx(2e-4) and c1.spilled == pytest.approx(0.0)
    assert c1.outcome == "timeout"


def test_stage_scale_means_and_groups():
    rows = [
        [{"cycle": 0, "delivered": 1.0, "delivered_kg": 2.0, "fill_fraction": 0.5},
         {"cycle": 3, "delivered": 9.0, "delivered_kg": 9.0, "fill_fraction": 0.9}],
        [{"cycle": 1, "delivered": 3.0, "delivered_kg": 4.0, "fill_fraction": 0.7,
          "cut_depth": float("nan")}],
    ]  # fmt: skip
    s = stage_scale(rows, (1, 3))
    assert s["n"] == 2 and s["delivered"] == pytest.approx(2.0)
    assert s["fill_fraction"] == pytest.approx(0.6) and np.isnan(s["cut_depth"])
    with pytest.raises(ValueError, match="cycles"):
        stage_scale(rows, (2, 1))


def test_missing_logs_and_bad_capacity_are_errors():
    with pytest.raises(ValueError, match="lack"):
        cycle_mass_balance({}, [], [], 5e-4, 1600.0)
    with pytest.raises(ValueError, match="capacity"):
        cycle_mass_balance(_logs(), [], [], 0.0, 1600.0)
