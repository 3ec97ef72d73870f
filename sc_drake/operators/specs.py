"""Operator specs: the one grammar of the operator names that the CLI and the scenario take.

A spec is ``skilled`` (:data:`~sc_drake.operators.params.SKILLED`), ``skilled_practice`` (the
demonstrator of :mod:`sc_drake.operators.practice`) or ``novice:SEED`` (the novice drawn from
the hand-set population with that seed, SEED an integer >= 0). This module sits above
:mod:`~sc_drake.operators.params` and :mod:`~sc_drake.operators.practice`, so neither has to
import the other to resolve a name.
"""

from __future__ import annotations

from sc_drake.machine.conventions import SKILLED_SPECS
from sc_drake.operators.params import SKILLED, SkillParams, novice
from sc_drake.operators.practice import SKILLED_PRACTICE

#: What a spec may be, in the words of every error about one.
SPEC_GRAMMAR = "'skilled', 'skilled_practice' or 'novice:SEED' with SEED an integer >= 0"


def parse_spec(spec: str) -> tuple[str, int | None]:
    """``(name, seed)`` of an operator spec: ``("skilled", None)``, ``("skilled_practice",
    None)`` or ``("novice", SEED)``.

    Raises:
        ValueError: on any other spelling, naming :data:`SPEC_GRAMMAR`.
    """
    if spec in SKILLED_SPECS:
        return spec, None
    head, sep, tail = str(spec).partition(":")
    if head == "novice" and sep and tail.isascii() and tail.isdigit():
        return "novice", int(tail)
    raise ValueError(f"operator spec must be {SPEC_GRAMMAR}, got {spec!r}")


def operator_from_spec(spec: str) -> SkillParams:
    """The operator a spec names (:func:`parse_spec`).

    Raises:
        ValueError: on a spelling :func:`parse_spec` refuses.
    """
    name, seed = parse_spec(spec)
    if name == "skilled":
        return SKILLED
    if name == "skilled_practice":
        return SKILLED_PRACTICE
    return novice(seed)
