"""Named presets of the shared controller: ``paper`` (the equations as written) and ``tuned``.

A preset is one :class:`SharedControlParams` (intent prediction, DSC/OEM blending, AEHR/HSTF/
SWAI adjustment). Every command that runs shared control takes ``--preset`` and records the
preset's name and values in its output.

``paper``: the paper's equations as written, with only what the paper leaves open filled in.

- eq. 10 with p* from the prediction confidence alone (no alignment weighting), blending the
  velocities the two commands stand for (``blend_space="velocity"``): the paper's operator
  "commands the velocity of each excavator actuator", its automatic control "generates input
  for each actuator, corresponding to the velocity of a hydraulic cylinder", and the blended
  input "then gets mapped to the required range of the physical actuation signals": the map
  to the valve (its dead band included) comes after the blend, so a lever inside the dead
  band is no velocity demand, and a small blended velocity still opens the valve;
- eq. 12 read as the words define the OEM, "the magnitude of the portion of the operator's
  input effectively acting along the same direction as the closed-loop action":
  ω = max(ā · ê, 0) (``oem_reading="clamped"``), then eq. 13 as written, ``ζ = ν ω``
  (``zeta_min=None``);
- AEHR edges from eqs. 14–15 with δ_r read as the box's half-edge (``edge_reading="half"``:
  "δ_r = d_r when the subgoals are close", with ξ < 1, is then the largest box that keeps the
  last visited subgoal out, Remark 1's concern); the smallest floor that keeps the box
  enterable before its target counts as reached (``edge_floor`` 0.065, just above the reach
  radius 0.06; see :func:`~sc_drake.control.params.check_compatible`), a departure
  (:func:`departures` lists it), and never one that puts the last visited subgoal inside the
  box (Remark 1, ``floor_excludes_last``);
- SWAI eq. 16 as written (the whole action inside the AEHR, ``swai_mode="faithful"``), β = 0.05;
- Remark 3: inside the AEHR, prediction held, p* fixed at 0.3 < 0.5, ω frozen.

``tuned``: the task settings the project used before the ``paper`` preset existed, with two
departures from the equations (both measured, see :data:`TUNED`): p* weighted by the action's
alignment with the assistance, and ζ = max(ν ω, 0); and an AEHR floor of 0.15 of the range on
every joint.

Intent prediction (the paper defers it to its reference [5]; ours is in
:mod:`sc_drake.control.intent`): both presets use a reach region of 0.06 of the range with the
``"pass"`` visit rule and a prior floor 0.05 (successors only), measured on novice poses (a
novice's poses scatter more than the module default 0.02 allows); ``paper`` adds the forward
filter over the sought subgoal (:data:`PAPER_INTENT`, chosen on prediction quality alone),
``tuned`` keeps the earlier per-tick smoothing (:data:`TASK_INTENT`). ``paper`` now scores the
candidates with the goal likelihood of the commanded motion and an arrival hazard
(:data:`GOAL_INTENT`); the direction filter stays as :data:`PAPER_INTENT`.

What both share, and where it comes from (none of it is chosen from a study's outcome):

- ν = 20: the paper chooses "a larger ν" for slow hydraulics; with ω = 1 the DSC slope at
  ε = 0 is ι ν / 2 = 10 per rad, saturating at ≈ 6° of error;
- p_max = 0.8 (the operator keeps at least 20 % of its authority);
- β = 0.05: the control experiment against creep (a trench reset to its initial shape after
  every cycle, so no subgoal should move): with β = 0.1 the largest subgoal displacement after
  9 cycles of novice:3 was 0.138 of the joint range, with 0.03 it was 0.065.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from sc_drake.control.params import (
    AdjustParams,
    BlendParams,
    IntentParams,
    check_compatible,
)

#: Names of the presets, in the order the CLI lists them (the first is the default).
PRESET_NAMES: tuple[str, ...] = ("paper", "tuned")

#: Intent prediction of the excavator task (both presets).
TASK_INTENT = IntentParams(reach_radius=0.06, prior_floor=0.05, visit_rule="pass")

#: Intent prediction of the ``paper`` preset: :data:`TASK_INTENT` with the forward filter of
#: the sought subgoal (``docs/prediction.md``; the values were chosen from the prediction
#: figures of the BSC arm, 3 novices x 9 cycles, and from operator facts, never from a sand
#: outcome): the switch rate 0.1/s (an operator is expected to stay ~10 s on one subgoal, the
#: order of a novice's phase times, 2.4-13 s median; best of 0.1/0.3/1.0), the evidence time
#: 0.6 s (best trade-off of 0.3/0.6/1.0/2.0 s between lag and flicker, with the margin), the
#: near radius equal to the reach radius 0.06 (the same "at the subgoal" region; 0.03 and 0.1
#: were worse), the proximity factor sigma 0.2 and the target margin 0.2 (both cut the changes
#: per cycle at the same match), and no restart on a hold release (leaving the AEHR or reaching
#: G does not mean that a novice, whose own goal lies 0.07-0.1 of the range from the subgoal,
#: is done with it).
PAPER_INTENT = replace(
    TASK_INTENT,
    belief_update="filter",
    switch_rate=0.1,
    evidence_time=0.6,
    near_radius=0.06,
    proximity_sigma=0.2,
    switch_margin=0.2,
    release_restart=False,
)


#: Intent prediction of the ``paper`` preset, the goal filter (``likelihood="goal"``,
#: :mod:`sc_drake.control.intent` step 4'): the forward filter of :data:`PAPER_INTENT` (its
#: switch rate, target margin, reach region and visit rule) with the maximum-entropy
#: likelihood of the commanded motion and the hazard of moving on after arriving, and no
#: near-radius lock or proximity factor. β = 10 and the arrival rate 1 /s were chosen on the
#: tuning seeds (study master seed 7, 8 novices; the match while a lever moves, within 2 K
#: changes a cycle and 0.5 s of median lag; docs/prediction.md), never on the study's own.
GOAL_INTENT = replace(
    PAPER_INTENT,
    likelihood="goal",
    near_radius=0.0,
    proximity_sigma=None,
    goal_rationality=10.0,
    arrival_rate=1.0,
)


@dataclass(frozen=True)
class SharedControlParams:
    """Parameters of the shared controller, fixed once per run or study (paper §VI-B).

    Attributes:
        intent: the intent predictor.
        blend: DSC (eq. 11), OEM (eqs. 12–13), blending (eq. 10), Remark 3's p_hold.
        adjust: AEHR (eqs. 14–15, 17), SWAI (eq. 16), eq. 18.
        name: the preset this came from (``"paper"``, ``"tuned"``, or a variant's name).
    """

    intent: IntentParams = GOAL_INTENT
    blend: BlendParams = BlendParams(
        nu=20.0, p_max=0.8, zeta_min=None, oem_reading="clamped", blend_space="velocity"
    )
    adjust: AdjustParams = AdjustParams(
        edge_reading="half",
        edge_floor=0.065,
        floor_excludes_last=True,
        beta=0.05,
        swai_mode="faithful",
    )
    name: str = "paper"

    def __post_init__(self) -> None:
        if not isinstance(self.intent, IntentParams):
            raise ValueError(f"intent must be IntentParams, got {type(self.intent).__name__}")
        if not isinstance(self.blend, BlendParams):
            raise ValueError(f"blend must be BlendParams, got {type(self.blend).__name__}")
        if not isinstance(self.adjust, AdjustParams):
            raise ValueError(f"adjust must be AdjustParams, got {type(self.adjust).__name__}")
        check_compatible(self.intent, self.adjust)

    def describe(self) -> dict:
        """A JSON-able listing (name and every value)."""
        return _clean(asdict(self))

    def variant(self, name: str, **changes) -> SharedControlParams:
        """A copy named ``name`` with ``blend=``/``adjust=``/``intent=`` field changes, e.g.
        ``variant("no_swai", adjust={"beta": 0.0})``."""
        parts = {}
        for part, values in changes.items():
            if part not in ("intent", "blend", "adjust"):
                raise ValueError(f"variant: unknown part {part!r} (intent, blend or adjust)")
            parts[part] = replace(getattr(self, part), **values)
        return replace(self, name=name, **parts)


def _clean(v):
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


#: ``paper``: the equations as written (see the module docstring).
PAPER = SharedControlParams()

#: ``tuned``: the earlier task settings. Measured on 4 novices × 3 cycles (manual → bsc): mean
#: cycle time 34.3 → 31.1 s and dirt per 3 cycles 0.81 → 1.07 kg with the alignment weighting;
#: 35.2 s and 0.83 kg without it. The 0.15 floor was chosen for the predictor's reach region
#: (0.06, so the floor must exceed 0.12) with margin.
TUNED = SharedControlParams(
    intent=TASK_INTENT,
    blend=BlendParams(nu=20.0, p_max=0.8, alignment_weighting=True, zeta_min=0.0),
    adjust=AdjustParams(edge_floor=0.15, beta=0.05),
    name="tuned",
)

PRESETS: dict[str, SharedControlParams] = {"paper": PAPER, "tuned": TUNED}


def preset(name: str) -> SharedControlParams:
    """The preset called ``name`` (one of :data:`PRESET_NAMES`).

    Raises:
        ValueError: for any other name.
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"preset must be one of {', '.join(PRESET_NAMES)}, got {name!r}") from None


