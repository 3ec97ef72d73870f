"""Demonstration logs: CSV or NPZ files with user-named time, command and state columns.

A log holds one time column, m command columns and m state columns (m >= 1; the excavator
has 4), chosen by name, in any order, among any other columns. Commands may be in raw device
units (a PWM duty cycle whose neutral is not zero, a joystick's counts); states may be joint
angles or actuator lengths. Nothing here assumes units: eq. 9 handles scale downstream.

File formats (chosen by the extension):

- ``.csv`` (also ``.txt``/``.tsv``): a header row of column names, then one numeric row per
  sample. The delimiter (comma, semicolon or tab) is detected from the header; lines starting
  with ``#`` are comments. An empty cell is a missing value (an error).
- ``.npz``: one 1-D array per column, keyed by the column name (``numpy.savez``).

**Interrupted loggers.** A logger killed while writing leaves a final row that is cut off:
fewer fields than the header, or a last field that is empty or cut inside a number (``12.``
still parses; ``1.2e`` or ``-`` does not). Such a *final* row is dropped, and the caller is
told in one line naming the file, the data row and its line (:func:`read_log`'s ``warn``). A
row with too few fields, an empty or a non-numeric selected cell *anywhere else* is an error.
A final row cut inside its last number so that the rest still parses as a number (``0.12``
from ``0.1234``) cannot be told from a complete row and is kept.

**Sampling.** Times need only increase strictly; the sampling may be irregular (jitter,
dropped samples). A window given in seconds is converted to samples with the *median* time
step (:meth:`DemoLog.window_samples`): ``n = max(2, round(window_s / median(diff(t))))``, so a
few long gaps do not change n.

Every validation failure raises :class:`LogFormatError` (a ``ValueError``) whose message is one
line naming the problem: an empty file, a missing or duplicated column, a short row, a
non-numeric or missing value (with its data row and file line), non-increasing time, a
constant channel, a command/state count mismatch, fewer samples than the MCV window.
"""

from __future__ import annotations

import csv
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from sc_drake.machine.conventions import COMMAND_COLUMNS, NUM_JOINTS, POSITION_COLUMNS

FloatArray = NDArray[np.float64]
_CSV_SUFFIXES = (".csv", ".txt", ".tsv")


class LogFormatError(ValueError):
    """A demonstration log does not have the expected content (one-line message)."""


class TruncatedRowWarning(UserWarning):
    """The final row of a CSV log was cut off (logger interrupted) and has been dropped."""


def _warn(message: str) -> None:
    warnings.warn(message, TruncatedRowWarning, stacklevel=4)


def _names(names: Sequence[str], what: str) -> tuple[str, ...]:
    if isinstance(names, str):
        names = [names]
    out = tuple(str(n) for n in names)
    if not out:
        raise LogFormatError(f"no {what} columns given")
    if any(not n.strip() for n in out):
        raise LogFormatError(f"empty {what} column name in {list(out)}")
    return out


