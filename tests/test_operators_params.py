"""Tests of sc_drake.operators.params (skill presets and the novice population)."""

import dataclasses

import numpy as np
import pytest

from sc_drake.operators.params import (
    NOVICE_POPULATION,
    SKILLED,
    NovicePopulation,
    SkillParams,
    novice,
    with_overrides,
)
from sc_drake.operators.specs import operator_from_spec


def test_same_seed_gives_the_same_novice_and_different_seeds_differ():
    """A novice is a deterministic function of its seed; distinct seeds give distinct people."""
    assert novice(4) == novice(4)
    people = [novice(s) for s in range(10)]
    assert len({p.reaction_time for p in people}) == 10
    assert novice(0).name == "novice:0"


def test_novices_fall_inside_the_population_ranges():
    """Every drawn parameter lies inside the population's documented range."""
    pop = NOVICE_POPULATION
    for seed in range(30):
        p = novice(seed)
        for f in dataclasses.fields(pop):
            rng = getattr(pop, f.name)
            if isinstance(rng, tuple):
                assert rng[0] <= getattr(p, f.name) <= rng[1], f.name
        assert p.max_active_joints in (1, 2)
        assert not p.coordinated


def test_skilled_is_faster_quieter_and_more_precise_than_every_novice():
    """The skilled preset has shorter delays, less noise, tighter tolerance, higher ω_c."""
    for seed in range(30):
        p = novice(seed)
        assert SKILLED.reaction_time < p.reaction_time
        assert SKILLED.effective_delay < p.effective_delay
        assert SKILLED.crossover_frequency > p.crossover_frequency
        assert SKILLED.noise_base < p.noise_base and SKILLED.noise_gain < p.noise_gain
        assert SKILLED.position_tolerance < p.position_tolerance
        assert SKILLED.pitch_tolerance < p.pitch_tolerance
        assert SKILLED.max_active_joints > p.max_active_joints
        assert SKILLED.reliance < p.reliance


def test_effective_delays_match_the_crossover_model_ranges():
    """τ_e = perception delay + T_N is 0.15–0.2 s for the expert and ≈ 0.35 s for novices."""
    assert 0.15 <= SKILLED.effective_delay <= 0.2
    taus = [novice(s).effective_delay for s in range(30)]
    assert 0.28 <= min(taus) and max(taus) <= 0.40


def test_two_levers_are_drawn_about_as_often_as_documented():
    """The share of two-lever novices approaches two_lever_probability over many seeds."""
    share = np.mean([novice(s).max_active_joints == 2 for s in range(400)])
    assert abs(share - NOVICE_POPULATION.two_lever_probability) < 0.07


def test_carry_curled_share_is_drawn_last_and_switches_the_carry():
    """Share 1 curls every novice, 0 none, 0.5 about half; the draw comes after every other
    value, so the rest of each novice is the same whatever the share."""
    everyone = [novice(s) for s in range(200)]
    assert all(p.carry_curled for p in everyone)
    flat = NovicePopulation(carry_curled_share=0.0)
    half = NovicePopulation(carry_curled_share=0.5)
    for seed, p in enumerate(everyone):
        q = flat.sample(seed)
        assert not q.carry_curled
        assert dataclasses.replace(q, carry_curled=True) == p
    share = np.mean([half.sample(s).carry_curled for s in range(200)])
    assert 0.4 < share < 0.6
    with pytest.raises(ValueError, match="carry_curled_share"):
        NovicePopulation(carry_curled_share=1.5)


def test_operator_spec_parsing():
    """'skilled' and 'novice:SEED' parse; anything else raises."""
    assert operator_from_spec("skilled") is SKILLED
    assert operator_from_spec("novice:7") == novice(7)
    for bad in ("expert", "novice:", "novice:-1", "novice:x"):
        with pytest.raises(ValueError, match="operator spec"):
            operator_from_spec(bad)


def test_invalid_parameters_raise():
    """Out-of-range parameters raise a ValueError naming the field."""
    with pytest.raises(ValueError, match="reaction_time"):
        with_overrides(SKILLED, reaction_time=0.0)
    with pytest.raises(ValueError, match="reliance"):
        with_overrides(SKILLED, reliance=1.5)
    with pytest.raises(ValueError, match="max_active_joints"):
        with_overrides(SKILLED, max_active_joints=5)
    with pytest.raises(ValueError, match="noise_base"):
        with_overrides(SKILLED, noise_base=float("nan"))
    with pytest.raises(ValueError, match="phase_timeout"):
        with_overrides(SKILLED, phase_timeout=100.0, cycle_timeout=50.0)
    with pytest.raises(ValueError, match="patience"):
        NovicePopulation(patience=(3.0, 1.0))
    with pytest.raises(ValueError, match="seed"):
        novice(-1)
    assert isinstance(with_overrides(SKILLED, noise_base=0.0), SkillParams)


def test_pure_operator_package_imports_no_drake():
    """Importing sc_drake.operators (all its modules) does not import pydrake."""
    import subprocess
    import sys

    code = (
        "import sys, sc_drake.operators, sc_drake.operators.belief, sc_drake.operators.human, "
        "sc_drake.operators.ik, sc_drake.operators.motor, sc_drake.operators.params, "
        "sc_drake.operators.plan, sc_drake.operators.records; "
        "print(any(m.startswith('pydrake') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
