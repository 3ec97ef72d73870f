"""One rule for reading a vector input port: finite, or a ValueError naming the system and
the port.

Every system that computes on its vector inputs reads them through :func:`eval_finite` (or
:func:`eval_finite_values` when it computes on plain floats, :func:`eval_optional_finite` for
a port that may stay unconnected), so a NaN or an infinity on any wire stops the run with one
line in one format, ``<System> input port '<name>' must be finite, got [...]``, e.g.
``DscBlender input port 'confidence' must be finite, got [nan]``, instead of spreading. A
check beyond finiteness (a command's range, a subgoal index, an abstract value's type) names
the port the same way (:func:`input_error`). NaN passes only where it is a documented value:
the oracle's ``intended_goal`` before there is a goal, a pose a display cannot place (it draws
nothing), a recorder (it writes what it reads) and a pass-through whose receiver checks it.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import Context, InputPort, System


def input_error(system: System, port: InputPort, what: str) -> ValueError:
    """``<System> input port '<name>' <what>`` as a ValueError."""
    return ValueError(f"{type(system).__name__} input port '{port.get_name()}' {what}")


def eval_finite_values(
    system: System, port: InputPort, context: Context, checked: int | None = None
) -> list[float]:
    """:func:`eval_finite` as plain floats (for a few values numpy's per-call cost
    dominates)."""
    values = port.Eval(context).tolist()
    if not all(map(math.isfinite, values if checked is None else values[:checked])):
        raise input_error(system, port, f"must be finite, got {values}")
    return values


def eval_finite(
    system: System, port: InputPort, context: Context, checked: int | None = None
) -> np.ndarray:
    """The value (n,) of a vector input port, validated finite (only its first ``checked``
    entries when given: e.g. a status vector whose last entries may be infinite by design)."""
    x = port.Eval(context)
    values = x.tolist()
    if not all(map(math.isfinite, values if checked is None else values[:checked])):
        raise input_error(system, port, f"must be finite, got {values}")
    return x


def eval_optional_finite(system: System, port: InputPort, context: Context) -> np.ndarray | None:
    """As :func:`eval_finite`, or None when the port is not connected."""
    return eval_finite(system, port, context) if port.HasValue(context) else None
