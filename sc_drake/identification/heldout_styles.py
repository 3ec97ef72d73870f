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

Everything is drawn from one ``numpy.random.Generator`` seeded by ``seed``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sc_drake.identification.demo_styles import StaggeredDemoParams, _staggered_move
from sc_drake.identification.synthetic import (
    FloatArray,
    SyntheticDemo,
    SyntheticDemoParams,
    _Integrator,
    _simulate,
)
from sc_drake.machine.checks import require_fraction, require_nonnegative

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
