"""``sc-drake identify``: subgoals from a demonstration log (CSV or NPZ).

Usage (``argv`` excludes the word ``identify``)::

    sc-drake identify LOG --time-col T --command-cols c1,.. --state-cols s1,..
        [--window N | --window-s S] [--window-align start|center|cover] [--gamma G]
        [--weights w1,..] [--method mcv|threshold|changepoint]
        [--subgoal-rule recurrent|paper] [--bound-ceiling K] [--out subgoals.json]
        [--plot PREFIX]

Writes the :class:`~sc_drake.identification.SubgoalModel` as JSON (default ``subgoals.json``),
prints a table of the subgoals with their support and a line on the clustering (K before and
after the pruning, the truncation bounds tried) and, under the recurrent rule, one on the
switching events and the visits a subgoal needed; with ``--plot`` it writes ``PREFIX_mcv.png``
(MCV method), ``PREFIX_scatter.png`` (with the pruned components and the events that did not
recur), ``PREFIX_visits.png`` (the visit sequence per cycle and the visits of every cluster)
and, when the states are the excavator's four joints (names containing swing, boom, stick,
bucket in that order), ``PREFIX_wireframes.png``. Bad input prints one line to stderr and
returns 2 (no traceback). A truncated final CSV row (an interrupted logger) is dropped with one
warning line on stderr. Commands may be in raw device units (eq. 9 normalizes them with the
demonstration's min/max). The threshold baseline estimates the commands' neutral (see
:mod:`sc_drake.identification.threshold`); give it explicitly through the Python API.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import replace

from sc_drake.identification.bnpc import ClusteringParams
from sc_drake.identification.identify import (
    DEFAULT_GAMMA,
    DEFAULT_SUBGOAL_RULE,
    DEFAULT_WINDOW_ALIGNS,
    DEFAULT_WINDOW_S,
    METHODS,
    SUBGOAL_RULES,
    IdentificationParams,
    SubgoalIdentifier,
)
from sc_drake.identification.logio import read_log
from sc_drake.identification.mcv import ALIGNMENTS
from sc_drake.identification.recurrence import RecurrenceParams

PROG = "sc-drake identify"


class _UsageError(Exception):
    """Raised instead of argparse's exit so that the message stays on one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(message)


def _names(text: str) -> list[str]:
    names = [s.strip() for s in text.split(",")]
    if not all(names):
        raise argparse.ArgumentTypeError(f"empty name in column list {text!r}")
    return names


