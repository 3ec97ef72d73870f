"""Every ``sc-drake`` subcommand checks its arguments before any work: one-line errors, exit 2.

Unit tests of :mod:`sc_drake.cli.checks` and of the count rule of :mod:`sc_drake.machine.checks`
that the configurations follow, one reproduction per checked argument, ``--dry-run`` per
subcommand, and a property-based test (hypothesis) drawing argument values for each subcommand
and running the CLI in-process with ``--dry-run``."""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import socket
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sc_drake.cli import checks as cli_checks
from sc_drake.cli import main
from sc_drake.machine.checks import check_count
from sc_drake.sim.run_document import OperatorConfig
from sc_drake.soil.params import SoilParams
from sc_drake.study.calibrate import CalibrationConfig
from sc_drake.study.settings import StudySettings

JOINTS = ("swing", "boom", "stick", "bucket")
U_COLS = ",".join(f"u_{j}" for j in JOINTS)
Q_COLS = ",".join(f"q_{j}" for j in JOINTS)


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """``main(argv)`` in-process: (exit code, stdout, stderr); argparse's SystemExit is code 2."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            assert exc.code == 2, f"argparse exited with {exc.code!r} for {argv!r}"
            code = 2
    return code, out.getvalue(), err.getvalue()


def assert_clean(argv: list[str], code: int, out: str, err: str) -> None:
    """Exit 0 with 'arguments OK', or exit 2 with one line ``sc-drake <cmd>: ...``."""
    assert "Traceback" not in err, (argv, err)
    assert code in (0, 2), (argv, code, err)
    if code == 0:
        assert "arguments OK" in out, (argv, out)
    else:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1, (argv, err)
        if argv[0] == "identify":
            assert lines[0].startswith("sc-drake identify: error: "), (argv, err)
        else:  # names the argument
            assert re.match(rf"sc-drake {argv[0]}: --[a-z-]+", lines[0]), (argv, err)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """A demonstration log, a subgoal file, an empty file, a folder, a missing path."""
    from sc_drake.identification.logio import DemoLog, save_log
    from sc_drake.identification.model import SubgoalModel

    root = tmp_path_factory.mktemp("cli_checks")
    t = np.arange(400) * 0.02
    u = np.column_stack([np.sin(t * (k + 1)) for k in range(4)])
    q = np.cumsum(u, axis=0) * 0.02
    names = [f"u_{j}" for j in JOINTS], [f"q_{j}" for j in JOINTS]
    log = save_log(root / "demo.csv", DemoLog.from_arrays(t, u, q, *names, time_name="time"))
    g = np.array([[0.0, 0.3, 1.4, 1.2], [1.2, 0.6, 1.0, 0.5]])
    model = SubgoalModel(
        subgoals=g,
        covariances=np.stack([np.eye(4) * 1e-3] * 2),
        transition=np.array([[0.1, 0.9], [0.9, 0.1]]),
        support=np.array([10, 10]),
        weights=np.array([0.5, 0.5]),
        visit_sequence=(0, 1, 0, 1),
        state_names=tuple(f"q_{j}" for j in JOINTS),
        command_names=tuple(f"u_{j}" for j in JOINTS),
        state_range=np.array([g.min(axis=0) - 0.1, g.max(axis=0) + 0.1]),
        command_range=np.array([[-1.0] * 4, [1.0] * 4]),
    )
    subgoals = model.save(root / "subgoals.json")
    empty = root / "empty.json"
    empty.write_text("")
    garbage = root / "garbage.json"
    garbage.write_text("[1, 2, 3]")
    folder = root / "a_folder"
    folder.mkdir()
    return {
        "log": str(log),
        "subgoals": str(subgoals),
        "empty": str(empty),
        "garbage": str(garbage),
        "folder": str(folder),
        "missing": str(root / "missing.json"),
        "out": str(root / "out_new"),
        "root": str(root),
    }


@pytest.fixture(scope="module")
def closed_port() -> int:
    """A localhost TCP port nobody listens on (bound then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ----------------------------------------------------------------------------- unit checks
@pytest.mark.parametrize(
    "text", ["-1", "0", "x", "1.5", "1e3", "", " ", "nan", "1_000", "²", "9" * 30]
)
def test_count_rejects(text):
    with pytest.raises(argparse.ArgumentTypeError, match="expected an integer >= 1"):
        cli_checks.parse_count(text)


@pytest.mark.parametrize("text,value", [("1", 1), (" 7 ", 7), ("+3", 3), ("1000000", 10**6)])
def test_count_accepts(text, value):
    assert cli_checks.parse_count(text) == value


# The count rule of sc_drake.machine.checks, which every configuration's integer counts follow.
@pytest.mark.parametrize("value", [3, np.int64(3), np.int32(1)])
def test_count_rule_accepts_integers(value):
    assert check_count("cycles", value) == value


@pytest.mark.parametrize(
    "value", [3.0, 1.5, True, False, "3", None, 0, -2, np.int64(0), np.float64(3)]
)
def test_count_rule_rejects_floats_bools_and_values_below_the_minimum(value):
    with pytest.raises(ValueError, match=r"^cycles must be an integer >= 1, got ") as err:
        check_count("cycles", value)
    assert "\n" not in str(err.value)


def test_count_rule_minimum_and_none():
    assert check_count("seed", 0, minimum=0) == 0
    assert check_count("window n", 2, minimum=2) == 2
    with pytest.raises(ValueError, match=r"window n must be an integer >= 2, got 1"):
        check_count("window n", 1, minimum=2)
    assert check_count("min_visit_points", None, optional=True) is None
    with pytest.raises(ValueError, match="must be an integer >= 1 or None, got 0.5"):
        check_count("min_visit_points", 0.5, optional=True)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda v: OperatorConfig(cycles=v), "OperatorConfig.cycles must be an integer >= 1"),
        (lambda v: StudySettings(n_operators=v), "StudySettings.n_operators must be an integer"),
        (lambda v: CalibrationConfig(novices=v), "CalibrationConfig.novices must be an integer"),
        (lambda v: SoilParams(relax_sweeps=v), "SoilParams.relax_sweeps must be an integer >= 0"),
    ],
)
def test_configurations_follow_the_count_rule(make, message):
    """3 and np.int64(3) are counts; 3.0, 1.5 and True are not, in every configuration."""
    make(3)
    make(np.int64(3))
    for bad in (3.0, 1.5, True):
        with pytest.raises(ValueError, match=message):
            make(bad)


