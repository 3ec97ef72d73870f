"""Teleop devices and systems: the ISO pattern, link safety rules, device input, gate, log."""

import numpy as np
import pytest
import umsgpack
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from sc_drake.machine.conventions import JOINT_NAMES
from sc_drake.sim.builder import Scenario
from sc_drake.sim.teleop_session import build_teleop
from sc_drake.systems.teleop import MeshcatOperatorInput, StreamingCsvLogger, ValveGate
from sc_drake.teleop.devices import (
    HEARTBEAT,
    STOP_BUTTON,
    DeviceReading,
    HoldReason,
    LinkParams,
    LinkState,
    Source,
    apply_dead_zone,
    iso_axes,
    iso_command,
    link_step,
)
from sc_drake.viz.meshcat import start_meshcat


def inject_gamepad(meshcat: Meshcat, axes, index=0, buttons=None):
    """Send a gamepad message to Meshcat as a browser would (Drake's own tests do this)."""
    msg = {
        "type": "gamepad",
        "name": "",
        "gamepad": {
            "index": index,
            "axes": list(axes),
            "button_values": list(buttons or [0.0] * 17),
        },
    }
    meshcat._InjectWebsocketMessage(umsgpack.packb(msg))


def inject_heartbeat(meshcat: Meshcat, value: float):
    """Send the teleop page's heartbeat (a slider message)."""
    msg = {"type": "slider", "name": HEARTBEAT, "value": float(value)}
    meshcat._InjectWebsocketMessage(umsgpack.packb(msg))


# ----------------------------------------------------------------------------- ISO mapping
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


def test_iso_axes_inverts_iso_command():
    """iso_axes gives the stick travel whose ISO command is u (dead zone included); by hand."""
    # u_boom = 0.5 with dead zone 0.08: axis 3 = 0.08 + 0.5 * 0.92 = 0.54
    np.testing.assert_allclose(iso_axes([0, 0.5, 0, 0], 0.08), [0, 0, 0, 0.54])
    rng = np.random.default_rng(0)
    for _ in range(20):
        u = rng.uniform(-1, 1, 4)
        np.testing.assert_allclose(iso_command(iso_axes(u)), u, atol=1e-12)
    with pytest.raises(ValueError, match="u must be"):
        iso_axes([0, 2.0, 0, 0])


# ----------------------------------------------------------------------------- link rules
P = LinkParams(stale_timeout=0.25)
PAD = [0.0, 0.0, 0.0, -1.0]  # right stick forward: boom down at full command


def step(
    state, t, wall=None, new=False, pad=PAD, keyboard=None, beat=False, conns=None, stop=False
):
    reading = DeviceReading(pad, keyboard, new, beat, conns, stop)
    return link_step(state, reading, t, t if wall is None else wall, P, dead_zone=0.0)


def test_link_params_validate():
    """Non-positive timeouts and a heartbeat slower than half the timeout are refused."""
    with pytest.raises(ValueError, match="stale_timeout"):
        LinkParams(stale_timeout=0.0)
    with pytest.raises(ValueError, match="heartbeat_period"):
        LinkParams(stale_timeout=0.25, heartbeat_period=0.2)


def test_stale_after_the_timeout_on_the_sim_clock():
    """A message drives for stale_timeout s (sim clock), then the command is zero (STALE)."""
    s, u, src, why = step(LinkState(), 1.0, new=True)
    assert why == HoldReason.LIVE and src == Source.GAMEPAD and u[1] == -1.0
    s, u, _, why = step(s, 1.25)  # age 0.25: not yet older than the timeout
    assert why == HoldReason.LIVE and u[1] == -1.0
    s, u, _, why = step(s, 1.26)
    assert why == HoldReason.STALE and np.all(u == 0.0)
    assert s.age(1.26, 1.26) == pytest.approx(0.26)


def test_stale_on_the_wall_clock_when_the_simulation_lags():
    """The stricter clock counts: 0.3 s of wall time without a message holds at 0.02 s of sim."""
    s, _, _, _ = step(LinkState(), 0.0, wall=100.0, new=True)
    s, u, _, why = step(s, 0.02, wall=100.3)
    assert why == HoldReason.STALE and np.all(u == 0.0)


def test_rearm_needs_neutral_after_a_hold():
    """After a hold, a deflected stick keeps the machine held until it returns to neutral."""
    s, _, _, _ = step(LinkState(), 0.0, new=True, beat=True)
    s, _, _, why = step(s, 0.5)
    assert why == HoldReason.STALE and not s.armed
    s, u, _, why = step(s, 0.52, new=True)  # messages again, stick still forward
    assert why == HoldReason.NEUTRAL and np.all(u == 0.0)
    s, u, _, why = step(s, 0.54, new=True, pad=[0.0] * 4)
    assert why == HoldReason.LIVE and s.armed
    s, u, _, why = step(s, 0.56, new=True)
    assert why == HoldReason.LIVE and u[1] == -1.0


