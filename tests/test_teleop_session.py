"""Teleop sessions (``sc-drake teleop``) and the HUD / teleop page: a person at the controls.

Headless: a scripted person drives through injected gamepad messages (in process) or through a
real websocket client that behaves like the teleop page (subprocess runs of the CLI); one test
runs the teleop page in headless Chromium when it is installed.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

import sc_drake.cli as cli
import sc_drake.cli.teleop as cli_teleop
from sc_drake.identification.logio import read_log
from sc_drake.identification.model import HAND_CYCLE, SubgoalModel, cyclic_model
from sc_drake.machine.conventions import COMMAND_COLUMNS, POSITION_COLUMNS
from sc_drake.sim.scenario import Scenario, load_scenario
from sc_drake.sim.teleop_session import (
    PAUSE_BUTTON,
    TeleopConfig,
    TeleopSession,
    build_teleop,
    read_teleop_log,
    score_teleop_log,
)
from sc_drake.systems.teleop import HEARTBEAT
from sc_drake.task.monitor import score_log
from sc_drake.teleop.devices import HoldReason, LinkParams, iso_axes
from sc_drake.teleop.page_client import TeleopPageClient, gamepad_message, sweep
from sc_drake.viz.hud import (
    ROOT,
    TeleopPageServer,
    patch_meshcat_page,
    status_text,
    teleop_page_html,
)
from sc_drake.viz.meshcat import start_meshcat

ROOT_DIR = Path(__file__).resolve().parent.parent
PERIOD = Scenario().control_period
TIMEOUT = LinkParams().stale_timeout
#: The stated stop latency: a message is seen at the next tick and judged at the tick after
#: the timeout, so the command is zero at most stale_timeout + 2 control periods after it.
STOP_BOUND = TIMEOUT + 2 * PERIOD

SUBGOALS = HAND_CYCLE


@pytest.fixture(scope="module")
def subgoal_model() -> SubgoalModel:
    """The hand-made subgoal model: cyclic order, small covariances."""
    return cyclic_model(SUBGOALS)


@pytest.fixture(scope="module")
def subgoal_file(subgoal_model, tmp_path_factory) -> Path:
    return subgoal_model.save(tmp_path_factory.mktemp("subgoals") / "subgoals.json")


class ScriptedPerson:
    """Steers toward each subgoal in turn (a person following the task), as gamepad axes."""

    def __init__(self, subgoals: np.ndarray, tolerance: float = 0.05) -> None:
        self.subgoals = np.asarray(subgoals)
        self.tolerance = tolerance
        self.index = 0

    def command(self, q: np.ndarray) -> np.ndarray:
        goal = self.subgoals[self.index]
        if np.max(np.abs(goal - q)) < self.tolerance:
            self.index = (self.index + 1) % len(self.subgoals)
            goal = self.subgoals[self.index]
        e = goal - q
        u = np.clip(3.0 * e, -0.8, 0.8)
        return np.where(np.abs(e) > 0.015, np.sign(e) * np.maximum(np.abs(u), 0.3), 0.0)


def inject(meshcat: Meshcat, msg: dict) -> None:
    meshcat._InjectWebsocketMessage(umsgpack.packb(msg))


class Injector:
    """What the teleop page sends, injected: the gamepad state and a heartbeat, per call."""

    def __init__(self, meshcat: Meshcat) -> None:
        self.meshcat = meshcat
        self.beats = 0

    def send(self, axes) -> None:
        self.beats += 1
        inject(self.meshcat, gamepad_message(axes))
        inject(self.meshcat, {"type": "slider", "name": HEARTBEAT, "value": self.beats % 1000})


# ----------------------------------------------------------------------------- in process
@pytest.mark.slow
def test_bsc_sa_teleop_assists_holds_logs_and_round_trips_identify(
    subgoal_file, subgoal_model, tmp_path, monkeypatch, capsys
):
    """`teleop --mode bsc_sa`: p* > 0 toward subgoals, AEHR holds, log → identify and score."""
    meshcat = start_meshcat()
    monkeypatch.setattr(cli_teleop, "start_meshcat", lambda port: meshcat)
    person = ScriptedPerson(SUBGOALS)
    injector = Injector(meshcat)
    original_run = TeleopSession.run
    sessions = []

    def run_with_person(self, on_tick=None):
        sessions.append(self)
        return original_run(
            self, lambda s: injector.send(iso_axes(person.command(s.joint_positions())))
        )

    monkeypatch.setattr(TeleopSession, "run", run_with_person)
    log = tmp_path / "run.csv"
    argv = ["teleop", "--mode", "bsc_sa", "--subgoals", str(subgoal_file), "--duration", "20"]
    argv += ["--realtime", "1000", "--log", str(log), "--out", str(tmp_path)]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "ended by duration" in out and "Teleop page" in out
    assert load_scenario(tmp_path / "scenario.yaml").mode == "bsc_sa"  # the run's scenario

    cols = read_teleop_log(log)
    session = sessions[0]
    # the streamed log holds exactly the closed loop's samples (same times, same states)
    sink = session.parts.logs["state"].FindLog(session.context)
    np.testing.assert_allclose(cols["time"], sink.sample_times())
    np.testing.assert_allclose(cols["q_swing"], sink.data()[0], atol=1e-9)
    assert cols["time"][-1] == pytest.approx(20.0)
    # the person's link stayed live throughout (no spurious holds)
    assert np.all(cols["input_live"][1:] == 1.0)
    # assistance acts: where the person's command points toward the predicted target (OEM
    # ω > 0), p* > 0 and the valves get a command different from the person's. Under the
    # clamped OEM of `paper` the machine is slowed to (1 - p*) on ticks that point away from
    # the prediction, so the scripted person spends more of the 20 s there (measured: a third
    # of the ticks point toward it; more than half under the earlier signed, full-edge preset)
    toward = cols["oem"] > 0.1
    assert toward.mean() > 0.2
    assert (cols["p_star"][toward] > 0).mean() > 0.9
    u = np.stack([cols[c] for c in COMMAND_COLUMNS], axis=1)
    uv = np.stack([cols[f"uv_{c[2:]}"] for c in COMMAND_COLUMNS], axis=1)
    assert np.median(np.linalg.norm(uv - u, axis=1)[toward]) > 0.02
    # the AEHR logic runs: hold goes to 1, and eq. 18 moved subgoals
    assert cols["hold"].max() == 1.0 and 0.02 < cols["hold"].mean() < 0.9
    final = SubgoalModel.load(tmp_path / "teleop_bsc_sa_subgoals_final.json")
    assert np.max(np.abs(final.subgoals - subgoal_model.subgoals)) > 1e-3
    # scored by the virtual study's code, from the log's own columns
    summary = json.loads((tmp_path / "teleop_bsc_sa_summary.json").read_text())
    cycles = score_log(cols["time"], cols["q_swing"], cols["truck_load_m3"])
    assert len(cycles) >= 1 and cols["cycle"].max() == len(cycles)
    assert [c["cycle_time_s"] for c in summary["cycles"]] == [c.cycle_time for c in cycles]
    assert cols["truck_load_m3"].max() > 0
    # the log goes straight into `sc-drake identify`
    model_path = tmp_path / "identified.json"
    argv = ["identify", str(log), "--time-col", "time", "--command-cols"]
    argv += [",".join(COMMAND_COLUMNS), "--state-cols", ",".join(POSITION_COLUMNS)]
    assert cli.main([*argv, "--out", str(model_path)]) == 0
    model = SubgoalModel.load(model_path)
    assert model.n_subgoals >= 2 and model.state_names == POSITION_COLUMNS


@pytest.mark.slow
def test_protocol_by_a_person_demonstrate_identify_then_assist(tmp_path, monkeypatch):
    """Manual demonstration → `sc-drake identify` → BSC with the identified subgoals."""
    meshcat = start_meshcat()
    monkeypatch.setattr(cli_teleop, "start_meshcat", lambda port: meshcat)
    person, injector = ScriptedPerson(SUBGOALS), Injector(meshcat)
    original_run = TeleopSession.run

    def run_with_person(self, on_tick=None):
        return original_run(
            self, lambda s: injector.send(iso_axes(person.command(s.joint_positions())))
        )

    monkeypatch.setattr(TeleopSession, "run", run_with_person)
    demo = tmp_path / "demo.csv"
    argv = ["teleop", "--cycles", "3", "--realtime", "1000", "--log", str(demo)]
    assert cli.main([*argv, "--out", str(tmp_path)]) == 0
    assert len(score_teleop_log(demo)) == 3
    model_path = tmp_path / "subgoals.json"
    argv = ["identify", str(demo), "--time-col", "time", "--command-cols"]
    argv += [",".join(COMMAND_COLUMNS), "--state-cols", ",".join(POSITION_COLUMNS)]
    assert cli.main([*argv, "--out", str(model_path)]) == 0
    model = SubgoalModel.load(model_path)
    # the demonstration's dump pose over the truck is among the identified subgoals
    assert np.min(np.linalg.norm(model.subgoals - SUBGOALS[4], axis=1)) < 0.25
    meshcat2 = start_meshcat()
    monkeypatch.setattr(cli_teleop, "start_meshcat", lambda port: meshcat2)
    injector.meshcat = meshcat2
    trial = tmp_path / "bsc.csv"
    argv = ["teleop", "--mode", "bsc", "--subgoals", str(model_path), "--duration", "10"]
    assert cli.main([*argv, "--realtime", "1000", "--log", str(trial), "--out", str(tmp_path)]) == 0
    cols = read_teleop_log(trial)
    assert (cols["p_star"] > 0).mean() > 0.5


def test_stopped_messages_hold_the_machine_within_the_stated_time(subgoal_model, tmp_path):
    """Stop sending: u_h and the valve command are zero within STOP_BOUND and stay zero."""
    meshcat = start_meshcat()
    cfg = TeleopConfig(duration=4.0, realtime=1e6, step=PERIOD)
    session = TeleopSession(
        meshcat,
        cfg,
        Scenario(mode="bsc_sa"),
        subgoals=subgoal_model,
        log_path=tmp_path / "s.csv",
        clock=lambda: 0.0,
    )
    injector = Injector(meshcat)
    t_stop = 2.0
    resumed = {}

    def tick(s):
        t = s.time
        if t < t_stop - 1e-9:
            injector.send(iso_axes([0.0, 0.6, 0.0, 0.0]))  # boom up, held
        elif t >= 3.0 - 1e-9:  # the browser comes back: the stick is still up, then centred
            injector.send(iso_axes([0.0, 0.6, 0.0, 0.0]) if t < 3.3 else [0.0] * 4)
            resumed.setdefault("t", t)

    summary = session.run(tick)
    assert summary.ended_by == "duration"
    c = read_teleop_log(tmp_path / "s.csv")
    t = c["time"]
    uv = np.stack([c[f"uv_{j}"] for j in ("swing", "boom", "stick", "bucket")], axis=1)
    last_send = t_stop - PERIOD  # the last message went out before the tick at t_stop - P
    live_rows = (t > 0.1) & (t < last_send + TIMEOUT)
    assert np.all(c["u_boom"][live_rows] == pytest.approx(0.6))
    held = (t >= last_send + STOP_BOUND) & (t < 3.0)
    assert np.all(c["u_boom"][held] == 0.0) and np.all(uv[held] == 0.0)
    assert np.all(c["hold_reason"][held] == HoldReason.STALE)
    first_zero = t[(t > last_send) & (c["u_boom"] == 0.0)][0]
    latency = first_zero - last_send
    assert TIMEOUT < latency <= STOP_BOUND + 1e-9
    # the machine stops: the boom's rate decays to ~0 within the spool lag
    assert np.all(np.abs(c["v_boom"][(t > first_zero + 0.3) & (t < 3.0)]) < 1e-2)
    # when messages come back with the stick still deflected, it holds until neutral
    back = (t > 3.05) & (t < 3.3)
    assert np.all(c["hold_reason"][back] == HoldReason.NEUTRAL) and np.all(uv[back] == 0.0)
    assert np.all(c["input_live"][t > 3.4] == 1.0)
    print(f"stop latency (sim clock): {latency:.3f} s (bound {STOP_BOUND:.2f} s)")


def test_pause_freezes_the_simulation_and_resumes_at_neutral(tmp_path):
    """P pauses (simulation frozen, HUD says PAUSED), P resumes; the stick must be re-centred."""
    meshcat = start_meshcat()
    session = TeleopSession(
        meshcat, TeleopConfig(duration=2.0, realtime=1e6), log_path=tmp_path / "p.csv"
    )
    injector = Injector(meshcat)
    seen = {"paused_passes": 0, "labels": set()}

    def tick(s):
        injector.send(iso_axes([0.0, 0.6, 0.0, 0.0]) if s.time < 1.5 else [0.0] * 4)
        if s.paused:
            seen["paused_passes"] += 1
            seen["labels"].add(s.hud.label)
            seen.setdefault("t", s.time)
            assert s.time == seen["t"]  # frozen
            if seen["paused_passes"] == 15:  # ≈ 0.3 s of wall time
                inject(meshcat, {"type": "button", "name": PAUSE_BUTTON})
        elif s.time >= 1.0 - 1e-9 and "pressed" not in seen:
            seen["pressed"] = True
            inject(meshcat, {"type": "button", "name": PAUSE_BUTTON})

    summary = session.run(tick)
    assert summary.paused_wall >= 0.25 and summary.ended_by == "duration"
    assert seen["labels"] == {status_text("manual", 0, True)[0]}
    c = read_teleop_log(tmp_path / "p.csv")
    assert np.allclose(np.diff(c["time"]), PERIOD)  # no gap and no repeat in simulated time
    k = np.argmax(np.diff(c["wall_time"]))
    assert np.diff(c["wall_time"])[k] >= 0.25 and c["time"][k] == pytest.approx(1.0, abs=0.05)
    after = (c["time"] > c["time"][k] + 0.05) & (c["time"] < 1.5)
    assert np.all(c["hold_reason"][after] == HoldReason.NEUTRAL)  # stick still up: held
    assert np.all(c["input_live"][c["time"] > 1.55] == 1.0)


def test_hud_shows_mode_status_and_readouts(subgoal_model):
    """The HUD's status line, lamp and read-outs follow the mode, the link and the loads."""
    meshcat = start_meshcat()
    session = TeleopSession(
        meshcat,
        TeleopConfig(duration=0.5, realtime=1e6),
        Scenario(mode="bsc"),
        subgoals=subgoal_model,
    )
    injector = Injector(meshcat)
    session.run(lambda s: injector.send(iso_axes([0.0, 0.5, 0.0, 0.0])))
    hud = session.hud
    assert hud.label == "STATUS: ASSISTANCE ON (bsc)" and hud.lamp == "assist"
    r = hud.readouts()
    assert r["session time s"] == pytest.approx(0.5, abs=0.11)
    assert r["cycles done"] == 0.0 and 0.0 <= r["p* blend weight"] <= 1.0
    visible = {
        name: umsgpack.unpackb(meshcat._GetPackedProperty(f"{ROOT}/lamp/{name}", "visible"))
        for name in ("assist", "manual", "hold", "paused")
    }
    assert [n for n, v in visible.items() if v["value"]] == ["assist"]
    assert meshcat.HasPath(f"{ROOT}/target_line")
    # manual: assistance off, shown as such
    meshcat2 = start_meshcat()
    manual = TeleopSession(meshcat2, TeleopConfig(duration=0.2, realtime=1e6))
    manual.run()  # no device messages at all: the keyboard drives, at zero
    assert manual.hud.label == "STATUS: ASSISTANCE OFF (manual)" and manual.hud.lamp == "manual"
    assert status_text("bsc_sa", HoldReason.STALE, False) == (
        "STATUS: HOLD: no signal from the browser",
        "hold",
    )


