"""The human-like command generator: a simulated operator at the joysticks (pure numpy).

One :class:`HumanOperator` (its parameters) steps one :class:`OperatorState` (its memory) at a
fixed period ``dt``. Each step it receives what it observes — the machine's joint positions and
rates, the terrain, optionally the bucket's load — and returns its lever command ``u_h``
(shape (4,), joint order swing, boom, stick, bucket, in [-1, 1]). It never sees a mode flag:
assistance can change its behaviour only through what the machine does.

This module is the operator's phase and patience state machine (and its reliance on the
machine). The pieces it steps live beside it: the motor model (reaction time, minimum-jerk
profile, lever shaping, noise and lag) in :mod:`sc_drake.operators.motor`, the operator's
belief about the machine (what its levers explain) in :mod:`sc_drake.operators.belief`, and
the records of its phases and cycles in :mod:`sc_drake.operators.records`.

Per step (all per joint; parameter values and sources in :mod:`sc_drake.operators.params`):

1. **Perception delay**: the feedback acts on the state observed ``perception_delay`` ago
   (a ring buffer of observations).
2. **Task layer**: the goal of the current phase (:mod:`sc_drake.operators.plan`) is derived
   when the phase starts, from the perceived pose and the current terrain. The phase ends when
   the operator sees the bucket at its goal: the cutting edge within ``position_tolerance`` and
   the bucket tilt within ``pitch_tolerance`` of the goal's (the dump also waits for the bucket
   to empty). A new goal starts after a **reaction time** (lognormal, mean
   ``reaction_time``, CV ``reaction_time_cv``) with the levers released.
3. **Feedback law** (crossover model): the machine is a rate integrator ``q̇ ≈ v_max u``, so the
   operator is a gain ``K = ω_c / v_max`` on the perceived error, which makes the open loop
   ``ω_c e^{-sτ_e}/s``. A *coordinated* (skilled) operator plans a minimum-jerk sub-movement
   for all joints at once, ``q_ref(t) = q0 + (q* - q0) s(τ)``, ``s = 10τ³ - 15τ⁴ + 6τ⁵``,
   ``τ = (t - t0)/T``, ``T = max_i 1.875 |q*_i - q0_i| / (peak_lever v_max_i)`` (Flash & Hogan
   1985: the minimum-jerk peak speed is 1.875 D/T), and levers ``u = q̇_ref / v_max + K (q_ref(t -
   τ) - q̂)``. A *sequential* (novice) operator works on at most ``max_active_joints`` levers
   at a time (the joints with the longest time-to-go first), with ``u = K (q* - q̂)``; it
   leaves a lever once that joint is within half its share of the tolerance
   (:func:`joint_tolerances`) and pauses ``switch_time`` before taking the next.
4. **Lever shaping** (:func:`~sc_drake.operators.motor.shape_levers`): saturation to [-1, 1],
   ``sign(u)|u|^γ`` (γ < 1: bang-bang tendency), and the operator's compensation of the
   valve's dead band.
5. **Signal-dependent noise** ``N(0, (σ₀ + k|u|)²)`` at the lever, and a **first-order
   neuromuscular lag** ``T_N`` (:class:`~sc_drake.operators.motor.NeuromuscularLag`; the noise
   is injected before the lag, scaled so that its standard deviation at the lever is
   σ₀ + k|u| whatever ``dt``).

6. **Tempo** (novices; each off by default, see :mod:`sc_drake.operators.params`): the intent is
   revised only every ``intermittent_period`` and held in between (intermittent control); a
   lever whose intended direction reverses is held at zero for ``reversal_pause`` first
   (refractoriness); the deflection is capped at ``lever_limit`` (partial lever use); a
   two-lever novice makes the share ``single_function_share`` of its moves (each plan or
   correction) with one lever; and after each phase it pauses ``pause_share / (1 −
   pause_share)`` times the time it acted in that phase before reacting to the next goal.

Two traits matter once assistance is mixed in, both driven by observation only:

- **Patience**: the operator tracks its time-to-go ``Σ_i |q*_i - q̂_i| / v_max_i``. If it has not
  improved by half a tolerance for ``patience`` seconds (the machine is held back, stalled or
  blocked), the operator first corrects (re-plans from where it is, after a reaction time; at
  most ``max_corrections`` times), then accepts the pose reached and moves on if it has covered
  at least ``accept_fraction`` of the way; otherwise it keeps its levers on its goal, without
  a new plan (``persist_after_corrections``), until the phase or cycle timeout abandons the
  cycle (outcome ``"timeout"``). Never an endless push.
- **Slowing down after an overshoot** (sequential operators): a lever taken up again in the
  opposite direction within a phase has overshot its goal; its deflection beyond the dead
  band is multiplied by ``overshoot_slowdown`` for the rest of the phase
  (:func:`~sc_drake.operators.motor.slow_levers`), unless the machine was seen moving by
  itself since that lever was taken up; a lever the machine holds back is not slowed.
- **A dump done where the machine holds it** (``dump_when_emptied``): with its patience run
  out or held, the operator ends the dump once the edge is over the truck bed, the bucket
  opened to its dump tilt and the observed load gone.
- **Reliance on automation**: the operator compares the perceived joint rates with the rates
  its own recent levers explain (its internal model
  :class:`~sc_drake.operators.belief.MachineBelief`, applied by
  :class:`~sc_drake.operators.belief.LeverModel`: dead band, nominal rates between
  ``1 / slow_margin`` and ``speed_margin`` times nominal, the valve's response time). Motion
  that its levers do not explain (a joint moving with no lever, against the lever, or faster
  than the lever can account for) is the machine's own; so is, while the operator has seen
  such motion within ``attribution_window``, a joint that moves slower than its lever calls
  for (held back, away from a joint limit). The operator adopts the fraction ``reliance`` of
  it into its goal (``q* += reliance · v_unexplained · dt``, bounded by
  ``max_reliance_drift``), i.e. partly lets the machine decide where the bucket goes — how
  deep it cuts, how far it curls — and ends the phase when the bucket is at that goal. The
  same rule runs in every mode; in manual mode, with a machine that behaves as the operator
  believes, the goal does not drift. Reliance also shortens the fight: when the machine, seen
  moving by itself, stalls the bucket short of the goal, the operator waits only
  ``(1 − reliance) · patience`` and then accepts the pose (without correcting first) once it
  has covered ``(1 − reliance) · accept_fraction`` of the way — it lets the machine decide.

Held by the machine: when, since its last progress, a lever the operator pushed beyond the dead
band got its joint moving slower than ``1 / slow_margin`` of the rate the lever calls for, for
``held_share`` of its patience in all (:meth:`~sc_drake.operators.belief.LeverModel.held`), the
operator is *held* and acts at once: its corrections push harder (the gain of the held levers
times ``held_gain``, kept for the rest of the phase), and once they are spent it accepts the
pose the machine holds (``accept_when_held``) if it has ever seen the machine move by itself (a
machine that never did is stuck, not steering). Both ways of letting the machine decide, this
one and reliance's, keep the operator's own goal (``keep_own_goal``): the pose must lie within
``max_reliance_drift`` of it on every joint; with ``each_joint_when_steered`` (off by default)
so does the plain stall rule once the machine has been seen moving by itself in the phase,
unless every joint covered its accept fraction of its own way, and otherwise the operator keeps
its levers on its goal without a new plan. The plain stall rule needs the operator's own
accept fraction (``stall_full_fraction``; reliance lowers only its own rule's), and while the
machine is seen moving by itself the stall clock starts no earlier than the operator's own
movement, its first lever revision after its reaction time (``stall_after_own_motion``).
With ``wait_within_drift`` (off by default, by measurement) reliance shortens the wait only
while the pose lies within ``max_reliance_drift`` of the own goal.
Motion the levers do not explain counts as the machine moving by itself only once it has
lasted the belief's ``persistence`` (a brief coupling of one joint into another is not).

The paper (§VI) describes the operators only qualitatively; no equation of it is implemented
here.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sc_drake.machine.checks import check_vector
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.kinematics import (
    DEFAULT_GEOMETRY,
    ExcavatorGeometry,
    cutting_edge,
    forward_kinematics,
)
from sc_drake.operators.belief import LeverModel, MachineBelief
from sc_drake.operators.motor import (
    NeuromuscularLag,
    min_jerk,
    movement_duration,
    sample_reaction_time,
    shape_levers,
    slow_levers,
)
from sc_drake.operators.params import SkillParams
from sc_drake.operators.plan import (
    PHASES,
    JointLimits,
    PhaseTarget,
    TaskParams,
    TerrainView,
    derive_target,
)
from sc_drake.operators.records import CycleRecord, PhaseRecord

#: Phase index used once the operator has finished its ``max_cycles`` (levers released).
DONE_PHASE: int = len(PHASES)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass
class OperatorState:
    """Everything the operator remembers (mutable; deep-copied by Drake's abstract state).

    The random generator is held as its bit generator's state (``rng_state``, the
    ``bit_generator.state`` dict of a PCG64, never changed in place): each step draws from its
    operator's own generator set to that state and stores the state it leaves (see
    :meth:`HumanOperator.step`), so a copy of the memory needs no copy of a generator.

    :func:`copy.deepcopy` (which Drake calls twice per update of an abstract state) copies the
    members a step changes in place — the two ring buffers and the two record lists — and
    shares the others, which a step replaces and never changes in place (floats, tuples,
    arrays it rebuilds, immutable records). Replace ``target``, ``own_target`` and
    ``tolerance`` rather than writing into them: the operator keeps their plain-float views
    while the memory holds the same array.

    Attributes (times in s, angles in rad):
        obs: ring buffer of observations, ``n_obs`` tuples of 8 floats ``(q (4), v (4))``;
            the step ``k`` writes row ``k % n_obs``.
        cmd: ring buffer of lever commands, ``n_cmd`` tuples of 4 floats; the step ``k``
            writes row ``k % n_cmd``.
        step: number of steps taken (the clock is ``time_origin + step * dt``).
        phase: index into :data:`~sc_drake.operators.plan.PHASES` (or :data:`DONE_PHASE`).
        cycle: cycles finished (completed or timed out).
        command: the lever command of the last step, shape (4,), in [-1, 1].
        target: the goal pursued now (own target + reliance drift), shape (4,) (NaN before
            the first step).
        active: the levers a sequential operator is working on, 4 bools.
        held_intent, next_sample: the lever intent held between an intermittent operator's
            revisions, and the time of its next revision.
        last_sign, reversal_until: per lever, the direction of the last non-zero intent and
            the end of a pause at a reversal.
        max_levers: levers a sequential operator may use in the current move (0: its
            ``max_active_joints``).
        phase_q0: the pose perceived when the current phase began, 4 floats, rad.
        acting_from: when the operator first acts in the current phase (after its reaction
            time and any pause), s.
        motion_from: when the operator's current movement began: its first lever revision
            after the reaction time (``stall_after_own_motion``; inf: not yet), s.
        unexplained_since: start of the current unbroken run of motion the levers do not
            explain, s (inf: none now).
        held_time: time, since the last progress or plan, during which a pushed lever was held
            back by the machine, s; ``held_mask``: the levers held back in it, 4 bools.
        boost: per lever, the factor by which pushing harder after held stalls has raised the
            operator's gain in the current phase (1: none).
        drive_sign: per lever, the direction (+1, -1; 0: none yet) in which a sequential
            operator last took it up in the current phase; ``drive_time``: when, s.
        slowdown: per lever, the factor on its deflection beyond the dead band after the
            overshoots of the current phase (``overshoot_slowdown``; 1: none).
        lever: the levers after the neuromuscular lag, 4 floats (``command`` as a tuple).
        records: finished cycles.
    """

    rng_state: dict
    obs: list[tuple[float, ...]]
    cmd: list[tuple[float, ...]]
    step: int = 0
    started: bool = False
    time_origin: float = 0.0
    phase: int = 0
    cycle: int = 0
    phase_start: float = 0.0
    phase_q0: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    cycle_start: float = 0.0
    phase_target: PhaseTarget | None = None
    own_target: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    target: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    drift: np.ndarray = field(default_factory=lambda: np.zeros(4))
    tolerance: np.ndarray = field(default_factory=lambda: np.full(4, np.inf))
    plan_q0: np.ndarray = field(default_factory=lambda: np.zeros(4))
    plan_t0: float = 0.0
    plan_duration: float = 0.0
    plan_pending: bool = False
    active: tuple[bool, ...] = (False, False, False, False)
    next_switch: float = 0.0
    react_until: float = 0.0
    motion_from: float = -math.inf
    lever: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    command: np.ndarray = field(default_factory=lambda: np.zeros(4))
    initial_distance: float = 0.0
    best_distance: float = 0.0
    last_progress: float = 0.0
    corrections: int = 0
    dump_reached_at: float = float("nan")
    dump_entry_load: float = float("nan")
    machine_moved_at: float = -math.inf
    held_intent: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    next_sample: float = -math.inf
    last_sign: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    reversal_until: tuple[float, ...] = (-math.inf, -math.inf, -math.inf, -math.inf)
    max_levers: int = 0
    acting_from: float = 0.0
    unexplained_since: float = math.inf
    held_time: float = 0.0
    held_mask: tuple[bool, ...] = (False, False, False, False)
    boost: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    drive_sign: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    drive_time: tuple[float, ...] = (-math.inf, -math.inf, -math.inf, -math.inf)
    slowdown: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    phase_log: list[PhaseRecord] = field(default_factory=list)
    records: list[CycleRecord] = field(default_factory=list)

    def __deepcopy__(self, memo: dict) -> OperatorState:
        new = object.__new__(OperatorState)
        new.__dict__.update(self.__dict__)
        new.obs = list(self.obs)
        new.cmd = list(self.cmd)
        new.phase_log = list(self.phase_log)
        new.records = list(self.records)
        return new

    @property
    def rng(self) -> np.random.Generator:
        """A new generator in the state of the operator's random generator (drawing from it
        does not change the operator's memory)."""
        bg = np.random.PCG64()
        bg.state = self.rng_state
        return np.random.Generator(bg)

    @property
    def phase_name(self) -> str:
        """Name of the current phase (``"done"`` after the last cycle)."""
        return PHASES[self.phase] if self.phase < len(PHASES) else "done"