def test_stale_without_heartbeat_resumes_on_the_next_message():
    """Drake's page (no heartbeat) is silent while a stick is still: hold, resume on a change."""
    s, _, _, _ = step(LinkState(), 0.0, new=True)
    s, u, _, why = step(s, 0.5)
    assert why == HoldReason.STALE and np.all(u == 0.0) and s.armed
    s, u, _, why = step(s, 0.52, new=True)
    assert why == HoldReason.LIVE and u[1] == -1.0


def test_lost_gamepad_holds_and_stop_hands_over_to_the_keyboard():
    """A gamepad that disappears holds (LOST); Stop hands over to the keyboard sliders."""
    kb = np.array([0.0, 0.5, 0.0, 0.0])
    s, _, _, _ = step(LinkState(), 0.0, new=True)
    s, u, src, why = step(s, 0.02, new=True, pad=None, keyboard=kb)
    assert why == HoldReason.LOST and src == Source.NONE and np.all(u == 0.0)
    s, u, src, why = step(s, 0.04, pad=None, keyboard=np.zeros(4), stop=True)
    assert src == Source.KEYBOARD and why == HoldReason.LIVE
    s, u, src, why = step(s, 0.06, pad=None, keyboard=kb)
    assert src == Source.KEYBOARD and u[1] == 0.5


def test_keyboard_is_stale_checked_only_after_a_heartbeat():
    """Latched keyboard sliders hold on silence only once the page has shown its heartbeat."""
    kb = np.array([0.25, 0.0, 0.0, 0.0])
    s, u, _, why = step(LinkState(), 0.0, pad=None, keyboard=kb)
    s, u, _, why = step(s, 5.0, pad=None, keyboard=kb)  # no heartbeat ever: Drake's page
    assert why == HoldReason.LIVE and u[0] == 0.25
    s, u, _, why = step(s, 5.02, pad=None, keyboard=kb, new=True, beat=True)
    assert s.heartbeat_seen and why == HoldReason.LIVE
    s, u, _, why = step(s, 5.3, pad=None, keyboard=kb)
    assert why == HoldReason.STALE and np.all(u == 0.0)


def test_closed_connection_holds_at_once():
    """When every browser connection closes (after one was open) the machine holds at once."""
    s, _, _, why = step(LinkState(), 0.0, new=True, conns=1)
    assert why == HoldReason.LIVE and s.connected_seen
    s, u, _, why = step(s, 0.02, conns=0)
    assert why == HoldReason.DISCONNECTED and np.all(u == 0.0)


# ----------------------------------------------------------------------------- device system
# (axes, joint the ISO pattern names, sign of its motion)
CASES = [
    ([-0.9, 0, 0, 0], "swing", +1),
    ([0, 0.9, 0, 0], "stick", +1),
    ([0, 0, 0, -0.9], "boom", -1),
    ([0, 0, 0.9, 0], "bucket", -1),
]


@pytest.mark.parametrize("axes,joint,sign", CASES, ids=[c[1] for c in CASES])
def test_injected_gamepad_moves_the_iso_joint(axes, joint, sign):
    """A stick axis held in Meshcat (with heartbeats) moves exactly the joint the ISO names."""
    meshcat = start_meshcat()
    diagram, handles, _ = build_teleop(meshcat, Scenario())
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    plant_ctx = handles.plant.GetMyContextFromRoot(ctx)
    q0 = handles.plant.GetPositions(plant_ctx).copy()
    inject_gamepad(meshcat, axes)
    for k in range(6):
        inject_heartbeat(meshcat, k + 1)
        sim.AdvanceTo(0.1 * (k + 1))
    dq = handles.plant.GetPositions(plant_ctx) - q0
    k = JOINT_NAMES.index(joint)
    assert np.sign(dq[k]) == sign and abs(dq[k]) > 0.1
    others = [j for j in range(4) if j != k]
    assert np.max(np.abs(dq[others])) < 1e-3


def test_device_holds_when_messages_stop_and_reports_status():
    """The device's command drops to zero once no message came for stale_timeout."""
    meshcat = start_meshcat()
    link = LinkParams(stale_timeout=0.25)
    device = MeshcatOperatorInput(meshcat, period=0.02, link=link, clock=lambda: 0.0)
    sim = Simulator(device)
    ctx = sim.get_mutable_context()
    inject_gamepad(meshcat, [0, 0, 0, -1.0])
    sim.AdvanceTo(0.021)  # ticks at 0 and 0.02 see the message
    np.testing.assert_allclose(device.GetOutputPort("operator_command").Eval(ctx), [0, -1, 0, 0])
    status = device.GetOutputPort("link_status").Eval(ctx)
    assert status[0] == 1.0 and status[3] == 1.0  # live, one message
    sim.AdvanceTo(0.24)  # 0.24 s since the message was seen at t = 0: still live
    assert device.GetOutputPort("operator_command").Eval(ctx)[1] == -1.0
    sim.AdvanceTo(0.261)  # the tick at 0.26: age 0.26 > 0.25
    np.testing.assert_array_equal(device.GetOutputPort("operator_command").Eval(ctx), 0.0)
    status = device.GetOutputPort("link_status").Eval(ctx)
    assert status[0] == 0.0 and status[1] == HoldReason.STALE
    assert status[2] == pytest.approx(0.26)


