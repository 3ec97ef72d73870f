"""Further synthetic demonstration styles with known subgoals, and an RC-logger CSV format.

The project's generator (:func:`sc_drake.identification.synthetic.generate_demo`) moves all
joints of a segment together, with little command noise. Two other operator styles test how
the identification places subgoal poses:

- **Noisy** (:func:`generate_noisy_demo`): the same moves and pauses, with strong white
  command noise (``motion_noise_std``) on every channel and sample *while the machine moves*
  (from a departure to the next arrival) and the base noise during the pauses. The states
  integrate the noise, so a move ends near, not on, its waypoint.
- **Staggered** (:func:`generate_staggered_demo`): in each move the joints start one after
  another (a random order, each start delayed by a draw in ``stagger_s`` after the previous
  one's) with their own speed, so their moves overlap only in part; ``missing_joints`` of the
  moving joints (a draw) stop short of or beyond the waypoint by a draw in ``miss`` and are
  then brought onto it by one or more small corrective taps (raised-cosine pulses of amplitude
  at most ``tap_amplitude_max``) near the subgoal, before the pause.

- **Hesitant** (:func:`generate_hesitant_demo`): the project's moves, but a move is stopped,
  with probability ``probability``, at a random fraction of its way and held at rest for a
  while before it goes on: the machine at rest mid-phase, at a pose that is not a subgoal and
  that differs from cycle to cycle.
- **Deepening** (:func:`generate_deepening_demo`): the project's moves, but the waypoints of
  the dig (in the trench, scooped) move by a fixed step per cycle, as they do when a trench
  deepens; the truth is each waypoint's mean over the cycles.
- **Omitting** (:func:`generate_omitting_demo`): the project's moves, but in every cycle each
  inner step (waypoints 1 .. K-1) is left out with probability ``probability``, never two in
  a row: an operator who now and then goes straight on to the next step (from the scoop
  straight to the truck, say). The truth is still every waypoint.
- **Gentle** (:func:`generate_gentle_demo`): the project's moves, but in every cycle each inner
  step is, with probability ``probability``, approached and left gently: both moves at
  ``scale`` times the lever deflection (and so ``1 / scale`` times as long). The machine still
  goes to the step and rests there, but the MCV of a move scales with the deflection squared,
  so the step's switches fall under eq. 8's level in those cycles: a step the detector misses
  in some cycles, as the issue's demonstrations showed (a tuning style, added with the
  recovered visits, before any comparison on it).

All return a :class:`~sc_drake.identification.synthetic.SyntheticDemo`, whose ``subgoals``
(the nominal waypoints) are the truth; per cycle each waypoint is jittered as in the project's
generator, and everything is drawn from one ``numpy.random.Generator`` seeded by ``seed``.

**RC-logger format** (:func:`rc_format_table`, :func:`write_rc_csv`). The log of a scaled
radio-controlled hydraulic excavator as its logger writes it: columns ``Time`` (s, 3
decimals), the commands ``Boom Cmd, Stick Cmd, Bucket Cmd, Swing Cmd`` as raw PWM duty cycles
in percent (neutral 7.5, full scale 7.5 +- 2.5, a small per-channel trim and direction, 2
decimals), then the measured states ``Boom Ms, Stick Ms, Bucket Ms`` as cylinder pin-to-pin
lengths in cm (:mod:`~sc_drake.machine.cylinders`, sensor noise, 2 decimals) and ``Swing Ms`` in
rad (4 decimals); about 19 Hz with jitter (each step ``(1 + U(-jitter, jitter)) / rate_hz``,
taken on a 10x finer simulation grid, commands held between samples).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from sc_drake.identification.synthetic import (
    SyntheticDemo,
    SyntheticDemoParams,
    _Integrator,
    _move_commands,
    _moves_and_pauses,
    _pause_commands,
    _plain_steps,
    _raised_cosine,
    _simulate,
    _smooth_trapezoid,
)
from sc_drake.machine.checks import (
    Interval,
    is_integer,
    require_choice,
    require_count,
    require_fraction,
    require_interval,
    require_nonnegative,
    require_positive,
    validate,
)
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.cylinders import BOOM_CYLINDER, BUCKET_CYLINDER, STICK_CYLINDER

FloatArray = NDArray[np.float64]

#: Column names of the RC-logger format, in file order.
RC_TIME = "Time"
RC_COMMANDS = ("Boom Cmd", "Stick Cmd", "Bucket Cmd", "Swing Cmd")
RC_STATES = ("Boom Ms", "Stick Ms", "Bucket Ms", "Swing Ms")
#: Joint index (swing, boom, stick, bucket) of each RC column (boom, stick, bucket, swing).
RC_JOINT = (1, 2, 3, 0)
_RC_CYLINDERS = (BOOM_CYLINDER, STICK_CYLINDER, BUCKET_CYLINDER)


@dataclass(frozen=True)
class NoisyDemoParams:
    """Parameters of the noisy style (module docstring).

    Attributes:
        base: moves, pauses, waypoints and the base (pause) command noise.
        motion_noise_std: white command noise while moving, command units (>= 0).
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    motion_noise_std: float = 0.12

    def __post_init__(self) -> None:
        require_nonnegative(self, "motion_noise_std")


