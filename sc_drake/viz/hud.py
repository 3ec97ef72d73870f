"""What the person at the controls sees: a heads-up display in Meshcat and the teleop page.

Meshcat has no text in the 3-D scene, so the HUD uses two channels:

- **The control panel** (right of the viewer): a status line (a button whose label is the
  status, e.g. ``ASSISTANCE OFF (manual)``, ``HOLD: no signal from the browser``, ``PAUSED``)
  and read-outs (sliders whose value the HUD sets): cycles done, the current cycle's time,
  session time, the blend weight p*, the bucket and truck loads (kg).
- **The scene**, beside the machine: a status lamp (green: assistance on; white: assistance
  off; amber: the machine is held; blue: paused), one pip per finished cycle (green; grey for
  cycles still to do when a target count is set), a bar that grows with the current cycle's
  time (full at :data:`CYCLE_BAR_FULL` s), and a line from the cutting edge to the predicted
  target's cutting edge while assistance is on. The terrain and the loads are drawn by
  :class:`~sc_drake.viz.terrain.TerrainVisualizer`, the subgoals, the predicted target, the AEHR
  and the p* bar by :class:`~sc_drake.viz.shared_control_viz.SharedControlVisualizer`.

**The teleop page** (:func:`teleop_page_html`, :class:`TeleopPageServer`) is Drake's own Meshcat
page, fetched from the running server, with four changes: a ``<base>`` so that its scripts
and assets still load from the Meshcat server, the websocket pointed at the Meshcat server,
the control panel opened (the status line and read-outs are there), and a heartbeat: every
animation frame, at most every ``heartbeat_period`` s, it sends a ``slider`` message that
advances :data:`sc_drake.teleop.devices.HEARTBEAT`. Drake's page sends gamepad messages only
when a value changes; with the heartbeat, a silence longer than the stale timeout means the
page has stopped (hidden, frozen or closed).
"""

from __future__ import annotations

import html as html_lib
import http.server
import threading
import urllib.request

import numpy as np
from pydrake.geometry import Box, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, LeafSystem

from sc_drake.machine.checks import POSITIVE, check
from sc_drake.machine.conventions import NUM_JOINTS, SAND_BULK_DENSITY
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.systems.ports import eval_finite, eval_optional_finite
from sc_drake.teleop.devices import HEARTBEAT, HEARTBEAT_MODULUS, HoldReason

ROOT = "/hud"
#: Cycle time at which the cycle-time bar is full, s.
CYCLE_BAR_FULL = 30.0
#: Read-out sliders: name → (min, max, step).
READOUTS: dict[str, tuple[float, float, float]] = {
    "cycles done": (0.0, 1000.0, 1.0),
    "cycle time s": (0.0, 3600.0, 0.1),
    "session time s": (0.0, 86400.0, 0.1),
    "p* blend weight": (0.0, 1.0, 0.01),
    "bucket load kg": (0.0, 100.0, 0.001),
    "truck load kg": (0.0, 1000.0, 0.001),
}
LAMP_XYZ = (-0.15, -0.30, 0.27)
PIPS_XYZ = (-0.30, -0.10, 0.01)
PIP_SIZE = 0.018
PIP_PITCH = 0.03
MAX_PIPS = 30
CYCLE_BAR_XYZ = (-0.30, -0.05, 0.0)
CYCLE_BAR_HEIGHT = 0.2
LAMPS = {
    "assist": Rgba(0.1, 0.85, 0.2, 1.0),
    "manual": Rgba(0.95, 0.95, 0.95, 1.0),
    "hold": Rgba(1.0, 0.6, 0.0, 1.0),
    "paused": Rgba(0.2, 0.4, 1.0, 1.0),
}
HOLD_TEXT = {
    HoldReason.STALE: "HOLD: no signal from the browser",
    HoldReason.LOST: "HOLD: gamepad lost (Space: use the keyboard)",
    HoldReason.DISCONNECTED: "HOLD: browser disconnected",
    HoldReason.NEUTRAL: "HOLD: return the sticks to neutral",
    HoldReason.NO_INPUT: "HOLD: no input device",
}


