"""Calibrate the novice population to the paper's manual and BSC arms (Optuna on Dask).

Calibrate-then-predict: the population's free parameters are fitted to the arms that do not
involve subgoal adjustment — the manual stage (MSt) and BSC (BSC-St) — and the BSC/SA arm is
then run as an out-of-sample prediction (``sc-drake study``). The BSC/SA arm never enters the
loss: :func:`loss_inputs` lists every quantity the loss reads, and a test checks it.

**Targets** (the paper's §VI-B, mean and 95 % CI half-width): manual cycle time 45.53 ± 10.61
s and sand 3.78 ± 0.55 lb per 3 cycles; BSC cycle time 31.10 ± 3.06 s (cycles 1–3) and sand
4.25 ± 0.36, 2.28 ± 0.42 and 2.53 ± 0.48 lb for cycles 1–3, 4–6 and 7–9.

**Loss**: the mean over the targets of ``((simulated mean − paper mean) / paper half-width)²``:
each target is measured in units of the paper's own 95 % half-width, so a loss below 1 means
the simulated means lie, on average, within the paper's intervals. A target the trial could
not score (every operator lost the group) counts 25 (5 half-widths).

**Free parameters** (:data:`PARAMETERS`): the centres of the population's uniform ranges of
crossover frequency (speed and skill), reaction time, cut depth (penetration), patience and
reliance, the share of novices who move two levers at once, and the five tempo values. Each
range keeps the hand population's half-width around the fitted centre. Bounds (each with its
source):

- crossover frequency 1.0–3.0 rad/s: below the novice 1.5–2 rad/s of the crossover-model
  literature, up to the expert's 3 rad/s;
- reaction time 0.30–0.60 s: around the novice choice reaction time 0.35–0.5 s;
- penetration 0.010–0.045 m: from a scrape to a cut of 0.045 m × 0.08 m × 0.15 m ≈ 0.54 L, the
  1/12-scale bucket's capacity (0.46–0.58 L);
- patience 1.0–4.0 s: 2–10 novice reaction times;
- reliance 0.15–0.85: every centre whose ±0.15 population spread stays inside [0, 1];
- two-lever share 0.0–0.6: "one lever, sometimes two";
- the novices' tempo (:data:`~sc_drake.operators.params.TEMPO_BOUNDS`, sources in
  :mod:`sc_drake.operators.params`): intermittent revision interval 0.26–0.31 s, pause at a
  lever reversal 0.25–0.55 s, pause share 0.05–0.40, one-function share 0.2–1.0, lever limit
  0.6–1.0. Their hand-set ranges are single values (off), so each is fitted as one value for
  every novice: no source gives their spread between people.

**Seeds**: calibration novices come from their own master seed; their seeds are checked to
be disjoint from the evaluation study's (drawn as the study draws them,
:func:`~sc_drake.study.protocol.operator_seeds`) and both sets are recorded. Each arm runs as in
the study: the study's scenario of the arm (:func:`~sc_drake.study.protocol.arm_scenario`), the
arm's seed (:func:`~sc_drake.study.protocol.arm_seed`) and the study's skilled demonstration
(:func:`~sc_drake.study.protocol.demonstrate`).

**Storage**: the Optuna study lives in ``DIR/calibration.db`` (SQLite), so an interrupted
calibration continues with ``resume=True``. The skilled demonstrations (which do not depend on
the novice parameters) are identified once. Each trial's novices run as Dask tasks, one per
novice and arm, the longer BSC arms queued first; the sampler's first :data:`STARTUP_TRIALS`
trials are random draws that do not depend on earlier results, so they are asked together and
share the workers (each is stored as soon as its novices are done). Neither changes a result,
only how long the workers wait for the last task of a trial. ``calibration.json`` records each
trial's simulated seconds beside the wall time: the calibration's cost is the closed loop's cost
per simulated second times that.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE, SUBGOAL_RULES
from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.checks import require_choice, require_count
from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.operators.params import NOVICE_POPULATION, TEMPO_BOUNDS, NovicePopulation
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario, SharedControlConfig, StudySettings
from sc_drake.study.cluster import dask_client
from sc_drake.study.population import population_from_json, population_to_json
from sc_drake.study.protocol import (
    ARMS,
    TASK_IDENTIFICATION,
    arm_scenario,
    arm_seed,
    demonstrate,
    operator_seeds,
    with_subgoal_rule,
)
from sc_drake.study.stats import CALIBRATED_TARGETS, PAPER, mean_ci95

#: The calibrated quantities: (stage, cycles, metric) keys of the paper's table.
TARGETS: tuple[tuple[str, str, str], ...] = CALIBRATED_TARGETS
#: Loss of a target that no operator could score (5 half-widths, squared).
MISSING_PENALTY = 25.0


@dataclass(frozen=True)
class Parameter:
    """A free parameter: the centre of a population range (or a probability).

    Attributes:
        name: the :class:`NovicePopulation` field.
        low, high: bounds of the centre.
        unit: unit of the value.
    """

    name: str
    low: float
    high: float
    unit: str


PARAMETERS: tuple[Parameter, ...] = (
    Parameter("crossover_frequency", 1.0, 3.0, "rad/s"),
    Parameter("reaction_time", 0.30, 0.60, "s"),
    Parameter("penetration", 0.010, 0.045, "m"),
    Parameter("patience", 1.0, 4.0, "s"),
    Parameter("reliance", 0.15, 0.85, "-"),
    Parameter("two_lever_probability", 0.0, 0.6, "-"),
    *(
        Parameter(name, low, high, "s" if name.endswith(("period", "pause")) else "-")
        for name, (low, high) in TEMPO_BOUNDS.items()
    ),
)


def population_from(values: dict[str, float], base: NovicePopulation = NOVICE_POPULATION):
    """The population with each range re-centred on ``values`` (same half-widths).

    Raises:
        ValueError: for a name that is not a free parameter, or a value outside its bounds.
    """
    known = {p.name: p for p in PARAMETERS}
    changes = {}
    for name, v in values.items():
        if name not in known:
            raise ValueError(f"unknown calibration parameter {name!r}")
        p = known[name]
        if not (math.isfinite(v) and p.low <= v <= p.high):
            raise ValueError(f"{name} = {v} is outside its bounds [{p.low}, {p.high}]")
        current = getattr(base, name)
        if isinstance(current, tuple):
            half = 0.5 * (current[1] - current[0])
            changes[name] = (float(v) - half, float(v) + half)
        else:
            changes[name] = float(v)
    return dataclasses.replace(base, **changes)


def group_stats(per_op: list[dict], stage: str, group: str, metric: str):
    """(mean, low, high, n) of one target over operators, from ``{stage: (times, dirt)}``."""
    a, b = (int(x) for x in group.split("-"))
    vals = []
    for op in per_op:
        times, dirt = op[stage]
        if len(times) < b:
            continue
        vals.append(
            float(np.mean(times[a - 1 : b]))
            if metric == "cycle_time_s"
            else float(np.sum(dirt[a - 1 : b])) * LB_PER_KG
        )
    if not vals:
        return math.nan, math.nan, math.nan, 0
    m, lo, hi = mean_ci95(np.array(vals))
    return m, lo, hi, len(vals)


def loss_inputs() -> tuple[tuple[str, str, str], ...]:
    """Every (stage, cycles, metric) the loss reads; no BSC/SA quantity is among them."""
    return TARGETS


def loss(per_op: list[dict]) -> tuple[float, dict]:
    """The calibration loss and the simulated value of each target (see the module docstring).

    Args:
        per_op: per operator ``{"manual": (cycle_times, dirt_kg), "bsc": (...)}``; other
            stages, if present, are not read.
    """
    terms, fitted = [], {}
    for key in loss_inputs():
        m, lo, hi, n = group_stats(per_op, *key)
        pm, ph = PAPER[key]
        term = MISSING_PENALTY if n == 0 else ((m - pm) / ph) ** 2
        terms.append(term)
        fitted["/".join(key)] = {
            "mean": m,
            "ci95_low": lo,
            "ci95_high": hi,
            "n": n,
            "paper": pm,
            "paper_half_width": ph,
            "z": (m - pm) / ph if n else math.nan,
        }
    return float(np.mean(terms)), fitted


def calibration_seeds(n: int, seed: int) -> list[tuple[int, int, int]]:
    """(population seed, behaviour seed, demo seed) per calibration novice."""
    rng = np.random.default_rng([seed, 0xCA1])
    draws = rng.integers(0, 2**31 - 1, size=(n, 3))
    return [tuple(int(v) for v in row) for row in draws]


#: The optimizers :class:`CalibrationConfig` offers (see its ``optimizer``).
OPTIMIZERS = ("tpe", "tpe_median", "cmaes")


@dataclass(frozen=True)
class CalibrationConfig:
    """Everything a calibration depends on (stored beside its results).

    Attributes:
        trials: Optuna trials to run in all (a resumed run continues up to this number).
        novices: calibration novices per trial (the same novices in every trial).
        cycles: assisted cycles (9: the paper's BSC stage; fewer for a quick check).
        manual_cycles: manual cycles (3).
        demo_cycles: cycles of each skilled demonstration (3).
        seed: the calibration novices' master seed.
        sampler_seed: the Optuna TPE sampler's seed.
        evaluation_seed, evaluation_novices: the evaluation study's master seed (by default
            the study's, :class:`~sc_drake.sim.scenario.StudySettings`) and size, whose
            novices must not be among the calibration's.
        preset: the shared-control preset of the BSC arm.
        optimizer: how trials are chosen and stopped, one of :data:`OPTIMIZERS`: ``tpe``
            (Optuna's TPE sampler, every trial runs all its novices), ``tpe_median`` (TPE with
            Optuna's median pruner: a trial whose partial loss after a batch of novices is
            worse than the median of earlier trials at that batch is stopped) or ``cmaes``
            (Optuna's CMA-ES sampler, with the same random start as TPE).
        subgoal_rule: how the demonstrations' subgoals are formed (``recurrent`` or
            ``paper``, :class:`~sc_drake.sim.scenario.StudySettings`).
        novice_batch: novices per batch: after each batch (in novice order, the same novices
            in every trial), the trial's partial loss on the novices so far is reported.
    """

    trials: int = 30
    novices: int = 10
    cycles: int = 9
    manual_cycles: int = 3
    demo_cycles: int = 3
    seed: int = 31337
    sampler_seed: int = 0
    evaluation_seed: int = StudySettings.seed
    evaluation_novices: int = 20
    preset: str = "paper"
    optimizer: str = "tpe"
    novice_batch: int = 5
    subgoal_rule: str = DEFAULT_SUBGOAL_RULE

    def __post_init__(self) -> None:
        require_count(self, "trials", "novices", "cycles", "manual_cycles", "demo_cycles")
        require_count(self, "evaluation_novices", "novice_batch")
        if self.optimizer not in OPTIMIZERS:
            raise ValueError(
                f"CalibrationConfig.optimizer must be one of {', '.join(OPTIMIZERS)}, "
                f"got {self.optimizer!r}"
            )
        require_choice(self, "subgoal_rule", SUBGOAL_RULES)

    @classmethod
    def of_cycles(cls, cycles: int, **fields) -> CalibrationConfig:
        """A configuration with ``cycles`` assisted cycles and, as ``sc-drake calibrate``
        sets them, ``min(3, cycles)`` manual and demonstration cycles."""
        return cls(
            cycles=cycles, manual_cycles=min(3, cycles), demo_cycles=min(3, cycles), **fields
        )

    def batches(self) -> list[range]:
        """The novice batches, in order (the last may be shorter)."""
        n, b = self.novices, self.novice_batch
        return [range(i, min(i + b, n)) for i in range(0, n, b)]

    def seeds(self) -> list[tuple[int, int, int]]:
        return calibration_seeds(self.novices, self.seed)

    def evaluation_seeds(self) -> list[tuple[int, int, int]]:
        """The evaluation study's operator seeds (drawn as the study draws them)."""
        return operator_seeds(self.evaluation_seed, self.evaluation_novices)

    def scenario(self) -> Scenario:
        """The scenario the calibration's trials run (each arm's as the study sets it, see
        :func:`~sc_drake.study.protocol.arm_scenario`): the default one with the preset."""
        return Scenario(shared_control=SharedControlConfig(preset=self.preset))

    def cycles_of(self, arm: str) -> int:
        """Cycles an arm runs (manual: ``manual_cycles``; assisted: ``cycles``)."""
        return self.manual_cycles if ARMS[arm][0] == "manual" else self.cycles


def _demo_job(index: int, config: CalibrationConfig) -> str:
    """Identify the subgoals of calibration novice ``index``'s skilled demonstration (JSON)."""
    _, _, demo_seed = config.seeds()[index]
    ident = with_subgoal_rule(TASK_IDENTIFICATION, config.subgoal_rule)
    _, model = demonstrate(config.scenario(), demo_seed, config.demo_cycles, ident)
    return model.to_json()


#: The arms a calibration trial runs per novice, in the order their tasks are queued (the
#: longer BSC arm first). The BSC/SA arm is never run here.
CALIBRATION_ARMS: tuple[str, ...] = ("bsc", "manual")
#: Trials the TPE sampler draws at random before it models the results (Optuna's default,
#: given explicitly because :func:`calibrate` runs these trials together).
STARTUP_TRIALS = 10


def _arm_job(index: int, arm: str, pop_json: dict, model_json: str, config: CalibrationConfig):
    """One arm (``"manual"`` or ``"bsc"``) of calibration novice ``index``, with the study's
    scenario and seed of the arm.

    Returns:
        ``(cycle_times_s, dirt_kg, sim_time_s)`` of the arm's trial.
    """
    pop_seed, behaviour_seed, _ = config.seeds()[index]
    skill = population_from_json(pop_json).sample(pop_seed)
    model = None if ARMS[arm][0] == "manual" else SubgoalModel.from_json(model_json)
    result = run_trial(
        arm_scenario(arm, config.scenario()),
        TrialSpec(skill, arm_seed(arm, behaviour_seed), config.cycles_of(arm)),
        model,
    )
    return (
        [c.cycle_time for c in result.cycles],
        [c.dirt_kg for c in result.cycles],
        result.sim_time,
    )


def _per_operator(arm_results: dict[str, tuple]) -> dict:
    """One novice's arms as the loss reads them (see :func:`loss`)."""
    out = {arm: (times, dirt) for arm, (times, dirt, _) in arm_results.items()}
    out["sim_time"] = sum(r[2] for r in arm_results.values())
    return out


@dataclass
class CalibrationResult:
    """A finished calibration (see :func:`calibrate`)."""

    best_params: dict[str, float]
    best_loss: float
    fitted: dict
    n_trials: int
    wall_time: float
    files: dict[str, Path]


def calibrate(
    config: CalibrationConfig,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    budget_s: float | None = None,
) -> CalibrationResult:
    """Run (or continue) the calibration and write its outputs into ``out_dir``.

    ``budget_s``: a wall-time budget, s: no new trial is asked once it is spent (the trials
    running then finish), so optimizers can be compared at the same cost.

    Raises:
        ValueError: with ``resume`` and no calibration in ``out_dir``, or a stored
            calibration whose configuration differs from ``config``, or seeds that overlap
            the evaluation study's.
    """
    import optuna  # optuna and dask: imported where a calibration runs, both slow to import

    out_dir = Path(out_dir)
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
    else:
        out_dir.mkdir(parents=True, exist_ok=True)
        if db.exists():
            db.unlink()
    cfg_path.write_text(json.dumps(dataclasses.asdict(config), indent=1))
    cal_seeds = config.seeds()
    eval_seeds = config.evaluation_seeds()
    cal_set = {s for row in cal_seeds for s in row}
    eval_set = {s for row in eval_seeds for s in row}
    if cal_set & eval_set:
        raise ValueError(f"calibration seeds overlap the evaluation seeds: {cal_set & eval_set}")

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{db.resolve()}"
    study = optuna.create_study(
        study_name="novice_population",
        storage=storage,
        direction="minimize",
        sampler=make_sampler(config),
        pruner=make_pruner(config),
        load_if_exists=True,
    )
    wall = time.perf_counter()
    with dask_client(workers, scheduler) as client:
        # gathered first: tasks without dependencies wait in the scheduler's queue and are
        # handed out in priority order, where dependents would be sent to a worker at once
        models = client.gather(
            [
                client.submit(_demo_job, i, config, key=f"demo-{i}", pure=False)
                for i in range(config.novices)
            ]
        )
        deadline = None if budget_s is None else wall + budget_s
        _run_trials(client, study, config, models, progress, deadline)
    wall = time.perf_counter() - wall
    return write_outputs(study, config, out_dir, wall, cal_seeds, eval_seeds)


def make_sampler(config: CalibrationConfig):
    """The Optuna sampler of ``config.optimizer`` (seeded; the first :data:`STARTUP_TRIALS`
    trials are random draws for every optimizer)."""
    import optuna  # (see calibrate)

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
    import optuna  # (see calibrate)

    if config.optimizer == "tpe_median":
        return optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS, n_warmup_steps=0)
    return optuna.pruners.NopPruner()


