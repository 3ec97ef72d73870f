"""Tests of the log format: CSV/NPZ with user-named columns (sc_drake.identification.logio)."""

import numpy as np
import pytest

from sc_drake.identification.logio import (
    DemoLog,
    LogFormatError,
    TruncatedRowWarning,
    read_log,
    save_log,
)


def _data(n: int = 30, m: int = 2, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 0.03, n))
    return t, 1500 + 300 * rng.uniform(-1, 1, (n, m)), rng.normal(size=(n, m))


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_is_exact_with_arbitrary_names(tmp_path, suffix):
    """save_log then read_log gives back the same floats, columns chosen by name and order;
    write_log of the arrays writes the same file."""
    from sc_drake.identification import write_log

    t, u, x = _data()
    names = {"command_names": ["PWM boom", "pwm_stick"], "state_names": ["len A", "lenB"]}
    extra = {"battery": np.linspace(12, 11, t.size)}
    path = save_log(
        tmp_path / f"log{suffix}",
        DemoLog.from_arrays(t, u, x, **names, time_name="Time [s]"),
        extra=extra,
    )
    again = write_log(
        tmp_path / f"again{suffix}", t, u, x, **names, extra=extra, time_name="Time [s]"
    )
    if suffix == ".csv":
        assert again.read_bytes() == path.read_bytes()
    log = read_log(path, "Time [s]", ["pwm_stick", "PWM boom"], ["lenB", "len A"])
    np.testing.assert_array_equal(log.t, t)
    np.testing.assert_array_equal(log.commands, u[:, ::-1])
    np.testing.assert_array_equal(log.states, x[:, ::-1])
    assert log.command_names == ("pwm_stick", "PWM boom") and log.m == 2


def test_semicolon_csv_with_comments(tmp_path):
    """A semicolon-separated CSV with comment lines is read."""
    path = tmp_path / "log.csv"
    path.write_text("# exported\ntime;a;b\n0;0;1\n0.1;1;2\n0.2;0;4\n")
    log = read_log(path, "time", ["a"], ["b"])
    np.testing.assert_array_equal(log.states[:, 0], [1.0, 2.0, 4.0])
    assert log.sample_period == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("body", "cols", "match"),
    [
        ("t,a,b\n0,0,1\n1,1,2\n", ("t", ["a"], ["c"]), "missing column 'c'"),
        ("t,a,b\n0,0,1\n0,1,2\n", ("t", ["a"], ["b"]), "not strictly increasing at sample 1"),
        ("t,a,b\n0,0,1\n1,,2\n", ("t", ["a"], ["b"]), "missing value in column 'a'"),
        ("t,a,b\n0,0,1\n1,nan,2\n", ("t", ["a"], ["b"]), "'a' has a NaN"),
        ("t,a,b\n0,0,1\n1,x,2\n", ("t", ["a"], ["b"]), "non-numeric value 'x'"),
        ("t,a,b\n0,3,1\n1,3,2\n", ("t", ["a"], ["b"]), "'a' is constant"),
        ("t,a,b,c\n0,0,1,1\n1,1,2,0\n", ("t", ["a", "c"], ["b"]), "m mismatch"),
        ("t,a,a\n0,0,1\n1,1,2\n", ("t", ["a"], ["a"]), "selected twice"),
        ("t,a,b,b\n0,0,1,1\n1,1,2,0\n", ("t", ["a"], ["b"]), "duplicated column"),
        ("t,a,b\n", ("t", ["a"], ["b"]), "no data rows"),
    ],
)
def test_bad_csv_raises_one_line_log_format_error(tmp_path, body, cols, match):
    """Each malformed log raises LogFormatError with a one-line message naming the problem."""
    path = tmp_path / "bad.csv"
    path.write_text(body)
    with pytest.raises(LogFormatError, match=match) as info:
        read_log(path, *cols)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, ValueError)


def test_npz_and_file_errors(tmp_path):
    """Missing files, unknown extensions and missing NPZ arrays raise LogFormatError."""
    with pytest.raises(LogFormatError, match="no such file"):
        read_log(tmp_path / "none.csv", "t", ["a"], ["b"])
    (tmp_path / "log.xls").write_text("x")
    with pytest.raises(LogFormatError, match="unknown log format"):
        read_log(tmp_path / "log.xls", "t", ["a"], ["b"])
    np.savez(tmp_path / "log.npz", t=np.arange(3.0), a=np.arange(3.0))
    with pytest.raises(LogFormatError, match="missing column 'b'"):
        read_log(tmp_path / "log.npz", "t", ["a"], ["b"])


def test_demolog_window_and_sample_checks():
    """window_samples converts seconds with the median period; require_samples checks N >= n."""
    t, u, x = _data(n=40)
    log = DemoLog(
        t=np.arange(40) * 0.02,
        commands=u,
        states=x,
        command_names=("a", "b"),
        state_names=("c", "d"),
    )
    assert log.window_samples(0.5) == 25
    log.require_samples(40)
    with pytest.raises(LogFormatError, match="fewer than the MCV window n = 41"):
        log.require_samples(41)


def _rows(n: int = 12) -> list[str]:
    return [
        f"{0.05 * i:.3f},{7.5 + 0.1 * (i % 3):.2f},{20 + 0.3 * i:.2f},{0.01 * i:.4f}"
        for i in range(n)
    ]


HEADER = "time,cmd,len,swing"


