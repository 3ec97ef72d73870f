"""Meshcat drawing of the soil: the terrain mesh, the bucket's content and the truck's load.

:class:`TerrainVisualizer` is a LeafSystem fed by a
:class:`~sc_drake.systems.soil_system.SoilModel`'s output ports (:func:`add_terrain_visualizer`
adds and connects one); it draws through :class:`TerrainMeshcat`. Paths (under ``prefix``,
default ``/terrain``):

- ``{prefix}/live``: the heightmap as a triangle mesh with per-vertex colours, redrawn by
  :meth:`TerrainMeshcat.draw_live` (the visualizer calls it when the surface version has
  changed, at most every ``mesh_period``).
- ``{prefix}/snap_k``: for recordings. A Meshcat recording keeps transforms and properties,
  not geometry, so each snapshot of the terrain is its own mesh, and its ``visible`` property
  is keyframed: hidden until its time, shown from then until the next snapshot's time. In the
  recording the live mesh is hidden; in the live view the snapshots are hidden.
- ``{prefix}/truck_load/box``: a box filling the truck bed's footprint, its height scaled to
  ``truck_volume / bed area`` (``scale`` property, recorded).
- ``{prefix}/bucket_load/ball``: a sphere of the bucket content's volume
  (radius ``(3 V / 4 pi)^(1/3)``), placed at the bucket's centre (transform, recorded).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, DiagramBuilder, LeafSystem, OutputPort

from sc_drake.machine.checks import NONNEGATIVE, check, check_count, require_positive
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.machine.site import DEFAULT_SITE, SiteLayout
from sc_drake.soil import Soil, SoilParams
from sc_drake.soil.heightmap import TerrainView
from sc_drake.systems.ports import eval_finite

#: Colour of dry sand (RGB in [0, 1]).
SAND = np.array([0.80, 0.65, 0.42])


def terrain_mesh(
    view: TerrainView, stride: int = 1, z_range: tuple[float, float] = (-0.15, 0.05)
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangle mesh of a heightmap: one vertex per (sub-sampled) cell centre.

    Args:
        view: the terrain.
        stride: keep every ``stride``-th cell centre along each axis (and the last one).
        z_range: heights (m) mapped to the darkest and lightest shade of sand.

    Returns:
        vertices (3, N) m, faces (3, M) int32 (two triangles per grid quad), colours (3, N).
    """
    check_count("stride", stride)
    nx, ny = view.shape
    ix = np.unique(np.append(np.arange(0, nx, stride), nx - 1))
    iy = np.unique(np.append(np.arange(0, ny, stride), ny - 1))
    h = view.heights[np.ix_(ix, iy)]
    gx, gy = np.meshgrid(view.xs[ix], view.ys[iy], indexing="ij")
    vertices = np.asfortranarray(np.stack([gx.ravel(), gy.ravel(), h.ravel()]))
    mx, my = ix.size, iy.size
    idx = np.arange(mx * my).reshape(mx, my)
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[:-1, 1:].ravel()
    faces = np.asfortranarray(np.concatenate([np.stack([a, b, c]), np.stack([a, c, d])], axis=1))
    lo, hi = z_range
    shade = 0.45 + 0.55 * np.clip((h.ravel() - lo) / (hi - lo), 0.0, 1.0)
    colors = np.asfortranarray(SAND[:, None] * shade[None, :])
    return vertices, faces.astype(np.int32), colors


