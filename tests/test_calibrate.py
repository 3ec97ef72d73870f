"""Calibration of the novice population: loss, parameters, seeds, end to end and resume."""

import dataclasses
import json

import numpy as np
import pytest

from sc_drake.cli import main
from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.operators.params import NOVICE_POPULATION
from sc_drake.study.calibrate import (
    MISSING_PENALTY,
    PARAMETERS,
    CalibrationConfig,
    calibrate,
    loss,
    loss_inputs,
    population_from,
)
from sc_drake.study.population import SHIPPED_POPULATION, load_population, resolve_population
from sc_drake.study.protocol import StudyConfig
from sc_drake.study.settings import StudySettings


def test_the_loss_never_reads_the_bsc_sa_arm():
    """Only manual and BSC quantities enter the loss; a BSC/SA stage in the input is ignored."""
    assert all(stage in ("manual", "bsc") for stage, _, _ in loss_inputs())
    op = {
        "manual": ([45.53] * 3, [3.78 / 3 / LB_PER_KG] * 3),
        "bsc": (
            [31.10] * 9,
            [4.25 / 3 / LB_PER_KG] * 3 + [2.28 / 3 / LB_PER_KG] * 3 + [2.53 / 3 / LB_PER_KG] * 3,
        ),
    }
    base, _ = loss([op, op])
    with_sa = dict(op, bsc_sa=([1.0] * 9, [99.0] * 9))
    assert loss([with_sa, with_sa])[0] == base


def test_loss_in_units_of_the_papers_half_widths():
    """Exact paper means give 0; manual time one half-width (10.61 s) high gives 1/6."""
    bsc = (
        [31.10] * 9,
        [4.25 / 3 / LB_PER_KG] * 3 + [2.28 / 3 / LB_PER_KG] * 3 + [2.53 / 3 / LB_PER_KG] * 3,
    )
    exact = {"manual": ([45.53] * 3, [3.78 / 3 / LB_PER_KG] * 3), "bsc": bsc}
    assert loss([exact, exact])[0] == pytest.approx(0.0, abs=1e-18)
    slow = {"manual": ([45.53 + 10.61] * 3, [3.78 / 3 / LB_PER_KG] * 3), "bsc": bsc}
    value, fitted = loss([slow, slow])
    assert value == pytest.approx(1.0 / 6.0)
    assert fitted["manual/1-3/cycle_time_s"]["z"] == pytest.approx(1.0)
    short = {"manual": ([45.53] * 3, [0.5] * 3), "bsc": ([31.1] * 3, [0.5] * 3)}
    value, fitted = loss([short])
    assert fitted["bsc/7-9/dirt_lb"]["n"] == 0
    assert value >= 2 * MISSING_PENALTY / 6


def test_population_recentred_with_the_same_half_widths_and_bounds_checked():
    """Ranges move to the fitted centres and keep their widths; out-of-bounds is an error."""
    pop = population_from({"reliance": 0.3, "penetration": 0.02, "two_lever_probability": 0.1})
    lo, hi = NOVICE_POPULATION.reliance
    assert pop.reliance == pytest.approx((0.3 - (hi - lo) / 2, 0.3 + (hi - lo) / 2))
    assert np.mean(pop.penetration) == pytest.approx(0.02)
    assert pop.two_lever_probability == 0.1
    assert pop.patience == NOVICE_POPULATION.patience
    with pytest.raises(ValueError, match="outside its bounds"):
        population_from({"reliance": 1.5})
    with pytest.raises(ValueError, match="unknown calibration parameter"):
        population_from({"noise": 0.1})
    assert {p.name for p in PARAMETERS} >= {"crossover_frequency", "penetration", "patience"}


def test_calibration_and_evaluation_seeds_are_disjoint():
    """The default calibration's novice seeds share none with the 20-novice evaluation, whose
    seeds the calibration draws as the study does."""
    cal = {s for row in CalibrationConfig().seeds() for s in row}
    evaluation = StudyConfig(StudySettings(n_operators=20, population="hand")).resolved().seeds()
    assert CalibrationConfig().evaluation_seeds() == evaluation  # the study's seed and rule
    ev = {s for row in evaluation for s in row}
    assert cal and ev and not cal & ev


TINY = CalibrationConfig(trials=2, novices=2, cycles=1, manual_cycles=1, demo_cycles=1)
WALL_KEYS = ("wall_start_s", "wall_end_s")


def _results(trials: list[dict]) -> list[dict]:
    """The trial records without their wall times (which differ from run to run)."""
    return [{k: v for k, v in t.items() if k not in WALL_KEYS} for t in trials]


