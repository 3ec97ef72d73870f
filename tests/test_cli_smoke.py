"""Smoke tests of the command line as a user runs it: ``python -m sc_drake <subcommand>`` in a
subprocess (no console script needed), checked for exit code 0 and the files it writes.

- ``simulate`` in manual mode, one cycle;
- ``record-demo`` → ``identify`` → ``simulate --mode bsc_sa`` with the identified subgoals;
- ``study`` with two operators, one worker, a one-cycle demonstration and three cycles per stage;
- ``demo --cycles 1``.

Each single run keeps the run document it ran (``OUT/run.yaml``, naming ``OUT/scenario.yaml``).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
from pathlib import Path

import pytest
from cli_util import identify_argv, run_sc_drake

from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.conventions import COMMAND_COLUMNS
from sc_drake.sim.run_document import load_run
from sc_drake.sim.scenario import load_scenario

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parent.parent
#: Wall-clock limit of one subcommand, s: a hung run fails instead of blocking the suite.
TIMEOUT_S = 900


def sc_drake(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m sc_drake ARGS`` in ``cwd`` (see :func:`cli_util.run_sc_drake`)."""
    return run_sc_drake(*args, cwd=cwd, timeout=TIMEOUT_S)


def assert_ok(proc: subprocess.CompletedProcess) -> None:
    """Exit code 0 and no traceback."""
    detail = (
        f"exit {proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    )
    assert proc.returncode == 0, detail
    assert "Traceback" not in proc.stderr, detail


@pytest.fixture(scope="module")
def identified(tmp_path_factory) -> Path:
    """A subgoal file: ``record-demo`` (skilled, 2 cycles), then ``identify`` on its log."""
    root = tmp_path_factory.mktemp("smoke_identify")
    demo = root / "demo.csv"
    assert_ok(sc_drake("record-demo", "--cycles", "2", "--out", str(demo), cwd=root))
    assert demo.stat().st_size > 0 and (root / "demo_targets.json").exists()
    subgoals = root / "subgoals.json"
    proc = sc_drake(*identify_argv(demo, subgoals), cwd=root)
    assert_ok(proc)
    assert SubgoalModel.load(subgoals).n_subgoals >= 2
    return subgoals


def _run_json(out: Path, mode: str) -> dict:
    run = json.loads((out / f"{mode}_run.json").read_text())
    with (out / f"{mode}_log.csv").open() as f:
        header = next(csv.reader(f))
    assert "time" in header and set(COMMAND_COLUMNS) <= set(header), header
    return run


def test_simulate_manual_one_cycle(tmp_path):
    """``simulate`` (manual mode, 1 cycle): exit 0, the run summary and the log written."""
    out = tmp_path / "out"
    assert_ok(
        sc_drake("simulate", "--mode", "manual", "--cycles", "1", "--out", str(out), cwd=tmp_path)
    )
    _run_json(out, "manual")
    run = load_run(out / "run.yaml")
    assert run.scenario == "scenario.yaml" and run.operator.cycles == 1
    assert run.scenario_file(out).scenario == load_scenario(out / "scenario.yaml")


def test_simulate_bsc_sa_with_identified_subgoals(identified, tmp_path):
    """``simulate --mode bsc_sa`` with the subgoals from ``record-demo`` + ``identify``: exit 0,
    the run summary, the log and the two figures written."""
    out = tmp_path / "out"
    args = ["simulate", "--mode", "bsc_sa", "--subgoals", str(identified), "--cycles", "1"]
    assert_ok(sc_drake(*args, "--out", str(out), cwd=tmp_path))
    _run_json(out, "bsc_sa")
    for name in ("bsc_sa_blending.png", "bsc_sa_subgoals.png"):
        assert (out / name).stat().st_size > 0, name


def test_study_two_operators_one_worker(tmp_path):
    """A study of 2 hand-set novices, 1 worker, a 1-cycle demonstration and 3 cycles per stage
    (results.csv summarises groups of 3 cycles, so fewer write no table): completion.csv has
    every stage's cycles 1-3, results.csv the manual stage's and no other group than those
    (a group no novice finished has no rows), and study.json is written."""
    out = tmp_path / "study"
    args = ["study", "--operators", "2", "--workers", "1", "--manual-cycles", "3"]
    args += ["--assisted-cycles", "3", "--demo-cycles", "1", "--no-record", "--population", "hand"]
    assert_ok(sc_drake(*args, "--out", str(out), cwd=tmp_path))
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    columns = ["stage", "cycles", "metric", "mean", "ci95_low", "ci95_high", "n"]
    assert rows and list(rows[0]) == columns
    groups = {(stage, "1-3") for stage in ("manual", "bsc", "bsc_sa")}
    scored = {(r["stage"], r["cycles"]) for r in rows}
    assert ("manual", "1-3") in scored and scored <= groups
    with (out / "completion.csv").open() as f:
        assert {(r["stage"], r["cycles"]) for r in csv.DictReader(f)} == groups
    summary = json.loads((out / "study.json").read_text())
    assert summary["population_source"] == "hand"
    assert [op["index"] for op in summary["operators"]] == [0, 1]
    for op in summary["operators"]:
        assert set(op["stages"]) == {"manual", "bsc", "bsc_sa"}


def test_demo_one_cycle(tmp_path):
    """``demo --cycles 1``: exit 0, the demonstration, the subgoals, each mode's log, the
    figures and demo.json written."""
    out = tmp_path / "demo"
    assert_ok(sc_drake("demo", "--cycles", "1", "--out", str(out), cwd=tmp_path))
    for name in (
        "demonstration.csv",
        "manual_log.csv",
        "bsc_log.csv",
        "bsc_sa_log.csv",
        "bsc_sa_blending.png",
        "bsc_sa_subgoals.png",
        "bsc_blending.png",
    ):
        assert (out / name).stat().st_size > 0, name
    assert SubgoalModel.load(out / "subgoals.json").n_subgoals >= 2
    run = json.loads((out / "demo.json").read_text())
    assert set(run["modes"]) == {"manual", "bsc", "bsc_sa"}
    document = load_run(out / "run.yaml")
    assert document.scenario == "scenario.yaml"
    assert dataclasses.asdict(document.operator) == run["operator"]
    assert dataclasses.asdict(document.demonstrator) == run["demonstrator"]
