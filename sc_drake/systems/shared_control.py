"""Shared-control LeafSystems: thin Drake adapters over :mod:`sc_drake.control`.

Three discrete-time systems, each updated by a periodic event every ``period`` s (offset 0;
the closed loop passes its control period), with these ports:

``IntentPredictor``
    inputs ``state`` (8: q rad, v rad/s), ``operator_command`` (4, [-1, 1]), ``subgoals``
    (abstract :class:`~sc_drake.control.SubgoalSet`), ``hold`` (1); outputs ``target`` (4, rad),
    ``target_index`` (1), ``confidence`` (1), ``last_visited`` (1, -1 = unknown). State: the
    predictor's immutable state (abstract), and one discrete group per output mirroring it
    (written by the same update). If ``subgoals`` is not connected, the constructor's
    set is used (so in ``bsc`` mode, without an adjuster, it needs no source); if ``hold`` is not
    connected it reads as 0.

``OracleIntentPredictor``
    a diagnostic ``IntentPredictor`` with one more input, ``intended_goal`` (4, rad: the
    simulated operator's own goal, NaN while it has none); its target is the subgoal nearest
    that goal, at confidence 1.

``DscBlender``
    inputs ``operator_command`` (4), ``state`` (8), ``target`` (4), ``confidence`` (1),
    ``hold`` (1, unconnected = 0); outputs ``blended_command`` u_b (4), ``assist_command`` u_a
    (4), ``blend_weight`` p* (1), ``oem`` ω (1). Discrete state: five groups p* (1), ω (1),
    u_a (4), u_b (4) and the u_h (4) that u_b blends.

``SubgoalAdjuster``
    inputs ``state`` (8), ``operator_command`` (4), ``target_index`` (1), ``last_visited`` (1);
    outputs ``subgoals`` (abstract, the current adjusted set), ``hold`` (1, Algorithm 2's S),
    ``aehr`` (8: box lo (4), hi (4), rad; NaN when there is no box). State: the adjuster's
    immutable state (abstract), including the subgoal set, and, mirroring it, a second
    abstract state holding that subgoal set and discrete groups for ``hold`` and ``aehr``.

Outputs. The outputs computed from state alone are Drake state output ports over discrete
groups (and, for the adjuster's ``subgoals``, an abstract state) that the update writes
together with the system's state (so they hold the same values at every instant, and their
evaluation costs no Python call).

Algebraic loops. Every output is computed from the system's own state (``prerequisites_of_calc``
lists only the state ticket), except ``DscBlender.blended_command`` whose default is
``(1 − p*) u_h + p* u_a`` with p* and u_a from state and u_h fed through from
``operator_command`` (prerequisites: the state and that one input). This is loop-free as long as
the operator's output does not depend on its inputs directly (both operator systems, the
simulated one and the person's device, are discrete with outputs from state), and it keeps
``p* = 0`` transparent: u_b = u_h at the same instant. With ``direct_feedthrough=False`` the
blended command is the one stored at the last update instead, which adds one control period of
delay but has no feedthrough at all.
The predictor → adjuster → predictor loop (target/last visited → hold/subgoals) is broken by
state on both sides. Because all updates run at the same periodic instants with the pre-update
values of the other systems, each link adds one period of latency (e.g. the blender uses the
target predicted one tick earlier).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from sc_drake.control.adjust import SubgoalAdjusterCore
from sc_drake.control.dsc import DscBlenderCore, blend_command
from sc_drake.control.intent import (
    IntendedSubgoalOracle,
    IntentModel,
    TransitionDirectionPredictor,
)
from sc_drake.control.params import AdjustParams, BlendParams, IntentParams
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.control.validation import COMMAND_TOLERANCE, check_command
from sc_drake.machine.checks import POSITIVE, check
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.systems.ports import (
    eval_finite,
    eval_finite_values,
    eval_optional_finite,
    input_error,
)

#: Update period, s, of a system built without one (the closed loop passes its own).
DEFAULT_PERIOD = 0.01


def _check_period(period: float) -> float:
    return check("period", float(period), POSITIVE)


def _eval_state(system: LeafSystem, port, context: Context) -> np.ndarray:
    """The q part (4,) of the 8-vector ``state`` port, validated finite."""
    return eval_finite(system, port, context)[:NUM_JOINTS]


def _state_values(system: LeafSystem, port, context: Context) -> list[float]:
    """:func:`_eval_state` as 4 plain floats, rad."""
    return eval_finite_values(system, port, context)[:NUM_JOINTS]


def _eval_command(system: LeafSystem, port, context: Context) -> np.ndarray:
    """The normalised operator command (4,) of ``port``, validated (finite, in [-1, 1])."""
    return _checked_command(system, port, port.Eval(context))


def _checked_command(system: LeafSystem, port, value: np.ndarray) -> np.ndarray:
    """The operator command ``value`` (4,) read from ``port`` (``operator_command``),
    validated by :func:`check_command` (finite, in [-1, 1]; the one check on this hot path),
    a failure reported as by :func:`eval_finite`, naming the port."""
    try:
        return check_command("u_h", value)
    except ValueError:
        values = np.asarray(value, dtype=float).tolist()
        if not all(map(math.isfinite, values)):
            raise input_error(system, port, f"must be finite, got {values}") from None
        raise input_error(
            system, port, f"must lie in [-1, 1] (normalised axes), got {values}"
        ) from None


def _command_values(system: LeafSystem, port, value: np.ndarray) -> list[float]:
    """:func:`_checked_command` as 4 plain floats (the same checks and clip, the same
    messages), for the blender's float arithmetic."""
    values = value.tolist()
    if not all(map(math.isfinite, values)):
        raise input_error(system, port, f"must be finite, got {values}")
    peak = max(map(abs, values))
    if peak > 1.0 + COMMAND_TOLERANCE:
        raise input_error(system, port, f"must lie in [-1, 1] (normalised axes), got {values}")
    return values if peak <= 1.0 else [min(max(v, -1.0), 1.0) for v in values]


