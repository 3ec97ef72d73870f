"""Meshcat drawing of the hydraulic cylinders, which extend and retract with the joints.

The plant's tree is serial (the cylinders close kinematic loops), so the cylinders are drawn
as Meshcat objects placed from the joint angles by :func:`sc_drake.machine.cylinders.cylinder_pins`:
a barrel from the base pin toward the rod pin, and a rod from the rod pin back into the
barrel. Transforms are also written into an active Meshcat recording.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.machine.cylinders import CYLINDERS, cylinder_pins
from sc_drake.systems.ports import eval_finite

CYLINDER_PATH = "/cylinders"
_NAMES = ("boom", "stick", "bucket")


def _segment_pose(start: np.ndarray, direction: np.ndarray, length: float) -> RigidTransform:
    """Pose of a Meshcat cylinder (axis z, centred) spanning ``length`` from ``start``."""
    z = direction / np.linalg.norm(direction)
    return RigidTransform(RotationMatrix.MakeFromOneVector(z, 2), start + 0.5 * length * z)


class CylinderVisualizer(LeafSystem):
    """Draws the boom, stick and bucket cylinders in Meshcat from ``state`` (8)."""

    def __init__(self, meshcat: Meshcat, publish_period: float = 1 / 32) -> None:
        super().__init__()
        self._meshcat = meshcat
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self._barrel_length = []
        self._rod_length = []
        for name, cyl in zip(_NAMES, CYLINDERS[1:], strict=True):
            barrel = 0.92 * cyl.length_min
            rod = cyl.stroke + 0.08 * cyl.length_min
            self._barrel_length.append(barrel)
            self._rod_length.append(rod)
            d = cyl.piston_diameter
            meshcat.SetObject(
                f"{CYLINDER_PATH}/{name}/barrel",
                Cylinder(0.6 * d + 0.004, barrel),
                Rgba(0.2, 0.2, 0.2, 1.0),
            )
            meshcat.SetObject(
                f"{CYLINDER_PATH}/{name}/rod",
                Cylinder(0.3 * d + 0.002, rod),
                Rgba(0.85, 0.85, 0.88, 1.0),
            )
        self.recording_time_offset = 0.0

    def _publish(self, context) -> None:
        q = eval_finite(self, self._state_port, context)[:NUM_JOINTS]
        t = context.get_time() + self.recording_time_offset
        for k, (p, qq) in enumerate(cylinder_pins(q)):
            d = qq - p
            name = _NAMES[k]
            self._meshcat.SetTransform(
                f"{CYLINDER_PATH}/{name}/barrel", _segment_pose(p, d, self._barrel_length[k]), t
            )
            self._meshcat.SetTransform(
                f"{CYLINDER_PATH}/{name}/rod", _segment_pose(qq, -d, self._rod_length[k]), t
            )
