"""Scripted open-loop dig-and-dump cycles for exercising the soil model (pure numpy).

Not from the paper: a test and benchmark driver. It builds joint-space waypoints with the
arm's planar inverse kinematics (:func:`planar_ik`), then samples a piecewise-linear joint
trajectory whose segments run each joint at no more than a fraction of its nominal
full-command rate (:data:`~sc_drake.machine.conventions.NOMINAL_RATES`).

A cycle: start above the trench's far end with the bucket open, penetrate to the dig height,
drag the edge toward the machine while curling, curl out of the cut, lift, swing to the truck
(swing ≈ +pi/2), open the bucket over the bed and wait while it pours, close, swing back.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import POSITIVE, check, check_count
from sc_drake.machine.conventions import NOMINAL_RATES
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry, arm_inverse
from sc_drake.soil.heightmap import TerrainView
from sc_drake.soil.model import Soil


def planar_ik(
    r: float, z: float, pitch: float, geometry: ExcavatorGeometry = DEFAULT_GEOMETRY
) -> np.ndarray:
    """Boom, stick and bucket angles that put the edge at (r, z) with bucket pitch ``pitch``.

    :func:`~sc_drake.machine.kinematics.arm_inverse` (stick folded in, ``q_stick > 0``),
    refusing a point out of the boom-stick reach.

    Args:
        r: edge distance from the swing axis in the arm plane, m.
        z: edge height, m.
        pitch: absolute bucket-line pitch, rad.
        geometry: arm geometry.

    Returns:
        (q_boom, q_stick, q_bucket), shape (3,), rad.

    Raises:
        ValueError: if the point is out of the boom-stick reach or not finite.
    """
    if not all(math.isfinite(v) for v in (r, z, pitch)):
        raise ValueError(f"planar_ik: r, z, pitch must be finite, got {(r, z, pitch)}")
    q_boom, q_stick, q_bucket, in_reach = arm_inverse(r, z, pitch, geometry)
    if not in_reach:
        raise ValueError(f"planar_ik: edge ({r}, {z}) with pitch {pitch} is out of reach")
    return np.array([q_boom, q_stick, q_bucket])


def edge_q(swing: float, r: float, z: float, pitch: float) -> np.ndarray:
    """Joint vector (4,) for the edge at (r, z, pitch) in the arm plane at ``swing``, rad."""
    return np.concatenate([[swing], planar_ik(r, z, pitch)])


@dataclass(frozen=True)
class DigCycle:
    """Geometry and timing of the scripted cycle (m, rad, s).

    Attributes:
        r_start: edge radius where the dig starts (far end of the cut).
        r_end: edge radius where the drag ends (near end).
        cut_depth: depth of the drag below :func:`surface_reference` for cycles that set
            their drag height from the mean surface.
        drag_points: IK waypoints along the straight drag.
        pitch_start, pitch_end: bucket pitch at start and end of the drag.
        curl_pitch: bucket pitch when curled (carrying).
        curl_rise: rise of the edge while curling out of the cut.
        lift_r, lift_z: edge position while carrying.
        truck_swing: swing angle of the truck.
        carry_r, carry_pitch: edge radius and bucket pitch reached over the truck bed
            (still holding: opening elevation above ``full_angle``) before opening.
        dump_r, dump_z, dump_pitch: edge pose while dumping.
        dump_wait: time spent with the bucket open over the truck.
        hover_z: edge height (world z) over the dig start where a cycle begins and ends.
        rate_fraction: fraction of the nominal joint rates used by every segment.
    """

    r_start: float = 0.65
    r_end: float = 0.50
    cut_depth: float = 0.025
    drag_points: int = 8
    pitch_start: float = -1.25
    pitch_end: float = -1.9
    curl_pitch: float = -2.5
    curl_rise: float = 0.02
    lift_r: float = 0.45
    lift_z: float = 0.18
    truck_swing: float = 0.5 * math.pi
    carry_r: float = 0.52
    carry_pitch: float = -2.2
    dump_r: float = 0.60
    dump_z: float = 0.20
    dump_pitch: float = -0.25
    dump_wait: float = 0.6
    hover_z: float = 0.08
    rate_fraction: float = 0.8

    def __post_init__(self) -> None:
        if not self.r_end < self.r_start:
            raise ValueError("DigCycle needs r_end < r_start")
        if not self.drag_points >= 2:
            raise ValueError("DigCycle.drag_points must be >= 2")
        if not 0.0 < self.rate_fraction <= 1.0:
            raise ValueError("DigCycle.rate_fraction must lie in (0, 1]")


def surface_reference(terrain: TerrainView, cycle: DigCycle = DigCycle()) -> float:
    """Mean surface height along the cycle's drag line (y = 0, r_end..r_start), m."""
    r = np.linspace(cycle.r_end, cycle.r_start, 31)
    return float(np.mean(terrain.height_at(r, np.zeros_like(r))))


