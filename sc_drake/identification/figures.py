"""Figures of an identification (matplotlib, Agg canvas; no display, no pyplot state).

- :func:`plot_mcv`: the analog of the paper's Fig. 12, the states and the MCV against time,
  with the eq. 8 level ``gamma * max M`` and the selected samples marked.
- :func:`plot_scatter`: the analog of Fig. 10(b, c) / 11 in joint space, every pairwise
  projection of the states: the whole trajectory, the subgoal distribution (coloured by
  subgoal), the identified subgoals (numbered in temporal order) and the mixture components
  that the pruning removed (grey crosses), with K before and after the pruning in the title.
- :func:`plot_visits`: why K is what it is under the recurrent rule: the demonstration's
  visit sequence, one row per cycle (a cycle starts at each visit of subgoal 0), and the
  visits of every cluster of the fit against the number a subgoal needs.
- :func:`plot_wireframes`: Fig. 10(a–c) proper, excavator wireframes by forward kinematics
  (:func:`sc_drake.machine.kinematics.forward_kinematics`) when the states are the excavator's four
  joints: all configurations, the distribution, and the subgoals.

Figures are drawn on :class:`matplotlib.figure.Figure` with an Agg canvas, so importing this
module changes no global matplotlib state.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sc_drake.identification.logio import DemoLog
from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.machine.kinematics import forward_kinematics

if TYPE_CHECKING:
    from sc_drake.identification.identify import SubgoalIdentifier

_MAX_WIRES = 160


def is_excavator_states(names: Sequence[str]) -> bool:
    """True if the m = 4 state names name the excavator joints in order (swing, boom, stick,
    bucket), e.g. ``q_swing, ..`` (POSITION_COLUMNS) or ``Swing angle, ..``."""
    return len(names) == NUM_JOINTS and all(
        j in str(n).lower() for n, j in zip(names, JOINT_NAMES, strict=True)
    )


def _save(fig: Figure, path: str | Path) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(p, dpi=110)
    return p


@dataclass(frozen=True, eq=False)
class ClusteredDemo:
    """A demonstration, the points its identification clustered and the model it gave.

    Attributes:
        log: the demonstration (N samples, m states).
        model: the identified model (K subgoals, state units).
        mask: (N,) bool, the clustered samples: the subgoal distribution, or the events of the
            recurrent rule.
        labels: (P,) subgoal index of each clustered sample (P = ``mask.sum()``, temporal
            order); -1 for a point in no subgoal (an event whose cluster did not recur).
    """

    log: DemoLog
    model: SubgoalModel
    mask: np.ndarray
    labels: np.ndarray


def _colors(k: int) -> np.ndarray:
    from matplotlib import colormaps

    return colormaps["tab10" if k <= 10 else "tab20"](np.arange(k) % (10 if k <= 10 else 20))


def plot_mcv(
    log: DemoLog,
    mcv: np.ndarray,
    level: float,
    mask: np.ndarray,
    path: str | Path,
    title: str | None = None,
) -> Path:
    """States and MCV against time (Fig. 12 analog).

    Args:
        log: the demonstration.
        mcv: M(t), shape (N,) (NaN where no complete window starts).
        level: the eq. 8 level ``gamma * max M``.
        mask: (N,) selected samples (the subgoal distribution).
        path: PNG file to write.
        title: optional title.
    """
    fig = Figure(figsize=(11, 6.5), layout="constrained")
    ax_x, ax_m = fig.subplots(2, 1, sharex=True, height_ratios=[3, 2])
    for j, name in enumerate(log.state_names):
        ax_x.plot(log.t, log.states[:, j], lw=1.0, label=name)
    ax_x.set_ylabel("state (state units)")
    ax_x.legend(loc="upper right", fontsize=8, ncol=min(4, log.m))
    ax_m.plot(log.t, mcv, color="k", lw=0.9, label="MCV  M(t)")
    ax_m.axhline(level, color="tab:red", ls="--", lw=1.0, label=r"$\gamma\,\max M$")
    top = float(np.nanmax(mcv)) if np.any(np.isfinite(mcv)) else 1.0
    for ax, lo, hi in ((ax_x, None, None), (ax_m, 0.0, top * 1.05)):
        ylo, yhi = ax.get_ylim() if lo is None else (lo, hi)
        ax.fill_between(log.t, ylo, yhi, where=mask, color="tab:orange", alpha=0.25, lw=0)
        ax.set_ylim(ylo, yhi)
    ax_m.set_ylabel("M(t) (normalized cmd²)")
    ax_m.set_xlabel(f"{log.time_name} (s)")
    ax_m.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "States and motion command variance (shaded: eq. 8 selection)")
    return _save(fig, path)


def plot_scatter(fit: ClusteredDemo, path: str | Path, title: str | None = None) -> Path:
    """Pairwise joint-space projections of trajectory, distribution and subgoals.

    Args:
        fit: the demonstration, its clustered points (a label -1 is drawn grey) and its
            model; the components pruned by the clustering, recorded in
            ``model.params["clustering_result"]["pruned"]`` (means in state units), are drawn
            as grey crosses.
        path: PNG file to write.
        title: optional title.
    """
    log, model, mask, labels = fit.log, fit.model, fit.mask, fit.labels
    m = log.m
    pairs = list(combinations(range(m), 2)) if m > 1 else [(0, 0)]
    ncol = min(3, len(pairs))
    nrow = int(np.ceil(len(pairs) / ncol))
    fig = Figure(figsize=(4.2 * ncol, 3.8 * nrow), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol)).ravel()
    pts = log.states[mask]
    col = _colors(model.n_subgoals)
    point_col = np.vstack([col, [[0.6, 0.6, 0.6, 1.0]]])[np.where(labels < 0, -1, labels)]
    pruned = np.array(
        [c["mean"] for c in model.params.get("clustering_result", {}).get("pruned", [])],
        dtype=float,
    ).reshape(-1, m)
    for ax, (a, b) in zip(axes, pairs, strict=False):
        if m == 1:
            xa, xb = log.t, log.states[:, 0]
            da, db = log.t[mask], pts[:, 0]
            ga = [float(log.t[mask][labels == r].mean()) for r in range(model.n_subgoals)]
            gb = model.subgoals[:, 0]
            ax.set_xlabel(f"{log.time_name} (s)")
            ax.set_ylabel(log.state_names[0])
        else:
            xa, xb = log.states[:, a], log.states[:, b]
            da, db = pts[:, a], pts[:, b]
            ga, gb = model.subgoals[:, a], model.subgoals[:, b]
            ax.set_xlabel(log.state_names[a])
            ax.set_ylabel(log.state_names[b])
        ax.plot(xa, xb, color="0.8", lw=0.6, zorder=1)
        size = 5 if pts.shape[0] > 400 else 18
        ax.scatter(da, db, s=size, c=point_col, alpha=0.6, lw=0, zorder=2)
        ax.scatter(ga, gb, s=90, c=col, edgecolors="k", marker="*", zorder=3)
        if pruned.shape[0] and m > 1:
            ax.scatter(pruned[:, a], pruned[:, b], s=40, c="0.35", marker="x", zorder=3)
        for r in range(model.n_subgoals):
            ax.annotate(str(r), (ga[r], gb[r]), xytext=(4, 4), textcoords="offset points")
    for ax in axes[len(pairs) :]:
        ax.set_visible(False)
    fig.suptitle(
        title
        or f"Trajectory (grey), subgoal distribution ({int(mask.sum())} samples) and "
        f"{model.n_subgoals} subgoals (*, temporal order)"
    )
    return _save(fig, path)


def _wires(ax: Any, q: np.ndarray, color: Any, lw: float, alpha: float) -> None:
    """Draw the arm polylines of configurations q (K, 4) on a 3-D axis (one colour or K)."""
    pts = forward_kinematics(q).as_polyline()
    for k, line in enumerate(pts):
        c = color[k] if np.ndim(color) == 2 else color
        ax.plot(line[:, 0], line[:, 1], line[:, 2], color=c, lw=lw, alpha=alpha)


def plot_wireframes(fit: ClusteredDemo, path: str | Path, title: str | None = None) -> Path:
    """Excavator wireframes (Fig. 10 analog): all configurations, distribution, subgoals.

    Args:
        fit: the demonstration (states the four joints in rad: swing, boom, stick, bucket),
            its clustered points and its model.
        path: PNG file to write.
        title: optional title.
    """
    log, model, mask, labels = fit.log, fit.model, fit.mask, fit.labels
    if log.m != NUM_JOINTS:
        raise ValueError(f"wireframes need the {NUM_JOINTS} excavator joints, the log has {log.m}")
    fig = Figure(figsize=(15, 5.2), layout="constrained")
    col = _colors(model.n_subgoals)
    panels = ("(a) all configurations", "(b) subgoal distribution", "(c) identified subgoals")
    all_q = log.states[:: max(1, log.n_samples // _MAX_WIRES)]
    dist_idx = np.flatnonzero(mask)
    step = max(1, dist_idx.size // _MAX_WIRES)
    tips = forward_kinematics(log.states).bucket_tip
    lo, hi = tips.min(axis=0), tips.max(axis=0)
    for i, name in enumerate(panels):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        if i == 0:
            _wires(ax, all_q, "0.45", 0.5, 0.5)
        elif i == 1:
            sel = labels[::step] >= 0
            _wires(ax, log.states[dist_idx[::step][sel]], col[labels[::step][sel]], 0.6, 0.6)
        else:
            _wires(ax, model.subgoals, col, 2.0, 1.0)
            tip = forward_kinematics(model.subgoals).bucket_tip
            for r, p in enumerate(tip):
                ax.text(p[0], p[1], p[2], f" {r}", fontsize=9)
        ax.set_title(name)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        ax.set_xlim(min(lo[0], 0.0) - 0.05, hi[0] + 0.05)
        ax.set_ylim(min(lo[1], 0.0) - 0.05, max(hi[1], 0.0) + 0.05)
        ax.set_zlim(min(lo[2], 0.0) - 0.05, max(hi[2], 0.5))
        ax.view_init(elev=25, azim=-60)
        ax.set_box_aspect(None, zoom=0.85)
    fig.suptitle(title or "Excavator configurations by forward kinematics")
    return _save(fig, path)


def plot_visits(model: SubgoalModel, path: str | Path, title: str | None = None) -> Path:
    """The visit sequence per cycle, and the visits per cluster against the recurrence rule.

    Args:
        model: a model of the ``"recurrent"`` rule (``params["recurrence_result"]`` holds the
            visits of every cluster and the threshold); for another model only the sequence.
        path: PNG file to write.
        title: optional title.
    """
    seq = np.asarray(model.visit_sequence, dtype=np.int64)
    starts = np.flatnonzero(seq == 0)
    if starts.size == 0 or starts[0] != 0:
        starts = np.r_[0, starts]
    cycles = np.split(seq, starts[1:]) if seq.size else [seq]
    rec = model.params.get("recurrence_result")
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    ax_s, ax_v = fig.subplots(1, 2, width_ratios=[3, 2]) if rec else (fig.subplots(), None)
    col = _colors(model.n_subgoals)
    width = max((c.size for c in cycles), default=1)
    for row, cyc in enumerate(cycles):
        for pos, g in enumerate(cyc):
            ax_s.scatter(pos, row, s=260, color=col[g], edgecolors="k", zorder=2)
            ax_s.annotate(str(g), (pos, row), ha="center", va="center", fontsize=8, zorder=3)
    ax_s.set_xlim(-0.6, width - 0.4)
    ax_s.set_ylim(len(cycles) - 0.5, -0.5)
    ax_s.set_xlabel("visit within the cycle")
    ax_s.set_ylabel("cycle (starts at subgoal 0)")
    ax_s.set_title(f"visit sequence: {seq.size} visits of {model.n_subgoals} subgoals")
    if rec and ax_v is not None:
        visits = np.asarray(rec["visits_by_cluster"], dtype=float)
        order = np.argsort(-visits, kind="stable")
        by_cluster = rec.get("kept_by_cluster")
        kept = (
            np.asarray(by_cluster, dtype=bool)[order]
            if by_cluster is not None
            else visits[order] >= rec["min_visits"]
        )
        ax_v.bar(
            np.arange(visits.size),
            visits[order],
            color=np.where(kept, "tab:blue", "0.65"),
        )
        ax_v.axhline(rec["min_visits"], color="tab:red", ls="--", label="visits a subgoal needs")
        if rec.get("min_visits_rest") is not None:
            ax_v.axhline(
                rec["min_visits_rest"], color="tab:orange", ls=":", label="visits if it rests"
            )
        ax_v.set_xlabel("cluster of event poses (by visits)")
        ax_v.set_ylabel("visits")
        ax_v.set_title(
            f"{rec['n_events']} events, {visits.size} clusters: {int(kept.sum())} recur "
            f"(blue), {rec['n_clusters_dropped']} dropped"
        )
        ax_v.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "Why K is what it is")
    return _save(fig, path)


def write_figures(
    prefix: str | Path,
    fit: ClusteredDemo,
    mcv: np.ndarray | None = None,
    level: float | None = None,
    excavator: bool | None = None,
    selection: np.ndarray | None = None,
) -> list[Path]:
    """Write the figures of an identification as ``PREFIX_mcv.png`` (MCV method only),
    ``PREFIX_scatter.png``, ``PREFIX_visits.png`` and, for excavator joint states,
    ``PREFIX_wireframes.png``.

    Args:
        prefix: path prefix of the PNG files.
        fit: the demonstration, its model, the clustered points (the distribution's samples,
            or the events of the recurrent rule) and their labels.
        mcv, level: M(t) and ``gamma max M`` (MCV method), or None.
        excavator: draw wireframes; None to decide by :func:`is_excavator_states`.
        selection: (N,) eq. 8 selection shaded in the MCV figure; None for ``mask``.

    Returns:
        The paths written.
    """
    log, model, mask = fit.log, fit.model, fit.mask
    base = str(prefix)
    out = []
    method = model.params.get("method", "mcv")
    rep = model.params.get("clustering_result")
    k_note = (
        f"K = {rep['k_after_pruning']} after pruning ({rep['k_before_pruning']} before: "
        f"{rep['pruned_by_weight']} pruned by weight, {rep['pruned_by_support']} by support: "
        f"grey x), "
        f"truncation bound {rep['final_bound']}"
        if rep
        else f"{model.n_subgoals} subgoals"
    )
    events = "recurrence_result" in model.params
    what = "event poses" if events else "samples"
    if mcv is not None and level is not None:
        shaded = mask if selection is None else selection
        out.append(plot_mcv(log, mcv, level, shaded, base + "_mcv.png"))
    out.append(
        plot_scatter(
            fit,
            base + "_scatter.png",
            title=f"{method}: trajectory (grey line), clustered {what} ({int(mask.sum())}; "
            f"grey: did not recur), {model.n_subgoals} subgoals (*, temporal order)\n{k_note}",
        )
    )
    out.append(plot_visits(model, base + "_visits.png", title=f"{method}: why K is what it is"))
    if excavator if excavator is not None else is_excavator_states(log.state_names):
        out.append(
            plot_wireframes(
                fit,
                base + "_wireframes.png",
                title=f"{method}: excavator configurations by forward kinematics",
            )
        )
    return out


def write_fit_figures(
    prefix: str | Path,
    log: DemoLog,
    identifier: SubgoalIdentifier,
    excavator: bool | None = None,
) -> list[Path]:
    """:func:`write_figures` of an identifier fitted on ``log``: its model, the clustered points
    and their labels (``distribution_mask_`` and ``labels_``, or ``events_`` and
    ``event_labels_`` under the recurrent rule), M(t) and eq. 8 level (``mcv_``,
    ``selection_level_``).

    Returns:
        The paths written.
    """
    i = identifier
    mask = i.distribution_mask_ if i.events_ is None else _index_mask(i.events_, log.n_samples)
    figures = write_figures(
        prefix,
        ClusteredDemo(log, i.model_, mask, i.labels_),
        i.mcv_,
        i.selection_level_,
        excavator,
        selection=i.distribution_mask_,
    )
    return figures


def _index_mask(index: np.ndarray, n: int) -> np.ndarray:
    mask = np.zeros(n, dtype=bool)
    mask[np.asarray(index, dtype=np.int64)] = True
    return mask
