"""The calibration's parameter space, targets and loss (pure: no Dask, no Optuna, no Drake).

**Targets** (the paper's §VI-B, mean and 95 % CI half-width): manual cycle time 45.53 ± 10.61
s and sand 3.78 ± 0.55 lb per 3 cycles; BSC cycle time 31.10 ± 3.06 s (cycles 1–3) and sand
4.25 ± 0.36, 2.28 ± 0.42 and 2.53 ± 0.48 lb for cycles 1–3, 4–6 and 7–9.

**Loss**: the mean over the targets of ``((simulated mean − paper mean) / paper half-width)²``:
each target is measured in units of the paper's own 95 % half-width, so a loss below 1 means
the simulated means lie, on average, within the paper's intervals. A target the trial could
not score (every operator lost the group) counts 25 (5 half-widths). The BSC/SA arm never
enters the loss: :func:`loss_inputs` lists every quantity the loss reads, and a test checks it.

**Free parameters** (:data:`PARAMETERS`): the centres of the population's uniform ranges of
crossover frequency (speed and skill), reaction time, cut depth (penetration), patience and
reliance, the share of novices who move two levers at once, and the five tempo values. Each
range keeps the hand population's half-width around the fitted centre. Bounds (each with its
source):

- crossover frequency 1.0–3.0 rad/s: below the novice 1.5–2 rad/s of the crossover-model
  literature, up to the expert's 3 rad/s;
- reaction time 0.30–0.60 s: around the novice choice reaction time 0.35–0.5 s;
- penetration 0.010–0.045 m: from a scrape to a cut of 0.045 m × 0.08 m × 0.15 m ≈ 0.54 L, the
  1/12-scale bucket's capacity (0.46–0.58 L);
- patience 1.0–4.0 s: 2–10 novice reaction times;
- reliance 0.15–0.85: every centre whose ±0.15 population spread stays inside [0, 1];
- two-lever share 0.0–0.6: "one lever, sometimes two";
- the novices' tempo (:data:`~sc_drake.operators.params.TEMPO_BOUNDS`, sources in
  :mod:`sc_drake.operators.params`): intermittent revision interval 0.26–0.31 s, pause at a
  lever reversal 0.25–0.55 s, pause share 0.05–0.40, one-function share 0.2–1.0, lever limit
  0.6–1.0. Their hand-set ranges are single values (off), so each is fitted as one value for
  every novice: no source gives their spread between people.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.operators.params import NOVICE_POPULATION, TEMPO_BOUNDS, NovicePopulation
from sc_drake.study.stats import CALIBRATED_TARGETS, PAPER, group_values, mean_ci95

#: The calibrated quantities: (stage, cycles, metric) keys of the paper's table.
TARGETS: tuple[tuple[str, str, str], ...] = CALIBRATED_TARGETS
#: Loss of a target that no operator could score (5 half-widths, squared).
MISSING_PENALTY = 25.0
#: The arms a calibration trial runs per novice, in the order their tasks are queued (the
#: longer BSC arm first). The BSC/SA arm is never run here.
CALIBRATION_ARMS: tuple[str, ...] = ("bsc", "manual")


@dataclass(frozen=True)
class Parameter:
    """A free parameter: the centre of a population range (or a probability).

    Attributes:
        name: the :class:`NovicePopulation` field.
        low, high: bounds of the centre.
        unit: unit of the value.
    """

    name: str
    low: float
    high: float
    unit: str


PARAMETERS: tuple[Parameter, ...] = (
    Parameter("crossover_frequency", 1.0, 3.0, "rad/s"),
    Parameter("reaction_time", 0.30, 0.60, "s"),
    Parameter("penetration", 0.010, 0.045, "m"),
    Parameter("patience", 1.0, 4.0, "s"),
    Parameter("reliance", 0.15, 0.85, "-"),
    Parameter("two_lever_probability", 0.0, 0.6, "-"),
    *(
        Parameter(name, low, high, "s" if name.endswith(("period", "pause")) else "-")
        for name, (low, high) in TEMPO_BOUNDS.items()
    ),
)


def population_from(
    values: Mapping[str, float], base: NovicePopulation = NOVICE_POPULATION
) -> NovicePopulation:
    """The population with each range re-centred on ``values`` (same half-widths).

    Args:
        values: parameter name -> centre, in the parameter's unit (:data:`PARAMETERS`).
        base: the population whose ranges are moved.

    Raises:
        ValueError: for a name that is not a free parameter, or a value outside its bounds.
    """
    known = {p.name: p for p in PARAMETERS}
    changes = {}
    for name, v in values.items():
        if name not in known:
            raise ValueError(f"unknown calibration parameter {name!r}")
        p = known[name]
        if not (math.isfinite(v) and p.low <= v <= p.high):
            raise ValueError(f"{name} = {v} is outside its bounds [{p.low}, {p.high}]")
        current = getattr(base, name)
        if isinstance(current, tuple):
            half = 0.5 * (current[1] - current[0])
            changes[name] = (float(v) - half, float(v) + half)
        else:
            changes[name] = float(v)
    return dataclasses.replace(base, **changes)


def group_stats(
    per_op: Sequence[Mapping], stage: str, group: str, metric: str
) -> tuple[float, float, float, int]:
    """(mean, low, high, n) of one target over operators, from ``{stage: (times, dirt)}``.

    Args:
        per_op: per operator ``{stage: (cycle_times_s, dirt_kg)}``, one value per cycle.
        stage, group, metric: a target key, e.g. ``("bsc", "4-6", "dirt_lb")``.

    Returns:
        The mean and 95 % CI over the operators who ran the group's last cycle (s for
        ``cycle_time_s``, lb per group for ``dirt_lb``) and their number; NaNs and 0 when
        none did.
    """
    vals = []
    for op in per_op:
        g = group_values(*op[stage], group)
        if g is None:
            continue
        vals.append(g[0] if metric == "cycle_time_s" else g[1] * LB_PER_KG)
    if not vals:
        return math.nan, math.nan, math.nan, 0
    m, lo, hi = mean_ci95(np.array(vals))
    return m, lo, hi, len(vals)


def loss_inputs() -> tuple[tuple[str, str, str], ...]:
    """Every (stage, cycles, metric) the loss reads; no BSC/SA quantity is among them."""
    return TARGETS


def loss(per_op: Sequence[Mapping]) -> tuple[float, dict]:
    """The calibration loss and the simulated value of each target (see the module docstring).

    Args:
        per_op: per operator ``{"manual": (cycle_times, dirt_kg), "bsc": (...)}``; other
            stages, if present, are not read.

    Returns:
        The loss in squared half-widths, and per target ``"stage/cycles/metric"`` its
        simulated mean, CI, n, paper mean and half-width, and z.
    """
    terms, fitted = [], {}
    for key in loss_inputs():
        m, lo, hi, n = group_stats(per_op, *key)
        pm, ph = PAPER[key]
        term = MISSING_PENALTY if n == 0 else ((m - pm) / ph) ** 2
        terms.append(term)
        fitted["/".join(key)] = {
            "mean": m,
            "ci95_low": lo,
            "ci95_high": hi,
            "n": n,
            "paper": pm,
            "paper_half_width": ph,
            "z": (m - pm) / ph if n else math.nan,
        }
    return float(np.mean(terms)), fitted


def per_operator(arm_results: Mapping[str, tuple]) -> dict:
    """One novice's arms as the loss reads them (see :func:`loss`).

    Args:
        arm_results: arm -> ``(cycle_times_s, dirt_kg, sim_time_s)`` of the arm's trial.

    Returns:
        arm -> ``(cycle_times_s, dirt_kg)``, and ``"sim_time"``: the arms' simulated s.
    """
    out = {arm: (times, dirt) for arm, (times, dirt, _) in arm_results.items()}
    out["sim_time"] = sum(r[2] for r in arm_results.values())
    return out