def _finished(study) -> int:
    """Trials that count as finished: complete or pruned (a pruned trial used its share)."""
    import optuna  # (see calibrate)

    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return len([t for t in study.trials if t.state in done])


@dataclass
class _PendingTrial:
    """A trial whose novices are running: its futures by (novice, arm), and progress."""

    trial: object
    values: dict
    futures: dict
    left: dict  # novice -> tasks not finished
    reported: int = 0  # batches reported
    stopped: bool = False


def _submit_trial(client, study, config, models, order: int) -> _PendingTrial:
    """Ask a trial and queue its tasks: batch by batch, the BSC arm first within a batch."""
    trial = study.ask()
    values = {p.name: trial.suggest_float(p.name, p.low, p.high) for p in PARAMETERS}
    pop = population_to_json(population_from(values))
    futures = {}
    rank = 0
    for batch in config.batches():
        for arm in CALIBRATION_ARMS:
            for i in batch:
                rank += 1
                futures[(i, arm)] = client.submit(
                    _arm_job, i, arm, pop, models[i], config, pure=False,
                    priority=-(order * 10_000 + rank),
                )  # fmt: skip
    left = {i: len(CALIBRATION_ARMS) for i in range(config.novices)}
    return _PendingTrial(trial, values, futures, left)


def _per_ops(config, pending: _PendingTrial, novices) -> list[dict]:
    return [
        _per_operator({arm: pending.futures[(i, arm)].result() for arm in CALIBRATION_ARMS})
        for i in novices
    ]


