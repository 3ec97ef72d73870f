"""OperatorModel: a simulated joystick operator as a discrete Drake LeafSystem.

A thin adapter over :class:`sc_drake.operators.human.HumanOperator` (ports in the class
docstring): the whole behaviour state (plan, phase, delay buffers, neuromuscular lag, patience
and reliance memory, the seeded random generator and the cycle records) is one abstract state
value, updated by a periodic unrestricted update; every output is computed from that state
alone (no direct feedthrough), so the operator breaks the algebraic loop operator → plant →
operator. Because the seeded generator lives in the state's model value, a context reset
replays the same operator exactly.

The operator reacts only to what it observes — the machine's state, the terrain and (if
connected) the bucket's load; it never sees a mode flag.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem, State

from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.operators.belief import MachineBelief
from sc_drake.operators.human import HumanOperator, OperatorState
from sc_drake.operators.params import SkillParams
from sc_drake.operators.plan import FlatTerrain, TaskParams, TerrainView
from sc_drake.operators.records import CycleRecord, target_rows
from sc_drake.systems.ports import eval_finite_values, input_error


class OperatorModel(LeafSystem):
    """Simulated operator (skilled or novice) producing lever commands.

    Input ports:
        ``state`` (8): machine state ``[q (rad), v (rad/s)]``, joint order swing, boom, stick,
            bucket.
        ``terrain`` (abstract): a :class:`~sc_drake.operators.plan.TerrainView` (duck-typed:
            ``xs``, ``ys``, ``heights``, ``height_at(x, y)``); if unconnected, a flat default.
        ``bucket_load`` (1, optional): bucket content, m³; if unconnected, not observed.

    Output ports (all from state):
        ``operator_command`` (4): lever command u_h, normalised, in [-1, 1].
        ``intended_target`` (4): the goal the operator pursues now, rad (NaN before the first
            update and once it has finished ``max_cycles``).
        ``phase`` (1): index of the current phase in
            :data:`sc_drake.operators.plan.PHASES` (7 once finished).
        ``cycle`` (1): cycles finished (completed or timed out).

    State: one abstract :class:`~sc_drake.operators.human.OperatorState`, and four discrete
    groups mirroring its ``command``, ``target``, ``phase`` and ``cycle`` (written by the same
    update), which are the output ports (C++ state output ports: no Python call per
    evaluation).
    Period: ``period`` s (periodic unrestricted update, offset 0).

    Args:
        skill: operator parameters (``SKILLED`` or ``novice(seed)``).
        seed: seeds the operator's random generator (noise, reaction times, aiming errors).
        period: update period, s (the closed loop passes its control period).
        task: task geometry (default :class:`~sc_drake.operators.plan.TaskParams`).
        machine: the operator's belief about the machine (nominal rates, dead band...).
        max_cycles: after this many cycles the operator releases the levers (None: unlimited).
        default_terrain: the view used when ``terrain`` is unconnected (default: flat at the
            site's ground height).
    """

    def __init__(
        self,
        skill: SkillParams,
        seed: int,
        period: float = 0.01,
        task: TaskParams | None = None,
        machine: MachineBelief | None = None,
        max_cycles: int | None = None,
        default_terrain: TerrainView | None = None,
    ) -> None:
        super().__init__()
        self._operator = HumanOperator(skill, task, machine, dt=period, max_cycles=max_cycles)
        task = self._operator.task
        self._default_terrain = (
            default_terrain if default_terrain is not None else FlatTerrain(task.site.ground_z)
        )
        if not isinstance(self._default_terrain, TerrainView):
            raise ValueError("default_terrain must provide xs, ys, heights and height_at(x, y)")
        self._period = float(period)
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._terrain_port = self.DeclareAbstractInputPort(
            "terrain", AbstractValue.Make(self._default_terrain)
        )
        self._load_port = self.DeclareVectorInputPort("bucket_load", 1)
        s0 = self._operator.initial_state(seed)
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(s0))
        # The outputs mirror fields of the abstract state in discrete state groups that the
        # update writes with it, so that they are C++ state output ports (no Python call per
        # evaluation); their values are those of the abstract state at every instant.
        self._command_group = self.DeclareDiscreteState(np.array(s0.command, dtype=float))
        self._target_group = self.DeclareDiscreteState(np.array(s0.target, dtype=float))
        self._phase_group = self.DeclareDiscreteState([float(s0.phase)])
        self._cycle_group = self.DeclareDiscreteState([float(s0.cycle)])
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self._command_port = self.DeclareStateOutputPort("operator_command", self._command_group)
        self._target_port = self.DeclareStateOutputPort("intended_target", self._target_group)
        self._phase_port = self.DeclareStateOutputPort("phase", self._phase_group)
        self._cycle_port = self.DeclareStateOutputPort("cycle", self._cycle_group)

    # ------------------------------------------------------------------ accessors
    @property
    def operator(self) -> HumanOperator:
        """The pure operator model this system steps."""
        return self._operator

    @property
    def period(self) -> float:
        """Update period, s."""
        return self._period

    def get_operator_state(self, context: Context) -> OperatorState:
        """The operator's memory in ``context`` (do not mutate)."""
        return context.get_abstract_state(self._state_index).get_value()

    def cycle_records(self, context: Context) -> list[CycleRecord]:
        """Cycles finished so far in ``context``, with the operator's own targets per phase."""
        return list(self.get_operator_state(context).records)

    def target_rows(self, context: Context) -> list[dict]:
        """The operator's own targets per cycle and phase as table rows (see
        :func:`sc_drake.operators.records.target_rows`)."""
        return target_rows(self.get_operator_state(context).records)

    def phase_name(self, context: Context) -> str:
        """Name of the current phase in ``context``."""
        return self.get_operator_state(context).phase_name

    # ------------------------------------------------------------------ callbacks
    def _terrain(self, context: Context) -> TerrainView:
        """The terrain port's view, or the default when it is unconnected."""
        port = self._terrain_port
        return port.Eval(context) if port.HasValue(context) else self._default_terrain

    def _update(self, context: Context, state: State) -> None:
        x = eval_finite_values(self, self._state_port, context)
        load = (
            eval_finite_values(self, self._load_port, context)[0]
            if self._load_port.HasValue(context)
            else None
        )
        # Drake hands the update a (deep) copy of the context's state: step it in place (the
        # vector inputs are validated finite above; the step validates the rest). The terrain
        # is read only on a step that begins a phase.
        mem = state.get_mutable_abstract_state(self._state_index).get_mutable_value()
        phase, cycle, target = mem.phase, mem.cycle, mem.target
        try:
            self._operator.step_values(
                mem,
                x[:NUM_JOINTS],
                x[NUM_JOINTS:],
                lambda: self._terrain(context),
                load,
                time=None if mem.started else context.get_time(),
            )
        except ValueError as err:  # the vector inputs are finite here: the terrain's value
            raise input_error(self, self._terrain_port, f"is invalid: {err}") from err
        # the mirrors (the update's copy of the state holds the previous values; the step
        # replaces the target array when it changes the target)
        xd = state.get_mutable_discrete_state()
        xd.set_value(self._command_group, mem.command)
        if mem.target is not target:
            xd.set_value(self._target_group, mem.target)
        if mem.phase != phase:
            xd.get_mutable_value(self._phase_group)[0] = mem.phase
        if mem.cycle != cycle:
            xd.get_mutable_value(self._cycle_group)[0] = mem.cycle


class ScriptedLevers(LeafSystem):
    """An operator that plays a fixed lever script, blind to the machine (open loop).

    Output ``operator_command`` (4, [-1, 1]) from its discrete state, which every ``period`` s
    takes the script's command at that instant (zero-order hold; the last command after the
    end), like :class:`OperatorModel` takes its own. No inputs.

    Args:
        breaks: segment start times and the end, s, shape (S + 1,), increasing from 0.
        commands: one command per segment, shape (S, 4).
        period: update period, s (the control period).
    """

    def __init__(self, breaks, commands, period: float) -> None:
        super().__init__()
        self._breaks = np.asarray(breaks, dtype=float)
        self._commands = np.asarray(commands, dtype=float)
        s = self._commands.shape[0]
        if self._breaks.shape != (s + 1,) or self._commands.shape != (s, NUM_JOINTS):
            raise ValueError(
                f"ScriptedLevers needs breaks (S + 1,) and commands (S, 4), got "
                f"{self._breaks.shape} and {self._commands.shape}"
            )
        self._command = self.DeclareDiscreteState(NUM_JOINTS)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("operator_command", self._command)

    def command_at(self, t: float) -> np.ndarray:
        """The script's command (4,) at ``t`` s."""
        k = int(np.searchsorted(self._breaks, t, side="right")) - 1
        return self._commands[min(max(k, 0), len(self._commands) - 1)]

    def _update(self, context: Context, discrete_state) -> None:
        discrete_state.set_value(self._command, self.command_at(context.get_time()))