def _floats(text: str) -> list[float]:
    try:
        return [float(s) for s in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not a comma-separated list of numbers: {text!r}"
        ) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``identify`` arguments to ``parser``."""
    parser.add_argument("log", metavar="LOG", help="demonstration log, .csv or .npz")
    parser.add_argument("--time-col", required=True, metavar="T", help="time column (s)")
    parser.add_argument(
        "--command-cols", required=True, type=_names, metavar="c1,..", help="m command columns"
    )
    parser.add_argument(
        "--state-cols", required=True, type=_names, metavar="s1,..", help="m state columns"
    )
    win = parser.add_mutually_exclusive_group()
    win.add_argument("--window", type=int, metavar="N", help="MCV window, samples")
    win.add_argument(
        "--window-s",
        type=float,
        metavar="S",
        help=f"MCV window, seconds (default {DEFAULT_WINDOW_S}); converted to samples with the "
        "median time step, n = max(2, round(S / median(diff(t)))), so irregular sampling works",
    )
    parser.add_argument(
        "--window-align",
        choices=ALIGNMENTS,
        default=None,
        help="sample that receives each window's MCV: start (eq. 2, the window starts at it), "
        "center (the window's middle sample) or cover (every sample of the window, keeping the "
        "largest value); default "
        + ", ".join(f"{a} under the {r} rule" for r, a in DEFAULT_WINDOW_ALIGNS.items()),
    )
    parser.add_argument(
        "--gamma",
        type=float,
        default=DEFAULT_GAMMA,
        metavar="G",
        help=f"MCV ratio of eq. 8 (default {DEFAULT_GAMMA})",
    )
    parser.add_argument(
        "--weights", type=_floats, metavar="w1,..", help="MCV weights, m values > 0 (eq. 7)"
    )
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="mcv",
        help="mcv (the paper's), threshold (primitive baseline) or changepoint (PELT "
        "baseline); default mcv",
    )
    parser.add_argument(
        "--subgoal-rule",
        choices=SUBGOAL_RULES,
        default=DEFAULT_SUBGOAL_RULE,
        help="recurrent (a departure from the paper): one pose per switching event, and only "
        "the clusters of event poses that recur over the cycles are subgoals; paper: every "
        "state of the eq. 8 distribution clustered, each cluster a subgoal, as the paper does "
        "(its default window alignment is cover; Algorithm 1 as written is --window-align "
        f"start); default {DEFAULT_SUBGOAL_RULE}",
    )
    parser.add_argument(
        "--bound-ceiling",
        type=int,
        default=ClusteringParams.bound_ceiling,
        metavar="K",
        help="hard ceiling of the DP mixture's truncation bound, which is raised from "
        f"{ClusteringParams.max_components} while K comes within "
        f"{ClusteringParams.bound_margin} of it (default {ClusteringParams.bound_ceiling})",
    )
    parser.add_argument(
        "--out", default="subgoals.json", metavar="JSON", help="output (default subgoals.json)"
    )
    parser.add_argument("--plot", metavar="PREFIX", help="write figures PREFIX_*.png")
    parser.add_argument(
        "--dry-run",
        action="store_true",
        help="read the log and check the columns and options, print 'arguments OK', no fit",
    )


def build_parser() -> argparse.ArgumentParser:
    """The stand-alone parser (one-line errors)."""
    parser = _Parser(
        prog=PROG,
        description="Identify subgoals from a demonstration log (MCV + BNPC). By "
        "default a subgoal is a pose the operator switches at and returns to over the cycles "
        "(the recurrent rule, a departure from the paper; --subgoal-rule paper clusters every "
        "state of eq. 8's distribution, as the paper does).",
    )
    add_arguments(parser)
    return parser


def _warn(message: str) -> None:
    print(f"{PROG}: warning: {' '.join(message.split())}", file=sys.stderr)


def clustering_summary(report: dict, clustering: ClusteringParams) -> list[str]:
    """Lines on the pruning and on the truncation-bound search, from
    ``model.params["clustering_result"]`` (:meth:`ClusterResult.report`)."""
    by_weight, by_support = report["pruned_by_weight"], report["pruned_by_support"]
    emptied = report["pruned_emptied"]
    extra = f", {emptied} emptied" if emptied else ""
    bounds, ks, final = report["bounds"], report["k_by_bound"], report["final_bound"]
    fits = ", ".join(f"K = {k} at {b}" for b, k in zip(bounds, ks, strict=True))
    lines = [
        f"clustering: K = {report['k_after_pruning']} after pruning, "
        f"{report['k_before_pruning']} before ({by_weight} pruned by weight < "
        f"{clustering.min_weight}, {by_support} by support < {clustering.min_support}{extra}); "
        f"truncation bound {final} (fits: {fits})"
    ]
    if final != bounds[0]:
        lines.append(
            f"clustering: the initial truncation bound {bounds[0]} limited K, so it was raised "
            f"to {final}"
        )
    limit = report["bound_limit"]
    if limit == "ceiling":
        lines.append(
            f"clustering: warning: K = {report['k_after_pruning']} is within "
            f"{clustering.bound_margin} of the hard ceiling {final} of the truncation bound, "
            "which may limit K (raise --bound-ceiling)"
        )
    elif limit == "points":
        lines.append(
            f"clustering: warning: K = {report['k_after_pruning']} is within "
            f"{clustering.bound_margin} of the number of distribution points ({final}): too "
            "few points to tell the subgoals apart"
        )
    return lines


def recurrence_summary(report: dict) -> str:
    """One line on the recurrent rule, from ``model.params["recurrence_result"]``."""
    visits = sorted(report["visits_by_cluster"], reverse=True)
    kept = sum(report.get("kept_by_cluster", [v >= report["min_visits"] for v in visits]))
    resting = report.get("n_clusters_dropped_by_dwell", 0)
    rest = f", {resting} of them as the machine does not rest at them" if resting else ""
    lower = report.get("min_visits_rest")
    tier = f" ({lower} if the machine rests at it)" if lower is not None else ""
    n_recovered = sum(report.get("recovered_visits_by_cluster", []))
    found = (
        f" ({n_recovered} of these visits recovered where the machine rests with no event)"
        if n_recovered
        else ""
    )
    if not report["recurrence_applied"]:
        return (
            f"recurrence: warning: {report['n_events']} switching events in {len(visits)} "
            f"clusters, visited {', '.join(map(str, visits))} times: fewer than two clusters "
            "recur (a demonstration of one cycle?), so every cluster is a subgoal"
        )
    return (
        f"recurrence: {report['n_events']} switching events in {len(visits)} clusters, "
        f"visited {', '.join(map(str, visits))} times{found}; a subgoal needs "
        f"{report['min_visits']} "
        f"visits{tier}, so {kept} recur and {report['n_clusters_dropped']} were dropped "
        f"({report['n_events_dropped']} events{rest})"
    )


def run(args: argparse.Namespace) -> int:
    """Run an identification from parsed arguments; raises ValueError/OSError on bad input."""
    if args.bound_ceiling < ClusteringParams.max_components:
        raise ValueError(
            f"--bound-ceiling must be an integer >= {ClusteringParams.max_components} (the "
            f"initial truncation bound), got {args.bound_ceiling}"
        )
    clustering = ClusteringParams(bound_ceiling=args.bound_ceiling)
    base = RecurrenceParams()
    recurrence = replace(
        base, clustering=replace(base.clustering, bound_ceiling=args.bound_ceiling)
    )
    params = IdentificationParams(
        method=args.method,
        window=args.window,
        window_s=args.window_s if args.window_s is not None else DEFAULT_WINDOW_S,
        window_align=args.window_align,
        gamma=args.gamma,
        weights=tuple(args.weights) if args.weights is not None else None,
        clustering=clustering,
        subgoal_rule=args.subgoal_rule,
        recurrence=recurrence,
    )
    from sc_drake.cli.checks import CheckError, check, parse_output_file

    try:
        check(parse_output_file, args.out, "--out")
        if args.plot:
            check(parse_output_file, args.plot + "_scatter.png", "--plot")
    except CheckError as err:
        raise ValueError(str(err)) from None
    log = read_log(args.log, args.time_col, args.command_cols, args.state_cols, warn=_warn)
    if args.weights is not None and len(args.weights) != log.m:
        raise ValueError(f"--weights: expected {log.m} values (one per column), got {args.weights}")
    if getattr(args, "dry_run", False):
        print("arguments OK")
        return 0
    ident = SubgoalIdentifier(params)
    model = ident.fit(log)
    path = model.save(args.out)
    print(
        f"{model.n_subgoals} subgoals ({args.method}, {args.subgoal_rule} rule) from "
        f"{log.n_samples} samples of {args.log}"
    )
    print(model.table())
    used = clustering if args.subgoal_rule == "paper" else recurrence.clustering
    for line in clustering_summary(model.params["clustering_result"], used):
        print(line)
    if "recurrence_result" in model.params:
        print(recurrence_summary(model.params["recurrence_result"]))
    print(f"wrote {path}")
    if args.plot:
        from sc_drake.identification.figures import write_fit_figures

        for fig in write_fit_figures(args.plot, log, ident):
            print(f"wrote {fig}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (0 ok, 2 bad input)."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(args_list)
    except _UsageError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    try:
        return run(args)
    except (ValueError, OSError) as err:
        msg = " ".join(str(err).split())
        print(f"{PROG}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
