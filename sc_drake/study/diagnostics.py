"""Per-cycle mechanism diagnostics of a trial: why a stage moved the sand it moved (pure numpy).

For each operator cycle of a trial:

- ``floor_insert_z``: the trench surface at the insertion point (the dig line's far end) when
  the cycle began, averaged over the bucket's width, m; ``floor_min_z``: the lowest surface
  along the dig line then, m;
- ``insert_subgoal_z`` / ``scoop_subgoal_z``: the cutting-edge height, by forward kinematics,
  of the insertion and scoop subgoals in force when the cycle began (the adjusted ones in
  bsc_sa), m; ``nominal_insert_z`` / ``nominal_scoop_z``: the same for the identified
  (nominal) subgoals, m (NaN in manual); ``scoop_stick_shift`` / ``scoop_bucket_shift``: how
  far the scoop subgoal in force has moved from its nominal on the stick and the bucket, rad
  (positive: curled further in; the paper's Fig. 15 "curl its forearm much more"; NaN in
  manual);
- ``intended_insert_z``: the cutting-edge height the operator aimed for when it began its
  insertion (its own judgement of the surface minus its cut depth), m; ``relied_insert_z``: the
  goal it pursued when the insertion ended (after any reliance on the machine), m;
- ``achieved_cut_z``: the lowest cutting-edge height reached during the insertion and the
  scoop, m;
- ``mean_p_dig``: the mean blending weight p* during the insertion and the scoop (NaN in
  manual).

Which subgoals are the insertion and the scoop subgoals is read off the demonstration: the
subgoal nearest (range-normalised joint distance) to the skilled operator's mean target of the
phase (:func:`phase_subgoals`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sc_drake.machine.cylinders import JOINT_RANGE
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.plan import PHASES

_INSERT = PHASES.index("insert")
_SCOOP = PHASES.index("scoop")


@dataclass(frozen=True)
class CycleDiagnostics:
    """One cycle's diagnostics (see the module docstring; heights in m, world frame)."""

    cycle: int
    outcome: str
    floor_insert_z: float
    floor_min_z: float
    insert_subgoal_z: float
    scoop_subgoal_z: float
    nominal_insert_z: float
    nominal_scoop_z: float
    scoop_stick_shift: float
    scoop_bucket_shift: float
    intended_insert_z: float
    relied_insert_z: float
    achieved_cut_z: float
    mean_p_dig: float

    def as_dict(self) -> dict:
        return asdict(self)


def phase_subgoals(demo_records, subgoals: np.ndarray) -> dict[str, int]:
    """Index of the subgoal that stands for each phase of the demonstration.

    Args:
        demo_records: the skilled operator's cycle records (each with per-phase targets).
        subgoals: identified subgoals, (K, 4) rad.

    Returns:
        phase name → index of the subgoal nearest to the mean target of that phase
        (range-normalised distance), for every phase the demonstration entered.
    """
    sg = np.asarray(subgoals, dtype=float)
    if sg.ndim != 2 or sg.shape[1] != 4 or sg.shape[0] == 0:
        raise ValueError(f"subgoals must have shape (K, 4) with K >= 1, got {sg.shape}")
    out: dict[str, int] = {}
    for phase in PHASES:
        qs = [rec.targets[phase] for rec in demo_records if phase in rec.targets]
        if not qs:
            continue
        mean = np.mean(np.asarray(qs, dtype=float), axis=0)
        d = np.linalg.norm((sg - mean) / JOINT_RANGE, axis=1)
        out[phase] = int(np.argmin(d))
    return out


def _edge_z(q) -> float:
    return float(forward_kinematics(np.asarray(q, dtype=float)).bucket_tip[2])


