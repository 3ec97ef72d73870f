"""Change-point baseline: PELT on the commands, states at the change points (``ruptures``).

A peer of the MCV (eqs. 1–8) and threshold methods from an established change-point library.
The eq.-9-normalized commands ``z`` (N, m) are segmented by PELT (Killick, Fearnhead & Eckley
2012, :class:`ruptures.Pelt`) under the ``"l2"`` cost (a piecewise-constant mean in every
channel, the cost of a segment its sum of squared deviations from its mean). The states at the
change points (the first sample of each new segment) form the baseline's subgoal
distribution, which is then clustered like MCV's.

**Penalty.** PELT adds ``pen`` per change point. The default is a BIC-type penalty scaled by
the commands' noise: ``pen = penalty_scale * m * sigma^2 * ln N`` with ``sigma^2`` the mean
over channels of each channel's noise variance, estimated robustly from its first differences
(``sigma_j = 1.4826 MAD(diff z_j) / sqrt(2)``) and floored at ``noise_floor`` (eq. 9 units) so
that quantized or noise-free commands, whose differences are mostly exactly 0, do not give a
zero penalty (every sample a change). ``penalty_scale`` was chosen on the project's synthetic
generator with seeds kept apart from the evaluation (``benchmarks/window_alignment.py``,
``docs/parameters_identification.md``). A given ``penalty`` overrides the rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sc_drake.machine.checks import require_count, require_positive

FloatArray = NDArray[np.float64]

#: Default penalty scale of the BIC-type rule (module docstring).
DEFAULT_PENALTY_SCALE = 0.5


@dataclass(frozen=True)
class ChangePointParams:
    """Parameters of the PELT change-point baseline.

    Attributes:
        penalty: PELT penalty per change point, in eq.-9 command units squared (> 0); None for
            the noise-scaled rule (module docstring).
        penalty_scale: multiplier of the noise-scaled rule (> 0).
        noise_floor: lower bound of the per-channel noise standard deviation, eq. 9 units
            (> 0).
        min_size: minimum segment length, samples (>= 1).
        jump: change points are searched every ``jump`` samples (>= 1; 1 is exact, and
            PELT's time grows about as 1 / jump^2: 3.3 s at 1, 0.8 s at 2 for 3341 samples).
    """

    penalty: float | None = None
    penalty_scale: float = DEFAULT_PENALTY_SCALE
    noise_floor: float = 0.01
    min_size: int = 2
    jump: int = 2

    def __post_init__(self) -> None:
        require_positive(self, "penalty", optional=True)
        require_positive(self, "penalty_scale", "noise_floor")
        require_count(self, "min_size", "jump")


def noise_std(z: np.ndarray, floor: float) -> FloatArray:
    """Robust per-channel noise standard deviation from first differences, (m,), floored."""
    d = np.diff(np.asarray(z, dtype=float), axis=0)
    mad = np.median(np.abs(d - np.median(d, axis=0)), axis=0)
    return np.maximum(1.4826 * mad / np.sqrt(2.0), floor)


def default_penalty(z: np.ndarray, params: ChangePointParams) -> float:
    """``penalty_scale * m * sigma^2 * ln N`` (module docstring), for normalized z (N, m)."""
    num, m = z.shape
    sigma2 = float(np.mean(noise_std(z, params.noise_floor) ** 2))
    return params.penalty_scale * m * sigma2 * float(np.log(num))


def change_points(z: np.ndarray, params: ChangePointParams) -> tuple[NDArray[np.int64], float]:
    """PELT change points of normalized commands.

    Args:
        z: eq.-9-normalized commands, shape (N, m), N >= 2 min_size.
        params: PELT parameters.

    Returns:
        (indices, penalty): the sample indices at which a new segment starts, increasing, in
        1..N-1, and the penalty used.
    """
    import ruptures as rpt

    arr = np.asarray(z, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] < 2 * params.min_size or not np.all(np.isfinite(arr)):
        raise ValueError(
            f"commands must be finite, shape (N >= {2 * params.min_size}, m), got {arr.shape}"
        )
    pen = params.penalty if params.penalty is not None else default_penalty(arr, params)
    algo = rpt.Pelt(model="l2", min_size=params.min_size, jump=params.jump).fit(arr)
    ends = algo.predict(pen=pen)
    return np.asarray(ends[:-1], dtype=np.int64), float(pen)


def changepoint_distribution(
    z: np.ndarray, params: ChangePointParams
) -> tuple[NDArray[np.bool_], float]:
    """The baseline's subgoal distribution: mask (N,) of the change-point samples, and the
    penalty used; ``states[mask]`` are the potential subgoals."""
    idx, pen = change_points(z, params)
    mask = np.zeros(np.shape(z)[0], dtype=bool)
    mask[idx] = True
    return mask, pen
