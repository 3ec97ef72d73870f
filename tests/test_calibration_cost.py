"""The calibration's cost line (simulated s per trial, trials per hour): from a result, from
the outputs of a scheduler run over the fake executor, and in ``sc-drake calibrate``'s output."""

from __future__ import annotations

from pathlib import Path

import optuna
import pytest
from test_calibration_scheduler import FakeClient, PruneTrialOne, fake_arm, make_study

from sc_drake.cli import main
from sc_drake.study.calibration.config import CalibrationConfig
from sc_drake.study.calibration.report import CalibrationResult, write_outputs
from sc_drake.study.calibration.scheduler import TrialScheduler


def _result(sim_time: float, n_finished: int, wall: float) -> CalibrationResult:
    return CalibrationResult({}, 0.5, {}, n_finished, wall, {}, sim_time, n_finished)


def test_the_cost_line_of_a_result():
    """25 trials of 7 100 simulated s in 73 min: 7100 s per trial, 20.5 trials per hour."""
    line = _result(25 * 7100.0, 25, 73 * 60.0).cost_line()
    assert line == (
        "cost: 7100 simulated s per trial, 20.5 trials per hour "
        "(25 trials, 177500 simulated s in 4380 s wall)"
    )
    assert _result(0.0, 0, 10.0).cost_line() == "cost: no finished trial"


def test_the_outputs_count_complete_and_pruned_trials_and_their_simulated_time(tmp_path):
    """Trial 1 pruned after its first novice: it counts as a trial, with the time it ran."""
    config = CalibrationConfig(trials=3, novices=2, novice_batch=1)
    study = make_study(PruneTrialOne())
    TrialScheduler(study, FakeClient(), config, ["a", "b"], fake_arm, False).run()
    states = [t.state for t in study.trials]
    assert states.count(optuna.trial.TrialState.PRUNED) == 1
    result = write_outputs(
        study, config, tmp_path, 1800.0, config.seeds(), config.evaluation_seeds()
    )
    sim = sum(t.user_attrs["sim_time_s"] for t in study.trials)
    assert result.n_trials == 2 and result.n_finished == 3
    assert result.sim_time == pytest.approx(sim)
    assert result.cost_line().startswith(f"cost: {sim / 3:.0f} simulated s per trial, 6.0 trials")


def test_calibrate_prints_the_cost_line(tmp_path, monkeypatch, capsys):
    from sc_drake.study import calibrate as module

    fitted = {
        "manual/1-3/cycle_time_s": dict.fromkeys(
            ("mean", "ci95_low", "ci95_high", "paper", "paper_half_width", "z"), 1.0
        )
    }
    result = CalibrationResult({"reliance": 0.5}, 0.1, fitted, 4, 1200.0, {}, 4 * 900.0, 4)
    monkeypatch.setattr(module, "calibrate", lambda *a, **k: result)
    assert main(["calibrate", "--trials", "4", "--out", str(Path(tmp_path) / "cal")]) == 0
    out = capsys.readouterr().out
    assert "cost: 900 simulated s per trial, 12.0 trials per hour" in out.splitlines()[-1]
