"""The study's numbers are unchanged: a 10-operator study reproduces the stored results.csv.

The reference ``tests/data/study_results_hand10.csv`` is the ``results.csv`` of

    python -m sc_drake study --operators 10 --workers 2 --population hand --no-record --out DIR

run with the package before its modules were moved into layer folders (machine, the pure
packages, systems, viz, sim, study, cli), so any refactoring that changes a single simulated
number, by a different operation order, seed or default, fails here. The study is
deterministic: its seeds derive from the master seed alone, and one or two Dask workers give
byte-identical tables.

A deliberate change of behaviour (a new model, parameter or default) changes the table on
purpose. Then regenerate the reference with the command above and copy it over:

    cp DIR/results.csv tests/data/study_results_hand10.csv

and say in the commit message what changed and why the numbers moved.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_util import run_sc_drake

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parent.parent
REFERENCE = REPO / "tests" / "data" / "study_results_hand10.csv"
#: Wall-clock limit of the study, s (a hung run fails instead of blocking the suite).
TIMEOUT_S = 3600


def test_ten_operator_study_reproduces_the_stored_results(tmp_path):
    """results.csv is byte-identical to the stored reference (a missing reference fails)."""
    assert REFERENCE.is_file(), f"the reference table {REFERENCE} is missing (module docstring)"
    out = tmp_path / "study"
    args = ["study", "--operators", "10", "--workers", "2", "--population", "hand"]
    args += ["--no-record", "--out", str(out)]
    proc = run_sc_drake(*args, cwd=tmp_path, timeout=TIMEOUT_S)
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stderr[-3000:]}"
    produced = (out / "results.csv").read_bytes()
    expected = REFERENCE.read_bytes()
    if produced != expected:
        got, want = produced.decode().splitlines(), expected.decode().splitlines()
        diff = [f"- {w}\n+ {g}" for w, g in zip(want, got, strict=False) if w != g]
        pytest.fail(
            f"results.csv differs from {REFERENCE.name} in {len(diff)} of {len(want)} lines "
            f"({len(got)} produced):\n" + "\n".join(diff[:20])
        )