def _eval_index(system: LeafSystem, port, context: Context, size: int) -> int:
    """The subgoal index of a 1-vector ``port`` (-1 = none), validated finite and an integer
    in [-1, size), a failure naming the port."""
    value = eval_finite_values(system, port, context)[0]
    if value != round(value) or not -1 <= value < size:  # check_index's rule (finite here)
        raise input_error(system, port, f"must be an integer in [-1, {size}), got {value}")
    return int(value)


def _eval_hold(system: LeafSystem, port, context: Context) -> bool:
    """The S flag of an optional ``hold`` input (unconnected: False), validated finite."""
    hold = eval_optional_finite(system, port, context)
    return hold is not None and hold[0] > 0.5


def _reraise(system: LeafSystem, err: ValueError) -> ValueError:
    return ValueError(f"{type(system).__name__}: {err}")


class IntentPredictor(LeafSystem):
    """Discrete intent predictor (see the module docstring for ports).

    Args:
        subgoals: the nominal subgoal set: a :class:`SubgoalSet` or any object with
            ``.subgoals`` (K, 4) and ``.transition`` (K, K); used when the ``subgoals`` input is
            unconnected and as the port's model value.
        params: :class:`IntentParams` for the default predictor.
        period: control period, s.
        model: an :class:`IntentModel` to use instead of the default
            :class:`TransitionDirectionPredictor` (then ``params`` is ignored).
        initial_last_visited: index of the subgoal the robot starts at; None = unknown (the
            first update picks the nearest subgoal).
    """

    def __init__(
        self,
        subgoals,
        params: IntentParams | None = None,
        period: float = DEFAULT_PERIOD,
        model: IntentModel | None = None,
        initial_last_visited: int | None = None,
    ) -> None:
        super().__init__()
        self._subgoals0 = SubgoalSet.from_any(subgoals)
        self._model = model if model is not None else TransitionDirectionPredictor(params)
        self._period = _check_period(period)
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._command_port = self.DeclareVectorInputPort("operator_command", NUM_JOINTS)
        self._subgoals_port = self.DeclareAbstractInputPort(
            "subgoals", AbstractValue.Make(self._subgoals0)
        )
        self._hold_port = self.DeclareVectorInputPort("hold", 1)
        s0 = self._model.initial_state(self._subgoals0, initial_last_visited)
        self._index = self.DeclareAbstractState(AbstractValue.Make(s0))
        # the outputs, mirrored in discrete groups (see the module docstring)
        self._target_group = self.DeclareDiscreteState(np.array(s0.target, dtype=float))
        self._index_group = self.DeclareDiscreteState([float(s0.target_index)])
        self._confidence_group = self.DeclareDiscreteState([float(s0.confidence)])
        self._last_group = self.DeclareDiscreteState([float(s0.last_visited)])
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        self.DeclareStateOutputPort("target", self._target_group)
        self.DeclareStateOutputPort("target_index", self._index_group)
        self.DeclareStateOutputPort("confidence", self._confidence_group)
        self.DeclareStateOutputPort("last_visited", self._last_group)

    @property
    def model(self) -> IntentModel:
        """The pure predictor."""
        return self._model

    @property
    def period(self) -> float:
        """Control period, s."""
        return self._period

    def get_intent_state(self, context: Context):
        """The predictor's current (immutable) state."""
        return context.get_abstract_state(self._index).get_value()

    def _subgoals(self, context: Context) -> SubgoalSet:
        if not self._subgoals_port.HasValue(context):
            return self._subgoals0
        value = self._subgoals_port.Eval(context)
        if not isinstance(value, SubgoalSet):
            raise input_error(
                self, self._subgoals_port, f"must carry a SubgoalSet, got {type(value)}"
            )
        return value

    def _update(self, context: Context, state: State) -> None:
        q = _eval_state(self, self._state_port, context)
        u_h = eval_finite(self, self._command_port, context)  # the model checks its range
        hold = _eval_hold(self, self._hold_port, context)
        # the update's copy of the state holds the previous values
        abstract = state.get_mutable_abstract_state(self._index)
        prev = abstract.get_value()
        try:
            new = self._next(context, prev, q, u_h, hold)
        except ValueError as err:
            raise _reraise(self, err) from None
        if new is prev:
            return  # nothing changed: the update's copy of the state holds the previous values
        abstract.set_value(new)
        xd = state.get_mutable_discrete_state()  # the mirrors (target, indices when changed)
        if new.target is not prev.target:  # a target is the set's row while the set stays
            xd.set_value(self._target_group, new.target)
        xd.get_mutable_value(self._confidence_group)[0] = new.confidence
        if new.target_index != prev.target_index:
            xd.get_mutable_value(self._index_group)[0] = new.target_index
        if new.last_visited != prev.last_visited:
            xd.get_mutable_value(self._last_group)[0] = new.last_visited

    def _next(self, context: Context, prev, q: np.ndarray, u_h: np.ndarray, hold: bool):
        """The model's next state from validated inputs."""
        return self._model.update(prev, q, u_h, self._subgoals(context), hold, self._period)