def test_optimizers_and_batches():
    """The CLI offers the optimizers the calibration has; novices go in batches, in order."""
    from sc_drake.cli.calibrate import OPTIMIZER_CHOICES
    from sc_drake.study.calibrate import OPTIMIZERS

    assert OPTIMIZER_CHOICES == OPTIMIZERS
    assert (
        CalibrationConfig.of_cycles(9).manual_cycles,
        CalibrationConfig.of_cycles(9).demo_cycles,
    ) == (3, 3)
    assert CalibrationConfig.of_cycles(2, trials=4).manual_cycles == 2
    cfg = CalibrationConfig(novices=7, novice_batch=3)
    assert cfg.batches() == [range(0, 3), range(3, 6), range(6, 7)]
    with pytest.raises(ValueError, match="optimizer must be one of"):
        CalibrationConfig(optimizer="grid")
    with pytest.raises(ValueError, match="novice_batch must be an integer >= 1"):
        CalibrationConfig(novice_batch=0)


class _PruneOddTrials:
    """A pruner that stops every odd-numbered trial at its first report."""

    def prune(self, study, trial) -> bool:
        return trial.number % 2 == 1


@pytest.mark.slow
def test_pruned_trials_stop_early_are_recorded_and_resume(tmp_path, monkeypatch):
    """A pruned trial runs only its first batch, is stored as pruned with its partial loss,
    and a resumed calibration counts it and goes on."""
    import optuna

    from sc_drake.study.calibration import run as cal  # where calibrate() finds make_pruner

    class Pruner(_PruneOddTrials, optuna.pruners.BasePruner):
        pass

    monkeypatch.setattr(cal, "make_pruner", lambda config: Pruner())
    cfg = CalibrationConfig(
        trials=2, novices=2, cycles=1, manual_cycles=1, demo_cycles=1, novice_batch=1
    )
    result = calibrate(cfg, tmp_path, workers=1, progress=False)
    d = json.loads((tmp_path / "calibration.json").read_text())
    assert result.n_trials == 1 and d["n_pruned"] == 1
    pruned = [t for t in d["trials"] if t["state"] == "pruned"]
    assert len(pruned) == 1 and pruned[0]["novices_run"] == 1 and pruned[0]["loss"] is None
    assert np.isfinite(pruned[0]["partial_loss"])
    complete = [t for t in d["trials"] if t["state"] == "complete"]
    assert complete[0]["novices_run"] == 2 and complete[0]["sim_time_s"] > pruned[0]["sim_time_s"]
    before = d["trials"]
    again = calibrate(
        dataclasses.replace(cfg, trials=3), tmp_path, workers=1, progress=False, resume=True
    )
    d = json.loads((tmp_path / "calibration.json").read_text())
    assert again.n_trials == 2 and len(d["trials"]) == 3  # trial 2 (even) completes
    assert _results(d["trials"][:2]) == _results(before)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("cal")
    return calibrate(TINY, out, workers=1, progress=False), out


@pytest.mark.slow
def test_tiny_calibration_writes_its_outputs(tiny):
    """calibration.json: parameters, bounds, targets, loss, trials, seeds, wall and sim time."""
    result, out = tiny
    d = json.loads((out / "calibration.json").read_text())
    assert d["n_trials"] == 2 and result.n_trials == 2
    assert {p["name"] for p in d["parameters"]} == {p.name for p in PARAMETERS}
    assert set(d["targets"]) == {"/".join(k) for k in loss_inputs()}
    cal = {s for row in d["calibration_seeds"] for s in row}
    ev = {s for row in d["evaluation_seeds"] for s in row}
    assert len(d["calibration_seeds"]) == 2 and not cal & ev
    assert d["wall_time_s"] > 0 and np.isfinite(d["best_loss"])
    assert all(t["sim_time_s"] > 0 for t in d["trials"])
    assert d["sim_time_s"] == pytest.approx(sum(t["sim_time_s"] for t in d["trials"]))
    for name in ("calibration_convergence.png", "calibration_fit.png", "population.json"):
        assert (out / name).stat().st_size > 0
    pop = load_population(out / "population.json")
    assert pop.reliance[0] <= d["best_params"]["reliance"] <= pop.reliance[1]


@pytest.mark.slow
def test_resume_continues_the_stored_trials(tiny):
    """--resume with 3 trials keeps the first 2 and runs one more."""
    _, out = tiny
    before = json.loads((out / "calibration.json").read_text())["trials"]
    again = calibrate(
        CalibrationConfig(trials=3, novices=2, cycles=1, manual_cycles=1, demo_cycles=1),
        out,
        workers=1,
        progress=False,
        resume=True,
    )
    after = json.loads((out / "calibration.json").read_text())["trials"]
    assert again.n_trials == 3 and _results(after[:2]) == _results(before)
    with pytest.raises(ValueError, match="other settings"):
        calibrate(CalibrationConfig(trials=3, novices=3), out, resume=True)


