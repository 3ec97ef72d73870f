"""Real time: does a person's teleop session keep up with the wall clock, assistance on?

``sc-drake teleop --mode bsc_sa`` (target real-time rate 1) runs in a subprocess for
``--duration`` simulated seconds while a websocket client behaving like the teleop page (the
gamepad state and a heartbeat, ``--rate`` times a second, slow sweeps of all four sticks) drives
it. The subgoals are a hand-made model of the trench task: the skilled operator's six poses of a
cycle (position over the trench, scoop, lift, swing to the truck, dump, swing back), in cyclic
order. Printed, as ratios and rates:

1. the achieved real-time rate, simulated time / wall time, from the session's summary (active
   wall time, pauses excluded) and from the log rows (simulated span / wall-clock span); the
   target is >= 0.95 on a machine with a core free for the session;
2. the share of log rows after the page connected in which the link was live (>= 0.99 means the
   stale-link hold never fired under the real-time load) and the largest blending weight p*
   (> 0: the assistance acted);
3. how long ``sc-drake study --scheduler`` takes to reject a port nobody listens on, as a share
   of the probe's timeout (a refused connection is reported at once, not after the timeout).

These are wall-clock figures: they depend on the machine and on what else runs on it, so the
load average is printed with them and they are measured here, not asserted in the tests.

    python benchmarks/realtime.py [--mode bsc_sa] [--duration 30] [--rate 30] [--json rt.json]

Exit code 0 when the session ran and wrote its summary and log, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
ROOT = _HERE.parent
sys.path.insert(0, str(ROOT))  # this checkout's sc_drake, not an installed copy


from sc_drake.cli.checks import SCHEDULER_TIMEOUT_S  # noqa: E402
from sc_drake.identification.model import cyclic_model  # noqa: E402
from sc_drake.sim.teleop_session import read_teleop_log  # noqa: E402
from sc_drake.teleop.page_client import TeleopPageClient, sweep  # noqa: E402

#: Target real-time rate of a session (simulated s per wall s).
TARGET_RATE = 0.95
#: Target share of live rows after the page connected.
TARGET_LIVE = 0.99


def _meshcat_ws_url(proc: subprocess.Popen, lines: list[str], timeout: float) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for line in lines:
            if line.startswith("Meshcat: http://"):
                return line.split("Meshcat: ")[1].strip().replace("http://", "ws://")
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    raise RuntimeError("the session printed no Meshcat URL:\n" + "".join(lines))


def teleop_session(mode: str, duration: float, rate: float, out: Path) -> dict:
    """Run one session driven by a :class:`PageClient`; its figures as a dict."""
    subgoals = cyclic_model().save(out / "subgoals.json")
    log = out / "session.csv"
    argv = [sys.executable, "-m", "sc_drake", "teleop", "--mode", mode, "--log", str(log)]
    if mode != "manual":
        argv += ["--subgoals", str(subgoals)]
    argv += ["--duration", f"{duration:g}", "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        argv, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines: list[str] = []

    def read() -> None:
        for line in proc.stdout:
            lines.append(line)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    stop = threading.Event()
    try:
        page = TeleopPageClient(_meshcat_ws_url(proc, lines, 120.0))
        page.stream(sweep, rate, stop)
        proc.wait(duration * 4 + 120)
    finally:
        stop.set()
        if proc.poll() is None:
            proc.kill()
        proc.wait(10)
    reader.join(10)
    summary_path = out / f"teleop_{mode}_summary.json"
    if proc.returncode != 0 or not summary_path.exists() or not log.exists():
        raise RuntimeError(f"the session failed (exit {proc.returncode}):\n" + "".join(lines))
    summary = json.loads(summary_path.read_text())
    c = read_teleop_log(log)
    connected = c["input_messages"] > 0
    return {
        "mode": mode,
        "sim_time_s": summary["sim_time_s"],
        "rate_session": summary["realtime_rate"],
        "rate_log": float(
            (c["time"][-1] - c["time"][0]) / (c["wall_time"][-1] - c["wall_time"][0])
        ),
        "connected_share": float(connected.mean()),
        "live_share": float(c["input_live"][connected].mean()) if connected.any() else 0.0,
        "p_star_max": float(c["p_star"].max()),
    }


def refused_scheduler_seconds() -> float:
    """Wall time of ``sc-drake study --scheduler`` to a closed local port, in process, s."""
    import contextlib
    import io

    from sc_drake.cli import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed once the socket is
    err = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(["study", "--scheduler", f"tcp://127.0.0.1:{port}"])
        except SystemExit as exc:
            code = exc.code
    wall = time.perf_counter() - t0
    if code != 2 or "--scheduler" not in err.getvalue():
        raise RuntimeError(f"expected a one-line --scheduler error, got exit {code}: {err}")
    return wall


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), default="bsc_sa")
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s")
    parser.add_argument("--rate", type=float, default=30.0, help="page messages per second")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="sc_drake_realtime_") as tmp:
        try:
            fig = teleop_session(args.mode, args.duration, args.rate, Path(tmp))
        except RuntimeError as err:
            print(err, file=sys.stderr)
            return 1
    fig["refused_scheduler_s"] = refused_scheduler_seconds()
    fig["load_average"] = [load_before, os.getloadavg()]
    print(f"teleop --mode {fig['mode']}, {fig['sim_time_s']:.1f} s simulated, target rate 1")
    print(
        f"  achieved real-time rate: {fig['rate_session']:.3f} (session), "
        f"{fig['rate_log']:.3f} (log rows); target >= {TARGET_RATE}"
    )
    print(
        f"  link live in {fig['live_share']:.4f} of the rows after the page connected "
        f"({fig['connected_share']:.3f} of all rows); target >= {TARGET_LIVE}"
    )
    print(f"  largest blending weight p*: {fig['p_star_max']:.2f}")
    share = fig["refused_scheduler_s"] / SCHEDULER_TIMEOUT_S
    print(
        f"refused scheduler rejected after {fig['refused_scheduler_s']:.3f} s "
        f"= {share:.3f} of the {SCHEDULER_TIMEOUT_S:g} s probe timeout"
    )
    (one, _, _), (one_after, _, _) = fig["load_average"]
    print(f"load average (1 min) {one:.2f} before, {one_after:.2f} after, {os.cpu_count()} cores")
    if args.json:
        args.json.write_text(json.dumps(fig, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