def cycle_diagnostics(
    logs: dict,
    operator_cycles,
    snapshots,
    roles: dict[str, int] | None,
    nominal: np.ndarray | None,
) -> list[CycleDiagnostics]:
    """Diagnostics of every cycle the operator entered in a trial.

    Args:
        logs: the trial's logs (``state``, ``operator_phase``, ``operator_cycle``, and
            ``blend_weight`` when assisted), name → (t (N,), values (N, n)).
        operator_cycles: the operator's cycle records.
        snapshots: the trial's :class:`~sc_drake.sim.runs.CycleSnapshot` list.
        roles: phase → subgoal index (:func:`phase_subgoals`), None in manual.
        nominal: the nominal subgoals, (K, 4) rad, None in manual.
    """
    _, x = logs["state"]
    _, phase = logs["operator_phase"]
    _, cyc = logs["operator_cycle"]
    n = min(len(x), len(phase), len(cyc))
    tips_z = forward_kinematics(x[:n, :4]).bucket_tip[:, 2]
    phase = phase[:n, 0].astype(int)
    cyc = cyc[:n, 0].astype(int)
    p = logs["blend_weight"][1][:n, 0] if "blend_weight" in logs else None
    snaps = {s.cycle: s for s in snapshots}
    nan = float("nan")
    out = []
    for rec in operator_cycles:
        dig = (cyc == rec.index) & ((phase == _INSERT) | (phase == _SCOOP))
        snap = snaps.get(rec.index)
        ins = next((ph for ph in rec.phases if ph.phase == "insert"), None)
        sub_ins = sub_scoop = nom_ins = nom_scoop = stick = bucket = nan
        if roles is not None and snap is not None and snap.subgoals is not None:
            if "insert" in roles:
                sub_ins = _edge_z(snap.subgoals[roles["insert"]])
                nom_ins = _edge_z(nominal[roles["insert"]])
            if "scoop" in roles:
                sub_scoop = _edge_z(snap.subgoals[roles["scoop"]])
                nom_scoop = _edge_z(nominal[roles["scoop"]])
                shift = snap.subgoals[roles["scoop"]] - nominal[roles["scoop"]]
                stick, bucket = float(shift[2]), float(shift[3])
        out.append(
            CycleDiagnostics(
                cycle=rec.index,
                outcome=rec.outcome,
                floor_insert_z=nan if snap is None else float(snap.dig_line_z[-1]),
                floor_min_z=nan if snap is None else float(np.min(snap.dig_line_z)),
                insert_subgoal_z=sub_ins,
                scoop_subgoal_z=sub_scoop,
                nominal_insert_z=nom_ins,
                nominal_scoop_z=nom_scoop,
                scoop_stick_shift=stick,
                scoop_bucket_shift=bucket,
                intended_insert_z=nan if ins is None else float(ins.target.tip[2]),
                relied_insert_z=nan if ins is None else _edge_z(ins.final_target),
                achieved_cut_z=float(np.min(tips_z[dig])) if np.any(dig) else nan,
                mean_p_dig=(float(np.mean(p[dig])) if p is not None and np.any(dig) else nan),
            )
        )
    return out


#: What became of an operator's cycle (:func:`cycle_fates`).
FATES: tuple[str, ...] = ("scored", "unscored", "timeout")


@dataclass(frozen=True)
class CycleFate:
    """What became of one operator cycle, as the task monitor scores it.

    Attributes:
        cycle: the operator's cycle index (0-based).
        fate: ``"scored"`` (completed, and the monitor counted it: the arm swung past the truck
            side and back over the trench within it), ``"unscored"`` (completed, but the
            monitor did not count it) or ``"timeout"`` (the operator abandoned it).
        reason: for ``"unscored"``, the monitor's reason: ``"no_truck_swing"`` (the swing never
            reached ``truck_swing``) or ``"no_return_swing"`` (it reached the truck side but
            did not come back below ``return_swing`` before the cycle ended); for
            ``"timeout"``, the phase that timed out; ``""`` for ``"scored"``.
        max_swing: the largest swing angle in the cycle, rad.
        accepted: phases accepted, per reason (``"stall"``, ``"reliance"``, ``"held"``), over
            the cycle.
    """

    cycle: int
    fate: str
    reason: str
    max_swing: float
    accepted: dict

    def as_dict(self) -> dict:
        return asdict(self)


