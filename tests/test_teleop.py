"""Teleop: the ISO pattern, injected gamepad messages moving the named joint, the fallback."""

import numpy as np
import pytest
import umsgpack
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from sc_drake.builder import Scenario
from sc_drake.conventions import JOINT_NAMES
from sc_drake.devices import apply_dead_zone, iso_command
from sc_drake.teleop_app import build_teleop


def inject_gamepad(meshcat: Meshcat, axes, index=0):
    """Send a gamepad message to Meshcat as a browser would (Drake's own tests do this)."""
    msg = {
        "type": "gamepad",
        "name": "",
        "gamepad": {"index": index, "axes": list(axes), "button_values": [0.0] * 16},
    }
    meshcat._InjectWebsocketMessage(umsgpack.packb(msg))


def test_iso_mapping_by_hand():
    """Left x: swing (left +); left y: stick (back = in +); right y: boom; right x: bucket."""
    np.testing.assert_allclose(iso_command([-1, 0, 0, 0], 0.0), [1, 0, 0, 0])
    np.testing.assert_allclose(iso_command([0, 1, 0, 0], 0.0), [0, 0, 1, 0])
    np.testing.assert_allclose(iso_command([0, 0, 0, 1], 0.0), [0, 1, 0, 0])
    np.testing.assert_allclose(iso_command([0, 0, -1, 0], 0.0), [0, 0, 0, 1])
    assert apply_dead_zone(0.05, 0.08) == 0.0
    assert apply_dead_zone(0.54, 0.08) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="at least 4"):
        iso_command([0.0, 0.0])


# (axes, joint the ISO pattern names, sign of its motion)
CASES = [
    ([-0.9, 0, 0, 0], "swing", +1),
    ([0, 0.9, 0, 0], "stick", +1),
    ([0, 0, 0, -0.9], "boom", -1),
    ([0, 0, 0.9, 0], "bucket", -1),
]


@pytest.mark.parametrize("axes,joint,sign", CASES, ids=[c[1] for c in CASES])
def test_injected_gamepad_moves_the_iso_joint(axes, joint, sign):
    """A stick axis held in Meshcat moves exactly the joint the ISO pattern names."""
    meshcat = Meshcat()
    diagram, handles, _ = build_teleop(meshcat, Scenario())
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    plant_ctx = handles.plant.GetMyContextFromRoot(ctx)
    q0 = handles.plant.GetPositions(plant_ctx).copy()
    inject_gamepad(meshcat, axes)
    sim.AdvanceTo(0.6)
    dq = handles.plant.GetPositions(plant_ctx) - q0
    k = JOINT_NAMES.index(joint)
    assert np.sign(dq[k]) == sign and abs(dq[k]) > 0.05
    others = [j for j in range(4) if j != k]
    assert np.max(np.abs(dq[others])) < 1e-3


def test_lost_gamepad_holds_and_keyboard_fallback():
    """Keyboard sliders drive without a gamepad; a gamepad that disappears gives zero command."""
    meshcat = Meshcat()
    diagram, handles, device = build_teleop(meshcat, Scenario())
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    dev_ctx = device.GetMyContextFromRoot(ctx)
    meshcat.SetSliderValue("boom", 0.5)
    sim.AdvanceTo(0.05)
    np.testing.assert_allclose(
        device.GetOutputPort("operator_command").Eval(dev_ctx), [0, 0.5, 0, 0]
    )
    inject_gamepad(meshcat, [0, 0, 0, -1.0])
    sim.AdvanceTo(0.1)
    assert device.GetOutputPort("operator_command").Eval(dev_ctx)[1] == pytest.approx(-1.0)
    inject_gamepad(meshcat, [])  # the browser reports a gamepad with no axes: it is gone
    sim.AdvanceTo(0.15)
    np.testing.assert_array_equal(device.GetOutputPort("operator_command").Eval(dev_ctx), 0.0)
