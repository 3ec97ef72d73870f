"""``sc-drake demo``: the main job, with embedded defaults."""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sc_drake.sim.builder import Scenario, add_excavator
from sc_drake.sim.scripted import CommandScript


def script_source(script: CommandScript) -> TrajectorySource:
    """A Drake source that plays ``script`` (zero-order hold)."""
    breaks = script.breaks()
    values = np.array(list(script.commands) + [script.commands[-1]], dtype=float).T
    return TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values))


def run_open_loop(
    script: CommandScript, meshcat=None, scenario: Scenario | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Drive the excavator with ``script``; returns (t (N,), state (N, 8)).

    With ``meshcat``, the run is recorded (call ``meshcat.StaticHtml()`` afterwards).
    """
    scenario = scenario or Scenario()
    builder = DiagramBuilder()
    handles = add_excavator(builder, scenario, meshcat)
    source = builder.AddNamedSystem("script", script_source(script))
    builder.Connect(source.get_output_port(), handles.hydraulics.GetInputPort("valve_command"))
    logger = LogVectorOutput(
        handles.plant.get_state_output_port(handles.model), builder, scenario.control_period
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if handles.visualizer is not None:
        handles.visualizer.StartRecording(False)
    simulator.AdvanceTo(script.total_time)
    if handles.visualizer is not None:
        handles.visualizer.StopRecording()
        handles.visualizer.PublishRecording()
    log = logger.FindLog(simulator.get_context())
    return log.sample_times().copy(), log.data().T.copy()


@dataclass(frozen=True)
class DemoConfig:
    """Embedded defaults of ``sc-drake demo``.

    Attributes:
        demo_cycles: cycles of the skilled demonstration.
        cycles: cycles of each assisted / manual trial (9: the trench deepens over them).
        novice_seed: which novice of the population (``novice:SEED``).
        behaviour_seed: that novice's random seed.
        demo_seed: the skilled demonstrator's random seed.
        workers: parallel processes for the three trials.
        preset: the shared-control preset of the assisted trials (``paper`` or ``tuned``).
    """

    demo_cycles: int = 3
    cycles: int = 9
    novice_seed: int = 1
    behaviour_seed: int = 7
    demo_seed: int = 11
    workers: int = 2
    preset: str = "paper"


def _trial_job(mode: str, config: DemoConfig, model_json: str | None, record: bool):
    """One trial in a worker process; returns picklable results (and an HTML recording)."""
    from sc_drake.control.presets import preset
    from sc_drake.identification.model import SubgoalModel
    from sc_drake.operators.params import novice
    from sc_drake.sim.runs import run_trial

    model = SubgoalModel.from_json(model_json) if model_json else None
    meshcat = None
    if record:
        from pydrake.geometry import Meshcat, MeshcatParams

        params = MeshcatParams()
        params.host = "localhost"
        meshcat = Meshcat(params)
    r = run_trial(
        mode,
        novice(config.novice_seed),
        config.behaviour_seed,
        config.cycles,
        model,
        shared=preset(config.preset),
        meshcat=meshcat,
        record=record,
    )
    r.extras.clear()  # drop the Drake objects so the result pickles
    html = meshcat.StaticHtml() if meshcat is not None else None
    return r, html


def _comparison(results: dict) -> str:
    from sc_drake.machine.conventions import LB_PER_KG

    lines = [
        f"{'mode':7s} {'cycles':>6s} {'mean cycle time [s]':>20s} "
        f"{'dirt 1-3 [lb]':>13s} {'dirt 4-6 [lb]':>13s} {'dirt 7-9 [lb]':>13s}"
    ]
    for mode, r in results.items():
        times = [c.cycle_time for c in r.cycles]
        dirt = [c.dirt_kg * LB_PER_KG for c in r.cycles]
        groups = [
            f"{sum(dirt[a : a + 3]):13.2f}" if len(dirt) >= a + 3 else f"{'-':>13s}"
            for a in (0, 3, 6)
        ]
        mean_t = f"{np.mean(times):20.2f}" if times else f"{'-':>20s}"
        lines.append(f"{mode:7s} {len(times):6d} {mean_t} " + " ".join(groups))
    return "\n".join(lines)


def run_demo(
    out_dir: Path, meshcat_port: int | None = None, config: DemoConfig | None = None
) -> int:
    """The main job: skilled demonstration → subgoals → one novice in three modes."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    from sc_drake.operators.params import SKILLED
    from sc_drake.sim.runs import run_trial, write_demo_log
    from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial
    from sc_drake.viz.figures import plot_blending_signals, plot_subgoal_adjustment

    config = config or DemoConfig()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    print(f"1. skilled demonstration, {config.demo_cycles} cycles on a fresh trench ...")
    demo = run_trial("manual", SKILLED, config.demo_seed, config.demo_cycles)
    demo.extras.clear()
    log_path, _ = write_demo_log(demo, out_dir / "demonstration.csv")
    print(
        f"   {len(demo.cycles)} cycles, mean {np.mean([c.cycle_time for c in demo.cycles]):.1f} s;"
        f" log {log_path}"
    )
    print("2. subgoal identification (MCV + BNPC):")
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    model.save(out_dir / "subgoals.json")
    print(model.table())
    print(
        f"3. novice:{config.novice_seed} in manual, bsc and bsc_sa ({config.preset} preset), "
        f"{config.cycles} cycles each on deepening trenches ({config.workers} processes) ..."
    )
    jobs = {
        "manual": (None, False),
        "bsc": (model.to_json(), False),
        "bsc_sa": (model.to_json(), True),
    }
    results, html = {}, None
    with ProcessPoolExecutor(max_workers=config.workers, mp_context=get_context("spawn")) as pool:
        futures = {m: pool.submit(_trial_job, m, config, mj, rec) for m, (mj, rec) in jobs.items()}
        for mode, fut in futures.items():
            results[mode], h = fut.result()
            html = html or h
    print("4. comparison (dirt = sand delivered to the truck):")
    print(_comparison(results))
    files = [out_dir / "subgoals.json", log_path]
    for mode, r in results.items():
        files.append(write_demo_log(r, out_dir / f"{mode}_log.csv")[0])
    files.append(plot_blending_signals(results["bsc_sa"], out_dir / "bsc_sa_blending.png"))
    files.append(plot_subgoal_adjustment(results["bsc_sa"], out_dir / "bsc_sa_subgoals.png"))
    files.append(plot_blending_signals(results["bsc"], out_dir / "bsc_blending.png"))
    if html:
        rec = out_dir / "bsc_sa_recording.html"
        rec.write_text(html)
        files.append(rec)
    from sc_drake.control.presets import preset

    run_json = out_dir / "demo.json"
    run_json.write_text(
        json.dumps(
            {
                "preset": preset(config.preset).describe(),
                "config": dataclasses.asdict(config),
                "modes": {
                    m: {
                        "cycle_times": [c.cycle_time for c in r.cycles],
                        "dirt_kg": [c.dirt_kg for c in r.cycles],
                        "outcomes": [c.outcome for c in r.operator_cycles],
                    }
                    for m, r in results.items()
                },
            },
            indent=1,
            default=float,
        )
    )
    files.append(run_json)
    print("files written:")
    for f in files:
        print(f"   {f}")
    print(f"done in {time.perf_counter() - wall:.1f} s wall")
    return 0