class OracleIntentPredictor(IntentPredictor):
    """A diagnostic :class:`IntentPredictor` whose target is the subgoal the operator intends.

    The ports of :class:`IntentPredictor`, plus the input ``intended_goal`` (4, rad): the goal
    the simulated operator pursues (its ``intended_target`` output; NaN while it has none,
    when the predictor's own target is kept). The model is
    :class:`~sc_drake.control.intent.IntendedSubgoalOracle`: the target is the subgoal
    nearest that goal, at confidence 1. Never a default: a person's goal is not observable.

    Args:
        subgoals, params, period, initial_last_visited: as :class:`IntentPredictor`.
    """

    def __init__(
        self,
        subgoals,
        params: IntentParams | None = None,
        period: float = DEFAULT_PERIOD,
        initial_last_visited: int | None = None,
    ) -> None:
        super().__init__(
            subgoals,
            period=period,
            model=IntendedSubgoalOracle(params),
            initial_last_visited=initial_last_visited,
        )
        self._goal_port = self.DeclareVectorInputPort("intended_goal", NUM_JOINTS)

    def _next(self, context: Context, prev, q: np.ndarray, u_h: np.ndarray, hold: bool):
        goal = self._goal_port.Eval(context)  # NaN entries: no goal yet (documented)
        return self._model.update(prev, q, u_h, self._subgoals(context), hold, self._period, goal)