def status_text(mode: str, reason: int, paused: bool) -> tuple[str, str]:
    """(status line, lamp name) for the mode, the link's hold reason and the pause flag."""
    if paused:
        return "STATUS: PAUSED (P or Start to resume)", "paused"
    if reason != HoldReason.LIVE:
        return f"STATUS: {HOLD_TEXT.get(HoldReason(int(reason)), 'HOLD')}", "hold"
    if mode == "manual":
        return "STATUS: ASSISTANCE OFF (manual)", "manual"
    return f"STATUS: ASSISTANCE ON ({mode})", "assist"


class TeleopHud(LeafSystem):
    """Publishes the HUD every ``publish_period`` s (see the module docstring).

    Inputs: ``state`` (8), ``link_status`` (4, from
    :class:`~sc_drake.systems.teleop.MeshcatOperatorInput`), ``cycle`` (1, cycles done),
    ``bucket_load`` (1, m³), ``truck_load`` (1, m³); optional (leave unconnected in manual mode):
    ``blend_weight`` (1), ``target`` (4, rad), ``target_index`` (1).

    Args:
        meshcat: the Meshcat instance.
        mode: ``manual``, ``bsc`` or ``bsc_sa``.
        target_cycles: cycles the session is to do (grey pips), or None.
        publish_period: s.
    """

    def __init__(
        self,
        meshcat: Meshcat,
        mode: str,
        target_cycles: int | None = None,
        publish_period: float = 0.1,
    ) -> None:
        super().__init__()
        if target_cycles is not None and target_cycles < 1:
            raise ValueError(f"target_cycles must be >= 1 or None, got {target_cycles}")
        self._meshcat = meshcat
        self._mode = mode
        self._target_cycles = target_cycles
        self._state_port = self.DeclareVectorInputPort("state", 2 * NUM_JOINTS)
        self._status_port = self.DeclareVectorInputPort("link_status", 4)
        self._cycle_port = self.DeclareVectorInputPort("cycle", 1)
        self._bucket_port = self.DeclareVectorInputPort("bucket_load", 1)
        self._truck_port = self.DeclareVectorInputPort("truck_load", 1)
        self._p_port = self.DeclareVectorInputPort("blend_weight", 1)
        self._target_port = self.DeclareVectorInputPort("target", NUM_JOINTS)
        self._index_port = self.DeclareVectorInputPort("target_index", 1)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self.label: str | None = None
        self.lamp: str | None = None
        self.paused = False
        self._reason = int(HoldReason.LIVE)
        self._cycles_done = 0
        self._cycle_start = 0.0
        self._pips = 0
        sliders = set(meshcat.GetSliderNames())
        for name, (lo, hi, step) in READOUTS.items():
            if name not in sliders:
                meshcat.AddSlider(name, lo, hi, step, lo)
        for name, color in LAMPS.items():
            meshcat.SetObject(f"{ROOT}/lamp/{name}", Sphere(0.025), color)
            meshcat.SetTransform(f"{ROOT}/lamp/{name}", RigidTransform(LAMP_XYZ))
        meshcat.SetObject(
            f"{ROOT}/cycle_bar", Box(0.02, 0.02, CYCLE_BAR_HEIGHT), Rgba(1.0, 0.55, 0.1, 0.9)
        )
        meshcat.SetObject(
            f"{ROOT}/cycle_bar_frame", Box(0.024, 0.024, 0.002), Rgba(0.1, 0.1, 0.1, 1.0)
        )
        x, y, _ = CYCLE_BAR_XYZ
        meshcat.SetTransform(f"{ROOT}/cycle_bar_frame", RigidTransform([x, y, CYCLE_BAR_HEIGHT]))
        for i in range(self._pip_count(0)):
            self._draw_pip(i, done=False)
        self._set_status(*status_text(mode, HoldReason.LIVE, False))

    # ------------------------------------------------------------------ helpers
    def _pip_count(self, done: int) -> int:
        return min(max(done, self._target_cycles or 0), MAX_PIPS)

    def _draw_pip(self, i: int, done: bool) -> None:
        x, y, z = PIPS_XYZ
        color = Rgba(0.1, 0.8, 0.2, 1.0) if done else Rgba(0.55, 0.55, 0.55, 0.8)
        path = f"{ROOT}/pips/{i}"
        self._meshcat.SetObject(path, Box(PIP_SIZE, PIP_SIZE, PIP_SIZE), color)
        self._meshcat.SetTransform(path, RigidTransform([x, y - i * PIP_PITCH, z]))

    def _set_status(self, label: str, lamp: str) -> None:
        m = self._meshcat
        if label != self.label:
            if self.label is not None and self.label in m.GetButtonNames():
                m.DeleteButton(self.label)
            if label not in m.GetButtonNames():
                m.AddButton(label)
            self.label = label
        if lamp != self.lamp:
            for name in LAMPS:
                m.SetProperty(f"{ROOT}/lamp/{name}", "visible", name == lamp)
            self.lamp = lamp

    def set_paused(self, paused: bool) -> None:
        """Show or clear the pause (called by the session while the simulation is frozen)."""
        self.paused = bool(paused)
        self._set_status(*status_text(self._mode, self._reason, self.paused))

    def _vector(self, port, context: Context) -> np.ndarray | None:
        return port.Eval(context) if port.HasValue(context) else None

    # ------------------------------------------------------------------ publish
    def _publish(self, context: Context) -> None:
        m = self._meshcat
        t = context.get_time()
        status = eval_finite(self, self._status_port, context, checked=2)  # age may be inf
        self._reason = int(status[1])
        self._set_status(*status_text(self._mode, self._reason, self.paused))
        done = int(eval_finite(self, self._cycle_port, context)[0])
        if done != self._cycles_done:
            self._cycles_done, self._cycle_start = done, t
        for i in range(self._pips, min(done, MAX_PIPS)):
            self._draw_pip(i, done=True)
        self._pips = max(self._pips, min(done, MAX_PIPS))
        cycle_time = t - self._cycle_start
        frac = min(cycle_time / CYCLE_BAR_FULL, 1.0)
        x, y, _ = CYCLE_BAR_XYZ
        m.SetTransform(f"{ROOT}/cycle_bar", RigidTransform([x, y, (frac - 0.5) * CYCLE_BAR_HEIGHT]))
        p = eval_optional_finite(self, self._p_port, context)
        p_star = float(p[0]) if p is not None else 0.0
        bucket = float(eval_finite(self, self._bucket_port, context)[0]) * SAND_BULK_DENSITY
        truck = float(eval_finite(self, self._truck_port, context)[0]) * SAND_BULK_DENSITY
        for name, value in (
            ("cycles done", done),
            ("cycle time s", cycle_time),
            ("session time s", t),
            ("p* blend weight", p_star),
            ("bucket load kg", bucket),
            ("truck load kg", truck),
        ):
            lo, hi, _ = READOUTS[name]
            m.SetSliderValue(name, min(max(float(value), lo), hi))
        self._draw_target_line(context)

    def _draw_target_line(self, context: Context) -> None:
        m = self._meshcat
        index = self._vector(self._index_port, context)
        target = self._vector(self._target_port, context)
        q = self._state_port.Eval(context)[:NUM_JOINTS]
        show = (
            index is not None
            and target is not None
            and index[0] >= 0
            and np.all(np.isfinite(target))
            and np.all(np.isfinite(q))
        )
        if show:
            tips = forward_kinematics(np.stack([q, target])).bucket_tip
            m.SetLine(
                f"{ROOT}/target_line", np.asfortranarray(tips.T), 2.0, Rgba(1.0, 0.5, 0.0, 1.0)
            )
        if show or m.HasPath(f"{ROOT}/target_line"):
            m.SetProperty(f"{ROOT}/target_line", "visible", bool(show))

    def readouts(self) -> dict[str, float]:
        """The read-out values now shown (from the Meshcat sliders)."""
        return {name: self._meshcat.GetSliderValue(name) for name in READOUTS}


