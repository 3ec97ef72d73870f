"""Runs a study's operators in parallel on Dask and writes its outputs.

Each operator's session is one Dask task (it builds its own diagrams). By default a local
cluster of ``workers`` processes (one thread each: Drake's Python systems hold the GIL) is
started on localhost; with ``scheduler`` an existing ``dask.distributed`` cluster is used.
Results are put back in operator order, so the numbers do not depend on the number of workers
or on which worker ran what. A worker that dies mid-task has its task re-run by Dask on
another worker (the result is the same: a session depends only on its seeds).

**Keeping what finished.** Each operator's result is written to ``OUT/operators/NNN.json`` as
soon as it completes (written to a temporary file, then renamed, so a file is either whole or
absent). The study as it runs (its :class:`~sc_drake.study.protocol.ResolvedStudy`) is kept
in ``OUT/config.pickle`` (and readable in ``OUT/config.json``), and as the two documents it
ran with: its effective scenario in ``OUT/scenario.yaml`` and its settings in
``OUT/study.yaml``, a study document that names that scenario
(``sc-drake study --study OUT/study.yaml`` runs the same study again;
:mod:`sc_drake.study.settings`). :func:`run_study` with
``resume=True`` loads the operators already in ``OUT/operators`` and runs only the missing
ones; the tables and figures are then the same as an uninterrupted run's. A folder written
before the settings had a document of their own resumes too (:func:`load_config`), and is
given its ``study.yaml``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.sim.scenario import save_scenario
from sc_drake.study.cluster import dask_client
from sc_drake.study.protocol import (
    ABLATION_ARMS,
    STAGES,
    OperatorResult,
    ResolvedStudy,
    StudyConfig,
    run_operator,
)
from sc_drake.study.scale import stage_scale
from sc_drake.study.settings import StudyDocument, save_study
from sc_drake.study.stats import (
    Completion,
    Row,
    completion,
    format_table,
    summarize,
    write_completion_csv,
    write_csv,
)


@dataclass
class StudyResult:
    """A finished study: the study as it ran, operators (in order), tables and files."""

    config: ResolvedStudy
    operators: list[OperatorResult]
    rows: list[Row]
    completion: list[Completion]
    wall_time: float
    files: dict[str, Path]
    resumed: int = 0


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def operator_path(out_dir: Path, index: int) -> Path:
    """``OUT/operators/NNN.json`` of operator ``index``."""
    return Path(out_dir) / "operators" / f"{index:03d}.json"


#: Where the classes of an older ``config.pickle`` live now: (module, name) then → now.
MOVED_CLASSES: dict[tuple[str, str], tuple[str, str]] = {
    ("sc_drake.sim.scenario", "StudySettings"): ("sc_drake.study.settings", "StudySettings"),
    ("sc_drake.sim.scenario", "OperatorConfig"): ("sc_drake.sim.run_document", "OperatorConfig"),
}


class _ConfigUnpickler(pickle.Unpickler):
    """Reads a ``config.pickle`` of any version of the package (:data:`MOVED_CLASSES`)."""

    def find_class(self, module: str, name: str):
        module, name = MOVED_CLASSES.get((module, name), (module, name))
        return super().find_class(module, name)


def load_config(out_dir: Path) -> ResolvedStudy:
    """The study a folder ``out_dir`` was started with, as it runs (a folder written before
    the study was kept resolved holds a :class:`~sc_drake.study.protocol.StudyConfig` with
    every value effective: it is resolved here, to the same values; one written while the
    scenario still carried the study's settings or the single runs' operators has them in its
    scenario too: they are dropped from it, the study's own settings being the same).

    Raises:
        ValueError: if ``out_dir`` holds no study configuration.
    """
    path = Path(out_dir) / "config.pickle"
    if not path.is_file():
        raise ValueError(f"{out_dir} holds no study to resume (no config.pickle)")
    with path.open("rb") as f:
        config = _ConfigUnpickler(f).load()
    if isinstance(config, StudyConfig):
        config = config.resolved()
    if not isinstance(config, ResolvedStudy):
        raise ValueError(f"{path} does not hold a study configuration")
    # rebuilt from its fields: an older scenario's own copy of the settings is not one
    return dataclasses.replace(config, scenario=dataclasses.replace(config.scenario))


def save_documents(config: ResolvedStudy, out_dir: Path) -> dict[str, Path]:
    """Write the documents the study runs with: ``OUT/scenario.yaml`` and ``OUT/study.yaml``,
    a study document naming it (name → file)."""
    scenario = save_scenario(config.scenario, Path(out_dir) / "scenario.yaml")
    document = StudyDocument(scenario=scenario.name, study=config.settings)
    return {"scenario": scenario, "study": save_study(document, Path(out_dir) / "study.yaml")}


def _finished(out_dir: Path, config: ResolvedStudy) -> dict[int, OperatorResult]:
    done: dict[int, OperatorResult] = {}
    for i in range(config.settings.n_operators):
        path = operator_path(out_dir, i)
        if path.is_file():
            done[i] = OperatorResult.from_json(json.loads(path.read_text()))
    return done


def _keep(out_dir: Path, result: OperatorResult) -> None:
    _atomic_write(operator_path(out_dir, result.index), json.dumps(result.to_json()))
    if result.recording_html:
        _atomic_write(Path(out_dir) / f"bsc_sa_operator{result.index}.html", result.recording_html)


def _run_local(config: ResolvedStudy, todo: list[int], out_dir: Path, progress: bool) -> dict:
    out = {}
    for i in tqdm(todo, desc="operators", disable=not progress):
        r = run_operator(i, config)
        _keep(out_dir, r)
        out[i] = r
    return out


def _run_dask(
    config: ResolvedStudy,
    todo: list[int],
    out_dir: Path,
    workers: int,
    scheduler: str | None,
    progress: bool,
) -> dict:
    from dask.distributed import as_completed  # only a Dask run needs it: slow to import

    results: dict[int, OperatorResult] = {}
    with dask_client(workers, scheduler) as client:
        futures = [
            client.submit(run_operator, i, config, key=f"operator-{i}", pure=False) for i in todo
        ]
        bar = tqdm(total=len(futures), desc="operators", disable=not progress)
        for fut in as_completed(futures):
            r = fut.result()
            _keep(out_dir, r)
            results[r.index] = r
            bar.update(1)
        bar.close()
    return results


def run_study(
    config: StudyConfig | ResolvedStudy,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool = True,
    resume: bool = False,
) -> StudyResult:
    """Run the study and write ``scenario.yaml``, ``study.yaml``, ``results.csv``,
    ``completion.csv``, the figures, the recording and ``study.json``; with ablation arms also
    ``ablation.csv`` and its figure.

    Args:
        config: the study (resolved here, :meth:`~sc_drake.study.protocol.StudyConfig.
            resolved`; ignored with ``resume``: the stored study is used).
        out_dir: output folder.
        workers: local Dask worker processes (1: run in this process).
        scheduler: address of an existing Dask scheduler (instead of a local cluster).
        progress: show a progress bar.
        resume: continue the study in ``out_dir``, running only the operators it lacks.
    """
    out_dir = Path(out_dir)
    config = load_config(out_dir) if resume else config.resolved()
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "operators").mkdir(exist_ok=True)
    if not resume:
        for stale in (out_dir / "operators").glob("*.json"):
            stale.unlink()
        _atomic_write(out_dir / "config.json", json.dumps(config.describe(), indent=1))
        with (out_dir / "config.pickle").open("wb") as f:
            pickle.dump(config, f)
    save_documents(config, out_dir)
    done = _finished(out_dir, config) if resume else {}
    todo = [i for i in range(config.settings.n_operators) if i not in done]
    wall = time.perf_counter()
    if todo:
        if scheduler is None and workers <= 1:
            done.update(_run_local(config, todo, out_dir, progress))
        else:
            done.update(_run_dask(config, todo, out_dir, workers, scheduler, progress))
    wall = time.perf_counter() - wall
    operators = [done[i] for i in range(config.settings.n_operators)]
    resumed = len(done) - len(todo)
    return write_outputs(config, operators, out_dir, wall, workers, scheduler, resumed)


def write_outputs(
    config: ResolvedStudy,
    operators: list[OperatorResult],
    out_dir: Path,
    wall: float,
    workers: int,
    scheduler: str | None,
    resumed: int = 0,
) -> StudyResult:
    """Tables, figures and ``study.json`` from the operators' results (in operator order)."""
    arms = config.settings.arms
    per_op = [
        {s: (r.stages[s].cycle_times, r.stages[s].dirt_kg, r.stages[s].cycle_index) for s in arms}
        for r in operators
    ]
    per_op_out = [
        {
            s: (
                r.stages[s].cycle_times,
                r.stages[s].dirt_kg,
                r.stages[s].outcomes,
                r.stages[s].fates,
                r.stages[s].cycle_index,
            )
            for s in arms
        }
        for r in operators
    ]
    cycles = {arm: config.cycles_of(arm) for arm in arms}
    all_rows = summarize(per_op, cycles)
    comp = completion(per_op_out, cycles)
    files: dict[str, Path] = {}
    for name in ("scenario", "study"):
        if (out_dir / f"{name}.yaml").is_file():
            files[name] = out_dir / f"{name}.yaml"
    files.update(_write_tables_and_figures(config, operators, all_rows, comp, out_dir))
    rec = [
        out_dir / f"bsc_sa_operator{r.index}.html"
        for r in operators
        if (out_dir / f"bsc_sa_operator{r.index}.html").is_file()
    ]
    if rec:
        files["recording"] = rec[0]
    summary = {
        "parameters": config.describe(),
        "preset": config.shared.name,
        "population_source": config.population_source,
        "wall_time_s": wall,
        "workers": workers if scheduler is None else f"scheduler {scheduler}",
        "operators_resumed": resumed,
        "completion": [c.__dict__ for c in comp],
        "operators": [_operator_summary(r) for r in operators],
    }
    files["summary"] = out_dir / "study.json"
    _atomic_write(files["summary"], json.dumps(summary, indent=1, default=float))
    return StudyResult(config, operators, all_rows, comp, wall, files, resumed)


def _write_tables_and_figures(
    config: ResolvedStudy,
    operators: list[OperatorResult],
    all_rows: list[Row],
    comp: list[Completion],
    out_dir: Path,
) -> dict[str, Path]:
    """``results.csv``, ``completion.csv``, ``ablation.csv`` and the figures (name → file)."""
    # imported here: the figures module switches matplotlib to its Agg backend on import
    from sc_drake.study.figures import plot_arms, plot_diagnostics, plot_fig13, plot_fig15

    arms = config.settings.arms
    standard = [a for a in arms if a in STAGES]
    rows = [r for r in all_rows if r.stage in standard]
    files: dict[str, Path] = {}
    if rows:
        files["results"] = write_csv(rows, out_dir / "results.csv")
        files["fig13"] = plot_fig13(rows, out_dir / "fig13_performance.png")
    files["completion"] = write_completion_csv(comp, out_dir / "completion.csv")
    extra = [a for a in arms if a not in STAGES]
    if extra:
        files["ablation"] = write_csv(all_rows, out_dir / "ablation.csv", first="arm")
        shown = [a for a in ABLATION_ARMS if a in arms]
        shown += [a for a in arms if a not in ABLATION_ARMS]
        files["ablation_fig"] = plot_arms(all_rows, shown, out_dir / "ablation_dirt.png")
    sa_arm = next((a for a in arms if a.startswith("bsc_sa")), None)
    if sa_arm is not None:
        files["fig15"] = plot_fig15(
            operators[config.record_operator or 0], out_dir / "fig15_subgoals.png"
        )
    for arm in arms:
        files[f"diagnostics_{arm}"] = plot_diagnostics(
            operators, arm, out_dir / f"diagnostics_{arm}.png"
        )
    return files


def _operator_summary(r: OperatorResult) -> dict:
    """One operator's entry of ``study.json``."""
    return {
        "index": r.index,
        "operator": r.operator,
        "seeds": list(r.seeds),
        "n_subgoals": r.n_subgoals,
        "subgoal_roles": r.roles,
        "stages": {
            s: {
                "cycle_times": st.cycle_times,
                "dirt_kg": st.dirt_kg,
                "outcomes": st.outcomes,
                "target_match": st.target_match,
                "target_changes_per_cycle": st.target_changes_per_cycle,
                "prediction": st.prediction,
                "fates": st.fates,
                "cycle_index": st.cycle_index,
                "diagnostics": st.diagnostics,
            }
            for s, st in r.stages.items()
        },
        "subgoal_displacement_rad": (r.subgoals_adjusted - r.subgoals).tolist(),
        "sim_time_s": r.sim_time,
        "wall_time_s": r.wall_time,
    }


def print_scale(result: StudyResult) -> None:
    """The absolute-scale table: each arm's mean cut depth, bucket fill, spill and delivery per
    cycle, by 3-cycle group (:mod:`sc_drake.study.scale`)."""
    print(
        "\nsand budget per cycle (mean over operators): cut depth below the surface [mm], "
        "peak bucket fill [% of heaped capacity], spilled and delivered [lb]"
    )
    density = result.config.scenario.soil.to_params().bulk_density
    for arm in result.config.settings.arms:
        rows = [r.stages[arm].diagnostics for r in result.operators]
        n_cyc = result.config.cycles_of(arm)
        for a in range(1, n_cyc + 1, 3):
            b = min(a + 2, n_cyc)
            s = stage_scale(rows, (a, b))
            if s["n"] == 0:
                continue
            print(
                f"  {arm:18s} {a}-{b}: cut {1000 * s['cut_depth']:5.1f} mm, fill "
                f"{100 * s['fill_fraction']:5.1f} %, spilled "
                f"{s['spilled'] * density * LB_PER_KG:5.2f} lb, delivered "
                f"{s['delivered_kg'] * LB_PER_KG:5.2f} lb  (n={s['n']})"
            )


def print_study(result: StudyResult) -> None:
    arms = result.config.settings.arms
    print(f"preset: {result.config.shared.name}; arms: {', '.join(arms)}")
    print(f"novice population: {result.config.population_source}")
    calibrated = result.config.population_source != "hand"
    print(format_table(result.rows, completion=result.completion, roles=calibrated))
    if calibrated:
        print(
            "[calibrated]: fitted by the calibration (manual and BSC arms); "
            "[predicted]: BSC/SA, never seen by the calibration"
        )
    sim = sum(r.sim_time for r in result.operators)
    print(
        f"\n{len(result.operators)} operators ({result.resumed} loaded from an earlier run), "
        f"{sim:.0f} s simulated in {result.wall_time:.1f} s wall"
    )
    for name, path in result.files.items():
        print(f"{name}: {path}")
    ks = [r.n_subgoals for r in result.operators]
    print(
        f"subgoals identified per skilled demonstration (K, operator order): "
        f"{' '.join(map(str, ks))}"
    )
    for arm in arms:
        m = [r.stages[arm].target_match for r in result.operators]
        c = [r.stages[arm].target_changes_per_cycle for r in result.operators]
        if np.all(np.isfinite(m)):
            print(
                f"{arm}: predicted target = intended subgoal {100 * np.mean(m):.1f} % of the "
                f"assisted time; {np.mean(c):.1f} target changes per cycle (max {np.max(c):.1f})"
            )
            pred = [r.stages[arm].prediction for r in result.operators]
            if all(pred):
                mm = np.nanmean([d["moving_match"] for d in pred])
                lag = np.nanmedian([d["median_lag_s"] for d in pred])
                miss = {c: np.mean([d["misses"][c] for d in pred]) for c in pred[0]["misses"]}
                text = ", ".join(f"{c} {100 * v:.1f} %" for c, v in miss.items())
                print(
                    f"  while a lever moves {100 * mm:.1f} %; median lag after the first lever "
                    f"motion {lag:.2f} s; misses by cause: {text}"
                )
    print_scale(result)
    if "bsc_sa" in arms:
        disp = np.array(
            [
                np.linalg.norm(r.subgoals_adjusted - r.subgoals, axis=1).max()
                for r in result.operators
            ]
        )
        print(
            f"largest subgoal displacement per operator after BSC/SA [rad]: "
            f"{' '.join(f'{d:.3f}' for d in disp)}"
        )