def departures(params: SharedControlParams) -> dict[str, bool]:
    """Which departures from the paper's text are switched on in ``params``.

    Keys: ``alignment_weighting`` (eq. 10's p* not from the confidence alone),
    ``zeta_floor`` (eq. 13 floored for ω < 0), ``edge_floor`` (a lower bound on the AEHR edge
    that eq. 15 does not have), ``floor_contains_last`` (an AEHR floor that may put the last
    visited subgoal inside the box, against Remark 1), ``swai_deviation`` (eq. 16 integrates
    only part of the action), ``hold_release`` (Remark 3's hold ends when the filter, still
    running, moves the target on). A reading of an ambiguous passage (:func:`readings`) is not a
    departure.
    """
    b, a = params.blend, params.adjust
    return {
        "alignment_weighting": bool(b.alignment_weighting),
        "zeta_floor": b.zeta_min is not None,
        "edge_floor": a.edge_floor > 0.0,
        "floor_contains_last": a.edge_floor > 0.0 and not a.floor_excludes_last,
        "swai_deviation": a.swai_mode != "faithful",
        "hold_release": bool(params.intent.hold_release),
    }


def readings(params: SharedControlParams) -> dict[str, str]:
    """The reading ``params`` takes of each passage of the paper that allows two
    (docs/paper_map.md quotes the words for each): ``oem`` (eq. 12, ``"signed"`` or
    ``"clamped"``), ``aehr_edge`` (eq. 15's δ_r, ``"full"`` or ``"half"``) and ``blend_space``
    (what eq. 10 blends, ``"lever"`` or ``"velocity"``)."""
    return {
        "oem": params.blend.oem_reading,
        "aehr_edge": params.adjust.edge_reading,
        "blend_space": params.blend.blend_space,
    }
