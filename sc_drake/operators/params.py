"""Skill parameters of the simulated operators: a skilled preset and a novice population.

The paper's experiments (§VI) have one skilled operator (SO) who demonstrates the task and ten
novice operators (NOs). Here the difference between them is a set of human-operator parameters,
each documented with where its value comes from (the human-operator literature cited below);
**[est.]** marks engineering estimates that no source fixes exactly (chosen inside the ranges
the cited literature describes, and said so).

Sources:

- Reaction / perception delay: choice reaction time of novices 0.35–0.5 s, of experts
  0.2–0.25 s (the choice-RT literature; Hick–Hyman law). Reaction times are right-skewed with a
  coefficient of variation ≈ 0.1–0.3 (Luce, *Response Times*, 1986).
- Feedback law: McRuer's crossover model, ``Y_p Y_c ≈ ω_c e^{-jωτ_e} / (jω)`` (McRuer,
  "Man-Machine Systems", CRC EE Handbook 2000). The excavator is rate-controlled
  (``q̇ ≈ v_max u``, an integrator), so the operator adopts a pure gain ``K = ω_c / v_max`` with
  an effective delay τ_e; typical crossover-model values are ω_c ≈ 3–4 rad/s (expert) and
  1.5–2 rad/s (novice), τ_e ≈ 0.15–0.2 s (expert) and ≈ 0.35 s (novice). Here
  τ_e ≈ ``perception_delay + neuromuscular_lag``.
- Neuromuscular lag T_N ≈ 0.08–0.1 s (expert), 0.15 s (novice) (McRuer's precision model).
- Signal-dependent noise ``σ = σ₀ + k |u|``: σ₀/k = 0.02/0.05 (expert), 0.05/0.15 (novice)
  (the remnant, the part of the operator's output no linear model explains, is ≈ 10–20 % of
  the control variance in the manual-control literature).
- Levers at a time: experts 2–4 coordinated, novices 1 (sometimes 2), sequential (log-loader
  study, Ergonomics 36(8) 1993; Bernold 2007). Experts grade the lever along smooth
  minimum-jerk sub-movements (Flash & Hogan 1985); novices tend to bang-bang near full
  deflection, overshoot and correct (same sources).
- Patience: when the machine stops making progress toward the operator's goal, the operator
  notices after a few reaction times and either corrects or accepts the pose reached rather
  than pushing forever [est.: 1 s for the expert ≈ 4 choice RTs, 1.5–2.5 s for novices ≈ 4–5
  of their slower RTs].
- Reliance on automation: people partly go along with where an automated system takes them;
  whether they use the automation or their own control depends on their trust in it against
  their self-confidence (Lee & Moray, Int. J. Human-Computer Studies 40, 1994: a
  trust/self-confidence time-series model explained 61–87 % of the variance of automation use;
  de Vries, Midden & Bouwhuis, IJHCS 58, 2003: trust minus self-confidence predicted the choice
  of the automatic mode, with a bias toward one's own abilities), and novices are the ones prone
  to over-reliance ("misuse", complacency; Parasuraman & Riley, Human Factors 39, 1997;
  operators experienced with a vehicle relied less on its automation than novices, Sanchez,
  Fisk & Rogers 2006; in a trenching trade study novices gained most from machine automatics).
  Here ``reliance`` is the fraction of the machine's *unexplained* motion that the operator
  adopts into its goal (:meth:`sc_drake.operators.human.HumanOperator` step 'reliance'):
  motion its levers do not account for, and — while it sees the machine move by itself — a
  joint held back below what its lever calls for. No source gives a number for it; [est.] 0.2
  for the expert (high self-confidence), and a uniform 0.4–0.7 over novices (low
  self-confidence, so above one half on average, short of giving the goal away); the adopted
  shift is bounded (0.1 rad expert, 0.2–0.35 rad novice) because people keep a goal of their
  own. In manual mode the machine does what the levers say, so nothing is adopted (measured
  on the study's novices: at most 0.0006 rad of drift in any manual phase).
- Cut depth: the skilled operator cuts ≈ 0.03 m below the surface it sees, a cut of
  ≈ 0.03 m × 0.08 m (bucket width) × 0.15 m (drag) ≈ 0.36 L ≈ 0.58 kg ≈ 1.3 lb of sand, within
  the 1/12-scale bucket capacity 0.46–0.58 L (0.8–1.0 m³ at full size) and of the order of the
  paper's dirt per cycle (3.78–4.55 lb per three cycles, §VI-B); novices cut shallower and less
  evenly [est.].
- Target precision and tolerances [est.]: skill reduces the fitting error of positioning
  moves with RC construction machines (a Fitts'-law study). Operators judge
  a goal by what they see — where the cutting edge is and how the bucket is tilted — so the
  tolerance is a cutting-edge distance and a tilt: the expert works to ≈ 12 mm (≈ 15 cm at full
  size, a few teeth widths) and ≈ 0.05 rad (3°), novices to 25–40 mm and 0.08–0.15 rad, with
  larger errors in where they aim.
- Tempo (novices; each off in the skilled preset and in the hand-set population, and a free
  parameter of the calibration within the bounds of :data:`TEMPO_BOUNDS`):

  - *intermittent control*: people revise a tracking command in discrete events rather than
    continuously; event-driven intervals of 260–310 ms were measured in human pursuit
    tracking (event-driven intermittent control, n = 6; framework: Gawthrop et al., Biol.
    Cybern. 104, 2011). ``intermittent_period`` is that interval.
  - *pauses at reversals*: a refractory pause between successive corrections appears when the
    target reverses direction, 250 / 350 / 550 ms for zeroth-, first- and second-order
    systems (van de Kamp et al., PLoS Comput. Biol. 2013). A valve-controlled arm is a rate
    control with a lag, between first and second order; ``reversal_pause`` spans 0.25–0.55 s.
  - *idle share*: professional forwarder operators moved the crane during 74.8 % of loading
    time (Manner et al., Silva Fennica 50(3), 2016), idle about 25 %. ``pause_share`` is the
    share of each phase's time the operator adds as a pause before the next phase (after its
    reaction time); no novice figure is published [est.: 0.05–0.40, from little beyond the
    reaction times to well above the professionals' idle share].
  - *one function at a time*: trainees used about 1.8 crane functions at once after 5 h of
    simulator training (Polowy & Rutkowski, Forests 15:1277, 2024); moving one function at a
    time is the typical novice sign. ``single_function_share`` is the share of a two-lever
    novice's moves made with one lever: 0.2 gives 1.8 functions at once, 1.0 a single
    function always.
  - *partial lever use*: novices who do not deflect the lever fully; ``lever_limit`` caps the
    deflection. No published figure [est.: 0.6–1.0].
- Carry: operators curl the bucket back before the lift and carry it curled, so that the
  load stays in (equipment-handling guidance; no figure is published). The paper's novices
  were taught "the basics of excavator operation" from an instruction guide they could consult
  throughout, so every novice of the population carries curled
  (``NovicePopulation.carry_curled_share`` = 1); their tilt error still applies to the carry.
  ``carry_curled_share`` = 0 gives novices who carry at the task's carry pitch instead.
- Held by the machine (every operator, the same values; not drawn, so a population draws the
  same novices as before they existed). The machine *holds* the operator when, since its last
  progress toward the goal, a lever it pushed beyond the dead band got its joint moving slower
  than ``1 / slow_margin`` of the rate that lever calls for (the belief's own bound,
  :class:`~sc_drake.operators.belief.MachineBelief`) for ``held_share`` of its patience in all:
  the machine answered the lever with a fraction of its usual motion. The operator acts then,
  without waiting out the rest of its patience. Two behaviours follow, each judged from what
  the operator sees, never from a mode flag:

  - *push harder* (``held_gain``): operators adapt their own gain to the element they control,
    so that their loop keeps its crossover (McRuer & Krendel, AGARD-AG-188, 1974); a machine
    that answers with under a third of the expected rate has lost at least that factor of
    gain, so each correction of a held stall multiplies the gain of the held levers by
    ``held_gain`` = 3, the belief's ``slow_margin`` [est.: the size of one step; the lever
    saturates at full deflection]. The extra gain lasts until the phase ends.
  - *accept when held* (``accept_when_held``): users of shared control "may choose either to
    conform to the automation or override it" (Griffiths & Gillespie, Human Factors 47(3),
    2005); once its corrections (with the harder pushes) are spent and the machine still holds
    the pose against its lever, an operator who has seen the machine move by itself (it
    steers, so the pose is its choice) accepts the pose the machine holds, whatever share of
    the way it covered, rather than push until the phase times out [est.]. A machine never
    seen moving by itself is stuck, not assisting: the plain stall rule holds.

  Both acceptances that let the machine decide, this one and reliance's (it waits
  ``(1 − reliance)`` of its patience and accepts once it covered ``(1 − reliance)`` of its accept
  fraction), keep the operator's own goal (``keep_own_goal``): the pose must lie within
  ``max_reliance_drift`` of it on every joint, the most the operator ever lets the machine
  shift its goal. The machine decides how deep the bucket cuts or how far it curls, not
  whether the load reaches the truck: without the bound a novice of reliance 0.9 accepted the
  swing to the truck at 0.24 rad of 1.57 when the predicted target was still the lift's, and
  dumped the load beside the trench. The plain stall rule may apply the same bound
  (``each_joint_when_steered``, off by default): once the machine has been seen moving by
  itself in the phase, it then accepts a pose only within that bound or with every joint past
  its accept fraction of its own way, and otherwise keeps its levers on its goal. It stops
  swings to the truck that end at a fifth of the way, but measured on the study's 20 novices it
  turned 3 unscored cycles into 5 timeouts (docs/parameters.md), so it stays off.
  Two rules keep reliance's shortcut to what it is meant for (both on by default, measured
  in docs/parameters.md). *The stall clock starts with the operator's own movement*
  (``stall_after_own_motion``): reliance shortens the wait to ``(1 − reliance) · patience``,
  0.14–0.23 s for the novices of reliance near 0.9, less than their lever revision period
  (0.30 s) and their reaction time; progress seen while their levers are released does not
  start the clock, or a novice re-plans, releases its levers again and, under a blend that
  scales the assistance with the operator's effort (eq. 12), never moves before it gives up.
  *The stall rule keeps its own fraction* (``stall_full_fraction``): the fraction lowered by
  reliance belongs to the reliance rule, which also keeps the own goal; the plain stall rule
  accepts only once the operator's own ``accept_fraction`` of the way is covered, as it does
  in manual. *Waiting for the machine only near the own goal* (``wait_within_drift``) is
  offered and off by default, by measurement: reliance's shortened wait then applies only
  while the pose lies within ``max_reliance_drift`` of the own goal on every joint, where its
  acceptance may let the machine decide; farther off the operator keeps its own patience
  rather than re-plan, and release its levers for a reaction time, every fraction of a second
  (users of shared control override assistance that pulls away from their goal: Griffiths &
  Gillespie 2005; Aronson & Short, HRI 2024). On the study's 20 novices it shortened most
  assisted cycles and ended the one BSC/SA timeout it was traced on, but three other phases
  timed out (docs/parameters.md).
  ``held_share`` = 0.5 [est.]: half the patience is 0.75–1.25 s for novices, two to three of
  their reaction times, long enough to see that the lever moves nothing. With a machine that
  behaves as the operator believes (manual), a pushed lever never leaves its joint held this
  long, so neither behaviour fires there (measured: docs/parameters.md).
- Overshoots and spent corrections (every operator, the same values; not drawn):

  - *slow down after an overshoot* (``overshoot_slowdown`` = 0.5): operators adapt their own
    gain to the element they control so that their loop keeps its crossover (McRuer &
    Krendel 1974); a loop that overshoots has too much gain for its delay. A sequential
    operator who takes a lever up again in the opposite direction within one phase has seen
    its joint pass the goal; it then keeps only that share of the lever's deflection beyond
    the dead band it believes in (so of the joint's speed) for the rest of the phase, unless
    it has seen the machine move by itself since it last took that lever up (the machine
    may have carried the joint past the goal). An
    overshoot is about the speed times the operator's delay (perception, neuromuscular lag,
    a lever revision period: 0.5–0.7 s for the novices), so each halving halves the next
    overshoot, and a 0.2 rad swing overshoot is inside a novice's tolerance after five
    [est.: a halving is the size of one step]. The dead band stays the floor, so a slowed
    lever still moves its joint. A lever the machine holds back (*push harder*) is no
    longer slowed. Coordinated operators are not slowed: their law tracks a planned
    minimum-jerk reference that arrives at zero speed.
  - *keep pushing once the corrections are spent* (``persist_after_corrections``): each
    correction re-plans after a reaction time with the levers released; once
    ``max_corrections`` are spent and the stall rule may not accept the pose, the operator
    keeps its levers on its goal until it gets there or a timeout abandons the cycle,
    rather than re-plan every time its patience runs out (for a novice of reliance 0.9 the
    wait is a fifth of a second, so it released its levers most of the time and never
    pushed through a machine that held its lever back).
  - *a dump is done once the bucket is empty over the truck* (``dump_when_emptied``): the
    dump's job is to get the load into the truck. Once its patience has run out, or the
    machine holds it, the operator ends the dump if it sees the cutting edge over the truck
    bed, the bucket opened at least to its dump tilt and the load gone, wherever its own dump
    pose was (a swing to the truck accepted off its centre leaves the own dump pose beside
    the one the assistance holds).
- Timeouts: a phase that takes longer than ``phase_timeout`` or a cycle longer than
  ``cycle_timeout`` is abandoned and recorded as ``"timeout"`` [est.: about 3× the paper's
  slowest manual novice cycles, 45.53 ± 10.61 s, §VI-B, for novices].
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from sc_drake.machine.checks import (
    FINITE,
    NONNEGATIVE,
    Interval,
    Options,
    check,
    check_count,
    require_fraction,
    require_interval,
    require_nonnegative,
    require_positive,
    validate,
)


@dataclass(frozen=True)
class SkillParams:
    """Human-operator parameters of one simulated operator (units in brackets).

    Attributes:
        name: label, e.g. ``"skilled"`` or ``"novice:3"``.
        reaction_time: mean delay from a new goal (phase change, correction) to the first lever
            motion [s].
        reaction_time_cv: coefficient of variation of that delay (lognormal) [-].
        perception_delay: delay of the observed machine state in the feedback loop [s].
        crossover_frequency: ω_c of the crossover model; per-joint gain ω_c / v_max [rad/s].
        neuromuscular_lag: time constant T_N of the first-order lag from intent to lever [s].
        noise_base: σ₀, lever noise independent of the command [lever units].
        noise_gain: k, lever noise proportional to |u| [-].
        max_active_joints: levers moved at once (1–4).
        coordinated: plan multi-joint minimum-jerk sub-movements with velocity feedforward
            (skilled); otherwise compensatory feedback on the active joints only (novice).
        peak_lever: lever deflection at the planned peak speed of a coordinated move [-].
        lever_gamma: shaping exponent of the lever, ``u → sign(u)|u|^γ``; 1 is graded, < 1
            pushes toward full deflection (bang-bang tendency) [-].
        deadband_compensation: fraction of the machine's dead band the operator adds to a
            non-zero lever command (1: knows the dead band; 0: ignores it) [-].
        position_tolerance: how close the cutting edge must be to the goal [m].
        pitch_tolerance: how close the bucket tilt must be to the goal [rad]. Both become
            per-joint tolerances on the joint-space goal
            (:func:`sc_drake.operators.human.joint_tolerances`).
        target_position_noise: std of the error in where the operator aims the cutting edge [m].
        target_pitch_noise: std of the error in the bucket tilt it aims for [rad].
        depth_perception_noise: std of the error in the perceived surface height [m].
        penetration: intended cut depth below the perceived surface [m].
        switch_time: pause between finishing one lever and starting the next (sequential) [s].
        patience: time without progress toward the goal before the operator acts [s].
        max_corrections: re-planned attempts before the operator will accept a stalled pose.
        accept_fraction: the operator accepts a stalled pose if it has covered at least this
            fraction of the way to its goal [-].
        reliance: fraction of the machine's unexplained motion adopted into the goal [-].
        max_reliance_drift: bound on the adopted goal shift per joint [rad].
        dump_dwell: time the bucket is held open over the truck [s].
        dump_wait_max: longest wait for the bucket to empty when the load is observed [s].
        phase_timeout: longest time spent in one phase before the cycle is abandoned [s].
        cycle_timeout: longest cycle before it is abandoned [s].
        carry_curled: lift and carry the bucket as curled as the scoop left it (operating
            practice: the bucket is curled back before the lift and carried curled), instead
            of at the task's carry pitch.
        intermittent_period: the operator revises its lever intent only every this many s
            and holds it in between (0: continuously) [s].
        reversal_pause: a lever whose intended direction reverses is held at zero this long
            first (0: none) [s].
        pause_share: after each phase the operator pauses ``pause_share / (1 − pause_share)``
            times the phase's duration before reacting to the next goal, so that the pauses
            are that share of the time [-], in [0, 1).
        single_function_share: share of a multi-lever sequential operator's moves (each plan
            or correction) made with one lever only [-].
        lever_limit: largest lever deflection the operator uses [-], in (0, 1].
        held_gain: factor by which each correction of a held stall multiplies the gain of
            the held levers (push harder; 1: off) [-], >= 1.
        accept_when_held: once its corrections are spent, an operator who has seen the machine
            move by itself accepts the pose the machine holds against its lever (False: the
            plain stall rule only).
        overshoot_slowdown: each time a sequential operator takes a lever up again in the
            opposite direction within a phase (its joint overshot the goal), it multiplies
            that lever's deflection beyond the dead band it believes in by this factor for
            the rest of the phase, unless it saw the machine move by itself since it last
            took that lever up (slow down after an overshoot; 1: off) [-], in (0, 1].
        persist_after_corrections: once its corrections are spent and it may not accept the
            pose, the operator keeps its levers on its goal instead of re-planning (releasing
            its levers for a reaction time) each time its patience runs out (False: it keeps
            re-planning, the earlier rule).
        dump_when_emptied: in the dump phase, once its patience has run out or the machine
            holds it, the operator ends the dump if the cutting edge is over the truck bed,
            the bucket opened at least to its dump tilt and the observed load gone, wherever
            its own dump pose was (False: only at its own dump pose, the earlier rule).
        held_share: the operator is held when, since its last progress, a pushed lever was
            held back for this share of its patience [-], in (0, 1].
        keep_own_goal: an acceptance that lets the machine decide (reliance's, or of a held
            pose) needs the pose within ``max_reliance_drift`` of the operator's own goal on
            every joint (False: any pose, the earlier rule).
        each_joint_when_steered: after the machine was seen moving by itself in a phase, the
            stall rule accepts only a pose within ``max_reliance_drift`` of the own goal or
            with every joint past its accept fraction of its own way, and otherwise keeps its
            levers on its goal without a new plan (False, the default: the summed time-to-go
            alone, the earlier rule; measured in docs/parameters.md).
        stall_after_own_motion: while the machine is seen moving by itself (reliance's
            shortened wait), the stall clock starts no earlier than the operator's own
            movement: its first lever revision after its reaction time (False: from the last
            progress, which may fall inside the reaction time; the earlier rule).
        stall_full_fraction: the stall rule (corrections spent) accepts a pose once the
            operator's own ``accept_fraction`` of the way is covered (False: the fraction
            lowered by reliance while the machine is seen moving by itself; the earlier
            rule, which let a pose the reliance rule refused, beyond ``max_reliance_drift``
            of the own goal, through the stall rule).
        wait_within_drift: reliance shortens the wait for progress only while the pose lies
            within ``max_reliance_drift`` of the own goal on every joint (False, the default:
            wherever the machine is seen moving by itself; measured in docs/parameters.md).
    """

    name: str
    reaction_time: float
    reaction_time_cv: float
    perception_delay: float
    crossover_frequency: float
    neuromuscular_lag: float
    noise_base: float
    noise_gain: float
    max_active_joints: int
    coordinated: bool
    peak_lever: float
    lever_gamma: float
    deadband_compensation: float
    position_tolerance: float
    pitch_tolerance: float
    target_position_noise: float
    target_pitch_noise: float
    depth_perception_noise: float
    penetration: float
    switch_time: float
    patience: float
    max_corrections: int
    accept_fraction: float
    reliance: float
    max_reliance_drift: float
    dump_dwell: float
    dump_wait_max: float
    phase_timeout: float
    cycle_timeout: float
    carry_curled: bool = False
    intermittent_period: float = 0.0
    reversal_pause: float = 0.0
    pause_share: float = 0.0
    single_function_share: float = 0.0
    lever_limit: float = 1.0
    held_gain: float = 3.0
    accept_when_held: bool = True
    overshoot_slowdown: float = 0.5
    persist_after_corrections: bool = True
    dump_when_emptied: bool = True
    held_share: float = 0.5
    keep_own_goal: bool = True
    each_joint_when_steered: bool = False
    stall_after_own_motion: bool = True
    stall_full_fraction: bool = True
    wait_within_drift: bool = False

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in (
                "name",
                "coordinated",
                "carry_curled",
                "accept_when_held",
                "persist_after_corrections",
                "dump_when_emptied",
                "keep_own_goal",
                "each_joint_when_steered",
                "stall_after_own_motion",
                "stall_full_fraction",
                "wait_within_drift",
            ):
                continue
            check(f"SkillParams.{f.name}", getattr(self, f.name), FINITE)
        require_positive(
            self,
            "reaction_time",
            "crossover_frequency",
            "neuromuscular_lag",
            "peak_lever",
            "lever_gamma",
            "position_tolerance",
            "pitch_tolerance",
            "patience",
            "dump_wait_max",
            "phase_timeout",
            "cycle_timeout",
        )
        require_nonnegative(
            self,
            "reaction_time_cv",
            "perception_delay",
            "noise_base",
            "noise_gain",
            "target_position_noise",
            "target_pitch_noise",
            "depth_perception_noise",
            "penetration",
            "switch_time",
            "max_reliance_drift",
            "dump_dwell",
        )
        require_nonnegative(self, "intermittent_period", "reversal_pause")
        require_fraction(
            self,
            "peak_lever",
            "deadband_compensation",
            "accept_fraction",
            "reliance",
            "single_function_share",
        )
        validate(
            self,
            {
                "pause_share": Interval(0, 1, closed="left"),
                "lever_limit": Interval(0, 1, closed="right"),
                "held_gain": Interval(1, None),
                "overshoot_slowdown": Interval(0, 1, closed="right"),
                "held_share": Interval(0, 1, closed="right"),
                "max_active_joints": Options((1, 2, 3, 4)),
                "max_corrections": NONNEGATIVE,
            },
        )
        if self.dump_wait_max < self.dump_dwell:
            raise ValueError(
                f"SkillParams.dump_wait_max ({self.dump_wait_max}) must be >= dump_dwell "
                f"({self.dump_dwell})"
            )
        if self.phase_timeout > self.cycle_timeout:
            raise ValueError(
                f"SkillParams.phase_timeout ({self.phase_timeout}) must be <= cycle_timeout "
                f"({self.cycle_timeout})"
            )

    @property
    def effective_delay(self) -> float:
        """τ_e of the crossover model ≈ perception delay + neuromuscular lag, s."""
        return self.perception_delay + self.neuromuscular_lag


#: The skilled demonstrator (SO): the expert values of the module docstring's sources.
SKILLED = SkillParams(
    name="skilled",
    reaction_time=0.22,  # expert choice RT 0.2–0.25 s
    reaction_time_cv=0.15,  # RT CV 0.1–0.3 (Luce 1986), low end for a practised operator
    perception_delay=0.09,  # τ_e = 0.09 + 0.09 = 0.18 s, inside the expert 0.15–0.2 s
    crossover_frequency=3.5,  # expert ω_c 3–4 rad/s
    neuromuscular_lag=0.09,  # expert T_N 0.08–0.1 s
    noise_base=0.02,  # expert σ₀
    noise_gain=0.05,  # expert k
    max_active_joints=4,  # experts move 2–4 levers, coordinated
    coordinated=True,  # graded, smooth minimum-jerk sub-movements
    peak_lever=0.85,  # [est.] graded lever, short of full deflection at peak speed
    lever_gamma=1.0,  # graded (linear) lever use
    deadband_compensation=1.0,  # [est.] a practised operator knows where the valve opens
    position_tolerance=0.012,  # [est.] m
    pitch_tolerance=0.05,  # [est.] rad
    target_position_noise=0.004,  # [est.] m
    target_pitch_noise=0.03,  # [est.] rad
    depth_perception_noise=0.003,  # [est.] m
    penetration=0.03,  # cut depth, see module docstring
    switch_time=0.0,  # coordinated: no lever-by-lever pauses
    patience=1.0,  # [est.] ≈ 4 expert RTs
    max_corrections=1,
    accept_fraction=0.7,  # [est.] the expert accepts only a pose close to its goal
    reliance=0.2,  # [est.] low reliance: high self-confidence (Lee & Moray 1994)
    max_reliance_drift=0.1,  # [est.] rad
    dump_dwell=0.3,  # [est.] s
    dump_wait_max=1.5,  # [est.] s
    phase_timeout=20.0,  # [est.] s
    cycle_timeout=60.0,  # [est.] s, ≈ 3× an expert cycle
)


#: Source bounds of the novices' tempo values (module docstring), field → (low, high).
TEMPO_BOUNDS: dict[str, tuple[float, float]] = {
    "intermittent_period": (0.26, 0.31),  # s, event-driven intermittent control
    "reversal_pause": (0.25, 0.55),  # s, refractoriness, zeroth to second order
    "pause_share": (0.05, 0.40),  # [est.] around the professionals' 25 % idle
    "single_function_share": (0.2, 1.0),  # 1.8 functions at once after 5 h ... one
    "lever_limit": (0.6, 1.0),  # [est.]
}
#: The value of each tempo field that switches it off.
TEMPO_OFF: dict[str, float] = {
    "intermittent_period": 0.0,
    "reversal_pause": 0.0,
    "pause_share": 0.0,
    "single_function_share": 0.0,
    "lever_limit": 1.0,
}


@dataclass(frozen=True)
class NovicePopulation:
    """Distribution of novice operators (NOs); :meth:`sample` draws one by its seed.

    Each ``(low, high)`` pair is a uniform range (values per the module docstring: the novice
    values of its sources, and [est.] ranges around them). ``two_lever_probability`` is
    the share of novices who move two levers at once ("1 (sometimes 2)").
    """

    reaction_time: tuple[float, float] = (0.35, 0.50)  # novice choice RT
    reaction_time_cv: tuple[float, float] = (0.2, 0.3)  # RT CV (Luce 1986), higher for novices
    perception_delay: tuple[float, float] = (0.17, 0.22)  # τ_e ≈ 0.3–0.39 s with T_N (≈ 0.35)
    crossover_frequency: tuple[float, float] = (1.5, 2.0)  # novice ω_c
    neuromuscular_lag: tuple[float, float] = (0.13, 0.17)  # novice T_N ≈ 0.15 s
    noise_base: tuple[float, float] = (0.04, 0.06)  # novice σ₀ ≈ 0.05
    noise_gain: tuple[float, float] = (0.10, 0.20)  # novice k ≈ 0.15
    two_lever_probability: float = 0.3  # [est.] "1 (sometimes 2)"
    lever_gamma: tuple[float, float] = (0.5, 0.8)  # [est.] bang-bang tendency
    deadband_compensation: tuple[float, float] = (0.0, 0.5)  # [est.]
    position_tolerance: tuple[float, float] = (0.025, 0.04)  # [est.] m
    pitch_tolerance: tuple[float, float] = (0.08, 0.15)  # [est.] rad
    target_position_noise: tuple[float, float] = (0.010, 0.020)  # [est.] m
    target_pitch_noise: tuple[float, float] = (0.08, 0.15)  # [est.] rad
    depth_perception_noise: tuple[float, float] = (0.005, 0.010)  # [est.] m
    penetration: tuple[float, float] = (0.015, 0.03)  # [est.] shallower than the expert
    switch_time: tuple[float, float] = (0.2, 0.4)  # [est.] ≈ a choice RT between levers
    patience: tuple[float, float] = (1.5, 2.5)  # [est.] ≈ 4–5 novice RTs
    max_corrections: int = 2
    accept_fraction: tuple[float, float] = (0.4, 0.6)  # [est.] accepts sooner
    reliance: tuple[float, float] = (0.4, 0.7)  # [est.] over-reliance (Parasuraman & Riley)
    max_reliance_drift: tuple[float, float] = (0.2, 0.35)  # [est.] rad
    dump_dwell: tuple[float, float] = (0.4, 0.8)  # [est.] s
    dump_wait_max: float = 2.0  # [est.] s
    phase_timeout: float = 30.0  # [est.] s
    cycle_timeout: float = 120.0  # [est.] s, ≈ 3× the paper's slow manual cycles
    # Tempo (module docstring): off in the hand-set population; the calibration fits their
    # centres within TEMPO_BOUNDS. Drawn after every other value, so that a population without
    # them draws the same novices as before they existed.
    intermittent_period: tuple[float, float] = (0.0, 0.0)  # s
    reversal_pause: tuple[float, float] = (0.0, 0.0)  # s
    pause_share: tuple[float, float] = (0.0, 0.0)
    single_function_share: tuple[float, float] = (0.0, 0.0)
    lever_limit: tuple[float, float] = (1.0, 1.0)
    # Share of novices who carry the bucket curled (module docstring, "Carry"); drawn after
    # the tempo, for the same reason.
    carry_curled_share: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if isinstance(getattr(self, f.name), tuple):
                require_interval(self, f.name)
        require_fraction(self, "two_lever_probability", "carry_curled_share")
        for name, (low, high) in TEMPO_BOUNDS.items():
            lo, hi = getattr(self, name)
            off = TEMPO_OFF[name]
            if (lo, hi) != (off, off) and not (low - 1e-12 <= lo and hi <= high + 1e-12):
                raise ValueError(
                    f"NovicePopulation.{name} range ({lo}, {hi}) must lie inside its source "
                    f"bounds [{low}, {high}] (or be ({off}, {off}): off)"
                )

    def sample(self, seed: int) -> SkillParams:
        """Draw one novice operator.

        Args:
            seed: non-negative integer; the same seed gives the same novice.

        Returns:
            :class:`SkillParams` named ``"novice:<seed>"``.
        """
        check_count("seed", seed, minimum=0)
        rng = np.random.default_rng([int(seed), 0x5EED])

        def u(rng_range: tuple[float, float]) -> float:
            return float(rng.uniform(rng_range[0], rng_range[1]))

        return SkillParams(
            name=f"novice:{int(seed)}",
            reaction_time=u(self.reaction_time),
            reaction_time_cv=u(self.reaction_time_cv),
            perception_delay=u(self.perception_delay),
            crossover_frequency=u(self.crossover_frequency),
            neuromuscular_lag=u(self.neuromuscular_lag),
            noise_base=u(self.noise_base),
            noise_gain=u(self.noise_gain),
            max_active_joints=2 if rng.random() < self.two_lever_probability else 1,
            coordinated=False,
            peak_lever=1.0,
            lever_gamma=u(self.lever_gamma),
            deadband_compensation=u(self.deadband_compensation),
            position_tolerance=u(self.position_tolerance),
            pitch_tolerance=u(self.pitch_tolerance),
            target_position_noise=u(self.target_position_noise),
            target_pitch_noise=u(self.target_pitch_noise),
            depth_perception_noise=u(self.depth_perception_noise),
            penetration=u(self.penetration),
            switch_time=u(self.switch_time),
            patience=u(self.patience),
            max_corrections=self.max_corrections,
            accept_fraction=u(self.accept_fraction),
            reliance=u(self.reliance),
            max_reliance_drift=u(self.max_reliance_drift),
            dump_dwell=u(self.dump_dwell),
            dump_wait_max=self.dump_wait_max,
            phase_timeout=self.phase_timeout,
            cycle_timeout=self.cycle_timeout,
            # drawn last (see the fields)
            intermittent_period=u(self.intermittent_period),
            reversal_pause=u(self.reversal_pause),
            pause_share=u(self.pause_share),
            single_function_share=u(self.single_function_share),
            lever_limit=u(self.lever_limit),
            carry_curled=bool(rng.random() < self.carry_curled_share),
        )


NOVICE_POPULATION = NovicePopulation()


def novice(seed: int, population: NovicePopulation = NOVICE_POPULATION) -> SkillParams:
    """The novice operator drawn from ``population`` with ``seed``."""
    return population.sample(seed)


def with_overrides(skill: SkillParams, **changes: object) -> SkillParams:
    """A copy of ``skill`` with some fields changed (validated again)."""
    return replace(skill, **changes)
