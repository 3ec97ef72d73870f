"""The identification's departures from the paper, the subgoal rule as a study setting, and
both departure lists in the study's description."""

import pytest

from sc_drake.identification import IdentificationParams, RecurrenceParams
from sc_drake.identification.identify import departures
from sc_drake.study.protocol import TASK_IDENTIFICATION, StudyConfig
from sc_drake.study.settings import StudySettings


def test_the_paper_s_method_as_written_has_no_departure():
    paper = IdentificationParams(subgoal_rule="paper", window_align="start")
    assert not any(departures(paper).values())
    assert departures(IdentificationParams(subgoal_rule="paper"))["window_alignment"]  # cover


def test_the_task_identification_lists_its_departures():
    d = departures(TASK_IDENTIFICATION)
    assert d["recurrent_subgoals"] and d["given_command_range"] and d["recovered_visits"]
    assert not departures(IdentificationParams(subgoal_rule="paper"))["recovered_visits"]
    off = IdentificationParams(recurrence=RecurrenceParams(recover_radius=None))
    assert not departures(off)["recovered_visits"] and departures(off)["recurrent_subgoals"]
    assert not d["window_alignment"] and not d["baseline_method"]
    assert departures(IdentificationParams(method="threshold"))["baseline_method"]


def test_the_study_s_subgoal_rule_sets_its_identification_and_both_lists_are_described():
    given = StudyConfig(
        StudySettings(n_operators=2, subgoal_rule="paper", population="hand"),
        record_operator=None,
    )
    assert given.identification == TASK_IDENTIFICATION  # resolved, not rewritten
    config = given.resolved()
    assert config.identification.subgoal_rule == "paper"
    assert config.identification.window_align == "cover"  # the paper rule's own default
    assert config.identification.weights == TASK_IDENTIFICATION.weights
    described = config.describe()
    assert described["departures"]["identification"]["recurrent_subgoals"] is False
    assert "edge_floor" in described["departures"]["shared_control"]
    settings = StudySettings(n_operators=2, population="hand")
    default = StudyConfig(settings, record_operator=None).resolved()
    assert default.identification == TASK_IDENTIFICATION
    assert default.describe()["departures"]["identification"]["recurrent_subgoals"] is True


def test_an_unknown_subgoal_rule_is_refused():
    with pytest.raises(ValueError, match="StudySettings.subgoal_rule"):
        StudySettings(subgoal_rule="recur")