def monitor_episodes(
    t: np.ndarray, swing: np.ndarray, truck_swing: float, return_swing: float
) -> list[tuple[float, float]]:
    """The task monitor's cycles as ``(out, end)`` times, s: ``out`` the first tick at or
    past ``truck_swing`` after the previous end, ``end`` the first tick after it at or below
    ``return_swing`` (inf: the arm never came back). The rule of :mod:`sc_drake.task.monitor`.
    """
    t = np.asarray(t, float).reshape(-1)
    swing = np.asarray(swing, float).reshape(-1)
    n = min(len(t), len(swing))
    out_at = None
    episodes = []
    for ti, si in zip(t[:n].tolist(), swing[:n].tolist(), strict=True):
        if si >= truck_swing:
            if out_at is None:
                out_at = ti
        elif out_at is not None and si <= return_swing:
            episodes.append((out_at, ti))
            out_at = None
    if out_at is not None:
        episodes.append((out_at, float("inf")))
    return episodes


def monitor_cycle_index(
    t: np.ndarray,
    swing: np.ndarray,
    operator_cycles,
    truck_swing: float,
    return_swing: float,
) -> list[int]:
    """Per cycle the task monitor counted (each ended episode of :func:`monitor_episodes`, in
    order), the index of the operator cycle in which it began (-1: in none of them).

    A cycle the operator abandoned (a timeout) has no monitor cycle, so the monitor's n-th
    cycle is not always the operator's n-th: this index places each scored cycle in its own
    group of the protocol (cycles 1–3, 4–6, 7–9).

    Args:
        t, swing: log times (N,) s and swing angles (N,) rad.
        operator_cycles: the operator's :class:`~sc_drake.operators.records.CycleRecord` list.
        truck_swing, return_swing: the monitor's thresholds, rad.
    """
    episodes = monitor_episodes(t, swing, truck_swing, return_swing)
    out = []
    for start, end in episodes:
        if not np.isfinite(end):
            continue
        owner = [r.index for r in operator_cycles if r.start_time <= start <= r.end_time]
        out.append(int(owner[0]) if owner else -1)
    return out


def cycle_fates(
    t: np.ndarray,
    swing: np.ndarray,
    operator_cycles,
    truck_swing: float,
    return_swing: float,
) -> list[CycleFate]:
    """Per operator cycle, whether the task monitor scored it, and why not.

    The monitor (:mod:`sc_drake.task.monitor`) counts a cycle each time the arm, having swung
    out to ``swing >= truck_swing``, comes back to ``swing <= return_swing``
    (:func:`monitor_episodes`). A completed operator cycle is scored when such an episode
    begins within it and ends (within it or later: an arm carried back over the trench only
    in the next cycle still counts); it is ``no_truck_swing`` when no episode begins within it,
    and ``no_return_swing`` when its episode never ends.

    Args:
        t: log times, (N,) s.
        swing: swing angle at those times, (N,) rad.
        operator_cycles: the operator's :class:`~sc_drake.operators.records.CycleRecord` list.
        truck_swing, return_swing: the monitor's thresholds, rad.

    Returns:
        one :class:`CycleFate` per operator cycle, in order.
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    swing = np.asarray(swing, dtype=float).reshape(-1)
    n = min(len(t), len(swing))
    t, swing = t[:n], swing[:n]
    episodes = monitor_episodes(t, swing, truck_swing, return_swing)
    out = []
    for rec in operator_cycles:
        inside = (t >= rec.start_time) & (t <= rec.end_time)
        max_swing = float(swing[inside].max()) if inside.any() else float("nan")
        accepted: dict[str, int] = {}
        for p in rec.phases:
            if p.outcome == "accepted":
                key = p.reason or "stall"
                accepted[key] = accepted.get(key, 0) + 1
        mine = [e for e in episodes if rec.start_time <= e[0] <= rec.end_time]
        if rec.outcome == "timeout":
            last = rec.phases[-1].phase if rec.phases else ""
            fate, reason = "timeout", last
        elif not mine:
            fate, reason = "unscored", "no_truck_swing"
        elif not np.isfinite(mine[0][1]):
            fate, reason = "unscored", "no_return_swing"
        else:
            fate, reason = "scored", ""
        out.append(CycleFate(rec.index, fate, reason, max_swing, accepted))
    return out
