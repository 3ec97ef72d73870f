"""Pure hydraulic model: dead band, spool lag, flow sharing, clipping, limits."""

import numpy as np
import pytest

from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.hydraulics import HydraulicModel, HydraulicParams, validate_command

Q_MID = 0.5 * (JOINT_LOWER + JOINT_UPPER)


def test_rated_rate_at_rated_angle():
    """A full steady spool at the rated angle gives exactly the rated joint rate."""
    m = HydraulicModel()
    for i in range(4):
        spool = np.zeros(4)
        spool[i] = 1.0
        rate = m.joint_rates(m.flows(spool), Q_MID)
        assert rate[i] == pytest.approx(m.params.rated_rates[i], rel=1e-12)


def test_step_matches_vector_form():
    """step() equals shape → exact lag (mean over the period by quadrature) → flows → rates."""
    m = HydraulicModel()
    rng = np.random.default_rng(0)
    for _ in range(50):
        spool = rng.uniform(-1, 1, 4)
        q = rng.uniform(JOINT_LOWER + 0.1, JOINT_UPPER - 0.1)
        u = rng.uniform(-1.2, 1.2, 4)
        s = m.shape(np.clip(u, -1, 1))
        alpha = np.exp(-m.params.period / m.params.spool_tau)
        x_ref = s + (spool - s) * alpha
        # mean of the continuous first-order response over the period, by quadrature
        tt = np.linspace(0.0, m.params.period, 2001)
        path = s + (spool - s)[None, :] * np.exp(-tt / m.params.spool_tau)[:, None]
        x_mean = np.trapezoid(path, tt, axis=0) / m.params.period
        r_ref = m.joint_rates(m.flows(x_mean), q)
        x, q_new, r = m.step(spool, q, u)
        np.testing.assert_allclose(x, x_ref, atol=1e-14)
        np.testing.assert_allclose(r, r_ref, rtol=1e-6)
        np.testing.assert_allclose(q_new, q + r_ref * m.params.period, atol=1e-14)


def test_step_is_the_vector_form_bit_for_bit():
    """step() (plain floats) gives the very numbers of the vector form: shape → lag → flows →
    rates → clamped reference, including the signs of zeros, at and beyond the limits."""
    m = HydraulicModel()
    h = m.params.period
    rng = np.random.default_rng(1)
    special = np.array([0.0, -0.0, 0.1, -0.1, 1.0, -1.0, 1.5, -1.5])
    for i in range(300):
        u = rng.choice(special, 4) if i % 3 == 0 else rng.uniform(-1.3, 1.3, 4)
        spool = rng.uniform(-1, 1, 4) if i % 5 else rng.choice([0.0, -0.0, 1.0, -1.0], 4)
        q = rng.uniform(JOINT_LOWER - 0.05, JOINT_UPPER + 0.05)
        s = m.shape(validate_command(u))
        x_ref = s + (spool - s) * m._alpha
        rate = m.joint_rates(m.flows(s + (spool - s) * m._mean_factor), q)
        free = q + rate * h
        q_ref = np.minimum(np.maximum(free, m.lower), m.upper)
        rate = np.where(q_ref == free, rate, (q_ref - q) / h)
        for got, want in zip(m.step(spool, q, u), (x_ref, q_ref, rate), strict=True):
            assert got.tobytes() == want.tobytes()


def test_dead_band_rescaling_by_hand():
    """Dead band 0.1: 0.05 → 0, 0.55 → 0.5, 1 → 1, -0.55 → -0.5."""
    m = HydraulicModel()
    out = m.shape(np.array([0.05, 0.55, 1.0, -0.55]))
    np.testing.assert_allclose(out, [0.0, 0.5, 1.0, -0.5], atol=1e-12)


def test_flow_sharing_ratio():
    """Four full spools share the pump: each flow scales by Q_pump / ΣQ_max."""
    m = HydraulicModel()
    flows = m.flows(np.ones(4))
    np.testing.assert_allclose(flows, m.q_max * m.q_pump / m.q_max.sum(), rtol=1e-12)
    single = m.flows(np.array([1.0, 0, 0, 0]))
    assert single[0] == pytest.approx(m.q_max[0]), "one function alone is not limited"


def test_commands_clipped_and_validated():
    """Out-of-range commands clip to [-1, 1]; NaN and wrong sizes raise naming the input."""
    np.testing.assert_array_equal(validate_command([2, -3, 0.5, 1]), [1, -1, 0.5, 1])
    with pytest.raises(ValueError, match="valve_command.*NaN"):
        validate_command([0, np.nan, 0, 0])
    with pytest.raises(ValueError, match="valve_command must have 4"):
        validate_command([0, 0, 0])


def test_reference_clamped_at_stroke_limits():
    """The reference never passes a stroke limit and its rate drops to zero there."""
    m = HydraulicModel()
    spool, q = np.zeros(4), Q_MID.copy()
    for _ in range(2000):
        spool, q, rate = m.step(spool, q, np.array([1.0, 1.0, -1.0, -1.0]))
    np.testing.assert_allclose(q[1:], [JOINT_UPPER[1], JOINT_LOWER[2], JOINT_LOWER[3]])
    np.testing.assert_array_equal(rate[1:], 0.0)


def test_params_validated():
    """Bad parameters are rejected with the field's name."""
    with pytest.raises(ValueError, match="spool_tau"):
        HydraulicParams(spool_tau=0.0)
    with pytest.raises(ValueError, match="dead_band"):
        HydraulicParams(dead_band=(0.1, 0.1, 1.0, 0.1))
