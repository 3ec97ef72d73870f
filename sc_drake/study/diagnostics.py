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


def cycle_fates(
    t: np.ndarray,
    swing: np.ndarray,
    operator_cycles,
    monitor_ends,
    truck_swing: float,
) -> list[CycleFate]:
    """Per operator cycle, whether the task monitor scored it, and why not.

    The monitor (:mod:`sc_drake.task.monitor`) ends a cycle when the arm, having swung out to
    ``swing >= truck_swing``, comes back to ``swing <= return_swing``. A completed operator
    cycle is scored by the first monitor cycle end after its first swing past
    ``truck_swing`` and before the next operator cycle's first one (each end scores one
    cycle).

    Args:
        t: log times, (N,) s.
        swing: swing angle at those times, (N,) rad.
        operator_cycles: the operator's :class:`~sc_drake.operators.records.CycleRecord` list.
        monitor_ends: end times of the cycles the monitor scored, s, in order.
        truck_swing: the monitor's truck-side threshold, rad.

    Returns:
        one :class:`CycleFate` per operator cycle, in order.
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    swing = np.asarray(swing, dtype=float).reshape(-1)
    n = min(len(t), len(swing))
    t, swing = t[:n], swing[:n]
    ends = sorted(float(e) for e in monitor_ends)
    outs = []  # first time past the truck side in each operator cycle (inf: never)
    maxima = []
    for rec in operator_cycles:
        inside = (t >= rec.start_time) & (t <= rec.end_time)
        s, ts = swing[inside], t[inside]
        maxima.append(float(s.max()) if s.size else float("nan"))
        at = np.flatnonzero(s >= truck_swing)
        outs.append(float(ts[at[0]]) if at.size else float("inf"))
    out = []
    used = 0  # monitor ends claimed so far (they are claimed in order)
    for k, rec in enumerate(operator_cycles):
        accepted: dict[str, int] = {}
        for p in rec.phases:
            if p.outcome == "accepted":
                key = p.reason or "stall"
                accepted[key] = accepted.get(key, 0) + 1
        later = [o for o in outs[k + 1 :] if np.isfinite(o)]
        horizon = later[0] if later else float("inf")
        claim = None
        if np.isfinite(outs[k]):
            while used < len(ends) and ends[used] < outs[k]:
                used += 1
            if used < len(ends) and ends[used] <= horizon:
                claim = used
                used += 1
        if rec.outcome == "timeout":
            last = rec.phases[-1].phase if rec.phases else ""
            out.append(CycleFate(rec.index, "timeout", last, maxima[k], accepted))
        elif not np.isfinite(outs[k]):
            out.append(CycleFate(rec.index, "unscored", "no_truck_swing", maxima[k], accepted))
        elif claim is None:
            out.append(CycleFate(rec.index, "unscored", "no_return_swing", maxima[k], accepted))
        else:
            out.append(CycleFate(rec.index, "scored", "", maxima[k], accepted))
    return out