class TerrainMeshcat:
    """Draws the soil into a Meshcat scene (see the module docstring for the paths).

    Args:
        meshcat: the Meshcat instance.
        site: site layout (truck bed footprint and height).
        prefix: scene-tree path under which everything is drawn.
        stride: cell sub-sampling of the meshes (2 keeps a quarter of the vertices).
        record: whether calls pass ``time_in_recording`` and snapshots are keyframed (use
            with ``meshcat.StartRecording``).
    """

    def __init__(
        self,
        meshcat: Meshcat,
        site: SiteLayout = DEFAULT_SITE,
        prefix: str = "/terrain",
        stride: int = 2,
        record: bool = False,
    ) -> None:
        if not prefix.startswith("/"):
            raise ValueError(f"prefix must be an absolute Meshcat path, got {prefix!r}")
        self.meshcat = meshcat
        self.site = site
        self.prefix = prefix.rstrip("/")
        self.stride = stride
        self.record = record
        self.snapshots: list[tuple[str, float]] = []
        self._bed_area = (site.truck_x[1] - site.truck_x[0]) * (site.truck_y[1] - site.truck_y[0])
        sand = Rgba(*SAND, 1.0)
        meshcat.SetObject(f"{self.prefix}/truck_load/box", Box(1.0, 1.0, 1.0), sand)
        meshcat.SetObject(f"{self.prefix}/bucket_load/ball", Sphere(1.0), sand)
        self.set_loads(0.0, 0.0, np.zeros(3), time=0.0 if record else None)

    @property
    def live_path(self) -> str:
        """Path of the live terrain mesh."""
        return f"{self.prefix}/live"

    def draw_live(self, view: TerrainView) -> None:
        """Redraw the live terrain mesh from ``view``."""
        v, f, c = terrain_mesh(view, self.stride)
        self.meshcat.SetTriangleColorMesh(self.live_path, v, f, c)

    def add_snapshot(self, view: TerrainView, time: float) -> str:
        """Add a terrain mesh shown in the recording from ``time`` (s) on; returns its path.

        The previous snapshot is hidden from ``time`` on; the live mesh is hidden in the
        recording (and stays visible in the live view); snapshots are hidden in the live view.
        """
        check("time", time, NONNEGATIVE)
        if self.snapshots and time < self.snapshots[-1][1]:
            raise ValueError(f"snapshot times must not decrease: {time} < {self.snapshots[-1][1]}")
        path = f"{self.prefix}/snap_{len(self.snapshots)}"
        v, f, c = terrain_mesh(view, self.stride)
        mc = self.meshcat
        mc.SetTriangleColorMesh(path, v, f, c)
        if not self.snapshots:
            mc.SetProperty(self.live_path, "visible", False, time_in_recording=0.0)
            mc.SetProperty(self.live_path, "visible", True)
        else:
            mc.SetProperty(path, "visible", False, time_in_recording=0.0)
            mc.SetProperty(self.snapshots[-1][0], "visible", False, time_in_recording=time)
        mc.SetProperty(path, "visible", True, time_in_recording=time)
        mc.SetProperty(path, "visible", False)  # live view: the live mesh shows the terrain
        self.snapshots.append((path, time))
        return path

    def set_loads(
        self,
        bucket_volume: float,
        truck_volume: float,
        bucket_center: np.ndarray,
        time: float | None = None,
    ) -> None:
        """Place and scale the bucket-content sphere and the truck-load box.

        Args:
            bucket_volume: soil in the bucket, m³.
            truck_volume: soil in the truck, m³.
            bucket_center: where to draw the bucket content, (3,) m, world frame.
            time: time in the recording, s (used when ``record`` is set).
        """
        t = time if self.record else None
        mc = self.meshcat
        height = max(truck_volume, 0.0) / self._bed_area
        lx = self.site.truck_x[1] - self.site.truck_x[0]
        ly = self.site.truck_y[1] - self.site.truck_y[0]
        cx, cy, cz = self.site.truck_center
        mc.SetTransform(
            f"{self.prefix}/truck_load",
            RigidTransform([cx, cy, cz + 0.5 * height]),
            time_in_recording=t,
        )
        mc.SetProperty(
            f"{self.prefix}/truck_load/box",
            "scale",
            [lx, ly, max(height, 1e-5)],
            time_in_recording=t,
        )
        mc.SetProperty(
            f"{self.prefix}/truck_load", "visible", bool(height > 0.0), time_in_recording=t
        )
        radius = (3.0 * max(bucket_volume, 0.0) / (4.0 * math.pi)) ** (1.0 / 3.0)
        mc.SetTransform(
            f"{self.prefix}/bucket_load",
            RigidTransform(np.asarray(bucket_center, dtype=float)),
            time_in_recording=t,
        )
        mc.SetProperty(
            f"{self.prefix}/bucket_load/ball",
            "scale",
            [max(radius, 1e-5)] * 3,
            time_in_recording=t,
        )
        mc.SetProperty(
            f"{self.prefix}/bucket_load", "visible", bool(bucket_volume > 0.0), time_in_recording=t
        )


@dataclass(frozen=True)
class TerrainPeriods:
    """How often a :class:`TerrainVisualizer` draws, s (each > 0).

    Attributes:
        publish_period: period of the publish event (the loads are placed at each), s.
        mesh_period: minimum time between live mesh redraws, s.
        snapshot_period: minimum time between recorded terrain snapshots, s.
    """

    publish_period: float = 0.05
    mesh_period: float = 0.1
    snapshot_period: float = 1.0

    def __post_init__(self) -> None:
        require_positive(self, "publish_period", "mesh_period", "snapshot_period")


