"""LCM publishers and receivers for the station's channels (Drake's ``lcmt_drake_signal``).

Every channel carries one ``drake.lcmt_drake_signal``: ``dim`` values ``val`` (doubles) with
their names in ``coord`` and the sender's clock in ``timestamp`` (µs). The names say what
each value is (``q_boom``, ``v_boom``, ``valve_boom``, ``bucket_load_m3``), so a receiver
checks them and refuses a message with the wrong names or sizes. (Drake's
``lcmt_robot_state`` holds single-precision positions only, without rates, so the joint state
goes as a named signal too.)

:class:`LcmSignalPublisher` publishes a vector input every period; :class:`LcmTerrainPublisher`
publishes a terrain heightmap. :class:`LcmSignalReceiver` keeps the last valid message and
its receive time in its state and reports a **link status** in the layout of the teleop link
(``[live, hold reason, age s, messages]``), so that a
:class:`~sc_drake.systems.teleop.ValveGate` holds the machine on it. :class:`LcmTerrainReceiver`
does the same for a heightmap.

Receivers read their channel themselves: each update first lets the LCM instance hand over
what has arrived (``HandleSubscriptions(0)``), so no ``LcmInterfaceSystem`` is needed and two
sides in one process (``memq://``) exchange messages at the update instants, deterministically.
A message that cannot be decoded, or has the wrong names or sizes, is not used: the receiver
prints one line naming the channel to stderr (once until a valid message arrives again) and
reports the link as held (reason :data:`HOLD_MALFORMED`).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence

import numpy as np
from drake import lcmt_drake_signal
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from sc_drake.machine.checks import POSITIVE, check
from sc_drake.soil.heightmap import TerrainView
from sc_drake.systems.ports import eval_finite

#: Hold reasons of a receiver's link status (index 1).
HOLD_LIVE, HOLD_STALE, HOLD_MALFORMED, HOLD_NONE_YET = 0, 1, 2, 3


def encode_signal(names: Sequence[str], values, time_s: float) -> bytes:
    """An ``lcmt_drake_signal`` of ``values`` (n,) named ``names``, stamped ``time_s`` s."""
    msg = lcmt_drake_signal()
    msg.dim = len(names)
    msg.val = [float(v) for v in values]
    msg.coord = list(names)
    msg.timestamp = int(round(time_s * 1e6))
    return msg.encode()


def decode_signal(data: bytes, names: Sequence[str] | None, size: int) -> np.ndarray:
    """The values (size,) of an ``lcmt_drake_signal``, checked: it decodes, has ``size``
    values, the ``names`` (when given) in order, and every value is finite.

    Raises:
        ValueError: what is wrong, in a few words.
    """
    try:
        msg = lcmt_drake_signal.decode(data)
    except ValueError:
        raise ValueError(f"not an lcmt_drake_signal ({len(data)} bytes)") from None
    if msg.dim != size or len(msg.val) != size:
        raise ValueError(f"expected {size} values, got {msg.dim}")
    if names is not None and tuple(msg.coord) != tuple(names):
        raise ValueError(f"expected the names {list(names)}, got {list(msg.coord)}")
    values = np.array(msg.val, dtype=float)
    if not np.all(np.isfinite(values)):
        raise ValueError("a value is not finite")
    return values


class LcmSignalPublisher(LeafSystem):
    """Publishes its ``value`` input (n) on ``channel`` every ``period`` s, named ``names``.

    Args:
        lcm: the ``DrakeLcm`` to publish on.
        channel: the LCM channel.
        names: the n value names (the message's ``coord``).
        period: publish period, s (offset 0).
    """

    def __init__(self, lcm, channel: str, names: Sequence[str], period: float) -> None:
        super().__init__()
        self._lcm, self.channel, self.names = lcm, channel, tuple(names)
        #: False stops publishing (a stalled sender, for tests and drills).
        self.enabled = True
        self._port = self.DeclareVectorInputPort("value", len(self.names))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def _publish(self, context: Context) -> None:
        if self.enabled:
            values = eval_finite(self, self._port, context)
            self._lcm.Publish(self.channel, encode_signal(self.names, values, context.get_time()))


class LcmTerrainPublisher(LeafSystem):
    """Publishes the ``terrain`` input's heightmap (nx·ny values, m, row-major (nx, ny)) on
    ``channel`` every ``period`` s."""

    def __init__(self, lcm, channel: str, template: TerrainView, period: float) -> None:
        super().__init__()
        self._lcm, self.channel = lcm, channel
        self.enabled = True
        self._names = ("",) * template.heights.size
        self._port = self.DeclareAbstractInputPort("terrain", AbstractValue.Make(template))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def _publish(self, context: Context) -> None:
        if self.enabled:
            heights = self._port.Eval(context).heights.reshape(-1)
            self._lcm.Publish(self.channel, encode_signal(self._names, heights, context.get_time()))


class _Inbox:
    """The newest message of one channel (what the LCM thread hands over)."""

    def __init__(self, lcm, channel: str) -> None:
        self.data: bytes | None = None
        self.count = 0
        lcm.Subscribe(channel, self._handle)

    def _handle(self, data: bytes) -> None:
        self.data = data
        self.count += 1

    def take(self) -> bytes | None:
        data, self.data = self.data, None
        return data


#: A view of a receiver's link record (its discrete state): the last valid message's receive
#: time, s (-inf: none yet); whether the last message was valid, 0/1; messages received;
#: malformed messages; whether the current malformed run was reported, 0/1.
LinkRecord = namedview("LinkRecord", ["receive_time", "valid", "messages", "errors", "reported"])


class _Receiver(LeafSystem):
    """Shared part of the receivers: inbox, checks, link status (see the module docstring).

    Discrete state: the link record, ``[receive time s, valid 0/1, messages, errors,
    reported 0/1]`` (read through :data:`LinkRecord`).
    """

    def __init__(self, lcm, channel: str, period: float, timeout: float) -> None:
        super().__init__()
        check("timeout", timeout, POSITIVE)
        self._lcm, self.channel, self.timeout = lcm, channel, float(timeout)
        self._inbox = _Inbox(lcm, channel)
        self._meta = self.DeclareDiscreteState(np.array([-math.inf, 0.0, 0.0, 0.0, 0.0]))
        self.DeclareVectorOutputPort(
            "link_status",
            4,
            self._calc_status,
            prerequisites_of_calc={self.all_state_ticket(), self.time_ticket()},
        )

    def _receive(self, context: Context, state: State, decode) -> object | None:
        """Take the newest message; return its decoded value if valid (meta updated)."""
        self._lcm.HandleSubscriptions(0)
        data = self._inbox.take()
        meta = context.get_discrete_state(self._meta).get_value().copy()
        if data is None:
            return None
        record = LinkRecord(meta)  # a view: writes go to meta
        record.messages += 1
        try:
            value = decode(data)
        except ValueError as err:
            record.valid = 0.0
            record.errors += 1
            if not record.reported:
                print(
                    f"sc-drake: LCM channel {self.channel!r}: {err}; holding the machine",
                    file=sys.stderr,
                )
                record.reported = 1.0
            state.get_mutable_discrete_state().set_value(self._meta, meta)
            return None
        record.receive_time, record.valid, record.reported = context.get_time(), 1.0, 0.0
        state.get_mutable_discrete_state().set_value(self._meta, meta)
        return value

    def link_status(self, context: Context) -> np.ndarray:
        """``[live 1/0, hold reason, age s (inf: none yet), messages]`` now."""
        record = LinkRecord(context.get_discrete_state(self._meta).get_value())
        age = context.get_time() - record.receive_time
        if record.messages == 0:
            reason = HOLD_NONE_YET
        elif not record.valid:
            reason = HOLD_MALFORMED
        elif age > self.timeout + 1e-9:
            reason = HOLD_STALE
        else:
            reason = HOLD_LIVE
        return np.array([float(reason == HOLD_LIVE), float(reason), age, record.messages])

    def _calc_status(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.link_status(context))


class LcmSignalReceiver(_Receiver):
    """The last valid ``lcmt_drake_signal`` of ``channel``, named ``names``, checked.

    Outputs ``value`` (n; ``initial`` until the first valid message) and ``link_status`` (4).
    Updated every ``period`` s (offset 0); the link is live while the last valid message is
    at most ``timeout`` s old.
    """

    def __init__(self, lcm, channel: str, names: Sequence[str], period: float, timeout: float,
                 initial=None) -> None:  # fmt: skip
        super().__init__(lcm, channel, period, timeout)
        self.names = tuple(names)
        n = len(self.names)
        start = np.zeros(n) if initial is None else np.asarray(initial, dtype=float)
        self._value = self.DeclareDiscreteState(start)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("value", self._value)

    def _update(self, context: Context, state: State) -> None:
        value = self._receive(
            context, state, lambda d: decode_signal(d, self.names, len(self.names))
        )
        if value is not None:
            state.get_mutable_discrete_state().set_value(self._value, value)


class LcmTerrainReceiver(_Receiver):
    """The last valid heightmap of ``channel`` as a ``terrain`` output (abstract
    :class:`~sc_drake.soil.heightmap.TerrainView` on ``template``'s grid; ``template`` until
    the first valid message), and its ``link_status``."""

    def __init__(self, lcm, channel: str, template: TerrainView, period: float, timeout: float):
        super().__init__(lcm, channel, period, timeout)
        self._template = template
        self._terrain = self.DeclareAbstractState(AbstractValue.Make(template))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("terrain", self._terrain)

    def _view(self, data: bytes) -> TerrainView:
        t = self._template
        heights = decode_signal(data, None, t.heights.size).reshape(t.heights.shape)
        heights.flags.writeable = False
        return TerrainView(t.xs, t.ys, heights, t.cell_size, t.ground_z)

    def _update(self, context: Context, state: State) -> None:
        view = self._receive(context, state, self._view)
        if view is not None:
            state.get_mutable_abstract_state(self._terrain).set_value(view)
