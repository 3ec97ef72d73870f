"""A person at the controls: device input with link safety, a valve gate, a streaming log.

:class:`MeshcatOperatorInput` takes the place of the simulated ``OperatorModel``: it has the
same ``operator_command`` output (4), sampled at the control period into discrete state (so
no algebraic loop forms).

Devices. A connected gamepad (``Meshcat.GetGamepad()``, ISO pattern) drives the machine;
without one the keyboard sliders do (see :data:`sc_drake.teleop.devices.KEYBOARD_KEYS`; Space
or the "Stop" button zeroes them).

Link safety (rules in :func:`sc_drake.teleop.devices.link_step`). Drake's Meshcat page sends a
gamepad message only when a (rounded) axis or button value *changes*, and Meshcat keeps no
timestamps, so a stalled browser and a stick held perfectly still look alike. This system
counts messages by watching ``GetGamepad()`` and the heartbeat slider
:data:`sc_drake.teleop.devices.HEARTBEAT` for changes; the teleop page (Drake's Meshcat page
with a heartbeat added) advances that slider from its animation loop every
``heartbeat_period``, so its messages never stop while the page runs. A message older than
``stale_timeout`` (on the stricter of the simulation and wall clocks) holds the machine: zero
command, not the last one. So do a lost gamepad and a closed connection. After a hold the
sticks must come back to neutral before the machine moves again. With Drake's own page (no
heartbeat) a gamepad held perfectly still for longer than ``stale_timeout`` also holds the
machine (it cannot be told apart from a stalled page) and the next change resumes it; the
keyboard's latched sliders are then not checked for staleness.

:class:`ValveGate` zeroes the valve command whenever the link holds: the shared controller's
assistance alone (e.g. inside the AEHR, Remark 3) never moves the machine while the person's
link is down. :class:`StreamingCsvLogger` appends one CSV row per control tick and writes it
to the file at once, so a killed session leaves every row up to the kill.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from sc_drake.machine.checks import POSITIVE, Interval, check
from sc_drake.machine.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.systems.ports import eval_finite
from sc_drake.teleop.devices import (
    GAMEPAD_DEAD_ZONE,
    HEARTBEAT,
    HEARTBEAT_MODULUS,
    KEYBOARD_KEYS,
    STOP_BUTTON,
    DeviceReading,
    HoldReason,
    LinkParams,
    LinkState,
    Source,
    link_step,
)


class MeshcatOperatorInput(LeafSystem):
    """Reads the person's device every ``period`` s.

    Outputs:
        operator_command (4): u_h in [-1, 1], joint order; zero while the link holds.
        input_source (1): :class:`~sc_drake.teleop.devices.Source` (0 none, 1 gamepad, 2 keyboard).
        link_status (4): [live (1: the device drives the machine, 0: held), hold reason
            (:class:`~sc_drake.teleop.devices.HoldReason`), age of the last message s (inf: none
            yet), number of messages seen].

    Args:
        meshcat: the Meshcat instance the person's browser is connected to.
        period: control period, s.
        dead_zone: gamepad dead zone, fraction of the stick travel.
        keyboard: add the keyboard sliders (fallback when there is no gamepad).
        link: :class:`~sc_drake.teleop.devices.LinkParams` (stale timeout, re-arm rule).
        clock: the wall clock, s (monotonic); injectable for tests.
    """

    # discrete state layout
    U = slice(0, NUM_JOINTS)
    SOURCE, REASON, AGE, MESSAGES, LAST_SIM, LAST_WALL = 4, 5, 6, 7, 8, 9
    HEARTBEAT_SEEN, GAMEPAD_SEEN, CONNECTED_SEEN, ARMED = 10, 11, 12, 13
    SIZE = 14

    def __init__(
        self,
        meshcat: Meshcat,
        period: float = 0.01,
        dead_zone: float = GAMEPAD_DEAD_ZONE,
        keyboard: bool = True,
        link: LinkParams | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        super().__init__()
        check("period", period, POSITIVE)
        check("dead_zone", dead_zone, Interval(0, 1, closed="left"))
        self._meshcat = meshcat
        self._dead_zone = dead_zone
        self._keyboard = keyboard
        self._link = link or LinkParams()
        self._clock = clock
        self._period = period
        x0 = np.zeros(self.SIZE)
        x0[[self.AGE, self.LAST_SIM, self.LAST_WALL]] = [math.inf, -math.inf, -math.inf]
        x0[self.ARMED] = 1.0
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort("operator_command", NUM_JOINTS, self._calc_command, ticket)
        self.DeclareVectorOutputPort("input_source", 1, self._calc_source, ticket)
        self.DeclareVectorOutputPort("link_status", 4, self._calc_status, ticket)
        # what the Meshcat side showed at the last tick (tied to the Meshcat, not a context)
        self._snapshot = None
        self._stop_clicks = 0
        sliders = set(meshcat.GetSliderNames())  # a re-built session reuses its controls
        if HEARTBEAT not in sliders:
            meshcat.AddSlider(HEARTBEAT, 0.0, float(HEARTBEAT_MODULUS), 1.0, 0.0)
        self._heartbeat = meshcat.GetSliderValue(HEARTBEAT)
        if keyboard:
            for name in JOINT_NAMES:
                dec, inc = KEYBOARD_KEYS[name]
                if name not in sliders:
                    meshcat.AddSlider(name, -1.0, 1.0, 0.25, 0.0, dec, inc)
            if STOP_BUTTON not in meshcat.GetButtonNames():
                meshcat.AddButton(STOP_BUTTON, "Space")
            self._stop_clicks = meshcat.GetButtonClicks(STOP_BUTTON)

    @property
    def link(self) -> LinkParams:
        """The link's safety parameters."""
        return self._link

    @property
    def period(self) -> float:
        """Control period, s."""
        return self._period

    def _calc_command(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[self.U])

    def _calc_source(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._state).get_value()[self.SOURCE])

    def _calc_status(self, context: Context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._state).get_value()
        live = float(x[self.REASON] == HoldReason.LIVE)
        output.SetFromVector([live, x[self.REASON], x[self.AGE], x[self.MESSAGES]])

    def link_state(self, context: Context) -> LinkState:
        """The link's state in ``context``."""
        x = context.get_discrete_state(self._state).get_value()
        return LinkState(
            last_sim=float(x[self.LAST_SIM]),
            last_wall=float(x[self.LAST_WALL]),
            messages=int(x[self.MESSAGES]),
            heartbeat_seen=bool(x[self.HEARTBEAT_SEEN]),
            gamepad_seen=bool(x[self.GAMEPAD_SEEN]),
            connected_seen=bool(x[self.CONNECTED_SEEN]),
            armed=bool(x[self.ARMED]),
        )

    def disarm(self, context: Context) -> None:
        """Hold until the sticks are neutral again (e.g. after a pause of the session)."""
        context.get_mutable_discrete_state(self._state).get_mutable_value()[self.ARMED] = 0.0
        if self._keyboard:
            self._zero_sliders()

    def _zero_sliders(self) -> None:
        for name in JOINT_NAMES:
            self._meshcat.SetSliderValue(name, 0.0)

    def read_device(self) -> DeviceReading:
        """What the person's devices show now (and whether the browser sent anything new)."""
        m = self._meshcat
        pad = m.GetGamepad()
        snapshot = (pad.index, tuple(pad.axes), tuple(pad.button_values))
        beat = m.GetSliderValue(HEARTBEAT)
        heartbeat = beat != self._heartbeat
        new = heartbeat or (snapshot != self._snapshot and pad.index is not None)
        self._snapshot, self._heartbeat = snapshot, beat
        connected = pad.index is not None and len(pad.axes) >= 4
        keyboard = None
        stop = False
        if self._keyboard:
            clicks = m.GetButtonClicks(STOP_BUTTON)
            stop = clicks != self._stop_clicks
            if stop:
                self._stop_clicks = clicks
                self._zero_sliders()
            keyboard = np.array([m.GetSliderValue(n) for n in JOINT_NAMES])
        return DeviceReading(
            gamepad_axes=list(pad.axes) if connected else None,
            keyboard=keyboard,
            new_message=new,
            heartbeat=heartbeat,
            connections=m.GetNumActiveConnections(),
            stop_pressed=stop,
        )

    def _update(self, context: Context, discrete_state) -> None:
        reading = self.read_device()
        t_sim, t_wall = context.get_time(), self._clock()
        state, u, source, reason = link_step(
            self.link_state(context), reading, t_sim, t_wall, self._link, self._dead_zone
        )
        if source == Source.KEYBOARD and reason in (HoldReason.STALE, HoldReason.DISCONNECTED):
            self._zero_sliders()  # the latched levers do not jump back when the link recovers
        x = np.empty(self.SIZE)
        x[self.U] = u
        x[self.SOURCE] = float(source)
        x[self.REASON] = float(reason)
        x[self.AGE] = state.age(t_sim, t_wall)
        x[self.MESSAGES] = state.messages
        x[self.LAST_SIM] = state.last_sim
        x[self.LAST_WALL] = state.last_wall
        x[self.HEARTBEAT_SEEN] = state.heartbeat_seen
        x[self.GAMEPAD_SEEN] = state.gamepad_seen
        x[self.CONNECTED_SEEN] = state.connected_seen
        x[self.ARMED] = state.armed
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)


