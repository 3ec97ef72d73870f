"""Runs a study's operators in parallel on Dask and writes its outputs.

Each operator's session is one Dask task (it builds its own diagrams). By default a local
cluster of ``workers`` processes (one thread each: Drake's Python systems hold the GIL) is
started on localhost; with ``scheduler`` an existing ``dask.distributed`` cluster is used.
Results are put back in operator order, so the numbers do not depend on the number of workers
or on which worker ran what.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sc_drake.study.protocol import OperatorResult, StudyConfig, run_operator
from sc_drake.study.stats import Row, format_table, summarize, write_csv


@dataclass
class StudyResult:
    config: StudyConfig
    operators: list[OperatorResult]
    rows: list[Row]
    wall_time: float
    files: dict[str, Path]


def _run_local(config: StudyConfig, progress: bool) -> list[OperatorResult]:
    from tqdm import tqdm

    out = []
    for i in tqdm(range(config.n_operators), desc="operators", disable=not progress):
        out.append(run_operator(i, config))
    return out


def _run_dask(config: StudyConfig, workers: int, scheduler: str | None, progress: bool):
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=40,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = [
            client.submit(run_operator, i, config, key=f"operator-{i}", pure=False)
            for i in range(config.n_operators)
        ]
        results: dict[int, OperatorResult] = {}
        bar = tqdm(total=len(futures), desc="operators", disable=not progress)
        for fut in as_completed(futures):
            r = fut.result()
            results[r.index] = r
            bar.update(1)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return [results[i] for i in range(config.n_operators)]


def run_study(
    config: StudyConfig,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool = True,
) -> StudyResult:
    """Run the study and write ``results.csv``, the figures, the recording and a summary."""
    from sc_drake.study.figures import plot_fig13, plot_fig15

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    if scheduler is None and workers <= 1:
        operators = _run_local(config, progress)
    else:
        operators = _run_dask(config, workers, scheduler, progress)
    wall = time.perf_counter() - wall
    per_op = [
        {s: (r.stages[s].cycle_times, r.stages[s].dirt_kg) for s in r.stages} for r in operators
    ]
    cycles = {
        "manual": config.manual_cycles,
        "bsc": config.assisted_cycles,
        "bsc_sa": config.assisted_cycles,
    }
    rows = summarize(per_op, cycles)
    files = {"results": write_csv(rows, out_dir / "results.csv")}
    files["fig13"] = plot_fig13(rows, out_dir / "fig13_performance.png")
    files["fig15"] = plot_fig15(
        operators[config.record_operator or 0], out_dir / "fig15_subgoals.png"
    )
    rec = next((r for r in operators if r.recording_html), None)
    if rec is not None:
        path = out_dir / f"bsc_sa_operator{rec.index}.html"
        path.write_text(rec.recording_html)
        files["recording"] = path
    per_operator = [
        {
            "index": r.index,
            "operator": r.operator,
            "seeds": list(r.seeds),
            "n_subgoals": r.n_subgoals,
            "stages": {
                s: {"cycle_times": st.cycle_times, "dirt_kg": st.dirt_kg, "outcomes": st.outcomes}
                for s, st in r.stages.items()
            },
            "subgoal_displacement_rad": (r.subgoals_adjusted - r.subgoals).tolist(),
            "sim_time_s": r.sim_time,
            "wall_time_s": r.wall_time,
        }
        for r in operators
    ]
    summary = {
        "parameters": config.describe(),
        "wall_time_s": wall,
        "workers": workers if scheduler is None else f"scheduler {scheduler}",
        "operators": per_operator,
    }
    files["summary"] = out_dir / "study.json"
    files["summary"].write_text(json.dumps(summary, indent=1, default=float))
    return StudyResult(config, operators, rows, wall, files)


def print_study(result: StudyResult) -> None:
    print(format_table(result.rows))
    sim = sum(r.sim_time for r in result.operators)
    print(
        f"\n{len(result.operators)} operators, {sim:.0f} s simulated in "
        f"{result.wall_time:.1f} s wall"
    )
    for name, path in result.files.items():
        print(f"{name}: {path}")
    disp = np.array(
        [np.linalg.norm(r.subgoals_adjusted - r.subgoals, axis=1).max() for r in result.operators]
    )
    print(
        f"largest subgoal displacement per operator after BSC/SA [rad]: "
        f"{' '.join(f'{d:.3f}' for d in disp)}"
    )
