"""Generates ``models/excavator.urdf`` from the pure geometry (pure python, no Drake import).

Run ``python -m sc_drake.machine.urdf_gen`` to regenerate the model; a test checks that the shipped
URDF equals what this module writes, so the URDF, :mod:`sc_drake.machine.kinematics` and
:mod:`sc_drake.machine.cylinders` cannot drift apart.

Masses (1/12 scale of a 20 t class machine, mass × s³, from component weights of 20 t
excavators, cross-checked with the measured MASI RC machine):
undercarriage 3.9 kg, upper structure 5.6 kg, boom 0.80 kg, stick 0.55 kg, bucket 0.45 kg —
11.3 kg in all. Each body's inertia is that of its visual boxes, solid, with the body's mass
spread over them in proportion to their volumes (no placeholder inertias).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sc_drake.machine.conventions import NOMINAL_RATES
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, ExcavatorGeometry
from sc_drake.machine.site import DEFAULT_SITE, SiteLayout

#: Joint effort limits, N·m: relief pressure ≈ 29 bar at 1/12 (≈ 350 bar of a 20 t machine
#: times s: gravity loads scale with s³ and piston areas with s², so pressures with s) times
#: piston area times peak moment arm, rounded (boom 2×150 mm bores/12, stick 170/12, bucket
#: 145/12); swing: a 1/12 slewing motor, estimate.
EFFORT_LIMITS = (20.0, 50.0, 25.0, 8.0)


@dataclass(frozen=True)
class Box:
    """A solid box: size (x, y, z) m, centre xyz m and pitch about y (rad), colour rgba."""

    size: tuple[float, float, float]
    xyz: tuple[float, float, float]
    pitch: float = 0.0
    rgba: tuple[float, float, float, float] = (0.95, 0.65, 0.05, 1.0)

    @property
    def volume(self) -> float:
        return self.size[0] * self.size[1] * self.size[2]


YELLOW = (0.95, 0.65, 0.05, 1.0)
DARK = (0.15, 0.15, 0.15, 1.0)
GLASS = (0.3, 0.45, 0.55, 0.8)
STEEL = (0.55, 0.55, 0.58, 1.0)


def _inertia(boxes: list[Box], mass: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass (3,) and rotational inertia about it (3, 3) of solid boxes, kg·m²."""
    vol = sum(b.volume for b in boxes)
    com = sum(np.array(b.xyz) * b.volume for b in boxes) / vol
    inertia = np.zeros((3, 3))
    for b in boxes:
        m = mass * b.volume / vol
        sx, sy, sz = b.size
        i_local = np.diag(
            [m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12]
        )
        c, s = math.cos(b.pitch), math.sin(b.pitch)
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        d = np.array(b.xyz) - com
        inertia += rot @ i_local @ rot.T + m * (d @ d * np.eye(3) - np.outer(d, d))
    return com, inertia


def _link_bodies(g: ExcavatorGeometry) -> dict[str, tuple[float, list[Box]]]:
    """Mass and visual boxes of each link, in the link's own frame."""
    under = [
        Box((0.36, 0.075, 0.05), (0.0, 0.105, 0.025), rgba=DARK),
        Box((0.36, 0.075, 0.05), (0.0, -0.105, 0.025), rgba=DARK),
        Box((0.22, 0.14, 0.03), (0.0, 0.0, 0.045), rgba=DARK),
    ]
    upper = [
        Box((0.26, 0.22, 0.03), (-0.04, 0.0, 0.015), rgba=YELLOW),  # deck
        Box((0.09, 0.08, 0.09), (0.03, 0.065, 0.075), rgba=GLASS),  # cab (left side)
        Box((0.12, 0.12, 0.05), (-0.07, -0.045, 0.055), rgba=YELLOW),  # engine hood
        Box((0.05, 0.22, 0.06), (-0.145, 0.0, 0.06), rgba=DARK),  # counterweight
    ]
    lb, ls, lk = g.boom_length, g.stick_length, g.bucket_length
    # The boom is bent: two segments through a knee above the pin-to-pin line.
    knee = (0.55 * lb, 0.05)
    seg1 = math.hypot(*knee)
    seg2 = math.hypot(lb - knee[0], knee[1])
    boom = [
        Box(
            (seg1, 0.035, 0.04),
            (knee[0] / 2, 0.0, knee[1] / 2),
            pitch=-math.atan2(knee[1], knee[0]),
        ),
        Box(
            (seg2, 0.03, 0.035),
            ((lb + knee[0]) / 2, 0.0, knee[1] / 2),
            pitch=math.atan2(knee[1], lb - knee[0]),
        ),
    ]
    stick = [
        Box((ls + 0.05, 0.025, 0.03), (ls / 2 - 0.025, 0.0, 0.0)),
    ]
    bucket = [
        # The cavity opens toward the bucket frame's -z (toward the cab when hanging down,
        # up when curled); the shell (side plates, back plate) lies on the +z side.
        Box((lk, 0.004, 0.06), (lk / 2, 0.038, 0.02), rgba=STEEL),  # side plates
        Box((lk, 0.004, 0.06), (lk / 2, -0.038, 0.02), rgba=STEEL),
        Box((lk, g.bucket_width, 0.004), (lk / 2, 0.0, 0.05), rgba=STEEL),  # back plate
        Box((0.02, g.bucket_width, 0.006), (lk - 0.01, 0.0, 0.002), rgba=DARK),  # edge
    ]
    return {
        "undercarriage": (3.9, under),
        "upper": (5.6, upper),
        "boom": (0.80, boom),
        "stick": (0.55, stick),
        "bucket": (0.45, bucket),
    }


