"""The teleoperation session: a person at the controls, in every mode, logged and scored like the
simulated operators.

A :class:`TeleopSession` is the closed loop of :func:`sc_drake.sim.closed_loop.add_closed_loop`
(soil, intent predictor, DSC blender, subgoal adjuster, task monitor: exactly as for a
simulated operator) with the person's device (:class:`~sc_drake.systems.teleop.
MeshcatOperatorInput`) in the operator's place, plus four teleop parts:

- a :class:`~sc_drake.systems.teleop.ValveGate` between the blended command and the valves,
  which holds the machine whenever the person's link holds (stale, lost, disconnected);
- a :class:`~sc_drake.systems.teleop.StreamingCsvLogger` writing the log as it goes: the
  identification format (``time``, ``u_<joint>``, ``q_<joint>``) plus velocities, the valve
  command, the blending signals, loads, the monitor's cycle count and the link status
  (:data:`LOG_DOC` lists the columns);
- the HUD (:class:`~sc_drake.viz.hud.TeleopHud`) and a pause button (key P, or the gamepad's
  Start button): a pause freezes the simulation, so pauses count in no cycle time;
- the teleop page (:class:`~sc_drake.viz.hud.TeleopPageServer`), Drake's Meshcat page with a
  heartbeat, so that a stalled browser is told apart from a stick held still.

The session runs in real time (the simulator's target rate) until ``duration`` s, ``cycles``
scored cycles, or Ctrl-C (SIGINT) / SIGTERM, which end it cleanly. The finished log is scored
by :func:`sc_drake.task.monitor.score_log` (the virtual study's code) from its own columns.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.checks import require_count, require_positive
from sc_drake.machine.conventions import COMMAND_COLUMNS, JOINT_NAMES, POSITION_COLUMNS
from sc_drake.sim.builder import add_excavator
from sc_drake.sim.closed_loop import add_closed_loop
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.teleop import MeshcatOperatorInput, StreamingCsvLogger, ValveGate
from sc_drake.task.monitor import CycleResult, MonitorParams, score_log
from sc_drake.teleop.devices import LinkParams

PAUSE_BUTTON = "Pause / resume (P)"
PAUSE_KEY = "KeyP"
#: Standard-layout index of the gamepad's Start button (pause / resume).
START_BUTTON_INDEX = 9
VELOCITY_COLUMNS = tuple(f"v_{j}" for j in JOINT_NAMES)
VALVE_COLUMNS = tuple(f"uv_{j}" for j in JOINT_NAMES)
BLENDED_COLUMNS = tuple(f"ub_{j}" for j in JOINT_NAMES)
LINK_COLUMNS = ("input_live", "hold_reason", "input_age_s", "input_messages")
#: The LCM station's state link (``--station lcm``): live, hold reason, age s, messages.
STATION_LINK_COLUMNS = ("station_live", "station_hold", "station_age_s", "station_messages")
LOG_DOC = """\
time            simulation time, s
u_<joint>       the person's command u_h (device output), [-1, 1]
q_<joint>       joint positions, rad;  v_<joint>  joint rates, rad/s
uv_<joint>      the command at the valves (after the safety gate), [-1, 1]
ub_<joint>      blended command u_b (bsc, bsc_sa); p_star, oem, confidence, target_index too
hold            the adjuster's S flag, 1 inside the AEHR (bsc_sa)
bucket_load_m3, truck_load_m3, spilled_m3   soil volumes, m3
cycle           cycles finished (TaskMonitor); a cycle boundary is where it steps up
input_source    0 none, 1 gamepad, 2 keyboard
input_live      1 the device drives the machine, 0 the machine is held
hold_reason     0 live, 1 stale, 2 gamepad lost, 3 disconnected, 4 waiting for neutral,
                5 no input device
input_age_s     age of the browser's last message, s (inf: none yet)
input_messages  messages seen from the browser
station_live, station_hold, station_age_s, station_messages
                the machine's state link over LCM (--station lcm): 1 live, the hold reason
                (0 live, 1 stale, 2 malformed, 3 none yet), the last state's age (s), states
                received