def test_teleop_config_and_cli_errors(tmp_path, capsys):
    """Bad settings are refused: assisted modes need subgoals; a missing file is named."""
    with pytest.raises(ValueError, match="mode"):
        Scenario(mode="auto")
    with pytest.raises(ValueError, match="cycles"):
        TeleopConfig(cycles=0)
    assert cli.main(["teleop", "--mode", "bsc", "--duration", "0.1"]) == 2
    assert "needs --subgoals" in capsys.readouterr().err
    missing = str(tmp_path / "none.json")
    with pytest.raises(SystemExit) as exit_info:  # refused while parsing, before any work
        cli.main(["teleop", "--mode", "bsc", "--subgoals", missing])
    assert exit_info.value.code == 2
    assert "none.json" in capsys.readouterr().err


def test_cycles_end_the_session(subgoal_model, tmp_path):
    """--cycles N ends the session at the N-th scored cycle; the score comes from the log."""
    meshcat = start_meshcat()
    cfg = TeleopConfig(cycles=1, realtime=1e6, duration=60.0)
    session = TeleopSession(meshcat, cfg, log_path=tmp_path / "c.csv")
    person, injector = ScriptedPerson(SUBGOALS), Injector(meshcat)
    summary = session.run(lambda s: injector.send(iso_axes(person.command(s.joint_positions()))))
    assert summary.ended_by == "cycles" and len(summary.cycles) == 1
    assert summary.cycles == score_teleop_log(tmp_path / "c.csv")
    assert summary.sim_time < 30.0 and summary.cycles[0].dirt_kg > 0


