"""Run a calibration: the Optuna study (sampler, pruner, storage) and the Dask jobs.

**Storage**: the Optuna study lives in ``DIR/calibration.db`` (SQLite), so an interrupted
calibration continues with ``resume=True``; the documents it runs with are kept beside it
(``DIR/scenario.yaml`` and ``DIR/calibration.yaml``, which names it; ``calibration_config.json``
lists the settings as JSON). The skilled demonstrations (which do not depend on
the novice parameters) are identified once. Each trial's novices run as Dask tasks, one per
novice and arm, the longer BSC arms queued first; the sampler's first
:data:`~sc_drake.study.calibration.scheduler.STARTUP_TRIALS` trials are random draws that do
not depend on earlier results, so they are asked together and share the workers (each is
stored as soon as its novices are done; :class:`~sc_drake.study.calibration.scheduler.
TrialScheduler`). Neither changes a result, only how long the workers wait for the last task
of a trial.

Optuna and Dask are imported here, inside the functions that run a calibration: both are slow
to import, and the configuration, loss and outputs need neither.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from sc_drake.identification.model import SubgoalModel
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario, load_scenario, save_scenario
from sc_drake.study.calibration.config import (
    CalibrationConfig,
    CalibrationDocument,
    save_calibration,
)
from sc_drake.study.calibration.report import CalibrationResult, write_outputs
from sc_drake.study.calibration.scheduler import STARTUP_TRIALS, TrialScheduler
from sc_drake.study.cluster import dask_client
from sc_drake.study.population import population_from_json
from sc_drake.study.protocol import (
    ARMS,
    TASK_IDENTIFICATION,
    arm_scenario,
    arm_seed,
    demonstrate,
    with_subgoal_rule,
)


def _demo_job(index: int, config: CalibrationConfig, scenario: Scenario) -> str:
    """Identify the subgoals of calibration novice ``index``'s skilled demonstration (JSON)
    under the trials' ``scenario``."""
    _, _, demo_seed = config.seeds()[index]
    ident = with_subgoal_rule(TASK_IDENTIFICATION, config.subgoal_rule)
    _, model = demonstrate(scenario, demo_seed, config.demo_cycles, ident)
    return model.to_json()


def _arm_job(
    index: int,
    arm: str,
    pop_json: dict,
    model_json: str,
    config: CalibrationConfig,
    scenario: Scenario,
) -> tuple[list[float], list[float], float]:
    """One arm (``"manual"`` or ``"bsc"``) of calibration novice ``index``, with the study's
    scenario of the arm (from the trials' ``scenario``) and seed of the arm.

    Returns:
        ``(cycle_times_s, dirt_kg, sim_time_s)`` of the arm's trial.
    """
    pop_seed, behaviour_seed, _ = config.seeds()[index]
    skill = population_from_json(pop_json).sample(pop_seed)
    model = None if ARMS[arm][0] == "manual" else SubgoalModel.from_json(model_json)
    result = run_trial(
        arm_scenario(arm, scenario),
        TrialSpec(skill, arm_seed(arm, behaviour_seed), config.cycles_of(arm)),
        model,
    )
    return (
        [c.cycle_time for c in result.cycles],
        [c.dirt_kg for c in result.cycles],
        result.sim_time,
    )


class DaskExecutor:
    """A ``dask.distributed.Client`` as the scheduler's executor: the client's ``submit`` and
    Dask's ``as_completed``."""

    def __init__(self, client: Any) -> None:
        self.client = client

    def submit(self, fn: Callable, *args: Any, **kwargs: Any) -> Any:
        return self.client.submit(fn, *args, **kwargs)

    def as_completed(self, futures: Sequence[Any]) -> Iterator[Any]:
        from dask.distributed import as_completed

        return as_completed(futures)


def make_sampler(config: CalibrationConfig):
    """The Optuna sampler of ``config.optimizer`` (seeded; the first :data:`STARTUP_TRIALS`
    trials are random draws for every optimizer)."""
    import optuna

    if config.optimizer == "cmaes":
        return optuna.samplers.CmaEsSampler(
            seed=config.sampler_seed,
            n_startup_trials=STARTUP_TRIALS,
            independent_sampler=optuna.samplers.RandomSampler(seed=config.sampler_seed),
        )
    return optuna.samplers.TPESampler(seed=config.sampler_seed, n_startup_trials=STARTUP_TRIALS)


def make_pruner(config: CalibrationConfig):
    """The Optuna pruner of ``config.optimizer``: the median pruner for ``tpe_median`` (after
    the random start, from the first batch on), otherwise none."""
    import optuna

    if config.optimizer == "tpe_median":
        return optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS, n_warmup_steps=0)
    return optuna.pruners.NopPruner()


