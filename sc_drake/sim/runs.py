"""Runs of the closed loop with a simulated operator: trials, demonstrations, their logs.

A **trial** is one operator doing ``cycles`` cycles in the scenario's mode on a (fresh or
given) trench; it ends when the operator has finished its cycles or after a time limit (every
cycle has its own timeout in the operator model, so a trial always ends).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator, SimulatorStatus
from pydrake.systems.framework import EventStatus

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.checks import require_count, require_positive
from sc_drake.machine.conventions import COMMAND_COLUMNS, JOINT_NAMES, POSITION_COLUMNS
from sc_drake.operators.params import SkillParams
from sc_drake.operators.records import CycleRecord
from sc_drake.sim.closed_loop import build_closed_loop
from sc_drake.sim.run_document import OperatorConfig
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.operator_system import OperatorModel
from sc_drake.task.monitor import CycleResult

#: A Meshcat camera that frames the machine, the trench and the truck, m.
CAMERA_POSITION = (0.9, -0.6, 0.5)
CAMERA_TARGET = (0.25, 0.2, 0.12)


@dataclass(frozen=True)
class CycleSnapshot:
    """What the trench and the subgoal set were when an operator cycle began.

    Taken at the first 0.5 s check after the operator starts the cycle (the arm is then back
    over the trench, not digging).

    Attributes:
        cycle: the operator's cycle index (0-based) that began.
        time: simulated time of the snapshot, s.
        dig_line_x: x of the samples along the dig line (near to far end), (n,), m.
        dig_line_z: surface height there, averaged over the bucket width, (n,), m.
        subgoals: the subgoal set in force, (K, 4) rad (the adjusted one in bsc_sa), or None
            in manual.
    """

    cycle: int
    time: float
    dig_line_x: np.ndarray
    dig_line_z: np.ndarray
    subgoals: np.ndarray | None


def dig_line_profile(terrain, task, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Surface heights along the dig line, (x (n,), z (n,)) m, each z the mean over the
    bucket's width (as the operator perceives it)."""
    from sc_drake.operators.plan import perceive_surface

    xs = np.linspace(task.dig_x_near, task.dig_x_far, n)
    zs = np.array(
        [perceive_surface(terrain, float(x), task.dig_y, task.geometry.bucket_width) for x in xs]
    )
    return xs, zs


@dataclass(frozen=True)
class TrialResult:
    """What a trial produced (plain data: it pickles, for worker processes).

    Attributes:
        scenario: the scenario the trial ran (its mode, machine, soil, shared control).
        operator: the operator's name.
        seed: the operator's seed.
        cycles: cycles scored by the TaskMonitor rule (observation), in order.
        operator_cycles: the operator's own cycle records (targets per phase, outcome).
        logs: signal name → (t (N,), values (N, n)).
        subgoals_initial, subgoals_final: the subgoal set before and after (bsc_sa changes it).
        heights_initial, heights_final: the terrain heightmap before and after, m, (nx, ny).
        sim_time: simulated time, s.
        wall_time: wall-clock time of the simulation loop, s.
        snapshots: the trench and the subgoal set as each operator cycle began.
    """

    scenario: Scenario
    operator: str
    seed: int
    cycles: list[CycleResult]
    operator_cycles: list[CycleRecord]
    logs: dict[str, tuple[np.ndarray, np.ndarray]]
    subgoals_initial: SubgoalSet | None
    subgoals_final: SubgoalSet | None
    heights_initial: np.ndarray
    heights_final: np.ndarray
    sim_time: float
    wall_time: float
    snapshots: list[CycleSnapshot] = field(default_factory=list)

    @property
    def mode(self) -> str:
        """``manual``, ``bsc`` or ``bsc_sa``."""
        return self.scenario.mode

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