@pytest.mark.parametrize(
    ("tail", "why"),
    [
        ("0.600,7.60,23.", "has 3 of the header's 4 fields; no value for column 'swing'"),
        ("0.600,7.6", "has 2 of the header's 4 fields; no value for column 'swing'"),
        ("0.600,7.60,23.60,", "has an empty last field (column 'swing')"),
        ("0.600,7.60,23.60,1.2e", "ends in a cut value '1.2e' (column 'swing')"),
        ("0.600,7.60,23.60,-", "ends in a cut value '-' (column 'swing')"),
    ],
)
def test_truncated_final_row_is_dropped_with_one_warning(tmp_path, tail, why):
    """A final row cut off by an interrupted logger is dropped; the warning names file and row."""
    path = tmp_path / "cut.csv"
    path.write_text("\n".join([HEADER, *_rows(), tail]))
    messages: list[str] = []
    log = read_log(path, "time", ["cmd"], ["swing"], warn=messages.append)
    assert log.n_samples == 12
    assert messages == [f"{path}: dropped the truncated final data row 13 (line 14), which {why}"]
    whole = tmp_path / "whole.csv"
    whole.write_text("\n".join([HEADER, *_rows()]) + "\n")
    ref = read_log(whole, "time", ["cmd"], ["swing"], warn=messages.append)
    np.testing.assert_array_equal(ref.states, log.states)
    np.testing.assert_array_equal(ref.t, log.t)
    assert len(messages) == 1


def test_truncated_final_row_warns_through_warnings_by_default(tmp_path):
    """Without a warn callback the drop is reported as a TruncatedRowWarning."""
    path = tmp_path / "cut.csv"
    path.write_text("\n".join([HEADER, *_rows(), "0.6,7.5"]))
    with pytest.warns(TruncatedRowWarning, match="truncated final data row 13"):
        read_log(path, "time", ["cmd"], ["len"])


def test_complete_final_row_is_kept_without_warning(tmp_path):
    """A complete final row, with or without an end of line, is data (no warning)."""
    for end in ("\n", ""):
        path = tmp_path / "ok.csv"
        path.write_text("\n".join([HEADER, *_rows(13)]) + end)
        messages: list[str] = []
        assert read_log(path, "time", ["cmd"], ["len"], warn=messages.append).n_samples == 13
        assert messages == []


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        ("0.275,7.60,23.", r"data row 6 \(line 7\) has 3 of the header's 4 fields"),
        ("0.275,7.60,,0.1", r"data row 6 \(line 7\) has a missing value in column 'len'"),
        ("0.275,7.6x,23.1,0.1", r"data row 6 \(line 7\) has a non-numeric value '7.6x'"),
    ],
)
def test_bad_row_elsewhere_is_an_error(tmp_path, bad, match):
    """A short or malformed row that is not the final one is an error naming row and line."""
    rows = _rows()
    rows.insert(5, bad)
    path = tmp_path / "mid.csv"
    path.write_text("\n".join([HEADER, *rows]) + "\n")
    with pytest.raises(LogFormatError, match=match) as info:
        read_log(path, "time", ["cmd"], ["len"], warn=lambda m: None)
    assert "only a truncated final row is dropped" in str(info.value)


def test_final_row_with_a_bad_middle_cell_is_an_error(tmp_path):
    """A final row with all its fields but an empty middle cell is not a truncation."""
    path = tmp_path / "mid.csv"
    path.write_text("\n".join([HEADER, *_rows(), "0.6,,23.6,0.12"]) + "\n")
    with pytest.raises(LogFormatError, match="missing value in column 'cmd'"):
        read_log(path, "time", ["cmd"], ["len"], warn=lambda m: None)


@pytest.mark.parametrize(
    ("content", "suffix", "match"),
    [
        (b"", ".csv", r"the file is empty \(0 bytes\)"),
        (b"", ".npz", r"the file is empty \(0 bytes\)"),
        (b"# only a comment\n\n  \n", ".csv", r"the file is empty \(only blank or comment lines\)"),
        (b"\xff\xfe\x00garbage", ".csv", "not a UTF-8 text file"),
        (b"not a zip", ".npz", "not a readable .npz file"),
    ],
)
def test_empty_and_unreadable_files_say_so(tmp_path, content, suffix, match):
    """An empty file says it is empty (not "no such file"); other unreadable files say why."""
    path = tmp_path / f"log{suffix}"
    path.write_bytes(content)
    with pytest.raises(LogFormatError, match=match) as info:
        read_log(path, "t", ["a"], ["b"])
    assert "no such file" not in str(info.value)
    with pytest.raises(LogFormatError, match="is a directory"):
        read_log(tmp_path, "t", ["a"], ["b"])


def test_irregular_sampling_window_follows_the_median_step():
    """window_samples = max(2, round(window_s / median dt)), whatever the jitter and gaps."""
    rng = np.random.default_rng(3)
    dt = (1.0 + rng.uniform(-0.3, 0.3, 999)) / 19.0
    dt[100] = 2.0  # a long logger stall
    t = np.concatenate([[0.0], np.cumsum(dt)])
    u, x = rng.normal(size=(1000, 1)), rng.normal(size=(1000, 1))
    log = DemoLog(t=t, commands=u, states=x, command_names=("a",), state_names=("b",))
    med = float(np.median(np.diff(t)))
    for window_s in (0.01, 0.2, 0.5, 1.0, 3.3):
        assert log.window_samples(window_s) == max(2, round(window_s / med))
    assert log.window_samples(0.5) in (9, 10)  # 0.5 s at 19 Hz
    stalled = np.concatenate([[0.0], np.cumsum(np.where(np.arange(999) % 50 == 0, 5.0, dt))])
    log2 = DemoLog(t=stalled, commands=u, states=x, command_names=("a",), state_names=("b",))
    for window_s in (0.3, 0.6, 1.0):  # 20 stalls of 5 s leave n as it was
        assert log2.window_samples(window_s) == log.window_samples(window_s)
