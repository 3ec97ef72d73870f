"""Tests of ``sc-drake identify`` (sc_drake.identification.cli), in-process and as a module."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sc_drake.identification import SubgoalModel, generate_demo
from sc_drake.identification.cli import main

REPO = Path(__file__).resolve().parents[1]
STATE_COLS = ["Swing (rad)", "boom_angle", "Stick", "bucket q"]
CMD_COLS = ["pwm bucket", "pwm_swing", "pwm-stick", "PWM boom"]
CMD_ORDER = [1, 3, 2, 0]  # CMD_COLS[i] drives STATE_COLS[CMD_ORDER.index(i)]


@pytest.fixture(scope="module")
def demo_csv(tmp_path_factory):
    """A CSV with arbitrary names and column order: time last, states first, PWM commands."""
    demo = generate_demo(seed=0)
    log = demo.log
    path = tmp_path_factory.mktemp("cli") / "my demo.csv"
    pwm = 1500.0 + 400.0 * log.commands  # raw duty-cycle units with a non-zero neutral
    columns = {"battery V": np.linspace(12.6, 11.9, log.n_samples)}
    for j, name in enumerate(STATE_COLS):
        columns[name] = log.states[:, j]
    for i, name in enumerate(CMD_COLS):
        columns[name] = pwm[:, CMD_ORDER[i]]
    columns["stamp"] = 100.0 + log.t
    names = list(columns)
    np.savetxt(
        path,
        np.column_stack([columns[n] for n in names]),
        delimiter=",",
        header=",".join(names),
        comments="",
        fmt="%.17g",
    )
    return path, demo


def _args(path, *extra):
    cmd = ",".join(CMD_COLS[CMD_ORDER.index(j)] for j in range(4))
    return [
        str(path),
        "--time-col",
        "stamp",
        "--command-cols",
        cmd,
        "--state-cols",
        ",".join(STATE_COLS),
        *extra,
    ]


def test_cli_identifies_subgoals_from_a_user_csv(demo_csv, tmp_path, capsys):
    """main(argv) on a CSV with arbitrary names/order writes a 7-subgoal JSON and a table."""
    path, demo = demo_csv
    out = tmp_path / "sg.json"
    assert main(_args(path, "--out", str(out))) == 0
    model = SubgoalModel.load(out)
    assert model.n_subgoals == 7
    assert model.state_names == tuple(STATE_COLS)
    assert model.params["window"] == 25 and model.params["gamma"] == 0.2
    printed = capsys.readouterr().out
    assert "support" in printed and f"wrote {out}" in printed
    assert len([ln for ln in printed.splitlines() if ln.strip()[:1].isdigit()]) >= 8


def test_cli_options_and_figures(demo_csv, tmp_path, capsys):
    """--window-s, --weights, --method threshold and --plot (wireframes for joint states)."""
    path, _ = demo_csv
    out = tmp_path / "t.json"
    prefix = tmp_path / "fig" / "demo"
    rc = main(_args(path, "--method", "threshold", "--out", str(out), "--plot", str(prefix)))
    assert rc == 0
    assert SubgoalModel.load(out).params["method"] == "threshold"
    for suffix in ("_scatter.png", "_wireframes.png"):
        assert (tmp_path / "fig" / f"demo{suffix}").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out2 = tmp_path / "w.json"
    args = _args(path, "--window-s", "0.3", "--weights", "1,2,1,1", "--gamma", "0.15")
    assert main([*args, "--out", str(out2)]) == 0
    p = SubgoalModel.load(out2).params
    assert p["window"] == 15 and p["weights"] == [1.0, 2.0, 1.0, 1.0] and p["gamma"] == 0.15


def _bad_csv(tmp_path, kind):
    rng = np.random.default_rng(0)
    n = 200
    t = np.arange(n) * 0.02
    u = rng.uniform(-1, 1, (n, 2))
    x = np.cumsum(u, axis=0) * 0.02
    if kind == "time":
        t[50] = t[49]
    if kind == "nan":
        x[30, 1] = np.nan
    if kind == "constant":
        u[:, 1] = 0.25
    names = ["t", "a", "b", "x", "y"]
    path = tmp_path / f"{kind}.csv"
    np.savetxt(
        path,
        np.column_stack([t, u, x]),
        delimiter=",",
        header=",".join(names),
        comments="",
        fmt="%.17g",
    )
    return path


@pytest.mark.parametrize(
    ("kind", "cols", "match"),
    [
        ("missing", ["--command-cols", "a,c", "--state-cols", "x,y"], "missing column 'c'"),
        ("time", ["--command-cols", "a,b", "--state-cols", "x,y"], "not strictly increasing"),
        ("nan", ["--command-cols", "a,b", "--state-cols", "x,y"], "'y' has a NaN"),
        (
            "short",
            ["--command-cols", "a,b", "--state-cols", "x,y", "--window", "500"],
            "fewer than the MCV window n = 500",
        ),
        ("constant", ["--command-cols", "a,b", "--state-cols", "x,y"], "'b' is constant"),
        ("mismatch", ["--command-cols", "a,b", "--state-cols", "x"], "m mismatch"),
        (
            "weights",
            ["--command-cols", "a,b", "--state-cols", "x,y", "--weights", "1,2,3"],
            "weights has 3 values",
        ),
        ("gamma", ["--command-cols", "a,b", "--state-cols", "x,y", "--gamma", "2"], "gamma"),
        ("method", ["--command-cols", "a,b", "--state-cols", "x,y", "--method", "x"], "method"),
        ("args", ["--command-cols", "a,b"], "required"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, kind, cols, match):
    """Bad input returns 2 with a one-line stderr message naming the problem, no traceback."""
    path = _bad_csv(tmp_path, kind)
    time_col = [] if kind == "args" else ["--time-col", "t"]
    rc = main([str(path), *time_col, *cols, "--out", str(tmp_path / "o.json")])
    err = capsys.readouterr().err
    assert rc == 2
    assert match in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o.json").exists()


def test_python_dash_m_entry_point(demo_csv, tmp_path):
    """``python -m sc_drake.identification.cli`` runs (exit 0) and fails cleanly (exit 2)."""
    path, _ = demo_csv
    out = tmp_path / "m.json"
    env_cmd = [sys.executable, "-m", "sc_drake.identification.cli"]
    ok = subprocess.run(
        [*env_cmd, *_args(path, "--out", str(out))],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0, ok.stderr
    assert SubgoalModel.load(out).n_subgoals == 7
    bad = subprocess.run(
        [*env_cmd, str(path), "--time-col", "nope", "--command-cols", "a", "--state-cols", "b"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert "missing column 'nope'" in bad.stderr and "Traceback" not in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
