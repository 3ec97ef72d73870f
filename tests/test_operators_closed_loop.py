"""Operators in the real closed loop (plant, hydraulics, soil)."""

import json

import numpy as np
import pytest
from cli_util import identify_argv

from sc_drake.cli import main as cli_main
from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.conventions import COMMAND_COLUMNS
from sc_drake.machine.cylinders import JOINT_RANGE
from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario

pytestmark = pytest.mark.slow  # full closed-loop trials (plant, hydraulics, soil)

MANUAL = Scenario(mode="manual")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """A skilled 3-cycle demonstration recorded with `sc-drake record-demo`."""
    out = tmp_path_factory.mktemp("demo") / "demo.csv"
    assert (
        cli_main(["record-demo", "--operator", "skilled", "--cycles", "3", "--out", str(out)]) == 0
    )
    return out


def test_skilled_completes_cycles_delivering_dirt(demo):
    """The skilled operator finishes 3 cycles in manual mode, each one loading the truck."""
    import csv

    with demo.open() as f:
        rows = list(csv.DictReader(f))
    cycle = np.array([float(r["cycle"]) for r in rows])
    truck = np.array([float(r["truck_load_m3"]) for r in rows])
    assert cycle[-1] >= 3
    for k in range(1, 4):
        gained = truck[cycle == k].min() - truck[cycle == k - 1].min()
        assert gained > 1e-4, f"cycle {k} delivered {gained} m³"
    u = np.array([[float(r[c]) for c in COMMAND_COLUMNS] for r in rows])
    assert np.all(np.abs(u) <= 1.0)
    targets = json.loads(demo.with_name("demo_targets.json").read_text())
    assert [c["outcome"] for c in targets["cycles"]] == ["completed"] * 3


def test_demo_identifies_subgoals_near_the_operators_targets(demo, tmp_path):
    """record-demo → identify: every phase target has a subgoal within 0.1 of the joint range."""
    out = tmp_path / "sg.json"
    argv = identify_argv(demo, out, "--weights", "2,1,1,1")
    assert cli_main(argv) == 0
    model = SubgoalModel.load(out)
    targets = json.loads(demo.with_name("demo_targets.json").read_text())
    phases = list(targets["cycles"][0]["targets"])
    goal = np.array([np.mean([c["targets"][p] for c in targets["cycles"]], axis=0) for p in phases])
    d = np.linalg.norm((goal[:, None, :] - model.subgoals[None]) / JOINT_RANGE, axis=2)
    assert np.all(d.min(axis=1) < 0.1), dict(zip(phases, d.min(axis=1).round(3), strict=True))


def test_same_seed_same_commands_different_seed_different():
    """Same seed → identical command sequence in the closed loop; another seed differs."""
    a = run_trial(MANUAL, TrialSpec(novice(2), 5, 1, time_limit=4.0)).logs["operator_command"][1]
    b = run_trial(MANUAL, TrialSpec(novice(2), 5, 1, time_limit=4.0)).logs["operator_command"][1]
    c = run_trial(MANUAL, TrialSpec(novice(2), 6, 1, time_limit=4.0)).logs["operator_command"][1]
    d = run_trial(MANUAL, TrialSpec(novice(3), 5, 1, time_limit=4.0)).logs["operator_command"][1]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert not np.array_equal(a, d)


def test_novice_is_slower_than_skilled():
    """A novice's first cycle takes longer than the skilled operator's."""
    sk = run_trial(MANUAL, TrialSpec(SKILLED, 0, 1))
    nv = run_trial(MANUAL, TrialSpec(novice(0), 0, 1))
    assert sk.cycles and nv.cycles
    assert nv.cycles[0].cycle_time > sk.cycles[0].cycle_time


def test_novice_with_a_tempo_in_the_drake_loop():
    """A novice with every tempo value at the middle of its source bounds completes a manual
    cycle on the simulated machine, more slowly and with its levers released for a larger
    share of the cycle than the same novice without a tempo."""
    from sc_drake.operators.params import TEMPO_BOUNDS, with_overrides

    base = novice(3)
    tempo = with_overrides(base, **{k: 0.5 * (lo + hi) for k, (lo, hi) in TEMPO_BOUNDS.items()})
    runs = {}
    for label, skill in (("plain", base), ("tempo", tempo)):
        r = run_trial(Scenario(mode="manual"), TrialSpec(skill, 0, 1))
        assert [c.outcome for c in r.operator_cycles] == ["completed"]
        _, u = r.logs["operator_command"]
        runs[label] = (r.cycles[0].cycle_time, float(np.mean(np.abs(u).max(axis=1) < 0.05)))
    assert runs["tempo"][0] > 1.2 * runs["plain"][0], runs
    assert runs["tempo"][1] > runs["plain"][1], runs
