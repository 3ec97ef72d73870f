"""``SoilModel`` LeafSystem: a thin adapter over :class:`sc_drake.soil.Soil`.

Ports:

- input ``state`` (8): ``[q (4) rad, v (4) rad/s]`` in joint order; the cutting edge's pose
  is computed from ``q`` (forward kinematics). NaN raises ``ValueError`` naming the port.
- output ``terrain`` (abstract): a :class:`sc_drake.soil.TerrainView` — an immutable
  snapshot (read-only arrays; the soil's own arrays are never handed out).
- output ``terrain_version`` (1): the surface version (:attr:`sc_drake.soil.Soil.version`), an
  integer that changes whenever the surface changes and never repeats, so a viewer redraws
  ``terrain`` only when it changed.
- output ``bucket_load`` (1): soil in the bucket, m³.
- output ``truck_load`` (1): soil delivered into the truck bed, m³.
- output ``spilled`` (1): soil poured outside the map and not into the truck, m³.
- output ``dirt_mass`` (3): bucket, truck, spilled masses, kg (bulk density
  ``params.bulk_density``).

State: one abstract value holding the :class:`~sc_drake.soil.Soil`, advanced by an
unrestricted periodic update every ``period`` (default ``params.time_step``), and, mirroring
it (written with it), a second abstract value holding its terrain view and four discrete
groups holding its volumes and masses: they are the ``terrain`` and vector output ports.
Outputs are computed from that state only — no direct feedthrough from ``state`` — so the
soil never closes an algebraic loop.

No digging resistance is applied to the plant: the soil exerts no force on the bucket.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from sc_drake.machine.checks import POSITIVE, check
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.soil import Soil, SoilParams
from sc_drake.systems.ports import eval_finite_values, input_error


class SoilModel(LeafSystem):
    """Heightmap soil cut, carried and dumped by the bucket (see the module docstring).

    Args:
        params: soil parameters (default ``SoilParams()``).
        period: update period, s (default ``params.time_step``).
    """

    def __init__(self, params: SoilParams | None = None, period: float | None = None) -> None:
        super().__init__()
        params = params if params is not None else SoilParams()
        self.params = params
        self.period = params.time_step if period is None else float(period)
        check("period", self.period, POSITIVE)
        soil = Soil(params)
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._soil_index = self.DeclareAbstractState(AbstractValue.Make(soil))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._update)
        # Every output but terrain_version mirrors the soil (its terrain view, its volumes) in
        # state that the update (and set_heights) writes with the soil, so that they are C++
        # state output ports (no Python call per evaluation), the soil's values at every instant.
        self._terrain_index = self.DeclareAbstractState(AbstractValue.Make(soil.terrain))
        self._groups = tuple(self.DeclareDiscreteState(v) for v in self._readouts(soil))
        ticket = {self.abstract_state_ticket(self._soil_index)}
        self._terrain_port = self.DeclareStateOutputPort("terrain", self._terrain_index)
        self.DeclareVectorOutputPort(
            "terrain_version", 1, self._calc_version, prerequisites_of_calc=ticket
        )
        self._bucket_port = self.DeclareStateOutputPort("bucket_load", self._groups[0])
        self._truck_port = self.DeclareStateOutputPort("truck_load", self._groups[1])
        self._spilled_port = self.DeclareStateOutputPort("spilled", self._groups[2])
        self._mass_port = self.DeclareStateOutputPort("dirt_mass", self._groups[3])

    # ------------------------------------------------------------------ access
    def get_soil(self, context) -> Soil:
        """The soil held in ``context`` (do not modify it; use :meth:`set_heights`)."""
        return context.get_abstract_state(self._soil_index).get_value()

    def set_heights(self, context, heights: np.ndarray | None = None) -> None:
        """Reset the soil in ``context`` to ``heights`` (nx, ny) m, or the default trench."""
        soil = Soil(self.params)
        soil.reset(heights)
        context.SetAbstractState(self._soil_index, soil)
        context.SetAbstractState(self._terrain_index, soil.terrain)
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
        version = soil.version
        volumes = (soil.bucket_volume, soil.truck_volume, soil.spilled_volume)
        x = eval_finite_values(self, self._state_port, context)
        try:  # the pose is finite (checked at the port) and the period > 0 (constructor)
            soil.step_values(x[:NUM_JOINTS], self.period)
        except ValueError as err:
            raise input_error(self, self._state_port, f"is invalid: {err}") from err
        # The mirrors, written when what they mirror changed (the update's copy of the state
        # holds the previous values): the view of a new surface (built once, Soil.terrain) ...
        if soil.version != version:
            state.get_mutable_abstract_state(self._terrain_index).set_value(soil.terrain)
        # ... and the vector outputs' groups (the masses follow the volumes)
        if (soil.bucket_volume, soil.truck_volume, soil.spilled_volume) != volumes:
            xd = state.get_mutable_discrete_state()
            for group, value in zip(self._groups, self._readouts(soil), strict=True):
                xd.set_value(group, np.array(value))

    # ---------------------------------------------------------------- outputs
    def _calc_version(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self.get_soil(context).version))
