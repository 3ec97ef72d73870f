"""Tests of the one Meshcat start-up (sc_drake.viz.meshcat) and its command-line wrapper."""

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
