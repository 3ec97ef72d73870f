"""The run document: a single run's simulated operators, typed YAML of its own that names a
scenario (``sc-drake simulate`` and ``sc-drake demo``).

Round trips (the scenario named by file, shipped name, inline or left to the default), the
scenario a document names, the shipped demo document, the older format (a scenario file that
carries ``operator:`` and ``demonstrator:`` sections, and a ``config.pickle`` written while it
did), and the command line's ``--run`` / ``--dump-run`` with their one-line errors. Nothing is
simulated.
"""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import pytest

from sc_drake.cli import main
from sc_drake.sim.run_document import (
    OperatorConfig,
    RunDocument,
    default_demonstrator,
    dump_run,
    legacy_operators,
    load_run,
    run_path,
    runs_dir,
    save_run,
    shipped_runs,
)
from sc_drake.sim.scenario import (
    LegacyScenarioWarning,
    Scenario,
    dump_scenario,
    load_scenario,
    read_scenario,
    save_scenario,
)

NOVICE = OperatorConfig(spec="novice:2", seed=5, cycles=2)
SKILLED = OperatorConfig(spec="skilled", seed=4, cycles=1)

#: A scenario file of the older format: the simulated world, the run's operators (the
#: demonstrator's cycles left to its default) and a study section.
OLD_SCENARIO = """\
name: old
mode: manual
plant:
  time_step: 0.004
hydraulics:
  period: 0.02
operator:
  spec: novice:2
  seed: 5
  cycles: 2
demonstrator:
  seed: 4
study:
  n_operators: 2
"""


@pytest.mark.parametrize(
    "scenario", ["", "scenario.yaml", "bsc_sa", Scenario(name="inline", mode="bsc")]
)
def test_a_run_document_round_trips(scenario, tmp_path):
    """Every value written, read back equal, whether the scenario is named by file, by a
    shipped name, left empty or given inline; a named scenario is written as a plain string."""
    document = RunDocument(scenario=scenario, operator=NOVICE, demonstrator=SKILLED)
    text = dump_run(document)
    assert load_run(data=text) == document
    if isinstance(scenario, str):
        assert text.startswith(f"scenario: '{scenario}'\n") and "!!" not in text
    path = save_run(document, tmp_path / "run.yaml")
    assert path.read_text().startswith("# sc_drake run\n")
    assert load_run(path) == document


def test_a_partial_run_document_keeps_the_defaults():
    """A document lists only what differs from the defaults (those the scenario had when it
    carried the operators); an empty one is the default."""
    assert load_run(data="# nothing\n") == RunDocument()
    document = load_run(data="operator:\n  seed: 3\ndemonstrator:\n  seed: 11\n")
    assert document.operator == OperatorConfig(seed=3)
    assert document.demonstrator == dataclasses.replace(default_demonstrator(), seed=11)
    assert RunDocument().demonstrator == OperatorConfig("skilled_practice", 0, 3)


def test_the_run_document_names_its_scenario(tmp_path):
    """A relative file is read from the document's folder; a shipped name is that scenario;
    empty is the default given (``Scenario()`` without one); inline is the scenario itself."""
    save_scenario(Scenario(name="mine", mode="bsc_sa"), tmp_path / "scenario.yaml")
    save_run(RunDocument("scenario.yaml", NOVICE), tmp_path / "run.yaml")
    document = load_run(tmp_path / "run.yaml")
    assert document.scenario_file(tmp_path).scenario == Scenario(name="mine", mode="bsc_sa")
    assert RunDocument("bsc").scenario_file().scenario == load_scenario("bsc")
    assert RunDocument().scenario_file().scenario == Scenario()
    assert RunDocument().scenario_file(default=load_scenario("manual")).scenario.name == "manual"
    inline = Scenario(name="inline")
    assert RunDocument(inline).scenario_file().scenario is inline
    with pytest.raises(ValueError, match="no scenario file 'missing.yaml'"):
        RunDocument("missing.yaml").scenario_file(tmp_path)


def test_the_demo_run_document_is_shipped():
    """``diagrams/runs/demo.yaml``: the demo's operators, in the shipped demo scenario; a
    shipped name loads as its file does; an unknown name says which ones there are."""
    assert "demo" in shipped_runs() and run_path("demo") == runs_dir() / "demo.yaml"
    demo = load_run("demo")
    assert demo == RunDocument(
        "demo", OperatorConfig("novice:1", 7, 9), OperatorConfig("skilled_practice", 11, 3)
    )
    assert demo.scenario_file(runs_dir()).scenario == load_scenario("demo")
    with pytest.raises(ValueError, match="no run document 'nope'.*demo"):
        load_run("nope")


