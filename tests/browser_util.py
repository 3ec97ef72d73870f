"""Headless Chromium for the browser tests, driven over the DevTools protocol on a pipe.

Debian's ``chromium`` (never a browser a tool downloads for itself) is started with
``--remote-debugging-pipe``: it reads DevTools commands, JSON texts ended by a NUL byte, on its
file descriptor 3 and writes replies and events on descriptor 4. That needs nothing but the
standard library (no websocket client, no selenium, no chromedriver) and gives the tests what a
plain ``chromium --screenshot`` cannot: wait until the Meshcat scene has arrived, seek a
recording to a given time, hide objects, and take several screenshots of one page while the
simulation keeps running in the test's own thread (Meshcat must be driven from the thread that
made it, so the browser is polled between simulation steps, never waited on in a thread).

Software WebGL: ``--use-angle=swiftshader --enable-unsafe-swiftshader`` (Chromium >= 120 keeps
SwiftShader WebGL behind the second flag). ``--no-sandbox`` is needed when running as root.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import signal
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

#: Where Debian installs the browser and its driver (``.ci/run`` installs both).
CHROMIUM_PATHS = ("/usr/bin/chromium", "/usr/bin/chromium-browser")

#: Headless, offline, software-rendered WebGL; a fresh profile is added per browser.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
)

#: JavaScript: number of meshes in the Meshcat scene (0 before the scene has arrived).
JS_MESH_COUNT = (
    "(() => { let n = 0; viewer.scene.traverse(o => { if (o.isMesh) n++; }); return n; })()"
)
#: JavaScript: a promise resolved after two animation frames (one render has happened).
JS_TWO_FRAMES = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(1))))"


def _high_pipe() -> tuple[int, int]:
    """os.pipe() with both ends at fd >= 10 (close-on-exec, as os.pipe makes them)."""
    r, w = os.pipe()
    hr, hw = fcntl.fcntl(r, fcntl.F_DUPFD_CLOEXEC, 10), fcntl.fcntl(w, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(r)
    os.close(w)
    return hr, hw


class BrowserError(RuntimeError):
    """The browser died, answered with an error, or a wait timed out."""


def find_chromium() -> str | None:
    """Path of Debian's chromium, or None if it is not installed.

    The environment variable ``SC_DRAKE_CHROMIUM`` names another executable (or a missing one,
    to see what a machine without the browser does).
    """
    override = os.environ.get("SC_DRAKE_CHROMIUM")
    if override:
        return override if os.access(override, os.X_OK) else None
    for path in CHROMIUM_PATHS:
        if os.access(path, os.X_OK):
            return path
    return shutil.which("chromium")


class HeadlessChromium:
    """One headless Chromium with one page, driven over ``--remote-debugging-pipe``.

    Use as a context manager::

        with HeadlessChromium(width=960, height=720) as browser:
            browser.navigate("http://localhost:7000")
            browser.wait_for(JS_MESH_COUNT + " > 10", timeout=20)
            browser.screenshot("shot.png")

    Args:
        width, height: viewport size, CSS pixels (device scale factor 1).
        binary: the chromium executable; default :func:`find_chromium`.
    """

    def __init__(self, width: int = 960, height: int = 720, binary: str | None = None) -> None:
        if width < 64 or height < 64:
            raise ValueError(f"viewport must be at least 64 x 64 pixels, got {width} x {height}")
        self.binary = binary or find_chromium()
        if self.binary is None:
            raise BrowserError("chromium is not installed (Debian package `chromium`)")
        self.width, self.height = int(width), int(height)
        self._pid: int | None = None
        self._returncode: int | None = None
        self._profile: str | None = None
        self._next_id = 0
        self._buffer = b""
        self._events: list[dict] = []
        self.session: str | None = None

    # -- process ----------------------------------------------------------------------------
    def start(self) -> HeadlessChromium:
        """Start the browser on about:blank and attach to its page."""
        self._profile = tempfile.mkdtemp(prefix="sc_drake_chromium_")
        # Pipe ends moved above fd 9 so that the child's dup2 onto 3 and 4 cannot clobber them.
        to_child_r, to_child_w = _high_pipe()
        from_child_r, from_child_w = _high_pipe()
        args = [
            self.binary,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={self._profile}",
            f"--window-size={self.width},{self.height}",
            "--remote-debugging-pipe",
            "about:blank",
        ]
        # posix_spawn, not subprocess with preexec_fn: no Python runs between fork and exec,
        # which is what makes it safe next to Drake's Meshcat threads. In a session of its own,
        # the browser and its renderer, GPU and network processes form one process group.
        actions = [
            (os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
            (os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
            (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0),
            (os.POSIX_SPAWN_DUP2, to_child_r, 3),
            (os.POSIX_SPAWN_DUP2, from_child_w, 4),
        ]
        try:
            self._pid = os.posix_spawn(
                self.binary, args, dict(os.environ), file_actions=actions, setsid=True
            )
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        self._write_fd, self._read_fd = to_child_w, from_child_r
        deadline = time.monotonic() + 30.0
        page = None
        while page is None:
            targets = self.send("Target.getTargets", session=False)["targetInfos"]
            page = next((t for t in targets if t["type"] == "page"), None)
            if page is None:
                if time.monotonic() > deadline:
                    raise BrowserError("chromium opened no page within 30 s")
                time.sleep(0.1)
        self.session = self.send(
            "Target.attachToTarget", {"targetId": page["targetId"], "flatten": True}, session=False
        )["sessionId"]
        self.send("Page.enable")
        self.send("Runtime.enable")
        self.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": self.width, "height": self.height, "deviceScaleFactor": 1, "mobile": False},
        )
        return self

    def alive(self) -> bool:
        """True while the browser process runs."""
        if self._pid is None:
            return False
        if self._returncode is None:
            pid, status = os.waitpid(self._pid, os.WNOHANG)
            if pid == 0:
                return True
            self._returncode = os.waitstatus_to_exitcode(status)
        return False

    def signal_group(self, sig: int) -> None:
        """Send ``sig`` to the browser and all its child processes (their process group).

        ``signal.SIGSTOP`` freezes the page with its sockets open (a stalled browser, not a
        closed one); ``signal.SIGCONT`` resumes it.
        """
        if self._pid is None or not self.alive():
            raise BrowserError("chromium is not running")
        os.killpg(self._pid, sig)

    def _wait(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while self.alive():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.05)
        return True

    def close(self) -> None:
        """Close the browser (politely, then by its pid) and delete its profile."""
        if self._pid is not None:
            if self.alive():
                try:
                    self.send("Browser.close", session=False, timeout=5.0)
                except BrowserError:
                    pass
                if not self._wait(10.0):
                    try:
                        os.killpg(self._pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    self._wait(10.0)
            for fd in (self._write_fd, self._read_fd):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self._pid = None
        if self._profile is not None:
            shutil.rmtree(self._profile, ignore_errors=True)
            self._profile = None

    def __enter__(self) -> HeadlessChromium:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- protocol ---------------------------------------------------------------------------
    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            if not self.alive():
                raise BrowserError(f"chromium exited (code {self._returncode})")
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("timed out waiting for chromium")
            ready, _, _ = select.select([self._read_fd], [], [], min(left, 0.5))
            if ready:
                chunk = os.read(self._read_fd, 1 << 20)
                if not chunk:
                    raise BrowserError("chromium closed the DevTools pipe")
                self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def send(
        self,
        method: str,
        params: dict | None = None,
        session: bool = True,
        timeout: float = 30.0,
    ) -> dict:
        """Send one DevTools command and return its result (events are kept for later).

        Raises:
            BrowserError: on an error reply, a dead browser or no reply within ``timeout`` s.
        """
        self._next_id += 1
        msg: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        data = json.dumps(msg).encode() + b"\0"
        while data:
            data = data[os.write(self._write_fd, data) :]
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            if "method" in reply:
                self._events.append(reply)

    def _pop_event(self, method: str) -> dict | None:
        for k, ev in enumerate(self._events):
            if ev["method"] == method:
                return self._events.pop(k)
        return None

    # -- page -------------------------------------------------------------------------------
    def navigate(self, url: str, timeout: float = 30.0, wait_load: bool = True) -> None:
        """Open ``url`` in the page; with ``wait_load``, wait for its load event."""
        self._events.clear()
        reply = self.send("Page.navigate", {"url": url})
        if reply.get("errorText"):
            raise BrowserError(f"navigating to {url}: {reply['errorText']}")
        if not wait_load:
            return
        deadline = time.monotonic() + timeout
        while self._pop_event("Page.loadEventFired") is None:
            try:
                self._events.append(self._read_message(deadline))
            except BrowserError as err:
                raise BrowserError(f"{url} did not load within {timeout} s ({err})") from None

    def evaluate(self, expression: str, timeout: float = 30.0) -> Any:
        """Evaluate JavaScript in the page (promises are awaited) and return its value.

        Raises:
            BrowserError: if the expression throws.
        """
        res = self.send(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": True},
            timeout=timeout,
        )
        if "exceptionDetails" in res:
            detail = res["exceptionDetails"]
            text = detail.get("exception", {}).get("description") or detail.get("text")
            raise BrowserError(f"JavaScript error in {expression!r}: {text}")
        return res.get("result", {}).get("value")

    def wait_for(
        self,
        expression: str,
        timeout: float = 30.0,
        poll: float = 0.1,
        tick: Callable[[], None] | None = None,
    ) -> Any:
        """Poll ``expression`` until it is truthy and return its value.

        Errors while the page is not ready (e.g. ``viewer`` not yet defined) count as falsy.

        Args:
            expression: JavaScript expression.
            timeout: wall-clock seconds before :class:`BrowserError`.
            poll: seconds between polls when there is no ``tick``.
            tick: called between polls instead of sleeping (e.g. advance a simulation).
        """
        deadline = time.monotonic() + timeout
        last_error = None
        while time.monotonic() < deadline:
            try:
                value = self.evaluate(expression, timeout=max(1.0, deadline - time.monotonic()))
                if value:
                    return value
            except BrowserError as err:
                if not self.alive():
                    raise
                last_error = err
            if tick is not None:
                tick()
            else:
                time.sleep(poll)
        raise BrowserError(f"{expression!r} not true within {timeout} s (last error: {last_error})")

    def screenshot(self, path: str | Path) -> Path:
        """Write a PNG screenshot of the viewport to ``path`` after a render."""
        self.evaluate(JS_TWO_FRAMES)
        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(base64.b64decode(data))
        return p


# -- image checks -----------------------------------------------------------------------------
def load_rgb(path: str | Path) -> np.ndarray:
    """A PNG as an (H, W, 3) float array in [0, 1]."""
    import matplotlib.image as mpimg

    img = np.asarray(mpimg.imread(str(path)), dtype=float)
    if img.ndim != 3 or img.shape[2] < 3:
        raise ValueError(f"{path}: expected an RGB(A) image, got shape {img.shape}")
    if img.max() > 1.0:
        img = img / 255.0
    return img[..., :3]


def gray_std(img: np.ndarray) -> float:
    """Standard deviation of the grey level, [0, 1] units (0 for a blank image)."""
    return float(img.mean(axis=2).std())


def changed_share(a: np.ndarray, b: np.ndarray, tol: float = 0.1) -> float:
    """Share of pixels whose colour differs by more than ``tol`` (max over channels)."""
    if a.shape != b.shape:
        raise ValueError(f"images differ in size: {a.shape} vs {b.shape}")
    return float((np.abs(a - b).max(axis=2) > tol).mean())
