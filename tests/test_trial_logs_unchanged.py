"""Short trials are bit-identical: every logged signal of a manual, a bsc and a bsc_sa trial.

The reference ``tests/data/trial_log_digests.json`` holds, per trial, the SHA-256 of every
logged signal's sample times and values (float64 bytes), of the cycle snapshots and of the
final subgoal set and terrain. A refactoring that changes a single bit of a simulated signal
(an operation order, an event order, a default) fails here, naming the signals that moved.

A deliberate change of behaviour changes the digests on purpose. Regenerate them with

    python tests/test_trial_logs_unchanged.py --write

and say in the commit message what changed and why.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario
from sc_drake.study.protocol import TASK_IDENTIFICATION, identify_from_trial

pytestmark = pytest.mark.slow

REFERENCE = Path(__file__).resolve().parent / "data" / "trial_log_digests.json"


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _trial_digests(result) -> dict[str, str]:
    out = {f"log:{name}": _digest(t, v) for name, (t, v) in sorted(result.logs.items())}
    out["snapshots"] = _digest(
        *[np.concatenate([[s.cycle, s.time], s.dig_line_x, s.dig_line_z]) for s in result.snapshots]
    )
    if result.subgoals_final is not None:
        out["subgoals_final"] = _digest(result.subgoals_final.subgoals)
    out["heights_final"] = _digest(result.heights_final)
    out["sim_time"] = repr(result.sim_time)
    out["cycles"] = repr([(c.index, c.t_start, c.t_end, c.dirt_m3) for c in result.cycles])
    return out


def compute_digests() -> dict[str, dict[str, str]]:
    """Digests of four short trials: the skilled demonstration (manual, 2 cycles), a novice in
    bsc (1 cycle), in bsc_sa (2 cycles) and in bsc_sa with the trench reset every cycle."""
    demo = run_trial(Scenario(mode="manual"), TrialSpec(SKILLED, 11, 2))
    model = identify_from_trial(demo, TASK_IDENTIFICATION)
    trials = {
        "manual_skilled": demo,
        "bsc_novice": run_trial(Scenario(mode="bsc"), TrialSpec(novice(3), 0, 2), model),
        "bsc_sa_novice": run_trial(Scenario(mode="bsc_sa"), TrialSpec(novice(3), 0, 2), model),
        "bsc_sa_reset": run_trial(
            Scenario(mode="bsc_sa"), TrialSpec(novice(1), 4, 2, reset_trench_each_cycle=True), model
        ),
    }
    return {name: _trial_digests(r) for name, r in trials.items()}


def test_short_trials_log_the_same_bits():
    """Every digest equals the stored one (a missing reference fails)."""
    assert REFERENCE.is_file(), f"the reference {REFERENCE} is missing (module docstring)"
    want = json.loads(REFERENCE.read_text())
    got = compute_digests()
    moved = [
        f"{trial}/{key}"
        for trial in sorted(set(want) | set(got))
        for key in sorted(set(want.get(trial, {})) | set(got.get(trial, {})))
        if want.get(trial, {}).get(key) != got.get(trial, {}).get(key)
    ]
    assert not moved, f"{len(moved)} signals differ from {REFERENCE.name}: {moved[:20]}"


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/test_trial_logs_unchanged.py --write")
    REFERENCE.write_text(json.dumps(compute_digests(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {REFERENCE}")
