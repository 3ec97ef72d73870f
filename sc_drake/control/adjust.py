"""Subgoal adjustment: Algorithm 2 as a state machine with SWAI (eq. 16) and eq. 18 (pure numpy).

Per control tick, with pose X = q, operator command u_h, the predictor's target G (index) and
last visited subgoal L (index):

- **S = False** (outside the AEHR; the predictor runs, blending is dynamic). If G and L are
  known and distinct, build the AEHR Ω ∩ Δ around G with HSTF edge lengths from L
  (:func:`sc_drake.control.hstf.aehr_box`, eqs. 14–15, 17). If X is inside it, set S = True,
  remember k = G, freeze the box (the target is held, so its AEHR does not change) and start
  ρ = 0 — and process the "S = True" branch in the same tick.
- **S = True** (inside; Remark 3: prediction held, static blending). If X has left the box or
  G is reached (``max_r |X_r − G_r| / range_r ≤ reach_tolerance``, i.e. X = G of eq. 17), apply
  eq. 18 ``λ_k ← λ_k + ρ`` (clipped to the joint limits if configured) and set S = False.
  Otherwise integrate eq. 16 by the rectangle rule on the tick: ``ρ ← ρ + β a(t) dt`` with
  ``a = v_max ⊙ u_h`` (rad/s), so ρ is in rad.

The output ``hold`` is S. The indicator of eq. 17 is evaluated at the tick's pose: a tick at
which X is outside Ω ∩ Δ or at G contributes nothing.

With ``release_on_retarget`` (a departure, off by default), a target input that differs from
the held k also ends the visit (eq. 18, S = False): the predictor's hold release.

Guard (*ours*): after a release, the same subgoal is not re-armed while it is still the target
input (the predictor sees the release one tick later and moves on); this avoids re-entering
the AEHR of a subgoal that was just reached.

SWAI variant behind ``AdjustParams.swai_mode`` (the faithful form is the default):
``"deviation"`` integrates ``a − max(a·ê, 0) ê`` with ê the unit closed-loop direction
``(G − X) / ‖G − X‖`` (rad), dropping the component of the operator's action that merely
approaches the target (which otherwise walks the subgoal along the task path each cycle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sc_drake.control.hstf import aehr_half_widths
from sc_drake.control.params import AdjustParams
from sc_drake.control.subgoals import ImmutableValue, SubgoalSet
from sc_drake.control.validation import check_command, check_dt, check_index
from sc_drake.machine.checks import check_vector

_NO_BOX = np.full(4, np.nan)
_NO_BOX.setflags(write=False)


@dataclass(frozen=True, eq=False)
class AdjusterState(ImmutableValue):
    """State of :class:`SubgoalAdjusterCore` (immutable).

    Attributes:
        subgoals: the current (adjusted) subgoal set.
        in_aehr: Algorithm 2's flag S.
        index: k, the subgoal whose AEHR the robot is in (-1 when S is False).
        box_lo, box_hi: (4,) rad, the current AEHR Ω ∩ Δ (frozen while S); NaN when there is
            none (target or last visited unknown, or equal).
        rho: (4,) rad, the SWAI integral ρ of the current visit (zeros when S is False).
        released: the subgoal released last, not re-armed while it stays the target (-1: none).
        num_updates: how many times eq. 18 has been applied.
        last_shift: (4,) rad, the ρ applied by the last eq. 18 update (zeros before any).
    """

    subgoals: SubgoalSet
    in_aehr: bool = False
    index: int = -1
    box_lo: np.ndarray = field(default_factory=lambda: _NO_BOX)
    box_hi: np.ndarray = field(default_factory=lambda: _NO_BOX)
    rho: np.ndarray = field(default_factory=lambda: np.zeros(4))
    released: int = -1
    num_updates: int = 0
    last_shift: np.ndarray = field(default_factory=lambda: np.zeros(4))

    def __post_init__(self) -> None:
        for arr in (self.box_lo, self.box_hi, self.rho, self.last_shift):
            arr.setflags(write=False)


class SubgoalAdjusterCore:
    """Algorithm 2 with AEHR/HSTF/SWAI (see the module docstring).

    Args:
        params: :class:`AdjustParams`.
    """

    def __init__(self, params: AdjustParams | None = None) -> None:
        self.params = params if params is not None else AdjustParams()
        j = self.params.joints
        self._lower = j.lower_array
        self._upper = j.upper_array
        self._range = j.range_array
        self._v_max = np.array(self.params.v_max)
        self._v_max_list = self._v_max.tolist()
        self._range_list = self._range.tolist()
        # (subgoal array, its AEHR boxes (read-only) by (target, last visited)), for the last
        # array seen; replaced as a whole, so a reader never mixes two arrays' boxes
        self._boxes: tuple[np.ndarray | None, dict[tuple[int, int], tuple]] = (None, {})

    def initial_state(self, subgoals) -> AdjusterState:
        """S = False with the given (nominal) subgoal set."""
        return AdjusterState(subgoals=SubgoalSet.from_any(subgoals))

    def box(self, target: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ω ∩ Δ around ``target`` sized from ``last`` (both (4,) rad); (lo, hi) in rad."""
        prm = self.params
        d = np.abs(target - last) / self._range  # eq. 14
        half = aehr_half_widths(d, prm) * self._range  # eq. 15 (+ floor), by the edge reading
        return np.maximum(target - half, self._lower), np.minimum(target + half, self._upper)

    def _cached_box(self, goals: np.ndarray, target: int, last: int) -> tuple:
        """:meth:`box` of subgoals ``target`` and ``last`` of ``goals`` (K, 4), computed once
        per subgoal array (a set is never changed in place: eq. 18 makes a new one)."""
        cached_goals, boxes = self._boxes
        if cached_goals is not goals:
            cached_goals, boxes = self._boxes = (goals, {})
        box = boxes.get((target, last))
        if box is None:
            box = self.box(goals[target], goals[last])
            for a in box:
                a.setflags(write=False)
            boxes[(target, last)] = box
        return box

    def reached(self, q: np.ndarray, goal: np.ndarray) -> bool:
        """X = G of eq. 17: ``max_r |q_r − G_r| / range_r ≤ reach_tolerance``."""
        return self._reached(np.asarray(q, float).tolist(), np.asarray(goal, float).tolist())

    def _reached(self, q: list[float], goal: list[float]) -> bool:
        """:meth:`reached` of 4 plain floats each."""
        return (
            max(abs(x - g) / r for x, g, r in zip(q, goal, self._range_list, strict=True))
            <= self.params.reach_tolerance
        )

    def swai_action(self, a: np.ndarray, error: np.ndarray) -> np.ndarray:
        """The integrand of eq. 16 (rad/s): ``a`` (faithful) or its non-approach part."""
        if self.params.swai_mode == "faithful":
            return a
        norm = math.sqrt(float(error @ error))
        if norm < 1e-12:
            return a
        e = error / norm
        return a - max(float(a @ e), 0.0) * e

    def _swai_step(
        self, rho: np.ndarray, u_h: np.ndarray, goal: np.ndarray, q: np.ndarray, dt: float
    ) -> np.ndarray:
        """``ρ + β · swai_action(v_max u_h, G − q) · dt``: eq. 16 over one tick, (4,) rad. The
        faithful mode (the integrand is the action itself) in plain floats, numpy's operations
        in numpy's order, so the same numbers."""
        prm = self.params
        if prm.swai_mode != "faithful":
            return rho + prm.beta * self.swai_action(self._v_max * u_h, goal - q) * dt
        beta = prm.beta
        return np.array(
            [
                r + beta * (v * u) * dt
                for r, v, u in zip(rho.tolist(), self._v_max_list, u_h.tolist(), strict=True)
            ]
        )

    def update(
        self,
        state: AdjusterState,
        q: np.ndarray,
        u_h: np.ndarray,
        target_index: int,
        last_visited: int,
        dt: float,
    ) -> AdjusterState:
        """One tick of Algorithm 2.

        Args:
            state: the previous :class:`AdjusterState`.
            q: joint positions X, (4,) rad.
            u_h: operator command, (4,) in [−1, 1].
            target_index: the predictor's target G (-1: none).
            last_visited: the predictor's last visited subgoal L (-1: unknown).
            dt: control period, s.
        """
        q = check_vector("q (joint positions)", q)
        u_h = check_command("u_h (operator command)", u_h)
        k_count = state.subgoals.num_subgoals
        return self.step(
            state,
            q,
            u_h,
            check_index("target_index", target_index, k_count),
            check_index("last_visited", last_visited, k_count),
            check_dt(dt),
        )

    def step(
        self,
        state: AdjusterState,
        q: np.ndarray,
        u_h: np.ndarray,
        target_index: int,
        last_visited: int,
        dt: float,
    ) -> AdjusterState:
        """:meth:`update` on inputs already validated (the LeafSystem checks its ports once).

        Returns ``state`` itself when the tick changes nothing (outside the AEHR, same box and
        guard), so that an unchanged state is not rebuilt.

        Args:
            state: the previous :class:`AdjusterState`.
            q: joint positions X, (4,) rad, finite.
            u_h: operator command, (4,) in [−1, 1].
            target_index, last_visited: G and L, integers in [-1, K).
            dt: control period, s (> 0).
        """
        prm = self.params
        sg = state.subgoals
        released = state.released if target_index == state.released else -1
        goals = sg.subgoals
        pose = q.tolist()

        if not state.in_aehr:
            if target_index < 0 or last_visited < 0 or target_index == last_visited:
                lo = hi = _NO_BOX
            else:
                lo, hi = self._cached_box(goals, target_index, last_visited)
            if lo is _NO_BOX or target_index == released or not _in_box(pose, lo, hi):
                if lo is state.box_lo and hi is state.box_hi and released == state.released:
                    return state
                return _replace(state, box_lo=lo, box_hi=hi, released=released)
            k, rho = target_index, np.zeros(4)  # enter the AEHR: S <- True
        else:
            k, lo, hi, rho = state.index, state.box_lo, state.box_hi, state.rho

        goal = goals[k]
        retarget = prm.release_on_retarget and 0 <= target_index != k
        if not _in_box(pose, lo, hi) or self._reached(pose, goal.tolist()) or retarget:
            # Leave the AEHR or reach G: eq. 18, S <- False.
            new = goal + rho
            if prm.clip_to_joint_space:
                new = np.clip(new, self._lower, self._upper)
            moved = bool(np.any(new != goal))
            return AdjusterState(
                subgoals=sg.moved(k, new) if moved else sg,
                in_aehr=False,
                index=-1,
                box_lo=lo,
                box_hi=hi,
                rho=np.zeros(4),
                released=k,
                num_updates=state.num_updates + 1,
                last_shift=new - goal,
            )
        return AdjusterState(
            subgoals=sg,
            in_aehr=True,
            index=k,
            box_lo=lo,
            box_hi=hi,
            rho=self._swai_step(rho, u_h, goal, q, dt),  # eq. 16, one tick
            released=-1,
            num_updates=state.num_updates,
            last_shift=state.last_shift,
        )


def _in_box(q: list[float], lo: np.ndarray, hi: np.ndarray) -> bool:
    """``lo ≤ q ≤ hi`` on every joint (q as 4 plain floats; NaN bounds are never inside)."""
    return all(a <= x <= b for x, a, b in zip(q, lo.tolist(), hi.tolist(), strict=True))


def _replace(state: AdjusterState, **changes) -> AdjusterState:
    """dataclasses.replace without re-running field defaults (cheap)."""
    values = {
        "subgoals": state.subgoals,
        "in_aehr": state.in_aehr,
        "index": state.index,
        "box_lo": state.box_lo,
        "box_hi": state.box_hi,
        "rho": state.rho,
        "released": state.released,
        "num_updates": state.num_updates,
        "last_shift": state.last_shift,
    }
    values.update(changes)
    return AdjusterState(**values)