wall_time       wall clock when the row was written, s since the epoch"""


def build_teleop(meshcat: Meshcat, scenario: Scenario, link: LinkParams | None = None):
    """The bare excavator with the person's device on the valves (no soil, no assistance).

    Returns (diagram, excavator handles, device).
    """
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario, meshcat)
    device = builder.AddNamedSystem(
        "operator_input", MeshcatOperatorInput(meshcat, period=scenario.control_period, link=link)
    )
    builder.Connect(
        device.GetOutputPort("operator_command"), handles.hydraulics.GetInputPort("valve_command")
    )
    return builder.Build(), handles, device


@dataclass(frozen=True)
class TeleopConfig:
    """How a teleop session runs (the mode and everything simulated come from the scenario).

    Attributes:
        cycles: end after this many scored cycles (None: no limit).
        duration: end after this much simulated time, s (None: no limit).
        realtime: the simulator's target real-time rate (1: real time).
        step: simulated time per pass of the session loop, s (the latency of pause, Ctrl-C
            and the end conditions).
        link: the link's safety rules (stale timeout).
    """

    cycles: int | None = None
    duration: float | None = None
    realtime: float = 1.0
    step: float = 0.1
    link: LinkParams = field(default_factory=LinkParams)

    def __post_init__(self) -> None:
        require_count(self, "cycles", optional=True)
        require_positive(self, "duration", optional=True)
        require_positive(self, "realtime", "step")


@dataclass
class TeleopSummary:
    """What a session did.

    Attributes:
        mode: the mode.
        log_path: the log (None if none was written).
        rows: rows written to the log.
        sim_time: simulated time at the end, s.
        active_wall: wall time while running (pauses excluded), s.
        paused_wall: wall time spent paused, s.
        realtime_rate: achieved real-time rate, simulated time / active wall time.
        cycles: cycles scored from the log by :func:`sc_drake.task.monitor.score_log`.
        ended_by: ``duration``, ``cycles``, ``signal`` or ``callback``.
        subgoals_final: the adjusted subgoal set at the end (bsc_sa), else None.
    """

    mode: str
    log_path: Path | None
    rows: int
    sim_time: float
    active_wall: float
    paused_wall: float
    realtime_rate: float
    cycles: list[CycleResult]
    ended_by: str
    subgoals_final: SubgoalSet | None = None

    def to_dict(self) -> dict:
        return {
            "mode": self.mode,
            "log": None if self.log_path is None else str(self.log_path),
            "rows": self.rows,
            "sim_time_s": self.sim_time,
            "active_wall_s": self.active_wall,
            "paused_wall_s": self.paused_wall,
            "realtime_rate": self.realtime_rate,
            "ended_by": self.ended_by,
            "cycles": [
                {
                    "index": c.index,
                    "t_start": c.t_start,
                    "t_end": c.t_end,
                    "cycle_time_s": c.cycle_time,
                    "dirt_kg": c.dirt_kg,
                    "dirt_lb": c.dirt_lb,
                }
                for c in self.cycles
            ],
        }


def read_teleop_log(path: str | Path) -> dict[str, np.ndarray]:
    """A teleop log (CSV) as column name → values (N,).

    Raises:
        ValueError: an empty file, or a row whose length differs from the header's.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    if not lines:
        raise ValueError(f"{path}: empty log")
    names = lines[0].split(",")
    rows = [ln.split(",") for ln in lines[1:] if ln]
    bad = [i for i, r in enumerate(rows) if len(r) != len(names)]
    if bad:
        raise ValueError(f"{path}: data row {bad[0] + 1} has a different number of columns")
    table = np.array(rows, dtype=float).reshape(len(rows), len(names))
    return {name: table[:, k].copy() for k, name in enumerate(names)}


def score_teleop_log(path: str | Path, params: MonitorParams | None = None) -> list[CycleResult]:
    """Cycles of a teleop log, scored by the virtual study's rule (logged swing, truck load)."""
    cols = read_teleop_log(path)
    if cols["time"].size == 0:
        return []
    return score_log(cols["time"], cols["q_swing"], cols["truck_load_m3"], params)


def load_subgoals(path: str | Path):
    """A :class:`~sc_drake.identification.model.SubgoalModel` from its JSON file."""
    from sc_drake.identification.model import SubgoalModel

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"no subgoal file {str(path)!r}")
    return SubgoalModel.load(p)


def _log_sources(parts) -> list:
    """(name, columns, output port) of every signal the session's CSV log writes."""
    station, controller, device = parts.station, parts.controller, parts.operator
    sources = [
        ("operator_command", COMMAND_COLUMNS, device.GetOutputPort("operator_command")),
        ("state", POSITION_COLUMNS + VELOCITY_COLUMNS, station.GetOutputPort("state")),
        ("valve_command", VALVE_COLUMNS, parts.gate.GetOutputPort("valve_command")),
    ]
    assisted = (
        ("blended_command", BLENDED_COLUMNS),
        ("blend_weight", ("p_star",)),
        ("oem", ("oem",)),
        ("confidence", ("confidence",)),
        ("target_index", ("target_index",)),
        ("hold", ("hold",)),
    )
    if parts.predictor is not None:
        sources += [
            (name, cols, controller.GetOutputPort(name))
            for name, cols in assisted
            if controller.HasOutputPort(name)
        ]
    sources += [
        ("bucket_load", ("bucket_load_m3",), station.GetOutputPort("bucket_load")),
        ("truck_load", ("truck_load_m3",), station.GetOutputPort("truck_load")),
        ("spilled", ("spilled_m3",), station.GetOutputPort("spilled")),
        ("cycle", ("cycle",), station.GetOutputPort("cycle")),
        ("input_source", ("input_source",), device.GetOutputPort("input_source")),
        ("link_status", LINK_COLUMNS, device.GetOutputPort("link_status")),
    ]
    if station.HasOutputPort("link_status"):  # a machine over LCM
        sources.append(("station_link", STATION_LINK_COLUMNS, station.GetOutputPort("link_status")))
    return sources


