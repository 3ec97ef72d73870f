"""``TaskMonitor`` LeafSystem: cycles and dirt per cycle from observation (see
:mod:`sc_drake.monitor`).

Inputs ``state`` (8) and ``truck_load`` (1, m³). Outputs (from state): ``cycle`` (1, cycles
finished), ``last_cycle_time`` (1, s), ``last_cycle_dirt`` (1, kg). The per-cycle table comes
from :func:`sc_drake.monitor.score_log` on the logged swing and truck load — the same code
scores simulated and human runs.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from sc_drake.conventions import NUM_JOINTS, SWING
from sc_drake.monitor import MonitorParams, initial_monitor_state, monitor_step


class TaskMonitor(LeafSystem):
    """Counts trenching + truck-loading cycles at the control period."""

    def __init__(self, params: MonitorParams | None = None, period: float = 0.01) -> None:
        super().__init__()
        self.params = params or MonitorParams()
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._load_port = self.DeclareVectorInputPort("truck_load", 1)
        # [t_start, load_start, out, cycles, last_time, last_dirt_kg, initialised]
        self._x = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort(
            "cycle", 1, lambda c, o: o.SetAtIndex(0, self._get(c)[3]), ticket
        )
        self.DeclareVectorOutputPort(
            "last_cycle_time", 1, lambda c, o: o.SetAtIndex(0, self._get(c)[4]), ticket
        )
        self.DeclareVectorOutputPort(
            "last_cycle_dirt", 1, lambda c, o: o.SetAtIndex(0, self._get(c)[5]), ticket
        )

    def _get(self, context) -> np.ndarray:
        return context.get_discrete_state(self._x).get_value()

    def _update(self, context, discrete_state) -> None:
        x = self._get(context).copy()
        load = float(self._load_port.Eval(context)[0])
        swing = float(self._state_port.Eval(context)[SWING])
        state = tuple(x[:4]) if x[6] else initial_monitor_state(load)
        state, result = monitor_step(state, context.get_time(), swing, load, self.params)
        x[:4] = state
        x[6] = 1.0
        if result is not None:
            x[4], x[5] = result.cycle_time, result.dirt_kg
        discrete_state.get_mutable_vector(self._x).SetFromVector(x)