# ----------------------------------------------------------------------------- teleop page
def test_teleop_page_patch_of_drakes_page():
    """The live Drake page gets the base URL, the websocket URL and the heartbeat call."""
    meshcat = start_meshcat()
    page = teleop_page_html(meshcat, heartbeat_period=0.05)
    assert f'<base href="{meshcat.web_url()}/">' in page
    assert f"url = '{meshcat.ws_url()}';" in page
    assert "function animate() {\n      sc_drake_heartbeat();" in page
    assert f"'name': '{HEARTBEAT}'" in page and "< 50) return;" in page
    assert page.index("function sc_drake_heartbeat") < page.index("function animate()")
    assert "viewer.gui.open();" in page  # the status line and read-outs are in view
    assert "setInterval(() => { handle_gamepads(); sc_drake_heartbeat(); }, 50);" in page
    with pytest.raises(ValueError, match="expected one"):
        patch_meshcat_page("<html><head></head></html>", "http://x", "ws://x")


class CliProcess:
    """``python -m sc_drake teleop ...`` in a subprocess, its stdout collected."""

    def __init__(self, args: list[str]) -> None:
        env = {**os.environ, "PYTHONPATH": str(ROOT_DIR), "PYTHONUNBUFFERED": "1"}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "sc_drake", "teleop", *args],
            cwd=ROOT_DIR,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)

    def wait_for(self, text: str, timeout: float = 60.0) -> str:
        deadline = time.time() + timeout
        while time.time() < deadline:
            for line in self.lines:
                if text in line:
                    return line
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f"no {text!r} in the output:\n{''.join(self.lines)}")

    def ws_url(self) -> str:
        http_url = self.wait_for("Meshcat: http://").split("Meshcat: ")[1].strip()
        return http_url.replace("http://", "ws://")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(10)


