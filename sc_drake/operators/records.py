"""What the simulated operator leaves behind: how each phase and each cycle of the task went.

A :class:`~sc_drake.operators.human.HumanOperator` appends one :class:`CycleRecord` per cycle
(completed or timed out) to its memory, each holding a :class:`PhaseRecord` per phase entered.
:func:`target_rows` turns them into table rows: the operator's own targets, the ground truth
for scoring identification.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.conventions import JOINT_NAMES
from sc_drake.operators.plan import PhaseTarget


@dataclass(frozen=True)
class PhaseRecord:
    """How one phase of a cycle went.

    Attributes:
        phase: phase name.
        outcome: ``"reached"`` (within tolerance), ``"accepted"`` (stalled, accepted by
            patience) or ``"timeout"`` (abandoned with the cycle).
        reason: why an ``"accepted"`` phase was accepted: ``"stall"`` (the pose stopped
            short and the operator had covered its accept fraction after its corrections),
            ``"reliance"`` (the machine, seen moving by itself, stalled the bucket: the
            operator let it decide) or ``"held"`` (the machine held the pose against the
            operator's pushed lever, harder pushes included); ``""`` for the other outcomes.
        start_time, end_time: s.
        target: the goal as the operator derived it at the phase start (its *own* target).
        final_target: the goal at the phase end (after any reliance drift), shape (4,), rad.
        q_end: perceived joint positions at the phase end, shape (4,), rad.
        tolerance: the per-joint share of the operator's tolerance at the goal
            (:func:`~sc_drake.operators.human.joint_tolerances`), shape (4,), rad.
        corrections: re-planned attempts made.
    """

    phase: str
    outcome: str
    start_time: float
    end_time: float
    target: PhaseTarget
    final_target: np.ndarray
    q_end: np.ndarray
    tolerance: np.ndarray
    corrections: int
    reason: str = ""


@dataclass(frozen=True)
class CycleRecord:
    """One cycle of the task, as the operator lived it.

    Attributes:
        index: cycle number (0-based).
        operator: the operator's name (``SkillParams.name``).
        start_time, end_time: s.
        outcome: ``"completed"`` (all phases done, some perhaps accepted) or ``"timeout"``.
        phases: the phases entered, in order.
    """

    index: int
    operator: str
    start_time: float
    end_time: float
    outcome: str
    phases: tuple[PhaseRecord, ...]

    @property
    def duration(self) -> float:
        """Cycle time, s."""
        return self.end_time - self.start_time

    @property
    def targets(self) -> dict[str, np.ndarray]:
        """The operator's own joint-space target of each phase entered, rad, each shape (4,)."""
        return {p.phase: np.array(p.target.q) for p in self.phases}

    @property
    def dig_tip_z(self) -> float:
        """Intended cutting-edge height at insertion, m (NaN if the cycle never got there)."""
        for p in self.phases:
            if p.phase == "insert":
                return float(p.target.tip[2])
        return float("nan")


#: Columns of :func:`target_rows`, in order.
TARGET_COLUMNS: tuple[str, ...] = (
    ("cycle", "phase", "phase_outcome", "cycle_outcome", "start_time", "end_time")
    + tuple(f"target_{n}" for n in JOINT_NAMES)
    + tuple(f"final_{n}" for n in JOINT_NAMES)
    + ("tip_x", "tip_y", "tip_z", "bucket_pitch", "surface_z", "reachable", "corrections")
)


def target_rows(records: list[CycleRecord] | tuple[CycleRecord, ...]) -> list[dict]:
    """The operator's own targets as table rows (ground truth for scoring identification).

    One row per phase entered, in time order, with the columns :data:`TARGET_COLUMNS`:
    cycle index, phase name, phase and cycle outcomes, phase start/end times (s), the own
    joint-space target ``target_<joint>`` (rad, as derived at the phase start), the goal at the
    phase end ``final_<joint>`` (rad, after any reliance drift), the intended cutting-edge
    position ``tip_*`` (m), bucket pitch (rad), the perceived surface height (m, NaN for goals
    that do not follow the terrain), whether the goal was reachable, and the corrections made.
    """
    rows = []
    for r in records:
        for p in r.phases:
            row: dict = {
                "cycle": r.index,
                "phase": p.phase,
                "phase_outcome": p.outcome,
                "cycle_outcome": r.outcome,
                "start_time": p.start_time,
                "end_time": p.end_time,
            }
            row.update(
                {f"target_{n}": float(v) for n, v in zip(JOINT_NAMES, p.target.q, strict=True)}
            )
            row.update(
                {f"final_{n}": float(v) for n, v in zip(JOINT_NAMES, p.final_target, strict=True)}
            )
            row.update(
                tip_x=float(p.target.tip[0]),
                tip_y=float(p.target.tip[1]),
                tip_z=float(p.target.tip[2]),
                bucket_pitch=p.target.pitch,
                surface_z=p.target.surface_z,
                reachable=p.target.reachable,
                corrections=p.corrections,
            )
            rows.append(row)
    return rows