@dataclass(frozen=True, eq=False)
class DemoLog:
    """One demonstration: time, commands and states, validated.

    Attributes:
        t: sample times, shape (N,), s, strictly increasing.
        commands: operator commands o(t), shape (N, m), device units.
        states: robot states x(t), shape (N, m), state units (rad or m).
        command_names: names of the m command channels.
        state_names: names of the m state channels.
        time_name: name of the time column.
    """

    t: FloatArray
    commands: FloatArray
    states: FloatArray
    command_names: tuple[str, ...]
    state_names: tuple[str, ...]
    time_name: str = "t"

    @classmethod
    def from_arrays(
        cls,
        t: np.ndarray,
        commands: np.ndarray,
        states: np.ndarray,
        command_names: Sequence[str] | None = None,
        state_names: Sequence[str] | None = None,
        time_name: str = "t",
    ) -> DemoLog:
        """A log of arrays, with :func:`default_names` for the names not given.

        Args:
            t: times (N,), s.
            commands: (N, m) commands ((N,) for m = 1).
            states: (N, m) states ((N,) for m = 1).
            command_names: m names; default :func:`default_names`.
            state_names: m names; default :func:`default_names`.
            time_name: name of the time column.
        """
        u = np.asarray(commands, dtype=float)
        x = np.asarray(states, dtype=float)
        u = u[:, None] if u.ndim == 1 else u
        x = x[:, None] if x.ndim == 1 else x
        dc, ds = default_names(u.shape[1])
        return cls(
            t=np.asarray(t, dtype=float),
            commands=u,
            states=x,
            command_names=tuple(command_names) if command_names is not None else dc,
            state_names=tuple(state_names) if state_names is not None else ds,
            time_name=time_name,
        )

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=float)
        u = np.array(self.commands, dtype=float)
        x = np.array(self.states, dtype=float)
        if u.ndim == 1:
            u = u[:, None]
        if x.ndim == 1:
            x = x[:, None]
        cn = _names(self.command_names, "command")
        sn = _names(self.state_names, "state")
        if t.ndim != 1:
            raise LogFormatError(f"time must be 1-D (N,), got shape {t.shape}")
        if u.ndim != 2 or x.ndim != 2:
            raise LogFormatError(f"commands and states must be (N, m), got {u.shape} and {x.shape}")
        if u.shape[1] != x.shape[1]:
            raise LogFormatError(
                f"m mismatch: {u.shape[1]} command column(s) but {x.shape[1]} state column(s)"
            )
        if len(cn) != u.shape[1] or len(sn) != x.shape[1]:
            raise LogFormatError(
                f"{len(cn)} command name(s) / {len(sn)} state name(s) for m = {u.shape[1]}"
            )
        if len(set(cn + sn + (self.time_name,))) != len(cn) + len(sn) + 1:
            raise LogFormatError(
                f"a column is used twice among time {self.time_name!r}, commands {list(cn)} "
                f"and states {list(sn)}"
            )
        if not (u.shape[0] == x.shape[0] == t.shape[0]):
            raise LogFormatError(
                f"length mismatch: time {t.shape[0]}, commands {u.shape[0]}, states {x.shape[0]}"
            )
        if t.shape[0] < 2:
            raise LogFormatError(f"the log has {t.shape[0]} sample(s); at least 2 are needed")
        channels = list(zip(cn + sn, np.hstack([u, x]).T, strict=True))
        for name, col in [(self.time_name, t), *channels]:
            bad = np.flatnonzero(~np.isfinite(col))
            if bad.size:
                raise LogFormatError(
                    f"column {name!r} has a NaN or infinite value at sample {int(bad[0])}"
                )
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            k = int(bad[0])
            raise LogFormatError(
                f"time column {self.time_name!r} is not strictly increasing at sample {k + 1} "
                f"({t[k]!r} -> {t[k + 1]!r})"
            )
        for name, col in channels:
            if np.all(col == col[0]):
                raise LogFormatError(
                    f"column {name!r} is constant ({col[0]!r}); eq. 9 needs a range — drop it"
                )
        for attr, val in (("t", t), ("commands", u), ("states", x)):
            val.setflags(write=False)
            object.__setattr__(self, attr, val)
        object.__setattr__(self, "command_names", cn)
        object.__setattr__(self, "state_names", sn)

    @property
    def n_samples(self) -> int:
        """N."""
        return int(self.t.shape[0])

    @property
    def m(self) -> int:
        """Number of command (= state) channels."""
        return int(self.commands.shape[1])

    @property
    def sample_period(self) -> float:
        """Median sampling period, s."""
        return float(np.median(np.diff(self.t)))

    def window_samples(self, window_s: float) -> int:
        """Window length in samples for ``window_s`` seconds.

        Rule: ``n = max(2, round(window_s / median(diff(t))))`` -- the median time step, so
        that jitter and a few dropped samples or long gaps of an irregular log leave n as it
        would be at the nominal rate. ``round`` is Python's (halves to even).
        """
        if not (np.isfinite(window_s) and window_s > 0):
            raise LogFormatError(f"window length must be > 0 s, got {window_s}")
        return max(2, int(round(window_s / self.sample_period)))

    def require_samples(self, n: int) -> None:
        """Raise :class:`LogFormatError` if the log has fewer samples than the window n."""
        if self.n_samples < n:
            raise LogFormatError(
                f"the log has {self.n_samples} samples, fewer than the MCV window n = {n}"
            )


@dataclass(frozen=True)
class _CsvTable:
    """Parsed CSV: header names, data rows and each data row's 1-based line in the file."""

    names: list[str]
    rows: list[list[str]]
    lines: list[int]