class DscBlender(LeafSystem):
    """DSC + OEM + blending of eq. 10 with Remark 3 (see the module docstring for ports).

    Args:
        params: :class:`BlendParams`.
        period: control period, s.
        direct_feedthrough: True (default): ``blended_command`` = (1 − p*) u_h + p* u_a with
            u_h fed through; False: the u_b stored at the last update (one period of delay).
    """

    def __init__(
        self,
        params: BlendParams | None = None,
        period: float = DEFAULT_PERIOD,
        direct_feedthrough: bool = True,
    ) -> None:
        super().__init__()
        self._core = DscBlenderCore(params)
        self._period = _check_period(period)
        self._feedthrough = bool(direct_feedthrough)
        n = NUM_JOINTS
        self._command_port = self.DeclareVectorInputPort("operator_command", n)
        self._state_port = self.DeclareVectorInputPort("state", 2 * n)
        self._target_port = self.DeclareVectorInputPort("target", n)
        self._confidence_port = self.DeclareVectorInputPort("confidence", 1)
        self._hold_port = self.DeclareVectorInputPort("hold", 1)
        # discrete state: p*, ω, u_a, u_b (zeros: no assistance), one group each so that the
        # state outputs are C++ state output ports, and the u_h the update blended into u_b
        self._p_group = self.DeclareDiscreteState(1)
        self._omega_group = self.DeclareDiscreteState(1)
        self._ua_group = self.DeclareDiscreteState(n)
        self._ub_group = self.DeclareDiscreteState(n)
        self._uh_group = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        ticket = {self.xd_ticket()}
        blended_ticket = (
            {self.xd_ticket(), self._command_port.ticket()} if self._feedthrough else ticket
        )
        self.DeclareVectorOutputPort("blended_command", n, self._calc_blended, blended_ticket)
        self.DeclareStateOutputPort("assist_command", self._ua_group)
        self.DeclareStateOutputPort("blend_weight", self._p_group)
        self.DeclareStateOutputPort("oem", self._omega_group)

    @property
    def params(self) -> BlendParams:
        """The blender's parameters."""
        return self._core.params

    @property
    def period(self) -> float:
        """Control period, s."""
        return self._period

    def _update(self, context: Context, discrete_state) -> None:
        q = _state_values(self, self._state_port, context)
        command = self._command_port.Eval(context)
        u_h = _command_values(self, self._command_port, command)
        target = eval_finite_values(self, self._target_port, context)
        confidence = eval_finite_values(self, self._confidence_port, context)[0]
        hold = _eval_hold(self, self._hold_port, context)
        # the update's copy of the discrete state holds the previous values
        p_prev = discrete_state.value(self._p_group).item()
        omega_prev = discrete_state.value(self._omega_group).item()
        try:
            p, omega, u_a, u_b = self._core.advance(
                (p_prev, omega_prev), u_h, q, target, confidence, hold, self._period
            )
        except ValueError as err:
            raise _reraise(self, err) from None
        if p != p_prev:  # constant inside the AEHR, and at the gate and the cap
            discrete_state.get_mutable_value(self._p_group)[0] = p
        if omega != omega_prev:  # frozen inside the AEHR
            discrete_state.get_mutable_value(self._omega_group)[0] = omega
        discrete_state.set_value(self._ua_group, u_a)
        discrete_state.set_value(self._ub_group, u_b)
        discrete_state.set_value(self._uh_group, command)  # as read (u_b blends it clipped)

    def _calc_blended(self, context: Context, output: BasicVector) -> None:
        xd = context.get_discrete_state()
        if not self._feedthrough:
            output.SetFromVector(xd.value(self._ub_group))
            return
        u_h = self._command_port.Eval(context)
        if u_h.tobytes() == xd.value(self._uh_group).tobytes():
            # the command the last update blended (the log reads the output after the update,
            # before the operator's next command): its u_b, the same blend of the same values
            output.SetFromVector(xd.value(self._ub_group))
            return
        values = _command_values(self, self._command_port, u_h)
        p = xd.value(self._p_group).item()
        if p == 0.0:
            output.SetFromVector(values)
        else:  # (1 − p*) u_h + p* u_a (eq. 10), in the blend space of the parameters
            prm = self._core.params
            output.SetFromVector(
                blend_command(
                    values,
                    xd.value(self._ua_group).tolist(),
                    p,
                    prm.blend_space,
                    prm.valve_deadband,
                )
            )


