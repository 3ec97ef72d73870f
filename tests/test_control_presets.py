"""The named shared-control presets: ``paper`` is the equations as written, ``tuned`` departs."""

import math

import numpy as np
import pytest

from sc_drake.control.dsc import DscBlenderCore
from sc_drake.control.hstf import aehr_box, aehr_edges, aehr_half_widths, hstf, in_box
from sc_drake.control.params import AdjustParams, BlendParams, HstfParams, JointSpace
from sc_drake.control.presets import (
    PAPER,
    PRESET_NAMES,
    TUNED,
    departures,
    preset,
    readings,
)

#: ``paper`` with eq. 10 blending the valve commands as they are (the ``lever`` reading), for
#: the hand values worked in lever space.
PAPER_LEVER = PAPER.variant("paper_lever", blend={"blend_space": "lever"})


def test_departures_list_everything_the_paper_does_not_say():
    """``paper`` departs only by its AEHR floor; ``tuned`` by alignment weighting, the ζ floor
    and a floor that may hold the last subgoal; with no floor, ``paper`` has none at all."""
    assert departures(PAPER) == {
        "alignment_weighting": False,
        "zeta_floor": False,
        "edge_floor": True,
        "floor_contains_last": False,
        "swai_deviation": False,
        "hold_release": False,
    }
    bare = PAPER.variant("no_floor", adjust={"edge_floor": 0.0})
    assert not any(departures(bare).values())
    d = departures(TUNED)
    assert d["alignment_weighting"] and d["zeta_floor"] and d["floor_contains_last"]
    assert d["edge_floor"] and not d["swai_deviation"]
    assert PAPER.blend.p_hold < 0.5  # Remark 3: operator-dominant inside the AEHR


def test_each_preset_names_its_readings():
    assert readings(PAPER) == {"oem": "clamped", "aehr_edge": "half", "blend_space": "velocity"}
    assert readings(TUNED) == {"oem": "signed", "aehr_edge": "full", "blend_space": "lever"}
    with pytest.raises(ValueError, match="BlendParams.oem_reading"):
        BlendParams(oem_reading="absolute")
    with pytest.raises(ValueError, match="AdjustParams.edge_reading"):
        AdjustParams(edge_reading="quarter")


def test_preset_lookup_and_bad_name():
    """Presets are found by name; an unknown name is a ValueError naming the choices."""
    assert [preset(n).name for n in PRESET_NAMES] == ["paper", "tuned"]
    with pytest.raises(ValueError, match="paper, tuned"):
        preset("fast")


def test_pushing_away_under_each_oem_reading_gives_eq10_to_13_values():
    """Operator pushing the boom down past a target 0.1 rad above: worked by hand.

    ε = (0, 0.1, 0, 0) rad, u_h = (0, -1, 0, 0): ê = (0, 1, 0, 0), projection -1 (eq. 12).
    Signed: ω = -1, ζ = ν ω = -20 (eq. 13), u_a,boom = tanh(-20 · 0.1 / 2) = tanh(-1) (eq. 11),
    confidence 0.9 ≥ c_full gives p* = p_max = 0.8, u_b = 0.2 · (-1) + 0.8 · tanh(-1) (eq. 10).
    Clamped (``paper``): ω = max(-1, 0) = 0, ζ = 0, u_a = 0, u_b = 0.2 · (-1) = -0.2.
    """
    q = np.array([0.0, 0.3, -1.0, 1.0])
    target = q + np.array([0.0, 0.1, 0.0, 0.0])
    u_h = np.array([0.0, -1.0, 0.0, 0.0])
    signed = DscBlenderCore(PAPER_LEVER.variant("signed", blend={"oem_reading": "signed"}).blend)
    s = signed.update(signed.initial_state(), u_h, q, target, 0.9, False, 0.02)
    assert s.omega == pytest.approx(-1.0)
    assert s.p == pytest.approx(0.8)
    assert s.u_a[1] == pytest.approx(math.tanh(-1.0))
    assert s.u_b[1] == pytest.approx(0.2 * -1.0 + 0.8 * -0.7615941559557649)
    assert s.u_b[0] == 0.0 and s.u_b[2] == 0.0 and s.u_b[3] == 0.0
    clamped = DscBlenderCore(PAPER_LEVER.blend)
    c = clamped.update(clamped.initial_state(), u_h, q, target, 0.9, False, 0.02)
    assert c.omega == 0.0 and c.p == pytest.approx(0.8)
    np.testing.assert_array_equal(c.u_a, np.zeros(4))
    assert c.u_b[1] == pytest.approx(-0.2)


