"""Heightmap grid, read-only terrain view, initial trench and repose relaxation (pure numpy).

Grid: cell ``(i, j)`` covers ``[x0 + i·c, x0 + (i+1)·c] × [y0 + j·c, y0 + (j+1)·c]`` with
``(x0, y0)`` the map's lower corner and ``c`` the cell size; its height ``h[i, j]`` (m) is the
soil surface over the whole cell, so the soil volume above the rigid floor ``z_f`` is
``V = c² · Σ (h - z_f)`` (exact on the grid).

Relaxation (angle of repose φ): a 4-neighbour pair is stable when ``|h_a - h_b| <= tan φ · c``.
An unstable pair exchanges half its excess, ``t = (|Δh| - tan φ · c) / 2``, from the higher to
the lower cell, which makes that pair exactly stable and conserves volume exactly (what one
cell loses the other gains). A sweep visits the pairs in four disjoint sets (x pairs starting at
even and odd rows, then y pairs likewise), so that no cell is in two exchanges at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.site import SiteLayout


@dataclass(frozen=True, eq=False)
class TerrainView:
    """Read-only snapshot of the soil surface.

    Attributes:
        xs: cell-centre x coordinates, shape (nx,), m.
        ys: cell-centre y coordinates, shape (ny,), m.
        heights: surface height of each cell, shape (nx, ny), m (read-only array).
        cell_size: cell edge length, m.
        ground_z: height of the (rigid) ground outside the map, m.
    """

    xs: np.ndarray
    ys: np.ndarray
    heights: np.ndarray
    cell_size: float
    ground_z: float

    def __deepcopy__(self, memo: dict) -> TerrainView:
        return self  # immutable (read-only arrays): a copy is the view itself

    def __copy__(self) -> TerrainView:
        return self

    def __post_init__(self) -> None:
        if self.heights.shape != (self.xs.size, self.ys.size):
            raise ValueError(
                f"heights must have shape (nx, ny) = {(self.xs.size, self.ys.size)}, "
                f"got {self.heights.shape}"
            )
        for arr in (self.xs, self.ys, self.heights):
            if arr.flags.writeable:
                raise ValueError("TerrainView arrays must be read-only")

    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape (nx, ny)."""
        return self.heights.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """Map bounds (x_min, x_max, y_min, y_max), m (cell edges, not centres)."""
        h = 0.5 * self.cell_size
        return (
            float(self.xs[0] - h),
            float(self.xs[-1] + h),
            float(self.ys[0] - h),
            float(self.ys[-1] + h),
        )

    def height_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray | float:
        """Surface height at world points, bilinear between cell centres, m.

        Inside the map's outer half cell the nearest centre row/column is used; outside the
        map the height is ``ground_z``.

        Args:
            x, y: world coordinates, m, broadcastable shapes.

        Returns:
            heights with the broadcast shape (a float for scalar input).

        Raises:
            ValueError: if a coordinate is NaN.
        """
        xa = np.asarray(x, dtype=float)
        ya = np.asarray(y, dtype=float)
        if np.isnan(xa).any() or np.isnan(ya).any():
            raise ValueError("height_at: x and y must not be NaN")
        xa, ya = np.broadcast_arrays(xa, ya)
        x0, x1, y0, y1 = self.extent
        inside = (xa >= x0) & (xa <= x1) & (ya >= y0) & (ya <= y1)
        nx, ny = self.shape
        fx = np.clip((np.where(inside, xa, x0) - self.xs[0]) / self.cell_size, 0.0, nx - 1.0)
        fy = np.clip((np.where(inside, ya, y0) - self.ys[0]) / self.cell_size, 0.0, ny - 1.0)
        i = np.minimum(fx.astype(int), nx - 2)
        j = np.minimum(fy.astype(int), ny - 2)
        tx = fx - i
        ty = fy - j
        h = self.heights
        val = (
            h[i, j] * (1 - tx) * (1 - ty)
            + h[i + 1, j] * tx * (1 - ty)
            + h[i, j + 1] * (1 - tx) * ty
            + h[i + 1, j + 1] * tx * ty
        )
        out = np.where(inside, val, self.ground_z)
        return float(out) if out.ndim == 0 else out

    def max_slope_excess(self, max_step: float) -> float:
        """Largest 4-neighbour height difference above ``max_step`` (m), 0 if none."""
        return max_slope_excess(self.heights, max_step)


def cell_centres(site: SiteLayout, cell_size: float, shape: tuple[int, int]) -> tuple:
    """Cell-centre coordinates (xs (nx,), ys (ny,)), m, of the grid over ``site``'s map."""
    nx, ny = shape
    xs = site.map_x[0] + (np.arange(nx) + 0.5) * cell_size
    ys = site.map_y[0] + (np.arange(ny) + 0.5) * cell_size
    return xs, ys