@dataclass(frozen=True)
class StaggeredDemoParams:
    """Parameters of the staggered style (module docstring).

    Attributes:
        base: waypoints, rates, limits, cycles, jitter, pauses, ramps and the white command
            noise (its lag and tap settings are not used: this style has its own).
        stagger_s: (min, max) delay between the starts of consecutive joints of a move, s
            (>= 0; (0, 0) starts them together, leaving the misses and taps).
        peak_command: (min, max) command of each joint's move, in (0, 1].
        missing_joints: (min, max) number of the moving joints whose move misses (integers,
            0 <= min <= max); the others land on the waypoint.
        miss: (min, max) distance by which a missing joint's move stops short of or beyond its
            waypoint, state units (>= 0).
        tap_amplitude_max: largest command of a corrective tap, in (0, 1].
        tap_duration_s: (min, max) duration of a tap, s.
        tap_gap_s: (min, max) pause between consecutive taps, s.
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    stagger_s: tuple[float, float] = (0.2, 0.7)
    peak_command: tuple[float, float] = (0.5, 0.9)
    missing_joints: tuple[int, int] = (1, 2)
    miss: tuple[float, float] = (0.03, 0.08)
    tap_amplitude_max: float = 0.3
    tap_duration_s: tuple[float, float] = (0.15, 0.3)
    tap_gap_s: tuple[float, float] = (0.1, 0.35)

    def __post_init__(self) -> None:
        for name in ("peak_command", "tap_duration_s", "tap_gap_s"):
            require_interval(self, name, 0.0)
        require_interval(self, "stagger_s", 0.0, strict=False)
        require_interval(self, "miss", 0.0, strict=False)
        a, b = self.missing_joints
        if not (is_integer(a) and is_integer(b)) or not 0 <= a <= b:
            raise ValueError(
                "StaggeredDemoParams.missing_joints must be integers (lo, hi), 0 <= lo <= hi, "
                f"got {self.missing_joints}"
            )
        object.__setattr__(self, "missing_joints", (int(a), int(b)))
        if self.peak_command[1] > 1.0:
            raise ValueError(
                f"StaggeredDemoParams.peak_command must be <= 1, got {self.peak_command}"
            )
        if not (np.isfinite(self.tap_amplitude_max) and 0 < self.tap_amplitude_max <= 1):
            raise ValueError(
                f"StaggeredDemoParams.tap_amplitude_max must be in (0, 1], got "
                f"{self.tap_amplitude_max}"
            )


def generate_noisy_demo(params: NoisyDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the noisy style (module docstring).

    Args:
        params: style parameters (default: the project's 3 cycles of 7 excavator subgoals at
            50 Hz, motion noise 0.12).
        seed: seed of the one random generator.

    Returns:
        The :class:`SyntheticDemo` (commands in [-1, 1], states in rad, time from 0 s).
    """
    pp = params if params is not None else NoisyDemoParams()
    return _moves_and_pauses(pp.base, np.random.default_rng(seed), pp.motion_noise_std)


