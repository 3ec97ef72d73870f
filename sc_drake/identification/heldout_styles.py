"""Held-out demonstration styles: made to check the recurrent subgoal rule on demonstrations
that no setting of it was chosen on.

These styles were written before any setting of the recurrent rule was compared on them, and
the benchmark (``benchmarks/identification_quality.py``) never chooses a setting on them: it
reports them, marked held-out. Each is built from the project's own pieces (the staggered
style's moves, misses and taps; white command noise on every sample) and has the 7 excavator
subgoals of :data:`~sc_drake.identification.synthetic.EXCAVATOR_SUBGOALS` as its truth:

- **mixed** (:func:`generate_mixed_demo`): staggered joints, misses brought on by corrective
  taps, and white command noise ``noise_std`` on every sample, moving and holding alike.
- **skipping** (:func:`generate_skipping_demo`): the mixed style, but in every cycle each inner
  step (waypoints 1 .. K-1) is left out with probability ``skip_probability``: the operator
  blends the move before it into the move after it, so that step shows in only some cycles.
  Two steps in a row are never left out, and the first waypoint (the start of a cycle) never.
- **revisit** (:func:`generate_revisit_demo`): the mixed style with one pose visited twice a
  cycle: after dumping (waypoint 5) the bucket curls back to the carry pose over the truck
  (waypoint 4) before swinging back (waypoint 6).
- **slow rate**: the mixed style sampled at another rate (``rate_hz`` of the base parameters,
  20 Hz in the benchmark against the project's 50 Hz).

A second set was written later, after the first set had been measured and the recurrent rule
tuned, and again before any setting was compared on it:

- **flowing** (:func:`generate_flowing_demo`): the mixed style with pauses that vary widely
  (``pause_s``, 0.1-2.5 s), and in every cycle each inner step passed without any pause with
  probability ``flow_probability``: the operator reaches the step in one move, with no miss to
  correct, and goes straight on into the next move, so that the step's switch is a reversal
  of the command pattern without a rest.
- **blended** (:func:`generate_blended_demo`): the project's moves with white motion noise,
  but in every cycle each inner step is blended into the next with probability
  ``blend_probability``: the move to the next step starts while the move to this one still
  has a fraction in ``overlap`` to run, their commands add, and the machine passes by the step
  without reaching or stopping at it. Such a step shows in some cycles only, and no switch
  happens exactly at its pose when it is blended.
- **tremor** (:func:`generate_tremor_demo`): the staggered style with misses and taps sampled
  at another rate (100 Hz in the benchmark) and with another noise family: low-pass (AR(1))
  command noise of a hand's tremor, ``tremor_std`` with correlation time ``tremor_time_s``,
  instead of white noise, and measured states with sensor noise ``sensor_std`` quantized to
  ``quantum`` (an encoder's resolution).

The benchmark also runs the second set at 20 cycles.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from sc_drake.identification.demo_styles import StaggeredDemoParams, _staggered_move
from sc_drake.identification.logio import DemoLog
from sc_drake.identification.synthetic import (
    FloatArray,
    SyntheticDemo,
    SyntheticDemoParams,
    _Integrator,
    _move_commands,
    _pause_commands,
    _simulate,
)
from sc_drake.machine.checks import (
    require_fraction,
    require_interval,
    require_nonnegative,
    require_positive,
)

#: The truck pose (carry, over the truck) and the dump pose of the default excavator cycle.
TRUCK_POSE, DUMP_POSE = 4, 5


@dataclass(frozen=True)
class MixedDemoParams:
    """Parameters of the held-out styles (module docstring).

    Attributes:
        staggered: the staggered style's moves, misses and taps; its ``base`` gives the
            waypoints, rate, cycles, jitter and pauses (its own command noise is not used).
        noise_std: white command noise on every sample, command units (>= 0).
        skip_probability: probability that an inner step is left out of a cycle (skipping
            style only), in [0, 1].
    """

    staggered: StaggeredDemoParams = field(default_factory=StaggeredDemoParams)
    noise_std: float = 0.12
    skip_probability: float = 0.2

    def __post_init__(self) -> None:
        require_nonnegative(self, "noise_std")
        require_fraction(self, "skip_probability")

    @property
    def base(self) -> SyntheticDemoParams:
        """The base parameters (waypoints, rate, cycles, jitter, pauses)."""
        return self.staggered.base


def _mixed(pp: MixedDemoParams, seed: int, plan=None) -> SyntheticDemo:
    p = pp.base
    rng = np.random.default_rng(seed)

    def move(sim: _Integrator, delta: FloatArray) -> None:
        clean, taps = _staggered_move(delta, pp.staggered, sim.v_max, rng)
        sim.run(clean, pp.noise_std)
        sim.run(taps, pp.noise_std)

    def pause(sim: _Integrator, seconds: float) -> None:
        sim.run(np.zeros((max(1, int(round(seconds * p.rate_hz))), p.m)), pp.noise_std)

    return _simulate(p, rng, move, pause, plan=None if plan is None else plan(rng))


def generate_mixed_demo(params: MixedDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the mixed style (module docstring).

    Args:
        params: style parameters (default: 3 cycles of the 7 excavator subgoals at 50 Hz,
            noise 0.12).
        seed: seed of the one random generator.

    Returns:
        The :class:`~sc_drake.identification.synthetic.SyntheticDemo` (commands in [-1, 1],
        states in rad, time from 0 s).
    """
    return _mixed(params if params is not None else MixedDemoParams(), seed)


