"""The simulated operator's motor model: how its intent reaches the levers (pure python/numpy).

- **Reaction time**: a new movement starts after a lognormal delay (:func:`sample_reaction_time`).
- **Minimum-jerk sub-movements** (Flash & Hogan 1985): ``s(τ) = 10τ³ - 15τ⁴ + 6τ⁵``
  (:func:`min_jerk`), whose peak speed is ``1.875 D/T``, so a sub-movement over the distances
  ``D_i`` at a peak lever fraction takes ``T = max_i 1.875 D_i / (peak_lever v_max_i)``
  (:func:`movement_duration`).
- **Lever shaping**: saturation to [-1, 1], ``sign(u)|u|^γ`` (γ < 1: bang-bang tendency) and
  the operator's compensation of the valve's dead band (:func:`shape_levers`).
- **Signal-dependent noise** ``N(0, (σ₀ + k|u|)²)`` at the lever and a **first-order
  neuromuscular lag** ``T_N`` (:class:`NeuromuscularLag`; the noise is injected before the lag,
  scaled so that its standard deviation at the lever is σ₀ + k|u| whatever the period).

Per-lever arithmetic is in plain floats (numpy's per-call cost dominates on 4 values).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sc_drake.operators.params import SkillParams

#: Shortest sub-movement, s.
SHORTEST_MOVEMENT: float = 0.2


def sample_reaction_time(mean: float, cv: float, rng: np.random.Generator) -> float:
    """One reaction time, s: lognormal with mean ``mean`` (s) and coefficient of variation ``cv``.

    Args:
        mean: mean reaction time, s (> 0).
        cv: coefficient of variation [-] (>= 0).
        rng: the operator's random generator (one standard normal draw).
    """
    s2 = np.log1p(cv**2)
    return float(np.exp(np.log(mean) - 0.5 * s2 + np.sqrt(s2) * rng.standard_normal()))


def min_jerk(tau: float) -> tuple[float, float]:
    """Minimum-jerk profile s(τ) and ds/dτ for τ in [0, 1] (Flash & Hogan 1985).

    Args:
        tau: normalised time ``(t - t0) / T`` [-]; clipped to [0, 1].

    Returns:
        ``(s, ds/dτ)``: the fraction of the way covered [-] and its rate per unit τ.
    """
    t = min(max(tau, 0.0), 1.0)
    s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
    ds = 30.0 * t * t * (1.0 - t) * (1.0 - t)
    return s, ds


def movement_duration(span: np.ndarray, peak_lever: float, v_max: np.ndarray) -> float:
    """Duration of a minimum-jerk sub-movement of all joints at once, s.

    ``T = max(max_i 1.875 span_i / (peak_lever v_max_i), SHORTEST_MOVEMENT)``: the slowest
    joint peaks at ``peak_lever`` of its full-lever rate (the minimum-jerk peak speed is
    ``1.875 D/T``).

    Args:
        span: distance each joint moves, shape (4,), rad (>= 0).
        peak_lever: lever fraction at the peak speed [-].
        v_max: full-lever joint rates, shape (4,), rad/s.
    """
    return max(float(np.max(1.875 * span / (peak_lever * v_max))), SHORTEST_MOVEMENT)


def shape_levers(x: Sequence[float], gamma: float, compensation: float) -> list[float]:
    """Lever intent from the feedback law's output: saturation, ``sign(u)|u|^γ``, dead band.

    Each ``u`` is clipped to [-1, 1]; ``m = |u|^γ``; the lever is
    ``sign(u) (compensation + (1 - compensation) m)``, or 0 where ``m <= 1e-3``.

    Args:
        x: feedback-law levers, 4 floats.
        gamma: lever exponent γ [-] (< 1: bang-bang tendency).
        compensation: lever fraction the operator adds to a moving lever to cross the valve's
            dead band [-].

    Returns:
        the intended levers, 4 floats in [-1, 1].
    """
    pre = compensation
    intent = []
    for v in x:
        v = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
        m = abs(v) ** gamma
        sign = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
        intent.append(sign * (pre + (1.0 - pre) * m if m > 1e-3 else 0.0))
    return intent


def slow_levers(levers: Sequence[float], slowdown: Sequence[float], deadband: float) -> list[float]:
    """Levers slowed after overshoots: each deflection beyond ``deadband`` times its factor.

    ``u -> sign(u) (deadband + slowdown (|u| - deadband))`` where ``|u| > deadband``; levers
    inside the dead band are unchanged. The joint rate beyond the dead band is proportional
    to that deflection (the valve map), so the factor is the share of the speed kept.

    Args:
        levers: intended levers, 4 floats in [-1, 1].
        slowdown: per lever, the share of the deflection beyond the dead band kept [-], (0, 1].
        deadband: the dead band the operator believes in [-].

    Returns:
        the slowed levers, 4 floats in [-1, 1].
    """
    out = []
    for u, f in zip(levers, slowdown, strict=True):
        a = abs(u)
        if f < 1.0 and a > deadband:
            a = deadband + f * (a - deadband)
            u = a if u > 0.0 else -a
        out.append(u)
    return out


@dataclass(frozen=True)
class NeuromuscularLag:
    """Signal-dependent lever noise followed by a first-order neuromuscular lag, at period dt.

    Per lever: ``lever <- clip(lever + alpha (intent + (noise_base + noise_gain |intent|)
    noise_scale z - lever), -1, 1)`` with ``z`` standard normal.

    Attributes:
        alpha: the lag's discrete gain per period, ``1 - exp(-dt / T_N)`` [-].
        noise_scale: white input noise std giving std 1 at the lever after the lag,
            ``sqrt((2 - alpha) / alpha)`` [-].
        noise_base: σ₀, lever noise std at rest [-].
        noise_gain: k, lever noise std per unit lever [-].
    """

    alpha: float
    noise_scale: float
    noise_base: float
    noise_gain: float

    @classmethod
    def of(cls, skill: SkillParams, dt: float) -> NeuromuscularLag:
        """The lag and noise of ``skill`` (``neuromuscular_lag``, ``noise_*``) at period dt (s)."""
        alpha = float(1.0 - np.exp(-dt / skill.neuromuscular_lag))
        return cls(
            alpha=alpha,
            noise_scale=float(np.sqrt((2.0 - alpha) / alpha)),
            noise_base=skill.noise_base,
            noise_gain=skill.noise_gain,
        )

    def step(
        self, lever: Sequence[float], intent: Sequence[float], z: Sequence[float]
    ) -> tuple[float, ...]:
        """The levers one period on.

        Args:
            lever: the levers now, 4 floats in [-1, 1].
            intent: the intended levers (:func:`shape_levers`), 4 floats.
            z: standard normal draws, 4 floats.

        Returns:
            the new levers, 4 floats in [-1, 1].
        """
        nb, ng, scale, alpha = self.noise_base, self.noise_gain, self.noise_scale, self.alpha
        out = []
        for ui, zi, li in zip(intent, z, lever, strict=True):
            x = li + alpha * (ui + (nb + ng * abs(ui)) * scale * zi - li)
            out.append(-1.0 if x < -1.0 else (1.0 if x > 1.0 else x))
        return tuple(out)
