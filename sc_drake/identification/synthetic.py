"""Synthetic multi-cycle demonstrations with known subgoals, and how recovered subgoals are scored.

**Generator** (:func:`generate_demo`). A simulated skilled operator repeats a cyclic task
through K known waypoints (default: 7 excavator subgoals of a trenching and truck-loading
cycle, in joint space within ``JOINT_LOWER .. JOINT_UPPER``) for ``n_cycles`` cycles and
returns to the first waypoint at the end. Per cycle, every waypoint is jittered by
``N(0, jitter_std^2)`` per joint. The commands are joint velocities over ``v_max``
(``a = v_max * u``, the joint-rate convention of the whole project), so the states integrate
``v_max * u``:

- a move from the *current* state to the next (jittered) waypoint: every joint that must move
  more than ``min_move`` follows a smooth trapezoidal velocity (raised-cosine ramps of
  ``ramp_s``) at a speed scaled so that the slowest joint runs at the segment's peak command
  (drawn in ``peak_command``) and all joints arrive together, *except* that each joint starts
  and stops up to ``lag_s`` late/early (uncoordinated joints); without noise the move lands
  exactly on the waypoint (the sampled profile is rescaled to the exact displacement);
- a pause of random length in ``pause_s`` at each waypoint, during which, with probability
  ``tap_probability``, one joint gets a small corrective tap (a raised-cosine pulse of
  amplitude in ``tap_amplitude`` and duration in ``tap_duration_s``);
- white Gaussian command noise of standard deviation ``command_noise_std`` on every channel
  and sample (clipped to [-1, 1]), which the states integrate too.

Because each move starts from where the machine is, noise and taps do not accumulate over
cycles. Everything is drawn from one ``numpy.random.Generator`` seeded by ``seed``; any m >= 1
works (give ``waypoints`` and ``v_max``).

**Scoring** (:func:`score_subgoals`). Distances are measured in eq. 9 units of the
demonstration's state range, ``d(a, b) = || (a - b) / h ||_2`` with ``h = (x_max - x_min) / 2``
per channel (so each channel's demonstrated range spans 2). Recovered and true subgoals are
matched one to one by minimum total distance (Hungarian assignment). A matched pair with
``d <= tolerance`` is **found**; a true subgoal not found is **missed**; a recovered subgoal
that is not found (unmatched, or matched farther than the tolerance) is **redundant**. So
``found + missed = K_true`` and ``found + redundant = K_recovered``. The default tolerance
0.3 is a third of the smallest distance between two of the default excavator subgoals
(≈ 0.93 in these units), so a found subgoal is unambiguously nearer its match than any other
true subgoal; it is about 3 times the per-joint jitter of the waypoints (0.03 rad over joint
spans of 0.6–2 rad) and leaves room for the bias of the eq. 8 distribution toward the incoming
path (the approach samples whose forward window sees the arrival).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from sc_drake.identification.logio import DemoLog, default_names
from sc_drake.machine.checks import (
    check_vector,
    require_count,
    require_fraction,
    require_interval,
    require_nonnegative,
    require_positive,
)
from sc_drake.machine.conventions import NOMINAL_RATES, NUM_JOINTS
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER

FloatArray = NDArray[np.float64]

#: Seven subgoals of a trenching and truck-loading cycle, joint space (swing, boom, stick,
#: bucket), rad: above the trench with the bucket open; bucket in the trench; scooped (stick
#: in, bucket curled); lifted out; swung over the truck; dumped (bucket open); swinging back.
EXCAVATOR_SUBGOALS: tuple[tuple[float, ...], ...] = (
    (0.00, 0.40, 1.10, 0.10),
    (0.00, 0.10, 1.30, 0.25),
    (0.00, 0.05, 1.95, 1.15),
    (0.00, 0.55, 1.85, 1.50),
    (1.50, 0.70, 1.55, 1.50),
    (1.50, 0.70, 1.20, -0.45),
    (0.60, 0.55, 1.15, 0.10),
)
#: Default scoring tolerance, eq. 9 units (see the module docstring).
DEFAULT_TOLERANCE = 0.3


@dataclass(frozen=True)
class SyntheticDemoParams:
    """Parameters of a synthetic demonstration (module docstring).

    Attributes:
        waypoints: K nominal subgoals, (K, m), state units (rad); K >= 2.
        v_max: full-command rate per channel, (m,), state units/s; None for
            :data:`~sc_drake.machine.conventions.NOMINAL_RATES` when m = 4, ones otherwise.
        limits: ((lower...), (upper...)) bounds of the states; None for the joint limits
            when m = 4, unbounded otherwise. Waypoints must lie inside; jitter is clipped.
        n_cycles: number of task cycles (>= 1).
        rate_hz: sampling rate, Hz.
        jitter_std: per-cycle waypoint jitter, state units (>= 0).
        command_noise_std: white command noise, command units (>= 0).
        pause_s: (min, max) pause at each waypoint, s.
        peak_command: (min, max) command of the slowest joint of a move, in (0, 1].
        ramp_s: (min, max) ramp time of the velocity profiles, s.
        lag_s: maximum start delay / early stop of each joint in a move, s (>= 0).
        min_move: a joint moves only if it must travel more than this, state units.
        tap_probability: probability of a corrective tap during a pause, [0, 1].
        tap_amplitude: (min, max) tap command amplitude, (0, 1].
        tap_duration_s: (min, max) tap duration, s.
        final_pause_s: pause at the end of the demonstration, s (> 0).
    """

    waypoints: tuple[tuple[float, ...], ...] = EXCAVATOR_SUBGOALS
    v_max: tuple[float, ...] | None = None
    limits: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    n_cycles: int = 3
    rate_hz: float = 50.0
    jitter_std: float = 0.03
    command_noise_std: float = 0.03
    pause_s: tuple[float, float] = (0.3, 1.5)
    peak_command: tuple[float, float] = (0.6, 0.9)
    ramp_s: tuple[float, float] = (0.15, 0.35)
    lag_s: float = 0.25
    min_move: float = 0.02
    tap_probability: float = 0.5
    tap_amplitude: tuple[float, float] = (0.1, 0.25)
    tap_duration_s: tuple[float, float] = (0.1, 0.2)
    final_pause_s: float = 1.5

    def __post_init__(self) -> None:
        w = np.asarray(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[0] < 2 or w.shape[1] < 1 or not np.all(np.isfinite(w)):
            raise ValueError(f"waypoints must be finite, shape (K >= 2, m >= 1), got {w.shape}")
        m = w.shape[1]
        object.__setattr__(self, "waypoints", tuple(tuple(r) for r in w.tolist()))
        if self.v_max is None:
            v = np.asarray(NOMINAL_RATES if m == NUM_JOINTS else np.ones(m))
        else:
            v = check_vector("SyntheticDemoParams.v_max", self.v_max, m, positive=True)
        object.__setattr__(self, "v_max", tuple(v.tolist()))
        if self.limits is None and m == NUM_JOINTS:
            object.__setattr__(self, "limits", (tuple(JOINT_LOWER), tuple(JOINT_UPPER)))
        if self.limits is not None:
            lim = np.asarray(self.limits, dtype=float)
            if lim.shape != (2, m) or np.any(lim[1] <= lim[0]):
                raise ValueError(f"limits must be (2, {m}) with lower < upper, got {lim.shape}")
            if np.any(w < lim[0]) or np.any(w > lim[1]):
                raise ValueError("waypoints must lie within limits")
            object.__setattr__(self, "limits", (tuple(lim[0].tolist()), tuple(lim[1].tolist())))
        require_count(self, "n_cycles")
        require_positive(self, "rate_hz", "final_pause_s")
        require_nonnegative(self, "jitter_std", "command_noise_std", "lag_s", "min_move")
        require_fraction(self, "tap_probability")
        for name in ("pause_s", "ramp_s", "tap_duration_s", "peak_command", "tap_amplitude"):
            require_interval(self, name, 0.0)
        for name in ("peak_command", "tap_amplitude"):
            if getattr(self, name)[1] > 1.0:
                raise ValueError(
                    f"SyntheticDemoParams.{name} must be <= 1, got {getattr(self, name)}"
                )

    @property
    def m(self) -> int:
        """State / command dimension."""
        return len(self.waypoints[0])


@dataclass(frozen=True, eq=False)
class SyntheticDemo:
    """A generated demonstration and its ground truth.

    Attributes:
        log: the demonstration (t, commands, states, names).
        subgoals: the nominal (true) subgoals, (K, m), state units.
        cycle_waypoints: the jittered waypoints actually targeted, (n_cycles + 1, K, m); the
            last row's first waypoint is the final return.
        visit_labels: true subgoal index of each visit, (V,) = (n_cycles K + 1,).
        arrival_index: sample at which each visit's pause starts, (V,).
        departure_index: sample at which each visit's pause ends, (V,).
    """

    log: DemoLog
    subgoals: FloatArray
    cycle_waypoints: FloatArray
    visit_labels: NDArray[np.int64]
    arrival_index: NDArray[np.int64]
    departure_index: NDArray[np.int64]


def _raised_cosine(steps: int) -> FloatArray:
    """A raised-cosine pulse of ``steps`` samples (>= 2), 0 at both ends and 1 at its middle."""
    return 0.5 * (1.0 - np.cos(2.0 * np.pi * np.arange(steps) / (steps - 1)))


def _smooth_trapezoid(tau: FloatArray, duration: float, ramp: float) -> FloatArray:
    """Unit-height trapezoid with raised-cosine ramps on [0, duration]; integral duration-ramp."""
    out = np.zeros_like(tau)
    inside = (tau >= 0) & (tau <= duration)
    up = inside & (tau < ramp)
    down = inside & (tau > duration - ramp)
    out[inside] = 1.0
    out[up] = 0.5 * (1.0 - np.cos(np.pi * tau[up] / ramp))
    out[down] = 0.5 * (1.0 - np.cos(np.pi * (duration - tau[down]) / ramp))
    return out


def _move_commands(
    delta: FloatArray, p: SyntheticDemoParams, v_max: FloatArray, rng: np.random.Generator
) -> FloatArray:
    """Clean commands (S, m) of one move by ``delta`` (module docstring)."""
    active = np.abs(delta) > p.min_move
    if not np.any(active):
        return np.zeros((0, delta.size))
    peak = rng.uniform(*p.peak_command)
    ramp = rng.uniform(*p.ramp_s)
    core = float(np.max(np.abs(delta[active]) / (peak * v_max[active]))) + ramp
    core = max(core, 2.0 * ramp)
    total = core + 2.0 * p.lag_s
    dt = 1.0 / p.rate_hz
    steps = int(np.ceil(total / dt)) + 1
    tau = np.arange(steps) * dt
    u = np.zeros((steps, delta.size))
    starts = rng.uniform(0.0, p.lag_s, delta.size) if p.lag_s > 0 else np.zeros(delta.size)
    stops = total - (rng.uniform(0.0, p.lag_s, delta.size) if p.lag_s > 0 else np.zeros(delta.size))
    for j in np.flatnonzero(active):
        dur = stops[j] - starts[j]
        r = min(ramp, 0.5 * dur)
        speed = delta[j] / (dur - r)
        u[:, j] = speed / v_max[j] * _smooth_trapezoid(tau - starts[j], dur, r)
        # Rescale the sampled profile so that its Euler integral lands exactly on the target.
        u[:, j] *= delta[j] / (np.sum(u[:, j]) * v_max[j] * dt)
    return u


def _pause_commands(seconds: float, p: SyntheticDemoParams, rng: np.random.Generator) -> FloatArray:
    """Clean commands (S, m) of a pause, with an optional corrective tap."""
    steps = max(1, int(round(seconds * p.rate_hz)))
    u = np.zeros((steps, p.m))
    if rng.uniform() < p.tap_probability:
        dur = rng.uniform(*p.tap_duration_s)
        n_tap = max(2, int(round(dur * p.rate_hz)))
        if n_tap + 2 < steps:
            j = int(rng.integers(p.m))
            amp = rng.uniform(*p.tap_amplitude) * rng.choice([-1.0, 1.0])
            start = int(rng.integers(1, steps - n_tap))
            u[start : start + n_tap, j] = amp * _raised_cosine(n_tap)
    return u


class _Integrator:
    """Appends command chunks (S, m), adding white noise, and integrates the states."""

    def __init__(self, q0: FloatArray, v_max: FloatArray, dt: float, rng: np.random.Generator):
        self.q = q0.copy()
        self.v_max = v_max
        self.dt = dt
        self.rng = rng
        self.commands: list[FloatArray] = []
        self.states: list[FloatArray] = []
        self.count = 0

    def run(self, clean: FloatArray, noise_std: float) -> None:
        """Append ``clean`` (S, m) plus white noise of ``noise_std``, clipped to [-1, 1]."""
        if clean.shape[0] == 0:
            return
        u = np.clip(clean + self.rng.normal(0.0, noise_std, clean.shape), -1.0, 1.0)
        steps = np.cumsum(u * self.v_max * self.dt, axis=0)
        self.states.append(self.q + np.vstack([np.zeros((1, u.shape[1])), steps[:-1]]))
        self.q = self.q + steps[-1]
        self.commands.append(u)
        self.count += u.shape[0]

    def demo(
        self,
        p: SyntheticDemoParams,
        targets: FloatArray,
        plan: list[tuple[int, int]],
        arrival: list[int],
        departure: list[int],
        truth: FloatArray | None = None,
    ) -> SyntheticDemo:
        """The demonstration integrated so far and its ground truth (``truth``, (K, m), or
        the nominal waypoints)."""
        commands = np.vstack(self.commands)
        cn, sn = default_names(p.m)
        log = DemoLog(
            t=np.arange(commands.shape[0]) * self.dt,
            commands=commands,
            states=np.vstack(self.states),
            command_names=cn,
            state_names=sn,
        )
        return SyntheticDemo(
            log=log,
            subgoals=np.asarray(p.waypoints if truth is None else truth, dtype=float),
            cycle_waypoints=targets,
            visit_labels=np.array([j for _, j in plan], dtype=np.int64),
            arrival_index=np.array(arrival, dtype=np.int64),
            departure_index=np.array(departure, dtype=np.int64),
        )


def _simulate(
    p: SyntheticDemoParams,
    rng: np.random.Generator,
    move: Callable[[_Integrator, FloatArray], None],
    pause: Callable[[_Integrator, float], None],
    drift: FloatArray | None = None,
    plan: Callable[[int, int], list[tuple[int, int]]] | None = None,
) -> SyntheticDemo:
    """The visits of a demonstration style: jittered targets, then per visit a move to it
    (``move(sim, delta)``, not before the first) and a pause (``pause(sim, seconds)``).

    Args:
        p: waypoints, rates, cycles, jitter and pauses.
        rng: the one random generator (draws in the same order for every style).
        move: appends the commands of a move by ``delta`` (m,) to ``sim``.
        pause: appends the commands of a pause of ``seconds`` to ``sim``.
        drift: (K, m) change of each waypoint per cycle (cycle c's target moves by
            ``c * drift``, state units), or None. The truth (``subgoals``) is then each
            waypoint's mean over the cycles, ``nominal + (n_cycles - 1) / 2 * drift``.
        plan: ``plan(n_cycles, K)`` gives the visits as (cycle, waypoint) pairs, drawn after
            the targets (None: every waypoint of every cycle in order, then the return to the
            first).
    """
    nominal = np.asarray(p.waypoints, dtype=float)
    k, m = nominal.shape
    targets = nominal[None] + rng.normal(0.0, p.jitter_std, size=(p.n_cycles + 1, k, m))
    truth = nominal
    if drift is not None:
        shift = np.minimum(np.arange(p.n_cycles + 1), p.n_cycles - 1)[:, None, None] * drift
        targets = targets + shift
        truth = nominal + 0.5 * (p.n_cycles - 1) * drift
    if p.limits is not None:
        lim = np.asarray(p.limits)
        targets = np.clip(targets, lim[0], lim[1])
    if plan is None:
        visits = [(c, j) for c in range(p.n_cycles) for j in range(k)] + [(p.n_cycles, 0)]
    else:
        visits = plan(p.n_cycles, k)
    sim = _Integrator(targets[0, 0], np.asarray(p.v_max, dtype=float), 1.0 / p.rate_hz, rng)
    arrival, departure = [], []
    for v, (c, j) in enumerate(visits):
        if v > 0:
            move(sim, targets[c, j] - sim.q)
        arrival.append(sim.count)
        pause(sim, p.final_pause_s if v == len(visits) - 1 else rng.uniform(*p.pause_s))
        departure.append(sim.count)
    return sim.demo(p, targets, visits, arrival, departure, truth)


def _plain_steps(p: SyntheticDemoParams, rng: np.random.Generator, motion_noise_std: float):
    """The project's ``move(sim, delta)`` and ``pause(sim, seconds)`` steps: white command noise
    of ``motion_noise_std`` while moving and ``p.command_noise_std`` while pausing."""

    def move(sim: _Integrator, delta: FloatArray) -> None:
        sim.run(_move_commands(delta, p, sim.v_max, rng), motion_noise_std)

    def pause(sim: _Integrator, seconds: float) -> None:
        sim.run(_pause_commands(seconds, p, rng), p.command_noise_std)

    return move, pause


def _moves_and_pauses(
    p: SyntheticDemoParams, rng: np.random.Generator, motion_noise_std: float
) -> SyntheticDemo:
    """The project's style (:func:`generate_demo`) with white command noise of
    ``motion_noise_std`` while moving and ``p.command_noise_std`` while pausing."""
    move, pause = _plain_steps(p, rng, motion_noise_std)
    return _simulate(p, rng, move, pause)


def generate_demo(params: SyntheticDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """Generate a multi-cycle demonstration with known subgoals.

    Args:
        params: generator parameters (default: 3 cycles of the 7 excavator subgoals, 50 Hz).
        seed: seed of the ``numpy.random.Generator`` that draws every random quantity.

    Returns:
        :class:`SyntheticDemo`: the log (commands in [-1, 1], states in state units, time from
        0 s) and the ground truth.
    """
    p = params if params is not None else SyntheticDemoParams()
    return _moves_and_pauses(p, np.random.default_rng(seed), p.command_noise_std)


@dataclass(frozen=True)
class SubgoalScore:
    """Outcome of :func:`score_subgoals`.

    Attributes:
        found: recovered subgoals matched to a true one within the tolerance.
        redundant: recovered subgoals not found (recovered - found).
        missed: true subgoals not found (true - found).
        matches: (recovered index, true index, distance) of every assigned pair.
    """

    found: int
    redundant: int
    missed: int
    matches: tuple[tuple[int, int, float], ...]


def normalized_distances(a: np.ndarray, b: np.ndarray, scale: np.ndarray) -> FloatArray:
    """Pairwise ``|| (a_i - b_j) / scale ||_2``, shape (len(a), len(b))."""
    s = np.asarray(scale, dtype=float)
    if np.any(~(s > 0)):
        raise ValueError(f"scale must be > 0 per channel, got {s}")
    diff = (np.asarray(a, dtype=float)[:, None, :] - np.asarray(b, dtype=float)[None]) / s
    return np.linalg.norm(diff, axis=-1)


def score_subgoals(
    recovered: np.ndarray,
    true: np.ndarray,
    scale: np.ndarray,
    tolerance: float = DEFAULT_TOLERANCE,
) -> SubgoalScore:
    """Score recovered subgoals against the true ones (module docstring).

    Args:
        recovered: (R, m) recovered subgoals, state units.
        true: (K, m) true subgoals, state units.
        scale: (m,) state units per eq.-9 unit, ``(x_max - x_min) / 2`` of the demonstration.
        tolerance: found if the matched distance is <= this, eq. 9 units (> 0).

    Returns:
        :class:`SubgoalScore`.
    """
    r = np.asarray(recovered, dtype=float).reshape(-1, np.shape(true)[-1])
    t = np.asarray(true, dtype=float)
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    d = normalized_distances(r, t, scale)
    rows, cols = linear_sum_assignment(d) if d.size else (np.array([], int), np.array([], int))
    matches = tuple((int(i), int(j), float(d[i, j])) for i, j in zip(rows, cols, strict=True))
    found = sum(1 for _, _, dist in matches if dist <= tolerance)
    return SubgoalScore(
        found=found, redundant=r.shape[0] - found, missed=t.shape[0] - found, matches=matches
    )


#: Pose tolerances of :func:`score_poses`, rad (max abs error over the joints). 0.15 is half
#: the smallest such distance between two of the default excavator subgoals (0.30, subgoals 0
#: and 1), so a subgoal found within it is nearer its match than any other true subgoal.
POSE_TOLERANCES: tuple[float, ...] = (0.1, 0.15)


@dataclass(frozen=True)
class PoseScore:
    """Outcome of :func:`score_poses`.

    Attributes:
        tolerances: the pose tolerances, state units (rad), increasing.
        found: per tolerance, recovered subgoals matched to a true one within it.
        redundant: recovered subgoals not found within the largest tolerance.
        missed: true subgoals not found within the largest tolerance.
        mean_error: mean over the true subgoals of the error of the nearest recovered
            subgoal, state units (rad).
        errors: that error per true subgoal, (K,).
    """

    tolerances: tuple[float, ...]
    found: tuple[int, ...]
    redundant: int
    missed: int
    mean_error: float
    errors: FloatArray


#: Pose-error norms of :func:`score_poses`.
POSE_NORMS = ("inf", "euclidean")


def score_poses(
    recovered: np.ndarray,
    true: np.ndarray,
    tolerances: tuple[float, ...] = POSE_TOLERANCES,
    norm: str = "inf",
) -> PoseScore:
    """Score recovered subgoal poses by their joint error.

    The error between two poses is ``max_j |a_j - b_j|`` (``norm="inf"``, the largest joint
    error) or ``||a - b||_2`` (``norm="euclidean"``), in state units (rad for joint angles).
    Recovered and true subgoals are matched one to one by minimum total error (Hungarian
    assignment); a matched pair within a tolerance counts as found at that tolerance. Unlike
    :func:`score_subgoals` (eq. 9 units), this measures how far each pose is from the truth
    in the joints' own units.

    Args:
        recovered: (R, m) recovered subgoals.
        true: (K, m) true subgoals.
        tolerances: increasing tolerances (> 0), state units.
        norm: one of :data:`POSE_NORMS`.

    Returns:
        :class:`PoseScore`.
    """
    if norm not in POSE_NORMS:
        raise ValueError(f"norm must be one of {POSE_NORMS}, got {norm!r}")
    t = np.asarray(true, dtype=float)
    r = np.asarray(recovered, dtype=float).reshape(-1, t.shape[-1])
    tol = tuple(float(v) for v in tolerances)
    if not tol or any(v <= 0 for v in tol) or list(tol) != sorted(tol):
        raise ValueError(f"tolerances must be increasing values > 0, got {tolerances}")
    if r.shape[0] == 0:
        raise ValueError("no recovered subgoals to score")
    diff = r[:, None, :] - t[None]
    err = np.max(np.abs(diff), axis=-1) if norm == "inf" else np.linalg.norm(diff, axis=-1)
    rows, cols = linear_sum_assignment(err)
    matched = err[rows, cols]
    found = tuple(int(np.count_nonzero(matched <= v)) for v in tol)
    nearest = err.min(axis=0)
    return PoseScore(
        tolerances=tol,
        found=found,
        redundant=r.shape[0] - found[-1],
        missed=t.shape[0] - found[-1],
        mean_error=float(nearest.mean()),
        errors=nearest,
    )
