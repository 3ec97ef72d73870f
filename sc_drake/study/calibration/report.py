"""A calibration's outputs: ``calibration.json``, ``population.json`` and the two figures.

``calibration.json`` records each trial's simulated seconds beside the wall time: the
calibration's cost is the closed loop's cost per simulated second times that. Trials are told
apart by the name of their Optuna state (``COMPLETE``, ``PRUNED``), so this module does not
import Optuna.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sc_drake.study.calibration.space import PARAMETERS, TARGETS, population_from
from sc_drake.study.population import population_to_json
from sc_drake.study.stats import PAPER

if TYPE_CHECKING:
    from sc_drake.study.calibration.config import CalibrationConfig

#: The Optuna states of a finished trial (a pruned trial used its share of the budget).
FINISHED_STATES = ("COMPLETE", "PRUNED")


@dataclass
class CalibrationResult:
    """A finished calibration (see :func:`~sc_drake.study.calibration.run.calibrate`).

    Attributes:
        best_params: parameter name -> the best trial's value (its unit in ``PARAMETERS``).
        best_loss: the best trial's loss, squared half-widths.
        fitted: per target, the best trial's simulated value (see ``space.loss``).
        n_trials: complete trials (pruned ones not counted).
        wall_time: wall s, over every run of a resumed calibration.
        files: output name -> path.
        sim_time: simulated s of every finished trial (complete and pruned), summed.
        n_finished: finished trials (complete and pruned).
    """

    best_params: dict[str, float]
    best_loss: float
    fitted: dict
    n_trials: int
    wall_time: float
    files: dict[str, Path]
    sim_time: float = 0.0
    n_finished: int = 0

    def cost_line(self) -> str:
        """The calibration's cost: simulated s per finished trial, and finished trials per
        hour of the whole wall time (the skilled demonstrations' identification included)."""
        if self.n_finished == 0 or self.wall_time <= 0:
            return "cost: no finished trial"
        per_trial = self.sim_time / self.n_finished
        per_hour = 3600.0 * self.n_finished / self.wall_time
        return (
            f"cost: {per_trial:.0f} simulated s per trial, {per_hour:.1f} trials per hour "
            f"({self.n_finished} trials, {self.sim_time:.0f} simulated s in "
            f"{self.wall_time:.0f} s wall)"
        )


def _in_state(study: Any, *names: str) -> list:
    """The study's trials whose state is one of ``names`` (``optuna.trial.TrialState``)."""
    return [t for t in study.trials if t.state.name in names]


def write_outputs(
    study: Any,
    config: CalibrationConfig,
    out_dir: Path,
    wall: float,
    cal_seeds: Sequence[tuple[int, int, int]],
    eval_seeds: Sequence[tuple[int, int, int]],
) -> CalibrationResult:
    """``calibration.json``, ``population.json`` and the two figures.

    Args:
        study: the calibration's Optuna study.
        config: its configuration (recorded).
        out_dir: the output folder; a ``calibration.json`` already there adds its total wall.
        wall: wall s of this run.
        cal_seeds, eval_seeds: the calibration's and the evaluation study's operator seeds.
    """
    complete = _in_state(study, "COMPLETE")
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
        "trials": trial_records(study),
        "n_pruned": len(_in_state(study, "PRUNED")),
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
    finished = _in_state(study, *FINISHED_STATES)
    sim_finished = float(sum(t.user_attrs.get("sim_time_s", 0.0) for t in finished))
    return CalibrationResult(
        best_params,
        float(best.value),
        summary["fitted"],
        len(complete),
        wall_total,
        files,
        sim_finished,
        len(finished),
    )


def trial_records(study: Any) -> list[dict]:
    """Every finished trial: state, loss (None when pruned), its last partial loss, the
    novices it ran, parameters, simulated s, and its start and end in wall s since the first
    trial began (across resumed runs the gaps between them count too)."""
    trials = _in_state(study, *FINISHED_STATES)
    if not trials:
        return []
    t0 = min(t.datetime_start for t in trials)
    return [
        {
            "number": t.number,
            "state": t.state.name.lower(),
            "loss": t.value if t.state.name == "COMPLETE" else None,
            "partial_loss": t.intermediate_values.get(t.last_step) if t.last_step else None,
            "novices_run": t.user_attrs.get("novices_run"),
            "params": t.params,
            "sim_time_s": t.user_attrs.get("sim_time_s"),
            "wall_start_s": (t.datetime_start - t0).total_seconds(),
            "wall_end_s": (t.datetime_complete - t0).total_seconds(),
        }
        for t in trials
    ]


def _plot_convergence(trials: Sequence, path: Path) -> Path:
    """Each complete trial's loss (log scale) and the best so far, against the trial."""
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
    """Per target, the paper's mean and 95 % CI beside the simulated one (s and lb)."""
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
