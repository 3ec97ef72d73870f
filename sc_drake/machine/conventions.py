"""Conventions shared by every part of sc_drake.

Joint order everywhere (vectors, ports, files, plots) is :data:`JOINT_NAMES`:
``swing, boom, stick, bucket`` (base to tip). Units are SI: rad, rad/s, m, m³, s.

Sign conventions (world frame: x forward from the machine, y to its left, z up):

- ``swing``: rotation of the upper structure about +z; positive turns the arm to the left.
- ``boom``: pitch of the boom's pivot-to-pivot line above horizontal; positive raises the boom.
- ``stick``: angle of the stick relative to the boom line; positive pulls the stick *in*
  (toward the cab, tip down and back).
- ``bucket``: angle of the bucket relative to the stick line; positive *curls* the bucket
  (closes it toward the stick); negative opens (dumps) it.

The absolute pitch (above horizontal) of each link in the arm's vertical plane is therefore
``boom: q_boom``, ``stick: q_boom - q_stick``, ``bucket: q_boom - q_stick - q_bucket``.
"""

from __future__ import annotations

from typing import Final

#: Names of the skilled operators an operator spec can name (besides ``novice:SEED``): the
#: fixed-cut ``skilled`` preset and the practised demonstrator ``skilled_practice``. Kept
#: here, free of imports, so the CLI can check a spec without loading the operator models.
SKILLED_SPECS: Final[tuple[str, ...]] = ("skilled", "skilled_practice")

#: Names of the novice populations a study can name (besides a population JSON file):
#: ``calibrated`` (the population shipped with the package) and ``hand`` (the hand-set ranges
#: of the operator models). Kept here, free of imports, for the CLI like :data:`SKILLED_SPECS`.
POPULATION_NAMES: Final[tuple[str, ...]] = ("calibrated", "hand")
#: The novice population of a study that names none: the default of
#: ``StudySettings.population``, hence of the study document, ``sc-drake study`` and
#: ``StudyConfig()``. Stated here only.
DEFAULT_POPULATION: Final[str] = "calibrated"

#: Joint order used everywhere in the project.
JOINT_NAMES: Final[tuple[str, ...]] = ("swing", "boom", "stick", "bucket")
NUM_JOINTS: Final[int] = len(JOINT_NAMES)
SWING: Final[int] = 0
BOOM: Final[int] = 1
STICK: Final[int] = 2
BUCKET: Final[int] = 3

#: Names of the state vector [q(4), v(4)] elements, in order.
STATE_NAMES: Final[tuple[str, ...]] = tuple(f"q_{n}" for n in JOINT_NAMES) + tuple(
    f"v_{n}" for n in JOINT_NAMES
)
#: Column names used in logs for the operator command u_h (normalized, [-1, 1]).
COMMAND_COLUMNS: Final[tuple[str, ...]] = tuple(f"u_{n}" for n in JOINT_NAMES)
#: Column names used in logs for the joint positions (rad).
POSITION_COLUMNS: Final[tuple[str, ...]] = tuple(f"q_{n}" for n in JOINT_NAMES)

#: Nominal full-command joint rates, rad/s, in joint order (swing, boom, stick, bucket): the
#: Hitachi ZX200's real-machine joint velocity limits (pwri-opera/zx200_ros2
#: ``joint_limits.yaml``: boom 0.45 rad/s, the others 1.1 rad/s), with 1.1 rounded to 1.0. They
#: stay at full-size angular rates on the 1/12-scale machine, so that human timing models made
#: for full-size machines stay valid. The hydraulic model's rated rates, the URDF velocity
#: limits, the operator's belief about the machine and the shared controller's ``v_max`` all
#: default to these.
NOMINAL_RATES: Final[tuple[float, ...]] = (1.0, 0.45, 1.0, 1.0)

#: The valves' joystick-side dead band, fraction of the lever, per function in joint order: a
#: command inside it leaves the valve closed (0.1 is the low end of the 0.1–0.15 typical of
#: full-size machines, an estimate). The hydraulic model, the operator's belief about the
#: machine and the shared controller's map of the valves (eq. 10's ``velocity`` blend space)
#: all default to it.
VALVE_DEAD_BAND: Final[tuple[float, ...]] = (0.1, 0.1, 0.1, 0.1)

#: Bulk density of dry sand, kg/m³ (loose dry sand is 1500–1700 kg/m³).
SAND_BULK_DENSITY: Final[float] = 1600.0
#: Rated heaped capacity of the bucket, m³: 0.5 L, inside the 1/12-scale range 0.46–0.58 L of
#: the 0.8–1.0 m³ buckets of 20 t excavators (× 12⁻³). Excavator buckets are rated to SAE J296 /
#: ISO 7451: the struck volume plus a heap at a 1:1 (45°) slope.
BUCKET_RATED_CAPACITY: Final[float] = 5.0e-4
#: Pounds per kilogram, to report dirt beside the paper's figures.
LB_PER_KG: Final[float] = 2.2046226218487757
