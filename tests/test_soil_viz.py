"""Tests of the Meshcat terrain drawing (sc_drake.viz.terrain), headless."""

import base64
import re

import numpy as np
import pytest
import umsgpack
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from sc_drake.sim.scripted import add_scripted_soil_cycle
from sc_drake.soil import Soil
from sc_drake.viz.meshcat import start_meshcat
from sc_drake.viz.terrain import (
    TerrainMeshcat,
    TerrainPeriods,
    TerrainVisualizer,
    add_terrain_visualizer,
    terrain_mesh,
)


@pytest.fixture(scope="module")
def meshcat():
    """One headless Meshcat server for the module."""
    return start_meshcat()


def _messages(html):
    """Decode the msgpack scene commands embedded in a StaticHtml page."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def _tracks(html):
    """{(path, track name): [(frame, value), ...]} of the recorded animation."""
    out = {}
    for m in _messages(html):
        if m.get("type") == "set_animation":
            for anim in m["animations"]:
                for tr in anim["clip"]["tracks"]:
                    out[(anim["path"], tr["name"])] = [(k["time"], k["value"]) for k in tr["keys"]]
    return out


def _cycle_diagram(meshcat, **kwargs):
    """One scripted dig-and-dump cycle (TrajectorySource) -> SoilModel, with a terrain
    visualizer (``kwargs``); returns (diagram, soil, visualizer, end time s)."""
    builder = DiagramBuilder()
    src, soil, t_end = add_scripted_soil_cycle(builder, 4e-4)
    viz = add_terrain_visualizer(builder, soil, src.get_output_port(), meshcat, **kwargs)
    return builder.Build(), soil, viz, t_end


def test_terrain_mesh_grid_and_heights():
    """The mesh has one vertex per kept cell centre at its height, two triangles per quad."""
    view = Soil().terrain
    v, f, c = terrain_mesh(view, stride=1)
    nx, ny = view.shape
    assert v.shape == (3, nx * ny) and c.shape == (3, nx * ny)
    assert f.shape == (3, 2 * (nx - 1) * (ny - 1)) and f.dtype == np.int32
    np.testing.assert_array_equal(v[2].reshape(nx, ny), view.heights)
    assert f.max() == nx * ny - 1 and f.min() == 0
    assert np.all((c >= 0) & (c <= 1))
    v2, f2, _ = terrain_mesh(view, stride=2)
    assert v2.shape[1] == 61 * 41  # every other centre (60 x 40), plus the last row/column
    with pytest.raises(ValueError, match="stride"):
        terrain_mesh(view, stride=0)


def test_live_mesh_and_loads_are_drawn(meshcat):
    """draw_live and set_loads create the live mesh, truck box and bucket sphere paths."""
    viz = TerrainMeshcat(meshcat, prefix="/t_live")
    viz.draw_live(Soil().terrain)
    viz.set_loads(2e-4, 1e-3, np.array([0.5, 0.0, 0.1]))
    for path in ("/t_live/live", "/t_live/truck_load/box", "/t_live/bucket_load/ball"):
        assert meshcat.HasPath(path)


def test_snapshot_times_must_not_decrease(meshcat):
    """Adding a snapshot earlier than the previous one raises."""
    viz = TerrainMeshcat(meshcat, prefix="/t_order", record=True)
    viz.add_snapshot(Soil().terrain, 1.0)
    with pytest.raises(ValueError, match="decrease"):
        viz.add_snapshot(Soil().terrain, 0.5)


def test_recorded_cycle_keyframes_terrain_snapshots_and_loads():
    """A recorded simulated cycle keyframes snapshot visibility and the truck-load scale."""
    mc = start_meshcat()
    diagram, soil, viz, t_end = _cycle_diagram(
        mc, record=True, periods=TerrainPeriods(snapshot_period=2.0)
    )
    mc.StartRecording(frames_per_second=20.0)
    Simulator(diagram).AdvanceTo(t_end)
    mc.StopRecording()
    mc.PublishRecording()
    snaps = viz.snapshots
    assert len(snaps) >= 2
    assert all(mc.HasPath(p) for p, _ in snaps)
    assert mc.HasPath("/terrain/live")
    tracks = _tracks(mc.StaticHtml())
    # snapshot k visible from its time, hidden from the next one's
    for k, (path, tk) in enumerate(snaps):
        keys = dict(tracks[(path, ".visible")])
        assert keys[round(tk * 20)] is True
        if k + 1 < len(snaps):
            assert keys[round(snaps[k + 1][1] * 20)] is False
        if k > 0:
            assert keys[0] is False
    assert dict(tracks[("/terrain/live", ".visible")])[0] is False
    # the truck-load box grows to the delivered volume over the bed area
    scale = tracks[("/terrain/truck_load/box", ".scale")]
    heights = [v[2] for _, v in sorted(scale)]
    site = soil.params.site
    area = (site.truck_x[1] - site.truck_x[0]) * (site.truck_y[1] - site.truck_y[0])
    assert heights[0] == pytest.approx(1e-5)
    assert heights[-1] > 3e-4 / area * 0.9
    assert np.all(np.diff(heights) >= -1e-15)
    # the bucket sphere is keyframed too
    assert ("/terrain/bucket_load", ".position") in tracks


def test_visualizer_ports_and_bad_periods(meshcat):
    """The visualizer reads the soil's ports by name; non-positive periods raise."""
    viz = TerrainVisualizer(meshcat, prefix="/t_ports")
    names = [viz.get_input_port(i).get_name() for i in range(viz.num_input_ports())]
    assert names == ["state", "terrain", "terrain_version", "bucket_load", "truck_load"]
    assert viz.num_output_ports() == 0
    for name in ("publish_period", "mesh_period", "snapshot_period"):
        with pytest.raises(ValueError, match=name):
            TerrainPeriods(**{name: 0.0})


def test_live_mesh_follows_the_surface_version(meshcat):
    """The live mesh is redrawn only when the soil's surface version changes (throttled)."""
    diagram, soil, viz, t_end = _cycle_diagram(meshcat, prefix="/t_ver")
    drawn = []
    draw_live = viz.drawing.draw_live
    viz.drawing.draw_live = lambda view: (drawn.append(view), draw_live(view))
    sim = Simulator(diagram)
    sim.AdvanceTo(t_end)
    soil_ctx = soil.GetMyContextFromRoot(sim.get_context())
    version = soil.GetOutputPort("terrain_version").Eval(soil_ctx)[0]
    assert version == soil.get_soil(soil_ctx).version
    assert 2 <= len(drawn) < t_end / 0.1 + 1
    assert all(a is not b for a, b in zip(drawn[:-1], drawn[1:], strict=True))
    assert meshcat.HasPath("/t_ver/live")
