"""Input checks of the control modules (clear ValueErrors naming the input).

The shape-and-finiteness check of a joint vector is
:func:`sc_drake.machine.checks.check_vector`, shared by all pure layers.
"""

from __future__ import annotations

import math

import numpy as np

from sc_drake.machine.checks import check_vector

#: How far outside [-1, 1] a normalised command may lie and be clipped (beyond: an error).
COMMAND_TOLERANCE = 1e-6


def check_command(name: str, value, tolerance: float = COMMAND_TOLERANCE) -> np.ndarray:
    """Validate a normalised command (4,) in [-1, 1] (values within ``tolerance`` are clipped)."""
    arr = check_vector(name, value)
    peak = max(map(abs, arr.tolist()))
    if peak > 1.0 + tolerance:
        raise ValueError(f"{name} must lie in [-1, 1] (normalised axes), got {arr.tolist()}")
    return arr if peak <= 1.0 else np.clip(arr, -1.0, 1.0)


def check_dt(dt: float) -> float:
    """Validate a time step, s."""
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite time step > 0 s, got {dt}")
    return dt


def check_index(name: str, value, size: int) -> int:
    """An index in [-1, size) (-1 = none), from an int or a float port value."""
    v = float(value)
    if not math.isfinite(v) or v != round(v) or not -1 <= v < size:
        raise ValueError(f"{name} must be an integer in [-1, {size}), got {value}")
    return int(v)
