"""Tests of sc_drake.control.dsc: DSC (eq. 11), OEM (eq. 12), gain (eq. 13), blending (eq. 10)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sc_drake.control.dsc import (
    BlendState,
    DscBlenderCore,
    blend,
    blend_command,
    blend_weight,
    closed_loop_direction,
    dsc,
    gain,
    oem,
)
from sc_drake.control.params import BlendParams
from sc_drake.machine.valve import lever_to_velocity, velocity_to_lever


def eq11_reference(eps: float, zeta: float, iota: float) -> float:
    """Eq. 11 exactly as the paper writes it."""
    return 2.0 * iota / (1.0 + math.exp(-zeta * eps)) - iota


def test_dsc_hand_value():
    """ε = 0.1 rad, ζ = 8: 2/(1 + e^−0.8) − 1 = 2/1.449329 − 1 = 0.379949."""
    assert float(dsc(0.1, 8.0, 1.0)) == pytest.approx(0.3799490, abs=1e-7)


@pytest.mark.parametrize("zeta", [0.5, 4.0, 20.0])
@pytest.mark.parametrize("iota", [1.0, 0.6])
def test_dsc_matches_eq11_as_written(zeta, iota):
    """The overflow-safe tanh form equals eq. 11's logistic form."""
    eps = np.linspace(-2.0, 2.0, 41)
    ref = np.array([eq11_reference(e, zeta, iota) for e in eps])
    np.testing.assert_allclose(dsc(eps, zeta, iota), ref, atol=1e-12)


def test_dsc_odd():
    """u_a(−ε) = −u_a(ε)."""
    eps = np.linspace(0.0, 3.0, 31)
    np.testing.assert_allclose(dsc(-eps, 6.0), -dsc(eps, 6.0), atol=1e-15)


def test_dsc_saturates_at_iota():
    """u_a → ±ι for large |ε| and never exceeds it; no overflow for huge ζ ε."""
    assert float(dsc(50.0, 8.0, 1.0)) == pytest.approx(1.0, abs=1e-12)
    assert float(dsc(-50.0, 8.0, 0.7)) == pytest.approx(-0.7, abs=1e-12)
    assert np.all(np.abs(dsc(np.linspace(-1e6, 1e6, 101), 1e3, 1.0)) <= 1.0)


@pytest.mark.parametrize("zeta", [1.0, 8.0, 30.0])
def test_dsc_slope_at_zero(zeta):
    """Finite-difference slope at ε = 0 equals ι ζ / 2 (Fig. 4)."""
    h = 1e-6
    slope = (float(dsc(h, zeta, 0.8)) - float(dsc(-h, zeta, 0.8))) / (2 * h)
    assert slope == pytest.approx(0.8 * zeta / 2.0, rel=1e-6)


def test_dsc_zero_gain_is_zero():
    """ζ = 0 gives no assistance."""
    np.testing.assert_array_equal(dsc(np.array([0.3, -1.0]), 0.0), 0.0)


def test_oem_hand_values():
    """ω = ‖ā‖ cos θ on hand examples (45°, 90°, 180°, parallel)."""
    err = np.array([1.0, 1.0, 0.0, 0.0])
    assert oem(np.array([1.0, 0.0, 0.0, 0.0]), err) == pytest.approx(math.sqrt(0.5))
    assert oem(np.array([0.0, 0.0, 0.5, 0.5]), err) == pytest.approx(0.0)
    assert oem(np.array([-0.5, -0.5, 0.0, 0.0]), err) == pytest.approx(-math.sqrt(0.5))
    u = np.array([0.2, 0.4, 0.0, 0.0])
    assert oem(u, 3.0 * u) == pytest.approx(math.sqrt(0.2))


