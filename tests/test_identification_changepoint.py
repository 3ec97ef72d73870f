"""Tests of the PELT change-point baseline (sc_drake.identification.changepoint)."""

import numpy as np
import pytest

from sc_drake.identification import IdentificationParams, SubgoalIdentifier, generate_demo
from sc_drake.identification.changepoint import (
    ChangePointParams,
    change_points,
    changepoint_distribution,
    default_penalty,
    noise_std,
)
from sc_drake.identification.synthetic import score_poses


def test_steps_are_found_at_their_samples():
    """Piecewise-constant commands with small noise: PELT returns the step samples (with a
    BIC-sized penalty; the default scale, chosen on ramped commands, is lower)."""
    rng = np.random.default_rng(0)
    z = np.zeros((600, 2))
    z[150:, 0] = 0.8
    z[320:, 1] = -0.6
    z[450:, 0] = 0.0
    z += rng.normal(0, 0.02, z.shape)
    params = ChangePointParams(jump=1, penalty_scale=4.0)
    idx, pen = change_points(z, params)
    np.testing.assert_array_equal(idx, [150, 320, 450])
    assert pen == pytest.approx(default_penalty(z, params))
    mask, _ = changepoint_distribution(z, params)
    np.testing.assert_array_equal(np.flatnonzero(mask), [150, 320, 450])


def test_penalty_rule_and_noise_floor():
    """pen = scale * m * mean(sigma^2) * ln N, sigma from first differences, floored."""
    rng = np.random.default_rng(1)
    z = rng.normal(0, 0.1, (2000, 3))
    sigma = noise_std(z, 0.01)
    np.testing.assert_allclose(sigma, 0.1, rtol=0.1)
    p = ChangePointParams(penalty_scale=2.0)
    expected = 2.0 * 3 * float(np.mean(sigma**2)) * np.log(2000)
    assert default_penalty(z, p) == pytest.approx(expected)
    flat = np.repeat(np.arange(4.0), 50)[:, None] / 4  # quantized: differences mostly 0
    np.testing.assert_array_equal(noise_std(flat, 0.01), [0.01])
    # huge penalty: no change point (300 samples: PELT prunes nothing here, so it is quadratic)
    assert change_points(z[:300], ChangePointParams(penalty=1e6))[0].size == 0


def test_identifies_the_project_demo():
    """On the project's demonstration the baseline finds the 7 subgoals within 0.15 rad."""
    demo = generate_demo(seed=2)
    ident = SubgoalIdentifier(IdentificationParams(method="changepoint"))
    model = ident.fit(demo.log)
    sc = score_poses(model.subgoals, demo.subgoals)
    assert sc.found[1] == 7 and ident.penalty_ > 0
    assert model.params["changepoint"]["penalty_scale"] == ChangePointParams().penalty_scale


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"penalty": 0.0}, "penalty"),
        ({"penalty_scale": -1.0}, "penalty_scale"),
        ({"noise_floor": 0.0}, "noise_floor"),
        ({"min_size": 0}, "min_size"),
        ({"jump": 1.5}, "jump"),
    ],
)
def test_bad_parameters_raise_naming_the_field(kw, name):
    with pytest.raises(ValueError, match=f"ChangePointParams.{name}"):
        ChangePointParams(**kw)


def test_bad_commands_raise():
    with pytest.raises(ValueError, match="commands must be finite"):
        change_points(np.array([[0.0], [np.nan], [1.0], [2.0]]), ChangePointParams())
    with pytest.raises(ValueError, match="commands must be finite"):
        change_points(np.zeros((3, 1)), ChangePointParams())
