"""Statistics of the study as the paper reports them (§VI-B, Fig. 13).

Per operator and stage, cycles are grouped in threes (``1-3``, ``4-6``, ``7-9``): the cycle
time of a group is the operator's mean over its three cycles (s); the dirt of a group is the
sum over its three cycles ("sand moved for three cycles", kg and lb). Across operators, each
group is reported as the mean and its 95 % confidence interval from Student's t with n − 1
degrees of freedom: mean ± t(0.975, n−1) · s / √n. An operator whose stage ended with fewer
than the group's cycles scored is left out of that group (n says how many remain).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from sc_drake.machine.conventions import LB_PER_KG

GROUPS = ("1-3", "4-6", "7-9")
METRICS = ("cycle_time_s", "dirt_kg", "dirt_lb")

#: The paper's figures (§VI-B), mean ± 95 % CI half-width, for side-by-side reporting.
PAPER = {
    ("manual", "1-3", "cycle_time_s"): (45.53, 10.61),
    ("bsc", "1-3", "cycle_time_s"): (31.10, 3.06),
    ("bsc_sa", "1-3", "cycle_time_s"): (31.13, 2.44),
    ("manual", "1-3", "dirt_lb"): (3.78, 0.55),
    ("bsc", "1-3", "dirt_lb"): (4.25, 0.36),
    ("bsc_sa", "1-3", "dirt_lb"): (4.55, 0.34),
    ("bsc", "4-6", "dirt_lb"): (2.28, 0.42),
    ("bsc", "7-9", "dirt_lb"): (2.53, 0.48),
    ("bsc_sa", "4-6", "dirt_lb"): (3.75, 0.72),
    ("bsc_sa", "7-9", "dirt_lb"): (4.65, 0.85),
}


@dataclass(frozen=True)
class Row:
    """One line of the long-form results table."""

    stage: str
    cycles: str
    metric: str
    mean: float
    ci95_low: float
    ci95_high: float
    n: int


def mean_ci95(values: np.ndarray) -> tuple[float, float, float]:
    """(mean, low, high) of a 95 % Student-t confidence interval; NaN CI for n < 2.

    Raises:
        ValueError: on an empty sample.
    """
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise ValueError("mean_ci95: empty sample")
    m = float(v.mean())
    if v.size < 2:
        return m, math.nan, math.nan
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return m, m - half, m + half


def group_values(
    cycle_times: list[float],
    dirt_kg: list[float],
    group: str,
    cycle_index: list[int] | None = None,
):
    """(mean cycle time s, dirt kg summed) of a group ``"a-b"`` (cycles a..b, 1-based), or
    None if it is incomplete.

    With ``cycle_index`` (the operator cycle, 0-based, of each scored cycle) the group holds
    the scored cycles of its own cycles and is complete when each of them was scored once;
    without it (or empty) the n-th scored cycle stands for cycle n.
    """
    a, b = (int(x) for x in group.split("-"))
    if not cycle_index:
        if len(cycle_times) < b:
            return None
        return float(np.mean(cycle_times[a - 1 : b])), float(np.sum(dirt_kg[a - 1 : b]))
    mine = [i for i, c in enumerate(cycle_index) if a - 1 <= c <= b - 1]
    if sorted(cycle_index[i] for i in mine) != list(range(a - 1, b)):
        return None
    return float(np.mean([cycle_times[i] for i in mine])), float(np.sum([dirt_kg[i] for i in mine]))


def summarize(per_operator: list[dict[str, tuple[list[float], list[float]]]], cycles: dict):
    """Long-form rows from each operator's ``{stage: (cycle_times, dirt_kg)}`` or
    ``{stage: (cycle_times, dirt_kg, cycle_index)}`` (:func:`group_values`).

    Args:
        per_operator: one dict per operator.
        cycles: stage → number of cycles run (manual 3, assisted 9), which sets its groups.
    """
    rows: list[Row] = []
    for stage, n_cycles in cycles.items():
        for group in GROUPS[: n_cycles // 3]:
            times, dirt = [], []
            for op in per_operator:
                times_s, dirt_kg, *index = op[stage]
                g = group_values(times_s, dirt_kg, group, index[0] if index else None)
                if g is not None:
                    times.append(g[0])
                    dirt.append(g[1])
            if not times:
                continue
            for metric, values in (
                ("cycle_time_s", times),
                ("dirt_kg", dirt),
                ("dirt_lb", [d * LB_PER_KG for d in dirt]),
            ):
                m, lo, hi = mean_ci95(np.array(values))
                rows.append(Row(stage, group, metric, m, lo, hi, len(values)))
    return rows


@dataclass(frozen=True)
class Completion:
    """How many operators completed a group's cycles, and what became of each cycle.

    Attributes:
        stage: the arm.
        cycles: the group (``1-3``, ...).
        operators: operators in the study.
        completed: operators whose every cycle of the group was completed (not timed out) and
            scored, judged on the operator's own cycles of the group (their fates) where those
            are known; a cycle the monitor counted into the next is lost in its own group.
        scored: operators whose group was scored (the ``n`` of its results rows).
        timeouts: cycles of the group that ended in a timeout, over all operators.
        cycles_scored: the group's cycles completed and scored by the monitor.
        cycles_unscored: the group's cycles completed but not scored by the monitor.
        unscored_reasons: the monitor's reasons for those, ``reason:count`` joined by ``;``
            (``no_truck_swing``, ``no_return_swing``; ``""``: none).
        timeout_phases: the phases the timeouts happened in, ``phase:count`` joined by ``;``.
        accepted: phases accepted in the group's cycles, ``reason:count`` joined by ``;``
            (``stall``, ``reliance``, ``held``).
    """

    stage: str
    cycles: str
    operators: int
    completed: int
    scored: int
    timeouts: int
    cycles_scored: int = 0
    cycles_unscored: int = 0
    unscored_reasons: str = ""
    timeout_phases: str = ""
    accepted: str = ""

    @property
    def lost(self) -> bool:
        """True if the group's mean is over fewer operators than the study has, or some
        operator did not complete it."""
        return self.completed < self.operators or self.scored < self.operators

    def why(self) -> str:
        """One line: the cycles scored, unscored (with reasons) and timed out (with phases)."""
        text = f"{self.cycles_scored} scored"
        if self.cycles_unscored:
            text += f", {self.cycles_unscored} unscored ({self.unscored_reasons})"
        if self.timeouts:
            text += f", {self.timeouts} timed out ({self.timeout_phases})"
        return text


def _tally(counts: dict[str, int]) -> str:
    return ";".join(f"{k}:{v}" for k, v in sorted(counts.items()))


def completion(per_operator: list[dict], cycles: dict) -> list[Completion]:
    """Per arm and group, from each operator's ``{stage: (cycle_times, dirt_kg, outcomes)}``,
    ``{stage: (cycle_times, dirt_kg, outcomes, fates)}`` (fates: one dict of
    :class:`~sc_drake.study.diagnostics.CycleFate` per operator cycle) or
    ``{stage: (cycle_times, dirt_kg, outcomes, fates, cycle_index)}`` (``scored`` then counts
    the operators with a results row, as :func:`summarize` places the scored cycles)."""
    out = []
    for stage, n_cycles in cycles.items():
        for group in GROUPS[: n_cycles // 3]:
            a, b = (int(x) for x in group.split("-"))
            done = scored = timeouts = 0
            n_scored = n_unscored = 0
            reasons: dict[str, int] = {}
            phases: dict[str, int] = {}
            accepted: dict[str, int] = {}
            for op in per_operator:
                times, dirt, outcomes = op[stage][:3]
                fates = op[stage][3] if len(op[stage]) > 3 else []
                index = op[stage][4] if len(op[stage]) > 4 else None
                got = outcomes[a - 1 : b]
                timeouts += sum(o == "timeout" for o in got)
                scored += group_values(times, dirt, group, index) is not None
                mine = fates[a - 1 : b]
                if fates:  # the operator's own cycles of the group, each scored
                    done += len(mine) == b - a + 1 and all(f["fate"] == "scored" for f in mine)
                else:  # no fates: the monitor's count and the operator's outcomes
                    done += (
                        len(times) >= b
                        and len(got) == b - a + 1
                        and all(o == "completed" for o in got)
                    )
                for f in mine:
                    if f["fate"] == "scored":
                        n_scored += 1
                    elif f["fate"] == "unscored":
                        n_unscored += 1
                        reasons[f["reason"]] = reasons.get(f["reason"], 0) + 1
                    else:
                        phases[f["reason"]] = phases.get(f["reason"], 0) + 1
                    for k, v in f.get("accepted", {}).items():
                        accepted[k] = accepted.get(k, 0) + int(v)
            out.append(
                Completion(
                    stage,
                    group,
                    len(per_operator),
                    done,
                    scored,
                    timeouts,
                    n_scored,
                    n_unscored,
                    _tally(reasons),
                    _tally(phases),
                    _tally(accepted),
                )
            )
    return out


#: The columns of ``completion.csv``, in order (the fields of :class:`Completion`).
COMPLETION_COLUMNS: tuple[str, ...] = (
    "stage",
    "cycles",
    "operators",
    "completed",
    "scored",
    "timeouts",
    "cycles_scored",
    "cycles_unscored",
    "unscored_reasons",
    "timeout_phases",
    "accepted",
)


def write_completion_csv(items: list[Completion], path: Path) -> Path:
    path = Path(path)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COMPLETION_COLUMNS)
        for c in items:
            w.writerow([getattr(c, k) for k in COMPLETION_COLUMNS])
    return path


def write_csv(rows: list[Row], path: Path, first: str = "stage") -> Path:
    """The long-form table; ``first`` names the first column (``stage``, or ``arm`` for the
    ablation)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow([first, "cycles", "metric", "mean", "ci95_low", "ci95_high", "n"])
        for r in rows:
            w.writerow(
                [
                    r.stage,
                    r.cycles,
                    r.metric,
                    f"{r.mean:.6g}",
                    f"{r.ci95_low:.6g}",
                    f"{r.ci95_high:.6g}",
                    r.n,
                ]
            )
    return path


