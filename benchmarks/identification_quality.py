"""Identification quality per demonstration style: MCV (each alignment, each subgoal rule)
against the threshold and change-point baselines, for 3, 8 and 12 cycles.

    python benchmarks/identification_quality.py [--seeds 3] [--tune-seeds 3]
        [--cycles 3,8,12] [--long-cycles 20] [--styles clean,noise,...] [--workers 2]
        [--only tune,table]
        [--out benchmarks_out/identification_quality.jsonl]

Prints measured figures; asserts nothing. Two sections, on disjoint seeds:

1. **tune** (seeds 100..100+T-1): the settings of the recurrent rule that are chosen here, the
   MCV window alignment, ``RecurrenceParams.event_level``, ``min_recurrence``,
   ``min_dwell`` and ``rest_recurrence`` (the grid: ``--tune-levels``, ``--tune-recurrences``,
   ``--tune-dwells``, ``--tune-rests``), by a rule fixed before the run: the most subgoals
   found within 0.10 rad (Euclidean) minus redundant ones, summed over every tuning style and
   cycle count; ties go to the smaller sum of |K - 7|, then to the code's default.
2. **table** (seeds 0..S-1, never used to choose anything): one table per style, a row per
   method (MCV under the recurrent rule with each alignment, and under the paper's rule with
   its default alignment and with ``start``, as Algorithm 1 is written; threshold and PELT under
   each rule) and cycle count, mean per demonstration:
   found within 0.10 / 0.15 rad (Euclidean over the joints, then the largest joint error),
   redundant (recovered subgoals not found within
   0.15 rad, Euclidean), K, and K with the truncation bound fixed at b = 12 and at 2b = 24
   (``--no-bounds`` skips those). ``--recurrence 'field=value,...'`` adds a twin of each
   recurrent-rule row with those ``RecurrenceParams`` fields (a setting compared with the
   defaults on the same demonstrations).

Styles (7 true subgoals, the excavator cycle of :mod:`sc_drake.identification.synthetic`):
``clean`` (no command noise, no taps, joints together), ``noise`` (white command noise 0.12
throughout, holding included), ``staggered`` (joints start one after another), ``taps``
(joints stop short or beyond and corrective taps bring them on), ``hesitant`` (40 % of the
moves stop mid-way at rest for 0.3-1.0 s), ``deepening`` (the dig waypoints move 0.015 rad
down and 0.01 rad in per cycle; truth: their mean), ``rc`` (an RC-logger CSV: PWM duty,
cylinder lengths in cm, about 19 Hz with +-30 % jitter, of the staggered style with taps,
read back through ``read_log``), ``omitting`` (the project's moves with each inner step left
out of a cycle with probability 0.2, never two in a row; a tuning style added after the
held-out ``skipping`` result had been seen, as no other tuning style leaves a step out),
``gentle`` (the project's moves with each inner step approached and left at 0.3 of the lever
deflection in half of the cycles, so that its switches fall under eq. 8's level there; a
tuning style added with the recovered visits, before any comparison on it).
Held-out styles, written before any setting was compared on
them and left out of the tuning section (:mod:`sc_drake.identification.heldout_styles`):
``mixed`` (staggered joints, misses and taps, white command noise 0.12 on every sample),
``skipping`` (the mixed style with each inner step left out of a cycle with probability 0.2),
``revisit`` (the mixed style with the truck pose visited twice a cycle) and ``slow_rate`` (the
mixed style at 20 Hz). A second held-out set, written after the first had been measured and
before any setting was compared on it: ``flowing`` (the mixed style with pauses of 0.1-2.5 s
and each inner step passed without a pause with probability 0.3), ``blended`` (the project's
moves with motion noise 0.08, each inner step blended into the next with probability 0.25, so
that the machine passes by it) and ``tremor`` (the staggered style with taps at 100 Hz, AR(1)
command noise 0.1 with correlation time 0.15 s, sensor noise 0.003 rad and states quantized to
0.002 rad); the second set also runs at 20 cycles (``--long-cycles``). Every demonstration
is made from its seed alone, so the figures do not depend on ``--workers``. Results are
appended to ``--out`` as each demonstration finishes, and a rerun with the same ``--out``
skips those already there.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import os
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from sc_drake.identification import (
    ClusteringParams,
    IdentificationParams,
    SubgoalIdentifier,
    generate_demo,
    read_log,
)
from sc_drake.identification.demo_styles import (
    RC_COMMANDS,
    RC_STATES,
    RC_TIME,
    DeepeningDemoParams,
    GentleDemoParams,
    HesitantDemoParams,
    NoisyDemoParams,
    OmittingDemoParams,
    RcLogParams,
    StaggeredDemoParams,
    generate_deepening_demo,
    generate_gentle_demo,
    generate_hesitant_demo,
    generate_noisy_demo,
    generate_omitting_demo,
    generate_staggered_demo,
    rc_states_to_joints,
    write_rc_csv,
)
from sc_drake.identification.heldout_styles import (
    BlendedDemoParams,
    FlowingDemoParams,
    MixedDemoParams,
    TremorDemoParams,
    generate_blended_demo,
    generate_flowing_demo,
    generate_mixed_demo,
    generate_revisit_demo,
    generate_skipping_demo,
    generate_tremor_demo,
)
from sc_drake.identification.logio import DemoLog
from sc_drake.identification.mcv import ALIGNMENTS
from sc_drake.identification.recurrence import RecurrenceParams
from sc_drake.identification.synthetic import SyntheticDemoParams, score_poses

TRUE_K = 7
BOUND = ClusteringParams.max_components


def _base(cycles: int, **kw: float) -> SyntheticDemoParams:
    return SyntheticDemoParams(n_cycles=cycles, **kw)


def _mixed(cycles: int, **kw: float) -> MixedDemoParams:
    return MixedDemoParams(StaggeredDemoParams(_base(cycles, **kw)))


def _synthetic(demo) -> tuple[DemoLog, np.ndarray, Callable[[np.ndarray], np.ndarray]]:
    return demo.log, demo.subgoals, lambda x: x


def _rc(cycles: int, seed: int) -> tuple[DemoLog, np.ndarray, Callable[[np.ndarray], np.ndarray]]:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rc.csv"
        rc = write_rc_csv(path, RcLogParams(n_cycles=cycles), seed=seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            log = read_log(path, RC_TIME, list(RC_COMMANDS), list(RC_STATES))
    return log, rc.subgoals_joint, rc_states_to_joints


STYLES: dict[str, Callable[[int, int], tuple]] = {
    "clean": lambda c, s: _synthetic(
        generate_demo(_base(c, command_noise_std=0.0, tap_probability=0.0, lag_s=0.0), s)
    ),
    "noise": lambda c, s: _synthetic(
        generate_noisy_demo(NoisyDemoParams(_base(c, command_noise_std=0.12), 0.12), s)
    ),
    "staggered": lambda c, s: _synthetic(
        generate_staggered_demo(StaggeredDemoParams(_base(c), missing_joints=(0, 0)), s)
    ),
    "taps": lambda c, s: _synthetic(
        generate_staggered_demo(StaggeredDemoParams(_base(c), stagger_s=(0.0, 0.0)), s)
    ),
    "hesitant": lambda c, s: _synthetic(generate_hesitant_demo(HesitantDemoParams(_base(c)), s)),
    "deepening": lambda c, s: _synthetic(generate_deepening_demo(DeepeningDemoParams(_base(c)), s)),
    "rc": _rc,
    # a tuning style added after the held-out skipping result was seen
    "omitting": lambda c, s: _synthetic(generate_omitting_demo(OmittingDemoParams(_base(c)), s)),
    # a tuning style added with the recovered visits, before any comparison on it: a step
    # approached and left gently in half the cycles makes no event there
    "gentle": lambda c, s: _synthetic(generate_gentle_demo(GentleDemoParams(_base(c)), s)),
    # held-out styles (sc_drake.identification.heldout_styles): reported, never tuned on
    "mixed": lambda c, s: _synthetic(generate_mixed_demo(_mixed(c), s)),
    "skipping": lambda c, s: _synthetic(generate_skipping_demo(_mixed(c), s)),
    "revisit": lambda c, s: _synthetic(generate_revisit_demo(_mixed(c), s)),
    "slow_rate": lambda c, s: _synthetic(generate_mixed_demo(_mixed(c, rate_hz=20.0), s)),
    # the second held-out set, written before any setting was compared on it
    "flowing": lambda c, s: _synthetic(generate_flowing_demo(FlowingDemoParams(_mixed(c)), s)),
    "blended": lambda c, s: _synthetic(
        generate_blended_demo(BlendedDemoParams(_base(c, command_noise_std=0.03)), s)
    ),
    "tremor": lambda c, s: _synthetic(
        generate_tremor_demo(TremorDemoParams(StaggeredDemoParams(_base(c, rate_hz=100.0))), s)
    ),
}
#: The second held-out set: also run at ``--long-cycles``.
HELD_OUT_LATER = ("flowing", "blended", "tremor")
#: Styles that no setting is chosen on: the tuning section leaves them out.
HELD_OUT = ("mixed", "skipping", "revisit", "slow_rate", *HELD_OUT_LATER)


def methods() -> dict[str, IdentificationParams]:
    """The rows of the table: MCV per alignment under the recurrent rule and, as the paper's
    plain method, under the paper's rule with that rule's default alignment (``cover``; the
    other alignments under the paper's rule are in ``benchmarks/window_alignment.py``); both
    baselines under each rule."""
    out: dict[str, IdentificationParams] = {}
    for a in ALIGNMENTS:
        out[f"mcv {a}, recurrent"] = IdentificationParams(window_align=a)
    for m in ("threshold", "changepoint"):
        out[f"{m}, recurrent"] = IdentificationParams(method=m)
    out["mcv cover, paper"] = IdentificationParams(subgoal_rule="paper")
    # the paper's rule as Algorithm 1 is written: each window's value to its first sample
    out["mcv start, paper"] = IdentificationParams(subgoal_rule="paper", window_align="start")
    for m in ("threshold", "changepoint"):
        out[f"{m}, paper"] = IdentificationParams(method=m, subgoal_rule="paper")
    return out


#: ``min_recurrence`` values of the tuning section; 0.65 lies just under 2/3, the share of a
#: step shown in 2 of 3 cycles.
RECURRENCES = (0.5, 0.6, 0.65, 0.7, 0.8, 0.9)
#: ``min_dwell`` values of the tuning section, windows (0: no rest test).
DWELLS = (0.0, 0.5, 0.75, 1.0)
#: MCV event levels of the tuning section (fractions of the eq. 8 level).
LEVELS = (1.0, 0.75, 0.5, 0.35)
#: ``rest_recurrence`` values of the tuning section (None: one tier). A lower tier is only
#: compared below its ``min_recurrence`` and with a rest test (``min_dwell`` > 0).
RESTS = (None, 0.5, 0.6, 0.65)
#: ``speed_estimate`` values of the tuning section (default: the code's only).
SPEEDS = ("steps",)
#: ``location`` values of the tuning section.
LOCATIONS = ("median",)
#: ``recover_radius`` values of the tuning section (None: no recovered visits).
RECOVERS = (None,)
#: ``recover_stay`` values of the tuning section, windows.
STAYS = (1.0,)


def candidates(
    aligns=ALIGNMENTS,
    levels=LEVELS,
    recurrences=RECURRENCES,
    dwells=DWELLS,
    rests=RESTS,
    extra: tuple = (SPEEDS, LOCATIONS, RECOVERS, STAYS),
) -> dict[str, IdentificationParams]:
    """The settings of the recurrent rule compared in the tuning section: each window
    alignment of ``aligns`` with each MCV event level, ``min_recurrence`` (of the median
    reference), ``min_dwell`` and ``rest_recurrence`` (the lower tier, where it is below
    ``min_recurrence`` and the rest test is on), and ``extra``: the speed estimates,
    locations, recovery radii and recovered stays (a stay only with a radius)."""
    out = {}
    grid = itertools.product(aligns, levels, recurrences, dwells, rests, *extra)
    for a, level, f, dwell, rest, speed, where, recover, stay in grid:
        if rest is not None and (rest >= f or dwell == 0):
            continue
        if recover is None and stay != extra[3][0]:
            continue
        rec = RecurrenceParams(
            min_recurrence=f,
            event_level=level,
            min_dwell=dwell,
            rest_recurrence=rest,
            speed_estimate=speed,
            location=where,
            recover_radius=recover,
            recover_stay=stay,
        )
        name = f"mcv {a}, level {level}, recurrence {f}, dwell {dwell}"
        if rest is not None:
            name += f", rest tier {rest}"
        name += f", speed {speed}, location {where}, recover {recover}"
        if recover is not None:
            name += f", stay {stay}"
        out[name] = IdentificationParams(window_align=a, recurrence=rec)
    return out


def parse_recurrence(spec: str) -> dict[str, float | str | None]:
    """``"rest_recurrence=0.65,min_dwell=0.5,location=mode"`` as ``RecurrenceParams`` fields
    (``None`` allowed; a value that is not a number is kept as text)."""
    out: dict[str, float | str | None] = {}
    for item in filter(None, (x.strip() for x in spec.split(","))):
        key, value = (v.strip() for v in item.split("="))
        out[key] = _value(value)
    return out


def _value(text: str) -> float | str | None:
    """``None``, a number, or the text itself."""
    if text == "None":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def with_recurrence(rows: dict[str, IdentificationParams], spec: str) -> dict:
    """``rows`` and, for each row of the recurrent rule, a twin whose ``RecurrenceParams``
    take the fields of ``spec`` (named ``row [spec]``)."""
    fields = parse_recurrence(spec)
    out = dict(rows)
    for name, p in rows.items():
        if p.subgoal_rule == "recurrent":
            rec = dataclasses.replace(p.recurrence, **fields)
            out[f"{name} [{spec}]"] = dataclasses.replace(p, recurrence=rec)
    return out


def _fixed_bound(params: IdentificationParams, bound: int) -> IdentificationParams:
    """The same identification with the truncation bound fixed at ``bound`` (no search)."""
    fix = {"max_components": bound, "bound_ceiling": bound}
    if params.subgoal_rule == "paper":
        return dataclasses.replace(params, clustering=dataclasses.replace(params.clustering, **fix))
    rec = params.recurrence
    return dataclasses.replace(
        params,
        recurrence=dataclasses.replace(rec, clustering=dataclasses.replace(rec.clustering, **fix)),
    )


def _scores(subgoals: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    eu = score_poses(subgoals, truth, norm="euclidean")
    inf = score_poses(subgoals, truth, norm="inf")
    return {
        "found_010": eu.found[0],
        "found_015": eu.found[1],
        "found_010_inf": inf.found[0],
        "found_015_inf": inf.found[1],
        "redundant": eu.redundant,
        "k": int(subgoals.shape[0]),
    }


def _share_change_points() -> None:
    """Compute the PELT change points of a log once per process: every change-point row and
    its fixed-bound fits segment the same commands with the same penalty (a pure function of
    them), and PELT is most of their cost."""
    from sc_drake.identification import changepoint

    if getattr(changepoint, "_shared", False):
        return
    plain = changepoint.changepoint_distribution
    cache: dict = {}

    def shared(z, params):
        key = (hash(np.asarray(z).tobytes()), params)
        if key not in cache:
            cache.clear()  # one log at a time
            cache[key] = plain(z, params)
        mask, penalty = cache[key]
        return mask.copy(), penalty

    changepoint.changepoint_distribution = shared
    changepoint._shared = True


def _k_at_bounds(model, params: IdentificationParams, log: DemoLog) -> dict[str, int]:
    """K with the truncation bound fixed at b and 2b. Under the paper's rule K is the
    mixture's, and the bound search has already fitted both bounds (the same fits as fixed
    ones); under the recurrent rule K comes after the recurrence, so both are fitted again."""
    out = {}
    report = model.params["clustering_result"]
    fitted = dict(zip(report["bounds"], report["k_by_bound"], strict=True))
    for b in (BOUND, 2 * BOUND):
        if params.subgoal_rule == "paper" and b in fitted:
            out[f"k_at_{b}"] = int(fitted[b])
        else:
            out[f"k_at_{b}"] = SubgoalIdentifier(_fixed_bound(params, b)).fit(log).n_subgoals
    return out


def run_case(
    style: str, cycles: int, seed: int, rows: dict[str, IdentificationParams], bounds: bool
) -> dict:
    """Every row on one demonstration; the K at b and 2b fits when ``bounds``."""
    _share_change_points()
    log, truth, to_joints = STYLES[style](cycles, seed)
    out: dict = {"style": style, "cycles": cycles, "seed": seed, "rows": {}}
    for name, params in rows.items():
        t0 = time.perf_counter()
        try:
            model = SubgoalIdentifier(params).fit(log)
        except ValueError as err:  # reported, not hidden: a method that cannot fit this log
            out["rows"][name] = {"error": str(err)}
            continue
        rec = _scores(to_joints(model.subgoals), truth)
        rec["seconds"] = time.perf_counter() - t0
        if bounds:
            rec.update(_k_at_bounds(model, params, log))
        out["rows"][name] = rec
    return out


def _gather(tasks: list[tuple], rows, bounds: bool, out: Path | None, workers: int) -> list[dict]:
    done: list[dict] = []
    have: set[tuple] = set()
    if out is not None and out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            key = (r["style"], r["cycles"], r["seed"])
            if key in tasks and set(r["rows"]) >= set(rows):
                done.append(r)
                have.add(key)
    todo = [t for t in tasks if t not in have]
    if not todo:
        return done
    from dask.distributed import Client, LocalCluster, as_completed

    with (
        LocalCluster(n_workers=workers, threads_per_worker=1, processes=True) as cluster,
        Client(cluster) as client,
    ):
        futures = [client.submit(run_case, *t, rows, bounds, pure=False) for t in todo]
        for fut in as_completed(futures):
            r = fut.result()
            done.append(r)
            if out is not None:
                out.parent.mkdir(parents=True, exist_ok=True)
                with out.open("a") as fh:
                    fh.write(json.dumps(r) + "\n")
    return done


def _mean(results: list[dict], style: str, cycles: int, row: str, key: str) -> float:
    vals = [
        r["rows"][row][key]
        for r in results
        if r["style"] == style and r["cycles"] == cycles and key in r["rows"].get(row, {})
    ]
    return float(np.mean(vals)) if vals else float("nan")


def _section(
    args, seeds: range, rows, bounds: bool, out: Path | None, tuning: bool = False
) -> tuple[list, str]:
    """Every style x cycle count x seed through ``rows`` (when ``tuning``, the held-out styles
    left out); the results and a summary phrase."""
    styles = [s for s in args.styles if not (tuning and s in HELD_OUT)]
    tasks = [(s, c, seed) for s in styles for c in _cycles(args, s) for seed in seeds]
    t0 = time.perf_counter()
    res = _gather(tasks, rows, bounds, out, args.workers)
    return res, f"{len(tasks)} demonstrations, {time.perf_counter() - t0:.0f} s"


def _cycles(args: argparse.Namespace, style: str) -> list[int]:
    """The cycle counts a style runs at: ``--cycles``, and ``--long-cycles`` for the second
    held-out set."""
    extra = [c for c in args.long_cycles if style in HELD_OUT_LATER and c not in args.cycles]
    return list(args.cycles) + extra


def _same_rule(a: RecurrenceParams, b: RecurrenceParams) -> bool:
    """True if ``a`` and ``b`` give the same rule (a lower tier at or above
    ``min_recurrence`` is no tier, whatever its value)."""
    fields = {"rest_recurrence": None}
    return dataclasses.replace(a, **(fields if not a.two_tier else {})) == dataclasses.replace(
        b, **(fields if not b.two_tier else {})
    )


def tune(args: argparse.Namespace, out: Path | None) -> None:
    seeds = range(100, 100 + args.tune_seeds)
    rows = candidates(
        args.tune_aligns,
        args.tune_levels,
        args.tune_recurrences,
        args.tune_dwells,
        args.tune_rests,
        (args.tune_speeds, args.tune_locations, args.tune_recovers, args.tune_stays),
    )
    res, done = _section(args, seeds, rows, False, out, tuning=True)
    print(f"\n1. Tuning seeds {seeds.start}..{seeds.stop - 1}: recurrent-rule settings ({done})")
    print(f"   {'setting':64s} | found<=0.10 | redundant | found-redundant | sum|K-7|")
    best = None
    default = IdentificationParams()
    for name in rows:
        f = sum(r["rows"][name]["found_010"] for r in res if "found_010" in r["rows"][name])
        red = sum(r["rows"][name]["redundant"] for r in res if "redundant" in r["rows"][name])
        kerr = sum(abs(r["rows"][name]["k"] - TRUE_K) for r in res if "k" in r["rows"][name])
        p = rows[name]
        is_default = p.window_align == default.window_align and _same_rule(
            p.recurrence, default.recurrence
        )
        key = (f - red, -kerr, is_default)
        if best is None or key > best[0]:
            best = (key, name)
        print(f"   {name:64s} | {f:11d} | {red:9d} | {f - red:15d} | {kerr:8d}")
    r = default.recurrence
    print(
        f"   best by the rule: {best[1]} (code default: mcv {default.window_align}, "
        f"level {r.event_level}, recurrence {r.min_recurrence}, dwell {r.min_dwell}, "
        f"rest tier {r.rest_recurrence if r.two_tier else 'off'}, speed {r.speed_estimate}, "
        f"location {r.location}, recover {r.recover_radius}, stay {r.recover_stay})"
    )


def table(args: argparse.Namespace, out: Path | None) -> None:
    rows = methods()
    if args.rows:
        rows = {k: v for k, v in rows.items() if k in args.rows}
    for spec in args.recurrence:
        rows = with_recurrence(rows, spec)
    res, done = _section(args, range(args.seeds), rows, not args.no_bounds, out)
    print(
        f"\n2. Reported seeds 0..{args.seeds - 1}, mean per demonstration ({done}); "
        f"true K = {TRUE_K}"
    )
    cols = [
        ("found_010", "<=0.10"),
        ("found_015", "<=0.15"),
        ("found_010_inf", "inf<=0.10"),
        ("found_015_inf", "inf<=0.15"),
        ("redundant", "redundant"),
        ("k", "K"),
        (f"k_at_{BOUND}", f"K@{BOUND}"),
        (f"k_at_{2 * BOUND}", f"K@{2 * BOUND}"),
        ("seconds", "s/fit"),
    ]
    for style in args.styles:
        mark = " (held-out: never tuned on)" if style in HELD_OUT else ""
        print(f"\n   style {style}{mark}")
        print("   | method | cycles | " + " | ".join(h for _, h in cols) + " |")
        print("   |---|---|" + "---|" * len(cols))
        for name in rows:
            for c in _cycles(args, style):
                vals = [_mean(res, style, c, name, k) for k, _ in cols]
                cells = [
                    f"{v:.2f}" if k == "seconds" else f"{v:.1f}"
                    for (k, _), v in zip(cols, vals, strict=True)
                ]
                print(f"   | {name} | {c} | " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="reported seeds 0..S-1")
    parser.add_argument("--tune-seeds", type=int, default=3, help="tuning seeds 100..")
    parser.add_argument("--cycles", default="3,8,12")
    parser.add_argument(
        "--long-cycles", default="20", help="further cycle counts of the second held-out set"
    )
    parser.add_argument("--styles", default=",".join(STYLES))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--rows",
        default="",
        help="rows of the table to run, separated by ';' (default: every row), e.g. "
        "'mcv start, recurrent;threshold, recurrent'",
    )
    parser.add_argument(
        "--tune-aligns",
        default=",".join(ALIGNMENTS),
        help="window alignments compared in the tuning section",
    )
    parser.add_argument(
        "--recurrence",
        action="append",
        default=[],
        help="table: also run each recurrent row with these RecurrenceParams fields, e.g. "
        "'rest_recurrence=0.65,min_dwell=0.5' (repeatable)",
    )
    parser.add_argument(
        "--no-bounds", action="store_true", help="table: skip the K at fixed bounds b and 2b"
    )
    for flag, values in (
        ("levels", LEVELS),
        ("recurrences", RECURRENCES),
        ("dwells", DWELLS),
        ("rests", RESTS),
        ("recovers", RECOVERS),
        ("stays", STAYS),
    ):
        parser.add_argument(
            f"--tune-{flag}",
            default=",".join("off" if v is None else str(v) for v in values),
            help=f"tuning grid values ('off': no lower tier), default {values}",
        )
    parser.add_argument("--tune-speeds", default=",".join(SPEEDS), help="speed estimates")
    parser.add_argument("--tune-locations", default=",".join(LOCATIONS), help="locations")
    parser.add_argument("--only", default="tune,table")
    parser.add_argument("--out", default="benchmarks_out/identification_quality")
    args = parser.parse_args()
    try:
        args.cycles = [int(c) for c in args.cycles.split(",")]
        args.long_cycles = [int(c) for c in args.long_cycles.split(",") if c.strip()]
        if any(c < 2 for c in args.cycles + args.long_cycles):
            raise ValueError
    except ValueError:
        parser.exit(
            2, f"{parser.prog}: error: --cycles: expected integers >= 2, got {args.cycles}\n"
        )
    args.styles = args.styles.split(",")
    args.tune_aligns = args.tune_aligns.split(",")
    for flag in ("levels", "recurrences", "dwells", "rests", "recovers", "stays"):
        text = getattr(args, f"tune_{flag}").split(",")
        setattr(args, f"tune_{flag}", [None if v == "off" else float(v) for v in text])
    args.tune_speeds = args.tune_speeds.split(",")
    args.tune_locations = args.tune_locations.split(",")
    args.rows = [r.strip() for r in args.rows.split(";") if r.strip()]
    if any(r not in methods() for r in args.rows):
        parser.exit(2, f"{parser.prog}: error: --rows: expected some of {list(methods())}\n")
    if any(a not in ALIGNMENTS for a in args.tune_aligns):
        parser.exit(
            2, f"{parser.prog}: error: --tune-aligns: expected some of {list(ALIGNMENTS)}\n"
        )
    unknown = [s for s in args.styles if s not in STYLES]
    if unknown:
        parser.exit(
            2, f"{parser.prog}: error: --styles: unknown {unknown}, expected {list(STYLES)}\n"
        )
    load = os.getloadavg()
    print(
        f"machine: {os.cpu_count()} CPUs, load average {load[0]:.1f} (1 min); "
        f"{args.workers} workers"
    )
    sections = set(args.only.split(","))
    base = Path(args.out) if args.out else None
    if "tune" in sections:
        tune(args, None if base is None else base.with_name(base.name + "_tune.jsonl"))
    if "table" in sections:
        table(args, None if base is None else base.with_name(base.name + "_table.jsonl"))


if __name__ == "__main__":
    main()