def test_oem_equals_norm_times_cosine():
    """Eq. 12's two forms agree: ā · a_CL/|a_CL| = ‖ā‖ cos θ with θ from arccos."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        u = rng.uniform(-1, 1, 4)
        e = rng.normal(size=4)
        theta = math.acos(float(u @ e) / (np.linalg.norm(u) * np.linalg.norm(e)))
        assert oem(u, e) == pytest.approx(np.linalg.norm(u) * math.cos(theta), abs=1e-12)


def test_oem_zero_action_and_zero_error():
    """A zero action or a zero error gives ω = 0, not NaN."""
    assert oem(np.zeros(4), np.array([0.1, 0.0, 0.0, 0.0])) == 0.0
    assert oem(np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(4)) == 0.0
    np.testing.assert_array_equal(closed_loop_direction(np.zeros(4)), 0.0)


def test_gain_rule_for_negative_oem():
    """ζ = ν ω for ω ≥ 0; ω < 0 gives the floor ζ_min (0 by default)."""
    assert gain(0.5, 8.0) == 4.0
    assert gain(-0.5, 8.0) == 0.0
    assert gain(-0.5, 8.0, zeta_min=1.5) == 1.5


def test_blend_extremes_exact():
    """p* = 0 returns u_h exactly; p* = 1 returns u_a exactly."""
    u_h = np.array([0.1, -0.3, 0.7, 1.0])
    u_a = np.array([-0.9, 0.2, 0.33, -1.0])
    np.testing.assert_array_equal(blend(u_h, u_a, 0.0), u_h)
    np.testing.assert_array_equal(blend(u_h, u_a, 1.0), u_a)
    np.testing.assert_allclose(blend(u_h, u_a, 0.25), 0.75 * u_h + 0.25 * u_a)


def test_blend_rejects_bad_weight():
    """p* outside [0, 1] or NaN raises."""
    with pytest.raises(ValueError, match="blending weight"):
        blend(np.zeros(4), np.zeros(4), 1.2)
    with pytest.raises(ValueError, match="blending weight"):
        blend(np.zeros(4), np.zeros(4), float("nan"))


def test_blend_weight_gate_ramp_cap():
    """p* = 0 below the gate, linear on the ramp, capped at p_max < 1, monotone."""
    prm = BlendParams(confidence_gate=0.5, confidence_full=0.9, p_max=0.7)
    assert blend_weight(0.3, prm) == 0.0
    assert blend_weight(0.5, prm) == 0.0
    assert blend_weight(0.7, prm) == pytest.approx(0.7 * 0.2 / 0.4)
    assert blend_weight(0.95, prm) == pytest.approx(0.7)
    cs = np.linspace(0, 1, 101)
    ps = [blend_weight(c, prm) for c in cs]
    assert np.all(np.diff(ps) >= 0) and max(ps) < 1.0
    with pytest.raises(ValueError, match="confidence"):
        blend_weight(1.5, prm)


def test_core_update_values():
    """One tick: ω from eq. 12, ζ = ν ω, u_a from eq. 11, p* from the map, u_b from eq. 10."""
    prm = BlendParams(nu=8.0)
    core = DscBlenderCore(prm)
    q = np.array([0.0, 0.2, 1.0, 0.3])
    target = q + np.array([0.0, 0.0, 0.2, 0.0])  # error along the stick only
    u_h = np.array([0.0, 0.0, 0.6, 0.0])
    s = core.update(core.initial_state(), u_h, q, target, 0.9, False, 0.01)
    assert s.omega == pytest.approx(0.6)
    expected_ua = eq11_reference(0.2, 8.0 * 0.6, 1.0)  # 2/(1+e^−0.96) − 1
    np.testing.assert_allclose(s.u_a, [0.0, 0.0, expected_ua, 0.0], atol=1e-12)
    assert s.p == pytest.approx(0.7)
    np.testing.assert_allclose(s.u_b, 0.3 * u_h + 0.7 * s.u_a)


def test_core_opposing_operator_gets_no_assist():
    """ω < 0 (operator pushes away from the target): u_a = 0 and u_b = (1 − p*) u_h."""
    core = DscBlenderCore()
    q = np.zeros(4)
    target = np.array([0.0, 0.0, 0.3, 0.0])
    u_h = np.array([0.0, 0.0, -0.5, 0.0])
    s = core.update(core.initial_state(), u_h, q, target, 1.0, False, 0.01)
    assert s.omega < 0
    np.testing.assert_array_equal(s.u_a, 0.0)
    np.testing.assert_allclose(s.u_b, (1 - s.p) * u_h)


def test_core_hold_freezes_oem_and_fixes_p():
    """Remark 3: under hold p* = p_hold and ω keeps its last value whatever the operator does."""
    prm = BlendParams(p_hold=0.3)
    core = DscBlenderCore(prm)
    q = np.zeros(4)
    target = np.array([0.1, 0.1, 0.1, 0.1])
    s = core.update(core.initial_state(), np.full(4, 0.5), q, target, 0.95, False, 0.01)
    omega0 = s.omega
    for u in (np.zeros(4), np.full(4, -1.0), np.array([1.0, 0, 0, 0])):
        s = core.update(s, u, q, target, 0.1, True, 0.01)
        assert s.p == 0.3 and s.omega == omega0
        np.testing.assert_allclose(s.u_a, dsc(target - q, prm.nu * omega0))


def test_core_rate_limit():
    """With a rate limit, p* moves at most p_rate_limit·dt per tick."""
    core = DscBlenderCore(BlendParams(p_rate_limit=2.0))
    s = BlendState(p=0.0, omega=0.0, u_a=np.zeros(4), u_b=np.zeros(4))
    s = core.update(s, np.zeros(4), np.zeros(4), np.ones(4) * 0.1, 1.0, False, 0.01)
    assert s.p == pytest.approx(0.02)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"u_h": np.array([np.nan, 0, 0, 0])}, "u_h"),
        ({"u_h": np.array([1.5, 0, 0, 0])}, r"\[-1, 1\]"),
        ({"q": np.zeros(3)}, "q"),
        ({"q": np.array([0, np.inf, 0, 0])}, "q"),
        ({"target": np.full(4, np.nan)}, "target"),
        ({"dt": 0.0}, "dt"),
        ({"confidence": float("nan")}, "confidence"),
    ],
)
def test_core_bad_input(kwargs, match):
    """NaN, wrong sizes or out-of-range inputs raise a ValueError naming the input."""
    core = DscBlenderCore()
    args = {
        "u_h": np.zeros(4),
        "q": np.zeros(4),
        "target": np.ones(4),
        "confidence": 0.5,
        "hold": False,
        "dt": 0.01,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        core.update(core.initial_state(), **args)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"iota": 0.0},
        {"nu": -1.0},
        {"p_max": 1.0},
        {"p_hold": 0.5},
        {"confidence_gate": 0.9, "confidence_full": 0.5},
        {"zeta_min": -1.0},
        {"p_rate_limit": 0.0},
    ],
)
def test_params_validation(kwargs):
    """Invalid blend parameters raise ValueError."""
    with pytest.raises(ValueError, match="BlendParams"):
        BlendParams(**kwargs)


def test_alignment_weighting_scales_p_by_cos_theta():
    """alignment_weighting: p* = map(confidence) · max(cos θ, 0); orthogonal action → p* = 0."""
    from sc_drake.control.dsc import DscBlenderCore, blend_weight
    from sc_drake.control.params import BlendParams

    prm = BlendParams(alignment_weighting=True)
    core = DscBlenderCore(prm)
    q = np.zeros(4)
    target = np.array([0.0, 0.3, 0.0, 0.4])  # direction (0, 0.6, 0, 0.8)
    u = np.array([0.0, 1.0, 0.0, 0.0])  # cos θ = 0.6
    st = core.update(core.initial_state(), u, q, target, 0.95, hold=False, dt=0.02)
    assert st.p == pytest.approx(blend_weight(0.95, prm) * 0.6, rel=1e-12)
    st = core.update(st, np.array([1.0, 0, 0, 0]), q, target, 0.95, hold=False, dt=0.02)
    assert st.p == 0.0
    st = core.update(st, np.zeros(4), q, target, 0.95, hold=False, dt=0.02)
    assert st.p == 0.0
    st = core.update(st, u, q, target, 0.95, hold=True, dt=0.02)
    assert st.p == prm.p_hold


def test_blend_command_lever_space_is_eq10():
    """In the ``lever`` space the blend is eq. 10 of the two commands as they are."""
    u_h, u_a = [0.5, -0.2, 0.0, 1.0], [0.1, 0.3, -0.4, -1.0]
    got = blend_command(u_h, u_a, 0.25, "lever", (0.1,) * 4)
    np.testing.assert_allclose(got, 0.75 * np.array(u_h) + 0.25 * np.array(u_a))


def test_blend_command_velocity_space_by_hand():
    """``velocity`` space, d = 0.1, p* = 0.5, worked by hand per axis:
    u_h 0.55 → V = 0.5, u_a 0.3: v_b = 0.4 → u_b = 0.1 + 0.9 · 0.4 = 0.46;
    u_h -1 → V = -1, u_a 0: v_b = -0.5 → u_b = -0.55;
    u_h 0.05 (inside the dead band) → V = 0, u_a 0: u_b = 0;
    u_h 0.1 (the dead band's edge) → V = 0, u_a -0.02: v_b = -0.01 → u_b = -0.109."""
    got = blend_command(
        [0.55, -1.0, 0.05, 0.1], [0.3, 0.0, 0.0, -0.02], 0.5, "velocity", (0.1,) * 4
    )
    np.testing.assert_allclose(got, [0.46, -0.55, 0.0, -0.109], atol=1e-12)
    # p* = 0 returns the operator's command exactly, inside the dead band too
    assert blend_command([0.05, 0.3, 0, 0], [1, 1, 1, 1], 0.0, "velocity", (0.1,) * 4) == [
        0.05,
        0.3,
        0,
        0,
    ]
    with pytest.raises(ValueError, match="blend space"):
        blend_command([0.0] * 4, [0.0] * 4, 0.5, "torque", (0.1,) * 4)


@settings(max_examples=200, deadline=None)
@given(
    v=st.floats(-1.0, 1.0, allow_nan=False),
    d=st.floats(0.0, 0.5, allow_nan=False),
)
def test_valve_map_inverts_on_the_open_valve(v, d):
    """``lever_to_velocity(velocity_to_lever(v)) = v`` for every velocity fraction, and the
    compensated lever lies outside the dead band unless v = 0."""
    u = velocity_to_lever(v, d)
    assert lever_to_velocity(u, d) == pytest.approx(v, abs=1e-12)
    assert u == 0.0 if v == 0.0 else abs(u) >= d - 1e-15