class TerrainVisualizer(LeafSystem):
    """Draws a soil model's terrain and loads into Meshcat from its output ports.

    Input ports:
        ``state`` (8): ``[q (4) rad, v (4) rad/s]``; places the bucket content at the middle
            of the bucket pivot and cutting edge (at the origin while ``q`` is not finite).
        ``terrain`` (abstract :class:`~sc_drake.soil.heightmap.TerrainView`): the surface.
        ``terrain_version`` (1): the surface version (changes whenever the surface does).
        ``bucket_load`` (1), ``truck_load`` (1): soil in the bucket and in the truck, m³.

    A periodic publish event every ``publish_period`` (offset 0) places the loads, redraws the
    live mesh when the version has changed and at least ``mesh_period`` has passed since the
    last redraw and, with ``record``, adds a snapshot when the version has changed since the
    last one and at least ``snapshot_period`` has passed. ``terrain`` is evaluated only for a
    redraw or a snapshot. The throttling bookkeeping (the version and time last drawn) lives on
    the system, as in Drake's own visualizers: the system has no state and changes nothing the
    simulation computes.

    Args:
        meshcat: the Meshcat instance.
        params: the soil's parameters (site layout, arm geometry; default ``SoilParams()``).
        periods: the publish, redraw and snapshot periods (default ``TerrainPeriods()``).
        record: pass the simulation time as ``time_in_recording`` and add keyframed terrain
            snapshots (use with ``meshcat.StartRecording``).
        stride: mesh sub-sampling (cells).
        prefix: scene-tree path under which everything is drawn.
    """

    def __init__(
        self,
        meshcat: Meshcat,
        params: SoilParams | None = None,
        periods: TerrainPeriods = TerrainPeriods(),
        record: bool = False,
        stride: int = 2,
        prefix: str = "/terrain",
    ) -> None:
        super().__init__()
        params = params if params is not None else SoilParams()
        self._geometry = params.geometry
        self.drawing = TerrainMeshcat(meshcat, params.site, prefix, stride=stride, record=record)
        self._mesh_period = periods.mesh_period
        self._snapshot_period = periods.snapshot_period
        self._drawn = (-1, -np.inf)  # (surface version, time) of the last live mesh
        self._snapped = (-1, -np.inf)  # same for the last snapshot
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._terrain_port = self.DeclareAbstractInputPort(
            "terrain", AbstractValue.Make(Soil(params).terrain)
        )
        self._version_port = self.DeclareVectorInputPort("terrain_version", 1)
        self._bucket_port = self.DeclareVectorInputPort("bucket_load", 1)
        self._truck_port = self.DeclareVectorInputPort("truck_load", 1)
        self.DeclarePeriodicPublishEvent(periods.publish_period, 0.0, self._publish)

    @property
    def snapshots(self) -> list[tuple[str, float]]:
        """(path, time s) of each recorded terrain snapshot, in time order."""
        return self.drawing.snapshots

    def _publish(self, context: Context) -> None:
        t = context.get_time()
        q = self._state_port.Eval(context)[:NUM_JOINTS]
        if np.isfinite(q).all():
            pts = forward_kinematics(q, self._geometry)
            centre = 0.5 * (pts.bucket_pivot + pts.bucket_tip)
        else:
            centre = np.zeros(3)
        bucket = float(eval_finite(self, self._bucket_port, context)[0])
        truck = float(eval_finite(self, self._truck_port, context)[0])
        self.drawing.set_loads(bucket, truck, centre, time=t)
        version = int(eval_finite(self, self._version_port, context)[0])
        if version != self._drawn[0] and t - self._drawn[1] >= self._mesh_period - 1e-9:
            self.drawing.draw_live(self._terrain_port.Eval(context))
            self._drawn = (version, t)
        if self.drawing.record and version != self._snapped[0]:
            if t - self._snapped[1] >= self._snapshot_period - 1e-9:
                self.drawing.add_snapshot(self._terrain_port.Eval(context), t)
                self._snapped = (version, t)


def add_terrain_visualizer(
    builder: DiagramBuilder,
    soil: LeafSystem,
    state_port: OutputPort,
    meshcat: Meshcat,
    **kwargs,
) -> TerrainVisualizer:
    """Add a :class:`TerrainVisualizer` of ``soil`` (a ``SoilModel``) to ``builder``.

    Its ``state`` input is connected to ``state_port`` (the machine state the soil reads) and
    its other inputs to the soil's ports of the same names; ``kwargs`` go to the visualizer
    (``params`` is the soil's).
    """
    viz = builder.AddNamedSystem(
        "terrain_visualizer", TerrainVisualizer(meshcat, soil.params, **kwargs)
    )
    builder.Connect(state_port, viz.GetInputPort("state"))
    for name in ("terrain", "terrain_version", "bucket_load", "truck_load"):
        builder.Connect(soil.GetOutputPort(name), viz.GetInputPort(name))
    return viz