def _fmt(v) -> str:
    return " ".join(f"{x:.9g}" for x in v)


def _link_xml(name: str, mass: float, boxes: list[Box]) -> str:
    com, inertia = _inertia(boxes, mass)
    lines = [f'  <link name="{name}">', "    <inertial>"]
    lines.append(f'      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>')
    lines.append(f'      <mass value="{mass:.9g}"/>')
    i = inertia
    lines.append(
        f'      <inertia ixx="{i[0, 0]:.9g}" ixy="{i[0, 1]:.9g}" ixz="{i[0, 2]:.9g}" '
        f'iyy="{i[1, 1]:.9g}" iyz="{i[1, 2]:.9g}" izz="{i[2, 2]:.9g}"/>'
    )
    lines.append("    </inertial>")
    for k, b in enumerate(boxes):
        lines.append(f'    <visual name="{name}_v{k}">')
        lines.append(f'      <origin xyz="{_fmt(b.xyz)}" rpy="0 {b.pitch:.9g} 0"/>')
        lines.append(f'      <geometry><box size="{_fmt(b.size)}"/></geometry>')
        lines.append(
            f'      <material name="{name}_m{k}"><color rgba="{_fmt(b.rgba)}"/></material>'
        )
        lines.append("    </visual>")
    lines.append("  </link>")
    return "\n".join(lines)


def _joint_xml(name: str, parent: str, child: str, xyz, axis, k: int) -> str:
    """Joint ``k`` (joint order) as a revolute joint from ``parent`` to ``child`` at ``xyz``
    (m) about ``axis``, with its limits (``JOINT_LOWER``/``JOINT_UPPER`` rad, effort
    ``EFFORT_LIMITS[k]``, velocity 3 × ``NOMINAL_RATES[k]`` rad/s) and its transmission."""
    rate, effort = NOMINAL_RATES[k], EFFORT_LIMITS[k]
    return "\n".join(
        [
            f'  <joint name="{name}" type="revolute">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>',
            f'    <axis xyz="{_fmt(axis)}"/>',
            f'    <limit lower="{JOINT_LOWER[k]:.12g}" upper="{JOINT_UPPER[k]:.12g}" '
            f'effort="{effort:.9g}" velocity="{3.0 * rate:.9g}"/>',
            "  </joint>",
            f'  <transmission name="{name}_transmission">',
            "    <type>transmission_interface/SimpleTransmission</type>",
            f'    <joint name="{name}"><hardwareInterface>EffortJointInterface'
            "</hardwareInterface></joint>",
            f'    <actuator name="{name}_actuator"><mechanicalReduction>1</mechanicalReduction>'
            "</actuator>",
            "  </transmission>",
        ]
    )


