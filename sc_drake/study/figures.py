"""Figures of the study: the paper's Fig. 13 and Fig. 15 analogs (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sc_drake.study.stats import GROUPS  # noqa: E402
from sc_drake.viz.figures import plot_subgoals_before_after, save_figure  # noqa: E402

STAGE_LABELS = {"manual": "MSt (manual)", "bsc": "BSC-St", "bsc_sa": "BSC/SA-St"}
STAGE_COLORS = {"manual": "tab:gray", "bsc": "tab:blue", "bsc_sa": "tab:orange"}


def plot_fig13(rows, path: Path) -> Path:
    """Bars with 95 % CI per three-cycle group and stage: cycle time (s) and dirt (lb)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    stages = [s for s in ("manual", "bsc", "bsc_sa") if any(r.stage == s for r in rows)]
    width = 0.8 / max(len(stages), 1)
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
                xs.append(g + (k - (len(stages) - 1) / 2) * width)
                ys.append(r.mean)
                lo.append(r.mean - r.ci95_low if np.isfinite(r.ci95_low) else 0.0)
                hi.append(r.ci95_high - r.mean if np.isfinite(r.ci95_high) else 0.0)
            ax.bar(
                xs,
                ys,
                width,
                yerr=[lo, hi],
                capsize=4,
                color=STAGE_COLORS[stage],
                label=STAGE_LABELS[stage],
            )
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
