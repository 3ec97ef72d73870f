"""Tests of the one Meshcat start-up (sc_drake.viz.meshcat) and its command-line wrapper, and
the rule that the tests start Meshcat only through it (so a test server listens on localhost,
never on every interface)."""

import ast
import json
import socket
from pathlib import Path

import pytest

from sc_drake.cli.common import CliError
from sc_drake.cli.common import start_meshcat as cli_start_meshcat
from sc_drake.viz.meshcat import start_meshcat


def test_any_free_port_and_a_taken_port():
    """Port 0 picks a free port; starting a second server on that port is a ValueError that
    says which port, and the command line turns it into a one-line ``--port`` error."""
    first = start_meshcat(0)
    port = first.port()
    assert first.web_url().startswith("http://localhost:")
    with pytest.raises(ValueError, match=f"expected a free port, got port {port} "):
        start_meshcat(port)
    with pytest.raises(CliError, match=f"^--port: expected a free port, got port {port} "):
        cli_start_meshcat(port)


@pytest.mark.parametrize("port", [80, 70000])
def test_out_of_range_port_raises(port):
    """A port that is not 0 or in [1024, 65535] is refused before Drake is asked."""
    with pytest.raises(ValueError, match=r"expected 0 or a port in \[1024, 65535\]"):
        start_meshcat(port)


TESTS = Path(__file__).resolve().parent
#: Calls that start Drake's Meshcat directly (the class, or pydrake's notebook helper): both
#: listen on every interface unless given parameters that say otherwise.
DIRECT_STARTS = {"Meshcat", "StartMeshcat"}


def _direct_starts(source: str) -> list[int]:
    """Line numbers of the calls in ``source`` that start Meshcat directly."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
            if name in DIRECT_STARTS:
                lines.append(node.lineno)
    return sorted(lines)


def _outside_address() -> str | None:
    """This machine's address on its default route (not loopback), or None without one."""
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect(("192.0.2.1", 9))  # no packet is sent: this only picks the route
        address = probe.getsockname()[0]
    except OSError:
        return None
    finally:
        probe.close()
    return None if address.startswith("127.") else address


def test_the_helper_listens_on_localhost_only():
    """start_meshcat() answers on 127.0.0.1 and refuses the machine's outside address."""
    outside = _outside_address()
    if outside is None:
        pytest.skip("no network address other than loopback to try")
    meshcat = start_meshcat(0)
    socket.create_connection(("127.0.0.1", meshcat.port()), timeout=2).close()
    with pytest.raises(ConnectionRefusedError):
        socket.create_connection((outside, meshcat.port()), timeout=2).close()


def test_tests_start_meshcat_only_through_the_helper():
    """No test file constructs Drake's Meshcat directly (use start_meshcat: localhost)."""
    assert _direct_starts("m = Meshcat()\nn = geometry.StartMeshcat()\n") == [1, 2]
    found = [
        f"{path.name}:{n}"
        for path in sorted(TESTS.glob("*.py"))
        for n in _direct_starts(path.read_text())
    ]
    assert not found, f"Meshcat started directly (not on localhost) at {found}"


def _notebook_code(path: Path) -> str:
    """The code cells of a notebook as one Python source (IPython magics left out)."""
    cells = json.loads(path.read_text())["cells"]
    lines = [
        line
        for cell in cells
        if cell["cell_type"] == "code"
        for line in "".join(cell["source"]).splitlines()
        if not line.lstrip().startswith(("%", "!"))
    ]
    return "\n".join(lines) + "\n"


def test_notebooks_start_meshcat_only_through_the_helper():
    """The notebooks run as tests too (tests/test_notebooks.py): none starts Drake's Meshcat
    directly."""
    notebooks = sorted((TESTS.parent / "notebooks").glob("*.ipynb"))
    assert notebooks
    found = [f"{p.name}:{n}" for p in notebooks for n in _direct_starts(_notebook_code(p))]
    assert not found, f"Meshcat started directly (not on localhost) in {found}"
