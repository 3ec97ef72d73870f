"""The figures of ``benchmarks/prediction_replay.py`` on a hand-built record.

The record: 100 ticks of 0.02 s, always assisted. The operator seeks subgoal 0 for ticks 0–49,
then subgoal 1; its levers rest (|u| = 0.1) until tick 60 and move (0.8) from then on. Subgoal 2
lies 0.005 of the boom's range from subgoal 1, and the goal from tick 50 on is 0.005 nearer to
subgoal 1 than to subgoal 2, so the intended subgoal is ambiguous there (a tie within 0.02).
The predicted target is 0 until tick 69, then 1.
Every count below is worked out by hand from that description.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.cylinders import JOINT_RANGE

JOINTS = ("swing", "boom", "stick", "bucket")


@pytest.fixture(scope="module")
def replay_module():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "prediction_replay.py"
    spec = importlib.util.spec_from_file_location("prediction_replay", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _record(gap: float = 0.005, joints: tuple[int, ...] = (1,)) -> tuple[dict, np.ndarray]:
    """The record, with subgoal 2 offset from subgoal 1 by ``gap`` of the range on each of
    ``joints`` (default: the boom)."""
    a = np.array([0.0, 0.3, 1.4, 1.2])
    b = np.array([1.2, 0.6, 1.0, 0.5])
    step = np.zeros(4)
    step[list(joints)] = gap * JOINT_RANGE[list(joints)]
    g = np.stack([a, b, b + step])
    model = SubgoalModel(
        subgoals=g,
        covariances=np.stack([np.eye(4) * 1e-3] * 3),
        transition=np.array([[0.1, 0.8, 0.1], [0.8, 0.1, 0.1], [0.8, 0.1, 0.1]]),
        support=np.array([10, 10, 10]),
        weights=np.full(3, 1 / 3),
        visit_sequence=(0, 1, 0, 1),
        state_names=tuple(f"q_{j}" for j in JOINTS),
        command_names=tuple(f"u_{j}" for j in JOINTS),
        state_range=np.array([g.min(axis=0) - 0.1, g.max(axis=0) + 0.1]),
        command_range=np.array([[-1.0] * 4, [1.0] * 4]),
    )
    n = 100
    t = np.arange(n) * 0.02
    goal = np.tile(a, (n, 1))
    # from tick 50: half a step beyond subgoal 1, so a step's length nearer subgoal 1
    goal[50:] = b - 0.5 * step
    u = np.full((n, 4), 0.1)
    u[60:, 0] = 0.8
    logs = {
        "state": (t, np.zeros((n, 8))),
        "operator_command": (t, u),
        "blend_weight": (t, np.full((n, 1), 0.5)),
        "operator_intended_target": (t, goal),
    }
    rec = {"model": model.to_json(), "logs": logs, "cycles": 1, "period": 0.02}
    target = np.zeros(n, dtype=int)
    target[70:] = 1
    return rec, target


def test_figures_count_matches_misses_and_bounds(replay_module):
    rec, target = _record()
    f = replay_module.figures(rec, target)
    assert f["assisted"] == 100
    assert f["matched"] == 50 + 30  # ticks 0–49 and 70–99
    assert f["late"] == 20  # ticks 50–69 show 0, sought until tick 49
    assert f["early"] == f["dup"] == f["other"] == 0
    assert f["changes"] == 1
    # half a second is 25 ticks: right wherever the goal 25 ticks earlier was the same one
    assert f["oracle_0.5"] == 25 + 25  # ticks 25–49 and 75–99
    # learns subgoal 1 one tick after the first moving tick (60): wrong on ticks 50–60
    assert f["oracle_onset"] == 100 - 11
    assert f["ambiguous"] == 50  # ticks 50–99
    assert f["missed_ambiguous"] == 20  # the misses, 50–69, all ambiguous


def test_goal_far_from_a_tie_is_not_ambiguous(replay_module):
    # subgoal 2 offset by 0.016 of the range on the boom and on the stick: the goal is
    # 0.016 * sqrt(2) = 0.023 nearer subgoal 1 in the Euclidean distance that defines the
    # intended subgoal, not a tie (in the inf-norm it would be 0.016, a tie)
    rec, target = _record(gap=0.016, joints=(1, 2))
    f = replay_module.figures(rec, target)
    assert f["ambiguous"] == 0
    assert f["missed_ambiguous"] == 0
    assert f["matched"] == 80
    assert f["late"] == 20
