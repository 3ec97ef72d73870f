"""The plant step by convergence: open-loop errors against a 1 ms reference, and the closed-loop
study at each step against the 5 ms study's confidence intervals.

    python benchmarks/step_size.py [--steps 1,2,5,10,20] [--study-steps 5,10,20]
        [--operators 10] [--workers 2] [--out sc_drake_out/step_size] [--no-study]

1. **Open loop.** The scripted dig-and-dump (two cycles, manual mode, 0.2 s of neutral levers
   first; soil on) at each plant step. Against the first step given (the reference, 1 ms):
   the largest joint error (rad), the largest cutting-edge path error (m), and per cycle the
   bucket's peak fill and the volume spilled (relative error). The real-time factor of each
   run is printed beside them (the machine may be shared: it is information, not a verdict).
2. **Closed loop.** ``sc-drake study --operators N --workers W --no-record`` with the
   scenario's plant step changed, for each of ``--study-steps``. Each row of ``results.csv``
   (arm × cycles × metric) is compared with the 5 ms study's 95 % CI. Finished studies are
   kept in ``OUT/study_<step>ms`` and not run again.

The tolerance (docs/performance.md, "The plant step") was fixed before the runs: edge path
1.2 mm, joints 1.5 mrad, soil per cycle 5 %; every closed-loop cycle-time and dirt mean
inside the 5 ms CI. The verdict per step is printed last.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake

from pydrake.systems.analysis import Simulator  # noqa: E402

from sc_drake.machine.kinematics import forward_kinematics  # noqa: E402
from sc_drake.sim.closed_loop import build_closed_loop  # noqa: E402
from sc_drake.sim.scenario import Scenario, load_scenario, save_scenario  # noqa: E402
from sc_drake.sim.scripted import dig_and_dump_script, scripted_levers  # noqa: E402

EDGE_TOL = 1.2e-3  # m
JOINT_TOL = 1.5e-3  # rad
SOIL_TOL = 0.05  # relative
LEAD_IN = 0.2  # s
CYCLES = 2
STUDY_METRICS = ("cycle_time_s", "dirt_kg")


def with_step(scenario: Scenario, step_ms: float) -> Scenario:
    """``scenario`` with the plant step ``step_ms`` ms (hydraulics keep their period)."""
    plant = dataclasses.replace(scenario.plant, time_step=step_ms / 1000.0)
    return dataclasses.replace(scenario, plant=plant)


def open_loop(step_ms: float) -> dict:
    """The scripted run at ``step_ms``: logged q (N, 4), soil volumes, wall time."""
    script = dig_and_dump_script(CYCLES)
    scenario = with_step(Scenario(mode="manual"), step_ms)
    loop = build_closed_loop(scenario, scripted_levers(script, scenario.control_period, LEAD_IN))
    simulator = Simulator(loop.diagram)
    wall = time.perf_counter()
    simulator.AdvanceTo(LEAD_IN + script.total_time)
    wall = time.perf_counter() - wall
    ctx = simulator.get_context()
    t, x = loop.log(ctx, "state")
    return {
        "t": t,
        "q": x[:, :4],
        "bucket": loop.log(ctx, "bucket_load")[1][:, 0],
        "spilled": loop.log(ctx, "spilled")[1][:, 0],
        "rtf": (LEAD_IN + script.total_time) / wall,
        "cycle_length": script.total_time / CYCLES,
    }


def per_cycle(run: dict) -> tuple[np.ndarray, np.ndarray]:
    """(peak bucket fill per script cycle (m³), volume spilled in it (m³))."""
    edges = LEAD_IN + run["cycle_length"] * np.arange(CYCLES + 1)
    peaks, spilled = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        mask = (run["t"] >= a) & (run["t"] < b)
        peaks.append(run["bucket"][mask].max())
        spilled.append(run["spilled"][mask][-1] - run["spilled"][mask][0])
    return np.array(peaks), np.array(spilled)


def compare_open_loop(ref: dict, run: dict) -> dict:
    n = min(len(ref["q"]), len(run["q"]))
    dq = np.abs(run["q"][:n] - ref["q"][:n]).max()
    tips = [np.array([forward_kinematics(q).bucket_tip for q in r["q"][:n]]) for r in (ref, run)]
    edge = np.linalg.norm(tips[1] - tips[0], axis=1).max()
    (p_ref, s_ref), (p, s) = per_cycle(ref), per_cycle(run)
    fill = np.max(np.abs(p - p_ref) / p_ref)
    spill = np.max(np.abs(s - s_ref) / np.maximum(s_ref, 1e-12))
    ok = dq <= JOINT_TOL and edge <= EDGE_TOL and fill <= SOIL_TOL and spill <= SOIL_TOL
    return {"joint_rad": dq, "edge_m": edge, "fill_rel": fill, "spill_rel": spill, "ok": ok}


def run_study(step_ms: float, args, out: Path) -> Path:
    """results.csv of the default study at ``step_ms`` (run unless already there)."""
    folder = out / f"study_{step_ms:g}ms"
    results = folder / "results.csv"
    if results.is_file():
        return results
    scenario_file = out / f"scenario_{step_ms:g}ms.yaml"
    save_scenario(with_step(load_scenario(name="bsc_sa"), step_ms), scenario_file)
    cmd = [sys.executable, "-m", "sc_drake", "study", "--scenario", str(scenario_file)]
    cmd += ["--operators", str(args.operators), "--workers", str(args.workers)]
    cmd += ["--no-record", "--out", str(folder)]
    wall = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    print(f"  study at {step_ms:g} ms: {time.perf_counter() - wall:.0f} s wall", flush=True)
    return results


def read_results(path: Path) -> dict:
    with open(path, newline="") as f:
        return {
            (r["stage"], r["cycles"], r["metric"]): r
            for r in csv.DictReader(f)
            if r["metric"] in STUDY_METRICS
        }


def compare_study(base: dict, other: dict) -> tuple[int, int, list[str]]:
    """(rows inside the base CI, rows compared, the rows outside)."""
    inside, total, outside = 0, 0, []
    for key, row in base.items():
        if key not in other or other[key]["mean"] in ("", "nan"):
            continue
        lo, hi = float(row["ci95_low"]), float(row["ci95_high"])
        if not np.isfinite(lo) or not np.isfinite(hi):
            continue
        mean = float(other[key]["mean"])
        total += 1
        if lo <= mean <= hi:
            inside += 1
        else:
            outside.append(f"{'/'.join(key)} {mean:.3f} outside [{lo:.3f}, {hi:.3f}]")
    return inside, total, outside


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", default="1,2,5,10,20", help="open-loop steps, ms (first: reference)")
    ap.add_argument("--study-steps", default="5,10,20", help="closed-loop steps, ms (5 first)")
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="sc_drake_out/step_size")
    ap.add_argument("--no-study", action="store_true", help="the open-loop part only")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    steps = [float(s) for s in args.steps.split(",")]
    print(f"open loop: scripted dig-and-dump, {CYCLES} cycles, against {steps[0]:g} ms")
    print("| step | max joint error | max edge path error | peak fill | spilled | RTF | passes |")
    print("|---|---|---|---|---|---|---|")
    ref = open_loop(steps[0])
    verdict = {}
    for step in steps:
        run = ref if step == steps[0] else open_loop(step)
        c = compare_open_loop(ref, run)
        verdict[step] = c["ok"]
        print(
            f"| {step:g} ms | {c['joint_rad'] * 1e3:.3f} mrad | {c['edge_m'] * 1e3:.3f} mm | "
            f"{100 * c['fill_rel']:.2f} % | {100 * c['spill_rel']:.2f} % | {run['rtf']:.1f} | "
            f"{'yes' if c['ok'] else 'no'} |",
            flush=True,
        )
    if args.no_study:
        return 0
    study_steps = [float(s) for s in args.study_steps.split(",")]
    base_ms = study_steps[0]
    print(f"\nclosed loop: the {args.operators}-novice default study, against {base_ms:g} ms")
    base = read_results(run_study(study_steps[0], args, out))
    for step in study_steps[1:]:
        inside, total, outside = compare_study(base, read_results(run_study(step, args, out)))
        ok = inside == total and total > 0
        verdict[step] = verdict.get(step, True) and ok
        print(f"  {step:g} ms: {inside} of {total} means inside the {study_steps[0]:g} ms CIs")
        for line in outside:
            print(f"    {line}")
    passed = [s for s, ok in verdict.items() if ok]
    print(f"\nsteps that pass: {', '.join(f'{s:g} ms' for s in passed) or 'none'}")
    print(f"largest: {max(passed):g} ms" if passed else "largest: none")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
