"""The plant step by what the study needs: four criteria against a 1 ms reference.

    python benchmarks/step_size.py [--steps 1,5,10,20] [--study-steps 20,10,5]
        [--operators 10] [--workers 2] [--out sc_drake_out/step_size] [--no-study | --no-run]

The first of ``--steps`` is the reference (1 ms); the others are the candidates. A candidate
passes when all four criteria hold (docs/performance.md, "The plant step"; the rule was fixed
before the closed-loop comparison was run):

1. **Motion.** On the scripted dig-and-dump (manual mode, soil on, :data:`CYCLES` cycles
   after :data:`LEAD_IN` s and followed by :data:`TAIL` s of neutral levers; the plant state
   logged every :data:`LOG_PERIOD` s), the time shift that best aligns each joint's trajectory
   with the reference's is at most one control period (20 ms) in magnitude. What is computed,
   per joint j (:func:`best_shift`): the samples i where the reference joint moves,
   |v_ref,j(t_i)| >= :data:`REST_SPEED`; for every whole number k of log periods with
   |k| * LOG_PERIOD <= :data:`MAX_SHIFT`, the mean over those samples (the ones with i + k in
   the log) of (q_j(t_i + k * LOG_PERIOD) - q_ref,j(t_i))²; the shift is the k * LOG_PERIOD
   with the least mean (ties: the smaller |k|). A positive shift: the candidate lags the
   reference. The root of that least mean is printed beside it (the error left once aligned).
2. **Rest.** On the same runs, at the logged instants where every joint of both runs is slower
   than :data:`REST_SPEED` (0.01 rad/s), the largest joint difference is at most
   :data:`REST_POSE` (1 mrad) (:func:`rest_error`; no such instant: the criterion fails).
3. **Soil.** The soil moved in each script cycle is within :data:`SOIL_TOL` (5 %) of the
   reference's, relative to the reference: the bucket's peak fill in the cycle and the volume
   spilled from its start to its end (:func:`peak_fill`, :func:`gain`), each of them. The
   script dumps beside the truck, so the truck's gain (0 in every run) would be no measure;
   it is printed for information.
4. **Closed loop.** ``sc-drake study --operators N --arms standard --workers W --no-record``
   with the default scenario and its seeds, the plant step changed. Every mean of the
   candidate's ``results.csv`` (arm x cycles group; cycle time and sand, ``cycle_time_s`` and
   ``dirt_kg``) lies inside the 95 % CI of the reference study's row (:func:`compare_study`).
   A reference row without an interval (fewer than two operators scored) is not compared and
   is listed; a reference row the candidate lacks fails.

The verdict: the largest candidate that passes all four. Finished studies are kept in
``OUT/study_<step>ms`` and not run again (a study interrupted part way is continued with
``sc-drake study --resume``), so a long run can be resumed by running the same command;
``--no-run`` compares the studies already finished and runs none.
Wall times are information only (the machine may be shared).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
_ROOT = _HERE.parent
sys.path.insert(0, str(_ROOT))  # this checkout's sc_drake

from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import LogVectorOutput  # noqa: E402

from sc_drake.sim.closed_loop import add_closed_loop  # noqa: E402
from sc_drake.sim.scenario import Scenario, save_scenario  # noqa: E402
from sc_drake.sim.scripted import dig_and_dump_script, scripted_levers  # noqa: E402
from sc_drake.sim.station import STATION_PORTS  # noqa: E402

CONTROL_PERIOD = Scenario().control_period  # s: the motion criterion's bound
REST_SPEED = 0.01  # rad/s
REST_POSE = 1e-3  # rad
SOIL_TOL = 0.05  # relative
LOG_PERIOD = 0.001  # s: the open-loop state log, and the shift grid
MAX_SHIFT = 0.2  # s: the shift grid's half-width
LEAD_IN = 0.2  # s
TAIL = 1.0  # s
CYCLES = 2
STUDY_METRICS = ("cycle_time_s", "dirt_kg")


def with_step(scenario: Scenario, step_ms: float) -> Scenario:
    """``scenario`` with the plant step ``step_ms`` ms (hydraulics keep their period)."""
    plant = dataclasses.replace(scenario.plant, time_step=step_ms / 1000.0)
    return dataclasses.replace(scenario, plant=plant)


# ------------------------------------------------------------------- the criteria (pure)


def best_shift(
    ref: np.ndarray, run: np.ndarray, moving: np.ndarray, dt: float, max_shift: float
) -> tuple[float, float]:
    """(shift s, root-mean-square error left rad) aligning ``run`` with ``ref``.

    ``ref`` and ``run``: one joint's samples every ``dt`` s from the same start; ``moving``:
    the reference samples that count (boolean, ``ref``'s shape). The shift k * dt, |k| * dt
    <= ``max_shift``, minimises the mean over the moving samples i with i + k inside ``run``
    of (run[i + k] - ref[i])²; ties go to the smaller |k|. Positive: ``run`` lags ``ref``.

    Raises:
        ValueError: no moving sample.
    """
    idx = np.flatnonzero(moving)
    if idx.size == 0:
        raise ValueError("best_shift: no moving sample")
    k_max = int(round(max_shift / dt))
    best_k, best_e = 0, np.inf
    for k in sorted(range(-k_max, k_max + 1), key=abs):
        j = idx + k
        inside = (j >= 0) & (j < run.size)
        if not inside.any():
            continue
        e = float(np.mean((run[j[inside]] - ref[idx[inside]]) ** 2))
        if e < best_e:
            best_k, best_e = k, e
    return best_k * dt, float(np.sqrt(best_e))


def joint_shifts(ref: dict, run: dict, dt: float = LOG_PERIOD) -> tuple[np.ndarray, np.ndarray]:
    """Per joint, (shifts s (4,), errors left rad (4,)) of :func:`best_shift`, each joint over
    the samples where its reference speed is at least :data:`REST_SPEED`. ``ref``, ``run``:
    ``q`` and ``v`` (N, 4) logged every ``dt`` s from the same start."""
    n = min(len(ref["q"]), len(run["q"]))
    out = [
        best_shift(
            ref["q"][:n, j], run["q"][:n, j], np.abs(ref["v"][:n, j]) >= REST_SPEED, dt, MAX_SHIFT
        )
        for j in range(ref["q"].shape[1])
    ]
    return np.array([s for s, _ in out]), np.array([e for _, e in out])


def rest_error(ref: dict, run: dict, speed: float = REST_SPEED) -> tuple[float, int]:
    """(largest joint difference rad, instants counted) over the logged instants where every
    joint of both runs is slower than ``speed`` rad/s (NaN and 0 when there is none)."""
    n = min(len(ref["q"]), len(run["q"]))
    rest = (np.abs(ref["v"][:n]) < speed).all(axis=1) & (np.abs(run["v"][:n]) < speed).all(axis=1)
    if not rest.any():
        return float("nan"), 0
    return float(np.abs(run["q"][:n][rest] - ref["q"][:n][rest]).max()), int(rest.sum())


def gain(t: np.ndarray, volume: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """A logged volume's gain over each interval [edges[c], edges[c + 1]], m³ (linear between
    logged samples)."""
    return np.diff(np.interp(edges, t, volume))


def peak_fill(t: np.ndarray, bucket: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The bucket's largest logged volume in each interval [edges[c], edges[c + 1]), m³."""
    return np.array(
        [bucket[(t >= a) & (t < b)].max() for a, b in zip(edges[:-1], edges[1:], strict=True)]
    )


