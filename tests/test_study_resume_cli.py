"""A study survives interruptions: Ctrl-C then ``--resume``, and a killed Dask worker.

Both give the same tables (``results.csv``, ``ablation.csv``, ``completion.csv``, byte for
byte) as one uninterrupted run of the same small study: 3 operators, a 1-cycle demonstration
and 3 cycles (one group of the tables) in each of the arms manual, bsc_sa and bsc_sa_no_swai
(so that the ablation table is written too).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ARMS = "manual,bsc_sa,bsc_sa_no_swai"
N_OPERATORS = 3
TABLES = ("results.csv", "ablation.csv", "completion.csv")
CYCLES = {"demo_cycles": 1, "manual_cycles": 3, "assisted_cycles": 3}  # one group of 3
STUDY_ARGS = [
    "--operators",
    str(N_OPERATORS),
    "--no-record",
    "--population",
    "hand",  # as the killed-worker run, which builds its StudyConfig in Python, names it
    "--arms",
    ARMS,
    *(arg for name, n in CYCLES.items() for arg in (f"--{name.replace('_', '-')}", str(n))),
]
TIMEOUT_S = 900


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "sc_drake", "study", *args]


def _tables(out: Path) -> dict[str, bytes]:
    return {name: (out / name).read_bytes() for name in TABLES}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """One uninterrupted run of the study, in this process's own subprocess (workers 1)."""
    out = tmp_path_factory.mktemp("reference") / "study"
    t0 = time.perf_counter()
    run = subprocess.run(
        _cli(*STUDY_ARGS, "--workers", "1", "--out", str(out)),
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    wall = time.perf_counter() - t0
    assert run.returncode == 0, run.stderr[-2000:]
    tables = _tables(out)
    for name, text in tables.items():  # a header and rows for every arm (and metric)
        assert len(text.decode().splitlines()) > 3, (name, text)
    print(f"\nreference study: {wall:.1f} s wall")
    return {"out": out, "tables": tables, "wall": wall}


def test_ctrl_c_then_resume_gives_the_same_tables(reference, tmp_path):
    out = tmp_path / "study"
    stderr_path = tmp_path / "stderr.txt"
    t0 = time.perf_counter()
    with stderr_path.open("w") as stderr:
        proc = subprocess.Popen(
            _cli(*STUDY_ARGS, "--workers", "1", "--out", str(out)),
            stdout=subprocess.DEVNULL,
            stderr=stderr,
        )
        first = out / "operators" / "000.json"
        deadline = time.monotonic() + TIMEOUT_S
        while not first.exists():
            assert proc.poll() is None, stderr_path.read_text()[-2000:]
            assert time.monotonic() < deadline, "operator 0 never finished"
            time.sleep(0.1)
        t_first = time.perf_counter() - t0
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=120)
    t_interrupted = time.perf_counter() - t0
    err = stderr_path.read_text()
    assert code == 130, err[-2000:]
    assert "Traceback" not in err
    resume_lines = [ln for ln in err.splitlines() if "--resume" in ln]
    assert len(resume_lines) == 1, err
    assert f"sc-drake study --resume {out}" in resume_lines[0]
    kept = sorted(p.name for p in (out / "operators").iterdir())
    assert "000.json" in kept and "002.json" not in kept, kept  # interrupted mid-study
    assert all(name.endswith(".json") for name in kept), kept  # no half-written file
    assert not any((out / name).exists() for name in TABLES)

    t1 = time.perf_counter()
    run = subprocess.run(
        _cli("--resume", str(out), "--workers", "1"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    t_resume = time.perf_counter() - t1
    assert run.returncode == 0, run.stderr[-2000:]
    assert f"({len(kept)} loaded from an earlier run)" in run.stdout
    assert _tables(out) == reference["tables"]
    print(
        f"\nresume test: operator 0 written after {t_first:.1f} s, exit 130 after "
        f"{t_interrupted:.1f} s, resume ({N_OPERATORS - len(kept)} operators) {t_resume:.1f} s; "
        f"uninterrupted run {reference['wall']:.1f} s"
    )


def test_killed_worker_is_survived_with_the_same_tables(reference, tmp_path):
    from dask.distributed import Client, LocalCluster

    from sc_drake.study.protocol import StudyConfig
    from sc_drake.study.runner import operator_path, run_study
    from sc_drake.study.settings import StudySettings

    settings = StudySettings(
        n_operators=N_OPERATORS, arms=tuple(ARMS.split(",")), population="hand", **CYCLES
    )
    config = StudyConfig(settings, record_operator=None)
    out = tmp_path / "study"
    killed: dict = {}
    t0 = time.perf_counter()
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",
            silence_logs=40,
        ) as cluster,
        Client(cluster) as client,
    ):
        pids = client.run(os.getpid)  # worker address -> worker process id
        stop = threading.Event()

        def executing(dask_worker) -> list[str]:
            return sorted(str(ts.key) for ts in dask_worker.state.executing)

        def kill_a_busy_worker() -> None:
            while not stop.is_set():
                busy = {a: k for a, k in client.run(executing).items() if k and a in pids}
                if busy:
                    stop.wait(3.0)  # well inside the task (each takes > 15 s)
                    addr, keys = next(iter(busy.items()))
                    keys = client.run(executing, workers=[addr])[addr]
                    if not keys:  # finished in the meantime: look again
                        continue
                    index = int(keys[0].rsplit("-", 1)[1])
                    killed.update(
                        pid=pids[addr],
                        key=keys[0],
                        finished_before=operator_path(out, index).exists(),
                        at=time.perf_counter() - t0,
                    )
                    os.kill(pids[addr], signal.SIGKILL)
                    return
                stop.wait(0.2)

        killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
        killer.start()
        try:
            result = run_study(config, out, scheduler=cluster.scheduler_address, progress=False)
        finally:
            stop.set()
            killer.join(10)
    wall = time.perf_counter() - t0
    assert killed, "no worker was killed"
    assert not killed["finished_before"], killed  # killed while its task was running
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)
    assert [r.index for r in result.operators] == list(range(N_OPERATORS))
    assert _tables(out) == reference["tables"]
    print(
        f"\nkilled-worker test: killed pid {killed['pid']} running {killed['key']} at "
        f"{killed['at']:.1f} s; study done in {wall:.1f} s"
    )
