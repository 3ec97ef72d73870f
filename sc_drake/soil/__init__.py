"""sc_drake.soil: pure-numpy heightmap soil model (cut, carry, spill, dump, repose, truck load).

Public API: :class:`SoilParams`, :class:`Soil`, :class:`TerrainView`, :class:`EdgePose`,
:func:`edge_pose`; scripted cycles in :mod:`sc_drake.soil.cycle`.
"""

from sc_drake.soil.heightmap import TerrainView
from sc_drake.soil.model import EdgePose, Soil, edge_pose
from sc_drake.soil.params import SoilParams

__all__ = ["EdgePose", "Soil", "SoilParams", "TerrainView", "edge_pose"]