@dataclass(frozen=True)
class TrialSpec:
    """What a trial is: who operates, how long, on which trench.

    The runtime counterpart of a run document's
    :class:`~sc_drake.sim.run_document.OperatorConfig` (:meth:`from_operator` makes one from
    it). Both exist because they hold different things: an ``OperatorConfig`` names an
    operator in YAML (a spec string, a seed, a cycle count), while a trial takes the skill
    parameters themselves — also those no spec names, such as a novice sampled from a
    calibrated population or a changed copy of one — and an initial terrain array, a time
    limit and the trench reset, which a run document does not hold.

    Attributes:
        skill: the simulated operator's skill parameters.
        seed: the operator's behaviour seed.
        cycles: cycles the operator does (an integer >= 1).
        heights: initial terrain, m, (nx, ny) (None: the scenario's fresh trench).
        time_limit: hard limit on simulated time, s (None: the operator's cycle timeout ×
            cycles + 10 s).
        reset_trench_each_cycle: restore the initial terrain whenever a cycle ends (the
            control experiment against subgoal creep: nothing changes from cycle to cycle).
    """

    skill: SkillParams
    seed: int
    cycles: int
    heights: np.ndarray | None = field(default=None, compare=False, repr=False)
    time_limit: float | None = None
    reset_trench_each_cycle: bool = False

    def __post_init__(self) -> None:
        require_count(self, "cycles", minimum=1)
        require_positive(self, "time_limit", optional=True)

    @classmethod
    def from_operator(cls, operator: OperatorConfig) -> TrialSpec:
        """The trial of a run document's operator: its skill, behaviour seed and cycles, on
        the scenario's fresh trench with the default time limit."""
        return cls(operator.skill(), operator.seed, operator.cycles)

    @property
    def limit(self) -> float:
        """The trial's limit on simulated time, s."""
        return self.time_limit or (self.skill.cycle_timeout * self.cycles + 10.0)


class TrialHook:
    """Work done at a trial's stopping points (override what is needed; each does nothing).

    A trial stops every :data:`CHECK_PERIOD` s of simulated time (and at its time limit) to
    read the operator's cycle count; hooks run there (from the simulator's monitor, see
    :class:`_TrialMonitor`), in the order given, with the simulation paused, so they may read
    and change the context.
    """

    def on_start(self, run: TrialRun) -> None:
        """Called once, after the simulator is initialized, before the first step."""

    def on_check(self, run: TrialRun, cycles_done: int) -> None:
        """Called at every stopping point, with the operator's cycles done."""

    def on_cycle(self, run: TrialRun, cycles_done: int) -> None:
        """Called at the first stopping point after the operator finished a cycle."""


class TrenchReset(TrialHook):
    """Restore the trench as it was at the start whenever a cycle ends."""

    def on_start(self, run: TrialRun) -> None:
        self.station = run.loop.simulated_station()
        self.heights = self.station.terrain_heights(run.context)

    def on_cycle(self, run: TrialRun, cycles_done: int) -> None:
        self.station.set_terrain_heights(run.context, self.heights)


class CycleSnapshots(TrialHook):
    """The trench and the subgoal set as each operator cycle begins (:class:`CycleSnapshot`)."""

    def __init__(self) -> None:
        self.snapshots: list[CycleSnapshot] = []

    def on_start(self, run: TrialRun) -> None:
        self._take(run, 0)

    def on_cycle(self, run: TrialRun, cycles_done: int) -> None:
        if cycles_done < run.spec.cycles:
            self._take(run, cycles_done)

    def _take(self, run: TrialRun, cycle: int) -> None:
        terrain = run.loop.terrain(run.context)
        xs, zs = dig_line_profile(terrain, run.operator.operator.task)
        goals = run.subgoals_now()
        self.snapshots.append(
            CycleSnapshot(
                cycle, float(run.context.get_time()), xs, zs, None if goals is None else goals
            )
        )


#: Simulated time between a trial's stopping points, s.
CHECK_PERIOD = 0.5
#: The message of the trial monitor's termination (read back from the simulator's status).
CYCLES_DONE = "the operator finished its cycles"


