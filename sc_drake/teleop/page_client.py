"""A scripted stand-in for the teleop page: a websocket client that sends what the page sends.

The teleop page (``sc_drake.viz.hud``) sends the gamepad state and a heartbeat slider over
Meshcat's websocket. :class:`TeleopPageClient` speaks the same messages from a script, so a
session can be driven without a browser (tests, benchmarks, replaying a recorded input).
Messages are MessagePack (``u-msgpack-python``, imported on first send), framed as masked
binary websocket frames (RFC 6455 §5.2). Pure Python; no pydrake.
"""

from __future__ import annotations

import base64
import math
import os
import socket
import threading
import time
import urllib.parse
from collections.abc import Callable, Sequence

from sc_drake.machine.checks import POSITIVE, check
from sc_drake.teleop.devices import HEARTBEAT

#: Button values per gamepad message (the standard gamepad mapping has 17 buttons).
N_BUTTONS = 17


def gamepad_message(axes: Sequence[float], buttons: Sequence[float] | None = None) -> dict:
    """The page's gamepad message: ``axes`` (4, in [-1, 1]) and ``buttons`` (17, in [0, 1])."""
    pad = {
        "index": 0,
        "axes": [float(a) for a in axes],
        "button_values": [float(b) for b in (buttons or [0.0] * N_BUTTONS)],
    }
    return {"type": "gamepad", "name": "", "gamepad": pad}


def heartbeat_message(count: int) -> dict:
    """The page's heartbeat: the ``HEARTBEAT`` slider set to ``count`` modulo 1000."""
    return {"type": "slider", "name": HEARTBEAT, "value": int(count) % 1000}


def sweep(t: float) -> list[float]:
    """Gamepad axes at time ``t`` (s): slow sweeps of all four sticks, within [-0.6, 0.6]."""
    return [
        0.5 * math.sin(0.9 * t),
        0.6 * math.sin(0.7 * t + 1),
        0.5 * math.sin(1.1 * t),
        0.6 * math.sin(0.5 * t),
    ]


class TeleopPageClient:
    """A websocket client sending the teleop page's gamepad and heartbeat messages.

    Args:
        ws_url: the Meshcat websocket address (``ws://host:port``).

    Raises:
        ConnectionError: if the server closes the connection or refuses the upgrade.
        OSError: if nothing listens at ``ws_url``.

    Attributes:
        beats: heartbeats sent so far.
        last_send: wall time of the last heartbeat, s (``time.time()``; None before the first).
    """

    def __init__(self, ws_url: str) -> None:
        url = urllib.parse.urlparse(ws_url)
        self.sock = socket.create_connection((url.hostname, url.port), timeout=10)
        key = base64.b64encode(os.urandom(16)).decode()
        request = (
            f"GET / HTTP/1.1\r\nHost: {url.hostname}:{url.port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        self.sock.sendall(request.encode())
        reply = b""
        while b"\r\n\r\n" not in reply:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("the Meshcat server closed the connection")
            reply += chunk
        if b" 101 " not in reply.split(b"\r\n")[0]:
            raise ConnectionError(f"no websocket upgrade: {reply[:200]!r}")
        self.sock.settimeout(None)
        self._lock = threading.Lock()
        threading.Thread(target=self._drain, daemon=True).start()  # scene updates: discarded
        self.beats = 0
        self.last_send: float | None = None

    def _drain(self) -> None:
        try:
            while self.sock.recv(65536):
                pass
        except OSError:
            pass

    def send(self, msg: dict) -> None:
        """Send one message as a masked binary frame."""
        import umsgpack

        payload = umsgpack.packb(msg)
        n = len(payload)
        header = bytes([0x82])
        header += bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + n.to_bytes(2, "big")
        mask = os.urandom(4)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        with self._lock:
            self.sock.sendall(header + mask + body)

    def beat(self, axes: Sequence[float]) -> None:
        """One gamepad message and one heartbeat."""
        self.beats += 1
        self.send(gamepad_message(axes))
        self.send(heartbeat_message(self.beats))
        self.last_send = time.time()

    def stream(
        self, axes_of_t: Callable[[float], Sequence[float]], rate: float, stop: threading.Event
    ) -> threading.Thread:
        """Send ``axes_of_t(wall s since the start)`` at ``rate`` Hz from a thread until
        ``stop`` is set (or the server goes away)."""
        check("rate", rate, POSITIVE)

        def run() -> None:
            t0 = time.time()
            while not stop.is_set():
                try:
                    self.beat(axes_of_t(time.time() - t0))
                except OSError:  # the server has gone
                    return
                time.sleep(1.0 / rate)

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        return thread

    def close(self) -> None:
        self.sock.close()
