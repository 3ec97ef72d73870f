"""``SoilModel`` LeafSystem: a thin adapter over :class:`sc_drake.soil.Soil`.

Ports (ARCHITECTURE.md §4):

- input ``state`` (8): ``[q (4) rad, v (4) rad/s]`` in joint order; the cutting edge's pose
  is computed from ``q`` (forward kinematics). NaN raises ``ValueError`` naming the port.
- output ``terrain`` (abstract): a :class:`sc_drake.soil.TerrainView` — an immutable
  snapshot (read-only arrays; the soil's own arrays are never handed out).
- output ``bucket_load`` (1): soil in the bucket, m³.
- output ``truck_load`` (1): soil delivered into the truck bed, m³.
- output ``spilled`` (1): soil poured outside the map and not into the truck, m³.
- output ``dirt_mass`` (3): bucket, truck, spilled masses, kg (bulk density
  ``params.bulk_density``).

State: one abstract value holding the :class:`~sc_drake.soil.Soil`, advanced by an
unrestricted periodic update every ``period`` (default the 10 ms control period), and four
discrete groups mirroring its volumes and masses (written with it), which are the vector
output ports. Outputs are computed from that state only — no direct feedthrough from
``state`` — so the soil never closes an algebraic loop.

Meshcat (optional): with a ``meshcat``, a periodic publish event draws the terrain (redrawn
only when it changed, at most every ``mesh_period``), the bucket content and the truck load
(:class:`sc_drake.viz.terrain.TerrainMeshcat`). With ``record=True`` it passes the
simulation time as ``time_in_recording`` and adds a terrain snapshot (``/terrain/snap_k``,
visibility keyframed) every ``snapshot_period`` in which the terrain changed.

No digging resistance is applied to the plant (the issue's optional force is not built).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.systems.framework import LeafSystem

from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.soil import Soil, SoilParams, TerrainView


class SoilModel(LeafSystem):
    """Heightmap soil cut, carried and dumped by the bucket (see the module docstring).

    Args:
        params: soil parameters (default ``SoilParams()``).
        period: update period, s (default ``params.time_step``).
        meshcat: optional Meshcat to draw into.
        publish_period: Meshcat publish period, s.
        mesh_period: minimum time between terrain mesh redraws, s.
        record: keyframe the drawing for a Meshcat recording (see module docstring).
        snapshot_period: minimum time between recorded terrain snapshots, s.
        stride: mesh sub-sampling (cells).

    The Meshcat throttling bookkeeping (last drawn surface version and time) lives on the
    system, as in Drake's own visualizers; everything the outputs depend on is in the context.
    """

    def __init__(
        self,
        params: SoilParams | None = None,
        period: float | None = None,
        meshcat: Meshcat | None = None,
        publish_period: float = 0.05,
        mesh_period: float = 0.1,
        record: bool = False,
        snapshot_period: float = 1.0,
        stride: int = 2,
    ) -> None:
        super().__init__()
        params = params if params is not None else SoilParams()
        self.params = params
        self.period = params.time_step if period is None else float(period)
        if not self.period > 0.0:
            raise ValueError(f"period must be > 0, got {period}")
        for name, val in (
            ("publish_period", publish_period),
            ("mesh_period", mesh_period),
            ("snapshot_period", snapshot_period),
        ):
            if not val > 0.0:
                raise ValueError(f"{name} must be > 0, got {val}")
        soil = Soil(params)
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._soil_index = self.DeclareAbstractState(AbstractValue.Make(soil))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._update)
        # The vector outputs mirror the soil's volumes in discrete groups that the update (and
        # set_heights) writes with the soil, so that they are C++ state output ports (no Python
        # call per evaluation); their values are the soil's at every instant.
        self._groups = tuple(self.DeclareDiscreteState(v) for v in self._readouts(soil))
        ticket = {self.abstract_state_ticket(self._soil_index)}
        initial_view = soil.terrain
        self._terrain_port = self.DeclareAbstractOutputPort(
            "terrain",
            lambda: AbstractValue.Make(initial_view),
            self._calc_terrain,
            prerequisites_of_calc=ticket,
        )
        self._bucket_port = self.DeclareStateOutputPort("bucket_load", self._groups[0])
        self._truck_port = self.DeclareStateOutputPort("truck_load", self._groups[1])
        self._spilled_port = self.DeclareStateOutputPort("spilled", self._groups[2])
        self._mass_port = self.DeclareStateOutputPort("dirt_mass", self._groups[3])
        self.viz = None
        if meshcat is not None:
            from sc_drake.viz.terrain import TerrainMeshcat

            self.viz = TerrainMeshcat(meshcat, params.site, stride=stride, record=record)
            self._mesh_period = mesh_period
            self._snapshot_period = snapshot_period
            self._drawn = (-1, -np.inf)  # (soil version, time) of the last live mesh
            self._snapped = (-1, -np.inf)  # same for the last snapshot
            self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)

    # ------------------------------------------------------------------ access
    def get_soil(self, context) -> Soil:
        """The soil held in ``context`` (do not modify it; use :meth:`set_heights`)."""
        return context.get_abstract_state(self._soil_index).get_value()

    def set_heights(self, context, heights: np.ndarray | None = None) -> None:
        """Reset the soil in ``context`` to ``heights`` (nx, ny) m, or the default trench."""
        soil = Soil(self.params)
        soil.reset(heights)
        context.SetAbstractState(self._soil_index, soil)
        for group, value in zip(self._groups, self._readouts(soil), strict=True):
            context.SetDiscreteState(group, value)

    @staticmethod
    def _readouts(soil: Soil) -> tuple[list[float], ...]:
        """The vector outputs' values: bucket, truck and spilled volume, the three masses."""
        return (
            [soil.bucket_volume],
            [soil.truck_volume],
            [soil.spilled_volume],
            [soil.bucket_mass, soil.truck_mass, soil.spilled_mass],
        )

    # ----------------------------------------------------------------- update
    def _update(self, context, state) -> None:
        soil = state.get_mutable_abstract_state(self._soil_index).get_value()
        x = self._state_port.Eval(context)
        volumes = (soil.bucket_volume, soil.truck_volume, soil.spilled_volume)
        try:
            soil.step(x[:NUM_JOINTS], dt=self.period)
        except ValueError as err:
            raise ValueError(f"SoilModel input 'state' is invalid: {err}") from err
        # the mirrors (the update's copy of the state holds the values before the step)
        if volumes != (soil.bucket_volume, soil.truck_volume, soil.spilled_volume):
            for group, value in zip(self._groups, self._readouts(soil), strict=True):
                state.get_mutable_discrete_state(group).SetFromVector(value)

    # ---------------------------------------------------------------- outputs
    def _soil(self, context) -> Soil:
        return context.get_abstract_state(self._soil_index).get_value()

    def _calc_terrain(self, context, output: AbstractValue) -> None:
        view: TerrainView = self._soil(context).terrain
        output.set_value(view)

    # ---------------------------------------------------------------- meshcat
    def _publish(self, context) -> None:
        soil = self._soil(context)
        t = context.get_time()
        q = self._state_port.Eval(context)[:NUM_JOINTS]
        if np.isfinite(q).all():
            pts = forward_kinematics(q, self.params.geometry)
            centre = 0.5 * (pts.bucket_pivot + pts.bucket_tip)
        else:
            centre = np.zeros(3)
        self.viz.set_loads(soil.bucket_volume, soil.truck_volume, centre, time=t)
        version = soil.version
        if version != self._drawn[0] and t - self._drawn[1] >= self._mesh_period - 1e-9:
            self.viz.draw_live(soil.terrain)
            self._drawn = (version, t)
        if self.viz.record and version != self._snapped[0]:
            if t - self._snapped[1] >= self._snapshot_period - 1e-9:
                self.viz.add_snapshot(soil.terrain, t)
                self._snapped = (version, t)
