"""Benchmark and evaluation of subgoal identification (MCV + BNPC). Prints measured figures.

    python benchmarks/identification.py [--out-dir DIR] [--seeds 10] [--quick]

1. MCV time for 10^6 samples x 4 channels, n = 50 (target <= 0.3 s), and for other n (the
   cost must not grow with n);
2. speed-up over the Algorithm 1 loop on a slice, measured in the same run (target >= 50x);
3. a whole identification (MCV + BNPC) of a 10-minute, 50 Hz synthetic demonstration
   (target <= 5 s), and the threshold baseline on the same data;
4. per-seed scores (found / redundant / missed, tolerance in eq. 9 units) of MCV and of the
   threshold baseline on synthetic 4-DOF demonstrations (3 cycles, 7 subgoals);
5. a gamma x n stability sweep, a concentration sweep and a threshold-level sweep;
6. the figures of one demonstration, for both methods (paths printed).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sc_drake.identification import (
    ClusteringParams,
    IdentificationParams,
    SubgoalIdentifier,
    SyntheticDemo,
    SyntheticDemoParams,
    ThresholdParams,
    generate_demo,
    mcv_algorithm1,
    motion_command_variance,
    score_subgoals,
)
from sc_drake.identification.figures import write_fit_figures
from sc_drake.identification.normalize import half_span
from sc_drake.identification.synthetic import DEFAULT_TOLERANCE


def best_time(fn: Callable[[], object], repeats: int = 3) -> float:
    """Minimum wall time of ``repeats`` calls, s."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_mcv() -> None:
    rng = np.random.default_rng(0)
    big = rng.uniform(-1.0, 1.0, size=(1_000_000, 4))
    t_big = best_time(lambda: motion_command_variance(big, 50))
    print(f"MCV 1e6 x 4, n = 50: {t_big:.3f} s   (target <= 0.3 s)")
    for n in (5, 500, 5000):
        t_n = best_time(lambda n=n: motion_command_variance(big, n))
        print(f"MCV 1e6 x 4, n = {n}: {t_n:.3f} s")
    sl = big[:20_000]
    t0 = time.perf_counter()
    ref = mcv_algorithm1(sl, 50)
    t_loop = time.perf_counter() - t0
    t_vec_slice = best_time(lambda: motion_command_variance(sl, 50))
    fast = motion_command_variance(sl, 50)
    err = float(np.nanmax(np.abs(fast - ref)))
    loop_per = t_loop / (sl.shape[0] - 49)
    vec_per = t_big / (big.shape[0] - 49)
    print(
        f"Algorithm 1 loop on a {sl.shape[0]}-sample slice: {t_loop:.3f} s "
        f"({loop_per * 1e6:.1f} us/window; extrapolated to 1e6: {loop_per * 1e6:.1f} s)"
    )
    print(
        f"speed-up over the loop: {loop_per / vec_per:.0f}x per window at 1e6 samples, "
        f"{t_loop / t_vec_slice:.0f}x on the same slice (target >= 50x); "
        f"max |fast - loop| = {err:.1e}"
    )


def ten_minute_demo() -> None:
    params = SyntheticDemoParams(n_cycles=30)
    demo = generate_demo(params, seed=0)
    log = demo.log
    print(
        f"10-minute demo: {log.n_samples} samples at 50 Hz = {log.t[-1]:.0f} s, "
        f"{params.n_cycles} cycles"
    )
    warm_by = {}
    for method, rule in (("mcv", "paper"), ("mcv", "recurrent"), ("threshold", "recurrent")):
        ident = SubgoalIdentifier(IdentificationParams(method=method, subgoal_rule=rule))
        t0 = time.perf_counter()
        model = ident.fit(log)
        cold = time.perf_counter() - t0
        warm = warm_by[method, rule] = best_time(lambda ident=ident: ident.fit(log), repeats=2)
        sc = score_subgoals(model.subgoals, demo.subgoals, half_span(model.state_range))
        print(
            f"  {method:9s} {rule:9s}: whole identification {cold:.2f} s (first call), "
            f"{warm:.2f} s (warm) (target <= 5 s); {int(ident.distribution_mask_.sum())} "
            f"distribution points, {model.n_subgoals} subgoals: found {sc.found}, redundant "
            f"{sc.redundant}, missed {sc.missed}"
        )
    ratio = warm_by["mcv", "paper"] / warm_by["mcv", "recurrent"]
    print(f"  MCV: the recurrent rule takes 1/{ratio:.0f} of the paper's rule's time (same run)")


