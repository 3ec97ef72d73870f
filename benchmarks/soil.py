"""Soil update per control step on the default grid, and dirt per cycle over 9 scripted cycles.

Runs the scripted dig-and-dump cycle (:mod:`sc_drake.soil.cycle`) on the default 120 x 80 grid
(5 mm cells) and times every ``Soil.step(q)`` (forward kinematics, cut, pour, relaxation) and,
separately, ``Soil.step_edge`` on the same edge poses (the update without kinematics). Prints
the median (target <= 0.2 ms), 90th/99th percentiles and mean over all steps, and the medians
of the steps that cut soil and of those that relaxed it, as wall time and as this thread's CPU
time (the latter less disturbed by other processes on a shared machine). Then prints dirt
delivered to the truck per cycle for three scripts:

- fixed poses (every cycle repeats the first cycle's joint poses);
- surface-following, volume rule (each cycle's drag height from the current terrain so that
  the drag strip holds ``--target`` m³, :func:`dig_height_for_volume`);
- surface-following, depth rule (drag ``--cut-depth`` below the current mean surface along
  the drag line, :func:`surface_reference`).

Finally the cost of one ``SoilModel`` update inside a Drake Simulator (one cycle).

Usage: ``python benchmarks/soil.py [--cycles N] [--target V] [--cut-depth D]``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from sc_drake.soil import Soil, SoilParams, edge_pose
from sc_drake.soil.cycle import (
    DigCycle,
    cycle_trajectory,
    dig_height_for_volume,
    run_cycles,
    surface_reference,
)


def _stats(name: str, t: np.ndarray, cpu: np.ndarray) -> None:
    us, cus = t * 1e6, cpu * 1e6
    print(
        f"{name:<34s} n={us.size:6d}  wall: median {np.median(us):7.1f} us  p90 "
        f"{np.percentile(us, 90):7.1f}  p99 {np.percentile(us, 99):7.1f}  mean {us.mean():7.1f}"
        f"  | cpu: median {np.median(cus):7.1f}  mean {cus.mean():7.1f}"
    )


def time_steps(n_cycles: int, target: float) -> None:
    """Time Soil.step and Soil.step_edge over surface-following cycles."""
    params = SoilParams()
    cyc = DigCycle()
    soil = Soil(params)
    edge_soil = Soil(params)
    t_step, t_edge, c_step, c_edge, cut, relaxed = [], [], [], [], [], []
    for _ in range(n_cycles):
        z = dig_height_for_volume(soil.terrain, target, cyc)
        for q in cycle_trajectory(z, params.time_step, cyc):
            b0, v0, dirty0 = soil.bucket_volume, soil.version, not soil.settled
            c0, a = time.thread_time(), time.perf_counter()
            soil.step(q)
            t_step.append(time.perf_counter() - a)
            c_step.append(time.thread_time() - c0)
            cut.append(soil.bucket_volume > b0)
            relaxed.append(dirty0 and not soil.edge_in_soil and soil.version != v0)
            e = edge_pose(q, params)
            c0, a = time.thread_time(), time.perf_counter()
            edge_soil.step_edge(e.center, e.lateral, e.bucket_pitch)
            t_edge.append(time.perf_counter() - a)
            c_edge.append(time.thread_time() - c0)
    t_step, t_edge = np.array(t_step), np.array(t_edge)
    c_step, c_edge = np.array(c_step), np.array(c_edge)
    cut, relaxed = np.array(cut), np.array(relaxed)
    load = os.getloadavg()[0]
    print(
        f"grid {params.grid_shape}, cell {params.cell_size * 1e3:.1f} mm, {n_cycles} cycles; "
        f"load average {load:.1f} on {os.cpu_count()} CPUs (wall times inflate under load)"
    )
    _stats("Soil.step(q), all steps", t_step, c_step)
    _stats("Soil.step_edge, all steps", t_edge, c_edge)
    _stats("Soil.step(q), steps that cut", t_step[cut], c_step[cut])
    _stats("Soil.step(q), steps that relaxed", t_step[relaxed], c_step[relaxed])
    print(f"max conservation error: {soil.volume_error:.2e} (relative)")


def dirt_per_cycle(n_cycles: int, target: float, cut_depth: float) -> None:
    """Print dirt delivered per cycle for the fixed, volume-rule and depth-rule scripts."""
    for label, follow in (("fixed poses", False), ("following, volume rule", True)):
        run = run_cycles(Soil(), n_cycles, follow_surface=follow, target_volume=target)
        d = run.dirt * 1e6
        print(
            f"{label:<26s} dirt/cycle (mL): {np.array2string(d, precision=1)}  "
            f"last/first {d[-1] / d[0]:.3f}  max|dev| {np.max(np.abs(d / d[0] - 1)):.3f}  "
            f"max vol err {run.max_volume_error:.1e}"
        )
        print(f"{'':<26s} dig z (mm):       {np.array2string(run.dig_z * 1e3, precision=1)}")
    soil, cyc, dirt = Soil(), DigCycle(), []
    for _ in range(n_cycles):
        z = surface_reference(soil.terrain, cyc) - cut_depth
        t0 = soil.truck_volume
        for q in cycle_trajectory(z, soil.params.time_step, cyc):
            soil.step(q)
        dirt.append(soil.truck_volume - t0)
    d = np.array(dirt) * 1e6
    cap = soil.params.capacity * 1e6
    print(
        f"{'following, depth rule':<26s} dirt/cycle (mL): {np.array2string(d, precision=1)}  "
        f"last/first {d[-1] / d[0]:.3f}  (capacity {cap:.0f} mL, cut {cut_depth * 1e3:.0f} mm)"
    )


def time_system(target: float) -> None:
    """Cost per update of the SoilModel LeafSystem in a Simulator, one cycle."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from sc_drake.sim.scripted import add_scripted_soil_cycle

    builder = DiagramBuilder()
    _, _, t_end = add_scripted_soil_cycle(builder, target)
    n = int(round(t_end / 0.01)) + 1
    sim = Simulator(builder.Build())
    sim.Initialize()
    a = time.perf_counter()
    sim.AdvanceTo(t_end)
    wall = time.perf_counter() - a
    print(
        f"SoilModel in Simulator: {n} updates, {wall / n * 1e6:.1f} us per update "
        f"(incl. Drake's state copies), real-time factor {t_end / wall:.1f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=9)
    ap.add_argument("--target", type=float, default=4.0e-4, help="volume rule target, m³")
    ap.add_argument("--cut-depth", type=float, default=0.035, help="depth rule cut, m")
    args = ap.parse_args()
    time_steps(args.cycles, args.target)
    dirt_per_cycle(args.cycles, args.target, args.cut_depth)
    time_system(args.target)


if __name__ == "__main__":
    main()
