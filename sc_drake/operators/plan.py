"""Task plan of one trenching + truck-loading cycle, as goals derived from what the operator sees.

The paper's task (§VI-A): "the operator moves the excavator arm to the top of the trench,
followed by a scooping and lifting motion to pick up a bucket of sand; then, the operator
moves the bucket to the top of the container and dumps the sand into it". One cycle here is the
sequence :data:`PHASES`:

``position``       over the trench: cutting edge a little above the surface at the far end of
                   the dig line, bucket open (teeth down);
``insert``         the cutting edge into the soil, ``penetration`` below the surface it sees;
``scoop``          curl the bucket while pulling the stick in, ending at the near end of the dig
                   line at cut depth, bucket curled so that it holds soil;
``lift``           raise the curled bucket clear of the truck's walls;
``swing_to_truck`` swing over the truck bed, bucket still curled;
``dump``           open the bucket (only the bucket lever: the arm stays where it is);
``swing_back``     swing back over the trench, arm raised, ready for the next cycle.

Each goal is a bucket pose (swing, cutting-edge radius and height, bucket pitch), turned into a
joint-space target with :func:`sc_drake.operators.ik.solve_bucket_pose`. The dig goals follow
the *current* terrain: the operator looks at the surface at its dig points (through a
:class:`TerrainView`) when it starts the phase, so that the cut goes deeper as the trench
deepens. The dump goal lies over the truck bed (``SiteLayout.truck_*``). A skill's imprecision
(:class:`~sc_drake.operators.params.SkillParams` ``target_*_noise``,
``depth_perception_noise``) perturbs where it aims.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from sc_drake.machine.checks import (
    FINITE,
    POSITIVE,
    check,
    check_limits,
    check_vector,
    require_positive,
)
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry, forward_kinematics
from sc_drake.machine.site import DEFAULT_SITE, SiteLayout
from sc_drake.operators.ik import solve_bucket_pose
from sc_drake.operators.params import SkillParams

#: Phases of one cycle, in order.
PHASES: tuple[str, ...] = (
    "position",
    "insert",
    "scoop",
    "lift",
    "swing_to_truck",
    "dump",
    "swing_back",
)
#: Phases whose goals follow the terrain.
DIG_PHASES: tuple[str, ...] = ("position", "insert", "scoop")


@runtime_checkable
class TerrainView(Protocol):
    """What the operator sees of the soil (duck-typed; the soil model provides one).

    Attributes:
        xs: grid x coordinates, shape (nx,), m.
        ys: grid y coordinates, shape (ny,), m.
        heights: surface heights, shape (nx, ny), m (read-only).
    """

    xs: np.ndarray
    ys: np.ndarray
    heights: np.ndarray

    def height_at(self, x: float, y: float) -> float:
        """Surface height at world (x, y), m."""
        ...


class FlatTerrain:
    """A flat surface at one height over the site's heightmap extent (default view).

    Args:
        height: surface height, m.
        site: gives the extent of the grid (``map_x``, ``map_y``).
        cell: grid spacing, m.
    """

    def __init__(
        self, height: float = 0.0, site: SiteLayout = DEFAULT_SITE, cell: float = 0.01
    ) -> None:
        check("height", height, FINITE)
        check("cell", cell, POSITIVE)
        self.height = float(height)
        self.xs = np.arange(site.map_x[0], site.map_x[1] + 0.5 * cell, cell)
        self.ys = np.arange(site.map_y[0], site.map_y[1] + 0.5 * cell, cell)
        self.heights = np.full((self.xs.size, self.ys.size), self.height)
        self.heights.setflags(write=False)

    def height_at(self, x: float, y: float) -> float:
        """Surface height at (x, y), m (the same everywhere)."""
        return self.height


@dataclass(frozen=True)
class TaskParams:
    """Where and how the operator digs and dumps (m, rad; world frame of :mod:`site`).

    Attributes:
        dig_x_far: forward position of the insertion point on the dig line (trench far end).
        dig_x_near: forward position where the scoop ends (trench near end).
        dig_y: lateral position of the dig line.
        position_clearance: height of the cutting edge above the seen surface when positioned.
        position_pitch: bucket pitch when positioned over the trench (teeth down, open).
        insert_pitch: bucket pitch at insertion.
        scoop_pitch: bucket pitch at the end of the scoop (curled: holds soil).
        carry_pitch: bucket pitch while lifting and swinging (still holds soil).
        lift_clearance: height of the cutting edge above the truck's wall tops while carrying.
        lift_radius: cutting-edge radius at the end of the lift (over the trench's near end).
        dump_radius: cutting-edge radius over the truck (the swing points at the bed centre).
        dump_pitch: bucket pitch when dumping (opening faces down: soil pours out).
        return_radius: cutting-edge radius when swung back over the trench.
        return_height: cutting-edge height when swung back.
        return_pitch: bucket pitch when swung back.
        site: site layout (trench, truck bed).
        geometry: arm geometry used for the inverse kinematics.
    """

    dig_x_far: float = 0.62
    dig_x_near: float = 0.47
    dig_y: float = 0.0
    position_clearance: float = 0.03
    position_pitch: float = -1.3
    insert_pitch: float = -1.4
    scoop_pitch: float = -2.3
    carry_pitch: float = -2.0
    lift_clearance: float = 0.1
    lift_radius: float = 0.47
    dump_radius: float = 0.55
    dump_pitch: float = -0.7
    return_radius: float = 0.55
    return_height: float = 0.15
    return_pitch: float = -1.3
    site: SiteLayout = DEFAULT_SITE
    geometry: ExcavatorGeometry = DEFAULT_GEOMETRY

    def __post_init__(self) -> None:
        s = self.site
        for name in ("dig_x_far", "dig_x_near"):
            x = getattr(self, name)
            if not s.trench_x[0] <= x <= s.trench_x[1]:
                raise ValueError(f"TaskParams.{name} = {x} must lie in the trench {s.trench_x}")
        if not self.dig_x_near < self.dig_x_far:
            raise ValueError(
                f"TaskParams.dig_x_near ({self.dig_x_near}) must be < dig_x_far ({self.dig_x_far})"
            )
        if not s.trench_y[0] <= self.dig_y <= s.trench_y[1]:
            raise ValueError(f"TaskParams.dig_y = {self.dig_y} must lie in the trench {s.trench_y}")
        require_positive(self, "position_clearance", "lift_clearance", "lift_radius", "dump_radius")
        if not np.cos(self.scoop_pitch) < 0 or not np.cos(self.carry_pitch) < 0:
            raise ValueError(
                "TaskParams.scoop_pitch and carry_pitch must hold soil (|pitch| > pi/2), got "
                f"{self.scoop_pitch}, {self.carry_pitch}"
            )
        if not np.cos(self.dump_pitch) > 0:
            raise ValueError(
                f"TaskParams.dump_pitch must pour (|pitch| < pi/2), got {self.dump_pitch}"
            )
        x, y = self.dump_point
        if not s.over_truck(x, y):
            raise ValueError(f"TaskParams.dump_radius puts the dump point {x, y} off the truck bed")

    @property
    def truck_swing(self) -> float:
        """Swing angle pointing at the truck bed centre, rad."""
        cx, cy, _ = self.site.truck_center
        return float(np.arctan2(cy, cx))

    @property
    def dump_point(self) -> tuple[float, float]:
        """World (x, y) of the cutting edge over the truck, m."""
        a = self.truck_swing
        return (self.dump_radius * np.cos(a), self.dump_radius * np.sin(a))

    @property
    def carry_height(self) -> float:
        """Cutting-edge height while carrying: truck wall tops + clearance, m."""
        s = self.site
        return s.truck_bed_z + s.truck_wall_height + self.lift_clearance


def _hold_read_only(owner: object, *names: str) -> None:
    """Replace the array attributes ``names`` of the frozen ``owner`` by read-only float copies."""
    for name in names:
        arr = np.array(getattr(owner, name), dtype=float)
        arr.setflags(write=False)
        object.__setattr__(owner, name, arr)


@dataclass(frozen=True)
class JointLimits:
    """Joint limits the operator respects when it aims.

    Attributes:
        lower, upper: each shape (4,), rad, ``lower < upper`` on every joint (held as read-only
            float copies; default the machine's
            :data:`~sc_drake.machine.cylinders.JOINT_LOWER` and ``JOINT_UPPER``).
    """

    lower: np.ndarray = field(default_factory=lambda: JOINT_LOWER)
    upper: np.ndarray = field(default_factory=lambda: JOINT_UPPER)

    def __post_init__(self) -> None:
        check_limits("JointLimits", self.lower, self.upper)
        _hold_read_only(self, "lower", "upper")


@dataclass(frozen=True)
class PhaseTarget:
    """One goal of the plan, as the operator derived it.

    Attributes:
        phase: phase name (one of :data:`PHASES`).
        q: joint-space target, shape (4,), rad.
        tip: intended cutting-edge position (x, y, z), shape (3,), m.
        pitch: intended bucket pitch, rad.
        surface_z: the surface height the operator perceived at the goal's (x, y), m (NaN for
            goals that do not follow the terrain).
        reachable: whether the goal was inside the arm's reach and joint limits (else ``q`` is
            the nearest pose).
    """

    phase: str
    q: np.ndarray
    tip: np.ndarray
    pitch: float
    surface_z: float
    reachable: bool

    def __post_init__(self) -> None:
        _hold_read_only(self, "q", "tip")


def perceive_surface(view: TerrainView, x: float, y: float, width: float) -> float:
    """Surface height the operator sees at (x, y): the mean over the bucket's width, m.

    Args:
        view: terrain view.
        x, y: world position, m.
        width: bucket width, m; heights are read at ``y - width/3``, ``y``, ``y + width/3``.

    Raises:
        ValueError: if the view returns a non-finite height.
    """
    zs = [float(view.height_at(x, y + dy)) for dy in (-width / 3.0, 0.0, width / 3.0)]
    if not all(np.isfinite(zs)):
        raise ValueError(f"terrain.height_at returned a non-finite height near ({x}, {y}): {zs}")
    return float(np.mean(zs))


def _carry_pitch(skill: SkillParams, task: TaskParams) -> float:
    """Bucket pitch while lifting and carrying, rad: the scoop's (curled) pitch for an operator
    who carries curled (:attr:`SkillParams.carry_curled`), else the task's carry pitch."""
    return task.scoop_pitch if skill.carry_curled else task.carry_pitch


