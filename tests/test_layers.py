"""The pure layers import no Drake: importing them in a fresh interpreter loads no ``pydrake``.

The import-linter contracts in ``pyproject.toml`` (run by ``lint-imports`` in ``.ci/run``)
check the same statically; this checks what an interpreter actually loads, lazy imports in
package ``__init__`` files and third-party packages that pull Drake in included.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

#: The packages that must stay importable without Drake, lowest layer first.
PURE_PACKAGES = (
    "sc_drake.machine",
    "sc_drake.identification",
    "sc_drake.control",
    "sc_drake.soil",
    "sc_drake.operators",
    "sc_drake.task",
    "sc_drake.teleop",
)


def test_pure_packages_load_no_pydrake():
    """``import`` of every pure package (and every module in it) leaves no ``pydrake`` module
    in ``sys.modules``."""
    code = "\n".join(
        [
            "import importlib, pkgutil, sys",
            f"for name in {PURE_PACKAGES!r}:",
            "    pkg = importlib.import_module(name)",
            "    for info in pkgutil.iter_modules(pkg.__path__, name + '.'):",
            "        importlib.import_module(info.name)",
            "print(sorted(m for m in sys.modules if m == 'pydrake' or m.startswith('pydrake.')))",
        ]
    )
    env = {**os.environ, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]", f"pydrake loaded: {proc.stdout.strip()}"