def _staggered_move(
    delta: FloatArray, pp: StaggeredDemoParams, v_max: FloatArray, rng: np.random.Generator
) -> tuple[FloatArray, FloatArray]:
    """Clean commands (S, m) of a staggered move by ``delta`` that stops ``miss`` off, then
    the corrective taps (T, m) that remove the miss exactly (Euler sums)."""
    p = pp.base
    dt = 1.0 / p.rate_hz
    m = delta.size
    active = np.flatnonzero(np.abs(delta) > p.min_move)
    if active.size == 0:
        return np.zeros((0, m)), np.zeros((0, m))
    order = rng.permutation(active)
    n_miss = min(int(rng.integers(pp.missing_joints[0], pp.missing_joints[1] + 1)), active.size)
    missing = rng.permutation(active)[:n_miss]
    miss = np.zeros(m)
    miss[missing] = rng.uniform(*pp.miss, size=n_miss) * rng.choice([-1.0, 1.0], size=n_miss)
    main = delta - miss
    starts, profiles, t0 = [], [], 0.0
    for j in order:
        peak = rng.uniform(*pp.peak_command)
        ramp = rng.uniform(*p.ramp_s)
        dur = max(abs(main[j]) / (peak * v_max[j]) + ramp, 2.0 * ramp)
        steps = int(np.ceil(dur / dt)) + 1
        tau = np.arange(steps) * dt
        prof = _smooth_trapezoid(tau, dur, ramp)
        prof *= main[j] / (np.sum(prof) * v_max[j] * dt)  # lands exactly on delta - miss
        starts.append(int(round(t0 / dt)))
        profiles.append((j, prof))
        t0 += rng.uniform(*pp.stagger_s)
    total = max(s + prof.size for s, (_, prof) in zip(starts, profiles, strict=True))
    u = np.zeros((total, m))
    for s, (j, prof) in zip(starts, profiles, strict=True):
        u[s : s + prof.size, j] += prof
    taps: list[FloatArray] = []
    for j in missing:
        dur = rng.uniform(*pp.tap_duration_s)
        n_tap = max(3, int(round(dur * p.rate_hz)))
        shape = _raised_cosine(n_tap)
        capacity = pp.tap_amplitude_max * v_max[j] * dt * float(shape.sum())
        count = max(1, int(np.ceil(abs(miss[j]) / capacity)))
        for _ in range(count):
            gap = np.zeros((max(1, int(round(rng.uniform(*pp.tap_gap_s) * p.rate_hz))), m))
            pulse = np.zeros((n_tap, m))
            pulse[:, j] = miss[j] / count / (v_max[j] * dt * float(shape.sum())) * shape
            taps.extend([gap, pulse])
    return u, np.vstack(taps) if taps else np.zeros((0, m))


def generate_staggered_demo(
    params: StaggeredDemoParams | None = None, seed: int = 0
) -> SyntheticDemo:
    """A demonstration of the staggered style with corrective taps (module docstring).

    Args:
        params: style parameters (default: the project's 3 cycles of 7 excavator subgoals at
            50 Hz).
        seed: seed of the one random generator.

    Returns:
        The :class:`SyntheticDemo`; ``arrival_index`` is the end of each visit's last tap.
    """
    pp = params if params is not None else StaggeredDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)

    def move(sim: _Integrator, delta: FloatArray) -> None:
        clean, taps = _staggered_move(delta, pp, sim.v_max, rng)
        sim.run(clean, p.command_noise_std)
        sim.run(taps, p.command_noise_std)

    def pause(sim: _Integrator, seconds: float) -> None:
        sim.run(np.zeros((max(1, int(round(seconds * p.rate_hz))), p.m)), p.command_noise_std)

    return _simulate(p, rng, move, pause)


