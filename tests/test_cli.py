"""The sc-drake command line: teleop duration, install-independent data paths, and the
scenario options (``--scenario``, ``--dump-scenario``, ``demo --cycles``)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sc_drake.cli import main
from sc_drake.sim.run_document import RunDocument, load_run
from sc_drake.sim.scenario import Scenario, dump_scenario, load_scenario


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
        "from sc_drake.sim.builder import models_dir;"
        "from sc_drake.sim.scenario import diagrams_dir, load_scenario;"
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
    """Every shipped scenario YAML loads with its mode; the mode scenarios' values are the
    defaults, so they run the same trials as ``Scenario(mode=...)``."""
    for mode in ("manual", "bsc", "bsc_sa"):
        assert load_scenario(mode) == Scenario(name=mode, mode=mode)
    assert load_scenario("demo") == Scenario(name="demo")
    demo = load_run("demo")
    assert demo.scenario == "demo"
    assert (demo.operator.spec, demo.operator.seed, demo.operator.cycles) == ("novice:1", 7, 9)
    assert (demo.demonstrator.spec, demo.demonstrator.seed, demo.demonstrator.cycles) == (
        "skilled_practice",
        11,
        3,
    )


def test_a_checkout_reads_its_own_data_folders():
    """Code run from a source tree (a clone, a worktree on PYTHONPATH) reads that tree's
    diagrams/ and models/, not an installed copy's, so that code and data agree."""
    import sc_drake.sim.scenario as scenario_module
    from sc_drake.sim.builder import models_dir
    from sc_drake.sim.scenario import diagrams_dir

    root = Path(scenario_module.__file__).resolve().parents[2]
    if not (root / "pyproject.toml").is_file():
        pytest.skip("sc_drake is imported from an installed copy")
    assert diagrams_dir() == root / "diagrams"
    assert models_dir() == root / "models"