def relative_error(value: np.ndarray, ref: np.ndarray) -> float:
    """The largest |value - ref| / |ref| (inf where ref is 0 and value is not)."""
    value, ref = np.asarray(value, float), np.asarray(ref, float)
    diff = np.abs(value - ref)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(diff == 0, 0.0, diff / np.abs(ref))
    return float(rel.max())


def read_results(path: Path) -> dict:
    """``results.csv`` rows of :data:`STUDY_METRICS`, keyed (stage, cycles, metric)."""
    with open(path, newline="") as f:
        return {
            (r["stage"], r["cycles"], r["metric"]): r
            for r in csv.DictReader(f)
            if r["metric"] in STUDY_METRICS
        }


@dataclasses.dataclass
class StudyComparison:
    """A study's means against the reference study's 95 % CIs (see :func:`compare_study`)."""

    compared: int = 0
    outside: list[str] = dataclasses.field(default_factory=list)
    not_compared: list[str] = dataclasses.field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.compared > 0 and not self.outside


def _finite(text: str) -> float | None:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) else None


def compare_study(base: dict, other: dict) -> StudyComparison:
    """Every reference row with a finite CI: the other study's mean inside it (a missing or
    non-finite mean is outside); the reference rows without an interval are listed apart."""
    out = StudyComparison()
    for key, row in sorted(base.items()):
        name = "/".join(key)
        lo, hi = _finite(row["ci95_low"]), _finite(row["ci95_high"])
        if lo is None or hi is None:
            out.not_compared.append(f"{name} (n = {row.get('n', '?')})")
            continue
        out.compared += 1
        mean = _finite(other[key]["mean"]) if key in other else None
        if mean is None:
            out.outside.append(f"{name}: no mean (reference [{lo:.3f}, {hi:.3f}])")
        elif not lo <= mean <= hi:
            out.outside.append(f"{name} {mean:.3f} outside [{lo:.3f}, {hi:.3f}]")
    return out