def _add_log_writer(builder: DiagramBuilder, parts, period: float) -> StreamingCsvLogger:
    """Add the session's CSV logger to ``builder``, its inputs connected."""
    sources = _log_sources(parts)
    logger = builder.AddNamedSystem(
        "teleop_log", StreamingCsvLogger([(n, c) for n, c, _ in sources], period)
    )
    for name, _, port in sources:
        builder.Connect(port, logger.GetInputPort(name))
    return logger


def _add_hud(builder: DiagramBuilder, parts, meshcat: Meshcat, cycles: int | None):
    """Add the HUD to ``builder``, its inputs connected (the target and p* when assisted)."""
    from sc_drake.viz.hud import TeleopHud

    station, controller = parts.station, parts.controller
    hud = builder.AddNamedSystem("teleop_hud", TeleopHud(meshcat, parts.scenario.mode, cycles))
    builder.Connect(station.GetOutputPort("state"), hud.GetInputPort("state"))
    builder.Connect(parts.operator.GetOutputPort("link_status"), hud.GetInputPort("link_status"))
    for name in ("cycle", "bucket_load", "truck_load"):
        builder.Connect(station.GetOutputPort(name), hud.GetInputPort(name))
    if parts.predictor is not None:
        for name in ("blend_weight", "target", "target_index"):
            builder.Connect(controller.GetOutputPort(name), hud.GetInputPort(name))
    return hud


