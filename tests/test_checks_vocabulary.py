"""The constraint vocabulary of sc_drake.machine.checks: what each constraint admits, its text,
and the one message format of a failed check."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from sc_drake.machine.checks import (
    FINITE,
    FRACTION,
    NONNEGATIVE,
    POSITIVE,
    Interval,
    Options,
    OrNone,
    check,
    validate,
)


@pytest.mark.parametrize(
    ("constraint", "text", "inside", "outside"),
    [
        (FINITE, "finite", [0, -1e9, np.float64(2.0)], [np.nan, np.inf, "1", None]),
        (POSITIVE, "finite and > 0", [1e-12, 3], [0, -1, np.inf, np.nan]),
        (NONNEGATIVE, "finite and >= 0", [0, 2.5], [-1e-12, np.inf]),
        (FRACTION, "in [0, 1]", [0, 1, 0.5], [-0.1, 1.1, np.nan]),
        (Interval(0, 1, closed="left"), "in [0, 1)", [0, 0.99], [1, -0.1]),
        (Interval(None, 0, closed="neither"), "finite and < 0", [-1], [0, -np.inf]),
        (Interval(1, None, integer=True), "an integer >= 1", [1, np.int64(7)], [0, 3.0, True]),
        (Options(("a", "b")), "one of a, b", ["a", "b"], ["c", None]),
        (OrNone(POSITIVE), "finite and > 0 or None", [None, 2], [0]),
    ],
)
def test_constraint_admits_and_says(constraint, text, inside, outside):
    assert str(constraint) == text
    for value in inside:
        assert check("x", value, constraint) is value
    for value in outside:
        with pytest.raises(ValueError, match=r"^x must be .*, got "):
            check("x", value, constraint)


def test_interval_rejects_its_own_bad_arguments():
    with pytest.raises(ValueError, match="Interval.closed"):
        Interval(0, 1, closed="open")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="low must not exceed high"):
        Interval(1, 0)


@dataclass(frozen=True)
class _Config:
    period: float = 0.01
    mode: str = "a"


def test_validate_names_owner_and_attribute_in_one_line():
    table = {"period": POSITIVE, "mode": Options(("a", "b"))}
    validate(_Config(), table)
    with pytest.raises(ValueError) as err:
        validate(_Config(period=-1.0), table)
    assert str(err.value) == "_Config.period must be finite and > 0, got -1.0"
    with pytest.raises(ValueError) as err:
        validate(_Config(mode="c"), table)
    assert str(err.value) == "_Config.mode must be one of a, b, got 'c'"


def test_a_bool_is_in_no_interval():
    for constraint in (FINITE, POSITIVE, NONNEGATIVE, FRACTION, Interval(0, 1, integer=True)):
        with pytest.raises(ValueError, match="got True"):
            check("flag", True, constraint)