# ------------------------------------------------------------------------ the runs


def open_loop(step_ms: float) -> dict:
    """The scripted run at ``step_ms``: t, q, v every :data:`LOG_PERIOD` s, the soil volumes
    at the control period, the script's cycle edges, the real-time factor."""
    script = dig_and_dump_script(CYCLES)
    scenario = with_step(Scenario(mode="manual"), step_ms)
    builder = DiagramBuilder()
    levers = scripted_levers(script, scenario.control_period, LEAD_IN)
    parts = add_closed_loop(builder, scenario, levers)
    fine = LogVectorOutput(parts.station.GetOutputPort(STATION_PORTS.state), builder, LOG_PERIOD)
    simulator = Simulator(builder.Build())
    end = LEAD_IN + script.total_time + TAIL
    wall = time.perf_counter()
    simulator.AdvanceTo(end)
    wall = time.perf_counter() - wall
    ctx = simulator.get_context()
    log = fine.FindLog(ctx)
    x = log.data().T
    volumes = {n: parts.logs[n].FindLog(ctx) for n in ("bucket_load", "truck_load", "spilled")}
    cycle = script.total_time / CYCLES
    return {
        "t": log.sample_times().copy(),
        "q": x[:, :4].copy(),
        "v": x[:, 4:].copy(),
        "t_soil": volumes["truck_load"].sample_times().copy(),
        "truck": volumes["truck_load"].data()[0].copy(),
        "bucket": volumes["bucket_load"].data()[0].copy(),
        "spilled": volumes["spilled"].data()[0].copy(),
        "edges": LEAD_IN + cycle * np.arange(CYCLES + 1),
        "rtf": end / wall,
    }


def compare_open_loop(ref: dict, run: dict) -> dict:
    """Criteria 1–3 of ``run`` against ``ref`` (figures and whether each holds)."""
    shifts, left = joint_shifts(ref, run)
    rest, n_rest = rest_error(ref, run)
    fill, spill = (
        [f(r["t_soil"], r[name], r["edges"]) for r in (ref, run)]
        for f, name in ((peak_fill, "bucket"), (gain, "spilled"))
    )
    soil = max(relative_error(fill[1], fill[0]), relative_error(spill[1], spill[0]))
    return {
        "shifts": shifts,
        "left": left,
        "motion": bool(np.abs(shifts).max() <= CONTROL_PERIOD + 1e-9),
        "rest": rest,
        "n_rest": n_rest,
        "rest_ok": bool(n_rest > 0 and rest <= REST_POSE),
        "fill": fill[1],
        "spill": spill[1],
        "truck": gain(run["t_soil"], run["truck"], run["edges"]),
        "soil": soil,
        "soil_ok": bool(soil <= SOIL_TOL),
    }


def run_study(step_ms: float, args, out: Path) -> tuple[Path | None, str]:
    """(results.csv of the standard study at ``step_ms``, its wall time as text); run unless
    finished, continued when a run of it was interrupted. With ``--no-run``, (None, "not
    finished") for a study not finished."""
    folder = out / f"study_{step_ms:g}ms"
    results, wall_file = folder / "results.csv", folder / "wall_time_s.txt"
    if results.is_file():
        return results, (wall_file.read_text().strip() + " s") if wall_file.is_file() else "?"
    if args.no_run:
        done = len(list((folder / "operators").glob("*.json"))) if folder.is_dir() else 0
        return None, f"not finished ({done} of {args.operators} operators)"
    if (folder / "config.pickle").is_file():
        cmd = ["--resume", str(folder)]
    else:
        scenario_file = out / f"scenario_{step_ms:g}ms.yaml"
        save_scenario(with_step(Scenario(name="study"), step_ms), scenario_file)
        cmd = ["--scenario", str(scenario_file), "--out", str(folder)]
        cmd += ["--operators", str(args.operators), "--arms", "standard"]
    cmd = [sys.executable, "-m", "sc_drake", "study", *cmd]
    cmd += ["--workers", str(args.workers), "--no-record"]
    env = dict(os.environ)  # the study and its Dask workers import this checkout's sc_drake
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(_ROOT), env.get("PYTHONPATH")) if p)
    print(f"  running: {' '.join(cmd)}", flush=True)
    wall = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    wall = time.perf_counter() - wall
    previous = float(wall_file.read_text()) if wall_file.is_file() else 0.0
    wall_file.write_text(f"{wall + previous:.0f}\n")
    print(f"  study at {step_ms:g} ms: {wall:.0f} s wall", flush=True)
    return results, f"{wall + previous:.0f} s"


