"""Input-device mapping for a person at the controls (pure python, no Drake import).

The **ISO control pattern** (ISO 10968; the pattern of most excavators):

- left stick left / right: swing left / right
- left stick forward / back: stick out / in
- right stick forward / back: boom down / up
- right stick left / right: bucket curl / dump

Browser gamepads report the standard mapping (W3C Gamepad "standard" layout, as Meshcat's
``GetGamepad()`` returns it): ``axes[0]`` left x (+right), ``axes[1]`` left y (+down, i.e. back),
``axes[2]`` right x (+right), ``axes[3]`` right y (+down). With the sign conventions of
:mod:`sc_drake.machine.conventions` (+swing = left, +stick = in, +boom = up, +bucket = curl):

    u_swing = -axes[0],  u_boom = +axes[3],  u_stick = +axes[1],  u_bucket = -axes[2].

A stick is never exactly centred at rest, so a dead zone is applied first (re-scaled so that
the output is continuous and reaches ±1).

**Link safety** (:func:`link_step`, pure): the rules by which the person's link drives or holds
the machine — a message older than ``stale_timeout``, a lost gamepad or a closed browser gives
a zero command (:class:`HoldReason`), and after a hold the sticks must return to neutral
before the machine moves again.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from sc_drake.machine.checks import require_positive
from sc_drake.machine.conventions import BOOM, BUCKET, NUM_JOINTS, STICK, SWING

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


#: Name of the Meshcat button that zeroes the keyboard sliders (bound to the Space key).
STOP_BUTTON = "Stop (Space)"
#: Name of the Meshcat slider the teleop page beats on: the page advances it every
#: ``LinkParams.heartbeat_period`` while its animation loop runs, and the operator input counts
#: each change as a message from the browser.
HEARTBEAT = "link heartbeat"
#: Range of the heartbeat counter (the page counts modulo this).
HEARTBEAT_MODULUS = 1000

#: Keyboard fallback (Meshcat sliders with key bindings): joint → (decrement, increment) keys.
KEYBOARD_KEYS: dict[str, tuple[str, str]] = {
    "swing": ("KeyD", "KeyA"),  # A: swing left (+), D: right
    "stick": ("KeyW", "KeyS"),  # W: stick out (-), S: in (+)
    "boom": ("KeyI", "KeyK"),  # I: boom down (-), K: up (+)
    "bucket": ("KeyL", "KeyJ"),  # J: curl (+), L: dump (-)
}


def iso_axes(u: Sequence[float], dead_zone: float = GAMEPAD_DEAD_ZONE) -> list[float]:
    """The inverse of :func:`iso_command`: gamepad axes (4, standard layout) that give ``u``.

    A zero command maps to centred sticks; a non-zero one to the stick travel that the dead
    zone re-scales back to it (``|axis| = dead_zone + |u| (1 - dead_zone)``).

    Raises:
        ValueError: ``u`` not 4 finite values in [-1, 1].
    """
    u = np.asarray(u, dtype=float)
    if u.shape != (NUM_JOINTS,) or not np.all(np.isfinite(u)) or np.any(np.abs(u) > 1.0):
        raise ValueError(f"u must be {NUM_JOINTS} finite values in [-1, 1], got {u!r}")
    axes = [0.0] * 4
    for joint, axis, sign in ISO_PATTERN:
        v = sign * float(u[joint])
        axes[axis] = 0.0 if v == 0.0 else math.copysign(dead_zone + abs(v) * (1 - dead_zone), v)
    return axes


# ----------------------------------------------------------------------------- link safety
class Source(IntEnum):
    """Where the command comes from."""

    NONE = 0
    GAMEPAD = 1
    KEYBOARD = 2


class HoldReason(IntEnum):
    """Why the machine is held (zero command); ``LIVE`` when the device drives it.

    - ``STALE``: no new message from the browser for ``stale_timeout`` (a stalled, hidden or
      frozen browser tab, or a closed one whose connection has not timed out yet).
    - ``LOST``: the gamepad that drove the machine disappeared (the browser reports no
      connected gamepad, or one with fewer than 4 axes).
    - ``DISCONNECTED``: every browser connection closed (after at least one was open).
    - ``NEUTRAL``: after a hold, the sticks have not yet returned to neutral (inside the dead
      zone); the machine does not restart on its own.
    - ``NO_INPUT``: no gamepad and no keyboard (keyboard disabled).
    """

    LIVE = 0
    STALE = 1
    LOST = 2
    DISCONNECTED = 3
    NEUTRAL = 4
    NO_INPUT = 5


@dataclass(frozen=True)
class LinkParams:
    """Safety rules of the link between the person's browser and the machine.

    Attributes:
        stale_timeout: a message older than this, s, no longer drives the machine. Age is
            measured on the stricter of the simulation clock and the wall clock, so a browser
            that stalls holds the machine whether or not the simulation keeps up.
        heartbeat_period: period of the teleop page's heartbeat, s (the page sends one at
            most this often while its animation loop runs); at most half of ``stale_timeout``
            so that a single late beat does not hold the machine.
        rearm_at_neutral: after a hold, the command stays zero until the sticks are back in
            the dead zone (no unexpected restart when the link recovers). Not after a stale
            hold on a page without heartbeat, where silence may be a stick held still.
    """

    stale_timeout: float = 0.25
    heartbeat_period: float = 0.05
    rearm_at_neutral: bool = True

    def __post_init__(self) -> None:
        require_positive(self, "stale_timeout", "heartbeat_period")
        if not 2 * self.heartbeat_period <= self.stale_timeout:
            raise ValueError(
                "LinkParams.heartbeat_period must be at most stale_timeout / 2, got "
                f"{self.heartbeat_period} with stale_timeout {self.stale_timeout}"
            )


@dataclass(frozen=True)
class LinkState:
    """What the link remembers between control ticks.

    Attributes:
        last_sim: simulation time at which the last new message was seen, s (-inf: none).
        last_wall: wall-clock time at which it was seen, s (-inf: none).
        messages: number of new messages seen.
        heartbeat_seen: a heartbeat has arrived, so the page streams continuously and silence
            means a stalled browser for the keyboard too.
        gamepad_seen: a gamepad has driven the machine (its loss then holds the machine).
        connected_seen: a browser connection has been open.
        armed: the device may drive the machine (see ``LinkParams.rearm_at_neutral``).
    """

    last_sim: float = -math.inf
    last_wall: float = -math.inf
    messages: int = 0
    heartbeat_seen: bool = False
    gamepad_seen: bool = False
    connected_seen: bool = False
    armed: bool = True

    def age(self, t_sim: float, t_wall: float) -> float:
        """Age of the last message, s, on the stricter clock (inf: no message yet)."""
        return max(t_sim - self.last_sim, t_wall - self.last_wall)


@dataclass(frozen=True)
class DeviceReading:
    """The person's devices at one control tick.

    Attributes:
        gamepad_axes: axes of a connected gamepad (standard layout, >= 4), or None.
        keyboard: the keyboard command (4,) in [-1, 1], or None when the keyboard is off.
        new_message: the browser sent something new since the last tick (gamepad data or
            heartbeat changed).
        heartbeat: the new message includes a heartbeat of the teleop page.
        connections: number of open browser connections (None: unknown, e.g. injected tests).
        stop_pressed: the Stop button (Space) was pressed since the last tick.
    """

    gamepad_axes: Sequence[float] | None
    keyboard: np.ndarray | None = None
    new_message: bool = False
    heartbeat: bool = False
    connections: int | None = None
    stop_pressed: bool = False


def link_step(
    state: LinkState,
    reading: DeviceReading,
    t_sim: float,
    t_wall: float,
    params: LinkParams,
    dead_zone: float = GAMEPAD_DEAD_ZONE,
) -> tuple[LinkState, np.ndarray, Source, HoldReason]:
    """One control tick of the link: (new state, command u_h (4,), source, hold reason).

    Precedence: a connected gamepad drives the machine; a gamepad that was seen and is gone
    holds it (``LOST``, until a gamepad returns or Stop is pressed, which hands over to the
    keyboard); without a gamepad the keyboard drives it. Any hold gives a zero command and,
    with ``rearm_at_neutral``, disarms the device until its command is neutral again — except
    a stale gamepad before any heartbeat (Drake's own page, which is silent while a stick is
    held still): there the next message resumes at once.
    """
    last_sim, last_wall, messages = state.last_sim, state.last_wall, state.messages
    heartbeat_seen = state.heartbeat_seen or (reading.new_message and reading.heartbeat)
    if reading.new_message:
        last_sim, last_wall, messages = t_sim, t_wall, messages + 1
    connected_seen = state.connected_seen or bool(reading.connections)
    disconnected = connected_seen and reading.connections == 0
    age = max(t_sim - last_sim, t_wall - last_wall)
    gamepad_seen = state.gamepad_seen
    armed = state.armed
    u = np.zeros(NUM_JOINTS)
    pad = reading.gamepad_axes
    if pad is not None and len(pad) >= 4:
        gamepad_seen = True
        source = Source.GAMEPAD
        u = iso_command(pad, dead_zone)
        stale = age > params.stale_timeout
    elif gamepad_seen and not reading.stop_pressed:
        source, stale = Source.NONE, False
        reason = HoldReason.LOST
    elif reading.keyboard is not None:
        gamepad_seen = False
        source = Source.KEYBOARD
        u = np.clip(np.asarray(reading.keyboard, dtype=float), -1.0, 1.0)
        stale = heartbeat_seen and age > params.stale_timeout
    else:
        gamepad_seen = False
        source, stale = Source.NONE, False
        reason = HoldReason.NO_INPUT
    if source != Source.NONE:
        if disconnected:
            reason = HoldReason.DISCONNECTED
        elif stale:
            reason = HoldReason.STALE
        elif not armed and np.any(u != 0.0):
            reason = HoldReason.NEUTRAL
        else:
            reason = HoldReason.LIVE
            armed = True
    if reason != HoldReason.LIVE:
        u = np.zeros(NUM_JOINTS)
        # Without a heartbeat (Drake's own page) a stale gamepad may just be a stick held
        # still: the next message resumes at once. Every other hold needs neutral again.
        silent_page = reason == HoldReason.STALE and not heartbeat_seen
        if params.rearm_at_neutral and reason != HoldReason.NO_INPUT and not silent_page:
            armed = False
    new = LinkState(
        last_sim, last_wall, messages, heartbeat_seen, gamepad_seen, connected_seen, armed
    )
    return new, u, source, reason
