"""Running the command line as a user does, for the subprocess tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def run_sc_drake(*args: str, cwd: Path, timeout: float) -> subprocess.CompletedProcess:
    """``python -m sc_drake ARGS`` in ``cwd``, with this checkout's package first on the path
    and a non-interactive matplotlib backend; fails (TimeoutExpired) after ``timeout`` s."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-m", "sc_drake", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def identify_argv(log: Path, out: Path, *extra: str) -> list[str]:
    """``identify`` arguments for a log in the simulator's format (``time``, ``u_<joint>``,
    ``q_<joint>`` columns), writing the subgoals to ``out``; ``extra`` options go before
    ``--out``."""
    from sc_drake.machine.conventions import COMMAND_COLUMNS, POSITION_COLUMNS

    return [
        "identify",
        str(log),
        "--time-col",
        "time",
        "--command-cols",
        ",".join(COMMAND_COLUMNS),
        "--state-cols",
        ",".join(POSITION_COLUMNS),
        *extra,
        "--out",
        str(out),
    ]
