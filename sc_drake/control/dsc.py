"""Blended shared control: DSC (eq. 11), OEM (eqs. 12–13), blending (eq. 10), p* (pure numpy).

Definitions used here (paper §IV; choices the paper leaves open are marked *ours*):

- **Error** ``ε = λ_G − q`` (rad, per joint): target minus current, so a positive error drives
  the joint in its positive direction (``u = +1`` moves the joint toward larger angles; sign
  conventions in :mod:`sc_drake.machine.conventions`).
- **DSC** (eq. 11), per joint: ``u_a = 2ι / (1 + exp(−ζ ε)) − ι = ι tanh(ζ ε / 2)``; odd in ε,
  saturating at ±ι, slope ``ι ζ / 2`` at ε = 0.
- **Closed-loop action direction** (*ours*, precise form of the paper's a_CL): the unit error
  vector ``ê = ε / ‖ε‖`` in rad. It is the direction of the DSC's output for small errors
  (``u_a ≈ ι ζ ε / 2``) and has the same per-joint signs as ``u_a`` for every ζ > 0.
- **OEM** (eq. 12): ``ω = ā · ê = ‖ā‖ cos θ``, with ``ā = u_h`` the axis-normalised operator
  action (each joystick axis in [−1, 1]), so ω ∈ [−2, 2] for 4 axes. Zero action gives ω = 0;
  a zero error (‖ε‖ < ``error_epsilon``, the robot is at the target) gives ω = 0 too (no
  direction to project on). Never NaN. Two readings (``BlendParams.oem_reading``):
  ``"signed"``, the projection as printed; ``"clamped"``, ``max(ā · ê, 0)``, the "magnitude of
  the portion ... acting along the same direction".
- **Gain** (eq. 13): ``ζ = ν ω`` as written when ``zeta_min`` is ``None`` (ω < 0 then gives a
  negative gain: the DSC drives away from the target, along the operator). With a number,
  ``ζ = max(ν ω, ζ_min)`` (*ours*, a departure: for ω < 0 the assistance switches off, down to
  the floor ζ_min ≥ 0).
- **Blending weight** p* (*ours*; the paper selects it "based on the prediction confidence"
  [5]): a gate, a linear ramp and a cap, ``p* = p_max · clip((c − c_min) / (c_full − c_min),
  0, 1)``, monotone non-decreasing in c and ≤ p_max < 1. Inside the AEHR (Remark 3) p* is the
  fixed ``p_hold < 0.5`` and ω is frozen at its last value outside the AEHR.
- **Blending** (eq. 10): ``u_b = (1 − p*) u_h + p* u_a``, in [−1, 1] because both are (ι = 1).
  Two readings of what is blended (``BlendParams.blend_space``): ``"lever"``, the two valve
  commands as they are; ``"velocity"``, the velocity each stands for (u_h through the valve
  map with its dead band removed, u_a as the velocity demand it is), blended, then mapped back
  to a valve command with the dead band compensated (:func:`blend_command`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sc_drake.control.params import BlendParams
from sc_drake.control.validation import check_command, check_dt
from sc_drake.machine.checks import check_vector
from sc_drake.machine.valve import lever_to_velocity, velocity_to_lever


def dsc(error: np.ndarray | float, zeta: float, iota: float = 1.0) -> np.ndarray:
    """Dynamic sigmoid controller, eq. 11: ``u_a = 2ι / (1 + exp(−ζ ε)) − ι``.

    Args:
        error: ε = target − current, rad, any shape.
        zeta: gain ζ, 1/rad (eq. 13).
        iota: saturation ι > 0 (u_a ∈ (−ι, ι)).

    Returns:
        u_a, same shape as ``error``, normalised command units. Computed as the identical
        ``ι tanh(ζ ε / 2)``, which does not overflow for large |ζ ε|.
    """
    return iota * np.tanh(0.5 * zeta * np.asarray(error, dtype=float))


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    """``a · b`` of two equal-length float sequences, summed in order from 0.0 (the order of
    numpy's ``@`` on 4-vectors, so the same number; for 4 values plain floats are cheaper)."""
    total = 0.0
    for x, y in zip(a, b, strict=True):
        total += x * y
    return total


def _direction(error: list[float], epsilon: float) -> list[float]:
    """:func:`closed_loop_direction` of a list of floats (rad), as a list."""
    norm = math.sqrt(_dot(error, error))
    if norm < epsilon:
        return [0.0] * len(error)
    return [e / norm for e in error]


def closed_loop_direction(error: np.ndarray, epsilon: float = 1e-9) -> np.ndarray:
    """Unit closed-loop action direction ``ê = ε / ‖ε‖`` (rad space), zeros if ‖ε‖ < epsilon.

    Args:
        error: ε = target − q, (n,) rad.
        epsilon: norm (rad) below which the direction is zero.

    Returns:
        ê, (n,), dimensionless.
    """
    return np.array(_direction(np.asarray(error, dtype=float).tolist(), epsilon))


def oem(
    u_h: np.ndarray, error: np.ndarray, epsilon: float = 1e-9, reading: str = "signed"
) -> float:
    """Operator's effective magnitude, eq. 12: ``ω = ā · a_CL / ‖a_CL‖ = ‖ā‖ cos θ``.

    Args:
        u_h: axis-normalised operator action ā, (4,) in [−1, 1].
        error: ε = target − q, (4,) rad; its direction is the closed-loop direction a_CL.
        epsilon: error norm (rad) below which ω = 0 (robot at the target).
        reading: ``"signed"`` (the projection) or ``"clamped"`` (``max(projection, 0)``).

    Returns:
        ω, dimensionless, in [−‖ā‖, ‖ā‖] (``"signed"``) or [0, ‖ā‖] (``"clamped"``); 0 for a
        zero action or a zero error.
    """
    u_h = np.asarray(u_h, dtype=float).tolist()
    omega = _dot(u_h, _direction(np.asarray(error, dtype=float).tolist(), epsilon))
    if reading == "clamped":
        return max(omega, 0.0)
    if reading != "signed":
        raise ValueError(f"reading must be 'signed' or 'clamped', got {reading!r}")
    return omega


def gain(omega: float, nu: float, zeta_min: float | None = 0.0) -> float:
    """Controller gain ζ, 1/rad: eq. 13 ``ζ = ν ω`` (``zeta_min=None``), or with our floor for
    ω < 0, ``ζ = max(ν ω, ζ_min)``."""
    if zeta_min is None:
        return nu * omega
    return max(nu * omega, zeta_min)


def blend(u_h: np.ndarray, u_a: np.ndarray, p: float) -> np.ndarray:
    """Blended command, eq. 10: ``u_b = (1 − p*) u_h + p* u_a`` ((4,), normalised units).

    ``p = 0`` returns ``u_h`` exactly and ``p = 1`` returns ``u_a`` exactly.
    """
    if not (math.isfinite(p) and 0.0 <= p <= 1.0):
        raise ValueError(f"blending weight p* must be in [0, 1], got {p}")
    u_h = np.asarray(u_h, dtype=float)
    u_a = np.asarray(u_a, dtype=float)
    if p == 0.0:
        return u_h.copy()
    if p == 1.0:
        return u_a.copy()
    return (1.0 - p) * u_h + p * u_a


def _blend(u_h: list[float], u_a: list[float], p: float) -> list[float]:
    """:func:`blend` (eq. 10) of lists of floats with a valid ``p``, as a list (the same
    operations: ``(1 − p*) h + p* a`` per axis)."""
    if p == 0.0:
        return list(u_h)
    if p == 1.0:
        return list(u_a)
    w = 1.0 - p
    return [w * h + p * a for h, a in zip(u_h, u_a, strict=True)]


def blend_command(
    u_h: Sequence[float],
    u_a: Sequence[float],
    p: float,
    space: str = "lever",
    deadband: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
) -> list[float]:
    """The valve command of eq. 10, ``u_b = (1 − p*) u_h + p* u_a``, in the blend space
    ``space`` (``BlendParams.blend_space``).

    ``"lever"``: :func:`blend` of the two commands. ``"velocity"``: per axis i, with the dead
    band ``d_i``, ``u_b = V⁻¹((1 − p*) V(u_h) + p* u_a)``, where ``V`` is the valve map
    (:func:`~sc_drake.machine.valve.lever_to_velocity`: the velocity fraction a lever calls
    for) and ``V⁻¹`` its dead-band-compensated inverse
    (:func:`~sc_drake.machine.valve.velocity_to_lever`); u_a is already a velocity demand
    (the DSC's output stands for a cylinder velocity). ``p* = 0`` returns u_h exactly in both.

    Args:
        u_h: operator command, (4,) in [−1, 1].
        u_a: DSC command, (4,) in [−ι, ι] (ι = 1 for a command in [−1, 1]).
        p: blending weight p* in [0, 1] (not checked here; see :func:`blend`).
        space: ``"lever"`` or ``"velocity"``.
        deadband: the valves' dead band per axis, fraction of the lever (``"velocity"`` only).

    Returns:
        u_b, 4 floats in [−1, 1] (valve command units).
    """
    if space == "lever" or p == 0.0:
        return _blend(list(u_h), list(u_a), p)
    if space != "velocity":
        raise ValueError(f"blend space must be 'lever' or 'velocity', got {space!r}")
    w = 1.0 - p
    return [
        velocity_to_lever(w * lever_to_velocity(h, d) + p * a, d)
        for h, a, d in zip(u_h, u_a, deadband, strict=True)
    ]


def blend_weight(confidence: float, params: BlendParams) -> float:
    """p* from the prediction confidence c (outside the AEHR): gate + linear ramp + cap.

    ``p* = p_max · clip((c − c_min) / (c_full − c_min), 0, 1)``: 0 below the gate c_min,
    p_max (< 1) at and above c_full, linear in between; monotone non-decreasing in c.
    """
    c = float(confidence)
    if not (math.isfinite(c) and -1e-9 <= c <= 1.0 + 1e-9):
        raise ValueError(f"confidence must be in [0, 1], got {confidence}")
    ramp = (c - params.confidence_gate) / (params.confidence_full - params.confidence_gate)
    return params.p_max * min(max(ramp, 0.0), 1.0)


@dataclass(frozen=True, eq=False)
class BlendState:
    """State of the blender after one tick (what the DscBlender LeafSystem outputs).

    Attributes:
        p: blending weight p* in [0, 1).
        omega: OEM ω (frozen inside the AEHR).
        u_a: (4,) DSC command, normalised.
        u_b: (4,) blended command, normalised.
    """

    p: float
    omega: float
    u_a: np.ndarray
    u_b: np.ndarray


class DscBlenderCore:
    """One tick of DSC + OEM + blending, with Remark 3's static blending inside the AEHR."""

    def __init__(self, params: BlendParams | None = None) -> None:
        self.params = params if params is not None else BlendParams()

    def initial_state(self) -> BlendState:
        """No assistance: p* = 0, ω = 0, u_a = u_b = 0."""
        return BlendState(p=0.0, omega=0.0, u_a=np.zeros(4), u_b=np.zeros(4))

    def update(
        self,
        state: BlendState,
        u_h: np.ndarray,
        q: np.ndarray,
        target: np.ndarray,
        confidence: float,
        hold: bool,
        dt: float,
    ) -> BlendState:
        """Compute u_a (eq. 11), ω (eq. 12), ζ (eq. 13), p* and u_b (eq. 10) for one tick.

        Args:
            state: the previous :class:`BlendState` (for the frozen ω and the p* rate limit).
            u_h: operator command, (4,) in [−1, 1].
            q: joint positions, (4,) rad.
            target: predicted target subgoal, (4,) rad.
            confidence: prediction confidence in [0, 1].
            hold: True inside the AEHR (Remark 3: p* = p_hold, ω frozen).
            dt: control period, s (used by the optional p* rate limit).
        """
        u_h = check_command("u_h (operator command)", u_h)
        q = check_vector("q (joint positions)", q)
        target = check_vector("target", target)
        p, omega, u_a, u_b = self.advance(
            (state.p, state.omega),
            u_h.tolist(),
            q.tolist(),
            target.tolist(),
            confidence,
            hold,
            check_dt(dt),
        )
        return BlendState(p=p, omega=omega, u_a=u_a, u_b=u_b)

    def advance(
        self,
        prev: tuple[float, float],
        u_h: list[float],
        q: list[float],
        target: list[float],
        confidence: float,
        hold: bool,
        dt: float,
    ) -> tuple[float, float, np.ndarray, np.ndarray]:
        """:meth:`update` on inputs already validated (the LeafSystem checks its ports once),
        given as plain floats: for 4-vectors numpy's per-call cost dominates. Computes u_a
        (eq. 11), ω (eq. 12), ζ (eq. 13), p* and u_b (eq. 10) for one tick, returned as the
        fields of a :class:`BlendState`, ``(p*, ω, u_a (4,), u_b (4,))`` (no state object is
        built on the LeafSystem's path).

        Args:
            prev: ``(p*, ω)`` of the previous tick (for the rate limit, and ω frozen inside
                the AEHR).
            u_h: operator command, 4 floats in [−1, 1].
            q: joint positions, 4 floats, rad (finite).
            target: predicted target subgoal, 4 floats, rad (finite).
            confidence: prediction confidence in [0, 1] (checked by :func:`blend_weight`).
            hold: True inside the AEHR (Remark 3: p* = p_hold, ω frozen).
            dt: control period, s (> 0).
        """
        p_prev, omega_prev = prev
        prm = self.params
        error = [g - x for g, x in zip(target, q, strict=True)]  # ε = λ_G − q, rad
        if hold:
            omega = omega_prev
            p = prm.p_hold
        else:
            omega = _dot(u_h, _direction(error, prm.error_epsilon))  # eq. 12
            if prm.oem_reading == "clamped":  # "the portion ... along the same direction"
                omega = max(omega, 0.0)
            p = blend_weight(confidence, prm)
            if prm.alignment_weighting:
                norm = math.sqrt(_dot(u_h, u_h))
                p = p * min(max(omega / norm, 0.0), 1.0) if norm > 0.0 else 0.0
            if prm.p_rate_limit is not None:
                step = prm.p_rate_limit * dt
                p = min(max(p, p_prev - step), p_prev + step)
        zeta = gain(omega, prm.nu, prm.zeta_min)  # eq. 13
        # eq. 11 as dsc() computes it, ι tanh((ζ / 2) ε), with one numpy call: the products in
        # plain floats (numpy's order), tanh in numpy (math.tanh rounds differently)
        half = 0.5 * zeta
        u_a = np.tanh([half * e for e in error])
        if prm.iota != 1.0:  # ι · x is x itself for ι = 1
            u_a = prm.iota * u_a
        u_b = blend_command(u_h, u_a.tolist(), p, prm.blend_space, prm.valve_deadband)  # eq. 10
        return p, omega, u_a, np.array(u_b)
