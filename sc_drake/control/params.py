"""Parameters of the shared controller (frozen dataclasses, validated on construction).

One dataclass per component:

- :class:`JointSpace`: the joint space Ω (joint limits, rad), whose ranges normalise distances
  (eq. 14) and bound the AEHR (eq. 17).
- :class:`IntentParams`: the intent predictor (the paper defers it to its reference [5]; ours is
  described in :mod:`sc_drake.control.intent`).
- :class:`BlendParams`: DSC (eq. 11), OEM gain (eq. 13), blending (eq. 10) and the map from the
  prediction confidence to the blending weight p*.
- :class:`HstfParams` and :class:`AdjustParams`: HSTF (eq. 15), AEHR, SWAI (eq. 16) and
  Algorithm 2.

Units: angles rad, rates rad/s, time s; "normalised" means divided by the joint range (eq. 14),
so a normalised length of 1 spans the whole range of that joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sc_drake.machine.checks import (
    FINITE,
    Interval,
    Options,
    check,
    check_limits,
    check_vector,
    require_choice,
    require_fraction,
    require_nonnegative,
    require_positive,
    validate,
)
from sc_drake.machine.conventions import NOMINAL_RATES, NUM_JOINTS, VALVE_DEAD_BAND
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER

#: Full-command joint rates the controller assumes, rad/s, in joint order (``a = v_max ⊙ u_h``):
#: the machine's :data:`~sc_drake.machine.conventions.NOMINAL_RATES`.
DEFAULT_V_MAX: tuple[float, ...] = NOMINAL_RATES

SwaiMode = Literal["faithful", "deviation"]


def _rates(name: str, value) -> tuple[float, ...]:
    """Validate joint rates (4 values > 0, joint order) and return them as a tuple of floats."""
    return tuple(check_vector(name, value, positive=True).tolist())


def _dead_bands(name: str, value) -> tuple[float, ...]:
    """Validate a valve dead band per joint (4 fractions in [0, 1)) and return a float tuple."""
    db = tuple(float(x) for x in np.ravel(value))
    if len(db) != NUM_JOINTS or not all(0.0 <= x < 1.0 for x in db):
        raise ValueError(f"{name} must be {NUM_JOINTS} fractions in [0, 1), got {value!r}")
    return db


def _finite(name: str, value: float) -> None:
    check(name, value, FINITE)


@dataclass(frozen=True)
class JointSpace:
    """The joint space Ω: per-joint limits, rad, joint order (swing, boom, stick, bucket).

    Attributes:
        lower: lower joint limits, rad, 4 values.
        upper: upper joint limits, rad, 4 values, each > the lower limit.
    """

    lower: tuple[float, ...] = tuple(float(x) for x in JOINT_LOWER)
    upper: tuple[float, ...] = tuple(float(x) for x in JOINT_UPPER)

    def __post_init__(self) -> None:
        lo, hi = check_limits("JointSpace", self.lower, self.upper)
        object.__setattr__(self, "lower", tuple(lo.tolist()))
        object.__setattr__(self, "upper", tuple(hi.tolist()))

    @property
    def lower_array(self) -> np.ndarray:
        """Lower limits, rad, shape (4,)."""
        return np.array(self.lower)

    @property
    def upper_array(self) -> np.ndarray:
        """Upper limits, rad, shape (4,)."""
        return np.array(self.upper)

    @property
    def range_array(self) -> np.ndarray:
        """Joint ranges ``upper - lower``, rad, shape (4,): the denominator of eq. 14."""
        return np.array(self.upper) - np.array(self.lower)


#: The evidence models of the intent filter (:attr:`IntentParams.likelihood`).
INTENT_LIKELIHOODS = ("direction", "goal")


@dataclass(frozen=True)
class IntentParams:
    """Intent predictor (transition prior × action-direction likelihood; see ``intent.py``).

    Attributes:
        v_max: full-command joint rates, rad/s (action vector ``a = v_max ⊙ u_h``).
        direction_kappa: concentration κ_d of the direction likelihood
            ``exp(κ_d (cos θ_j − 1))``, dimensionless, ≥ 0 (0 ignores the action).
        smoothing_time: time constant τ of the exponential smoothing of the belief, s, ≥ 0;
            per tick ``b ← (1 − λ) b + λ P`` with ``λ = 1 − exp(−dt / τ)`` (τ = 0: no smoothing).
        idle_threshold: the operator is idle when ``max_r |u_h,r| <`` this (normalised axis
            units); the belief is then held (no new evidence).
        reach_radius: a subgoal is *reached* when ``max_r |q_r − λ_r| / range_r ≤`` this
            (normalised ∞-norm; 0.02 ≈ swing 6°, boom 2°, stick 2.4°, bucket 3.1°).
        visit_rule: when the last visited subgoal L changes. ``"region"``: as soon as the pose
            enters a subgoal's reach region. ``"pass"``: only once the operator is done with it
            — the pose is in the region *and* the operator's action no longer heads toward the
            subgoal (``cos θ ≤ pass_cos``, or the operator is idle). With ``"region"`` a region
            wide enough for a novice's imprecision makes the prediction move on while the
            operator is still working toward the subgoal; ``"pass"`` does not.
        pass_cos: the cosine below which the action counts as no longer heading toward the
            subgoal (``"pass"`` rule), in [-1, 1].
        prior_floor: candidates with transition probability ``T[L, j] ≤`` this get no mass
            (0 keeps every candidate with positive prior).
        proximity_sigma: optional σ of a proximity factor ``exp(−|d_j|² / 2σ²)`` on the
            normalised distance to each candidate; ``None`` disables it.
        belief_update: how the belief moves from tick to tick. ``"smoothing"`` (the original
            form): exponential smoothing of the instantaneous posterior ``T[L, :] · L_j``, and
            a restart from ``T[L, :]`` whenever L changes. ``"filter"``: a forward filter of
            the subgoal the operator seeks now, which accumulates evidence over time: per tick
            ``b ← (1 − h dt) b + h dt · b T'`` (the operator moves on from the subgoal it
            sought, to one of that subgoal's successors, at the rate h = ``switch_rate``; T'
            is T with the diagonal removed, the ``prior_floor`` applied, rows renormalised),
            then ``b ← normalise(b · L_j^(dt / evidence_time))``. L is still tracked (it is an
            output, read by the adjuster), but a change of L does not restart the belief; a
            hold release still does (Remark 3, L ← G). Under ``"filter"``,
            ``smoothing_time`` is not used.
        switch_rate: h, 1/s, > 0 (``"filter"`` only): the rate at which the operator is taken
            to move on to a successor of the subgoal it seeks; 1/h is the mean time the
            filter expects an operator to spend on one subgoal.
        evidence_time: τ_e, s, > 0 (``"filter"`` only): the per-tick likelihood is raised to
            ``dt / τ_e``, so a constant action gives the odds ``exp(κ_d Δcos · t / τ_e)``
            after t seconds, independently of the control period.
        near_radius: candidates within this normalised ∞-norm distance of the pose get the
            full direction likelihood (``cos θ_j = 1``): an operator at (the neighbourhood of)
            a subgoal makes small corrections in every direction, which say nothing against
            that subgoal. ≥ 0; 0 disables it (a candidate exactly at the pose keeps the
            neutral ``cos θ_j = 0``).
        switch_margin: hysteresis of the target, in belief units, in [0, 1): the target
            changes only when another subgoal's belief exceeds the current target's by more
            than this margin (0: the target is the argmax, the original form).
        release_restart: on a hold release (Remark 3: L ← G, the held target), restart the
            belief from ``T[G, :]`` (True, the original form), or keep the belief it had when
            the hold began (False), so the target moves on from G only when the operator's
            action says so: leaving the AEHR, or reaching G, does not mean the operator has
            finished with G (a novice's own goal is often outside the box of the identified
            subgoal, or beyond it).
        likelihood: the evidence each tick gives about the candidates (``"filter"`` only).
            ``"direction"``: the action-direction likelihood above (the operator's lever
            times ``v_max``, the near-radius lock, the proximity factor). ``"goal"``: a
            maximum-entropy goal likelihood of the *commanded* motion (Dragan & Srinivasa,
            IJRR 2013; Ziebart et al., AAAI 2008): the lever through the valve map (dead band
            removed, :func:`~sc_drake.machine.valve.lever_to_velocity`) times ``v_max``, in
            range-normalised units ``c`` (1/s), and for each candidate the rate at which that
            command shortens the way to it, ``s_j = c · d_j / max(|d_j|, reach_radius)``
            (``d_j = (λ_j − q) / range``); per tick ``L_j = exp(goal_rationality · s_j ·
            dt)``. A candidate at the pose gets no credit and no blame (no lock);
            ``direction_kappa``, ``near_radius``, ``proximity_sigma`` and ``evidence_time`` are
            not used.
        goal_rationality: β of the ``"goal"`` likelihood, per normalised distance (> 0): the
            odds between two candidates grow by ``e`` for each ``1 / β`` of difference in the
            way the command has shortened to them.
        arrival_rate: h_a, 1/s, ≥ 0 (``"goal"`` only): the hazard of moving on once the
            operator has arrived: while its levers are released (idle) and the pose is within
            ``reach_radius`` of a subgoal, the belief on that subgoal moves to its successors
            at this rate (reach, release, react). 0 switches it off (the belief is held while
            the operator is idle, as under ``"direction"``).
        valve_deadband: the valves' dead band per joint (fraction of the lever), for the
            ``"goal"`` likelihood's valve map; the controller built from a scenario takes the
            scenario's hydraulics.
        hold_release: a **departure** from Remark 3 (default False): during the AEHR hold the
            filter keeps updating its belief, and when a successor's belief exceeds the held
            target's by ``switch_margin`` the target moves to it, which ends the hold (the
            adjuster's :attr:`AdjustParams.release_on_retarget`, switched together); L becomes
            the subgoal that was held. ``"filter"`` only.
        joints: the joint space used to normalise directions and distances.

    How the values of the ``paper`` preset were chosen (``PAPER_INTENT`` in
    :mod:`sc_drake.control.presets`; ``docs/prediction.md`` has the measurements). They come
    from the prediction figures (target match, changes per cycle) of the BSC arm, 3 study
    novices × 9 cycles, and from operator facts; never from a sand outcome. The sweeps replay
    the pure predictor over the pose and command logged in BSC trials, then the chosen values
    were checked in closed loop.

    - ``belief_update="filter"``: with ``"smoothing"`` the belief restarts from the
      successors as soon as the pose enters a subgoal's region, while a novice, whose own goal
      lies ≈ 0.07–0.1 of the range from the identified subgoal, still works toward it there;
      the predicted target was the operator's intended subgoal 13 % of the assisted time on
      the BSC arm, and L was already that intended subgoal in most of the misses.
    - ``switch_rate=0.1`` 1/s: the filter expects ≈ 10 s on one subgoal, the order of the
      novices' phase times (medians 2.4–13 s); of 0.1, 0.3 and 1.0, 0.1 matched best.
    - ``evidence_time=0.6`` s: of 0.3, 0.6, 1.0 and 2.0 s, the best trade-off between the lag
      after a change of goal (≈ 12 % of match per second of lag) and flicker.
    - ``near_radius=0.06``: the predictor's ``reach_radius``, the same "at the subgoal" region;
      0.03 and 0.1 matched worse.
    - ``proximity_sigma=0.2`` and ``switch_margin=0.2``: both cut the changes per cycle (the
      largest per cycle from 2.9 K to 2.0 K) at the same match; of σ ∈ {0.1, 0.2, 0.3} and
      margins {0.2, 0.3}.
    - ``release_restart=False``: leaving the AEHR, or reaching G within the adjuster's 0.02,
      does not mean the operator is done with G (same operator fact as above), so the target
      moves on only on the evidence.

    The defaults of the new parameters (``"smoothing"``, ``near_radius=0``,
    ``switch_margin=0``, ``release_restart=True``) give the original predictor bit for bit
    (``TASK_INTENT``, the ``tuned`` preset).
    """

    v_max: tuple[float, ...] = DEFAULT_V_MAX
    direction_kappa: float = 4.0
    smoothing_time: float = 0.15
    idle_threshold: float = 0.05
    reach_radius: float = 0.02
    visit_rule: str = "region"
    pass_cos: float = 0.0
    prior_floor: float = 0.0
    proximity_sigma: float | None = None
    belief_update: str = "smoothing"
    switch_rate: float = 0.1
    evidence_time: float = 1.0
    near_radius: float = 0.0
    switch_margin: float = 0.0
    release_restart: bool = True
    likelihood: str = "direction"
    goal_rationality: float = 10.0
    arrival_rate: float = 0.0
    valve_deadband: tuple[float, ...] = VALVE_DEAD_BAND
    hold_release: bool = False
    joints: JointSpace = field(default_factory=JointSpace)

    def __post_init__(self) -> None:
        object.__setattr__(self, "v_max", _rates("IntentParams.v_max", self.v_max))
        if self.hold_release and self.belief_update != "filter":
            raise ValueError("IntentParams.hold_release needs belief_update 'filter'")
        require_choice(self, "likelihood", INTENT_LIKELIHOODS)
        if self.likelihood == "goal" and self.belief_update != "filter":
            raise ValueError("IntentParams.likelihood 'goal' needs belief_update 'filter'")
        require_positive(self, "goal_rationality")
        require_nonnegative(self, "arrival_rate")
        object.__setattr__(
            self, "valve_deadband", _dead_bands("IntentParams.valve_deadband", self.valve_deadband)
        )
        require_choice(self, "belief_update", ("smoothing", "filter"))
        require_positive(self, "switch_rate", "evidence_time")
        require_positive(self, "proximity_sigma", optional=True)
        require_nonnegative(
            self,
            "near_radius",
            "direction_kappa",
            "smoothing_time",
            "idle_threshold",
            "reach_radius",
        )
        validate(self, {"switch_margin": Interval(0, 1, closed="left")})
        if not isinstance(self.release_restart, bool):
            raise ValueError(
                f"IntentParams.release_restart must be a bool, got {self.release_restart!r}"
            )
        validate(
            self,
            {
                "visit_rule": Options(("region", "pass")),
                "pass_cos": Interval(-1, 1),
                "prior_floor": Interval(0, 1, closed="left"),
            },
        )
        if not isinstance(self.joints, JointSpace):
            raise ValueError(f"IntentParams.joints must be a JointSpace, got {type(self.joints)}")


#: Readings of eq. 12 (:attr:`BlendParams.oem_reading`).
OEM_READINGS = ("signed", "clamped")
#: Readings of δ_r in eq. 15 (:attr:`AdjustParams.edge_reading`).
EDGE_READINGS = ("full", "half")
#: The readings of the space eq. 10 blends in (``BlendParams.blend_space``).
BLEND_SPACES = ("lever", "velocity")


@dataclass(frozen=True)
class BlendParams:
    """DSC (eq. 11), OEM gain (eqs. 12–13), blending (eq. 10) and the confidence → p* map.

    Attributes:
        iota: DSC saturation ι (eq. 11), > 0; 1 puts u_a in [−1, 1] like u_h (paper §IV).
        nu: gain scale ν of ζ = ν ω (eq. 13), 1/rad, > 0. With ω = 1 the DSC slope at ε = 0 is
            ι ν / 2 = 4 per rad (saturating at ≈ 15–20° of error), "large for slow hydraulics".
        zeta_min: floor on the gain, 1/rad, ≥ 0, or ``None``. ``None`` is eq. 13 as written,
            ζ = ν ω for every ω, so an operator pushing away from the target (ω < 0) turns the
            DSC around (it then drives away from the target, with the operator). A number is a
            **departure** from eq. 13: ζ = max(ν ω, ζ_min); with 0 (the default) the
            assistance switches off for ω < 0 instead of turning into a negative gain.
        confidence_gate: c_min; p* = 0 when the confidence is below it.
        confidence_full: c_full > c_min; p* reaches p_max at and above it.
        p_max: cap on p* outside the AEHR, in [0, 1), so the operator keeps authority.
        p_hold: the fixed, operator-dominant p* inside the AEHR (Remark 3), in [0, 0.5).
        p_rate_limit: optional bound on |dp*/dt| outside the AEHR, 1/s (None: no limit).
        error_epsilon: below this error norm (rad) the closed-loop direction is undefined and
            the OEM is 0 (the robot is at the target).
        oem_reading: how eq. 12 is read (``"signed"`` or ``"clamped"``). ``"signed"``:
            ``ω = ā · a_CL / ‖a_CL‖ = ‖ā‖ cos θ``, negative when the operator pushes away
            from the predicted subgoal (the formula as printed). ``"clamped"``: ``ω = max(ā ·
            a_CL / ‖a_CL‖, 0)``, the words of the definition: "the magnitude of the portion of
            the operator's input effectively acting along the same direction as the
            closed-loop action". A reading, not a departure; the ``paper`` preset takes
            ``"clamped"`` (docs/paper_map.md gives the argument).
        alignment_weighting: if True, p* outside the AEHR is the confidence map times the
            alignment ``max(cos θ, 0) = max(ω / ‖ā‖, 0)`` of the operator's action with the
            closed-loop direction (eq. 12's angle). Eq. 10 scales the operator's own command
            by 1 − p*; when the operator does something other than seek the predicted subgoal
            (say, inserts the bucket before the predicted scoop), the plain map still takes
            up to p_max of its authority while the OEM makes u_a small, so the machine slows.
            With the weighting, the assistance yields as the action turns away. Default False
            (p* from the confidence alone, as the paper states).
        blend_space: what eq. 10 blends (``"lever"`` or ``"velocity"``), a reading.
            ``"lever"``: the two commands as valve commands, ``u_b = (1 − p*) u_h + p* u_a``,
            and u_b goes to the valves as it is (a lever inside the valve's dead band then
            moves nothing, however it is blended). ``"velocity"``: the paper's operator
            "commands the velocity of each excavator actuator" and its automatic control
            "generates input for each actuator, corresponding to the velocity of a hydraulic
            cylinder"; so each side stands for a velocity: u_h through the valve map
            (:func:`~sc_drake.machine.valve.lever_to_velocity`, dead band removed), u_a as the
            velocity fraction it is; the two are blended by eq. 10, and the blend is mapped
            back to a valve command with the dead band compensated
            (:func:`~sc_drake.machine.valve.velocity_to_lever`), the "proper affine
            transformation" to the actuation signal that the paper applies after blending.
            With p* = 0 both give u_h.
        valve_deadband: the valves' dead band per function (fraction of the lever), the map
            of the ``"velocity"`` space; the controller built from a scenario takes the
            scenario's hydraulics (:class:`~sc_drake.sim.controller.ExcavatorController`).
    """

    iota: float = 1.0
    nu: float = 8.0
    zeta_min: float | None = 0.0
    confidence_gate: float = 0.5
    confidence_full: float = 0.9
    p_max: float = 0.7
    p_hold: float = 0.3
    p_rate_limit: float | None = None
    error_epsilon: float = 1e-9
    alignment_weighting: bool = False
    oem_reading: str = "signed"
    blend_space: str = "lever"
    valve_deadband: tuple[float, ...] = VALVE_DEAD_BAND

    def __post_init__(self) -> None:
        require_choice(self, "blend_space", BLEND_SPACES)
        object.__setattr__(
            self, "valve_deadband", _dead_bands("BlendParams.valve_deadband", self.valve_deadband)
        )
        require_choice(self, "oem_reading", OEM_READINGS)
        for name in ("confidence_gate", "confidence_full", "p_max"):
            _finite(f"BlendParams.{name}", float(getattr(self, name)))
        require_positive(self, "iota", "nu", "error_epsilon")
        require_positive(self, "p_rate_limit", optional=True)
        if self.zeta_min is not None:
            require_nonnegative(self, "zeta_min")
        if not 0.0 <= self.confidence_gate < self.confidence_full <= 1.0:
            raise ValueError(
                "BlendParams needs 0 <= confidence_gate < confidence_full <= 1, got "
                f"{self.confidence_gate}, {self.confidence_full}"
            )
        # p_hold < 0.5: the hold blend stays operator-dominant (Remark 3)
        validate(
            self,
            {"p_max": Interval(0, 1, closed="left"), "p_hold": Interval(0, 0.5, closed="left")},
        )


@dataclass(frozen=True)
class HstfParams:
    """Hyperbolic slope transition function, eq. 15 (paper Fig. 7 values as defaults).

    Attributes:
        mu: μ ∈ (0, 1), the edge length (normalised) for far-apart subgoals.
        kappa: κ > 0, sharpness of the transition between δ = ξ d and δ = μ.
        xi: ξ ∈ (0, 1), slope for close subgoals.
    """

    mu: float = 0.2
    kappa: float = 20.0
    xi: float = 0.95

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mu) and 0.0 < self.mu < 1.0):
            raise ValueError(f"HstfParams.mu must be in (0, 1), got {self.mu}")
        require_positive(self, "kappa")
        if not (math.isfinite(self.xi) and 0.0 < self.xi < 1.0):
            raise ValueError(f"HstfParams.xi must be in (0, 1), got {self.xi}")


@dataclass(frozen=True)
class AdjustParams:
    """AEHR, SWAI (eq. 16), the update eq. 18 and Algorithm 2.

    Attributes:
        hstf: HSTF parameters (eq. 15).
        beta: SWAI skill weight β (eq. 16), dimensionless (``a`` is in rad/s), ≥ 0. The paper
            fixes it per study without giving a value; 0.1 is our default.
        edge_reading: what δ_r of eq. 15 measures, ``"full"`` (the box's full edge along joint
            r, the words "the edge lengths of Δ": the box is ``G_r ± δ_r range_r / 2``) or
            ``"half"`` (its half-edge, ``G_r ± δ_r range_r``: the reading under which "δ_r = d_r
            when close" with ξ ∈ (0, 1) is the largest box that keeps the last visited subgoal
            out). A reading, not a departure; ``paper`` takes ``"half"``.
        edge_floor: lower bound on δ_r, in δ's own units (a full or a half edge, by
            ``edge_reading``), normalised, ≥ 0. **A departure from the paper**, listed by
            :func:`~sc_drake.control.presets.departures` whenever it is > 0: eq. 15 gives
            δ_r ≈ ξ d_r → 0 on a joint where the last visited and the target subgoal (nearly)
            coincide, which makes the box (nearly) impossible to enter. The box edge is
            ``max(δ_r, edge_floor)``; 0 is the paper's form. Keep the smallest half-width it
            gives above ``reach_tolerance`` and the predictor's ``reach_radius`` (see
            :func:`check_compatible`) so the box is entered before the target counts as reached.
        floor_excludes_last: if True, the floor never puts the last visited subgoal L inside
            the box (Remark 1: a box that holds both subgoals shuts the prediction down). On the
            joint along which L lies farthest from G (normalised), the floored half-width is
            capped below ``d_r`` (at half-width ``d_r / 2`` under ``"full"``, ``ξ d_r`` under
            ``"half"``), so L stays outside along that joint; the other joints keep
            ``max(δ_r, edge_floor)``. Eq. 15's own δ never contains L under either reading
            (half-width ``δ_r / 2`` or ``δ_r``, both below d_r), so this only limits the floor:
            where the cap falls below the reach radius, Remark 1 wins over enterability (the
            rule that gives way; it happens only when L lies within ``reach_radius / ξ`` of G
            on every joint). False: the floor applies on every joint.
        reach_tolerance: the target G is *reached* (X = G in eq. 17) when
            ``max_r |q_r − G_r| / range_r ≤`` this (normalised ∞-norm).
        swai_mode: ``"faithful"`` integrates the whole action ``a`` (eq. 16, the default);
            ``"deviation"`` integrates only the part of ``a`` that does not drive toward the
            target: ``a − max(a·ê, 0) ê`` with ê the unit closed-loop direction ``(G − q)/|G − q|``
            (rad), i.e. the components orthogonal to and opposing the closed-loop action.
        clip_to_joint_space: clip an adjusted subgoal to the joint limits (keeps the set in Ω).
        release_on_retarget: a **departure** from Algorithm 2 (default False): inside the AEHR,
            a target that differs from the held one ends the visit like leaving the box (eq. 18,
            S ← False). It is the adjuster's half of the predictor's
            :attr:`IntentParams.hold_release`; the two are switched together.
        v_max: full-command joint rates, rad/s (``a = v_max ⊙ u_h``).
        joints: the joint space Ω.
    """

    hstf: HstfParams = field(default_factory=HstfParams)
    beta: float = 0.1
    edge_reading: str = "full"
    edge_floor: float = 0.06
    floor_excludes_last: bool = False
    reach_tolerance: float = 0.02
    swai_mode: SwaiMode = "faithful"
    clip_to_joint_space: bool = True
    release_on_retarget: bool = False
    v_max: tuple[float, ...] = DEFAULT_V_MAX
    joints: JointSpace = field(default_factory=JointSpace)

    def __post_init__(self) -> None:
        if not isinstance(self.hstf, HstfParams):
            raise ValueError(f"AdjustParams.hstf must be HstfParams, got {type(self.hstf)}")
        require_nonnegative(self, "beta", "reach_tolerance")
        require_fraction(self, "edge_floor")
        require_choice(self, "edge_reading", EDGE_READINGS)
        require_choice(self, "swai_mode", ("faithful", "deviation"))
        object.__setattr__(self, "v_max", _rates("AdjustParams.v_max", self.v_max))
        if not isinstance(self.joints, JointSpace):
            raise ValueError(f"AdjustParams.joints must be a JointSpace, got {type(self.joints)}")


def check_compatible(intent: IntentParams, adjust: AdjustParams) -> None:
    """Raise ValueError if the predictor and the adjuster parameters do not fit together.

    The predictor's reach region and the adjuster's "G reached" tolerance must both fit inside
    the smallest AEHR the floor allows (half-width ``edge_floor / 2`` under the ``"full"``
    reading, ``edge_floor`` under ``"half"``); otherwise a target could count as reached
    before the robot enters its AEHR, and no adjustment would ever be encoded. Both must use
    the same joint space.
    """
    half = adjust.edge_floor / 2.0 if adjust.edge_reading == "full" else adjust.edge_floor
    if adjust.edge_floor > 0 and not (intent.reach_radius < half and adjust.reach_tolerance < half):
        raise ValueError(
            f"reach radii (predictor {intent.reach_radius}, adjuster {adjust.reach_tolerance}) "
            f"must be below the smallest AEHR half-width {half} (edge_floor {adjust.edge_floor}, "
            f"{adjust.edge_reading} edge)"
        )
    if intent.joints != adjust.joints:
        raise ValueError("IntentParams.joints and AdjustParams.joints differ")
    if bool(intent.hold_release) != bool(adjust.release_on_retarget):
        raise ValueError(
            "IntentParams.hold_release and AdjustParams.release_on_retarget are one departure "
            f"and must be switched together, got {intent.hold_release} and "
            f"{adjust.release_on_retarget}"
        )
