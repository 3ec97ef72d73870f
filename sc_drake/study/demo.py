"""``sc-drake demo``: the main job, run from one run document.

A skilled demonstration (the run document's ``demonstrator``) on a fresh trench → subgoal
identification (MCV + BNPC) → one novice (its ``operator``) in ``manual``, ``bsc`` and
``bsc_sa`` (the scenario's shared-control preset) on deepening trenches, the three trials in
parallel processes → a comparison table, logs, figures, a Meshcat recording of the ``bsc_sa``
trial and ``demo.json``. The default is the shipped ``demo`` run document
(``diagrams/runs/demo.yaml``: the practised demonstrator ``skilled_practice`` with seed 11 for
3 cycles, the novice ``novice:1`` with seed 7 for 9 cycles, in the shipped ``demo`` scenario);
the effective scenario is written to ``scenario.yaml`` in the output folder, the run document
naming it to ``run.yaml``, and the subgoal rule of the identification (the study's default,
``recurrent``, unless another is given) to ``demo.json``.
"""

from __future__ import annotations

import dataclasses
import json
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from sc_drake.control.presets import departures
from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE, IdentificationParams
from sc_drake.identification.identify import departures as identification_departures
from sc_drake.identification.model import SubgoalModel
from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.sim.run_document import OperatorConfig, RunDocument, load_run, run_path, save_run
from sc_drake.sim.runs import TrialResult, TrialSpec, run_trial, write_demo_log
from sc_drake.sim.scenario import Scenario, load_scenario, save_scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial, with_subgoal_rule
from sc_drake.viz.meshcat import start_meshcat

#: The shipped run document ``sc-drake demo`` runs by default (``diagrams/runs/demo.yaml``).
DEMO_RUN = "demo"

#: The shipped scenario of the demo's run document, and of a demo run document that names
#: none.
DEMO_SCENARIO = "demo"


def demo_scenario() -> Scenario:
    """The default scenario of the demo (the shipped ``demo`` scenario)."""
    return load_scenario(DEMO_SCENARIO)


def demo_run() -> RunDocument:
    """The default run document of the demo (the shipped ``demo`` run document), its scenario
    read and given inline."""
    document = load_run(DEMO_RUN)
    scenario = document.scenario_file(run_path(DEMO_RUN).parent, demo_scenario()).scenario
    return dataclasses.replace(document, scenario=scenario)


def _trial_job(scenario: Scenario, operator: OperatorConfig, model_json: str | None, record: bool):
    """One novice trial in a worker process: (TrialResult, the HTML recording or None)."""
    model = SubgoalModel.from_json(model_json) if model_json else None
    meshcat = start_meshcat() if record else None
    spec = TrialSpec.from_operator(operator)
    r = run_trial(scenario, spec, model, meshcat=meshcat, record=record)
    html = meshcat.StaticHtml() if meshcat is not None else None
    return r, html