def _advance(study, config, pending: _PendingTrial, progress: bool) -> bool:
    """Report every batch now complete; tell the trial when it ends. True when it ended."""
    import optuna  # (see calibrate)

    batches, trial = config.batches(), pending.trial
    while pending.reported < len(batches) and not any(
        pending.left[i] for i in batches[pending.reported]
    ):
        pending.reported += 1
        if pending.reported == len(batches):
            break
        novices = range(batches[pending.reported - 1].stop)
        per_op = _per_ops(config, pending, novices)
        partial, _ = loss(per_op)
        trial.report(partial, step=len(novices))
        if trial.should_prune():
            for future in pending.futures.values():
                if not future.done():
                    future.cancel()
            trial.set_user_attr("novices_run", len(novices))
            trial.set_user_attr("sim_time_s", float(sum(o["sim_time"] for o in per_op)))
            study.tell(trial, state=optuna.trial.TrialState.PRUNED)
            if progress:
                print(f"trial {trial.number + 1}: pruned after {len(novices)} novices "
                      f"(partial loss {partial:.3f})", flush=True)  # fmt: skip
            return True
    if pending.reported < len(batches):
        return False
    per_op = _per_ops(config, pending, range(config.novices))
    value, fitted = loss(per_op)
    sim_time = float(sum(op["sim_time"] for op in per_op))
    trial.set_user_attr("fitted", fitted)
    trial.set_user_attr("sim_time_s", sim_time)
    trial.set_user_attr("novices_run", config.novices)
    study.tell(trial, value)
    if progress:
        print(
            f"trial {trial.number + 1}/{config.trials}: loss {value:.3f} "
            f"(best {study.best_value:.3f}), {sim_time:.0f} s simulated; "
            + ", ".join(f"{k} {v:.3g}" for k, v in pending.values.items()),
            flush=True,
        )
    return True


