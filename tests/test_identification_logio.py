"""Tests of the log format: CSV/NPZ with user-named columns (sc_drake.identification.logio)."""

import numpy as np
import pytest

from sc_drake.identification.logio import DemoLog, LogFormatError, read_log, write_log


def _data(n: int = 30, m: int = 2, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 0.03, n))
    return t, 1500 + 300 * rng.uniform(-1, 1, (n, m)), rng.normal(size=(n, m))


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_is_exact_with_arbitrary_names(tmp_path, suffix):
    """write_log then read_log gives back the same floats, columns chosen by name and order."""
    t, u, x = _data()
    path = write_log(
        tmp_path / f"log{suffix}",
        t,
        u,
        x,
        command_names=["PWM boom", "pwm_stick"],
        state_names=["len A", "lenB"],
        extra={"battery": np.linspace(12, 11, t.size)},
        time_name="Time [s]",
    )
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