def score(demos: list[SyntheticDemo], **kw: Any) -> tuple[np.ndarray, int]:
    """Per-seed (found, redundant, missed) and the number of perfect seeds."""
    rows = []
    for demo in demos:
        model = SubgoalIdentifier(IdentificationParams(**kw)).fit(demo.log)
        sc = score_subgoals(model.subgoals, demo.subgoals, half_span(model.state_range))
        rows.append((sc.found, sc.redundant, sc.missed))
    arr = np.array(rows)
    return arr, int(np.sum((arr[:, 1] == 0) & (arr[:, 2] == 0)))


def evaluation(seeds: int, quick: bool) -> None:
    demos = [generate_demo(seed=s) for s in range(seeds)]
    k = demos[0].subgoals.shape[0]
    print(
        f"\nPer-seed scores, {seeds} seeds x 3 cycles x {k} subgoals, tolerance "
        f"{DEFAULT_TOLERANCE} (eq. 9 units), default parameters:"
    )
    mcv, mcv_perfect = score(demos, method="mcv")
    thr, thr_perfect = score(demos, method="threshold")
    print("  seed | MCV found redundant missed | threshold found redundant missed")
    for s in range(seeds):
        print(
            f"  {s:4d} | {mcv[s, 0]:9d} {mcv[s, 1]:9d} {mcv[s, 2]:6d} | "
            f"{thr[s, 0]:15d} {thr[s, 1]:9d} {thr[s, 2]:6d}"
        )
    print(
        f"  total| {mcv[:, 0].sum():9d} {mcv[:, 1].sum():9d} {mcv[:, 2].sum():6d} | "
        f"{thr[:, 0].sum():15d} {thr[:, 1].sum():9d} {thr[:, 2].sum():6d}"
    )
    print(
        f"  MCV: {mcv[:, 0].sum()}/{seeds * k} found, all {k} found in "
        f"{int(np.sum(mcv[:, 0] == k))}/{seeds} seeds, perfect (no redundant, none missed) in "
        f"{mcv_perfect}/{seeds}; threshold perfect in {thr_perfect}/{seeds}; MCV has fewer "
        f"redundant than threshold in {int(np.sum(mcv[:, 1] < thr[:, 1]))}/{seeds} seeds"
    )

    gammas = (0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)
    windows = (10, 15, 20, 25, 30, 40) if not quick else (15, 25)
    print("\ngamma x n sweep (MCV): found/redundant/missed totals over the seeds, [perfect seeds]")
    print("   n \\ gamma " + "".join(f"{g:>16}" for g in gammas))
    for n in windows:
        cells = []
        for g in gammas:
            arr, perfect = score(demos, window=n, gamma=g)
            f, r, m = arr.sum(axis=0)
            cells.append(f"{f}/{r}/{m} [{perfect}]")
        print(f"  {n:3d} ({n / 50:.2f} s)" + "".join(f"{c:>16}" for c in cells))

    print("\nDP concentration sweep (MCV, defaults otherwise): found/redundant/missed [perfect]")
    for conc in (0.001, 0.01, 0.1, 1.0, 10.0):
        arr, perfect = score(demos, clustering=ClusteringParams(concentration=conc))
        f, r, m = arr.sum(axis=0)
        print(f"  concentration {conc:>6}: {f}/{r}/{m} [{perfect}]")

    print("\nThreshold baseline, dead band sweep (eq. 9 units): found/redundant/missed [perfect]")
    for thr_level in (0.05, 0.1, 0.2, 0.3):
        arr, perfect = score(
            demos, method="threshold", threshold=ThresholdParams(threshold=thr_level)
        )
        f, r, m = arr.sum(axis=0)
        print(f"  threshold {thr_level:>4}: {f}/{r}/{m} [{perfect}]")


def figures(out_dir: Path) -> None:
    demo = generate_demo(seed=0)
    print(f"\nFigures of seed 0 in {out_dir}:")
    for method in ("mcv", "threshold"):
        ident = SubgoalIdentifier(IdentificationParams(method=method))
        ident.fit(demo.log)
        for p in write_fit_figures(out_dir / method, demo.log, ident):
            print(f"  {p}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=Path("/tmp/sc_drake_identification"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--quick", action="store_true", help="smaller sweep")
    args = parser.parse_args()
    load = os.getloadavg()
    print(
        f"machine: {os.cpu_count()} CPUs, load average "
        f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1 / 5 / 15 min)"
    )
    bench_mcv()
    ten_minute_demo()
    evaluation(args.seeds, args.quick)
    figures(args.out_dir)


if __name__ == "__main__":
    main()
