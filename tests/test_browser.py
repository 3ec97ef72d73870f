"""A real headless browser shows the excavator: live Meshcat of a running simulation, saved HTML.

Debian's Chromium (``/usr/bin/chromium``, installed by ``.ci/run``) is driven over the DevTools
pipe (:mod:`browser_util`). Every screenshot is checked for what a person would see:

- not blank: the grey level varies (a white or single-colour page has deviation 0);
- the excavator is in it: hiding the excavator's scene objects in the page (``/drake/visualizer/
  excavator`` and the hydraulic ``/cylinders``) changes more than ``MIN_EXCAVATOR_SHARE`` of the
  pixels, so the machine is drawn and large enough to see;
- it moves: two screenshots at different times differ in more than ``MIN_MOTION_SHARE`` of the
  pixels.

The ``chromium`` fixture (``conftest.py``) skips without chromium locally and fails under
``.ci/run``. ``SC_DRAKE_CHROMIUM`` names another browser executable; set
``SC_DRAKE_SCREENSHOT_DIR`` to keep the screenshots.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from browser_util import JS_MESH_COUNT, HeadlessChromium, changed_share, gray_std, load_rgb
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from sc_drake.sim.builder import Scenario, add_excavator
from sc_drake.sim.scripted import dig_and_dump_script, run_open_loop, script_source
from sc_drake.viz.meshcat import start_meshcat
from sc_drake.viz.recording import save_static_html

pytestmark = pytest.mark.browser

#: Camera (position, target), world frame, m: from the front right, looking at the machine,
#: the trench ahead of it and the truck on its left (the 1/12-scale machine is small in
#: Meshcat's default view).
CAMERA_POSITION = np.array([0.9, -0.6, 0.5])
CAMERA_TARGET = np.array([0.25, 0.2, 0.12])
VIEWPORT = (800, 600)
#: Thresholds of the checks (module docstring). Measured with this camera and viewport: grey
#: deviation ≈ 0.13; the excavator 2.8–3.6 % of the pixels; 2 s vs 12 s of the recording differ
#: in 3.7 %, the live view 4 s apart in 2.0 %.
MIN_GRAY_STD = 0.05
MIN_EXCAVATOR_SHARE = 0.01
MIN_MOTION_SHARE = 0.005
#: The scene has arrived: the excavator's, the site's and the cylinders' meshes (31 in all).
MIN_MESHES = 20
EXCAVATOR_PATHS = (("drake", "visualizer", "excavator"), ("cylinders",))


def _keep(paths: list[Path], name: str) -> None:
    out = os.environ.get("SC_DRAKE_SCREENSHOT_DIR")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        for p in paths:
            shutil.copy(p, Path(out) / f"{name}_{p.name}")


def _set_excavator_visible(browser: HeadlessChromium, visible: bool) -> None:
    js = "true" if visible else "false"
    calls = "".join(f"viewer.set_property({list(p)!r}, 'visible', {js});" for p in EXCAVATOR_PATHS)
    browser.evaluate(calls + "viewer.set_dirty(); 1")


def _check_shots(shots: list[Path], hidden: Path) -> None:
    """Every shot not blank and showing the excavator; consecutive shots differ."""
    imgs = [load_rgb(p) for p in shots]
    bare = load_rgb(hidden)
    for p, img in zip(shots, imgs, strict=True):
        assert img.shape[:2] == (VIEWPORT[1], VIEWPORT[0]), f"{p.name}: size {img.shape}"
        assert gray_std(img) > MIN_GRAY_STD, f"{p.name} is blank (grey std {gray_std(img):.3f})"
        share = changed_share(img, bare)
        assert share > MIN_EXCAVATOR_SHARE, (
            f"{p.name}: the excavator covers {share:.2%} of the pixels "
            f"(< {MIN_EXCAVATOR_SHARE:.0%}): not visible"
        )
    for a, b, pa, pb in zip(imgs, imgs[1:], shots, shots[1:], strict=False):
        moved = changed_share(a, b)
        assert moved > MIN_MOTION_SHARE, (
            f"{pa.name} and {pb.name} differ in {moved:.2%} of the pixels: the excavator did "
            "not move"
        )


def test_live_meshcat_of_a_running_simulation(chromium, tmp_path):
    """The live Meshcat URL shows the excavator, and the view follows the running simulation."""
    meshcat = start_meshcat()
    meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
    builder = DiagramBuilder()
    handles = add_excavator(builder, Scenario(), meshcat)
    source = builder.AddSystem(script_source(dig_and_dump_script()))
    builder.Connect(source.get_output_port(), handles.hydraulics.GetInputPort("valve_command"))
    simulator = Simulator(builder.Build())
    simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()

    def step() -> None:  # Meshcat is driven from this thread; the browser is polled in between
        simulator.AdvanceTo(simulator.get_context().get_time() + 0.05)

    def run_for(seconds: float) -> None:
        end = simulator.get_context().get_time() + seconds
        while simulator.get_context().get_time() < end - 1e-9:
            step()

    with HeadlessChromium(*VIEWPORT, binary=chromium) as browser:
        browser.navigate(meshcat.web_url())
        browser.wait_for(
            f"viewer.connection && viewer.connection.readyState === 1 && "
            f"{JS_MESH_COUNT} >= {MIN_MESHES}",
            timeout=30,
            tick=step,
        )
        # The realtime-rate plot changes by itself; hide it so that only the scene is compared.
        browser.evaluate("document.getElementById('stats-plot').style.display = 'none'; 1")
        run_for(1.0)  # the arm is lowering toward the trench
        times = [simulator.get_context().get_time()]
        shots = [browser.screenshot(tmp_path / "live_0.png")]
        run_for(4.0)  # ... and has dragged the stick in and curled the bucket
        times.append(simulator.get_context().get_time())
        shots.append(browser.screenshot(tmp_path / "live_1.png"))
        _set_excavator_visible(browser, False)
        hidden = browser.screenshot(tmp_path / "live_hidden.png")
    _keep([*shots, hidden], "live")
    assert times[1] - times[0] > 3.9
    _check_shots(shots, hidden)


def test_saved_static_html_recording(chromium, tmp_path):
    """A saved StaticHtml recording shows the excavator, at a different pose at 2 s and 12 s."""
    meshcat = start_meshcat()
    t, x = run_open_loop(dig_and_dump_script(), meshcat)
    meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
    html = save_static_html(meshcat, tmp_path / "recording.html")
    del meshcat  # the file stands alone: no server behind it
    at = (2.0, 12.0)
    q = [x[np.searchsorted(t, s), :4] for s in at]
    assert np.max(np.abs(q[1] - q[0])) > 0.3, "the simulated excavator barely moved"
    with HeadlessChromium(*VIEWPORT, binary=chromium) as browser:
        browser.navigate(html.resolve().as_uri(), timeout=60)
        duration = browser.wait_for(
            f"viewer.animator.duration > 0 && {JS_MESH_COUNT} >= {MIN_MESHES} "
            "? viewer.animator.duration : 0",
            timeout=30,
        )
        assert duration == pytest.approx(t[-1], abs=0.1), "the recording is not the simulation"
        browser.evaluate("viewer.animator.pause(); 1")
        shots = []
        for k, s in enumerate(at):
            browser.evaluate(f"viewer.animator.seek({s}); 1")
            shots.append(browser.screenshot(tmp_path / f"recording_{k}.png"))
        _set_excavator_visible(browser, False)
        hidden = browser.screenshot(tmp_path / "recording_hidden.png")
    _keep([*shots, hidden], "recording")
    _check_shots(shots, hidden)
