"""The study and calibration documents: typed YAML of their own that name a scenario.

Round trips of each document (the scenario named by file, shipped name, inline or left to
the default), the scenario a document names, the documents a run folder keeps, the older
format (a scenario file carrying a ``study:`` section, and a ``config.pickle`` written while
it did), and the command line's one-line errors for a bad document. Nothing is simulated.
"""

from __future__ import annotations

import argparse
import dataclasses
import pickle
import warnings

import pytest

from sc_drake.cli import main
from sc_drake.sim.scenario import (
    LegacyScenarioWarning,
    Scenario,
    SharedControlConfig,
    dump_scenario,
    load_scenario,
    read_scenario,
    save_scenario,
)
from sc_drake.study.calibrate import (
    CalibrationConfig,
    CalibrationDocument,
    dump_calibration,
    load_calibration,
    save_calibration,
)
from sc_drake.study.protocol import StudyConfig
from sc_drake.study.settings import (
    StudyDocument,
    StudySettings,
    default_study_scenario,
    dump_study,
    legacy_settings,
    load_study,
    save_study,
)

TINY = StudySettings(n_operators=2, seed=5, arms=("manual", "bsc"), population="hand")

#: A scenario file of the older format: the simulated world and a study section.
OLD_SCENARIO = """\
name: old
plant:
  time_step: 0.004
hydraulics:
  period: 0.02
study:
  n_operators: 2
  seed: 5
  arms: [manual, bsc]
  population: hand
  subgoal_rule: paper
"""


@pytest.mark.parametrize(
    "scenario", ["", "scenario.yaml", "bsc_sa", Scenario(name="inline", mode="bsc")]
)
def test_a_study_document_round_trips(scenario, tmp_path):
    """Every value written, read back equal, whether the scenario is named by file, by a
    shipped name, left empty or given inline; a named scenario is written as a plain string."""
    document = StudyDocument(scenario=scenario, study=TINY)
    text = dump_study(document)
    assert load_study(data=text) == document
    if isinstance(scenario, str):
        assert text.startswith(f"scenario: '{scenario}'\n") and "!!" not in text
    path = save_study(document, tmp_path / "study.yaml")
    assert path.read_text().startswith("# sc_drake study\n")
    assert load_study(path) == document


@pytest.mark.parametrize("scenario", ["", "scenario.yaml", Scenario(name="inline")])
def test_a_calibration_document_round_trips(scenario, tmp_path):
    """As the study document: every value written, read back equal."""
    config = CalibrationConfig(trials=3, novices=2, cycles=1, manual_cycles=1, demo_cycles=1)
    document = CalibrationDocument(scenario=scenario, calibration=config)
    assert load_calibration(data=dump_calibration(document)) == document
    path = save_calibration(document, tmp_path / "calibration.yaml")
    assert path.read_text().startswith("# sc_drake calibration\n")
    assert load_calibration(path) == document


def test_a_partial_document_keeps_the_defaults():
    """A document lists only what differs from the defaults; an empty one is the default."""
    assert load_study(data="# nothing\n") == StudyDocument()
    assert load_study(data="study:\n  n_operators: 3\n").study == StudySettings(n_operators=3)
    assert load_calibration(data="calibration: {trials: 4}\n").calibration.trials == 4


def test_the_study_document_names_its_scenario(tmp_path):
    """A relative file is read from the document's folder; a shipped name is that scenario;
    empty is the default study scenario; inline is the scenario itself."""
    save_scenario(Scenario(name="mine", mode="bsc_sa"), tmp_path / "scenario.yaml")
    save_study(StudyDocument("scenario.yaml", TINY), tmp_path / "study.yaml")
    document = load_study(tmp_path / "study.yaml")
    assert document.scenario_file(tmp_path).scenario == Scenario(name="mine", mode="bsc_sa")
    assert StudyDocument("bsc").scenario_file().scenario == load_scenario("bsc")
    assert StudyDocument().scenario_file().scenario == default_study_scenario()
    inline = Scenario(name="inline")
    assert StudyDocument(inline).scenario_file().scenario is inline
    with pytest.raises(ValueError, match="no scenario file 'missing.yaml'"):
        StudyDocument("missing.yaml").scenario_file(tmp_path)
    assert CalibrationDocument().scenario_file().scenario == Scenario()