def test_the_scenario_holds_no_operators():
    """The scenario is the station only: no operator sections in it or its YAML."""
    names = {f.name for f in dataclasses.fields(Scenario)}
    assert not names & {"operator", "demonstrator", "study"}
    assert "operator:" not in dump_scenario(Scenario())
    assert "operator:" not in dump_scenario(load_scenario("demo"))


def test_run_documents_refuse_bad_values():
    """Wrong types or values are ValueErrors naming the field (or the source); a scenario file
    in a run document's place says so."""
    with pytest.raises(ValueError, match="RunDocument.scenario"):
        RunDocument(scenario=3)
    with pytest.raises(ValueError, match="RunDocument.operator"):
        RunDocument(operator=Scenario())
    with pytest.raises(ValueError, match="RunDocument.demonstrator"):
        RunDocument(demonstrator="skilled")
    with pytest.raises(ValueError, match="sped"):
        load_run(data="operator: {sped: skilled}\n")
    with pytest.raises(ValueError, match="cycles"):
        load_run(data="operator: {cycles: 0}\n")
    with pytest.raises(ValueError, match="got a scenario's sections \\(name, mode, plant"):
        load_run(data=OLD_SCENARIO)


def test_an_older_scenario_file_loads_and_its_operators_are_read_as_a_run_document():
    """The older format still loads: the scenario without its operator sections (a warning
    says they are not read), and the sections as a run document's operators, values as
    written, the others the defaults."""
    with pytest.warns(LegacyScenarioWarning, match="operator, demonstrator, study sections are"):
        scenario = load_scenario(data=OLD_SCENARIO)
    assert scenario.name == "old" and scenario.plant.time_step == 0.004
    read = read_scenario(data=OLD_SCENARIO)
    assert read.scenario == scenario
    assert set(read.legacy) == {"operator", "demonstrator", "study"}
    document = legacy_operators(read)
    assert document.operator == NOVICE
    assert document.demonstrator == dataclasses.replace(default_demonstrator(), seed=4)
    only = read_scenario(data="name: x\noperator: {seed: 2}\n")
    kept = RunDocument(demonstrator=SKILLED)
    assert legacy_operators(only, kept) == RunDocument(
        operator=OperatorConfig(seed=2), demonstrator=SKILLED
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        current = read_scenario(data=dump_scenario(scenario))
    assert current.legacy == {} and legacy_operators(current, kept) == kept


def test_a_study_folder_whose_scenario_carried_operators_resumes(tmp_path):
    """A ``config.pickle`` written while the scenario carried the operators (of the class then
    in sim/scenario.py) loads: the same study, its scenario without them."""
    from sc_drake.study.protocol import StudyConfig
    from sc_drake.study.runner import load_config
    from sc_drake.study.settings import StudySettings

    settings = StudySettings(n_operators=2, seed=5, arms=("manual", "bsc"), population="hand")
    study = StudyConfig(settings, record_operator=None).resolved()
    object.__setattr__(study.scenario, "operator", NOVICE)  # as an older scenario held
    text = pickle.dumps(study, protocol=0)
    old = text.replace(
        b"csc_drake.sim.run_document\nOperatorConfig", b"csc_drake.sim.scenario\nOperatorConfig"
    )
    assert old != text and b"sc_drake.sim.run_document" not in old
    (tmp_path / "config.pickle").write_bytes(old)
    loaded = load_config(tmp_path)
    assert loaded == study and not hasattr(loaded.scenario, "operator")


def _cli(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("command", ["simulate", "demo"])
def test_a_dumped_run_document_runs_the_same_run_again(command, tmp_path, capsys):
    """``--dump-run`` writes the effective document (scenario inline, the options applied);
    ``--run`` of it gives the same document again, text for text."""
    first = tmp_path / "first.yaml"
    argv = [command, "--preset", "tuned", "--cycles", "2", "--dump-run", str(first)]
    assert _cli(argv, capsys)[0] == 0
    document = load_run(first)
    assert document.operator.cycles == 2 and document.scenario.shared_control.preset == "tuned"
    again = tmp_path / "again.yaml"
    assert _cli([command, "--run", str(first), "--dump-run", str(again)], capsys)[0] == 0
    assert again.read_text() == first.read_text()


def test_the_options_override_the_run_document(tmp_path, capsys):
    """``simulate --run FILE`` with ``--operator``/``--seed``/``--mode`` over it; the document's
    scenario file is read from its folder, and ``--scenario`` replaces it."""
    save_scenario(Scenario(name="mine", mode="bsc"), tmp_path / "w.yaml")
    save_run(RunDocument("w.yaml", NOVICE, SKILLED), tmp_path / "r.yaml")
    out = tmp_path / "o.yaml"
    argv = ["simulate", "--run", str(tmp_path / "r.yaml"), "--dump-run", str(out)]
    assert _cli([*argv, "--seed", "9", "--mode", "manual"], capsys)[0] == 0
    document = load_run(out)
    assert document.operator == dataclasses.replace(NOVICE, seed=9)
    assert document.demonstrator == SKILLED
    assert document.scenario == Scenario(name="mine", mode="manual")
    assert _cli([*argv, "--scenario", "bsc_sa"], capsys)[0] == 0
    assert load_run(out).scenario == load_scenario("bsc_sa")
    assert load_run(out).operator == NOVICE


def test_the_default_runs_are_those_of_before(tmp_path, capsys):
    """Without ``--run``: ``simulate`` runs the default operator in the shipped scenario of its
    mode, ``demo`` the shipped demo document in the demo scenario (as ``run_demo`` does by
    default, and with ``--scenario demo``)."""
    out = tmp_path / "o.yaml"
    assert _cli(["simulate", "--mode", "bsc", "--dump-run", str(out)], capsys)[0] == 0
    assert load_run(out) == RunDocument(load_scenario("bsc"))
    assert _cli(["demo", "--dump-run", str(out)], capsys)[0] == 0
    from sc_drake.study.demo import demo_run

    shipped = dataclasses.replace(load_run("demo"), scenario=load_scenario("demo"))
    assert load_run(out) == shipped == demo_run()
    assert _cli(["demo", "--scenario", "demo", "--dump-run", str(out)], capsys)[0] == 0
    assert load_run(out) == shipped


@pytest.mark.parametrize("command", ["simulate", "demo"])
def test_an_older_scenario_file_gives_its_operators_with_one_warning_line(
    command, tmp_path, capsys
):
    """``--scenario OLD``: its operators are the run's, and one line says so (and what the
    study section does); with ``--run`` given the document's operators are used and the line
    says the sections are not read."""
    old = tmp_path / "old.yaml"
    old.write_text(OLD_SCENARIO)
    out = tmp_path / "o.yaml"
    code, _, err = _cli([command, "--scenario", str(old), "--dump-run", str(out)], capsys)
    assert code == 0 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"sc-drake {command}: warning: {old}: a scenario file of the older")
    assert "read as the run's operators" in err and "--run" in err and "study section" in err
    document = load_run(out)
    assert document.operator.seed == 5 and document.demonstrator.seed == 4
    assert document.scenario == read_scenario(old).scenario
    save_run(RunDocument(operator=SKILLED), tmp_path / "r.yaml")
    argv = [command, "--run", str(tmp_path / "r.yaml"), "--scenario", str(old)]
    code, _, err = _cli([*argv, "--dump-run", str(out)], capsys)
    assert code == 0 and err.count("\n") == 1 and "not read (--run gives" in err, err
    assert load_run(out).operator == SKILLED


@pytest.mark.parametrize("command", ["teleop", "study"])
def test_other_commands_leave_an_older_files_operators_unread(command, tmp_path, capsys):
    """Commands without operators of a run say, in one line, that the sections are not read."""
    old = tmp_path / "old.yaml"
    old.write_text(OLD_SCENARIO.replace("study:\n  n_operators: 2\n", ""))
    code, _, err = _cli([command, "--scenario", str(old), "--dry-run"], capsys)
    assert code == 0 and err.count("\n") == 1, err
    assert "operator, demonstrator sections are not read" in err and "--run" in err, err


BAD_RUNS = {
    "unknown_field.yaml": "operator:\n  sped: skilled\n",
    "bad_value.yaml": "operator:\n  cycles: 0\n",
    "bad_spec.yaml": "demonstrator:\n  spec: expert\n",
    "not_yaml.yaml": "operator: [1\n",
    "a_scenario.yaml": OLD_SCENARIO,
    "missing_scenario.yaml": "scenario: nowhere.yaml\n",
}


@pytest.mark.parametrize("command", ["simulate", "demo"])
@pytest.mark.parametrize("name", [*BAD_RUNS, "missing.yaml"])
def test_a_bad_run_document_is_a_one_line_error(command, name, tmp_path, capsys):
    """exit 2, one line naming ``--run`` and the file, no traceback, nothing written."""
    path = tmp_path / name
    if name in BAD_RUNS:
        path.write_text(BAD_RUNS[name])
    code, _, err = _cli(
        [command, "--run", str(path), "--dump-run", str(tmp_path / "o"), "--out", str(tmp_path)],
        capsys,
    )
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"sc-drake {command}: --run:") and name in err, err
    assert not (tmp_path / "o").exists()
