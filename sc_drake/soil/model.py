"""Heightmap soil that the bucket's cutting edge cuts, carries, spills and dumps (pure numpy).

Not an equation of the paper: the trench model behind its case for subgoal adjustment
(§II-B, Figs. 2, 13, 14). One call of :meth:`Soil.step_edge` (or :meth:`Soil.step` from joint
positions) advances the soil by one control period:

1. **Cut.** The cutting edge is the segment of bucket width ``w`` centred on the edge point
   ``c`` (``bucket_tip`` of the kinematics), along the lateral direction
   ``d = (-sin q_swing, cos q_swing)``. Between the previous pose ``(c0, z0)`` and the current
   one ``(c1, z1)`` it sweeps, in plan, the parallelogram of points ``c0 + t·Δc + s·d``,
   ``t ∈ [0, 1]``, ``|s| <= w/2`` (``d`` the mean of both steps' directions). A cell whose centre
   lies at sweep parameter ``t = ((p - c0)·n) / (Δc·n)`` (``n ⊥ d``) inside that area is cut
   down to the edge height there, ``z0 + t (z1 - z0)`` (not below the rigid floor). The cut
   volume ``c² Σ Δh`` goes into the bucket; if it exceeds the free capacity, every cell's cut
   is scaled by ``free / cut`` (the full bucket rides through the rest). An edge with no
   motion across its own direction (a pure plunge or a swing along the edge) cuts nothing;
   nor does a jump longer than ``max_sweep`` in one step (a teleport, not a motion).
   Cells outside the map are rigid ground: an edge over them cuts nothing there.
2. **Hold, spill, dump.** While the edge is out of the soil (above every cell within
   ``w/2 + c`` of it), a bucket whose opening normal has elevation ``e`` holds at most
   :meth:`SoilParams.holdable_volume` ``(e)``; content above that pours out at
   ``spill_rate``. Below ``dump_angle`` it holds nothing: that is the dump. Poured soil goes
   into the truck when the edge is over the truck bed (:meth:`SiteLayout.over_truck`),
   otherwise onto the ground under the edge, where it lands as a cone lid at repose around
   a stream of radius ``pour_radius`` (:meth:`Soil._pile`); the share of that stream's disc
   outside the map is counted in ``spilled_volume``.
3. **Relax.** While the edge is out of the soil (the bucket body holds the cut faces while it
   is in them), up to ``relax_sweeps`` repose sweeps (:func:`heightmap.relax`) run on the
   region that may be unstable. :meth:`Soil.settle` runs them to completion.

Volume is conserved to rounding: ``ground + bucket + truck + spilled = initial`` (every
transfer subtracts exactly what it adds).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from sc_drake.machine.checks import check_vector
from sc_drake.machine.kinematics import cutting_edge
from sc_drake.soil.heightmap import (
    TerrainView,
    cell_centres,
    initial_heights,
    max_slope_excess,
    relax,
)
from sc_drake.soil.params import SoilParams


@dataclass(frozen=True)
class EdgePose:
    """Pose of the bucket's cutting edge.

    Attributes:
        center: edge centre (x, y, z), shape (3,), m, world frame.
        lateral: unit direction of the edge in plan (dx, dy), shape (2,).
        bucket_pitch: absolute pitch of the bucket line (pivot → edge), rad.
    """

    center: np.ndarray
    lateral: np.ndarray
    bucket_pitch: float


def edge_pose(q: np.ndarray, params: SoilParams | None = None) -> EdgePose:
    """Cutting-edge pose from joint positions (:func:`~sc_drake.machine.kinematics.cutting_edge`).

    Args:
        q: joint positions, shape (4,), rad, joint order swing, boom, stick, bucket.
        params: soil parameters (their ``geometry`` is used); defaults if None.

    Raises:
        ValueError: if ``q`` has the wrong shape or is not finite.
    """
    x, y, z, lx, ly, pitch = _edge_values(q, params)
    return EdgePose(center=np.array([x, y, z]), lateral=np.array([lx, ly]), bucket_pitch=pitch)


def _edge_values(q: np.ndarray, params: SoilParams | None = None) -> tuple[float, ...]:
    """:func:`edge_pose` as floats ``(x, y, z, lateral_x, lateral_y, bucket_pitch)``."""
    pose = check_vector("q (joint pose)", q).tolist()
    x, y, z, c, s, pitch = cutting_edge(pose, (params or _DEFAULT_PARAMS).geometry)
    return x, y, z, -s, c, pitch


_DEFAULT_PARAMS = SoilParams()
#: Source of surface versions, unique across all Soil objects and resets.
_VERSIONS = itertools.count(1)


class Soil:
    """The soil: heightmap, bucket content, truck load and spilled volume.

    Args:
        params: soil parameters.

    Volumes (m³) are read through :attr:`bucket_volume`, :attr:`truck_volume`,
    :attr:`spilled_volume`, :attr:`ground_volume` (above the rigid floor) and
    :attr:`initial_volume`; masses (kg) through the ``*_mass`` properties.
    """

    def __init__(self, params: SoilParams | None = None) -> None:
        self.params = params if params is not None else SoilParams()
        p = self.params
        self._shape = p.grid_shape
        xs, ys = cell_centres(p.site, p.cell_size, self._shape)
        xs.setflags(write=False)
        ys.setflags(write=False)
        self._xs, self._ys = xs, ys
        self._x0 = p.site.map_x[0]
        self._y0 = p.site.map_y[0]
        self._half_w = 0.5 * p.geometry.bucket_width
        self._area = p.cell_area
        self._floor = p.floor_z
        self._max_step = p.max_step
        k = int(math.floor(p.pour_radius / p.cell_size + 1e-9))
        off = np.arange(-k, k + 1) * p.cell_size
        disc = np.hypot(off[:, None], off[None, :]) <= p.pour_radius + 1e-12
        disc.setflags(write=False)
        self._disc, self._disc_k, self._disc_n = disc, k, int(disc.sum())
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self, heights: np.ndarray | None = None) -> None:
        """Restore the initial surface and empty bucket and truck.

        Args:
            heights: optional surface, shape (nx, ny), m, each >= the rigid floor; by
                default the site's ground with its trench at repose
                (:func:`heightmap.initial_heights`). It becomes the new initial volume.

        Raises:
            ValueError: if ``heights`` has the wrong shape, is not finite, or dips below the
                floor.
        """
        p = self.params
        if heights is None:
            h = initial_heights(p.site, self._xs, self._ys, p.repose_angle)
        else:
            h = np.array(heights, dtype=float)
            if h.shape != self._shape:
                raise ValueError(f"heights must have shape {self._shape}, got {h.shape}")
            if not np.isfinite(h).all():
                raise ValueError("heights must be finite")
            if h.min() < self._floor:
                raise ValueError(
                    f"heights must be >= the rigid floor {self._floor} m, got min {h.min()}"
                )
        self._h = h
        self._initial_volume = self._ground_volume()
        self._bucket = 0.0
        self._truck = 0.0
        self._spilled = 0.0
        self._prev: tuple[list[float], list[float]] | None = None
        self._dirty: tuple[int, int, int, int] | None = None
        if max_slope_excess(h, self._max_step) > p.relax_tolerance:
            self._dirty = (0, self._shape[0], 0, self._shape[1])
        self._hmax = float(self._h.max())
        self._in_soil = False
        self._version = next(_VERSIONS)
        self._view: TerrainView | None = None
        self._view_version = -1

    def copy(self) -> Soil:
        """An independent copy: its own heightmap; the parameters, grid coordinates and the
        terrain snapshot (all immutable) are shared."""
        new = object.__new__(Soil)
        new.__dict__.update(self.__dict__)
        new._h = self._h.copy()
        return new

    def __deepcopy__(self, memo: dict) -> Soil:
        return self.copy()

    # --------------------------------------------------------------- readouts
    @property
    def terrain(self) -> TerrainView:
        """Read-only snapshot of the surface, built once per surface :attr:`version` (it holds
        its own copy of the heightmap: later steps do not change it)."""
        if self._view is None or self._view_version != self._version:
            heights = self._h.copy()
            heights.flags.writeable = False
            self._view = TerrainView(
                self._xs, self._ys, heights, self.params.cell_size, self.params.site.ground_z
            )
            self._view_version = self._version
        return self._view

    @property
    def version(self) -> int:
        """Surface version: changes whenever the surface changes, never repeats across soils."""
        return self._version

    def _ground_volume(self) -> float:
        return float(np.sum(self._h - self._floor) * self._area)

    @property
    def ground_volume(self) -> float:
        """Soil in the heightmap above the rigid floor, m³."""
        return self._ground_volume()

    @property
    def initial_volume(self) -> float:
        """Soil in the heightmap at reset, m³."""
        return self._initial_volume

    @property
    def bucket_volume(self) -> float:
        """Soil in the bucket, m³."""
        return self._bucket

    @property
    def truck_volume(self) -> float:
        """Soil delivered into the truck bed, m³."""
        return self._truck

    @property
    def spilled_volume(self) -> float:
        """Soil poured outside the map and not into the truck, m³."""
        return self._spilled

    @property
    def total_volume(self) -> float:
        """ground + bucket + truck + spilled, m³ (equals :attr:`initial_volume`)."""
        return self._ground_volume() + self._bucket + self._truck + self._spilled

    @property
    def volume_error(self) -> float:
        """Relative conservation error ``|total - initial| / initial``."""
        return abs(self.total_volume - self._initial_volume) / self._initial_volume

    @property
    def bucket_mass(self) -> float:
        """Mass of the bucket's content, kg."""
        return self._bucket * self.params.bulk_density

    @property
    def truck_mass(self) -> float:
        """Mass in the truck bed, kg."""
        return self._truck * self.params.bulk_density

    @property
    def spilled_mass(self) -> float:
        """Mass spilled outside the map, kg."""
        return self._spilled * self.params.bulk_density

    @property
    def edge_in_soil(self) -> bool:
        """Whether the edge was below the surrounding surface at the last step."""
        return self._in_soil

    @property
    def settled(self) -> bool:
        """Whether no region is waiting for repose relaxation."""
        return self._dirty is None

    def max_slope_excess(self) -> float:
        """Largest 4-neighbour height difference above tan(repose)·cell, m."""
        return max_slope_excess(self._h, self._max_step)

    # ------------------------------------------------------------------- step
    def step(self, q: np.ndarray, dt: float | None = None) -> None:
        """Advance one control period with the arm at joint positions ``q``.

        Args:
            q: joint positions, shape (4,), rad.
            dt: step length, s (default ``params.time_step``).

        Raises:
            ValueError: if ``q`` is not a finite (4,) vector or ``dt`` is not > 0.
        """
        # step_edge on the pose of edge_pose, whose values are finite for a finite q (so the
        # checks of step_edge are not repeated)
        x, y, z, lx, ly, pitch = _edge_values(q, self.params)
        dt = self.params.time_step if dt is None else float(dt)
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        nd = math.hypot(lx, ly)
        self._advance([x, y, z], [lx / nd, ly / nd], pitch, dt)

    def step_values(self, pose: list[float], dt: float) -> None:
        """:meth:`step` on a checked pose: ``pose`` 4 finite floats (rad, joint order) and
        ``dt`` > 0 s, as a caller that validated them passes them (the same arithmetic, no
        second check)."""
        x, y, z, c, s, pitch = cutting_edge(pose, self.params.geometry)
        nd = math.hypot(-s, c)
        self._advance([x, y, z], [-s / nd, c / nd], pitch, dt)

    def step_edge(
        self,
        center: np.ndarray,
        lateral: np.ndarray,
        bucket_pitch: float,
        dt: float | None = None,
    ) -> None:
        """Advance one period with the cutting edge at the given pose.

        The first call after :meth:`reset` (or after :meth:`lift_off`) only records the pose:
        cutting needs a previous pose to sweep from.

        Args:
            center: edge centre (x, y, z), shape (3,), m.
            lateral: edge direction in plan, shape (2,) (normalised here).
            bucket_pitch: absolute bucket-line pitch, rad.
            dt: step length, s (default ``params.time_step``).

        Raises:
            ValueError: on NaN/inf or wrongly shaped input, a zero ``lateral`` or ``dt <= 0``.
        """
        c = np.array(center, dtype=float)
        d = np.asarray(lateral, dtype=float)
        if c.shape != (3,) or not all(map(math.isfinite, cl := c.tolist())):
            raise ValueError(f"center (edge pose) must be a finite (3,) vector, got {center}")
        if d.shape != (2,) or not all(map(math.isfinite, dl := d.tolist())):
            raise ValueError(f"lateral must be a finite (2,) vector, got {lateral}")
        nd = math.hypot(dl[0], dl[1])
        if nd < 1e-9:
            raise ValueError("lateral must be a non-zero direction")
        pitch = float(bucket_pitch)
        if not math.isfinite(pitch):
            raise ValueError(f"bucket_pitch must be finite, got {bucket_pitch}")
        dt = self.params.time_step if dt is None else float(dt)
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self._advance(cl, [dl[0] / nd, dl[1] / nd], pitch, dt)

    def _advance(self, c: list[float], d: list[float], pitch: float, dt: float) -> None:
        """The step of :meth:`step_edge` on checked input, as plain floats: edge centre ``c``
        (3) m, unit lateral ``d`` (2), pitch rad, dt s."""
        prev = self._prev
        if prev is not None and math.dist(prev[0], c) <= self.params.max_sweep:
            self._cut(prev[0], c, prev[1], d)
        self._prev = (c, d)
        self._in_soil = self._edge_in_soil(c)
        if not self._in_soil:
            self._pour(c, pitch, dt)
            if self._dirty is not None and self.params.relax_sweeps:
                self._relax(self.params.relax_sweeps)

    def lift_off(self) -> None:
        """Forget the previous edge pose (the next step will not sweep from it)."""
        self._prev = None

    def settle(self, max_sweeps: int = 100_000) -> bool:
        """Run repose relaxation until no pair is unstable; True if it converged."""
        if self._dirty is None:
            self._dirty = (0, self._shape[0], 0, self._shape[1])
        done = 0
        while self._dirty is not None and done < max_sweeps:
            n = min(8, max_sweeps - done)
            self._relax(n)
            done += n
        return self._dirty is None

    # -------------------------------------------------------------- internals
    def _index_box(self, xmin: float, xmax: float, ymin: float, ymax: float) -> tuple:
        c = self.params.cell_size
        nx, ny = self._shape
        i0 = max(int(math.floor((xmin - self._x0) / c - 0.5)), 0)
        i1 = min(int(math.floor((xmax - self._x0) / c - 0.5)) + 2, nx)
        j0 = max(int(math.floor((ymin - self._y0) / c - 0.5)), 0)
        j1 = min(int(math.floor((ymax - self._y0) / c - 0.5)) + 2, ny)
        return i0, i1, j0, j1

    def _mark(self, box: tuple[int, int, int, int]) -> None:
        self._version = next(_VERSIONS)
        if self._dirty is None:
            self._dirty = box
        else:
            a = self._dirty
            self._dirty = (
                min(a[0], box[0]),
                max(a[1], box[1]),
                min(a[2], box[2]),
                max(a[3], box[3]),
            )

    def _cut(self, c0: list[float], c1: list[float], d0: list[float], d1: list[float]) -> float:
        """Cut the cells swept by the edge from c0 to c1 (3 floats each, m; unit laterals d0,
        d1, 2 floats each); returns the volume taken, m³. The plan geometry is in plain floats
        (the 2-vector dot products in numpy's order), the cells' in numpy."""
        free = self.params.capacity - self._bucket
        z0, z1 = c0[2], c1[2]
        if free <= 0.0 or min(z0, z1) >= self._hmax:
            return 0.0
        dx, dy = d0[0] + d1[0], d0[1] + d1[1]
        nd = math.hypot(dx, dy)
        dx, dy = dx / nd, dy / nd
        nx, ny = dy, -dx
        dcx, dcy = c1[0] - c0[0], c1[1] - c0[1]
        m = dcx * nx + dcy * ny
        if abs(m) < 1e-12:
            return 0.0
        lat = dcx * dx + dcy * dy
        hw = self._half_w
        ex = abs(dx) * hw
        ey = abs(dy) * hw
        xmin = min(c0[0], c1[0]) - ex
        xmax = max(c0[0], c1[0]) + ex
        ymin = min(c0[1], c1[1]) - ey
        ymax = max(c0[1], c1[1]) + ey
        i0, i1, j0, j1 = self._index_box(xmin, xmax, ymin, ymax)
        if i0 >= i1 or j0 >= j1:
            return 0.0
        px = self._xs[i0:i1, None] - c0[0]
        py = self._ys[None, j0:j1] - c0[1]
        t = (px * (nx / m)) + (py * (ny / m))
        s = px * dx + py * dy - t * lat
        inside = (t >= 0.0) & (t <= 1.0) & (np.abs(s) <= hw)
        zc = np.maximum(z0 + t * (z1 - z0), self._floor)
        w = self._h[i0:i1, j0:j1]
        cut = w - zc
        np.maximum(cut, 0.0, out=cut)
        cut *= inside
        total = float(cut.sum()) * self._area
        if total <= 0.0:
            return 0.0
        if total > free:
            cut *= free / total
            total = float(cut.sum()) * self._area
        w = self._h[i0:i1, j0:j1]
        w -= cut
        self._bucket += total
        self._mark((i0, i1, j0, j1))
        return total

    def _edge_in_soil(self, c: list[float]) -> bool:
        ground_z = self.params.site.ground_z
        if c[2] >= self._hmax and c[2] >= ground_z:  # above every cell and the ground around
            return False
        r = self._half_w + self.params.cell_size
        i0, i1, j0, j1 = self._index_box(c[0] - r, c[0] + r, c[1] - r, c[1] + r)
        if i0 >= i1 or j0 >= j1:
            return bool(c[2] < ground_z)
        return bool(c[2] < self._h[i0:i1, j0:j1].max())

    def _pour(self, c: list[float], pitch: float, dt: float) -> None:
        if self._bucket <= 0.0:
            return
        elevation = math.asin(max(-1.0, min(1.0, -math.cos(pitch))))
        excess = self._bucket - self.params.holdable_volume(elevation)
        if excess <= 0.0:
            return
        out = min(excess, self.params.spill_rate * dt)
        if out >= self._bucket:
            out = self._bucket
            self._bucket = 0.0
        else:
            self._bucket -= out
        self._deposit(out, c[0], c[1])

    def _deposit(self, vol: float, x: float, y: float) -> None:
        """Put ``vol`` (m³) poured at plan point (x, y) into the truck, ground or spill."""
        site = self.params.site
        if site.over_truck(x, y):
            self._truck += vol
            return
        cs = self.params.cell_size
        nx, ny = self._shape
        ic = int(math.floor((x - self._x0) / cs))
        jc = int(math.floor((y - self._y0) / cs))
        k = self._disc_k
        i0, i1 = max(ic - k, 0), min(ic + k + 1, nx)
        j0, j1 = max(jc - k, 0), min(jc + k + 1, ny)
        n_in = 0
        if i0 < i1 and j0 < j1:
            n_in = int(self._disc[i0 - ic + k : i1 - ic + k, j0 - jc + k : j1 - jc + k].sum())
        if n_in == 0:
            self._spilled += vol
            return
        landed = vol if n_in == self._disc_n else vol * n_in / self._disc_n
        self._spilled += vol - landed
        self._pile(landed, x, y, min(max(ic, 0), nx - 1), min(max(jc, 0), ny - 1))

    def _pile(self, vol: float, x: float, y: float, ic: int, jc: int) -> None:
        """Deposit ``vol`` (m³) as a repose cone lid centred on (x, y).

        The new surface is ``max(h, L - tan(repose) · max(0, r - pour_radius))`` with ``r``
        the distance to (x, y): poured sand runs down until its slopes stand at repose. With
        ``c_i = h_i + tan(repose) · max(0, r_i - pour_radius)`` the added height is
        ``max(0, L - c_i)``, and the level ``L`` is solved exactly from
        ``c² Σ max(0, L - c_i) = vol`` over the sorted ``c_i`` (piecewise linear in ``L``).
        The window grows until the deposit does not reach its edge (or the map's edge, a
        wall).
        """
        nx, ny = self._shape
        q = vol / self._area
        tan_phi = self._max_step / self.params.cell_size
        k = self._disc_k + 8
        while True:
            i0, i1 = max(ic - k, 0), min(ic + k + 1, nx)
            j0, j1 = max(jc - k, 0), min(jc + k + 1, ny)
            w = self._h[i0:i1, j0:j1]
            r = np.hypot(self._xs[i0:i1, None] - x, self._ys[None, j0:j1] - y)
            r -= self.params.pour_radius
            np.maximum(r, 0.0, out=r)
            c = w + tan_phi * r
            srt = np.sort(c, axis=None)
            cum = np.cumsum(srt)
            f = np.arange(1, srt.size + 1) * srt - cum
            n = int(np.searchsorted(f, q, side="right"))
            level = (q + cum[n - 1]) / n
            grow = (
                (i0 > 0 and c[0].min() < level)
                or (i1 < nx and c[-1].min() < level)
                or (j0 > 0 and c[:, 0].min() < level)
                or (j1 < ny and c[:, -1].min() < level)
            )
            if not grow or (i0 == 0 and j0 == 0 and i1 == nx and j1 == ny):
                break
            k *= 2
        add = level - c
        np.maximum(add, 0.0, out=add)
        w = self._h[i0:i1, j0:j1]
        w += add
        self._hmax = max(self._hmax, float(w.max()))
        self._mark((i0, i1, j0, j1))

    def _relax(self, sweeps: int) -> None:
        box, done = relax(self._h, self._dirty, self._max_step, self.params.relax_tolerance, sweeps)
        self._dirty = box
        if done:
            self._version = next(_VERSIONS)
