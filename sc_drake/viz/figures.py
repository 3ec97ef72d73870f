"""Matplotlib figures of closed-loop runs (Agg backend; no display needed).

- :func:`plot_blending_signals`: p*, ω and the predicted target index over time, with the
  AEHR hold shaded.
- :func:`plot_subgoal_adjustment`: the paper's Fig. 15 analog — initial versus adjusted
  subgoals drawn as excavator wireframes (forward kinematics) over the trench profile.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sc_drake.machine.kinematics import forward_kinematics  # noqa: E402
from sc_drake.machine.site import DEFAULT_SITE  # noqa: E402


def save_figure(fig, path: Path) -> Path:
    """Save ``fig`` as ``path`` (folders made), close it, return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _shade_hold(ax, t: np.ndarray, hold: np.ndarray | None) -> None:
    if hold is None:
        return
    on = hold > 0.5
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color="gold", alpha=0.25, lw=0)


def plot_blending_signals(result, path: Path) -> Path:
    """p*, ω and the target index of a bsc / bsc_sa trial; returns the path written."""
    logs = result.logs
    t, p = logs["blend_weight"]
    _, w = logs["oem"]
    _, k = logs["target_index"]
    hold = logs["hold"][1][:, 0] if "hold" in logs else None
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    axes[0].plot(t, p[:, 0], color="tab:green")
    axes[0].set_ylabel("p* (blend weight)")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].plot(t, w[:, 0], color="tab:purple")
    axes[1].set_ylabel("ω (OEM, eq. 12)")
    axes[2].step(t, k[:, 0], where="post", color="tab:blue")
    axes[2].set_ylabel("target subgoal")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        _shade_hold(ax, t, hold)
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Blending signals, {result.mode}, operator {result.operator}"
        + (" (shaded: in AEHR)" if hold is not None else "")
    )
    fig.tight_layout()
    return save_figure(fig, path)


def _profile(heights: np.ndarray, site=DEFAULT_SITE) -> tuple[np.ndarray, np.ndarray]:
    """Trench centre-line profile (x (nx,), z (nx,)) of a heightmap over the site's map."""
    nx, ny = heights.shape
    xs = np.linspace(site.map_x[0], site.map_x[1], nx)
    return xs, heights[:, ny // 2]


def draw_wireframes(ax, subgoals: np.ndarray, colors, style: str = "-", alpha: float = 1.0):
    """Excavator wireframes (boom foot → stick → bucket pivot → edge) in the r–z plane."""
    pts = forward_kinematics(np.asarray(subgoals, float)).as_polyline()
    for i, poly in enumerate(pts):
        r = np.hypot(poly[:, 0], poly[:, 1])
        ax.plot(
            r, poly[:, 2], style, color=colors[i % len(colors)], lw=2, alpha=alpha, marker="o", ms=3
        )


def plot_subgoals_before_after(
    initial: np.ndarray,
    adjusted: np.ndarray,
    heights_initial: np.ndarray,
    heights_final: np.ndarray,
    title: str,
    path: Path,
    adjusted_label: str = "(b) adjusted subgoals",
) -> Path:
    """Fig. 15 analog: subgoals before and after, as wireframes over the initial trench."""
    colors = plt.cm.tab10(np.linspace(0, 1, 10))
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    xs, z0 = _profile(heights_initial)
    _, z1 = _profile(heights_final)
    for ax, sg, label in (
        (axes[0], initial, "(a) initial subgoals"),
        (axes[1], adjusted, adjusted_label),
    ):
        ax.fill_between(xs, z0, -0.3, color="sandybrown", alpha=0.5, label="initial trench")
        ax.plot(xs, z1, color="saddlebrown", lw=1, ls="--", label="trench after the trial")
        draw_wireframes(ax, sg, colors)
        ax.set_title(label)
        ax.set_xlabel("reach r [m]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlim(-0.05, 0.9)
        ax.set_ylim(-0.3, 0.6)
    axes[0].set_ylabel("height z [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_subgoal_adjustment(result, path: Path) -> Path:
    """Fig. 15 analog of a trial: (a) initial subgoals, (b) adjusted subgoals."""
    return plot_subgoals_before_after(
        result.subgoals_initial.subgoals,
        result.subgoals_final.subgoals,
        result.heights_initial,
        result.heights_final,
        f"Subgoals before and after {result.mode} (operator {result.operator})",
        path,
    )