def _comparison(results: dict[str, TrialResult]) -> str:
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
    out_dir: Path,
    run: RunDocument | None = None,
    workers: int = 2,
    subgoal_rule: str = DEFAULT_SUBGOAL_RULE,
) -> int:
    """The main job (see the module docstring); returns the exit code 0.

    Args:
        out_dir: output folder (created).
        run: the run document (default :func:`demo_run`): its operators, and its scenario
            (read when it is named; empty: the shipped ``demo`` scenario), whose mode is set
            per trial.
        workers: parallel processes for the three novice trials.
        subgoal_rule: how the demonstration's subgoals are formed (one of
            :data:`~sc_drake.identification.identify.SUBGOAL_RULES`).
    """
    run = run or demo_run()
    scenario = run.scenario_file(default=demo_scenario()).scenario
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [save_scenario(scenario, out_dir / "scenario.yaml")]
    files.append(save_run(dataclasses.replace(run, scenario="scenario.yaml"), out_dir / "run.yaml"))
    wall = time.perf_counter()
    ident = demo_identification(subgoal_rule)
    model, log_path = _demonstrate(scenario, run.demonstrator, ident, out_dir)
    shared = scenario.shared_control.to_params()
    novice = run.operator
    print(
        f"3. {novice.spec} in manual, bsc and bsc_sa ({shared.name} preset), "
        f"{novice.cycles} cycles each on deepening trenches ({workers} processes) ..."
    )
    results, html = _novice_trials(scenario, novice, model.to_json(), workers)
    print("4. comparison (dirt = sand delivered to the truck):")
    print(_comparison(results))
    files += [out_dir / "subgoals.json", log_path]
    files += _write_results(results, html, out_dir)
    run_json = out_dir / "demo.json"
    run_json.write_text(
        json.dumps(
            {
                "scenario": "scenario.yaml",
                "subgoal_rule": ident.subgoal_rule,
                "preset": shared.describe(),
                "departures": {
                    "shared_control": departures(shared),
                    "identification": identification_departures(ident),
                },
                "demonstrator": dataclasses.asdict(run.demonstrator),
                "operator": dataclasses.asdict(novice),
                "workers": workers,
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


def demo_identification(subgoal_rule: str = DEFAULT_SUBGOAL_RULE) -> IdentificationParams:
    """The task's identification under ``subgoal_rule``."""
    return with_subgoal_rule(TASK_IDENTIFICATION, subgoal_rule)


def _demonstrate(
    scenario: Scenario, dem: OperatorConfig, ident: IdentificationParams, out_dir: Path
) -> tuple[SubgoalModel, Path]:
    """Steps 1–2: the demonstration by ``dem`` (logged to ``demonstration.csv``) and the
    subgoals identified from it with ``ident`` (``subgoals.json``); returns (the subgoals,
    the log's path)."""
    print(f"1. {dem.spec} demonstration, {dem.cycles} cycles on a fresh trench ...")
    demo = run_trial(dataclasses.replace(scenario, mode="manual"), TrialSpec.from_operator(dem))
    log_path, _ = write_demo_log(demo, out_dir / "demonstration.csv")
    print(
        f"   {len(demo.cycles)} cycles, mean {np.mean([c.cycle_time for c in demo.cycles]):.1f} s;"
        f" log {log_path}"
    )
    print(f"2. subgoal identification (MCV + BNPC, {ident.subgoal_rule} rule):")
    model = identify_from_trial(demo, ident)
    model.save(out_dir / "subgoals.json")
    print(model.table())
    return model, log_path


def _novice_trials(
    scenario: Scenario, novice: OperatorConfig, model_json: str, workers: int
) -> tuple[dict[str, TrialResult], str | None]:
    """Step 3: the ``novice`` in ``manual``, ``bsc`` and ``bsc_sa`` in ``workers`` processes;
    returns (mode → trial, the ``bsc_sa`` trial's HTML recording or None)."""
    jobs = {"manual": (None, False), "bsc": (model_json, False), "bsc_sa": (model_json, True)}
    results: dict[str, TrialResult] = {}
    html = None
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {
            m: pool.submit(_trial_job, dataclasses.replace(scenario, mode=m), novice, mj, rec)
            for m, (mj, rec) in jobs.items()
        }
        for mode, fut in futures.items():
            results[mode], h = fut.result()
            html = html or h
    return results, html


def _write_results(results: dict[str, TrialResult], html: str | None, out_dir: Path) -> list:
    """The novice trials' logs, figures and recording; returns the files written."""
    # imported here: the figures module switches matplotlib to its Agg backend on import
    from sc_drake.viz.figures import plot_blending_signals, plot_subgoal_adjustment

    files = [write_demo_log(r, out_dir / f"{mode}_log.csv")[0] for mode, r in results.items()]
    files.append(plot_blending_signals(results["bsc_sa"], out_dir / "bsc_sa_blending.png"))
    files.append(plot_subgoal_adjustment(results["bsc_sa"], out_dir / "bsc_sa_subgoals.png"))
    files.append(plot_blending_signals(results["bsc"], out_dir / "bsc_blending.png"))
    if html:
        rec = out_dir / "bsc_sa_recording.html"
        rec.write_text(html)
        files.append(rec)
    return files
