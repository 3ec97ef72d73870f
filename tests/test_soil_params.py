"""Tests of sc_drake.soil.params."""

import math

import pytest

from sc_drake.machine.conventions import SAND_BULK_DENSITY
from sc_drake.machine.site import SiteLayout
from sc_drake.soil.params import SoilParams


def test_defaults_are_the_scale_sand_values():
    """Defaults: 5 mm cells, 0.5 L heaped, repose in 30–35°, sand bulk density, 120x80 grid."""
    p = SoilParams()
    assert p.cell_size == 0.005
    assert p.capacity == pytest.approx(0.5e-3)
    assert math.radians(30) <= p.repose_angle <= math.radians(35)
    assert p.bulk_density == SAND_BULK_DENSITY
    assert p.grid_shape == (120, 80)
    assert p.cell_area == pytest.approx(25e-6)
    assert p.max_step == pytest.approx(math.tan(p.repose_angle) * 0.005)
    assert p.floor_z == pytest.approx(-0.3)


@pytest.mark.parametrize("cell", [0.0, -0.005, float("nan"), float("inf")])
def test_bad_cell_size_raises(cell):
    """A cell size that is not a positive finite number raises a ValueError naming it."""
    with pytest.raises(ValueError, match="cell_size"):
        SoilParams(cell_size=cell)


def test_too_coarse_grid_raises():
    """A cell so large that the map has fewer than 2 cells per axis raises."""
    with pytest.raises(ValueError, match="grid"):
        SoilParams(cell_size=0.45)


def test_ceil_grid_covers_the_map():
    """A cell size that does not divide the map still covers it (ceil)."""
    p = SoilParams(cell_size=0.007)
    nx, ny = p.grid_shape
    assert nx == math.ceil(0.6 / 0.007) and ny == math.ceil(0.4 / 0.007)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"capacity": 0.0}, "capacity"),
        ({"repose_angle": 0.0}, "repose_angle"),
        ({"repose_angle": 1.6}, "repose_angle"),
        ({"dump_angle": 0.7, "full_angle": 0.6}, "dump_angle"),
        ({"spill_rate": -1.0}, "spill_rate"),
        ({"bulk_density": 0.0}, "bulk_density"),
        ({"time_step": 0.0}, "time_step"),
        ({"max_sweep": 0.0}, "max_sweep"),
        ({"relax_sweeps": -1}, "relax_sweeps"),
        ({"relax_sweeps": 1.5}, "relax_sweeps"),
        ({"relax_tolerance": 0.0}, "relax_tolerance"),
        ({"pour_radius": -0.01}, "pour_radius"),
        ({"soil_depth": 0.01}, "soil_depth"),
        ({"site": SiteLayout(trench_depth=0.4)}, "soil_depth"),
    ],
)
def test_bad_parameters_raise(kwargs, name):
    """Each invalid parameter raises a ValueError that names it."""
    with pytest.raises(ValueError, match=name):
        SoilParams(**kwargs)


def test_holdable_volume_is_linear_between_dump_and_full():
    """holdable_volume is 0 at/below dump_angle, capacity at/above full_angle, linear between."""
    p = SoilParams(capacity=1e-3, dump_angle=-0.4, full_angle=0.6)
    assert p.holdable_volume(-1.0) == 0.0
    assert p.holdable_volume(-0.4) == 0.0
    assert p.holdable_volume(0.1) == pytest.approx(0.5e-3)  # halfway: (0.1+0.4)/1.0
    assert p.holdable_volume(0.35) == pytest.approx(0.75e-3)
    assert p.holdable_volume(0.6) == pytest.approx(1e-3)
    assert p.holdable_volume(1.5) == pytest.approx(1e-3)
