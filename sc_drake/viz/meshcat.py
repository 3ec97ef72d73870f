"""Start a Meshcat server: the one start-up shared by the command line and the study runs."""

from __future__ import annotations

from pydrake.geometry import Meshcat, MeshcatParams

#: Ports Drake's Meshcat tries, in order, when no port is given.
DEFAULT_PORTS = (7000, 7999)
#: Lowest port Meshcat accepts other than 0 (Drake's precondition).
MIN_PORT = 1024
#: Highest TCP port.
MAX_PORT = 65535


def start_meshcat(port: int | None = None, host: str = "localhost") -> Meshcat:
    """A Meshcat server listening on ``host``.

    Args:
        port: the HTTP port; None: the first free one in :data:`DEFAULT_PORTS`; 0: any free
            port the operating system picks.
        host: the interface to listen on (``localhost``: this machine only).

    Raises:
        ValueError: ``port`` is not 0 or in [:data:`MIN_PORT`, :data:`MAX_PORT`], or it is
            taken (for None: every port in :data:`DEFAULT_PORTS` is taken). The message reads
            ``expected a free port, got <which port> (<Drake's error>)``.
    """
    params = MeshcatParams()
    params.host = host
    if port is not None:
        if port != 0 and not MIN_PORT <= port <= MAX_PORT:
            raise ValueError(f"expected 0 or a port in [{MIN_PORT}, {MAX_PORT}], got {port}")
        params.port = port
    try:
        return Meshcat(params)
    except RuntimeError as err:
        lo, hi = DEFAULT_PORTS
        where = f"port {port}" if port is not None else f"any port in {lo}-{hi}"
        raise ValueError(f"expected a free port, got {where} ({err})") from None
