"""Reliance sweep: BSC/SA over BSC sand in cycles 7-9 as the novices' reliance varies.

    python benchmarks/reliance_sweep.py [--levels 0.1,0.3,0.5,0.7,0.9] [--operators 10]
        [--workers 2] [--preset paper] [--out sc_drake_out/reliance_sweep]

Every level runs the study's novices (same seeds, same demonstrations) with every novice's
``reliance`` set to the level, in the ``bsc`` and ``bsc_sa`` arms. Each level is a study of its
own under ``OUT/reliance_<level>`` (so an interrupted sweep continues where it stopped: a level
whose ``results`` exist is loaded). Prints and writes ``OUT/reliance_sweep.csv`` (level, arm,
cycles, sand per 3 cycles mean and 95 % CI, n, completed, timeouts) and the ratio of the means
of BSC/SA to BSC sand in cycles 7-9 per level, with a paired per-operator ratio; plots
``OUT/reliance_sweep.png``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from sc_drake.control.presets import PRESET_NAMES
from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.operators.params import NOVICE_POPULATION
from sc_drake.sim.scenario import Scenario, SharedControlConfig
from sc_drake.study.protocol import OperatorResult, StudyConfig
from sc_drake.study.runner import load_config, operator_path, run_study
from sc_drake.study.settings import StudySettings
from sc_drake.study.stats import GROUPS, mean_ci95


def _group_lb(op: OperatorResult, arm: str, group: str) -> float | None:
    a, b = (int(x) for x in group.split("-"))
    dirt = op.stages[arm].dirt_kg
    return None if len(dirt) < b else float(np.sum(dirt[a - 1 : b])) * LB_PER_KG


def _level(level: float, args, out: Path) -> list[OperatorResult]:
    config = StudyConfig(
        StudySettings(n_operators=args.operators, arms=("bsc", "bsc_sa"), population="hand"),
        scenario=Scenario(shared_control=SharedControlConfig(preset=args.preset)),
        record_operator=None,
        population=dataclasses.replace(NOVICE_POPULATION, reliance=(level, level)),
    ).resolved()
    folder = out / f"reliance_{level:.2f}"
    complete = (folder / "config.pickle").is_file() and all(
        operator_path(folder, i).is_file() for i in range(args.operators)
    )
    if complete and load_config(folder) == config:
        ops = [
            OperatorResult.from_json(json.loads(operator_path(folder, i).read_text()))
            for i in range(args.operators)
        ]
        print(f"reliance {level:.2f}: loaded from {folder}")
        return ops
    resume = (folder / "config.pickle").is_file() and load_config(folder) == config
    t0 = time.perf_counter()
    res = run_study(config, folder, workers=args.workers, progress=False, resume=resume)
    print(f"reliance {level:.2f}: {time.perf_counter() - t0:.0f} s wall")
    return res.operators


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--levels", default="0.1,0.3,0.5,0.7,0.9")
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", choices=PRESET_NAMES, default="paper")
    ap.add_argument("--out", default="sc_drake_out/reliance_sweep")
    args = ap.parse_args()
    levels = [float(x) for x in args.levels.split(",")]
    if len(levels) < 1 or not all(0.0 <= x <= 1.0 for x in levels):
        ap.error(f"--levels must be reliance values in [0, 1], got {args.levels!r}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    table, ratios = [], []
    for level in levels:
        ops = _level(level, args, out)
        for arm in ("bsc", "bsc_sa"):
            for group in GROUPS:
                vals = [v for op in ops if (v := _group_lb(op, arm, group)) is not None]
                done = sum(all(o == "completed" for o in op.stages[arm].outcomes[:9]) for op in ops)
                touts = sum(o == "timeout" for op in ops for o in op.stages[arm].outcomes)
                m, lo, hi = mean_ci95(np.array(vals)) if vals else (np.nan,) * 3
                table.append((level, arm, group, m, lo, hi, len(vals), done, touts))
        pairs = [
            (_group_lb(op, "bsc_sa", "7-9"), _group_lb(op, "bsc", "7-9"))
            for op in ops
            if _group_lb(op, "bsc_sa", "7-9") is not None and _group_lb(op, "bsc", "7-9")
        ]
        sa = [a for a, _ in pairs]
        bs = [b for _, b in pairs]
        ratio = float(np.mean(sa) / np.mean(bs)) if pairs else float("nan")
        paired = [a / b for a, b in pairs if b > 0]
        pm, plo, phi = mean_ci95(np.array(paired)) if len(paired) >= 1 else (np.nan,) * 3
        ratios.append((level, ratio, pm, plo, phi, len(pairs)))
    with (out / "reliance_sweep.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            [
                "reliance",
                "arm",
                "cycles",
                "dirt_lb_mean",
                "ci95_low",
                "ci95_high",
                "n",
                "completed_1_9",
                "timeouts",
            ]
        )
        for row in table:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])
    with (out / "reliance_ratio.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["reliance", "ratio_of_means", "paired_mean", "ci95_low", "ci95_high", "n"])
        for row in ratios:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])
    print(f"\n{'reliance':>8s} {'arm':7s} {'cycles':6s} {'lb/3':>6s} {'95% CI':>16s} n done tout")
    for level, arm, group, m, lo, hi, n, done, touts in table:
        print(
            f"{level:8.2f} {arm:7s} {group:6s} {m:6.2f} [{lo:6.2f}, {hi:6.2f}] "
            f"{n:2d} {done:4d} {touts:4d}"
        )
    print("\nBSC/SA over BSC sand, cycles 7-9 (paper: 4.65 / 2.53 = 1.84)")
    print(f"{'reliance':>8s} {'ratio of means':>14s} {'paired mean [95% CI]':>28s} {'n':>3s}")
    for level, ratio, pm, plo, phi, n in ratios:
        print(f"{level:8.2f} {ratio:14.2f} {pm:10.2f} [{plo:6.2f}, {phi:6.2f}] {n:3d}")
    print(f"\nwall time {time.perf_counter() - wall:.0f} s")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sc_drake.viz.figures import save_figure

    fig, ax = plt.subplots(figsize=(6, 4))
    lv = np.array([r[0] for r in ratios])
    ax.plot(lv, [r[1] for r in ratios], "o-", label="ratio of means")
    ax.errorbar(
        lv + 0.01,
        [r[2] for r in ratios],
        yerr=[[r[2] - r[3] for r in ratios], [r[4] - r[2] for r in ratios]],
        fmt="s",
        capsize=3,
        label="paired per-operator ratio (95 % CI)",
    )
    ax.axhline(4.65 / 2.53, color="tab:red", ls="--", label="paper (4.65 / 2.53)")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("novice reliance")
    ax.set_ylabel("BSC/SA ÷ BSC sand, cycles 7-9")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    print(f"wrote {save_figure(fig, out / 'reliance_sweep.png')}")


if __name__ == "__main__":
    main()