# ------------------------------------------------------------------------ the report


def _print_open_loop(steps: list[float]) -> dict:
    print(f"open loop: the scripted dig-and-dump, {CYCLES} cycles, against {steps[0]:g} ms")
    print(
        "| step | shift per joint (swing, boom, stick, bucket) | error left | motion | "
        "rest: largest difference (instants) | rest | peak fill per cycle | spilled per cycle | "
        "largest soil error | soil | truck gain | RTF |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ref = open_loop(steps[0])
    found = {}
    for step in steps:
        run = ref if step == steps[0] else open_loop(step)
        c = found[step] = compare_open_loop(ref, run)
        shifts = ", ".join(f"{1e3 * s:+.0f}" for s in c["shifts"])
        litres = {k: ", ".join(f"{1e3 * m:.3f}" for m in c[k]) for k in ("fill", "spill", "truck")}
        print(
            f"| {step:g} ms | {shifts} ms | {1e3 * c['left'].max():.3f} mrad | "
            f"{_yes(c['motion'])} | {1e3 * c['rest']:.3f} mrad ({c['n_rest']}) | "
            f"{_yes(c['rest_ok'])} | {litres['fill']} L | {litres['spill']} L | "
            f"{100 * c['soil']:.2f} % | {_yes(c['soil_ok'])} | {litres['truck']} L | "
            f"{run['rtf']:.1f} |",
            flush=True,
        )
    return found


def _yes(ok: bool | None) -> str:
    return "pending" if ok is None else ("yes" if ok else "no")


def _print_studies(reference: float, steps: list[float], args, out: Path) -> dict:
    print(f"\nclosed loop: the {args.operators}-novice standard study against {reference:g} ms")
    base_path, base_wall = run_study(reference, args, out)
    print(f"  {reference:g} ms (reference): {base_wall}{' wall' if base_path else ''}")
    found = {}
    for step in steps:
        path, wall = run_study(step, args, out)
        if base_path is None or path is None:
            print(f"  {step:g} ms: {wall if path is None else f'{wall} wall'}; not compared")
            continue
        c = found[step] = compare_study(read_results(base_path), read_results(path))
        print(
            f"  {step:g} ms: {c.compared - len(c.outside)} of {c.compared} means inside the "
            f"{reference:g} ms CIs ({wall} wall)"
        )
        for line in c.outside:
            print(f"    {line}")
    if found:
        not_compared = next(iter(found.values())).not_compared
        print(f"  not compared (no interval at {reference:g} ms): {', '.join(not_compared) or '-'}")
    return found


def verdict(marks: tuple[bool | None, ...]) -> bool | None:
    """All four criteria hold (True), one fails (False), or the three open-loop ones hold and
    the closed loop was not run (None)."""
    if any(m is False for m in marks):
        return False
    return None if any(m is None for m in marks) else True


def _print_verdict(candidates: list[float], open_loop: dict, studies: dict) -> None:
    print("\n| step | motion | rest | soil | closed loop | passes |")
    print("|---|---|---|---|---|---|")
    passed, undecided = [], []
    for step in candidates:
        c = open_loop[step]
        marks = (
            c["motion"],
            c["rest_ok"],
            c["soil_ok"],
            studies[step].ok if step in studies else None,
        )
        ok = verdict(marks)
        if ok:
            passed.append(step)
        elif ok is None:
            undecided.append(step)
        passes = "undecided" if ok is None else _yes(ok)
        print(f"| {step:g} ms | " + " | ".join(_yes(m) for m in marks) + f" | {passes} |")
    print(f"\nsteps that pass all four: {', '.join(f'{s:g} ms' for s in passed) or 'none'}")
    if [s for s in undecided if not passed or s > max(passed)]:
        print(f"undecided (closed loop pending): {', '.join(f'{s:g} ms' for s in undecided)}")
    print(f"the default by the rule: {max(passed):g} ms" if passed else "no candidate passes yet")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", default="1,5,10,20", help="plant steps, ms (first: reference)")
    ap.add_argument("--study-steps", default="20,10,5", help="candidates to run the study at, ms")
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="sc_drake_out/step_size")
    ap.add_argument("--no-study", action="store_true", help="criteria 1-3 only")
    ap.add_argument(
        "--no-run", action="store_true", help="compare the finished studies only; run none"
    )
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    steps = [float(s) for s in args.steps.split(",")]
    found = _print_open_loop(steps)
    studies = {}
    if not args.no_study:
        study_steps = [float(s) for s in args.study_steps.split(",") if s]
        studies = _print_studies(steps[0], [s for s in study_steps if s != steps[0]], args, out)
    _print_verdict(sorted(steps[1:], reverse=True), found, studies)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