@dataclass(frozen=True)
class HesitantDemoParams:
    """Parameters of the hesitant style (module docstring).

    Attributes:
        base: the project's moves, pauses, waypoints and noise.
        probability: probability that a move hesitates, in [0, 1].
        fraction: (min, max) fraction of the move done before the hesitation, in (0, 1).
        hold_s: (min, max) time at rest in the hesitation, s.
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    probability: float = 0.4
    fraction: tuple[float, float] = (0.3, 0.7)
    hold_s: tuple[float, float] = (0.3, 1.0)

    def __post_init__(self) -> None:
        require_fraction(self, "probability")
        require_interval(self, "fraction", 0.0)
        require_interval(self, "hold_s", 0.0)
        if self.fraction[1] >= 1.0:
            raise ValueError(f"HesitantDemoParams.fraction must be < 1, got {self.fraction}")


def generate_hesitant_demo(
    params: HesitantDemoParams | None = None, seed: int = 0
) -> SyntheticDemo:
    """A demonstration of the hesitant style (module docstring).

    Args:
        params: style parameters (default: the project's 3 cycles of 7 excavator subgoals at
            50 Hz; 40 % of the moves hesitate for 0.3-1.0 s after 30-70 % of their way).
        seed: seed of the one random generator.

    Returns:
        The :class:`SyntheticDemo`; the hesitations are inside the moves, not visits.
    """
    pp = params if params is not None else HesitantDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)

    def move(sim: _Integrator, delta: FloatArray) -> None:
        if rng.uniform() < pp.probability:
            part = rng.uniform(*pp.fraction) * delta
            sim.run(_move_commands(part, p, sim.v_max, rng), p.command_noise_std)
            hold = np.zeros((max(1, int(round(rng.uniform(*pp.hold_s) * p.rate_hz))), p.m))
            sim.run(hold, p.command_noise_std)
            delta = delta - part
        sim.run(_move_commands(delta, p, sim.v_max, rng), p.command_noise_std)

    def pause(sim: _Integrator, seconds: float) -> None:
        sim.run(_pause_commands(seconds, p, rng), p.command_noise_std)

    return _simulate(p, rng, move, pause)


#: Per-cycle change of the default excavator waypoints in the deepening style, rad: the
#: bucket in the trench (1) and scooped (2) go 0.015 rad lower on the boom and 0.01 rad
#: farther in on the stick every cycle (10 cycles: 0.135 and 0.09 rad in all).
DEEPENING_DRIFT: tuple[tuple[int, int, float], ...] = (
    (1, 1, -0.015),
    (1, 2, 0.01),
    (2, 1, -0.015),
    (2, 2, 0.01),
)


@dataclass(frozen=True)
class DeepeningDemoParams:
    """Parameters of the deepening style (module docstring).

    Attributes:
        base: the project's moves, pauses, waypoints and noise.
        drift: (waypoint, channel, change per cycle in state units) triples.
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    drift: tuple[tuple[int, int, float], ...] = DEEPENING_DRIFT

    def __post_init__(self) -> None:
        k, m = len(self.base.waypoints), self.base.m
        for w, c, step in self.drift:
            if not (0 <= int(w) < k and 0 <= int(c) < m and np.isfinite(step)):
                raise ValueError(
                    f"DeepeningDemoParams.drift entries must be (waypoint < {k}, channel < {m}, "
                    f"finite step), got {(w, c, step)}"
                )

    def drift_array(self) -> FloatArray:
        """The drift as a (K, m) array of per-cycle changes."""
        out = np.zeros((len(self.base.waypoints), self.base.m))
        for w, c, step in self.drift:
            out[int(w), int(c)] += float(step)
        return out


def generate_deepening_demo(
    params: DeepeningDemoParams | None = None, seed: int = 0
) -> SyntheticDemo:
    """A demonstration of the deepening style (module docstring).

    Args:
        params: style parameters (default: :data:`DEEPENING_DRIFT` on the project's cycle).
        seed: seed of the one random generator.

    Returns:
        The :class:`SyntheticDemo`; ``subgoals`` is each waypoint's mean over the cycles.
    """
    pp = params if params is not None else DeepeningDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)

    move, pause = _plain_steps(p, rng, p.command_noise_std)

    return _simulate(p, rng, move, pause, drift=pp.drift_array())


@dataclass(frozen=True)
class RcLogParams:
    """Parameters of an RC-logger log (module docstring).

    Attributes:
        style: ``"staggered"``, ``"noisy"`` or ``"project"`` (the project's generator).
        n_cycles: task cycles (6 of the staggered style give about 3.5 min).
        rate_hz: nominal logger rate, Hz.
        jitter: relative jitter of each time step, in [0, 1).
        trim: (min, max) per-channel offset of the PWM neutral from 7.5, duty percent.
        length_noise_cm: cylinder length sensor noise (standard deviation), cm.
        swing_noise_rad: swing angle sensor noise, rad.
        start_time_s: time stamp of the first row, s.
    """

    style: str = "staggered"
    n_cycles: int = 6
    rate_hz: float = 19.0
    jitter: float = 0.3
    trim: tuple[float, float] = (-0.08, 0.08)
    length_noise_cm: float = 0.02
    swing_noise_rad: float = 0.002
    start_time_s: float = 12.345

    def __post_init__(self) -> None:
        require_choice(self, "style", ("staggered", "noisy", "project"))
        require_count(self, "n_cycles")
        require_positive(self, "rate_hz")
        validate(self, {"jitter": Interval(0, 1, closed="left")})
        require_nonnegative(self, "length_noise_cm", "swing_noise_rad")
        require_interval(self, "trim")