class SubgoalAdjuster(LeafSystem):
    """Algorithm 2 (AEHR / HSTF / SWAI, eqs. 14–18) as a discrete system (ports: module doc).

    Args:
        subgoals: the initial (nominal) subgoal set: a :class:`SubgoalSet` or any object with
            ``.subgoals`` and ``.transition``.
        params: :class:`AdjustParams`.
        period: control period, s (the SWAI integration step).
    """

    def __init__(
        self,
        subgoals,
        params: AdjustParams | None = None,
        period: float = DEFAULT_PERIOD,
    ) -> None:
        super().__init__()
        self._core = SubgoalAdjusterCore(params)
        self._period = _check_period(period)
        n = NUM_JOINTS
        self._state_port = self.DeclareVectorInputPort("state", 2 * n)
        self._command_port = self.DeclareVectorInputPort("operator_command", n)
        self._target_port = self.DeclareVectorInputPort("target_index", 1)
        self._last_port = self.DeclareVectorInputPort("last_visited", 1)
        s0 = self._core.initial_state(subgoals)
        self._index = self.DeclareAbstractState(AbstractValue.Make(s0))
        # the outputs, mirrored in state of their own (see the module docstring)
        self._subgoals_index = self.DeclareAbstractState(AbstractValue.Make(s0.subgoals))
        self._hold_group = self.DeclareDiscreteState([1.0 if s0.in_aehr else 0.0])
        self._aehr_group = self.DeclareDiscreteState(np.concatenate([s0.box_lo, s0.box_hi]))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        self.DeclareStateOutputPort("subgoals", self._subgoals_index)
        self.DeclareStateOutputPort("hold", self._hold_group)
        self.DeclareStateOutputPort("aehr", self._aehr_group)

    @property
    def params(self) -> AdjustParams:
        """The adjuster's parameters."""
        return self._core.params

    @property
    def period(self) -> float:
        """Control period, s."""
        return self._period

    def get_adjuster_state(self, context: Context):
        """The adjuster's current (immutable) :class:`~sc_drake.control.AdjusterState`."""
        return context.get_abstract_state(self._index).get_value()

    def get_subgoals(self, context: Context) -> SubgoalSet:
        """The current (adjusted) subgoal set."""
        return self.get_adjuster_state(context).subgoals

    def _update(self, context: Context, state: State) -> None:
        prev = context.get_abstract_state(self._index).get_value()
        k = prev.subgoals.num_subgoals
        q = _eval_state(self, self._state_port, context)
        u_h = _eval_command(self, self._command_port, context)
        target = _eval_index(self, self._target_port, context, k)
        last = _eval_index(self, self._last_port, context, k)
        try:
            new = self._core.step(prev, q, u_h, target, last, self._period)
        except ValueError as err:
            raise _reraise(self, err) from None
        if new is prev:
            return  # nothing changed: the update's copy of the state holds the previous values
        state.get_mutable_abstract_state(self._index).set_value(new)
        if new.subgoals is not prev.subgoals:  # the mirrors (a set is never changed in place)
            state.get_mutable_abstract_state(self._subgoals_index).set_value(new.subgoals)
        # the discrete mirrors only when they changed (constant during a visit; the update's
        # copy of the state holds the previous values; boxes are never changed in place)
        if new.in_aehr != prev.in_aehr:
            state.get_mutable_discrete_state().set_value(
                self._hold_group, [1.0 if new.in_aehr else 0.0]
            )
        if new.box_lo is not prev.box_lo or new.box_hi is not prev.box_hi:
            state.get_mutable_discrete_state().set_value(
                self._aehr_group, np.concatenate([new.box_lo, new.box_hi])
            )