def joint_tolerances(
    q: np.ndarray,
    position_tolerance: float,
    pitch_tolerance: float,
    geometry: ExcavatorGeometry = DEFAULT_GEOMETRY,
) -> np.ndarray:
    """Per-joint tolerances equivalent to a cutting-edge and a tilt tolerance at pose ``q``.

    A joint error ``e_i`` moves the cutting edge by ``≈ s_i |e_i|`` (``s_i = |∂tip/∂q_i|``, m/rad,
    from the forward kinematics) and tilts the bucket by ``|∂pitch/∂q_i| |e_i|`` (0 for the
    swing, 1 for the others: pitch = boom - stick - bucket). The joint is within tolerance when
    both stay inside the operator's tolerances:
    ``tol_i = min(position_tolerance / s_i, pitch_tolerance / |∂pitch/∂q_i|)``.

    Args:
        q: pose, shape (4,), rad.
        position_tolerance: cutting-edge tolerance, m (> 0).
        pitch_tolerance: bucket-tilt tolerance, rad (> 0).
        geometry: arm geometry.

    Returns:
        tolerances, shape (4,), rad.
    """
    q = check_vector("q", q)
    if not (position_tolerance > 0 and pitch_tolerance > 0):
        raise ValueError(
            f"position_tolerance and pitch_tolerance must be > 0, got {position_tolerance}, "
            f"{pitch_tolerance}"
        )
    h = 1e-6
    q_pert = q[None, :] + h * np.eye(NUM_JOINTS)
    tips = forward_kinematics(np.vstack([q[None, :], q_pert]), geometry).bucket_tip
    sens = np.linalg.norm(tips[1:] - tips[0], axis=1) / h
    tol = position_tolerance / np.maximum(sens, 1e-9)
    tol[1:] = np.minimum(tol[1:], pitch_tolerance)
    return tol