def test_seed_and_workers_ranges():
    assert cli_checks.parse_seed("0") == 0
    assert cli_checks.parse_seed(str(2**63 - 1)) == 2**63 - 1
    for bad in ("-1", str(2**63), "a"):
        with pytest.raises(argparse.ArgumentTypeError, match="integer >= 0"):
            cli_checks.parse_seed(bad)
    assert cli_checks.parse_workers("256") == 256
    for bad in ("0", "257", "-2"):
        with pytest.raises(argparse.ArgumentTypeError, match="integer >= 1"):
            cli_checks.parse_workers(bad)


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "-inf", "x", "", "1e999"])
def test_positive_float_rejects(text):
    with pytest.raises(argparse.ArgumentTypeError, match="finite number > 0"):
        cli_checks.parse_positive_float(text)


def test_positive_float_and_port():
    assert cli_checks.parse_positive_float("0.25") == 0.25
    assert cli_checks.parse_port("0") == 0 and cli_checks.parse_port("7000") == 7000
    for bad in ("80", "1023", "65536", "-1", "x"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"1024, 65535"):
            cli_checks.parse_port(bad)


def test_operator_spec():
    assert cli_checks.parse_operator("skilled") == "skilled"
    assert cli_checks.parse_operator("skilled_practice") == "skilled_practice"
    assert cli_checks.parse_operator("novice:12") == "novice:12"
    bad_specs = ("novice:", "novice:-1", "novice:²", "novice:1.5", "expert", "skilled_")
    for bad in (*bad_specs, "novice:" + "9" * 25):
        with pytest.raises(argparse.ArgumentTypeError, match="'skilled_practice' or 'novice:SEED'"):
            cli_checks.parse_operator(bad)


