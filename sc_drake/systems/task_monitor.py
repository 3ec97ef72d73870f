"""``TaskMonitor`` LeafSystem: cycles and dirt per cycle from observation (see
:mod:`sc_drake.task.monitor`).

Inputs ``state`` (8) and ``truck_load`` (1, m³). Outputs (from state): ``cycle`` (1, cycles
finished), ``last_cycle_time`` (1, s), ``last_cycle_dirt`` (1, kg). The per-cycle table comes
from :func:`sc_drake.task.monitor.score_log` on the logged swing and truck load — the same code
scores simulated and human runs.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from sc_drake.machine.conventions import NUM_JOINTS, SWING
from sc_drake.systems.ports import eval_finite
from sc_drake.task.monitor import MonitorParams, initial_monitor_state, monitor_step


class TaskMonitor(LeafSystem):
    """Counts trenching + truck-loading cycles at the control period.

    Discrete state: ``[t_start, load_start, out, initialised]`` (the :func:`monitor_step`
    state but its count) and one group per output, ``cycles``, ``last_time`` and
    ``last_dirt_kg``, which are the output ports (C++ state output ports: no Python call per
    evaluation).
    """

    def __init__(self, params: MonitorParams | None = None, period: float = 0.01) -> None:
        super().__init__()
        self.params = params or MonitorParams()
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._load_port = self.DeclareVectorInputPort("truck_load", 1)
        self._x = self.DeclareDiscreteState(4)  # [t_start, load_start, out, initialised]
        self._cycles = self.DeclareDiscreteState(1)
        self._last_time = self.DeclareDiscreteState(1)
        self._last_dirt = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("cycle", self._cycles)
        self.DeclareStateOutputPort("last_cycle_time", self._last_time)
        self.DeclareStateOutputPort("last_cycle_dirt", self._last_dirt)

    def _update(self, context, discrete_state) -> None:
        xd = context.get_discrete_state()
        t_start, load_start, out, initialised = xd.value(self._x).tolist()
        done = float(xd.value(self._cycles)[0])
        load = float(eval_finite(self, self._load_port, context)[0])
        swing = float(eval_finite(self, self._state_port, context)[SWING])
        state = (t_start, load_start, out, done) if initialised else initial_monitor_state(load)
        new, result = monitor_step(state, context.get_time(), swing, load, self.params)
        if new is state and initialised:
            return  # nothing changed: the update's copy of the state holds the previous values
        discrete_state.set_value(self._x, np.array([*new[:3], 1.0]))
        discrete_state.set_value(self._cycles, np.array([new[3]]))
        if result is not None:
            discrete_state.set_value(self._last_time, np.array([result.cycle_time]))
            discrete_state.set_value(self._last_dirt, np.array([result.dirt_kg]))
