"""Tests of ``sc-drake identify`` (sc_drake.cli.identify), in-process and as a module."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sc_drake.cli.identify import main
from sc_drake.identification import SubgoalModel, generate_demo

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
    assert main(_args(path, "--window-align", "start", "--out", str(out))) == 0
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


def test_cli_subgoal_rules_and_why_k(demo_csv, tmp_path, capsys):
    """The recurrent rule (default) prints its events and visits and draws the visit figure;
    --subgoal-rule paper is the paper's own clustering; a bad rule exits 2 in one line."""
    path, _ = demo_csv
    out, prefix = tmp_path / "r.json", tmp_path / "fig" / "r"
    assert main(_args(path, "--out", str(out), "--plot", str(prefix))) == 0
    printed = capsys.readouterr().out
    model = SubgoalModel.load(out)
    assert model.params["subgoal_rule"] == "recurrent" and model.params["window_align"] == "start"
    assert "recurrent rule" in printed
    line = next(ln for ln in printed.splitlines() if ln.startswith("recurrence:"))
    rec = model.params["recurrence_result"]
    assert f"{rec['n_events']} switching events" in line
    assert f"needs {rec['min_visits']} visits" in line
    for suffix in ("_mcv.png", "_scatter.png", "_visits.png", "_wireframes.png"):
        assert (tmp_path / "fig" / f"r{suffix}").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    paper = tmp_path / "p.json"
    assert main(_args(path, "--subgoal-rule", "paper", "--out", str(paper))) == 0
    p = SubgoalModel.load(paper).params
    assert p["subgoal_rule"] == "paper" and p["window_align"] == "cover"
    assert "recurrence_result" not in p and "recurrence:" not in capsys.readouterr().out
    assert main(_args(path, "--subgoal-rule", "events")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--subgoal-rule" in err[0]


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
            "weights",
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


@pytest.mark.slow
def test_python_dash_m_entry_point(demo_csv, tmp_path):
    """``python -m sc_drake.cli.identify`` runs (exit 0) and fails cleanly (exit 2)."""
    path, _ = demo_csv
    out = tmp_path / "m.json"
    env_cmd = [sys.executable, "-m", "sc_drake.cli.identify"]
    ok = subprocess.run(
        [*env_cmd, *_args(path, "--window-align", "start", "--out", str(out))],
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


@pytest.fixture(scope="module")
def rc_csvs(tmp_path_factory):
    """RC-logger CSVs (raw PWM duty around 7.5, cylinder lengths in cm, swing in rad, ~19 Hz
    with jitter, about 3.5 min): one complete, one cut off inside a number of its last row."""
    from sc_drake.identification.demo_styles import write_rc_csv

    folder = tmp_path_factory.mktemp("rc")
    full, cut = folder / "rc full.csv", folder / "rc_cut.csv"
    rc = write_rc_csv(full, seed=3)
    write_rc_csv(cut, seed=3, cut_final_row=True)
    return full, cut, rc


RC_ARGS = [
    "--time-col",
    "Time",
    "--command-cols",
    "Boom Cmd,Stick Cmd,Bucket Cmd,Swing Cmd",
    "--state-cols",
    "Boom Ms,Stick Ms,Bucket Ms,Swing Ms",
]


def test_rc_log_with_a_cut_final_row_is_identified(rc_csvs, tmp_path, capsys):
    """The cut row is dropped with exactly one warning line naming the file and row; the rest
    is identified like the complete log (raw PWM units, irregular 19 Hz sampling)."""
    full, cut, rc = rc_csvs
    n_rows = rc.table.shape[0]
    out_cut, out_full = tmp_path / "cut.json", tmp_path / "full.json"
    assert main([str(cut), *RC_ARGS, "--out", str(out_cut)]) == 0
    captured = capsys.readouterr()
    warning = captured.err.strip().splitlines()
    assert len(warning) == 1 and "Traceback" not in captured.err
    assert warning[0] == (
        f"sc-drake identify: warning: {cut}: dropped the truncated final data row {n_rows} "
        f"(line {n_rows + 1}), which has 8 of the header's 9 fields; no value for column "
        "'Swing Ms'"
    )
    assert f"from {n_rows - 1} samples" in captured.out
    assert main([str(full), *RC_ARGS, "--out", str(out_full)]) == 0
    assert capsys.readouterr().err == ""
    cut_model, full_model = SubgoalModel.load(out_cut), SubgoalModel.load(out_full)
    assert cut_model.params["n_samples"] == full_model.params["n_samples"] - 1
    # the window in samples follows the median step: 0.5 s at ~19 Hz
    dt = np.median(np.diff(rc.table[:, 0]))
    assert cut_model.params["window"] == max(2, round(0.5 / dt)) == 9
    # raw PWM duty commands: eq. 9 range from the data, no rescaling by hand
    cr = np.array(cut_model.command_range)
    assert np.all((cr > 4.5) & (cr < 10.5)) and np.all(cr[1] - cr[0] > 3.0)
    assert 4 <= cut_model.n_subgoals <= 16


def test_rc_subgoals_lie_near_the_true_poses(rc_csvs, tmp_path, capsys):
    """Identified in cylinder-length units, the subgoals map back near the true joint poses."""
    from sc_drake.identification.demo_styles import rc_states_to_joints
    from sc_drake.identification.synthetic import score_poses

    full, _, rc = rc_csvs
    out = tmp_path / "rc.json"
    assert main([str(full), *RC_ARGS, "--window-align", "cover", "--out", str(out)]) == 0
    model = SubgoalModel.load(out)
    sc = score_poses(rc_states_to_joints(model.subgoals), rc.subgoals_joint)
    assert sc.found[1] >= 5, sc  # of 7, within 0.15 rad
    assert model.params["window_align"] == "cover"


def test_bad_row_in_the_middle_exits_2(tmp_path, capsys):
    """A short row that is not the last one is an error: exit 2, one line naming row and line."""
    from sc_drake.identification.demo_styles import write_rc_csv

    path = tmp_path / "mid.csv"
    write_rc_csv(path, seed=1)
    lines = path.read_text().splitlines()
    lines[100] = lines[100][:20]
    path.write_text("\n".join(lines) + "\n")
    rc = main([str(path), *RC_ARGS, "--out", str(tmp_path / "o.json")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "data row 100 (line 101)" in err and "only a truncated final row is dropped" in err


def test_empty_file_says_empty(tmp_path, capsys):
    """An empty log: exit 2, "the file is empty", not "no such file"."""
    path = tmp_path / "empty.csv"
    path.write_bytes(b"")
    assert main([str(path), "--time-col", "t", "--command-cols", "a", "--state-cols", "b"]) == 2
    err = capsys.readouterr().err
    assert "the file is empty" in err and "no such file" not in err
    assert len(err.strip().splitlines()) == 1


def test_window_align_option_and_clustering_report(demo_csv, tmp_path, capsys):
    """--window-align reaches the MCV; the JSON and the output report K before/after pruning
    and the truncation bounds fitted."""
    path, _ = demo_csv
    results = {}
    for align in ("start", "center", "cover"):
        out = tmp_path / f"{align}.json"
        assert main(_args(path, "--window-align", align, "--out", str(out))) == 0
        printed = capsys.readouterr().out
        model = SubgoalModel.load(out)
        rep = model.params["clustering_result"]
        assert model.params["window_align"] == align
        assert rep["k_after_pruning"] == model.n_subgoals
        assert rep["k_before_pruning"] == model.n_subgoals + len(rep["pruned"])
        assert rep["bounds"][0] == 12 and len(rep["bounds"]) == len(rep["k_by_bound"]) >= 2
        assert f"clustering: K = {model.n_subgoals} after pruning" in printed
        assert f"truncation bound {rep['final_bound']}" in printed
        results[align] = model.subgoals
    assert not np.array_equal(results["start"], results["center"])
    assert main(_args(path, "--window-align", "end")) == 2
    assert "--window-align" in capsys.readouterr().err


def test_plot_shows_k_before_and_after_pruning(demo_csv, tmp_path, capsys, monkeypatch):
    """--plot: the scatter figure's title carries K before and after pruning."""
    from sc_drake.identification import figures

    titles = []
    real = figures.plot_scatter

    def spy(*args, **kw):
        titles.append(kw.get("title"))
        return real(*args, **kw)

    monkeypatch.setattr(figures, "plot_scatter", spy)
    path, _ = demo_csv
    out = tmp_path / "p.json"
    assert main(_args(path, "--out", str(out), "--plot", str(tmp_path / "fig"))) == 0
    rep = SubgoalModel.load(out).params["clustering_result"]
    assert len(titles) == 1
    assert (
        f"K = {rep['k_after_pruning']} after pruning ({rep['k_before_pruning']} before"
        in (titles[0])
    )
    assert (tmp_path / "fig_scatter.png").read_bytes()[:4] == b"\x89PNG"


def test_changepoint_method_and_bound_ceiling(demo_csv, tmp_path, capsys):
    """--method changepoint runs PELT; --bound-ceiling below the initial bound exits 2."""
    path, _ = demo_csv
    out = tmp_path / "cp.json"
    assert main(_args(path, "--method", "changepoint", "--out", str(out))) == 0
    model = SubgoalModel.load(out)
    assert model.params["method"] == "changepoint" and model.n_subgoals == 7
    assert model.params["changepoint_penalty"] > 0 and "window_align" not in model.params
    capsys.readouterr()
    assert main(_args(path, "--bound-ceiling", "5")) == 2
    err = capsys.readouterr().err
    assert "--bound-ceiling must be an integer >= 12" in err and len(err.splitlines()) == 1


def test_the_recurrence_line_names_the_rest_tier():
    """With two tiers the line says how many visits keep a cluster that rests; without, it
    says nothing about a tier."""
    from sc_drake.cli.identify import recurrence_summary

    report = {
        "n_events": 20,
        "n_events_dropped": 2,
        "visits_by_cluster": [3, 3, 3, 2, 2],
        "kept_by_cluster": [True, True, True, True, False],
        "min_visits": 3,
        "min_visits_rest": 2,
        "n_clusters_dropped": 1,
        "n_clusters_dropped_by_dwell": 1,
        "recurrence_applied": True,
    }
    line = recurrence_summary(report)
    assert "needs 3 visits (2 if the machine rests at it), so 4 recur" in line
    assert "1 of them as the machine does not rest" in line
    assert "rests at it" not in recurrence_summary({**report, "min_visits_rest": None})