def swept_volume_estimate(
    terrain: TerrainView,
    dig_z: float,
    cycle: DigCycle = DigCycle(),
    width: float = DEFAULT_GEOMETRY.bucket_width,
) -> float:
    """Soil above ``dig_z`` in the drag strip, m³: the swept-volume estimate of a drag.

    ``V = ∫∫ max(0, h(r, s) - dig_z) dr ds`` over ``r ∈ [r_end, r_start]``, ``|s| <= w/2``
    (swing 0, so the strip is ``x = r``, ``y = s``), by the midpoint rule on a grid of about
    2 mm.
    """
    nr = max(4, int(round((cycle.r_start - cycle.r_end) / 0.002)))
    ns = max(4, int(round(width / 0.002)))
    dr = (cycle.r_start - cycle.r_end) / nr
    ds = width / ns
    r = cycle.r_end + (np.arange(nr) + 0.5) * dr
    s = -0.5 * width + (np.arange(ns) + 0.5) * ds
    h = terrain.height_at(r[:, None], s[None, :])
    return float(np.sum(np.maximum(h - dig_z, 0.0)) * dr * ds)


def dig_height_for_volume(
    terrain: TerrainView,
    volume: float,
    cycle: DigCycle = DigCycle(),
    width: float = DEFAULT_GEOMETRY.bucket_width,
    floor_z: float = -0.25,
) -> float:
    """Drag height whose :func:`swept_volume_estimate` equals ``volume`` (m³), by bisection.

    This is the cycle that follows the surface down: its joint poses are recomputed from the
    current terrain so that the drag strip holds the same estimated volume every time.

    Raises:
        ValueError: if ``volume`` is not > 0 or the strip holds less than that above ``floor_z``.
    """
    check("volume", volume, POSITIVE)
    lo, hi = floor_z, float(terrain.heights.max())
    if swept_volume_estimate(terrain, lo, cycle, width) < volume:
        raise ValueError(f"the drag strip holds less than {volume} m³ above z = {floor_z} m")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if swept_volume_estimate(terrain, mid, cycle, width) > volume:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def cycle_waypoints(dig_z: float, cycle: DigCycle = DigCycle()) -> np.ndarray:
    """Joint waypoints of one cycle whose drag runs at height ``dig_z`` (m).

    A fixed-pose cycle uses the same ``dig_z`` every time; a cycle that follows the surface
    down recomputes it from the current terrain (:func:`dig_height_for_volume`, or
    :func:`surface_reference` minus ``cycle.cut_depth``).

    Args:
        dig_z: height of the edge during the drag, m.
        cycle: cycle geometry.

    Returns:
        waypoints, shape (K, 4), rad, each within JOINT_LOWER..JOINT_UPPER.

    Raises:
        ValueError: if a waypoint is out of reach or outside the joint limits.
    """
    c = cycle
    z_dig = dig_z
    pts = [(0.0, c.r_start, c.hover_z, c.pitch_start + 0.25)]
    for k in range(c.drag_points):
        f = k / (c.drag_points - 1)
        r = c.r_start + f * (c.r_end - c.r_start)
        pts.append((0.0, r, z_dig, c.pitch_start + f * (c.pitch_end - c.pitch_start)))
    pts += [
        (0.0, c.r_end - 0.01, z_dig + c.curl_rise, c.curl_pitch),
        (0.0, c.lift_r, c.lift_z, c.curl_pitch),
        (c.truck_swing, c.lift_r, c.lift_z, c.curl_pitch),
        (c.truck_swing, c.carry_r, c.dump_z, c.carry_pitch),
        (c.truck_swing, c.dump_r, c.dump_z, c.dump_pitch),
        (c.truck_swing, c.dump_r, c.dump_z, c.dump_pitch),  # wait while it pours
        (c.truck_swing, c.lift_r, c.lift_z, c.pitch_start + 0.25),
        (0.0, c.r_start, c.hover_z, c.pitch_start + 0.25),
    ]
    q = np.array([edge_q(*p) for p in pts])
    bad = (q < JOINT_LOWER) | (q > JOINT_UPPER)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        raise ValueError(
            f"cycle waypoint {k} {pts[k]} needs joint {j} = {q[k, j]:.3f} rad, outside "
            f"[{JOINT_LOWER[j]:.3f}, {JOINT_UPPER[j]:.3f}]"
        )
    return q