def excavator_urdf(geometry: ExcavatorGeometry = DEFAULT_GEOMETRY) -> str:
    """The excavator URDF text for ``geometry``."""
    g = geometry
    bodies = _link_bodies(g)
    parts = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by `python -m sc_drake.machine.urdf_gen`; do not edit by hand.",
        "     1/12-scale 20 t class hydraulic excavator (geometry after the Hitachi ZX200,",
        "     pwri-opera/zx200_ros2, scaled by 1/12: boom 5.65 m -> 0.47 m, arm 2.89 m -> 0.24 m,",
        "     bucket pivot to tip ~1.44 m -> 0.12 m; boom foot 0.1 m above ground).",
        "     Joint limits come from the cylinder stroke limits (sc_drake/machine/cylinders.py);",
        "     masses from scaled 20 t component weights (sc_drake/machine/urdf_gen.py). -->",
        '<robot name="excavator">',
    ]
    for name, (mass, boxes) in bodies.items():
        parts.append(_link_xml(name, mass, boxes))
    parts.append('  <link name="cutting_edge"/>')
    joints = [
        ("swing", "undercarriage", "upper", (0, 0, g.swing_height), (0, 0, 1)),
        ("boom", "upper", "boom", (g.boom_foot_x, 0, g.boom_foot_z), (0, -1, 0)),
        ("stick", "boom", "stick", (g.boom_length, 0, 0), (0, 1, 0)),
        ("bucket", "stick", "bucket", (g.stick_length, 0, 0), (0, 1, 0)),
    ]
    for k, (name, parent, child, xyz, axis) in enumerate(joints):
        parts.append(_joint_xml(name, parent, child, xyz, axis, k))
    parts += [
        '  <joint name="cutting_edge_joint" type="fixed">',
        '    <parent link="bucket"/>',
        '    <child link="cutting_edge"/>',
        f'    <origin xyz="{g.bucket_length:.9g} 0 0" rpy="0 0 0"/>',
        "  </joint>",
        "</robot>",
        "",
    ]
    return "\n".join(parts)


def site_urdf(site: SiteLayout = DEFAULT_SITE) -> str:
    """The work-site URDF: ground around the soil heightmap, and a dump truck.

    The dig area itself (``site.map_x`` × ``site.map_y``) is left open: the soil model draws
    the live heightmap there. The truck bed floor and walls follow ``site``. One static link,
    welded to the world by the builder; visual geometry only (the arm does not collide).
    """
    big = 2.0
    t = 0.05  # ground slab thickness
    x0, x1 = site.map_x
    y0, y1 = site.map_y
    gz = site.ground_z - t / 2
    soil = (0.62, 0.5, 0.33, 1.0)
    boxes = [
        Box((big, big, t), ((x0 - big / 2), 0.0, gz), rgba=soil),  # behind the dig area
        Box((big, big, t), ((x1 + big / 2), 0.0, gz), rgba=soil),  # beyond it
        Box((x1 - x0, big, t), ((x0 + x1) / 2, y1 + big / 2, gz), rgba=soil),  # left
        Box((x1 - x0, big, t), ((x0 + x1) / 2, y0 - big / 2, gz), rgba=soil),  # right
    ]
    tx0, tx1 = site.truck_x
    ty0, ty1 = site.truck_y
    cx, cy = (tx0 + tx1) / 2, (ty0 + ty1) / 2
    lx, ly = tx1 - tx0, ty1 - ty0
    wall = 0.006
    bed = site.truck_bed_z
    h = site.truck_wall_height
    red = (0.75, 0.12, 0.1, 1.0)
    boxes += [
        Box((lx + 0.02, ly + 0.02, bed - 0.02), (cx, cy, (bed - 0.02) / 2 + 0.02), rgba=DARK),
        Box((lx, ly, 0.004), (cx, cy, bed - 0.002), rgba=red),  # bed floor
        Box((lx + 2 * wall, wall, h), (cx, ty0 - wall / 2, bed + h / 2), rgba=red),
        Box((lx + 2 * wall, wall, h), (cx, ty1 + wall / 2, bed + h / 2), rgba=red),
        Box((wall, ly, h), (tx0 - wall / 2, cy, bed + h / 2), rgba=red),
        Box((wall, ly, h), (tx1 + wall / 2, cy, bed + h / 2), rgba=red),
        Box((0.12, ly, 0.09), (tx1 + 0.07, cy, bed + 0.02), rgba=YELLOW),  # truck cab
    ]
    lines = ['<?xml version="1.0"?>']
    lines.append(
        "<!-- GENERATED by `python -m sc_drake.machine.urdf_gen` from sc_drake/machine/site.py. -->"
    )
    lines.append('<robot name="site">')
    lines.append(_link_xml("site", 1.0, boxes))
    lines += ["</robot>", ""]
    return "\n".join(lines)


def models_dir() -> Path:
    """The source-tree ``models/`` folder (for regeneration)."""
    return Path(__file__).resolve().parents[2] / "models"


def main() -> None:
    for name, text in (("excavator.urdf", excavator_urdf()), ("site.urdf", site_urdf())):
        path = models_dir() / name
        path.write_text(text)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
