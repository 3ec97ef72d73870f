"""Layout of the work site: the dig area with its trench, and the truck bed (pure python).

World frame: x forward from the machine, y to its left, z up, origin on the ground at the
swing axis (see :mod:`sc_drake.machine.conventions`). All lengths in m, 1/12 scale.

The trench lies straight ahead of the machine (swing = 0), within the arm's digging reach
(the cutting edge reaches ≈ 0.30–0.80 m forward at ground level); the truck bed lies to the
machine's left (swing ≈ +pi/2), at the height of a 1/12-scale dump truck's bed rim
(≈ 1.5 m full size → 0.125 m).
"""

from __future__ import annotations

from dataclasses import dataclass

from sc_drake.machine.checks import require_nonnegative


@dataclass(frozen=True)
class SiteLayout:
    """Dig area, trench and truck bed geometry, m.

    Attributes:
        map_x: (min, max) forward extent of the soil heightmap.
        map_y: (min, max) lateral extent of the soil heightmap.
        ground_z: height of the undisturbed ground surface.
        trench_x: (min, max) forward extent of the initial trench floor.
        trench_y: (min, max) lateral extent of the initial trench floor.
        trench_depth: initial trench depth below ground_z (a shallow trench).
        truck_x: (min, max) x extent of the truck bed (inside the walls).
        truck_y: (min, max) y extent of the truck bed.
        truck_bed_z: height of the truck bed floor above ground.
        truck_wall_height: height of the bed walls above the floor.
    """

    map_x: tuple[float, float] = (0.25, 0.85)
    map_y: tuple[float, float] = (-0.20, 0.20)
    ground_z: float = 0.0
    trench_x: tuple[float, float] = (0.42, 0.68)
    trench_y: tuple[float, float] = (-0.05, 0.05)
    trench_depth: float = 0.02
    truck_x: tuple[float, float] = (-0.13, 0.13)
    truck_y: tuple[float, float] = (0.46, 0.74)
    truck_bed_z: float = 0.09
    truck_wall_height: float = 0.035

    def __post_init__(self) -> None:
        for name in ("map_x", "map_y", "trench_x", "trench_y", "truck_x", "truck_y"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(
                    f"SiteLayout.{name} must be (min, max) with min < max, got {lo, hi}"
                )
        require_nonnegative(self, "trench_depth")

    @property
    def truck_center(self) -> tuple[float, float, float]:
        """Centre of the truck bed floor, m."""
        return (
            0.5 * (self.truck_x[0] + self.truck_x[1]),
            0.5 * (self.truck_y[0] + self.truck_y[1]),
            self.truck_bed_z,
        )

    def over_truck(self, x: float, y: float) -> bool:
        """Whether the point (x, y) lies over the truck bed (inside its walls)."""
        return self.truck_x[0] <= x <= self.truck_x[1] and self.truck_y[0] <= y <= self.truck_y[1]


DEFAULT_SITE = SiteLayout()