def sample_waypoints(
    waypoints: np.ndarray,
    dt: float,
    rate_fraction: float = 0.8,
    rates: np.ndarray | tuple[float, ...] = NOMINAL_RATES,
    waits: dict[int, float] | None = None,
) -> np.ndarray:
    """Piecewise-linear joint trajectory through the waypoints, sampled every ``dt``.

    Each segment lasts ``max_j |Δq_j| / (rate_fraction · rates_j)`` (at least one sample);
    ``waits[k]`` (s) overrides the duration of the segment ending at waypoint ``k``.

    Returns:
        joint positions, shape (T, 4), rad, starting at ``waypoints[0]``.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    if waypoints.ndim != 2 or waypoints.shape[1] != 4 or len(waypoints) < 2:
        raise ValueError(f"waypoints must have shape (K >= 2, 4), got {waypoints.shape}")
    check("dt", dt, POSITIVE)
    rates = np.asarray(rates, dtype=float)
    waits = waits or {}
    out = [waypoints[:1]]
    for k in range(1, len(waypoints)):
        dq = waypoints[k] - waypoints[k - 1]
        dur = waits.get(k, float(np.max(np.abs(dq) / (rate_fraction * rates))))
        n = max(1, int(math.ceil(dur / dt - 1e-9)))
        f = (np.arange(1, n + 1) / n)[:, None]
        out.append(waypoints[k - 1] + f * dq)
    return np.concatenate(out)


def cycle_trajectory(dig_z: float, dt: float, cycle: DigCycle = DigCycle()) -> np.ndarray:
    """Sampled joint trajectory (T, 4), rad, of one cycle (see :func:`cycle_waypoints`)."""
    q = cycle_waypoints(dig_z, cycle)
    wait_index = len(q) - 3  # the segment that holds the open bucket over the truck
    return sample_waypoints(q, dt, cycle.rate_fraction, waits={wait_index: cycle.dump_wait})


@dataclass(frozen=True)
class CycleRun:
    """Per-cycle figures of :func:`run_cycles` (one entry per cycle).

    Attributes:
        dirt: soil delivered into the truck in each cycle, m³, shape (n,).
        peak_bucket: largest bucket content in each cycle, m³, shape (n,).
        dig_z: drag height used in each cycle, m, shape (n,).
        surface: :func:`surface_reference` after each cycle, m, shape (n,).
        max_volume_error: largest relative conservation error seen at any step.
        steps: number of soil steps run.
    """

    dirt: np.ndarray
    peak_bucket: np.ndarray
    dig_z: np.ndarray
    surface: np.ndarray
    max_volume_error: float
    steps: int


def run_cycles(
    soil: Soil,
    n_cycles: int,
    follow_surface: bool,
    target_volume: float = 4.0e-4,
    cycle: DigCycle = DigCycle(),
    check_volume: bool = True,
    after_cycle: Callable[[int, Soil], None] | None = None,
) -> CycleRun:
    """Run ``n_cycles`` scripted dig-and-dump cycles on ``soil`` (modified in place).

    The first cycle's drag height is :func:`dig_height_for_volume` ``(target_volume)`` of
    the current terrain. With ``follow_surface=False`` every cycle repeats those joint poses
    (the fixed-pose cycle); with ``follow_surface=True`` each cycle recomputes its drag
    height, hence its joint poses, from the terrain at its start.

    Args:
        soil: the soil to dig.
        n_cycles: number of cycles, >= 1.
        follow_surface: whether the poses follow the surface down.
        target_volume: estimated strip volume each drag aims at, m³.
        cycle: cycle geometry.
        check_volume: evaluate the conservation error after every step (slower).
        after_cycle: called as ``after_cycle(k, soil)`` at the end of cycle ``k``.
    """
    check_count("n_cycles", n_cycles)
    dt = soil.params.time_step
    z_fixed = dig_height_for_volume(soil.terrain, target_volume, cycle)
    dirt, peak, zs, surf = [], [], [], []
    max_err, steps = 0.0, 0
    for _ in range(n_cycles):
        z = dig_height_for_volume(soil.terrain, target_volume, cycle) if follow_surface else z_fixed
        truck0 = soil.truck_volume
        top = 0.0
        for q in cycle_trajectory(z, dt, cycle):
            soil.step(q)
            steps += 1
            top = max(top, soil.bucket_volume)
            if check_volume:
                max_err = max(max_err, soil.volume_error)
        dirt.append(soil.truck_volume - truck0)
        peak.append(top)
        zs.append(z)
        surf.append(surface_reference(soil.terrain, cycle))
        if after_cycle is not None:
            after_cycle(len(dirt) - 1, soil)
    return CycleRun(np.array(dirt), np.array(peak), np.array(zs), np.array(surf), max_err, steps)