def test_the_scenario_holds_no_study():
    """The scenario is the simulated world only: no study section, and a scenario YAML with
    a study's own field is refused."""
    assert "study" not in {f.name for f in dataclasses.fields(Scenario)}
    assert "study:" not in dump_scenario(Scenario())
    with pytest.raises(ValueError, match="n_operators"):
        load_scenario(data="n_operators: 3\n")


def test_documents_refuse_bad_values():
    """Wrong types or values are ValueErrors naming the field (or the source)."""
    with pytest.raises(ValueError, match="StudyDocument.scenario"):
        StudyDocument(scenario=3)
    with pytest.raises(ValueError, match="StudyDocument.study"):
        StudyDocument(study=Scenario())
    with pytest.raises(ValueError, match="CalibrationDocument.calibration"):
        CalibrationDocument(calibration=TINY)
    with pytest.raises(ValueError, match="n_operatos"):
        load_study(data="study: {n_operatos: 3}\n")
    with pytest.raises(ValueError, match="got a scenario's sections"):
        load_study(data=OLD_SCENARIO)
    with pytest.raises(ValueError, match="no such file"):
        load_calibration("/no/such/calibration.yaml")


def test_an_older_scenario_file_loads_and_its_study_section_is_read_as_the_settings():
    """The older format still loads: the scenario without its study section (a warning says
    it is not read), and the section as study settings, values as written."""
    with pytest.warns(LegacyScenarioWarning, match="older format"):
        scenario = load_scenario(data=OLD_SCENARIO)
    assert scenario.name == "old" and scenario.plant.time_step == 0.004
    read = read_scenario(data=OLD_SCENARIO)
    assert read.scenario == scenario and set(read.legacy) == {"study"}
    assert legacy_settings(read) == dataclasses.replace(TINY, subgoal_rule="paper")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        current = read_scenario(data=dump_scenario(scenario))
    assert current.legacy == {} and legacy_settings(current) is None


