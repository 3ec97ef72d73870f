"""Parameters of the heightmap soil model (pure python).

The soil model is not part of the paper; it supplies what the paper's case for subgoal
adjustment rests on (§II-B, Figs. 2, 13, 14): a trench that changes shape as dirt is removed,
and a truck whose load is weighed. Figures are 1/12-scale values for sand: rated heaped bucket
capacity ≈ 0.46–0.58 L (the 0.8–1.0 m³ buckets of 20 t machines times s³; rated to SAE J296 /
ISO 7451, a struck volume plus a 1:1 heap), bulk density ≈ 1600 kg/m³ (loose sand), angle of
repose 33°: inside the Caterpillar Performance Handbook's 30–45° for moist sand (dry sand
rests at 20–30°), so the simulated sand is a damp one whose trench walls stand. A curled
bucket holds the rated capacity: a fill factor of 1.0, inside the handbooks' 95–100 % for
fine aggregate (Caterpillar) and about 1.0 for sand. ``dump_angle``, ``full_angle`` and
``spill_rate`` have no published counterpart and are choices.

Bucket orientation is described by the elevation ``e`` of the bucket opening's normal above
horizontal, ``e = asin(-cos(bucket_pitch))`` (see
:func:`~sc_drake.machine.kinematics.bucket_holds_soil`):
``e = +90°`` is a fully curled bucket opening straight up, ``e = 0`` a bucket whose line points
straight down (the digging pose), ``e = -90°`` a bucket opening straight down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sc_drake.machine.checks import require_count, require_nonnegative, require_positive
from sc_drake.machine.conventions import BUCKET_RATED_CAPACITY, SAND_BULK_DENSITY
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry
from sc_drake.machine.site import DEFAULT_SITE, SiteLayout


def _finite(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"SoilParams.{name} must be a finite number, got {value!r}")


@dataclass(frozen=True)
class SoilParams:
    """Parameters of :class:`sc_drake.soil.model.Soil`.

    Attributes:
        cell_size: heightmap cell edge length, m (default 5 mm at 1/12 scale). The grid has
            ``ceil(extent / cell_size)`` cells per axis starting at the map's lower corner.
        capacity: heaped bucket capacity, m³ (0.5 L at 1/12 scale).
        repose_angle: angle of repose of the soil, rad (33°: moist sand, 30–45°).
        dump_angle: opening-normal elevation ``e`` (rad) at or below which the bucket holds
            nothing: its whole content pours out (over the truck bed into the truck, over the
            map onto the ground, elsewhere it is counted as spilled).
        full_angle: opening-normal elevation (rad) at or above which the bucket holds its full
            heaped capacity. Between ``dump_angle`` and ``full_angle`` the volume it can hold
            falls linearly (a tilted bucket loses its heap); the excess spills.
        spill_rate: rate at which content above what the tilted bucket can hold pours out,
            m³/s (2 L/s: a heaped 0.5 L bucket empties in 0.25 s).
        bulk_density: bulk density of the soil, kg/m³, for the mass helpers.
        soil_depth: thickness of the diggable layer below ``site.ground_z``, m; the edge
            cannot cut below ``ground_z - soil_depth`` (a rigid floor). Volumes are measured
            from that floor.
        time_step: default step of the soil update (the control period), s.
        max_sweep: longest edge displacement in one step that cuts, m; a longer jump is a
            teleport (e.g. a reset of the arm's pose) and cuts nothing.
        relax_sweeps: repose-relaxation sweeps run per step while soil is unstable, >= 0.
        relax_tolerance: slope excess (height, m) below which a neighbour pair counts as
            relaxed.
        pour_radius: radius of the disc of cells, centred under the cutting edge, over which
            content poured onto the ground is spread, m (0 for the single cell under it).
        site: dig area, trench and truck bed layout.
        geometry: arm geometry (bucket width = cutting-edge length; link lengths for the
            joint-pose entry point).
    """

    cell_size: float = 0.005
    capacity: float = BUCKET_RATED_CAPACITY
    repose_angle: float = math.radians(33.0)
    dump_angle: float = -0.35
    full_angle: float = 0.6
    spill_rate: float = 2.0e-3
    bulk_density: float = SAND_BULK_DENSITY
    soil_depth: float = 0.3
    time_step: float = 0.01
    max_sweep: float = 0.05
    relax_sweeps: int = 4
    relax_tolerance: float = 5.0e-5
    pour_radius: float = 0.02
    site: SiteLayout = field(default=DEFAULT_SITE)
    geometry: ExcavatorGeometry = field(default=DEFAULT_GEOMETRY)

    def __post_init__(self) -> None:
        for name in ("repose_angle", "dump_angle", "full_angle", "soil_depth"):
            _finite(name, getattr(self, name))
        require_positive(
            self,
            "cell_size",
            "capacity",
            "spill_rate",
            "bulk_density",
            "time_step",
            "max_sweep",
            "relax_tolerance",
        )
        require_nonnegative(self, "pour_radius")
        if not 0.0 < self.repose_angle < 0.5 * math.pi:
            raise ValueError(
                f"SoilParams.repose_angle must lie in (0, pi/2) rad, got {self.repose_angle}"
            )
        half = 0.5 * math.pi
        if not -half <= self.dump_angle < self.full_angle <= half:
            raise ValueError(
                "SoilParams needs -pi/2 <= dump_angle < full_angle <= pi/2 rad, got "
                f"dump_angle={self.dump_angle}, full_angle={self.full_angle}"
            )
        if not self.soil_depth > self.site.trench_depth:
            raise ValueError(
                f"SoilParams.soil_depth ({self.soil_depth} m) must exceed the initial trench "
                f"depth ({self.site.trench_depth} m)"
            )
        require_count(self, "relax_sweeps", minimum=0)
        nx, ny = self.grid_shape
        if nx < 2 or ny < 2:
            raise ValueError(
                f"SoilParams.cell_size {self.cell_size} m gives a {nx}x{ny} grid over the map; "
                "need at least 2 cells per axis"
            )

    @property
    def grid_shape(self) -> tuple[int, int]:
        """Number of cells (nx, ny) covering the map extents."""
        lx = self.site.map_x[1] - self.site.map_x[0]
        ly = self.site.map_y[1] - self.site.map_y[0]
        return (
            int(math.ceil(lx / self.cell_size - 1e-9)),
            int(math.ceil(ly / self.cell_size - 1e-9)),
        )

    @property
    def cell_area(self) -> float:
        """Area of one cell, m²."""
        return self.cell_size * self.cell_size

    @property
    def floor_z(self) -> float:
        """Height of the rigid floor below the diggable layer, m."""
        return self.site.ground_z - self.soil_depth

    @property
    def max_step(self) -> float:
        """Largest stable height difference between 4-neighbour cells, m (tan(repose)·cell)."""
        return math.tan(self.repose_angle) * self.cell_size

    def holdable_volume(self, elevation: float) -> float:
        """Volume the bucket can hold with its opening normal at ``elevation`` (rad), m³.

        ``capacity · clip((e - dump_angle) / (full_angle - dump_angle), 0, 1)``.
        """
        frac = (elevation - self.dump_angle) / (self.full_angle - self.dump_angle)
        return self.capacity * min(1.0, max(0.0, frac))
