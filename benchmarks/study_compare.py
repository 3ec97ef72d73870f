"""Two study runs side by side, per arm and group: what became of the cycles, time and sand.

    python benchmarks/study_compare.py BEFORE_DIR AFTER_DIR [--markdown]

Each directory is a ``sc-drake study --out`` directory (its ``operators/NNN.json``). Prints,
per arm and group of three cycles, for each run: the operators who completed and were scored,
the cycles completed but unscored and timed out (from the operators' outcomes and the cycles'
fates; a run that recorded no fates counts the completed cycles beyond those the monitor
scored), the mean cycle time (s) and sand (lb) over the
operators scored; then each operator whose manual cycle times or sand differ between the runs.

Nothing is chosen from these figures.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

LB_PER_KG = 2.2046226218487757


def load(out: Path) -> list[dict]:
    files = sorted((out / "operators").glob("*.json"))
    if not files:
        raise SystemExit(f"study_compare: no operators/*.json in {out}")
    return [json.loads(f.read_text()) for f in files]


def groups(ops: list[dict]) -> dict[tuple[str, str], dict]:
    out = {}
    for arm in ops[0]["stages"]:
        n = max(len(op["stages"][arm]["outcomes"]) for op in ops)
        for g in range(n // 3):
            a, b = 3 * g, 3 * g + 3
            done = unscored = timeouts = 0
            times, sand = [], []
            for op in ops:
                st = op["stages"][arm]
                got = st["outcomes"][a:b]
                timeouts += sum(o == "timeout" for o in got)
                if "fates" in st:
                    unscored += sum(f["fate"] == "unscored" for f in st["fates"][a:b])
                else:  # a run without fates: completed cycles beyond those the monitor scored
                    n_scored = max(0, min(len(st["cycle_times"]), b) - a)
                    unscored += max(0, sum(o == "completed" for o in got) - n_scored)
                if len(st["cycle_times"]) >= b:
                    times.append(float(np.mean(st["cycle_times"][a:b])))
                    sand.append(float(np.sum(st["dirt_kg"][a:b])) * LB_PER_KG)
                    done += len(got) == 3 and all(o == "completed" for o in got)
            out[arm, f"{a + 1}-{b}"] = {
                "done": done,
                "n": len(ops),
                "unscored": unscored,
                "timeouts": timeouts,
                "time": np.mean(times) if times else float("nan"),
                "sand": np.mean(sand) if sand else float("nan"),
                "scored": len(times),
            }
    return out


def markdown(gb: dict, ga: dict) -> None:
    """The side-by-side table as Markdown rows (completed, unscored, timeouts, time, sand)."""
    print(
        "| arm | cycles | completed | unscored | timeouts | cycle time [s] | sand [lb / 3 cycles] |"
    )
    print("|---|---|---|---|---|---|---|")
    for key in ga:
        b, a = gb.get(key), ga[key]
        if b is None:
            continue

        def pair(name, fmt, b=b, a=a):
            return f"{format(b[name], fmt)} → {format(a[name], fmt)}"

        print(
            f"| {key[0]} | {key[1]} | {b['done']}/{b['n']} → {a['done']}/{a['n']} | "
            f"{pair('unscored', 'd')} | {pair('timeouts', 'd')} | {pair('time', '.1f')} | "
            f"{pair('sand', '.2f')} |"
        )


def main() -> int:
    args = [a for a in sys.argv[1:] if a != "--markdown"]
    if len(args) != 2:
        print("usage: study_compare.py BEFORE_DIR AFTER_DIR [--markdown]", file=sys.stderr)
        return 2
    before, after = (load(Path(p)) for p in args)
    gb, ga = groups(before), groups(after)
    if "--markdown" in sys.argv:
        markdown(gb, ga)
        return 0
    print(
        f"{'arm':14s} {'cycles':6s} | {'completed':>9s} {'unscored':>8s} {'timeouts':>8s} "
        f"{'time s':>7s} {'sand lb':>7s} | {'completed':>9s} {'unscored':>8s} {'timeouts':>8s} "
        f"{'time s':>7s} {'sand lb':>7s}"
    )
    for key in sorted(set(gb) | set(ga), key=lambda k: (list(ga or gb).index(k), k)):
        cells = []
        for g in (gb, ga):
            c = g.get(key)
            if c is None:
                cells.append(" " * 45)
                continue
            cells.append(
                f"{c['done']:>4d}/{c['n']:<4d} {c['unscored']:8d} {c['timeouts']:8d} "
                f"{c['time']:7.1f} {c['sand']:7.2f}"
            )
        print(f"{key[0]:14s} {key[1]:6s} | {cells[0]} | {cells[1]}")
    print("\nmanual arm, operators whose results differ (cycle times s; sand kg):")
    changed = 0
    for ob, oa in zip(before, after, strict=True):
        mb, ma = ob["stages"]["manual"], oa["stages"]["manual"]
        if mb["cycle_times"] != ma["cycle_times"] or mb["dirt_kg"] != ma["dirt_kg"]:
            changed += 1
            tb, ta = (
                np.round(mb["cycle_times"], 2).tolist(),
                np.round(ma["cycle_times"], 2).tolist(),
            )
            sb, sa = np.round(mb["dirt_kg"], 3).tolist(), np.round(ma["dirt_kg"], 3).tolist()
            print(
                f"  operator {ob['index']:3d} ({ob['operator']}): {tb} -> {ta}; {sb} -> {sa}; "
                f"outcomes {mb['outcomes']} -> {ma['outcomes']}"
            )
    print(f"  {changed} of {len(before)} changed")
    accepted(Path(args[1]), after)
    return 0


def accepted(out: Path, ops: list[dict]) -> None:
    """Phases accepted, by reason, per arm of the second run, and the reliance acceptances per
    operator against the operator's reliance (needs the run's fates and ``config.pickle``)."""
    if "fates" not in next(iter(ops[0]["stages"].values())):
        return
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from sc_drake.study.runner import load_config

    config = load_config(out)
    reliance = [config.population.sample(op["seeds"][0]).reliance for op in ops]
    print(f"\nphases accepted per cycle, by reason ({out}):")
    for arm in ops[0]["stages"]:
        counts: dict[str, int] = {}
        n_cycles = 0
        for op in ops:
            for f in op["stages"][arm]["fates"]:
                n_cycles += 1
                for k, v in f["accepted"].items():
                    counts[k] = counts.get(k, 0) + v
        text = ", ".join(f"{k} {v / max(n_cycles, 1):.2f}" for k, v in sorted(counts.items()))
        print(f"  {arm:14s} {n_cycles:4d} cycles: {text}")
    print("reliance acceptances per assisted cycle against the operator's reliance:")
    order = np.argsort(reliance)
    for i in order:
        op = ops[i]
        per = []
        for arm, st in op["stages"].items():
            if arm == "manual":
                continue
            n = len(st["fates"])
            per.append(sum(f["accepted"].get("reliance", 0) for f in st["fates"]) / max(n, 1))
        print(f"  operator {op['index']:3d}: reliance {reliance[i]:.3f}, {np.mean(per):.2f}")


if __name__ == "__main__":
    raise SystemExit(main())
