"""The novice population of a study: its JSON form, the population shipped with the package
and the population specs a study names (``calibrated``, ``hand`` or a file).

A population file is what ``sc-drake calibrate`` writes (``{"population": {...}, "source":
...}``) or the bare dict of :func:`population_to_json`. The shipped file,
``calibrated_population.json`` beside this module, is package data.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from sc_drake.operators.params import NOVICE_POPULATION, NovicePopulation

#: The calibrated population shipped with the package: the study's default population
#: (made by ``sc-drake calibrate --trials 40 --novices 10 --workers 2 --budget-minutes 45
#: --install --out DIR``, continued with ``--resume --budget-minutes 25``: 25 trials).
SHIPPED_POPULATION = Path(__file__).resolve().parent / "calibrated_population.json"


def population_to_json(pop: NovicePopulation) -> dict:
    """A JSON-able dict of ``pop`` (ranges as lists)."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(pop).items()}


def population_from_json(d: dict) -> NovicePopulation:
    """A :class:`NovicePopulation` from :func:`population_to_json`'s dict.

    Raises:
        ValueError: for unknown fields or bad values.
    """
    names = {f.name for f in dataclasses.fields(NovicePopulation)}
    bad = [k for k in d if k not in names]
    if bad:
        raise ValueError(f"unknown population field(s) {bad}")
    kw = {k: tuple(float(x) for x in v) if isinstance(v, list) else v for k, v in d.items()}
    return NovicePopulation(**kw)


def load_population(path: Path) -> NovicePopulation:
    """Read a population file (``{"population": {...}}`` or the bare dict).

    Raises:
        ValueError: if the file is missing or is not a population.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no such population file {str(path)!r}")
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not JSON ({err.msg}, line {err.lineno})") from None
    if not isinstance(d, dict):
        raise ValueError(f"{path}: expected a JSON object")
    return population_from_json(d.get("population", d))


def resolve_population(spec: str) -> tuple[NovicePopulation, str]:
    """(population, source) of a population spec: ``calibrated`` (the population shipped with
    the package, or the hand-set one while none is shipped), ``hand`` (the hand-set ranges of
    :mod:`sc_drake.operators.params`) or a population JSON file.

    Raises:
        ValueError: a file that is missing or is not a population.
    """
    if spec == "hand":
        return NOVICE_POPULATION, "hand"
    if spec == "calibrated":
        if not SHIPPED_POPULATION.is_file():
            return NOVICE_POPULATION, "hand"
        return load_population(SHIPPED_POPULATION), "calibrated"
    return load_population(Path(spec)), str(spec)