def test_resume_of_nothing_and_bad_counts_are_clean_cli_errors(tmp_path, capsys):
    """exit 2 and one line naming the argument."""
    for args, name in (
        (["--trials", "0"], "--trials"),
        (["--seed", "-1"], "--seed"),
        (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
        (["--out", "/dev/null/x"], "--out"),
    ):
        argv = ["calibrate", *args] + ([] if name == "--out" else ["--out", str(tmp_path)])
        with pytest.raises(SystemExit) as exit_info:  # refused while parsing, before any work
            main(argv)
        assert exit_info.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and name in err[0], err
    assert main(["calibrate", "--resume", "--out", str(tmp_path / "none")]) == 2
    assert "no calibration to resume" in capsys.readouterr().err


def test_every_corner_of_the_bounds_gives_valid_novices():
    """Each parameter at its lower and upper bound (the others at theirs) samples valid novices."""
    for corner in ("low", "high"):
        values = {p.name: getattr(p, corner) for p in PARAMETERS}
        pop = population_from(values)
        for seed in range(20):
            pop.sample(seed)  # SkillParams validates every field


def test_population_specs_resolve(tmp_path):
    """'hand' is the hand-set population, 'calibrated' the shipped one (while there is one), a
    path its file; a missing or bad file is a ValueError naming it."""
    assert resolve_population("hand") == (NOVICE_POPULATION, "hand")
    pop, source = resolve_population("calibrated")
    if SHIPPED_POPULATION.is_file():
        assert (pop, source) == (load_population(SHIPPED_POPULATION), "calibrated")
    else:
        assert (pop, source) == (NOVICE_POPULATION, "hand")
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    for spec in (str(tmp_path / "none.json"), str(bad)):
        with pytest.raises(ValueError, match=spec.rsplit("/", 1)[-1]):
            resolve_population(spec)


def test_earlier_populations_kept_in_the_docs_carry_at_the_task_pitch():
    """The two population files the study's docs use for runs made before the novices carried
    curled load, carry at the task's pitch, and are the hand-set ranges and a six-parameter
    calibration (tempo off)."""
    from pathlib import Path

    from sc_drake.operators.params import TEMPO_OFF

    folder = Path(__file__).resolve().parent.parent / "docs" / "populations"
    hand = load_population(folder / "hand_task_carry.json")
    assert hand == dataclasses.replace(NOVICE_POPULATION, carry_curled_share=0.0)
    earlier = load_population(folder / "six_parameters_task_carry.json")
    assert earlier.carry_curled_share == 0.0
    for name, off in TEMPO_OFF.items():
        assert getattr(earlier, name) == (off, off)
    assert not earlier.sample(0).carry_curled


def test_startup_trials_asked_together_draw_what_one_by_one_draws():
    """The random start of the sampler does not depend on results: asking its trials
    together (as the calibration does) draws the same values as asking them one by one."""
    import optuna

    from sc_drake.study.calibrate import STARTUP_TRIALS

    optuna.logging.set_verbosity(optuna.logging.WARNING)

    def sampler_study():
        sampler = optuna.samplers.TPESampler(seed=3, n_startup_trials=STARTUP_TRIALS)
        return optuna.create_study(sampler=sampler)

    def draw(trial):
        return [trial.suggest_float(p.name, p.low, p.high) for p in PARAMETERS]

    one_by_one, together = sampler_study(), sampler_study()
    values_a = []
    for _ in range(STARTUP_TRIALS + 2):
        trial = one_by_one.ask()
        values_a.append(draw(trial))
        one_by_one.tell(trial, sum(values_a[-1]))
    asked = [together.ask() for _ in range(STARTUP_TRIALS)]
    values_b = [draw(t) for t in asked]
    for trial, v in reversed(list(zip(asked, values_b, strict=True))):  # told in any order
        together.tell(trial, sum(v))
    for _ in range(2):
        trial = together.ask()
        values_b.append(draw(trial))
        together.tell(trial, sum(values_b[-1]))
    assert values_a == values_b


@pytest.mark.slow
def test_tiny_calibration_is_the_same_with_two_workers(tiny, tmp_path):
    """Trials run together on two workers give the one-worker run's parameters and losses."""
    _, out = tiny
    calibrate(TINY, tmp_path, workers=2, progress=False)
    one = json.loads((out / "calibration.json").read_text())
    two = json.loads((tmp_path / "calibration.json").read_text())
    # the fixture's directory may have been resumed to more trials by another test
    assert _results(one["trials"][: TINY.trials]) == _results(two["trials"])