#: Lever intent of a released (or finished) operator.
_ZEROS4 = (0.0, 0.0, 0.0, 0.0)
_ONES4 = (1.0, 1.0, 1.0, 1.0)


class HumanOperator:
    """A simulated operator: parameters plus the step function (see the module docstring).

    Args:
        skill: human-operator parameters (:data:`~sc_drake.operators.params.SKILLED` or a
            novice from :func:`~sc_drake.operators.params.novice`).
        task: task geometry.
        machine: the operator's belief about the machine (rates, dead band, lag, limits).
        dt: step period, s.
        max_cycles: after this many cycles the operator releases the levers (``None``: keep
            working).
    """

    def __init__(
        self,
        skill: SkillParams,
        task: TaskParams | None = None,
        machine: MachineBelief | None = None,
        dt: float = 0.01,
        max_cycles: int | None = None,
    ) -> None:
        if not isinstance(skill, SkillParams):
            raise ValueError(f"skill must be a SkillParams, got {type(skill).__name__}")
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive period in s, got {dt}")
        if max_cycles is not None and (not isinstance(max_cycles, int) or max_cycles < 1):
            raise ValueError(f"max_cycles must be None or a positive int, got {max_cycles!r}")
        self.skill = skill
        self.task = task if task is not None else TaskParams()
        self.machine = machine if machine is not None else MachineBelief()
        self.dt = float(dt)
        self.max_cycles = max_cycles
        self.v_max = np.asarray(self.machine.v_max, dtype=float)
        self.lower = np.asarray(self.machine.lower, dtype=float)
        self.upper = np.asarray(self.machine.upper, dtype=float)
        self.limits = JointLimits(self.lower, self.upper)
        self.gain = skill.crossover_frequency / self.v_max
        self.delay_steps = int(round(skill.perception_delay / self.dt))
        lag_window = skill.perception_delay + self.machine.response_window
        self.cmd_window = (self.delay_steps, int(round(lag_window / self.dt)))
        self.n_obs = self.delay_steps + 1
        self.n_cmd = self.cmd_window[1] + 1
        # plain-float copies and tables for the per-step arithmetic
        self._v_max_list = self.v_max.tolist()
        self._lower_list = self.lower.tolist()
        self._upper_list = self.upper.tolist()
        self._gain_list = self.gain.tolist()
        self.lever_model = LeverModel(self.machine)
        lo_k, hi_k = self.cmd_window
        self._window_rows = [
            [(r - k) % self.n_cmd for k in range(lo_k, hi_k + 1)] for r in range(self.n_cmd)
        ]
        self.lag = NeuromuscularLag.of(skill, self.dt)
        # Plain-float views of the memory's goal and tolerance arrays, kept while the memory
        # holds the same array object (a step replaces those arrays, never changes them in
        # place): (array, its floats, what is derived from it: the goal's cutting edge, made
        # when first asked for, and the tolerances' least time ``min tol_i / v_max_i``).
        self._target_view: tuple = (None, [], None)
        self._own_view: tuple = (None, [])
        self._tolerance_view: tuple = (None, [], 0.0)
        # The generator every step draws from, set to the stepped memory's ``rng_state``
        # (skipped when it is already in that state: the state it left after the last step);
        # the lock keeps concurrent steps of one operator from sharing it.
        self._rng = np.random.Generator(np.random.PCG64(0))
        self._rng_synced: dict | None = None
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ state
    def initial_state(self, seed: int) -> OperatorState:
        """A fresh operator memory whose randomness is seeded by ``seed`` (non-negative int)."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        return OperatorState(
            rng_state=np.random.default_rng(int(seed)).bit_generator.state,
            obs=[(0.0,) * (2 * NUM_JOINTS)] * self.n_obs,
            cmd=[(0.0,) * NUM_JOINTS] * self.n_cmd,
        )

    # ------------------------------------------------------------------ step
    def step(
        self,
        state: OperatorState,
        q: np.ndarray,
        v: np.ndarray,
        terrain: TerrainView,
        bucket_load: float | None = None,
        time: float | None = None,
    ) -> np.ndarray:
        """Advance the operator by one period; mutates ``state``.

        Args:
            state: the operator's memory (from :meth:`initial_state`).
            q: observed joint positions, shape (4,), rad.
            v: observed joint rates, shape (4,), rad/s.
            terrain: what the operator sees of the soil.
            bucket_load: observed bucket content, m³ (``None``: not observed).
            time: clock time of the first step, s (read on the first step only; later steps
                are ``dt`` apart; default 0). Record times are on this clock.

        Returns:
            The lever command ``u_h``, shape (4,), in [-1, 1] (also ``state.command``).
        """
        q = check_vector("q", q).tolist()
        v = check_vector("v", v).tolist()
        if bucket_load is not None and not (
            math.isfinite(bucket_load) if type(bucket_load) is float else np.isfinite(bucket_load)
        ):
            raise ValueError(f"bucket_load must be finite or None, got {bucket_load}")
        return np.array(self.step_values(state, q, v, terrain, bucket_load, time))

    def step_values(
        self,
        state: OperatorState,
        q: list[float],
        v: list[float],
        terrain: TerrainView | Callable[[], TerrainView],
        bucket_load: float | None = None,
        time: float | None = None,
    ) -> tuple[float, ...]:
        """:meth:`step` on input its caller has validated, in plain floats; mutates ``state``.

        Args:
            state: the operator's memory.
            q, v: observed joint positions (rad) and rates (rad/s), 4 finite floats each.
            terrain: what the operator sees of the soil, or a function of no arguments that
                returns it, called only on a step that reads it (when a phase begins).
            bucket_load: observed bucket content, m³, finite (``None``: not observed).
            time: as for :meth:`step`.

        Returns:
            The lever command ``u_h``, 4 floats in [-1, 1] (``state.command`` as a tuple).
        """
        with self._lock:
            if state.rng_state is not self._rng_synced:
                self._rng.bit_generator.state = state.rng_state
            self._rng_synced = None  # until the step has stored the state it leaves
            command = self._step(state, q, v, terrain, bucket_load, time)
            state.rng_state = self._rng_synced = self._rng.bit_generator.state
        return command

    def _step(
        self,
        state: OperatorState,
        q: list[float],
        v: list[float],
        terrain: TerrainView | Callable[[], TerrainView],
        bucket_load: float | None,
        time: float | None,
    ) -> tuple[float, ...]:
        """The body of :meth:`step_values` on validated input (``q``, ``v``: 4 finite floats
        each), drawing from ``self._rng``; returns the new levers.

        The perceived pose and rates (``q_seen``, ``v_seen``, 4 floats each) are handed to the
        per-step rules as tuples: plain-float arithmetic, as numpy's per-call cost dominates on
        4 values (the same operations in the same order as the vector forms).
        """
        sk = self.skill
        if not state.started:
            if time is not None and not np.isfinite(time):
                raise ValueError(f"time must be finite or None, got {time}")
            state.time_origin = 0.0 if time is None else float(time)
        t = state.time_origin + state.step * self.dt
        obs = (*q, *v)
        if not state.started:
            state.obs = [obs] * self.n_obs
        state.obs[state.step % self.n_obs] = obs
        seen = state.obs[(state.step - self.delay_steps) % self.n_obs]
        q_seen, v_seen = seen[:NUM_JOINTS], seen[NUM_JOINTS:]

        if not state.started:
            state.started = True
            state.cycle_start = t
            self._enter_phase(state, 0, t, q_seen, terrain, bucket_load)

        if state.phase < DONE_PHASE:
            if t - state.phase_start > sk.phase_timeout or t - state.cycle_start > sk.cycle_timeout:
                self._close_phase(state, "timeout", t, q_seen)
                self._close_cycle(state, "timeout", t)
                self._start_cycle(state, t, q_seen, terrain, bucket_load)
        if state.phase < DONE_PHASE:
            self._observe(state, t, q_seen, v_seen)
            self._check_progress(state, t, q_seen, terrain, bucket_load)

        intent = self._tempo_intent(state, t, q_seen) if state.phase < DONE_PHASE else _ZEROS4
        z = self._rng.standard_normal(NUM_JOINTS).tolist()
        lever = self.lag.step(state.lever, intent, z)
        state.lever = state.cmd[state.step % self.n_cmd] = lever
        state.command = np.array(lever)
        state.step += 1
        return lever

    # ------------------------------------------------------------------ plain-float views
    def _target_floats(self, state: OperatorState) -> list[float]:
        """``state.target`` as 4 floats (converted once per target array)."""
        target = state.target
        if self._target_view[0] is not target:
            self._target_view = (target, target.tolist(), None)
        return self._target_view[1]

    def _target_edge(self, state: OperatorState) -> tuple[float, ...]:
        """:func:`~sc_drake.machine.kinematics.cutting_edge` of ``state.target`` (computed once
        per target array)."""
        values = self._target_floats(state)
        edge = self._target_view[2]
        if edge is None:
            edge = cutting_edge(values, self.task.geometry)
            self._target_view = (self._target_view[0], values, edge)
        return edge

    def _own_floats(self, state: OperatorState) -> list[float]:
        """``state.own_target`` as 4 floats (converted once per array)."""
        own = state.own_target
        if self._own_view[0] is not own:
            self._own_view = (own, own.tolist())
        return self._own_view[1]

    def _tolerance_floats(self, state: OperatorState) -> tuple[list[float], float]:
        """``state.tolerance`` as 4 floats and its least time ``min_i tol_i / v_max_i``, s
        (both once per tolerance array)."""
        tol = state.tolerance
        if self._tolerance_view[0] is not tol:
            values = tol.tolist()
            least = min(t / vm for t, vm in zip(values, self._v_max_list, strict=True))
            self._tolerance_view = (tol, values, least)
        return self._tolerance_view[1], self._tolerance_view[2]

    # ------------------------------------------------------------------ task layer
    def _bucket_at_goal(self, state: OperatorState, q_seen: tuple[float, ...]) -> bool:
        """Whether the operator sees the bucket at its goal (edge position and tilt)."""
        x0, y0, z0, _, _, p0 = self._target_edge(state)
        x1, y1, z1, _, _, p1 = cutting_edge(q_seen, self.task.geometry)
        d_tip = math.sqrt((x0 - x1) ** 2 + (y0 - y1) ** 2 + (z0 - z1) ** 2)
        return d_tip <= self.skill.position_tolerance and abs(p0 - p1) <= self.skill.pitch_tolerance

    def _within_drift(self, state: OperatorState, q_seen: tuple[float, ...]) -> bool:
        """Whether the pose lies within ``max_reliance_drift`` of the operator's own goal on
        every joint (the most it lets the machine shift its goal)."""
        bound = self.skill.max_reliance_drift
        g0, g1, g2, g3 = self._own_floats(state)
        q0, q1, q2, q3 = q_seen
        return (
            abs(g0 - q0) <= bound
            and abs(g1 - q1) <= bound
            and abs(g2 - q2) <= bound
            and abs(g3 - q3) <= bound
        )

    def _not_the_machines(
        self, state: OperatorState, q_seen: tuple[float, ...], led: bool, own: bool
    ) -> bool:
        """Whether the stall rule may accept the pose: a stalled pose that a machine seen moving
        by itself (in this phase, or as progress stopped: ``led``) holds may be the machine's
        choice, so the operator accepts it only near its own goal (``own``) or with every joint
        past its usual accept fraction of its own way (``each_joint_when_steered``); otherwise
        it keeps its levers on its goal, without a new plan."""
        sk = self.skill
        steered = led or state.machine_moved_at >= state.phase_start
        if not sk.each_joint_when_steered or not steered or own:
            return True
        return self._covered_each(state, q_seen) >= sk.accept_fraction

    def _covered_each(self, state: OperatorState, q_seen: tuple[float, ...]) -> float:
        """The least share of its own way (from the phase-start pose to the goal) that any
        joint has covered; joints that started within their tolerance of the goal count as
        covered (1)."""
        least = 1.0
        for g, q0, q, tol in zip(
            self._target_floats(state),
            state.phase_q0,
            q_seen,
            self._tolerance_floats(state)[0],
            strict=True,
        ):
            way = abs(g - q0)
            if way > tol:
                least = min(least, 1.0 - abs(g - q) / way)
        return least

    def _distance(self, state: OperatorState, q_seen: tuple[float, ...]) -> float:
        """Time-to-go ``Σ_i |q*_i - q̂_i| / v_max_i`` (s), summed in numpy's order for 4."""
        g0, g1, g2, g3 = self._target_floats(state)
        q0, q1, q2, q3 = q_seen
        v0, v1, v2, v3 = self._v_max_list
        return ((abs(g0 - q0) / v0 + abs(g1 - q1) / v1) + abs(g2 - q2) / v2) + abs(g3 - q3) / v3

    def _plan(self, state: OperatorState, t: float) -> None:
        """Schedule a new sub-movement toward the current target after a reaction time.

        The levers are released meanwhile; the movement is planned from the pose perceived when
        the reaction time has elapsed (:meth:`_start_movement`).
        """
        sk = self.skill
        state.react_until = t + sample_reaction_time(
            sk.reaction_time, sk.reaction_time_cv, self._rng
        )
        state.plan_pending = True
        state.motion_from = math.inf  # set when the new movement's levers are first revised
        state.active = (False, False, False, False)
        state.next_switch = state.react_until
        state.last_progress = state.react_until
        state.held_time = 0.0
        state.held_mask = (False, False, False, False)
        state.next_sample = -math.inf  # a new goal is acted on at once
        if sk.single_function_share > 0.0 and not sk.coordinated:
            one = self._rng.random() < sk.single_function_share
            state.max_levers = 1 if one else sk.max_active_joints

    def _pause(self, state: OperatorState, duration: float) -> None:
        """Delay the reaction to the goal just set by the pause after a phase in which the
        operator acted for ``duration`` s (``pause_share``; the levers stay released)."""
        share = self.skill.pause_share
        if share > 0.0:
            state.react_until += share / (1.0 - share) * max(duration, 0.0)
            state.next_switch = state.last_progress = state.acting_from = state.react_until

    def _start_movement(self, state: OperatorState, t: float, q_seen: tuple[float, ...]) -> None:
        """Plan the minimum-jerk sub-movement from the perceived pose (coordinated operators)."""
        state.plan_pending = False
        state.plan_q0 = np.array(q_seen)
        state.plan_t0 = t
        span = np.abs(state.target - state.plan_q0)
        state.plan_duration = movement_duration(span, self.skill.peak_lever, self.v_max)

    def _enter_phase(
        self,
        state: OperatorState,
        index: int,
        t: float,
        q_seen: tuple[float, ...],
        terrain: TerrainView,
        load: float | None,
    ) -> None:
        state.phase = index
        state.phase_start = t
        if index >= DONE_PHASE:
            state.phase_target = None
            state.target = np.full(4, np.nan)
            return
        if callable(terrain):  # a function that returns the view (see step_values)
            terrain = terrain()
        tgt = derive_target(
            PHASES[index], terrain, q_seen, self.skill, self._rng, self.task, self.limits
        )
        state.phase_target = tgt
        state.own_target = np.array(tgt.q, dtype=float)
        state.tolerance = joint_tolerances(
            state.own_target,
            self.skill.position_tolerance,
            self.skill.pitch_tolerance,
            self.task.geometry,
        )
        state.drift = np.zeros(4)
        state.target = state.own_target.copy()
        state.corrections = 0
        state.boost = (1.0, 1.0, 1.0, 1.0)
        state.drive_sign = (0.0, 0.0, 0.0, 0.0)
        state.drive_time = (-math.inf, -math.inf, -math.inf, -math.inf)
        state.slowdown = (1.0, 1.0, 1.0, 1.0)
        state.dump_reached_at = float("nan")
        state.dump_entry_load = float("nan") if load is None else float(load)
        self._plan(state, t)
        state.acting_from = state.react_until
        state.initial_distance = self._distance(state, q_seen)
        state.best_distance = state.initial_distance
        state.phase_q0 = q_seen

    def _close_phase(
        self,
        state: OperatorState,
        outcome: str,
        t: float,
        q_seen: tuple[float, ...],
        reason: str = "",
    ) -> None:
        assert state.phase_target is not None
        state.phase_log.append(
            PhaseRecord(
                phase=PHASES[state.phase],
                outcome=outcome,
                start_time=state.phase_start,
                end_time=t,
                target=state.phase_target,
                final_target=_readonly(state.target),
                q_end=_readonly(q_seen),
                tolerance=_readonly(state.tolerance),
                corrections=state.corrections,
                reason=reason,
            )
        )

    def _close_cycle(self, state: OperatorState, outcome: str, t: float) -> None:
        state.records.append(
            CycleRecord(
                index=state.cycle,
                operator=self.skill.name,
                start_time=state.cycle_start,
                end_time=t,
                outcome=outcome,
                phases=tuple(state.phase_log),
            )
        )
        state.phase_log = []
        state.cycle += 1

    def _start_cycle(
        self,
        state: OperatorState,
        t: float,
        q_seen: tuple[float, ...],
        terrain: TerrainView,
        load: float | None,
    ) -> None:
        state.cycle_start = t
        done = self.max_cycles is not None and state.cycle >= self.max_cycles
        self._enter_phase(state, DONE_PHASE if done else 0, t, q_seen, terrain, load)

    def _advance(
        self,
        state: OperatorState,
        outcome: str,
        t: float,
        q_seen: tuple[float, ...],
        terrain: TerrainView,
        load: float | None,
        reason: str = "",
    ) -> None:
        self._close_phase(state, outcome, t, q_seen, reason)
        duration = t - state.acting_from
        if state.phase + 1 < len(PHASES):
            self._enter_phase(state, state.phase + 1, t, q_seen, terrain, load)
        else:
            self._close_cycle(state, "completed", t)
            self._start_cycle(state, t, q_seen, terrain, load)
        if state.phase < DONE_PHASE:
            self._pause(state, duration)

    def _dump_over(
        self, state: OperatorState, t: float, within: bool, load: float | None
    ) -> bool | None:
        """In the dump phase: None before the bucket got to the truck (the patience rule
        applies), then whether the dump is over (held ``dump_dwell`` and emptied, or held
        ``dump_wait_max``)."""
        sk = self.skill
        if within and math.isnan(state.dump_reached_at):
            state.dump_reached_at = t
        if math.isnan(state.dump_reached_at):
            return None
        held = t - state.dump_reached_at
        emptied = (
            load is None
            or math.isnan(state.dump_entry_load)
            or load <= 0.05 * state.dump_entry_load + 1e-9
        )
        return held >= sk.dump_dwell and (emptied or held >= sk.dump_wait_max)

    def _wait(self, led: bool, own: bool) -> float:
        """The wait for progress, s: ``(1 − reliance) · patience`` while the machine is seen
        moving by itself (``led``; with ``wait_within_drift``, only with the pose within
        ``max_reliance_drift`` of the own goal: ``own``), the patience otherwise."""
        sk = self.skill
        short = led and (own or not sk.wait_within_drift)
        return sk.patience * (1.0 - sk.reliance) if short else sk.patience

    def _stalled(self, state: OperatorState, t: float, led: bool, wait: float) -> bool:
        """Whether no progress has been made for ``wait`` s. While the machine is seen moving
        by itself (``led``, whose wait can be shorter than a lever revision period), the clock
        starts no earlier than the operator's own movement (``stall_after_own_motion``):
        progress seen during its reaction time, or before its levers were first revised after
        it, does not start it."""
        since = state.last_progress
        if led and self.skill.stall_after_own_motion:
            since = max(since, state.motion_from)
        return t - since > wait

    def _check_progress(
        self,
        state: OperatorState,
        t: float,
        q_seen: tuple[float, ...],
        terrain: TerrainView,
        load: float | None,
    ) -> None:
        sk = self.skill
        within = self._bucket_at_goal(state, q_seen)
        if PHASES[state.phase] == "dump":
            over = self._dump_over(state, t, within, load)
            if over is not None:
                if over:
                    self._advance(state, "reached", t, q_seen, terrain, load)
                return
        elif within:
            self._advance(state, "reached", t, q_seen, terrain, load)
            return
        # patience: progress on the time-to-go
        d = self._distance(state, q_seen)
        tol_time = self._tolerance_floats(state)[1]
        if d < state.best_distance - 0.5 * tol_time:
            state.best_distance = d
            state.last_progress = t
            state.held_time = 0.0
            state.held_mask = (False, False, False, False)
        # going along: if the machine was seen moving by itself when progress stopped, the
        # stall is the machine's doing, and the operator lets it decide in proportion to its
        # reliance r: it acts after (1 - r) of its patience and accepts the pose, without
        # correcting first, once it has covered (1 - r) of its usual accept fraction
        led = (
            sk.reliance > 0.0
            and state.machine_moved_at >= state.last_progress - self.machine.attribution_window
        )
        if t < state.react_until:
            return
        # letting the machine decide stays within the shift the operator lets it make
        own = not sk.keep_own_goal or self._within_drift(state, q_seen)
        stalled = self._stalled(state, t, led, self._wait(led, own))
        covered = 1.0 - d / state.initial_distance if state.initial_distance > 0 else 1.0
        need = sk.accept_fraction * (1.0 - sk.reliance) if led else sk.accept_fraction
        if stalled and led and covered >= need and own:
            self._advance(state, "accepted", t, q_seen, terrain, load, "reliance")
            return
        held = state.held_time >= sk.held_share * sk.patience
        if (stalled or held) and self._emptied_over_truck(state, q_seen, load):
            self._advance(state, "accepted", t, q_seen, terrain, load, "emptied")
            return
        if held and self._act_when_held(state, t, q_seen, terrain, load, own):
            return
        if not stalled:
            return
        # the stall rule's own fraction: reliance lowers it only through the rule above,
        # which keeps the operator's own goal
        stall_need = sk.accept_fraction if sk.stall_full_fraction else need
        if state.corrections >= sk.max_corrections and covered >= stall_need:
            if self._not_the_machines(state, q_seen, led, own):
                self._advance(state, "accepted", t, q_seen, terrain, load, "stall")
            # otherwise the pose may be the machine's: the operator neither accepts it nor
            # starts over (a new plan would release the levers for a reaction time); it keeps
            # its levers on its own goal until it gets there or the phase times out
            return
        if sk.persist_after_corrections and state.corrections >= sk.max_corrections:
            # corrections spent and the pose not acceptable: the operator keeps its levers on
            # its goal (no new plan, which would release them for a reaction time) until it
            # gets there or a timeout abandons the cycle
            return
        # correct: re-plan from where the machine is (without persist_after_corrections, also
        # beyond max_corrections, until a timeout abandons the cycle)
        state.corrections += 1
        self._plan(state, t)

    def _emptied_over_truck(
        self, state: OperatorState, q_seen: tuple[float, ...], load: float | None
    ) -> bool:
        """In the dump phase, with ``dump_when_emptied``: whether the operator sees the dump's
        job done where the bucket is, short of its own dump pose: the cutting edge over the
        truck bed, the bucket opened at least to its dump tilt (within ``pitch_tolerance``),
        and the bucket empty (``load``, kg, at most 5 % of the load it entered the dump with;
        an unobserved load, now or at the dump's start, never counts)."""
        if not self.skill.dump_when_emptied or PHASES[state.phase] != "dump" or load is None:
            return False
        entry = state.dump_entry_load
        if math.isnan(entry) or load > 0.05 * entry + 1e-9:
            return False  # still loaded, or the load it entered with unknown
        x, y, _, _, _, pitch = cutting_edge(q_seen, self.task.geometry)
        goal_pitch = self._target_edge(state)[5]
        opened = pitch >= goal_pitch - self.skill.pitch_tolerance
        return opened and self.task.site.over_truck(x, y)

    def _act_when_held(
        self,
        state: OperatorState,
        t: float,
        q_seen: tuple[float, ...],
        terrain: TerrainView,
        load: float | None,
        own: bool,
    ) -> bool:
        """Held: since its last progress the machine has answered a pushed lever with a
        fraction of its motion for ``held_share`` of the patience; the operator acts now,
        pushing harder or accepting the held pose. Returns whether it acted."""
        sk = self.skill
        if sk.held_gain > 1.0 and state.corrections < sk.max_corrections:
            state.boost = tuple(
                b * sk.held_gain if h else b
                for b, h in zip(state.boost, state.held_mask, strict=True)
            )
            state.corrections += 1
            self._plan(state, t)
            return True
        # conform to the automation: only a machine seen steering (moving by itself) holds
        # a pose of its own choosing; a machine never seen doing so is stuck, not assisting
        if sk.accept_when_held and state.machine_moved_at > -math.inf and own:
            self._advance(state, "accepted", t, q_seen, terrain, load, "held")
            return True
        return False

    # ------------------------------------------------------------------ observation
    def _observe(
        self, state: OperatorState, t: float, q_seen: tuple[float, ...], v_seen: tuple[float, ...]
    ) -> None:
        """Compare the perceived motion with what the recent levers call for: watch for a
        machine that holds a pushed lever back, and rely on the machine's own motion."""
        sk = self.skill
        if state.step < self.cmd_window[1]:
            return
        watch = sk.held_gain > 1.0 or sk.accept_when_held
        if sk.reliance == 0.0 and not watch:
            return
        # the levers of the response window: rows step - k (k = cmd_window[0]..[1]) of the
        # ring buffer
        window = [state.cmd[r] for r in self._window_rows[state.step % self.n_cmd]]
        effects = self.lever_model.effects(window)  # the window's extremes, once for both
        if watch:
            self._watch_hold(state, window, q_seen, v_seen, effects)
        unexplained, short = self.lever_model.explain(window, q_seen, v_seen, effects)
        if any(unexplained):
            # the machine moves by itself only once the motion has lasted ``persistence``
            if state.unexplained_since > t:
                state.unexplained_since = t
            if t - state.unexplained_since >= self.machine.persistence - 1e-9:
                state.machine_moved_at = t
        else:
            state.unexplained_since = math.inf
        if sk.reliance > 0.0:
            self._rely(state, t, unexplained, short)

    def _watch_hold(
        self,
        state: OperatorState,
        window: list[tuple[float, ...]],
        q_seen: tuple[float, ...],
        v_seen: tuple[float, ...],
        effects: list[tuple[float, float]],
    ) -> None:
        """Accumulate the time a pushed lever is held back (``held_time``, ``held_mask``;
        ``effects``: the lever model's :meth:`~sc_drake.operators.belief.LeverModel.effects`
        of ``window``)."""
        held = self.lever_model.held(window, q_seen, v_seen, effects)
        if any(held):
            state.held_time += self.dt
            state.held_mask = tuple(a or b for a, b in zip(state.held_mask, held, strict=True))
            # a lever the machine holds back is not one to slow down (overshoot_slowdown)
            state.slowdown = tuple(
                1.0 if h else f for f, h in zip(state.slowdown, held, strict=True)
            )

    # ------------------------------------------------------------------ reliance
    def _rely(
        self, state: OperatorState, t: float, unexplained: list[float], short: list[float]
    ) -> None:
        """Adopt part of the machine motion that the operator's own levers do not explain
        (``unexplained``, rad/s) and, while it has seen the machine move by itself, of what
        the machine held back (``short``, rad/s); both from
        :meth:`~sc_drake.operators.belief.LeverModel.explain`."""
        sk = self.skill
        m = self.machine
        if any(short) and t - state.machine_moved_at <= m.attribution_window:
            unexplained = [x + d for x, d in zip(unexplained, short, strict=True)]
        if not any(unexplained):
            return
        # drift <- clip(drift + reliance · unexplained · dt, ±bound), target <- clip(own target
        # + drift, joint limits), per joint in plain floats
        bound = sk.max_reliance_drift
        rel, dt = sk.reliance, self.dt
        drift = []
        target = []
        for d, u, own, lo, hi in zip(
            state.drift.tolist(),
            unexplained,
            self._own_floats(state),
            self._lower_list,
            self._upper_list,
            strict=True,
        ):
            d = d + rel * u * dt
            d = -bound if d < -bound else (bound if d > bound else d)
            drift.append(d)
            g = own + d
            target.append(lo if g < lo else (hi if g > hi else g))
        state.drift = np.array(drift)
        state.target = np.array(target)

    # ------------------------------------------------------------------ levers
    def _tempo_intent(
        self, state: OperatorState, t: float, q_seen: tuple[float, ...]
    ) -> list[float] | tuple[float, ...]:
        """The lever intent with the operator's tempo: revised only every
        ``intermittent_period`` (held in between), a lever held at zero for
        ``reversal_pause`` when its direction reverses, and capped at ``lever_limit``."""
        sk = self.skill
        period = sk.intermittent_period
        if period > 0.0 and t < state.next_sample:
            return state.held_intent
        intent = self._intent(state, t, q_seen)
        if t >= state.react_until and state.motion_from == math.inf:
            state.motion_from = t
        if sk.lever_limit < 1.0:
            cap = sk.lever_limit
            intent = [-cap if u < -cap else (cap if u > cap else u) for u in intent]
        if sk.reversal_pause > 0.0:
            signs, until, out = [], [], []
            for u, last, end in zip(intent, state.last_sign, state.reversal_until, strict=True):
                sign = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)
                if sign != 0.0 and last != 0.0 and sign != last:
                    end = t + sk.reversal_pause  # the direction reverses: pause first
                signs.append(sign if sign != 0.0 else last)
                until.append(end)
                out.append(0.0 if t < end else u)
            state.last_sign, state.reversal_until = tuple(signs), tuple(until)
            intent = out
        if period > 0.0:
            state.held_intent = tuple(intent)
            state.next_sample = t + period
        return intent

    def _intent(self, state: OperatorState, t: float, q_seen: tuple[float, ...]) -> list[float]:
        """Lever intent before noise and neuromuscular lag, 4 floats.

        Plain-float arithmetic per joint (the same operations, in the same order, as the
        vector form in the module docstring).
        """
        sk = self.skill
        if t < state.react_until:
            return [0.0, 0.0, 0.0, 0.0]
        if state.plan_pending:
            self._start_movement(state, t, q_seen)
        target = self._target_floats(state)
        qs = q_seen
        if not sk.coordinated:
            return self._sequential_levers(state, t, target, qs)
        gain = self._gain_list
        dur = state.plan_duration
        tau_now = (t - state.plan_t0) / dur
        tau_seen = (t - sk.perception_delay - state.plan_t0) / dur
        _, ds = min_jerk(tau_now)
        s_seen, _ = min_jerk(tau_seen)
        x = []
        for tg, p0, qi, vm, g, b in zip(
            target, state.plan_q0.tolist(), qs, self._v_max_list, gain, state.boost, strict=True
        ):
            delta = tg - p0
            x.append(delta * ds / (dur * vm) + g * b * ((p0 + delta * s_seen) - qi))
        return shape_levers(x, sk.lever_gamma, sk.deadband_compensation * self.machine.deadband)

    def _sequential_levers(
        self, state: OperatorState, t: float, target: list[float], qs: tuple[float, ...]
    ) -> list[float]:
        """The sequential (novice) law: ``u = K (q* - q̂)`` on at most ``max_active_joints``
        levers (longest time-to-go first), shaped, and slowed after overshoots; 4 floats."""
        sk = self.skill
        gain = self._gain_list
        err = [tg - qi for tg, qi in zip(target, qs, strict=True)]
        tols = self._tolerance_floats(state)[0]
        out = [abs(e) > 0.5 * tol for e, tol in zip(err, tols, strict=True)]
        active = state.active
        if any(a and not o for a, o in zip(active, out, strict=True)):
            active = state.active = tuple(a and o for a, o in zip(active, out, strict=True))
            state.next_switch = t + sk.switch_time
        free = (state.max_levers or sk.max_active_joints) - sum(active)
        if free > 0 and t >= state.next_switch:
            out_a = np.array(out)
            candidates = np.flatnonzero(out_a & ~np.array(active))
            if candidates.size:
                err_a = np.array(err)
                order = candidates[np.argsort(-np.abs(err_a[candidates]) / self.v_max[candidates])]
                taken = set(order[:free].tolist())
                active = state.active = tuple(a or i in taken for i, a in enumerate(active))
                if sk.overshoot_slowdown < 1.0:
                    self._note_overshoots(state, t, taken, err)
        boost = state.boost
        x = [g * b * e if a else 0.0 for g, b, e, a in zip(gain, boost, err, active, strict=True)]
        levers = shape_levers(x, sk.lever_gamma, sk.deadband_compensation * self.machine.deadband)
        if state.slowdown != _ONES4:  # only after an overshoot in this phase
            levers = slow_levers(levers, state.slowdown, self.machine.deadband)
        return levers

    def _note_overshoots(
        self, state: OperatorState, t: float, taken: set[int], err: list[float]
    ) -> None:
        """Record the direction in which each lever of ``taken`` is taken up at ``t`` (s;
        ``err``: the error per joint, rad). A lever taken up against its last direction in the
        phase has overshot its goal, and, unless the machine was seen moving by itself since
        that lever was last taken up (then the machine may have carried the joint past the
        goal), its ``slowdown`` is multiplied by ``overshoot_slowdown``."""
        signs, times, slow = list(state.drive_sign), list(state.drive_time), list(state.slowdown)
        for i in taken:
            sign = 1.0 if err[i] > 0.0 else -1.0
            if signs[i] * sign < 0.0 and state.machine_moved_at < times[i]:
                slow[i] *= self.skill.overshoot_slowdown
            signs[i], times[i] = sign, t
        state.drive_sign, state.drive_time, state.slowdown = tuple(signs), tuple(times), tuple(slow)
