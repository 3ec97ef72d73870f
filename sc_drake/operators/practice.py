"""The skilled demonstrator from operating practice: a cut that fills the bucket, and a carry
that keeps the load.

The default demonstrator (:data:`~sc_drake.operators.params.SKILLED`) cuts a fixed 0.03 m deep
and lifts the bucket less curled than it ends the scoop. The one built here takes both from
published operating figures instead:

- **Fill.** A bucket load is its rated heaped capacity times a fill factor (the handbook's
  payload rule). For fine, free-flowing material the factor is 95–100 % (Caterpillar
  Performance Handbook, Ed. 47: loader fill factors, aggregates up to 3 mm), about 1.0 for
  sand, and 1.0–1.1 for easy digging (Komatsu specifications and application handbook).
  :data:`SAND_FILL_FACTOR` is 1.0. The operator cuts deep enough that one drag along the dig
  line fills that volume: ``depth = capacity · fill_factor / (bucket width · drag length)``
  (:func:`fill_depth`; no swell, since the simulated soil has one density).
- **Carry.** Operators curl the bucket back before the lift and carry it curled, so that the
  load stays in (equipment-handling guidance; no figure is published). The demonstrator lifts
  and swings at the pitch the scoop ended with
  (:attr:`~sc_drake.operators.params.SkillParams.carry_curled`), whose opening faces up more
  steeply than the soil model's full-holding elevation.

Everything else is the default demonstrator's. No value here was chosen from a study arm.
"""

from __future__ import annotations

from sc_drake.machine.checks import POSITIVE, check
from sc_drake.machine.conventions import BUCKET_RATED_CAPACITY
from sc_drake.operators.params import SKILLED, SkillParams, with_overrides
from sc_drake.operators.plan import TaskParams

#: Fill factor of a bucket of sand (see the module docstring).
SAND_FILL_FACTOR = 1.0
#: Operator spec of the demonstrator built here (``--operator`` and the study's setting).
PRACTICE_NAME = "skilled_practice"


def fill_depth(capacity: float, fill_factor: float, width: float, drag: float) -> float:
    """Cut depth, m, at which one drag fills the bucket: ``capacity · fill_factor / (width ·
    drag)``.

    Args:
        capacity: rated heaped capacity, m³.
        fill_factor: the share of the rated capacity a full load holds, > 0.
        width: bucket (cutting-edge) width, m.
        drag: length of the cut along the dig line, m.
    """
    for name, value in (
        ("capacity", capacity),
        ("fill_factor", fill_factor),
        ("width", width),
        ("drag", drag),
    ):
        check(f"fill_depth: {name}", value, POSITIVE)
    return capacity * fill_factor / (width * drag)


def practised_demonstrator(
    capacity: float = BUCKET_RATED_CAPACITY,
    fill_factor: float = SAND_FILL_FACTOR,
    task: TaskParams = TaskParams(),
    base: SkillParams = SKILLED,
) -> SkillParams:
    """The demonstrator of the module docstring: ``base`` with the fill depth of ``capacity`` ×
    ``fill_factor`` over the task's dig line and the bucket carried curled.

    Args:
        capacity: the bucket's rated heaped capacity, m³ (the scenario's soil capacity).
        fill_factor: fill factor of the soil.
        task: the dig line (``dig_x_far − dig_x_near`` is the drag) and the bucket width.
        base: the operator whose other values are kept.
    """
    drag = task.dig_x_far - task.dig_x_near
    depth = fill_depth(capacity, fill_factor, task.geometry.bucket_width, drag)
    return with_overrides(base, name=PRACTICE_NAME, penetration=depth, carry_curled=True)


#: The practised demonstrator for the default bucket, soil and task (0.0417 m deep).
SKILLED_PRACTICE = practised_demonstrator()