class _TrialMonitor:
    """The simulator's monitor of a trial (:meth:`Simulator.set_monitor`).

    Drake calls it after every simulator step. At the first step that ends at or after each
    stopping point (every :data:`CHECK_PERIOD` s from the start, and the time limit) it reads
    the operator's cycle count and runs the hooks. The loop's discrete periods (plant step,
    control period) divide :data:`CHECK_PERIOD` in every shipped scenario, so a step ends on
    each stopping point exactly. When the operator has done its cycles it ends the trial:
    ``EventStatus.ReachedTermination`` naming the operator system, with :data:`CYCLES_DONE`.
    """

    def __init__(self, run: TrialRun, hooks: list[TrialHook]) -> None:
        self.run = run
        self.hooks = hooks
        #: The next stopping point, s.
        self.next_check = min(CHECK_PERIOD, run.spec.limit)
        #: Cycles the operator had finished at the last stopping point.
        self.cycles_seen = 0

    def __call__(self, context) -> EventStatus:
        if context.get_time() < self.next_check:
            return EventStatus.DidNothing()
        self.next_check = min(self.next_check + CHECK_PERIOD, self.run.spec.limit)
        done = self.run.cycles_done()
        for hook in self.hooks:
            hook.on_check(self.run, done)
        if done > self.cycles_seen:
            for hook in self.hooks:
                hook.on_cycle(self.run, done)
        self.cycles_seen = done
        if done >= self.run.spec.cycles:
            return EventStatus.ReachedTermination(self.run.operator, CYCLES_DONE)
        return EventStatus.Succeeded()


class TrialRun:
    """A trial being run: its closed loop, simulator and context, for hooks to read.

    Built by :meth:`build`; :meth:`run` simulates it to its end.
    """

    def __init__(self, scenario: Scenario, spec: TrialSpec, subgoals, meshcat) -> None:
        self.spec = spec
        self.operator = OperatorModel(
            spec.skill, seed=spec.seed, period=scenario.control_period, max_cycles=spec.cycles
        )
        self.loop = build_closed_loop(scenario, self.operator, subgoals, meshcat)
        self.nominal = None if subgoals is None else SubgoalSet.from_any(subgoals)
        self.simulator = Simulator(self.loop.diagram)
        if scenario.station.kind == "lcm":
            # a machine in another process runs in real time: keep pace with it
            self.simulator.set_target_realtime_rate(1.0)
        self.context = self.simulator.get_mutable_context()
        if spec.heights is not None:
            self.loop.simulated_station().set_terrain_heights(self.context, spec.heights)
        self._op_ctx = self.operator.GetMyContextFromRoot(self.context)
        self._cycle_port = self.operator.GetOutputPort("cycle")
        #: What ended the trial's run to its limit (None before :meth:`run`).
        self.status: SimulatorStatus | None = None

    def cycles_done(self) -> int:
        """Cycles the operator has finished."""
        return int(self._cycle_port.Eval(self._op_ctx)[0])

    def cycle_records(self) -> list[CycleRecord]:
        """The operator's own records of its cycles so far."""
        return self.operator.cycle_records(self._op_ctx)

    def subgoals_now(self) -> np.ndarray | None:
        """The subgoal set in force, (K, 4) rad (a copy; the adjusted one in bsc_sa), or None."""
        adjuster = self.loop.adjuster
        if adjuster is not None:
            return adjuster.get_subgoals(
                adjuster.GetMyContextFromRoot(self.context)
            ).subgoals.copy()
        return None if self.nominal is None else self.nominal.subgoals.copy()

    def run(self, hooks=()) -> float:
        """Simulate until the trial's monitor ends it (the operator's cycles are done; then
        :data:`CHECK_PERIOD` s more, so that the task monitor closes the last cycle) or the
        time limit. :attr:`status` keeps the simulator's status of that run (its reason, and on
        termination the operator system and :data:`CYCLES_DONE`). Returns the wall time, s."""
        hooks = list(hooks)
        self.simulator.Initialize()
        for hook in hooks:
            hook.on_start(self)
        self.simulator.set_monitor(_TrialMonitor(self, hooks))
        wall = time.perf_counter()
        self.status = self.simulator.AdvanceTo(self.spec.limit)
        self.simulator.clear_monitor()
        if self.finished:
            # let the arm swing back over the trench so the monitor closes the last cycle
            self.simulator.AdvanceTo(self.context.get_time() + CHECK_PERIOD)
        return time.perf_counter() - wall

    @property
    def finished(self) -> bool:
        """True when the run ended because the operator finished its cycles (the simulator's
        status says the trial monitor terminated it), False at the time limit or before."""
        return (
            self.status is not None
            and self.status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition
        )