@dataclass(frozen=True, eq=False)
class RcLog:
    """An RC-logger table and its truth.

    Attributes:
        columns: the column names in file order (time, 4 commands, 4 states).
        table: the values as logged (rounded), shape (N, 9).
        decimals: decimals of each column as written.
        subgoals_joint: true subgoals in joint space (swing, boom, stick, bucket), (K, 4), rad.
        subgoals_rc: the same in the RC state units and order (boom, stick, bucket cm; swing
            rad), (K, 4).
    """

    columns: tuple[str, ...]
    table: FloatArray
    decimals: tuple[int, ...]
    subgoals_joint: FloatArray
    subgoals_rc: FloatArray


def joints_to_rc_states(q: np.ndarray) -> FloatArray:
    """Joint angles (..., 4) (swing, boom, stick, bucket), rad, to RC states (..., 4): boom,
    stick, bucket cylinder lengths in cm, swing in rad."""
    q = np.asarray(q, dtype=float)
    out = np.empty_like(q)
    for c, cyl in enumerate(_RC_CYLINDERS):
        out[..., c] = 100.0 * cyl.length(q[..., c + 1])
    out[..., 3] = q[..., 0]
    return out


def rc_states_to_joints(x: np.ndarray) -> FloatArray:
    """Inverse of :func:`joints_to_rc_states`: RC states (..., 4) to joint angles (..., 4), rad."""
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    for c, cyl in enumerate(_RC_CYLINDERS):
        out[..., c + 1] = cyl.angle(x[..., c] / 100.0)
    out[..., 0] = x[..., 3]
    return out


def rc_format_table(params: RcLogParams | None = None, seed: int = 0) -> RcLog:
    """An RC-logger table of a synthetic demonstration (module docstring).

    Args:
        params: format and style parameters.
        seed: seed of the demonstration and of the logger's jitter, trim and sensor noise.

    Returns:
        :class:`RcLog`.
    """
    rp = params if params is not None else RcLogParams()
    fine = 10.0 * rp.rate_hz
    base = SyntheticDemoParams(n_cycles=rp.n_cycles, rate_hz=fine)
    if rp.style == "staggered":
        demo = generate_staggered_demo(StaggeredDemoParams(base=base), seed)
    elif rp.style == "noisy":
        demo = generate_noisy_demo(NoisyDemoParams(base=base), seed)
    else:
        from sc_drake.identification.synthetic import generate_demo

        demo = generate_demo(base, seed)
    log = demo.log
    rng = np.random.default_rng([seed, 19])
    num = log.n_samples
    steps = np.maximum(1, np.round(10.0 * (1.0 + rng.uniform(-rp.jitter, rp.jitter, num))))
    idx = np.cumsum(steps).astype(np.int64) - int(steps[0])
    idx = idx[idx < num]
    u = log.commands[idx][:, list(RC_JOINT)]
    direction = rng.choice([-1.0, 1.0], size=NUM_JOINTS)
    neutral = 7.5 + rng.uniform(*rp.trim, size=NUM_JOINTS)
    pwm = neutral + 2.5 * direction * u
    states = joints_to_rc_states(log.states[idx])
    states[:, :3] += rng.normal(0.0, rp.length_noise_cm, (idx.size, 3))
    states[:, 3] += rng.normal(0.0, rp.swing_noise_rad, idx.size)
    t = rp.start_time_s + log.t[idx]
    decimals = (3, 2, 2, 2, 2, 2, 2, 2, 4)
    table = np.column_stack([t, pwm, states])
    for c, d in enumerate(decimals):
        table[:, c] = np.round(table[:, c], d)
    return RcLog(
        columns=(RC_TIME, *RC_COMMANDS, *RC_STATES),
        table=table,
        decimals=decimals,
        subgoals_joint=demo.subgoals,
        subgoals_rc=joints_to_rc_states(demo.subgoals),
    )


