"""Every notebook in notebooks/ runs headless from top to bottom, and is committed clean.

Each ``notebooks/*.ipynb`` (found when the tests are collected, so a new notebook is executed
as soon as it exists) is run by nbclient in a fresh ``python3`` kernel (ipykernel), with the
notebooks folder as working directory, a timeout per cell, and this environment:

- ``MPLBACKEND=Agg``: no display;
- ``SC_DRAKE_NOTEBOOK_TEST=1``: the notebooks shrink their long loops (fewer seeds, samples);
- ``PYTHONPATH`` starting with the repository root, so the kernel imports the same
  ``sc_drake`` as these tests (the checked-out tree; ``tests/conftest.py`` puts it first on
  ``sys.path`` too), whether or not the package is also installed.

A failing cell fails the test with the cell's number, its source and the error.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
#: Wall-clock limit per cell, s (the slowest test-mode cell takes a few seconds).
CELL_TIMEOUT_S = 300
KERNEL_NAME = "python3"
#: The notebooks the project ships: identification, blending and adjustment, the closed loop,
#: the study.
REQUIRED = (
    "01_subgoal_identification.ipynb",
    "02_blending_and_adjustment.ipynb",
    "03_closed_loop_walkthrough.ipynb",
    "04_study.ipynb",
)

pytestmark = pytest.mark.notebook


def _ids(paths: list[Path]) -> list[str]:
    return [p.stem for p in paths]


def _error_cell(nb) -> tuple[int, object] | None:  # noqa: ANN001
    """(index among code cells, cell) of the first cell with an error output."""
    for k, cell in enumerate(c for c in nb.cells if c.cell_type == "code"):
        if any(o.get("output_type") == "error" for o in cell.get("outputs", [])):
            return k, cell
    return None


def test_required_notebooks_exist():
    """The shipped notebooks are in notebooks/ and get collected."""
    names = {p.name for p in NOTEBOOKS}
    missing = [n for n in REQUIRED if n not in names]
    assert not missing, f"missing notebooks: {missing} (found {sorted(names)})"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_is_committed_clean(path):
    """A valid nbformat 4 notebook, no outputs or execution counts, imports in its first cell."""
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path.name} has no code cell"
    dirty = [k for k, c in enumerate(code) if c.get("outputs") or c.get("execution_count")]
    assert not dirty, f"{path.name}: code cells {dirty} carry outputs (strip them to commit)"
    first = code[0].source
    assert re.search(r"^\s*(import|from)\s", first, re.M), (
        f"{path.name}: the first code cell must hold the imports"
    )
    uses_meshcat = any(re.search(r"\bmeshcat\.", c.source) for c in code)
    if uses_meshcat:
        assert re.search(r"^meshcat = start_meshcat\(", first, re.M), (
            f"{path.name} uses Meshcat: its first cell must start it on localhost "
            "(meshcat = start_meshcat())"
        )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_executes(path, monkeypatch):
    """Every cell of the notebook runs without an error in a headless kernel (test mode)."""
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("SC_DRAKE_NOTEBOOK_TEST", "1")
    pythonpath = [str(ROOT), *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(pythonpath))
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT_S,
        kernel_name=KERNEL_NAME,
        allow_errors=False,
        resources={"metadata": {"path": str(NOTEBOOK_DIR)}},
    )
    try:
        client.execute()
    except CellTimeoutError as err:
        pytest.fail(f"{path.name}: a cell ran longer than {CELL_TIMEOUT_S} s\n{err}", pytrace=False)
    except CellExecutionError as err:
        where = _error_cell(nb)
        head = f"{path.name}: code cell {where[0]} failed" if where else f"{path.name} failed"
        pytest.fail(f"{head}\n{err}", pytrace=False)
    assert all(
        c.get("execution_count") for c in nb.cells if c.cell_type == "code" and c.source.strip()
    ), f"{path.name}: not every code cell ran"