def generate_skipping_demo(params: MixedDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the skipping style (module docstring): ``visit_labels`` holds the
    steps visited, so a left-out step has no visit in its cycle."""
    pp = params if params is not None else MixedDemoParams()

    def plan(rng: np.random.Generator):
        def visits(n_cycles: int, k: int) -> list[tuple[int, int]]:
            out = []
            for c in range(n_cycles):
                skipped = False
                for j in range(k):
                    skip = j > 0 and not skipped and rng.uniform() < pp.skip_probability
                    if not skip:
                        out.append((c, j))
                    skipped = skip
            return out + [(n_cycles, 0)]

        return visits

    return _mixed(pp, seed, plan)


def generate_revisit_demo(params: MixedDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the revisit style (module docstring): the truck pose twice a cycle.

    Raises:
        ValueError: if the waypoints are not the 7 of the excavator cycle.
    """
    pp = params if params is not None else MixedDemoParams()
    if len(pp.base.waypoints) != 7:
        raise ValueError(
            f"the revisit style needs the 7 excavator waypoints, got {len(pp.base.waypoints)}"
        )

    def plan(rng: np.random.Generator):
        def visits(n_cycles: int, k: int) -> list[tuple[int, int]]:
            cycle = [0, 1, 2, 3, TRUCK_POSE, DUMP_POSE, TRUCK_POSE, 6]
            return [(c, j) for c in range(n_cycles) for j in cycle] + [(n_cycles, 0)]

        return visits

    return _mixed(pp, seed, plan)


# --- the second set (module docstring) ------------------------------------------------------


@dataclass(frozen=True)
class FlowingDemoParams:
    """Parameters of the flowing style (module docstring).

    Attributes:
        mixed: the mixed style's moves, misses, taps and noise (its base pauses are not used).
        flow_probability: probability that an inner step is passed without a pause, in [0, 1].
        pause_s: (min, max) pause at the other steps, s.
    """

    mixed: MixedDemoParams = field(default_factory=MixedDemoParams)
    flow_probability: float = 0.3
    pause_s: tuple[float, float] = (0.1, 2.5)

    def __post_init__(self) -> None:
        require_fraction(self, "flow_probability")
        require_interval(self, "pause_s", 0.0)


def generate_flowing_demo(params: FlowingDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the flowing style (module docstring). Every step is in
    ``visit_labels``; a step passed without a pause has ``arrival_index == departure_index``."""
    pp = params if params is not None else FlowingDemoParams()
    mp = pp.mixed
    p = mp.base
    k = len(p.waypoints)
    rng = np.random.default_rng(seed)
    exact = dataclasses.replace(mp.staggered, missing_joints=(0, 0))
    state = {"visit": 0, "flow": False}

    def move(sim: _Integrator, delta: FloatArray) -> None:
        state["visit"] += 1
        inner = state["visit"] % k != 0
        state["flow"] = inner and rng.uniform() < pp.flow_probability
        style = exact if state["flow"] else mp.staggered
        clean, taps = _staggered_move(delta, style, sim.v_max, rng)
        sim.run(clean, mp.noise_std)
        sim.run(taps, mp.noise_std)

    def pause(sim: _Integrator, seconds: float) -> None:
        if state["flow"]:
            return
        final = state["visit"] == p.n_cycles * k
        hold = seconds if final else rng.uniform(*pp.pause_s)
        sim.run(np.zeros((max(1, int(round(hold * p.rate_hz))), p.m)), mp.noise_std)

    return _simulate(p, rng, move, pause)


@dataclass(frozen=True)
class BlendedDemoParams:
    """Parameters of the blended style (module docstring).

    Attributes:
        base: the project's moves, pauses, waypoints and pause noise.
        motion_noise_std: white command noise while moving, command units (>= 0).
        blend_probability: probability that an inner step is blended into the next, [0, 1].
        overlap: (min, max) fraction of the move to the blended step still to run when the
            move to the next step starts, in (0, 1).
    """

    base: SyntheticDemoParams = field(default_factory=SyntheticDemoParams)
    motion_noise_std: float = 0.08
    blend_probability: float = 0.25
    overlap: tuple[float, float] = (0.3, 0.6)

    def __post_init__(self) -> None:
        require_nonnegative(self, "motion_noise_std")
        require_fraction(self, "blend_probability")
        require_interval(self, "overlap", 0.0)
        if self.overlap[1] >= 1.0:
            raise ValueError(f"BlendedDemoParams.overlap must be < 1, got {self.overlap}")


def _blend(u1: FloatArray, u2: FloatArray, remaining: float) -> FloatArray:
    """The commands of two moves that overlap: ``u2`` starts when ``remaining`` of ``u1``
    is still to run; where both run their commands add."""
    start = int(round((1.0 - remaining) * u1.shape[0]))
    out = np.zeros((max(u1.shape[0], start + u2.shape[0]), u1.shape[1]))
    out[: u1.shape[0]] += u1
    out[start : start + u2.shape[0]] += u2
    return out


def generate_blended_demo(params: BlendedDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the blended style (module docstring).

    Returns:
        The :class:`~sc_drake.identification.synthetic.SyntheticDemo`; ``visit_labels``,
        ``arrival_index`` and ``departure_index`` hold the steps reached, so a blended step
        has no visit in its cycle; the truth is still every waypoint.
    """
    pp = params if params is not None else BlendedDemoParams()
    p = pp.base
    rng = np.random.default_rng(seed)
    nominal = np.asarray(p.waypoints, dtype=float)
    k, m = nominal.shape
    targets = nominal[None] + rng.normal(0.0, p.jitter_std, size=(p.n_cycles + 1, k, m))
    if p.limits is not None:
        targets = np.clip(targets, np.asarray(p.limits)[0], np.asarray(p.limits)[1])
    v_max = np.asarray(p.v_max, dtype=float)
    sim = _Integrator(targets[0, 0], v_max, 1.0 / p.rate_hz, rng)
    order = [(c, j) for c in range(p.n_cycles) for j in range(k)] + [(p.n_cycles, 0)]
    plan, arrival, departure = [], [], []
    i = 0
    while i < len(order):
        c, j = order[i]
        if i > 0:
            u = _move_commands(targets[c, j] - sim.q, p, v_max, rng)
            if j > 0 and i + 1 < len(order) and rng.uniform() < pp.blend_probability:
                i += 1
                c, j = order[i]
                u2 = _move_commands(targets[c, j] - targets[order[i - 1]], p, v_max, rng)
                u = _blend(u, u2, rng.uniform(*pp.overlap))
            sim.run(u, pp.motion_noise_std)
        plan.append((c, j))
        arrival.append(sim.count)
        final = i == len(order) - 1
        seconds = p.final_pause_s if final else rng.uniform(*p.pause_s)
        sim.run(_pause_commands(seconds, p, rng), p.command_noise_std)
        departure.append(sim.count)
        i += 1
    return sim.demo(p, targets, plan, arrival, departure)


@dataclass(frozen=True)
class TremorDemoParams:
    """Parameters of the tremor style (module docstring).

    Attributes:
        staggered: the staggered style's moves, misses and taps; its ``base`` gives the
            waypoints, rate, cycles, jitter and pauses (its white command noise is not used).
        tremor_std: standard deviation of the AR(1) command noise, command units (>= 0).
        tremor_time_s: its correlation time, s (> 0).
        sensor_std: white noise of the measured states, state units (>= 0).
        quantum: resolution of the measured states, state units (> 0).
    """

    staggered: StaggeredDemoParams = field(default_factory=StaggeredDemoParams)
    tremor_std: float = 0.1
    tremor_time_s: float = 0.15
    sensor_std: float = 0.003
    quantum: float = 0.002

    def __post_init__(self) -> None:
        require_nonnegative(self, "tremor_std", "sensor_std")
        require_positive(self, "tremor_time_s", "quantum")


def generate_tremor_demo(params: TremorDemoParams | None = None, seed: int = 0) -> SyntheticDemo:
    """A demonstration of the tremor style (module docstring): the log holds the measured
    (noisy, quantized) states; the truth is the nominal waypoints."""
    pp = params if params is not None else TremorDemoParams()
    p = pp.staggered.base
    rng = np.random.default_rng(seed)
    a = float(np.exp(-1.0 / (p.rate_hz * pp.tremor_time_s)))
    drive = pp.tremor_std * np.sqrt(1.0 - a * a)
    noise = {"last": np.zeros(p.m)}

    def tremor(clean: FloatArray) -> FloatArray:
        out = np.empty_like(clean)
        e = noise["last"]
        for t, w in enumerate(rng.normal(0.0, drive, clean.shape)):
            e = a * e + w
            out[t] = clean[t] + e
        noise["last"] = e
        return out

    def move(sim: _Integrator, delta: FloatArray) -> None:
        clean, taps = _staggered_move(delta, pp.staggered, sim.v_max, rng)
        sim.run(tremor(clean), 0.0)
        sim.run(tremor(taps), 0.0)

    def pause(sim: _Integrator, seconds: float) -> None:
        sim.run(tremor(np.zeros((max(1, int(round(seconds * p.rate_hz))), p.m))), 0.0)

    demo = _simulate(p, rng, move, pause)
    log = demo.log
    measured = log.states + rng.normal(0.0, pp.sensor_std, log.states.shape)
    measured = np.round(measured / pp.quantum) * pp.quantum
    log = DemoLog(log.t, log.commands, measured, log.command_names, log.state_names)
    return dataclasses.replace(demo, log=log)
