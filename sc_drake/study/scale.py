"""Where each cycle's sand goes: the absolute-scale analysis of a trial (pure numpy).

The paper's novices move 3.78 lb of sand per 3 manual cycles (0.57 kg a cycle). Whether the
simulated novices can reach that scale depends on four things, which this module measures
per operator cycle from a trial's logs:

- **cut depth**: how far below the trench surface at the insertion point the cutting edge
  went during the insertion and the scoop, m;
- **bucket fill**: the most soil the bucket held during the cycle, m³, and as a fraction of the
  heaped capacity (:attr:`sc_drake.soil.SoilParams.capacity`);
- **spill**: soil lost between the cut and the truck during the cycle, m³;
- **delivered**: soil added to the truck during the cycle, m³.

A cycle that fills the bucket but spills on the way is limited by the carry, one that cuts
shallow and fills little by the cut depth, and one that fills the bucket to its heaped
capacity by the bucket itself. ``fill + spill`` bounds what the cycle could deliver; the
capacity bounds the fill.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.plan import PHASES

_DIG = (PHASES.index("insert"), PHASES.index("scoop"))


@dataclass(frozen=True)
class CycleMassBalance:
    """One operator cycle's sand budget (volumes in m³, heights in m, masses in kg).

    Attributes:
        cycle: the operator's cycle index (0-based).
        outcome: ``completed`` or ``timeout``.
        cut_depth: trench surface at the insertion point when the cycle began minus the
            lowest cutting-edge height during insertion and scoop, m (NaN without a snapshot).
        peak_fill: the most soil in the bucket during the cycle, m³.
        fill_fraction: ``peak_fill`` / the bucket's heaped capacity.
        spilled: soil spilled during the cycle, m³.
        delivered: soil added to the truck during the cycle, m³.
        delivered_kg: ``delivered`` times the bulk density, kg.
    """

    cycle: int
    outcome: str
    cut_depth: float
    peak_fill: float
    fill_fraction: float
    spilled: float
    delivered: float
    delivered_kg: float

    def as_dict(self) -> dict:
        return asdict(self)


def cycle_mass_balance(
    logs: dict,
    operator_cycles,
    snapshots,
    capacity: float,
    bulk_density: float,
) -> list[CycleMassBalance]:
    """The sand budget of every cycle the operator entered.

    Args:
        logs: a trial's logs, name → (t (N,), values (N, n)); reads ``state``,
            ``operator_phase``, ``operator_cycle``, ``bucket_load``, ``truck_load`` and
            ``spilled`` (volumes in m³).
        operator_cycles: the operator's cycle records (``index``, ``outcome``).
        snapshots: the trial's cycle snapshots (``cycle``, ``dig_line_z`` (M,) m).
        capacity: the bucket's heaped capacity, m³ (> 0).
        bulk_density: kg/m³ (> 0).

    Raises:
        ValueError: for a missing log, or a non-positive capacity or density.
    """
    if not (capacity > 0 and bulk_density > 0):
        raise ValueError(f"capacity and bulk_density must be > 0, got {capacity}, {bulk_density}")
    need = ("state", "operator_phase", "operator_cycle", "bucket_load", "truck_load", "spilled")
    missing = [k for k in need if k not in logs]
    if missing:
        raise ValueError(f"the trial's logs lack {missing}")
    n = min(len(logs[k][1]) for k in need)
    x = logs["state"][1][:n]
    phase = logs["operator_phase"][1][:n, 0].astype(int)
    cyc = logs["operator_cycle"][1][:n, 0].astype(int)
    bucket = logs["bucket_load"][1][:n, 0]
    truck = logs["truck_load"][1][:n, 0]
    spill = logs["spilled"][1][:n, 0]
    tip_z = forward_kinematics(x[:, :4]).bucket_tip[:, 2]
    snaps = {s.cycle: s for s in snapshots}
    out = []
    for rec in operator_cycles:
        rows = np.flatnonzero(cyc == rec.index)
        if rows.size == 0:
            continue
        first, last = rows[0], rows[-1]
        before = max(first - 1, 0)
        dig = rows[np.isin(phase[rows], _DIG)]
        snap = snaps.get(rec.index)
        depth = float("nan")
        if snap is not None and dig.size:
            depth = float(snap.dig_line_z[-1] - np.min(tip_z[dig]))
        peak = float(np.max(bucket[rows]))
        delivered = float(truck[last] - truck[before])
        out.append(
            CycleMassBalance(
                cycle=int(rec.index),
                outcome=str(rec.outcome),
                cut_depth=depth,
                peak_fill=peak,
                fill_fraction=peak / capacity,
                spilled=float(spill[last] - spill[before]),
                delivered=delivered,
                delivered_kg=delivered * bulk_density,
            )
        )
    return out


#: The per-cycle budget fields summarised by :func:`stage_scale`.
SCALE_FIELDS: tuple[str, ...] = (
    "cut_depth",
    "fill_fraction",
    "peak_fill",
    "spilled",
    "delivered",
    "delivered_kg",
)


def stage_scale(diagnostics_per_operator: list[list[dict]], cycles: tuple[int, int]) -> dict:
    """Mean sand budget of one arm over operators and the cycles ``cycles`` (1-based, inclusive).

    Args:
        diagnostics_per_operator: per operator, the arm's per-cycle diagnostics dicts (with the
            :class:`CycleMassBalance` fields merged in, as the study stores them).
        cycles: first and last cycle, 1-based.

    Returns:
        field → mean over every (operator, cycle) that has the field and a finite value, plus
        ``n`` (the number of cycles averaged). Fields with no value are NaN.
    """
    a, b = cycles
    if not 1 <= a <= b:
        raise ValueError(f"cycles must be 1 <= first <= last, got {cycles}")
    vals: dict[str, list[float]] = {k: [] for k in SCALE_FIELDS}
    n = 0
    for rows in diagnostics_per_operator:
        for row in rows:
            if not a - 1 <= int(row["cycle"]) <= b - 1 or "delivered" not in row:
                continue
            n += 1
            for k in SCALE_FIELDS:
                v = float(row.get(k, float("nan")))
                if np.isfinite(v):
                    vals[k].append(v)
    out = {k: float(np.mean(v)) if v else float("nan") for k, v in vals.items()}
    out["n"] = n
    return out
