"""The simulated operator's belief about the machine it drives, and what its levers explain.

A :class:`MachineBelief` is the operator's internal model of the machine: its nominal
full-lever rates, the valve's dead band and response time, the joint limits, and how far from
those the operator lets the machine stray before it takes the motion as the machine's own.
:class:`LeverModel` applies it each step: it compares the perceived joint rates with the
rates the operator's own recent levers explain (a lever moves its joint at up to
``speed_margin`` times the nominal rate of :func:`lever_effect`, in the lever's direction) and
returns, per joint, the motion the levers do not explain (a joint moving with no lever,
against the lever, or faster than the lever accounts for) and how much slower than its levers
call for a joint moves (held back, away from a joint limit). What the operator does with
that — its reliance on the machine — is :class:`~sc_drake.operators.human.HumanOperator`'s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import (
    Interval,
    check_limits,
    check_vector,
    require_nonnegative,
    validate,
)
from sc_drake.machine.conventions import NOMINAL_RATES, VALVE_DEAD_BAND
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.valve import lever_to_velocity


@dataclass(frozen=True)
class MachineBelief:
    """The operator's internal model of the machine it drives.

    Attributes:
        v_max: full-lever joint rates, shape (4,), rad/s (default the machine's
            :data:`~sc_drake.machine.conventions.NOMINAL_RATES`).
        deadband: lever fraction inside which the valve stays closed [-].
        spool_lag: time constant of the valve's response [s].
        lower, upper: joint limits the operator respects, each shape (4,), rad.
        speed_margin: a joint moving in the lever's direction up to this multiple of the
            nominal rate counts as explained by the lever [-]. 3: the machine's full-lever rate
            varies with the pose as 1 / moment arm, and the moment arms stay above ≈ 1/3 of
            their peak (:mod:`~sc_drake.machine.cylinders`), so an operator who knows the machine
            is not surprised by up to 3× the nominal rate in the direction it pushes.
        still_speed: a rate below this counts as still [rad/s].
        response_window: how far back (beyond the perception delay) the operator's own levers
            are taken to explain the motion it sees: the valve's lag and the arm's catching up
            [s] (0.2 s ≈ 4 spool time constants).
        slow_margin: a joint whose levers (over the response window) all push one way beyond
            the dead band is expected to move that way at no less than ``1 / slow_margin`` of
            the nominal rate for that lever [-]; slower, it is held back, and what is held back
            is the nominal rate minus the rate seen. 3: the same pose-dependent spread of the
            full-lever rate as ``speed_margin``, which also covers a pump shared by two levers
            (each gets ≥ 0.6 of its solo flow). ``inf`` switches the rule off (a stall is never
            unexplained).
        attribution_window: a joint that moves slower than its levers call for is taken to be
            held back *by the machine* (and adopted into the goal, like motion the levers do not
            explain) only while the operator has seen the machine move by itself — some joint
            outside the band its levers explain — within this time [s]. 1 s ≈ 2–3 novice
            reaction times [est.]. So a machine that is stuck, or a joint held at an
            obstacle, with nothing moving by itself, is not mistaken for assistance.
        limit_margin: near a joint limit (within this, rad) a joint that stops is explained by
            the limit, which the operator knows [rad].
        persistence: motion the levers do not explain is taken as the machine moving by
            itself only once it has lasted this long without a break [s]. 0.2 s: the valve's
            response window above, and about half a novice's reaction time, so a motion must
            outlast what one joint's acceleration couples into another for a tick or two (a
            bucket swept at 0.09 rad/s for one 10 ms tick by a stick moving at 0.9 rad/s was
            measured) before the operator can have seen it [est.]. 0 takes every tick.
    """

    v_max: tuple[float, ...] = NOMINAL_RATES
    deadband: float = VALVE_DEAD_BAND[0]
    spool_lag: float = 0.05
    lower: tuple[float, ...] = tuple(float(x) for x in JOINT_LOWER)
    upper: tuple[float, ...] = tuple(float(x) for x in JOINT_UPPER)
    speed_margin: float = 3.0
    still_speed: float = 0.05
    response_window: float = 0.2
    slow_margin: float = 3.0
    attribution_window: float = 1.0
    limit_margin: float = 0.02
    persistence: float = 0.2

    def __post_init__(self) -> None:
        check_vector("MachineBelief.v_max", self.v_max, positive=True)
        check_limits("MachineBelief joint limits", self.lower, self.upper)
        validate(self, {"deadband": Interval(0, 1, closed="left")})
        require_nonnegative(
            self,
            "spool_lag",
            "still_speed",
            "response_window",
            "attribution_window",
            "limit_margin",
            "persistence",
        )
        if not self.speed_margin >= 1.0:
            raise ValueError(f"MachineBelief.speed_margin must be >= 1, got {self.speed_margin}")
        if not self.slow_margin >= 1.0:
            raise ValueError(f"MachineBelief.slow_margin must be >= 1, got {self.slow_margin}")


def lever_effect(u: float, deadband: float) -> float:
    """``sign(u) · clip((|u| - deadband) / (1 - deadband), 0, 1)`` for one lever (the valve map
    :func:`~sc_drake.machine.valve.lever_to_velocity`, as the operator believes it).

    Args:
        u: lever command, in [-1, 1].
        deadband: lever fraction inside which the valve stays closed [-], in [0, 1).

    Returns:
        the fraction of the full-lever rate the lever calls for, in [-1, 1].
    """
    return lever_to_velocity(u, deadband)


class LeverModel:
    """What the operator's own levers explain of the motion it sees, per a :class:`MachineBelief`.

    Holds the belief's per-joint tables as plain floats (numpy's per-call cost dominates on 4
    values) for :meth:`explain`.

    Args:
        belief: the operator's model of the machine.
    """

    def __init__(self, belief: MachineBelief) -> None:
        self.belief = belief
        v_max = np.asarray(belief.v_max, dtype=float)
        self._v_max = v_max.tolist()
        self._lower = np.asarray(belief.lower, dtype=float).tolist()
        self._upper = np.asarray(belief.upper, dtype=float).tolist()
        self._expect_scale = (belief.speed_margin * v_max).tolist()
        self._slow_scale = (v_max / belief.slow_margin).tolist()

    def effects(self, window: Sequence[tuple[float, ...]]) -> list[tuple[float, float]]:
        """Per joint, ``(lever_effect(min), lever_effect(max))`` of its levers over ``window``
        (the extremes :meth:`explain` and :meth:`held` read; computed once for both).

        Args:
            window: the levers of the response window, each 4 floats in [-1, 1].

        Returns:
            4 pairs ``(e_lo, e_hi)``, each in [-1, 1] (:func:`lever_effect`, inlined).
        """
        db = self.belief.deadband
        scale = 1.0 - db
        out = []
        for levers in zip(*window, strict=True):
            u = min(levers)
            c = (abs(u) - db) / scale
            c = 0.0 if c < 0.0 else (1.0 if c > 1.0 else c)
            e_lo = (1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)) * c
            u = max(levers)
            c = (abs(u) - db) / scale
            c = 0.0 if c < 0.0 else (1.0 if c > 1.0 else c)
            out.append((e_lo, (1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)) * c))
        return out

    def explain(
        self,
        window: Sequence[tuple[float, ...]],
        q_seen: tuple[float, ...],
        v_seen: tuple[float, ...],
        effects: list[tuple[float, float]] | None = None,
    ) -> tuple[list[float], list[float]]:
        """Split the perceived rates into what the levers of ``window`` explain and what not.

        Per joint the rate the levers explain spans [min, max] over the window of
        ``expected = speed_margin v_max lever_effect(u)``, widened by ``still_speed`` on both
        sides. ``lever_effect`` and the product by the positive ``speed_margin v_max`` are
        non-decreasing in u (also in floating point), so that span is reached at the window's
        extreme levers: the min and max of each joint's levers over the window.

        Args:
            window: the levers the operator takes to explain the motion (the response window
                behind the perception delay), each 4 floats in [-1, 1].
            q_seen: perceived joint positions, 4 floats, rad.
            v_seen: perceived joint rates, 4 floats, rad/s.
            effects: :meth:`effects` of ``window``, if already computed.

        Returns:
            ``(unexplained, short)``, 4 floats each, rad/s: the rate beyond the explained span
            (signed; 0 inside it), and, for a joint whose rate is explained but slower than
            ``1 / slow_margin`` of the nominal rate of the window's weakest lever (and not
            within ``limit_margin`` of the limit it moves toward), the nominal rate for that
            lever taken away (signed; 0 otherwise).
        """
        m = self.belief
        still, margin = m.still_speed, m.limit_margin
        unexplained = []
        short = []  # how much slower than its levers call for (0 where that is explained)
        for c, s_slow, vm, (e_lo, e_hi), v, q, q_lo, q_hi in zip(
            self._expect_scale,
            self._slow_scale,
            self._v_max,
            self.effects(window) if effects is None else effects,
            v_seen,
            q_seen,
            self._lower,
            self._upper,
            strict=True,
        ):
            lo = min(c * e_lo, 0.0) - still
            hi = max(c * e_hi, 0.0) + still
            x = v - (lo if v < lo else (hi if v > hi else v))
            unexplained.append(x)
            # held back: slower than 1 / slow_margin of the nominal rate of the window's
            # weakest lever; what the machine took away is measured from that nominal rate
            d = 0.0
            if x == 0.0:
                if e_lo > 0.0 and q < q_hi - margin and v < s_slow * e_lo - still:
                    d = v - vm * e_lo
                elif e_hi < 0.0 and q > q_lo + margin and v > s_slow * e_hi + still:
                    d = v - vm * e_hi
            short.append(d)
        return unexplained, short

    def held(
        self,
        window: Sequence[tuple[float, ...]],
        q_seen: tuple[float, ...],
        v_seen: tuple[float, ...],
        effects: list[tuple[float, float]] | None = None,
    ) -> list[bool]:
        """Which joints the machine holds back against a lever pushed one way through
        ``window``.

        A joint is *pushed* when every lever of the window opens its valve the same way
        (``lever_effect`` of the window's weakest lever ``e ≠ 0``) and it is not within
        ``limit_margin`` of the limit it is pushed toward. A pushed joint is *held* when its
        rate along the lever is below ``1 / slow_margin`` of the nominal rate ``v_max · e``: the
        machine answers with a fraction of the motion the operator believes the lever gives,
        beyond the pose's spread of the rate.

        Args:
            window: the levers of the response window, each 4 floats in [-1, 1].
            q_seen: perceived joint positions, 4 floats, rad.
            v_seen: perceived joint rates, 4 floats, rad/s.
            effects: :meth:`effects` of ``window``, if already computed.

        Returns:
            4 bools (False for a joint not pushed).
        """
        margin = self.belief.limit_margin
        held = []
        for s_slow, (e_lo, e_hi), v, q, q_lo, q_hi in zip(
            self._slow_scale,
            self.effects(window) if effects is None else effects,
            v_seen,
            q_seen,
            self._lower,
            self._upper,
            strict=True,
        ):
            if e_lo > 0.0 and q < q_hi - margin:
                held.append(v < s_slow * e_lo)
            elif e_hi < 0.0 and q > q_lo + margin:
                held.append(v > s_slow * e_hi)
            else:
                held.append(False)
        return held