def test_input_file(files):
    assert cli_checks.parse_input_file(files["subgoals"]) == files["subgoals"]
    for key, reason in (("missing", "no such file"), ("empty", "empty"), ("folder", "regular")):
        with pytest.raises(argparse.ArgumentTypeError, match=reason):
            cli_checks.parse_input_file(files[key])
    for bad in ("", "a\x00b"):
        with pytest.raises(argparse.ArgumentTypeError, match="expected a path"):
            cli_checks.parse_input_file(bad)


def test_output_paths(files):
    new = Path(files["out"]) / "deeper" / "still"
    assert cli_checks.parse_output_dir(str(new)) == str(new)
    assert not Path(files["out"]).exists()  # checked without creating it
    assert cli_checks.parse_output_file(str(new / "log.csv")) == str(new / "log.csv")
    leftovers = [p for p in Path(files["root"]).iterdir() if p.name.startswith(".sc_drake")]
    assert leftovers == []
    with pytest.raises(argparse.ArgumentTypeError, match="is not a folder"):
        cli_checks.parse_output_dir(str(Path(files["log"]) / "sub"))
    with pytest.raises(argparse.ArgumentTypeError, match="a folder"):
        cli_checks.parse_output_file(files["folder"])
    with pytest.raises(argparse.ArgumentTypeError, match="too long"):
        cli_checks.parse_output_dir(str(Path(files["root"]) / ("n" * 300)))
    with pytest.raises(argparse.ArgumentTypeError, match="expected a creatable folder"):
        cli_checks.parse_output_dir("/proc/no_folder_here")


@pytest.mark.parametrize(
    "text,host,port",
    [
        ("tcp://127.0.0.1:8786", "127.0.0.1", 8786),
        ("127.0.0.1:8786", "127.0.0.1", 8786),
        ("tls://sched.example.org:8786/", "sched.example.org", 8786),
        ("tcp://[::1]:8786", "::1", 8786),
    ],
)
def test_scheduler_address_forms(text, host, port):
    assert cli_checks.split_scheduler(text) == (host, port)


@pytest.mark.parametrize(
    "text", ["", "foo", "tcp://", "tcp://host", "tcp://host:", "tcp://h:0", "tcp://h:99999",
             "inproc://x:1", "ucx://h:1", "tcp://a b:1", "tcp://::1:5", "tcp://h:1:2"]
)  # fmt: skip
def test_scheduler_address_rejects(text):
    with pytest.raises(argparse.ArgumentTypeError, match="scheduler"):
        cli_checks.split_scheduler(text)


def test_scheduler_probe(closed_port):
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        addr = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        assert cli_checks.parse_scheduler(addr) == addr
    # the reason is the refused connection itself, not the probe's timeout running out
    with pytest.raises(argparse.ArgumentTypeError, match="reachable scheduler.*Connection refused"):
        cli_checks.parse_scheduler(f"tcp://127.0.0.1:{closed_port}")


def test_probe_gives_up_after_its_timeout(monkeypatch):
    """A probe that hangs (slow name resolution, a silent host) is given up on after the
    timeout, whatever the socket layer does."""

    release, returned = threading.Event(), threading.Event()

    def hang(address, timeout=None):
        release.wait(60.0)
        returned.set()
        raise OSError("too late")

    monkeypatch.setattr(cli_checks.socket, "create_connection", hang)
    try:
        reason = cli_checks.probe_tcp("sched.example.org", 8786, timeout=0.3)
        assert reason == "no answer within 0.3 s"
        assert not returned.is_set()  # given up on while the socket layer still hangs
    finally:
        release.set()


def test_parser_error_format():
    f = cli_checks.format_parser_error
    assert (
        f("argument --mode: invalid choice: 'x' (choose from 'manual', 'bsc')")
        == "--mode: expected one of manual, bsc, got 'x'"
    )
    assert f("the following arguments are required: --out") == (
        "--out: expected a value (required), got none"
    )
    assert f("argument --cycles: expected one argument") == "--cycles: expected a value, got none"