def _run_trials(
    client, study, config: CalibrationConfig, models: list, progress: bool, deadline=None
) -> None:
    """Ask, run and tell the trials still missing from ``study`` (until ``deadline``, a
    ``time.perf_counter()`` value, when given: no trial is asked after it).

    While the sampler is still drawing at random (the first :data:`STARTUP_TRIALS`), the
    values it draws do not depend on earlier results, so those trials are asked together and
    their tasks share the workers; each is told as soon as its novices are done, so an
    interruption keeps every finished trial. After that, trials run one after the other.
    Within a trial, the novices run batch by batch (``config.novice_batch``), the longer BSC
    tasks first; after each batch the partial loss is reported, and a pruner may stop the
    trial there (its remaining tasks are cancelled). None of this changes a result: every
    task's inputs are the same as in a one-by-one run.
    """
    import optuna  # (see calibrate)
    from dask.distributed import as_completed

    stale = [t for t in study.trials if t.state == optuna.trial.TrialState.RUNNING]
    for t in stale:  # left by an interrupted run: never told, re-drawn below
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
    while True:
        done = _finished(study)
        missing = config.trials - done
        if missing <= 0 or (deadline is not None and time.perf_counter() >= deadline):
            return
        batch = min(missing, max(STARTUP_TRIALS - done, 1))
        pending = {}
        for b in range(batch):
            p = _submit_trial(client, study, config, models, b)
            pending[p.trial.number] = p
        owner = {f.key: (n, i) for n, p in pending.items() for (i, _), f in p.futures.items()}
        futures = [f for p in pending.values() for f in p.futures.values()]
        for future in as_completed(futures):
            number, novice = owner[future.key]
            p = pending[number]
            if p.stopped or future.cancelled():
                continue
            p.left[novice] -= 1
            if not p.left[novice]:
                p.stopped = _advance(study, config, p, progress)


