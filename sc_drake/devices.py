"""Input-device mapping for a person at the controls (pure python, no Drake import).

The **ISO control pattern** (ISO 10968; the pattern of most excavators):

- left stick left / right: swing left / right
- left stick forward / back: stick out / in
- right stick forward / back: boom down / up
- right stick left / right: bucket curl / dump

Browser gamepads report the standard mapping (W3C Gamepad "standard" layout, as Meshcat's
``GetGamepad()`` returns it): ``axes[0]`` left x (+right), ``axes[1]`` left y (+down, i.e. back),
``axes[2]`` right x (+right), ``axes[3]`` right y (+down). With the sign conventions of
:mod:`sc_drake.conventions` (+swing = left, +stick = in, +boom = up, +bucket = curl):

    u_swing = -axes[0],  u_boom = +axes[3],  u_stick = +axes[1],  u_bucket = -axes[2].

A stick is never exactly centred at rest, so a dead zone is applied first (re-scaled so that
the output is continuous and reaches ±1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sc_drake.conventions import BOOM, BUCKET, NUM_JOINTS, STICK, SWING

#: (joint index, gamepad axis, sign) of the ISO pattern.
ISO_PATTERN: tuple[tuple[int, int, float], ...] = (
    (SWING, 0, -1.0),
    (STICK, 1, +1.0),
    (BUCKET, 2, -1.0),
    (BOOM, 3, +1.0),
)
#: Default gamepad dead zone, fraction of the stick travel.
GAMEPAD_DEAD_ZONE = 0.08


def apply_dead_zone(value: float, dead_zone: float) -> float:
    """Zero inside ``|value| <= dead_zone``, re-scaled linearly to ±1 outside."""
    mag = abs(value) - dead_zone
    if mag <= 0.0:
        return 0.0
    return math.copysign(min(mag / (1.0 - dead_zone), 1.0), value)


def iso_command(axes: Sequence[float], dead_zone: float = GAMEPAD_DEAD_ZONE) -> np.ndarray:
    """Map gamepad axes (standard layout) to the command u_h (4,) in joint order.

    Raises:
        ValueError: fewer than 4 axes, or a non-finite axis value.
    """
    if len(axes) < 4:
        raise ValueError(f"gamepad axes: need at least 4 (standard layout), got {len(axes)}")
    u = np.zeros(NUM_JOINTS)
    for joint, axis, sign in ISO_PATTERN:
        a = float(axes[axis])
        if not math.isfinite(a):
            raise ValueError(f"gamepad axis {axis} is not finite: {a}")
        u[joint] = sign * apply_dead_zone(max(-1.0, min(1.0, a)), dead_zone)
    return u


#: Keyboard fallback (Meshcat sliders with key bindings): joint → (decrement, increment) keys.
KEYBOARD_KEYS: dict[str, tuple[str, str]] = {
    "swing": ("KeyD", "KeyA"),  # A: swing left (+), D: right
    "stick": ("KeyW", "KeyS"),  # W: stick out (-), S: in (+)
    "boom": ("KeyI", "KeyK"),  # I: boom down (-), K: up (+)
    "bucket": ("KeyL", "KeyJ"),  # J: curl (+), L: dump (-)
}
