"""Argument checks shared by the package's layers (pure python and numpy, no Drake import).

**One vocabulary, one message.** A constraint on a scalar is a small frozen value:
:class:`Interval` (a range of real numbers or of integers, each bound open, closed or absent),
:class:`Options` (one of a fixed set) or :class:`OrNone` (another constraint, or None); the
names :data:`FINITE`, :data:`POSITIVE`, :data:`NONNEGATIVE` and :data:`FRACTION` are the common
intervals. :func:`check` validates one value and :func:`validate` the attributes of a
configuration object (a frozen dataclass, in its ``__post_init__``) from a ``{name:
constraint}`` table, e.g.::

    validate(self, {"period": POSITIVE, "dead_band": Interval(0, 1, closed="left")})

Every failure is a ``ValueError`` in one format, one line, that the command line reports as
is: ``<name> must be <constraint>, got <value>``, the name of an attribute being
``Owner.attribute``, e.g. ``HydraulicParams.pump_share must be in (0, 1], got 1.5``. The
``require_*`` helpers are these checks for a few attributes sharing one constraint. A bool is
in no interval. The array checks (:func:`check_vector`, :func:`check_limits`,
:func:`require_interval`) say what shape they need in their own words; per-tick paths keep
inline comparisons where a call would cost a measurable share of the tick.

**Counts** (cycles, operators, windows, iterations, seeds) follow one rule,
:func:`check_count` (:func:`require_count` for attributes), an integer :class:`Interval`: an
integer — a Python or numpy int, not a bool, and not a float even with an integer value (3.0
and 1.5 alike are rejected) — at least a given minimum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sc_drake.machine.conventions import NUM_JOINTS

Closed = Literal["both", "left", "right", "neither"]


def is_integer(value) -> bool:
    """Whether ``value`` is an integer: a Python or numpy int, not a bool. A float is not one,
    whatever its value (3.0 is rejected like 1.5)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _is_finite_number(value) -> bool:
    try:
        return math.isfinite(value)
    except TypeError:
        return False


@dataclass(frozen=True)
class Interval:
    """A range of finite real numbers (or of integers, if ``integer``) between ``low`` and
    ``high`` (None: unbounded on that side), ``closed`` on both sides, one side or neither.
    A bool is in no interval.

    Its text is what a value must be: ``finite and > 0``, ``in [0, 1)``, ``an integer >= 1``,
    ``finite`` (no bound).
    """

    low: float | None = None
    high: float | None = None
    closed: Closed = "both"
    integer: bool = False

    def __post_init__(self) -> None:
        if self.closed not in ("both", "left", "right", "neither"):
            raise ValueError(
                f"Interval.closed must be one of both, left, right, neither, got {self.closed!r}"
            )
        if self.low is not None and self.high is not None and not self.low <= self.high:
            raise ValueError(f"Interval: low must not exceed high, got {self.low}, {self.high}")

    def __contains__(self, value: object) -> bool:
        if isinstance(value, bool) or not (
            is_integer(value) if self.integer else _is_finite_number(value)
        ):
            return False  # a bool is a flag, not a number
        left = self.closed in ("both", "left")
        right = self.closed in ("both", "right")
        if self.low is not None and not (value >= self.low if left else value > self.low):
            return False
        return self.high is None or (value <= self.high if right else value < self.high)

    def __str__(self) -> str:
        kind = "an integer" if self.integer else "finite"
        left = self.closed in ("both", "left")
        right = self.closed in ("both", "right")
        if self.low is not None and self.high is not None:
            bounds = f"[{self.low}, " if left else f"({self.low}, "
            bounds += f"{self.high}]" if right else f"{self.high})"
            return f"{kind} in {bounds}" if self.integer else f"in {bounds}"
        joiner = " " if self.integer else " and "
        if self.low is not None:
            return f"{kind}{joiner}{'>=' if left else '>'} {self.low}"
        if self.high is not None:
            return f"{kind}{joiner}{'<=' if right else '<'} {self.high}"
        return kind


@dataclass(frozen=True)
class Options:
    """One of ``values`` (compared with ``in``); its text is ``one of a, b, c``."""

    values: tuple

    def __contains__(self, value: object) -> bool:
        return value in self.values

    def __str__(self) -> str:
        return "one of " + ", ".join(map(str, self.values))


@dataclass(frozen=True)
class OrNone:
    """None, or a value meeting ``constraint``; its text is ``<constraint> or None``."""

    constraint: Interval | Options

    def __contains__(self, value: object) -> bool:
        return value is None or value in self.constraint

    def __str__(self) -> str:
        return f"{self.constraint} or None"


Constraint = Interval | Options | OrNone

#: Any finite real number (no NaN or infinity).
FINITE = Interval()
#: A finite real number > 0 (a period, a duration, a rate, a scale).
POSITIVE = Interval(0, None, closed="neither")
#: A finite real number >= 0.
NONNEGATIVE = Interval(0, None, closed="left")
#: A real number in [0, 1].
FRACTION = Interval(0, 1, closed="both")


def _shown(value: object) -> str:
    return repr(value) if isinstance(value, str) else str(value)


def constraint_error(name: str, constraint: Constraint, value: object) -> ValueError:
    """The one message of a failed check: ``<name> must be <constraint>, got <value>``."""
    return ValueError(f"{name} must be {constraint}, got {_shown(value)}")


def check(name: str, value: Any, constraint: Constraint) -> Any:
    """``value`` if it meets ``constraint``; otherwise a ValueError naming ``name``
    (:func:`constraint_error`)."""
    if value not in constraint:
        raise constraint_error(name, constraint, value)
    return value


def validate(owner: object, constraints: Mapping[str, Constraint]) -> None:
    """Each attribute of ``owner`` named in ``constraints`` meets its constraint; the first
    that does not raises a ValueError naming it ``Owner.attribute``."""
    for name, constraint in constraints.items():
        check(_label(owner, name), getattr(owner, name), constraint)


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


def _or_none(constraint: Interval | Options, optional: bool) -> Constraint:
    return OrNone(constraint) if optional else constraint


def require_positive(owner: object, *names: str, optional: bool = False) -> None:
    """Each attribute ``names`` of ``owner`` is a finite number > 0 (or None if ``optional``)."""
    validate(owner, dict.fromkeys(names, _or_none(POSITIVE, optional)))


def require_nonnegative(owner: object, *names: str) -> None:
    """Each attribute ``names`` of ``owner`` is a finite number >= 0."""
    validate(owner, dict.fromkeys(names, NONNEGATIVE))


def require_fraction(owner: object, *names: str) -> None:
    """Each attribute ``names`` of ``owner`` is a number in [0, 1]."""
    validate(owner, dict.fromkeys(names, FRACTION))


def require_choice(owner: object, name: str, choices: tuple[str, ...]) -> None:
    """The attribute ``name`` of ``owner`` is one of ``choices``."""
    validate(owner, {name: Options(tuple(choices))})


def check_count(name: str, value, minimum: int = 1, *, optional: bool = False):
    """``value`` if it is a count: an integer (:func:`is_integer`) >= ``minimum`` (or None if
    ``optional``); otherwise a ValueError naming ``name``, e.g. ``cycles must be an integer >=
    1, got 3.0``."""
    return check(name, value, _or_none(Interval(minimum, None, integer=True), optional))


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