def _dump(argv: list[str], path: Path, capsys) -> Scenario:
    assert main([*argv, "--dump-scenario", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    return load_scenario(path)


def _dump_run(argv: list[str], path: Path, capsys) -> RunDocument:
    assert main([*argv, "--dump-run", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    return load_run(path)


def _dump_study(argv: list[str], path: Path, capsys):
    from sc_drake.study.settings import load_study

    assert main([*argv, "--dump-study", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    return load_study(path)


def test_dump_scenario_writes_the_effective_scenario_and_runs_nothing(tmp_path, capsys):
    """``--dump-scenario FILE``: the scenario with the options applied is written, exit 0, and
    no output folder is made."""
    out = tmp_path / "never"
    argv = ["simulate", "--mode", "bsc", "--operator", "novice:2", "--seed", "5", "--cycles", "2"]
    argv += ["--preset", "tuned", "--out", str(out)]
    sim = _dump(argv, tmp_path / "sim.yaml", capsys)
    assert sim.mode == "bsc" and sim.shared_control.preset == "tuned"
    run = _dump_run(argv, tmp_path / "sim_run.yaml", capsys)
    assert run.scenario == sim
    assert (run.operator.spec, run.operator.seed, run.operator.cycles) == ("novice:2", 5, 2)
    st = _dump_study(
        ["study", "--operators", "3", "--arms", "manual,bsc_tuned", "--no-record"]
        + ["--population", "hand", "--assisted-cycles", "4", "--out", str(out)],
        tmp_path / "study.yaml",
        capsys,
    ).study
    assert (st.n_operators, st.arms, st.record, st.population, st.assisted_cycles) == (
        3,
        ("manual", "bsc_tuned"),
        False,
        "hand",
        4,
    )
    oracle = _dump_study(
        ["study", "--arms", "oracle", "--demonstrator", "skilled_practice", "--out", str(out)],
        tmp_path / "oracle.yaml",
        capsys,
    ).study
    assert oracle.arms == ("manual", "bsc", "bsc_sa", "bsc_oracle", "bsc_sa_oracle")
    assert oracle.demonstrator == "skilled_practice"
    argv = ["demo", "--cycles", "1", "--out", str(out)]
    demo = _dump_run(argv, tmp_path / "demo.yaml", capsys)
    assert demo.operator.cycles == 1 and demo.demonstrator.cycles == 1
    assert demo.operator.seed == 7 and demo.demonstrator.seed == 11
    assert demo.scenario == _dump(argv, tmp_path / "demo_scenario.yaml", capsys)
    assert not out.exists()


@pytest.mark.parametrize("command", ["simulate", "study", "demo"])
def test_a_dumped_scenario_reproduces_itself(command, tmp_path, capsys):
    """``--scenario`` of a dumped scenario gives the same effective scenario, value by value."""
    first = _dump([command, "--preset", "tuned"], tmp_path / "a.yaml", capsys)
    again = _dump([command, "--scenario", str(tmp_path / "a.yaml")], tmp_path / "b.yaml", capsys)
    assert again == first and dump_scenario(again) == dump_scenario(first)


BAD_SCENARIOS = {
    "unknown_field.yaml": "plant:\n  wheels: 4\n",
    "short_pose.yaml": "plant:\n  initial_q: [0.0, 0.3]\n",
    "bad_mode.yaml": "mode: auto\n",
    "not_yaml.yaml": "plant: [1, 2\n",
    "bad_preset.yaml": "shared_control:\n  preset: fast\n",
}


@pytest.mark.parametrize("command", ["simulate", "study", "demo", "teleop"])
def test_bad_scenario_input_is_a_one_line_error(command, tmp_path, capsys):
    """A scenario that does not load exits 2 with one line naming ``--scenario`` and the file."""
    files = {name: tmp_path / name for name in BAD_SCENARIOS}
    for name, text in BAD_SCENARIOS.items():
        files[name].write_text(text)
    files["missing.yaml"] = tmp_path / "missing.yaml"
    for name, path in files.items():
        code = main([command, "--scenario", str(path), "--dump-scenario", str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert code == 2, (name, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert err.startswith(f"sc-drake {command}: --scenario:") and name in err, err
    assert not (tmp_path / "o").exists()


def test_demo_cycles_is_hidden_and_checked(capsys):
    """``demo --cycles`` is left out of the help and takes integers >= 1 only."""
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    assert "--cycles" not in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["demo", "--cycles", "0"])
    assert exit_info.value.code == 2 and "--cycles" in capsys.readouterr().err


def test_subgoal_rule_is_a_study_setting(tmp_path: Path, capsys):
    """``study --subgoal-rule paper`` lands in the effective study document (so its
    study.yaml runs the same identification); a bad value is a one-line error, exit 2."""
    path = tmp_path / "s.yaml"
    assert _dump_study(["study", "--subgoal-rule", "paper"], path, capsys).study.subgoal_rule == (
        "paper"
    )
    with pytest.raises(SystemExit) as err:
        main(["study", "--subgoal-rule", "bogus", "--dump-study", str(path)])
    assert err.value.code == 2


def test_demo_subgoal_rule_is_its_option(tmp_path: Path, recwarn):
    """The demo's subgoal rule is ``--subgoal-rule`` (default: the study's, recurrent); an
    older-format scenario's study section gives it when the option does not, with a warning."""
    from sc_drake.cli import build_parser
    from sc_drake.cli.demo import demo_inputs, demo_subgoal_rule
    from sc_drake.sim.scenario import LegacyScenarioWarning, read_scenario

    parse = build_parser().parse_args
    assert demo_subgoal_rule(parse(["demo"])) == ("recurrent", "")
    assert demo_subgoal_rule(parse(["demo", "--subgoal-rule", "paper"]))[0] == "paper"
    old = tmp_path / "old.yaml"
    old.write_text("name: demo\nstudy:\n  subgoal_rule: paper\n")
    read = read_scenario(old)
    assert demo_subgoal_rule(parse(["demo", "--scenario", str(old)]), read)[0] == "paper"
    assert demo_inputs(parse(["demo", "--scenario", str(old)]))[1] == "paper"
    assert recwarn.pop(LegacyScenarioWarning)
    args = parse(["demo", "--scenario", str(old), "--subgoal-rule", "recurrent"])
    assert demo_subgoal_rule(args, read)[0] == "recurrent"