def _read_csv_table(path: Path) -> _CsvTable:
    raw = path.read_bytes()
    if not raw:
        raise LogFormatError(f"{path}: the file is empty (0 bytes)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise LogFormatError(
            f"{path}: not a UTF-8 text file (byte {exc.start} cannot be decoded)"
        ) from None
    numbered = [
        (i + 1, ln)
        for i, ln in enumerate(text.splitlines())
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if not numbered:
        raise LogFormatError(f"{path}: the file is empty (only blank or comment lines)")
    header = numbered[0][1]
    counts = {d: header.count(d) for d in (",", ";", "\t")}
    delim = max(counts, key=lambda d: counts[d]) if max(counts.values()) > 0 else ","
    rows = [next(csv.reader([ln], delimiter=delim), []) for _, ln in numbered]
    names = [h.strip() for h in rows[0]]
    return _CsvTable(
        names=names,
        rows=rows[1:],
        lines=[i for i, _ in numbered[1:]],
    )


def _row_problem(row: list[str], n_fields: int, cols: Sequence[int], wanted: Sequence[str]) -> str:
    """Why a data row cannot be used ("" if it can): too few fields, or a selected cell that
    is empty or not a number."""
    if len(row) < n_fields:
        missing = [w for w, j in zip(wanted, cols, strict=True) if j >= len(row)]
        what = f"; no value for column {missing[0]!r}" if missing else ""
        return f"has {len(row)} of the header's {n_fields} fields{what}"
    for w, j in zip(wanted, cols, strict=True):
        cell = row[j].strip()
        if cell == "":
            return f"has a missing value in column {w!r}"
        try:
            float(cell)
        except ValueError:
            return f"has a non-numeric value {cell!r} in column {w!r}"
    return ""


def _truncation(row: list[str], n_fields: int, cols: Sequence[int], wanted: Sequence[str]) -> str:
    """How a final row shows that the logger stopped while writing it ("" if it does not):
    fewer fields than the header, or a last field that is empty or, for a selected column, not
    a number (cut inside it, e.g. ``1.2e`` or ``-``)."""
    if len(row) < n_fields:
        return _row_problem(row, n_fields, cols, wanted)
    last = n_fields - 1
    name = f" (column {wanted[list(cols).index(last)]!r})" if last in cols else ""
    tail = row[last].strip()
    if tail == "":
        return f"has an empty last field{name}"
    if name:
        try:
            float(tail)
        except ValueError:
            return f"ends in a cut value {tail!r}{name}"
    return ""


def _csv_columns(
    path: Path, wanted: Sequence[str], warn: Callable[[str], None]
) -> dict[str, FloatArray]:
    table = _read_csv_table(path)
    names, rows = table.names, table.rows
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise LogFormatError(f"{path}: duplicated column name(s) {dup}")
    index = {n: i for i, n in enumerate(names)}
    for w in wanted:
        if w not in index:
            raise LogFormatError(f"{path}: missing column {w!r} (columns: {', '.join(names)})")
    if not rows:
        raise LogFormatError(f"{path}: no data rows after the header")
    cols = [index[w] for w in wanted]
    n_fields = len(names)
    # A logger killed while writing leaves its last row short or cut inside a number: that row
    # alone is dropped (with a warning); a bad row anywhere else is an error.
    last = _truncation(rows[-1], n_fields, cols, wanted)
    if last:
        if len(rows) == 1:
            raise LogFormatError(f"{path}: data row 1 (line {table.lines[0]}) {last}")
        warn(
            f"{path}: dropped the truncated final data row {len(rows)} (line "
            f"{table.lines[-1]}), which {last}"
        )
        rows = rows[:-1]
    short = [r for r, row in enumerate(rows) if len(row) < n_fields]
    try:  # fast path: every row complete and every selected cell numeric
        if short:
            raise ValueError
        data = np.array([[row[j] for j in cols] for row in rows], dtype=float)
        return {w: data[:, c].copy() for c, w in enumerate(wanted)}
    except (ValueError, IndexError):
        pass  # locate the offending row below for a precise message
    for r, row in enumerate(rows):
        problem = _row_problem(row, n_fields, cols, wanted)
        if problem:
            raise LogFormatError(
                f"{path}: data row {r + 1} (line {table.lines[r]}) {problem} (only a "
                "truncated final row is dropped)"
            )
    raise LogFormatError(f"{path}: could not parse the selected columns as numbers")


def _npz_columns(path: Path, wanted: Sequence[str]) -> dict[str, FloatArray]:
    if path.stat().st_size == 0:
        raise LogFormatError(f"{path}: the file is empty (0 bytes)")
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise LogFormatError(f"{path}: not a readable .npz file ({exc})") from None
    with data:
        out: dict[str, FloatArray] = {}
        for w in wanted:
            if w not in data.files:
                raise LogFormatError(
                    f"{path}: missing column {w!r} (arrays: {', '.join(data.files)})"
                )
            arr = np.asarray(data[w])
            if arr.ndim != 1:
                raise LogFormatError(f"{path}: column {w!r} must be 1-D, got shape {arr.shape}")
            try:
                out[w] = arr.astype(float)
            except (TypeError, ValueError):
                raise LogFormatError(f"{path}: column {w!r} is not numeric") from None
    return out


def read_log(
    path: str | Path,
    time_col: str,
    command_cols: Sequence[str],
    state_cols: Sequence[str],
    warn: Callable[[str], None] | None = None,
) -> DemoLog:
    """Read a demonstration log, selecting its columns by name.

    Args:
        path: a ``.csv`` (``.txt``, ``.tsv``) or ``.npz`` file (module docstring).
        time_col: name of the time column (s).
        command_cols: names of the m command columns, in the order of the state columns.
        state_cols: names of the m state columns.
        warn: called with a one-line message when a truncated final CSV row is dropped;
            None to issue a :class:`TruncatedRowWarning` instead.

    Returns:
        The validated :class:`DemoLog`.

    Raises:
        LogFormatError: on any problem with the file or its content (one-line message).
    """
    p = Path(path)
    cmd = _names(command_cols, "command")
    st = _names(state_cols, "state")
    if len(cmd) != len(st):
        raise LogFormatError(
            f"m mismatch: {len(cmd)} command column(s) {list(cmd)} but {len(st)} state "
            f"column(s) {list(st)}"
        )
    if p.is_dir():
        raise LogFormatError(f"{p}: is a directory, not a log file")
    if not p.exists():
        raise LogFormatError(f"{p}: no such file")
    wanted = (time_col, *cmd, *st)
    if len(set(wanted)) != len(wanted):
        raise LogFormatError(f"a column is selected twice among {list(wanted)}")
    suffix = p.suffix.lower()
    if suffix in _CSV_SUFFIXES:
        cols = _csv_columns(p, wanted, warn if warn is not None else _warn)
    elif suffix == ".npz":
        cols = _npz_columns(p, wanted)
    else:
        raise LogFormatError(f"{p}: unknown log format {suffix!r} (expected .csv or .npz)")
    lengths = {w: cols[w].shape[0] for w in wanted}
    if len(set(lengths.values())) != 1:
        raise LogFormatError(f"{p}: columns have different lengths {lengths}")
    return DemoLog(
        t=cols[time_col],
        commands=np.column_stack([cols[c] for c in cmd]),
        states=np.column_stack([cols[s] for s in st]),
        command_names=cmd,
        state_names=st,
        time_name=time_col,
    )


def default_names(m: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Default (command, state) column names: the project's for m = 4, else u_i / x_i."""
    if m == NUM_JOINTS:
        return COMMAND_COLUMNS, POSITION_COLUMNS
    return tuple(f"u_{i}" for i in range(m)), tuple(f"x_{i}" for i in range(m))


def write_log(
    path: str | Path,
    t: np.ndarray,
    commands: np.ndarray,
    states: np.ndarray,
    *,
    extra: Mapping[str, np.ndarray] | None = None,
    **names,
) -> Path:
    """:func:`save_log` of :meth:`DemoLog.from_arrays`: the arrays written as CSV (``.csv``) or
    NPZ (``.npz``), readable by :func:`read_log`.

    Args:
        path: output file; the extension selects the format.
        t: times (N,), s.
        commands: (N, m) commands.
        states: (N, m) states.
        extra: further columns, name -> (N,) array, written after the states.
        names: ``command_names``, ``state_names`` (m names each; default
            :func:`default_names`) and ``time_name``, as for :meth:`DemoLog.from_arrays`.

    Returns:
        The path written.
    """
    return save_log(path, DemoLog.from_arrays(t, commands, states, **names), extra)


def save_log(path: str | Path, log: DemoLog, extra: Mapping[str, np.ndarray] | None = None) -> Path:
    """Write a log as CSV (``.csv``) or NPZ (``.npz``), readable by :func:`read_log`.

    Args:
        path: output file; the extension selects the format.
        log: the demonstration (time (N,) s, commands and states (N, m), their names).
        extra: further columns, name -> (N,) array, written after the states.

    Returns:
        The path written. CSV values are written with 17 significant digits, so reading the
        file back gives the same floats.
    """
    names = [log.time_name, *log.command_names, *log.state_names]
    columns = [log.t, *log.commands.T, *log.states.T]
    for name, col in (extra or {}).items():
        arr = np.asarray(col, dtype=float).reshape(-1)
        if arr.shape[0] != log.n_samples:
            raise LogFormatError(
                f"extra column {name!r} has {arr.shape[0]} values, not {log.n_samples}"
            )
        if name in names:
            raise LogFormatError(f"extra column {name!r} duplicates another column")
        names.append(str(name))
        columns.append(arr)
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".npz":
        np.savez(p, **dict(zip(names, columns, strict=True)))
    elif suffix in _CSV_SUFFIXES:
        if any(("," in n) or ('"' in n) for n in names):
            raise LogFormatError(f"column names must not contain ',' or '\"': {names}")
        np.savetxt(
            p,
            np.column_stack(columns),
            delimiter=",",
            header=",".join(names),
            comments="",
            fmt="%.17g",
        )
    else:
        raise LogFormatError(f"{p}: unknown log format {suffix!r} (expected .csv or .npz)")
    return p