def _open_study(config: CalibrationConfig, db: Path):
    """The Optuna study stored in ``db`` (created, or loaded when it exists)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{db.resolve()}"
    return optuna.create_study(
        study_name="novice_population",
        storage=storage,
        direction="minimize",
        sampler=make_sampler(config),
        pruner=make_pruner(config),
        load_if_exists=True,
    )


def _stored_scenario(out_dir: Path, stored: CalibrationConfig) -> Scenario:
    """The trials' scenario a stored calibration ran (a folder written before it was kept
    ran the default scenario under its preset)."""
    path = out_dir / "scenario.yaml"
    return load_scenario(path) if path.is_file() else stored.scenario()


def _prepare(config: CalibrationConfig, scenario: Scenario, out_dir: Path, resume: bool) -> Path:
    """Check a stored calibration (``resume``) or clear ``out_dir``'s storage; record
    ``config`` and the trials' ``scenario`` (``calibration_config.json``, ``scenario.yaml``
    and ``calibration.yaml``). Returns the storage's path.

    Raises:
        ValueError: see :func:`calibrate`.
    """
    db = out_dir / "calibration.db"
    cfg_path = out_dir / "calibration_config.json"
    if resume:
        if not db.is_file() or not cfg_path.is_file():
            raise ValueError(f"{out_dir} holds no calibration to resume")
        stored = CalibrationConfig(**json.loads(cfg_path.read_text()))
        if dataclasses.replace(stored, trials=config.trials) != config:
            raise ValueError(
                f"{out_dir} holds a calibration with other settings: {dataclasses.asdict(stored)}"
            )
        if scenario != _stored_scenario(out_dir, stored):
            raise ValueError(
                f"{out_dir} holds a calibration with another scenario ({out_dir / 'scenario.yaml'})"
            )
    else:
        out_dir.mkdir(parents=True, exist_ok=True)
        if db.exists():
            db.unlink()
    cfg_path.write_text(json.dumps(dataclasses.asdict(config), indent=1))
    save_scenario(scenario, out_dir / "scenario.yaml")
    document = CalibrationDocument(scenario="scenario.yaml", calibration=config)
    save_calibration(document, out_dir / "calibration.yaml")
    return db


def calibrate(
    config: CalibrationConfig | CalibrationDocument,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    budget_s: float | None = None,
) -> CalibrationResult:
    """Run (or continue) the calibration and write its outputs into ``out_dir``.

    ``config``: the calibration's settings (its trials run the default scenario), or a
    calibration document (the settings and the scenario the trials run; a scenario it names by
    a relative file name is read from the working folder); the trials run the scenario under
    the settings' preset (:meth:`~sc_drake.study.calibration.config.CalibrationConfig.
    scenario`). ``workers`` and ``scheduler``: the Dask cluster
    (:func:`~sc_drake.study.cluster.dask_client`). ``budget_s``: a wall-time budget, s: no new
    trial is asked once it is spent (the trials running then finish), so optimizers can be
    compared at the same cost.

    Raises:
        ValueError: with ``resume`` and no calibration in ``out_dir``, or a stored
            calibration whose configuration or scenario differs from the one given, or seeds
            that overlap the evaluation study's.
    """
    out_dir = Path(out_dir)
    if isinstance(config, CalibrationDocument):
        config, scenario = config.calibration, config.scenario_file().scenario
    else:
        scenario = None
    scenario = config.scenario(scenario)
    db = _prepare(config, scenario, out_dir, resume)
    cal_seeds = config.seeds()
    eval_seeds = config.evaluation_seeds()
    cal_set = {s for row in cal_seeds for s in row}
    eval_set = {s for row in eval_seeds for s in row}
    if cal_set & eval_set:
        raise ValueError(f"calibration seeds overlap the evaluation seeds: {cal_set & eval_set}")

    study = _open_study(config, db)
    wall = time.perf_counter()
    with dask_client(workers, scheduler) as client:
        # gathered first: tasks without dependencies wait in the scheduler's queue and are
        # handed out in priority order, where dependents would be sent to a worker at once
        models = client.gather(
            [
                client.submit(_demo_job, i, config, scenario, key=f"demo-{i}", pure=False)
                for i in range(config.novices)
            ]
        )
        deadline = None if budget_s is None else wall + budget_s
        job = functools.partial(_arm_job, scenario=scenario)
        trials = TrialScheduler(study, DaskExecutor(client), config, models, job, progress)
        trials.run(deadline)
    wall = time.perf_counter() - wall
    return write_outputs(study, config, out_dir, wall, cal_seeds, eval_seeds)
