"""HSTF (eqs. 14–15) and the AEHR box Ω ∩ Δ (eq. 17), pure numpy.

- eq. 14: ``d_r = |λ_ir − λ_jr| / range_r``, the distance between the last visited subgoal i and
  the target j along joint r, over the joint's range (``max_{p,q} |s_p − s_q|`` over the joint
  space is the range ``upper_r − lower_r``).
- eq. 15: ``δ_r = ξ d_r + (1 + tanh(κ (ξ d_r − μ))) / 2 · (μ − ξ d_r)``: ≈ ξ d_r for close
  subgoals and → μ for far ones.
- AEHR Δ: the box centred on the target, in normalised units, whose edge along joint r is δ_r,
  read two ways (``AdjustParams.edge_reading``): ``"full"``, δ_r the full edge (the paper calls
  δ_r "the edge length"), ``G_r ± δ_r range_r / 2`` in rad; ``"half"``, δ_r the half-edge,
  ``G_r ± δ_r range_r``. A documented floor ``max(δ_r, edge_floor)`` (see
  :class:`AdjustParams`; 0 = paper) is optionally capped so that the last visited subgoal
  stays outside the box (Remark 1; ``AdjustParams.floor_excludes_last``).
- Ω ∩ Δ: the box clipped to the joint limits.
"""

from __future__ import annotations

import numpy as np

from sc_drake.control.params import AdjustParams, HstfParams, JointSpace


def normalized_distance(
    last: np.ndarray, target: np.ndarray, joints: JointSpace | None = None
) -> np.ndarray:
    """Eq. 14: ``d_r = |λ_ir − λ_jr| / range_r`` per joint, (4,), dimensionless."""
    joints = joints if joints is not None else JointSpace()
    return np.abs(np.asarray(target, float) - np.asarray(last, float)) / joints.range_array


def hstf(d: np.ndarray | float, params: HstfParams | None = None) -> np.ndarray:
    """Eq. 15: edge length δ (normalised) from the normalised distance d (any shape, ≥ 0).

    ``δ = ξ d + (1 + tanh(κ (ξ d − μ))) / 2 · (μ − ξ d)``.
    """
    p = params if params is not None else HstfParams()
    d = np.asarray(d, dtype=float)
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        raise ValueError(f"normalised distance d must be finite and >= 0, got {d}")
    xd = p.xi * d
    return xd + 0.5 * (1.0 + np.tanh(p.kappa * (xd - p.mu))) * (p.mu - xd)


def aehr_edges(d: np.ndarray, params: AdjustParams | None = None) -> np.ndarray:
    """AEHR edge lengths δ, normalised, (4,), in the reading's units (full or half edges),
    from the normalised distances ``d`` (eq. 14).

    ``δ = hstf(d)`` (eq. 15), floored at ``edge_floor``; with ``floor_excludes_last`` the floored
    edge on the joint of the largest ``d_r`` is capped (never below eq. 15's δ_r) at ``d_r``
    under the ``"full"`` reading (half-width d_r / 2) and at ``ξ d_r`` under ``"half"``, so the
    last visited subgoal, ``d_r`` away from the target along that joint, is outside the box.
    """
    p = params if params is not None else AdjustParams()
    d = np.asarray(d, dtype=float)
    delta = hstf(d, p.hstf)
    edges = np.maximum(delta, p.edge_floor)
    if p.floor_excludes_last and p.edge_floor > 0.0:
        r = int(np.argmax(d))
        if d[r] > 0.0:
            cap = float(d[r]) if p.edge_reading == "full" else p.hstf.xi * float(d[r])
            edges[r] = max(float(delta[r]), min(float(edges[r]), cap))
    return edges


def aehr_half_widths(d: np.ndarray, params: AdjustParams | None = None) -> np.ndarray:
    """Half-widths of the AEHR along each joint, normalised, (4,): δ / 2 under the ``"full"``
    reading, δ under ``"half"`` (:func:`aehr_edges`)."""
    p = params if params is not None else AdjustParams()
    edges = aehr_edges(d, p)
    return 0.5 * edges if p.edge_reading == "full" else edges


def aehr_box(
    target: np.ndarray, last: np.ndarray, params: AdjustParams | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The AEHR Ω ∩ Δ around ``target`` (rad, (4,)), sized by HSTF from ``last`` (rad, (4,)).

    Returns:
        (lo, hi), each (4,) rad: ``G ± h · range`` with h the half-widths of
        :func:`aehr_half_widths`, clipped to the joint limits (eq. 17's Ω ∩ Δ).
    """
    p = params if params is not None else AdjustParams()
    rng = p.joints.range_array
    target = np.asarray(target, dtype=float)
    half = aehr_half_widths(normalized_distance(last, target, p.joints), p) * rng
    lo = np.maximum(target - half, p.joints.lower_array)
    hi = np.minimum(target + half, p.joints.upper_array)
    return lo, hi


def in_box(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """True if ``lo ≤ q ≤ hi`` on every joint (closed box)."""
    return bool(np.all(q >= lo) and np.all(q <= hi))