def write_outputs(study, config, out_dir: Path, wall: float, cal_seeds, eval_seeds):
    """``calibration.json``, ``population.json`` and the two figures."""
    import optuna  # (see calibrate)

    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = study.best_trial
    best_params = {p.name: float(best.params[p.name]) for p in PARAMETERS}
    pop = population_from(best_params)
    previous = {}
    prev_path = out_dir / "calibration.json"
    if prev_path.is_file():
        previous = json.loads(prev_path.read_text())
    wall_total = wall + float(previous.get("wall_time_s_total", 0.0))
    summary = {
        "parameters": [dataclasses.asdict(p) for p in PARAMETERS],
        "best_params": best_params,
        "targets": {
            "/".join(k): {"paper": PAPER[k][0], "half_width": PAPER[k][1]} for k in TARGETS
        },
        "loss": "mean over targets of ((simulated - paper) / paper 95% half-width)^2",
        "best_loss": float(best.value),
        "fitted": best.user_attrs["fitted"],
        "n_trials": len(complete),
        "config": dataclasses.asdict(config),
        "calibration_seeds": [list(s) for s in cal_seeds],
        "evaluation_seeds": [list(s) for s in eval_seeds],
        "wall_time_s": wall,
        "wall_time_s_total": wall_total,
        "population": population_to_json(pop),
        "trials": _trial_records(study),
        "n_pruned": len([t for t in study.trials if t.state == optuna.trial.TrialState.PRUNED]),
        "sim_time_s": float(
            sum(t.user_attrs.get("sim_time_s", 0.0) for t in study.trials if t.user_attrs)
        ),
    }
    files = {"calibration": out_dir / "calibration.json"}
    files["calibration"].write_text(json.dumps(summary, indent=1, default=float))
    files["population"] = out_dir / "population.json"
    files["population"].write_text(
        json.dumps({"population": population_to_json(pop), "source": "calibrate"}, indent=1)
    )
    files["convergence"] = _plot_convergence(complete, out_dir / "calibration_convergence.png")
    files["fit"] = _plot_fit(summary["fitted"], out_dir / "calibration_fit.png")
    return CalibrationResult(
        best_params, float(best.value), summary["fitted"], len(complete), wall_total, files
    )