class TeleopSession:
    """The closed loop with a person at the controls (see the module docstring).

    Args:
        meshcat: the Meshcat instance the person's browser shows.
        config: :class:`TeleopConfig`.
        scenario: the scenario (default ``Scenario()``): the mode, the machine, the soil, the
            monitor and the shared controller, as for
            :func:`~sc_drake.sim.closed_loop.add_closed_loop`.
        subgoals: the subgoal set or model (required in ``bsc`` and ``bsc_sa``; optional in
            ``manual``, where it is only drawn).
        log_path: the CSV log to write as the session goes (None: no file).
        clock: the wall clock of the link's staleness rule (monotonic s).
    """

    def __init__(
        self,
        meshcat: Meshcat,
        config: TeleopConfig | None = None,
        scenario: Scenario | None = None,
        subgoals=None,
        log_path: str | Path | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.config = config or TeleopConfig()
        scenario = scenario or Scenario()
        self.scenario = scenario
        self.meshcat = meshcat
        self.subgoals = subgoals
        self.log_path = None if log_path is None else Path(log_path)
        period = scenario.control_period
        builder = DiagramBuilder()
        device = MeshcatOperatorInput(meshcat, period=period, link=self.config.link, clock=clock)
        device.set_name("operator_input")
        gate = ValveGate()
        gate.set_name("valve_gate")
        parts = add_closed_loop(builder, scenario, device, subgoals, meshcat, gate=gate)
        builder.Connect(device.GetOutputPort("link_status"), gate.GetInputPort("link_status"))
        self.parts = parts
        self.device = device
        self.gate = gate
        self.logger = _add_log_writer(builder, parts, period)
        self.hud = _add_hud(builder, parts, meshcat, self.config.cycles)
        self.diagram = builder.Build()
        self.diagram.set_name(f"teleop_{scenario.mode}")
        self.simulator = Simulator(self.diagram)
        self.simulator.set_target_realtime_rate(self.config.realtime)
        self.context = self.simulator.get_mutable_context()
        self._station_ctx = parts.station.GetMyContextFromRoot(self.context)
        if PAUSE_BUTTON not in meshcat.GetButtonNames():
            meshcat.AddButton(PAUSE_BUTTON, PAUSE_KEY)
        self._pause_clicks = meshcat.GetButtonClicks(PAUSE_BUTTON)
        self._start_pressed = False
        self.paused = False
        self._stop_requested = False
        self._initialized = False
        meshcat.SetCameraPose(np.array([-0.55, -0.5, 0.55]), np.array([0.3, 0.15, 0.0]))

    # ------------------------------------------------------------------ controls
    @property
    def time(self) -> float:
        """Simulated time now, s."""
        return self.context.get_time()

    def cycles_done(self) -> int:
        """Cycles the task monitor has counted."""
        return int(self.parts.station.GetOutputPort("cycle").Eval(self._station_ctx)[0])

    def request_stop(self) -> None:
        """End the session at the next pass of the loop (what SIGINT does)."""
        self._stop_requested = True

    def _pause_toggled(self) -> bool:
        toggled = False
        clicks = self.meshcat.GetButtonClicks(PAUSE_BUTTON)
        if clicks != self._pause_clicks:
            toggled = (clicks - self._pause_clicks) % 2 == 1
            self._pause_clicks = clicks
        pad = self.meshcat.GetGamepad()
        buttons = pad.button_values
        pressed = pad.index is not None and len(buttons) > START_BUTTON_INDEX
        pressed = pressed and buttons[START_BUTTON_INDEX] > 0.5
        if pressed and not self._start_pressed:
            toggled = not toggled
        self._start_pressed = pressed
        return toggled

    def joint_positions(self) -> np.ndarray:
        """q (4,) rad now."""
        return self.parts.station.GetOutputPort("state").Eval(self._station_ctx)[:4].copy()

    def link_status(self) -> np.ndarray:
        """[live, hold reason, age s, messages] of the person's link now."""
        ctx = self.device.GetMyContextFromRoot(self.context)
        return self.device.GetOutputPort("link_status").Eval(ctx).copy()

    # ------------------------------------------------------------------ run
    def run(self, on_tick: Callable[[TeleopSession], bool | None] | None = None) -> TeleopSummary:
        """Run until the duration, the cycle count, a stop request or SIGINT/SIGTERM.

        ``on_tick(session)`` is called at every pass of the loop (every ``config.step`` of
        simulated time, and every 20 ms of wall time while paused); returning False ends the
        session.
        """
        if self._initialized:
            raise RuntimeError("a TeleopSession runs once; build a new one for the next run")
        cfg = self.config
        handlers = self._install_signal_handlers()
        try:
            if self.log_path is not None:
                self.logger.open(self.log_path)
            self.simulator.Initialize()
            self._initialized = True
            ended_by = self._loop(on_tick, cfg)
        finally:
            self.logger.close()
            self._restore_signal_handlers(handlers)
        cycles = (
            score_teleop_log(self.log_path, self.parts.monitor.params)
            if self.log_path is not None
            else []
        )
        final = None
        adjuster = self.parts.adjuster
        if adjuster is not None:
            final = adjuster.get_subgoals(adjuster.GetMyContextFromRoot(self.context))
        active = self._active_wall
        return TeleopSummary(
            mode=self.scenario.mode,
            log_path=self.log_path,
            rows=self.logger.rows_written,
            sim_time=self.time,
            active_wall=active,
            paused_wall=self._paused_wall,
            realtime_rate=self._active_sim / active if active > 0 else math.inf,
            cycles=cycles,
            ended_by=ended_by,
            subgoals_final=final,
        )

    def _loop(self, on_tick, cfg: TeleopConfig) -> str:
        self._active_wall = self._paused_wall = self._active_sim = 0.0
        seg_wall, seg_sim = time.perf_counter(), self.time

        def close_segment() -> None:
            self._active_wall += time.perf_counter() - seg_wall
            self._active_sim += self.time - seg_sim

        while True:
            if on_tick is not None and on_tick(self) is False:
                ended_by = "callback"
                break
            if self._stop_requested:
                ended_by = "signal"
                break
            if self._pause_toggled():
                self.paused = not self.paused
                self.hud.set_paused(self.paused)
                if self.paused:
                    close_segment()
                    pause_start = time.perf_counter()
                else:
                    self._paused_wall += time.perf_counter() - pause_start
                    self.device.disarm(self.device.GetMyMutableContextFromRoot(self.context))
                    self.simulator.ResetStatistics()  # real-time pacing restarts from now
                    seg_wall, seg_sim = time.perf_counter(), self.time
            if self.paused:
                time.sleep(0.02)
                continue
            t = self.time
            if cfg.duration is not None and t >= cfg.duration - 1e-9:
                ended_by = "duration"
                break
            if cfg.cycles is not None and self.cycles_done() >= cfg.cycles:
                ended_by = "cycles"
                break
            target = (math.floor(t / cfg.step + 1e-6) + 1) * cfg.step  # no drift
            if cfg.duration is not None:
                target = min(target, cfg.duration)
            self.simulator.AdvanceTo(target)
        if self.paused:
            self._paused_wall += time.perf_counter() - pause_start
        else:
            close_segment()
        return ended_by

    def _install_signal_handlers(self):
        if threading.current_thread() is not threading.main_thread():
            return None

        def handler(signum, frame) -> None:
            self.request_stop()
            # a second Ctrl-C interrupts at once
            signal.signal(signal.SIGINT, signal.default_int_handler)

        return {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}

    @staticmethod
    def _restore_signal_handlers(handlers) -> None:
        if handlers:
            for s, h in handlers.items():
                signal.signal(s, h)
