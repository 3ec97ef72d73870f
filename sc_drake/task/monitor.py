"""Task monitoring from observation (pure python): cycles, cycle times, dirt per cycle.

A trenching + truck-loading **cycle** is counted from what anyone watching the machine sees,
so that simulated operators and people at the controls are scored by the same code: a cycle
ends when the arm, having swung out to the truck side (``swing >= truck_swing``), swings back
over the trench (``swing <= return_swing``). The first cycle starts at t = 0; each later one
where the previous ended. The **dirt** of a cycle is the increase of the truck's load
(m³ → kg by the bulk density) between its start and its end — dirt that is spilled or dropped
outside the truck is not counted, as on the paper's scale (§VI-B: "the amount of sand loaded
into the truck is weighed").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import require_positive
from sc_drake.machine.conventions import LB_PER_KG, SAND_BULK_DENSITY


@dataclass(frozen=True)
class MonitorParams:
    """Cycle detection thresholds.

    Attributes:
        truck_swing: swing angle beyond which the arm is over the truck side, rad (the truck
            is at ≈ +pi/2; 1.0 rad is well past the trench's edge).
        return_swing: swing angle below which the arm is back over the trench, rad.
        bulk_density: dirt bulk density, kg/m³.
    """

    truck_swing: float = 1.0
    return_swing: float = 0.35
    bulk_density: float = SAND_BULK_DENSITY

    def __post_init__(self) -> None:
        if not self.return_swing < self.truck_swing:
            raise ValueError("MonitorParams.return_swing must be < truck_swing")
        require_positive(self, "bulk_density")


@dataclass(frozen=True)
class CycleResult:
    """One finished cycle: index (1-based), start and end time (s), dirt (m³, kg, lb)."""

    index: int
    t_start: float
    t_end: float
    dirt_m3: float
    dirt_kg: float

    @property
    def cycle_time(self) -> float:
        return self.t_end - self.t_start

    @property
    def dirt_lb(self) -> float:
        return self.dirt_kg * LB_PER_KG


#: Monitor state: (t_start s, load_start m³, out over the truck side 0/1, cycles done).
MonitorState = tuple[float, float, float, float]


def initial_monitor_state(truck_load: float = 0.0) -> MonitorState:
    return (0.0, float(truck_load), 0.0, 0.0)


def monitor_step(
    state: MonitorState, t: float, swing: float, truck_load: float, params: MonitorParams
) -> tuple[MonitorState, CycleResult | None]:
    """One observation: the new monitor state and the cycle that just ended, if any.

    Raises:
        ValueError: a non-finite input.
    """
    if not (math.isfinite(t) and math.isfinite(swing) and math.isfinite(truck_load)):
        raise ValueError(f"TaskMonitor: non-finite input t={t}, swing={swing}, load={truck_load}")
    t_start, load_start, out, done = state
    if swing >= params.truck_swing:
        return (t_start, load_start, 1.0, done), None
    if out and swing <= params.return_swing:
        dirt = max(truck_load - load_start, 0.0)
        result = CycleResult(int(done) + 1, t_start, t, dirt, dirt * params.bulk_density)
        return (t, truck_load, 0.0, done + 1.0), result
    return state, None


def score_log(
    t: np.ndarray, swing: np.ndarray, truck_load: np.ndarray, params: MonitorParams | None = None
) -> list[CycleResult]:
    """Cycles of a whole log: t (N,) s, increasing; swing (N,) rad; truck_load (N,) m³.

    Raises:
        ValueError: mismatched lengths, an empty log, non-finite values or time that does not
            increase.
    """
    params = params or MonitorParams()
    t = np.asarray(t, float)
    swing = np.asarray(swing, float)
    truck_load = np.asarray(truck_load, float)
    if not (t.shape == swing.shape == truck_load.shape) or t.ndim != 1 or t.size == 0:
        raise ValueError("score_log: t, swing and truck_load must be equal-length, non-empty 1-D")
    if np.any(np.diff(t) <= 0):
        raise ValueError("score_log: time must increase strictly")
    state = initial_monitor_state(float(truck_load[0]))
    cycles = []
    for ti, si, li in zip(t, swing, truck_load, strict=True):
        state, result = monitor_step(state, float(ti), float(si), float(li), params)
        if result is not None:
            cycles.append(result)
    return cycles
