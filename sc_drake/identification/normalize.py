"""Per-channel range normalization, eq. 9 of the paper (pure numpy).

eq. 9 maps a channel ``y`` to ``f(y) = 2 (y - y_min) / (y_max - y_min) - 1``, so that the
channel's minimum and maximum over the demonstration become -1 and +1. The range is taken
from the demonstration itself (:func:`channel_range`) or given by the user (for example the
device's full scale, or a joint's limits), as an array of shape (2, m): row 0 the minima,
row 1 the maxima.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def _as_2d(y: np.ndarray, name: str) -> FloatArray:
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must have shape (N, m) with N, m >= 1, got {np.shape(y)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def channel_range(
    y: np.ndarray, name: str = "data", channel_names: Sequence[str] | None = None
) -> FloatArray:
    """Minimum and maximum of each channel over the samples, the y_min / y_max of eq. 9.

    Args:
        y: samples, shape (N, m) (or (N,) for one channel), any units.
        name: what ``y`` is, used in error messages.
        channel_names: names of the m channels, used in error messages.

    Returns:
        Array of shape (2, m): row 0 the per-channel minima, row 1 the maxima (units of ``y``).

    Raises:
        ValueError: on NaN/inf, an empty array, or a constant channel (eq. 9 divides by the
            range, so a channel with y_max == y_min cannot be normalized).
    """
    arr = _as_2d(y, name)
    rng = np.stack([arr.min(axis=0), arr.max(axis=0)])
    check_range(rng, arr.shape[1], name, channel_names)
    return rng


def check_range(
    rng: np.ndarray, m: int, name: str = "range", channel_names: Sequence[str] | None = None
) -> FloatArray:
    """Validate a (2, m) range array (row 0 minima < row 1 maxima) and return it as float."""
    r = np.asarray(rng, dtype=float)
    if r.shape != (2, m):
        raise ValueError(f"{name} range must have shape (2, {m}), got {r.shape}")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"{name} range contains NaN or infinite values")
    bad = np.flatnonzero(~(r[1] > r[0]))
    if bad.size:
        j = int(bad[0])
        label = channel_names[j] if channel_names is not None else f"channel {j}"
        raise ValueError(
            f"{name} '{label}' has a degenerate range [{r[0, j]}, {r[1, j]}] "
            "(constant channel; eq. 9 needs max > min)"
        )
    return r


def normalize(y: np.ndarray, rng: np.ndarray) -> FloatArray:
    """Apply eq. 9, ``f(y) = 2 (y - y_min) / (y_max - y_min) - 1``, channel by channel.

    Args:
        y: samples, shape (N, m) or (m,), units of the channel.
        rng: (2, m) range, row 0 y_min, row 1 y_max (from :func:`channel_range` or given).

    Returns:
        Normalized samples, same shape as ``y``, dimensionless; values inside the range map
        into [-1, 1] (values outside a *given* range map outside it).
    """
    arr = np.asarray(y, dtype=float)
    r = check_range(rng, arr.shape[-1])
    return 2.0 * (arr - r[0]) / (r[1] - r[0]) - 1.0


def denormalize(z: np.ndarray, rng: np.ndarray) -> FloatArray:
    """Inverse of eq. 9: ``y = y_min + (z + 1) (y_max - y_min) / 2``, same shapes as
    :func:`normalize`."""
    arr = np.asarray(z, dtype=float)
    r = check_range(rng, arr.shape[-1])
    return r[0] + 0.5 * (arr + 1.0) * (r[1] - r[0])


def half_span(rng: np.ndarray) -> FloatArray:
    """``(y_max - y_min) / 2`` per channel, shape (m,): the state units per eq. 9 unit."""
    r = np.asarray(rng, dtype=float)
    return 0.5 * (r[1] - r[0])
