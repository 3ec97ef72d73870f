"""Wall time of the full virtual study with 1 and 2 workers, and of `sc-drake demo`.

    python benchmarks/study.py [--operators 10] [--skip-one-worker] [--out DIR]

Targets: ≤ 5 min with 2 workers on a 2-core machine, scaling ≥ 1.7× from 1 to 2 workers;
`sc-drake demo` ≤ 2 min.
Both studies must give identical numbers; the script checks it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sc_drake.study.protocol import StudyConfig
from sc_drake.study.runner import print_study, run_study
from sc_drake.study.settings import StudySettings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--operators", type=int, default=10)
    ap.add_argument("--skip-one-worker", action="store_true")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="sc_drake_study_bench_"))
    config = StudyConfig(StudySettings(n_operators=args.operators, population="hand"))
    two = run_study(config, out / "workers2", workers=2, progress=False)
    print_study(two)
    print(f"\nstudy, 2 workers: {two.wall_time:.1f} s wall")
    if not args.skip_one_worker:
        one = run_study(config, out / "workers1", workers=1, progress=False)
        print(f"study, 1 worker:  {one.wall_time:.1f} s wall")
        print(f"scaling 1 → 2 workers: {one.wall_time / two.wall_time:.2f}x (target >= 1.7)")
        same = (out / "workers1" / "results.csv").read_text() == (
            out / "workers2" / "results.csv"
        ).read_text()
        print(f"identical results.csv with 1 and 2 workers: {same}")
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "sc_drake", "demo", "--out", str(out / "demo")],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    print(f"sc-drake demo: {wall:.1f} s wall (exit {proc.returncode}; target <= 120 s)")
    if proc.returncode != 0:
        print(proc.stderr[-2000:])


if __name__ == "__main__":
    main()
