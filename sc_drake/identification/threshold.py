"""The threshold (primitive-based) baseline of §II-A and Fig. 11 (pure numpy).

Each command channel is thresholded into a motion primitive in {-1, 0, +1} around its neutral
value: with ``z`` the eq.-9-normalized command and ``z0`` the normalized neutral,
``p = +1 if z - z0 > threshold``, ``-1 if z - z0 < -threshold``, else ``0``. A change of the
primitive tuple ``(p_1, ..., p_m)`` between two consecutive samples records the state at the
later sample as a potential subgoal (the "noticeable pattern change" of §II-A); the recorded
states form the baseline's subgoal distribution, which is then clustered like MCV's.

**Neutral.** Commands may be in raw device units whose neutral is not zero (e.g. a PWM duty
cycle centred on 1.5 ms). The neutral is given by the user, or estimated per channel as the
*mode* of the samples (the centre of the most populated of ``neutral_bins`` equal bins over the
channel's range): a spring-returned joystick rests at its neutral more than at any other value,
while the median or the range midpoint would be biased by a channel that is pushed mostly one
way. The estimate needs the demonstration to rest at neutral often (it does: pauses between
subgoals); give the neutral explicitly otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sc_drake.identification.normalize import channel_range, check_range, normalize
from sc_drake.machine.checks import require_count

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ThresholdParams:
    """Parameters of the primitive-based baseline.

    Attributes:
        threshold: dead band half-width around the neutral, in eq.-9 units (the channel's
            demonstrated range spans 2), > 0. Default 0.1 (5 % of the range).
        neutral: per-channel neutral in the commands' raw units, shape (m,), or None to
            estimate it (module docstring).
        neutral_bins: number of histogram bins for the neutral estimate, >= 3.
    """

    threshold: float = 0.1
    neutral: tuple[float, ...] | None = None
    neutral_bins: int = 101

    def __post_init__(self) -> None:
        if not (np.isfinite(self.threshold) and 0.0 < self.threshold < 2.0):
            raise ValueError(f"threshold must be in (0, 2) eq.-9 units, got {self.threshold}")
        if self.neutral is not None:
            neutral = tuple(float(v) for v in self.neutral)
            if not neutral or not all(np.isfinite(neutral)):
                raise ValueError(f"neutral must be finite values, one per channel, got {neutral}")
            object.__setattr__(self, "neutral", neutral)
        require_count(self, "neutral_bins", minimum=3)


def estimate_neutral(commands: np.ndarray, bins: int = 101) -> FloatArray:
    """Per-channel neutral estimate: the centre of the modal histogram bin (module docstring).

    Args:
        commands: raw commands, shape (N, m), device units.
        bins: number of equal bins over each channel's range.

    Returns:
        Neutral values, shape (m,), device units.
    """
    o = np.asarray(commands, dtype=float)
    rng = channel_range(o, "commands")
    out = np.empty(o.shape[1])
    for j in range(o.shape[1]):
        counts, edges = np.histogram(o[:, j], bins=bins, range=(rng[0, j], rng[1, j]))
        k = int(np.argmax(counts))
        out[j] = 0.5 * (edges[k] + edges[k + 1])
    return out


def primitives(
    commands: np.ndarray,
    neutral: np.ndarray,
    threshold: float,
    command_range: np.ndarray | None = None,
) -> NDArray[np.int8]:
    """Motion primitives {-1, 0, +1} per sample and channel.

    Args:
        commands: raw commands, shape (N, m), device units.
        neutral: neutral per channel, shape (m,), device units.
        threshold: dead band half-width in eq.-9 units.
        command_range: (2, m) range for eq. 9; default the commands' own min/max.

    Returns:
        Array (N, m) of int8 primitives.
    """
    o = np.asarray(commands, dtype=float)
    rng = channel_range(o, "commands") if command_range is None else command_range
    rng = check_range(rng, o.shape[1], "command")
    nu = np.asarray(neutral, dtype=float).reshape(-1)
    if nu.shape != (o.shape[1],):
        raise ValueError(f"neutral must have {o.shape[1]} entries, got {nu.size}")
    dz = normalize(o, rng) - normalize(nu[None, :], rng)
    out = np.zeros(o.shape, dtype=np.int8)
    out[dz > threshold] = 1
    out[dz < -threshold] = -1
    return out


def primitive_changes(prims: np.ndarray) -> NDArray[np.bool_]:
    """Mask (N,) of samples where the primitive tuple differs from the previous sample's.

    Sample 0 is never a change (it has no predecessor).
    """
    p = np.asarray(prims)
    mask = np.zeros(p.shape[0], dtype=bool)
    mask[1:] = np.any(p[1:] != p[:-1], axis=1)
    return mask


def threshold_distribution(
    commands: np.ndarray, params: ThresholdParams, command_range: np.ndarray | None = None
) -> tuple[NDArray[np.bool_], FloatArray]:
    """The baseline's subgoal distribution: mask of the samples where the primitive changes.

    Args:
        commands: raw commands (N, m).
        params: threshold, neutral (or None to estimate it).
        command_range: (2, m) eq. 9 range; default the commands' min/max.

    Returns:
        (mask (N,), neutral (m,)) — ``states[mask]`` are the potential subgoals.
    """
    o = np.asarray(commands, dtype=float)
    if params.neutral is None:
        neutral = estimate_neutral(o, params.neutral_bins)
    else:
        neutral = np.asarray(params.neutral, dtype=float)
        if neutral.shape != (o.shape[1],):
            raise ValueError(
                f"ThresholdParams.neutral has {neutral.size} entries, commands have {o.shape[1]}"
            )
    prims = primitives(o, neutral, params.threshold, command_range)
    return primitive_changes(prims), neutral