#: Rows a calibration fits (the manual and BSC arms), in order; the BSC/SA rows are then
#: predictions.
CALIBRATED_TARGETS: tuple[tuple[str, str, str], ...] = (
    ("manual", "1-3", "cycle_time_s"),
    ("manual", "1-3", "dirt_lb"),
    ("bsc", "1-3", "cycle_time_s"),
    ("bsc", "1-3", "dirt_lb"),
    ("bsc", "4-6", "dirt_lb"),
    ("bsc", "7-9", "dirt_lb"),
)
CALIBRATED_ROWS = frozenset(CALIBRATED_TARGETS)


def row_role(row: Row) -> str:
    """``calibrated`` (a quantity the calibration fits), ``predicted`` (a BSC/SA quantity with
    a paper value: out of sample) or ``""``."""
    key = (row.stage, row.cycles, row.metric)
    if key in CALIBRATED_ROWS:
        return "calibrated"
    if row.stage == "bsc_sa" and key in PAPER:
        return "predicted"
    return ""


def format_table(
    rows: list[Row],
    with_paper: bool = True,
    completion: list[Completion] | None = None,
    roles: bool = False,
) -> str:
    """A printable table, with the paper's value beside each row where it has one.

    With ``completion``, a group that lost operators (some did not complete or were not
    scored) is flagged ``LOST k/N`` (k completed of N), and its timeouts are given; a group
    that no operator scored has no rows, and gets one line saying so. With ``roles`` (a
    calibrated population), each row with a paper value says whether the calibration fitted
    it or it is a prediction.
    """
    comp = {(c.stage, c.cycles): c for c in completion or []}
    width = max([7] + [len(r.stage) for r in rows])
    lines = [
        f"{'stage':{width}s} {'cycles':6s} {'metric':13s} {'mean':>8s}  {'95% CI':>17s} {'n':>3s}"
        + ("   paper (mean ± CI)" if with_paper else "")
    ]
    for r in rows:
        ci = f"[{r.ci95_low:7.2f}, {r.ci95_high:7.2f}]"
        line = f"{r.stage:{width}s} {r.cycles:6s} {r.metric:13s} {r.mean:8.2f}  {ci:>17s} {r.n:3d}"
        if with_paper and (r.stage, r.cycles, r.metric) in PAPER:
            pm, ph = PAPER[(r.stage, r.cycles, r.metric)]
            line += f"   {pm:.2f} ± {ph:.2f}"
            if roles and row_role(r):
                line += f"  [{row_role(r)}]"
        c = comp.get((r.stage, r.cycles))
        if c is not None and c.lost and r.metric == "cycle_time_s":
            line += f"   LOST: {c.completed}/{c.operators} completed; cycles: {c.why()}"
        lines.append(line)
    have = {(r.stage, r.cycles) for r in rows}
    for key, c in comp.items():
        if key not in have:
            lines.append(
                f"{c.stage:{width}s} {c.cycles:6s} no operator scored this group   "
                f"LOST: {c.completed}/{c.operators} completed; cycles: {c.why()}"
            )
    return "\n".join(lines)