def initial_heights(
    site: SiteLayout, xs: np.ndarray, ys: np.ndarray, repose_angle: float
) -> np.ndarray:
    """Initial surface: flat ground with a shallow trench whose walls stand at repose.

    The trench floor is the rectangle ``site.trench_x × site.trench_y`` at
    ``ground_z - trench_depth``; around it the surface rises with slope ``tan(repose_angle)``
    along the Euclidean distance ``dist`` to the floor rectangle, up to ``ground_z``:
    ``h = min(ground_z, ground_z - trench_depth + tan(repose) · dist)``. The distance is
    1-Lipschitz, so 4-neighbour differences never exceed ``tan(repose) · cell``.

    Returns:
        heights, shape (nx, ny), m.
    """
    dx = np.maximum(np.maximum(site.trench_x[0] - xs, xs - site.trench_x[1]), 0.0)
    dy = np.maximum(np.maximum(site.trench_y[0] - ys, ys - site.trench_y[1]), 0.0)
    dist = np.hypot(dx[:, None], dy[None, :])
    floor = site.ground_z - site.trench_depth
    return np.minimum(site.ground_z, floor + np.tan(repose_angle) * dist)


def max_slope_excess(h: np.ndarray, max_step: float) -> float:
    """Largest 4-neighbour height difference of ``h`` above ``max_step``, m (0 if none)."""
    ex = np.abs(np.diff(h, axis=0)).max(initial=0.0)
    ey = np.abs(np.diff(h, axis=1)).max(initial=0.0)
    return float(max(ex, ey, max_step) - max_step)


def _pair_pass(a: np.ndarray, b: np.ndarray, s: float) -> None:
    """Exchange half the slope excess between the neighbour views ``a`` and ``b`` in place.

    Signed excess ``e = d - clip(d, -s, s)`` with ``d = a - b``; then ``a -= e/2``,
    ``b += e/2``.
    """
    d = a - b
    c = np.maximum(d, -s)
    np.minimum(c, s, out=c)
    d -= c
    d *= 0.5
    a -= d
    b += d


def _active_box(w: np.ndarray, s: float) -> tuple[int, int, int, int] | None:
    """Bounding box (i0, i1, j0, j1), half-open, of cells in unstable pairs of ``w``."""
    mx = np.abs(w[1:] - w[:-1]) > s
    my = np.abs(w[:, 1:] - w[:, :-1]) > s
    rows_x = mx.any(axis=1)
    cols_y = my.any(axis=0)
    any_x = bool(rows_x.any())
    any_y = bool(cols_y.any())
    if not (any_x or any_y):
        return None
    m, n = w.shape
    i0, i1, j0, j1 = m, 0, n, 0
    if any_x:
        r = np.flatnonzero(rows_x)
        c = np.flatnonzero(mx.any(axis=0))
        i0, i1 = min(i0, r[0]), max(i1, r[-1] + 2)
        j0, j1 = min(j0, c[0]), max(j1, c[-1] + 1)
    if any_y:
        r = np.flatnonzero(my.any(axis=1))
        c = np.flatnonzero(cols_y)
        i0, i1 = min(i0, r[0]), max(i1, r[-1] + 1)
        j0, j1 = min(j0, c[0]), max(j1, c[-1] + 2)
    return int(i0), int(i1), int(j0), int(j1)


def relax(
    h: np.ndarray,
    box: tuple[int, int, int, int] | None,
    max_step: float,
    tolerance: float,
    sweeps: int,
) -> tuple[tuple[int, int, int, int] | None, int]:
    """Run up to ``sweeps`` repose-relaxation sweeps on the region ``box`` of ``h`` in place.

    The call first finds, in the window ``box`` grown by one cell (clipped to the grid), the
    cells that belong to a pair whose height difference exceeds ``max_step + tolerance``; if
    there are none the region is relaxed and the function returns ``(None, 0)``. Otherwise
    it sweeps the bounding box of those cells, grown by one cell per sweep (an exchange can
    make a pair one cell further out unstable). Volume moves only between cells of the grid:
    the map's border is a wall.

    Args:
        h: heights, shape (nx, ny), m, modified in place.
        box: half-open index box (i0, i1, j0, j1) that may hold unstable pairs, or None.
        max_step: stable height difference tan(repose)·cell, m.
        tolerance: slope excess treated as stable, m.
        sweeps: maximum number of sweeps.

    Returns:
        (box that may still be unstable, or None when relaxed; number of sweeps run).
    """
    if box is None or sweeps <= 0:
        return box, 0
    nx, ny = h.shape
    i0, i1, j0, j1 = box
    i0, j0 = max(i0 - 1, 0), max(j0 - 1, 0)
    i1, j1 = min(i1 + 1, nx), min(j1 + 1, ny)
    act = _active_box(h[i0:i1, j0:j1], max_step + tolerance)
    if act is None:
        return None, 0
    a0, a1, b0, b1 = act
    i0, i1, j0, j1 = i0 + a0, i0 + a1, j0 + b0, j0 + b1
    for _ in range(sweeps):
        i0, j0 = max(i0 - 1, 0), max(j0 - 1, 0)
        i1, j1 = min(i1 + 1, nx), min(j1 + 1, ny)
        w = h[i0:i1, j0:j1]
        m, n = w.shape
        for start in (0, 1):
            k = (m - start) // 2
            if k:
                _pair_pass(w[start : start + 2 * k : 2], w[start + 1 : start + 2 * k : 2], max_step)
        for start in (0, 1):
            k = (n - start) // 2
            if k:
                _pair_pass(
                    w[:, start : start + 2 * k : 2], w[:, start + 1 : start + 2 * k : 2], max_step
                )
    return (i0, i1, j0, j1), sweeps
