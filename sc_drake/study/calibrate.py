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
reliance, plus the share of novices who move two levers at once. Each range keeps the hand
population's half-width around the fitted centre. Bounds (each with its source):

- crossover frequency 1.0–3.0 rad/s: below the novice 1.5–2 rad/s of the crossover-model
  literature, up to the expert's 3 rad/s;
- reaction time 0.30–0.60 s: around the novice choice reaction time 0.35–0.5 s;
- penetration 0.010–0.045 m: from a scrape to a cut of 0.045 m × 0.08 m × 0.15 m ≈ 0.54 L, the
  1/12-scale bucket's capacity (0.46–0.58 L);
- patience 1.0–4.0 s: 2–10 novice reaction times;
- reliance 0.05–0.95: the whole range short of no reliance or giving the goal away;
- two-lever share 0.0–0.6: "one lever, sometimes two".

**Seeds**: calibration novices come from their own master seed; their seeds are checked to
be disjoint from the evaluation study's and both sets are recorded.

**Storage**: the Optuna study lives in ``DIR/calibration.db`` (SQLite), so an interrupted
calibration continues with ``resume=True``. Each trial's novices run as Dask tasks; the skilled
demonstrations (which do not depend on the novice parameters) are identified once.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sc_drake.conventions import LB_PER_KG
from sc_drake.operators.params import NOVICE_POPULATION, NovicePopulation
from sc_drake.study.stats import PAPER, mean_ci95

#: The calibrated quantities: (stage, cycles, metric) keys of the paper's table.
TARGETS: tuple[tuple[str, str, str], ...] = (
    ("manual", "1-3", "cycle_time_s"),
    ("manual", "1-3", "dirt_lb"),
    ("bsc", "1-3", "cycle_time_s"),
    ("bsc", "1-3", "dirt_lb"),
    ("bsc", "4-6", "dirt_lb"),
    ("bsc", "7-9", "dirt_lb"),
)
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
    Parameter("reliance", 0.05, 0.95, "-"),
    Parameter("two_lever_probability", 0.0, 0.6, "-"),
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


def population_to_json(pop: NovicePopulation) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(pop).items()}


def population_from_json(d: dict) -> NovicePopulation:
    """A :class:`NovicePopulation` from :func:`population_to_json`'s dict.

    Raises:
        ValueError: for unknown fields or bad values.
    """
    names = {f.name for f in dataclasses.fields(NovicePopulation)}
    bad = [k for k in d if k not in names]
    if bad:
        raise ValueError(f"unknown population field(s) {bad}")
    kw = {k: tuple(float(x) for x in v) if isinstance(v, list) else v for k, v in d.items()}
    return NovicePopulation(**kw)


def load_population(path: Path) -> NovicePopulation:
    """Read a population file (``{"population": {...}}`` or the bare dict).

    Raises:
        ValueError: if the file is missing or is not a population.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no such population file {str(path)!r}")
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not JSON ({err.msg}, line {err.lineno})") from None
    if not isinstance(d, dict):
        raise ValueError(f"{path}: expected a JSON object")
    return population_from_json(d.get("population", d))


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
        evaluation_seed, evaluation_novices: the evaluation study's master seed and size,
            whose novices must not be among the calibration's.
        preset: the shared-control preset of the BSC arm.
    """

    trials: int = 30
    novices: int = 10
    cycles: int = 9
    manual_cycles: int = 3
    demo_cycles: int = 3
    seed: int = 31337
    sampler_seed: int = 0
    evaluation_seed: int = 2024
    evaluation_novices: int = 20
    preset: str = "paper"

    def __post_init__(self) -> None:
        for name in ("trials", "novices", "cycles", "manual_cycles", "demo_cycles"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")

    def seeds(self) -> list[tuple[int, int, int]]:
        return calibration_seeds(self.novices, self.seed)


def _demo_job(index: int, config: CalibrationConfig) -> str:
    """Identify the subgoals of calibration novice ``index``'s skilled demonstration (JSON)."""
    from sc_drake.operators.params import SKILLED
    from sc_drake.runs import run_trial
    from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial

    _, _, demo_seed = config.seeds()[index]
    demo = run_trial("manual", SKILLED, demo_seed, config.demo_cycles)
    return identify_from_trial(demo, TASK_IDENTIFICATION).to_json()


def _novice_job(index: int, pop_json: dict, model_json: str, config: CalibrationConfig) -> dict:
    """Manual and BSC arms of one calibration novice (the BSC/SA arm is never run here)."""
    from sc_drake.control.presets import preset
    from sc_drake.identification.model import SubgoalModel
    from sc_drake.runs import run_trial

    pop_seed, behaviour_seed, _ = config.seeds()[index]
    skill = population_from_json(pop_json).sample(pop_seed)
    model = SubgoalModel.from_json(model_json)
    out = {}
    manual = run_trial("manual", skill, behaviour_seed, config.manual_cycles)
    out["manual"] = ([c.cycle_time for c in manual.cycles], [c.dirt_kg for c in manual.cycles])
    bsc = run_trial(
        "bsc", skill, behaviour_seed + 1, config.cycles, model, shared=preset(config.preset)
    )
    out["bsc"] = ([c.cycle_time for c in bsc.cycles], [c.dirt_kg for c in bsc.cycles])
    out["sim_time"] = manual.sim_time + bsc.sim_time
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
) -> CalibrationResult:
    """Run (or continue) the calibration and write its outputs into ``out_dir``.

    Raises:
        ValueError: with ``resume`` and no calibration in ``out_dir``, or a stored
            calibration whose configuration differs from ``config``, or seeds that overlap
            the evaluation study's.
    """
    import optuna
    from dask.distributed import Client, LocalCluster

    from sc_drake.study.protocol import StudyConfig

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
    eval_seeds = StudyConfig(
        n_operators=config.evaluation_novices, seed=config.evaluation_seed
    ).seeds()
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
        sampler=optuna.samplers.TPESampler(seed=config.sampler_seed),
        load_if_exists=True,
    )
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=40,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="10s")
    wall = time.perf_counter()
    try:
        models = client.gather(
            [
                client.submit(_demo_job, i, config, key=f"demo-{i}", pure=False)
                for i in range(config.novices)
            ]
        )
        done = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE])
        for _ in range(max(config.trials - done, 0)):
            trial = study.ask()
            values = {p.name: trial.suggest_float(p.name, p.low, p.high) for p in PARAMETERS}
            pop = population_to_json(population_from(values))
            futures = [
                client.submit(_novice_job, i, pop, models[i], config, pure=False)
                for i in range(config.novices)
            ]
            per_op = client.gather(futures)
            value, fitted = loss(per_op)
            trial.set_user_attr("fitted", fitted)
            study.tell(trial, value)
            if progress:
                print(
                    f"trial {trial.number + 1}/{config.trials}: loss {value:.3f} "
                    f"(best {study.best_value:.3f}); "
                    + ", ".join(f"{k} {v:.3g}" for k, v in values.items()),
                    flush=True,
                )
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - wall
    return write_outputs(study, config, out_dir, wall, cal_seeds, eval_seeds)


def write_outputs(study, config, out_dir: Path, wall: float, cal_seeds, eval_seeds):
    """``calibration.json``, ``population.json`` and the two figures."""
    import optuna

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
        "trials": [{"number": t.number, "loss": t.value, "params": t.params} for t in complete],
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


def _plot_convergence(trials, path: Path) -> Path:
    import matplotlib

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
    import matplotlib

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