def run_trial(
    scenario: Scenario,
    spec: TrialSpec,
    subgoals=None,
    *,
    meshcat: Meshcat | None = None,
    record: bool = False,
    hooks=(),
) -> TrialResult:
    """Run one simulated operator (``spec``) in the closed loop of ``scenario``.

    Args:
        scenario: the run's scenario (its mode, machine, soil, monitor and shared control).
        spec: who operates, for how many cycles, on which trench, within what time.
        subgoals: the nominal subgoal set (required in ``bsc`` and ``bsc_sa``).
        meshcat: show the trial in Meshcat.
        record: with ``meshcat``, record the trial as a Meshcat animation (published at the
            end; save it with ``meshcat.StaticHtml()``). It records the loop's machine drawing
            (:attr:`~sc_drake.sim.closed_loop.ClosedLoop.visualizer`): the station's, or the
            simulated machine's in ``lcm_loopback``. Without a Meshcat, or over a machine in
            another process (``lcm``), there is no drawing here and nothing is recorded.
        hooks: more :class:`TrialHook` objects, run after the trench reset and the snapshots.
    """
    trial = TrialRun(scenario, spec, subgoals, meshcat)
    loop, context = trial.loop, trial.context
    heights0 = loop.terrain(context).heights.copy()
    if meshcat is not None:
        # frame the 1/12-scale machine, trench and truck (Meshcat's default view is far out)
        meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
    snapshots = CycleSnapshots()
    builtin = [TrenchReset()] if spec.reset_trench_each_cycle else []
    visualizer = loop.visualizer if record else None
    if visualizer is not None:
        visualizer.StartRecording(False)
    wall = trial.run([*builtin, snapshots, *hooks])
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    adjuster = loop.adjuster
    final = trial.nominal
    if adjuster is not None:
        final = adjuster.get_subgoals(adjuster.GetMyContextFromRoot(context))
    return TrialResult(
        scenario=scenario,
        operator=spec.skill.name,
        seed=spec.seed,
        cycles=loop.cycles(context),
        operator_cycles=trial.cycle_records(),
        logs={name: loop.log(context, name) for name in loop.logs},
        subgoals_initial=trial.nominal,
        subgoals_final=final,
        heights_initial=heights0,
        heights_final=loop.terrain(context).heights.copy(),
        sim_time=context.get_time(),
        wall_time=wall,
        snapshots=snapshots.snapshots,
    )


def write_demo_log(result: TrialResult, path: Path) -> tuple[Path, Path]:
    """Write a trial as an identification log and, beside it, the operator's own targets.

    The log (CSV or NPZ by extension) has ``time``, the 4 command columns ``u_<joint>`` and
    the 4 joint columns ``q_<joint>`` (rad), plus blending signals, loads and (over LCM) the
    station link's status when present.
    The targets go to ``<stem>_targets.json``: per cycle, each phase's joint target (rad).
    """
    from sc_drake.identification.logio import write_log

    path = Path(path)
    t, u = result.logs["operator_command"]
    _, x = result.logs["state"]
    extra = {}
    for name, cols in (
        ("blended_command", [f"ub_{j}" for j in JOINT_NAMES]),
        ("blend_weight", ["p_star"]),
        ("oem", ["oem"]),
        ("target_index", ["target_index"]),
        ("hold", ["hold"]),
        ("bucket_load", ["bucket_load_m3"]),
        ("truck_load", ["truck_load_m3"]),
        ("monitor_cycle", ["cycle"]),
        ("station_link", ["link_live", "hold_reason", "link_age_s", "link_messages"]),
    ):
        if name in result.logs:
            values = result.logs[name][1]
            for k, col in enumerate(cols):
                extra[col] = values[:, k]
    write_log(
        path,
        t,
        u,
        x[:, :4],
        command_names=COMMAND_COLUMNS,
        state_names=POSITION_COLUMNS,
        extra=extra,
        time_name="time",
    )
    targets = {
        "operator": result.operator,
        "seed": result.seed,
        "joint_names": list(JOINT_NAMES),
        "cycles": [
            {
                "index": rec.index,
                "outcome": rec.outcome,
                "start_time": rec.start_time,
                "end_time": rec.end_time,
                "targets": {k: [float(v) for v in q] for k, q in rec.targets.items()},
            }
            for rec in result.operator_cycles
        ],
    }
    tpath = path.with_name(path.stem + "_targets.json")
    tpath.write_text(json.dumps(targets, indent=1))
    return path, tpath