def test_a_stale_subgoal_under_each_oem_reading():
    """Stick lever +1 with the stick 0.05 rad past its subgoal and the boom 0.10 rad below its
    subgoal, boom lever released; confidence 0.95 (p* = 0.8). Worked by hand: ε = (0, 0.1,
    -0.05, 0), ê = ε / 0.1118, projection ā · ê = -0.05 / 0.1118 = -0.4472.

    Signed: ζ = -8.944, u_a = (0, tanh(-0.4472), tanh(0.2236), 0) = (0, -0.4196, 0.2200, 0):
    the boom, whose lever is at rest, is driven away from its subgoal (u_b,boom = -0.3357) and
    the stick gets 0.2 + 0.8 · 0.2200 = 0.3760. Clamped: ω = 0, u_a = 0; the boom stays
    (u_b = 0), the stick gets (1 - p*) · 1 = 0.2: the stale subgoal holds the operator back by
    taking p* of the command, without a counter-command.
    """
    q = np.array([0.0, 0.4, 1.25, 0.8])
    target = q + np.array([0.0, 0.1, -0.05, 0.0])
    u_h = np.array([0.0, 0.0, 1.0, 0.0])
    signed = DscBlenderCore(PAPER_LEVER.variant("signed", blend={"oem_reading": "signed"}).blend)
    s = signed.update(signed.initial_state(), u_h, q, target, 0.95, False, 0.02)
    assert s.omega == pytest.approx(-0.4472135954999579)
    np.testing.assert_allclose(s.u_a, [0.0, -0.4196058875137786, 0.21995307488467614, 0.0])
    assert s.u_b[1] == pytest.approx(-0.3356847100110229)
    assert s.u_b[2] == pytest.approx(0.3759624599077409)
    clamped = DscBlenderCore(PAPER_LEVER.blend)
    c = clamped.update(clamped.initial_state(), u_h, q, target, 0.95, False, 0.02)
    assert c.omega == 0.0
    np.testing.assert_allclose(c.u_b, [0.0, 0.0, 0.2, 0.0])


def test_aehr_half_widths_under_each_edge_reading():
    """d = (0, 0.01, 0.05, 0.3): eq. 15 by hand (μ 0.2, κ 20, ξ 0.95) gives δ = (6.707e-5,
    0.0095934, 0.0478413, 0.2027451). Without a floor the half-widths are δ / 2 (full) and δ
    (half). With the floor 0.065 and Remark 1 (``paper``): max(δ, 0.065) on the first three
    joints and, on the farthest joint (d = 0.3), the floor capped at ξ d = 0.285 (above δ, so
    0.2027451 stays): (0.065, 0.065, 0.065, 0.2027451) as half-widths."""
    d = np.array([0.0, 0.01, 0.05, 0.3])
    delta = np.array([6.70700260932966e-05, 0.009593402401042176, 0.04784127189949464])
    delta = np.append(delta, 0.20274511449936833)
    for reading, factor in (("full", 0.5), ("half", 1.0)):
        p = AdjustParams(edge_floor=0.0, edge_reading=reading)
        np.testing.assert_allclose(aehr_half_widths(d, p), factor * delta, rtol=1e-12)
    np.testing.assert_allclose(
        aehr_half_widths(d, PAPER.adjust), [0.065, 0.065, 0.065, 0.20274511449936833]
    )
    # a close last subgoal, d_max = 0.05: on that joint the floor 0.065 is capped at ξ d =
    # 0.0475, below eq. 15's own δ = 0.0478413, which stays (still < d: L is outside)
    close = np.array([0.0, 0.05, 0.01, 0.0])
    half = aehr_half_widths(close, PAPER.adjust)
    np.testing.assert_allclose(half, [0.065, 0.04784127189949464, 0.065, 0.065])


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
    core = DscBlenderCore(PAPER_LEVER.blend)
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