def test_wall_clock_staleness_in_the_device():
    """With an injected wall clock, a stalled browser holds even if little sim time passed."""
    meshcat = start_meshcat()
    wall = [0.0]
    device = MeshcatOperatorInput(meshcat, period=0.02, clock=lambda: wall[0])
    sim = Simulator(device)
    ctx = sim.get_mutable_context()
    inject_gamepad(meshcat, [0, 0.5, 0, 0])
    sim.AdvanceTo(0.001)
    assert device.GetOutputPort("link_status").Eval(ctx)[0] == 1.0
    wall[0] = 0.3  # the simulation stalled for 0.3 s of wall time; no message came
    sim.AdvanceTo(0.021)
    assert device.GetOutputPort("link_status").Eval(ctx)[1] == HoldReason.STALE
    np.testing.assert_array_equal(device.GetOutputPort("operator_command").Eval(ctx), 0.0)


def test_keyboard_fallback_and_stop_button():
    """Keyboard sliders drive without a gamepad; the Stop button zeroes them."""
    meshcat = start_meshcat()
    diagram, handles, device = build_teleop(meshcat, Scenario())
    sim = Simulator(diagram)
    dev_ctx = device.GetMyContextFromRoot(sim.get_mutable_context())
    meshcat.SetSliderValue("boom", 0.5)
    sim.AdvanceTo(0.05)
    np.testing.assert_allclose(
        device.GetOutputPort("operator_command").Eval(dev_ctx), [0, 0.5, 0, 0]
    )
    assert device.GetOutputPort("input_source").Eval(dev_ctx)[0] == Source.KEYBOARD
    meshcat._InjectWebsocketMessage(umsgpack.packb({"type": "button", "name": STOP_BUTTON}))
    sim.AdvanceTo(0.1)
    np.testing.assert_array_equal(device.GetOutputPort("operator_command").Eval(dev_ctx), 0.0)
    assert meshcat.GetSliderValue("boom") == 0.0


def test_lost_gamepad_gives_zero_command():
    """A gamepad that disappears (no axes) gives a zero command, not the last one."""
    meshcat = start_meshcat()
    diagram, handles, device = build_teleop(meshcat, Scenario())
    sim = Simulator(diagram)
    dev_ctx = device.GetMyContextFromRoot(sim.get_mutable_context())
    inject_gamepad(meshcat, [0, 0, 0, -1.0])
    sim.AdvanceTo(0.1)
    assert device.GetOutputPort("operator_command").Eval(dev_ctx)[1] == pytest.approx(-1.0)
    inject_gamepad(meshcat, [])  # the browser reports a gamepad with no axes: it is gone
    sim.AdvanceTo(0.15)
    np.testing.assert_array_equal(device.GetOutputPort("operator_command").Eval(dev_ctx), 0.0)
    status = device.GetOutputPort("link_status").Eval(dev_ctx)
    assert status[1] == HoldReason.LOST


# ----------------------------------------------------------------------------- gate and log
def test_valve_gate_passes_only_while_live():
    """The gate passes the command when link_status[0] is 1 and gives zeros when it is 0."""
    gate = ValveGate()
    ctx = gate.CreateDefaultContext()
    gate.GetInputPort("command").FixValue(ctx, [0.1, -0.2, 0.3, -0.4])
    gate.GetInputPort("link_status").FixValue(ctx, [1.0, 0.0, 0.01, 5.0])
    np.testing.assert_allclose(
        gate.GetOutputPort("valve_command").Eval(ctx), [0.1, -0.2, 0.3, -0.4]
    )
    gate.GetInputPort("link_status").FixValue(ctx, [0.0, 1.0, 0.3, 5.0])
    np.testing.assert_array_equal(gate.GetOutputPort("valve_command").Eval(ctx), 0.0)


def test_streaming_logger_rows_match_a_log_sink(tmp_path):
    """Every row is on disk as it is made, whole, and equals Drake's VectorLogSink samples."""
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([1.5, -2.25]))
    logger = builder.AddSystem(StreamingCsvLogger([("x", ["a", "b"])], 0.02, clock=lambda: 7.0))
    builder.Connect(src.get_output_port(), logger.GetInputPort("x"))
    sink = LogVectorOutput(src.get_output_port(), builder, 0.02)
    sim = Simulator(builder.Build())
    path = logger.open(tmp_path / "log.csv")
    sim.AdvanceTo(0.5)
    lines = path.read_text().splitlines()  # read while the file is still open
    assert lines[0] == "time,a,b,wall_time"
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    times = sink.FindLog(sim.get_context()).sample_times()
    np.testing.assert_allclose(rows[:, 0], times)
    np.testing.assert_allclose(rows[:, 1:3], [[1.5, -2.25]] * len(times))
    np.testing.assert_allclose(rows[:, 3], 7.0)
    assert logger.rows_written == len(times) == 26
    logger.close()
    with pytest.raises(ValueError, match="duplicated"):
        StreamingCsvLogger([("x", ["a"]), ("y", ["a"])], 0.02)
