"""Intent prediction: which subgoal is the operator seeking (pure numpy).

The paper (Jin & Pagilla, §IV–V and Algorithm 2 line 4) predicts the target subgoal "via the
algorithm in [5]" (Jin, Pagilla, Maske, Chowdhary, IEEE TCST 2021), with an "empirical
stochastic transition probability"; it does not restate that algorithm. The predictor here is
**our construction** in that spirit, not the paper's:

1. **Prior**: the transition row ``T[L, :]`` out of the last visited subgoal L (learned from the
   demonstration's subgoal order by the identification step). Candidates with
   ``T[L, j] ≤ prior_floor`` get no mass.
2. **Action-direction likelihood**: with ``a = v_max ⊙ u_h`` (rad/s) and
   ``d_j = λ_j − q`` (rad), both divided by the joint ranges (range-normalised joint space),
   ``cos θ_j = â · d̂_j`` and ``L_j = exp(κ_d (cos θ_j − 1))``. A candidate at the current pose
   (``|d_j| ≈ 0``) gets the neutral ``cos θ_j = 0``; with ``near_radius > 0`` every candidate
   within that normalised ∞-norm distance of the pose gets ``cos θ_j = 1`` instead (small
   corrections around a subgoal say nothing against it). An optional proximity factor
   ``exp(−|d_j|² / 2σ²)`` (normalised distance) can be multiplied in.
3. **Posterior** ``P_j ∝ T[L, j] · L_j`` (falls back to the prior if every score underflows).
4. **Belief update**, ``belief_update="smoothing"`` (the original form): exponential
   smoothing, ``b ← normalise((1 − λ) b + λ P)``, ``λ = 1 − exp(−dt / τ)``.
   ``belief_update="filter"``: instead of steps 3–4, a forward filter over the subgoal the
   operator seeks now, which accumulates the evidence: first the operator may have moved on,
   ``b ← (1 − η) b + η · b T'`` with ``η = 1 − exp(−h dt)`` (``h = switch_rate``; T' is the
   transition matrix without its diagonal, with ``prior_floor`` applied, rows renormalised;
   a row left empty stays on its subgoal), then ``b ← normalise(b · L_j^(dt / τ_e))``
   (``τ_e = evidence_time``; falls back to the propagated belief if every score underflows).
   In both forms, when the operator is idle (``max |u_h| < idle_threshold``) the belief is
   held: no new evidence.
4'. **Goal filter**, ``likelihood="goal"`` (with ``"filter"``): the evidence is the commanded
   motion, ``c = v_max V(u_h) / range`` (V: the valve map, dead band removed; 1/s in
   range-normalised units), scored per candidate by how fast it shortens the way there,
   ``s_j = c · d_j / max(|d_j|, reach_radius)``, as a maximum-entropy goal likelihood
   ``L_j = exp(β s_j dt)`` (Dragan & Srinivasa 2013; Ziebart et al. 2008), after the same
   switch step as the ``"filter"``; no near-radius lock (a candidate at the pose gets
   ``s_j ≈ 0``). When no lever opens its valve, the belief on a subgoal the pose is within
   ``reach_radius`` of moves to that subgoal's successors at ``arrival_rate`` (the operator
   has reached it, released its levers and will react to its next goal); otherwise it is
   held.
5. **Output**: target ``j* = argmax b``, confidence ``b[j*]``. With ``switch_margin = m > 0``
   the target keeps the previous one unless ``b[j*] > b[previous] + m`` (hysteresis), and the
   confidence is the belief of the target output.
6. **Last visited**: when the pose enters the *region* of a subgoal, ``max_r |q_r − λ_jr| /
   range_r ≤ reach_radius`` (the nearest such subgoal, if it is not already L), L becomes that
   subgoal and (``"smoothing"`` only) the belief restarts from the prior row ``T[L, :]``; the
   ``"filter"`` keeps its belief, so reaching a subgoal's region on the way to the operator's
   own goal does not move the prediction on. Unknown at start (-1): the first update sets L to
   the nearest subgoal (Algorithm 2's "robot at L") and the belief to ``T[L, :]``. With
   ``visit_rule="pass"`` the subgoal also has to be *done with*: the operator idles or its
   action no longer heads toward it (``cos θ ≤ pass_cos``).
7. **Hold** (Remark 3, from the adjuster while the robot is inside the AEHR): the prediction
   stops and the target is held. When the hold is released (the robot left the AEHR or
   reached G), L ← G, the held target (Algorithm 2 / §V-C: "we update the last visited subgoal
   L to the previous prediction result G"), and the belief restarts from ``T[L, :]``
   (``release_restart=False``: the belief held during the hold is kept, and the target moves
   on from G only on the evidence).
   At the onset of a hold the target reverts to the one of the update before (the
   ``previous_target_index``): all systems update at the same periodic instants, so the
   adjuster armed its AEHR on the target it read one tick earlier, and the predictor may have
   moved on in that same tick; reverting keeps the held target equal to the AEHR's subgoal.

The predictor is behind the :class:`IntentModel` protocol (``initial_state`` / ``update``
returning an immutable state with ``target_index``, ``target``, ``confidence`` and
``last_visited``), so another one (e.g. a Gaussian-mass likelihood using the covariances) can
be swapped in. :func:`blend_weight` (in :mod:`sc_drake.control.dsc`) maps the confidence to p*.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from sc_drake.control.params import IntentParams
from sc_drake.control.subgoals import ImmutableValue, SubgoalSet
from sc_drake.control.validation import check_command, check_dt
from sc_drake.machine.checks import check_vector
from sc_drake.machine.valve import lever_to_velocity

_EPS = 1e-12


def _dot(a: list[float], b: list[float]) -> float:
    """``a · b`` of two 4-vectors of floats, summed in order from 0.0: the order of numpy's
    ``@`` on two 1-D arrays of this length, so the same number."""
    total = 0.0
    for x, y in zip(a, b, strict=True):
        total += x * y
    return total


def _sum(values: list[float]) -> float:
    """``np.sum`` of a few floats: in order for up to 8 (numpy's order there), numpy's own
    pairwise sum beyond."""
    if len(values) > 8:
        return float(np.sum(values))
    total = 0.0
    for x in values:
        total += x
    return total


@runtime_checkable
class IntentStateLike(Protocol):
    """What the rest of the controller reads from a predictor's state."""

    @property
    def target_index(self) -> int: ...  # index of the predicted target subgoal (-1: none)

    @property
    def target(self) -> np.ndarray: ...  # (4,) rad, position of the predicted target

    @property
    def confidence(self) -> float: ...  # probability of the target, in [0, 1]

    @property
    def last_visited(self) -> int: ...  # index of the last visited subgoal (-1: unknown)


@runtime_checkable
class IntentModel(Protocol):
    """A swappable intent predictor: a pure function of its previous (immutable) state."""

    def initial_state(
        self, subgoals: SubgoalSet, last_visited: int | None = None
    ) -> IntentStateLike:
        """The state before the first update (``last_visited=None``: unknown)."""
        ...

    def update(
        self,
        state: IntentStateLike,
        q: np.ndarray,
        u_h: np.ndarray,
        subgoals: SubgoalSet,
        hold: bool,
        dt: float,
    ) -> IntentStateLike:
        """One control tick: pose q (4,) rad, command u_h (4,) in [-1, 1], step dt s.

        While ``hold`` is True the returned state must keep the target of the adjuster's AEHR,
        i.e. the target output of the tick before the hold's onset (Remark 3).
        """
        ...


@dataclass(frozen=True, eq=False)
class IntentState(ImmutableValue):
    """State of :class:`TransitionDirectionPredictor` (immutable).

    Attributes:
        belief: (K,) smoothed posterior over the subgoals, sums to 1.
        last_visited: index of the last visited subgoal L, -1 when unknown.
        target_index: argmax of the belief (held while ``held``).
        target: (4,) rad, position of the target subgoal in the set of the last update.
        confidence: ``belief[target_index]``.
        held: whether the last update was under hold (Remark 3).
        previous_target_index: ``target_index`` before the last update (-1 at start).
        held_target: the target held since the hold's onset (-1 outside a hold); the target
            output equals it unless the hold-release departure moved on.
    """

    belief: np.ndarray
    last_visited: int
    target_index: int
    target: np.ndarray
    confidence: float
    held: bool = False
    previous_target_index: int = -1
    held_target: int = -1

    def __post_init__(self) -> None:
        self.belief.setflags(write=False)
        self.target.setflags(write=False)


class TransitionDirectionPredictor:
    """Transition prior × action-direction likelihood, smoothed (see the module docstring).

    Args:
        params: :class:`IntentParams`.
    """

    def __init__(self, params: IntentParams | None = None) -> None:
        self.params = params if params is not None else IntentParams()
        self._v_max = np.array(self.params.v_max)
        self._range = self.params.joints.range_array
        self._inv_range = 1.0 / self._range
        # plain-float copies, for the per-tick arithmetic on 4-vectors
        self._v_max_values = self._v_max.tolist()
        self._inv_range_values = self._inv_range.tolist()
        # (transition matrix, its filter matrix T' (read-only)), for the last matrix seen
        self._switch: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        # (subgoal array, its rows as plain floats, and as read-only arrays: the targets), for
        # the last set seen
        self._rows: tuple[np.ndarray | None, list[list[float]], tuple[np.ndarray, ...]] = (
            None,
            [],
            (),
        )

    # --- helpers -------------------------------------------------------------------------
    def prior(self, subgoals: SubgoalSet, last_visited: int) -> np.ndarray:
        """Transition prior out of ``last_visited`` with the floor applied, normalised, (K,)."""
        k = subgoals.num_subgoals
        if last_visited < 0:
            return np.full(k, 1.0 / k)
        row = subgoals.transition[last_visited]
        mask = row > self.params.prior_floor
        if not mask.any():
            mask = row >= row.max()
        p = np.where(mask, row, 0.0)
        return p / p.sum()

    def switch_matrix(self, subgoals: SubgoalSet) -> np.ndarray:
        """The filter's T': ``T`` without its diagonal, entries ``≤ prior_floor`` removed,
        rows renormalised; a row left without mass stays on its subgoal (1 on the diagonal),
        (K, K)."""
        t = np.array(subgoals.transition, dtype=float)
        np.fill_diagonal(t, 0.0)
        t = np.where(t > self.params.prior_floor, t, 0.0)
        total = t.sum(axis=1)
        empty = ~(total > 0)
        t[empty] = 0.0
        t[empty, np.flatnonzero(empty)] = 1.0
        total[empty] = 1.0
        return t / total[:, None]

    def _cached_switch(self, subgoals: SubgoalSet) -> np.ndarray:
        """:meth:`switch_matrix`, computed once per transition matrix (read-only)."""
        transition, t = self._switch
        if transition is not subgoals.transition or t is None:
            t = self.switch_matrix(subgoals)
            t.setflags(write=False)
            self._switch = (subgoals.transition, t)
        return t

    def _set_rows(self, subgoals: SubgoalSet) -> tuple[list[list[float]], tuple[np.ndarray, ...]]:
        """The set's rows as plain floats and as read-only (4,) arrays (the targets the states
        hold: a state's target is the row itself while the set stays), made once per set (a
        set is never changed in place)."""
        array, rows, targets = self._rows
        if array is not subgoals.subgoals:
            rows = subgoals.subgoals.tolist()
            targets = tuple(np.array(row) for row in rows)
            for target in targets:
                target.setflags(write=False)
            self._rows = (subgoals.subgoals, rows, targets)
        return rows, targets

    def _offsets(
        self, subgoals: SubgoalSet, q: list[float]
    ) -> tuple[list[list[float]], list[float]]:
        """The normalised offsets ``d = (λ − q) / range`` (K lists of 4 floats, computed as
        numpy's ``(λ − q) * (1 / range)``) and their ∞-norms ``max_r |d_r|`` (K floats)."""
        rows = self._set_rows(subgoals)[0]
        q0, q1, q2, q3 = q
        r0, r1, r2, r3 = self._inv_range_values
        d = [
            [(s0 - q0) * r0, (s1 - q1) * r1, (s2 - q2) * r2, (s3 - q3) * r3]
            for s0, s1, s2, s3 in rows
        ]
        return d, [max(map(abs, row)) for row in d]

    def likelihood(self, subgoals: SubgoalSet, q: np.ndarray, u_h: np.ndarray) -> np.ndarray:
        """Action-direction likelihood ``exp(κ_d (cos θ_j − 1))`` (× proximity), (K,)."""
        d = (subgoals.subgoals - q) * self._inv_range
        return self._likelihood(self._action(u_h), d, np.abs(d).max(axis=1))

    def _action(self, u_h: np.ndarray) -> np.ndarray:
        """The operator's action in range-normalised units, ``a_n = v_max u_h / range``
        (1/s), (4,)."""
        return self._v_max * u_h * self._inv_range

    def _likelihood(self, a_n: np.ndarray, d: np.ndarray, dist: np.ndarray) -> np.ndarray:
        """:meth:`likelihood` from ``a_n = v_max u_h / range`` (4,), ``d = (λ − q) / range``
        (K, 4) and its ∞-norms ``dist`` (K,)."""
        a_norm = math.sqrt(float(a_n @ a_n))
        d_norm = np.sqrt(np.einsum("ij,ij->i", d, d))
        if a_norm < _EPS:
            cos = np.zeros(len(d_norm))
        elif d_norm.min() > _EPS:  # no candidate at the pose: the general form, fewer calls
            cos = (d @ a_n) / (a_norm * d_norm)
        else:
            cos = np.where(d_norm > _EPS, (d @ a_n) / (a_norm * np.maximum(d_norm, _EPS)), 0.0)
        if self.params.near_radius > 0:
            cos = np.where(dist <= self.params.near_radius, 1.0, cos)
        lik = np.exp(self.params.direction_kappa * (cos - 1.0))
        sigma = self.params.proximity_sigma
        if sigma is not None:
            lik = lik * np.exp(-(d_norm**2) / (2.0 * sigma**2))
        return lik

    def _heads_away(self, a_n: list[float], d: list[float]) -> bool:
        """``"pass"`` rule for an active operator: its action ``a_n`` no longer heads toward
        the subgoal at normalised offset ``d`` (4 floats each; ``cos θ ≤ pass_cos``, step 6)."""
        den = math.sqrt(_dot(a_n, a_n) * _dot(d, d))
        return den < _EPS or _dot(a_n, d) / den <= self.params.pass_cos

    def _state(
        self, subgoals: SubgoalSet, belief: np.ndarray, last: int, previous: int
    ) -> IntentState:
        b = belief.tolist()
        j = max(range(len(b)), key=b.__getitem__)  # the first maximum, as argmax
        margin = self.params.switch_margin
        if margin > 0 and 0 <= previous != j and not b[j] > b[previous] + margin:
            j = previous  # hysteresis (step 5)
        return IntentState(
            belief=belief,
            last_visited=last,
            target_index=j,
            target=self._set_rows(subgoals)[1][j],
            confidence=b[j],
            held=False,
            previous_target_index=previous,
        )

    # --- IntentModel ---------------------------------------------------------------------
    def initial_state(self, subgoals: SubgoalSet, last_visited: int | None = None) -> IntentState:
        """Belief = prior row of ``last_visited`` (uniform if None, i.e. L unknown = -1)."""
        subgoals = SubgoalSet.from_any(subgoals)
        k = subgoals.num_subgoals
        if last_visited is None:
            last = -1
        else:
            last = int(last_visited)
            if not 0 <= last < k:
                raise ValueError(f"last_visited must be in [0, {k}) or None, got {last_visited}")
        return self._state(subgoals, self.prior(subgoals, last), last, -1)

    def update(
        self,
        state: IntentState,
        q: np.ndarray,
        u_h: np.ndarray,
        subgoals: SubgoalSet,
        hold: bool,
        dt: float,
    ) -> IntentState:
        """One tick of the predictor (module docstring, steps 1–7).

        Args:
            state: the previous :class:`IntentState`.
            q: joint positions, (4,) rad.
            u_h: operator command, (4,) normalised in [-1, 1].
            subgoals: the current subgoal set (possibly adjusted); same K as ``state``.
            hold: True while the adjuster holds the prediction (robot in the AEHR).
            dt: control period, s.
        """
        q = check_vector("q (joint positions)", q)
        u_h = check_command("u_h (operator command)", u_h)
        dt = check_dt(dt)
        k = subgoals.num_subgoals
        if state.belief.shape != (k,):
            raise ValueError(
                f"the subgoal set has {k} subgoals but the predictor state has "
                f"{state.belief.shape[0]}"
            )
        if hold:
            held = self._held(state, subgoals)
            if self.params.hold_release:
                return self._released_on_evidence(held, q, u_h, subgoals, dt)
            return held
        # The helpers' steps fused, with their shared terms computed once (same operations,
        # so the same numbers): d = (λ − q) / range is the likelihood's normalised
        # direction, and |λ − q| / range = |d| (the range is positive).
        prm = self.params
        last, belief = state.last_visited, state.belief
        if state.held:
            # Hold released: the robot left the AEHR or reached G, so L <- G (Algorithm 2);
            # G is the target held (which the hold-release departure may have moved on from)
            last = state.held_target if state.held_target >= 0 else state.target_index
            if prm.release_restart:
                belief = self.prior(subgoals, last)
        levers = u_h.tolist()
        d, dist = self._offsets(subgoals, q.tolist())  # dist: max_r |q_r − λ_jr| / range_r
        nearest = min(range(k), key=dist.__getitem__)  # the first minimum, as argmin
        active = max(map(abs, levers)) >= prm.idle_threshold
        smoothing = prm.belief_update == "smoothing"
        if last < 0 or (
            nearest != last
            and dist[nearest] <= prm.reach_radius
            and (
                prm.visit_rule == "region"
                or not active
                or self._heads_away(self._action(u_h).tolist(), d[nearest])
            )
        ):
            if smoothing or last < 0:  # the filter keeps its belief on a visit (step 6)
                belief = self.prior(subgoals, nearest)
            last = nearest
        if prm.likelihood == "goal":
            belief = self._goal_filter(subgoals, belief, levers, d, dist, dt)
        elif active and smoothing:
            d, dist = np.array(d), np.array(dist)
            prior = self.prior(subgoals, last)  # step 3, the posterior
            score = prior * self._likelihood(self._action(u_h), d, dist)
            total = score.sum()
            post = score / total if total > 0 else prior
            tau = prm.smoothing_time
            lam = 1.0 if tau == 0 else 1.0 - math.exp(-dt / tau)
            belief = (1.0 - lam) * belief + lam * post
            belief = belief / belief.sum()
        elif active:
            d, dist = np.array(d), np.array(dist)
            belief = self._filter(subgoals, belief, self._action(u_h), d, dist, dt)
        return self._state(subgoals, belief, last, state.target_index)

    def _released_on_evidence(
        self, held: IntentState, q: np.ndarray, u_h: np.ndarray, subgoals: SubgoalSet, dt: float
    ) -> IntentState:
        """The hold-release departure (``hold_release``): the belief keeps filtering during
        the hold, and the target moves on once another subgoal's belief exceeds the held
        target's by ``switch_margin`` (the adjuster then ends the visit)."""
        prm = self.params
        d, dist = self._offsets(subgoals, q.tolist())
        belief = held.belief
        if prm.likelihood == "goal":
            belief = self._goal_filter(subgoals, belief, u_h.tolist(), d, dist, dt)
        elif max(map(abs, u_h.tolist())) >= prm.idle_threshold:
            d, dist = np.array(d), np.array(dist)
            belief = self._filter(subgoals, belief, self._action(u_h), d, dist, dt)
        j = held.target_index
        i = int(belief.argmax())
        if i != j and belief[i] > belief[j] + prm.switch_margin:
            j = i
        return IntentState(
            belief=belief,
            last_visited=held.last_visited,
            target_index=j,
            target=self._set_rows(subgoals)[1][j],
            confidence=float(belief[j]),
            held=True,
            previous_target_index=held.previous_target_index,
            held_target=held.held_target,
        )

    def _held(self, state: IntentState, subgoals: SubgoalSet) -> IntentState:
        """Remark 3: prediction stops; the target is held (its position tracks the set). At
        the onset, revert to the target the adjuster saw (module docstring, step 7). A hold
        that changes nothing (the target's position the same, bit for bit) returns ``state``
        itself."""
        j = state.target_index
        if not state.held and state.previous_target_index >= 0:
            j = state.previous_target_index
        elif (
            state.held
            and state.previous_target_index == j
            and state.target.tobytes() == subgoals.subgoals[j].tobytes()
        ):
            return state
        return IntentState(
            belief=state.belief,
            last_visited=state.last_visited,
            target_index=j,
            target=self._set_rows(subgoals)[1][j],
            confidence=float(state.belief[j]),
            held=True,
            previous_target_index=state.target_index,
            held_target=state.held_target if state.held else j,
        )

    def _filter(
        self,
        subgoals: SubgoalSet,
        belief: np.ndarray,
        a_n: np.ndarray,
        d: np.ndarray,
        dist: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """One step of the ``"filter"`` belief update (module docstring, step 4)."""
        prm = self.params
        eta = 1.0 - math.exp(-prm.switch_rate * dt)
        moved = (1.0 - eta) * belief + eta * (belief @ self._cached_switch(subgoals))
        score = moved * self._likelihood(a_n, d, dist) ** (dt / prm.evidence_time)
        total = score.sum()
        return score / total if total > 0 else moved / moved.sum()

    def goal_likelihood(
        self, subgoals: SubgoalSet, q: np.ndarray, u_h: np.ndarray, dt: float
    ) -> np.ndarray:
        """The ``"goal"`` likelihood of one tick, ``exp(β s_j dt)``, (K,) (module docstring,
        step 2'): ``s_j`` is the rate (normalised units per s) at which the commanded motion
        shortens the way to candidate j."""
        d, _ = self._offsets(subgoals, np.asarray(q, dtype=float).tolist())
        c = self._commanded(self._fractions(np.asarray(u_h, dtype=float).tolist()))
        return np.exp(self.params.goal_rationality * np.array(self._shortening(c, d)) * dt)

    def _fractions(self, u_h: list[float]) -> list[float]:
        """``V(u_h)``: the velocity fraction each of the 4 levers calls for, 4 floats (0 inside
        the dead band, :func:`~sc_drake.machine.valve.lever_to_velocity`)."""
        u0, u1, u2, u3 = u_h
        b0, b1, b2, b3 = self.params.valve_deadband
        return [
            lever_to_velocity(u0, b0),
            lever_to_velocity(u1, b1),
            lever_to_velocity(u2, b2),
            lever_to_velocity(u3, b3),
        ]

    def _commanded(self, fractions: list[float]) -> list[float]:
        """The commanded joint velocity in range-normalised units, ``v_max V(u_h) / range``
        (1/s), 4 floats, from the lever fractions ``V(u_h)`` (:meth:`_fractions`)."""
        v0, v1, v2, v3 = self._v_max_values
        f0, f1, f2, f3 = fractions
        r0, r1, r2, r3 = self._inv_range_values
        return [v0 * f0 * r0, v1 * f1 * r1, v2 * f2 * r2, v3 * f3 * r3]

    def _shortening(self, c: list[float], d: list[list[float]]) -> list[float]:
        """``s_j = c · d_j / max(|d_j|, reach_radius)`` for the commanded ``c`` (4 floats,
        :meth:`_commanded`) and the normalised offsets ``d`` (K × 4 floats), K floats. The
        4-term sums are taken in the order numpy's ``einsum`` and ``@`` take them on these
        shapes, ``(x0 + x2) + (x1 + x3)``, so the numbers are those of the array form."""
        floor = max(self.params.reach_radius, _EPS)
        c0, c1, c2, c3 = c
        out = []
        for d0, d1, d2, d3 in d:
            norm = math.sqrt((d0 * d0 + d2 * d2) + (d1 * d1 + d3 * d3))
            out.append(((d0 * c0 + d2 * c2) + (d1 * c1 + d3 * c3)) / max(norm, floor))
        return out

    def _goal_filter(
        self,
        subgoals: SubgoalSet,
        belief: np.ndarray,
        u_h: list[float],
        d: list[list[float]],
        dist: list[float],
        dt: float,
    ) -> np.ndarray:
        """One step of the ``"goal"`` filter (module docstring, step 4'), from the belief (K,),
        the levers (4 floats) and the normalised offsets and their ∞-norms
        (:meth:`_offsets`). With a commanded motion: the operator may move on
        (``switch_rate``), then the goal likelihood. With none (every lever inside its dead
        band): the belief on a subgoal the pose is within ``reach_radius`` of moves to its
        successors at ``arrival_rate`` (reach, release, react); otherwise it is held. Plain
        floats but for the two numpy calls whose order of operations floats would not
        reproduce (``belief @ T'`` and ``exp``); the same numbers as the array form."""
        prm = self.params
        t = self._cached_switch(subgoals)
        fractions = self._fractions(u_h)
        if not any(fractions):  # every lever in its dead band: no commanded motion
            near = [x <= prm.reach_radius for x in dist]
            if prm.arrival_rate <= 0.0 or not any(near):
                return belief
            leave = np.where(near, (1.0 - math.exp(-prm.arrival_rate * dt)) * belief, 0.0)
            out = belief - leave + leave @ t
            return out / out.sum()
        s = self._shortening(self._commanded(fractions), d)
        eta = 1.0 - math.exp(-prm.switch_rate * dt)
        keep = 1.0 - eta
        moved = [
            keep * b + eta * m for b, m in zip(belief.tolist(), (belief @ t).tolist(), strict=True)
        ]
        beta = prm.goal_rationality
        log_l = [beta * x * dt for x in s]
        top = max(log_l)
        lik = np.exp([x - top for x in log_l]).tolist()
        score = [m * x for m, x in zip(moved, lik, strict=True)]
        total = _sum(score)
        if total > 0:
            return np.array([x / total for x in score])
        total = _sum(moved)
        return np.array([x / total for x in moved])


def intended_subgoal(subgoals: SubgoalSet, goal: np.ndarray, inv_range: np.ndarray) -> int:
    """Index of the subgoal nearest the operator's own goal, or -1 when the goal is unknown.

    The distance is the range-normalised Euclidean one, ``‖(λ_j − g) / range‖``: the same rule
    by which the prediction's match with the operator's intention is scored.

    Args:
        subgoals: the current subgoal set (K subgoals).
        goal: the goal the operator pursues, (4,) rad; any non-finite entry means "no goal
            yet" (a simulated operator before its first step).
        inv_range: 1 / joint range, (4,) 1/rad.
    """
    goal = np.asarray(goal, dtype=float)
    if goal.shape != (subgoals.subgoals.shape[1],):
        raise ValueError(f"the operator's goal must have shape (4,), got {goal.shape}")
    if not np.isfinite(goal).all():
        return -1
    d = (subgoals.subgoals - goal) * inv_range
    return int(np.einsum("ij,ij->i", d, d).argmin())


class IntendedSubgoalOracle:
    """A diagnostic stand-in for intent prediction that knows what the operator intends.

    It runs :class:`TransitionDirectionPredictor` for everything but the prediction itself
    (the last visited subgoal, the hold of Remark 3 and its onset rule), and replaces the
    predicted target by the subgoal nearest the operator's own goal
    (:func:`intended_subgoal`) at confidence 1. Under hold the target held is the oracle's
    own earlier target. While the operator's goal is unknown the predictor's output is kept.

    It bounds what a perfect predictor could give the blender and the adjuster; it is never
    a default (a real operator's goal is not observable).
    """

    def __init__(self, params: IntentParams | None = None) -> None:
        self.predictor = TransitionDirectionPredictor(params)
        self._inv_range = 1.0 / self.predictor.params.joints.range_array

    @property
    def params(self) -> IntentParams:
        """The wrapped predictor's parameters."""
        return self.predictor.params

    def initial_state(self, subgoals: SubgoalSet, last_visited: int | None = None) -> IntentState:
        """As :meth:`TransitionDirectionPredictor.initial_state`."""
        return self.predictor.initial_state(subgoals, last_visited)

    def update(
        self,
        state: IntentState,
        q: np.ndarray,
        u_h: np.ndarray,
        subgoals: SubgoalSet,
        hold: bool,
        dt: float,
        goal: np.ndarray | None = None,
    ) -> IntentState:
        """One tick: the predictor's update (arguments as
        :meth:`TransitionDirectionPredictor.update`), then the target replaced by the subgoal
        the operator intends (``goal``: its goal, (4,) rad; None or non-finite: unknown)."""
        new = self.predictor.update(state, q, u_h, subgoals, hold, dt)
        if hold:
            j = new.target_index  # the held target: the oracle's own (its stored state)
        else:
            j = -1 if goal is None else intended_subgoal(subgoals, goal, self._inv_range)
            if j < 0:
                return new
        return dataclasses.replace(
            new, target_index=j, target=subgoals.subgoals[j].copy(), confidence=1.0
        )
