"""The calibration's optimizers at the same wall budget: best loss against wall time.

    python benchmarks/calibration_optimizers.py [--optimizers tpe,tpe_median,cmaes]
        [--budget-minutes 30] [--trials 200] [--novices 10] [--cycles 9] [--workers 2]
        [--out sc_drake_out/calibration_optimizers] [--figure FILE]

Each optimizer runs ``sc_drake.study.calibrate.calibrate`` with the same configuration (the
same calibration novices in every trial, the same seeds: common random numbers), and no new
trial is asked once the budget is spent; ``--trials`` only caps the count. Finished runs are
kept in ``OUT/<optimizer>`` and resumed, not run again. Printed per optimizer: trials
complete and pruned, wall time, the best loss and when it was reached; the figure draws the
best loss so far against wall time for each.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake

from sc_drake.study.calibrate import OPTIMIZERS, CalibrationConfig, calibrate  # noqa: E402


def best_so_far(trials: list[dict]) -> tuple[list[float], list[float]]:
    """(wall s at each improvement, best loss from then on), from ``calibration.json``."""
    times, best = [], []
    current = float("inf")
    for t in sorted(trials, key=lambda t: t["wall_end_s"]):
        if t["loss"] is not None and t["loss"] < current:
            current = t["loss"]
            times.append(t["wall_end_s"])
            best.append(current)
    return times, best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--optimizers", default=",".join(OPTIMIZERS))
    ap.add_argument("--budget-minutes", type=float, default=30.0)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--novices", type=int, default=10)
    ap.add_argument("--cycles", type=int, default=9)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="sc_drake_out/calibration_optimizers")
    ap.add_argument("--figure", default=None, help="default: OUT/best_loss_vs_wall.png")
    args = ap.parse_args()
    out = Path(args.out)
    runs = {}
    for name in args.optimizers.split(","):
        config = CalibrationConfig.of_cycles(
            args.cycles, trials=args.trials, novices=args.novices, optimizer=name
        )
        folder = out / name
        summary = folder / "calibration.json"
        if not summary.is_file():
            calibrate(config, folder, workers=args.workers, budget_s=60 * args.budget_minutes)
        runs[name] = json.loads(summary.read_text())
    print(f"\nbudget {args.budget_minutes:g} min, {args.novices} novices, {args.cycles} cycles")
    print("| optimizer | complete | pruned | wall s | best loss | reached at s |")
    print("|---|---|---|---|---|---|")
    curves = {}
    for name, d in runs.items():
        times, best = best_so_far(d["trials"])
        curves[name] = (times, best)
        print(
            f"| {name} | {d['n_trials']} | {d.get('n_pruned', 0)} | {d['wall_time_s_total']:.0f} | "
            f"{d['best_loss']:.3f} | {times[-1]:.0f} |"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name, (times, best) in curves.items():
        end = runs[name]["wall_time_s_total"]
        ax.step([t / 60 for t in times + [end]], best + best[-1:], where="post", label=name)
    ax.set_xlabel("wall time, min")
    ax.set_ylabel("best loss so far (mean squared z)")
    ax.set_yscale("log")
    ax.legend()
    ax.set_title(f"calibration optimizers, {args.novices} novices, same seeds")
    fig.tight_layout()
    path = Path(args.figure) if args.figure else out / "best_loss_vs_wall.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