# ----------------------------------------------------------------------------- teleop page
#: (anchor in Drake's page, what it becomes) — each must occur exactly once.
_HEAD_ANCHOR = "<head>"
_WS_ANCHOR = "url = location.toString();"
_ANIMATE_ANCHOR = "function animate() {"
_VIEWER_ANCHOR = 'var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));'
#: Open the control panel (the status line and the read-outs), scene tree folded.
_OPEN_PANEL_JS = """
    viewer.gui.open();
    if (viewer.gui.__folders && viewer.gui.__folders["Scene"]) {
      viewer.gui.__folders["Scene"].close();
    }"""
#: Poll the gamepad and beat on a timer as well, so that slow rendering frames (software
#: WebGL) do not starve the link; timers stop in hidden tabs like animation frames do.
_TIMER_JS = """
    if (gamepads_supported) {{
      setInterval(() => {{ handle_gamepads(); sc_drake_heartbeat(); }}, {period_ms});
    }} else {{
      setInterval(sc_drake_heartbeat, {period_ms});
    }}
"""
_TIMER_ANCHOR = "requestAnimationFrame( animate );"

_HEARTBEAT_JS = """<script>
  // sc_drake teleop heartbeat: proves to the server that this page's animation loop (which
  // also polls the gamepad) is running. Sent at most every {period_ms} ms.
  var sc_drake_beat = 0;
  var sc_drake_last_beat = -1e9;
  function sc_drake_heartbeat() {{
    const now = performance.now();
    if (now - sc_drake_last_beat < {period_ms}) return;
    if (typeof connection === "undefined" || connection.readyState != WebSocket.OPEN) return;
    sc_drake_beat = (sc_drake_beat + 1) % {modulus};
    connection.send(MeshCat.msgpack.encode(
      {{'type': 'slider', 'name': {name}, 'value': sc_drake_beat}}));
    sc_drake_last_beat = now;
  }}
</script>
"""


