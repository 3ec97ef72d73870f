"""Soak: BSC/SA (``paper`` preset) for 100 cycles on one deepening trench, one novice.

The subgoals are identified (MCV + BNPC, the study's ``TASK_IDENTIFICATION``) from a 3-cycle
skilled demonstration recorded first. Then one trial (``TrialRun``, mode ``bsc_sa``) runs a
novice for ``--cycles`` cycles on a single trench that is never reset, so it deepens cycle
after cycle; a trial hook (:class:`SoakChecks`) measures every cycle as it ends, at the
trial's 0.5 s stopping points. Shown and printed:

1. **no NaN** in any logged signal (every new sample of the loop's log sink, checked at each
   cycle end) nor in the continuous state, apart from the two signals that use NaN as a
   documented "no value" (:func:`nan_check`; those samples are counted and printed);
2. **soil volume conserved**: ``|terrain + bucket + truck + spilled - initial| / initial``
   (``Soil.volume_error``), checked every 0.5 s, max <= 1e-9;
3. **RSS growth** (psutil) between the end of cycle 10 and the end of the last cycle < 10 %;
   the log sink's own data (samples x rows x 8 bytes, plus the times) is given beside it,
   since the log grows with the run (one sample per control period);
4. **adjusted subgoals inside the joint limits** (``JOINT_LOWER``/``JOINT_UPPER``), at every
   cycle end;
5. **per-cycle wall time flat**: median wall time of cycles 10-20 against cycles 90-100 (the
   last 11 cycles of a shorter run), within 10 %; the wall time per simulated second (the
   simulator's cost, independent of how long a cycle lasts) and the process CPU time are
   given too, since the machine may be shared.

``--clear-log`` empties the log sink after each cycle (Drake's ``VectorLog.Clear()``, once the
cycle's samples are checked), so the log no longer grows with the run.

    python benchmarks/soak.py [--cycles 100] [--novice 3] [--seed 0] [--demo-seed 11]
        [--clear-log] [--json soak.json]
    python benchmarks/soak.py --from-json soak.json   # the assessment of a saved run again

Exit code 0 if every property holds, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))  # this checkout's sc_drake, not an installed copy

import numpy as np  # noqa: E402
import psutil  # noqa: E402

VOLUME_TOL = 1e-9
RSS_TOL = 0.10
WALL_TOL = 0.10


def _window(values: list[float], first: int, last: int) -> list[float]:
    """Values of cycles ``first``..``last`` (1-based, inclusive)."""
    return values[first - 1 : last]


def nan_check(logs: dict, data: np.ndarray, times: np.ndarray) -> tuple[dict, dict]:
    """Non-finite values of the log's ``data`` (rows x samples), by signal.

    Two signals use NaN as a documented "no value": ``operator_intended_target`` (NaN before
    the operator's first update and once it has finished its cycles, phase 7) and ``aehr``
    (all 8 values NaN when there is no box, i.e. outside the AEHR, hold = 0). NaN there is
    counted as a sentinel when it follows that rule; any other non-finite value is unexpected.

    Returns:
        (unexpected: signal -> samples, sentinel: signal -> samples)
    """
    bad = {name: ~np.isfinite(data[ch.rows]) for name, ch in logs.items()}
    unexpected: dict[str, int] = {}
    sentinel: dict[str, int] = {}
    phase = data[logs["operator_phase"].rows][0] if "operator_phase" in logs else None
    hold = data[logs["hold"].rows][0] if "hold" in logs else None
    for name, mask in bad.items():
        any_bad = mask.any(axis=0)
        if not any_bad.any():
            continue
        allowed = np.zeros_like(any_bad)
        if name == "operator_intended_target" and phase is not None:
            allowed = mask.all(axis=0) & ((times <= 0.0) | (phase >= 7))
        elif name == "aehr" and hold is not None:
            allowed = mask.all(axis=0) & (hold == 0.0)
        n_sentinel = int(np.count_nonzero(any_bad & allowed))
        n_other = int(np.count_nonzero(any_bad & ~allowed))
        if n_sentinel:
            sentinel[name] = n_sentinel
        if n_other:
            unexpected[name] = n_other
    return unexpected, sentinel


class SoakChecks:
    """The soak's measurements, as a trial hook: the soil volume at every stopping point, and
    at every cycle end the log's new samples, the subgoals, the memory and the times."""

    def __init__(self, args: argparse.Namespace) -> None:
        from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER

        self.args = args
        self.proc = psutil.Process()
        self.lower, self.upper = np.asarray(JOINT_LOWER), np.asarray(JOINT_UPPER)
        self.per_cycle: list[dict] = []
        self.nan_found: list[str] = []
        self.sentinels: dict[str, int] = {}
        self.max_volume_error = 0.0
        self.checked = 0  # log samples checked so far (since the last clear)
        self.samples_total = 0

    def _soil(self, run):
        return run.loop.soil.get_soil(run.loop.soil.GetMyContextFromRoot(run.context))

    def on_start(self, run) -> None:
        self.sink = run.loop.logs["state"].sink
        self.rows = self.sink.get_input_port().size()
        self.initial_volume = self._soil(run).initial_volume
        self.wall_mark, self.cpu_mark, self.sim_mark = time.perf_counter(), time.process_time(), 0.0

    def on_check(self, run, cycles_done: int) -> None:
        self.max_volume_error = max(self.max_volume_error, self._soil(run).volume_error)

    def _check_log(self, run, done: int) -> int:
        """NaN checks of the samples logged since the last cycle end; the samples so far."""
        log = self.sink.FindLog(run.context)
        fresh = log.data()[:, self.checked :]
        times = log.sample_times()[self.checked :]
        unexpected, sentinel = nan_check(run.loop.logs, fresh, times)
        for name, count in sentinel.items():
            self.sentinels[name] = self.sentinels.get(name, 0) + count
        if unexpected or not np.all(np.isfinite(times)):
            self.nan_found.append(f"cycle {done}: {unexpected or 'sample times'}")
        xc = run.context.get_continuous_state_vector().CopyToVector()
        if not np.all(np.isfinite(xc)):
            self.nan_found.append(f"cycle {done}: continuous state")
        n_samples = log.num_samples()
        self.samples_total += n_samples - self.checked
        self.checked = n_samples
        return n_samples

    def on_cycle(self, run, done: int) -> None:
        now_wall, now_cpu, now_sim = (
            time.perf_counter(),
            time.process_time(),
            run.context.get_time(),
        )
        n_samples = self._check_log(run, done)
        soil = self._soil(run)
        outside = float(
            np.max(np.maximum(self.lower - run.subgoals_now(), run.subgoals_now() - self.upper))
        )
        records = run.cycle_records()
        rec = {
            "cycle": done,
            "sim_time_s": now_sim,
            "cycle_sim_s": now_sim - self.sim_mark,
            "wall_s": now_wall - self.wall_mark,
            "cpu_s": now_cpu - self.cpu_mark,
            "rss_bytes": self.proc.memory_info().rss,
            "log_samples": n_samples,
            "log_bytes": n_samples * (self.rows + 1) * 8,
            "volume_error": soil.volume_error,
            "terrain_m3": soil.ground_volume,
            "bucket_m3": soil.bucket_volume,
            "truck_m3": soil.truck_volume,
            "spilled_m3": soil.spilled_volume,
            "subgoal_margin_rad": -outside,
            "outcome": records[-1].outcome if records else "?",
        }
        rec["wall_per_sim_s"] = rec["wall_s"] / max(rec["cycle_sim_s"], 1e-9)
        self.per_cycle.append(rec)
        if done % 10 == 0 or done == 1:
            print(
                f"cycle {done:3d}: t {now_sim:7.1f} s, cycle {rec['cycle_sim_s']:5.1f} s sim / "
                f"{rec['wall_s']:5.2f} s wall, RSS {rec['rss_bytes'] / 2**20:7.1f} MiB, log "
                f"{rec['log_bytes'] / 2**20:6.1f} MiB, volume error {rec['volume_error']:.1e}, "
                f"truck {rec['truck_m3'] * 1e3:.2f} L, subgoal margin {-outside:+.3f} rad, "
                f"{rec['outcome']}",
                flush=True,
            )
        if self.args.clear_log:
            self.sink.FindMutableLog(run.context).Clear()
            self.checked = 0
        self.wall_mark, self.cpu_mark, self.sim_mark = now_wall, now_cpu, now_sim


def run(args: argparse.Namespace) -> dict:
    from sc_drake.operators.params import SKILLED, novice
    from sc_drake.sim.runs import TrialRun, TrialSpec, run_trial
    from sc_drake.sim.scenario import Scenario
    from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial

    t0 = time.perf_counter()
    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, args.demo_seed, 3))
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    del demo
    print(
        f"demonstration: 3 skilled cycles, {model.n_subgoals} subgoals identified "
        f"({time.perf_counter() - t0:.1f} s)",
        flush=True,
    )
    scenario = Scenario(mode="bsc_sa")
    trial = TrialRun(scenario, TrialSpec(novice(args.novice), args.seed, args.cycles), model, None)
    checks = SoakChecks(args)
    wall_start = time.perf_counter()
    trial.run([checks])
    return {
        "args": vars(args),
        "n_subgoals": int(model.n_subgoals),
        "initial_volume_m3": checks.initial_volume,
        "max_volume_error": checks.max_volume_error,
        "nan_found": checks.nan_found,
        "nan_sentinels": checks.sentinels,
        "log_rows": checks.rows,
        "log_samples_checked": checks.samples_total,
        "log_period_s": float(scenario.control_period),
        "wall_total_s": time.perf_counter() - wall_start,
        "cycles": checks.per_cycle,
    }


