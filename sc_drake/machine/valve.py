"""The valve map between a lever (valve command) and the velocity it stands for (pure python).

A valve command ``u ∈ [-1, 1]`` opens the valve only beyond its dead band ``d`` and is then
re-scaled (:class:`~sc_drake.machine.hydraulics.HydraulicModel`'s first stage):

- :func:`lever_to_velocity`: ``v = sign(u) · clip((|u| − d) / (1 − d), 0, 1)``, the fraction of
  the full-lever rate the command calls for;
- :func:`velocity_to_lever`: its inverse on the open valve, ``u = sign(v) · (d + (1 − d) |v|)``
  for ``v ≠ 0`` and ``u = 0`` for ``v = 0``: the dead-band compensation that electro-hydraulic
  valve drivers apply so that a small velocity demand still opens the valve.

``lever_to_velocity(velocity_to_lever(v)) == v`` for every ``v ∈ [-1, 1]`` (up to rounding),
and ``velocity_to_lever(lever_to_velocity(u)) == u`` for ``|u| > d``.
"""

from __future__ import annotations


def lever_to_velocity(u: float, deadband: float) -> float:
    """The velocity fraction a lever calls for: ``sign(u) · clip((|u| − d) / (1 − d), 0, 1)``.

    Args:
        u: lever (valve command), normalised, in [-1, 1].
        deadband: dead band ``d`` as a fraction of the lever, in [0, 1).

    Returns:
        the fraction of the full-lever rate, in [-1, 1] (0 inside the dead band).
    """
    c = (abs(u) - deadband) / (1.0 - deadband)
    c = 0.0 if c < 0.0 else (1.0 if c > 1.0 else c)
    return (1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)) * c


def velocity_to_lever(v: float, deadband: float) -> float:
    """The lever that calls for the velocity fraction ``v``: ``sign(v) · (d + (1 − d) |v|)``
    (0 for ``v = 0``), with ``|v|`` clipped to 1.

    Args:
        v: velocity fraction of the full-lever rate, in [-1, 1].
        deadband: dead band ``d`` as a fraction of the lever, in [0, 1).

    Returns:
        the valve command, in [-1, 1]; outside (-d, d) unless ``v = 0``.
    """
    if v == 0.0:
        return 0.0
    a = abs(v)
    a = 1.0 if a > 1.0 else a
    return (1.0 if v > 0.0 else -1.0) * (deadband + (1.0 - deadband) * a)