def patch_meshcat_page(page: str, web_url: str, ws_url: str, heartbeat_period: float = 0.05) -> str:
    """Drake's Meshcat page → the teleop page (see the module docstring).

    Raises:
        ValueError: an anchor of Drake's page is missing or not unique (the page changed).
    """
    check("heartbeat_period", heartbeat_period, POSITIVE)
    for anchor in (_HEAD_ANCHOR, _WS_ANCHOR, _ANIMATE_ANCHOR, _VIEWER_ANCHOR, _TIMER_ANCHOR):
        n = page.count(anchor)
        if n != 1:
            raise ValueError(f"Meshcat page: expected one {anchor!r}, found {n}")
    base = web_url.rstrip("/") + "/"
    script = _HEARTBEAT_JS.format(
        period_ms=int(round(heartbeat_period * 1000)),
        modulus=HEARTBEAT_MODULUS,
        name=repr(HEARTBEAT),
    )
    page = page.replace(_HEAD_ANCHOR, f'<head>\n  <base href="{html_lib.escape(base)}">')
    page = page.replace("<title>Drake MeshCat</title>", "<title>sc_drake teleop</title>")
    page = page.replace(_WS_ANCHOR, f"url = {ws_url!r};")
    page = page.replace(_ANIMATE_ANCHOR, _ANIMATE_ANCHOR + "\n      sc_drake_heartbeat();")
    page = page.replace(_VIEWER_ANCHOR, _VIEWER_ANCHOR + _OPEN_PANEL_JS)
    timer = _TIMER_JS.format(period_ms=int(round(heartbeat_period * 1000)))
    page = page.replace(_TIMER_ANCHOR, _TIMER_ANCHOR + timer)
    # the heartbeat function goes before the page's own script (which calls it)
    first_inline = page.index("<script>")
    return page[:first_inline] + script + page[first_inline:]


def teleop_page_html(meshcat: Meshcat, heartbeat_period: float = 0.05) -> str:
    """The teleop page for ``meshcat`` (fetches Drake's page from the running server)."""
    with urllib.request.urlopen(meshcat.web_url(), timeout=10) as response:
        page = response.read().decode("utf-8")
    return patch_meshcat_page(page, meshcat.web_url(), meshcat.ws_url(), heartbeat_period)


class TeleopPageServer:
    """Serves one HTML page at ``url`` from a background thread (localhost by default)."""

    def __init__(self, page: str, host: str = "localhost", port: int = 0) -> None:
        body = page.encode("utf-8")

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:  # noqa: N802 (http.server's name)
                if self.path.split("?")[0] not in ("/", "/index.html"):
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", "text/html; charset=utf-8")
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args) -> None:
                pass

        self._server = http.server.ThreadingHTTPServer((host, port), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()
        self.url = f"http://{host}:{self._server.server_address[1]}/"

    def close(self) -> None:
        """Stop serving."""
        self._server.shutdown()
        self._server.server_close()