def assess(result: dict, n_cycles: int) -> tuple[dict, bool]:
    cyc = result["cycles"]
    ok_all = True
    figures: dict = {"cycles_run": len(cyc)}
    lines = []

    def verdict(name: str, ok: bool, text: str) -> None:
        nonlocal ok_all
        ok_all &= ok
        lines.append(f"{'PASS' if ok else 'FAIL'}  {name}: {text}")

    verdict(
        "cycles",
        len(cyc) == n_cycles,
        f"{len(cyc)} of {n_cycles} cycles ended "
        f"({sum(c['outcome'] == 'timeout' for c in cyc)} by timeout)",
    )
    nan = result["nan_found"]
    sent = result["nan_sentinels"]
    verdict(
        "no NaN",
        not nan,
        f"{result['log_samples_checked']} log samples x {result['log_rows']} rows"
        + (f"; unexpected NaN: {nan[:3]}" if nan else ": no unexpected non-finite value")
        + "; documented no-value NaN samples: "
        + (", ".join(f"{k} {v}" for k, v in sent.items()) or "none"),
    )
    vol = result["max_volume_error"]
    figures["max_volume_error"] = vol
    verdict("soil volume", vol <= VOLUME_TOL, f"max relative error {vol:.2e} (<= {VOLUME_TOL:g})")
    margin = min(c["subgoal_margin_rad"] for c in cyc) if cyc else float("nan")
    figures["min_subgoal_margin_rad"] = margin
    verdict(
        "subgoals in joint limits",
        margin >= 0,
        f"smallest margin to a limit {margin:+.4f} rad over all cycle ends",
    )
    if len(cyc) >= 10:
        first = cyc[9]
        last = cyc[-1]
        growth = (last["rss_bytes"] - first["rss_bytes"]) / first["rss_bytes"]
        dlog = last["log_bytes"] - first["log_bytes"]
        drss = last["rss_bytes"] - first["rss_bytes"]
        figures.update(
            rss_cycle10_mib=first["rss_bytes"] / 2**20,
            rss_last_mib=last["rss_bytes"] / 2**20,
            rss_growth=growth,
            log_growth_mib=dlog / 2**20,
            rss_growth_mib=drss / 2**20,
        )
        verdict(
            "RSS growth",
            growth < RSS_TOL,
            f"{first['rss_bytes'] / 2**20:.1f} MiB at cycle 10 -> {last['rss_bytes'] / 2**20:.1f}"
            f" MiB at cycle {last['cycle']}: {100 * growth:+.1f} % (< {100 * RSS_TOL:g} %); the "
            f"log's data grew {dlog / 2**20:.1f} MiB of the {drss / 2**20:.1f} MiB",
        )
        n = len(cyc)
        lo_a, lo_b = 10, min(20, n)
        hi_a, hi_b = max(n - 10, lo_b + 1), n
        walls = [c["wall_s"] for c in cyc]
        cpus = [c["cpu_s"] for c in cyc]
        per_sim = [c["wall_per_sim_s"] for c in cyc]
        sims = [c["cycle_sim_s"] for c in cyc]

        def ratio(values):
            a = statistics.median(_window(values, lo_a, lo_b))
            b = statistics.median(_window(values, hi_a, hi_b))
            return a, b, b / a - 1.0

        wa, wb, wr = ratio(walls)
        ca, cb, cr = ratio(cpus)
        share = [c / w for c, w in zip(cpus, walls, strict=True)]
        ha, hb, _ = ratio(share)
        pa, pb, pr = ratio(per_sim)
        sa, sb, sr = ratio(sims)
        figures.update(
            wall_median_early_s=wa,
            wall_median_late_s=wb,
            wall_change=wr,
            cpu_median_early_s=ca,
            cpu_median_late_s=cb,
            cpu_change=cr,
            cpu_share_early=ha,
            cpu_share_late=hb,
            wall_per_sim_early=pa,
            wall_per_sim_late=pb,
            wall_per_sim_change=pr,
            cycle_sim_early_s=sa,
            cycle_sim_late_s=sb,
            windows=[[lo_a, lo_b], [hi_a, hi_b]],
        )
        verdict(
            "per-cycle wall time",
            abs(wr) <= WALL_TOL,
            f"median {wa:.2f} s (cycles {lo_a}-{lo_b}) -> {wb:.2f} s (cycles {hi_a}-{hi_b}): "
            f"{100 * wr:+.1f} % (within {100 * WALL_TOL:g} %); CPU {ca:.2f} -> {cb:.2f} s "
            f"({100 * cr:+.1f} %), CPU / wall {ha:.2f} -> {hb:.2f} (below 1: the process waited "
            f"for the CPU, other processes ran); wall per "
            f"simulated s {pa:.3f} -> {pb:.3f} ({100 * pr:+.1f} %); simulated cycle length "
            f"{sa:.1f} -> {sb:.1f} s ({100 * sr:+.1f} %)",
        )
    figures["verdicts"] = lines
    return figures, ok_all


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cycles", type=int, default=100)
    parser.add_argument("--novice", type=int, default=3, help="novice:SEED of the population")
    parser.add_argument("--seed", type=int, default=0, help="the novice's behaviour seed")
    parser.add_argument("--demo-seed", type=int, default=11, help="skilled demonstrator's seed")
    parser.add_argument(
        "--clear-log", action="store_true", help="empty the log sink after each cycle"
    )
    parser.add_argument("--json", default=None, help="write the per-cycle figures here")
    parser.add_argument(
        "--from-json", default=None, help="assess the figures of an earlier --json (no run)"
    )
    args = parser.parse_args(argv)
    if args.cycles < 1:
        parser.error(f"--cycles: expected an integer >= 1, got {args.cycles}")
    if args.from_json:
        result = json.loads(Path(args.from_json).read_text())
        args.cycles = result["args"]["cycles"]
        args.json = None
    else:
        result = run(args)
    figures, ok = assess(result, args.cycles)
    print()
    for line in figures["verdicts"]:
        print(line)
    print(
        f"{len(result['cycles'])} cycles, {result['cycles'][-1]['sim_time_s']:.0f} s simulated "
        f"in {result['wall_total_s']:.0f} s wall"
        if result["cycles"]
        else "no cycle ended"
    )
    if args.json:
        Path(args.json).write_text(json.dumps({**result, "figures": figures}, indent=1))
        print(f"wrote {args.json}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
