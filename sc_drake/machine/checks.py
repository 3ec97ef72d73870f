"""Argument checks shared by the package's layers (pure python and numpy, no Drake import).

Each check raises a ``ValueError`` that names the value and says what it must be, so that the
command line can report it in one line. The ``require_*`` checks read attributes of a
configuration object (a frozen dataclass, in its ``__post_init__``) and name them
``Owner.attribute``.

**Counts** (cycles, operators, windows, iterations, seeds) follow one rule,
:func:`check_count` (:func:`require_count` for attributes): an integer — a Python or numpy int,
not a bool, and not a float even with an integer value (3.0 and 1.5 alike are rejected) — at
least a given minimum.
"""

from __future__ import annotations

import math

import numpy as np

from sc_drake.machine.conventions import NUM_JOINTS


def check_vector(name: str, value, size: int = NUM_JOINTS, *, positive: bool = False) -> np.ndarray:
    """``value`` as a finite float array of shape (size,) (every entry > 0 if ``positive``),
    or a ValueError naming ``name``."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {arr.shape}")
    # plain floats: for a handful of values numpy's per-call cost dominates
    values = arr.tolist()
    if not all(map(math.isfinite, values)):
        raise ValueError(f"{name} must be finite (no NaN/inf), got {values}")
    if positive and not all(v > 0 for v in values):
        raise ValueError(f"{name} must be > 0 on every entry, got {values}")
    return arr


def check_limits(name: str, lower, upper, size: int = NUM_JOINTS) -> tuple[np.ndarray, np.ndarray]:
    """Joint limits ``(lower, upper)`` as finite float arrays of shape (size,) with
    ``lower < upper`` on every joint, or a ValueError naming ``name``."""
    lo = check_vector(f"{name} lower", lower, size)
    hi = check_vector(f"{name} upper", upper, size)
    if not np.all(lo < hi):
        raise ValueError(
            f"{name}: upper must exceed lower on every joint, got {lo.tolist()}, {hi.tolist()}"
        )
    return lo, hi


def _label(owner: object, name: str) -> str:
    return f"{type(owner).__name__}.{name}"


def _is_finite_number(value) -> bool:
    try:
        return math.isfinite(value)
    except TypeError:
        return False


def require_positive(owner: object, *names: str, optional: bool = False) -> None:
    """Each attribute ``names`` of ``owner`` is a finite number > 0 (or None if ``optional``)."""
    for name in names:
        value = getattr(owner, name)
        if optional and value is None:
            continue
        if not (_is_finite_number(value) and value > 0):
            extra = " or None" if optional else ""
            raise ValueError(f"{_label(owner, name)} must be finite and > 0{extra}, got {value}")


def require_nonnegative(owner: object, *names: str) -> None:
    """Each attribute ``names`` of ``owner`` is a finite number >= 0."""
    for name in names:
        value = getattr(owner, name)
        if not (_is_finite_number(value) and value >= 0):
            raise ValueError(f"{_label(owner, name)} must be finite and >= 0, got {value}")


def require_fraction(owner: object, *names: str) -> None:
    """Each attribute ``names`` of ``owner`` is a number in [0, 1]."""
    for name in names:
        value = getattr(owner, name)
        if not (_is_finite_number(value) and 0.0 <= value <= 1.0):
            raise ValueError(f"{_label(owner, name)} must be in [0, 1], got {value}")


def require_choice(owner: object, name: str, choices: tuple[str, ...]) -> None:
    """The attribute ``name`` of ``owner`` is one of ``choices``."""
    value = getattr(owner, name)
    if value not in choices:
        raise ValueError(
            f"{_label(owner, name)} must be one of {', '.join(choices)}, got {value!r}"
        )


def is_integer(value) -> bool:
    """Whether ``value`` is an integer: a Python or numpy int, not a bool. A float is not one,
    whatever its value (3.0 is rejected like 1.5)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def check_count(name: str, value, minimum: int = 1, *, optional: bool = False):
    """``value`` if it is a count: an integer (:func:`is_integer`) >= ``minimum`` (or None if
    ``optional``); otherwise a ValueError naming ``name``, e.g. ``cycles must be an integer >=
    1, got 3.0``."""
    if optional and value is None:
        return value
    if not (is_integer(value) and value >= minimum):
        extra = " or None" if optional else ""
        raise ValueError(f"{name} must be an integer >= {minimum}{extra}, got {value!r}")
    return value


def require_count(owner: object, *names: str, minimum: int = 1, optional: bool = False) -> None:
    """Each attribute ``names`` of ``owner`` is a count (:func:`check_count`)."""
    for name in names:
        check_count(_label(owner, name), getattr(owner, name), minimum, optional=optional)


def require_interval(
    owner: object, name: str, minimum: float | None = None, *, strict: bool = True
) -> None:
    """Attribute ``name`` of the frozen dataclass ``owner`` is a finite ``(low, high)`` with
    ``low <= high`` (and ``low > minimum``, or ``>=`` if not ``strict``, when ``minimum`` is
    given); it is stored back as two floats.

    Raises:
        ValueError: naming the attribute.
    """
    value = getattr(owner, name)
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        lo = hi = math.nan
    ok = math.isfinite(lo) and math.isfinite(hi) and lo <= hi
    if ok and minimum is not None:
        ok = lo > minimum if strict else lo >= minimum
    if not ok:
        bound = "" if minimum is None else f"{minimum} {'<' if strict else '<='} "
        raise ValueError(
            f"{_label(owner, name)} must be a finite (low, high) with {bound}low <= high, "
            f"got {value}"
        )
    object.__setattr__(owner, name, (lo, hi))
