"""The sc-drake command line: demo output, teleop duration, install-independent data paths."""

import os
import subprocess
import sys
from pathlib import Path

from sc_drake.cli import main


def test_teleop_runs_for_a_duration(capsys):
    """`teleop --duration` prints the Meshcat URL and ends by itself."""
    assert main(["teleop", "--duration", "0.5", "--realtime", "100"]) == 0
    out = capsys.readouterr().out
    assert "http://localhost:" in out and "simulated 0.5 s" in out


def test_bad_scenario_is_a_one_line_error(capsys):
    """An unknown scenario exits with code 2 and a message naming it."""
    assert main(["teleop", "--scenario", "no_such_scenario", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "no_such_scenario" in err and "Traceback" not in err


def test_models_found_from_any_directory(tmp_path: Path):
    """The installed package, run from an unrelated directory, finds its models and scenarios."""
    code = (
        "from sc_drake.sim.builder import models_dir, diagrams_dir, load_scenario;"
        "assert (models_dir() / 'excavator.urdf').exists();"
        "assert (models_dir() / 'package.xml').exists();"
        "print(load_scenario('manual').name)"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the installed package
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "manual"


def test_shipped_scenarios_load():
    """Every shipped scenario YAML loads with its mode."""
    from sc_drake.sim.builder import load_scenario

    for mode in ("manual", "bsc", "bsc_sa"):
        assert load_scenario(mode).mode == mode
