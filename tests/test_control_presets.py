"""The named shared-control presets: ``paper`` is the equations as written, ``tuned`` departs."""

import math

import numpy as np
import pytest

from sc_drake.control.dsc import DscBlenderCore
from sc_drake.control.hstf import aehr_box, aehr_edges, hstf, in_box
from sc_drake.control.params import AdjustParams, HstfParams, JointSpace
from sc_drake.control.presets import PAPER, PRESET_NAMES, TUNED, departures, preset


def test_paper_preset_has_every_departure_off():
    """In ``paper`` no departure from eqs. 10, 13, 15/Remark 1 or 16 is switched on."""
    assert departures(PAPER) == {
        "alignment_weighting": False,
        "zeta_floor": False,
        "floor_contains_last": False,
        "swai_deviation": False,
    }
    assert PAPER.blend.p_hold < 0.5  # Remark 3: operator-dominant inside the AEHR


def test_tuned_preset_has_its_departures_on():
    """``tuned`` weights p* by alignment, floors ζ at 0 and floors the AEHR on every joint."""
    d = departures(TUNED)
    assert d["alignment_weighting"] and d["zeta_floor"] and d["floor_contains_last"]
    assert not d["swai_deviation"]


def test_preset_lookup_and_bad_name():
    """Presets are found by name; an unknown name is a ValueError naming the choices."""
    assert [preset(n).name for n in PRESET_NAMES] == ["paper", "tuned"]
    with pytest.raises(ValueError, match="paper, tuned"):
        preset("fast")


def test_paper_blending_pushing_away_gives_eq10_to_13_values():
    """Operator pushing the boom down past a target 0.1 rad above: worked by hand.

    ε = (0, 0.1, 0, 0) rad, u_h = (0, -1, 0, 0): ê = (0, 1, 0, 0), ω = -1 (eq. 12),
    ζ = ν ω = -20 (eq. 13 as written), u_a,boom = tanh(-20 · 0.1 / 2) = tanh(-1) (eq. 11),
    confidence 0.9 ≥ c_full gives p* = p_max = 0.8, u_b = 0.2 · (-1) + 0.8 · tanh(-1) (eq. 10).
    """
    core = DscBlenderCore(PAPER.blend)
    q = np.array([0.0, 0.3, -1.0, 1.0])
    target = q + np.array([0.0, 0.1, 0.0, 0.0])
    u_h = np.array([0.0, -1.0, 0.0, 0.0])
    s = core.update(core.initial_state(), u_h, q, target, 0.9, False, 0.02)
    assert s.omega == pytest.approx(-1.0)
    assert s.p == pytest.approx(0.8)
    assert s.u_a[1] == pytest.approx(math.tanh(-1.0))
    assert s.u_b[1] == pytest.approx(0.2 * -1.0 + 0.8 * -0.7615941559557649)
    assert s.u_b[0] == 0.0 and s.u_b[2] == 0.0 and s.u_b[3] == 0.0


def test_tuned_blending_pushing_away_yields_to_the_operator():
    """Under ``tuned`` the same push gets p* = 0 (alignment weighting) and u_b = u_h."""
    core = DscBlenderCore(TUNED.blend)
    q = np.array([0.0, 0.3, -1.0, 1.0])
    target = q + np.array([0.0, 0.1, 0.0, 0.0])
    u_h = np.array([0.0, -1.0, 0.0, 0.0])
    s = core.update(core.initial_state(), u_h, q, target, 0.9, False, 0.02)
    assert s.p == 0.0
    np.testing.assert_array_equal(s.u_b, u_h)


def test_paper_blending_seeking_the_target_matches_hand_values():
    """Seeking: ε = (0.05, 0, 0, -0.05) rad, u_h = (0.5, 0, 0, -0.5): ω = 0.5·√2 (eq. 12)."""
    core = DscBlenderCore(PAPER.blend)
    q = np.zeros(4)
    target = np.array([0.05, 0.0, 0.0, -0.05])
    u_h = np.array([0.5, 0.0, 0.0, -0.5])
    s = core.update(core.initial_state(), u_h, q, target, 0.7, False, 0.02)
    omega = 0.5 * math.sqrt(2.0)
    assert s.omega == pytest.approx(omega)
    ua = math.tanh(0.5 * 20.0 * omega * 0.05)
    assert s.u_a[0] == pytest.approx(ua) and s.u_a[3] == pytest.approx(-ua)
    p = 0.8 * (0.7 - 0.5) / (0.9 - 0.5)  # the confidence ramp, 0.4
    assert s.p == pytest.approx(p)
    assert s.u_b[0] == pytest.approx((1 - p) * 0.5 + p * ua)


def test_remark3_hold_in_paper_preset():
    """Inside the AEHR: p* = p_hold = 0.3 and ω keeps its last value."""
    core = DscBlenderCore(PAPER.blend)
    q = np.zeros(4)
    target = np.array([0.0, 0.1, 0.0, 0.0])
    s0 = core.update(core.initial_state(), np.array([0, 1.0, 0, 0]), q, target, 0.9, False, 0.02)
    s1 = core.update(s0, np.array([0, -1.0, 0, 0]), q, target, 0.9, True, 0.02)
    assert s1.p == 0.3 and s1.omega == s0.omega == pytest.approx(1.0)


def test_floor_never_puts_the_last_subgoal_inside_the_box():
    """With floor_excludes_last the last visited subgoal is outside the AEHR (Remark 1)."""
    rng = np.random.default_rng(0)
    joints = JointSpace()
    lo_j, hi_j = joints.lower_array, joints.upper_array
    prm = AdjustParams(edge_floor=0.3, floor_excludes_last=True)
    prm_all = AdjustParams(edge_floor=0.3, floor_excludes_last=False)
    contained_without = 0
    for _ in range(300):
        g = rng.uniform(lo_j, hi_j)
        last = g + rng.normal(0.0, 0.05, 4) * joints.range_array
        last = np.clip(last, lo_j, hi_j)
        if np.allclose(last, g):
            continue
        lo, hi = aehr_box(g, last, prm)
        assert not in_box(last, lo, hi)
        assert in_box(g, lo, hi)
        lo2, hi2 = aehr_box(g, last, prm_all)
        contained_without += in_box(last, lo2, hi2)
    assert contained_without > 0  # the plain floor does contain it sometimes


def test_aehr_edges_hand_values():
    """d = (0, 0.3, 0.05, 0.01), floor 0.13: the largest-d joint keeps eq. 15's δ (≈ μ)."""
    h = HstfParams()
    d = np.array([0.0, 0.3, 0.05, 0.01])
    delta = hstf(d, h)
    e = aehr_edges(d, AdjustParams(edge_floor=0.13, floor_excludes_last=True))
    # joints 0, 2, 3: floored to 0.13 (δ < 0.13 there); joint 1: max(δ, min(0.13, 0.3)) = 0.13
    np.testing.assert_allclose(e, [0.13, max(delta[1], 0.13), 0.13, 0.13])
    d2 = np.array([0.0, 0.05, 0.01, 0.0])
    e2 = aehr_edges(d2, AdjustParams(edge_floor=0.13, floor_excludes_last=True))
    # the separating joint (boom, d = 0.05) is capped at d: half-edge 0.025 < 0.05
    np.testing.assert_allclose(e2, [0.13, max(float(hstf(0.05, h)), 0.05), 0.13, 0.13])
    e3 = aehr_edges(d2, AdjustParams(edge_floor=0.0, floor_excludes_last=True))
    np.testing.assert_allclose(e3, hstf(d2, h))  # no floor: eq. 15 exactly
