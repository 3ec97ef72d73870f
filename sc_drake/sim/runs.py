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
from pydrake.systems.analysis import Simulator

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.conventions import COMMAND_COLUMNS, JOINT_NAMES, POSITION_COLUMNS
from sc_drake.operators.params import SkillParams
from sc_drake.operators.records import CycleRecord
from sc_drake.sim.closed_loop import build_closed_loop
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


def run_trial(
    scenario: Scenario,
    skill: SkillParams,
    seed: int,
    cycles: int,
    subgoals=None,
    *,
    heights: np.ndarray | None = None,
    time_limit: float | None = None,
    reset_trench_each_cycle: bool = False,
    meshcat: Meshcat | None = None,
    record: bool = False,
) -> TrialResult:
    """Run one simulated operator for ``cycles`` cycles in the closed loop of ``scenario``.

    Args:
        scenario: the run's scenario (its mode, machine, soil, monitor and shared control).
        skill: the operator's skill parameters.
        seed: the operator's behaviour seed.
        cycles: cycles the operator does.
        subgoals: the nominal subgoal set (required in ``bsc`` and ``bsc_sa``).
        heights: initial terrain, m, (nx, ny) (default: the scenario's fresh trench).
        time_limit: hard limit on simulated time, s (default: the operator's cycle timeout
            × cycles + 10 s).
        reset_trench_each_cycle: restore the initial terrain whenever a cycle ends (the
            control experiment against subgoal creep: nothing changes from cycle to cycle).
        meshcat: show the trial in Meshcat.
        record: with ``meshcat``, record the trial as a Meshcat animation (published at the
            end; save it with ``meshcat.StaticHtml()``).
    """
    operator = OperatorModel(skill, seed=seed, period=scenario.control_period, max_cycles=cycles)
    loop = build_closed_loop(scenario, operator, subgoals, meshcat)
    simulator = Simulator(loop.diagram)
    context = simulator.get_mutable_context()
    soil_ctx = loop.soil.GetMyMutableContextFromRoot(context)
    if heights is not None:
        loop.soil.set_heights(soil_ctx, heights)
    heights0 = loop.soil.get_soil(soil_ctx).terrain.heights.copy()
    if meshcat is not None:
        # frame the 1/12-scale machine, trench and truck (Meshcat's default view is far out)
        meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
    simulator.Initialize()
    if record and loop.excavator.visualizer is not None:
        loop.excavator.visualizer.StartRecording(False)
    limit = time_limit or (operator.operator.skill.cycle_timeout * cycles + 10.0)
    op_ctx = operator.GetMyContextFromRoot(context)
    cycle_port = operator.GetOutputPort("cycle")
    wall = time.perf_counter()
    t = 0.0
    done_before = 0
    task = operator.operator.task
    adj_ctx = None if loop.adjuster is None else loop.adjuster.GetMyContextFromRoot(context)
    nominal = None if subgoals is None else SubgoalSet.from_any(subgoals).subgoals.copy()
    snapshots: list[CycleSnapshot] = []

    def snapshot(cycle: int) -> None:
        terrain = loop.soil.get_soil(loop.soil.GetMyContextFromRoot(context)).terrain
        xs, zs = dig_line_profile(terrain, task)
        goals = nominal if adj_ctx is None else loop.adjuster.get_subgoals(adj_ctx).subgoals
        snapshots.append(
            CycleSnapshot(
                cycle, float(context.get_time()), xs, zs, None if goals is None else goals.copy()
            )
        )

    snapshot(0)
    while t < limit:
        t = min(t + 0.5, limit)
        simulator.AdvanceTo(t)
        done = int(cycle_port.Eval(op_ctx)[0])
        if reset_trench_each_cycle and done > done_before:
            loop.soil.set_heights(loop.soil.GetMyMutableContextFromRoot(context), heights0)
        if done > done_before and done < cycles:
            snapshot(done)
        done_before = done
        if done >= cycles:
            # let the arm swing back over the trench so the monitor closes the last cycle
            simulator.AdvanceTo(t + 0.5)
            t += 0.5
            break
    wall = time.perf_counter() - wall
    if record and loop.excavator.visualizer is not None:
        loop.excavator.visualizer.StopRecording()
        loop.excavator.visualizer.PublishRecording()
    logs = {name: loop.log(context, name) for name in loop.logs}
    final_set = None
    if loop.adjuster is not None:
        final_set = loop.adjuster.get_subgoals(loop.adjuster.GetMyContextFromRoot(context))
    elif subgoals is not None:
        final_set = SubgoalSet.from_any(subgoals)
    return TrialResult(
        scenario=scenario,
        operator=skill.name,
        seed=seed,
        cycles=loop.cycles(context),
        operator_cycles=operator.cycle_records(op_ctx),
        logs=logs,
        subgoals_initial=None if subgoals is None else SubgoalSet.from_any(subgoals),
        subgoals_final=final_set,
        heights_initial=heights0,
        heights_final=loop.soil.get_soil(soil_ctx).terrain.heights.copy(),
        sim_time=simulator.get_context().get_time(),
        wall_time=wall,
        snapshots=snapshots,
    )


def write_demo_log(result: TrialResult, path: Path) -> tuple[Path, Path]:
    """Write a trial as an identification log and, beside it, the operator's own targets.

    The log (CSV or NPZ by extension) has ``time``, the 4 command columns ``u_<joint>`` and
    the 4 joint columns ``q_<joint>`` (rad), plus blending signals and loads when present.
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
