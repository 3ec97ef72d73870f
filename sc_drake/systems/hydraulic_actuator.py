"""``HydraulicActuator`` LeafSystem: a thin adapter over
:class:`sc_drake.machine.hydraulics.HydraulicModel`.

Ports:

- input ``valve_command`` (4): normalised valve commands in [-1, 1] (clipped; NaN or a wrong
  size raises ``ValueError`` naming the port).
- output ``desired_state`` (8): ``[q_ref (4) rad, dq_ref (4) rad/s]`` for the plant's
  PD-controlled actuators (``MultibodyPlant.get_desired_state_input_port``).
- output ``cylinder_lengths`` (3): boom, stick, bucket cylinder pin-to-pin lengths, m.
- output ``flows`` (4): function flows after pump sharing, m³/s.

State: discrete ``[spool (4), q_end (4), dq_ref (4), t_k (1)]``, updated every
``h = params.period`` s. ``q_end`` is the reference at the end of the current period; between
updates the ``desired_state`` output interpolates the reference linearly,
``q_ref(t) = q_end - dq_ref · (t_k + h - t)``, so the plant, which steps several times per
period, tracks a continuous ramp rather than a staircase. All outputs are computed from state
and time only (no direct feedthrough), so the actuator breaks algebraic loops in the closed
loop.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.cylinders import CYLINDERS
from sc_drake.machine.hydraulics import HydraulicModel, HydraulicParams


class HydraulicActuator(LeafSystem):
    """Valve commands → position/velocity reference of the four joints (see module docstring)."""

    def __init__(
        self,
        params: HydraulicParams = HydraulicParams(),
        initial_q: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self.model = HydraulicModel(params)
        self.params = params
        n = NUM_JOINTS
        x0 = np.zeros(3 * n + 1)
        if initial_q is not None:
            x0[n : 2 * n] = np.clip(
                np.asarray(initial_q, float), self.model.lower, self.model.upper
            )
        self._h = params.period
        self._state_index = self.DeclareDiscreteState(x0)
        self._command_port = self.DeclareVectorInputPort("valve_command", n)
        self.DeclarePeriodicDiscreteUpdateEvent(params.period, 0.0, self._update)
        ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort(
            "desired_state",
            2 * n,
            self._calc_desired,
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket()},
        )
        self.DeclareVectorOutputPort(
            "cylinder_lengths", 3, self._calc_lengths, prerequisites_of_calc=ticket
        )
        self.DeclareVectorOutputPort("flows", n, self._calc_flows, prerequisites_of_calc=ticket)

    def _update(self, context, discrete_state) -> None:
        x = context.get_discrete_state_vector().value().tolist()
        n = NUM_JOINTS
        try:
            spool, q_ref, rate = self.model._step(
                x[:n], x[n : 2 * n], self._command_port.Eval(context)
            )
        except ValueError as err:
            raise ValueError(f"HydraulicActuator input port 'valve_command': {err}") from None
        discrete_state.get_mutable_vector(self._state_index).get_mutable_value()[:] = (
            spool + q_ref + rate + [context.get_time()]
        )

    def _calc_desired(self, context, output: BasicVector) -> None:
        # evaluated at every plant step: plain floats and few binding calls (their per-call
        # cost dominates here)
        x = context.get_discrete_state_vector().value().tolist()
        remaining = x[12] + self._h - context.get_time()
        if remaining < 0.0:  # before the first update, or a context set by hand
            remaining = 0.0
        # x[4:12] = [q_end, rate]; the reference now is q_end - rate * remaining
        q0, q1, q2, q3, r0, r1, r2, r3 = x[4:12]
        output.get_mutable_value()[:] = (
            q0 - r0 * remaining,
            q1 - r1 * remaining,
            q2 - r2 * remaining,
            q3 - r3 * remaining,
            r0,
            r1,
            r2,
            r3,
        )

    def _calc_lengths(self, context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._state_index).get_value()
        q = x[NUM_JOINTS : 2 * NUM_JOINTS]
        output.SetFromVector([float(c.length(q[i])) for i, c in enumerate(CYLINDERS) if c])

    def reference(self, context) -> np.ndarray:
        """The reference pose at the end of the current period, rad, (4,)."""
        x = context.get_discrete_state(self._state_index).get_value()
        return x[NUM_JOINTS : 2 * NUM_JOINTS].copy()

    def _calc_flows(self, context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._state_index).get_value()
        output.SetFromVector(self.model.flows(x[:NUM_JOINTS]))