class ValveGate(LeafSystem):
    """``valve_command`` = ``command`` while ``link_status[0]`` (live) is 1, else zero (4).

    ``input_name`` names the command input (``command`` by default; the LCM station's gate
    calls it ``valve_command``, the port it stands behind).
    """

    def __init__(self, input_name: str = "command") -> None:
        super().__init__()
        self._command_port = self.DeclareVectorInputPort(input_name, NUM_JOINTS)
        self._status_port = self.DeclareVectorInputPort("link_status", 4)
        self.DeclareVectorOutputPort("valve_command", NUM_JOINTS, self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        command = eval_finite(self, self._command_port, context)
        if eval_finite(self, self._status_port, context, checked=1)[0] > 0.5:
            output.SetFromVector(command)
        else:
            output.SetFromVector(np.zeros(NUM_JOINTS))


class StreamingCsvLogger(LeafSystem):
    """Writes one CSV row per ``period`` to a file as the simulation runs.

    The row is ``time`` (simulation s), then the columns of every input port in the order
    given, then ``wall_time`` (s since the epoch, the moment the row was written). Each row is
    written with one ``os.write`` call when it is made, so the file always ends with a whole
    row and holds every row up to the last tick, even if the process is killed.

    Args:
        columns: (port name, column names) per vector input port; the port has one element
            per column name.
        period: row period, s.
        clock: wall clock for ``wall_time`` (default ``time.time``).
    """

    def __init__(
        self,
        columns: Sequence[tuple[str, Sequence[str]]],
        period: float,
        clock: Callable[[], float] = time.time,
    ) -> None:
        super().__init__()
        check("period", period, POSITIVE)
        names = ["time"]
        self._ports = []
        for port_name, cols in columns:
            cols = [str(c) for c in cols]
            if not cols:
                raise ValueError(f"port {port_name!r}: needs at least one column name")
            self._ports.append(self.DeclareVectorInputPort(port_name, len(cols)))
            names += cols
        names.append("wall_time")
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"duplicated column name(s) {dup}")
        self.column_names: tuple[str, ...] = tuple(names)
        self._clock = clock
        self._fd: int | None = None
        self._path: Path | None = None
        self._last_t = -math.inf
        self.rows_written = 0
        self.DeclarePeriodicPublishEvent(period, 0.0, self._write)

    @property
    def path(self) -> Path | None:
        """The open (or last) log file."""
        return self._path

    def open(self, path: str | Path) -> Path:
        """Create (truncate) the file and write the header; returns its path."""
        self.close()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._path = path
        self._last_t = -math.inf
        self.rows_written = 0
        os.write(self._fd, (",".join(self.column_names) + "\n").encode())
        return path

    def close(self) -> None:
        """Close the file (rows are already on it)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def _write(self, context: Context) -> None:
        t = context.get_time()
        if self._fd is None or t <= self._last_t:
            return
        values = [t]
        for port in self._ports:
            values.extend(port.Eval(context).tolist())
        line = ",".join(format(v, ".12g") for v in values) + f",{self._clock():.6f}\n"
        os.write(self._fd, line.encode())
        self._last_t = t
        self.rows_written += 1