def wait_rows(path: Path, sim_time: float, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if path.exists():
            lines = path.read_text().splitlines()
            if len(lines) > 2 and float(lines[-1].split(",")[0]) >= sim_time:
                return
        time.sleep(0.05)
    raise AssertionError(f"{path}: no row at {sim_time} s within {timeout} s")


@pytest.mark.slow
def test_killed_session_leaves_a_complete_log_and_stale_link_holds(subgoal_file, tmp_path):
    """SIGKILL mid-run: every row up to the kill is in the file; silence held within bound."""
    log = tmp_path / "killed.csv"
    args = ["--mode", "bsc_sa", "--subgoals", str(subgoal_file), "--log", str(log)]
    proc = CliProcess([*args, "--out", str(tmp_path)])
    try:
        page = TeleopPageClient(proc.ws_url())
        stop = threading.Event()
        thread = page.stream(sweep, 30.0, stop)
        wait_rows(log, 1.0)
        t0 = float(log.read_text().splitlines()[-1].split(",")[0])
        wait_rows(log, t0 + 4.0)
        stop.set()
        thread.join()
        last_send = page.last_send  # the browser stalls: connection open, nothing sent
        wait_rows(log, float(log.read_text().splitlines()[-1].split(",")[0]) + 1.0)
        proc.proc.send_signal(signal.SIGKILL)
        killed_at = time.time()
        proc.kill()
        page.close()
    finally:
        proc.kill()
    assert proc.proc.returncode == -signal.SIGKILL
    lines = log.read_text().splitlines()
    header = lines[0].split(",")
    assert all(len(ln.split(",")) == len(header) for ln in lines[1:])  # whole rows only
    c = read_teleop_log(log)
    assert np.allclose(np.diff(c["time"]), PERIOD)  # every tick, none missing
    assert killed_at - c["wall_time"][-1] < 0.5  # rows right up to the kill
    # the human demonstration part reads as an identification log
    demo = read_log(log, "time", COMMAND_COLUMNS, POSITION_COLUMNS)
    assert demo.n_samples == len(c["time"])
    # the stalled page held the machine within the stated bound: on the simulation clock
    # (the machine moves only as simulated time passes) from the tick that saw the last
    # message, and on the wall clock from the last send (plus the loop's scheduling delay)
    held = c["wall_time"] > last_send
    first = np.flatnonzero(held & (c["input_live"] == 0.0))[0]
    seen = np.flatnonzero(np.diff(c["input_messages"]) > 0)[-1] + 1
    sim_latency = c["time"][first] - c["time"][seen]
    wall_latency = c["wall_time"][first] - last_send
    after = np.arange(len(c["time"])) >= first
    assert np.all(c["hold_reason"][after] == HoldReason.STALE)
    for j in ("swing", "boom", "stick", "bucket"):
        assert np.all(c[f"u_{j}"][after] == 0.0) and np.all(c[f"uv_{j}"][after] == 0.0)
    assert sim_latency <= TIMEOUT + PERIOD + 1e-9  # (earlier if the simulation lags)
    assert wall_latency <= STOP_BOUND + 0.1, wall_latency
    print(
        f"stop latency (websocket): {sim_latency:.3f} s simulated from the tick that saw the "
        f"last message, {wall_latency:.3f} s wall from its send; rows {len(c['time'])}"
    )


@pytest.mark.slow
def test_sigint_ends_the_session_cleanly(tmp_path):
    """Ctrl-C (SIGINT): exit code 0, the summary written, the log complete to the last tick."""
    log = tmp_path / "int.csv"
    proc = CliProcess(["--log", str(log), "--out", str(tmp_path)])
    try:
        proc.wait_for("Safety:")
        wait_rows(log, 1.0)
        proc.proc.send_signal(signal.SIGINT)
        proc.proc.wait(30)
    finally:
        proc.kill()
    out = "".join(proc.lines)
    assert proc.proc.returncode == 0, out
    assert "ended by signal" in out and "Traceback" not in out
    summary = json.loads((tmp_path / "teleop_manual_summary.json").read_text())
    c = read_teleop_log(log)
    assert summary["rows"] == len(c["time"]) and summary["ended_by"] == "signal"
    assert summary["sim_time_s"] - c["time"][-1] < PERIOD + 1e-9


@pytest.mark.slow
def test_assisted_session_over_a_websocket_runs_its_duration_with_the_link_live(
    subgoal_file, tmp_path
):
    """A 30 s bsc_sa session at target rate 1, driven over a websocket: it runs to its duration,
    the assistance acts and the link stays live. (The achieved real-time rate is a figure of
    the machine, measured by ``benchmarks/realtime.py``.)"""
    log = tmp_path / "rt.csv"
    args = ["--mode", "bsc_sa", "--subgoals", str(subgoal_file), "--log", str(log)]
    proc = CliProcess([*args, "--duration", "30", "--out", str(tmp_path)])
    try:
        page = TeleopPageClient(proc.ws_url())
        stop = threading.Event()
        page.stream(sweep, 30.0, stop)
        proc.proc.wait(120)
        stop.set()
        page.close()
    finally:
        proc.kill()
    out = "".join(proc.lines)
    assert proc.proc.returncode == 0, out
    summary = json.loads((tmp_path / "teleop_bsc_sa_summary.json").read_text())
    c = read_teleop_log(log)
    assert summary["sim_time_s"] == pytest.approx(30.0) and summary["ended_by"] == "duration"
    assert summary["rows"] == len(c["time"])
    assert np.allclose(np.diff(c["time"]), PERIOD)  # every tick logged, none missing
    assert c["p_star"].max() > 0  # assistance was on and acting
    # with the page streaming, the link never went stale under the real-time load
    connected = c["input_messages"] > 0
    live = c["input_live"][connected].mean()
    print(f"link live {live:.4f} of the rows after the page connected")
    assert connected.mean() > 0.8 and live >= 0.99


# ----------------------------------------------------------------------------- browser
# A gamepad whose left stick is centred for the first 5 s of the page (while it loads the
# scene, which may stall it), then held perfectly still at half travel back (stick in).
FAKE_GAMEPAD_JS = """<script>
  Object.defineProperty(navigator, 'getGamepads', {value: () => [{index: 0, connected: true,
    axes: [0, performance.now() > 5000 ? 0.5 : 0, 0, 0],
    buttons: Array.from({length: 17}, () => ({value: 0}))}]});
</script>
"""


@pytest.mark.browser
def test_teleop_page_in_a_real_browser_keeps_a_still_stick_live_and_a_frozen_one_held(chromium):
    """Headless Chromium on the teleop page: a still stick stays live; SIGSTOP holds it."""
    from browser_util import HeadlessChromium

    meshcat = start_meshcat()
    # Headless Chromium renders in software here: on this loaded 2-core machine its page
    # stalls for up to ~0.6 s at times (measured), which the default 0.25 s would rightly
    # hold on; the mechanism is tested with a 1 s timeout.
    link = LinkParams(stale_timeout=1.0)
    diagram, _, device = build_teleop(meshcat, Scenario(), link)
    page = teleop_page_html(meshcat).replace("<script>", FAKE_GAMEPAD_JS + "<script>", 1)
    server = TeleopPageServer(page)
    browser = HeadlessChromium(800, 600, binary=chromium).start()
    sim = Simulator(diagram)
    sim.set_target_realtime_rate(1.0)
    ctx = device.GetMyContextFromRoot(sim.get_mutable_context())
    status = device.GetOutputPort("link_status")
    try:
        browser.navigate(server.url, wait_load=False)  # the simulation runs while it loads
        command = device.GetOutputPort("operator_command")
        deadline = time.time() + 60
        while command.Eval(ctx)[2] < 0.4 and time.time() < deadline:  # page up, stick in
            sim.AdvanceTo(sim.get_context().get_time() + 0.1)
        assert command.Eval(ctx)[2] > 0.4, status.Eval(ctx)
        live = []
        for _ in range(20):  # 2 s with the stick held perfectly still
            sim.AdvanceTo(sim.get_context().get_time() + 0.1)
            live.append(status.Eval(ctx)[0])
        assert all(live), live
        assert command.Eval(ctx)[2] > 0.4  # still driving the stick in
        browser.signal_group(signal.SIGSTOP)  # the browser freezes; its socket stays open
        frozen_at = time.monotonic()
        while status.Eval(ctx)[0] == 1.0 and time.monotonic() - frozen_at < 5:
            sim.AdvanceTo(sim.get_context().get_time() + PERIOD)
        latency = time.monotonic() - frozen_at
        assert status.Eval(ctx)[1] == HoldReason.STALE
        assert np.all(command.Eval(ctx) == 0.0)
        assert meshcat.GetNumActiveConnections() >= 1  # a stall, not a disconnection
        assert latency <= link.stale_timeout + 2 * PERIOD + 0.1, latency
        print(f"stalled-browser hold latency (Chromium, SIGSTOP): {latency:.3f} s")
    finally:
        if browser.alive():
            browser.signal_group(signal.SIGKILL)
        browser.close()
        server.close()