# ----------------------------------------------------------------------------- each argument
def _cases(files: dict[str, str], closed_port: int) -> list[tuple[list[str], str]]:
    """(argv, the argument the one-line error must name)."""
    log_args = ["--time-col", "time", "--command-cols", U_COLS, "--state-cols", Q_COLS]
    return [
        (["simulate", "--cycles", "-1"], "--cycles"),
        (["simulate", "--cycles", "two"], "--cycles"),
        (["simulate", "--seed", "-1"], "--seed"),
        (["simulate", "--operator", "novice:x"], "--operator"),
        (["simulate", "--mode", "auto"], "--mode"),
        (["simulate", "--subgoals", files["missing"]], "--subgoals"),
        (["simulate", "--subgoals", files["empty"]], "--subgoals"),
        (["simulate", "--subgoals", files["garbage"]], "--subgoals"),
        (["simulate", "--mode", "bsc"], "--subgoals"),
        (["simulate", "--port", "80"], "--port"),
        (["simulate", "--record", files["folder"]], "--record"),
        (["simulate", "--out", files["log"]], "--out"),
        (["simulate", "--preset", "fast"], "--preset"),
        (["record-demo", "--out", "demo.xlsx"], "--out"),
        (["record-demo"], "--out"),
        (["record-demo", "--out", "d.csv", "--cycles", "0"], "--cycles"),
        (["record-demo", "--out", "d.csv", "--seed", "x"], "--seed"),
        (["record-demo", "--out", "d.csv", "--operator", "novice:-3"], "--operator"),
        (["study", "--operators", "0"], "--operators"),
        (["study", "--workers", "0"], "--workers"),
        (["study", "--seed", "-5"], "--seed"),
        (["study", "--scheduler", f"tcp://127.0.0.1:{closed_port}"], "--scheduler"),
        (["study", "--scheduler", "not-an-address"], "--scheduler"),
        (["study", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--"),
        (["study", "--arms", "manual,warp"], "--arms"),
        (["study", "--arms", "bsc,bsc"], "--arms"),
        (["study", "--demo-trench", "flat"], "--demo-trench"),
        (["study", "--assisted-cycles", "0"], "--assisted-cycles"),
        (["study", "--manual-cycles", "-1"], "--manual-cycles"),
        (["study", "--demo-cycles", "x"], "--demo-cycles"),
        (["study", "--resume", files["root"]], "--resume"),
        (["study", "--out", files["log"]], "--out"),
        (["teleop", "--cycles", "-1"], "--cycles"),
        (["teleop", "--duration", "nan"], "--duration"),
        (["teleop", "--realtime", "0"], "--realtime"),
        (["teleop", "--stale-timeout", "inf"], "--stale-timeout"),
        (["teleop", "--port", "70000"], "--port"),
        (["teleop", "--scenario", "no_such_scenario"], "--scenario"),
        (["teleop", "--scenario", files["folder"]], "--scenario"),
        (["teleop", "--subgoals", files["garbage"]], "--subgoals"),
        (["teleop", "--mode", "bsc_sa"], "--subgoals"),
        (["teleop", "--log", files["folder"]], "--log"),
        (["demo", "--out", files["log"]], "--out"),
        (["demo", "--preset", "x"], "--preset"),
        (["identify", files["missing"], *log_args], "no such file"),
        (["identify", files["empty"], *log_args], "empty"),
        (["identify", files["log"], *log_args, "--weights", "1,2"], "--weights"),
        (["identify", files["log"], *log_args, "--out", files["folder"]], "--out"),
        (["identify", files["log"], "--time-col", "t", "--command-cols", "a", "--state-cols", "b"],
         "missing column"),
    ]  # fmt: skip


@pytest.fixture
def diagrams_built(monkeypatch) -> list[str]:
    """Every Drake diagram built while the test runs (there is no simulation without one)."""
    from pydrake.systems.framework import DiagramBuilder

    built: list[str] = []
    build = DiagramBuilder.Build

    def record(self):
        built.append("DiagramBuilder.Build")
        return build(self)

    monkeypatch.setattr(DiagramBuilder, "Build", record)
    return built


def test_each_argument_is_a_one_line_error(files, closed_port, diagrams_built):
    """Every checked argument, given a bad value, ends in one line naming it (exit 2), with
    and without ``--dry-run``, before any simulation (no diagram is built)."""
    for argv, name in _cases(files, closed_port):
        for extra in ([], ["--dry-run"]):
            code, out, err = run_cli([*argv, *extra])
            assert code == 2, (argv, out, err)
            assert_clean(argv, code, out, err)
            assert name in err, (argv, err)
            assert not diagrams_built, (argv, diagrams_built)


def test_scheduler_unreachable_is_refused_not_timed_out(closed_port):
    """``study --scheduler`` to a port nobody listens on: exit 2 with the refused connection as
    the reason (not the probe's timeout running out)."""
    code, _, err = run_cli(["study", "--scheduler", f"tcp://127.0.0.1:{closed_port}"])
    assert code == 2 and "--scheduler" in err and "Connection refused" in err
    assert "no answer within" not in err


def test_dry_run_of_each_subcommand(files, tmp_path, diagrams_built):
    """``--dry-run`` with good arguments: 'arguments OK', exit 0, no output written, no
    diagram built."""
    out = tmp_path / "never"
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        scheduler = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        runs = [
            ["demo", "--out", str(out)],
            ["teleop", "--out", str(out), "--mode", "bsc_sa", "--subgoals", files["subgoals"]],
            ["record-demo", "--out", str(out / "demo.csv"), "--cycles", "2"],
            ["simulate", "--subgoals", files["subgoals"], "--out", str(out), "--cycles", "1"],
            ["study", "--out", str(out), "--operators", "2", "--assisted-cycles", "1"],
            ["study", "--out", str(out), "--scheduler", scheduler],
            ["identify", files["log"], "--time-col", "time", "--command-cols", U_COLS,
             "--state-cols", Q_COLS, "--out", str(out / "subgoals.json")],
        ]  # fmt: skip
        for argv in runs:
            code, stdout, err = run_cli([*argv, "--dry-run"])
            assert code == 0, (argv, err)
            assert stdout.strip().splitlines()[-1] == "arguments OK", (argv, stdout)
    assert not out.exists()
    assert not diagrams_built


# ----------------------------------------------------------------------------- property test
_ints = st.integers(min_value=-(10**30), max_value=10**30).map(str)
_floats = st.floats(allow_nan=True, allow_infinity=True).map(repr)
_text = st.text(max_size=24)
_any = st.one_of(_ints, _floats, _text, st.sampled_from(["0", "1", "-1", "", "nan", "inf"]))


def _mostly(valid: st.SearchStrategy, bad: st.SearchStrategy = _any) -> st.SearchStrategy:
    """Valid values three times in four, so that later checks are reached too."""
    return st.one_of(valid, valid, valid, bad)


def _flags(
    options: dict[str, st.SearchStrategy],
    required: tuple[str, ...] = (),
    exclusive: tuple[str, ...] = (),
):
    """A random subset of ``options`` (always the ``required`` ones, at most one of the
    ``exclusive`` ones, mostly) with drawn values, flattened to argv."""

    @st.composite
    def draw(d):
        argv: list[str] = []
        keep = d(st.sampled_from(exclusive)) if exclusive else None
        for flag, values in options.items():
            if flag in exclusive and flag != keep and not d(st.integers(0, 9)) == 0:
                continue
            if flag in required or d(st.booleans()):
                argv += [flag, d(values)]
        return argv

    return draw()


def _subcommands(files: dict[str, str], closed_port: int) -> dict[str, st.SearchStrategy]:
    inputs = st.sampled_from([files[k] for k in ("subgoals", "empty", "garbage", "missing")])
    subgoal_files = _mostly(st.just(files["subgoals"]), st.one_of(inputs, _text))
    out_dirs = _mostly(st.sampled_from([files["out"], "rel/out"]), st.one_of(inputs, _text))
    out_files = _mostly(st.sampled_from(["x.csv", files["out"] + "/log.csv"]), _text)
    counts = _mostly(st.integers(1, 5).map(str), st.one_of(_ints, _any))
    seeds = _mostly(st.integers(0, 2**40).map(str), st.one_of(_ints, _any))
    floats = _mostly(st.floats(0.01, 10).map(repr), st.one_of(_floats, _any))
    ops = _mostly(st.sampled_from(["skilled", "novice:3"]), st.one_of(st.just("novice:-1"), _text))
    ports = _mostly(st.sampled_from(["0", "7012"]), st.one_of(_ints, _any))
    schedulers = st.one_of(
        st.integers(-5, 70000).map(lambda p: f"tcp://127.0.0.1:{p}"),
        st.just(f"tcp://127.0.0.1:{closed_port}"),
        _text,
    )
    modes = _mostly(st.sampled_from(["manual", "bsc", "bsc_sa"]), _text)
    presets = _mostly(st.sampled_from(["paper", "tuned"]), _text)
    bad_cols = st.one_of(st.sampled_from(["u_swing", "q_nope,time", U_COLS]), _text)
    return {
        "simulate": _flags(
            {
                "--mode": modes,
                "--operator": ops,
                "--subgoals": subgoal_files,
                "--cycles": counts,
                "--seed": seeds,
                "--record": out_files,
                "--port": ports,
                "--out": out_dirs,
                "--preset": presets,
            },
            required=("--subgoals",),
        ),
        "record-demo": _flags(
            {"--operator": ops, "--cycles": counts, "--seed": seeds, "--out": out_files},
            required=("--out",),
        ),
        "study": _flags(
            {
                "--operators": counts,
                "--workers": counts,
                "--scheduler": schedulers,
                "--seed": seeds,
                "--out": out_dirs,
                "--arms": _mostly(st.sampled_from(["standard", "ablation", "manual,bsc"]), _text),
                "--demo-trench": _mostly(st.sampled_from(["deepening", "reset"]), _text),
                "--resume": st.one_of(st.sampled_from([files["root"], files["folder"]]), _text),
                "--manual-cycles": counts,
                "--assisted-cycles": counts,
                "--demo-cycles": counts,
            },
            exclusive=("--workers", "--scheduler"),
        ),
        "teleop": _flags(
            {
                "--mode": modes,
                "--subgoals": subgoal_files,
                "--cycles": counts,
                "--log": out_files,
                "--out": out_dirs,
                "--duration": floats,
                "--port": ports,
                "--scenario": _mostly(st.sampled_from(["manual", "bsc", "bsc_sa"]), _text),
                "--realtime": floats,
                "--stale-timeout": floats,
            }
        ),
        "demo": _flags({"--out": out_dirs, "--preset": presets}),
        "identify": st.tuples(
            _mostly(st.just(files["log"]), st.one_of(inputs, _text)),
            _flags(
                {
                    "--time-col": _mostly(st.just("time"), _text),
                    "--command-cols": _mostly(st.just(U_COLS), bad_cols),
                    "--state-cols": _mostly(st.just(Q_COLS), bad_cols),
                    "--window": counts,
                    "--window-s": floats,
                    "--window-align": _mostly(st.sampled_from(["start", "center", "cover"])),
                    "--gamma": _mostly(st.floats(0, 1).map(repr), st.one_of(_floats, _any)),
                    "--weights": _mostly(
                        st.just("2,1,1,1"),
                        st.lists(_floats, min_size=1, max_size=5).map(",".join),
                    ),
                    "--method": _mostly(st.sampled_from(["mcv", "threshold", "changepoint"])),
                    "--bound-ceiling": _mostly(st.integers(12, 200).map(str), counts),
                    "--out": out_files,
                    "--plot": _mostly(st.just("figs/p"), _text),
                },
                required=("--time-col", "--command-cols", "--state-cols"),
                exclusive=("--window", "--window-s"),
            ),
        ).map(lambda pair: [pair[0], *pair[1]]),
    }


@pytest.mark.parametrize(
    "command", ["simulate", "record-demo", "study", "teleop", "demo", "identify"]
)
def test_drawn_arguments_end_cleanly(command, files, closed_port, tmp_path_factory):
    """Whatever the values, ``--dry-run`` ends with exit 0 or a one-line error (exit 2)."""
    strategy = _subcommands(files, closed_port)[command]
    cwd = tmp_path_factory.mktemp(f"cwd_{command}")

    @settings(
        max_examples=50,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(strategy)
    def check(argv):
        full = [command, *argv, "--dry-run"]
        code, out, err = run_cli(full)
        assert_clean(full, code, out, err)

    old = os.getcwd()
    os.chdir(cwd)
    try:
        check()
    finally:
        os.chdir(old)
    assert list(cwd.iterdir()) == []  # a dry run writes nothing
