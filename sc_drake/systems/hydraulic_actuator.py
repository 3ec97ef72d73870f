"""``HydraulicActuator`` LeafSystem: a thin adapter over
:class:`sc_drake.machine.hydraulics.HydraulicModel`, and the C++ hold that turns its reference
into the plant's desired state between updates.

``HydraulicActuator`` ports:

- input ``valve_command`` (4): normalised valve commands in [-1, 1] (clipped; NaN or a wrong
  size raises ``ValueError`` naming the port).
- output ``reference`` (4): the position reference at the end of the current period, rad.
- output ``rate`` (4): the reference's rate over the current period, rad/s.
- output ``cylinder_lengths`` (3): boom, stick, bucket cylinder pin-to-pin lengths, m.
- output ``flows`` (4): function flows after pump sharing, m³/s.

State: three discrete groups ``spool (4)``, ``reference (4)`` and ``rate (4)``, updated every
``h = params.period`` s (offset 0). ``reference`` and ``rate`` are Drake state output ports
(no Python call per evaluation); every output is computed from state only (no direct
feedthrough), so the actuator breaks algebraic loops in the closed loop.

**Between updates** (:func:`reference_hold`). The plant steps several times per period
(``h / plant_step`` times), and its PD-controlled actuators track
``desired_state = [q_ref(t) (4) rad, dq_ref (4) rad/s]``. ``q_ref`` ramps linearly from the
previous period's end reference to this period's, at the period's rate, so the plant tracks a
continuous ramp rather than a staircase. The ramp is a discrete Drake ``AffineSystem`` at the
plant's step (C++, nothing in Python per plant step):

    z[n+1] = z[n] + Δ · r[n],     q_ref[n] = z[n] + Δ · r[n],     dq_ref[n] = r[n],

with Δ the plant step and r the actuator's ``rate`` output. At a plant step inside period k,
r is that period's rate, so after j steps ``q_ref = q_end,k-1 + j Δ r_k`` and at the period's
end ``q_ref = q_end,k``, the actuator's reference (equal up to rounding: the hold sums h/Δ
increments where the actuator adds ``r h``; the difference is at the level of 1e-16 rad per
period and does not grow beyond rounding).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import AffineSystem

from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.cylinders import CYLINDERS
from sc_drake.machine.hydraulics import HydraulicModel, HydraulicParams
from sc_drake.systems.ports import eval_finite_values


class HydraulicActuator(LeafSystem):
    """Valve commands → position reference and rate of the four joints (module docstring)."""

    def __init__(
        self,
        params: HydraulicParams = HydraulicParams(),
        initial_q: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self.model = HydraulicModel(params)
        self.params = params
        n = NUM_JOINTS
        q0 = self.initial_reference(initial_q)
        self._spool_group = self.DeclareDiscreteState(n)
        self._reference_group = self.DeclareDiscreteState(q0)
        self._rate_group = self.DeclareDiscreteState(n)
        self._command_port = self.DeclareVectorInputPort("valve_command", n)
        self.DeclarePeriodicDiscreteUpdateEvent(params.period, 0.0, self._update)
        self.DeclareStateOutputPort("reference", self._reference_group)
        self.DeclareStateOutputPort("rate", self._rate_group)
        ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort(
            "cylinder_lengths", 3, self._calc_lengths, prerequisites_of_calc=ticket
        )
        self.DeclareVectorOutputPort("flows", n, self._calc_flows, prerequisites_of_calc=ticket)

    def initial_reference(self, initial_q: np.ndarray | None) -> np.ndarray:
        """The reference before the first update: ``initial_q`` clipped to the stroke limits
        (zeros if None), rad, (4,)."""
        if initial_q is None:
            return np.zeros(NUM_JOINTS)
        return np.clip(np.asarray(initial_q, float), self.model.lower, self.model.upper)

    def _update(self, context, discrete_state) -> None:
        xd = context.get_discrete_state()
        # finite here (Drake fixes the size): clipped as the model's command check clips it
        u = eval_finite_values(self, self._command_port, context)
        spool, q_ref, rate = self.model.step_clipped(
            xd.value(self._spool_group).tolist(),
            xd.value(self._reference_group).tolist(),
            [min(max(v, -1.0), 1.0) for v in u],
        )
        # arrays: Drake copies an array into a group faster than it converts a list
        discrete_state.set_value(self._spool_group, np.array(spool))
        discrete_state.set_value(self._reference_group, np.array(q_ref))
        discrete_state.set_value(self._rate_group, np.array(rate))

    def reference(self, context) -> np.ndarray:
        """The reference pose at the end of the current period, rad, (4,)."""
        return context.get_discrete_state(self._reference_group).get_value().copy()

    def _calc_lengths(self, context, output: BasicVector) -> None:
        q = context.get_discrete_state(self._reference_group).get_value()
        output.SetFromVector([float(c.length(q[i])) for i, c in enumerate(CYLINDERS) if c])

    def _calc_flows(self, context, output: BasicVector) -> None:
        spool = context.get_discrete_state(self._spool_group).get_value()
        output.SetFromVector(self.model.flows(spool))


def reference_hold(period: float, plant_step: float, initial_q: np.ndarray) -> AffineSystem:
    """The plant-step ramp between actuator updates (module docstring), a C++ ``AffineSystem``.

    Args:
        period: the actuator's update period h, s.
        plant_step: the discrete plant's step Δ, s; h must be a whole multiple of Δ.
        initial_q: the actuator's initial reference, rad, (4,)
            (:meth:`HydraulicActuator.initial_reference`).

    Returns:
        A system with input ``rate`` (4, rad/s) and output ``desired_state`` (8:
        ``[q_ref (4) rad, dq_ref (4) rad/s]``), state z (4, rad) initialised to ``initial_q``.

    Raises:
        ValueError: h is not a whole multiple of Δ (the ramp would not end on the reference).
    """
    steps = period / plant_step
    if not (math.isfinite(steps) and steps >= 1 and abs(steps - round(steps)) < 1e-9):
        raise ValueError(
            f"hydraulics period ({period} s) must be a whole multiple of the plant's "
            f"time_step ({plant_step} s)"
        )
    n = NUM_JOINTS
    eye, zero = np.eye(n), np.zeros((n, n))
    hold = AffineSystem(
        A=eye,
        B=plant_step * eye,
        f0=np.zeros(n),
        C=np.vstack([eye, zero]),
        D=np.vstack([plant_step * eye, eye]),
        y0=np.zeros(2 * n),
        time_period=plant_step,
    )
    hold.configure_default_state(np.asarray(initial_q, float))
    return hold