def test_velocity_blend_space_by_hand():
    """Eq. 10 in the ``velocity`` space (``paper``), dead band d = 0.1, worked by hand.

    Pushing the boom down past a target 0.1 rad above, u_h = (0, -1, 0, 0), clamped OEM: ω = 0,
    u_a = 0, p* = 0.8; V(-1) = -1, v_b = 0.2 · (-1) = -0.2, u_b = -(0.1 + 0.9 · 0.2) = -0.28.
    Signed: u_a = tanh(-1) = -0.7615941559557649, v_b = -0.2 - 0.8 · 0.7615941559557649 =
    -0.8092753247646119, u_b = -(0.1 + 0.9 · 0.8092753247646119) = -0.8283477922881507.
    A novice's nudge inside reach of the dead band, u_h = 0.31 on the stick, ω = 0, p* = 0.8:
    V(0.31) = 0.21 / 0.9 = 0.2333…, v_b = 0.04666…, u_b = 0.1 + 0.9 · 0.04666… = 0.142 (the
    lever reading gives 0.2 · 0.31 = 0.062, inside the dead band). A lever inside the dead band
    (0.05) is no velocity demand: with u_a = 0 the blend is 0.
    """
    assert PAPER.blend.blend_space == "velocity"
    q = np.array([0.0, 0.3, -1.0, 1.0])
    target = q + np.array([0.0, 0.1, 0.0, 0.0])
    core = DscBlenderCore(PAPER.blend)
    c = core.update(
        core.initial_state(), np.array([0.0, -1.0, 0.0, 0.0]), q, target, 0.9, False, 0.02
    )
    assert c.u_b[1] == pytest.approx(-0.28)
    signed = DscBlenderCore(PAPER.variant("signed", blend={"oem_reading": "signed"}).blend)
    s = signed.update(
        signed.initial_state(), np.array([0.0, -1.0, 0, 0]), q, target, 0.9, False, 0.02
    )
    assert s.u_b[1] == pytest.approx(-0.8283477922881507)
    # stick 0.05 rad past its subgoal, lever 0.31 pushing further: ω = 0
    target = q + np.array([0.0, 0.0, -0.05, 0.0])
    n = core.update(
        core.initial_state(), np.array([0.0, 0.0, 0.31, 0.0]), q, target, 0.95, False, 0.02
    )
    assert n.omega == 0.0 and n.p == pytest.approx(0.8)
    assert n.u_b[2] == pytest.approx(0.142)
    lever = DscBlenderCore(PAPER_LEVER.blend)
    m = lever.update(
        lever.initial_state(), np.array([0.0, 0.0, 0.31, 0.0]), q, target, 0.95, False, 0.02
    )
    assert m.u_b[2] == pytest.approx(0.062)
    z = core.update(
        core.initial_state(), np.array([0.0, 0.0, 0.05, 0.0]), q, target, 0.95, False, 0.02
    )
    assert z.u_b[2] == 0.0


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


def test_hold_release_is_one_departure_switched_together():
    """The predictor's hold release and the adjuster's release on retarget are one departure:
    ``departures()`` names it, and switching only one half is refused."""
    both = PAPER.variant(
        "hold_release", intent={"hold_release": True}, adjust={"release_on_retarget": True}
    )
    assert departures(both)["hold_release"] and not departures(PAPER)["hold_release"]
    with pytest.raises(ValueError, match="switched together"):
        PAPER.variant("half", intent={"hold_release": True})
