"""Real-time hydraulic actuator model of the four functions (pure numpy, no Drake import).

Signal chain per function i (valve, pump, cylinder, joint):

    valve command u_i ∈ [-1, 1]
      → joystick-side dead band with re-scaling   s_i = sign(u_i) · max(|u_i| - d, 0) / (1 - d)
      → first-order spool lag                      dx_i/dt = (s_i - x_i) / tau
        (discretised exactly; the flow of each period uses the spool's exact mean over it)
      → demanded flow                              Q_i = x_i · Q_max,i
      → single-pump flow sharing                   Q_i ← Q_i · min(1, Q_pump / Σ_j |Q_j|)
      → cylinder speed                             dL_i/dt = Q_i / A_i
      → joint rate through the moment arm          dθ_i/dt = (dL_i/dt) / (dL/dθ)(θ_i)
      → integrated position reference              θ_ref ← clip(θ_ref + dθ/dt · h, stroke limits)

The swing is driven by a hydraulic motor: dθ/dt = Q / D (displacement D per radian).
The reference ``[θ_ref, dθ_ref/dt]`` is tracked by the plant's PD-controlled actuators, so the
arm holds its pose against gravity at zero command (a velocity-only model, integrating no
position, lets the arm sag under its weight).

**Out-of-range commands** are clipped to [-1, 1] (a valve cannot open past full); NaN or a
wrong size raises ``ValueError``.

Flows are normalised: ``Q_max`` is expressed through the *rated* joint rate — the full-command
rate at the rated angle (mid-stroke) — so ``Q_max,i = rate_i · A_i · r_i(θ_rated,i)``.
At other angles the rate follows the moment arm, as on a real machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sc_drake.machine.checks import Interval, require_positive, validate
from sc_drake.machine.conventions import NOMINAL_RATES, NUM_JOINTS, VALVE_DEAD_BAND
from sc_drake.machine.cylinders import CYLINDERS, JOINT_LOWER, JOINT_UPPER, pin_triangle


@dataclass(frozen=True)
class HydraulicParams:
    """Parameters of :class:`HydraulicModel`.

    Attributes:
        rated_rates: full-command joint rate at the rated angle, rad/s, joint order; default
            :data:`~sc_drake.machine.conventions.NOMINAL_RATES` (the ZX200's joint limits).
        rated_angles: angle at which ``rated_rates`` hold, rad; default mid-stroke.
        dead_band: joystick-side dead band as a fraction of the lever, per function; default
            :data:`~sc_drake.machine.conventions.VALVE_DEAD_BAND` (0.1, the low end of the
            0.1–0.15 typical of full-size machines, an estimate).
        spool_tau: spool time constant, s. 0.05 s: the slow end of RC servo valves
            (0.02–0.05 s) and the fast end of full-size pilot-operated spools (0.05–0.15 s).
        pump_share: pump flow limit as a fraction of the sum of the four functions' maximum
            flows. A single-pump machine cannot feed every function at full speed at once;
            0.6 (≈ the flow of two and a half functions) is an estimate for a fixed-
            displacement hobby pump.
        period: update period of the discrete model, s (the 20 ms control period).
        swing_displacement: swing motor displacement referred to the swing, m³/rad (sets the
            swing flow; 1/12-scale estimate).
    """

    rated_rates: tuple[float, ...] = NOMINAL_RATES
    rated_angles: tuple[float, ...] = field(
        default_factory=lambda: tuple(0.5 * (JOINT_LOWER + JOINT_UPPER))
    )
    dead_band: tuple[float, ...] = VALVE_DEAD_BAND
    spool_tau: float = 0.05
    pump_share: float = 0.6
    period: float = 0.02
    swing_displacement: float = 2.0e-6

    def __post_init__(self) -> None:
        for name in ("rated_rates", "rated_angles", "dead_band"):
            v = getattr(self, name)
            if len(v) != NUM_JOINTS:
                raise ValueError(f"HydraulicParams.{name} needs {NUM_JOINTS} values, got {len(v)}")
        if not all(r > 0 for r in self.rated_rates):
            raise ValueError(f"HydraulicParams.rated_rates must be > 0, got {self.rated_rates}")
        if not all(0 <= d < 1 for d in self.dead_band):
            raise ValueError(f"HydraulicParams.dead_band must be in [0, 1), got {self.dead_band}")
        require_positive(self, "spool_tau", "period", "swing_displacement")
        validate(self, {"pump_share": Interval(0, 1, closed="right")})


def validate_command(u: np.ndarray, name: str = "valve_command") -> np.ndarray:
    """Check a 4-vector command and clip it to [-1, 1].

    Raises:
        ValueError: wrong size or a non-finite entry (names the input).
    """
    return np.array(_clipped_command(u, name))


def _clipped_command(u, name: str) -> list[float]:
    """:func:`validate_command` as 4 plain floats (the same checks and clipping)."""
    arr = np.asarray(u, dtype=float).reshape(-1)
    if arr.shape != (NUM_JOINTS,):
        raise ValueError(f"{name} must have {NUM_JOINTS} entries, got shape {arr.shape}")
    values = arr.tolist()
    total = values[0]  # summed in numpy's order for 4 values: a finite sum means finite entries
    for v in values[1:]:
        total += v
    if not math.isfinite(total):
        raise ValueError(f"{name} contains NaN or inf: {arr}")
    return [min(max(v, -1.0), 1.0) for v in values]


class HydraulicModel:
    """The hydraulic signal chain as a discrete-time model with exact spool discretisation.

    State: spool positions ``x (4,)`` (normalised, [-1, 1]) and position reference
    ``q_ref (4,)`` (rad). Call :meth:`step` once per ``params.period``.
    """

    def __init__(self, params: HydraulicParams = HydraulicParams()) -> None:
        self.params = params
        p = params
        self.lower = JOINT_LOWER.copy()
        self.upper = JOINT_UPPER.copy()
        self.dead_band = np.array(p.dead_band)
        #: displacement per radian of joint motion: piston area × moment arm (m³/rad), or the
        #: swing motor's displacement; evaluated per step at the current angle.
        self.areas = np.array(
            [p.swing_displacement] + [c.piston_area for c in CYLINDERS[1:]], dtype=float
        )
        # Pin-triangle constants of the three cylinders, as arrays for one vectorised
        # moment-arm evaluation per step (the swing motor's "moment arm" is 1).
        cyl = CYLINDERS[1:]
        self._theta0 = np.array([c.theta0 for c in cyl])
        self._gain = np.array([c.gain for c in cyl])
        self._a2b2 = np.array([c.triangle_constants[0] for c in cyl])
        self._ab2 = np.array([c.triangle_constants[1] for c in cyl])
        r_rated = self._moment_arms(np.array(p.rated_angles))
        #: maximum flow per function, m³/s
        self.q_max = np.array(p.rated_rates) * self.areas * r_rated
        self.q_pump = p.pump_share * float(np.sum(self.q_max))
        self._alpha = float(np.exp(-p.period / p.spool_tau))
        #: mean of exp(-t / tau) over one period: the spool's exact average over a period is
        #: s + (x_k - s) * _mean_factor (so the reference integrates the continuous lag exactly)
        self._mean_factor = float(p.spool_tau / p.period * (1.0 - self._alpha))
        # the same constants as plain floats, per function, for :meth:`step_values`: the
        # valve's (dead band, maximum flow) and the joint's (displacement, stroke limits)
        self._valves = tuple(zip(self.dead_band.tolist(), self.q_max.tolist(), strict=True))
        self._joints = tuple(
            zip(self.areas.tolist(), self.lower.tolist(), self.upper.tolist(), strict=True)
        )
        self._triangles = tuple(
            zip(
                self._theta0.tolist(),
                self._gain.tolist(),
                self._a2b2.tolist(),
                self._ab2.tolist(),
                strict=True,
            )
        )

    def _moment_arms(self, q: np.ndarray) -> np.ndarray:
        """Moment arm per function, m/rad (1 for the swing motor), shape (4,)."""
        phi = self._theta0 + self._gain * q[1:]
        out = np.ones(NUM_JOINTS)
        out[1:] = pin_triangle(phi, self._a2b2, self._ab2, self._gain)[1]
        return out

    def shape(self, u: np.ndarray) -> np.ndarray:
        """Dead band with re-scaling of a clipped command, shape (4,)."""
        d = self.dead_band
        return np.sign(u) * np.maximum(np.abs(u) - d, 0.0) / (1.0 - d)

    def flows(self, spool: np.ndarray) -> np.ndarray:
        """Flows after pump sharing, m³/s, shape (4,), for spool positions ``spool``."""
        demand = spool * self.q_max
        total = float(np.sum(np.abs(demand)))
        if total > self.q_pump:
            demand = demand * (self.q_pump / total)
        return demand

    def joint_rates(self, flows: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """Joint rates from flows at the reference pose, rad/s, shape (4,)."""
        return flows / (self.areas * self._moment_arms(q_ref))

    def step(
        self, spool: np.ndarray, q_ref: np.ndarray, command: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one period.

        The vector form of the chain is ``s = shape(clip(u))``, ``x' = s + (x - s) α``,
        ``rate = joint_rates(flows(s + (x - s) m), q_ref)`` (m: :attr:`_mean_factor`), then the
        reference integrated and clamped; :meth:`step_values` computes it in plain floats.

        Args:
            spool: spool positions, shape (4,).
            q_ref: position reference, rad, shape (4,).
            command: valve command, shape (4,), clipped to [-1, 1] (see module docstring).

        Returns:
            (new spool, new q_ref, reference rate rad/s), each (4,). At a stroke limit the rate
            is the clamped reference's actual rate (zero once the reference sits on the limit).

        Raises:
            ValueError: a command of the wrong size or with a non-finite entry.
        """
        new_spool, q_new, rate = self.step_values(
            np.asarray(spool, dtype=float).tolist(),
            np.asarray(q_ref, dtype=float).tolist(),
            command,
        )
        return np.array(new_spool), np.array(q_new), np.array(rate)

    def step_values(
        self, spool: list[float], q_ref: list[float], command
    ) -> tuple[list[float], list[float], list[float]]:
        """:meth:`step` on plain floats: the same operations per function in the same order
        as the vector form (:meth:`shape`, :meth:`flows`, :meth:`joint_rates`), so the same
        numbers; for 4 values numpy's per-call cost dominates.

        Args:
            spool: spool positions, 4 floats.
            q_ref: position reference, 4 floats, rad.
            command: valve command, 4 values (validated and clipped as by
                :func:`validate_command`).

        Returns:
            (new spool, new q_ref, reference rate rad/s), 4 floats each.
        """
        return self.step_clipped(spool, q_ref, _clipped_command(command, "valve_command"))

    def step_clipped(
        self, spool: list[float], q_ref: list[float], u: list[float]
    ) -> tuple[list[float], list[float], list[float]]:
        """:meth:`step_values` on a command already checked finite and clipped to [-1, 1]
        (``u``, 4 floats), as a caller that validated it passes it (no second check)."""
        alpha, mean = self._alpha, self._mean_factor
        new_spool, demand = [], []
        for v, x, (d, q_max) in zip(u, spool, self._valves, strict=True):
            sign = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
            opening = abs(v) - d
            s = sign * (opening if opening > 0.0 else 0.0) / (1.0 - d)  # shape()
            new_spool.append(s + (x - s) * alpha)
            # the spool's exact mean over the period drives the flow of that period
            demand.append((s + (x - s) * mean) * q_max)
        total = abs(demand[0])  # flows(): pump sharing, summed in numpy's order
        for f in demand[1:]:
            total += abs(f)
        if total > self.q_pump:
            scale = self.q_pump / total
            demand = [f * scale for f in demand]
        arms = [1.0]  # the swing motor's "moment arm"
        for theta, (theta0, gain, a2b2, ab2) in zip(q_ref[1:], self._triangles, strict=True):
            phi = theta0 + gain * theta
            arms.append(pin_triangle(phi, a2b2, ab2, gain, math.cos, math.sin, math.sqrt)[1])
        h = self.params.period
        q_new, rate = [], []
        for f, arm, q, (area, lower, upper) in zip(demand, arms, q_ref, self._joints, strict=True):
            r = f / (area * arm)  # joint_rates()
            free = q + r * h
            clamped = min(max(free, lower), upper)
            q_new.append(clamped)
            rate.append(r if clamped == free else (clamped - q) / h)
        return new_spool, q_new, rate