def _trial_records(study) -> list[dict]:
    """Every finished trial: state, loss (None when pruned), its last partial loss, the
    novices it ran, parameters, simulated s, and its start and end in wall s since the first
    trial began (across resumed runs the gaps between them count too)."""
    import optuna  # (see calibrate)

    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    trials = [t for t in study.trials if t.state in done]
    if not trials:
        return []
    t0 = min(t.datetime_start for t in trials)
    return [
        {
            "number": t.number,
            "state": t.state.name.lower(),
            "loss": t.value if t.state == optuna.trial.TrialState.COMPLETE else None,
            "partial_loss": t.intermediate_values.get(t.last_step) if t.last_step else None,
            "novices_run": t.user_attrs.get("novices_run"),
            "params": t.params,
            "sim_time_s": t.user_attrs.get("sim_time_s"),
            "wall_start_s": (t.datetime_start - t0).total_seconds(),
            "wall_end_s": (t.datetime_complete - t0).total_seconds(),
        }
        for t in trials
    ]


def _plot_convergence(trials, path: Path) -> Path:
    import matplotlib  # the Agg backend, set before pyplot loads and only when plotting

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sc_drake.viz.figures import save_figure

    vals = np.array([t.value for t in trials], dtype=float)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(np.arange(1, vals.size + 1), vals, "o", ms=4, label="trial")
    ax.plot(np.arange(1, vals.size + 1), np.minimum.accumulate(vals), "-", label="best so far")
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="within the paper's CIs on average")
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("loss [(half-widths)²]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def _plot_fit(fitted: dict, path: Path) -> Path:
    import matplotlib  # the Agg backend, set before pyplot loads and only when plotting

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sc_drake.viz.figures import save_figure

    keys = list(fitted)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1, 2]})
    for ax, metric in zip(axes, ("cycle_time_s", "dirt_lb"), strict=True):
        ks = [k for k in keys if k.endswith(metric)]
        for x, k in enumerate(ks):
            f = fitted[k]
            ax.bar(x - 0.2, f["paper"], 0.4, yerr=f["paper_half_width"], capsize=4, color="0.6")
            err = None
            if f["n"] >= 2 and math.isfinite(f["ci95_low"]):
                err = [[f["mean"] - f["ci95_low"]], [f["ci95_high"] - f["mean"]]]
            ax.bar(x + 0.2, f["mean"], 0.4, yerr=err, capsize=4, color="tab:blue")
        ax.set_xticks(range(len(ks)), [k.rsplit("/", 1)[0] for k in ks], fontsize=8)
        ax.set_ylabel("mean cycle time [s]" if metric == "cycle_time_s" else "sand / 3 cycles [lb]")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(
        handles=[
            plt.Rectangle((0, 0), 1, 1, color="0.6"),
            plt.Rectangle((0, 0), 1, 1, color="tab:blue"),
        ],
        labels=["paper (95 % CI)", "calibrated simulation (95 % CI)"],
        fontsize=8,
    )
    fig.suptitle("Calibrated quantities: simulation vs paper")
    fig.tight_layout()
    return save_figure(fig, path)