def _cli(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_study_runs_an_older_scenario_file_with_one_warning_line(tmp_path, capsys):
    """``study --scenario OLD`` reads its study section as the settings and says so in one
    line; with ``--study`` given, the document's settings are used and the section is not."""
    old = tmp_path / "old.yaml"
    old.write_text(OLD_SCENARIO)
    code, _, err = _cli(
        ["study", "--scenario", str(old), "--dump-study", str(tmp_path / "a")], capsys
    )
    assert code == 0 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("sc-drake study: warning:") and str(old) in err and "--study" in err
    document = load_study(tmp_path / "a")
    assert document.study == dataclasses.replace(TINY, subgoal_rule="paper")
    assert document.scenario == read_scenario(old).scenario
    save_study(StudyDocument(study=StudySettings(n_operators=4)), tmp_path / "s.yaml")
    argv = ["study", "--study", str(tmp_path / "s.yaml"), "--scenario", str(old)]
    code, _, err = _cli(
        [*argv, "--population", "hand", "--dump-study", str(tmp_path / "b")], capsys
    )
    assert code == 0 and err.count("\n") == 1 and "is not read" in err, err
    assert load_study(tmp_path / "b").study.n_operators == 4


def test_other_commands_load_an_older_scenario_file_with_one_warning_line(tmp_path, capsys):
    """``simulate --scenario OLD`` runs its scenario; one line says the study section is not
    read."""
    old = tmp_path / "old.yaml"
    old.write_text(OLD_SCENARIO)
    out = tmp_path / "sim.yaml"
    code, _, err = _cli(["simulate", "--scenario", str(old), "--dump-scenario", str(out)], capsys)
    assert code == 0 and err.count("\n") == 1, err
    assert err.startswith("sc-drake simulate: warning:") and "not read" in err
    assert load_scenario(out).plant.time_step == 0.004


def test_a_study_document_runs_the_same_study_again(tmp_path, capsys):
    """``--study FILE`` with the options given over it; the dumped document (scenario inline)
    gives the same effective study when it is read again."""
    save_scenario(
        Scenario(name="mine", shared_control=SharedControlConfig("tuned")), tmp_path / "w.yaml"
    )
    save_study(StudyDocument("w.yaml", TINY), tmp_path / "s.yaml")
    first = tmp_path / "first.yaml"
    argv = ["study", "--study", str(tmp_path / "s.yaml"), "--operators", "3"]
    assert _cli([*argv, "--dump-study", str(first)], capsys)[0] == 0
    document = load_study(first)
    assert document.study == dataclasses.replace(TINY, n_operators=3)
    assert document.scenario.name == "mine" and document.scenario.shared_control.preset == "tuned"
    again = tmp_path / "again.yaml"
    assert _cli(["study", "--study", str(first), "--dump-study", str(again)], capsys)[0] == 0
    assert again.read_text() == first.read_text()


BAD_STUDIES = {
    "unknown_field.yaml": "study:\n  n_operatos: 3\n",
    "bad_value.yaml": "study:\n  n_operators: 0\n",
    "bad_arm.yaml": "study:\n  arms: [manual, nope]\n",
    "not_yaml.yaml": "study: [1\n",
    "a_scenario.yaml": OLD_SCENARIO,
    "missing_scenario.yaml": "scenario: nowhere.yaml\n",
}


@pytest.mark.parametrize("name", [*BAD_STUDIES, "missing.yaml"])
def test_a_bad_study_document_is_a_one_line_error(name, tmp_path, capsys):
    """exit 2, one line naming ``--study`` and the file, no traceback, nothing written."""
    path = tmp_path / name
    if name in BAD_STUDIES:
        path.write_text(BAD_STUDIES[name])
    code, _, err = _cli(
        ["study", "--study", str(path), "--dump-study", str(tmp_path / "o")], capsys
    )
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("sc-drake study: --study:") and name in err, err
    assert not (tmp_path / "o").exists()


BAD_CALIBRATIONS = {
    "unknown_field.yaml": "calibration:\n  trails: 3\n",
    "bad_value.yaml": "calibration:\n  optimizer: grid\n",
    "a_scenario.yaml": OLD_SCENARIO,
    "missing_scenario.yaml": "scenario: nowhere.yaml\n",
}


@pytest.mark.parametrize("name", [*BAD_CALIBRATIONS, "missing.yaml"])
def test_a_bad_calibration_document_is_a_one_line_error(name, tmp_path, capsys):
    """exit 2, one line naming ``--config``, no traceback, no calibration started."""
    path = tmp_path / name
    if name in BAD_CALIBRATIONS:
        path.write_text(BAD_CALIBRATIONS[name])
    out = tmp_path / "out"
    code, _, err = _cli(["calibrate", "--config", str(path), "--out", str(out)], capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("sc-drake calibrate: --config:"), err
    assert not out.exists()


def test_calibrate_takes_its_document_and_the_options_over_it(tmp_path, capsys):
    """``--config FILE`` then the options; ``--cycles`` caps the manual and demonstration
    cycles; the dumped document reads back the same; ``--scenario`` replaces the scenario."""
    save_calibration(
        CalibrationDocument("bsc", CalibrationConfig(trials=7, manual_cycles=2)),
        tmp_path / "c.yaml",
    )
    dumped = tmp_path / "d.yaml"
    argv = ["calibrate", "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o")]
    assert _cli([*argv, "--cycles", "1", "--dump-config", str(dumped)], capsys)[0] == 0
    document = load_calibration(dumped)
    config = document.calibration
    assert (config.trials, config.cycles, config.manual_cycles, config.demo_cycles) == (7, 1, 1, 1)
    assert document.scenario == load_scenario("bsc")
    assert _cli([*argv, "--scenario", "manual", "--dump-config", str(dumped)], capsys)[0] == 0
    assert load_calibration(dumped).scenario == load_scenario("manual")
    assert load_calibration(dumped).calibration == CalibrationConfig(trials=7, manual_cycles=2)


def test_a_study_folder_keeps_the_documents_it_runs_with(tmp_path):
    """``OUT/scenario.yaml`` and ``OUT/study.yaml``, which names it: read back, they give the
    study that wrote them."""
    from sc_drake.study.runner import save_documents

    study = StudyConfig(TINY, Scenario(name="mine", mode="bsc"), record_operator=None).resolved()
    files = save_documents(study, tmp_path)
    assert set(files) == {"scenario", "study"}
    document = load_study(files["study"])
    assert document.scenario == "scenario.yaml"
    again = StudyConfig.from_settings(document.study, document.scenario_file(tmp_path).scenario)
    assert again.resolved() == study


def test_a_calibration_folder_keeps_the_documents_it_runs_with(tmp_path):
    """``OUT/scenario.yaml`` (the trials' scenario, under the preset) and
    ``OUT/calibration.yaml``; ``--resume`` reads them, and a resume with another scenario is
    refused."""
    from sc_drake.cli import build_parser
    from sc_drake.cli.calibrate import calibration_inputs
    from sc_drake.study.calibration.run import _prepare

    config = CalibrationConfig(trials=3, novices=2, cycles=1, manual_cycles=1, demo_cycles=1)
    scenario = config.scenario(load_scenario("bsc"))
    _prepare(config, scenario, tmp_path, resume=False)
    (tmp_path / "calibration.db").touch()  # the storage a started calibration has
    document = load_calibration(tmp_path / "calibration.yaml")
    assert document == CalibrationDocument("scenario.yaml", config)
    assert document.scenario_file(tmp_path).scenario == scenario
    args = build_parser().parse_args(["calibrate", "--resume", "--out", str(tmp_path)])
    assert calibration_inputs(args) == (config, scenario)
    _prepare(dataclasses.replace(config, trials=5), scenario, tmp_path, resume=True)
    with pytest.raises(ValueError, match="another scenario"):
        _prepare(config, config.scenario(), tmp_path, resume=True)


def test_a_study_folder_of_the_older_format_resumes(tmp_path):
    """A ``config.pickle`` written while the settings lived in sim/scenario.py and the scenario
    carried them loads: the same study, its scenario without the stray section."""
    from sc_drake.study.runner import load_config

    study = StudyConfig(TINY, record_operator=None).resolved()
    object.__setattr__(study.scenario, "study", study.settings)  # as an older scenario held
    text = pickle.dumps(study, protocol=0)
    old = text.replace(
        b"csc_drake.study.settings\nStudySettings", b"csc_drake.sim.scenario\nStudySettings"
    )
    assert old != text and b"sc_drake.study.settings" not in old
    (tmp_path / "config.pickle").write_bytes(old)
    loaded = load_config(tmp_path)
    assert loaded == study and not hasattr(loaded.scenario, "study")
    assert isinstance(loaded.settings, StudySettings)


def test_the_cli_namespace_of_study_is_unchanged_by_a_document(tmp_path):
    """The document leaves ``args`` as parsed (the options still say what the user gave)."""
    from sc_drake.cli import build_parser
    from sc_drake.cli.study import study_scenario

    save_study(StudyDocument(study=TINY), tmp_path / "s.yaml")
    args = build_parser().parse_args(["study", "--study", str(tmp_path / "s.yaml")])
    before = argparse.Namespace(**vars(args))
    settings, scenario = study_scenario(args)
    assert settings == TINY and scenario == default_study_scenario() and args == before
