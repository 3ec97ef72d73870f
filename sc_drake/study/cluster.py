"""One way to get a Dask client for the study's fan-out (studies, calibrations, benchmarks).

:func:`dask_client` starts a local cluster of ``workers`` processes with one thread each (Drake's
Python systems hold the GIL, so threads would not run in parallel), on localhost, with no
dashboard; or connects to an existing scheduler at ``scheduler``. Either way the client (and a
cluster it started) is closed on exit.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def dask_client(workers: int = 2, scheduler: str | None = None) -> Iterator:
    """A ``dask.distributed.Client`` on a local cluster of ``workers`` processes, or on
    ``scheduler`` (an address such as ``tcp://host:8786``; a 10 s connection timeout)."""
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=40,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="10s")
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