def write_rc_csv(
    path: str | Path,
    params: RcLogParams | None = None,
    seed: int = 0,
    cut_final_row: bool = False,
) -> RcLog:
    """Write an RC-logger CSV (module docstring).

    Args:
        path: output ``.csv`` file.
        params: format and style parameters.
        seed: seed (see :func:`rc_format_table`).
        cut_final_row: end the file inside a number of the last row, as a logger killed while
            writing leaves it: the row stops after the first three characters of its 8th
            field (``Bucket Ms``, e.g. ``13.`` of ``13.42``), so it has no ``Swing Ms``, with
            no end of line.

    Returns:
        The :class:`RcLog` written (its table includes the full last row).
    """
    rc = rc_format_table(params, seed)
    lines = [",".join(rc.columns)]
    for row in rc.table:
        lines.append(",".join(f"{v:.{d}f}" for v, d in zip(row, rc.decimals, strict=True)))
    text = "\n".join(lines) + "\n"
    if cut_final_row:
        fields = lines[-1].split(",")
        partial = ",".join(fields[:7]) + "," + fields[7][:3]
        text = "\n".join(lines[:-1]) + "\n" + partial
    Path(path).write_text(text, encoding="utf-8")
    return rc


@dataclass(frozen=True)
class OmittingDemoParams:
    """Parameters of the omitting style (module docstring).

    Attributes:
        base: the project's moves, pauses, waypoints and noise.
        probability: probability that an inner step is left out of a cycle, in [0, 1].
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    probability: float = 0.2

    def __post_init__(self) -> None:
        require_fraction(self, "probability")


def generate_omitting_demo(
    params: OmittingDemoParams | None = None, seed: int = 0
) -> SyntheticDemo:
    """A demonstration of the omitting style (module docstring).

    Returns:
        The :class:`SyntheticDemo`; ``visit_labels`` holds the steps visited, so a step left
        out has no visit in its cycle.
    """
    pp = params if params is not None else OmittingDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)

    move, pause = _plain_steps(p, rng, p.command_noise_std)

    def plan(n_cycles: int, k: int) -> list[tuple[int, int]]:
        out, left_out = [], False
        for c in range(n_cycles):
            for j in range(k):
                left_out = j > 0 and not left_out and rng.uniform() < pp.probability
                if not left_out:
                    out.append((c, j))
        return out + [(n_cycles, 0)]

    return _simulate(p, rng, move, pause, plan=plan)


@dataclass(frozen=True)
class GentleDemoParams:
    """Parameters of the gentle style (module docstring).

    Attributes:
        base: the project's moves, pauses, waypoints and noise.
        probability: probability that an inner step is approached and left gently in a cycle,
            in [0, 1].
        scale: lever deflection of a gentle move, a fraction of the base ``peak_command``, in
            (0, 1].
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    probability: float = 0.5
    scale: float = 0.3

    def __post_init__(self) -> None:
        require_fraction(self, "probability")
        if not 0.0 < self.scale <= 1.0:
            raise ValueError(f"GentleDemoParams.scale must lie in (0, 1], got {self.scale}")


def generate_gentle_demo(params: GentleDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the gentle style (module docstring).

    Returns:
        The :class:`SyntheticDemo`; every waypoint of every cycle is visited.
    """
    pp = params if params is not None else GentleDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)
    k = len(p.waypoints)
    # visit v is gentle (v = c K + j, inner steps only); the last visit is the final return
    gentle = [0 < v % k and rng.uniform() < pp.probability for v in range(p.n_cycles * k)]
    gentle.append(False)
    lo, hi = p.peak_command
    soft = dataclasses.replace(p, peak_command=(lo * pp.scale, hi * pp.scale))
    moves = iter(range(1, len(gentle)))

    def move(sim, delta: FloatArray) -> None:
        v = next(moves)  # the move into visit v, out of visit v - 1
        q = soft if gentle[v] or gentle[v - 1] else p
        sim.run(_move_commands(delta, q, sim.v_max, rng), p.command_noise_std)

    def pause(sim, seconds: float) -> None:
        sim.run(_pause_commands(seconds, p, rng), p.command_noise_std)

    return _simulate(p, rng, move, pause)
