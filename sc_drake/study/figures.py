"""Figures of the study: the paper's Fig. 13 and Fig. 15 analogs (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sc_drake.study.stats import GROUPS, PAPER  # noqa: E402
from sc_drake.viz.figures import plot_subgoals_before_after, save_figure  # noqa: E402

STAGE_LABELS = {"manual": "MSt (manual)", "bsc": "BSC-St", "bsc_sa": "BSC/SA-St"}
STAGE_COLORS = {"manual": "tab:gray", "bsc": "tab:blue", "bsc_sa": "tab:orange"}


def plot_fig13(rows, path: Path, with_paper: bool = True) -> Path:
    """Bars with 95 % CI per three-cycle group and stage: cycle time (s) and dirt (lb).

    With ``with_paper`` the paper's value (mean and 95 % CI, §VI-B) is drawn beside each
    simulated bar that has one, as a hatched bar of the same colour.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    stages = [s for s in ("manual", "bsc", "bsc_sa") if any(r.stage == s for r in rows)]
    width = 0.8 / max(len(stages), 1)
    if with_paper:
        width = width / 2
    for ax, metric, label in (
        (axes[0], "cycle_time_s", "mean cycle time [s]"),
        (axes[1], "dirt_lb", "sand moved per 3 cycles [lb]"),
    ):
        for k, stage in enumerate(stages):
            xs, ys, lo, hi = [], [], [], []
            for g, group in enumerate(GROUPS):
                r = next(
                    (r for r in rows if (r.stage, r.cycles, r.metric) == (stage, group, metric)),
                    None,
                )
                if r is None:
                    continue
                slot = 2 if with_paper else 1
                x = g + (slot * k - (slot * len(stages) - 1) / 2) * width
                xs.append(x)
                ys.append(r.mean)
                lo.append(r.mean - r.ci95_low if np.isfinite(r.ci95_low) else 0.0)
                hi.append(r.ci95_high - r.mean if np.isfinite(r.ci95_high) else 0.0)
                if with_paper and (stage, group, metric) in PAPER:
                    pm, ph = PAPER[(stage, group, metric)]
                    ax.bar(
                        x + width,
                        pm,
                        width,
                        yerr=ph,
                        capsize=3,
                        color="w",
                        edgecolor=STAGE_COLORS[stage],
                        hatch="//",
                        label=None,
                    )
            ax.bar(
                xs,
                ys,
                width,
                yerr=[lo, hi],
                capsize=4,
                color=STAGE_COLORS[stage],
                label=STAGE_LABELS[stage] + (" (simulated)" if with_paper else ""),
            )
        if with_paper:
            ax.bar([], [], color="w", edgecolor="0.3", hatch="//", label="paper (§VI-B)")
        ax.set_xticks(range(len(GROUPS)), [f"cycles {g}" for g in GROUPS])
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Operator performance per three of nine cycles (mean, 95 % CI)")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_fig15(operator_result, path: Path) -> Path:
    """Initial versus adjusted subgoals as excavator wireframes over the initial trench."""
    return plot_subgoals_before_after(
        operator_result.subgoals,
        operator_result.subgoals_adjusted,
        operator_result.heights_initial,
        operator_result.heights_after_bsc_sa,
        f"Subgoals, operator {operator_result.operator}",
        path,
        adjusted_label="(b) adjusted subgoals (after BSC/SA)",
    )


DIAGNOSTIC_LINES = (
    ("floor_insert_z", "trench surface at the insertion point", "k", "-"),
    ("nominal_insert_z", "nominal insertion subgoal (edge)", "tab:green", ":"),
    ("insert_subgoal_z", "insertion subgoal in force (edge)", "tab:green", "-"),
    ("scoop_subgoal_z", "scoop subgoal in force (edge)", "tab:red", "-"),
    ("intended_insert_z", "novice's own insertion target (edge)", "tab:purple", "--"),
    ("relied_insert_z", "novice's goal at the end of insertion", "tab:purple", "-"),
    ("achieved_cut_z", "lowest edge reached while digging", "tab:brown", "-"),
)


def diagnostics_table(operators, arm: str) -> dict[str, np.ndarray]:
    """Per cycle (rows) the mean over operators of each diagnostic, NaN where none has it.

    Returns:
        name → (n_cycles,) array, plus ``"n"``: operators with that cycle.
    """
    per = [op.stages[arm].diagnostics for op in operators if arm in op.stages]
    n_cycles = max((len(d) for d in per), default=0)
    names = [name for name, *_ in DIAGNOSTIC_LINES] + ["mean_p_dig"]
    out = {name: np.full(n_cycles, np.nan) for name in names}
    out["n"] = np.zeros(n_cycles, dtype=int)
    for c in range(n_cycles):
        rows = [d[c] for d in per if len(d) > c]
        out["n"][c] = len(rows)
        for name in names:
            vals = np.array([r[name] for r in rows], dtype=float)
            vals = vals[np.isfinite(vals)]
            if vals.size:
                out[name][c] = float(vals.mean())
    return out


def plot_diagnostics(operators, arm: str, path: Path) -> Path:
    """Mechanism diagnostics of one arm per cycle: depths (m) and the mean p* while digging."""
    tab = diagnostics_table(operators, arm)
    cycles = np.arange(1, tab["n"].size + 1)
    fig, (ax, ax2) = plt.subplots(
        2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    for name, label, color, style in DIAGNOSTIC_LINES:
        if np.any(np.isfinite(tab[name])):
            ax.plot(cycles, tab[name], style, color=color, marker="o", ms=3, label=label)
    ax.set_ylabel("height [m] (ground = 0)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(f"{arm}: trench, subgoal and cut depths per cycle (mean over operators)")
    if np.any(np.isfinite(tab["mean_p_dig"])):
        ax2.plot(cycles, tab["mean_p_dig"], "o-", color="tab:blue")
    ax2.set_ylabel("mean p* digging")
    ax2.set_xlabel("cycle")
    ax2.set_ylim(0.0, 1.0)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_arms(rows, arms, path: Path, metric: str = "dirt_lb") -> Path:
    """Bars with 95 % CI of ``metric`` per three-cycle group for each arm (the ablation)."""
    fig, ax = plt.subplots(figsize=(10, 4.5))
    width = 0.8 / max(len(arms), 1)
    cmap = plt.get_cmap("tab10")
    for k, arm in enumerate(arms):
        xs, ys, lo, hi = [], [], [], []
        for g, group in enumerate(GROUPS):
            r = next(
                (r for r in rows if (r.stage, r.cycles, r.metric) == (arm, group, metric)), None
            )
            if r is None:
                continue
            xs.append(g + (k - (len(arms) - 1) / 2) * width)
            ys.append(r.mean)
            lo.append(r.mean - r.ci95_low if np.isfinite(r.ci95_low) else 0.0)
            hi.append(r.ci95_high - r.mean if np.isfinite(r.ci95_high) else 0.0)
        ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, color=cmap(k % 10), label=arm)
    ax.set_xticks(range(len(GROUPS)), [f"cycles {g}" for g in GROUPS])
    ax.set_ylabel({"dirt_lb": "sand moved per 3 cycles [lb]"}.get(metric, metric))
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Ablation: the same novices and seeds in every arm (mean, 95 % CI)")
    fig.tight_layout()
    return save_figure(fig, path)
