"""Tests of sc_drake.soil.heightmap: terrain view, initial trench, repose relaxation."""

import math

import numpy as np
import pytest

from sc_drake.machine.site import DEFAULT_SITE
from sc_drake.soil.heightmap import (
    TerrainView,
    cell_centres,
    initial_heights,
    max_slope_excess,
    relax,
)


def _view(h, cell=0.01, x0=0.0, y0=0.0, ground=0.0):
    xs = x0 + (np.arange(h.shape[0]) + 0.5) * cell
    ys = y0 + (np.arange(h.shape[1]) + 0.5) * cell
    h = np.array(h, dtype=float)
    for a in (xs, ys, h):
        a.setflags(write=False)
    return TerrainView(xs, ys, h, cell, ground)


def test_view_arrays_are_read_only():
    """A TerrainView's heights cannot be written, and writable arrays are refused."""
    v = _view(np.zeros((3, 4)))
    with pytest.raises(ValueError):
        v.heights[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        TerrainView(np.arange(3.0), np.arange(4.0), np.zeros((3, 4)), 1.0, 0.0)


def test_view_shape_mismatch_raises():
    """heights whose shape differs from (len(xs), len(ys)) raises."""
    xs, ys, h = np.arange(3.0), np.arange(4.0), np.zeros((4, 3))
    for a in (xs, ys, h):
        a.setflags(write=False)
    with pytest.raises(ValueError, match="shape"):
        TerrainView(xs, ys, h, 1.0, 0.0)


def test_height_at_centres_midpoints_and_outside():
    """height_at: exact at centres, bilinear mean between them, ground_z outside the map."""
    h = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])
    v = _view(h, cell=0.1, ground=-7.0)
    assert v.extent == pytest.approx((0.0, 0.2, 0.0, 0.3))
    assert v.height_at(0.05, 0.15) == pytest.approx(1.0)
    assert v.height_at(0.15, 0.25) == pytest.approx(5.0)
    # centre of the four cells (0,0),(1,0),(0,1),(1,1): mean of 0, 3, 1, 4
    assert v.height_at(0.10, 0.10) == pytest.approx(2.0)
    # a quarter of the way from (0,1) to (1,1) in x: 1 + 0.25 * 3
    assert v.height_at(0.075, 0.15) == pytest.approx(1.75)
    # outer half cell: nearest centre row
    assert v.height_at(0.01, 0.15) == pytest.approx(1.0)
    out = v.height_at(np.array([-0.01, 0.5, 0.1]), np.array([0.1, 0.1, 0.31]))
    assert np.allclose(out, -7.0)
    assert v.height_at(np.array([[0.05], [0.15]]), np.array([0.05, 0.25])).shape == (2, 2)


def test_height_at_nan_raises():
    """A NaN query point raises a ValueError."""
    v = _view(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="NaN"):
        v.height_at(float("nan"), 0.0)


def test_initial_trench_floor_ground_and_wall_slope():
    """Initial surface: floor at -depth in the trench, ground far away, walls at tan(repose)."""
    cell = 0.005
    site = DEFAULT_SITE
    shape = (120, 80)
    xs, ys = cell_centres(site, cell, shape)
    phi = math.radians(33.0)
    h = initial_heights(site, xs, ys, phi)
    i = np.argmin(abs(xs - 0.55))
    j = np.argmin(abs(ys - 0.0))
    assert h[i, j] == pytest.approx(site.ground_z - site.trench_depth)
    assert h[0, 0] == pytest.approx(site.ground_z)
    # a centre 0.0125 m beyond the trench's +y side, at mid length: by hand
    j2 = np.argmin(abs(ys - (site.trench_y[1] + 0.0125)))
    expected = -site.trench_depth + math.tan(phi) * (ys[j2] - site.trench_y[1])
    assert h[i, j2] == pytest.approx(expected)
    assert max_slope_excess(h, math.tan(phi) * cell) <= 1e-15


def _reference_sweep(h, s):
    """One relaxation sweep written pair by pair (the docstring's rule, slow reference)."""
    h = h.copy()
    m, n = h.shape
    for start in (0, 1):
        for i in range(start, m - 1, 2):
            for j in range(n):
                d = h[i, j] - h[i + 1, j]
                if abs(d) > s:
                    t = 0.5 * (abs(d) - s) * math.copysign(1.0, d)
                    h[i, j] -= t
                    h[i + 1, j] += t
    for start in (0, 1):
        for j in range(start, n - 1, 2):
            for i in range(m):
                d = h[i, j] - h[i, j + 1]
                if abs(d) > s:
                    t = 0.5 * (abs(d) - s) * math.copysign(1.0, d)
                    h[i, j] -= t
                    h[i, j + 1] += t
    return h


def test_relax_sweep_matches_pairwise_reference():
    """One vectorized sweep equals the pair-by-pair reference sweep (random rough grid)."""
    rng = np.random.default_rng(4)
    h = rng.uniform(0.0, 0.05, size=(9, 7))
    s = 0.003
    ref = _reference_sweep(h, s)
    out = h.copy()
    box, done = relax(out, (0, 9, 0, 7), s, 1e-9, 1)
    assert done == 1 and box == (0, 9, 0, 7)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-15)


def test_relax_two_cells_by_hand():
    """Two cells 10 mm apart with a 3 mm stable step each move 3.5 mm: ends 3 mm apart."""
    h = np.array([[0.010], [0.0]])
    relax(h, (0, 2, 0, 1), 0.003, 1e-9, 1)
    assert h[:, 0] == pytest.approx([0.0065, 0.0035])


def test_relax_spike_conserves_volume_and_reaches_repose():
    """A tall column relaxes to slopes within tolerance of repose, volume conserved to 1e-12."""
    h = np.zeros((41, 41))
    h[20, 20] = 0.08
    s, tol = math.tan(math.radians(33)) * 0.005, 1e-6
    v0 = h.sum()
    box = (20, 21, 20, 21)
    total = 0
    while box is not None and total < 100_000:
        box, done = relax(h, box, s, tol, 8)
        total += done
    assert box is None
    assert abs(h.sum() - v0) <= 1e-12 * v0
    assert max_slope_excess(h, s) <= tol
    assert h.max() < 0.08 / 10  # it has spread into a cone


def test_relax_border_is_a_wall():
    """A step against the grid border keeps all its volume inside the grid."""
    h = np.zeros((10, 10))
    h[0, :] = 0.05
    v0 = h.sum()
    box = (0, 1, 0, 10)
    while box is not None:
        box, _ = relax(h, box, 0.003, 1e-7, 4)
    assert h.sum() == pytest.approx(v0, rel=1e-13)
    assert max_slope_excess(h, 0.003) <= 1e-7


def test_relax_stable_region_returns_none():
    """A region with no unstable pair is reported relaxed after zero sweeps."""
    h = np.zeros((5, 5))
    assert relax(h, (0, 5, 0, 5), 0.003, 1e-6, 3) == (None, 0)