def derive_target(
    phase: str,
    view: TerrainView,
    q_now: np.ndarray,
    skill: SkillParams,
    rng: np.random.Generator,
    task: TaskParams = TaskParams(),
    limits: JointLimits = JointLimits(),
) -> PhaseTarget:
    """The operator's goal for ``phase``, from what it sees now.

    Args:
        phase: one of :data:`PHASES`.
        view: current terrain view (dig goals follow it).
        q_now: the operator's perceived joint positions, shape (4,), rad (the ``dump`` goal keeps
            the arm where it is and opens the bucket).
        skill: operator parameters (aiming and depth-perception errors, cut depth).
        rng: the operator's random generator (draws the aiming errors).
        task: task geometry.
        limits: joint limits the operator respects.

    Returns:
        :class:`PhaseTarget`.
    """
    if phase not in PHASES:
        raise ValueError(f"phase must be one of {PHASES}, got {phase!r}")
    q_now = check_vector("q_now", q_now)
    g = task.geometry
    lower, upper = limits.lower, limits.upper
    d_pos = skill.target_position_noise * rng.standard_normal(2)
    d_pitch = skill.target_pitch_noise * rng.standard_normal()
    d_depth = skill.depth_perception_noise * rng.standard_normal()
    surface = np.nan
    if phase in DIG_PHASES:
        x = (task.dig_x_near if phase == "scoop" else task.dig_x_far) + d_pos[0]
        y = task.dig_y
        surface = perceive_surface(view, x, y, g.bucket_width)
        seen = surface + d_depth
        if phase == "position":
            z, pitch = seen + task.position_clearance, task.position_pitch
        elif phase == "insert":
            z, pitch = seen - skill.penetration + d_pos[1], task.insert_pitch
        else:
            z, pitch = seen - skill.penetration + d_pos[1], task.scoop_pitch
        swing = float(np.arctan2(y, x))
        radius = float(np.hypot(x, y))
    elif phase == "lift":
        swing, radius = 0.0, task.lift_radius + d_pos[0]
        z, pitch = task.carry_height + d_pos[1], _carry_pitch(skill, task)
    elif phase == "swing_to_truck":
        swing, radius = task.truck_swing, task.dump_radius + d_pos[0]
        z, pitch = task.carry_height + d_pos[1], _carry_pitch(skill, task)
    elif phase == "swing_back":
        swing, radius = 0.0, task.return_radius + d_pos[0]
        z, pitch = task.return_height + d_pos[1], task.return_pitch
    else:  # dump: open the bucket where the arm is
        q = q_now.copy()
        pitch = task.dump_pitch + d_pitch
        q[3] = q[1] - q[2] - pitch
        reachable = bool(lower[3] <= q[3] <= upper[3])
        q = np.clip(q, lower, upper)
        pts = forward_kinematics(q, g)
        return PhaseTarget(phase, q, pts.bucket_tip, float(pts.bucket_pitch), np.nan, reachable)
    pitch = pitch + d_pitch
    res = solve_bucket_pose(swing, radius, z, pitch, g, lower, upper)
    tip = np.array([radius * np.cos(swing), radius * np.sin(swing), z])
    return PhaseTarget(phase, res.q, tip, float(pitch), float(surface), res.reachable)
