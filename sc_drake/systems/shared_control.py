"""Shared-control LeafSystems: thin Drake adapters over :mod:`sc_drake.control`.

Three discrete-time systems, each updated by a periodic event every ``period`` s (default
0.01 s, offset 0), with ports as ARCHITECTURE.md §4:

``IntentPredictor``
    inputs ``state`` (8: q rad, v rad/s), ``operator_command`` (4, [-1, 1]), ``subgoals``
    (abstract :class:`~sc_drake.control.SubgoalSet`), ``hold`` (1); outputs ``target`` (4, rad),
    ``target_index`` (1), ``confidence`` (1), ``last_visited`` (1, -1 = unknown). State: the
    predictor's immutable state (abstract). If ``subgoals`` is not connected, the constructor's
    set is used (so in ``bsc`` mode, without an adjuster, it needs no source); if ``hold`` is not
    connected it reads as 0.

``DscBlender``
    inputs ``operator_command`` (4), ``state`` (8), ``target`` (4), ``confidence`` (1),
    ``hold`` (1, unconnected = 0); outputs ``blended_command`` u_b (4), ``assist_command`` u_a
    (4), ``blend_weight`` p* (1), ``oem`` ω (1). Discrete state ``[p*, ω, u_a (4), u_b (4)]``.

``SubgoalAdjuster``
    inputs ``state`` (8), ``operator_command`` (4), ``target_index`` (1), ``last_visited`` (1);
    outputs ``subgoals`` (abstract, the current adjusted set), ``hold`` (1, Algorithm 2's S),
    ``aehr`` (8: box lo (4), hi (4), rad; NaN when there is no box). State: the adjuster's
    immutable state (abstract), including the subgoal set.

Algebraic loops. Every output is computed from the system's own state (``prerequisites_of_calc``
lists only the state ticket), except ``DscBlender.blended_command`` whose default is
``(1 − p*) u_h + p* u_a`` with p* and u_a from state and u_h fed through from
``operator_command`` (prerequisites: the state and that one input). This is loop-free as long as
the operator model's output does not depend on its inputs directly (ARCHITECTURE.md: the
operator is discrete with outputs from state), and it keeps ``p* = 0`` transparent: u_b = u_h
at the same instant. With ``direct_feedthrough=False`` the blended command is the one stored at
the last update instead, which adds one control period of delay but has no feedthrough at all.
The predictor → adjuster → predictor loop (target/last visited → hold/subgoals) is broken by
state on both sides. Because all updates run at the same periodic instants with the pre-update
values of the other systems, each link adds one period of latency (e.g. the blender uses the
target predicted one tick earlier).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from sc_drake.control.adjust import SubgoalAdjusterCore
from sc_drake.control.dsc import BlendState, DscBlenderCore
from sc_drake.control.intent import IntentModel, TransitionDirectionPredictor
from sc_drake.control.params import AdjustParams, BlendParams, IntentParams
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.control.validation import check_command
from sc_drake.conventions import NUM_JOINTS

#: Default control period, s.
DEFAULT_PERIOD = 0.01


def _check_period(period: float) -> float:
    period = float(period)
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"period must be a finite control period > 0 s, got {period}")
    return period


def _eval_vector(system: LeafSystem, port, context: Context) -> np.ndarray:
    """Evaluate a required vector input port (Drake raises naming it if it is unconnected)."""
    return port.Eval(context)


def _eval_state(system: LeafSystem, port, context: Context) -> np.ndarray:
    """The q part (4,) of the 8-vector ``state`` port, validated."""
    x = _eval_vector(system, port, context)
    if not np.isfinite(x).all():
        raise ValueError(
            f"{type(system).__name__}: input port 'state' must be finite, got {x.tolist()}"
        )
    return x[:NUM_JOINTS]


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
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        ticket = {self.abstract_state_ticket(self._index)}
        self.DeclareVectorOutputPort("target", NUM_JOINTS, self._calc_target, ticket)
        self.DeclareVectorOutputPort("target_index", 1, self._calc_index, ticket)
        self.DeclareVectorOutputPort("confidence", 1, self._calc_confidence, ticket)
        self.DeclareVectorOutputPort("last_visited", 1, self._calc_last, ticket)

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
            raise ValueError(
                f"IntentPredictor: input port 'subgoals' must carry a SubgoalSet, got {type(value)}"
            )
        return value

    def _update(self, context: Context, state: State) -> None:
        q = _eval_state(self, self._state_port, context)
        u_h = _eval_vector(self, self._command_port, context)
        hold = self._hold_port.HasValue(context) and self._hold_port.Eval(context)[0] > 0.5
        prev = context.get_abstract_state(self._index).get_value()
        try:
            new = self._model.update(prev, q, u_h, self._subgoals(context), hold, self._period)
        except ValueError as err:
            raise _reraise(self, err) from None
        state.get_mutable_abstract_state(self._index).set_value(new)

    def _calc_target(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.get_intent_state(context).target)

    def _calc_index(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self.get_intent_state(context).target_index))

    def _calc_confidence(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self.get_intent_state(context).confidence))

    def _calc_last(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self.get_intent_state(context).last_visited))


class DscBlender(LeafSystem):
    """DSC + OEM + blending of eq. 10 with Remark 3 (see the module docstring for ports).

    Args:
        params: :class:`BlendParams`.
        period: control period, s.
        direct_feedthrough: True (default): ``blended_command`` = (1 − p*) u_h + p* u_a with
            u_h fed through; False: the u_b stored at the last update (one period of delay).
    """

    #: Layout of the discrete state vector.
    P, OMEGA, UA, UB = 0, 1, slice(2, 6), slice(6, 10)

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
        self._xd = self.DeclareDiscreteState(2 + 2 * n)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        ticket = {self.xd_ticket()}
        blended_ticket = (
            {self.xd_ticket(), self._command_port.ticket()} if self._feedthrough else ticket
        )
        self.DeclareVectorOutputPort("blended_command", n, self._calc_blended, blended_ticket)
        self.DeclareVectorOutputPort("assist_command", n, self._calc_assist, ticket)
        self.DeclareVectorOutputPort("blend_weight", 1, self._calc_p, ticket)
        self.DeclareVectorOutputPort("oem", 1, self._calc_oem, ticket)

    @property
    def params(self) -> BlendParams:
        """The blender's parameters."""
        return self._core.params

    @property
    def period(self) -> float:
        """Control period, s."""
        return self._period

    def _update(self, context: Context, discrete_state) -> None:
        x = context.get_discrete_state(self._xd).get_value()
        prev = BlendState(p=x[self.P], omega=x[self.OMEGA], u_a=x[self.UA], u_b=x[self.UB])
        q = _eval_state(self, self._state_port, context)
        u_h = _eval_vector(self, self._command_port, context)
        target = _eval_vector(self, self._target_port, context)
        confidence = _eval_vector(self, self._confidence_port, context)[0]
        hold = self._hold_port.HasValue(context) and self._hold_port.Eval(context)[0] > 0.5
        try:
            new = self._core.update(prev, u_h, q, target, confidence, hold, self._period)
        except ValueError as err:
            raise _reraise(self, err) from None
        out = np.empty(2 + 2 * NUM_JOINTS)
        out[self.P] = new.p
        out[self.OMEGA] = new.omega
        out[self.UA] = new.u_a
        out[self.UB] = new.u_b
        discrete_state.get_mutable_vector(self._xd).SetFromVector(out)

    def _calc_blended(self, context: Context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._xd).get_value()
        if not self._feedthrough:
            output.SetFromVector(x[self.UB])
            return
        p = x[self.P]
        try:
            u_h = check_command("u_h (operator command)", self._command_port.Eval(context))
        except ValueError as err:
            raise _reraise(self, err) from None
        if p == 0.0:
            output.SetFromVector(u_h)
        else:
            output.SetFromVector((1.0 - p) * u_h + p * x[self.UA])

    def _calc_assist(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(context.get_discrete_state(self._xd).get_value()[self.UA])

    def _calc_p(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._xd).get_value()[self.P])

    def _calc_oem(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._xd).get_value()[self.OMEGA])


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
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        ticket = {self.abstract_state_ticket(self._index)}
        self.DeclareAbstractOutputPort(
            "subgoals",
            lambda: AbstractValue.Make(s0.subgoals),
            self._calc_subgoals,
            prerequisites_of_calc=ticket,
        )
        self.DeclareVectorOutputPort("hold", 1, self._calc_hold, ticket)
        self.DeclareVectorOutputPort("aehr", 2 * n, self._calc_aehr, ticket)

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
        q = _eval_state(self, self._state_port, context)
        u_h = _eval_vector(self, self._command_port, context)
        target = _eval_vector(self, self._target_port, context)[0]
        last = _eval_vector(self, self._last_port, context)[0]
        prev = context.get_abstract_state(self._index).get_value()
        try:
            new = self._core.update(prev, q, u_h, target, last, self._period)
        except ValueError as err:
            raise _reraise(self, err) from None
        state.get_mutable_abstract_state(self._index).set_value(new)

    def _calc_subgoals(self, context: Context, output: AbstractValue) -> None:
        output.set_value(self.get_adjuster_state(context).subgoals)

    def _calc_hold(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, 1.0 if self.get_adjuster_state(context).in_aehr else 0.0)

    def _calc_aehr(self, context: Context, output: BasicVector) -> None:
        s = self.get_adjuster_state(context)
        output.SetFromVector(np.concatenate([s.box_lo, s.box_hi]))
